//! What a user types and reads: unit slips refused with the unit named, the everyday flags,
//! every command from any folder, warnings printed, the sweep's lowest-cap answer, and a
//! command reference that agrees with the binary.

// Set-up steps outside the assertions: a failed one should fail the test loudly.
#![allow(clippy::expect_used, clippy::unwrap_used)]

mod common;

use std::path::Path;
use std::process::{Command, Output};

use common::{assert_refused, scratch, softleg};

fn repo(path: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join(path)
        .display()
        .to_string()
}

/// Runs softleg in `dir`, away from the repository.
fn softleg_in(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_softleg"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("the softleg binary runs")
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// The shipped knee scenario with `line` added to its actuator.
fn knee_with(dir: &Path, name: &str, line: &str) -> String {
    let shipped = std::fs::read_to_string(repo("scenarios/knee_45kg.toml")).unwrap();
    let edited = shipped.replacen("[[actuators]]", &format!("[[actuators]]\n{line}"), 1);
    assert_ne!(
        edited, shipped,
        "the knee scenario has an [[actuators]] table"
    );
    let path = dir.join(name);
    std::fs::write(&path, edited).unwrap();
    path.display().to_string()
}

#[test]
fn a_pressure_typed_in_pa_or_bar_is_refused_with_the_unit_named() {
    let dir = scratch("unit-slip");
    let pa = knee_with(&dir, "pa.toml", "relief_kpa = 72000.0");
    assert_refused(
        &["run", &pa, "--no-rrd", "--no-png"],
        "actuators[0].relief_kpa: 72000 kPa is outside 2..=100 kPa",
    );
    assert_refused(
        &["run", &pa, "--no-rrd", "--no-png"],
        "was it typed in Pa? 72000 Pa is 72 kPa",
    );
    let bar = knee_with(&dir, "bar.toml", "cap_kpa = 0.72");
    assert_refused(&["run", &bar, "--no-rrd", "--no-png"], "typed in bar?");
    // The flags go through the same ranges, under their own names.
    assert_refused(
        &["run", "knee_45kg", "--payload-kg", "45000", "--no-rrd"],
        "--payload-kg 45000: payload_kg: 45000 kg is outside 0..=250 kg",
    );
    assert_refused(
        &["run", "knee_45kg", "--duration-s", "8000", "--no-rrd"],
        "was it typed in ms?",
    );
    assert_refused(
        &["run", "knee_45kg", "--cap-kpa", "72000", "--no-rrd"],
        "was it typed in Pa?",
    );
    // A sweep with its caps in Pa is refused before anything runs.
    let sweep = dir.join("pa_sweep.toml");
    std::fs::write(
        &sweep,
        "base = \"knee_45kg\"\n[axes]\ncap_kpa = [30000.0, 72000.0]\n",
    )
    .unwrap();
    let out = dir.join("pa_sweep_out").display().to_string();
    assert_refused(
        &["sweep", &sweep.display().to_string(), "--out", &out],
        "typed in Pa?",
    );
}

/// The summary JSON of `softleg run ARGS --json`.
fn summary(args: &[&str]) -> serde_json::Value {
    let dir = scratch("flags");
    let mut all = vec!["run"];
    all.extend_from_slice(args);
    let d = dir.display().to_string();
    all.extend_from_slice(&["--json", "--no-rrd", "--no-png", "--out", &d]);
    let out = softleg(&all);
    assert!(out.status.success(), "{all:?}: {}", text(&out.stderr));
    serde_json::from_slice(&out.stdout).expect("the summary is JSON")
}

#[test]
fn the_everyday_knobs_are_flags() {
    // A shipped scenario by name, its payload, cap and duration from the command line.
    let s = summary(&[
        "knee_45kg",
        "--payload-kg",
        "60",
        "--cap-kpa",
        "40",
        "--duration-s",
        "3",
    ]);
    assert_eq!(s["payload_kg"], 60.0);
    assert_eq!(s["duration_s"], 3.0);
    let peak = s["actuators"]["knee"]["peak_pressure_kpa"]
        .as_f64()
        .unwrap();
    let full = summary(&["knee_45kg", "--payload-kg", "60", "--duration-s", "3"]);
    let peak_72 = full["actuators"]["knee"]["peak_pressure_kpa"]
        .as_f64()
        .unwrap();
    // The relief valve holds the cap (its opening overshoots by a step's worth), and the
    // default cap lets the 60 kg knee go higher.
    assert!(peak <= 41.0, "peak {peak} kPa under a 40 kPa cap");
    assert!(
        peak_72 > 45.0,
        "peak {peak_72} kPa under the default 72 kPa cap"
    );
    // The assist ratio of the torque-assist bags, all or one: less ratio, less pressure.
    let base = [
        "squat_to_stand_45kg",
        "--conditions",
        "assist",
        "--habituation-trials",
        "0",
        "--duration-s",
        "4",
    ];
    let ratio = |r: &str| {
        let mut a = base.to_vec();
        a.extend_from_slice(&["--assist-ratio", r]);
        let s = summary(&a);
        (
            s["actuators"]["knee"]["peak_pressure_kpa"]
                .as_f64()
                .unwrap(),
            s["actuators"]["ankle"]["peak_pressure_kpa"]
                .as_f64()
                .unwrap(),
        )
    };
    let (knee_low, ankle_low) = ratio("0.2");
    let (knee_high, ankle_high) = ratio("0.8");
    let (knee_mixed, ankle_mixed) = ratio("knee=0.2,ankle=0.8");
    assert!(knee_low < knee_high && ankle_low < ankle_high);
    // knee=0.2,ankle=0.8: each bag near its own ratio's run (the two joints share the leg, so
    // not exactly).
    assert!(
        (knee_mixed - knee_low).abs() < (knee_mixed - knee_high).abs(),
        "knee {knee_mixed} kPa: nearer 0.2's {knee_low} than 0.8's {knee_high}"
    );
    assert!(
        (ankle_mixed - ankle_high).abs() < (ankle_mixed - ankle_low).abs(),
        "ankle {ankle_mixed} kPa: nearer 0.8's {ankle_high} than 0.2's {ankle_low}"
    );
    // A knob the scenario does not have is refused, naming why.
    assert_refused(
        &["run", "knee_45kg", "--assist-ratio", "knee=0.5", "--no-rrd"],
        "--assist-ratio knee=0.5: the actuator on 'knee' has no such setting",
    );
    assert_refused(
        &["run", "knee_45kg", "--cap-kpa", "hip=40", "--no-rrd"],
        "no actuator on 'hip' (actuators on: knee)",
    );
    assert_refused(
        &["run", "no_such_scenario"],
        "no shipped scenario 'no_such_scenario' and no file of that name here",
    );
}

#[test]
fn every_command_works_from_another_folder() {
    let dir = scratch("elsewhere");
    let d = dir.display().to_string();
    let bench = repo("assets/bench/bench.csv");
    let estimated = dir.join("estimated.csv").display().to_string();
    for args in [
        vec!["statics", "--knee-deg", "90", "--ankle-deg", "80"],
        vec!["estimate", "--data", &bench, "--out", &estimated],
        vec!["eval", "--data", &bench],
        vec!["run", "knee_45kg", "--no-rrd", "--no-png", "--out", &d],
        vec!["bench", "calibration"],
    ] {
        let out = softleg_in(&dir, &args);
        assert!(out.status.success(), "{args:?}: {}", text(&out.stderr));
    }
    // The run's CSV against the built-in bench log.
    let run_csv = dir.join("knee_45kg.csv").display().to_string();
    let out = softleg_in(&dir, &["coverage", "--run", &run_csv]);
    assert!(out.status.success(), "coverage: {}", text(&out.stderr));
    assert!(text(&out.stdout).contains("built-in assets/bench/bench.csv"));
    // The flags still override the built-in assets.
    let missing = dir.join("no_such.urdf").display().to_string();
    let out = softleg_in(
        &dir,
        &[
            "statics",
            "--knee-deg",
            "90",
            "--ankle-deg",
            "80",
            "--urdf",
            &missing,
        ],
    );
    assert!(!out.status.success());
    assert!(text(&out.stderr).contains("no_such.urdf"));
}

#[test]
fn warnings_are_printed_and_counted_and_quiet_keeps_the_table() {
    let dir = scratch("warnings");
    let d = dir.display().to_string();
    let args = [
        "run",
        "knee_45kg",
        "--cap-kpa",
        "90",
        "--no-rrd",
        "--no-png",
    ];
    let out = softleg(&[&args[..], &["--out", &d]].concat());
    assert!(out.status.success(), "{}", text(&out.stderr));
    let (stdout, stderr) = (text(&out.stdout), text(&out.stderr));
    assert!(
        stderr.contains("warning: actuators[0].cap_kpa 90 kPa is above 72 kPa"),
        "{stderr}"
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("knee_45kg.summary.json")).unwrap())
            .unwrap();
    let counted = summary["warnings"].as_u64().unwrap();
    assert!(counted >= 1, "the cap above the nets' top is one");
    assert!(
        stdout.contains(&format!(
            "warnings (on stderr): {counted} in the assist run"
        )),
        "{stdout}"
    );
    // Each warning printed after the run is one of the summary's events (its text with its
    // numbers; repeats of a kind are folded into one line with their count).
    let events: Vec<String> = summary["events"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|e| e["level"] == "warning")
        .map(|e| e["what"].as_str().unwrap().to_string())
        .collect();
    for line in stderr.lines() {
        let what = line.strip_prefix("warning: ").unwrap();
        // After the joint's name, if the warning has one.
        let what = match what.split_once(": ") {
            Some((joint, rest)) if !joint.contains(' ') => rest,
            _ => what,
        };
        let what = what.rsplit_once(" (").map_or(what, |(w, _)| w);
        assert!(
            events.iter().any(|e| e.starts_with(what)),
            "'{what}' is not among the summary's warnings {events:?}"
        );
    }
    // Every warning printed is one of the summary's, or the caution before the run.
    assert!(
        stderr.lines().all(|l| l.starts_with("warning: ")),
        "{stderr}"
    );
    // The legend says what the columns are; the completion line says why.
    assert!(
        stdout.starts_with("knee_45kg:")
            && stdout
                .lines()
                .nth(1)
                .unwrap()
                .starts_with("completed: no: knee ended at"),
        "{stdout}"
    );
    assert!(stdout.contains("the device, per bag:"), "{stdout}");
    let quiet = softleg(&[&args[..], &["--out", &d, "--quiet"]].concat());
    let (q_out, q_err) = (text(&quiet.stdout), text(&quiet.stderr));
    assert!(quiet.status.success());
    assert!(q_err.is_empty(), "{q_err}");
    assert!(!q_out.contains("wrote") && !q_out.contains("the device, per bag"));
    assert!(q_out.contains("peak kPa"), "{q_out}");
}

#[test]
fn the_paper_knee_on_its_stop_says_why_it_counts() {
    let dir = scratch("paper-knee");
    let d = dir.display().to_string();
    let out = softleg(&[
        "run",
        "knee_45kg",
        "--load",
        "closed-form",
        "--no-rrd",
        "--no-png",
        "--out",
        &d,
    ]);
    let stdout = text(&out.stdout);
    assert!(out.status.success());
    assert!(
        stdout.contains(
            "on the extension stop: knee ended at 180.0 deg, +22.9 deg from its 157.1 deg target"
        ),
        "{stdout}"
    );
}

#[test]
fn the_main_job_fits_on_a_screen_and_says_who_completed() {
    let dir = scratch("main-job");
    let d = dir.display().to_string();
    let out = softleg(&["run", "--no-rrd", "--no-png", "--out", &d]);
    assert!(out.status.success());
    let (stdout, stderr) = (text(&out.stdout), text(&out.stderr));
    let lines = stdout.lines().count() + stderr.lines().count();
    assert!(lines <= 40, "{lines} lines:\n{stdout}{stderr}");
    // The conditions in the order they ran, with the file's names, one completed line each.
    let order: Vec<usize> = ["no-exo ", "zero-torque ", "assist-naive ", "assist "]
        .iter()
        .map(|c| {
            stdout
                .lines()
                .position(|l| l.starts_with(c) && l.contains("completed: "))
                .unwrap_or_else(|| panic!("no completed line for {c}in:\n{stdout}"))
        })
        .collect();
    assert!(order.windows(2).all(|w| w[0] < w[1]), "{order:?}");
    // The count line: the main run's warnings are its summary's; the other conditions' apart.
    let summary: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("squat_to_stand_45kg.summary.json")).unwrap(),
    )
    .unwrap();
    let main = summary["warnings"].as_u64().unwrap();
    if stderr.lines().any(|l| l.starts_with("warning:")) {
        assert!(
            stdout.contains(&format!("warnings (on stderr): {main} in the assist run")),
            "{stdout}"
        );
    } else {
        // With nothing to warn of, no count line at all.
        assert!(!stdout.contains("warnings (on stderr)"), "{stdout}");
    }

    assert!(
        stdout.contains("in short: the person stood up in"),
        "{stdout}"
    );
}

#[test]
fn the_sweep_says_the_lowest_cap_that_gives_the_full_reduction() {
    let dir = scratch("lowest-cap");
    let file = dir.join("caps.toml");
    std::fs::write(
        &file,
        "base = \"squat_to_stand_45kg\"\n[axes]\npayload_kg = [45.0]\npressure_cap_kpa = [30.0, 72.0]\n",
    )
    .unwrap();
    let out_dir = dir.join("out").display().to_string();
    let out = softleg(&["sweep", &file.display().to_string(), "--out", &out_dir]);
    let (stdout, stderr) = (text(&out.stdout), text(&out.stderr));
    assert!(out.status.success(), "{stderr}");
    assert!(
        stderr.contains("axes.pressure_cap_kpa is the older name of axes.cap_kpa"),
        "{stderr}"
    );
    // At 45 kg the knee's reduction at 30 kPa is well under its best: 72 kPa is the lowest cap
    // within 2 points of it, and the line says what 30 kPa gave.
    let line = stdout
        .lines()
        .find(|l| l.trim_start().starts_with("45 kg knee:"))
        .unwrap_or_else(|| panic!("no lowest-cap line for the knee in:\n{stdout}"));
    assert!(line.contains("from 72 kPa (below it: 30 kPa"), "{line}");
    // With the device and without it nothing failed in the sweep's range: no joint named as
    // the limit there.
    assert!(
        stdout.contains("cap 30 kPa: with the device 45 kg (every payload completed);"),
        "{stdout}"
    );
    assert!(
        stdout.contains("without it 45 kg (every payload completed)"),
        "{stdout}"
    );
    let csv = std::fs::read_to_string(dir.join("out/results.csv")).unwrap();
    assert!(csv.lines().next().unwrap().contains(",cap_kpa,"));
    // The shipped nets' data reach the relief cap: at both caps no net is read outside its
    // box, so the outcome names none (with the paper-protocol nets both rows said
    // "; outside the box: knee ...").
    assert!(!csv.contains("outside the box"), "{csv}");
    let outcomes: Vec<&str> = csv
        .lines()
        .skip(1)
        .filter_map(|l| l.split(',').nth(3))
        .collect();
    assert_eq!(outcomes, ["completed", "completed"], "{csv}");
}

/// The subcommands a help text lists (without `help`).
fn commands_in(help: &str) -> Vec<String> {
    let Some(after) = help.find("Commands:") else {
        return Vec::new();
    };
    help[after..]
        .lines()
        .skip(1)
        .map(str::trim)
        .take_while(|l| !l.is_empty())
        .filter_map(|l| l.split_whitespace().next())
        .filter(|c| *c != "help")
        .map(String::from)
        .collect()
}

/// The `--long` flags a help text's option lines declare (not those its prose mentions).
fn flags_in(help: &str) -> Vec<String> {
    let declared: Vec<&str> = help
        .lines()
        .map(str::trim_start)
        .filter(|l| l.starts_with('-'))
        // The option's own column ends where its description starts (two spaces).
        .map(|l| l.split("  ").next().unwrap_or(l))
        .collect();
    tokens(&declared.join(" "))
}

/// The `--long` flags named anywhere in a text.
fn tokens(text: &str) -> Vec<String> {
    let mut flags: Vec<String> = text
        .split(|c: char| c.is_whitespace() || c == ',' || c == '[' || c == ']')
        .filter(|w| w.starts_with("--") && w.len() > 2)
        .map(|w| {
            w.split(['=', '<'])
                .next()
                .unwrap_or(w)
                .trim_end_matches(['.', ')', ';'])
                .to_string()
        })
        .collect();
    flags.sort();
    flags.dedup();
    flags
}

#[test]
fn the_command_reference_and_the_binary_agree() {
    let reference = std::fs::read_to_string(repo("docs/commands.md")).unwrap();
    let block = &reference[reference.find("```text").expect("a synopsis block")..];
    let block = &block[..block[7..].find("```").unwrap() + 7];
    let subcommands = commands_in(&text(&softleg(&["--help"]).stdout));
    assert!(subcommands.len() >= 9, "{subcommands:?}");
    // The README's table of commands names every one.
    let readme = std::fs::read_to_string(repo("README.md")).unwrap();
    for sub in &subcommands {
        assert!(
            readme.contains(&format!("| `softleg {sub}")),
            "the README's table of commands has no row for 'softleg {sub}'"
        );
    }
    for sub in &subcommands {
        let lines: Vec<&str> = block
            .lines()
            .filter(|l| l.starts_with(&format!("softleg {sub} ")))
            .collect();
        assert!(!lines.is_empty(), "the reference has no line for '{sub}'");
        let documented = tokens(&lines.join(" "));
        // The subcommand's flags and those of its own subcommands (`bench point`, ...).
        let help = text(&softleg(&[sub, "--help"]).stdout);
        let mut known: Vec<String> = flags_in(&help);
        for nested in commands_in(&help) {
            assert!(
                lines
                    .iter()
                    .any(|l| l.starts_with(&format!("softleg {sub} {nested}"))),
                "the reference has no line for 'softleg {sub} {nested}'"
            );
            known.extend(flags_in(&text(&softleg(&[sub, &nested, "--help"]).stdout)));
        }
        known.retain(|f| f != "--help" && f != "--version");
        for f in &known {
            assert!(
                documented.contains(f),
                "'softleg {sub} {f}' is missing from the command reference (docs/commands.md)"
            );
        }
        for f in &documented {
            assert!(
                known.contains(f) || f == "--help",
                "the reference names 'softleg {sub} {f}', which the binary does not know"
            );
        }
    }
}

#[test]
fn a_malformed_command_line_exits_2_whoever_finds_it() {
    let dir = scratch("usage");
    let out_dir = dir.display().to_string();
    let bench = repo("assets/bench/bench.csv");
    let sweep = repo("scenarios/sweep_payload_pressure.toml");
    for (args, expected) in [
        // Found by clap.
        (vec!["run", "--assist-ratio", "x"], "'x' is not a number"),
        (vec!["run", "--payload-kg", "-3"], "--payload-kg"),
        // Found by the command after clap.
        (
            vec!["fit", "--data", &bench, "--out", &out_dir, "--folds", "1"],
            "--folds must be 0 (none) or at least 2",
        ),
        (
            vec![
                "fit", "--data", &bench, "--out", &out_dir, "--hidden", "net_a",
            ],
            "--hidden net_a: expected NAME=SIZES",
        ),
        (
            vec!["sweep", &sweep, "--out", &out_dir, "--shard", "9/2"],
            "--shard",
        ),
        (vec!["bench"], "--out <FILE.csv>"),
    ] {
        let out = softleg(&args);
        let stderr = text(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(stderr.contains(expected), "{args:?}: {stderr}");
        assert_eq!(stderr.trim_end().lines().count(), 1, "{args:?}: {stderr}");
    }
}
