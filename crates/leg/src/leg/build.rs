//! Building the Rapier multibody from a checked description, in the order it must happen:
//! check the configuration, scale the masses, insert the bodies, insert the joints, then read
//! back each joint's dof and replace Rapier's default damping.

use rapier3d::math::{Pose, Rotation, Vector};
use rapier3d::prelude::*;

use super::{JointInfo, Leg, LinkInfo, rapier_pose, v3};
use crate::description::{JointKind, LegDescription};
use softleg_units::Positive;

use crate::{LegConfig, LegError};

impl Leg {
    /// Builds the leg from a checked description.
    pub fn new(mut description: LegDescription, config: &LegConfig) -> Result<Leg, LegError> {
        scale_masses(&mut description, config)?;
        let mut world = PhysicsWorld::new();
        world.gravity = Vector::new(0.0, 0.0, -(config.gravity_m_s2.get() as f32));
        world.integration_parameters.dt = config.dt_s.get() as f32;
        world.integration_parameters.num_solver_iterations = 1;
        // No colliders, so nothing for continuous collision detection to sweep: without its
        // pass the step is the same, bit for bit (the fixtures of `tests/outputs` hold it).
        world.integration_parameters.max_ccd_substeps = 0;
        let links = insert_bodies(&mut world, &description)?;
        let handles = insert_joints(&mut world, &description, &links, config)?;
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
        let joints = joint_infos(&world, &description, &handles, config)?;
        let mut leg = Leg {
            world,
            description,
            links,
            joints,
            multibody: first,
            gravity_m_s2: config.gravity_m_s2.get(),
            dt_s: config.dt_s.get(),
            time_s: 0.0,
            steps: 0,
            torque_buffer: Vec::new(),
            joint_states: Vec::new(),
        };
        leg.read_joint_states();
        leg.replace_default_damping(config);
        let mut initial = Vec::with_capacity(config.initial_q.len());
        for (name, q) in &config.initial_q {
            initial.push((leg.joint(name)?, *q));
        }
        leg.set_posture(&initial)?;
        Ok(leg)
    }

    /// Rapier gives every multibody dof a default damping of 0.1 N m s/rad; replace it with the
    /// URDF's value (or none), so no damping is hidden.
    fn replace_default_damping(&mut self, config: &LegConfig) {
        let specs: Vec<(usize, f64, f64)> = self
            .joints
            .iter()
            .filter_map(|ji| {
                self.description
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
        if let Some(mb) = self.multibody_mut() {
            for (dof, damping, friction) in specs {
                mb.damping_mut()[dof] = damping as f32;
                mb.frictions_mut()[dof] = friction as f32;
            }
        }
    }
}

/// The position of a link named by a joint (a description built in code may name one it lacks).
fn link_index(description: &LegDescription, name: &str) -> Result<usize, LegError> {
    description
        .links
        .iter()
        .position(|l| l.name == name)
        .ok_or_else(|| LegError::UnknownName {
            kind: "link",
            name: name.to_string(),
            known: description
                .links
                .iter()
                .map(|l| l.name.as_str())
                .collect::<Vec<_>>()
                .join(", "),
        })
}

/// Sets the payload's mass and scales every other moving link (mass and inertia alike).
fn scale_masses(description: &mut LegDescription, config: &LegConfig) -> Result<(), LegError> {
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
    if let Some(w) = config.payload_kg.map(Positive::get) {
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
            Some(f) => f.get() * payload_kg / link.mass_kg,
            None => config.body_mass_scale.get(),
        };
        link.mass_kg *= scale;
        link.inertia.iter_mut().flatten().for_each(|v| *v *= scale);
    }
    Ok(())
}

/// Bodies at their zero-angle poses, each link frame composed from its parent's.
fn insert_bodies(
    world: &mut PhysicsWorld,
    description: &LegDescription,
) -> Result<Vec<LinkInfo>, LegError> {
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
                .ok_or_else(|| LegError::NoParentJoint {
                    link: link.name.clone(),
                })?;
            let parent = link_index(description, &j.parent)?;
            poses[parent] * rapier_pose(&j.parent_from_child_at_zero())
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
    Ok(links)
}

/// Joints: frame 1 in the parent at the joint origin, frame 2 at the child's origin, both turned
/// so that their x axis is the joint axis (Rapier's revolute dof is about x). Returns each
/// joint's handle with its parent and child link indices.
fn insert_joints(
    world: &mut PhysicsWorld,
    description: &LegDescription,
    links: &[LinkInfo],
    config: &LegConfig,
) -> Result<Vec<(MultibodyJointHandle, usize, usize)>, LegError> {
    let mut handles = Vec::with_capacity(description.joints.len());
    for j in &description.joints {
        let (parent, child) = (
            link_index(description, &j.parent)?,
            link_index(description, &j.child)?,
        );
        let to_axis = Rotation::from_rotation_arc(Vector::X, v3(j.axis).normalize());
        let parent_from_child = rapier_pose(&j.parent_from_child_at_zero());
        let frame1 = Pose::from_parts(
            parent_from_child.translation,
            parent_from_child.rotation * to_axis,
        );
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
            .ok_or_else(|| LegError::JointRefused {
                joint: j.name.clone(),
            })?;
        handles.push((handle, parent, child));
    }
    Ok(handles)
}

/// The moving joints as the multibody numbers them.
fn joint_infos(
    world: &PhysicsWorld,
    description: &LegDescription,
    handles: &[(MultibodyJointHandle, usize, usize)],
    config: &LegConfig,
) -> Result<Vec<JointInfo>, LegError> {
    let mut joints = Vec::new();
    for (j, &(handle, parent, child)) in description.joints.iter().zip(handles) {
        let Some((multibody, link_id)) = world.multibody_joints.get(handle) else {
            return Err(LegError::NotInMultibody {
                joint: j.name.clone(),
            });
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
    Ok(joints)
}
