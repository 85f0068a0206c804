//! Distribution ray tracing with stratified samples (slide 42, left): the
//! baseline the Metropolis image experiments are compared with, and the
//! renderer of their reference images.
//!
//! # Samples
//! Each pixel gets `spp` samples. `(u, v)` is jittered on an `nx × ny` grid
//! with `nx · ny = spp` (`ny` = the largest divisor of `spp` not above √spp,
//! so a square `spp` gives a square grid and a prime one a `spp × 1` grid);
//! `t` is jittered in `spp` strata assigned to the grid cells by a random
//! per-pixel permutation (Latin-hypercube pairing, as in Cook's distribution
//! ray tracing), so time is stratified too and uncorrelated with position.
//!
//! # Estimator
//! Every sample splats `L(u, v, t) · h_j(u, v) / spp` into all pixels `j` of
//! the filter support. The samples are uniform over Ω with density `spp` per
//! unit film area, so for every pixel `E[Σ_s h_j(x_s) L(x_s)] / spp =
//! ∫ h_j L du dv dt = I_j`: unbiased for the box filter (where the splat is
//! the pixel mean of `L`) and for the tent filter, including border pixels
//! (their support extends past the film, where `L = 0` and no samples are
//! needed).
//!
//! # Determinism
//! Row `k` of sample pixels draws from `crate::rng::stream(seed, k)` and
//! splats into its own band of rows `k ± reach`; bands are rendered in
//! parallel (rayon) and summed into the film in row order, so the result is
//! bitwise identical for any number of threads.

use super::film::{Film, Filter, splat_band};
use super::geometry::{Vec3, luminance};
use super::scene::Scene;
use crate::rng::{Generator, stream, uniform};
use rayon::prelude::*;

/// Grid `(nx, ny)` with `nx · ny = spp`, `nx ≥ ny`, as square as possible.
pub fn grid(spp: usize) -> (usize, usize) {
    let mut ny = (spp as f64).sqrt() as usize;
    while ny > 1 && !spp.is_multiple_of(ny) {
        ny -= 1;
    }
    let ny = ny.max(1);
    (spp / ny, ny)
}

/// Uniform integer in `0..n` (n ≥ 1).
#[inline]
fn below(rng: &mut Generator, n: usize) -> usize {
    ((uniform(rng) * n as f64) as usize).min(n - 1)
}

/// Visit the `spp` stratified film samples `(u, v, t)` of every pixel of
/// row `k` of a `w`-pixel-wide film, drawn from `stream(seed, k)` exactly as
/// [`render_stratified`] draws them (see the module docs). Also the sampler
/// of other standard Monte Carlo estimates over Ω, such as the Metropolis
/// normalisation `b = ∫ L`.
pub fn for_each_row_sample(
    w: usize,
    k: usize,
    spp: usize,
    seed: u64,
    mut f: impl FnMut(f64, f64, f64),
) {
    assert!(spp > 0, "spp must be positive");
    let (nx, ny) = grid(spp);
    let mut rng = stream(seed, k as u64);
    let mut perm: Vec<u32> = (0..spp as u32).collect();
    for i in 0..w {
        // Fisher–Yates shuffle of the time strata.
        for a in (1..spp).rev() {
            perm.swap(a, below(&mut rng, a + 1));
        }
        for (s, &ts) in perm.iter().enumerate() {
            let (sx, sy) = (s % nx, s / nx);
            let u = i as f64 + (sx as f64 + uniform(&mut rng)) / nx as f64;
            let v = k as f64 + (sy as f64 + uniform(&mut rng)) / ny as f64;
            let t = (ts as f64 + uniform(&mut rng)) / spp as f64;
            f(u, v, t);
        }
    }
}

/// Render `scene` with `spp` stratified samples per pixel (see the module
/// docs). Parallel over rows; deterministic regardless of thread count.
pub fn render_stratified(scene: &Scene, spp: usize, filter: Filter, seed: u64) -> Film {
    assert!(spp > 0, "spp must be positive");
    let (w, h) = (scene.width(), scene.height());
    let reach = filter.reach();
    let weight = 1.0 / spp as f64;
    let bands: Vec<(usize, Vec<Vec3>)> = (0..h)
        .into_par_iter()
        .map(|k| {
            let row0 = k.saturating_sub(reach);
            let row1 = (k + reach + 1).min(h);
            let mut band = vec![Vec3::ZERO; (row1 - row0) * w];
            for_each_row_sample(w, k, spp, seed, |u, v, t| {
                let l = scene.radiance(u, v, t);
                splat_band(filter, &mut band, w, h, row0, u, v, l, weight);
            });
            (row0, band)
        })
        .collect();
    let mut film = Film::new(w, h, filter);
    let px = film.pixels_mut();
    for (row0, band) in bands {
        for (p, &b) in px[row0 * w..].iter_mut().zip(&band) {
            *p += b;
        }
    }
    film
}

/// A long stratified render of `scene`, from the cache when the very same
/// render (scene fingerprint, size, spp, filter, seed) was made before.
pub fn reference(
    scene: &Scene,
    spp: usize,
    filter: Filter,
    seed: u64,
) -> crate::error::Result<Film> {
    let key = format!(
        "metro stratified reference v2; scene {:016x}; {}x{}; spp {spp}; filter {filter:?}; seed {seed}",
        crate::rng::fnv1a(format!("{scene:?}").as_bytes()),
        scene.width(),
        scene.height()
    );
    crate::cache::get_or_compute("stratified-reference", &key, || {
        Ok(render_stratified(scene, spp, filter, seed))
    })
}

/// Single-thread camera samples per second on `scene`: `n` evaluations of
/// `scene.radiance` at uniform random `(u, v, t)` in Ω (the three uniforms
/// included, as a Metropolis step would draw them). For ad-hoc timing; not
/// used by tests.
pub fn bench_samples(scene: &Scene, n: usize, seed: u64) -> f64 {
    let mut rng = stream(seed, 0);
    let (w, h) = (scene.width() as f64, scene.height() as f64);
    let start = std::time::Instant::now();
    let mut acc = 0.0;
    for _ in 0..n {
        let u = uniform(&mut rng) * w;
        let v = uniform(&mut rng) * h;
        let t = uniform(&mut rng);
        acc += luminance(scene.radiance(u, v, t));
    }
    std::hint::black_box(acc);
    n as f64 / start.elapsed().as_secs_f64()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_factorisation() {
        assert_eq!(grid(1), (1, 1));
        assert_eq!(grid(16), (4, 4));
        assert_eq!(grid(12), (4, 3));
        assert_eq!(grid(7), (7, 1));
        assert_eq!(grid(256), (16, 16));
    }

    fn render_in_pool(threads: usize, filter: Filter) -> Film {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| render_stratified(&Scene::tiny(), 9, filter, 7))
    }

    #[test]
    fn deterministic_across_thread_counts() {
        for filter in [Filter::Box, Filter::Tent { radius: 1.5 }] {
            let a = render_in_pool(1, filter);
            let b = render_in_pool(2, filter);
            let bits = |f: &Film| {
                f.pixels()
                    .iter()
                    .flat_map(|p| p.to_array().map(f64::to_bits))
                    .collect::<Vec<_>>()
            };
            assert_eq!(bits(&a), bits(&b), "{filter:?}");
            assert!(a.mean_luminance() > 0.0);
        }
        // A different seed gives a different image.
        let c = render_stratified(&Scene::tiny(), 9, Filter::Box, 8);
        assert_ne!(c, render_in_pool(1, Filter::Box));
    }

    #[test]
    fn black_scene_gives_zero_film() {
        for filter in [Filter::Box, Filter::Tent { radius: 2.0 }] {
            let f = render_stratified(&Scene::black(16, 12), 4, filter, 1);
            assert!(f.pixels().iter().all(|p| *p == Vec3::ZERO));
        }
    }

    #[test]
    fn box_pixel_is_mean_and_tent_agrees_on_total() {
        // A constant-radiance scene: box pixels equal the constant exactly
        // (up to rounding); tent pixels estimate it (Σ_s h_j(x_s)/spp is a
        // stratified estimate of ∫h_j = 1), and the interior total is exact
        // up to the border losses.
        let mut s = Scene::tiny();
        s.objects.clear();
        s.moving.clear();
        s.background = super::super::geometry::Vec3::splat(0.25);
        let b = render_stratified(&s, 4, Filter::Box, 3);
        assert!(b.pixels().iter().all(|p| (p[1] - 0.25).abs() < 1e-15));
        let t = render_stratified(&s, 16, Filter::Tent { radius: 1.0 }, 3);
        let mut interior = 0.0;
        for k in 1..11 {
            for i in 1..15 {
                assert!((t.get(i, k)[1] - 0.25).abs() < 0.05, "{:?}", t.get(i, k));
                interior += t.get(i, k)[1];
            }
        }
        assert!(
            (interior / 140.0 - 0.25).abs() < 0.005,
            "{}",
            interior / 140.0
        );
        // Border pixels miss the outside samples (L = 0 there): darker.
        assert!(t.get(0, 0)[1] < 0.25);
    }

    #[test]
    fn single_bright_pixel_lands_in_one_pixel() {
        let s = Scene::single_bright_pixel(16, 12);
        let f = render_stratified(&s, 64, Filter::Box, 5);
        let lit: Vec<usize> = (0..16 * 12).filter(|&j| f.pixels()[j][0] > 0.0).collect();
        assert_eq!(lit, vec![6 * 16 + 8]);
        assert!(f.pixels().iter().all(|p| p.is_finite()));
    }
}
