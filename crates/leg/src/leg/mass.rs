//! Poses and mass properties at the current posture: link frames, centres of mass, the gravity
//! torque about a joint, and the mechanical energy.

use nalgebra::{IsometryMatrix3, Matrix3, Point3, Rotation3, Translation3, Vector3};

use super::{JointId, Leg, LinkId, a3};
use crate::description::turn_inertia;

impl Leg {
    /// A link's frame in the world frame, as Rapier has it: its translation, and its rotation
    /// as the matrix of Rapier's single-precision quaternion (columns: the link's axes). Rapier
    /// is `f32`; the matrix is formed in `f32` and widened exactly.
    pub fn world_from_link(&self, link: LinkId) -> IsometryMatrix3<f64> {
        let Some(rb) = self.world.bodies.get(self.links[link.0].body) else {
            return IsometryMatrix3::identity();
        };
        let m = rapier3d::math::Matrix::from_quat(*rb.rotation());
        let columns = [m.x_axis, m.y_axis, m.z_axis].map(|c| Vector3::from(a3(c)));
        IsometryMatrix3::from_parts(
            Translation3::from(a3(rb.translation())),
            Rotation3::from_matrix_unchecked(Matrix3::from_columns(&columns)),
        )
    }

    /// A joint's axis in the world frame: the URDF's `<axis>` (given in the child link's frame)
    /// turned by the child's pose. A positive joint torque turns the child about it.
    pub fn joint_axis_world(&self, joint: JointId) -> Vector3<f64> {
        let j = &self.joints[joint.0];
        self.world_from_link(LinkId(j.child)).rotation * Vector3::from(j.axis_child)
    }

    /// World position of a point given in a link's frame.
    pub fn point_world(&self, link: LinkId, local: [f64; 3]) -> [f64; 3] {
        (self.world_from_link(link) * Point3::from(local)).into()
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
        let origin = self.world_from_link(LinkId(j.child)).translation.vector;
        let axis = self.joint_axis_world(joint);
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
            let d = Vector3::from(self.link_com(LinkId(k))) - origin;
            let f = Vector3::new(0.0, 0.0, -self.links[k].mass_kg * g);
            tau += d.cross(&f).dot(&axis);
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
            let world_from_link = self.world_from_link(LinkId(k));
            let i = turn_inertia(&world_from_link.rotation, &link.inertia);
            let iw = [0, 1, 2].map(|a| (0..3).map(|b| i[a][b] * w[b]).sum::<f64>());
            let kinetic = 0.5 * link.mass_kg * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
                + 0.5 * (0..3).map(|a| w[a] * iw[a]).sum::<f64>();
            energy += kinetic + link.mass_kg * self.gravity_m_s2 * self.link_com(LinkId(k))[2];
        }
        energy
    }
}
