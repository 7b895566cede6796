//! Watching a run as it goes: what a recorder sees.

use softleg_leg::{Leg, LegDescription};

use crate::{Event, Provenance, ScenarioFile, Summary};

/// What an observer learns before the first step.
#[derive(Debug)]
pub struct Start<'a> {
    /// The run's name.
    pub name: &'a str,
    /// The scenario as run (with overrides).
    pub scenario: &'a ScenarioFile,
    /// Versions and hashes.
    pub provenance: &'a Provenance,
    /// The leg's description (links, joints, shapes).
    pub description: &'a LegDescription,
    /// The actuators' names (their joints' unless the file names them), in the order of
    /// [`Frame::actuators`].
    pub actuated: Vec<String>,
    /// The URDF joint of each actuator, in the same order (two stacked bags share one).
    pub actuated_joints: Vec<String>,
    /// The joints the wearer acts on besides the actuated ones (multibody), in the order of
    /// [`Frame::wearer_torques_nm`].
    pub wearer_joints: Vec<String>,
}

/// One actuator at one instant. Angles are bending angles; values the controller sets (command,
/// estimate, commanded flow) and the period's mean flow are those of its last control period;
/// the rest are the state now. What each field means in the outputs is declared once, in
/// [`crate::series::ACTUATOR_SERIES`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ActuatorFrame {
    /// The controller's set-point, deg.
    pub command_deg: f64,
    /// The true angle, deg.
    pub angle_deg: f64,
    /// The estimator's angle, deg.
    pub estimate_deg: f64,
    /// Air mass, g.
    pub mass_g: f64,
    /// The estimator's air mass, g.
    pub mass_estimate_g: f64,
    /// Gauge pressure now (the plant at the current mass and angle), kPa.
    pub pressure_kpa: f64,
    /// The pressure sensor's last reading, kPa.
    pub pressure_measured_kpa: f64,
    /// Torque now (the plant's, floored at zero: an airbag only pushes), N m.
    pub torque_nm: f64,
    /// The estimator's torque, N m.
    pub torque_estimate_nm: f64,
    /// The controller's torque command, N m (NaN for a controller without one).
    pub torque_command_nm: f64,
    /// Flow the controller asked for, dm^3/min.
    pub flow_command_dm3_min: f64,
    /// Flow the valve delivered, mean over the last control period (what the flow sensor
    /// averages, before its errors), dm^3/min.
    pub flow_mean_dm3_min: f64,
    /// Flow the valve delivered in the last physics step, dm^3/min.
    pub flow_delivered_dm3_min: f64,
    /// The joint's load torque in the bending sense: the paper's load in closed-form mode, the
    /// quasi-static gravity load on the leg, N m.
    pub load_nm: f64,
    /// The wearer's torque on this joint (multibody), N m.
    pub wearer_torque_nm: f64,
    /// The valve's true dead time at the last control period, in the last command's
    /// direction, s.
    pub dead_time_s: f64,
    /// The dead time the box identified then, in that direction, s.
    pub identified_delay_s: f64,
    /// The identifier's confidence in it (0..1).
    pub delay_confidence: f64,
}

/// The state at one instant.
#[derive(Debug)]
pub struct Frame<'a> {
    /// Simulated time, s.
    pub time_s: f64,
    /// Physics steps taken.
    pub step: u64,
    /// One per actuated joint.
    pub actuators: &'a [ActuatorFrame],
    /// The wearer's torques on the other joints, N m.
    pub wearer_torques_nm: &'a [f64],
    /// The leg (multibody mode).
    pub leg: Option<&'a Leg>,
}

/// Something that watches a run: it is shown a [`Frame`] every [`Observer::period_s`] of
/// simulated time, every event as it happens, and the summary at the end.
pub trait Observer {
    /// What goes wrong in it (a recorder's own error); the run stops with it as the cause of
    /// [`ScenarioError::Observer`](crate::ScenarioError::Observer).
    type Error: std::error::Error + Send + Sync + 'static;
    /// How often it wants a frame, s of simulated time.
    fn period_s(&self) -> f64;
    /// Before the first step.
    fn start(&mut self, start: &Start) -> Result<(), Self::Error>;
    /// At each period.
    fn frame(&mut self, frame: &Frame) -> Result<(), Self::Error>;
    /// As each event happens.
    fn event(&mut self, event: &Event) -> Result<(), Self::Error>;
    /// After the last step.
    fn finish(&mut self, summary: &Summary) -> Result<(), Self::Error>;
}

/// An observer that watches nothing.
#[derive(Debug, Clone, Copy, Default)]
pub struct Unobserved;

impl Observer for Unobserved {
    type Error = std::convert::Infallible;
    fn period_s(&self) -> f64 {
        f64::INFINITY
    }
    fn start(&mut self, _: &Start) -> Result<(), Self::Error> {
        Ok(())
    }
    fn frame(&mut self, _: &Frame) -> Result<(), Self::Error> {
        Ok(())
    }
    fn event(&mut self, _: &Event) -> Result<(), Self::Error> {
        Ok(())
    }
    fn finish(&mut self, _: &Summary) -> Result<(), Self::Error> {
        Ok(())
    }
}
