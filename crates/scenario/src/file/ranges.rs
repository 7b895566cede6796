//! The ranges that catch a unit slip: every pressure, flow, mass, length and time a user types
//! has a physical or rated range, and a value outside it is refused with the field, the value,
//! the range, and the unit it would fit in had it been typed in another one (72000 in a kPa
//! field reads as 72 kPa typed in Pa).
//!
//! A field's type (`softleg_units`) refuses what no physics can take (a negative mass); these
//! ranges refuse what no device, person or planet gives. They are wide on purpose: a value
//! inside one is legal, and where the run cannot honour it the run warns instead
//! ([`super::ScenarioFile::cautions`]).

/// Another unit the number may have been typed in: `value_there = factor * value_here +
/// offset`.
#[derive(Debug, Clone, Copy)]
struct Slip {
    unit: &'static str,
    factor: f64,
    offset: f64,
}

const fn scaled(unit: &'static str, factor: f64) -> Slip {
    Slip {
        unit,
        factor,
        offset: 0.0,
    }
}

/// A quantity's range, its unit, why the range is what it is, a typical value, and the slips
/// to suggest (the one whose reading lands nearest the typical value, on a log scale, first).
#[derive(Debug, Clone, Copy)]
pub struct Rated {
    low: f64,
    high: f64,
    typical: f64,
    unit: &'static str,
    why: &'static str,
    slips: &'static [Slip],
}

const PRESSURE_SLIPS: &[Slip] = &[
    scaled("Pa", 1000.0),
    scaled("MPa", 1e-3),
    scaled("bar", 0.01),
    scaled("psi", 0.145_037_7),
];
const TIME_SLIPS: &[Slip] = &[scaled("ms", 1000.0), scaled("min", 1.0 / 60.0)];
const MASS_KG_SLIPS: &[Slip] = &[scaled("g", 1000.0), scaled("N (a weight)", 9.81)];
const MASS_G_SLIPS: &[Slip] = &[scaled("kg", 1e-3), scaled("mg", 1000.0)];
const FLOW_SLIPS: &[Slip] = &[
    scaled("cm^3/min (ml/min)", 1000.0),
    scaled("dm^3/h", 60.0),
    scaled("m^3/min", 1e-3),
];
const LENGTH_SLIPS: &[Slip] = &[
    scaled("cm", 100.0),
    scaled("mm", 1000.0),
    scaled("ft", 3.280_84),
    scaled("in", 39.370_08),
];

/// The bag's cap (relief valve, supply regulator), gauge kPa.
pub const CAP_KPA: Rated = Rated {
    low: 2.0,
    high: 100.0,
    typical: 50.0,
    unit: "kPa",
    why: "gauge: above the bag's free-state pressure and at most the 100 kPa the paper's bench put in the bags",
    slips: PRESSURE_SLIPS,
};
/// The atmosphere, absolute kPa.
pub const P_ATM_KPA: Rated = Rated {
    low: 50.0,
    high: 110.0,
    typical: 101.3,
    unit: "kPa",
    why: "absolute: sea level to 5,500 m",
    slips: &[
        scaled("Pa", 1000.0),
        scaled("bar", 0.01),
        scaled("psi", 0.145_037_7),
        scaled("mmHg", 7.500_62),
    ],
};
/// The air's temperature, °C.
pub const TEMP_C: Rated = Rated {
    low: -40.0,
    high: 80.0,
    typical: 25.0,
    unit: "°C",
    why: "what the TPU bag and the sensors are made for",
    slips: &[
        Slip {
            unit: "K",
            factor: 1.0,
            offset: 273.15,
        },
        Slip {
            unit: "°F",
            factor: 1.8,
            offset: 32.0,
        },
    ],
};
/// The payload on one leg, kg.
pub const PAYLOAD_KG: Rated = Rated {
    low: 0.0,
    high: 250.0,
    typical: 45.0,
    unit: "kg",
    why: "on one leg; no person stands up under more",
    slips: MASS_KG_SLIPS,
};
pub(super) const WORN_MASS_KG: Rated = Rated {
    low: 0.0,
    high: 10.0,
    typical: 0.35,
    unit: "kg",
    why: "a device strapped to a leg (the shipped bag: 0.35 kg)",
    slips: MASS_KG_SLIPS,
};
pub(super) const BODY_MASS_KG: Rated = Rated {
    low: 20.0,
    high: 250.0,
    typical: 75.0,
    unit: "kg",
    why: "a person's body mass",
    slips: MASS_KG_SLIPS,
};
pub(super) const HEIGHT_M: Rated = Rated {
    low: 1.0,
    high: 2.5,
    typical: 1.75,
    unit: "m",
    why: "a person's height",
    slips: LENGTH_SLIPS,
};
pub(super) const AIR_MASS_G: Rated = Rated {
    low: 0.01,
    high: 10.0,
    typical: 2.0,
    unit: "g",
    why: "air in one bag (the shipped nets: 0.43 to 9.5 g)",
    slips: MASS_G_SLIPS,
};
pub(super) const VALVE_FLOW_DM3_MIN: Rated = Rated {
    low: 1.0,
    high: 300.0,
    typical: 70.0,
    unit: "dm^3/min",
    why: "a proportional valve on a bag (the paper's: 30 to 62 dm^3/min)",
    slips: FLOW_SLIPS,
};
pub(super) const LEAK_DM3_MIN_PER_KPA: Rated = Rated {
    low: 0.0,
    high: 5.0,
    typical: 0.05,
    unit: "dm^3/min per kPa",
    why: "5 empties a 72 kPa bag faster than the valve fills it",
    slips: &[scaled("cm^3/min per kPa", 1000.0)],
};
pub(super) const RUN_S: Rated = Rated {
    low: 0.0,
    high: 3600.0,
    typical: 10.0,
    unit: "s",
    why: "simulated time, at most an hour",
    slips: TIME_SLIPS,
};
pub(super) const DT_S: Rated = Rated {
    low: 1e-5,
    high: 0.05,
    typical: 0.002,
    unit: "s",
    why: "a physics step the leg's dynamics can take",
    slips: TIME_SLIPS,
};
pub(super) const PERIOD_S: Rated = Rated {
    low: 1e-3,
    high: 1.0,
    typical: 0.05,
    unit: "s",
    why: "a control box's sample period (the paper: 0.05 s)",
    slips: TIME_SLIPS,
};
pub(super) const DELAY_S: Rated = Rated {
    low: 0.0,
    high: 2.0,
    typical: 0.2,
    unit: "s",
    why: "a valve's dead time (the paper: 0.2 s)",
    slips: TIME_SLIPS,
};
pub(super) const HUMAN_DELAY_S: Rated = Rated {
    low: 0.0,
    high: 0.5,
    typical: 0.1,
    unit: "s",
    why: "a person's sensorimotor delay (30 to 150 ms)",
    slips: TIME_SLIPS,
};
pub(super) const MOVEMENT_S: Rated = Rated {
    low: 0.1,
    high: 60.0,
    typical: 3.0,
    unit: "s",
    why: "how long one movement lasts",
    slips: TIME_SLIPS,
};
pub(super) const GRAVITY_M_S2: Rated = Rated {
    low: 0.1,
    high: 30.0,
    typical: 9.81,
    unit: "m/s^2",
    why: "the solar system's planets",
    slips: &[
        scaled("cm/s^2", 100.0),
        scaled("mm/s^2", 1000.0),
        scaled("g", 1.0 / 9.81),
    ],
};
pub(super) const RATIO: Rated = Rated {
    low: 0.0,
    high: 2.0,
    typical: 0.8,
    unit: "of the load",
    why: "a fraction of the joint's gravity load",
    slips: &[scaled("%", 100.0)],
};

impl Rated {
    /// The unit the value fits in had it been typed in another one, as a phrase: of the units
    /// that fit, the one whose reading is nearest the typical value.
    fn slip(&self, value: f64) -> Option<String> {
        let distance = |x: f64| {
            (x.abs().max(1e-12) / self.typical.abs().max(1e-12))
                .ln()
                .abs()
        };
        self.slips
            .iter()
            .map(|s| (s, (value - s.offset) / s.factor))
            .filter(|(_, here)| (self.low..=self.high).contains(here))
            .min_by(|a, b| distance(a.1).total_cmp(&distance(b.1)))
            .map(|(s, here)| {
                format!(
                    "; was it typed in {}? {} {} is {} {}",
                    s.unit,
                    shown(value),
                    s.unit,
                    shown(here),
                    self.unit
                )
            })
    }

    /// The value refused if outside the range, the field (or flag) named.
    pub fn check(&self, field: &str, value: f64) -> Result<(), RangeError> {
        if (self.low..=self.high).contains(&value) {
            return Ok(());
        }
        Err(RangeError {
            field: field.to_string(),
            value,
            low: self.low,
            high: self.high,
            unit: self.unit,
            why: self.why,
            slip: self.slip(value),
        })
    }
}

/// A typed quantity outside its range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{field}: {} {unit} is outside {}..={} {unit} ({why}){}", shown(*value), shown(*low), shown(*high), slip.as_deref().unwrap_or(""))]
pub struct RangeError {
    /// Dotted path of the field.
    pub field: String,
    /// The value given.
    pub value: f64,
    /// The range's low end.
    pub low: f64,
    /// The range's high end.
    pub high: f64,
    /// The field's unit.
    pub unit: &'static str,
    /// Why the range is what it is.
    pub why: &'static str,
    /// `"; was it typed in Pa? ..."`, when another unit would fit.
    pub slip: Option<String>,
}

/// A number as a person would write it: at most 4 decimals and no trailing zeros from 0.001 to
/// 10 million, else in exponent form with at most 4 significant digits (`1e-5`, `2.5e9`).
pub fn shown(v: f64) -> String {
    let trim = |s: String| -> String {
        let (mantissa, exponent) = match s.split_once('e') {
            Some((m, e)) => (m.to_string(), format!("e{e}")),
            None => (s, String::new()),
        };
        let m = if mantissa.contains('.') {
            mantissa
                .trim_end_matches('0')
                .trim_end_matches('.')
                .to_string()
        } else {
            mantissa
        };
        let m = if m.is_empty() || m == "-" || m == "-0" {
            "0".to_string()
        } else {
            m
        };
        format!("{m}{exponent}")
    };
    if v == 0.0 || (1e-3..1e7).contains(&v.abs()) {
        trim(format!("{v:.4}"))
    } else {
        trim(format!("{v:.3e}"))
    }
}

/// A field's rated range, as the scenario file reference gives it.
#[derive(Debug, Clone, PartialEq)]
pub struct FieldRange {
    /// Dotted path of the field, with the actuator's index (`actuators[0].cap_kpa`).
    pub field: String,
    /// The range's low end.
    pub low: f64,
    /// The range's high end.
    pub high: f64,
    /// The field's unit.
    pub unit: &'static str,
}

impl FieldRange {
    /// `2..=100 kPa`, as the reference and the refusals write it.
    pub fn text(&self) -> String {
        format!("{}..={} {}", shown(self.low), shown(self.high), self.unit)
    }
}

impl Rated {
    /// This range, for a field.
    pub(super) fn for_field(&self, field: String) -> FieldRange {
        FieldRange {
            field,
            low: self.low,
            high: self.high,
            unit: self.unit,
        }
    }
}
