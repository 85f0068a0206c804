//! Assignment 03 — the resampled start that removes start-up bias
//! (slides 34–37). Fill in `resampled_start`, then grade:
//!
//! ```text
//! cargo run --release -- grade 03
//! ```
//!
//! The task, the slides and the hints are in README.md beside this file.

use metro::rng::{Generator, uniform};

/// Slide 37's start of a chain: draw `n` candidates y_i uniformly on [0, 1]
/// (so their density is p = 1), weigh each by w_i = f(y_i) / p(y_i), pick the
/// start x0 = y_J with probability P(J = j) = w_j / Σ_i w_i, and return
/// `(x0, w̄)` with w̄ = (1/n) Σ_i w_i: every contribution of the chain is
/// weighted by w̄. When every w_i is 0, return `(y_1, 0.0)`: a black run.
pub fn resampled_start(f: &dyn Fn(f64) -> f64, n: usize, rng: &mut Generator) -> (f64, f64) {
    let _ = (f, n, uniform(rng));
    todo!("fill in `resampled_start`")
}
