//! The characteristic quasi-polynomial of a [`DelayedLoop`]: its roots right of the imaginary
//! axis counted by the argument principle, the critical gain factors where a root crosses the
//! axis, and the crossovers that set the delay margin (see the parent module's docs).

use std::f64::consts::PI;

use nalgebra::Complex;

use super::delayed_loop::{DelayedLoop, MAX_GAIN_FACTOR, MAX_SCAN_SAMPLES, MarginError};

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

/// A root count along the contour.
#[derive(Debug, Clone, Copy)]
pub(super) struct Count {
    /// Roots right of the contour.
    pub(super) roots: usize,
    /// A root on (or numerically at) the contour was met.
    on_contour: bool,
}

impl Count {
    pub(super) fn is_stable(self) -> bool {
        self.roots == 0 && !self.on_contour
    }
}

/// The characteristic quasi-polynomial `D(s) + g e^(-sd) N(s)`.
pub(super) struct Characteristic {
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
    pub(super) fn new(l: &DelayedLoop) -> Result<Self, MarginError> {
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
    pub(super) fn count(&self, gain: f64) -> Result<Count, MarginError> {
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
    pub(super) fn critical_gains(&self) -> Result<Vec<f64>, MarginError> {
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
    pub(super) fn upper_limit(&self, critical: &[f64]) -> Result<Option<f64>, MarginError> {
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
    pub(super) fn lower_limit(&self, critical: &[f64]) -> Result<Option<f64>, MarginError> {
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
    pub(super) fn delay_limit(&self) -> Result<Option<(f64, f64)>, MarginError> {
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
