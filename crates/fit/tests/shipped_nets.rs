//! The nets shipped in assets/nets/, on the bench data they were fitted to (assets/bench/):
//! the held-out target and the trends, with no training at all.

// Helpers load fixed, valid fixtures: a failure there should fail the test loudly.
#![allow(clippy::unwrap_used)]

use std::path::PathBuf;

use softleg_bench::BenchLog;
use softleg_fit::evaluate::{check_trends, metrics};
use softleg_fit::paper::{PAPER_NETS, Quantity, dataset, inputs_for};
use softleg_nets::{Net, NetFile};

fn assets() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../assets")
}

fn shipped(name: &str) -> (NetFile, Net) {
    NetFile::load(&assets().join("nets").join(format!("{name}.json"))).unwrap()
}

fn bench_log() -> BenchLog {
    BenchLog::read_csv(&assets().join("bench/bench.csv")).unwrap()
}

#[test]
fn held_out_r_squared_is_at_least_0_999_for_nets_a_b_c() {
    let log = bench_log();
    for spec in &PAPER_NETS[..3] {
        let (file, net) = shipped(spec.name);
        let training = file.training.as_ref().unwrap();
        // Every 5th sample was held out of training (FitAllConfig::holdout_every = 5).
        let held = dataset(&log, spec.inputs, spec.outputs).select(|r| r % 5 == 4);
        assert_eq!(held.rows() + training.training_rows, log.rows.len());
        let m = metrics(&net, &held).unwrap();
        println!(
            "{}: held-out MSE {:.4}, R2 {:.5}, max error {:.3}",
            spec.name, m.mse, m.r2, m.max_abs_error
        );
        assert!(m.r2 >= 0.999, "{}: held-out R2 {}", spec.name, m.r2);
    }
}

#[test]
fn every_shipped_net_follows_the_physical_trends_over_the_feasible_box() {
    for spec in &PAPER_NETS {
        let (_, net) = shipped(spec.name);
        let mono = check_trends(&net, spec.inputs, spec.outputs, spec.trends).unwrap();
        assert!(
            mono.points > 5_000,
            "{}: only {} grid points inside the box",
            spec.name,
            mono.points
        );
        for t in &mono.trends {
            // Net_D (522 weights on its 150-row budget) is not used at run time and is held to
            // fewer than 1 % of its checks; the three nets a run evaluates to none.
            let allowed = if spec.name == "net_d" {
                t.checked / 100
            } else {
                0
            };
            assert!(
                t.violations <= allowed,
                "{}: {:?} fails {} times of {}, at {:?}",
                spec.name,
                t.trend,
                t.violations,
                t.checked,
                t.worst
            );
        }
    }
}

#[test]
fn a_wrong_trend_is_caught() {
    // The check can fail: Net_A's pressure falls with angle, so claiming it rises must fail.
    let (_, net) = shipped("net_a");
    let wrong = [softleg_fit::paper::Trend {
        output: Quantity::Pressure,
        input: Quantity::Angle,
        sign: 1,
    }];
    let mono = check_trends(
        &net,
        &[Quantity::Mass, Quantity::Angle],
        &[Quantity::Pressure],
        &wrong,
    )
    .unwrap();
    assert!(mono.trends[0].violations > mono.trends[0].checked / 2);
    assert!(!mono.holds());
}

#[test]
fn temperature_becomes_an_input_only_above_the_threshold() {
    let mut log = bench_log();
    let spec = &PAPER_NETS[0];
    assert_eq!(
        inputs_for(spec, &log, 2.0),
        vec![Quantity::Mass, Quantity::Angle],
        "the shipped data spans about 1 K"
    );
    let n = log.rows.len() as f64;
    for (k, row) in log.rows.iter_mut().enumerate() {
        row.temp_c = 24.0 + 3.0 * k as f64 / n; // a 3 K drift
    }
    assert_eq!(
        inputs_for(spec, &log, 2.0),
        vec![Quantity::Mass, Quantity::Angle, Quantity::Temperature]
    );
    assert_eq!(
        inputs_for(spec, &log, 5.0),
        vec![Quantity::Mass, Quantity::Angle]
    );
}
