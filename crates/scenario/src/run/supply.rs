//! The shared air supply: each control period the valves' inflow commands are cut to what the
//! supply can pass together, by the file's rule, before any valve is commanded.

use crate::file::{Supply, SupplyRule};

/// The supply of one run: its limit, its rule, and what it did.
#[derive(Debug, Clone)]
pub(crate) struct SharedSupply {
    /// The limit on the valves' summed inflow, m^3/s (`None`: unlimited).
    limit_m3_s: Option<f64>,
    rule: SupplyRule,
    /// Channel indices in the order served under [`SupplyRule::Priority`].
    order: Vec<usize>,
    /// The largest summed inflow commanded in one period, m^3/s.
    pub peak_m3_s: f64,
    /// Time during which the valves together asked for more than the limit, s.
    pub limited_s: f64,
}

impl SharedSupply {
    /// The supply of `spec` for channels `(name, joint)` (in the run's order); a priority entry
    /// names a bag by its name or every bag on a joint.
    pub fn new(spec: &Supply, bags: &[(&str, &str)]) -> SharedSupply {
        let mut order: Vec<usize> = Vec::with_capacity(bags.len());
        for named in &spec.priority {
            for (i, (name, joint)) in bags.iter().enumerate() {
                if (name == named || joint == named) && !order.contains(&i) {
                    order.push(i);
                }
            }
        }
        for i in 0..bags.len() {
            if !order.contains(&i) {
                order.push(i);
            }
        }
        SharedSupply {
            limit_m3_s: spec.flow_limit_dm3_min.map(|l| l.get() * 1e-3 / 60.0),
            rule: spec.rule,
            order,
            peak_m3_s: 0.0,
            limited_s: 0.0,
        }
    }

    /// Whether the supply has a limit (without one, [`SharedSupply::share`] changes nothing).
    pub fn is_limited(&self) -> bool {
        self.limit_m3_s.is_some()
    }

    /// Cuts this period's flow commands (m^3/s, one per channel; venting ones are negative and
    /// untouched) to the supply, each first taken at most its valve's largest inflow
    /// (`valve_max_m3_s`, what the valve would pass of it); commands are left as they are while
    /// the valves together stay within the limit. `at_cap` says which bags are at their relief
    /// cap (the `usable` rule serves them last). Counts the time limited over `period_s`.
    pub fn share(
        &mut self,
        flows_m3_s: &mut [f64],
        valve_max_m3_s: &[f64],
        at_cap: &[bool],
        period_s: f64,
    ) {
        let Some(limit) = self.limit_m3_s else {
            return;
        };
        let passed = |(u, max): (&f64, &f64)| u.clamp(0.0, *max);
        let wanted: f64 = flows_m3_s.iter().zip(valve_max_m3_s).map(passed).sum();
        if wanted > limit {
            self.limited_s += period_s;
            for (u, max) in flows_m3_s.iter_mut().zip(valve_max_m3_s) {
                *u = u.min(*max);
            }
            if self.rule == SupplyRule::Usable {
                usable(flows_m3_s, limit, at_cap);
            } else {
                share(flows_m3_s, limit, self.rule, &self.order);
            }
        }
    }

    /// Counts this period's flows as the valves took them (m^3/s): the summed inflow's peak.
    pub fn note_issued(&mut self, issued_m3_s: &[f64]) {
        let given: f64 = issued_m3_s.iter().map(|u| u.max(0.0)).sum();
        self.peak_m3_s = self.peak_m3_s.max(given);
    }
}

/// The `usable` rule: the bags below their caps share the limit in proportion to their
/// requests; the bags at their caps get what is left, in proportion too.
fn usable(flows: &mut [f64], limit: f64, at_cap: &[bool]) {
    let capped = |i: usize| at_cap.get(i).copied().unwrap_or(false);
    let below: f64 = (0..flows.len())
        .filter(|&i| !capped(i))
        .map(|i| flows[i].max(0.0))
        .sum();
    let (below_share, capped_share) = if below >= limit {
        (limit / below, 0.0)
    } else {
        let at: f64 = (0..flows.len())
            .filter(|&i| capped(i))
            .map(|i| flows[i].max(0.0))
            .sum();
        (
            1.0,
            if at > 0.0 {
                ((limit - below) / at).min(1.0)
            } else {
                0.0
            },
        )
    };
    for (i, u) in flows.iter_mut().enumerate() {
        if *u > 0.0 {
            *u *= if capped(i) { capped_share } else { below_share };
        }
    }
}

/// Cuts the positive entries of `flows` so that they sum to `limit` (which they exceed): all
/// by the same fraction, or whole in `order` until the limit is spent.
fn share(flows: &mut [f64], limit: f64, rule: SupplyRule, order: &[usize]) {
    match rule {
        SupplyRule::Proportional | SupplyRule::Usable => {
            let wanted: f64 = flows.iter().map(|u| u.max(0.0)).sum();
            let fraction = limit / wanted;
            for u in flows.iter_mut().filter(|u| **u > 0.0) {
                *u *= fraction;
            }
        }
        SupplyRule::Priority => {
            let mut left = limit;
            for &i in order {
                if let Some(u) = flows.get_mut(i)
                    && *u > 0.0
                {
                    *u = u.min(left);
                    left -= *u;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use softleg_units::Positive;

    fn supply(limit_dm3_min: f64, rule: SupplyRule, priority: &[&str]) -> Supply {
        Supply {
            flow_limit_dm3_min: Positive::new(limit_dm3_min).ok(),
            regulator_kpa: None,
            rule,
            priority: priority.iter().map(|s| s.to_string()).collect(),
        }
    }

    const DM3_MIN: f64 = 1e-3 / 60.0;

    #[test]
    fn proportional_keeps_the_ratio_and_spends_exactly_the_limit() {
        let mut s = SharedSupply::new(
            &supply(60.0, SupplyRule::Proportional, &[]),
            &[("knee", "knee"), ("ankle", "ankle"), ("hip", "hip")],
        );
        // 70 + 50 asked, one venting: 60 shared as 35 and 25; the vent is not the supply's.
        let mut u = [70.0 * DM3_MIN, 50.0 * DM3_MIN, -30.0 * DM3_MIN];
        let n = u.len();
        s.share(&mut u, &[f64::INFINITY; 3][..n], &[false; 3][..n], 0.05);
        s.note_issued(&u);
        assert!((u[0] / DM3_MIN - 35.0).abs() < 1e-9, "{}", u[0] / DM3_MIN);
        assert!((u[1] / DM3_MIN - 25.0).abs() < 1e-9);
        assert_eq!(u[2], -30.0 * DM3_MIN);
        assert!((s.peak_m3_s / DM3_MIN - 60.0).abs() < 1e-9);
        assert_eq!(s.limited_s, 0.05);
    }

    #[test]
    fn a_command_counts_only_as_far_as_its_valve_passes_it() {
        let mut s = SharedSupply::new(
            &supply(60.0, SupplyRule::Proportional, &[]),
            &[("knee", "knee"), ("ankle", "ankle")],
        );
        // 100 asked of a 70 valve counts 70: 70 + 50 shared as 35 and 25.
        let mut u = [100.0 * DM3_MIN, 50.0 * DM3_MIN];
        s.share(&mut u, &[70.0 * DM3_MIN; 2], &[false; 2], 0.05);
        assert!((u[0] / DM3_MIN - 35.0).abs() < 1e-9, "{}", u[0] / DM3_MIN);
        assert!((u[1] / DM3_MIN - 25.0).abs() < 1e-9);
        // Under the limit once capped (70 + 0 > 60? no: 50 + 5): left as asked, 100 included.
        let mut u = [100.0 * DM3_MIN, 5.0 * DM3_MIN];
        s.share(&mut u, &[50.0 * DM3_MIN; 2], &[false; 2], 0.05);
        assert_eq!(u, [100.0 * DM3_MIN, 5.0 * DM3_MIN]);
    }

    #[test]
    fn priority_serves_in_order_and_the_unnamed_after() {
        let mut s = SharedSupply::new(
            &supply(60.0, SupplyRule::Priority, &["hip"]),
            &[("knee", "knee"), ("ankle", "ankle"), ("hip", "hip")],
        );
        let mut u = [40.0 * DM3_MIN, 30.0 * DM3_MIN, 35.0 * DM3_MIN];
        let n = u.len();
        s.share(&mut u, &[f64::INFINITY; 3][..n], &[false; 3][..n], 0.05);
        s.note_issued(&u);
        // hip whole (35), then the knee the 25 left, the ankle nothing.
        assert!((u[2] / DM3_MIN - 35.0).abs() < 1e-9);
        assert!((u[0] / DM3_MIN - 25.0).abs() < 1e-9);
        assert_eq!(u[1], 0.0);
    }

    #[test]
    fn usable_serves_the_bags_below_their_caps_first() {
        let mut s = SharedSupply::new(
            &supply(60.0, SupplyRule::Usable, &[]),
            &[("knee", "knee"), ("ankle", "ankle"), ("hip", "hip")],
        );
        // The hip at its cap: the knee and ankle share 60 as 40 : 30 would, the hip nothing.
        let mut u = [40.0 * DM3_MIN, 30.0 * DM3_MIN, 70.0 * DM3_MIN];
        let n = u.len();
        s.share(
            &mut u,
            &[f64::INFINITY; 3][..n],
            &[false, false, true],
            0.05,
        );
        assert!((u[0] / DM3_MIN - 60.0 * 4.0 / 7.0).abs() < 1e-9);
        assert!((u[1] / DM3_MIN - 60.0 * 3.0 / 7.0).abs() < 1e-9);
        assert_eq!(u[2], 0.0);
        // What the others leave goes to the capped bag.
        let mut u = [20.0 * DM3_MIN, 10.0 * DM3_MIN, 70.0 * DM3_MIN];
        s.share(
            &mut u,
            &[f64::INFINITY; 3][..n],
            &[false, false, true],
            0.05,
        );
        assert!((u[0] / DM3_MIN - 20.0).abs() < 1e-9 && (u[1] / DM3_MIN - 10.0).abs() < 1e-9);
        assert!((u[2] / DM3_MIN - 30.0).abs() < 1e-9);
    }

    #[test]
    fn under_the_limit_nothing_changes() {
        for rule in [SupplyRule::Proportional, SupplyRule::Priority] {
            let mut s = SharedSupply::new(
                &supply(100.0, rule, &[]),
                &[("knee", "knee"), ("ankle", "ankle")],
            );
            let asked = [40.0 * DM3_MIN, 59.0 * DM3_MIN];
            let mut u = asked;
            let n = u.len();
            s.share(&mut u, &[f64::INFINITY; 3][..n], &[false; 3][..n], 0.05);
            s.note_issued(&u);
            assert_eq!(u, asked);
            assert_eq!(s.limited_s, 0.0);
        }
        let mut s = SharedSupply::new(&Supply::default(), &[("knee", "knee")]);
        let mut u = [1.0];
        let n = u.len();
        s.share(&mut u, &[f64::INFINITY; 3][..n], &[false; 3][..n], 0.05);
        s.note_issued(&u);
        assert_eq!(u, [1.0]);
    }
}
