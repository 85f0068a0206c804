//! Slides 44–45: the exponentially distributed perturbation. Instead of one
//! fixed size, each proposal draws its size: `r = rmax·e^(−ln(rmax/rmin)ξ)`
//! (density ∝ 1/r on [rmin, rmax]), direction `θ = 2πξ`, `(du, dv) =
//! (r sin θ, r cos θ)`, and `dt = ±tmax·e^(−ln(tmax/tmin)ξ)`. Large proposals
//! are rejected when they are too big, but small ones keep being tried, so
//! the mutation should be robust to the choice of its range (slide 44).
//!
//! Same scene, reference, regions, budgets and measurements as `motion-blur`
//! (the shared `[setup]` is `metro::image_setup::ImageSetup`; tables, curves
//! and JSON use motion-blur's helpers). Three sweeps, all at the same total
//! number of samples: the fixed-size perturbation of slide 41 over a range
//! of sizes `s`; the exponential mutation over windows of fixed ratio
//! centred (geometrically) on the same sizes `s`; and the exponential
//! mutation with its window centred on the slide-41 size and the ratio
//! rmax/rmin varied from 1 (a fixed radius) to 10⁶. Time steps follow the pixel steps along
//! slide 43's path (`image_mlt::time_step_for`), capped at the shutter 1.

use serde::{Deserialize, Serialize};

use crate::motion_blur::{
    BRIGHT, DIM, RMSE, ROW_HEADERS, result_json, row, series, stratified_spps,
};
use metro::error::{Result, ensure};
use metro::experiment::{Ctx, Experiment, Validate};
use metro::image_mlt::{ExpScale, Local, Method, Strategy, time_step_for};
use metro::image_setup::ImageSetup;
use metro::plot::{Line, LineChart};
use metro::report::{Report, num};

pub struct ExponentialMutation;

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Params {
    /// The `[setup]` table shared by both image experiments: film, filter,
    /// budgets, start-up, p_new, region threshold, exposure, checkpoints.
    pub setup: ImageSetup,
    /// The exponential mutation's radius range in pixels (default: slide
    /// 43's two pixel steps)…
    pub rmin: f64,
    pub rmax: f64,
    /// …and its time-step range (slide 43's two time steps).
    pub tmin: f64,
    pub tmax: f64,
    /// The fixed-size perturbation to compare with (slide 41).
    pub fixed_du: f64,
    pub fixed_dt: f64,
    /// Sizes s (pixels) of the fixed-size sweep and window centres of the
    /// centred exponential sweep.
    pub sizes: Vec<f64>,
    /// rmax/rmin of the centred exponential sweep.
    pub centred_ratio: f64,
    /// Ratios rmax/rmin of the ratio sweep, centred on `fixed_du`.
    pub ratios: Vec<f64>,
}

impl Validate for Params {
    fn validate(&self) -> Result<()> {
        self.setup.validate()?;
        ExpScale::new(self.rmin, self.rmax, self.tmin, self.tmax)
            .map_err(metro::error::Error::bad)?;
        for (k, v) in [("fixed_du", self.fixed_du), ("fixed_dt", self.fixed_dt)] {
            ensure(v > 0.0 && v.is_finite(), || {
                format!("{k} must be > 0 and finite, got {v}")
            })?;
        }
        ensure(self.sizes.len() >= 2, || {
            "sizes must list at least two pixel steps".into()
        })?;
        for &s in &self.sizes {
            ensure(s > 0.0 && s.is_finite(), || {
                format!("sizes must be > 0 and finite, got {s}")
            })?;
        }
        ensure(
            self.centred_ratio >= 1.0 && self.centred_ratio.is_finite(),
            || format!("centred_ratio must be >= 1, got {}", self.centred_ratio),
        )?;
        ensure(!self.ratios.is_empty(), || {
            "ratios must list at least one rmax/rmin".into()
        })?;
        for &r in &self.ratios {
            ensure((1.0..=1e12).contains(&r), || {
                format!("ratios must be in [1, 1e12], got {r}")
            })?;
        }
        Ok(())
    }
}

/// The exponential window `[c/√R, c·√R]` pixels, time steps on slide 43's
/// path (capped at the whole shutter).
fn centred(c: f64, ratio: f64) -> ExpScale {
    let (rmin, rmax) = (c / ratio.sqrt(), c * ratio.sqrt());
    let t = |r: f64| time_step_for(r).min(1.0);
    ExpScale::new(rmin, rmax, t(rmin), t(rmax)).expect("validated sizes")
}

impl Experiment for ExponentialMutation {
    const NAME: &'static str = "exponential-mutation";
    const SLIDES: &'static str = "44–45";
    const SUMMARY: &'static str = "Exponentially distributed perturbation sizes (density ∝ 1/r on [rmin, rmax]) vs the fixed-size perturbation on the motion-blur scene: images, error vs time, acceptance, robustness to the choice of rmin/rmax";
    type Params = Params;

    fn params(quick: bool) -> Params {
        Params {
            setup: ImageSetup::defaults(quick),
            rmin: 0.5,
            rmax: 80.0,
            tmin: 0.001,
            tmax: 0.5,
            fixed_du: 8.0,
            fixed_dt: 0.01,
            sizes: vec![0.5, 1.0, 2.0, 4.0, 8.0, 16.0, 32.0, 80.0],
            centred_ratio: 160.0,
            ratios: vec![1.0, 4.0, 16.0, 160.0, 1e3, 1e4, 1e6],
        }
    }

    fn run(p: &Params, ctx: &Ctx, report: &mut Report) -> Result<()> {
        let (study, _) = p.setup.study(ctx)?;
        let scene = &study.scene;
        let eq = study.equal;
        let bar = ctx.progress(
            3 + 2 * p.sizes.len() as u64 + p.ratios.len() as u64,
            Self::NAME,
        );
        let strat = study.stratified(&stratified_spps(p.setup.spp), ctx.seed_for("stratified"));
        bar.inc(1);
        let fixed = |du: f64, dt: f64| Strategy::new(scene, p.setup.p_new, Local::Fixed { du, dt });
        let expo = |e: ExpScale| Strategy::new(scene, p.setup.p_new, Local::Exp(e));
        let scale =
            ExpScale::new(p.rmin, p.rmax, p.tmin, p.tmax).map_err(metro::error::Error::bad)?;
        let exp_name = format!(
            "exponential r ∈ [{}, {}] px, |dt| ∈ [{}, {}]",
            p.rmin, p.rmax, p.tmin, p.tmax
        );
        let exp = study.metropolis(&exp_name, &expo(scale), ctx.seed_for("exponential"))?;
        bar.inc(1);
        let fix = study.metropolis(
            &format!("fixed ±{} px ±{} t", p.fixed_du, p.fixed_dt),
            &fixed(p.fixed_du, p.fixed_dt),
            ctx.seed_for("fixed"),
        )?;
        bar.inc(1);
        let mut fixed_sweep: Vec<(f64, Method)> = Vec::new();
        let mut centred_sweep: Vec<(f64, Method)> = Vec::new();
        for &s in &p.sizes {
            let dt = time_step_for(s).min(1.0);
            let m = study.metropolis(
                &format!("fixed ±{s} px ±{} t", num(dt)),
                &fixed(s, dt),
                ctx.seed_for(&format!("fixed {s}")),
            )?;
            fixed_sweep.push((s, m));
            bar.inc(1);
            let e = centred(s, p.centred_ratio);
            let m = study.metropolis(
                &format!("exponential r ∈ [{}, {}] px", num(e.rmin()), num(e.rmax())),
                &expo(e),
                ctx.seed_for(&format!("centred {s}")),
            )?;
            centred_sweep.push((s, m));
            bar.inc(1);
        }
        let mut ratio_sweep: Vec<(f64, Method)> = Vec::new();
        for &r in &p.ratios {
            let e = centred(p.fixed_du, r);
            let m = study.metropolis(
                &format!("exponential rmax/rmin = {}", num(r)),
                &expo(e),
                ctx.seed_for(&format!("ratio {r}")),
            )?;
            ratio_sweep.push((r, m));
            bar.inc(1);
        }
        bar.finish_and_clear();

        // --- Images.
        let dir = report.dir().to_path_buf();
        let emax = p.setup.error_map_max;
        let img_ref = study.save_image(&dir, "reference", &study.reference, p.setup.exposure)?;
        let img_strat = study.save_image(&dir, "stratified", &strat.film, p.setup.exposure)?;
        let img_fix = study.save_image(&dir, "fixed", &fix.film, p.setup.exposure)?;
        let img_exp = study.save_image(&dir, "exponential", &exp.film, p.setup.exposure)?;
        let err_strat = study.save_error_map(&dir, "error_stratified", &strat.film, emax)?;
        let err_fix = study.save_error_map(&dir, "error_fixed", &fix.film, emax)?;
        let err_exp = study.save_error_map(&dir, "error_exponential", &exp.film, emax)?;
        study.save_exr(&dir, "exponential", &exp.film)?;

        // --- Curves.
        let threads = format!("wall-clock run time on {} threads (s)", ctx.threads);
        let mut rmse_time = LineChart::new(
            "Whole-image RMSE vs run time",
            threads.clone(),
            "RMSE of pixel luminance vs reference",
        )
        .log_log();
        for m in [&strat, &fix, &exp] {
            rmse_time = rmse_time.line(Line::new(&m.name, m.vs_time(RMSE)).markers());
        }
        let region_time = LineChart::new(
            "RMSE by region vs run time",
            threads,
            "RMSE of pixel luminance in the region",
        )
        .log_log()
        .line(Line::new("stratified — bright streaks", strat.vs_time(BRIGHT)).markers())
        .line(Line::new("fixed — bright streaks", fix.vs_time(BRIGHT)).markers())
        .line(Line::new("exponential — bright streaks", exp.vs_time(BRIGHT)).markers())
        .line(Line::new("stratified — dim background", strat.vs_time(DIM)).dashed())
        .line(Line::new("fixed — dim background", fix.vs_time(DIM)).dashed())
        .line(Line::new("exponential — dim background", exp.vs_time(DIM)).dashed());
        let fig_rmse_time = rmse_time.save(&dir, "rmse_vs_time")?;
        let fig_region = region_time.save(&dir, "rmse_by_region_vs_time")?;
        for (key, m) in [
            ("stratified", &strat),
            ("fixed", &fix),
            ("exponential", &exp),
        ] {
            series(report, key, m);
        }
        let at_eq =
            |v: &[(f64, Method)], f: fn(&metro::image_mlt::Metrics) -> f64| -> Vec<(f64, f64)> {
                v.iter()
                    .map(|(s, m)| (*s, f(&m.at_samples(eq).1)))
                    .collect()
            };
        let acc = |v: &[(f64, Method)]| -> Vec<(f64, f64)> {
            v.iter().map(|(s, m)| (*s, m.rate_of(1))).collect()
        };
        let (fixed_err, centred_err, ratio_err) = (
            at_eq(&fixed_sweep, RMSE),
            at_eq(&centred_sweep, RMSE),
            at_eq(&ratio_sweep, RMSE),
        );
        let strat_e = strat.at_samples(eq).1;
        let fig_sweep = LineChart::new(
            format!("RMSE at {} spp-equivalent vs mutation size", p.setup.spp),
            "size s (px): fixed ±s, or exponential window centred on s",
            "whole-image RMSE",
        )
        .log_log()
        .line(Line::new("fixed size ±s", fixed_err.clone()).markers())
        .line(
            Line::new(
                format!("exponential, rmax/rmin = {}", num(p.centred_ratio)),
                centred_err.clone(),
            )
            .markers(),
        )
        .hline(strat_e.rmse, "stratified")
        .save(&dir, "sweep_rmse_vs_size")?;
        let fig_acc = LineChart::new(
            "Acceptance of the perturbation vs mutation size",
            "size s (px): fixed ±s, or exponential window centred on s",
            "fraction of perturbations accepted",
        )
        .log_x()
        .line(Line::new("fixed size ±s", acc(&fixed_sweep)).markers())
        .line(
            Line::new(
                format!("exponential, rmax/rmin = {}", num(p.centred_ratio)),
                acc(&centred_sweep),
            )
            .markers(),
        )
        .save(&dir, "sweep_acceptance_vs_size")?;
        let fig_ratio = LineChart::new(
            format!(
                "Exponential mutation centred on {} px: RMSE vs rmax/rmin",
                p.fixed_du
            ),
            "rmax / rmin (1 = fixed radius)",
            "whole-image RMSE",
        )
        .log_log()
        .line(Line::new("exponential", ratio_err.clone()).markers())
        .hline(fix.at_samples(eq).1.rmse, &fix.name)
        .hline(strat_e.rmse, "stratified")
        .save(&dir, "sweep_rmse_vs_ratio")?;
        report.series("fixed_rmse_vs_size", &fixed_err);
        report.series("exponential_rmse_vs_size", &centred_err);
        report.series("exponential_rmse_vs_ratio", &ratio_err);
        report.series("fixed_acceptance_vs_size", &acc(&fixed_sweep));
        report.series("exponential_acceptance_vs_size", &acc(&centred_sweep));

        // --- Numbers.
        for (key, m) in [
            ("stratified", &strat),
            ("fixed", &fix),
            ("exponential", &exp),
        ] {
            report.result(key, result_json(m, eq));
        }
        let sweep_json = |v: &[(f64, Method)]| {
            v.iter()
                .map(|(s, m)| serde_json::json!({"x": s, "name": m.name, "result": result_json(m, eq)}))
                .collect::<Vec<_>>()
        };
        report.result("fixed_sweep", sweep_json(&fixed_sweep));
        report.result("centred_sweep", sweep_json(&centred_sweep));
        report.result("ratio_sweep", sweep_json(&ratio_sweep));

        report.text(&format!(
            "Scene, reference ({} spp), regions and budget ({} spp-equivalent = {} camera samples per method, \
             {} of them per pixel for b̂ and the start-up, {} chains, p_new = {}) as in `motion-blur`. \
             Exponential mutation: (du, dv) = r(sin θ, cos θ), r = rmax·e^(−ln(rmax/rmin)ξ), θ = 2πξ', \
             dt = ±tmax·e^(−ln(tmax/tmin)ξ''), all symmetric; proposals leaving Ω are rejected (L = 0 there). \
             Images: exposure {} (radiance × {}, clamped, sRGB); error maps |Y − Y_ref| from 0 (black) to ≥ {emax} (pale yellow).",
            p.setup.reference_spp, p.setup.spp, eq, p.setup.startup_spp, p.setup.chains, p.setup.p_new, p.setup.exposure, p.setup.exposure
        ));
        report.heading("Images at the same total number of samples");
        report.figures_side_by_side(&[
            (
                img_ref,
                format!("reference ({} spp)", p.setup.reference_spp),
            ),
            (img_strat, format!("stratified, {} spp", p.setup.spp)),
            (img_fix, fix.name.clone()),
            (img_exp, exp_name.clone()),
        ]);
        report.figures_side_by_side(&[
            (err_strat, format!("|error| stratified (0 … {emax})")),
            (err_fix, format!("|error| {} (0 … {emax})", fix.name)),
            (err_exp, format!("|error| exponential (0 … {emax})")),
        ]);
        report.heading("Error against run time");
        report.figures_side_by_side(&[
            (fig_region, "RMSE by region vs run time".into()),
            (fig_rmse_time, "whole-image RMSE vs run time".into()),
        ]);
        report.table(
            &ROW_HEADERS,
            &[row(&strat, eq), row(&fix, eq), row(&exp, eq)],
        );
        report.heading("Robustness to the choice of sizes");
        report.figures_side_by_side(&[
            (fig_sweep, "RMSE vs size: fixed vs exponential".into()),
            (fig_acc, "acceptance vs size".into()),
            (fig_ratio, "exponential: RMSE vs rmax/rmin".into()),
        ]);
        let mut rows: Vec<Vec<String>> = Vec::new();
        for (_, m) in fixed_sweep.iter().chain(&centred_sweep).chain(&ratio_sweep) {
            rows.push(row(m, eq));
        }
        report.table(&ROW_HEADERS, &rows);

        // --- Verdicts, from the numbers above.
        let spread = |v: &[(f64, f64)]| {
            let (lo, hi) = v.iter().fold((f64::INFINITY, 0.0f64), |(a, b), &(_, e)| {
                (a.min(e), b.max(e))
            });
            (lo, hi, hi / lo)
        };
        let (flo, fhi, fsp) = spread(&fixed_err);
        let (clo, chi, csp) = spread(&centred_err);
        report.claim(
            format!("Robust to the choice (slide 44): over the same sizes s = {}…{} px, the exponential mutation's RMSE varies less than the fixed size's", p.sizes[0], p.sizes[p.sizes.len() - 1]),
            csp < fsp,
            format!("max/min RMSE: exponential {:.2} ({}…{}), fixed {:.2} ({}…{})", csp, num(clo), num(chi), fsp, num(flo), num(fhi)),
        );
        let (e_exp, e_fix) = (exp.at_samples(eq).1, fix.at_samples(eq).1);
        let best_fixed = flo;
        report.claim(
            format!("Without tuning, the exponential mutation over slide 43's range ({}–{} px) is within 1.5× of the best fixed size's RMSE", p.rmin, p.rmax),
            e_exp.rmse <= 1.5 * best_fixed,
            format!("RMSE {} vs best fixed {}", num(e_exp.rmse), num(best_fixed)),
        );
        let (fe0, fe1) = (fixed_err[0].1, fixed_err[fixed_err.len() - 1].1);
        report.claim(
            format!("The exponential mutation over [{}, {}] px beats both fixed sizes at the ends of that range (slide 43's failures)", p.rmin, p.rmax),
            e_exp.rmse < fe0 && e_exp.rmse < fe1,
            format!("RMSE {} vs fixed ±{} px {} and ±{} px {}", num(e_exp.rmse), fixed_err[0].0, num(fe0), fixed_err[fixed_err.len() - 1].0, num(fe1)),
        );
        let a_exp = exp.rate_of(1);
        let acc_f = acc(&fixed_sweep);
        let (a_small, a_big) = (acc_f[0].1, acc_f[acc_f.len() - 1].1);
        report.claim(
            "\"Will reject when too big, still try wide variety\": its acceptance lies between the fixed sizes at the two ends of its range",
            a_exp < a_small && a_exp > a_big,
            format!("acceptance {} vs fixed ±{} px {} and ±{} px {}", num(a_exp), acc_f[0].0, num(a_small), acc_f[acc_f.len() - 1].0, num(a_big)),
        );
        report.claim(
            format!("At equal samples the exponential mutation has lower RMSE than slide 41's fixed ±{} px ±{} t", p.fixed_du, p.fixed_dt),
            e_exp.rmse < e_fix.rmse,
            format!("RMSE {} vs {}", num(e_exp.rmse), num(e_fix.rmse)),
        );
        let t_eq = strat.at_samples(eq).0.seconds;
        match exp.at_time(t_eq, BRIGHT) {
            Some(b) => report.timed_claim(
                "Equal run time: the exponential mutation has lower RMSE than stratified on the bright moving objects",
                b < strat_e.rmse_bright,
                format!("bright RMSE {} vs {} at {} s", num(b), num(strat_e.rmse_bright), num(t_eq)),
            ),
            None => report.timed_claim(
                "Equal run time: the exponential mutation has lower RMSE than stratified on the bright moving objects",
                false,
                format!("not measured: the curve does not cover {} s", num(t_eq)),
            ),
        }
        Ok(())
    }
}
