//! What the image reports state of a method, computed once in an
//! experiment's analysis: its errors at the equal-samples checkpoint as
//! mean ± 95% over seeds, its MSE ratios to stratified, its acceptance, its
//! mean error curves, and equal-time efficiency ratios with the regime
//! condition they rest on.

use serde::Serialize;

use metro::curve::{CurvePoint, Runs, efficiency_ratio, off_regime};
use metro::stats::Estimate;
use metro::stats::interval::{self, ratio_of_means};

use super::{MethodRuns, Region};

/// Mean ± 95% (Student's t over the values), none for no values: a table
/// shows "—" there.
pub fn mean_of(values: &[f64]) -> Option<Estimate> {
    (!values.is_empty()).then(|| interval::mean(values))
}

/// One method's numbers, as its table row and `results.json` show them.
#[derive(Debug, Clone, Serialize)]
pub struct MethodSummary {
    pub key: String,
    pub label: String,
    /// RMSE by region at the equal-samples checkpoint, mean ± 95% over seeds.
    pub rmse: Estimate,
    pub rmse_bright: Estimate,
    pub rmse_dim: Estimate,
    /// MSE ratio to stratified's (ratio of arithmetic means, jackknife-t on
    /// the log scale); stratified's own is against itself.
    pub bright_mse_ratio_vs_stratified: Estimate,
    pub dim_mse_ratio_vs_stratified: Estimate,
    /// Per-run acceptance of the "new sample" and of the perturbation
    /// (empty for stratified), and their means.
    pub acceptance_new: Vec<f64>,
    pub acceptance_local: Vec<f64>,
    pub acceptance_new_mean: Option<Estimate>,
    pub acceptance_local_mean: Option<Estimate>,
    pub seconds_median: f64,
    pub b_hat: Vec<f64>,
    /// Mean error curves with 95% bands: drawn, and recorded as `series`.
    #[serde(skip)]
    pub curves: Curves,
}

/// Mean RMSE over seeds at every checkpoint, by region.
#[derive(Debug, Clone, Default)]
pub struct Curves {
    pub whole: Vec<CurvePoint>,
    pub bright: Vec<CurvePoint>,
    pub dim: Vec<CurvePoint>,
}

impl Curves {
    pub fn of(&self, region: Region) -> &[CurvePoint] {
        match region {
            Region::Whole => &self.whole,
            Region::Bright => &self.bright,
            Region::Dim => &self.dim,
        }
    }
}

impl MethodSummary {
    /// `x` measured against the stratified baseline `strat`.
    pub fn of(x: &MethodRuns, strat: &MethodRuns) -> MethodSummary {
        let mean = |region| interval::mean(&x.rmse(region));
        let ratio = |region| ratio_of_means(&x.mse(region), &strat.mse(region));
        let (new, local) = (x.acceptance(0), x.acceptance(1));
        MethodSummary {
            key: x.key.clone(),
            label: x.label.clone(),
            rmse: mean(Region::Whole),
            rmse_bright: mean(Region::Bright),
            rmse_dim: mean(Region::Dim),
            bright_mse_ratio_vs_stratified: ratio(Region::Bright),
            dim_mse_ratio_vs_stratified: ratio(Region::Dim),
            acceptance_new_mean: mean_of(&new),
            acceptance_local_mean: mean_of(&local),
            acceptance_new: new,
            acceptance_local: local,
            seconds_median: x.seconds(),
            b_hat: x.runs.iter().filter_map(|r| r.b_hat).collect(),
            curves: Curves {
                whole: x.curve(Region::Whole).mean(),
                bright: x.curve(Region::Bright).mean(),
                dim: x.curve(Region::Dim).mean(),
            },
        }
    }

    /// Every method of `methods` against the one keyed "stratified".
    pub fn all(methods: &[MethodRuns]) -> Vec<MethodSummary> {
        let strat = super::study::by_key(methods, "stratified");
        methods
            .iter()
            .map(|x| MethodSummary::of(x, strat))
            .collect()
    }
}

/// The summary of the method `key`; every key a report asks for was
/// measured, so a missing one is a bug.
pub fn summary<'a>(all: &'a [MethodSummary], key: &str) -> &'a MethodSummary {
    all.iter()
        .find(|m| m.key == key)
        .expect("method summarised")
}

/// Efficiency 1/(MSE·t) of one method over another's, and why it says
/// nothing of equal time when either curve is off MSE ∝ 1/t.
#[derive(Debug, Clone, Serialize)]
pub struct Efficiency {
    pub ratio: Estimate,
    pub off_regime: Option<String>,
}

impl Efficiency {
    /// `a` over `b`, each a (name, curves) pair.
    pub fn of(a: (&str, &Runs), b: (&str, &Runs)) -> Efficiency {
        Efficiency {
            ratio: efficiency_ratio(a.1, b.1),
            off_regime: off_regime(a, b),
        }
    }
}
