//! Conversions between the paper's working units (g, kPa, dm³, °C, per minute) and SI.
//!
//! Physics code works in SI; these are for input, output and tests, and the only place a
//! conversion factor is written.

/// 0 °C in kelvin.
pub const ZERO_CELSIUS_K: f64 = 273.15;

/// Degrees Celsius to kelvin.
pub const fn celsius_to_kelvin(temp_c: f64) -> f64 {
    temp_c + ZERO_CELSIUS_K
}
/// Kelvin to degrees Celsius.
pub const fn kelvin_to_celsius(temp_k: f64) -> f64 {
    temp_k - ZERO_CELSIUS_K
}
/// Kilopascal to pascal.
pub const fn kpa_to_pa(p_kpa: f64) -> f64 {
    p_kpa * 1e3
}
/// Pascal to kilopascal.
pub const fn pa_to_kpa(p_pa: f64) -> f64 {
    p_pa * 1e-3
}
/// Gram to kilogram.
pub const fn g_to_kg(mass_g: f64) -> f64 {
    mass_g * 1e-3
}
/// Kilogram to gram.
pub const fn kg_to_g(mass_kg: f64) -> f64 {
    mass_kg * 1e3
}
/// Cubic decimetre (litre) to cubic metre.
pub const fn dm3_to_m3(volume_dm3: f64) -> f64 {
    volume_dm3 * 1e-3
}
/// Cubic metre to cubic decimetre (litre).
pub const fn m3_to_dm3(volume_m3: f64) -> f64 {
    volume_m3 * 1e3
}
/// Degrees to radians.
pub const fn deg_to_rad(angle_deg: f64) -> f64 {
    angle_deg.to_radians()
}
/// Radians to degrees.
pub const fn rad_to_deg(angle_rad: f64) -> f64 {
    angle_rad.to_degrees()
}
/// Flow in dm³/min to m³/s.
pub const fn dm3_min_to_m3_s(flow_dm3_min: f64) -> f64 {
    flow_dm3_min * 1e-3 / 60.0
}
/// Flow in m³/s to dm³/min.
pub const fn m3_s_to_dm3_min(flow_m3_s: f64) -> f64 {
    flow_m3_s * 60e3
}
/// A coefficient per kilopascal to one per pascal (a leak in flow per kPa, say).
pub const fn per_kpa_to_per_pa(per_kpa: f64) -> f64 {
    per_kpa * 1e-3
}
/// Milliseconds to seconds.
pub const fn ms_to_s(time_ms: f64) -> f64 {
    time_ms * 1e-3
}
/// Seconds to milliseconds.
pub const fn s_to_ms(time_s: f64) -> f64 {
    time_s * 1e3
}
/// Metres to millimetres.
pub const fn m_to_mm(length_m: f64) -> f64 {
    length_m * 1e3
}
