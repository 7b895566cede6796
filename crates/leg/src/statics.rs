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
    let n = posture.len();
    if n != leg.joint_names().len() {
        return Err(LegError::PostureSize {
            given: n,
            joints: leg.joint_names().len(),
        });
    }
    if posture.iter().any(|(j, _)| leg.limits(*j).is_some()) {
        return Err(LegError::StaticsWithLimits);
    }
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
    let rhs = -nalgebra::DVector::from_vec(v0);
    let tau = a.lu().solve(&rhs).ok_or(LegError::SingularResponse)?;
    leg.set_posture(posture)?;
    Ok(tau.iter().copied().collect())
}
