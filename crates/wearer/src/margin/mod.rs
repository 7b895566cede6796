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

mod characteristic;
mod delayed_loop;
mod simulate;

pub use delayed_loop::{
    DelayedLoop, MAX_GAIN_FACTOR, MAX_SCAN_SAMPLES, MAX_SIMULATION_STEPS, MarginError,
};

use characteristic::Characteristic;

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

impl DelayedLoop {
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
}
