//! Re-zeroing the flow meter while the valve is known shut: what stops the integrated air mass
//! from drifting away over a long run.
//!
//! The integrated mass has no anchor of its own. What the tare before the run leaves of the flow
//! meter's offset (its noise's mean over the tare's readings) and the offset's drift since then
//! both integrate into it, the drift quadratically in time. A controller knows one state in
//! which the true flow is zero: its own valve shut, once the last flow it commanded has passed
//! the dead time. Readings taken then are the meter's zero. [`MeterZero`] tracks that zero (an
//! offset and its drift, a two-state Kalman filter seeded from the meter's class), the estimator
//! subtracts it from every reading, and while the valve is shut it integrates no flow at all.
//!
//! The valve is shut on purpose when the posture is held ([`ZeroSchedule`]): with the joint
//! still, a bag of constant mass keeps its pressure and its torque, so the pause costs the
//! wearer nothing. The posture is judged from the estimate alone (the means of two windows of
//! the estimated angle agree), as the box has no angle sensor. A movement that starts during
//! the pause ends it.

use std::collections::VecDeque;

/// How many standard deviations (of the zero predicted and one reading's noise together) a
/// reading taken as the zero may be off.
pub const REJECT_SD: f64 = 5.0;

/// The zero of a flow meter: its offset at a time and the offset's drift, in the reading's unit
/// (and per second), with their covariance.
#[derive(Debug, Clone, PartialEq)]
pub struct MeterZero {
    offset: f64,
    drift_per_s: f64,
    /// Covariance of (offset, drift) at `at_s`.
    cov: [[f64; 2]; 2],
    at_s: f64,
    noise_var: f64,
    updates: usize,
    rejected: usize,
}

impl MeterZero {
    /// The zero just after a tare at `at_s`: offset and drift both believed zero, with standard
    /// deviations `offset_sd` (what the tare left: the noise over the square root of its
    /// readings) and `drift_sd_per_s` (the class's drift bound over the square root of 3, a
    /// uniform draw's), and each later reading's noise `noise_sd`.
    pub fn after_tare(offset_sd: f64, drift_sd_per_s: f64, noise_sd: f64, at_s: f64) -> MeterZero {
        MeterZero {
            offset: 0.0,
            drift_per_s: 0.0,
            cov: [
                [offset_sd * offset_sd, 0.0],
                [0.0, drift_sd_per_s * drift_sd_per_s],
            ],
            at_s,
            // A perfect meter still rounds: keep the filter's gain finite.
            noise_var: (noise_sd * noise_sd).max(1e-18),
            updates: 0,
            rejected: 0,
        }
    }

    /// The zero predicted at `time_s`: what the meter reads with no flow through it.
    pub fn offset_at(&self, time_s: f64) -> f64 {
        self.offset + self.drift_per_s * (time_s - self.at_s)
    }

    /// The standard deviation of [`MeterZero::offset_at`] at `time_s`.
    pub fn offset_sd_at(&self, time_s: f64) -> f64 {
        let dt = time_s - self.at_s;
        let c = &self.cov;
        (c[0][0] + 2.0 * dt * c[0][1] + dt * dt * c[1][1])
            .max(0.0)
            .sqrt()
    }

    /// Readings taken with no flow so far.
    pub fn updates(&self) -> usize {
        self.updates
    }

    /// Readings refused as the zero so far (see [`MeterZero::update`]).
    pub fn rejected(&self) -> usize {
        self.rejected
    }

    /// Takes `reading`, read at `time_s` with the valve known shut (no flow through the meter).
    /// A reading more than [`REJECT_SD`] standard deviations from the zero predicted is not
    /// taken: no zero is that far off in a healthy meter, and a stuck or failed one must not
    /// become the zero. It returns whether the reading was taken.
    pub fn update(&mut self, time_s: f64, reading: f64) -> bool {
        // Predict to the reading's time: the offset moves by the drift; the drift is constant.
        let dt = time_s - self.at_s;
        let c = self.cov;
        let p00 = c[0][0] + 2.0 * dt * c[0][1] + dt * dt * c[1][1];
        let p01 = c[0][1] + dt * c[1][1];
        let p11 = c[1][1];
        let offset = self.offset + self.drift_per_s * dt;
        // The reading sees the offset alone.
        let s = p00 + self.noise_var;
        let innovation = reading - offset;
        let within = innovation.abs() <= REJECT_SD * s.sqrt();
        if !within {
            self.rejected += 1;
            return false;
        }
        let (k0, k1) = (p00 / s, p01 / s);
        self.offset = offset + k0 * innovation;
        self.drift_per_s += k1 * innovation;
        self.cov = [
            [(1.0 - k0) * p00, (1.0 - k0) * p01],
            [(1.0 - k0) * p01, p11 - k1 * p01],
        ];
        self.at_s = time_s;
        self.updates += 1;
        true
    }
}

/// Estimates averaged to see a movement start during a pause.
const QUICK: usize = 4;

/// When to shut the valve to zero the flow meter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ZeroConfig {
    /// Length of each of the two windows of estimated angle compared, s.
    pub hold_window_s: f64,
    /// The posture is held when the two windows' mean estimated angles differ by less, deg.
    pub held_deg: f64,
    /// How long the valve stays shut for one zero, s.
    pub shut_s: f64,
    /// From the shut command until the readings show no flow (the longest dead time the box
    /// believes, the valve's lag and a period's mean), s.
    pub settle_s: f64,
    /// Least time from the end of one zero (the first: the tare at the start) to the start of
    /// the next, s.
    pub every_s: f64,
    /// A torque controller is settled when its command and the estimated torque differ by less
    /// than this on the mean over the last window, N m: a bag still being filled to its mark
    /// (the pre-load on a stop, say) is not paused.
    pub settled_nm: f64,
}

impl Default for ZeroConfig {
    /// Half-second windows, 3 deg, 1 s shut, 0.35 s to settle (the 0.2 s dead time, a 0.05 s
    /// period and a margin), at most one zero every 4 s, settled within 3 N m.
    fn default() -> Self {
        ZeroConfig {
            hold_window_s: 0.5,
            held_deg: 3.0,
            shut_s: 1.0,
            settle_s: 0.35,
            every_s: 4.0,
            settled_nm: 3.0,
        }
    }
}

/// What the schedule says of the period that ends now.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ValveHold {
    /// The controller's command stands.
    Free,
    /// The valve is shut, its last flow not yet through (no zero reading yet).
    Settling,
    /// The valve has been shut long enough: this period's reading is the meter's zero.
    Zeroing,
}

/// The pauses that zero the flow meter: it watches the estimated angle and shuts the valve
/// while the posture is held.
#[derive(Debug, Clone)]
pub struct ZeroSchedule {
    config: ZeroConfig,
    /// Recent estimated angles, deg (two windows' worth).
    recent: VecDeque<f64>,
    /// Recent differences of the torque command and the estimated torque, N m (one window's;
    /// empty for a controller without a torque command).
    torque_error: VecDeque<f64>,
    window: usize,
    shut_since_s: Option<f64>,
    /// The held angle a pause started at (the newer window's mean), deg.
    held_deg: f64,
    next_allowed_s: f64,
    pauses: usize,
}

impl ZeroSchedule {
    /// A schedule with `config`, for a box that samples every `period_s`.
    pub fn new(config: ZeroConfig, period_s: f64) -> ZeroSchedule {
        let window = ((config.hold_window_s / period_s).round() as usize).max(1);
        ZeroSchedule {
            config,
            recent: VecDeque::with_capacity(2 * window),
            torque_error: VecDeque::with_capacity(window),
            window,
            shut_since_s: None,
            held_deg: f64::NAN,
            // The tare before the run is the first zero.
            next_allowed_s: config.every_s,
            pauses: 0,
        }
    }

    /// What the period ending at `time_s` is, before its estimate: shut long enough to read
    /// the zero, settling, or free.
    pub fn state_at(&self, time_s: f64) -> ValveHold {
        match self.shut_since_s {
            None => ValveHold::Free,
            Some(since) if time_s - since >= self.config.settle_s - 1e-9 => ValveHold::Zeroing,
            Some(_) => ValveHold::Settling,
        }
    }

    /// Takes the estimate at `time_s` (its angle, and for a torque controller its command less
    /// the estimated torque, N m) and decides the command issued now: whether the valve is (or
    /// stays) shut.
    pub fn observe(&mut self, time_s: f64, angle_deg: f64, torque_error_nm: Option<f64>) {
        if self.recent.len() == 2 * self.window {
            self.recent.pop_front();
        }
        self.recent.push_back(angle_deg);
        if let Some(error) = torque_error_nm.filter(|e| e.is_finite()) {
            if self.torque_error.len() == self.window {
                self.torque_error.pop_front();
            }
            self.torque_error.push_back(error);
        }
        let held = self.held();
        match self.shut_since_s {
            Some(since)
                if !held || self.moving() || time_s - since >= self.config.shut_s - 1e-9 =>
            {
                self.shut_since_s = None;
                self.next_allowed_s = time_s + self.config.every_s;
            }
            Some(_) => {}
            None if held && time_s >= self.next_allowed_s => {
                self.shut_since_s = Some(time_s);
                self.held_deg = self.recent.range(self.window..).sum::<f64>() / self.window as f64;
                self.pauses += 1;
            }
            None => {}
        }
    }

    /// Whether the valve is held shut for the command issued now.
    pub fn valve_shut(&self) -> bool {
        self.shut_since_s.is_some()
    }

    /// Pauses started so far.
    pub fn pauses(&self) -> usize {
        self.pauses
    }

    /// During a pause: the mean of the last [`QUICK`] estimates has left
    /// the held angle by `held_deg`, or the torque controller has fallen twice `settled_nm` off
    /// its command over them. A movement shows here well before the windows' means move.
    fn moving(&self) -> bool {
        let n = QUICK.min(self.recent.len()).max(1);
        let angle = self.recent.iter().rev().take(n).sum::<f64>() / n as f64;
        let m = QUICK.min(self.torque_error.len()).max(1);
        let error = self.torque_error.iter().rev().take(m).sum::<f64>() / m as f64;
        (angle - self.held_deg).abs() > self.config.held_deg
            || error.abs() > 2.0 * self.config.settled_nm
    }

    /// The means of the last two windows of estimated angle differ by less than `held_deg`, and
    /// the torque controller (if any) is settled.
    fn held(&self) -> bool {
        if self.recent.len() < 2 * self.window {
            return false;
        }
        let mean = |from: usize| {
            self.recent.range(from..from + self.window).sum::<f64>() / self.window as f64
        };
        let (older, newer) = (mean(0), mean(self.window));
        let error = self.torque_error.iter().sum::<f64>() / self.window as f64;
        (newer - older).abs() < self.config.held_deg && error.abs() < self.config.settled_nm
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_zero_converges_on_a_drifting_offset_from_two_windows() {
        // A meter at 0.004 + 1e-4 t (4 and 2 of the prior's standard deviations), read with
        // noise of 1e-5 in two windows 10 s apart.
        let mut zero = MeterZero::after_tare(0.001, 5e-5, 1e-5, 0.0);
        for k in 0..10 {
            let t = 5.0 + 0.05 * f64::from(k);
            zero.update(t, 0.004 + 1e-4 * t);
        }
        for k in 0..10 {
            let t = 15.0 + 0.05 * f64::from(k);
            zero.update(t, 0.004 + 1e-4 * t);
        }
        let truth = |t: f64| 0.004 + 1e-4 * t;
        assert!(
            (zero.offset_at(15.45) - truth(15.45)).abs() < 1e-5,
            "{zero:?}"
        );
        assert!(
            (zero.offset_at(25.0) - truth(25.0)).abs() < 2e-5,
            "{zero:?}"
        );
        assert!(zero.offset_sd_at(15.45) < 1e-5, "{zero:?}");
        assert_eq!(zero.updates(), 20);
    }

    #[test]
    fn a_held_posture_shuts_the_valve_for_its_pause_and_a_movement_ends_it() {
        let config = ZeroConfig::default();
        let mut s = ZeroSchedule::new(config, 0.05);
        // Moving at 20 deg/s for 4 s (the tare's zero lasts that long anyway): never held.
        let mut t = 0.0;
        for _ in 0..80 {
            t += 0.05;
            s.observe(t, 20.0 * t, None);
            assert!(!s.valve_shut());
        }
        // Still from here: held once both windows are still, 1 s later; then the valve settles
        // for 0.35 s, gives zero readings, and opens after 1 s.
        let still = 20.0 * t;
        let mut states = Vec::new();
        for _ in 0..60 {
            t += 0.05;
            states.push((t, s.state_at(t)));
            s.observe(t, still, None);
        }
        let first = |state: ValveHold| {
            states
                .iter()
                .find(|(_, x)| *x == state)
                .map_or(f64::NAN, |(t, _)| *t)
        };
        let last = |state: ValveHold| {
            states
                .iter()
                .rev()
                .find(|(_, x)| *x == state)
                .map_or(f64::NAN, |(t, _)| *t)
        };
        // Shut by the estimate at 5.0 s (the newer window's first still sample came at 4.05 s,
        // the older one's mean is within 3 deg once it holds 9 still samples of 10).
        let settling = first(ValveHold::Settling);
        let zeroing = first(ValveHold::Zeroing);
        assert!(settling > 4.5 && settling < 5.2, "{states:?}");
        assert!((zeroing - settling - 0.35).abs() < 0.06, "{states:?}");
        assert!(
            (last(ValveHold::Zeroing) - settling - 0.95).abs() < 0.06,
            "{states:?}"
        );
        // One pause, then none for 4 s although the posture stays held.
        assert_eq!(s.pauses(), 1);
        // A new pause after the interval, ended by a movement at once.
        for _ in 0..60 {
            t += 0.05;
            s.observe(t, still, None);
        }
        assert!(s.valve_shut());
        assert_eq!(s.pauses(), 2);
        for k in 1..=5 {
            t += 0.05;
            s.observe(t, still + 20.0 * f64::from(k), None);
        }
        assert!(!s.valve_shut());
    }

    #[test]
    fn a_bag_still_filling_to_its_torque_is_not_paused() {
        let mut s = ZeroSchedule::new(ZeroConfig::default(), 0.05);
        // Still, but 10 N m short of the torque asked for: no pause in 6 s.
        for k in 1..=120 {
            s.observe(0.05 * f64::from(k), 40.0, Some(10.0));
            assert!(!s.valve_shut());
        }
        // At the mark (errors of both signs, mean under 3 N m): paused within a window.
        for k in 121..=130 {
            let error = if k % 2 == 0 { 4.0 } else { -3.0 };
            s.observe(0.05 * f64::from(k), 40.0, Some(error));
        }
        assert!(s.valve_shut());
    }
}
