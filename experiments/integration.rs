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
//! correlated, costlier steps lose to independent uniform samples. Who wins
//! at equal time is decided by efficiency, 1/(MSE·t).
//!
//! The estimators share each run's generator and are timed within the run,
//! in an order rotated from run to run (standard MC, I(f)'s estimate and
//! the chain each go first in every third run), so that no estimator is
//! always timed first; each part's numbers do not depend on the order.

use std::time::Instant;

use serde::{Deserialize, Serialize};

use metro::curve::{
    CurvePoint, ErrorPoint, Runs, checkpoints, off_regime, paired_efficiency_ratio, since,
    vs_steps, vs_time,
};
use metro::engine::{Chain, run_parallel};
use metro::error::{Error, Result};
use metro::estimators::{MeanOf, Running, monte_carlo, resampled_start, uniform_draw};
use metro::experiment::{Ctx, Experiment, RunOf};
use metro::mutations::{Mixture, Step1D};
use metro::oned::Interval;
use metro::params::{in_range, left_open, probability};
use metro::plot::{Corner, Line, LineChart};
use metro::quadrature::integrate_with_hints;
use metro::report::{Report, num};
use metro::rng::Generator;
use metro::stats::interval::Estimate;
use metro::targets::f1;
use metro::verdict::{Claim, Parts};

metro::params! {
    /// Parameters of `integration`.
    pub struct Params (quick) {
        /// Width σ of the concentrated function of each pair (a Gaussian bump).
        sigma: f64 = 0.01, left_open(0.0, 0.2);
        /// Centre of f's bump in the pair "f concentrated, g smooth".
        f_center: f64 = 0.3, in_range(0.0, 1.0);
        /// Centre of g's bump in the pair "f smooth, g concentrated".
        g_center: f64 = 0.8, in_range(0.0, 1.0);
        /// Probability of mutate1 (an entirely new x) in each chain step.
        p_uniform: f64 = 0.1, probability();
        /// Smallest step of the exponential mutation (slide 44).
        exp_rmin: f64 = 1e-4, left_open(0.0, 1.0);
        /// Largest step of the exponential mutation.
        exp_rmax: f64 = 0.3, left_open(0.0, 1.0);
        /// Candidates of the chain's resampled start (slide 37).
        start_candidates: usize = 64, in_range(1, 1_000_000);
        /// Independent runs whose errors give the RMSE.
        runs: usize = if quick { 16 } else { 48 }, in_range(4, 100_000);
        /// Samples (chain steps) of each run.
        samples: u64 = if quick { 300_000 } else { 3_000_000 }, in_range(1_000, 1_000_000_000);
    }
    check(p) {
        if p.exp_rmin > p.exp_rmax {
            return Err(format!(
                "exp_rmin must be <= exp_rmax = {}, got {}",
                p.exp_rmax, p.exp_rmin
            ));
        }
        Ok(())
    }
}

/// A Gaussian bump of width σ at c, peak 1.
#[inline(always)]
fn bump(x: f64, c: f64, sigma: f64) -> f64 {
    let t = (x - c) / sigma;
    (-0.5 * t * t).exp()
}

/// The three estimators.
pub const ESTIMATORS: [&str; 3] = [
    "standard MC, x ~ uniform",
    "Metropolis, I(f) known",
    "Metropolis, I(f) by standard MC",
];
const MC: usize = 0;
const KNOWN: usize = 1;
const EST: usize = 2;

/// One run of the three estimators at every checkpoint.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PairRun {
    pub estimates: [Vec<Running>; 3],
    pub acceptance: f64,
}

/// One pair (f, g): the truths and every run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Pair {
    pub name: String,
    /// ∫ f g and I(f) by adaptive quadrature.
    pub truth: f64,
    pub i_f: f64,
    pub runs: Vec<PairRun>,
}

impl Pair {
    /// Each run's relative error |estimate − truth| / truth of estimator `k`.
    pub fn errors(&self, k: usize) -> Runs {
        Runs::new(
            self.runs
                .iter()
                .map(|r| {
                    r.estimates[k]
                        .iter()
                        .map(|e| ErrorPoint {
                            steps: e.steps,
                            seconds: e.seconds,
                            error: ((e.estimate - self.truth) / self.truth).abs(),
                        })
                        .collect()
                })
                .collect(),
        )
    }
}

/// Everything `integration` measured.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Measurements {
    /// "f concentrated, g smooth", then "f smooth, g concentrated".
    pub pairs: Vec<Pair>,
}

pub struct Integration;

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
) -> Result<Pair>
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
        (p.p_uniform, Step1D::uniform(0.0, 1.0)?),
        (1.0 - p.p_uniform, Step1D::exp(p.exp_rmin, p.exp_rmax)?),
    ])
    .map_err(Error::failed)?;
    let draw = uniform_draw(0.0, 1.0);
    let n = marks.iter().copied().max().unwrap_or(0);
    let runs = run_parallel(p.runs, seed, |k, rng| -> Result<PairRun> {
        // A run's three parts take their numbers from its generator in one
        // sequence: standard MC's N uniform samples, then the N of I(f)'s
        // estimate, then the chain's start and steps. Each part starts where
        // that sequence puts it, reached by drawing the numbers before it
        // untimed, so the parts can run in any order and keep their numbers:
        // run k starts with part k mod 3, so that none is always timed first.
        let mut rng_mc = rng;
        let mut rng_if = skipped(&rng_mc, n, draw);
        let mut rng_chain = Some(skipped(&rng_if, n, draw));
        let (mut mc, mut i_hat, mut chain_run) = (None, None, None);
        for j in 0..3 {
            match (k + j) % 3 {
                0 => {
                    mc = Some(monte_carlo(
                        marks,
                        &mut rng_mc,
                        |x: &f64| f(*x) * g(*x),
                        draw,
                    ))
                }
                1 => i_hat = Some(monte_carlo(marks, &mut rng_if, |x: &f64| f(*x), draw)),
                _ => {
                    let mut rng = rng_chain.take().expect("the chain runs once");
                    let t = Instant::now();
                    let start = resampled_start(&target, p.start_candidates, &mut rng, draw)?;
                    let t_start = since(t);
                    let mut chain = Chain::new(&target, mutation.clone(), start.x0, rng)?;
                    let mut mean = MeanOf::new(|x: &f64| g(*x));
                    let points = chain.run_checkpoints(marks, &mut mean, |m| m.mean())?;
                    chain_run = Some((t_start, points, chain.stats.rate()));
                }
            }
        }
        let (mc, i_hat) = (mc.expect("MC ran"), i_hat.expect("I(f) ran"));
        let (t_start, chain_pts, acceptance) = chain_run.expect("the chain ran");
        let known = chain_pts
            .iter()
            .map(|c| Running {
                steps: c.steps,
                seconds: t_start + c.seconds,
                estimate: i_f * c.error,
            })
            .collect();
        let estimated = chain_pts
            .iter()
            .zip(&i_hat)
            .map(|(c, i)| Running {
                steps: c.steps,
                seconds: t_start + c.seconds + i.seconds,
                estimate: i.estimate * c.error,
            })
            .collect();
        Ok(PairRun {
            estimates: [mc, known, estimated],
            acceptance,
        })
    });
    Ok(Pair {
        name: name.to_string(),
        truth,
        i_f,
        runs: runs.into_iter().collect::<Result<_>>()?,
    })
}

/// `rng` after `n` calls of `draw`: where a part of a run that follows `n`
/// samples of standard MC (one `draw` each, as [`monte_carlo`] takes them)
/// starts.
fn skipped(
    rng: &Generator,
    n: u64,
    mut draw: impl FnMut(&mut Generator) -> (f64, f64),
) -> Generator {
    let mut r = rng.clone();
    for _ in 0..n {
        std::hint::black_box(draw(&mut r));
    }
    r
}

impl Experiment for Integration {
    const NAME: &'static str = "integration";
    const SLIDES: &'static str = "31–33";
    const SUMMARY: &'static str = "∫f·g by standard Monte Carlo vs the Metropolis estimator (1/N Σ g)·I(f), with I(f) known or estimated: RMSE vs run time and efficiency 1/(MSE·t) for concentrated f / smooth g and the opposite";
    type Params = Params;
    type Measurements = Measurements;
    type Analysis = Analysis;

    fn work(p: &Params) -> Option<f64> {
        // Two set-ups, three estimators each.
        Some(6.0 * p.runs as f64 * p.samples as f64)
    }

    fn measure(p: &Params, ctx: &Ctx) -> Result<Measurements> {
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
        Ok(Measurements { pairs: vec![a, b] })
    }

    fn analyse(run: &RunOf<Self>) -> Analysis {
        analyse(run)
    }

    fn judge(run: &RunOf<Self>, a: &Analysis) -> Vec<Claim> {
        judge(run, a)
    }

    fn draw(run: &RunOf<Self>, a: &Analysis, report: &mut Report) -> Result<()> {
        intro(&run.params, report);
        for (k, pa) in a.pairs.iter().enumerate() {
            pair(&run.params, k, pa, report)?;
        }
        Ok(())
    }
}

/// One estimator on one pair.
#[derive(Debug, Clone, Serialize)]
pub struct EstimatorAnalysis {
    pub estimator: String,
    /// Relative RMSE over runs (95% band) and median run time at every checkpoint.
    pub rms: Vec<CurvePoint>,
    /// 1/(relative MSE·s) over the last decade.
    pub efficiency: Estimate,
    /// Slope of ln MSE against ln t over the last decade.
    pub time_slope: Estimate,
    /// Slope of ln RMSE against ln N from N = samples/100, at 95%.
    pub steps_slope: Estimate,
}

/// One pair (f, g).
#[derive(Debug, Clone, Serialize)]
pub struct PairAnalysis {
    pub name: String,
    pub truth: f64,
    pub i_f: f64,
    /// The chain's acceptance, mean over runs.
    pub acceptance: f64,
    pub estimators: Vec<EstimatorAnalysis>,
}

/// An efficiency ratio of two estimators sharing their runs, and why it is
/// outside its regime, if it is.
#[derive(Debug, Clone, Serialize)]
pub struct EfficiencyRatio {
    pub ratio: Estimate,
    pub off_regime: Option<String>,
    pub runs: usize,
}

/// Every statistic `integration` states.
#[derive(Debug, Clone, Serialize)]
pub struct Analysis {
    /// "f concentrated, g smooth", then "f smooth, g concentrated".
    pub pairs: Vec<PairAnalysis>,
    pub efficiency_known_over_mc_concentrated_f: EfficiencyRatio,
    pub efficiency_mc_over_known_concentrated_g: EfficiencyRatio,
    pub efficiency_mc_over_estimated_concentrated_f: EfficiencyRatio,
    /// Slopes of ln RMSE vs ln N of every pair's estimators, pair by pair.
    pub steps_slopes: Parts,
}

fn analyse(run: &RunOf<Integration>) -> Analysis {
    let m = &run.measurements;
    let from = run.params.samples / 100;
    let errors: Vec<Vec<Runs>> = m
        .pairs
        .iter()
        .map(|pr| (0..ESTIMATORS.len()).map(|k| pr.errors(k)).collect())
        .collect();
    let steps_slopes = Parts::of(|level| {
        errors
            .iter()
            .flatten()
            .map(|r| r.steps_slope(from, level))
            .collect()
    });
    let pairs = m
        .pairs
        .iter()
        .zip(&errors)
        .enumerate()
        .map(|(i, (pr, errs))| PairAnalysis {
            name: pr.name.clone(),
            truth: pr.truth,
            i_f: pr.i_f,
            acceptance: metro::stats::mean(
                &pr.runs.iter().map(|r| r.acceptance).collect::<Vec<_>>(),
            ),
            estimators: errs
                .iter()
                .enumerate()
                .map(|(e, runs)| EstimatorAnalysis {
                    estimator: ESTIMATORS[e].to_string(),
                    rms: runs.rms(),
                    efficiency: runs.efficiency(),
                    time_slope: runs.time_slope(),
                    steps_slope: steps_slopes.at_95[i * ESTIMATORS.len() + e],
                })
                .collect(),
        })
        .collect();
    // The three estimators of a pair share their runs (one seed each):
    // resampled together.
    let ratio = |pair: usize, win: usize, lose: usize| {
        let (a, b) = (&errors[pair][win], &errors[pair][lose]);
        EfficiencyRatio {
            ratio: paired_efficiency_ratio(a, b),
            off_regime: off_regime((ESTIMATORS[win], a), (ESTIMATORS[lose], b)),
            runs: m.pairs[pair].runs.len(),
        }
    };
    Analysis {
        efficiency_known_over_mc_concentrated_f: ratio(0, KNOWN, MC),
        efficiency_mc_over_known_concentrated_g: ratio(1, MC, KNOWN),
        efficiency_mc_over_estimated_concentrated_f: ratio(0, MC, EST),
        pairs,
        steps_slopes,
    }
}

fn judge(_run: &RunOf<Integration>, a: &Analysis) -> Vec<Claim> {
    let claim = |text: &str, r: &EfficiencyRatio, win: usize, lose: usize| {
        Claim::new(
            text,
            r.ratio.above(1.0).unless(r.off_regime.clone()),
            format!(
                "efficiency 1/(MSE·t) of {} over that of {}, each fitted over the last decade of its curve",
                ESTIMATORS[win], ESTIMATORS[lose]
            ) + &format!(" ({} runs)", r.runs),
        )
        .timed()
    };
    let shown: Vec<String> = a
        .pairs
        .iter()
        .flat_map(|pa| {
            pa.estimators
                .iter()
                .map(move |e| format!("{} / {}: {}", pa.name, e.estimator, e.steps_slope.show()))
        })
        .collect();
    vec![
        claim(
            "With f concentrated and g smooth, the Metropolis estimator with known I(f) beats standard MC at equal time (slide 33)",
            &a.efficiency_known_over_mc_concentrated_f,
            KNOWN,
            MC,
        )
        .id("slide33-concentrated-f-metropolis-beats-mc"),
        claim(
            "With f smooth and g concentrated the opposite holds: standard MC beats the Metropolis estimator at equal time, even with I(f) known",
            &a.efficiency_mc_over_known_concentrated_g,
            MC,
            KNOWN,
        )
        .id("concentrated-g-mc-beats-metropolis"),
        claim(
            "The Metropolis estimator needs I(f): estimated by standard MC, it inherits MC's error and loses to plain MC on the concentrated f at equal time",
            &a.efficiency_mc_over_estimated_concentrated_f,
            MC,
            EST,
        )
        .id("estimated-if-loses-to-mc"),
        Claim::every_of(
            "Every estimator converges as N^(−1/2): fitted slopes of ln RMSE vs ln N over the last two decades are within −0.5 ± 0.1",
            &a.steps_slopes,
            |_, s| s.within(-0.6, -0.4),
            format!("{} (jackknife over runs)", shown.join("; ")),
        )
        .id("every-estimator-converges-as-root-n"),
    ]
}

fn intro(p: &Params, report: &mut Report) {
    report.text(&format!(
        "Domain [0, 1]. Pair 1: f(x) = exp(−(x − {fc})²/(2σ²)), g(x) = 1 + x. Pair 2: f = f1 = (x − 0.5)², \
         g(x) = exp(−(x − {gc})²/(2σ²)); σ = {s}. Standard MC draws x uniformly. The chain mixes mutate1 \
         (probability {pu}) with the exponential mutation of slide 44 (r from {rmin} to {rmax}), starts from \
         a resampled x0 ({n0} candidates, slide 37) and records expected values. \"I(f) by standard MC\" \
         multiplies the chain's mean of g by (1/N) Σ f(y_j)/p(y_j) over N more uniform samples; its run \
         time includes them. The truth and I(f) come from adaptive quadrature. RMSE over {runs} \
         independent runs with its 95% band; run time is the median over runs. Within each run the \
         three parts (standard MC, I(f)'s estimate, the chain) run in an order rotated from run to run, \
         so that none is always timed first; each part's numbers do not depend on the order. Efficiency is \
         1/(MSE·t), fitted over the last decade of each curve, with a jackknife-t interval over runs (the three estimators of a run left out together).",
        fc = p.f_center,
        gc = p.g_center,
        s = p.sigma,
        pu = p.p_uniform,
        rmin = p.exp_rmin,
        rmax = p.exp_rmax,
        n0 = p.start_candidates,
        runs = p.runs
    ));
}

/// One pair's curves against run time and samples, and its table.
fn pair(p: &Params, k: usize, pa: &PairAnalysis, report: &mut Report) -> Result<()> {
    let dir = report.dir().to_path_buf();
    let from = p.samples / 100;
    let mut vs_t = LineChart::new(
        format!(
            "{}: relative RMSE vs run time ({} runs, 95% band)",
            pa.name, p.runs
        ),
        "run time of one run (s, median over runs)",
        "relative RMSE  RMSE / ∫f·g",
    )
    .log_log()
    .legend_at(Corner::LowerLeft);
    let mut vs_n = LineChart::new(
        format!(
            "{}: relative RMSE vs samples ({} runs, 95% band)",
            pa.name, p.runs
        ),
        "samples N (chain steps)",
        "relative RMSE  RMSE / ∫f·g",
    )
    .log_log()
    .legend_at(Corner::LowerLeft);
    let mut rows = Vec::new();
    for e in &pa.estimators {
        let (est, rms) = (e.estimator.as_str(), &e.rms);
        vs_t = vs_t.line(Line::mean_vs_time(est, rms));
        vs_n = vs_n.line(Line::mean_vs_steps(est, rms));
        report.series(&format!("error_vs_time:{}:{est}", pa.name), &vs_time(rms));
        report.series(
            &format!("error_vs_samples:{}:{est}", pa.name),
            &vs_steps(rms),
        );
        let last = rms.last().expect("checkpoints");
        rows.push(vec![
            est.to_string(),
            last.error.show(),
            num(last.seconds.0),
            e.efficiency.show(),
            e.time_slope.show(),
            e.steps_slope.show(),
        ]);
    }
    let ft = vs_t.save(&dir, &format!("rmse_vs_time_{k}"))?;
    let fnn = vs_n.save(&dir, &format!("rmse_vs_samples_{k}"))?;
    report.heading(&pa.name);
    report.figures_side_by_side(&[
        (ft, "relative RMSE vs run time".into()),
        (fnn, "relative RMSE vs samples".into()),
    ]);
    report.table(
        &[
            "estimator",
            &format!("relative RMSE at N = {} [95%]", p.samples),
            "run time (s)",
            "efficiency 1/(rel. MSE·s), last decade [95%]",
            "slope of ln MSE vs ln t (−1 where efficiency is constant)",
            &format!("slope of ln RMSE vs ln N from N = {from}"),
        ],
        &rows,
    );
    report.text(&format!(
        "∫f·g = {}, I(f) = {}, chain acceptance {} (mean over runs).",
        num(pa.truth),
        num(pa.i_f),
        num(pa.acceptance)
    ));
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The chain and I(f)'s estimate start where the parts before them leave
    /// the generator, whichever order they run in: `skipped` must draw what
    /// standard MC draws.
    #[test]
    fn skipped_leaves_the_generator_where_standard_mc_does() {
        let draw = uniform_draw(0.0, 1.0);
        let marks = checkpoints(100, 5000, 4);
        let rng = metro::rng::stream(5, 0);
        let mut after_mc = rng.clone();
        let _ = monte_carlo(&marks, &mut after_mc, |x: &f64| *x, draw);
        let next = |mut r: Generator| metro::rng::uniform(&mut r);
        assert_eq!(next(skipped(&rng, 5000, draw)), next(after_mc.clone()));
        // Broken: one draw short.
        assert_ne!(next(skipped(&rng, 4999, draw)), next(after_mc));
    }
}
