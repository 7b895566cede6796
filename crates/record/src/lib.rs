//! Headless Rerun recordings of softleg runs.
//!
//! [`RrdRecorder`] is a [`softleg_scenario::Observer`]: it owns its own `RecordingStream` (never
//! a global one) with a file sink, and writes
//!
//! - the leg in 3D: an entity tree that mirrors the URDF (`world/foot/tibia/femur/payload`), a
//!   `Transform3D` per link, the URDF's shapes, each actuator drawn across its joint and
//!   coloured by pressure, torque arrows at the actuated joints, the centre of mass and the line
//!   of gravity;
//! - every series of the run under `plots/`, buffered and sent as columns about once per second
//!   of simulated time, so a run killed midway keeps all but its last second;
//! - events as a text log (`events`), the run's provenance (`provenance`), and a blueprint.
//!
//! Timelines: `sim_time` (a duration) and `step` (a sequence). The wall-clock `log_time`
//! timeline is off, so the same run gives the same decoded data. The file's footer is written
//! when the recorder is dropped (or [`RrdRecorder::close`]d).
#![warn(missing_docs)]

mod blueprint;
mod decode;
pub mod figure;
mod leg3d;
mod series;

use std::path::{Path, PathBuf};

use rerun::RecordingStream;
use softleg_scenario::{Event, Frame, Level, Observer, Series, Start, Summary};
use softleg_units::Positive;

pub use crate::decode::Contents;
use crate::leg3d::Leg3d;
use crate::series::SeriesBuffer;

/// A cause of another library's type (Rerun's, plotters') kept as it came.
pub type BoxError = Box<dyn std::error::Error + Send + Sync>;

/// Errors of the recorder, the figures and the decoder: one variant per kind of failure, the
/// cause as `source()`.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    /// Rerun refused to open the sink or to take data.
    #[error("recording {path}")]
    Rerun {
        /// The file (or URL) recorded to.
        path: String,
        /// What Rerun said.
        source: BoxError,
    },
    /// No viewer took a stream's data before the deadline.
    #[error("recording {path}: no Rerun viewer took the data within {timeout:?}")]
    NoViewer {
        /// The URL streamed to.
        path: String,
        /// How long it waited.
        timeout: std::time::Duration,
        /// What Rerun said.
        source: BoxError,
    },
    /// The recording was used after it was closed.
    #[error("recording {path}: already closed")]
    Closed {
        /// The file (or URL).
        path: String,
    },
    /// The flush interval is shorter than the recording period.
    #[error(
        "recording: the flush interval ({flush_s} s) must be at least the recording period ({period_s} s)"
    )]
    FlushInterval {
        /// The flush interval, s.
        flush_s: f64,
        /// The recording period, s.
        period_s: f64,
    },
    /// The summary or provenance could not be written as JSON.
    #[error("recording {path}: JSON")]
    Json {
        /// The file (or URL).
        path: String,
        /// Cause.
        source: serde_json::Error,
    },
    /// A figure could not be drawn.
    #[error("drawing the figure")]
    Draw(#[source] BoxError),
    /// The bundled font did not load.
    #[error("the figure's bundled font did not load")]
    Font,
    /// The series lacks a column a figure needs.
    #[error("the series has no {column} column")]
    MissingColumn {
        /// The column.
        column: &'static str,
    },
    /// A file could not be read or written.
    #[error("cannot read or write {path}")]
    Io {
        /// The file.
        path: String,
        /// Cause.
        source: BoxError,
    },
    /// A file is not a Rerun recording.
    #[error("{path}: not a Rerun recording")]
    Decode {
        /// The file.
        path: String,
        /// What the decoder said.
        source: BoxError,
    },
}

/// How a run is recorded.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordConfig {
    /// Simulated time between recorded samples, s (default 0.01).
    pub period_s: Positive,
    /// Simulated time between sends of the buffered columns, s (default 1; at least the
    /// period).
    pub flush_s: Positive,
    /// Every how many samples the 3D leg is logged (default 10: every 100 ms of simulated time;
    /// row by row, it costs more than all the series together).
    pub leg_every: usize,
}

impl Default for RecordConfig {
    fn default() -> Self {
        RecordConfig {
            period_s: Positive::constant(0.01),
            flush_s: Positive::constant(1.0),
            leg_every: 10,
        }
    }
}

/// The Rerun application id of softleg recordings.
pub const APPLICATION_ID: &str = "softleg";

/// Records a run to an `.rrd` file.
pub struct RrdRecorder {
    rec: Option<RecordingStream>,
    path: PathBuf,
    config: RecordConfig,
    series: SeriesBuffer,
    leg: Option<Leg3d>,
    samples: usize,
    last_flush_s: f64,
    /// For a stream to a viewer: how long closing may wait.
    timeout: Option<std::time::Duration>,
    /// The layout's joints (actuated, and those compared by condition), known at the start; the
    /// blueprint is sent again with the data's ranges when the recorder closes.
    layout: Option<(Vec<String>, blueprint::Compared)>,
    /// The y range of each joint's wearer torque over the conditions logged
    /// (`conditions/JOINT`).
    condition_ranges: std::collections::BTreeMap<String, [f64; 2]>,
}

impl std::fmt::Debug for RrdRecorder {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RrdRecorder")
            .field("path", &self.path)
            .field("config", &self.config)
            .field("samples", &self.samples)
            .finish_non_exhaustive()
    }
}

fn rerun_error(path: &Path, e: impl std::error::Error + Send + Sync + 'static) -> RecordError {
    RecordError::Rerun {
        path: path.display().to_string(),
        source: Box::new(e),
    }
}

impl RrdRecorder {
    /// A recorder that writes `path` (created or truncated) when the run starts.
    pub fn to_file(path: &Path, config: RecordConfig) -> Result<RrdRecorder, RecordError> {
        Self::check(&config)?;
        let rec = rerun::RecordingStreamBuilder::new(APPLICATION_ID)
            .save(path)
            .map_err(|e| rerun_error(path, e))?;
        Ok(Self::with_stream(rec, path.to_path_buf(), config, None))
    }

    /// A recorder that streams to a running viewer at `url` (for example
    /// `rerun+http://127.0.0.1:9876/proxy`). Closing waits at most `timeout` for the viewer to
    /// take the data, and never hangs when nothing listens.
    pub fn connect(
        url: &str,
        config: RecordConfig,
        timeout: std::time::Duration,
    ) -> Result<RrdRecorder, RecordError> {
        Self::check(&config)?;
        let path = PathBuf::from(url);
        let rec = rerun::RecordingStreamBuilder::new(APPLICATION_ID)
            .connect_grpc_opts(url)
            .map_err(|e| rerun_error(&path, e))?;
        Ok(Self::with_stream(rec, path, config, Some(timeout)))
    }

    fn with_stream(
        rec: RecordingStream,
        path: PathBuf,
        config: RecordConfig,
        timeout: Option<std::time::Duration>,
    ) -> RrdRecorder {
        rec.set_log_time_enabled(false);
        RrdRecorder {
            rec: Some(rec),
            path,
            config: RecordConfig {
                leg_every: config.leg_every.max(1),
                ..config
            },
            series: SeriesBuffer::default(),
            leg: None,
            samples: 0,
            last_flush_s: 0.0,
            timeout,
            layout: None,
            condition_ranges: std::collections::BTreeMap::new(),
        }
    }

    fn check(config: &RecordConfig) -> Result<(), RecordError> {
        if config.flush_s < config.period_s {
            return Err(RecordError::FlushInterval {
                flush_s: config.flush_s.get(),
                period_s: config.period_s.get(),
            });
        }
        Ok(())
    }

    /// The file recorded to.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Sends what is buffered and closes the file (writing its footer). Dropping the recorder
    /// does the same.
    pub fn close(mut self) -> Result<(), RecordError> {
        self.flush()?;
        self.send_final_blueprint()?;
        let Some(rec) = self.rec.take() else {
            return Ok(());
        };
        let Some(timeout) = self.timeout else {
            return rec.flush_blocking().map_err(|e| rerun_error(&self.path, e));
        };
        // A viewer stream: flush with a deadline, then drop the stream on a helper thread and
        // wait for it at most as long again (the gRPC client can take seconds to give up on
        // an absent viewer). If it is still not done, it is left to finish on its own.
        let flushed = rec.flush_with_timeout(timeout);
        let (done, wait) = std::sync::mpsc::channel();
        std::thread::spawn(move || {
            drop(rec);
            let _ = done.send(());
        });
        let _ = wait.recv_timeout(timeout);
        flushed.map_err(|e| RecordError::NoViewer {
            path: self.path.display().to_string(),
            timeout,
            source: Box::new(e),
        })
    }

    /// Logs one protocol condition's wearer torques from its run's series (its
    /// `JOINT_wearer_torque_nm` columns) at `conditions/KEY/JOINT/wearer_torque` on the
    /// `sim_time` timeline, so that the conditions can be put side by side.
    pub fn log_condition(&mut self, key: &str, series: &Series) -> Result<(), RecordError> {
        let path = self.path.clone();
        let fail = |e: rerun::RecordingStreamError| rerun_error(&path, e);
        // A handle on the same stream (the ranges below are kept on `self`).
        let rec = self.rec()?.clone();
        let Some(time) = series.column("time_s") else {
            return Err(RecordError::MissingColumn { column: "time_s" });
        };
        let times = rerun::TimeColumn::new_duration_secs("sim_time", time.iter().copied());
        for column in series.columns() {
            let Some(joint) = column.strip_suffix("_wearer_torque_nm") else {
                continue;
            };
            let entity = format!("conditions/{key}/{joint}/wearer_torque");
            let color = condition_color(key);
            rec.log_static(
                entity.as_str(),
                &rerun::SeriesLines::new()
                    .with_names([format!("{joint}: {} (N m)", key.replace('_', "-"))])
                    .with_colors([color])
                    .with_widths([1.5]),
            )
            .map_err(fail)?;
            let values = series.column(column).unwrap_or_default();
            for v in values.iter().copied().filter(|v| v.is_finite()) {
                let r = self
                    .condition_ranges
                    .entry(format!("conditions/{joint}"))
                    .or_insert([v, v]);
                *r = [r[0].min(v), r[1].max(v)];
            }
            rec.send_columns(
                entity.as_str(),
                [times.clone()],
                rerun::Scalars::new(values)
                    .columns_of_unit_batches()
                    .map_err(|e| rerun_error(&path, e))?,
            )
            .map_err(fail)?;
        }
        Ok(())
    }

    /// Logs the protocol's learning curves (static bar charts, one bar per trial, the recorded
    /// trial last) at `learning/JOINT/tracking/KEY` (RMS tracking error, deg) and
    /// `learning/JOINT/peak_extension/KEY` (peak extension moment, N m), for each condition
    /// practised.
    pub fn log_learning_curves(
        &mut self,
        habituation: &softleg_scenario::practice::Habituation,
    ) -> Result<(), RecordError> {
        let path = self.path.clone();
        let fail = |e: rerun::RecordingStreamError| rerun_error(&path, e);
        let rec = self.rec()?.clone();
        for (key, curve) in &habituation.curves {
            let trials: Vec<i64> = curve.iter().map(|t| i64::from(t.trial)).collect();
            let joints: Vec<&String> = curve
                .first()
                .map(|t| t.joints.keys().collect())
                .unwrap_or_default();
            for joint in joints {
                let tracking: Vec<f64> = curve
                    .iter()
                    .map(|t| {
                        t.rms_tracking_error_deg
                            .get(joint)
                            .copied()
                            .flatten()
                            .unwrap_or(f64::NAN)
                    })
                    .collect();
                let peak: Vec<f64> = curve
                    .iter()
                    .map(|t| {
                        t.joints
                            .get(joint)
                            .map_or(f64::NAN, |j| j.peak_extension_nm)
                    })
                    .collect();
                for (what, values) in [("tracking", tracking), ("peak_extension", peak)] {
                    rec.log_static(
                        format!("learning/{joint}/{what}/{key}"),
                        &rerun::BarChart::new(values.as_slice())
                            .with_abscissa(trials.as_slice())
                            .with_color(condition_color(key)),
                    )
                    .map_err(fail)?;
                }
            }
        }
        Ok(())
    }

    /// The blueprint again, now with every plot's y range known (room for its legend above
    /// the data); it replaces the one sent at the start.
    fn send_final_blueprint(&mut self) -> Result<(), RecordError> {
        let Some((actuated, compared)) = self.layout.take() else {
            return Ok(());
        };
        let mut ranges = self.series.ranges().clone();
        ranges.extend(self.condition_ranges.clone());
        let rec = self.rec()?;
        blueprint::send(rec, &actuated, &compared, &ranges).map_err(|e| rerun_error(&self.path, e))
    }

    fn rec(&self) -> Result<&RecordingStream, RecordError> {
        self.rec.as_ref().ok_or_else(|| RecordError::Closed {
            path: self.path.display().to_string(),
        })
    }

    fn json(&self, value: &serde_json::Value) -> Result<String, RecordError> {
        serde_json::to_string_pretty(value).map_err(|source| RecordError::Json {
            path: self.path.display().to_string(),
            source,
        })
    }

    fn flush(&mut self) -> Result<(), RecordError> {
        if let Some(rec) = &self.rec {
            self.series
                .send(rec)
                .map_err(|e| rerun_error(&self.path, e))?;
        }
        Ok(())
    }
}

/// A protocol condition's colour, the same in the recording and the run figure: no-exo blue,
/// zero-torque orange, assist-naive purple, assist green.
pub fn condition_color(key: &str) -> [u8; 3] {
    match key {
        "no_exo" => [31, 119, 180],
        "zero_torque" => [255, 127, 14],
        "assist_naive" => [148, 103, 189],
        _ => [44, 160, 44],
    }
}

impl Drop for RrdRecorder {
    fn drop(&mut self) {
        // Errors here cannot be reported; close() reports them.
        let _ = self.flush();
    }
}

impl Observer for RrdRecorder {
    type Error = RecordError;

    fn period_s(&self) -> f64 {
        self.config.period_s.get()
    }

    fn start(&mut self, start: &Start) -> Result<(), RecordError> {
        self.series = SeriesBuffer::new(&start.actuated, &start.wearer_joints);
        let leg = Leg3d::new(start.description, &start.actuated, &start.actuated_joints);
        let path = self.path.clone();
        let fail = |e: rerun::RecordingStreamError| rerun_error(&path, e);
        let provenance = serde_json::json!({
            "name": start.name,
            "provenance": start.provenance,
            "load": start.scenario.load,
            "feedback": start.scenario.feedback,
            "plant": start.scenario.plant_kind(),
        });
        let text = self.json(&provenance)?;
        let rec = self.rec()?;
        rec.send_recording_name(start.name).map_err(fail)?;
        rec.log_static("provenance", &rerun::TextDocument::new(text))
            .map_err(fail)?;
        self.series.log_styles(rec).map_err(fail)?;
        leg.log_static(rec).map_err(fail)?;
        // The conditions' plots cover every joint the wearer drives: the actuated ones and
        // its own.
        let conditions = &start.scenario.protocol.conditions;
        let compared = if conditions.len() > 1 {
            blueprint::Compared {
                joints: start
                    .actuated
                    .iter()
                    .chain(&start.wearer_joints)
                    .cloned()
                    .collect(),
                conditions: conditions.iter().map(|c| c.key().to_string()).collect(),
                practised: start.scenario.habituation_trials() > 0,
            }
        } else {
            blueprint::Compared::default()
        };
        blueprint::send(
            rec,
            &start.actuated,
            &compared,
            &std::collections::BTreeMap::new(),
        )
        .map_err(fail)?;
        self.layout = Some((start.actuated.clone(), compared));
        self.leg = Some(leg);
        Ok(())
    }

    fn frame(&mut self, frame: &Frame) -> Result<(), RecordError> {
        self.series.push(frame);
        let leg_due = self.samples.is_multiple_of(self.config.leg_every);
        self.samples += 1;
        if let (true, Some(leg), Some(multibody)) = (leg_due, &self.leg, frame.leg) {
            let rec = self.rec()?;
            rec.set_duration_secs("sim_time", frame.time_s);
            rec.set_time_sequence("step", frame.step as i64);
            leg.log_frame(rec, multibody, frame)
                .map_err(|e| rerun_error(&self.path, e))?;
        }
        if frame.time_s - self.last_flush_s >= self.config.flush_s.get() - 1e-9 {
            self.flush()?;
            self.last_flush_s = frame.time_s;
        }
        Ok(())
    }

    fn event(&mut self, event: &Event) -> Result<(), RecordError> {
        let rec = self.rec()?;
        rec.set_duration_secs("sim_time", event.time_s);
        let text = if event.joint.is_empty() {
            event.what.clone()
        } else {
            format!("{}: {}", event.joint, event.what)
        };
        let level = match event.level {
            Level::Info => rerun::TextLogLevel::INFO,
            Level::Warning => rerun::TextLogLevel::WARN,
            Level::Error => rerun::TextLogLevel::ERROR,
        };
        rec.log("events", &rerun::TextLog::new(text).with_level(level))
            .map_err(|e| rerun_error(&self.path, e))
    }

    fn finish(&mut self, summary: &Summary) -> Result<(), RecordError> {
        self.flush()?;
        // The summary without its wall time, so that the same run gives the same recording.
        let mut value = serde_json::to_value(summary).map_err(|source| RecordError::Json {
            path: self.path.display().to_string(),
            source,
        })?;
        value["wall_s"] = serde_json::Value::Null;
        let text = self.json(&value)?;
        let rec = self.rec()?;
        rec.log_static("summary", &rerun::TextDocument::new(text))
            .map_err(|e| rerun_error(&self.path, e))?;
        Ok(())
    }
}
