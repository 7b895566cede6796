//! Online identification of the valve's dead time from what the control box knows: the flows it
//! commanded and its flow meter's mean over each control period.
//!
//! A command `u_j` issued at `t_j = j T` holds until the next one. Under a pure dead time
//! `d = (n + f) T` (`n` whole periods, `0 <= f <= 1`), the meter's mean over the period that
//! ends at `t_k` is exactly
//!
//! ```text
//! y_k = (1 - f) u_(k-1-n) + f u_(k-2-n),
//! ```
//!
//! the command sequence interpolated linearly at the lag `1 + d/T`: the sub-period part of the
//! dead time is in the data. For each whole lag `n` (one *cell*) the squared error of this
//! prediction is a quadratic in `f`, so three exponentially forgetting sums per cell hold all the
//! window's evidence, and the best `f` of a cell is exact. The estimate is the best cell's
//! `(n + f) T`. Samples that cannot show the command at the meter are left out: where the caller
//! says so (the relief valve open, the bag at its top or empty), and from a cell, where one of
//! its two commands was at the valve's limit (cells are then compared by their mean error).
//! Each period the identifier reports its estimate and a confidence: one minus the ratio of its
//! fit to the best rival's, a rival being the dead time one period either side or any cell two
//! or more periods away (a loop that chatters repeats its commands with the period of a lag, and
//! then fits several). Below [`IdentifierConfig::min_confidence`], or without enough movement in the commands, it keeps
//! its last confident estimate (at first its prior).
//!
//! With `per_direction`, samples whose window commands only inflation (or only venting) feed
//! an inflating (venting) bank of their own; windows that mix the two are left out of both.

use std::collections::VecDeque;

use crate::valve::{DeadTimes, FlowDirection};

/// The least (forgotten) weight of samples a cell needs before its error is compared: about five
/// periods' worth.
const MIN_WEIGHT: f64 = 5.0;

/// The identifier's settings, SI.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IdentifierConfig {
    /// The control period: the spacing of the commands and of the meter's means, s.
    pub period_s: f64,
    /// The longest dead time it considers, s.
    pub max_delay_s: f64,
    /// The forgetting time constant of its evidence, s.
    pub window_s: f64,
    /// One estimate per flow direction.
    pub per_direction: bool,
    /// What it reports until it has a confident estimate (the box's assumed dead time), s.
    pub prior: DeadTimes,
    /// The confidence an estimate needs to be taken, 0..1.
    pub min_confidence: f64,
    /// The flow meter's noise, m^3/s (sd of one period's mean): the commands' movement in the
    /// window must stand well above it.
    pub noise_m3_s: f64,
}

impl IdentifierConfig {
    /// Defaults for a control period: dead times up to 0.6 s, a 0.5 s window, one estimate for
    /// both directions, a prior of 0.2 s, confidence 0.5, the bench's flow meter noise.
    pub fn for_period(period_s: f64) -> IdentifierConfig {
        IdentifierConfig {
            period_s,
            max_delay_s: 0.6,
            window_s: 0.5,
            per_direction: false,
            prior: DeadTimes::both(0.2),
            min_confidence: 0.5,
            noise_m3_s: 5e-6,
        }
    }
}

/// One flow direction's (or both directions') evidence: per cell `n`, the forgetting sums of
/// `(y - a)^2`, `(y - a)(b - a)` and `(b - a)^2` with `a = u_(k-1-n)`, `b = u_(k-2-n)`, and of
/// the samples' weights (a cell leaves out the samples whose `a` or `b` was saturated, so cells
/// are compared by their mean error).
#[derive(Debug, Clone)]
struct Bank {
    weight: Vec<f64>,
    s0: Vec<f64>,
    s1: Vec<f64>,
    s2: Vec<f64>,
    estimate_s: f64,
    confidence: f64,
}

impl Bank {
    fn new(cells: usize, prior_s: f64) -> Bank {
        Bank {
            weight: vec![0.0; cells],
            s0: vec![0.0; cells],
            s1: vec![0.0; cells],
            s2: vec![0.0; cells],
            estimate_s: prior_s,
            confidence: 0.0,
        }
    }

    fn decay(&mut self, keep: f64) {
        for s in [&mut self.weight, &mut self.s0, &mut self.s1, &mut self.s2] {
            s.iter_mut().for_each(|x| *x *= keep);
        }
    }

    /// The sample `y` with `commands[0] = u_(k-1)`, `commands[1] = u_(k-2)`, ...; a cell whose
    /// two commands include a saturated one leaves it out.
    fn add(&mut self, y: f64, commands: &VecDeque<f64>, saturated: &VecDeque<bool>) {
        for n in 0..self.s0.len() {
            if saturated[n] || saturated[n + 1] {
                continue;
            }
            let (a, b) = (commands[n], commands[n + 1]);
            self.weight[n] += 1.0;
            let (r, step) = (y - a, b - a);
            self.s0[n] += r * r;
            self.s1[n] += r * step;
            self.s2[n] += step * step;
        }
    }

    /// Cell `n`'s best fraction and its mean squared error (infinite without samples).
    fn best_in(&self, n: usize) -> (f64, f64) {
        let f = if self.s2[n] > 0.0 {
            (self.s1[n] / self.s2[n]).clamp(0.0, 1.0)
        } else {
            0.0
        };
        (f, self.error_at(n, f))
    }

    fn error_at(&self, n: usize, f: f64) -> f64 {
        if self.weight[n] < MIN_WEIGHT {
            return f64::INFINITY;
        }
        (self.s0[n] - 2.0 * f * self.s1[n] + f * f * self.s2[n]).max(0.0) / self.weight[n]
    }

    /// Re-estimates: the best cell, its confidence, and the estimate taken if it is confident
    /// and the commands moved enough (`min_movement`, as a mean squared step).
    fn update(&mut self, period_s: f64, min_confidence: f64, min_movement: f64) {
        let cells = self.s0.len();
        let Some((n, f, best)) = (0..cells)
            .map(|n| {
                let (f, e) = self.best_in(n);
                (n, f, e)
            })
            .min_by(|x, y| x.2.total_cmp(&y.2))
        else {
            return;
        };
        // The fit one period either side of the estimate, and the best fit of any cell two
        // or more periods away: a command that repeats with the period of a lag (a loop that
        // chatters) fits several lags, and the estimate is then no better than the others.
        let mut rival = f64::INFINITY;
        if n > 0 {
            rival = rival.min(self.error_at(n - 1, f));
        }
        if n + 1 < cells {
            rival = rival.min(self.error_at(n + 1, f));
        }
        for m in (0..cells).filter(|m| m.abs_diff(n) >= 2) {
            rival = rival.min(self.best_in(m).1);
        }
        self.confidence = if best.is_finite() && rival.is_finite() && rival > 0.0 {
            (1.0 - best / rival).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let movement = self.s2[n] / self.weight[n].max(MIN_WEIGHT);
        if best.is_finite() && self.confidence >= min_confidence && movement >= min_movement {
            self.estimate_s = (n as f64 + f) * period_s;
        }
    }
}

/// The identifier; see the module docs.
#[derive(Debug, Clone)]
pub struct DelayIdentifier {
    config: IdentifierConfig,
    /// The commands issued, newest first, and whether each was at the valve's limit.
    commands: VecDeque<f64>,
    saturated: VecDeque<bool>,
    /// One bank (both directions) or two (inflating, venting).
    banks: Vec<Bank>,
    keep: f64,
    /// Samples taken into a bank, and samples left out.
    used: u64,
    masked: u64,
}

impl DelayIdentifier {
    /// An identifier with no evidence yet, reporting its prior.
    pub fn new(config: IdentifierConfig) -> DelayIdentifier {
        let cells = (config.max_delay_s / config.period_s).ceil().max(1.0) as usize;
        let banks = if config.per_direction {
            vec![
                Bank::new(cells, config.prior.inflate_s),
                Bank::new(cells, config.prior.vent_s),
            ]
        } else {
            vec![Bank::new(cells, config.prior.inflate_s)]
        };
        DelayIdentifier {
            commands: VecDeque::with_capacity(cells + 2),
            saturated: VecDeque::with_capacity(cells + 2),
            banks,
            keep: (-config.period_s / config.window_s.max(1e-9)).exp(),
            used: 0,
            masked: 0,
            config,
        }
    }

    /// Its settings.
    pub fn config(&self) -> &IdentifierConfig {
        &self.config
    }

    /// Takes the command issued this period (after saturation) and whether it was at the
    /// valve's limit.
    pub fn note_command(&mut self, flow_m3_s: f64, saturated: bool) {
        let cells = self.banks[0].s0.len();
        self.commands.push_front(flow_m3_s);
        self.saturated.push_front(saturated);
        self.commands.truncate(cells + 1);
        self.saturated.truncate(cells + 1);
    }

    /// Takes the meter's mean over the period that ends now (`flow_m3_s`, before this
    /// period's command is noted); `usable` is false where the caller knows the command could
    /// not show at the meter. Then re-estimates.
    pub fn observe(&mut self, flow_m3_s: f64, usable: bool) {
        let keep = self.keep;
        self.banks.iter_mut().for_each(|b| b.decay(keep));
        let cells = self.banks[0].s0.len();
        let full = self.commands.len() == cells + 1;
        let clean = usable && full && flow_m3_s.is_finite();
        let bank = if !clean {
            None
        } else if self.config.per_direction {
            self.direction_of_window().map(|d| match d {
                FlowDirection::Inflate => 0,
                FlowDirection::Vent => 1,
            })
        } else {
            Some(0)
        };
        match bank {
            Some(i) => {
                self.banks[i].add(flow_m3_s, &self.commands, &self.saturated);
                self.used += 1;
            }
            None => self.masked += 1,
        }
        // The commands' steps in the window must stand above the meter's noise: a mean
        // squared step of at least the noise's variance.
        let sd = self.config.noise_m3_s.max(1e-12);
        let min_movement = sd * sd;
        let (period, min_confidence) = (self.config.period_s, self.config.min_confidence);
        self.banks
            .iter_mut()
            .for_each(|b| b.update(period, min_confidence, min_movement));
    }

    /// The one direction the window's commands move air in, if they move it in one only.
    fn direction_of_window(&self) -> Option<FlowDirection> {
        let inflates = self.commands.iter().any(|&u| u > 0.0);
        let vents = self.commands.iter().any(|&u| u < 0.0);
        match (inflates, vents) {
            (true, false) => Some(FlowDirection::Inflate),
            (false, true) => Some(FlowDirection::Vent),
            _ => None,
        }
    }

    /// A figure of each bank as one per direction (the same both ways with one bank).
    fn per_direction(&self, figure: impl Fn(&Bank) -> f64, none: f64) -> DeadTimes {
        match self.banks.as_slice() {
            [both] => DeadTimes::both(figure(both)),
            [inflate, vent, ..] => DeadTimes {
                inflate_s: figure(inflate),
                vent_s: figure(vent),
            },
            [] => DeadTimes::both(none),
        }
    }

    /// The dead times it reports now, s (the same both ways without `per_direction`).
    pub fn estimate(&self) -> DeadTimes {
        self.per_direction(|b| b.estimate_s, self.config.prior.inflate_s)
    }

    /// Its confidence now, per direction (0..1).
    pub fn confidence(&self) -> DeadTimes {
        self.per_direction(|b| b.confidence, 0.0)
    }

    /// Samples taken as evidence so far, and samples left out.
    pub fn samples(&self) -> (u64, u64) {
        (self.used, self.masked)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use softleg_bench::rng::SeededRng;

    const T: f64 = 0.05;

    /// The meter's exact mean over each period of commands `u` delayed by `delay_s`, with the
    /// command in force from `(j) T` computed by integrating the delayed staircase finely.
    fn mean_flow(u: &[f64], k: usize, delay_s: f64) -> f64 {
        let steps = 1000;
        let (from, to) = ((k as f64 - 1.0) * T, k as f64 * T);
        (0..steps)
            .map(|s| {
                let t = from + (s as f64 + 0.5) * (to - from) / steps as f64 - delay_s;
                if t < 0.0 {
                    0.0
                } else {
                    u[((t / T).floor() as usize).min(u.len() - 1)]
                }
            })
            .sum::<f64>()
            / steps as f64
    }

    fn run(delay_s: f64, noise_sd: f64, seconds: f64) -> DelayIdentifier {
        let mut rng = SeededRng::new(3);
        let n = (seconds / T) as usize;
        // Smooth commands with steps, as a controller gives them, m^3/s.
        let u: Vec<f64> = (0..n)
            .map(|j| {
                let t = j as f64 * T;
                5e-4 * (1.7 * t).sin() + 3e-4 * (5.3 * t + 1.0).cos() + 1e-4 * rng.normal()
            })
            .collect();
        let mut id = DelayIdentifier::new(IdentifierConfig {
            noise_m3_s: noise_sd.max(1e-7),
            ..IdentifierConfig::for_period(T)
        });
        for k in 0..n {
            if k > 0 {
                let y = mean_flow(&u, k, delay_s) + noise_sd * rng.normal();
                id.observe(y, true);
            }
            id.note_command(u[k], false);
        }
        id
    }

    #[test]
    fn a_sub_period_dead_time_is_found_exactly_from_clean_data() {
        for delay in [0.0, 0.037, 0.137, 0.2, 0.3125, 0.55] {
            let id = run(delay, 0.0, 4.0);
            let found = id.estimate().inflate_s;
            // The meter's mean is sampled at 1000 points: the exact answer to its resolution.
            assert!((found - delay).abs() < 2e-4, "{delay} s found as {found} s");
            assert!(id.confidence().inflate_s > 0.9);
        }
    }

    #[test]
    fn the_meter_noise_of_the_bench_class_moves_it_a_few_milliseconds() {
        // The bench's flow meter: 0.005 dm^3/s of noise on a period's mean (5e-6 m^3/s), for
        // commands of a few tenths of a dm^3/s.
        for delay in [0.08, 0.23, 0.41] {
            let found = run(delay, 5e-6, 6.0).estimate().inflate_s;
            assert!((found - delay).abs() < 0.01, "{delay} s found as {found} s");
        }
    }

    #[test]
    fn without_movement_it_keeps_its_prior_and_says_it_is_unsure() {
        let mut id = DelayIdentifier::new(IdentifierConfig::for_period(T));
        for _ in 0..100 {
            id.observe(2e-4, true);
            id.note_command(2e-4, false);
        }
        assert_eq!(id.estimate(), DeadTimes::both(0.2));
        assert!(id.confidence().inflate_s < 0.5);
    }

    #[test]
    fn masked_and_saturated_samples_are_left_out() {
        // Moving commands whose readings the caller masks: nothing is learned.
        let mut id = DelayIdentifier::new(IdentifierConfig::for_period(T));
        for k in 0..80usize {
            id.observe(if k % 3 == 0 { 3e-4 } else { -1e-4 }, false);
            id.note_command(1e-4 * (k as f64).sin(), false);
        }
        assert_eq!(id.samples(), (0, 80));
        assert_eq!(id.estimate(), DeadTimes::both(0.2));
        // Commands always at the valve's limits (a bang-bang that would show any lag): every
        // cell leaves them out, and the prior stands.
        let mut id = DelayIdentifier::new(IdentifierConfig::for_period(T));
        // Pseudo-random signs (no period a wrong lag could match).
        let u = |k: usize| {
            if (k.wrapping_mul(2_654_435_761) >> 7).is_multiple_of(2) {
                1e-3
            } else {
                -1e-3
            }
        };
        for k in 0..80usize {
            if k > 0 {
                id.observe(if k >= 3 { u(k - 3) } else { 0.0 }, true);
            }
            id.note_command(u(k), true);
        }
        assert_eq!(id.estimate(), DeadTimes::both(0.2));
        assert_eq!(id.confidence(), DeadTimes::both(0.0));
        // The same commands unsaturated: the 0.1 s is found (lag 2 periods: y_k = u_(k-3)).
        let mut id = DelayIdentifier::new(IdentifierConfig::for_period(T));
        for k in 0..80usize {
            if k > 0 {
                id.observe(if k >= 3 { u(k - 3) } else { 0.0 }, true);
            }
            id.note_command(u(k), false);
        }
        assert!(
            (id.estimate().inflate_s - 0.1).abs() < 1e-9,
            "{:?}",
            id.estimate()
        );
    }

    #[test]
    fn each_direction_gets_its_own_dead_time() {
        // Inflate for 2 s, vent for 2 s, over and over; inflating lags 0.12 s, venting 0.31 s.
        let mut rng = SeededRng::new(5);
        let n = 400;
        let u: Vec<f64> = (0..n)
            .map(|j| {
                let t = j as f64 * T;
                let sign = if (t / 2.0).floor() as i64 % 2 == 0 {
                    1.0
                } else {
                    -1.0
                };
                sign * (3e-4 + 2e-4 * (4.1 * t).sin().abs() + 5e-5 * rng.normal().abs())
            })
            .collect();
        let delay_of = |j: usize| if u[j] > 0.0 { 0.12 } else { 0.31 };
        let mut id = DelayIdentifier::new(IdentifierConfig {
            per_direction: true,
            window_s: 2.0,
            ..IdentifierConfig::for_period(T)
        });
        for k in 0..n {
            if k > 0 {
                // The mean over the period: each command lasts from its own arrival (no
                // overtaking) to the next one's.
                let arrivals: Vec<f64> = (0..k).fold(Vec::new(), |mut a, j| {
                    let due = j as f64 * T + delay_of(j);
                    a.push(a.last().map_or(due, |&p: &f64| due.max(p)));
                    a
                });
                let (from, to) = ((k as f64 - 1.0) * T, k as f64 * T);
                let y: f64 = (0..k)
                    .map(|j| {
                        let end = arrivals.get(j + 1).copied().unwrap_or(f64::INFINITY);
                        let overlap = (end.min(to) - arrivals[j].max(from)).max(0.0);
                        u[j] * overlap
                    })
                    .sum::<f64>()
                    / T;
                id.observe(y, true);
            }
            id.note_command(u[k], false);
        }
        let found = id.estimate();
        assert!((found.inflate_s - 0.12).abs() < 0.005, "{found:?}");
        assert!((found.vent_s - 0.31).abs() < 0.005, "{found:?}");
    }
}
