//! `softleg fit` and `softleg eval`: the paper's four nets, trained on a bench log and checked
//! on any other.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result};
use clap::Args;
use serde::Serialize;
use softleg_bench::BenchLog;
use softleg_bench::sensors::SessionSensors;
use softleg_fit::evaluate::{Metrics, metrics};
use softleg_fit::paper::{PAPER_NETS, Quantity, ReportRow, dataset};
use softleg_fit::{FitAllConfig, FitProgress, fit_all_observed};
use softleg_scenario::sha256_hex;

#[derive(Debug, Args)]
pub struct FitArgs {
    /// Bench log to train on (CSV; see `softleg bench`).
    #[arg(long, value_name = "FILE.csv")]
    data: PathBuf,
    /// Directory for the model files (net_a.json ... net_d.json) and report.json.
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// Seed of the first initialisation; the same data and seed give identical files.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Initialisations per net; the one with the largest evidence is kept.
    #[arg(
        long,
        value_name = "N",
        default_value_t = 3,
        allow_negative_numbers = true
    )]
    restarts: usize,
    /// Levenberg-Marquardt epoch limit.
    #[arg(
        long,
        value_name = "N",
        default_value_t = 3000,
        allow_negative_numbers = true
    )]
    epochs: usize,
    /// Folds of the k-fold cross-validation in the report (0: none). It does not change the
    /// model files.
    #[arg(
        long,
        value_name = "K",
        default_value_t = 5,
        allow_negative_numbers = true
    )]
    folds: usize,
    /// The most training rows Net_D gets (0: all): on a longer log it trains on every k-th
    /// training row, the smallest k within this budget. The other nets get every row.
    #[arg(
        long,
        value_name = "N",
        default_value_t = softleg_fit::paper::NET_D_ROWS,
        allow_negative_numbers = true
    )]
    net_d_rows: usize,
    /// Leave Net_D out of the cross-validation (it is by far the slowest to train).
    #[arg(long)]
    skip_net_d_cross_validation: bool,
    /// Hidden layer sizes of one net, replacing the paper's Table 1: NAME=SIZES with sizes
    /// joined by 'x', e.g. --hidden net_a=11 --hidden net_d=16x16. Repeatable.
    #[arg(long, value_name = "NAME=SIZES")]
    hidden: Vec<String>,
    /// Print the report as JSON instead of a table.
    #[arg(long)]
    json: bool,
}

#[derive(Debug, Args)]
pub struct EvalArgs {
    /// Directory holding net_a.json ... net_d.json (default: the built-in assets/nets).
    #[arg(long, value_name = "DIR")]
    nets: Option<PathBuf>,
    /// Bench log to evaluate on (all its rows).
    #[arg(long, value_name = "FILE.csv")]
    data: PathBuf,
    /// A unit calibration (`softleg calibrate --out`): the log's flow and gauge columns, and
    /// its mass column's increments from the first row, times the unit's factors before the
    /// nets see them. For a session integrated once from its first row (the paper's protocol).
    #[arg(long, value_name = "FILE.json")]
    calibration: Option<PathBuf>,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
}

pub fn fit(args: FitArgs) -> Result<()> {
    if args.restarts == 0 {
        usage!("--restarts must be at least 1");
    }
    if args.folds == 1 {
        usage!("--folds must be 0 (none) or at least 2");
    }
    // Read once: the bytes that are hashed are the bytes that are parsed.
    let bytes = std::fs::read(&args.data)
        .with_context(|| format!("cannot read {}", args.data.display()))?;
    let text = std::str::from_utf8(&bytes)
        .with_context(|| format!("{} is not UTF-8 text", args.data.display()))?;
    let log = BenchLog::parse_csv(text, &args.data.display().to_string())?;
    let data_sha256 = sha256_hex(&bytes);
    let mut config = FitAllConfig {
        folds: args.folds,
        cross_validate_net_d: !args.skip_net_d_cross_validation,
        net_d_rows: (args.net_d_rows > 0).then_some(args.net_d_rows),
        ..FitAllConfig::default()
    };
    config.train.seed = args.seed;
    config.train.restarts = args.restarts;
    config.train.epochs = args.epochs;
    for spec in &args.hidden {
        let (name, sizes) = parse_hidden(spec)?;
        let Some(k) = PAPER_NETS.iter().position(|n| n.name == name) else {
            usage!("--hidden {spec}: unknown net '{name}' (net_a, net_b, net_c or net_d)");
        };
        config.hidden[k] = sizes;
    }
    let started = Instant::now();
    let fitted = fit_all_observed(&log, &config, &mut progress_on_terminal(started))
        .with_context(|| format!("fitting the nets to {}", args.data.display()))?;
    let elapsed = started.elapsed().as_secs_f64();
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating {}", args.out.display()))?;
    for f in &fitted {
        let path = args.out.join(format!("{}.json", f.spec.name));
        f.to_file(&data_sha256, args.seed).save(&path)?;
    }
    let sensors = copy_session_sensors(&args.data, &args.out)?;
    let rows: Vec<ReportRow> = fitted.iter().map(|f| f.report_row()).collect();
    let report = FitReport {
        data: args.data.display().to_string(),
        data_sha256,
        config: &config,
        nets: &rows,
    };
    let report_path = args.out.join("report.json");
    let text = serde_json::to_string_pretty(&report).context("serialising the report")? + "\n";
    std::fs::write(&report_path, &text)
        .with_context(|| format!("cannot write {}", report_path.display()))?;
    if args.json {
        out!("{text}")?;
    } else {
        print_fit_table(&rows)?;
        outln!(
            "trained and evaluated in {elapsed:.1} s; wrote {} and report.json",
            args.out.join("net_*.json").display()
        )?;
        if let Some(path) = sensors {
            outln!(
                "copied the bench session's sensor errors to {}",
                path.display()
            )?;
        }
    }
    Ok(())
}

/// A line on stderr per net and per cross-validation fold as it is trained, when stderr is a
/// terminal; nothing otherwise (a log file or a pipe gets only the report on stdout).
fn progress_on_terminal(started: Instant) -> impl FnMut(FitProgress<'_>) {
    use std::io::{IsTerminal, Write};
    let terminal = std::io::stderr().is_terminal();
    move |event| {
        if !terminal {
            return;
        }
        let at = softleg_units::format::plain(started.elapsed().as_secs_f64(), 1);
        let line = match event {
            FitProgress::Trained {
                net,
                index,
                of,
                epochs,
            } => format!(
                "{net} ({} of {of}): trained, {epochs} epochs, at {at} s",
                index + 1
            ),
            FitProgress::Fold { net, fold, folds } => {
                format!("{net}: cross-validation fold {fold} of {folds} trained, at {at} s")
            }
        };
        // Progress is a courtesy: a failed write to stderr does not stop the fit.
        let _ = writeln!(std::io::stderr(), "{line}");
    }
}

/// Copies the bench session's sensors file (`NAME.sensors.json` beside the log), checked, to
/// `sensors.json` beside the nets: a run that reads the bench's own flow meter and gauge takes
/// their gains from it. Returns where it went, or `None` for a log without one (a lab's).
fn copy_session_sensors(data: &Path, out: &Path) -> Result<Option<PathBuf>> {
    let from = data.with_extension("sensors.json");
    if !from.exists() {
        return Ok(None);
    }
    let text = std::fs::read_to_string(&from)
        .with_context(|| format!("cannot read {}", from.display()))?;
    SessionSensors::parse(&text, &from.display().to_string())?;
    let to = out.join("sensors.json");
    std::fs::write(&to, &text).with_context(|| format!("cannot write {}", to.display()))?;
    Ok(Some(to))
}

/// `net_d=20x20` -> ("net_d", [20, 20]).
fn parse_hidden(spec: &str) -> Result<(&str, Vec<usize>)> {
    let Some((name, sizes)) = spec.split_once('=') else {
        usage!("--hidden {spec}: expected NAME=SIZES, e.g. net_a=10 or net_d=20x20");
    };
    let sizes = sizes
        .split('x')
        .map(|n| match n.trim().parse::<usize>() {
            Ok(v) if (1..=softleg_nets::MAX_WIDTH).contains(&v) => Ok(v),
            _ => usage!(
                "--hidden {spec}: '{n}' is not a layer size from 1 to {}",
                softleg_nets::MAX_WIDTH
            ),
        })
        .collect::<Result<Vec<_>>>()?;
    Ok((name, sizes))
}

#[derive(Serialize)]
struct FitReport<'a> {
    data: String,
    data_sha256: String,
    config: &'a FitAllConfig,
    nets: &'a [ReportRow],
}

fn print_fit_table(rows: &[ReportRow]) -> Result<()> {
    outln!(
        "| net | inputs -> outputs | hidden | params | gamma | epochs (paper) | train MSE (paper) | train R2 (paper) | held-out MSE | held-out R2 | held-out max err | CV MSE | CV R2 | monotonic |"
    )?;
    outln!("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")?;
    for r in rows {
        let names = |qs: &[Quantity]| {
            qs.iter()
                .map(|q| q.name_unit().0)
                .collect::<Vec<_>>()
                .join(", ")
        };
        let (cv_mse, cv_r2) = r
            .cross_validation
            .as_ref()
            .map_or(("-".to_string(), "-".to_string()), |c| {
                (format!("{:.4}", c.mse), format!("{:.5}", c.r2))
            });
        let violations: usize = r.monotonicity.trends.iter().map(|t| t.violations).sum();
        let checks: usize = r.monotonicity.trends.iter().map(|t| t.checked).sum();
        outln!(
            "| {} | [{}] -> [{}] | {:?} | {} | {:.1} | {} ({}) | {:.4} ({}) | {:.5} ({}) | {:.4} | {:.5} | {:.3} | {} | {} | {} |",
            r.name,
            names(&r.inputs),
            names(&r.outputs),
            r.hidden,
            r.parameters,
            r.gamma,
            r.epochs,
            r.paper.iterations,
            r.training.mse,
            r.paper.mse,
            r.training.r2,
            r.paper.r2,
            r.held_out.mse,
            r.held_out.r2,
            r.held_out.max_abs_error,
            cv_mse,
            cv_r2,
            if violations == 0 {
                format!("yes ({checks} checks)")
            } else {
                format!("NO: {violations} of {checks}")
            },
        )?;
    }
    Ok(())
}

#[derive(Serialize)]
struct EvalRow {
    name: String,
    metrics: Metrics,
}

pub fn eval(args: EvalArgs) -> Result<()> {
    let mut log = BenchLog::read_csv(&args.data)?;
    if let Some(path) = &args.calibration {
        log = crate::calibrate_cmd::read_calibration(path)?
            .factors
            .apply_to_log(&log);
    }
    let mut rows = Vec::new();
    for spec in &PAPER_NETS {
        let file = format!("{}.json", spec.name);
        let path = crate::assets::net_source(args.nets.as_deref(), &file);
        let (_, net) = crate::assets::net(args.nets.as_deref(), &file)?;
        let quantities = |signals: &[softleg_nets::Signal]| -> Result<Vec<Quantity>> {
            signals
                .iter()
                .map(|s| {
                    Quantity::from_name(&s.name).with_context(|| {
                        format!("{path}: signal {} is not a bench-log quantity", s.name)
                    })
                })
                .collect()
        };
        let data = dataset(
            &log,
            &quantities(net.inputs())?,
            &quantities(net.outputs())?,
        );
        let m = metrics(&net, &data).with_context(|| format!("evaluating {path}"))?;
        rows.push(EvalRow {
            name: spec.name.to_string(),
            metrics: m,
        });
    }
    if args.json {
        outln!(
            "{}",
            serde_json::to_string_pretty(&rows).context("serialising the evaluation")?
        )?;
    } else {
        outln!("{} ({} samples)", args.data.display(), log.rows.len())?;
        outln!("| net | MSE | R2 | max abs error |")?;
        outln!("|---|---|---|---|")?;
        for r in &rows {
            outln!(
                "| {} | {:.4} | {:.5} | {:.3} |",
                r.name,
                r.metrics.mse,
                r.metrics.r2,
                r.metrics.max_abs_error
            )?;
        }
    }
    Ok(())
}
