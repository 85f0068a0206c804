//! Checks of assignment 06, the adaptive mutation size: a walk of width θ
//! on a narrow peak, θ adapted after every mutation by the solution. The
//! acceptance must settle at its target (0.234 and 0.5), θ must settle and
//! stay above its floor, and the chain must still sample the target. Before
//! any chain, the rule itself at probe inputs, where every output is known.
//!
//! Mistake classes, each caught by a wrong answer in `wrong` (tests/coursework.rs):
//! - **the rule at probe inputs** (exact to 1e-12): the wrong sign
//!   (`wrong_sign`); no 1/i (`no_decay`); `accepted / i` in integer
//!   arithmetic (`integer_division`); the rejection rate 1 − A for A
//!   (`rejection_rate`); the floor applied before the correction
//!   (`floor_first`); no floor (`no_floor`); a multiplicative update
//!   (`multiplicative`), said honestly as "another rule". A NaN or ∞ θ is
//!   named with its inputs (`per_rejection`).
//! - **the chains**: the acceptance settles at 0.234 and 0.5, θ settles,
//!   θ stays at its floor in a run that reaches it (target 0.95), and the
//!   adapted chain samples the peak (χ²): what a rule the probes missed
//!   would still break.

use metro::engine::{Chain, Kinds, Mutation, Proposal, run_parallel};
use metro::error::{Error, Result};
use metro::grade::{Check, Grading};
use metro::oned::Interval;
use metro::plot::{Line, LineChart};
use metro::report::num;
use metro::rng::{Generator, uniform};
use metro::stats::{Histogram, chi_square, interval, mean, reference_masses};

use crate::common::{P_MIN, non_finite};

/// The signature of the solution.
pub type AdaptFn = fn(f64, u64, u64, f64, f64) -> f64;

const SIGMA: f64 = 0.02;
const FLOOR: f64 = 1e-4;
const THETA0: f64 = 1.0;

fn peak(x: f64) -> f64 {
    (-0.5 * ((x - 0.5) / SIGMA).powi(2)).exp()
}

/// A walk x' = x + θ(ξ − ½) whose θ the solution adapts after each step.
#[derive(Clone)]
struct Adapted {
    theta: f64,
    mutations: u64,
    accepted: u64,
    target: f64,
    adapt: AdaptFn,
    lowest: f64,
}

impl Mutation<f64> for Adapted {
    fn is_symmetric(&self) -> bool {
        true
    }
    fn propose(&self, x: &f64, rng: &mut Generator) -> Proposal<f64> {
        Proposal {
            state: x + self.theta * (uniform(rng) - 0.5),
            kind: 0,
        }
    }
    fn ln_density(&self, x: &f64, y: &f64) -> f64 {
        if (y - x).abs() <= 0.5 * self.theta {
            -self.theta.ln()
        } else {
            f64::NEG_INFINITY
        }
    }
    fn observe(&mut self, _kind: usize, accepted: bool) {
        self.mutations += 1;
        self.accepted += accepted as u64;
        self.theta = (self.adapt)(
            self.theta,
            self.accepted,
            self.mutations,
            self.target,
            FLOOR,
        );
        // Not f64::min, which drops a NaN: a NaN θ must show as the lowest.
        if self.theta.is_nan() || self.theta < self.lowest {
            self.lowest = self.theta;
        }
    }
    fn kinds(&self) -> Kinds {
        Kinds::one("adapted walk")
    }
}

/// One chain: θ and the acceptance since the last checkpoint at each of
/// `marks`, the cumulative acceptance at the end (what the rule adapts on),
/// the lowest θ, and the final state.
struct Trajectory {
    theta: Vec<f64>,
    recent: Vec<f64>,
    cumulative: f64,
    lowest: f64,
    x: f64,
}

fn run(
    adapt: AdaptFn,
    target: f64,
    marks: &[u64],
    chains: usize,
    seed: u64,
) -> Result<Vec<Trajectory>> {
    let f = Interval {
        lo: 0.0,
        hi: 1.0,
        f: peak,
    };
    run_parallel(chains, seed, |_, rng| {
        let m = Adapted {
            theta: THETA0,
            mutations: 0,
            accepted: 0,
            target,
            adapt,
            lowest: THETA0,
        };
        let mut chain = Chain::new(&f, m, 0.5, rng).map_err(Error::from)?;
        let (mut theta, mut recent) = (Vec::new(), Vec::new());
        let (mut last_m, mut last_a) = (0, 0);
        for &n in marks {
            chain.run(n - chain.steps, &mut ()).map_err(Error::from)?;
            let m = &chain.mutation;
            theta.push(m.theta);
            recent.push((m.accepted - last_a) as f64 / (m.mutations - last_m).max(1) as f64);
            (last_m, last_a) = (m.mutations, m.accepted);
        }
        let m = &chain.mutation;
        Ok(Trajectory {
            theta,
            recent,
            cumulative: m.accepted as f64 / m.mutations.max(1) as f64,
            lowest: m.lowest,
            x: chain.x,
        })
    })
    .into_iter()
    .collect()
}

/// Probe inputs of the rule: (θ, accepted, i, target, floor). Among them a
/// correction that would cross the floor from above and one from a θ below
/// it, a large i, A = 0 and A = 1.
const PROBES: [(f64, u64, u64, f64, f64); 8] = [
    (1.0, 3, 10, 0.234, FLOOR),
    (0.5, 0, 1, 0.234, FLOOR),
    (0.2, 0, 1, 0.5, FLOOR),
    (FLOOR, 0, 2, 0.234, FLOOR),
    (5e-5, 1, 2, 0.234, FLOOR),
    (0.3, 234_567, 1_000_000, 0.234, FLOOR),
    (0.3, 7, 7, 0.5, FLOOR),
    (0.8, 40, 100, 0.5, 0.01),
];

/// A rule of the same signature with the mistake it stands for (None: the
/// right rule).
type Rule = (AdaptFn, Option<&'static str>);

const RULES: [Rule; 7] = [
    (
        |t, a, i, target, floor| (t + (a as f64 / i as f64 - target) / i as f64).max(floor),
        None,
    ),
    (
        |t, a, i, target, floor| (t - (a as f64 / i as f64 - target) / i as f64).max(floor),
        Some(
            "θ moves the wrong way: when the acceptance is above the target θ must grow (timid steps), below it shrink — θ ← θ + (A − target)/i",
        ),
    ),
    (
        |t, a, i, target, floor| (t + ((a / i) as f64 - target) / i as f64).max(floor),
        Some(
            "`accepted / i` on u64 is integer division, 0 until every mutation is accepted: convert first, A = accepted as f64 / i as f64",
        ),
    ),
    (
        |t, a, i, target, floor| (t + (1.0 - a as f64 / i as f64 - target) / i as f64).max(floor),
        Some("uses the rejection rate 1 − A: the target is an acceptance rate, A = accepted / i"),
    ),
    (
        |t, a, i, target, floor| t.max(floor) + (a as f64 / i as f64 - target) / i as f64,
        Some(
            "the floor is applied before the correction, so the result can fall below it: θ ← max(floor, θ + (A − target)/i), the max last",
        ),
    ),
    (
        |t, a, i, target, _| t + (a as f64 / i as f64 - target) / i as f64,
        Some(
            "θ is not kept at least `floor`: θ ← max(floor, θ + (A − target)/i); a θ of 0 or below never moves",
        ),
    ),
    (
        |t, a, i, target, floor| (t + (a as f64 / i as f64 - target) / i as f64).min(floor),
        Some("min(floor, …) keeps θ at most the floor: the floor is a lower bound, max(floor, …)"),
    ),
];

fn same(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * a.abs().max(b.abs()).max(1e-12)
}

/// The rule at the probe inputs, with the mistake named when a known one
/// matches every output.
fn rule_at_probes(adapt: AdaptFn) -> Check {
    let name = "θ ← max(floor, θ + (A − target)/i) at 8 probe inputs, A = accepted/i";
    let out: Vec<f64> = PROBES
        .iter()
        .map(|&(t, a, i, target, floor)| adapt(t, a, i, target, floor))
        .collect();
    for (&(t, a, i, target, floor), &o) in PROBES.iter().zip(&out) {
        if !o.is_finite() {
            return non_finite(
                name,
                "adapt",
                o,
                &format!("θ = {t}, accepted = {a}, i = {i}, target = {target}, floor = {floor}"),
            );
        }
    }
    let matches = |rule: AdaptFn| {
        PROBES
            .iter()
            .zip(&out)
            .all(|(&(t, a, i, target, floor), &o)| same(rule(t, a, i, target, floor), o))
    };
    if matches(RULES[0].0) {
        return Check::new(name, true, "every probe gives the expected θ");
    }
    let (k, &(t, a, i, target, floor)) = PROBES
        .iter()
        .enumerate()
        .find(|&(k, &(t, a, i, target, floor))| !same(RULES[0].0(t, a, i, target, floor), out[k]))
        .expect("a differing probe");
    let measured = format!(
        "θ = {t}, accepted = {a}, i = {i}, target = {target}, floor = {floor}: returned {}, expected {}",
        num(out[k]),
        num(RULES[0].0(t, a, i, target, floor))
    );
    let known = RULES[1..].iter().find(|r| matches(r.0)).and_then(|r| r.1);
    // A correction with a fixed gain: (θ′ − θ)/(A − target) the same at every
    // unclipped probe, where the rule's is 1/i.
    let gains: Vec<f64> = PROBES
        .iter()
        .zip(&out)
        .filter(|(p, o)| **o > p.4 && p.1 as f64 / p.2 as f64 != p.3)
        .map(|(p, o)| (o - p.0) / (p.1 as f64 / p.2 as f64 - p.3))
        .collect();
    let fixed_gain = gains.len() > 2 && gains.iter().all(|g| same(*g, gains[0]));
    let diagnosis = match known {
        Some(d) => d.to_string(),
        None if fixed_gain => format!(
            "the correction is (A − target) × {} at every i: divide it by i, or θ keeps jumping and never settles (and the chain does not stay a valid sampler)",
            num(gains[0])
        ),
        None => "not θ + (A − target)/i kept at least the floor, and no mistake the check knows: the check cannot tell which it is".to_string(),
    };
    Check::new(name, false, measured).diagnose(diagnosis)
}

pub fn grade(adapt: AdaptFn, g: &Grading) -> Result<(Vec<Check>, Vec<String>)> {
    let rule = rule_at_probes(adapt);
    let rule_ok = rule.passed;
    let marks = metro::curve::checkpoints(10, 200_000, 6);
    let mut checks = vec![rule];
    let mut traces = Vec::new();
    let follows = |d: &'static str| {
        if rule_ok {
            d
        } else {
            "follows from the rule at the probe inputs above"
        }
    };
    for (k, target) in [0.234, 0.5].into_iter().enumerate() {
        let t = run(adapt, target, &marks, 16, g.seed ^ k as u64)?;
        let name = format!("the acceptance rate A settles at its target {target}");
        let cumulative: Vec<f64> = t.iter().map(|c| c.cumulative).collect();
        let thetas: Vec<f64> = t.iter().map(|c| *c.theta.last().expect("marks")).collect();
        if let Some(bad) = thetas.iter().find(|v| !v.is_finite()) {
            checks.push(non_finite(
                name,
                "adapt",
                *bad,
                &format!("the end of a chain with target {target}"),
            ));
            continue;
        }
        let e = interval::mean(&cumulative);
        let theta_end = mean(&thetas);
        let theta_start = mean(&t.iter().map(|c| c.theta[1]).collect::<Vec<_>>());
        // The rule reaches its target only at the pace of its 1/i gains, so
        // the margin is set from the reference's own spread: over the seeds
        // 1…50, A at 200,000 mutations (mean of 16 chains) was 0.231 ± 0.0044
        // (1 sd) for 0.234 and 0.499 ± 0.0008 for 0.5; the ±0.05 window is 9
        // and 60 sd from them. A rule that goes the wrong way ends near 0 or 1.
        let (lo, hi) = (target - 0.05, target + 0.05);
        checks.push(
            Check::new(
                name,
                e.value >= lo && e.value <= hi,
                format!(
                    "A after 200,000 mutations, mean of 16 chains: {} (wanted within [{}, {}]); θ {} → {}",
                    e.show(),
                    num(lo),
                    num(hi),
                    num(theta_start),
                    num(theta_end)
                ),
            )
            .diagnose(follows("the acceptance does not settle at the target although the rule is right at every probe: the check cannot tell which mistake it is")),
        );
        if k == 0 {
            // θ over the last decade of the run: settles when its corrections
            // die out. Over the seeds 1…50 the reference's mean |Δθ/θ| was
            // 0.063 ± 0.039 (1 sd; at most 0.17, a skewed spread): the bound
            // 0.5 is 11 sd away. A rule without the 1/i moves θ by its whole
            // size.
            let n = t[0].theta.len();
            let late_change = mean(
                &t.iter()
                    .map(|c| ((c.theta[n - 1] - c.theta[n - 7]) / c.theta[n - 1]).abs())
                    .collect::<Vec<_>>(),
            );
            checks.push(
                Check::new(
                    "θ settles: over the last decade of mutations it moves by less than 50%",
                    late_change < 0.5,
                    format!("mean |Δθ/θ| over the last decade {}", num(late_change)),
                )
                .diagnose(follows("θ does not settle although the rule is right at every probe: the check cannot tell which mistake it is")),
            );
            traces = t;
        }
    }
    // A target the walk cannot reach (0.95) drives θ onto the floor within
    // a few mutations and keeps it pressed there.
    let pressed = run(adapt, 0.95, &[2_000], 16, g.seed ^ 3)?;
    let lowest = pressed
        .iter()
        .map(|c| c.lowest)
        .fold(
            f64::INFINITY,
            |a, b| if a.is_nan() || b >= a { a } else { b },
        );
    let name = format!(
        "θ stays at or above its floor {FLOOR}, in a run that presses it there (target 0.95)"
    );
    checks.push(if !lowest.is_finite() {
        non_finite(name, "adapt", lowest, "a chain with target 0.95")
    } else {
        let reached = lowest <= FLOOR * (1.0 + 1e-9);
        Check::new(
            name,
            lowest >= FLOOR && reached,
            format!("lowest θ over every step of 16 chains of 2,000 mutations: {}", num(lowest)),
        )
        .diagnose(if lowest < FLOOR {
            follows("θ fell below the floor: keep θ at least `floor`, max(floor, θ + (A − target)/i), the max last")
        } else {
            follows("θ never came down to the floor although the acceptance stays below the target: the check cannot tell which mistake it is")
        })
    });
    // The adapted chain still samples the peak.
    let finals = run(adapt, 0.234, &[20_000], 2_000, g.seed ^ 9)?;
    // ±4σ holds all but 6e-5 of the peak: 0.1 of the 2,000 states expected outside.
    // ±4σ holds all but 6e-5 of the peak: 0.1 of the 2,000 states expected outside.
    let (lo, hi) = (0.5 - 4.0 * SIGMA, 0.5 + 4.0 * SIGMA);
    let mut h = Histogram::new(lo, hi, 20);
    for t in &finals {
        h.add(t.x, 1.0);
    }
    let c = chi_square(&h.weights(), &reference_masses(peak, &h.edges()));
    checks.push(
        Check::new(
            "the adapted chain samples the peak (χ² of 2,000 chains' final states)",
            c.p_value > P_MIN,
            format!(
                "χ² = {:.1} on {} dof, p = {:.3e} (passes above {P_MIN:.0e})",
                c.statistic, c.dof, c.p_value
            ),
        )
        .diagnose(follows("the adapted chain is off its target although the rule is right at every probe: the check cannot tell which mistake it is")),
    );
    if traces.is_empty() {
        return Ok((checks, Vec::new()));
    }
    let x: Vec<f64> = marks.iter().map(|&m| m as f64).collect();
    let mean_at = |f: &dyn Fn(&Trajectory, usize) -> f64| -> Vec<(f64, f64)> {
        (0..marks.len())
            .map(|i| {
                (
                    x[i],
                    mean(&traces.iter().map(|c| f(c, i)).collect::<Vec<_>>()),
                )
            })
            .collect()
    };
    let fig_theta = LineChart::new(
        "θ over the chain (target acceptance 0.234, mean of 16 chains)",
        "mutations",
        "θ (width of the walk)",
    )
    .log_log()
    .line(Line::new("θ", mean_at(&|c, i| c.theta[i])))
    .save(g.dir, "theta")?;
    let fig_acc = LineChart::new(
        "Acceptance since the last checkpoint (mean of 16 chains)",
        "mutations",
        "acceptance",
    )
    .log_x()
    .line(Line::new("acceptance", mean_at(&|c, i| c.recent[i])))
    .hline(0.234, "target 0.234")
    .save(g.dir, "acceptance")?;
    Ok((checks, vec![fig_theta, fig_acc]))
}

/// The common wrong answers.
pub mod wrong {
    fn rate(accepted: u64, i: u64) -> f64 {
        accepted as f64 / i as f64
    }

    /// Adapts the wrong way.
    pub fn wrong_sign(theta: f64, accepted: u64, i: u64, target: f64, floor: f64) -> f64 {
        (theta - (rate(accepted, i) - target) / i as f64).max(floor)
    }

    /// No 1/i: the corrections never die out.
    pub fn no_decay(theta: f64, accepted: u64, i: u64, target: f64, floor: f64) -> f64 {
        (theta + 0.05 * (rate(accepted, i) - target)).max(floor)
    }

    /// `accepted / i` in u64: 0 until every mutation is accepted.
    pub fn integer_division(theta: f64, accepted: u64, i: u64, target: f64, floor: f64) -> f64 {
        let a = (accepted / i) as f64;
        (theta + (a - target) / i as f64).max(floor)
    }

    /// The rejection rate in place of the acceptance rate.
    pub fn rejection_rate(theta: f64, accepted: u64, i: u64, target: f64, floor: f64) -> f64 {
        (theta + ((1.0 - rate(accepted, i)) - target) / i as f64).max(floor)
    }

    /// The floor applied to θ before the correction.
    pub fn floor_first(theta: f64, accepted: u64, i: u64, target: f64, floor: f64) -> f64 {
        theta.max(floor) + (rate(accepted, i) - target) / i as f64
    }

    /// No floor at all.
    pub fn no_floor(theta: f64, accepted: u64, i: u64, target: f64, _floor: f64) -> f64 {
        theta + (rate(accepted, i) - target) / i as f64
    }

    /// The correction divided by the rejections so far: ∞ while every
    /// mutation was accepted.
    pub fn per_rejection(theta: f64, accepted: u64, i: u64, target: f64, floor: f64) -> f64 {
        (theta + (rate(accepted, i) - target) / (i - accepted) as f64).max(floor)
    }

    /// θ scaled by 1 + (A − target)/i: a rule the grader does not know.
    pub fn multiplicative(theta: f64, accepted: u64, i: u64, target: f64, floor: f64) -> f64 {
        (theta * (1.0 + (rate(accepted, i) - target) / i as f64)).max(floor)
    }
}
