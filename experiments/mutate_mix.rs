//! Slides 22–28: sampling f1(x) = (x − 0.5)² on [0, 1] with mutate1 (an
//! entirely new x), mutate2 (x + 0.1(ξ − 0.5)) and their 10%/90% mix.
//!
//! The slides show histograms after 10,000 mutations: mutate1 alone beside
//! the mix (slide 27), and mutate2 alone (slide 28). Here each is measured
//! over many independent runs: the L1 error of the histogram against the
//! exact bin probabilities 12(x − 0.5)², against mutations and run time; the
//! acceptance of each mutation; how well chains started apart mix, on the
//! histogram (its ESS and worst bin, its split R̂, from about √n batches) and
//! on x (the rank-normalised split R̂, bulk ESS and tail ESS of Stan and
//! ArviZ); a sweep of the mix ratio (slide 22: "relative frequency … not so
//! important"). Strategies compared in run time are timed in interleaved
//! rounds (run k of each in round k), never one block after another.
//!
//! Slide 27 implies the mix beats mutate1 alone. Whether it does depends on
//! the target and on the recording, so the same three strategies are also run
//! on a narrow bump (where uniform proposals are mostly rejected) and with
//! slide 13's plain recording beside slide 15's expected values (which keep
//! the rejected uniform proposals' information).

use serde::{Deserialize, Serialize};

use metro::curve::{CurvePoint, checkpoints, efficiency_ratio, off_regime, vs_steps, vs_time};
use metro::engine::Chain;
use metro::error::Result;
use metro::experiment::{Ctx, Experiment, RunOf};
use metro::mutations::{Mix2, Uniform, Walk, uniform_or_walk};
use metro::oned::{
    Interval, L1Outcome, L1Study, Mixing, Recording, Start, TRACE_PER_CHAIN, each_in_parallel,
    mixing_of,
};
use metro::params::{in_range, list, positive, probability};
use metro::plot::{Corner, HistPanel, Line, LineChart, format_number, save_histograms};
use metro::report::{Report, num, pm};
use metro::stats::interval::{self, Estimate, difference, difference_at};
use metro::stats::{
    Histogram, MIN_ESS_PER_CHAIN, RANK_RHAT_LIMIT, RHAT_LIMIT, l1_error, reference_masses,
};
use metro::targets::{f1, f1_mass, f1_pdf};
use metro::verdict::{Claim, Parts, Test};

metro::params! {
    /// Parameters of `mutate-mix`.
    pub struct Params (quick) {
        /// Mutations of each histogram panel and of the slide-27 comparison
        /// (slide 27: 10,000).
        panel_mutations: u64 = 10_000, in_range(100, 100_000_000);
        /// Bins of the histogram panels.
        panel_bins: usize = 50, in_range(1, 10_000);
        /// Probability of mutate1 in the mix (slide 27: 0.1).
        mix_uniform: f64 = 0.1, probability();
        /// Width of mutate2: x' = x + width·(ξ − 0.5) (slide 25: 0.1).
        walk_width: f64 = 0.1, positive();
        /// Independent runs of each strategy's error curve.
        runs: usize = if quick { 24 } else { 100 }, in_range(3, 100_000);
        /// Mutations of each run of the error curves.
        mutations: u64 = if quick { 100_000 } else { 10_000_000 }, in_range(1_000, 10_000_000_000);
        /// Bins of the histogram whose L1 error is measured.
        error_bins: usize = 100, in_range(2, 10_000);
        /// Probabilities of mutate1 in the mix-ratio sweep (slide 22).
        sweep: Vec<f64> = vec![0.0, 0.01, 0.02, 0.05, 0.1, 0.2, 0.35, 0.5, 0.75, 0.9, 1.0],
            list(1, 20, probability());
        /// Independent runs per sweep point.
        sweep_runs: usize = if quick { 12 } else { 48 }, in_range(3, 100_000);
        /// Mutations of each sweep run.
        sweep_mutations: u64 = if quick { 100_000 } else { 1_000_000 }, in_range(1_000, 10_000_000_000);
        /// Chains started at stratified points whose batched histograms and
        /// traces of x give each strategy's mixing diagnostics.
        ess_chains: usize = 8, in_range(2, 1024);
        /// Mutations of each of those chains.
        ess_mutations: u64 = if quick { 100_000 } else { 1_000_000 }, in_range(1_000, 10_000_000_000);
        /// Width σ of the narrow bump exp(−(x − 0.5)²/(2σ²)) of the regime study.
        bump_sigma: f64 = 0.01, positive();
        /// Independent runs of each cell of the regime study (at `panel_mutations`).
        regime_runs: usize = if quick { 48 } else { 400 }, in_range(3, 1_000_000);
    }
    check(p) {
        if p.mutations < p.panel_mutations {
            return Err(format!(
                "mutations must be >= panel_mutations = {}, got {}",
                p.panel_mutations, p.mutations
            ));
        }
        if p.bump_sigma > 0.2 {
            return Err(format!("bump_sigma must be <= 0.2, got {}", p.bump_sigma));
        }
        Ok(())
    }
}

/// mutate1 (x' = ξ) with probability `p_uniform`, mutate2 otherwise.
pub fn strategy(p_uniform: f64, walk_width: f64) -> Mix2<Uniform, Walk> {
    uniform_or_walk(p_uniform, 0.0, 1.0, walk_width)
}

/// The three strategies of slides 27–28: (key, probability of mutate1).
fn strategies(p: &Params) -> [(&'static str, f64); 3] {
    [("mutate1", 1.0), ("mix", p.mix_uniform), ("mutate2", 0.0)]
}

/// The two targets of the regime study.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Shape {
    /// f1 = (x − 0.5)², the slides' target.
    F1,
    /// A narrow Gaussian bump at 0.5.
    Bump,
}

/// A histogram panel: one run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Panel {
    pub strategy: String,
    pub density: Vec<f64>,
    pub l1: f64,
}

/// One strategy's runs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StrategyRuns {
    pub strategy: String,
    pub p_uniform: f64,
    pub outcome: L1Outcome,
    pub mixing: Mixing,
}

/// One cell of the regime study: each run's L1 error at `panel_mutations`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RegimeCell {
    pub shape: Shape,
    pub recording: Recording,
    pub strategy: String,
    pub l1: Vec<f64>,
}

/// Everything `mutate-mix` measured.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Measurements {
    pub panels: Vec<Panel>,
    pub strategies: Vec<StrategyRuns>,
    pub sweep: Vec<(f64, L1Outcome)>,
    pub regime: Vec<RegimeCell>,
}

impl Measurements {
    fn strategy(&self, key: &str) -> &StrategyRuns {
        self.strategies
            .iter()
            .find(|s| s.strategy == key)
            .expect("strategy measured")
    }
    fn cell(&self, shape: Shape, recording: Recording, strategy: &str) -> &[f64] {
        &self
            .regime
            .iter()
            .find(|c| c.shape == shape && c.recording == recording && c.strategy == strategy)
            .expect("regime cell measured")
            .l1
    }
}

pub struct MutateMix;

/// Exact probabilities of `bins` equal bins of [0, 1] under f1's pdf.
fn f1_bins(bins: usize) -> Vec<f64> {
    (0..bins)
        .map(|k| f1_mass(k as f64 / bins as f64, (k + 1) as f64 / bins as f64))
        .collect()
}

/// The narrow bump of the regime study.
fn bump(sigma: f64) -> impl Fn(f64) -> f64 + Copy + Sync {
    move |x| (-0.5 * ((x - 0.5) / sigma).powi(2)).exp()
}

fn label(p: &Params, key: &str) -> String {
    match key {
        "mutate1" => "mutate1 only".into(),
        "mutate2" => "mutate2 only".into(),
        _ => format!(
            "{}% mutate1 / {}% mutate2 mix",
            format_number(100.0 * p.mix_uniform),
            format_number(100.0 * (1.0 - p.mix_uniform))
        ),
    }
}

/// Columns of a mixing table ([`mixing_row`]).
pub const MIXING_HEADERS: [&str; 8] = [
    "strategy",
    "histogram ESS (worst bin)",
    "histogram split R̂",
    "x: rank R̂",
    "x: bulk ESS",
    "x: tail ESS",
    "draws of x kept per chain",
    "flagged by",
];

/// A row of a mixing table: each number with ⚠️ where Stan's rule or the
/// histogram's flags it, the worst bin as its range on [0, 1] of `bins` bins.
pub fn mixing_row(name: String, mx: &Mixing, bins: usize) -> Vec<String> {
    let warn = |bad: bool| if bad { " ⚠️" } else { "" };
    let f = mx.flags();
    // Enough decimals to tell the bins apart: 0.99–1.00 of 100.
    let d = (bins as f64).log10().ceil().max(1.0) as usize;
    let worst = mx.worst_bin.map_or(String::new(), |k| {
        format!(
            " ({:.d$}–{:.d$}: {})",
            k as f64 / bins as f64,
            (k + 1) as f64 / bins as f64,
            num(mx.worst_bin_ess)
        )
    });
    let flagged = mx.flagged_by();
    vec![
        name,
        format!("{}{worst}", num(mx.histogram_ess)),
        format!("{}{}", num(mx.histogram_rhat), warn(f.histogram_rhat)),
        format!("{}{}", num(mx.rank_rhat), warn(f.rank_rhat)),
        format!("{}{}", num(mx.bulk_ess), warn(f.bulk_ess)),
        format!("{}{}", num(mx.tail_ess), warn(f.tail_ess)),
        format!(
            "{} (every {})",
            mx.trace_draws,
            metro::format::nth_state(mx.trace_stride)
        ),
        if flagged.is_empty() {
            "—".into()
        } else {
            flagged.join("; ")
        },
    ]
}

/// What a mixing table shows and how it is computed, for chains like `mx`.
pub fn mixing_text(mx: &Mixing) -> String {
    format!(
        "One set of {c} chains of {n} mutations per row ({b} batches of {len}), started at stratified \
         points of [0, 1]: a description of how they mixed, not a verdict. **The histogram's** ESS and \
         R̂ come from the {b} batches per chain (about √n, so that batches and their length both grow \
         with the chain): the ESS is Σ_k p̂_k(1 − p̂_k) / Σ_k Var(p̂_k), Var(p̂_k) being the variance \
         of bin k's batch masses around the pooled histogram over their multi-chain ESS (Stan's), so \
         both batches that are \
         still correlated and chains that disagree count against it; in brackets the bin of lowest \
         ESS, by its range. Its R̂ is Gelman–Rubin's on the split chains' batch masses, within-chain \
         and pooled variances summed over bins (⚠️ above {RHAT_LIMIT}). **x's** are Stan's and \
         ArviZ's (Vehtari, Gelman, Simpson, Carpenter and Bürkner 2021): the rank-normalised split R̂, \
         the larger of the R̂ of the ranks and of the ranks folded about the median (⚠️ above \
         {RANK_RHAT_LIMIT}), and the bulk ESS (of the ranks) and tail ESS (of the indicators of the 5% \
         and 95% quantiles), ⚠️ below {MIN_ESS_PER_CHAIN} per chain ({min} here). They use each \
         chain's states thinned to at most {cap} and count kept states, so with a stride above 1 an \
         ESS of nearly independent states is up to the stride smaller than the chain's.",
        c = mx.chains,
        n = mx.steps,
        b = mx.batches,
        len = mx.steps / mx.batches.max(1) as u64,
        min = mx.min_ess(),
        cap = TRACE_PER_CHAIN,
    )
}

impl Experiment for MutateMix {
    const NAME: &'static str = "mutate-mix";
    const SLIDES: &'static str = "22–28";
    const SUMMARY: &'static str = "f1(x) = (x−0.5)² with mutate1, mutate2 and their mix: slide 27's histograms, L1 error vs mutations and run time, acceptance, the histogram's ESS and split R̂ and x's rank R̂, bulk and tail ESS, the mix-ratio sweep, and the regime where the mix beats mutate1";
    type Params = Params;
    type Measurements = Measurements;
    type Analysis = Analysis;

    fn work(p: &Params) -> Option<f64> {
        let f = |x: u64| x as f64;
        Some(
            3.0 * f(p.panel_mutations)
                + 3.0 * p.runs as f64 * f(p.mutations)
                + p.sweep.len() as f64 * p.sweep_runs as f64 * f(p.sweep_mutations)
                + 3.0 * p.ess_chains as f64 * f(p.ess_mutations)
                + 12.0 * p.regime_runs as f64 * f(p.panel_mutations),
        )
    }

    fn measure(p: &Params, ctx: &Ctx) -> Result<Measurements> {
        let f1_target = Interval {
            lo: 0.0,
            hi: 1.0,
            f: f1,
        };
        let start = Start::Uniform { lo: 0.0, hi: 1.0 };
        let bar = ctx.progress(3 + 3 + 3 + p.sweep.len() as u64 + 12, Self::NAME);

        // --- The slides' panels: one run of 10,000 mutations each.
        let exact_panel = f1_bins(p.panel_bins);
        let mut panels = Vec::new();
        for (key, pu) in strategies(p) {
            let mut rng = metro::rng::stream(ctx.seed_for(&format!("panel {key}")), 0);
            let x0 = start.draw(&mut rng);
            let mut hist = Histogram::new(0.0, 1.0, p.panel_bins);
            let mut chain = Chain::new(&f1_target, strategy(pu, p.walk_width), x0, rng)?;
            chain.run(p.panel_mutations, &mut hist)?;
            panels.push(Panel {
                strategy: key.into(),
                l1: l1_error(&hist.masses(), &exact_panel),
                density: hist.density(),
            });
            bar.inc(1);
        }

        // --- Error against mutations and run time, over many runs, the three
        // strategies timed in interleaved rounds; then how well chains started
        // apart mix.
        let exact = f1_bins(p.error_bins);
        let mut marks = checkpoints(100, p.mutations, 4);
        marks.push(p.panel_mutations);
        marks.sort_unstable();
        marks.dedup();
        let study = L1Study {
            lo: 0.0,
            hi: 1.0,
            reference: &exact,
            checkpoints: &marks,
            runs: p.runs,
            start,
            recording: Recording::ExpectedValues,
        };
        let arms: Vec<_> = strategies(p)
            .iter()
            .map(|(key, pu)| {
                (
                    strategy(*pu, p.walk_width),
                    ctx.seed_for(&format!("curve {key}")),
                )
            })
            .collect();
        let outcomes = study.run_interleaved(&f1_target, &arms)?;
        bar.inc(3);
        let mixings = each_in_parallel(&strategies(p), |(key, pu)| {
            mixing_of(
                &f1_target,
                &strategy(*pu, p.walk_width),
                (0.0, 1.0),
                p.error_bins,
                p.ess_mutations,
                p.ess_chains,
                ctx.seed_for(&format!("ess {key}")),
            )
        });
        bar.inc(3);
        let mut runs = Vec::new();
        for (((key, pu), outcome), mixing) in strategies(p).into_iter().zip(outcomes).zip(mixings) {
            runs.push(StrategyRuns {
                strategy: key.into(),
                p_uniform: pu,
                outcome,
                mixing: mixing?,
            });
        }

        // --- Mix-ratio sweep (slide 22), its ratios timed in interleaved rounds.
        let sweep_marks = checkpoints(1000, p.sweep_mutations, 4);
        let sweep_study = L1Study {
            checkpoints: &sweep_marks,
            runs: p.sweep_runs,
            ..study
        };
        let arms: Vec<_> = p
            .sweep
            .iter()
            .map(|&pu| {
                (
                    strategy(pu, p.walk_width),
                    ctx.seed_for(&format!("sweep {pu}")),
                )
            })
            .collect();
        let sweep: Vec<(f64, L1Outcome)> = p
            .sweep
            .iter()
            .copied()
            .zip(sweep_study.run_interleaved(&f1_target, &arms)?)
            .collect();
        bar.inc(p.sweep.len() as u64);

        // --- The regime behind slide 27: both targets, both recordings.
        let bump_f = bump(p.bump_sigma);
        let bump_target = Interval {
            lo: 0.0,
            hi: 1.0,
            f: bump_f,
        };
        let edges: Vec<f64> = (0..=p.error_bins)
            .map(|k| k as f64 / p.error_bins as f64)
            .collect();
        let bump_exact = reference_masses(bump_f, &edges);
        let one = [p.panel_mutations];
        let mut regime = Vec::new();
        for shape in [Shape::F1, Shape::Bump] {
            for recording in [Recording::ExpectedValues, Recording::Visited] {
                for (key, pu) in strategies(p) {
                    let s = L1Study {
                        reference: if shape == Shape::F1 {
                            &exact
                        } else {
                            &bump_exact
                        },
                        checkpoints: &one,
                        runs: p.regime_runs,
                        recording,
                        ..study
                    };
                    let m = strategy(pu, p.walk_width);
                    let seed = ctx.seed_for(&format!("regime {shape:?} {recording:?} {key}"));
                    let o = match shape {
                        Shape::F1 => s.run(&f1_target, &m, seed)?,
                        Shape::Bump => s.run(&bump_target, &m, seed)?,
                    };
                    regime.push(RegimeCell {
                        shape,
                        recording,
                        strategy: key.into(),
                        l1: o.runs.final_errors(),
                    });
                    bar.inc(1);
                }
            }
        }
        bar.finish_and_clear();
        Ok(Measurements {
            panels,
            strategies: runs,
            sweep,
            regime,
        })
    }

    fn analyse(run: &RunOf<Self>) -> Analysis {
        analyse(run)
    }

    fn judge(run: &RunOf<Self>, a: &Analysis) -> Vec<Claim> {
        judge(run, a)
    }

    fn draw(run: &RunOf<Self>, a: &Analysis, _claims: &[Claim], report: &mut Report) -> Result<()> {
        intro(&run.params, report);
        slides_27_28(run, report)?;
        error_curves(run, a, report)?;
        mixing(run, a, report);
        sweep(run, a, report)?;
        regime(run, a, report);
        Ok(())
    }
}

/// One strategy of slides 27–28, summarised.
#[derive(Debug, Clone, Serialize)]
pub struct StrategyAnalysis {
    pub strategy: String,
    /// Mean L1 error over runs at `panel_mutations` and at the last checkpoint.
    pub l1_at_panel_mutations: Estimate,
    pub l1_final: Estimate,
    /// Mean L1 error (95% band) and median run time at every checkpoint.
    pub curve: Vec<CurvePoint>,
    /// Acceptance of each mutation kind over all runs.
    pub acceptance_by_kind: Vec<(String, f64)>,
    /// One chain's mutations per second at the last checkpoint.
    pub mutations_per_second: f64,
    pub histogram_ess_per_mutation: f64,
    pub mixing: Mixing,
    pub flagged_by: Vec<String>,
}

/// Acceptance of the mix's two mutations, paired within each run.
#[derive(Debug, Clone, Serialize)]
pub struct MixAcceptance {
    pub walk_mean: f64,
    pub uniform_mean: f64,
    pub walk_minus_uniform: Estimate,
}

/// One mix ratio of slide 22's sweep.
#[derive(Debug, Clone, Serialize)]
pub struct SweepPoint {
    pub p_uniform: f64,
    pub curve: Vec<CurvePoint>,
    pub l1_final: Estimate,
    pub acceptance: f64,
}

/// Slide 22's claim over the ratios P(mutate1) in [0.05, 0.5].
#[derive(Debug, Clone, Serialize)]
pub struct SweepMiddle {
    pub ratios: usize,
    /// Largest over smallest mean final L1 error.
    pub spread: f64,
    /// Ratio of mean final L1 errors of every pair of those ratios.
    pub pair_ratios: Parts,
    /// L1(P = 0) − L1(mix) for each of them, when P = 0 was swept.
    pub mutate2_alone_minus_mix: Option<Parts>,
}

/// One cell of the regime study: mean L1 error at `panel_mutations`.
#[derive(Debug, Clone, Serialize)]
pub struct RegimeMean {
    pub shape: Shape,
    pub recording: Recording,
    pub strategy: String,
    pub l1: Estimate,
}

/// Every statistic `mutate-mix` states.
#[derive(Debug, Clone, Serialize)]
pub struct Analysis {
    pub strategies: Vec<StrategyAnalysis>,
    pub acceptance_in_mix: Option<MixAcceptance>,
    /// Differences of mean L1 error at `panel_mutations` (Welch).
    pub l1_mix_minus_mutate1: Estimate,
    pub l1_mix_minus_mutate2: Estimate,
    /// mutate2 − mix and mutate2 − mutate1.
    pub l1_mutate2_minus_others: Parts,
    pub efficiency_mix_over_mutate2: Estimate,
    /// Why the efficiency ratio is outside its regime, if it is.
    pub efficiency_off_regime: Option<String>,
    pub sweep: Vec<SweepPoint>,
    /// `None` when fewer than 2 swept ratios lie in [0.05, 0.5].
    pub sweep_middle: Option<SweepMiddle>,
    pub regime: Vec<RegimeMean>,
    pub bump_l1_mix_minus_mutate1: Estimate,
    /// On f1: (plain − expected values) of mutate1 less that of the mix.
    pub expected_values_gain_mutate1_minus_mix: Estimate,
}

impl Analysis {
    fn strategy(&self, key: &str) -> &StrategyAnalysis {
        self.strategies
            .iter()
            .find(|s| s.strategy == key)
            .expect("strategy analysed")
    }
    fn cell(&self, shape: Shape, recording: Recording, strategy: &str) -> Estimate {
        self.regime
            .iter()
            .find(|c| c.shape == shape && c.recording == recording && c.strategy == strategy)
            .expect("regime cell analysed")
            .l1
    }
}

fn analyse_strategy(p: &Params, s: &StrategyRuns) -> StrategyAnalysis {
    let runs = &s.outcome.runs;
    let l1_at_panel_mutations =
        interval::mean(&runs.errors_at(runs.index_of(p.panel_mutations).expect("checkpoint")));
    let l1_final = interval::mean(&runs.final_errors());
    let curve = runs.mean();
    let lp = curve.last().expect("checkpoints");
    let mutations_per_second = lp.steps as f64 / lp.seconds.0;
    let mx = &s.mixing;
    StrategyAnalysis {
        strategy: s.strategy.clone(),
        l1_at_panel_mutations,
        l1_final,
        acceptance_by_kind: s.outcome.total_acceptance().rates_by_kind(&s.outcome.kinds),
        mutations_per_second,
        histogram_ess_per_mutation: mx.histogram_ess / (mx.chains as f64 * mx.steps as f64),
        mixing: *mx,
        flagged_by: mx.flagged_by(),
        curve,
    }
}

fn analyse_sweep(m: &Measurements) -> Option<SweepMiddle> {
    let middle: Vec<&(f64, L1Outcome)> = m
        .sweep
        .iter()
        .filter(|(pu, _)| (0.05..=0.5).contains(pu))
        .collect();
    if middle.len() < 2 {
        return None;
    }
    let finals: Vec<Vec<f64>> = middle.iter().map(|(_, o)| o.runs.final_errors()).collect();
    let means: Vec<f64> = finals.iter().map(|f| metro::stats::mean(f)).collect();
    let spread = means.iter().copied().fold(0.0, f64::max)
        / means.iter().copied().fold(f64::INFINITY, f64::min);
    // max/min < 2 is every pair's ratio inside [1/2, 2].
    let pairs: Vec<(usize, usize)> = (0..finals.len())
        .flat_map(|i| (i + 1..finals.len()).map(move |j| (i, j)))
        .collect();
    let pair_ratios = Parts::of(|level| {
        pairs
            .iter()
            .map(|&(i, j)| interval::ratio_of_means_at(&finals[i], &finals[j], level))
            .collect()
    });
    let mutate2_alone_minus_mix = m.sweep.iter().find(|(pu, _)| *pu == 0.0).map(|(_, pure)| {
        let e0 = pure.runs.final_errors();
        Parts::of(|level| {
            middle
                .iter()
                .map(|(_, o)| difference_at(&e0, &o.runs.final_errors(), level))
                .collect()
        })
    });
    Some(SweepMiddle {
        ratios: middle.len(),
        spread,
        pair_ratios,
        mutate2_alone_minus_mix,
    })
}

fn analyse(run: &RunOf<MutateMix>) -> Analysis {
    let (p, m) = (&run.params, &run.measurements);
    let n = p.panel_mutations;
    let (m1, mix, m2) = (
        m.strategy("mutate1"),
        m.strategy("mix"),
        m.strategy("mutate2"),
    );
    let at_n = |s: &StrategyRuns| {
        let i = s.outcome.runs.index_of(n).expect("panel checkpoint");
        s.outcome.runs.errors_at(i)
    };
    let (e1, emix, e2) = (at_n(m1), at_n(mix), at_n(m2));
    let (au, aw) = (
        mix.outcome.rates_of("uniform"),
        mix.outcome.rates_of("walk"),
    );
    let acceptance_in_mix = (!au.is_empty() && !aw.is_empty()).then(|| {
        let d: Vec<f64> = aw.iter().zip(&au).map(|(w, u)| w - u).collect();
        MixAcceptance {
            walk_mean: metro::stats::mean(&aw),
            uniform_mean: metro::stats::mean(&au),
            walk_minus_uniform: interval::mean(&d),
        }
    });
    let regime: Vec<RegimeMean> = m
        .regime
        .iter()
        .map(|c| RegimeMean {
            shape: c.shape,
            recording: c.recording,
            strategy: c.strategy.clone(),
            l1: interval::mean(&c.l1),
        })
        .collect();
    use Recording::{ExpectedValues as Ev, Visited};
    let c = |shape: Shape, rec: Recording, s: &'static str| m.cell(shape, rec, s);
    let gain = |s: &'static str| -> Vec<f64> {
        c(Shape::F1, Visited, s)
            .iter()
            .zip(c(Shape::F1, Ev, s))
            .map(|(v, e)| v - e)
            .collect()
    };
    Analysis {
        strategies: m
            .strategies
            .iter()
            .map(|s| analyse_strategy(p, s))
            .collect(),
        acceptance_in_mix,
        l1_mix_minus_mutate1: difference(&emix, &e1),
        l1_mix_minus_mutate2: difference(&emix, &e2),
        l1_mutate2_minus_others: Parts::of(|level| {
            vec![
                difference_at(&e2, &emix, level),
                difference_at(&e2, &e1, level),
            ]
        }),
        efficiency_mix_over_mutate2: efficiency_ratio(&mix.outcome.runs, &m2.outcome.runs),
        efficiency_off_regime: off_regime(
            ("the mix", &mix.outcome.runs),
            ("mutate2", &m2.outcome.runs),
        ),
        sweep: m
            .sweep
            .iter()
            .map(|(pu, o)| SweepPoint {
                p_uniform: *pu,
                curve: o.runs.mean(),
                l1_final: interval::mean(&o.runs.final_errors()),
                acceptance: o.total_acceptance().rate(),
            })
            .collect(),
        sweep_middle: analyse_sweep(m),
        regime,
        bump_l1_mix_minus_mutate1: difference(
            c(Shape::Bump, Ev, "mix"),
            c(Shape::Bump, Ev, "mutate1"),
        ),
        expected_values_gain_mutate1_minus_mix: difference(&gain("mutate1"), &gain("mix")),
    }
}

/// `mean ± half-width` of an estimate, as the tables and evidence show it.
fn show(e: Estimate) -> String {
    pm(e.value, e.half_width())
}

fn judge(run: &RunOf<MutateMix>, a: &Analysis) -> Vec<Claim> {
    let p = &run.params;
    let n = p.panel_mutations;
    let l1 = |key: &str| a.strategy(key).l1_at_panel_mutations;
    let (e1, emix, e2) = (l1("mutate1"), l1("mix"), l1("mutate2"));
    let mix_label = label(p, "mix");
    let mut claims = Vec::new();

    if let Some(acc) = &a.acceptance_in_mix {
        claims.push(Claim::new(
            "mutate2 is accepted more often than mutate1 (slide 26: it \"increases acceptance probability\")",
            acc.walk_minus_uniform.above(0.0),
            format!(
                "acceptance in the mix, mean over runs: mutate2 {}, mutate1 {}; estimate is their difference",
                num(acc.walk_mean),
                num(acc.uniform_mean)
            ),
        ).id("slide26-mutate2-accepted-more"));
    }

    claims.push(Claim::new(
        format!("Slide 27: at {n} mutations the {mix_label} has lower L1 error than mutate1 only"),
        a.l1_mix_minus_mutate1.below(0.0),
        format!(
            "L1 {} vs {} over {} runs each; estimate is mix − mutate1 (the regime study below shows when the mix wins)",
            show(emix),
            show(e1),
            emix.n
        ),
    ).id("slide27-mix-vs-mutate1"));
    claims.push(Claim::new(
        format!("Slides 27–28: at {n} mutations the {mix_label} has lower L1 error than mutate2 only"),
        a.l1_mix_minus_mutate2.below(0.0),
        format!("L1 {} vs {}; estimate is mix − mutate2", show(emix), show(e2)),
    ).id("slide28-mix-vs-mutate2"));
    claims.push(Claim::every_of(
        format!("Slide 28: mutate2 alone explores worst, the largest L1 error of the three at {n} mutations"),
        &a.l1_mutate2_minus_others,
        |_, e| e.above(0.0),
        format!(
            "L1 mutate2 {}, mix {}, mutate1 {}; estimates are mutate2 − each other",
            show(e2),
            show(emix),
            show(e1)
        ),
    ).id("slide28-mutate2-worst"));
    let eff = a.efficiency_mix_over_mutate2;
    claims.push(
        Claim::new(
            "In run time too, the mix beats mutate2 only: its efficiency 1/(L1²·t) is higher",
            eff.above(1.0).unless(a.efficiency_off_regime.clone()),
            format!(
                "efficiency ratio mix / mutate2 {}, each fitted over the last decade of its curve (up to {} mutations)",
                eff.show(),
                p.mutations
            ),
        )
        .timed()
        .id("efficiency-mix-vs-mutate2"),
    );
    claims.extend(judge_sweep(p, a));
    claims.extend(judge_regime(p, a));
    claims
}

/// Slide 22's sweep: the ratio matters little, having both mutations does.
fn judge_sweep(p: &Params, a: &Analysis) -> Vec<Claim> {
    const BOTH_MATTER: &str = "…but having both mutations matters: mutate2 alone (P(mutate1) = 0) is worse than every mix from 0.05 to 0.5";
    let mut claims = Vec::new();
    let Some(mid) = &a.sweep_middle else {
        // A sweep edited down to fewer points says so, rather than
        // dropping the slide's claim from the page.
        let ratios = a
            .sweep
            .iter()
            .filter(|s| (0.05..=0.5).contains(&s.p_uniform))
            .count();
        claims.push(Claim::new(
            "Slide 22: the relative frequency of the mutations is \"not so important\" (P(mutate1) from 0.05 to 0.5)",
            Test::fact(false, 0).unless(Some(format!(
                "the sweep has {ratios} point(s) with P(mutate1) in [0.05, 0.5], fewer than the 2 this claim compares"
            ))),
            "not measured at this run's `sweep`",
        ).id("slide22-ratio-not-important"));
        claims.push(both_unmeasured(BOTH_MATTER));
        return claims;
    };
    claims.push(Claim::every_of(
        format!(
            "Slide 22: the relative frequency of the mutations is \"not so important\": for P(mutate1) from 0.05 to 0.5 the mean L1 error after {} mutations varies by less than a factor of 2",
            p.sweep_mutations
        ),
        &mid.pair_ratios,
        |_, e| e.within(0.5, 2.0),
        format!(
            "largest / smallest mean L1 over {} ratios: {}; estimate is the ratio of the pair that decides, every one of the {} pairs inside [1/2, 2]",
            mid.ratios,
            num(mid.spread),
            mid.pair_ratios.len()
        ),
    ).id("slide22-ratio-not-important"));
    let pure = a.sweep.iter().find(|s| s.p_uniform == 0.0);
    match (&mid.mutate2_alone_minus_mix, pure) {
        (Some(parts), Some(pure)) => claims.push(
            Claim::every_of(
                BOTH_MATTER,
                parts,
                |_, e| e.above(0.0),
                format!(
                    "mean L1 at P = 0: {}; estimates are L1(P = 0) − L1(mix) over {} mixes",
                    show(pure.l1_final),
                    mid.ratios
                ),
            )
            .id("slide22-both-mutations-matter"),
        ),
        _ => claims.push(both_unmeasured(BOTH_MATTER)),
    }
    claims
}

fn both_unmeasured(claim: &str) -> Claim {
    Claim::new(
        claim,
        Test::fact(false, 0).unless(Some(
            "the sweep needs P(mutate1) = 0 and at least 2 points in [0.05, 0.5]".into(),
        )),
        "not measured at this run's `sweep`",
    )
    .id("slide22-both-mutations-matter")
}

/// The regime behind slide 27.
fn judge_regime(p: &Params, a: &Analysis) -> Vec<Claim> {
    use Recording::{ExpectedValues as Ev, Visited};
    let n = p.panel_mutations;
    let c = |shape: Shape, rec: Recording, s: &str| show(a.cell(shape, rec, s));
    vec![
        Claim::new(
            format!(
                "Where uniform proposals are mostly rejected (a bump of σ = {}), the mix beats mutate1 only at {n} mutations, as slide 27 shows",
                p.bump_sigma
            ),
            a.bump_l1_mix_minus_mutate1.below(0.0),
            format!(
                "L1 mix {} vs mutate1 {} over {} runs; estimate is mix − mutate1",
                c(Shape::Bump, Ev, "mix"),
                c(Shape::Bump, Ev, "mutate1"),
                p.regime_runs
            ),
        ).id("slide27-regime-bump-mix-vs-mutate1"),
        Claim::new(
            "On f1, expected values help mutate1 more than the mix: they recover what its rejected uniform proposals saw, so slide 15's recording lowers mutate1's L1 error by more than the mix's",
            a.expected_values_gain_mutate1_minus_mix.above(0.0),
            format!(
                "L1 with slide 13's plain recording → with expected values: mutate1 {} → {}, mix {} → {}; estimate is the difference of the two drops (paired runs are independent seeds, so Welch)",
                c(Shape::F1, Visited, "mutate1"),
                c(Shape::F1, Ev, "mutate1"),
                c(Shape::F1, Visited, "mix"),
                c(Shape::F1, Ev, "mix")
            ),
        ).id("slide15-expected-values-help-mutate1"),
    ]
}

fn intro(p: &Params, report: &mut Report) {
    report.text(&format!(
        "Target f1(x) = (x − 0.5)² on [0, 1]; mutate1: x' = ξ; mutate2: x' = x + {w}(ξ − 0.5); \
         the mix picks mutate1 with probability {pu}. Every run starts at a uniform random x0 and \
         records expected values (slide 15) unless marked otherwise. The L1 error is Σ_k |p̂_k − p_k| \
         over {b} bins against the exact bin probabilities of 12(x − 0.5)² (range 0 to 2). Intervals \
         are 95%: Student's t over runs for means, Welch's for differences, the jackknife-t over runs \
         (log scale) for ratios and efficiencies. The three strategies, and the sweep's ratios, are \
         timed in interleaved rounds: round k runs run k of each, in an order rotated from round to \
         round, so that load which drifts during the run falls on all of them alike.",
        w = p.walk_width,
        pu = p.mix_uniform,
        b = p.error_bins
    ));
}

/// The slides' histograms, one run each.
fn slides_27_28(run: &RunOf<MutateMix>, report: &mut Report) -> Result<()> {
    let (p, m) = (&run.params, &run.measurements);
    let dir = report.dir().to_path_buf();
    let fine: Vec<(f64, f64)> = (0..=200)
        .map(|i| i as f64 / 200.0)
        .map(|x| (x, f1_pdf(x)))
        .collect();
    let edges: Vec<f64> = (0..=p.panel_bins)
        .map(|k| k as f64 / p.panel_bins as f64)
        .collect();
    let panel = |key: &str| {
        let pn = m.panels.iter().find(|x| x.strategy == key).expect("panel");
        HistPanel {
            title: format!("{} — L1 = {:.3}", label(p, key), pn.l1),
            edges: edges.clone(),
            density: pn.density.clone(),
            reference: fine.clone(),
            reference_name: "exact pdf 12(x−0.5)²".into(),
        }
    };
    let title = |what: &str| {
        format!(
            "{what}: f1 after {} mutations (one run each, expected-values recording)",
            p.panel_mutations
        )
    };
    let fig27 = save_histograms(
        &dir,
        "slide27",
        &title("Slide 27"),
        &[panel("mutate1"), panel("mix")],
        2,
    )?;
    let fig28 = save_histograms(&dir, "slide28", &title("Slide 28"), &[panel("mutate2")], 1)?;
    report.heading("Slides 27 and 28");
    report.figure(&fig27, "slide 27: mutate1 alone and the mix");
    report.figure(&fig28, "slide 28: mutate2 alone");
    Ok(())
}

/// L1 error against run time and mutations, with their 95% bands, and the
/// strategies' table.
fn error_curves(run: &RunOf<MutateMix>, a: &Analysis, report: &mut Report) -> Result<()> {
    let p = &run.params;
    let dir = report.dir().to_path_buf();
    let mut time_chart = LineChart::new(
        format!(
            "L1 error of f1 histograms vs run time (mean of {} runs, 95% band)",
            p.runs
        ),
        "run time of one chain (s)",
        format!("L1 error, {} bins", p.error_bins),
    )
    .log_log()
    .legend_at(Corner::LowerLeft);
    let mut steps_chart = LineChart::new(
        format!(
            "L1 error of f1 histograms vs mutations (mean of {} runs, 95% band)",
            p.runs
        ),
        "mutations",
        format!("L1 error, {} bins", p.error_bins),
    )
    .log_log()
    .legend_at(Corner::LowerLeft);
    for s in &a.strategies {
        let mean = &s.curve;
        time_chart = time_chart.line(Line::mean_vs_time(label(p, &s.strategy), mean));
        steps_chart = steps_chart.line(Line::mean_vs_steps(label(p, &s.strategy), mean));
        report.series(&format!("error_vs_time:{}", s.strategy), &vs_time(mean));
        report.series(
            &format!("error_vs_mutations:{}", s.strategy),
            &vs_steps(mean),
        );
    }
    let fig_time = time_chart.save(&dir, "l1_vs_time")?;
    let fig_steps = steps_chart.save(&dir, "l1_vs_mutations")?;
    report.heading("Error against run time and mutations");
    report.figures_side_by_side(&[
        (fig_time, "L1 error vs run time of one chain".into()),
        (fig_steps, "L1 error vs mutations".into()),
    ]);
    let rows: Vec<Vec<String>> = a
        .strategies
        .iter()
        .map(|s| {
            let acc: Vec<String> = s
                .acceptance_by_kind
                .iter()
                .map(|(kind, r)| format!("{kind}: {r:.3}"))
                .collect();
            let (ess, rate) = (s.histogram_ess_per_mutation, s.mutations_per_second);
            vec![
                label(p, &s.strategy),
                show(s.l1_at_panel_mutations),
                show(s.l1_final),
                acc.join(", "),
                num(rate),
                num(ess * 1e6),
                num(ess * rate),
            ]
        })
        .collect();
    report.table(
        &[
            "strategy",
            &format!("L1 at {} (mean ± 95%)", p.panel_mutations),
            &format!("L1 at {} (mean ± 95%)", p.mutations),
            "acceptance per mutation",
            "mutations/s (one chain)",
            "histogram ESS per 10⁶ mutations",
            "histogram ESS/s",
        ],
        &rows,
    );
    Ok(())
}

/// How chains started apart mixed.
fn mixing(run: &RunOf<MutateMix>, a: &Analysis, report: &mut Report) {
    let p = &run.params;
    let rows: Vec<Vec<String>> = a
        .strategies
        .iter()
        .map(|s| mixing_row(label(p, &s.strategy), &s.mixing, p.error_bins))
        .collect();
    report.heading("Mixing: chains started apart");
    report.table(&MIXING_HEADERS, &rows);
    report.text(&mixing_text(&a.strategies[0].mixing));
}

/// Slide 22's mix-ratio sweep.
fn sweep(run: &RunOf<MutateMix>, a: &Analysis, report: &mut Report) -> Result<()> {
    let p = &run.params;
    let dir = report.dir().to_path_buf();
    let mut sweep_time = LineChart::new(
        format!(
            "Mix-ratio sweep: L1 error vs run time (mean of {} runs)",
            p.sweep_runs
        ),
        "run time of one chain (s)",
        format!("L1 error, {} bins", p.error_bins),
    )
    .log_log()
    .legend_at(Corner::LowerLeft);
    let mut final_sweep = Vec::new();
    let mut band = Vec::new();
    for s in &a.sweep {
        let pu = s.p_uniform;
        sweep_time = sweep_time.line(Line::new(format!("P(mutate1) = {pu}"), vs_time(&s.curve)));
        let last = s.l1_final;
        final_sweep.push((pu, last.value));
        band.push((pu, last.lo.max(last.value / 20.0), last.hi));
    }
    let fig_sweep_time = sweep_time.save(&dir, "sweep_l1_vs_time")?;
    let fig_sweep = LineChart::new(
        format!(
            "Mix-ratio sweep: L1 error after {} mutations",
            p.sweep_mutations
        ),
        "probability of mutate1 in the mix",
        "mean L1 error (95% band)",
    )
    .log_y()
    .line(
        Line::new("mean L1 error", final_sweep.clone())
            .with_band(band)
            .markers(),
    )
    .save(&dir, "sweep_l1_vs_ratio")?;
    report.series("sweep_l1_vs_ratio", &final_sweep);

    report.heading("Mix-ratio sweep (slide 22)");
    report.figures_side_by_side(&[
        (fig_sweep, "L1 after the sweep's runs vs mix ratio".into()),
        (fig_sweep_time, "L1 vs run time for each ratio".into()),
    ]);
    let rows: Vec<Vec<String>> = a
        .sweep
        .iter()
        .map(|s| vec![num(s.p_uniform), show(s.l1_final), num(s.acceptance)])
        .collect();
    report.table(
        &[
            "P(mutate1)",
            &format!("L1 at {} (mean ± 95%)", p.sweep_mutations),
            "acceptance",
        ],
        &rows,
    );
    Ok(())
}

/// When the mix beats mutate1: both targets, both recordings.
fn regime(run: &RunOf<MutateMix>, a: &Analysis, report: &mut Report) {
    let p = &run.params;
    report.heading("When does the mix beat mutate1? (slide 27's regime)");
    report.text(&format!(
        "L1 error at {n} mutations ({b} bins, mean ± 95% over {r} runs) of the three strategies on f1 and \
         on a narrow bump exp(−(x − 0.5)²/(2σ²)), σ = {s}, with slide 13's plain recording (the state \
         after each step) and slide 15's expected values. On the bump nearly every uniform proposal \
         lands where f ≈ 0 and is rejected, so mutate1 alone barely moves; on f1 most of the mass is \
         near the ends, where uniform proposals are often accepted, and expected values record every \
         rejected proposal too.",
        n = p.panel_mutations,
        b = p.error_bins,
        r = p.regime_runs,
        s = p.bump_sigma
    ));
    let mut rows = Vec::new();
    for shape in [Shape::F1, Shape::Bump] {
        for recording in [Recording::Visited, Recording::ExpectedValues] {
            let mut row = vec![
                match shape {
                    Shape::F1 => "f1 = (x − 0.5)²".to_string(),
                    Shape::Bump => format!("bump, σ = {}", p.bump_sigma),
                },
                match recording {
                    Recording::Visited => "plain (slide 13)".to_string(),
                    Recording::ExpectedValues => "expected values (slide 15)".to_string(),
                },
            ];
            for (key, _) in strategies(p) {
                row.push(show(a.cell(shape, recording, key)));
            }
            rows.push(row);
        }
    }
    let h: Vec<String> = strategies(p).iter().map(|(k, _)| label(p, k)).collect();
    report.table(&["target", "recording", &h[0], &h[1], &h[2]], &rows);
}
