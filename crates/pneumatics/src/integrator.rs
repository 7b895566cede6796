//! Air mass from flow and pressure samples (the paper's Eq. 5 and Eq. 32).

use crate::PneumaticsError;
use crate::gas::{AIR_MOLAR_MASS_KG_PER_MOL, GAS_CONSTANT_J_PER_MOL_K, absolute_pa, density_kg_m3};

/// One reading of the pneumatic sensors, in SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlowSample {
    /// Sample time.
    pub time_s: f64,
    /// Flow into the actuator (negative: drawn out). What it is a flow *of* is set by the
    /// integrator's [`FlowReference`].
    pub flow_m3_s: f64,
    /// Actuator pressure above atmosphere.
    pub p_gauge_pa: f64,
    /// Atmospheric pressure from the barometer.
    pub p_atm_pa: f64,
    /// Air temperature in the actuator. Ignored by [`Thermal::Isothermal`].
    pub temp_k: f64,
}

/// Which temperature the density uses.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Thermal {
    /// A fixed temperature, as in the paper's simulations (Eq. 32).
    Isothermal {
        /// The assumed air temperature.
        temp_k: f64,
    },
    /// The sampled temperature, averaged over each period like the pressure (Eq. 5).
    Measured,
}

/// What the flow sensor's reading means.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FlowReference {
    /// Volume per second at the line (actuator) pressure and temperature, as Eq. 5 assumes: the
    /// density of each period is taken from the sampled pressure (and temperature).
    LinePressure,
    /// Volume per second at fixed reference conditions ("standard" flow, as thermal mass-flow
    /// meters report it): the mass is that fixed density times the volume, whatever the line
    /// pressure.
    Standard {
        /// Density of air at the sensor's reference conditions.
        density_kg_m3: f64,
    },
}

impl FlowReference {
    /// Standard flow referred to the given conditions, for example 101 325 Pa and 293.15 K
    /// (20 °C, a common reference of thermal mass-flow meters) or 273.15 K (0 °C, "normal").
    pub fn standard(p_ref_pa: f64, temp_ref_k: f64) -> Self {
        FlowReference::Standard {
            density_kg_m3: density_kg_m3(p_ref_pa, temp_ref_k),
        }
    }
}

/// Streaming air-mass integrator: push one sample, read the mass.
///
/// Sample `n` carries the flow over the period that ends at it. The first sample only opens the
/// series (there is no period before it); every later sample adds
/// `rho(n) * flow(n) * (t(n) - t(n-1))`, with the density `rho(n)` at the mean of the absolute
/// pressures (and, for [`Thermal::Measured`], of the temperatures) of samples `n - 1` and `n`.
/// With a fixed temperature this is the paper's Eq. 32, otherwise its Eq. 5. Negative flow
/// removes air; nothing stops the mass from going negative, which flags a sensor problem.
#[derive(Debug, Clone)]
pub struct MassIntegrator {
    mass_kg: f64,
    thermal: Thermal,
    reference: FlowReference,
    previous: Option<FlowSample>,
    pushed: usize,
}

impl MassIntegrator {
    /// Starts from a known air mass, with the flow read at line pressure.
    pub fn new(initial_mass_kg: f64, thermal: Thermal) -> Self {
        MassIntegrator {
            mass_kg: initial_mass_kg,
            thermal,
            reference: FlowReference::LinePressure,
            previous: None,
            pushed: 0,
        }
    }

    /// Sets what the flow reading means (line-pressure volume, or standard volume).
    pub fn with_flow_reference(mut self, reference: FlowReference) -> Self {
        self.reference = reference;
        self
    }

    /// The air mass after the samples pushed so far.
    pub fn mass_kg(&self) -> f64 {
        self.mass_kg
    }

    /// Sets the mass to a value known from elsewhere (a vented bag at a known angle, say),
    /// keeping the last sample as the start of the next period.
    pub fn reanchor(&mut self, mass_kg: f64) {
        self.mass_kg = mass_kg;
    }

    /// Adds one sample and returns the new mass. A rejected sample leaves the state unchanged.
    pub fn push(&mut self, sample: &FlowSample) -> Result<f64, PneumaticsError> {
        let index = self.pushed;
        self.validate(index, sample)?;
        if let Some(previous) = self.previous {
            if sample.time_s <= previous.time_s {
                return Err(PneumaticsError::TimeNotIncreasing {
                    index,
                    time_s: sample.time_s,
                    previous_s: previous.time_s,
                });
            }
            let dt_s = sample.time_s - previous.time_s;
            self.mass_kg += self.increment_kg(&previous, sample, dt_s);
        }
        self.previous = Some(*sample);
        self.pushed += 1;
        Ok(self.mass_kg)
    }

    fn increment_kg(&self, previous: &FlowSample, sample: &FlowSample, dt_s: f64) -> f64 {
        mass_increment_kg(previous, sample, dt_s, self.thermal, self.reference)
    }

    fn validate(&self, index: usize, s: &FlowSample) -> Result<(), PneumaticsError> {
        let finite = |field: &'static str, value: f64| {
            if value.is_finite() {
                Ok(())
            } else {
                Err(PneumaticsError::NotFinite {
                    index,
                    field,
                    value,
                })
            }
        };
        let positive = |field: &'static str, value: f64| {
            if value > 0.0 {
                Ok(())
            } else {
                Err(PneumaticsError::NotPositive {
                    index,
                    field,
                    value,
                })
            }
        };
        finite("time_s", s.time_s)?;
        finite("flow_m3_s", s.flow_m3_s)?;
        if self.reference == FlowReference::LinePressure {
            finite("p_gauge_pa", s.p_gauge_pa)?;
            finite("p_atm_pa", s.p_atm_pa)?;
            positive(
                "absolute pressure (p_gauge_pa + p_atm_pa)",
                absolute_pa(s.p_gauge_pa, s.p_atm_pa),
            )?;
            match self.thermal {
                Thermal::Measured => {
                    finite("temp_k", s.temp_k)?;
                    positive("temp_k", s.temp_k)?;
                }
                Thermal::Isothermal { temp_k } => positive("isothermal temp_k", temp_k)?,
            }
        }
        Ok(())
    }
}

/// The air mass one period adds: `sample` carries the flow over the `dt_s` that ends at it, and
/// the density is taken at the mean of the two samples' absolute pressures (and, for
/// [`Thermal::Measured`], temperatures). This is the step of Eq. 32 (or Eq. 5) on its own, for
/// a plant that advances its mass before the next pressure is known: pass the current and the
/// previous pressure, as the paper's `M(n+1) = M(n) + mu sigma(n) dt (Pa(n) + Pa(n-1)) / (2 R T)`
/// does. The inputs are not checked; [`MassIntegrator::push`] checks them.
pub fn mass_increment_kg(
    previous: &FlowSample,
    sample: &FlowSample,
    dt_s: f64,
    thermal: Thermal,
    reference: FlowReference,
) -> f64 {
    let sigma = sample.flow_m3_s;
    match reference {
        FlowReference::Standard { density_kg_m3 } => density_kg_m3 * sigma * dt_s,
        FlowReference::LinePressure => {
            let pa_sum = absolute_pa(sample.p_gauge_pa, sample.p_atm_pa)
                + absolute_pa(previous.p_gauge_pa, previous.p_atm_pa);
            let mu = AIR_MOLAR_MASS_KG_PER_MOL;
            let r = GAS_CONSTANT_J_PER_MOL_K;
            match thermal {
                // Eq. 32: M(n+1) = M(n) + mu sigma(n) dt (Pa(n) + Pa(n-1)) / (2 R T)
                Thermal::Isothermal { temp_k } => mu * sigma * dt_s * pa_sum / (2.0 * r * temp_k),
                // Eq. 5: M(n+1) = M(n) + mu sigma(n) dt (Pa(n) + Pa(n-1)) / (R (T(n) + T(n-1)))
                Thermal::Measured => {
                    mu * sigma * dt_s * pa_sum / (r * (sample.temp_k + previous.temp_k))
                }
            }
        }
    }
}

/// Integrates a whole logged series: element `n` of the result is the mass after sample `n`
/// (element 0 is `initial_mass_kg`).
pub fn integrate_mass(
    samples: &[FlowSample],
    initial_mass_kg: f64,
    thermal: Thermal,
    reference: FlowReference,
) -> Result<Vec<f64>, PneumaticsError> {
    let mut integrator =
        MassIntegrator::new(initial_mass_kg, thermal).with_flow_reference(reference);
    samples.iter().map(|s| integrator.push(s)).collect()
}
