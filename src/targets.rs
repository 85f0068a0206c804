//! Built-in 1D targets of the lecture.

/// f1(x) = (x − 0.5)² on [0, 1], 0 elsewhere (slide 23).
#[inline(always)]
pub fn f1(x: f64) -> f64 {
    let d = x - 0.5;
    if d.abs() <= 0.5 { d * d } else { 0.0 }
}

/// The normalised density of f1: 12 (x − 0.5)².
pub fn f1_pdf(x: f64) -> f64 {
    12.0 * f1(x)
}

/// Probability of [a, b] under f1's pdf: 4((b − .5)³ − (a − .5)³), clipped to [0, 1].
pub fn f1_mass(a: f64, b: f64) -> f64 {
    let c = |x: f64| 4.0 * (x.clamp(0.0, 1.0) - 0.5).powi(3);
    c(b) - c(a)
}
