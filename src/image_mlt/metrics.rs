//! Errors of an image against a reference: RMSE and relative MSE of the
//! luminance, for the whole image and for its bright and dim parts.

use serde::{Deserialize, Serialize};

use crate::render::{Film, Scene, render_stratified};

use super::follow::MotionField;

/// The two regions of a comparison: "bright" pixels — the motion-blur
/// streaks of the bright moving objects ([`Regions::moving`]) — and "dim"
/// ones: every other pixel with `Y_ref > 0` (the lit background). Black
/// pixels are in neither.
#[derive(Clone, Debug)]
pub struct Regions {
    pub threshold: f64,
    pub bright: Vec<bool>,
    pub dim: Vec<bool>,
}

impl Regions {
    /// Bright = pixels the moving objects reach: `Y > threshold` in a
    /// stratified render, `spp` samples per pixel, of the scene without its
    /// static objects and light (the moving objects are emissive), and every
    /// pixel a moving sphere's image sweeps over during the shutter
    /// ([`MotionField`]: a render misses the pixels a ball touches for a
    /// sliver of the shutter, and one sample there is a large error in the
    /// "dim" region); grown by the filter's reach plus one pixel so the
    /// streaks' soft fringes count as bright too. Dim = the rest of the lit
    /// image.
    pub fn moving(
        scene: &Scene,
        reference: &Film,
        spp: usize,
        threshold: f64,
        seed: u64,
    ) -> Regions {
        let mut movers = scene.clone();
        movers.objects.clear();
        movers.light = crate::render::Light::None;
        let film = render_stratified(&movers, spp, reference.filter(), seed);
        let (w, h) = (scene.width() as isize, scene.height() as isize);
        let mut hit: Vec<bool> = film
            .luminance_image()
            .iter()
            .map(|&y| y > threshold)
            .collect();
        // Pixel (i, k) is within half a diagonal of its centre.
        let field = MotionField::of(scene);
        for k in 0..h {
            for i in 0..w {
                let (u, v) = (i as f64 + 0.5, k as f64 + 0.5);
                if field
                    .movers
                    .iter()
                    .any(|m| m.sweeps_near(u, v, std::f64::consts::FRAC_1_SQRT_2))
                {
                    hit[(k * w + i) as usize] = true;
                }
            }
        }
        let grow = reference.filter().reach() as isize + 1;
        let mut bright = vec![false; (w * h) as usize];
        for k in 0..h {
            for i in 0..w {
                if !hit[(k * w + i) as usize] {
                    continue;
                }
                for kk in (k - grow).max(0)..=(k + grow).min(h - 1) {
                    for ii in (i - grow).max(0)..=(i + grow).min(w - 1) {
                        bright[(kk * w + ii) as usize] = true;
                    }
                }
            }
        }
        let y = reference.luminance_image();
        let dim = y
            .iter()
            .zip(&bright)
            .map(|(&y, &b)| y > 0.0 && !b)
            .collect();
        Regions {
            threshold,
            bright,
            dim,
        }
    }
    pub fn bright_pixels(&self) -> usize {
        self.bright.iter().filter(|&&b| b).count()
    }
    pub fn dim_pixels(&self) -> usize {
        self.dim.iter().filter(|&&b| b).count()
    }
    /// Errors of `film` against `reference`.
    pub fn metrics(&self, film: &Film, reference: &Film) -> Metrics {
        Metrics {
            rmse: film.rmse(reference),
            rel_mse: film.relative_mse(reference),
            rmse_bright: film.rmse_masked(reference, &self.bright),
            rel_mse_bright: film.relative_mse_masked(reference, &self.bright),
            rmse_dim: film.rmse_masked(reference, &self.dim),
            rel_mse_dim: film.relative_mse_masked(reference, &self.dim),
        }
    }
}

/// Luminance errors of an image against the reference, whole and by region.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Metrics {
    pub rmse: f64,
    pub rel_mse: f64,
    pub rmse_bright: f64,
    pub rel_mse_bright: f64,
    pub rmse_dim: f64,
    pub rel_mse_dim: f64,
}
