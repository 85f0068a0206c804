//! The page, one function a section: how it was measured, slide 45's pair
//! with zooms and error maps, error against run time, and the robustness
//! sweeps.

use crate::image::MethodSummary;
use crate::image::draw::{self, Frame, cell};
use metro::curve::{CurvePoint, vs_time};
use metro::error::Result;
use metro::experiment::RunOf;
use metro::plot::{Corner, Line, LineChart, format_number as short};
use metro::report::{Report, num};

use super::ExponentialMutation;
use super::analysis::{Analysis, SweepPoint};

pub(super) fn page(
    run: &RunOf<ExponentialMutation>,
    a: &Analysis,
    report: &mut Report,
) -> Result<()> {
    let frame = Frame::new(&run.params.setup, &run.measurements.reference_image);
    intro(run, report);
    slide45(run, a, &frame, report)?;
    error_vs_time(run, a, report)?;
    robustness(run, a, report)
}

fn intro(run: &RunOf<ExponentialMutation>, report: &mut Report) {
    let s = &run.params.setup;
    report.text(&format!(
        "Scene, film ({w}×{h}), reference ({rs} spp), regions and budget ({spp} spp-equivalent = {n} camera \
         samples per method, {su} of them per pixel for b̂ and the start-up, {chains} chains, p_new = {pn}) as in \
         `motion-blur`; every configuration is run with {seeds} independent seeds and every number below is \
         mean ± 95% over them (Student's t; MSE ratios: ratios of arithmetic means, jackknife-t on the log scale; \
         spreads: jackknife over seeds; the best size: some fixed size within 1.5×, Bonferroni over the sizes; \
         equal time: efficiency 1/(MSE·t) over the last decade of each curve, jackknife, only where its slope is −1). \
         Exponential mutation: (du, dv) = r(sin θ, cos θ), r = rmax·e^(−ln(rmax/rmin)ξ), θ = 2πξ', \
         dt = ±tmax·e^(−ln(tmax/tmin)ξ''), all symmetric; proposals leaving Ω are rejected (L = 0 there). \
         Images at the film's native size, exposure {ex}; error maps |Y − Y_ref| from 0 (black) to ≥ {emax} \
         (pale yellow). Run times on a shared machine vary from run to run.",
        w = s.width,
        h = s.height,
        rs = s.reference_spp,
        spp = s.spp,
        n = s.spp as u64 * s.pixels(),
        su = s.startup_spp,
        chains = s.chains,
        pn = s.p_new,
        seeds = s.seeds,
        ex = s.exposure,
        emax = s.error_map_max,
    ));
}

/// Slide 45's pair at native size, their zooms and error maps, and the
/// reference and stratified beside them.
fn slide45(
    run: &RunOf<ExponentialMutation>,
    a: &Analysis,
    frame: &Frame,
    report: &mut Report,
) -> Result<()> {
    let (s, m) = (&run.params.setup, &run.measurements);
    let dir = report.dir().to_path_buf();
    let (reference, crop, zoom, emax) = (&frame.reference, frame.crop, frame.zoom, s.error_map_max);
    let mut main = Vec::new();
    let mut zooms = vec![(
        draw::zoom_png(&dir, "reference_zoom", reference, s.exposure, crop, zoom)?,
        draw::reference_zoom_caption(crop, zoom),
    )];
    let mut errors = Vec::new();
    let mut films = Vec::new();
    for x in [m.method("fixed"), m.method("exponential")] {
        let Some(img) = x.image() else { continue };
        let f = frame.film(img);
        films.push((x.label.clone(), f.clone()));
        main.push((draw::png(&dir, &x.key, &f, s.exposure)?, x.label.clone()));
        zooms.push((
            draw::zoom_png(&dir, &format!("{}_zoom", x.key), &f, s.exposure, crop, zoom)?,
            format!("{}, zoom ×{zoom}", x.key),
        ));
        errors.push((
            draw::error_png(&dir, &format!("error_{}", x.key), &f, reference, emax)?,
            format!("|error| {} (0 … {emax})", x.key),
        ));
    }
    let mut others = vec![(
        draw::png(&dir, "reference", reference, s.exposure)?,
        format!("reference, {} spp", s.reference_spp),
    )];
    if let Some(img) = m.method("stratified").image() {
        others.push((
            draw::png(&dir, "stratified", &frame.film(img), s.exposure)?,
            format!("stratified, {} spp", s.spp),
        ));
    }
    report.heading("Slide 45: slide 41's fixed box (left) vs the exponential mutation (right), same total number of samples");
    report.text(&format!(
        "The fixed box here is the configuration of motion-blur's Metropolis (± 8 px, ± 0.01 of the \
         shutter at the default set-up), but each experiment derives its replicates' seeds from its \
         own method names (`fixed #i` here, `metropolis #i` there), so the two are independent \
         replicates of one estimator, and their whole-image RMSEs (here {}; motion-blur's page gives \
         its own with its interval) differ by replicate noise alone.",
        cell(&a.method("fixed").rmse)
    ));
    draw::compared(
        report,
        "slide45",
        &format!("Slide 45: the same {} samples per pixel", s.spp),
        &films,
        reference,
        None,
        (s.exposure, emax),
        (&main, &errors),
    )?;
    report.images_side_by_side(&zooms, frame.zoom_width());
    report.images_side_by_side(&others, s.width);
    Ok(())
}

/// A method's row of the tables.
fn row(x: &MethodSummary) -> Vec<String> {
    vec![
        x.label.clone(),
        cell(&x.rmse),
        cell(&x.rmse_bright),
        cell(&x.rmse_dim),
        if x.key == "stratified" {
            "1".into()
        } else {
            x.bright_mse_ratio_vs_stratified.show()
        },
        cell(x.acceptance_local_mean.as_ref()),
        num(x.seconds_median),
    ]
}

const HEADERS: [&str; 7] = [
    "method",
    "RMSE whole",
    "RMSE bright",
    "RMSE dim",
    "bright MSE / stratified's",
    "acceptance of the perturbation",
    "run time (s, median)",
];

/// Bright and whole-image RMSE against run time, and the methods' table.
fn error_vs_time(
    run: &RunOf<ExponentialMutation>,
    a: &Analysis,
    report: &mut Report,
) -> Result<()> {
    let s = &run.params.setup;
    let dir = report.dir().to_path_buf();
    let threads = draw::time_axis(run.threads);
    let mut bright = LineChart::new(
        format!(
            "Bright-region RMSE vs run time (mean of {} seeds, 95% band)",
            s.seeds
        ),
        threads.clone(),
        "RMSE of pixel luminance, bright streaks",
    )
    .log_log()
    .legend_at(Corner::LowerLeft);
    let mut whole = draw::whole_rmse_vs_time(s.seeds, threads);
    let shown = ["stratified", "fixed", "exponential"].map(|k| a.method(k));
    for x in shown {
        let (b, w): (&[CurvePoint], &[CurvePoint]) = (&x.curves.bright, &x.curves.whole);
        bright = bright.line(Line::mean_vs_time(&x.label, b));
        whole = whole.line(Line::mean_vs_time(&x.label, w));
        report.series(&format!("rmse_bright_vs_time:{}", x.key), &vs_time(b));
        report.series(&format!("rmse_vs_time:{}", x.key), &vs_time(w));
    }
    let fig_bright = bright.save(&dir, "rmse_bright_vs_time")?;
    let fig_whole = whole.save(&dir, "rmse_vs_time")?;
    report.heading("Error against run time");
    report.figures_side_by_side(&[
        (fig_bright, "bright-region RMSE vs run time".into()),
        (fig_whole, "whole-image RMSE vs run time".into()),
    ]);
    report.table(&HEADERS, &shown.map(row));
    Ok(())
}

/// A sweep's line with its 95% band (floored at a twentieth of the mean
/// on a log axis, where the band's lower end may be ≤ 0).
fn sweep_line(name: String, pts: &[(f64, f64, f64, f64)], log: bool) -> Line {
    Line::new(name, pts.iter().map(|x| (x.0, x.1)).collect())
        .with_band(
            pts.iter()
                .filter(|x| x.3.is_finite())
                .map(|x| (x.0, if log { x.2.max(x.1 / 20.0) } else { x.2 }, x.3))
                .collect(),
        )
        .markers()
}

/// RMSE and acceptance against the size, RMSE against rmax/rmin, and the
/// sweeps' table.
fn robustness(run: &RunOf<ExponentialMutation>, a: &Analysis, report: &mut Report) -> Result<()> {
    let (p, s) = (&run.params, &run.params.setup);
    let dir = report.dir().to_path_buf();
    let rmse = |v: &[SweepPoint]| -> Vec<(f64, f64, f64, f64)> {
        v.iter()
            .map(|x| (x.at, x.rmse.value, x.rmse.lo, x.rmse.hi))
            .collect()
    };
    let acc = |v: &[SweepPoint]| -> Vec<(f64, f64, f64, f64)> {
        v.iter()
            .map(|x| (x.at, x.acceptance.value, x.acceptance.lo, x.acceptance.hi))
            .collect()
    };
    let w = &a.sweeps;
    let (fr, cr, rr) = (rmse(&w.fixed), rmse(&w.centred), rmse(&w.ratio));
    let (fa, ca) = (acc(&w.fixed), acc(&w.centred));
    let (strat, fix) = (a.method("stratified"), a.method("fixed"));
    let exp_name = format!("exponential, rmax/rmin = {}", short(p.centred_ratio));
    let fig_size = LineChart::new(
        format!(
            "Whole-image RMSE at {} spp-equivalent vs mutation size (mean of {} seeds, 95% band)",
            s.spp, s.seeds
        ),
        "size s (px): fixed ±s (time step on the slides' path), or exponential window centred on s",
        "whole-image RMSE",
    )
    .log_log()
    .line(sweep_line("fixed box ±s".into(), &fr, true))
    .line(sweep_line(exp_name.clone(), &cr, true))
    .hline(strat.rmse.value, "stratified")
    .save(&dir, "sweep_rmse_vs_size")?;
    let fig_acc = LineChart::new(
        format!(
            "Acceptance of the perturbation vs mutation size (mean of {} seeds, 95% band)",
            s.seeds
        ),
        "size s (px): fixed ±s, or exponential window centred on s",
        "fraction of perturbations accepted",
    )
    .log_x()
    .line(sweep_line("fixed box ±s".into(), &fa, false))
    .line(sweep_line(exp_name, &ca, false))
    .save(&dir, "sweep_acceptance_vs_size")?;
    let fig_ratio = LineChart::new(
        format!(
            "Exponential mutation centred on {} px: RMSE vs rmax/rmin (mean of {} seeds, 95% band)",
            short(p.fixed_du),
            s.seeds
        ),
        "rmax / rmin (1 = a fixed radius)",
        "whole-image RMSE",
    )
    .log_log()
    .line(sweep_line("exponential".into(), &rr, true))
    .hline(fix.rmse.value, fix.label.clone())
    .hline(strat.rmse.value, "stratified")
    .save(&dir, "sweep_rmse_vs_ratio")?;
    let xy = |v: &[(f64, f64, f64, f64)]| v.iter().map(|x| (x.0, x.1)).collect::<Vec<_>>();
    report.series("fixed_rmse_vs_size", &xy(&fr));
    report.series("exponential_rmse_vs_size", &xy(&cr));
    report.series("exponential_rmse_vs_ratio", &xy(&rr));
    report.series("fixed_acceptance_vs_size", &xy(&fa));
    report.series("exponential_acceptance_vs_size", &xy(&ca));

    report.heading("Robustness to the choice of sizes");
    report.figures_side_by_side(&[
        (fig_size, "RMSE vs size: fixed box vs exponential".into()),
        (fig_acc, "acceptance vs size".into()),
        (fig_ratio, "exponential: RMSE vs rmax/rmin".into()),
    ]);
    let mut rows = Vec::new();
    for (what, v) in [
        ("fixed, s", &w.fixed),
        ("centred, s", &w.centred),
        ("ratio", &w.ratio),
    ] {
        for x in v {
            let mut cells = row(a.method(&x.key));
            cells.insert(0, format!("{what} = {}", short(x.at)));
            rows.push(cells);
        }
    }
    let mut h = vec!["sweep"];
    h.extend(HEADERS);
    report.table(&h, &rows);
    Ok(())
}
