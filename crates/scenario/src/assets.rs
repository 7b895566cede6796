//! What a run runs on besides its file: the leg's description and the nets, each with the hash
//! of the text it was read from.

use std::collections::BTreeMap;
use std::sync::Arc;

use sha2::{Digest, Sha256};
use softleg_bench::sensors::SessionSensors;
use softleg_bench::unit::UnitCalibration;
use softleg_leg::LegDescription;
use softleg_nets::Net;

/// Hex SHA-256 of some bytes.
pub fn sha256_hex(bytes: &[u8]) -> String {
    Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// The leg description and the nets of a run, with their hashes.
#[derive(Debug, Clone)]
pub struct Assets {
    /// The parsed URDF.
    pub description: LegDescription,
    /// SHA-256 of the URDF text.
    pub urdf_sha256: String,
    /// Net_A, (mass, angle) -> pressure: the neural plant's first net.
    pub net_a: NetAsset,
    /// Net_B, (mass, pressure) -> torque: the plant's second net and the estimator's torque.
    pub net_b: NetAsset,
    /// Net_C, (mass, pressure) -> angle: the estimator's angle.
    pub net_c: NetAsset,
    /// The errors of the bench session's sensors the nets were fitted on (`sensors.json` beside
    /// the nets), if the nets came with them.
    pub bench_sensors: Option<SessionSensors>,
    /// The unit calibrations the file's actuators name (`actuators[].calibration`), by actuator
    /// name.
    pub calibrations: BTreeMap<String, UnitCalibration>,
}

/// A net and the file it came from.
#[derive(Debug, Clone)]
pub struct NetAsset {
    /// File name (`net_a.json`, ...).
    pub file: String,
    /// The net.
    pub net: Arc<Net>,
    /// SHA-256 of the file's text.
    pub sha256: String,
}

impl Assets {
    /// The nets with their file names, in the order A, B, C.
    pub fn nets(&self) -> [&NetAsset; 3] {
        [&self.net_a, &self.net_b, &self.net_c]
    }
}
