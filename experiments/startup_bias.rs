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

use std::time::Instant;

use serde::{Deserialize, Serialize};

use metro::curve::{Seconds, checkpoints};
use metro::engine::{Chain, run_parallel};
use metro::error::Result;
use metro::estimators::{BiasMse, MeanOf, resampled_start, uniform_draw};
use metro::experiment::{Ctx, Experiment, RunOf};
use metro::mutations::{Mixture, Step1D};
use metro::params::{in_range, list, open, positive, probability};
use metro::plot::{Corner, Line, LineChart, format_number};
use metro::quadrature::integrate_with_hints;
use metro::report::{Report, num};
use metro::rng::Generator;
use metro::stats::Estimate;
use metro::stats::interval::{self, LEVEL, normal_at, proportion};
use metro::targets::{F1Gap, f1_gap, f1_gap_integral};
use metro::verdict::{Claim, Parts};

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
            (p.p_uniform, Step1D::uniform(0.0, 1.0)),
            (1.0 - p.p_uniform, Step1D::walk(p.walk_width)),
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

/// The relative bias of a cell with its normal interval at `level` (thousands
/// of runs: t and normal agree).
fn rel_bias(c: &Cell, truth: f64, level: f64) -> Estimate {
    normal_at(
        c.stats.bias / truth,
        c.stats.se / truth,
        c.stats.runs,
        level,
    )
}

/// The relative MSE of a cell with its normal interval at `level`.
fn rel_mse(c: &Cell, truth: f64, level: f64) -> Estimate {
    let t2 = truth * truth;
    normal_at(c.stats.mse / t2, c.stats.mse_se / t2, c.stats.runs, level)
}

/// a − b for two independent large-sample estimates of (value, se).
fn diff(a: (f64, f64), b: (f64, f64), n: usize, level: f64) -> Estimate {
    normal_at(a.0 - b.0, (a.1 * a.1 + b.1 * b.1).sqrt(), n, level)
}

/// Var_p(w)/I(f)²: strategy 3's relative MSE for N → ∞, when the chain's
/// mean of g is exact and only the weight w = f(x0)/p(x0) varies. With p = 1
/// on [0, 1], E_p[w²] = ∫ f².
fn floor(p: &Params, i_f: f64) -> f64 {
    let h = p.gap_half_width;
    2.0 * (0.5f64.powi(5) - h.powi(5)) / 5.0 / (i_f * i_f) - 1.0
}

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
        analyse(run)
    }

    fn judge(run: &RunOf<Self>, a: &Analysis) -> Vec<Claim> {
        judge(&run.params, a)
    }

    fn draw(run: &RunOf<Self>, a: &Analysis, _claims: &[Claim], report: &mut Report) -> Result<()> {
        let p = &run.params;
        let [fig_bias, fig_mse, fig_zoom] = bias_and_mse_figures(p, a, report)?;
        let fig_var = variance_figure(p, a, report)?;
        intro(p, a, report);
        report.heading("Bias against chain length");
        report.figures_side_by_side(&[
            (fig_bias, "all strategies (band: 95% interval)".into()),
            (fig_zoom, "strategies 3 and 4 only".into()),
        ]);
        bias_table(p, a, report);
        report.heading("MSE against run time");
        report.figures_side_by_side(&[
            (fig_mse, "relative MSE vs run time of one run".into()),
            (fig_var, "strategy 4's variance vs n".into()),
        ]);
        mse_table(p, a, report);
        sweep_table(p, a, report);
        Ok(())
    }
}

/// One strategy at one chain length, relative to the truth, with 95% intervals.
#[derive(Debug, Clone, Serialize)]
pub struct CellAnalysis {
    pub length: u64,
    pub runs: usize,
    /// (mean estimate − truth) / truth.
    pub relative_bias: Estimate,
    pub relative_mse: Estimate,
    pub relative_variance: f64,
    pub seconds_per_run: Seconds,
    pub black: u64,
    pub far_off: u64,
    /// Fractions of black runs and of runs off by more than 50% (Clopper–Pearson).
    pub black_fraction: Estimate,
    pub far_off_fraction: Estimate,
}

/// One strategy at every chain length.
#[derive(Debug, Clone, Serialize)]
pub struct StrategyAnalysis {
    pub strategy: Strategy,
    pub cells: Vec<CellAnalysis>,
}

/// Strategy 4 at `sweep_length` for one n.
#[derive(Debug, Clone, Serialize)]
pub struct SweepCell {
    pub candidates: usize,
    pub cell: CellAnalysis,
    /// The variance of one run's estimate (normal interval).
    pub variance: Estimate,
}

/// A claim's parts over several cells, with what its evidence names.
#[derive(Debug, Clone, Serialize)]
pub struct BurnInBias {
    /// The smallest B.
    pub burn_in: u64,
    /// Relative bias at every N ≤ 100 after it.
    pub short: Parts,
}

/// Strategy 4's variance for n ≥ 2 against n = 1.
#[derive(Debug, Clone, Serialize)]
pub struct VarianceRatios {
    /// (n, Var(n)/Var(1)) at `sweep_length`.
    pub ratios: Vec<(usize, f64)>,
    /// The same ratios with their intervals (delta method on the log scale).
    pub parts: Parts,
}

/// Every statistic `startup-bias` states.
#[derive(Debug, Clone, Serialize)]
pub struct Analysis {
    pub truth: f64,
    pub i_f: f64,
    /// Strategy 3's relative MSE for N → ∞, Var_p(w)/I(f)².
    pub floor: f64,
    pub strategies: Vec<StrategyAnalysis>,
    pub sweep: Vec<SweepCell>,
    /// Relative bias of strategies 3 and 4 at every length.
    pub weighted_bias: Parts,
    /// The largest |bias|/se among them.
    pub weighted_worst_z: f64,
    /// Strategy 1's relative bias at every N ≤ 100.
    pub fixed_bias_short: Parts,
    /// Strategy 1: |bias| at the longest chain over |bias| at N = 1 (delta method).
    pub fixed_bias_shrink: Estimate,
    pub burn_in_bias: Option<BurnInBias>,
    /// Successive drops of |bias|/truth at N = 1: no burn-in, then each B.
    pub burn_in_drops: Option<Parts>,
    /// Strategy 3's black runs over all its lengths.
    pub weighted_black: u64,
    pub weighted_runs: u64,
    pub weighted_black_fraction: Estimate,
    pub variance_ratios: Option<VarianceRatios>,
    /// Strategy 3's relative MSE at the longest chain, and its excess over strategy 1's.
    pub weighted_mse_over_floor: Parts,
    /// Strategy 4's relative MSE less strategy 3's at every length.
    pub resampled_minus_weighted_mse: Parts,
}

impl Analysis {
    fn cells(&self, st: Strategy) -> &[CellAnalysis] {
        &self
            .strategies
            .iter()
            .find(|s| s.strategy == st)
            .expect("strategy analysed")
            .cells
    }
}

fn analyse_cell(c: &Cell, truth: f64) -> CellAnalysis {
    CellAnalysis {
        length: c.length,
        runs: c.stats.runs,
        relative_bias: rel_bias(c, truth, LEVEL),
        relative_mse: rel_mse(c, truth, LEVEL),
        relative_variance: c.stats.variance / (truth * truth),
        seconds_per_run: c.seconds_per_run,
        black: c.black,
        far_off: c.far_off,
        black_fraction: proportion(c.black, c.stats.runs as u64),
        far_off_fraction: proportion(c.far_off, c.stats.runs as u64),
    }
}

fn analyse(run: &RunOf<StartupBias>) -> Analysis {
    let (p, m) = (&run.params, &run.measurements);
    let truth = m.truth;
    let fixed = m.cells(Strategy::Fixed);
    let n_of = |c: &[Cell]| c.first().map_or(0, |c| c.stats.runs);

    // Unbiasedness of 3 and 4 at every length, family-wise 95%.
    let weighted = [Strategy::Weighted, Strategy::Resampled(p.candidates)];
    let cells: Vec<&Cell> = weighted.iter().flat_map(|&st| m.cells(st)).collect();
    let weighted_worst_z = cells
        .iter()
        .map(|c| c.stats.z().abs())
        .fold(0.0f64, f64::max);
    let bias_of = |cells: &[&Cell]| {
        Parts::of(|level| cells.iter().map(|c| rel_bias(c, truth, level)).collect())
    };
    let short: Vec<&Cell> = fixed.iter().filter(|c| c.length <= 100).collect();
    let (first, last) = (&fixed[0], fixed.last().expect("lengths"));
    let (b1, bl) = (first.stats.bias.abs(), last.stats.bias.abs());
    let fixed_bias_shrink = normal_at(
        bl / b1,
        (last.stats.se.powi(2) + (bl / b1).powi(2) * first.stats.se.powi(2)).sqrt() / b1,
        last.stats.runs,
        LEVEL,
    );

    // Slide 35: how many dummy iterations? Enough of them remove the bias
    // here, but "enough" is the chain's mixing time, unknown beforehand.
    let burn: Vec<(u64, &[Cell])> = p
        .burn_in
        .iter()
        .map(|&b| (b, m.cells(Strategy::BurnIn(b))))
        .collect();
    let burn_in_bias = burn.iter().min_by_key(|(b, _)| *b).map(|(b_short, cells)| {
        let short: Vec<&Cell> = cells.iter().filter(|c| c.length <= 100).collect();
        BurnInBias {
            burn_in: *b_short,
            short: bias_of(&short),
        }
    });
    let burn_in_drops = (!burn.is_empty()).then(|| {
        let seq: Vec<&Cell> = std::iter::once(&fixed[0])
            .chain(burn.iter().map(|(_, c)| &c[0]))
            .collect();
        Parts::of(|level| {
            seq.windows(2)
                .map(|w| {
                    let a = (w[0].stats.bias.abs() / truth, w[0].stats.se / truth);
                    let b = (w[1].stats.bias.abs() / truth, w[1].stats.se / truth);
                    diff(a, b, w[0].stats.runs, level)
                })
                .collect()
        })
    });

    let w = m.cells(Strategy::Weighted);
    let weighted_black: u64 = w.iter().map(|c| c.black).sum();
    let weighted_runs: u64 = w.iter().map(|c| c.stats.runs as u64).sum();
    let w_last = w.last().expect("lengths");
    let f4 = m.cells(Strategy::Resampled(p.candidates));

    // Strategy 4's variance against n, on the log scale (delta method).
    let variance_ratios = m.sweep.iter().find(|(k, _)| *k == 1).and_then(|(_, c1)| {
        let ln_v = |c: &Cell| {
            (
                c.stats.variance.ln(),
                c.stats.variance_se / c.stats.variance,
            )
        };
        let others: Vec<&(usize, Cell)> = m.sweep.iter().filter(|(k, _)| *k > 1).collect();
        (!others.is_empty()).then(|| VarianceRatios {
            ratios: others
                .iter()
                .map(|(k, c)| (*k, c.stats.variance / c1.stats.variance))
                .collect(),
            parts: Parts::of(|level| {
                others
                    .iter()
                    .map(|(_, c)| diff(ln_v(c), ln_v(c1), c.stats.runs, level).map(f64::exp))
                    .collect()
            }),
        })
    });

    let s1 = (
        last.stats.mse / truth.powi(2),
        last.stats.mse_se / truth.powi(2),
    );
    let s3 = (
        w_last.stats.mse / truth.powi(2),
        w_last.stats.mse_se / truth.powi(2),
    );
    let weighted_mse_over_floor = Parts::of(|level| {
        vec![
            rel_mse(w_last, truth, level),
            diff(s3, s1, w_last.stats.runs, level),
        ]
    });
    let resampled_minus_weighted_mse = Parts::of(|level| {
        w.iter()
            .zip(f4)
            .map(|(a, b)| {
                let t2 = truth * truth;
                diff(
                    (b.stats.mse / t2, b.stats.mse_se / t2),
                    (a.stats.mse / t2, a.stats.mse_se / t2),
                    n_of(w),
                    level,
                )
            })
            .collect()
    });
    Analysis {
        truth,
        i_f: m.i_f,
        floor: floor(p, m.i_f),
        strategies: m
            .table
            .iter()
            .map(|(st, cells)| StrategyAnalysis {
                strategy: *st,
                cells: cells.iter().map(|c| analyse_cell(c, truth)).collect(),
            })
            .collect(),
        sweep: m
            .sweep
            .iter()
            .map(|(k, c)| SweepCell {
                candidates: *k,
                cell: analyse_cell(c, truth),
                variance: interval::normal(c.stats.variance, c.stats.variance_se, c.stats.runs),
            })
            .collect(),
        weighted_bias: bias_of(&cells),
        weighted_worst_z,
        fixed_bias_short: bias_of(&short),
        fixed_bias_shrink,
        burn_in_bias,
        burn_in_drops,
        weighted_black,
        weighted_runs,
        weighted_black_fraction: proportion(weighted_black, weighted_runs),
        variance_ratios,
        weighted_mse_over_floor,
        resampled_minus_weighted_mse,
    }
}

fn judge(p: &Params, a: &Analysis) -> Vec<Claim> {
    let delta = p.bias_tolerance;
    let fixed = a.cells(Strategy::Fixed);
    let mut claims = Vec::new();

    claims.push(Claim::every_of(
        format!(
            "Strategies 3 and 4 are unbiased at every chain length (slides 36–37): every interval of the relative bias lies within ±{delta}"
        ),
        &a.weighted_bias,
        |_, e| e.equals(0.0, delta),
        format!(
            "{} intervals; largest |bias|/se = {:.2}",
            a.weighted_bias.len(),
            a.weighted_worst_z
        ),
    ).id("slide36-weighted-starts-unbiased"));
    let short: Vec<&CellAnalysis> = fixed.iter().filter(|c| c.length <= 100).collect();
    claims.push(Claim::every_of(
        format!("Strategy 1 (fixed start) is biased for short chains (slide 34): at every N ≤ 100 the interval of the relative bias lies outside ±{delta}"),
        &a.fixed_bias_short,
        |_, e| e.differs(0.0, delta),
        format!(
            "relative bias {} at N = 1, {} at N = {} ({} intervals)",
            fixed[0].relative_bias.show(),
            short.last().map_or(String::new(), |c| c.relative_bias.show()),
            short.last().map_or(0, |c| c.length),
            short.len()
        ),
    ).id("slide34-fixed-start-biased"));
    let (first, last) = (&fixed[0], fixed.last().expect("lengths"));
    claims.push(Claim::new(
        "…and the bias shrinks as the chain grows (x_i converges to f_pdf): at the longest chain less than half of it is left",
        a.fixed_bias_shrink.below(0.5),
        format!(
            "|bias| at N = {} over |bias| at N = 1 (delta method); relative bias {} → {}",
            last.length,
            first.relative_bias.show(),
            last.relative_bias.show()
        ),
    ).id("slide34-bias-shrinks"));

    let burn: Vec<(u64, &[CellAnalysis])> = p
        .burn_in
        .iter()
        .map(|&b| (b, a.cells(Strategy::BurnIn(b))))
        .collect();
    if let Some(bb) = &a.burn_in_bias {
        claims.push(Claim::every_of(
            format!(
                "Dummy iterations are \"not a good solution\" (slide 35): {} of them leave a bias beyond ±{delta} at every N ≤ 100",
                bb.burn_in
            ),
            &bb.short,
            |_, e| e.differs(0.0, delta),
            burn.iter()
                .map(|(b, c)| format!("B = {b}: relative bias {} at N = 1", c[0].relative_bias.show()))
                .collect::<Vec<_>>()
                .join("; "),
        ).id("slide35-dummy-iterations-leave-bias"));
    }
    if let Some(drops) = &a.burn_in_drops {
        claims.push(Claim::every_of(
            "More dummy iterations leave less bias: |bias| at N = 1 falls with each larger B",
            drops,
            |_, e| e.above(0.0),
            format!(
                "relative bias at N = 1: {} with no burn-in, {}; estimates are successive drops of |bias|/truth",
                num(first.relative_bias.value),
                burn.iter()
                    .map(|(b, c)| format!("{} after {b}", num(c[0].relative_bias.value)))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        ).id("slide35-more-dummy-iterations-less-bias"));
    }

    let expected = 2.0 * p.gap_half_width;
    claims.push(Claim::new(
        format!(
            "A single weighted run can come out black (slide 36): the fraction of black runs of strategy 3 is P_p(f(x0) = 0) = 2h = {}",
            num(expected)
        ),
        a.weighted_black_fraction.equals(expected, p.equal_tolerance * expected),
        format!(
            "{} of {} runs black (Clopper–Pearson interval)",
            a.weighted_black, a.weighted_runs
        ),
    ).id("slide36-black-runs"));
    let w = a.cells(Strategy::Weighted);
    let w_last = w.last().expect("lengths");
    let f4 = a.cells(Strategy::Resampled(p.candidates));
    claims.push(Claim::new(
        "…and each weighted run may be completely off (slide 36): even at the longest chain, over a quarter of strategy 3's runs miss the truth by more than 50%",
        w_last.far_off_fraction.above(0.25),
        format!(
            "{} of {} runs off by > 50% at N = {} (strategy 4, n = {}: {} of {})",
            w_last.far_off,
            w_last.runs,
            w_last.length,
            p.candidates,
            f4.last().map_or(0, |c| c.far_off),
            f4.last().map_or(0, |c| c.runs)
        ),
    ).id("slide36-weighted-runs-far-off"));

    if let Some(vr) = &a.variance_ratios {
        claims.push(
            Claim::every_of(
                "Strategy 4's variance is below strategy 3's (n = 1) for every n ≥ 2",
                &vr.parts,
                |_, e| e.below(1.0),
                format!(
                    "variance ratios Var(n)/Var(1) at N = {}: {}",
                    p.sweep_length,
                    vr.ratios
                        .iter()
                        .map(|(k, r)| format!("n = {k}: {}", num(*r)))
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            )
            .id("slide37-resampling-lowers-variance"),
        );
    }

    let fl = a.floor;
    let m3 = w_last.relative_mse;
    claims.push(Claim::every_of(
        format!(
            "Unbiased is not accurate (slide 36: \"not a good solution\"): strategy 3's relative MSE does not go to 0 with the chain's length: at N = {} it is still at least its floor Var_p(w)/I(f)² = {} (less {}%), and above the biased strategy 1's",
            p.max_length,
            num(fl),
            format_number(100.0 * p.equal_tolerance)
        ),
        &a.weighted_mse_over_floor,
        |i, e| match i {
            0 => e.above(fl * (1.0 - p.equal_tolerance)),
            _ => e.above(0.0),
        },
        format!(
            "relative MSE at N = {}: strategy 3 {}, strategy 1 {}",
            p.max_length,
            m3.show(),
            last.relative_mse.show()
        ),
    ).id("slide36-unbiased-not-accurate"));
    claims.push(Claim::every_of(
        format!(
            "Resampling divides that floor by n (slide 37): with n = {} strategy 4's MSE is below strategy 3's at every chain length",
            p.candidates
        ),
        &a.resampled_minus_weighted_mse,
        |_, e| e.below(0.0),
        format!(
            "relative MSE at N = {}: {} (floor {}) vs {}",
            p.max_length,
            f4.last().expect("lengths").relative_mse.show(),
            num(fl / p.candidates as f64),
            m3.show()
        ),
    ).id("slide37-resampling-beats-weighted-mse"));
    claims
}

/// Bias against length (all strategies, and the weighted ones alone) and
/// MSE against run time.
fn bias_and_mse_figures(p: &Params, a: &Analysis, report: &mut Report) -> Result<[String; 3]> {
    let dir = report.dir().to_path_buf();
    let fl = a.floor;
    let mut bias_fig = LineChart::new(
        format!(
            "Start-up bias vs chain length ({} runs per point, 95% band)",
            p.runs
        ),
        "chain length N (recorded mutations)",
        "relative bias (mean estimate − truth) / truth",
    )
    .log_x()
    .legend_at(Corner::LowerRight)
    .hline(0.0, "no bias");
    let mut mse_fig = LineChart::new(
        "MSE of the estimate of ∫f·g vs run time",
        "run time of one run (s)",
        "relative MSE  E[(est − truth)²] / truth²",
    )
    .log_log()
    .legend_at(Corner::LowerLeft)
    .hline(fl, "limit of 3 for N → ∞: Var_p(w)/I(f)²")
    .hline(
        fl / p.candidates as f64,
        format!("limit of 4 (n = {}): Var_p(w)/(n I(f)²)", p.candidates),
    );
    let band = |cells: &[CellAnalysis]| -> Vec<(f64, f64, f64)> {
        cells
            .iter()
            .map(|c| (c.length as f64, c.relative_bias.lo, c.relative_bias.hi))
            .collect()
    };
    let bias_pts = |cells: &[CellAnalysis]| -> Vec<(f64, f64)> {
        cells
            .iter()
            .map(|c| (c.length as f64, c.relative_bias.value))
            .collect()
    };
    for s in &a.strategies {
        let label = s.strategy.label();
        let pts = bias_pts(&s.cells);
        bias_fig = bias_fig.line(Line::new(label.clone(), pts.clone()).with_band(band(&s.cells)));
        let mse: Vec<(f64, f64)> = s
            .cells
            .iter()
            .map(|c| (c.seconds_per_run.0, c.relative_mse.value))
            .collect();
        mse_fig = mse_fig.line(Line::new(label.clone(), mse.clone()).markers());
        report.series(&format!("bias_vs_length:{label}"), &pts);
        report.series(&format!("mse_vs_time:{label}"), &mse);
    }
    let fig_bias = bias_fig.save(&dir, "bias_vs_length")?;
    let fig_mse = mse_fig.save(&dir, "mse_vs_time")?;
    let mut zoom = LineChart::new(
        "Weighted starts only (band: 95% interval of the mean)",
        "chain length N (recorded mutations)",
        "relative bias",
    )
    .log_x()
    .hline(0.0, "no bias");
    for s in a
        .strategies
        .iter()
        .filter(|s| matches!(s.strategy, Strategy::Weighted | Strategy::Resampled(_)))
    {
        zoom = zoom.line(
            Line::new(s.strategy.label(), bias_pts(&s.cells))
                .with_band(band(&s.cells))
                .markers(),
        );
    }
    let fig_zoom = zoom.save(&dir, "bias_weighted_starts")?;
    Ok([fig_bias, fig_mse, fig_zoom])
}

/// Strategy 4's variance against the number of candidates.
fn variance_figure(p: &Params, a: &Analysis, report: &mut Report) -> Result<String> {
    let dir = report.dir().to_path_buf();
    let t2 = a.truth * a.truth;
    let var_pts: Vec<(f64, f64)> = a
        .sweep
        .iter()
        .map(|s| (s.candidates as f64, s.cell.relative_variance))
        .collect();
    let var_band: Vec<(f64, f64, f64)> = a
        .sweep
        .iter()
        .map(|s| {
            let (v, e) = (s.variance.value, s.variance);
            (s.candidates as f64, (e.lo.max(v / 20.0)) / t2, e.hi / t2)
        })
        .collect();
    let fig_var = LineChart::new(
        format!(
            "Strategy 4: variance of one run vs candidates n (N = {})",
            p.sweep_length
        ),
        "candidates n (n = 1 is strategy 3)",
        "relative variance Var(est) / truth² (95% band)",
    )
    .log_log()
    .line(
        Line::new("strategy 4, resampled start", var_pts.clone())
            .with_band(var_band)
            .markers(),
    )
    .save(&dir, "variance_vs_candidates")?;
    report.series("variance_vs_candidates", &var_pts);
    Ok(fig_var)
}

fn intro(p: &Params, a: &Analysis, report: &mut Report) {
    report.text(&format!(
        "Target f(x) = (x − 0.5)² on [0, 1], zero for |x − 0.5| < h = {h} (I(f) = {i_f}); each step is \
         mutate1 (x' = ξ) with probability {pu}, else mutate2 (x' = x + {w}(ξ − 0.5)); expected-values \
         recording. Each run estimates ∫ f·g with g(x) = x² (truth {truth}, by quadrature): \
         weight × (1/N) Σ g over the N recorded steps. Strategies 1–2 start at x0 = {x0} in the left lobe, \
         where x² is small, and weight by the known I(f); 3–4 draw from p = uniform on [0, 1], where \
         f(x0) = 0 with probability 2h = {black}. Bias bands are 95% intervals of the mean over {runs} \
         independent runs; claims over several lengths use Bonferroni intervals; a relative bias within \
         ±{tol} counts as none. Run time includes start-up work (burn-in, candidates).",
        h = p.gap_half_width,
        i_f = num(a.i_f),
        pu = p.p_uniform,
        w = p.walk_width,
        truth = num(a.truth),
        x0 = p.x0,
        black = num(2.0 * p.gap_half_width),
        runs = p.runs,
        tol = p.bias_tolerance,
    ));
}

/// `value ± half-width`, as the bias tables show it.
fn pm_of(e: Estimate) -> String {
    format!("{} ± {}", num(e.value), num(e.half_width()))
}

/// Each strategy's relative bias at the round chain lengths.
fn bias_table(p: &Params, a: &Analysis, report: &mut Report) {
    let lengths: Vec<u64> = a.strategies[0].cells.iter().map(|c| c.length).collect();
    let show: Vec<u64> = lengths
        .iter()
        .copied()
        .filter(|n| [1, 10, 100, 1000, 10_000, 100_000].contains(n) || *n == p.max_length)
        .collect();
    let mut headers = vec!["strategy".to_string()];
    headers.extend(show.iter().map(|n| format!("bias/truth at N = {n}")));
    let rows: Vec<Vec<String>> = a
        .strategies
        .iter()
        .map(|s| {
            let mut r = vec![s.strategy.label()];
            for c in s.cells.iter().filter(|c| show.contains(&c.length)) {
                r.push(pm_of(c.relative_bias));
            }
            r
        })
        .collect();
    let hdr: Vec<&str> = headers.iter().map(|s| s.as_str()).collect();
    report.table(&hdr, &rows);
}

/// Each strategy's MSE at N = 1 and at the longest chain.
fn mse_table(p: &Params, a: &Analysis, report: &mut Report) {
    let rows: Vec<Vec<String>> = a
        .strategies
        .iter()
        .map(|s| {
            let c = s.cells.last().expect("lengths");
            vec![
                s.strategy.label(),
                s.cells[0].relative_mse.show(),
                c.relative_mse.show(),
                num(c.relative_variance),
                num(c.seconds_per_run.0),
                c.black_fraction.show(),
                c.far_off_fraction.show(),
            ]
        })
        .collect();
    report.table(
        &[
            "strategy",
            "rel. MSE at N = 1 [95%]",
            &format!("rel. MSE at N = {} [95%]", p.max_length),
            &format!("rel. variance at N = {}", p.max_length),
            "s per run",
            "fraction of black runs [95%]",
            "fraction off by > 50% [95%]",
        ],
        &rows,
    );
}

/// Strategy 4 for each n of the candidate sweep.
fn sweep_table(p: &Params, a: &Analysis, report: &mut Report) {
    let rows: Vec<Vec<String>> = a
        .sweep
        .iter()
        .map(|s| {
            let c = &s.cell;
            vec![
                s.candidates.to_string(),
                pm_of(c.relative_bias),
                num(c.relative_variance),
                c.black_fraction.show(),
                c.far_off_fraction.show(),
                num(c.seconds_per_run.0),
            ]
        })
        .collect();
    report.table(
        &[
            &format!("candidates n (N = {})", p.sweep_length),
            "bias/truth ± 95%",
            "rel. variance",
            "black runs [95%]",
            "runs off by > 50% [95%]",
            "s per run",
        ],
        &rows,
    );
}
