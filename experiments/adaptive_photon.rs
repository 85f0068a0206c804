//! Slides 66–71: Hachisuka & Jensen 2011, "Robust adaptive photon tracing
//! using photon path visibility". A photon path is a function of a point u
//! of the unit hypercube; the Markov chain samples the binary visibility V(u)
//! ("does any photon of the path reach a measurement point?", slide 68),
//! exchanges states with a uniform chain that also estimates V_c = ∫V, and
//! adapts its mutation size θ so that the acceptance rate goes to 0.234
//! (slide 69).
//!
//! Measured here, on three scenes (`slit`: light only through a small hole;
//! `two-slits`: two separate visible islands; `open`: V_c near 1): the
//! relative RMSE of the radiance at the measurement points against a
//! uniform-photon-tracing reference, against run time, for uniform photon
//! tracing, fixed θ, adaptive θ, adaptive without replica exchange, and a
//! target acceptance of 0.5; traces of θ and of the acceptance rate; V_c
//! against brute force; images at equal time and error maps.

use serde::{Deserialize, Serialize};

use metro::engine::run_parallel;
use metro::error::{Error, Result, ensure};
use metro::experiment::{Ctx, Experiment, Validate};
use metro::photon::{
    self, ChainConfig, MeasurementGrid, Method, PhotonScene, Reference, RunOutcome, Study, Theta,
    VisibilityChain,
};
use metro::plot::{Line, LineChart};
use metro::render::geometry::Vec3;
use metro::report::{Report, num};
use metro::rng::stream;
use metro::stats::{ErrorCurve, checkpoints, mean_ci95, rank_quantile};

pub struct AdaptivePhoton;

/// Work of one scene.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Budget {
    /// Photon paths of each uniform-photon-tracing run (the baseline).
    pub uniform_paths: u64,
    /// Iterations of each chain run (one or two traced paths each; sized
    /// for about the run time of the baseline).
    pub chain_iterations: u64,
    /// Independent runs of each method (error curves are their mean).
    pub runs: usize,
    /// Photon paths of the reference (uniform photon tracing).
    pub reference_paths: u64,
}

impl Budget {
    fn validate(&self, key: &str) -> Result<()> {
        ensure(self.uniform_paths >= 1000, || {
            format!(
                "{key}.uniform_paths must be >= 1000, got {}",
                self.uniform_paths
            )
        })?;
        ensure(self.chain_iterations >= 1000, || {
            format!(
                "{key}.chain_iterations must be >= 1000, got {}",
                self.chain_iterations
            )
        })?;
        ensure((2..=1000).contains(&self.runs), || {
            format!("{key}.runs must be in 2..=1000, got {}", self.runs)
        })?;
        ensure(self.reference_paths >= self.uniform_paths, || {
            format!(
                "{key}.reference_paths must be >= {key}.uniform_paths = {}, got {}",
                self.uniform_paths, self.reference_paths
            )
        })
    }
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Params {
    /// Measurement points per image side (one per pixel).
    pub resolution: usize,
    /// Radius R of the photon gathering disc (scene units; the room is 1 wide).
    pub radius: f64,
    /// Side of the hole of `slit` (V_c scales with its area).
    pub slit_side: f64,
    /// Side of each hole of `two-slits`.
    pub two_slits_side: f64,
    /// Fixed mutation sizes θ compared on `slit` (the paper's baseline).
    pub fixed_thetas: Vec<f64>,
    /// Target acceptance of the adaptation (Hachisuka & Jensen: 0.234).
    pub target_acceptance: f64,
    /// The alternative target compared on `slit`.
    pub alt_target_acceptance: f64,
    /// Uniform samples a chain tries for a visible start before declaring V_c = 0.
    pub start_tries: u64,
    /// Decades of work the error curves span (first checkpoint = total / 10^decades).
    pub curve_decades: u32,
    /// Checkpoints per decade.
    pub checkpoints_per_decade: usize,
    /// Independent batches of the reference (its own noise is estimated from them).
    pub reference_batches: usize,
    /// Cache the references under the OS temp dir (keyed by scene and parameters).
    pub cache_reference: bool,
    /// Pixel repetition of the images.
    pub image_scale: usize,
    /// The speed-up target on `slit`.
    pub speedup_target: f64,
    pub slit: Budget,
    pub two_slits: Budget,
    pub open: Budget,
}

impl Validate for Params {
    fn validate(&self) -> Result<()> {
        ensure((4..=512).contains(&self.resolution), || {
            format!("resolution must be in 4..=512, got {}", self.resolution)
        })?;
        ensure(self.radius > 0.0 && self.radius <= 0.5, || {
            format!("radius must be in (0, 0.5], got {}", self.radius)
        })?;
        for (key, v) in [
            ("slit_side", self.slit_side),
            ("two_slits_side", self.two_slits_side),
        ] {
            ensure(v > 0.0 && v <= 0.5, || {
                format!("{key} must be in (0, 0.5], got {v}")
            })?;
        }
        for &t in &self.fixed_thetas {
            ensure(t > 0.0 && t <= 100.0, || {
                format!("fixed_thetas values must be in (0, 100], got {t}")
            })?;
        }
        for (key, v) in [
            ("target_acceptance", self.target_acceptance),
            ("alt_target_acceptance", self.alt_target_acceptance),
        ] {
            ensure(v > 0.0 && v < 1.0, || {
                format!("{key} must be in (0, 1), got {v}")
            })?;
        }
        ensure(self.start_tries >= 1, || "start_tries must be >= 1".into())?;
        ensure((1..=6).contains(&self.curve_decades), || {
            format!("curve_decades must be in 1..=6, got {}", self.curve_decades)
        })?;
        ensure((1..=20).contains(&self.checkpoints_per_decade), || {
            format!(
                "checkpoints_per_decade must be in 1..=20, got {}",
                self.checkpoints_per_decade
            )
        })?;
        ensure((2..=1024).contains(&self.reference_batches), || {
            format!(
                "reference_batches must be in 2..=1024, got {}",
                self.reference_batches
            )
        })?;
        ensure((1..=32).contains(&self.image_scale), || {
            format!("image_scale must be in 1..=32, got {}", self.image_scale)
        })?;
        ensure(self.speedup_target > 0.0, || {
            "speedup_target must be > 0".into()
        })?;
        self.slit.validate("slit")?;
        self.two_slits.validate("two_slits")?;
        self.open.validate("open")
    }
}

/// One method of a scene's comparison.
struct Spec {
    key: String,
    label: String,
    method: Method,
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

/// A method's runs, reduced.
struct Outcome {
    spec: Spec,
    runs: Vec<RunOutcome>,
    curve: ErrorCurve,
}

impl Outcome {
    fn final_errors(&self) -> Vec<f64> {
        self.runs
            .iter()
            .map(|r| r.curve.last().expect("checkpoints").error)
            .collect()
    }
    fn mean_of(&self, f: impl Fn(&RunOutcome) -> f64) -> f64 {
        self.runs.iter().map(f).sum::<f64>() / self.runs.len() as f64
    }
    fn chain_mean(&self, f: impl Fn(&photon::ChainPoint) -> f64) -> Vec<(f64, f64)> {
        let n = self.runs[0].chain.len();
        (0..n)
            .map(|i| {
                let x = self.runs[0].chain[i].iterations as f64;
                (x, self.mean_of(|r| f(&r.chain[i])))
            })
            .collect()
    }
    fn is_chain(&self) -> bool {
        matches!(self.spec.method, Method::Chain { .. })
    }
}

/// A scene prepared: measurement points, reference and the method results.
struct SceneRun {
    name: &'static str,
    grid: MeasurementGrid,
    reference: Reference,
    outcomes: Vec<Outcome>,
}

impl SceneRun {
    fn get(&self, key: &str) -> &Outcome {
        self.outcomes
            .iter()
            .find(|o| o.spec.key == key)
            .expect("method present")
    }
}

fn run_scene(
    p: &Params,
    ctx: &Ctx,
    scene: &PhotonScene,
    budget: &Budget,
    specs: Vec<Spec>,
) -> Result<SceneRun> {
    let grid = MeasurementGrid::new(scene, p.radius);
    let cache = photon::default_cache_dir();
    let reference = photon::reference(
        scene,
        &grid,
        budget.reference_paths,
        p.reference_batches,
        ctx.seed_for(&format!("{} reference", scene.name)),
        p.cache_reference.then_some(cache.as_path()),
    )?;
    let ref_values = reference.values();
    let first = |total: u64| (total / 10u64.pow(p.curve_decades)).max(1);
    let uniform_marks = checkpoints(
        first(budget.uniform_paths),
        budget.uniform_paths,
        p.checkpoints_per_decade,
    );
    let chain_marks = checkpoints(
        first(budget.chain_iterations),
        budget.chain_iterations,
        p.checkpoints_per_decade,
    );
    let study = Study {
        scene,
        grid: &grid,
        reference: &ref_values,
        uniform_checkpoints: &uniform_marks,
        chain_checkpoints: &chain_marks,
        start_tries: p.start_tries,
    };
    let runs = budget.runs;
    let seeds: Vec<u64> = specs
        .iter()
        .map(|s| ctx.seed_for(&format!("{} {}", scene.name, s.key)))
        .collect();
    // One job per (method, run); each job's generator comes from its method's
    // seed and its run index, so neither the thread count nor the other
    // methods change its numbers.
    let results = run_parallel(specs.len() * runs, 0, |k, _| {
        let (m, r) = (k / runs, k % runs);
        study.run(specs[m].method, r == 0, stream(seeds[m], r as u64))
    });
    let mut results = results.into_iter();
    let mut outcomes = Vec::new();
    for spec in specs {
        let mine: Vec<RunOutcome> = results.by_ref().take(runs).collect::<Result<_>>()?;
        let curves: Vec<_> = mine.iter().map(|r| r.curve.clone()).collect();
        outcomes.push(Outcome {
            curve: ErrorCurve::average(&curves),
            spec,
            runs: mine,
        });
    }
    Ok(SceneRun {
        name: match scene.name.as_str() {
            "slit" => "slit",
            "two-slits" => "two-slits",
            _ => "open",
        },
        grid,
        reference,
        outcomes,
    })
}

/// The first time the mean curve reaches `error` (None if never).
fn time_to(o: &Outcome, error: f64) -> Option<f64> {
    o.curve.time_to_reach(error)
}

/// The mean curve's error at run time `t` (log-log interpolation; clamped to
/// the ends).
fn error_at(o: &Outcome, t: f64) -> f64 {
    let p = &o.curve.points;
    let first = p.first().expect("checkpoints");
    if t <= first.seconds {
        return first.error;
    }
    for w in p.windows(2) {
        if t <= w[1].seconds {
            let (t0, t1) = (w[0].seconds.max(1e-12).ln(), w[1].seconds.max(1e-12).ln());
            let s = if t1 > t0 {
                (t.ln() - t0) / (t1 - t0)
            } else {
                1.0
            };
            return (w[0].error.ln() + s * (w[1].error.ln() - w[0].error.ln())).exp();
        }
    }
    o.curve.last().error
}

/// The latest time every method of the scene reached.
fn common_time(sc: &SceneRun) -> f64 {
    sc.outcomes
        .iter()
        .map(|o| o.curve.last().seconds)
        .fold(f64::INFINITY, f64::min)
}

impl Experiment for AdaptivePhoton {
    const NAME: &'static str = "adaptive-photon";
    const SLIDES: &'static str = "66–71";
    const SUMMARY: &'static str = "Hachisuka & Jensen 2011: photon paths in primary sample space, binary visibility target, replica exchange and adaptive mutation size vs uniform photon tracing on slit / two-slits / open scenes";
    type Params = Params;

    fn params(quick: bool) -> Params {
        Params {
            resolution: if quick { 24 } else { 48 },
            radius: 0.05,
            slit_side: 0.03,
            two_slits_side: 0.08,
            fixed_thetas: vec![0.01, 0.1, 1.0],
            target_acceptance: photon::TARGET_ACCEPTANCE,
            alt_target_acceptance: 0.5,
            start_tries: 2_000_000,
            curve_decades: 3,
            checkpoints_per_decade: 6,
            reference_batches: 16,
            cache_reference: true,
            image_scale: if quick { 8 } else { 4 },
            speedup_target: 10.0,
            slit: Budget {
                uniform_paths: if quick { 1_000_000 } else { 10_000_000 },
                chain_iterations: if quick { 200_000 } else { 2_000_000 },
                runs: if quick { 2 } else { 4 },
                reference_paths: if quick { 20_000_000 } else { 400_000_000 },
            },
            two_slits: Budget {
                uniform_paths: if quick { 200_000 } else { 2_000_000 },
                chain_iterations: if quick { 60_000 } else { 600_000 },
                runs: if quick { 2 } else { 4 },
                reference_paths: if quick { 3_000_000 } else { 60_000_000 },
            },
            open: Budget {
                uniform_paths: if quick { 100_000 } else { 1_000_000 },
                chain_iterations: if quick { 50_000 } else { 500_000 },
                runs: if quick { 2 } else { 4 },
                reference_paths: if quick { 1_000_000 } else { 20_000_000 },
            },
        }
    }

    fn run(p: &Params, ctx: &Ctx, report: &mut Report) -> Result<()> {
        let res = p.resolution;
        let bar = ctx.progress(4, Self::NAME);
        let uniform = || Spec {
            key: "uniform".into(),
            label: "uniform photon tracing".into(),
            method: Method::Uniform,
        };
        let adaptive_spec = |key: &str, target: f64, re: bool| Spec {
            key: key.into(),
            label: format!(
                "adaptive θ (target {target}){}",
                if re { "" } else { ", no replica exchange" }
            ),
            method: chain(adaptive(target), re),
        };

        // --- V_c = 0: the `slit` scene with the hole shut must fail cleanly.
        let closed = PhotonScene::closed(res, res);
        let closed_grid = MeasurementGrid::new(&closed, p.radius);
        let closed_tries = p.start_tries.min(200_000);
        let t0 = std::time::Instant::now();
        let closed_result = VisibilityChain::new(
            &closed,
            &closed_grid,
            ChainConfig {
                theta: adaptive(p.target_acceptance),
                replica_exchange: true,
                start_tries: closed_tries,
            },
            stream(ctx.seed_for("closed"), 0),
        );
        let closed_seconds = t0.elapsed().as_secs_f64();
        bar.inc(1);

        // --- slit: every method.
        let mut specs = vec![uniform()];
        for &t in &p.fixed_thetas {
            specs.push(Spec {
                key: format!("fixed θ={t}"),
                label: format!("fixed θ = {t}"),
                method: chain(Theta::Fixed(t), true),
            });
        }
        specs.push(adaptive_spec("adaptive", p.target_acceptance, true));
        specs.push(adaptive_spec(
            "adaptive target alt",
            p.alt_target_acceptance,
            true,
        ));
        let slit = run_scene(
            p,
            ctx,
            &PhotonScene::slit(res, res, p.slit_side),
            &p.slit,
            specs,
        )?;
        bar.inc(1);

        // --- two-slits: does replica exchange matter?
        let two = run_scene(
            p,
            ctx,
            &PhotonScene::two_slits(res, res, p.two_slits_side),
            &p.two_slits,
            vec![
                uniform(),
                adaptive_spec("adaptive", p.target_acceptance, true),
                adaptive_spec("adaptive no RE", p.target_acceptance, false),
            ],
        )?;
        bar.inc(1);

        // --- open: V_c near 1, MCMC must agree with uniform tracing.
        let open = run_scene(
            p,
            ctx,
            &PhotonScene::open(res, res),
            &p.open,
            vec![
                uniform(),
                adaptive_spec("adaptive", p.target_acceptance, true),
            ],
        )?;
        bar.inc(1);
        bar.finish_and_clear();

        report.text(&format!(
            "A photon path is a deterministic function of u ∈ [0,1)^D (light choice, emission position and \
             direction, then per diffuse bounce a Russian-roulette number and two direction numbers; at most {b} \
             bounces, coordinates created lazily). Measurement points: the first camera hit of each of the \
             {res}×{res} pixels, in a spatial hash grid; a photon within R = {r} (room width 1) on the same surface \
             contributes flux·ρ/π/(πR²). V(u) = 1 if any photon of the path reaches any measurement point. Each \
             chain iteration draws a uniform u_I; if V(u_I) = 1 the chain jumps to it (replica exchange), otherwise \
             every coordinate of the current u moves by ±ξ^(1/θ+1) (wrapped into [0,1)) and the move is accepted \
             iff the new path is visible; the current path's photons are recorded each iteration and the sum is \
             scaled by V_c/N, V_c = visible/all uniform samples. Adaptive θ: θ ← θ + (A − target)/i from θ = 1. \
             Errors are the relative RMSE of the luminance at the measurement points (RMSE / mean radiance) \
             against a reference of uniform photon tracing with many more paths, averaged over independent runs; \
             run time is wall-clock time of one run (single thread, runs two at a time on the 2-core machine, \
             the chain's search for a visible start included).",
            b = photon::MAX_BOUNCES,
            r = p.radius
        ));

        let mut vc_rows = Vec::new();
        for sc in [&slit, &two, &open] {
            scene_section(p, report, sc)?;
            let a = sc.get("adaptive");
            let vcs: Vec<f64> = a.runs.iter().map(|r| r.vc).collect();
            let (m, ci) = mean_ci95(&vcs);
            vc_rows.push((sc.name, m, ci, sc.reference.vc(), sc.reference.vc_ci95()));
        }

        // --- θ and acceptance traces on slit.
        report.heading("Adaptation on `slit`: θ and acceptance over iterations");
        let mut theta_chart = LineChart::new(
            "slit: mutation size θ over the chain (mean of runs)",
            "chain iterations",
            "θ (mean |Δ| ≈ θ/(1+2θ))",
        )
        .log_log();
        let mut acc_chart = LineChart::new(
            "slit: acceptance rate of the mutations (mean of runs)",
            "chain iterations",
            "acceptance rate",
        )
        .log_x()
        .hline(p.target_acceptance, format!("{}", p.target_acceptance))
        .hline(
            p.alt_target_acceptance,
            format!("{}", p.alt_target_acceptance),
        );
        for o in slit.outcomes.iter().filter(|o| o.is_chain()) {
            let theta = o.chain_mean(|c| c.theta);
            let acc = o.chain_mean(|c| c.acceptance);
            let recent = o.chain_mean(|c| c.recent_acceptance);
            theta_chart = theta_chart.line(Line::new(o.spec.label.clone(), theta.clone()));
            acc_chart = acc_chart.line(Line::new(
                format!("{} (cumulative)", o.spec.label),
                acc.clone(),
            ));
            if matches!(
                o.spec.method,
                Method::Chain {
                    theta: Theta::Adaptive { .. },
                    ..
                }
            ) {
                acc_chart = acc_chart.line(
                    Line::new(format!("{} (since last checkpoint)", o.spec.label), recent).dashed(),
                );
            }
            report.series(&format!("theta:slit:{}", o.spec.key), &theta);
            report.series(&format!("acceptance:slit:{}", o.spec.key), &acc);
        }
        let f_theta = theta_chart.save(report.dir(), "slit_theta")?;
        let f_acc = acc_chart.save(report.dir(), "slit_acceptance")?;
        report.figures_side_by_side(&[
            (f_theta, "θ over iterations".into()),
            (f_acc, "acceptance over iterations".into()),
        ]);

        // --- V_c.
        report.heading("V_c: the chain's estimate vs brute force");
        let rows: Vec<Vec<String>> = vc_rows
            .iter()
            .map(|&(name, m, ci, bf, bf_ci)| {
                vec![
                    format!("`{name}`"),
                    format!("{} ± {}", num(m), num(ci)),
                    format!("{} ± {}", num(bf), num(bf_ci)),
                ]
            })
            .collect();
        report.table(
            &[
                "scene",
                "V_c from the adaptive chains' uniform samples (mean ± 95% CI over runs)",
                "V_c brute force (reference paths, ± 95% CI)",
            ],
            &rows,
        );
        report.result(
            "vc",
            vc_rows
                .iter()
                .map(|&(name, m, ci, bf, bf_ci)| {
                    (
                        name.to_string(),
                        serde_json::json!({"chain": m, "chain_ci95": ci, "brute_force": bf, "brute_force_ci95": bf_ci}),
                    )
                })
                .collect::<std::collections::BTreeMap<_, _>>(),
        );

        // --- Verdicts.
        claims(p, report, &slit, &two, &open, &vc_rows)?;
        match closed_result {
            // Timed: the evidence quotes the seconds it took.
            Err(Error::BadInput(msg)) => report.timed_claim(
                "V_c = 0 is a clear error in bounded time, not an endless loop",
                true,
                format!(
                    "`closed` scene: {closed_tries} uniform tries in {} s → \"{msg}\"",
                    num(closed_seconds)
                ),
            ),
            Err(e) => return Err(e),
            Ok(_) => report.timed_claim(
                "V_c = 0 is a clear error in bounded time, not an endless loop",
                false,
                "the closed scene produced a visible path",
            ),
        }
        Ok(())
    }
}

/// Error curves, images and the numbers table of one scene.
fn scene_section(p: &Params, report: &mut Report, sc: &SceneRun) -> Result<()> {
    let name = sc.name;
    let ref_values = sc.reference.values();
    let floor = sc.reference.noise_relative_rmse();
    report.heading(&format!("Scene `{name}`"));
    report.text(&format!(
        "{} measurement points. Reference: {} uniform photon paths in {} batches ({} s when computed), \
         brute-force V_c = {} ± {}; its own relative RMSE, estimated from the batches, is {} \
         (the floor under the curves).",
        sc.grid.points.len(),
        sc.reference.paths,
        p.reference_batches,
        num(sc.reference.seconds),
        num(sc.reference.vc()),
        num(sc.reference.vc_ci95()),
        num(floor)
    ));
    let uni = sc.get("uniform");
    let e_u = uni.curve.last().error;
    let t_u = uni.curve.last().seconds;
    let mut chart = LineChart::new(
        format!(
            "{name}: relative RMSE vs run time (mean of {} runs)",
            uni.runs.len()
        ),
        "run time of one run (s)",
        "relative RMSE of radiance at measurement points",
    )
    .log_log()
    .hline(floor, "reference noise")
    .hline(e_u, "uniform's final error");
    for o in &sc.outcomes {
        let mut line = Line::new(o.spec.label.clone(), o.curve.vs_time());
        if o.spec.key == "uniform" {
            line = line.markers();
        }
        chart = chart.line(line);
        report.series(
            &format!("error_vs_time:{name}:{}", o.spec.key),
            &o.curve.vs_time(),
        );
    }
    let f_curve = chart.save(report.dir(), &format!("{name}_rmse_vs_time"))?;
    report.figure(&f_curve, &format!("{name}: relative RMSE vs time"));

    // Images at (about) the uniform run's final time: each method's
    // checkpoint of run 0 nearest to it in log time.
    let exposure = {
        let y: Vec<f64> = ref_values.iter().map(|&v| photon::lum(v)).collect();
        let q = rank_quantile(&y, 0.98);
        if q > 0.0 { 0.8 / q } else { 1.0 }
    };
    let t_eq = uni.runs[0].curve.last().expect("checkpoints").seconds;
    let mut images = vec![(
        photon::save_image(
            &photon::to_film(&sc.grid, &ref_values),
            report.dir(),
            &format!("{name}_reference"),
            exposure,
            p.image_scale,
        )?,
        "reference".to_string(),
    )];
    let mut errors = Vec::new();
    let mut picked: Vec<(usize, Vec<Vec3>)> = Vec::new();
    for o in &sc.outcomes {
        let run0 = &o.runs[0];
        let i = (0..run0.curve.len())
            .min_by(|&a, &b| {
                let d = |i: usize| (run0.curve[i].seconds.max(1e-9) / t_eq).ln().abs();
                d(a).total_cmp(&d(b))
            })
            .expect("checkpoints");
        picked.push((i, run0.estimates[i].clone()));
    }
    let err_max = {
        let e: Vec<f64> = picked[0]
            .1
            .iter()
            .zip(&ref_values)
            .map(|(&a, &b)| (photon::lum(a) - photon::lum(b)).abs())
            .collect();
        rank_quantile(&e, 0.98).max(1e-30)
    };
    for (o, (i, est)) in sc.outcomes.iter().zip(&picked) {
        let pt = o.runs[0].curve[*i];
        let stem = format!(
            "{name}_{}",
            o.spec
                .key
                .replace(['=', ' ', '.'], "_")
                .replace('θ', "theta")
        );
        let caption = format!(
            "{} — {} s, rRMSE {}",
            o.spec.label,
            num(pt.seconds),
            num(pt.error)
        );
        images.push((
            photon::save_image(
                &photon::to_film(&sc.grid, est),
                report.dir(),
                &stem,
                exposure,
                p.image_scale,
            )?,
            caption.clone(),
        ));
        errors.push((
            photon::save_error_image(
                &photon::error_film(&sc.grid, est, &ref_values),
                report.dir(),
                &format!("{stem}_error"),
                err_max,
                p.image_scale,
            )?,
            format!("|error| — {}", o.spec.label),
        ));
    }
    report.text(&format!(
        "Radiance at the measurement points at about equal time (run 0 of each method, at its checkpoint \
         nearest to the uniform run's {} s; same exposure), then the absolute luminance error against the \
         reference (false colour, black = 0, pale yellow ≥ {} = the 98th percentile of uniform tracing's \
         error). Lights are shown white; pixels without a measurement point are black.",
        num(t_eq),
        num(err_max)
    ));
    for row in images.chunks(4) {
        report.figures_side_by_side(row);
    }
    for row in errors.chunks(4) {
        report.figures_side_by_side(row);
    }

    let mut rows = Vec::new();
    for o in &sc.outcomes {
        let (m, ci) = mean_ci95(&o.final_errors());
        let last = o.curve.last();
        let reach = time_to(o, e_u);
        let acc = if o.is_chain() {
            num(o.mean_of(|r| r.chain.last().map_or(f64::NAN, |c| c.acceptance)))
        } else {
            "–".into()
        };
        let theta = if o.is_chain() {
            num(o.mean_of(|r| r.chain.last().map_or(f64::NAN, |c| c.theta)))
        } else {
            "–".into()
        };
        rows.push(vec![
            o.spec.label.clone(),
            format!("{} ± {}", num(m), num(ci)),
            num(last.seconds),
            reach.map_or("never".into(), num),
            reach.map_or("–".into(), |t| format!("{}×", num(t_u / t))),
            acc.clone(),
            theta.clone(),
            num(o.mean_of(|r| r.vc)),
            num(o.mean_of(|r| r.fraction_contributing())),
            num(o.mean_of(|r| r.paths_per_recorded_photon())),
            num(o.mean_of(|r| r.effective_paths / r.curve.last().expect("checkpoints").seconds)),
        ]);
        report.result(
            &format!("{name}:{}", o.spec.key),
            serde_json::json!({
                "final_relative_rmse": m,
                "final_relative_rmse_ci95": ci,
                "seconds": last.seconds,
                "seconds_to_uniform_final_error": reach,
                "speedup_vs_uniform": reach.map(|t| t_u / t),
                "acceptance": o.is_chain().then(|| o.mean_of(|r| r.chain.last().map_or(f64::NAN, |c| c.acceptance))),
                "theta": o.is_chain().then(|| o.mean_of(|r| r.chain.last().map_or(f64::NAN, |c| c.theta))),
                "vc": o.mean_of(|r| r.vc),
                "fraction_contributing": o.mean_of(|r| r.fraction_contributing()),
                "paths_per_recorded_photon": o.mean_of(|r| r.paths_per_recorded_photon()),
                "effective_visible_paths": o.mean_of(|r| r.effective_paths),
                "effective_visible_paths_per_s": o.mean_of(|r| r.effective_paths / r.curve.last().expect("checkpoints").seconds),
                "light_switches": o.runs.iter().map(|r| r.light_switches).collect::<Vec<_>>(),
                "share_light0": o.mean_of(|r| r.share_light0),
                "mean_radiance": o.mean_of(|r| r.final_mean),
            }),
        );
    }
    report.table(
        &[
            "method",
            "final rRMSE (mean ± 95% CI)",
            "run time (s)",
            &format!("time to uniform's final rRMSE {} (s)", num(e_u)),
            "speed-up",
            "acceptance",
            "final θ",
            "V_c estimate",
            "traced paths that contribute",
            "path traces per recorded photon",
            "landing-point ESS per s",
        ],
        &rows,
    );
    report.text(
        "\"Landing-point ESS per s\": for uniform tracing its visible paths; for a chain its \
         iterations divided by the integrated autocorrelation time τ of where its current path's light lands \
         (the luminance-weighted pixel column and row of its contributions, the larger τ of the two; Geyer's \
         estimator) — the chain's effective sample size.",
    );
    Ok(())
}

fn claims(
    p: &Params,
    report: &mut Report,
    slit: &SceneRun,
    two: &SceneRun,
    open: &SceneRun,
    vc_rows: &[(&str, f64, f64, f64, f64)],
) -> Result<()> {
    // Speed-up on slit, and what limits it.
    let uni = slit.get("uniform");
    let ada = slit.get("adaptive");
    let (e_u, t_u) = (uni.curve.last().error, uni.curve.last().seconds);
    let reach = time_to(ada, e_u);
    let factor = reach.map(|t| t_u / t);
    let per_iter = ada.curve.last().seconds / ada.curve.last().steps as f64;
    let per_path = t_u / uni.curve.last().steps as f64;
    let vcs: Vec<f64> = ada.runs.iter().map(|r| r.vc).collect();
    let vc_spread = metro::stats::variance(&vcs).sqrt() / metro::stats::mean(&vcs);
    let tau =
        ada.mean_of(|r| r.curve.last().expect("checkpoints").steps as f64 / r.effective_paths);
    let rate = |o: &Outcome| {
        o.mean_of(|r| r.effective_paths / r.curve.last().expect("checkpoints").seconds)
    };
    report.timed_claim(
        format!(
            "On `slit` adaptive MCMC reaches uniform photon tracing's final RMSE at least {}× sooner",
            p.speedup_target
        ),
        factor.is_some_and(|f| f >= p.speedup_target),
        match (reach, factor) {
            (Some(t), Some(f)) => format!(
                "rRMSE {} reached after {} s vs {} s: {}× sooner (V_c = {})",
                num(e_u),
                num(t),
                num(t_u),
                num(f),
                num(slit.reference.vc())
            ),
            _ => format!(
                "the adaptive chain never reached uniform's final rRMSE {} in its {} s; at {} s its rRMSE is {} vs uniform's {} (V_c = {})",
                num(e_u),
                num(ada.curve.last().seconds),
                num(common_time(slit)),
                num(error_at(ada, common_time(slit))),
                num(error_at(uni, common_time(slit))),
                num(slit.reference.vc())
            ),
        },
    );
    report.heading("What limits the speed-up on `slit`");
    let t_c = common_time(slit);
    let mse_ratio = (error_at(uni, t_c) / error_at(ada, t_c)).powi(2);
    let iter_rate = 1.0 / per_iter;
    // The chain's error at equal time, converted into "independent visible
    // paths per second" at uniform tracing's exchange rate, and the τ that
    // would give it.
    let equivalent = rate(uni) * mse_ratio;
    let tau_eff = iter_rate / equivalent;
    report.text(&format!(
        "Uniform tracing's visible paths are independent: {u_rate} per second. The chain records a visible \
         path every iteration ({iter_rate} per second), but successive ones are correlated. At equal time \
         ({t_c} s) its MSE is {mse_ratio}× smaller than uniform's, i.e. it is worth {equiv} independent visible \
         paths per second: an effective autocorrelation time of τ ≈ {tau_eff} iterations (where the light of \
         the current path lands in the image decorrelates faster, τ ≈ {tau} — presumably the bright direct patch, which \
         dominates the error, moves slowest). The factors: (1) 1/V_c = {inv_vc}, the waste uniform tracing pays; \
         (2) cost: a chain iteration takes {per_iter} s against {per_path} s per uniform path ({cost}×): it \
         traces a uniform path and, unless that one is visible, a mutated one, and visible paths bounce on in the \
         camera room while most uniform paths die on the chamber's black walls; (3) τ: the mutation moves every \
         coordinate independently by ±ξ^(1/θ+1) with one θ for all, and θ must stay small (final θ {theta}, \
         acceptance {acc}) to keep the emission coordinates inside the small visible window, so the coordinates \
         after the hole, which could move freely, move little too; replica exchange re-starts the chain once per \
         1/V_c iterations. (1)/((2)·τ) = {pred}. V_c, which scales the whole image, has a relative spread of \
         {vc_spread} across the adaptive runs against a final rRMSE of {e_a}: not the limit here. The gain grows \
         as 1/V_c at a given τ; with the paper's per-coordinate mutation the cost factor and τ leave it short of \
         10× at this V_c.",
        u_rate = num(rate(uni)),
        iter_rate = num(iter_rate),
        t_c = num(t_c),
        mse_ratio = num(mse_ratio),
        equiv = num(equivalent),
        tau_eff = num(tau_eff),
        tau = num(tau),
        inv_vc = num(1.0 / slit.reference.vc()),
        per_iter = num(per_iter),
        per_path = num(per_path),
        cost = num(per_iter / per_path),
        theta = num(ada.mean_of(|r| r.chain.last().map_or(f64::NAN, |c| c.theta))),
        acc = num(ada.mean_of(|r| r.chain.last().map_or(f64::NAN, |c| c.acceptance))),
        pred = num(1.0 / slit.reference.vc() / (per_iter / per_path) / tau_eff),
        vc_spread = num(vc_spread),
        e_a = num(ada.curve.last().error),
    ));
    report.result(
        "slit_speedup",
        serde_json::json!({
            "factor": factor,
            "tau_effective_iterations": tau_eff,
            "tau_landing_point_iterations": tau,
            "mse_ratio_at_equal_time": mse_ratio,
            "cost_per_iteration_over_uniform_path": per_iter / per_path,
        }),
    );

    // The adaptation hits its targets.
    for (key, target) in [
        ("adaptive", p.target_acceptance),
        ("adaptive target alt", p.alt_target_acceptance),
    ] {
        let o = slit.get(key);
        let a = o.mean_of(|r| r.chain.last().map_or(f64::NAN, |c| c.acceptance));
        let recent = o.mean_of(|r| r.chain.last().map_or(f64::NAN, |c| c.recent_acceptance));
        report.claim(
            format!("On `slit` the adaptation drives the acceptance rate to its target {target}"),
            (a - target).abs() <= 0.03 && (recent - target).abs() <= 0.05,
            format!(
                "cumulative acceptance {} and over the last checkpoint interval {} (final θ {}, mean of runs)",
                num(a),
                num(recent),
                num(o.mean_of(|r| r.chain.last().map_or(f64::NAN, |c| c.theta)))
            ),
        );
    }

    // Adaptive vs fixed θ at equal time: no tuning needed.
    let t_c = common_time(slit);
    let e_ada = error_at(ada, t_c);
    let fixed: Vec<(&Outcome, f64)> = slit
        .outcomes
        .iter()
        .filter(|o| {
            matches!(
                o.spec.method,
                Method::Chain {
                    theta: Theta::Fixed(_),
                    ..
                }
            )
        })
        .map(|o| (o, error_at(o, t_c)))
        .collect();
    let best = fixed.iter().min_by(|a, b| a.1.total_cmp(&b.1));
    let worst = fixed.iter().max_by(|a, b| a.1.total_cmp(&b.1));
    if let (Some((bo, be)), Some((wo, we))) = (best, worst) {
        report.timed_claim(
            "The adaptive θ needs no tuning: at equal time its error is within 1.25× of the best fixed θ's",
            e_ada <= 1.25 * be,
            format!(
                "rRMSE at {} s: adaptive {}; best fixed ({}) {}; worst fixed ({}) {}",
                num(t_c),
                num(e_ada),
                bo.spec.label,
                num(*be),
                wo.spec.label,
                num(*we)
            ),
        );
        report.timed_claim(
            "…while the choice of a fixed θ matters: the worst fixed θ has ≥ 1.25× the best one's error at equal time",
            *we >= 1.25 * be,
            format!("{} vs {}", num(*we), num(*be)),
        );
    }
    let alt = slit.get("adaptive target alt");
    let e_alt = error_at(alt, t_c);
    report.timed_claim(
        format!(
            "Target acceptance {} does at least as well as {} on `slit` (error at equal time)",
            p.target_acceptance, p.alt_target_acceptance
        ),
        e_ada <= e_alt,
        format!(
            "rRMSE at {} s: {} with target {} vs {} with {}",
            num(t_c),
            num(e_ada),
            p.target_acceptance,
            num(e_alt),
            p.alt_target_acceptance
        ),
    );

    // The chain's traced paths contribute far more often.
    report.claim(
        "On `slit` most of uniform tracing's paths are wasted, the chain's are not: its fraction of contributing traced paths is ≥ 10× higher",
        ada.mean_of(|r| r.fraction_contributing()) >= 10.0 * uni.mean_of(|r| r.fraction_contributing()),
        format!(
            "{} vs {}",
            num(ada.mean_of(|r| r.fraction_contributing())),
            num(uni.mean_of(|r| r.fraction_contributing()))
        ),
    );

    // V_c against brute force.
    for &(name, m, ci, bf, bf_ci) in vc_rows {
        report.claim(
            format!("On `{name}` the chain's V_c estimate agrees with brute force"),
            (m - bf).abs() <= (ci * ci + bf_ci * bf_ci).sqrt().max(1e-300),
            format!("{} ± {} vs {} ± {}", num(m), num(ci), num(bf), num(bf_ci)),
        );
    }

    // open: agreement.
    let ou = open.get("uniform");
    let oa = open.get("adaptive");
    let (mu, ciu) = mean_ci95(&ou.runs.iter().map(|r| r.final_mean).collect::<Vec<_>>());
    let (ma, cia) = mean_ci95(&oa.runs.iter().map(|r| r.final_mean).collect::<Vec<_>>());
    let mref = photon::mean_luminance(&open.reference.values());
    report.claim(
        "On `open` (V_c near 1) the MCMC estimate and uniform photon tracing agree within their CIs",
        (ma - mu).abs() <= (ciu * ciu + cia * cia).sqrt(),
        format!(
            "mean radiance over the measurement points: MCMC {} ± {}, uniform {} ± {} (reference {}); V_c = {}",
            num(ma),
            num(cia),
            num(mu),
            num(ciu),
            num(mref),
            num(open.reference.vc())
        ),
    );

    // two-slits: replica exchange.
    let share_ref = two.reference.share_light0();
    let dev = |o: &Outcome| o.mean_of(|r| (r.share_light0 - share_ref).abs());
    let re = two.get("adaptive");
    let nore = two.get("adaptive no RE");
    let (e_re, e_nore) = (re.curve.last().error, nore.curve.last().error);
    report.claim(
        "Without replica exchange the `two-slits` estimate is biased: each chain stays with the light it started from",
        dev(nore) >= 0.2 && dev(re) <= 0.1,
        format!(
            "share of iterations on the light behind the green wall: reference {}, with RE mean |deviation| {}, without {} \
             (per run: {}; light switches per run: {}); final rRMSE {} with RE vs {} without",
            num(share_ref),
            num(dev(re)),
            num(dev(nore)),
            nore.runs
                .iter()
                .map(|r| num(r.share_light0))
                .collect::<Vec<_>>()
                .join(", "),
            nore.runs
                .iter()
                .map(|r| r.light_switches.to_string())
                .collect::<Vec<_>>()
                .join(", "),
            num(e_re),
            num(e_nore)
        ),
    );
    Ok(())
}
