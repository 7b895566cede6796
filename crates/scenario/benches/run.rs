//! A 16 s scenario end to end, without recording.
#![allow(missing_docs, clippy::unwrap_used)]

use criterion::{Criterion, criterion_group, criterion_main};
use softleg_scenario::{Condition, LoadMode, Scenario};
use softleg_units::Positive;

fn run(c: &mut Criterion) {
    let mut group = c.benchmark_group("scenario_16s");
    group.sample_size(20);
    for (name, load) in [
        ("knee_45kg", LoadMode::Multibody),
        ("squat_to_stand_pid_45kg", LoadMode::Multibody),
        ("knee_45kg", LoadMode::ClosedForm),
    ] {
        let mut scenario = Scenario::shipped(name).unwrap();
        scenario.edit(|f| f.load = load).unwrap();
        let label = format!("{name}/{load:?}");
        group.bench_function(label, |b| b.iter(|| scenario.run().unwrap()));
    }
    // The human wearer under torque assistance, each condition of the protocol on its own, 16 s,
    // one trial (no practice).
    for condition in [Condition::NoExo, Condition::ZeroTorque, Condition::Assist] {
        let mut scenario = Scenario::shipped("squat_to_stand_45kg").unwrap();
        scenario
            .edit(|f| {
                f.duration_s = Positive::constant(16.0);
                f.protocol.conditions = vec![condition];
                f.protocol.habituation_trials = Some(0);
            })
            .unwrap();
        let label = format!("squat_to_stand_45kg/{}", condition.key());
        group.bench_function(label, |b| {
            b.iter(|| {
                scenario
                    .run_protocol(&mut softleg_scenario::Unobserved)
                    .unwrap()
            })
        });
    }
    group.finish();
}

/// The main job's conditions one by one, as the main job runs them (11 s each) but before
/// habituation's trials (none): the project's goal is 60 ms per condition.
fn main_job_conditions(c: &mut Criterion) {
    let mut group = c.benchmark_group("main_job_condition");
    group.sample_size(20);
    for condition in [
        Condition::NoExo,
        Condition::ZeroTorque,
        Condition::AssistNaive,
        Condition::Assist,
    ] {
        let mut scenario = Scenario::shipped("squat_to_stand_45kg").unwrap();
        scenario
            .edit(|f| {
                f.protocol.conditions = vec![condition];
                f.protocol.habituation_trials = Some(0);
            })
            .unwrap();
        group.bench_function(condition.key(), |b| {
            b.iter(|| {
                scenario
                    .run_protocol(&mut softleg_scenario::Unobserved)
                    .unwrap()
            })
        });
    }
    group.finish();
}

/// The main job as shipped: four conditions, each after its 30 practice trials, on two
/// threads (the goal: 3 s).
fn main_job(c: &mut Criterion) {
    let mut group = c.benchmark_group("main_job");
    group.sample_size(10);
    let scenario = Scenario::shipped("squat_to_stand_45kg").unwrap();
    group.bench_function("squat_to_stand_45kg_practised", |b| {
        b.iter(|| {
            scenario
                .run_protocol(&mut softleg_scenario::Unobserved)
                .unwrap()
        })
    });
    group.finish();
}

criterion_group!(benches, run, main_job_conditions, main_job);
criterion_main!(benches);
