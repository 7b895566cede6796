//! softleg's side of the side-by-side speed check (`scripts/speed_vs_mujoco.py` puts MuJoCo's
//! `mj_step` beside it): the workloads of `examples/speed/workloads.rs`, each 8,000 steps of
//! 2 ms of `assets/leg.urdf`, timed by criterion.
//!
//! ```sh
//! cargo bench --bench side_by_side
//! ```
#![allow(missing_docs)]

#[path = "../examples/speed/workloads.rs"]
#[allow(dead_code)]
mod workloads;

use std::path::PathBuf;

use criterion::{Criterion, criterion_group, criterion_main};
use softleg_scenario::Condition;
use workloads::{LegAlone, one_condition, run_condition};

fn side_by_side(c: &mut Criterion) {
    let urdf = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/leg.urdf");
    let mut group = c.benchmark_group("side_by_side");
    group.sample_size(20);
    let mut leg = match LegAlone::new(&urdf) {
        Ok(leg) => leg,
        Err(e) => panic!("{e:#}"),
    };
    group.bench_function("leg_passive", |b| b.iter(|| leg.run(false).map(drop)));
    group.bench_function("leg_torque", |b| b.iter(|| leg.run(true).map(drop)));
    for (label, name, condition) in [
        ("run_no_exo", "squat_to_stand_45kg", Condition::NoExo),
        (
            "run_zero_torque",
            "squat_to_stand_45kg",
            Condition::ZeroTorque,
        ),
        ("run_assist", "squat_to_stand_45kg", Condition::Assist),
        ("run_knee_45kg", "knee_45kg", Condition::Assist),
    ] {
        let scenario = match one_condition(name, condition) {
            Ok(s) => s,
            Err(e) => panic!("{e:#}"),
        };
        group.bench_function(label, |b| b.iter(|| run_condition(&scenario)));
    }
    group.finish();
}

criterion_group!(benches, side_by_side);
criterion_main!(benches);
