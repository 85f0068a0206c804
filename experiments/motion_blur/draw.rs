//! The page, one function a section: how it was measured, slide 42's images
//! at native size and zooms, error curves and the methods' table, slide
//! 43's studies, the regime map, the mechanism and the motion-following
//! perturbation.

use crate::image::draw::{self, Frame, cell};
use crate::image::{Region, height_for};
use metro::curve::vs_time;
use metro::error::Result;
use metro::experiment::RunOf;
use metro::image_mlt::MotionField;
use metro::plot::{Corner, Line, LineChart, RatioMap, format_number as short};
use metro::render::Film;
use metro::report::{Report, num};
use metro::stats::Estimate;

use super::analysis::{Analysis, CellSummary};
use super::{MotionBlur, box_label};

type Run = RunOf<MotionBlur>;

pub(super) fn page(run: &Run, a: &Analysis, report: &mut Report) -> Result<()> {
    let frame = Frame::new(&run.params.setup, &run.measurements.reference_image);
    let images = Images::write(run, &frame, report)?;
    intro(run, a, report);
    slide42_images(run, &frame, &images, report)?;
    error_curves(run, a, report)?;
    methods_table(run, a, report);
    slide43_studies(run, &frame, &images, report)?;
    regime_map(run, a, report)?;
    regime_table(run, a, report);
    let fig_parts = regime_acceptance_parts(run, a, report)?;
    let fig_follow = regime_follow_vs_dt(run, a, report)?;
    report.figures_side_by_side(&[
        (
            fig_parts,
            format!(
                "acceptance of slide 41's parts on the moving objects vs film width, ±{} t",
                short(run.params.dt)
            ),
        ),
        (
            fig_follow,
            "bright MSE ratio vs time step: slide 41's box vs following the motion".into(),
        ),
    ]);
    mechanism(run, a, &frame, report);
    follow(run, &frame, &images, report)
}

/// The files of one method's first-replicate image.
#[derive(Clone)]
struct Shown {
    key: String,
    main: String,
    error: String,
    dim: String,
    zoom: String,
}

/// Every method's image at native size (at both exposures), its error map
/// and its zoom, and the reference's.
struct Images {
    methods: Vec<Shown>,
    reference: String,
    reference_dim: String,
    reference_zoom: String,
}

impl Images {
    fn write(run: &Run, frame: &Frame, report: &Report) -> Result<Images> {
        let (p, m) = (&run.params, &run.measurements);
        let s = &p.setup;
        let dir = report.dir();
        let (reference, crop, zoom) = (&frame.reference, frame.crop, frame.zoom);
        let mut methods = Vec::new();
        for x in &m.methods {
            let Some(img) = x.image() else { continue };
            let f = frame.film(img);
            methods.push(Shown {
                key: x.key.clone(),
                main: draw::png(dir, &x.key, &f, s.exposure)?,
                error: draw::error_png(
                    dir,
                    &format!("error_{}", x.key),
                    &f,
                    reference,
                    s.error_map_max,
                )?,
                dim: draw::png(dir, &format!("{}_dim", x.key), &f, p.dim_exposure)?,
                zoom: draw::zoom_png(dir, &format!("{}_zoom", x.key), &f, s.exposure, crop, zoom)?,
            });
        }
        Ok(Images {
            methods,
            reference: draw::png(dir, "reference", reference, s.exposure)?,
            reference_dim: draw::png(dir, "reference_dim", reference, p.dim_exposure)?,
            reference_zoom: draw::zoom_png(
                dir,
                "reference_zoom",
                reference,
                s.exposure,
                crop,
                zoom,
            )?,
        })
    }

    /// The files `which` of methods `a` and `b` with their captions, those
    /// that were drawn.
    fn pair(
        &self,
        (a, b): (&str, &str),
        which: fn(&Shown) -> String,
        (ca, cb): (String, String),
    ) -> Vec<(String, String)> {
        let get = |key: &str| self.methods.iter().find(|x| x.key == key);
        let mut v = Vec::new();
        if let Some(x) = get(a) {
            v.push((which(x), ca));
        }
        if let Some(x) = get(b) {
            v.push((which(x), cb));
        }
        v
    }
}

/// The first-replicate films of the methods `keys`, labelled.
fn films_of(run: &Run, frame: &Frame, labelled: &[(&str, String)]) -> Vec<(String, Film)> {
    labelled
        .iter()
        .filter_map(|(k, l)| Some((l.clone(), frame.film(run.measurements.method(k).image()?))))
        .collect()
}

fn intro(run: &Run, a: &Analysis, report: &mut Report) {
    let (p, m) = (&run.params, &run.measurements);
    let s = &p.setup;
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
        rad = num(a.scale(s.width).map_or(f64::NAN, |x| x.ball_radius_px)),
        filter = if s.filter_radius > 0.0 { format!("tent, radius {} px", s.filter_radius) } else { "box".into() },
        rs = s.reference_spp,
        rb = num(info.mse_bright),
        rd = num(info.mse_dim),
        rbf = a.reference_share_bright_percent,
        spp = s.spp,
        n = s.spp as u64 * s.pixels(),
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
        emax = s.error_map_max,
    ));
}

/// Slide 42's pair against the reference, their zooms, and the dim floor
/// at a brighter exposure.
fn slide42_images(run: &Run, frame: &Frame, images: &Images, report: &mut Report) -> Result<()> {
    let p = &run.params;
    let s = &p.setup;
    let (zoom, keys) = (frame.zoom, ("stratified", "metropolis"));
    report
        .heading("Slide 42: stratified (left) vs Metropolis (right), same total number of samples");
    let (cs, cm) = (
        format!("stratified, {} spp", s.spp),
        format!(
            "Metropolis {}, {} spp-equivalent",
            box_label(p.du, p.dt),
            s.spp
        ),
    );
    let ref_caption = format!("reference, {} spp", s.reference_spp);
    draw::compared(
        report,
        "equal_samples",
        &format!("Slide 42: the same {} samples per pixel", s.spp),
        &films_of(
            run,
            frame,
            &[("stratified", cs.clone()), ("metropolis", cm.clone())],
        ),
        &frame.reference,
        Some(ref_caption.clone()),
        (s.exposure, s.error_map_max),
        (
            &[
                vec![(images.reference.clone(), ref_caption)],
                images.pair(keys, |x| x.main.clone(), (cs.clone(), cm.clone())),
            ]
            .concat(),
            &images.pair(keys, |x| x.error.clone(), (cs, cm)),
        ),
    )?;
    let mut zooms = vec![(
        images.reference_zoom.clone(),
        draw::reference_zoom_caption(frame.crop, zoom),
    )];
    zooms.extend(images.pair(
        keys,
        |x| x.zoom.clone(),
        (
            format!("stratified, zoom ×{zoom}"),
            format!("Metropolis, zoom ×{zoom}"),
        ),
    ));
    report.images_side_by_side(&zooms, frame.zoom_width());
    let mut dims = vec![(
        images.reference_dim.clone(),
        format!("reference, exposure {}", p.dim_exposure),
    )];
    dims.extend(images.pair(
        keys,
        |x| x.dim.clone(),
        (
            format!("stratified, exposure {}", p.dim_exposure),
            format!("Metropolis, exposure {}", p.dim_exposure),
        ),
    ));
    report.text("The dim floor at a brighter exposure (Metropolis puts few samples there):");
    report.images_side_by_side(&dims, s.width);
    Ok(())
}

/// RMSE by region against run time, whole-image RMSE against run time,
/// and bright RMSE against samples.
fn error_curves(run: &Run, a: &Analysis, report: &mut Report) -> Result<()> {
    let s = &run.params.setup;
    let dir = report.dir().to_path_buf();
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
    for (key, name) in [
        ("stratified", "stratified"),
        ("metropolis", "Metropolis (slide 41)"),
    ] {
        let x = a.method(key);
        for (region, short_name) in [(Region::Bright, "bright"), (Region::Dim, "dim")] {
            let curve = x.curves.of(region);
            let line = Line::mean_vs_time(format!("{name} — {}", region.name()), curve);
            region_time = region_time.line(if region == Region::Dim {
                line.dashed()
            } else {
                line
            });
            report.series(
                &format!("rmse_{short_name}_vs_time:{}", x.key),
                &vs_time(curve),
            );
        }
    }
    let fig_region = region_time.save(&dir, "rmse_by_region_vs_time")?;
    let mut whole_time = draw::whole_rmse_vs_time(s.seeds, threads);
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
    for x in &a.methods {
        whole_time = whole_time.line(Line::mean_vs_time(&x.label, &x.curves.whole));
        bright_samples = bright_samples.line(Line::mean_vs_steps(&x.label, &x.curves.bright));
        report.series(
            &format!("rmse_vs_time:{}", x.key),
            &vs_time(&x.curves.whole),
        );
        report.series(
            &format!("rmse_bright_vs_samples:{}", x.key),
            &metro::curve::vs_steps(&x.curves.bright),
        );
    }
    let fig_whole = whole_time.save(&dir, "rmse_vs_time")?;
    let fig_samples = bright_samples.save(&dir, "rmse_bright_vs_samples")?;

    report.heading("Error against run time and samples");
    report.figures_side_by_side(&[
        (
            fig_region,
            "RMSE in the bright and dim regions vs run time".into(),
        ),
        (fig_whole, "whole-image RMSE vs run time".into()),
    ]);
    report.figure(&fig_samples, "bright-region RMSE vs camera samples");
    Ok(())
}

/// Every method's errors, MSE ratios, acceptance and run time at the same
/// samples.
fn methods_table(run: &Run, a: &Analysis, report: &mut Report) {
    let s = &run.params.setup;
    let one = |x: &crate::image::MethodSummary, e: &Estimate| {
        if x.key == "stratified" {
            "1".into()
        } else {
            e.show()
        }
    };
    let rows: Vec<Vec<String>> = a
        .methods
        .iter()
        .map(|x| {
            vec![
                x.label.clone(),
                cell(&x.rmse),
                cell(&x.rmse_bright),
                cell(&x.rmse_dim),
                one(x, &x.bright_mse_ratio_vs_stratified),
                one(x, &x.dim_mse_ratio_vs_stratified),
                cell(x.acceptance_new_mean.as_ref()),
                cell(x.acceptance_local_mean.as_ref()),
                num(x.seconds_median),
            ]
        })
        .collect();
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
    report.text(&format!(
        "At {} samples per pixel, mean ± 95% over {} seeds. The first replicate's Metropolis image total \
         differs from the reference's by {}.",
        s.spp,
        s.seeds,
        a.metropolis_total_offset
            .map_or("—".into(), |t| format!("{:+.2}%", 100.0 * t))
    ));
}

/// Slide 43's large and small steps at the same samples.
fn slide43_studies(run: &Run, frame: &Frame, images: &Images, report: &mut Report) -> Result<()> {
    let (s, m) = (&run.params.setup, &run.measurements);
    let emax = s.error_map_max;
    report.heading("Slide 43: parameter studies");
    let labelled: Vec<(&str, String)> = ["big", "small"]
        .iter()
        .map(|&k| (k, m.method(k).label.clone()))
        .collect();
    let studies = |which: fn(&Shown) -> String, err: bool| -> Vec<(String, String)> {
        labelled
            .iter()
            .filter_map(|(k, label)| {
                let x = images.methods.iter().find(|x| x.key == *k)?;
                Some((
                    which(x),
                    if err {
                        format!("|error| {label} (0 … {emax})")
                    } else {
                        label.clone()
                    },
                ))
            })
            .collect()
    };
    draw::compared(
        report,
        "studies",
        "Slide 43: a large and a small step at the same samples",
        &films_of(run, frame, &labelled),
        &frame.reference,
        None,
        (s.exposure, emax),
        (
            &studies(|x| x.main.clone(), false),
            &studies(|x| x.error.clone(), true),
        ),
    )
}

/// The regime map's cells, `cells[dt][width]`.
fn map_cells(run: &Run, a: &Analysis) -> Vec<Vec<Option<Estimate>>> {
    let p = &run.params;
    p.regime_dts
        .iter()
        .map(|&dt| {
            p.regime_widths
                .iter()
                .map(|&w| a.cell_ratio("perturb", w, dt))
                .collect()
        })
        .collect()
}

/// Slide 42's bright MSE ratio over film width × time step, and where it
/// holds.
fn regime_map(run: &Run, a: &Analysis, report: &mut Report) -> Result<()> {
    let p = &run.params;
    let s = &p.setup;
    let (widths, dts) = (&p.regime_widths, &p.regime_dts);
    let cells = map_cells(run, a);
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
                let r = a.scale(w).map_or(f64::NAN, |x| x.ball_radius_px);
                format!("{w} ({} px)", short(r))
            })
            .collect(),
        rows: dts.iter().map(|&d| format!("±{}", short(d))).collect(),
        cells: cells.clone(),
        mark,
    };
    let fig_map = map.save(report.dir(), "regime_map")?;
    for (r, &dt) in dts.iter().enumerate() {
        let pts: Vec<(f64, f64)> = widths
            .iter()
            .zip(&cells[r])
            .filter_map(|(&w, e)| e.map(|e| (w as f64, e.value)))
            .collect();
        report.series(&format!("regime_bright_mse_ratio_vs_width:dt={dt}"), &pts);
    }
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
    let state = |e: &Option<Estimate>| match e {
        Some(e) if e.hi < 1.0 => "holds",
        Some(e) if e.lo > 1.0 => "fails",
        Some(_) => "unresolved",
        None => "—",
    };
    let verdict: Vec<String> = dts
        .iter()
        .zip(&cells)
        .map(|(&dt, row)| {
            let line: Vec<String> = widths
                .iter()
                .zip(row)
                .map(|(w, e)| format!("{w}: {}", state(e)))
                .collect();
            format!("±{} t — {}", short(dt), line.join(", "))
        })
        .collect();
    report.text(&format!(
        "**Where slide 42's bright-region claim holds** (ratio's 95% interval below 1), fails (above 1) or \
         is unresolved, by film width: {}.",
        verdict.join("; ")
    ));
    Ok(())
}

/// Every cell of the map with its mechanism.
fn regime_table(run: &Run, a: &Analysis, report: &mut Report) {
    let p = &run.params;
    let mut rows = Vec::new();
    for &w in &p.regime_widths {
        let sc = a.scale(w);
        for &dt in &p.regime_dts {
            let Some(c) = a.cell("perturb", w, dt) else {
                continue;
            };
            rows.push(vec![
                format!("{w}×{}", height_for(w)),
                sc.map_or("—".into(), |x| num(x.ball_radius_px)),
                format!("±{} t", short(dt)),
                c.bright_mse_ratio.map_or("—".into(), |e| e.show()),
                cell(c.acceptance.as_ref()),
                cell(c.accept_uv.as_ref()),
                cell(c.accept_t.as_ref()),
                cell(c.travel_px_rms.as_ref()),
                sc.map_or("—".into(), |x| {
                    format!("{:.1}%", x.reference_share_bright_percent)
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
}

/// Acceptance of slide 41's parts on the moving objects against the film
/// width.
fn regime_acceptance_parts(run: &Run, a: &Analysis, report: &mut Report) -> Result<String> {
    let p = &run.params;
    let mut chart = LineChart::new(
        format!(
            "Slide 41's perturbation on the moving objects, ±{} px ±{} t (mean over chains, 95% band)",
            short(p.du),
            short(p.dt)
        ),
        "film width in pixels",
        "mean acceptance probability",
    )
    .legend_at(Corner::LowerRight);
    type Pick = fn(&CellSummary) -> Option<Estimate>;
    let picks: [(&str, Pick); 3] = [
        ("(u, v) part alone", |c| c.accept_uv),
        ("t part alone", |c| c.accept_t),
        ("both (slide 41's move)", |c| c.accept_both),
    ];
    for (name, f) in picks {
        let mut pts = Vec::new();
        let mut band = Vec::new();
        for &w in &p.regime_widths {
            if let Some(e) = a.cell("perturb", w, p.dt).and_then(f) {
                pts.push((w as f64, e.value));
                band.push((w as f64, e.lo, e.hi));
            }
        }
        report.series(&format!("regime_acceptance_vs_width:{name}"), &pts);
        chart = chart.line(Line::new(name, pts).with_band(band).markers());
    }
    chart.save(report.dir(), "regime_acceptance_parts")
}

/// Bright MSE ratio to stratified against the time step at the set-up's
/// size: slide 41's box and the motion-following step.
fn regime_follow_vs_dt(run: &Run, a: &Analysis, report: &mut Report) -> Result<String> {
    let p = &run.params;
    let s = &p.setup;
    let sweep = |strategy: &str| -> Vec<(f64, f64, f64, f64)> {
        p.regime_dts
            .iter()
            .filter_map(|&dt| {
                a.cell_ratio(strategy, s.width, dt)
                    .map(|e| (dt, e.value, e.lo, e.hi))
            })
            .collect()
    };
    let (follow_pts, perturb_pts) = (sweep("follow"), sweep("perturb"));
    let xy = |v: &[(f64, f64, f64, f64)]| v.iter().map(|x| (x.0, x.1)).collect::<Vec<_>>();
    report.series("regime_follow_bright_mse_ratio_vs_dt", &xy(&follow_pts));
    report.series("regime_perturb_bright_mse_ratio_vs_dt", &xy(&perturb_pts));
    let band = |v: &[(f64, f64, f64, f64)]| -> Vec<(f64, f64, f64)> {
        v.iter()
            .filter(|x| x.3.is_finite())
            .map(|x| (x.0, x.2.max(x.1 / 20.0), x.3))
            .collect()
    };
    LineChart::new(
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
            xy(&perturb_pts),
        )
        .with_band(band(&perturb_pts))
        .markers(),
    )
    .line(
        Line::new(
            format!("following the motion, v·Δt ± {} px", short(p.follow_du)),
            xy(&follow_pts),
        )
        .with_band(band(&follow_pts))
        .markers(),
    )
    .hline(1.0, "ratio = 1 (stratified)")
    .save(report.dir(), "regime_follow_vs_dt")
}

/// The tube in (u, v, t), and each perturbation's acceptance of the probe's
/// parts and travel along the streak.
fn mechanism(run: &Run, a: &Analysis, frame: &Frame, report: &mut Report) {
    let p = &run.params;
    let s = &p.setup;
    report.heading("Why: the mechanism at the set-up's size");
    let streaks: Vec<f64> = MotionField::of(&frame.scene)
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
        rad = short(a.scale(s.width).map_or(f64::NAN, |x| x.ball_radius_px)),
        slow = short(streaks.iter().copied().fold(f64::INFINITY, f64::min)),
        fast = short(fast),
        du = short(p.du),
        dt = short(p.dt),
        slide = short(fast * p.dt),
        c = p.mechanism_chains,
        st = p.mechanism_steps,
        lag = p.travel_lag,
    ));
    let rows: Vec<Vec<String>> = a
        .mechanism
        .iter()
        .map(|c| {
            vec![
                c.label.clone(),
                box_label(c.probe.0, c.probe.1),
                cell(c.accept_own.as_ref()),
                cell(c.accept_uv.as_ref()),
                cell(c.accept_t.as_ref()),
                cell(c.accept_both.as_ref()),
                cell(c.travel_px_rms.as_ref()),
                format!("{}%", cell(c.travel_streak_percent_rms.as_ref())),
                format!("{}/{}", c.windows, c.windows_started),
            ]
        })
        .collect();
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
}

/// Beyond the lecture: the motion-following perturbation's images beside
/// slide 41's.
fn follow(run: &Run, frame: &Frame, images: &Images, report: &mut Report) -> Result<()> {
    let p = &run.params;
    let s = &p.setup;
    let (zoom, keys) = (frame.zoom, ("metropolis", "follow"));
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
        run.measurements.method("follow").label.clone(),
    );
    draw::compared(
        report,
        "follow",
        "Slide 41's box and the motion-following step at the same samples",
        &films_of(
            run,
            frame,
            &[("metropolis", c41.clone()), ("follow", cf.clone())],
        ),
        &frame.reference,
        None,
        (s.exposure, s.error_map_max),
        (
            &images.pair(keys, |x| x.main.clone(), (c41.clone(), cf.clone())),
            &images.pair(keys, |x| x.error.clone(), (c41, cf)),
        ),
    )?;
    report.images_side_by_side(
        &images.pair(
            keys,
            |x| x.zoom.clone(),
            (
                format!("slide 41, zoom ×{zoom}"),
                format!("following the motion, zoom ×{zoom}"),
            ),
        ),
        frame.zoom_width(),
    );
    Ok(())
}
