//! What turns air mass and bending angle into pressure and torque.

use softleg_units::convert::{g_to_kg, kg_to_g, kpa_to_pa, pa_to_kpa};
use std::sync::Arc;

use softleg_bench::solve::{self, Ends, Method, SolveError};
use softleg_bench::{Actuator, GasConditions};
use softleg_nets::{Net, OutOfBoxCount, OutsidePolicy};
use softleg_pneumatics::BackwardDifference;

use crate::ActuatorError;

/// The physics behind the actuator.
#[derive(Debug, Clone)]
pub enum PlantModel {
    /// The paper's plant: pressure `P = Net_A(M, theta)`, torque `tau = Net_B(M, P)`.
    Nets {
        /// Net_A: (mass_g, angle_deg) -> pressure_kpa.
        net_a: Arc<Net>,
        /// Net_B: (mass_g, pressure_kpa) -> torque_nm.
        net_b: Arc<Net>,
    },
    /// The calibrated physical surrogate of the bench crate (ideal gas in a chamber whose
    /// volume follows angle and pressure, torque from virtual work). The nets then only
    /// estimate, as they would on a real actuator.
    Surrogate(Actuator),
}

/// How pressure and torque follow the state within a step (`[nets] prediction` in a scenario).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Prediction {
    /// Evaluated at the current mass and angle.
    #[default]
    Direct,
    /// The paper's first-order backward-difference form (Eq. 14-15): `x(n+1) = 2 f(n) - f(n-1)`.
    BackwardDifference,
}

/// A plant: a model, the gas it holds, how far its nets may be trusted, and the prediction form.
#[derive(Debug, Clone)]
pub struct Plant {
    model: PlantModel,
    gas: GasConditions,
    policy: OutsidePolicy,
    prediction: Prediction,
    predict_p: BackwardDifference,
    predict_tau: BackwardDifference,
}

/// How the net plant inverts its monotonic nets for an air mass (g): 60 halvings, which close the
/// nets' mass box to far below a microgram.
const MASS_SOLVE: Method = Method::bisection(60);

impl Plant {
    /// A plant from a model. Net plants are checked for the inputs and outputs they need.
    pub fn new(
        model: PlantModel,
        gas: GasConditions,
        policy: OutsidePolicy,
        prediction: Prediction,
    ) -> Result<Plant, ActuatorError> {
        if let PlantModel::Nets { net_a, net_b } = &model {
            net_a.expect_shape(&["mass_g", "angle_deg"], &["pressure_kpa"], "Net_A")?;
            net_b.expect_shape(&["mass_g", "pressure_kpa"], &["torque_nm"], "Net_B")?;
        }
        if !(gas.temp_k > 0.0 && gas.p_atm_pa > 0.0) {
            return Err(ActuatorError::GasConditions {
                temp_k: gas.temp_k,
                p_atm_pa: gas.p_atm_pa,
            });
        }
        Ok(Plant {
            model,
            gas,
            policy,
            prediction,
            predict_p: BackwardDifference::default(),
            predict_tau: BackwardDifference::default(),
        })
    }

    /// The model.
    pub fn model(&self) -> &PlantModel {
        &self.model
    }

    /// The gas conditions (temperature and atmosphere).
    pub fn gas(&self) -> GasConditions {
        self.gas
    }

    /// Gauge pressure (Pa) and torque (N m) at this mass and bending angle, evaluated now,
    /// with no prediction and no history. Net evaluations are counted in `count`.
    pub fn evaluate(
        &self,
        mass_kg: f64,
        theta_rad: f64,
        count: &mut OutOfBoxCount,
    ) -> Result<(f64, f64), ActuatorError> {
        match &self.model {
            PlantModel::Nets { net_a, net_b } => {
                let mass_g = kg_to_g(mass_kg);
                let mut out = [0.0];
                net_a.eval_guarded(
                    &[mass_g, theta_rad.to_degrees()],
                    &mut out,
                    self.policy,
                    count,
                )?;
                let p_kpa = out[0];
                net_b.eval_guarded(&[mass_g, p_kpa], &mut out, self.policy, count)?;
                Ok((kpa_to_pa(p_kpa), out[0]))
            }
            PlantModel::Surrogate(actuator) => {
                let s = actuator.state(mass_kg, theta_rad, self.gas)?;
                Ok((s.p_gauge_pa, s.torque_nm))
            }
        }
    }

    /// As [`Plant::evaluate`], then through the prediction form; call once per step.
    pub fn step(
        &mut self,
        mass_kg: f64,
        theta_rad: f64,
        count: &mut OutOfBoxCount,
    ) -> Result<(f64, f64), ActuatorError> {
        let (p, tau) = self.evaluate(mass_kg, theta_rad, count)?;
        Ok(match self.prediction {
            Prediction::Direct => (p, tau),
            Prediction::BackwardDifference => (self.predict_p.push(p), self.predict_tau.push(tau)),
        })
    }

    /// Forgets the prediction history (after a relief valve changed the mass abruptly).
    pub fn reset_prediction(&mut self) {
        self.predict_p.reset();
        self.predict_tau.reset();
    }

    /// The air mass at which the gauge pressure is `p_gauge_pa` at this angle (for the relief
    /// valve). Exact for the surrogate; bisection on the monotonic Net_A otherwise, with the
    /// mass held inside the net's box. Not counted as guarded evaluations.
    pub fn mass_at_pressure_kg(
        &self,
        theta_rad: f64,
        p_gauge_pa: f64,
        mass_hi_kg: f64,
    ) -> Result<f64, ActuatorError> {
        match &self.model {
            PlantModel::Surrogate(actuator) => {
                Ok(actuator.mass_kg(theta_rad, p_gauge_pa, self.gas))
            }
            PlantModel::Nets { net_a, .. } => {
                let [m_box, a_box] = [&net_a.inputs()[0], &net_a.inputs()[1]];
                let angle = theta_rad.to_degrees().clamp(a_box.min, a_box.max);
                let target = pa_to_kpa(p_gauge_pa);
                let excess_kpa =
                    |m_g: f64| Ok(net_a.eval1(&[m_g.clamp(m_box.min, m_box.max), angle])? - target);
                let [lo, hi] = nets_mass_span_g(net_a, angle);
                let bracket = [lo, kg_to_g(mass_hi_kg).clamp(lo, hi)];
                Ok(g_to_kg(solve::increasing_root(
                    excess_kpa,
                    bracket,
                    Ends::Clamp,
                    MASS_SOLVE,
                )?))
            }
        }
    }

    /// The masses to solve over at this angle, kg: for the nets, from the bottom of Net_A's box
    /// to the most air its data hold at this angle (the top of its hull's chord there); `None`
    /// for the surrogate, which has no edge of its own. Solving along the mass above it would
    /// read the nets where they only extrapolate (at 40 deg the shipped nets' chord ends at
    /// 2.9 g; the box runs to 9.8 g).
    pub fn mass_span_kg(&self, theta_rad: f64) -> Option<[f64; 2]> {
        match &self.model {
            PlantModel::Surrogate(_) => None,
            PlantModel::Nets { net_a, .. } => {
                let [lo, hi] = nets_mass_span_g(net_a, theta_rad.to_degrees());
                Some([g_to_kg(lo), g_to_kg(hi)])
            }
        }
    }

    /// The pre-inflated free state: the air mass at which the plant's torque is zero at this
    /// angle (the paper's start states: 1.2 g at 60 deg, 0.77 g at 40 deg).
    pub fn free_mass_kg(&self, theta_rad: f64) -> Result<f64, ActuatorError> {
        match &self.model {
            PlantModel::Surrogate(actuator) => {
                Ok(actuator.equilibrium(theta_rad, 0.0, self.gas)?.mass_kg)
            }
            PlantModel::Nets { net_a, net_b } => {
                let m_box = &net_a.inputs()[0];
                let angle_deg = theta_rad.to_degrees();
                // Plain evaluation: clamping the pressure to the box edge would move the root.
                let torque = |m_g: f64| -> Result<f64, ActuatorError> {
                    let p_kpa = net_a.eval1(&[m_g, angle_deg])?;
                    Ok(net_b.eval1(&[m_g, p_kpa])?)
                };
                let no_free_state = || ActuatorError::NoFreeState {
                    angle_deg: theta_rad.to_degrees(),
                    mass_min_g: m_box.min,
                    mass_max_g: m_box.max,
                };
                let bracket = nets_mass_span_g(net_a, angle_deg);
                let free_g = solve::increasing_root(torque, bracket, Ends::Refuse, MASS_SOLVE)
                    .map_err(|e| match e {
                        SolveError::Function(e) => e,
                        _ => no_free_state(),
                    })?;
                Ok(g_to_kg(free_g))
            }
        }
    }
}

/// The masses to solve over at `angle_deg`, g: from the bottom of Net_A's box up to the top of
/// its hull's chord there (the most air its data hold at that angle), or the whole box where it
/// has no hull or the angle is off the hull. Only the top is cut: above the data a net's
/// pressure and torque need not keep rising with the mass, and a root found there is the net's
/// extrapolation, not the bag's.
fn nets_mass_span_g(net_a: &Net, angle_deg: f64) -> [f64; 2] {
    let m_box = &net_a.inputs()[0];
    let top = net_a
        .hull()
        .and_then(|h| h.chord_at(angle_deg))
        .map_or(m_box.max, |[_, hi]| hi.min(m_box.max));
    [m_box.min, top.max(m_box.min)]
}
