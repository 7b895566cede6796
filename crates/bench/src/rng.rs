//! The seeded random stream of a bench session or a training run: ChaCha8 (portable, the same on
//! every platform),
//! with the few draws the bench needs.

use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::{Rng, SeedableRng};

/// A seeded, portable random stream.
#[derive(Debug, Clone)]
pub struct SeededRng(ChaCha8Rng);

impl SeededRng {
    /// The stream of this seed.
    pub fn new(seed: u64) -> Self {
        SeededRng(ChaCha8Rng::seed_from_u64(seed))
    }

    /// The stream of this seed numbered `stream`: streams of one seed are independent, so two
    /// users of the same seed (a bench session and a run's sensors) do not draw the same numbers.
    /// Stream 0 is [`SeededRng::new`]'s.
    pub fn with_stream(seed: u64, stream: u64) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(stream);
        SeededRng(rng)
    }

    /// Uniform on [0, 1), from the top 53 bits.
    pub fn uniform(&mut self) -> f64 {
        (self.0.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform on [-bound, bound].
    pub fn symmetric(&mut self, bound: f64) -> f64 {
        bound * (2.0 * self.uniform() - 1.0)
    }

    /// Standard normal (Box-Muller; one draw per call keeps the stream's use easy to follow).
    pub fn normal(&mut self) -> f64 {
        let u1 = 1.0 - self.uniform(); // (0, 1]: the log is finite
        let u2 = self.uniform();
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normal_draws_have_unit_variance_and_the_stream_repeats() {
        let mut a = SeededRng::new(7);
        let n = 200_000;
        let xs: Vec<f64> = (0..n).map(|_| a.normal()).collect();
        let mean = xs.iter().sum::<f64>() / n as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
        // Standard errors: 1/sqrt(n) = 0.0022 for the mean, sqrt(2/n) = 0.0032 for the variance.
        assert!(mean.abs() < 0.01, "mean {mean}");
        assert!((var - 1.0).abs() < 0.015, "variance {var}");
        let mut b = SeededRng::new(7);
        assert!(
            xs.iter()
                .take(100)
                .all(|&x| x.to_bits() == b.normal().to_bits())
        );
        let mut zero = SeededRng::with_stream(7, 0);
        assert_eq!(zero.uniform(), SeededRng::new(7).uniform());
        let (mut one, mut again) = (SeededRng::with_stream(7, 1), SeededRng::with_stream(7, 1));
        let first = one.uniform();
        assert_ne!(first, SeededRng::new(7).uniform());
        assert_eq!(first, again.uniform());
    }
}
