//! Error without a reference: the spread of independent unbiased renders.
//!
//! For an unbiased estimator the mean squared error of a pixel *is* its
//! variance, and `n` independent renders `X_1 … X_n` of the same image
//! estimate it with no reference at all: over pixels `j` with weights
//! `w_j` (a region, a normalisation),
//!
//! `MSE = Σ_j w_j Var X_j`, estimated without bias by
//! `Û = 1/(n(n−1)) Σ_{r≠s} D_rs / 2`, `D_rs = Σ_j w_j (X_rj − X_sj)²`,
//!
//! since `E (X_r − X_s)² = 2 Var X` for independent `r ≠ s`. `Û` is a
//! U-statistic of degree 2 over the runs, which is why a run's own share of
//! it cannot be passed on to an interval as an independent value: the
//! share `e_r = Σ_{s≠r} D_rs / (2(n−1))` of run `r` shares each `D_rs` with
//! run `s`, and a jackknife over the `e_r` as if they were independent
//! would leave out `(n−2)/(2(n−1))` of the true leave-one-out change (an
//! interval 2.5 times too narrow at n = 6). So a [`Spread`] keeps the whole
//! matrix `D` at every checkpoint, and every statistic recomputes `Û` from
//! the runs that a jackknife keeps ([`crate::stats::interval::jackknife`]):
//! the delete-one jackknife of the U-statistic itself.
//!
//! What a reference would add and this leaves out: a bias. Both estimators
//! compared here (path tracing and PSSMLT with large steps) are unbiased for
//! the same image, and path tracing's paths and PSSMLT's chains are cut at
//! the same vertex count, so their bias is the same and cancels in a ratio.
//! A biased method (PSSMLT without large steps, which misses regions) must
//! not be measured this way: its spread says nothing of what it misses.
//!
//! Efficiency is `1/(MSE·t)` fitted over the last decade of work as
//! [`crate::curve::Runs::ln_efficiency`] does (mean of `ln(MSE_k·t_k)`,
//! `t_k` the mean run time at checkpoint `k`), with the same guard: a
//! ratio of efficiencies is a statement about equal time only where the
//! fitted slope of ln MSE against ln t is compatible with −1.

use serde::{Deserialize, Serialize};

use crate::curve::{Seconds, slope};
use crate::stats::Estimate;
use crate::stats::interval::{self, Scale, jackknife_at};

/// `n` independent renders of one image measured at the same checkpoints.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Spread {
    /// Camera samples (bootstrap included) at each checkpoint.
    pub steps: Vec<u64>,
    /// `seconds[r][k]`: run `r`'s sampling time to checkpoint `k`.
    pub seconds: Vec<Vec<Seconds>>,
    /// `d[k]`: the `n × n` matrix `D_rs` at checkpoint `k`, row-major.
    pub d: Vec<Vec<f64>>,
}

impl Spread {
    /// From each run's image at each checkpoint (`images[r][k][j]`, the
    /// luminance of pixel `j`) and the pixel weights `w_j`.
    pub fn new(
        images: &[Vec<Vec<f64>>],
        w: &[f64],
        steps: Vec<u64>,
        seconds: Vec<Vec<Seconds>>,
    ) -> Spread {
        let n = images.len();
        let checkpoints = steps.len();
        assert!(
            images.iter().all(|r| r.len() == checkpoints) && seconds.len() == n,
            "every run measured at every checkpoint"
        );
        let d = (0..checkpoints)
            .map(|k| {
                let mut m = vec![0.0; n * n];
                for r in 0..n {
                    for s in r + 1..n {
                        let v: f64 = images[r][k]
                            .iter()
                            .zip(&images[s][k])
                            .zip(w)
                            .map(|((a, b), w)| w * (a - b) * (a - b))
                            .sum();
                        m[r * n + s] = v;
                        m[s * n + r] = v;
                    }
                }
                m
            })
            .collect();
        Spread { steps, seconds, d }
    }

    /// Runs.
    pub fn len(&self) -> usize {
        self.seconds.len()
    }

    pub fn is_empty(&self) -> bool {
        self.seconds.is_empty()
    }

    /// `Û` at checkpoint `k` over the runs `ix` (at least 2).
    pub fn mse_of(&self, k: usize, ix: &[usize]) -> f64 {
        let n = self.len();
        let m = ix.len();
        if m < 2 {
            return f64::NAN;
        }
        let mut sum = 0.0;
        for (a, &r) in ix.iter().enumerate() {
            for &s in &ix[a + 1..] {
                sum += self.d[k][r * n + s];
            }
        }
        // Σ over unordered pairs = ½ Σ_{r≠s}; Û = Σ_{r≠s} D/(2 m(m−1)).
        sum / (m * (m - 1)) as f64
    }

    /// Mean run time at checkpoint `k` over the runs `ix`. The mean, not
    /// the median: a jackknife needs a smooth statistic, and the
    /// leave-one-out medians of 4 runs jump between two values.
    pub fn seconds_of(&self, k: usize, ix: &[usize]) -> f64 {
        ix.iter().map(|&r| self.seconds[r][k].0).sum::<f64>() / ix.len() as f64
    }

    fn last_decade(&self) -> Vec<usize> {
        let last = self.steps.last().copied().unwrap_or(0) as f64;
        (0..self.steps.len())
            .filter(|&k| self.steps[k] as f64 >= last / 10.0)
            .collect()
    }

    /// ln of 1/(MSE·t) fitted over the last decade, over the runs `ix`.
    pub fn ln_efficiency(&self, ix: &[usize]) -> f64 {
        let ks = self.last_decade();
        -ks.iter()
            .map(|&k| (self.mse_of(k, ix) * self.seconds_of(k, ix)).ln())
            .sum::<f64>()
            / ks.len() as f64
    }

    /// ln of 1/(MSE·t) at checkpoint `k` alone.
    pub fn ln_efficiency_at(&self, k: usize, ix: &[usize]) -> f64 {
        -(self.mse_of(k, ix) * self.seconds_of(k, ix)).ln()
    }

    /// Slope of ln MSE against ln t over the last decade, runs `ix`.
    pub fn time_slope_of(&self, ix: &[usize]) -> f64 {
        let pts: Vec<(f64, f64)> = self
            .last_decade()
            .into_iter()
            .map(|k| (self.seconds_of(k, ix).ln(), self.mse_of(k, ix).ln()))
            .collect();
        slope(&pts)
    }

    /// [`Spread::time_slope_of`] with its jackknife-t interval at `level`.
    pub fn time_slope_at(&self, level: f64) -> Estimate {
        jackknife_at(&[self.len()], Scale::Linear, level, |ix| {
            self.time_slope_of(ix[0])
        })
    }

    /// `Û` at checkpoint `k` with its jackknife-t interval (log scale).
    pub fn mse_at(&self, k: usize) -> Estimate {
        jackknife_at(&[self.len()], Scale::Log, interval::LEVEL, |ix| {
            self.mse_of(k, ix[0])
        })
    }

    /// Why this spread's efficiency is no constant over its last decade, if
    /// it is not (as [`crate::curve::Runs::off_regime`]).
    pub fn off_regime(&self, name: &str) -> Option<String> {
        crate::curve::off_regime_of(name, &self.time_slope_at(interval::LEVEL))
    }
}

/// Efficiency of `a` over `b`, each fitted over its last decade, jackknife-t
/// over both sets of runs (log scale), at `level`.
pub fn efficiency_ratio_at(a: &Spread, b: &Spread, level: f64) -> Estimate {
    jackknife_at(&[a.len(), b.len()], Scale::Log, level, |ix| {
        (a.ln_efficiency(ix[0]) - b.ln_efficiency(ix[1])).exp()
    })
}

/// Efficiency of `a` over `b` at one checkpoint each (`ka`, `kb`):
/// `(MSE_b·t_b)/(MSE_a·t_a)`, jackknife-t (log scale), at `level`.
pub fn efficiency_ratio_at_checkpoint(
    a: &Spread,
    ka: usize,
    b: &Spread,
    kb: usize,
    level: f64,
) -> Estimate {
    jackknife_at(&[a.len(), b.len()], Scale::Log, level, |ix| {
        (a.ln_efficiency_at(ka, ix[0]) - b.ln_efficiency_at(kb, ix[1])).exp()
    })
}

/// Why the efficiency ratio of `a` over `b` is no statement about equal
/// time, if it is not: either spread off the MSE ∝ 1/t regime.
pub fn off_regime(a: (&str, &Spread), b: (&str, &Spread)) -> Option<String> {
    match (a.1.off_regime(a.0), b.1.off_regime(b.0)) {
        (Some(x), Some(y)) => Some(format!("{x}; {y}")),
        (x, y) => x.or(y),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::{stream, uniform};

    fn gaussian_runs(n: usize, pixels: usize, sd: f64, seed: u64) -> Vec<Vec<Vec<f64>>> {
        let mut rng = stream(seed, 0);
        (0..n)
            .map(|_| {
                vec![
                    (0..pixels)
                        .map(|_| {
                            // Sum of 12 uniforms: near-normal, mean 6, variance 1.
                            let z: f64 = (0..12).map(|_| uniform(&mut rng)).sum::<f64>() - 6.0;
                            1.0 + sd * z
                        })
                        .collect(),
                ]
            })
            .collect()
    }

    #[test]
    fn the_u_statistic_is_the_mean_pixel_variance() {
        let runs = gaussian_runs(6, 20_000, 0.3, 1);
        let w = vec![1.0 / 20_000.0; 20_000];
        let s = Spread::new(&runs, &w, vec![10], vec![vec![Seconds(1.0)]; 6]);
        let all: Vec<usize> = (0..6).collect();
        let u = s.mse_of(0, &all);
        assert!((u - 0.09).abs() < 0.09 * 0.02, "{u}");
        // Each pixel's sample variance, averaged: the same number.
        let direct: f64 = (0..20_000)
            .map(|j| {
                let m = runs.iter().map(|r| r[0][j]).sum::<f64>() / 6.0;
                runs.iter().map(|r| (r[0][j] - m).powi(2)).sum::<f64>() / 5.0
            })
            .sum::<f64>()
            / 20_000.0;
        assert!((u - direct).abs() < 1e-12 * direct, "{u} {direct}");
    }
}
