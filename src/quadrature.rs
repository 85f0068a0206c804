//! Adaptive quadrature for reference densities.
//!
//! Globally adaptive Gauss–Kronrod (G7–K15, the QUADPACK `QAG` scheme): the
//! interval with the largest error estimate is bisected until the summed
//! estimate meets the tolerance or the interval budget is spent. Bounded work,
//! never loops forever, and a NaN or infinite integrand stops it at once.
//!
//! # What it cannot do
//!
//! Quadrature only sees `f` at its nodes. A feature much narrower than the
//! node spacing (a width-1e-6 peak inside a piece of width 0.01 has about a
//! 1-in-600 chance of being hit by any of the 15 nodes) is invisible: both
//! rules agree on the wrong value, the error estimate is tiny, and the result
//! is confidently wrong. No amount of tolerance fixes that; only knowing where
//! to look does. [`integrate_with_hints`] and [`bin_masses_with_hints`] take
//! such points (e.g. the probe points of a target, and wherever it was seen
//! large) and grade the subdivision geometrically towards each of them, so a
//! peak of *any* width that lies within a few widths of a hint is found. A
//! peak far from every hint and narrower than the pieces around it may still
//! be missed.

use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// When to stop refining.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerance {
    /// Absolute error goal.
    pub abs: f64,
    /// Relative error goal, relative to |integral|.
    pub rel: f64,
    /// Budget of intervals (each costs 15 evaluations of f); reaching it ends
    /// the integration unconverged.
    pub max_intervals: usize,
}

impl Default for Tolerance {
    /// `abs: 0`, `rel: 1e-10`, `max_intervals: 100_000`.
    ///
    /// No absolute floor by default: targets are unnormalised and may be
    /// scaled by anything (`1e-300*(x-.5)^2`), so any fixed absolute goal
    /// would be meaningless for some of them. A zero integrand still
    /// converges at once (estimate 0), and the goal is never finer than the
    /// rounding error of the sum (see [`integrate`]).
    fn default() -> Self {
        Tolerance {
            abs: 0.0,
            rel: 1e-10,
            max_intervals: 100_000,
        }
    }
}

/// An integral and how far to trust it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Integral {
    pub value: f64,
    /// Estimated absolute error (QUADPACK's scaled |K15 - G7|, summed).
    pub error_estimate: f64,
    /// Intervals evaluated, including the initial pieces.
    pub intervals: usize,
    /// Whether the error estimate met the tolerance. False when the budget
    /// ran out, or when f or the bounds were NaN or infinite.
    pub converged: bool,
}

/// Integral of f over [a, b] by adaptive Gauss–Kronrod G7–K15.
///
/// Converged means `error_estimate <= max(tol.abs, tol.rel * |value|, floor)`
/// where `floor = 50 eps ∫|f|` is the rounding floor of the rule, below
/// which refinement cannot help. `a == b` gives 0; `a > b` gives minus the
/// integral over [b, a]. Bounds must be finite (otherwise NaN, unconverged).
/// If f returns NaN or ±inf anywhere it is evaluated, integration stops and
/// the value is NaN or ±inf, unconverged. See the module documentation for
/// what adaptive quadrature cannot see.
pub fn integrate<F: Fn(f64) -> f64>(f: F, a: f64, b: f64, tol: Tolerance) -> Integral {
    integrate_with_hints(f, a, b, &[], tol)
}

/// Like [`integrate`], but first splits [a, b] at the given points and grades
/// the pieces geometrically (ratio 8, down to rounding level) towards each
/// point in [a, b], so that features of any width at or near a point are
/// resolved. Points outside [a, b] and NaNs are ignored. Each point costs
/// about 40 initial pieces (600 evaluations), which count towards
/// `tol.max_intervals`.
pub fn integrate_with_hints<F: Fn(f64) -> f64>(
    f: F,
    a: f64,
    b: f64,
    points: &[f64],
    tol: Tolerance,
) -> Integral {
    integrate_split(&f, a, b, &[], points, tol)
}

/// Mass of f in each bin [edges[k], edges[k+1]] (unnormalised), integrated
/// bin by bin (each bin adaptively, starting from 4 equal pieces), so
/// discontinuities at arbitrary places converge. `edges.len() - 1` values
/// (none for fewer than two edges). Narrow features need hints: see
/// [`bin_masses_with_hints`].
pub fn bin_masses<F: Fn(f64) -> f64>(f: F, edges: &[f64], tol: Tolerance) -> Vec<f64> {
    bin_masses_with_hints(f, edges, &[], tol)
}

/// [`bin_masses`] with hint points, as in [`integrate_with_hints`]: each bin
/// is graded towards the hints that fall inside it (or on its edges).
pub fn bin_masses_with_hints<F: Fn(f64) -> f64>(
    f: F,
    edges: &[f64],
    points: &[f64],
    tol: Tolerance,
) -> Vec<f64> {
    edges
        .windows(2)
        .map(|w| {
            let (lo, hi) = (w[0], w[1]);
            let quarter = (hi - lo) / 4.0;
            let plain = [lo + quarter, lo + 2.0 * quarter, lo + 3.0 * quarter];
            integrate_split(&f, lo, hi, &plain, points, tol).value
        })
        .collect()
}

// ---------------------------------------------------------------- machinery

/// Ratio of successive piece sizes when grading towards a hint.
const GRADE: f64 = 8.0;
/// Most graded pieces on one side of one hint (8^24 ≈ 5e21).
const MAX_LEVELS: usize = 24;

/// Break points (sorted, distinct, from lo to hi) for [lo, hi] with the
/// plain points and graded refinement towards the hint points.
fn breakpoints(lo: f64, hi: f64, plain: &[f64], hints: &[f64]) -> Vec<f64> {
    // (point, is_hint)
    let mut pts: Vec<(f64, bool)> = Vec::with_capacity(plain.len() + hints.len() + 2);
    pts.push((lo, false));
    pts.push((hi, false));
    pts.extend(
        plain
            .iter()
            .filter(|&&p| lo < p && p < hi)
            .map(|&p| (p, false)),
    );
    pts.extend(
        hints
            .iter()
            .filter(|&&p| lo <= p && p <= hi)
            .map(|&p| (p, true)),
    );
    pts.sort_by(|x, y| x.0.total_cmp(&y.0).then(y.1.cmp(&x.1)));
    // Merge duplicates, a hint winning over a plain point.
    pts.dedup_by(|later, earlier| later.0 == earlier.0);

    let mut out = vec![lo];
    for w in pts.windows(2) {
        let ((u, u_hint), (v, v_hint)) = (w[0], w[1]);
        let half = 0.5 * (v - u);
        if u_hint {
            // u + half/8^k for k = K..1, ascending.
            let mut ds = Vec::new();
            let mut d = half;
            for _ in 0..MAX_LEVELS {
                d /= GRADE;
                if u + d == u || d < f64::MIN_POSITIVE {
                    break;
                }
                ds.push(d);
            }
            out.extend(ds.iter().rev().map(|&d| u + d));
        }
        if u_hint || v_hint {
            out.push(u + half);
        }
        if v_hint {
            let mut d = half;
            for _ in 0..MAX_LEVELS {
                d /= GRADE;
                if v - d == v || d < f64::MIN_POSITIVE {
                    break;
                }
                out.push(v - d);
            }
        }
        out.push(v);
    }
    // Rounding can in principle produce equal neighbours; keep them strictly increasing.
    out.dedup_by(|later, earlier| *later <= *earlier);
    out
}

/// One interval with its K15 result.
#[derive(Debug, Clone, Copy)]
struct Piece {
    a: f64,
    b: f64,
    value: f64,
    error: f64,
    /// Rounding floor of this piece's rule.
    floor: f64,
}

impl PartialEq for Piece {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}
impl Eq for Piece {}
impl PartialOrd for Piece {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Piece {
    /// By error estimate, so that a max-heap pops the worst piece.
    fn cmp(&self, other: &Self) -> Ordering {
        self.error.total_cmp(&other.error)
    }
}

// Gauss–Kronrod 7–15 nodes and weights (QUADPACK dqk15).
const XGK: [f64; 8] = [
    0.991_455_371_120_812_6,
    0.949_107_912_342_758_5,
    0.864_864_423_359_769_1,
    0.741_531_185_599_394_4,
    0.586_087_235_467_691_1,
    0.405_845_151_377_397_2,
    0.207_784_955_007_898_5,
    0.0,
];
const WGK: [f64; 8] = [
    0.022_935_322_010_529_22,
    0.063_092_092_629_978_55,
    0.104_790_010_322_250_2,
    0.140_653_259_715_525_9,
    0.169_004_726_639_267_9,
    0.190_350_578_064_785_4,
    0.204_432_940_075_298_9,
    0.209_482_141_084_727_8,
];
/// Gauss weights for the nodes XGK[1], XGK[3], XGK[5], XGK[7].
const WG: [f64; 4] = [
    0.129_484_966_168_869_7,
    0.279_705_391_489_276_7,
    0.381_830_050_505_118_9,
    0.417_959_183_673_469_4,
];

/// K15 on [a, b] with QUADPACK's error estimate.
fn gk15<F: Fn(f64) -> f64>(f: &F, a: f64, b: f64) -> Piece {
    let center = 0.5 * (a + b);
    let half = 0.5 * (b - a);
    let fc = f(center);
    let mut resk = fc * WGK[7];
    let mut resg = fc * WG[3];
    let mut resabs = resk.abs();
    let mut fv1 = [0.0; 7];
    let mut fv2 = [0.0; 7];
    for j in 0..7 {
        let dx = half * XGK[j];
        let (f1, f2) = (f(center - dx), f(center + dx));
        fv1[j] = f1;
        fv2[j] = f2;
        resk += WGK[j] * (f1 + f2);
        resabs += WGK[j] * (f1.abs() + f2.abs());
        if j % 2 == 1 {
            resg += WG[j / 2] * (f1 + f2);
        }
    }
    let mean = 0.5 * resk;
    let mut resasc = WGK[7] * (fc - mean).abs();
    for j in 0..7 {
        resasc += WGK[j] * ((fv1[j] - mean).abs() + (fv2[j] - mean).abs());
    }
    let value = resk * half;
    let (resabs, resasc) = (resabs * half.abs(), resasc * half.abs());
    let mut error = ((resk - resg) * half).abs();
    if resasc != 0.0 && error != 0.0 {
        error = resasc * (200.0 * error / resasc).powf(1.5).min(1.0);
    }
    let floor = 50.0 * f64::EPSILON * resabs;
    if resabs > f64::MIN_POSITIVE / (50.0 * f64::EPSILON) {
        error = error.max(floor);
    }
    Piece {
        a,
        b,
        value,
        error,
        floor,
    }
}

/// Neumaier-compensated sum (the plain sum if that is not finite, as the
/// compensation of an infinite sum is NaN).
fn sum(xs: impl Iterator<Item = f64>) -> f64 {
    let (mut s, mut c) = (0.0f64, 0.0f64);
    for x in xs {
        let t = s + x;
        c += if s.abs() >= x.abs() {
            (s - t) + x
        } else {
            (x - t) + s
        };
        s = t;
    }
    if s.is_finite() { s + c } else { s }
}

fn integrate_split<F: Fn(f64) -> f64>(
    f: &F,
    a: f64,
    b: f64,
    plain: &[f64],
    hints: &[f64],
    tol: Tolerance,
) -> Integral {
    if a == b {
        return Integral {
            value: 0.0,
            error_estimate: 0.0,
            intervals: 0,
            converged: true,
        };
    }
    if !(a.is_finite() && b.is_finite()) {
        return Integral {
            value: f64::NAN,
            error_estimate: f64::INFINITY,
            intervals: 0,
            converged: false,
        };
    }
    if a > b {
        let r = integrate_split(f, b, a, plain, hints, tol);
        return Integral {
            value: -r.value,
            ..r
        };
    }
    let goal = |value: f64, floor: f64| tol.abs.max(tol.rel * value.abs()).max(floor);

    let breaks = breakpoints(a, b, plain, hints);
    let mut heap: BinaryHeap<Piece> = BinaryHeap::with_capacity(breaks.len() * 2);
    // Pieces too small to split, or at their rounding floor: final.
    let mut done: Vec<Piece> = Vec::new();
    let mut intervals = 0usize;
    let (mut value, mut error, mut floor) = (0.0, 0.0, 0.0);

    let finish = |heap: &BinaryHeap<Piece>, done: &[Piece], intervals: usize, converged: bool| {
        let all = || heap.iter().chain(done.iter());
        Integral {
            value: sum(all().map(|p| p.value)),
            error_estimate: sum(all().map(|p| p.error)),
            intervals,
            converged,
        }
    };
    let bad = |p: &Piece| !(p.value.is_finite() && p.error.is_finite());

    for w in breaks.windows(2) {
        let p = gk15(f, w[0], w[1]);
        intervals += 1;
        if bad(&p) {
            heap.push(p);
            return finish(&heap, &done, intervals, false);
        }
        value += p.value;
        error += p.error;
        floor += p.floor;
        heap.push(p);
    }

    let mut since_resum = 0;
    loop {
        if error <= goal(value, floor) {
            // Confirm without drift.
            let all = || heap.iter().chain(done.iter());
            value = sum(all().map(|p| p.value));
            error = sum(all().map(|p| p.error));
            floor = sum(all().map(|p| p.floor));
            if error <= goal(value, floor) {
                return finish(&heap, &done, intervals, true);
            }
        }
        if intervals >= tol.max_intervals {
            return finish(&heap, &done, intervals, false);
        }
        let Some(worst) = heap.pop() else {
            // Every piece is final: nothing more can be done.
            let r = finish(&heap, &done, intervals, false);
            let floor = sum(done.iter().map(|p| p.floor));
            let converged = r.error_estimate <= goal(r.value, floor);
            return Integral { converged, ..r };
        };
        let mid = 0.5 * (worst.a + worst.b);
        if !(worst.a < mid && mid < worst.b) || worst.error <= worst.floor {
            done.push(worst);
            continue;
        }
        let (l, r) = (gk15(f, worst.a, mid), gk15(f, mid, worst.b));
        intervals += 2;
        if bad(&l) || bad(&r) {
            heap.push(l);
            heap.push(r);
            return finish(&heap, &done, intervals, false);
        }
        value += l.value + r.value - worst.value;
        error += l.error + r.error - worst.error;
        floor += l.floor + r.floor - worst.floor;
        heap.push(l);
        heap.push(r);
        since_resum += 1;
        if since_resum == 1024 {
            since_resum = 0;
            let all = || heap.iter().chain(done.iter());
            value = sum(all().map(|p| p.value));
            error = sum(all().map(|p| p.error));
            floor = sum(all().map(|p| p.floor));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn tol() -> Tolerance {
        Tolerance::default()
    }

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs()
    }

    #[test]
    fn polynomials_are_exact() {
        for n in 0..=20 {
            let r = integrate(|x| x.powi(n), 0.0, 2.0, tol());
            let want = 2f64.powi(n + 1) / (n + 1) as f64;
            assert!(rel(r.value, want) < 1e-14, "x^{n}: {r:?} vs {want}");
            assert!(r.converged);
        }
        let r = integrate(|x| 3.0 * x * x - 2.0 * x + 1.0, -1.0, 3.0, tol());
        assert!((r.value - 24.0).abs() < 1e-13, "{r:?}");
        assert_eq!(r.intervals, 1);
        let r = integrate(|x| (x - 0.5) * (x - 0.5), 0.0, 1.0, tol());
        assert!((r.value - 1.0 / 12.0).abs() < 1e-16, "{r:?}");
    }

    #[test]
    fn smooth_functions() {
        let r = integrate(f64::exp, 0.0, 1.0, tol());
        assert!(rel(r.value, std::f64::consts::E - 1.0) < 1e-14, "{r:?}");
        let r = integrate(f64::sin, 0.0, PI, tol());
        assert!(rel(r.value, 2.0) < 1e-14);
        let r = integrate(|x| 1.0 / (1.0 + 25.0 * x * x), -1.0, 1.0, tol());
        assert!(
            rel(r.value, 0.4 * 5f64.atan()) < 1e-12 && r.converged,
            "{r:?}"
        );
        // Integrable singularity.
        let r = integrate(|x| 1.0 / x.sqrt(), 0.0, 1.0, tol());
        assert!(rel(r.value, 2.0) < 1e-9 && r.converged, "{r:?}");
        // Reversed bounds and empty intervals.
        let r = integrate(f64::exp, 1.0, 0.0, tol());
        assert!(rel(r.value, 1.0 - std::f64::consts::E) < 1e-14);
        let r = integrate(f64::exp, 0.5, 0.5, tol());
        assert_eq!((r.value, r.intervals, r.converged), (0.0, 0, true));
        // A scaled-down target is integrated as accurately as the original.
        let r = integrate(
            |x| 1e-300 * if x < 0.5f64.sqrt() { 1.0 } else { 3.0 },
            0.0,
            1.0,
            tol(),
        );
        let want = 1e-300 * (3.0 - 2.0 * 0.5f64.sqrt());
        assert!(rel(r.value, want) < 1e-9 && r.converged, "{r:?}");
        // Zero everywhere.
        let r = integrate(|_| 0.0, 0.0, 1.0, tol());
        assert_eq!((r.value, r.converged), (0.0, true));
    }

    #[test]
    fn step_at_irrational_point() {
        let s = 1.0 / 2f64.sqrt();
        let r = integrate(|x| if x < s { 1.0 } else { 0.25 }, 0.0, 1.0, tol());
        let want = s + 0.25 * (1.0 - s);
        assert!(r.converged, "{r:?}");
        assert!(rel(r.value, want) < 1e-10, "{r:?} vs {want}");
        assert!(r.intervals < 500, "{r:?}");
    }

    #[test]
    fn nan_and_inf_stop() {
        let r = integrate(|x| if x > 0.3 { f64::NAN } else { 1.0 }, 0.0, 1.0, tol());
        assert!(r.value.is_nan() && !r.converged, "{r:?}");
        let r = integrate(
            |x| if x > 0.3 { f64::INFINITY } else { 1.0 },
            0.0,
            1.0,
            tol(),
        );
        assert!(r.value == f64::INFINITY && !r.converged, "{r:?}");
        // NaN only at a point that the first rule misses: found while refining, or not at all.
        let r = integrate(
            |x| {
                if (x - 0.123).abs() < 1e-9 {
                    f64::NAN
                } else {
                    x
                }
            },
            0.0,
            1.0,
            tol(),
        );
        assert!(r.value.is_nan() || (r.value - 0.5).abs() < 1e-12);
        let r = integrate(|x| x, 0.0, f64::INFINITY, tol());
        assert!(r.value.is_nan() && !r.converged);
        let r = integrate(|x| x, f64::NAN, 1.0, tol());
        assert!(r.value.is_nan() && !r.converged);
    }

    #[test]
    fn budget_is_respected() {
        // Wildly oscillating: cannot converge, must stop at the budget.
        let t = Tolerance {
            max_intervals: 2_000,
            ..tol()
        };
        let r = integrate(|x| (1.0 / x).sin(), 1e-9, 1.0, t);
        assert!(!r.converged && r.intervals <= t.max_intervals + 2, "{r:?}");
        assert!(r.value.is_finite());
    }

    #[test]
    fn bin_masses_of_parabola() {
        let edges: Vec<f64> = (0..=100).map(|k| k as f64 / 100.0).collect();
        let m = bin_masses(|x| 12.0 * (x - 0.5) * (x - 0.5), &edges, tol());
        assert_eq!(m.len(), 100);
        let total: f64 = m.iter().sum();
        assert!((total - 1.0).abs() < 1e-12, "{total}");
        for (k, &v) in m.iter().enumerate() {
            let (a, b) = (edges[k], edges[k + 1]);
            let want = ((b - 0.5).powi(3) - (a - 0.5).powi(3)) * 4.0;
            assert!((v - want).abs() < 1e-12, "bin {k}: {v} vs {want}");
        }
        assert!(bin_masses(|x| x, &[0.5], tol()).is_empty());
    }

    #[test]
    fn bin_masses_with_discontinuities() {
        // A zero region with edges at irrational places, off the bin edges.
        let (lo, hi) = (0.1 * PI, 0.2 * PI);
        let f = |x: f64| if x > lo && x < hi { 0.0 } else { 1.0 };
        let edges: Vec<f64> = (0..=64).map(|k| k as f64 / 64.0).collect();
        let m = bin_masses(f, &edges, tol());
        for (k, &v) in m.iter().enumerate() {
            let (a, b) = (edges[k], edges[k + 1]);
            let zero = (b.min(hi) - a.max(lo)).max(0.0);
            assert!((v - (b - a - zero)).abs() < 1e-12, "bin {k}: {v}");
        }
    }

    fn gaussian(mu: f64, sigma: f64) -> impl Fn(f64) -> f64 {
        move |x| (-((x - mu) / sigma).powi(2) / 2.0).exp()
    }

    #[test]
    fn narrow_peak_needs_and_uses_hints() {
        let sigma = 1e-6;
        let want = sigma * (2.0 * PI).sqrt();
        let f = gaussian(0.3, sigma);
        // Without a hint the peak is invisible (documented limitation).
        let blind = integrate(&f, 0.0, 1.0, tol());
        assert!(blind.value < 1e-3 * want, "{blind:?}");
        // With the hint at the peak.
        let r = integrate_with_hints(&f, 0.0, 1.0, &[0.3], tol());
        assert!(r.converged && rel(r.value, want) < 1e-6, "{r:?}");
        // A hint a few widths off still finds it, as do hints among many others.
        let r = integrate_with_hints(&f, 0.0, 1.0, &[0.3 + 3e-6], tol());
        assert!(rel(r.value, want) < 1e-6, "{r:?}");
        let probes: Vec<f64> = (0..64)
            .map(|k| (k as f64 + 0.5) / 64.0)
            .chain([0.3])
            .collect();
        let r = integrate_with_hints(&f, 0.0, 1.0, &probes, tol());
        assert!(rel(r.value, want) < 1e-6, "{r:?}");
        // Per-bin, with hints.
        let edges: Vec<f64> = (0..=100).map(|k| k as f64 / 100.0).collect();
        let m = bin_masses_with_hints(&f, &edges, &[0.3], tol());
        let total: f64 = m.iter().sum();
        assert!(rel(total, want) < 1e-6, "{total} vs {want}");
        // 0.3 is (in floating point) in bin 29 or 30, split between them or not.
        assert!(rel(m[29] + m[30], want) < 1e-6);
    }

    #[test]
    fn peak_next_to_an_endpoint() {
        let (mu, sigma) = (1e-12, 1e-6);
        let f = gaussian(mu, sigma);
        // ∫_0^∞ = sigma sqrt(2pi) (1 + erf(mu / (sigma sqrt 2))) / 2; erf(z) ≈ 2z/sqrt(pi) here.
        let z = mu / (sigma * 2f64.sqrt());
        let want = sigma * (2.0 * PI).sqrt() * (1.0 + 2.0 * z / PI.sqrt()) / 2.0;
        let r = integrate_with_hints(&f, 0.0, 1.0, &[mu], tol());
        assert!(r.converged && rel(r.value, want) < 1e-9, "{r:?} vs {want}");
        let r = integrate_with_hints(&f, 0.0, 1.0, &[0.0], tol());
        assert!(r.converged && rel(r.value, want) < 1e-9, "{r:?} vs {want}");
    }

    #[test]
    fn breakpoints_are_increasing_and_graded() {
        let b = breakpoints(
            0.0,
            1.0,
            &[0.25, 0.5, 0.75],
            &[0.3, 0.3, 0.5, 1.0, 2.0, f64::NAN],
        );
        assert_eq!((b[0], *b.last().unwrap()), (0.0, 1.0));
        assert!(b.windows(2).all(|w| w[0] < w[1]), "{b:?}");
        let near = b.iter().filter(|&&p| (p - 0.3).abs() < 1e-12).count();
        assert!(near >= 4, "{b:?}");
        assert!(b.contains(&0.3) && b.contains(&0.25));
        assert_eq!(breakpoints(0.0, 1.0, &[], &[]), vec![0.0, 1.0]);
    }
}
