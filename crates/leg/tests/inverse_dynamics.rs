//! The planar inverse dynamics of `planar/mod.rs` (from the URDF alone, in `f64`) checked
//! against itself (Newton-Euler against the Lagrangian pieces, energy under RK4) and against the
//! Rapier multibody (holding torques, one step from rest, torques over a moving step).

// Fixtures (the shipped URDF, fixed postures) are valid: failing to load one fails the test.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod planar;

use std::f64::consts::PI;
use std::path::PathBuf;

use planar::PlanarChain;
use softleg_leg::{JointId, Leg, LegConfig, parse_urdf, read_urdf, statics};
use softleg_units::Positive;

const G: f64 = 9.81;

fn urdf_path() -> PathBuf {
    PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../assets/leg.urdf"
    ))
}

fn chain() -> PlanarChain {
    PlanarChain::new(&read_urdf(&urdf_path()).unwrap()).unwrap()
}

/// A Rapier leg without joint limits (a stop would otherwise act) and its joints in the chain's
/// order.
fn rapier_leg(chain: &PlanarChain, dt_s: f64, initial_q: &[f64]) -> (Leg, Vec<JointId>) {
    let config = LegConfig {
        limits: false,
        dt_s: Positive::new(dt_s).unwrap(),
        gravity_m_s2: softleg_units::Finite::new(G).unwrap(),
        initial_q: chain
            .joint_names()
            .iter()
            .zip(initial_q)
            .map(|(n, q)| ((*n).to_string(), *q))
            .collect(),
        ..LegConfig::default()
    };
    let leg = Leg::from_urdf_file(&urdf_path(), &config).unwrap();
    let ids = chain
        .joint_names()
        .iter()
        .map(|n| leg.joint(n).unwrap())
        .collect();
    (leg, ids)
}

/// The step Rapier integrates with: the configured one rounded to `f32`.
fn rapier_dt(leg: &Leg) -> f64 {
    f64::from(leg.dt_s() as f32)
}

/// Deterministic numbers in [-1, 1) (a 64-bit linear congruential generator).
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (self.0 >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
    fn vec(&mut self, scale: [f64; 3]) -> Vec<f64> {
        scale.iter().map(|s| s * self.next()).collect()
    }
}

fn max_abs(v: impl IntoIterator<Item = f64>) -> f64 {
    v.into_iter().map(f64::abs).fold(0.0, f64::max)
}

#[test]
fn the_chain_is_read_from_the_urdf_and_other_trees_are_refused() {
    let chain = chain();
    assert_eq!(chain.joint_names(), ["ankle", "knee", "hip"]);
    let l = &chain.links;
    assert_eq!(
        [l[0].link.as_str(), l[1].link.as_str(), l[2].link.as_str()],
        ["tibia", "femur", "payload"]
    );
    assert_eq!(l[2].mass_kg, 45.0);
    assert_eq!(l[1].com_xz_m, [0.0, 0.24310]);
    assert_eq!(l[0].iyy_kg_m2, 0.037628);
    assert_eq!(l[1].origin_xz_m, [0.0, 0.344]);
    let text = std::fs::read_to_string(urdf_path()).unwrap();
    let knee_axis = "<origin xyz=\"0 0 0.344\" rpy=\"0 0 0\"/>\n    <axis xyz=\"0 1 0\"/>";
    assert_eq!(text.matches(knee_axis).count(), 1);
    let cases = [
        (
            text.replace(
                knee_axis,
                "<origin xyz=\"0 0 0.344\" rpy=\"0 0 0\"/>\n    <axis xyz=\"1 0 0\"/>",
            ),
            "joint 'knee': axis",
        ),
        (
            text.replace(
                knee_axis,
                "<origin xyz=\"0 0 0.344\" rpy=\"0 0 0\"/>\n    <axis xyz=\"0 -1 0\"/>",
            ),
            "joint 'knee': axis",
        ),
        (
            text.replace(
                knee_axis,
                "<origin xyz=\"0 0 0.344\" rpy=\"0 0.1 0\"/>\n    <axis xyz=\"0 1 0\"/>",
            ),
            "joint 'knee': rpy",
        ),
        // The payload hung from the tibia beside the femur: a tree, not a chain.
        (
            text.replace(
                "<parent link=\"femur\"/>\n    <child link=\"payload\"/>",
                "<parent link=\"tibia\"/>\n    <child link=\"payload\"/>",
            ),
            "not a chain",
        ),
    ];
    for (bad, expected) in cases {
        assert_ne!(bad, text, "the edit for '{expected}' must change the URDF");
        let err = PlanarChain::new(&parse_urdf(&bad, "bad.urdf").unwrap()).unwrap_err();
        assert!(err.contains(expected), "expected '{expected}' in: {err}");
    }
}

/// `(C(q, qd) qd)_i = sum_jk (dM_ij/dq_k - dM_jk/dq_i / 2) qd_j qd_k`, the Christoffel form,
/// from central differences of the mass matrix.
fn christoffel_velocity_torques(chain: &PlanarChain, q: &[f64], qd: &[f64]) -> Vec<f64> {
    let n = chain.dofs();
    let h = 1e-5;
    let dm: Vec<nalgebra::DMatrix<f64>> = (0..n)
        .map(|k| {
            let (mut plus, mut minus) = (q.to_vec(), q.to_vec());
            plus[k] += h;
            minus[k] -= h;
            (chain.mass_matrix(&plus) - chain.mass_matrix(&minus)) / (2.0 * h)
        })
        .collect();
    (0..n)
        .map(|i| {
            let mut c = 0.0;
            for j in 0..n {
                for k in 0..n {
                    c += (dm[k][(i, j)] - 0.5 * dm[i][(j, k)]) * qd[j] * qd[k];
                }
            }
            c
        })
        .collect()
}

#[test]
fn newton_euler_agrees_with_the_lagrangian_pieces() {
    // The recursion and the Jacobian/potential formulas share no code but the poses: the
    // inertial part is M qdd, the gravity part G (itself the potential's gradient), the velocity
    // part the Christoffel terms of M, and the kinetic energy is qd^T M qd / 2.
    let chain = chain();
    let zero = [0.0; 3];
    let mut rng = Lcg(7);
    let (mut worst_m, mut worst_g, mut worst_grad, mut worst_c, mut worst_t) =
        (0.0f64, 0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for _ in 0..50 {
        let q = rng.vec([PI, PI, PI]);
        let qd = rng.vec([4.0, 4.0, 4.0]);
        let qdd = rng.vec([30.0, 30.0, 30.0]);
        let m = chain.mass_matrix(&q);
        let m_qdd = &m * nalgebra::DVector::from_column_slice(&qdd);
        let inertial = chain.inverse_dynamics(&q, &zero, &qdd, 0.0);
        let scale = max_abs(m_qdd.iter().copied());
        worst_m =
            worst_m.max(max_abs(inertial.iter().zip(m_qdd.iter()).map(|(a, b)| a - b)) / scale);

        let gravity = chain.inverse_dynamics(&q, &zero, &zero, G);
        let g = chain.gravity_torques(&q, G);
        let scale = max_abs(g.iter().copied());
        worst_g = worst_g.max(max_abs(gravity.iter().zip(&g).map(|(a, b)| a - b)) / scale);
        let h = 1e-6;
        let gradient = (0..3).map(|k| {
            let (mut plus, mut minus) = (q.clone(), q.clone());
            plus[k] += h;
            minus[k] -= h;
            (chain.potential_energy(&plus, G) - chain.potential_energy(&minus, G)) / (2.0 * h)
        });
        worst_grad = worst_grad.max(max_abs(gradient.zip(&g).map(|(a, b)| a - b)) / scale);

        let velocity = chain.inverse_dynamics(&q, &qd, &zero, 0.0);
        let christoffel = christoffel_velocity_torques(&chain, &q, &qd);
        let scale = max_abs(christoffel.iter().copied());
        worst_c =
            worst_c.max(max_abs(velocity.iter().zip(&christoffel).map(|(a, b)| a - b)) / scale);

        let qd_v = nalgebra::DVector::from_column_slice(&qd);
        let t_m = 0.5 * qd_v.dot(&(&m * &qd_v));
        worst_t = worst_t.max((chain.kinetic_energy(&q, &qd) - t_m).abs() / t_m);
        // The parts add up: the recursion is linear in qdd and in gravity.
        let all = chain.inverse_dynamics(&q, &qd, &qdd, G);
        for i in 0..3 {
            let sum = inertial[i] + gravity[i] + velocity[i];
            assert!(
                (all[i] - sum).abs() < 1e-9 * (1.0 + all[i].abs()),
                "{all:?}"
            );
        }
    }
    println!(
        "largest relative differences: M qdd {worst_m:.1e}, G {worst_g:.1e}, grad V {worst_grad:.1e}, Christoffel {worst_c:.1e}, kinetic energy {worst_t:.1e}"
    );
    assert!(worst_m < 1e-12 && worst_g < 1e-12 && worst_t < 1e-12);
    // Central differences: truncation h^2 and rounding eps/h.
    assert!(worst_grad < 1e-8 && worst_c < 1e-7);
}

/// Postures over the working range: knee -140..-5 deg, ankle 0..30 deg, hip 0..150 deg.
fn posture_grid() -> Vec<[f64; 3]> {
    let mut grid = Vec::new();
    for knee in [-140.0, -110.0, -80.0, -50.0, -20.0, -5.0] {
        for ankle in [0.0, 10.0, 20.0, 30.0] {
            for hip in [0.0, 50.0, 100.0, 150.0] {
                grid.push([ankle, knee, hip].map(|d: f64| d.to_radians()));
            }
        }
    }
    grid
}

#[test]
fn gravity_torques_match_rapiers_holding_torques() {
    // Rapier is single precision: the posture is rounded to f32, and the holding torques come
    // from velocities of about 1e-2 rad/s after one step. Allowed: 1e-3 of the torque plus
    // 0.05 N m.
    let chain = chain();
    let (mut leg, ids) = rapier_leg(&chain, 1e-3, &[0.0; 3]);
    let (mut worst, mut worst_ratio, mut worst_gravity) = (0.0f64, 0.0f64, 0.0f64);
    for q in posture_grid() {
        let posture: Vec<(JointId, f64)> = ids.iter().copied().zip(q).collect();
        let rapier = statics::holding_torques(&mut leg, &posture).unwrap();
        let planar = chain.gravity_torques(&q, G);
        for i in 0..3 {
            let d = (rapier[i] - planar[i]).abs();
            worst = worst.max(d);
            let allowed = 1e-3 * planar[i].abs() + 0.05;
            worst_ratio = worst_ratio.max(d / allowed);
            assert!(
                d <= allowed,
                "q {q:?} joint {}: Rapier {} vs planar {} N m",
                chain.joint_names()[i],
                rapier[i],
                planar[i]
            );
            // The leg's own sum of moments (gravity's torque, the negative of the holding one).
            let d = (leg.gravity_torque_nm(ids[i]) + planar[i]).abs();
            worst_gravity = worst_gravity.max(d);
            assert!(d <= 1e-3 * planar[i].abs() + 0.05, "q {q:?}: {d}");
        }
    }
    let largest = posture_grid()
        .iter()
        .map(|q| max_abs(chain.gravity_torques(q, G)))
        .fold(0.0, f64::max);
    println!(
        "{} postures, torques up to {largest:.1} N m: holding torques differ by at most {worst:.2e} N m (at most {:.0} % of the allowance); Leg::gravity_torque_nm by {worst_gravity:.2e} N m",
        posture_grid().len(),
        100.0 * worst_ratio
    );
    assert!(largest > 100.0, "the grid must load the joints: {largest}");
}

#[test]
fn one_step_from_rest_gives_the_planar_forward_dynamics() {
    // From rest the velocity after one semi-implicit step is dt times the acceleration at the
    // start (the Coriolis terms, implicit or not, vanish with the velocity), so qdot / dt is
    // Rapier's M^-1 (tau - G), to single precision. Allowed: 1e-3 of the largest acceleration
    // plus 1e-2 rad/s^2.
    let chain = chain();
    let (mut leg, ids) = rapier_leg(&chain, 1e-3, &[0.0; 3]);
    let mut rng = Lcg(11);
    let (mut worst, mut worst_ratio, mut largest) = (0.0f64, 0.0f64, 0.0f64);
    for q in posture_grid().iter().step_by(5) {
        for torques in [[0.0; 3], rng.vec([150.0, 200.0, 200.0]).try_into().unwrap()] {
            let posture: Vec<(JointId, f64)> = ids.iter().copied().zip(*q).collect();
            leg.set_posture(&posture).unwrap();
            // The state Rapier starts from (the posture rounded to f32).
            let q0: Vec<f64> = ids.iter().map(|j| leg.q(*j)).collect();
            let applied: Vec<(JointId, f64)> = ids.iter().copied().zip(torques).collect();
            leg.step(&applied);
            let dt = rapier_dt(&leg);
            let rapier: Vec<f64> = ids.iter().map(|j| leg.qdot(*j) / dt).collect();
            let planar = chain.forward_dynamics(&q0, &[0.0; 3], &torques, G).unwrap();
            let scale = max_abs(planar.iter().copied());
            let d = max_abs(rapier.iter().zip(&planar).map(|(a, b)| a - b));
            largest = largest.max(scale);
            worst = worst.max(d);
            worst_ratio = worst_ratio.max(d / scale);
            assert!(
                d <= 1e-3 * scale + 1e-2,
                "q {q:?} tau {torques:?}: Rapier {rapier:?} vs planar {planar:?} rad/s^2"
            );
        }
    }
    println!(
        "accelerations up to {largest:.1} rad/s^2: Rapier's differ by at most {worst:.2e} rad/s^2 ({worst_ratio:.1e} of the largest in its case)"
    );
    assert!(largest > 10.0, "the cases must accelerate: {largest}");
}

/// What one moving Rapier step tells about the inverse dynamics: the torque applied over it
/// and the inverse dynamics for its velocity change `(v1 - v0) / dt` at several states.
struct MovingStep {
    applied: Vec<f64>,
    /// At the mean state `((q0 + q1) / 2, (v0 + v1) / 2)`.
    at_mean: Vec<f64>,
    /// At `(q0, v0)`, the start of the step.
    at_start: Vec<f64>,
    /// At `(q0, v1)`: the angles at the start, the velocities at the end.
    at_start_angles_end_velocities: Vec<f64>,
    /// At `(q1, v1)`, the end of the step.
    at_end: Vec<f64>,
    /// The velocity terms in `at_mean` (its difference from the same at zero velocity).
    velocity_part: Vec<f64>,
    speed: f64,
}

/// Proportional and derivative gains of the drive, N m/rad and N m s/rad.
const KP: f64 = 1000.0;
const KD: f64 = 200.0;

/// Drives the leg (its own gravity compensation plus a PD on sines of a few rad/s) for `steps` steps of
/// 1 ms and, for each step after the first `settle`, the inverse dynamics from finite
/// differences of its state.
fn moving_steps(chain: &PlanarChain, steps: usize, settle: usize) -> Vec<MovingStep> {
    let (mut leg, ids) = rapier_leg(chain, 1e-3, &[0.15, -1.2, 1.05]);
    let dt = rapier_dt(&leg);
    let state = |leg: &Leg| -> (Vec<f64>, Vec<f64>) {
        (
            ids.iter().map(|j| leg.q(*j)).collect(),
            ids.iter().map(|j| leg.qdot(*j)).collect(),
        )
    };
    let mean = |a: &[f64], b: &[f64]| -> Vec<f64> {
        a.iter().zip(b).map(|(x, y)| 0.5 * (x + y)).collect()
    };
    let mut out = Vec::new();
    for n in 0..steps {
        let (q0, v0) = state(&leg);
        let t = n as f64 * dt;
        // A squat at two rates with the trunk kept near upright, rocking by 0.2 rad.
        let (ankle, knee) = (0.3 * (4.0 * t).sin(), 0.6 * (5.0 * t).sin());
        let target = [
            0.15 + ankle,
            -1.2 + knee,
            1.05 - ankle - knee + 0.2 * (6.0 * t).sin(),
        ];
        // The leg's own gravity torque, so that nothing planar goes into what is applied.
        let tau: Vec<f64> = (0..3)
            .map(|i| -leg.gravity_torque_nm(ids[i]) + KP * (target[i] - q0[i]) - KD * v0[i])
            .collect();
        let applied: Vec<(JointId, f64)> = ids.iter().copied().zip(tau.iter().copied()).collect();
        leg.step(&applied);
        let (q1, v1) = state(&leg);
        if n < settle {
            continue;
        }
        let qdd: Vec<f64> = v0.iter().zip(&v1).map(|(a, b)| (b - a) / dt).collect();
        let id = |q: &[f64], v: &[f64]| chain.inverse_dynamics(q, v, &qdd, G);
        let (qm, vm) = (mean(&q0, &q1), mean(&v0, &v1));
        let at_mean = id(&qm, &vm);
        let without_velocity = id(&qm, &[0.0; 3]);
        out.push(MovingStep {
            velocity_part: at_mean
                .iter()
                .zip(&without_velocity)
                .map(|(a, b)| a - b)
                .collect(),
            at_mean,
            at_start: id(&q0, &v0),
            at_start_angles_end_velocities: id(&q0, &v1),
            at_end: id(&q1, &v1),
            applied: tau,
            speed: max_abs(vm),
        });
    }
    out
}

/// The largest of `|a_i - b_i|` over the joints.
fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    max_abs(a.iter().zip(b).map(|(x, y)| x - y))
}

/// What is left between the torque applied over a moving step and the inverse dynamics at the
/// state Rapier's integrator evaluates, N m: single precision (velocities of a few rad/s to
/// f32, differenced over 1 ms) and the second-order terms of its linearised Coriolis terms.
fn residual_allowance_nm(tau: f64) -> f64 {
    1e-3 * tau.abs() + 0.25
}

#[test]
fn torques_over_a_moving_step_match_the_inverse_dynamics() {
    // While the leg swings at a few rad/s, the torque applied over each 1 ms step is compared
    // with the inverse dynamics for the step's velocity change. Rapier is semi-implicit: it
    // takes the angles at the start of the step and, through dt times the velocity Jacobian of
    // the Coriolis terms added to its mass matrix, the velocity terms at about the end velocity
    // (falling back to the start velocity when that would add energy). So
    // (a) at (q0, v1) the two agree to `residual_allowance_nm`;
    // (b) at the step's mean state, half a step from (q0, v1), they differ at first order in
    //     dt: allowed is half the change of the inverse dynamics over the step's change of
    //     angles (|ID(q1, v1) - ID(q0, v1)|) plus half that over its change of velocities
    //     (|ID(q0, v1) - ID(q0, v0)|), plus the residual allowance.
    // The velocity terms are far larger than either allowance, so a wrong or missing Coriolis
    // term fails.
    let chain = chain();
    let steps = moving_steps(&chain, 1500, 100);
    // Largest differences at the mean, (q0, v0), (q0, v1), (q1, v1); ratios to the allowances
    // of (b) and (a).
    let mut worst = [0.0f64; 6];
    let (mut worst_allowed, mut velocity_part, mut speed, mut torque) = (0.0f64, 0.0, 0.0, 0.0);
    for s in &steps {
        for i in 0..3 {
            let name = chain.joint_names()[i];
            let residual = residual_allowance_nm(s.applied[i]);
            let d = (s.at_start_angles_end_velocities[i] - s.applied[i]).abs();
            worst[5] = worst[5].max(d / residual);
            assert!(
                d <= residual,
                "joint {name}: applied {} N m, inverse dynamics {} N m at (q0, v1), at {} rad/s",
                s.applied[i],
                s.at_start_angles_end_velocities[i],
                s.speed
            );
            let over_angles = (s.at_end[i] - s.at_start_angles_end_velocities[i]).abs();
            let over_velocities = (s.at_start_angles_end_velocities[i] - s.at_start[i]).abs();
            let allowed = 0.5 * (over_angles + over_velocities) + residual;
            let d = (s.at_mean[i] - s.applied[i]).abs();
            assert!(
                d <= allowed,
                "joint {name}: applied {} N m, inverse dynamics {} N m at the mean state (start {}, end {}), allowed {allowed}, at {} rad/s",
                s.applied[i],
                s.at_mean[i],
                s.at_start[i],
                s.at_end[i],
                s.speed
            );
            worst[4] = worst[4].max(d / allowed);
            worst_allowed = worst_allowed.max(allowed);
        }
        worst[0] = worst[0].max(max_diff(&s.at_mean, &s.applied));
        worst[1] = worst[1].max(max_diff(&s.at_start, &s.applied));
        worst[2] = worst[2].max(max_diff(&s.at_start_angles_end_velocities, &s.applied));
        worst[3] = worst[3].max(max_diff(&s.at_end, &s.applied));
        torque = max_abs(s.applied.iter().copied()).max(torque);
        velocity_part = max_abs(s.velocity_part.iter().copied()).max(velocity_part);
        speed = s.speed.max(speed);
    }
    println!(
        "{} steps, up to {speed:.2} rad/s and {torque:.1} N m; the inverse dynamics differs from the applied torque by at most {:.3} N m at (q0, v1) ({:.0} % of its allowance), {:.3} N m at the mean state ({:.0} % of its allowance, which reached {worst_allowed:.3} N m), {:.3} N m at (q0, v0), {:.3} N m at (q1, v1); the velocity terms reach {velocity_part:.1} N m",
        steps.len(),
        worst[2],
        100.0 * worst[5],
        worst[0],
        100.0 * worst[4],
        worst[1],
        worst[3]
    );
    assert!(speed > 1.5, "the leg must move: {speed} rad/s");
    assert!(
        velocity_part > 10.0 * worst_allowed,
        "the velocity terms ({velocity_part} N m) must stand well above the allowance ({worst_allowed} N m)"
    );
}

/// Joint accelerations at `(q, qd)`.
type Acceleration<'a> = dyn Fn(&[f64], &[f64]) -> Vec<f64> + 'a;

/// One classical Runge-Kutta step of the free chain (no torque).
fn rk4(accel: &Acceleration<'_>, q: &[f64], qd: &[f64], h: f64) -> (Vec<f64>, Vec<f64>) {
    let axpy = |x: &[f64], k: f64, y: &[f64]| -> Vec<f64> {
        x.iter().zip(y).map(|(a, b)| a + k * b).collect()
    };
    let (k1q, k1v) = (qd.to_vec(), accel(q, qd));
    let (q2, v2) = (axpy(q, h / 2.0, &k1q), axpy(qd, h / 2.0, &k1v));
    let (k2q, k2v) = (v2.clone(), accel(&q2, &v2));
    let (q3, v3) = (axpy(q, h / 2.0, &k2q), axpy(qd, h / 2.0, &k2v));
    let (k3q, k3v) = (v3.clone(), accel(&q3, &v3));
    let (q4, v4) = (axpy(q, h, &k3q), axpy(qd, h, &k3v));
    let (k4q, k4v) = (v4.clone(), accel(&q4, &v4));
    let combine = |x: &[f64], k: [&[f64]; 4]| -> Vec<f64> {
        (0..x.len())
            .map(|i| x[i] + h / 6.0 * (k[0][i] + 2.0 * k[1][i] + 2.0 * k[2][i] + k[3][i]))
            .collect()
    };
    (
        combine(q, [&k1q, &k2q, &k3q, &k4q]),
        combine(qd, [&k1v, &k2v, &k3v, &k4v]),
    )
}

/// The largest drift of the swing energy over `seconds` of RK4 at 0.1 ms, relative to the
/// swing's energy above the hanging rest, and the largest speed reached.
fn swing_energy_drift(
    chain: &PlanarChain,
    accel: &Acceleration<'_>,
    seconds: f64,
) -> (f64, f64, f64) {
    let h = 1e-4;
    // Hanging from the ankle (the foot is fixed), swung and spun.
    let (mut q, mut qd) = (vec![PI - 0.6, 0.6, -0.6], vec![1.0, -2.0, 3.0]);
    let rest = chain.potential_energy(&[PI, 0.0, 0.0], G);
    let e0 = chain.energy(&q, &qd, G);
    let swing = e0 - rest;
    let (mut drift, mut speed) = (0.0f64, 0.0f64);
    for _ in 0..(seconds / h).round() as usize {
        (q, qd) = rk4(accel, &q, &qd, h);
        drift = drift.max((chain.energy(&q, &qd, G) - e0).abs());
        speed = speed.max(max_abs(qd.iter().copied()));
    }
    (drift / swing, swing, speed)
}

#[test]
fn the_free_chain_keeps_its_energy_under_rk4() {
    // With no torque the chain's energy (computed from link velocities, not from M) is
    // conserved; RK4 at 0.1 ms keeps it to far better than 1e-6, so a drift means wrong
    // dynamics. The same integration without the velocity terms (M qdd = -G) must drift.
    let chain = chain();
    let free = |q: &[f64], qd: &[f64]| chain.forward_dynamics(q, qd, &[0.0; 3], G).unwrap();
    let (drift, swing, speed) = swing_energy_drift(&chain, &free, 2.0);
    let no_coriolis = |q: &[f64], _: &[f64]| {
        let g = nalgebra::DVector::from_vec(chain.gravity_torques(q, G));
        let a = chain.mass_matrix(q).cholesky().unwrap().solve(&-g);
        a.iter().copied().collect()
    };
    let (drift_without, _, _) = swing_energy_drift(&chain, &no_coriolis, 2.0);
    println!(
        "swing energy {swing:.2} J, speeds up to {speed:.2} rad/s over 2 s: relative drift {drift:.1e}; without the velocity terms {drift_without:.1e}"
    );
    assert!(swing > 50.0 && speed > 3.0, "the swing must carry energy");
    assert!(drift < 1e-6, "relative energy drift {drift}");
    assert!(
        drift_without > 1e-2,
        "dropping the Coriolis terms must show: {drift_without}"
    );
}
