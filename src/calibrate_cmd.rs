//! `softleg calibrate`: a unit calibration without an angle sensor (a syringe's known mass step
//! and a ramp on a stop), against the unit the nets were fitted on.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use clap::Args;
use softleg_bench::BenchLog;
use softleg_fit::unit::{CalibrationSetup, SensorFactors, UnitCalibration, calibrate};
use softleg_scenario::shipped;

#[derive(Debug, Args)]
pub struct CalibrateArgs {
    /// The calibration session's bench log (the shipped session:
    /// `softleg bench --protocol assets/bench/calibration.toml`).
    #[arg(long, value_name = "FILE.csv")]
    data: PathBuf,
    /// Where to write the unit's calibration (JSON), which `softleg eval --calibration` and a
    /// run's `sensors.calibration` read.
    #[arg(long, value_name = "FILE.json")]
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
    let log = BenchLog::read_csv(&args.data)?;
    let (_, net_a) = crate::assets::net(args.nets.as_deref(), "net_a.json")?;
    let reference = if args.no_reference {
        None
    } else {
        Some(reference_factors(
            args.reference.as_deref(),
            args.nets.as_deref(),
        )?)
    };
    let setup = CalibrationSetup {
        stop_angle_deg: args.stop_angle_deg,
        stroke_volume_dm3: args.stroke_dm3,
    };
    let unit = calibrate(&log, &net_a, setup, reference)
        .with_context(|| format!("calibrating from {}", args.data.display()))?;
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
