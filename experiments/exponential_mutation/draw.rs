//! The page: slide 45's pair with zooms and error maps, error against run
//! time, and the robustness sweeps.

use crate::image::draw::{self, mean_cell};
use crate::image::{MethodRuns, Region};
use metro::curve::vs_time;
use metro::error::Result;
use metro::experiment::RunOf;
use metro::image_mlt::filter_from_radius;
use metro::plot::{Corner, Line, LineChart, format_number as short};
use metro::render::Scene;
use metro::report::{Report, num};
use metro::stats::interval::{self, ratio_of_means};

use super::ExponentialMutation;

pub(super) fn page(run: &RunOf<ExponentialMutation>, report: &mut Report) -> Result<()> {
    let (p, m) = (&run.params, &run.measurements);
    let s = &p.setup;
    let dir = report.dir().to_path_buf();
    let filter = filter_from_radius(s.filter_radius);
    let reference = m.reference_image.to_film(filter);
    let scene = Scene::default_motion_blur(s.width, s.height);
    let crop = draw::streak_crop(&scene);
    let zoom = draw::zoom_of(crop);
    let zw = crop.2 * zoom as usize;
    let emax = s.error_map_max;
    let (strat, fix, exp) = (
        m.method("stratified"),
        m.method("fixed"),
        m.method("exponential"),
    );

    // --- Slide 45's pair at native size, zooms and error maps.
    let mut main = Vec::new();
    let mut zooms = vec![(
        draw::zoom_png(&dir, "reference_zoom", &reference, s.exposure, crop, zoom)?,
        draw::reference_zoom_caption(crop, zoom),
    )];
    let mut errors = Vec::new();
    let mut films = Vec::new();
    for x in [fix, exp] {
        let Some(img) = x.image() else { continue };
        let f = img.to_film(filter);
        films.push((x.label.clone(), f.clone()));
        main.push((draw::png(&dir, &x.key, &f, s.exposure)?, x.label.clone()));
        zooms.push((
            draw::zoom_png(&dir, &format!("{}_zoom", x.key), &f, s.exposure, crop, zoom)?,
            format!("{}, zoom ×{zoom}", x.key),
        ));
        errors.push((
            draw::error_png(&dir, &format!("error_{}", x.key), &f, &reference, emax)?,
            format!("|error| {} (0 … {emax})", x.key),
        ));
    }
    let mut others = vec![(
        draw::png(&dir, "reference", &reference, s.exposure)?,
        format!("reference, {} spp", s.reference_spp),
    )];
    if let Some(img) = strat.image() {
        others.push((
            draw::png(&dir, "stratified", &img.to_film(filter), s.exposure)?,
            format!("stratified, {} spp", s.spp),
        ));
    }

    // --- Curves: means over replicates with 95% bands.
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
    for x in [strat, fix, exp] {
        let b = x.curve(Region::Bright).mean();
        let w = x.curve(Region::Whole).mean();
        bright = bright.line(Line::mean_vs_time(&x.label, &b));
        whole = whole.line(Line::mean_vs_time(&x.label, &w));
        report.series(&format!("rmse_bright_vs_time:{}", x.key), &vs_time(&b));
        report.series(&format!("rmse_vs_time:{}", x.key), &vs_time(&w));
    }
    let fig_bright = bright.save(&dir, "rmse_bright_vs_time")?;
    let fig_whole = whole.save(&dir, "rmse_vs_time")?;

    // --- Robustness: RMSE and acceptance against the size.
    let banded = |v: &[(f64, &MethodRuns)], f: &dyn Fn(&MethodRuns) -> Vec<f64>| {
        let pts: Vec<(f64, f64, f64, f64)> = v
            .iter()
            .map(|(x, r)| {
                let e = interval::mean(&f(r));
                (*x, e.value, e.lo, e.hi)
            })
            .collect();
        pts
    };
    let line = |name: String, pts: &[(f64, f64, f64, f64)], log: bool| {
        Line::new(name, pts.iter().map(|x| (x.0, x.1)).collect())
            .with_band(
                pts.iter()
                    .filter(|x| x.3.is_finite())
                    .map(|x| (x.0, if log { x.2.max(x.1 / 20.0) } else { x.2 }, x.3))
                    .collect(),
            )
            .markers()
    };
    let rmse = |x: &MethodRuns| x.rmse(Region::Whole);
    let acc = |x: &MethodRuns| x.acceptance(1);
    let fixed = m.sweep(&m.fixed_sweep);
    let centred = m.sweep(&m.centred_sweep);
    let ratios = m.sweep(&m.ratio_sweep);
    let (fr, cr, rr) = (
        banded(&fixed, &rmse),
        banded(&centred, &rmse),
        banded(&ratios, &rmse),
    );
    let (fa, ca) = (banded(&fixed, &acc), banded(&centred, &acc));
    let strat_rmse = metro::stats::mean(&rmse(strat));
    let fig_size = LineChart::new(
        format!(
            "Whole-image RMSE at {} spp-equivalent vs mutation size (mean of {} seeds, 95% band)",
            s.spp, s.seeds
        ),
        "size s (px): fixed ±s (time step on the slides' path), or exponential window centred on s",
        "whole-image RMSE",
    )
    .log_log()
    .line(line("fixed box ±s".into(), &fr, true))
    .line(line(
        format!("exponential, rmax/rmin = {}", short(p.centred_ratio)),
        &cr,
        true,
    ))
    .hline(strat_rmse, "stratified")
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
    .line(line("fixed box ±s".into(), &fa, false))
    .line(line(
        format!("exponential, rmax/rmin = {}", short(p.centred_ratio)),
        &ca,
        false,
    ))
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
    .line(line("exponential".into(), &rr, true))
    .hline(metro::stats::mean(&rmse(fix)), fix.label.clone())
    .hline(strat_rmse, "stratified")
    .save(&dir, "sweep_rmse_vs_ratio")?;
    let xy = |v: &[(f64, f64, f64, f64)]| v.iter().map(|x| (x.0, x.1)).collect::<Vec<_>>();
    report.series("fixed_rmse_vs_size", &xy(&fr));
    report.series("exponential_rmse_vs_size", &xy(&cr));
    report.series("exponential_rmse_vs_ratio", &xy(&rr));
    report.series("fixed_acceptance_vs_size", &xy(&fa));
    report.series("exponential_acceptance_vs_size", &xy(&ca));

    // --- The page.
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
    ));
    report.heading("Slide 45: slide 41's fixed box (left) vs the exponential mutation (right), same total number of samples");
    report.text(&format!(
        "The fixed box here is the configuration of motion-blur's Metropolis (± 8 px, ± 0.01 of the \
         shutter at the default set-up), but each experiment derives its replicates' seeds from its \
         own method names (`fixed #i` here, `metropolis #i` there), so the two are independent \
         replicates of one estimator, and their whole-image RMSEs (here {}; motion-blur's page gives \
         its own with its interval) differ by replicate noise alone.",
        mean_cell(&fix.rmse(Region::Whole))
    ));
    draw::compared(
        report,
        "slide45",
        &format!("Slide 45: the same {} samples per pixel", s.spp),
        &films,
        &reference,
        None,
        (s.exposure, emax),
        (&main, &errors),
    )?;
    report.images_side_by_side(&zooms, zw);
    report.images_side_by_side(&others, s.width);

    report.heading("Error against run time");
    report.figures_side_by_side(&[
        (fig_bright, "bright-region RMSE vs run time".into()),
        (fig_whole, "whole-image RMSE vs run time".into()),
    ]);
    let row = |x: &MethodRuns| -> Vec<String> {
        vec![
            x.label.clone(),
            mean_cell(&x.rmse(Region::Whole)),
            mean_cell(&x.rmse(Region::Bright)),
            mean_cell(&x.rmse(Region::Dim)),
            if x.key == "stratified" {
                "1".into()
            } else {
                ratio_of_means(&x.mse(Region::Bright), &strat.mse(Region::Bright)).show()
            },
            mean_cell(&x.acceptance(1)),
            num(x.seconds()),
        ]
    };
    let headers = [
        "method",
        "RMSE whole",
        "RMSE bright",
        "RMSE dim",
        "bright MSE / stratified's",
        "acceptance of the perturbation",
        "run time (s, median)",
    ];
    report.table(&headers, &[row(strat), row(fix), row(exp)]);
    for x in [strat, fix, exp] {
        report.result(
            &x.key,
            serde_json::json!({
                "label": x.label,
                "rmse": interval::mean(&x.rmse(Region::Whole)),
                "rmse_bright": interval::mean(&x.rmse(Region::Bright)),
                "rmse_dim": interval::mean(&x.rmse(Region::Dim)),
                "acceptance_local": x.acceptance(1),
                "seconds_median": x.seconds(),
            }),
        );
    }

    report.heading("Robustness to the choice of sizes");
    report.figures_side_by_side(&[
        (fig_size, "RMSE vs size: fixed box vs exponential".into()),
        (fig_acc, "acceptance vs size".into()),
        (fig_ratio, "exponential: RMSE vs rmax/rmin".into()),
    ]);
    let mut rows = Vec::new();
    for (what, v) in [
        ("fixed, s", &fixed),
        ("centred, s", &centred),
        ("ratio", &ratios),
    ] {
        for (x, r) in v {
            let mut cells = row(r);
            cells.insert(0, format!("{what} = {}", short(*x)));
            rows.push(cells);
        }
    }
    let mut h = vec!["sweep"];
    h.extend(headers);
    report.table(&h, &rows);
    report.result(
        "sweeps",
        serde_json::json!({
            "fixed": fixed.iter().map(|(x, r)| serde_json::json!({"size": x, "label": r.label, "rmse": interval::mean(&rmse(r)), "acceptance": interval::mean(&acc(r))})).collect::<Vec<_>>(),
            "centred": centred.iter().map(|(x, r)| serde_json::json!({"size": x, "label": r.label, "rmse": interval::mean(&rmse(r)), "acceptance": interval::mean(&acc(r))})).collect::<Vec<_>>(),
            "ratio": ratios.iter().map(|(x, r)| serde_json::json!({"ratio": x, "label": r.label, "rmse": interval::mean(&rmse(r))})).collect::<Vec<_>>(),
        }),
    );
    Ok(())
}
