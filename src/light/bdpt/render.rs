//! Bidirectional path tracing of a film, stratified per pixel as the path
//! tracer ([`super::super::pt`]), with progressive checkpoints for
//! error-against-time curves.
//!
//! # Samples
//! Each pixel gets `spp` samples; the camera walk's film point is jittered
//! on an `nx × ny` grid (`nx · ny = spp`), every other coordinate of both
//! walks comes straight from the generator. A `t ≥ 2` contribution splats
//! `h_j · C / spp` at the camera walk's film point; a `t = 1` (light
//! tracing) contribution splats the same way where its vertex projects, so
//! the light walks of all `W·H·spp` samples together are a light tracer of
//! the whole film.
//!
//! # Determinism
//! Pass `p` draws from seed `derive_seed(seed, p)`, sample row `k` from
//! `stream(that, k)`. Light tracing splats land anywhere on the film, so
//! the rows are cut into at most [`BANDS`] bands of consecutive rows (a
//! number fixed by the film's height), each splatting into a film of its
//! own; the bands' films are summed in order, so the image is bitwise the
//! same for any number of threads.

use rayon::prelude::*;

use crate::render::stratified::grid;
use crate::render::{Film, Filter};
use crate::rng::{Generator, stream, uniform};

use super::super::pt::{PtRun, progressive};
use super::{Bdpt, CAMERA, Streams, sample};
use crate::render::QuadScene;

/// Most bands of rows, each with its own film, per pass.
pub const BANDS: usize = 32;

/// A sample's coordinates: the camera's jittered film point, then fresh
/// uniforms for both walks.
struct Jittered<'a> {
    film: [f64; 2],
    k: usize,
    rng: &'a mut Generator,
}

impl Streams for Jittered<'_> {
    #[inline(always)]
    fn next(&mut self, stream: usize) -> f64 {
        if stream == CAMERA && self.k < 2 {
            self.k += 1;
            self.film[self.k - 1]
        } else {
            uniform(self.rng)
        }
    }
}

/// Add `spp` stratified samples per pixel to `film`, each splatted with weight 1.
fn add_pass(scene: &QuadScene, bdpt: Bdpt, spp: usize, seed: u64, film: &mut Film) {
    let (w, h) = (scene.width(), scene.height());
    let filter = film.filter();
    let (nx, ny) = grid(spp);
    let rows = h.div_ceil(BANDS).max(1);
    let bands: Vec<Film> = (0..h.div_ceil(rows))
        .into_par_iter()
        .map(|b| {
            let mut band = Film::new(w, h, filter);
            for k in b * rows..((b + 1) * rows).min(h) {
                let mut rng = stream(seed, k as u64);
                for i in 0..w {
                    for s in 0..spp {
                        let (sx, sy) = (s % nx, s / nx);
                        let u0 =
                            (i as f64 + (sx as f64 + uniform(&mut rng)) / nx as f64) / w as f64;
                        let u1 =
                            (k as f64 + (sy as f64 + uniform(&mut rng)) / ny as f64) / h as f64;
                        let mut coords = Jittered {
                            film: [u0, u1],
                            k: 0,
                            rng: &mut rng,
                        };
                        let v =
                            sample(scene, bdpt, &mut coords, |u, v, c| band.splat(u, v, c, 1.0));
                        band.splat(v.film.0, v.film.1, v.camera, 1.0);
                    }
                }
            }
            band
        })
        .collect();
    for b in &bands {
        film.add_film(b);
    }
}

/// Bidirectional image of `scene` with `spp` stratified samples per pixel.
pub fn render_bdpt(scene: &QuadScene, bdpt: Bdpt, spp: usize, filter: Filter, seed: u64) -> Film {
    bdpt_curve(scene, bdpt, &[spp], filter, seed, |_| ()).film
}

/// Render progressively to each entry of `spps` (cumulative samples per
/// pixel, ascending), as [`super::super::pt_curve`] does.
pub fn bdpt_curve<R, E: FnMut(&Film) -> R>(
    scene: &QuadScene,
    bdpt: Bdpt,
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
        |spp, seed, film| add_pass(scene, bdpt, spp, seed, film),
        measure,
    )
}
