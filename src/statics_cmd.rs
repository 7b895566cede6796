//! `softleg statics`: the torques that hold a posture, multibody beside the paper's formulas.

use softleg_units::convert::m_to_mm;
use softleg_units::{Finite, Positive};
use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use clap::Args;
use serde_json::json;
use softleg_leg::{Leg, LegConfig, ThetaMap, paper, statics};
use softleg_wearer::Balance;

#[derive(Debug, Args)]
pub struct StaticsArgs {
    /// Interior knee angle alpha, deg (40 = deepest squat, 180 = straight).
    #[arg(long, allow_negative_numbers = true)]
    knee_deg: Finite,
    /// Ankle angle beta, the tibia to the horizontal, deg (60 = deepest squat).
    #[arg(long, allow_negative_numbers = true)]
    ankle_deg: Finite,
    /// Payload mass, kg (default: the URDF's payload link, 45 kg).
    #[arg(long, allow_negative_numbers = true)]
    payload_kg: Option<Positive>,
    /// Give every segment 1e-3 of the payload's mass, as the paper's formulas assume none.
    #[arg(long)]
    massless_segments: bool,
    /// The leg model (default: the built-in assets/leg.urdf).
    #[arg(long)]
    urdf: Option<PathBuf>,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
}

pub fn run(args: StaticsArgs) -> Result<()> {
    if let Some(p) = args.payload_kg
        && let Err(e) = softleg_scenario::file::PAYLOAD_KG.check("--payload-kg", p.get())
    {
        usage!("{e}");
    }
    let (knee_deg, ankle_deg) = (args.knee_deg.get(), args.ankle_deg.get());
    let config = LegConfig {
        payload_kg: args.payload_kg,
        segment_mass_fraction_of_payload: args
            .massless_segments
            .then_some(Positive::constant(1e-3)),
        limits: false,
        ..LegConfig::default()
    };
    let description = crate::assets::leg(args.urdf.as_deref())?;
    let urdf_name = crate::assets::urdf_name(args.urdf.as_deref());
    // The posture must be inside the URDF's joint limits, though the stops are off for statics.
    let (q_ankle, q_knee) = (
        ThetaMap::ANKLE.q_from_deg(ankle_deg),
        ThetaMap::KNEE.q_from_deg(knee_deg),
    );
    for (name, q, flag, value) in [
        ("ankle", q_ankle, "--ankle-deg", ankle_deg),
        ("knee", q_knee, "--knee-deg", knee_deg),
    ] {
        let joint = description
            .joint(name)
            .with_context(|| format!("{urdf_name}: no joint named '{name}'"))?;
        if let Some([lo, hi]) = joint.limits
            && (q < lo - 1e-9 || q > hi + 1e-9)
        {
            bail!("{flag} {value} is outside the {name}'s range in {urdf_name}");
        }
    }
    let mut leg = Leg::new(description, &config).context("building the leg")?;
    let (ankle, knee, hip) = (leg.joint("ankle")?, leg.joint("knee")?, leg.joint("hip")?);
    leg.set_posture(&[(ankle, q_ankle), (knee, q_knee)])?;
    let q_hip = Balance::for_leg(&leg)?.hip_q(&leg)?;
    let posture = [(ankle, q_ankle), (knee, q_knee), (hip, q_hip)];
    let tau = statics::holding_torques(&mut leg, &posture)?;
    let payload = leg.link_mass_kg(leg.link("payload")?);
    let (mass, com) = leg.moving_com();
    let cop_m = Balance::centre_of_pressure_m(&leg, tau[0]);
    let (heel, toe) = foot_extent(&leg);
    let on_foot = (heel..=toe).contains(&cop_m);
    // The paper's loads (Eq. 26, 30) in the joints' URDF signs: holding the knee extends it
    // (+q), holding the ankle pulls the tibia back (-q).
    let knee_closed = paper::knee_load_nm(payload, ankle_deg);
    let ankle_closed = -paper::ankle_load_nm(payload);
    if args.json {
        let value = json!({
            "knee_deg": knee_deg,
            "ankle_deg": ankle_deg,
            "payload_kg": payload,
            "segments": if args.massless_segments { "massless (1e-3 of the payload)" } else { "urdf" },
            "gravity_m_s2": leg.gravity_m_s2(),
            "carried_mass_kg": mass,
            "centre_of_mass_forward_of_ankle_m": com[0],
            "centre_of_pressure_forward_of_ankle_m": cop_m,
            "centre_of_pressure_on_foot": on_foot,
            "joints": {
                "ankle": { "q_rad": q_ankle, "tau_nm": tau[0], "closed_form_nm": ankle_closed },
                "knee": { "q_rad": q_knee, "tau_nm": tau[1], "closed_form_nm": knee_closed },
                "hip": { "q_rad": q_hip, "tau_nm": tau[2], "closed_form_nm": null },
            },
        });
        outln!("{value}")?;
    } else {
        outln!(
            "knee {} deg, ankle {} deg, payload {payload} kg, {} segments; hip balanced at {:.2} deg",
            knee_deg,
            ankle_deg,
            if args.massless_segments {
                "massless"
            } else {
                "URDF"
            },
            q_hip.to_degrees()
        )?;
        outln!("| joint | q (rad) | multibody (N m) | closed form (N m) |")?;
        outln!("|---|---|---|---|")?;
        outln!(
            "| ankle | {q_ankle:.4} | {:.3} | {ankle_closed:.3} |",
            tau[0]
        )?;
        outln!("| knee | {q_knee:.4} | {:.3} | {knee_closed:.3} |", tau[1])?;
        outln!("| hip | {q_hip:.4} | {:.3} | - |", tau[2])?;
        outln!(
            "centre of pressure {:.1} mm in front of the ankle ({}; foot {:.0} to {:.0} mm)",
            m_to_mm(cop_m),
            if on_foot {
                "on the foot"
            } else {
                "OFF THE FOOT"
            },
            m_to_mm(heel),
            m_to_mm(toe)
        )?;
    }
    Ok(())
}

/// Heel and toe, forward of the ankle, from the foot's box.
fn foot_extent(leg: &Leg) -> (f64, f64) {
    let root = leg.description().root();
    let ankle_x = leg.description().joint("ankle").map_or(0.0, |j| j.xyz[0]);
    root.visuals
        .iter()
        .find_map(|v| match v.shape {
            softleg_leg::description::Shape::Box { size } => Some((
                v.xyz[0] - size[0] / 2.0 - ankle_x,
                v.xyz[0] + size[0] / 2.0 - ankle_x,
            )),
            _ => None,
        })
        .unwrap_or((f64::NEG_INFINITY, f64::INFINITY))
}
