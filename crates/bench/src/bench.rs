//! The virtual bench: the paper's protocol (Sec. 3.2) run on the surrogate actuator.
//!
//! A lever hinged to the base plate holds the actuator at a set bending angle; a winch rope
//! with a tension meter holds the lever against the actuator's push, so the rope tension gives
//! the torque. At each hold angle (ascending) the valve inflates the actuator at a constant rate
//! from its free state (zero torque) to the top of the confidence box (72 kPa or 80 N m, whichever
//! comes first, or 4 g of air), then vents it down to the free mass of the next angle, and the winch moves the
//! lever on. Every sensor is sampled every period (0.05 s), and every sample is a row of the
//! log. The flow meter reports the mean flow of each period at line pressure (the volume that
//! passed it, over the period), as Eq. 5 reads it. The air temperature follows the compression: it rises with the pressure rate and relaxes
//! to ambient (see [`Thermal`]).
//!
//! The log's `mass_g` is what a lab would compute: the sampled flow, pressure and temperature
//! readings (bias, noise, resolution and all) integrated with Eq. 5 from the known initial mass,
//! not the true mass. [`BenchRun::truth`] keeps the true states for tests.

use serde::{Deserialize, Serialize};
use softleg_pneumatics::gas::density_kg_m3;
use std::num::NonZeroUsize;

use softleg_pneumatics::{FlowReference, FlowSample, MassIntegrator, Thermal as GasThermal};
use softleg_units::convert::{
    celsius_to_kelvin, dm3_to_m3, g_to_kg, kelvin_to_celsius, kg_to_g, kpa_to_pa, m3_to_dm3,
    pa_to_kpa, per_kpa_to_per_pa,
};
use softleg_units::{BendingDeg, Finite, Positive, TemperatureC};

use crate::BenchError;
use crate::actuator::{Actuator, ActuatorParams, GasConditions};
use crate::log::{BenchLog, BenchRow, COLUMNS};
use crate::protocol::{ScheduleLimits, Scheduler, Segment, read_replay, start_angle_rad};
use crate::rng::SeededRng;
use crate::sensors::{
    SESSION_SENSORS_VERSION, Sensor, SensorErrors, SensorSet, SensorSpec, SessionSensors, quantize,
};

/// How the air temperature follows the inflation: `dT/dt = heating * dP/dt - (T - T_amb) / tau`.
///
/// The paper's fastest inflation, 0 to 100 kPa in 2 s, warmed the air by about 0.6 °C (its
/// Fig. 4). The thin fabric walls exchange heat quickly; we take tau = 1 s and set the heating
/// coefficient so that this ramp gives 0.6 °C: `0.6 / (50 kPa/s * 1 s * (1 - e^-2))`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Thermal {
    /// Warming per kPa of pressure rise, before relaxation.
    pub heating_c_per_kpa: Finite,
    /// Time constant of the relaxation to ambient.
    pub time_constant_s: Positive,
}

impl Thermal {
    /// Advances the air temperature over `h_s` in which the gauge pressure rose by `dp_pa`
    /// (explicit Euler on the relaxation).
    pub fn step(&self, temp_k: f64, ambient_k: f64, dp_pa: f64, h_s: f64) -> f64 {
        temp_k + per_kpa_to_per_pa(self.heating_c_per_kpa.get()) * dp_pa
            - (temp_k - ambient_k) * h_s / self.time_constant_s.get()
    }
}

impl Default for Thermal {
    fn default() -> Self {
        Thermal {
            // A finite number: the fallback is never taken.
            heating_c_per_kpa: Finite::new(0.6 / (50.0 * 1.0 * (1.0 - (-2.0f64).exp())))
                .unwrap_or(Finite::ZERO),
            time_constant_s: Positive::constant(1.0),
        }
    }
}

/// Everything that defines a bench session: the protocol. A protocol file (TOML, see
/// [`BenchConfig::from_toml`]) gives any of these fields; the others keep their defaults.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BenchConfig {
    /// Number of samples (rows) in the log, at least 4 per hold angle. The paper's data set has
    /// 128 per quantity.
    pub samples: usize,
    /// Sampling period.
    pub sample_period_s: Positive,
    /// Lever angles to hold, in order (at least one, each above 0 deg).
    pub hold_angles_deg: Vec<BendingDeg>,
    /// Room temperature.
    pub ambient_temp_c: TemperatureC,
    /// True atmospheric pressure (the barometer reads it with its own error).
    pub p_atm_kpa: Positive,
    /// Top of each inflation: gauge pressure limit.
    pub max_pressure_kpa: Positive,
    /// Top of each inflation: torque limit.
    pub max_torque_nm: Positive,
    /// Top of each inflation: air-mass limit.
    pub max_mass_g: Positive,
    /// Temperature response to compression.
    pub thermal: Thermal,
    /// Sensor error models.
    pub sensors: SensorSet,
    /// The actuator under test.
    pub actuator: ActuatorParams,
    /// Substeps per sample period for the true plant.
    pub substeps: NonZeroUsize,
    /// Seed of the session's random stream (sensor biases and noise).
    pub seed: u64,
    /// A segment protocol ([`crate::protocol`]): when given, the segments set the rows, and
    /// `samples`, `hold_angles_deg`, `max_torque_nm` and `max_mass_g` are not used;
    /// `max_pressure_kpa` is the bench's relief cap, and the lever's brake holds it either way
    /// (the torque column may go negative). Empty: the paper's protocol.
    pub segments: Vec<Segment>,
    /// Lever speed between segments (segment protocols only).
    pub lever_rate_deg_s: Positive,
    /// Segment protocols only: at each hold's vented start, tare the gauge (vented) and the flow
    /// meter (valve shut) again and restart the integrated mass at the bag's known vented mass,
    /// as a lab does over a long session (the paper's 6.4 s session needs none). Without it
    /// the drifts build up over the session.
    pub reanchor_when_vented: bool,
}

impl Default for BenchConfig {
    /// The paper's data set: 128 samples at 25 °C over its confidence box (30-180 deg,
    /// 0-72 kPa, 0-80 N m, 0-4 g), eight hold angles.
    fn default() -> Self {
        BenchConfig {
            samples: 128,
            sample_period_s: Positive::constant(0.05),
            // 30 to 180 deg: inside 0..=180 (the fallback is never taken).
            hold_angles_deg: (0..8)
                .map(|k| {
                    BendingDeg::new(30.0 + 150.0 * k as f64 / 7.0)
                        .unwrap_or(BendingDeg::constant(180.0))
                })
                .collect(),
            ambient_temp_c: TemperatureC::constant(25.0),
            p_atm_kpa: Positive::constant(101.325),
            max_pressure_kpa: Positive::constant(72.0),
            max_torque_nm: Positive::constant(80.0),
            max_mass_g: Positive::constant(4.0),
            thermal: Thermal::default(),
            sensors: SensorSet::default(),
            actuator: ActuatorParams::default(),
            substeps: NonZeroUsize::new(10).unwrap_or(NonZeroUsize::MIN),
            seed: 0,
            segments: Vec::new(),
            lever_rate_deg_s: Positive::constant(90.0),
            reanchor_when_vented: true,
        }
    }
}

/// The true state of the actuator at one sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrueSample {
    /// Sample time.
    pub time_s: f64,
    /// Air mass.
    pub mass_kg: f64,
    /// Bending angle.
    pub angle_rad: f64,
    /// Gauge pressure.
    pub p_gauge_pa: f64,
    /// Torque on the lever (never negative: a slack rope holds nothing).
    pub torque_nm: f64,
    /// Air temperature.
    pub temp_k: f64,
    /// Mean flow at line pressure over the period ending at this sample.
    pub flow_m3_s: f64,
}

/// A bench session's output: the log as a lab would record it, and the hidden truth.
#[derive(Debug, Clone, PartialEq)]
pub struct BenchRun {
    /// What the sensors recorded.
    pub log: BenchLog,
    /// What really happened, sample by sample.
    pub truth: Vec<TrueSample>,
    /// What the session drew for each sensor, and its tare, by log column.
    pub sensors: SessionSensors,
}

impl BenchConfig {
    /// Rows per hold and the split of each into inflation and venting.
    fn segments(&self) -> Vec<usize> {
        let n = self.hold_angles_deg.len();
        (0..n)
            .map(|k| self.samples / n + usize::from(k < self.samples % n))
            .collect()
    }

    /// Reads a protocol file and checks it: a value its field's type refuses is named with its
    /// dotted path and line, and the rules between fields are checked as [`Self::validate`] does.
    ///
    /// ```
    /// let config = softleg_bench::BenchConfig::from_toml("samples = 64\nseed = 3\n", "p.toml")?;
    /// assert_eq!((config.samples, config.seed), (64, 3));
    /// let err = softleg_bench::BenchConfig::from_toml("\nsample_period_s = -1\n", "p.toml");
    /// assert_eq!(
    ///     err.unwrap_err().to_string(),
    ///     "p.toml line 2: sample_period_s: must be > 0, got -1"
    /// );
    /// # Ok::<(), softleg_bench::BenchError>(())
    /// ```
    pub fn from_toml(text: &str, source_name: &str) -> Result<BenchConfig, BenchError> {
        let config: BenchConfig = softleg_units::toml_file::from_toml(text, source_name)?;
        config.validate()?;
        Ok(config)
    }

    /// Checks the rules between fields (each value's own rule is its type's): at least one hold
    /// angle, each above 0 deg, at least 4 samples per hold angle; and the surrogate's
    /// parameters ([`ActuatorParams::check`]).
    pub fn validate(&self) -> Result<(), BenchError> {
        if !self.segments.is_empty() {
            return self.actuator.check();
        }
        let n = self.hold_angles_deg.len();
        if n == 0 {
            return Err(BenchError::NoHoldAngles);
        }
        if self.samples < 4 * n {
            return Err(BenchError::TooFewSamples {
                samples: self.samples,
                hold_angles: n,
            });
        }
        if let Some(a) = self.hold_angles_deg.iter().find(|a| a.get() <= 0.0) {
            return Err(BenchError::HoldAngle { angle_deg: a.get() });
        }
        self.actuator.check()
    }
}

/// Runs a bench session.
pub fn run_bench(config: &BenchConfig) -> Result<BenchRun, BenchError> {
    config.validate()?;
    let actuator = Actuator::new(config.actuator);
    let plant = Plant::new(&actuator, config);
    let (schedule, anchors) = if config.segments.is_empty() {
        (paper_schedule(&plant)?, Vec::new())
    } else {
        segment_schedule(&plant)?
    };
    let mut anchors = anchors
        .into_iter()
        .filter(|_| config.reanchor_when_vented)
        .peekable();
    // The paper's rope holds only a pull; a segment protocol's brake holds either way.
    let torque_floor_nm = if config.segments.is_empty() {
        0.0
    } else {
        f64::NEG_INFINITY
    };
    let (angle0_rad, mass0_kg) = schedule[0];

    let mut rng = SeededRng::new(config.seed);
    let mut instruments = Instruments::draw(&config.sensors, &mut rng);
    let session_errors = instruments.errors();
    let mut integrator = MassIntegrator::new(mass0_kg, GasThermal::Measured)
        .with_flow_reference(FlowReference::LinePressure);
    let mut state = plant.initial_state(mass0_kg, angle0_rad)?;
    let mut log = BenchLog {
        rows: Vec::with_capacity(schedule.len()),
    };
    let mut truth = Vec::with_capacity(schedule.len());

    for (n, &(angle_rad, target_kg)) in schedule.iter().enumerate() {
        // The first sample opens the log: no period has passed before it.
        let substeps = if n == 0 { 0 } else { config.substeps.get() };
        let flow_m3_s = plant.advance(&mut state, angle_rad, target_kg, substeps)?;
        let sample = TrueSample {
            time_s: n as f64 * config.sample_period_s.get(),
            mass_kg: state.mass_kg,
            angle_rad,
            p_gauge_pa: state.p_pa,
            torque_nm: actuator
                .torque_nm(angle_rad, state.p_pa)
                .max(torque_floor_nm),
            temp_k: state.temp_k,
            flow_m3_s,
        };
        truth.push(sample);
        let anchored = anchors.next_if_eq(&n).is_some();
        if anchored {
            instruments.retare(config.sensors.tare_samples, sample.time_s, &mut rng);
        }
        let row = instruments.read(&sample, config.p_atm_kpa.get(), &mut rng);
        let mut row = with_integrated_mass(row, &mut integrator)?;
        if anchored {
            integrator.reanchor(state.mass_kg);
            row.mass_g = quantize(kg_to_g(state.mass_kg), 10f64.powi(-(COLUMNS[7].1 as i32)));
        }
        log.rows.push(row);
    }
    Ok(BenchRun {
        log,
        truth,
        sensors: SessionSensors {
            format_version: SESSION_SENSORS_VERSION,
            seed: config.seed,
            sensors: session_errors
                .into_iter()
                .map(|(column, e)| (column.to_string(), e))
                .collect(),
        },
    })
}

/// Per row: the lever angle (rad) and the air mass the valve has delivered by then (kg).
type Schedule = Vec<(f64, f64)>;

/// The paper's protocol: the hold angles in turn, each inflated from its free mass to the top
/// of the confidence box and vented to the next one's free mass.
fn paper_schedule(plant: &Plant) -> Result<Schedule, BenchError> {
    let angles: Vec<f64> = plant
        .config
        .hold_angles_deg
        .iter()
        .map(|a| a.get().to_radians())
        .collect();
    let free_kg = free_masses(plant, &angles)?;
    let top_kg = top_masses(plant, &angles)?;
    Ok(schedule(plant.config, &angles, &free_kg, &top_kg))
}

/// A segment protocol's rows ([`crate::protocol`]), opening vented at the first segment's
/// start angle.
fn segment_schedule(plant: &Plant) -> Result<(Schedule, Vec<usize>), BenchError> {
    let config = plant.config;
    let replays = config
        .segments
        .iter()
        .map(|s| match s {
            Segment::Replay {
                csv,
                actuator,
                every,
            } => read_replay(csv, actuator, *every),
            _ => Ok(Vec::new()),
        })
        .collect::<Result<Vec<_>, _>>()?;
    let limits = ScheduleLimits {
        period_s: config.sample_period_s.get(),
        cap_pa: kpa_to_pa(config.max_pressure_kpa.get()),
        lever_rate_rad_s: config.lever_rate_deg_s.get().to_radians(),
    };
    let start = start_angle_rad(&config.segments[0], &replays[0]);
    let mut scheduler = Scheduler::new(plant.actuator, plant.at_ambient(), limits, start);
    for (segment, replay) in config.segments.iter().zip(&replays) {
        scheduler.segment(segment, replay)?;
    }
    let mut anchors = scheduler.anchors;
    anchors.dedup();
    Ok((scheduler.rows, anchors))
}

/// The free (zero-torque) air mass at each hold angle.
fn free_masses(plant: &Plant, angles: &[f64]) -> Result<Vec<f64>, BenchError> {
    let at_ambient = plant.at_ambient();
    angles
        .iter()
        .map(|&a| {
            plant
                .actuator
                .equilibrium(a, 0.0, at_ambient)
                .map(|s| s.mass_kg)
        })
        .collect()
}

/// The air mass at the top of the confidence box at each hold angle: the torque or pressure
/// limit, whichever comes first, capped at the mass limit.
fn top_masses(plant: &Plant, angles: &[f64]) -> Result<Vec<f64>, BenchError> {
    let (actuator, config) = (plant.actuator, plant.config);
    let at_ambient = plant.at_ambient();
    angles
        .iter()
        .map(|&a| {
            let p_torque = actuator
                .equilibrium(a, config.max_torque_nm.get(), at_ambient)?
                .p_gauge_pa;
            let p_top = p_torque.min(kpa_to_pa(config.max_pressure_kpa.get()));
            Ok(actuator
                .mass_kg(a, p_top, at_ambient)
                .min(g_to_kg(config.max_mass_g.get())))
        })
        .collect()
}

/// The schedule: for every row, its lever angle and the air mass the valve has delivered by
/// then. Each hold inflates from its free mass to its top mass, then vents to the free mass of
/// the next hold (the last to its own).
fn schedule(
    config: &BenchConfig,
    angles: &[f64],
    free_kg: &[f64],
    top_kg: &[f64],
) -> Vec<(f64, f64)> {
    let mut schedule: Vec<(f64, f64)> = Vec::with_capacity(config.samples);
    for (k, &rows) in config.segments().iter().enumerate() {
        let vent_to = *free_kg.get(k + 1).unwrap_or(&free_kg[k]);
        let n_down = (rows / 3).max(1);
        let n_up = rows - 1 - n_down;
        let (m0, m1) = (free_kg[k], top_kg[k]);
        schedule.push((angles[k], m0));
        schedule.extend((1..=n_up).map(|j| (angles[k], m0 + (m1 - m0) * j as f64 / n_up as f64)));
        schedule.extend(
            (1..=n_down).map(|j| (angles[k], m1 + (vent_to - m1) * j as f64 / n_down as f64)),
        );
    }
    schedule
}

/// The true plant on the bench: the actuator under test at the session's atmosphere and room
/// temperature.
struct Plant<'a> {
    /// The actuator under test.
    actuator: &'a Actuator,
    /// The session.
    config: &'a BenchConfig,
    /// True atmospheric pressure.
    p_atm_pa: f64,
    /// Room temperature.
    ambient_k: f64,
}

/// The true state carried from sample to sample.
struct PlantState {
    /// Air mass.
    mass_kg: f64,
    /// Air temperature.
    temp_k: f64,
    /// Gauge pressure.
    p_pa: f64,
}

impl<'a> Plant<'a> {
    /// The plant of this session.
    fn new(actuator: &'a Actuator, config: &'a BenchConfig) -> Self {
        Plant {
            actuator,
            config,
            p_atm_pa: kpa_to_pa(config.p_atm_kpa.get()),
            ambient_k: config.ambient_temp_c.kelvin(),
        }
    }

    /// The gas at room temperature and the session's atmosphere.
    fn at_ambient(&self) -> GasConditions {
        GasConditions {
            temp_k: self.ambient_k,
            p_atm_pa: self.p_atm_pa,
        }
    }

    /// The gauge pressure of `mass_kg` of air at `temp_k` in the actuator bent to `angle_rad`.
    fn pressure_pa(&self, mass_kg: f64, angle_rad: f64, temp_k: f64) -> Result<f64, BenchError> {
        let p_atm_pa = self.p_atm_pa;
        self.actuator
            .state(mass_kg, angle_rad, GasConditions { temp_k, p_atm_pa })
            .map(|s| s.p_gauge_pa)
    }

    /// The state at the start of the session: `mass_kg` at room temperature, at `angle_rad`.
    fn initial_state(&self, mass_kg: f64, angle_rad: f64) -> Result<PlantState, BenchError> {
        let temp_k = self.ambient_k;
        Ok(PlantState {
            mass_kg,
            temp_k,
            p_pa: self.pressure_pa(mass_kg, angle_rad, temp_k)?,
        })
    }

    /// Advances the state over one sample period in `substeps` substeps, the valve delivering
    /// a constant mass flow up to `target_kg`, and returns the mean flow at line pressure the
    /// flow meter sees over the period.
    ///
    /// The temperature follows the pressure, and the volume that passed the meter at line
    /// conditions is integrated by the trapezoidal rule.
    fn advance(
        &self,
        state: &mut PlantState,
        angle_rad: f64,
        target_kg: f64,
        substeps: usize,
    ) -> Result<f64, BenchError> {
        let (dt, p_atm_pa) = (self.config.sample_period_s.get(), self.p_atm_pa);
        let h = dt / self.config.substeps.get() as f64;
        let thermal = &self.config.thermal;
        let (start_kg, mut temp_k, mut p_pa) = (state.mass_kg, state.temp_k, state.p_pa);
        let mass_flow_kg_s = (target_kg - start_kg) / dt;
        let mut volume_m3 = 0.0;
        let mut specific_volume = 1.0 / density_kg_m3(p_pa + p_atm_pa, temp_k);
        for i in 1..=substeps {
            let mass_kg = start_kg + mass_flow_kg_s * h * i as f64;
            let p_new = self.pressure_pa(mass_kg, angle_rad, temp_k)?;
            temp_k = thermal.step(temp_k, self.ambient_k, p_new - p_pa, h);
            p_pa = self.pressure_pa(mass_kg, angle_rad, temp_k)?;
            let next_specific_volume = 1.0 / density_kg_m3(p_pa + p_atm_pa, temp_k);
            volume_m3 += mass_flow_kg_s * h * 0.5 * (specific_volume + next_specific_volume);
            specific_volume = next_specific_volume;
        }
        *state = PlantState {
            mass_kg: target_kg,
            temp_k,
            p_pa,
        };
        // The meter reports the period's mean flow (it averages over its sample period).
        Ok(volume_m3 / dt)
    }
}

/// The session's sensors, each with its errors drawn and, where it has a known zero, tared.
struct Instruments {
    /// Flow meter, dm3/s at line pressure.
    flow_meter: Sensor,
    /// Gauge pressure sensor, kPa.
    pressure: Sensor,
    /// Barometer, kPa.
    barometer: Sensor,
    /// Air temperature, °C.
    thermistor: Sensor,
    /// Rope tension meter, read as torque, N m.
    tension: Sensor,
    /// Lever angle, deg.
    angle_meter: Sensor,
}

impl Instruments {
    /// Draws the session's sensor errors in a fixed order, then tares the sensors that see a
    /// known zero before the session (valve shut, bag vented, rope slack).
    fn draw(s: &SensorSet, rng: &mut SeededRng) -> Self {
        let mut draw = |spec: SensorSpec| Sensor::draw(spec.scaled(s.error_scale), rng);
        let mut flow_meter = draw(s.flow_dm3_s);
        let mut pressure = draw(s.p_gauge_kpa);
        let barometer = draw(s.p_atm_kpa);
        let thermistor = draw(s.temp_c);
        let mut tension = draw(s.torque_nm);
        let angle_meter = draw(s.angle_deg);
        for sensor in [&mut flow_meter, &mut pressure, &mut tension] {
            sensor.tare(s.tare_samples, rng);
        }
        Instruments {
            flow_meter,
            pressure,
            barometer,
            thermistor,
            tension,
            angle_meter,
        }
    }

    /// Tares the gauge (the bag vented) and the flow meter (the valve shut) again, `time_s` into
    /// the session. The errors reported for the session stay those of the first tare.
    fn retare(&mut self, samples: usize, time_s: f64, rng: &mut SeededRng) {
        self.pressure.retare(samples, time_s, rng);
        self.flow_meter.retare(samples, time_s, rng);
    }

    /// Each sensor's drawn errors and tare, by its log column.
    fn errors(&self) -> Vec<(&'static str, SensorErrors)> {
        vec![
            ("flow_dm3_s", *self.flow_meter.errors()),
            ("p_gauge_kpa", *self.pressure.errors()),
            ("p_atm_kpa", *self.barometer.errors()),
            ("temp_c", *self.thermistor.errors()),
            ("torque_nm", *self.tension.errors()),
            ("angle_deg", *self.angle_meter.errors()),
        ]
    }

    /// The log row of one true sample, every sensor read once in a fixed order; the mass column
    /// is left at zero (see [`with_integrated_mass`]).
    fn read(&self, truth: &TrueSample, p_atm_kpa: f64, rng: &mut SeededRng) -> BenchRow {
        let t = truth.time_s;
        BenchRow {
            time_s: quantize(t, 1e-3),
            flow_dm3_s: self.flow_meter.read(m3_to_dm3(truth.flow_m3_s), t, rng),
            p_gauge_kpa: self.pressure.read(pa_to_kpa(truth.p_gauge_pa), t, rng),
            p_atm_kpa: self.barometer.read(p_atm_kpa, t, rng),
            temp_c: self
                .thermistor
                .read(kelvin_to_celsius(truth.temp_k), t, rng),
            angle_deg: self.angle_meter.read(truth.angle_rad.to_degrees(), t, rng),
            torque_nm: self.tension.read(truth.torque_nm, t, rng),
            mass_g: 0.0,
        }
    }
}

/// The row with its mass column: the logged readings integrated with Eq. 5 (as a lab would
/// compute it), rounded to the column's decimals.
fn with_integrated_mass(
    row: BenchRow,
    integrator: &mut MassIntegrator,
) -> Result<BenchRow, BenchError> {
    let integrated_kg = integrator.push(&FlowSample {
        time_s: row.time_s,
        flow_m3_s: dm3_to_m3(row.flow_dm3_s),
        p_gauge_pa: kpa_to_pa(row.p_gauge_kpa),
        p_atm_pa: kpa_to_pa(row.p_atm_kpa),
        temp_k: celsius_to_kelvin(row.temp_c),
    })?;
    let mass_decimals = COLUMNS[7].1 as i32;
    Ok(BenchRow {
        mass_g: quantize(kg_to_g(integrated_kg), 10f64.powi(-mass_decimals)),
        ..row
    })
}
