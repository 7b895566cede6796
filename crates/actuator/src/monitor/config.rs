//! What the monitor knows of its device, fixed at set-up, and what it reads each period.

/// What the monitor knows of its device, fixed at set-up.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MonitorConfig {
    /// The control period, s.
    pub period_s: f64,
    /// The valve's dead time as the box knows it, s.
    pub delay_s: f64,
    /// The valve's largest inflow and outflow, m^3/s.
    pub max_inflow_m3_s: f64,
    /// The valve's largest outflow (<= 0), m^3/s.
    pub max_outflow_m3_s: f64,
    /// The relief valve's cap, gauge Pa.
    pub relief_gauge_pa: f64,
    /// The nets' top mass, kg: inflow is cut near it.
    pub mass_top_kg: f64,
    /// The pressure under which no air is drawn out, Pa.
    pub pressure_floor_pa: f64,
    /// The flow meter's class: gain bound, noise sd (dm^3/s), drift bound (dm^3/s per s),
    /// resolution (dm^3/s).
    pub flow_gain_bound: f64,
    /// The flow meter's noise sd, dm^3/s.
    pub flow_noise_dm3_s: f64,
    /// The flow meter's drift bound, dm^3/s per s.
    pub flow_drift_dm3_s_per_s: f64,
    /// The flow meter's resolution, dm^3/s.
    pub flow_resolution_dm3_s: f64,
    /// The gauge's noise sd, kPa.
    pub gauge_noise_kpa: f64,
    /// The gauge's resolution, kPa.
    pub gauge_resolution_kpa: f64,
    /// The largest bend (second difference) of the gauge's reading over two periods, beyond
    /// what the measured air explains, that a healthy device shows, kPa.
    pub pressure_jump_kpa: f64,
    /// The joint's extension stop as a bending angle, deg.
    pub extension_stop_deg: f64,
    /// How far past the stop the estimated angle may go on a healthy device (the angle net's
    /// error and the gauge's), deg.
    pub angle_margin_deg: f64,
    /// The gauge pressure at power-on (the run's start state), Pa.
    pub start_pressure_pa: f64,
}

/// One control period's readings, as the box has them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MonitorSample {
    /// Sample time, s.
    pub time_s: f64,
    /// The flow meter's mean over the period that ends now, m^3/s.
    pub flow_m3_s: f64,
    /// The gauge's reading, Pa.
    pub p_gauge_pa: f64,
    /// The integrated air mass, kg.
    pub mass_kg: f64,
    /// The angle net's estimate, deg.
    pub angle_deg: f64,
}
