//! The controller seam: what a controller sees, what the run does with its answer, the statics
//! model it may ask, and the scenario forms that select it.
#![allow(clippy::unwrap_used)]

use softleg_units::{NonNegative, NonPositive, Positive};
use std::cell::RefCell;
use std::rc::Rc;

use softleg_actuator::{ActuatorError, ControlContext, Controller, PidController, PidGains};
use softleg_bench::sensors::LineSensors;
use softleg_leg::paper;
use softleg_pneumatics::units::dm3_min_to_m3_s;
use softleg_scenario::{LoadMode, PlantKind, Scenario, Simulation, Unobserved};

/// Delegates to a PID with the squat-to-stand knee's gains, and notes what it was shown.
struct Watching {
    pid: PidController,
    seen: Rc<RefCell<Vec<(f64, usize, f64)>>>,
}

impl Controller for Watching {
    fn kind(&self) -> &str {
        "watching"
    }
    fn update(&mut self, ctx: &ControlContext, index: usize) -> Result<f64, ActuatorError> {
        let other = ctx.actuators[1 - index].estimate.theta_rad;
        self.seen
            .borrow_mut()
            .push((ctx.time_s, ctx.actuators.len(), other));
        self.pid.update(ctx, index)
    }
    fn summary(&self) -> Vec<(String, f64)> {
        vec![("updates".into(), self.seen.borrow().len() as f64)]
    }
}

fn squat_knee_pid() -> PidController {
    // scenarios/squat_to_stand_pid_45kg.toml's knee gains, in SI.
    let per_deg = dm3_min_to_m3_s(1.0) / 1f64.to_radians();
    let gain = |g: f64| NonNegative::new(g * per_deg).unwrap();
    PidController::new(PidGains {
        kp: gain(2.0),
        ki: gain(0.5),
        kd: gain(0.3),
        derivative_filter_s: NonNegative::constant(0.1),
        out_min: NonPositive::constant(dm3_min_to_m3_s(-70.0)),
        out_max: Positive::constant(dm3_min_to_m3_s(70.0)),
    })
}

#[test]
fn a_controller_sees_every_actuator_once_a_period_and_the_same_pid_changes_nothing() {
    let scenario = Scenario::shipped("squat_to_stand_pid_45kg").unwrap();
    let assets = scenario.assets().unwrap();
    let plain = Simulation::new(&scenario, &assets)
        .unwrap()
        .run(&mut Unobserved)
        .unwrap();
    let seen = Rc::new(RefCell::new(Vec::new()));
    let mut sim = Simulation::new(&scenario, &assets).unwrap();
    assert_eq!(sim.actuated(), ["knee", "ankle"]);
    let watching = Watching {
        pid: squat_knee_pid(),
        seen: Rc::clone(&seen),
    };
    sim.set_controller("knee", Box::new(watching)).unwrap();
    assert!(
        sim.set_controller("hip", Box::new(squat_knee_pid()))
            .is_err()
    );
    let out = sim.run(&mut Unobserved).unwrap();
    // The PID through the seam is the PID the file selects: the same run to the bit.
    assert_eq!(out.series.to_csv(), plain.series.to_csv());
    let seen = seen.borrow();
    // 16 s at 50 ms, both ends: 321 periods, each with both actuators' signals.
    assert_eq!(seen.len(), 321);
    assert!(seen.iter().all(|(_, n, _)| *n == 2));
    let ankle_estimate = plain.series.column("ankle_estimate_deg").unwrap();
    for (k, (t, _, other)) in seen.iter().enumerate() {
        assert!((t - k as f64 * 0.05).abs() < 1e-9);
        assert!((other.to_degrees() - ankle_estimate[k]).abs() < 1e-6);
    }
    // Its own summary figures travel with its actuator.
    assert_eq!(out.summary.actuators["knee"].controller["updates"], 321.0);
    assert!(out.summary.actuators["ankle"].controller.is_empty());
}

/// Asks for all the air the valve can give, always.
struct Greedy;

impl Controller for Greedy {
    fn kind(&self) -> &str {
        "greedy"
    }
    fn update(&mut self, _: &ControlContext, _: usize) -> Result<f64, ActuatorError> {
        Ok(1.0)
    }
}

#[test]
fn no_controller_can_push_air_past_the_nets_top() {
    // A step of the valve's full inflow from the first period, on the surrogate plant, which has
    // no full bag of its own: all that keeps the air under the nets' top is the run's limit,
    // and it must count the 0.2 s of air already in the valve's delay.
    // The knee, which the full bag opens to its 180 deg stop, with a 100 kPa cap: there the
    // cap holds more air (12 g) than the nets were fitted on (9.5 g), so the top binds first.
    let mut scenario = Scenario::shipped("knee_45kg").unwrap();
    scenario
        .edit(|f| {
            f.plant = Some(PlantKind::Bench);
            f.sensors = LineSensors::default();
            f.actuators[0].max_air_g = None;
            f.actuators[0].set_cap_kpa(softleg_units::Positive::constant(100.0));
        })
        .unwrap();
    let assets = scenario.assets().unwrap();
    let mut sim = Simulation::new(&scenario, &assets).unwrap();
    sim.set_controller("knee", Box::new(Greedy)).unwrap();
    let out = sim.run(&mut Unobserved).unwrap();
    let top_g = assets.net_c.net.inputs()[0].max;
    let estimate = out.series.column("knee_mass_estimate_g").unwrap();
    let plant = out.series.column("knee_mass_g").unwrap();
    let command = out.series.column("knee_flow_command_dm3_min").unwrap();
    assert_eq!(command[0], 70.0, "saturated by the valve");
    let largest = |xs: &[f64]| xs.iter().copied().fold(f64::MIN, f64::max);
    // The estimate never passes the top, and the plant holds no more than the flow meter's
    // class (3 %) can hide from it.
    assert!(
        largest(&estimate) <= top_g,
        "estimate {}",
        largest(&estimate)
    );
    assert!(largest(&plant) <= top_g * 1.03, "plant {}", largest(&plant));
    // Inflow was cut while the estimate was well under the top: the air in flight then was
    // worth about 0.2 s x 70 dm^3/min, some 0.3 g.
    let first_cut = command.iter().position(|&u| u < 70.0).unwrap();
    assert!(
        estimate[first_cut] < top_g - 0.2,
        "cut at {} g",
        estimate[first_cut]
    );
    assert!(out.summary.events.iter().any(|e| {
        e.what.contains("air on its way") && e.level == softleg_scenario::Level::Warning
    }));
}

/// Knee and ankle angles (deg) and the statics model's loads there (N m).
type Probed = Rc<RefCell<Vec<(f64, f64, f64, f64)>>>;

/// Asks the statics model at postures along the paper's coupling, once each period.
struct Probing {
    pid: PidController,
    loads: Probed,
}

impl Controller for Probing {
    fn kind(&self) -> &str {
        "probing"
    }
    fn update(&mut self, ctx: &ControlContext, index: usize) -> Result<f64, ActuatorError> {
        let k = self.loads.borrow().len();
        if k < 12 {
            let knee_deg = 40.0 + 10.0 * k as f64;
            let ankle_deg = paper::coupled_ankle_deg(knee_deg);
            let posture = [knee_deg.to_radians(), ankle_deg.to_radians()];
            let load = ctx.gravity_load_nm(&posture)?;
            // Asked again, the same posture is not evaluated again.
            assert_eq!(ctx.gravity_load_nm(&posture)?, load);
            assert_eq!(ctx.statics_evaluations(), 1);
            self.loads
                .borrow_mut()
                .push((knee_deg, ankle_deg, load[0], load[1]));
        }
        self.pid.update(ctx, index)
    }
}

#[test]
fn the_statics_model_gives_the_papers_loads_with_near_massless_segments() {
    let mut scenario = Scenario::shipped("squat_to_stand_pid_45kg").unwrap();
    scenario
        .edit(|f| f.physics.segments = softleg_scenario::file::Segments::NearMassless)
        .unwrap();
    scenario
        .edit(|f| f.physics.gravity_m_s2 = Positive::constant(paper::PAPER_G_M_S2))
        .unwrap();
    scenario
        .edit(|f| f.duration_s = Positive::constant(1.0))
        .unwrap();
    let assets = scenario.assets().unwrap();
    let loads = Rc::new(RefCell::new(Vec::new()));
    let mut sim = Simulation::new(&scenario, &assets).unwrap();
    let probing = Probing {
        pid: squat_knee_pid(),
        loads: Rc::clone(&loads),
    };
    sim.set_controller("knee", Box::new(probing)).unwrap();
    sim.run(&mut Unobserved).unwrap();
    let loads = loads.borrow();
    assert_eq!(loads.len(), 12);
    for &(knee_deg, ankle_deg, knee_nm, ankle_nm) in loads.iter() {
        // The paper's Eq. 26-31 with the centre of mass over its line of gravity: a second
        // Rapier leg against a formula (they differed by at most 0.077 N m).
        let knee_paper = paper::knee_load_nm(45.0, ankle_deg);
        let ankle_paper = paper::ankle_load_nm(45.0);
        println!(
            "knee {knee_deg:5.1} ankle {ankle_deg:5.2}: knee {knee_nm:7.3} vs {knee_paper:7.3}, ankle {ankle_nm:6.3} vs {ankle_paper:6.3}"
        );
        assert!(
            (knee_nm - knee_paper).abs() < 0.1,
            "knee at {knee_deg}: {knee_nm} vs {knee_paper}"
        );
        assert!(
            (ankle_nm - ankle_paper).abs() < 0.1,
            "ankle at {ankle_deg}: {ankle_nm} vs {ankle_paper}"
        );
    }
}

#[test]
fn the_control_table_and_the_older_pid_keys_run_the_same() {
    let old = softleg_scenario::shipped::scenario("knee_45kg").unwrap();
    let new = old
        .replace(
            "pid = { kp_dm3_min_per_deg = 0.5, ki_dm3_min_per_deg_s = 0.05, kd_dm3_min_s_per_deg = 0.1 }",
            "control = { kind = \"pid\", kp_dm3_min_per_deg = 0.5, ki_dm3_min_per_deg_s = 0.05, kd_dm3_min_s_per_deg = 0.1, multibody = { kp_dm3_min_per_deg = 2.0, ki_dm3_min_per_deg_s = 0.5, kd_dm3_min_s_per_deg = 0.3 } }",
        )
        .replace(
            "pid_multibody = { kp_dm3_min_per_deg = 2.0, ki_dm3_min_per_deg_s = 0.5, kd_dm3_min_s_per_deg = 0.3 }\n",
            "",
        );
    assert_ne!(old, new);
    assert!(!new.contains("pid_multibody"));
    for load in [LoadMode::Multibody, LoadMode::ClosedForm] {
        let run = |text: &str| {
            let mut s = Scenario::from_text(text, "knee", None, "test").unwrap();
            s.edit(|f| f.load = load).unwrap();
            s.run().unwrap().series.to_csv()
        };
        assert_eq!(run(old), run(&new), "{load:?}");
    }
    // Both forms at once are refused, naming the new key.
    let both = new.replace(
        "[[actuators]]",
        "[[actuators]]\npid = { kp_dm3_min_per_deg = 1.0 }",
    );
    let e = Scenario::from_text(&both, "knee", None, "test").unwrap_err();
    let message = e.to_string();
    assert!(
        message.contains("actuators[0].pid") && message.contains("control.kp_dm3_min_per_deg"),
        "{message}"
    );
    let unknown = new.replace("kind = \"pid\"", "kind = \"pie\"");
    let e = Scenario::from_text(&unknown, "knee", None, "test").unwrap_err();
    assert!(e.to_string().contains("pie"), "{e}");
}

/// Answers with something no valve can deliver.
struct Broken;

impl Controller for Broken {
    fn kind(&self) -> &str {
        "broken"
    }
    fn update(&mut self, _: &ControlContext, _: usize) -> Result<f64, ActuatorError> {
        Ok(f64::NAN)
    }
}

#[test]
fn a_controller_that_answers_nonsense_stops_the_run_naming_itself() {
    let scenario = Scenario::shipped("ankle_45kg").unwrap();
    let assets = scenario.assets().unwrap();
    let mut sim = Simulation::new(&scenario, &assets).unwrap();
    sim.set_controller("ankle", Box::new(Broken)).unwrap();
    let e = sim.run(&mut Unobserved).unwrap_err().to_string();
    assert_eq!(
        e,
        "at t = 0.000 s: controller 'broken' of 'ankle': asked for a flow of NaN m3/s"
    );
}
