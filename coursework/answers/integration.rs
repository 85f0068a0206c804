//! Assignment 05's reference solution.

/// (1/N) Σ f(x_i) g(x_i) / p(x_i) (slide 31).
pub fn standard_mc(f: &dyn Fn(f64) -> f64, g: &dyn Fn(f64) -> f64, samples: &[(f64, f64)]) -> f64 {
    samples.iter().map(|&(x, p)| f(x) * g(x) / p).sum::<f64>() / samples.len() as f64
}

/// (Σ w g(x) / Σ w) · I(f) (slide 33).
pub fn metropolis(g: &dyn Fn(f64) -> f64, records: &[(f64, f64)], i_f: f64) -> f64 {
    let (sum, weight) = records
        .iter()
        .fold((0.0, 0.0), |(s, t), &(x, w)| (s + w * g(x), t + w));
    sum / weight * i_f
}
