//! Replicated renders of one setting by several methods, each measured
//! against the setting's reference at every checkpoint of its run.
//!
//! Replicates are interleaved: replicate r of every method runs before
//! replicate r + 1 of any, so a stretch of load on this shared machine
//! falls on all methods alike rather than on one method's curve.

use serde::{Deserialize, Serialize};

use metro::curve::{ErrorPoint, Runs};
use metro::error::{Error, Result};
use metro::light::{Lighting, PssmltParams, pt_curve, render_pssmlt};
use metro::render::Film;
use metro::rng::derive_seed;

use super::metrics::{Errors, Reference, Regions};
use super::setting::{FILTER, Method, Setting, reference_halves};

/// The work of one run and where it is measured.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Budget {
    /// Path-traced samples per pixel at the last checkpoint.
    pub pt_spp: usize,
    /// PSSMLT mutations per pixel at the last checkpoint.
    pub mutations_per_pixel: f64,
    /// Checkpoints per run, each half the work of the next.
    pub checkpoints: usize,
}

impl Budget {
    /// Cumulative samples per pixel of a path-traced run.
    pub fn spps(&self) -> Vec<usize> {
        let mut v: Vec<usize> = (0..self.checkpoints)
            .rev()
            .map(|k| self.pt_spp >> k)
            .filter(|&s| s > 0)
            .collect();
        v.dedup();
        v
    }

    /// Total camera samples (bootstrap included) of a PSSMLT run of
    /// `pixels` pixels at each checkpoint.
    pub fn samples(&self, pixels: usize, bootstrap: usize) -> Vec<u64> {
        let all = self.mutations_per_pixel * pixels as f64;
        let mut v: Vec<u64> = (0..self.checkpoints)
            .rev()
            .map(|k| bootstrap as u64 + (all / (1u64 << k) as f64).round() as u64)
            .collect();
        v.dedup();
        v
    }
}

/// What the setting's reference is like.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReferenceFacts {
    pub setting: Setting,
    pub spp: usize,
    /// The reference's own error in each metric (already in every raw error).
    pub own: Errors,
    pub room_pixels: usize,
    pub tiles: usize,
    pub lit_tiles: usize,
    pub mean_y: f64,
    pub room_mean_y: f64,
    /// Share of `Σ Y²` in the brightest 1% of pixels.
    pub brightest_share: f64,
}

/// One method's replicates on one setting.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Study {
    pub setting: Setting,
    pub method: Method,
    /// Work per pixel at each checkpoint: samples (path tracing) or
    /// mutations (PSSMLT, bootstrap not counted).
    pub per_pixel: Vec<f64>,
    /// Per metric, each run's error `√metric` against the reference at
    /// each checkpoint (the reference's own error not subtracted), `steps`
    /// = camera samples including PSSMLT's bootstrap, `seconds` = sampling
    /// time.
    pub whole: Runs,
    pub room: Runs,
    pub pixel: Runs,
    /// Per run: the fraction of lit tiles missed at the last checkpoint.
    pub missed: Vec<f64>,
    /// PSSMLT, per run: `b̂` per pixel (the estimated mean luminance).
    pub b: Vec<f64>,
    /// PSSMLT, per run: acceptance of large and of small steps (None when
    /// the run proposed none of that kind).
    pub accept_large: Vec<Option<f64>>,
    pub accept_small: Vec<Option<f64>>,
}

/// Everything [`run`] needs besides the setting and its methods.
pub struct Plan<'a> {
    pub budget: Budget,
    pub base: PssmltParams,
    pub reference_spp: usize,
    pub pixel_floor: f64,
    pub regions: Regions,
    /// Seed of a (setting, method) study; replicate `r` uses
    /// `derive_seed(seed, r)`.
    pub seed: &'a dyn Fn(&str) -> u64,
    pub tick: &'a dyn Fn(),
}

/// What [`run`] returns: the reference's facts, one study per method, the
/// last image of replicate 0 of every method, and the reference image.
pub struct Outcome {
    pub facts: ReferenceFacts,
    pub studies: Vec<Study>,
    pub first: Vec<Film>,
    pub reference: Film,
}

fn runs_of(points: &[Vec<(ErrorPoint, Errors)>], pick: impl Fn(&Errors) -> f64) -> Runs {
    Runs::new(
        points
            .iter()
            .map(|run| {
                run.iter()
                    .map(|(p, e)| ErrorPoint {
                        error: pick(e).max(0.0).sqrt(),
                        ..*p
                    })
                    .collect()
            })
            .collect(),
    )
}

/// `replicates` runs of every method on `setting`, interleaved.
pub fn run(
    setting: Setting,
    methods: &[Method],
    replicates: usize,
    plan: &Plan,
) -> Result<Outcome> {
    let scene = setting.scene()?;
    let (h1, h2) = reference_halves(
        &scene,
        plan.reference_spp,
        (plan.seed)(&format!("reference {}", setting.label())),
    )?;
    let reference = Reference::new(&scene, &h1, &h2, plan.pixel_floor, plan.regions);
    // Relative errors need light to be relative to.
    let room_mean = reference.room_mean();
    if room_mean.is_nan() || room_mean <= 0.0 {
        return Err(Error::bad(format!(
            "light-transport: the reference of {} is black in the camera room; widen the gap or raise reference_spp",
            setting.label()
        )));
    }
    let px = setting.pixels();
    let mut points: Vec<Vec<Vec<(ErrorPoint, Errors)>>> = vec![Vec::new(); methods.len()];
    let mut studies: Vec<Study> = methods
        .iter()
        .map(|&method| Study {
            setting,
            method,
            per_pixel: match method {
                Method::Pt => plan.budget.spps().iter().map(|&s| s as f64).collect(),
                Method::Pssmlt { .. } => plan
                    .budget
                    .samples(px, plan.base.bootstrap)
                    .iter()
                    .map(|&s| (s - plan.base.bootstrap as u64) as f64 / px as f64)
                    .collect(),
            },
            whole: Runs::default(),
            room: Runs::default(),
            pixel: Runs::default(),
            missed: Vec::new(),
            b: Vec::new(),
            accept_large: Vec::new(),
            accept_small: Vec::new(),
        })
        .collect();
    let mut first = Vec::new();
    let errors = |f: &Film| reference.errors(f);
    for r in 0..replicates as u64 {
        for (m, study) in studies.iter_mut().enumerate() {
            let seed = derive_seed(
                (plan.seed)(&format!("{} {}", setting.label(), study.method.label())),
                r,
            );
            let film = match study.method.pssmlt(&plan.base) {
                None => {
                    let run = pt_curve(
                        &scene,
                        Lighting::NextEvent,
                        &plan.budget.spps(),
                        FILTER,
                        seed,
                        errors,
                    );
                    points[m].push(run.points);
                    run.film
                }
                Some(params) => {
                    let run = render_pssmlt(
                        &scene,
                        &params,
                        &plan.budget.samples(px, params.bootstrap),
                        seed,
                        errors,
                    )?;
                    points[m].push(run.points);
                    study.b.push(run.b / px as f64);
                    let rate = |k| Some(run.acceptance.rate_of(k)).filter(|r| r.is_finite());
                    study.accept_large.push(rate(0));
                    study.accept_small.push(rate(1));
                    run.film
                }
            };
            study.missed.push(reference.missed(&film));
            if r == 0 {
                first.push(film);
            }
            (plan.tick)();
        }
    }
    for (study, pts) in studies.iter_mut().zip(&points) {
        study.whole = runs_of(pts, |e| e.whole);
        study.room = runs_of(pts, |e| e.room);
        study.pixel = runs_of(pts, |e| e.pixel);
    }
    let facts = ReferenceFacts {
        setting,
        spp: 2 * (plan.reference_spp / 2).max(1),
        own: reference.own,
        room_pixels: reference.room.iter().filter(|&&b| b).count(),
        tiles: reference.tiles(),
        lit_tiles: reference.lit_tiles(),
        mean_y: reference.film.mean_luminance(),
        room_mean_y: reference.room_mean(),
        brightest_share: reference.brightest_share(),
    };
    Ok(Outcome {
        facts,
        studies,
        first,
        reference: reference.film,
    })
}
