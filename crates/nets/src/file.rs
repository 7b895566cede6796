//! Model files: one JSON document per net.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::{Hull, Layer, Net, NetError, Signal};

/// Version of the model-file layout; a file of another version is refused.
///
/// The optional `hull` did not change it: every file without a hull reads as before, and a
/// build older than the hull refuses a file with one by naming the unknown field `hull`.
pub const FORMAT_VERSION: u32 = 1;

/// How a net was trained: enough to tell two nets apart and to reproduce one.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrainingInfo {
    /// SHA-256 of the bench-log file the net was fitted to, hex.
    pub data_sha256: String,
    /// Rows of that file used for training (the rest were held out).
    pub training_rows: usize,
    /// Seed of the initialisation.
    pub seed: u64,
    /// The softleg version that trained it.
    pub softleg_version: String,
    /// Algorithm, e.g. `trainbr`.
    pub algorithm: String,
    /// Levenberg-Marquardt epochs of the kept restart.
    pub epochs: usize,
    /// Why training stopped.
    pub stop_reason: String,
    /// Effective number of parameters, gamma.
    pub effective_parameters: f64,
    /// Restarts tried, and the rule that chose among them.
    pub restarts: usize,
    /// The rule that chose the kept restart.
    pub selection: String,
}

/// A net as stored on disk.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NetFile {
    /// Layout version, [`FORMAT_VERSION`].
    pub format_version: u32,
    /// Short name, e.g. `net_a`.
    pub name: String,
    /// What it computes, in words.
    pub description: String,
    /// Inputs, with units and confidence box.
    pub inputs: Vec<Signal>,
    /// For a 2-input net, the vertices of the convex hull of its training inputs,
    /// counter-clockwise, in the inputs' units and order. Absent in files written before it
    /// (and left out when there is none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hull: Option<Vec<[f64; 2]>>,
    /// Outputs, with units and scaling range.
    pub outputs: Vec<Signal>,
    /// Layers, input side first.
    pub layers: Vec<Layer>,
    /// Provenance, when the net was trained by softleg.
    pub training: Option<TrainingInfo>,
}

impl NetFile {
    /// The file form of a net.
    pub fn new(name: &str, description: &str, net: &Net, training: Option<TrainingInfo>) -> Self {
        NetFile {
            format_version: FORMAT_VERSION,
            name: name.to_string(),
            description: description.to_string(),
            inputs: net.inputs().to_vec(),
            hull: net.hull().map(|h| h.vertices().to_vec()),
            outputs: net.outputs().to_vec(),
            layers: net.layers().to_vec(),
            training,
        }
    }

    /// Builds the net the file describes, checking every shape and number, and the hull
    /// (at least three finite vertices, convex and counter-clockwise, inside the box).
    pub fn to_net(&self) -> Result<Net, NetError> {
        let net = Net::new(
            self.inputs.clone(),
            self.outputs.clone(),
            self.layers.clone(),
        )?;
        let Some(vertices) = &self.hull else {
            return Ok(net);
        };
        let hull = Hull::from_vertices(vertices).map_err(|source| NetError::Hull {
            field: "hull",
            source,
        })?;
        net.with_hull(hull)
    }

    /// The JSON text (pretty, with a final newline): the same net gives the same bytes.
    pub fn to_json(&self) -> Result<String, NetError> {
        let mut text = serde_json::to_string_pretty(self)
            .map_err(|e| NetError::Invalid(format!("{}: cannot serialise: {e}", self.name)))?;
        text.push('\n');
        Ok(text)
    }

    /// Parses and validates JSON text; `name` labels errors (a file name).
    pub fn parse(text: &str, name: &str) -> Result<(NetFile, Net), NetError> {
        let file: NetFile = serde_json::from_str(text).map_err(|source| NetError::Json {
            path: name.to_string(),
            source,
        })?;
        if file.format_version != FORMAT_VERSION {
            return Err(NetError::Version {
                path: name.to_string(),
                found: file.format_version,
                expected: FORMAT_VERSION,
            });
        }
        let net = file.to_net().map_err(|e| NetError::File {
            path: name.to_string(),
            source: Box::new(e),
        })?;
        Ok((file, net))
    }

    /// Reads and validates a model file.
    pub fn load(path: &Path) -> Result<(NetFile, Net), NetError> {
        let text = std::fs::read_to_string(path).map_err(|source| NetError::Io {
            path: path.display().to_string(),
            source,
        })?;
        Self::parse(&text, &path.display().to_string())
    }

    /// Writes the model file.
    pub fn save(&self, path: &Path) -> Result<(), NetError> {
        std::fs::write(path, self.to_json()?).map_err(|source| NetError::Io {
            path: path.display().to_string(),
            source,
        })
    }
}
