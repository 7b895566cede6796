//! Nguyen-Widrow initialisation (as MATLAB's `initnw`), for inputs already scaled to [-1, 1].

use softleg_bench::rng::SeededRng;

/// Weights and biases of a `tansig` layer of `neurons` x `inputs`: each neuron's weight vector
/// points in a random direction with length `0.7 neurons^(1/inputs)`, and the biases spread the
/// neurons' active regions evenly over [-1, 1].
pub(crate) fn nguyen_widrow(
    neurons: usize,
    inputs: usize,
    rng: &mut SeededRng,
) -> (Vec<f64>, Vec<f64>) {
    let magnitude = 0.7 * (neurons as f64).powf(1.0 / inputs as f64);
    let mut weights = Vec::with_capacity(neurons * inputs);
    let mut biases = Vec::with_capacity(neurons);
    for j in 0..neurons {
        let mut row: Vec<f64> = (0..inputs).map(|_| rng.symmetric(1.0)).collect();
        let norm = row.iter().map(|w| w * w).sum::<f64>().sqrt().max(1e-12);
        row.iter_mut().for_each(|w| *w *= magnitude / norm);
        let spread = if neurons == 1 {
            0.0
        } else {
            -1.0 + 2.0 * j as f64 / (neurons - 1) as f64
        };
        biases.push(magnitude * spread * row[0].signum());
        weights.extend(row);
    }
    (weights, biases)
}

/// Weights and biases of the linear output layer: uniform in [-0.5, 0.5].
pub(crate) fn uniform(neurons: usize, inputs: usize, rng: &mut SeededRng) -> (Vec<f64>, Vec<f64>) {
    let weights = (0..neurons * inputs).map(|_| rng.symmetric(0.5)).collect();
    let biases = (0..neurons).map(|_| rng.symmetric(0.5)).collect();
    (weights, biases)
}
