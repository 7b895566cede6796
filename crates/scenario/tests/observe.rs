//! An observer sees the run at its own rate, every event once, and the same numbers the
//! summary reports.
#![allow(clippy::unwrap_used)]

use softleg_scenario::{Event, Frame, Observer, Scenario, Start, Summary};

#[derive(Default)]
struct Tally {
    starts: usize,
    frames: Vec<(f64, f64, f64)>,
    events: Vec<Event>,
    finished: Option<Summary>,
    leg_seen: bool,
}

impl Observer for Tally {
    type Error = std::convert::Infallible;
    fn period_s(&self) -> f64 {
        0.01
    }
    fn start(&mut self, start: &Start) -> Result<(), Self::Error> {
        self.starts += 1;
        assert_eq!(start.actuated, ["knee", "ankle"]);
        assert_eq!(start.wearer_joints, ["hip"]);
        Ok(())
    }
    fn frame(&mut self, frame: &Frame) -> Result<(), Self::Error> {
        self.leg_seen |= frame.leg.is_some();
        let knee = &frame.actuators[0];
        self.frames
            .push((frame.time_s, knee.angle_deg, knee.pressure_kpa));
        Ok(())
    }
    fn event(&mut self, event: &Event) -> Result<(), Self::Error> {
        self.events.push(event.clone());
        Ok(())
    }
    fn finish(&mut self, summary: &Summary) -> Result<(), Self::Error> {
        self.finished = Some(summary.clone());
        Ok(())
    }
}

#[test]
fn a_recorder_sees_every_period_every_event_and_the_summarys_numbers() {
    let s = Scenario::shipped("squat_to_stand_pid_45kg").unwrap();
    let mut tally = Tally::default();
    let out = s.run_observed(&mut tally).unwrap();
    assert_eq!(tally.starts, 1);
    assert!(tally.leg_seen);
    // 16 s at 10 ms, both ends included.
    assert_eq!(tally.frames.len(), 1601);
    for (k, (t, _, _)) in tally.frames.iter().enumerate() {
        assert!((t - k as f64 * 0.01).abs() < 1e-9, "frame {k} at {t}");
    }
    let summary = tally.finished.unwrap();
    assert_eq!(summary.steps, out.summary.steps);
    // Every event once, and the same ones the summary lists.
    let mut seen = tally.events.clone();
    seen.sort_by(|a, b| a.time_s.total_cmp(&b.time_s));
    assert_eq!(seen, out.summary.events);
    // The last frame is the end state.
    let knee = &out.summary.actuators["knee"];
    let (t, angle, _) = *tally.frames.last().unwrap();
    assert_eq!(t, 16.0);
    assert!(
        (angle - knee.final_angle_deg).abs() < 1e-9,
        "{angle} vs {}",
        knee.final_angle_deg
    );
    let unobserved = s.run().unwrap();
    assert_eq!(
        unobserved.series.to_csv(),
        out.series.to_csv(),
        "watching changes nothing"
    );
}
