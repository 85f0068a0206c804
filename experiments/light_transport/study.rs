//! Replicated progressive renders of one setting by several methods, each
//! run measured at every checkpoint of its budget; the errors from their
//! spread ([`metro::light::Spread`]), normalised by the pooled image.
//!
//! Replicates are interleaved: replicate r of every method runs before
//! replicate r + 1 of any, so a stretch of load on a shared machine falls
//! on all methods alike rather than on one method's curve.

use serde::{Deserialize, Serialize};

use metro::curve::Seconds;
use metro::error::{Error, Result};
use metro::light::bdpt::primary::Bidirectional;
use metro::light::{
    Bdpt, Lighting, PssmltParams, Spread, bdpt_curve, pt_curve, render_pssmlt, render_pssmlt_in,
};
use metro::render::Film;
use metro::rng::derive_seed;

use super::metrics::{Metric, Pooled, Regions, Tiles, weighted_sq};
use super::setting::{Budget, FILTER, Method, Setting};

/// How PSSMLT's fixed costs scale with the film: its bootstrap paths and
/// its chains, both in proportion to the pixel count.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scaling {
    pub bootstrap_per_pixel: f64,
    pub pixels_per_chain: f64,
}

impl Scaling {
    pub fn bootstrap(&self, pixels: usize) -> usize {
        ((self.bootstrap_per_pixel * pixels as f64).round() as usize).max(1)
    }
    pub fn chains(&self, pixels: usize) -> usize {
        ((pixels as f64 / self.pixels_per_chain).round() as usize).max(2)
    }
}

/// What a setting's runs say about the setting itself.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Facts {
    pub setting: Setting,
    /// Unbiased runs pooled into the normalising image.
    pub pooled_runs: usize,
    pub room_pixels: usize,
    pub mean_y: f64,
    pub room_mean_y: f64,
    /// ε of the per-pixel metric.
    pub eps: f64,
    /// The camera room's share of ΣY.
    pub room_share: f64,
    /// Share of ΣY² in the brightest 1% of pixels.
    pub brightest_share: f64,
    pub tiles: usize,
    pub lit_tiles: usize,
    /// PSSMLT's bootstrap paths and chains on this film.
    pub bootstrap: usize,
    pub chains: usize,
}

/// One method's replicates on one setting.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Study {
    pub setting: Setting,
    pub method: Method,
    /// Path tracing's samples per pixel at each checkpoint (PSSMLT: of the
    /// path-tracing run it is paired with).
    pub spp: Vec<usize>,
    /// Work per pixel at each checkpoint: samples or mutations (bootstrap
    /// not counted).
    pub per_pixel: Vec<f64>,
    /// Unbiased methods: the spread of the runs in each metric.
    pub room: Option<Spread>,
    pub pixel: Option<Spread>,
    /// Per run: the fraction of lit tiles missed at the last checkpoint,
    /// against path tracing's runs pooled.
    pub missed: Vec<f64>,
    /// Per run: relative MSE of the camera room at the last checkpoint
    /// against the pooled image (its own noise included; for the biased
    /// method, which has no spread to measure).
    pub room_vs_pooled: Vec<f64>,
    /// PSSMLT, per run: b̂ per pixel (the estimated mean luminance).
    pub b: Vec<f64>,
    /// PSSMLT, per run: acceptance of large and of small steps.
    pub accept_large: Vec<Option<f64>>,
    pub accept_small: Vec<Option<f64>>,
}

impl Study {
    pub fn spread(&self, metric: Metric) -> Option<&Spread> {
        match metric {
            Metric::Room => self.room.as_ref(),
            Metric::Pixel => self.pixel.as_ref(),
        }
    }
}

/// An image shown in the report and what it was measured against.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Shown {
    pub setting: Setting,
    pub method: Method,
    /// Sampling time of the shown run.
    pub seconds: Seconds,
    /// Runs of both methods pooled into the reference the map is drawn
    /// against (every replicate but the shown one of each).
    pub reference_runs: usize,
    /// Room relative MSE and per-pixel metric of the shown run against that
    /// reference (the reference's own error included).
    pub room: f64,
    pub pixel: f64,
}

/// Everything [`run`] needs besides the setting and its methods.
pub struct Plan<'a> {
    pub base: PssmltParams,
    pub scaling: Scaling,
    pub pixel_floor: f64,
    pub regions: Regions,
    /// Seed of a (setting, method) study; replicate `r` uses
    /// `derive_seed(seed, r)`.
    pub seed: &'a dyn Fn(&str) -> u64,
    pub tick: &'a dyn Fn(),
}

/// What [`run`] returns; `first` and `reference` only when images were kept.
pub struct Outcome {
    pub facts: Facts,
    pub studies: Vec<Study>,
    pub shown: Vec<Shown>,
    /// The last image of replicate 0 of every method.
    pub first: Vec<(Method, Film)>,
    /// The pooled mean of every other unbiased run.
    pub reference: Option<Film>,
}

/// One run: its luminance at each checkpoint, its times and steps, and its
/// last image.
struct RunOut {
    y: Vec<Vec<f64>>,
    seconds: Vec<Seconds>,
    steps: Vec<u64>,
    film: Film,
}

/// `replicates` runs of every method on `setting` to the checkpoints of
/// `budget`, interleaved; `images` keeps replicate 0's images and the
/// reference they are drawn against.
pub fn run(
    setting: Setting,
    budget: &Budget,
    methods: &[Method],
    replicates: usize,
    images: bool,
    plan: &Plan,
) -> Result<Outcome> {
    let scene = setting.scene()?;
    let px = setting.pixels();
    let (bootstrap, chains) = (plan.scaling.bootstrap(px), plan.scaling.chains(px));
    let samples: Vec<u64> = budget
        .mutations_per_pixel()
        .iter()
        .map(|m| bootstrap as u64 + (m * px as f64).round() as u64)
        .collect();
    let mut runs: Vec<Vec<RunOut>> = methods.iter().map(|_| Vec::new()).collect();
    let mut studies: Vec<Study> = methods
        .iter()
        .map(|&method| Study {
            setting,
            method,
            spp: budget.spp.clone(),
            per_pixel: match method.independent() {
                true => budget.spp.iter().map(|&s| s as f64).collect(),
                false => samples
                    .iter()
                    .map(|&s| (s - bootstrap as u64) as f64 / px as f64)
                    .collect(),
            },
            room: None,
            pixel: None,
            missed: Vec::new(),
            room_vs_pooled: Vec::new(),
            b: Vec::new(),
            accept_large: Vec::new(),
            accept_small: Vec::new(),
        })
        .collect();
    let luminance = |f: &Film| f.luminance_image();
    for r in 0..replicates as u64 {
        for (m, study) in studies.iter_mut().enumerate() {
            let seed = derive_seed(
                (plan.seed)(&format!("{} {}", setting.label(), study.method.label())),
                r,
            );
            let (points, film) = match study.method {
                Method::Pt => {
                    let run = pt_curve(
                        &scene,
                        Lighting::NextEvent,
                        &budget.spp,
                        FILTER,
                        seed,
                        luminance,
                    );
                    (run.points, run.film)
                }
                Method::Bdpt => {
                    let run = bdpt_curve(
                        &scene,
                        Bdpt::default(),
                        &budget.spp,
                        FILTER,
                        seed,
                        luminance,
                    );
                    (run.points, run.film)
                }
                Method::Pssmlt | Method::PssmltNoLarge | Method::PssmltBdpt => {
                    let params = PssmltParams {
                        bootstrap,
                        chains,
                        p_large: if study.method == Method::PssmltNoLarge {
                            0.0
                        } else {
                            plan.base.p_large
                        },
                        ..plan.base
                    };
                    let run = if study.method == Method::PssmltBdpt {
                        let space = Bidirectional {
                            scene: &scene,
                            bdpt: Bdpt::default(),
                        };
                        render_pssmlt_in(&space, &params, &samples, seed, luminance)?
                    } else {
                        render_pssmlt(&scene, &params, &samples, seed, luminance)?
                    };
                    study.b.push(run.b / px as f64);
                    let rate = |k| Some(run.acceptance.rate_of(k)).filter(|r| r.is_finite());
                    study.accept_large.push(rate(0));
                    study.accept_small.push(rate(1));
                    (run.points, run.film)
                }
            };
            runs[m].push(RunOut {
                seconds: points.iter().map(|(p, _)| p.seconds).collect(),
                steps: points.iter().map(|(p, _)| p.steps).collect(),
                y: points.into_iter().map(|(_, y)| y).collect(),
                film,
            });
            (plan.tick)();
        }
    }

    // The pooled image of every unbiased run: the metrics' normaliser.
    let finals: Vec<&Vec<f64>> = methods
        .iter()
        .zip(&runs)
        .filter(|(m, _)| m.unbiased())
        .flat_map(|(_, rs)| rs.iter().map(|r| r.y.last().expect("a checkpoint")))
        .collect();
    let pooled = Pooled::new(&finals, scene.room_mask(2), plan.pixel_floor);
    let room_mean = pooled.room_mean();
    if room_mean.is_nan() || room_mean <= 0.0 {
        return Err(Error::bad(format!(
            "light-transport: the camera room of {} is black in every run; widen the gap or raise the budget",
            setting.label()
        )));
    }
    let w_room = pooled.weights(Metric::Room);
    let w_pixel = pooled.weights(Metric::Pixel);
    // Tiles against path tracing's runs alone, so a PSSMLT run is never
    // judged against an image it is part of.
    let pt_finals: Vec<&Vec<f64>> = methods
        .iter()
        .zip(&runs)
        .filter(|(m, _)| **m == Method::Pt)
        .flat_map(|(_, rs)| rs.iter().map(|r| r.y.last().expect("a checkpoint")))
        .collect();
    let pt_pooled = if pt_finals.is_empty() {
        pooled.y.clone()
    } else {
        Pooled::new(&pt_finals, pooled.room.clone(), 0.0).y
    };
    let tiles = Tiles::new(&pt_pooled, setting.width, setting.height, plan.regions);
    for (study, rs) in studies.iter_mut().zip(&runs) {
        for r in rs {
            let last = r.y.last().expect("a checkpoint");
            study.missed.push(tiles.missed(last));
            study
                .room_vs_pooled
                .push(weighted_sq(last, &pooled.y, &w_room));
        }
        if study.method.unbiased() {
            let images: Vec<Vec<Vec<f64>>> = rs.iter().map(|r| r.y.clone()).collect();
            let seconds: Vec<Vec<Seconds>> = rs.iter().map(|r| r.seconds.clone()).collect();
            let steps = rs[0].steps.clone();
            study.room = Some(Spread::new(
                &images,
                &w_room,
                steps.clone(),
                seconds.clone(),
            ));
            study.pixel = Some(Spread::new(&images, &w_pixel, steps, seconds));
        }
    }

    // The images shown, against the pooled mean of the other unbiased runs.
    let (mut first, mut shown, mut reference) = (Vec::new(), Vec::new(), None);
    if images {
        let mut sum = Film::new(setting.width, setting.height, FILTER);
        let mut n = 0usize;
        for (m, rs) in methods.iter().zip(&runs) {
            if m.unbiased() {
                for r in rs.iter().skip(1) {
                    sum.add_film(&r.film);
                    n += 1;
                }
            }
        }
        if n > 0 {
            sum.scale(1.0 / n as f64);
            let ry = sum.luminance_image();
            for (m, rs) in methods.iter().zip(&runs) {
                let r0 = &rs[0];
                let y = r0.film.luminance_image();
                shown.push(Shown {
                    setting,
                    method: *m,
                    seconds: r0.seconds.last().copied().unwrap_or(Seconds(f64::NAN)),
                    reference_runs: n,
                    room: weighted_sq(&y, &ry, &w_room),
                    pixel: weighted_sq(&y, &ry, &w_pixel),
                });
                first.push((*m, r0.film.clone()));
            }
            reference = Some(sum);
        }
    }

    let facts = Facts {
        setting,
        pooled_runs: finals.len(),
        room_pixels: pooled.room_pixels(),
        mean_y: pooled.y.iter().sum::<f64>() / px as f64,
        room_mean_y: pooled.room_mean(),
        eps: pooled.eps,
        room_share: pooled.room_share(),
        brightest_share: pooled.brightest_share(),
        tiles: tiles.count(),
        lit_tiles: tiles.lit(),
        bootstrap,
        chains,
    };
    Ok(Outcome {
        facts,
        studies,
        shown,
        first,
        reference,
    })
}
