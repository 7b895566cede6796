//! Guessing a flow fault's kind: the flow the issued commands deliver, and which fault's model
//! explains the readings since the flow residual rose.

use std::collections::VecDeque;

use softleg_units::convert::m3_to_dm3;

use super::config::MonitorConfig;
use super::detection::FaultGuess;

/// Periods after a flow detection over which its kind is guessed (the detection itself is
/// raised at once).
pub(super) const CLASSIFY_PERIODS: usize = 8;

/// The flow residual's sample: expected and read flow, dm^3/s, and whether the box can
/// predict it.
#[derive(Debug, Clone, Copy)]
pub(super) struct FlowPoint {
    pub(super) time_s: f64,
    pub(super) expected_dm3_s: f64,
    pub(super) read_dm3_s: f64,
    pub(super) predictable: bool,
    pub(super) threshold_dm3_s: f64,
}

/// The mean flow (m^3/s) that `commands` ((time, flow), oldest first) deliver over
/// `from_s..to_s` under the dead time `delay_s`: the command in force at each instant is the
/// last one issued at or before it minus the dead time (before the first: shut). `None` when
/// the commands kept do not reach back that far.
pub(super) fn expected(
    commands: &VecDeque<(f64, f64)>,
    from_s: f64,
    to_s: f64,
    delay_s: f64,
) -> Option<f64> {
    const EPS_S: f64 = 1e-9;
    let (a, b) = (from_s - delay_s, to_s - delay_s);
    let first = commands.front()?;
    if first.0 > a + EPS_S && a > EPS_S {
        return None;
    }
    let mut volume = 0.0;
    for (k, &(start, flow)) in commands.iter().enumerate() {
        let end = commands.get(k + 1).map_or(f64::INFINITY, |n| n.0);
        let (lo, hi) = (start.max(a), end.min(b));
        if hi > lo + EPS_S {
            volume += flow * (hi - lo);
        }
    }
    Some(volume / (b - a))
}

/// Which fault explains the flow readings since the residual rose at `rise_s` (at most nine
/// periods): all of them zero or all the same (the meter dropped out or froze); else each
/// model's misfit, its largest |read - model| over the threshold with its parameter fitted: a
/// valve held open or shut if it fits within the threshold; else the best fit among another
/// dead time, capped inflow, an offset and a gain if within it; else one reading off and the
/// rest as commanded (a spike); else that best fit if within twice the threshold.
pub(super) fn classify(
    c: &MonitorConfig,
    flow: &VecDeque<FlowPoint>,
    rise_s: f64,
    expected_under: impl Fn(f64, f64, f64) -> Option<f64>,
) -> FaultGuess {
    let since: Vec<FlowPoint> = flow
        .iter()
        .filter(|p| p.time_s >= rise_s - 1e-9)
        .take(CLASSIFY_PERIODS + 1)
        .copied()
        .collect();
    if since.len() >= 2 && since.iter().all(|p| p.read_dm3_s == 0.0) {
        return FaultGuess::FlowZero;
    }
    if since.len() >= 2 && since.iter().all(|p| p.read_dm3_s == since[0].read_dm3_s) {
        return FaultGuess::FlowStuck;
    }
    let window: Vec<FlowPoint> = since.into_iter().filter(|p| p.predictable).collect();
    if window.is_empty() {
        return FaultGuess::FlowUnexplained;
    }
    let misfit = |model: &dyn Fn(&FlowPoint) -> Option<f64>| -> f64 {
        window
            .iter()
            .map(|p| {
                model(p).map_or(f64::INFINITY, |m| {
                    (p.read_dm3_s - m).abs() / p.threshold_dm3_s.max(1e-12)
                })
            })
            .fold(0.0, f64::max)
    };
    let max_in = m3_to_dm3(c.max_inflow_m3_s);
    let n = window.len() as f64;
    let offset = window
        .iter()
        .map(|p| p.read_dm3_s - p.expected_dm3_s)
        .sum::<f64>()
        / n;
    let (sxy, sxx) = window.iter().fold((0.0, 0.0), |(xy, xx), p| {
        (
            xy + p.read_dm3_s * p.expected_dm3_s,
            xx + p.expected_dm3_s.powi(2),
        )
    });
    let ratio = if sxx > 0.0 { sxy / sxx } else { 1.0 };
    let cap = window
        .iter()
        .filter(|p| p.read_dm3_s < p.expected_dm3_s - p.threshold_dm3_s)
        .map(|p| p.read_dm3_s)
        .fold(f64::NEG_INFINITY, f64::max);
    let delay = other_delay_misfit(c, &window, rise_s, &expected_under);
    let candidates = [
        (FaultGuess::ValveStuckOpen, misfit(&|_| Some(max_in))),
        (FaultGuess::ValveStuckClosed, misfit(&|_| Some(0.0))),
        (FaultGuess::DeadTime, delay),
        (
            FaultGuess::SupplyDrop,
            if cap.is_finite() && cap > 0.0 {
                misfit(&|p: &FlowPoint| Some(p.expected_dm3_s.min(cap)))
            } else {
                f64::INFINITY
            },
        ),
        (
            FaultGuess::FlowOffset,
            misfit(&|p: &FlowPoint| Some(p.expected_dm3_s + offset)),
        ),
        (
            FaultGuess::FlowGain,
            misfit(&|p: &FlowPoint| Some(ratio * p.expected_dm3_s)),
        ),
    ];
    // A valve held open or shut, if it fits within the threshold; else the fitted model that
    // fits best within it; else one reading off and the rest as commanded (a spike); else the
    // best fit within twice the threshold.
    if let Some((g, _)) = candidates[..2].iter().find(|(_, m)| *m < 1.0) {
        return *g;
    }
    let best = candidates[2..]
        .iter()
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .copied();
    if let Some((g, m)) = best
        && m < 1.0
    {
        return g;
    }
    let off = window
        .iter()
        .filter(|p| (p.read_dm3_s - p.expected_dm3_s).abs() > p.threshold_dm3_s)
        .count();
    if off == 1 && window.len() >= 3 {
        return FaultGuess::FlowSpikes;
    }
    best.filter(|(_, m)| *m < 2.0)
        .map_or(FaultGuess::FlowUnexplained, |(g, _)| g)
}

/// The best misfit of the flow readings in `window` under a dead time other than the known
/// one (0.05-0.6 s): judged on the periods from one change of dead time after the rise on
/// (commands issued before the change keep the old one), and only where the known dead time
/// leaves some period unexplained.
fn other_delay_misfit(
    c: &MonitorConfig,
    window: &[FlowPoint],
    rise_s: f64,
    expected_under: &impl Fn(f64, f64, f64) -> Option<f64>,
) -> f64 {
    (1..=12)
        .map(|k| k as f64 * c.period_s)
        .filter(|d| (d - c.delay_s).abs() > 0.5 * c.period_s)
        .map(|d| {
            let settled = rise_s + (d - c.delay_s).max(0.0);
            let late: Vec<&FlowPoint> = window.iter().filter(|p| p.time_s >= settled).collect();
            let unexplained = late
                .iter()
                .any(|p| (p.read_dm3_s - p.expected_dm3_s).abs() > p.threshold_dm3_s);
            if late.len() < 2 || !unexplained {
                return f64::INFINITY;
            }
            late.iter()
                .map(|p| {
                    expected_under(p.time_s - c.period_s, p.time_s, d).map_or(f64::INFINITY, |e| {
                        (p.read_dm3_s - m3_to_dm3(e)).abs() / p.threshold_dm3_s.max(1e-12)
                    })
                })
                .fold(0.0, f64::max)
        })
        .fold(f64::INFINITY, f64::min)
}
