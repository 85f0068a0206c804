//! Primary sample space Metropolis light transport (Kelemen et al. 2002,
//! slides 55–57) on the engine's one loop.
//!
//! The state is a point u of primary sample space with its traced path
//! ([`PathSample`]: u, film point and contribution `F(u)`, traced once
//! when proposed). The chain samples `u ∝ I(u) = Y(F(u))`, the luminance of
//! the path's contribution, and every pixel is estimated from the same
//! chains (slide 40 with slide 56's integrand):
//!
//! `I_j ≈ (b / N) Σ_i h_j(film(u_i)) · F(u_i) / I(u_i)`, `b = W·H·∫ I(u) du`,
//!
//! the sum over the expected-values pairs of slide 15 (x with `1 − a`, x'
//! with `a`) of all `N` mutations. `b` (in film-pixel units, as in
//! [`crate::image_mlt`]) is estimated by a bootstrap of uniform paths (pbrt's
//! 100 000), and the same paths are slide 37's start-up candidates: each
//! chain starts at a bootstrap path drawn ∝ `w_i = I(u_i)` (the density of
//! uniform u is 1) and its contributions are weighted by `w̄ = b̂ / (W·H)`,
//! unbiased for any chain length, so there are no dummy iterations.

use rayon::prelude::*;
use serde::Serialize;
use std::time::Instant;

use crate::curve::{ErrorPoint, since};
use crate::engine::{Acceptance, Chain, Kinds, Mutation, Proposal, Target};
use crate::error::{Error, Result, ensure};
use crate::render::geometry::Vec3;
use crate::render::sampling::Lazy;
pub use crate::render::splatting::Splat;
use crate::render::splatting::{Splattable, run_to_marks};
use crate::render::{Film, Filter};
use crate::rng::{Generator, derive_seed, stream, uniform};

use super::mutation::Kelemen;
pub use super::mutation::{P_LARGE, S1, S2};
use super::path::{Lighting, trace};
use crate::render::QuadScene;

/// Bootstrap paths estimating `b` and proposing the start states (pbrt's
/// `bootstrapsamples`).
pub const BOOTSTRAP: usize = 100_000;
/// Independent chains, each with its own film (`W·H·24` bytes each).
pub const CHAINS: usize = 32;

/// Everything [`render_pssmlt`] takes besides the scene, the checkpoints and
/// the seed; [`Default`] is Kelemen's / pbrt's settings.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct PssmltParams {
    /// Smallest small-step size `s1` (unit-cube units). Default 1/1024.
    pub s1: f64,
    /// Largest small-step size `s2`. Default 1/64.
    pub s2: f64,
    /// Probability of a large step. Default 0.3.
    pub p_large: f64,
    /// Uniform paths of the bootstrap (b̂ and start candidates). Default 100 000.
    pub bootstrap: usize,
    /// Chains, each with its own film, summed in index order (so the image
    /// does not depend on the thread count). Default 32.
    pub chains: usize,
    /// How paths count direct light. Default next-event estimation.
    #[serde(skip)]
    pub lighting: Lighting,
    /// Pixel filter `h_j`. Default tent of radius 1 pixel.
    #[serde(skip)]
    pub filter: Filter,
}

impl Default for PssmltParams {
    fn default() -> PssmltParams {
        PssmltParams {
            s1: S1,
            s2: S2,
            p_large: P_LARGE,
            bootstrap: BOOTSTRAP,
            chains: CHAINS,
            lighting: Lighting::NextEvent,
            filter: Filter::Tent { radius: 1.0 },
        }
    }
}

impl PssmltParams {
    /// The mutation these parameters describe (checks `s1`, `s2`, `p_large`).
    pub fn mutation(&self) -> Result<Kelemen> {
        Kelemen::new(self.s1, self.s2, self.p_large)
    }
}

/// The chain's state: the prefix u, and its path's film point and
/// contribution (deterministic functions of u, cached so each state is
/// traced once).
#[derive(Clone, Debug, PartialEq)]
pub struct PathSample {
    pub u: Vec<f64>,
    pub film: (f64, f64),
    pub l: Vec3,
    /// `I(u) = Y(F(u))`.
    pub y: f64,
}

impl PathSample {
    /// Trace u, creating the coordinates the path reads beyond `u.len()`
    /// from `rng`, and keep only those the path read: the rest are
    /// independent uniforms under the target whatever the chain did before,
    /// so dropping them is an exact Gibbs refresh of the unread tail.
    #[inline]
    pub fn trace(
        scene: &QuadScene,
        lighting: Lighting,
        mut u: Vec<f64>,
        rng: &mut Generator,
    ) -> Self {
        let mut c = Lazy {
            u: &mut u,
            rng,
            k: 0,
        };
        let p = trace(scene, lighting, &mut c);
        u.truncate(p.dims);
        PathSample {
            u,
            film: p.film,
            l: p.l,
            y: p.luminance(),
        }
    }
}

/// A path function of primary sample space that the chains sample: a
/// prefix u in, its traced state out. Path tracing's camera paths
/// ([`CameraPaths`]) and bidirectional samples
/// ([`crate::light::bdpt::primary::Bidirectional`]) are the two.
pub trait PathSpace: Sync {
    type State: Splattable + Clone + std::fmt::Debug + Send;
    fn scene(&self) -> &QuadScene;
    /// Trace prefix `u`, creating the coordinates the path reads beyond it
    /// from `rng`, and keep only those the path read (an exact Gibbs
    /// refresh of the unread tail, as [`PathSample::trace`]).
    fn trace(&self, u: Vec<f64>, rng: &mut Generator) -> Self::State;
    /// The state's prefix u, which the mutations move.
    fn prefix(s: &Self::State) -> &Vec<f64>;
}

/// Path tracing's camera paths of u ([`trace`]): slide 56's PSSMLT.
#[derive(Clone, Copy, Debug)]
pub struct CameraPaths<'s> {
    pub scene: &'s QuadScene,
    pub lighting: Lighting,
}

impl PathSpace for CameraPaths<'_> {
    type State = PathSample;
    fn scene(&self) -> &QuadScene {
        self.scene
    }
    #[inline]
    fn trace(&self, u: Vec<f64>, rng: &mut Generator) -> PathSample {
        PathSample::trace(self.scene, self.lighting, u, rng)
    }
    #[inline(always)]
    fn prefix(s: &PathSample) -> &Vec<f64> {
        &s.u
    }
}

/// The target `I(u)`, the luminance of the cached contribution.
#[derive(Clone, Copy, Debug, Default)]
pub struct PathLuminance;

impl<S: Splattable> Target<S> for PathLuminance {
    #[inline(always)]
    fn f(&self, s: &S) -> f64 {
        s.target_value()
    }
}

/// Lifts a mutation of u to the traced state: the proposal is traced once,
/// here, its new coordinates drawn from the chain's generator.
#[derive(Debug)]
pub struct Traced<'s, P, M> {
    pub space: &'s P,
    pub m: M,
}

impl<P: PathSpace, M: Mutation<Vec<f64>>> Mutation<P::State> for Traced<'_, P, M> {
    #[inline]
    fn propose(&self, s: &P::State, rng: &mut Generator) -> Proposal<P::State> {
        let p = self.m.propose(P::prefix(s), rng);
        Proposal {
            state: self.space.trace(p.state, rng),
            kind: p.kind,
        }
    }
    fn ln_density(&self, a: &P::State, b: &P::State) -> f64 {
        self.m.ln_density(P::prefix(a), P::prefix(b))
    }
    fn is_symmetric(&self) -> bool {
        self.m.is_symmetric()
    }
    #[inline(always)]
    fn observe(&mut self, kind: usize, accepted: bool) {
        self.m.observe(kind, accepted);
    }
    fn kinds(&self) -> Kinds {
        self.m.kinds()
    }
}

/// PSSMLT targets `I(u) = Y(F(u))`, splatted where the path's film point lands.
impl Splattable for PathSample {
    #[inline(always)]
    fn target_value(&self) -> f64 {
        self.y
    }
    #[inline(always)]
    fn splat(&self, film: &mut Film, weight: f64) {
        film.splat(self.film.0, self.film.1, self.l, weight);
    }
}

/// The bootstrap: `n` uniform paths, path `i` traced from
/// `stream(seed, i)`, giving `b̂ = W·H·(1/n) Σ I(u_i)` and slide 37's start
/// candidates. Only the cumulative weights are kept; a chosen candidate is
/// traced again from its stream (the very same path, as pbrt does).
#[derive(Clone, Debug)]
pub struct Bootstrap {
    pub b: f64,
    /// Camera samples spent.
    pub paths: u64,
    /// Bootstrap paths with `I > 0`.
    pub nonzero: u64,
    seed: u64,
    cdf: Vec<f64>,
}

impl Bootstrap {
    /// Trace `n ≥ 1` uniform paths of `space` in parallel (deterministic
    /// for any thread count: each path has its own stream, sums are in
    /// index order).
    pub fn new<P: PathSpace>(space: &P, n: usize, seed: u64) -> Bootstrap {
        assert!(n > 0, "the bootstrap needs at least one path");
        let y: Vec<f64> = (0..n)
            .into_par_iter()
            .map(|i| {
                space
                    .trace(Vec::new(), &mut stream(seed, i as u64))
                    .target_value()
            })
            .collect();
        let mut cdf = Vec::with_capacity(n);
        let mut acc = 0.0;
        for &yi in &y {
            acc += yi;
            cdf.push(acc);
        }
        let scene = space.scene();
        let px = (scene.width() * scene.height()) as f64;
        Bootstrap {
            b: px * acc / n as f64,
            paths: n as u64,
            nonzero: y.iter().filter(|&&yi| yi > 0.0).count() as u64,
            seed,
            cdf,
        }
    }

    /// Bootstrap path `i` traced again.
    pub fn path<P: PathSpace>(&self, space: &P, i: usize) -> P::State {
        space.trace(Vec::new(), &mut stream(self.seed, i as u64))
    }

    /// A start state drawn ∝ `I(u_i)`; path 0 when every path was black
    /// (b̂ = 0: the image is black whatever the chain does).
    pub fn draw<P: PathSpace>(&self, space: &P, rng: &mut Generator) -> P::State {
        let total = *self.cdf.last().expect("non-empty bootstrap");
        if total <= 0.0 {
            return self.path(space, 0);
        }
        let target = uniform(rng) * total;
        let i = self.cdf.partition_point(|&c| c <= target);
        self.path(space, i.min(self.cdf.len() - 1))
    }
}

/// What a PSSMLT render produced.
#[derive(Clone, Debug)]
pub struct PssmltRun<R> {
    /// The image at the last checkpoint.
    pub film: Film,
    pub b: f64,
    pub bootstrap_paths: u64,
    /// Mutations of all chains (one camera sample each).
    pub steps: u64,
    pub acceptance: Acceptance,
    pub kinds: Vec<String>,
    /// At each checkpoint: `steps` = total camera samples (bootstrap +
    /// mutations), `seconds` = wall-clock time of the sampling so far
    /// (bootstrap included, image assembly and `measure` excluded), `error`
    /// unused (0); and what `measure` returned.
    pub points: Vec<(ErrorPoint, R)>,
}

/// Render `scene` by PSSMLT over path tracing, stopping at each entry of
/// `samples` (total camera samples, bootstrap included, ascending; each
/// rounded down to a whole number of mutations per chain) to `measure` the
/// image so far.
pub fn render_pssmlt<R, E: FnMut(&Film) -> R>(
    scene: &QuadScene,
    params: &PssmltParams,
    samples: &[u64],
    seed: u64,
    measure: E,
) -> Result<PssmltRun<R>> {
    let space = CameraPaths {
        scene,
        lighting: params.lighting,
    };
    render_pssmlt_in(&space, params, samples, seed, measure)
}

/// PSSMLT over any path function of primary sample space (`params.lighting`
/// is [`CameraPaths`]' own and unused here).
pub fn render_pssmlt_in<P: PathSpace, R, E: FnMut(&Film) -> R>(
    space: &P,
    params: &PssmltParams,
    samples: &[u64],
    seed: u64,
    measure: E,
) -> Result<PssmltRun<R>> {
    let mutation = params.mutation()?;
    let k = params.chains;
    ensure(k >= 1, || "chains must be >= 1".into())?;
    ensure(params.bootstrap >= 1, || "bootstrap must be >= 1".into())?;
    if samples.is_empty() || samples.windows(2).any(|w| w[0] > w[1]) {
        return Err(Error::bad("checkpoints must be a non-empty ascending list"));
    }
    let scene = space.scene();
    let (w, h) = (scene.width(), scene.height());
    let clock = Instant::now();
    let start = Bootstrap::new(space, params.bootstrap, derive_seed(seed, 0));
    let chain_seed = derive_seed(seed, 1);
    let mut chains = (0..k)
        .into_par_iter()
        .map(|c| {
            let mut rng = stream(chain_seed, c as u64);
            let x0 = start.draw(space, &mut rng);
            let traced = Traced { space, m: mutation };
            let chain = Chain::new(&PathLuminance, traced, x0, rng)?;
            Ok((
                chain,
                Splat {
                    film: Film::new(w, h, params.filter),
                },
            ))
        })
        .collect::<Result<Vec<_>>>()?;
    let seconds = since(clock);
    let kinds = mutation.kinds().to_strings();
    let done = run_to_marks(
        &mut chains,
        (start.paths, start.b),
        &Film::new(w, h, params.filter),
        samples,
        seconds,
        measure,
    )?;
    Ok(PssmltRun {
        film: done.film,
        b: start.b,
        bootstrap_paths: start.paths,
        steps: done.steps,
        acceptance: done.acceptance,
        kinds,
        points: done.points,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::sampling::Fresh;

    #[test]
    fn a_drawn_start_is_a_bootstrap_path_traced_again() {
        let scene = QuadScene::tiny();
        let space = CameraPaths {
            scene: &scene,
            lighting: Lighting::NextEvent,
        };
        let b = Bootstrap::new(&space, 500, 9);
        let mut rng = stream(1, 0);
        for _ in 0..20 {
            let s = b.draw(&space, &mut rng);
            assert!(s.y > 0.0);
            // Its coordinates are the first ones of some path's stream.
            let i = (0..500)
                .find(|&i| b.path(&space, i) == s)
                .expect("a bootstrap path");
            let mut r = stream(9, i as u64);
            let fresh = trace(&scene, Lighting::NextEvent, &mut Fresh(&mut r));
            assert_eq!((fresh.film, fresh.l, fresh.dims), (s.film, s.l, s.u.len()));
        }
        assert!(PssmltParams::default().mutation().is_ok());
        let bad = PssmltParams {
            p_large: 1.5,
            ..PssmltParams::default()
        };
        assert!(bad.mutation().is_err());
    }
}
