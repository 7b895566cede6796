//! Evaluation against hand computation, the confidence-box guard, and model-file validation.

// Helpers load fixed, valid fixtures: a failure there should fail the test loudly.
#![allow(clippy::unwrap_used)]

use softleg_nets::{
    Activation, Hull, HullError, Layer, Net, NetError, NetFile, OutOfBoxCount, OutsidePolicy,
    Signal,
};

/// A 2-2-1 net over inputs a in [0, 4], b in [10, 20] and output y in [-5, 5].
fn small() -> Net {
    Net::new(
        vec![
            Signal::new("a", "1", 0.0, 4.0),
            Signal::new("b", "1", 10.0, 20.0),
        ],
        vec![Signal::new("y", "1", -5.0, 5.0)],
        vec![
            Layer {
                inputs: 2,
                outputs: 2,
                weights: vec![0.5, -1.0, 2.0, 0.25],
                biases: vec![0.1, -0.3],
                activation: Activation::Tansig,
            },
            Layer {
                inputs: 2,
                outputs: 1,
                weights: vec![1.5, -0.7],
                biases: vec![0.2],
                activation: Activation::Linear,
            },
        ],
    )
    .unwrap()
}

/// The same computation written out by hand, with the standard library's tanh.
fn by_hand(a: f64, b: f64) -> f64 {
    let (xa, xb) = ((a - 0.0) * 2.0 / 4.0 - 1.0, (b - 10.0) * 2.0 / 10.0 - 1.0);
    let h1 = (0.5 * xa - 1.0 * xb + 0.1).tanh();
    let h2 = (2.0 * xa + 0.25 * xb - 0.3).tanh();
    let yn = 1.5 * h1 - 0.7 * h2 + 0.2;
    (yn + 1.0) * 10.0 / 2.0 - 5.0
}

#[test]
fn evaluation_matches_the_formula_written_out() {
    let net = small();
    for (a, b) in [(0.0, 10.0), (1.3, 17.2), (4.0, 20.0), (2.2, 11.1)] {
        let y = net.eval1(&[a, b]).unwrap();
        assert!(
            (y - by_hand(a, b)).abs() < 1e-12,
            "{a}, {b}: {y} vs {}",
            by_hand(a, b)
        );
    }
    assert_eq!(net.parameter_count(), 9);
    assert!(matches!(
        net.eval1(&[1.0]),
        Err(NetError::Shape {
            expected: 2,
            got: 1,
            ..
        })
    ));
}

#[test]
fn the_guard_clamps_flags_or_refuses_and_counts() {
    let net = small();
    let mut count = OutOfBoxCount::default();
    let mut y = [0.0];
    net.eval_guarded(&[1.0, 15.0], &mut y, OutsidePolicy::Error, &mut count)
        .unwrap();
    assert_eq!(
        count,
        OutOfBoxCount {
            evaluations: 1,
            outside: 0,
            hull_evaluations: 0,
            outside_hull: 0,
        }
    );
    // Clamp: evaluated at the edge of the box.
    net.eval_guarded(&[9.0, 15.0], &mut y, OutsidePolicy::Clamp, &mut count)
        .unwrap();
    assert!((y[0] - by_hand(4.0, 15.0)).abs() < 1e-12);
    // Flag: extrapolated as given.
    net.eval_guarded(&[9.0, 15.0], &mut y, OutsidePolicy::Flag, &mut count)
        .unwrap();
    assert!((y[0] - by_hand(9.0, 15.0)).abs() < 1e-12);
    // Error: names the input.
    let err = net
        .eval_guarded(&[1.0, 25.0], &mut y, OutsidePolicy::Error, &mut count)
        .unwrap_err();
    assert!(err.to_string().contains("input b = 25"), "{err}");
    assert_eq!(
        count,
        OutOfBoxCount {
            evaluations: 4,
            outside: 3,
            // `small` has no hull: nothing is counted against one.
            hull_evaluations: 0,
            outside_hull: 0,
        }
    );
    // NaN is never quietly clamped.
    assert!(
        net.eval_guarded(&[f64::NAN, 15.0], &mut y, OutsidePolicy::Clamp, &mut count)
            .is_err()
    );
}

#[test]
fn model_files_round_trip_and_bad_ones_are_named() {
    let net = small();
    let file = NetFile::new("small", "a test net", &net, None);
    let text = file.to_json().unwrap();
    let (back, net2) = NetFile::parse(&text, "small.json").unwrap();
    assert_eq!(back, file);
    assert_eq!(net2, net);
    assert_eq!(
        NetFile::new("small", "a test net", &net2, None)
            .to_json()
            .unwrap(),
        text,
        "same net, same bytes"
    );

    let cases = [
        (
            text.replacen("\"format_version\": 1", "\"format_version\": 7", 1),
            "format_version 7",
        ),
        (
            text.replacen("0.25", "0.25, 3.0", 1),
            "layer 1 has 5 weights, expected 4",
        ),
        (
            text.replacen(
                "\"inputs\": 2,\n      \"outputs\": 1",
                "\"inputs\": 3,\n      \"outputs\": 1",
                1,
            ),
            "layer 2 takes 3 inputs",
        ),
        (
            text.replacen("\"max\": 4.0", "\"max\": -4.0", 1),
            "input a: range",
        ),
        (
            text.replacen(
                "\"name\": \"small\"",
                "\"name\": \"small\", \"colour\": 1",
                1,
            ),
            "unknown field",
        ),
        (text.replacen("\"tansig\"", "\"relu\"", 1), "relu"),
        ("{ not json".to_string(), "small.json"),
    ];
    for (bad, expected) in cases {
        let err =
            softleg_units::toml_file::one_line(&NetFile::parse(&bad, "small.json").unwrap_err());
        assert!(err.starts_with("small.json: "), "{err}");
        assert!(err.contains(expected), "expected '{expected}' in: {err}");
    }
    let err = NetFile::load(std::path::Path::new("/no/such/net.json"))
        .unwrap_err()
        .to_string();
    assert!(err.contains("/no/such/net.json"), "{err}");
}

#[test]
fn a_net_in_the_wrong_role_is_refused_with_both_shapes() {
    let net = small();
    assert!(net.expect_shape(&["a", "b"], &["y"], "Net_S").is_ok());
    for (inputs, outputs) in [
        (&["b", "a"][..], &["y"][..]),
        (&["a"][..], &["y"][..]),
        (&["a", "b"][..], &["z"][..]),
        (&["a", "b"][..], &["y", "z"][..]),
    ] {
        let e = net.expect_shape(inputs, outputs, "Net_S").unwrap_err();
        let NetError::WrongSignals {
            net: role,
            expected_inputs,
            expected_outputs,
            inputs: have_in,
            outputs: have_out,
        } = &e
        else {
            panic!("not WrongSignals: {e:?}");
        };
        assert_eq!(role, "Net_S");
        assert_eq!(
            (expected_inputs, expected_outputs),
            (&to_strings(inputs), &to_strings(outputs))
        );
        assert_eq!(
            (have_in, have_out),
            (&to_strings(&["a", "b"]), &to_strings(&["y"]))
        );
        assert_eq!(
            e.to_string(),
            format!(
                "Net_S must map {inputs:?} to {outputs:?}, this one maps [\"a\", \"b\"] to [\"y\"]"
            )
        );
    }
}

/// `small` with the triangle below its box's diagonal: a in [0, 4], b from 10 up to 10 + 2.5 a.
fn small_with_hull() -> Net {
    let hull = Hull::from_points(&[[0.0, 10.0], [4.0, 10.0], [4.0, 20.0]]).unwrap();
    small().with_hull(hull).unwrap()
}

#[test]
fn the_hull_is_counted_beside_the_box_and_the_policy_acts_on_the_box_only() {
    let net = small_with_hull();
    let mut count = OutOfBoxCount::default();
    let mut y = [0.0];
    // Inside both.
    net.eval_guarded(&[3.0, 11.0], &mut y, OutsidePolicy::Error, &mut count)
        .unwrap();
    // Inside the box, above the diagonal: outside the hull, and not refused.
    net.eval_guarded(&[1.0, 18.0], &mut y, OutsidePolicy::Error, &mut count)
        .unwrap();
    assert!(
        (y[0] - by_hand(1.0, 18.0)).abs() < 1e-12,
        "evaluated as given"
    );
    // Outside both: clamped to the box as before.
    net.eval_guarded(&[9.0, 15.0], &mut y, OutsidePolicy::Clamp, &mut count)
        .unwrap();
    assert!((y[0] - by_hand(4.0, 15.0)).abs() < 1e-12);
    // A training point on the hull's edge is inside.
    net.eval_guarded(&[2.0, 15.0], &mut y, OutsidePolicy::Error, &mut count)
        .unwrap();
    assert_eq!(
        count,
        OutOfBoxCount {
            evaluations: 4,
            outside: 1,
            hull_evaluations: 4,
            outside_hull: 2,
        }
    );
}

#[test]
fn a_hull_must_fit_its_net() {
    let one_input = Net::new(
        vec![Signal::new("x", "1", 0.0, 1.0)],
        vec![Signal::new("y", "1", 0.0, 1.0)],
        vec![Layer {
            inputs: 1,
            outputs: 1,
            weights: vec![1.0],
            biases: vec![0.0],
            activation: Activation::Linear,
        }],
    )
    .unwrap();
    let triangle = Hull::from_points(&[[0.0, 10.0], [1.0, 10.0], [1.0, 11.0]]).unwrap();
    assert!(matches!(
        one_input.with_hull(triangle.clone()),
        Err(NetError::HullInputs { inputs: 1 })
    ));
    assert!(small().with_hull(triangle).is_ok());
    let wide = Hull::from_points(&[[0.0, 10.0], [5.0, 10.0], [4.0, 20.0]]).unwrap();
    let err = small().with_hull(wide).unwrap_err();
    assert_eq!(
        err.to_string(),
        "hull: vertex 1 has a = 5, outside the confidence box [0, 4]"
    );
    assert!(small().hull().is_none());
}

#[test]
fn a_hull_round_trips_through_the_file_and_a_file_without_one_still_loads() {
    let net = small_with_hull();
    let file = NetFile::new("small", "a test net", &net, None);
    let text = file.to_json().unwrap();
    assert!(text.contains("\"hull\""), "{text}");
    let (back, net2) = NetFile::parse(&text, "small.json").unwrap();
    assert_eq!((back, &net2), (file, &net));
    assert_eq!(
        net2.hull().map(Hull::vertices),
        Some(&[[0.0, 10.0], [4.0, 10.0], [4.0, 20.0]][..])
    );
    // Written without a hull, the file has no such field, as before there was one.
    let plain = NetFile::new("small", "a test net", &small(), None)
        .to_json()
        .unwrap();
    assert!(!plain.contains("hull"), "{plain}");
    assert!(
        NetFile::parse(&plain, "small.json")
            .unwrap()
            .1
            .hull()
            .is_none()
    );
    // Bad hulls are named by file and field.
    let hull_text = |vertices: &str| {
        plain.replacen(
            "\"inputs\": [",
            &format!("\"hull\": {vertices},\n  \"inputs\": ["),
            1,
        )
    };
    assert!(NetFile::parse(&hull_text("[[0, 10], [4, 10], [4, 20]]"), "small.json").is_ok());
    let cases = [
        (
            "[[0, 10], [4, 20], [4, 10]]",
            "small.json: hull: vertex 0 (0, 10) does not turn counter-clockwise",
        ),
        (
            "[[0, 10], [4, 10]]",
            "small.json: hull: 2 vertices: a hull has at least 3",
        ),
        (
            "[[0, 10], [4, 10], [4, 30]]",
            "small.json: hull: vertex 2 has b = 30, outside",
        ),
        (
            "[[0, 10], [4, 10], [4]]",
            "small.json: not a net model file",
        ),
    ];
    for (vertices, expected) in cases {
        let bad = hull_text(vertices);
        let err =
            softleg_units::toml_file::one_line(&NetFile::parse(&bad, "small.json").unwrap_err());
        assert!(err.starts_with(expected), "expected '{expected}' in: {err}");
    }
    assert!(matches!(
        Hull::from_vertices(&[[0.0, 10.0], [4.0, 10.0]]),
        Err(HullError::TooFewVertices { vertices: 2 })
    ));
}

fn to_strings(names: &[&str]) -> Vec<String> {
    names.iter().map(|s| s.to_string()).collect()
}
