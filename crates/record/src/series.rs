//! Every series of a run, buffered and sent to Rerun as columns.

use std::collections::BTreeMap;

use rerun::{RecordingStream, RecordingStreamResult, TimeColumn};
use softleg_scenario::Frame;
use softleg_scenario::series::{ACTUATOR_SERIES, Role, WEARER_SERIES};

/// One recorded series: its entity path, style, and the values buffered since the last send.
struct Series {
    entity: String,
    name: String,
    color: [u8; 3],
    /// Line width, UI points.
    width: f32,
    /// Which actuator (None: a wearer joint) and which quantity.
    source: Source,
    values: Vec<f64>,
}

#[derive(Clone, Copy)]
enum Source {
    /// Actuator `index`, quantity `quantity` of [`ACTUATOR_SERIES`].
    Actuator { index: usize, quantity: usize },
    /// Wearer joint `index`.
    Wearer { index: usize },
}

/// All the series of a run.
#[derive(Default)]
pub struct SeriesBuffer {
    series: Vec<Series>,
    times_s: Vec<f64>,
    steps: Vec<i64>,
    /// Series left out because they do not apply (NaN at the first frame, e.g. the load on
    /// the leg) are decided at the first frame.
    decided: bool,
    /// See [`SeriesBuffer::ranges`].
    ranges: BTreeMap<String, [f64; 2]>,
}

/// `plots/knee/torque/applied` -> `knee/torque`.
fn view_key(entity: &str) -> String {
    let mut parts = entity.split('/').skip(1);
    match (parts.next(), parts.next()) {
        (Some(a), Some(b)) => format!("{a}/{b}"),
        (Some(a), None) => a.to_string(),
        _ => String::new(),
    }
}

impl SeriesBuffer {
    /// The series for these actuated joints and wearer joints.
    pub fn new(actuated: &[String], wearer: &[String]) -> SeriesBuffer {
        let mut series = Vec::new();
        for (index, joint) in actuated.iter().enumerate() {
            for (quantity, q) in ACTUATOR_SERIES.iter().enumerate() {
                let Some(r) = q.recorded else { continue };
                // A true quantity is drawn wider than the estimate over it, so both show.
                let truth = q.figured.is_some_and(|f| f.role == Role::Truth);
                series.push(Series {
                    entity: format!("plots/{joint}/{}", r.path),
                    name: format!("{joint}: {} ({})", q.label, q.unit),
                    color: r.color,
                    width: if truth { 3.0 } else { 1.5 },
                    source: Source::Actuator { index, quantity },
                    values: Vec::new(),
                });
            }
        }
        for (index, joint) in wearer.iter().enumerate() {
            for q in WEARER_SERIES {
                series.push(Series {
                    entity: format!("plots/wearer/{joint}"),
                    name: format!("{joint}: wearer torque ({})", q.unit),
                    color: q.color,
                    width: 1.5,
                    source: Source::Wearer { index },
                    values: Vec::new(),
                });
            }
        }
        SeriesBuffer {
            series,
            ..SeriesBuffer::default()
        }
    }

    /// Names and colours, logged once (static).
    pub fn log_styles(&self, rec: &RecordingStream) -> RecordingStreamResult<()> {
        for s in &self.series {
            rec.log_static(
                s.entity.as_str(),
                &rerun::SeriesLines::new()
                    .with_names([s.name.as_str()])
                    .with_colors([s.color])
                    .with_widths([s.width]),
            )?;
        }
        Ok(())
    }

    fn read(source: Source, frame: &Frame) -> f64 {
        match source {
            Source::Actuator { index, quantity } => frame
                .actuators
                .get(index)
                .zip(ACTUATOR_SERIES.get(quantity))
                .map_or(f64::NAN, |(a, q)| (q.read)(a)),
            Source::Wearer { index } => frame
                .wearer_torques_nm
                .get(index)
                .copied()
                .unwrap_or(f64::NAN),
        }
    }

    /// The lowest and highest finite value sent to each view's entities so far, by the
    /// entity's first two parts below `plots/` (`knee/torque`): the plots' y ranges.
    pub fn ranges(&self) -> &BTreeMap<String, [f64; 2]> {
        &self.ranges
    }

    /// Buffers one frame.
    pub fn push(&mut self, frame: &Frame) {
        if !self.decided {
            self.series
                .retain(|s| Self::read(s.source, frame).is_finite());
            self.decided = true;
        }
        self.times_s.push(frame.time_s);
        self.steps.push(frame.step as i64);
        for s in &mut self.series {
            let v = Self::read(s.source, frame);
            if v.is_finite() {
                let r = self.ranges.entry(view_key(&s.entity)).or_insert([v, v]);
                *r = [r[0].min(v), r[1].max(v)];
            }
            s.values.push(v);
        }
    }

    /// Sends the buffered samples as one chunk per series and empties the buffer.
    pub fn send(&mut self, rec: &RecordingStream) -> RecordingStreamResult<()> {
        if self.times_s.is_empty() {
            return Ok(());
        }
        let times = TimeColumn::new_duration_secs("sim_time", self.times_s.iter().copied());
        let steps = TimeColumn::new_sequence("step", self.steps.iter().copied());
        for s in &mut self.series {
            rec.send_columns(
                s.entity.as_str(),
                [times.clone(), steps.clone()],
                rerun::Scalars::new(s.values.drain(..)).columns_of_unit_batches()?,
            )?;
        }
        self.times_s.clear();
        self.steps.clear();
        Ok(())
    }
}
