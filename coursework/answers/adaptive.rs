//! Assignment 06's reference solution.

/// θ ← max(floor, θ + (A − target)/i), A = accepted/i (slide 69).
pub fn adapt(theta: f64, accepted: u64, i: u64, target: f64, floor: f64) -> f64 {
    let a = accepted as f64 / i as f64;
    (theta + (a - target) / i as f64).max(floor)
}
