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

use serde::{Deserialize, Serialize};

use metro::curve::{CurvePoint, checkpoints, vs_time};
use metro::engine::{Chain, Mutation, Recorder};
use metro::error::Result;
use metro::experiment::{Ctx, Experiment, RunOf};
use metro::mutations::{Mix2, Uniform, Walk, uniform_or_walk};
use metro::oned::{
    Interval, L1Outcome, L1Study, Mixing, Recording, Start, each_in_parallel, interleaved,
    mixing_of,
};
use metro::params::{in_range, left_open, list, open, probability};
use metro::plot::{Corner, HistPanel, Line, LineChart, save_histograms};
use metro::report::{Report, num, pm};
use metro::stats::interval::{self, Estimate, Scale, mean_at};
use metro::stats::{Histogram, l1_error, mean};
use metro::targets::{F1Gap, f1, f1_gap, f1_gap_integral, f1_mass};
use metro::verdict::{Claim, Parts, Test};

use crate::mutate_mix::{MIXING_HEADERS, mixing_row, mixing_text};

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
            let kinds = strategy(pu, p.walk_width).kind_names();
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
        analyse(run)
    }

    fn judge(run: &RunOf<Self>, a: &Analysis) -> Vec<Claim> {
        judge(&run.params, a)
    }

    fn draw(run: &RunOf<Self>, a: &Analysis, _claims: &[Claim], report: &mut Report) -> Result<()> {
        let fig_hist = histograms(run, report)?;
        let figs = curves(run, a, report)?;
        intro(&run.params, a, report);
        report.heading("Slides 28–30: one chain each");
        report.figure(&fig_hist, "histograms of the three cases");
        report.heading("Mass on the start side and crossings");
        let [fig_mass, fig_cross, fig_l1] = figs;
        report.figures_side_by_side(&[
            (
                fig_mass,
                "how far each run's start-side mass is from 0.5".into(),
            ),
            (fig_cross, "crossings of x = 0.5 per run".into()),
        ]);
        report.heading("Slide 30's fix: L1 error against run time");
        report.figure(&fig_l1, "L1 vs run time for each P(mutate1)");
        cases_table(&run.params, a, report);
        mixing(&run.params, a, report);
        Ok(())
    }
}

/// One case, summarised at the panel's length, the goal's and the last
/// checkpoint.
#[derive(Debug, Clone, Serialize)]
pub struct CaseAnalysis {
    pub name: String,
    pub p_uniform: f64,
    pub runs: usize,
    /// Mean start-side mass over runs (truth 0.5).
    pub start_side_mass_at_panel: Estimate,
    pub start_side_mass_final: Estimate,
    /// Mean crossings per run, and runs that crossed at least once.
    pub crossings_at_panel: f64,
    pub crossings_final: f64,
    pub crossed_at_panel: usize,
    pub crossed_final: usize,
    pub l1_at_goal: Estimate,
    pub l1_final: Estimate,
    /// Mean L1 error (95% band) and median run time at every checkpoint.
    pub l1_curve: Vec<CurvePoint>,
    /// Mean over runs of |start-side mass − 0.5| at every checkpoint.
    pub start_side_distance: Vec<(u64, Estimate)>,
    /// Mean crossings per run at every checkpoint.
    pub crossings_curve: Vec<(f64, f64)>,
    pub acceptance: f64,
    pub mutations_per_second: f64,
    pub mixing: Mixing,
    pub flagged_by: Vec<String>,
}

/// Estimates of one claim over several swept P(mutate1).
#[derive(Debug, Clone, Serialize)]
pub struct SweepParts {
    pub p_uniform: Vec<f64>,
    pub parts: Parts,
}

/// mutate2 alone on the gap target, a fact of the mutation (never judged).
#[derive(Debug, Clone, Serialize)]
pub struct NeverCrosses {
    /// Runs whose start side kept mass 1.0 and that never crossed, at every checkpoint.
    pub kept: usize,
    pub runs: usize,
    pub checkpoints: usize,
    pub crossings_final: f64,
}

/// Every statistic `ergodicity` states.
#[derive(Debug, Clone, Serialize)]
pub struct Analysis {
    /// f1 with mutate2 only, then the gap target for each swept P(mutate1).
    pub cases: Vec<CaseAnalysis>,
    /// f1, mutate2 alone: |mass − 0.5| at the last checkpoint over that at
    /// the panel's length (jackknife, log scale).
    pub excess_left_f1: Estimate,
    /// Start-side mass at the last checkpoint of every gap case with P(mutate1) > 0.
    pub fix_mass_final: Option<SweepParts>,
    /// L1 error at `goal_mutations` of every gap case with P(mutate1) ≥ 0.01.
    pub l1_at_goal: Option<SweepParts>,
    pub gap_mutate2_alone: Option<NeverCrosses>,
    pub steps: Vec<u64>,
}

fn analyse_case(p: &Params, c: &Case) -> CaseAnalysis {
    let runs = &c.outcome.runs;
    let steps = runs.steps();
    let i_panel = runs.index_of(p.panel_mutations).expect("checkpoint");
    let i_goal = runs.index_of(p.goal_mutations).expect("checkpoint");
    let i_last = steps.len() - 1;
    let l1_curve = runs.mean();
    let lp = l1_curve.last().expect("checkpoints");
    CaseAnalysis {
        name: c.name(),
        p_uniform: c.p_uniform,
        runs: c.sides.len(),
        start_side_mass_at_panel: interval::mean(&c.masses(i_panel)),
        start_side_mass_final: interval::mean(&c.masses(i_last)),
        crossings_at_panel: c.crossings(i_panel),
        crossings_final: c.crossings(i_last),
        crossed_at_panel: c.crossed(i_panel),
        crossed_final: c.crossed(i_last),
        l1_at_goal: interval::mean(&runs.errors_at(i_goal)),
        l1_final: interval::mean(&runs.errors_at(i_last)),
        mutations_per_second: lp.steps as f64 / lp.seconds.0,
        l1_curve,
        start_side_distance: steps
            .iter()
            .enumerate()
            .map(|(i, &n)| {
                let d: Vec<f64> = c.masses(i).iter().map(|m| (m - 0.5).abs()).collect();
                (n, interval::mean(&d))
            })
            .collect(),
        crossings_curve: steps
            .iter()
            .enumerate()
            .map(|(i, &n)| (n as f64, c.crossings(i)))
            .collect(),
        acceptance: c.outcome.total_acceptance().rate(),
        mixing: c.mixing,
        flagged_by: c.mixing.flagged_by(),
    }
}

fn analyse(run: &RunOf<Ergodicity>) -> Analysis {
    let (p, m) = (&run.params, &run.measurements);
    let a = &m.cases[0];
    let runs = &a.outcome.runs;
    let i_panel = runs.index_of(p.panel_mutations).expect("checkpoint");
    let i_goal = runs.index_of(p.goal_mutations).expect("checkpoint");
    let i_last = runs.steps().len() - 1;
    // How much of the start-up excess is left at the end: a ratio of two
    // means of the same runs, so one group: each left-out run leaves both.
    let (early, late) = (a.masses(i_panel), a.masses(i_last));
    let excess_left_f1 = interval::jackknife(&[early.len()], Scale::Log, |ix| {
        let m = |v: &[f64]| interval::mean_of(v, ix[0]);
        (m(&late) - 0.5).abs() / (m(&early) - 0.5).abs()
    });
    let fixed: Vec<&Case> = m
        .cases
        .iter()
        .skip(1)
        .filter(|c| c.p_uniform > 0.0)
        .collect();
    let sweep_parts = |cases: &[&Case], at: &dyn Fn(&Case, f64) -> Estimate| {
        (!cases.is_empty()).then(|| SweepParts {
            p_uniform: cases.iter().map(|c| c.p_uniform).collect(),
            parts: Parts::of(|level| cases.iter().map(|c| at(c, level)).collect()),
        })
    };
    let big: Vec<&Case> = fixed
        .iter()
        .copied()
        .filter(|c| c.p_uniform >= 0.01)
        .collect();
    let gap_mutate2_alone = m
        .cases
        .iter()
        .skip(1)
        .find(|c| c.p_uniform == 0.0)
        .map(|c0| NeverCrosses {
            kept: c0
                .sides
                .iter()
                .filter(|r| r.iter().all(|&(m, n)| m == 1.0 && n == 0))
                .count(),
            runs: c0.sides.len(),
            checkpoints: c0.sides.first().map_or(0, Vec::len),
            crossings_final: c0.crossings(c0.outcome.runs.steps().len() - 1),
        });
    Analysis {
        cases: m.cases.iter().map(|c| analyse_case(p, c)).collect(),
        excess_left_f1,
        fix_mass_final: sweep_parts(&fixed, &|c, level| mean_at(&c.masses(i_last), level)),
        l1_at_goal: sweep_parts(&big, &|c, level| {
            mean_at(&c.outcome.runs.errors_at(i_goal), level)
        }),
        gap_mutate2_alone,
        steps: runs.steps(),
    }
}

fn judge(p: &Params, an: &Analysis) -> Vec<Claim> {
    let a = &an.cases[0];
    let n_last = *an.steps.last().expect("checkpoints");
    let mut claims = Vec::new();

    claims.push(Claim::new(
        format!(
            "mutate2 alone on f1 is inefficient (slides 28–29): after {} mutations the start side still holds more than its true 0.5",
            p.panel_mutations
        ),
        a.start_side_mass_at_panel.above(0.5),
        format!(
            "start-side mass over runs; {} crossings per run on average, {} of {} runs never crossed",
            num(a.crossings_at_panel),
            a.runs - a.crossed_at_panel,
            a.runs
        ),
    ).id("slide28-mutate2-inefficient-on-f1"));
    let left = an.excess_left_f1;
    claims.push(Claim::all(
        "…but ergodic, so \"still unbiased in the limit\" (slide 29): the start-side excess over 0.5 shrinks below half of what it was at the panel's length, and every run crosses",
        vec![left.below(0.5), Test::fact(a.crossed_final == a.runs, a.runs)],
        format!(
            "|mass − 0.5| at {n_last} over that at {}: {}; start-side mass {} at {n_last}; {} crossings per run; {} of {} runs crossed",
            p.panel_mutations,
            left.show(),
            a.start_side_mass_final.show(),
            num(a.crossings_final),
            a.crossed_final,
            a.runs
        ),
    ).id("slide29-mutate2-ergodic-on-f1"));

    let per_p = |sp: &SweepParts| {
        sp.p_uniform
            .iter()
            .zip(&sp.parts.at_95)
            .map(|(pu, e)| format!("{pu}: {}", e.show()))
            .collect::<Vec<_>>()
            .join(", ")
    };
    if let Some(fix) = &an.fix_mass_final {
        let t = p.mass_tolerance;
        claims.push(Claim::every_of(
            format!(
                "Slide 30's fix works for every swept P(mutate1) > 0: by {n_last} mutations the start-side mass is within {t} of 0.5"
            ),
            &fix.parts,
            |_, e| e.equals(0.5, t),
            format!(
                "start-side mass per P(mutate1): {} ({} intervals)",
                per_p(fix),
                fix.parts.len()
            ),
        ).id("slide30-fix-balances-sides"));
    }
    if let Some(goal) = &an.l1_at_goal {
        claims.push(
            Claim::every_of(
                format!(
                    "With P(mutate1) ≥ 0.01 the L1 error falls below {} by {} mutations",
                    p.l1_goal, p.goal_mutations
                ),
                &goal.parts,
                |_, e| e.below(p.l1_goal),
                format!(
                    "mean L1 per P(mutate1): {} ({} intervals)",
                    per_p(goal),
                    goal.parts.len()
                ),
            )
            .id("slide30-fix-reaches-l1-goal"),
        );
    }
    claims
}

/// The three panels of slides 28–30, one run each.
fn histograms(run: &RunOf<Ergodicity>, report: &mut Report) -> Result<String> {
    let (p, m) = (&run.params, &run.measurements);
    let dir = report.dir().to_path_buf();
    let h = p.gap_half_width;
    let i_gap = f1_gap_integral(0.0, 1.0, h);
    let fine: Vec<f64> = (0..=400).map(|i| i as f64 / 400.0).collect();
    let panels: Vec<HistPanel> = m
        .panels
        .iter()
        .map(|pn| {
            let title = match (pn.target, pn.p_uniform > 0.0) {
                (Target::F1, _) => "f1, mutate2 only".to_string(),
                (Target::Gap, false) => "gap target, mutate2 only".to_string(),
                (Target::Gap, true) => {
                    format!("gap target, {}% mutate1", num(100.0 * pn.p_uniform))
                }
            };
            HistPanel {
                title: format!("{title}: {} crossings, L1 = {:.2}", pn.crossings, pn.l1),
                edges: edges(p.panel_bins),
                density: pn.density.clone(),
                reference: fine
                    .iter()
                    .map(|&x| {
                        let y = match pn.target {
                            Target::F1 => 12.0 * f1(x),
                            Target::Gap => f1_gap(x, h) / i_gap,
                        };
                        (x, y)
                    })
                    .collect(),
                reference_name: "exact pdf".into(),
            }
        })
        .collect();
    save_histograms(
        &dir,
        "histograms",
        &format!(
            "{} mutations from x0 = {} (one run each, expected-values recording)",
            p.panel_mutations, p.x0
        ),
        &panels,
        3,
    )
}

/// Start-side distance, crossings and L1 error against run time, one line
/// per case.
fn curves(run: &RunOf<Ergodicity>, a: &Analysis, report: &mut Report) -> Result<[String; 3]> {
    let p = &run.params;
    let dir = report.dir().to_path_buf();
    let mut mass_fig = LineChart::new(
        format!(
            "Distance of the start-side mass from its true 0.5 (mean of {} runs, 95% band)",
            p.runs
        ),
        "mutations",
        "mean over runs of |start-side mass − 0.5|",
    )
    .log_log()
    .legend_at(Corner::LowerLeft);
    let mut cross_fig = LineChart::new(
        format!(
            "Crossings of x = 0.5 vs chain length (mean of {} runs)",
            p.runs
        ),
        "mutations",
        "crossings per run",
    )
    .log_log()
    .legend_at(Corner::UpperLeft);
    let mut l1_fig = LineChart::new(
        format!(
            "L1 error vs run time per P(mutate1) on the gap target (mean of {} runs, 95% band)",
            p.runs
        ),
        "run time of one chain (s)",
        format!("L1 error, {} bins", p.error_bins),
    )
    .log_log()
    .legend_at(Corner::LowerLeft);
    for (k, c) in a.cases.iter().enumerate() {
        let distance: Vec<(f64, f64, f64, f64)> = c
            .start_side_distance
            .iter()
            .map(|&(n, e)| (n as f64, e.value, e.lo.max(e.value / 20.0), e.hi))
            .collect();
        let crossings = &c.crossings_curve;
        let never = crossings.iter().all(|&(_, v)| v == 0.0);
        let name = c.name.clone();
        let mut line = Line::new(name.clone(), distance.iter().map(|d| (d.0, d.1)).collect())
            .with_band(distance.iter().map(|d| (d.0, d.2, d.3)).collect());
        let mut l1_line = Line::mean_vs_time(
            if k == 0 {
                "f1 (no gap), mutate2 only".to_string()
            } else {
                name.replace("gap, ", "")
            },
            &c.l1_curve,
        );
        let mut cline = Line::new(
            if never {
                format!("{name} (0 crossings: not drawn)")
            } else {
                name.clone()
            },
            crossings.clone(),
        );
        if k == 0 {
            line = line.dashed();
            cline = cline.dashed();
            l1_line = l1_line.dashed();
        }
        mass_fig = mass_fig.line(line);
        cross_fig = cross_fig.line(cline);
        l1_fig = l1_fig.line(l1_line);
        report.series(&format!("error_vs_time:{name}"), &vs_time(&c.l1_curve));
        report.series(
            &format!("start_side_distance:{name}"),
            &distance.iter().map(|d| (d.0, d.1)).collect::<Vec<_>>(),
        );
        report.series(&format!("crossings:{name}"), crossings);
    }
    Ok([
        mass_fig.save(&dir, "start_side_mass")?,
        cross_fig.save(&dir, "crossings")?,
        l1_fig.save(&dir, "gap_l1_vs_time")?,
    ])
}

fn intro(p: &Params, a: &Analysis, report: &mut Report) {
    let h = p.gap_half_width;
    report.text(&format!(
        "f1(x) = (x − 0.5)² on [0, 1]; the gap target is f1 set to 0 where |x − 0.5| < {h}. \
         mutate2: x' = x + {w}(ξ − 0.5), reach ±{r}, less than the gap's width {gw}; mutate1: x' = ξ. \
         Every chain starts at x0 = {x0} and records expected values (slide 15). On both targets the \
         true mass left of 0.5 is 0.5. A crossing is a step whose new state is on the other side of \
         0.5. The L1 error is Σ_k |p̂_k − p_k| over {b} bins against the exact bin probabilities; \
         run time is the median over runs, the cases timed in interleaved rounds (round k runs run k \
         of each case, in an order rotated from round to round). Intervals are 95% (Student's t over \
         runs; Bonferroni where a claim rests on several).",
        w = p.walk_width,
        r = p.walk_width / 2.0,
        gw = 2.0 * h,
        x0 = p.x0,
        b = p.error_bins
    ));
    // A fact of the mutation, not a verdict: a step of at most ±r never
    // crosses a gap wider than 2r, so no run can say otherwise.
    if let Some(c0) = &a.gap_mutate2_alone {
        report.text(&format!(
            "On the gap target mutate2 alone cannot be ergodic, by construction: its reach ±{r} is less \
             than the gap's width {gw}, so a chain never leaves the side it starts on. The runs show it \
             ({} of {} runs keep mass 1.0 on the start side at every one of {} checkpoints, {} crossings per \
             run), which is why it is stated here and not judged below.",
            c0.kept,
            c0.runs,
            c0.checkpoints,
            num(c0.crossings_final),
            r = p.walk_width / 2.0,
            gw = 2.0 * h,
        ));
    }
}

/// Each case at the panel's length, the goal's and the last checkpoint.
fn cases_table(p: &Params, a: &Analysis, report: &mut Report) {
    let n_last = *a.steps.last().expect("checkpoints");
    let show_goal = p.goal_mutations != n_last;
    let show = |e: Estimate| pm(e.value, e.half_width());
    let rows: Vec<Vec<String>> = a
        .cases
        .iter()
        .map(|c| {
            let mut row = vec![
                c.name.clone(),
                show(c.start_side_mass_at_panel),
                show(c.start_side_mass_final),
                format!("{} / {}", num(c.crossings_at_panel), num(c.crossings_final)),
                format!("{} of {}", c.crossed_at_panel, c.runs),
            ];
            if show_goal {
                row.push(show(c.l1_at_goal));
            }
            row.extend([
                show(c.l1_final),
                num(c.acceptance),
                num(c.mutations_per_second),
            ]);
            row
        })
        .collect();
    let mut headers: Vec<String> = vec![
        "case".into(),
        format!("start-side mass at {} (± 95%)", p.panel_mutations),
        format!("start-side mass at {n_last}"),
        format!("crossings at {} / {n_last}", p.panel_mutations),
        format!("runs crossed by {}", p.panel_mutations),
    ];
    if show_goal {
        headers.push(format!("L1 at {}", p.goal_mutations));
    }
    headers.extend([
        format!("L1 at {n_last}"),
        "acceptance".into(),
        "mutations/s".into(),
    ]);
    let hdr: Vec<&str> = headers.iter().map(|h| h.as_str()).collect();
    report.table(&hdr, &rows);
}

/// How chains started apart mixed, case by case.
fn mixing(p: &Params, a: &Analysis, report: &mut Report) {
    report.heading("Mixing: chains started apart");
    let mut headers = MIXING_HEADERS;
    headers[0] = "case";
    let rows: Vec<Vec<String>> = a
        .cases
        .iter()
        .map(|c| mixing_row(c.name.clone(), &c.mixing, p.error_bins))
        .collect();
    report.table(&headers, &rows);
    let (flagged, clear): (Vec<&CaseAnalysis>, Vec<&CaseAnalysis>) =
        a.cases.iter().partition(|c| !c.flagged_by.is_empty());
    let names = |cs: &[&CaseAnalysis]| {
        if cs.is_empty() {
            "none".to_string()
        } else {
            cs.iter()
                .map(|c| c.name.clone())
                .collect::<Vec<_>>()
                .join("; ")
        }
    };
    report.text(&format!(
        "Every run above starts at x0 = {x0}, so those runs agree with one another even where none \
         has crossed: a stuck chain can hide behind others stuck the same way. These chains start \
         at stratified points of [0, 1], on both sides of 0.5, so chains that cannot or do not cross \
         disagree. Flagged: {f}. Not flagged: {c}.",
        x0 = p.x0,
        f = names(&flagged),
        c = names(&clear),
    ));
    report.text(&mixing_text(&a.cases[0].mixing));
}
