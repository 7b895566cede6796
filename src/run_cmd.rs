//! `softleg run`: one scenario, its time series and its summary.

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::{Args, ValueEnum};
use softleg_record::{RecordConfig, RrdRecorder};
use softleg_scenario::{Feedback, LoadMode, PlantKind, Scenario, shipped};

#[derive(Debug, Clone, Copy, ValueEnum)]
enum FeedbackArg {
    Measured,
    Estimated,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
enum LoadArg {
    Multibody,
    ClosedForm,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
enum PlantArg {
    Nn,
    Bench,
}

#[derive(Debug, Args)]
pub struct RunArgs {
    /// Scenario file (TOML). Without one, the built-in squat_to_stand_45kg.
    scenario: Option<PathBuf>,
    /// Close the loop on the true (measured) or the estimated angle; overrides the file.
    #[arg(long, value_enum)]
    feedback: Option<FeedbackArg>,
    /// Loads from the Rapier leg or the paper's closed-form functions; overrides the file.
    #[arg(long, value_enum)]
    load: Option<LoadArg>,
    /// The neural plant (the paper) or the calibrated surrogate; overrides the file.
    #[arg(long, value_enum)]
    plant: Option<PlantArg>,
    /// Physics time step, s; overrides the file.
    #[arg(long)]
    dt_s: Option<f64>,
    /// Output directory for NAME.csv and NAME.summary.json.
    #[arg(long, default_value = "out")]
    out: PathBuf,
    /// Print the summary JSON instead of the short table.
    #[arg(long)]
    json: bool,
    /// Do not write the Rerun recording (DIR/NAME.rrd).
    #[arg(long)]
    no_rrd: bool,
    /// Recording period, ms of simulated time.
    #[arg(long, default_value_t = 10.0)]
    rrd_period_ms: f64,
}

pub fn run(args: RunArgs) -> Result<()> {
    let mut scenario = match &args.scenario {
        Some(path) => Scenario::from_path(path)?,
        None => Scenario::shipped(shipped::DEFAULT_SCENARIO)?,
    };
    let f = &mut scenario.file;
    if let Some(v) = args.feedback {
        f.feedback = match v {
            FeedbackArg::Measured => Feedback::Measured,
            FeedbackArg::Estimated => Feedback::Estimated,
        };
    }
    if let Some(v) = args.load {
        f.load = match v {
            LoadArg::Multibody => LoadMode::Multibody,
            LoadArg::ClosedForm => LoadMode::ClosedForm,
        };
    }
    if let Some(v) = args.plant {
        f.plant = match v {
            PlantArg::Nn => PlantKind::Nn,
            PlantArg::Bench => PlantKind::Bench,
        };
    }
    if let Some(dt) = args.dt_s {
        f.physics.dt_s = dt;
    }
    f.validate().context("--dt-s")?;
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create {}", args.out.display()))?;
    let rrd = args.out.join(format!("{}.rrd", scenario.name));
    let out = if args.no_rrd {
        scenario.run()
    } else {
        let config = RecordConfig {
            period_s: args.rrd_period_ms * 1e-3,
            ..RecordConfig::default()
        };
        let mut recorder = RrdRecorder::to_file(&rrd, config).context("--rrd-period-ms")?;
        let out = scenario.run_observed(&mut recorder);
        // The file's footer is written here, whether or not the run failed.
        recorder.close()?;
        out
    }
    .with_context(|| format!("scenario {}", scenario.name))?;
    let csv = args.out.join(format!("{}.csv", scenario.name));
    std::fs::write(&csv, out.series.to_csv())
        .with_context(|| format!("cannot write {}", csv.display()))?;
    let json_path = args.out.join(format!("{}.summary.json", scenario.name));
    let json = out.summary.to_json();
    std::fs::write(&json_path, format!("{json}\n"))
        .with_context(|| format!("cannot write {}", json_path.display()))?;
    if args.json {
        println!("{json}");
        return Ok(());
    }
    let s = &out.summary;
    println!(
        "{}: {} load, {} feedback, {} plant; {} steps of {} s in {:.1} ms; completed: {}{}",
        s.name,
        serde_json::to_value(s.load)?.as_str().unwrap_or("?"),
        serde_json::to_value(s.feedback)?.as_str().unwrap_or("?"),
        serde_json::to_value(s.plant)?.as_str().unwrap_or("?"),
        s.steps,
        s.physics_dt_s,
        s.wall_s * 1e3,
        s.completed,
        s.completed_at_s
            .map_or(String::new(), |t| format!(" (at {t:.2} s)"))
    );
    println!(
        "{:<6} {:>8} {:>8} {:>8} {:>8} {:>9} {:>8} {:>8} {:>8} {:>9} {:>9}",
        "joint",
        "start",
        "target",
        "final",
        "t95 s",
        "overshoot",
        "peak kPa",
        "end kPa",
        "end g",
        "flow max",
        "flow min"
    );
    for (joint, a) in &s.actuators {
        println!(
            "{:<6} {:>8.2} {:>8.2} {:>8.2} {:>8} {:>9.2} {:>8.2} {:>8.2} {:>8.3} {:>9.1} {:>9.1}",
            joint,
            a.start_deg,
            a.target_deg,
            a.final_angle_deg,
            a.time_to_95_s.map_or("-".into(), |t| format!("{t:.2}")),
            a.overshoot_deg,
            a.peak_pressure_kpa,
            a.final_pressure_kpa,
            a.final_mass_g,
            a.max_flow_dm3_min,
            a.min_flow_dm3_min
        );
    }
    if args.no_rrd {
        println!("wrote {} and {}", csv.display(), json_path.display());
    } else {
        println!(
            "wrote {}, {} and {}",
            csv.display(),
            json_path.display(),
            rrd.display()
        );
    }
    Ok(())
}
