//! The assets built into the library, so a run needs no files: the leg, the nets, their bench
//! session's sensor errors, and the
//! shipped scenarios (byte for byte the files under `assets/` and `scenarios/`).

/// `assets/leg.urdf`.
pub const LEG_URDF: &str = include_str!("../../../assets/leg.urdf");
/// `assets/nets/net_a.json`.
pub const NET_A: &str = include_str!("../../../assets/nets/net_a.json");
/// `assets/nets/net_b.json`.
pub const NET_B: &str = include_str!("../../../assets/nets/net_b.json");
/// `assets/nets/net_c.json`.
pub const NET_C: &str = include_str!("../../../assets/nets/net_c.json");
/// `assets/nets/net_d.json`.
pub const NET_D: &str = include_str!("../../../assets/nets/net_d.json");
/// `assets/bench/bench.csv`: the bench session the shipped nets were fitted to.
pub const BENCH_CSV: &str = include_str!("../../../assets/bench/bench.csv");
/// The shipped nets by file name (`net_a.json` ... `net_d.json`).
pub const NETS: [(&str, &str); 4] = [
    ("net_a.json", NET_A),
    ("net_b.json", NET_B),
    ("net_c.json", NET_C),
    ("net_d.json", NET_D),
];

/// `assets/nets/sensors.json`: the errors the shipped bench session's sensors drew.
pub const SENSORS: &str = include_str!("../../../assets/nets/sensors.json");

/// `assets/nets/calibration.json`: the shipped bench unit's own calibration session, measured
/// (the reference another unit's `softleg calibrate` divides by).
pub const CALIBRATION: &str = include_str!("../../../assets/nets/calibration.json");

/// `assets/bench/calibration.toml`: the unit calibration session's protocol.
pub const CALIBRATION_PROTOCOL: &str = include_str!("../../../assets/bench/calibration.toml");

/// The shipped scenarios: (name, file text).
pub const SCENARIOS: [(&str, &str); 7] = [
    (
        "squat_to_stand_45kg",
        include_str!("../../../scenarios/squat_to_stand_45kg.toml"),
    ),
    (
        "squat_cycles_45kg",
        include_str!("../../../scenarios/squat_cycles_45kg.toml"),
    ),
    (
        "squat_cycles_pid_45kg",
        include_str!("../../../scenarios/squat_cycles_pid_45kg.toml"),
    ),
    (
        "squat_human_45kg",
        include_str!("../../../scenarios/squat_human_45kg.toml"),
    ),
    (
        "squat_to_stand_pid_45kg",
        include_str!("../../../scenarios/squat_to_stand_pid_45kg.toml"),
    ),
    (
        "knee_45kg",
        include_str!("../../../scenarios/knee_45kg.toml"),
    ),
    (
        "ankle_45kg",
        include_str!("../../../scenarios/ankle_45kg.toml"),
    ),
];

/// The scenario `softleg run` runs when given none.
pub const DEFAULT_SCENARIO: &str = "squat_to_stand_45kg";

/// Shipped scenarios that the fixtures and the false-alarm check do not run (faults and a
/// valve whose dead time steps are their own studies, with their own tests): (name, file text).
pub const MORE_SCENARIOS: [(&str, &str); 3] = [
    (
        "faults_squat_45kg",
        include_str!("../../../scenarios/faults_squat_45kg.toml"),
    ),
    (
        "valve_delay_steps",
        include_str!("../../../scenarios/valve_delay_steps.toml"),
    ),
    (
        "squat_to_stand_hip_45kg",
        include_str!("../../../scenarios/squat_to_stand_hip_45kg.toml"),
    ),
];

/// A shipped scenario's text by name.
pub fn scenario(name: &str) -> Option<&'static str> {
    SCENARIOS
        .iter()
        .chain(&MORE_SCENARIOS)
        .find(|(n, _)| *n == name)
        .map(|(_, t)| *t)
}

/// Every shipped scenario's name.
pub fn scenario_names() -> Vec<&'static str> {
    SCENARIOS
        .iter()
        .chain(&MORE_SCENARIOS)
        .map(|s| s.0)
        .collect()
}
