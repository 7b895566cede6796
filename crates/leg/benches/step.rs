//! One physics step of the leg with two torque plugins (knee and ankle) and the wearer's
//! balance controller on the hip, at dt = 1 ms. Goal: at most 5 us per step.

use std::hint::black_box;
use std::path::PathBuf;

use criterion::{Criterion, criterion_group, criterion_main};
use softleg_leg::wearer::{Balance, BalanceController, Servo};
use softleg_leg::{JointState, Leg, LegConfig};

fn step(c: &mut Criterion) {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../assets/leg.urdf");
    let config = LegConfig {
        initial_q: vec![
            ("ankle".into(), 0.35),
            ("knee".into(), -1.6),
            ("hip".into(), 1.4),
        ],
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
    let controller = match Balance::for_leg(&leg) {
        Ok(balance) => BalanceController {
            balance,
            servo: Servo {
                kp: 3000.0,
                kd: 150.0,
                effort_limit_nm: 500.0,
            },
        },
        Err(e) => panic!("{e}"),
    };
    // Stand-ins for actuators: state-dependent torques about each joint's rest angle.
    let mut knee_plugin = |s: &JointState| 60.0 + 200.0 * (-1.6 - s.q_rad) - 20.0 * s.qdot_rad_s;
    let mut ankle_plugin = |s: &JointState| -26.0 + 300.0 * (0.35 - s.q_rad) - 20.0 * s.qdot_rad_s;
    c.bench_function("leg step: 2 plugins + balance controller", |b| {
        b.iter(|| {
            let (hip_tau, _) = controller.torque(&leg);
            let hip = controller.balance.hip;
            let applied = leg.step_with_plugins(
                &mut [(knee, &mut knee_plugin), (ankle, &mut ankle_plugin)],
                &[(hip, hip_tau)],
            );
            black_box(applied)
        })
    });
}

criterion_group!(benches, step);
criterion_main!(benches);
