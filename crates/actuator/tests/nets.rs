//! The net plant's inversions (relief mass, free mass) on linear nets with known roots, and the
//! check that each net given to the plant or the estimator is the one its role needs.

use std::sync::Arc;

use softleg_actuator::{Estimator, Plant, PlantModel, Prediction, SensorErrors};
use softleg_bench::GasConditions;
use softleg_nets::{Activation, Layer, Net, OutsidePolicy, Signal};

/// A net with no hidden layer whose output, in its own scaling, is the first input's
/// scaled value plus `bias`: on a mass range of 0..4 g, `out = min + (m / 4 + bias / 2) span`.
fn linear_net(inputs: [&str; 2], output: &str, out_range: [f64; 2], bias: f64) -> Arc<Net> {
    let ins = vec![
        Signal::new(inputs[0], "", 0.0, 4.0),
        Signal::new(inputs[1], "", 0.0, 180.0),
    ];
    let outs = vec![Signal::new(output, "", out_range[0], out_range[1])];
    let layer = Layer {
        inputs: 2,
        outputs: 1,
        weights: vec![1.0, 0.0],
        biases: vec![bias],
        activation: Activation::Linear,
    };
    Arc::new(Net::new(ins, outs, vec![layer]).unwrap_or_else(|e| panic!("{e}")))
}

/// Net_A: 25 kPa per gram. Net_B: `5 m - 10 (1 - b)` N m, zero at `2 (1 - b)` g.
fn plant(torque_bias: f64) -> Plant {
    let model = PlantModel::Nets {
        net_a: linear_net(["mass_g", "angle_deg"], "pressure_kpa", [0.0, 100.0], 0.0),
        net_b: linear_net(
            ["mass_g", "pressure_kpa"],
            "torque_nm",
            [-10.0, 10.0],
            torque_bias,
        ),
    };
    Plant::new(
        model,
        GasConditions::default(),
        OutsidePolicy::Flag,
        Prediction::Direct,
    )
    .unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn the_relief_mass_inverts_net_a_and_clamps_to_the_box_and_the_mass() {
    let p = plant(0.0);
    let theta = 1.0;
    let close = |a: f64, b: f64| (a - b).abs() < 1e-15;
    assert!(close(
        p.mass_at_pressure_kg(theta, 50e3, 5e-3).unwrap(),
        2e-3
    ));
    // Below the pressure of the box's lightest mass: that mass.
    assert_eq!(p.mass_at_pressure_kg(theta, -1e3, 5e-3).unwrap(), 0.0);
    // Above the pressure at the mass held now (3 g, 75 kPa): the mass held.
    assert_eq!(p.mass_at_pressure_kg(theta, 90e3, 3e-3).unwrap(), 3e-3);
}

#[test]
fn the_free_mass_is_where_net_b_gives_no_torque_or_an_error_naming_the_range() {
    let close = |a: f64, b: f64| (a - b).abs() < 1e-15;
    assert!(close(plant(0.0).free_mass_kg(1.0).unwrap(), 2e-3));
    assert!(close(plant(0.5).free_mass_kg(1.0).unwrap(), 1e-3));
    // 5 m + 10 > 0 over the whole box: no free state.
    let e = plant(2.0).free_mass_kg(1.0).unwrap_err().to_string();
    assert!(
        e.contains("no free (zero-torque) state") && e.contains("0.000..4.000 g"),
        "{e}"
    );
}

#[test]
fn a_net_in_the_wrong_role_is_named_with_both_shapes() {
    let net_a = linear_net(["mass_g", "angle_deg"], "pressure_kpa", [0.0, 100.0], 0.0);
    let net_b = linear_net(["mass_g", "pressure_kpa"], "torque_nm", [-10.0, 10.0], 0.0);
    let swapped = PlantModel::Nets {
        net_a: Arc::clone(&net_b),
        net_b: Arc::clone(&net_a),
    };
    let gas = GasConditions::default();
    let e = Plant::new(swapped, gas, OutsidePolicy::Flag, Prediction::Direct).unwrap_err();
    assert_eq!(
        e.to_string(),
        r#"Net_A must map ["mass_g", "angle_deg"] to ["pressure_kpa"], this one maps ["mass_g", "pressure_kpa"] to ["torque_nm"]"#
    );
    let estimator = |net_c: &Arc<Net>, net_b: &Arc<Net>| {
        let (c, b) = (Arc::clone(net_c), Arc::clone(net_b));
        Estimator::new(
            c,
            b,
            1e-3,
            298.15,
            101_325.0,
            SensorErrors::default(),
            OutsidePolicy::Flag,
            0,
        )
    };
    let e = estimator(&net_b, &net_b).unwrap_err().to_string();
    assert!(
        e.starts_with(r#"Net_C must map ["mass_g", "pressure_kpa"] to ["angle_deg"]"#),
        "{e}"
    );
    let net_c = linear_net(["mass_g", "pressure_kpa"], "angle_deg", [0.0, 180.0], 0.0);
    assert!(estimator(&net_c, &net_b).is_ok());
    let e = estimator(&net_c, &net_a).unwrap_err().to_string();
    assert!(
        e.starts_with(r#"Net_B must map ["mass_g", "pressure_kpa"] to ["torque_nm"]"#),
        "{e}"
    );
}
