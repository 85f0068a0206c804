//! Convergence diagnostics as Stan and ArviZ compute them: rank-normalised
//! split R̂, bulk ESS and tail ESS (Vehtari, Gelman, Simpson, Carpenter and
//! Bürkner 2021, "Rank-normalization, folding, and localization: an improved
//! R̂ for assessing convergence of MCMC", Bayesian Analysis 16(2)).
//!
//! Every function takes `chains[c][i]`, draw i of chain c. Chains of unequal
//! length are cut to the shortest. The definitions follow ArviZ's
//! `rhat(method="rank")`, `ess(method="bulk")` and `ess(method="tail")`
//! step by step (ArviZ 0.23.4 agrees to 1e-10 on the values pinned in the
//! tests below), with one difference: ArviZ gives R̂ = NaN for a single
//! chain, while this module, like Stan, compares that chain's two halves.
//! A single chain still cannot show a mode it never visited.

use super::ess::{autocovariance, gelman_rubin};
use super::interval::z_quantile;
use super::{mean, median, variance};

/// R̂ above which chains are flagged: Stan's and ArviZ's current threshold
/// (Vehtari et al. 2021; it replaced the older 1.1).
pub const RANK_RHAT_LIMIT: f64 = 1.01;

/// Bulk and tail ESS below this many per chain are flagged, as the
/// paper and the `posterior` R package recommend: 400 with four chains.
pub const MIN_ESS_PER_CHAIN: f64 = 100.0;

/// The rank-normalised diagnostics of one scalar over several chains.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RankDiagnostics {
    /// max(`rhat_bulk`, `rhat_folded`): what Stan and ArviZ report as R̂.
    pub rhat: f64,
    /// R̂ of the rank-normalised split chains: sees chains whose locations
    /// differ.
    pub rhat_bulk: f64,
    /// R̂ of the rank-normalised split chains folded about the median,
    /// |x − median|: sees chains with one location but different spreads.
    pub rhat_folded: f64,
    /// ESS of the rank-normalised split chains (the bulk of the
    /// distribution: means and medians).
    pub bulk_ess: f64,
    /// The smaller ESS of the indicators I(x ≤ q05) and I(x ≤ q95) on split
    /// chains (the 5% and 95% quantiles).
    pub tail_ess: f64,
}

impl RankDiagnostics {
    const NAN: RankDiagnostics = RankDiagnostics {
        rhat: f64::NAN,
        rhat_bulk: f64::NAN,
        rhat_folded: f64::NAN,
        bulk_ess: f64::NAN,
        tail_ess: f64::NAN,
    };
}

/// Chains cut to their common length, or None when there is no chain,
/// fewer than 4 draws per chain, or a NaN (ArviZ's validity rule).
fn common(chains: &[Vec<f64>]) -> Option<Vec<&[f64]>> {
    let n = chains.iter().map(Vec::len).min()?;
    if n < 4 || chains.iter().any(|c| c[..n].iter().any(|v| v.is_nan())) {
        return None;
    }
    Some(chains.iter().map(|c| &c[..n]).collect())
}

/// Each chain cut into its first and last halves (a chain of odd length
/// loses its middle draw), so that a chain that drifts disagrees with
/// itself: 2·C chains of ⌊n/2⌋ draws.
pub fn split_chains<C: AsRef<[f64]>>(chains: &[C]) -> Vec<Vec<f64>> {
    chains
        .iter()
        .flat_map(|c| {
            let c = c.as_ref();
            let half = c.len() / 2;
            [c[..half].to_vec(), c[c.len() - half..].to_vec()]
        })
        .collect()
}

/// Rank normalisation: every draw replaced by z = Φ⁻¹((r − 3/8)/(S + 1/4)),
/// r its rank among all S draws of all chains pooled (1 for the smallest,
/// ties given their average rank; Blom's offset 3/8). The result is normal
/// whatever the distribution of the draws, so R̂ and ESS work for heavy
/// tails too. NaN draws are not allowed (they sort last).
pub fn rank_normalise<C: AsRef<[f64]>>(chains: &[C]) -> Vec<Vec<f64>> {
    let flat: Vec<f64> = chains
        .iter()
        .flat_map(|c| c.as_ref().iter().copied())
        .collect();
    let s = flat.len();
    let mut order: Vec<usize> = (0..s).collect();
    order.sort_by(|&a, &b| flat[a].total_cmp(&flat[b]));
    let mut z = vec![0.0; s];
    let mut i = 0;
    while i < s {
        let mut j = i;
        while j + 1 < s && flat[order[j + 1]] == flat[order[i]] {
            j += 1;
        }
        // Ranks i+1 ..= j+1 share their average.
        let r = (i + j) as f64 / 2.0 + 1.0;
        let v = z_quantile((r - 0.375) / (s as f64 + 0.25));
        for &k in &order[i..=j] {
            z[k] = v;
        }
        i = j + 1;
    }
    let mut out = Vec::with_capacity(chains.len());
    let mut at = 0;
    for c in chains {
        let n = c.as_ref().len();
        out.push(z[at..at + n].to_vec());
        at += n;
    }
    out
}

/// The q-quantile of `values` by linear interpolation between order
/// statistics (R's type 7, NumPy's default, what ArviZ uses); NaN when empty.
pub fn quantile(values: &[f64], q: f64) -> f64 {
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    quantile_sorted(&v, q)
}

fn quantile_sorted(v: &[f64], q: f64) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    let h = (v.len() - 1) as f64 * q.clamp(0.0, 1.0);
    let k = h.floor() as usize;
    if k + 1 >= v.len() {
        return v[v.len() - 1];
    }
    v[k] + (h - k as f64) * (v[k + 1] - v[k])
}

/// Multi-chain effective sample size as Stan computes it: with W the mean
/// of the chains' variances, var⁺ = (n − 1)/n·W + Var(chain means), the
/// autocorrelation at lag t combines all chains as
/// ρ̂_t = 1 − (W − mean over chains of the autocovariance at t)/var⁺, and
/// τ = −1 + 2 Σ ρ̂ over Geyer's initial monotone sequence (pairs summed
/// while positive, each pair no larger than the one before), at least
/// 1/log₁₀(C·n). ESS = C·n/τ. Chains that sit in different places make
/// var⁺ large and every ρ̂_t near 1, so their ESS is small however long they
/// run. NaN with no chain, fewer than 2 draws per chain, or a NaN draw;
/// C·n when every draw is the same (ArviZ's convention).
///
/// This is the raw ESS of the draws as given: [`bulk_ess`] and [`tail_ess`]
/// are what to report.
pub fn multi_chain_ess<C: AsRef<[f64]>>(chains: &[C]) -> f64 {
    let m = chains.len();
    let n = chains.iter().map(|c| c.as_ref().len()).min().unwrap_or(0);
    if m == 0 || n < 2 {
        return f64::NAN;
    }
    let chains: Vec<&[f64]> = chains.iter().map(|c| &c.as_ref()[..n]).collect();
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for &v in chains.iter().flat_map(|c| c.iter()) {
        if v.is_nan() {
            return f64::NAN;
        }
        lo = lo.min(v);
        hi = hi.max(v);
    }
    let total = (m * n) as f64;
    if hi - lo < 1e-15 {
        return total;
    }
    let acov: Vec<Vec<f64>> = chains.iter().map(|c| autocovariance(c)).collect();
    let nf = n as f64;
    let mean_acov = |t: usize| acov.iter().map(|a| a[t]).sum::<f64>() / m as f64;
    let mean_var = mean_acov(0) * nf / (nf - 1.0);
    let mut var_plus = mean_var * (nf - 1.0) / nf;
    if m > 1 {
        let means: Vec<f64> = chains.iter().map(|c| mean(c)).collect();
        var_plus += variance(&means);
    }
    let rho_at = |t: usize| 1.0 - (mean_var - mean_acov(t)) / var_plus;
    let mut rho = vec![0.0; n];
    let mut even = 1.0;
    rho[0] = even;
    let mut odd = rho_at(1);
    rho[1] = odd;
    // Geyer's initial positive sequence: pairs of lags while their sum is > 0.
    let mut t = 1usize;
    while t + 3 < n && even + odd > 0.0 {
        even = rho_at(t + 1);
        odd = rho_at(t + 2);
        if even + odd >= 0.0 {
            rho[t + 1] = even;
            rho[t + 2] = odd;
        }
        t += 2;
    }
    // The last lag kept is max_t = t − 2 (−1 when no pair was added).
    let end = t - 1; // max_t + 1
    if even > 0.0 {
        rho[end] = even;
    }
    // Geyer's initial monotone sequence: no pair larger than the one before.
    let mut t = 1usize;
    while t + 3 <= end {
        if rho[t + 1] + rho[t + 2] > rho[t - 1] + rho[t] {
            rho[t + 1] = (rho[t - 1] + rho[t]) / 2.0;
            rho[t + 2] = rho[t + 1];
        }
        t += 2;
    }
    if rho.iter().any(|r| r.is_nan()) {
        return f64::NAN;
    }
    let tau = -1.0 + 2.0 * super::sum(&rho[..end]) + rho[end];
    total / tau.max(1.0 / total.log10())
}

/// Bulk ESS: [`multi_chain_ess`] of the rank-normalised split chains
/// (ArviZ `ess(method="bulk")`). NaN with fewer than 4 draws per chain.
pub fn bulk_ess(chains: &[Vec<f64>]) -> f64 {
    rank_diagnostics(chains).bulk_ess
}

/// Tail ESS: the smaller [`multi_chain_ess`] of the split-chain indicators
/// I(x ≤ q05) and I(x ≤ q95), q the quantiles of all draws pooled (ArviZ
/// `ess(method="tail")`). NaN with fewer than 4 draws per chain.
pub fn tail_ess(chains: &[Vec<f64>]) -> f64 {
    rank_diagnostics(chains).tail_ess
}

/// Rank-normalised split R̂: the larger of the R̂ of the rank-normalised
/// split chains and that of the rank-normalised split chains folded about
/// their median (ArviZ `rhat(method="rank")`). About 1 when the chains
/// agree; flag above [`RANK_RHAT_LIMIT`]. NaN with fewer than 4 draws per
/// chain.
pub fn rank_rhat(chains: &[Vec<f64>]) -> f64 {
    rank_diagnostics(chains).rhat
}

/// R̂, bulk ESS and tail ESS at once (one sort per quantity).
pub fn rank_diagnostics(chains: &[Vec<f64>]) -> RankDiagnostics {
    let Some(chains) = common(chains) else {
        return RankDiagnostics::NAN;
    };
    let split = split_chains(&chains);
    let z = rank_normalise(&split);
    let rhat_bulk = gelman_rubin(&z);
    let med = median(&split.concat());
    let folded: Vec<Vec<f64>> = split
        .iter()
        .map(|c| c.iter().map(|x| (x - med).abs()).collect())
        .collect();
    let rhat_folded = gelman_rubin(&rank_normalise(&folded));
    let bulk_ess = multi_chain_ess(&z);
    let mut sorted = chains.concat();
    sorted.sort_by(f64::total_cmp);
    let tail_ess = [0.05, 0.95]
        .map(|q| {
            let at = quantile_sorted(&sorted, q);
            let below: Vec<Vec<f64>> = chains
                .iter()
                .map(|c| c.iter().map(|&x| f64::from(u8::from(x <= at))).collect())
                .collect();
            multi_chain_ess(&split_chains(&below))
        })
        .into_iter()
        .fold(f64::INFINITY, f64::min);
    RankDiagnostics {
        rhat: rhat_bulk.max(rhat_folded),
        rhat_bulk,
        rhat_folded,
        bulk_ess,
        tail_ess,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand_distr::{Distribution, StandardNormal};

    fn normal(rng: &mut crate::rng::Generator) -> f64 {
        StandardNormal.sample(rng)
    }

    /// `chains` chains of `n` iid N(mean_c, sd_c²) draws.
    fn iid(seed: u64, n: usize, params: &[(f64, f64)]) -> Vec<Vec<f64>> {
        params
            .iter()
            .enumerate()
            .map(|(c, &(m, s))| {
                let mut rng = crate::rng::stream(seed, c as u64);
                (0..n).map(|_| m + s * normal(&mut rng)).collect()
            })
            .collect()
    }

    /// AR(1) chains x_t = ρ x_{t−1} + √(1 − ρ²) ε_t started in stationarity.
    fn ar1(seed: u64, chains: usize, n: usize, rho: f64) -> Vec<Vec<f64>> {
        (0..chains)
            .map(|c| {
                let mut rng = crate::rng::stream(seed, c as u64);
                let mut x = normal(&mut rng);
                (0..n)
                    .map(|_| {
                        x = rho * x + (1.0 - rho * rho).sqrt() * normal(&mut rng);
                        x
                    })
                    .collect()
            })
            .collect()
    }

    /// Deterministic chains with ties (a Metropolis chain repeats its state
    /// on every rejection), 3 chains of 25 draws, odd so the split drops a
    /// middle draw.
    fn pinned_chains() -> Vec<Vec<f64>> {
        (0..3)
            .map(|c| {
                (0..25)
                    .map(|i| ((i * i * 7 + c * 5 + i * 3) % 11) as f64 / 3.0 + c as f64 * 0.3)
                    .collect()
            })
            .collect()
    }

    #[test]
    fn matches_arviz_on_pinned_values() {
        // ArviZ 0.23.4 (arviz.rhat, arviz.ess with method "bulk", "tail"
        // and "mean") on the array x[c][i] of `pinned_chains`:
        //   import numpy as np, arviz as az
        //   x = np.array([[((i*i*7 + c*5 + i*3) % 11)/3 + c*0.3
        //                  for i in range(25)] for c in range(3)])
        let d = rank_diagnostics(&pinned_chains());
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-10 * b.abs();
        assert!(close(d.rhat, ARVIZ_RHAT), "{d:?}");
        assert!(close(d.bulk_ess, ARVIZ_BULK), "{d:?}");
        assert!(close(d.tail_ess, ARVIZ_TAIL), "{d:?}");
        let mean_ess = multi_chain_ess(&split_chains(&pinned_chains()));
        assert!(close(mean_ess, ARVIZ_MEAN), "{mean_ess}");
        // Broken variants miss the pins: no split, or ties not averaged.
        let unsplit = multi_chain_ess(&rank_normalise(&pinned_chains()));
        assert!(!close(unsplit, ARVIZ_BULK), "{unsplit}");
        let mut jittered = pinned_chains();
        for (k, v) in jittered.iter_mut().flatten().enumerate() {
            *v += 1e-9 * k as f64;
        }
        let d = rank_diagnostics(&jittered);
        assert!(
            !close(d.bulk_ess, ARVIZ_BULK) && !close(d.rhat, ARVIZ_RHAT),
            "{d:?}"
        );
    }

    const ARVIZ_RHAT: f64 = 1.0598133046651526;
    const ARVIZ_BULK: f64 = 40.827964818320154;
    const ARVIZ_TAIL: f64 = 41.31799655828276;
    const ARVIZ_MEAN: f64 = 57.45984170904189;

    #[test]
    fn hand_computed_ranks_quantile_and_rhat() {
        // Ranks of [2, 1, 2 | 5]: 1 → 1, the two 2s → 2.5, 5 → 4; S = 4.
        let z = rank_normalise(&[vec![2.0, 1.0, 2.0], vec![5.0]]);
        let phi = |r: f64| z_quantile((r - 0.375) / 4.25);
        assert_eq!(z, vec![vec![phi(2.5), phi(1.0), phi(2.5)], vec![phi(4.0)]]);
        assert!((phi(2.5)).abs() < 1e-12, "the middle rank maps to 0");
        // Type 7: h = 9·0.05 = 0.45 between 0 and 10.
        let v: Vec<f64> = (0..10).map(|i| 10.0 * i as f64).collect();
        assert!((quantile(&v, 0.05) - 4.5).abs() < 1e-12);
        assert_eq!(quantile(&v, 1.0), 90.0);
        assert_eq!(
            split_chains(&[vec![1.0, 2.0, 3.0, 4.0, 5.0]]),
            vec![vec![1.0, 2.0], vec![4.0, 5.0]]
        );
        // By hand: chains [0,2,4,6] and [1,3,5,7] split to [0,2], [4,6],
        // [1,3], [5,7], of ranks 1,3 | 5,7 | 2,4 | 6,8 among S = 8; R̂² =
        // ((n−1)/n·W + Var(means))/W with n = 2 on their z.
        let chains = vec![vec![0.0, 2.0, 4.0, 6.0], vec![1.0, 3.0, 5.0, 7.0]];
        let p = |r: f64| z_quantile((r - 0.375) / 8.25);
        let z: Vec<[f64; 2]> = [[1.0, 3.0], [5.0, 7.0], [2.0, 4.0], [6.0, 8.0]]
            .map(|[a, b]| [p(a), p(b)])
            .to_vec();
        let means: Vec<f64> = z.iter().map(|c| (c[0] + c[1]) / 2.0).collect();
        let w = z.iter().map(|c| (c[0] - c[1]).powi(2) / 2.0).sum::<f64>() / 4.0;
        let bulk = ((0.5 * w + variance(&means)) / w).sqrt();
        let d = rank_diagnostics(&chains);
        assert!((d.rhat_bulk - bulk).abs() < 1e-12, "{d:?} vs {bulk}");
        assert!(d.rhat_bulk > 1.5, "halves that do not overlap: {d:?}");
    }

    #[test]
    fn iid_chains_agree_and_are_worth_their_draws() {
        let s = 4 * 4000;
        let d = rank_diagnostics(&iid(1, 4000, &[(0.0, 1.0); 4]));
        assert!(d.rhat < 1.005 && d.rhat >= 0.999, "{d:?}");
        let r = d.bulk_ess / s as f64;
        assert!(r > 0.9 && r < 1.1, "bulk ESS {} of {s}", d.bulk_ess);
        let r = d.tail_ess / s as f64;
        assert!(r > 0.8 && r < 1.2, "tail ESS {} of {s}", d.tail_ess);
        // The same draws sorted within each chain are a drifting chain: the
        // split halves disagree and the ESS collapses.
        let mut sorted = iid(1, 4000, &[(0.0, 1.0); 4]);
        for c in &mut sorted {
            c.sort_by(f64::total_cmp);
        }
        let d = rank_diagnostics(&sorted);
        assert!(d.rhat > 1.5 && d.bulk_ess < 0.01 * s as f64, "{d:?}");
    }

    #[test]
    fn ar1_ess_is_draws_times_one_minus_rho_over_one_plus_rho() {
        let (chains, n) = (4, 50_000);
        let s = (chains * n) as f64;
        for rho in [0.5, 0.9] {
            let x = ar1(2, chains, n, rho);
            let expected = s * (1.0 - rho) / (1.0 + rho);
            for (name, e) in [
                ("multi-chain", multi_chain_ess(&split_chains(&x))),
                ("bulk", bulk_ess(&x)),
            ] {
                assert!(
                    (e / expected - 1.0).abs() < 0.15,
                    "rho {rho}: {name} ESS {e}, expected {expected}"
                );
            }
            // Shuffled within each chain, the draws are independent: the
            // ESS is then all of them, outside the window above.
            let mut shuffled = x.clone();
            for (c, v) in shuffled.iter_mut().enumerate() {
                let mut rng = crate::rng::stream(3, c as u64);
                for i in (1..v.len()).rev() {
                    let j = (crate::rng::uniform(&mut rng) * (i + 1) as f64) as usize;
                    v.swap(i, j);
                }
            }
            let e = bulk_ess(&shuffled);
            assert!((e / s - 1.0).abs() < 0.1, "rho {rho}: shuffled {e}");
            assert!(e > 1.5 * expected);
        }
    }

    #[test]
    fn shifted_means_are_flagged() {
        let same = rank_diagnostics(&iid(4, 1000, &[(0.0, 1.0); 4]));
        assert!(same.rhat < RANK_RHAT_LIMIT, "{same:?}");
        // One chain of four δ = 0.5 standard deviations off: by hand, the
        // eight split chains' means are δ (twice) and 0 (six times), of
        // variance (2·(3δ/4)² + 6·(δ/4)²)/7 = 3δ²/14 ≈ 0.054 for W ≈ 1, so
        // R̂ ≈ √(499/500 + 0.054) ≈ 1.026 (ranking keeps the normal as it is).
        let off = rank_diagnostics(&iid(
            4,
            1000,
            &[(0.0, 1.0), (0.0, 1.0), (0.0, 1.0), (0.5, 1.0)],
        ));
        assert!(off.rhat_bulk > 1.015 && off.rhat_bulk < 1.045, "{off:?}");
        let far = rank_diagnostics(&iid(
            4,
            1000,
            &[(0.0, 1.0), (0.0, 1.0), (0.0, 1.0), (3.0, 1.0)],
        ));
        assert!(far.rhat > 1.3 && far.bulk_ess < 0.1 * 4000.0, "{far:?}");
    }

    #[test]
    fn different_spreads_are_caught_by_the_folded_rhat_only() {
        let x = iid(5, 2000, &[(0.0, 1.0), (0.0, 1.0), (0.0, 3.0), (0.0, 3.0)]);
        let d = rank_diagnostics(&x);
        assert!(d.rhat_bulk < RANK_RHAT_LIMIT, "{d:?}");
        assert!(d.rhat_folded > 1.05, "{d:?}");
        assert_eq!(d.rhat, d.rhat_folded);
        // The classic R̂ of the raw draws does not see it either.
        let classic = gelman_rubin(&x);
        assert!(classic < RANK_RHAT_LIMIT, "{classic}");
    }

    #[test]
    fn degenerate_inputs() {
        let d = rank_diagnostics(&[vec![1.0, 2.0, 3.0]]);
        assert!(d.rhat.is_nan() && d.bulk_ess.is_nan() && d.tail_ess.is_nan());
        let d = rank_diagnostics(&[vec![1.0, 2.0, f64::NAN, 4.0]]);
        assert!(d.rhat.is_nan());
        assert!(rank_diagnostics(&[]).rhat.is_nan());
        // Stuck chains, each constant at its own value: as far apart as
        // can be, and worth about one draw per split chain.
        let d = rank_diagnostics(&[vec![0.0; 100], vec![1.0; 100]]);
        // (W is rounding noise here, not exactly 0: R̂ ~ 1e16 rather than ∞.)
        assert!(d.rhat > 1e6, "{d:?}");
        assert!(d.bulk_ess < 4.0, "{d:?}");
        assert_eq!(multi_chain_ess(&[vec![2.0; 10], vec![2.0; 10]]), 20.0);
    }
}
