//! Faults injected into one actuator: what breaks in the sensors the controller reads, in the
//! valve, in the bag. They act on the plant and on the readings, never on what the controller
//! is told: the controller finds them, or not, from its readings alone (see [`crate::monitor`]).
//!
//! Sizes are SI here (m^3/s, Pa, m^2, s); the scenario file gives them in its own units.

/// A fault of a reading: it acts on the sensor's output after the sensor's own errors (gain,
/// offset, drift, noise, tare), in the reading's unit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ReadingFault {
    /// The reading holds the last value before the onset.
    Stuck,
    /// The reading drops to zero and stays there (a flow meter's broken signal line).
    Zero,
    /// A step in offset: this is added to every reading.
    Offset(f64),
    /// A step in gain: every reading times `1 + this`.
    Gain(f64),
    /// Spikes of this size on one reading in every `every_s`, the first at the onset.
    Spikes {
        /// Added to the reading, in its unit.
        size: f64,
        /// Time between spikes, s.
        every_s: f64,
    },
}

/// A reading fault from its onset on, with what it holds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FaultyReading {
    fault: ReadingFault,
    onset_s: f64,
    /// The reading held by [`ReadingFault::Stuck`].
    held: Option<f64>,
    next_spike_s: f64,
    /// The last healthy reading (what the sensor would read without the fault).
    last_healthy: Option<f64>,
}

impl FaultyReading {
    /// The fault, acting from `onset_s`.
    pub fn new(fault: ReadingFault, onset_s: f64) -> FaultyReading {
        FaultyReading {
            fault,
            onset_s,
            held: None,
            next_spike_s: onset_s,
            last_healthy: None,
        }
    }

    /// The fault.
    pub fn fault(&self) -> ReadingFault {
        self.fault
    }

    /// When it starts, s.
    pub fn onset_s(&self) -> f64 {
        self.onset_s
    }

    /// What the sensor gives at `time_s` for its healthy reading `healthy`.
    pub fn apply(&mut self, healthy: f64, time_s: f64) -> f64 {
        const EPS_S: f64 = 1e-9;
        let before = self.last_healthy.replace(healthy);
        if time_s < self.onset_s - EPS_S {
            return healthy;
        }
        match self.fault {
            ReadingFault::Stuck => *self.held.get_or_insert(before.unwrap_or(healthy)),
            ReadingFault::Zero => 0.0,
            ReadingFault::Offset(b) => healthy + b,
            ReadingFault::Gain(g) => healthy * (1.0 + g),
            ReadingFault::Spikes { size, every_s } => {
                if time_s >= self.next_spike_s - EPS_S {
                    // The next spike after this one, in one step however small the interval.
                    let every = every_s.max(EPS_S);
                    let passed = ((time_s + EPS_S - self.onset_s) / every).floor() + 1.0;
                    self.next_spike_s = self.onset_s + passed * every;
                    healthy + size
                } else {
                    healthy
                }
            }
        }
    }
}

/// A fault of the valve or its supply.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ValveFault {
    /// The valve stays shut whatever it is commanded.
    StuckClosed,
    /// The valve stays open at its full inflow whatever it is commanded.
    StuckOpen,
    /// The line's dead time jumps to this, s: commands issued from the onset arrive this long
    /// after they are issued, but never before a command issued earlier (no command overtakes
    /// another; air already in the line arrives as it was going to).
    DeadTime(f64),
    /// The supply's pressure falls: the valve's largest inflow drops to this, m^3/s (outflow,
    /// to atmosphere, is unchanged).
    Supply(f64),
}

/// The discharge coefficient of a sharp-edged orifice, used for a leak through a hole in the
/// bag's coating.
pub const ORIFICE_DISCHARGE: f64 = 0.61;

/// The volumetric flow (at the bag's pressure, m^3/s, >= 0) out of a hole of `area_m2` at
/// gauge pressure `p_gauge_pa` in air of density `density_kg_m3` (the bag's): the orifice
/// equation `Cd A sqrt(2 dp / rho)`, incompressible, which holds to a few percent below the
/// choking ratio (about 90 kPa gauge, past the relief cap).
pub fn orifice_flow_m3_s(area_m2: f64, p_gauge_pa: f64, density_kg_m3: f64) -> f64 {
    if area_m2 <= 0.0 || p_gauge_pa <= 0.0 || density_kg_m3 <= 0.0 {
        return 0.0;
    }
    ORIFICE_DISCHARGE * area_m2 * (2.0 * p_gauge_pa / density_kg_m3).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_stuck_reading_holds_the_last_one_before_the_onset() {
        let mut f = FaultyReading::new(ReadingFault::Stuck, 1.0);
        assert_eq!(f.apply(3.0, 0.9), 3.0);
        assert_eq!(f.apply(4.0, 0.95), 4.0);
        assert_eq!(f.apply(5.0, 1.0), 4.0);
        assert_eq!(f.apply(-2.0, 3.0), 4.0);
    }

    #[test]
    fn spikes_come_once_per_interval_from_the_onset() {
        let mut f = FaultyReading::new(
            ReadingFault::Spikes {
                size: 10.0,
                every_s: 0.5,
            },
            1.0,
        );
        let got: Vec<f64> = (0..30)
            .map(|k| f.apply(0.0, k as f64 * 0.05))
            .map(|r| r / 10.0)
            .collect();
        let spikes: Vec<usize> = (0..30).filter(|k| got[*k] == 1.0).collect();
        assert_eq!(spikes, vec![20]);
        let later: Vec<usize> = (30..60)
            .filter(|k| f.apply(0.0, *k as f64 * 0.05) > 0.0)
            .collect();
        assert_eq!(later, vec![30, 40, 50]);
    }

    #[test]
    fn a_one_square_millimetre_hole_at_30_kpa_lets_out_about_7_litres_a_minute() {
        // Independent figure: Cd 0.61, rho = (101325 + 30000) / (287.05 * 293.15) = 1.5606
        // kg/m^3, sqrt(2 * 30000 / 1.5606) = 196.08 m/s, so 1.196e-4 m^3/s = 7.18 dm^3/min.
        let rho = 131_325.0 / (287.05 * 293.15);
        let q = orifice_flow_m3_s(1e-6, 30_000.0, rho);
        assert!(
            (q * 60_000.0 - 7.18).abs() < 0.02,
            "{} dm^3/min",
            q * 60_000.0
        );
        assert_eq!(orifice_flow_m3_s(1e-6, -5.0, rho), 0.0);
        // Four times the area, four times the flow; four times the pressure, twice.
        assert!((orifice_flow_m3_s(4e-6, 30_000.0, rho) / q - 4.0).abs() < 1e-12);
        assert!((orifice_flow_m3_s(1e-6, 120_000.0, rho) / q - 2.0).abs() < 1e-12);
    }
}
