//! The page: images at native size and zooms, error curves, slide 43's
//! studies, the regime map, the mechanism and the motion-following
//! perturbation.

use crate::image::draw::{self, mean_cell};
use crate::image::study::mean_luminance;
use crate::image::{MethodRuns, Region, height_for};
use metro::curve::vs_time;
use metro::error::Result;
use metro::experiment::RunOf;
use metro::image_mlt::{MechanismSummary, MotionField};
use metro::plot::{Corner, Line, LineChart, RatioMap, format_number as short};
use metro::render::Scene;
use metro::report::{Report, num};
use metro::stats::Estimate;
use metro::stats::interval::{self, ratio_of_means};

use super::mechanism::{per_chain, travel_frac, travel_px};
use super::{MotionBlur, box_label};

pub(super) fn page(run: &RunOf<MotionBlur>, report: &mut Report) -> Result<()> {
    let (p, m) = (&run.params, &run.measurements);
    let s = &p.setup;
    let dir = report.dir().to_path_buf();
    let filter = metro::image_mlt::filter_from_radius(s.filter_radius);
    let reference = m.reference_image.to_film(filter);
    let scene = Scene::default_motion_blur(s.width, s.height);
    let crop = draw::streak_crop(&scene);
    let zoom = draw::zoom_of(crop);
    let emax = s.error_map_max;
    let (strat, mlt) = (m.method("stratified"), m.method("metropolis"));
    let img =
        |x: &MethodRuns| -> Option<metro::render::Film> { x.image().map(|i| i.to_film(filter)) };

    // --- Images at native size.
    let mut shown = Vec::new();
    for x in &m.methods {
        let Some(f) = img(x) else { continue };
        let main = draw::png(&dir, &x.key, &f, s.exposure)?;
        let err = draw::error_png(&dir, &format!("error_{}", x.key), &f, &reference, emax)?;
        let dim = draw::png(&dir, &format!("{}_dim", x.key), &f, p.dim_exposure)?;
        let z = draw::zoom_png(&dir, &format!("{}_zoom", x.key), &f, s.exposure, crop, zoom)?;
        shown.push((x.key.clone(), main, err, dim, z));
    }
    let get = |key: &str| shown.iter().find(|x| x.0 == key).cloned();
    let img_ref = draw::png(&dir, "reference", &reference, s.exposure)?;
    let dim_ref = draw::png(&dir, "reference_dim", &reference, p.dim_exposure)?;
    let zoom_ref = draw::zoom_png(&dir, "reference_zoom", &reference, s.exposure, crop, zoom)?;

    // --- Curves: means over replicates with 95% bands.
    let threads = draw::time_axis(run.threads);
    let mut region_time = LineChart::new(
        format!(
            "RMSE by region vs run time (mean of {} seeds, 95% band)",
            s.seeds
        ),
        threads.clone(),
        "RMSE of pixel luminance in the region",
    )
    .log_log()
    .legend_at(Corner::UpperRight);
    for (x, name) in [(strat, "stratified"), (mlt, "Metropolis (slide 41)")] {
        for region in [Region::Bright, Region::Dim] {
            let curve = x.curve(region).mean();
            let line = Line::mean_vs_time(format!("{name} — {}", region.name()), &curve);
            region_time = region_time.line(if region == Region::Dim {
                line.dashed()
            } else {
                line
            });
            report.series(
                &format!(
                    "rmse_{}_vs_time:{}",
                    if region == Region::Dim {
                        "dim"
                    } else {
                        "bright"
                    },
                    x.key
                ),
                &vs_time(&curve),
            );
        }
    }
    let fig_region = region_time.save(&dir, "rmse_by_region_vs_time")?;
    let mut whole_time = draw::whole_rmse_vs_time(s.seeds, threads.clone());
    let mut bright_samples = LineChart::new(
        format!(
            "Bright-region RMSE vs camera samples (mean of {} seeds, 95% band)",
            s.seeds
        ),
        "camera samples (Metropolis: start-up included)",
        "RMSE of pixel luminance, bright streaks",
    )
    .log_log()
    .legend_at(Corner::LowerLeft);
    for x in &m.methods {
        let whole = x.curve(Region::Whole).mean();
        whole_time = whole_time.line(Line::mean_vs_time(&x.label, &whole));
        let bright = x.curve(Region::Bright).mean();
        bright_samples = bright_samples.line(Line::mean_vs_steps(&x.label, &bright));
        report.series(&format!("rmse_vs_time:{}", x.key), &vs_time(&whole));
        report.series(
            &format!("rmse_bright_vs_samples:{}", x.key),
            &metro::curve::vs_steps(&bright),
        );
    }
    let fig_whole = whole_time.save(&dir, "rmse_vs_time")?;
    let fig_samples = bright_samples.save(&dir, "rmse_bright_vs_samples")?;

    // --- The regime map.
    let widths = &p.regime_widths;
    let dts = &p.regime_dts;
    let cells: Vec<Vec<Option<Estimate>>> = dts
        .iter()
        .map(|&dt| {
            widths
                .iter()
                .map(|&w| m.cell_ratio("perturb", w, dt))
                .collect()
        })
        .collect();
    let mark = widths
        .iter()
        .position(|&w| w == s.width)
        .zip(dts.iter().position(|&d| d == p.dt))
        .map(|(c, r)| {
            (
                r,
                c,
                format!("slide 41's setting at {}×{}", s.width, s.height),
            )
        });
    let map = RatioMap {
        title: format!(
            "Bright-region MSE ratio Metropolis / stratified at {} spp, ±{} px step",
            s.spp,
            short(p.du)
        ),
        x_label: "film width in pixels (ball radius in pixels)".into(),
        y_label: "time step ± dt (fraction of the shutter)".into(),
        columns: widths
            .iter()
            .map(|&w| {
                let r = m.scale(w).map_or(f64::NAN, |x| x.ball_radius);
                format!("{w} ({} px)", short(r))
            })
            .collect(),
        rows: dts.iter().map(|&d| format!("±{}", short(d))).collect(),
        cells: cells.clone(),
        mark,
    };
    let fig_map = map.save(&dir, "regime_map")?;
    for (r, &dt) in dts.iter().enumerate() {
        let pts: Vec<(f64, f64)> = widths
            .iter()
            .zip(&cells[r])
            .filter_map(|(&w, e)| e.map(|e| (w as f64, e.value)))
            .collect();
        report.series(&format!("regime_bright_mse_ratio_vs_width:dt={dt}"), &pts);
    }
    let follow_pts: Vec<(f64, f64, f64, f64)> = dts
        .iter()
        .filter_map(|&dt| {
            m.cell_ratio("follow", s.width, dt)
                .map(|e| (dt, e.value, e.lo, e.hi))
        })
        .collect();
    let perturb_pts: Vec<(f64, f64, f64, f64)> = dts
        .iter()
        .filter_map(|&dt| {
            m.cell_ratio("perturb", s.width, dt)
                .map(|e| (dt, e.value, e.lo, e.hi))
        })
        .collect();
    report.series(
        "regime_follow_bright_mse_ratio_vs_dt",
        &follow_pts.iter().map(|x| (x.0, x.1)).collect::<Vec<_>>(),
    );
    report.series(
        "regime_perturb_bright_mse_ratio_vs_dt",
        &perturb_pts.iter().map(|x| (x.0, x.1)).collect::<Vec<_>>(),
    );
    let band = |v: &[(f64, f64, f64, f64)]| -> Vec<(f64, f64, f64)> {
        v.iter()
            .filter(|x| x.3.is_finite())
            .map(|x| (x.0, x.2.max(x.1 / 20.0), x.3))
            .collect()
    };
    let fig_follow = LineChart::new(
        format!(
            "Bright MSE ratio to stratified vs time step at {}×{} (95% band)",
            s.width, s.height
        ),
        "time step ± dt (fraction of the shutter)",
        "bright-region MSE, Metropolis / stratified",
    )
    .log_log()
    .line(
        Line::new(
            format!("slide 41's box, ±{} px", short(p.du)),
            perturb_pts.iter().map(|x| (x.0, x.1)).collect(),
        )
        .with_band(band(&perturb_pts))
        .markers(),
    )
    .line(
        Line::new(
            format!("following the motion, v·Δt ± {} px", short(p.follow_du)),
            follow_pts.iter().map(|x| (x.0, x.1)).collect(),
        )
        .with_band(band(&follow_pts))
        .markers(),
    )
    .hline(1.0, "ratio = 1 (stratified)")
    .save(&dir, "regime_follow_vs_dt")?;

    // Mechanism over the map: acceptance of the parts and travel.
    let mut parts_chart = LineChart::new(
        format!(
            "Slide 41's perturbation on the moving objects, ±{} px ±{} t (mean over chains, 95% band)",
            short(p.du),
            short(p.dt)
        ),
        "film width in pixels",
        "mean acceptance probability",
    )
    .legend_at(Corner::LowerRight);
    type Pick = fn(&MechanismSummary) -> f64;
    let picks: [(&str, Pick); 3] = [
        ("(u, v) part alone", |c| c.accept_uv),
        ("t part alone", |c| c.accept_t),
        ("both (slide 41's move)", |c| c.accept_both),
    ];
    for (name, f) in picks {
        let mut pts = Vec::new();
        let mut band = Vec::new();
        for &w in widths {
            if let Some(c) = m.cell("perturb", w, p.dt) {
                let e = interval::mean(&per_chain(&c.mechanism, f));
                pts.push((w as f64, e.value));
                band.push((w as f64, e.lo, e.hi));
            }
        }
        report.series(&format!("regime_acceptance_vs_width:{name}"), &pts);
        parts_chart = parts_chart.line(Line::new(name, pts).with_band(band).markers());
    }
    let fig_parts = parts_chart.save(&dir, "regime_acceptance_parts")?;

    // --- The page.
    let px = s.pixels();
    let info = &m.reference;
    report.text(&format!(
        "Scene `default_motion_blur` at {w}×{h}: five emissive balls (image radius ≈ {rad} px) moving at \
         different speeds and directions above a dim floor lit by a point light. Pixel filter {filter}. \
         Reference: stratified, {rs} spp, rendered as two independent halves; its own MSE (from the halves' \
         difference) is {rb} in the bright region and {rd} in the dim one, {rbf:.1}% of stratified's bright \
         MSE; it is taken out of every squared error below, since it is the same in every replicate of \
         every method and no interval over replicates could see it. **Same total number of samples** = {spp} spp-equivalent = \
         {n} camera samples for every method; Metropolis spends {su} of them per pixel on b̂ = ∫Y and \
         the start-up and the rest on {chains} chains (p_new = {pn}). Bright region (the moving balls' \
         streaks): {nb} pixels that a render of the balls alone lights above {th} or that a ball's image \
         sweeps over during the shutter, grown by the filter reach + 1 px; dim region: the other {nd} pixels with Y_ref > 0. Every method is run with {seeds} \
         independent seeds; tables show mean ± 95% (Student's t over seeds), MSE ratios are ratios of \
         arithmetic means with a jackknife-t interval on the log scale, equal-time verdicts use the efficiency \
         1/(MSE·t) fitted over the last decade of each curve (jackknife over seeds), and only where that \
         curve's slope is compatible with −1. Run time is \
         wall-clock on {threads} threads per render (the reference excluded); timings on a shared \
         machine vary from run to run. Images: exposure {ex} (radiance × {ex}, clamped, sRGB), \
         {ex2} for the dim views; error maps show |Y − Y_ref| from 0 (black) to ≥ {emax} (pale yellow); \
         all at the film's native size, zooms marked as such. The measured images are beside this page \
         as lossless EXR.",
        w = s.width,
        h = s.height,
        rad = num(m.scale(s.width).map_or(f64::NAN, |x| x.ball_radius)),
        filter = if s.filter_radius > 0.0 { format!("tent, radius {} px", s.filter_radius) } else { "box".into() },
        rs = s.reference_spp,
        rb = num(info.mse_bright),
        rd = num(info.mse_dim),
        rbf = 100.0 * info.mse_bright / metro::stats::mean(&strat.mse(Region::Bright)),
        spp = s.spp,
        n = s.spp as u64 * px,
        su = s.startup_spp,
        chains = s.chains,
        pn = s.p_new,
        nb = info.bright_pixels,
        nd = info.dim_pixels,
        th = s.bright_threshold,
        seeds = s.seeds,
        threads = run.threads,
        ex = s.exposure,
        ex2 = p.dim_exposure,
    ));
    report
        .heading("Slide 42: stratified (left) vs Metropolis (right), same total number of samples");
    let pair = |a: &str,
                b: &str,
                which: fn(&(String, String, String, String, String)) -> String,
                ca: String,
                cb: String|
     -> Vec<(String, String)> {
        let mut v = Vec::new();
        if let Some(x) = get(a) {
            v.push((which(&x), ca));
        }
        if let Some(x) = get(b) {
            v.push((which(&x), cb));
        }
        v
    };
    let films_of = |labelled: &[(&str, String)]| -> Vec<(String, metro::render::Film)> {
        labelled
            .iter()
            .filter_map(|(k, l)| Some((l.clone(), img(m.method(k))?)))
            .collect()
    };
    let (cs, cm) = (
        format!("stratified, {} spp", s.spp),
        format!(
            "Metropolis {}, {} spp-equivalent",
            box_label(p.du, p.dt),
            s.spp
        ),
    );
    draw::compared(
        report,
        "equal_samples",
        &format!("Slide 42: the same {} samples per pixel", s.spp),
        &films_of(&[("stratified", cs.clone()), ("metropolis", cm.clone())]),
        &reference,
        Some(format!("reference, {} spp", s.reference_spp)),
        (s.exposure, emax),
        (
            &[
                vec![(img_ref, format!("reference, {} spp", s.reference_spp))],
                pair(
                    "stratified",
                    "metropolis",
                    |x| x.1.clone(),
                    cs.clone(),
                    cm.clone(),
                ),
            ]
            .concat(),
            &pair("stratified", "metropolis", |x| x.2.clone(), cs, cm),
        ),
    )?;
    let zw = crop.2 * zoom as usize;
    let mut zooms = vec![(zoom_ref, draw::reference_zoom_caption(crop, zoom))];
    zooms.extend(pair(
        "stratified",
        "metropolis",
        |x| x.4.clone(),
        format!("stratified, zoom ×{zoom}"),
        format!("Metropolis, zoom ×{zoom}"),
    ));
    report.images_side_by_side(&zooms, zw);
    let mut dims = vec![(dim_ref, format!("reference, exposure {}", p.dim_exposure))];
    dims.extend(pair(
        "stratified",
        "metropolis",
        |x| x.3.clone(),
        format!("stratified, exposure {}", p.dim_exposure),
        format!("Metropolis, exposure {}", p.dim_exposure),
    ));
    report.text("The dim floor at a brighter exposure (Metropolis puts few samples there):");
    report.images_side_by_side(&dims, s.width);

    report.heading("Error against run time and samples");
    report.figures_side_by_side(&[
        (
            fig_region,
            "RMSE in the bright and dim regions vs run time".into(),
        ),
        (fig_whole, "whole-image RMSE vs run time".into()),
    ]);
    report.figure(&fig_samples, "bright-region RMSE vs camera samples");
    let mut rows = Vec::new();
    for x in &m.methods {
        let b = ratio_of_means(&x.mse(Region::Bright), &strat.mse(Region::Bright));
        let d = ratio_of_means(&x.mse(Region::Dim), &strat.mse(Region::Dim));
        rows.push(vec![
            x.label.clone(),
            mean_cell(&x.rmse(Region::Whole)),
            mean_cell(&x.rmse(Region::Bright)),
            mean_cell(&x.rmse(Region::Dim)),
            if x.key == "stratified" {
                "1".into()
            } else {
                b.show()
            },
            if x.key == "stratified" {
                "1".into()
            } else {
                d.show()
            },
            mean_cell(&x.acceptance(0)),
            mean_cell(&x.acceptance(1)),
            num(x.seconds()),
        ]);
        report.result(
            &x.key,
            serde_json::json!({
                "label": x.label,
                "rmse": interval::mean(&x.rmse(Region::Whole)),
                "rmse_bright": interval::mean(&x.rmse(Region::Bright)),
                "rmse_dim": interval::mean(&x.rmse(Region::Dim)),
                "bright_mse_ratio_vs_stratified": b,
                "dim_mse_ratio_vs_stratified": d,
                "acceptance_new": x.acceptance(0),
                "acceptance_local": x.acceptance(1),
                "seconds_median": x.seconds(),
                "b_hat": x.runs.iter().filter_map(|r| r.b_hat).collect::<Vec<f64>>(),
            }),
        );
    }
    report.table(
        &[
            "method",
            "RMSE whole",
            "RMSE bright",
            "RMSE dim",
            "bright MSE / stratified's",
            "dim MSE / stratified's",
            "acceptance: new",
            "acceptance: local",
            "run time (s, median)",
        ],
        &rows,
    );
    let totals: Vec<f64> = mlt
        .image()
        .iter()
        .map(|i| mean_luminance(i) / reference.mean_luminance() - 1.0)
        .collect();
    report.text(&format!(
        "At {} samples per pixel, mean ± 95% over {} seeds. The first replicate's Metropolis image total \
         differs from the reference's by {}.",
        s.spp,
        s.seeds,
        totals.first().map_or("—".into(), |t| format!("{:+.2}%", 100.0 * t))
    ));

    report.heading("Slide 43: parameter studies");
    let studies = |which: fn(&(String, String, String, String, String)) -> String,
                   err: bool|
     -> Vec<(String, String)> {
        ["big", "small"]
            .iter()
            .filter_map(|k| {
                let x = get(k)?;
                let label = m.method(k).label.clone();
                Some((
                    which(&x),
                    if err {
                        format!("|error| {label} (0 … {emax})")
                    } else {
                        label
                    },
                ))
            })
            .collect()
    };
    let labelled: Vec<(&str, String)> = ["big", "small"]
        .iter()
        .map(|&k| (k, m.method(k).label.clone()))
        .collect();
    draw::compared(
        report,
        "studies",
        "Slide 43: a large and a small step at the same samples",
        &films_of(&labelled),
        &reference,
        None,
        (s.exposure, emax),
        (
            &studies(|x| x.1.clone(), false),
            &studies(|x| x.2.clone(), true),
        ),
    )?;

    report.heading("Where slide 42 holds: the regime map");
    report.text(&format!(
        "Slide 41's step is ± {du} px whatever the film's size, while the balls' image radius grows with \
         the width: the step is large against a ball at a small film and small at a large one. Each cell \
         is the bright-region MSE ratio Metropolis (new sample + ± {du} px ± dt) / stratified at {spp} \
         samples per pixel, {n} seeds each (at the set-up's size, slide 41's own cell and stratified reuse the \
         main comparison's {seeds} seeds; Welch's t interval on ln MSE); blue < 1 (Metropolis better), \
         red > 1; the black line is ratio = 1, the outlined cell slide 41's setting at the set-up's size. \
         The motion-following sweep below uses the same cells' seeds.",
        du = short(p.du),
        spp = s.spp,
        n = p.regime_seeds,
        seeds = s.seeds
    ));
    report.figure(
        &fig_map,
        "regime map: bright MSE ratio over film width × time step",
    );
    let mut verdict = Vec::new();
    for (r, &dt) in dts.iter().enumerate() {
        let state = |e: &Option<Estimate>| match e {
            Some(e) if e.hi < 1.0 => "holds",
            Some(e) if e.lo > 1.0 => "fails",
            Some(_) => "unresolved",
            None => "—",
        };
        let line: Vec<String> = widths
            .iter()
            .zip(&cells[r])
            .map(|(w, e)| format!("{w}: {}", state(e)))
            .collect();
        verdict.push(format!("±{} t — {}", short(dt), line.join(", ")));
    }
    report.text(&format!(
        "**Where slide 42's bright-region claim holds** (ratio's 95% interval below 1), fails (above 1) or \
         is unresolved, by film width: {}.",
        verdict.join("; ")
    ));
    report.result(
        "regime",
        m.regime
            .iter()
            .filter(|c| c.strategy == "perturb")
            .map(|c| {
                serde_json::json!({
                    "width": c.width,
                    "dt": c.dt,
                    "du": p.du,
                    "ball_radius_px": m.scale(c.width).map(|x| x.ball_radius),
                    "bright_mse_ratio": m.cell_ratio("perturb", c.width, c.dt),
                })
            })
            .collect::<Vec<_>>(),
    );
    let mut rows = Vec::new();
    for &w in widths {
        let sc = m.scale(w);
        for &dt in dts {
            let Some(c) = m.cell("perturb", w, dt) else {
                continue;
            };
            rows.push(vec![
                format!("{w}×{}", height_for(w)),
                sc.map_or("—".into(), |x| num(x.ball_radius)),
                format!("±{} t", short(dt)),
                m.cell_ratio("perturb", w, dt)
                    .map_or("—".into(), |e| e.show()),
                mean_cell(&c.runs.acceptance(1)),
                mean_cell(&per_chain(&c.mechanism, |c| c.accept_uv)),
                mean_cell(&per_chain(&c.mechanism, |c| c.accept_t)),
                mean_cell(&travel_px(&c.mechanism)),
                sc.map_or("—".into(), |x| {
                    format!(
                        "{:.1}%",
                        100.0 * x.reference.mse_bright
                            / metro::stats::mean(&x.stratified.mse(Region::Bright))
                    )
                }),
            ]);
        }
    }
    report.table(
        &[
            "film",
            "ball radius (px)",
            "time step",
            "bright MSE ratio Metropolis / stratified",
            "acceptance of the perturbation",
            "(u, v) part alone, on balls",
            "t part alone, on balls",
            &format!("travel per {} steps (px, RMS)", p.travel_lag),
            "reference's share of stratified's bright MSE",
        ],
        &rows,
    );
    report.figures_side_by_side(&[
        (
            fig_parts,
            format!(
                "acceptance of slide 41's parts on the moving objects vs film width, ±{} t",
                short(p.dt)
            ),
        ),
        (
            fig_follow,
            "bright MSE ratio vs time step: slide 41's box vs following the motion".into(),
        ),
    ]);

    report.heading("Why: the mechanism at the set-up's size");
    let streaks: Vec<f64> = MotionField::of(&scene)
        .movers
        .iter()
        .map(|m| m.streak().0.hypot(m.streak().1))
        .collect();
    let fast = streaks.iter().copied().fold(0.0, f64::max);
    report.text(&format!(
        "A ball's bright set in (u, v, t) is a slanted tube: at a fixed t it is the ball's disc (mean radius \
         ≈ {rad} px here), and it moves along its streak, {slow}–{fast} px per shutter for these balls. Slide \
         41's box moves (u, v) by up to ± {du} px and t by up to ± {dt}, i.e. the fastest ball by only ≈ {slide} \
         px along its streak. Measured on chains of each perturbation alone (p_new = 0, {c} chains of {st} \
         steps started ∝ Y), on the moving balls: the mean acceptance probability of the probe box's (u, v) \
         part alone, its t part alone and both (slide 41's move), the chain's own acceptance, and the RMS \
         travel along the streak per {lag} steps (windows that start and end on the same ball).",
        rad = short(m.scale(s.width).map_or(f64::NAN, |x| x.ball_radius)),
        slow = short(streaks.iter().copied().fold(f64::INFINITY, f64::min)),
        fast = short(fast),
        du = short(p.du),
        dt = short(p.dt),
        slide = short(fast * p.dt),
        c = p.mechanism_chains,
        st = p.mechanism_steps,
        lag = p.travel_lag,
    ));
    let mut rows = Vec::new();
    for c in &m.mechanism {
        rows.push(vec![
            c.label.clone(),
            box_label(c.probe.0, c.probe.1),
            mean_cell(&per_chain(&c.chains, |x| x.accept_own)),
            mean_cell(&per_chain(&c.chains, |x| x.accept_uv)),
            mean_cell(&per_chain(&c.chains, |x| x.accept_t)),
            mean_cell(&per_chain(&c.chains, |x| x.accept_both)),
            mean_cell(&travel_px(&c.chains)),
            format!(
                "{}%",
                mean_cell(
                    &travel_frac(&c.chains)
                        .iter()
                        .map(|x| 100.0 * x)
                        .collect::<Vec<_>>()
                )
            ),
            format!(
                "{}/{}",
                c.chains.iter().map(|x| x.windows).sum::<u64>(),
                c.chains.iter().map(|x| x.windows_started).sum::<u64>()
            ),
        ]);
        report.result(
            &format!("mechanism_{}", c.key),
            serde_json::json!({
                "label": c.label,
                "probe": c.probe,
                "accept_own": interval::mean(&per_chain(&c.chains, |x| x.accept_own)),
                "accept_uv": interval::mean(&per_chain(&c.chains, |x| x.accept_uv)),
                "accept_t": interval::mean(&per_chain(&c.chains, |x| x.accept_t)),
                "accept_both": interval::mean(&per_chain(&c.chains, |x| x.accept_both)),
                "travel_px_rms": interval::mean(&travel_px(&c.chains)),
                "travel_streak_fraction_rms": interval::mean(&travel_frac(&c.chains)),
            }),
        );
    }
    report.table(
        &[
            "perturbation (alone)",
            "probe box",
            "its own acceptance on balls",
            "probe (u, v) part",
            "probe t part",
            "probe both",
            &format!("travel per {} steps (px)", p.travel_lag),
            "… of the streak's length",
            "windows counted / started on a ball",
        ],
        &rows,
    );

    report.heading("Beyond the lecture: following the motion");
    report.text(&format!(
        "The motion-following perturbation draws Δt within ± {fdt} and moves (u, v) by v(x)·Δt + ε, ε within \
         ± {fdu} px, where v(x) is the image velocity of the ball whose image covers (u, v) at time t (0 off the \
         balls, where it is slide 41's box with ± {fdt}). It slides along the tube instead of leaving it. It is \
         not symmetric — v(x) ≠ v(x') where a move enters or leaves a ball's image — so the chain uses its \
         transition density both ways (`metro::image_mlt::Follow`). Its images, at the same {spp} samples per \
         pixel as slide 41's:",
        fdt = short(p.follow_dt),
        fdu = short(p.follow_du),
        spp = s.spp
    ));
    let (c41, cf) = (
        format!("slide 41, {}", box_label(p.du, p.dt)),
        m.method("follow").label.clone(),
    );
    draw::compared(
        report,
        "follow",
        "Slide 41's box and the motion-following step at the same samples",
        &films_of(&[("metropolis", c41.clone()), ("follow", cf.clone())]),
        &reference,
        None,
        (s.exposure, emax),
        (
            &pair(
                "metropolis",
                "follow",
                |x| x.1.clone(),
                c41.clone(),
                cf.clone(),
            ),
            &pair("metropolis", "follow", |x| x.2.clone(), c41, cf),
        ),
    )?;
    report.images_side_by_side(
        &pair(
            "metropolis",
            "follow",
            |x| x.4.clone(),
            format!("slide 41, zoom ×{zoom}"),
            format!("following the motion, zoom ×{zoom}"),
        ),
        zw,
    );
    Ok(())
}
