//! Numerical stability on stiff and extreme cases: the engine, the
//! mutations and the statistics on targets built to break them.
//!
//! Every case states what a correct implementation gives, measures it, and
//! computes pass or fail. The cases that must fail for a naive sampler are
//! detected from the chains themselves (acceptance, effective sample size,
//! disagreement of chains started apart), not from knowing the answer:
//! a stuck chain's histogram is reported as stuck, not as a fine histogram.
//!
//! - Scale: c·f1 for c = 1e-300, 1e300 and 1e-320 (denormal) samples f1.
//! - Stiffness: a Gaussian peak of width σ = 1e-6 and 1e-9 on [0, 1]. A walk of
//!   fixed width 0.1 is accepted ~σ√(2π)/0.1 of the time and gets stuck; an
//!   exponential step (slide 44) proposes every scale and does not.
//! - Support: mass within 1e-12 of the boundary, a discontinuous target, a
//!   start where f = 0, and a zero gap that a narrow walk cannot cross.
//! - Long chains: 1e9 expected-values steps whose histogram still sums to the
//!   number of steps, with an L1 error that keeps falling.
//! - Mutation extremes: exponential steps with rmin/rmax = 1e-15 and
//!   rmin = rmax; wrap-around on [0, 1) that never gives 1.0.
//! - Images (slides 37–44): an all-black scene, b = 0, gives an exactly black
//!   Metropolis image; a single pixel of radiance 1e4 against black matches
//!   its stratified reference.
//! - Photons (slides 66–71): V_c = 0 gives a one-line error after exactly
//!   `start_tries` tries.

use serde::{Deserialize, Serialize};
use serde_json::json;

use metro::engine::{Acceptance, Chain, Mutation, Recorder, Target, run_parallel};
use metro::error::{Error, Result, ensure};
use metro::experiment::{Ctx, Experiment, Validate};
use metro::image_mlt::{
    ExpScale, Local, Luminance, MltSettings, Shaded, StartUp, Strategy, Traced, filter_from_radius,
    render_metropolis,
};
use metro::mutations::{Mixture, Step1D, WrapWalk, wrap01};
use metro::photon::mcmc::THETA_FLOOR;
use metro::photon::{
    ChainConfig, MeasurementGrid, PhotonScene, TARGET_ACCEPTANCE, Theta, Uniform, VisibilityChain,
};
use metro::plot::{Corner, HistPanel, Line, LineChart, save_histograms};
use metro::render::{Film, Scene, luminance, render_stratified};
use metro::report::{Report, num};
use metro::rng::{Rng, derive_seed, stream, uniform};
use metro::stats::{
    Histogram, Trace, chi_square, gelman_rubin, l1_error, mean, mean_ci95, reference_masses,
};
use metro::targets::{f1, f1_mass};

pub struct Stability;

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Params {
    /// Independent runs of each scale, support and extreme case.
    pub runs: usize,
    /// Mutations of each run.
    pub mutations: u64,
    /// Bins of the histograms on [0, 1].
    pub bins: usize,
    /// Probability of mutate1 (a uniform new x) in the slide's mix.
    pub mix_uniform: f64,
    /// Width of mutate2, the fixed-width walk x' = x + width·(ξ − 0.5).
    pub walk_width: f64,
    /// Factors c of the scale cases: the target c·f1.
    pub scales: Vec<f64>,
    /// Centre of the stiff Gaussian peak.
    pub peak_centre: f64,
    /// Peak widths σ reported in the table.
    pub stiff_widths: Vec<f64>,
    /// Peak widths σ of the acceptance-collapse figure.
    pub sweep_widths: Vec<f64>,
    /// Runs per stiff peak width and mutation.
    pub stiff_runs: usize,
    /// Bins of the histogram over a peak's ±5σ (or the boundary's 10λ).
    pub peak_bins: usize,
    /// rmin of the exponential step r = rmax·e^(−ln(rmax/rmin)ξ) (slide 44).
    pub exp_rmin: f64,
    /// rmax of the exponential step.
    pub exp_rmax: f64,
    /// A chain is flagged stuck below this acceptance rate...
    pub stuck_acceptance: f64,
    /// ...or below this many effective samples per mutation.
    pub stuck_ess_per_step: f64,
    /// Largest mean L1 error of a histogram that is called right.
    pub l1_limit: f64,
    /// Decay length λ of the boundary case f(x) = e^(−x/λ) on [0, 1].
    pub boundary_length: f64,
    /// rmin of the exponential step of the boundary case.
    pub boundary_rmin: f64,
    /// f = 1 left of 0.5 and this much right of it (the discontinuous case).
    pub step_height: f64,
    /// The zero gap (a, b): f = 1 on [0, a] and [b, 1], 0 between.
    pub gap: [f64; 2],
    /// R̂ of chains started apart above which they are said not to mix.
    pub rhat_limit: f64,
    /// Steps of the long chain.
    pub long_mutations: u64,
    /// Largest relative error |Σw − steps| / steps of the long chain's histogram.
    pub long_drift_limit: f64,
    /// rmin/rmax of the extreme exponential step.
    pub extreme_ratio: f64,
    /// Proposals drawn in each mutation-extremes case.
    pub extreme_proposals: u64,
    /// Film size [width, height] in pixels of both image cases.
    pub image_size: [usize; 2],
    /// Pixel filter of the image cases: 0 = box, > 0 = tent of this radius.
    pub image_filter_radius: f64,
    /// Metropolis chains of each image.
    pub image_chains: usize,
    /// Metropolis steps of each image, over all chains (one camera sample each).
    pub image_steps: u64,
    /// Probability of a completely new (u, v, t) in the image mutation.
    pub image_p_new: f64,
    /// [rmin, rmax] in pixels of the image mutation's exponential step (slide 44).
    pub image_r: [f64; 2],
    /// [min, max] of its shutter-time step |dt|.
    pub image_dt: [f64; 2],
    /// Start-up candidates per pixel of the all-black scene.
    pub black_startup_spp: usize,
    /// Start-up candidates per pixel of the single-bright-pixel scene: b̂,
    /// and with it the bright pixel, is as good as this stratified estimate.
    pub bright_startup_spp: usize,
    /// Samples per pixel of that scene's stratified reference.
    pub bright_reference_spp: usize,
    /// Largest relative MSE of the bright-pixel image against its reference.
    pub bright_rel_mse_limit: f64,
    /// Largest relative error of the bright pixel's luminance.
    pub bright_pixel_tolerance: f64,
    /// Resolution of the measurement grid of the closed photon scene (V_c = 0).
    pub closed_resolution: usize,
    /// Radius R of its measurement points.
    pub closed_radius: f64,
    /// Uniform samples the photon chain tries for a visible start before it
    /// declares V_c = 0 (the bound on the error's time).
    pub closed_start_tries: u64,
}

impl Validate for Params {
    fn validate(&self) -> Result<()> {
        let positive = |name: &str, v: f64| {
            ensure(v > 0.0 && v.is_finite(), || {
                format!("{name} must be > 0 and finite, got {v}")
            })
        };
        ensure(self.runs >= 2 && self.runs <= 100_000, || {
            format!("runs must be in 2..=100000, got {}", self.runs)
        })?;
        ensure(self.stiff_runs >= 2 && self.stiff_runs <= 100_000, || {
            format!("stiff_runs must be in 2..=100000, got {}", self.stiff_runs)
        })?;
        ensure(self.mutations >= 1000, || {
            format!("mutations must be >= 1000, got {}", self.mutations)
        })?;
        ensure((2..=10_000).contains(&self.bins), || {
            format!("bins must be in 2..=10000, got {}", self.bins)
        })?;
        ensure((2..=10_000).contains(&self.peak_bins), || {
            format!("peak_bins must be in 2..=10000, got {}", self.peak_bins)
        })?;
        ensure(self.mix_uniform > 0.0 && self.mix_uniform < 1.0, || {
            format!(
                "mix_uniform must be a probability in (0, 1), got {}",
                self.mix_uniform
            )
        })?;
        positive("walk_width", self.walk_width)?;
        ensure(!self.scales.is_empty(), || {
            "scales must list at least one factor".into()
        })?;
        for &c in &self.scales {
            ensure(c > 0.0 && c * 0.25 < f64::INFINITY, || {
                format!("scales must be > 0 with c·0.25 finite, got {c}")
            })?;
        }
        ensure(self.peak_centre > 0.0 && self.peak_centre < 1.0, || {
            format!("peak_centre must be in (0, 1), got {}", self.peak_centre)
        })?;
        ensure(!self.stiff_widths.is_empty(), || {
            "stiff_widths must list at least one width".into()
        })?;
        for &w in self.stiff_widths.iter().chain(&self.sweep_widths) {
            let room = self.peak_centre.min(1.0 - self.peak_centre);
            ensure(w >= 1e-13 && 5.0 * w <= room, || {
                format!(
                    "peak widths (stiff_widths, sweep_widths) must be in [1e-13, {}] so ±5σ fits in [0, 1], got {w}",
                    room / 5.0
                )
            })?;
        }
        positive("exp_rmin", self.exp_rmin)?;
        positive("exp_rmax", self.exp_rmax)?;
        ensure(self.exp_rmin <= self.exp_rmax, || {
            format!(
                "exp_rmin must be <= exp_rmax, got {} > {}",
                self.exp_rmin, self.exp_rmax
            )
        })?;
        ensure((0.0..=1.0).contains(&self.stuck_acceptance), || {
            format!(
                "stuck_acceptance must be in [0, 1], got {}",
                self.stuck_acceptance
            )
        })?;
        ensure((0.0..=1.0).contains(&self.stuck_ess_per_step), || {
            format!(
                "stuck_ess_per_step must be in [0, 1], got {}",
                self.stuck_ess_per_step
            )
        })?;
        ensure(self.l1_limit > 0.0 && self.l1_limit <= 2.0, || {
            format!("l1_limit must be in (0, 2], got {}", self.l1_limit)
        })?;
        ensure(
            self.boundary_length >= 1e-300 && self.boundary_length <= 0.01,
            || {
                format!(
                    "boundary_length must be in [1e-300, 0.01], got {}",
                    self.boundary_length
                )
            },
        )?;
        positive("boundary_rmin", self.boundary_rmin)?;
        ensure(self.boundary_rmin <= self.exp_rmax, || {
            format!(
                "boundary_rmin must be <= exp_rmax = {}, got {}",
                self.exp_rmax, self.boundary_rmin
            )
        })?;
        positive("step_height", self.step_height)?;
        let [a, b] = self.gap;
        ensure(0.0 < a && a < b && b < 1.0, || {
            format!("gap must be [a, b] with 0 < a < b < 1, got [{a}, {b}]")
        })?;
        ensure(self.rhat_limit > 1.0 && self.rhat_limit.is_finite(), || {
            format!("rhat_limit must be > 1 and finite, got {}", self.rhat_limit)
        })?;
        ensure(self.long_mutations >= 100_000, || {
            format!(
                "long_mutations must be >= 100000, got {}",
                self.long_mutations
            )
        })?;
        ensure(
            self.long_drift_limit > 0.0 && self.long_drift_limit < 1.0,
            || {
                format!(
                    "long_drift_limit must be in (0, 1), got {}",
                    self.long_drift_limit
                )
            },
        )?;
        ensure(
            self.extreme_ratio > 0.0 && self.extreme_ratio <= 1.0,
            || {
                format!(
                    "extreme_ratio must be in (0, 1], got {}",
                    self.extreme_ratio
                )
            },
        )?;
        ensure(self.extreme_proposals >= 1000, || {
            format!(
                "extreme_proposals must be >= 1000, got {}",
                self.extreme_proposals
            )
        })?;
        let [w, h] = self.image_size;
        ensure((1..=4096).contains(&w) && (1..=4096).contains(&h), || {
            format!("image_size must be [width, height] in 1..=4096, got [{w}, {h}]")
        })?;
        ensure((0.0..=8.0).contains(&self.image_filter_radius), || {
            format!(
                "image_filter_radius must be 0 (box) or a tent radius in (0, 8], got {}",
                self.image_filter_radius
            )
        })?;
        ensure((1..=4096).contains(&self.image_chains), || {
            format!(
                "image_chains must be in 1..=4096, got {}",
                self.image_chains
            )
        })?;
        ensure(self.image_steps >= self.image_chains as u64, || {
            format!(
                "image_steps must be >= image_chains = {}, got {}",
                self.image_chains, self.image_steps
            )
        })?;
        ensure((0.0..=1.0).contains(&self.image_p_new), || {
            format!(
                "image_p_new must be a probability in [0, 1], got {}",
                self.image_p_new
            )
        })?;
        let [r0, r1] = self.image_r;
        let [t0, t1] = self.image_dt;
        ExpScale::new(r0, r1, 1.0, 1.0).map_err(|e| {
            Error::bad(format!(
                "image_r must be [rmin, rmax] with 0 < rmin <= rmax: {e}"
            ))
        })?;
        ExpScale::new(1.0, 1.0, t0, t1).map_err(|e| {
            Error::bad(format!(
                "image_dt must be [min, max] with 0 < min <= max: {e}"
            ))
        })?;
        for (name, spp) in [
            ("black_startup_spp", self.black_startup_spp),
            ("bright_startup_spp", self.bright_startup_spp),
            ("bright_reference_spp", self.bright_reference_spp),
        ] {
            ensure((1..=1 << 20).contains(&spp), || {
                format!("{name} must be in 1..=1048576, got {spp}")
            })?;
        }
        ensure(
            self.bright_rel_mse_limit > 0.0 && self.bright_rel_mse_limit.is_finite(),
            || {
                format!(
                    "bright_rel_mse_limit must be > 0 and finite, got {}",
                    self.bright_rel_mse_limit
                )
            },
        )?;
        ensure(
            self.bright_pixel_tolerance > 0.0 && self.bright_pixel_tolerance < 1.0,
            || {
                format!(
                    "bright_pixel_tolerance must be in (0, 1), got {}",
                    self.bright_pixel_tolerance
                )
            },
        )?;
        ensure((1..=1024).contains(&self.closed_resolution), || {
            format!(
                "closed_resolution must be in 1..=1024, got {}",
                self.closed_resolution
            )
        })?;
        positive("closed_radius", self.closed_radius)?;
        ensure(
            (1..=1_000_000_000).contains(&self.closed_start_tries),
            || {
                format!(
                    "closed_start_tries must be in 1..=1000000000, got {}",
                    self.closed_start_tries
                )
            },
        )
    }
}

/// The image mutation's exponential step from `image_r` and `image_dt`.
fn image_scale(p: &Params) -> std::result::Result<ExpScale, String> {
    ExpScale::new(p.image_r[0], p.image_r[1], p.image_dt[0], p.image_dt[1])
}

impl Experiment for Stability {
    const NAME: &'static str = "stability";
    const SLIDES: &'static str = "13–20, 44";
    const SUMMARY: &'static str = "Numerical stability: targets scaled by 1e±300 and into denormals, stiff peaks, boundary mass, discontinuities, zero gaps, 1e9-step chains, extreme mutations — expected, measured, pass/fail";
    type Params = Params;

    fn params(quick: bool) -> Params {
        Params {
            runs: if quick { 16 } else { 32 },
            mutations: if quick { 100_000 } else { 1_000_000 },
            bins: 100,
            mix_uniform: 0.1,
            walk_width: 0.1,
            scales: vec![1e-300, 1e300, 1e-320],
            peak_centre: 0.3,
            stiff_widths: vec![1e-6, 1e-9],
            sweep_widths: vec![1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10],
            stiff_runs: if quick { 8 } else { 16 },
            peak_bins: 20,
            exp_rmin: 1e-12,
            exp_rmax: 0.1,
            stuck_acceptance: 1e-3,
            stuck_ess_per_step: 1e-4,
            l1_limit: 0.25,
            boundary_length: 1e-12,
            boundary_rmin: 1e-15,
            step_height: 10.0,
            gap: [0.4, 0.6],
            rhat_limit: 1.1,
            long_mutations: if quick { 10_000_000 } else { 1_000_000_000 },
            long_drift_limit: 1e-12,
            extreme_ratio: 1e-15,
            extreme_proposals: if quick { 1_000_000 } else { 10_000_000 },
            image_size: [16, 12],
            image_filter_radius: 1.0,
            image_chains: 8,
            image_steps: if quick { 200_000 } else { 4_000_000 },
            image_p_new: 0.1,
            image_r: [0.05, 8.0],
            image_dt: [1e-3, 0.5],
            black_startup_spp: 16,
            bright_startup_spp: if quick { 4096 } else { 16384 },
            bright_reference_spp: if quick { 16384 } else { 65536 },
            bright_rel_mse_limit: 2.5e-3,
            bright_pixel_tolerance: 0.05,
            closed_resolution: 16,
            closed_radius: 0.08,
            closed_start_tries: if quick { 20_000 } else { 1_000_000 },
        }
    }

    fn run(p: &Params, ctx: &Ctx, report: &mut Report) -> Result<()> {
        let mut table = Table::default();
        let bar = ctx.progress(7, Self::NAME);
        let mix = |other: Step1D| {
            Mixture::new(vec![
                (p.mix_uniform, Step1D::uniform(0.0, 1.0)),
                (1.0 - p.mix_uniform, other),
            ])
            .expect("probabilities validated")
        };
        let slide_mix = mix(Step1D::walk(p.walk_width));
        let exact_f1: Vec<f64> = (0..p.bins)
            .map(|k| f1_mass(k as f64 / p.bins as f64, (k + 1) as f64 / p.bins as f64))
            .collect();
        let unit = Case {
            window: (0.0, 1.0),
            reference: &exact_f1,
            domain: (0.0, 1.0),
            split: 0.5,
            steps: p.mutations,
            runs: p.runs,
        };
        let anywhere = |_: usize, rng: &mut Rng| uniform(rng);

        // --- Scale: c·f1, paired with f1 itself (same seeds).
        let scaled = |c: f64| Interval01(move |x: f64| c * f1(x));
        // The ramp independence sampler makes the mix asymmetric, so the
        // acceptance takes the log-domain path of the engine.
        let ramp_mix = Mixture::new(vec![
            (p.mix_uniform, Step1D::ramp(0.0, 1.0)),
            (1.0 - p.mix_uniform, Step1D::walk(p.walk_width)),
        ])
        .expect("probabilities validated");
        let seed = ctx.seed_for("scale");
        let base = unit.run(&scaled(1.0), &slide_mix, anywhere, seed)?;
        let base_ramp = unit.run(&scaled(1.0), &ramp_mix, anywhere, seed)?;
        let mut scale_values = Vec::new();
        for &c in &p.scales {
            for (label, m, reference) in [
                ("symmetric mix", &slide_mix, &base),
                ("asymmetric ramp mix", &ramp_mix, &base_ramp),
            ] {
                // c·f1 as stored: near 1e-320 only ~500 levels are left,
                // so the target itself is f1 only to that resolution.
                let own = own_masses(|x| c * f1(x), p.bins);
                let r = Case {
                    reference: &own,
                    ..unit
                }
                .run(&scaled(c), m, anywhere, seed)?;
                let (l, ci) = r.l1_ci();
                let (l0, ci0) = reference.l1_ci();
                let to_f1 = mean(&r.l1_to(&exact_f1));
                let representation = l1_error(&own, &exact_f1);
                let pass = r.watch.nonfinite == 0
                    && r.hist.masses().iter().all(|m| m.is_finite())
                    && (l - l0).abs() <= ci + ci0;
                table.row(
                    "scale",
                    format!("{} × f1, {label}", sci(c)),
                    "samples c·f1 as well as f1: L1 against c·f1's own bin masses within the unscaled run's 95% CI; no NaN or inf".into(),
                    format!(
                        "L1 {} ± {} (unscaled {} ± {}); against f1's masses {}, of which c·f1's representation accounts for {}; NaN/inf {}",
                        num(l),
                        num(ci),
                        num(l0),
                        num(ci0),
                        num(to_f1),
                        num(representation),
                        r.watch.nonfinite
                    ),
                    pass,
                    json!({"scale": c, "mutation": label, "l1": l, "l1_ci95": ci, "l1_unscaled": l0,
                           "l1_unscaled_ci95": ci0, "l1_to_f1": to_f1, "representation_l1": representation,
                           "nonfinite": r.watch.nonfinite, "acceptance": r.acceptance.rate()}),
                );
                scale_values.push((c, label, l));
            }
        }
        bar.inc(1);

        // --- Stiffness: a Gaussian peak of width σ, walk vs exponential steps.
        let c0 = p.peak_centre;
        let walk = Step1D::walk(p.walk_width);
        let exp = Step1D::exp(p.exp_rmin, p.exp_rmax);
        let mut widths: Vec<f64> = p.sweep_widths.clone();
        widths.extend(&p.stiff_widths);
        widths.sort_by(|a, b| b.total_cmp(a));
        widths.dedup();
        let stuck = |acc: f64, ess: f64| acc < p.stuck_acceptance || ess < p.stuck_ess_per_step;
        let mut sweep: Vec<(f64, &str, Outcome)> = Vec::new();
        for &sigma in &widths {
            let peak = move |x: f64| (-0.5 * ((x - c0) / sigma).powi(2)).exp();
            let window = (c0 - 5.0 * sigma, c0 + 5.0 * sigma);
            let edges = Histogram::new(window.0, window.1, p.peak_bins).edges();
            let reference = reference_masses(peak, &edges);
            let case = Case {
                window,
                reference: &reference,
                steps: p.mutations,
                runs: p.stiff_runs,
                ..unit
            };
            for (name, m) in [("walk", walk), ("exp", exp)] {
                let seed = ctx.seed_for(&format!("stiff {sigma} {name}"));
                let o = case.run(&Interval01(peak), &m, |_, _| c0, seed)?;
                sweep.push((sigma, name, o));
            }
        }
        for &sigma in &p.stiff_widths {
            for (name, o) in sweep.iter().filter(|s| s.0 == sigma).map(|s| (s.1, &s.2)) {
                let (acc, ess, l1) = (o.acceptance.rate(), o.ess(), o.l1_ci().0);
                let flagged = stuck(acc, ess);
                let (label, expected, pass) = if name == "walk" {
                    (
                        format!("peak σ = {}, walk of width {}", sci(sigma), p.walk_width),
                        format!(
                            "acceptance collapses: flagged stuck (acceptance < {} or ESS/mutation < {})",
                            sci(p.stuck_acceptance),
                            sci(p.stuck_ess_per_step)
                        ),
                        flagged,
                    )
                } else {
                    (
                        format!(
                            "peak σ = {}, exponential step r ∈ [{}, {}]",
                            sci(sigma),
                            sci(p.exp_rmin),
                            sci(p.exp_rmax)
                        ),
                        format!("not stuck; L1 over ±5σ < {}", p.l1_limit),
                        !flagged && l1 < p.l1_limit,
                    )
                };
                table.row(
                    "stiffness",
                    label,
                    expected,
                    format!(
                        "acceptance {}, ESS/mutation {}, L1 {} → {}",
                        sci(acc),
                        sci(ess),
                        num(l1),
                        if flagged { "flagged stuck" } else { "not stuck" }
                    ),
                    pass,
                    json!({"sigma": sigma, "mutation": name, "acceptance": acc, "ess_per_mutation": ess,
                           "l1": l1, "stuck": flagged}),
                );
            }
        }
        bar.inc(1);

        // --- Support.
        // Mass within ~1e-11 of the boundary: f = e^(−x/λ).
        let lambda = p.boundary_length;
        let window = (0.0, 10.0 * lambda);
        let edges = Histogram::new(window.0, window.1, p.peak_bins).edges();
        let decay: Vec<f64> = edges
            .windows(2)
            .map(|e| (-e[0] / lambda).exp() - (-e[1] / lambda).exp())
            .collect();
        let total: f64 = decay.iter().sum();
        let decay: Vec<f64> = decay.iter().map(|m| m / total).collect();
        let boundary = Case {
            window,
            reference: &decay,
            ..unit
        };
        let o = boundary.run(
            &Interval01(move |x: f64| (-x / lambda).exp()),
            &mix(Step1D::exp(p.boundary_rmin, p.exp_rmax)),
            |_, _| 0.0,
            ctx.seed_for("boundary"),
        )?;
        let (l, ci) = o.l1_ci();
        table.row(
            "support",
            format!("f = e^(−x/λ), λ = {} (mass at the boundary 0)", sci(lambda)),
            format!(
                "L1 over [0, 10λ] < {}; no state and no weight below 0; no NaN",
                p.l1_limit
            ),
            format!(
                "L1 {} ± {}; states outside [0, 1]: {}; weight recorded outside: {}; NaN/inf {}; acceptance {}",
                num(l),
                num(ci),
                o.watch.states_outside,
                num(o.watch.weight_outside),
                o.watch.nonfinite,
                num(o.acceptance.rate())
            ),
            l < p.l1_limit
                && o.watch.states_outside == 0
                && o.watch.weight_outside == 0.0
                && o.watch.nonfinite == 0,
            json!({"lambda": lambda, "l1": l, "l1_ci95": ci, "states_outside": o.watch.states_outside,
                   "weight_outside": o.watch.weight_outside, "nonfinite": o.watch.nonfinite}),
        );

        // A jump of step_height at 0.5.
        let h = p.step_height;
        let step = move |x: f64| if x < 0.5 { 1.0 } else { h };
        let step_mass = |a: f64, b: f64| (b.min(0.5) - a.min(0.5)) + h * (b.max(0.5) - a.max(0.5));
        let edges = Histogram::new(0.0, 1.0, p.bins).edges();
        let exact_step: Vec<f64> = edges
            .windows(2)
            .map(|e| step_mass(e[0], e[1]) / step_mass(0.0, 1.0))
            .collect();
        let o = Case {
            reference: &exact_step,
            ..unit
        }
        .run(
            &Interval01(step),
            &slide_mix,
            anywhere,
            ctx.seed_for("step"),
        )?;
        let (l, _) = o.l1_ci();
        let (left, left_ci) = mean_ci95(&o.left);
        let left_exact = 1.0 / (1.0 + h);
        table.row(
            "support",
            format!("discontinuous: f = 1 on [0, 0.5), {h} on [0.5, 1]"),
            format!(
                "mass left of 0.5 = 1/(1 + {h}) = {} within 2× the 95% CI; L1 < {}",
                num(left_exact),
                p.l1_limit
            ),
            format!(
                "mass left {} ± {}; L1 {}; NaN/inf {}",
                num(left),
                num(left_ci),
                num(l),
                o.watch.nonfinite
            ),
            (left - left_exact).abs() <= 2.0 * left_ci && l < p.l1_limit && o.watch.nonfinite == 0,
            json!({"height": h, "left_mass": left, "left_mass_ci95": left_ci, "left_exact": left_exact, "l1": l}),
        );

        // f(x0) = 0: f1 at its zero x0 = 0.5.
        let o = unit.run(
            &scaled(1.0),
            &slide_mix,
            |_, _| 0.5,
            ctx.seed_for("zero start"),
        )?;
        let (l, ci) = o.l1_ci();
        let (l0, ci0) = base.l1_ci();
        let first_weight = o.first_weights.iter().cloned().fold(0.0f64, f64::max);
        table.row(
            "support",
            "f(x0) = 0: f1 started at x0 = 0.5".into(),
            "the first move is accepted (a = 1) and x0 gets weight 0; L1 as from a uniform start (within the 95% CIs)".into(),
            format!(
                "first move accepted in {}/{} runs; largest weight at x0 {}; L1 {} ± {} (uniform start {} ± {})",
                o.first_accepted,
                p.runs,
                num(first_weight),
                num(l),
                num(ci),
                num(l0),
                num(ci0)
            ),
            o.first_accepted == p.runs as u64 && first_weight == 0.0 && (l - l0).abs() <= ci + ci0,
            json!({"first_accepted": o.first_accepted, "runs": p.runs, "first_weight": first_weight,
                   "l1": l, "l1_ci95": ci, "l1_uniform_start": l0}),
        );

        // A zero gap wider than the walk: chains started on both sides.
        let [ga, gb] = p.gap;
        let gapped = move |x: f64| if x <= ga || x >= gb { 1.0 } else { 0.0 };
        let exact_gap: Vec<f64> = edges
            .windows(2)
            .map(|e| {
                let inside = |a: f64, b: f64| (b.min(ga) - a.min(ga)) + (b.max(gb) - a.max(gb));
                inside(e[0], e[1]) / inside(0.0, 1.0)
            })
            .collect();
        let gap_case = Case {
            reference: &exact_gap,
            split: 0.5 * (ga + gb),
            ..unit
        };
        let apart = move |k: usize, rng: &mut Rng| {
            if k.is_multiple_of(2) {
                ga * uniform(rng)
            } else {
                gb + (1.0 - gb) * uniform(rng)
            }
        };
        let left_gap = ga / (ga + 1.0 - gb);
        let mut gap_traces = Vec::new();
        for (label, m) in [
            (
                format!("walk of width {} only", p.walk_width),
                mix_or_walk(&walk, None),
            ),
            (
                format!("walk + {} uniform restarts", p.mix_uniform),
                mix_or_walk(&walk, Some(p.mix_uniform)),
            ),
        ] {
            let o = gap_case.run(&Interval01(gapped), &m, apart, ctx.seed_for("gap"))?;
            let rhat = gelman_rubin(&o.traces);
            let (left, left_ci) = mean_ci95(&o.left);
            let crossings: u64 = o.crossings.iter().sum();
            let flagged = rhat.is_nan() || rhat > p.rhat_limit;
            let restarts = m.components().len() > 1;
            let (expected, pass) = if restarts {
                (
                    format!(
                        "ergodic: R̂ <= {}, mass left of the gap {} within 2× the 95% CI",
                        p.rhat_limit,
                        num(left_gap)
                    ),
                    !flagged && (left - left_gap).abs() <= 2.0 * left_ci,
                )
            } else {
                (
                    format!(
                        "not ergodic, and detected: R̂ > {} for chains started on either side",
                        p.rhat_limit
                    ),
                    flagged,
                )
            };
            table.row(
                "support",
                format!("zero gap ({ga}, {gb}), {label}"),
                expected,
                format!(
                    "R̂ {}; crossings of the gap {} in {} runs; mass left {} ± {} → {}",
                    num(rhat),
                    crossings,
                    p.runs,
                    num(left),
                    num(left_ci),
                    if flagged {
                        "detected: the chains do not mix"
                    } else {
                        "mixing"
                    }
                ),
                pass,
                json!({"restarts": restarts, "rhat": rhat, "crossings": crossings, "left_mass": left,
                       "left_mass_ci95": left_ci, "left_exact": left_gap, "not_mixing": flagged}),
            );
            gap_traces.push((label, o.traces, o.trace_stride));
        }
        bar.inc(1);

        // --- One long chain with expected-values weights.
        let long = long_chain(p, &slide_mix, &exact_f1, ctx.seed_for("long"))?;
        let last = *long.last().expect("checkpoints");
        let drift = (last.total - last.steps as f64).abs() / last.steps as f64;
        let naive_drift = (last.naive - last.steps as f64).abs() / last.steps as f64;
        table.row(
            "long chain",
            format!("{} steps of the slide's mix on f1", sci(last.steps as f64)),
            format!(
                "histogram total = steps to rounding (relative error < {}); 2 weights recorded per step",
                sci(p.long_drift_limit)
            ),
            format!(
                "relative error {} (plain f64 sums per bin: {}); {} weights recorded = 2 × {}",
                sci(drift),
                sci(naive_drift),
                last.records,
                last.steps
            ),
            drift < p.long_drift_limit && last.records == 2 * last.steps,
            json!({"steps": last.steps, "total_weight": last.total, "relative_error": drift,
                   "naive_relative_error": naive_drift, "records": last.records}),
        );
        let decades: Vec<&LongPoint> = long
            .iter()
            .filter(|q| q.steps >= 10_000 && is_power_of_ten(q.steps))
            .collect();
        let falling = decades.windows(2).all(|w| w[1].l1 < w[0].l1);
        let slope = slope_loglog(&decades);
        table.row(
            "long chain",
            "L1 error along the long chain".into(),
            "keeps falling: lower at every decade from 1e4 steps to the end".into(),
            format!(
                "L1 {} (log-log slope {}, 1/√N is −0.5)",
                decades
                    .iter()
                    .map(|q| format!("{}: {}", sci(q.steps as f64), num(q.l1)))
                    .collect::<Vec<_>>()
                    .join(", "),
                num(slope)
            ),
            falling && decades.len() >= 2,
            json!({"l1_by_decade": decades.iter().map(|q| [q.steps as f64, q.l1]).collect::<Vec<_>>(), "slope": slope}),
        );
        bar.inc(1);

        // --- Mutation extremes.
        let rmax = p.exp_rmax;
        for (label, rmin) in [
            (
                format!("exponential step, rmin/rmax = {}", sci(p.extreme_ratio)),
                rmax * p.extreme_ratio,
            ),
            ("exponential step, rmin = rmax".to_string(), rmax),
        ] {
            let m = Step1D::exp(rmin, rmax);
            let x = extreme_proposals(&m, rmin, rmax, p.extreme_proposals, ctx.seed_for(&label));
            let o = unit.run(&scaled(1.0), &mix(m), anywhere, ctx.seed_for(&label))?;
            let (l, _) = o.l1_ci();
            let fixed = rmin == rmax;
            let (expected, pass, shape) = if fixed {
                (
                    "every proposal is x ± rmax exactly; no NaN; f1 histogram L1 < limit"
                        .to_string(),
                    x.off_fixed == 0,
                    format!("{} proposals ≠ ±rmax", x.off_fixed),
                )
            } else {
                (
                    "r in [rmin, rmax], log r uniform (χ² p > 0.001), no NaN; f1 histogram L1 < limit".to_string(),
                    x.p_log_uniform > 1e-3,
                    format!("log r uniform: χ² p = {}", num(x.p_log_uniform)),
                )
            };
            let pass = pass
                && x.nan == 0
                && x.r_min >= rmin * (1.0 - 1e-12)
                && x.r_max <= rmax
                && x.density_finite
                && l < p.l1_limit
                && o.watch.nonfinite == 0;
            table.row(
                "mutation extremes",
                label.clone(),
                expected.replace("limit", &num(p.l1_limit)),
                format!(
                    "r in [{}, {}] over {} proposals from x = 0; {shape}; NaN {}; ln T finite: {}; f1 mix L1 {}",
                    sci(x.r_min),
                    sci(x.r_max),
                    p.extreme_proposals,
                    x.nan,
                    x.density_finite,
                    num(l)
                ),
                pass,
                json!({"rmin": rmin, "rmax": rmax, "r_min_seen": x.r_min, "r_max_seen": x.r_max,
                       "nan": x.nan, "off_fixed": x.off_fixed, "p_log_uniform": x.p_log_uniform, "l1": l}),
            );
        }
        let w = wrap_check(p.extreme_proposals, ctx.seed_for("wrap"));
        table.row(
            "mutation extremes",
            "wrap-around on [0, 1): mutations::wrap01 and WrapWalk".into(),
            "no coordinate equals 1.0 or leaves [0, 1); a naive x − floor(x) is shown to fail on the same inputs".into(),
            format!(
                "{} of {} wrapped values outside [0, 1) ({} of them WrapWalk proposals); naive x − floor(x): {} equal 1.0",
                w.bad, w.tried, w.walk_tried, w.naive_ones
            ),
            w.bad == 0 && w.naive_ones > 0,
            json!({"tried": w.tried, "outside": w.bad, "naive_equal_one": w.naive_ones}),
        );
        bar.inc(1);

        image_cases(p, ctx, &mut table)?;
        bar.inc(1);
        photon_case(p, ctx, &mut table)?;
        bar.inc(1);
        bar.finish_and_clear();

        // --- Figures.
        let floor = |v: f64, n: f64| if v > 0.0 { v } else { 0.5 / n };
        let series = |name: &str, f: &dyn Fn(&Outcome) -> f64| -> Vec<(f64, f64)> {
            sweep
                .iter()
                .filter(|s| s.1 == name)
                .map(|s| (s.0, f(&s.2)))
                .collect()
        };
        let proposals = (p.stiff_runs as u64 * p.mutations) as f64;
        let acc = |o: &Outcome| floor(o.acceptance.rate(), proposals);
        let fig_acc = LineChart::new(
            "Stiff peak: acceptance collapses for a fixed-width walk",
            "peak width σ (Gaussian on [0, 1])",
            "acceptance rate",
        )
        .log_log()
        .line(
            Line::new(
                format!(
                    "walk, width {} (0 accepted drawn at 0.5/proposals)",
                    p.walk_width
                ),
                series("walk", &acc),
            )
            .markers(),
        )
        .line(
            Line::new(
                format!(
                    "exponential step, r ∈ [{}, {}]",
                    sci(p.exp_rmin),
                    sci(p.exp_rmax)
                ),
                series("exp", &acc),
            )
            .markers(),
        )
        .hline(p.stuck_acceptance, "stuck below this acceptance")
        .legend_at(Corner::LowerRight)
        .save(report.dir(), "stiff_acceptance")?;
        let ess = |o: &Outcome| o.ess();
        let fig_ess = LineChart::new(
            "Stiff peak: effective samples per mutation",
            "peak width σ (Gaussian on [0, 1])",
            "ESS per mutation (a chain that never moves: 1/mutations)",
        )
        .log_log()
        .line(
            Line::new(
                format!("walk, width {}", p.walk_width),
                series("walk", &ess),
            )
            .markers(),
        )
        .line(Line::new("exponential step", series("exp", &ess)).markers())
        .hline(p.stuck_ess_per_step, "stuck below this ESS")
        .legend_at(Corner::LowerRight)
        .save(report.dir(), "stiff_ess")?;
        for name in ["walk", "exp"] {
            report.series(
                &format!("acceptance_vs_width:{name}"),
                &series(name, &|o: &Outcome| o.acceptance.rate()),
            );
            report.series(&format!("ess_vs_width:{name}"), &series(name, &ess));
        }

        let sigma = p.stiff_widths[0];
        let mut panels = Vec::new();
        for (name, o) in sweep.iter().filter(|s| s.0 == sigma).map(|s| (s.1, &s.2)) {
            let z: Vec<f64> = o.hist.edges().iter().map(|e| (e - c0) / sigma).collect();
            let dz = z[1] - z[0];
            let (a, e) = (o.acceptance.rate(), o.ess());
            panels.push(HistPanel {
                title: format!(
                    "{name}: acceptance {}, {}",
                    sci(a),
                    if stuck(a, e) {
                        "flagged stuck"
                    } else {
                        "not stuck"
                    }
                ),
                density: o.hist.masses().iter().map(|m| m / dz).collect(),
                edges: z,
                reference: (0..=200)
                    .map(|i| -5.0 + 10.0 * i as f64 / 200.0)
                    .map(|z| {
                        (
                            z,
                            (-0.5 * z * z).exp() / (2.0 * std::f64::consts::PI).sqrt(),
                        )
                    })
                    .collect(),
                reference_name: "exact: standard normal".into(),
            });
        }
        let fig_hist = save_histograms(
            report.dir(),
            "stiff_histograms",
            &format!(
                "Peak σ = {}: histograms in z = (x − {c0})/σ after {} mutations × {} runs",
                sci(sigma),
                sci(p.mutations as f64),
                p.stiff_runs
            ),
            &panels,
            2,
        )?;

        let mut gap_figs = Vec::new();
        for (i, (label, traces, stride)) in gap_traces.iter().enumerate() {
            let mut chart = LineChart::new(
                format!("Zero gap ({ga}, {gb}): {label}"),
                "mutation",
                "x of the chain",
            );
            for (k, t) in traces.iter().take(2).enumerate() {
                let pts: Vec<(f64, f64)> = t
                    .iter()
                    .take(400)
                    .enumerate()
                    .map(|(j, &x)| ((j as u64 * stride[k]) as f64, x))
                    .collect();
                let side = if k % 2 == 0 { "left" } else { "right" };
                chart = chart.line(Line::new(format!("chain started {side} of the gap"), pts));
            }
            let fig = chart.save(report.dir(), &format!("gap_traces_{i}"))?;
            gap_figs.push((fig, label.clone()));
        }

        let l1_points: Vec<(f64, f64)> = long.iter().map(|q| (q.steps as f64, q.l1)).collect();
        let (n0, e0) = l1_points[0];
        let ideal: Vec<(f64, f64)> = long
            .iter()
            .map(|q| (q.steps as f64, e0 * (n0 / q.steps as f64).sqrt()))
            .collect();
        let fig_long = LineChart::new(
            format!(
                "One chain of {} steps: L1 error of the f1 histogram",
                sci(last.steps as f64)
            ),
            "mutations",
            format!("L1 error, {} bins", p.bins),
        )
        .log_log()
        .line(Line::new("expected-values histogram", l1_points.clone()).markers())
        .line(Line::new("∝ 1/√N", ideal).dashed())
        .save(report.dir(), "long_chain_l1")?;
        let drift_floor = 1e-18;
        let rel = |v: f64, n: u64| ((v - n as f64).abs() / n as f64).max(drift_floor);
        let fig_drift = LineChart::new(
            "Total recorded weight against the number of steps",
            "mutations",
            "|Σw − steps| / steps (0 drawn at 1e-18)",
        )
        .log_log()
        .line(
            Line::new(
                "Histogram (blocked, compensated sums)",
                long.iter()
                    .map(|q| (q.steps as f64, rel(q.total, q.steps)))
                    .collect(),
            )
            .markers(),
        )
        .line(
            Line::new(
                "plain f64 sum per bin",
                long.iter()
                    .map(|q| (q.steps as f64, rel(q.naive, q.steps)))
                    .collect(),
            )
            .dashed()
            .markers(),
        )
        .hline(p.long_drift_limit, "limit")
        .save(report.dir(), "long_chain_total")?;
        report.series("long_chain_l1_vs_mutations", &l1_points);

        // --- Report.
        report.text(&format!(
            "Each case states what a correct sampler gives, measures it and computes pass or fail. \
             Unless said otherwise a case is {runs} independent runs of {n} mutations recording expected \
             values (slide 15) into {bins} bins on [0, 1]; the mix is the slides' {pu} uniform / {pw} walk \
             of width {w}. L1 errors are means ± 95% CI over the runs. A chain is flagged **stuck** when its \
             acceptance is below {sa} or it has fewer than {se} effective samples per mutation; chains \
             started on either side of a gap are said **not to mix** when their Gelman–Rubin R̂ exceeds {rh}.",
            runs = p.runs,
            n = sci(p.mutations as f64),
            bins = p.bins,
            pu = p.mix_uniform,
            pw = 1.0 - p.mix_uniform,
            w = p.walk_width,
            sa = sci(p.stuck_acceptance),
            se = sci(p.stuck_ess_per_step),
            rh = p.rhat_limit
        ));
        report.heading("Cases");
        report.table(
            &["group", "case", "expected", "measured", "verdict"],
            &table.markdown_rows(),
        );
        report.heading("Stiff peaks");
        report.text(&format!(
            "A Gaussian peak exp(−½((x − {c0})/σ)²) on [0, 1], every chain started at its centre, \
             {} runs of {} mutations per width and mutation.",
            p.stiff_runs,
            sci(p.mutations as f64)
        ));
        report.figures_side_by_side(&[
            (fig_acc, "acceptance against peak width".into()),
            (
                fig_ess,
                "effective samples per mutation against peak width".into(),
            ),
        ]);
        report.figure(
            &fig_hist,
            "histograms of the stuck walk and the exponential step",
        );
        report.heading("Zero gap");
        report.figures_side_by_side(&gap_figs);
        report.heading("Long chain");
        report.figures_side_by_side(&[
            (fig_long, "L1 error along one long chain".into()),
            (fig_drift, "accumulated weight against steps".into()),
        ]);
        report.heading("Images and photons");
        let [w, h] = p.image_size;
        report.text(&format!(
            "The image cases render {w}×{h} films by Metropolis sampling of (u, v, t) \
             (`image_mlt::render_metropolis`: {chains} chains, {steps} steps in all, {pn} new (u, v, t), \
             else an exponential step r ∈ [{r0}, {r1}] px; filter {filter}). `Scene::black` has no light, \
             so b = 0; `Scene::single_bright_pixel` is a sphere of radiance 1e4 and diameter 0.3 px in \
             the middle pixel of a black frame, compared with a stratified render of {rspp} samples per \
             pixel. The photon case starts the adaptive photon chain on the `closed` scene (the `slit` \
             scene with its hole shut) with a bound of {tries} uniform tries; its time is in the table \
             (and under timing keys in results.json) but the verdict does not use it.",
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

        let groups = [
            (
                "scale",
                "Scaling f1 by 1e-300, 1e300 and into denormals (1e-320) leaves its histogram as it was, without NaN or inf",
            ),
            (
                "stiffness",
                "On stiff peaks a fixed-width walk collapses and is flagged stuck, while exponential steps keep sampling correctly",
            ),
            (
                "support",
                "Boundary mass, a discontinuity and a zero start are sampled right; a zero gap without uniform restarts is detected as non-ergodic",
            ),
            (
                "long chain",
                "A long expected-values chain keeps its histogram total equal to its steps and its L1 error falling",
            ),
            (
                "mutation extremes",
                "Extreme exponential steps stay in [rmin, rmax] without NaN, and wrap-around never gives 1.0",
            ),
            (
                "images",
                "Metropolis images stay finite: an all-black scene (b̂ = 0) gives an exactly black image, and a single very bright pixel matches its stratified reference with the dark pixels left at 0",
            ),
            (
                "photons",
                "V_c = 0 is a clear one-line error after exactly start_tries tries, not an endless loop",
            ),
        ];
        for (group, claim) in groups {
            let rows: Vec<&Row> = table.rows.iter().filter(|r| r.group == group).collect();
            let passed = rows.iter().filter(|r| r.pass).count();
            let failed: Vec<&str> = rows
                .iter()
                .filter(|r| !r.pass)
                .map(|r| r.case.as_str())
                .collect();
            report.claim(
                claim,
                passed == rows.len() && !rows.is_empty(),
                if failed.is_empty() {
                    format!("{passed}/{} cases pass", rows.len())
                } else {
                    format!(
                        "{passed}/{} cases pass; failed: {}",
                        rows.len(),
                        failed.join("; ")
                    )
                },
            );
        }
        report.result("cases", &table.rows);
        Ok(())
    }
}

/// f(x) on [0, 1], zero outside (where f itself is not evaluated).
#[derive(Clone, Copy)]
struct Interval01<F>(F);

impl<F: Fn(f64) -> f64> Target<f64> for Interval01<F> {
    #[inline(always)]
    fn f(&self, x: &f64) -> f64 {
        if (0.0..=1.0).contains(x) {
            (self.0)(*x)
        } else {
            0.0
        }
    }
}

/// Bin masses of `f` on [0, 1] by the midpoint rule, 8192 points a bin: exact
/// enough for f1 (error ~1e-12) and right for the staircase f1·1e-320 is
/// stored as, where adaptive quadrature would chase every step.
fn own_masses(f: impl Fn(f64) -> f64, bins: usize) -> Vec<f64> {
    let n = bins * 8192;
    let mut m = vec![0.0; bins];
    for i in 0..n {
        let x = (i as f64 + 0.5) / n as f64;
        m[((x * bins as f64) as usize).min(bins - 1)] += f(x);
    }
    let total = metro::stats::sum(&m);
    m.iter().map(|v| v / total).collect()
}

/// The walk alone, or mixed with uniform restarts of probability `p`.
fn mix_or_walk(walk: &Step1D, p: Option<f64>) -> Mixture<Step1D> {
    let parts = match p {
        None => vec![(1.0, *walk)],
        Some(p) => vec![(p, Step1D::uniform(0.0, 1.0)), (1.0 - p, *walk)],
    };
    Mixture::new(parts).expect("valid probabilities")
}

/// One case: `runs` chains of `steps` mutations, a histogram of `window`
/// compared with `reference`, a watch on `domain` and on crossings of `split`.
#[derive(Clone, Copy)]
struct Case<'a> {
    window: (f64, f64),
    reference: &'a [f64],
    domain: (f64, f64),
    split: f64,
    steps: u64,
    runs: usize,
}

/// What the runs of a case measured.
struct Outcome {
    l1: Vec<f64>,
    run_masses: Vec<Vec<f64>>,
    ess_per_step: Vec<f64>,
    acceptance: Acceptance,
    hist: Histogram,
    watch: Watch,
    /// Fraction of each run's weight left of `split`.
    left: Vec<f64>,
    crossings: Vec<u64>,
    traces: Vec<Vec<f64>>,
    trace_stride: Vec<u64>,
    first_accepted: u64,
    first_weights: Vec<f64>,
}

impl Outcome {
    fn l1_ci(&self) -> (f64, f64) {
        mean_ci95(&self.l1)
    }
    /// Each run's L1 error against other bin masses.
    fn l1_to(&self, reference: &[f64]) -> Vec<f64> {
        self.run_masses
            .iter()
            .map(|m| l1_error(m, reference))
            .collect()
    }
    fn ess(&self) -> f64 {
        mean(&self.ess_per_step)
    }
}

impl Case<'_> {
    fn run<T, M>(
        &self,
        target: &T,
        mutation: &M,
        start: impl Fn(usize, &mut Rng) -> f64 + Sync,
        seed: u64,
    ) -> Result<Outcome>
    where
        T: Target<f64> + Sync,
        M: Mutation<f64> + Clone + Sync,
    {
        let bins = self.reference.len();
        let runs = run_parallel(self.runs, seed, |k, mut rng| {
            let x0 = start(k, &mut rng);
            let mut rec = (
                Histogram::new(self.window.0, self.window.1, bins),
                (Trace::new(1 << 14), Watch::new(self.domain, self.split)),
            );
            let mut chain = Chain::new(target, mutation.clone(), x0, rng)?;
            chain.run(1, &mut rec)?;
            let first = chain.stats.total_accepted();
            chain.run(self.steps - 1, &mut rec)?;
            let (hist, (trace, watch)) = rec;
            Ok::<_, metro::engine::InvalidTarget>((hist, trace, watch, chain.stats, first))
        });
        let mut out = Outcome {
            l1: Vec::new(),
            run_masses: Vec::new(),
            ess_per_step: Vec::new(),
            acceptance: Acceptance::default(),
            hist: Histogram::new(self.window.0, self.window.1, bins),
            watch: Watch::new(self.domain, self.split),
            left: Vec::new(),
            crossings: Vec::new(),
            traces: Vec::new(),
            trace_stride: Vec::new(),
            first_accepted: 0,
            first_weights: Vec::new(),
        };
        for r in runs {
            let (hist, trace, watch, stats, first): (Histogram, Trace, Watch, Acceptance, u64) =
                r.map_err(metro::error::Error::from)?;
            out.l1.push(l1_error(&hist.masses(), self.reference));
            out.run_masses.push(hist.masses());
            out.ess_per_step.push(trace.ess() / self.steps as f64);
            out.acceptance.merge(&stats);
            out.hist.merge(&hist);
            out.left.push(watch.left / (watch.left + watch.right));
            out.crossings.push(watch.crossings);
            out.first_weights
                .push(watch.first_weight.unwrap_or(f64::NAN));
            out.first_accepted += first;
            out.watch.nonfinite += watch.nonfinite;
            out.watch.states_outside += watch.states_outside;
            out.watch.weight_outside += watch.weight_outside;
            out.trace_stride.push(trace.stride);
            out.traces.push(trace.values);
        }
        Ok(out)
    }
}

/// Watches a chain for what must never happen — a NaN or infinite weight or
/// state, a state or weight outside the domain — and counts crossings of
/// `split` and the weight on either side of it.
#[derive(Debug, Clone)]
struct Watch {
    domain: (f64, f64),
    split: f64,
    side: Option<bool>,
    crossings: u64,
    nonfinite: u64,
    states_outside: u64,
    weight_outside: f64,
    left: f64,
    right: f64,
    first_weight: Option<f64>,
}

impl Watch {
    fn new(domain: (f64, f64), split: f64) -> Watch {
        Watch {
            domain,
            split,
            side: None,
            crossings: 0,
            nonfinite: 0,
            states_outside: 0,
            weight_outside: 0.0,
            left: 0.0,
            right: 0.0,
            first_weight: None,
        }
    }
}

impl Recorder<f64> for Watch {
    #[inline(always)]
    fn record(&mut self, x: &f64, w: f64) {
        self.first_weight.get_or_insert(w);
        self.nonfinite += !(x.is_finite() && w.is_finite()) as u64;
        if !(self.domain.0..=self.domain.1).contains(x) {
            self.weight_outside += w;
        } else if *x < self.split {
            self.left += w;
        } else {
            self.right += w;
        }
    }
    #[inline(always)]
    fn end_step(&mut self, x: &f64) {
        self.states_outside += !(self.domain.0..=self.domain.1).contains(x) as u64;
        let side = *x < self.split;
        if self.side.is_some_and(|s| s != side) {
            self.crossings += 1;
        }
        self.side = Some(side);
    }
}

/// The same bins as the histogram, each a plain f64 running sum: the naive
/// accumulation its blocked, compensated sums are compared with. (A running
/// sum of all weights would not show it: each step's pair 1 − a, a adds up to
/// exactly 1, so a single total stays an exact integer.)
struct PlainBins {
    scale: f64,
    sums: Vec<f64>,
}

impl Recorder<f64> for PlainBins {
    #[inline(always)]
    fn record(&mut self, x: &f64, w: f64) {
        let k = ((*x * self.scale) as usize).min(self.sums.len() - 1);
        if (0.0..=1.0).contains(x) {
            self.sums[k] += w;
        }
    }
}

#[derive(Debug, Clone, Copy)]
struct LongPoint {
    steps: u64,
    l1: f64,
    total: f64,
    naive: f64,
    records: u64,
}

/// One chain of `long_mutations` steps, measured at every decade and
/// half-decade.
fn long_chain(
    p: &Params,
    mutation: &Mixture<Step1D>,
    exact: &[f64],
    seed: u64,
) -> Result<Vec<LongPoint>> {
    let target = Interval01(f1);
    let mut rng = metro::rng::stream(seed, 0);
    let x0 = uniform(&mut rng);
    let mut rec = (
        Histogram::new(0.0, 1.0, p.bins),
        PlainBins {
            scale: p.bins as f64,
            sums: vec![0.0; p.bins],
        },
    );
    let mut chain = Chain::new(&target, mutation.clone(), x0, rng)?;
    let mut marks = metro::stats::checkpoints(1000, p.long_mutations, 2);
    marks.retain(|&m| m <= p.long_mutations);
    let mut out = Vec::new();
    for m in marks {
        chain.run(m - chain.steps, &mut rec)?;
        let h = &rec.0;
        out.push(LongPoint {
            steps: chain.steps,
            l1: l1_error(&h.masses(), exact),
            total: h.total_weight() + h.outside(),
            naive: metro::stats::sum(&rec.1.sums),
            records: h.records(),
        });
    }
    Ok(out)
}

fn is_power_of_ten(n: u64) -> bool {
    let mut n = n;
    while n >= 10 && n.is_multiple_of(10) {
        n /= 10;
    }
    n == 1
}

/// Least-squares slope of log L1 against log steps.
fn slope_loglog(points: &[&LongPoint]) -> f64 {
    let xy: Vec<(f64, f64)> = points
        .iter()
        .map(|q| ((q.steps as f64).ln(), q.l1.ln()))
        .collect();
    let n = xy.len() as f64;
    let (mx, my) = (
        xy.iter().map(|v| v.0).sum::<f64>() / n,
        xy.iter().map(|v| v.1).sum::<f64>() / n,
    );
    let sxy: f64 = xy.iter().map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = xy.iter().map(|(x, _)| (x - mx) * (x - mx)).sum();
    sxy / sxx
}

/// What the proposals of an exponential step from x = 0 (where x ± r is
/// exact) looked like.
struct ExtremeDraws {
    r_min: f64,
    r_max: f64,
    nan: u64,
    off_fixed: u64,
    p_log_uniform: f64,
    density_finite: bool,
}

fn extreme_proposals(m: &Step1D, rmin: f64, rmax: f64, n: u64, seed: u64) -> ExtremeDraws {
    let mut rng = metro::rng::stream(seed, 0);
    let decades = ((rmax / rmin).log10().round() as usize).max(1);
    let mut counts = vec![0.0; decades];
    let mut d = ExtremeDraws {
        r_min: f64::INFINITY,
        r_max: 0.0,
        nan: 0,
        off_fixed: 0,
        p_log_uniform: f64::NAN,
        density_finite: true,
    };
    for _ in 0..n {
        let r = m.propose(&0.0, &mut rng).state.abs();
        if r.is_nan() {
            d.nan += 1;
            continue;
        }
        d.r_min = d.r_min.min(r);
        d.r_max = d.r_max.max(r);
        d.off_fixed += (r != rmax) as u64;
        let k = ((rmax / r).log10().floor() as usize).min(decades - 1);
        counts[k] += 1.0;
    }
    if rmin < rmax {
        let probs = vec![1.0 / decades as f64; decades];
        d.p_log_uniform = chi_square(&counts, &probs).p_value;
    }
    // ln T at both ends of the range, and the extreme ξ of both ends.
    let xi_max = ((1u64 << 53) - 1) as f64 / (1u64 << 53) as f64;
    if let Step1D::Exp(e) = *m {
        for r in [e.radius(0.0), e.radius(xi_max)] {
            d.r_min = d.r_min.min(r);
            d.r_max = d.r_max.max(r);
            d.density_finite &= m.ln_density(&0.0, &r).is_finite();
        }
    }
    d
}

/// How wrap-around fared on inputs built to hit 1.0.
struct WrapCheck {
    tried: u64,
    walk_tried: u64,
    bad: u64,
    naive_ones: u64,
}

fn wrap_check(n: u64, seed: u64) -> WrapCheck {
    let mut rng = metro::rng::stream(seed, 0);
    let mut w = WrapCheck {
        tried: 0,
        walk_tried: 0,
        bad: 0,
        naive_ones: 0,
    };
    let below_one = 1.0 - f64::EPSILON / 2.0;
    let check = |x: f64, w: &mut WrapCheck| {
        let y = wrap01(x);
        w.tried += 1;
        w.bad += !(0.0..1.0).contains(&y) as u64;
        w.naive_ones += (x - x.floor() == 1.0) as u64;
    };
    let fixed = [
        -1e-17,
        -1e-300,
        -5e-324,
        -0.0,
        0.0,
        1.0,
        below_one,
        -1.0,
        2.0,
        -f64::EPSILON / 4.0,
        3.0 - 4.0 * f64::EPSILON,
        -7.0 - 1e-16,
    ];
    for x in fixed {
        check(x, &mut w);
    }
    // Steps from near 0 and near 1 of sizes from 1 down to the denormals.
    for _ in 0..n / 2 {
        let u = uniform(&mut rng);
        let base = if u < 1.0 / 3.0 {
            uniform(&mut rng) * 1e-15
        } else if u < 2.0 / 3.0 {
            below_one - uniform(&mut rng) * 1e-15
        } else {
            uniform(&mut rng)
        };
        let size = 10f64.powf(-(uniform(&mut rng) * 323.0));
        let sign = if uniform(&mut rng) < 0.5 { 1.0 } else { -1.0 };
        check(base + sign * size, &mut w);
    }
    // The mutation itself, from the same kind of states, tiny and big widths.
    let mut x = 0.0;
    for i in 0..n / 2 {
        let width = [1e-17, 1e-300, 0.1, 2.0][(i % 4) as usize];
        let m = WrapWalk { width };
        if i % 64 == 0 {
            x = [0.0, below_one, 5e-324][(i / 64 % 3) as usize];
        }
        x = m.propose(&x, &mut rng).state;
        w.walk_tried += 1;
        w.tried += 1;
        w.bad += !(0.0..1.0).contains(&x) as u64;
    }
    w
}

/// Pixels of `film` with a NaN or infinite channel, and pixels not exactly 0.
fn pixel_counts(film: &Film) -> (usize, usize) {
    let px = film.pixels();
    (
        px.iter()
            .filter(|p| p.iter().any(|c| !c.is_finite()))
            .count(),
        px.iter().filter(|p| p.iter().any(|&c| c != 0.0)).count(),
    )
}

/// `image_mlt::Splat` without its `Y > 0` guard: `w · L / Y` as written,
/// which on a black scene is `0 · (1/0)` = NaN.
struct UnguardedSplat {
    film: Film,
}

impl Recorder<Shaded> for UnguardedSplat {
    fn record(&mut self, s: &Shaded, w: f64) {
        if w > 0.0 {
            self.film.splat(s.x.u, s.x.v, s.l, w / luminance(s.l));
        }
    }
}

/// Chain 0 of `render_metropolis(scene, ..., seed)` (same start-up, start
/// and stream) for `steps` steps, recorded by [`UnguardedSplat`] and scaled
/// by `b̂ / steps`.
fn unguarded_image(
    scene: &Scene,
    strategy: &Strategy,
    settings: &MltSettings,
    steps: u64,
    seed: u64,
) -> Result<Film> {
    let start = StartUp::stratified(scene, settings.startup_spp, derive_seed(seed, 0));
    let mut rng = stream(derive_seed(seed, 1), 0);
    let x0 = start.draw(scene, &mut rng);
    let traced = Traced {
        scene,
        m: *strategy,
    };
    let mut chain = Chain::new(&Luminance, traced, x0, rng)?;
    let mut rec = UnguardedSplat {
        film: Film::new(scene.width(), scene.height(), settings.filter),
    };
    chain.run(steps, &mut rec)?;
    rec.film.scale(start.b / steps as f64);
    Ok(rec.film)
}

/// The two image rows: an all-black scene and a single bright pixel.
fn image_cases(p: &Params, ctx: &Ctx, table: &mut Table) -> Result<()> {
    let [w, h] = p.image_size;
    let filter = filter_from_radius(p.image_filter_radius);
    let scale = image_scale(p).map_err(Error::bad)?;
    let settings = |startup_spp| MltSettings {
        chains: p.image_chains,
        startup_spp,
        filter,
    };
    let chains = p.image_chains as u64;
    let steps = p.image_steps / chains * chains;
    let pixels = w * h;

    // b = 0: b̂ = 0 exactly, and the image must be 0, not 0/0.
    let black = Scene::black(w, h);
    let strategy = Strategy::new(&black, p.image_p_new, Local::Exp(scale));
    let s = settings(p.black_startup_spp);
    let samples = (pixels * p.black_startup_spp) as u64 + p.image_steps;
    let seed = ctx.seed_for("black scene");
    let run = render_metropolis(&black, &strategy, &s, &[samples], seed, |_| ())?;
    let (nonfinite, nonzero) = pixel_counts(&run.film);
    let naive = unguarded_image(&black, &strategy, &s, steps / chains, seed)?;
    let (naive_nonfinite, _) = pixel_counts(&naive);
    table.row(
        "images",
        format!("all-black scene (b = 0), {w}×{h}, Metropolis"),
        "b̂ = 0 and every pixel exactly 0 — no NaN, no inf — after every step ran; the splat w·L/Y without its Y > 0 guard is shown to give NaN on the same chain".into(),
        format!(
            "b̂ = {}; {} of {} steps ran (acceptance {}); pixels ≠ 0: {nonzero} of {pixels}, NaN/inf: {nonfinite}; unguarded splat: {naive_nonfinite} NaN/inf pixels",
            num(run.b),
            run.steps,
            steps,
            num(run.acceptance.rate())
        ),
        run.b == 0.0 && run.steps == steps && nonzero == 0 && nonfinite == 0 && naive_nonfinite > 0,
        json!({"b_hat": run.b, "steps": run.steps, "pixels": pixels, "nonzero_pixels": nonzero,
               "nonfinite_pixels": nonfinite, "unguarded_nonfinite_pixels": naive_nonfinite}),
    );

    // One pixel of radiance 1e4: its value is b̂ times the chain's share of
    // weight there, so both the start-up and the chain must be right.
    let bright = Scene::single_bright_pixel(w, h);
    let reference = render_stratified(
        &bright,
        p.bright_reference_spp,
        filter,
        ctx.seed_for("bright reference"),
    );
    let strategy = Strategy::new(&bright, p.image_p_new, Local::Exp(scale));
    let y_ref = reference.luminance_image();
    let dark: Vec<bool> = y_ref.iter().map(|&y| y == 0.0).collect();
    let (ci, ck) = (w / 2, h / 2);
    let centre = ck * w + ci;
    let seed = ctx.seed_for("bright pixel");
    // Judged as the rows are: relative MSE, the bright pixel, the dark pixels.
    let judge = |film: &Film| {
        let y = film.luminance_image();
        let rel_mse = film.relative_mse(&reference);
        let pixel_error = (y[centre] - y_ref[centre]).abs() / y_ref[centre];
        let dark_max = y
            .iter()
            .zip(&dark)
            .filter(|&(_, &d)| d)
            .map(|(v, _)| v.abs())
            .fold(0.0f64, f64::max);
        let (nonfinite, _) = pixel_counts(film);
        let pass = rel_mse < p.bright_rel_mse_limit
            && pixel_error < p.bright_pixel_tolerance
            && dark_max == 0.0
            && nonfinite == 0;
        (y[centre], rel_mse, pixel_error, dark_max, nonfinite, pass)
    };
    let render = |startup_spp: usize| {
        let samples = (pixels * startup_spp) as u64 + p.image_steps;
        render_metropolis(
            &bright,
            &strategy,
            &settings(startup_spp),
            &[samples],
            seed,
            |_| (),
        )
    };
    let run = render(p.bright_startup_spp)?;
    let (y, rel_mse, pixel_error, dark_max, nonfinite, good) = judge(&run.film);
    // The check must be able to fail: one start-up candidate per pixel
    // (the bright pixel hit with probability ~7%) leaves b̂ far off.
    let coarse = render(1)?;
    let (_, coarse_rel_mse, coarse_error, _, _, coarse_pass) = judge(&coarse.film);
    let dark_pixels = dark.iter().filter(|&&d| d).count();
    table.row(
        "images",
        format!("single pixel of radiance 1e4 against black, {w}×{h}, Metropolis"),
        format!(
            "matches the stratified reference: relative MSE < {}, bright pixel within {}%; the {dark_pixels} pixels black in the reference exactly 0; no NaN/inf; a start-up of 1 candidate per pixel is rejected by the same check",
            sci(p.bright_rel_mse_limit),
            100.0 * p.bright_pixel_tolerance
        ),
        format!(
            "relative MSE {}; bright pixel Y {} vs {} (error {}%); largest Y (in magnitude) on the dark pixels {}; NaN/inf {nonfinite}; b̂ = {}, acceptance new (u,v,t) {}, local {}; 1-candidate start-up: b̂ = {}, relative MSE {}, pixel error {}% → {}",
            sci(rel_mse),
            num(y),
            num(y_ref[centre]),
            num(100.0 * pixel_error),
            num(dark_max),
            num(run.b),
            sci(run.acceptance.rate_of(0)),
            num(run.acceptance.rate_of(1)),
            num(coarse.b),
            sci(coarse_rel_mse),
            num(100.0 * coarse_error),
            if coarse_pass { "passed (the check is too weak)" } else { "rejected" }
        ),
        good && !coarse_pass,
        json!({"rel_mse": rel_mse, "bright_pixel": y, "bright_pixel_reference": y_ref[centre],
               "bright_pixel_rel_error": pixel_error, "dark_pixels": dark_pixels, "dark_max": dark_max,
               "nonfinite_pixels": nonfinite, "b_hat": run.b, "acceptance_new": run.acceptance.rate_of(0),
               "acceptance_local": run.acceptance.rate_of(1), "coarse_b_hat": coarse.b,
               "coarse_rel_mse": coarse_rel_mse, "coarse_pixel_rel_error": coarse_error}),
    );
    Ok(())
}

/// V_c = 0: the photon chain's start-up on the `closed` scene.
fn photon_case(p: &Params, ctx: &Ctx, table: &mut Table) -> Result<()> {
    let res = p.closed_resolution;
    let scene = PhotonScene::closed(res, res);
    let grid = MeasurementGrid::new(&scene, p.closed_radius);
    let bound = p.closed_start_tries;
    let config = ChainConfig {
        theta: Theta::Adaptive {
            target: TARGET_ACCEPTANCE,
            floor: THETA_FLOOR,
        },
        replica_exchange: true,
        start_tries: bound,
    };
    let seed = ctx.seed_for("closed");
    let clock = std::time::Instant::now();
    let result = VisibilityChain::new(&scene, &grid, config, stream(seed, 0));
    let seconds = clock.elapsed().as_secs_f64();
    let (kind, msg) = match &result {
        Err(Error::BadInput(m)) => ("BadInput (exit code 2)", m.clone()),
        Err(e) => ("another error", e.to_string()),
        Ok(_) => ("no error: a visible start was found", String::new()),
    };
    // The message reports the chain's own try counter: "... in N uniform samples".
    let words: Vec<&str> = msg.split_whitespace().collect();
    let tries = words
        .windows(3)
        .find(|w| w[1] == "uniform" && w[2] == "samples")
        .and_then(|w| w[0].parse::<u64>().ok());
    // Independent evidence that V_c is 0 there: as many uniform photon paths.
    let mut u = Uniform::new(&scene, &grid, stream(seed, 1));
    u.run(bound);
    let bad_input = matches!(result, Err(Error::BadInput(_)));
    let one_line = !msg.is_empty() && !msg.contains('\n');
    table.row(
        "photons",
        format!("V_c = 0: adaptive photon chain on `closed`, start_tries = {bound}"),
        format!(
            "a one-line BadInput error after exactly {bound} uniform tries (bounded, not an endless loop); uniform tracing of {bound} paths finds none visible"
        ),
        format!(
            "{kind} after {} tries: \"{msg}\"; uniform tracing: {} of {} paths visible",
            tries.map_or("an unreported number of".into(), |t| t.to_string()),
            u.visible,
            u.paths
        ),
        bad_input && one_line && tries == Some(bound) && u.visible == 0,
        json!({"start_tries": bound, "tries": tries, "bad_input": bad_input, "one_line": one_line,
               "message": msg, "uniform_paths": u.paths, "uniform_visible": u.visible,
               "error_after_s": seconds, "per_try_s": seconds / bound as f64}),
    );
    table.wall_time(format!(
        "error after {} s ({} µs per try)",
        num(seconds),
        num(1e6 * seconds / bound as f64)
    ));
    Ok(())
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

/// The rows of the cases table.
#[derive(Default)]
struct Table {
    rows: Vec<Row>,
}

#[derive(Serialize)]
struct Row {
    group: String,
    case: String,
    expected: String,
    measured: String,
    /// What the row measured on the clock: shown with `measured`, kept out of
    /// it (and under a timing key) so `strip_timing` sets it aside.
    #[serde(skip_serializing_if = "Option::is_none")]
    wall_time: Option<String>,
    pass: bool,
    values: serde_json::Value,
}

impl Table {
    fn row(
        &mut self,
        group: &str,
        case: String,
        expected: String,
        measured: String,
        pass: bool,
        values: serde_json::Value,
    ) {
        self.rows.push(Row {
            group: group.into(),
            case,
            expected,
            measured,
            wall_time: None,
            pass,
            values,
        });
    }

    /// Clock readings of the last row (never part of its verdict).
    fn wall_time(&mut self, text: String) {
        if let Some(r) = self.rows.last_mut() {
            r.wall_time = Some(text);
        }
    }

    fn markdown_rows(&self) -> Vec<Vec<String>> {
        self.rows
            .iter()
            .map(|r| {
                vec![
                    r.group.clone(),
                    r.case.clone(),
                    r.expected.clone(),
                    match &r.wall_time {
                        Some(t) => format!("{}; {t}", r.measured),
                        None => r.measured.clone(),
                    },
                    if r.pass { "✅ pass" } else { "❌ fail" }.into(),
                ]
            })
            .collect()
    }
}
