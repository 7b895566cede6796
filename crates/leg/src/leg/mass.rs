//! Poses and mass properties at the current posture: link frames, centres of mass, the gravity
//! torque about a joint, and the mechanical energy.

use super::{JointId, Leg, LinkId, a3};

impl Leg {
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
