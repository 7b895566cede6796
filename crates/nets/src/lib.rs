//! The pneumatic model's networks at run time: evaluation, model files, and the guard that keeps
//! a net from extrapolating silently outside its confidence box.
//!
//! A [`Net`] is a fully connected feed-forward network as MATLAB's `fitnet` builds it: `tansig`
//! hidden layers, a linear output layer, inputs and targets scaled to [-1, 1] by `mapminmax`
//! (the scaling is stored with the net). Evaluation is in f64 and allocates nothing.
//! A 2-input net may also carry the [`Hull`] of its training inputs, a tighter coverage test
//! than the box.
//! Training lives in `softleg-fit`; this crate is all a plant or an estimator needs.
//!
//! ```
//! use softleg_nets::{Net, Layer, Activation, Scaling, Signal};
//! // y = 2 x + 1 on x in [0, 1], as a net with no hidden layer.
//! let net = Net::new(
//!     vec![Signal::new("x", "1", 0.0, 1.0)],
//!     vec![Signal::new("y", "1", 1.0, 3.0)],
//!     vec![Layer { inputs: 1, outputs: 1, weights: vec![1.0], biases: vec![0.0], activation: Activation::Linear }],
//! )?;
//! let mut y = [0.0];
//! net.eval_into(&[0.25], &mut y)?;
//! assert!((y[0] - 1.5).abs() < 1e-12);
//! # Ok::<(), softleg_nets::NetError>(())
//! ```

mod file;
mod guard;
mod hull;
mod net;

pub use file::{FORMAT_VERSION, NetFile, TrainingInfo};
pub use guard::{OutOfBoxCount, OutsidePolicy};
pub use hull::{HULL_TOLERANCE, Hull, HullError};
pub use net::{Activation, Layer, MAX_WIDTH, Net, Scaling, Signal};

/// What can go wrong with a net or its file.
#[derive(Debug, thiserror::Error)]
pub enum NetError {
    /// The net's structure is inconsistent; the message names the part.
    #[error("invalid net: {0}")]
    Invalid(String),
    /// An input or output slice has the wrong length.
    #[error("{what}: expected {expected} values, got {got}")]
    Shape {
        /// Which slice.
        what: &'static str,
        /// Length the net needs.
        expected: usize,
        /// Length given.
        got: usize,
    },
    /// A net's inputs or outputs are not the signals, in order, that its role needs.
    #[error(
        "{net} must map {expected_inputs:?} to {expected_outputs:?}, this one maps {inputs:?} to {outputs:?}"
    )]
    WrongSignals {
        /// The role the net was given (for example `Net_A`).
        net: String,
        /// Input names the role needs.
        expected_inputs: Vec<String>,
        /// Output names the role needs.
        expected_outputs: Vec<String>,
        /// Input names the net has.
        inputs: Vec<String>,
        /// Output names the net has.
        outputs: Vec<String>,
    },
    /// An input outside the net's confidence box, under [`OutsidePolicy::Error`].
    #[error("input {name} = {value} is outside the net's confidence box [{min}, {max}]")]
    OutsideBox {
        /// Input name, with unit.
        name: String,
        /// The value given.
        value: f64,
        /// Lower limit.
        min: f64,
        /// Upper limit.
        max: f64,
    },
    /// A model file's field that is not a convex hull (the field is named, the cause says why).
    #[error("{field}")]
    Hull {
        /// The field, `hull`.
        field: &'static str,
        /// What is wrong with its vertices.
        source: HullError,
    },
    /// A hull given to a net that does not have two inputs.
    #[error("hull: a hull is of a net with 2 inputs, this one has {inputs}")]
    HullInputs {
        /// The net's number of inputs.
        inputs: usize,
    },
    /// A hull vertex outside the net's confidence box: the hull and the box are of other data.
    #[error(
        "hull: vertex {vertex} has {name} = {value}, outside the confidence box [{min}, {max}]"
    )]
    HullOutsideBox {
        /// Index of the vertex.
        vertex: usize,
        /// The input, with unit.
        name: String,
        /// The vertex's coordinate.
        value: f64,
        /// Lower limit of the box.
        min: f64,
        /// Upper limit of the box.
        max: f64,
    },
    /// A model file could not be read or written.
    #[error("cannot read or write {path}")]
    Io {
        /// File.
        path: String,
        /// Cause.
        source: std::io::Error,
    },
    /// A model file is not valid JSON for a net.
    #[error("{path}: not a net model file")]
    Json {
        /// File.
        path: String,
        /// What the JSON reader said.
        source: serde_json::Error,
    },
    /// A model file of another format version.
    #[error("{path}: format_version {found} is not {expected}")]
    Version {
        /// File.
        path: String,
        /// The file's version.
        found: u32,
        /// The version this build reads.
        expected: u32,
    },
    /// A model file that describes an invalid net.
    #[error("{path}")]
    File {
        /// File.
        path: String,
        /// What is wrong with the net.
        source: Box<NetError>,
    },
}
