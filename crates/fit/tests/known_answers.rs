//! trainbr against problems with known answers.

use softleg_bench::rng::SeededRng;
use softleg_fit::evaluate::metrics;
use softleg_fit::{Dataset, Regularization, StopReason, TrainConfig, train};

fn names(list: &[&str]) -> Vec<(String, String)> {
    list.iter()
        .map(|n| (n.to_string(), "1".to_string()))
        .collect()
}

#[test]
fn a_noiseless_linear_target_is_fitted_to_machine_precision() {
    // y = 0.3 a - 0.7 b + 0.1, learned by a net with no hidden layer: exactly representable,
    // so the evidence drives beta up and the regularization away, and the error to round-off.
    let mut rng = SeededRng::new(1);
    let (mut x, mut t) = (vec![], vec![]);
    for _ in 0..50 {
        let (a, b) = (rng.symmetric(2.0), 5.0 + rng.symmetric(3.0));
        x.extend([a, b]);
        t.push(0.3 * a - 0.7 * b + 0.1);
    }
    let data = Dataset {
        inputs: names(&["a", "b"]),
        targets: names(&["y"]),
        x,
        t,
    };
    let config = TrainConfig {
        hidden: vec![],
        restarts: 1,
        ..TrainConfig::default()
    };
    let fit = train(&data, &config).unwrap();
    let m = metrics(&fit.net, &data).unwrap();
    assert!(m.max_abs_error < 1e-9, "max error {:e}", m.max_abs_error);
    assert!(m.mse < 1e-20, "mse {:e}", m.mse);
    // Three parameters, all of them needed.
    assert!(
        (fit.kept.gamma - 3.0).abs() < 1e-3,
        "gamma {}",
        fit.kept.gamma
    );
}

#[test]
fn on_a_noisy_curve_bayesian_regularization_uses_few_parameters_and_beats_plain_lm() {
    // 30 noisy samples of sin(2.5 x) against a 61-parameter net: plain Levenberg-Marquardt
    // chases the noise; trainbr's evidence keeps the effective parameters few.
    let mut rng = SeededRng::new(2);
    let truth = |x: f64| (2.5 * x).sin();
    let (mut x, mut t) = (vec![], vec![]);
    for k in 0..30 {
        let xi = -1.0 + 2.0 * k as f64 / 29.0;
        x.push(xi);
        t.push(truth(xi) + 0.1 * rng.normal());
    }
    let train_set = Dataset {
        inputs: names(&["x"]),
        targets: names(&["y"]),
        x,
        t,
    };
    // Held out: between the training points, noiseless.
    let hx: Vec<f64> = (0..200)
        .map(|k| -0.99 + 1.98 * (k as f64 + 0.5) / 200.0)
        .collect();
    let held = Dataset {
        inputs: names(&["x"]),
        targets: names(&["y"]),
        t: hx.iter().map(|&v| truth(v)).collect(),
        x: hx,
    };
    let base = TrainConfig {
        hidden: vec![20],
        restarts: 1,
        epochs: 1000,
        seed: 4,
        ..TrainConfig::default()
    };
    let br = train(&train_set, &base).unwrap();
    let lm = train(
        &train_set,
        &TrainConfig {
            regularization: Regularization::None,
            ..base.clone()
        },
    )
    .unwrap();
    assert_eq!(br.parameters, 61);
    assert!(
        br.kept.gamma < 0.5 * br.parameters as f64,
        "gamma {} of {}",
        br.kept.gamma,
        br.parameters
    );
    assert!(
        br.kept.gamma > 3.0,
        "a sine needs a few parameters: gamma {}",
        br.kept.gamma
    );
    let (br_mse, lm_mse) = (
        metrics(&br.net, &held).unwrap().mse,
        metrics(&lm.net, &held).unwrap().mse,
    );
    let lm_train = metrics(&lm.net, &train_set).unwrap().mse;
    println!(
        "held-out MSE: trainbr {br_mse:.5}, trainlm {lm_mse:.5} (trainlm's training MSE {lm_train:.5})"
    );
    assert!(
        lm_train < 0.005,
        "plain LM should fit the noise: training MSE {lm_train}"
    );
    assert!(
        br_mse < 0.5 * lm_mse,
        "trainbr {br_mse} should clearly beat trainlm {lm_mse}"
    );
    // Close to the truth: the noise variance is 0.01.
    assert!(br_mse < 0.005, "{br_mse}");
}

#[test]
fn the_same_data_and_seed_give_the_same_net() {
    let mut rng = SeededRng::new(3);
    let (mut x, mut t) = (vec![], vec![]);
    for _ in 0..40 {
        let (a, b) = (rng.uniform(), rng.uniform());
        x.extend([a, b]);
        t.push((3.0 * a).tanh() + b * b + 0.01 * rng.normal());
    }
    let data = Dataset {
        inputs: names(&["a", "b"]),
        targets: names(&["y"]),
        x,
        t,
    };
    let config = TrainConfig {
        hidden: vec![5],
        restarts: 3,
        epochs: 300,
        ..TrainConfig::default()
    };
    let (f1, f2) = (
        train(&data, &config).unwrap(),
        train(&data, &config).unwrap(),
    );
    assert_eq!(f1.net, f2.net);
    assert_eq!(f1.restarts, f2.restarts);
    let other = train(&data, &TrainConfig { seed: 9, ..config }).unwrap();
    assert_ne!(other.net, f1.net);
}

#[test]
fn stopping_rules_are_honoured() {
    let data = Dataset {
        inputs: names(&["x"]),
        targets: names(&["y"]),
        x: vec![0.0, 0.5, 1.0],
        t: vec![0.0, 0.4, 1.1],
    };
    let fit = train(
        &data,
        &TrainConfig {
            hidden: vec![2],
            restarts: 1,
            epochs: 3,
            ..TrainConfig::default()
        },
    )
    .unwrap();
    assert!(fit.kept.epochs <= 3);
    assert!(fit.kept.stop == StopReason::EpochLimit || fit.kept.epochs < 3);
    let err = train(
        &Dataset {
            t: vec![1.0, 1.0, 1.0],
            ..data.clone()
        },
        &TrainConfig::default(),
    )
    .unwrap_err();
    assert!(err.to_string().contains("constant"), "{err}");
    let err = train(
        &data,
        &TrainConfig {
            hidden: vec![0],
            ..TrainConfig::default()
        },
    )
    .unwrap_err();
    assert!(err.to_string().contains("hidden"), "{err}");
}

#[test]
fn a_two_input_net_carries_the_hull_of_its_training_inputs_and_inputs_on_a_line_are_refused() {
    // The corners of [0, 1] x [10, 20], its centre and an edge's midpoint.
    let x = vec![
        0.0, 10.0, 1.0, 10.0, 1.0, 20.0, 0.0, 20.0, 0.5, 15.0, 0.5, 10.0,
    ];
    let t: Vec<f64> = x.chunks(2).map(|r| r[0] + 0.1 * r[1]).collect();
    let data = Dataset {
        inputs: names(&["a", "b"]),
        targets: names(&["y"]),
        x,
        t,
    };
    let config = TrainConfig {
        hidden: vec![],
        restarts: 1,
        epochs: 5,
        ..TrainConfig::default()
    };
    let fit = train(&data, &config).unwrap();
    let hull = fit.net.hull().unwrap();
    assert_eq!(
        hull.vertices(),
        &[[0.0, 10.0], [1.0, 10.0], [1.0, 20.0], [0.0, 20.0]]
    );
    // One input: no hull.
    let one = Dataset {
        inputs: names(&["a"]),
        x: vec![0.0, 0.5, 1.0],
        t: vec![0.0, 0.4, 1.1],
        ..data.clone()
    };
    assert!(train(&one, &config).unwrap().net.hull().is_none());
    // Inputs on one line have a box but no area: refused before training.
    let line = Dataset {
        x: vec![
            0.0, 10.0, 0.5, 15.0, 1.0, 20.0, 0.25, 12.5, 0.75, 17.5, 0.1, 11.0,
        ],
        ..data
    };
    let err = train(&line, &config).unwrap_err();
    assert!(
        err.to_string()
            .contains("the inputs [\"a\", \"b\"] have no convex hull"),
        "{err}"
    );
}
