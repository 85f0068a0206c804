//! Photon tracing in primary sample space, and the adaptive Markov chain
//! photon tracer of Hachisuka & Jensen 2011 (slides 66–71).
//!
//! The scenes are [`crate::render::QuadScene`]'s photon scenes
//! ([`crate::render::quad_scene::chambers`]: `open`, `slit`, `spot`,
//! `two-slits`, `closed`).
//!
//! - [`grid`]: measurement points (first camera hit per pixel) in a spatial
//!   hash grid; a photon within radius R contributes flux · ρ/π / (πR²).
//! - [`tracer`]: a photon path as a deterministic function of u ∈ [0,1)^D,
//!   coordinates created lazily.
//! - [`mcmc`]: the mutation Δ = ±ξ^(1/θ+1) with wrap-around, its adaptation,
//!   the replica-exchange loop, uniform photon tracing.
//! - [`portal`]: photons aimed through the openings (for references where
//!   V_c is small).
//! - [`batches`]: per-point batch means and the effective sample size.
//! - [`metric`]: the error metrics (per point, bright-excluded, scale-fitted, global).
//! - [`study`]: one run of one method at checkpoints.
//! - here: the reference (uniform or aimed photon tracing with many paths,
//!   in [`crate::cache`]), error metrics and images.

pub mod batches;
pub mod grid;
pub mod mcmc;
pub mod metric;
pub mod portal;
pub mod study;
pub mod tracer;

pub use batches::{PointBatches, PointEss};
pub use grid::{MeasurementGrid, MeasurementPoint, PixelHit, Region, pixel_footprint};
pub use mcmc::{
    ChainConfig, Estimator, PathMutation, PrimaryMutation, TARGET_ACCEPTANCE, Theta, Uniform,
    VisibilityChain, error_curve, wrap01,
};
pub use metric::PointMetrics;
pub use portal::Aimed;
pub use study::{ChainPoint, Method, RunCounts, RunOutcome, Study};
pub use tracer::{MAX_BOUNCES, MAX_DIM, PathInfo, propagate, trace};

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::render::geometry::Vec3;
use crate::render::{Film, Filter, QuadScene, luminance};
use crate::stats::interval::{self, Estimate};

/// Mean luminance of the radiance at the measurement points.
pub fn mean_luminance(values: &[Vec3]) -> f64 {
    values.iter().map(|&v| luminance(v)).sum::<f64>() / values.len().max(1) as f64
}

/// Mean luminance of each region's points.
pub fn region_means(values: &[Vec3], regions: &[Region]) -> Vec<f64> {
    regions
        .iter()
        .map(|r| {
            r.points
                .iter()
                .map(|&j| luminance(values[j as usize]))
                .sum::<f64>()
                / r.points.len().max(1) as f64
        })
        .collect()
}

/// How a reference was traced.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Sampler {
    /// Uniform photon tracing.
    Uniform,
    /// Photons aimed through the openings ([`portal`]).
    Aimed,
}

/// The reference: photon tracing with many paths, in independent batches so
/// that its own noise is known.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Reference {
    pub key: String,
    pub sampler: Sampler,
    /// Radiance per measurement point (RGB).
    pub radiance: Vec<Vec3>,
    /// Variance of the luminance estimate per point (from the batches).
    pub variance: Vec<f64>,
    pub batches: usize,
    pub paths: u64,
    /// Traced paths that were visible.
    pub visible: u64,
    /// V_c and its standard error: visible / paths (uniform), E[w·V] (aimed).
    pub vc_estimate: f64,
    pub vc_se: f64,
    /// Share of V_c from light 0 (the two-slits share).
    pub share_light0: f64,
    pub seconds: crate::curve::Seconds,
}

impl Reference {
    pub fn values(&self) -> Vec<Vec3> {
        self.radiance.clone()
    }
    /// V_c from the reference's own paths.
    pub fn vc(&self) -> f64 {
        self.vc_estimate
    }
    /// V_c with its 95% interval: Clopper–Pearson for uniform tracing's
    /// count, normal for the aimed paths' weighted mean (millions of paths).
    pub fn vc_interval(&self) -> Estimate {
        match self.sampler {
            Sampler::Uniform => interval::proportion(self.visible, self.paths),
            Sampler::Aimed => interval::normal(self.vc_estimate, self.vc_se, self.paths as usize),
        }
    }
}

/// A reference's own RMS error `r` estimated from `batches` batches, with a
/// 95% interval that assumes no more independent pieces of information than
/// batches (B − 1 degrees of freedom, chi-square): wider than the truth,
/// never narrower.
pub fn batch_noise_interval(r: f64, batches: usize) -> Estimate {
    use statrs::distribution::{ChiSquared, ContinuousCDF};
    let dof = (batches.max(2) - 1) as f64;
    let q = |p: f64| ChiSquared::new(dof).map_or(f64::NAN, |c| c.inverse_cdf(p));
    Estimate::new(
        r,
        [r * (dof / q(0.975)).sqrt(), r * (dof / q(0.025)).sqrt()],
        batches,
        interval::LEVEL,
        interval::Interval::ChiSquare,
    )
}

/// Uniform photon tracing with `paths` paths in `batches` parallel batches
/// (seeded from `seed`, so thread-count independent); with `cached`, the
/// result of the very same computation from [`crate::cache`] when there is one.
pub fn reference(
    scene: &QuadScene,
    grid: &MeasurementGrid,
    paths: u64,
    batches: usize,
    seed: u64,
    cached: bool,
) -> Result<Reference> {
    reference_by(Sampler::Uniform, scene, grid, paths, batches, seed, cached)
}

/// [`reference`] traced by `sampler`; [`Sampler::Aimed`] needs a scene with
/// openings.
pub fn reference_by(
    sampler: Sampler,
    scene: &QuadScene,
    grid: &MeasurementGrid,
    paths: u64,
    batches: usize,
    seed: u64,
    cached: bool,
) -> Result<Reference> {
    if sampler == Sampler::Aimed && scene.openings.is_empty() {
        return Err(Error::bad(format!(
            "scene `{}` has no opening to aim photons through",
            scene.name
        )));
    }
    let key = format!(
        "metro photon reference v3; {sampler:?}; scene {} {:016x}; {}x{}; R {:e}; bounces {}; paths {paths}; batches {batches}; seed {seed}",
        scene.name,
        scene.fingerprint(),
        grid.width,
        grid.height,
        grid.radius,
        MAX_BOUNCES
    );
    let compute = || -> Result<Reference> {
        Ok(compute_reference(
            sampler,
            scene,
            grid,
            paths,
            batches,
            seed,
            key.clone(),
        ))
    };
    if cached {
        crate::cache::get_or_compute("photon-reference", &key, compute)
    } else {
        compute()
    }
}

/// One batch of a reference: its estimate, visible paths, Σ of the V_c
/// samples and their squares, and the part from light 0.
struct Batch {
    estimate: Vec<Vec3>,
    visible: u64,
    vc_sum: f64,
    vc_sum_sq: f64,
    vc_sum_light0: f64,
}

/// Photon tracing in `batches` parallel batches.
fn compute_reference(
    sampler: Sampler,
    scene: &QuadScene,
    grid: &MeasurementGrid,
    paths: u64,
    batches: usize,
    seed: u64,
    key: String,
) -> Reference {
    let start = std::time::Instant::now();
    let batches = batches.max(2);
    let per = paths.div_ceil(batches as u64);
    let runs = crate::engine::run_parallel(batches, seed, |_, rng| match sampler {
        Sampler::Uniform => {
            let mut u = Uniform::new(scene, grid, rng);
            u.run(per);
            let (v, v0) = (u.visible as f64, u.visible_light0 as f64);
            Batch {
                estimate: u.estimate(),
                visible: u.visible,
                vc_sum: v,
                vc_sum_sq: v,
                vc_sum_light0: v0,
            }
        }
        Sampler::Aimed => {
            let mut a = Aimed::new(scene, grid, rng).expect("openings checked");
            a.run(per);
            Batch {
                estimate: a.estimate(),
                visible: a.visible,
                vc_sum: a.vc_sum,
                vc_sum_sq: a.vc_sum_sq,
                vc_sum_light0: a.vc_sum_light0,
            }
        }
    });
    let m = grid.points.len();
    let b = batches as f64;
    let mut radiance = vec![Vec3::ZERO; m];
    let (mut visible, mut s1, mut s2, mut s0) = (0, 0.0, 0.0, 0.0);
    for run in &runs {
        for (r, &e) in radiance.iter_mut().zip(&run.estimate) {
            *r += e * (1.0 / b);
        }
        visible += run.visible;
        s1 += run.vc_sum;
        s2 += run.vc_sum_sq;
        s0 += run.vc_sum_light0;
    }
    let variance = (0..m)
        .map(|j| {
            let mean = luminance(radiance[j]);
            runs.iter()
                .map(|r| (luminance(r.estimate[j]) - mean).powi(2))
                .sum::<f64>()
                / (b - 1.0)
                / b
        })
        .collect();
    let n = (per * batches as u64) as f64;
    let vc = s1 / n;
    Reference {
        key,
        sampler,
        radiance,
        variance,
        batches,
        paths: n as u64,
        visible,
        vc_estimate: vc,
        vc_se: ((s2 / n - vc * vc).max(0.0) / n).sqrt(),
        share_light0: if s1 > 0.0 { s0 / s1 } else { 0.0 },
        seconds: crate::curve::since(start),
    }
}

/// An image of the radiance at the measurement points: each pixel shows its
/// point's estimate; a light's face shows its radiance; void is black.
pub fn to_film(grid: &MeasurementGrid, values: &[Vec3]) -> Film {
    let mut film = Film::new(grid.width, grid.height, Filter::Box);
    for (px, hit) in grid.pixels.iter().enumerate() {
        let v = match *hit {
            PixelHit::Point(j) => values[j],
            PixelHit::Emitter(le) => le,
            PixelHit::Void => Vec3::ZERO,
        };
        film.set(px % grid.width, px / grid.width, v);
    }
    film
}

/// One number per measurement point as a grey image (lights and void: 0).
pub fn point_map(grid: &MeasurementGrid, values: &[f64]) -> Film {
    let mut film = Film::new(grid.width, grid.height, Filter::Box);
    for (px, hit) in grid.pixels.iter().enumerate() {
        if let PixelHit::Point(j) = *hit {
            film.set(px % grid.width, px / grid.width, Vec3::splat(values[j]));
        }
    }
    film
}
