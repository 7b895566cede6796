//! How strong the wearer is: the largest torque each joint can make in each direction, as a
//! function of joint angle and speed.
//!
//! The curves are Anderson, Madigan & Nussbaum (2007), "Maximum voluntary joint torque as a
//! function of joint angle and angular velocity: model development and application to the lower
//! limb", J Biomech 40(14):3105-3113, Table 3, young men (18-25 years), mean coefficients.
//! Their model, with the joint angle `phi` in the paper's sense (rad) and the speed `w` positive
//! when the muscle shortens (concentric, rad/s):
//!
//! ```text
//! T(phi, w) = C1 m g h cos(C2 (phi - C3)) f(w)
//! f(w) = (2 C4 C5 + w (C5 - 3 C4)) / (2 C4 C5 + w (2 C5 - 4 C4))            w >= 0
//! f(w) = min((2 C4 C5 + w (C5 - 3 C4)) / (2 C4 C5 + w (2 C5 - 4 C4)) (1 - C6 w), 1.5)  w < 0
//! ```
//!
//! The lengthening branch here is the shortening formula continued to negative speeds, times
//! `(1 - C6 w)`, capped at 1.5 (the usual eccentric plateau of a muscle); it was not checked
//! against the paper's own eccentric formula, which was not at hand. The squat to stand is
//! almost all shortening.
//!
//! `m g h` is body weight times height (C1 is dimensionless), so the torque scales with the
//! subject: 75 kg and 1.75 m by default (the shipped leg's anthropometry). `f` is 1 at rest,
//! 0.75 at `w = C4` and 0.5 at `w = C5`.
//!
//! The paper's angles (flexion positive at hip and knee, dorsiflexion positive at the ankle) in
//! the URDF's joint coordinates `q` (`assets/leg.urdf`, every joint about +y):
//!
//! | joint | paper's angle | extension is | flexion is |
//! |-------|---------------|--------------|------------|
//! | hip   | flexion = `q` | `-q` torque (hip extension) | `+q` torque |
//! | knee  | flexion = `-q` | `+q` torque (knee extension) | `-q` torque |
//! | ankle | dorsiflexion = `q` | `-q` torque (plantarflexion) | `+q` torque (dorsiflexion) |
//!
//! **Past the measured range.** A deep squat reaches about 140 deg of knee flexion and about
//! 150 deg at the hip, beyond the angles Anderson et al. tested, and their cosine falls fast
//! there: knee extension reaches zero at 136.5 deg of flexion, which would make standing up
//! from a deep squat impossible for anyone. So each curve's angle factor is held, outside its
//! [`TRUSTED_RANGE_RAD`], at its value at the nearer edge, and never drops below
//! [`ANGLE_FACTOR_FLOOR`] of the peak. With the defaults, at the deep squat: knee extension
//! 0.549 of its 210 N m peak (115 N m), hip extension 0.819 of 207 N m (170 N m), ankle
//! plantarflexion 0.987 of 122 N m at 30 deg of dorsiflexion (inside the range).

/// Gravity in Anderson et al.'s normalisation (their torques are over `m g h` with this g).
const NORMALISATION_G_M_S2: f64 = 9.81;

/// The largest factor a lengthening muscle reaches over its isometric strength.
pub const ECCENTRIC_CAP: f64 = 1.5;

/// The smallest angle factor any curve takes (a muscle at a poor length still pulls).
pub const ANGLE_FACTOR_FLOOR: f64 = 0.1;

/// The range of the paper's angle (rad) over which a curve is taken as given; outside it the
/// angle factor is held at the edge: hip flexion -20..90 deg, knee flexion 0..110 deg, ankle
/// dorsiflexion -30..30 deg (the ranges this model trusts the fit over, about those of a
/// dynamometer; not the paper's stated test ranges).
pub const TRUSTED_RANGE_RAD: [(BodyJoint, [f64; 2]); 3] = [
    (BodyJoint::Hip, [-0.349_066, std::f64::consts::FRAC_PI_2]),
    (BodyJoint::Knee, [0.0, 1.919_862]),
    (
        BodyJoint::Ankle,
        [-std::f64::consts::FRAC_PI_6, std::f64::consts::FRAC_PI_6],
    ),
];

/// Which joint of the body a curve belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum BodyJoint {
    /// The hip (URDF `hip`).
    Hip,
    /// The knee (URDF `knee`).
    Knee,
    /// The ankle (URDF `ankle`).
    Ankle,
}

impl BodyJoint {
    /// The joint of the shipped leg's name, if it is one of the three.
    pub fn from_name(name: &str) -> Option<BodyJoint> {
        match name {
            "hip" => Some(BodyJoint::Hip),
            "knee" => Some(BodyJoint::Knee),
            "ankle" => Some(BodyJoint::Ankle),
            _ => None,
        }
    }

    /// The paper's angle from the URDF coordinate (rad), and its sign: `paper = sign * q`.
    pub fn paper_sign(self) -> f64 {
        match self {
            BodyJoint::Hip | BodyJoint::Ankle => 1.0,
            BodyJoint::Knee => -1.0,
        }
    }

    /// The sign of an extension torque in the URDF coordinate (+1: extension raises `q`).
    pub fn extension_sign(self) -> f64 {
        match self {
            BodyJoint::Knee => 1.0,
            BodyJoint::Hip | BodyJoint::Ankle => -1.0,
        }
    }

    fn trusted_range_rad(self) -> [f64; 2] {
        let index = match self {
            BodyJoint::Hip => 0,
            BodyJoint::Knee => 1,
            BodyJoint::Ankle => 2,
        };
        TRUSTED_RANGE_RAD[index].1
    }
}

/// Extension or flexion (at the ankle: plantarflexion or dorsiflexion).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Direction {
    /// Extension (ankle: plantarflexion).
    Extension,
    /// Flexion (ankle: dorsiflexion).
    Flexion,
}

/// One curve's coefficients, C1..C6 of Anderson et al.'s Table 3.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Curve {
    /// Peak torque over body weight times height.
    pub c1: f64,
    /// Width of the angle curve, 1/rad.
    pub c2: f64,
    /// Angle of the peak, rad (the paper's angle).
    pub c3: f64,
    /// Speed at which the torque falls to 75 %, rad/s.
    pub c4: f64,
    /// Speed at which it falls to 50 %, rad/s.
    pub c5: f64,
    /// Growth of the eccentric torque with lengthening speed, s/rad.
    pub c6: f64,
}

/// Table 3, young men, mean: hip, knee, ankle; extension then flexion.
const YOUNG_MEN: [(BodyJoint, Direction, Curve); 6] = [
    (
        BodyJoint::Hip,
        Direction::Extension,
        curve([0.161, 0.958, 0.932, 1.578, 3.190, 0.242]),
    ),
    (
        BodyJoint::Hip,
        Direction::Flexion,
        curve([0.113, 0.738, -0.214, 2.095, 4.267, 0.218]),
    ),
    (
        BodyJoint::Knee,
        Direction::Extension,
        curve([0.163, 1.258, 1.133, 1.517, 3.952, 0.095]),
    ),
    (
        BodyJoint::Knee,
        Direction::Flexion,
        curve([0.087, 0.869, 0.522, 2.008, 5.233, 0.304]),
    ),
    (
        BodyJoint::Ankle,
        Direction::Extension,
        curve([0.095, 1.391, 0.408, 0.987, 3.558, 0.295]),
    ),
    (
        BodyJoint::Ankle,
        Direction::Flexion,
        curve([0.033, 1.510, -0.187, 0.699, 1.940, 0.828]),
    ),
];

const fn curve(c: [f64; 6]) -> Curve {
    Curve {
        c1: c[0],
        c2: c[1],
        c3: c[2],
        c4: c[3],
        c5: c[4],
        c6: c[5],
    }
}

impl Curve {
    /// The young men's curve of a joint and direction (Table 3, mean).
    pub fn young_men(joint: BodyJoint, direction: Direction) -> Curve {
        let row = match joint {
            BodyJoint::Hip => 0,
            BodyJoint::Knee => 2,
            BodyJoint::Ankle => 4,
        } + match direction {
            Direction::Extension => 0,
            Direction::Flexion => 1,
        };
        YOUNG_MEN[row].2
    }

    /// The angle factor `cos(C2 (phi - C3))` as published (no extrapolation rule).
    pub fn published_angle_factor(&self, phi_rad: f64) -> f64 {
        (self.c2 * (phi_rad - self.c3)).cos()
    }

    /// The speed factor `f(w)`; `w` positive when the muscle shortens, rad/s. Zero past the
    /// speed at which the muscle can no longer shorten.
    pub fn speed_factor(&self, w_rad_s: f64) -> f64 {
        let (c4, c5) = (self.c4, self.c5);
        let rational = (2.0 * c4 * c5 + w_rad_s * (c5 - 3.0 * c4))
            / (2.0 * c4 * c5 + w_rad_s * (2.0 * c5 - 4.0 * c4));
        // The continued formula's pole on the lengthening side, if it has one.
        let slope = 2.0 * c5 - 4.0 * c4;
        let past_pole = slope > 0.0 && w_rad_s <= -2.0 * c4 * c5 / slope;
        let f = if w_rad_s >= 0.0 {
            rational
        } else if past_pole || rational <= 0.0 {
            // At and past the pole of the continued formula: the plateau.
            ECCENTRIC_CAP
        } else {
            (rational * (1.0 - self.c6 * w_rad_s)).min(ECCENTRIC_CAP)
        };
        if f.is_finite() { f.max(0.0) } else { 0.0 }
    }
}

/// The person's size and how strong they are against the published mean.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Subject {
    /// Body mass, kg (without the payload).
    pub mass_kg: f64,
    /// Height, m.
    pub height_m: f64,
    /// Factor on every curve (1: the published mean; 0.7 and 1.3 for the sensitivity rows).
    pub strength_scale: f64,
}

impl Default for Subject {
    fn default() -> Self {
        Subject {
            mass_kg: 75.0,
            height_m: 1.75,
            strength_scale: 1.0,
        }
    }
}

/// One joint's strength in both directions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointStrength {
    /// Which joint.
    pub joint: BodyJoint,
    /// Its extension curve.
    pub extension: Curve,
    /// Its flexion curve.
    pub flexion: Curve,
    /// Body weight times height times the scale, N m.
    pub scale_nm: f64,
}

/// The strength at one instant, in the URDF coordinate's sense: the wearer's active torque on
/// the joint must stay within `[min_nm, max_nm]` (`min_nm <= 0 <= max_nm`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    /// The most negative torque it can make, N m.
    pub min_nm: f64,
    /// The most positive torque it can make, N m.
    pub max_nm: f64,
}

impl Limits {
    /// The limit in the sense of `torque_nm` (its magnitude, N m).
    pub fn toward(&self, torque_nm: f64) -> f64 {
        if torque_nm >= 0.0 {
            self.max_nm
        } else {
            -self.min_nm
        }
    }
}

impl JointStrength {
    /// The published young men's curves of `joint` for `subject`.
    pub fn of(joint: BodyJoint, subject: &Subject) -> JointStrength {
        JointStrength {
            joint,
            extension: Curve::young_men(joint, Direction::Extension),
            flexion: Curve::young_men(joint, Direction::Flexion),
            scale_nm: subject.mass_kg
                * NORMALISATION_G_M_S2
                * subject.height_m
                * subject.strength_scale,
        }
    }

    /// The largest torque in `direction` at the paper's angle `phi` and shortening speed `w`,
    /// N m (>= 0), with the extrapolation rule of the module docs.
    pub fn max_torque_nm(&self, direction: Direction, phi_rad: f64, w_rad_s: f64) -> f64 {
        let c = match direction {
            Direction::Extension => &self.extension,
            Direction::Flexion => &self.flexion,
        };
        let [lo, hi] = self.joint.trusted_range_rad();
        let angle = c
            .published_angle_factor(phi_rad.clamp(lo, hi))
            .max(ANGLE_FACTOR_FLOOR);
        (self.scale_nm * c.c1 * angle * c.speed_factor(w_rad_s)).max(0.0)
    }

    /// The limits on the active torque at URDF coordinate `q` and rate `qdot`.
    pub fn limits(&self, q_rad: f64, qdot_rad_s: f64) -> Limits {
        let phi = self.joint.paper_sign() * q_rad;
        let ext = self.joint.extension_sign();
        // Extension shortens the extensors when the joint extends: speed = ext * qdot.
        let extension = self.max_torque_nm(Direction::Extension, phi, ext * qdot_rad_s);
        let flexion = self.max_torque_nm(Direction::Flexion, phi, -ext * qdot_rad_s);
        if ext > 0.0 {
            Limits {
                min_nm: -flexion,
                max_nm: extension,
            }
        } else {
            Limits {
                min_nm: -extension,
                max_nm: flexion,
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn speed_factor_has_its_published_landmarks() {
        let c = Curve::young_men(BodyJoint::Knee, Direction::Extension);
        assert!((c.speed_factor(0.0) - 1.0).abs() < 1e-12);
        assert!((c.speed_factor(c.c4) - 0.75).abs() < 1e-12);
        assert!((c.speed_factor(c.c5) - 0.5).abs() < 1e-12);
        // Lengthening: stronger than isometric, up to the cap, and never less as it speeds up,
        // on every curve (the ankle's continued formula has its pole at -2.2 rad/s).
        assert!(c.speed_factor(-1.0) > 1.0);
        for (_, _, c) in YOUNG_MEN {
            let mut last = 1.0;
            for k in 1..400 {
                let f = c.speed_factor(-0.1 * k as f64);
                assert!(f >= last - 1e-12 && f <= ECCENTRIC_CAP, "{c:?} {k}: {f}");
                last = f;
            }
        }
    }

    #[test]
    fn the_documented_deep_squat_strengths_are_the_codes() {
        let s = Subject::default();
        let at = |j, deg: f64| {
            JointStrength::of(j, &s).max_torque_nm(Direction::Extension, deg.to_radians(), 0.0)
        };
        assert!(
            (at(BodyJoint::Knee, 140.0) - 115.2).abs() < 0.1,
            "{}",
            at(BodyJoint::Knee, 140.0)
        );
        assert!(
            (at(BodyJoint::Hip, 150.0) - 169.7).abs() < 0.1,
            "{}",
            at(BodyJoint::Hip, 150.0)
        );
        assert!(
            (at(BodyJoint::Ankle, 30.0) - 120.7).abs() < 0.1,
            "{}",
            at(BodyJoint::Ankle, 30.0)
        );
    }

    #[test]
    fn knee_extension_peak_is_c1_times_weight_times_height() {
        let s = JointStrength::of(BodyJoint::Knee, &Subject::default());
        // 0.163 x 75 kg x 9.81 m/s^2 x 1.75 m, worked by hand: 209.87 N m.
        let peak = s.max_torque_nm(Direction::Extension, 1.133, 0.0);
        assert!((peak - 209.87).abs() < 0.01, "{peak}");
    }

    #[test]
    fn urdf_signs_put_knee_extension_on_positive_q() {
        let s = JointStrength::of(BodyJoint::Knee, &Subject::default());
        // Knee at 65 deg of flexion: q = -65 deg.
        let l = s.limits(-(65f64.to_radians()), 0.0);
        assert!(l.max_nm > 200.0 && l.min_nm < 0.0 && -l.min_nm < l.max_nm);
        let hip = JointStrength::of(BodyJoint::Hip, &Subject::default());
        let l = hip.limits(53f64.to_radians(), 0.0);
        // Hip extension (negative q torque) is the stronger direction at 53 deg of flexion.
        assert!(-l.min_nm > l.max_nm);
    }

    #[test]
    fn deep_flexion_holds_the_edge_value() {
        let s = JointStrength::of(BodyJoint::Knee, &Subject::default());
        let at_edge = s.max_torque_nm(Direction::Extension, 110f64.to_radians(), 0.0);
        let deep = s.max_torque_nm(Direction::Extension, 140f64.to_radians(), 0.0);
        assert_eq!(at_edge, deep);
        // As published the curve would be negative there.
        let c = Curve::young_men(BodyJoint::Knee, Direction::Extension);
        assert!(c.published_angle_factor(140f64.to_radians()) < 0.0);
    }
}
