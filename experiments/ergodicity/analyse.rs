//! Every statistic of `ergodicity`, computed once from the measurements.

use serde::Serialize;

use metro::curve::CurvePoint;
use metro::experiment::RunOf;
use metro::oned::Mixing;
use metro::stats::interval::{self, Estimate, Scale, mean_at};
use metro::verdict::Parts;

use super::{Case, Ergodicity, Params};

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

pub(super) fn analyse(run: &RunOf<Ergodicity>) -> Analysis {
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
