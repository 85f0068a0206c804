//! Slides 38–43: Metropolis sampling of the image contribution function
//! `I_j = ∫ h_j(u,v) L(u,v,t) du dv dt` of a scene with motion blur, against
//! distribution ray tracing with stratified samples.
//!
//! The scene (`Scene::default_motion_blur`) is mostly dark: three small,
//! very bright emissive balls fly across the frame during the shutter and
//! leave long streaks (where samples ∝ luminance should pay off), above a dim
//! floor lit by a point light (where they should not: Metropolis puts few
//! samples there). Metropolis samples `x = (u, v, t) ∝ Y(L(x))` with slide
//! 41's two symmetric mutations — a completely new `(u, v, t)`, and a
//! perturbation of `u, v` by up to ±8 pixels and `t` by up to ±0.01 — and
//! splats expected values (slide 15); `b = ∫ Y dΩ` comes from stratified
//! standard Monte Carlo, whose samples are also slide 37's start-up
//! candidates (`metro::image_mlt`). Both methods are measured against a long
//! stratified reference at the same checkpoints: RMSE and relative MSE of the
//! luminance, for the whole image and for its bright (streak) and dim
//! (floor) regions, against camera samples and against wall-clock run time.
//! Slide 43's parameter studies and a sweep between them follow.

use serde::{Deserialize, Serialize};

use metro::error::{Result, ensure};
use metro::experiment::{Ctx, Experiment, Validate};
use metro::image_mlt::{Local, Method, Metrics, Strategy, time_step_for};
use metro::image_setup::ImageSetup;
use metro::plot::{Line, LineChart};
use metro::report::{Report, num};

pub struct MotionBlur;

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Params {
    /// The `[setup]` table shared by both image experiments: film, filter,
    /// budgets, start-up, p_new, region threshold, exposure, checkpoints.
    pub setup: ImageSetup,
    /// Slide 41's perturbation: u and v by up to ± du pixels…
    pub du: f64,
    /// …and t by up to ± dt.
    pub dt: f64,
    /// Slide 43 left: too large (± big_du pixels, ± big_dt).
    pub big_du: f64,
    pub big_dt: f64,
    /// Slide 43 right: too small (± small_du pixels, ± small_dt).
    pub small_du: f64,
    pub small_dt: f64,
    /// Pixel steps of the sweep; each with time step `time_step_for(du)`,
    /// the geometric path through slide 43's two settings.
    pub sweep_du: Vec<f64>,
    /// Second, brighter exposure than `setup.exposure` that shows the dim
    /// floor's noise.
    pub dim_exposure: f64,
}

impl Validate for Params {
    fn validate(&self) -> Result<()> {
        self.setup.validate()?;
        for (k, v) in [
            ("du", self.du),
            ("dt", self.dt),
            ("big_du", self.big_du),
            ("big_dt", self.big_dt),
            ("small_du", self.small_du),
            ("small_dt", self.small_dt),
            ("dim_exposure", self.dim_exposure),
        ] {
            ensure(v > 0.0 && v.is_finite(), || {
                format!("{k} must be > 0 and finite, got {v}")
            })?;
        }
        ensure(!self.sweep_du.is_empty(), || {
            "sweep_du must list at least one pixel step".into()
        })?;
        for &d in &self.sweep_du {
            ensure(d > 0.0 && d.is_finite(), || {
                format!("sweep_du values must be > 0 and finite, got {d}")
            })?;
        }
        Ok(())
    }
}

/// The metrics plotted and tabulated, with their labels.
pub const RMSE: fn(&Metrics) -> f64 = |m| m.rmse;
pub const REL_MSE: fn(&Metrics) -> f64 = |m| m.rel_mse;
pub const BRIGHT: fn(&Metrics) -> f64 = |m| m.rmse_bright;
pub const DIM: fn(&Metrics) -> f64 = |m| m.rmse_dim;

/// Stratified spp 1, 2, 4, … up to 2·spp, always including spp.
pub fn stratified_spps(spp: usize) -> Vec<usize> {
    let mut v: Vec<usize> = (0..)
        .map(|k| 1usize << k)
        .take_while(|&s| s <= 2 * spp)
        .collect();
    v.push(spp);
    v.push(2 * spp);
    v.sort_unstable();
    v.dedup();
    v
}

/// One table row: errors at equal samples, and the run time they took.
pub fn row(m: &Method, equal: u64) -> Vec<String> {
    let (p, e) = m.at_samples(equal);
    let acc = |k: usize| {
        let r = m.rate_of(k);
        if r.is_nan() { "—".into() } else { num(r) }
    };
    vec![
        m.name.clone(),
        num(p.steps as f64),
        num(p.seconds),
        num(e.rmse),
        num(e.rel_mse),
        num(e.rmse_bright),
        num(e.rmse_dim),
        acc(0),
        acc(1),
    ]
}

pub const ROW_HEADERS: [&str; 9] = [
    "method",
    "camera samples",
    "run time (s)",
    "RMSE",
    "relative MSE",
    "RMSE bright",
    "RMSE dim",
    "acceptance: new",
    "acceptance: local",
];

/// The results.json entry of a method.
pub fn result_json(m: &Method, equal: u64) -> serde_json::Value {
    let (p, e) = m.at_samples(equal);
    serde_json::json!({
        "samples": p.steps,
        "seconds": p.seconds,
        "at_equal_samples": e,
        "acceptance_by_kind": m.kinds.iter().enumerate().map(|(k, n)| (n.clone(), m.rate_of(k))).collect::<std::collections::BTreeMap<_, _>>(),
        "acceptance": m.acceptance.map(|a| a.rate()),
        "b_hat": m.b,
    })
}

/// Store a method's curves as series.
pub fn series(report: &mut Report, key: &str, m: &Method) {
    report.series(&format!("rmse_vs_time:{key}"), &m.vs_time(RMSE));
    report.series(&format!("rel_mse_vs_time:{key}"), &m.vs_time(REL_MSE));
    report.series(&format!("rmse_bright_vs_time:{key}"), &m.vs_time(BRIGHT));
    report.series(&format!("rmse_dim_vs_time:{key}"), &m.vs_time(DIM));
    report.series(&format!("rmse_vs_samples:{key}"), &m.vs_samples(RMSE));
}

impl Experiment for MotionBlur {
    const NAME: &'static str = "motion-blur";
    const SLIDES: &'static str = "38–43";
    const SUMMARY: &'static str = "Metropolis over (u,v,t) with new-sample + ±8 px/±0.01 t perturbations vs stratified distribution ray tracing on a motion-blur scene: error vs samples and time, by region; slide 43's step-size studies and a sweep";
    type Params = Params;

    fn params(quick: bool) -> Params {
        Params {
            setup: ImageSetup::defaults(quick),
            du: 8.0,
            dt: 0.01,
            big_du: 80.0,
            big_dt: 0.5,
            small_du: 0.5,
            small_dt: 0.001,
            sweep_du: vec![0.5, 1.0, 2.0, 4.0, 8.0, 16.0, 32.0, 80.0],
            dim_exposure: 12.0,
        }
    }

    fn run(p: &Params, ctx: &Ctx, report: &mut Report) -> Result<()> {
        let (study, ref_seconds) = p.setup.study(ctx)?;
        let scene = &study.scene;
        let px = p.setup.pixels();
        let bar = ctx.progress(4 + p.sweep_du.len() as u64, Self::NAME);

        // --- Slide 42: stratified vs Metropolis (slide 41's mutations).
        let strat = study.stratified(&stratified_spps(p.setup.spp), ctx.seed_for("stratified"));
        bar.inc(1);
        let fixed = |du: f64, dt: f64| Strategy::new(scene, p.setup.p_new, Local::Fixed { du, dt });
        let mlt_name = format!("Metropolis ±{} px ±{} t", p.du, p.dt);
        let mlt = study.metropolis(&mlt_name, &fixed(p.du, p.dt), ctx.seed_for("metropolis"))?;
        bar.inc(1);
        // --- Slide 43's parameter studies.
        let big = study.metropolis(
            &format!("Metropolis ±{} px ±{} t", p.big_du, p.big_dt),
            &fixed(p.big_du, p.big_dt),
            ctx.seed_for("big"),
        )?;
        bar.inc(1);
        let small = study.metropolis(
            &format!("Metropolis ±{} px ±{} t", p.small_du, p.small_dt),
            &fixed(p.small_du, p.small_dt),
            ctx.seed_for("small"),
        )?;
        bar.inc(1);
        let mut sweep = Vec::new();
        for &du in &p.sweep_du {
            let dt = time_step_for(du);
            let m = study.metropolis(
                &format!("±{du} px ±{} t", num(dt)),
                &fixed(du, dt),
                ctx.seed_for(&format!("sweep {du}")),
            )?;
            sweep.push((du, dt, m));
            bar.inc(1);
        }
        bar.finish_and_clear();

        // --- Images.
        let dir = report.dir().to_path_buf();
        let emax = p.setup.error_map_max;
        let img_ref = study.save_image(&dir, "reference", &study.reference, p.setup.exposure)?;
        let img_strat = study.save_image(&dir, "stratified", &strat.film, p.setup.exposure)?;
        let img_mlt = study.save_image(&dir, "metropolis", &mlt.film, p.setup.exposure)?;
        let dim_ref = study.save_image(&dir, "reference_dim", &study.reference, p.dim_exposure)?;
        let dim_strat = study.save_image(&dir, "stratified_dim", &strat.film, p.dim_exposure)?;
        let dim_mlt = study.save_image(&dir, "metropolis_dim", &mlt.film, p.dim_exposure)?;
        let err_strat = study.save_error_map(&dir, "error_stratified", &strat.film, emax)?;
        let err_mlt = study.save_error_map(&dir, "error_metropolis", &mlt.film, emax)?;
        let img_big = study.save_image(&dir, "metropolis_big", &big.film, p.setup.exposure)?;
        let img_small =
            study.save_image(&dir, "metropolis_small", &small.film, p.setup.exposure)?;
        let err_big = study.save_error_map(&dir, "error_big", &big.film, emax)?;
        let err_small = study.save_error_map(&dir, "error_small", &small.film, emax)?;
        study.save_exr(&dir, "reference", &study.reference)?;
        study.save_exr(&dir, "stratified", &strat.film)?;
        study.save_exr(&dir, "metropolis", &mlt.film)?;

        // --- Curves.
        let methods = [&strat, &mlt, &big, &small];
        let mut rmse_time = LineChart::new(
            "Whole-image RMSE vs run time",
            format!("wall-clock run time on {} threads (s)", ctx.threads),
            "RMSE of pixel luminance vs reference",
        )
        .log_log();
        let mut rel_time = LineChart::new(
            "Relative MSE vs run time",
            format!("wall-clock run time on {} threads (s)", ctx.threads),
            "Σ(Y − Y_ref)² / ΣY_ref²",
        )
        .log_log();
        let mut rmse_samples = LineChart::new(
            "Whole-image RMSE vs camera samples",
            "camera samples (Metropolis: start-up included)",
            "RMSE of pixel luminance vs reference",
        )
        .log_log();
        for m in methods {
            rmse_time = rmse_time.line(Line::new(&m.name, m.vs_time(RMSE)).markers());
            rel_time = rel_time.line(Line::new(&m.name, m.vs_time(REL_MSE)).markers());
            rmse_samples = rmse_samples.line(Line::new(&m.name, m.vs_samples(RMSE)).markers());
        }
        let t_equal = strat.at_samples(study.equal).0.seconds;
        let region_time = LineChart::new(
            "RMSE by region vs run time",
            format!("wall-clock run time on {} threads (s)", ctx.threads),
            "RMSE of pixel luminance in the region",
        )
        .log_log()
        .line(Line::new("stratified — bright streaks", strat.vs_time(BRIGHT)).markers())
        .line(Line::new("Metropolis — bright streaks", mlt.vs_time(BRIGHT)).markers())
        .line(Line::new("stratified — dim background", strat.vs_time(DIM)).dashed())
        .line(Line::new("Metropolis — dim background", mlt.vs_time(DIM)).dashed());
        let fig_rmse_time = rmse_time.save(&dir, "rmse_vs_time")?;
        let fig_rel_time = rel_time.save(&dir, "rel_mse_vs_time")?;
        let fig_rmse_samples = rmse_samples.save(&dir, "rmse_vs_samples")?;
        let fig_region = region_time.save(&dir, "rmse_by_region_vs_time")?;
        for (key, m) in [
            ("stratified", &strat),
            ("metropolis", &mlt),
            ("big", &big),
            ("small", &small),
        ] {
            series(report, key, m);
        }

        // Sweep figures: error at equal samples and acceptance vs step size.
        let sweep_err: Vec<(f64, f64)> = sweep
            .iter()
            .map(|(du, _, m)| (*du, m.at_samples(study.equal).1.rmse))
            .collect();
        let sweep_bright: Vec<(f64, f64)> = sweep
            .iter()
            .map(|(du, _, m)| (*du, m.at_samples(study.equal).1.rmse_bright))
            .collect();
        let sweep_acc: Vec<(f64, f64)> =
            sweep.iter().map(|(du, _, m)| (*du, m.rate_of(1))).collect();
        let strat_e = strat.at_samples(study.equal).1;
        let fig_sweep = LineChart::new(
            format!("Step-size sweep: RMSE at {} spp-equivalent", p.setup.spp),
            "perturbation size du (pixels; dt on slide 43's path)",
            "RMSE of pixel luminance",
        )
        .log_log()
        .line(Line::new("Metropolis, whole image", sweep_err.clone()).markers())
        .line(Line::new("Metropolis, bright streaks", sweep_bright.clone()).markers())
        .hline(strat_e.rmse, "stratified, whole image")
        .hline(strat_e.rmse_bright, "stratified, bright streaks")
        .save(&dir, "sweep_rmse")?;
        let fig_sweep_acc = LineChart::new(
            "Step-size sweep: acceptance of the perturbation",
            "perturbation size du (pixels; dt on slide 43's path)",
            "fraction of perturbations accepted",
        )
        .log_x()
        .line(Line::new("perturbation acceptance", sweep_acc.clone()).markers())
        .save(&dir, "sweep_acceptance")?;
        report.series("sweep_rmse_vs_du", &sweep_err);
        report.series("sweep_rmse_bright_vs_du", &sweep_bright);
        report.series("sweep_acceptance_vs_du", &sweep_acc);

        // --- Numbers.
        let mlt_e = mlt.at_samples(study.equal).1;
        let (big_e, small_e) = (
            big.at_samples(study.equal).1,
            small.at_samples(study.equal).1,
        );
        let t_mlt = mlt.at_samples(study.equal).0.seconds;
        let mlt_at_t = |f: fn(&Metrics) -> f64| mlt.at_time(t_equal, f);
        let ref_total = study.reference.mean_luminance();
        let b_err = mlt.film.mean_luminance() / ref_total - 1.0;
        for (key, m) in [
            ("stratified", &strat),
            ("metropolis", &mlt),
            ("big", &big),
            ("small", &small),
        ] {
            report.result(key, result_json(m, study.equal));
        }
        report.result(
            "sweep",
            sweep
                .iter()
                .map(|(du, dt, m)| serde_json::json!({"du": du, "dt": dt, "result": result_json(m, study.equal)}))
                .collect::<Vec<_>>(),
        );
        report.result(
            "regions",
            serde_json::json!({
                "bright_threshold": p.setup.bright_threshold,
                "bright_pixels": study.regions.bright_pixels(),
                "dim_pixels": study.regions.dim_pixels(),
                "pixels": px,
            }),
        );
        report.result("reference_seconds", ref_seconds);
        report.result("metropolis_total_relative_error", b_err);

        report.text(&format!(
            "Scene `default_motion_blur` at {w}×{h}, pixel filter {filter}. Reference: stratified, \
             {rs} spp. **Same total number of samples** = {spp} spp-equivalent = {n} camera samples \
             for every method; Metropolis spends {su} of them per pixel on b̂ = ∫Y and the start-up \
             (slide 37) and the rest on {chains} chains (p_new = {pn}). \
             Bright region (the moving objects' streaks): {nb} pixels that a render of the moving objects alone \
             lights above {th}, grown by the filter reach + 1 px; dim region: the other {nd} pixels with Y_ref > 0. \
             Run time is wall-clock on {threads} threads for every method (the reference excluded). \
             Images: exposure {ex} (radiance × {ex}, clamped, sRGB), {ex2} for the dim views; error maps show \
             |Y − Y_ref| from 0 (black) to ≥ {emax} (pale yellow). HDR copies: `reference.exr`, \
             `stratified.exr`, `metropolis.exr`.",
            w = p.setup.width,
            h = p.setup.height,
            filter = if p.setup.filter_radius > 0.0 { format!("tent, radius {} px", p.setup.filter_radius) } else { "box".into() },
            rs = p.setup.reference_spp,
            spp = p.setup.spp,
            n = study.equal,
            su = p.setup.startup_spp,
            chains = p.setup.chains,
            pn = p.setup.p_new,
            nb = study.regions.bright_pixels(),
            nd = study.regions.dim_pixels(),
            th = p.setup.bright_threshold,
            threads = ctx.threads,
            ex = p.setup.exposure,
            ex2 = p.dim_exposure,
        ));
        report.heading("Slide 42: stratified vs Metropolis, same total number of samples");
        report.figures_side_by_side(&[
            (
                img_ref.clone(),
                format!("reference ({} spp)", p.setup.reference_spp),
            ),
            (img_strat, format!("stratified, {} spp", p.setup.spp)),
            (
                img_mlt,
                format!("{mlt_name}, {} spp-equivalent", p.setup.spp),
            ),
        ]);
        report.figures_side_by_side(&[
            (dim_ref, format!("reference, exposure {}", p.dim_exposure)),
            (
                dim_strat,
                format!("stratified, exposure {}", p.dim_exposure),
            ),
            (dim_mlt, format!("Metropolis, exposure {}", p.dim_exposure)),
        ]);
        report.figures_side_by_side(&[
            (err_strat, format!("|error| stratified (0 … {emax})")),
            (err_mlt, format!("|error| Metropolis (0 … {emax})")),
        ]);
        report.heading("Error against run time and samples");
        report.figures_side_by_side(&[
            (
                fig_region,
                "RMSE in the bright and dim regions vs run time".into(),
            ),
            (fig_rmse_time, "whole-image RMSE vs run time".into()),
        ]);
        report.figures_side_by_side(&[
            (fig_rel_time, "relative MSE vs run time".into()),
            (
                fig_rmse_samples,
                "whole-image RMSE vs camera samples".into(),
            ),
        ]);
        report.table(
            &ROW_HEADERS,
            &[
                row(&strat, study.equal),
                row(&mlt, study.equal),
                row(&big, study.equal),
                row(&small, study.equal),
            ],
        );
        let fmt_opt = |x: Option<f64>| x.map_or("not measured".to_string(), num);
        report.text(&format!(
            "**Equal run time** ({} s, the stratified {} spp render): Metropolis RMSE {} (bright {}, dim {}), \
             relative MSE {}; stratified RMSE {} (bright {}, dim {}), relative MSE {}. \
             Metropolis image total vs reference: {:+.2}% (the error of b̂ and of the chains' share of border pixels).",
            num(t_equal), p.setup.spp,
            fmt_opt(mlt_at_t(RMSE)), fmt_opt(mlt_at_t(BRIGHT)), fmt_opt(mlt_at_t(DIM)), fmt_opt(mlt_at_t(REL_MSE)),
            num(strat_e.rmse), num(strat_e.rmse_bright), num(strat_e.rmse_dim), num(strat_e.rel_mse),
            100.0 * b_err,
        ));
        report.heading("Slide 43: parameter studies");
        report
            .figures_side_by_side(&[(img_big, big.name.clone()), (img_small, small.name.clone())]);
        report.figures_side_by_side(&[
            (err_big, format!("|error| {} (0 … {emax})", big.name)),
            (err_small, format!("|error| {} (0 … {emax})", small.name)),
        ]);
        report.heading("Sweep between slide 43's settings");
        report.figures_side_by_side(&[
            (fig_sweep, "RMSE at equal samples vs step size".into()),
            (fig_sweep_acc, "perturbation acceptance vs step size".into()),
        ]);
        let sweep_rows: Vec<Vec<String>> =
            sweep.iter().map(|(_, _, m)| row(m, study.equal)).collect();
        report.table(&ROW_HEADERS, &sweep_rows);

        // --- Verdicts, from the numbers above.
        report.claim(
            "Same total number of samples (slide 42): Metropolis has lower RMSE than stratified on the bright moving objects",
            mlt_e.rmse_bright < strat_e.rmse_bright,
            format!("bright-region RMSE {} vs {} at {} samples", num(mlt_e.rmse_bright), num(strat_e.rmse_bright), study.equal),
        );
        report.claim(
            "Same total number of samples: Metropolis has higher RMSE than stratified on the dim background",
            mlt_e.rmse_dim > strat_e.rmse_dim,
            format!("dim-region RMSE {} vs {}", num(mlt_e.rmse_dim), num(strat_e.rmse_dim)),
        );
        // The same three claims whatever the clock said, so the set of claims
        // is the same for every run of a seed; only their verdicts may move.
        let uncovered = || {
            format!(
                "not measured: the Metropolis curve does not cover {} s",
                num(t_equal)
            )
        };
        let equal_time = [
            (
                "Equal run time: Metropolis has lower RMSE than stratified on the bright moving objects",
                mlt_at_t(BRIGHT).map(|b| {
                    (
                        b < strat_e.rmse_bright,
                        format!("bright RMSE {} vs {} at {} s (Metropolis needed {} s for the same samples)", num(b), num(strat_e.rmse_bright), num(t_equal), num(t_mlt)),
                    )
                }),
            ),
            (
                "Equal run time: Metropolis has higher RMSE than stratified on the dim background",
                mlt_at_t(DIM).map(|d| (d > strat_e.rmse_dim, format!("dim RMSE {} vs {} at {} s", num(d), num(strat_e.rmse_dim), num(t_equal)))),
            ),
            (
                "Equal run time: Metropolis has lower whole-image RMSE than stratified",
                mlt_at_t(RMSE).map(|e| (e < strat_e.rmse, format!("RMSE {} vs {} at {} s", num(e), num(strat_e.rmse), num(t_equal)))),
            ),
        ];
        for (claim, measured) in equal_time {
            let (holds, evidence) = measured.unwrap_or_else(|| (false, uncovered()));
            report.timed_claim(claim, holds, evidence);
        }
        let (a_def, a_big, a_small) = (mlt.rate_of(1), big.rate_of(1), small.rate_of(1));
        report.claim(
            format!("Slide 43 left (±{} px, ±{} t): many rejections — the perturbation is accepted less than half as often as at ±{} px, and the image is worse", p.big_du, p.big_dt, p.du),
            a_big < 0.5 * a_def && big_e.rmse > mlt_e.rmse,
            format!("acceptance {} vs {}; RMSE {} vs {}", num(a_big), num(a_def), num(big_e.rmse), num(mlt_e.rmse)),
        );
        report.claim(
            format!("Slide 43 right (±{} px, ±{} t): accepted more often, but does not explore Ω well — the image is worse than at ±{} px", p.small_du, p.small_dt, p.du),
            a_small > a_def && small_e.rmse > mlt_e.rmse,
            format!("acceptance {} vs {}; RMSE {} vs {}", num(a_small), num(a_def), num(small_e.rmse), num(mlt_e.rmse)),
        );
        if sweep.len() >= 3 {
            let (ibest, &(dbest, ebest)) = sweep_err
                .iter()
                .enumerate()
                .min_by(|a, b| a.1.1.total_cmp(&b.1.1))
                .expect("non-empty");
            let (e0, e1) = (sweep_err[0].1, sweep_err[sweep_err.len() - 1].1);
            report.claim(
                "The sweep has an optimum between the extremes: both ends are worse than the best step size",
                ibest > 0 && ibest + 1 < sweep_err.len(),
                format!("best RMSE {} at ±{dbest} px; ends {} (±{} px) and {} (±{} px)", num(ebest), num(e0), sweep_err[0].0, num(e1), sweep_err[sweep_err.len() - 1].0),
            );
            let acc_falls = sweep_acc.windows(2).all(|w| w[1].1 <= w[0].1 + 0.01);
            report.claim(
                "Acceptance falls as the step size grows",
                acc_falls,
                format!(
                    "perturbation acceptance {} … {}",
                    num(sweep_acc[0].1),
                    num(sweep_acc[sweep_acc.len() - 1].1)
                ),
            );
        }
        Ok(())
    }
}
