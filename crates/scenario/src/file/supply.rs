//! `[supply]`: the one air supply every valve of the device draws on.

use serde::{Deserialize, Serialize};
use softleg_units::Positive;

use super::ActuatorSpec;

/// `[supply]`: a regulator and the flow it can pass to all the valves together. Default: no
/// limit (each valve passes its own largest flow, as before the supply was modelled).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Supply {
    /// The most the supply passes to every valve together, dm^3/min (the valves' own unit,
    /// volume at the bag's pressure). `None`: no limit.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub flow_limit_dm3_min: Option<Positive>,
    /// The regulator's gauge pressure, kPa: no bag is filled above it (each bag's cap is the
    /// lower of its `cap_kpa` and this). `None`: no regulator below the caps.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub regulator_kpa: Option<Positive>,
    /// How the inflow is shared when the valves together ask for more than the limit.
    pub rule: SupplyRule,
    /// For `rule = "priority"`: the bags in the order served, first first, each by its name or
    /// its joint (a joint names every bag on it); a bag not named comes after those named, in
    /// the file's order. A name no worn bag has is refused.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub priority: Vec<String>,
}

/// How the supply's limit is shared among the valves that inflate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SupplyRule {
    /// Every inflating valve gets the same fraction of what it asked for (default: no joint is
    /// starved, and no joint needs to be ranked).
    #[default]
    Proportional,
    /// Valves are served whole in `priority` order until the limit is spent; the next gets what
    /// is left, the rest nothing.
    Priority,
    /// By what each bag can use: the bags whose measured pressure is more than 1 kPa under their
    /// caps share the limit first, in proportion to their requests; a bag at its cap (what it is
    /// sent would leave through its relief valve) gets only what they leave.
    Usable,
}

impl Supply {
    /// The cap a bag is filled to, gauge kPa: its own `cap_kpa`, or the regulator's pressure
    /// where that is lower (the regulator is modelled as the bag's relief cap: no bag gets
    /// above it).
    pub fn bag_cap_kpa(&self, a: &ActuatorSpec) -> Positive {
        match self.regulator_kpa {
            Some(r) if r.get() < a.cap_kpa().get() => r,
            _ => a.cap_kpa(),
        }
    }
}
