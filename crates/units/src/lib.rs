//! Units and checked quantities, the bottom of softleg.
//!
//! - [`convert`]: the paper's working units (g, kPa, dm³, °C, per minute) to SI and back.
//!   Physics code works in SI; these functions are the only place a factor like `1e-3` or `60`
//!   is written.
//! - Checked quantities: [`Finite`], [`Positive`], [`NonNegative`], [`NonPositive`],
//!   [`BendingDeg`] and [`TemperatureC`]. Each holds an `f64` that has passed its rule, so code
//!   that takes one does not check it again ("parse, don't validate"). Through serde each is
//!   read as a plain number and refused by the parser itself, so a TOML file's error names the
//!   field and the line of a bad value.
//! - [`format`]: numbers in text meant for people ("30 kPa", not "30.000000 kPa").
//! - [`toml_file`]: reads a TOML document into a schema and reports the field's dotted path and
//!   the line of what it gets wrong.
//!
//! ```
//! use softleg_units::{Positive, QuantityError};
//!
//! let dt = Positive::new(0.002)?;
//! assert_eq!(dt.get(), 0.002);
//! let bad = Positive::new(-1.0).unwrap_err();
//! assert_eq!(bad.to_string(), "must be > 0, got -1");
//! # Ok::<(), QuantityError>(())
//! ```
#![warn(missing_docs)]

pub mod convert;
pub mod format;
mod quantity;
pub mod toml_file;

pub use quantity::{
    BendingDeg, Finite, NonNegative, NonPositive, Positive, Quantity, QuantityError, TemperatureC,
};
