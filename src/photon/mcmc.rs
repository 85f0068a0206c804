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

use crate::curve::Seconds;
use crate::engine::{Acceptance, Kinds, Mutation, Proposal};
use crate::error::{Error, Result};
use crate::mutations::circle_displacements;
use crate::render::geometry::Vec3;
use crate::render::luminance;
use crate::rng::Generator;

use super::batches::{PointBatches, PointEss};
use super::grid::MeasurementGrid;
use super::tracer::{MAX_DIM, PathInfo, trace};
use crate::render::QuadScene;
use crate::render::sampling::{Fresh, Lazy};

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
    pub fn move_coordinate(&self, x: f64, rng: &mut Generator) -> f64 {
        let (xi, minus) = crate::rng::uniform_and_sign(rng);
        let delta = xi.powf(1.0 / self.theta + 1.0);
        wrap01(if minus { x - delta } else { x + delta })
    }

    /// Mutate every coordinate of `x` into `out` (reused, no allocation once
    /// it has grown to the path's dimension).
    #[inline]
    pub fn mutate_into(&self, x: &[f64], out: &mut Vec<f64>, rng: &mut Generator) {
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
    fn is_symmetric(&self) -> bool {
        true
    }
    fn propose(&self, x: &Vec<f64>, rng: &mut Generator) -> Proposal<Vec<f64>> {
        let mut y = Vec::with_capacity(x.len());
        self.mutate_into(x, &mut y, rng);
        Proposal { state: y, kind: 0 }
    }
    /// Per coordinate, `|Δ| = ξ^k` (k = 1/θ + 1) has density
    /// `(1/k)|Δ|^(1/k − 1)` on (0, 1], halved for the sign, summed over the
    /// two displacements on the circle that reach the new value.
    fn ln_density(&self, x: &Vec<f64>, y: &Vec<f64>) -> f64 {
        let k = 1.0 / self.theta + 1.0;
        let f = |r: f64| (0.5 / k) * r.powf(1.0 / k - 1.0);
        x.iter()
            .zip(y)
            .map(|(&a, &b)| {
                let [d, e] = circle_displacements(a, b);
                (f(d) + f(e)).ln()
            })
            .sum()
    }
    fn observe(&mut self, _kind: usize, accepted: bool) {
        self.update(accepted);
    }
    fn kinds(&self) -> Kinds {
        Kinds::one("primary-sample mutation")
    }
}

/// A mutation of primary sample space the visibility chain can run: the
/// paper's [`PrimaryMutation`], or (in tests) a deliberately broken one.
pub trait PathMutation {
    /// Mutate every coordinate of `x` into `out` (reused buffer).
    fn mutate_into(&self, x: &[f64], out: &mut Vec<f64>, rng: &mut Generator);
    /// Told after each mutation whether it was accepted.
    fn update(&mut self, accepted: bool);
    /// The mutation size now.
    fn theta(&self) -> f64;
}

impl PathMutation for PrimaryMutation {
    #[inline]
    fn mutate_into(&self, x: &[f64], out: &mut Vec<f64>, rng: &mut Generator) {
        PrimaryMutation::mutate_into(self, x, out, rng)
    }
    #[inline]
    fn update(&mut self, accepted: bool) {
        PrimaryMutation::update(self, accepted)
    }
    fn theta(&self) -> f64 {
        self.theta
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
}

impl Path {
    fn with_capacity() -> Path {
        Path {
            u: Vec::with_capacity(MAX_DIM),
            contribs: Vec::with_capacity(256),
            info: PathInfo::default(),
        }
    }
    /// Trace the stored u (creating coordinates it lacks) and keep only the
    /// coordinates the path used.
    fn trace(&mut self, scene: &QuadScene, grid: &MeasurementGrid, rng: &mut Generator) {
        self.contribs.clear();
        let contribs = &mut self.contribs;
        let mut c = Lazy {
            u: &mut self.u,
            rng,
            k: 0,
        };
        self.info = trace(scene, grid, &mut c, |j, v| contribs.push((j, v)));
        self.u.truncate(self.info.dims);
    }
}

/// The luminance a path gives each distinct point (a path can pass near a
/// point more than once), for the batch means.
#[derive(Debug, Clone)]
struct Aggregator {
    slot: Vec<u32>,
    out: Vec<(u32, f64)>,
}

impl Aggregator {
    fn new(points: usize) -> Aggregator {
        Aggregator {
            slot: vec![u32::MAX; points],
            out: Vec::with_capacity(256),
        }
    }
    fn aggregate(&mut self, contribs: &[Contribution]) -> &[(u32, f64)] {
        self.out.clear();
        for &(j, v) in contribs {
            let s = &mut self.slot[j as usize];
            if *s == u32::MAX {
                *s = self.out.len() as u32;
                self.out.push((j, luminance(v)));
            } else {
                self.out[*s as usize].1 += luminance(v);
            }
        }
        for &(j, _) in &self.out {
            self.slot[j as usize] = u32::MAX;
        }
        &self.out
    }
}

/// Batch means recorded during a run, for its effective sample size.
struct Recording {
    batches: PointBatches,
    agg: Aggregator,
    /// The current path's aggregated luminance.
    current: Vec<(u32, f64)>,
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
/// `setup_seconds` already spent, e.g. finding a visible start), and
/// `measure` the estimator and its estimate there, outside the timing:
/// `(work done, seconds, measured)` per checkpoint.
pub fn error_curve<E: Estimator, T>(
    est: &mut E,
    checkpoints: &[u64],
    setup_seconds: Seconds,
    mut measure: impl FnMut(&E, &[Vec3]) -> T,
) -> Result<Vec<(u64, Seconds, T)>> {
    let mut seconds = setup_seconds;
    let mut out = Vec::with_capacity(checkpoints.len());
    for &c in checkpoints {
        let start = Instant::now();
        est.advance_to(c)?;
        seconds += crate::curve::since(start);
        let m = measure(est, &est.estimate());
        out.push((est.done(), seconds, m));
    }
    Ok(out)
}

/// Uniform photon tracing: L_j ≈ (1/N) Σ_paths Σ_photons near j.
pub struct Uniform<'s> {
    scene: &'s QuadScene,
    grid: &'s MeasurementGrid,
    rng: Generator,
    pub sum: Vec<Vec3>,
    pub paths: u64,
    pub visible: u64,
    /// Visible paths that started from light 0.
    pub visible_light0: u64,
    /// Photons that reached a measurement point (and so were recorded).
    pub recorded: u64,
    recording: Option<Recording>,
    path: Vec<Contribution>,
}

impl<'s> Uniform<'s> {
    pub fn new(scene: &'s QuadScene, grid: &'s MeasurementGrid, rng: Generator) -> Uniform<'s> {
        Uniform {
            scene,
            grid,
            rng,
            sum: vec![Vec3::ZERO; grid.points.len()],
            paths: 0,
            visible: 0,
            visible_light0: 0,
            recorded: 0,
            recording: None,
            path: Vec::new(),
        }
    }

    /// Also record batch means of `batches` batches of `len` paths (from
    /// the next path on) for [`Uniform::ess`].
    pub fn with_batches(mut self, batches: usize, len: u64) -> Uniform<'s> {
        let points = self.grid.points.len();
        self.recording = Some(Recording {
            batches: PointBatches::new(points, batches, len),
            agg: Aggregator::new(points),
            current: Vec::new(),
        });
        self
    }

    pub fn run(&mut self, n: u64) {
        let sum = &mut self.sum;
        for _ in 0..n {
            let path = &mut self.path;
            path.clear();
            let keep = self.recording.is_some();
            let info = trace(self.scene, self.grid, &mut Fresh(&mut self.rng), |j, v| {
                sum[j as usize] += v;
                if keep {
                    path.push((j, v));
                }
            });
            self.visible += info.visible() as u64;
            self.visible_light0 += (info.visible() && info.light == 0) as u64;
            self.recorded += info.contributing as u64;
            if let Some(r) = &mut self.recording
                && let Some(b) = r.batches.batch_of(self.paths)
                && info.visible()
            {
                let lum = r.agg.aggregate(path);
                r.batches.add(b, lum, 1);
                r.batches.add_visible(b);
            }
            self.paths += 1;
        }
    }

    /// V_c ≈ visible / paths.
    pub fn vc(&self) -> f64 {
        self.visible as f64 / self.paths.max(1) as f64
    }

    /// The per-point batch-means ESS (None without [`Uniform::with_batches`]).
    pub fn ess(&self) -> Option<PointEss> {
        self.recording.as_ref().map(|r| r.batches.uniform_ess())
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
    /// Uniform samples per iteration (the paper: 1). Each counts towards
    /// V̂_c and the first visible one is the exchange proposal; more than one
    /// is the uniform replica taking several steps per step of the
    /// visibility chain, still a valid replica exchange, and what lets V̂_c
    /// rest on enough visible samples when V_c is tiny (an invisible sample
    /// in a sealed scene costs one ray against the opening).
    pub uniform_per_iteration: u32,
}

impl ChainConfig {
    /// The paper's chain: one uniform sample per iteration.
    pub fn paper(theta: Theta, replica_exchange: bool, start_tries: u64) -> ChainConfig {
        ChainConfig {
            theta,
            replica_exchange,
            start_tries,
            uniform_per_iteration: 1,
        }
    }
}

/// Kinds of the [`Acceptance`] counters of [`VisibilityChain::stats`].
pub const KIND_MUTATION: usize = 0;
pub const KIND_SWAP: usize = 1;

/// The adaptive Markov chain photon tracer of Hachisuka & Jensen 2011, with
/// the paper's mutation or another [`PathMutation`].
pub struct VisibilityChain<'s, M = PrimaryMutation> {
    scene: &'s QuadScene,
    grid: &'s MeasurementGrid,
    config: ChainConfig,
    /// The mutations' stream (and the start search's).
    rng: Generator,
    /// The uniform replica's own stream: chains that differ only in their
    /// mutation draw the same uniform samples, so their V̂_c agree at every
    /// iteration (common random numbers).
    uniform_rng: Generator,
    pub mutation: M,
    current: Path,
    proposal: Path,
    /// Σ over iterations of the current path's contributions, except the
    /// last `hold` iterations (recorded when the path changes).
    sum: Vec<Vec3>,
    /// Iterations the current path has been recorded for but not yet added
    /// to `sum`: a rejected mutation repeats the path, so its photons are
    /// added once, times the count.
    hold: u64,
    pub iterations: u64,
    /// Uniform samples of the replica (not the start search, whose stopping
    /// at the first visible sample would bias V̂_c up) and how many were visible.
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
    recording: Option<Recording>,
    /// Seconds spent finding the visible start.
    pub start_seconds: Seconds,
    /// Uniform samples the start search drew.
    pub start_samples: u64,
}

impl<'s> VisibilityChain<'s> {
    /// Step 7 of the algorithm: draw uniform samples until one is visible, at
    /// most `start_tries` of them; none visible is V_c = 0 (bad input: no
    /// photon path reaches a measurement point). The mutation is the
    /// paper's, with `config.theta`. `rng` drives the start search and the
    /// mutations, `uniform_rng` the uniform replica.
    pub fn new(
        scene: &'s QuadScene,
        grid: &'s MeasurementGrid,
        config: ChainConfig,
        rng: Generator,
        uniform_rng: Generator,
    ) -> Result<VisibilityChain<'s>> {
        VisibilityChain::with_mutation(
            scene,
            grid,
            config,
            PrimaryMutation::new(config.theta),
            rng,
            uniform_rng,
        )
    }
}

impl<'s, M: PathMutation> VisibilityChain<'s, M> {
    /// [`VisibilityChain::new`] with another mutation (`config.theta` unused).
    pub fn with_mutation(
        scene: &'s QuadScene,
        grid: &'s MeasurementGrid,
        config: ChainConfig,
        mutation: M,
        mut rng: Generator,
        uniform_rng: Generator,
    ) -> Result<VisibilityChain<'s, M>> {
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
        let last_light = current.info.light;
        Ok(VisibilityChain {
            scene,
            grid,
            config,
            rng,
            uniform_rng,
            mutation,
            current,
            proposal: Path::with_capacity(),
            sum: vec![Vec3::ZERO; grid.points.len()],
            hold: 0,
            iterations: 0,
            uniform_samples: 0,
            uniform_visible: 0,
            stats: Acceptance::default(),
            recorded: 0,
            on_light0: 0,
            light_switches: 0,
            last_light,
            recording: None,
            start_seconds: crate::curve::since(start),
            start_samples: tries,
        })
    }

    /// Also record batch means of `batches` batches of `len` iterations
    /// (from the next iteration on) for [`VisibilityChain::ess`].
    pub fn with_batches(mut self, batches: usize, len: u64) -> VisibilityChain<'s, M> {
        let points = self.grid.points.len();
        let mut agg = Aggregator::new(points);
        let current = agg.aggregate(&self.current.contribs).to_vec();
        self.recording = Some(Recording {
            batches: PointBatches::new(points, batches, len),
            agg,
            current,
        });
        self
    }

    /// V_c ≈ (visible uniform samples) / (all uniform samples); 0 before any.
    pub fn vc(&self) -> f64 {
        self.uniform_visible as f64 / self.uniform_samples.max(1) as f64
    }

    /// Path traces so far (start search, uniform chain and mutations).
    pub fn paths_traced(&self) -> u64 {
        self.start_samples + self.uniform_samples + self.stats.proposed[KIND_MUTATION]
    }

    /// Traced paths that were visible.
    pub fn visible_traced(&self) -> u64 {
        self.uniform_visible + self.stats.accepted[KIND_MUTATION]
    }

    /// Cumulative acceptance rate of the mutations (0 before any).
    pub fn acceptance(&self) -> f64 {
        self.stats.rate_of(KIND_MUTATION)
    }

    /// The per-point batch-means ESS (None without [`VisibilityChain::with_batches`]).
    pub fn ess(&self) -> Option<PointEss> {
        self.recording_ess(None)
    }

    /// [`VisibilityChain::ess`] at V_c = `vc` (when given) instead of the
    /// chain's own V̂_c, whose luck would otherwise move the ESS.
    pub fn recording_ess(&self, vc: Option<f64>) -> Option<PointEss> {
        let (vc, n) = (vc.unwrap_or(self.vc()), self.uniform_samples);
        self.recording.as_ref().map(|r| r.batches.chain_ess(vc, n))
    }

    /// Σ over iterations of the current path's contributions.
    pub fn sum(&self) -> Vec<Vec3> {
        let mut s = self.sum.clone();
        let h = self.hold as f64;
        for &(j, v) in &self.current.contribs {
            s[j as usize] += v * h;
        }
        s
    }

    /// Add the held iterations of the current path to the sums (the path
    /// is about to change, or its batch ends).
    #[inline]
    fn flush(&mut self) {
        if self.hold == 0 {
            return;
        }
        let h = self.hold as f64;
        for &(j, v) in &self.current.contribs {
            self.sum[j as usize] += v * h;
        }
        if let Some(r) = &mut self.recording
            && let Some(b) = r.batches.batch_of(self.iterations - 1)
        {
            r.batches.add(b, &r.current, self.hold);
        }
        self.hold = 0;
    }

    /// The current path has just been replaced.
    #[inline]
    fn changed(&mut self) {
        if let Some(r) = &mut self.recording {
            let lum = r.agg.aggregate(&self.current.contribs);
            r.current.clear();
            r.current.extend_from_slice(lum);
        }
    }

    /// `n` iterations of the algorithm.
    pub fn run(&mut self, n: u64) {
        let (scene, grid) = (self.scene, self.grid);
        let k = self.config.uniform_per_iteration.max(1);
        for _ in 0..n {
            // 1. The uniform chain: fresh samples u_I. Each V(u_I) counts
            // towards V_c; the first visible one is the exchange proposal.
            let mut swapped = false;
            for _ in 0..k {
                self.proposal.u.clear();
                self.proposal.trace(scene, grid, &mut self.uniform_rng);
                self.uniform_samples += 1;
                let visible_uniform = self.proposal.info.visible();
                self.uniform_visible += visible_uniform as u64;
                if self.config.replica_exchange && !swapped {
                    self.stats.proposed[KIND_SWAP] += 1;
                    self.stats.accepted[KIND_SWAP] += visible_uniform as u64;
                    if visible_uniform {
                        // 2a. Replica exchange: accepted with probability V(u_I) = 1.
                        self.flush();
                        std::mem::swap(&mut self.current, &mut self.proposal);
                        self.changed();
                        swapped = true;
                    }
                }
            }
            if !swapped {
                // 2b. Mutate the current state; accept iff the new path is visible.
                self.mutation
                    .mutate_into(&self.current.u, &mut self.proposal.u, &mut self.rng);
                self.proposal.trace(scene, grid, &mut self.rng);
                let accepted = self.proposal.info.visible();
                self.stats.proposed[KIND_MUTATION] += 1;
                self.stats.accepted[KIND_MUTATION] += accepted as u64;
                self.mutation.update(accepted);
                if accepted {
                    self.flush();
                    std::mem::swap(&mut self.current, &mut self.proposal);
                    self.changed();
                }
            }
            // 3. Record the current path's photons once (ordinary flux).
            self.hold += 1;
            self.recorded += self.current.info.contributing as u64;
            let light = self.current.info.light;
            self.light_switches += (light != self.last_light) as u64;
            self.last_light = light;
            self.on_light0 += (light == 0) as u64;
            self.iterations += 1;
            if let Some(r) = &self.recording
                && self.iterations.is_multiple_of(r.batches.batch_len())
            {
                self.flush();
            }
        }
    }
}

impl<M: PathMutation> Estimator for VisibilityChain<'_, M> {
    fn advance_to(&mut self, n: u64) -> Result<()> {
        self.run(n.saturating_sub(self.iterations));
        Ok(())
    }
    /// (V_c / N) Σ_iterations (photons of the current path).
    fn estimate(&self) -> Vec<Vec3> {
        let k = self.vc() / self.iterations.max(1) as f64;
        self.sum().iter().map(|&s| s * k).collect()
    }
    fn done(&self) -> u64 {
        self.iterations
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::proposals_fit_density;

    #[test]
    fn the_primary_mutation_has_the_density_it_draws() {
        let m = PrimaryMutation::new(Theta::Fixed(0.5));
        // Near 0, so the steps that go left wrap round.
        let x = 0.1013;
        let fit = |m2: &PrimaryMutation| {
            proposals_fit_density(
                |r| m.move_coordinate(x, r),
                // |Δ|^(−2/3) is integrable but infinite at y = x itself, a
                // point of measure 0 the graded quadrature reaches.
                |y| {
                    Some(m2.ln_density(&vec![x], &vec![y]).exp())
                        .filter(|t| t.is_finite())
                        .unwrap_or(0.0)
                },
                (0.0, 1.0),
                &[x],
                40,
                200_000,
                8,
            )
            .p_value
        };
        let p = fit(&m);
        assert!(p > 1e-3, "p = {p}");
        // The density of another θ is told apart.
        let q = fit(&PrimaryMutation::new(Theta::Fixed(0.3)));
        assert!(q < 1e-6, "q = {q}");
    }
}
