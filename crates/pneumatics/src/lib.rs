//! Ideal-gas pneumatics of a soft actuator: the air mass it holds, integrated from an external
//! flow sensor and pressure sensor.
//!
//! This is the bottom layer of softleg and has no heavy dependencies. Everything inside is SI
//! (kg, Pa, m³, K, s); [`units`] converts at the edges (g, kPa, dm³, °C, dm³/min).
//!
//! The model follows Shi & Wijesundara, *Actuators* 2026, 15(3):146 (doi:10.3390/act15030146):
//! the ideal gas law (their Eq. 1), the trapezoidal air-mass update from a volumetric flow sample
//! (Eq. 5, and its isothermal form Eq. 32), and the first-order backward-difference predictor
//! (Eq. 13-15).
//!
//! ```
//! use softleg_pneumatics::{FlowSample, MassIntegrator, Thermal, units};
//!
//! // 1 dm³/s into an actuator held at 20 kPa gauge, at 25 °C, sampled every 0.05 s.
//! let mut integrator = MassIntegrator::new(0.0, Thermal::Isothermal { temp_k: units::celsius_to_kelvin(25.0) });
//! for n in 0..=20 {
//!     let sample = FlowSample {
//!         time_s: 0.05 * n as f64,
//!         flow_m3_s: units::dm3_to_m3(1.0),
//!         p_gauge_pa: units::kpa_to_pa(20.0),
//!         p_atm_pa: 101_325.0,
//!         temp_k: units::celsius_to_kelvin(25.0),
//!     };
//!     integrator.push(&sample)?;
//! }
//! // One second of flow: about 1.419 g of air at that density.
//! assert!((units::kg_to_g(integrator.mass_kg()) - 1.4194).abs() < 1e-3);
//! # Ok::<(), softleg_pneumatics::PneumaticsError>(())
//! ```

pub mod gas;
mod integrator;
mod predictor;
/// Unit conversions (moved to `softleg-units`; kept here for the paths that use them).
pub use softleg_units::convert as units;

pub use gas::{AIR_MOLAR_MASS_KG_PER_MOL, GAS_CONSTANT_J_PER_MOL_K, STANDARD_ATMOSPHERE_PA};
pub use integrator::{
    FlowReference, FlowSample, MassIntegrator, Thermal, integrate_mass, mass_increment_kg,
};
pub use predictor::BackwardDifference;

/// What can go wrong when turning sensor samples into air mass.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PneumaticsError {
    /// A sample field is NaN or infinite.
    #[error("sample {index}: {field} is not a finite number ({value})")]
    NotFinite {
        /// Position of the sample in the series (0-based).
        index: usize,
        /// Name of the field, with its unit.
        field: &'static str,
        /// The offending value.
        value: f64,
    },
    /// Absolute pressure or temperature is zero or negative: no gas state exists there.
    #[error("sample {index}: {field} must be positive, got {value}")]
    NotPositive {
        /// Position of the sample in the series (0-based).
        index: usize,
        /// Name of the field, with its unit.
        field: &'static str,
        /// The offending value.
        value: f64,
    },
    /// Sample times must increase strictly.
    #[error("sample {index}: time_s {time_s} does not increase (previous {previous_s})")]
    TimeNotIncreasing {
        /// Position of the sample in the series (0-based).
        index: usize,
        /// Its time.
        time_s: f64,
        /// The previous sample's time.
        previous_s: f64,
    },
}
