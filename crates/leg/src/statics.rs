//! The torques that hold a posture, from the multibody's own dynamics.
//!
//! No moment is summed by hand: from rest, one Rapier step maps joint torques to joint
//! velocities, `v(tau) = v0 + A tau`. The step is taken with zero torque (`v0`) and with a probe
//! torque on each joint in turn (the columns of `A`); the holding torques solve `A tau = -v0`.
//! The leg must be built without joint limits, or a stop would hold it instead.

use crate::{JointId, Leg, LegError};

/// Probe torque, N m: large enough that its velocity stands well above single-precision noise.
const PROBE_NM: f64 = 20.0;

/// The holding torques at `posture` (every moving joint must be listed), in joint order of
/// `posture`, in each joint's URDF sign. Leaves the leg at the posture, at rest.
pub fn holding_torques(leg: &mut Leg, posture: &[(JointId, f64)]) -> Result<Vec<f64>, LegError> {
    inverse_dynamics_at_rest(leg, posture, &vec![0.0; posture.len()]).map(|r| r.torques_nm)
}

/// The leg's dynamics at rest at one posture: the torques asked for, and the mass matrix.
#[derive(Debug, Clone, PartialEq)]
pub struct RestDynamics {
    /// The torques, in the order of the posture, N m.
    pub torques_nm: Vec<f64>,
    /// The joint-space mass matrix `M`, in the same order, kg m^2.
    pub mass_matrix: nalgebra::DMatrix<f64>,
}

/// The torques that give the joints accelerations `qdd_rad_s2` (in the order of `posture`)
/// from rest at `posture`: the holding torques plus the mass matrix times the accelerations.
/// Velocity terms (Coriolis, centrifugal) are absent, as the leg is at rest. `n + 1` Rapier
/// steps on `leg`, which is left at the posture, at rest; the mass matrix comes with it
/// (`M = dt A^-1`, `A` the step's velocity response to torque).
pub fn inverse_dynamics_at_rest(
    leg: &mut Leg,
    posture: &[(JointId, f64)],
    qdd_rad_s2: &[f64],
) -> Result<RestDynamics, LegError> {
    let n = posture.len();
    if n != leg.joint_names().len() || qdd_rad_s2.len() != n {
        let joints = leg.joint_names().len();
        return Err(LegError::PostureSize {
            given: if n == joints { qdd_rad_s2.len() } else { n },
            joints,
        });
    }
    if posture.iter().any(|(j, _)| leg.limits(*j).is_some()) {
        return Err(LegError::StaticsWithLimits);
    }
    let dt = leg.dt_s();
    let mut response = |torques: &[(JointId, f64)]| -> Result<Vec<f64>, LegError> {
        leg.set_posture(posture)?;
        leg.step(torques);
        let v: Vec<f64> = posture.iter().map(|(j, _)| leg.qdot(*j)).collect();
        Ok(v)
    };
    let v0 = response(&[])?;
    let mut a = nalgebra::DMatrix::<f64>::zeros(n, n);
    for (col, (joint, _)) in posture.iter().enumerate() {
        let v = response(&[(*joint, PROBE_NM)])?;
        for row in 0..n {
            a[(row, col)] = (v[row] - v0[row]) / PROBE_NM;
        }
    }
    // One step from rest: v(tau) = v0 + A tau; the asked accelerations need v = qdd dt.
    let rhs = nalgebra::DVector::from_iterator(
        n,
        qdd_rad_s2.iter().zip(&v0).map(|(qdd, v)| qdd * dt - v),
    );
    let lu = a.lu();
    let tau = lu.solve(&rhs).ok_or(LegError::SingularResponse)?;
    let mass_matrix = lu.try_inverse().ok_or(LegError::SingularResponse)? * dt;
    leg.set_posture(posture)?;
    Ok(RestDynamics {
        torques_nm: tau.iter().copied().collect(),
        mass_matrix,
    })
}
