//! Every number the page states, once: each method's summary, slide 44's
//! spread ratio, the parts of the "near the best size", "beats both ends"
//! and "acceptance in between" claims, the MSE and efficiency ratios, and
//! the sweeps.

use serde::Serialize;

use crate::image::summary::summary;
use crate::image::{Efficiency, MethodRuns, MethodSummary, Region};
use metro::experiment::RunOf;
use metro::stats::Estimate;
use metro::stats::interval::{self, Scale, difference_at, ratio_of_means};
use metro::verdict::Parts;

use super::ExponentialMutation;

#[derive(Debug, Clone, Serialize)]
pub struct Analysis {
    /// Every configuration measured, stratified first.
    pub methods: Vec<MethodSummary>,
    /// Largest / smallest mean whole-image RMSE over the sizes, exponential
    /// over fixed (jackknife over seeds), and each side's as measured.
    pub spread_ratio_exponential_over_fixed: Estimate,
    pub spread_exponential: f64,
    pub spread_fixed: f64,
    /// Mean RMSE ratio exponential / each fixed size of the sweep.
    pub rmse_ratio_vs_each_fixed_size: Parts,
    /// Whole-image MSE ratio exponential / the fixed sizes at the sweep's
    /// two ends.
    pub mse_ratio_vs_fixed_ends: Parts,
    /// Acceptance exponential − the fixed sizes at the two ends (Welch).
    pub acceptance_minus_fixed_ends: Parts,
    /// Whole-image MSE ratio exponential / slide 41's fixed box.
    pub mse_ratio_vs_fixed: Estimate,
    pub efficiency_vs_stratified_bright: Efficiency,
    pub efficiency_vs_fixed_whole: Efficiency,
    pub sweeps: Sweeps,
}

/// A sweep's points: the swept value and its configuration's numbers.
#[derive(Debug, Clone, Serialize)]
pub struct SweepPoint {
    /// Size s (px) or ratio rmax/rmin.
    pub at: f64,
    pub key: String,
    pub label: String,
    pub rmse: Estimate,
    pub acceptance: Estimate,
}

#[derive(Debug, Clone, Serialize)]
pub struct Sweeps {
    pub fixed: Vec<SweepPoint>,
    pub centred: Vec<SweepPoint>,
    pub ratio: Vec<SweepPoint>,
}

/// Largest over smallest of the group means of `groups` under the resample `ix`.
fn spread(groups: &[Vec<f64>], ix: &[&[usize]]) -> f64 {
    let means: Vec<f64> = groups
        .iter()
        .zip(ix)
        .map(|(g, ix)| ix.iter().map(|&i| g[i]).sum::<f64>() / ix.len() as f64)
        .collect();
    let (lo, hi) = means
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), &e| (a.min(e), b.max(e)));
    hi / lo
}

/// [`spread`] of the groups as measured.
fn spread_of(groups: &[Vec<f64>]) -> f64 {
    let all: Vec<Vec<usize>> = groups.iter().map(|g| (0..g.len()).collect()).collect();
    let ix: Vec<&[usize]> = all.iter().map(Vec::as_slice).collect();
    spread(groups, &ix)
}

fn sweep(v: &[(f64, &MethodRuns)]) -> Vec<SweepPoint> {
    v.iter()
        .map(|(at, x)| SweepPoint {
            at: *at,
            key: x.key.clone(),
            label: x.label.clone(),
            rmse: interval::mean(&x.rmse(Region::Whole)),
            acceptance: interval::mean(&x.acceptance(1)),
        })
        .collect()
}

pub(super) fn analyse(run: &RunOf<ExponentialMutation>) -> Analysis {
    let m = &run.measurements;
    let (strat, fix, exp) = (
        m.method("stratified"),
        m.method("fixed"),
        m.method("exponential"),
    );
    let fixed = m.sweep(&m.fixed_sweep);
    let centred = m.sweep(&m.centred_sweep);
    let whole = |x: &MethodRuns| x.rmse(Region::Whole);

    let groups: Vec<Vec<f64>> = centred
        .iter()
        .chain(&fixed)
        .map(|(_, x)| whole(x))
        .collect();
    let sizes: Vec<usize> = groups.iter().map(Vec::len).collect();
    let k = centred.len();
    // A smooth function of the groups' means while each side's largest
    // and smallest are distinct sizes, which the sweep's decades make so.
    let spread_ratio = interval::jackknife(&sizes, Scale::Log, |ix| {
        spread(&groups[..k], &ix[..k]) / spread(&groups[k..], &ix[k..])
    });

    let exp_whole = whole(exp);
    let near = Parts::of(|level| {
        fixed
            .iter()
            .map(|(_, f)| interval::ratio_of_means_at(&exp_whole, &whole(f), level))
            .collect()
    });
    let (f0, f1) = (fixed[0].1, fixed[fixed.len() - 1].1);
    let ends = Parts::of(|level| {
        [f0, f1]
            .iter()
            .map(|f| {
                interval::ratio_of_means_at(&exp.mse(Region::Whole), &f.mse(Region::Whole), level)
            })
            .collect()
    });
    let acc = |x: &MethodRuns| x.acceptance(1);
    let between = Parts::of(|level| {
        vec![
            difference_at(&acc(exp), &acc(f0), level),
            difference_at(&acc(exp), &acc(f1), level),
        ]
    });
    let (eb, sb) = (exp.curve(Region::Bright), strat.curve(Region::Bright));
    let (ew, fw) = (exp.curve(Region::Whole), fix.curve(Region::Whole));
    Analysis {
        methods: MethodSummary::all(&m.methods),
        spread_ratio_exponential_over_fixed: spread_ratio,
        spread_exponential: spread_of(&groups[..k]),
        spread_fixed: spread_of(&groups[k..]),
        rmse_ratio_vs_each_fixed_size: near,
        mse_ratio_vs_fixed_ends: ends,
        acceptance_minus_fixed_ends: between,
        mse_ratio_vs_fixed: ratio_of_means(&exp.mse(Region::Whole), &fix.mse(Region::Whole)),
        efficiency_vs_stratified_bright: Efficiency::of(("exponential", &eb), ("stratified", &sb)),
        efficiency_vs_fixed_whole: Efficiency::of(("exponential", &ew), ("fixed", &fw)),
        sweeps: Sweeps {
            fixed: sweep(&fixed),
            centred: sweep(&centred),
            ratio: sweep(&m.sweep(&m.ratio_sweep)),
        },
    }
}

impl Analysis {
    pub fn method(&self, key: &str) -> &MethodSummary {
        summary(&self.methods, key)
    }
}
