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
//!
//! `analyse.rs` computes every interval and ratio once, `judge.rs` compares
//! them with the claims' thresholds, `draw.rs` lays out the page, a
//! function per section.

use serde::{Deserialize, Serialize};

use metro::curve::checkpoints;
use metro::engine::Chain;
use metro::error::Result;
use metro::experiment::{Ctx, Experiment, RunOf};
use metro::mutations::{Mix2, Uniform, Walk, uniform_or_walk};
use metro::oned::{
    Interval, L1Outcome, L1Study, Mixing, Recording, Start, each_in_parallel, mixing_of,
};
use metro::params::{in_range, list, positive, probability};
use metro::plot::format_number;
use metro::report::{Report, pm};
use metro::stats::interval::Estimate;
use metro::stats::{Histogram, l1_error, reference_masses};
use metro::targets::{f1, f1_mass};
use metro::verdict::Claim;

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
        .expect("params: P(mutate1) is a probability and walk_width > 0")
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

mod analyse;
mod draw;
mod judge;

pub use analyse::Analysis;
pub use draw::{MIXING_HEADERS, mixing_row, mixing_text};

/// `mean ± half-width` of an estimate, as the tables and evidence show it.
fn show(e: Estimate) -> String {
    pm(e.value, e.half_width())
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
        analyse::analyse(run)
    }

    fn judge(run: &RunOf<Self>, a: &Analysis) -> Vec<Claim> {
        judge::judge(run, a)
    }

    fn draw(run: &RunOf<Self>, a: &Analysis, report: &mut Report) -> Result<()> {
        draw::draw(run, a, report)
    }
}
