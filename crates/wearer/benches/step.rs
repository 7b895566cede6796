//! One physics step as a run takes it: the cooperative wearer prepares its implicit drives and
//! explicit torques, then `Leg::step_with_plugins` asks two torque plugins (knee and ankle) and
//! steps the multibody, at the runs' dt = 2 ms. Goal: at most 5 us per step. The plugins here
//! are state-dependent stand-ins for the actuators (whose own cost `softleg-scenario`'s
//! benchmark includes).

use softleg_units::Positive;
use std::hint::black_box;
use std::path::PathBuf;

use criterion::{Criterion, criterion_group, criterion_main};
use softleg_leg::{JointState, JointTorque, Leg, LegConfig};
use softleg_wearer::{Cooperative, CooperativeConfig, Servo, Wearer};

fn servo(kp: f64, kd: f64) -> Servo {
    Servo { kp, kd }
}

fn step(c: &mut Criterion) {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../assets/leg.urdf");
    let config = LegConfig {
        initial_q: vec![
            ("ankle".into(), 0.35),
            ("knee".into(), -1.6),
            ("hip".into(), 1.4),
        ],
        dt_s: Positive::constant(0.002),
        payload_kg: Some(Positive::constant(45.0)),
        ..LegConfig::default()
    };
    let mut leg = match Leg::from_urdf_file(&path, &config) {
        Ok(leg) => leg,
        Err(e) => panic!("benchmark needs assets/leg.urdf: {e}"),
    };
    let (ankle, knee) = match (leg.joint("ankle"), leg.joint("knee")) {
        (Ok(a), Ok(k)) => (a, k),
        _ => panic!("assets/leg.urdf lacks ankle or knee"),
    };
    // The shipped scenarios' wearer defaults.
    let wearer_config = CooperativeConfig {
        servo: servo(1000.0, 200.0),
        hip_servo: servo(3000.0, 150.0),
        reaction_lag_s: 0.0,
        assist: servo(300.0, 600.0),
        follows_intent: true,
    };
    let mut wearer = match Cooperative::new(&mut leg, &[knee, ankle], wearer_config) {
        Ok(w) => w,
        Err(e) => panic!("{e}"),
    };
    // Stand-ins for actuators: state-dependent torques about each joint's rest angle.
    let mut knee_plugin = |s: &JointState| 60.0 + 200.0 * (-1.6 - s.q_rad) - 20.0 * s.qdot_rad_s;
    let mut ankle_plugin = |s: &JointState| -26.0 + 300.0 * (0.35 - s.q_rad) - 20.0 * s.qdot_rad_s;
    let intents = [(knee, -1.6), (ankle, 0.35)];
    let mut applied = Vec::with_capacity(2);
    let mut time_s = 0.0;
    c.bench_function("leg step: cooperative wearer + 2 plugins", |b| {
        b.iter(|| {
            let explicit = wearer.prepare(&mut leg, &intents, 0.002);
            let plugins: [(_, &mut dyn JointTorque); 2] =
                [(knee, &mut knee_plugin), (ankle, &mut ankle_plugin)];
            leg.step_with_plugins(time_s, plugins, explicit, &mut applied);
            time_s += 0.002;
            black_box(&applied);
        })
    });
}

criterion_group!(benches, step);
criterion_main!(benches);
