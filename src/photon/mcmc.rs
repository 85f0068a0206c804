//! Hachisuka & Jensen 2011 (slides 68–69): a Markov chain on the binary
//! visibility V(u), coupled by replica exchange to a uniform chain, with the
//! mutation size adapted to the acceptance rate; and the baseline, uniform
//! photon tracing.
//!
//! # Why this is its own loop and not [`crate::engine::Chain::run`]
//! Each iteration of the paper first draws a fresh uniform u_I (the uniform
//! chain, whose samples also estimate V_c) and, if V(u_I) = 1, the
//! visibility chain *jumps* to it (the replica-exchange swap, whose
//! acceptance reduces to V(u_I)); only otherwise does it mutate. That is two
//! interleaved chains and a V_c counter, not one Metropolis step, and the
//! recorder needs the photons of the *current* path (computed when it was
//! proposed), not a weighted pair of states. So the loop is written out here
//! and reuses the engine's pieces: the mutation is an engine [`Mutation`]
//! (its `observe` does the adaptation, so it also runs in `Chain::run` — the
//! adaptation test does that), [`Acceptance`] counts, and the runs go through
//! [`crate::engine::run_parallel`].

use std::time::Instant;

use crate::engine::{Acceptance, Mutation, Proposal};
use crate::error::{Error, Result};
use crate::render::geometry::Vec3;
use crate::rng::Rng;
use crate::stats::{ErrorPoint, Trace};

/// Values kept of the chain's autocorrelation trace (thinned beyond).
const TRACE_CAPACITY: usize = 1 << 19;

use super::grid::MeasurementGrid;
use super::scene::PhotonScene;
use super::tracer::{Fresh, Lazy, MAX_DIM, PathInfo, trace};

/// The target acceptance of Hachisuka & Jensen (from Roberts et al.'s 0.234).
pub const TARGET_ACCEPTANCE: f64 = 0.234;
/// The mutation size starts here.
pub const THETA_START: f64 = 1.0;
/// θ is kept above this floor (a θ of 0 would never move).
pub const THETA_FLOOR: f64 = 1e-5;

/// Coordinates wrap onto [0, 1) (never exactly 1.0) as on a circle.
pub use crate::mutations::wrap01;

/// How θ evolves.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Theta {
    Fixed(f64),
    /// θ ← max(floor, θ + (A − target)/i) after the i-th mutation, A the
    /// cumulative acceptance rate so far.
    Adaptive {
        target: f64,
        floor: f64,
    },
}

/// Every coordinate moves by Δ = ±ξ^(1/θ + 1), wrapped into [0, 1).
/// Symmetric (Δ and −Δ are equally likely, and wrapping is a translation on
/// the torus). The mean |Δ| is 1/(1/θ + 2) ≈ θ for small θ.
#[derive(Clone, Debug, PartialEq)]
pub struct PrimaryMutation {
    pub theta: f64,
    pub rule: Theta,
    pub mutations: u64,
    pub accepted: u64,
}

impl PrimaryMutation {
    pub fn new(rule: Theta) -> PrimaryMutation {
        let theta = match rule {
            Theta::Fixed(t) => t,
            Theta::Adaptive { .. } => THETA_START,
        };
        PrimaryMutation {
            theta,
            rule,
            mutations: 0,
            accepted: 0,
        }
    }
    pub fn adaptive() -> PrimaryMutation {
        PrimaryMutation::new(Theta::Adaptive {
            target: TARGET_ACCEPTANCE,
            floor: THETA_FLOOR,
        })
    }

    /// Cumulative acceptance rate A of the mutations so far (0 before any).
    pub fn acceptance(&self) -> f64 {
        if self.mutations == 0 {
            0.0
        } else {
            self.accepted as f64 / self.mutations as f64
        }
    }

    /// One coordinate's move.
    #[inline(always)]
    pub fn move_coordinate(&self, x: f64, rng: &mut Rng) -> f64 {
        use rand::Rng as _;
        let bits = rng.next_u64();
        let xi = (bits >> 11) as f64 * (1.0 / (1u64 << 53) as f64);
        let delta = xi.powf(1.0 / self.theta + 1.0);
        wrap01(if bits & 1 == 0 { x + delta } else { x - delta })
    }

    /// Mutate every coordinate of `x` into `out` (reused, no allocation once
    /// it has grown to the path's dimension).
    #[inline]
    pub fn mutate_into(&self, x: &[f64], out: &mut Vec<f64>, rng: &mut Rng) {
        out.clear();
        out.extend(x.iter().map(|&c| self.move_coordinate(c, rng)));
    }

    /// The adaptation step, after each mutation's accept decision.
    #[inline]
    pub fn update(&mut self, accepted: bool) {
        self.mutations += 1;
        self.accepted += accepted as u64;
        if let Theta::Adaptive { target, floor } = self.rule {
            let a = self.accepted as f64 / self.mutations as f64;
            self.theta = (self.theta + (a - target) / self.mutations as f64).max(floor);
        }
    }
}

impl Mutation<Vec<f64>> for PrimaryMutation {
    const SYMMETRIC: bool = true;
    fn propose(&self, x: &Vec<f64>, rng: &mut Rng) -> Proposal<Vec<f64>> {
        let mut y = Vec::with_capacity(x.len());
        self.mutate_into(x, &mut y, rng);
        Proposal { state: y, kind: 0 }
    }
    fn observe(&mut self, _kind: usize, accepted: bool) {
        self.update(accepted);
    }
    fn kind_names(&self) -> Vec<String> {
        vec!["primary-sample mutation".into()]
    }
}

/// One contribution of a path: measurement point and radiance.
pub type Contribution = (u32, Vec3);

/// A point u with the contributions of its path, computed when traced.
#[derive(Clone, Debug, Default)]
struct Path {
    u: Vec<f64>,
    contribs: Vec<Contribution>,
    info: PathInfo,
    /// Luminance-weighted mean pixel column and row of the contributions:
    /// where the path's light lands, whose autocorrelation measures how fast
    /// the chain forgets (the total luminance would not: every visible
    /// photon carries about the same flux).
    centroid: (f64, f64),
}

impl Path {
    fn with_capacity() -> Path {
        Path {
            u: Vec::with_capacity(MAX_DIM),
            contribs: Vec::with_capacity(256),
            info: PathInfo::default(),
            centroid: (0.0, 0.0),
        }
    }
    /// Trace the stored u (creating coordinates it lacks) and keep only the
    /// coordinates the path used.
    fn trace(&mut self, scene: &PhotonScene, grid: &MeasurementGrid, rng: &mut Rng) {
        self.contribs.clear();
        let contribs = &mut self.contribs;
        let mut c = Lazy {
            u: &mut self.u,
            rng,
            k: 0,
        };
        self.info = trace(scene, grid, &mut c, |j, v| contribs.push((j, v)));
        self.u.truncate(self.info.dims);
        let (mut w, mut cx, mut cy) = (0.0, 0.0, 0.0);
        for &(j, v) in &self.contribs {
            let (y, px) = (super::lum(v), grid.points[j as usize].pixel);
            w += y;
            cx += y * (px % grid.width) as f64;
            cy += y * (px / grid.width) as f64;
        }
        self.centroid = if w > 0.0 {
            (cx / w, cy / w)
        } else {
            (0.0, 0.0)
        };
    }
}

/// Something whose estimate of the radiance at the measurement points
/// improves as it runs: uniform photon tracing or the visibility chain.
pub trait Estimator {
    /// Run until `n` units of work (paths or iterations) are done in total.
    fn advance_to(&mut self, n: u64) -> Result<()>;
    /// Radiance per measurement point.
    fn estimate(&self) -> Vec<Vec3>;
    /// Work units done so far.
    fn done(&self) -> u64;
}

/// Run to each checkpoint, timing only the estimator's own work (plus
/// `setup_seconds` already spent, e.g. finding a visible start), and evaluate
/// `error` on the estimate there; `at_checkpoint` sees the estimator too.
pub fn error_curve<E: Estimator>(
    est: &mut E,
    checkpoints: &[u64],
    setup_seconds: f64,
    mut error: impl FnMut(&[Vec3]) -> f64,
    mut at_checkpoint: impl FnMut(&E, usize),
) -> Result<Vec<ErrorPoint>> {
    let mut seconds = setup_seconds;
    let mut out = Vec::with_capacity(checkpoints.len());
    for (i, &c) in checkpoints.iter().enumerate() {
        let start = Instant::now();
        est.advance_to(c)?;
        seconds += start.elapsed().as_secs_f64();
        out.push(ErrorPoint {
            steps: est.done(),
            seconds,
            error: error(&est.estimate()),
        });
        at_checkpoint(est, i);
    }
    Ok(out)
}

/// Uniform photon tracing: L_j ≈ (1/N) Σ_paths Σ_photons near j.
pub struct Uniform<'s> {
    scene: &'s PhotonScene,
    grid: &'s MeasurementGrid,
    rng: Rng,
    pub sum: Vec<Vec3>,
    pub paths: u64,
    pub visible: u64,
    /// Visible paths that started from light 0.
    pub visible_light0: u64,
    /// Photons that reached a measurement point (and so were recorded).
    pub recorded: u64,
}

impl<'s> Uniform<'s> {
    pub fn new(scene: &'s PhotonScene, grid: &'s MeasurementGrid, rng: Rng) -> Uniform<'s> {
        Uniform {
            scene,
            grid,
            rng,
            sum: vec![Vec3::ZERO; grid.points.len()],
            paths: 0,
            visible: 0,
            visible_light0: 0,
            recorded: 0,
        }
    }
    pub fn run(&mut self, n: u64) {
        let sum = &mut self.sum;
        for _ in 0..n {
            let info = trace(self.scene, self.grid, &mut Fresh(&mut self.rng), |j, v| {
                sum[j as usize] += v
            });
            self.visible += info.visible() as u64;
            self.visible_light0 += (info.visible() && info.light == 0) as u64;
            self.recorded += info.contributing as u64;
        }
        self.paths += n;
    }
    /// V_c ≈ visible / paths.
    pub fn vc(&self) -> f64 {
        self.visible as f64 / self.paths.max(1) as f64
    }
}

impl Estimator for Uniform<'_> {
    fn advance_to(&mut self, n: u64) -> Result<()> {
        self.run(n.saturating_sub(self.paths));
        Ok(())
    }
    fn estimate(&self) -> Vec<Vec3> {
        let k = 1.0 / self.paths.max(1) as f64;
        self.sum.iter().map(|&s| s * k).collect()
    }
    fn done(&self) -> u64 {
        self.paths
    }
}

/// Options of the visibility chain.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ChainConfig {
    pub theta: Theta,
    /// Jump to visible uniform samples (the paper); false = mutations only
    /// (the uniform chain then only counts V_c).
    pub replica_exchange: bool,
    /// Uniform samples tried for a visible start before V_c = 0 is declared.
    pub start_tries: u64,
}

/// Kinds of the [`Acceptance`] counters of [`VisibilityChain::stats`].
pub const KIND_MUTATION: usize = 0;
pub const KIND_SWAP: usize = 1;

/// The adaptive Markov chain photon tracer of Hachisuka & Jensen 2011.
pub struct VisibilityChain<'s> {
    scene: &'s PhotonScene,
    grid: &'s MeasurementGrid,
    config: ChainConfig,
    rng: Rng,
    pub mutation: PrimaryMutation,
    current: Path,
    proposal: Path,
    /// Σ over iterations of the current path's contributions.
    pub sum: Vec<Vec3>,
    pub iterations: u64,
    /// Uniform samples drawn (start search included) and how many were visible.
    pub uniform_samples: u64,
    pub uniform_visible: u64,
    /// Proposed / accepted: kind 0 mutations, kind 1 replica-exchange swaps
    /// (proposed every iteration, accepted iff V(u_I) = 1).
    pub stats: Acceptance,
    /// Photons recorded (current path's contributing deposits, per iteration).
    pub recorded: u64,
    /// Iterations whose current path starts from light 0 (two-slits share).
    pub on_light0: u64,
    /// Iterations whose current path starts from another light than the
    /// previous iteration's.
    pub light_switches: u64,
    last_light: usize,
    /// Where the current path's light lands (pixel column and row), per
    /// iteration (thinned): the smaller ESS of the two is the chain's number
    /// of effectively independent visible paths.
    pub trace: (Trace, Trace),
    /// Seconds spent finding the visible start.
    pub start_seconds: f64,
}

impl<'s> VisibilityChain<'s> {
    /// Step 7 of the algorithm: draw uniform samples until one is visible, at
    /// most `start_tries` of them; none visible is V_c = 0 (bad input: no
    /// photon path reaches a measurement point).
    pub fn new(
        scene: &'s PhotonScene,
        grid: &'s MeasurementGrid,
        config: ChainConfig,
        mut rng: Rng,
    ) -> Result<VisibilityChain<'s>> {
        let start = Instant::now();
        let mut current = Path::with_capacity();
        let mut tries = 0;
        loop {
            if tries == config.start_tries {
                // The counter itself, not the bound, so the message reports
                // what was done (the stability experiment reads it back).
                return Err(Error::bad(format!(
                    "scene `{}`: no photon path reaches a measurement point in {} uniform samples \
                     (V_c = 0, or below ~{:.0e}); open the scene up, enlarge the radius or raise start_tries",
                    scene.name,
                    tries,
                    3.0 / config.start_tries.max(1) as f64
                )));
            }
            current.u.clear();
            current.trace(scene, grid, &mut rng);
            tries += 1;
            if current.info.visible() {
                break;
            }
        }
        let mutation = PrimaryMutation::new(config.theta);
        let last_light = current.info.light;
        Ok(VisibilityChain {
            scene,
            grid,
            config,
            rng,
            mutation,
            current,
            proposal: Path::with_capacity(),
            sum: vec![Vec3::ZERO; grid.points.len()],
            iterations: 0,
            uniform_samples: tries,
            uniform_visible: 1,
            stats: Acceptance::default(),
            recorded: 0,
            on_light0: 0,
            light_switches: 0,
            last_light,
            trace: (Trace::new(TRACE_CAPACITY), Trace::new(TRACE_CAPACITY)),
            start_seconds: start.elapsed().as_secs_f64(),
        })
    }

    /// V_c ≈ (visible uniform samples) / (all uniform samples).
    pub fn vc(&self) -> f64 {
        self.uniform_visible as f64 / self.uniform_samples as f64
    }

    /// Path traces so far (start search, uniform chain and mutations).
    pub fn paths_traced(&self) -> u64 {
        self.uniform_samples + self.mutation.mutations
    }

    /// Effectively independent visible paths: the smaller ESS of the two
    /// centroid traces.
    pub fn effective_paths(&self) -> f64 {
        self.trace.0.ess().min(self.trace.1.ess())
    }

    /// Traced paths that were visible.
    pub fn visible_traced(&self) -> u64 {
        self.uniform_visible + self.mutation.accepted
    }

    /// `n` iterations of the algorithm.
    pub fn run(&mut self, n: u64) {
        let (scene, grid) = (self.scene, self.grid);
        for _ in 0..n {
            // 1. The uniform chain: a fresh u_I. Its V(u_I) counts towards V_c.
            self.proposal.u.clear();
            self.proposal.trace(scene, grid, &mut self.rng);
            self.uniform_samples += 1;
            let visible_uniform = self.proposal.info.visible();
            self.uniform_visible += visible_uniform as u64;
            if self.config.replica_exchange {
                self.stats.proposed[KIND_SWAP] += 1;
                self.stats.accepted[KIND_SWAP] += visible_uniform as u64;
            }
            if visible_uniform && self.config.replica_exchange {
                // 2a. Replica exchange: accepted with probability V(u_I) = 1.
                std::mem::swap(&mut self.current, &mut self.proposal);
            } else {
                // 2b. Mutate the current state; accept iff the new path is visible.
                self.mutation
                    .mutate_into(&self.current.u, &mut self.proposal.u, &mut self.rng);
                self.proposal.trace(scene, grid, &mut self.rng);
                let accepted = self.proposal.info.visible();
                self.stats.proposed[KIND_MUTATION] += 1;
                self.stats.accepted[KIND_MUTATION] += accepted as u64;
                self.mutation.update(accepted);
                if accepted {
                    std::mem::swap(&mut self.current, &mut self.proposal);
                }
            }
            // 3. Record the current path's photons once (ordinary flux).
            for &(j, v) in &self.current.contribs {
                self.sum[j as usize] += v;
            }
            self.recorded += self.current.info.contributing as u64;
            let light = self.current.info.light;
            self.light_switches += (light != self.last_light) as u64;
            self.last_light = light;
            self.on_light0 += (light == 0) as u64;
            self.trace.0.push(self.current.centroid.0);
            self.trace.1.push(self.current.centroid.1);
            self.iterations += 1;
        }
    }
}

impl Estimator for VisibilityChain<'_> {
    fn advance_to(&mut self, n: u64) -> Result<()> {
        self.run(n.saturating_sub(self.iterations));
        Ok(())
    }
    /// (V_c / N) Σ_iterations (photons of the current path).
    fn estimate(&self) -> Vec<Vec3> {
        let k = self.vc() / self.iterations.max(1) as f64;
        self.sum.iter().map(|&s| s * k).collect()
    }
    fn done(&self) -> u64 {
        self.iterations
    }
}
