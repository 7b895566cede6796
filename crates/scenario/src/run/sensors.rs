//! The estimator's side of a channel: the line sensors a run reads through (the bench's gains or
//! a unit's own), the unit's calibration, and the re-zeroing of its flow meter.

use softleg_actuator::zero::MeterZero;
use softleg_actuator::{Estimator, LineInstruments, SoftActuator, ZeroConfig, ZeroSchedule};
use softleg_bench::sensors::{Gains, LineSensors};
use softleg_units::Finite;

use crate::ScenarioError;
use crate::assets::Assets;
use crate::file::{ActuatorSpec, PlantKind, ScenarioFile};

/// The file's line sensors; with `gains = "bench"` the flow meter's and the gauge's gains are
/// those of the bench session the nets were fitted on (a gain the file fixes wins). The neural
/// plant already speaks in those sensors' terms (Net_A gives the pressure the bench's gauge
/// logged), so through the same gauge it reads with no gain error; the surrogate is the true
/// actuator, which the bench's instruments read with their gains.
pub(super) fn line_sensors(
    f: &ScenarioFile,
    assets: &Assets,
) -> Result<LineSensors, ScenarioError> {
    let mut sensors = f.sensors;
    if sensors.gains == Gains::Drawn {
        return Ok(sensors);
    }
    if f.plant_kind() == PlantKind::Nn {
        for spec in [&mut sensors.flow_dm3_s, &mut sensors.p_gauge_kpa] {
            spec.gain = spec.gain.or(Some(Finite::ZERO));
        }
        return Ok(sensors);
    }
    let session = assets.bench_sensors.as_ref().ok_or_else(|| {
        invalid(
            "sensors.gains".into(),
            "\"bench\" needs the bench session's sensors.json beside the nets (softleg fit \
             copies it from NAME.sensors.json beside the log); give gains = \"drawn\" or fix \
             each gain"
                .into(),
        )
    })?;
    for (spec, column) in [
        (&mut sensors.flow_dm3_s, "flow_dm3_s"),
        (&mut sensors.p_gauge_kpa, "p_gauge_kpa"),
    ] {
        let gain = session.get(column).map(|e| e.gain).ok_or_else(|| {
            invalid(
                "sensors.gains".into(),
                format!("the nets' sensors.json has no '{column}'"),
            )
        })?;
        let gain = Finite::new(gain).map_err(|e| {
            invalid(
                "sensors.gains".into(),
                format!("the bench's {column} gain {e}"),
            )
        })?;
        spec.gain = spec.gain.or(Some(gain));
    }
    Ok(sensors)
}

/// The flow meter and gauge each worn actuator's estimator reads through in a run of sensor
/// seed `seed` (actuator `i` of the file draws from `seed + i`), by actuator name, with the
/// source of their gains.
pub(crate) fn unit_instruments(
    f: &ScenarioFile,
    assets: &Assets,
    seed: u64,
) -> Result<(Vec<(String, LineInstruments)>, Gains), ScenarioError> {
    let sensors = line_sensors(f, assets)?;
    let units = f
        .actuators
        .iter()
        .enumerate()
        .filter(|(_, a)| a.worn)
        .map(|(i, a)| {
            let instruments = LineInstruments::of_seed(&sensors, seed.wrapping_add(i as u64));
            (a.name().to_string(), instruments)
        })
        .collect();
    Ok((units, sensors.gains))
}

/// With `[control.rezero] when_held`: the estimator tracking its flow meter's zero from the
/// tare on, and the schedule of the pauses that read it. Exact sensors need neither.
pub(super) fn rezero(
    f: &ScenarioFile,
    a: &ActuatorSpec,
    sensors: &LineSensors,
    estimator: Estimator,
    actuator: &SoftActuator,
) -> (Estimator, Option<ZeroSchedule>) {
    let spec = f.control.rezero;
    if !spec.is_on(f.load, a) || estimator.instruments().is_none() {
        return (estimator, None);
    }
    let flow = sensors.flow();
    let noise_sd = flow.noise_sd.get();
    // What the tare left of the offset, or the whole offset's spread without a tare.
    let offset_sd = match sensors.tare_samples {
        0 => flow.offset_bound.get() / 3f64.sqrt(),
        n => noise_sd / (n as f64).sqrt(),
    };
    // The drift's prior as wide as its class bound (a uniform draw's deviation is the bound over
    // the square root of 3): a meter at the edge of its class must not be pulled back to zero.
    let drift_sd = flow.drift_bound_per_s.get();
    let zero = MeterZero::after_tare(offset_sd, drift_sd, noise_sd, 0.0);
    // The readings show no flow once the last command is through the longest dead time at
    // any pressure up to the cap, its lag has died down, and a whole period has passed.
    let valve = actuator.valve().config();
    let cap_pa = actuator.config().relief_gauge_pa.get();
    let dead_s = [0.0, cap_pa]
        .iter()
        .flat_map(|&p| {
            let d = valve.dead_time.dead_times(p);
            [d.inflate_s, d.vent_s]
        })
        .fold(0.0, f64::max);
    let period_s = f.control.period_s.get();
    let config = ZeroConfig {
        hold_window_s: spec.window_s.get(),
        held_deg: spec.held_deg.get(),
        shut_s: spec.shut_s.get(),
        settle_s: dead_s + 3.0 * valve.lag_s.get() + period_s,
        every_s: spec.every_s.get(),
        settled_nm: spec.settled_nm.get(),
    };
    (
        estimator.with_meter_zero(zero),
        Some(ZeroSchedule::new(config, period_s)),
    )
}

/// The line sensors of the unit that draws from `unit_seed`: with `gains = "drawn"` its flow
/// meter's and gauge's gains fixed at that unit's draw, so that every trial on it (each of its
/// own seed) reads through the same gains. Drawing the same seed again gives the same sensors.
pub(super) fn unit_sensors(sensors: &LineSensors, unit_seed: u64) -> LineSensors {
    if sensors.gains != Gains::Drawn {
        return *sensors;
    }
    let unit = LineInstruments::of_seed(sensors, unit_seed);
    let mut fixed = *sensors;
    fixed.flow_dm3_s.gain = Finite::new(unit.flow.errors().gain).ok();
    fixed.p_gauge_kpa.gain = Finite::new(unit.pressure.errors().gain).ok();
    fixed
}

/// The estimator with the actuator's unit calibration, if the file names one. A calibration
/// made for another unit (another actuator, other gains, or with drawn gains another seed) is
/// refused: its factors belong to other instruments.
pub(super) fn calibrated(
    estimator: Estimator,
    assets: &Assets,
    a: &ActuatorSpec,
    (gains, seed): (Gains, u64),
    field: &dyn Fn(&str) -> String,
) -> Result<Estimator, ScenarioError> {
    let Some(path) = &a.calibration else {
        return Ok(estimator);
    };
    let unit = assets.calibrations.get(a.name()).ok_or_else(|| {
        invalid(
            field("calibration"),
            format!("{} was not loaded with the assets", path.display()),
        )
    })?;
    if let Some(origin) = &unit.unit {
        let name = |g: Gains| match g {
            Gains::Bench => "bench",
            Gains::Drawn => "drawn",
        };
        let same_seed = gains == Gains::Bench || origin.seed == seed;
        if origin.actuator != a.name() || origin.gains != gains || !same_seed {
            return Err(invalid(
                field("calibration"),
                format!(
                    "{} calibrates the '{}' bag's instruments at seed {} with gains \"{}\"; this \
                     run's '{}' bag at seed {seed} with gains \"{}\" reads other ones",
                    path.display(),
                    origin.actuator,
                    origin.seed,
                    name(origin.gains),
                    a.name(),
                    name(gains)
                ),
            ));
        }
    }
    Ok(estimator.with_calibration(unit.factors))
}

fn invalid(field: String, message: String) -> ScenarioError {
    ScenarioError::Invalid { field, message }
}
