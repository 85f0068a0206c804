//! How far an image is from the truth, and where: the two error metrics,
//! the regions a run left dark, and where the light of a view lies.
//!
//! Both methods compared are unbiased for the same image, so each one's
//! mean squared error is its variance, measured from its spread across
//! independent runs ([`metro::light::spread`]): no reference enters the
//! error. What normalises the errors is the **pooled mean** `P` of every
//! run of both methods at its last checkpoint (the best estimate of the
//! image the runs hold); it is the same for both methods, so it cancels in
//! every ratio. With `Y` a run's luminance, over the pixels `j` of the
//! camera room (pixels all of whose sub-pixel rays see the camera room):
//!
//! - **room** (primary): the camera room's relative MSE,
//!   `Σ_j Var Y_j / Σ_j P_j²`: the noise energy of the part of the picture
//!   the slide is about, relative to its light;
//! - **pixel** (secondary): `mean_j Var Y_j / (P_j² + ε²)`, each pixel's
//!   relative error weighted alike, with `ε` = `pixel_floor` × the room's
//!   mean `P`: an error in a pixel darker than that counts as an absolute
//!   error at that brightness, as noise in a near-black pixel reads on a
//!   screen. Without the floor, the darkest quarter of the room decides it.
//!
//! The figures' error maps are the one place a reference is needed: there
//! it is the pooled mean of the runs not shown, and its own error (from the
//! same spreads) is reported beside the maps.

use serde::{Deserialize, Serialize};

/// The two metrics, in the order tables and figures show them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Metric {
    /// The camera room's relative MSE (the primary metric).
    Room,
    /// Per-pixel relative MSE with the floor ε (the secondary metric).
    Pixel,
}

impl Metric {
    pub const ALL: [Metric; 2] = [Metric::Room, Metric::Pixel];

    pub fn key(self) -> &'static str {
        match self {
            Metric::Room => "room",
            Metric::Pixel => "pixel",
        }
    }

    pub fn label(self) -> &'static str {
        match self {
            Metric::Room => "camera room, relative MSE",
            Metric::Pixel => "camera room, per-pixel relative MSE (floor ε)",
        }
    }
}

/// The pooled image of a setting and what the metrics derive from it.
#[derive(Debug, Clone)]
pub struct Pooled {
    /// Luminance of the pooled mean, per pixel.
    pub y: Vec<f64>,
    /// Pixels that see only the camera room.
    pub room: Vec<bool>,
    /// `ε` of the per-pixel metric.
    pub eps: f64,
}

impl Pooled {
    /// `finals`: each unbiased run's luminance at its last checkpoint.
    pub fn new(finals: &[&Vec<f64>], room: Vec<bool>, floor: f64) -> Pooled {
        let n = finals.len().max(1) as f64;
        let px = room.len();
        let mut y = vec![0.0; px];
        for f in finals {
            for (a, b) in y.iter_mut().zip(f.iter()) {
                *a += b / n;
            }
        }
        let mut p = Pooled { y, room, eps: 0.0 };
        p.eps = floor * p.room_mean();
        p
    }

    pub fn room_pixels(&self) -> usize {
        self.room.iter().filter(|&&b| b).count()
    }

    /// Mean pooled luminance over the camera room.
    pub fn room_mean(&self) -> f64 {
        self.room_sum() / self.room_pixels().max(1) as f64
    }

    fn room_sum(&self) -> f64 {
        self.y
            .iter()
            .zip(&self.room)
            .filter(|p| *p.1)
            .map(|p| p.0)
            .sum()
    }

    /// The camera room's share of the image's ΣY: how much of PSSMLT's
    /// work (which goes where the light is) lands in the camera room.
    pub fn room_share(&self) -> f64 {
        self.room_sum() / self.y.iter().sum::<f64>()
    }

    /// Share of `Σ Y²` held by the brightest 1% of pixels.
    pub fn brightest_share(&self) -> f64 {
        let mut y2: Vec<f64> = self.y.iter().map(|v| v * v).collect();
        y2.sort_by(f64::total_cmp);
        let top: f64 = y2[y2.len() * 99 / 100..].iter().sum();
        top / y2.iter().sum::<f64>()
    }

    /// Pixel weights `w_j` of `metric`: `Σ_j w_j (Y_j − Z_j)²` is its error.
    pub fn weights(&self, metric: Metric) -> Vec<f64> {
        match metric {
            Metric::Room => {
                let s: f64 = self
                    .y
                    .iter()
                    .zip(&self.room)
                    .filter(|p| *p.1)
                    .map(|p| p.0 * p.0)
                    .sum();
                self.room
                    .iter()
                    .map(|&b| if b { 1.0 / s } else { 0.0 })
                    .collect()
            }
            Metric::Pixel => {
                let n = self.room_pixels().max(1) as f64;
                let e2 = self.eps * self.eps;
                self.y
                    .iter()
                    .zip(&self.room)
                    .map(|(&p, &b)| if b { 1.0 / ((p * p + e2) * n) } else { 0.0 })
                    .collect()
            }
        }
    }
}

/// `Σ_j w_j (a_j − b_j)²`.
pub fn weighted_sq(a: &[f64], b: &[f64], w: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .zip(w)
        .map(|((x, y), w)| w * (x - y) * (x - y))
        .sum()
}

/// How regions are cut and judged (slide 57's ergodicity).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Regions {
    /// Tiles across; rows keep them about square.
    pub columns: usize,
    /// A tile is lit when its reference luminance ≥ `lit` × the image mean.
    pub lit: f64,
    /// A run misses a lit tile when its estimate < `missed` × the reference's.
    pub missed: f64,
}

/// The tiles of a film and which of them a reference lights.
#[derive(Debug, Clone)]
pub struct Tiles {
    regions: Regions,
    width: usize,
    height: usize,
    rows: usize,
    reference: Vec<f64>,
    lit: Vec<bool>,
}

impl Tiles {
    /// From the reference's luminance (path tracing's runs pooled: unbiased,
    /// and independent of the PSSMLT runs judged against it).
    pub fn new(reference: &[f64], width: usize, height: usize, regions: Regions) -> Tiles {
        let rows = (regions.columns * height).div_ceil(width).max(1);
        let mut t = Tiles {
            regions,
            width,
            height,
            rows,
            reference: Vec::new(),
            lit: Vec::new(),
        };
        t.reference = t.means(reference);
        let mean = reference.iter().sum::<f64>() / reference.len().max(1) as f64;
        t.lit = t
            .reference
            .iter()
            .map(|&v| v >= regions.lit * mean)
            .collect();
        t
    }

    fn means(&self, y: &[f64]) -> Vec<f64> {
        let cols = self.regions.columns;
        let mut sum = vec![0.0; cols * self.rows];
        let mut count = vec![0usize; cols * self.rows];
        for k in 0..self.height {
            for i in 0..self.width {
                let t = (k * self.rows / self.height) * cols + i * cols / self.width;
                sum[t] += y[k * self.width + i];
                count[t] += 1;
            }
        }
        sum.iter()
            .zip(&count)
            .map(|(s, &c)| s / c.max(1) as f64)
            .collect()
    }

    pub fn count(&self) -> usize {
        self.reference.len()
    }

    pub fn lit(&self) -> usize {
        self.lit.iter().filter(|&&b| b).count()
    }

    /// The fraction of lit tiles where `y` is below `missed` × the
    /// reference: regions a run left black or badly under-estimated.
    pub fn missed(&self, y: &[f64]) -> f64 {
        let est = self.means(y);
        let missed = est
            .iter()
            .zip(&self.reference)
            .zip(&self.lit)
            .filter(|((e, r), lit)| **lit && **e < self.regions.missed * **r)
            .count();
        missed as f64 / self.lit().max(1) as f64
    }
}
