//! Every series of a run, buffered and sent to Rerun as columns.

use rerun::{RecordingStream, RecordingStreamResult, TimeColumn};
use softleg_scenario::{ActuatorFrame, Frame};

/// One quantity of one actuator.
struct Quantity {
    /// Path below `plots/<joint>/`.
    path: &'static str,
    /// Legend name.
    name: &'static str,
    /// Line colour.
    color: [u8; 3],
    /// How to read it from a frame.
    read: fn(&ActuatorFrame) -> f64,
}

/// The panels of the paper's Fig. 9/10 (angle, mass, torque, pressure) plus flow and load.
const QUANTITIES: [Quantity; 12] = [
    Quantity {
        path: "angle/command",
        name: "command (deg)",
        color: [150, 150, 150],
        read: |a| a.command_deg,
    },
    Quantity {
        path: "angle/true",
        name: "true angle (deg)",
        color: [31, 119, 180],
        read: |a| a.angle_deg,
    },
    Quantity {
        path: "angle/estimate",
        name: "estimated angle (deg)",
        color: [255, 127, 14],
        read: |a| a.estimate_deg,
    },
    Quantity {
        path: "mass/true",
        name: "air mass (g)",
        color: [31, 119, 180],
        read: |a| a.mass_g,
    },
    Quantity {
        path: "mass/estimate",
        name: "estimated air mass (g)",
        color: [255, 127, 14],
        read: |a| a.mass_estimate_g,
    },
    Quantity {
        path: "torque/applied",
        name: "actuator torque (N m)",
        color: [31, 119, 180],
        read: |a| a.torque_nm,
    },
    Quantity {
        path: "torque/estimate",
        name: "estimated torque (N m)",
        color: [255, 127, 14],
        read: |a| a.torque_estimate_nm,
    },
    Quantity {
        path: "torque/wearer",
        name: "wearer torque (N m)",
        color: [44, 160, 44],
        read: |a| a.wearer_torque_nm,
    },
    Quantity {
        path: "torque/load",
        name: "load torque (N m)",
        color: [214, 39, 40],
        read: |a| a.load_nm,
    },
    Quantity {
        path: "pressure",
        name: "gauge pressure (kPa)",
        color: [148, 103, 189],
        read: |a| a.pressure_kpa,
    },
    Quantity {
        path: "flow/command",
        name: "commanded flow (dm3/min)",
        color: [150, 150, 150],
        read: |a| a.flow_command_dm3_min,
    },
    Quantity {
        path: "flow/delivered",
        name: "delivered flow (dm3/min)",
        color: [23, 190, 207],
        read: |a| a.flow_dm3_min,
    },
];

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
    Actuator { index: usize, quantity: usize },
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
            for (quantity, q) in QUANTITIES.iter().enumerate() {
                series.push(Series {
                    entity: format!("plots/{joint}/{}", q.path),
                    name: q.name.to_string(),
                    color: q.color,
                    source: Source::Actuator { index, quantity },
                    values: Vec::new(),
                });
            }
        }
        for (index, joint) in wearer.iter().enumerate() {
            series.push(Series {
                entity: format!("plots/wearer/{joint}"),
                name: format!("wearer torque at the {joint} (N m)"),
                color: [44, 160, 44],
                source: Source::Wearer { index },
                values: Vec::new(),
            });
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
                .map_or(f64::NAN, |a| (QUANTITIES[quantity].read)(a)),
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
