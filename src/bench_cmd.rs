//! `softleg bench`: the virtual test bench.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use clap::{Args, Subcommand};
use serde_json::json;
use softleg_bench::calibration::calibration_table;
use softleg_bench::{Actuator, BenchConfig, BenchLog, GasConditions, run_bench};
use softleg_pneumatics::{FlowReference, FlowSample, Thermal, integrate_mass};
use softleg_units::convert::{
    celsius_to_kelvin, g_to_kg, kg_to_g, kpa_to_pa, m3_to_dm3, pa_to_kpa,
};
use softleg_units::{NonNegative, Quantity};

#[derive(Debug, Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct BenchArgs {
    #[command(subcommand)]
    action: Option<BenchAction>,

    /// Where to write the bench log (CSV; its columns: docs/03-bench.md).
    #[arg(long, value_name = "FILE.csv", required = true)]
    out: Option<PathBuf>,
    /// The session's protocol (TOML: any field of `softleg_bench::BenchConfig`, the rest at
    /// their defaults); the flags below override it.
    #[arg(long, value_name = "FILE.toml")]
    protocol: Option<PathBuf>,
    /// Seed of the session's sensor biases and noise; the same seed gives the same bytes
    /// (default: the protocol's, 0).
    #[arg(long)]
    seed: Option<u64>,
    /// Number of samples of the paper's protocol (rows, one per 0.05 s; default: the
    /// protocol's, 128, the paper's). A segment protocol sets its own.
    #[arg(long, value_name = "N", allow_negative_numbers = true)]
    samples: Option<usize>,
    /// Readings averaged to tare the flow meter, gauge and tension meter before the session
    /// (0: no tare; default: the protocol's, 20).
    #[arg(long, value_name = "N", allow_negative_numbers = true)]
    tare_samples: Option<usize>,
    /// Multiplies every sensor's white noise (0 for none).
    #[arg(
        long,
        value_name = "F",
        default_value = "1",
        allow_negative_numbers = true
    )]
    noise_scale: NonNegative,
    /// Multiplies every sensor's gain, offset and drift bounds (0 for unbiased sensors).
    #[arg(
        long,
        value_name = "F",
        default_value = "1",
        allow_negative_numbers = true
    )]
    bias_scale: NonNegative,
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
                usage!("--out FILE.csv is required")
            };
            let mut config = match &args.protocol {
                Some(path) => {
                    let text = std::fs::read_to_string(path)
                        .with_context(|| format!("cannot read {}", path.display()))?;
                    let mut config = BenchConfig::from_toml(&text, &path.display().to_string())?;
                    resolve_replays(&mut config, path);
                    config
                }
                None => BenchConfig::default(),
            };
            if args.samples.is_some() && !config.segments.is_empty() {
                usage!(
                    "--samples sets the paper's protocol's rows; this protocol's segments set its own"
                );
            }
            config.seed = args.seed.unwrap_or(config.seed);
            config.samples = args.samples.unwrap_or(config.samples);
            config.sensors.tare_samples = args.tare_samples.unwrap_or(config.sensors.tare_samples);
            generate(&out, config, args.noise_scale, args.bias_scale)
        }
    }
}

/// A replay segment's relative CSV path is read from the protocol file's directory.
fn resolve_replays(config: &mut BenchConfig, protocol: &Path) {
    let dir = protocol.parent().unwrap_or(Path::new(""));
    for segment in &mut config.segments {
        if let softleg_bench::protocol::Segment::Replay { csv, .. } = segment
            && Path::new(csv.as_str()).is_relative()
        {
            *csv = dir.join(&*csv).display().to_string();
        }
    }
}

fn generate(
    out: &Path,
    mut config: BenchConfig,
    noise_scale: NonNegative,
    bias_scale: NonNegative,
) -> Result<()> {
    let seed = config.seed;
    let scaled = |q: NonNegative, by: NonNegative| q.map(|v| v * by.get());
    for spec in config.sensors.specs_mut() {
        spec.noise_sd = scaled(spec.noise_sd, noise_scale).context("--noise-scale")?;
        spec.gain_bound = scaled(spec.gain_bound, bias_scale).context("--bias-scale")?;
        spec.offset_bound = scaled(spec.offset_bound, bias_scale).context("--bias-scale")?;
        spec.drift_bound_per_s =
            scaled(spec.drift_bound_per_s, bias_scale).context("--bias-scale")?;
    }
    let run = run_bench(&config).context("running the bench")?;
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    run.log.write_csv(out).context("writing the bench log")?;
    let rows = &run.log.rows;
    let last = rows.last().map_or(0.0, |r| r.time_s);
    let sensors_path = out.with_extension("sensors.json");
    std::fs::write(&sensors_path, run.sensors.to_json())
        .with_context(|| format!("cannot write {}", sensors_path.display()))?;
    // Printed once everything is written: a closed stdout stops the command at its first line.
    outln!(
        "wrote {} samples ({last:.2} s, seed {seed}) to {}",
        rows.len(),
        out.display()
    )?;
    outln!(
        "wrote the session's sensor errors to {}:",
        sensors_path.display()
    )?;
    outln!("sensor      gain %     offset  drift /s   tare   offset left")?;
    for (column, e) in &run.sensors.sensors {
        outln!(
            "{column:<11} {:>6.3} {:>10.5} {:>9.2e} {:>6.4} {:>13.5}",
            100.0 * e.gain,
            e.offset,
            e.drift_per_s,
            e.tare,
            e.residual_offset()
        )?;
    }
    Ok(())
}

fn point(angle_deg: f64, torque_nm: f64, temp_c: f64, p_atm_kpa: f64, json: bool) -> Result<()> {
    // The same ranges as a scenario's gas (a unit slip named).
    for (rated, flag, value) in [
        (&softleg_scenario::file::TEMP_C, "--temp-c", temp_c),
        (&softleg_scenario::file::P_ATM_KPA, "--p-atm-kpa", p_atm_kpa),
    ] {
        if let Err(e) = rated.check(flag, value) {
            usage!("{e}");
        }
    }
    let gas = GasConditions {
        temp_k: celsius_to_kelvin(temp_c),
        p_atm_pa: kpa_to_pa(p_atm_kpa),
    };
    let state = Actuator::default_calibrated()
        .equilibrium(angle_deg.to_radians(), torque_nm, gas)
        .with_context(|| format!("no equilibrium at {angle_deg} deg and {torque_nm} N m"))?;
    let (mass_g, pressure_kpa, volume_dm3) = (
        kg_to_g(state.mass_kg),
        pa_to_kpa(state.p_gauge_pa),
        m3_to_dm3(state.volume_m3),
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
        outln!("{value}")?;
    } else {
        outln!(
            "{angle_deg} deg, {torque_nm} N m: {mass_g:.3} g of air at {pressure_kpa:.2} kPa gauge ({volume_dm3:.3} dm3)"
        )?;
    }
    Ok(())
}

fn calibration(json: bool) -> Result<()> {
    let rows =
        calibration_table(&Actuator::default_calibrated()).context("evaluating the calibration")?;
    if json {
        outln!(
            "{}",
            serde_json::to_string_pretty(&rows).context("serialising the table")?
        )?;
        return Ok(());
    }
    outln!(
        "| point | angle (deg) | torque (N m) | mass, paper (g) | mass, model (g) | pressure, paper (kPa) | pressure, model (kPa) | within tolerance |"
    )?;
    outln!("|---|---|---|---|---|---|---|---|")?;
    for r in rows {
        let p = r.point;
        outln!(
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
        )?;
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
    outln!(
        "{}: {} samples, {} s",
        path.display(),
        rows.len(),
        range(|r| r.time_s)
    )?;
    outln!("  flow_dm3_s   {}", range(|r| r.flow_dm3_s))?;
    outln!("  p_gauge_kpa  {}", range(|r| r.p_gauge_kpa))?;
    outln!("  p_atm_kpa    {}", range(|r| r.p_atm_kpa))?;
    outln!("  temp_c       {}", range(|r| r.temp_c))?;
    outln!("  angle_deg    {}", range(|r| r.angle_deg))?;
    outln!("  torque_nm    {}", range(|r| r.torque_nm))?;
    outln!("  mass_g       {}", range(|r| r.mass_g))?;
    // Does the mass column follow from the others by Eq. 5?
    let samples: Vec<FlowSample> = rows.iter().map(|r| r.flow_sample()).collect();
    let initial_kg = rows.first().map_or(0.0, |r| g_to_kg(r.mass_g));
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
        .map(|(r, m)| (r.mass_g - kg_to_g(*m)).abs())
        .fold(0.0, f64::max);
    outln!(
        "  mass_g against Eq. 5 of the other columns: largest difference {} g",
        softleg_units::format::plain(worst_g, 6)
    )?;
    Ok(())
}
