//! Adaptive quadrature for reference densities (stub until the expr branch lands).
#[derive(Debug, Clone, Copy)]
pub struct Tolerance {
    pub abs: f64,
    pub rel: f64,
    pub max_intervals: usize,
}
impl Default for Tolerance {
    fn default() -> Self {
        Tolerance {
            abs: 1e-14,
            rel: 1e-10,
            max_intervals: 100_000,
        }
    }
}
pub fn bin_masses<F: Fn(f64) -> f64>(f: F, edges: &[f64], _tol: Tolerance) -> Vec<f64> {
    edges
        .windows(2)
        .map(|w| {
            let n = 64;
            let h = (w[1] - w[0]) / n as f64;
            (0..n).map(|i| f(w[0] + (i as f64 + 0.5) * h) * h).sum()
        })
        .collect()
}
