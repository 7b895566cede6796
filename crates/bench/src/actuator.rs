//! The surrogate actuator: chamber volume `V(theta, P)`, and torque from it by virtual work.
//!
//! The paper's actuator is a stack of six TPU-coated fabric airbags (140 mm x 130 mm each)
//! between two hinged plates. Its measurements were never published, so this model stands in
//! for the hardware. It is built so that its torque and its volume are two faces of one energy
//! function, as they are for any real actuator:
//!
//! * `V(theta, P) = A(theta) g(P)`: the gas volume at bending angle `theta` (rad) and gauge
//!   pressure `P` (Pa). `A(theta) = V_ref theta^n` is the volume the plates allow at zero gauge
//!   pressure (`n < 1`: each extra degree of opening adds less room), and
//!   `g(P) = 1 + kappa P0 (1 - exp(-P / P0))` is the fabric's bulge, stiffening as the weave
//!   straightens. Below atmospheric pressure the bags collapse, `g(P) = exp(kappa P)`, which
//!   meets the positive branch with the same value and slope at `P = 0`.
//! * Pressure torque from the co-energy `W*(theta, P) = integral of V dp from 0 to P`:
//!   `tau_p = dW*/dtheta at constant P = A'(theta) G(P)`, with `G(P) = integral of g from 0 to P`.
//! * Output torque `tau = tau_p - tau_e(theta)`, less the fabric's elastic torque
//!   `tau_e = k0 + k1 theta` that resists opening.
//!
//! Consequences checked by tests: `d tau / d P = d V / d theta` (Maxwell's relation), no net
//! work around a closed `(theta, P)` loop, and the monotonic trends the paper describes.
//! The six parameters are fitted to the paper's static operating points in [`crate::calibration`].

use std::convert::Infallible;

use serde::{Deserialize, Serialize};
use softleg_pneumatics::gas::{AIR_MOLAR_MASS_KG_PER_MOL as MU, GAS_CONSTANT_J_PER_MOL_K as R};

use softleg_units::convert::{kg_to_g, pa_to_kpa};

use crate::solve::{self, Ends, Method, SolveError};
use crate::{BenchError, DomainError};

/// The surrogate's parameters, in SI units. [`Default`] is the calibration to the paper.
///
/// They stay plain numbers, not checked types: the calibration's Levenberg-Marquardt moves them
/// as one vector. A bench protocol that sets them is checked by [`ActuatorParams::check`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ActuatorParams {
    /// `V_ref`: chamber volume at 1 rad and zero gauge pressure.
    pub volume_at_1_rad_m3: f64,
    /// `n`: exponent of the volume-angle law `A(theta) = V_ref theta^n`.
    pub volume_exponent: f64,
    /// `kappa`: relative volume growth per pascal at zero gauge pressure.
    pub compliance_per_pa: f64,
    /// `P0`: pressure scale over which the fabric's compliance fades.
    pub compliance_fade_pa: f64,
    /// `k0`: elastic torque of the fabric at zero angle.
    pub elastic_torque_nm: f64,
    /// `k1`: growth of the elastic torque per radian of opening.
    pub elastic_stiffness_nm_per_rad: f64,
}

impl ActuatorParams {
    /// Every parameter finite; the volume scale, its exponent and the compliance's fade
    /// pressure above zero (no chamber, no growth or no fade has no model).
    pub fn check(&self) -> Result<(), BenchError> {
        let positive = [
            ("volume_at_1_rad_m3", self.volume_at_1_rad_m3),
            ("volume_exponent", self.volume_exponent),
            ("compliance_fade_pa", self.compliance_fade_pa),
        ];
        let finite = [
            ("compliance_per_pa", self.compliance_per_pa),
            ("elastic_torque_nm", self.elastic_torque_nm),
            (
                "elastic_stiffness_nm_per_rad",
                self.elastic_stiffness_nm_per_rad,
            ),
        ];
        let bad = positive
            .iter()
            .find(|(_, v)| !(v.is_finite() && *v > 0.0))
            .map(|&(name, value)| (name, value, "> 0"))
            .or_else(|| {
                finite
                    .iter()
                    .find(|(_, v)| !v.is_finite())
                    .map(|&(name, value)| (name, value, "finite"))
            });
        match bad {
            Some((name, value, rule)) => Err(BenchError::ActuatorParam { name, value, rule }),
            None => Ok(()),
        }
    }
}

/// The calibrated parameters, as [`crate::calibration::calibrate`] finds them (rounded to 6
/// significant digits); also `calibration::CALIBRATED`.
pub const CALIBRATED: ActuatorParams = ActuatorParams {
    volume_at_1_rad_m3: 0.870118e-3,
    volume_exponent: 0.820357,
    compliance_per_pa: 0.0287003e-3,
    compliance_fade_pa: 49933.0,
    elastic_torque_nm: 0.184500,
    elastic_stiffness_nm_per_rad: 0.939368,
};

impl Default for ActuatorParams {
    /// The calibration to the paper's six static points ([`CALIBRATED`], reproduced by
    /// [`crate::calibration::calibrate`]; the test `shipped_parameters_are_the_calibration`
    /// checks they agree).
    fn default() -> Self {
        CALIBRATED
    }
}

/// Upper end of the model's pressure domain (gauge): beyond it the fabric is taken to be
/// outside anything the surrogate describes. The paper inflated to 100 kPa (its Fig. 4).
pub const MAX_PRESSURE_PA: f64 = 150_000.0;

/// The actuator model: [`ActuatorParams`] plus the gas conditions it works in.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Actuator {
    /// Geometry and fabric parameters.
    pub params: ActuatorParams,
}

/// An equilibrium state of the actuator, in SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActuatorState {
    /// Bending angle.
    pub angle_rad: f64,
    /// Output torque (positive: opens the joint).
    pub torque_nm: f64,
    /// Air mass inside.
    pub mass_kg: f64,
    /// Gauge pressure inside.
    pub p_gauge_pa: f64,
    /// Gas volume.
    pub volume_m3: f64,
}

/// The gas conditions: temperature and atmospheric pressure.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GasConditions {
    /// Air temperature inside the actuator.
    pub temp_k: f64,
    /// Atmospheric pressure outside.
    pub p_atm_pa: f64,
}

impl Default for GasConditions {
    /// 25 °C (the paper's) and the standard atmosphere.
    fn default() -> Self {
        GasConditions {
            temp_k: 298.15,
            p_atm_pa: softleg_pneumatics::STANDARD_ATMOSPHERE_PA,
        }
    }
}

impl Actuator {
    /// The model with these parameters.
    pub fn new(params: ActuatorParams) -> Self {
        Actuator { params }
    }

    /// The model calibrated to the paper ([`ActuatorParams::default`]).
    pub fn default_calibrated() -> Self {
        Actuator::new(ActuatorParams::default())
    }

    /// `A(theta)`: volume at zero gauge pressure.
    pub fn base_volume_m3(&self, angle_rad: f64) -> f64 {
        self.params.volume_at_1_rad_m3 * angle_rad.powf(self.params.volume_exponent)
    }

    /// `A'(theta)`: how fast the zero-pressure volume grows with angle (m³/rad).
    pub fn base_volume_slope_m3_per_rad(&self, angle_rad: f64) -> f64 {
        let p = &self.params;
        p.volume_exponent * p.volume_at_1_rad_m3 * angle_rad.powf(p.volume_exponent - 1.0)
    }

    /// `g(P)`: the fabric's relative bulge at gauge pressure `P`.
    pub fn bulge(&self, p_gauge_pa: f64) -> f64 {
        let (kappa, p0) = (
            self.params.compliance_per_pa,
            self.params.compliance_fade_pa,
        );
        if p_gauge_pa >= 0.0 {
            1.0 - kappa * p0 * (-p_gauge_pa / p0).exp_m1()
        } else {
            (kappa * p_gauge_pa).exp()
        }
    }

    /// `G(P) = integral of g from 0 to P` (Pa).
    pub fn bulge_integral_pa(&self, p_gauge_pa: f64) -> f64 {
        let (kappa, p0) = (
            self.params.compliance_per_pa,
            self.params.compliance_fade_pa,
        );
        if p_gauge_pa >= 0.0 {
            // P + kappa P0 (P - P0 (1 - exp(-P/P0)))
            p_gauge_pa + kappa * p0 * (p_gauge_pa + p0 * (-p_gauge_pa / p0).exp_m1())
        } else {
            (kappa * p_gauge_pa).exp_m1() / kappa
        }
    }

    /// `V(theta, P)`: gas volume.
    pub fn volume_m3(&self, angle_rad: f64, p_gauge_pa: f64) -> f64 {
        self.base_volume_m3(angle_rad) * self.bulge(p_gauge_pa)
    }

    /// Elastic torque of the fabric, resisting opening.
    pub fn elastic_torque_nm(&self, angle_rad: f64) -> f64 {
        self.params.elastic_torque_nm + self.params.elastic_stiffness_nm_per_rad * angle_rad
    }

    /// Output torque at this angle and gauge pressure: `A'(theta) G(P) - tau_e(theta)`.
    /// Negative means the bags would have to pull: on a real joint they lose contact.
    pub fn torque_nm(&self, angle_rad: f64, p_gauge_pa: f64) -> f64 {
        self.base_volume_slope_m3_per_rad(angle_rad) * self.bulge_integral_pa(p_gauge_pa)
            - self.elastic_torque_nm(angle_rad)
    }

    /// Air mass held at this angle and gauge pressure.
    pub fn mass_kg(&self, angle_rad: f64, p_gauge_pa: f64, gas: GasConditions) -> f64 {
        MU * (p_gauge_pa + gas.p_atm_pa) * self.volume_m3(angle_rad, p_gauge_pa) / (R * gas.temp_k)
    }

    /// The state function a plant steps through: given the air mass and the bending angle, the
    /// gauge pressure and torque. Errors (never NaN) outside the model's domain.
    pub fn state(
        &self,
        mass_kg: f64,
        angle_rad: f64,
        gas: GasConditions,
    ) -> Result<ActuatorState, BenchError> {
        check_angle(angle_rad)?;
        check_gas(gas)?;
        if !(mass_kg.is_finite() && mass_kg > 0.0) {
            return Err(DomainError::Mass { mass_kg }.into());
        }
        // Solve (P + Patm) g(P) = M R T / (mu A(theta)) for P; the left side rises strictly
        // from 0 at P = -Patm, so a bracket and Newton's method always find the one root.
        let target = mass_kg * R * gas.temp_k / (MU * self.base_volume_m3(angle_rad));
        let h = |p: f64| (p + gas.p_atm_pa) * self.bulge(p) - target;
        let dh = |p: f64| self.bulge(p) + (p + gas.p_atm_pa) * self.bulge_slope_per_pa(p);
        let p = solve_pressure(h, dh, -gas.p_atm_pa, |e| match e {
            SolveError::RootAbove { hi, .. } => DomainError::PressureAbove {
                mass_g: kg_to_g(mass_kg),
                angle_deg: angle_rad.to_degrees(),
                max_kpa: pa_to_kpa(hi),
            },
            e => DomainError::Solve(e),
        })?;
        Ok(ActuatorState {
            angle_rad,
            torque_nm: self.torque_nm(angle_rad, p),
            mass_kg,
            p_gauge_pa: p,
            volume_m3: self.volume_m3(angle_rad, p),
        })
    }

    /// The static equilibrium that delivers `torque_nm` at `angle_rad`: the pressure and mass
    /// it takes (what the paper reads off its Fig. 6D for its start states).
    pub fn equilibrium(
        &self,
        angle_rad: f64,
        torque_nm: f64,
        gas: GasConditions,
    ) -> Result<ActuatorState, BenchError> {
        check_angle(angle_rad)?;
        check_gas(gas)?;
        if !torque_nm.is_finite() {
            return Err(DomainError::Torque { torque_nm }.into());
        }
        // Solve A'(theta) G(P) = tau + tau_e(theta); G rises strictly from -1/kappa.
        let target = (torque_nm + self.elastic_torque_nm(angle_rad))
            / self.base_volume_slope_m3_per_rad(angle_rad);
        let g = |p: f64| self.bulge_integral_pa(p) - target;
        let dg = |p: f64| self.bulge(p);
        let lo = -gas.p_atm_pa;
        let p = solve_pressure(g, dg, lo, |_| DomainError::NoEquilibrium {
            torque_nm,
            angle_deg: angle_rad.to_degrees(),
            lo_kpa: pa_to_kpa(lo),
            hi_kpa: pa_to_kpa(MAX_PRESSURE_PA),
        })?;
        Ok(ActuatorState {
            angle_rad,
            torque_nm,
            mass_kg: self.mass_kg(angle_rad, p, gas),
            p_gauge_pa: p,
            volume_m3: self.volume_m3(angle_rad, p),
        })
    }

    /// `g'(P)`.
    fn bulge_slope_per_pa(&self, p_gauge_pa: f64) -> f64 {
        let (kappa, p0) = (
            self.params.compliance_per_pa,
            self.params.compliance_fade_pa,
        );
        if p_gauge_pa >= 0.0 {
            kappa * (-p_gauge_pa / p0).exp()
        } else {
            kappa * (kappa * p_gauge_pa).exp()
        }
    }
}

/// The bending range the model covers: the paper's 0-180 deg, open at zero (no chamber).
fn check_angle(angle_rad: f64) -> Result<(), BenchError> {
    if angle_rad.is_finite() && angle_rad > 0.0 && angle_rad <= std::f64::consts::PI + 1e-9 {
        Ok(())
    } else {
        Err(DomainError::Angle {
            angle_deg: angle_rad.to_degrees(),
        }
        .into())
    }
}

fn check_gas(gas: GasConditions) -> Result<(), BenchError> {
    if !(gas.temp_k.is_finite() && gas.temp_k > 0.0) {
        return Err(DomainError::Temperature { temp_k: gas.temp_k }.into());
    }
    if !(gas.p_atm_pa.is_finite() && gas.p_atm_pa > 0.0) {
        return Err(DomainError::Atmosphere {
            p_atm_pa: gas.p_atm_pa,
        }
        .into());
    }
    Ok(())
}

/// The gauge pressure in `[lo, MAX_PRESSURE_PA]` where the strictly increasing `f` (with
/// derivative `df`) is zero: Newton's method safeguarded by bisection, to 1e-12, in at most 200
/// steps. A root outside the bracket is an error made by `outside`.
fn solve_pressure(
    f: impl Fn(f64) -> f64,
    df: impl Fn(f64) -> f64,
    lo: f64,
    outside: impl FnOnce(SolveError<Infallible>) -> DomainError,
) -> Result<f64, BenchError> {
    let f = |p: f64| Ok::<f64, Infallible>(f(p));
    let bracket = [lo, MAX_PRESSURE_PA];
    match solve::increasing_root(f, bracket, Ends::Refuse, Method::newton(df, 1e-12, 200)) {
        Ok(p) => Ok(p),
        Err(e @ SolveError::NoConvergence { .. }) => Err(DomainError::Solve(e).into()),
        Err(SolveError::Function(never)) => match never {},
        Err(e) => Err(outside(e).into()),
    }
}
