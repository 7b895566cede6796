//! The leg's URDF, parsed and checked.

use std::path::Path;

use nalgebra::{IsometryMatrix3, Matrix3, Rotation3, Translation3};

use crate::LegError;

/// A primitive shape of a link, in the link's frame.
#[derive(Debug, Clone, PartialEq)]
pub enum Shape {
    /// Box with these full side lengths.
    Box {
        /// Side lengths along x, y, z, m.
        size: [f64; 3],
    },
    /// Cylinder along z.
    Cylinder {
        /// Radius, m.
        radius: f64,
        /// Length, m.
        length: f64,
    },
    /// Sphere.
    Sphere {
        /// Radius, m.
        radius: f64,
    },
}

/// A visual shape placed in its link.
#[derive(Debug, Clone, PartialEq)]
pub struct Visual {
    /// Position of the shape's centre in the link frame, m.
    pub xyz: [f64; 3],
    /// Orientation, roll-pitch-yaw, rad.
    pub rpy: [f64; 3],
    /// The shape.
    pub shape: Shape,
}

impl Visual {
    /// The shape's frame in its link's frame.
    pub fn link_from_visual(&self) -> IsometryMatrix3<f64> {
        pose_from_origin(self.xyz, self.rpy)
    }
}

/// A link's mass properties and shapes.
#[derive(Debug, Clone, PartialEq)]
pub struct LinkSpec {
    /// Name.
    pub name: String,
    /// Mass, kg.
    pub mass_kg: f64,
    /// Centre of mass in the link frame, m.
    pub com_m: [f64; 3],
    /// Inertia tensor about the centre of mass, in the link frame, kg m².
    pub inertia: [[f64; 3]; 3],
    /// Shapes to draw.
    pub visuals: Vec<Visual>,
}

/// The kind of a joint.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    /// Rotation about the axis within limits.
    Revolute,
    /// Rotation about the axis without limits.
    Continuous,
    /// No motion.
    Fixed,
}

/// A joint between two links.
#[derive(Debug, Clone, PartialEq)]
pub struct JointSpec {
    /// Name.
    pub name: String,
    /// Kind.
    pub kind: JointKind,
    /// Parent link.
    pub parent: String,
    /// Child link.
    pub child: String,
    /// Position of the child frame in the parent frame at zero angle, m.
    pub xyz: [f64; 3],
    /// Orientation of the child frame in the parent frame at zero angle, roll-pitch-yaw, rad.
    pub rpy: [f64; 3],
    /// Rotation axis in the child frame, unit length.
    pub axis: [f64; 3],
    /// Lower and upper position limits, rad (revolute only).
    pub limits: Option<[f64; 2]>,
    /// Viscous damping, N m s/rad (URDF `<dynamics damping>`).
    pub damping: f64,
    /// Coulomb friction, N m (URDF `<dynamics friction>`).
    pub friction: f64,
    /// Effort limit, N m (URDF `<limit effort>`); servos are clamped to it.
    pub effort_nm: f64,
}

impl JointSpec {
    /// The child link's frame in the parent link's frame at zero angle (the joint's origin).
    pub fn parent_from_child_at_zero(&self) -> IsometryMatrix3<f64> {
        pose_from_origin(self.xyz, self.rpy)
    }
}

/// A checked description: links and joints in tree order, the root first.
#[derive(Debug, Clone, PartialEq)]
pub struct LegDescription {
    /// Robot name.
    pub name: String,
    /// Links, each after its parent.
    pub links: Vec<LinkSpec>,
    /// Joints, each after the joint of its parent link.
    pub joints: Vec<JointSpec>,
}

impl LegDescription {
    /// The root link (fixed to the ground).
    pub fn root(&self) -> &LinkSpec {
        &self.links[0]
    }
    /// A link by name.
    pub fn link(&self, name: &str) -> Option<&LinkSpec> {
        self.links.iter().find(|l| l.name == name)
    }
    /// A joint by name.
    pub fn joint(&self, name: &str) -> Option<&JointSpec> {
        self.joints.iter().find(|j| j.name == name)
    }

    /// Straps a point mass to a link at `point_m` (in the link's frame): the link's mass grows,
    /// its centre of mass moves toward the point, and its inertia about the new centre of mass
    /// gains both shifts (parallel axes). Refused for a link it does not have, or a mass that
    /// is negative or not finite.
    pub fn add_point_mass(
        &mut self,
        link: &str,
        mass_kg: f64,
        point_m: [f64; 3],
    ) -> Result<(), LegError> {
        let known = self
            .links
            .iter()
            .map(|l| l.name.clone())
            .collect::<Vec<_>>();
        let Some(l) = self.links.iter_mut().find(|l| l.name == link) else {
            return Err(LegError::UnknownName {
                kind: "link",
                name: link.to_string(),
                known: known.join(", "),
            });
        };
        if !(mass_kg.is_finite() && mass_kg >= 0.0) || point_m.iter().any(|v| !v.is_finite()) {
            return Err(LegError::Urdf {
                source_name: self.name.clone(),
                message: format!(
                    "link '{link}': a point mass of {mass_kg} kg at {point_m:?} m is not physical"
                ),
            });
        }
        let total = l.mass_kg + mass_kg;
        let com: [f64; 3] =
            std::array::from_fn(|a| (l.mass_kg * l.com_m[a] + mass_kg * point_m[a]) / total);
        let shift = |m: f64, from: [f64; 3], inertia: &mut [[f64; 3]; 3]| {
            let d: [f64; 3] = std::array::from_fn(|a| from[a] - com[a]);
            let d2 = d.iter().map(|v| v * v).sum::<f64>();
            for (r, row) in inertia.iter_mut().enumerate() {
                for (c, cell) in row.iter_mut().enumerate() {
                    let delta = if r == c { 1.0 } else { 0.0 };
                    *cell += m * (d2 * delta - d[r] * d[c]);
                }
            }
        };
        let mut inertia = l.inertia;
        shift(l.mass_kg, l.com_m, &mut inertia);
        shift(mass_kg, point_m, &mut inertia);
        l.mass_kg = total;
        l.com_m = com;
        l.inertia = inertia;
        Ok(())
    }
}

/// Reads and checks a URDF file.
pub fn read_urdf(path: &Path) -> Result<LegDescription, LegError> {
    let text = std::fs::read_to_string(path).map_err(|source| LegError::Io {
        path: path.display().to_string(),
        source,
    })?;
    parse_urdf(&text, &path.display().to_string())
}

/// Parses and checks URDF text; `source_name` labels errors.
pub fn parse_urdf(text: &str, source_name: &str) -> Result<LegDescription, LegError> {
    let fail = |message: String| LegError::Urdf {
        source_name: source_name.to_string(),
        message,
    };
    let robot =
        urdf_rs::read_from_string(text).map_err(|e| fail(format!("not a valid URDF: {e}")))?;
    if robot.links.is_empty() {
        return Err(fail("no links".into()));
    }
    refuse_non_urdf_geometry(&robot, source_name)?;
    for (k, link) in robot.links.iter().enumerate() {
        if robot.links[..k].iter().any(|l| l.name == link.name) {
            return Err(fail(format!("link '{}' is defined twice", link.name)));
        }
    }
    // Tree structure: every joint's links exist, every link has at most one parent, one root.
    for j in &robot.joints {
        for (role, name) in [("parent", &j.parent.link), ("child", &j.child.link)] {
            if !robot.links.iter().any(|l| &l.name == name) {
                return Err(fail(format!(
                    "joint '{}': {role} link '{name}' does not exist",
                    j.name
                )));
            }
        }
        if robot
            .joints
            .iter()
            .filter(|o| o.child.link == j.child.link)
            .count()
            > 1
        {
            return Err(fail(format!(
                "link '{}' is the child of more than one joint",
                j.child.link
            )));
        }
    }
    let roots: Vec<&str> = robot
        .links
        .iter()
        .filter(|l| !robot.joints.iter().any(|j| j.child.link == l.name))
        .map(|l| l.name.as_str())
        .collect();
    if roots.len() != 1 {
        return Err(fail(format!(
            "expected exactly one root link, found {}: {}",
            roots.len(),
            roots.join(", ")
        )));
    }
    // Tree order from the root.
    let mut order = vec![roots[0].to_string()];
    let mut joints = Vec::new();
    let mut k = 0;
    while k < order.len() {
        let parent = order[k].clone();
        for j in robot.joints.iter().filter(|j| j.parent.link == parent) {
            joints.push(joint_spec(j).map_err(fail)?);
            order.push(j.child.link.clone());
        }
        k += 1;
    }
    if order.len() != robot.links.len() {
        return Err(fail(
            "the joints do not connect every link to the root (a cycle?)".into(),
        ));
    }
    let links = order
        .iter()
        .filter_map(|name| robot.links.iter().find(|l| &l.name == name))
        .map(|l| link_spec(l).map_err(fail))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(LegDescription {
        name: robot.name,
        links,
        joints,
    })
}

/// Refuses the shapes urdf-rs reads that URDF does not have (`<capsule>`, which urdfdom and
/// yourdfpy reject), in any link's visual or collision, so the shipped file stays portable.
fn refuse_non_urdf_geometry(robot: &urdf_rs::Robot, source_name: &str) -> Result<(), LegError> {
    for link in &robot.links {
        let visual = link.visual.iter().map(|v| ("visual", &v.geometry));
        let collision = link.collision.iter().map(|c| ("collision", &c.geometry));
        for (element, geometry) in visual.chain(collision) {
            if let urdf_rs::Geometry::Capsule { .. } = geometry {
                return Err(LegError::NotUrdfGeometry {
                    source_name: source_name.to_string(),
                    link: link.name.clone(),
                    element,
                    tag: "capsule",
                });
            }
        }
    }
    Ok(())
}

fn joint_spec(j: &urdf_rs::Joint) -> Result<JointSpec, String> {
    let kind = match &j.joint_type {
        urdf_rs::JointType::Revolute => JointKind::Revolute,
        urdf_rs::JointType::Continuous => JointKind::Continuous,
        urdf_rs::JointType::Fixed => JointKind::Fixed,
        other => {
            return Err(format!(
                "joint '{}': type {other:?} is not supported (revolute, continuous or fixed)",
                j.name
            ));
        }
    };
    let a = j.axis.xyz.0;
    let norm = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
    if kind != JointKind::Fixed && !(norm.is_finite() && norm > 1e-9) {
        return Err(format!("joint '{}': axis {a:?} has no direction", j.name));
    }
    let axis = if norm > 1e-9 {
        [a[0] / norm, a[1] / norm, a[2] / norm]
    } else {
        [1.0, 0.0, 0.0]
    };
    let limits = if kind == JointKind::Revolute {
        let (lo, hi) = (j.limit.lower, j.limit.upper);
        if !(lo.is_finite() && hi.is_finite() && lo < hi) {
            return Err(format!(
                "joint '{}': limits [{lo}, {hi}] are not an interval",
                j.name
            ));
        }
        Some([lo, hi])
    } else {
        None
    };
    let (damping, friction) = j
        .dynamics
        .as_ref()
        .map_or((0.0, 0.0), |d| (d.damping, d.friction));
    if !(damping.is_finite() && damping >= 0.0 && friction.is_finite() && friction >= 0.0) {
        return Err(format!(
            "joint '{}': damping {damping} and friction {friction} must be non-negative",
            j.name
        ));
    }
    let finite = |v: [f64; 3]| v.iter().all(|x| x.is_finite());
    if !(finite(j.origin.xyz.0) && finite(j.origin.rpy.0)) {
        return Err(format!("joint '{}': origin is not finite", j.name));
    }
    Ok(JointSpec {
        name: j.name.clone(),
        kind,
        parent: j.parent.link.clone(),
        child: j.child.link.clone(),
        xyz: j.origin.xyz.0,
        rpy: j.origin.rpy.0,
        axis,
        limits,
        damping,
        friction,
        effort_nm: if j.limit.effort > 0.0 {
            j.limit.effort
        } else {
            f64::INFINITY
        },
    })
}

fn link_spec(l: &urdf_rs::Link) -> Result<LinkSpec, String> {
    let m = l.inertial.mass.value;
    if !(m.is_finite() && m > 0.0) {
        return Err(format!("link '{}': mass {m} kg must be positive", l.name));
    }
    let i = &l.inertial.inertia;
    let local = [
        [i.ixx, i.ixy, i.ixz],
        [i.ixy, i.iyy, i.iyz],
        [i.ixz, i.iyz, i.izz],
    ];
    let inertia = turn_inertia(&rotation_from_rpy(l.inertial.origin.rpy.0), &local);
    let eigen = Matrix3::from_fn(|a, b| inertia[a][b]).symmetric_eigen();
    let mut e: Vec<f64> = eigen.eigenvalues.iter().copied().collect();
    e.sort_by(f64::total_cmp);
    if !e.iter().all(|v| v.is_finite()) || e[0] <= 0.0 {
        return Err(format!(
            "link '{}': inertia is not positive definite (principal moments {e:?})",
            l.name
        ));
    }
    if e[0] + e[1] < e[2] * (1.0 - 1e-9) {
        return Err(format!(
            "link '{}': principal moments {:.6}, {:.6}, {:.6} break the triangle inequality (no body has them)",
            l.name, e[0], e[1], e[2]
        ));
    }
    let visuals = l
        .visual
        .iter()
        .filter_map(|v| {
            let shape = match &v.geometry {
                urdf_rs::Geometry::Box { size } => Shape::Box { size: size.0 },
                urdf_rs::Geometry::Cylinder { radius, length } => Shape::Cylinder {
                    radius: *radius,
                    length: *length,
                },
                urdf_rs::Geometry::Sphere { radius } => Shape::Sphere { radius: *radius },
                // Refused before this by `refuse_non_urdf_geometry`.
                urdf_rs::Geometry::Mesh { .. } | urdf_rs::Geometry::Capsule { .. } => return None,
            };
            Some(Visual {
                xyz: v.origin.xyz.0,
                rpy: v.origin.rpy.0,
                shape,
            })
        })
        .collect();
    Ok(LinkSpec {
        name: l.name.clone(),
        mass_kg: m,
        com_m: l.inertial.origin.xyz.0,
        inertia,
        visuals,
    })
}

/// URDF roll-pitch-yaw (rad) as the rotation of the frame it turns, in its parent's frame:
/// `Rz(yaw) Ry(pitch) Rx(roll)` (nalgebra's Euler angles are URDF's). The one place the
/// convention is written.
pub fn rotation_from_rpy(rpy: [f64; 3]) -> Rotation3<f64> {
    Rotation3::from_euler_angles(rpy[0], rpy[1], rpy[2])
}

/// A URDF `<origin xyz rpy>` as the pose of the frame it places, in its parent's frame.
pub fn pose_from_origin(xyz: [f64; 3], rpy: [f64; 3]) -> IsometryMatrix3<f64> {
    IsometryMatrix3::from_parts(Translation3::from(xyz), rotation_from_rpy(rpy))
}

/// An inertia tensor given in a body's frame, in the frame `frame_from_body` turns it into:
/// `R I R^T`, summed term by term in this order (the order the shipped results were computed in).
pub(crate) fn turn_inertia(
    frame_from_body: &Rotation3<f64>,
    inertia: &[[f64; 3]; 3],
) -> [[f64; 3]; 3] {
    let r = frame_from_body.matrix();
    [0, 1, 2].map(|a| {
        [0, 1, 2].map(|b| {
            (0..3)
                .map(|p| {
                    (0..3)
                        .map(|q| r[(a, p)] * inertia[p][q] * r[(b, q)])
                        .sum::<f64>()
                })
                .sum()
        })
    })
}
