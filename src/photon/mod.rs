//! Photon tracing in primary sample space, and the adaptive Markov chain
//! photon tracer of Hachisuka & Jensen 2011 (slides 66–71).
//!
//! - [`scene`]: the photon scenes (`open`, `slit`, `two-slits`, `closed`),
//!   built from [`crate::render::geometry`] quads and [`crate::render::Camera`].
//! - [`grid`]: measurement points (first camera hit per pixel) in a spatial
//!   hash grid; a photon within radius R contributes flux · ρ/π / (πR²).
//! - [`tracer`]: a photon path as a deterministic function of u ∈ [0,1)^D,
//!   coordinates created lazily.
//! - [`mcmc`]: the mutation Δ = ±ξ^(1/θ+1) with wrap-around, its adaptation,
//!   the replica-exchange loop, uniform photon tracing.
//! - here: the reference (uniform photon tracing with many paths, cached under
//!   the OS temp dir), error metrics and images.

pub mod grid;
pub mod mcmc;
pub mod scene;
pub mod study;
pub mod tracer;

pub use grid::{MeasurementGrid, MeasurementPoint, PixelHit};
pub use mcmc::{
    ChainConfig, Estimator, PrimaryMutation, TARGET_ACCEPTANCE, Theta, Uniform, VisibilityChain,
    error_curve, wrap01,
};
pub use scene::PhotonScene;
pub use study::{ChainPoint, Method, RunOutcome, Study};
pub use tracer::{Coords, Fresh, Lazy, MAX_BOUNCES, MAX_DIM, PathInfo, trace};

use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

use crate::error::{Error, Result};
use crate::render::geometry::Vec3;
use crate::render::{Film, Filter, luminance};

#[inline(always)]
pub fn lum(v: Vec3) -> f64 {
    luminance(v.to_array())
}

/// Mean luminance of the radiance at the measurement points.
pub fn mean_luminance(values: &[Vec3]) -> f64 {
    values.iter().map(|&v| lum(v)).sum::<f64>() / values.len().max(1) as f64
}

/// Relative RMSE of the luminance at the measurement points:
/// sqrt(mean_j (Y_j − Yref_j)²) / mean_j Yref_j.
pub fn relative_rmse(estimate: &[Vec3], reference: &[Vec3]) -> f64 {
    assert_eq!(estimate.len(), reference.len(), "point counts differ");
    let mse = estimate
        .iter()
        .zip(reference)
        .map(|(&a, &b)| (lum(a) - lum(b)).powi(2))
        .sum::<f64>()
        / reference.len().max(1) as f64;
    mse.sqrt() / mean_luminance(reference)
}

/// The reference: uniform photon tracing with many paths, in independent
/// batches so that its own noise is known.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Reference {
    pub key: String,
    /// Radiance per measurement point (RGB).
    pub radiance: Vec<[f64; 3]>,
    /// Variance of the luminance estimate per point (from the batches).
    pub variance: Vec<f64>,
    pub paths: u64,
    pub visible: u64,
    /// Visible paths from light 0 (the two-slits share).
    pub visible_light0: u64,
    pub seconds: f64,
}

impl Reference {
    pub fn values(&self) -> Vec<Vec3> {
        self.radiance.iter().map(|&a| Vec3::from_array(a)).collect()
    }
    /// Brute-force V_c = visible / paths.
    pub fn vc(&self) -> f64 {
        self.visible as f64 / self.paths as f64
    }
    /// 95% half-width of V_c (binomial, normal approximation).
    /// Share of the visible paths that start at light 0.
    pub fn share_light0(&self) -> f64 {
        self.visible_light0 as f64 / self.visible.max(1) as f64
    }
    pub fn vc_ci95(&self) -> f64 {
        let p = self.vc();
        1.96 * (p * (1.0 - p) / self.paths as f64).sqrt()
    }
    /// The relative RMSE the reference itself is expected to have: the floor
    /// under every measured error curve.
    pub fn noise_relative_rmse(&self) -> f64 {
        let var = self.variance.iter().sum::<f64>() / self.variance.len().max(1) as f64;
        var.sqrt() / mean_luminance(&self.values())
    }
}

/// Uniform photon tracing with `paths` paths in `batches` parallel batches
/// (seeded from `seed`, so thread-count independent), or the cached result
/// of the very same computation from `cache_dir`.
pub fn reference(
    scene: &PhotonScene,
    grid: &MeasurementGrid,
    paths: u64,
    batches: usize,
    seed: u64,
    cache_dir: Option<&Path>,
) -> Result<Reference> {
    let key = format!(
        "metro photon reference v2; scene {} {:016x}; {}x{}; R {:e}; bounces {}; paths {paths}; batches {batches}; seed {seed}",
        scene.name,
        scene.fingerprint(),
        grid.width,
        grid.height,
        grid.radius,
        MAX_BOUNCES
    );
    let file: Option<PathBuf> = cache_dir.map(|d| {
        let h = key.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| {
            (h ^ b as u64).wrapping_mul(0x100_0000_01b3)
        });
        d.join(format!("photon-ref-{}-{h:016x}.json", scene.name))
    });
    if let Some(f) = &file
        && let Ok(text) = std::fs::read_to_string(f)
        && let Ok(r) = serde_json::from_str::<Reference>(&text)
        && r.key == key
        && r.radiance.len() == grid.points.len()
    {
        return Ok(r);
    }
    let start = std::time::Instant::now();
    let batches = batches.max(2);
    let per = paths.div_ceil(batches as u64);
    let runs = crate::engine::run_parallel(batches, seed, |_, rng| {
        let mut u = Uniform::new(scene, grid, rng);
        u.run(per);
        (u.estimate(), u.visible, u.visible_light0)
    });
    let m = grid.points.len();
    let b = batches as f64;
    let mut radiance = vec![Vec3::ZERO; m];
    let (mut visible, mut visible_light0) = (0, 0);
    for (est, vis, vis0) in &runs {
        visible_light0 += vis0;
        for (r, &e) in radiance.iter_mut().zip(est) {
            *r += e * (1.0 / b);
        }
        visible += vis;
    }
    let variance = (0..m)
        .map(|j| {
            let mean = lum(radiance[j]);
            runs.iter()
                .map(|(e, _, _)| (lum(e[j]) - mean).powi(2))
                .sum::<f64>()
                / (b - 1.0)
                / b
        })
        .collect();
    let r = Reference {
        key,
        radiance: radiance.iter().map(|v| v.to_array()).collect(),
        variance,
        paths: per * batches as u64,
        visible,
        visible_light0,
        seconds: start.elapsed().as_secs_f64(),
    };
    if let Some(f) = &file {
        // A cache that cannot be written only costs time next run.
        let _ = std::fs::create_dir_all(f.parent().unwrap_or(Path::new(".")));
        let tmp = f.with_extension(format!("tmp-{}", std::process::id()));
        if let Ok(text) = serde_json::to_string(&r)
            && std::fs::write(&tmp, text).is_ok()
        {
            let _ = std::fs::rename(&tmp, f);
        }
    }
    Ok(r)
}

/// The default cache folder for references: `<OS temp dir>/metro-cache`.
pub fn default_cache_dir() -> PathBuf {
    std::env::temp_dir().join("metro-cache")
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
        film.set(px % grid.width, px / grid.width, v.to_array());
    }
    film
}

/// |Y − Yref| per measurement point as an image (lights and void: 0).
pub fn error_film(grid: &MeasurementGrid, values: &[Vec3], reference: &[Vec3]) -> Film {
    let mut film = Film::new(grid.width, grid.height, Filter::Box);
    for (px, hit) in grid.pixels.iter().enumerate() {
        if let PixelHit::Point(j) = *hit {
            let e = (lum(values[j]) - lum(reference[j])).abs();
            film.set(px % grid.width, px / grid.width, [e; 3]);
        }
    }
    film
}

/// Each pixel repeated `s × s` times, so small images stay crisp when shown large.
pub fn upscale(film: &Film, s: usize) -> Film {
    let s = s.max(1);
    let mut out = Film::new(film.width() * s, film.height() * s, film.filter());
    for k in 0..out.height() {
        for i in 0..out.width() {
            out.set(i, k, film.get(i / s, k / s));
        }
    }
    out
}

/// Save `film` upscaled by `s` as `dir/stem.png` (tone-mapped with
/// `exposure`); returns the file name.
pub fn save_image(film: &Film, dir: &Path, stem: &str, exposure: f64, s: usize) -> Result<String> {
    let name = format!("{stem}.png");
    upscale(film, s)
        .save_png(dir.join(&name), exposure)
        .map_err(|e| Error::failed(format!("writing {name}: {e}")))?;
    Ok(name)
}

/// Save an error image upscaled by `s` in false colour (`max` = top of the scale).
pub fn save_error_image(film: &Film, dir: &Path, stem: &str, max: f64, s: usize) -> Result<String> {
    let name = format!("{stem}.png");
    upscale(film, s)
        .save_png_false_colour(dir.join(&name), max)
        .map_err(|e| Error::failed(format!("writing {name}: {e}")))?;
    Ok(name)
}
