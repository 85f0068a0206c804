//! Checks of assignment 03, the resampled start: over many independent
//! starts, E[w̄] = I(f) and E[w̄·h(x0)] = ∫ f h (what makes the chain's
//! estimate unbiased at every length, slide 37), x0 ∝ f for many candidates,
//! and the black run.

use metro::engine::run_parallel;
use metro::error::Result;
use metro::grade::{Check, Grading};
use metro::report::num;
use metro::rng::Rng;
use metro::stats::{Estimate, Histogram, chi_square, interval};
use metro::targets::{f1_gap, f1_gap_integral};

use crate::common::histogram_figure;

/// The signature of the solution.
pub type StartFn = fn(&dyn Fn(f64) -> f64, usize, &mut Rng) -> (f64, f64);

/// f1 with a zero gap around 0.5: mass in two lobes, and black candidates.
const H: f64 = 0.1;
fn f(x: f64) -> f64 {
    f1_gap(x, H)
}

/// ∫ f(x) x² dx over [0, 1], exactly: ∫ (x − ½)² x² over the two lobes.
fn truth_x2() -> f64 {
    // With d = x − ½: ∫ d²(d + ½)² dd over h ≤ |d| ≤ ½ = 2[d⁵/5 + d³/12] from h to ½.
    let g = |d: f64| d.powi(5) / 5.0 + d.powi(3) / 12.0;
    2.0 * (g(0.5) - g(H))
}

/// `runs` starts with `n` candidates: each run's (x0, w̄).
fn starts(start: StartFn, n: usize, runs: usize, seed: u64) -> Vec<(f64, f64)> {
    let per = 1000;
    run_parallel(runs.div_ceil(per), seed, |_, mut rng| {
        (0..per).map(|_| start(&f, n, &mut rng)).collect::<Vec<_>>()
    })
    .into_iter()
    .flatten()
    .take(runs)
    .collect()
}

fn show(e: &Estimate, truth: f64) -> String {
    format!("{} vs exact {}", e.show(), num(truth))
}

pub fn grade(start: StartFn, g: &Grading) -> Result<(Vec<Check>, Vec<String>)> {
    let i_f = f1_gap_integral(0.0, 1.0, H);
    let t2 = truth_x2();
    let runs = 200_000;
    let four = starts(start, 4, runs, g.seed);
    let w: Vec<f64> = four.iter().map(|r| r.1).collect();
    let wh: Vec<f64> = four.iter().map(|r| r.1 * r.0 * r.0).collect();
    let (ew, ewh) = (interval::mean(&w), interval::mean(&wh));
    // Decided to 2%: the intervals are about ±0.4% wide here.
    let close = |e: &Estimate, t: f64| e.lo <= t && t <= e.hi && (e.value / t - 1.0).abs() < 0.02;
    let weight_ok = close(&ew, i_f);
    let ratio = ew.value / i_f;
    let mut checks = vec![
        Check::new(
            "E[w̄] = I(f): the mean weight is an unbiased estimate of ∫ f (n = 4)",
            weight_ok,
            format!("mean of w̄ over {runs} starts {}", show(&ew, i_f)),
        )
        .diagnose(if (ratio - 4.0).abs() < 0.2 {
            "w̄ is Σ w_i: divide by n, w̄ = (1/n) Σ w_i (slide 37)".to_string()
        } else if (ew.value - 1.0).abs() < 0.05 {
            "a weight of 1: every contribution must be weighted by w̄ = (1/n) Σ w_i".to_string()
        } else if ratio > 1.02 {
            "w̄ is too large: weighted by the chosen candidate's w_J? Slide 37 weighs every run by the mean of all the w_i".to_string()
        } else {
            format!("w̄ should be (1/n) Σ f(y_i)/p(y_i), with p = 1; its mean is {} × I(f)", num(ratio))
        }),
    ];
    checks.push(
        Check::new(
            "E[w̄·h(x0)] = ∫ f h for h(x) = x²: the start is unbiased for the chain (n = 4)",
            close(&ewh, t2),
            format!("mean of w̄·x0² over {runs} starts {}", show(&ewh, t2)),
        )
        .diagnose(if weight_ok {
            "x0 must be picked in proportion to w_i (P(J = j) = w_j / Σ w_i), not uniformly among the candidates"
        } else {
            "follows from the weight: fix E[w̄] first"
        }),
    );
    let one = starts(start, 1, runs, g.seed ^ 1);
    let wh1 = interval::mean(&one.iter().map(|r| r.1 * r.0 * r.0).collect::<Vec<_>>());
    checks.push(
        Check::new(
            "with n = 1 it is slide 36's start x0 ~ p weighted by f(x0)/p(x0)",
            close(&wh1, t2),
            format!("mean of w̄·x0² {}", show(&wh1, t2)),
        )
        .diagnose("with one candidate, x0 = y_1 and w̄ = f(y_1)/p(y_1)"),
    );

    // Many candidates: x0 approaches f / I(f).
    let big = starts(start, 1000, 4000, g.seed ^ 2);
    let mut h = Histogram::new(0.0, 1.0, 20);
    for &(x, _) in &big {
        h.add(x, 1.0);
    }
    let edges = h.edges();
    let exact: Vec<f64> = edges
        .windows(2)
        .map(|e| f1_gap_integral(e[0], e[1], H) / i_f)
        .collect();
    let c = chi_square(&h.weights(), &exact);
    checks.push(
        Check::new(
            "x0 is drawn ∝ w_i: with 1000 candidates its histogram follows f / I(f)",
            c.p_value > 1e-3,
            format!("χ² of 4000 starts: {:.1} on {} dof, p = {:.3e}", c.statistic, c.dof, c.p_value),
        )
        .diagnose("pick J with probability w_j / Σ w_i: a uniform ξ·Σw compared with the running sum of the w_i"),
    );

    let mut rng = metro::rng::stream(g.seed, 3);
    let (x0, w0) = start(&|_| 0.0, 8, &mut rng);
    checks.push(
        Check::new(
            "a black run: where every w_i = 0 the weight is 0 (slide 36's \"black image\")",
            w0 == 0.0 && (0.0..=1.0).contains(&x0),
            format!("f = 0 everywhere, 8 candidates: x0 = {}, w̄ = {}", num(x0), num(w0)),
        )
        .diagnose("when Σ w_i = 0 return (y_1, 0.0): no candidate can be picked in proportion to its weight"),
    );
    let fig = histogram_figure(
        g,
        "start",
        "x0 of 4000 resampled starts with 1000 candidates each",
        &edges,
        &h.masses(),
        |x| f(x) / i_f,
        "f / I(f)",
    )?;
    Ok((checks, vec![fig]))
}

/// The common wrong answers.
pub mod wrong {
    use metro::rng::{Rng, uniform};

    fn candidates(f: &dyn Fn(f64) -> f64, n: usize, rng: &mut Rng) -> (Vec<f64>, Vec<f64>) {
        let y: Vec<f64> = (0..n).map(|_| uniform(rng)).collect();
        let w = y.iter().map(|&y| f(y)).collect();
        (y, w)
    }

    fn pick(w: &[f64], rng: &mut Rng) -> usize {
        let total: f64 = w.iter().sum();
        let mut u = uniform(rng) * total;
        w.iter()
            .position(|&wi| {
                u -= wi;
                u < 0.0
            })
            .unwrap_or(w.len() - 1)
    }

    /// Weighted by the chosen candidate's w_J.
    pub fn chosen_weight(f: &dyn Fn(f64) -> f64, n: usize, rng: &mut Rng) -> (f64, f64) {
        let (y, w) = candidates(f, n, rng);
        if w.iter().sum::<f64>() <= 0.0 {
            return (y[0], 0.0);
        }
        let j = pick(&w, rng);
        (y[j], w[j])
    }

    /// x0 picked uniformly among the candidates.
    pub fn uniform_pick(f: &dyn Fn(f64) -> f64, n: usize, rng: &mut Rng) -> (f64, f64) {
        let (y, w) = candidates(f, n, rng);
        let j = ((uniform(rng) * n as f64) as usize).min(n - 1);
        (y[j], w.iter().sum::<f64>() / n as f64)
    }

    /// The unweighted start: picked ∝ w_i, weight 1.
    pub fn unweighted(f: &dyn Fn(f64) -> f64, n: usize, rng: &mut Rng) -> (f64, f64) {
        let (y, w) = candidates(f, n, rng);
        if w.iter().sum::<f64>() <= 0.0 {
            return (y[0], 0.0);
        }
        let j = pick(&w, rng);
        (y[j], 1.0)
    }
}
