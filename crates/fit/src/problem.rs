//! The least-squares problem `trainbr` solves: a tansig/linear net's flat parameter layout,
//! its forward pass on scaled data, the residuals and their Jacobian by backpropagation, and
//! the initial parameters of a restart.

use nalgebra::{DMatrix, DVector};
use softleg_bench::rng::SeededRng;
use softleg_nets::{Activation, Layer};

use crate::init::{nguyen_widrow, uniform};

/// The architecture, with the flat parameter layout: per layer, weights row-major then biases.
pub(crate) struct Shape {
    pub(crate) sizes: Vec<usize>, // inputs, hidden..., outputs
}

impl Shape {
    /// A net with these input, hidden-layer and output sizes.
    pub(crate) fn new(inputs: usize, hidden: &[usize], outputs: usize) -> Shape {
        let mut sizes = vec![inputs];
        sizes.extend(hidden);
        sizes.push(outputs);
        Shape { sizes }
    }
    /// Number of layers (hidden and output).
    pub(crate) fn layers(&self) -> usize {
        self.sizes.len() - 1
    }
    /// Number of weights and biases.
    pub(crate) fn parameters(&self) -> usize {
        self.sizes.windows(2).map(|w| w[1] * (w[0] + 1)).sum()
    }
    /// Layer `l`'s activation: tansig, except for the linear output layer.
    pub(crate) fn activation(&self, l: usize) -> Activation {
        if l + 1 == self.layers() {
            Activation::Linear
        } else {
            Activation::Tansig
        }
    }
    /// The layers of the net with the flat parameters `theta`.
    pub(crate) fn to_layers(&self, theta: &[f64]) -> Vec<Layer> {
        let mut at = 0;
        (0..self.layers())
            .map(|l| {
                let (i, o) = (self.sizes[l], self.sizes[l + 1]);
                let weights = theta[at..at + i * o].to_vec();
                let biases = theta[at + i * o..at + i * o + o].to_vec();
                at += i * o + o;
                Layer {
                    inputs: i,
                    outputs: o,
                    weights,
                    biases,
                    activation: self.activation(l),
                }
            })
            .collect()
    }
}

/// Scaled data and the work buffers of forward and backward passes.
pub(crate) struct Problem<'a> {
    pub(crate) shape: &'a Shape,
    pub(crate) x: Vec<f64>, // scaled, rows x n_in
    pub(crate) t: Vec<f64>, // scaled, rows x n_out
    pub(crate) rows: usize,
}

impl Problem<'_> {
    /// Number of error terms: samples times outputs.
    pub(crate) fn errors(&self) -> usize {
        self.rows * self.shape.sizes[self.shape.layers()]
    }

    /// Forward pass of one sample; `acts[l]` gets layer `l`'s input (acts[0] = x).
    fn forward(&self, theta: &[f64], row: usize, acts: &mut [Vec<f64>]) {
        let s = &self.shape.sizes;
        acts[0].copy_from_slice(&self.x[row * s[0]..(row + 1) * s[0]]);
        let mut at = 0;
        for l in 0..self.shape.layers() {
            let (i, o) = (s[l], s[l + 1]);
            let (w, b) = (&theta[at..at + i * o], &theta[at + i * o..at + i * o + o]);
            at += i * o + o;
            let act = self.shape.activation(l);
            let (before, after) = acts.split_at_mut(l + 1);
            let input = &before[l];
            for j in 0..o {
                let n = w[j * i..(j + 1) * i]
                    .iter()
                    .zip(input)
                    .fold(b[j], |acc, (w, x)| acc + w * x);
                after[0][j] = act.apply(n);
            }
        }
    }

    /// One activation buffer per layer input, and one for the output.
    fn buffers(&self) -> Vec<Vec<f64>> {
        self.shape.sizes.iter().map(|&n| vec![0.0; n]).collect()
    }

    /// Residuals y - t on scaled data.
    pub(crate) fn residuals(&self, theta: &[f64]) -> DVector<f64> {
        let no = self.shape.sizes[self.shape.layers()];
        let mut acts = self.buffers();
        let mut r = DVector::zeros(self.errors());
        for row in 0..self.rows {
            self.forward(theta, row, &mut acts);
            for k in 0..no {
                r[row * no + k] = acts[self.shape.layers()][k] - self.t[row * no + k];
            }
        }
        r
    }

    /// Residuals and their Jacobian d(y)/d(theta), by backpropagation per sample and output.
    pub(crate) fn jacobian(&self, theta: &[f64]) -> (DVector<f64>, DMatrix<f64>) {
        let s = &self.shape.sizes;
        let layers = self.shape.layers();
        let no = s[layers];
        let mut acts = self.buffers();
        let mut r = DVector::zeros(self.errors());
        let mut jac = DMatrix::zeros(self.errors(), self.shape.parameters());
        let mut offsets = Vec::with_capacity(layers);
        let mut at = 0;
        for l in 0..layers {
            offsets.push(at);
            at += s[l + 1] * (s[l] + 1);
        }
        let widest = *s.iter().max().unwrap_or(&1);
        let (mut delta, mut next) = (vec![0.0; widest], vec![0.0; widest]);
        for row in 0..self.rows {
            self.forward(theta, row, &mut acts);
            for k in 0..no {
                let e = row * no + k;
                r[e] = acts[layers][k] - self.t[e];
                delta[..no].iter_mut().for_each(|d| *d = 0.0);
                delta[k] = 1.0; // linear output layer
                for l in (0..layers).rev() {
                    let (i, o) = (s[l], s[l + 1]);
                    let base = offsets[l];
                    for j in 0..o {
                        for m in 0..i {
                            jac[(e, base + j * i + m)] = delta[j] * acts[l][m];
                        }
                        jac[(e, base + i * o + j)] = delta[j];
                    }
                    if l > 0 {
                        let w = &theta[base..base + i * o];
                        for m in 0..i {
                            let back: f64 = (0..o).map(|j| w[j * i + m] * delta[j]).sum();
                            let a = acts[l][m];
                            next[m] = back * (1.0 - a * a); // tansig' = 1 - a^2
                        }
                        delta[..i].copy_from_slice(&next[..i]);
                    }
                }
            }
        }
        (r, jac)
    }
}

/// The initial parameters of the restart with this seed: Nguyen-Widrow for the tansig layers,
/// uniform for the linear output layer.
pub(crate) fn initial_parameters(shape: &Shape, seed: u64) -> Vec<f64> {
    let mut rng = SeededRng::new(seed);
    let mut theta = Vec::with_capacity(shape.parameters());
    for l in 0..shape.layers() {
        let (i, o) = (shape.sizes[l], shape.sizes[l + 1]);
        let (w, b) = match shape.activation(l) {
            Activation::Tansig => nguyen_widrow(o, i, &mut rng),
            Activation::Linear => uniform(o, i, &mut rng),
        };
        theta.extend(w);
        theta.extend(b);
    }
    theta
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// A net with two hidden layers (33 parameters) and five samples of two inputs and two
    /// targets (10 error terms), all random.
    pub(crate) fn toy_problem() -> (Shape, Vec<f64>, Vec<f64>) {
        let shape = Shape {
            sizes: vec![2, 4, 3, 2],
        };
        let mut rng = SeededRng::new(3);
        let x: Vec<f64> = (0..10).map(|_| rng.symmetric(1.0)).collect();
        let t: Vec<f64> = (0..10).map(|_| rng.symmetric(1.0)).collect();
        (shape, x, t)
    }

    #[test]
    fn backpropagated_jacobian_matches_finite_differences() {
        let (shape, x, t) = toy_problem();
        let problem = Problem {
            shape: &shape,
            x,
            t,
            rows: 5,
        };
        let theta = initial_parameters(&shape, 11);
        let (_, jac) = problem.jacobian(&theta);
        let h = 1e-6;
        for p in 0..shape.parameters() {
            let (mut up, mut down) = (theta.clone(), theta.clone());
            up[p] += h;
            down[p] -= h;
            let fd = (problem.residuals(&up) - problem.residuals(&down)) / (2.0 * h);
            for e in 0..problem.errors() {
                assert!(
                    (fd[e] - jac[(e, p)]).abs() < 1e-8,
                    "param {p}, error {e}: {} vs {}",
                    fd[e],
                    jac[(e, p)]
                );
            }
        }
    }
}
