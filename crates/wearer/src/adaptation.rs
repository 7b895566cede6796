//! Trial-to-trial adaptation: the feed-forward a person learns by repeating the same movement
//! with the same device.
//!
//! A person meets a force that repeats from one movement to the next first through their
//! feedback, late; over repetitions they learn to expect it, and the feedback's share falls
//! (Shadmehr & Mussa-Ivaldi 1994; Thoroughman & Shadmehr 2000). Here the expectation is a table
//! per joint over the movement's time, one entry per model period (0.05 s), which adds to the
//! internal model's feed-forward. After each trial it is updated from what the person's own
//! feedback did in that trial, by the two-state model of Smith, Ghazizadeh & Shadmehr (2006):
//!
//! ```text
//! e[k]        = Q(u_fb)[k + d]                      what the feedback had to add, d periods later
//! fast[k]    <- A_f fast[k] + B_f e[k]
//! slow[k]    <- A_s slow[k] + B_s e[k]
//! learned[k]  = fast[k] + slow[k]
//! ```
//!
//! - `u_fb` is the correction the feed-forwards left to the person in each period: its muscles'
//!   torque after the strength cut minus both feed-forwards, plus its tissue's spring and damper
//!   toward the intent (what the stretched muscles feel without delay). It is the signal of
//!   feedback-error learning (Kawato 1987): the person learns only from what their own muscles
//!   and tissue did. The device's torque is never read. (Without the tissue's part the learner
//!   carried 41 % of the device's push on the main job, against the model's 75 %.)
//! - `d` is the sensorimotor delay in periods: a push felt at `t` shows in the feedback at
//!   `t + delay`, so the correction belongs `d` periods earlier.
//! - `Q` is a Gaussian smoothing over [`LearningConfig::smoothing_periods`] (its standard
//!   deviation), the low-pass filter of iterative learning control that keeps a time-indexed
//!   learner from building up what the loop cannot follow, and from learning one trial's
//!   noise into the next (Bristow, Tharayil & Alleyne 2006, IEEE Control Systems 26(3)).
//!
//! Between entries the table is interpolated linearly, centred on each period.

/// Retention and learning rates of the two-state model, per trial.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LearningRates {
    /// Retention of the fast process (0..1).
    pub fast_retention: f64,
    /// Learning rate of the fast process.
    pub fast_rate: f64,
    /// Retention of the slow process (0..1).
    pub slow_retention: f64,
    /// Learning rate of the slow process.
    pub slow_rate: f64,
}

impl LearningRates {
    /// The two-state model's rates as fitted to force-field reaching in Smith, Ghazizadeh &
    /// Shadmehr (2006), PLoS Biol 4:e179: `A_f = 0.59`, `B_f = 0.21`, `A_s = 0.992`,
    /// `B_s = 0.02` (a fast process that learns a fifth of the error and keeps 59 % per trial,
    /// a slow one that learns 2 % and keeps 99.2 %).
    pub const SMITH_2006: LearningRates = LearningRates {
        fast_retention: 0.59,
        fast_rate: 0.21,
        slow_retention: 0.992,
        slow_rate: 0.02,
    };

    /// The slow process run `factor` times faster: retention `1 - factor (1 - A_s)`, rate
    /// `factor B_s`. Its share of a steady push at the fixed point, `B_s / (1 - A_s)`, is
    /// unchanged, so the habituated state is the same; the slow process gets there in
    /// `1/factor` of the trials (one trial stands for `factor` of the published model's). The
    /// fast process is kept: it settles within a few trials either way.
    pub fn compressed(self, factor: f64) -> LearningRates {
        LearningRates {
            slow_retention: 1.0 - factor * (1.0 - self.slow_retention),
            slow_rate: factor * self.slow_rate,
            ..self
        }
    }

    /// Both learning rates times `factor` (the retentions kept).
    pub fn with_rates_scaled(self, factor: f64) -> LearningRates {
        LearningRates {
            fast_rate: self.fast_rate * factor,
            slow_rate: self.slow_rate * factor,
            ..self
        }
    }

    /// The share of a steady disturbance the learned feed-forward carries once it has
    /// converged, if the feedback rejects the rest: `g / (1 + g)` with
    /// `g = B_f / (1 - A_f) + B_s / (1 - A_s)`.
    pub fn asymptotic_share(&self) -> f64 {
        let g = self.fast_rate / (1.0 - self.fast_retention)
            + self.slow_rate / (1.0 - self.slow_retention);
        g / (1.0 + g)
    }
}

/// How the person learns.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LearningConfig {
    /// The two-state model's rates.
    pub rates: LearningRates,
    /// Standard deviation of the Gaussian that smooths the feedback torque, periods (0: none).
    pub smoothing_periods: f64,
    /// How far ahead of a period its correction is read, periods (the sensorimotor delay).
    pub shift_periods: usize,
}

/// One joint's learned table: the fast and slow processes, one entry per period.
#[derive(Debug, Clone, PartialEq, Default)]
struct Table {
    fast: Vec<f64>,
    slow: Vec<f64>,
}

/// What a person has learned of a movement with a device: a feed-forward torque per joint over
/// the movement's time. A naive person's is zero everywhere.
#[derive(Debug, Clone, PartialEq)]
pub struct Adaptation {
    period_s: f64,
    tables: Vec<Table>,
    trials: u32,
}

/// What the person's feedback did in one trial: per joint, its mean torque in each period,
/// N m.
#[derive(Debug, Clone, PartialEq)]
pub struct TrialFeedback {
    /// The period, s.
    pub period_s: f64,
    /// Per joint (in the wearer's order), the feedback's mean torque per period, N m.
    pub feedback_nm: Vec<Vec<f64>>,
}

impl Adaptation {
    /// A person who has not practised: nothing learned, on `joints` joints.
    pub fn naive(period_s: f64, joints: usize) -> Adaptation {
        Adaptation {
            period_s,
            tables: vec![Table::default(); joints],
            trials: 0,
        }
    }

    /// Trials learned from so far.
    pub fn trials(&self) -> u32 {
        self.trials
    }

    /// The learned feed-forward on joint `joint` (in the wearer's order) at `time_s`, N m.
    pub fn feed_forward_nm(&self, joint: usize, time_s: f64) -> f64 {
        let Some(t) = self.tables.get(joint) else {
            return 0.0;
        };
        let n = t.fast.len();
        if n == 0 {
            return 0.0;
        }
        let value = |k: usize| t.fast[k] + t.slow[k];
        // Entries sit at the middle of their periods.
        let x = (time_s / self.period_s - 0.5).max(0.0);
        let k = x.floor() as usize;
        if k + 1 >= n {
            return value(n - 1);
        }
        let s = x - k as f64;
        value(k) * (1.0 - s) + value(k + 1) * s
    }

    /// The learned feed-forward on `joint` at each period's middle, N m.
    pub fn table_nm(&self, joint: usize) -> Vec<f64> {
        self.tables.get(joint).map_or_else(Vec::new, |t| {
            t.fast.iter().zip(&t.slow).map(|(f, s)| f + s).collect()
        })
    }

    /// What the person knows after one more trial in which their feedback did `felt`.
    pub fn learn(&self, felt: &TrialFeedback, config: &LearningConfig) -> Adaptation {
        let r = config.rates;
        let tables = felt
            .feedback_nm
            .iter()
            .enumerate()
            .map(|(j, u)| {
                let error = shifted(&smoothed(u, config.smoothing_periods), config.shift_periods);
                let old = self.tables.get(j).cloned().unwrap_or_default();
                let at = |v: &[f64], k: usize| v.get(k).copied().unwrap_or(0.0);
                Table {
                    fast: (0..error.len())
                        .map(|k| r.fast_retention * at(&old.fast, k) + r.fast_rate * error[k])
                        .collect(),
                    slow: (0..error.len())
                        .map(|k| r.slow_retention * at(&old.slow, k) + r.slow_rate * error[k])
                        .collect(),
                }
            })
            .collect();
        Adaptation {
            period_s: felt.period_s,
            tables,
            trials: self.trials + 1,
        }
    }
}

/// `u` smoothed by a Gaussian kernel of standard deviation `sigma` samples, truncated at three
/// of them and renormalised where it runs past the ends (`sigma` 0: `u` itself). A Gaussian has
/// no side lobes: what it passes keeps its sign, which a moving average's does not (its
/// second lobe flips the phase of what it lets through).
fn smoothed(u: &[f64], sigma: f64) -> Vec<f64> {
    if sigma <= 0.0 {
        return u.to_vec();
    }
    let reach = (3.0 * sigma).ceil() as usize;
    let weights: Vec<f64> = (0..=reach)
        .map(|d| (-0.5 * (d as f64 / sigma).powi(2)).exp())
        .collect();
    (0..u.len())
        .map(|k| {
            let (lo, hi) = (k.saturating_sub(reach), (k + reach + 1).min(u.len()));
            let (mut sum, mut weight) = (0.0, 0.0);
            for (j, value) in u.iter().enumerate().take(hi).skip(lo) {
                let w = weights[j.abs_diff(k)];
                sum += w * value;
                weight += w;
            }
            sum / weight
        })
        .collect()
}

/// `u` read `shift` samples ahead, its last value held past the end.
fn shifted(u: &[f64], shift: usize) -> Vec<f64> {
    let Some(&last) = u.last() else {
        return Vec::new();
    };
    (0..u.len())
        .map(|k| u.get(k + shift).copied().unwrap_or(last))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn config(rates: LearningRates) -> LearningConfig {
        LearningConfig {
            rates,
            smoothing_periods: 0.0,
            shift_periods: 0,
        }
    }

    #[test]
    fn the_two_state_model_converges_to_its_analytic_share_of_a_steady_push() {
        // A steady disturbance D the feedback rejects whole: what is left for it each trial is
        // D minus what was learned. The learned share tends to g / (1 + g).
        let rates = LearningRates::SMITH_2006;
        let disturbance = -10.0;
        let mut a = Adaptation::naive(0.05, 1);
        for _ in 0..2000 {
            let left = disturbance - a.feed_forward_nm(0, 0.0);
            let felt = TrialFeedback {
                period_s: 0.05,
                feedback_nm: vec![vec![left; 4]],
            };
            a = a.learn(&felt, &config(rates));
        }
        let share = a.feed_forward_nm(0, 0.1) / disturbance;
        let g = 0.21 / 0.41 + 0.02 / 0.008;
        assert!((share - g / (1.0 + g)).abs() < 1e-9, "{share}");
        assert!((rates.asymptotic_share() - g / (1.0 + g)).abs() < 1e-12);
        assert_eq!(a.trials(), 2000);
    }

    #[test]
    fn compressing_the_slow_process_keeps_its_fixed_point_and_gets_there_in_fewer_trials() {
        let published = LearningRates::SMITH_2006;
        let fast = published.compressed(5.0);
        assert!((fast.slow_retention - 0.96).abs() < 1e-12);
        assert!((fast.slow_rate - 0.1).abs() < 1e-12);
        assert!((fast.asymptotic_share() - published.asymptotic_share()).abs() < 1e-12);
        // A steady push rejected whole by feedback: trials to come within 5 % of the
        // fixed point's share.
        let trials_to_settle = |rates: LearningRates| {
            let target = rates.asymptotic_share();
            let mut a = Adaptation::naive(0.05, 1);
            (1..=10_000)
                .find(|_| {
                    let left = 1.0 - a.feed_forward_nm(0, 0.0);
                    let felt = TrialFeedback {
                        period_s: 0.05,
                        feedback_nm: vec![vec![left]],
                    };
                    a = a.learn(&felt, &config(rates));
                    a.feed_forward_nm(0, 0.0) >= 0.95 * target
                })
                .unwrap_or(10_000)
        };
        let (slow_n, fast_n) = (trials_to_settle(published), trials_to_settle(fast));
        assert!(
            (4..=6).contains(&(slow_n / fast_n)),
            "{slow_n} trials published, {fast_n} compressed"
        );
    }

    #[test]
    fn one_trial_learns_each_process_rate_of_the_error_and_forgets_between() {
        let rates = LearningRates::SMITH_2006;
        let felt = TrialFeedback {
            period_s: 0.05,
            feedback_nm: vec![vec![1.0, 1.0]],
        };
        let once = Adaptation::naive(0.05, 1).learn(&felt, &config(rates));
        assert!((once.feed_forward_nm(0, 0.0) - 0.23).abs() < 1e-12);
        // With no error, each process keeps its retention of what it had.
        let quiet = TrialFeedback {
            period_s: 0.05,
            feedback_nm: vec![vec![0.0, 0.0]],
        };
        let twice = once.learn(&quiet, &config(rates));
        let expected = 0.59 * 0.21 + 0.992 * 0.02;
        assert!((twice.feed_forward_nm(0, 0.0) - expected).abs() < 1e-12);
    }

    #[test]
    fn the_correction_is_read_a_delay_ahead_smoothed_and_interpolated_between_periods() {
        let felt = TrialFeedback {
            period_s: 0.1,
            feedback_nm: vec![vec![0.0, 0.0, 3.0, 0.0, 0.0, 0.0]],
        };
        let plain = LearningRates {
            fast_retention: 0.0,
            fast_rate: 1.0,
            slow_retention: 0.0,
            slow_rate: 0.0,
        };
        let shift = LearningConfig {
            rates: plain,
            smoothing_periods: 0.0,
            shift_periods: 2,
        };
        let a = Adaptation::naive(0.1, 1).learn(&felt, &shift);
        assert_eq!(a.table_nm(0), vec![3.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
        // Half-way between the first two periods' middles.
        assert!((a.feed_forward_nm(0, 0.1) - 1.5).abs() < 1e-12);
        let smooth = LearningConfig {
            smoothing_periods: 1.0,
            shift_periods: 0,
            ..shift
        };
        let b = Adaptation::naive(0.1, 1).learn(&felt, &smooth);
        // One sample spread by a Gaussian of one sample (weights e^(-d^2/2), three either
        // side): each output is the weighted mean of the inputs within reach, over the weights
        // that reach it (fewer at the ends).
        let w = |d: usize| (-0.5 * (d * d) as f64).exp();
        let u = [0.0, 0.0, 3.0, 0.0, 0.0, 0.0];
        let expected: Vec<f64> = (0..6)
            .map(|k: usize| {
                let near = (0..6).filter(|j: &usize| j.abs_diff(k) <= 3);
                let weight: f64 = near.clone().map(|j| w(j.abs_diff(k))).sum();
                near.map(|j| w(j.abs_diff(k)) * u[j]).sum::<f64>() / weight
            })
            .collect();
        let table = b.table_nm(0);
        for (got, want) in table.iter().zip(&expected) {
            assert!((got - want).abs() < 1e-12, "{table:?} against {expected:?}");
        }
        assert!(table[2] > table[1] && table[1] > table[0] && table[2] < 3.0);
        // Past the end, the last value holds.
        assert_eq!(b.feed_forward_nm(0, 99.0), table[5]);
    }
}
