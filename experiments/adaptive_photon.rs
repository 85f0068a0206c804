//! Slides 66–71: Hachisuka & Jensen 2011, "Robust adaptive photon tracing
//! using photon path visibility". A photon path is a function of a point u
//! of the unit hypercube; the Markov chain samples the binary visibility V(u)
//! ("does any photon of the path reach a measurement point?", slide 68),
//! exchanges states with a uniform chain whose samples also estimate
//! V_c = ∫V, and adapts its mutation size θ so that the acceptance rate goes
//! to 0.234 (slide 69).
//!
//! The paper's setting is light through a small gap, where almost no photon
//! path is visible. Here that difficulty is a scale, swept: a family of
//! `slit` scenes whose hole sets V_c from ≈1e-2 down to ≈1e-5. At each, the
//! efficiency 1/(MSE·t) of adaptive MCMC over that of uniform photon tracing
//! (fitted over the last decade, bootstrap over runs), V_c with its
//! Clopper–Pearson interval, and the per-point batch-means ESS. Beside the
//! method's estimate V̂_c · m̂ the same runs are measured as if V_c were
//! known (V_c · m̂): what the mutations achieve, apart from the normalising
//! V̂_c, which comes from one uniform sample per iteration.
//!
//! At one point of the family (the old `slit`) the θ study: fixed θ from
//! 0.001 to 1, the adaptive rule, and a target acceptance of 0.5. `two-slits`
//! (two visible islands) tests replica exchange; `open` (V_c near 1) the
//! agreement with uniform tracing; `closed` (V_c = 0) the error path.

use serde::{Deserialize, Serialize};

use metro::artefact::Image;
use metro::curve::{
    Runs, Seconds, checkpoints, efficiency_ratio, efficiency_ratio_at, off_regime, slope, vs_time,
};
use metro::engine::run_parallel;
use metro::error::{Error, Result};
use metro::experiment::{Ctx, Experiment, RunOf};
use metro::params::{any, in_range, left_open, list, open, positive};
use metro::photon::{
    self, ChainConfig, ChainPoint, MeasurementGrid, Method, PhotonScene, Reference, Sampler, Study,
    Theta, VisibilityChain,
};
use metro::plot::{Corner, Line, LineChart};
use metro::render::Filter;
use metro::render::geometry::Vec3;
use metro::report::{Report, num};
use metro::rng::stream;
use metro::stats::interval::{self, Estimate, Scale, bonferroni, difference_at, ratio_of_means};
use metro::verdict::{Claim, Status, Test};

metro::params! {
    /// Parameters of `adaptive-photon`.
    pub struct Params (quick) {
        /// Measurement points per image side (one per pixel).
        resolution: usize = if quick { 48 } else { 96 }, in_range(8, 512);
        /// Radius R of the photon gathering disc (scene units; the room is 1 wide).
        radius: f64 = 0.05, left_open(0.0, 0.5);
        /// Sides of the hole of the `slit` family (V_c ∝ side²: 0.16 gives
        /// V_c ≈ 1e-2, 0.005 gives ≈ 1e-5).
        sweep_sides: Vec<f64> = vec![0.16, 0.085, 0.05, 0.03, 0.016, 0.0085, 0.005],
            list(3, 20, left_open(0.0, 0.5));
        /// The family member of the θ study and of the slide-70 images (the
        /// old `slit`, V_c ≈ 3.7e-4); one of `sweep_sides`.
        theta_side: f64 = 0.03, left_open(0.0, 0.5);
        /// Side of each hole of `two-slits`.
        two_slits_side: f64 = 0.08, left_open(0.0, 0.5);
        /// Fixed mutation sizes θ of the θ study.
        fixed_thetas: Vec<f64> = vec![0.001, 0.01, 0.1, 1.0], list(2, 12, left_open(0.0, 100.0));
        /// Target acceptance of the adaptation (Hachisuka & Jensen: 0.234).
        target_acceptance: f64 = photon::TARGET_ACCEPTANCE, open(0.0, 1.0);
        /// The alternative target of the θ study.
        alt_target_acceptance: f64 = 0.5, open(0.0, 1.0);
        /// Independent runs of every method on every scene.
        runs: usize = if quick { 4 } else { 16 }, in_range(3, 1000);
        /// Photon paths of each uniform-tracing run (`slit` family, `two-slits`).
        uniform_paths: u64 = if quick { 100_000 } else { 1_000_000 }, in_range(1000, 1_000_000_000_000);
        /// Iterations of each chain run (`slit` family, `two-slits`); one or
        /// two traced paths each, sized for about the time of a uniform run.
        chain_iterations: u64 = if quick { 25_000 } else { 250_000 }, in_range(1000, 1_000_000_000_000);
        /// Photon paths of each uniform run on `open`.
        open_uniform_paths: u64 = if quick { 25_000 } else { 250_000 }, in_range(1000, 1_000_000_000_000);
        /// Iterations of each chain run on `open`.
        open_chain_iterations: u64 = if quick { 15_000 } else { 150_000 }, in_range(1000, 1_000_000_000_000);
        /// Paths of the references of the `slit` family and `two-slits`
        /// (aimed through the openings, so every path passes them).
        reference_paths: u64 = if quick { 400_000 } else { 2_000_000 }, in_range(1000, 1_000_000_000_000);
        /// Paths of the `open` reference (uniform photon tracing).
        open_reference_paths: u64 = if quick { 2_000_000 } else { 10_000_000 }, in_range(1000, 1_000_000_000_000);
        /// Independent batches of every reference (its own noise is estimated from them).
        reference_batches: usize = 16, in_range(2, 1024);
        /// Cache the references (metro::cache, keyed by scene and parameters).
        cache_reference: bool = true, any();
        /// Decades of work the error curves span (efficiency is fitted over
        /// the last; the first ones show θ adapting from 1).
        curve_decades: u32 = 3, in_range(1, 6);
        /// Checkpoints per decade.
        checkpoints_per_decade: usize = 5, in_range(2, 20);
        /// Batches of the per-point batch-means ESS of every run.
        ess_batches: usize = 20, in_range(4, 1000);
        /// Uniform samples a chain tries for a visible start before declaring V_c = 0.
        start_tries: u64 = 100_000_000, in_range(1, 1_000_000_000_000);
        /// Uniform samples tried on `closed` (V_c = 0) before the error.
        closed_tries: u64 = 200_000, in_range(1, 1_000_000_000);
        /// Pixel repetition of the PNG images (shown at their native size).
        image_scale: usize = if quick { 4 } else { 3 }, in_range(1, 16);
        /// The speed-up the issue asks about.
        speedup_target: f64 = 10.0, positive();
    }
    check(p) {
        if !p.sweep_sides.contains(&p.theta_side) {
            return Err(format!(
                "theta_side = {} must be one of sweep_sides {:?}",
                p.theta_side, p.sweep_sides
            ));
        }
        Ok(())
    }
}

const UNIFORM: &str = "uniform";
const ADAPTIVE: &str = "adaptive";
const ALT_TARGET: &str = "adaptive-alt-target";
const NO_RE: &str = "adaptive-no-re";

fn fixed_key(theta: f64) -> String {
    format!("fixed-{theta}")
}

/// What one run measured, besides its error curves.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunStats {
    /// The uniform samples behind the run's V_c (uniform tracing: its paths).
    pub uniform_samples: u64,
    pub uniform_visible: u64,
    pub paths_traced: u64,
    pub visible_traced: u64,
    pub recorded: u64,
    /// Share of iterations (chain) or visible paths (uniform) on light 0.
    pub share_light0: f64,
    pub light_switches: u64,
    /// Per-point batch-means ESS in independent visible paths of uniform
    /// tracing; with V_c known (chains); the chain average's classical ESS.
    pub ess: f64,
    pub ess_known_vc: Option<f64>,
    pub ess_average: Option<f64>,
    /// Mean luminance of each surface region of the final estimate.
    pub regions: Vec<f64>,
    /// θ and acceptance at every checkpoint (chains).
    pub chain: Vec<ChainPoint>,
}

impl RunStats {
    fn fraction_contributing(&self) -> f64 {
        self.visible_traced as f64 / self.paths_traced.max(1) as f64
    }
}

/// One method's runs on one scene.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MethodRuns {
    pub key: String,
    pub label: String,
    /// Relative RMSE of the method's estimate against the reference.
    pub runs: Runs,
    /// Chains: the same runs scaled by the exact V_c instead of V̂_c.
    pub known_vc: Option<Runs>,
    pub stats: Vec<RunStats>,
}

/// A chain's runs scaled by the exact V_c.
fn known_runs(r: &MethodRuns) -> &Runs {
    r.known_vc.as_ref().expect("a chain")
}

/// A method's runs (its own estimate).
fn own_runs(r: &MethodRuns) -> &Runs {
    &r.runs
}

impl MethodRuns {
    fn final_seconds(&self) -> Vec<f64> {
        self.runs
            .runs
            .iter()
            .map(|r| r.last().map_or(f64::NAN, |p| p.seconds.0))
            .collect()
    }
    /// ESS per second of each run (the ESS with V_c known if `known`).
    fn ess_rate(&self, known: bool) -> Vec<f64> {
        self.stats
            .iter()
            .zip(self.final_seconds())
            .map(|(s, t)| if known { s.ess_known_vc.unwrap_or(s.ess) } else { s.ess } / t)
            .collect()
    }
    fn last_chain(&self, f: impl Fn(&ChainPoint) -> Option<f64>) -> Vec<f64> {
        self.stats
            .iter()
            .filter_map(|s| s.chain.last().and_then(&f))
            .collect()
    }
}

/// The reference of a scene, reduced to what is judged and drawn.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReferenceSummary {
    pub sampler: Sampler,
    pub paths: u64,
    pub batches: usize,
    pub visible: u64,
    pub vc: f64,
    pub vc_se: f64,
    pub share_light0: f64,
    /// Its relative RMSE estimated from the batches (the floor under every
    /// measured error), with a conservative chi-square interval.
    pub noise_rrmse: f64,
    pub noise_lo: f64,
    pub noise_hi: f64,
    pub seconds: Seconds,
    /// Mean luminance of each surface region.
    pub regions: Vec<f64>,
    /// G = mean(Y²)/mean(Y)²: how much a relative scale error ε of the whole
    /// image adds to the squared relative RMSE (ε²·G).
    pub g: f64,
}

impl ReferenceSummary {
    fn of(r: &Reference, regions: &[photon::Region]) -> ReferenceSummary {
        let values = r.values();
        let noise = r.noise_relative_rmse_interval();
        let y: Vec<f64> = values.iter().map(|&v| photon::lum(v)).collect();
        let m = metro::stats::mean(&y);
        ReferenceSummary {
            sampler: r.sampler,
            paths: r.paths,
            batches: r.batches,
            visible: r.visible,
            vc: r.vc(),
            vc_se: r.vc_se,
            share_light0: r.share_light0,
            noise_rrmse: noise.value,
            noise_lo: noise.lo,
            noise_hi: noise.hi,
            seconds: r.seconds,
            regions: photon::region_means(&values, regions),
            g: metro::stats::mean(&y.iter().map(|v| v * v).collect::<Vec<_>>()) / (m * m),
        }
    }
    fn noise(&self) -> Estimate {
        Estimate {
            value: self.noise_rrmse,
            lo: self.noise_lo,
            hi: self.noise_hi,
            n: self.batches,
        }
    }
    fn vc_interval(&self) -> Estimate {
        match self.sampler {
            Sampler::Uniform => interval::proportion(self.visible, self.paths),
            Sampler::Aimed => interval::normal(self.vc, self.vc_se, self.paths as usize),
        }
    }
}

/// An image shown in the report: run 0 of a method near equal time.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Shown {
    pub key: String,
    pub image: Image,
    pub seconds: Seconds,
    pub error: f64,
}

/// One scene's reference and runs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SceneRuns {
    pub name: String,
    /// Hole side (`slit` family, `two-slits`).
    pub side: Option<f64>,
    pub points: usize,
    pub regions: Vec<String>,
    pub reference: ReferenceSummary,
    pub reference_image: Image,
    pub methods: Vec<MethodRuns>,
    pub shown: Vec<Shown>,
}

impl SceneRuns {
    fn get(&self, key: &str) -> &MethodRuns {
        self.methods
            .iter()
            .find(|m| m.key == key)
            .unwrap_or_else(|| panic!("method {key} measured on {}", self.name))
    }
    fn chains(&self) -> impl Iterator<Item = &MethodRuns> {
        self.methods.iter().filter(|m| m.known_vc.is_some())
    }
    /// V_c from every uniform sample of every run on the scene (iid, so
    /// Clopper–Pearson).
    fn vc_pooled(&self, chains_only: bool) -> Estimate {
        let (mut k, mut n) = (0, 0);
        for m in &self.methods {
            if chains_only && m.known_vc.is_none() {
                continue;
            }
            for s in &m.stats {
                k += s.uniform_visible;
                n += s.uniform_samples;
            }
        }
        interval::proportion(k, n)
    }
}

/// V_c = 0: the start-up error.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Closed {
    pub bound: u64,
    pub bad_input: bool,
    pub message: String,
    pub seconds: Seconds,
}

/// Everything `adaptive-photon` measured.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Measurements {
    /// The `slit` family, in the order of `sweep_sides`.
    pub sweep: Vec<SceneRuns>,
    pub two_slits: SceneRuns,
    pub open: SceneRuns,
    pub closed: Closed,
}

impl Measurements {
    fn theta_scene(&self, p: &Params) -> &SceneRuns {
        self.sweep
            .iter()
            .find(|s| s.side == Some(p.theta_side))
            .expect("theta_side is in the sweep")
    }
}

pub struct AdaptivePhoton;

/// One method of a scene's comparison.
struct Spec {
    key: String,
    label: String,
    method: Method,
    shown: bool,
}

fn adaptive(target: f64) -> Theta {
    Theta::Adaptive {
        target,
        floor: photon::mcmc::THETA_FLOOR,
    }
}

fn chain(theta: Theta, replica_exchange: bool) -> Method {
    Method::Chain {
        theta,
        replica_exchange,
    }
}

fn spec(key: &str, label: String, method: Method, shown: bool) -> Spec {
    Spec {
        key: key.into(),
        label,
        method,
        shown,
    }
}

/// A scene made ready to run: measurement points, reference, checkpoints.
struct Prepared {
    name: String,
    side: Option<f64>,
    tag: String,
    scene: PhotonScene,
    grid: MeasurementGrid,
    regions: Vec<photon::Region>,
    reference: Reference,
    reference_values: Vec<Vec3>,
    uniform_marks: Vec<u64>,
    chain_marks: Vec<u64>,
    specs: Vec<Spec>,
}

/// What one job (one run of one method) returns.
struct JobOut {
    curve: Vec<metro::curve::ErrorPoint>,
    known: Vec<metro::curve::ErrorPoint>,
    stats: RunStats,
    /// Run 0 of a method the report shows: its final estimate.
    shown: Option<Vec<Vec3>>,
}

/// A scene to prepare: what it is, how its reference is traced, the work of
/// its runs, its methods.
struct SceneSpec {
    scene: PhotonScene,
    tag: String,
    side: Option<f64>,
    sampler: Sampler,
    /// Uniform paths and chain iterations per run, reference paths.
    budget: (u64, u64, u64),
    specs: Vec<Spec>,
}

fn prepare(p: &Params, ctx: &Ctx, spec: SceneSpec) -> Result<Prepared> {
    let SceneSpec {
        scene,
        tag,
        side,
        sampler,
        budget,
        specs,
    } = spec;
    let (uniform_paths, chain_iterations, reference_paths) = budget;
    let grid = MeasurementGrid::new(&scene, p.radius);
    let reference = photon::reference_by(
        sampler,
        &scene,
        &grid,
        reference_paths,
        p.reference_batches,
        ctx.seed_for(&format!("{tag} reference")),
        p.cache_reference,
    )?;
    let first = |total: u64| (total / 10u64.pow(p.curve_decades)).max(1);
    Ok(Prepared {
        name: scene.name.clone(),
        side,
        tag,
        regions: grid.surface_regions(),
        reference_values: reference.values(),
        uniform_marks: checkpoints(
            first(uniform_paths),
            uniform_paths,
            p.checkpoints_per_decade,
        ),
        chain_marks: checkpoints(
            first(chain_iterations),
            chain_iterations,
            p.checkpoints_per_decade,
        ),
        scene,
        grid,
        reference,
        specs,
    })
}

impl Experiment for AdaptivePhoton {
    const NAME: &'static str = "adaptive-photon";
    const SLIDES: &'static str = "66–71";
    const SUMMARY: &'static str = "Hachisuka & Jensen 2011: binary visibility target, replica exchange and adaptive θ against uniform photon tracing — speed-up against V_c over a slit family (1e-2 to 1e-5), per-point batch-means ESS, the θ study, two-slits, open, closed";
    type Params = Params;
    type Measurements = Measurements;

    fn measure(p: &Params, ctx: &Ctx) -> Result<Measurements> {
        let res = p.resolution;
        let ta = p.target_acceptance;
        let uniform = |shown| {
            spec(
                UNIFORM,
                "uniform photon tracing".into(),
                Method::Uniform,
                shown,
            )
        };
        let adaptive_spec = |shown| {
            spec(
                ADAPTIVE,
                format!("adaptive θ (target {ta})"),
                chain(adaptive(ta), true),
                shown,
            )
        };
        let budget = (p.uniform_paths, p.chain_iterations, p.reference_paths);

        // --- V_c = 0: the `slit` scene with the hole shut must fail cleanly.
        let closed = {
            let scene = PhotonScene::closed(res, res);
            let grid = MeasurementGrid::new(&scene, p.radius);
            let t0 = std::time::Instant::now();
            let r = VisibilityChain::new(
                &scene,
                &grid,
                ChainConfig {
                    theta: adaptive(ta),
                    replica_exchange: true,
                    start_tries: p.closed_tries,
                },
                stream(ctx.seed_for("closed"), 0),
            );
            let seconds = metro::curve::since(t0);
            match r {
                Err(Error::BadInput(message)) => Closed {
                    bound: p.closed_tries,
                    bad_input: true,
                    message,
                    seconds,
                },
                Err(e) => return Err(e),
                Ok(_) => Closed {
                    bound: p.closed_tries,
                    bad_input: false,
                    message: "a visible start was found".into(),
                    seconds,
                },
            }
        };

        // --- The scenes and their methods.
        let mut scenes = Vec::new();
        for (i, &side) in p.sweep_sides.iter().enumerate() {
            let theta_point = side == p.theta_side;
            let mut specs = vec![uniform(theta_point), adaptive_spec(theta_point)];
            if theta_point {
                for &t in &p.fixed_thetas {
                    specs.push(spec(
                        &fixed_key(t),
                        format!("fixed θ = {t}"),
                        chain(Theta::Fixed(t), true),
                        false,
                    ));
                }
                specs.push(spec(
                    ALT_TARGET,
                    format!("adaptive θ (target {})", p.alt_target_acceptance),
                    chain(adaptive(p.alt_target_acceptance), true),
                    false,
                ));
            }
            let tag = if theta_point {
                "slit".into()
            } else {
                format!("sweep{i}")
            };
            scenes.push(prepare(
                p,
                ctx,
                SceneSpec {
                    scene: PhotonScene::slit(res, res, side),
                    tag,
                    side: Some(side),
                    sampler: Sampler::Aimed,
                    budget,
                    specs,
                },
            )?);
        }
        scenes.push(prepare(
            p,
            ctx,
            SceneSpec {
                scene: PhotonScene::two_slits(res, res, p.two_slits_side),
                tag: "two-slits".into(),
                side: Some(p.two_slits_side),
                sampler: Sampler::Aimed,
                budget,
                specs: vec![
                    uniform(true),
                    adaptive_spec(true),
                    spec(
                        NO_RE,
                        format!("adaptive θ (target {ta}), no replica exchange"),
                        chain(adaptive(ta), false),
                        true,
                    ),
                ],
            },
        )?);
        scenes.push(prepare(
            p,
            ctx,
            SceneSpec {
                scene: PhotonScene::open(res, res),
                tag: "open".into(),
                side: None,
                sampler: Sampler::Uniform,
                budget: (
                    p.open_uniform_paths,
                    p.open_chain_iterations,
                    p.open_reference_paths,
                ),
                specs: vec![uniform(true), adaptive_spec(true)],
            },
        )?);

        // --- Every run of every method on every scene as one job. Runs are
        // the outer loop, so both methods of a comparison run at the same
        // times (the machine's load changes over a run); each job's
        // generator comes from its method's seed and its run index, so
        // neither the thread count nor the order changes its numbers.
        let studies: Vec<Study> = scenes
            .iter()
            .map(|s| Study {
                scene: &s.scene,
                grid: &s.grid,
                reference: &s.reference_values,
                uniform_checkpoints: &s.uniform_marks,
                chain_checkpoints: &s.chain_marks,
                start_tries: p.start_tries,
                ess_batches: p.ess_batches,
                known_vc: Some(s.reference.vc()),
            })
            .collect();
        let mut jobs = Vec::new();
        for r in 0..p.runs {
            for (si, s) in scenes.iter().enumerate() {
                for mi in 0..s.specs.len() {
                    jobs.push((si, mi, r));
                }
            }
        }
        let seeds: Vec<Vec<u64>> = scenes
            .iter()
            .map(|s| {
                s.specs
                    .iter()
                    .map(|m| ctx.seed_for(&format!("{} {}", s.tag, m.key)))
                    .collect()
            })
            .collect();
        let bar = ctx.progress(jobs.len() as u64, Self::NAME);
        let outs = run_parallel(jobs.len(), 0, |k, _| -> Result<JobOut> {
            let (si, mi, r) = jobs[k];
            let (s, m) = (&scenes[si], &scenes[si].specs[mi]);
            let o = studies[si].run(m.method, false, stream(seeds[si][mi], r as u64))?;
            bar.inc(1);
            let ess = o.ess.expect("ESS batches recorded");
            Ok(JobOut {
                stats: RunStats {
                    uniform_samples: o.uniform_samples,
                    uniform_visible: o.uniform_visible,
                    paths_traced: o.paths_traced,
                    visible_traced: o.visible_traced,
                    recorded: o.recorded,
                    share_light0: o.share_light0,
                    light_switches: o.light_switches,
                    ess: ess.ess,
                    ess_known_vc: ess.ess_known_vc,
                    ess_average: ess.ess_average,
                    regions: photon::region_means(&o.final_estimate, &s.regions),
                    chain: o.chain,
                },
                curve: o.curve,
                known: o.known_vc_curve,
                shown: (r == 0 && m.shown).then_some(o.final_estimate),
            })
        });
        bar.finish_and_clear();
        let mut outs: Vec<Option<JobOut>> = outs
            .into_iter()
            .map(|o| o.map(Some))
            .collect::<Result<_>>()?;

        let mut done = Vec::new();
        for (si, s) in scenes.iter().enumerate() {
            let mut methods = Vec::new();
            let mut shown = Vec::new();
            for (mi, m) in s.specs.iter().enumerate() {
                let mine: Vec<JobOut> = (0..jobs.len())
                    .filter(|&k| jobs[k].0 == si && jobs[k].1 == mi)
                    .map(|k| outs[k].take().expect("each job once"))
                    .collect();
                let known: Vec<_> = mine.iter().map(|o| o.known.clone()).collect();
                let is_chain = !known[0].is_empty();
                methods.push(MethodRuns {
                    key: m.key.clone(),
                    label: m.label.clone(),
                    runs: Runs::new(mine.iter().map(|o| o.curve.clone()).collect()),
                    known_vc: is_chain.then(|| Runs::new(known)),
                    stats: mine.iter().map(|o| o.stats.clone()).collect(),
                });
                // Run 0's final estimate: the runs are sized for about equal
                // time, and a checkpoint picked by its time would make the
                // measurements depend on the clock.
                if let Some(est) = &mine[0].shown {
                    let last = *mine[0].curve.last().expect("checkpoints");
                    shown.push(Shown {
                        image: Image::from_film(
                            format!("{}_{}", s.tag, m.key),
                            &photon::to_film(&s.grid, est),
                        ),
                        key: m.key.clone(),
                        seconds: last.seconds,
                        error: last.error,
                    });
                }
            }
            done.push(SceneRuns {
                name: s.name.clone(),
                side: s.side,
                points: s.grid.points.len(),
                regions: s.regions.iter().map(|r| r.name.to_string()).collect(),
                reference: ReferenceSummary::of(&s.reference, &s.regions),
                reference_image: Image::from_film(
                    format!("{}_reference", s.tag),
                    &photon::to_film(&s.grid, &s.reference_values),
                ),
                methods,
                shown,
            });
        }
        let open = done.pop().expect("open");
        let two_slits = done.pop().expect("two-slits");
        Ok(Measurements {
            sweep: done,
            two_slits,
            open,
            closed,
        })
    }

    fn judge(run: &RunOf<Self>) -> Vec<Claim> {
        judge(run)
    }

    fn draw(run: &RunOf<Self>, claims: &[Claim], report: &mut Report) -> Result<()> {
        draw(run, claims, report)
    }
}

// ---------------------------------------------------------------- judging

/// One sweep point's speed-ups (adaptive over uniform, efficiency ratios).
struct Point {
    vc: Estimate,
    speedup: Estimate,
    known: Estimate,
    /// Why the speed-up (and with V_c known) is no equal-time statement,
    /// if it is not ([`off_regime`]).
    regime: Option<String>,
    regime_known: Option<String>,
}

fn sweep_points(run: &RunOf<AdaptivePhoton>) -> Vec<Point> {
    sweep_points_at(run, interval::LEVEL)
}

/// [`sweep_points`] with the speed-ups' intervals at another level.
fn sweep_points_at(run: &RunOf<AdaptivePhoton>, level: f64) -> Vec<Point> {
    run.measurements
        .sweep
        .iter()
        .map(|s| {
            let (a, u) = (s.get(ADAPTIVE), s.get(UNIFORM));
            let known = a.known_vc.as_ref().expect("chain");
            Point {
                vc: s.vc_pooled(false),
                speedup: efficiency_ratio_at(&a.runs, &u.runs, level),
                known: efficiency_ratio_at(known, &u.runs, level),
                regime: off_regime(("adaptive", &a.runs), ("uniform", &u.runs)),
                regime_known: off_regime(("adaptive, V_c known", known), ("uniform", &u.runs)),
            }
        })
        .collect()
}

/// The slope of ln(speed-up) against ln V_c over the sweep, with a
/// jackknife-t interval that leaves out each run of every method at every
/// point in turn.
fn speedup_slope(run: &RunOf<AdaptivePhoton>, known: bool) -> Estimate {
    let sweep = &run.measurements.sweep;
    let pairs: Vec<(&Runs, &Runs, f64)> = sweep
        .iter()
        .map(|s| {
            let a = s.get(ADAPTIVE);
            let r = if known {
                a.known_vc.as_ref().expect("chain")
            } else {
                &a.runs
            };
            (r, &s.get(UNIFORM).runs, s.vc_pooled(false).value.ln())
        })
        .collect();
    let sizes: Vec<usize> = pairs
        .iter()
        .flat_map(|(a, u, _)| [a.len(), u.len()])
        .collect();
    interval::jackknife(&sizes, Scale::Linear, |ix| {
        let pts: Vec<(f64, f64)> = pairs
            .iter()
            .enumerate()
            .map(|(i, (a, u, x))| {
                (
                    *x,
                    a.ln_efficiency(ix[2 * i]) - u.ln_efficiency(ix[2 * i + 1]),
                )
            })
            .collect();
        slope(&pts)
    })
}

/// Where the speed-up curve (log-log, points in sweep order) first reaches
/// `target`: the V_c of the point estimate's crossing, and the V_c range
/// between the crossings of the interval's upper and lower edges.
fn crossing(
    points: &[Point],
    target: f64,
    f: impl Fn(&Point) -> Estimate,
) -> Option<(f64, f64, f64)> {
    let cross = |g: &dyn Fn(&Estimate) -> f64| -> Option<f64> {
        points.windows(2).find_map(|w| {
            let (y0, y1) = (g(&f(&w[0])), g(&f(&w[1])));
            let (x0, x1) = (w[0].vc.value.ln(), w[1].vc.value.ln());
            if y0 < target && y1 >= target && y0 > 0.0 && y1 > 0.0 {
                let s = (target.ln() - y0.ln()) / (y1.ln() - y0.ln());
                Some((x0 + s * (x1 - x0)).exp())
            } else if y0 >= target {
                Some(w[0].vc.value)
            } else {
                None
            }
        })
    };
    let mid = cross(&|e| e.value)?;
    let early = cross(&|e| e.hi).unwrap_or(mid);
    let late = cross(&|e| e.lo).unwrap_or(f64::NAN);
    Some((mid, early, late))
}

/// ESS/s speed-up over efficiency speed-up at one sweep point, jackknife-t
/// (log scale) at `level`.
fn ess_vs_efficiency(a: &MethodRuns, u: &MethodRuns, known: bool, level: f64) -> Estimate {
    let (ra, ru) = (a.ess_rate(known), u.ess_rate(false));
    let runs_a = if known {
        a.known_vc.as_ref().expect("chain")
    } else {
        &a.runs
    };
    interval::jackknife_at(&[a.runs.len(), u.runs.len()], Scale::Log, level, |ix| {
        let ess = interval::mean_of(&ra, ix[0]) / interval::mean_of(&ru, ix[1]);
        let eff = (runs_a.ln_efficiency(ix[0]) - u.runs.ln_efficiency(ix[1])).exp();
        ess / eff
    })
}

/// The run's relative difference (chain − uniform)/reference of each
/// region's mean luminance, Welch at `level`.
fn region_tests(s: &SceneRuns, chain_key: &str, tol: f64, level: f64) -> (Vec<Test>, String) {
    let (c, u) = (s.get(chain_key), s.get(UNIFORM));
    let mut tests = Vec::new();
    let mut parts = Vec::new();
    for (k, name) in s.regions.iter().enumerate() {
        let r = s.reference.regions[k];
        let rel = |m: &MethodRuns| -> Vec<f64> {
            m.stats.iter().map(|x| x.regions[k] / r - 1.0).collect()
        };
        let d = difference_at(&rel(c), &rel(u), level);
        parts.push(format!("{name} {}", d.show()));
        tests.push(d.within(-tol, tol));
    }
    (tests, parts.join("; "))
}

/// The V_c of the chains' uniform samples over the reference's, both intervals.
fn vc_ratio(s: &SceneRuns) -> Estimate {
    let c = s.vc_pooled(true);
    let r = s.reference.vc_interval();
    Estimate {
        value: c.value / r.value,
        lo: c.lo / r.hi,
        hi: c.hi / r.lo,
        n: c.n.min(r.n),
    }
}

/// The reference's noise over the smallest error compared on the scene (at
/// the last checkpoint, RMS over runs), both intervals.
fn floor_ratio(s: &SceneRuns) -> (Estimate, String) {
    let mut smallest: Option<(Estimate, String)> = None;
    for m in &s.methods {
        for (runs, what) in [(Some(&m.runs), ""), (m.known_vc.as_ref(), ", V_c known")] {
            let Some(runs) = runs else { continue };
            let e = runs.rms().last().expect("checkpoints").error;
            if smallest.as_ref().is_none_or(|(b, _)| e.value < b.value) {
                smallest = Some((e, format!("{}{what}", m.label)));
            }
        }
    }
    let (e, who) = smallest.expect("methods");
    let r = s.reference.noise();
    (
        Estimate {
            value: r.value / e.value,
            lo: r.lo / e.hi,
            hi: r.hi / e.lo.max(1e-300),
            n: r.n.min(e.n),
        },
        format!(
            "`{}`{}: reference rRMSE {} vs {} of {who}",
            s.name,
            s.side.map_or(String::new(), |x| format!(" (side {x})")),
            r.show(),
            e.show()
        ),
    )
}

fn judge(run: &RunOf<AdaptivePhoton>) -> Vec<Claim> {
    let (p, m) = (&run.params, &run.measurements);
    let mut claims = Vec::new();
    let target = p.speedup_target;
    let points = sweep_points(run);
    let vcs = |f: &dyn Fn(&Point) -> Estimate| -> Vec<(f64, Estimate)> {
        points.iter().map(|pt| (pt.vc.value, f(pt))).collect()
    };
    let listing = |f: &dyn Fn(&Point) -> Estimate| {
        points
            .iter()
            .map(|pt| format!("{} at V_c {}", f(pt).show(), num(pt.vc.value)))
            .collect::<Vec<_>>()
            .join("; ")
    };

    // --- Speed-up against visibility.
    for (known, what) in [(false, ""), (true, " with V_c known")] {
        let slope_e = speedup_slope(run, known);
        let f: &dyn Fn(&Point) -> Estimate = if known {
            &|pt| pt.known
        } else {
            &|pt| pt.speedup
        };
        let lead = if known {
            "Diagnostic (V_c known, the chain's average scaled by the exact V_c instead of V̂_c): "
        } else {
            ""
        };
        claims.push(
            Claim::new(
                format!(
                    "{lead}the speed-up of adaptive MCMC over uniform photon tracing{what} grows as V_c falls: the slope of ln(speed-up) against ln V_c over the slit family is negative"
                ),
                slope_e.below(0.0),
                format!(
                    "fitted slope {} over {} V_c from {} to {}; speed-up = efficiency ratio 1/(MSE·t) each fitted over its last decade: {}",
                    slope_e.show(),
                    points.len(),
                    num(points.first().map_or(f64::NAN, |x| x.vc.value)),
                    num(points.last().map_or(f64::NAN, |x| x.vc.value)),
                    listing(f)
                ),
            )
            .timed(),
        );
        let above = |level: f64| -> Vec<Test> {
            sweep_points_at(run, level)
                .iter()
                .map(|pt| {
                    let regime = if known { &pt.regime_known } else { &pt.regime };
                    f(pt).above(target).unless(regime.clone())
                })
                .collect()
        };
        let strict = above(bonferroni(points.len()));
        let at = strict.iter().position(|t| t.status == Status::Holds);
        let largest = vcs(f)
            .into_iter()
            .map(|(_, e)| e)
            .max_by(|a, b| a.value.total_cmp(&b.value));
        let cross = crossing(&points, target, f);
        let where_ = match (at, cross) {
            (Some(i), _) => format!(
                "first wholly above {target}× at the Bonferroni level at V_c = {} (Clopper–Pearson)",
                points[i].vc.show()
            ),
            (None, Some((mid, early, late))) => format!(
                "the curve reaches {target}× at V_c ≈ {} (its interval's edges reach it between V_c {} and {}) but no point's Bonferroni interval is wholly above",
                num(mid),
                num(early),
                if late.is_nan() {
                    "beyond the sweep".into()
                } else {
                    num(late)
                }
            ),
            (None, None) => format!(
                "not within the sweep (largest speed-up {})",
                largest.map_or(String::new(), |e| e.show())
            ),
        };
        claims.push(
            Claim::any(
                format!(
                    "{lead}the speed-up{what} reaches {target}× somewhere in the slit family (V_c from ≈1e-2 to ≈1e-5)"
                ),
                above,
                format!("{where_}; some point above at the Bonferroni level over the {} points holds it, every point below fails it", points.len()),
            )
            .timed(),
        );
    }

    // --- ESS and efficiency tell the same story.
    for (known, what) in [
        (false, "the method's estimate (V̂_c)"),
        (true, "the chain's average with V_c known"),
    ] {
        let tests_at = |level: f64| -> Vec<Test> {
            m.sweep
                .iter()
                .map(|s| {
                    ess_vs_efficiency(s.get(ADAPTIVE), s.get(UNIFORM), known, level)
                        .within(0.5, 2.0)
                })
                .collect()
        };
        let tests = tests_at(interval::LEVEL);
        let shown: Vec<String> = tests
            .iter()
            .zip(&points)
            .map(|(t, pt)| {
                format!(
                    "{} at V_c {}",
                    t.estimate.map_or(String::new(), |e| e.show()),
                    num(pt.vc.value)
                )
            })
            .collect();
        claims.push(
            Claim::every(
                format!(
                    "The per-point batch-means ESS per second and the measured efficiency tell the same story for {what}: at every V_c the ESS/s speed-up is within 2× of the efficiency speed-up"
                ),
                tests_at,
                format!("(ESS/s speed-up) / (efficiency speed-up): {}", shown.join("; ")),
            )
            .timed(),
        );
    }

    // --- The reference is not the floor.
    let mut tests = Vec::new();
    let mut ev = Vec::new();
    for s in m.sweep.iter().chain([&m.two_slits, &m.open]) {
        let (e, text) = floor_ratio(s);
        tests.push(e.below(1.0 / 3.0));
        ev.push(format!("{text} (ratio {})", e.show()));
    }
    claims.push(Claim::all(
        "Every reference is not the floor: its own relative RMSE is at most a third of the smallest error it is compared with",
        tests,
        ev.join("; "),
    ));

    // --- V_c.
    let mut tests = Vec::new();
    let mut ev = Vec::new();
    for s in [m.theta_scene(p), &m.two_slits, &m.open] {
        let r = vc_ratio(s);
        tests.push(r.within(0.95, 1.05));
        ev.push(format!(
            "`{}`: chains {} vs reference {} (ratio {})",
            s.name,
            s.vc_pooled(true).show(),
            s.reference.vc_interval().show(),
            r.show()
        ));
    }
    claims.push(Claim::all(
        "The chains' V_c (their uniform samples) agrees with the reference's within 5% on `slit`, `two-slits` and `open`",
        tests,
        format!("{}; Clopper–Pearson for the chains' pooled counts, normal for the reference", ev.join("; ")),
    ));

    // --- The θ study.
    let slit = m.theta_scene(p);
    for (key, target) in [
        (ADAPTIVE, p.target_acceptance),
        (ALT_TARGET, p.alt_target_acceptance),
    ] {
        let o = slit.get(key);
        let cumulative = o.last_chain(|c| Some(c.acceptance));
        let last = o.last_chain(|c| c.recent_acceptance);
        let a = interval::mean(&cumulative);
        let recent = interval::mean(&last);
        let theta = interval::mean(&o.last_chain(|c| Some(c.theta)));
        claims.push(Claim::every(
            format!("On `slit` the adaptation drives the acceptance rate to its target {target}"),
            |level| {
                vec![
                    interval::mean_at(&cumulative, level).equals(target, 0.03),
                    interval::mean_at(&last, level).equals(target, 0.05),
                ]
            },
            format!(
                "cumulative acceptance {}, over the last checkpoint interval {} (final θ {}); Student t over runs (one chain's accept decisions are not independent, so not Clopper–Pearson); claims ±0.03 and ±0.05",
                a.show(),
                recent.show(),
                theta.show()
            ),
        ));
    }
    let fixed: Vec<&MethodRuns> = p
        .fixed_thetas
        .iter()
        .map(|&t| slit.get(&fixed_key(t)))
        .collect();
    let ada = slit.get(ADAPTIVE);
    let alt = slit.get(ALT_TARGET);
    let effs = |pick: &dyn Fn(&MethodRuns) -> &Runs| -> String {
        fixed
            .iter()
            .map(|r| {
                format!(
                    "θ = {}: {}",
                    r.label.trim_start_matches("fixed θ = "),
                    pick(r).efficiency().show()
                )
            })
            .collect::<Vec<_>>()
            .join("; ")
    };
    for (kn, what) in [(false, ""), (true, " with V_c known")] {
        let pick: &dyn Fn(&MethodRuns) -> &Runs = if kn { &known_runs } else { &own_runs };
        let lead = if kn { "Diagnostic: " } else { "" };
        let runs: Vec<&Runs> = fixed.iter().map(|r| pick(r)).collect();
        // "Varies by more than 2×" is "some pair differs by more than 2×";
        // "within 1.25× of the best" is "at least 0.8× every fixed θ".
        let pairs: Vec<(usize, usize)> = (0..runs.len())
            .flat_map(|i| (i + 1..runs.len()).map(move |j| (i, j)))
            .collect();
        let effs_now: Vec<f64> = runs.iter().map(|r| r.efficiency().value).collect();
        let spread = effs_now.iter().copied().fold(0.0, f64::max)
            / effs_now.iter().copied().fold(f64::INFINITY, f64::min);
        claims.push(
            Claim::any(
                format!(
                    "{lead}on `slit` the choice of a fixed θ matters{what}: from θ = {} to {} the efficiency varies by more than 2×",
                    p.fixed_thetas.iter().cloned().fold(f64::INFINITY, f64::min),
                    p.fixed_thetas.iter().cloned().fold(0.0, f64::max)
                ),
                |level| {
                    pairs
                        .iter()
                        .map(|&(i, j)| {
                            efficiency_ratio_at(runs[i], runs[j], level)
                                .outside(0.5, 2.0)
                                .unless(off_regime(("one θ", runs[i]), ("another", runs[j])))
                        })
                        .collect()
                },
                format!(
                    "largest / smallest efficiency {}; the estimate is the pair of fixed θ that decides; efficiencies 1/(rRMSE²·s): {}",
                    num(spread),
                    effs(pick)
                ),
            )
            .timed(),
        );
        claims.push(
            Claim::every(
                format!("{lead}on `slit` the adaptive θ needs no tuning{what}: its efficiency is within 1.25× of the best fixed θ's"),
                |level| {
                    runs.iter()
                        .map(|r| {
                            efficiency_ratio_at(pick(ada), r, level)
                                .above(0.8)
                                .unless(off_regime(("adaptive", pick(ada)), ("fixed θ", r)))
                        })
                        .collect()
                },
                format!(
                    "adaptive / the fixed θ that decides; adaptive {}",
                    pick(ada).efficiency().show()
                ),
            )
            .timed(),
        );
        let r = efficiency_ratio(pick(ada), pick(alt));
        let regime = off_regime(("target", pick(ada)), ("alternative target", pick(alt)));
        claims.push(
            Claim::new(
                format!(
                    "{lead}on `slit` target acceptance {} is more efficient than {}{what}",
                    p.target_acceptance, p.alt_target_acceptance
                ),
                r.above(1.0).unless(regime),
                format!(
                    "efficiency ratio target {} / target {}: {}",
                    p.target_acceptance,
                    p.alt_target_acceptance,
                    r.show()
                ),
            )
            .timed(),
        );
    }
    let fc = |o: &MethodRuns| {
        o.stats
            .iter()
            .map(RunStats::fraction_contributing)
            .collect::<Vec<_>>()
    };
    let frac = ratio_of_means(&fc(ada), &fc(slit.get(UNIFORM)));
    claims.push(Claim::new(
        "On `slit` most of uniform tracing's paths are wasted, the chain's are not: its fraction of contributing traced paths is ≥ 10× higher",
        frac.above(10.0),
        format!(
            "ratio of mean fractions {} (chain {}, uniform {})",
            frac.show(),
            num(metro::stats::mean(&fc(ada))),
            num(metro::stats::mean(&fc(slit.get(UNIFORM))))
        ),
    ));

    // --- Agreement with uniform tracing, per surface region.
    for (s, key) in [
        (slit, ADAPTIVE),
        (&m.two_slits, ADAPTIVE),
        (&m.open, ADAPTIVE),
    ] {
        let (_, text) = region_tests(s, key, 0.05, interval::LEVEL);
        claims.push(Claim::every(
            format!(
                "On `{}` adaptive MCMC and uniform photon tracing agree within 5% on every surface (mean radiance per region, V̂_c included)",
                s.name
            ),
            |level| region_tests(s, key, 0.05, level).0,
            format!(
                "(chain − uniform) / reference, Welch over {} regions: {text}",
                s.regions.len()
            ),
        ));
    }

    // --- two-slits: replica exchange.
    let two = &m.two_slits;
    let share = two.reference.share_light0;
    let dev = |o: &MethodRuns| -> Vec<f64> {
        o.stats
            .iter()
            .map(|s| (s.share_light0 - share).abs())
            .collect()
    };
    let (re, nore) = (two.get(ADAPTIVE), two.get(NO_RE));
    let (d_re, d_no) = (interval::mean(&dev(re)), interval::mean(&dev(nore)));
    claims.push(Claim::every(
        "Without replica exchange the `two-slits` estimate is biased: each chain stays with the light it started from",
        |level| {
            vec![
                interval::mean_at(&dev(nore), level).above(0.2),
                interval::mean_at(&dev(re), level).below(0.1),
            ]
        },
        format!(
            "share of iterations on light 0: reference {}; mean |deviation| without replica exchange {}, with {} (light switches per run without: {})",
            num(share),
            d_no.show(),
            d_re.show(),
            nore.stats.iter().map(|s| s.light_switches.to_string()).collect::<Vec<_>>().join(", ")
        ),
    ));

    // --- closed.
    let c = &m.closed;
    let one_line = !c.message.contains('\n');
    let counted = c
        .message
        .contains(&format!(" in {} uniform samples", c.bound));
    claims.push(
        Claim::new(
            "V_c = 0 is a clear error in bounded time, not an endless loop",
            Test::fact(c.bad_input && one_line && counted, 1),
            format!(
                "`closed` scene: {} uniform tries in {} s → \"{}\"",
                c.bound,
                num(c.seconds.0),
                c.message
            ),
        )
        .timed(),
    );
    claims
}

// ---------------------------------------------------------------- drawing

/// What bounds the speed-up at one sweep point once V̂_c's error dominates.
struct Cap {
    /// mean(Y²)/mean(Y)² of the reference.
    g: f64,
    /// Uniform tracing's rRMSE² · (visible paths).
    k: f64,
    /// Cost of a chain iteration over that of a uniform path.
    cost: f64,
    /// k · c_u / (G · c_c).
    cap: f64,
    /// 1 − MSE(V_c known) / MSE of the chain at its last checkpoint.
    vhat_share: f64,
}

fn save_png(
    film: &metro::render::Film,
    dir: &std::path::Path,
    stem: &str,
    exposure: f64,
    scale: usize,
) -> Result<String> {
    let name = format!("{stem}.png");
    film.save_png_scaled(dir.join(&name), exposure, scale as u32)
        .map_err(|e| Error::failed(format!("writing {name}: {e}")))?;
    Ok(name)
}

fn save_error_png(
    film: &metro::render::Film,
    dir: &std::path::Path,
    stem: &str,
    max: f64,
    scale: usize,
) -> Result<String> {
    let name = format!("{stem}.png");
    film.save_png_false_colour_scaled(dir.join(&name), max, scale as u32)
        .map_err(|e| Error::failed(format!("writing {name}: {e}")))?;
    Ok(name)
}

/// Exposure that puts the reference's 98th percentile at 0.8.
fn exposure_of(reference: &metro::render::Film) -> f64 {
    let y: Vec<f64> = reference
        .pixels()
        .iter()
        .map(|&p| metro::render::luminance(p))
        .collect();
    let q = metro::stats::rank_quantile(&y, 0.98);
    if q > 0.0 { 0.8 / q } else { 1.0 }
}

/// A method's RMS error over runs against time, its 95% band.
fn curve_line(name: String, runs: &Runs) -> Line {
    Line::mean_vs_time(name, &runs.rms())
}

/// An error-vs-time panel of some methods of a scene, the reference floor
/// drawn as its own line.
fn panel(
    s: &SceneRuns,
    title: &str,
    lines: Vec<Line>,
    dir: &std::path::Path,
    stem: &str,
) -> Result<String> {
    let mut chart = LineChart::new(
        format!("{}: {title}", s.name),
        "run time of one run (s)",
        "relative RMSE at the measurement points (RMS over runs)",
    )
    .log_log()
    .legend_at(Corner::UpperRight)
    .hline(s.reference.noise_rrmse, "reference's own rRMSE (the floor)");
    for l in lines {
        chart = chart.line(l);
    }
    chart.save(dir, stem)
}

fn draw(run: &RunOf<AdaptivePhoton>, _claims: &[Claim], report: &mut Report) -> Result<()> {
    let (p, m) = (&run.params, &run.measurements);
    let dir = report.dir().to_path_buf();
    let scale = p.image_scale;
    let width = |img: &Image| img.width * scale;

    report.text(&format!(
        "A photon path is a deterministic function of u ∈ [0,1)^D (light choice, emission position and \
         direction, then per diffuse bounce a Russian-roulette number and two direction numbers; at most {b} \
         bounces, coordinates created lazily). Measurement points: the first camera hit of each of the \
         {res}×{res} pixels; a photon within R = {r} (room width 1) on the same surface contributes \
         flux·ρ/π/(πR²). V(u) = 1 if any photon of the path reaches any measurement point. Each chain \
         iteration draws a uniform u_I; if V(u_I) = 1 the chain jumps to it (replica exchange), otherwise \
         every coordinate of the current u moves by ±ξ^(1/θ+1) (wrapped into [0,1)) and the move is accepted \
         iff the new path is visible; the current path's photons are recorded each iteration and the sum is \
         scaled by V̂_c/N, V̂_c = visible/all uniform samples (the start search included). Adaptive θ: \
         θ ← θ + (A − target)/i from θ = 1. \n\n\
         **Error** is the relative RMSE of the luminance at the measurement points (RMSE / mean radiance) \
         against the reference; curves are its root mean square over {runs} independent runs per method, \
         with 95% bands. **Run time** is the wall-clock time of one run (single thread, as many runs at a time as \
         the run has threads, the chain's start search included; all methods' runs are interleaved so that \
         they share the machine's load). **Efficiency** is 1/(MSE·t) fitted over the last decade of each \
         curve; the **speed-up** of A over B is their efficiency ratio, with a bootstrap interval over runs — \
         \"k× sooner\" and \"better at equal time\" mean only this. \n\n\
         **Reference treatment: the reference is not the floor** — its own relative RMSE (estimated from \
         {batches} independent batches, with a chi-square interval of batches − 1 degrees of freedom) is \
         required to be at most a third of the smallest error compared on its scene (a claim below); no \
         variance is subtracted, so measured MSEs include the reference's (at most 1/9 of the smallest). \
         The references of the `slit` family and `two-slits` are photon tracing *aimed* through the \
         openings (each path's emission direction importance-sampled towards the hole its black chamber \
         lets it through, so no path is wasted); `open`'s is uniform photon tracing. Neither is a method \
         under comparison. \n\n\
         **V_c known** (diagnostic): the same chain runs with their average scaled by the reference's V_c \
         instead of their own V̂_c, so that what the mutations achieve is seen apart from the normalisation. \
         **ESS**: per run, the spread of {eb} batch estimates of every point's luminance gives the variance of \
         the run's estimate; the ESS is the number of independent visible paths of uniform photon tracing \
         with the same summed per-point variance, Σ_j w_j / Σ_j Var(Ŷ_j), w_j = V_c² E[x_j²] − V_c³ E[x_j]² (x_j: \
         what one visible path gives point j); for the chain, Var(Ŷ_j) = V̂_c² Var(m̂_j) + m̂_j² Var(V̂_c), the \
         batches giving Var(m̂_j) and V̂_c's binomial variance its scale error (`src/photon/batches.rs`).",
        b = photon::MAX_BOUNCES,
        res = p.resolution,
        r = p.radius,
        runs = p.runs,
        batches = p.reference_batches,
        eb = p.ess_batches,
    ));

    // --- Speed-up against visibility.
    report.heading("Speed-up against visibility (the `slit` family)");
    let points = sweep_points(run);
    let band = |f: &dyn Fn(&Point) -> Estimate| -> Vec<(f64, f64, f64)> {
        points
            .iter()
            .filter(|pt| f(pt).lo.is_finite() && f(pt).hi.is_finite())
            .map(|pt| (pt.vc.value, f(pt).lo.max(1e-3), f(pt).hi))
            .collect()
    };
    let line_of = |f: &dyn Fn(&Point) -> Estimate| -> Vec<(f64, f64)> {
        points.iter().map(|pt| (pt.vc.value, f(pt).value)).collect()
    };
    let slope_a = speedup_slope(run, false);
    let slope_k = speedup_slope(run, true);
    let fit = |f: &dyn Fn(&Point) -> Estimate, s: f64| -> Vec<(f64, f64)> {
        let xs: Vec<f64> = points.iter().map(|pt| pt.vc.value.ln()).collect();
        let ys: Vec<f64> = points.iter().map(|pt| f(pt).value.ln()).collect();
        let (mx, my) = (metro::stats::mean(&xs), metro::stats::mean(&ys));
        [
            xs.iter().cloned().fold(f64::INFINITY, f64::min),
            xs.iter().cloned().fold(f64::NEG_INFINITY, f64::max),
        ]
        .iter()
        .map(|&x| (x.exp(), (my + s * (x - mx)).exp()))
        .collect()
    };
    let speed: &dyn Fn(&Point) -> Estimate = &|pt| pt.speedup;
    let known: &dyn Fn(&Point) -> Estimate = &|pt| pt.known;
    let fig_speedup = LineChart::new(
        "Speed-up of adaptive MCMC over uniform photon tracing against V_c",
        "V_c (fraction of uniform photon paths that are visible; Clopper–Pearson intervals in the table)",
        "efficiency ratio adaptive / uniform (95% band)",
    )
    .log_log()
    .legend_at(Corner::UpperRight)
    .hline(p.speedup_target, format!("{}×", p.speedup_target))
    .hline(1.0, "1× (equal efficiency)")
    .line(Line::new("adaptive MCMC (its estimate, with estimated V_c)", line_of(speed)).with_band(band(speed)).markers())
    .line(Line::new(format!("fit, slope {}", num(slope_a.value)), fit(speed, slope_a.value)).dashed())
    .line(Line::new("diagnostic: chain average with V_c known", line_of(known)).with_band(band(known)).markers())
    .line(Line::new(format!("fit, slope {}", num(slope_k.value)), fit(known, slope_k.value)).dashed())
    .save(&dir, "speedup_vs_vc")?;
    report.series("speedup_vs_vc", &line_of(speed));
    report.series("speedup_known_vc_vs_vc", &line_of(known));
    report.series(
        "speedup_vs_vc:lo",
        &points
            .iter()
            .map(|pt| (pt.vc.value, pt.speedup.lo))
            .collect::<Vec<_>>(),
    );
    report.series(
        "speedup_vs_vc:hi",
        &points
            .iter()
            .map(|pt| (pt.vc.value, pt.speedup.hi))
            .collect::<Vec<_>>(),
    );

    // Efficiencies themselves: uniform ∝ V_c, the chain's.
    let mut eff_lines = Vec::new();
    let mut sweep_rows = Vec::new();
    let mut results = Vec::new();
    let (mut eu, mut ea, mut ek) = (Vec::new(), Vec::new(), Vec::new());
    let mut model = Vec::new();
    for (s, pt) in m.sweep.iter().zip(&points) {
        let (a, u) = (s.get(ADAPTIVE), s.get(UNIFORM));
        let e_u = u.runs.efficiency();
        let e_a = a.runs.efficiency();
        let kn = a.known_vc.as_ref().expect("chain");
        let e_k = kn.efficiency();
        eu.push((pt.vc.value, e_u.value));
        ea.push((pt.vc.value, e_a.value));
        ek.push((pt.vc.value, e_k.value));
        let ess_u = interval::mean(&u.ess_rate(false));
        let ess_a = interval::mean(&a.ess_rate(false));
        let ess_k = interval::mean(&a.ess_rate(true));
        let ess_ratio = ratio_of_means(&a.ess_rate(false), &u.ess_rate(false));
        // The share of the chain's MSE that is V̂_c's: 1 − MSE(V_c known)/MSE.
        let last = |r: &Runs| r.rms().last().expect("checkpoints").error.value;
        let vhat_share = 1.0 - (last(kn) / last(&a.runs)).powi(2);
        let tau: Vec<f64> = a
            .stats
            .iter()
            .filter_map(|x| x.ess_average.map(|e| p.chain_iterations as f64 / e))
            .collect();
        let tau = interval::mean(&tau);
        let slope_u = u.runs.time_slope();
        let slope_ch = a.runs.time_slope();
        // Uniform tracing's rRMSE² · (visible paths) = k, the cost of a
        // path and of an iteration: the speed-up once V̂_c's error dominates
        // the chain's is k·c_u / (G·c_c).
        let finals = u.runs.final_errors();
        let k = metro::stats::mean(
            &finals
                .iter()
                .zip(&u.stats)
                .map(|(e, st)| e * e * st.uniform_visible as f64)
                .collect::<Vec<_>>(),
        );
        let c_u = metro::stats::median(&u.final_seconds()) / p.uniform_paths as f64;
        let c_c = metro::stats::median(&a.final_seconds()) / p.chain_iterations as f64;
        let cap = k * c_u / (s.reference.g * c_c);
        model.push(Cap {
            g: s.reference.g,
            k,
            cost: c_c / c_u,
            cap,
            vhat_share,
        });
        sweep_rows.push(vec![
            num(s.side.unwrap_or(f64::NAN)),
            pt.vc.show(),
            s.reference.vc_interval().show(),
            num(s.reference.g),
            pt.speedup.show(),
            pt.known.show(),
            format!(
                "{} / {} / {}",
                num(ess_u.value),
                num(ess_a.value),
                num(ess_k.value)
            ),
            ess_ratio.show(),
            format!("{:.0}%", 100.0 * vhat_share),
            num(k),
            num(c_c / c_u),
            num(cap),
            tau.show(),
            format!("{} / {}", num(slope_u.value), num(slope_ch.value)),
        ]);
        results.push(serde_json::json!({
            "side": s.side,
            "vc": pt.vc,
            "vc_reference": s.reference.vc_interval(),
            "g": s.reference.g,
            "speedup": pt.speedup,
            "speedup_known_vc": pt.known,
            "efficiency_uniform": e_u,
            "efficiency_adaptive": e_a,
            "efficiency_adaptive_known_vc": e_k,
            "ess_per_s_uniform": ess_u,
            "ess_per_s_adaptive": ess_a,
            "ess_per_s_adaptive_known_vc": ess_k,
            "ess_speedup": ess_ratio,
            "vhat_share_of_chain_mse": vhat_share,
            "k_uniform": k,
            "cost_iteration_over_path": c_c / c_u,
            "speedup_cap_k_cu_over_g_cc": cap,
            "tau_iterations": tau,
            "time_slope_uniform": slope_u,
            "time_slope_adaptive": slope_ch,
        }));
    }
    eff_lines.push(Line::new("uniform photon tracing", eu.clone()).markers());
    eff_lines.push(Line::new("adaptive MCMC (estimated V_c)", ea.clone()).markers());
    eff_lines.push(
        Line::new("adaptive MCMC, V_c known (diagnostic)", ek.clone())
            .dashed()
            .markers(),
    );
    let mut eff_chart = LineChart::new(
        "Efficiency 1/(rRMSE²·t) against V_c",
        "V_c",
        "efficiency (1 / (rRMSE² · s))",
    )
    .log_log()
    .legend_at(Corner::LowerRight);
    for l in eff_lines {
        eff_chart = eff_chart.line(l);
    }
    let fig_eff = eff_chart.save(&dir, "efficiency_vs_vc")?;
    report.series("efficiency_vs_vc:uniform", &eu);
    report.series("efficiency_vs_vc:adaptive", &ea);
    report.series("efficiency_vs_vc:adaptive_known_vc", &ek);
    report.figures_side_by_side(&[
        (
            fig_speedup,
            "speed-up (efficiency ratio) against V_c, log–log, with fitted slopes".into(),
        ),
        (fig_eff, "the efficiencies behind it".into()),
    ]);
    report.result(
        "speedup_vs_vc",
        serde_json::json!({
            "slope": slope_a,
            "slope_known_vc": slope_k,
            "crossing_target": crossing(&points, p.speedup_target, |pt| pt.speedup),
            "crossing_target_known_vc": crossing(&points, p.speedup_target, |pt| pt.known),
            "points": results,
        }),
    );
    report.table(
        &[
            "hole side",
            "V_c (runs, Clopper–Pearson)",
            "V_c (reference, aimed)",
            "G = mean(Y²)/mean(Y)²",
            "speed-up",
            "speed-up, V_c known",
            "ESS/s uniform / adaptive / adaptive with V_c known",
            "ESS/s speed-up",
            "share of the chain's MSE from V̂_c",
            "k = rRMSE²·visible paths (uniform)",
            "cost of an iteration / a uniform path",
            "cap k·c_u/(G·c_c)",
            "τ of the chain's average (iterations)",
            "slope of ln MSE vs ln t: uniform / adaptive",
        ],
        &sweep_rows,
    );
    report.text(&format!(
        "Each point: {runs} runs of each method, {up} uniform paths or {ci} chain iterations per run. \
         The share of the chain's MSE from V̂_c is 1 − MSE(V_c known)/MSE at the last checkpoint; \
         a relative error ε of V̂_c adds ε²·G to the squared relative RMSE, and ε² ≈ 1/(N·V_c) after \
         N iterations (one uniform sample each) — the same 1/V_c that uniform tracing pays. \
         τ = iterations / (classical ESS of the chain's average). A time slope near −1 says MSE ∝ 1/t held \
         over the last decade, where the efficiency is fitted.",
        runs = p.runs,
        up = p.uniform_paths,
        ci = p.chain_iterations
    ));
    // The V_c where V̂_c's error could dominate: below 2e-3.
    let small: Vec<(&Cap, &Point)> = model
        .iter()
        .zip(&points)
        .filter(|(_, pt)| pt.vc.value < 2e-3)
        .collect();
    let range = |f: &dyn Fn(&Cap) -> f64| {
        let v: Vec<f64> = small.iter().map(|(x, _)| f(x)).collect();
        let (lo, hi) = v
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                (a.min(x), b.max(x))
            });
        format!("{}–{}", num(lo), num(hi))
    };
    let in_order = |f: &dyn Fn(&Cap) -> f64| {
        small
            .iter()
            .map(|(x, _)| num(f(x)))
            .collect::<Vec<_>>()
            .join(", ")
    };
    report.heading("What limits the speed-up");
    report.text(&format!(
        "The chain's average is what the mutations improve, and it improves on uniform tracing the more, \
         the smaller V_c (the V_c-known speed-up, fitted slope {sk} in log–log). The chain's estimate is \
         that average times V̂_c, the fraction of its own uniform samples that were visible — one per \
         iteration, and an iteration costs {cost}× a uniform path (a uniform path plus, mostly, a visible \
         mutated one that bounces on in the room). So in equal time V̂_c rests on that many times fewer \
         samples than uniform tracing's own normalisation, and its relative error ε (ε² ≈ 1/(N·V_c)) shifts \
         the whole image, adding ε²·G to the squared relative RMSE, G = mean(Y²)/mean(Y)² (the lamp's \
         pinhole image on the floor is bright). Uniform tracing's squared relative RMSE is k/(visible \
         paths), k = rRMSE²·(visible paths) measured (each photon reaches the points of a disc of radius \
         R). At the V_c below 2e-3 ({vcs}): V̂_c's error is {shares} of the chain's MSE; G = {g}; k = {k}; \
         so the speed-up tends to k·c_u/(G·c_c) = {cap}, in which V_c does not appear: the 1/V_c that \
         uniform tracing pays per visible path, the chain pays for its V̂_c. Measured speed-up over that \
         cap: {vs}. Over the whole family the measured speed-up's fitted slope is {sa}.",
        sk = num(slope_k.value),
        sa = num(slope_a.value),
        cost = range(&|x| x.cost),
        vcs = small.iter().map(|(_, pt)| num(pt.vc.value)).collect::<Vec<_>>().join(", "),
        shares = small
            .iter()
            .map(|(x, _)| format!("{:.0}%", 100.0 * x.vhat_share))
            .collect::<Vec<_>>()
            .join(", "),
        g = in_order(&|x| x.g),
        k = in_order(&|x| x.k),
        cap = in_order(&|x| x.cap),
        vs = small
            .iter()
            .map(|(x, pt)| num(pt.speedup.value / x.cap))
            .collect::<Vec<_>>()
            .join(", "),
    ));
    let mut refs = Vec::new();
    for (i, s) in m.sweep.iter().enumerate() {
        let film = s.reference_image.to_film(Filter::Box);
        let stem = format!("family{i}");
        refs.push((
            save_png(&film, &dir, &stem, exposure_of(&film), 2)?,
            format!(
                "side {}, V_c {}",
                num(s.side.unwrap_or(f64::NAN)),
                num(s.reference.vc)
            ),
        ));
    }
    report.text("The references of the family (each tone-mapped on its own, so the hole's light is visible at every V_c):");
    report.images_side_by_side(&refs, 2 * m.sweep[0].reference_image.width);

    // --- The θ study scene (slides 70–71).
    let slit = m.theta_scene(p);
    scene_images(report, slit, scale, width(&slit.reference_image))?;
    report.heading("`slit`: error against time, one panel per group of methods");
    let (u, a) = (slit.get(UNIFORM), slit.get(ADAPTIVE));
    let known = known_runs;
    let f1 = panel(
        slit,
        "uniform vs adaptive",
        vec![
            curve_line(u.label.clone(), &u.runs).markers(),
            curve_line(a.label.clone(), &a.runs),
            curve_line(format!("{}, V_c known", a.label), known(a)).dashed(),
        ],
        &dir,
        "slit_uniform_vs_adaptive",
    )?;
    let mut fixed_lines = vec![curve_line(a.label.clone(), &a.runs)];
    let mut fixed_known = vec![curve_line(a.label.clone(), known(a))];
    for (i, &t) in p.fixed_thetas.iter().enumerate() {
        let r = slit.get(&fixed_key(t));
        let mut l = curve_line(r.label.clone(), &r.runs).dashed();
        let mut k = curve_line(r.label.clone(), known(r)).dashed();
        if i % 2 == 1 {
            l = l.markers();
            k = k.markers();
        }
        fixed_lines.push(l);
        fixed_known.push(k);
    }
    let f2 = panel(
        slit,
        "fixed θ vs adaptive (their estimates)",
        fixed_lines,
        &dir,
        "slit_fixed_theta",
    )?;
    let f3 = panel(
        slit,
        "fixed θ vs adaptive, V_c known (diagnostic)",
        fixed_known,
        &dir,
        "slit_fixed_theta_known_vc",
    )?;
    let alt = slit.get(ALT_TARGET);
    let f4 = panel(
        slit,
        "target acceptance",
        vec![
            curve_line(a.label.clone(), &a.runs),
            curve_line(alt.label.clone(), &alt.runs).markers(),
            curve_line(format!("{}, V_c known", a.label), known(a)).dashed(),
            curve_line(format!("{}, V_c known", alt.label), known(alt))
                .dashed()
                .markers(),
        ],
        &dir,
        "slit_targets",
    )?;
    report.figures_side_by_side(&[(f1, "uniform vs adaptive".into()), (f2, "fixed θ".into())]);
    report.figures_side_by_side(&[
        (f3, "fixed θ, V_c known".into()),
        (f4, "target acceptance".into()),
    ]);
    for mr in &slit.methods {
        report.series(
            &format!("error_vs_time:slit:{}", mr.key),
            &vs_time(&mr.runs.rms()),
        );
        if let Some(k) = &mr.known_vc {
            report.series(
                &format!("error_vs_time:slit:{}:known_vc", mr.key),
                &vs_time(&k.rms()),
            );
        }
    }
    method_table(report, slit);

    // θ and acceptance traces.
    report.heading("Adaptation on `slit`: θ and acceptance over iterations");
    let mut theta_chart = LineChart::new(
        "slit: mutation size θ over the chain (mean of runs)",
        "chain iterations",
        "θ (mean |Δ| = θ/(1+2θ))",
    )
    .log_log()
    .legend_at(Corner::LowerLeft);
    let mut acc_chart = LineChart::new(
        "slit: acceptance rate of the adaptive chains' mutations (mean of runs)",
        "chain iterations",
        "acceptance rate",
    )
    .log_x()
    .legend_at(Corner::MiddleRight)
    .hline(
        p.target_acceptance,
        format!("target {}", p.target_acceptance),
    )
    .hline(
        p.alt_target_acceptance,
        format!("target {}", p.alt_target_acceptance),
    );
    for (i, mr) in slit.chains().enumerate() {
        let n = mr.stats[0].chain.len();
        let mean_of = |f: &dyn Fn(&ChainPoint) -> Option<f64>| -> Vec<(f64, f64)> {
            (0..n)
                .filter_map(|k| {
                    let v: Vec<f64> = mr.stats.iter().filter_map(|s| f(&s.chain[k])).collect();
                    (!v.is_empty()).then(|| {
                        (
                            mr.stats[0].chain[k].iterations as f64,
                            metro::stats::mean(&v),
                        )
                    })
                })
                .collect()
        };
        let theta = mean_of(&|c| Some(c.theta));
        let acc = mean_of(&|c| c.recent_acceptance);
        let style = |l: Line| if i % 2 == 1 { l.dashed() } else { l };
        theta_chart = theta_chart.line(style(Line::new(mr.label.clone(), theta.clone())));
        // Fixed θ keep their acceptance (the table has it): only the
        // adaptive rules are drawn, against their targets.
        if mr.key == ADAPTIVE || mr.key == ALT_TARGET {
            acc_chart = acc_chart.line(style(Line::new(mr.label.clone(), acc.clone()).markers()));
        }
        report.series(&format!("theta:slit:{}", mr.key), &theta);
        report.series(&format!("acceptance:slit:{}", mr.key), &acc);
    }
    let f_theta = theta_chart.save(&dir, "slit_theta")?;
    let f_acc = acc_chart.save(&dir, "slit_acceptance")?;
    report.figures_side_by_side(&[
        (f_theta, "θ over iterations".into()),
        (
            f_acc,
            "acceptance since the previous checkpoint (fixed θ: see the table)".into(),
        ),
    ]);

    // --- two-slits and open.
    for (s, title) in [(&m.two_slits, "replica exchange"), (&m.open, "V_c near 1")] {
        scene_images(report, s, scale, width(&s.reference_image))?;
        let mut lines = Vec::new();
        for (i, mr) in s.methods.iter().enumerate() {
            let l = curve_line(mr.label.clone(), &mr.runs);
            lines.push(if i == 0 {
                l.markers()
            } else if i == 2 {
                l.dashed()
            } else {
                l
            });
            report.series(
                &format!("error_vs_time:{}:{}", s.name, mr.key),
                &vs_time(&mr.runs.rms()),
            );
        }
        if let Some(k) = s.get(ADAPTIVE).known_vc.as_ref() {
            lines.push(
                curve_line(format!("{}, V_c known", s.get(ADAPTIVE).label), k)
                    .dashed()
                    .markers(),
            );
        }
        let f = panel(s, title, lines, &dir, &format!("{}_rmse_vs_time", s.name))?;
        report.figure(&f, &format!("{}: error against time", s.name));
        method_table(report, s);
        if let Some(nore) = s.methods.iter().find(|mr| mr.key == NO_RE) {
            let (a, b) = (
                interval::mean(&s.get(ADAPTIVE).ess_rate(false)),
                interval::mean(&nore.ess_rate(false)),
            );
            report.text(&format!(
                "The batch-means ESS per second without replica exchange ({}) is about that with it ({}) \
                 although its error does not fall: batches within one run cannot see the island the run \
                 never visits. Only independent runs (the error against the reference, the share of each \
                 light) show it.",
                b.show(),
                a.show()
            ));
        }
    }
    Ok(())
}

/// Reference, equal-time estimates and their error maps of a scene.
fn scene_images(report: &mut Report, s: &SceneRuns, scale: usize, width: usize) -> Result<()> {
    let dir = report.dir().to_path_buf();
    report.heading(&format!("Scene `{}`", s.name));
    let reference = s.reference_image.to_film(Filter::Box);
    let exposure = exposure_of(&reference);
    report.text(&format!(
        "{} measurement points. Reference: {} paths {} in {} batches ({} s when computed); V_c = {}; its own \
         relative RMSE {} (drawn as the floor in the error panels); G = {}.",
        s.points,
        s.reference.paths,
        match s.reference.sampler {
            Sampler::Aimed => "aimed through the openings",
            Sampler::Uniform => "of uniform photon tracing",
        },
        s.reference.batches,
        num(s.reference.seconds.0),
        s.reference.vc_interval().show(),
        s.reference.noise().show(),
        num(s.reference.g)
    ));
    let mut images = vec![(
        save_png(&reference, &dir, &s.reference_image.name, exposure, scale)?,
        "reference".to_string(),
    )];
    let mut errors = Vec::new();
    let films: Vec<_> = s
        .shown
        .iter()
        .map(|x| x.image.to_film(Filter::Box))
        .collect();
    let err_max = films
        .first()
        .map(|f| {
            let e = f.error_map(&reference);
            let y: Vec<f64> = e.pixels().iter().map(|&p| p[0]).collect();
            metro::stats::rank_quantile(&y, 0.98).max(1e-30)
        })
        .unwrap_or(1.0);
    for (x, film) in s.shown.iter().zip(&films) {
        let label = &s.get(&x.key).label;
        images.push((
            save_png(film, &dir, &x.image.name, exposure, scale)?,
            format!("{label} — {} s, rRMSE {}", num(x.seconds.0), num(x.error)),
        ));
        errors.push((
            save_error_png(
                &film.error_map(&reference),
                &dir,
                &format!("{}_error", x.image.name),
                err_max,
                scale,
            )?,
            format!("|error| — {label}"),
        ));
    }
    report.images_side_by_side(&images, width);
    report.images_side_by_side(&errors, width);
    report.text(&format!(
        "Run 0 of each method at its end (the runs are sized for about equal time; same exposure as \
         the reference); below, the absolute luminance error (false colour, black = 0, pale yellow ≥ {} = \
         the 98th percentile of {}'s error). Lights are white; pixels without a measurement point are black. \
         Images are shown at their native size ({}× pixel repetition of the {}×{} measurement points).",
        num(err_max),
        s.shown.first().map_or("the first", |x| x.key.as_str()),
        scale,
        s.reference_image.width,
        s.reference_image.height
    ));
    Ok(())
}

/// The numbers of every method of a scene.
fn method_table(report: &mut Report, s: &SceneRuns) {
    let u = s.get(UNIFORM);
    let mut rows = Vec::new();
    for mr in &s.methods {
        let last = mr.runs.rms().last().expect("checkpoints").error;
        let eff = mr.runs.efficiency();
        let speed = if mr.key == UNIFORM {
            "1".into()
        } else {
            efficiency_ratio(&mr.runs, &u.runs).show()
        };
        let known = mr
            .known_vc
            .as_ref()
            .map_or("–".into(), |k| efficiency_ratio(k, &u.runs).show());
        let chain = |f: &dyn Fn(&ChainPoint) -> Option<f64>| {
            let v = mr.last_chain(f);
            if v.is_empty() {
                "–".into()
            } else {
                interval::mean(&v).show()
            }
        };
        let t = metro::stats::median(&mr.final_seconds());
        let ess = interval::mean(&mr.ess_rate(false));
        rows.push(vec![
            mr.label.clone(),
            last.show(),
            num(t),
            eff.show(),
            speed,
            known,
            chain(&|c| Some(c.acceptance)),
            chain(&|c| Some(c.theta)),
            num(metro::stats::mean(
                &mr.stats
                    .iter()
                    .map(RunStats::fraction_contributing)
                    .collect::<Vec<_>>(),
            )),
            ess.show(),
        ]);
    }
    report.table(
        &[
            "method",
            "final rRMSE (RMS over runs, 95%)",
            "median run time (s)",
            "efficiency 1/(rRMSE²·s)",
            "speed-up over uniform",
            "speed-up, V_c known",
            "acceptance",
            "final θ",
            "traced paths that contribute",
            "ESS per s (visible-path equivalents)",
        ],
        &rows,
    );
}
