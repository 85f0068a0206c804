//! Slides 66–71: Hachisuka & Jensen 2011, "Robust adaptive photon tracing
//! using photon path visibility". A photon path is a function of a point u
//! of the unit hypercube; the Markov chain samples the binary visibility V(u)
//! ("does any photon of the path reach a measurement point?", slide 68),
//! exchanges states with a uniform replica whose samples also estimate
//! V_c = ∫V, and adapts its mutation size θ so that the acceptance rate goes
//! to 0.234 (slide 69).
//!
//! The paper's claim is that the harder the visibility (the smaller V_c),
//! the more the chain gains over uniform photon tracing. Here V_c is the
//! scale, swept over the `spot` family, which changes nothing but V_c: a
//! fixed hole, a lamp far behind it whose emission cone widens (V_c from
//! 1e-2 to 1e-5 at the same image, so the same concentration G). The error
//! is judged as the paper's images are seen: per measurement point, relative
//! to its own radiance (`metro::photon::metric`), beside the bright-excluded,
//! the scale-fitted and the old global metric. The gather radius is one pixel
//! footprint. Every run rests on at least `visible_per_run` visible uniform
//! samples for V̂_c (the replica takes several steps per chain step where
//! V_c is tiny), the start-up search left out.
//!
//! At one member the θ study (fixed θ, the adaptive rule, another target
//! acceptance) with common random numbers for the uniform replica, so that
//! the variants share their V̂_c. `two-slits` (two visible islands) tests
//! replica exchange by the spread of the light-0 share across runs; `open`
//! (V_c near 1) the agreement with uniform tracing; `closed` (V_c = 0) the
//! error path.
//!
//! Lab notebook: parameters here, [`measure`], [`analyse`], [`judge`], [`draw`].

mod analyse;
mod draw;
mod draw_scene;
mod judge;
mod measure;

use serde::{Deserialize, Serialize};

use metro::artefact::Image;
use metro::curve::{Runs, Seconds};
use metro::experiment::{Ctx, Experiment, RunOf};
use metro::params::{any, in_range, left_open, list, open, positive};
use metro::photon::{self, ChainPoint, RunCounts, Sampler, metric};
use metro::report::Report;
use metro::stats::interval::{self, Estimate};
use metro::verdict::Claim;

metro::params! {
    /// Parameters of `adaptive-photon`.
    pub struct Params (quick) {
        /// Measurement points per image side (one per pixel).
        resolution: usize = if quick { 48 } else { 96 }, in_range(8, 512);
        /// Gather radius R in pixel footprints (the median footprint side at
        /// the measurement points); the paper's progressive radius shrinks
        /// towards this size.
        radius_px: f64 = 1.0, left_open(0.0, 20.0);
        /// Target V_c of the members of the `spot` family: each sets the
        /// lamp's emission cone from the hemisphere's V_c (V_c ∝ 1/Ω, a pilot
        /// run measures the hemisphere's), and must be at least that
        /// (≈ 5e-6 at the default size); the measured V_c is reported.
        sweep_vc: Vec<f64> = vec![1e-2, 3e-3, 1e-3, 3e-4, 1e-4, 3e-5, 1e-5],
            list(3, 20, left_open(0.0, 0.5));
        /// The family member of the θ study and of the slide-70 images; one
        /// of `sweep_vc`.
        theta_vc: f64 = 3e-4, left_open(0.0, 0.5);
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
        /// Visible uniform samples every run's V_c estimate rests on, at
        /// least (in expectation): uniform runs trace V_c⁻¹ times as many
        /// paths, chains draw that many uniform samples over their iterations.
        visible_per_run: u64 = if quick { 100 } else { 1000 }, in_range(1, 1_000_000_000);
        /// Iterations of each chain run (`spot` family, `two-slits`).
        chain_iterations: u64 = if quick { 25_000 } else { 250_000 }, in_range(1000, 1_000_000_000_000);
        /// Photon paths of each uniform run on `open`.
        open_uniform_paths: u64 = if quick { 25_000 } else { 250_000 }, in_range(1000, 1_000_000_000_000);
        /// Iterations of each chain run on `open`.
        open_chain_iterations: u64 = if quick { 15_000 } else { 150_000 }, in_range(1000, 1_000_000_000_000);
        /// Paths of the references of the `spot` family and `two-slits`
        /// (aimed through the openings, so every path passes them).
        reference_paths: u64 = if quick { 1_000_000 } else { 4_000_000 }, in_range(1000, 1_000_000_000_000);
        /// Aimed paths of the pilot that measures the hemisphere's V_c.
        pilot_paths: u64 = 200_000, in_range(1000, 1_000_000_000);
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
        /// Batches of the per-point batch-means ESS.
        ess_batches: usize = 20, in_range(4, 1000);
        /// Runs repeated, untimed, with the ESS bookkeeping on (the first
        /// ones: same seeds, same paths, so their ESS is that of the timed
        /// run), of uniform tracing and the chains the claims compare.
        ess_runs: usize = if quick { 2 } else { 4 }, in_range(2, 1000);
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
        if !p.sweep_vc.contains(&p.theta_vc) {
            return Err(format!(
                "theta_vc = {} must be one of sweep_vc {:?}",
                p.theta_vc, p.sweep_vc
            ));
        }
        if p.ess_runs > p.runs {
            return Err(format!("ess_runs = {} must not exceed runs = {}", p.ess_runs, p.runs));
        }
        Ok(())
    }
}

pub const UNIFORM: &str = "uniform";
pub const ADAPTIVE: &str = "adaptive";
pub const ALT_TARGET: &str = "adaptive-alt-target";
pub const NO_RE: &str = "adaptive-no-re";
/// The adaptive chain with one uniform sample per iteration (the paper's
/// ratio), beside the sized one, at the θ member.
pub const PAPER_RATIO: &str = "adaptive-one-uniform";

pub fn fixed_key(theta: f64) -> String {
    format!("fixed-{theta}")
}

/// What one run measured, besides its error curves.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunStats {
    #[serde(flatten)]
    pub counts: RunCounts,
    /// Mean luminance of each surface region of the final estimate.
    pub regions: Vec<f64>,
    /// θ and acceptance at every checkpoint (chains).
    pub chain: Vec<ChainPoint>,
}

/// The per-point batch-means ESS of one untimed re-run (`src/photon/batches.rs`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EssRun {
    /// In independent visible paths of uniform tracing; a chain's with its
    /// V̂_c's binomial variance taken at the reference's V_c (not its own
    /// luck).
    pub ess: f64,
    /// A chain's with V_c known (no V̂_c variance).
    pub ess_known_vc: Option<f64>,
    /// A chain's average's classical ESS.
    pub ess_average: Option<f64>,
}

/// One method's runs on one scene.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MethodRuns {
    pub key: String,
    pub label: String,
    /// Uniform samples per chain iteration (0 for uniform tracing).
    pub uniform_per_iteration: u32,
    /// One set of error curves per metric (`metric::NAMES`), raw: the
    /// reference's floor is taken out when judged.
    pub metrics: Vec<Runs>,
    /// Chains: the same runs scaled by the exact V_c instead of V̂_c.
    pub known_vc: Vec<Runs>,
    /// Every point's squared relative error at the end, mean over runs
    /// (lit points; 0 elsewhere), for the methods the claims compare.
    pub point_errors: Option<Image>,
    pub stats: Vec<RunStats>,
    /// The untimed re-runs' ESS (the methods the claims compare).
    pub ess: Vec<EssRun>,
}

impl MethodRuns {
    pub fn is_chain(&self) -> bool {
        !self.known_vc.is_empty()
    }
    /// The runs of metric `k` (`metric::PER_POINT`, …).
    pub fn of(&self, k: usize) -> &Runs {
        &self.metrics[k]
    }
    pub fn known(&self, k: usize) -> &Runs {
        &self.known_vc[k]
    }
    pub fn final_seconds(&self) -> Vec<f64> {
        self.metrics[0]
            .runs
            .iter()
            .map(|r| r.last().map_or(f64::NAN, |p| p.seconds.0))
            .collect()
    }
    /// ESS per second of each ESS run (with V_c known if `known`), over the
    /// time of the timed run with the same seed.
    pub fn ess_rate(&self, known: bool) -> Vec<f64> {
        self.ess
            .iter()
            .zip(self.final_seconds())
            .map(|(e, t)| if known { e.ess_known_vc.unwrap_or(e.ess) } else { e.ess } / t)
            .collect()
    }
    pub fn last_chain(&self, f: impl Fn(&ChainPoint) -> Option<f64>) -> Vec<f64> {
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
    pub seconds: Seconds,
    /// Mean luminance of each surface region.
    pub regions: Vec<f64>,
    /// G = mean(Y²)/mean(Y)² over every point.
    pub g: f64,
    /// The squared error its own noise adds to each metric (`metric::NAMES`).
    pub floor: Vec<f64>,
}

impl ReferenceSummary {
    pub fn vc_interval(&self) -> Estimate {
        match self.sampler {
            Sampler::Uniform => interval::proportion(self.visible, self.paths),
            Sampler::Aimed => interval::normal(self.vc, self.vc_se, self.paths as usize),
        }
    }
    /// sqrt(floor) of metric `k`, with its conservative interval.
    pub fn noise(&self, k: usize) -> Estimate {
        photon::batch_noise_interval(self.floor[k].sqrt(), self.batches)
    }
}

/// An image shown in the report: run 0 of a method at its end.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Shown {
    pub key: String,
    pub image: Image,
    pub seconds: Seconds,
    /// Its per-point relative RMSE.
    pub error: f64,
}

/// One scene's reference and runs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SceneRuns {
    pub name: String,
    pub tag: String,
    /// `spot` family: the target V_c and the emission cone's half-angle (degrees).
    pub vc_target: Option<f64>,
    pub cone_degrees: Option<f64>,
    /// Hole side (`two-slits`).
    pub side: Option<f64>,
    pub points: usize,
    pub lit: usize,
    pub bright: usize,
    pub regions: Vec<String>,
    pub reference: ReferenceSummary,
    pub reference_image: Image,
    /// The reference's own squared relative error per lit point (0 elsewhere).
    pub floor_map: Image,
    pub methods: Vec<MethodRuns>,
    pub shown: Vec<Shown>,
}

impl SceneRuns {
    pub fn get(&self, key: &str) -> &MethodRuns {
        self.methods
            .iter()
            .find(|m| m.key == key)
            .unwrap_or_else(|| panic!("method {key} measured on {}", self.name))
    }
    pub fn chains(&self) -> impl Iterator<Item = &MethodRuns> {
        self.methods.iter().filter(|m| m.is_chain())
    }
    /// V_c from the uniform samples of uniform tracing's runs and the
    /// adaptive chain's (iid, so Clopper–Pearson); the other chains share
    /// the adaptive chain's replica stream (common random numbers), so
    /// counting them would count the same samples again.
    pub fn vc_pooled(&self, chains_only: bool) -> Estimate {
        let (mut k, mut n) = (0, 0);
        for m in &self.methods {
            if m.key != ADAPTIVE && (chains_only || m.key != UNIFORM) {
                continue;
            }
            for s in &m.stats {
                k += s.counts.uniform_visible;
                n += s.counts.uniform_samples;
            }
        }
        interval::proportion(k, n)
    }
    /// The runs of metric `k` of `key` with the reference's floor taken out.
    pub fn runs(&self, key: &str, k: usize, known: bool) -> Runs {
        let m = self.get(key);
        let r = if known { m.known(k) } else { m.of(k) };
        r.less_reference(self.reference.floor[k])
    }
    /// Each pixel's squared relative error at the end (mean over runs) of a
    /// mapped method, the reference's own taken out as
    /// [`metro::curve::less_reference`] does (never below a hundredth of
    /// it); 0 where there is no lit point.
    pub fn point_mse(&self, m: &MethodRuns) -> Option<Vec<f64>> {
        let map = m.point_errors.as_ref()?;
        Some(
            map.rgb
                .iter()
                .zip(&self.floor_map.rgb)
                .map(|(e, f)| {
                    let (e, f) = (f64::from(e[0]), f64::from(f[0]));
                    if e > 0.0 { (e - f).max(e / 100.0) } else { 0.0 }
                })
                .collect(),
        )
    }
    pub fn label(&self) -> String {
        match (self.vc_target, self.side) {
            (Some(v), _) => format!("`{}` V_c ≈ {}", self.name, metro::report::num(v)),
            (None, Some(s)) => format!("`{}` (side {s})", self.name),
            _ => format!("`{}`", self.name),
        }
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
    /// The gather radius (scene units) and the pixel footprint it is a multiple of.
    pub radius: f64,
    pub footprint: f64,
    /// The `spot` family, in the order of `sweep_vc`.
    pub sweep: Vec<SceneRuns>,
    pub two_slits: SceneRuns,
    pub open: SceneRuns,
    pub closed: Closed,
}

impl Measurements {
    pub fn theta_scene(&self, p: &Params) -> &SceneRuns {
        self.sweep
            .iter()
            .find(|s| s.vc_target == Some(p.theta_vc))
            .expect("theta_vc is in the sweep")
    }
}

pub struct AdaptivePhoton;

impl Experiment for AdaptivePhoton {
    const NAME: &'static str = "adaptive-photon";
    const SLIDES: &'static str = "66–71";
    const SUMMARY: &'static str = "Hachisuka & Jensen 2011: binary visibility target, replica exchange and adaptive θ against uniform photon tracing — per-point speed-up against V_c over a family that varies only V_c (1e-2 to 1e-5), the θ study with common random numbers, two-slits, open, closed";
    type Params = Params;
    type Measurements = Measurements;
    type Analysis = analyse::Analysis;

    fn work(p: &Params) -> Option<f64> {
        // Chain iterations (each several paths) and reference paths.
        let members = p.sweep_vc.len() as f64 + 1.0;
        Some(
            members * p.runs as f64 * 3.0 * p.chain_iterations as f64
                + p.runs as f64 * 3.0 * p.open_chain_iterations as f64
                + members * p.reference_paths as f64
                + p.open_reference_paths as f64,
        )
    }

    fn measure(p: &Params, ctx: &Ctx) -> metro::error::Result<Measurements> {
        measure::measure(p, ctx)
    }

    fn analyse(run: &RunOf<Self>) -> analyse::Analysis {
        analyse::analyse(run)
    }

    fn judge(run: &RunOf<Self>, analysis: &analyse::Analysis) -> Vec<Claim> {
        judge::judge(run, analysis)
    }

    fn draw(
        run: &RunOf<Self>,
        analysis: &analyse::Analysis,
        report: &mut Report,
    ) -> metro::error::Result<()> {
        draw::draw(run, analysis, report)
    }
}

/// Names of the metrics as the report writes them.
pub fn metric_name(k: usize) -> &'static str {
    metric::NAMES[k]
}
