//! Start-up without bias: `n` stratified candidates `x_i` (density `p =
//! 1/|Ω|`), weights `w_i = Y(x_i) / p`, each chain's start drawn ∝ `w_i`, and
//! every contribution weighted by `w̄ = (1/n) Σ w_i = b̂`, the standard Monte
//! Carlo estimate of `b = ∫_Ω Y dΩ`.

use rayon::prelude::*;

use crate::render::{Scene, for_each_row_sample, luminance};
use crate::rng::{Generator, uniform};

use super::state::{Shaded, Uvt};

/// The candidates, their cumulative weights, and `b̂`.
#[derive(Clone, Debug)]
pub struct StartUp {
    pub b: f64,
    /// Camera samples spent.
    pub samples: u64,
    candidates: Vec<Shaded>,
    /// Cumulative weights of `candidates` (those with `Y > 0`).
    cdf: Vec<f64>,
}

impl StartUp {
    /// `spp` candidates per pixel, drawn like the stratified renderer's
    /// samples (rows in parallel, deterministic for any thread count).
    pub fn stratified(scene: &Scene, spp: usize, seed: u64) -> StartUp {
        let (w, h) = (scene.width(), scene.height());
        let rows: Vec<(f64, Vec<Shaded>)> = (0..h)
            .into_par_iter()
            .map(|k| {
                let mut sum = 0.0;
                let mut lit = Vec::new();
                for_each_row_sample(w, k, spp, seed, |u, v, t| {
                    let s = Shaded::trace(scene, Uvt { u, v, t });
                    let y = luminance(s.l);
                    sum += y;
                    if y > 0.0 {
                        lit.push(s);
                    }
                });
                (sum, lit)
            })
            .collect();
        let n = (w * h * spp) as u64;
        let omega = (w * h) as f64;
        let mut total = 0.0;
        let mut candidates = Vec::new();
        let mut cdf = Vec::new();
        let mut acc = 0.0;
        for (sum, lit) in rows {
            total += sum;
            for s in lit {
                acc += luminance(s.l);
                cdf.push(acc);
                candidates.push(s);
            }
        }
        StartUp {
            b: omega * total / n as f64,
            samples: n,
            candidates,
            cdf,
        }
    }

    /// A start state drawn ∝ `w_i`; the image centre at `t = ½` when every
    /// candidate was black (b̂ = 0: the image is black whatever the chain does).
    pub fn draw(&self, scene: &Scene, rng: &mut Generator) -> Shaded {
        match self.cdf.last() {
            Some(&total) if total > 0.0 => {
                let target = uniform(rng) * total;
                let i = self.cdf.partition_point(|&c| c <= target);
                self.candidates[i.min(self.candidates.len() - 1)]
            }
            _ => Shaded::trace(
                scene,
                Uvt {
                    u: scene.width() as f64 * 0.5,
                    v: scene.height() as f64 * 0.5,
                    t: 0.5,
                },
            ),
        }
    }
}
