//! `softleg run`: one scenario, its time series and its summary.

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::Args;
use softleg_record::{RecordConfig, RrdRecorder};
use softleg_scenario::{Condition, Feedback, LoadMode, PlantKind, Scenario, shipped};
use softleg_units::convert::{ms_to_s, s_to_ms};
use softleg_units::{Positive, Quantity};

#[derive(Debug, Args)]
pub struct RunArgs {
    /// Scenario file (TOML). Without one, the built-in squat_to_stand_45kg.
    scenario: Option<PathBuf>,
    /// Close the loop on the true (measured) or the estimated angle; overrides the file.
    #[arg(long, value_enum)]
    feedback: Option<Feedback>,
    /// Loads from the Rapier leg or the paper's closed-form functions; overrides the file.
    #[arg(long, value_enum)]
    load: Option<LoadMode>,
    /// The neural plant (the paper) or the calibrated surrogate; overrides the file.
    #[arg(long, value_enum)]
    plant: Option<PlantKind>,
    /// Physics time step, s; overrides the file.
    #[arg(long, allow_negative_numbers = true)]
    dt_s: Option<Positive>,
    /// Seed of the sensors' drawn errors and noise (actuator i draws from seed + i); overrides
    /// the file.
    #[arg(long)]
    seed: Option<u64>,
    /// The protocol's conditions to record, in order (for example
    /// no-exo,zero-torque,assist-naive,assist); overrides the file's [protocol]. All but assist
    /// need the human wearer.
    #[arg(long, value_enum, value_delimiter = ',')]
    conditions: Option<Vec<Condition>>,
    /// Practice trials of the movement in each condition before it is recorded; overrides the
    /// file's [protocol] habituation_trials (0: everyone on first contact).
    #[arg(long)]
    habituation_trials: Option<u32>,
    /// Output directory for NAME.csv and NAME.summary.json.
    #[arg(long, default_value = "out")]
    out: PathBuf,
    /// Print the summary JSON instead of the short table.
    #[arg(long)]
    json: bool,
    /// Do not write the Rerun recording (DIR/NAME.rrd).
    #[arg(long)]
    no_rrd: bool,
    /// Stream the recording to a running Rerun viewer at this URL instead of writing
    /// DIR/NAME.rrd (for example rerun+http://127.0.0.1:9876/proxy).
    #[arg(long)]
    connect: Option<String>,
    /// How long to wait for the viewer when closing the stream, s.
    #[arg(long, default_value = "2", allow_negative_numbers = true)]
    connect_timeout_s: Positive,
    /// Do not draw the figure (DIR/NAME.png).
    #[arg(long)]
    no_png: bool,
    /// Recording period, ms of simulated time.
    #[arg(long, default_value = "10", allow_negative_numbers = true)]
    rrd_period_ms: Positive,
}

pub fn run(args: RunArgs) -> Result<()> {
    let mut scenario = match &args.scenario {
        Some(path) => Scenario::from_path(path)?,
        None => Scenario::shipped(shipped::DEFAULT_SCENARIO)?,
    };
    apply_overrides(&mut scenario, &args)?;
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create {}", args.out.display()))?;
    let rrd = args.out.join(format!("{}.rrd", scenario.name));
    let mut recorder = recorder(&args, &rrd)?;
    let protocol = match recorder.as_mut() {
        Some(r) => scenario.run_protocol(r),
        None => scenario.run_protocol(&mut softleg_scenario::Unobserved),
    };
    // With more than one condition, the recording carries each one's wearer torques.
    let logged = match (&protocol, recorder.as_mut()) {
        (Ok(p), Some(r)) if p.runs.len() > 1 => p
            .runs
            .iter()
            .try_for_each(|(c, run)| r.log_condition(c.key(), &run.series))
            .and_then(|()| match &p.main().summary.habituation {
                Some(h) => r.log_learning_curves(h),
                None => Ok(()),
            }),
        _ => Ok(()),
    };
    // The recording is closed (its footer written, or the viewer given its bounded wait)
    // whether or not the run failed.
    let closed = recorder.map_or(Ok(()), RrdRecorder::close);
    let protocol = protocol.with_context(|| format!("scenario {}", scenario.name))?;
    logged.context("the recording of the conditions")?;
    let out = protocol.main();
    let mut written = write_outputs(&args, &scenario, &protocol)?;
    for (k, (c, run)) in protocol.runs.iter().enumerate() {
        if k != protocol.main {
            let csv = args.out.join(format!("{}.{}.csv", scenario.name, c.key()));
            std::fs::write(&csv, run.series.to_csv())
                .with_context(|| format!("cannot write {}", csv.display()))?;
            written.push(csv.display().to_string());
        }
    }
    closed?;
    if args.json {
        outln!("{}", out.summary.to_json())?;
        return Ok(());
    }
    print_table(&out.summary)?;
    let order: Vec<Condition> = protocol.runs.iter().map(|(c, _)| *c).collect();
    print_conditions(&out.summary, &order)?;
    print_faults(&out.summary)?;
    if !args.no_rrd && args.connect.is_none() {
        written.insert(2, rrd.display().to_string());
    }
    outln!("wrote {}", written.join(", "))?;
    Ok(())
}

/// The command line's overrides of the file.
fn apply_overrides(scenario: &mut Scenario, args: &RunArgs) -> Result<()> {
    scenario
        .edit(|f| {
            f.feedback = args.feedback.unwrap_or(f.feedback);
            f.load = args.load.unwrap_or(f.load);
            f.plant = args.plant.unwrap_or(f.plant);
            f.physics.dt_s = args.dt_s.unwrap_or(f.physics.dt_s);
            f.seed = args.seed.unwrap_or(f.seed);
            if let Some(c) = &args.conditions {
                f.protocol.conditions = c.clone();
            }
            if let Some(n) = args.habituation_trials {
                f.protocol.habituation_trials = Some(n);
            }
        })
        .context("the command line's overrides")
}

/// The recorder the flags ask for: a file, a stream to a viewer, or none.
fn recorder(args: &RunArgs, rrd: &std::path::Path) -> Result<Option<RrdRecorder>> {
    let config = RecordConfig {
        period_s: args.rrd_period_ms.map(ms_to_s).context("--rrd-period-ms")?,
        ..RecordConfig::default()
    };
    Ok(match (&args.connect, args.no_rrd) {
        (Some(url), _) => Some(
            RrdRecorder::connect(
                url,
                config,
                std::time::Duration::try_from_secs_f64(args.connect_timeout_s.get())
                    .context("--connect-timeout-s")?,
            )
            .context("--connect")?,
        ),
        (None, false) => Some(RrdRecorder::to_file(rrd, config).context("--rrd-period-ms")?),
        (None, true) => None,
    })
}

fn mode_names(s: &softleg_scenario::Summary) -> Result<[String; 3]> {
    let name = |v: serde_json::Value| v.as_str().unwrap_or("?").to_string();
    Ok([
        name(serde_json::to_value(s.load)?),
        name(serde_json::to_value(s.feedback)?),
        name(serde_json::to_value(s.plant)?),
    ])
}

/// Writes the CSV, the summary and (unless turned off) the figure; returns what it wrote.
fn write_outputs(
    args: &RunArgs,
    scenario: &Scenario,
    protocol: &softleg_scenario::ProtocolOutput,
) -> Result<Vec<String>> {
    let out = protocol.main();
    let csv = args.out.join(format!("{}.csv", scenario.name));
    std::fs::write(&csv, out.series.to_csv())
        .with_context(|| format!("cannot write {}", csv.display()))?;
    let json_path = args.out.join(format!("{}.summary.json", scenario.name));
    std::fs::write(&json_path, format!("{}\n", out.summary.to_json()))
        .with_context(|| format!("cannot write {}", json_path.display()))?;
    let mut written = vec![csv.display().to_string(), json_path.display().to_string()];
    if !args.no_png {
        let png = args.out.join(format!("{}.png", scenario.name));
        let s = &out.summary;
        let [load, feedback, plant] = mode_names(s)?;
        let title = format!(
            "{}: {load} load, {feedback} feedback, {plant} plant, payload {} kg; completed: {}",
            s.name, s.payload_kg, s.completed
        );
        let joints: Vec<String> = scenario
            .file()
            .actuators
            .iter()
            .map(|a| a.joint.clone())
            .collect();
        if protocol.runs.len() > 1 {
            let conditions = protocol.series_by_condition();
            let leg_joints = ["ankle", "knee", "hip"].map(String::from);
            softleg_record::figure::write_run_png_with_conditions(
                &png,
                &title,
                &out.series,
                &joints,
                &conditions,
                &leg_joints,
            )?;
        } else {
            softleg_record::figure::write_run_png(&png, &title, &out.series, &joints)?;
        }
        written.push(png.display().to_string());
    }
    Ok(written)
}

/// The short table: one line for the run, one per actuator.
fn print_table(s: &softleg_scenario::Summary) -> Result<()> {
    let [load, feedback, plant] = mode_names(s)?;
    outln!(
        "{}: {load} load, {feedback} feedback, {plant} plant; {} steps of {} s in {:.1} ms; completed: {}{}",
        s.name,
        s.steps,
        s.physics_dt_s,
        s_to_ms(s.wall_s),
        s.completed,
        s.completed_at_s
            .map_or(String::new(), |t| format!(" (at {t:.2} s)"))
    )?;
    outln!(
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
    )?;
    for (joint, a) in &s.actuators {
        outln!(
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
        )?;
    }
    Ok(())
}

/// The protocol's table: per condition (in the order run) its outcome, then per wearer joint
/// the wearer's peak moments, positive work, strength margin, time at its strength, torque
/// above 2 Hz and tracking error; then the reductions against no-exo.
fn print_conditions(s: &softleg_scenario::Summary, order: &[Condition]) -> Result<()> {
    if s.conditions.is_empty() {
        return Ok(());
    }
    if let Some(h) = &s.habituation {
        outln!(
            "practice: {} trials of the movement in each condition before its recorded trial (assist-naive: the first assisted one)",
            h.trials
        )?;
    }
    outln!(
        "{:<12} {:<6} {:>10} {:>9} {:>9} {:>8} {:>9} {:>8} {:>8}",
        "condition",
        "joint",
        "peak ext",
        "peak flex",
        "pos work",
        "margin",
        "saturated",
        "osc >2Hz",
        "rms err"
    )?;
    for c in order {
        let Some(cs) = s.conditions.get(c.key()) else {
            continue;
        };
        let outcome = match (&cs.failure, cs.completed_at_s) {
            (None, Some(t)) => format!("completed (standing from {t:.2} s)"),
            (Some(f), _) => format!(
                "not completed: {} at {:.2} s: {}",
                f.joint, f.time_s, f.what
            ),
            (None, None) => "not completed".into(),
        };
        outln!(
            "{:<12} {outcome}; limiting joint: {}",
            c.name(),
            cs.limiting_joint.as_deref().unwrap_or("-")
        )?;
        for (j, e) in &cs.joints {
            let err = cs.rms_tracking_error_deg.get(j).copied().flatten();
            outln!(
                "{:<12} {:<6} {:>8.1}Nm {:>7.1}Nm {:>8.1}J {:>8} {:>8.2}s {:>6}Nm {:>5}deg",
                "",
                j,
                e.peak_extension_nm,
                e.peak_flexion_nm,
                e.positive_work_j,
                e.strength_margin.map_or("-".into(), |m| format!("{m:.2}")),
                e.saturated_s,
                e.oscillation_rms_nm
                    .map_or("-".into(), |v| format!("{v:.1}")),
                err.map_or("-".into(), |v| format!("{v:.2}"))
            )?;
        }
    }
    let pct = |v: Option<f64>| v.map_or("-".into(), |v| format!("{v:.1} %"));
    for (label, reductions) in [
        ("reduction (assist against no-exo)", &s.reductions),
        (
            "reduction (assist-naive against no-exo)",
            &s.reductions_naive,
        ),
    ] {
        for (j, r) in reductions {
            outln!(
                "{label} {:<6} peak extension {}, positive work {}",
                j,
                pct(r.peak_extension_pct),
                pct(r.positive_work_pct)
            )?;
        }
    }
    Ok(())
}

/// The faults injected and found, one line each, and every ERROR event (a fault found, a fault
/// missed) to standard error as well.
fn print_faults(s: &softleg_scenario::Summary) -> Result<()> {
    for e in &s.events {
        if e.level == softleg_scenario::Level::Error {
            eprintln!("error: {} at {:.2} s: {}", e.joint, e.time_s, e.what);
        }
    }
    let Some(safety) = &s.safety else {
        return Ok(());
    };
    let time = |t: Option<f64>| t.map_or("never".to_string(), |t| format!("{t:.2} s"));
    for (joint, f) in &safety.faults {
        let injected = match (&f.kind, f.onset_s) {
            (Some(kind), Some(onset)) => format!(
                "{kind} injected at {onset:.2} s, changed the device from {}",
                time(f.effective_s)
            ),
            _ => "no fault injected".to_string(),
        };
        let found = match (f.detected_s, &f.kind_guess) {
            (Some(d), Some(guess)) => format!(
                "found at {d:.2} s{} as {guess}{}",
                f.latency_s
                    .map_or(String::new(), |l| format!(" ({l:.2} s after onset)")),
                match f.guessed_right {
                    Some(true) => " (right)",
                    Some(false) => " (wrong kind)",
                    None => "",
                }
            ),
            _ if f.missed => "MISSED by the control box".to_string(),
            _ => "not found (it changed nothing)".to_string(),
        };
        let alarm = if f.false_alarm { " FALSE ALARM;" } else { "" };
        outln!(
            "fault {joint}: {injected}; {found};{alarm} response {}",
            f.response
        )?;
    }
    if !safety.faults.is_empty() {
        let exceeded = safety
            .range_exceeded_deg
            .iter()
            .map(|(j, d)| format!("{j} {d:.2} deg"))
            .collect::<Vec<_>>()
            .join(", ");
        let leaked: f64 = safety.leaked_g.values().sum();
        outln!("past the joints' limits: {exceeded}; air leaked {leaked:.3} g")?;
    }
    Ok(())
}
