//! A channel's valve timing: the dead-time schedule the scenario steps the valve through, the
//! box's identification of the dead time, the dead time its controller is given, and the
//! account of how far the identification was from the truth.

use softleg_actuator::{DeadTimes, DelayIdentifier, FlowDirection, IdentifierConfig, Valve};
use softleg_units::NonNegative;

use crate::file::{ActuatorSpec, Compensation};

/// A commanded flow at least this large moves air (1 dm^3/min), m^3/s: the identification is
/// judged only then.
const MOVING_M3_S: f64 = 1.0 / 60_000.0;

/// How long after a change of the true dead time (or the start) the identification is given to
/// follow before it is judged, s (the target: within 2 s of each step).
pub(crate) const SETTLE_S: f64 = 2.0;

/// A change of the true dead time larger than this restarts the settling time, s.
const STEP_S: f64 = 0.005;

/// The identification's figures of a run.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct DelayFigures {
    /// The identified dead time at the end, inflating (or both ways), s.
    pub identified_s: f64,
    /// Venting's, with one estimate per direction.
    pub identified_vent_s: Option<f64>,
    /// RMS of identified minus true over the periods that moved air, s.
    pub error_rms_s: Option<f64>,
    /// Largest |identified - true| over the periods that moved air, from 2 s after each
    /// change of the true dead time, s.
    pub error_max_settled_s: Option<f64>,
}

/// See the module docs.
#[derive(Debug, Clone)]
pub(crate) struct ValveTiming {
    compensation: Compensation,
    /// The dead time the box assumes (`fixed`), s.
    assumed_s: f64,
    /// `(from time_s, base dead time)`, in time order, and the next one due.
    schedule: Vec<(f64, NonNegative)>,
    next: usize,
    identifier: DelayIdentifier,
    per_direction: bool,
    mask_saturated: bool,
    /// The truth and the estimate of the last sample, s.
    last: Option<(f64, f64)>,
    /// Per direction (inflating, venting), the truth at its last change and when it came.
    step: [Option<(f64, f64)>; 2],
    square_error: f64,
    moving_samples: u64,
    max_settled_s: Option<f64>,
}

impl ValveTiming {
    /// The timing of actuator `a`, its box sampling every `period_s` with a flow meter of noise
    /// `noise_m3_s`.
    pub fn new(a: &ActuatorSpec, period_s: f64, noise_m3_s: f64) -> ValveTiming {
        let (compensation, assumed_s) = a.compensation();
        let spec = a.identify.clone();
        let identifier = DelayIdentifier::new(IdentifierConfig {
            period_s,
            max_delay_s: spec.max_delay_s.get(),
            window_s: spec.window_s.get(),
            per_direction: spec.per_direction,
            prior: DeadTimes::both(assumed_s),
            min_confidence: spec.min_confidence.get(),
            noise_m3_s,
        });
        ValveTiming {
            compensation,
            assumed_s,
            schedule: a
                .valve
                .delay_schedule
                .iter()
                .flatten()
                .map(|[t, d]| (t.get(), *d))
                .collect(),
            next: 0,
            identifier,
            per_direction: spec.per_direction,
            mask_saturated: spec.mask_saturated,
            last: None,
            step: [None, None],
            square_error: 0.0,
            moving_samples: 0,
            max_settled_s: None,
        }
    }

    /// The dead time the box assumes, s (its prior, and its belief under `fixed`).
    pub fn assumed_s(&self) -> f64 {
        self.assumed_s
    }

    /// A box that restarts: its identifier back at its prior, with no evidence (the account
    /// of the run goes on).
    pub fn restart(&mut self) {
        self.identifier = DelayIdentifier::new(*self.identifier.config());
    }

    /// Steps the valve's dead time as the schedule has it due at `t`.
    pub fn apply_due(&mut self, t: f64, valve: &mut Valve) {
        while let Some(&(from_s, delay)) = self.schedule.get(self.next) {
            if from_s > t + 1e-9 {
                break;
            }
            valve.set_base_delay_s(delay);
            self.next += 1;
        }
    }

    /// Takes the flow meter's reading of the period that ends now; `usable` is false where the
    /// box knows the command could not show at the meter.
    pub fn observe(&mut self, flow_reading_m3_s: f64, usable: bool) {
        self.identifier.observe(flow_reading_m3_s, usable);
    }

    /// Takes the command issued this period: at the valve's limit it counts as saturated only
    /// with `mask_saturated` (the simulated valve delivers its limit exactly).
    pub fn note_command(&mut self, issued_m3_s: f64, valve: &Valve) {
        let saturated = self.mask_saturated && valve.is_saturated(issued_m3_s);
        self.identifier.note_command(issued_m3_s, saturated);
    }

    /// The identifier's confidence now, in the direction of the valve's last command (0..1).
    pub fn confidence(&self, valve: &Valve) -> f64 {
        self.identifier.confidence().of(valve.last_direction())
    }

    /// What the box takes for the dead times now (`p_true_pa` for the known ones): assumed,
    /// identified or true. With compensation off the box still counts the air in flight under
    /// its assumed dead time for its own limits.
    pub fn believed(&self, valve: &Valve, p_true_pa: f64) -> DeadTimes {
        match self.compensation {
            Compensation::Off | Compensation::Fixed => DeadTimes::both(self.assumed_s),
            Compensation::Identified => self.identifier.estimate(),
            Compensation::Known => valve.dead_times_s(p_true_pa),
        }
    }

    /// The dead times the controller's predictor is given: what the box believes, or none
    /// when compensation is off.
    pub fn for_controller(&self, believed: DeadTimes) -> DeadTimes {
        match self.compensation {
            Compensation::Off => DeadTimes::both(0.0),
            _ => believed,
        }
    }

    /// The range of dead times the box's monitor accepts, when the box identifies its dead
    /// time or is told it: any the identifier may find, s. (One dead time for every command
    /// kept would call each change of it a fault: commands issued before a change keep the
    /// dead time they had.)
    pub fn monitor_band_s(&self) -> Option<[f64; 2]> {
        matches!(
            self.compensation,
            Compensation::Identified | Compensation::Known
        )
        .then(|| [0.0, self.identifier.config().max_delay_s])
    }

    /// Accounts this period at `t`: the true dead time against the identified one, in the
    /// direction of the last command, when the valve is moving air; a change of the truth in a
    /// direction restarts that direction's settling time. Returns (true, identified).
    pub fn account(&mut self, t: f64, valve: &Valve, p_true_pa: f64) -> (f64, f64) {
        let direction = FlowDirection::of(valve.commanded_m3_s(), valve.last_direction());
        let truth = valve.dead_times_s(p_true_pa).of(direction);
        let found = self.identifier.estimate().of(direction);
        let step = &mut self.step[match direction {
            FlowDirection::Inflate => 0,
            FlowDirection::Vent => 1,
        }];
        match step {
            Some((at, _)) if (truth - *at).abs() <= STEP_S => {}
            _ => *step = Some((truth, t)),
        }
        let settled = step.is_some_and(|(_, from)| t >= from + SETTLE_S);
        if valve.commanded_m3_s().abs() >= MOVING_M3_S {
            let e = found - truth;
            self.square_error += e * e;
            self.moving_samples += 1;
            if settled {
                self.max_settled_s = Some(self.max_settled_s.map_or(e.abs(), |m| m.max(e.abs())));
            }
        }
        self.last = Some((truth, found));
        (truth, found)
    }

    /// The true and the identified dead time of the last period accounted, s (NaN before).
    pub fn last(&self) -> (f64, f64) {
        self.last.unwrap_or((f64::NAN, f64::NAN))
    }

    /// The run's figures.
    pub fn figures(&self) -> DelayFigures {
        let found = self.identifier.estimate();
        DelayFigures {
            identified_s: found.inflate_s,
            identified_vent_s: self.per_direction.then_some(found.vent_s),
            error_rms_s: (self.moving_samples > 0)
                .then(|| (self.square_error / self.moving_samples as f64).sqrt()),
            error_max_settled_s: self.max_settled_s,
        }
    }
}
