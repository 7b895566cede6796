//! Which field of a scenario file has which rated range (the ranges are `ranges.rs`'s), and
//! the check of them all.

use super::ranges::{
    AIR_MASS_G, BODY_MASS_KG, CAP_KPA, DELAY_S, DT_S, FieldRange, GRAVITY_M_S2, HEIGHT_M,
    HUMAN_DELAY_S, LEAK_DM3_MIN_PER_KPA, MOVEMENT_S, P_ATM_KPA, PAYLOAD_KG, PERIOD_S, RATIO, RUN_S,
    RangeError, Rated, TEMP_C, VALVE_FLOW_DM3_MIN, WORN_MASS_KG,
};
use super::{CommandSpec, ControlSpec, ScenarioFile};

impl ScenarioFile {
    /// The rated range of every typed quantity this file holds (the fields of optional parts,
    /// such as a ramp's times, only where the file has them).
    pub fn ranges(&self) -> Vec<FieldRange> {
        self.rated_fields()
            .into_iter()
            .map(|(field, _, rated)| rated.for_field(field))
            .collect()
    }

    /// Every typed quantity within its range (see the module docs).
    pub(crate) fn check_ranges(&self) -> Result<(), RangeError> {
        for (field, value, rated) in self.rated_fields() {
            rated.check(&field, value)?;
        }
        Ok(())
    }

    /// The quantities a user types, with their ranges.
    fn rated_fields(&self) -> Vec<(String, f64, &'static Rated)> {
        let w = &self.wearer;
        let h = &w.human;
        let mut v: Vec<(String, f64, &'static Rated)> = vec![
            ("duration_s".into(), self.duration_s.get(), &RUN_S),
            ("payload_kg".into(), self.payload_kg.get(), &PAYLOAD_KG),
            ("physics.dt_s".into(), self.physics.dt_s.get(), &DT_S),
            (
                "physics.gravity_m_s2".into(),
                self.physics.gravity_m_s2.get(),
                &GRAVITY_M_S2,
            ),
            (
                "control.period_s".into(),
                self.control.period_s.get(),
                &PERIOD_S,
            ),
            ("gas.temp_c".into(), self.gas.temp_c.get(), &TEMP_C),
            ("gas.p_atm_kpa".into(), self.gas.p_atm_kpa.get(), &P_ATM_KPA),
            ("wearer.movement_s".into(), w.movement_s.get(), &MOVEMENT_S),
            (
                "wearer.reaction_lag_s".into(),
                w.reaction_lag_s.get(),
                &DELAY_S,
            ),
            (
                "wearer.human.body_mass_kg".into(),
                h.body_mass_kg.get(),
                &BODY_MASS_KG,
            ),
            ("wearer.human.height_m".into(), h.height_m.get(), &HEIGHT_M),
            (
                "wearer.human.delay_s".into(),
                h.delay_s.get(),
                &HUMAN_DELAY_S,
            ),
            (
                "wearer.human.movement_start_s".into(),
                h.movement_start_s.get(),
                &RUN_S,
            ),
            (
                "completion.hold_s".into(),
                self.completion.hold_s.get(),
                &RUN_S,
            ),
        ];
        for (i, a) in self.actuators.iter().enumerate() {
            let field = |name: &str| format!("actuators[{i}].{name}");
            let cap_key = if a.relief_kpa.is_some() {
                "relief_kpa"
            } else {
                "cap_kpa"
            };
            v.push((field(cap_key), a.cap_kpa().get(), &CAP_KPA));
            v.push((field("mass_kg"), a.mass_kg.get(), &WORN_MASS_KG));
            v.push((
                field("leak_dm3_min_per_kpa"),
                a.leak_dm3_min_per_kpa.get(),
                &LEAK_DM3_MIN_PER_KPA,
            ));
            v.push((field("valve.delay_s"), a.valve.delay_s.get(), &DELAY_S));
            v.extend(timing_fields(a, &field));
            v.push((
                field("valve.max_flow_dm3_min"),
                a.valve.max_flow_dm3_min.get(),
                &VALVE_FLOW_DM3_MIN,
            ));
            // The outflow is negative; 0 is a valve that cannot vent.
            let vent = -a.valve.min_flow_dm3_min.get();
            if vent != 0.0 {
                v.push((
                    field("valve.min_flow_dm3_min (as outflow)"),
                    vent,
                    &VALVE_FLOW_DM3_MIN,
                ));
            }
            if let Some(m) = a.initial_mass_g {
                v.push((field("initial_mass_g"), m.get(), &AIR_MASS_G));
            }
            if let Some(m) = a.max_air_g {
                v.push((field("max_air_g"), m.get(), &AIR_MASS_G));
            }
            if let CommandSpec::Ramp {
                start_s,
                duration_s,
                ..
            } = &a.command
            {
                v.push((field("command.start_s"), start_s.get(), &RUN_S));
                v.push((field("command.duration_s"), duration_s.get(), &RUN_S));
            }
            if let Some(ControlSpec::TorqueAssist(t)) = &a.control {
                v.push((field("control.assist_ratio"), t.assist_ratio.get(), &RATIO));
                v.push((field("control.horizon_s"), t.horizon_s.get(), &DELAY_S));
            }
        }
        v
    }
}

/// The valve's dead-time fields of actuator `a` beyond `delay_s`, its identifier's and a PID's
/// assumed dead time, with their ranges.
fn timing_fields(
    a: &super::ActuatorSpec,
    field: &dyn Fn(&str) -> String,
) -> Vec<(String, f64, &'static Rated)> {
    let mut v = Vec::new();
    if let Some(d) = a.valve.vent_delay_s {
        v.push((field("valve.vent_delay_s"), d.get(), &DELAY_S));
    }
    if let Some(d) = a.valve.lag_s {
        v.push((field("valve.lag_s"), d.get(), &DELAY_S));
    }
    for (k, [time_s, delay_s]) in a.valve.delay_schedule.iter().flatten().enumerate() {
        let name = format!("valve.delay_schedule[{k}]");
        v.push((field(&format!("{name} time")), time_s.get(), &RUN_S));
        v.push((field(&format!("{name} delay")), delay_s.get(), &DELAY_S));
    }
    let i = &a.identify;
    v.push((field("identify.window_s"), i.window_s.get(), &DELAY_S));
    v.push((field("identify.max_delay_s"), i.max_delay_s.get(), &DELAY_S));
    if let Some(ControlSpec::Pid(p)) = &a.control
        && let Some(h) = p.horizon_s
    {
        v.push((field("control.horizon_s"), h.get(), &DELAY_S));
    }
    v
}
