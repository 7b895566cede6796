//! [`DelayedLoop::simulate`]: the loop integrated in time, an independent check of the margins.

use super::delayed_loop::{DelayedLoop, MAX_SIMULATION_STEPS, MarginError};

impl DelayedLoop {
    /// Integrates the loop in time with its gains multiplied by `gain_factor`, from the
    /// deviation `q0_rad` at rest, and returns `q` (rad) at `t = k dt_s` for
    /// `k = 0..=round(duration_s / dt_s)` (so `q[0] = q0_rad`).
    ///
    /// The history before `t = 0` is the initial state held: `q = q0_rad`, `q' = 0`, and the
    /// integral of `q` is 0 up to `t = 0` (the joint held displaced, then released). Each step
    /// is classical fourth-order Runge-Kutta on `(q, q', ∫q)`; the delayed state a stage needs
    /// is interpolated linearly between the stored states of the steps around `t - d` (a ring
    /// buffer of the last `ceil(d/dt) + 2` steps). A delay shorter than a step reads, for stage
    /// times whose `t - d` falls after the step's start, the state at the step's start; a zero
    /// delay feeds back the stage's own state. An unstable run may overflow to infinity.
    pub fn simulate(
        &self,
        gain_factor: f64,
        q0_rad: f64,
        duration_s: f64,
        dt_s: f64,
    ) -> Result<Vec<f64>, MarginError> {
        self.validate()?;
        for (field, value) in [("gain_factor", gain_factor), ("q0_rad", q0_rad)] {
            if !value.is_finite() {
                return Err(MarginError::NotFinite { field, value });
            }
        }
        if !(dt_s.is_finite() && dt_s > 0.0) {
            return Err(MarginError::Step(dt_s));
        }
        if !(duration_s.is_finite() && duration_s >= 0.0) {
            return Err(MarginError::Duration(duration_s));
        }
        let steps = (duration_s / dt_s).round();
        if steps > MAX_SIMULATION_STEPS as f64 {
            return Err(MarginError::TooManySteps {
                steps,
                limit: MAX_SIMULATION_STEPS,
            });
        }
        // In range and integral, checked above.
        #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
        let steps = steps as usize;
        let lag_steps = self.delay_s / dt_s;
        let capacity = if lag_steps < steps as f64 {
            // Finite and below `steps`, so in range.
            #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
            let lag = lag_steps.ceil() as usize;
            lag + 2
        } else {
            steps + 2
        };
        let start = [q0_rad, 0.0, 0.0];
        let mut history = History::new(capacity, start);
        let mut out = Vec::with_capacity(steps + 1);
        out.push(q0_rad);
        let mut state = start;
        for n in 0..steps {
            state = self.rk4_step(&history, n, state, gain_factor, dt_s, lag_steps);
            history.push(state);
            out.push(state[0]);
        }
        Ok(out)
    }

    /// One Runge-Kutta step from step `n` (state `x`).
    fn rk4_step(
        &self,
        history: &History,
        n: usize,
        x: State,
        gain: f64,
        dt_s: f64,
        lag_steps: f64,
    ) -> State {
        let stage = |theta: f64, at: State| {
            let delayed = if self.delay_s > 0.0 {
                history.at(n as f64 + theta - lag_steps)
            } else {
                at
            };
            self.derivative(at, delayed, gain)
        };
        let k1 = stage(0.0, x);
        let k2 = stage(0.5, axpy(x, 0.5 * dt_s, k1));
        let k3 = stage(0.5, axpy(x, 0.5 * dt_s, k2));
        let k4 = stage(1.0, axpy(x, dt_s, k3));
        std::array::from_fn(|i| x[i] + dt_s / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
    }

    /// The time derivative of `(q, q', ∫q)` with the feedback on the `delayed` state.
    fn derivative(&self, x: State, delayed: State, gain: f64) -> State {
        let [q, v, _] = x;
        let feedback = -gain
            * (self.kp_nm_per_rad * delayed[0]
                + self.kd_nm_s_per_rad * delayed[1]
                + self.ki_nm_per_rad_s * delayed[2]);
        let k = self.stiffness_nm_per_rad - self.gravity_stiffness_nm_per_rad;
        let accel = (feedback - self.damping_nm_s_per_rad * v - k * q) / self.inertia_kg_m2;
        [v, accel, q]
    }
}

/// `(q, q', ∫q)`.
type State = [f64; 3];

/// `x + a y`.
fn axpy(x: State, a: f64, y: State) -> State {
    std::array::from_fn(|i| x[i] + a * y[i])
}

/// The last states of a simulation, by step, in a ring buffer.
struct History {
    /// The states; step `k` is at `k % len`.
    ring: Vec<State>,
    /// The newest step stored.
    latest: usize,
    /// The state before and at `t = 0`.
    start: State,
}

impl History {
    fn new(capacity: usize, start: State) -> Self {
        Self {
            ring: vec![start; capacity.max(2)],
            latest: 0,
            start,
        }
    }

    fn push(&mut self, state: State) {
        self.latest += 1;
        let len = self.ring.len();
        self.ring[self.latest % len] = state;
    }

    fn step(&self, k: usize) -> State {
        let len = self.ring.len();
        let oldest = (self.latest + 1).saturating_sub(len);
        self.ring[k.clamp(oldest, self.latest) % len]
    }

    /// The state at fractional step `position`, interpolated; the start before step 0, the
    /// newest state after the newest step.
    fn at(&self, position: f64) -> State {
        if position <= 0.0 {
            return self.start;
        }
        if position >= self.latest as f64 {
            return self.step(self.latest);
        }
        let floor = position.floor();
        let frac = position - floor;
        // 0 <= floor < latest here.
        #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
        let k = floor as usize;
        let (a, b) = (self.step(k), self.step(k + 1));
        std::array::from_fn(|i| a[i] + frac * (b[i] - a[i]))
    }
}
