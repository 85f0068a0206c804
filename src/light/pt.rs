//! Path tracing with next-event estimation, stratified per pixel: the
//! baseline of slides 58 and 60, and the renderer of the references.
//!
//! # Samples
//! Each pixel gets `spp` paths. The film point (`u₀`, `u₁`) is jittered on
//! an `nx × ny` grid with `nx · ny = spp` (as [`crate::render::render_stratified`]);
//! every other coordinate of u comes straight from the generator, so each
//! path is [`trace`] of a point whose coordinates beyond the film point are
//! independent uniforms: the same path function PSSMLT's large step traces.
//!
//! # Estimator
//! Every path splats `F(u) · h_j / spp` into the pixels `j` of the filter
//! support, which is unbiased for `I_j = ∫ h_j L` (see `render::stratified`).
//!
//! # Determinism
//! Pass `p` of a render draws from seed `derive_seed(seed, p)`; its sample
//! row `k` from `stream(that, k)`, splatting into its own band of rows
//! `k ± reach`; bands are summed in row order, so the film is bitwise the
//! same for any number of threads.

use rayon::prelude::*;
use std::time::Instant;

use crate::curve::{ErrorPoint, Seconds};
use crate::render::film::splat_band;
use crate::render::sampling::Coords;
use crate::render::stratified::grid;
use crate::render::{Film, Filter, Vec3};
use crate::rng::{Generator, derive_seed, stream, uniform};

use super::path::{Lighting, trace};
use crate::render::QuadScene;

/// A point whose film coordinates are given (the jittered stratum) and
/// whose other coordinates are fresh uniforms.
struct Jittered<'a> {
    film: [f64; 2],
    k: usize,
    rng: &'a mut Generator,
}

impl Coords for Jittered<'_> {
    #[inline(always)]
    fn next(&mut self) -> f64 {
        let k = self.k;
        self.k += 1;
        if k < 2 {
            self.film[k]
        } else {
            uniform(self.rng)
        }
    }
}

/// Add `spp` stratified paths per pixel, each splatted with weight 1, to
/// `film` (whose filter they use).
fn add_pass(scene: &QuadScene, lighting: Lighting, spp: usize, seed: u64, film: &mut Film) {
    let (w, h) = (scene.width(), scene.height());
    let filter = film.filter();
    let reach = filter.reach();
    let (nx, ny) = grid(spp);
    let bands: Vec<(usize, Vec<Vec3>)> = (0..h)
        .into_par_iter()
        .map(|k| {
            let row0 = k.saturating_sub(reach);
            let row1 = (k + reach + 1).min(h);
            let mut band = vec![Vec3::ZERO; (row1 - row0) * w];
            let mut rng = stream(seed, k as u64);
            for i in 0..w {
                for s in 0..spp {
                    let (sx, sy) = (s % nx, s / nx);
                    let u0 = (i as f64 + (sx as f64 + uniform(&mut rng)) / nx as f64) / w as f64;
                    let u1 = (k as f64 + (sy as f64 + uniform(&mut rng)) / ny as f64) / h as f64;
                    let mut c = Jittered {
                        film: [u0, u1],
                        k: 0,
                        rng: &mut rng,
                    };
                    let p = trace(scene, lighting, &mut c);
                    let (u, v) = p.film;
                    splat_band(filter, &mut band, w, h, row0, u, v, p.l, 1.0);
                }
            }
            (row0, band)
        })
        .collect();
    let px = film.pixels_mut();
    for (row0, band) in bands {
        for (p, &b) in px[row0 * w..].iter_mut().zip(&band) {
            *p += b;
        }
    }
}

/// Path-traced image of `scene` with `spp` stratified paths per pixel.
pub fn render_pt(
    scene: &QuadScene,
    lighting: Lighting,
    spp: usize,
    filter: Filter,
    seed: u64,
) -> Film {
    pt_curve(scene, lighting, &[spp], filter, seed, |_| ()).film
}

/// What a progressive path-traced render produced.
#[derive(Clone, Debug)]
pub struct PtRun<R> {
    /// The image at the last checkpoint.
    pub film: Film,
    /// At each checkpoint: `steps` = camera samples so far, `seconds` =
    /// wall-clock time of the sampling so far (image scaling and `measure`
    /// excluded), `error` unused (0); and what `measure` returned.
    pub points: Vec<(ErrorPoint, R)>,
}

/// Render progressively to each entry of `spps` (cumulative samples per
/// pixel, ascending): pass `p` adds `spps[p] − spps[p−1]` stratified paths
/// per pixel, and the image at a checkpoint is the mean of all paths so far
/// (each pass is stratified on its own, so the mean is unbiased).
/// [`render_pt`] is the one-checkpoint case.
pub fn pt_curve<R, E: FnMut(&Film) -> R>(
    scene: &QuadScene,
    lighting: Lighting,
    spps: &[usize],
    filter: Filter,
    seed: u64,
    measure: E,
) -> PtRun<R> {
    progressive(
        scene,
        spps,
        filter,
        seed,
        |spp, seed, film| add_pass(scene, lighting, spp, seed, film),
        measure,
    )
}

/// The progressive loop of the renderers of independent samples (path
/// tracing, BDPT): pass `p` calls `add_pass(spp, seed, sum)` to add the
/// `spps[p] − spps[p−1]` samples per pixel of seed `derive_seed(seed, p)`,
/// each splatted with weight 1, and the image at the checkpoint is the sum
/// over all samples so far (each pass stratified on its own, so the mean is
/// unbiased and a path's weight does not depend on its pass).
pub fn progressive<R>(
    scene: &QuadScene,
    spps: &[usize],
    filter: Filter,
    seed: u64,
    mut add_pass: impl FnMut(usize, u64, &mut Film),
    mut measure: impl FnMut(&Film) -> R,
) -> PtRun<R> {
    assert!(
        !spps.is_empty() && spps[0] > 0 && spps.windows(2).all(|w| w[0] < w[1]),
        "checkpoints must be a non-empty ascending list of positive spp"
    );
    let (w, h) = (scene.width(), scene.height());
    let px = (w * h) as u64;
    let mut sum = Film::new(w, h, filter);
    let mut done = 0;
    let mut seconds = 0.0;
    let mut points = Vec::with_capacity(spps.len());
    let mut film = sum.clone();
    for (p, &target) in spps.iter().enumerate() {
        let clock = Instant::now();
        add_pass(target - done, derive_seed(seed, p as u64), &mut sum);
        seconds += clock.elapsed().as_secs_f64();
        done = target;
        film = sum.clone();
        film.scale(1.0 / done as f64);
        let r = measure(&film);
        points.push((
            ErrorPoint {
                steps: done as u64 * px,
                seconds: Seconds(seconds),
                error: 0.0,
            },
            r,
        ));
    }
    PtRun { film, points }
}
