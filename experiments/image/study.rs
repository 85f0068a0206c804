//! One scene at one film size, its reference and regions, and the
//! replicated runs of each method measured against them at the same
//! checkpoints of total camera samples.

use serde::{Deserialize, Serialize};

use metro::artefact::Image;
use metro::curve::{ErrorPoint, Runs, Seconds, checkpoints, less_reference, since};
use metro::engine::{Acceptance, Mutation};
use metro::error::{Error, Result};
use metro::image_mlt::{
    Metrics, MltSettings, Regions, Uvt, filter_from_radius, render_metropolis, stratified_curve,
};
use metro::render::{Film, Scene, Vec3, luminance};
use metro::rng::derive_seed;

use super::setup::ImageSetup;

/// Where an error is measured.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Region {
    /// Every pixel.
    Whole,
    /// The streaks of the moving objects.
    Bright,
    /// The rest of the lit image.
    Dim,
}

impl Region {
    pub fn rmse(self, m: &Metrics) -> f64 {
        match self {
            Region::Whole => m.rmse,
            Region::Bright => m.rmse_bright,
            Region::Dim => m.rmse_dim,
        }
    }
    pub fn name(self) -> &'static str {
        match self {
            Region::Whole => "whole image",
            Region::Bright => "bright streaks",
            Region::Dim => "dim background",
        }
    }
}

/// One render at one checkpoint.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Point {
    /// Total camera samples (Metropolis: start-up included).
    pub samples: u64,
    /// Wall-clock sampling time so far.
    pub seconds: Seconds,
    pub metrics: Metrics,
}

/// One replicate of a method: its errors at every checkpoint.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    pub points: Vec<Point>,
    /// Metropolis only: proposals and acceptances per kind, and b̂.
    pub acceptance: Option<Acceptance>,
    pub b_hat: Option<f64>,
    /// The image at the last checkpoint, kept for the report (first replicate).
    pub image: Option<Image>,
}

/// A method's replicates.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MethodRuns {
    pub key: String,
    pub label: String,
    pub kinds: Vec<String>,
    pub runs: Vec<RunRecord>,
}

impl MethodRuns {
    /// Each run's error curve in `region` (error = RMSE, so MSE = error²).
    pub fn curve(&self, region: Region) -> Runs {
        Runs::new(
            self.runs
                .iter()
                .map(|r| {
                    r.points
                        .iter()
                        .map(|p| ErrorPoint {
                            steps: p.samples,
                            seconds: p.seconds,
                            error: region.rmse(&p.metrics),
                        })
                        .collect()
                })
                .collect(),
        )
    }
    /// Each run's metrics at its last checkpoint (the equal-samples one).
    pub fn finals(&self) -> Vec<Metrics> {
        self.runs
            .iter()
            .map(|r| r.points.last().expect("a checkpoint").metrics)
            .collect()
    }
    /// Each run's MSE in `region` at the last checkpoint.
    pub fn mse(&self, region: Region) -> Vec<f64> {
        self.finals()
            .iter()
            .map(|m| region.rmse(m).powi(2))
            .collect()
    }
    /// Each run's RMSE in `region` at the last checkpoint.
    pub fn rmse(&self, region: Region) -> Vec<f64> {
        self.finals().iter().map(|m| region.rmse(m)).collect()
    }
    /// Each run's acceptance of kind `k` (empty for the stratified baseline).
    pub fn acceptance(&self, k: usize) -> Vec<f64> {
        self.runs
            .iter()
            .filter_map(|r| r.acceptance.map(|a| a.rate_of(k)))
            .collect()
    }
    /// Median run time to the last checkpoint.
    pub fn seconds(&self) -> f64 {
        let t: Vec<f64> = self
            .runs
            .iter()
            .map(|r| r.points.last().expect("a checkpoint").seconds.0)
            .collect();
        metro::stats::median(&t)
    }
    /// The first replicate's kept image.
    pub fn image(&self) -> Option<&Image> {
        self.runs.first().and_then(|r| r.image.as_ref())
    }
}

/// The reference and what it costs, and its own noise.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ReferenceInfo {
    pub width: usize,
    pub height: usize,
    pub spp: usize,
    /// Render time of the two halves (≈ 0 when they came from the cache).
    pub seconds: Seconds,
    /// The reference's own MSE by region, `mean (Y_A − Y_B)²/4` over the
    /// region's pixels for its halves A and B: what it adds to every
    /// measured MSE, and what [`ImageStudy::metrics`] takes out again.
    pub mse_whole: f64,
    pub mse_bright: f64,
    pub mse_dim: f64,
    pub bright_pixels: usize,
    pub dim_pixels: usize,
}

impl ReferenceInfo {
    pub fn mse(&self, region: Region) -> f64 {
        match region {
            Region::Whole => self.mse_whole,
            Region::Bright => self.mse_bright,
            Region::Dim => self.mse_dim,
        }
    }
}

/// A scene at one film size, its reference, regions and checkpoints.
pub struct ImageStudy {
    pub setup: ImageSetup,
    pub scene: Scene,
    pub reference: Film,
    pub info: ReferenceInfo,
    pub regions: Regions,
    pub settings: MltSettings,
    /// Metropolis checkpoints (total camera samples, ending at `equal`).
    pub marks: Vec<u64>,
    /// Stratified samples per pixel of the baseline's curve (ending at spp).
    pub spps: Vec<usize>,
    /// The "same total number of samples" checkpoint.
    pub equal: u64,
}

impl ImageStudy {
    /// The default scene at `width × height`, the rest from `setup`. The
    /// reference and regions depend on `seed` alone (not on the
    /// experiment), so both image experiments share the cached reference.
    pub fn new(setup: &ImageSetup, width: usize, height: usize, seed: u64) -> Result<ImageStudy> {
        let scene = Scene::default_motion_blur(width, height);
        let filter = filter_from_radius(setup.filter_radius);
        let clock = std::time::Instant::now();
        let half = setup.reference_spp / 2;
        let a = metro::render::reference(&scene, half, filter, derive_seed(seed, 0x7e7e))?;
        let b = metro::render::reference(&scene, half, filter, derive_seed(seed, 0x7e80))?;
        let seconds = since(clock);
        let mut reference = a.clone();
        reference.add_film(&b);
        reference.scale(0.5);
        let regions = Regions::moving(
            &scene,
            &reference,
            16,
            setup.bright_threshold,
            derive_seed(seed, 0x7e7f),
        );
        if regions.bright_pixels() == 0 || regions.dim_pixels() == 0 {
            return Err(Error::bad(format!(
                "setup.bright_threshold = {} leaves the bright or the dim region empty at {width}×{height}",
                setup.bright_threshold
            )));
        }
        let noise: Vec<f64> = a
            .luminance_image()
            .iter()
            .zip(b.luminance_image())
            .map(|(ya, yb)| 0.25 * (ya - yb).powi(2))
            .collect();
        let mean_over = |mask: Option<&[bool]>| {
            let (mut s, mut n) = (0.0, 0usize);
            for (i, e) in noise.iter().enumerate() {
                if mask.is_none_or(|m| m[i]) {
                    s += e;
                    n += 1;
                }
            }
            s / n.max(1) as f64
        };
        let info = ReferenceInfo {
            width,
            height,
            spp: setup.reference_spp,
            seconds,
            mse_whole: mean_over(None),
            mse_bright: mean_over(Some(&regions.bright)),
            mse_dim: mean_over(Some(&regions.dim)),
            bright_pixels: regions.bright_pixels(),
            dim_pixels: regions.dim_pixels(),
        };
        let px = (width * height) as u64;
        let equal = setup.spp as u64 * px;
        let mut marks = checkpoints(px * (setup.startup_spp as u64 + 1), equal, setup.per_decade);
        marks.dedup();
        let mut spps: Vec<usize> = (0..4).map(|k| setup.spp >> k).filter(|&s| s >= 1).collect();
        spps.reverse();
        spps.dedup();
        Ok(ImageStudy {
            setup: setup.clone(),
            scene,
            reference,
            info,
            regions,
            settings: MltSettings {
                chains: setup.chains,
                startup_spp: setup.startup_spp,
                filter,
            },
            marks,
            spps,
            equal,
        })
    }

    /// The film's errors against the reference, with the reference's own
    /// MSE by region taken out of each squared error
    /// ([`metro::curve::less_reference`]): otherwise the same constant
    /// would sit in every replicate of every method, outside every interval,
    /// and pull every MSE ratio towards 1.
    pub fn metrics(&self, film: &Film) -> Metrics {
        let raw = self.regions.metrics(film, &self.reference);
        let less = |rmse: f64, rel: f64, own: f64| {
            let e = less_reference(rmse, own);
            let scale = if rmse > 0.0 { (e / rmse).powi(2) } else { 1.0 };
            (e, rel * scale)
        };
        let (rmse, rel_mse) = less(raw.rmse, raw.rel_mse, self.info.mse_whole);
        let (rmse_bright, rel_mse_bright) =
            less(raw.rmse_bright, raw.rel_mse_bright, self.info.mse_bright);
        let (rmse_dim, rel_mse_dim) = less(raw.rmse_dim, raw.rel_mse_dim, self.info.mse_dim);
        Metrics {
            rmse,
            rel_mse,
            rmse_bright,
            rel_mse_bright,
            rmse_dim,
            rel_mse_dim,
        }
    }

    /// One Metropolis render with `mutation`, measured at `marks` (ending at
    /// `equal`); keeps its final image as `image` when named.
    pub fn metropolis<M>(
        &self,
        mutation: &M,
        marks: &[u64],
        seed: u64,
        image: Option<&str>,
    ) -> Result<RunRecord>
    where
        M: Mutation<Uvt> + Clone + Send + Sync,
    {
        let run = render_metropolis(&self.scene, mutation, &self.settings, marks, seed, |f| {
            self.metrics(f)
        })?;
        Ok(RunRecord {
            points: run
                .points
                .iter()
                .map(|(p, m)| Point {
                    samples: p.steps,
                    seconds: p.seconds,
                    metrics: *m,
                })
                .collect(),
            acceptance: Some(run.acceptance),
            b_hat: Some(run.b),
            image: image.map(|n| Image::from_film(n, &run.film)),
        })
    }

    /// One stratified replicate at `spps` (independent renders).
    pub fn stratified(&self, spps: &[usize], seed: u64, image: Option<&str>) -> RunRecord {
        let (film, points) = stratified_curve(&self.scene, spps, self.settings.filter, seed, |f| {
            self.metrics(f)
        });
        RunRecord {
            points: points
                .iter()
                .map(|(p, m)| Point {
                    samples: p.steps,
                    seconds: p.seconds,
                    metrics: *m,
                })
                .collect(),
            acceptance: None,
            b_hat: None,
            image: image.map(|n| Image::from_film(n, &film)),
        }
    }
}

/// The method measured under `key`; every key a report asks for was
/// measured, so a missing one is a bug, not bad input.
pub fn by_key<'a>(methods: &'a [MethodRuns], key: &str) -> &'a MethodRuns {
    methods
        .iter()
        .find(|m| m.key == key)
        .expect("method measured")
}

/// Mean luminance of an image.
pub fn mean_luminance(img: &Image) -> f64 {
    img.rgb
        .iter()
        .map(|p| luminance(Vec3::new(p[0] as f64, p[1] as f64, p[2] as f64)))
        .sum::<f64>()
        / img.rgb.len().max(1) as f64
}
