//! Checks of assignment 01, the Metropolis step: what it records, when it
//! accepts, what it does where f = 0, and what its chain samples.

use metro::engine::run_parallel;
use metro::error::Result;
use metro::grade::{Check, Grading};
use metro::report::num;
use metro::rng::uniform;
use metro::stats::{Histogram, chi_square};
use metro::targets::{f1, f1_mass, f1_pdf};

use crate::common::histogram_figure;

/// The signature of the solution.
pub type StepFn = fn(&dyn Fn(f64) -> f64, f64, f64, f64, &mut dyn FnMut(f64, f64)) -> f64;

/// Independent chains whose final states are binned (far beyond the mixing
/// time of uniform proposals on f1, so Pearson's χ² applies exactly).
const CHAINS: usize = 20_000;
const STEPS: u64 = 60;
const BINS: usize = 40;

/// What one call recorded: (state, weight) pairs, and the state it returned.
fn call(step: StepFn, f: &dyn Fn(f64) -> f64, x: f64, y: f64, xi: f64) -> (Vec<(f64, f64)>, f64) {
    let mut rec = Vec::new();
    let next = step(f, x, y, xi, &mut |s, w| rec.push((s, w)));
    (rec, next)
}

/// The exact acceptance of slide 18 for a symmetric mutation.
fn acceptance(x: f64, y: f64) -> f64 {
    let (fx, fy) = (f1(x), f1(y));
    if fx > 0.0 { (fy / fx).min(1.0) } else { 1.0 }
}

/// Probe pairs (x, y) on f1 with f(x) > 0: towards higher and lower f.
fn probes() -> Vec<(f64, f64)> {
    let mut rng = metro::rng::stream(0x01, 0);
    let mut v = vec![(0.45, 0.9), (0.9, 0.45), (0.2, 0.1), (0.1, 0.3), (0.7, 0.6)];
    while v.len() < 64 {
        let (x, y) = (uniform(&mut rng), uniform(&mut rng));
        if f1(x) > 0.0 {
            v.push((x, y));
        }
    }
    v
}

fn weight_at(rec: &[(f64, f64)], s: f64) -> Option<f64> {
    rec.iter().find(|r| r.0 == s).map(|r| r.1)
}

fn recording(step: StepFn) -> Check {
    let mut worst = String::new();
    let mut diagnosis = None;
    for (x, y) in probes() {
        let a = acceptance(x, y);
        let (rec, _) = call(step, &f1, x, y, 0.5);
        let (wx, wy) = (weight_at(&rec, x), weight_at(&rec, y));
        let right = rec.len() == 2
            && wx.is_some_and(|w| (w - (1.0 - a)).abs() < 1e-12)
            && wy.is_some_and(|w| (w - a).abs() < 1e-12);
        if right {
            continue;
        }
        worst = format!(
            "at x = {x:.3}, x′ = {y:.3} (a = {}): recorded {:?}",
            num(a),
            rec.iter()
                .map(|(s, w)| (num(*s), num(*w)))
                .collect::<Vec<_>>()
        );
        diagnosis = Some(
            if rec.len() == 1 && wy.is_some_and(|w| (w - a).abs() < 1e-12) {
                "records only x′ with a: slide 15 also records x with weight 1 − a, so what a rejected proposal saw still counts"
            } else if rec.len() == 1 {
                "records one state per step (slide 13's plain recording): slide 15 records both, x with 1 − a and x′ with a"
            } else if rec.len() == 2
                && wx.is_some_and(|w| (w - a).abs() < 1e-12)
                && wy.is_some_and(|w| (w - (1.0 - a)).abs() < 1e-12)
            {
                "the weights are swapped: x gets 1 − a, x′ gets a"
            } else if wy.is_some_and(|w| w > 1.0) {
                "a weight above 1: the acceptance must be capped, a = min(1, f(x′)/f(x)) (slide 18)"
            } else {
                "each step records x with 1 − a and x′ with a, where a = min(1, f(x′)/f(x)) (slides 15, 18)"
            },
        );
        break;
    }
    Check::new(
        "records x with 1 − a and x′ with a (slide 15)",
        diagnosis.is_none(),
        if worst.is_empty() {
            format!(
                "{} probe steps, each with weights 1 − a at x and a at x′",
                probes().len()
            )
        } else {
            worst
        },
    )
    .diagnose(diagnosis.unwrap_or_default())
}

fn deciding(step: StepFn) -> Check {
    let mut bad = None;
    for (x, y) in probes() {
        let a = acceptance(x, y);
        if !(a > 0.0 && a < 1.0) {
            continue;
        }
        let below = call(step, &f1, x, y, a * 0.999).1;
        let above = call(step, &f1, x, y, a + (1.0 - a) * 0.001).1;
        if below != y || above != x {
            bad = Some(format!(
                "at a = {}: ξ just below a gave {}, just above gave {} (x = {x:.3}, x′ = {y:.3})",
                num(a),
                num(below),
                num(above)
            ));
            break;
        }
    }
    Check::new(
        "moves to x′ exactly when ξ < a (slide 13)",
        bad.is_none(),
        bad.clone()
            .unwrap_or_else(|| "ξ just below a accepts, just above rejects, at every probe".into()),
    )
    .diagnose("accept exactly when ξ < a: `if (random() < a) x = x'`, and return the state after the step")
}

fn zero_start(step: StepFn) -> Check {
    let (rec, next) = call(step, &f1, 0.5, 0.8, 0.99);
    let ok = rec.iter().all(|r| r.1.is_finite())
        && weight_at(&rec, 0.8).is_some_and(|w| w == 1.0)
        && weight_at(&rec, 0.5).is_none_or(|w| w == 0.0)
        && next == 0.8;
    Check::new(
        "where f(x) = 0 the step accepts (a = 1)",
        ok,
        format!(
            "from x = 0.5 (f1 = 0) to x′ = 0.8: recorded {:?}, next state {}",
            rec.iter().map(|(s, w)| (num(*s), num(*w))).collect::<Vec<_>>(),
            num(next)
        ),
    )
    .diagnose("f(x′)/f(x) is ∞ or NaN when f(x) = 0: the acceptance is 1 there (a start where f vanishes leaves at once)")
}

pub fn grade(step: StepFn, g: &Grading) -> Result<(Vec<Check>, Vec<String>)> {
    let mut checks = vec![recording(step), deciding(step), zero_start(step)];
    // The chain it drives, with uniform proposals on f1 (mutate1).
    let finals = run_parallel(CHAINS, g.seed, |_, mut rng| {
        let mut x = uniform(&mut rng);
        let mut ev = Histogram::new(0.0, 1.0, BINS);
        for _ in 0..STEPS {
            let y = uniform(&mut rng);
            let xi = uniform(&mut rng);
            x = step(&f1, x, y, xi, &mut |s, w| ev.add(s, w));
        }
        (x, ev)
    });
    let mut states = Histogram::new(0.0, 1.0, BINS);
    let mut ev = Histogram::new(0.0, 1.0, BINS);
    for (x, h) in &finals {
        states.add(*x, 1.0);
        ev.merge(h);
    }
    let edges = states.edges();
    let exact: Vec<f64> = edges.windows(2).map(|e| f1_mass(e[0], e[1])).collect();
    let c = chi_square(&states.weights(), &exact);
    checks.push(
        Check::new(
            "its chain samples f1 = (x − 0.5)² (χ² of 20,000 chains' final states)",
            c.p_value > 1e-3,
            format!(
                "χ² = {:.1} on {} dof, p = {:.3e}",
                c.statistic, c.dof, c.p_value
            ),
        )
        .diagnose(
            "the chain's states do not follow f1: check the acceptance and the accept decision",
        ),
    );
    let figures = vec![
        histogram_figure(
            g,
            "states",
            &format!(
                "Final states of {CHAINS} chains of {STEPS} steps (χ² p = {:.3})",
                c.p_value
            ),
            &edges,
            &states.masses(),
            f1_pdf,
            "f1 normalised: 12(x − 0.5)²",
        )?,
        histogram_figure(
            g,
            "expected_values",
            "Every chain's expected-values records (slide 15)",
            &edges,
            &ev.masses(),
            f1_pdf,
            "f1 normalised: 12(x − 0.5)²",
        )?,
    ];
    Ok((checks, figures))
}

/// The common wrong answers, for the tests that show they are caught.
pub mod wrong {
    fn a(f: &dyn Fn(f64) -> f64, x: f64, y: f64) -> f64 {
        let (fx, fy) = (f(x), f(y));
        if fx > 0.0 { (fy / fx).min(1.0) } else { 1.0 }
    }

    /// Forgets the 1 − a record of x.
    pub fn forgot_one_minus_a(
        f: &dyn Fn(f64) -> f64,
        x: f64,
        y: f64,
        xi: f64,
        record: &mut dyn FnMut(f64, f64),
    ) -> f64 {
        let a = a(f, x, y);
        record(y, a);
        if xi < a { y } else { x }
    }

    /// Accepts when ξ > a.
    pub fn accepts_above(
        f: &dyn Fn(f64) -> f64,
        x: f64,
        y: f64,
        xi: f64,
        record: &mut dyn FnMut(f64, f64),
    ) -> f64 {
        let a = a(f, x, y);
        record(x, 1.0 - a);
        record(y, a);
        if xi > a { y } else { x }
    }

    /// f(y)/f(x) without the cap at 1 and without the f(x) = 0 case.
    pub fn uncapped(
        f: &dyn Fn(f64) -> f64,
        x: f64,
        y: f64,
        xi: f64,
        record: &mut dyn FnMut(f64, f64),
    ) -> f64 {
        let a = f(y) / f(x);
        record(x, 1.0 - a);
        record(y, a);
        if xi < a { y } else { x }
    }
}
