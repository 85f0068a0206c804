//! Assignment 05 — integration with standard Monte Carlo and with the
//! Metropolis estimator (slides 31–33). Fill in both functions, then grade:
//!
//! ```text
//! cargo run --release -- grade 05
//! ```
//!
//! The task, the slides and the hints are in README.md beside this file.

/// Slide 31: the standard Monte Carlo estimate of ∫ f·g from samples x_i
/// drawn with density p, given as pairs `(x_i, p(x_i))`:
/// (1/N) Σ f(x_i)·g(x_i) / p(x_i).
pub fn standard_mc(f: &dyn Fn(f64) -> f64, g: &dyn Fn(f64) -> f64, samples: &[(f64, f64)]) -> f64 {
    let _ = (f, g, samples);
    todo!("fill in `standard_mc`")
}

/// Slide 33: the Metropolis estimate of ∫ f·g from a chain that samples
/// x ∝ f, given as its expected-values records `(x, w)` (slide 15: two per
/// step, x with 1 − a and x′ with a), and I(f) = ∫ f:
/// (Σ w·g(x) / Σ w) · I(f).
pub fn metropolis(g: &dyn Fn(f64) -> f64, records: &[(f64, f64)], i_f: f64) -> f64 {
    let _ = (g, records, i_f);
    todo!("fill in `metropolis`")
}
