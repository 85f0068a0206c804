//! Slides 28–30: ergodicity. mutate2 alone (x' = x ± 0.05) on f1 can reach
//! every x with f(x) > 0, so it is ergodic, but it crosses x = 0.5, where f1
//! vanishes, only rarely: a chain started on one side stays there for a long
//! time (slides 28–29). On a target whose zero gap is wider than the step,
//! mutate2 alone can never cross: not ergodic at all. Slide 30's fix is to
//! pick an entirely new x now and then (mutate1); here its probability p is
//! swept and the L1 error of the histogram measured against run time.
//!
//! Measured per chain: the expected-values mass on the start side (truth
//! 0.5 for both targets) and the number of times the chain's state crosses
//! x = 0.5, at checkpoints from 100 mutations to the full length. The cases
//! are timed in interleaved rounds (run k of each in round k). Beside them,
//! for each case, chains started apart say how well it mixes, as Stan and
//! ArviZ would (x's rank-normalised R̂, bulk and tail ESS) and on the
//! histogram (its ESS, worst bin and split R̂).
//!
//! `analyse.rs` computes every interval once, `judge.rs` compares them with
//! the claims' thresholds, `draw.rs` lays out the page.

use serde::{Deserialize, Serialize};

use metro::curve::checkpoints;
use metro::engine::{Chain, Mutation, Recorder};
use metro::error::Result;
use metro::experiment::{Ctx, Experiment, RunOf};
use metro::mutations::{Mix2, Uniform, Walk, uniform_or_walk};
use metro::oned::{
    Interval, L1Outcome, L1Study, Mixing, Recording, Start, each_in_parallel, interleaved,
    mixing_of,
};
use metro::params::{in_range, left_open, list, open, probability};
use metro::report::Report;
use metro::stats::{Histogram, l1_error, mean};
use metro::targets::{F1Gap, f1, f1_gap_integral, f1_mass};
use metro::verdict::Claim;

metro::params! {
    /// Parameters of `ergodicity`.
    pub struct Params (quick) {
        /// Width of mutate2: x' = x + width·(ξ − 0.5) (slide 25: 0.1).
        walk_width: f64 = 0.1, open(0.0, 1.0);
        /// Start of every chain, on the left of x = 0.5.
        x0: f64 = 0.1, in_range(0.0, 0.5);
        /// Half-width h of the gap target's zero band |x − 0.5| < h; the walk
        /// cannot cross it when 2h > width/2.
        gap_half_width: f64 = 0.1, open(0.0, 0.5);
        /// Mutations of each histogram panel (slides 28–29: 10,000).
        panel_mutations: u64 = 10_000, in_range(1, 1_000_000_000);
        /// Bins of the histogram panels.
        panel_bins: usize = 50, in_range(1, 10_000);
        /// Probability of mutate1 in the panel of slide 30's fix.
        panel_fix: f64 = 0.01, probability();
        /// Probabilities of mutate1 (uniform x') swept on the gap target.
        sweep: Vec<f64> = vec![0.0, 0.001, 0.01, 0.1, 0.5, 1.0], list(1, 9, probability());
        /// Independent runs of each case.
        runs: usize = if quick { 16 } else { 48 }, in_range(3, 100_000);
        /// Mutations of each run.
        mutations: u64 = if quick { 1_000_000 } else { 10_000_000 }, in_range(1_000, 10_000_000_000);
        /// Bins of the histogram whose L1 error is measured.
        error_bins: usize = 100, in_range(2, 10_000);
        /// Chain length at which the L1 goal is checked.
        goal_mutations: u64 = 1_000_000, in_range(100, 10_000_000_000);
        /// The L1 error every p >= 0.01 should reach by `goal_mutations`.
        l1_goal: f64 = 0.05, left_open(0.0, 2.0);
        /// How close to 0.5 slide 30's fix must bring the start-side mass.
        mass_tolerance: f64 = 0.05, open(0.0, 0.5);
        /// Chains started at stratified points of [0, 1] whose batched
        /// histograms and traces of x give each case's mixing diagnostics.
        ess_chains: usize = 8, in_range(2, 1024);
        /// Mutations of each of those chains.
        ess_mutations: u64 = if quick { 1_000_000 } else { 10_000_000 }, in_range(1_000, 10_000_000_000);
    }
    check(p) {
        if p.x0 >= 0.5 - p.gap_half_width {
            return Err(format!(
                "x0 must be left of the gap, below 0.5 − gap_half_width = {}, got {}",
                0.5 - p.gap_half_width,
                p.x0
            ));
        }
        if p.goal_mutations > p.mutations {
            return Err(format!(
                "goal_mutations must be <= mutations = {}, got {}",
                p.mutations, p.goal_mutations
            ));
        }
        Ok(())
    }
}

/// mutate1 with probability `p`, mutate2 otherwise.
fn strategy(p: f64, walk_width: f64) -> Mix2<Uniform, Walk> {
    uniform_or_walk(p, 0.0, 1.0, walk_width)
        .expect("params: P(mutate1) is a probability and walk_width in (0, 1)")
}

/// Expected-values mass on each side of x = 0.5, and crossings of the
/// chain's state from one side to the other.
#[derive(Debug, Clone)]
pub struct Sides {
    /// Recorded weight left of 0.5 and at or right of it.
    pub mass: [f64; 2],
    right: bool,
    pub crossings: u64,
}

impl Sides {
    pub fn new(x0: f64) -> Sides {
        Sides {
            mass: [0.0; 2],
            right: x0 >= 0.5,
            crossings: 0,
        }
    }
    /// Fraction of the recorded weight on the side of `x0`.
    pub fn fraction_on_side_of(&self, x0: f64) -> f64 {
        let total = self.mass[0] + self.mass[1];
        self.mass[(x0 >= 0.5) as usize] / total
    }
}

impl Recorder<f64> for Sides {
    #[inline(always)]
    fn record(&mut self, x: &f64, w: f64) {
        self.mass[(*x >= 0.5) as usize] += w;
    }
    #[inline(always)]
    fn end_step(&mut self, x: &f64) {
        let right = *x >= 0.5;
        self.crossings += (right != self.right) as u64;
        self.right = right;
    }
}

/// The two targets.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Target {
    F1,
    Gap,
}

/// One histogram panel: one run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Panel {
    pub target: Target,
    pub p_uniform: f64,
    pub density: Vec<f64>,
    pub crossings: u64,
    pub l1: f64,
}

/// One case's runs: the L1 curve and, per run and checkpoint, the
/// start-side mass and the crossings so far.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Case {
    pub target: Target,
    pub p_uniform: f64,
    pub outcome: L1Outcome,
    pub sides: Vec<Vec<(f64, u64)>>,
    /// Chains started apart: how well this case mixes.
    pub mixing: Mixing,
}

impl Case {
    fn name(&self) -> String {
        match self.target {
            Target::F1 => "f1, mutate2 only".into(),
            Target::Gap => format!("gap, P(mutate1) = {}", self.p_uniform),
        }
    }
    /// Each run's start-side mass at checkpoint `i`.
    fn masses(&self, i: usize) -> Vec<f64> {
        self.sides.iter().map(|r| r[i].0).collect()
    }
    fn crossings(&self, i: usize) -> f64 {
        mean(&self.sides.iter().map(|r| r[i].1 as f64).collect::<Vec<_>>())
    }
    /// Runs that have crossed at least once by checkpoint `i`.
    fn crossed(&self, i: usize) -> usize {
        self.sides.iter().filter(|r| r[i].1 > 0).count()
    }
}

/// Everything `ergodicity` measured.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Measurements {
    pub panels: Vec<Panel>,
    /// f1 with mutate2 only, then the gap target for each swept P(mutate1).
    pub cases: Vec<Case>,
}

pub struct Ergodicity;

fn edges(bins: usize) -> Vec<f64> {
    (0..=bins).map(|k| k as f64 / bins as f64).collect()
}

/// Exact bin probabilities of f1 or of the gap target.
fn exact(target: Target, bins: usize, h: f64) -> Vec<f64> {
    let i_gap = f1_gap_integral(0.0, 1.0, h);
    edges(bins)
        .windows(2)
        .map(|w| match target {
            Target::F1 => f1_mass(w[0], w[1]),
            Target::Gap => f1_gap_integral(w[0], w[1], h) / i_gap,
        })
        .collect()
}

mod analyse;
mod draw;
mod judge;

pub use analyse::Analysis;

impl Experiment for Ergodicity {
    const NAME: &'static str = "ergodicity";
    const SLIDES: &'static str = "28–30";
    const SUMMARY: &'static str = "mutate2 alone: ergodic but slow on f1, not ergodic on a target with a zero gap; periodic uniform x' (slide 30) fixes it — side masses, crossings, rank R̂ and bulk/tail ESS of chains started apart, L1 error vs time for the mutate1 probability";
    type Params = Params;
    type Measurements = Measurements;
    type Analysis = Analysis;

    fn work(p: &Params) -> Option<f64> {
        let cases = 1.0 + p.sweep.len() as f64;
        Some(
            3.0 * p.panel_mutations as f64
                + cases
                    * (p.runs as f64 * p.mutations as f64
                        + p.ess_chains as f64 * p.ess_mutations as f64),
        )
    }

    fn measure(p: &Params, ctx: &Ctx) -> Result<Measurements> {
        let h = p.gap_half_width;
        let f1_target = Interval {
            lo: 0.0,
            hi: 1.0,
            f: f1,
        };
        let gap = F1Gap { h };
        let bar = ctx.progress(3 + 2 * (1 + p.sweep.len() as u64), Self::NAME);

        // --- The slides' histograms: one run of 10,000 mutations each.
        let mut panels = Vec::new();
        for (target, pu) in [
            (Target::F1, 0.0),
            (Target::Gap, 0.0),
            (Target::Gap, p.panel_fix),
        ] {
            let rng = metro::rng::stream(ctx.seed_for(&format!("panel {target:?} {pu}")), 0);
            let m = strategy(pu, p.walk_width);
            let mut rec = (Histogram::new(0.0, 1.0, p.panel_bins), Sides::new(p.x0));
            match target {
                Target::F1 => {
                    Chain::new(&f1_target, m, p.x0, rng)?.run(p.panel_mutations, &mut rec)?
                }
                Target::Gap => Chain::new(&gap, m, p.x0, rng)?.run(p.panel_mutations, &mut rec)?,
            }
            let (hist, sides) = rec;
            panels.push(Panel {
                target,
                p_uniform: pu,
                l1: l1_error(&hist.masses(), &exact(target, p.panel_bins, h)),
                density: hist.density(),
                crossings: sides.crossings,
            });
            bar.inc(1);
        }

        // --- Many runs of each case: L1 error, start-side mass, crossings.
        let mut marks = checkpoints(100, p.mutations, 4);
        marks.extend([p.panel_mutations, p.goal_mutations]);
        marks.sort_unstable();
        marks.dedup();
        let measure = |s: &Sides| (s.fraction_on_side_of(p.x0), s.crossings);
        let (f1_exact, gap_exact) = (
            exact(Target::F1, p.error_bins, h),
            exact(Target::Gap, p.error_bins, h),
        );
        let study = |reference| L1Study {
            lo: 0.0,
            hi: 1.0,
            reference,
            checkpoints: &marks,
            runs: p.runs,
            start: Start::At(p.x0),
            recording: Recording::ExpectedValues,
        };
        // f1 with mutate2 only, then the gap target for each swept
        // P(mutate1): timed in interleaved rounds, run k of every case in
        // round k, each from its own seed.
        let arms: Vec<(Target, f64, u64)> =
            std::iter::once((Target::F1, 0.0, ctx.seed_for("f1 mutate2 only")))
                .chain(
                    p.sweep
                        .iter()
                        .map(|&pu| (Target::Gap, pu, ctx.seed_for(&format!("gap p={pu}")))),
                )
                .collect();
        let extra = || Sides::new(p.x0);
        let per_case = interleaved(p.runs, &arms, |&(target, pu, seed), k| {
            let rng = metro::rng::stream(seed, k as u64);
            let m = strategy(pu, p.walk_width);
            match target {
                Target::F1 => study(&f1_exact).run_one_with(&f1_target, &m, rng, &extra, &measure),
                Target::Gap => study(&gap_exact).run_one_with(&gap, &m, rng, &extra, &measure),
            }
        });
        bar.inc(arms.len() as u64);
        // How well each case mixes, from chains started apart: the cases in
        // parallel, each from its own seed.
        let mixings = each_in_parallel(&arms, |&(target, pu, _)| {
            let m = strategy(pu, p.walk_width);
            let seed = ctx.seed_for(&format!("mixing {target:?} {pu}"));
            let (range, bins, n, c) = ((0.0, 1.0), p.error_bins, p.ess_mutations, p.ess_chains);
            match target {
                Target::F1 => mixing_of(&f1_target, &m, range, bins, n, c, seed),
                Target::Gap => mixing_of(&gap, &m, range, bins, n, c, seed),
            }
        });
        bar.inc(arms.len() as u64);
        let mut cases = Vec::new();
        for ((&(target, pu, _), runs), mixing) in arms.iter().zip(per_case).zip(mixings) {
            let kinds = strategy(pu, p.walk_width).kinds();
            let (outcome, sides) = L1Outcome::collect(runs, kinds)?;
            cases.push(Case {
                target,
                p_uniform: pu,
                outcome,
                sides,
                mixing: mixing?,
            });
        }
        bar.finish_and_clear();
        Ok(Measurements { panels, cases })
    }

    fn analyse(run: &RunOf<Self>) -> Analysis {
        analyse::analyse(run)
    }

    fn judge(run: &RunOf<Self>, a: &Analysis) -> Vec<Claim> {
        judge::judge(&run.params, a)
    }

    fn draw(run: &RunOf<Self>, a: &Analysis, report: &mut Report) -> Result<()> {
        draw::draw(run, a, report)
    }
}
