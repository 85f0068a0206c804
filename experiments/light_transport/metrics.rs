//! How far an image is from the reference: three error metrics and the
//! regions a run left dark.
//!
//! The reference is a long path-traced render made of two independent
//! halves `h₁, h₂` (`R = (h₁ + h₂)/2`). Its own squared error is not
//! negligible on `door` (a few percent of a run's), and the halves measure
//! it: `E|h₁ − h₂|² = 2 Var h = 4 E|R − I|²`, so `|h₁ − h₂|²/4` is the
//! reference's own contribution to every metric below; since a run `X` is
//! independent of `R`, `E|X − R|² = E|X − I|² + E|R − I|²`, and
//! subtracting it leaves the run's own error.
//!
//! With `Y` a run's luminance, `R` the reference's, over pixels `j`:
//! - **whole**: `Σ_j (Y_j − R_j)² / Σ_j R_j²` over the whole image
//!   (relative MSE; on `door` about 1% of the pixels, those that see the lit
//!   next room through the gap, hold nearly all of `Σ R²`);
//! - **room**: the same sum over the pixels that see the camera room;
//! - **pixel**: `mean_j (Y_j − R_j)² / (R_j² + ε²)` over those pixels, each
//!   pixel weighted alike, as an image is compared pixel by pixel (`ε` a
//!   fixed fraction of the room's mean luminance keeps black pixels finite).
//!
//! Regions: the film cut into a grid of tiles; a tile is *lit* when its
//! reference luminance is at least a fraction of the image's mean, and a run
//! *misses* it when its estimate there is below a fraction of the reference.

use serde::{Deserialize, Serialize};

use metro::render::Film;
use metro::render::geometry::closest_hit;

use metro::light::LightScene;

/// The three squared-error metrics of one image (see the module docs).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Errors {
    pub whole: f64,
    pub room: f64,
    pub pixel: f64,
}

/// The metrics, in the order tables and figures show them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Metric {
    /// Per pixel in the camera room: what the slide's images show.
    Pixel,
    /// Relative MSE over the camera room.
    Room,
    /// Relative MSE over the whole image.
    Whole,
}

impl Metric {
    pub const ALL: [Metric; 3] = [Metric::Pixel, Metric::Room, Metric::Whole];

    pub fn of(self, e: &Errors) -> f64 {
        match self {
            Metric::Whole => e.whole,
            Metric::Room => e.room,
            Metric::Pixel => e.pixel,
        }
    }

    pub fn key(self) -> &'static str {
        match self {
            Metric::Whole => "whole",
            Metric::Room => "room",
            Metric::Pixel => "pixel",
        }
    }

    pub fn label(self) -> &'static str {
        match self {
            Metric::Whole => "whole image, relative MSE",
            Metric::Room => "camera room, relative MSE",
            Metric::Pixel => "camera room, per-pixel relative MSE",
        }
    }
}

/// How regions are cut and judged.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Regions {
    /// Tiles across; rows keep them about square.
    pub columns: usize,
    /// A tile is lit when its reference luminance ≥ `lit` × the image mean.
    pub lit: f64,
    /// A run misses a lit tile when its estimate < `missed` × the reference's.
    pub missed: f64,
}

/// The reference of one setting, with what the metrics need.
#[derive(Debug, Clone)]
pub struct Reference {
    pub film: Film,
    /// Pixels whose centre sees the camera room (`x ≤ 1`).
    pub room: Vec<bool>,
    /// The reference's own error in each metric, `|h₁ − h₂|²/4`.
    pub own: Errors,
    y: Vec<f64>,
    /// `ε²` of the per-pixel metric.
    eps2: f64,
    sum_whole: f64,
    sum_room: f64,
    regions: Regions,
    rows: usize,
    /// Reference luminance of each tile; which tiles are lit.
    tiles: Vec<f64>,
    lit: Vec<bool>,
}

/// Pixels whose centre ray first hits the camera room (or nothing).
pub fn room_mask(scene: &LightScene) -> Vec<bool> {
    let (w, h) = (scene.width(), scene.height());
    (0..h)
        .flat_map(|k| (0..w).map(move |i| (i, k)))
        .map(|(i, k)| {
            let ray = scene.camera.ray(i as f64 + 0.5, k as f64 + 0.5);
            closest_hit(&scene.quads, &ray, 1e-9, f64::INFINITY)
                .is_none_or(|(_, t)| ray.at(t).x <= 1.0 + 1e-9)
        })
        .collect()
}

impl Reference {
    /// From the two halves; `floor` is `ε` as a fraction of the room's mean
    /// reference luminance.
    pub fn new(scene: &LightScene, h1: &Film, h2: &Film, floor: f64, regions: Regions) -> Self {
        let mut film = h1.clone();
        film.add_film(h2);
        film.scale(0.5);
        let room = room_mask(scene);
        let y = film.luminance_image();
        let n_room = room.iter().filter(|&&b| b).count().max(1) as f64;
        let room_mean = y
            .iter()
            .zip(&room)
            .filter(|p| *p.1)
            .map(|p| p.0)
            .sum::<f64>()
            / n_room;
        let (w, h) = (film.width(), film.height());
        let rows = (regions.columns * h).div_ceil(w).max(1);
        let mut r = Reference {
            sum_whole: y.iter().map(|v| v * v).sum(),
            sum_room: y
                .iter()
                .zip(&room)
                .filter(|p| *p.1)
                .map(|p| p.0 * p.0)
                .sum(),
            eps2: (floor * room_mean).powi(2),
            tiles: Vec::new(),
            lit: Vec::new(),
            rows,
            regions,
            room,
            own: Errors::default(),
            y,
            film,
        };
        r.tiles = r.tile_means(&r.y);
        let mean = r.y.iter().sum::<f64>() / r.y.len() as f64;
        r.lit = r.tiles.iter().map(|&t| t >= regions.lit * mean).collect();
        let half = r.errors_between(&h1.luminance_image(), &h2.luminance_image());
        r.own = Errors {
            whole: half.whole / 4.0,
            room: half.room / 4.0,
            pixel: half.pixel / 4.0,
        };
        r
    }

    /// The metrics of `film` against this reference.
    pub fn errors(&self, film: &Film) -> Errors {
        self.errors_between(&film.luminance_image(), &self.y)
    }

    /// The metrics' sums of `(a − b)²`, with the reference's denominators.
    fn errors_between(&self, a: &[f64], b: &[f64]) -> Errors {
        let (mut whole, mut room, mut pixel, mut n) = (0.0, 0.0, 0.0, 0usize);
        for (j, (&x, &z)) in a.iter().zip(b).enumerate() {
            let d2 = (x - z).powi(2);
            whole += d2;
            if self.room[j] {
                room += d2;
                pixel += d2 / (self.y[j].powi(2) + self.eps2);
                n += 1;
            }
        }
        Errors {
            whole: whole / self.sum_whole,
            room: room / self.sum_room,
            pixel: pixel / n.max(1) as f64,
        }
    }

    /// Mean luminance of each tile, row-major.
    fn tile_means(&self, y: &[f64]) -> Vec<f64> {
        let (w, h) = (self.film.width(), self.film.height());
        let cols = self.regions.columns;
        let mut sum = vec![0.0; cols * self.rows];
        let mut count = vec![0usize; cols * self.rows];
        for k in 0..h {
            for i in 0..w {
                let t = (k * self.rows / h) * cols + i * cols / w;
                sum[t] += y[k * w + i];
                count[t] += 1;
            }
        }
        sum.iter()
            .zip(&count)
            .map(|(s, &c)| s / c.max(1) as f64)
            .collect()
    }

    /// Tiles the reference lights.
    pub fn lit_tiles(&self) -> usize {
        self.lit.iter().filter(|&&b| b).count()
    }

    /// Tiles in all.
    pub fn tiles(&self) -> usize {
        self.tiles.len()
    }

    /// The fraction of lit tiles where `film` is below `missed` × the
    /// reference: regions a run left black or badly under-estimated.
    pub fn missed(&self, film: &Film) -> f64 {
        let est = self.tile_means(&film.luminance_image());
        let missed = est
            .iter()
            .zip(&self.tiles)
            .zip(&self.lit)
            .filter(|((e, r), lit)| **lit && **e < self.regions.missed * **r)
            .count();
        missed as f64 / self.lit_tiles().max(1) as f64
    }

    /// Mean reference luminance over the camera room.
    pub fn room_mean(&self) -> f64 {
        let n = self.room.iter().filter(|&&b| b).count().max(1) as f64;
        self.y
            .iter()
            .zip(&self.room)
            .filter(|p| *p.1)
            .map(|p| p.0)
            .sum::<f64>()
            / n
    }

    /// Share of `Σ R²` held by the brightest 1% of pixels.
    pub fn brightest_share(&self) -> f64 {
        let mut y2: Vec<f64> = self.y.iter().map(|v| v * v).collect();
        y2.sort_by(f64::total_cmp);
        let top: f64 = y2[y2.len() * 99 / 100..].iter().sum();
        top / self.sum_whole
    }
}
