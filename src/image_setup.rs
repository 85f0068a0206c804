//! The image set-up shared by `motion-blur` and `exponential-mutation`
//! (slides 38–45): film, pixel filter, sample budgets, start-up, the
//! "new sample" probability, region mask, exposures and checkpoints. Each
//! experiment's parameters hold one as their `[setup]` table
//! (`--set setup.spp=32`) and build the [`ImageStudy`] from it.

use serde::{Deserialize, Serialize};

use crate::error::{Result, ensure};
use crate::experiment::{Ctx, Validate};
use crate::image_mlt::{ImageStudy, MltSettings, Regions, filter_from_radius, reference_image};
use crate::render::Scene;
use crate::stats::checkpoints;

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ImageSetup {
    /// Film width in pixels (the default scene is framed for 3:2).
    pub width: usize,
    /// Film height in pixels.
    pub height: usize,
    /// Pixel filter h_j: 0 = box, > 0 = tent of this radius in pixels.
    pub filter_radius: f64,
    /// Samples per pixel of the stratified reference image.
    pub reference_spp: usize,
    /// Samples per pixel of the equal-samples comparison (slide 42); the
    /// curves run to twice as many, so equal run time can be interpolated.
    pub spp: usize,
    /// Independent Metropolis chains (results do not depend on the threads).
    pub chains: usize,
    /// Stratified samples per pixel estimating b = ∫Y and proposing the
    /// start states (slide 37); part of Metropolis's sample budget.
    pub startup_spp: usize,
    /// Probability of the "completely new (u, v, t)" mutation.
    pub p_new: f64,
    /// Luminance above which a pixel of a render of the moving objects
    /// alone counts as reached by them (the "bright" region, see
    /// `Regions::moving`); the other lit pixels are the "dim" region.
    pub bright_threshold: f64,
    /// PNG exposure: radiance × exposure, clamped to [0, 1], sRGB.
    pub exposure: f64,
    /// Error maps: |Y − Y_ref| at which the colour map saturates.
    pub error_map_max: f64,
    /// Checkpoints per factor of ten of camera samples.
    pub per_decade: usize,
}

impl ImageSetup {
    /// The defaults of both experiments (full and quick size).
    pub fn defaults(quick: bool) -> ImageSetup {
        ImageSetup {
            width: if quick { 96 } else { 192 },
            height: if quick { 64 } else { 128 },
            filter_radius: 1.0,
            reference_spp: if quick { 1024 } else { 8192 },
            spp: if quick { 16 } else { 64 },
            chains: 32,
            startup_spp: if quick { 4 } else { 8 },
            p_new: 0.1,
            bright_threshold: 0.01,
            exposure: 1.0,
            error_map_max: 0.25,
            per_decade: 4,
        }
    }

    /// Pixels of the film.
    pub fn pixels(&self) -> u64 {
        (self.width * self.height) as u64
    }

    /// The scene, reference, regions and checkpoints, and the seconds the
    /// reference took (0 when it came from the cache).
    pub fn study(&self, ctx: &Ctx) -> Result<(ImageStudy, f64)> {
        let scene = Scene::default_motion_blur(self.width, self.height);
        let filter = filter_from_radius(self.filter_radius);
        // The reference seed does not depend on the experiment, so both
        // experiments share one cached image.
        let (reference, seconds) = reference_image(
            "motion-blur",
            &scene,
            self.reference_spp,
            filter,
            crate::rng::derive_seed(ctx.seed, 0x7e7e),
        )?;
        let regions = Regions::moving(
            &scene,
            &reference,
            16,
            self.bright_threshold,
            crate::rng::derive_seed(ctx.seed, 0x7e7f),
        );
        let px = self.pixels();
        let equal = self.spp as u64 * px;
        let mut marks = checkpoints(
            px * (self.startup_spp as u64 + 1),
            2 * equal,
            self.per_decade,
        );
        marks.push(equal);
        marks.sort_unstable();
        marks.dedup();
        Ok((
            ImageStudy {
                scene,
                reference,
                regions,
                settings: MltSettings {
                    chains: self.chains,
                    startup_spp: self.startup_spp,
                    filter,
                },
                marks,
                equal,
            },
            seconds,
        ))
    }
}

/// Messages name the keys as a user sets them: `setup.KEY`.
impl Validate for ImageSetup {
    fn validate(&self) -> Result<()> {
        ensure((8..=4096).contains(&self.width), || {
            format!("setup.width must be in 8..=4096, got {}", self.width)
        })?;
        ensure((8..=4096).contains(&self.height), || {
            format!("setup.height must be in 8..=4096, got {}", self.height)
        })?;
        ensure(
            self.filter_radius >= 0.0 && self.filter_radius <= 8.0,
            || {
                format!(
                    "setup.filter_radius must be 0 (box) or a tent radius in (0, 8], got {}",
                    self.filter_radius
                )
            },
        )?;
        ensure(self.spp >= 2 && self.spp <= 65_536, || {
            format!("setup.spp must be in 2..=65536, got {}", self.spp)
        })?;
        ensure(self.reference_spp >= 4 * self.spp, || {
            format!(
                "setup.reference_spp must be >= 4·spp = {}, got {}",
                4 * self.spp,
                self.reference_spp
            )
        })?;
        ensure((1..=4096).contains(&self.chains), || {
            format!("setup.chains must be in 1..=4096, got {}", self.chains)
        })?;
        ensure(self.startup_spp >= 1 && self.startup_spp < self.spp, || {
            format!(
                "setup.startup_spp must be in 1..spp = {}, got {}",
                self.spp, self.startup_spp
            )
        })?;
        ensure((0.0..=1.0).contains(&self.p_new), || {
            format!(
                "setup.p_new must be a probability in [0, 1], got {}",
                self.p_new
            )
        })?;
        for (k, v) in [
            ("bright_threshold", self.bright_threshold),
            ("exposure", self.exposure),
            ("error_map_max", self.error_map_max),
        ] {
            ensure(v > 0.0 && v.is_finite(), || {
                format!("setup.{k} must be > 0 and finite, got {v}")
            })?;
        }
        ensure((1..=20).contains(&self.per_decade), || {
            format!(
                "setup.per_decade must be in 1..=20, got {}",
                self.per_decade
            )
        })
    }
}
