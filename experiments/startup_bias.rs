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

use metro::engine::{Chain, run_parallel};
use metro::error::{Result, ensure};
use metro::estimators::{BiasMse, MeanOf, resampled_start, two_sided_z, uniform_draw};
use metro::experiment::{Ctx, Experiment, Validate};
use metro::mutations::{Mixture, Step1D};
use metro::plot::{Corner, Line, LineChart};
use metro::quadrature::integrate_with_hints;
use metro::report::{Report, num};
use metro::rng::Rng;
use metro::stats::checkpoints;
use metro::targets::{F1Gap, f1_gap, f1_gap_integral};

pub struct StartupBias;

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Params {
    /// Half-width h of the zero gap of the target around x = 0.5.
    pub gap_half_width: f64,
    /// Width of mutate2: x' = x + width·(ξ − 0.5) (slide 25: 0.1).
    pub walk_width: f64,
    /// Probability of mutate1 (an entirely new x) in each step.
    pub p_uniform: f64,
    /// The fixed start of strategies 1 and 2.
    pub x0: f64,
    /// Independent runs per strategy and chain length.
    pub runs: usize,
    /// Longest recorded chain; lengths are 1 … this, 3 per decade.
    pub max_length: u64,
    /// Dummy iterations of strategy 2, one line each.
    pub burn_in: Vec<u64>,
    /// Candidates n of strategy 4 in the bias and MSE figures.
    pub candidates: usize,
    /// Values of n for the variance of strategy 4 against n.
    pub candidate_sweep: Vec<usize>,
    /// Chain length at which n is swept.
    pub sweep_length: u64,
    /// Runs per timed batch (the run time of one run is the batch's / batch).
    pub batch: usize,
}

impl Validate for Params {
    fn validate(&self) -> Result<()> {
        ensure(
            self.gap_half_width >= 0.0 && self.gap_half_width < 0.5,
            || {
                format!(
                    "gap_half_width must be in [0, 0.5), got {}",
                    self.gap_half_width
                )
            },
        )?;
        ensure(self.walk_width > 0.0 && self.walk_width.is_finite(), || {
            format!("walk_width must be > 0 and finite, got {}", self.walk_width)
        })?;
        ensure((0.0..=1.0).contains(&self.p_uniform), || {
            format!("p_uniform must be in [0, 1], got {}", self.p_uniform)
        })?;
        ensure(
            (0.0..=1.0).contains(&self.x0) && f1_gap(self.x0, self.gap_half_width) > 0.0,
            || {
                format!(
                    "x0 must be in [0, 1] outside the gap, with f(x0) > 0, got {}",
                    self.x0
                )
            },
        )?;
        ensure(self.runs >= 10, || {
            format!("runs must be >= 10, got {}", self.runs)
        })?;
        ensure((1..=100_000_000).contains(&self.max_length), || {
            format!("max_length must be in 1..=1e8, got {}", self.max_length)
        })?;
        ensure(self.burn_in.len() <= 6, || {
            "burn_in lists at most 6 lengths".into()
        })?;
        ensure((1..=1_000_000).contains(&self.candidates), || {
            format!("candidates must be in 1..=1e6, got {}", self.candidates)
        })?;
        ensure(
            self.candidate_sweep
                .iter()
                .all(|n| (1..=1_000_000).contains(n)),
            || "candidate_sweep values must be in 1..=1e6".into(),
        )?;
        ensure((1..=100_000_000).contains(&self.sweep_length), || {
            format!("sweep_length must be in 1..=1e8, got {}", self.sweep_length)
        })?;
        ensure(self.batch >= 1, || "batch must be >= 1".into())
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
#[derive(Debug, Clone, Copy, PartialEq)]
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
pub fn estimate(s: &Setup, strategy: Strategy, n: u64, rng: &mut Rng) -> Result<f64> {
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
) -> Result<(Vec<f64>, f64)> {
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
    Ok((all, seconds / runs as f64))
}

/// What the runs of one strategy at one chain length measured.
#[derive(Debug, Clone, Serialize)]
pub struct Cell {
    pub length: u64,
    pub stats: BiasMse,
    pub seconds_per_run: f64,
    /// Fraction of runs whose estimate is exactly 0.
    pub black: f64,
    /// Fraction of runs off by more than half the truth.
    pub far_off: f64,
}

fn cell(s: &Setup, est: &[f64], length: u64, seconds: f64) -> Cell {
    let n = est.len() as f64;
    Cell {
        length,
        stats: BiasMse::new(est, s.truth),
        seconds_per_run: seconds,
        black: est.iter().filter(|&&e| e == 0.0).count() as f64 / n,
        far_off: est
            .iter()
            .filter(|&&e| (e - s.truth).abs() > 0.5 * s.truth)
            .count() as f64
            / n,
    }
}

impl Experiment for StartupBias {
    const NAME: &'static str = "startup-bias";
    const SLIDES: &'static str = "34–37";
    const SUMMARY: &'static str = "Start-up bias: fixed start, dummy iterations, weighted start w = f(x0)/p(x0), resampled start with weight (1/n)Σw_i — bias and MSE over many runs vs chain length and time";
    type Params = Params;

    fn params(quick: bool) -> Params {
        Params {
            gap_half_width: 0.1,
            walk_width: 0.1,
            p_uniform: 0.01,
            x0: 0.05,
            runs: if quick { 2_000 } else { 20_000 },
            max_length: if quick { 1_000 } else { 10_000 },
            burn_in: vec![10, 100, 1000],
            candidates: 8,
            candidate_sweep: vec![1, 2, 4, 8, 16, 64, 256],
            sweep_length: 100,
            batch: 50,
        }
    }

    fn run(p: &Params, ctx: &Ctx, report: &mut Report) -> Result<()> {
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

        // --- Every strategy at every chain length, `runs` runs each.
        let mut table: Vec<(Strategy, Vec<Cell>)> = Vec::new();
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

        // --- Strategy 4's variance against n at one chain length.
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

        // --- Figures.
        let z95 = two_sided_z(0.05);
        let rel = |v: f64| v / s.truth;
        let mut bias_fig = LineChart::new(
            format!("Start-up bias vs chain length ({} runs per point)", p.runs),
            "chain length N (recorded mutations)",
            "relative bias (mean estimate − truth) / truth",
        )
        .log_x()
        .legend_at(Corner::LowerRight)
        .hline(0.0, "no bias");
        // For long chains the chain's mean of g is exact and only the weight
        // varies: strategy 3's relative MSE tends to Var_p(w)/I(f)², with p = 1
        // on [0, 1] so that E_p[w²] = ∫ f².
        let h = p.gap_half_width;
        let floor = 2.0 * (0.5f64.powi(5) - h.powi(5)) / 5.0 / (s.i_f * s.i_f) - 1.0;
        let mut mse_fig = LineChart::new(
            "MSE of the estimate of ∫f·g vs run time",
            "run time of one run (s)",
            "relative MSE  E[(est − truth)²] / truth²",
        )
        .log_log()
        .legend_at(Corner::LowerLeft)
        .hline(floor, "limit of 3 for N → ∞: Var_p(w)/I(f)²")
        .hline(
            floor / p.candidates as f64,
            format!("limit of 4 (n = {}): Var_p(w)/(n I(f)²)", p.candidates),
        );
        for (st, cells) in &table {
            let pts: Vec<(f64, f64)> = cells
                .iter()
                .map(|c| (c.length as f64, rel(c.stats.bias)))
                .collect();
            let band: Vec<(f64, f64, f64)> = cells
                .iter()
                .map(|c| {
                    let b = rel(c.stats.bias);
                    let h = rel(z95 * c.stats.se);
                    (c.length as f64, b - h, b + h)
                })
                .collect();
            bias_fig = bias_fig.line(Line::new(st.label(), pts.clone()).with_band(band));
            let mse: Vec<(f64, f64)> = cells
                .iter()
                .map(|c| (c.seconds_per_run, c.stats.mse / (s.truth * s.truth)))
                .collect();
            mse_fig = mse_fig.line(Line::new(st.label(), mse.clone()).markers());
            report.series(&format!("bias_vs_length:{}", st.label()), &pts);
            report.series(&format!("mse_vs_time:{}", st.label()), &mse);
        }
        let fig_bias = bias_fig.save(report.dir(), "bias_vs_length")?;
        let fig_mse = mse_fig.save(report.dir(), "mse_vs_time")?;

        // Strategies 3 and 4 alone, where their CIs are visible.
        let mut zoom = LineChart::new(
            "Weighted starts only (band: 95% CI of the mean)",
            "chain length N (recorded mutations)",
            "relative bias",
        )
        .log_x()
        .hline(0.0, "no bias");
        for (st, cells) in table
            .iter()
            .filter(|(st, _)| matches!(st, Strategy::Weighted | Strategy::Resampled(_)))
        {
            let pts = cells
                .iter()
                .map(|c| (c.length as f64, rel(c.stats.bias)))
                .collect();
            let band = cells
                .iter()
                .map(|c| {
                    let (b, h) = (rel(c.stats.bias), rel(z95 * c.stats.se));
                    (c.length as f64, b - h, b + h)
                })
                .collect();
            zoom = zoom.line(Line::new(st.label(), pts).with_band(band).markers());
        }
        let fig_zoom = zoom.save(report.dir(), "bias_weighted_starts")?;

        let var_pts: Vec<(f64, f64)> = sweep
            .iter()
            .map(|(k, c)| (*k as f64, c.stats.variance / (s.truth * s.truth)))
            .collect();
        let stationary = var_pts.last().map_or(f64::NAN, |v| v.1);
        let fig_var = LineChart::new(
            format!(
                "Strategy 4: variance of one run vs candidates n (N = {})",
                p.sweep_length
            ),
            "candidates n (n = 1 is strategy 3)",
            "relative variance Var(est) / truth²",
        )
        .log_log()
        .line(Line::new("strategy 4, resampled start", var_pts.clone()).markers())
        .save(report.dir(), "variance_vs_candidates")?;
        report.series("variance_vs_candidates", &var_pts);

        // --- Numbers.
        report.text(&format!(
            "Target f(x) = (x − 0.5)² on [0, 1], zero for |x − 0.5| < h = {h} (I(f) = {i_f}); each step is \
             mutate1 (x' = ξ) with probability {pu}, else mutate2 (x' = x + {w}(ξ − 0.5)); expected-values \
             recording. Each run estimates ∫ f·g with g(x) = x² (truth {truth}, by quadrature): \
             weight × (1/N) Σ g over the N recorded steps. Strategies 1–2 start at x0 = {x0} in the left lobe, \
             where x² is small, and weight by the known I(f); 3–4 draw from p = uniform on [0, 1], where \
             f(x0) = 0 with probability 2h = {black}. Bias bands are 95% confidence intervals of the mean \
             over {runs} independent runs; run time includes start-up work (burn-in, candidates).",
            h = p.gap_half_width,
            i_f = num(s.i_f),
            pu = p.p_uniform,
            w = p.walk_width,
            truth = num(s.truth),
            x0 = p.x0,
            black = num(2.0 * p.gap_half_width),
            runs = p.runs,
        ));
        report.heading("Bias against chain length");
        report.figures_side_by_side(&[
            (fig_bias, "all strategies (band: 95% CI)".into()),
            (fig_zoom, "strategies 3 and 4 only".into()),
        ]);
        let show: Vec<u64> = lengths
            .iter()
            .copied()
            .filter(|n| [1, 10, 100, 1000, 10_000, 100_000].contains(n) || *n == p.max_length)
            .collect();
        let mut headers = vec!["strategy".to_string()];
        headers.extend(show.iter().map(|n| format!("bias/truth at N = {n}")));
        let rows: Vec<Vec<String>> = table
            .iter()
            .map(|(st, cells)| {
                let mut r = vec![st.label()];
                for c in cells.iter().filter(|c| show.contains(&c.length)) {
                    r.push(format!(
                        "{} ± {}",
                        num(rel(c.stats.bias)),
                        num(rel(z95 * c.stats.se))
                    ));
                }
                r
            })
            .collect();
        let hdr: Vec<&str> = headers.iter().map(|s| s.as_str()).collect();
        report.table(&hdr, &rows);

        report.heading("MSE against run time");
        report.figures_side_by_side(&[
            (fig_mse, "relative MSE vs run time of one run".into()),
            (fig_var, "strategy 4's variance vs n".into()),
        ]);
        let last = |st: &Strategy| {
            table
                .iter()
                .find(|(x, _)| x == st)
                .map(|(_, c)| c)
                .expect("strategy")
        };
        let rows: Vec<Vec<String>> = table
            .iter()
            .map(|(st, cells)| {
                let c = cells.last().expect("lengths");
                let c10 = &cells[0];
                vec![
                    st.label(),
                    num(c10.stats.mse / (s.truth * s.truth)),
                    num(c.stats.mse / (s.truth * s.truth)),
                    num(c.stats.variance / (s.truth * s.truth)),
                    num(c.seconds_per_run),
                    num(c.black),
                    num(c.far_off),
                ]
            })
            .collect();
        report.table(
            &[
                "strategy",
                "rel. MSE at N = 1",
                &format!("rel. MSE at N = {}", p.max_length),
                &format!("rel. variance at N = {}", p.max_length),
                "s per run",
                "black runs",
                "runs off by > 50%",
            ],
            &rows,
        );
        let rows: Vec<Vec<String>> = sweep
            .iter()
            .map(|(k, c)| {
                vec![
                    k.to_string(),
                    format!(
                        "{} ± {}",
                        num(rel(c.stats.bias)),
                        num(rel(z95 * c.stats.se))
                    ),
                    num(c.stats.variance / (s.truth * s.truth)),
                    num(c.black),
                    num(c.far_off),
                    num(c.seconds_per_run),
                ]
            })
            .collect();
        report.table(
            &[
                &format!("candidates n (N = {})", p.sweep_length),
                "bias/truth ± 95% CI",
                "rel. variance",
                "black runs",
                "runs off by > 50%",
                "s per run",
            ],
            &rows,
        );

        for (st, cells) in &table {
            report.result(&st.label(), cells);
        }
        report.result(
            "candidate_sweep",
            sweep.iter().map(|(_, c)| c).collect::<Vec<_>>(),
        );
        report.result("truth", s.truth);
        report.result("i_f", s.i_f);

        // --- Verdicts.
        // Unbiasedness is judged with Bonferroni-corrected 95% intervals, so
        // the family of all tested lengths is wrong at most 5% of the time.
        let weighted = [Strategy::Weighted, Strategy::Resampled(p.candidates)];
        let m = weighted.len() * lengths.len();
        let z_family = two_sided_z(0.05 / m as f64);
        let worst = weighted
            .iter()
            .flat_map(|st| last(st).iter())
            .map(|c| c.stats.z().abs())
            .fold(0.0f64, f64::max);
        report.claim(
            "Strategies 3 and 4 are unbiased at every chain length (slides 36–37): every interval covers the truth",
            weighted
                .iter()
                .all(|st| last(st).iter().all(|c| c.stats.covers(z_family))),
            format!(
                "{m} intervals mean ± {:.2}·se (Bonferroni, family-wise 95%); largest |bias|/se = {:.2}",
                z_family, worst
            ),
        );
        let short = lengths
            .iter()
            .copied()
            .filter(|&n| n <= 100)
            .collect::<Vec<_>>();
        let fixed = last(&Strategy::Fixed);
        let fixed_short: Vec<&Cell> = fixed.iter().filter(|c| short.contains(&c.length)).collect();
        report.claim(
            "Strategy 1 (fixed start) is biased for short chains (slide 34): at every N ≤ 100 the 95% CI of the bias excludes 0",
            fixed_short.iter().all(|c| !c.stats.covers(z95)),
            format!(
                "relative bias {} at N = 1, {} at N = {}; |bias|/se ≥ {:.1}",
                num(rel(fixed[0].stats.bias)),
                num(rel(fixed_short.last().map_or(f64::NAN, |c| c.stats.bias))),
                short.last().copied().unwrap_or(0),
                fixed_short
                    .iter()
                    .map(|c| c.stats.z().abs())
                    .fold(f64::INFINITY, f64::min)
            ),
        );
        let f_last = fixed.last().expect("lengths");
        report.claim(
            "…and the bias shrinks as the chain grows (x_i converges to f_pdf)",
            f_last.stats.bias.abs() < 0.5 * fixed[0].stats.bias.abs(),
            format!(
                "relative bias {} at N = 1 vs {} at N = {}",
                num(rel(fixed[0].stats.bias)),
                num(rel(f_last.stats.bias)),
                f_last.length
            ),
        );
        // Slide 35: how many dummy iterations? Enough of them remove the bias
        // here, but "enough" is the chain's mixing time, unknown beforehand.
        let burn: Vec<(u64, &Vec<Cell>)> = p
            .burn_in
            .iter()
            .map(|&b| (b, last(&Strategy::BurnIn(b))))
            .collect();
        let detectable = |cells: &[Cell]| cells.iter().filter(|c| !c.stats.covers(z95)).count();
        let summary: Vec<String> = burn
            .iter()
            .map(|(b, cells)| {
                format!(
                    "B = {b}: {} at N = 1, CI excludes 0 at {}/{} lengths",
                    num(rel(cells[0].stats.bias)),
                    detectable(cells),
                    cells.len()
                )
            })
            .collect();
        if let Some((b_short, cells)) = burn.iter().min_by_key(|(b, _)| *b) {
            report.claim(
                format!(
                    "Dummy iterations are \"not a good solution\" (slide 35): {b_short} of them leave a detectable bias at every N ≤ 100"
                ),
                cells
                    .iter()
                    .filter(|c| c.length <= 100)
                    .all(|c| !c.stats.covers(z95)),
                summary.join("; "),
            );
        }
        if burn.len() >= 2 {
            report.claim(
                "More dummy iterations leave less bias: |bias| at N = 1 falls as B grows",
                std::iter::once(fixed[0].stats.bias.abs())
                    .chain(burn.iter().map(|(_, c)| c[0].stats.bias.abs()))
                    .collect::<Vec<_>>()
                    .windows(2)
                    .all(|w| w[1] < w[0]),
                format!(
                    "relative bias at N = 1: {} with no burn-in, {}",
                    num(rel(fixed[0].stats.bias)),
                    burn.iter()
                        .map(|(b, c)| format!("{} after {b}", num(rel(c[0].stats.bias))))
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            );
        }
        let w = last(&Strategy::Weighted);
        let black_runs = w.iter().map(|c| c.black).sum::<f64>() / w.len() as f64;
        let expected = 2.0 * p.gap_half_width;
        let se = (expected * (1.0 - expected) / (p.runs * w.len()) as f64).sqrt();
        report.claim(
            "A single weighted run can come out black (slide 36): the fraction of black runs of strategy 3 is P_p(f(x0) = 0) = 2h",
            (black_runs - expected).abs() <= 4.0 * se.max(1e-300) && black_runs > 0.0,
            format!(
                "{} of {} runs black, expected {}",
                num(black_runs),
                p.runs * w.len(),
                num(expected)
            ),
        );
        let w_last = w.last().expect("lengths");
        report.claim(
            "…and each weighted run may be completely off (slide 36): even at the longest chain, over a quarter of strategy 3's runs miss the truth by more than 50%",
            w_last.far_off > 0.25,
            format!(
                "{} of runs off by > 50% at N = {} (strategy 4, n = {}: {})",
                num(w_last.far_off),
                w_last.length,
                p.candidates,
                num(last(&Strategy::Resampled(p.candidates))
                    .last()
                    .map_or(f64::NAN, |c| c.far_off))
            ),
        );
        if let (Some((_, v1)), Some(_)) = (sweep.iter().find(|(k, _)| *k == 1), sweep.get(1)) {
            let v1 = v1.stats.variance;
            let falling = sweep.windows(2).all(|w| {
                // Falling within noise: each step down, or up by less than 2 se.
                let (a, b) = (&w[0].1.stats, &w[1].1.stats);
                b.variance <= a.variance * (1.0 + 2.0 * (2.0 / p.runs as f64).sqrt())
            });
            let others_below = sweep
                .iter()
                .filter(|(k, _)| *k > 1)
                .all(|(_, c)| c.stats.variance < v1);
            report.claim(
                "Strategy 4's variance falls as n grows, below strategy 3's (n = 1) for every n ≥ 2",
                falling && others_below,
                format!(
                    "relative variance {} at n = 1, {} at n = {}",
                    num(v1 / (s.truth * s.truth)),
                    num(stationary),
                    sweep.last().map_or(0, |s| s.0)
                ),
            );
        }
        let f4 = last(&Strategy::Resampled(p.candidates));
        let (m1, m3, m4) = (
            f_last.stats,
            w_last.stats,
            f4.last().expect("lengths").stats,
        );
        let relm = |b: &BiasMse| b.mse / (s.truth * s.truth);
        report.claim(
            format!(
                "Unbiased is not accurate (slide 36: \"not a good solution\"): strategy 3's MSE cannot fall below Var_p(w)/I(f)² = {} however long the chain, and at N = {} it exceeds the biased strategy 1's",
                num(floor),
                p.max_length
            ),
            relm(&m3) + 3.0 * m3.mse_se / (s.truth * s.truth) >= floor && m3.mse > m1.mse,
            format!(
                "relative MSE at N = {}: strategy 3 {}, strategy 1 {}",
                p.max_length,
                num(relm(&m3)),
                num(relm(&m1))
            ),
        );
        report.claim(
            format!(
                "Resampling divides that floor by n (slide 37): with n = {} strategy 4's MSE is below strategy 3's at every chain length",
                p.candidates
            ),
            w.iter().zip(f4).all(|(a, b)| b.stats.mse < a.stats.mse),
            format!(
                "relative MSE at N = {}: {} (floor {}) vs {}",
                p.max_length,
                num(relm(&m4)),
                num(floor / p.candidates as f64),
                num(relm(&m3))
            ),
        );
        Ok(())
    }
}
