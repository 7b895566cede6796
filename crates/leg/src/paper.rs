//! The paper's postures and closed-form loads (Shi & Wijesundara 2026, Sec. 4.1, Eq. 25-31).

use crate::ThetaMap;

/// Tibia length, L_T (m).
pub const TIBIA_LENGTH_M: f64 = 0.344;
/// Distance of the line of gravity in front of the ankle, x1 (m).
pub const GRAVITY_LINE_X1_M: f64 = 0.048;
/// Gravity in the paper's formulas (m/s²).
pub const PAPER_G_M_S2: f64 = 9.8;
/// Ankle-knee coupling slope S of Eq. 25.
pub const COUPLING_S: f64 = 0.188;

/// Eq. 25: the ankle angle beta (tibia to horizontal) that goes with a knee angle alpha,
/// `beta = S (alpha - 40 deg) + 60 deg` (degrees in, degrees out).
pub fn coupled_ankle_deg(knee_deg: f64) -> f64 {
    COUPLING_S * (knee_deg - 40.0) + 60.0
}

/// Eq. 25 the other way: the knee angle alpha that goes with an ankle angle beta, held within
/// the squat-to-stand range 40..180 deg (degrees in, degrees out).
pub fn coupled_knee_deg(ankle_deg: f64) -> f64 {
    (40.0 + (ankle_deg - 60.0) / COUPLING_S).clamp(40.0, 180.0)
}

/// Which of the knee and the ankle follows the other through Eq. 25: decided once, from the
/// joints' names, and then the one rule for the follower's angle and rate.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Coupling {
    /// The ankle's beta follows the knee's alpha ([`coupled_ankle_deg`]).
    AnkleFollowsKnee,
    /// The knee's alpha follows the ankle's beta ([`coupled_knee_deg`]).
    KneeFollowsAnkle,
}

impl Coupling {
    /// The coupling of joint `follower` to joint `leader` (the shipped leg's names, `knee` and
    /// `ankle`); `None` for any other pair.
    pub fn between(follower: &str, leader: &str) -> Option<Coupling> {
        match (follower, leader) {
            ("ankle", "knee") => Some(Coupling::AnkleFollowsKnee),
            ("knee", "ankle") => Some(Coupling::KneeFollowsAnkle),
            _ => None,
        }
    }

    /// The follower's bending angle at the leader's (degrees in, degrees out).
    pub fn follower_deg(self, leader_deg: f64) -> f64 {
        match self {
            Coupling::AnkleFollowsKnee => coupled_ankle_deg(leader_deg),
            Coupling::KneeFollowsAnkle => coupled_knee_deg(leader_deg),
        }
    }

    /// [`Coupling::follower_deg`] in radians.
    pub fn follower_rad(self, leader_rad: f64) -> f64 {
        self.follower_deg(leader_rad.to_degrees()).to_radians()
    }

    /// The follower's bending rate at the leader's (any unit, the same out as in): the slope S
    /// of Eq. 25 or its inverse (the knee's clamp to 40..180 deg is not applied).
    pub fn follower_rate(self, leader_rate: f64) -> f64 {
        match self {
            Coupling::AnkleFollowsKnee => COUPLING_S * leader_rate,
            Coupling::KneeFollowsAnkle => leader_rate / COUPLING_S,
        }
    }

    /// The follower's joint coordinate at the leader's (rad, on the shipped leg's maps).
    pub fn follower_q(self, leader_q: f64) -> f64 {
        self.follower_map()
            .q(self.follower_rad(self.leader_map().theta(leader_q)))
    }

    /// The leader's map from its joint coordinate to its bending angle on the shipped leg.
    pub fn leader_map(self) -> ThetaMap {
        match self {
            Coupling::AnkleFollowsKnee => ThetaMap::KNEE,
            Coupling::KneeFollowsAnkle => ThetaMap::ANKLE,
        }
    }

    /// The follower's map from its joint coordinate to its bending angle on the shipped leg.
    pub fn follower_map(self) -> ThetaMap {
        match self {
            Coupling::AnkleFollowsKnee => ThetaMap::ANKLE,
            Coupling::KneeFollowsAnkle => ThetaMap::KNEE,
        }
    }
}

/// Eq. 26/28: the knee's load torque for payload W (kg) at ankle angle beta (deg), N m.
pub fn knee_load_nm(payload_kg: f64, ankle_deg: f64) -> f64 {
    PAPER_G_M_S2 * payload_kg * (TIBIA_LENGTH_M * ankle_deg.to_radians().cos() - GRAVITY_LINE_X1_M)
}

/// Eq. 27/29: the knee's load inertia, kg m².
pub fn knee_inertia_kg_m2(payload_kg: f64, ankle_deg: f64) -> f64 {
    payload_kg * (TIBIA_LENGTH_M * ankle_deg.to_radians().cos() - GRAVITY_LINE_X1_M).powi(2)
}

/// Eq. 30: the ankle's load torque, N m.
pub fn ankle_load_nm(payload_kg: f64) -> f64 {
    PAPER_G_M_S2 * payload_kg * GRAVITY_LINE_X1_M
}

/// Eq. 31: the ankle's load inertia, kg m².
pub fn ankle_inertia_kg_m2(payload_kg: f64) -> f64 {
    payload_kg * GRAVITY_LINE_X1_M * GRAVITY_LINE_X1_M
}
