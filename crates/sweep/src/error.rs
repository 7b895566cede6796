//! What can go wrong with a sweep, and the one way a file's failure is named.

use std::path::Path;

/// What can go wrong with a sweep.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// A file cannot be read or written.
    #[error("cannot read or write {path}")]
    Io {
        /// File.
        path: String,
        /// Cause.
        source: std::io::Error,
    },
    /// The sweep file is not valid TOML or does not match its schema (the message names the
    /// field and the line).
    #[error(transparent)]
    Parse(#[from] softleg_scenario::file::TomlError),
    /// The sweep file is invalid; the message names the field.
    #[error("{field}: {message}")]
    Invalid {
        /// Field (dotted path).
        field: String,
        /// What is wrong.
        message: String,
    },
    /// The base scenario is invalid.
    #[error("base scenario")]
    Scenario(#[from] softleg_scenario::ScenarioError),
    /// A grid point is not a valid scenario.
    #[error("axes ({params})")]
    Point {
        /// The point's values, `a = 1, b = 2`.
        params: String,
        /// Why the scenario refused them.
        source: softleg_scenario::ScenarioError,
    },
    /// A `sweep.json` is not a sweep record.
    #[error("{path}: not a sweep record")]
    NotARecord {
        /// The file.
        path: String,
        /// What the JSON reader said.
        source: serde_json::Error,
    },
    /// The sweep record cannot be written as JSON.
    #[error("the sweep record as JSON")]
    Json(#[source] serde_json::Error),
    /// The thread pool could not be built.
    #[error("the sweep's thread pool")]
    ThreadPool(#[from] rayon::ThreadPoolBuildError),
    /// A run panicked while it held the results file (its lock is poisoned).
    #[error("{path}: a run failed while writing it")]
    Poisoned {
        /// The results file.
        path: String,
    },
    /// The output directory holds results of another sweep or model, or shards do not fit
    /// together.
    #[error("{0}")]
    Mismatch(String),
}

/// A file that cannot be read or written, named.
pub(crate) fn io(path: &Path, source: std::io::Error) -> SweepError {
    SweepError::Io {
        path: path.display().to_string(),
        source,
    }
}
