//! The leg as a Rapier multibody.

mod build;
mod mass;

use std::path::Path;

use nalgebra::{IsometryMatrix3, Rotation3};
use rapier3d::math::{Pose, Rotation, Vector};
use rapier3d::prelude::*;
use softleg_units::{Finite, Positive};

use crate::description::LegDescription;
use crate::{JointTorque, LegError};

/// Index of a joint of the leg (see [`Leg::joint`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct JointId(pub usize);

/// Index of a link of the leg (see [`Leg::link`]); 0 is the root.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct LinkId(pub usize);

/// How the leg is built from its description.
#[derive(Debug, Clone, PartialEq)]
pub struct LegConfig {
    /// The link that carries the payload.
    pub payload_link: String,
    /// Payload mass; `None` keeps the URDF's value.
    pub payload_kg: Option<Positive>,
    /// Factor on the mass and inertia of every moving link except the payload (body-mass scale).
    pub body_mass_scale: Positive,
    /// Instead of the scale: every moving link except the payload gets this fraction of the
    /// payload's mass (inertia scaled alike). The paper's closed-form loads assume massless
    /// segments; 1e-3 comes close without a singular mass matrix.
    pub segment_mass_fraction_of_payload: Option<Positive>,
    /// Joint angles to start from, rad (Rapier's multibody joints start at zero otherwise).
    pub initial_q: Vec<(String, f64)>,
    /// Physics time step.
    pub dt_s: Positive,
    /// Gravity, pointing down -z.
    pub gravity_m_s2: Finite,
    /// Enforce the URDF's joint limits as one-sided stops.
    pub limits: bool,
    /// Apply the URDF's `<dynamics>` damping and friction.
    pub joint_dynamics: bool,
}

impl Default for LegConfig {
    fn default() -> Self {
        LegConfig {
            payload_link: "payload".into(),
            payload_kg: None,
            body_mass_scale: Positive::constant(1.0),
            segment_mass_fraction_of_payload: None,
            initial_q: Vec::new(),
            dt_s: Positive::constant(1e-3),
            gravity_m_s2: Finite::constant(9.81),
            limits: true,
            joint_dynamics: true,
        }
    }
}

#[derive(Debug, Clone)]
struct LinkInfo {
    name: String,
    body: RigidBodyHandle,
    mass_kg: f64,
    inertia: [[f64; 3]; 3],
}

#[derive(Debug, Clone)]
struct JointInfo {
    name: String,
    link_id: usize,
    dof: usize,
    parent: usize,
    child: usize,
    axis_child: [f64; 3],
    limits: Option<[f64; 2]>,
    effort_nm: f64,
    /// The implicit spring (stiffness, rest) and damping Rapier integrates on this dof.
    spring: (f64, f64),
    damping: f64,
}

impl std::fmt::Debug for Leg {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Leg")
            .field("name", &self.description.name)
            .field("joints", &self.joint_names())
            .field("time_s", &self.time_s)
            .finish_non_exhaustive()
    }
}

/// The leg: a Rapier multibody with its root link fixed to the ground.
///
/// One `step` is one Rapier step with a single solver iteration: a torque that depends on the
/// state is then applied exactly once per step, and adds no energy across substeps.
pub struct Leg {
    world: PhysicsWorld,
    description: LegDescription,
    links: Vec<LinkInfo>,
    joints: Vec<JointInfo>,
    multibody: MultibodyJointHandle,
    gravity_m_s2: f64,
    /// The step as configured (Rapier keeps it as `f32`).
    dt_s: f64,
    time_s: f64,
    steps: u64,
    /// The torques of the step being taken (kept to spare an allocation per step).
    torque_buffer: Vec<(JointId, f64)>,
    /// Every joint's (q rad, qdot rad/s) as Rapier holds them, read once after each step or
    /// posture: a run asks for them dozens of times a step.
    joint_states: Vec<(f64, f64)>,
}

/// Position of `name` among `names`, or an error that lists the names there are.
fn find_by_name(kind: &'static str, names: Vec<&str>, name: &str) -> Result<usize, LegError> {
    names
        .iter()
        .position(|n| *n == name)
        .ok_or_else(|| LegError::UnknownName {
            kind,
            name: name.to_string(),
            known: names.join(", "),
        })
}

fn v3(a: [f64; 3]) -> Vector {
    Vector::new(a[0] as f32, a[1] as f32, a[2] as f32)
}
fn a3(v: Vector) -> [f64; 3] {
    [f64::from(v.x), f64::from(v.y), f64::from(v.z)]
}
/// A pose in Rapier's single precision: the rotation goes through its matrix, rounded to `f32`.
fn rapier_pose(pose: &IsometryMatrix3<f64>) -> Pose {
    Pose::from_parts(
        v3(pose.translation.vector.into()),
        rapier_rotation(&pose.rotation),
    )
}
fn rapier_rotation(rotation: &Rotation3<f64>) -> Rotation {
    let m = rotation.matrix();
    let cols = [0, 1, 2].map(|c| Vector::new(m[(0, c)] as f32, m[(1, c)] as f32, m[(2, c)] as f32));
    Rotation::from_mat3(&rapier3d::math::Matrix::from_cols(
        cols[0], cols[1], cols[2],
    ))
    .normalize()
}

impl Leg {
    /// Loads a URDF file and builds the leg.
    pub fn from_urdf_file(path: &Path, config: &LegConfig) -> Result<Leg, LegError> {
        let description = crate::read_urdf(path)?;
        Leg::new(description, config)
    }

    fn multibody_mut(&mut self) -> Option<&mut Multibody> {
        self.world
            .multibody_joints
            .get_mut(self.multibody)
            .map(|(mb, _)| mb)
    }

    /// The description the leg was built from (with the configured masses).
    pub fn description(&self) -> &LegDescription {
        &self.description
    }

    /// A joint by URDF name.
    pub fn joint(&self, name: &str) -> Result<JointId, LegError> {
        find_by_name("joint", self.joint_names(), name).map(JointId)
    }

    /// A link by URDF name.
    pub fn link(&self, name: &str) -> Result<LinkId, LegError> {
        find_by_name("link", self.link_names(), name).map(LinkId)
    }

    /// Names of the moving joints, in tree order.
    pub fn joint_names(&self) -> Vec<&str> {
        self.joints.iter().map(|j| j.name.as_str()).collect()
    }

    /// Names of the links, root first.
    pub fn link_names(&self) -> Vec<&str> {
        self.links.iter().map(|l| l.name.as_str()).collect()
    }

    /// The joint's position limits, if enforced.
    pub fn limits(&self, joint: JointId) -> Option<[f64; 2]> {
        self.joints[joint.0].limits
    }

    /// The joint's effort limit from the URDF (infinite if none).
    pub fn effort_limit_nm(&self, joint: JointId) -> f64 {
        self.joints[joint.0].effort_nm
    }

    /// Joint coordinate, rad.
    pub fn q(&self, joint: JointId) -> f64 {
        self.joint_states[joint.0].0
    }

    /// Joint velocity, rad/s.
    pub fn qdot(&self, joint: JointId) -> f64 {
        self.joint_states[joint.0].1
    }

    /// Reads every joint's coordinate and velocity from the multibody into `joint_states`;
    /// called wherever the multibody's state changes (its build, a posture, a step).
    fn read_joint_states(&mut self) {
        let multibody = self
            .world
            .multibody_joints
            .get(self.multibody)
            .map(|(mb, _)| mb);
        self.joint_states.resize(self.joints.len(), (0.0, 0.0));
        for (state, j) in self.joint_states.iter_mut().zip(&self.joints) {
            *state = multibody.map_or((0.0, 0.0), |mb| {
                let q = mb
                    .link(j.link_id)
                    .map_or(0.0, |l| f64::from(l.joint.coords()[3]));
                (q, f64::from(mb.generalized_velocity()[j.dof]))
            });
        }
    }

    /// Simulated time since the leg was built.
    pub fn time_s(&self) -> f64 {
        self.time_s
    }

    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// The physics time step as configured (Rapier integrates with it rounded to `f32`).
    pub fn dt_s(&self) -> f64 {
        self.dt_s
    }

    /// Gravity magnitude.
    pub fn gravity_m_s2(&self) -> f64 {
        self.gravity_m_s2
    }

    /// Puts the given joints at these angles (the others keep theirs) and stops every joint.
    pub fn set_posture(&mut self, targets: &[(JointId, f64)]) -> Result<(), LegError> {
        for (id, q) in targets {
            if !q.is_finite() {
                return Err(LegError::NonFiniteAngle {
                    joint: self.joints[id.0].name.clone(),
                    q_rad: *q,
                });
            }
        }
        let current: Vec<f64> = targets.iter().map(|(id, _)| self.q(*id)).collect();
        let dofs: Vec<usize> = targets
            .iter()
            .map(|(id, _)| self.joints[id.0].dof)
            .collect();
        let bodies = &mut self.world.bodies;
        let Some((mb, _)) = self.world.multibody_joints.get_mut(self.multibody) else {
            return Err(LegError::NoMultibody);
        };
        let mut displacement = vec![0.0f32; mb.ndofs()];
        for ((_, q), (q0, dof)) in targets.iter().zip(current.iter().zip(&dofs)) {
            displacement[*dof] += (q - q0) as f32;
        }
        mb.apply_displacements(&displacement);
        mb.generalized_velocity_mut().fill(0.0);
        mb.forward_kinematics(bodies, false);
        mb.update_rigid_bodies(bodies, true);
        for link in &self.links {
            if let Some(rb) = bodies.get_mut(link.body) {
                rb.set_linvel(Vector::ZERO, false);
                rb.set_angvel(Vector::ZERO, false);
            }
        }
        self.read_joint_states();
        Ok(())
    }

    /// One physics step with these joint torques (N m, positive increases the joint
    /// coordinate), each applied as an equal and opposite pair on the joint's parent and child
    /// about the joint axis. Torques from the previous step are cleared first.
    pub fn step(&mut self, torques: &[(JointId, f64)]) {
        for link in &self.links {
            if let Some(rb) = self.world.bodies.get_mut(link.body) {
                rb.reset_torques(false);
                rb.reset_forces(false);
            }
        }
        for &(id, tau) in torques {
            let j = &self.joints[id.0];
            let (child, parent) = (self.links[j.child].body, self.links[j.parent].body);
            let Some(rb) = self.world.bodies.get(child) else {
                continue;
            };
            let axis = *rb.rotation() * v3(j.axis_child);
            let torque = axis * tau as f32;
            if let Some(rb) = self.world.bodies.get_mut(child) {
                rb.add_torque(torque, false);
            }
            if let Some(rb) = self.world.bodies.get_mut(parent) {
                rb.add_torque(-torque, false);
            }
        }
        self.world.step();
        self.read_joint_states();
        self.time_s += self.dt_s();
        self.steps += 1;
    }

    /// What a plugin on this joint sees now, at simulated time `time_s` (the caller's clock).
    pub fn joint_state(&self, joint: JointId, time_s: f64) -> crate::JointState {
        crate::JointState {
            q_rad: self.q(joint),
            qdot_rad_s: self.qdot(joint),
            time_s,
            dt_s: self.dt_s,
        }
    }

    /// One step driven by torque plugins plus fixed torques: each plugin is asked once, with its
    /// joint's state at the start of the step and the caller's clock `time_s`; the plugins'
    /// torques are applied first, then `extra`. `applied` receives the plugins' torques, in
    /// order. This is the path every run takes (`softleg-scenario`'s physics step).
    pub fn step_with_plugins<'p>(
        &mut self,
        time_s: f64,
        plugins: impl IntoIterator<Item = (JointId, &'p mut dyn JointTorque)>,
        extra: &[(JointId, f64)],
        applied: &mut Vec<f64>,
    ) {
        let mut torques = std::mem::take(&mut self.torque_buffer);
        torques.clear();
        applied.clear();
        for (joint, plugin) in plugins {
            let tau = plugin.torque(&self.joint_state(joint, time_s));
            applied.push(tau);
            torques.push((joint, tau));
        }
        torques.extend_from_slice(extra);
        self.step(&torques);
        self.torque_buffer = torques;
    }

    /// Puts a spring on a joint, `tau = -stiffness (q - rest)`, that Rapier integrates
    /// implicitly with the multibody (stable on a light link at any stiffness, where the same
    /// spring applied as a torque would need a small step). Stiffness 0 removes it.
    pub fn set_joint_spring(&mut self, joint: JointId, stiffness_nm_per_rad: f64, rest_q_rad: f64) {
        let j = &mut self.joints[joint.0];
        j.spring = (stiffness_nm_per_rad, rest_q_rad);
        let link_id = j.link_id;
        if let Some(link) = self.multibody_mut().and_then(|mb| mb.link_mut(link_id)) {
            link.joint
                .set_spring(3, stiffness_nm_per_rad as f32, rest_q_rad as f32);
        }
    }

    /// Sets a joint's viscous damping (N m s/rad), integrated implicitly by Rapier. This
    /// replaces the URDF's `<dynamics>` damping on that joint.
    pub fn set_joint_damping(&mut self, joint: JointId, damping_nm_s_per_rad: f64) {
        let j = &mut self.joints[joint.0];
        j.damping = damping_nm_s_per_rad;
        let dof = j.dof;
        if let Some(mb) = self.multibody_mut() {
            mb.damping_mut()[dof] = damping_nm_s_per_rad as f32;
        }
    }

    /// The torque the joint's implicit spring and damping exert at the current state, N m.
    pub fn spring_damper_torque_nm(&self, joint: JointId) -> f64 {
        let j = &self.joints[joint.0];
        let (k, rest) = j.spring;
        -k * (self.q(joint) - rest) - j.damping * self.qdot(joint)
    }
}
