//! Stability margins of one human joint's delayed feedback loop, linearised about one posture.
//!
//! # The loop
//!
//! One joint, in SI units, deviating by `q` (rad) from the posture:
//!
//! ```text
//! I q'' + c q' + (k_i - k_g) q = u(t)
//! u(t) = -g (kp q(t-d) + kd q'(t-d) + ki ∫₀^(t-d) q)
//! ```
//!
//! `I` is the joint's effective inertia, `c` and `k_i` the intrinsic (undelayed) damping and
//! stiffness of muscle and tissue, `k_g` the gravitational toppling stiffness (gravity's torque
//! grows with the deviation when it is positive), `kp`, `kd`, `ki` the gains of the wearer's
//! feedback, which sees the joint `d` seconds late, and `g` a factor on all three gains (1 is the
//! nominal loop). In the Laplace domain the characteristic quasi-polynomial is
//!
//! ```text
//! Q(s) = D(s) + g e^(-s d) N(s),   D = I s² + c s + k,  N = kd s + kp          (ki = 0)
//!                                  D = s (I s² + c s + k),  N = kd s² + kp s + ki  (ki ≠ 0)
//! ```
//!
//! with `k = k_i - k_g`, and the open loop is `L(s) = e^(-s d) N(s) / D(s)`. The highest
//! derivative is undelayed, so the loop is of retarded type: finitely many roots of `Q` lie right
//! of any vertical line, and a root crosses the imaginary axis only where `g L(jω) = -1`.
//!
//! # Method
//!
//! **Stability** is decided by counting the roots of `Q` on or right of the imaginary axis with
//! the argument principle: along the line `s = -ε + jω` (`ε` is 10⁻⁸ of the loop's own frequency
//! scale, so that roots on the axis count as unstable), `F(s) = Q(s) / (I (s + a)ⁿ)` is followed
//! from `ω = 0` up and its argument unwrapped; sample intervals over which it turns more than
//! 0.5 rad are bisected. Past a frequency bounded explicitly from the coefficients `|F - 1| ≤ ¼`,
//! so the rest of the turn is known, and the number of roots right of the line is
//! `-Δarg F / π` over `ω ∈ [0, ∞)`. This is the Nyquist criterion applied to `1 + g L`:
//! dividing by the open loop's denominator, `Z = P - (counter-clockwise encirclements of -1/g
//! by L)`, where `P` is the number of open-loop poles on or right of the axis. The knee that
//! gravity topples (`k_g > k_i`) has one such pole, so its Nyquist plot must encircle `-1` once
//! counter-clockwise; a positive phase margin alone does not make it stable, and the count
//! handles it without special cases. [`Margins::open_loop_unstable_poles`] and
//! [`Margins::closed_loop_unstable_roots`] report `P` and `Z`.
//!
//! **Gain limits**: a root is on the axis at `s = jω` for the factor `g = -D(jω) / (e^(-jωd)
//! N(jω))` where that is real and positive (and at `s = 0` for `g = -D(0)/N(0)`). These critical
//! factors are found by scanning `ω` for sign changes of `Im(D · conj(e^(-jωd) N))` and bisecting;
//! the number of unstable roots is constant between consecutive ones. From the nominal factor 1
//! outwards, the first critical factor past which the root count (checked just beyond it) is no
//! longer zero is the limit: [`Margins::gain_margin`] above, [`Margins::gain_margin_lower`]
//! below. An open-loop unstable joint has a lower limit: too little gain cannot hold gravity
//! (for `ki = 0` often `g = (k_g - k_i)/kp`, where the static stiffness vanishes). Factors are
//! scanned over `[1/MAX_GAIN_FACTOR, MAX_GAIN_FACTOR]`.
//!
//! **Delay margin**: extra delay `τ` turns `L(jω)` by `-ωτ` and leaves `|L|` alone, so it can
//! only move a root onto the axis at a crossover `ω_c` (`|L(jω_c)| = 1`). At each crossover the
//! extra phase lag that brings `L` to `-1` is `(π + arg L(jω_c)) mod 2π`, and the delay margin is
//! the smallest `lag / ω_c` over the crossovers; [`Margins::phase_margin_deg`] and
//! [`Margins::crossover_rad_s`] are that crossover's. Crossovers are the sign changes of
//! `|N(jω)|² - |D(jω)|²`.
//!
//! [`DelayedLoop::simulate`] integrates the same equations in time (fixed-step Runge-Kutta, the
//! delayed state read from a ring buffer of past states), an independent check of the margins.

use std::f64::consts::PI;

use nalgebra::Complex;

/// The gain factors scanned for critical gains are `[1/MAX_GAIN_FACTOR, MAX_GAIN_FACTOR]`.
pub const MAX_GAIN_FACTOR: f64 = 1e3;

/// The most steps [`DelayedLoop::simulate`] takes in one run.
pub const MAX_SIMULATION_STEPS: usize = 20_000_000;

/// The most frequency samples one scan of [`DelayedLoop::margins`] takes.
pub const MAX_SCAN_SAMPLES: usize = 10_000_000;

/// Relative frequency step of a scan (at and above the lowest frequency scanned).
const LOG_STEP: f64 = 0.02;
/// Largest turn of the delay's phasor `e^(-jωd)` between two samples, rad.
const DELAY_STEP_RAD: f64 = 0.1;
/// A sample interval over which the argument turns more than this is bisected, rad.
const SPLIT_RAD: f64 = 0.5;
/// Deepest bisection of one sample interval; reaching it means a root on the contour.
const MAX_SPLIT_DEPTH: u32 = 48;
/// The contour's shift left of the imaginary axis, relative to the loop's frequency scale.
const CONTOUR_SHIFT: f64 = 1e-8;
/// The lowest frequency scanned for crossings, relative to the loop's frequency scale.
const LOW_START: f64 = 1e-6;
/// `|F|` below this (it tends to 1 at high frequency) counts as a root on the contour.
const TINY: f64 = 1e-13;
/// A critical gain's stability is checked at most this factor beyond it.
const PROBE: f64 = 1.01;
/// Doublings tried when bounding a scan's end.
const MAX_DOUBLINGS: u32 = 1100;
/// Bisection steps refining a crossing.
const BISECTIONS: u32 = 200;

/// One joint's delayed feedback loop, linearised about a posture (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DelayedLoop {
    /// Effective inertia of everything the joint moves, about the joint, kg m^2 (> 0).
    pub inertia_kg_m2: f64,
    /// Intrinsic (undelayed) viscous damping, N m s/rad.
    pub damping_nm_s_per_rad: f64,
    /// Intrinsic (undelayed) stiffness, N m/rad.
    pub stiffness_nm_per_rad: f64,
    /// Gravitational toppling stiffness: gravity's torque per radian of deviation, N m/rad
    /// (positive destabilises).
    pub gravity_stiffness_nm_per_rad: f64,
    /// Delayed feedback's proportional gain, N m/rad.
    pub kp_nm_per_rad: f64,
    /// Delayed feedback's derivative gain, N m s/rad.
    pub kd_nm_s_per_rad: f64,
    /// Delayed feedback's integral gain, N m/(rad s) (0: none).
    pub ki_nm_per_rad_s: f64,
    /// Feedback delay, s (>= 0).
    pub delay_s: f64,
}

/// The stability margins of a [`DelayedLoop`] at its nominal gains.
///
/// The margins (`gain_margin`, `gain_margin_lower`, `phase_margin_deg`, `crossover_rad_s`,
/// `delay_margin_s`) are measured from a stable nominal loop; all are `None` when it is not
/// stable.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Margins {
    /// The factor on all feedback gains (kp, kd, ki together) above which the loop goes unstable
    /// (> 1); `None` if it does not within [`MAX_GAIN_FACTOR`].
    pub gain_margin: Option<f64>,
    /// The factor on all feedback gains below which the loop goes unstable (in (0, 1)): too
    /// little gain cannot hold gravity; `None` if it stays stable down to
    /// `1/MAX_GAIN_FACTOR`. The loop is stable for factors strictly between the two.
    pub gain_margin_lower: Option<f64>,
    /// The extra phase lag, in [0°, 360°), that brings the open loop to -1 at
    /// [`Margins::crossover_rad_s`]; `None` without a crossover.
    pub phase_margin_deg: Option<f64>,
    /// The gain crossover (`|L(jω)| = 1`) that limits the delay margin, rad/s.
    pub crossover_rad_s: Option<f64>,
    /// The extra delay the loop tolerates (phase margin over crossover frequency), s; `None`
    /// without a crossover (no delay destabilises it).
    pub delay_margin_s: Option<f64>,
    /// Whether the closed loop at the nominal gains is asymptotically stable (every
    /// characteristic root left of the imaginary axis).
    pub stable: bool,
    /// Open-loop poles (roots of `D`) on or right of the imaginary axis: `P` of the Nyquist
    /// criterion.
    pub open_loop_unstable_poles: usize,
    /// Closed-loop characteristic roots on or right of the imaginary axis at the nominal gains.
    pub closed_loop_unstable_roots: usize,
}

/// What is wrong with a [`DelayedLoop`] or a call on it.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum MarginError {
    /// The inertia is not finite and positive.
    #[error("inertia_kg_m2 must be finite and positive, got {0}")]
    Inertia(f64),
    /// The delay is not finite and non-negative.
    #[error("delay_s must be finite and non-negative, got {0}")]
    Delay(f64),
    /// A field or argument that must be finite is not.
    #[error("{field} must be finite, got {value}")]
    NotFinite {
        /// The field or argument.
        field: &'static str,
        /// Its value.
        value: f64,
    },
    /// The simulation step is not finite and positive.
    #[error("dt_s must be finite and positive, got {0}")]
    Step(f64),
    /// The simulation's duration is not finite and non-negative.
    #[error("duration_s must be finite and non-negative, got {0}")]
    Duration(f64),
    /// The simulation would take too many steps.
    #[error("duration_s / dt_s is {steps} steps, over the limit of {limit}")]
    TooManySteps {
        /// The steps asked for.
        steps: f64,
        /// [`MAX_SIMULATION_STEPS`].
        limit: usize,
    },
    /// A frequency scan would be too long: gains or delay far out of scale with the inertia.
    #[error("the frequency scan would have to reach {frequency_rad_s} rad/s, over {limit} samples")]
    ScanTooLong {
        /// Where the scan would have to end, rad/s.
        frequency_rad_s: f64,
        /// [`MAX_SCAN_SAMPLES`].
        limit: usize,
    },
    /// The characteristic function overflowed during a scan.
    #[error("the characteristic function is not finite at {frequency_rad_s} rad/s")]
    Overflow {
        /// Where, rad/s.
        frequency_rad_s: f64,
    },
}

impl DelayedLoop {
    /// Checks that every field is finite, the inertia positive and the delay non-negative.
    pub fn validate(&self) -> Result<(), MarginError> {
        if !(self.inertia_kg_m2.is_finite() && self.inertia_kg_m2 > 0.0) {
            return Err(MarginError::Inertia(self.inertia_kg_m2));
        }
        if !(self.delay_s.is_finite() && self.delay_s >= 0.0) {
            return Err(MarginError::Delay(self.delay_s));
        }
        let fields = [
            ("damping_nm_s_per_rad", self.damping_nm_s_per_rad),
            ("stiffness_nm_per_rad", self.stiffness_nm_per_rad),
            (
                "gravity_stiffness_nm_per_rad",
                self.gravity_stiffness_nm_per_rad,
            ),
            ("kp_nm_per_rad", self.kp_nm_per_rad),
            ("kd_nm_s_per_rad", self.kd_nm_s_per_rad),
            ("ki_nm_per_rad_s", self.ki_nm_per_rad_s),
        ];
        match fields.into_iter().find(|(_, value)| !value.is_finite()) {
            Some((field, value)) => Err(MarginError::NotFinite { field, value }),
            None => Ok(()),
        }
    }

    /// The loop's stability and margins at its nominal gains (see the module docs for the
    /// method).
    pub fn margins(&self) -> Result<Margins, MarginError> {
        self.validate()?;
        let ch = Characteristic::new(self)?;
        let open = ch.count(0.0)?;
        let nominal = ch.count(1.0)?;
        let mut margins = Margins {
            gain_margin: None,
            gain_margin_lower: None,
            phase_margin_deg: None,
            crossover_rad_s: None,
            delay_margin_s: None,
            stable: nominal.is_stable(),
            open_loop_unstable_poles: open.roots,
            closed_loop_unstable_roots: nominal.roots,
        };
        if !margins.stable {
            return Ok(margins);
        }
        let critical = ch.critical_gains()?;
        margins.gain_margin = ch.upper_limit(&critical)?;
        margins.gain_margin_lower = ch.lower_limit(&critical)?;
        if let Some((crossover_rad_s, lag_rad)) = ch.delay_limit()? {
            margins.crossover_rad_s = Some(crossover_rad_s);
            margins.phase_margin_deg = Some(lag_rad.to_degrees());
            margins.delay_margin_s = Some(lag_rad / crossover_rad_s);
        }
        Ok(margins)
    }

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

/// A root count along the contour.
#[derive(Debug, Clone, Copy)]
struct Count {
    /// Roots right of the contour.
    roots: usize,
    /// A root on (or numerically at) the contour was met.
    on_contour: bool,
}

impl Count {
    fn is_stable(self) -> bool {
        self.roots == 0 && !self.on_contour
    }
}

/// The characteristic quasi-polynomial `D(s) + g e^(-sd) N(s)`.
struct Characteristic {
    /// `D`'s coefficients, lowest power first; degree `n`, leading coefficient the inertia.
    den: [f64; 4],
    /// `N`'s coefficients, lowest power first (degree below `n`).
    num: [f64; 4],
    /// `D`'s degree (2, or 3 with an integral gain).
    n: usize,
    /// The delay, s.
    delay_s: f64,
    /// The loop's frequency scale, rad/s (> 0).
    scale: f64,
}

type C = Complex<f64>;

fn poly(coefs: &[f64], s: C) -> C {
    coefs
        .iter()
        .rev()
        .fold(C::new(0.0, 0.0), |acc, &c| acc * s + c)
}

/// Coefficient magnitudes as a polynomial in `x`.
fn abs_poly(coefs: &[f64], x: f64) -> f64 {
    coefs.iter().rev().fold(0.0, |acc, c| acc * x + c.abs())
}

/// Bisects a sign change of `f` in `[a, b]`, where `f(a)` has the sign `positive_at_a`.
fn bisect(f: impl Fn(f64) -> f64, mut a: f64, mut b: f64, positive_at_a: bool) -> f64 {
    for _ in 0..BISECTIONS {
        let mid = 0.5 * (a + b);
        if mid <= a || mid >= b {
            break;
        }
        if (f(mid) > 0.0) == positive_at_a {
            a = mid;
        } else {
            b = mid;
        }
    }
    0.5 * (a + b)
}

impl Characteristic {
    fn new(l: &DelayedLoop) -> Result<Self, MarginError> {
        let k = l.stiffness_nm_per_rad - l.gravity_stiffness_nm_per_rad;
        let (i, c) = (l.inertia_kg_m2, l.damping_nm_s_per_rad);
        let (kp, kd, ki) = (l.kp_nm_per_rad, l.kd_nm_s_per_rad, l.ki_nm_per_rad_s);
        let (den, num, n) = if ki == 0.0 {
            ([k, c, i, 0.0], [kp, kd, 0.0, 0.0], 2)
        } else {
            ([0.0, k, c, i], [ki, kp, kd, 0.0], 3)
        };
        let scale = [
            (k.abs() / i).sqrt(),
            c.abs() / i,
            (kp.abs() / i).sqrt(),
            kd.abs() / i,
            (ki.abs() / i).cbrt(),
        ]
        .into_iter()
        .fold(0.0, f64::max);
        let scale = if scale > 0.0 { scale } else { 1.0 };
        if !scale.is_finite() {
            return Err(MarginError::ScanTooLong {
                frequency_rad_s: scale,
                limit: MAX_SCAN_SAMPLES,
            });
        }
        Ok(Self {
            den,
            num,
            n,
            delay_s: l.delay_s,
            scale,
        })
    }

    fn inertia(&self) -> f64 {
        self.den[self.n]
    }

    fn low(&self) -> f64 {
        LOW_START * self.scale
    }

    /// The next sample after `w`.
    fn next(&self, w: f64) -> f64 {
        let step = LOG_STEP * w.max(self.low());
        let step = if self.delay_s > 0.0 {
            step.min(DELAY_STEP_RAD / self.delay_s)
        } else {
            step
        };
        w + step
    }

    /// Errors if a scan up to `end` would take too many samples.
    fn check_samples(&self, end: f64) -> Result<(), MarginError> {
        let samples = 1.0 / LOG_STEP
            + (end / self.low()).max(1.0).ln() / LOG_STEP.ln_1p()
            + end * self.delay_s / DELAY_STEP_RAD;
        if end.is_finite() && samples <= MAX_SCAN_SAMPLES as f64 {
            Ok(())
        } else {
            Err(MarginError::ScanTooLong {
                frequency_rad_s: end,
                limit: MAX_SCAN_SAMPLES,
            })
        }
    }

    /// The first doubling of the frequency scale at which `done` holds (it then holds above).
    fn doubling(&self, done: impl Fn(f64) -> bool) -> Result<f64, MarginError> {
        let mut w = self.scale;
        for _ in 0..MAX_DOUBLINGS {
            if done(w) {
                self.check_samples(w)?;
                return Ok(w);
            }
            w *= 2.0;
        }
        Err(MarginError::ScanTooLong {
            frequency_rad_s: w,
            limit: MAX_SCAN_SAMPLES,
        })
    }

    /// Above the returned frequency `gain |N(jω)| < |D(jω)|`.
    fn small_loop_above(&self, gain: f64) -> Result<f64, MarginError> {
        let n = self.n;
        self.doubling(|w| {
            let lower_d = self.inertia() * w.powi(n as i32) - abs_poly(&self.den[..n], w);
            gain * abs_poly(&self.num[..n], w) < lower_d
        })
    }

    /// `Q(s) / (I (s + a)ⁿ)` at `s = -ε + jω`.
    fn normalised(&self, gain: f64, w: f64) -> Result<C, MarginError> {
        let s = C::new(-CONTOUR_SHIFT * self.scale, w);
        let q = poly(&self.den, s) + (-s * self.delay_s).exp() * poly(&self.num, s) * gain;
        let f = q / ((s + self.scale).powi(self.n as i32) * self.inertia());
        if f.re.is_finite() && f.im.is_finite() {
            Ok(f)
        } else {
            Err(MarginError::Overflow { frequency_rad_s: w })
        }
    }

    /// Above the returned frequency `|F - 1| <= 1/4` on the contour.
    fn tail(&self, gain: f64) -> Result<f64, MarginError> {
        let (n, a, eps) = (self.n, self.scale, CONTOUR_SHIFT * self.scale);
        let binomial: [f64; 4] = if n == 2 {
            [a * a, 2.0 * a, 1.0, 0.0]
        } else {
            [a * a * a, 3.0 * a * a, 3.0 * a, 1.0]
        };
        let rest: [f64; 4] = std::array::from_fn(|j| self.den[j] / self.inertia() - binomial[j]);
        let delay_gain = gain.abs() * (eps * self.delay_s).exp() / self.inertia();
        self.doubling(|w| {
            let x = w + eps;
            let bound = (abs_poly(&rest[..n], x) + delay_gain * abs_poly(&self.num[..n], x))
                / w.powi(n as i32);
            bound <= 0.25
        })
    }

    /// The roots right of the contour for the gain factor `gain`.
    fn count(&self, gain: f64) -> Result<Count, MarginError> {
        let end = self.tail(gain)?;
        let mut on_contour = false;
        let mut prev = self.sample(gain, 0.0, &mut on_contour)?;
        let start = prev.arg();
        let (mut phase, mut w) = (start, 0.0);
        while w < end {
            let next = self.next(w).min(end);
            let value = self.sample(gain, next, &mut on_contour)?;
            phase += self.turn(gain, (w, prev), (next, value), 0, &mut on_contour)?;
            (w, prev) = (next, value);
        }
        let turns = (phase / (2.0 * PI)).round();
        let roots = ((start - 2.0 * PI * turns) / PI).round();
        // A count is a small whole number; a negative one would be a failed scan.
        #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
        let count = Count {
            roots: roots.max(0.0) as usize,
            on_contour: on_contour || roots < 0.0,
        };
        Ok(count)
    }

    /// [`Characteristic::normalised`], flagging a root at the contour where it is tiny.
    fn sample(&self, gain: f64, w: f64, on_contour: &mut bool) -> Result<C, MarginError> {
        let f = self.normalised(gain, w)?;
        *on_contour |= f.norm() < TINY;
        Ok(f)
    }

    /// The argument's turn from `a` to `b` (frequency, value) along the contour, bisecting
    /// turns over [`SPLIT_RAD`]; a turn still that fast when bisected to [`MAX_SPLIT_DEPTH`]
    /// flags a root at the contour.
    fn turn(
        &self,
        gain: f64,
        a: (f64, C),
        b: (f64, C),
        depth: u32,
        on_contour: &mut bool,
    ) -> Result<f64, MarginError> {
        let d = (b.1 * a.1.conj()).arg();
        if d.abs() <= SPLIT_RAD {
            return Ok(d);
        }
        let mid = 0.5 * (a.0 + b.0);
        if depth >= MAX_SPLIT_DEPTH || mid <= a.0 || mid >= b.0 {
            *on_contour = true;
            return Ok(d);
        }
        let m = (mid, self.sample(gain, mid, on_contour)?);
        Ok(self.turn(gain, a, m, depth + 1, on_contour)?
            + self.turn(gain, m, b, depth + 1, on_contour)?)
    }

    /// `D(jω) · conj(e^(-jωd) N(jω))`: real where `g L(jω)` can be -1.
    fn cross(&self, w: f64) -> C {
        let s = C::new(0.0, w);
        poly(&self.den, s) * ((-s * self.delay_s).exp() * poly(&self.num, s)).conj()
    }

    /// The gain factors, in range and sorted, at which a root is on the imaginary axis.
    fn critical_gains(&self) -> Result<Vec<f64>, MarginError> {
        let in_range =
            |g: f64| g.is_finite() && (1.0 / MAX_GAIN_FACTOR..=MAX_GAIN_FACTOR).contains(&g);
        let mut gains = Vec::new();
        if self.num[0] != 0.0 {
            gains.push(-self.den[0] / self.num[0]);
        }
        let end = self.small_loop_above(MAX_GAIN_FACTOR)?;
        let phi = |w: f64| self.cross(w).im;
        let mut w = self.low();
        let mut positive = phi(w) > 0.0;
        while w < end {
            let next = self.next(w).min(end);
            let now = phi(next) > 0.0;
            if now != positive {
                let root = bisect(phi, w, next, positive);
                let s = C::new(0.0, root);
                let n_norm = poly(&self.num, s).norm_sqr();
                gains.push(-self.cross(root).re / n_norm);
            }
            (w, positive) = (next, now);
        }
        gains.retain(|&g| in_range(g));
        gains.sort_by(f64::total_cmp);
        gains.dedup_by(|a, b| (*a - *b).abs() <= 1e-12 * b.abs());
        Ok(gains)
    }

    /// The first critical factor above 1 beyond which the loop is unstable.
    fn upper_limit(&self, critical: &[f64]) -> Result<Option<f64>, MarginError> {
        let above: Vec<f64> = critical.iter().copied().filter(|&g| g > 1.0).collect();
        for (i, &g) in above.iter().enumerate() {
            let factor = above
                .get(i + 1)
                .map_or(PROBE, |&next| (next / g).sqrt().min(PROBE));
            if !self.count(g * factor)?.is_stable() {
                return Ok(Some(g));
            }
        }
        Ok(None)
    }

    /// The first critical factor below 1 beneath which the loop is unstable.
    fn lower_limit(&self, critical: &[f64]) -> Result<Option<f64>, MarginError> {
        let below: Vec<f64> = critical
            .iter()
            .rev()
            .copied()
            .filter(|&g| g < 1.0)
            .collect();
        for (i, &g) in below.iter().enumerate() {
            let factor = below
                .get(i + 1)
                .map_or(PROBE, |&next| (g / next).sqrt().min(PROBE));
            if !self.count(g / factor)?.is_stable() {
                return Ok(Some(g));
            }
        }
        Ok(None)
    }

    /// The crossover limiting the delay margin and its extra phase lag to -1 (rad), if any.
    fn delay_limit(&self) -> Result<Option<(f64, f64)>, MarginError> {
        let end = self.small_loop_above(1.0)?;
        let psi = |w: f64| {
            let s = C::new(0.0, w);
            poly(&self.num, s).norm_sqr() - poly(&self.den, s).norm_sqr()
        };
        let mut best: Option<(f64, f64)> = None;
        let mut w = self.low();
        let mut positive = psi(w) > 0.0;
        while w < end {
            let next = w + LOG_STEP * w;
            let now = psi(next) > 0.0;
            if now != positive {
                let wc = bisect(psi, w, next, positive);
                let s = C::new(0.0, wc);
                let arg = (poly(&self.num, s) * poly(&self.den, s).conj()).arg();
                let lag = (PI + arg - wc * self.delay_s).rem_euclid(2.0 * PI);
                if best.is_none_or(|(bw, blag)| lag / wc < blag / bw) {
                    best = Some((wc, lag));
                }
            }
            (w, positive) = (next, now);
        }
        Ok(best)
    }
}
