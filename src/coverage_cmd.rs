//! `softleg coverage`: which of a run's states lie outside the convex hull of the bench log's
//! training inputs, where the nets fitted to that log extrapolate.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use clap::Args;
use serde::Serialize;
use softleg_fit::FitAllConfig;
use softleg_fit::coverage::{Coverage, JointCoverage, JointStates, TrainingHulls};
use softleg_scenario::Series;

#[derive(Debug, Args)]
pub struct CoverageArgs {
    /// The run's time series (the NAME.csv that `softleg run` writes).
    #[arg(long, value_name = "RUN.csv")]
    run: PathBuf,
    /// The bench log the nets were fitted to (CSV; see `softleg bench`; default: the built-in
    /// assets/bench/bench.csv, the shipped nets' session). Its training rows are those
    /// `softleg fit` trains on.
    #[arg(long, value_name = "BENCH.csv")]
    data: Option<PathBuf>,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
}

/// The whole report, as `--json` prints it.
#[derive(Serialize)]
struct CoverageReport {
    run: String,
    states: usize,
    data: String,
    training_rows: usize,
    hull_vertices_mass_pressure: usize,
    hull_vertices_mass_angle: usize,
    joints: Vec<JointCoverage>,
}

pub fn run(args: CoverageArgs) -> Result<()> {
    let (log, data_name) = crate::assets::bench_log(args.data.as_deref())?;
    let hulls = TrainingHulls::of_log(&log, &FitAllConfig::default())
        .with_context(|| format!("{data_name}: its training rows"))?;
    let series = Series::read_csv(&args.run)?;
    let joints: Vec<&str> = series
        .columns()
        .iter()
        .filter_map(|c| c.strip_suffix("_mass_g"))
        .collect();
    if joints.is_empty() {
        bail!(
            "{}: no actuator columns (JOINT_mass_g, ...): not the CSV of a run with an actuator",
            args.run.display()
        );
    }
    let report = CoverageReport {
        run: args.run.display().to_string(),
        states: series.rows().len(),
        data: data_name,
        training_rows: hulls.training_rows,
        hull_vertices_mass_pressure: hulls.mass_pressure.vertices().len(),
        hull_vertices_mass_angle: hulls.mass_angle.vertices().len(),
        joints: joints
            .iter()
            .map(|joint| {
                let states = joint_states(&series, &args.run, joint)?;
                Ok(JointCoverage::of(&hulls, joint, &states))
            })
            .collect::<Result<_>>()?,
    };
    if args.json {
        let text = serde_json::to_string_pretty(&report).context("serialising the report")?;
        outln!("{text}")?;
    } else {
        print_table(&report)?;
    }
    Ok(())
}

/// One joint's columns of the run.
fn joint_states(series: &Series, path: &Path, joint: &str) -> Result<JointStates> {
    let column = |name: &str| {
        let full = format!("{joint}_{name}");
        series
            .column(&full)
            .with_context(|| format!("{}: missing column {full}", path.display()))
    };
    Ok(JointStates {
        mass_g: column("mass_g")?,
        angle_deg: column("angle_deg")?,
        pressure_kpa: column("pressure_kpa")?,
        mass_estimate_g: column("mass_estimate_g")?,
        pressure_measured_kpa: column("pressure_measured_kpa")?,
    })
}

fn print_table(r: &CoverageReport) -> Result<()> {
    outln!(
        "{}: {} states; {}: {} training rows, hulls of {} (mass, pressure) and {} (mass, angle) vertices",
        r.run,
        r.states,
        r.data,
        r.training_rows,
        r.hull_vertices_mass_pressure,
        r.hull_vertices_mass_angle
    )?;
    outln!("| joint | states of | against the hull of | outside | of | % | range outside |")?;
    outln!("|---|---|---|---|---|---|---|")?;
    let mut skipped = 0;
    for j in &r.joints {
        for (what, c) in [
            (
                "estimator: mass_estimate_g, pressure_measured_kpa",
                &j.estimator_mass_pressure,
            ),
            ("plant: mass_g, angle_deg", &j.plant_mass_angle),
            ("plant: mass_g, pressure_kpa", &j.plant_mass_pressure),
        ] {
            outln!(
                "| {} | {what} | {} | {} | {} | {:.1} | {} |",
                j.joint,
                c.inputs.join(", "),
                c.outside,
                c.total,
                c.percent_outside,
                span_text(c)
            )?;
            skipped += c.skipped;
        }
    }
    if skipped > 0 {
        outln!("{skipped} states with an empty cell (a value that does not apply) were left out")?;
    }
    Ok(())
}

/// `mass_g 2.100..2.800, pressure_kpa 23.10..27.20`, or `-` when nothing is outside.
fn span_text(c: &Coverage) -> String {
    if c.outside_span.is_empty() {
        return "-".to_string();
    }
    c.outside_span
        .iter()
        .map(|s| format!("{} {:.3}..{:.3}", s.name, s.min, s.max))
        .collect::<Vec<_>>()
        .join(", ")
}
