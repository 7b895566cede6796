//! The `layout` axis: which of the base scenario's bags the person wears. A value names joints
//! joined by `+` (`"knee+hip"`); `joint*2` stacks a second bag on that joint.
//!
//! The base scenario describes every bag the study may use (each joint's command, controller,
//! valve). A layout sets `worn` on each: a bag left off runs nothing, but its command still sets
//! the human wearer's movement. A stacked pair is the joint's bag twice (the second named
//! `JOINT_2`), each at half the file's `assist_ratio`, so that the pair is asked for the same
//! share of the load as one bag: what the second bag buys is capacity (reach where one bag is at
//! its cap, lower pressures), not a larger target. A pair pays for its second bag's worn mass.

/// The axis's name.
pub const LAYOUT_AXIS: &str = "layout";

/// The most bags a layout may stack on one joint.
const MOST_STACKED: usize = 2;

/// One joint of a layout and its number of bags.
fn token(t: &str) -> Result<(&str, usize), String> {
    let (joint, n) = match t.split_once('*') {
        Some((joint, n)) => (
            joint.trim(),
            n.trim()
                .parse::<usize>()
                .map_err(|_| format!("'{t}': the count after '*' is not a whole number"))?,
        ),
        None => (t.trim(), 1),
    };
    if !(1..=MOST_STACKED).contains(&n) {
        return Err(format!("'{t}': 1 to {MOST_STACKED} bags on a joint"));
    }
    Ok((joint, n))
}

/// Applies the layout `value` to the scenario tree: `worn` on each actuator, stacked copies
/// appended. Refused, with the reason, for a value that is not a string, a joint without a bag
/// in the base scenario, or a joint named twice.
pub(crate) fn apply(tree: &mut toml::Value, value: &toml::Value) -> Result<(), String> {
    let text = value
        .as_str()
        .ok_or_else(|| format!("{value} is not a string of joints such as \"knee+hip\""))?;
    let mut wanted: Vec<(&str, usize)> = Vec::new();
    for t in text.split('+') {
        let (joint, n) = token(t)?;
        if wanted.iter().any(|(j, _)| *j == joint) {
            return Err(format!("'{text}' names '{joint}' twice"));
        }
        wanted.push((joint, n));
    }
    let actuators = tree
        .get_mut("actuators")
        .and_then(toml::Value::as_array_mut)
        .ok_or("the base scenario has no actuators to lay out")?;
    let joint_of = |a: &toml::Value| {
        a.get("joint")
            .and_then(toml::Value::as_str)
            .map(String::from)
    };
    for (joint, _) in &wanted {
        if !actuators
            .iter()
            .any(|a| joint_of(a).as_deref() == Some(joint))
        {
            let known: Vec<String> = actuators.iter().filter_map(joint_of).collect();
            return Err(format!(
                "'{joint}' has no bag in the base scenario (there are: {})",
                known.join(", ")
            ));
        }
    }
    let mut stacked = Vec::new();
    for a in actuators.iter_mut() {
        let joint = joint_of(a).unwrap_or_default();
        let n = wanted
            .iter()
            .find(|(j, _)| *j == joint)
            .map_or(0, |(_, n)| *n);
        let table = a.as_table_mut().ok_or("an actuator is not a table")?;
        table.insert("worn".into(), toml::Value::Boolean(n > 0));
        if n == 2
            && !stacked
                .iter()
                .any(|s: &toml::Value| joint_of(s).as_deref() == Some(&joint))
        {
            halve_ratio(table);
            let mut second = table.clone();
            second.insert("name".into(), toml::Value::String(format!("{joint}_2")));
            stacked.push(toml::Value::Table(second));
        }
    }
    actuators.extend(stacked);
    Ok(())
}

/// Halves a torque-assist bag's `assist_ratio` (the file's, or its default of 0.8).
fn halve_ratio(actuator: &mut toml::Table) {
    let Some(control) = actuator
        .get_mut("control")
        .and_then(toml::Value::as_table_mut)
    else {
        return;
    };
    if control.get("kind").and_then(toml::Value::as_str) != Some("torque-assist") {
        return;
    }
    let ratio = control
        .get("assist_ratio")
        .and_then(|v| v.as_float().or_else(|| v.as_integer().map(|i| i as f64)))
        .unwrap_or(0.8);
    control.insert("assist_ratio".into(), toml::Value::Float(0.5 * ratio));
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    fn base() -> toml::Value {
        toml::from_str(
            r#"
[[actuators]]
joint = "knee"
control = { kind = "torque-assist", assist_ratio = 0.8 }
[[actuators]]
joint = "ankle"
control = { kind = "torque-assist" }
[[actuators]]
joint = "hip"
"#,
        )
        .unwrap()
    }

    fn worn(tree: &toml::Value) -> Vec<(String, bool)> {
        tree["actuators"]
            .as_array()
            .unwrap()
            .iter()
            .map(|a| {
                let name = a.get("name").or(a.get("joint")).unwrap();
                (
                    name.as_str().unwrap().to_string(),
                    a["worn"].as_bool().unwrap(),
                )
            })
            .collect()
    }

    #[test]
    fn a_layout_wears_the_bags_it_names_and_stacks_a_pair_at_half_the_ratio() {
        let mut t = base();
        apply(&mut t, &toml::Value::String("hip + knee*2".into())).unwrap();
        assert_eq!(
            worn(&t),
            [
                ("knee", true),
                ("ankle", false),
                ("hip", true),
                ("knee_2", true)
            ]
            .map(|(n, w)| (n.to_string(), w))
        );
        for k in [0, 3] {
            assert_eq!(
                t["actuators"][k]["control"]["assist_ratio"].as_float(),
                Some(0.4)
            );
        }
        // The ankle's ratio is untouched (it is not stacked).
        assert!(t["actuators"][1]["control"].get("assist_ratio").is_none());
    }

    #[test]
    fn a_layout_refuses_what_the_base_cannot_wear() {
        for (value, says) in [
            ("knee+shoulder", "'shoulder' has no bag"),
            ("knee+knee", "twice"),
            ("knee*3", "1 to 2 bags"),
            ("knee*x", "not a whole number"),
        ] {
            let e = apply(&mut base(), &toml::Value::String(value.into())).unwrap_err();
            assert!(e.contains(says), "{value}: {e}");
        }
        assert!(apply(&mut base(), &toml::Value::Integer(3)).is_err());
    }
}
