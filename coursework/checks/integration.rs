//! Checks of assignment 05, the two estimators of ∫ f·g: both unbiased over
//! many independent runs, on f = f1 and g(x) = 1 + x.

use metro::engine::{Chain, Recorder, run_parallel};
use metro::error::{Error, Result};
use metro::grade::{Check, Grading};
use metro::mutations::uniform_or_walk;
use metro::oned::Interval;
use metro::plot::{Line, LineChart};
use metro::report::num;
use metro::rng::uniform;
use metro::stats::{Estimate, interval};
use metro::targets::f1;

/// The signatures of the solution.
pub type StandardFn = fn(&dyn Fn(f64) -> f64, &dyn Fn(f64) -> f64, &[(f64, f64)]) -> f64;
pub type MetropolisFn = fn(&dyn Fn(f64) -> f64, &[(f64, f64)], f64) -> f64;

fn g(x: f64) -> f64 {
    1.0 + x
}

/// ∫ (x − ½)²(1 + x) dx over [0, 1] = 1/12 + 1/24 (by symmetry about ½).
const TRUTH: f64 = 1.0 / 12.0 + 1.0 / 24.0;
const I_F: f64 = 1.0 / 12.0;
/// What the two classic mistakes converge to. Without 1/p(x_i):
/// ∫ f g p = ∫ d²(d + 1.5)(d + 1) dd over |d| ≤ ½ = 2(1/160 + 1/16) = 0.1375
/// (d = x − ½). Averaging f·g along the chain: E_f[f g]·I(f) = ∫ f² g = 3/160.
const WITHOUT_P: f64 = 0.1375;
const F_TIMES_G: f64 = 3.0 / 160.0;
const RUNS: usize = 400;
const N: usize = 10_000;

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

fn close(e: &Estimate, t: f64) -> bool {
    e.lo <= t && t <= e.hi && (e.value / t - 1.0).abs() < 0.02
}

pub fn grade(
    standard: StandardFn,
    metropolis: MetropolisFn,
    g_: &Grading,
) -> Result<(Vec<Check>, Vec<String>)> {
    let mc: Vec<f64> = run_parallel(RUNS, g_.seed, |_, mut rng| {
        let samples: Vec<(f64, f64)> = (0..N).map(|_| p_sample(uniform(&mut rng))).collect();
        standard(&f1, &g, &samples)
    });
    let target = Interval {
        lo: 0.0,
        hi: 1.0,
        f: f1,
    };
    let chains: Result<Vec<f64>> = run_parallel(RUNS, g_.seed ^ 5, |_, mut rng| {
        let x0 = uniform(&mut rng);
        let mut chain = Chain::new(&target, uniform_or_walk(0.1, 0.0, 1.0, 0.1), x0, rng)
            .map_err(Error::from)?;
        chain.run(1_000, &mut ()).map_err(Error::from)?;
        let mut rec = Records(Vec::with_capacity(2 * N));
        chain.run(N as u64, &mut rec).map_err(Error::from)?;
        Ok(metropolis(&g, &rec.0, I_F))
    })
    .into_iter()
    .collect();
    let chains = chains?;
    let (e_mc, e_met) = (interval::mean(&mc), interval::mean(&chains));
    let (r_mc, r_met) = (e_mc.value / TRUTH, e_met.value / TRUTH);
    let checks = vec![
        Check::new(
            "standard MC is unbiased: the mean of 400 runs covers ∫ f·g",
            close(&e_mc, TRUTH),
            format!("mean estimate {} vs ∫ f·g = {} (ratio {})", e_mc.show(), num(TRUTH), num(r_mc)),
        )
        .diagnose(if (e_mc.value / WITHOUT_P - 1.0).abs() < 0.02 {
            "divide each f(x_i)·g(x_i) by p(x_i): the samples come with density p = ½ + x, not uniformly".to_string()
        } else {
            format!("the mean is {} × the truth: (1/N) Σ f(x_i)·g(x_i)/p(x_i)", num(r_mc))
        }),
        Check::new(
            "the Metropolis estimator is unbiased: the mean of 400 chains covers ∫ f·g",
            close(&e_met, TRUTH),
            format!("mean estimate {} vs ∫ f·g = {} (ratio {})", e_met.show(), num(TRUTH), num(r_met)),
        )
        .diagnose(if (r_met * I_F - 1.0).abs() < 0.02 || (r_met - I_F).abs() < 0.01 {
            "the chain's mean of g estimates E_f[g] = ∫ f·g / I(f): multiply it by I(f) (slide 33)"
        } else if (r_met - 0.5).abs() < 0.02 {
            "divide by the sum of the weights, not the number of records: each step records two weighted samples whose weights add to 1"
        } else if (e_met.value / F_TIMES_G - 1.0).abs() < 0.03 {
            "the chain already samples ∝ f: average g, not f·g"
        } else {
            "(Σ w·g(x) / Σ w) · I(f)"
        }),
    ];
    // The runs' relative errors, sorted: a flat line through 0 when unbiased.
    let sorted = |v: &[f64]| {
        let mut s: Vec<f64> = v.iter().map(|e| e / TRUTH - 1.0).collect();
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
    .line(Line::new("Metropolis, I(f) known", sorted(&chains)))
    .hline(0.0, "unbiased")
    .save(g_.dir, "errors")?;
    Ok((checks, vec![fig]))
}

/// The common wrong answers.
pub mod wrong {
    /// Forgets to divide by p(x_i).
    pub fn without_p(
        f: &dyn Fn(f64) -> f64,
        g: &dyn Fn(f64) -> f64,
        samples: &[(f64, f64)],
    ) -> f64 {
        samples.iter().map(|&(x, _)| f(x) * g(x)).sum::<f64>() / samples.len() as f64
    }

    /// Forgets I(f).
    pub fn without_i_f(g: &dyn Fn(f64) -> f64, records: &[(f64, f64)], _i_f: f64) -> f64 {
        let (s, w) = records
            .iter()
            .fold((0.0, 0.0), |(s, t), &(x, w)| (s + w * g(x), t + w));
        s / w
    }

    /// Divides by the number of records instead of the sum of the weights.
    pub fn per_record(g: &dyn Fn(f64) -> f64, records: &[(f64, f64)], i_f: f64) -> f64 {
        records.iter().map(|&(x, w)| w * g(x)).sum::<f64>() / records.len() as f64 * i_f
    }
}
