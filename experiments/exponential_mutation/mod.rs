//! Slides 44–45: the exponentially distributed perturbation. Instead of one
//! fixed size, each proposal draws its size: `r = rmax·e^(−ln(rmax/rmin)ξ)`
//! (density ∝ 1/r on [rmin, rmax]), direction `θ = 2πξ`, `(du, dv) =
//! (r sin θ, r cos θ)`, and `dt = ±tmax·e^(−ln(tmax/tmin)ξ)` — the one
//! exponential step of the code base, `metro::mutations::ExpStep`, for the
//! radius and for the time step. Large proposals are rejected when they are
//! too big, but small ones keep being tried, so the mutation should be
//! robust to the choice of its range (slide 44).
//!
//! Same scene, film, reference, regions, budget and replicates as
//! `motion-blur` (the shared `[setup]`). Measured at the same total number
//! of samples, each over the set-up's seeds: slide 41's fixed box and the
//! exponential mutation over slide 43's range (images, error curves,
//! acceptance); the fixed box over sizes `s` from slide 43's 0.5 px to 80 px
//! with the time step on the path through the slides' settings
//! (`image::slide_time_step`: 0.5 px ↔ 0.001, 8 px ↔ 0.01, 80 px ↔ 0.5); the
//! exponential mutation over windows of fixed ratio centred (geometrically)
//! on the same sizes; and the exponential mutation centred on slide 41's
//! 8 px with the ratio rmax/rmin varied from 1 (a fixed radius) up.
//!
//! Lab notebook: parameters and the measured types here, [`measure`],
//! [`analysis`], [`judge`], [`draw`].

mod analysis;
mod draw;
mod judge;
mod measure;

use serde::{Deserialize, Serialize};

use crate::image::study::ReferenceInfo;
use crate::image::{ImageSetup, MethodRuns};
use metro::artefact::Image;
use metro::error::Result;
use metro::experiment::{Ctx, Experiment, RunOf};
use metro::image_mlt::ExpScale;
use metro::params::{left_open, list, positive, table};
use metro::plot::format_number as short;
use metro::report::Report;
use metro::verdict::Claim;

metro::params! {
    /// Parameters of `exponential-mutation`.
    pub struct Params (quick) {
        /// The set-up shared with `motion-blur`.
        setup: ImageSetup = ImageSetup::defaults(quick), table();
        /// The exponential mutation's radius range in pixels (slide 43's two
        /// pixel steps)…
        rmin: f64 = 0.5, positive();
        rmax: f64 = 80.0, positive();
        /// …and its time-step range (slide 43's two time steps).
        tmin: f64 = 0.001, left_open(0.0, 1.0);
        tmax: f64 = 0.5, left_open(0.0, 1.0);
        /// The fixed-size perturbation it is compared with (slide 41): ± fixed_du px…
        fixed_du: f64 = 8.0, positive();
        /// …± fixed_dt.
        fixed_dt: f64 = 0.01, left_open(0.0, 1.0);
        /// Sizes s (px) of the fixed-size sweep (time step on the slides'
        /// path) and centres of the centred exponential sweep.
        sizes: Vec<f64> = if quick { vec![0.5, 8.0, 80.0] } else { vec![0.5, 2.0, 8.0, 32.0, 80.0] },
            list(2, 12, positive());
        /// rmax/rmin of the centred exponential sweep (slide 43's 80/0.5).
        centred_ratio: f64 = 160.0, positive();
        /// Ratios rmax/rmin of the ratio sweep, centred on fixed_du (1 = a
        /// fixed radius); centred_ratio is added from the centred sweep.
        ratios: Vec<f64> = vec![1.0, 1e4],
            list(1, 12, positive());
    }
    check(p) {
        ExpScale::new(p.rmin, p.rmax, p.tmin, p.tmax)?;
        if p.centred_ratio < 1.0 || p.ratios.iter().any(|&r| !(1.0..=1e12).contains(&r)) {
            return Err(format!(
                "centred_ratio and ratios must be in [1, 1e12], got {} and {:?}",
                p.centred_ratio, p.ratios
            ));
        }
        Ok(())
    }
}

/// Everything `exponential-mutation` measured.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Measurements {
    pub reference: ReferenceInfo,
    pub reference_image: Image,
    /// stratified, fixed (slide 41), exponential, and every sweep point.
    pub methods: Vec<MethodRuns>,
    /// (size s, method key) of the fixed-size sweep…
    pub fixed_sweep: Vec<(f64, String)>,
    /// …of the centred exponential sweep…
    pub centred_sweep: Vec<(f64, String)>,
    /// …and (rmax/rmin, method key) of the ratio sweep.
    pub ratio_sweep: Vec<(f64, String)>,
}

impl Measurements {
    fn method(&self, key: &str) -> &MethodRuns {
        crate::image::study::by_key(&self.methods, key)
    }
    fn sweep<'a>(&'a self, v: &'a [(f64, String)]) -> Vec<(f64, &'a MethodRuns)> {
        v.iter().map(|(x, k)| (*x, self.method(k))).collect()
    }
}

pub struct ExponentialMutation;

fn fixed_label(du: f64, dt: f64) -> String {
    format!("fixed ±{} px ±{} t", short(du), short(dt))
}

fn exp_label(e: &ExpScale) -> String {
    format!(
        "exponential r ∈ [{}, {}] px, |dt| ∈ [{}, {}]",
        short(e.rmin()),
        short(e.rmax()),
        short(e.tmin()),
        short(e.tmax())
    )
}

impl Experiment for ExponentialMutation {
    const NAME: &'static str = "exponential-mutation";
    const SLIDES: &'static str = "44–45";
    const SUMMARY: &'static str = "Exponentially distributed perturbation sizes (density ∝ 1/r on [rmin, rmax]) vs slide 41's fixed box on the motion-blur scene, replicated: slide 45's images, error vs time, acceptance, and robustness to the choice of sizes (fixed 0.5…80 px vs exponential windows)";
    type Params = Params;
    type Measurements = Measurements;
    type Analysis = analysis::Analysis;

    fn work(p: &Params) -> Option<f64> {
        // Camera samples: the reference and every configuration's seeds.
        let s = &p.setup;
        let configs = 2.0 * p.sizes.len() as f64 + p.ratios.len() as f64 + 3.0;
        Some(s.pixels() as f64 * (s.reference_spp as f64 + configs * s.seeds as f64 * s.spp as f64))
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

    fn draw(run: &RunOf<Self>, analysis: &analysis::Analysis, report: &mut Report) -> Result<()> {
        draw::page(run, analysis, report)
    }
}
