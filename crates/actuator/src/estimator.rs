//! The controller's sensorless estimate of angle and torque.

use softleg_units::convert::{kg_to_g, pa_to_kpa};
use std::sync::Arc;

use softleg_bench::BenchRow;
use softleg_bench::rng::SeededRng;
use softleg_nets::{Net, OutOfBoxCount, OutsidePolicy};
use softleg_pneumatics::{FlowSample, MassIntegrator, Thermal};

use softleg_units::{Finite, NonNegative};

use crate::ActuatorError;

/// Errors of the controller's flow and pressure sensors (all zero: ideal sensors). Noise levels
/// are at or above zero, offsets and drifts any finite number.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SensorErrors {
    /// Standard deviation of the white noise on each pressure reading, Pa.
    pub pressure_noise_pa: NonNegative,
    /// Constant offset of the pressure sensor, Pa.
    pub pressure_bias_pa: Finite,
    /// Offset growth of the pressure sensor, Pa/s.
    pub pressure_drift_pa_s: Finite,
    /// Standard deviation of the white noise on each flow reading, m^3/s.
    pub flow_noise_m3_s: NonNegative,
    /// Constant offset of the flow sensor, m^3/s.
    pub flow_bias_m3_s: Finite,
    /// Offset growth of the flow sensor, m^3/s per s.
    pub flow_drift_m3_s2: Finite,
}

/// One control period's estimate.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Estimate {
    /// Sample time, s.
    pub time_s: f64,
    /// The flow reading (mean over the period), m^3/s.
    pub flow_m3_s: f64,
    /// The pressure reading, gauge Pa.
    pub p_gauge_pa: f64,
    /// The integrated air mass `M_hat`, kg.
    pub mass_kg: f64,
    /// `theta_hat = Net_C(M_hat, P)`, rad.
    pub theta_rad: f64,
    /// The same angle in Net_C's own unit, deg, exactly as the net gave it.
    pub angle_deg: f64,
    /// `tau_hat = Net_B(M_hat, P)`, N m.
    pub torque_nm: f64,
}

/// The sensorless estimator of one actuator: it knows only its sensors' readings and the start
/// mass, as the paper's controller does.
#[derive(Debug, Clone)]
pub struct Estimator {
    integrator: MassIntegrator,
    net_c: Arc<Net>,
    net_b: Arc<Net>,
    errors: SensorErrors,
    rng: SeededRng,
    p_atm_pa: f64,
    thermal: Thermal,
    policy: OutsidePolicy,
    count: OutOfBoxCount,
    last: Option<Estimate>,
}

impl Estimator {
    /// An estimator that starts from a known air mass, takes the gas temperature as `thermal`
    /// says, and draws its sensor noise from `seed`.
    ///
    /// [`Thermal::Isothermal`] assumes a fixed temperature (Eq. 32); it is what
    /// [`Estimator::sample`] needs, since the simulated sensors read no temperature.
    /// [`Thermal::Measured`] uses each logged row's temperature (Eq. 5), through
    /// [`Estimator::sample_logged`]. `p_atm_pa` is the atmosphere [`Estimator::sample`] assumes;
    /// a logged row carries its own barometer reading.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        net_c: Arc<Net>,
        net_b: Arc<Net>,
        initial_mass_kg: f64,
        thermal: Thermal,
        p_atm_pa: f64,
        errors: SensorErrors,
        policy: OutsidePolicy,
        seed: u64,
    ) -> Result<Estimator, ActuatorError> {
        net_c.expect_shape(&["mass_g", "pressure_kpa"], &["angle_deg"], "Net_C")?;
        net_b.expect_shape(&["mass_g", "pressure_kpa"], &["torque_nm"], "Net_B")?;
        Ok(Estimator {
            integrator: MassIntegrator::new(initial_mass_kg, thermal),
            net_c,
            net_b,
            errors,
            rng: SeededRng::new(seed),
            p_atm_pa,
            thermal,
            policy,
            count: OutOfBoxCount::default(),
            last: None,
        })
    }

    /// Guarded net evaluations so far, and how many were outside the box.
    pub fn out_of_box(&self) -> OutOfBoxCount {
        self.count
    }

    /// The last estimate.
    pub fn last(&self) -> Option<&Estimate> {
        self.last.as_ref()
    }

    /// Takes the sensor readings at `time_s`: the true mean flow over the period that ends now
    /// and the true gauge pressure now. Adds the sensors' errors, integrates the mass and
    /// evaluates the nets. Needs [`Thermal::Isothermal`] (the simulated sensors read no
    /// temperature).
    pub fn sample(
        &mut self,
        time_s: f64,
        true_mean_flow_m3_s: f64,
        true_p_gauge_pa: f64,
    ) -> Result<Estimate, ActuatorError> {
        let Thermal::Isothermal { temp_k } = self.thermal else {
            return Err(ActuatorError::NoTemperatureReading);
        };
        let e = self.errors;
        let p = true_p_gauge_pa
            + e.pressure_bias_pa.get()
            + e.pressure_drift_pa_s.get() * time_s
            + e.pressure_noise_pa.get() * self.rng.normal();
        let flow = true_mean_flow_m3_s
            + e.flow_bias_m3_s.get()
            + e.flow_drift_m3_s2.get() * time_s
            + e.flow_noise_m3_s.get() * self.rng.normal();
        let reading = FlowSample {
            time_s,
            flow_m3_s: flow,
            p_gauge_pa: p,
            p_atm_pa: self.p_atm_pa,
            temp_k,
        };
        self.estimate(&reading, pa_to_kpa(p))
    }

    /// Takes one row of a bench log: its readings are the sensors' own, so no sensor errors are
    /// added. The row's flow, pressure, atmosphere and (under [`Thermal::Measured`]) temperature
    /// integrate the mass; the nets take its pressure in kPa as logged.
    pub fn sample_logged(&mut self, row: &BenchRow) -> Result<Estimate, ActuatorError> {
        self.estimate(&row.flow_sample(), row.p_gauge_kpa)
    }

    /// Integrates the mass over `reading` and evaluates Net_C and Net_B at it and `p_kpa`.
    fn estimate(&mut self, reading: &FlowSample, p_kpa: f64) -> Result<Estimate, ActuatorError> {
        let mass_kg = self.integrator.push(reading)?;
        let input = [kg_to_g(mass_kg), p_kpa];
        let mut out = [0.0];
        self.net_c
            .eval_guarded(&input, &mut out, self.policy, &mut self.count)?;
        let angle_deg = out[0];
        self.net_b
            .eval_guarded(&input, &mut out, self.policy, &mut self.count)?;
        let estimate = Estimate {
            time_s: reading.time_s,
            flow_m3_s: reading.flow_m3_s,
            p_gauge_pa: reading.p_gauge_pa,
            mass_kg,
            theta_rad: angle_deg.to_radians(),
            angle_deg,
            torque_nm: out[0],
        };
        self.last = Some(estimate);
        Ok(estimate)
    }
}
