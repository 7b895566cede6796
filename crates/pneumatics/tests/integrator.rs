//! Properties of the air-mass integrator that hold whatever the implementation: exact answers
//! for constant conditions, mass conservation over a closed cycle, Eq. 5 = Eq. 32 at constant T.

use proptest::prelude::*;
use softleg_pneumatics::gas::density_kg_m3;
use softleg_pneumatics::{FlowReference, FlowSample, PneumaticsError, Thermal, integrate_mass};

const DT_S: f64 = 0.05;
const P_ATM_PA: f64 = 101_325.0;
const T_K: f64 = 298.15;

fn sample(n: usize, flow_m3_s: f64, p_gauge_pa: f64, temp_k: f64) -> FlowSample {
    FlowSample {
        time_s: n as f64 * DT_S,
        flow_m3_s,
        p_gauge_pa,
        p_atm_pa: P_ATM_PA,
        temp_k,
    }
}

fn ulp(x: f64) -> f64 {
    f64::from_bits(x.abs().to_bits() + 1) - x.abs()
}

#[test]
fn constant_flow_at_constant_pressure_gives_density_times_volume() {
    let sigma = 1.0e-3; // 1 dm³/s
    let p = 23_700.0;
    let steps = 400;
    let series: Vec<_> = (0..=steps).map(|n| sample(n, sigma, p, T_K)).collect();
    let masses = integrate_mass(
        &series,
        0.0,
        Thermal::Isothermal { temp_k: T_K },
        FlowReference::LinePressure,
    )
    .unwrap();
    let rho = density_kg_m3(P_ATM_PA + p, T_K);
    for (n, m) in masses.iter().enumerate() {
        let exact = rho * sigma * series[n].time_s;
        // Each step rounds a handful of times; allow 4 ulps of the result per step taken.
        let tolerance = 4.0 * n as f64 * ulp(exact.max(f64::MIN_POSITIVE));
        assert!((m - exact).abs() <= tolerance, "step {n}: {m} vs {exact}");
    }
    // And the answer is the textbook one: 20 s of 1 dm³/s at 125 kPa absolute, 25 °C.
    assert!(
        (masses[steps] - 0.0292536).abs() < 1e-6,
        "{}",
        masses[steps]
    );
}

#[test]
fn inflate_then_deflate_the_same_volume_returns_to_the_start_mass() {
    let start = 1.2e-3;
    let sigma = 0.8e-3;
    let p = 40_000.0;
    let series: Vec<_> = (0..=200)
        .map(|n| {
            sample(
                n,
                if n == 0 {
                    0.0
                } else if n <= 100 {
                    sigma
                } else {
                    -sigma
                },
                p,
                T_K,
            )
        })
        .collect();
    let thermal = Thermal::Measured;
    let masses = integrate_mass(&series, start, thermal, FlowReference::LinePressure).unwrap();
    let peak = masses[100];
    assert!(
        peak > start + 1e-3,
        "the cycle must actually inflate: {peak}"
    );
    let end = masses[200];
    assert!(
        ((end - start) / start).abs() < 1e-12,
        "end {end} vs start {start}"
    );
}

#[test]
fn eq5_equals_eq32_at_constant_temperature() {
    // Pressure and flow both vary; only the temperature is constant.
    let series: Vec<_> = (0..=300)
        .map(|n| {
            let t = n as f64 * DT_S;
            sample(
                n,
                1.0e-3 * (1.3 * t).sin(),
                30_000.0 * (1.0 + (0.7 * t).cos()),
                T_K,
            )
        })
        .collect();
    let eq5 = integrate_mass(
        &series,
        0.5e-3,
        Thermal::Measured,
        FlowReference::LinePressure,
    )
    .unwrap();
    let eq32 = integrate_mass(
        &series,
        0.5e-3,
        Thermal::Isothermal { temp_k: T_K },
        FlowReference::LinePressure,
    )
    .unwrap();
    for (n, (a, b)) in eq5.iter().zip(&eq32).enumerate() {
        assert!(
            (a - b).abs() <= 2.0 * n as f64 * ulp(a.abs().max(1e-3)),
            "step {n}: {a} vs {b}"
        );
    }
}

#[test]
fn a_warmer_gas_of_the_same_volume_weighs_less() {
    // Eq. 5 with a real temperature rise: the same volumes at higher T carry less mass.
    let cold: Vec<_> = (0..=40).map(|n| sample(n, 1e-3, 50_000.0, T_K)).collect();
    let warm: Vec<_> = (0..=40)
        .map(|n| sample(n, 1e-3, 50_000.0, T_K + 0.015 * n as f64))
        .collect();
    let m_cold =
        integrate_mass(&cold, 0.0, Thermal::Measured, FlowReference::LinePressure).unwrap()[40];
    let m_warm =
        integrate_mass(&warm, 0.0, Thermal::Measured, FlowReference::LinePressure).unwrap()[40];
    assert!(m_warm < m_cold);
    // A 0.6 K rise over the run changes the mass by about 0.1 % (half of 0.6 / 298 on average).
    let relative = (m_cold - m_warm) / m_cold;
    assert!(relative > 0.0008 && relative < 0.0012, "{relative}");
}

#[test]
fn standard_flow_ignores_line_pressure() {
    let reference = FlowReference::standard(101_325.0, 293.15);
    let low: Vec<_> = (0..=20).map(|n| sample(n, 1e-3, 1_000.0, T_K)).collect();
    let high: Vec<_> = (0..=20).map(|n| sample(n, 1e-3, 70_000.0, T_K)).collect();
    let m_low = integrate_mass(&low, 0.0, Thermal::Measured, reference).unwrap()[20];
    let m_high = integrate_mass(&high, 0.0, Thermal::Measured, reference).unwrap()[20];
    assert_eq!(m_low, m_high);
    // 1 s of 1 standard dm³/s at 20 °C is 1.2057 g of air.
    assert!((m_low - 1.2057e-3).abs() < 1e-6, "{m_low}");
}

#[test]
fn bad_samples_are_named() {
    let thermal = Thermal::Measured;
    let mut series: Vec<_> = (0..5).map(|n| sample(n, 1e-3, 1_000.0, T_K)).collect();
    series[3].flow_m3_s = f64::NAN;
    let err = integrate_mass(&series, 0.0, thermal, FlowReference::LinePressure).unwrap_err();
    assert!(
        matches!(
            err,
            PneumaticsError::NotFinite {
                index: 3,
                field: "flow_m3_s",
                ..
            }
        ),
        "{err}"
    );

    let mut series: Vec<_> = (0..5).map(|n| sample(n, 1e-3, 1_000.0, T_K)).collect();
    series[2].time_s = series[1].time_s;
    let err = integrate_mass(&series, 0.0, thermal, FlowReference::LinePressure).unwrap_err();
    assert!(
        matches!(err, PneumaticsError::TimeNotIncreasing { index: 2, .. }),
        "{err}"
    );

    let mut series: Vec<_> = (0..5).map(|n| sample(n, 1e-3, 1_000.0, T_K)).collect();
    series[4].p_gauge_pa = -200_000.0;
    let err = integrate_mass(&series, 0.0, thermal, FlowReference::LinePressure).unwrap_err();
    assert!(err.to_string().contains("absolute pressure"), "{err}");
}

proptest! {
    /// More air in never means less air held: the mass is monotonic in every flow sample.
    #[test]
    fn mass_is_monotonic_in_flow(
        flows in prop::collection::vec(-2e-3..2e-3f64, 2..60),
        pressures in prop::collection::vec(0.0..72_000.0f64, 60),
        temps in prop::collection::vec(290.0..310.0f64, 60),
        which in any::<prop::sample::Index>(),
        extra in 1e-6..1e-3f64,
    ) {
        let series: Vec<_> = flows.iter().enumerate()
            .map(|(n, &f)| sample(n, f, pressures[n], temps[n]))
            .collect();
        let base = integrate_mass(&series, 1e-3, Thermal::Measured, FlowReference::LinePressure).unwrap();
        let mut more = series.clone();
        let k = which.index(more.len() - 1) + 1; // sample 0 opens the series and carries no flow
        more[k].flow_m3_s += extra;
        let bumped = integrate_mass(&more, 1e-3, Thermal::Measured, FlowReference::LinePressure).unwrap();
        let last = series.len() - 1;
        prop_assert!(bumped[last] > base[last]);
        // And with only inflow, the mass never falls from one sample to the next.
        let inflow: Vec<_> = series.iter().map(|s| FlowSample { flow_m3_s: s.flow_m3_s.abs(), ..*s }).collect();
        let m = integrate_mass(&inflow, 0.0, Thermal::Measured, FlowReference::LinePressure).unwrap();
        prop_assert!(m.windows(2).all(|w| w[1] >= w[0]));
    }
}
