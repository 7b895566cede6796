//! The `softleg` command line: one subcommand per stage of the data path.
//!
//! Errors are handled once, here: every command returns `anyhow::Result`, and `main` prints
//! the chain on one line and exits non-zero. Output goes through [`out`]: a stdout closed by
//! its reader (`softleg run | head -1`) ends the command quietly, with status 0.

use std::process::ExitCode;

use clap::Parser;

#[macro_use]
mod out;

mod assets;
mod bench_cmd;
mod calibrate_cmd;
mod coverage_cmd;
mod estimate_cmd;
mod fit_cmd;
mod run_cmd;
mod run_print;
mod statics_cmd;
mod sweep_cmd;

/// `softleg --version`: the crate version and the git revision it was built from (build.rs).
const VERSION: &str = concat!(
    env!("CARGO_PKG_VERSION"),
    " (",
    env!("SOFTLEG_GIT_REV"),
    ")"
);

/// Simulator of a pneumatic soft knee/ankle actuator (Shi & Wijesundara 2026) on a leg.
#[derive(Debug, Parser)]
#[command(name = "softleg", version = VERSION, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, clap::Subcommand)]
enum Command {
    /// The virtual test bench: generate a bench log (training data) from the calibrated
    /// actuator surrogate, query its static equilibria, or check a lab's bench log.
    Bench(bench_cmd::BenchArgs),
    /// Train the paper's four nets (Bayesian-regularized Levenberg-Marquardt) on a bench log,
    /// write them as model files, and report their errors and trends.
    Fit(fit_cmd::FitArgs),
    /// Evaluate nets (the built-in ones, or a directory's) on a bench log: MSE, R-squared and
    /// largest error per net.
    Eval(fit_cmd::EvalArgs),
    /// The torques that hold the leg still at a posture (the hip balancing the payload over
    /// the paper's line of gravity), from the multibody, beside the paper's closed-form loads.
    Statics(statics_cmd::StaticsArgs),
    /// Runs a scenario: the soft actuators on the leg (or the paper's closed-form joints) under
    /// their sensorless controllers, with the person's protocol conditions it lists.
    Run(run_cmd::RunArgs),
    /// Replays a bench log through the sensorless estimator (angle and torque from flow and
    /// pressure) and writes the estimates beside the measured values.
    Estimate(estimate_cmd::EstimateArgs),
    /// Runs a sweep: a grid of runs of one scenario over any of its fields (payload x pressure
    /// cap, fault kinds, ...), on every core or as one shard of many.
    Sweep(sweep_cmd::SweepArgs),
    /// Merges the outputs of sweep shards into one table.
    SweepMerge(sweep_cmd::MergeArgs),
    /// Which of a run's states lie outside the convex hull of a bench log's training inputs
    /// (where the nets fitted to it extrapolate), per joint: as the estimator and as the plant
    /// see them.
    Coverage(coverage_cmd::CoverageArgs),
    /// A unit calibration without an angle sensor: reads a calibration session (a syringe's
    /// known mass step and a ramp on a stop) and writes the unit's flow-meter and gauge factors
    /// against the unit the nets were fitted on.
    Calibrate(calibrate_cmd::CalibrateArgs),
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(err) => return usage_error(err),
    };
    let result = match cli.command {
        Command::Bench(args) => bench_cmd::run(args),
        Command::Fit(args) => fit_cmd::fit(args),
        Command::Eval(args) => fit_cmd::eval(args),
        Command::Statics(args) => statics_cmd::run(args),
        Command::Run(args) => run_cmd::run(args),
        Command::Estimate(args) => estimate_cmd::run(args),
        Command::Sweep(args) => sweep_cmd::sweep(args),
        Command::SweepMerge(args) => sweep_cmd::merge(args),
        Command::Coverage(args) => coverage_cmd::run(args),
        Command::Calibrate(args) => calibrate_cmd::run(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        // The reader has what it wanted: no error line.
        Err(err) if out::is_closed(&err) => ExitCode::SUCCESS,
        Err(err) if out::is_usage(&err) => {
            eprintln!("error: {err:#} (see 'softleg --help')");
            ExitCode::from(2)
        }
        Err(err) => {
            eprintln!("error: {err:#}");
            ExitCode::FAILURE
        }
    }
}

/// Help and version go to stdout with success; a usage mistake is reported on one line.
fn usage_error(err: clap::Error) -> ExitCode {
    use clap::error::ErrorKind;
    match err.kind() {
        ErrorKind::DisplayHelp | ErrorKind::DisplayVersion => match out!("{err}") {
            Err(e) if !out::is_closed(&e) => {
                eprintln!("error: {e:#}");
                ExitCode::FAILURE
            }
            _ => ExitCode::SUCCESS,
        },
        ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand => {
            eprint!("{err}");
            ExitCode::from(2)
        }
        _ => {
            // clap's message runs until the usage block; fold it onto one line.
            let text = err.to_string();
            let message: Vec<&str> = text
                .lines()
                .map(str::trim)
                .take_while(|l| !l.is_empty())
                .collect();
            eprintln!("{} (see 'softleg --help')", message.join(" "));
            ExitCode::from(2)
        }
    }
}
