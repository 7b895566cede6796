//! `softleg bench`: the virtual test bench.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use clap::{Args, Subcommand};
use serde_json::json;
use softleg_bench::calibration::calibration_table;
use softleg_bench::{Actuator, BenchConfig, BenchLog, GasConditions, run_bench};
use softleg_pneumatics::units::celsius_to_kelvin;
use softleg_pneumatics::{FlowReference, FlowSample, Thermal, integrate_mass};

#[derive(Debug, Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct BenchArgs {
    #[command(subcommand)]
    action: Option<BenchAction>,

    /// Where to write the bench log (CSV; columns in the README).
    #[arg(long, value_name = "FILE.csv", required = true)]
    out: Option<PathBuf>,
    /// Seed of the session's sensor biases and noise; the same seed gives the same bytes.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Number of samples (rows, one per 0.05 s). The paper's data set has 128.
    #[arg(
        long,
        value_name = "N",
        default_value_t = 128,
        allow_negative_numbers = true
    )]
    samples: usize,
    /// Multiplies every sensor's white noise (0 for none).
    #[arg(
        long,
        value_name = "F",
        default_value_t = 1.0,
        allow_negative_numbers = true
    )]
    noise_scale: f64,
    /// Multiplies every sensor's bias bound (0 for unbiased sensors).
    #[arg(
        long,
        value_name = "F",
        default_value_t = 1.0,
        allow_negative_numbers = true
    )]
    bias_scale: f64,
}

#[derive(Debug, Subcommand)]
enum BenchAction {
    /// The surrogate's static equilibrium at an angle and torque: the air mass and gauge
    /// pressure it takes (as the paper reads its start states off its Fig. 6D).
    Point {
        /// Bending angle, degrees (0-180].
        #[arg(long, allow_negative_numbers = true)]
        angle_deg: f64,
        /// Output torque, N m.
        #[arg(long, allow_negative_numbers = true)]
        torque_nm: f64,
        /// Air temperature, °C.
        #[arg(long, default_value_t = 25.0, allow_negative_numbers = true)]
        temp_c: f64,
        /// Atmospheric pressure, kPa.
        #[arg(long, default_value_t = 101.325)]
        p_atm_kpa: f64,
        /// Print JSON (keys mass_g, pressure_kpa, ...) instead of text.
        #[arg(long)]
        json: bool,
    },
    /// The calibration: the surrogate beside each static point the paper reports.
    Calibration {
        /// Print JSON instead of a table.
        #[arg(long)]
        json: bool,
    },
    /// Validate a bench log (a lab's own, or one this command wrote) and summarise it.
    Check {
        /// The bench log, CSV.
        #[arg(long, value_name = "FILE.csv")]
        data: PathBuf,
    },
}

pub fn run(args: BenchArgs) -> Result<()> {
    match args.action {
        Some(BenchAction::Point {
            angle_deg,
            torque_nm,
            temp_c,
            p_atm_kpa,
            json,
        }) => point(angle_deg, torque_nm, temp_c, p_atm_kpa, json),
        Some(BenchAction::Calibration { json }) => calibration(json),
        Some(BenchAction::Check { data }) => check(&data),
        None => {
            let Some(out) = args.out else {
                bail!("--out FILE.csv is required")
            };
            generate(
                &out,
                args.seed,
                args.samples,
                args.noise_scale,
                args.bias_scale,
            )
        }
    }
}

fn generate(
    out: &Path,
    seed: u64,
    samples: usize,
    noise_scale: f64,
    bias_scale: f64,
) -> Result<()> {
    for (flag, v) in [("--noise-scale", noise_scale), ("--bias-scale", bias_scale)] {
        if !(v.is_finite() && v >= 0.0) {
            bail!("{flag} must be a non-negative number, got {v}");
        }
    }
    let mut config = BenchConfig {
        seed,
        samples,
        ..BenchConfig::default()
    };
    let s = &mut config.sensors;
    for spec in [
        &mut s.flow_dm3_s,
        &mut s.p_gauge_kpa,
        &mut s.p_atm_kpa,
        &mut s.temp_c,
        &mut s.torque_nm,
        &mut s.angle_deg,
    ] {
        spec.noise_sd *= noise_scale;
        spec.gain_bound *= bias_scale;
        spec.offset_bound *= bias_scale;
    }
    let run = run_bench(&config).context("running the bench")?;
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    run.log.write_csv(out).context("writing the bench log")?;
    let rows = &run.log.rows;
    let last = rows.last().map_or(0.0, |r| r.time_s);
    println!(
        "wrote {} samples ({last:.2} s, seed {seed}) to {}",
        rows.len(),
        out.display()
    );
    Ok(())
}

fn point(angle_deg: f64, torque_nm: f64, temp_c: f64, p_atm_kpa: f64, json: bool) -> Result<()> {
    let gas = GasConditions {
        temp_k: celsius_to_kelvin(temp_c),
        p_atm_pa: p_atm_kpa * 1e3,
    };
    let state = Actuator::default_calibrated()
        .equilibrium(angle_deg.to_radians(), torque_nm, gas)
        .with_context(|| format!("no equilibrium at {angle_deg} deg and {torque_nm} N m"))?;
    let (mass_g, pressure_kpa, volume_dm3) = (
        state.mass_kg * 1e3,
        state.p_gauge_pa * 1e-3,
        state.volume_m3 * 1e3,
    );
    if json {
        let value = json!({
            "angle_deg": angle_deg,
            "torque_nm": torque_nm,
            "temp_c": temp_c,
            "p_atm_kpa": p_atm_kpa,
            "mass_g": mass_g,
            "pressure_kpa": pressure_kpa,
            "volume_dm3": volume_dm3,
        });
        println!("{value}");
    } else {
        println!(
            "{angle_deg} deg, {torque_nm} N m: {mass_g:.3} g of air at {pressure_kpa:.2} kPa gauge ({volume_dm3:.3} dm3)"
        );
    }
    Ok(())
}

fn calibration(json: bool) -> Result<()> {
    let rows =
        calibration_table(&Actuator::default_calibrated()).context("evaluating the calibration")?;
    if json {
        println!(
            "{}",
            serde_json::to_string_pretty(&rows).context("serialising the table")?
        );
        return Ok(());
    }
    println!(
        "| point | angle (deg) | torque (N m) | mass, paper (g) | mass, model (g) | pressure, paper (kPa) | pressure, model (kPa) | within tolerance |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    for r in rows {
        let p = r.point;
        println!(
            "| {} | {} | {} | {} | {:.3} ({:+.1} %) | {} | {:.2} ({:+.2}) | {} |",
            p.what,
            p.angle_deg,
            p.torque_nm,
            p.mass_g,
            r.model_mass_g,
            100.0 * (r.model_mass_g - p.mass_g) / p.mass_g,
            p.pressure_kpa,
            r.model_pressure_kpa,
            r.model_pressure_kpa - p.pressure_kpa,
            if r.passes() { "yes" } else { "NO" },
        );
    }
    Ok(())
}

fn check(path: &Path) -> Result<()> {
    let log = BenchLog::read_csv(path)?;
    let rows = &log.rows;
    let range = |f: fn(&softleg_bench::BenchRow) -> f64| {
        let lo = rows.iter().map(f).fold(f64::INFINITY, f64::min);
        let hi = rows.iter().map(f).fold(f64::NEG_INFINITY, f64::max);
        format!("{lo:.3} .. {hi:.3}")
    };
    println!(
        "{}: {} samples, {} s",
        path.display(),
        rows.len(),
        range(|r| r.time_s)
    );
    println!("  flow_dm3_s   {}", range(|r| r.flow_dm3_s));
    println!("  p_gauge_kpa  {}", range(|r| r.p_gauge_kpa));
    println!("  p_atm_kpa    {}", range(|r| r.p_atm_kpa));
    println!("  temp_c       {}", range(|r| r.temp_c));
    println!("  angle_deg    {}", range(|r| r.angle_deg));
    println!("  torque_nm    {}", range(|r| r.torque_nm));
    println!("  mass_g       {}", range(|r| r.mass_g));
    // Does the mass column follow from the others by Eq. 5?
    let samples: Vec<FlowSample> = rows.iter().map(|r| r.flow_sample()).collect();
    let initial_kg = rows.first().map_or(0.0, |r| r.mass_g * 1e-3);
    let masses = integrate_mass(
        &samples,
        initial_kg,
        Thermal::Measured,
        FlowReference::LinePressure,
    )
    .with_context(|| format!("integrating {}", path.display()))?;
    let worst_g = rows
        .iter()
        .zip(&masses)
        .map(|(r, m)| (r.mass_g - m * 1e3).abs())
        .fold(0.0, f64::max);
    println!("  mass_g against Eq. 5 of the other columns: largest difference {worst_g:.6} g");
    Ok(())
}
