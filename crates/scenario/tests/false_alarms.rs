//! The fault monitor on healthy devices: every shipped scenario, with the nets and with the
//! physical surrogate as the plant, over sensor seeds 0-99 (each run the first trial with the
//! device assisting, the person not yet used to it), must raise no detection. The test prints
//! how close the worst run came to each threshold, so that a change that narrows a margin shows
//! before it trips.
//!
//! `SOFTLEG_FALSE_ALARM_SEEDS=N` runs seeds 0..N instead of 0..100.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

use softleg_scenario::{Condition, PlantKind, Scenario, shipped};

fn seeds() -> u64 {
    std::env::var("SOFTLEG_FALSE_ALARM_SEEDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(100)
}

/// One healthy run: its name and, per actuator, its monitor's peaks, or the detection it
/// raised.
fn run(name: &str, plant: PlantKind, seed: u64) -> Vec<(String, Result<[f64; 3], String>)> {
    let mut scenario = Scenario::shipped(name).unwrap();
    scenario
        .edit(|f| {
            f.seed = seed;
            f.plant = Some(plant);
            f.protocol.conditions = vec![Condition::Assist];
            f.protocol.habituation_trials = Some(0);
        })
        .unwrap();
    let out = scenario.run().unwrap();
    let safety = out
        .summary
        .safety
        .expect("a run with the device has a safety section");
    safety
        .monitor
        .iter()
        .map(|(joint, peaks)| {
            let tag = format!("{name} {plant:?} seed {seed} {joint}");
            let result = match safety.faults.get(joint) {
                Some(f) => Err(format!(
                    "{}: {}",
                    f.kind_guess.clone().unwrap_or_default(),
                    f.why.clone().unwrap_or_default()
                )),
                None => Ok([
                    peaks.flow_ratio,
                    peaks.pressure_jump_kpa,
                    peaks.angle_past_stop_deg,
                ]),
            };
            (tag, result)
        })
        .collect()
}

#[test]
fn no_healthy_shipped_run_raises_a_fault() {
    let mut jobs = Vec::new();
    for (name, _) in shipped::SCENARIOS {
        for plant in [PlantKind::Nn, PlantKind::Bench] {
            for seed in 0..seeds() {
                jobs.push((name, plant, seed));
            }
        }
    }
    let next = AtomicUsize::new(0);
    let results = Mutex::new(Vec::new());
    std::thread::scope(|s| {
        for _ in 0..2 {
            s.spawn(|| {
                while let Some(&(name, plant, seed)) =
                    jobs.get(next.fetch_add(1, Ordering::Relaxed))
                {
                    let r = run(name, plant, seed);
                    results.lock().unwrap().extend(r);
                }
            });
        }
    });
    let results = results.into_inner().unwrap();
    let alarms: Vec<String> = results
        .iter()
        .filter_map(|(tag, r)| r.as_ref().err().map(|e| format!("{tag}: {e}")))
        .collect();
    let worst = |k: usize| {
        results
            .iter()
            .filter_map(|(tag, r)| r.as_ref().ok().map(|p| (tag, p[k])))
            .max_by(|a, b| a.1.total_cmp(&b.1))
    };
    for (k, what) in [
        (0, "flow residual / threshold"),
        (1, "pressure bend beyond the air's part, kPa"),
        (2, "estimated angle past the extension stop, deg"),
    ] {
        if let Some((tag, v)) = worst(k) {
            println!("worst {what}: {v:.3} ({tag})");
        }
    }
    assert!(
        alarms.is_empty(),
        "{} false alarms in {} healthy actuator runs: {alarms:#?}",
        alarms.len(),
        results.len()
    );
}
