//! Slides 34–37: start-up bias, and the four ways of dealing with it.
//!
//! Each run estimates ∫ f·g from one chain: (weight) × (1/N) Σ g over the
//! chain's expected-values records. The strategies differ in where the chain
//! starts and what the weight is:
//! 1. fixed start x0, weight I(f) (known here);
//! 2. the same after B "dummy" iterations that are not recorded;
//! 3. x0 ~ p, weight w = f(x0)/p(x0) (slide 36);
//! 4. n candidates from p, x0 picked ∝ w_i, weight w̄ = (1/n) Σ w_i (slide 37).
//!
//! Over thousands of independent runs: the bias (mean estimate − truth, with
//! a confidence interval) and the MSE, against chain length and run time.
//!
//! The setup makes the bias plain: the target is f1 with a zero gap
//! (|x − 0.5| < h), the chain is mutate2 with a little mutate1 (so it is
//! ergodic, but crosses from one lobe to the other only every few hundred
//! steps), the fixed start x0 = 0.05 sits in the left lobe, and g(x) = x² is
//! small there (E[x² | left lobe] ≈ 0.02 against E_f[x²] ≈ 0.40). The gap
//! also gives strategy 3 black runs: P_p(f(x0) = 0) = 2h for p uniform.
//!
//! `analyse.rs` computes every interval once, `judge.rs` compares them with
//! the claims' thresholds, `draw.rs` lays out the page.

use std::time::Instant;

use serde::{Deserialize, Serialize};

use metro::curve::{Seconds, checkpoints};
use metro::engine::{Chain, run_parallel};
use metro::error::Result;
use metro::estimators::{BiasMse, MeanOf, resampled_start, uniform_draw};
use metro::experiment::{Ctx, Experiment, RunOf};
use metro::mutations::{Mixture, Step1D};
use metro::params::{in_range, list, open, positive, probability};
use metro::quadrature::integrate_with_hints;
use metro::report::Report;
use metro::rng::Generator;
use metro::targets::{F1Gap, f1_gap, f1_gap_integral};
use metro::verdict::Claim;

metro::params! {
    /// Parameters of `startup-bias`.
    pub struct Params (quick) {
        /// Half-width h of the zero gap of the target around x = 0.5.
        gap_half_width: f64 = 0.1, in_range(0.0, 0.49);
        /// Width of mutate2: x' = x + width·(ξ − 0.5) (slide 25: 0.1).
        walk_width: f64 = 0.1, positive();
        /// Probability of mutate1 (an entirely new x) in each step.
        p_uniform: f64 = 0.01, probability();
        /// The fixed start of strategies 1 and 2.
        x0: f64 = 0.05, in_range(0.0, 1.0);
        /// Independent runs per strategy and chain length.
        runs: usize = if quick { 2_000 } else { 10_000 }, in_range(10, 10_000_000);
        /// Longest recorded chain; lengths are 1 … this, 3 per decade.
        max_length: u64 = if quick { 1_000 } else { 10_000 }, in_range(1, 100_000_000);
        /// Dummy iterations of strategy 2, one line each.
        burn_in: Vec<u64> = vec![10, 100, 1000], list(0, 6, in_range(1, 100_000_000));
        /// Candidates n of strategy 4 in the bias and MSE figures.
        candidates: usize = 8, in_range(1, 1_000_000);
        /// Values of n for the variance of strategy 4 against n.
        candidate_sweep: Vec<usize> = vec![1, 2, 4, 8, 16, 64, 256], list(0, 20, in_range(1, 1_000_000));
        /// Chain length at which n is swept.
        sweep_length: u64 = 100, in_range(1, 100_000_000);
        /// Runs per timed batch (the run time of one run is the batch's / batch).
        batch: usize = 50, in_range(1, 1_000_000);
        /// A relative bias smaller than this is no bias worth the name: the
        /// precision to which "unbiased" and "biased" are decided.
        bias_tolerance: f64 = 0.05, open(0.0, 1.0);
        /// How close to its theory a measured fraction or floor must be: the
        /// relative precision to which "equals" claims are decided.
        equal_tolerance: f64 = 0.1, open(0.0, 1.0);
    }
    check(p) {
        if f1_gap(p.x0, p.gap_half_width) <= 0.0 {
            return Err(format!("x0 must be outside the gap, with f(x0) > 0, got {}", p.x0));
        }
        Ok(())
    }
}

/// The quantity averaged along the chain: smooth, and small in the left lobe.
#[inline(always)]
pub fn g(x: f64) -> f64 {
    x * x
}

/// Target, chain and the exact values the runs are judged against.
#[derive(Debug, Clone)]
pub struct Setup {
    pub target: F1Gap,
    pub mutation: Mixture<Step1D>,
    pub x0: f64,
    /// I(f) = ∫ f, known exactly.
    pub i_f: f64,
    /// ∫ f g by quadrature.
    pub truth: f64,
}

impl Setup {
    pub fn new(p: &Params) -> Setup {
        let h = p.gap_half_width;
        let parts: Vec<(f64, Step1D)> = [
            (
                p.p_uniform,
                Step1D::uniform(0.0, 1.0).expect("[0, 1] is an interval"),
            ),
            (
                1.0 - p.p_uniform,
                Step1D::walk(p.walk_width).expect("params: walk_width > 0"),
            ),
        ]
        .into_iter()
        .filter(|(w, _)| *w > 0.0)
        .collect();
        let truth = integrate_with_hints(
            |x| f1_gap(x, h) * g(x),
            0.0,
            1.0,
            &[0.5 - h, 0.5 + h],
            Default::default(),
        )
        .value;
        Setup {
            target: F1Gap { h },
            mutation: Mixture::new(parts).expect("probabilities validated"),
            x0: p.x0,
            i_f: f1_gap_integral(0.0, 1.0, h),
            truth,
        }
    }
}

/// How a run starts and weights its chain.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Strategy {
    /// 1: start at x0, record everything, weight I(f).
    Fixed,
    /// 2: start at x0, B unrecorded iterations, weight I(f).
    BurnIn(u64),
    /// 3: x0 ~ p (uniform), weight f(x0)/p(x0).
    Weighted,
    /// 4: n candidates ~ p, one picked ∝ w_i, weight (1/n) Σ w_i.
    Resampled(usize),
}

impl Strategy {
    pub fn label(&self) -> String {
        match self {
            Strategy::Fixed => "1: fixed x0".into(),
            Strategy::BurnIn(b) => format!("2: {b} dummy iterations"),
            Strategy::Weighted => "3: x0 ~ p, weight w".into(),
            Strategy::Resampled(n) => format!("4: resample n = {n}, weight Σw_i/n"),
        }
    }
}

/// One run's estimate of ∫ f g with a chain recording `n` steps.
pub fn estimate(s: &Setup, strategy: Strategy, n: u64, rng: &mut Generator) -> Result<f64> {
    let p = uniform_draw(0.0, 1.0);
    let (x0, weight, burn) = match strategy {
        Strategy::Fixed => (s.x0, s.i_f, 0),
        Strategy::BurnIn(b) => (s.x0, s.i_f, b),
        Strategy::Weighted => {
            let st = resampled_start(&s.target, 1, rng, p)?;
            (st.x0, st.weight, 0)
        }
        Strategy::Resampled(k) => {
            let st = resampled_start(&s.target, k, rng, p)?;
            (st.x0, st.weight, 0)
        }
    };
    if weight == 0.0 {
        // A black run: every contribution is weighted by 0.
        return Ok(0.0);
    }
    let mut chain = Chain::new(&s.target, s.mutation.clone(), x0, rng.clone())?;
    chain.run(burn, &mut ())?;
    let mut mean = MeanOf::new(|x: &f64| g(*x));
    chain.run(n, &mut mean)?;
    *rng = chain.rng;
    Ok(weight * mean.mean())
}

/// `runs` independent estimates, and the mean run time of one run (each
/// batch of runs is timed as a whole, so short runs are timed fairly).
pub fn estimates(
    s: &Setup,
    strategy: Strategy,
    n: u64,
    runs: usize,
    batch: usize,
    seed: u64,
) -> Result<(Vec<f64>, Seconds)> {
    let jobs = runs.div_ceil(batch);
    let out = run_parallel(jobs, seed, |j, mut rng| -> Result<(Vec<f64>, f64)> {
        let m = batch.min(runs - j * batch);
        let t = Instant::now();
        let v = (0..m)
            .map(|_| estimate(s, strategy, n, &mut rng))
            .collect::<Result<Vec<f64>>>()?;
        Ok((v, t.elapsed().as_secs_f64()))
    });
    let (mut all, mut seconds) = (Vec::with_capacity(runs), 0.0);
    for r in out {
        let (v, t) = r?;
        all.extend(v);
        seconds += t;
    }
    Ok((all, Seconds(seconds / runs as f64)))
}

/// What the runs of one strategy at one chain length measured.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Cell {
    pub length: u64,
    pub stats: BiasMse,
    pub seconds_per_run: Seconds,
    /// Runs whose estimate is exactly 0.
    pub black: u64,
    /// Runs off by more than half the truth.
    pub far_off: u64,
}

fn cell(s: &Setup, est: &[f64], length: u64, seconds: Seconds) -> Cell {
    Cell {
        length,
        stats: BiasMse::new(est, s.truth),
        seconds_per_run: seconds,
        black: est.iter().filter(|&&e| e == 0.0).count() as u64,
        far_off: est
            .iter()
            .filter(|&&e| (e - s.truth).abs() > 0.5 * s.truth)
            .count() as u64,
    }
}

/// Everything `startup-bias` measured.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Measurements {
    /// ∫ f g by quadrature and I(f) exactly.
    pub truth: f64,
    pub i_f: f64,
    /// Every strategy at every chain length.
    pub table: Vec<(Strategy, Vec<Cell>)>,
    /// Strategy 4 at `sweep_length` for each n of the candidate sweep.
    pub sweep: Vec<(usize, Cell)>,
}

impl Measurements {
    fn cells(&self, st: Strategy) -> &[Cell] {
        &self
            .table
            .iter()
            .find(|(x, _)| *x == st)
            .expect("strategy measured")
            .1
    }
}

pub struct StartupBias;

mod analyse;
mod draw;
mod judge;

pub use analyse::Analysis;

impl Experiment for StartupBias {
    const NAME: &'static str = "startup-bias";
    const SLIDES: &'static str = "34–37";
    const SUMMARY: &'static str = "Start-up bias: fixed start, dummy iterations, weighted start w = f(x0)/p(x0), resampled start with weight (1/n)Σw_i — bias and MSE over many runs vs chain length and time";
    type Params = Params;
    type Measurements = Measurements;
    type Analysis = Analysis;

    fn work(p: &Params) -> Option<f64> {
        let strategies = p.burn_in.len() as f64 + 3.0;
        let burn: f64 = p.burn_in.iter().map(|&b| b as f64).sum();
        Some(
            p.runs as f64 * (strategies * p.max_length as f64 + burn)
                + p.candidate_sweep.len() as f64 * p.runs as f64 * p.sweep_length as f64,
        )
    }

    fn measure(p: &Params, ctx: &Ctx) -> Result<Measurements> {
        let s = Setup::new(p);
        let lengths = checkpoints(1, p.max_length, 3);
        let mut strategies = vec![Strategy::Fixed];
        strategies.extend(p.burn_in.iter().map(|&b| Strategy::BurnIn(b)));
        strategies.push(Strategy::Weighted);
        strategies.push(Strategy::Resampled(p.candidates));
        let bar = ctx.progress(
            (strategies.len() * lengths.len() + p.candidate_sweep.len()) as u64,
            Self::NAME,
        );
        let mut table = Vec::new();
        for &st in &strategies {
            let mut cells = Vec::new();
            for &n in &lengths {
                let seed = ctx.seed_for(&format!("{} n={n}", st.label()));
                let (est, secs) = estimates(&s, st, n, p.runs, p.batch, seed)?;
                cells.push(cell(&s, &est, n, secs));
                bar.inc(1);
            }
            table.push((st, cells));
        }
        let mut sweep = Vec::new();
        for &k in &p.candidate_sweep {
            let seed = ctx.seed_for(&format!("sweep n={k}"));
            let (est, secs) = estimates(
                &s,
                Strategy::Resampled(k),
                p.sweep_length,
                p.runs,
                p.batch,
                seed,
            )?;
            sweep.push((k, cell(&s, &est, p.sweep_length, secs)));
            bar.inc(1);
        }
        bar.finish_and_clear();
        Ok(Measurements {
            truth: s.truth,
            i_f: s.i_f,
            table,
            sweep,
        })
    }

    fn analyse(run: &RunOf<Self>) -> Analysis {
        analyse::analyse(run)
    }

    fn judge(run: &RunOf<Self>, a: &Analysis) -> Vec<Claim> {
        judge::judge(&run.params, a)
    }

    fn draw(run: &RunOf<Self>, a: &Analysis, report: &mut Report) -> Result<()> {
        draw::draw(&run.params, a, report)
    }
}
