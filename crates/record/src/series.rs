//! Every series of a run, buffered and sent to Rerun as columns.

use rerun::{RecordingStream, RecordingStreamResult, TimeColumn};
use softleg_scenario::Frame;
use softleg_scenario::series::{ACTUATOR_SERIES, WEARER_SERIES};

/// One recorded series: its entity path, style, and the values buffered since the last send.
struct Series {
    entity: String,
    name: String,
    color: [u8; 3],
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
}

impl SeriesBuffer {
    /// The series for these actuated joints and wearer joints.
    pub fn new(actuated: &[String], wearer: &[String]) -> SeriesBuffer {
        let mut series = Vec::new();
        for (index, joint) in actuated.iter().enumerate() {
            for (quantity, q) in ACTUATOR_SERIES.iter().enumerate() {
                let Some(r) = q.recorded else { continue };
                series.push(Series {
                    entity: format!("plots/{joint}/{}", r.path),
                    name: format!("{} ({})", q.label, q.unit),
                    color: r.color,
                    source: Source::Actuator { index, quantity },
                    values: Vec::new(),
                });
            }
        }
        for (index, joint) in wearer.iter().enumerate() {
            for q in WEARER_SERIES {
                series.push(Series {
                    entity: format!("plots/wearer/{joint}"),
                    name: format!("wearer torque at the {joint} ({})", q.unit),
                    color: q.color,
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
                    .with_widths([1.5]),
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
            s.values.push(Self::read(s.source, frame));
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
