//! Checks of assignment 05, the two estimators of ∫ f·g: both unbiased over
//! many independent runs, on an f and a g with no symmetry a wrong estimator
//! could hide behind.
//!
//! f(x) = (x − ¼)² and g(x) = e^(2x) on [0, 1]: f is asymmetric, g is not
//! linear, so E_f[g] is no simple multiple of anything (a symmetric f and a
//! linear g made a constant times I(f), or an estimator ignoring the weights,
//! come out exact).
//!
//! Each run's estimate is also compared with what the known mistakes give on
//! the very same samples or records: a match to 1e-9 names the mistake, and
//! fails the check even where the bias is too small for 400 runs to see.
//!
//! Mistake classes, each caught by a wrong answer in `wrong` (tests/coursework.rs):
//! - **standard MC**: 1/p forgotten (`without_p`); × p instead of ÷ p
//!   (`times_p`); a sum, not a mean (`sum_not_mean`); f forgotten (`without_f`).
//! - **Metropolis**: I(f) forgotten (`without_i_f`); divided by I(f)
//!   (`divided_by_i_f`); divided by the number of records (`per_record`);
//!   the weights ignored (`ignores_weights`); only the proposals' records
//!   (`proposals_only`); a fixed multiple of I(f) (`fixed_multiple`).
//!   Dividing by the number of steps, which equals Σ w, passes
//!   (`per_step`, accepted).

use metro::engine::{Chain, Recorder, run_parallel};
use metro::error::{Error, Result};
use metro::grade::{Check, Grading};
use metro::mutations::uniform_or_walk;
use metro::oned::Interval;
use metro::plot::{Line, LineChart};
use metro::quadrature::{Tolerance, integrate};
use metro::report::num;
use metro::rng::uniform;

use crate::common::{MeanSe, Z, non_finite};

/// The signatures of the solution.
pub type StandardFn = fn(&dyn Fn(f64) -> f64, &dyn Fn(f64) -> f64, &[(f64, f64)]) -> f64;
pub type MetropolisFn = fn(&dyn Fn(f64) -> f64, &[(f64, f64)], f64) -> f64;

fn f(x: f64) -> f64 {
    (x - 0.25).powi(2)
}
fn g(x: f64) -> f64 {
    (2.0 * x).exp()
}
/// I(f) = ∫₀¹ (x − ¼)² dx = (¾³ + ¼³)/3.
const I_F: f64 = (0.75 * 0.75 * 0.75 + 0.25 * 0.25 * 0.25) / 3.0;
const RUNS: usize = 400;
const N: usize = 10_000;
/// Agreement of an estimate with a formula evaluated on the same data: far
/// below any mistake's difference, far above summation-order rounding.
const SAME: f64 = 1e-9;

/// The proposal density of standard MC: p(x) = ½ + x on [0, 1], sampled by
/// the inverse of its CDF x/2 + x²/2.
fn p_sample(u: f64) -> (f64, f64) {
    let x = -0.5 + (0.25 + 2.0 * u).sqrt();
    (x, 0.5 + x)
}

/// Every (x, w) of slide 15's recording.
struct Records(Vec<(f64, f64)>);

impl Recorder<f64> for Records {
    fn record(&mut self, x: &f64, w: f64) {
        self.0.push((*x, w));
    }
}

/// A known estimator: what it is called, what it computes, and (None for
/// the right one) what to tell a student whose estimates match it.
struct Formula<D: ?Sized> {
    compute: fn(&D) -> f64,
    mistake: Option<&'static str>,
}

type Samples = [(f64, f64)];

const STANDARD: &[Formula<Samples>] = &[
    Formula {
        compute: |s| s.iter().map(|&(x, p)| f(x) * g(x) / p).sum::<f64>() / s.len() as f64,
        mistake: None,
    },
    Formula {
        compute: |s| s.iter().map(|&(x, _)| f(x) * g(x)).sum::<f64>() / s.len() as f64,
        mistake: Some(
            "divide each f(x_i)·g(x_i) by p(x_i): the samples come with density p = ½ + x, not uniformly",
        ),
    },
    Formula {
        compute: |s| s.iter().map(|&(x, p)| f(x) * g(x) * p).sum::<f64>() / s.len() as f64,
        mistake: Some("multiplies by p(x_i): divide by it, (1/N) Σ f(x_i)·g(x_i)/p(x_i)"),
    },
    Formula {
        compute: |s| s.iter().map(|&(x, p)| f(x) * g(x) / p).sum::<f64>(),
        mistake: Some("a sum, not a mean: divide Σ f(x_i)·g(x_i)/p(x_i) by N"),
    },
    Formula {
        compute: |s| s.iter().map(|&(x, p)| g(x) / p).sum::<f64>() / s.len() as f64,
        mistake: Some("f is missing: the integrand is f·g, (1/N) Σ f(x_i)·g(x_i)/p(x_i)"),
    },
];

/// The chain's records, as pairs: (x, 1 − a) then (x′, a) per step.
type Recs = [(f64, f64)];

fn weighted(r: &Recs, keep: impl Fn(usize) -> bool) -> f64 {
    let (s, w) = r
        .iter()
        .enumerate()
        .filter(|(k, _)| keep(*k))
        .fold((0.0, 0.0), |(s, t), (_, &(x, w))| (s + w * g(x), t + w));
    s / w
}

const METROPOLIS: &[Formula<Recs>] = &[
    Formula {
        compute: |r| weighted(r, |_| true) * I_F,
        mistake: None,
    },
    Formula {
        compute: |r| weighted(r, |_| true),
        mistake: Some(
            "the chain's mean of g estimates E_f[g] = ∫ f·g / I(f): multiply it by I(f) (slide 33)",
        ),
    },
    Formula {
        compute: |r| weighted(r, |_| true) / I_F,
        mistake: Some(
            "divides by I(f): the chain's mean of g is ∫ f·g / I(f), so multiply by I(f)",
        ),
    },
    Formula {
        compute: |r| r.iter().map(|&(x, w)| w * g(x)).sum::<f64>() / r.len() as f64 * I_F,
        mistake: Some(
            "divide by the sum of the weights, not the number of records: each step records two weighted samples whose weights add to 1",
        ),
    },
    Formula {
        compute: |r| r.iter().map(|&(x, _)| g(x)).sum::<f64>() / r.len() as f64 * I_F,
        mistake: Some(
            "the weights are ignored: every record counts with its weight w, (Σ w·g(x) / Σ w) · I(f); a rejected proposal's record has a small w",
        ),
    },
    Formula {
        compute: |r| weighted(r, |k| k % 2 == 1) * I_F,
        mistake: Some(
            "only the proposals' records (x′ with a) are used: slide 15 also records the current x with 1 − a, and without it the estimate leans to where proposals are accepted",
        ),
    },
];

/// Each formula's value on one run's data.
fn evaluate<D: ?Sized>(formulas: &[Formula<D>], data: &D) -> Vec<f64> {
    formulas.iter().map(|fm| (fm.compute)(data)).collect()
}

/// The mistake every run's estimate matches, if any (and not the right
/// formula too), from each run's (estimate, formula values).
fn matched<D: ?Sized>(formulas: &[Formula<D>], runs: &[(f64, Vec<f64>)]) -> Option<&'static str> {
    let agrees = |k: usize| {
        runs.iter()
            .all(|(e, v)| (v[k] - e).abs() <= SAME * e.abs().max(1e-300))
    };
    let hits: Vec<usize> = (0..formulas.len()).filter(|&k| agrees(k)).collect();
    if hits.iter().any(|&k| formulas[k].mistake.is_none()) {
        return None;
    }
    hits.iter().find_map(|&k| formulas[k].mistake)
}

/// The check of one estimator from its runs.
fn judge(
    name: &str,
    what: &str,
    estimates: &[f64],
    truth: f64,
    mistake: Option<&str>,
    formula: &str,
) -> Check {
    let e = match MeanSe::of(estimates) {
        Ok(e) => e,
        Err(k) => return non_finite(name, what, estimates[k], &format!("run {k}")),
    };
    let same = estimates.iter().all(|&v| v == estimates[0]);
    // The mean of 400 runs: its standard error is 0.06% (standard MC) and
    // 0.1% (Metropolis) of the truth for the right estimators, so Z of them
    // is ±0.3% and ±0.5%; a run set four times noisier than that could not
    // resolve 2%, and says so rather than pass.
    let precise = e.se <= 0.004 * truth.abs();
    let ok = e.covers(truth) && precise && mistake.is_none() && !same;
    let ratio = e.mean / truth;
    Check::new(
        name,
        ok,
        format!("mean estimate {} (ratio {})", e.show(truth), num(ratio)),
    )
    .diagnose(if let Some(m) = mistake {
        format!("your estimates equal, run by run, what this mistake gives: {m}")
    } else if same {
        format!(
            "every run gives the same {}: the estimate must come from the run's samples, not a constant (a fixed multiple of I(f)?)",
            num(estimates[0])
        )
    } else if !precise {
        format!(
            "the runs scatter too much to judge (standard error {} of the truth): the check cannot tell whether this is a mistake; {formula}",
            num(e.se / truth)
        )
    } else {
        format!(
            "the mean is {} × the truth, {:.1} standard errors off: the check cannot tell which mistake this is; {formula}",
            num(ratio),
            e.z(truth)
        )
    })
}

pub fn grade(
    standard: StandardFn,
    metropolis: MetropolisFn,
    g_: &Grading,
) -> Result<(Vec<Check>, Vec<String>)> {
    let truth = integrate(|x| f(x) * g(x), 0.0, 1.0, Tolerance::default()).value;
    // Each run keeps its estimate and the known formulas' values on its data.
    let runs: Vec<(f64, Vec<f64>)> = run_parallel(RUNS, g_.seed, |_, mut rng| {
        let samples: Vec<(f64, f64)> = (0..N).map(|_| p_sample(uniform(&mut rng))).collect();
        (
            standard(&f, &g, &samples),
            evaluate(STANDARD, samples.as_slice()),
        )
    });
    let target = Interval {
        lo: 0.0,
        hi: 1.0,
        f,
    };
    let chains: Result<Vec<(f64, Vec<f64>)>> = run_parallel(RUNS, g_.seed ^ 5, |_, mut rng| {
        let x0 = uniform(&mut rng);
        let mut chain = Chain::new(
            &target,
            uniform_or_walk(0.1, 0.0, 1.0, 0.1).expect("slide 27's mix"),
            x0,
            rng,
        )
        .map_err(Error::from)?;
        chain.run(1_000, &mut ()).map_err(Error::from)?;
        let mut rec = Records(Vec::with_capacity(2 * N));
        chain.run(N as u64, &mut rec).map_err(Error::from)?;
        Ok((
            metropolis(&g, &rec.0, I_F),
            evaluate(METROPOLIS, rec.0.as_slice()),
        ))
    })
    .into_iter()
    .collect();
    let chains = chains?;
    let mc: Vec<f64> = runs.iter().map(|r| r.0).collect();
    let met: Vec<f64> = chains.iter().map(|r| r.0).collect();
    let (mc_mistake, met_mistake) = (matched(STANDARD, &runs), matched(METROPOLIS, &chains));
    let checks = vec![
        judge(
            &format!(
                "standard MC is unbiased: the mean of {RUNS} runs covers ∫ f·g within {Z} s.e."
            ),
            "standard_mc",
            &mc,
            truth,
            mc_mistake,
            "(1/N) Σ f(x_i)·g(x_i)/p(x_i)",
        ),
        judge(
            &format!(
                "the Metropolis estimator is unbiased: the mean of {RUNS} chains covers ∫ f·g within {Z} s.e."
            ),
            "metropolis",
            &met,
            truth,
            met_mistake,
            "(Σ w·g(x) / Σ w) · I(f)",
        ),
    ];
    // The runs' relative errors, sorted: a flat line through 0 when unbiased.
    let sorted = |v: &[f64]| {
        let mut s: Vec<f64> = v
            .iter()
            .filter(|e| e.is_finite())
            .map(|e| e / truth - 1.0)
            .collect();
        s.sort_by(f64::total_cmp);
        s.iter()
            .enumerate()
            .map(|(i, &e)| ((i as f64 + 0.5) / s.len() as f64, e))
            .collect::<Vec<_>>()
    };
    let fig = LineChart::new(
        "Relative error of each run, sorted (0 = the truth)",
        "fraction of the runs",
        "estimate / ∫f·g − 1",
    )
    .line(Line::new("standard MC, x ~ ½ + x", sorted(&mc)))
    .line(Line::new("Metropolis, I(f) known", sorted(&met)))
    .hline(0.0, "unbiased")
    .save(g_.dir, "errors")?;
    Ok((checks, vec![fig]))
}

/// The common wrong answers, and correct ones written differently.
pub mod wrong {
    type Fx<'a> = &'a dyn Fn(f64) -> f64;

    /// Forgets to divide by p(x_i).
    pub fn without_p(f: Fx, g: Fx, samples: &[(f64, f64)]) -> f64 {
        samples.iter().map(|&(x, _)| f(x) * g(x)).sum::<f64>() / samples.len() as f64
    }

    /// Multiplies by p(x_i).
    pub fn times_p(f: Fx, g: Fx, samples: &[(f64, f64)]) -> f64 {
        samples.iter().map(|&(x, p)| f(x) * g(x) * p).sum::<f64>() / samples.len() as f64
    }

    /// Σ, not the mean.
    pub fn sum_not_mean(f: Fx, g: Fx, samples: &[(f64, f64)]) -> f64 {
        samples.iter().map(|&(x, p)| f(x) * g(x) / p).sum::<f64>()
    }

    /// g/p: f forgotten.
    pub fn without_f(_f: Fx, g: Fx, samples: &[(f64, f64)]) -> f64 {
        samples.iter().map(|&(x, p)| g(x) / p).sum::<f64>() / samples.len() as f64
    }

    fn weighted(g: Fx, records: &[(f64, f64)]) -> f64 {
        let (s, w) = records
            .iter()
            .fold((0.0, 0.0), |(s, t), &(x, w)| (s + w * g(x), t + w));
        s / w
    }

    /// Forgets I(f).
    pub fn without_i_f(g: Fx, records: &[(f64, f64)], _i_f: f64) -> f64 {
        weighted(g, records)
    }

    /// Divides by I(f).
    pub fn divided_by_i_f(g: Fx, records: &[(f64, f64)], i_f: f64) -> f64 {
        weighted(g, records) / i_f
    }

    /// Divides by the number of records instead of the sum of the weights.
    pub fn per_record(g: Fx, records: &[(f64, f64)], i_f: f64) -> f64 {
        records.iter().map(|&(x, w)| w * g(x)).sum::<f64>() / records.len() as f64 * i_f
    }

    /// Every record counted once, whatever its weight.
    pub fn ignores_weights(g: Fx, records: &[(f64, f64)], i_f: f64) -> f64 {
        records.iter().map(|&(x, _)| g(x)).sum::<f64>() / records.len() as f64 * i_f
    }

    /// Only the records of the proposals, x′ with a.
    pub fn proposals_only(g: Fx, records: &[(f64, f64)], i_f: f64) -> f64 {
        weighted(
            g,
            &records
                .iter()
                .skip(1)
                .step_by(2)
                .copied()
                .collect::<Vec<_>>(),
        ) * i_f
    }

    /// The answer a symmetric f and a linear g let through: 1.5·I(f).
    pub fn fixed_multiple(_g: Fx, _records: &[(f64, f64)], i_f: f64) -> f64 {
        1.5 * i_f
    }

    /// Correct: Σ w = the number of steps, since each step's weights add to 1.
    pub fn per_step(g: Fx, records: &[(f64, f64)], i_f: f64) -> f64 {
        let steps = (records.len() / 2) as f64;
        records.iter().map(|&(x, w)| w * g(x)).sum::<f64>() / steps * i_f
    }
}
