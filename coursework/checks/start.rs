//! Checks of assignment 03, the resampled start: its weight where every w_i
//! is known, and over many independent starts E[w̄] = I(f) and
//! E[w̄·h(x0)] = ∫ f h (what makes the chain's estimate unbiased at every
//! length, slide 37), x0 ∝ f for many candidates, and the black run.
//!
//! Mistake classes, each caught by a wrong answer in `wrong` (tests/coursework.rs):
//! - **the normalisation of w̄** (a constant f, where every w_i is known):
//!   Σ w_i (`sum_of_weights`), dividing by n − 1 (`n_minus_one`), a weight
//!   of 1 (`unweighted`).
//! - **the weight of one candidate** (E[w̄] with a varying f): the chosen
//!   candidate's w_J (`chosen_weight`).
//! - **the pick** (E[w̄·x0²], and χ² of x0 with 1000 candidates): uniform
//!   (`uniform_pick`), the largest w_i (`largest_weight`), one off from the
//!   candidate the running sum passes (`off_by_one`).
//! - **the black run**: NaN or a weight where every w_i = 0 (`black_nan`).
//!
//! Any valid use of the generator passes: a weighted reservoir that draws
//! one uniform per candidate (`reservoir`, accepted).

use metro::engine::run_parallel;
use metro::error::Result;
use metro::grade::{Check, Grading};
use metro::report::num;
use metro::rng::Generator;
use metro::stats::{Histogram, chi_square, l1_error};
use metro::targets::{f1_gap, f1_gap_integral};

use crate::common::{MeanSe, P_MIN, Z, histogram_figure, non_finite};

/// The signature of the solution.
pub type StartFn = fn(&dyn Fn(f64) -> f64, usize, &mut Generator) -> (f64, f64);

/// f1 with a zero gap around 0.5: mass in two lobes, and black candidates.
const H: f64 = 0.1;
fn f(x: f64) -> f64 {
    f1_gap(x, H)
}
/// The constant target of the normalisation probe.
const C: f64 = 3.0;

/// ∫ f(x) x² dx over [0, 1], exactly: ∫ (x − ½)² x² over the two lobes.
fn truth_x2() -> f64 {
    // With d = x − ½: ∫ d²(d + ½)² dd over h ≤ |d| ≤ ½ = 2[d⁵/5 + d³/12] from h to ½.
    let g = |d: f64| d.powi(5) / 5.0 + d.powi(3) / 12.0;
    2.0 * (g(0.5) - g(H))
}

/// `runs` starts with `n` candidates: each run's (x0, w̄).
fn starts(start: StartFn, f: fn(f64) -> f64, n: usize, runs: usize, seed: u64) -> Vec<(f64, f64)> {
    let per = 1000;
    run_parallel(runs.div_ceil(per), seed, |_, mut rng| {
        (0..per).map(|_| start(&f, n, &mut rng)).collect::<Vec<_>>()
    })
    .into_iter()
    .flatten()
    .take(runs)
    .collect()
}

fn constant(_: f64) -> f64 {
    C
}

/// With f = 3 every w_i = 3, so w̄ = 3 exactly, whatever was picked.
fn normalisation(start: StartFn, seed: u64) -> (Check, bool) {
    let name = "w̄ = (1/n) Σ w_i: with f = 3 everywhere, w̄ = 3 for n = 1 and n = 4";
    for n in [4, 1] {
        for (x0, w) in starts(start, constant, n, 100, seed ^ 7) {
            let at = format!("f = 3, n = {n}");
            if !w.is_finite() || !x0.is_finite() {
                let v = if w.is_finite() { x0 } else { w };
                return (non_finite(name, "resampled_start", v, &at), false);
            }
            if (w / C - 1.0).abs() < 1e-12 && (0.0..=1.0).contains(&x0) {
                continue;
            }
            let r = w / C;
            let nf = n as f64;
            let diagnosis = if !(0.0..=1.0).contains(&x0) {
                format!(
                    "x0 = {} is not a candidate: the candidates are uniform on [0, 1]",
                    num(x0)
                )
            } else if n > 1 && (r - nf).abs() < 1e-9 {
                "w̄ is Σ w_i: divide by n, w̄ = (1/n) Σ w_i (slide 37)".into()
            } else if n > 1 && (r - nf / (nf - 1.0)).abs() < 1e-9 {
                "w̄ divides by n − 1: the mean of the n weights is (1/n) Σ w_i".into()
            } else if (w - 1.0).abs() < 1e-12 {
                "a weight of 1: every contribution must be weighted by w̄ = (1/n) Σ w_i".into()
            } else {
                format!(
                    "w̄ = {} × (1/n) Σ w_i: the check cannot tell which mistake this is",
                    num(r)
                )
            };
            return (
                Check::new(
                    name,
                    false,
                    format!("f = 3, n = {n}: x0 = {}, w̄ = {}", num(x0), num(w)),
                )
                .diagnose(diagnosis),
                false,
            );
        }
    }
    (Check::new(name, true, "w̄ = 3 in 200 starts"), true)
}

/// Where every w_i = 0 the weight is 0 and x0 a candidate.
fn black_run(start: StartFn, seed: u64) -> Check {
    let mut rng = metro::rng::stream(seed, 3);
    let (x0, w0) = start(&|_| 0.0, 8, &mut rng);
    Check::new(
        "a black run: where every w_i = 0 the weight is 0 (slide 36's \"black image\")",
        w0 == 0.0 && (0.0..=1.0).contains(&x0),
        format!(
            "f = 0 everywhere, 8 candidates: x0 = {}, w̄ = {}",
            num(x0),
            num(w0)
        ),
    )
    .diagnose(if x0.is_nan() || w0.is_nan() {
        "your resampled_start returned NaN where every w_i = 0: u = ξ·Σ w_i = 0 picks no candidate, and w_J/Σ w_i is 0/0; test Σ w_i = 0 first and return (y_1, 0.0)"
    } else {
        "when Σ w_i = 0 return (y_1, 0.0): no candidate can be picked in proportion to its weight"
    })
}

pub fn grade(start: StartFn, g: &Grading) -> Result<(Vec<Check>, Vec<String>)> {
    let i_f = f1_gap_integral(0.0, 1.0, H);
    let t2 = truth_x2();
    let (norm, norm_ok) = normalisation(start, g.seed);
    let black = black_run(start, g.seed);
    let mut checks = vec![norm];
    // 200,000 independent starts: the standard error of the mean of w̄ is
    // 0.1% of it and that of w̄·x0² 0.3% (0.4% with n = 1), so the Z bound is
    // ±0.5% to ±2%; the mistakes caught by these means miss by 30 to 340
    // standard errors (the chosen w_J moves w̄ by 63%, a uniform pick
    // w̄·x0² by 12%, the largest w_i by 9%).
    let runs = 200_000;
    let four = starts(start, f, 4, runs, g.seed);
    if let Some(&(x0, w)) = four.iter().find(|r| !r.0.is_finite() || !r.1.is_finite()) {
        let v = if w.is_finite() { x0 } else { w };
        checks.push(non_finite(
            "E[w̄] = I(f)",
            "resampled_start",
            v,
            "n = 4 on f1 with a gap",
        ));
        checks.push(black);
        return Ok((checks, Vec::new()));
    }
    let w: Vec<f64> = four.iter().map(|r| r.1).collect();
    let wh: Vec<f64> = four.iter().map(|r| r.1 * r.0 * r.0).collect();
    let (ew, ewh) = (
        MeanSe::of(&w).expect("finite"),
        MeanSe::of(&wh).expect("finite"),
    );
    let weight_ok = ew.covers(i_f);
    checks.push(
        Check::new(
            format!(
                "E[w̄] = I(f): the mean weight is an unbiased estimate of ∫ f (n = 4, within {Z} s.e.)"
            ),
            weight_ok,
            format!("mean of w̄ over {runs} starts {}", ew.show(i_f)),
        )
        .diagnose(if !norm_ok {
            "follows from the normalisation above".to_string()
        } else if ew.mean > i_f {
            format!(
                "w̄ is right where every w_i is equal but {} × I(f) on average where they differ, too large: weighted by the chosen candidate's w_J? Slide 37 weighs every run by the mean of all the w_i",
                num(ew.mean / i_f)
            )
        } else {
            format!(
                "w̄ is right where every w_i is equal but {} × I(f) on average where they differ: the check cannot tell which mistake this is; w̄ = (1/n) Σ f(y_i)/p(y_i), p = 1",
                num(ew.mean / i_f)
            )
        }),
    );

    // Many candidates: x0 approaches f / I(f) (the O(1/n) bias of a finite
    // n is 0.1% here, far below what 4000 starts resolve).
    let big = starts(start, f, 1000, 4000, g.seed ^ 2);
    let mut h = Histogram::new(0.0, 1.0, 20);
    for &(x, _) in &big {
        h.add(x, 1.0);
    }
    let edges = h.edges();
    let exact: Vec<f64> = edges
        .windows(2)
        .map(|e| f1_gap_integral(e[0], e[1], H) / i_f)
        .collect();
    let masses = h.masses();
    let c = chi_square(&h.weights(), &exact);
    let picked_ok = c.p_value > P_MIN && h.outside() == 0.0;
    let uniform = vec![1.0 / 20.0; 20];
    let at_edges =
        big.iter().filter(|r| r.0 < 0.01 || r.0 > 0.99).count() as f64 / big.len() as f64;
    let pick_mistake = if at_edges > 0.5 {
        "x0 is nearly always at the largest w_i (f1 peaks at 0 and 1): J must be random, P(J = j) = w_j / Σ w_i, not the best candidate"
    } else if l1_error(&masses, &uniform) < l1_error(&masses, &exact) {
        "x0 looks uniform, not ∝ w_i: is J chosen without the weights (uniformly, or one off from the candidate where the running sum passes u)? P(J = j) = w_j / Σ w_i"
    } else {
        "x0 is not distributed ∝ w_i: the check cannot tell which mistake this is; pick J with u = ξ·Σ w_i and the running sum of the w_i"
    };
    checks.push(
        Check::new(
            format!(
                "E[w̄·h(x0)] = ∫ f h for h(x) = x²: the start is unbiased for the chain (n = 4, within {Z} s.e.)"
            ),
            ewh.covers(t2),
            format!("mean of w̄·x0² over {runs} starts {}", ewh.show(t2)),
        )
        .diagnose(if !weight_ok {
            "follows from the weight: fix E[w̄] first"
        } else {
            pick_mistake
        }),
    );
    let one = starts(start, f, 1, runs, g.seed ^ 1);
    let wh1: Vec<f64> = one.iter().map(|r| r.1 * r.0 * r.0).collect();
    let name1 = "with n = 1 it is slide 36's start x0 ~ p weighted by f(x0)/p(x0)";
    checks.push(match MeanSe::of(&wh1) {
        Err(k) => non_finite(name1, "resampled_start", one[k].1, "n = 1"),
        Ok(e) => Check::new(name1, e.covers(t2), format!("mean of w̄·x0² {}", e.show(t2)))
            .diagnose("with one candidate, x0 = y_1 and w̄ = f(y_1)/p(y_1)"),
    });
    checks.push(
        Check::new(
            "x0 is drawn ∝ w_i: with 1000 candidates its histogram follows f / I(f)",
            picked_ok,
            format!(
                "χ² of 4000 starts: {:.1} on {} dof, p = {:.3e} (passes above {P_MIN:.0e}); {}% within 0.01 of 0 or 1",
                c.statistic,
                c.dof,
                c.p_value,
                num(100.0 * at_edges)
            ),
        )
        .diagnose(pick_mistake),
    );

    checks.push(black);
    let fig = histogram_figure(
        g,
        "start",
        "x0 of 4000 resampled starts with 1000 candidates each",
        &edges,
        &masses,
        |x| f(x) / i_f,
        "f / I(f)",
    )?;
    Ok((checks, vec![fig]))
}

/// The common wrong answers, and correct ones written differently.
pub mod wrong {
    use metro::rng::{Generator, uniform};

    fn candidates(f: &dyn Fn(f64) -> f64, n: usize, rng: &mut Generator) -> (Vec<f64>, Vec<f64>) {
        let y: Vec<f64> = (0..n).map(|_| uniform(rng)).collect();
        let w = y.iter().map(|&y| f(y)).collect();
        (y, w)
    }

    fn pick(w: &[f64], rng: &mut Generator) -> usize {
        let total: f64 = w.iter().sum();
        let mut u = uniform(rng) * total;
        w.iter()
            .position(|&wi| {
                u -= wi;
                u < 0.0
            })
            .unwrap_or(w.len() - 1)
    }

    /// The right pick with weight `weight(w, j)`.
    fn picked(
        f: &dyn Fn(f64) -> f64,
        n: usize,
        rng: &mut Generator,
        weight: impl Fn(&[f64], usize) -> f64,
    ) -> (f64, f64) {
        let (y, w) = candidates(f, n, rng);
        if w.iter().sum::<f64>() <= 0.0 {
            return (y[0], 0.0);
        }
        let j = pick(&w, rng);
        (y[j], weight(&w, j))
    }

    /// Weighted by the chosen candidate's w_J.
    pub fn chosen_weight(f: &dyn Fn(f64) -> f64, n: usize, rng: &mut Generator) -> (f64, f64) {
        picked(f, n, rng, |w, j| w[j])
    }

    /// The unweighted start: picked ∝ w_i, weight 1.
    pub fn unweighted(f: &dyn Fn(f64) -> f64, n: usize, rng: &mut Generator) -> (f64, f64) {
        picked(f, n, rng, |_, _| 1.0)
    }

    /// Σ w_i, not divided by n.
    pub fn sum_of_weights(f: &dyn Fn(f64) -> f64, n: usize, rng: &mut Generator) -> (f64, f64) {
        picked(f, n, rng, |w, _| w.iter().sum())
    }

    /// Σ w_i / (n − 1), as a sample variance would divide (∞ for n = 1).
    pub fn n_minus_one(f: &dyn Fn(f64) -> f64, n: usize, rng: &mut Generator) -> (f64, f64) {
        picked(f, n, rng, |w, _| {
            w.iter().sum::<f64>() / (w.len() as f64 - 1.0).max(1.0)
        })
    }

    /// x0 picked uniformly among the candidates.
    pub fn uniform_pick(f: &dyn Fn(f64) -> f64, n: usize, rng: &mut Generator) -> (f64, f64) {
        let (y, w) = candidates(f, n, rng);
        let j = ((uniform(rng) * n as f64) as usize).min(n - 1);
        (y[j], w.iter().sum::<f64>() / n as f64)
    }

    /// The candidate with the largest w_i.
    pub fn largest_weight(f: &dyn Fn(f64) -> f64, n: usize, rng: &mut Generator) -> (f64, f64) {
        let (y, w) = candidates(f, n, rng);
        let total: f64 = w.iter().sum();
        if total <= 0.0 {
            return (y[0], 0.0);
        }
        let j = (0..n).max_by(|&a, &b| w[a].total_cmp(&w[b])).unwrap_or(0);
        (y[j], total / n as f64)
    }

    /// The walk returns the candidate after the one where the sum passes u.
    pub fn off_by_one(f: &dyn Fn(f64) -> f64, n: usize, rng: &mut Generator) -> (f64, f64) {
        let (y, w) = candidates(f, n, rng);
        let total: f64 = w.iter().sum();
        if total <= 0.0 {
            return (y[0], 0.0);
        }
        let j = pick(&w, rng);
        (y[(j + 1) % n], total / n as f64)
    }

    /// Right, except that every w_i = 0 gives 0/0.
    pub fn black_nan(f: &dyn Fn(f64) -> f64, n: usize, rng: &mut Generator) -> (f64, f64) {
        let (y, w) = candidates(f, n, rng);
        let total: f64 = w.iter().sum();
        let j = pick(&w, rng);
        // The weight's share among the picked: 0/0 where every w_i = 0.
        let share = w[j] / (total * w[j] / total);
        (y[j], total / n as f64 * share)
    }

    /// Correct: a weighted reservoir, keeping candidate j with probability
    /// w_j / (w_1 + … + w_j), one uniform per candidate.
    pub fn reservoir(f: &dyn Fn(f64) -> f64, n: usize, rng: &mut Generator) -> (f64, f64) {
        let (mut x0, mut total) = (uniform(rng), 0.0);
        let first = x0;
        for i in 0..n {
            let y = if i == 0 { first } else { uniform(rng) };
            let w = f(y);
            total += w;
            if total > 0.0 && uniform(rng) * total < w {
                x0 = y;
            }
        }
        (if total > 0.0 { x0 } else { first }, total / n as f64)
    }
}
