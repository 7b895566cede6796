//! `softleg calibrate`: a unit calibration without an angle sensor (a syringe's known mass step
//! and a ramp on a stop), against the unit the nets were fitted on.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use clap::Args;
use softleg_bench::sensors::SensorSpec;
use softleg_bench::{BenchConfig, BenchLog, run_bench};
use softleg_fit::unit::{CalibrationSetup, SensorFactors, UnitCalibration, UnitOrigin, calibrate};
use softleg_scenario::shipped;
use softleg_units::Finite;

#[derive(Debug, Args)]
#[command(group(clap::ArgGroup::new("session").required(true).args(["data", "scenario"])))]
pub struct CalibrateArgs {
    /// The calibration session's bench log (the shipped session:
    /// `softleg bench --protocol assets/bench/calibration.toml`).
    #[arg(long, value_name = "FILE.csv")]
    data: Option<PathBuf>,
    /// Instead of a log: run the shipped calibration session (or --protocol's) through the
    /// flow meter and gauge each actuator of this scenario reads in a run of --seed, and write
    /// one calibration per actuator, DIR/NAME.json, which `softleg run --calibration DIR` and
    /// `actuators[].calibration` read.
    #[arg(long, value_name = "SCENARIO")]
    scenario: Option<String>,
    /// With --scenario: the run seed whose instruments are calibrated (default: the file's).
    #[arg(long, requires = "scenario")]
    seed: Option<u64>,
    /// With --scenario: the calibration session's protocol (default: the shipped
    /// assets/bench/calibration.toml).
    #[arg(long, value_name = "FILE.toml", requires = "scenario")]
    protocol: Option<PathBuf>,
    /// Where to write the calibration (JSON; with --scenario a directory for one file per
    /// actuator).
    #[arg(long, value_name = "PATH")]
    out: PathBuf,
    /// The bending angle the stop holds during the session, deg (the shipped session's: 150).
    #[arg(long, default_value_t = 150.0, allow_negative_numbers = true)]
    stop_angle_deg: f64,
    /// The syringe's volume at room conditions, dm3 (the shipped session's: 1).
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    stroke_dm3: f64,
    /// Directory holding the reference nets' net_a.json (default: the built-in assets/nets).
    #[arg(long, value_name = "DIR")]
    nets: Option<PathBuf>,
    /// The reference unit's calibration: its measured factors divide this unit's (default:
    /// calibration.json beside the nets, or the built-in assets/nets/calibration.json).
    #[arg(long, value_name = "FILE.json", conflicts_with = "no_reference")]
    reference: Option<PathBuf>,
    /// Measure against the syringe and Net_A only: the nets' own unit's session, which makes
    /// the reference.
    #[arg(long)]
    no_reference: bool,
}

pub fn run(args: CalibrateArgs) -> Result<()> {
    if !(args.stop_angle_deg > 0.0 && args.stop_angle_deg <= 180.0) {
        usage!(
            "--stop-angle-deg must be in (0, 180] deg, got {}",
            args.stop_angle_deg
        );
    }
    if !(args.stroke_dm3.is_finite() && args.stroke_dm3 > 0.0) {
        usage!("--stroke-dm3 must be above 0, got {}", args.stroke_dm3);
    }
    let setup = CalibrationSetup {
        stop_angle_deg: args.stop_angle_deg,
        stroke_volume_dm3: args.stroke_dm3,
    };
    let Some(data) = &args.data else {
        return scenario_units(&args, setup);
    };
    let reference = reference(&args, args.nets.as_deref())?;
    let log = BenchLog::read_csv(data)?;
    let (_, net_a) = crate::assets::net(args.nets.as_deref(), "net_a.json")?;
    let unit = calibrate(&log, &net_a, setup, reference)
        .with_context(|| format!("calibrating from {}", data.display()))?;
    write(&unit, &args.out)?;
    outln!(
        "syringe {:.4} g, flow meter {:.4} g; gauge fitted on {} ramp rows at {} deg",
        unit.known_step_g,
        unit.measured_step_g,
        unit.ramp_rows,
        args.stop_angle_deg
    )?;
    outln!(
        "measured: flow x{:.5}, gauge x{:.5}; {}: flow x{:.5}, gauge x{:.5}",
        unit.measured.flow_factor,
        unit.measured.gauge_factor,
        if reference.is_some() {
            "against the reference"
        } else {
            "no reference"
        },
        unit.factors.flow_factor,
        unit.factors.gauge_factor
    )?;
    outln!("wrote {}", args.out.display())?;
    Ok(())
}

/// `--scenario`: the calibration session through each actuator's run instruments, one file
/// per actuator.
fn scenario_units(args: &CalibrateArgs, setup: CalibrationSetup) -> Result<()> {
    let name = args.scenario.as_deref().unwrap_or_default();
    let mut scenario = crate::run_cmd::load(Some(name))?;
    if let Some(seed) = args.seed {
        scenario
            .edit(|f| f.seed = seed)
            .with_context(|| format!("--seed {seed}"))?;
    }
    if args.nets.is_some() {
        let nets = args
            .nets
            .as_deref()
            .map(crate::assets::absolute)
            .transpose()?;
        scenario
            .edit(|f| f.nets.dir = nets.clone())
            .context("--nets")?;
    }
    let assets = scenario.assets()?;
    let seed = scenario.file().seed;
    // The reference is the unit of the nets the scenario runs on (--nets has set them).
    let nets_dir = scenario.file().nets.dir.as_ref().map(|dir| {
        scenario
            .base_dir
            .as_deref()
            .map_or(dir.clone(), |b| b.join(dir))
    });
    let reference = reference(args, nets_dir.as_deref())?;
    let (units, gains) = scenario.unit_instruments(&assets, seed)?;
    let mut config = match &args.protocol {
        Some(path) => BenchConfig::from_toml(&read(path)?, &path.display().to_string())?,
        None => BenchConfig::from_toml(
            shipped::CALIBRATION_PROTOCOL,
            "assets/bench/calibration.toml (shipped)",
        )?,
    };
    for (k, (actuator, instruments)) in units.iter().enumerate() {
        // The unit's own flow meter and gauge: their classes and gains. Their offsets, drift and
        // noise are another power-up's, drawn by the session from the seed (and scaled by the
        // protocol's error_scale, 1 in the shipped one).
        config.sensors.flow_dm3_s =
            fixed_gain(instruments.flow.spec(), instruments.flow.errors().gain)?;
        config.sensors.p_gauge_kpa = fixed_gain(
            instruments.pressure.spec(),
            instruments.pressure.errors().gain,
        )?;
        config.seed = seed.wrapping_add(k as u64);
        let session =
            run_bench(&config).with_context(|| format!("the {actuator} bag's session"))?;
        let mut unit = calibrate(&session.log, &assets.net_a.net, setup, reference)
            .with_context(|| format!("calibrating the {actuator} bag's unit"))?;
        unit.unit = Some(UnitOrigin {
            actuator: actuator.clone(),
            seed,
            gains,
        });
        let out = args.out.join(format!("{actuator}.json"));
        write(&unit, &out)?;
        outln!(
            "{actuator}: flow meter gain {:+.4}, gauge gain {:+.4}; factors flow x{:.5}, gauge x{:.5}; wrote {}",
            instruments.flow.errors().gain,
            instruments.pressure.errors().gain,
            unit.factors.flow_factor,
            unit.factors.gauge_factor,
            out.display()
        )?;
    }
    Ok(())
}

/// A sensor's spec with its gain fixed to `gain`.
fn fixed_gain(spec: &SensorSpec, gain: f64) -> Result<SensorSpec> {
    let gain = Finite::new(gain).map_err(|e| anyhow::anyhow!("a drawn gain {e}"))?;
    Ok(SensorSpec {
        gain: Some(gain),
        ..*spec
    })
}

/// The reference unit's factors the flags ask for: none with --no-reference, else --reference
/// or the calibration beside `nets_dir` (or the built-in one).
fn reference(args: &CalibrateArgs, nets_dir: Option<&Path>) -> Result<Option<SensorFactors>> {
    if args.no_reference {
        return Ok(None);
    }
    reference_factors(args.reference.as_deref(), nets_dir).map(Some)
}

/// The reference unit's measured factors: a file, the nets' directory's calibration.json, or the
/// built-in one.
fn reference_factors(file: Option<&Path>, nets: Option<&Path>) -> Result<SensorFactors> {
    let (text, name) = match (file, nets) {
        (Some(path), _) => (read(path)?, path.display().to_string()),
        (None, Some(dir)) => {
            let path = dir.join("calibration.json");
            (read(&path)?, path.display().to_string())
        }
        (None, None) => (
            shipped::CALIBRATION.to_string(),
            "built-in assets/nets/calibration.json".to_string(),
        ),
    };
    let unit = UnitCalibration::from_json(&text).map_err(|e| anyhow::anyhow!("{name}: {e}"))?;
    Ok(unit.measured)
}

/// A unit calibration file (`softleg calibrate --out`).
pub fn read_calibration(path: &Path) -> Result<UnitCalibration> {
    UnitCalibration::from_json(&read(path)?).map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))
}

fn read(path: &Path) -> Result<String> {
    std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))
}

fn write(unit: &UnitCalibration, out: &Path) -> Result<()> {
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    let text = serde_json::to_string_pretty(unit).context("serialising the calibration")? + "\n";
    std::fs::write(out, text).with_context(|| format!("cannot write {}", out.display()))
}
