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

/// f1 with a zero gap: (x − 0.5)² on [0, 1] except |x − 0.5| < h, where it is 0.
/// A walk whose reach is below 2h can never cross the gap (slides 29–30).
#[inline(always)]
pub fn f1_gap(x: f64, h: f64) -> f64 {
    let d = x - 0.5;
    if d.abs() <= 0.5 && d.abs() >= h {
        d * d
    } else {
        0.0
    }
}

/// [`f1_gap`] as a [`Target`](crate::engine::Target) of a number.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct F1Gap {
    pub h: f64,
}

impl crate::engine::Target<f64> for F1Gap {
    #[inline(always)]
    fn f(&self, x: &f64) -> f64 {
        f1_gap(*x, self.h)
    }
}

/// ∫ₐᵇ f1_gap(x, h) dx, exactly (h in [0, 0.5]).
pub fn f1_gap_integral(a: f64, b: f64, h: f64) -> f64 {
    // G(t) = ∫ from −0.5 to t of d² over h <= |d| <= 0.5, with d = x − 0.5.
    let cube = |t: f64| t * t * t / 3.0;
    let g = |x: f64| {
        let t = (x - 0.5).clamp(-0.5, 0.5);
        let left = cube(t.min(-h)) - cube(-0.5);
        let right = if t > h { cube(t) - cube(h) } else { 0.0 };
        left + right
    };
    g(b) - g(a)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gap_integral_matches_quadrature_and_f1() {
        for h in [0.0, 0.05, 0.1, 0.3] {
            let total = f1_gap_integral(0.0, 1.0, h);
            assert!((total - (1.0 / 12.0 - 2.0 * h * h * h / 3.0)).abs() < 1e-15);
            for (a, b) in [(0.0, 0.3), (0.2, 0.55), (0.45, 0.52), (0.6, 1.0)] {
                let q = crate::quadrature::integrate_with_hints(
                    |x| f1_gap(x, h),
                    a,
                    b,
                    &[0.5 - h, 0.5 + h],
                    Default::default(),
                );
                assert!(
                    (q.value - f1_gap_integral(a, b, h)).abs() < 1e-12,
                    "h {h} [{a}, {b}]"
                );
            }
        }
        assert_eq!(f1_gap(0.55, 0.1), 0.0);
        assert!((f1_gap(0.1, 0.1) - f1(0.1)).abs() < 1e-15);
        assert!((f1_gap_integral(0.0, 1.0, 0.0) * 12.0 - 1.0).abs() < 1e-15);
        assert!((f1_gap_integral(0.0, 0.3, 0.0) - f1_mass(0.0, 0.3) / 12.0).abs() < 1e-15);
    }
}
