//! The balance rule that sets the hip.
//!
//! The paper's loads assume the line of gravity stays `x1` in front of the ankle. A foot welded
//! to the ground would take any moment, so here that line is a property of the posture: the hip
//! leans the payload (the upper body) until the combined centre of mass of everything the foot
//! carries is over the line.

use softleg_leg::{JointId, Leg, LegError, LinkId};

/// A trunk that can move the combined centre of mass by less than this (m) at its furthest
/// lean is taken as massless by the balance rule (the scenarios floor the payload at 1 g).
const MIN_SHIFT_M: f64 = 1e-3;

/// The balance rule: which joint leans which link, and where the centre of mass must be.
#[derive(Debug, Clone, PartialEq)]
pub struct Balance {
    /// The joint that leans the upper body (URDF name `hip`).
    pub hip: JointId,
    /// The link it leans (URDF name `payload`).
    pub trunk: LinkId,
    /// The joint the foot turns about (URDF name `ankle`).
    pub ankle: JointId,
    /// The ankle's link (the tibia, child of the ankle joint).
    pub shank: LinkId,
    /// Where the centre of mass must be, forward of the ankle, m (the paper's x1 = 0.048).
    pub line_forward_of_ankle_m: f64,
}

impl Balance {
    /// The rule for `assets/leg.urdf`'s names, with the paper's x1.
    pub fn for_leg(leg: &Leg) -> Result<Balance, LegError> {
        Ok(Balance {
            hip: leg.joint("hip")?,
            trunk: leg.link("payload")?,
            ankle: leg.joint("ankle")?,
            shank: leg.link("tibia")?,
            line_forward_of_ankle_m: softleg_leg::paper::GRAVITY_LINE_X1_M,
        })
    }

    /// The hip angle that puts the combined centre of mass over the line, for the leg's current
    /// ankle and knee angles (the hip's own current angle does not matter). Errors when the
    /// trunk cannot lean far enough, or the angle is outside the hip's limits.
    pub fn hip_q(&self, leg: &Leg) -> Result<f64, BalanceError> {
        let target = self.hip_target(leg);
        match target.shortfall {
            None => Ok(target.q_rad),
            Some(shortfall) => Err(BalanceError { shortfall }),
        }
    }

    /// As [`Balance::hip_q`], but when the balance is out of reach the nearest achievable hip
    /// angle (the trunk at its furthest lean, or the hip at its limit), with what fell short.
    pub fn hip_target(&self, leg: &Leg) -> HipTarget {
        let g = leg.description();
        // Everything but the root and the trunk, at the current posture.
        let (mut m_rest, mut mx_rest) = (0.0, 0.0);
        for k in 1..g.links.len() {
            if k != self.trunk.0 {
                let m = leg.link_mass_kg(LinkId(k));
                m_rest += m;
                mx_rest += m * leg.link_com(LinkId(k))[0];
            }
        }
        let m_trunk = leg.link_mass_kg(self.trunk);
        let total = m_rest + m_trunk;
        let ankle_x = leg.point_world(self.shank, [0.0; 3])[0];
        let target_x = ankle_x + self.line_forward_of_ankle_m;
        let hip_origin = leg.world_from_link(self.trunk).translation.vector;
        // Trunk centre of mass in its frame: x = hip_x + cx cos(phi) + cz sin(phi), with phi the
        // trunk's absolute lean (every joint turns about +y).
        let [cx, _, cz] = g.links[self.trunk.0].com_m;
        let reach = (cx * cx + cz * cz).sqrt();
        // A trunk without mass balances nothing and weighs on nothing: it stands upright over
        // the hip (the division below would send it to its furthest lean).
        let needed = if m_trunk * reach > MIN_SHIFT_M * total {
            (total * target_x - mx_rest) / m_trunk - hip_origin[0]
        } else {
            0.0
        };
        let mut shortfall = None;
        if needed.abs() > reach {
            shortfall = Some(format!(
                "the upper body's centre of mass would have to be {needed:.3} m in front of the hip, \
                 beyond its {reach:.3} m reach"
            ));
        }
        let phi = (needed.clamp(-reach, reach) / reach).asin() - cx.atan2(cz);
        // The trunk's lean is the femur's plus the hip angle.
        let femur_lean = self.absolute_lean(leg) - leg.q(self.hip);
        // Angles from atan2 wrap at +-180 deg: bring the hip angle into one turn about zero.
        let mut hip_q = (phi - femur_lean + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
            - std::f64::consts::PI;
        if let Some([lo, hi]) = leg.limits(self.hip)
            && !(lo..=hi).contains(&hip_q)
        {
            if shortfall.is_none() {
                shortfall = Some(format!(
                    "balance needs the hip at {:.1} deg, outside its limits [{:.1}, {:.1}] deg",
                    hip_q.to_degrees(),
                    lo.to_degrees(),
                    hi.to_degrees()
                ));
            }
            // The nearer stop around the circle: a lean just past a half turn is still next to
            // the upper stop, however the angle wrapped.
            let around = |a: f64| {
                (a + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI
            };
            hip_q = if around(hip_q - lo).abs() <= around(hip_q - hi).abs() {
                lo
            } else {
                hi
            };
        }
        HipTarget {
            q_rad: hip_q,
            shortfall,
        }
    }

    /// The trunk's absolute lean from vertical, rad (positive forward).
    pub fn absolute_lean(&self, leg: &Leg) -> f64 {
        let r = leg.world_from_link(self.trunk).rotation;
        // The trunk's z axis is the third column; its lean is atan2(x, z).
        r[(0, 2)].atan2(r[(2, 2)])
    }

    /// Centre of pressure forward of the ankle: the ankle's holding torque over the total weight
    /// the foot carries (the torque in the URDF sign: negative holds a forward lean).
    pub fn centre_of_pressure_m(leg: &Leg, ankle_holding_torque_nm: f64) -> f64 {
        let (m, _) = leg.moving_com();
        -ankle_holding_torque_nm / (m * leg.gravity_m_s2())
    }
}

/// The hip angle the balance rule asks for.
#[derive(Debug, Clone, PartialEq)]
pub struct HipTarget {
    /// The hip angle, rad (within the hip's limits).
    pub q_rad: f64,
    /// Why the centre of mass cannot be put over the line, if it cannot.
    pub shortfall: Option<String>,
}

/// A posture the wearer cannot balance: what fell short ([`HipTarget::shortfall`]).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("balance: {shortfall}")]
pub struct BalanceError {
    /// Why the centre of mass cannot be put over the line.
    pub shortfall: String,
}
