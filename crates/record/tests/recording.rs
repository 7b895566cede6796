//! The written .rrd, read back with Rerun's own decoder.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::PathBuf;

use softleg_record::{Contents, RecordConfig, RrdRecorder};
use softleg_scenario::Scenario;

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("softleg-record-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(format!("{name}.rrd"))
}

fn record(path: &std::path::Path) -> softleg_scenario::RunOutput {
    let scenario = Scenario::shipped("squat_to_stand_pid_45kg").unwrap();
    let mut recorder = RrdRecorder::to_file(path, RecordConfig::default()).unwrap();
    let out = scenario.run_observed(&mut recorder).unwrap();
    recorder.close().unwrap();
    out
}

/// A shipped scenario's protocol, cut to `duration_s`, recorded with every condition as the
/// command line does it, and read back.
fn record_protocol(
    name: &str,
    shipped: &str,
    duration_s: f64,
) -> (softleg_scenario::ProtocolOutput, Contents) {
    let path = scratch(name);
    let mut scenario = Scenario::shipped(shipped).unwrap();
    scenario
        .edit(|f| f.duration_s = softleg_units::Positive::new(duration_s).unwrap())
        .unwrap();
    let mut recorder = RrdRecorder::to_file(&path, RecordConfig::default()).unwrap();
    let protocol = scenario.run_protocol(&mut recorder).unwrap();
    for (c, run) in &protocol.runs {
        recorder.log_condition(c.key(), &run.series).unwrap();
    }
    if let Some(h) = &protocol.main().summary.habituation {
        recorder.log_learning_curves(h).unwrap();
    }
    recorder.close().unwrap();
    (protocol, Contents::read(&path).unwrap())
}

#[test]
fn the_recording_has_the_leg_every_series_and_the_summarys_numbers() {
    let path = scratch("full");
    let out = record(&path);
    let size = std::fs::metadata(&path).unwrap().len();
    println!("{}: {size} bytes", path.display());
    assert!(size < 5_000_000, "{size} bytes");
    let contents = Contents::read(&path).unwrap();
    for entity in [
        "world",
        "world/foot",
        "world/foot/tibia",
        "world/foot/tibia/femur",
        "world/foot/tibia/femur/payload",
        "world/foot/tibia/femur/payload/visual_0",
        "world/actuators/knee",
        "world/actuators/ankle",
        "world/torques/knee",
        "world/com",
        "world/gravity_line",
        "events",
        "provenance",
        "summary",
    ] {
        assert!(
            contents.entities.contains_key(entity),
            "missing {entity}: {:?}",
            contents.entities.keys()
        );
    }
    assert!(contents.has_blueprint);
    // Every series: 16 s at the 10 ms default, both ends included.
    let series: Vec<&String> = contents.scalars.keys().collect();
    println!("{} series: {series:?}", series.len());
    for joint in ["knee", "ankle"] {
        for q in [
            "angle/command",
            "angle/true",
            "angle/estimate",
            "mass/true",
            "mass/estimate",
            "torque/applied",
            "torque/estimate",
            "torque/wearer",
            "pressure",
            "flow/command",
            "flow/delivered",
        ] {
            let path = format!("plots/{joint}/{q}");
            let samples = contents
                .scalars
                .get(&path)
                .unwrap_or_else(|| panic!("no {path}"));
            assert_eq!(samples.len(), 1601, "{path}");
        }
        // On the leg the load is the quasi-static gravity load.
        assert_eq!(
            contents.scalars[&format!("plots/{joint}/torque/load")].len(),
            1601
        );
        let a = &out.summary.actuators[joint];
        let angle = contents.scalars[&format!("plots/{joint}/angle/true")]
            .last()
            .unwrap();
        assert_eq!(angle.0, 16.0);
        assert!(
            (angle.1 - a.final_angle_deg).abs() < 1e-9,
            "{joint}: {} vs {}",
            angle.1,
            a.final_angle_deg
        );
        // The summary's peak is over every 2 ms step; the recording samples every 10 ms.
        let peak = contents.scalars[&format!("plots/{joint}/pressure")]
            .iter()
            .map(|s| s.1)
            .fold(f64::MIN, f64::max);
        println!(
            "{joint}: recorded peak {peak:.4} kPa, summary {:.4} kPa",
            a.peak_pressure_kpa
        );
        assert!(peak <= a.peak_pressure_kpa + 1e-9 && a.peak_pressure_kpa - peak < 0.2);
        // The recorder and the CSV read the same declaration from the same frames: at every
        // control sample (every fifth recorded one) each recorded quantity that the CSV also
        // has is the CSV's number.
        for (q, column) in [
            ("angle/command", "command_deg"),
            ("angle/estimate", "estimate_deg"),
            ("mass/true", "mass_g"),
            ("pressure", "pressure_kpa"),
            ("torque/applied", "torque_nm"),
            ("torque/load", "load_nm"),
            ("flow/command", "flow_command_dm3_min"),
        ] {
            let recorded = &contents.scalars[&format!("plots/{joint}/{q}")];
            let csv = out.series.column(&format!("{joint}_{column}")).unwrap();
            assert_eq!(csv.len(), 321);
            for (k, value) in csv.iter().enumerate() {
                let (t, r) = recorded[5 * k];
                assert!((t - 0.05 * k as f64).abs() < 1e-9);
                assert_eq!(r, *value, "{joint} {q} at {t} s");
            }
        }
    }
    assert!(contents.scalars.contains_key("plots/wearer/hip"));
    // The events are the summary's.
    assert_eq!(contents.text_log.len(), out.summary.events.len());
}

#[test]
fn the_same_run_gives_the_same_decoded_data() {
    let (a, b) = (scratch("same-a"), scratch("same-b"));
    record(&a);
    record(&b);
    let (ca, cb) = (Contents::read(&a).unwrap(), Contents::read(&b).unwrap());
    assert_eq!(ca, cb);
}

#[test]
fn a_file_cut_short_still_reads_up_to_the_cut() {
    let path = scratch("cut");
    record(&path);
    let bytes = std::fs::read(&path).unwrap();
    let cut = scratch("cut-short");
    std::fs::write(&cut, &bytes[..bytes.len() * 6 / 10]).unwrap();
    let contents = Contents::read(&cut).unwrap();
    let angle = &contents.scalars["plots/knee/angle/true"];
    println!(
        "cut at 60 %: {} of 1601 knee-angle samples, up to {:.2} s",
        angle.len(),
        angle.last().unwrap().0
    );
    assert!(angle.len() > 100 && angle.len() < 1601);
    // Not an .rrd at all: a clear error.
    let junk = scratch("junk");
    std::fs::write(&junk, b"not a recording").unwrap();
    assert!(Contents::read(&junk).is_err());
}

#[test]
fn the_protocols_conditions_travel_with_the_recording() {
    let (protocol, contents) = record_protocol("conditions", "squat_human_45kg", 2.0);
    for (c, run) in &protocol.runs {
        for joint in ["ankle", "knee", "hip"] {
            let entity = format!("conditions/{}/{joint}/wearer_torque", c.key());
            let logged = contents
                .scalars
                .get(&entity)
                .unwrap_or_else(|| panic!("{entity}"));
            let column = run
                .series
                .column(&format!("{joint}_wearer_torque_nm"))
                .unwrap();
            assert_eq!(logged.len(), column.len(), "{entity}");
            let last = logged.last().unwrap();
            assert!(
                (last.0 - 2.0).abs() < 1e-9 && (last.1 - column[column.len() - 1]).abs() < 1e-9
            );
        }
    }
    // The practice's learning curves: per condition practised and joint, tracking and peak
    // moment over the trials, each in a view of its own.
    let h = protocol.main().summary.habituation.as_ref().unwrap();
    assert_eq!(h.trials, 30);
    for key in ["no_exo", "zero_torque", "assist"] {
        assert_eq!(h.curves[key].len(), 31, "{key}");
        for joint in ["ankle", "knee", "hip"] {
            for what in ["tracking", "peak_extension"] {
                let entity = format!("learning/{joint}/{what}/{key}");
                assert!(contents.entities.contains_key(&entity), "{entity}");
            }
        }
    }
    for joint in ["ankle", "knee", "hip"] {
        for condition in ["no-exo", "zero-torque", "assist"] {
            for view in [
                format!("{joint}, {condition}: RMS tracking error by trial (deg)"),
                format!("{joint}, {condition}: peak extension moment by trial (N m)"),
            ] {
                assert!(contents.view_names.contains(&view), "{view}");
            }
        }
    }
}

#[test]
fn the_recording_opens_on_sim_time_with_each_joint_named_and_warnings_as_warnings() {
    let (protocol, contents) = record_protocol("readable", "squat_to_stand_45kg", 3.0);
    // The blueprint selects simulated time, not the step counter.
    assert_eq!(contents.blueprint_timeline.as_deref(), Some("sim_time"));
    // A plot per joint and panel, and one per joint comparing the conditions.
    for joint in ["knee", "ankle"] {
        for panel in [
            "Bending angle (deg)",
            "Torque (N m)",
            "Gauge pressure (kPa)",
        ] {
            let view = format!("{joint}: {panel}");
            assert!(
                contents.view_names.contains(&view),
                "{view}: {:?}",
                contents.view_names
            );
        }
    }
    for joint in ["ankle", "knee", "hip"] {
        let view = format!("{joint}: wearer torque by condition (N m)");
        assert!(contents.view_names.contains(&view), "{view}");
    }
    // Every series' legend names its joint, no two series share a name, and within a joint's
    // plot the true and estimated quantities have their own colours.
    let styles = &contents.series_styles;
    assert!(styles.len() > 20, "{styles:?}");
    let mut names: Vec<&String> = styles.values().map(|(n, _)| n).collect();
    names.sort();
    names.dedup();
    assert_eq!(
        names.len(),
        styles.len(),
        "a legend name is used twice: {styles:?}"
    );
    for (entity, (name, _)) in styles {
        let joint = entity.split('/').nth(if entity.starts_with("conditions") {
            2
        } else {
            1
        });
        let joint = match joint {
            Some("wearer") => entity.rsplit('/').next(),
            j => j,
        };
        let joint = joint.unwrap();
        assert!(name.starts_with(&format!("{joint}: ")), "{entity}: {name}");
    }
    for joint in ["knee", "ankle"] {
        let color = |q: &str| styles[&format!("plots/{joint}/{q}")].1;
        assert_ne!(color("angle/true"), color("angle/estimate"));
        assert_ne!(color("torque/applied"), color("torque/estimate"));
        assert_ne!(color("torque/applied"), color("torque/wearer"));
    }
    // The events keep their levels: every warning of the run is a WARN line.
    let summary = &protocol.main().summary;
    assert_eq!(contents.text_log_levels.len(), summary.events.len());
    for (level, event) in contents.text_log_levels.iter().zip(&summary.events) {
        let expected = match event.level {
            softleg_scenario::Level::Warning => "WARN",
            softleg_scenario::Level::Error => "ERROR",
            softleg_scenario::Level::Info => "INFO",
        };
        assert_eq!(level, expected, "{}", event.what);
    }
    assert!(
        contents
            .text_log
            .iter()
            .zip(&contents.text_log_levels)
            .any(|(t, l)| t.contains("ends before the movement does") && l == "WARN"),
        "{:?}",
        contents.text_log
    );
}
