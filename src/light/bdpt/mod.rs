//! Bidirectional path tracing with multiple importance sampling (Veach
//! 1997, ch. 10; Lafortune & Willems 1993): slides 58–59's sampler, and the
//! path function PSSMLT mutates in [`super::pssmlt`]'s bidirectional form.
//!
//! One sample is a camera subpath `z₀ z₁ …` (the pinhole, then the hits of
//! its ray through a film point) and a light subpath `y₀ y₁ …` (a point on
//! the light, then its cosine-weighted emission's hits), and every way of
//! joining them: strategy `(s, t)` uses `s` light and `t` camera vertices,
//! a path of `s + t − 2` interior vertices ([`subpath`] makes the walks,
//! [`connect`] the contributions and weights):
//! - `s = 0`: the camera walk itself hits the light's front;
//! - `s ≥ 1, t ≥ 2`: `y_{s−1}` and `z_{t−1}` joined by a shadow ray (`s = 1`
//!   is next-event estimation with the light walk's `y₀`);
//! - `t = 1`: `y_{s−1}` seen from the pinhole, splatted where it projects
//!   onto the film (light tracing);
//! - `t = 0` is impossible: a pinhole is never hit.
//!
//! Each contribution is weighted by the power heuristic (β = 2) over every
//! strategy that could have made the same path, so the weights of one path
//! sum to 1 and the sum of all strategies is unbiased. The paths are those
//! of the path tracer ([`super::path`]): at most [`MAX_DEPTH`] interior
//! diffuse vertices, Russian roulette on each walk from its 4th vertex,
//! so the two estimate the same image.
//!
//! # Coordinates of u
//! Two streams, interleaved in primary sample space (`u_{2k}` the camera's
//! k-th, `u_{2k+1}` the light's), so a coordinate's index means the same
//! thing whatever the other walk did:
//! - camera: the film point (2), then per interior vertex a direction (2)
//!   and roulette (1);
//! - light: the point on the light (2), its direction (2), then per interior
//!   vertex a direction (2) and roulette (1).

pub mod connect;
pub mod primary;
pub mod render;
pub mod subpath;

use crate::render::geometry::Vec3;
use crate::render::luminance;
use crate::render::sampling::{Coords, Fresh};

use super::path::MAX_VERTICES;
use crate::render::QuadScene;
use connect::{Landing, contribution, densities, power_weight};
use subpath::{camera_subpath, light_subpath};

pub use render::{bdpt_curve, render_bdpt};

/// Interior vertices a path may have: the path tracer's cap.
pub const MAX_DEPTH: usize = MAX_VERTICES;

/// How the strategies' contributions are combined.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Weighting {
    /// The power heuristic over every strategy: the estimator.
    #[default]
    Power,
    /// Strategy `(s, t)` alone, unweighted: unbiased for the light carried
    /// by paths of `s + t − 2` interior vertices (tests).
    Only { s: usize, t: usize },
}

/// Deliberate mistakes, kept so that tests can watch them be rejected.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Flaw {
    #[default]
    None,
    /// The light end's cosine left out of the connection's geometry term.
    MissingCosine,
    /// The connection's reverse density at the camera end left per solid
    /// angle instead of converted to area (the weights then no longer sum to 1).
    SolidAngleDensity,
}

/// A bidirectional sampler's settings; [`Default`] is the estimator.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Bdpt {
    pub weighting: Weighting,
    pub flaw: Flaw,
}

/// What one bidirectional sample carries to the film besides its light
/// tracing splats.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BdptValue {
    /// The camera subpath's film point, in pixels.
    pub film: (f64, f64),
    /// The weighted sum of the strategies with `t ≥ 2`, splatted at `film`.
    pub camera: Vec3,
    /// Luminance of everything the sample splats (`camera` and every `t = 1`
    /// splat): the contribution PSSMLT over BDPT targets.
    pub y: f64,
}

/// The two coordinate streams of one sample.
pub trait Streams {
    /// The next coordinate of stream [`CAMERA`] or [`LIGHT`].
    fn next(&mut self, stream: usize) -> f64;
}

/// The camera walk's stream.
pub const CAMERA: usize = 0;
/// The light walk's stream.
pub const LIGHT: usize = 1;

/// Every coordinate of both streams fresh from the generator.
impl Streams for Fresh<'_> {
    #[inline(always)]
    fn next(&mut self, _: usize) -> f64 {
        Coords::next(self)
    }
}

/// One stream of a [`Streams`], as the walks read it.
struct Stream<'a, S>(&'a mut S, usize);

impl<S: Streams> Coords for Stream<'_, S> {
    #[inline(always)]
    fn next(&mut self) -> f64 {
        self.0.next(self.1)
    }
}

/// One sample: the camera walk, then the light walk (so two cursors into
/// one store never interleave), every strategy weighted as `bdpt` says;
/// `t = 1` contributions go to `splat(u, v, rgb)`.
#[inline]
pub fn sample<S: Streams>(
    scene: &QuadScene,
    bdpt: Bdpt,
    coords: &mut S,
    mut splat: impl FnMut(f64, f64, Vec3),
) -> BdptValue {
    let (film, cam) = camera_subpath(scene, &mut Stream(coords, CAMERA));
    let lit = light_subpath(scene, &mut Stream(coords, LIGHT));
    let mut sum = Vec3::ZERO;
    let mut y = 0.0;
    for t in 1..=cam.len {
        for s in 0..=lit.len {
            let n = s + t;
            if n < 2 || n - 2 > MAX_DEPTH {
                continue;
            }
            if let Weighting::Only { s: s0, t: t0 } = bdpt.weighting
                && (s, t) != (s0, t0)
            {
                continue;
            }
            let Some(k) = contribution(scene, &lit, &cam, s, t, bdpt.flaw) else {
                continue;
            };
            let w = match bdpt.weighting {
                Weighting::Power => {
                    let (pl, pe) = densities(scene, &lit, &cam, s, t, bdpt.flaw);
                    power_weight(&pl, &pe, s, t)
                }
                Weighting::Only { .. } => 1.0,
            };
            if w <= 0.0 {
                continue;
            }
            let c = k.c * w;
            y += luminance(c);
            match k.landing {
                Landing::Camera => sum += c,
                Landing::Film(u, v) => splat(u, v, c),
            }
        }
    }
    BdptValue {
        film,
        camera: sum,
        y,
    }
}
