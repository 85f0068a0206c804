//! The effective sample size of a photon estimator, from batch means of its
//! per-point estimates.
//!
//! A run of N steps (chain iterations or uniform paths) is cut into B equal
//! batches; each batch's estimate of the luminance Y_j at every measurement
//! point gives, by the spread of the B batch estimates, the variance of the
//! run's estimate Var(Ŷ_j) — correlated steps and all. The ESS of the run is
//! then the number of *independent visible paths of uniform photon tracing*
//! whose estimate has the same variance, summed over points (as the squared
//! error is):
//!
//!   ESS = Σ_j w_j / Σ_j Var(Ŷ_j),  w_j = V_c² E_π[x_j²] − V_c³ E_π[x_j]²,
//!
//! where x_j is what one visible path (a draw from π, the uniform density on
//! the visible set) gives point j: uniform tracing with n visible paths has
//! Var(Ŷ_j) = w_j / n. So ESS/s of two methods has the ratio of their
//! efficiencies 1/(MSE·t) whenever their errors are their variances.
//!
//! The chain's estimate is Ŷ_j = V̂_c · m̂_j (m̂_j its average of x_j), so
//! to first order Var(Ŷ_j) = V_c² Var(m̂_j) + m_j² Var(V̂_c): the batch means
//! give Var(m̂_j); V̂_c is a proportion of independent uniform samples, of
//! binomial variance (a batch holds too few visible ones when V_c ≪ 1/batch
//! length, and none of the start search's). The scale error of V̂_c, which
//! no mutation can reduce, is thus in the ESS. Beside it:
//! the ESS the chain would have with V_c known, Σ_j w_j / Σ_j V_c² Var(m̂_j),
//! and the classical ESS of its average, Σ_j Var_π(x_j) / Σ_j Var(m̂_j).

use serde::{Deserialize, Serialize};

/// Per-point luminance sums in B batches of `len` steps, the per-point sum
/// of squares of what each step recorded, and (uniform tracing) each batch's
/// visible paths.
#[derive(Debug, Clone)]
pub struct PointBatches {
    batches: usize,
    len: u64,
    points: usize,
    /// [b · points + j]: Σ over the steps of batch b of x_j.
    sum: Vec<f64>,
    /// [j]: Σ over all steps of x_j².
    sum_sq: Vec<f64>,
    /// Visible paths per batch (uniform tracing).
    visible: Vec<u64>,
}

/// What the batches say about one run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PointEss {
    /// Independent visible paths of uniform tracing the estimate is worth.
    pub ess: f64,
    /// Chain only: the same for V_c · m̂, its average scaled by the exact
    /// V_c (what the mutations achieve; V̂_c's error left out).
    pub ess_known_vc: Option<f64>,
    /// Chain only: the classical ESS Σ_j Var_π(x_j) / Σ_j Var(m̂_j) of its
    /// average, in iterations (N / ESS is the integrated autocorrelation time).
    pub ess_average: Option<f64>,
    /// Σ_j w_j: the summed per-point variance of one visible path of
    /// uniform tracing, so that Σ_j Var(Ŷ_j) = per_path / ess.
    pub per_path: f64,
    /// Steps the batches cover.
    pub steps: u64,
}

impl PointBatches {
    /// `batches` batches of `len` steps each over `points` points.
    pub fn new(points: usize, batches: usize, len: u64) -> PointBatches {
        let batches = batches.max(2);
        PointBatches {
            batches,
            len: len.max(1),
            points,
            sum: vec![0.0; batches * points],
            sum_sq: vec![0.0; points],
            visible: vec![0; batches],
        }
    }

    /// Steps per batch.
    pub fn batch_len(&self) -> u64 {
        self.len
    }

    /// The batch of step `step` (0-based); steps past the last batch are
    /// not recorded.
    #[inline(always)]
    pub fn batch_of(&self, step: u64) -> Option<usize> {
        let b = (step / self.len) as usize;
        (b < self.batches).then_some(b)
    }

    /// `count` steps of batch `b` each recorded x_j = `lum` at the listed
    /// (distinct) points.
    #[inline]
    pub fn add(&mut self, b: usize, lum: &[(u32, f64)], count: u64) {
        let c = count as f64;
        let row = &mut self.sum[b * self.points..(b + 1) * self.points];
        for &(j, y) in lum {
            row[j as usize] += c * y;
            self.sum_sq[j as usize] += c * y * y;
        }
    }

    /// One visible path in batch `b` (uniform tracing).
    #[inline(always)]
    pub fn add_visible(&mut self, b: usize) {
        self.visible[b] += 1;
    }

    fn steps(&self) -> u64 {
        self.len * self.batches as u64
    }

    /// ESS of a uniform-tracing run: every step one path, x_j = 0 for the
    /// invisible ones, Ŷ_j = mean of x_j.
    pub fn uniform_ess(&self) -> PointEss {
        let (n, nb, l) = (self.steps() as f64, self.batches as f64, self.len as f64);
        let vc = self.visible.iter().sum::<u64>() as f64 / n;
        let (mut w, mut v) = (0.0, 0.0);
        for j in 0..self.points {
            let col = |b: usize| self.sum[b * self.points + j] / l;
            let mean = (0..self.batches).map(col).sum::<f64>() / nb;
            let s2 = (0..self.batches)
                .map(|b| (col(b) - mean).powi(2))
                .sum::<f64>()
                / (nb - 1.0);
            // One path's variance, times V_c: one visible path's.
            w += vc * (self.sum_sq[j] / n - mean * mean);
            v += s2 / nb;
        }
        PointEss {
            ess: ratio(w, v),
            ess_known_vc: None,
            ess_average: None,
            per_path: w,
            steps: self.steps(),
        }
    }

    /// ESS of a chain run whose estimate is `vc` · (its average of x_j),
    /// `vc` from `samples` independent uniform samples.
    pub fn chain_ess(&self, vc: f64, samples: u64) -> PointEss {
        let (n, nb, l) = (self.steps() as f64, self.batches as f64, self.len as f64);
        // V̂_c is a binomial proportion of its own uniform samples (the
        // start search excluded).
        let var_vc = vc * (1.0 - vc) / samples.max(1) as f64;
        let (mut w, mut v, mut var_pi, mut var_m) = (0.0, 0.0, 0.0, 0.0);
        for j in 0..self.points {
            let col = |b: usize| self.sum[b * self.points + j] / l;
            let m = (0..self.batches).map(col).sum::<f64>() / nb;
            let ex2 = self.sum_sq[j] / n;
            let vm = (0..self.batches).map(|b| (col(b) - m).powi(2)).sum::<f64>() / (nb - 1.0) / nb;
            // Var(V̂_c m̂_j) to first order; the uniform samples do not
            // depend on the chain's state, so the two are uncorrelated.
            v += vc * vc * vm + m * m * var_vc;
            var_m += vm;
            w += vc * vc * ex2 - vc * vc * vc * m * m;
            var_pi += ex2 - m * m;
        }
        PointEss {
            ess: ratio(w, v),
            ess_known_vc: Some(ratio(w, vc * vc * var_m)),
            ess_average: Some(ratio(var_pi, var_m)),
            per_path: w,
            steps: self.steps(),
        }
    }
}

/// a / b, or 0 when b is not positive (nothing recorded).
fn ratio(a: f64, b: f64) -> f64 {
    if b > 0.0 { a / b } else { 0.0 }
}
