//! `softleg estimate`: a bench log through the sensorless estimator, as a lab would check it.

use softleg_units::TemperatureC;
use softleg_units::convert::{g_to_kg, kg_to_g};
use std::fmt::Write as _;
use std::path::PathBuf;
use std::sync::Arc;

use anyhow::{Context, Result, bail};
use clap::Args;
use softleg_actuator::Estimator;
use softleg_bench::BenchLog;
use softleg_nets::{Net, OutsidePolicy};
use softleg_pneumatics::Thermal;

#[derive(Debug, Args)]
pub struct EstimateArgs {
    /// Bench log (the CSV schema of `softleg bench`).
    #[arg(long)]
    data: PathBuf,
    /// Directory with net_b.json and net_c.json (default: the built-in assets/nets).
    #[arg(long, value_name = "DIR")]
    nets: Option<PathBuf>,
    /// Output CSV.
    #[arg(long)]
    out: PathBuf,
    /// Assume a fixed temperature (Eq. 32) instead of the logged one (Eq. 5), deg C.
    #[arg(long, allow_negative_numbers = true)]
    isothermal_c: Option<TemperatureC>,
}

fn load(dir: Option<&std::path::Path>, file: &str) -> Result<Arc<Net>> {
    Ok(Arc::new(crate::assets::net(dir, file)?.1))
}

pub fn run(args: EstimateArgs) -> Result<()> {
    let log = BenchLog::read_csv(&args.data)?;
    let Some(first) = log.rows.first() else {
        bail!("{}: the log has no rows", args.data.display());
    };
    let (net_b, net_c) = (
        load(args.nets.as_deref(), "net_b.json")?,
        load(args.nets.as_deref(), "net_c.json")?,
    );
    let thermal = match args.isothermal_c {
        Some(c) => Thermal::Isothermal { temp_k: c.kelvin() },
        None => Thermal::Measured,
    };
    // The estimator knows the start mass, as the paper's controller does; from then on only
    // the logged readings (the sensors' own: no errors are added to them). The atmosphere it is
    // given is not used: each row carries its barometer's.
    let mut estimator = Estimator::new(
        net_c,
        net_b,
        g_to_kg(first.mass_g),
        thermal,
        first.flow_sample().p_atm_pa,
        OutsidePolicy::Flag,
    )?;
    let mut out = String::from(
        "time_s,mass_estimate_g,angle_estimate_deg,torque_estimate_nm,angle_deg,torque_nm,angle_error_deg,torque_error_nm\n",
    );
    let (mut sq_angle, mut sq_torque) = (0.0, 0.0);
    for (k, row) in log.rows.iter().enumerate() {
        let e = estimator
            .sample_logged(row)
            .with_context(|| format!("{}: row {}", args.data.display(), k + 1))?;
        let (mass_kg, angle, torque) = (e.mass_kg, e.angle_deg, e.torque_nm);
        let (ea, et) = (angle - row.angle_deg, torque - row.torque_nm);
        sq_angle += ea * ea;
        sq_torque += et * et;
        writeln!(
            out,
            "{:.4},{:.5},{:.4},{:.4},{:.4},{:.4},{:.4},{:.4}",
            row.time_s,
            kg_to_g(mass_kg),
            angle,
            torque,
            row.angle_deg,
            row.torque_nm,
            ea,
            et
        )?;
    }
    std::fs::write(&args.out, out)
        .with_context(|| format!("cannot write {}", args.out.display()))?;
    let n = log.rows.len() as f64;
    let count = estimator.out_of_box();
    outln!(
        "{} samples: angle error RMS {:.3} deg, torque error RMS {:.3} N m; {} of {} net evaluations outside the confidence box; wrote {}",
        log.rows.len(),
        (sq_angle / n).sqrt(),
        (sq_torque / n).sqrt(),
        count.outside,
        count.evaluations,
        args.out.display()
    )?;
    Ok(())
}
