//! The actuator itself: air mass, valve, plant, relief valve, air ledger, push-only torque
//! (signed only in the paper's mode, [`TorqueSign::Signed`]).

use softleg_nets::OutOfBoxCount;
use softleg_plugin::{JointState, JointTorque, ThetaMap};
use softleg_pneumatics::{FlowReference, FlowSample, Thermal, mass_increment_kg};

use softleg_units::{BendingDeg, NonNegative, Positive};

use crate::{ActuatorError, Plant, Valve, ValveConfig};

/// The joint's stops as bending angles, lowest first: the plant is evaluated with the angle held
/// between them. A multibody joint passes its limit by a small, solver-dependent amount (0.05 deg
/// at the knee's extension stop in the shipped knee run); the bag there is as bent as the stop
/// lets it be, and the surrogate, whose domain ends at 180 deg, is not asked about 180.05 deg.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stops {
    lo_rad: f64,
    hi_rad: f64,
}

impl Stops {
    /// The actuator's own range, 0..=180 deg.
    pub const FULL: Stops = Stops {
        lo_rad: 0.0,
        hi_rad: std::f64::consts::PI,
    };

    /// Stops at these bending angles; `None` if the lower one is above the upper one.
    pub fn new(lo: BendingDeg, hi: BendingDeg) -> Option<Stops> {
        (lo.get() <= hi.get()).then(|| Stops {
            lo_rad: lo.radians().get(),
            hi_rad: hi.radians().get(),
        })
    }

    /// The angle held between the stops, rad.
    pub fn hold(&self, theta_rad: f64) -> f64 {
        theta_rad.clamp(self.lo_rad, self.hi_rad)
    }
}

/// Whether the actuator's torque may be negative.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TorqueSign {
    /// An airbag only pushes: the plant's torque floored at zero, as on the leg.
    #[default]
    PushOnly,
    /// The plant's torque as it comes, negative (a pull) where the bag holds less air than its
    /// zero-torque state at the angle. The paper's block diagram feeds Net_B's output to its
    /// mechanical model with no floor; this is that reading, for the paper's closed-form mode
    /// only. A neural plant pulls only as far as Net_B extrapolates inside its confidence box
    /// (its training torques are all at or above zero).
    Signed,
}

impl TorqueSign {
    /// The torque applied for the plant's `plant_torque_nm`.
    pub fn applied_nm(self, plant_torque_nm: f64) -> f64 {
        match self {
            TorqueSign::PushOnly => plant_torque_nm.max(0.0),
            TorqueSign::Signed => plant_torque_nm,
        }
    }
}

/// How the actuator is built, beyond its plant. The types hold the rules.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SoftActuatorConfig {
    /// From the joint coordinate to the bending angle, and the torque back.
    pub theta_map: ThetaMap,
    /// The joint's stops, between which the plant sees the angle.
    pub stops: Stops,
    /// The proportional valve.
    pub valve: ValveConfig,
    /// The relief valve opens above this gauge pressure (default 72 kPa, the top of the
    /// paper's confidence range). It vents through the flow sensor's line, so the sensor sees
    /// the air it lets out.
    pub relief_gauge_pa: Positive,
    /// A leak to atmosphere that the flow sensor does not see: volumetric flow (at actuator
    /// pressure) per pascal of gauge pressure, m^3/(s Pa). Zero: airtight.
    pub leak_m3_s_per_pa: NonNegative,
    /// The air mass the actuator starts with.
    pub initial_mass_kg: Positive,
    /// The bag is full at this mass: the valve delivers no more (for a neural plant, the largest
    /// mass its nets were fitted on; beyond it they would only extrapolate). `None`: no limit.
    pub max_mass_kg: Option<Positive>,
    /// Push-only (every physical mode) or signed (the paper's mode, if asked for).
    pub torque_sign: TorqueSign,
}

impl SoftActuatorConfig {
    /// The defaults (0.2 s valve delay, +-70 dm^3/min, 72 kPa relief, airtight) on a joint.
    pub fn new(theta_map: ThetaMap, initial_mass_kg: Positive) -> Self {
        SoftActuatorConfig {
            theta_map,
            stops: Stops::FULL,
            valve: ValveConfig::default(),
            relief_gauge_pa: Positive::constant(72_000.0),
            leak_m3_s_per_pa: NonNegative::ZERO,
            initial_mass_kg,
            max_mass_kg: None,
            torque_sign: TorqueSign::PushOnly,
        }
    }
}

/// Where the air went, kg. `initial + supplied - drawn - vented - leaked = current` holds to
/// rounding.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AirLedger {
    /// Mass at the start.
    pub initial_kg: f64,
    /// Brought in by the valve (positive flow).
    pub supplied_kg: f64,
    /// Drawn out by the valve (negative flow).
    pub drawn_kg: f64,
    /// Let out by the relief valve.
    pub vented_kg: f64,
    /// Lost through the leak.
    pub leaked_kg: f64,
}

impl AirLedger {
    /// What the ledger says the mass should be.
    pub fn balance_kg(&self) -> f64 {
        self.initial_kg + self.supplied_kg - self.drawn_kg - self.vented_kg - self.leaked_kg
    }
}

/// Something that happened to the actuator.
#[derive(Debug, Clone, PartialEq)]
pub enum ActuatorEvent {
    /// The relief valve opened.
    ReliefOpened {
        /// When.
        time_s: f64,
        /// The pressure the plant would have reached, gauge Pa.
        p_gauge_pa: f64,
    },
    /// The relief valve closed again.
    ReliefClosed {
        /// When.
        time_s: f64,
        /// Mass vented while it was open.
        vented_kg: f64,
    },
    /// The valve tried to draw more air than the actuator holds; the flow was cut.
    Empty {
        /// When.
        time_s: f64,
    },
    /// The bag reached its largest mass; inflow was cut.
    Full {
        /// When.
        time_s: f64,
    },
}

/// The actuator's state at the start of its last step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Readout {
    /// Simulated time, s.
    pub time_s: f64,
    /// Bending angle, rad.
    pub theta_rad: f64,
    /// Air mass, kg.
    pub mass_kg: f64,
    /// Gauge pressure, Pa.
    pub p_gauge_pa: f64,
    /// The plant's torque, N m (negative: the airbag would have to pull, i.e. it has lost
    /// contact).
    pub plant_torque_nm: f64,
    /// The torque applied: the plant's, floored at zero (an airbag only pushes) unless the
    /// actuator is [`TorqueSign::Signed`].
    pub torque_nm: f64,
    /// Flow delivered by the valve over the step, m^3/s.
    pub flow_m3_s: f64,
}

/// A soft pneumatic bending actuator on one joint.
///
/// Each step it takes the bending angle from the joint, evaluates its plant at its current air
/// mass, applies the relief valve, returns the push-only torque, and advances the air mass by
/// the delivered flow with Eq. 32 (density at the mean of this step's and the last step's
/// absolute pressure, as in the paper). As a [`JointTorque`] it returns the torque in the joint's
/// coordinate; a failure of the plant (a net refusing its input, the surrogate leaving its
/// domain) makes it push nothing from then on and is kept in [`SoftActuator::fault`].
#[derive(Debug)]
pub struct SoftActuator {
    config: SoftActuatorConfig,
    plant: Plant,
    valve: Valve,
    mass_kg: f64,
    previous_p_gauge_pa: Option<f64>,
    ledger: AirLedger,
    events: Vec<ActuatorEvent>,
    count: OutOfBoxCount,
    readout: Readout,
    venting: Option<f64>,
    flow_volume_m3: f64,
    flow_time_s: f64,
    fault: Option<ActuatorError>,
    empty: bool,
    full: bool,
    /// A hole in the bag that the flow sensor does not see, m^2 (an injected fault).
    hole_area_m2: f64,
    /// Air lost through the hole so far, kg (also in the ledger's `leaked_kg`): the mass
    /// increment is linear in the flow, so the hole's share of the leak's increment is its share
    /// of the leak's flow.
    hole_leaked_kg: f64,
    /// |delivered - what a healthy valve would deliver| integrated since the last take, m^3.
    valve_deviation_m3: f64,
}

impl SoftActuator {
    /// An actuator holding `config.initial_mass_kg` of air.
    pub fn new(config: SoftActuatorConfig, plant: Plant) -> SoftActuator {
        SoftActuator {
            valve: Valve::new(config.valve),
            mass_kg: config.initial_mass_kg.get(),
            ledger: AirLedger {
                initial_kg: config.initial_mass_kg.get(),
                ..AirLedger::default()
            },
            config,
            plant,
            previous_p_gauge_pa: None,
            events: Vec::new(),
            count: OutOfBoxCount::default(),
            readout: Readout::default(),
            venting: None,
            flow_volume_m3: 0.0,
            flow_time_s: 0.0,
            fault: None,
            empty: false,
            full: false,
            hole_area_m2: 0.0,
            hole_leaked_kg: 0.0,
            valve_deviation_m3: 0.0,
        }
    }

    /// How far a faulty valve's delivery has been from a healthy valve's under the same
    /// commands since the last call, as volume (m^3, |difference| integrated): the
    /// simulation's account of a valve fault, never the controller's. Zero without a fault.
    pub fn take_valve_deviation_m3(&mut self) -> f64 {
        std::mem::take(&mut self.valve_deviation_m3)
    }

    /// Opens a hole of `area_m2` in the bag from now on (a leak or a puncture the flow sensor
    /// does not see): air leaves through it as through a sharp-edged orifice
    /// ([`crate::fault::orifice_flow_m3_s`]) and is counted in [`AirLedger::leaked_kg`].
    pub fn open_hole(&mut self, area_m2: f64) {
        self.hole_area_m2 = area_m2.max(0.0);
    }

    /// The flow out through the leak the scenario gives and any hole, at gauge pressure `p`
    /// (Pa), as volume at the bag's pressure, m^3/s (>= 0).
    /// Also the part of it through the hole.
    fn leak_out_m3_s(&self, p: f64) -> (f64, f64) {
        let mut out = self.config.leak_m3_s_per_pa.get() * p.max(0.0);
        let mut hole = 0.0;
        if self.hole_area_m2 > 0.0 {
            let gas = self.plant.gas();
            let density = softleg_pneumatics::gas::density_kg_m3(p + gas.p_atm_pa, gas.temp_k);
            hole = crate::fault::orifice_flow_m3_s(self.hole_area_m2, p, density);
            out += hole;
        }
        (out, hole)
    }

    /// The hole's share (`hole_out` of `leak_out`, m^3/s) of the leak's mass increment
    /// `dm_leak` (kg, <= 0) into its own account.
    fn note_hole(&mut self, dm_leak: f64, hole_out: f64, leak_out: f64) {
        if hole_out > 0.0 {
            self.hole_leaked_kg -= dm_leak * hole_out / leak_out;
        }
    }

    /// The valve's flow over the step from `time_s`, and a faulty valve's departure from a
    /// healthy one's kept in the account.
    fn delivered_m3_s(&mut self, time_s: f64, dt_s: f64) -> f64 {
        let flow = self.valve.delivered_m3_s(time_s, dt_s);
        if self.valve.fault().is_some() {
            self.valve_deviation_m3 += (flow - self.valve.healthy_m3_s(time_s)).abs() * dt_s;
        }
        flow
    }

    /// Air lost through an injected hole so far, kg (part of [`AirLedger::leaked_kg`]).
    pub fn hole_leaked_kg(&self) -> f64 {
        self.hole_leaked_kg
    }

    /// The valve, to inject a fault into it or shut it.
    pub fn valve_mut(&mut self) -> &mut Valve {
        &mut self.valve
    }

    /// The configuration.
    pub fn config(&self) -> &SoftActuatorConfig {
        &self.config
    }

    /// The plant.
    pub fn plant(&self) -> &Plant {
        &self.plant
    }

    /// Air mass now, kg.
    pub fn mass_kg(&self) -> f64 {
        self.mass_kg
    }

    /// The state at the start of the last step.
    pub fn readout(&self) -> &Readout {
        &self.readout
    }

    /// Where the air went.
    pub fn ledger(&self) -> &AirLedger {
        &self.ledger
    }

    /// Relief and empty events so far.
    pub fn events(&self) -> &[ActuatorEvent] {
        &self.events
    }

    /// Guarded net evaluations of the plant so far, and how many were outside the box.
    pub fn out_of_box(&self) -> OutOfBoxCount {
        self.count
    }

    /// The first plant failure, if any.
    pub fn fault(&self) -> Option<&ActuatorError> {
        self.fault.as_ref()
    }

    /// Takes the first plant failure out (to report it as the cause of a stopped run).
    pub fn take_fault(&mut self) -> Option<ActuatorError> {
        self.fault.take()
    }

    /// Whether the last step found the bag empty (outflow cut).
    pub fn is_empty(&self) -> bool {
        self.empty
    }

    /// Whether the last step found the bag full (inflow cut).
    pub fn is_full(&self) -> bool {
        self.full
    }

    /// The valve (commanded flow, configuration).
    pub fn valve(&self) -> &Valve {
        &self.valve
    }

    /// Commands a flow at `time_s` (it arrives after the valve's dead time, which may depend
    /// on the pressure of the last step); returns it saturated.
    pub fn command_flow(&mut self, time_s: f64, flow_m3_s: f64) -> f64 {
        self.valve
            .command(time_s, flow_m3_s, self.readout.p_gauge_pa)
    }

    /// The gauge pressure (Pa) a sensor on the actuator reads at this bending angle now, and the
    /// plant's torque (N m) there: evaluated, not predicted; counted as guarded evaluations.
    pub fn sense(&mut self, theta_rad: f64) -> Result<(f64, f64), ActuatorError> {
        let theta_rad = self.config.stops.hold(theta_rad);
        self.plant
            .evaluate(self.mass_kg, theta_rad, &mut self.count)
    }

    /// The pressure (gauge Pa) and the plant's torque (N m) at this bending angle now, as
    /// [`SoftActuator::sense`] gives them, for an observer: not counted as guarded evaluations,
    /// and NaN where the plant refuses the state.
    pub fn peek(&self, theta_rad: f64) -> (f64, f64) {
        let theta_rad = self.config.stops.hold(theta_rad);
        let mut uncounted = OutOfBoxCount::default();
        self.plant
            .evaluate(self.mass_kg, theta_rad, &mut uncounted)
            .unwrap_or((f64::NAN, f64::NAN))
    }

    /// The mean delivered flow since the last call (what a flow meter averaging over its sample
    /// period reports), m^3/s; zero if no time has passed.
    pub fn take_mean_flow_m3_s(&mut self) -> f64 {
        let mean = if self.flow_time_s > 0.0 {
            self.flow_volume_m3 / self.flow_time_s
        } else {
            0.0
        };
        self.flow_volume_m3 = 0.0;
        self.flow_time_s = 0.0;
        mean
    }

    /// One step of `dt_s` starting at `time_s` with the joint at bending angle `theta_rad`
    /// (held between the stops): returns the actuator torque (in the bending sense; >= 0 unless
    /// [`TorqueSign::Signed`]) to apply over the step.
    pub fn step(&mut self, theta_rad: f64, time_s: f64, dt_s: f64) -> Result<f64, ActuatorError> {
        let theta_rad = self.config.stops.hold(theta_rad);
        let (mut p, mut tau) = self.plant.step(self.mass_kg, theta_rad, &mut self.count)?;
        let cap = self.config.relief_gauge_pa.get();
        if p > cap {
            let m_cap = self
                .plant
                .mass_at_pressure_kg(theta_rad, cap, self.mass_kg)?
                .min(self.mass_kg);
            let vented = self.mass_kg - m_cap;
            self.ledger.vented_kg += vented;
            // The relief valve sits on the line side of the flow sensor, so the sensor sees the
            // vented air leave (as volume at the cap's density). Otherwise the estimator's
            // integrated mass would keep air the actuator no longer holds.
            let gas = self.plant.gas();
            let density = softleg_pneumatics::gas::density_kg_m3(cap + gas.p_atm_pa, gas.temp_k);
            self.flow_volume_m3 -= vented / density;
            self.mass_kg = m_cap;
            if self.venting.is_none() {
                self.events.push(ActuatorEvent::ReliefOpened {
                    time_s,
                    p_gauge_pa: p,
                });
            }
            *self.venting.get_or_insert(0.0) += vented;
            self.plant.reset_prediction();
            (p, tau) = self.plant.step(self.mass_kg, theta_rad, &mut self.count)?;
            p = p.min(cap);
        } else if let Some(vented_kg) = self.venting.take() {
            self.events
                .push(ActuatorEvent::ReliefClosed { time_s, vented_kg });
        }
        let applied = self.config.torque_sign.applied_nm(tau);

        let flow = self.delivered_m3_s(time_s, dt_s);
        let gas = self.plant.gas();
        let thermal = Thermal::Isothermal { temp_k: gas.temp_k };
        let sample = |flow_m3_s: f64, p_gauge_pa: f64| FlowSample {
            time_s,
            flow_m3_s,
            p_gauge_pa,
            p_atm_pa: gas.p_atm_pa,
            temp_k: gas.temp_k,
        };
        let previous = sample(0.0, self.previous_p_gauge_pa.unwrap_or(p));
        let reference = FlowReference::LinePressure;
        let mut dm_flow = mass_increment_kg(&previous, &sample(flow, p), dt_s, thermal, reference);
        let (leak_out, hole_out) = self.leak_out_m3_s(p);
        let dm_leak = mass_increment_kg(&previous, &sample(-leak_out, p), dt_s, thermal, reference);
        self.note_hole(dm_leak, hole_out, leak_out);
        // The valve cannot draw out air that is not there: keep a tenth of the start mass.
        let floor = 0.1 * self.config.initial_mass_kg.get();
        let mut delivered = flow;
        let empty = self.mass_kg + dm_flow + dm_leak < floor;
        if empty {
            let allowed = (floor - self.mass_kg - dm_leak).min(0.0);
            if dm_flow < 0.0 {
                delivered = flow * (allowed / dm_flow).clamp(0.0, 1.0);
                dm_flow = allowed;
            }
            if !self.empty {
                self.events.push(ActuatorEvent::Empty { time_s });
            }
        }
        self.empty = empty;
        let full = self
            .config
            .max_mass_kg
            .is_some_and(|max| self.mass_kg + dm_flow + dm_leak > max.get());
        if full {
            let max = self.config.max_mass_kg.map_or(f64::INFINITY, Positive::get);
            let allowed = (max - self.mass_kg - dm_leak).max(0.0);
            if dm_flow > allowed {
                delivered = if dm_flow > 0.0 {
                    flow * (allowed / dm_flow)
                } else {
                    flow
                };
                dm_flow = allowed;
            }
            if !self.full {
                self.events.push(ActuatorEvent::Full { time_s });
            }
        }
        self.full = full;
        if dm_flow >= 0.0 {
            self.ledger.supplied_kg += dm_flow;
        } else {
            self.ledger.drawn_kg -= dm_flow;
        }
        self.ledger.leaked_kg -= dm_leak;
        self.readout = Readout {
            time_s,
            theta_rad,
            mass_kg: self.mass_kg,
            p_gauge_pa: p,
            plant_torque_nm: tau,
            torque_nm: applied,
            flow_m3_s: delivered,
        };
        self.mass_kg += dm_flow + dm_leak;
        self.previous_p_gauge_pa = Some(p);
        self.flow_volume_m3 += delivered * dt_s;
        self.flow_time_s += dt_s;
        Ok(applied)
    }
}

impl JointTorque for SoftActuator {
    fn torque(&mut self, joint: &JointState) -> f64 {
        if self.fault.is_some() {
            return 0.0;
        }
        let map = self.config.theta_map;
        match self.step(map.theta(joint.q_rad), joint.time_s, joint.dt_s) {
            Ok(tau) => map.joint_torque(tau),
            Err(e) => {
                self.fault = Some(e);
                0.0
            }
        }
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]

    use softleg_bench::actuator::{Actuator, GasConditions};
    use softleg_nets::OutsidePolicy;

    use super::*;
    use crate::{PlantModel, Prediction};

    /// An actuator on the surrogate at `mass_kg`, valve shut.
    fn actuator(mass_kg: f64, torque_sign: TorqueSign) -> SoftActuator {
        let plant = Plant::new(
            PlantModel::Surrogate(Actuator::default_calibrated()),
            GasConditions::default(),
            OutsidePolicy::Clamp,
            Prediction::Direct,
        )
        .unwrap();
        let mut config =
            SoftActuatorConfig::new(ThetaMap::IDENTITY, Positive::new(mass_kg).unwrap());
        config.torque_sign = torque_sign;
        SoftActuator::new(config, plant)
    }

    #[test]
    fn below_its_zero_torque_mass_only_a_signed_bag_pulls() {
        // The surrogate's free state at 157.1 deg holds about 2.76 g (docs/03-bench.md, calibration);
        // with a gram less the plant's torque is a pull.
        let theta = 157.1f64.to_radians();
        let mut push = actuator(1.76e-3, TorqueSign::PushOnly);
        let mut signed = actuator(1.76e-3, TorqueSign::Signed);
        let pushed = push.step(theta, 0.0, 0.002).unwrap();
        let pulled = signed.step(theta, 0.0, 0.002).unwrap();
        let plant = signed.readout().plant_torque_nm;
        assert!(plant < -1.0, "plant torque {plant} N m");
        assert_eq!(pushed, 0.0);
        assert_eq!(pulled, plant);
        assert_eq!(push.readout().plant_torque_nm, plant);
        // Above it both give the same push.
        let mut push = actuator(3.5e-3, TorqueSign::PushOnly);
        let mut signed = actuator(3.5e-3, TorqueSign::Signed);
        let a = push.step(theta, 0.0, 0.002).unwrap();
        assert!(a > 1.0);
        assert_eq!(a, signed.step(theta, 0.0, 0.002).unwrap());
    }
}
