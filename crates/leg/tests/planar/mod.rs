//! An independent inverse dynamics of a planar chain, from the parsed URDF alone.
//!
//! The test-side answer against which the Rapier multibody is checked: it reads only the
//! [`LegDescription`] (masses, centres of mass, the inertia about y, joint origins) and computes
//! everything in `f64` by hand, with no Rapier and no [`softleg_leg::Leg`]. It applies to a chain
//! from the root link (fixed to the ground, its frame the world frame) through revolute joints
//! that all turn about +y with zero `rpy`, so that every link moves in the x-z plane.
//!
//! Conventions (the URDF's): x forward, z up, gravity along -z. A rotation about +y by `q` maps
//! a child vector `(x, z)` to the parent's `(x cos q + z sin q, -x sin q + z cos q)`: a positive
//! angle tips the child's +z axis towards +x. A torque is positive about +y, the sense in which
//! it increases the joint coordinate; for a lever arm `r` and a force `f` in the plane its value
//! is `(r × f)_y = r_z f_x - r_x f_z`.
//!
//! Two formulations are kept apart so that each can check the other:
//! * [`PlanarChain::inverse_dynamics`]: the recursive Newton-Euler algorithm (a forward pass of
//!   link accelerations with gravity as an upward base acceleration, a backward pass of forces
//!   and moments about each joint);
//! * [`PlanarChain::mass_matrix`], [`PlanarChain::gravity_torques`] and
//!   [`PlanarChain::kinetic_energy`]: the Lagrangian pieces, from the links' centre-of-mass
//!   Jacobians and the potential energy.
//!
//! Shared by test crates (`#[path = "../../leg/tests/planar/mod.rs"] mod planar;`), so it uses
//! only the description types, `nalgebra` and `std`.

// Each test crate that includes this module uses a part of it.
#![allow(dead_code)]

use nalgebra::{DMatrix, DVector};
use softleg_leg::LegDescription;
use softleg_leg::description::JointKind;

/// How far an axis or an angle may be from +y and zero and still count as them.
const AXIS_TOLERANCE: f64 = 1e-12;

/// One moving link of the chain with the joint above it, in the plane.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanarLink {
    /// The joint's name.
    pub joint: String,
    /// The link's name.
    pub link: String,
    /// Mass, kg.
    pub mass_kg: f64,
    /// Centre of mass (x, z) in the link frame, m.
    pub com_xz_m: [f64; 2],
    /// Moment of inertia about the y axis through the centre of mass, kg m².
    pub iyy_kg_m2: f64,
    /// The joint's origin (x, z) in the parent link's frame, m.
    pub origin_xz_m: [f64; 2],
}

/// The chain of moving links, from the one next to the root to the tip.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanarChain {
    /// The links in joint order.
    pub links: Vec<PlanarLink>,
}

/// A child-frame vector `(x, z)` in a frame turned by `angle` about +y.
fn turn(angle: f64, v: [f64; 2]) -> [f64; 2] {
    let (s, c) = angle.sin_cos();
    [v[0] * c + v[1] * s, -v[0] * s + v[1] * c]
}

/// `(ω ŷ) × d` for `d` in the plane.
fn spin(omega: f64, d: [f64; 2]) -> [f64; 2] {
    [omega * d[1], -omega * d[0]]
}

/// `(r × f)_y` for `r` and `f` in the plane.
fn moment(r: [f64; 2], f: [f64; 2]) -> f64 {
    r[1] * f[0] - r[0] * f[1]
}

fn add(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] + b[0], a[1] + b[1]]
}
fn sub(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] - b[0], a[1] - b[1]]
}
fn scale(k: f64, a: [f64; 2]) -> [f64; 2] {
    [k * a[0], k * a[1]]
}

/// Where the links are at a posture, in the world (root) frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinkPose {
    /// Absolute angle of the link frame about +y (sum of the joint angles up to it), rad.
    pub angle_rad: f64,
    /// The joint's origin (the link frame's origin), m.
    pub origin_m: [f64; 2],
    /// The link's centre of mass, m.
    pub com_m: [f64; 2],
}

/// Refuses a joint that does not turn about +y in the plane.
fn check_planar_joint(j: &softleg_leg::description::JointSpec) -> Result<(), String> {
    if !matches!(j.kind, JointKind::Revolute | JointKind::Continuous) {
        return Err(format!(
            "joint '{}' is {:?}, not revolute or continuous",
            j.name, j.kind
        ));
    }
    let [ax, ay, az] = j.axis;
    if ax.abs() > AXIS_TOLERANCE || az.abs() > AXIS_TOLERANCE || (ay - 1.0).abs() > AXIS_TOLERANCE {
        return Err(format!("joint '{}': axis {:?} is not +y", j.name, j.axis));
    }
    if j.rpy.iter().any(|a| a.abs() > AXIS_TOLERANCE) {
        return Err(format!("joint '{}': rpy {:?} is not zero", j.name, j.rpy));
    }
    Ok(())
}

impl PlanarChain {
    /// The chain of a description: the root link, then each joint in order, each joint's parent
    /// the previous joint's child. Refuses a tree that is not a chain and a joint that is not a
    /// rotation about +y with zero `rpy`.
    pub fn new(description: &LegDescription) -> Result<PlanarChain, String> {
        let root = description
            .links
            .first()
            .ok_or_else(|| "the description has no links".to_string())?;
        if description.joints.len() + 1 != description.links.len() {
            return Err(format!(
                "{} links and {} joints: not a chain",
                description.links.len(),
                description.joints.len()
            ));
        }
        let mut parent = root.name.as_str();
        let mut links = Vec::with_capacity(description.joints.len());
        for j in &description.joints {
            if j.parent != parent {
                return Err(format!(
                    "joint '{}' hangs from '{}', not from the chain's tip '{parent}': not a chain",
                    j.name, j.parent
                ));
            }
            check_planar_joint(j)?;
            let link = description
                .link(&j.child)
                .ok_or_else(|| format!("joint '{}': no link '{}'", j.name, j.child))?;
            links.push(PlanarLink {
                joint: j.name.clone(),
                link: link.name.clone(),
                mass_kg: link.mass_kg,
                com_xz_m: [link.com_m[0], link.com_m[2]],
                iyy_kg_m2: link.inertia[1][1],
                origin_xz_m: [j.xyz[0], j.xyz[2]],
            });
            parent = j.child.as_str();
        }
        Ok(PlanarChain { links })
    }

    /// Number of joints.
    pub fn dofs(&self) -> usize {
        self.links.len()
    }

    /// The joints' names, in order.
    pub fn joint_names(&self) -> Vec<&str> {
        self.links.iter().map(|l| l.joint.as_str()).collect()
    }

    fn check_len(&self, what: &str, v: &[f64]) {
        assert_eq!(
            v.len(),
            self.dofs(),
            "{what} has {} entries; the chain has {} joints",
            v.len(),
            self.dofs()
        );
    }

    /// Every link's pose at the joint angles `q`.
    ///
    /// # Panics
    /// If `q` does not have one entry per joint.
    pub fn poses(&self, q: &[f64]) -> Vec<LinkPose> {
        self.check_len("q", q);
        let (mut angle, mut origin) = (0.0, [0.0, 0.0]);
        self.links
            .iter()
            .zip(q)
            .map(|(l, qi)| {
                origin = add(origin, turn(angle, l.origin_xz_m));
                angle += qi;
                LinkPose {
                    angle_rad: angle,
                    origin_m: origin,
                    com_m: add(origin, turn(angle, l.com_xz_m)),
                }
            })
            .collect()
    }

    /// The joint torques (N m, each in its coordinate's positive sense) that give the joint
    /// accelerations `qdd` at the state `(q, qd)` under gravity `gravity_m_s2` along -z: the
    /// inertial, Coriolis and centrifugal, and gravity terms, by recursive Newton-Euler.
    ///
    /// # Panics
    /// If a slice does not have one entry per joint.
    pub fn inverse_dynamics(
        &self,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        gravity_m_s2: f64,
    ) -> Vec<f64> {
        self.check_len("qd", qd);
        self.check_len("qdd", qdd);
        let poses = self.poses(q);
        // Forward: each link's angular rate and acceleration, and its centre of mass's
        // acceleration; gravity enters as the root accelerating upwards at g.
        let (mut omega, mut alpha) = (0.0, 0.0);
        let mut origin_acc = [0.0, gravity_m_s2];
        let mut prev_origin = [0.0, 0.0];
        let mut kinematics = Vec::with_capacity(self.dofs());
        for (i, pose) in poses.iter().enumerate() {
            // The joint's origin is a point of the parent link.
            let d = sub(pose.origin_m, prev_origin);
            origin_acc = add(origin_acc, sub(spin(alpha, d), scale(omega * omega, d)));
            omega += qd[i];
            alpha += qdd[i];
            let c = sub(pose.com_m, pose.origin_m);
            let com_acc = add(origin_acc, sub(spin(alpha, c), scale(omega * omega, c)));
            kinematics.push((alpha, com_acc));
            prev_origin = pose.origin_m;
        }
        // Backward: the force the subtree beyond each joint needs and its moment about the
        // joint, which is the joint torque (the joint's reaction has no moment there).
        let mut tau = vec![0.0; self.dofs()];
        let (mut force_beyond, mut moment_beyond) = ([0.0, 0.0], 0.0);
        let mut next_origin = [0.0, 0.0];
        for i in (0..self.dofs()).rev() {
            let (l, pose, (alpha_i, com_acc)) = (&self.links[i], &poses[i], kinematics[i]);
            let f = scale(l.mass_kg, com_acc);
            let n = l.iyy_kg_m2 * alpha_i
                + moment(sub(pose.com_m, pose.origin_m), f)
                + moment(sub(next_origin, pose.origin_m), force_beyond)
                + moment_beyond;
            tau[i] = n;
            force_beyond = add(force_beyond, f);
            moment_beyond = n;
            next_origin = pose.origin_m;
        }
        tau
    }

    /// The Jacobian of link `k`'s centre of mass at these poses: column `j` is the velocity of
    /// the centre of mass per unit `qd_j` (zero beyond `k`).
    fn com_jacobian(poses: &[LinkPose], k: usize) -> Vec<[f64; 2]> {
        (0..poses.len())
            .map(|j| {
                if j <= k {
                    spin(1.0, sub(poses[k].com_m, poses[j].origin_m))
                } else {
                    [0.0, 0.0]
                }
            })
            .collect()
    }

    /// The joint-space mass matrix at `q`, `sum_k m_k Jv_kᵀ Jv_k + Iyy_k Jω_kᵀ Jω_k`, from the
    /// links' centre-of-mass Jacobians.
    ///
    /// # Panics
    /// If `q` does not have one entry per joint.
    pub fn mass_matrix(&self, q: &[f64]) -> DMatrix<f64> {
        let poses = self.poses(q);
        let n = self.dofs();
        let mut m = DMatrix::zeros(n, n);
        for (k, l) in self.links.iter().enumerate() {
            let jv = Self::com_jacobian(&poses, k);
            for a in 0..=k {
                for b in 0..=k {
                    m[(a, b)] +=
                        l.mass_kg * (jv[a][0] * jv[b][0] + jv[a][1] * jv[b][1]) + l.iyy_kg_m2;
                }
            }
        }
        m
    }

    /// The torques that hold the posture `q` at rest (the `G(q)` of `M qdd + C qd + G = tau`),
    /// the gradient of the potential energy: `G_j = -g sum_{k >= j} m_k (c_k - p_j)_x`. Gravity
    /// itself exerts their negatives.
    ///
    /// # Panics
    /// If `q` does not have one entry per joint.
    pub fn gravity_torques(&self, q: &[f64], gravity_m_s2: f64) -> Vec<f64> {
        let poses = self.poses(q);
        (0..self.dofs())
            .map(|j| {
                -gravity_m_s2
                    * (j..self.dofs())
                        .map(|k| self.links[k].mass_kg * (poses[k].com_m[0] - poses[j].origin_m[0]))
                        .sum::<f64>()
            })
            .collect()
    }

    /// The joint accelerations the torques `tau` give at `(q, qd)`: `M⁻¹ (tau - C qd - G)`, the
    /// bias `C qd + G` being the inverse dynamics at zero acceleration.
    ///
    /// # Panics
    /// If a slice does not have one entry per joint.
    pub fn forward_dynamics(
        &self,
        q: &[f64],
        qd: &[f64],
        tau: &[f64],
        gravity_m_s2: f64,
    ) -> Result<Vec<f64>, String> {
        self.check_len("tau", tau);
        let bias = self.inverse_dynamics(q, qd, &vec![0.0; self.dofs()], gravity_m_s2);
        let rhs = DVector::from_iterator(self.dofs(), tau.iter().zip(&bias).map(|(t, b)| t - b));
        let m = self.mass_matrix(q);
        let cholesky = m
            .cholesky()
            .ok_or_else(|| format!("the mass matrix at q = {q:?} is not positive definite"))?;
        Ok(cholesky.solve(&rhs).iter().copied().collect())
    }

    /// Kinetic energy at `(q, qd)`, J: each link's `m |v_c|² / 2 + Iyy ω² / 2`, with the
    /// velocities propagated link by link (not through the mass matrix).
    ///
    /// # Panics
    /// If a slice does not have one entry per joint.
    pub fn kinetic_energy(&self, q: &[f64], qd: &[f64]) -> f64 {
        self.check_len("qd", qd);
        let poses = self.poses(q);
        let (mut omega, mut origin_vel, mut prev_origin) = (0.0, [0.0, 0.0], [0.0, 0.0]);
        let mut energy = 0.0;
        for ((l, pose), qdi) in self.links.iter().zip(&poses).zip(qd) {
            origin_vel = add(origin_vel, spin(omega, sub(pose.origin_m, prev_origin)));
            omega += qdi;
            let v = add(origin_vel, spin(omega, sub(pose.com_m, pose.origin_m)));
            energy +=
                0.5 * l.mass_kg * (v[0] * v[0] + v[1] * v[1]) + 0.5 * l.iyy_kg_m2 * omega * omega;
            prev_origin = pose.origin_m;
        }
        energy
    }

    /// Gravitational potential energy at `q` (zero at the root frame's z = 0), J.
    ///
    /// # Panics
    /// If `q` does not have one entry per joint.
    pub fn potential_energy(&self, q: &[f64], gravity_m_s2: f64) -> f64 {
        self.links
            .iter()
            .zip(self.poses(q))
            .map(|(l, pose)| l.mass_kg * gravity_m_s2 * pose.com_m[1])
            .sum()
    }

    /// Kinetic plus potential energy, J.
    ///
    /// # Panics
    /// If a slice does not have one entry per joint.
    pub fn energy(&self, q: &[f64], qd: &[f64], gravity_m_s2: f64) -> f64 {
        self.kinetic_energy(q, qd) + self.potential_energy(q, gravity_m_s2)
    }
}
