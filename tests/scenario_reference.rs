//! The scenario file reference (`docs/09-scenario-files.md`) against the types that read the
//! files, so that it cannot drift.
//!
//! The reference's tables have a row per key: `| `key` | default | range | what it is |`, keys
//! as dotted paths with `[]` for an array of tables (`actuators[].valve.delay_s`). Checked:
//! - **the keys**: every key the parser writes back (`ScenarioFile` serialized) for the shipped
//!   scenarios, for the exemplars below (one per kind of command, controller, wearer and fault)
//!   and for every scenario fragment in the guide has a row, and every row is such a key;
//! - **the defaults**: a backticked default is what the parser fills in when the key is left out
//!   of an exemplar that lacks it; `required` means the file is refused without it; `none` means
//!   the key is optional and absent by default;
//! - **the ranges**: a backticked range (`2..=100 kPa`) is the key's rated range
//!   (`ScenarioFile::ranges`), and every rated key has one; `one of `a`, `b`` lists exactly the
//!   values the parser accepts (read from its refusal of an unknown one).
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

mod common;

use softleg_scenario::file::ScenarioFile;
use toml::Value;

fn repo(path: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(path)
}

const REFERENCE: &str = "docs/09-scenario-files.md";

/// The smallest files of each kind: every key they leave out takes its default.
const EXEMPLARS: &[&str] = &[
    // A PID (by default) on a step; a fault by time.
    r#"duration_s = 1.0
payload_kg = 45.0
[[actuators]]
joint = "knee"
start_deg = 40.0
command = { kind = "step", target_deg = 157.1 }
[[faults]]
joint = "knee"
kind = "leak"
onset_s = 0.5
"#,
    // Torque assistance on a ramp, the human wearer, a fault by phase.
    r#"duration_s = 1.0
payload_kg = 45.0
[wearer]
kind = "human"
[[actuators]]
joint = "knee"
start_deg = 40.0
command = { kind = "ramp", target_deg = 157.1, duration_s = 3.0 }
cap_kpa = 60.0
[actuators.control]
kind = "torque-assist"
[[faults]]
joint = "knee"
kind = "flow-stuck"
onset = "mid-rise"
"#,
    // The PID in its table, with gains for the leg; waypoints; a coupled ankle.
    r#"duration_s = 1.0
payload_kg = 45.0
[[actuators]]
joint = "knee"
start_deg = 40.0
command = { kind = "waypoints", points = [[0.0, 40.0], [2.0, 90.0]] }
[actuators.control]
kind = "pid"
multibody = { kd_dm3_min_s_per_deg = 0.3 }
[[actuators]]
joint = "ankle"
start_deg = 60.0
command = { kind = "coupled", to = "knee" }
"#,
    // The older forms of the PID's gains and of the cap; a unit calibration; no re-zeroing; a
    // tracker on the estimated angle; the nets as the plant on the leg.
    r#"duration_s = 1.0
payload_kg = 45.0
plant = "nn"
[[actuators]]
joint = "knee"
start_deg = 40.0
relief_kpa = 60.0
initial_mass_g = 1.0
calibration = "knee.json"
command = { kind = "step", target_deg = 157.1 }
pid = { kd_dm3_min_s_per_deg = 0.3 }
pid_multibody = { kd_dm3_min_s_per_deg = 0.3 }
[control.rezero]
when_held = false
[control.tracker]
alpha = 0.5
beta = 0.1
[sensors.flow_dm3_s]
gain_bound = 0.03
offset_bound = 0.0083
noise_sd = 0.005
resolution = 0.00001
gain = 0.01
offset = 0.0
drift_per_s = 0.0
"#,
    // The gains the exemplars above give, left out.
    r#"duration_s = 1.0
payload_kg = 45.0
[[actuators]]
joint = "knee"
start_deg = 40.0
command = { kind = "step", target_deg = 157.1 }
pid = { kp_dm3_min_per_deg = 0.5 }
pid_multibody = { kp_dm3_min_per_deg = 2.0 }
[[actuators]]
joint = "ankle"
start_deg = 60.0
command = { kind = "step", target_deg = 86.0 }
[actuators.control]
kind = "pid"
multibody = { kp_dm3_min_per_deg = 2.0 }
"#,
];

/// A row of the reference.
#[derive(Debug)]
struct Row {
    key: String,
    default: String,
    range: String,
}

fn backticked(cell: &str) -> Option<&str> {
    let rest = cell.trim().strip_prefix('`')?;
    Some(&rest[..rest.find('`')?])
}

fn rows() -> Vec<Row> {
    let text = std::fs::read_to_string(repo(REFERENCE)).unwrap();
    text.lines()
        .filter(|l| l.starts_with("| `"))
        // Key tables have four columns (the shipped scenarios' table has two).
        .map(|l| l.trim_matches('|').split(" | ").collect::<Vec<&str>>())
        .filter(|cells| cells.len() >= 4)
        .map(|cells| Row {
            key: backticked(cells[0]).unwrap().to_string(),
            default: cells[1].trim().to_string(),
            range: cells[2].trim().to_string(),
        })
        .collect()
}

/// Dotted keys of a file as the parser writes it back; `[]` for arrays of tables.
fn flatten(prefix: &str, v: &Value, out: &mut BTreeMap<String, Value>) {
    match v {
        Value::Table(t) => {
            for (k, x) in t {
                let p = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                flatten(&p, x, out);
            }
        }
        Value::Array(a) if !a.is_empty() && a.iter().all(Value::is_table) => {
            for x in a {
                flatten(&format!("{prefix}[]"), x, out);
            }
        }
        other => {
            out.entry(prefix.to_string())
                .or_insert_with(|| other.clone());
        }
    }
}

/// A JSON value as TOML (null as an empty string: only its key matters here).
fn json_to_toml(v: &serde_json::Value) -> Value {
    match v {
        serde_json::Value::Null => Value::String(String::new()),
        serde_json::Value::Bool(b) => Value::Boolean(*b),
        serde_json::Value::Number(n) => Value::Float(n.as_f64().unwrap()),
        serde_json::Value::String(s) => Value::String(s.clone()),
        serde_json::Value::Array(a) => Value::Array(a.iter().map(json_to_toml).collect()),
        serde_json::Value::Object(o) => Value::Table(
            o.iter()
                .map(|(k, x)| (k.clone(), json_to_toml(x)))
                .collect(),
        ),
    }
}

fn parse(text: &str, source: &str) -> ScenarioFile {
    ScenarioFile::parse(text, source).unwrap_or_else(|e| panic!("{source}: {e}\n{text}"))
}

fn written(file: &ScenarioFile) -> BTreeMap<String, Value> {
    let value: Value = toml::from_str(&file.to_toml().unwrap()).unwrap();
    let mut out = BTreeMap::new();
    flatten("", &value, &mut out);
    out
}

fn keys_given(text: &str) -> BTreeMap<String, Value> {
    let mut out = BTreeMap::new();
    flatten("", &toml::from_str::<Value>(text).unwrap(), &mut out);
    out
}

/// Every file the reference must cover: the shipped scenarios, the exemplars, the guide's
/// fragments.
fn files() -> Vec<(String, String)> {
    let mut files: Vec<(String, String)> = EXEMPLARS
        .iter()
        .enumerate()
        .map(|(i, t)| (format!("exemplar {i}"), t.to_string()))
        .collect();
    for e in std::fs::read_dir(repo("scenarios")).unwrap() {
        let p = e.unwrap().path();
        let stem = p.file_stem().unwrap().to_string_lossy().to_string();
        if !stem.starts_with("sweep_") {
            files.push((stem, std::fs::read_to_string(&p).unwrap()));
        }
    }
    for (source, text) in guide_fragments() {
        files.push((source, text));
    }
    files
}

/// The guide's scenario fragments (plain `toml` blocks), made whole files as tests/guide.rs does.
fn guide_fragments() -> Vec<(String, String)> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(repo("docs")).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_none_or(|x| x != "md") {
            continue;
        }
        let (found, _) = common::markdown::blocks(&std::fs::read_to_string(&p).unwrap());
        for b in found
            .iter()
            .filter(|b| b.kind() == "toml" && b.file().is_none())
        {
            let source = format!("{} line {}", p.display(), b.line);
            out.push((source, common::scenario_from_fragment(&b.body)));
        }
    }
    out
}

/// The keys of the files: leaves only (a key with keys under it is a table).
fn harvested() -> BTreeSet<String> {
    let mut all = BTreeMap::new();
    for (source, text) in files() {
        let file = parse(&text, &source);
        all.extend(written(&file));
        // JSON keeps the optional keys a file left out, as nulls.
        let json = serde_json::to_value(&file).unwrap();
        let mut with_nulls = BTreeMap::new();
        flatten("", &json_to_toml(&json), &mut with_nulls);
        all.extend(with_nulls);
        all.extend(keys_given(&text));
    }
    let keys: Vec<String> = all.keys().cloned().collect();
    keys.iter()
        .filter(|k| {
            !keys
                .iter()
                .any(|o| o.starts_with(&format!("{k}.")) || o.starts_with(&format!("{k}[]")))
        })
        .cloned()
        .collect()
}

#[test]
fn every_key_of_a_scenario_file_is_in_the_reference_and_nothing_else() {
    let documented: BTreeSet<String> = rows().iter().map(|r| r.key.clone()).collect();
    let keys = harvested();
    let missing: Vec<_> = keys.difference(&documented).collect();
    let extra: Vec<_> = documented.difference(&keys).collect();
    assert!(
        missing.is_empty() && extra.is_empty(),
        "{REFERENCE}:\nkeys with no row: {missing:#?}\nrows no file has: {extra:#?}"
    );
    assert!(documented.len() > 100, "{}", documented.len());
}

fn as_number(v: &Value) -> Option<f64> {
    match v {
        Value::Float(f) => Some(*f),
        Value::Integer(i) => Some(*i as f64),
        _ => None,
    }
}

fn same(a: &Value, b: &Value) -> bool {
    match (as_number(a), as_number(b)) {
        (Some(x), Some(y)) => x == y,
        _ => match (a, b) {
            (Value::Array(x), Value::Array(y)) => {
                x.len() == y.len() && x.iter().zip(y).all(|(p, q)| same(p, q))
            }
            _ => a == b,
        },
    }
}

/// What the parser fills in for each key an exemplar leaves out.
fn defaults() -> BTreeMap<String, Value> {
    let mut out = BTreeMap::new();
    for (i, text) in EXEMPLARS.iter().enumerate() {
        let given = keys_given(text);
        for (k, v) in written(&parse(text, &format!("exemplar {i}"))) {
            if !given.contains_key(&k) {
                out.entry(k).or_insert(v);
            }
        }
    }
    out
}

/// Every way to set (or, with `None`, remove) a dotted key in a value: one result per entry of
/// each array of tables on the way (a key of `actuators[]` can be set on any actuator).
fn set(at: &Value, parts: &[&str], value: Option<&Value>) -> Vec<Value> {
    let Some(table) = at.as_table() else {
        return Vec::new();
    };
    let (first, rest) = (parts[0], &parts[1..]);
    let with = |name: &str, v: Value| {
        let mut t = table.clone();
        t.insert(name.to_string(), v);
        Value::Table(t)
    };
    if rest.is_empty() {
        return match value {
            Some(v) => vec![with(first, v.clone())],
            None if table.contains_key(first) => {
                let mut t = table.clone();
                t.remove(first);
                vec![Value::Table(t)]
            }
            None => Vec::new(),
        };
    }
    match first.strip_suffix("[]") {
        Some(name) => {
            let Some(items) = table.get(name).and_then(Value::as_array) else {
                return Vec::new();
            };
            let mut out = Vec::new();
            for (i, item) in items.iter().enumerate() {
                for edited in set(item, rest, value) {
                    let mut items = items.clone();
                    items[i] = edited;
                    out.push(with(name, Value::Array(items)));
                }
            }
            out
        }
        None => {
            let inner = table
                .get(first)
                .cloned()
                .unwrap_or_else(|| Value::Table(Default::default()));
            set(&inner, rest, value)
                .into_iter()
                .map(|edited| with(first, edited))
                .collect()
        }
    }
}

/// The exemplars with the key set (`None`: removed), as TOML texts: every exemplar and entry
/// that has the key's table (or, for a removal, the key).
fn edits(key: &str, value: Option<Value>) -> Vec<String> {
    let parts: Vec<&str> = key.split('.').collect();
    EXEMPLARS
        .iter()
        .flat_map(|text| {
            let root: Value = toml::from_str(text).unwrap();
            set(&root, &parts, value.as_ref())
        })
        .map(|v| toml::to_string(&v).unwrap())
        .collect()
}

#[test]
fn the_reference_s_defaults_are_the_parser_s() {
    let defaults = defaults();
    let mut wrong = Vec::new();
    for row in rows() {
        if let Some(text) = backticked(&row.default) {
            let want: Value = toml::from_str::<Value>(&format!("v = {text}")).unwrap()["v"].clone();
            match defaults.get(&row.key) {
                Some(got) if same(got, &want) => {}
                got => wrong.push(format!(
                    "{}: the reference says {text}, the parser fills in {got:?}",
                    row.key
                )),
            }
        } else if row.default.starts_with("required") {
            let without = edits(&row.key, None);
            assert!(!without.is_empty(), "{}: no exemplar gives it", row.key);
            if without
                .iter()
                .any(|text| ScenarioFile::parse(text, "x").is_ok())
            {
                wrong.push(format!(
                    "{}: said to be required, but a file without it is read",
                    row.key
                ));
            }
        } else if row.default.starts_with("none") {
            if let Some(v) = defaults.get(&row.key) {
                wrong.push(format!(
                    "{}: said to be absent by default, but the parser fills in {v}",
                    row.key
                ));
            }
        } else {
            wrong.push(format!(
                "{}: default `{}` is none of a backticked value, `required`, `none`",
                row.key, row.default
            ));
        }
    }
    assert!(wrong.is_empty(), "{REFERENCE}:\n{}", wrong.join("\n"));
}

/// `actuators[0].valve.delay_s` as the reference writes it.
fn generic(field: &str) -> String {
    let mut out = String::new();
    let mut skipping = false;
    for c in field.split(" (").next().unwrap().chars() {
        match c {
            '[' => {
                skipping = true;
                out.push_str("[]");
            }
            ']' => skipping = false,
            c if !skipping => out.push(c),
            _ => {}
        }
    }
    out
}

#[test]
fn the_reference_s_ranges_are_the_rated_ranges() {
    let mut rated: BTreeMap<String, String> = BTreeMap::new();
    for (source, text) in files() {
        for r in parse(&text, &source).ranges() {
            rated.insert(generic(&r.field), r.text());
        }
    }
    let mut wrong = Vec::new();
    for row in rows() {
        let range = backticked(&row.range).filter(|r| r.contains("..="));
        match (range, rated.get(&row.key)) {
            (Some(doc), Some(code)) if doc == code => {}
            (Some(doc), Some(code)) => wrong.push(format!(
                "{}: the reference says {doc}, the check {code}",
                row.key
            )),
            (Some(doc), None) => wrong.push(format!(
                "{}: the reference gives {doc}, but no range is checked",
                row.key
            )),
            (None, Some(code)) => wrong.push(format!(
                "{}: the check holds it to {code}; the reference should say so",
                row.key
            )),
            (None, None) => {}
        }
    }
    assert!(rated.len() > 20, "{rated:?}");
    assert!(wrong.is_empty(), "{REFERENCE}:\n{}", wrong.join("\n"));
}

#[test]
fn the_reference_s_choices_are_the_parser_s() {
    let mut wrong = Vec::new();
    let mut checked = 0;
    for row in rows() {
        let Some(list) = row.range.strip_prefix("one of ") else {
            continue;
        };
        let documented: BTreeSet<String> = list
            .split('`')
            .skip(1)
            .step_by(2)
            .map(str::to_string)
            .collect();
        let errors: Vec<String> = edits(&row.key, Some(Value::String("no-such-choice".into())))
            .iter()
            .filter_map(|text| ScenarioFile::parse(text, "x").err().map(|e| e.to_string()))
            .collect();
        let Some(error) = errors.iter().find(|e| e.contains("unknown variant")) else {
            panic!(
                "{}: no exemplar refuses 'no-such-choice' as a choice: {errors:?}",
                row.key
            );
        };
        let expected = error
            .split("expected")
            .nth(1)
            .unwrap_or_else(|| panic!("{}: {error}", row.key));
        let accepted: BTreeSet<String> = expected
            .split('`')
            .skip(1)
            .step_by(2)
            .map(str::to_string)
            .collect();
        if documented != accepted {
            wrong.push(format!(
                "{}: the reference lists {documented:?}, the parser accepts {accepted:?}",
                row.key
            ));
        }
        checked += 1;
    }
    assert!(checked >= 10, "{checked}");
    assert!(wrong.is_empty(), "{REFERENCE}:\n{}", wrong.join("\n"));
}
