//! The sweep file and its grid.

use std::path::{Path, PathBuf};

use serde::Deserialize;
use std::num::NonZeroUsize;

use softleg_scenario::file::from_toml;
use softleg_scenario::{Condition, Scenario, sha256_hex, shipped};
use softleg_units::Finite;

use crate::error::SweepError;

/// An axis's values: a list, or `{ from, to, steps }` (evenly spaced, both ends included).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(untagged)]
pub enum AxisSpec {
    /// The values as given (numbers, strings or booleans).
    List(Vec<toml::Value>),
    /// `steps` values from `from` to `to`.
    Range {
        /// First value.
        from: Finite,
        /// Last value.
        to: Finite,
        /// How many values.
        steps: NonZeroUsize,
    },
}

/// A sweep file.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepFile {
    /// The base scenario: a path relative to the sweep file, or a shipped scenario's name.
    pub base: String,
    /// The axes, in order (the first varies slowest). `payload_kg` and `cap_kpa` (the pressure
    /// cap of every actuator, [`CAP_AXIS`]; its older name `pressure_cap_kpa` is still read,
    /// with a warning) are the two main axes; any other key is a dotted path into
    /// the scenario (`feedback`, `actuators.0.valve.delay_s`, ...), `actuators.*.` setting it
    /// in every actuator; `layout` ([`crate::LAYOUT_AXIS`]) says which of the base's bags are
    /// worn (`"knee+hip"`, `"knee*2"` stacked).
    pub axes: toml::Table,
    /// The metrics drawn as heat maps over the two main axes.
    #[serde(default = "default_heatmaps")]
    pub heatmaps: Vec<String>,
    /// The axis whose values are the heat maps' rows; their columns are then every combination
    /// of the other axes (default: rows by payload and columns by pressure cap, the two main
    /// axes).
    pub heatmap_rows: Option<String>,
}

pub(crate) fn default_heatmaps() -> Vec<String> {
    vec!["completed".into()]
}

/// One point of the grid: its index, its parameter values, and the scenario it runs.
#[derive(Debug, Clone)]
pub struct Point {
    /// Position in grid order.
    pub index: usize,
    /// `(axis, value)` in axis order.
    pub params: Vec<(String, toml::Value)>,
    /// The scenario with the values applied (in a protocol sweep, set to run the device's
    /// condition only).
    pub scenario: Scenario,
    /// In a protocol sweep, the index into [`Sweep::baselines`] of the no-exo run this point
    /// is measured against.
    pub baseline: Option<usize>,
}

/// The no-exo run of a protocol sweep: the person without the device, run once for every
/// combination of the axes that change the person (the payload, ...) and shared by all the
/// points that differ only in the device ([`device_only`] axes, such as the relief cap).
#[derive(Debug, Clone)]
pub struct Baseline {
    /// The values of the axes that are not device-only, in axis order.
    pub params: Vec<(String, toml::Value)>,
    /// The scenario, set to run no-exo only.
    pub scenario: Scenario,
}

/// Whether an axis changes only the device, so that the no-exo run does not depend on it: the
/// relief cap, the layout, anything under `actuators`, `nets`, `sensors`, `faults`, `safety` or `supply`, the
/// feedback, the plant and the sensors' seed (no device is worn in no-exo).
pub fn device_only(axis: &str) -> bool {
    let head = axis.split('.').next().unwrap_or(axis);
    axis == CAP_AXIS
        || axis == crate::layout::LAYOUT_AXIS
        || matches!(
            head,
            "actuators"
                | "nets"
                | "sensors"
                | "faults"
                | "safety"
                | "supply"
                | "feedback"
                | "plant"
                | "seed"
        )
}

/// An axis that starts so sets the rest of its path in every actuator of the base scenario
/// (`actuators.*.valve.delay_s`).
pub const EVERY_ACTUATOR: &str = "actuators.*.";

/// The axis of every actuator's pressure cap, gauge kPa: the scenario's `cap_kpa` and
/// `softleg run --cap-kpa`.
pub const CAP_AXIS: &str = "cap_kpa";

/// The cap axis's older name, still read with a warning.
const OLD_CAP_AXIS: &str = "pressure_cap_kpa";

/// The axes with the cap axis under its current name, in their order; the notes say what was
/// renamed.
fn rename_old_axes(file: &mut SweepFile) -> Result<Vec<String>, SweepError> {
    if !file.axes.contains_key(OLD_CAP_AXIS) {
        return Ok(Vec::new());
    }
    if file.axes.contains_key(CAP_AXIS) {
        return Err(SweepError::Invalid {
            field: format!("axes.{OLD_CAP_AXIS}"),
            message: format!("the older name of {CAP_AXIS}: give one of them"),
        });
    }
    let axes = std::mem::take(&mut file.axes);
    file.axes = axes
        .into_iter()
        .map(|(k, v)| {
            (
                if k == OLD_CAP_AXIS {
                    CAP_AXIS.to_string()
                } else {
                    k
                },
                v,
            )
        })
        .collect();
    if file.heatmap_rows.as_deref() == Some(OLD_CAP_AXIS) {
        file.heatmap_rows = Some(CAP_AXIS.into());
    }
    Ok(vec![format!(
        "axes.{OLD_CAP_AXIS} is the older name of axes.{CAP_AXIS}; it is still read, but rename it"
    )])
}

/// A parsed sweep: the file, its hash, its base scenario and the grid.
#[derive(Debug, Clone)]
pub struct Sweep {
    /// The file.
    pub file: SweepFile,
    /// SHA-256 of the sweep file's bytes.
    pub sha256: String,
    /// The base scenario (before the axes apply).
    pub base: Scenario,
    /// Axis names, in order.
    pub axes: Vec<String>,
    /// Every point, in grid order.
    pub points: Vec<Point>,
    /// The condition each point runs when the base scenario's `[protocol]` has no-exo and a
    /// condition with the device: assist if it is listed, else zero-torque. `None`: every
    /// point runs its scenario as it is, with no baseline.
    pub protocol: Option<Condition>,
    /// The no-exo runs of a protocol sweep, one per combination of the axes that are not
    /// device-only, in the order of their first point.
    pub baselines: Vec<Baseline>,
    /// What the reader of the file should be told before it runs: older names still read,
    /// and the base scenario's cautions.
    pub cautions: Vec<String>,
}

/// The device's condition a sweep's points run, when the base scenario's protocol measures it
/// against no-exo.
fn protocol_condition(base: &Scenario) -> Option<Condition> {
    let c = &base.file().protocol.conditions;
    if !c.contains(&Condition::NoExo) {
        return None;
    }
    [Condition::Assist, Condition::ZeroTorque]
        .into_iter()
        .find(|x| c.contains(x))
}

/// The scenario set to record one condition only; with the device assisting after practice,
/// the first assisted trial (assist-naive) too, which the practice runs anyway.
fn only(
    scenario: &Scenario,
    condition: Condition,
) -> Result<Scenario, softleg_scenario::ScenarioError> {
    let mut s = scenario.clone();
    s.edit(|f| {
        f.protocol.conditions = if condition == Condition::Assist && f.habituation_trials() > 0 {
            vec![Condition::AssistNaive, Condition::Assist]
        } else {
            vec![condition]
        }
    })?;
    Ok(s)
}

/// The most points a sweep file may ask for (about three hours of the main job's points on two
/// cores): a grid past it is a typo (a `steps` of 4294967296, as the fuzzer found), and
/// expanding it would exhaust the memory before the first run.
pub const MAX_POINTS: usize = 100_000;

/// The grid's size as the product of its axes' lengths, `17 x 8`.
fn describe_product(axes: &[(String, Vec<toml::Value>)]) -> String {
    axes.iter()
        .map(|(_, v)| v.len().to_string())
        .collect::<Vec<_>>()
        .join(" x ")
}

fn axis_values(name: &str, value: &toml::Value) -> Result<Vec<toml::Value>, SweepError> {
    let bad = |message: String| SweepError::Invalid {
        field: format!("axes.{name}"),
        message,
    };
    let spec = AxisSpec::deserialize(value.clone()).map_err(|_| {
        bad(
            "must be a list of values, or { from, to, steps } with finite ends and steps >= 1"
                .into(),
        )
    })?;
    let values = match spec {
        AxisSpec::List(v) => v,
        AxisSpec::Range { from, to, steps } => {
            let (from, to, steps) = (from.get(), to.get(), steps.get());
            if steps > MAX_POINTS {
                return Err(bad(format!(
                    "steps = {steps} is over the {MAX_POINTS} points a sweep runs"
                )));
            }
            (0..steps)
                .map(|k| {
                    let x = if steps == 1 {
                        from
                    } else {
                        from + (to - from) * k as f64 / (steps - 1) as f64
                    };
                    // Round off the binary noise of the division, so values print as written.
                    toml::Value::Float((x * 1e9).round() / 1e9)
                })
                .collect()
        }
    };
    if values.is_empty() {
        return Err(bad("is empty".into()));
    }
    Ok(values)
}

/// Sets `path` (dot-separated; numbers index arrays) in a TOML tree, creating tables on the way.
fn set_path(root: &mut toml::Value, path: &str, value: toml::Value) -> Result<(), String> {
    let mut node = root;
    let parts: Vec<&str> = path.split('.').collect();
    for (k, part) in parts.iter().enumerate() {
        let last = k + 1 == parts.len();
        node = match node {
            toml::Value::Table(t) => {
                if last {
                    t.insert(part.to_string(), value);
                    return Ok(());
                }
                t.entry(part.to_string())
                    .or_insert_with(|| toml::Value::Table(toml::Table::new()))
            }
            toml::Value::Array(a) => {
                let i: usize = part
                    .parse()
                    .map_err(|_| format!("'{part}' is not an index into a list"))?;
                let len = a.len();
                let slot = a
                    .get_mut(i)
                    .ok_or_else(|| format!("index {i} is past the list's {len} entries"))?;
                if last {
                    *slot = value;
                    return Ok(());
                }
                slot
            }
            _ => return Err(format!("'{part}' is below a value that is not a table")),
        };
    }
    Ok(())
}

/// An axis into `actuators.N.control` on an actuator that gives its gains in the older form
/// (`pid = {...}`, `pid_multibody = {...}`): that actuator's gains move into a control table
/// first, `kind = "pid"` with the same gains and `multibody`, so the axis has a table to set.
fn upgrade_gain_keys(axis: &str, tree: &mut toml::Value) {
    let mut parts = axis.split('.');
    let (Some("actuators"), Some(index), Some("control")) =
        (parts.next(), parts.next(), parts.next())
    else {
        return;
    };
    let Some(actuator) = index.parse::<usize>().ok().and_then(|i| {
        tree.get_mut("actuators")
            .and_then(toml::Value::as_array_mut)
            .and_then(|a| a.get_mut(i))
            .and_then(toml::Value::as_table_mut)
    }) else {
        return;
    };
    if actuator.contains_key("control") {
        return;
    }
    let mut control = toml::Table::new();
    control.insert("kind".into(), toml::Value::String("pid".into()));
    if let Some(toml::Value::Table(gains)) = actuator.remove("pid") {
        control.extend(gains);
    }
    if let Some(multibody) = actuator.remove("pid_multibody") {
        control.insert("multibody".into(), multibody);
    }
    actuator.insert("control".into(), toml::Value::Table(control));
}

fn apply(
    base: &toml::Value,
    axis: &str,
    value: &toml::Value,
    tree: &mut toml::Value,
) -> Result<(), String> {
    if let Some(rest) = axis.strip_prefix(EVERY_ACTUATOR) {
        let n = base
            .get("actuators")
            .and_then(toml::Value::as_array)
            .map_or(0, Vec::len);
        if n == 0 {
            return Err("the base scenario has no actuators for 'actuators.*'".into());
        }
        for i in 0..n {
            apply(base, &format!("actuators.{i}.{rest}"), value, tree)?;
        }
        return Ok(());
    }
    upgrade_gain_keys(axis, tree);
    if axis == crate::layout::LAYOUT_AXIS {
        return crate::layout::apply(tree, value);
    }
    if axis == CAP_AXIS {
        let n = base
            .get("actuators")
            .and_then(toml::Value::as_array)
            .map_or(0, Vec::len);
        for i in 0..n {
            if let Some(a) = tree
                .get_mut("actuators")
                .and_then(|a| a.get_mut(i))
                .and_then(toml::Value::as_table_mut)
            {
                a.remove("relief_kpa");
            }
            set_path(tree, &format!("actuators.{i}.{CAP_AXIS}"), value.clone())?;
        }
        Ok(())
    } else {
        set_path(tree, axis, value.clone())
    }
}

/// The axes a sweep file may have: at least one, none into the protocol, and the heat maps'
/// row axis among them.
fn check_axes(file: &SweepFile) -> Result<(), SweepError> {
    if file.axes.is_empty() {
        return Err(SweepError::Invalid {
            field: "axes".into(),
            message: "names no axis".into(),
        });
    }
    if let Some(name) = file
        .axes
        .keys()
        .find(|k| k.split('.').next() == Some("protocol"))
    {
        return Err(SweepError::Invalid {
            field: format!("axes.{name}"),
            message: "a sweep runs the base scenario's protocol: its conditions are the \
                      base scenario's, not an axis"
                .into(),
        });
    }
    if let Some(rows) = &file.heatmap_rows
        && !file.axes.contains_key(rows)
    {
        return Err(SweepError::Invalid {
            field: "heatmap_rows".into(),
            message: format!(
                "'{rows}' is not one of the axes ({})",
                file.axes.keys().cloned().collect::<Vec<_>>().join(", ")
            ),
        });
    }
    Ok(())
}

impl Sweep {
    /// Reads a sweep file, its base scenario, and expands the grid; every point is validated
    /// as a scenario, so a bad value is refused before anything runs.
    pub fn from_path(path: &Path) -> Result<Sweep, SweepError> {
        let text = std::fs::read_to_string(path).map_err(|source| SweepError::Io {
            path: path.display().to_string(),
            source,
        })?;
        Sweep::from_text(&text, path.parent(), &path.display().to_string())
    }

    /// As [`Sweep::from_path`], from the text; `dir` is where relative paths start.
    pub fn from_text(text: &str, dir: Option<&Path>, source: &str) -> Result<Sweep, SweepError> {
        let mut file: SweepFile = from_toml(text, source)?;
        let mut cautions = rename_old_axes(&mut file)?;
        let (base_text, base_name, base_dir) = match shipped::scenario(&file.base) {
            Some(t) => (t.to_string(), file.base.clone(), None),
            None => {
                let p: PathBuf =
                    dir.map_or_else(|| PathBuf::from(&file.base), |d| d.join(&file.base));
                let t = std::fs::read_to_string(&p).map_err(|source| SweepError::Io {
                    path: p.display().to_string(),
                    source,
                })?;
                let stem = p
                    .file_stem()
                    .map_or("scenario".into(), |s| s.to_string_lossy().into_owned());
                (t, stem, p.parent().map(Path::to_path_buf))
            }
        };
        let base = Scenario::from_text(&base_text, &base_name, base_dir.clone(), &file.base)?;
        cautions.extend(base.file().cautions());
        let base_tree: toml::Value = from_toml(&base_text, &file.base)?;
        check_axes(&file)?;
        let axes: Vec<(String, Vec<toml::Value>)> = file
            .axes
            .iter()
            .map(|(name, v)| Ok((name.clone(), axis_values(name, v)?)))
            .collect::<Result<_, SweepError>>()?;
        let total = axes
            .iter()
            .try_fold(1usize, |n, (_, v)| n.checked_mul(v.len()))
            .filter(|n| *n <= MAX_POINTS)
            .ok_or_else(|| SweepError::Invalid {
                field: "axes".into(),
                message: format!(
                    "the grid has {} points, over the {MAX_POINTS} a sweep runs",
                    describe_product(&axes)
                ),
            })?;
        let protocol = protocol_condition(&base);
        let mut points = Vec::with_capacity(total);
        let mut baselines: Vec<Baseline> = Vec::new();
        for index in 0..total {
            // Mixed-radix digits, the first axis slowest.
            let mut rest = index;
            let mut digits = vec![0; axes.len()];
            for (k, (_, values)) in axes.iter().enumerate().rev() {
                digits[k] = rest % values.len();
                rest /= values.len();
            }
            let params: Vec<(String, toml::Value)> = axes
                .iter()
                .zip(&digits)
                .map(|((name, values), &d)| (name.clone(), values[d].clone()))
                .collect();
            let mut tree = base_tree.clone();
            for (name, value) in &params {
                apply(&base_tree, name, value, &mut tree).map_err(|message| {
                    SweepError::Invalid {
                        field: format!("axes.{name}"),
                        message,
                    }
                })?;
            }
            let point = |source| SweepError::Point {
                params: describe(&params),
                source,
            };
            let scenario_text = toml::to_string(&tree)
                .map_err(|e| point(softleg_scenario::ScenarioError::Serialize(e)))?;
            let mut scenario =
                Scenario::from_text(&scenario_text, &base.name, base_dir.clone(), "sweep point")
                    .map_err(point)?;
            // The point's provenance is the base file's (the axes are in the sweep's hash).
            scenario.source_sha256 = base.source_sha256.clone();
            let baseline = match protocol {
                Some(condition) => {
                    let b = baseline_for(&mut baselines, &params, &scenario).map_err(point)?;
                    scenario = only(&scenario, condition).map_err(point)?;
                    Some(b)
                }
                None => None,
            };
            points.push(Point {
                index,
                params,
                scenario,
                baseline,
            });
        }
        Ok(Sweep {
            sha256: sha256_hex(text.as_bytes()),
            axes: axes.into_iter().map(|(n, _)| n).collect(),
            file,
            base,
            points,
            protocol,
            baselines,
            cautions,
        })
    }
}

/// The index of the baseline of a point with `params` (made from its scenario when it is the
/// first point of its kind).
fn baseline_for(
    baselines: &mut Vec<Baseline>,
    params: &[(String, toml::Value)],
    scenario: &Scenario,
) -> Result<usize, softleg_scenario::ScenarioError> {
    let person: Vec<(String, toml::Value)> = params
        .iter()
        .filter(|(axis, _)| !device_only(axis))
        .cloned()
        .collect();
    if let Some(index) = baselines.iter().position(|b| b.params == person) {
        return Ok(index);
    }
    baselines.push(Baseline {
        params: person,
        scenario: only(scenario, Condition::NoExo)?,
    });
    Ok(baselines.len() - 1)
}

/// `a = 1, b = 2`.
pub fn describe(params: &[(String, toml::Value)]) -> String {
    params
        .iter()
        .map(|(k, v)| format!("{k} = {v}"))
        .collect::<Vec<_>>()
        .join(", ")
}
