//! Assignment 03's reference solution.

use metro::rng::{Generator, uniform};

/// n uniform candidates, x0 picked ∝ w_i, weight the mean of the w_i (slide 37).
pub fn resampled_start(f: &dyn Fn(f64) -> f64, n: usize, rng: &mut Generator) -> (f64, f64) {
    let y: Vec<f64> = (0..n).map(|_| uniform(rng)).collect();
    let w: Vec<f64> = y.iter().map(|&y| f(y)).collect();
    let total: f64 = w.iter().sum();
    if total <= 0.0 {
        return (y[0], 0.0);
    }
    let mut pick = uniform(rng) * total;
    let j = w
        .iter()
        .position(|&wi| {
            pick -= wi;
            pick < 0.0
        })
        .unwrap_or(n - 1);
    (y[j], total / n as f64)
}
