//! The leg as a Rapier multibody.

use std::path::Path;

use rapier3d::math::{Pose, Rotation, Vector};
use rapier3d::prelude::*;

use crate::LegError;
use crate::description::{JointKind, LegDescription, rotation_matrix};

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
    pub payload_kg: Option<f64>,
    /// Factor on the mass and inertia of every moving link except the payload (body-mass scale).
    pub body_mass_scale: f64,
    /// Instead of the scale: every moving link except the payload gets this fraction of the
    /// payload's mass (inertia scaled alike). The paper's closed-form loads assume massless
    /// segments; 1e-3 comes close without a singular mass matrix.
    pub segment_mass_fraction_of_payload: Option<f64>,
    /// Joint angles to start from, rad (Rapier's multibody joints start at zero otherwise).
    pub initial_q: Vec<(String, f64)>,
    /// Physics time step.
    pub dt_s: f64,
    /// Gravity, pointing down -z.
    pub gravity_m_s2: f64,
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
            body_mass_scale: 1.0,
            segment_mass_fraction_of_payload: None,
            initial_q: Vec::new(),
            dt_s: 1e-3,
            gravity_m_s2: 9.81,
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
    time_s: f64,
    steps: u64,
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
fn rotation_from_rpy(rpy: [f64; 3]) -> Rotation {
    let m = rotation_matrix(rpy);
    let cols = [0, 1, 2].map(|c| Vector::new(m[0][c] as f32, m[1][c] as f32, m[2][c] as f32));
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

    /// Builds the leg from a checked description.
    pub fn new(mut description: LegDescription, config: &LegConfig) -> Result<Leg, LegError> {
        if !(config.dt_s.is_finite() && config.dt_s > 0.0) {
            return Err(LegError::Config(format!(
                "dt_s must be positive, got {}",
                config.dt_s
            )));
        }
        if !(config.body_mass_scale.is_finite() && config.body_mass_scale > 0.0) {
            return Err(LegError::Config(format!(
                "body_mass_scale must be positive, got {}",
                config.body_mass_scale
            )));
        }
        if !config.gravity_m_s2.is_finite() {
            return Err(LegError::Config("gravity must be finite".into()));
        }
        let known_links = description
            .links
            .iter()
            .map(|l| l.name.clone())
            .collect::<Vec<_>>()
            .join(", ");
        let Some(payload_index) = description
            .links
            .iter()
            .position(|l| l.name == config.payload_link)
        else {
            return Err(LegError::UnknownName {
                kind: "link",
                name: config.payload_link.clone(),
                known: known_links,
            });
        };
        if let Some(w) = config.payload_kg {
            if !(w.is_finite() && w > 0.0) {
                return Err(LegError::Config(format!(
                    "payload mass must be positive, got {w} kg"
                )));
            }
            let link = &mut description.links[payload_index];
            let scale = w / link.mass_kg;
            link.mass_kg = w;
            link.inertia.iter_mut().flatten().for_each(|v| *v *= scale);
        }
        let payload_kg = description.links[payload_index].mass_kg;
        for (k, link) in description.links.iter_mut().enumerate() {
            if k == 0 || k == payload_index {
                continue;
            }
            let scale = match config.segment_mass_fraction_of_payload {
                Some(f) if f.is_finite() && f > 0.0 => f * payload_kg / link.mass_kg,
                Some(f) => {
                    return Err(LegError::Config(format!(
                        "segment mass fraction must be positive, got {f}"
                    )));
                }
                None => config.body_mass_scale,
            };
            link.mass_kg *= scale;
            link.inertia.iter_mut().flatten().for_each(|v| *v *= scale);
        }

        let mut world = PhysicsWorld::new();
        world.gravity = Vector::new(0.0, 0.0, -(config.gravity_m_s2 as f32));
        world.integration_parameters.dt = config.dt_s as f32;
        world.integration_parameters.num_solver_iterations = 1;

        // Bodies at their zero-angle poses, each link frame composed from its parent's.
        let mut poses: Vec<Pose> = Vec::with_capacity(description.links.len());
        let mut links = Vec::with_capacity(description.links.len());
        for (k, link) in description.links.iter().enumerate() {
            let pose = if k == 0 {
                Pose::IDENTITY
            } else {
                let j = description
                    .joints
                    .iter()
                    .find(|j| j.child == link.name)
                    .ok_or_else(|| {
                        LegError::Config(format!("link '{}' has no parent joint", link.name))
                    })?;
                let parent = description
                    .links
                    .iter()
                    .position(|l| l.name == j.parent)
                    .unwrap_or(0);
                poses[parent] * Pose::from_parts(v3(j.xyz), rotation_from_rpy(j.rpy))
            };
            poses.push(pose);
            let i = link.inertia;
            let inertia = rapier3d::math::Matrix::from_cols(v3(i[0]), v3(i[1]), v3(i[2]));
            let mprops =
                MassProperties::with_inertia_matrix(v3(link.com_m), link.mass_kg as f32, inertia);
            let builder = if k == 0 {
                RigidBodyBuilder::fixed()
            } else {
                RigidBodyBuilder::dynamic()
            };
            let body = world.bodies.insert(
                builder
                    .pose(pose)
                    .can_sleep(false)
                    .additional_mass_properties(mprops),
            );
            links.push(LinkInfo {
                name: link.name.clone(),
                body,
                mass_kg: link.mass_kg,
                inertia: link.inertia,
            });
        }

        // Joints: frame 1 in the parent at the joint origin, frame 2 at the child's origin, both
        // turned so that their x axis is the joint axis (Rapier's revolute dof is about x).
        let mut handles = Vec::with_capacity(description.joints.len());
        for j in &description.joints {
            let parent = description
                .links
                .iter()
                .position(|l| l.name == j.parent)
                .unwrap_or(0);
            let child = description
                .links
                .iter()
                .position(|l| l.name == j.child)
                .unwrap_or(0);
            let to_axis = Rotation::from_rotation_arc(Vector::X, v3(j.axis).normalize());
            let frame1 = Pose::from_parts(v3(j.xyz), rotation_from_rpy(j.rpy) * to_axis);
            let frame2 = Pose::from_rotation(to_axis);
            let locked = match j.kind {
                JointKind::Fixed => JointAxesMask::LOCKED_FIXED_AXES,
                JointKind::Revolute | JointKind::Continuous => JointAxesMask::LOCKED_REVOLUTE_AXES,
            };
            let mut builder = GenericJointBuilder::new(locked)
                .local_frame1(frame1)
                .local_frame2(frame2);
            if let (true, Some([lo, hi])) = (config.limits, j.limits) {
                builder = builder.limits(JointAxis::AngX, [lo as f32, hi as f32]);
            }
            let handle = world
                .multibody_joints
                .insert(links[parent].body, links[child].body, builder.build(), true)
                .ok_or_else(|| {
                    LegError::Config(format!("Rapier refused joint '{}' (a loop?)", j.name))
                })?;
            handles.push((handle, parent, child));
        }
        let Some(&(first, _, _)) = handles.first() else {
            return Err(LegError::Urdf {
                source_name: description.name.clone(),
                message: "no joints".into(),
            });
        };
        // Let the multibody see that its root is fixed (this drops the root's free dofs and
        // renumbers the others) before reading each joint's dof index.
        if let Some((mb, _)) = world.multibody_joints.get_mut(first) {
            mb.forward_kinematics(&world.bodies, true);
        }
        let mut joints = Vec::new();
        for (j, &(handle, parent, child)) in description.joints.iter().zip(&handles) {
            let Some((multibody, link_id)) = world.multibody_joints.get(handle) else {
                return Err(LegError::Config(format!(
                    "joint '{}' is not in the multibody",
                    j.name
                )));
            };
            if j.kind == JointKind::Fixed {
                continue;
            }
            let dof = multibody.link(link_id).map_or(0, |l| l.assembly_id());
            joints.push(JointInfo {
                name: j.name.clone(),
                link_id,
                dof,
                parent,
                child,
                axis_child: j.axis,
                limits: if config.limits { j.limits } else { None },
                effort_nm: j.effort_nm,
                spring: (0.0, 0.0),
                damping: if config.joint_dynamics {
                    j.damping
                } else {
                    0.0
                },
            });
        }
        let mut leg = Leg {
            world,
            description,
            links,
            joints,
            multibody: first,
            gravity_m_s2: config.gravity_m_s2,
            time_s: 0.0,
            steps: 0,
        };
        // Rapier gives every multibody dof a default damping of 0.1 N m s/rad; replace it with
        // the URDF's value (or none), so no damping is hidden.
        {
            let specs: Vec<(usize, f64, f64)> = leg
                .joints
                .iter()
                .filter_map(|ji| {
                    leg.description
                        .joint(&ji.name)
                        .map(|s| (ji.dof, s.damping, s.friction))
                })
                .map(|(dof, d, f)| {
                    if config.joint_dynamics {
                        (dof, d, f)
                    } else {
                        (dof, 0.0, 0.0)
                    }
                })
                .collect();
            if let Some(mb) = leg.multibody_mut() {
                for (dof, damping, friction) in specs {
                    mb.damping_mut()[dof] = damping as f32;
                    mb.frictions_mut()[dof] = friction as f32;
                }
            }
        }
        let mut initial = Vec::with_capacity(config.initial_q.len());
        for (name, q) in &config.initial_q {
            initial.push((leg.joint(name)?, *q));
        }
        leg.set_posture(&initial)?;
        Ok(leg)
    }

    fn multibody(&self) -> Option<&Multibody> {
        self.world
            .multibody_joints
            .get(self.multibody)
            .map(|(mb, _)| mb)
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
        let j = &self.joints[joint.0];
        self.multibody()
            .and_then(|mb| mb.link(j.link_id))
            .map_or(0.0, |l| f64::from(l.joint.coords()[3]))
    }

    /// Joint velocity, rad/s.
    pub fn qdot(&self, joint: JointId) -> f64 {
        let j = &self.joints[joint.0];
        self.multibody()
            .map_or(0.0, |mb| f64::from(mb.generalized_velocity()[j.dof]))
    }

    /// Simulated time since the leg was built.
    pub fn time_s(&self) -> f64 {
        self.time_s
    }

    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// The physics time step.
    pub fn dt_s(&self) -> f64 {
        f64::from(self.world.integration_parameters.dt)
    }

    /// Gravity magnitude.
    pub fn gravity_m_s2(&self) -> f64 {
        self.gravity_m_s2
    }

    /// Puts the given joints at these angles (the others keep theirs) and stops every joint.
    pub fn set_posture(&mut self, targets: &[(JointId, f64)]) -> Result<(), LegError> {
        for (id, q) in targets {
            if !q.is_finite() {
                return Err(LegError::Config(format!(
                    "joint '{}': angle {q} is not finite",
                    self.joints[id.0].name
                )));
            }
        }
        let current: Vec<f64> = targets.iter().map(|(id, _)| self.q(*id)).collect();
        let dofs: Vec<usize> = targets
            .iter()
            .map(|(id, _)| self.joints[id.0].dof)
            .collect();
        let bodies = &mut self.world.bodies;
        let Some((mb, _)) = self.world.multibody_joints.get_mut(self.multibody) else {
            return Err(LegError::Config("the multibody is missing".into()));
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
        self.time_s += self.dt_s();
        self.steps += 1;
    }

    /// What a plugin on this joint sees now.
    pub fn joint_state(&self, joint: JointId) -> crate::JointState {
        crate::JointState {
            q_rad: self.q(joint),
            qdot_rad_s: self.qdot(joint),
            time_s: self.time_s,
            dt_s: self.dt_s(),
        }
    }

    /// One step driven by torque plugins (each asked once, with its joint's state at the start
    /// of the step) plus fixed torques. Returns the plugin torques applied, in order.
    pub fn step_with_plugins(
        &mut self,
        plugins: &mut [(JointId, &mut dyn crate::JointTorque)],
        extra: &[(JointId, f64)],
    ) -> Vec<f64> {
        let mut torques: Vec<(JointId, f64)> = Vec::with_capacity(plugins.len() + extra.len());
        let mut applied = Vec::with_capacity(plugins.len());
        for (joint, plugin) in plugins.iter_mut() {
            let tau = plugin.torque(&self.joint_state(*joint));
            applied.push(tau);
            torques.push((*joint, tau));
        }
        torques.extend_from_slice(extra);
        self.step(&torques);
        applied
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

    /// World pose of a link frame: position (m) and rotation matrix (columns are the link's axes).
    pub fn link_pose(&self, link: LinkId) -> ([f64; 3], [[f64; 3]; 3]) {
        let Some(rb) = self.world.bodies.get(self.links[link.0].body) else {
            return (
                [0.0; 3],
                [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
            );
        };
        let m = rapier3d::math::Matrix::from_quat(*rb.rotation());
        let c = [a3(m.x_axis), a3(m.y_axis), a3(m.z_axis)];
        (
            a3(rb.translation()),
            [
                [c[0][0], c[1][0], c[2][0]],
                [c[0][1], c[1][1], c[2][1]],
                [c[0][2], c[1][2], c[2][2]],
            ],
        )
    }

    /// World position of a point given in a link's frame.
    pub fn point_world(&self, link: LinkId, local: [f64; 3]) -> [f64; 3] {
        let (p, r) = self.link_pose(link);
        [0, 1, 2].map(|a| p[a] + (0..3).map(|b| r[a][b] * local[b]).sum::<f64>())
    }

    /// World position of a link's centre of mass.
    pub fn link_com(&self, link: LinkId) -> [f64; 3] {
        self.point_world(link, self.description.links[link.0].com_m)
    }

    /// Mass of a link.
    pub fn link_mass_kg(&self, link: LinkId) -> f64 {
        self.links[link.0].mass_kg
    }

    /// The torque gravity exerts about a joint's axis (N m, in the joint coordinate's sense)
    /// from every link beyond it, at the current posture. A servo that adds its negative holds
    /// the posture against gravity when nothing moves (quasi-static gravity compensation).
    pub fn gravity_torque_nm(&self, joint: JointId) -> f64 {
        let j = &self.joints[joint.0];
        let (origin, r) = self.link_pose(LinkId(j.child));
        let axis = [0, 1, 2].map(|a| (0..3).map(|b| r[a][b] * j.axis_child[b]).sum::<f64>());
        let g = self.gravity_m_s2;
        let mut tau = 0.0;
        for k in 1..self.links.len() {
            // Is link k at or beyond the joint's child? Walk up its parents.
            let mut at = k;
            let beyond = loop {
                if at == j.child {
                    break true;
                }
                match self.joints.iter().find(|p| p.child == at) {
                    Some(p) => at = p.parent,
                    None => break false,
                }
            };
            if !beyond {
                continue;
            }
            let c = self.link_com(LinkId(k));
            let d = [c[0] - origin[0], c[1] - origin[1], c[2] - origin[2]];
            let f = [0.0, 0.0, -self.links[k].mass_kg * g];
            let moment = [
                d[1] * f[2] - d[2] * f[1],
                d[2] * f[0] - d[0] * f[2],
                d[0] * f[1] - d[1] * f[0],
            ];
            tau += (0..3).map(|a| moment[a] * axis[a]).sum::<f64>();
        }
        tau
    }

    /// Mass and centre of mass of every link but the root (what the foot carries).
    pub fn moving_com(&self) -> (f64, [f64; 3]) {
        let mut m = 0.0;
        let mut c = [0.0; 3];
        for k in 1..self.links.len() {
            let (mk, ck) = (self.links[k].mass_kg, self.link_com(LinkId(k)));
            m += mk;
            for a in 0..3 {
                c[a] += mk * ck[a];
            }
        }
        (m, c.map(|v| v / m))
    }

    /// Kinetic plus gravitational potential energy of the moving links (zero height at the
    /// ground), J.
    pub fn mechanical_energy_j(&self) -> f64 {
        let mut energy = 0.0;
        for (k, link) in self.links.iter().enumerate().skip(1) {
            let Some(rb) = self.world.bodies.get(link.body) else {
                continue;
            };
            let v = a3(rb.linvel());
            let w = a3(rb.angvel());
            let (_, r) = self.link_pose(LinkId(k));
            // I_world = R I R^T
            let mut iw = [0.0; 3];
            for a in 0..3 {
                for b in 0..3 {
                    let iab: f64 = (0..3)
                        .map(|p| {
                            (0..3)
                                .map(|q| r[a][p] * link.inertia[p][q] * r[b][q])
                                .sum::<f64>()
                        })
                        .sum();
                    iw[a] += iab * w[b];
                }
            }
            let kinetic = 0.5 * link.mass_kg * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
                + 0.5 * (0..3).map(|a| w[a] * iw[a]).sum::<f64>();
            energy += kinetic + link.mass_kg * self.gravity_m_s2 * self.link_com(LinkId(k))[2];
        }
        energy
    }
}
