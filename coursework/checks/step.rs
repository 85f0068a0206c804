//! Checks of assignment 01, the Metropolis step: what it records, when it
//! accepts, what it does where f = 0, and what its chain samples.
//!
//! Mistake classes, each caught by a wrong answer in `wrong` (tests/coursework.rs):
//! - **recording** (probe steps on f1, at ξ near 0 and near 1): only x′
//!   recorded (`forgot_one_minus_a`); one state per step, slide 13's plain
//!   recording (`plain_recording`); weights swapped (`swapped`); a > 1, the
//!   cap forgotten (`uncapped`); the ratio upside down (`inverted_ratio`);
//!   the state after the decision recorded with 1 − a (`records_after`);
//!   any other acceptance, said honestly (`barker`). A step may omit a record
//!   of weight 0, or split or reorder its records: only the total weight at
//!   x and at x′ is compared.
//! - **deciding**: ξ > a instead of ξ < a (`accepts_above`); always moving
//!   (`always_moves`).
//! - **f(x) = 0**, also where f(x′) = 0 too: 0/0 computed (`clamp_nan`).
//! - **the chain** (χ² of 20,000 chains): whatever the probes missed.

use metro::engine::run_parallel;
use metro::error::Result;
use metro::grade::{Check, Grading};
use metro::report::num;
use metro::rng::uniform;
use metro::stats::{Histogram, chi_square};
use metro::targets::{f1, f1_gap, f1_mass, f1_pdf};

use crate::common::{P_MIN, histogram_figure, non_finite};

/// The signature of the solution.
pub type StepFn = fn(&dyn Fn(f64) -> f64, f64, f64, f64, &mut dyn FnMut(f64, f64)) -> f64;

/// Independent chains whose final states are binned (far beyond the mixing
/// time of uniform proposals on f1: the distance to f1 shrinks by 2/3 a step,
/// so after 60 steps it is 3e-11 and Pearson's χ² applies exactly).
const CHAINS: usize = 20_000;
const STEPS: u64 = 60;
const BINS: usize = 40;
/// Weights are compared to 1e-12: a correct step computes a in any of the
/// usual ways (a ratio, logs, a branch) to within a few ulps.
const EPS: f64 = 1e-12;

/// f1 with a zero gap on (0.4, 0.6): a pair with f(x) = f(x′) = 0.
fn gap(x: f64) -> f64 {
    f1_gap(x, 0.1)
}

/// What one call recorded, summed per state, and the state it returned.
struct Call {
    rec: Vec<(f64, f64)>,
    next: f64,
}

impl Call {
    fn of(step: StepFn, f: &dyn Fn(f64) -> f64, x: f64, y: f64, xi: f64) -> Call {
        let mut rec = Vec::new();
        let next = step(f, x, y, xi, &mut |s, w| rec.push((s, w)));
        Call { rec, next }
    }
    /// The total weight recorded at `s`.
    fn at(&self, s: f64) -> f64 {
        self.rec.iter().filter(|r| r.0 == s).map(|r| r.1).sum()
    }
    /// The total weight recorded at states other than x and y.
    fn elsewhere(&self, x: f64, y: f64) -> f64 {
        self.rec
            .iter()
            .filter(|r| r.0 != x && r.0 != y)
            .map(|r| r.1.abs())
            .sum()
    }
    fn non_finite(&self) -> Option<f64> {
        self.rec
            .iter()
            .flat_map(|r| [r.0, r.1])
            .chain([self.next])
            .find(|v| !v.is_finite())
    }
    fn show(&self) -> String {
        format!(
            "{:?}",
            self.rec
                .iter()
                .map(|(s, w)| (num(*s), num(*w)))
                .collect::<Vec<_>>()
        )
    }
}

/// The exact acceptance of slide 18 for a symmetric mutation.
fn acceptance(f: &dyn Fn(f64) -> f64, x: f64, y: f64) -> f64 {
    let (fx, fy) = (f(x), f(y));
    if fx > 0.0 { (fy / fx).min(1.0) } else { 1.0 }
}

/// Probe pairs (x, y) on f1 with f(x) > 0: towards higher and lower f, and
/// to where f(x′) = 0.
fn probes() -> Vec<(f64, f64)> {
    let mut rng = metro::rng::stream(0x01, 0);
    let mut v = vec![
        (0.45, 0.9),
        (0.9, 0.45),
        (0.2, 0.1),
        (0.1, 0.3),
        (0.7, 0.6),
        (0.2, 0.5),
    ];
    while v.len() < 64 {
        let (x, y) = (uniform(&mut rng), uniform(&mut rng));
        if f1(x) > 0.0 && x != y {
            v.push((x, y));
        }
    }
    v
}

fn near(a: f64, b: f64) -> bool {
    (a - b).abs() < EPS
}

/// Which recording mistake the calls at ξ near 0 (`acc`) and near 1 (`rej`)
/// show, for a probe with acceptance `a`.
fn recording_mistake(x: f64, y: f64, a: f64, acc: &Call, rej: &Call) -> String {
    let fx = f1(x);
    let fy = f1(y);
    let ok = |c: &Call| near(c.at(x), 1.0 - a) && near(c.at(y), a);
    let (wx, wy) = (rej.at(x), rej.at(y));
    if ok(rej) && near(acc.at(y), 1.0) && near(acc.at(x), 0.0) {
        return "records the state after the accept decision with 1 − a: slide 15 records before deciding, the current x with 1 − a and x′ with a".into();
    }
    if near(wx, 0.0) && near(wy, a) {
        return "records only x′ with a: slide 15 also records x with weight 1 − a, so what a rejected proposal saw still counts".into();
    }
    let plain = |c: &Call| near(c.at(c.next), 1.0) && near(c.elsewhere(c.next, c.next), 0.0);
    if plain(acc) && plain(rej) {
        return "records one state per step, the next one with weight 1 (slide 13's plain recording): slide 15 records both, x with 1 − a and x′ with a".into();
    }
    if near(wx, a) && near(wy, 1.0 - a) {
        return "the weights are swapped: x gets 1 − a, x′ gets a".into();
    }
    if wy > 1.0 + EPS || wx < -EPS {
        return format!(
            "a weight of x′ above 1 ({}): the acceptance must be capped, a = min(1, f(x′)/f(x)) (slide 18)",
            num(wy)
        );
    }
    if near(wy, (fx / fy).min(1.0)) && near(wx, 1.0 - wy) {
        return "a = min(1, f(x)/f(x′)): the ratio is upside down; slide 18's is f(x′)/f(x), the proposal's f over the current one's".into();
    }
    if near(wx + wy, 1.0) {
        return format!(
            "the weights add to 1 but x′ gets {} where a = min(1, f(x′)/f(x)) = {}: another acceptance rule? The check cannot tell which",
            num(wy),
            num(a)
        );
    }
    format!(
        "x got {} and x′ {}, where slide 15 gives 1 − a = {} and a = {}; the check cannot tell which mistake this is",
        num(wx),
        num(wy),
        num(1.0 - a),
        num(a)
    )
}

fn recording(step: StepFn) -> Check {
    let name = "records x with 1 − a and x′ with a (slide 15)";
    for (x, y) in probes() {
        let a = acceptance(&f1, x, y);
        let (acc, rej) = (
            Call::of(step, &f1, x, y, 1e-3),
            Call::of(step, &f1, x, y, 0.999),
        );
        let at = format!("x = {x:.3}, x′ = {y:.3}");
        for c in [&acc, &rej] {
            if let Some(v) = c.non_finite() {
                return non_finite(name, "step", v, &at);
            }
        }
        let ok =
            |c: &Call| near(c.at(x), 1.0 - a) && near(c.at(y), a) && near(c.elsewhere(x, y), 0.0);
        if ok(&acc) && ok(&rej) {
            continue;
        }
        let bad = if ok(&rej) { &acc } else { &rej };
        return Check::new(
            name,
            false,
            format!("at {at} (a = {}): recorded {}", num(a), bad.show()),
        )
        .diagnose(recording_mistake(x, y, a, &acc, &rej));
    }
    Check::new(
        name,
        true,
        format!(
            "{} probe steps, each with total weight 1 − a at x and a at x′",
            probes().len()
        ),
    )
}

/// What the step decides on either side of an acceptance strictly between
/// 0 and 1, named.
fn decision_mistake(step: StepFn) -> String {
    let (x, y) = probes()
        .into_iter()
        .find(|&(x, y)| (0.05..0.95).contains(&acceptance(&f1, x, y)))
        .expect("a probe with 0 < a < 1");
    let a = acceptance(&f1, x, y);
    // A step whose own acceptance is another one decides by that one: its
    // decision cannot be judged against slide 18's a.
    let own = Call::of(step, &f1, x, y, 0.5).at(y);
    if !near(own, a) {
        return format!(
            "the step decides by its own acceptance {} where slide 18's is {}: see the recording check above",
            num(own),
            num(a)
        );
    }
    let below = Call::of(step, &f1, x, y, a * 0.999).next == y;
    let above = Call::of(step, &f1, x, y, a + (1.0 - a) * 0.001).next == y;
    match (below, above) {
        (false, true) => {
            "accepts when ξ > a: the test is ξ < a, `if (random() < a) x = x'` (slide 13)".into()
        }
        (true, true) => "always moves to x′: accept only when ξ < a (slide 13)".into(),
        (false, false) => "never moves to x′: accept when ξ < a (slide 13)".into(),
        (true, false) => "decides right where 0 < a < 1 but not where a = 0 or a = 1: with a = 1 the step always moves, with a = 0 never".into(),
    }
}

fn deciding(step: StepFn) -> Check {
    let name = "moves to x′ exactly when ξ < a (slide 13)";
    let mut tried = 0;
    for (x, y) in probes() {
        let a = acceptance(&f1, x, y);
        let xis: Vec<f64> = if a >= 1.0 {
            vec![0.999]
        } else if a <= 0.0 {
            vec![1e-3]
        } else {
            vec![a * 0.999, a + (1.0 - a) * 0.001]
        };
        for xi in xis {
            tried += 1;
            let next = Call::of(step, &f1, x, y, xi).next;
            let at = format!("x = {x:.3}, x′ = {y:.3}, ξ = {}", num(xi));
            if !next.is_finite() {
                return non_finite(name, "step", next, &at);
            }
            let want = if xi < a { y } else { x };
            if next == want {
                continue;
            }
            let diagnosis = if next != x && next != y {
                format!(
                    "returned {}, neither x nor x′: return the state after the step, x′ if ξ < a, else x",
                    num(next)
                )
            } else {
                decision_mistake(step)
            };
            return Check::new(
                name,
                false,
                format!(
                    "at {at} (a = {}): returned {}, expected {}",
                    num(a),
                    num(next),
                    num(want)
                ),
            )
            .diagnose(diagnosis);
        }
    }
    Check::new(
        name,
        true,
        format!("{tried} probes: ξ just below a accepts, just above rejects"),
    )
}

fn zero_start(step: StepFn) -> Check {
    let name = "where f(x) = 0 the step accepts (a = 1), also where f(x′) = 0 too";
    type Case<'a> = (&'a dyn Fn(f64) -> f64, &'a str, f64, f64);
    let cases: [Case; 2] = [(&f1, "f1", 0.5, 0.8), (&gap, "f1 with a gap", 0.45, 0.55)];
    let mut seen = Vec::new();
    for (f, fname, x, y) in cases {
        let c = Call::of(step, f, x, y, 0.99);
        let at = format!(
            "x = {x}, x′ = {y} on {fname} (f(x) = 0, f(x′) = {})",
            num(f(y))
        );
        if let Some(v) = c.non_finite() {
            let diagnosis = if f(y) == 0.0 {
                "f(x′)/f(x) is 0/0 = NaN where f(x) = f(x′) = 0: test f(x) = 0 first and take a = 1 there"
            } else {
                "f(x′)/f(x) is ∞ where f(x) = 0: test f(x) = 0 first and take a = 1 there"
            };
            return Check::new(
                name,
                false,
                format!(
                    "your step returned {} at {at}: recorded {}, next {}",
                    crate::common::show_non_finite(v),
                    c.show(),
                    num(c.next)
                ),
            )
            .diagnose(diagnosis);
        }
        let ok = near(c.at(y), 1.0) && near(c.at(x), 0.0) && c.next == y;
        seen.push(format!("{at}: recorded {}, next {}", c.show(), num(c.next)));
        if !ok {
            let records_right = near(c.at(y), 1.0) && near(c.at(x), 0.0);
            return Check::new(name, false, seen.pop().unwrap_or_default()).diagnose(
                if records_right {
                    "the step records a = 1 but stays at x: the decision is wrong, see the check of ξ < a above"
                } else if c.next == x {
                    "the chain stays where f(x) = 0: the acceptance is 1 there, so a start where f vanishes leaves at once"
                } else {
                    "where f(x) = 0, a = 1: record x with 0 (or not at all) and x′ with 1, and move to x′"
                },
            );
        }
    }
    Check::new(name, true, seen.join("; "))
}

pub fn grade(step: StepFn, g: &Grading) -> Result<(Vec<Check>, Vec<String>)> {
    let mut checks = vec![recording(step), deciding(step), zero_start(step)];
    // The chain it drives, with uniform proposals on f1 (mutate1).
    let finals = run_parallel(CHAINS, g.seed, |_, mut rng| {
        let mut x = uniform(&mut rng);
        let mut ev = Histogram::new(0.0, 1.0, BINS);
        let mut bad = None;
        for _ in 0..STEPS {
            let y = uniform(&mut rng);
            let xi = uniform(&mut rng);
            let from = x;
            x = step(&f1, x, y, xi, &mut |s, w| {
                if s.is_finite() && w.is_finite() {
                    ev.add(s, w)
                } else {
                    bad.get_or_insert((from, y, if w.is_finite() { s } else { w }));
                }
            });
            if !x.is_finite() {
                bad.get_or_insert((from, y, x));
                break;
            }
        }
        (x, ev, bad)
    });
    let name = "its chain samples f1 = (x − 0.5)² (χ² of 20,000 chains' final states)";
    if let Some((x, y, v)) = finals.iter().find_map(|r| r.2) {
        checks.push(non_finite(
            name,
            "step",
            v,
            &format!("x = {}, x′ = {}", num(x), num(y)),
        ));
        return Ok((checks, Vec::new()));
    }
    let mut states = Histogram::new(0.0, 1.0, BINS);
    let mut ev = Histogram::new(0.0, 1.0, BINS);
    for (x, h, _) in &finals {
        states.add(*x, 1.0);
        ev.merge(h);
    }
    let edges = states.edges();
    let exact: Vec<f64> = edges.windows(2).map(|e| f1_mass(e[0], e[1])).collect();
    let c = chi_square(&states.weights(), &exact);
    let earlier = checks.iter().any(|c| !c.passed);
    checks.push(
        Check::new(
            name,
            c.p_value > P_MIN && states.outside() == 0.0,
            format!(
                "χ² = {:.1} on {} dof, p = {:.3e} (passes above {P_MIN:.0e}); {} outside [0, 1]",
                c.statistic,
                c.dof,
                c.p_value,
                states.outside()
            ),
        )
        .diagnose(if earlier {
            "follows from the failures above"
        } else {
            "the chain's states do not follow f1 although every probe above passed: the check cannot tell which mistake it is"
        }),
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

/// The common wrong answers, and correct ones written differently, for the
/// tests that show the checks tell them apart.
pub mod wrong {
    type Rec<'a> = &'a mut dyn FnMut(f64, f64);

    fn a(f: &dyn Fn(f64) -> f64, x: f64, y: f64) -> f64 {
        let (fx, fy) = (f(x), f(y));
        if fx > 0.0 { (fy / fx).min(1.0) } else { 1.0 }
    }

    /// Forgets the 1 − a record of x.
    pub fn forgot_one_minus_a(f: &dyn Fn(f64) -> f64, x: f64, y: f64, xi: f64, r: Rec) -> f64 {
        let a = a(f, x, y);
        r(y, a);
        if xi < a { y } else { x }
    }

    /// Accepts when ξ > a.
    pub fn accepts_above(f: &dyn Fn(f64) -> f64, x: f64, y: f64, xi: f64, r: Rec) -> f64 {
        let a = a(f, x, y);
        r(x, 1.0 - a);
        r(y, a);
        if xi > a { y } else { x }
    }

    /// Always moves to x′.
    pub fn always_moves(f: &dyn Fn(f64) -> f64, x: f64, y: f64, _xi: f64, r: Rec) -> f64 {
        let a = a(f, x, y);
        r(x, 1.0 - a);
        r(y, a);
        y
    }

    /// f(y)/f(x) without the cap at 1 and without the f(x) = 0 case.
    pub fn uncapped(f: &dyn Fn(f64) -> f64, x: f64, y: f64, xi: f64, r: Rec) -> f64 {
        let a = f(y) / f(x);
        r(x, 1.0 - a);
        r(y, a);
        if xi < a { y } else { x }
    }

    /// a = clamp(f(y)/f(x), 0, 1): right where f(x) > 0 and where f(x) = 0 <
    /// f(y) (∞ clamps to 1), NaN where both are 0.
    pub fn clamp_nan(f: &dyn Fn(f64) -> f64, x: f64, y: f64, xi: f64, r: Rec) -> f64 {
        let a = (f(y) / f(x)).clamp(0.0, 1.0);
        r(x, 1.0 - a);
        r(y, a);
        if xi < a { y } else { x }
    }

    /// Slide 13's recording: the next state with weight 1.
    pub fn plain_recording(f: &dyn Fn(f64) -> f64, x: f64, y: f64, xi: f64, r: Rec) -> f64 {
        let next = if xi < a(f, x, y) { y } else { x };
        r(next, 1.0);
        next
    }

    /// x with a, x′ with 1 − a.
    pub fn swapped(f: &dyn Fn(f64) -> f64, x: f64, y: f64, xi: f64, r: Rec) -> f64 {
        let a = a(f, x, y);
        r(x, a);
        r(y, 1.0 - a);
        if xi < a { y } else { x }
    }

    /// a = min(1, f(x)/f(y)).
    pub fn inverted_ratio(f: &dyn Fn(f64) -> f64, x: f64, y: f64, xi: f64, r: Rec) -> f64 {
        let (fx, fy) = (f(x), f(y));
        let a = if fy > 0.0 { (fx / fy).min(1.0) } else { 1.0 };
        r(x, 1.0 - a);
        r(y, a);
        if xi < a { y } else { x }
    }

    /// Decides first, then records the new state with 1 − a.
    pub fn records_after(f: &dyn Fn(f64) -> f64, x: f64, y: f64, xi: f64, r: Rec) -> f64 {
        let a = a(f, x, y);
        let next = if xi < a { y } else { x };
        r(next, 1.0 - a);
        r(y, a);
        next
    }

    /// Barker's acceptance f(y)/(f(x) + f(y)): a valid sampler, but not the
    /// slides' rule.
    pub fn barker(f: &dyn Fn(f64) -> f64, x: f64, y: f64, xi: f64, r: Rec) -> f64 {
        let (fx, fy) = (f(x), f(y));
        let a = if fx + fy > 0.0 { fy / (fx + fy) } else { 1.0 };
        r(x, 1.0 - a);
        r(y, a);
        if xi < a { y } else { x }
    }

    /// Correct: omits the records of weight 0.
    pub fn skips_zero_weights(f: &dyn Fn(f64) -> f64, x: f64, y: f64, xi: f64, r: Rec) -> f64 {
        let a = a(f, x, y);
        if a < 1.0 {
            r(x, 1.0 - a);
        }
        if a > 0.0 {
            r(y, a);
        }
        if xi < a { y } else { x }
    }

    /// Correct: x′ first, the acceptance by a branch, so 0/0 never happens.
    pub fn branch_first(f: &dyn Fn(f64) -> f64, x: f64, y: f64, xi: f64, r: Rec) -> f64 {
        let (fx, fy) = (f(x), f(y));
        let a = if fy >= fx { 1.0 } else { fy / fx };
        r(y, a);
        r(x, 1.0 - a);
        if xi < a { y } else { x }
    }
}
