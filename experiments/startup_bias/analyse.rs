//! Every statistic of `startup-bias`, computed once: with thousands of runs
//! per cell, normal intervals (t and the normal agree), the delta method for
//! ratios, Clopper–Pearson for the fractions of runs.

use serde::Serialize;

use metro::curve::Seconds;
use metro::experiment::RunOf;
use metro::stats::Estimate;
use metro::stats::interval::{self, LEVEL, normal_at, proportion};
use metro::verdict::Parts;

use super::{Cell, Params, StartupBias, Strategy};

/// The relative bias of a cell with its normal interval at `level` (thousands
/// of runs: t and normal agree).
fn rel_bias(c: &Cell, truth: f64, level: f64) -> Estimate {
    normal_at(
        c.stats.bias / truth,
        c.stats.se / truth,
        c.stats.runs,
        level,
    )
}

/// The relative MSE of a cell with its normal interval at `level`.
fn rel_mse(c: &Cell, truth: f64, level: f64) -> Estimate {
    let t2 = truth * truth;
    normal_at(c.stats.mse / t2, c.stats.mse_se / t2, c.stats.runs, level)
}

/// a − b for two independent large-sample estimates of (value, se).
fn diff(a: (f64, f64), b: (f64, f64), n: usize, level: f64) -> Estimate {
    normal_at(a.0 - b.0, (a.1 * a.1 + b.1 * b.1).sqrt(), n, level)
}

/// Var_p(w)/I(f)²: strategy 3's relative MSE for N → ∞, when the chain's
/// mean of g is exact and only the weight w = f(x0)/p(x0) varies. With p = 1
/// on [0, 1], E_p[w²] = ∫ f².
fn floor(p: &Params, i_f: f64) -> f64 {
    let h = p.gap_half_width;
    2.0 * (0.5f64.powi(5) - h.powi(5)) / 5.0 / (i_f * i_f) - 1.0
}

/// One strategy at one chain length, relative to the truth, with 95% intervals.
#[derive(Debug, Clone, Serialize)]
pub struct CellAnalysis {
    pub length: u64,
    pub runs: usize,
    /// (mean estimate − truth) / truth.
    pub relative_bias: Estimate,
    pub relative_mse: Estimate,
    pub relative_variance: f64,
    pub seconds_per_run: Seconds,
    pub black: u64,
    pub far_off: u64,
    /// Fractions of black runs and of runs off by more than 50% (Clopper–Pearson).
    pub black_fraction: Estimate,
    pub far_off_fraction: Estimate,
}

/// One strategy at every chain length.
#[derive(Debug, Clone, Serialize)]
pub struct StrategyAnalysis {
    pub strategy: Strategy,
    pub cells: Vec<CellAnalysis>,
}

/// Strategy 4 at `sweep_length` for one n.
#[derive(Debug, Clone, Serialize)]
pub struct SweepCell {
    pub candidates: usize,
    pub cell: CellAnalysis,
    /// The variance of one run's estimate (normal interval).
    pub variance: Estimate,
}

/// A claim's parts over several cells, with what its evidence names.
#[derive(Debug, Clone, Serialize)]
pub struct BurnInBias {
    /// The smallest B.
    pub burn_in: u64,
    /// Relative bias at every N ≤ 100 after it.
    pub short: Parts,
}

/// Strategy 4's variance for n ≥ 2 against n = 1.
#[derive(Debug, Clone, Serialize)]
pub struct VarianceRatios {
    /// (n, Var(n)/Var(1)) at `sweep_length`.
    pub ratios: Vec<(usize, f64)>,
    /// The same ratios with their intervals (delta method on the log scale).
    pub parts: Parts,
}

/// Every statistic `startup-bias` states.
#[derive(Debug, Clone, Serialize)]
pub struct Analysis {
    pub truth: f64,
    pub i_f: f64,
    /// Strategy 3's relative MSE for N → ∞, Var_p(w)/I(f)².
    pub floor: f64,
    pub strategies: Vec<StrategyAnalysis>,
    pub sweep: Vec<SweepCell>,
    /// Relative bias of strategies 3 and 4 at every length.
    pub weighted_bias: Parts,
    /// The largest |bias|/se among them.
    pub weighted_worst_z: f64,
    /// Strategy 1's relative bias at every N ≤ 100.
    pub fixed_bias_short: Parts,
    /// Strategy 1: |bias| at the longest chain over |bias| at N = 1 (delta method).
    pub fixed_bias_shrink: Estimate,
    pub burn_in_bias: Option<BurnInBias>,
    /// Successive drops of |bias|/truth at N = 1: no burn-in, then each B.
    pub burn_in_drops: Option<Parts>,
    /// Strategy 3's black runs over all its lengths.
    pub weighted_black: u64,
    pub weighted_runs: u64,
    pub weighted_black_fraction: Estimate,
    pub variance_ratios: Option<VarianceRatios>,
    /// Strategy 3's relative MSE at the longest chain, and its excess over strategy 1's.
    pub weighted_mse_over_floor: Parts,
    /// Strategy 4's relative MSE less strategy 3's at every length.
    pub resampled_minus_weighted_mse: Parts,
}

impl Analysis {
    pub(super) fn cells(&self, st: Strategy) -> &[CellAnalysis] {
        &self
            .strategies
            .iter()
            .find(|s| s.strategy == st)
            .expect("strategy analysed")
            .cells
    }
}

fn analyse_cell(c: &Cell, truth: f64) -> CellAnalysis {
    CellAnalysis {
        length: c.length,
        runs: c.stats.runs,
        relative_bias: rel_bias(c, truth, LEVEL),
        relative_mse: rel_mse(c, truth, LEVEL),
        relative_variance: c.stats.variance / (truth * truth),
        seconds_per_run: c.seconds_per_run,
        black: c.black,
        far_off: c.far_off,
        black_fraction: proportion(c.black, c.stats.runs as u64),
        far_off_fraction: proportion(c.far_off, c.stats.runs as u64),
    }
}

pub(super) fn analyse(run: &RunOf<StartupBias>) -> Analysis {
    let (p, m) = (&run.params, &run.measurements);
    let truth = m.truth;
    let fixed = m.cells(Strategy::Fixed);
    let n_of = |c: &[Cell]| c.first().map_or(0, |c| c.stats.runs);

    // Unbiasedness of 3 and 4 at every length, family-wise 95%.
    let weighted = [Strategy::Weighted, Strategy::Resampled(p.candidates)];
    let cells: Vec<&Cell> = weighted.iter().flat_map(|&st| m.cells(st)).collect();
    let weighted_worst_z = cells
        .iter()
        .map(|c| c.stats.z().abs())
        .fold(0.0f64, f64::max);
    let bias_of = |cells: &[&Cell]| {
        Parts::of(|level| cells.iter().map(|c| rel_bias(c, truth, level)).collect())
    };
    let short: Vec<&Cell> = fixed.iter().filter(|c| c.length <= 100).collect();
    let (first, last) = (&fixed[0], fixed.last().expect("lengths"));
    let (b1, bl) = (first.stats.bias.abs(), last.stats.bias.abs());
    let fixed_bias_shrink = normal_at(
        bl / b1,
        (last.stats.se.powi(2) + (bl / b1).powi(2) * first.stats.se.powi(2)).sqrt() / b1,
        last.stats.runs,
        LEVEL,
    );

    // Slide 35: how many dummy iterations? Enough of them remove the bias
    // here, but "enough" is the chain's mixing time, unknown beforehand.
    let burn: Vec<(u64, &[Cell])> = p
        .burn_in
        .iter()
        .map(|&b| (b, m.cells(Strategy::BurnIn(b))))
        .collect();
    let burn_in_bias = burn.iter().min_by_key(|(b, _)| *b).map(|(b_short, cells)| {
        let short: Vec<&Cell> = cells.iter().filter(|c| c.length <= 100).collect();
        BurnInBias {
            burn_in: *b_short,
            short: bias_of(&short),
        }
    });
    let burn_in_drops = (!burn.is_empty()).then(|| {
        let seq: Vec<&Cell> = std::iter::once(&fixed[0])
            .chain(burn.iter().map(|(_, c)| &c[0]))
            .collect();
        Parts::of(|level| {
            seq.windows(2)
                .map(|w| {
                    let a = (w[0].stats.bias.abs() / truth, w[0].stats.se / truth);
                    let b = (w[1].stats.bias.abs() / truth, w[1].stats.se / truth);
                    diff(a, b, w[0].stats.runs, level)
                })
                .collect()
        })
    });

    let w = m.cells(Strategy::Weighted);
    let weighted_black: u64 = w.iter().map(|c| c.black).sum();
    let weighted_runs: u64 = w.iter().map(|c| c.stats.runs as u64).sum();
    let w_last = w.last().expect("lengths");
    let f4 = m.cells(Strategy::Resampled(p.candidates));

    // Strategy 4's variance against n, on the log scale (delta method).
    let variance_ratios = m.sweep.iter().find(|(k, _)| *k == 1).and_then(|(_, c1)| {
        let ln_v = |c: &Cell| {
            (
                c.stats.variance.ln(),
                c.stats.variance_se / c.stats.variance,
            )
        };
        let others: Vec<&(usize, Cell)> = m.sweep.iter().filter(|(k, _)| *k > 1).collect();
        (!others.is_empty()).then(|| VarianceRatios {
            ratios: others
                .iter()
                .map(|(k, c)| (*k, c.stats.variance / c1.stats.variance))
                .collect(),
            parts: Parts::of(|level| {
                others
                    .iter()
                    .map(|(_, c)| diff(ln_v(c), ln_v(c1), c.stats.runs, level).map(f64::exp))
                    .collect()
            }),
        })
    });

    let s1 = (
        last.stats.mse / truth.powi(2),
        last.stats.mse_se / truth.powi(2),
    );
    let s3 = (
        w_last.stats.mse / truth.powi(2),
        w_last.stats.mse_se / truth.powi(2),
    );
    let weighted_mse_over_floor = Parts::of(|level| {
        vec![
            rel_mse(w_last, truth, level),
            diff(s3, s1, w_last.stats.runs, level),
        ]
    });
    let resampled_minus_weighted_mse = Parts::of(|level| {
        w.iter()
            .zip(f4)
            .map(|(a, b)| {
                let t2 = truth * truth;
                diff(
                    (b.stats.mse / t2, b.stats.mse_se / t2),
                    (a.stats.mse / t2, a.stats.mse_se / t2),
                    n_of(w),
                    level,
                )
            })
            .collect()
    });
    Analysis {
        truth,
        i_f: m.i_f,
        floor: floor(p, m.i_f),
        strategies: m
            .table
            .iter()
            .map(|(st, cells)| StrategyAnalysis {
                strategy: *st,
                cells: cells.iter().map(|c| analyse_cell(c, truth)).collect(),
            })
            .collect(),
        sweep: m
            .sweep
            .iter()
            .map(|(k, c)| SweepCell {
                candidates: *k,
                cell: analyse_cell(c, truth),
                variance: interval::normal(c.stats.variance, c.stats.variance_se, c.stats.runs),
            })
            .collect(),
        weighted_bias: bias_of(&cells),
        weighted_worst_z,
        fixed_bias_short: bias_of(&short),
        fixed_bias_shrink,
        burn_in_bias,
        burn_in_drops,
        weighted_black,
        weighted_runs,
        weighted_black_fraction: proportion(weighted_black, weighted_runs),
        variance_ratios,
        weighted_mse_over_floor,
        resampled_minus_weighted_mse,
    }
}
