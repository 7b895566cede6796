//! The placement study's axis: `layout` wears some of the base scenario's bags, shares one
//! no-exo run per payload among the layouts, and says per layout the heaviest payload the
//! person stands up with; a layout the base cannot wear is refused naming the axis.
#![allow(clippy::unwrap_used)]

use std::path::PathBuf;

use softleg_sweep::{Shard, Sweep, Table, run_sweep, summaries_by};

// The three-bag squat at 45 kg, which the person stands up with unaided, and at 60 kg, where
// unaided (and with knee and ankle bags) the hip gives up; with valves of 0.15 kg, as the
// shipped placement sweep has them.
const STUDY: &str = r#"
base = "squat_to_stand_hip_45kg"
[axes]
"actuators.*.valve.mass_kg" = [0.15]
layout = ["knee+ankle", "knee+ankle+hip"]
payload_kg = [45.0, 60.0]
"#;

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("softleg-placement-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn cell<'a>(table: &'a Table, layout: &str, payload: &str, column: &str) -> &'a str {
    table
        .rows
        .iter()
        .find(|r| {
            r.get(&table.columns, "layout") == Some(layout)
                && r.get(&table.columns, "payload_kg") == Some(payload)
        })
        .and_then(|r| r.get(&table.columns, column))
        .unwrap()
}

#[test]
fn a_hip_bag_gets_the_person_up_with_the_payload_the_hip_stops_without_it() {
    let sweep = Sweep::from_text(STUDY, None, "study.toml").unwrap();
    // The layout is device-only: one no-exo run per payload, shared by both layouts.
    assert_eq!(sweep.baselines.len(), 2);
    let dir = scratch("hip");
    let report = run_sweep(&sweep, &dir, Shard::ALL, 2, false, &|_, _| {}).unwrap();
    let t = &report.table;
    let (at45, at60) = ("45.000000", "60.000000");
    assert_eq!(cell(t, "knee+ankle", at60, "no_exo_completed"), "false");
    assert_eq!(cell(t, "knee+ankle", at60, "no_exo_limiting_joint"), "hip");
    assert_eq!(cell(t, "knee+ankle", at60, "completed"), "false");
    assert!(cell(t, "knee+ankle", at60, "failure").starts_with("hip at"));
    // With the hip bag the hip no longer stops the person: they rise at 60 kg. Holding standing
    // within 2 deg is marginal with three bags (the knee settles past it at 9 of run seeds 0-19
    // at 60 kg, seed 0 among them), so the claim is the rise's: completed, or only the knee's
    // hold missed.
    let three_at60 = cell(t, "knee+ankle+hip", at60, "failure");
    assert!(
        cell(t, "knee+ankle+hip", at60, "completed") == "true"
            || three_at60.starts_with("knee at 11.00 s: did not hold standing"),
        "{three_at60}"
    );
    // Without a hip bag the hip's peak moment is the unaided one; with it, well down.
    let hip = |layout: &str| -> f64 {
        cell(t, layout, at45, "hip_peak_reduction_pct")
            .parse()
            .unwrap()
    };
    assert!(hip("knee+ankle").abs() < 5.0 && hip("knee+ankle+hip") > 30.0);
    // The hip's columns are blank where it has no bag.
    assert_eq!(cell(t, "knee+ankle", at45, "hip_final_mass_g"), "");
    // The per-layout verdict counts completed runs only.
    let per_layout = summaries_by(t, "layout");
    assert_eq!(per_layout[0].cap_kpa, "knee+ankle");
    assert_eq!(per_layout[0].with_device.payload_kg, Some(45.0));
    assert_eq!(per_layout[0].without_device.payload_kg, Some(45.0));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_layout_the_base_cannot_wear_is_refused_naming_the_axis() {
    let text = STUDY.replace("\"knee+ankle\",", "\"knee+shoulder\",");
    let e = Sweep::from_text(&text, None, "study.toml")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("layout") && e.contains("'shoulder' has no bag"),
        "{e}"
    );
}
