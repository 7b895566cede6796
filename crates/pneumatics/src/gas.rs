//! The ideal gas law for air (the paper's Eq. 1), in SI units.
//!
//! `P_abs V = (M / mu) R T`: absolute pressure `P_abs` in Pa, volume `V` in m³, mass `M` in kg,
//! temperature `T` in K. Gauge pressure (what the actuator's pressure sensor reads) becomes
//! absolute by adding the measured atmospheric pressure: see [`absolute_pa`].

/// Molar mass of dry air, mu = 29 g/mol, as the paper uses (Sec. 2).
pub const AIR_MOLAR_MASS_KG_PER_MOL: f64 = 0.029;

/// Universal gas constant, R = 8.314 J/(mol K), as the paper uses (Sec. 2).
pub const GAS_CONSTANT_J_PER_MOL_K: f64 = 8.314;

/// The standard atmosphere, 101 325 Pa: a default where no barometer reading is given.
pub const STANDARD_ATMOSPHERE_PA: f64 = 101_325.0;

/// Absolute pressure from a gauge reading and the measured atmospheric pressure.
pub fn absolute_pa(p_gauge_pa: f64, p_atm_pa: f64) -> f64 {
    p_gauge_pa + p_atm_pa
}

/// Density of air, `mu P_abs / (R T)`, in kg/m³.
pub fn density_kg_m3(p_abs_pa: f64, temp_k: f64) -> f64 {
    AIR_MOLAR_MASS_KG_PER_MOL * p_abs_pa / (GAS_CONSTANT_J_PER_MOL_K * temp_k)
}

/// Volume in m³ that `mass_kg` of air fills at this absolute pressure and temperature.
pub fn volume_m3(mass_kg: f64, p_abs_pa: f64, temp_k: f64) -> f64 {
    mass_kg * GAS_CONSTANT_J_PER_MOL_K * temp_k / (AIR_MOLAR_MASS_KG_PER_MOL * p_abs_pa)
}

/// Mass in kg of air that fills `volume_m3` at this absolute pressure and temperature.
pub fn mass_kg(volume_m3: f64, p_abs_pa: f64, temp_k: f64) -> f64 {
    AIR_MOLAR_MASS_KG_PER_MOL * p_abs_pa * volume_m3 / (GAS_CONSTANT_J_PER_MOL_K * temp_k)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_mole_at_stp_fills_22_4_litres() {
        // Textbook molar volume: 22.414 L/mol at 0 °C and 1 atm (with R = 8.314: 22.41 L).
        let v = volume_m3(AIR_MOLAR_MASS_KG_PER_MOL, STANDARD_ATMOSPHERE_PA, 273.15);
        assert!((v - 0.022414).abs() < 2e-5, "molar volume {v} m3");
    }

    #[test]
    fn air_density_at_sea_level_and_15_c() {
        // ISA sea-level density is 1.225 kg/m³ (mu = 28.96 g/mol); with mu = 29 g/mol it is 1.2267.
        let rho = density_kg_m3(STANDARD_ATMOSPHERE_PA, 288.15);
        assert!((rho - 1.2267).abs() < 1e-3, "density {rho}");
    }

    #[test]
    fn volume_and_mass_are_inverse() {
        let m = mass_kg(1.3e-3, 125_000.0, 300.0);
        let v = volume_m3(m, 125_000.0, 300.0);
        assert!((v - 1.3e-3).abs() < 1e-18);
    }
}
