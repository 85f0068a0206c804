//! Every statistic of `mutate-mix`, computed once from the measurements.

use serde::Serialize;

use metro::curve::{CurvePoint, efficiency_ratio, off_regime};
use metro::experiment::RunOf;
use metro::oned::{L1Outcome, Mixing, Recording};
use metro::stats::interval::{self, Estimate, difference, difference_at};
use metro::verdict::Parts;

use super::{Measurements, MutateMix, Params, Shape, StrategyRuns};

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
    pub(super) fn strategy(&self, key: &str) -> &StrategyAnalysis {
        self.strategies
            .iter()
            .find(|s| s.strategy == key)
            .expect("strategy analysed")
    }
    pub(super) fn cell(&self, shape: Shape, recording: Recording, strategy: &str) -> Estimate {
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

pub(super) fn analyse(run: &RunOf<MutateMix>) -> Analysis {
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
