//! The controller's sensorless estimate of angle and torque.

use softleg_units::convert::{dm3_to_m3, kg_to_g, kpa_to_pa, m3_to_dm3, pa_to_kpa};
use std::sync::Arc;

use softleg_bench::BenchRow;
use softleg_bench::rng::SeededRng;
use softleg_bench::sensors::{LineSensors, Sensor};
use softleg_bench::unit::SensorFactors;
use softleg_nets::{Net, OutOfBoxCount, OutsidePolicy};
use softleg_pneumatics::{FlowSample, MassIntegrator, Thermal};

use crate::ActuatorError;
use crate::fault::FaultyReading;
use crate::tracker::AngleTracker;
use crate::zero::MeterZero;

/// The random stream of a run's sensors, for every seed (a bench session uses stream 0).
const SENSOR_STREAM: u64 = 1;

/// The controller's flow meter and gauge for one run: their errors drawn and their tare taken
/// (see [`softleg_bench::sensors`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LineInstruments {
    /// The flow meter, dm^3/s at line pressure.
    pub flow: Sensor,
    /// The gauge, kPa.
    pub pressure: Sensor,
}

impl LineInstruments {
    /// Draws both sensors' errors (flow meter first) from `rng`, then tares both against their
    /// known zeros before the run (valve shut, bag vented), as a controller does before use.
    pub fn draw(specs: &LineSensors, rng: &mut SeededRng) -> LineInstruments {
        let mut flow = Sensor::draw(specs.flow(), rng);
        let mut pressure = Sensor::draw(specs.gauge(), rng);
        flow.tare(specs.tare_samples, rng);
        pressure.tare(specs.tare_samples, rng);
        LineInstruments { flow, pressure }
    }

    /// The instruments a run's estimator of sensor seed `seed` reads through
    /// ([`Estimator::with_sensors`] draws these same ones): for a calibration of that unit.
    pub fn of_seed(specs: &LineSensors, seed: u64) -> LineInstruments {
        LineInstruments::draw(specs, &mut SeededRng::with_stream(seed, SENSOR_STREAM))
    }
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
    instruments: Option<LineInstruments>,
    /// The unit calibration's factors on the flow meter's and the gauge's readings, if one was
    /// given.
    calibration: Option<SensorFactors>,
    /// The flow meter's zero, tracked from readings with the valve shut, if it is tracked.
    meter_zero: Option<MeterZero>,
    rng: SeededRng,
    p_atm_pa: f64,
    thermal: Thermal,
    policy: OutsidePolicy,
    count: OutOfBoxCount,
    last: Option<Estimate>,
    initial_mass_kg: f64,
    /// Injected faults of the flow meter (dm^3/s) and the gauge (kPa).
    flow_fault: Option<FaultyReading>,
    gauge_fault: Option<FaultyReading>,
    /// The last sample's |faulty - healthy| reading and the healthy reading, of the flow meter
    /// (dm^3/s) and the gauge (kPa): what the faults changed, known to the simulation, not to
    /// the controller.
    fault_deviation: [[f64; 2]; 2],
    /// The tracker that smooths Net_C's angle, if the box smooths it.
    tracker: Option<AngleTracker>,
}

impl Estimator {
    /// An estimator that starts from a known air mass and takes the gas temperature as `thermal`
    /// says, with exact sensors (see [`Estimator::with_sensors`]).
    ///
    /// [`Thermal::Isothermal`] assumes a fixed temperature (Eq. 32); it is what
    /// [`Estimator::sample`] needs, since the simulated sensors read no temperature.
    /// [`Thermal::Measured`] uses each logged row's temperature (Eq. 5), through
    /// [`Estimator::sample_logged`]. `p_atm_pa` is the atmosphere [`Estimator::sample`] assumes;
    /// a logged row carries its own barometer reading.
    pub fn new(
        net_c: Arc<Net>,
        net_b: Arc<Net>,
        initial_mass_kg: f64,
        thermal: Thermal,
        p_atm_pa: f64,
        policy: OutsidePolicy,
    ) -> Result<Estimator, ActuatorError> {
        net_c.expect_shape(&["mass_g", "pressure_kpa"], &["angle_deg"], "Net_C")?;
        net_b.expect_shape(&["mass_g", "pressure_kpa"], &["torque_nm"], "Net_B")?;
        Ok(Estimator {
            integrator: MassIntegrator::new(initial_mass_kg, thermal),
            net_c,
            net_b,
            instruments: None,
            calibration: None,
            meter_zero: None,
            rng: SeededRng::new(0),
            p_atm_pa,
            thermal,
            policy,
            count: OutOfBoxCount::default(),
            last: None,
            initial_mass_kg,
            flow_fault: None,
            gauge_fault: None,
            fault_deviation: [[0.0; 2]; 2],
            tracker: None,
        })
    }

    /// Injects a fault into the flow meter's readings (in dm^3/s) from its onset.
    pub fn inject_flow_fault(&mut self, fault: FaultyReading) {
        self.flow_fault = Some(fault);
    }

    /// Injects a fault into the gauge's readings (in kPa) from its onset.
    pub fn inject_gauge_fault(&mut self, fault: FaultyReading) {
        self.gauge_fault = Some(fault);
    }

    /// The last sample's |faulty - healthy| reading and the healthy reading, of the flow meter
    /// (dm^3/s) and of the gauge (kPa): how far the injected faults moved what the sensors say
    /// (zero without one). The simulation's knowledge, for judging detection; a controller
    /// never sees it.
    pub fn fault_deviation(&self) -> [[f64; 2]; 2] {
        self.fault_deviation
    }

    /// The control box restarts: the integrated air mass goes back to the mass it assumes at
    /// power-on (the run's start mass) and the last estimate is lost. The sensors keep their
    /// calibration (their tare is stored), and any fault in them stays.
    pub fn restart(&mut self) {
        self.integrator = MassIntegrator::new(self.initial_mass_kg, self.thermal);
        self.last = None;
        if let Some(tracker) = &mut self.tracker {
            tracker.reset();
        }
    }

    /// The same estimator reading the true flow and pressure through sensors of these specs:
    /// their errors are drawn from `seed`, both are tared, and the noise of every later reading
    /// comes from the same stream.
    pub fn with_sensors(mut self, specs: &LineSensors, seed: u64) -> Estimator {
        // Their own stream of the seed: a bench session of the same seed draws other numbers.
        self.rng = SeededRng::with_stream(seed, SENSOR_STREAM);
        self.instruments = Some(LineInstruments::draw(specs, &mut self.rng));
        self
    }

    /// The same estimator with a unit calibration: every flow and gauge reading (after any
    /// injected fault, which acts on the sensor) is multiplied by its factor before it is
    /// integrated and given to the nets, as the control box would do with the factors
    /// `softleg calibrate` measured for this unit.
    pub fn with_calibration(mut self, factors: SensorFactors) -> Estimator {
        self.calibration = Some(factors);
        self
    }

    /// The unit calibration's factors it applies, if it was given one.
    pub fn calibration(&self) -> Option<SensorFactors> {
        self.calibration
    }

    /// The same estimator tracking its flow meter's zero from `zero` on: every reading has the
    /// zero predicted at its time taken off, and [`Estimator::sample_shut`] takes readings with
    /// the valve known shut into it.
    pub fn with_meter_zero(mut self, zero: MeterZero) -> Estimator {
        self.meter_zero = Some(zero);
        self
    }

    /// The same estimator reporting Net_C's angle through `tracker` (every estimate from then
    /// on; Net_B's torque is not smoothed).
    pub fn with_angle_tracker(mut self, tracker: AngleTracker) -> Estimator {
        self.tracker = Some(tracker);
        self
    }

    /// The flow meter's zero it tracks, if it does.
    pub fn meter_zero(&self) -> Option<&MeterZero> {
        self.meter_zero.as_ref()
    }

    /// The sensors it reads through (`None`: exact readings).
    pub fn instruments(&self) -> Option<&LineInstruments> {
        self.instruments.as_ref()
    }

    /// The density of air at gauge pressure `p_gauge_pa` under the estimator's assumptions (its
    /// temperature and atmosphere), kg/m^3: what turns a volume at line pressure into mass, as
    /// Eq. 32 does. Needs [`Thermal::Isothermal`].
    pub fn density_kg_m3(&self, p_gauge_pa: f64) -> Result<f64, ActuatorError> {
        let Thermal::Isothermal { temp_k } = self.thermal else {
            return Err(ActuatorError::NoTemperatureReading);
        };
        Ok(softleg_pneumatics::gas::density_kg_m3(
            p_gauge_pa + self.p_atm_pa,
            temp_k,
        ))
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
    /// and the true gauge pressure now. Reads them through its sensors, integrates the mass and
    /// evaluates the nets. Needs [`Thermal::Isothermal`] (the simulated sensors read no
    /// temperature).
    pub fn sample(
        &mut self,
        time_s: f64,
        true_mean_flow_m3_s: f64,
        true_p_gauge_pa: f64,
    ) -> Result<Estimate, ActuatorError> {
        let (flow_dm3_s, p_kpa, exact) = self.read(time_s, true_mean_flow_m3_s, true_p_gauge_pa);
        let factors = self.calibration.unwrap_or(SensorFactors::IDENTITY);
        let reported = match exact && factors.flow_factor == 1.0 {
            // Exact, uncalibrated readings keep the true flow's bits.
            true => true_mean_flow_m3_s,
            false => dm3_to_m3(flow_dm3_s * factors.flow_factor),
        };
        let integrated = match &self.meter_zero {
            None => reported,
            Some(zero) => dm3_to_m3((flow_dm3_s - zero.offset_at(time_s)) * factors.flow_factor),
        };
        self.estimate_from(time_s, [integrated, reported], p_kpa)
    }

    /// As [`Estimator::sample`], over a period in which the box knows its valve shut (the last
    /// flow it commanded is through): no air came in or out, so no flow is integrated, and the
    /// flow meter's reading, which can only be its zero, goes to the tracked zero (if any).
    pub fn sample_shut(
        &mut self,
        time_s: f64,
        true_mean_flow_m3_s: f64,
        true_p_gauge_pa: f64,
    ) -> Result<Estimate, ActuatorError> {
        let (flow_dm3_s, p_kpa, _) = self.read(time_s, true_mean_flow_m3_s, true_p_gauge_pa);
        let factor = self.calibration.map_or(1.0, |c| c.flow_factor);
        if let Some(zero) = &mut self.meter_zero {
            zero.update(time_s, flow_dm3_s);
        }
        let reported = dm3_to_m3(flow_dm3_s * factor);
        self.estimate_from(time_s, [0.0, reported], p_kpa)
    }

    /// The flow meter's reading (dm^3/s, any fault applied, not calibrated), the gauge's (kPa,
    /// calibrated) and whether the flow reading is the truth untouched.
    fn read(
        &mut self,
        time_s: f64,
        true_mean_flow_m3_s: f64,
        true_p_gauge_pa: f64,
    ) -> (f64, f64, bool) {
        // Each reading in its own unit (flow dm^3/s, gauge kPa), then any injected fault on it.
        let (flow_dm3_s, p_kpa) = match &self.instruments {
            Some(line) => (
                line.flow
                    .read(m3_to_dm3(true_mean_flow_m3_s), time_s, &mut self.rng),
                line.pressure
                    .read(pa_to_kpa(true_p_gauge_pa), time_s, &mut self.rng),
            ),
            None => (m3_to_dm3(true_mean_flow_m3_s), pa_to_kpa(true_p_gauge_pa)),
        };
        let mut faulty = |fault: &mut Option<FaultyReading>, healthy: f64, k: usize| {
            let reading = fault.as_mut().map_or(healthy, |f| f.apply(healthy, time_s));
            self.fault_deviation[k] = [(reading - healthy).abs(), healthy];
            reading
        };
        let faulty_flow_dm3_s = faulty(&mut self.flow_fault, flow_dm3_s, 0);
        let factors = self.calibration.unwrap_or(SensorFactors::IDENTITY);
        // The nets take the gauge's reading in its own unit, kPa, as it reads it.
        let p_kpa = faulty(&mut self.gauge_fault, p_kpa, 1) * factors.gauge_factor;
        let exact = self.instruments.is_none() && faulty_flow_dm3_s == flow_dm3_s;
        (faulty_flow_dm3_s, p_kpa, exact)
    }

    /// The estimate from this period's flow as integrated (less the tracked zero, if any) and as
    /// the meter read it (calibrated: what the monitor and the dead-time identifier watch),
    /// m^3/s, and the gauge's reading.
    fn estimate_from(
        &mut self,
        time_s: f64,
        [flow_m3_s, reported_m3_s]: [f64; 2],
        p_kpa: f64,
    ) -> Result<Estimate, ActuatorError> {
        let Thermal::Isothermal { temp_k } = self.thermal else {
            return Err(ActuatorError::NoTemperatureReading);
        };
        let reading = FlowSample {
            time_s,
            flow_m3_s,
            p_gauge_pa: kpa_to_pa(p_kpa),
            p_atm_pa: self.p_atm_pa,
            temp_k,
        };
        self.estimate(&reading, p_kpa, reported_m3_s)
    }

    /// Takes one row of a bench log: its readings are the sensors' own, so no sensor errors are
    /// added. The row's flow, pressure, atmosphere and (under [`Thermal::Measured`]) temperature
    /// integrate the mass; the nets take its pressure in kPa as logged.
    pub fn sample_logged(&mut self, row: &BenchRow) -> Result<Estimate, ActuatorError> {
        let reading = row.flow_sample();
        self.estimate(&reading, row.p_gauge_kpa, reading.flow_m3_s)
    }

    /// Integrates the mass over `reading` and evaluates Net_C and Net_B at it and `p_kpa`; the
    /// estimate reports `reported_m3_s` as the period's flow reading.
    fn estimate(
        &mut self,
        reading: &FlowSample,
        p_kpa: f64,
        reported_m3_s: f64,
    ) -> Result<Estimate, ActuatorError> {
        let mass_kg = self.integrator.push(reading)?;
        let input = [kg_to_g(mass_kg), p_kpa];
        let mut out = [0.0];
        self.net_c
            .eval_guarded(&input, &mut out, self.policy, &mut self.count)?;
        let angle_deg = match &mut self.tracker {
            Some(tracker) => tracker.update(reading.time_s, out[0]),
            None => out[0],
        };
        self.net_b
            .eval_guarded(&input, &mut out, self.policy, &mut self.count)?;
        let estimate = Estimate {
            time_s: reading.time_s,
            flow_m3_s: reported_m3_s,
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
