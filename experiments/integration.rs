//! Slides 31–33: Metropolis applied to integration. ∫ f g is estimated by
//! (a) standard Monte Carlo, (1/N) Σ f(x_i) g(x_i) / p(x_i) with x_i ~ p
//! (uniform here), and (b) the Metropolis estimator ((1/N) Σ g(x_i)) · I(f)
//! with x_i ~ f / I(f), where I(f) is either known or estimated by standard
//! Monte Carlo with as many samples as the chain has steps.
//!
//! Two pairs show when each wins. With f concentrated and g smooth, plain MC
//! wastes almost every sample where f ≈ 0, while the chain lives where f is
//! and only has to average a nearly constant g. With f smooth and g
//! concentrated, sampling f does not help find g's peak, and the chain's
//! correlated, costlier steps lose to independent uniform samples.

use std::time::Instant;

use serde::{Deserialize, Serialize};

use metro::engine::{Chain, run_parallel};
use metro::error::{Error, Result, ensure};
use metro::estimators::{MeanOf, monte_carlo, resampled_start, rmse_curve, uniform_draw};
use metro::experiment::{Ctx, Experiment, Validate};
use metro::mutations::{Mixture, Step1D};
use metro::oned::Interval;
use metro::plot::{Corner, Line, LineChart};
use metro::quadrature::integrate_with_hints;
use metro::report::{Report, num};
use metro::stats::{ErrorCurve, ErrorPoint, checkpoints};
use metro::targets::f1;

pub struct Integration;

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Params {
    /// Width σ of the concentrated function of each pair (a Gaussian bump).
    pub sigma: f64,
    /// Centre of f's bump in the pair "f concentrated, g smooth".
    pub f_center: f64,
    /// Centre of g's bump in the pair "f smooth, g concentrated".
    pub g_center: f64,
    /// Probability of mutate1 (an entirely new x) in each chain step.
    pub p_uniform: f64,
    /// Smallest step of the exponential mutation (slide 44).
    pub exp_rmin: f64,
    /// Largest step of the exponential mutation.
    pub exp_rmax: f64,
    /// Candidates of the chain's resampled start (slide 37).
    pub start_candidates: usize,
    /// Independent runs whose errors give the RMSE.
    pub runs: usize,
    /// Samples (chain steps) of each run.
    pub samples: u64,
}

impl Validate for Params {
    fn validate(&self) -> Result<()> {
        ensure(self.sigma > 0.0 && self.sigma <= 0.2, || {
            format!("sigma must be in (0, 0.2], got {}", self.sigma)
        })?;
        for (key, c) in [("f_center", self.f_center), ("g_center", self.g_center)] {
            ensure((0.0..=1.0).contains(&c), || {
                format!("{key} must be in [0, 1], got {c}")
            })?;
        }
        ensure((0.0..=1.0).contains(&self.p_uniform), || {
            format!("p_uniform must be in [0, 1], got {}", self.p_uniform)
        })?;
        ensure(
            self.exp_rmin > 0.0 && self.exp_rmin <= self.exp_rmax && self.exp_rmax <= 1.0,
            || {
                format!(
                    "need 0 < exp_rmin <= exp_rmax <= 1, got {} and {}",
                    self.exp_rmin, self.exp_rmax
                )
            },
        )?;
        ensure((1..=1_000_000).contains(&self.start_candidates), || {
            format!(
                "start_candidates must be in 1..=1e6, got {}",
                self.start_candidates
            )
        })?;
        ensure(self.runs >= 4, || {
            format!("runs must be >= 4, got {}", self.runs)
        })?;
        ensure((1000..=1_000_000_000).contains(&self.samples), || {
            format!("samples must be in 1000..=1e9, got {}", self.samples)
        })
    }
}

/// A Gaussian bump of width σ at c, peak 1.
#[inline(always)]
fn bump(x: f64, c: f64, sigma: f64) -> f64 {
    let t = (x - c) / sigma;
    (-0.5 * t * t).exp()
}

/// The three estimators' RMSE curves for one pair.
struct PairResult {
    name: String,
    truth: f64,
    i_f: f64,
    curves: Vec<(&'static str, ErrorCurve)>,
    acceptance: f64,
}

const MC: &str = "standard MC, x ~ uniform";
const MET_KNOWN: &str = "Metropolis, I(f) known";
const MET_EST: &str = "Metropolis, I(f) by standard MC";

/// Runs of all three estimators on ∫ f g over [0, 1]; `hints` are where f
/// or g are narrow (for the quadrature of the truth).
fn run_pair<F, G>(
    name: &str,
    f: F,
    g: G,
    hints: &[f64],
    p: &Params,
    marks: &[u64],
    seed: u64,
) -> Result<PairResult>
where
    F: Fn(f64) -> f64 + Copy + Sync,
    G: Fn(f64) -> f64 + Copy + Sync,
{
    let tol = Default::default();
    let truth = integrate_with_hints(|x| f(x) * g(x), 0.0, 1.0, hints, tol).value;
    let i_f = integrate_with_hints(f, 0.0, 1.0, hints, tol).value;
    let target = Interval {
        lo: 0.0,
        hi: 1.0,
        f,
    };
    let mutation = Mixture::new(vec![
        (p.p_uniform, Step1D::uniform(0.0, 1.0)),
        (1.0 - p.p_uniform, Step1D::exp(p.exp_rmin, p.exp_rmax)),
    ])
    .map_err(Error::failed)?;
    let draw = uniform_draw(0.0, 1.0);
    type Run = (Vec<ErrorPoint>, Vec<ErrorPoint>, Vec<ErrorPoint>, f64);
    let runs = run_parallel(p.runs, seed, |_, mut rng| -> Result<Run> {
        let mc = monte_carlo(marks, &mut rng, |x: &f64| f(*x) * g(*x), draw);
        let i_hat = monte_carlo(marks, &mut rng, |x: &f64| f(*x), draw);
        let t = Instant::now();
        let start = resampled_start(&target, p.start_candidates, &mut rng, draw)?;
        let t_start = t.elapsed().as_secs_f64();
        let mut chain = Chain::new(&target, mutation.clone(), start.x0, rng)?;
        let mut mean = MeanOf::new(|x: &f64| g(*x));
        let chain_pts = chain.run_checkpoints(marks, &mut mean, |m| m.mean())?;
        let known = chain_pts
            .iter()
            .map(|c| ErrorPoint {
                error: i_f * c.error,
                seconds: t_start + c.seconds,
                ..*c
            })
            .collect();
        let estimated = chain_pts
            .iter()
            .zip(&i_hat)
            .map(|(c, i)| ErrorPoint {
                error: i.error * c.error,
                seconds: t_start + c.seconds + i.seconds,
                ..*c
            })
            .collect();
        Ok((mc, known, estimated, chain.stats.rate()))
    });
    let (mut mc, mut known, mut est, mut acc) = (vec![], vec![], vec![], 0.0);
    for r in runs {
        let (a, b, c, rate) = r?;
        mc.push(a);
        known.push(b);
        est.push(c);
        acc += rate / p.runs as f64;
    }
    Ok(PairResult {
        name: name.to_string(),
        truth,
        i_f,
        curves: vec![
            (MC, rmse_curve(&mc, truth)),
            (MET_KNOWN, rmse_curve(&known, truth)),
            (MET_EST, rmse_curve(&est, truth)),
        ],
        acceptance: acc,
    })
}

/// Least-squares slope of ln RMSE against ln N over the points with N >=
/// `from`.
fn slope(c: &ErrorCurve, from: u64) -> f64 {
    let pts: Vec<(f64, f64)> = c
        .points
        .iter()
        .filter(|p| p.steps >= from && p.error > 0.0)
        .map(|p| ((p.steps as f64).ln(), p.error.ln()))
        .collect();
    let n = pts.len() as f64;
    let (mx, my) = (
        pts.iter().map(|p| p.0).sum::<f64>() / n,
        pts.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx) * (p.0 - mx)).sum();
    sxy / sxx
}

impl Experiment for Integration {
    const NAME: &'static str = "integration";
    const SLIDES: &'static str = "31–33";
    const SUMMARY: &'static str = "∫f·g by standard Monte Carlo vs the Metropolis estimator (1/N Σ g)·I(f), with I(f) known or estimated: RMSE vs run time for concentrated f / smooth g and the opposite";
    type Params = Params;

    fn params(quick: bool) -> Params {
        Params {
            sigma: 0.01,
            f_center: 0.3,
            g_center: 0.8,
            p_uniform: 0.1,
            exp_rmin: 1e-4,
            exp_rmax: 0.3,
            start_candidates: 64,
            runs: if quick { 16 } else { 64 },
            samples: if quick { 300_000 } else { 10_000_000 },
        }
    }

    fn run(p: &Params, ctx: &Ctx, report: &mut Report) -> Result<()> {
        let marks = checkpoints(100, p.samples, 4);
        let bar = ctx.progress(2, Self::NAME);
        let (s, fc, gc) = (p.sigma, p.f_center, p.g_center);
        let a = run_pair(
            "f concentrated, g smooth",
            move |x| bump(x, fc, s),
            |x| 1.0 + x,
            &[fc],
            p,
            &marks,
            ctx.seed_for("pair concentrated f"),
        )?;
        bar.inc(1);
        let b = run_pair(
            "f smooth, g concentrated",
            f1,
            move |x| bump(x, gc, s),
            &[gc],
            p,
            &marks,
            ctx.seed_for("pair concentrated g"),
        )?;
        bar.finish_and_clear();
        let pairs = [a, b];

        // --- Figures: relative RMSE, so both pairs read on one scale.
        let mut figs = Vec::new();
        for (k, pr) in pairs.iter().enumerate() {
            let mut vs_time = LineChart::new(
                format!("{}: RMSE vs run time ({} runs)", pr.name, p.runs),
                "run time of one run (s, median over runs)",
                "relative RMSE  RMSE / ∫f·g",
            )
            .log_log()
            .legend_at(Corner::LowerLeft);
            let mut vs_n = LineChart::new(
                format!("{}: RMSE vs samples ({} runs)", pr.name, p.runs),
                "samples N (chain steps)",
                "relative RMSE  RMSE / ∫f·g",
            )
            .log_log()
            .legend_at(Corner::LowerLeft);
            for (est, c) in &pr.curves {
                let rel = |pts: Vec<(f64, f64)>| -> Vec<(f64, f64)> {
                    pts.into_iter().map(|(x, y)| (x, y / pr.truth)).collect()
                };
                vs_time = vs_time.line(Line::new(*est, rel(c.vs_time())));
                vs_n = vs_n.line(Line::new(*est, rel(c.vs_steps())));
                report.series(&format!("error_vs_time:{}:{est}", pr.name), &c.vs_time());
                report.series(
                    &format!("error_vs_samples:{}:{est}", pr.name),
                    &c.vs_steps(),
                );
            }
            figs.push((
                vs_time.save(report.dir(), &format!("rmse_vs_time_{k}"))?,
                vs_n.save(report.dir(), &format!("rmse_vs_samples_{k}"))?,
            ));
        }

        // --- Numbers.
        report.text(&format!(
            "Domain [0, 1]. Pair 1: f(x) = exp(−(x − {fc})²/(2σ²)), g(x) = 1 + x. Pair 2: f = f1 = (x − 0.5)², \
             g(x) = exp(−(x − {gc})²/(2σ²)); σ = {s}. Standard MC draws x uniformly. The chain mixes mutate1 \
             (probability {pu}) with the exponential mutation of slide 44 (r from {rmin} to {rmax}), starts from \
             a resampled x0 ({n0} candidates, slide 37) and records expected values. \"I(f) by standard MC\" \
             multiplies the chain's mean of g by (1/N) Σ f(y_j)/p(y_j) over N more uniform samples; its run \
             time includes them. The truth and I(f) come from adaptive quadrature. RMSE over {runs} \
             independent runs; run time is the median over runs.",
            pu = p.p_uniform,
            rmin = p.exp_rmin,
            rmax = p.exp_rmax,
            n0 = p.start_candidates,
            runs = p.runs
        ));
        for (pr, (ft, fnn)) in pairs.iter().zip(&figs) {
            report.heading(&pr.name);
            report.figures_side_by_side(&[
                (ft.clone(), "relative RMSE vs run time".into()),
                (fnn.clone(), "relative RMSE vs samples".into()),
            ]);
            let from = p.samples / 100;
            let rows: Vec<Vec<String>> = pr
                .curves
                .iter()
                .map(|(est, c)| {
                    let last = c.last();
                    vec![
                        est.to_string(),
                        num(last.error / pr.truth),
                        num(last.seconds),
                        num(last.error * last.error * last.seconds / (pr.truth * pr.truth)),
                        num(slope(c, from)),
                    ]
                })
                .collect();
            report.table(
                &[
                    "estimator",
                    &format!("relative RMSE at N = {}", p.samples),
                    "run time (s)",
                    "relative MSE × time (lower is better)",
                    &format!("slope of ln RMSE vs ln N from N = {from}"),
                ],
                &rows,
            );
            report.text(&format!(
                "∫f·g = {}, I(f) = {}, chain acceptance {}.",
                num(pr.truth),
                num(pr.i_f),
                num(pr.acceptance)
            ));
            report.result(
                &pr.name,
                serde_json::json!({
                    "truth": pr.truth,
                    "i_f": pr.i_f,
                    "acceptance": pr.acceptance,
                    "final": pr.curves.iter().map(|(e, c)| (e.to_string(), c.last())).collect::<std::collections::BTreeMap<_, _>>(),
                }),
            );
        }

        // --- Verdicts: who reaches whose final error first.
        let curve = |pr: &PairResult, est: &str| -> ErrorCurve {
            pr.curves
                .iter()
                .find(|(e, _)| *e == est)
                .map(|(_, c)| c.clone())
                .expect("estimator")
        };
        let race = |pr: &PairResult, winner: &str, loser: &str| -> (bool, String) {
            let (w, l) = (curve(pr, winner), curve(pr, loser));
            let goal = l.last().error;
            match w.time_to_reach(goal) {
                Some(t) => (
                    t < l.last().seconds,
                    format!(
                        "{winner} reaches {loser}'s final relative RMSE {} after {} s, vs {} s ({}× sooner)",
                        num(goal / pr.truth),
                        num(t),
                        num(l.last().seconds),
                        num(l.last().seconds / t)
                    ),
                ),
                None => (
                    false,
                    format!(
                        "{winner} never reaches {loser}'s final relative RMSE {} (its own: {})",
                        num(goal / pr.truth),
                        num(w.last().error / pr.truth)
                    ),
                ),
            }
        };
        let (holds, ev) = race(&pairs[0], MET_KNOWN, MC);
        report.timed_claim(
            "With f concentrated and g smooth, the Metropolis estimator with known I(f) beats standard MC in run time (slide 33)",
            holds,
            ev,
        );
        let (holds, ev) = race(&pairs[1], MC, MET_KNOWN);
        report.timed_claim(
            "With f smooth and g concentrated the opposite holds: standard MC beats the Metropolis estimator, even with I(f) known",
            holds,
            ev,
        );
        // Per sample the two have about the same error, so who "reaches"
        // whose final error first is a coin toss; efficiency is not.
        let eff = |c: &ErrorCurve| {
            let l = c.last();
            l.error * l.error * l.seconds
        };
        let (mc, est) = (curve(&pairs[0], MC), curve(&pairs[0], MET_EST));
        report.timed_claim(
            "The Metropolis estimator needs I(f): estimated by standard MC, it inherits MC's error and loses to plain MC on the concentrated f (higher MSE × run time)",
            eff(&est) > eff(&mc),
            format!(
                "at N = {}: relative RMSE {} vs {} for standard MC, in {} s vs {} s; MSE × time {}× standard MC's",
                p.samples,
                num(est.last().error / pairs[0].truth),
                num(mc.last().error / pairs[0].truth),
                num(est.last().seconds),
                num(mc.last().seconds),
                num(eff(&est) / eff(&mc))
            ),
        );
        let from = p.samples / 100;
        let slopes: Vec<(String, f64)> = pairs
            .iter()
            .flat_map(|pr| {
                pr.curves
                    .iter()
                    .map(move |(e, c)| (format!("{} / {e}", pr.name), slope(c, from)))
            })
            .collect();
        report.claim(
            "Every estimator converges as N^(−1/2): fitted slopes of ln RMSE vs ln N over the last two decades are within −0.5 ± 0.1",
            slopes.iter().all(|(_, s)| (s + 0.5).abs() <= 0.1),
            slopes
                .iter()
                .map(|(n, s)| format!("{n}: {s:.3}"))
                .collect::<Vec<_>>()
                .join("; "),
        );
        Ok(())
    }
}
