//! A scenario: its checked file and where it came from, the loading of what it runs on
//! ([`Assets`]), and what it is told before it runs.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use softleg_bench::sensors::SessionSensors;
use softleg_bench::unit::UnitCalibration;
use softleg_nets::NetFile;

use crate::assets::{Assets, NetAsset, sha256_hex};
use crate::file::ScenarioFile;
use crate::{ScenarioError, shipped};

/// A scenario ready to run: the checked file, where it came from, and its hash.
///
/// The file is reachable only through [`Scenario::file`] and changed only through
/// [`Scenario::edit`], which checks the rules between fields again: a `Scenario` always holds a
/// file that passed them, so nothing downstream checks it twice.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// The checked (and possibly overridden) file.
    pub(crate) file: ScenarioFile,
    /// Name of the run.
    pub name: String,
    /// SHA-256 of the file's bytes as read.
    pub source_sha256: String,
    /// Directory relative paths in the file are taken from (`None`: the current directory).
    pub base_dir: Option<PathBuf>,
}

/// The part of the person's strength at the start squat past which a run is warned that the
/// rise may be beyond them: on the shipped person the hip's hold takes 76 % at 45 kg, which
/// they stand up with, and 88 % at 52.5 kg, where they give up mid-rise (the shipped sweep).
pub const NEAR_STRENGTH: f64 = 0.85;

/// How far a hip bag's `start_deg` may be from where the person's balance puts the hip before
/// the run says so, deg.
pub const HIP_START_NOTICE_DEG: f64 = 2.0;

impl Scenario {
    /// Reads and checks a scenario file.
    pub fn from_path(path: &Path) -> Result<Scenario, ScenarioError> {
        let text = std::fs::read_to_string(path).map_err(|source| ScenarioError::Io {
            path: path.display().to_string(),
            source,
        })?;
        let stem = path
            .file_stem()
            .map_or("scenario".into(), |s| s.to_string_lossy().into_owned());
        Scenario::from_text(
            &text,
            &stem,
            path.parent().map(Path::to_path_buf),
            &path.display().to_string(),
        )
    }

    /// A scenario from its text; `default_name` is used when the file has no `name`.
    pub fn from_text(
        text: &str,
        default_name: &str,
        base_dir: Option<PathBuf>,
        source: &str,
    ) -> Result<Scenario, ScenarioError> {
        let file = ScenarioFile::parse(text, source)?;
        Ok(Scenario {
            name: file
                .name
                .clone()
                .unwrap_or_else(|| default_name.to_string()),
            file,
            source_sha256: sha256_hex(text.as_bytes()),
            base_dir,
        })
    }

    /// One of the shipped scenarios, built in (see [`shipped::SCENARIOS`]).
    pub fn shipped(name: &str) -> Result<Scenario, ScenarioError> {
        let text = shipped::scenario(name).ok_or_else(|| ScenarioError::Invalid {
            field: "scenario".into(),
            message: format!(
                "no shipped scenario '{name}' (there are: {})",
                shipped::scenario_names().join(", ")
            ),
        })?;
        Scenario::from_text(text, name, None, &format!("shipped scenario {name}"))
    }

    /// The file.
    pub fn file(&self) -> &ScenarioFile {
        &self.file
    }

    /// What the run should be told before it starts: the file's cautions (older keys, values
    /// the device or its nets cannot honour), and, with the human wearer on the leg, each joint
    /// whose holding torque at the start squat with this payload is past the person's strength
    /// there (without the device: the hip, which no bag reaches, or a joint the bags may help).
    pub fn preflight(&self) -> Result<Vec<String>, ScenarioError> {
        let mut notes = self.file.cautions();
        notes.extend(self.physical_warnings(&self.assets()?)?);
        Ok(notes)
    }

    /// The pre-run warnings that need the leg and the nets: the start squat against the
    /// person's strength, and each torque-assist bag against its share of the load at the
    /// movement's end.
    pub(crate) fn physical_warnings(&self, assets: &Assets) -> Result<Vec<String>, ScenarioError> {
        let mut notes = self.strength_warnings(assets)?;
        notes.extend(self.hip_start_warnings(assets)?);
        for s in crate::mechanics::short_reaches(&self.file, assets)? {
            notes.push(format!(
                "actuators[{}] ({}): assist_ratio asks {:.1} N m at the movement's end ({:.1} deg); under its {} kPa cap (or the nets' top) the bag gives at most {:.1} N m there, {:.2} of the load: the person carries the rest",
                s.index,
                s.joint,
                s.asked_nm,
                s.angle_deg,
                crate::file::shown(self.file.actuators[s.index].cap_kpa().get()),
                s.reach_nm,
                s.holdable_ratio
            ));
        }
        Ok(notes)
    }

    /// A worn hip bag whose `start_deg` is more than [`HIP_START_NOTICE_DEG`] from where the
    /// person's balance puts the hip, where the bag starts on the leg.
    fn hip_start_warnings(&self, assets: &Assets) -> Result<Vec<String>, ScenarioError> {
        let f = &self.file;
        let hips: Vec<(usize, f64)> = f
            .actuators
            .iter()
            .enumerate()
            .filter(|(_, a)| a.worn && a.joint == "hip")
            .map(|(i, a)| (i, a.start_deg.get()))
            .collect();
        if hips.is_empty() || f.load != crate::LoadMode::Multibody {
            return Ok(Vec::new());
        }
        let balanced = crate::mechanics::hip_bag_start_deg(f, assets)?;
        Ok(hips
            .into_iter()
            .filter(|(_, given)| (given - balanced).abs() > HIP_START_NOTICE_DEG)
            .map(|(i, given)| {
                format!(
                    "actuators[{i}].start_deg {} deg: the person's balance puts the hip at {balanced:.1} deg in the start squat with this payload; the bag starts there",
                    crate::file::shown(given)
                )
            })
            .collect())
    }

    /// The joints whose holding torque at the start squat is past, or near, the person's
    /// strength there (see [`NEAR_STRENGTH`]).
    fn strength_warnings(&self, assets: &Assets) -> Result<Vec<String>, ScenarioError> {
        let payload = crate::file::shown(self.file.payload_kg.get());
        Ok(crate::mechanics::hold_demands(&self.file, assets)?
            .into_iter()
            .filter(|d| d.ratio() > NEAR_STRENGTH)
            .map(|d| {
                let verdict = if d.ratio() > 1.0 {
                    "unaided they cannot hold it, let alone rise"
                } else {
                    "the rise asks more than the hold, so it may be beyond them"
                };
                format!(
                    "payload {payload} kg: holding the start squat takes the {} {:.0} N m, {:.0} % of this person's strength there ({:.0} N m, without the device): {verdict}",
                    d.joint,
                    d.holding_nm,
                    100.0 * d.ratio(),
                    d.strength_nm
                )
            })
            .collect())
    }

    /// Each joint's holding torque and the person's strength at the human wearer's start squat
    /// with this payload, without the device (empty without the human wearer on the leg).
    pub fn hold_demands(&self) -> Result<Vec<crate::mechanics::HoldDemand>, ScenarioError> {
        crate::mechanics::hold_demands(&self.file, &self.assets()?)
    }

    /// Changes the file (an override, a sweep point, a test's variant) and checks it again;
    /// on a refusal the scenario keeps its previous file.
    ///
    /// ```
    /// use softleg_scenario::{LoadMode, Scenario};
    /// let mut s = Scenario::shipped("knee_45kg")?;
    /// s.edit(|f| f.load = LoadMode::ClosedForm)?;
    /// assert_eq!(s.file().load, LoadMode::ClosedForm);
    /// # Ok::<(), softleg_scenario::ScenarioError>(())
    /// ```
    pub fn edit(&mut self, change: impl FnOnce(&mut ScenarioFile)) -> Result<(), ScenarioError> {
        let mut file = self.file.clone();
        change(&mut file);
        file.check_consistency()?;
        self.file = file;
        Ok(())
    }

    fn resolve(&self, p: &Path) -> PathBuf {
        match &self.base_dir {
            Some(dir) if p.is_relative() => dir.join(p),
            _ => p.to_path_buf(),
        }
    }

    /// Loads the leg description and the nets the scenario names (or the shipped ones).
    pub fn assets(&self) -> Result<Assets, ScenarioError> {
        let read = |p: &Path| {
            std::fs::read_to_string(p).map_err(|source| ScenarioError::Io {
                path: p.display().to_string(),
                source,
            })
        };
        let (urdf_text, urdf_name) = match &self.file.physics.urdf {
            Some(p) => {
                let p = self.resolve(p);
                (read(&p)?, p.display().to_string())
            }
            None => (
                shipped::LEG_URDF.to_string(),
                "assets/leg.urdf (shipped)".into(),
            ),
        };
        let description = softleg_leg::parse_urdf(&urdf_text, &urdf_name)?;
        let net = |file: &str, shipped_text: &str| -> Result<NetAsset, ScenarioError> {
            let (text, name) = match &self.file.nets.dir {
                Some(dir) => {
                    let p = self.resolve(dir).join(file);
                    (read(&p)?, p.display().to_string())
                }
                None => (
                    shipped_text.to_string(),
                    format!("assets/nets/{file} (shipped)"),
                ),
            };
            let (_, net) = NetFile::parse(&text, &name)?;
            Ok(NetAsset {
                file: file.to_string(),
                net: Arc::new(net),
                sha256: sha256_hex(text.as_bytes()),
            })
        };
        let bench_sensors = match &self.file.nets.dir {
            Some(dir) => {
                let p = self.resolve(dir).join("sensors.json");
                match p.exists() {
                    true => Some(SessionSensors::parse(&read(&p)?, &p.display().to_string())?),
                    false => None,
                }
            }
            None => Some(SessionSensors::parse(
                shipped::SENSORS,
                "assets/nets/sensors.json (shipped)",
            )?),
        };
        let mut calibrations = BTreeMap::new();
        for (i, a) in self.file.actuators.iter().enumerate() {
            let Some(path) = &a.calibration else { continue };
            let p = self.resolve(path);
            let unit =
                UnitCalibration::from_json(&read(&p)?).map_err(|e| ScenarioError::Invalid {
                    field: format!("actuators[{i}].calibration"),
                    message: format!("{}: {e}", p.display()),
                })?;
            calibrations.insert(a.name().to_string(), unit);
        }
        Ok(Assets {
            calibrations,
            urdf_sha256: sha256_hex(urdf_text.as_bytes()),
            description,
            bench_sensors,
            net_a: net("net_a.json", shipped::NET_A)?,
            net_b: net("net_b.json", shipped::NET_B)?,
            net_c: net("net_c.json", shipped::NET_C)?,
        })
    }
}
