//! Training speed on the shipped bench data set (assets/bench/bench.csv), default settings
//! (3 restarts, up to 3000 epochs; Net_D on its row budget, as `softleg fit` trains it). Goals
//! on a 2-core machine: Net_D in at most 60 s. Net_A + Net_B + Net_C had a goal of 1 s together
//! on the paper's 128-row session; the shipped session gives them 1,081 training rows.

use std::hint::black_box;
use std::path::PathBuf;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use softleg_bench::BenchLog;
use softleg_fit::paper::{PAPER_NETS, dataset};
use softleg_fit::{Dataset, FitAllConfig, TrainConfig, train};

fn training_sets() -> Vec<(Dataset, TrainConfig)> {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../assets/bench/bench.csv");
    let log = match BenchLog::read_csv(&path) {
        Ok(log) => log,
        Err(e) => panic!("benchmark needs the shipped bench data: {e}"),
    };
    let fit_all = FitAllConfig::default();
    PAPER_NETS
        .iter()
        .map(|spec| {
            let data = fit_all.within_budget(
                spec,
                dataset(&log, spec.inputs, spec.outputs).select(|r| !fit_all.holds_out(r)),
            );
            (
                data,
                TrainConfig {
                    hidden: spec.hidden.to_vec(),
                    ..TrainConfig::default()
                },
            )
        })
        .collect()
}

fn fit(c: &mut Criterion) {
    let sets = training_sets();
    let mut group = c.benchmark_group("train");
    group.sample_size(10);
    group.measurement_time(Duration::from_secs(20));
    group.bench_function("net_a + net_b + net_c", |b| {
        b.iter(|| {
            for (data, config) in &sets[..3] {
                black_box(train(data, config).ok());
            }
        })
    });
    group.measurement_time(Duration::from_secs(300));
    group.bench_function("net_d", |b| {
        b.iter(|| black_box(train(&sets[3].0, &sets[3].1).ok()))
    });
    group.finish();
}

criterion_group!(benches, fit);
criterion_main!(benches);
