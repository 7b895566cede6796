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
    // The same net with and without its hull of training inputs: what the coverage count costs.
    let with_hull = shipped("net_c");
    let without_hull = without_hull("net_c");
    for (label, net) in [("", &with_hull), (", no hull", &without_hull)] {
        let mut count = OutOfBoxCount::default();
        let mut y = [0.0];
        c.bench_function(&format!("net_c eval_guarded (clamp{label})"), |b| {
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
}

/// A shipped net with its file's hull left out.
fn without_hull(name: &str) -> softleg_nets::Net {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../assets/nets")
        .join(format!("{name}.json"));
    let text = std::fs::read_to_string(&path).unwrap_or_default();
    match NetFile::parse(&text, name).and_then(|(mut file, _)| {
        file.hull = None;
        file.to_net()
    }) {
        Ok(net) => net,
        Err(e) => panic!("benchmark needs the shipped nets: {e}"),
    }
}

criterion_group!(benches, eval);
criterion_main!(benches);
