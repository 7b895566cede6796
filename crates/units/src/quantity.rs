//! Numbers that carry their rule: constructed only through a check, read with `get()`.

use serde::{Deserialize, Serialize};

/// A number refused by a quantity's rule.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error("{}", self.message())]
pub struct QuantityError {
    /// The rule, as a user reads it ("> 0", "within 0..=180 deg").
    pub rule: &'static str,
    /// The number given.
    pub value: f64,
}

impl QuantityError {
    /// `must be > 0, got -1`; for a number that is not finite, `must be a finite number > 0,
    /// got inf` (infinity is above zero, yet refused).
    fn message(&self) -> String {
        if self.value.is_finite() || !self.rule.starts_with(['>', '<']) {
            format!("must be {}, got {}", self.rule, self.value)
        } else {
            format!("must be a finite number {}, got {}", self.rule, self.value)
        }
    }
}

/// What every checked quantity offers, for code generic over them (a unit change that keeps
/// the rule, say).
pub trait Quantity: Copy + Sized {
    /// Checks a number against the rule.
    fn checked(value: f64) -> Result<Self, QuantityError>;
    /// The number.
    fn value(self) -> f64;
    /// The number through `f` (a unit change), checked again: a factor can overflow to
    /// infinity or, with a sign, break the rule.
    fn map(self, f: impl FnOnce(f64) -> f64) -> Result<Self, QuantityError> {
        Self::checked(f(self.value()))
    }
}

macro_rules! quantity {
    ($(#[$doc:meta])* $name:ident, $rule:literal, |$v:ident| $check:expr) => {
        $(#[$doc])*
        #[derive(Debug, Clone, Copy, PartialEq, PartialOrd, Serialize, Deserialize)]
        #[serde(try_from = "f64", into = "f64")]
        pub struct $name(f64);

        impl $name {
            /// The rule, as the error message states it.
            pub const RULE: &'static str = $rule;

            /// Checks a number against the rule.
            pub fn new(value: f64) -> Result<$name, QuantityError> {
                if Self::holds(value) {
                    Ok($name(value))
                } else {
                    Err(QuantityError {
                        rule: $rule,
                        value,
                    })
                }
            }

            /// A constant known to hold the rule: checked when the program is compiled if used
            /// in a `const` item (`const DT: Positive = Positive::constant(0.002);`).
            ///
            /// # Panics
            /// If the rule does not hold (at compile time in a `const` item).
            pub const fn constant(value: f64) -> $name {
                assert!(Self::holds(value), concat!("a constant must be ", $rule));
                $name(value)
            }

            /// The number.
            pub const fn get(self) -> f64 {
                self.0
            }


            const fn holds($v: f64) -> bool {
                $check
            }
        }

        impl Quantity for $name {
            fn checked(value: f64) -> Result<$name, QuantityError> {
                $name::new(value)
            }
            fn value(self) -> f64 {
                self.0
            }
        }

        impl std::str::FromStr for $name {
            type Err = String;
            /// A number, checked (for command-line flags).
            fn from_str(text: &str) -> Result<$name, String> {
                let value: f64 = text
                    .trim()
                    .parse()
                    .map_err(|_| format!("'{text}' is not a number"))?;
                $name::new(value).map_err(|e| e.to_string())
            }
        }

        impl TryFrom<f64> for $name {
            type Error = QuantityError;
            fn try_from(value: f64) -> Result<$name, QuantityError> {
                $name::new(value)
            }
        }

        impl From<$name> for f64 {
            fn from(q: $name) -> f64 {
                q.0
            }
        }

        impl std::fmt::Display for $name {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                self.0.fmt(f)
            }
        }
    };
}

quantity!(
    /// Any finite number (no NaN, no infinity).
    Finite,
    "finite",
    |v| v.is_finite()
);

quantity!(
    /// A finite number above zero (a time step, a mass, a limit).
    Positive,
    "> 0",
    |v| v.is_finite() && v > 0.0
);

quantity!(
    /// A finite number at or above zero (a gain, a noise level, a delay).
    NonNegative,
    ">= 0",
    |v| v.is_finite() && v >= 0.0
);

quantity!(
    /// A finite number at or below zero (an outflow limit).
    NonPositive,
    "<= 0",
    |v| v.is_finite() && v <= 0.0
);

quantity!(
    /// A bending angle of the actuator, deg: from fully bent (0) to straight (180).
    BendingDeg,
    "a bending angle within 0..=180 deg",
    |v| v >= 0.0 && v <= 180.0
);

quantity!(
    /// A temperature, °C, above absolute zero.
    TemperatureC,
    "above -273.15 (absolute zero, in deg C)",
    |v| v.is_finite() && v > -273.15
);

/// Zero is the default of the rules that hold it.
macro_rules! zero_default {
    ($($name:ident),*) => {$(
        impl Default for $name {
            fn default() -> Self {
                $name(0.0)
            }
        }
    )*};
}
zero_default!(Finite, NonNegative, NonPositive);

/// A stricter rule implies a looser one: these conversions cannot fail.
macro_rules! widen {
    ($($from:ident => $to:ident),*) => {$(
        impl From<$from> for $to {
            fn from(q: $from) -> $to {
                $to(q.0)
            }
        }
    )*};
}
widen!(Positive => NonNegative, Positive => Finite, NonNegative => Finite, NonPositive => Finite);

impl NonNegative {
    /// Zero.
    pub const ZERO: NonNegative = NonNegative(0.0);
}

impl Finite {
    /// Zero.
    pub const ZERO: Finite = Finite(0.0);
}

impl BendingDeg {
    /// In radians (finite: the angle is within 0..=180 deg).
    pub fn radians(self) -> Finite {
        Finite(crate::convert::deg_to_rad(self.0))
    }
}

impl TemperatureC {
    /// In kelvin.
    pub fn kelvin(self) -> f64 {
        crate::convert::celsius_to_kelvin(self.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, Deserialize)]
    struct File {
        #[allow(dead_code)]
        dt_s: Positive,
    }

    #[test]
    fn each_rule_refuses_its_edge_and_takes_its_inside() {
        assert!(Positive::new(0.0).is_err());
        assert!(Positive::new(f64::MIN_POSITIVE).is_ok());
        assert!(NonNegative::new(-1e-300).is_err());
        assert!(NonNegative::new(0.0).is_ok());
        assert!(NonPositive::new(1e-300).is_err());
        assert!(NonPositive::new(0.0).is_ok());
        assert!(Finite::new(f64::NAN).is_err());
        assert!(Finite::new(f64::INFINITY).is_err());
        assert!(BendingDeg::new(180.0).is_ok());
        assert!(BendingDeg::new(180.000_001).is_err());
        assert!(BendingDeg::new(f64::NAN).is_err());
        assert!(TemperatureC::new(-273.15).is_err());
        assert!(TemperatureC::new(-273.0).is_ok());
    }

    #[test]
    fn an_infinite_number_is_refused_as_not_finite() {
        // Infinity is above zero: the message must not read as if it were not.
        let e = NonNegative::new(f64::INFINITY).unwrap_err().to_string();
        assert_eq!(e, "must be a finite number >= 0, got inf");
        assert_eq!(
            Positive::new(-1.0).unwrap_err().to_string(),
            "must be > 0, got -1"
        );
        assert_eq!(
            Finite::new(f64::NAN).unwrap_err().to_string(),
            "must be finite, got NaN"
        );
    }

    #[test]
    fn the_parser_refuses_a_bad_value_at_its_line() {
        let err = toml::from_str::<File>("\n\ndt_s = -0.5\n").unwrap_err();
        let text = err.to_string();
        assert!(text.contains("line 3"), "{text}");
        assert!(text.contains("must be > 0, got -0.5"), "{text}");
        // An integer is read as a number too.
        assert!(toml::from_str::<File>("dt_s = 1").is_ok());
    }
}
