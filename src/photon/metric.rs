//! How far a photon estimate is from the reference, the ways Hachisuka &
//! Jensen's comparison is read: per measurement point, relative to each
//! point's own radiance, so that a few bright points cannot decide it.
//!
//! Four metrics, all root-mean-square (the curves store them as RMSE, their
//! squares are MSEs):
//! - **global**: sqrt(mean_j (Y_j − R_j)²) / mean_j R_j over every point, the
//!   old metric; a bright spot holding most of ΣR² decides it alone;
//! - **per-point**: sqrt(mean_{j lit} ((Y_j − R_j)/R_j)²), the relative error
//!   of each lit point weighted alike (the primary metric);
//! - **bright-excluded**: the global metric over the lit points outside the
//!   bright set (the brightest points that hold [`BRIGHT_SHARE`] of ΣR²);
//! - **scale-fitted**: the per-point metric after the best global scale s·Y
//!   (what is left once V̂_c's error, a scale of the whole image, is out).
//!
//! A point is *lit* when its reference luminance is at least
//! [`DARK_FRACTION`] of the median point's: darker points carry almost no
//! light, and their relative error is the reference's noise.

use crate::render::geometry::Vec3;

use super::Reference;
use crate::render::luminance;

/// Lit points: reference luminance ≥ this fraction of the median point's.
pub const DARK_FRACTION: f64 = 0.05;
/// The bright set: the brightest lit points that together hold this share
/// of Σ R² over the lit points.
pub const BRIGHT_SHARE: f64 = 0.5;

/// Names of the metrics, in the order of [`Errors`].
pub const NAMES: [&str; 4] = ["global", "per-point", "bright-excluded", "scale-fitted"];
pub const GLOBAL: usize = 0;
pub const PER_POINT: usize = 1;
pub const BRIGHT_EXCLUDED: usize = 2;
pub const SCALE_FITTED: usize = 3;

/// The four metrics of one estimate, in the order of [`NAMES`].
pub type Errors = [f64; 4];

/// The points each metric reads and the reference they compare with,
/// fixed once from the reference.
#[derive(Clone, Debug)]
pub struct PointMetrics {
    /// Reference luminance per point.
    pub r: Vec<f64>,
    /// Variance of the reference's luminance per point (from its batches).
    pub var: Vec<f64>,
    /// The lit points, and those outside the bright set.
    pub lit: Vec<u32>,
    pub dim: Vec<u32>,
    mean_all: f64,
    mean_dim: f64,
}

impl PointMetrics {
    pub fn new(reference: &Reference) -> PointMetrics {
        let r: Vec<f64> = reference.radiance.iter().map(|&a| luminance(a)).collect();
        let floor = DARK_FRACTION * crate::stats::median(&r);
        let lit: Vec<u32> = (0..r.len() as u32)
            .filter(|&j| r[j as usize] >= floor && r[j as usize] > 0.0)
            .collect();
        let mut by_brightness = lit.clone();
        by_brightness.sort_by(|&a, &b| r[b as usize].total_cmp(&r[a as usize]).then(a.cmp(&b)));
        let total: f64 = lit.iter().map(|&j| r[j as usize].powi(2)).sum();
        let (mut held, mut bright) = (0.0, 0);
        while bright < by_brightness.len() && held < BRIGHT_SHARE * total {
            held += r[by_brightness[bright] as usize].powi(2);
            bright += 1;
        }
        let mut dim = by_brightness[bright..].to_vec();
        dim.sort_unstable();
        let mean =
            |ix: &[u32]| ix.iter().map(|&j| r[j as usize]).sum::<f64>() / ix.len().max(1) as f64;
        let mean_dim = mean(&dim);
        PointMetrics {
            mean_all: r.iter().sum::<f64>() / r.len().max(1) as f64,
            mean_dim,
            var: reference.variance.clone(),
            lit,
            dim,
            r,
        }
    }

    /// Points in the bright set.
    pub fn bright(&self) -> usize {
        self.lit.len() - self.dim.len()
    }

    /// The four metrics of `estimate`.
    pub fn errors(&self, estimate: &[Vec3]) -> Errors {
        assert_eq!(estimate.len(), self.r.len(), "point counts differ");
        let y: Vec<f64> = estimate.iter().map(|&v| luminance(v)).collect();
        let n = self.r.len().max(1) as f64;
        let global = (y
            .iter()
            .zip(&self.r)
            .map(|(a, b)| (a - b).powi(2))
            .sum::<f64>()
            / n)
            .sqrt()
            / self.mean_all;
        let ratios = || self.lit.iter().map(|&j| y[j as usize] / self.r[j as usize]);
        let nl = self.lit.len().max(1) as f64;
        let per_point = (ratios().map(|q| (q - 1.0).powi(2)).sum::<f64>() / nl).sqrt();
        let nd = self.dim.len().max(1) as f64;
        let dim = (self
            .dim
            .iter()
            .map(|&j| (y[j as usize] - self.r[j as usize]).powi(2))
            .sum::<f64>()
            / nd)
            .sqrt()
            / self.mean_dim;
        // min_s Σ (s q_j − 1)²: s = Σ q / Σ q² (1 when the estimate is all zero).
        let (sq, sq2) = ratios().fold((0.0, 0.0), |(a, b), q| (a + q, b + q * q));
        let s = if sq2 > 0.0 { sq / sq2 } else { 1.0 };
        let scaled = (ratios().map(|q| (s * q - 1.0).powi(2)).sum::<f64>() / nl).sqrt();
        [global, per_point, dim, scaled]
    }

    /// The squared error the reference's own noise adds to each metric
    /// (the same in every run, so no interval over runs sees it).
    pub fn reference_floor(&self) -> Errors {
        let n = self.r.len().max(1) as f64;
        let global = self.var.iter().sum::<f64>() / n / self.mean_all.powi(2);
        let rel = self.point_floor().iter().sum::<f64>() / self.lit.len().max(1) as f64;
        let dim = self.dim.iter().map(|&j| self.var[j as usize]).sum::<f64>()
            / self.dim.len().max(1) as f64
            / self.mean_dim.powi(2);
        [global, rel, dim, rel]
    }

    /// The squared relative error the reference's own noise adds at each
    /// point, Var(R_j)/R_j² (0 off the lit set).
    pub fn point_floor(&self) -> Vec<f64> {
        let mut out = vec![0.0; self.r.len()];
        for &j in &self.lit {
            let j = j as usize;
            out[j] = self.var[j] / self.r[j].powi(2);
        }
        out
    }

    /// Each point's squared relative error ((Y_j − R_j)/R_j)², 0 off the lit set.
    pub fn point_errors(&self, estimate: &[Vec3]) -> Vec<f64> {
        let mut out = vec![0.0; self.r.len()];
        for &j in &self.lit {
            let j = j as usize;
            out[j] = (luminance(estimate[j]) / self.r[j] - 1.0).powi(2);
        }
        out
    }

    /// G = mean(R²)/mean(R)² over every point: how much a relative scale
    /// error ε of the whole image adds to the squared global metric (ε²·G).
    pub fn concentration(&self) -> f64 {
        let n = self.r.len().max(1) as f64;
        self.r.iter().map(|v| v * v).sum::<f64>() / n / self.mean_all.powi(2)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::photon::Sampler;

    fn reference(values: &[f64]) -> Reference {
        Reference {
            key: String::new(),
            sampler: Sampler::Uniform,
            radiance: values.iter().map(|&v| Vec3::splat(v)).collect(),
            variance: vec![0.0; values.len()],
            batches: 2,
            paths: 1,
            visible: 1,
            vc_estimate: 1.0,
            vc_se: 0.0,
            share_light0: 1.0,
            seconds: crate::curve::Seconds(0.0),
        }
    }

    #[test]
    fn a_spot_decides_the_global_metric_and_not_the_per_point_one() {
        // 99 points at 1, one at 100 (it holds 99% of ΣR²); 0.001 is dark.
        let mut r = vec![1.0; 99];
        r.push(100.0);
        r.push(0.001);
        let m = PointMetrics::new(&reference(&r));
        assert_eq!(m.lit.len(), 100);
        assert_eq!(m.bright(), 1);
        // The spot 10% off, the rest exact.
        let mut y: Vec<Vec3> = r.iter().map(|&v| Vec3::splat(v)).collect();
        y[99] = Vec3::splat(110.0);
        let e = m.errors(&y);
        assert!(e[GLOBAL] > 0.4, "{e:?}");
        assert!((e[PER_POINT] - 0.01).abs() < 1e-12, "{e:?}");
        assert!(e[BRIGHT_EXCLUDED] < 1e-12, "{e:?}");
        // A global scale error is removed by the fit and by nothing else.
        let y: Vec<Vec3> = r.iter().map(|&v| Vec3::splat(1.2 * v)).collect();
        let e = m.errors(&y);
        assert!(
            (e[PER_POINT] - 0.2).abs() < 1e-12 && e[SCALE_FITTED] < 1e-12,
            "{e:?}"
        );
    }
}
