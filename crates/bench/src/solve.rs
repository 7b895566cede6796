//! The one root finder of softleg: where a non-decreasing function of one variable crosses
//! zero inside a bracket.
//!
//! Every inversion of a monotonic model goes through [`increasing_root`]: the surrogate's
//! pressure from its air mass or its torque ([`crate::Actuator::state`],
//! [`crate::Actuator::equilibrium`]), and in `softleg-actuator` the plant's mass at a relief
//! pressure and its zero-torque mass on the nets. The function is given on a bracket
//! `[lo, hi]` (`lo <= hi`, not checked); what happens when the root is not inside it is chosen
//! with [`Ends`], and how the bracket closes with [`Method`]:
//!
//! * [`Method::bisection`]: exactly `halvings` evaluations at the bracket's midpoint
//!   `0.5 * (lo + hi)`; `f(mid) > 0` moves `hi`, anything else (zero, NaN) moves `lo`. The answer
//!   is the midpoint of the last bracket, within `(hi - lo) / 2^(halvings + 1)` of the root.
//!   It never fails to converge.
//! * [`Method::newton`]: Newton's method from the bracket's midpoint, with the bracket kept up
//!   to date from the sign of each value (`f < 0` moves `lo`, anything else `hi`), falling back
//!   to the midpoint whenever the slope is not positive or a step would leave the bracket. It
//!   returns `x` at once if `f(x) == 0`, and otherwise the next iterate as soon as the step or
//!   the bracket is within `tolerance * (1 + |x|)` (relative for `|x| > 1`, absolute below);
//!   after `max_iterations` evaluations without that, [`SolveError::NoConvergence`].
//! * [`Method::illinois`]: regula falsi (the secant through the bracket's ends) with the
//!   Illinois rule (an end kept twice in a row has its value halved, so both ends close in),
//!   for a smooth function whose derivative is not at hand: a few evaluations where bisection
//!   takes tens. An iterate off the open bracket is replaced by the midpoint. It returns `x`
//!   at once if `f(x) == 0`, and otherwise as soon as the bracket or the step is within
//!   `tolerance` (absolute); after `max_iterations` evaluations without that,
//!   [`SolveError::NoConvergence`].
//!
//! ```
//! use softleg_bench::solve::{Ends, Method, increasing_root};
//! // x^3 = 2 on [0, 2].
//! let f = |x: f64| Ok::<f64, std::convert::Infallible>(x * x * x - 2.0);
//! let x = increasing_root(f, [0.0, 2.0], Ends::Refuse, Method::newton(|x| 3.0 * x * x, 1e-12, 200))?;
//! assert!((x - 2f64.cbrt()).abs() < 1e-12);
//! let x = increasing_root(f, [0.0, 2.0], Ends::Refuse, Method::bisection(60))?;
//! assert!((x - 2f64.cbrt()).abs() < 1e-15);
//! let x = increasing_root(f, [0.0, 2.0], Ends::Refuse, Method::illinois(1e-12, 100))?;
//! assert!((x - 2f64.cbrt()).abs() < 1e-12);
//! # Ok::<(), softleg_bench::solve::SolveError<std::convert::Infallible>>(())
//! ```

/// What the finder does when the root is not inside the bracket. Both ends are evaluated
/// first (`f(lo)`, then `f(hi)`), before any iteration.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Ends {
    /// An error when the ends' signs exclude a root: [`SolveError::Decreasing`] if
    /// `f(lo) > f(hi)`, else [`SolveError::RootBelow`] if `f(lo) > 0`, else
    /// [`SolveError::RootAbove`] if `f(hi) < 0`. An end where `f` is exactly zero is inside.
    Refuse,
    /// The nearer end when the root is at or beyond it: `lo` if `f(lo) >= 0`, else `hi` if
    /// `f(hi) <= 0`. Only the ends' signs are looked at, so a decreasing function is not told
    /// from a root below the bracket (both return `lo`).
    Clamp,
}

/// How the finder closes the bracket, and when it stops (see the [module](self) notes).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Method<D = fn(f64) -> f64> {
    /// A fixed number of halvings.
    Bisection {
        /// Evaluations of the function at the bracket's midpoint.
        halvings: u32,
    },
    /// Newton's method, safeguarded by bisection.
    Newton {
        /// The function's derivative.
        slope: D,
        /// Stop when the step or the bracket is within `tolerance * (1 + |x|)`.
        tolerance: f64,
        /// Evaluations before [`SolveError::NoConvergence`].
        max_iterations: u32,
    },
    /// Regula falsi with the Illinois rule.
    Illinois {
        /// Stop when the bracket or the step is within this (absolute).
        tolerance: f64,
        /// Evaluations before [`SolveError::NoConvergence`].
        max_iterations: u32,
    },
}

impl Method {
    /// Bisection with `halvings` evaluations.
    pub const fn bisection(halvings: u32) -> Method {
        Method::Bisection { halvings }
    }

    /// Regula falsi with the Illinois rule, to an absolute `tolerance`, within
    /// `max_iterations` evaluations.
    pub const fn illinois(tolerance: f64, max_iterations: u32) -> Method {
        Method::Illinois {
            tolerance,
            max_iterations,
        }
    }
}

impl<D: FnMut(f64) -> f64> Method<D> {
    /// Newton's method with this derivative, tolerance and evaluation budget.
    pub fn newton(slope: D, tolerance: f64, max_iterations: u32) -> Method<D> {
        Method::Newton {
            slope,
            tolerance,
            max_iterations,
        }
    }
}

/// Why [`increasing_root`] found no root. `E` is the error of the function itself.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SolveError<E> {
    /// Under [`Ends::Refuse`]: `f(lo) > 0`, so the root lies below the bracket.
    #[error("the root is below the bracket: f({lo}) = {f_lo} > 0")]
    RootBelow {
        /// Lower end.
        lo: f64,
        /// The function there.
        f_lo: f64,
    },
    /// Under [`Ends::Refuse`]: `f(hi) < 0`, so the root lies above the bracket.
    #[error("the root is above the bracket: f({hi}) = {f_hi} < 0")]
    RootAbove {
        /// Upper end.
        hi: f64,
        /// The function there.
        f_hi: f64,
    },
    /// Under [`Ends::Refuse`]: `f(lo) > f(hi)`, so the function is not non-decreasing.
    #[error("the function decreases over the bracket: f({lo}) = {f_lo} > f({hi}) = {f_hi}")]
    Decreasing {
        /// Lower end.
        lo: f64,
        /// The function there.
        f_lo: f64,
        /// Upper end.
        hi: f64,
        /// The function there.
        f_hi: f64,
    },
    /// Under [`Method::Newton`]: the budget ran out before the tolerance was met.
    #[error("no convergence in {iterations} iterations; the bracket closed to [{lo}, {hi}]")]
    NoConvergence {
        /// Lower end of the last bracket.
        lo: f64,
        /// Upper end of the last bracket.
        hi: f64,
        /// Evaluations made.
        iterations: u32,
    },
    /// The function itself failed.
    #[error("{0}")]
    Function(E),
}

/// The root of the non-decreasing `f` in the bracket `[lo, hi]`, by `method`, with the ends
/// treated as `ends` says. `f` is evaluated at the ends first, then at the method's iterates;
/// its first error is returned as [`SolveError::Function`].
pub fn increasing_root<E, D: FnMut(f64) -> f64>(
    mut f: impl FnMut(f64) -> Result<f64, E>,
    [mut lo, mut hi]: [f64; 2],
    ends: Ends,
    method: Method<D>,
) -> Result<f64, SolveError<E>> {
    let mut f = move |x: f64| f(x).map_err(SolveError::Function);
    let (f_lo, f_hi) = (f(lo)?, f(hi)?);
    match ends {
        Ends::Refuse if f_lo > f_hi => {
            return Err(SolveError::Decreasing { lo, f_lo, hi, f_hi });
        }
        Ends::Refuse if f_lo > 0.0 => return Err(SolveError::RootBelow { lo, f_lo }),
        Ends::Refuse if f_hi < 0.0 => return Err(SolveError::RootAbove { hi, f_hi }),
        Ends::Clamp if f_lo >= 0.0 => return Ok(lo),
        Ends::Clamp if f_hi <= 0.0 => return Ok(hi),
        Ends::Refuse | Ends::Clamp => {}
    }
    match method {
        Method::Bisection { halvings } => {
            for _ in 0..halvings {
                let mid = 0.5 * (lo + hi);
                if f(mid)? > 0.0 {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            Ok(0.5 * (lo + hi))
        }
        Method::Newton {
            mut slope,
            tolerance,
            max_iterations,
        } => {
            let mut x = 0.5 * (lo + hi);
            for _ in 0..max_iterations {
                let fx = f(x)?;
                if fx == 0.0 {
                    return Ok(x);
                }
                if fx < 0.0 {
                    lo = x
                } else {
                    hi = x
                }
                let s = slope(x);
                let newton = x - fx / s;
                let next = if s > 0.0 && newton > lo && newton < hi {
                    newton
                } else {
                    0.5 * (lo + hi)
                };
                let close = tolerance * (1.0 + x.abs());
                if (next - x).abs() <= close || hi - lo <= close {
                    return Ok(next);
                }
                x = next;
            }
            Err(SolveError::NoConvergence {
                lo,
                hi,
                iterations: max_iterations,
            })
        }
        Method::Illinois {
            tolerance,
            max_iterations,
        } => illinois(f, [lo, hi], [f_lo, f_hi], tolerance, max_iterations),
    }
}

/// [`Method::Illinois`] from a bracket whose ends' values are known (`f_lo < 0 < f_hi` once the
/// ends have been checked).
fn illinois<E>(
    mut f: impl FnMut(f64) -> Result<f64, SolveError<E>>,
    [mut lo, mut hi]: [f64; 2],
    [mut f_lo, mut f_hi]: [f64; 2],
    tolerance: f64,
    max_iterations: u32,
) -> Result<f64, SolveError<E>> {
    // Which end the last iterate replaced: -1 the lower, +1 the upper, 0 none yet.
    let mut last_side = 0i8;
    let mut previous = f64::NAN;
    for _ in 0..max_iterations {
        let secant = (lo * f_hi - hi * f_lo) / (f_hi - f_lo);
        let x = if secant > lo && secant < hi {
            secant
        } else {
            0.5 * (lo + hi)
        };
        let fx = f(x)?;
        if fx == 0.0 {
            return Ok(x);
        }
        if fx < 0.0 {
            (lo, f_lo) = (x, fx);
            if last_side == -1 {
                f_hi *= 0.5;
            }
            last_side = -1;
        } else {
            (hi, f_hi) = (x, fx);
            if last_side == 1 {
                f_lo *= 0.5;
            }
            last_side = 1;
        }
        if hi - lo <= tolerance || (x - previous).abs() <= tolerance {
            return Ok(x);
        }
        previous = x;
    }
    Err(SolveError::NoConvergence {
        lo,
        hi,
        iterations: max_iterations,
    })
}
