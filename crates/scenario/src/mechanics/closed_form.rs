//! The paper's mechanics: each actuated joint alone against its closed-form load.

use softleg_actuator::{ActuatorError, Statics};
use softleg_leg::paper::{self, Coupling};
use softleg_plugin::{JointState, JointTorque};

use softleg_units::convert::deg_to_rad;
use softleg_units::{Finite, NonNegative, Positive};

use crate::ScenarioError;
use crate::channel::Channel;
use crate::file::ScenarioFile;

/// The paper's mechanics of one joint (Eq. 23, 26-31): `J theta'' + c theta' + k theta = tau - L`.
#[derive(Debug, Clone, PartialEq)]
pub struct ClosedFormJoint {
    /// Which load law.
    pub law: LoadLaw,
    /// Payload W, kg.
    pub payload_kg: f64,
    /// `c`, N m s/rad.
    pub damping_nm_s_per_rad: f64,
    /// `k`, N m/rad (acting on the bending angle in rad, as in the paper).
    pub stiffness_nm_per_rad: f64,
    /// The one-sided stop below, rad.
    pub stop_rad: f64,
    /// The stop above, rad: the end of the actuator's bending range (180 deg) unless the
    /// scenario sets `upper_stop_deg`.
    pub upper_stop_rad: f64,
    /// The bending range over which the load and inertia follow their formulas, rad; outside
    /// it they keep their value at the nearer end. `None`: the formulas at every angle.
    pub load_range_rad: Option<(f64, f64)>,
    /// Bending angle, rad.
    pub theta_rad: f64,
    /// Bending rate, rad/s.
    pub omega_rad_s: f64,
}

/// The paper's load laws.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LoadLaw {
    /// Eq. 30-31: constant `9.8 W x1`, `J = W x1^2`.
    Ankle,
    /// Eq. 26-29 with the coupling of Eq. 25: `9.8 W (L_T cos beta - x1)`,
    /// `J = W (L_T cos beta - x1)^2`, `beta = S (alpha - 40 deg) + 60 deg`.
    Knee,
}

impl ClosedFormJoint {
    /// Load torque at the current angle, N m.
    pub fn load_nm(&self) -> f64 {
        match self.law {
            LoadLaw::Ankle => paper::ankle_load_nm(self.payload_kg),
            LoadLaw::Knee => paper::knee_load_nm(self.payload_kg, self.coupled_ankle_deg()),
        }
    }

    /// Load inertia at the current angle, kg m^2 (the knee's goes to zero at 157.1 deg).
    pub fn inertia_kg_m2(&self) -> f64 {
        match self.law {
            LoadLaw::Ankle => paper::ankle_inertia_kg_m2(self.payload_kg),
            LoadLaw::Knee => paper::knee_inertia_kg_m2(self.payload_kg, self.coupled_ankle_deg()),
        }
    }

    /// The ankle angle the knee's load laws take (Eq. 25), at the bending angle held within
    /// the load range, deg.
    fn coupled_ankle_deg(&self) -> f64 {
        let theta_rad = self.load_range_rad.map_or(self.theta_rad, |(low, high)| {
            // max then min, not clamp: a range given in code with its ends reversed must not panic.
            self.theta_rad.max(low).min(high)
        });
        Coupling::AnkleFollowsKnee.follower_deg(theta_rad.to_degrees())
    }

    /// One step with actuator torque `tau_nm`, implicit in the damping and stiffness terms:
    /// `omega' = (J omega + dt (tau - L - k theta)) / (J + c dt + k dt^2)`, `theta' = theta +
    /// dt omega'`. The denominator stays above `c dt > 0` for any `J >= 0`, so the knee's
    /// vanishing inertia near 157.1 deg needs no floor: the equation then becomes first order,
    /// `c theta' = tau - L - k theta`. The stops are inelastic.
    pub fn step(&mut self, tau_nm: f64, dt_s: f64) {
        let (j, c, k) = (
            self.inertia_kg_m2(),
            self.damping_nm_s_per_rad,
            self.stiffness_nm_per_rad,
        );
        let drive = tau_nm - self.load_nm() - k * self.theta_rad;
        let mut omega = (j * self.omega_rad_s + dt_s * drive) / (j + c * dt_s + k * dt_s * dt_s);
        let mut theta = self.theta_rad + dt_s * omega;
        if theta <= self.stop_rad {
            theta = self.stop_rad;
            omega = omega.max(0.0);
        }
        if theta >= self.upper_stop_rad {
            theta = self.upper_stop_rad;
            omega = omega.min(0.0);
        }
        self.theta_rad = theta;
        self.omega_rad_s = omega;
    }
}

/// Every actuated joint against its closed-form load; the joint coordinate is the bending angle
/// itself (the actuators are built with `ThetaMap::IDENTITY`).
#[derive(Debug, Clone, PartialEq)]
pub struct ClosedForm {
    /// One per actuator, in the run's order.
    pub joints: Vec<ClosedFormJoint>,
}

impl ClosedForm {
    /// The paper's mechanics for each actuator's joint.
    pub(crate) fn new(f: &ScenarioFile, channels: &[Channel]) -> Result<ClosedForm, ScenarioError> {
        let mut joints = Vec::new();
        let worn = f.actuators.iter().enumerate().filter(|(_, a)| a.worn);
        for ((i, a), ch) in worn.zip(channels) {
            let (law, c, k) = match a.joint.as_str() {
                "ankle" => (LoadLaw::Ankle, 1.0, 0.05),
                "knee" => (LoadLaw::Knee, 2.5, 0.02),
                other => {
                    return Err(ScenarioError::Invalid {
                        field: format!("actuators[{i}].joint"),
                        message: format!(
                            "closed-form mode has the paper's loads for knee and ankle only, not '{other}'"
                        ),
                    });
                }
            };
            let stop_deg = a
                .closed_form
                .stop_deg
                .map_or(a.start_deg.get(), Finite::get);
            let stop_rad = deg_to_rad(stop_deg);
            joints.push(ClosedFormJoint {
                law,
                payload_kg: f.payload_kg.get(),
                damping_nm_s_per_rad: a.closed_form.damping_nm_s_per_rad.map_or(c, Positive::get),
                stiffness_nm_per_rad: a
                    .closed_form
                    .stiffness_nm_per_rad
                    .map_or(k, NonNegative::get),
                stop_rad,
                upper_stop_rad: a
                    .closed_form
                    .upper_stop_deg
                    .map_or(std::f64::consts::PI, |d| d.radians().get()),
                load_range_rad: a
                    .closed_form
                    .load_range_deg
                    .map(|[low, high]| (low.radians().get(), high.radians().get())),
                theta_rad: ch.spec.start_rad.max(stop_rad),
                omega_rad_s: 0.0,
            });
        }
        Ok(ClosedForm { joints })
    }

    /// One step: each actuator is asked for its torque at its joint's state (as a plugin), then
    /// each joint steps; the actuator's work is counted.
    pub(crate) fn step(&mut self, time_s: f64, dt_s: f64, channels: &mut [Channel]) {
        for (ch, j) in channels.iter_mut().zip(self.joints.iter_mut()) {
            let before = j.theta_rad;
            let state = JointState {
                q_rad: before,
                qdot_rad_s: j.omega_rad_s,
                time_s,
                dt_s,
            };
            let tau = JointTorque::torque(&mut ch.actuator, &state);
            j.step(tau, dt_s);
            ch.stats.work_j += tau * (j.theta_rad - before);
        }
    }
}

impl Statics for ClosedForm {
    /// The paper's loads at these angles (its load laws have no other joint in them but the
    /// knee's coupled ankle).
    fn gravity_load_nm(
        &self,
        bending_rad: &[f64],
        load_nm: &mut [f64],
    ) -> Result<(), ActuatorError> {
        for ((j, theta), load) in self.joints.iter().zip(bending_rad).zip(load_nm.iter_mut()) {
            let mut at = j.clone();
            at.theta_rad = *theta;
            *load = at.load_nm();
        }
        Ok(())
    }
}
