//! The leg in 3D: an entity tree that mirrors the URDF, shapes, actuators, torques, the centre of
//! mass and the line of gravity.

use nalgebra::IsometryMatrix3;
use rerun::{RecordingStream, RecordingStreamResult};
use softleg_leg::description::Shape;
use softleg_leg::{Leg, LegDescription, LinkId};
use softleg_scenario::Frame;

/// The highest pressure of the colour scale, kPa (the confidence range's top).
const PRESSURE_SCALE_KPA: f64 = 72.0;
/// Length of a torque arrow per N m, m.
const ARROW_M_PER_NM: f64 = 0.004;

/// What is needed to draw the leg.
pub struct Leg3d {
    /// Entity path of each link (index = link index), `world/foot/tibia/...`.
    link_paths: Vec<String>,
    /// Parent link of each link (None for the root).
    parents: Vec<Option<usize>>,
    /// Visuals of each link: (entity path, the shape's frame in its link's, shape).
    visuals: Vec<(String, IsometryMatrix3<f64>, Shape)>,
    /// Actuated joints: (name, parent link, child link).
    /// Each actuator's name, its URDF joint and the links that joint joins, in the frames' order (`None`: not
    /// drawn).
    actuated: Vec<Option<(String, String, usize, usize)>>,
}

fn v32(v: [f64; 3]) -> [f32; 3] {
    v.map(|x| x as f32)
}

/// A pose as Rerun's transform (translation and column-major 3x3).
fn transform(pose: &IsometryMatrix3<f64>) -> rerun::Transform3D {
    let m = pose.rotation.matrix();
    rerun::Transform3D::from_translation_mat3x3(
        v32(pose.translation.vector.into()),
        [0, 1, 2].map(|c| [0, 1, 2].map(|r| m[(r, c)] as f32)),
    )
}

fn pressure_color(p_kpa: f64) -> [u8; 3] {
    let s = (p_kpa / PRESSURE_SCALE_KPA).clamp(0.0, 1.0);
    [(40.0 + 215.0 * s) as u8, 80, (255.0 - 215.0 * s) as u8]
}

impl Leg3d {
    /// The tree of a description; `actuated` names the actuators and `joints` the URDF joint
    /// each sits on (an actuator on a joint the description lacks is not drawn).
    pub fn new(description: &LegDescription, actuated: &[String], joints: &[String]) -> Leg3d {
        let index = |name: &str| description.links.iter().position(|l| l.name == name);
        let parents: Vec<Option<usize>> = description
            .links
            .iter()
            .map(|l| {
                description
                    .joints
                    .iter()
                    .find(|j| j.child == l.name)
                    .and_then(|j| index(&j.parent))
            })
            .collect();
        // Links come after their parents, so each path extends its parent's.
        let mut link_paths: Vec<String> = Vec::with_capacity(parents.len());
        for (k, link) in description.links.iter().enumerate() {
            let path = match parents[k].and_then(|p| link_paths.get(p)) {
                Some(parent) => format!("{parent}/{}", link.name),
                None => format!("world/{}", link.name),
            };
            link_paths.push(path);
        }
        let mut visuals = Vec::new();
        for (k, link) in description.links.iter().enumerate() {
            for (v, visual) in link.visuals.iter().enumerate() {
                visuals.push((
                    format!("{}/visual_{v}", link_paths[k]),
                    visual.link_from_visual(),
                    visual.shape.clone(),
                ));
            }
        }
        let actuated = actuated
            .iter()
            .zip(joints)
            .map(|(name, joint)| {
                let j = description.joints.iter().find(|j| &j.name == joint)?;
                Some((
                    name.clone(),
                    joint.clone(),
                    index(&j.parent)?,
                    index(&j.child)?,
                ))
            })
            .collect();
        Leg3d {
            link_paths,
            parents,
            visuals,
            actuated,
        }
    }

    /// What does not change: axes, the ground, the shapes in their links.
    pub fn log_static(&self, rec: &RecordingStream) -> RecordingStreamResult<()> {
        rec.log_static("world", &rerun::ViewCoordinates::RIGHT_HAND_Z_UP())?;
        rec.log_static(
            "world/ground",
            &rerun::Boxes3D::from_centers_and_half_sizes([[0.1, 0.0, -0.005]], [[0.6, 0.3, 0.005]])
                .with_colors([[200, 200, 200]]),
        )?;
        for (path, link_from_visual, shape) in &self.visuals {
            rec.log_static(path.as_str(), &transform(link_from_visual))?;
            let color = [170, 170, 190];
            match shape {
                Shape::Box { size } => rec.log_static(
                    path.as_str(),
                    &rerun::Boxes3D::from_half_sizes([v32(size.map(|s| s / 2.0))])
                        .with_colors([color]),
                )?,
                Shape::Cylinder { radius, length } => rec.log_static(
                    path.as_str(),
                    &rerun::Cylinders3D::from_lengths_and_radii([*length as f32], [*radius as f32])
                        .with_colors([color]),
                )?,
                Shape::Sphere { radius } => rec.log_static(
                    path.as_str(),
                    &rerun::Ellipsoids3D::from_radii([*radius as f32]).with_colors([color]),
                )?,
            }
        }
        Ok(())
    }

    /// The leg at one instant (the time is already set on the stream).
    pub fn log_frame(
        &self,
        rec: &RecordingStream,
        leg: &Leg,
        frame: &Frame,
    ) -> RecordingStreamResult<()> {
        // Each link relative to its parent: parent_from_link = parent_from_world * world_from_link.
        for (k, path) in self.link_paths.iter().enumerate() {
            let world_from_link = leg.world_from_link(LinkId(k));
            let parent_from_link = match self.parents[k] {
                Some(parent) => leg
                    .world_from_link(LinkId(parent))
                    .inv_mul(&world_from_link),
                None => world_from_link,
            };
            rec.log(path.as_str(), &transform(&parent_from_link))?;
        }
        let drawn = self.actuated.iter().enumerate();
        for (i, (name, joint, parent, child)) in drawn.filter_map(|(i, a)| Some((i, a.as_ref()?))) {
            let Some(state) = frame.actuators.get(i) else {
                continue;
            };
            let world_from_child = leg.world_from_link(LinkId(*child));
            let origin: [f64; 3] = world_from_child.translation.vector.into();
            let parent_origin = leg.world_from_link(LinkId(*parent)).translation.vector;
            // The airbag: from a point on the parent towards its own origin, through the joint,
            // to a point up the child (along its z axis, the segment's length in the URDF).
            let back: Vec<f64> = (0..3).map(|a| parent_origin[a] - origin[a]).collect();
            let len = back.iter().map(|x| x * x).sum::<f64>().sqrt().max(1e-9);
            let reach = len.min(0.12);
            let a = [0, 1, 2].map(|k| origin[k] + back[k] / len * reach);
            let up = world_from_child.rotation.matrix().column(2);
            let b = [0, 1, 2].map(|k| origin[k] + up[k] * 0.12);
            rec.log(
                format!("world/actuators/{name}"),
                &rerun::LineStrips3D::new([[v32(a), v32(origin), v32(b)]])
                    .with_radii([0.025])
                    .with_colors([pressure_color(state.pressure_kpa)]),
            )?;
            // The torque about the joint's axis as the URDF gives it, scaled.
            let Ok(id) = leg.joint(joint) else {
                continue;
            };
            let arrow = leg.joint_axis_world(id) * (state.torque_nm * ARROW_M_PER_NM);
            rec.log(
                format!("world/torques/{name}"),
                &rerun::Arrows3D::from_vectors([v32(arrow.into())])
                    .with_origins([v32(origin)])
                    .with_colors([[214, 39, 40]]),
            )?;
        }
        let (_, com) = leg.moving_com();
        rec.log(
            "world/com",
            &rerun::Points3D::new([v32(com)])
                .with_radii([0.02])
                .with_colors([[0, 0, 0]]),
        )?;
        rec.log(
            "world/gravity_line",
            &rerun::LineStrips3D::new([[v32(com), [com[0] as f32, com[1] as f32, 0.0]]])
                .with_radii([0.004])
                .with_colors([[90, 90, 90]]),
        )?;
        Ok(())
    }
}
