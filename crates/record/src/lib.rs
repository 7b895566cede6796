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
use softleg_scenario::{Event, Frame, Observer, ScenarioError, Start, Summary};

pub use crate::decode::Contents;
use crate::leg3d::Leg3d;
use crate::series::SeriesBuffer;

/// Errors of the recorder.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    /// Rerun refused to open the sink or to take data.
    #[error("recording {path}: {message}")]
    Rerun {
        /// The file (or URL) recorded to.
        path: String,
        /// What Rerun said.
        message: String,
    },
    /// A setting is impossible.
    #[error("recording: {0}")]
    Config(String),
}

/// How a run is recorded.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordConfig {
    /// Simulated time between recorded samples, s (default 0.01).
    pub period_s: f64,
    /// Simulated time between sends of the buffered columns, s (default 1).
    pub flush_s: f64,
    /// Every how many samples the 3D leg is logged (default 10: every 100 ms of simulated time;
    /// row by row, it costs more than all the series together).
    pub leg_every: usize,
}

impl Default for RecordConfig {
    fn default() -> Self {
        RecordConfig {
            period_s: 0.01,
            flush_s: 1.0,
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

fn rerun_error(path: &Path, e: impl std::fmt::Display) -> RecordError {
    RecordError::Rerun {
        path: path.display().to_string(),
        message: e.to_string(),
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
        }
    }

    fn check(config: &RecordConfig) -> Result<(), RecordError> {
        if !(config.period_s.is_finite() && config.period_s > 0.0) {
            return Err(RecordError::Config(format!(
                "the recording period must be > 0 s, got {}",
                config.period_s
            )));
        }
        if !(config.flush_s.is_finite() && config.flush_s >= config.period_s) {
            return Err(RecordError::Config(format!(
                "the flush interval must be at least the recording period, got {} s",
                config.flush_s
            )));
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
        flushed.map_err(|e| RecordError::Rerun {
            path: self.path.display().to_string(),
            message: format!("no Rerun viewer took the data within {timeout:?} ({e})"),
        })
    }

    fn rec(&self) -> Result<&RecordingStream, ScenarioError> {
        self.rec.as_ref().ok_or_else(|| {
            ScenarioError::Asset(format!("{}: recording closed", self.path.display()))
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

impl Drop for RrdRecorder {
    fn drop(&mut self) {
        // Errors here cannot be reported; close() reports them.
        let _ = self.flush();
    }
}

fn to_scenario_error(e: RecordError) -> ScenarioError {
    ScenarioError::Asset(e.to_string())
}

impl Observer for RrdRecorder {
    fn period_s(&self) -> f64 {
        self.config.period_s
    }

    fn start(&mut self, start: &Start) -> Result<(), ScenarioError> {
        self.series = SeriesBuffer::new(&start.actuated, &start.wearer_joints);
        let leg = Leg3d::new(start.description, &start.actuated);
        let path = self.path.clone();
        let fail = |e: rerun::RecordingStreamError| {
            ScenarioError::Asset(rerun_error(&path, e).to_string())
        };
        let rec = self.rec()?;
        rec.send_recording_name(start.name).map_err(fail)?;
        let provenance = serde_json::json!({
            "name": start.name,
            "provenance": start.provenance,
            "load": start.scenario.load,
            "feedback": start.scenario.feedback,
            "plant": start.scenario.plant,
        });
        let text = serde_json::to_string_pretty(&provenance)
            .map_err(|e| ScenarioError::Asset(e.to_string()))?;
        rec.log_static("provenance", &rerun::TextDocument::new(text))
            .map_err(fail)?;
        self.series.log_styles(rec).map_err(fail)?;
        leg.log_static(rec).map_err(fail)?;
        blueprint::send(rec, &start.actuated).map_err(fail)?;
        self.leg = Some(leg);
        Ok(())
    }

    fn frame(&mut self, frame: &Frame) -> Result<(), ScenarioError> {
        self.series.push(frame);
        let leg_due = self.samples.is_multiple_of(self.config.leg_every);
        self.samples += 1;
        if let (true, Some(leg), Some(multibody)) = (leg_due, &self.leg, frame.leg) {
            let rec = self.rec()?;
            rec.set_duration_secs("sim_time", frame.time_s);
            rec.set_time_sequence("step", frame.step as i64);
            leg.log_frame(rec, multibody, frame)
                .map_err(|e| ScenarioError::Asset(rerun_error(&self.path, e).to_string()))?;
        }
        if frame.time_s - self.last_flush_s >= self.config.flush_s - 1e-9 {
            self.flush().map_err(to_scenario_error)?;
            self.last_flush_s = frame.time_s;
        }
        Ok(())
    }

    fn event(&mut self, event: &Event) -> Result<(), ScenarioError> {
        let rec = self.rec()?;
        rec.set_duration_secs("sim_time", event.time_s);
        let text = if event.joint.is_empty() {
            event.what.clone()
        } else {
            format!("{}: {}", event.joint, event.what)
        };
        rec.log(
            "events",
            &rerun::TextLog::new(text).with_level(rerun::TextLogLevel::INFO),
        )
        .map_err(|e| ScenarioError::Asset(rerun_error(&self.path, e).to_string()))
    }

    fn finish(&mut self, summary: &Summary) -> Result<(), ScenarioError> {
        self.flush().map_err(to_scenario_error)?;
        // The summary without its wall time, so that the same run gives the same recording.
        let mut value =
            serde_json::to_value(summary).map_err(|e| ScenarioError::Asset(e.to_string()))?;
        value["wall_s"] = serde_json::Value::Null;
        let text = serde_json::to_string_pretty(&value)
            .map_err(|e| ScenarioError::Asset(e.to_string()))?;
        let rec = self.rec()?;
        rec.log_static("summary", &rerun::TextDocument::new(text))
            .map_err(|e| ScenarioError::Asset(rerun_error(&self.path, e).to_string()))?;
        Ok(())
    }
}
