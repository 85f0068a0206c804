//! Statistics of chains and of replicated runs: summaries, weighted
//! histograms, goodness of fit, effective sample size and intervals.

pub mod calibration;
pub mod ess;
pub mod gof;
pub mod histogram;
pub mod interval;
pub mod rank;

pub use ess::{
    BatchedHistogram, HistogramMixing, RHAT_LIMIT, Trace, autocorrelation, ess, gelman_rubin,
    histogram_mixing, integrated_autocorrelation,
};
pub use gof::{ChiSquare, chi_square};
pub use histogram::Histogram;
pub use interval::Estimate;
pub use rank::{
    MIN_ESS_PER_CHAIN, RANK_RHAT_LIMIT, RankDiagnostics, bulk_ess, multi_chain_ess,
    rank_diagnostics, rank_normalise, rank_rhat, split_chains, tail_ess,
};

/// Compensated (Neumaier) sum.
pub fn sum(values: &[f64]) -> f64 {
    let (mut s, mut c) = (0.0f64, 0.0f64);
    for &v in values {
        let t = s + v;
        c += if s.abs() >= v.abs() {
            (s - t) + v
        } else {
            (v - t) + s
        };
        s = t;
    }
    s + c
}

/// Median (the mean of the middle two for an even count); NaN when empty.
pub fn median(values: &[f64]) -> f64 {
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    let k = v.len() / 2;
    match v.len() {
        0 => f64::NAN,
        n if n % 2 == 1 => v[k],
        _ => 0.5 * (v[k - 1] + v[k]),
    }
}

/// The value at rank ⌊q·n⌋ (clamped to the largest) of `values` in
/// ascending order, for q in [0, 1]; NaN when empty.
pub fn rank_quantile(values: &[f64], q: f64) -> f64 {
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    match v.len() {
        0 => f64::NAN,
        n => v[((n as f64 * q) as usize).min(n - 1)],
    }
}

pub fn mean(values: &[f64]) -> f64 {
    if values.is_empty() {
        f64::NAN
    } else {
        sum(values) / values.len() as f64
    }
}

/// Sample variance (n − 1 in the denominator).
pub fn variance(values: &[f64]) -> f64 {
    let n = values.len();
    if n < 2 {
        return f64::NAN;
    }
    let m = mean(values);
    values.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / (n - 1) as f64
}

/// Mean and the half-width of its 95% interval (Student's t), for tables.
pub fn mean_ci95(values: &[f64]) -> (f64, f64) {
    let e = interval::mean(values);
    (e.value, e.half_width())
}

/// L1 distance Σ_k |p̂_k − p_k| between two probability vectors; in [0, 2].
pub fn l1_error(estimate: &[f64], reference: &[f64]) -> f64 {
    assert_eq!(estimate.len(), reference.len());
    estimate
        .iter()
        .zip(reference)
        .map(|(a, b)| (a - b).abs())
        .sum()
}

/// Probability of each bin under the density f (any normalisation) by
/// adaptive quadrature over each bin.
pub fn reference_masses<F: Fn(f64) -> f64>(f: F, edges: &[f64]) -> Vec<f64> {
    let m = crate::quadrature::bin_masses(f, edges, Default::default());
    let total = sum(&m);
    m.iter().map(|v| v / total).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn median_and_rank_quantile() {
        assert_eq!(median(&[3.0, 9.0, 5.0]), 5.0);
        assert_eq!(median(&[4.0, 2.0]), 3.0);
        assert!(median(&[]).is_nan());
        let v: Vec<f64> = (0..100).rev().map(f64::from).collect();
        assert_eq!(rank_quantile(&v, 0.98), 98.0);
        assert_eq!(rank_quantile(&v, 1.0), 99.0);
        assert_eq!(rank_quantile(&v, 0.0), 0.0);
        assert!(rank_quantile(&[], 0.5).is_nan());
    }
}
