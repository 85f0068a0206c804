//! Numerical stability on stiff and extreme cases: the engine, the
//! mutations and the statistics on targets built to break them.
//!
//! Every case states what a correct implementation gives, measures it, and
//! judges it. The cases that must fail for a naive sampler are detected from
//! the chains themselves (acceptance, effective sample size, disagreement of
//! chains started apart), not from knowing the answer: a stuck chain's
//! histogram is reported as stuck, not as a fine histogram. One file per
//! group of cases, behind one table:
//!
//! - [`scale`]: c·f1 for c = 1e-300, 1e300 and 1e-320 (denormal) samples f1;
//! - [`stiffness`]: Gaussian peaks of width 1e-6 and 1e-9: a fixed walk gets
//!   stuck, an exponential step (slide 44) does not;
//! - [`support`]: boundary mass, a discontinuity, a zero start, a zero gap;
//! - [`long_chain`]: 1e9 expected-values steps whose histogram still sums to
//!   the number of steps, with an L1 error that keeps falling;
//! - [`extremes`]: exponential steps with rmin/rmax = 1e-15 and rmin = rmax;
//!   wrap-around on [0, 1) that never gives 1.0;
//! - [`images`]: an all-black scene and a single very bright pixel;
//! - [`photon`]: V_c = 0 gives a one-line error after exactly `start_tries`.

mod chains;
mod extremes;
mod images;
mod long_chain;
mod photon;
mod scale;
mod stiffness;
mod support;

use serde::{Deserialize, Serialize};

use metro::error::Result;
use metro::experiment::{Ctx, Experiment, RunOf};
use metro::mutations::{Mixture, Step1D};
use metro::params::{above, in_range, left_open, list, open, positive, probability};
use metro::report::Report;
use metro::stats::Estimate;
use metro::targets::f1_mass;
use metro::verdict::{Claim, Status, Test};

metro::params! {
    /// Parameters of `stability`.
    pub struct Params (quick) {
        /// Independent runs of each scale, support and extreme case.
        runs: usize = if quick { 16 } else { 32 }, in_range(3, 100_000);
        /// Mutations of each run.
        mutations: u64 = if quick { 100_000 } else { 1_000_000 }, in_range(1_000, 10_000_000_000);
        /// Bins of the histograms on [0, 1].
        bins: usize = 100, in_range(2, 10_000);
        /// Probability of mutate1 (a uniform new x) in the slide's mix.
        mix_uniform: f64 = 0.1, open(0.0, 1.0);
        /// Width of mutate2, the fixed-width walk x' = x + width·(ξ − 0.5).
        walk_width: f64 = 0.1, positive();
        /// Factors c of the scale cases: the target c·f1 (c·0.25 must be finite).
        scales: Vec<f64> = vec![1e-300, 1e300, 1e-320], list(1, 10, in_range(5e-324, 1e307));
        /// Centre of the stiff Gaussian peak.
        peak_centre: f64 = 0.3, open(0.0, 1.0);
        /// Peak widths σ reported in the table.
        stiff_widths: Vec<f64> = vec![1e-6, 1e-9], list(1, 10, in_range(1e-13, 0.1));
        /// Peak widths σ of the acceptance-collapse figure.
        sweep_widths: Vec<f64> = vec![1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10],
            list(0, 20, in_range(1e-13, 0.1));
        /// Runs per stiff peak width and mutation.
        stiff_runs: usize = if quick { 8 } else { 16 }, in_range(3, 100_000);
        /// Bins of the histogram over a peak's ±5σ (or the boundary's 10λ).
        peak_bins: usize = 20, in_range(2, 10_000);
        /// rmin of the exponential step r = rmax·e^(−ln(rmax/rmin)ξ) (slide 44).
        exp_rmin: f64 = 1e-12, positive();
        /// rmax of the exponential step.
        exp_rmax: f64 = 0.1, positive();
        /// A chain is flagged stuck below this mean acceptance rate…
        stuck_acceptance: f64 = 1e-3, probability();
        /// …and an exponential step must keep more effective samples per mutation than this.
        stuck_ess_per_step: f64 = 1e-4, probability();
        /// Largest mean L1 error of a histogram that is called right.
        l1_limit: f64 = 0.25, left_open(0.0, 2.0);
        /// Relative precision to which "the same as" and "equals" are decided
        /// (an L1 error as f1's, a mass as its exact value).
        equal_tolerance: f64 = 0.1, open(0.0, 1.0);
        /// Decay length λ of the boundary case f(x) = e^(−x/λ) on [0, 1].
        boundary_length: f64 = 1e-12, in_range(1e-300, 0.01);
        /// rmin of the exponential step of the boundary case.
        boundary_rmin: f64 = 1e-15, positive();
        /// f = 1 left of 0.5 and this much right of it (the discontinuous case).
        step_height: f64 = 10.0, positive();
        /// The zero gap (a, b): f = 1 on [0, a] and [b, 1], 0 between.
        gap: [f64; 2] = [0.4, 0.6], metro::params::any();
        /// R̂ of chains started apart above which they are said not to mix.
        rhat_limit: f64 = 1.1, above(1.0);
        /// Steps of the long chain.
        long_mutations: u64 = if quick { 10_000_000 } else { 1_000_000_000 }, in_range(100_000, 100_000_000_000);
        /// Largest relative error |Σw − steps| / steps of the long chain's histogram.
        long_drift_limit: f64 = 1e-12, open(0.0, 1.0);
        /// rmin/rmax of the extreme exponential step.
        extreme_ratio: f64 = 1e-15, left_open(0.0, 1.0);
        /// Proposals drawn in each mutation-extremes case.
        extreme_proposals: u64 = if quick { 1_000_000 } else { 10_000_000 }, in_range(1_000, 10_000_000_000);
        /// Film size [width, height] in pixels of both image cases.
        image_size: [usize; 2] = [16, 12], metro::params::any();
        /// Pixel filter of the image cases: 0 = box, > 0 = tent of this radius.
        image_filter_radius: f64 = 1.0, in_range(0.0, 8.0);
        /// Metropolis chains of each image.
        image_chains: usize = 8, in_range(1, 4096);
        /// Metropolis steps of each image, over all chains (one camera sample each).
        image_steps: u64 = if quick { 200_000 } else { 4_000_000 }, in_range(1, 10_000_000_000);
        /// Probability of a completely new (u, v, t) in the image mutation.
        image_p_new: f64 = 0.1, probability();
        /// [rmin, rmax] in pixels of the image mutation's exponential step (slide 44).
        image_r: [f64; 2] = [0.05, 8.0], metro::params::any();
        /// [min, max] of its shutter-time step |dt|.
        image_dt: [f64; 2] = [1e-3, 0.5], metro::params::any();
        /// Start-up candidates per pixel of the all-black scene.
        black_startup_spp: usize = 16, in_range(1, 1 << 20);
        /// Start-up candidates per pixel of the single-bright-pixel scene: b̂,
        /// and with it the bright pixel, is as good as this stratified estimate.
        bright_startup_spp: usize = if quick { 4096 } else { 16384 }, in_range(1, 1 << 20);
        /// Samples per pixel of that scene's stratified reference.
        bright_reference_spp: usize = if quick { 16384 } else { 65536 }, in_range(1, 1 << 20);
        /// Largest relative MSE of the bright-pixel image against its reference.
        bright_rel_mse_limit: f64 = 2.5e-3, positive();
        /// Largest relative error of the bright pixel's luminance.
        bright_pixel_tolerance: f64 = 0.05, open(0.0, 1.0);
        /// Resolution of the measurement grid of the closed photon scene (V_c = 0).
        closed_resolution: usize = 16, in_range(1, 1024);
        /// Radius R of its measurement points.
        closed_radius: f64 = 0.08, positive();
        /// Uniform samples the photon chain tries for a visible start before it
        /// declares V_c = 0 (the bound on the error's time).
        closed_start_tries: u64 = if quick { 20_000 } else { 1_000_000 }, in_range(1, 1_000_000_000);
    }
    check(p) {
        if p.exp_rmin > p.exp_rmax {
            return Err(format!("exp_rmin must be <= exp_rmax = {}, got {}", p.exp_rmax, p.exp_rmin));
        }
        if p.boundary_rmin > p.exp_rmax {
            return Err(format!("boundary_rmin must be <= exp_rmax = {}, got {}", p.exp_rmax, p.boundary_rmin));
        }
        let room = p.peak_centre.min(1.0 - p.peak_centre) / 5.0;
        if let Some(w) = p.stiff_widths.iter().chain(&p.sweep_widths).find(|&&w| w > room) {
            return Err(format!("peak widths (stiff_widths, sweep_widths) must be at most {room} so ±5σ fits in [0, 1], got {w}"));
        }
        let [a, b] = p.gap;
        if !(0.0 < a && a < b && b < 1.0) {
            return Err(format!("gap must be [a, b] with 0 < a < b < 1, got [{a}, {b}]"));
        }
        let [w, h] = p.image_size;
        if !((1..=4096).contains(&w) && (1..=4096).contains(&h)) {
            return Err(format!("image_size must be [width, height] in 1..=4096, got [{w}, {h}]"));
        }
        if p.image_steps < p.image_chains as u64 {
            return Err(format!("image_steps must be >= image_chains = {}, got {}", p.image_chains, p.image_steps));
        }
        let ([r0, r1], [t0, t1]) = (p.image_r, p.image_dt);
        if !(r0 > 0.0 && r0 <= r1 && r1.is_finite()) {
            return Err(format!("image_r must be [rmin, rmax] with 0 < rmin <= rmax, got [{r0}, {r1}]"));
        }
        if !(t0 > 0.0 && t0 <= t1 && t1.is_finite()) {
            return Err(format!("image_dt must be [min, max] with 0 < min <= max, got [{t0}, {t1}]"));
        }
        Ok(())
    }
}

/// One row of the cases table: what a correct sampler gives, what was
/// measured, and the checks that judge it.
#[derive(Debug, Clone, Serialize)]
pub struct Row {
    pub group: &'static str,
    pub case: String,
    pub expected: String,
    pub measured: String,
    pub checks: Vec<Check>,
}

impl Row {
    fn tests(&self) -> impl Iterator<Item = Test> + '_ {
        self.checks.iter().map(Check::test)
    }

    fn status(&self) -> Status {
        Status::all(self.tests().map(|t| t.status))
    }
}

/// What a case checks: a fact, or a measured estimate against the limit
/// its "expected" states. The analysis measures; [`Check::test`] compares.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Check {
    /// Checked exactly over `replicates` runs.
    Fact {
        ok: bool,
        replicates: usize,
    },
    Below {
        estimate: Estimate,
        limit: f64,
    },
    Above {
        estimate: Estimate,
        limit: f64,
    },
    /// `target` to within ± `tolerance` ([`Estimate::equals`]).
    Equals {
        estimate: Estimate,
        target: f64,
        tolerance: f64,
    },
}

impl Check {
    fn fact(ok: bool, replicates: usize) -> Check {
        Check::Fact { ok, replicates }
    }
    fn below(estimate: Estimate, limit: f64) -> Check {
        Check::Below { estimate, limit }
    }
    fn above(estimate: Estimate, limit: f64) -> Check {
        Check::Above { estimate, limit }
    }
    fn equals(estimate: Estimate, target: f64, tolerance: f64) -> Check {
        Check::Equals {
            estimate,
            target,
            tolerance,
        }
    }

    /// The comparison with the limit.
    fn test(&self) -> Test {
        match *self {
            Check::Fact { ok, replicates } => Test::fact(ok, replicates),
            Check::Below { estimate, limit } => estimate.below(limit),
            Check::Above { estimate, limit } => estimate.above(limit),
            Check::Equals {
                estimate,
                target,
                tolerance,
            } => estimate.equals(target, tolerance),
        }
    }
}

/// Every case measured, with the estimates its checks compare (each
/// computed once, here), and what the stiff-peak sweep draws.
#[derive(Debug, Clone, Serialize)]
pub struct Analysis {
    pub cases: Vec<Row>,
    pub stiffness_sweep: Vec<stiffness::PeakSummary>,
}

/// Each group's id, name in the table and claim.
const GROUPS: [(&str, &str, &str); 7] = [
    (
        "scale-c-times-f1",
        "scale",
        "Scaling f1 by 1e-300, 1e300 and into denormals (1e-320) leaves its histogram as it was, without NaN or inf",
    ),
    (
        "stiff-peaks",
        "stiffness",
        "On stiff peaks a fixed-width walk collapses and is flagged stuck, while exponential steps keep sampling correctly",
    ),
    (
        "support-boundary-step-gap",
        "support",
        "Boundary mass, a discontinuity and a zero start are sampled right; a zero gap without uniform restarts is detected as non-ergodic",
    ),
    (
        "long-chain-total-and-l1",
        "long chain",
        "A long expected-values chain keeps its histogram total equal to its steps and its L1 error falling",
    ),
    (
        "mutation-extremes",
        "mutation extremes",
        "Extreme exponential steps stay in [rmin, rmax] without NaN, and wrap-around never gives 1.0",
    ),
    (
        "images-black-and-bright-pixel",
        "images",
        "Metropolis images stay finite: an all-black scene (b̂ = 0) gives an exactly black image, and a single very bright pixel matches its stratified reference with the dark pixels left at 0",
    ),
    (
        "photons-no-visible-path",
        "photons",
        "V_c = 0 is a clear one-line error after exactly start_tries tries, not an endless loop",
    ),
];

/// Everything `stability` measured, one field per group of cases.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Measurements {
    pub scale: scale::Measured,
    pub stiffness: stiffness::Measured,
    pub support: support::Measured,
    pub long_chain: long_chain::Measured,
    pub extremes: extremes::Measured,
    pub images: images::Measured,
    pub photon: photon::Measured,
}

pub struct Stability;

/// The slides' mix: a uniform new x with probability `mix_uniform`, else `other`.
fn slide_mix(p: &Params, other: Step1D) -> Mixture<Step1D> {
    Mixture::new(vec![
        (p.mix_uniform, unit_uniform()),
        (1.0 - p.mix_uniform, other),
    ])
    .expect("probabilities validated")
}

/// mutate1: a new x uniform on [0, 1].
fn unit_uniform() -> Step1D {
    Step1D::uniform(0.0, 1.0).expect("[0, 1] is an interval")
}

/// Exact probabilities of `bins` equal bins of [0, 1] under f1's pdf.
fn f1_bins(bins: usize) -> Vec<f64> {
    (0..bins)
        .map(|k| f1_mass(k as f64 / bins as f64, (k + 1) as f64 / bins as f64))
        .collect()
}

/// `1e-6`-style label for a parameter value.
fn sci(x: f64) -> String {
    let e = x.abs().log10();
    if x == 0.0 || !x.is_finite() || (-3.0..4.0).contains(&e) {
        return metro::plot::format_number(x);
    }
    let s = format!("{x:.2e}");
    let (m, exp) = s.split_once('e').unwrap_or((&s, "0"));
    let m = m.trim_end_matches('0').trim_end_matches('.');
    format!("{m}e{exp}")
}

/// Every row of the table, in group order.
fn all_rows(p: &Params, m: &Measurements) -> Vec<Row> {
    let mut rows = scale::rows(p, &m.scale);
    rows.extend(stiffness::rows(p, &m.stiffness));
    rows.extend(support::rows(p, &m.support, &m.scale.base));
    rows.extend(long_chain::rows(p, &m.long_chain));
    rows.extend(extremes::rows(p, &m.extremes));
    rows.extend(images::rows(p, &m.images));
    rows.extend(photon::rows(&m.photon));
    rows
}

impl Experiment for Stability {
    const NAME: &'static str = "stability";
    const SLIDES: &'static str = "13–20, 44";
    const SUMMARY: &'static str = "Numerical stability: targets scaled by 1e±300 and into denormals, stiff peaks, boundary mass, discontinuities, zero gaps, 1e9-step chains, extreme mutations — expected, measured, verdict";
    type Params = Params;
    type Measurements = Measurements;
    type Analysis = Analysis;

    fn work(p: &Params) -> Option<f64> {
        let widths = (p.stiff_widths.len() + p.sweep_widths.len()) as f64;
        // An image step costs about a hundred 1D steps.
        Some(
            p.mutations as f64
                * (p.runs as f64 * p.scales.len() as f64 + p.stiff_runs as f64 * widths)
                + p.long_mutations as f64
                + p.extreme_proposals as f64
                + 100.0 * p.image_chains as f64 * p.image_steps as f64,
        )
    }

    fn measure(p: &Params, ctx: &Ctx) -> Result<Measurements> {
        let bar = ctx.progress(7, Self::NAME);
        let step = || bar.inc(1);
        let scale = scale::measure(p, ctx)?;
        step();
        let stiffness = stiffness::measure(p, ctx)?;
        step();
        let support = support::measure(p, ctx)?;
        step();
        let long_chain = long_chain::measure(p, ctx)?;
        step();
        let extremes = extremes::measure(p, ctx)?;
        step();
        let images = images::measure(p, ctx)?;
        step();
        let photon = photon::measure(p, ctx)?;
        bar.finish_and_clear();
        Ok(Measurements {
            scale,
            stiffness,
            support,
            long_chain,
            extremes,
            images,
            photon,
        })
    }

    fn analyse(run: &RunOf<Self>) -> Analysis {
        let (p, m) = (&run.params, &run.measurements);
        Analysis {
            cases: all_rows(p, m),
            stiffness_sweep: stiffness::summaries(&m.stiffness),
        }
    }

    fn judge(_run: &RunOf<Self>, a: &Analysis) -> Vec<Claim> {
        GROUPS
            .iter()
            .map(|(id, group, claim)| {
                let mine: Vec<&Row> = a.cases.iter().filter(|r| r.group == *group).collect();
                let held = mine.iter().filter(|r| r.status() == Status::Holds).count();
                let others: Vec<String> = mine
                    .iter()
                    .filter(|r| r.status() != Status::Holds)
                    .map(|r| format!("{} ({})", r.case, r.status().mark()))
                    .collect();
                let evidence = if others.is_empty() {
                    format!("{held}/{} cases hold", mine.len())
                } else {
                    format!(
                        "{held}/{} cases hold; not: {}",
                        mine.len(),
                        others.join("; ")
                    )
                };
                let tests: Vec<Test> = mine.iter().flat_map(|r| r.tests()).collect();
                Claim::all(*claim, tests, evidence).id(id)
            })
            .collect()
    }

    fn draw(run: &RunOf<Self>, a: &Analysis, report: &mut Report) -> Result<()> {
        let (p, m) = (&run.params, &run.measurements);
        report.text(&format!(
            "Each case states what a correct sampler gives, measures it and judges it. Unless said \
             otherwise a case is {runs} independent runs of {n} mutations recording expected values \
             (slide 15) into {bins} bins on [0, 1]; the mix is the slides' {pu} uniform / {pw} walk of \
             width {w}. Measured quantities are means with 95% intervals over the runs; \"the same as\" \
             and \"equals\" are decided to ±{tol}% relative. A chain is flagged **stuck** when its mean \
             acceptance is below {sa}; chains started on either side of a gap are said **not to mix** \
             when their Gelman–Rubin R̂ exceeds {rh}. Facts (no NaN, exactly black, exactly N tries) \
             are checked exactly.",
            runs = p.runs,
            n = sci(p.mutations as f64),
            bins = p.bins,
            pu = p.mix_uniform,
            pw = 1.0 - p.mix_uniform,
            w = p.walk_width,
            tol = metro::plot::format_number(100.0 * p.equal_tolerance),
            sa = sci(p.stuck_acceptance),
            rh = p.rhat_limit
        ));
        report.heading("Cases");
        let rows: Vec<Vec<String>> = a
            .cases
            .iter()
            .map(|r| {
                vec![
                    r.group.to_string(),
                    r.case.clone(),
                    r.expected.clone(),
                    r.measured.clone(),
                    r.status().mark().to_string(),
                ]
            })
            .collect();
        report.table(&["group", "case", "expected", "measured", "verdict"], &rows);
        report.text(&photon::clock(&m.photon));
        stiffness::draw(p, &m.stiffness, &a.stiffness_sweep, report)?;
        support::draw(p, &m.support, report)?;
        long_chain::draw(p, &m.long_chain, report)?;
        report.heading("Images and photons");
        let [w, h] = p.image_size;
        report.text(&format!(
            "The image cases render {w}×{h} films by Metropolis sampling of (u, v, t) \
             (`image_mlt::render_metropolis`: {chains} chains, {steps} steps in all, {pn} new (u, v, t), \
             else an exponential step r ∈ [{r0}, {r1}] px; filter {filter}). `Scene::black` has no light, \
             so b = 0; `Scene::single_bright_pixel` is a sphere of radiance 1e4 and diameter 0.3 px in \
             the middle pixel of a black frame, compared with a stratified render of {rspp} samples per \
             pixel. The photon case starts the adaptive photon chain on the `closed` scene (the `slit` \
             scene with its hole shut) with a bound of {tries} uniform tries.",
            chains = p.image_chains,
            steps = sci(p.image_steps as f64),
            pn = p.image_p_new,
            r0 = p.image_r[0],
            r1 = p.image_r[1],
            filter = if p.image_filter_radius > 0.0 {
                format!("tent of radius {} px", p.image_filter_radius)
            } else {
                "box".into()
            },
            rspp = p.bright_reference_spp,
            tries = p.closed_start_tries,
        ));
        Ok(())
    }
}
