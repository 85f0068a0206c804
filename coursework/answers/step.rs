//! Assignment 01's reference solution.

/// One Metropolis step with expected-values recording (slides 13–20).
pub fn step(
    f: &dyn Fn(f64) -> f64,
    x: f64,
    y: f64,
    xi: f64,
    record: &mut dyn FnMut(f64, f64),
) -> f64 {
    let (fx, fy) = (f(x), f(y));
    let a = if fx > 0.0 { (fy / fx).min(1.0) } else { 1.0 };
    record(x, 1.0 - a);
    record(y, a);
    if xi < a { y } else { x }
}
