//! The network and its evaluation.

use serde::{Deserialize, Serialize};

use crate::{Hull, NetError};

/// Widest layer a net may have: evaluation works in stack buffers of this size.
pub const MAX_WIDTH: usize = 64;

/// A layer's transfer function.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Activation {
    /// MATLAB's `tansig`: `2 / (1 + exp(-2 n)) - 1` (the hyperbolic tangent).
    Tansig,
    /// MATLAB's `purelin`: the identity.
    Linear,
}

impl Activation {
    /// Applies the function.
    #[inline]
    pub fn apply(self, n: f64) -> f64 {
        match self {
            Activation::Tansig => 2.0 / (1.0 + (-2.0 * n).exp()) - 1.0,
            Activation::Linear => n,
        }
    }
}

/// One fully connected layer: `a = f(W x + b)`, with `W` stored row by row (`outputs` rows of
/// `inputs` values).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Layer {
    /// Width of the layer's input.
    pub inputs: usize,
    /// Number of neurons.
    pub outputs: usize,
    /// `outputs x inputs` weights, row-major.
    pub weights: Vec<f64>,
    /// One bias per neuron.
    pub biases: Vec<f64>,
    /// Transfer function.
    pub activation: Activation,
}

/// A named input or output with its unit and range. For inputs the range is the net's
/// confidence box (the span of its training data); for both it defines the `mapminmax` scaling.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Signal {
    /// Name with its unit suffix, e.g. `mass_g`.
    pub name: String,
    /// Unit, e.g. `g`.
    pub unit: String,
    /// Smallest value seen in training.
    pub min: f64,
    /// Largest value seen in training.
    pub max: f64,
}

impl Signal {
    /// A signal spanning `[min, max]`.
    pub fn new(name: &str, unit: &str, min: f64, max: f64) -> Self {
        Signal {
            name: name.to_string(),
            unit: unit.to_string(),
            min,
            max,
        }
    }
}

/// `mapminmax` to [-1, 1] over a signal's range.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scaling {
    offset: f64,
    gain: f64,
}

impl Scaling {
    /// The scaling that maps `[min, max]` onto `[-1, 1]`.
    pub fn of(signal: &Signal) -> Self {
        Scaling {
            offset: signal.min,
            gain: 2.0 / (signal.max - signal.min),
        }
    }
    /// Physical value to [-1, 1].
    #[inline]
    pub fn forward(&self, x: f64) -> f64 {
        (x - self.offset) * self.gain - 1.0
    }
    /// [-1, 1] back to the physical value.
    #[inline]
    pub fn reverse(&self, y: f64) -> f64 {
        (y + 1.0) / self.gain + self.offset
    }
}

/// A feed-forward network with its input and output scaling, and for a 2-input net optionally
/// the convex hull of its training inputs.
#[derive(Debug, Clone, PartialEq)]
pub struct Net {
    inputs: Vec<Signal>,
    outputs: Vec<Signal>,
    layers: Vec<Layer>,
    input_scaling: Vec<Scaling>,
    output_scaling: Vec<Scaling>,
    hull: Option<Hull>,
}

impl Net {
    /// Builds a net, checking that every shape fits and every number is finite.
    pub fn new(
        inputs: Vec<Signal>,
        outputs: Vec<Signal>,
        layers: Vec<Layer>,
    ) -> Result<Self, NetError> {
        let bad = |m: String| Err(NetError::Invalid(m));
        if layers.is_empty() {
            return bad("no layers".into());
        }
        for (kind, signals) in [("input", &inputs), ("output", &outputs)] {
            if signals.is_empty() {
                return bad(format!("no {kind}s"));
            }
            for s in signals.iter() {
                if !(s.min.is_finite() && s.max.is_finite() && s.max > s.min) {
                    return bad(format!(
                        "{kind} {}: range [{}, {}] is empty or not finite",
                        s.name, s.min, s.max
                    ));
                }
            }
        }
        let mut width = inputs.len();
        for (k, layer) in layers.iter().enumerate() {
            let n = k + 1;
            if layer.inputs != width {
                return bad(format!(
                    "layer {n} takes {} inputs but the previous stage gives {width}",
                    layer.inputs
                ));
            }
            if layer.outputs == 0 || layer.outputs > MAX_WIDTH {
                return bad(format!(
                    "layer {n} has {} neurons (1 to {MAX_WIDTH} allowed)",
                    layer.outputs
                ));
            }
            if layer.weights.len() != layer.inputs * layer.outputs {
                return bad(format!(
                    "layer {n} has {} weights, expected {} ({} neurons x {} inputs)",
                    layer.weights.len(),
                    layer.inputs * layer.outputs,
                    layer.outputs,
                    layer.inputs
                ));
            }
            if layer.biases.len() != layer.outputs {
                return bad(format!(
                    "layer {n} has {} biases, expected {}",
                    layer.biases.len(),
                    layer.outputs
                ));
            }
            if let Some(i) = layer.weights.iter().position(|w| !w.is_finite()) {
                return bad(format!("layer {n} weight {i} is not finite"));
            }
            if let Some(i) = layer.biases.iter().position(|b| !b.is_finite()) {
                return bad(format!("layer {n} bias {i} is not finite"));
            }
            width = layer.outputs;
        }
        if width != outputs.len() {
            return bad(format!(
                "the last layer gives {width} values for {} outputs",
                outputs.len()
            ));
        }
        if inputs.len() > MAX_WIDTH {
            return bad(format!("{} inputs (at most {MAX_WIDTH})", inputs.len()));
        }
        let input_scaling = inputs.iter().map(Scaling::of).collect();
        let output_scaling = outputs.iter().map(Scaling::of).collect();
        Ok(Net {
            inputs,
            outputs,
            layers,
            input_scaling,
            output_scaling,
            hull: None,
        })
    }

    /// The net with the hull of its training inputs. Refused: a net without exactly two
    /// inputs ([`NetError::HullInputs`]) and a vertex outside the confidence box
    /// ([`NetError::HullOutsideBox`]: the box and the hull are the same data's).
    pub fn with_hull(mut self, hull: Hull) -> Result<Self, NetError> {
        if self.inputs.len() != 2 {
            return Err(NetError::HullInputs {
                inputs: self.inputs.len(),
            });
        }
        for (vertex, p) in hull.vertices().iter().enumerate() {
            for (s, value) in self.inputs.iter().zip(p) {
                if !(s.min..=s.max).contains(value) {
                    return Err(NetError::HullOutsideBox {
                        vertex,
                        name: s.name.clone(),
                        value: *value,
                        min: s.min,
                        max: s.max,
                    });
                }
            }
        }
        self.hull = Some(hull);
        Ok(self)
    }

    /// The convex hull of the training inputs, for a 2-input net that has one.
    pub fn hull(&self) -> Option<&Hull> {
        self.hull.as_ref()
    }

    /// The inputs, in order.
    pub fn inputs(&self) -> &[Signal] {
        &self.inputs
    }
    /// The outputs, in order.
    pub fn outputs(&self) -> &[Signal] {
        &self.outputs
    }
    /// The layers, input side first.
    pub fn layers(&self) -> &[Layer] {
        &self.layers
    }
    /// Input scalings, in input order.
    pub fn input_scaling(&self) -> &[Scaling] {
        &self.input_scaling
    }
    /// Output scalings, in output order.
    pub fn output_scaling(&self) -> &[Scaling] {
        &self.output_scaling
    }

    /// Checks that the net maps exactly these inputs to these outputs (by name, in order), as
    /// the role `what` (for example `Net_A`) needs; otherwise [`NetError::WrongSignals`].
    pub fn expect_shape(
        &self,
        inputs: &[&str],
        outputs: &[&str],
        what: &str,
    ) -> Result<(), NetError> {
        let same = |have: &[Signal], want: &[&str]| {
            have.iter()
                .map(|s| s.name.as_str())
                .eq(want.iter().copied())
        };
        if same(&self.inputs, inputs) && same(&self.outputs, outputs) {
            return Ok(());
        }
        let names = |signals: &[Signal]| signals.iter().map(|s| s.name.clone()).collect();
        let owned = |want: &[&str]| want.iter().map(|s| s.to_string()).collect();
        Err(NetError::WrongSignals {
            net: what.to_string(),
            expected_inputs: owned(inputs),
            expected_outputs: owned(outputs),
            inputs: names(&self.inputs),
            outputs: names(&self.outputs),
        })
    }

    /// Number of weights and biases.
    pub fn parameter_count(&self) -> usize {
        self.layers
            .iter()
            .map(|l| l.weights.len() + l.biases.len())
            .sum()
    }

    /// Evaluates the net on physical inputs, writing physical outputs. Allocates nothing.
    pub fn eval_into(&self, input: &[f64], output: &mut [f64]) -> Result<(), NetError> {
        if input.len() != self.inputs.len() {
            return Err(NetError::Shape {
                what: "net input",
                expected: self.inputs.len(),
                got: input.len(),
            });
        }
        if output.len() != self.outputs.len() {
            return Err(NetError::Shape {
                what: "net output",
                expected: self.outputs.len(),
                got: output.len(),
            });
        }
        let mut a = [0.0; MAX_WIDTH];
        let mut z = [0.0; MAX_WIDTH];
        for (k, (x, s)) in input.iter().zip(&self.input_scaling).enumerate() {
            a[k] = s.forward(*x);
        }
        let mut width = input.len();
        for layer in &self.layers {
            for (j, (row, b)) in layer
                .weights
                .chunks_exact(layer.inputs)
                .zip(&layer.biases)
                .enumerate()
            {
                let n = row
                    .iter()
                    .zip(&a[..width])
                    .fold(*b, |acc, (w, x)| acc + w * x);
                z[j] = layer.activation.apply(n);
            }
            width = layer.outputs;
            a[..width].copy_from_slice(&z[..width]);
        }
        for (k, (y, s)) in output.iter_mut().zip(&self.output_scaling).enumerate() {
            *y = s.reverse(a[k]);
        }
        Ok(())
    }

    /// Evaluates a single-output net. Errors if the net has another number of outputs.
    pub fn eval1(&self, input: &[f64]) -> Result<f64, NetError> {
        let mut y = [0.0];
        self.eval_into(input, &mut y)?;
        Ok(y[0])
    }
}
