//! The leg in 3D: an entity tree that mirrors the URDF, shapes, actuators, torques, the centre of
//! mass and the line of gravity.

use rerun::{RecordingStream, RecordingStreamResult};
use softleg_leg::description::{Shape, rotation_matrix};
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
    /// Visuals of each link: (entity path, xyz, rpy, shape).
    visuals: Vec<(String, [f64; 3], [f64; 3], Shape)>,
    /// Actuated joints: (name, parent link, child link).
    actuated: Vec<(String, usize, usize)>,
}

fn v32(v: [f64; 3]) -> [f32; 3] {
    v.map(|x| x as f32)
}

/// A rotation matrix (rows) as Rerun's column-major 3x3.
fn mat_cols(r: [[f64; 3]; 3]) -> [[f32; 3]; 3] {
    [0, 1, 2].map(|c| [r[0][c] as f32, r[1][c] as f32, r[2][c] as f32])
}

fn pressure_color(p_kpa: f64) -> [u8; 3] {
    let s = (p_kpa / PRESSURE_SCALE_KPA).clamp(0.0, 1.0);
    [(40.0 + 215.0 * s) as u8, 80, (255.0 - 215.0 * s) as u8]
}

impl Leg3d {
    /// The tree of a description; `actuated` names the joints with an actuator.
    pub fn new(description: &LegDescription, actuated: &[String]) -> Leg3d {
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
                    visual.xyz,
                    visual.rpy,
                    visual.shape.clone(),
                ));
            }
        }
        let actuated = actuated
            .iter()
            .filter_map(|name| {
                let j = description.joints.iter().find(|j| &j.name == name)?;
                Some((name.clone(), index(&j.parent)?, index(&j.child)?))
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
        for (path, xyz, rpy, shape) in &self.visuals {
            rec.log_static(
                path.as_str(),
                &rerun::Transform3D::from_translation_mat3x3(
                    v32(*xyz),
                    mat_cols(rotation_matrix(*rpy)),
                ),
            )?;
            let color = [170, 170, 190];
            match shape {
                Shape::Box { size } => rec.log_static(
                    path.as_str(),
                    &rerun::Boxes3D::from_half_sizes([v32(size.map(|s| s / 2.0))])
                        .with_colors([color]),
                )?,
                Shape::Capsule { radius, length } => rec.log_static(
                    path.as_str(),
                    // Rerun's capsule starts at its origin and runs along +z.
                    &rerun::Capsules3D::from_lengths_and_radii([*length as f32], [*radius as f32])
                        .with_translations([[0.0, 0.0, -(*length as f32) / 2.0]])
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
            let (p, r) = leg.link_pose(LinkId(k));
            let (t, m) = match self.parents[k] {
                Some(parent) => {
                    let (pp, rp) = leg.link_pose(LinkId(parent));
                    let d = [p[0] - pp[0], p[1] - pp[1], p[2] - pp[2]];
                    // rp^T d and rp^T r.
                    let t = [0, 1, 2].map(|a| (0..3).map(|b| rp[b][a] * d[b]).sum::<f64>());
                    let mut m = [[0.0; 3]; 3];
                    for (a, row) in m.iter_mut().enumerate() {
                        for (c, cell) in row.iter_mut().enumerate() {
                            *cell = (0..3).map(|b| rp[b][a] * r[b][c]).sum();
                        }
                    }
                    (t, m)
                }
                None => (p, r),
            };
            rec.log(
                path.as_str(),
                &rerun::Transform3D::from_translation_mat3x3(v32(t), mat_cols(m)),
            )?;
        }
        for (i, (joint, parent, child)) in self.actuated.iter().enumerate() {
            let Some(state) = frame.actuators.get(i) else {
                continue;
            };
            let (origin, rc) = leg.link_pose(LinkId(*child));
            let (parent_origin, _) = leg.link_pose(LinkId(*parent));
            // The airbag: from a point on the parent towards its own origin, through the joint,
            // to a point up the child.
            let back: Vec<f64> = (0..3).map(|a| parent_origin[a] - origin[a]).collect();
            let len = back.iter().map(|x| x * x).sum::<f64>().sqrt().max(1e-9);
            let reach = len.min(0.12);
            let a = [0, 1, 2].map(|k| origin[k] + back[k] / len * reach);
            let b = [0, 1, 2].map(|k| origin[k] + rc[k][2] * 0.12);
            rec.log(
                format!("world/actuators/{joint}"),
                &rerun::LineStrips3D::new([[v32(a), v32(origin), v32(b)]])
                    .with_radii([0.025])
                    .with_colors([pressure_color(state.pressure_kpa)]),
            )?;
            // The torque about the joint axis (y in the leg's frames), scaled.
            let axis = [rc[0][1], rc[1][1], rc[2][1]];
            let tau = state.torque_nm * ARROW_M_PER_NM;
            rec.log(
                format!("world/torques/{joint}"),
                &rerun::Arrows3D::from_vectors([v32(axis.map(|x| x * tau))])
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
