//! How far to trust a verdict: the intervals of [`super::interval`] and
//! [`crate::curve`], and the claim rules of [`crate::verdict`], run on
//! simulated experiments whose truth is known.
//!
//! - [`coverage`]: how often a nominal 95% interval of one kind contains the
//!   truth, at the sample sizes the experiments use (4 to 16 runs), on data
//!   like theirs: per-run MSEs that vary by a log-normal factor (σ from 0.3
//!   to 1), per-run squared errors with χ²₁ tails, ratios of two such groups,
//!   and error curves whose MSE falls as 1/t ([`Curve`]).
//! - [`verdicts`]: how often each claim kind says "holds" when its truth sits
//!   exactly on the threshold (a false holds), "fails" when the claim is true
//!   but only just (a false fails), and what it says when the claim is true
//!   with a margin (how often a few runs decide it at all).
//!
//! Everything is seeded: experiment `i` of a simulation draws from
//! `rng::stream(seed, i)`, so the counts are the same whatever the number of
//! threads (they are sums, reduced in index order). The `calibration`
//! experiment shows the whole table; `tests/calibration.rs` asserts the band
//! 93–97.5% on each kind's domain, and shows that a percentile bootstrap
//! ([`Kind::PercentileBootstrap`], the interval the jackknife replaced) falls
//! below it.

use std::collections::BTreeMap;

use rand_distr::{Binomial, Distribution, StandardNormal};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::curve::{self, ErrorPoint, Runs, Seconds};
use crate::rng::{self, Generator};
use crate::stats::interval::{self, Estimate, Interval, LEVEL, proportion_at};
use crate::verdict::{Claim, Status, Test};

/// Coverage a nominal 95% interval must reach on its domain…
pub const BAND_LO: f64 = 0.93;
/// …and must not exceed (wider than needed leaves claims unresolved).
pub const BAND_HI: f64 = 0.975;

/// Checkpoints of a simulated error curve: 100 to 100,000 steps, 4 per
/// decade, so its last decade (where efficiencies and time slopes are
/// fitted) has 5 checkpoints, like the experiments' curves.
pub const CURVE_STEPS: (u64, u64, usize) = (100, 100_000, 4);

/// First checkpoint of a simulated curve's steps slope (its last two decades,
/// as `integration` fits them).
pub const SLOPE_FROM: u64 = 1_000;

/// Seconds per step of a simulated curve.
const STEP_COST: f64 = 1e-6;

/// Log-standard deviation of a simulated run's times, shared by all its
/// checkpoints (a run on a busier core)…
pub const TIMING_RUN: f64 = 0.13;
/// …and of each checkpoint's time on top of it (jitter). Both as measured
/// on the committed `integration` report (48 runs of each of its six
/// curves, 2 cores): between runs 0.09 to 0.19 at the last decade's
/// checkpoints, jitter 0.03 to 0.06.
pub const TIMING_JITTER: f64 = 0.04;

/// Resamples of the percentile bootstrap, as the workbench used before the
/// jackknife replaced it.
pub const BOOTSTRAP_RESAMPLES: usize = 2000;

fn normal(rng: &mut Generator) -> f64 {
    StandardNormal.sample(rng)
}

/// The per-run values of one simulated group; each has mean 1.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Data {
    /// Normal, mean 1, standard deviation `sd`.
    Normal { sd: f64 },
    /// exp(σz − σ²/2): a per-run MSE that varies from run to run by a
    /// log-normal factor (σ = 1: a factor e either way is common).
    LogNormal { sigma: f64 },
    /// χ²ₖ/k: the squared error of one run of an unbiased estimator with
    /// Gaussian error (k = 1), or the mean of k of them.
    ChiSquare { k: u32 },
}

impl Data {
    pub fn draw(&self, rng: &mut Generator) -> f64 {
        match *self {
            Data::Normal { sd } => 1.0 + sd * normal(rng),
            Data::LogNormal { sigma } => (sigma * normal(rng) - 0.5 * sigma * sigma).exp(),
            Data::ChiSquare { k } => {
                (0..k.max(1)).map(|_| normal(rng).powi(2)).sum::<f64>() / k.max(1) as f64
            }
        }
    }

    /// `n` values.
    pub fn sample(&self, n: usize, rng: &mut Generator) -> Vec<f64> {
        (0..n).map(|_| self.draw(rng)).collect()
    }

    /// "log-normal σ = 0.6", "χ²₁", "normal sd = 0.3".
    pub fn label(&self) -> String {
        match *self {
            Data::Normal { sd } => format!("normal sd {sd}"),
            Data::LogNormal { sigma } => format!("log-normal σ {sigma}"),
            Data::ChiSquare { k: 1 } => "χ²₁".into(),
            Data::ChiSquare { k } => format!("χ²_{k}/{k}"),
        }
    }

    /// The log-normal σ, 0 for the others (how skewed the data is, for a
    /// domain).
    fn sigma(&self) -> f64 {
        match *self {
            Data::LogNormal { sigma } => sigma,
            _ => 0.0,
        }
    }
}

/// A simulated method's error curve: its runs' squared errors fall as 1/t,
/// with a per-run factor f_r = exp(σz − σ²/2) (mean 1), and its runs' times
/// to a checkpoint vary by [`TIMING_RUN`] and [`TIMING_JITTER`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Curve {
    /// Each run's squared error is exactly f_r·c/t at every checkpoint: the
    /// runs differ by a constant factor only (a chain whose mixing differs
    /// from run to run).
    Factor { sigma: f64 },
    /// Each run is the running mean of independent normal draws of variance
    /// f_r·c per unit of time: its squared error at a checkpoint is χ²₁-tailed
    /// around f_r·c/t and correlated along the run, as a Monte Carlo
    /// estimator's is.
    Running { sigma: f64 },
}

impl Curve {
    pub fn label(&self) -> String {
        match *self {
            Curve::Factor { sigma } => format!("MSE ∝ f_r/t, σ {sigma}"),
            Curve::Running { sigma: 0.0 } => "running mean (χ²₁)".into(),
            Curve::Running { sigma } => format!("running mean × f_r, σ {sigma}"),
        }
    }

    fn sigma(&self) -> f64 {
        match *self {
            Curve::Factor { sigma } | Curve::Running { sigma } => sigma,
        }
    }

    /// `n` runs whose efficiency 1/(MSE·t) is `efficiency`.
    pub fn runs(&self, n: usize, efficiency: f64, rng: &mut Generator) -> Runs {
        let (first, last, per_decade) = CURVE_STEPS;
        let steps = curve::checkpoints(first, last, per_decade);
        let c = 1.0 / efficiency;
        Runs::new(
            (0..n)
                .map(|_| {
                    let sigma = self.sigma();
                    let f = (sigma * normal(rng) - 0.5 * sigma * sigma).exp();
                    let slow = TIMING_RUN * normal(rng);
                    // Variance per step of the running mean's draws.
                    let v = f * c / STEP_COST;
                    let (mut sum, mut done) = (0.0f64, 0u64);
                    steps
                        .iter()
                        .map(|&s| {
                            let error = match self {
                                Curve::Factor { .. } => (v / s as f64).sqrt(),
                                Curve::Running { .. } => {
                                    sum += (v * (s - done) as f64).sqrt() * normal(rng);
                                    done = s;
                                    sum.abs() / s as f64
                                }
                            };
                            let jitter = TIMING_JITTER * normal(rng);
                            ErrorPoint {
                                steps: s,
                                seconds: Seconds(s as f64 * STEP_COST * (slow + jitter).exp()),
                                error,
                            }
                        })
                        .collect()
                })
                .collect(),
        )
    }
}

/// An interval kind the claims use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Kind {
    /// `interval::mean`: Student's t.
    Mean,
    /// `interval::difference`: Welch's t.
    Difference,
    /// `interval::proportion`: Clopper–Pearson.
    Proportion,
    /// `interval::ratio_of_means`: jackknife-t on the log scale.
    RatioOfMeans,
    /// `interval::sd_ratio`: jackknife-t on the log scale.
    SdRatio,
    /// `Runs::efficiency`: jackknife-t on the log scale.
    Efficiency,
    /// `curve::efficiency_ratio`: jackknife-t on the log scale.
    EfficiencyRatio,
    /// `Runs::time_slope`: jackknife-t.
    TimeSlope,
    /// `Runs::steps_slope`: jackknife-t.
    StepsSlope,
    /// The broken variant: a percentile bootstrap of a ratio of means (the
    /// interval the jackknife replaced), to show that the coverage test can
    /// fail.
    PercentileBootstrap,
}

impl Kind {
    /// What the report calls it.
    pub fn label(&self) -> &'static str {
        match self {
            Kind::Mean => "mean (Student t)",
            Kind::Difference => "difference of means (Welch)",
            Kind::Proportion => "proportion (Clopper–Pearson)",
            Kind::RatioOfMeans => "ratio of means (jackknife-t, log)",
            Kind::SdRatio => "ratio of standard deviations (jackknife-t, log)",
            Kind::Efficiency => "efficiency 1/(MSE·t) (jackknife-t, log)",
            Kind::EfficiencyRatio => "efficiency ratio (jackknife-t, log)",
            Kind::TimeSlope => "slope of ln MSE vs ln t (jackknife-t)",
            Kind::StepsSlope => "slope of ln RMSE vs ln steps (jackknife-t)",
            Kind::PercentileBootstrap => "ratio of means, percentile bootstrap (old, broken)",
        }
    }

    /// The function that computes it.
    pub fn api(&self) -> &'static str {
        match self {
            Kind::Mean => "interval::mean",
            Kind::Difference => "interval::difference",
            Kind::Proportion => "interval::proportion",
            Kind::RatioOfMeans => "interval::ratio_of_means",
            Kind::SdRatio => "interval::sd_ratio",
            Kind::Efficiency => "Runs::efficiency",
            Kind::EfficiencyRatio => "curve::efficiency_ratio",
            Kind::TimeSlope => "Runs::time_slope",
            Kind::StepsSlope => "Runs::steps_slope",
            Kind::PercentileBootstrap => "calibration::percentile_bootstrap_ratio",
        }
    }

    /// Every kind in use, then the broken variant.
    pub const ALL: [Kind; 10] = [
        Kind::Mean,
        Kind::Difference,
        Kind::Proportion,
        Kind::RatioOfMeans,
        Kind::SdRatio,
        Kind::Efficiency,
        Kind::EfficiencyRatio,
        Kind::TimeSlope,
        Kind::StepsSlope,
        Kind::PercentileBootstrap,
    ];
}

/// What one simulated experiment draws.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Dist {
    /// One group of n runs.
    One(Data),
    /// Two independent groups of n runs each (a, b); both have mean 1, so
    /// the true ratio is 1 and the true difference 0.
    Two(Data, Data),
    /// n Bernoulli trials of probability p.
    Bernoulli(f64),
    /// One method's n runs.
    Curve(Curve),
    /// Two methods' n runs each, of equal efficiency.
    Curves(Curve, Curve),
}

impl Dist {
    pub fn label(&self) -> String {
        match self {
            Dist::One(d) => d.label(),
            Dist::Two(a, b) if a == b => format!("{}, both", a.label()),
            Dist::Two(Data::LogNormal { sigma: a }, Data::LogNormal { sigma: b }) => {
                format!("log-normal σ {a} vs {b}")
            }
            Dist::Two(a, b) => format!("{} vs {}", a.label(), b.label()),
            Dist::Bernoulli(p) => format!("p = {p}"),
            Dist::Curve(c) => c.label(),
            Dist::Curves(a, b) if a == b => format!("{}, both", a.label()),
            Dist::Curves(Curve::Factor { sigma: a }, Curve::Factor { sigma: b }) => {
                format!("MSE ∝ f_r/t, σ {a} vs {b}")
            }
            Dist::Curves(a, b) => format!("{} vs {}", a.label(), b.label()),
        }
    }
}

/// The cells of the coverage table for per-run log-normal spreads `sigmas`
/// (sorted or not) and proportions `probabilities`: every interval kind on
/// the data it is computed from in the experiments, inside its domain and
/// beyond it, then the broken variant. The middle σ stands in where one
/// spread is enough (slopes, running-mean curves with a per-run factor).
pub fn cells(sigmas: &[f64], probabilities: &[f64]) -> Vec<(Kind, Dist)> {
    let mut sorted = sigmas.to_vec();
    sorted.sort_by(f64::total_cmp);
    sorted.dedup();
    let (lo, hi) = (sorted[0], sorted[sorted.len() - 1]);
    let mid = sorted[sorted.len() / 2];
    let ln = |sigma| Data::LogNormal { sigma };
    let chi = Data::ChiSquare { k: 1 };
    let mut out = Vec::new();
    out.push((Kind::Mean, Dist::One(Data::Normal { sd: 0.3 })));
    out.extend(sorted.iter().map(|&s| (Kind::Mean, Dist::One(ln(s)))));
    out.push((Kind::Mean, Dist::One(chi)));
    for kind in [Kind::Difference, Kind::RatioOfMeans] {
        out.extend(sorted.iter().map(|&s| (kind, Dist::Two(ln(s), ln(s)))));
        if hi > lo {
            out.push((kind, Dist::Two(ln(hi), ln(lo))));
        }
        out.push((kind, Dist::Two(chi, chi)));
        if kind == Kind::Difference {
            out.extend(
                probabilities
                    .iter()
                    .map(|&p| (Kind::Proportion, Dist::Bernoulli(p))),
            );
        }
    }
    out.push((
        Kind::SdRatio,
        Dist::Two(Data::Normal { sd: 0.3 }, Data::Normal { sd: 0.3 }),
    ));
    out.extend(
        sorted
            .iter()
            .map(|&s| (Kind::SdRatio, Dist::Two(ln(s), ln(s)))),
    );
    out.push((Kind::SdRatio, Dist::Two(chi, chi)));
    let factor = |sigma| Curve::Factor { sigma };
    let running = |sigma| Curve::Running { sigma };
    out.extend(
        sorted
            .iter()
            .map(|&s| (Kind::Efficiency, Dist::Curve(factor(s)))),
    );
    out.push((Kind::Efficiency, Dist::Curve(running(0.0))));
    out.push((Kind::Efficiency, Dist::Curve(running(mid))));
    out.extend(
        sorted
            .iter()
            .map(|&s| (Kind::EfficiencyRatio, Dist::Curves(factor(s), factor(s)))),
    );
    if hi > lo {
        out.push((Kind::EfficiencyRatio, Dist::Curves(factor(hi), factor(lo))));
    }
    out.push((
        Kind::EfficiencyRatio,
        Dist::Curves(running(0.0), running(0.0)),
    ));
    out.push((
        Kind::EfficiencyRatio,
        Dist::Curves(running(mid), running(mid)),
    ));
    out.push((Kind::TimeSlope, Dist::Curve(factor(mid))));
    out.push((Kind::TimeSlope, Dist::Curve(running(0.0))));
    out.push((Kind::TimeSlope, Dist::Curve(running(mid))));
    out.push((Kind::StepsSlope, Dist::Curve(running(0.0))));
    out.push((Kind::StepsSlope, Dist::Curve(running(mid))));
    out.push((Kind::PercentileBootstrap, Dist::Two(ln(lo), ln(lo))));
    if hi > lo {
        out.push((Kind::PercentileBootstrap, Dist::Two(ln(hi), ln(hi))));
    }
    out.push((Kind::PercentileBootstrap, Dist::Two(chi, chi)));
    out
}

/// Whether `dist` at `n` runs (trials, for a proportion) is in the
/// documented domain of `kind` ([`domain`] says it in words): where its
/// 95% interval is meant to cover 93–97.5%, and where `tests/calibration.rs`
/// checks that it does. Outside it the `calibration` experiment shows what
/// it covers instead.
pub fn in_domain(kind: Kind, dist: &Dist, n: usize) -> bool {
    match (kind, dist) {
        (Kind::Mean, Dist::One(d)) => d.sigma() <= 0.3 && !matches!(d, Data::ChiSquare { .. }),
        (Kind::Difference, Dist::Two(a, b)) => {
            a == b && a.sigma() <= 0.6 && !matches!(a, Data::ChiSquare { .. })
        }
        (Kind::RatioOfMeans, Dist::Two(a, b)) => a == b,
        (Kind::SdRatio, Dist::Two(a, b)) => {
            a == b && a.sigma() <= 0.3 && !matches!(a, Data::ChiSquare { .. }) && n >= 6
        }
        (Kind::Proportion, Dist::Bernoulli(p)) => n as f64 * p.min(1.0 - p) >= 10.0,
        (Kind::Efficiency, Dist::Curve(c)) => matches!(c, Curve::Factor { .. }) && c.sigma() <= 0.6,
        (Kind::EfficiencyRatio, Dist::Curves(a, b)) => a == b,
        (Kind::TimeSlope | Kind::StepsSlope, Dist::Curve(_)) => true,
        _ => false,
    }
}

/// The domain of `kind` in words, and why it ends where it does.
///
/// - Student's t: near-normal runs and log-normal σ ≤ 0.3. The mean of a few
///   skewed runs (σ 0.6, σ 1, χ²₁) and their spread move together, so the
///   interval misses low far more often than high.
/// - Welch's t: two groups of the same shape, log-normal σ ≤ 0.6. With
///   heavier tails of the same shape (σ 1, χ²₁) the difference is symmetric
///   but the t statistic is short-tailed, so at 4 to 8 runs it covers more
///   than 97.5% (too wide); with unequal spreads (σ 1 against 0.3) the skew
///   of one group is left and it covers far less.
/// - The ratio of spreads: two groups of the same near-normal shape, n ≥ 6.
///   At 4 runs a group it is too wide (97.9% on normal runs); on skewed
///   runs (log-normal σ 0.6) a spread is itself skewed and the log does
///   not cure it: 91% at 8 and 16 runs.
/// - The ratio of means: two groups of the same shape (equal log-normal σ,
///   or both χ²₁), whose skew cancels on the log scale; unequal spreads do
///   not cancel.
/// - Clopper–Pearson: n·min(p, 1 − p) ≥ 10. It is exact, never below 95%;
///   with fewer expected events it is wider than it needs to be.
/// - The efficiency of one curve: curves whose runs differ by a log-normal
///   factor σ ≤ 0.6. It is the log of one group's mean, so it shares
///   Student's t's limit on skewed runs: on running-mean curves (χ²₁
///   errors) it is too high too often.
/// - The efficiency ratio: two curves of the same shape, as for ratios.
/// - Slopes: every curve.
pub fn domain(kind: Kind) -> &'static str {
    match kind {
        Kind::Mean => "near-normal runs, log-normal σ ≤ 0.3",
        Kind::Difference => "two groups of the same shape, log-normal σ ≤ 0.6",
        Kind::Proportion => "n·min(p, 1 − p) ≥ 10",
        Kind::RatioOfMeans => "two groups of the same shape",
        Kind::SdRatio => "two groups of the same near-normal shape (log-normal σ ≤ 0.3), n ≥ 6",
        Kind::Efficiency => "runs differing by a log-normal factor σ ≤ 0.6",
        Kind::EfficiencyRatio => "two curves of the same shape",
        Kind::TimeSlope | Kind::StepsSlope => "every curve",
        Kind::PercentileBootstrap => "none: the broken variant",
    }
}

/// The true value of what `kind` estimates on `dist`.
pub fn truth(kind: Kind, dist: &Dist) -> f64 {
    match (kind, dist) {
        (Kind::Mean, _) => 1.0,
        (Kind::Difference, _) => 0.0,
        (Kind::Proportion, Dist::Bernoulli(p)) => *p,
        (Kind::RatioOfMeans | Kind::SdRatio | Kind::PercentileBootstrap, _) => 1.0,
        (Kind::Efficiency | Kind::EfficiencyRatio, _) => 1.0,
        (Kind::TimeSlope, _) => -1.0,
        (Kind::StepsSlope, _) => -0.5,
        (Kind::Proportion, _) => f64::NAN,
    }
}

/// mean(a)/mean(b) with a percentile-bootstrap interval (`resamples`
/// resamples of each group, the 2.5% and 97.5% quantiles): the interval
/// the workbench used before the jackknife. With 4 to 8 runs a group it is
/// too narrow, its spread (n−1)/n of the sample's and its quantiles the
/// normal's rather than t's; kept as the broken variant the coverage test
/// must catch.
pub fn percentile_bootstrap_ratio(
    a: &[f64],
    b: &[f64],
    resamples: usize,
    rng: &mut Generator,
) -> Estimate {
    let value = super::mean(a) / super::mean(b);
    let pick = |v: &[f64], rng: &mut Generator| {
        let n = v.len();
        (0..n)
            .map(|_| v[((rng::uniform(rng) * n as f64) as usize).min(n - 1)])
            .sum::<f64>()
            / n as f64
    };
    let mut values: Vec<f64> = (0..resamples)
        .map(|_| pick(a, rng) / pick(b, rng))
        .filter(|v| v.is_finite())
        .collect();
    values.sort_by(f64::total_cmp);
    let q =
        |p: f64| values[((p * (values.len() - 1) as f64).round() as usize).min(values.len() - 1)];
    let alpha = 1.0 - LEVEL;
    Estimate::new(
        value,
        [q(alpha / 2.0), q(1.0 - alpha / 2.0)],
        a.len().min(b.len()),
        LEVEL,
        Interval::PercentileBootstrap,
    )
}

/// One simulated experiment: the interval `kind` gives on `n` runs (trials
/// for a proportion) drawn from `dist`. Panics on a kind the distribution
/// does not feed (a defect of the caller).
pub fn simulate(kind: Kind, dist: &Dist, n: usize, rng: &mut Generator) -> Estimate {
    match (kind, dist) {
        (Kind::Mean, Dist::One(d)) => interval::mean(&d.sample(n, rng)),
        (Kind::Difference, Dist::Two(a, b)) => {
            let (x, y) = (a.sample(n, rng), b.sample(n, rng));
            interval::difference(&x, &y)
        }
        (Kind::RatioOfMeans, Dist::Two(a, b)) => {
            let (x, y) = (a.sample(n, rng), b.sample(n, rng));
            interval::ratio_of_means(&x, &y)
        }
        (Kind::SdRatio, Dist::Two(a, b)) => {
            let (x, y) = (a.sample(n, rng), b.sample(n, rng));
            interval::sd_ratio(&x, &y)
        }
        (Kind::PercentileBootstrap, Dist::Two(a, b)) => {
            let (x, y) = (a.sample(n, rng), b.sample(n, rng));
            percentile_bootstrap_ratio(&x, &y, BOOTSTRAP_RESAMPLES, rng)
        }
        (Kind::Proportion, Dist::Bernoulli(p)) => {
            interval::proportion(binomial(n as u64, *p, rng), n as u64)
        }
        (Kind::Efficiency, Dist::Curve(c)) => c.runs(n, 1.0, rng).efficiency(),
        (Kind::TimeSlope, Dist::Curve(c)) => c.runs(n, 1.0, rng).time_slope(),
        (Kind::StepsSlope, Dist::Curve(c)) => c.runs(n, 1.0, rng).steps_slope(SLOPE_FROM, LEVEL),
        (Kind::EfficiencyRatio, Dist::Curves(a, b)) => {
            let (x, y) = (a.runs(n, 1.0, rng), b.runs(n, 1.0, rng));
            curve::efficiency_ratio(&x, &y)
        }
        _ => panic!("{kind:?} is not computed from {dist:?}"),
    }
}

fn binomial(n: u64, p: f64, rng: &mut Generator) -> u64 {
    Binomial::new(n, p).map_or(0, |b| b.sample(rng))
}

/// How often an interval contained the truth, out of `total` simulated
/// experiments. A miss is low when the whole interval lies below the truth
/// and high when above; an unbounded interval (fewer than 2 runs, a
/// non-finite run) covers, and is counted.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Coverage {
    pub covered: u64,
    pub total: u64,
    pub low_misses: u64,
    pub high_misses: u64,
    pub unbounded: u64,
}

impl Coverage {
    fn add(mut self, e: &Estimate, truth: f64) -> Coverage {
        self.total += 1;
        if !(e.lo.is_finite() && e.hi.is_finite()) {
            self.unbounded += 1;
        }
        if e.hi < truth {
            self.low_misses += 1;
        } else if e.lo > truth {
            self.high_misses += 1;
        } else {
            self.covered += 1;
        }
        self
    }

    fn merge(self, o: Coverage) -> Coverage {
        Coverage {
            covered: self.covered + o.covered,
            total: self.total + o.total,
            low_misses: self.low_misses + o.low_misses,
            high_misses: self.high_misses + o.high_misses,
            unbounded: self.unbounded + o.unbounded,
        }
    }

    /// covered / total.
    pub fn rate(&self) -> f64 {
        self.covered as f64 / self.total as f64
    }

    /// The coverage with its Clopper–Pearson interval at `level`.
    pub fn estimate_at(&self, level: f64) -> Estimate {
        proportion_at(self.covered, self.total, level)
    }

    /// The coverage with its 95% Clopper–Pearson interval.
    pub fn estimate(&self) -> Estimate {
        self.estimate_at(LEVEL)
    }

    /// The claim "covers 93–97.5%" at `level`.
    pub fn in_band(&self, level: f64) -> Test {
        self.estimate_at(level).within(BAND_LO, BAND_HI)
    }
}

/// The coverage of `kind`'s 95% interval over `experiments` simulated
/// experiments of `n` runs each (trials, for a proportion) drawn from
/// `dist`; experiment `i` draws from `rng::stream(seed, i)`.
pub fn coverage(kind: Kind, dist: Dist, n: usize, experiments: usize, seed: u64) -> Coverage {
    let t = truth(kind, &dist);
    if kind == Kind::Proportion {
        // Only k varies: draw every k, then compute each distinct k's
        // interval once (beta quantiles are the slow part).
        let Dist::Bernoulli(p) = dist else {
            panic!("a proportion is computed from Bernoulli trials, not {dist:?}")
        };
        let mut counts: BTreeMap<u64, u64> = BTreeMap::new();
        for i in 0..experiments {
            let mut rng = rng::stream(seed, i as u64);
            *counts.entry(binomial(n as u64, p, &mut rng)).or_default() += 1;
        }
        return counts
            .into_iter()
            .fold(Coverage::default(), |c, (k, times)| {
                let e = interval::proportion(k, n as u64);
                (0..times).fold(c, |c, _| c.add(&e, t))
            });
    }
    (0..experiments)
        .into_par_iter()
        .map(|i| {
            let mut rng = rng::stream(seed, i as u64);
            Coverage::default().add(&simulate(kind, &dist, n, &mut rng), t)
        })
        .reduce(Coverage::default, Coverage::merge)
}

/// The seed of the coverage cell (`kind`, `dist`, `n`) in a run seeded
/// `seed`: the `calibration` experiment's cells and `tests/calibration.rs`
/// draw the same experiments.
pub fn coverage_seed(seed: u64, kind: Kind, dist: &Dist, n: usize) -> u64 {
    rng::derive_seed(
        seed,
        rng::hash_label(&format!("coverage {kind:?} {dist:?} {n}")),
    )
}

/// The seed of the simulated claims (`kind`, `scenario`, `n`) in a run
/// seeded `seed`.
pub fn claim_seed(seed: u64, kind: ClaimKind, scenario: Scenario, n: usize) -> u64 {
    rng::derive_seed(
        seed,
        rng::hash_label(&format!("claim {kind:?} {scenario:?} {n}")),
    )
}

/// A claim kind of [`crate::verdict`], its parts ratios of means (or of
/// efficiencies) against 1.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ClaimKind {
    /// `ratio_of_means(a, b).above(1)`.
    Above,
    /// `ratio_of_means(a, b).equals(1, tolerance)`.
    Equals,
    /// `ratio_of_means(a, b).differs(1, tolerance)`.
    Differs,
    /// `Claim::every` of `k` ratios above 1.
    Every(usize),
    /// `Claim::any` of `k` ratios above 1.
    Any(usize),
    /// The rule `Claim::any` replaced: holds when some part holds at 95%,
    /// with no correction for the k chances (the broken variant).
    AnyUncorrected(usize),
    /// `efficiency_ratio(a, b).above(1)`, unresolved off the MSE ∝ 1/t
    /// regime (`curve::off_regime`), as the experiments judge "better at
    /// equal time".
    EfficiencyAbove,
}

impl ClaimKind {
    pub fn label(&self) -> String {
        match self {
            ClaimKind::Above => "ratio above 1 (Claim::new)".into(),
            ClaimKind::Equals => "ratio equals 1 ± tolerance (equivalence)".into(),
            ClaimKind::Differs => "ratio differs from 1 ± tolerance".into(),
            ClaimKind::Every(k) => format!("every one of {k} ratios above 1 (Claim::every)"),
            ClaimKind::Any(k) => format!("some one of {k} ratios above 1 (Claim::any)"),
            ClaimKind::AnyUncorrected(k) => {
                format!("some one of {k}, uncorrected (old rule, broken)")
            }
            ClaimKind::EfficiencyAbove => "efficiency ratio above 1 (equal time)".into(),
        }
    }

    /// Parts of the claim.
    pub fn parts(&self) -> usize {
        match *self {
            ClaimKind::Every(k) | ClaimKind::Any(k) | ClaimKind::AnyUncorrected(k) => k,
            _ => 1,
        }
    }
}

/// Where the truth sits in a simulation of a claim.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Scenario {
    /// The claim false, as near to true as it gets: a "holds" is a false
    /// holds. One part on its threshold: for "every", the other parts true
    /// with the margin; for "some", every part on its threshold.
    FalseHolds,
    /// The claim true, as near to false as it gets: a "fails" is a false
    /// fails. For "every", every part on its threshold; for "some", one part
    /// on it and the others false with the margin.
    FalseFails,
    /// The claim true with the margin (every part of "every", one part of
    /// "some", the others false with the margin): how often it is decided.
    Margin,
}

/// How the parts of a simulated claim are drawn.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ClaimSetup {
    /// Each group's per-run values (a ratio's numerator is scaled by its
    /// true ratio).
    pub data: Data,
    /// Each method's error curve (an efficiency claim).
    pub curve: Curve,
    /// Half-width of the band of "equals" and "differs" around 1.
    pub tolerance: f64,
    /// How far past its threshold a true part's ratio is (a factor).
    pub margin: f64,
}

/// The true ratio of each part of `kind` in `scenario`.
pub fn part_truths(kind: ClaimKind, scenario: Scenario, s: &ClaimSetup) -> Vec<f64> {
    let (m, edge) = (s.margin, 1.0 + s.tolerance);
    let k = kind.parts();
    let one_then = |first: f64, rest: f64| {
        std::iter::once(first)
            .chain(std::iter::repeat_n(rest, k - 1))
            .collect()
    };
    match (kind, scenario) {
        (ClaimKind::Above | ClaimKind::EfficiencyAbove, Scenario::Margin) => vec![m],
        (ClaimKind::Above | ClaimKind::EfficiencyAbove, _) => vec![1.0],
        (ClaimKind::Equals, Scenario::Margin) => vec![1.0],
        (ClaimKind::Differs, Scenario::Margin) => vec![edge * m],
        (ClaimKind::Equals | ClaimKind::Differs, _) => vec![edge],
        (ClaimKind::Every(_), Scenario::FalseHolds) => one_then(1.0, m),
        (ClaimKind::Every(_), Scenario::FalseFails) => vec![1.0; k],
        (ClaimKind::Every(_), Scenario::Margin) => vec![m; k],
        (ClaimKind::Any(_) | ClaimKind::AnyUncorrected(_), Scenario::FalseHolds) => vec![1.0; k],
        (ClaimKind::Any(_) | ClaimKind::AnyUncorrected(_), Scenario::FalseFails) => {
            one_then(1.0, 1.0 / m)
        }
        (ClaimKind::Any(_) | ClaimKind::AnyUncorrected(_), Scenario::Margin) => {
            one_then(m, 1.0 / m)
        }
    }
}

/// How many simulated claims held, failed and stayed unresolved.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Verdicts {
    pub holds: u64,
    pub fails: u64,
    pub unresolved: u64,
}

impl Verdicts {
    fn of(status: Status) -> Verdicts {
        let mut v = Verdicts::default();
        match status {
            Status::Holds => v.holds = 1,
            Status::Fails => v.fails = 1,
            Status::Unresolved => v.unresolved = 1,
        }
        v
    }

    fn merge(self, o: Verdicts) -> Verdicts {
        Verdicts {
            holds: self.holds + o.holds,
            fails: self.fails + o.fails,
            unresolved: self.unresolved + o.unresolved,
        }
    }

    pub fn total(&self) -> u64 {
        self.holds + self.fails + self.unresolved
    }

    /// The share of `count` with its 95% Clopper–Pearson interval.
    pub fn share(&self, count: u64) -> Estimate {
        interval::proportion(count, self.total())
    }

    /// [`Verdicts::share`] at another two-sided level.
    pub fn share_at(&self, count: u64, level: f64) -> Estimate {
        proportion_at(count, self.total(), level)
    }

    /// The share of wrong verdicts in `scenario`: holds in
    /// [`Scenario::FalseHolds`], fails otherwise.
    pub fn wrong(&self, scenario: Scenario) -> u64 {
        match scenario {
            Scenario::FalseHolds => self.holds,
            _ => self.fails,
        }
    }
}

/// One simulated claim of `kind` over `n` runs per group, its parts' true
/// ratios `truths`.
pub fn simulate_claim(
    kind: ClaimKind,
    truths: &[f64],
    n: usize,
    s: &ClaimSetup,
    rng: &mut Generator,
) -> Status {
    if kind == ClaimKind::EfficiencyAbove {
        // Method a's efficiency is truths[0] times b's.
        let (a, b) = (s.curve.runs(n, truths[0], rng), s.curve.runs(n, 1.0, rng));
        let test = curve::efficiency_ratio(&a, &b)
            .above(1.0)
            .unless(curve::off_regime(("a", &a), ("b", &b)));
        return test.status;
    }
    let groups: Vec<(Vec<f64>, Vec<f64>)> = truths
        .iter()
        .map(|&r| {
            let a: Vec<f64> = s.data.sample(n, rng).into_iter().map(|v| r * v).collect();
            (a, s.data.sample(n, rng))
        })
        .collect();
    let ratios = |level: f64| -> Vec<Estimate> {
        groups
            .iter()
            .map(|(a, b)| interval::ratio_of_means_at(a, b, level))
            .collect()
    };
    let above = |level: f64| ratios(level).into_iter().map(|e| e.above(1.0)).collect();
    let tol = s.tolerance;
    // A claim of one test (`Claim::new`) has that test's status; building
    // the claim would only add the text of an unresolved verdict's advice.
    match kind {
        ClaimKind::Above => ratios(LEVEL)[0].above(1.0).status,
        ClaimKind::Equals => ratios(LEVEL)[0].equals(1.0, tol).status,
        ClaimKind::Differs => ratios(LEVEL)[0].differs(1.0, tol).status,
        ClaimKind::Every(_) => Claim::every("", above, "").status,
        ClaimKind::Any(_) => Claim::any("", above, "").status,
        ClaimKind::AnyUncorrected(_) => {
            let tests: Vec<Test> = above(LEVEL);
            if tests.iter().any(|t| t.status == Status::Holds) {
                Status::Holds
            } else if tests.iter().all(|t| t.status == Status::Fails) {
                Status::Fails
            } else {
                Status::Unresolved
            }
        }
        ClaimKind::EfficiencyAbove => unreachable!(),
    }
}

/// The verdicts of `experiments` simulated claims of `kind` with `n` runs
/// per group, the truth placed by `scenario`; experiment `i` draws from
/// `rng::stream(seed, i)`.
pub fn verdicts(
    kind: ClaimKind,
    scenario: Scenario,
    n: usize,
    setup: &ClaimSetup,
    experiments: usize,
    seed: u64,
) -> Verdicts {
    let truths = part_truths(kind, scenario, setup);
    (0..experiments)
        .into_par_iter()
        .map(|i| {
            let mut rng = rng::stream(seed, i as u64);
            Verdicts::of(simulate_claim(kind, &truths, n, setup, &mut rng))
        })
        .reduce(Verdicts::default, Verdicts::merge)
}

/// The rate of wrong verdicts `kind` is built to keep at a boundary: 2.5%,
/// one side of a 95% interval (or, for "some of k" at the Bonferroni level,
/// k sides of 2.5%/k); the uncorrected "some of k" gives k chances at
/// 2.5%, 1 − 0.975^k of a false holds when its parts are independent.
pub fn nominal_wrong(kind: ClaimKind, scenario: Scenario) -> f64 {
    let side = (1.0 - LEVEL) / 2.0;
    match (kind, scenario) {
        (ClaimKind::AnyUncorrected(k), Scenario::FalseHolds) => 1.0 - (1.0 - side).powi(k as i32),
        _ => side,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn data_have_mean_one() {
        let mut rng = rng::stream(1, 0);
        for d in [
            Data::Normal { sd: 0.3 },
            Data::LogNormal { sigma: 0.6 },
            Data::ChiSquare { k: 1 },
            Data::ChiSquare { k: 3 },
        ] {
            let v = d.sample(200_000, &mut rng);
            let m = super::super::mean(&v);
            assert!((m - 1.0).abs() < 0.02, "{d:?}: mean {m}");
        }
        // χ²₁ has variance 2.
        let v = Data::ChiSquare { k: 1 }.sample(200_000, &mut rng);
        assert!((super::super::variance(&v) - 2.0).abs() < 0.1);
    }

    #[test]
    fn simulated_curves_have_the_efficiency_and_slopes_they_are_given() {
        // Many runs: the estimates sit on their truths.
        let mut rng = rng::stream(2, 0);
        for c in [Curve::Factor { sigma: 0.6 }, Curve::Running { sigma: 0.0 }] {
            let runs = c.runs(600, 2.5, &mut rng);
            let e = runs.efficiency();
            assert!((e.value / 2.5 - 1.0).abs() < 0.1, "{c:?}: {e:?}");
            let s = runs.time_slope();
            assert!((s.value + 1.0).abs() < 0.03, "{c:?}: {s:?}");
            let s = runs.steps_slope(SLOPE_FROM, LEVEL);
            assert!((s.value + 0.5).abs() < 0.02, "{c:?}: {s:?}");
        }
    }

    #[test]
    fn coverage_is_deterministic_counts_every_experiment_and_sees_misses() {
        let d = Dist::One(Data::Normal { sd: 1.0 });
        let a = coverage(Kind::Mean, d, 6, 500, 7);
        assert_eq!(a, coverage(Kind::Mean, d, 6, 500, 7));
        assert_eq!(a.total, 500);
        assert_eq!(a.covered + a.low_misses + a.high_misses, 500);
        // Student's t on normal data is exact: about 25 misses, both sides.
        assert!((455..=495).contains(&a.covered), "{a:?}");
        assert!(a.low_misses > 0 && a.high_misses > 0, "{a:?}");
        let p = coverage(Kind::Proportion, Dist::Bernoulli(0.3), 200, 500, 8);
        assert_eq!(p.total, 500);
        assert!(p.rate() >= 0.93, "{p:?}");
    }

    #[test]
    fn the_percentile_bootstrap_is_narrower_than_the_jackknife_at_four_runs() {
        // The broken variant really is broken: at n = 4 it misses far more
        // often than the jackknife-t it was replaced by.
        let d = Dist::Two(
            Data::LogNormal { sigma: 0.6 },
            Data::LogNormal { sigma: 0.6 },
        );
        let boot = coverage(Kind::PercentileBootstrap, d, 4, 400, 3);
        let jack = coverage(Kind::RatioOfMeans, d, 4, 400, 3);
        assert!(boot.covered + 20 < jack.covered, "{boot:?} {jack:?}");
    }

    #[test]
    fn a_claim_of_one_test_has_its_status() {
        let mut rng = rng::stream(9, 0);
        for _ in 0..200 {
            let d = Data::LogNormal { sigma: 0.6 };
            let e = interval::ratio_of_means(&d.sample(4, &mut rng), &d.sample(4, &mut rng));
            for t in [e.above(1.0), e.equals(1.0, 0.5), e.differs(1.0, 0.5)] {
                assert_eq!(Claim::new("", t.clone(), "").status, t.status);
            }
        }
    }

    #[test]
    fn claim_truths_sit_where_the_scenarios_say() {
        let s = ClaimSetup {
            data: Data::LogNormal { sigma: 0.6 },
            curve: Curve::Factor { sigma: 0.3 },
            tolerance: 0.5,
            margin: 2.0,
        };
        assert_eq!(
            part_truths(ClaimKind::Every(3), Scenario::FalseHolds, &s),
            [1.0, 2.0, 2.0]
        );
        assert_eq!(
            part_truths(ClaimKind::Every(3), Scenario::FalseFails, &s),
            [1.0; 3]
        );
        assert_eq!(
            part_truths(ClaimKind::Any(4), Scenario::FalseHolds, &s),
            [1.0; 4]
        );
        assert_eq!(
            part_truths(ClaimKind::Any(4), Scenario::FalseFails, &s),
            [1.0, 0.5, 0.5, 0.5]
        );
        assert_eq!(
            part_truths(ClaimKind::Equals, Scenario::FalseHolds, &s),
            [1.5]
        );
        assert_eq!(part_truths(ClaimKind::Differs, Scenario::Margin, &s), [3.0]);
    }

    #[test]
    fn uncorrected_some_of_k_holds_falsely_more_often_than_the_rule() {
        // Seven parts on their thresholds: with no correction about
        // 1 − 0.975⁷ = 16% of claims hold; Claim::any keeps it near 2.5%.
        let s = ClaimSetup {
            data: Data::LogNormal { sigma: 0.3 },
            curve: Curve::Factor { sigma: 0.3 },
            tolerance: 0.5,
            margin: 2.0,
        };
        let old = verdicts(
            ClaimKind::AnyUncorrected(7),
            Scenario::FalseHolds,
            8,
            &s,
            600,
            4,
        );
        let new = verdicts(ClaimKind::Any(7), Scenario::FalseHolds, 8, &s, 600, 4);
        assert_eq!(old.total(), 600);
        assert!(old.holds > 60, "{old:?}");
        assert!(new.holds < 30, "{new:?}");
    }
}
