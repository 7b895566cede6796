//! Forward evaluation of the shipped nets (Net_C is the sensorless estimator: goal <= 200 ns).

use std::hint::black_box;
use std::path::PathBuf;

use criterion::{Criterion, criterion_group, criterion_main};
use softleg_nets::{NetFile, OutOfBoxCount, OutsidePolicy};

fn shipped(name: &str) -> softleg_nets::Net {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../assets/nets")
        .join(format!("{name}.json"));
    match NetFile::load(&path) {
        Ok((_, net)) => net,
        Err(e) => panic!("benchmark needs the shipped nets: {e}"),
    }
}

fn eval(c: &mut Criterion) {
    for name in ["net_a", "net_b", "net_c", "net_d"] {
        let net = shipped(name);
        let mut y = vec![0.0; net.outputs().len()];
        let x = [2.1, if name == "net_a" { 60.0 } else { 23.7 }];
        c.bench_function(&format!("{name} eval_into"), |b| {
            b.iter(|| {
                net.eval_into(black_box(&x), &mut y).ok();
                black_box(y[0])
            })
        });
    }
    let net = shipped("net_c");
    let mut count = OutOfBoxCount::default();
    let mut y = [0.0];
    c.bench_function("net_c eval_guarded (clamp)", |b| {
        b.iter(|| {
            net.eval_guarded(
                black_box(&[2.1, 23.7]),
                &mut y,
                OutsidePolicy::Clamp,
                &mut count,
            )
            .ok();
            black_box(y[0])
        })
    });
}

criterion_group!(benches, eval);
criterion_main!(benches);
