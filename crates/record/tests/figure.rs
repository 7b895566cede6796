//! The run's figure: a PNG of the right size with ink in every panel, drawn with the bundled
//! font, the same bytes for the same run.
#![allow(clippy::unwrap_used)]

use softleg_record::figure::{run_panels, write_run_png};
use softleg_scenario::{LoadMode, Scenario};

#[test]
fn every_panel_of_the_figure_has_its_lines_and_the_same_run_draws_the_same_png() {
    let mut s = Scenario::shipped("ankle_45kg").unwrap();
    s.edit(|f| f.load = LoadMode::ClosedForm).unwrap();
    let out = s.run().unwrap();
    let dir = std::env::temp_dir().join(format!("softleg-figure-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (a, b) = (dir.join("a.png"), dir.join("b.png"));
    let joints = vec!["ankle".to_string()];
    write_run_png(&a, "ankle", &out.series, &joints).unwrap();
    write_run_png(&b, "ankle", &out.series, &joints).unwrap();
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&a).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut pixels = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut pixels).unwrap();
    assert_eq!((info.width, info.height), (1200, 1100));
    // Four panels below a 40 px title: each band must have coloured (line) pixels, not just
    // the grey and black of axes and text.
    let panels = run_panels(&joints).len();
    let band = (1100 - 40) / panels as u32;
    for p in 0..panels as u32 {
        let coloured = (40 + p * band..40 + (p + 1) * band)
            .flat_map(|y| (0..1200).map(move |x| (x, y)))
            .filter(|&(x, y)| {
                let i = ((y * 1200 + x) * 3) as usize;
                let (r, g, b) = (pixels[i] as i32, pixels[i + 1] as i32, pixels[i + 2] as i32);
                (r - g).abs() > 40 || (g - b).abs() > 40 || (r - b).abs() > 40
            })
            .count();
        assert!(coloured > 500, "panel {p}: {coloured} coloured pixels");
    }
    // The title's text was drawn (dark pixels in the title band): the bundled font works.
    let dark = (0..40u32)
        .flat_map(|y| (0..600).map(move |x| (x, y)))
        .filter(|&(x, y)| pixels[((y * 1200 + x) * 3) as usize] < 100)
        .count();
    assert!(dark > 50, "{dark} dark pixels in the title");
}

#[test]
fn the_conditions_panel_carries_each_conditions_wearer_torque() {
    let mut scenario = softleg_scenario::Scenario::shipped("squat_human_45kg").unwrap();
    scenario
        .edit(|f| f.duration_s = softleg_units::Positive::constant(1.0))
        .unwrap();
    let protocol = scenario
        .run_protocol(&mut softleg_scenario::Unobserved)
        .unwrap();
    let conditions = protocol.series_by_condition();
    let joints = ["ankle", "knee", "hip"].map(String::from);
    let (merged, panels) =
        softleg_record::figure::with_conditions(&protocol.main().series, &conditions, &joints);
    assert_eq!(panels.len(), 3);
    assert_eq!(panels[1].lines.len(), 3, "one line per condition");
    let no_exo = merged.column("no_exo_knee_wearer_torque_nm").unwrap();
    let own = protocol.runs[0]
        .1
        .series
        .column("knee_wearer_torque_nm")
        .unwrap();
    assert_eq!(no_exo, own);
    let dir = std::env::temp_dir().join(format!("softleg-fig-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let png = dir.join("conditions.png");
    softleg_record::figure::write_run_png_with_conditions(
        &png,
        "conditions",
        &protocol.main().series,
        &["knee".to_string(), "ankle".to_string()],
        &conditions,
        &joints,
    )
    .unwrap();
    assert!(std::fs::metadata(&png).unwrap().len() > 10_000);
}
