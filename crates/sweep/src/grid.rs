//! The sweep file and its grid.

use std::path::{Path, PathBuf};

use serde::Deserialize;
use std::num::NonZeroUsize;

use softleg_scenario::file::from_toml;
use softleg_scenario::{Scenario, sha256_hex, shipped};
use softleg_units::Finite;

use crate::SweepError;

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
    /// The axes, in order (the first varies slowest). `payload_kg` and `pressure_cap_kpa` (the
    /// relief cap of every actuator) are the two main axes; any other key is a dotted path into
    /// the scenario (`feedback`, `actuators.0.valve.delay_s`, ...).
    pub axes: toml::Table,
    /// The metrics drawn as heat maps over the two main axes.
    #[serde(default = "default_heatmaps")]
    pub heatmaps: Vec<String>,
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
    /// The scenario with the values applied.
    pub scenario: Scenario,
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
    upgrade_gain_keys(axis, tree);
    if axis == "pressure_cap_kpa" {
        let n = base
            .get("actuators")
            .and_then(toml::Value::as_array)
            .map_or(0, Vec::len);
        for i in 0..n {
            set_path(tree, &format!("actuators.{i}.relief_kpa"), value.clone())?;
        }
        Ok(())
    } else {
        set_path(tree, axis, value.clone())
    }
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
        let file: SweepFile = from_toml(text, source)?;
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
        let base_tree: toml::Value = from_toml(&base_text, &file.base)?;
        if file.axes.is_empty() {
            return Err(SweepError::Invalid {
                field: "axes".into(),
                message: "names no axis".into(),
            });
        }
        let axes: Vec<(String, Vec<toml::Value>)> = file
            .axes
            .iter()
            .map(|(name, v)| Ok((name.clone(), axis_values(name, v)?)))
            .collect::<Result<_, SweepError>>()?;
        let total: usize = axes.iter().map(|(_, v)| v.len()).product();
        let mut points = Vec::with_capacity(total);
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
            points.push(Point {
                index,
                params,
                scenario,
            });
        }
        Ok(Sweep {
            sha256: sha256_hex(text.as_bytes()),
            axes: axes.into_iter().map(|(n, _)| n).collect(),
            file,
            base,
            points,
        })
    }
}

/// `a = 1, b = 2`.
pub fn describe(params: &[(String, toml::Value)]) -> String {
    params
        .iter()
        .map(|(k, v)| format!("{k} = {v}"))
        .collect::<Vec<_>>()
        .join(", ")
}
