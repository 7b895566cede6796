//! The shipped sweep's work, cut to 2 of its points (45 kg at the lowest and highest caps, with
//! their no-exo baseline), each after its 30 practice trials, on 2 threads: the throughput is
//! points per second, the baseline included. The whole sweep is 136 points and 17 baselines.
#![allow(missing_docs, clippy::unwrap_used)]

use criterion::{BatchSize, Criterion, Throughput, criterion_group, criterion_main};
use softleg_sweep::{Shard, Sweep, run_sweep};

const SWEEP: &str = include_str!("../../../scenarios/sweep_payload_pressure.toml");

fn sweep(c: &mut Criterion) {
    // The shipped file with its payload axis cut to two of its values: the same scenario, caps
    // and run length.
    let text = SWEEP
        .replace(
            "payload_kg = { from = 0.0, to = 120.0, steps = 17 }",
            "payload_kg = [45.0]",
        )
        .replace(
            "cap_kpa = { from = 30.0, to = 72.0, steps = 8 }",
            "cap_kpa = [30.0, 72.0]",
        );
    assert_ne!(
        text, SWEEP,
        "the bench's cut no longer matches the shipped sweep file"
    );
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios");
    let sweep = Sweep::from_text(&text, Some(&dir), "bench").unwrap();
    let mut group = c.benchmark_group("sweep");
    group.sample_size(10);
    group.throughput(Throughput::Elements(sweep.points.len() as u64));
    let scratch = std::env::temp_dir().join(format!("softleg-bench-sweep-{}", std::process::id()));
    group.bench_function("shipped_2_points_practised_2_threads", |b| {
        b.iter_batched(
            || {
                let _ = std::fs::remove_dir_all(&scratch);
            },
            |()| run_sweep(&sweep, &scratch, Shard::ALL, 2, false, &|_, _| {}).unwrap(),
            BatchSize::PerIteration,
        )
    });
    group.finish();
    let _ = std::fs::remove_dir_all(&scratch);
}

criterion_group!(benches, sweep);
criterion_main!(benches);
