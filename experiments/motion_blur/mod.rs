//! Slides 38–43: Metropolis sampling of the image contribution function
//! `I_j = ∫ h_j(u,v) L(u,v,t) du dv dt` of a scene with motion blur, against
//! distribution ray tracing with stratified samples.
//!
//! The scene (`Scene::default_motion_blur`) is mostly dark: five small, very
//! bright emissive balls move across the frame during the shutter at
//! different speeds and in different directions and leave streaks (where
//! samples ∝ luminance should pay off), above a dim floor lit by a point
//! light (where they should not: Metropolis puts few samples there).
//! Metropolis samples `x = (u, v, t) ∝ Y(L(x))` with slide 41's two
//! symmetric mutations — a completely new `(u, v, t)`, and a perturbation of
//! `u, v` by up to ±8 pixels and `t` by up to ±0.01 — and splats expected
//! values; `b = ∫ Y dΩ` comes from stratified standard Monte Carlo, whose
//! samples are also the start-up candidates (`metro::image_mlt`). Every
//! method is replicated over independent seeds and measured against a long
//! stratified reference at the same checkpoints of total camera samples:
//! RMSE of the luminance for the whole image and for its bright (streak) and
//! dim (floor) regions, against samples and wall-clock time.
//!
//! Then: slide 43's two parameter studies; the regime map — slide 42's
//! bright-region MSE ratio over film resolution (the balls' size in pixels
//! against the fixed ±8 px step) × time step; the mechanism (acceptance of
//! the perturbation's `(u, v)` and `t` parts on their own, travel along a
//! streak per 1,000 steps); and, beyond the lecture, the perturbation that
//! follows the motion, `Δ(u, v) = v·Δt + ε`.
//!
//! Lab notebook: parameters and the measured types here, [`measure`] (with
//! [`mechanism`] and [`regime`]), [`analysis`], [`judge`], [`draw`].

mod analysis;
mod draw;
mod judge;
mod measure;
mod mechanism;
mod regime;

use serde::{Deserialize, Serialize};

use crate::image::study::ReferenceInfo;
use crate::image::{ImageSetup, MethodRuns};
use metro::artefact::Image;
use metro::error::Result;
use metro::experiment::{Ctx, Experiment, RunOf};
use metro::image_mlt::MechanismSummary;
use metro::params::{ParamSet, in_range, left_open, list, positive, table};
use metro::plot::format_number as short;
use metro::report::Report;
use metro::verdict::Claim;

metro::params! {
    /// Parameters of `motion-blur`.
    pub struct Params (quick) {
        /// The set-up shared with `exponential-mutation`: film, filter,
        /// budgets, replicates, start-up, p_new, regions, exposure.
        setup: ImageSetup = ImageSetup::defaults(quick), table();
        /// Slide 41's perturbation: u and v by up to ± du pixels…
        du: f64 = 8.0, positive();
        /// …and t by up to ± dt (a fraction of the shutter).
        dt: f64 = 0.01, left_open(0.0, 1.0);
        /// Slide 43 left ("many rejections"): ± big_du pixels…
        big_du: f64 = 80.0, positive();
        /// …and ± big_dt.
        big_dt: f64 = 0.5, left_open(0.0, 1.0);
        /// Slide 43 right ("didn't explore Ω well"): ± small_du pixels…
        small_du: f64 = 0.5, positive();
        /// …and ± small_dt.
        small_dt: f64 = 0.001, left_open(0.0, 1.0);
        /// Beyond the lecture, the perturbation that follows the motion:
        /// Δ(u, v) = v(x)·Δt + ε with ε within ± follow_du pixels…
        follow_du: f64 = 8.0, positive();
        /// …and Δt within ± follow_dt (ten times slide 41's: sliding along
        /// the motion is what makes a long time step affordable).
        follow_dt: f64 = 0.1, left_open(0.0, 1.0);
        /// Film widths of the regime map (height = 2/3 of the width): the
        /// balls' image size grows with the width while the step stays ± du
        /// pixels.
        regime_widths: Vec<usize> = if quick { vec![96, 144] } else { vec![144, 192, 288, 384, 576] },
            list(1, 12, in_range(24, 4096));
        /// Time steps of the regime map, and of the motion-following sweep
        /// at the set-up's size.
        regime_dts: Vec<f64> = if quick { vec![0.001, 0.01, 0.1] } else { vec![0.001, 0.01, 0.03, 0.1] },
            list(1, 12, left_open(0.0, 1.0));
        /// Replicates of each regime cell (intervals from Welch's t, which
        /// suits a few).
        regime_seeds: usize = if quick { 3 } else { 4 }, in_range(2, 1000);
        /// Diagnostic chains (the perturbation alone) of each mechanism case
        /// at the set-up's size…
        mechanism_chains: usize = if quick { 8 } else { 32 }, in_range(2, 1024);
        /// …and of each regime cell…
        regime_mechanism_chains: usize = 8, in_range(2, 1024);
        /// …and their steps.
        mechanism_steps: u64 = if quick { 5_000 } else { 25_000 }, in_range(1_000, 100_000_000);
        /// Steps of a travel window.
        travel_lag: u64 = 1000, in_range(1, 1_000_000);
        /// Second, brighter exposure that shows the dim floor's noise.
        dim_exposure: f64 = 12.0, positive();
    }
    check(p) {
        if p.mechanism_steps < 2 * p.travel_lag {
            return Err(format!(
                "mechanism_steps must be >= 2·travel_lag = {}, got {}",
                2 * p.travel_lag,
                p.mechanism_steps
            ));
        }
        Ok(())
    }
}

/// A diagnostic case: chains of one perturbation at one film size.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MechanismCase {
    pub key: String,
    pub label: String,
    pub width: usize,
    /// The probe box (du, dt) whose parts are scored.
    pub probe: (f64, f64),
    pub chains: Vec<MechanismSummary>,
}

/// One film size of the regime map: its reference and stratified replicates.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RegimeScale {
    pub width: usize,
    pub height: usize,
    /// Mean image radius of the moving balls, px.
    pub ball_radius: f64,
    pub reference: ReferenceInfo,
    pub stratified: MethodRuns,
}

/// One cell of the regime map (or of the motion-following sweep).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RegimeCell {
    /// "perturb" (slide 41's box) or "follow".
    pub strategy: String,
    pub width: usize,
    pub dt: f64,
    pub runs: MethodRuns,
    pub mechanism: Vec<MechanismSummary>,
}

/// Everything `motion-blur` measured.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Measurements {
    pub reference: ReferenceInfo,
    pub reference_image: Image,
    /// stratified, metropolis (slide 41), big, small (slide 43), follow.
    pub methods: Vec<MethodRuns>,
    pub mechanism: Vec<MechanismCase>,
    pub scales: Vec<RegimeScale>,
    pub regime: Vec<RegimeCell>,
}

impl Measurements {
    fn method(&self, key: &str) -> &MethodRuns {
        crate::image::study::by_key(&self.methods, key)
    }
    fn case(&self, key: &str) -> &MechanismCase {
        self.mechanism
            .iter()
            .find(|c| c.key == key)
            .expect("mechanism case measured")
    }
}

pub struct MotionBlur;

fn box_label(du: f64, dt: f64) -> String {
    format!("±{} px ±{} t", short(du), short(dt))
}

impl Experiment for MotionBlur {
    const NAME: &'static str = "motion-blur";
    const SLIDES: &'static str = "38–43";
    const SUMMARY: &'static str = "Metropolis over (u,v,t) with slide 41's new-sample + ±8 px/±0.01 t mutations vs stratified distribution ray tracing on a motion-blur scene, replicated: error vs samples and time by region, slide 43's step-size studies, the regime map over resolution × time step, the mechanism (acceptance of the u,v and t parts, travel along a streak) and a motion-following perturbation";
    type Params = Params;
    type Measurements = Measurements;
    type Analysis = analysis::Analysis;

    fn work(p: &Params) -> Option<f64> {
        // Camera samples: the reference, every method's seeds, the regime
        // map's cells; mechanism chains are small beside them.
        let s = &p.setup;
        let renders = 6.0 * s.seeds as f64 * s.spp as f64;
        let regime: f64 = p
            .regime_widths
            .iter()
            .map(|&w| (w * crate::image::setup::height_for(w)) as f64)
            .sum::<f64>()
            * (1.0 + p.regime_dts.len() as f64)
            * p.regime_seeds as f64
            * s.spp as f64;
        Some(s.pixels() as f64 * (s.reference_spp as f64 + renders) + regime)
    }

    fn measure(p: &Params, ctx: &Ctx) -> Result<Measurements> {
        measure::measure(p, ctx)
    }

    fn analyse(run: &RunOf<Self>) -> analysis::Analysis {
        analysis::analyse(run)
    }

    fn judge(run: &RunOf<Self>, analysis: &analysis::Analysis) -> Vec<Claim> {
        judge::claims(run, analysis)
    }

    fn outside_regime(run: &RunOf<Self>) -> Vec<String> {
        let (w, full) = (run.params.setup.width, Params::defaults(false).setup.width);
        if w >= full {
            return Vec::new();
        }
        let r = run
            .measurements
            .scale(w)
            .map_or(f64::NAN, |x| x.ball_radius);
        vec![format!(
            "slide 42's bright-region claims at {w} px wide: the balls are ≈ {} px in radius against the ±{} px step, \
             the size at which the regime map below shows the win failing (slide grade is {full} px wide)",
            short(r),
            short(run.params.du)
        )]
    }

    fn draw(run: &RunOf<Self>, analysis: &analysis::Analysis, report: &mut Report) -> Result<()> {
        draw::page(run, analysis, report)
    }
}
