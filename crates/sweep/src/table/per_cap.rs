//! What a protocol sweep's table says per pressure cap: the heaviest payload completed with the
//! device and without it, and the lowest cap that gives the full reduction.

use super::{Row, Table};

/// For each pressure cap, the largest payload whose run completed: `(cap, Some(payload))`, in
/// the table's order of caps.
pub fn largest_payloads(table: &Table) -> Vec<(String, Option<f64>)> {
    let c = &table.columns;
    let mut caps: Vec<String> = Vec::new();
    let mut best: Vec<Option<f64>> = Vec::new();
    for r in &table.rows {
        let (Some(cap), Some(payload), Some(done)) = (
            r.get(c, crate::CAP_AXIS),
            r.get(c, "payload_kg").and_then(|p| p.parse::<f64>().ok()),
            r.get(c, "completed"),
        ) else {
            continue;
        };
        let k = match caps.iter().position(|x| x == cap) {
            Some(k) => k,
            None => {
                caps.push(cap.to_string());
                best.push(None);
                caps.len() - 1
            }
        };
        if done == "true" {
            best[k] = Some(best[k].map_or(payload, |b: f64| b.max(payload)));
        }
    }
    caps.into_iter().zip(best).collect()
}

/// The heaviest payload completed at one pressure cap, and the joint that limits it.
#[derive(Debug, Clone, PartialEq)]
pub struct Heaviest {
    /// The heaviest payload whose run completed, kg (`None`: none did).
    pub payload_kg: Option<f64>,
    /// The lightest payload above it that did not complete, kg.
    pub first_failed_kg: Option<f64>,
    /// The wearer's limiting joint (smallest strength margin) there; `None` when every payload
    /// completed (nothing limited the sweep's range) or the table does not say.
    pub limiting_joint: Option<String>,
    /// Whether every payload of the sweep completed (the heaviest is the sweep's edge, not the
    /// person's).
    pub all_completed: bool,
}

/// What a protocol sweep says at one pressure cap: the heaviest payload the wearer stands up
/// with, with the device (habituated, and on first contact) and without it.
#[derive(Debug, Clone, PartialEq)]
pub struct CapSummary {
    /// The cap, as in the table, kPa (or the value of the axis [`summaries_by`] groups by).
    pub cap_kpa: String,
    /// With the device, after practice.
    pub with_device: Heaviest,
    /// With the device, on the first assisted trial (`None` in a sweep without practice).
    pub naive: Option<Heaviest>,
    /// Without it (the no-exo baselines, the same at every cap).
    pub without_device: Heaviest,
}

/// The heaviest completed payload among `(payload, completed, limiting joint)` rows.
fn heaviest(mut rows: Vec<(f64, bool, String)>) -> Heaviest {
    rows.sort_by(|a, b| a.0.total_cmp(&b.0));
    let best = rows.iter().filter(|r| r.1).map(|r| r.0).next_back();
    let above = rows.iter().find(|r| !r.1 && best.is_none_or(|b| r.0 > b));
    Heaviest {
        payload_kg: best,
        first_failed_kg: above.map(|r| r.0),
        limiting_joint: above.map(|r| r.2.clone()).filter(|j| !j.is_empty()),
        all_completed: !rows.is_empty() && rows.iter().all(|r| r.1),
    }
}

/// Per pressure cap, in the table's order of caps, for a protocol sweep's table (empty when the
/// table lacks the protocol's columns).
pub fn cap_summaries(table: &Table) -> Vec<CapSummary> {
    summaries_by(table, crate::CAP_AXIS)
}

/// The same per value of any axis (`layout` in a placement study: the heaviest payload per
/// layout), in the table's order; [`CapSummary::cap_kpa`] then holds that axis's value.
pub fn summaries_by(table: &Table, axis: &str) -> Vec<CapSummary> {
    let c = &table.columns;
    if !c.iter().any(|x| x == "no_exo_completed") {
        return Vec::new();
    }
    let mut caps: Vec<String> = Vec::new();
    for r in &table.rows {
        if let Some(cap) = r.get(c, axis)
            && !caps.iter().any(|x| x == cap)
        {
            caps.push(cap.to_string());
        }
    }
    let pick = |cap: &str, done: &str, limit: &str| {
        let rows = table
            .rows
            .iter()
            .filter(|r| r.get(c, axis) == Some(cap))
            .filter_map(|r| {
                let payload = r.get(c, "payload_kg")?.parse::<f64>().ok()?;
                let completed = r.get(c, done)? == "true";
                Some((payload, completed, r.get(c, limit)?.to_string()))
            })
            .collect();
        heaviest(rows)
    };
    let with_naive = table
        .rows
        .iter()
        .any(|r| r.get(c, "naive_completed").is_some_and(|v| !v.is_empty()));
    caps.iter()
        .map(|cap| CapSummary {
            cap_kpa: cap.clone(),
            with_device: pick(cap, "completed", "limiting_joint"),
            naive: with_naive.then(|| pick(cap, "naive_completed", "naive_limiting_joint")),
            without_device: pick(cap, "no_exo_completed", "no_exo_limiting_joint"),
        })
        .collect()
}

/// How many percentage points under the best cap's reduction still count as the full one.
pub const FULL_REDUCTION_POINTS: f64 = 2.0;

/// At one payload, for one joint with a bag: what the cap buys in the person's peak moment.
#[derive(Debug, Clone, PartialEq)]
pub struct CapNeed {
    /// The payload, as in the table, kg.
    pub payload_kg: String,
    /// The values of the sweep's other axes (not the payload, not the cap) these rows share.
    pub others: Vec<(String, String)>,
    /// The joint.
    pub joint: String,
    /// Each cap (as in the table, kPa) and the reduction of the joint's peak extension moment
    /// there, percent; in the table's order of caps.
    pub by_cap: Vec<(String, f64)>,
    /// The lowest cap within [`FULL_REDUCTION_POINTS`] of the best reduction, and its
    /// reduction.
    pub lowest_full: (String, f64),
    /// The lowest cap from which the bag's inflow was held back at the nets' top before the
    /// pressure reached the cap (its `JOINT_at_nets_top_s` over 0): raising the cap past it
    /// buys nothing the nets can show; with that time there, s.
    pub nets_top_from: Option<(String, f64)>,
}

fn number(cell: Option<&str>) -> Option<f64> {
    cell.and_then(|c| c.parse::<f64>().ok())
        .filter(|v| v.is_finite())
}

/// Per payload (and combination of the other axes) and bagged joint, in the table's order, the
/// lowest cap that gives the full reduction of a protocol sweep (empty without the cap axis or
/// the reductions). The axes are the columns between `index` and `outcome`.
pub fn lowest_caps(table: &Table, joints: &[String]) -> Vec<CapNeed> {
    let c = &table.columns;
    let cap_axis = crate::CAP_AXIS;
    let end = c.iter().position(|x| x == "outcome").unwrap_or(0);
    let group_axes: Vec<&String> = c
        .iter()
        .take(end)
        .skip(1)
        .filter(|a| *a != cap_axis)
        .collect();
    let key = |r: &Row| -> Vec<String> {
        group_axes
            .iter()
            .map(|a| r.get(c, a).unwrap_or_default().to_string())
            .collect()
    };
    let mut groups: Vec<Vec<String>> = Vec::new();
    for r in &table.rows {
        let k = key(r);
        if !groups.contains(&k) {
            groups.push(k);
        }
    }
    let mut needs = Vec::new();
    for group in groups {
        let value_of = |axis: &str| {
            group_axes
                .iter()
                .position(|a| *a == axis)
                .map(|i| group[i].clone())
        };
        let Some(payload) = value_of("payload_kg") else {
            continue;
        };
        let others: Vec<(String, String)> = group_axes
            .iter()
            .zip(&group)
            .filter(|(a, _)| a.as_str() != "payload_kg")
            .map(|(a, v)| (a.to_string(), v.clone()))
            .collect();
        for joint in joints {
            let reduction = format!("{joint}_peak_reduction_pct");
            let top = format!("{joint}_at_nets_top_s");
            let rows: Vec<(String, f64, Option<f64>)> = table
                .rows
                .iter()
                .filter(|r| key(r) == group)
                .filter_map(|r| {
                    Some((
                        r.get(c, cap_axis)?.to_string(),
                        number(r.get(c, &reduction))?,
                        number(r.get(c, &top)),
                    ))
                })
                .collect();
            let Some(best) = rows.iter().map(|r| r.1).reduce(f64::max) else {
                continue;
            };
            let by_cap_value = |r: &&(String, f64, Option<f64>)| number(Some(&r.0));
            let lowest = rows
                .iter()
                .filter(|r| r.1 >= best - FULL_REDUCTION_POINTS)
                .min_by(|a, b| {
                    by_cap_value(a)
                        .unwrap_or(f64::INFINITY)
                        .total_cmp(&by_cap_value(b).unwrap_or(f64::INFINITY))
                });
            let Some(lowest) = lowest else { continue };
            let nets_top_from = rows
                .iter()
                .filter(|r| r.2.is_some_and(|t| t > 0.0))
                .min_by(|a, b| {
                    by_cap_value(a)
                        .unwrap_or(f64::INFINITY)
                        .total_cmp(&by_cap_value(b).unwrap_or(f64::INFINITY))
                })
                .map(|r| (r.0.clone(), r.2.unwrap_or(0.0)));
            needs.push(CapNeed {
                payload_kg: payload.clone(),
                others: others.clone(),
                joint: joint.clone(),
                by_cap: rows.iter().map(|r| (r.0.clone(), r.1)).collect(),
                lowest_full: (lowest.0.clone(), lowest.1),
                nets_top_from,
            });
        }
    }
    needs
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table(rows: &[(&str, &str, &str, &str, &str, &str)]) -> Table {
        let columns: Vec<String> = [
            "index",
            "payload_kg",
            crate::CAP_AXIS,
            "completed",
            "limiting_joint",
            "no_exo_completed",
            "no_exo_limiting_joint",
        ]
        .map(String::from)
        .to_vec();
        let rows = rows
            .iter()
            .enumerate()
            .map(|(index, r)| Row {
                index,
                cells: [index.to_string().as_str(), r.0, r.1, r.2, r.3, r.4, r.5]
                    .map(String::from)
                    .to_vec(),
            })
            .collect();
        Table { columns, rows }
    }

    #[test]
    fn the_heaviest_payload_and_the_joint_that_stops_the_next() {
        let t = table(&[
            ("0", "30", "true", "hip", "true", "hip"),
            ("40", "30", "true", "hip", "true", "hip"),
            ("80", "30", "false", "knee", "false", "ankle"),
            ("120", "30", "false", "ankle", "false", "ankle"),
            ("0", "72", "true", "hip", "true", "hip"),
            ("40", "72", "true", "knee", "true", "hip"),
            ("80", "72", "true", "knee", "false", "ankle"),
            ("120", "72", "true", "hip", "false", "ankle"),
        ]);
        let caps = cap_summaries(&t);
        assert_eq!(caps.len(), 2);
        assert_eq!(caps[0].cap_kpa, "30");
        // At 30 kPa: 40 kg with the device, stopped at 80 kg by the knee.
        assert_eq!(caps[0].with_device.payload_kg, Some(40.0));
        assert_eq!(caps[0].with_device.limiting_joint.as_deref(), Some("knee"));
        assert_eq!(caps[0].without_device.payload_kg, Some(40.0));
        assert_eq!(
            caps[0].without_device.limiting_joint.as_deref(),
            Some("ankle")
        );
        // At 72 kPa everything completed: nothing limited it within the sweep.
        assert_eq!(caps[1].with_device.payload_kg, Some(120.0));
        assert_eq!(caps[1].with_device.limiting_joint, None);
        assert!(caps[1].with_device.all_completed);
        assert!(!caps[0].with_device.all_completed);
        // A table without the protocol's columns has no per-cap summary.
        let mut plain = t.clone();
        plain.columns[5] = "other".into();
        assert!(cap_summaries(&plain).is_empty());
    }

    #[test]
    fn nothing_completed_says_none_and_the_lightest_failure_s_joint() {
        let t = table(&[
            ("0", "30", "false", "ankle", "false", "hip"),
            ("40", "30", "false", "knee", "false", "hip"),
        ]);
        let c = &cap_summaries(&t)[0];
        assert_eq!(c.with_device.payload_kg, None);
        assert_eq!(c.with_device.limiting_joint.as_deref(), Some("ankle"));
    }

    #[test]
    fn the_lowest_cap_within_two_points_of_the_best_and_where_the_nets_top_binds() {
        let columns: Vec<String> = [
            "index",
            "payload_kg",
            "feedback",
            "cap_kpa",
            "outcome",
            "knee_peak_reduction_pct",
            "knee_at_nets_top_s",
        ]
        .map(String::from)
        .to_vec();
        let rows = [
            ("60", "estimated", "20", "6.3", "0"),
            ("60", "measured", "20", "30.0", "0"),
            ("60", "estimated", "40", "18.9", "0"),
            ("60", "measured", "40", "31.0", "0"),
            ("60", "estimated", "60", "20.5", "1.2"),
            ("60", "measured", "60", "12.0", "0"),
            ("60", "estimated", "72", "20.4", "2.5"),
            ("60", "measured", "72", "12.0", "0"),
            ("0", "estimated", "20", "", "0"),
        ]
        .iter()
        .enumerate()
        .map(|(index, r)| Row {
            index,
            cells: [&index.to_string(), r.0, r.1, r.2, "completed", r.3, r.4]
                .map(|x| x.to_string())
                .to_vec(),
        })
        .collect();
        let t = Table { columns, rows };
        let needs = lowest_caps(&t, &["knee".to_string()]);
        // One line per payload and feedback; 0 kg has no reduction (blank): no line for it.
        assert_eq!(needs.len(), 2);
        let measured = &needs[1];
        assert_eq!(
            measured.others,
            vec![("feedback".to_string(), "measured".to_string())]
        );
        // Its own best (31.0 at 40 kPa) within 2 points from its lowest cap: 20 kPa, 30.0.
        assert_eq!(measured.lowest_full, ("20".to_string(), 30.0));
        assert_eq!(measured.nets_top_from, None);
        let n = &needs[0];
        assert_eq!(n.payload_kg, "60");
        assert_eq!(n.others[0].1, "estimated");
        // 18.9 is 1.6 points under the best 20.5: 40 kPa gives the full reduction.
        assert_eq!(n.lowest_full, ("40".to_string(), 18.9));
        assert_eq!(n.nets_top_from, Some(("60".to_string(), 1.2)));
        assert_eq!(n.by_cap.len(), 4);
    }
}
