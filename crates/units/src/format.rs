//! Numbers in text meant for people: the shortest form that keeps the value.
//!
//! Tables written to files keep their fixed decimals (machine-readable, byte-stable); a printed
//! summary says "30 kPa" and "2.5 s", not "30.000000 kPa".

/// `value` with at most `max_decimals` decimals, without trailing zeros or a trailing point:
/// `30.0` -> `"30"`, `2.50` -> `"2.5"`, `(0.1 + 0.2, 6)` -> `"0.3"`. A value that rounds to
/// zero prints as `"0"` (never `"-0"`); non-finite values print as `NaN`, `inf`, `-inf`.
///
/// ```
/// use softleg_units::format::plain;
///
/// assert_eq!(plain(30.0, 6), "30");
/// assert_eq!(plain(2.5, 6), "2.5");
/// assert_eq!(plain(1.0 / 3.0, 2), "0.33");
/// ```
pub fn plain(value: f64, max_decimals: usize) -> String {
    if !value.is_finite() {
        return value.to_string();
    }
    let text = format!("{value:.max_decimals$}");
    let text = if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.')
    } else {
        &text
    };
    if text == "-0" {
        "0".to_string()
    } else {
        text.to_string()
    }
}

/// A number as a table cell holds it (`"30.000000"`), in [`plain`] form with up to 6 decimals;
/// a cell that is not a number is returned as it is.
pub fn plain_cell(cell: &str) -> String {
    match cell.trim().parse::<f64>() {
        Ok(v) => plain(v, 6),
        Err(_) => cell.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trailing_zeros_and_the_point_go() {
        assert_eq!(plain(30.0, 6), "30");
        assert_eq!(plain(100.0, 6), "100");
        assert_eq!(plain(2.5, 6), "2.5");
        assert_eq!(plain(0.002, 6), "0.002");
        assert_eq!(plain(72.0, 0), "72");
    }

    #[test]
    fn decimals_are_capped_and_rounded() {
        assert_eq!(plain(0.1 + 0.2, 6), "0.3");
        assert_eq!(plain(1.0 / 3.0, 2), "0.33");
        assert_eq!(plain(2.999_999_9, 3), "3");
        assert_eq!(plain(-1.26, 1), "-1.3");
    }

    #[test]
    fn no_negative_zero_and_non_finite_as_is() {
        assert_eq!(plain(-0.0, 3), "0");
        assert_eq!(plain(-0.0001, 3), "0");
        assert_eq!(plain(f64::NAN, 3), "NaN");
        assert_eq!(plain(f64::INFINITY, 3), "inf");
    }

    #[test]
    fn cells_of_a_table() {
        assert_eq!(plain_cell("30.000000"), "30");
        assert_eq!(plain_cell("45.500000"), "45.5");
        assert_eq!(plain_cell("100"), "100");
        assert_eq!(plain_cell("true"), "true");
    }
}
