//! `softleg run`: one scenario, its time series and its summary.

use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use clap::Args;
use softleg_record::{RecordConfig, RrdRecorder};
use softleg_scenario::file::ControlSpec;
use softleg_scenario::{Condition, Feedback, LoadMode, PlantKind, Scenario, shipped};
use softleg_units::convert::ms_to_s;
use softleg_units::{NonNegative, Positive, Quantity};

use crate::run_print;

#[derive(Debug, Args)]
pub struct RunArgs {
    /// The scenario: a file (TOML), or a shipped scenario's name (knee_45kg, ...; see
    /// scenarios/). Without one, the built-in squat_to_stand_45kg.
    #[arg(value_name = "SCENARIO")]
    scenario: Option<String>,
    /// Payload on the leg, kg; overrides the file.
    #[arg(long, allow_negative_numbers = true)]
    payload_kg: Option<NonNegative>,
    /// The torque-assist controllers' ratio (the part of the joint's gravity load the bag
    /// carries): RATIO for every torque-assist actuator, or JOINT=RATIO; overrides the file.
    #[arg(
        long,
        value_name = "[JOINT=]RATIO",
        value_delimiter = ',',
        allow_negative_numbers = true
    )]
    assist_ratio: Vec<JointValue>,
    /// The bags' pressure cap (relief valve), gauge kPa: KPA for every actuator, or JOINT=KPA;
    /// overrides the file's cap_kpa.
    #[arg(
        long,
        value_name = "[JOINT=]KPA",
        value_delimiter = ',',
        allow_negative_numbers = true
    )]
    cap_kpa: Vec<JointValue>,
    /// Simulated time, s; overrides the file.
    #[arg(long, allow_negative_numbers = true)]
    duration_s: Option<Positive>,
    /// Close the loop on the true (measured) or the estimated angle; overrides the file.
    #[arg(long, value_enum)]
    feedback: Option<Feedback>,
    /// Loads from the Rapier leg or the paper's closed-form functions; overrides the file.
    #[arg(long, value_enum)]
    load: Option<LoadMode>,
    /// The calibrated surrogate (default on the leg) or the neural plant (the paper; default in
    /// closed-form mode); overrides the file.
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
    /// The leg model (URDF); overrides the file's physics.urdf (default: the built-in
    /// assets/leg.urdf).
    #[arg(long, value_name = "FILE")]
    urdf: Option<PathBuf>,
    /// Directory with net_a.json, net_b.json, net_c.json; overrides the file's nets.dir
    /// (default: the built-in assets/nets).
    #[arg(long, value_name = "DIR")]
    nets: Option<PathBuf>,
    /// A unit's calibrations, DIR/NAME.json for each worn actuator (`softleg calibrate
    /// --scenario ... --out DIR`); overrides the file's actuators[].calibration.
    #[arg(long, value_name = "DIR")]
    calibration: Option<PathBuf>,
    /// Output directory for NAME.csv, NAME.summary.json, NAME.rrd and NAME.png.
    #[arg(long, default_value = "out")]
    out: PathBuf,
    /// Print the summary JSON instead of the tables.
    #[arg(long)]
    json: bool,
    /// Print the tables only: no legends, no warnings on stderr, no list of files written
    /// (errors are still printed).
    #[arg(long, short)]
    quiet: bool,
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

/// `VALUE` for every actuator, or `JOINT=VALUE` for one.
#[derive(Debug, Clone, PartialEq)]
pub struct JointValue {
    joint: Option<String>,
    value: f64,
}

impl std::str::FromStr for JointValue {
    type Err = String;

    fn from_str(s: &str) -> Result<JointValue, String> {
        let (joint, number) = match s.split_once('=') {
            Some((j, v)) if !j.trim().is_empty() => (Some(j.trim().to_string()), v),
            Some(_) => return Err(format!("'{s}' has no joint before '='")),
            None => (None, s),
        };
        let value: f64 = number
            .trim()
            .parse()
            .map_err(|_| format!("'{}' is not a number", number.trim()))?;
        if !value.is_finite() {
            return Err(format!("'{}' is not a finite number", number.trim()));
        }
        Ok(JointValue { joint, value })
    }
}

impl std::fmt::Display for JointValue {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match &self.joint {
            Some(j) => write!(f, "{j}={}", self.value),
            None => write!(f, "{}", self.value),
        }
    }
}

/// The scenario the argument names: a shipped scenario's bare name (no folder, no `.toml`)
/// unless a file of that name is here, else a file; without one, the built-in default.
pub(crate) fn load(arg: Option<&str>) -> Result<Scenario> {
    let Some(arg) = arg else {
        return Ok(Scenario::shipped(shipped::DEFAULT_SCENARIO)?);
    };
    let path = std::path::Path::new(arg);
    let bare = !arg.contains(['/', '\\', '.']);
    if bare && !path.is_file() {
        if shipped::scenario(arg).is_some() {
            return Ok(Scenario::shipped(arg)?);
        }
        bail!(
            "no shipped scenario '{arg}' and no file of that name here (shipped: {})",
            shipped::scenario_names().join(", ")
        );
    }
    if !path.is_file() {
        let stem = path
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or_default();
        let hint = if shipped::scenario(stem).is_some() {
            format!(" (the shipped scenario of that name is '{stem}', without folder or .toml)")
        } else {
            String::new()
        };
        bail!("cannot read scenario file {arg}: not a file{hint}");
    }
    Ok(Scenario::from_path(path)?)
}

pub fn run(args: RunArgs) -> Result<()> {
    let mut scenario = load(args.scenario.as_deref())?;
    // A flag's value the scenario refuses is a malformed command line (exit 2).
    if let Err(e) = apply_overrides(&mut scenario, &args) {
        usage!("{e:#}");
    }
    let cautions = scenario.preflight()?;
    if !args.quiet {
        for c in &cautions {
            eprintln!("warning: {c}");
        }
    }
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
    if !args.no_rrd && args.connect.is_none() {
        written.insert(2, rrd.display().to_string());
    }
    let report = run_print::Report {
        scenario: &scenario,
        protocol: &protocol,
        legends: !args.quiet,
    };
    report.print()?;
    if !args.quiet {
        let count = run_print::print_warnings(&out.summary, &protocol, &cautions);
        let main = protocol.runs[protocol.main].0.name();
        let others = if count.others > 0 {
            format!(", {} in the other conditions", count.others)
        } else {
            String::new()
        };
        if count.main + count.others > 0 {
            outln!(
                "warnings (on stderr): {} in the {main} run, counted with its events in {}.summary.json{others}",
                count.main,
                scenario.name
            )?;
        }
        outln!("wrote {}", shortened(&written))?;
    }
    Ok(())
}

/// The files written, each after the first without the part it shares with the first
/// (`out/run.csv, .summary.json, .rrd`).
fn shortened(written: &[String]) -> String {
    let Some(first) = written.first() else {
        return String::new();
    };
    let stem = first.strip_suffix(".csv").unwrap_or(first);
    let rest = written[1..]
        .iter()
        .map(|w| w.strip_prefix(stem).unwrap_or(w).to_string());
    std::iter::once(first.clone())
        .chain(rest)
        .collect::<Vec<_>>()
        .join(", ")
}

/// The command line's overrides of the file, each refused under its flag's name.
fn apply_overrides(scenario: &mut Scenario, args: &RunArgs) -> Result<()> {
    if let Some(p) = args.payload_kg {
        edit(scenario, &format!("--payload-kg {}", p.get()), &|f| {
            f.payload_kg = p
        })?;
    }
    if let Some(d) = args.duration_s {
        edit(scenario, &format!("--duration-s {}", d.get()), &|f| {
            f.duration_s = d
        })?;
    }
    for jv in &args.cap_kpa {
        let flag = format!("--cap-kpa {jv}");
        let targets = actuators_for(scenario, jv, &flag, |_| true)?;
        let cap = Positive::new(jv.value).map_err(|e| anyhow::anyhow!("{flag}: {e}"))?;
        edit(scenario, &flag, &|f| {
            for &i in &targets {
                f.actuators[i].set_cap_kpa(cap);
            }
        })?;
    }
    for jv in &args.assist_ratio {
        let flag = format!("--assist-ratio {jv}");
        let targets = actuators_for(scenario, jv, &flag, |a| {
            matches!(a.control, Some(ControlSpec::TorqueAssist(_)))
        })?;
        let ratio = NonNegative::new(jv.value).map_err(|e| anyhow::anyhow!("{flag}: {e}"))?;
        edit(scenario, &flag, &|f| {
            for &i in &targets {
                if let Some(ControlSpec::TorqueAssist(t)) = &mut f.actuators[i].control {
                    t.assist_ratio = ratio;
                }
            }
        })?;
    }
    apply_settings(scenario, args)
}

/// A flag's change of the file, refused under the flag's name.
fn edit(
    s: &mut Scenario,
    flag: &str,
    change: &dyn Fn(&mut softleg_scenario::ScenarioFile),
) -> Result<()> {
    s.edit(change).with_context(|| flag.to_string())
}

/// The modes, the step, the seed, the protocol and the assets from the flags.
fn apply_settings(scenario: &mut Scenario, args: &RunArgs) -> Result<()> {
    let urdf = args
        .urdf
        .as_deref()
        .map(crate::assets::absolute)
        .transpose()?;
    let nets = args
        .nets
        .as_deref()
        .map(crate::assets::absolute)
        .transpose()?;
    // The modes together: each is legal alone, and a rule between them (the human wearer needs
    // the leg) is theirs jointly.
    edit(scenario, "--feedback, --load, --plant", &|f| {
        f.feedback = args.feedback.unwrap_or(f.feedback);
        f.load = args.load.unwrap_or(f.load);
        f.plant = args.plant.or(f.plant);
    })?;
    if let Some(dt) = args.dt_s {
        edit(scenario, &format!("--dt-s {}", dt.get()), &|f| {
            f.physics.dt_s = dt
        })?;
    }
    if let Some(seed) = args.seed {
        edit(scenario, &format!("--seed {seed}"), &|f| f.seed = seed)?;
    }
    if let Some(c) = &args.conditions {
        let names: Vec<&str> = c.iter().map(|c| c.name()).collect();
        edit(
            scenario,
            &format!("--conditions {}", names.join(",")),
            &|f| {
                f.protocol.conditions = c.clone();
            },
        )?;
    }
    if let Some(n) = args.habituation_trials {
        edit(scenario, &format!("--habituation-trials {n}"), &|f| {
            f.protocol.habituation_trials = Some(n);
        })?;
    }
    if let Some(u) = &urdf {
        edit(scenario, "--urdf", &|f| f.physics.urdf = Some(u.clone()))?;
    }
    if let Some(n) = &nets {
        edit(scenario, "--nets", &|f| f.nets.dir = Some(n.clone()))?;
    }
    if let Some(dir) = &args.calibration {
        let dir = crate::assets::absolute(dir)?;
        edit(scenario, "--calibration", &|f| {
            for a in f.actuators.iter_mut().filter(|a| a.worn) {
                a.calibration = Some(dir.join(format!("{}.json", a.name())));
            }
        })?;
    }
    Ok(())
}

/// The indices of the actuators a `[JOINT=]VALUE` flag sets: the joint's, or every one that
/// `takes` the setting; refused when there is none.
fn actuators_for(
    scenario: &Scenario,
    jv: &JointValue,
    flag: &str,
    takes: impl Fn(&softleg_scenario::file::ActuatorSpec) -> bool,
) -> Result<Vec<usize>> {
    let actuators = &scenario.file().actuators;
    let joints: Vec<&str> = actuators.iter().map(|a| a.name()).collect();
    let listed = || {
        if joints.is_empty() {
            "none".to_string()
        } else {
            joints.join(", ")
        }
    };
    match &jv.joint {
        Some(joint) => {
            let Some(i) = actuators.iter().position(|a| a.name() == joint) else {
                bail!(
                    "{flag}: no actuator on '{joint}' (actuators on: {})",
                    listed()
                );
            };
            if !takes(&actuators[i]) {
                bail!(
                    "{flag}: the actuator on '{joint}' has no such setting (its controller is not kind = \"torque-assist\")"
                );
            }
            Ok(vec![i])
        }
        None => {
            let all: Vec<usize> = (0..actuators.len())
                .filter(|&i| takes(&actuators[i]))
                .collect();
            if all.is_empty() {
                bail!(
                    "{flag}: scenario {} has no actuator that takes it (actuators on: {})",
                    scenario.name,
                    listed()
                );
            }
            Ok(all)
        }
    }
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
        let [load, feedback, plant] = run_print::mode_names(s)?;
        let title = format!(
            "{}: {load} load, {feedback} feedback, {plant} plant, payload {} kg; completed: {}",
            s.name, s.payload_kg, s.completed
        );
        let joints: Vec<String> = scenario
            .file()
            .actuators
            .iter()
            .filter(|a| a.worn)
            .map(|a| a.name().to_string())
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
