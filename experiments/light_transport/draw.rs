//! The report: images at equal time and their error maps, error against run
//! time, the efficiency table, ergodicity, the scales and the sweeps.

use metro::curve::{ErrorPoint, Runs, vs_time};
use metro::error::{Error, Result};
use metro::experiment::RunOf;
use metro::plot::{Corner, Line, LineChart};
use metro::render::Film;
use metro::report::{Report, num, pm};
use metro::stats::Estimate;
use metro::stats::interval;
use metro::verdict::Claim;

use super::judge::{PRIMARY, Swept, clamped, corrected, gap_settings, ratio, resolution_settings};
use super::metrics::Metric;
use super::setting::{FILTER, Method, Scene, Setting, fmt_inverse};
use super::study::Study;
use super::{LightTransport, Measurements, Params, image_name};

/// Tone mapping of the images: the camera room's mean reference luminance
/// lands on photographic middle grey.
const MIDDLE_GREY: f64 = 0.18;

/// Runs whose error is the squared error (relative MSE), so their mean is
/// the mean relative MSE with its interval.
fn squared(runs: &Runs) -> Runs {
    Runs::new(
        runs.runs
            .iter()
            .map(|r| {
                r.iter()
                    .map(|p| ErrorPoint {
                        error: p.error * p.error,
                        ..*p
                    })
                    .collect()
            })
            .collect(),
    )
}

/// Median sampling time of a study's runs to their last checkpoint.
fn seconds(s: &Study) -> f64 {
    s.pixel.mean().last().map_or(f64::NAN, |p| p.seconds.0)
}

/// Seconds of replicate 0 to its last checkpoint (the image shown).
fn first_seconds(s: &Study) -> f64 {
    s.pixel
        .runs
        .first()
        .and_then(|r| r.last())
        .map_or(f64::NAN, |p| p.seconds.0)
}

fn work(p: &Params, method: Method) -> String {
    match method {
        Method::Pt => format!("{} samples per pixel", p.pt_spp),
        Method::Pssmlt { .. } => format!("{} mutations per pixel", num(p.mutations_per_pixel)),
    }
}

fn show_ci(e: &Estimate) -> String {
    format!("{} [{}, {}]", num(e.value), num(e.lo), num(e.hi))
}

fn film_of(m: &Measurements, name: &str) -> Result<Film> {
    m.image(name)
        .map(|i| i.to_film(FILTER))
        .ok_or_else(|| Error::failed(format!("light-transport: image {name} not measured")))
}

pub fn page(run: &RunOf<LightTransport>, _claims: &[Claim], report: &mut Report) -> Result<()> {
    let (p, m) = (&run.params, &run.measurements);
    let dir = report.dir().to_path_buf();
    let door = p.main(Scene::Door);
    let open = p.main(Scene::Open);

    let own_share = |s: Setting, metric: Metric| -> Option<f64> {
        let own = metric.of(&m.facts(s)?.own);
        let pt = m.study(s, Method::Pt)?;
        let raw = match metric {
            Metric::Whole => &pt.whole,
            Metric::Room => &pt.room,
            Metric::Pixel => &pt.pixel,
        };
        let e = raw.final_errors();
        Some(own / metro::stats::mean(&e.iter().map(|x| x * x).collect::<Vec<_>>()))
    };
    report.text(&format!(
        "Two rooms side by side, diffuse walls, one square area light. In `door` the light hangs in the next room and reaches the camera room only through the gap \
         of a door barely open (gap {gap} of a 0.4-wide door): almost every shadow ray from what the \
         camera sees is blocked, and a camera path finds light only if it passes the gap. In `open` \
         the light is on the camera room's ceiling. **Path tracing**: stratified per pixel, \
         next-event estimation at every vertex, Russian roulette. **PSSMLT** (slide 57): the state is \
         the point u of primary sample space the path tracer's path is a function of; a small step \
         moves every coordinate by ±s2·e^(−ln(s2/s1)ξ) (slide 44's exponential distribution, s1 = \
         1/{s1}, s2 = 1/{s2}), a large step (probability {pl}) draws u afresh; the target is the \
         luminance of the path's contribution, slide 15's expected values splat x and x′, \
         b̂ comes from {boot} uniform paths which also give slide 37's resampled start of each of \
         {chains} chains. This PSSMLT mutates path-traced camera paths: it is Kelemen et al.'s \
         method, not Veach's bidirectional MLT of the slides' images, and large steps carry no MIS \
         weights.\n\n\
         **Equal time.** One run is {spp} path-traced samples per pixel or {mpp} PSSMLT mutations per \
         pixel (chosen from the measured throughputs to take about as long, the bootstrap included); \
         each run is measured at {cp} checkpoints, each half the work of the next; {reps} replicates \
         per method at the slide's setting, {sreps} in the sweeps, replicates of the methods \
         interleaved. Run times are the sampling's wall-clock time on {threads} threads of a shared \
         machine (medians over replicates); timing is noisy while other jobs run, which the \
         intervals over replicates include. \"Better at equal time\" is the ratio of efficiencies \
         1/(MSE·t), each fitted over the last decade of its curve (`metro::curve::efficiency_ratio`, \
         jackknife-t over replicates).\n\n\
         **Errors** against a path-traced reference of {rspp} samples per pixel in two independent \
         halves; the halves measure the reference's own error (|h₁ − h₂|²/4), which is subtracted \
         from every squared error (at the slide's setting it is {own_door} of path tracing's final \
         per-pixel error on `door`, {own_open} on `open`). Three metrics, Y the luminance: \
         *per pixel* — mean over the camera room's pixels of (Y − Y_ref)²/(Y_ref² + ε²), ε = \
         {floor} × the room's mean, every pixel weighted alike (the usual relative MSE of rendering \
         comparisons): the slides compare images pixel by pixel across the room, so their verdict \
         is judged by it; *room* — Σ(Y − \
         Y_ref)²/ΣY_ref² over the pixels that see the camera room; *whole* — the same over the whole \
         image, where on `door` the brightest 1% of pixels (those that see the lit next room through \
         the gap) hold {share} of ΣY_ref².",
        gap = p.gap,
        s1 = fmt_inverse(p.s1),
        s2 = fmt_inverse(p.s2),
        pl = p.p_large,
        boot = p.bootstrap,
        chains = p.chains,
        spp = p.pt_spp,
        mpp = num(p.mutations_per_pixel),
        cp = p.checkpoints,
        reps = p.replicates,
        sreps = p.sweep_replicates,
        threads = run.threads,
        rspp = p.reference_spp,
        own_door = own_share(door, PRIMARY).map_or("?".into(), |x| format!("{}%", num(100.0 * x))),
        own_open = own_share(open, PRIMARY).map_or("?".into(), |x| format!("{}%", num(100.0 * x))),
        floor = p.pixel_floor,
        share = m
            .facts(door)
            .map_or("?".into(), |f| format!("{}%", num(100.0 * f.brightest_share))),
    ));

    // --- Images at equal time (slides 58–61).
    report.heading("Images at equal time (slides 58–61)");
    report.text(&format!(
        "The slides set bidirectional path tracing at 40 samples per pixel beside MLT at 250 \
         mutations per pixel (slides 58–59), and path tracing at 210 samples per pixel beside MLT at \
         100 mutations per pixel (slides 60–61), each pair at equal time, on Veach's door scene. \
         Here: path tracing at {} samples per pixel beside PSSMLT at {} mutations per pixel — the \
         same kind of pair at a much smaller budget.",
        p.pt_spp,
        num(p.mutations_per_pixel)
    ));
    for scene in [Scene::Door, Scene::Open] {
        let setting = p.main(scene);
        let Some(facts) = m.facts(setting) else {
            continue;
        };
        let exposure = MIDDLE_GREY / facts.room_mean_y;
        let reference = film_of(m, &image_name(scene, "reference"))?;
        let mut row = Vec::new();
        let f = format!("{}.png", image_name(scene, "reference"));
        save_png(&reference, &dir, &f, exposure)?;
        row.push((f, format!("reference, {} spp path tracing", facts.spp)));
        let mut maps = Vec::new();
        let emax = film_of(m, &image_name(scene, "pt"))
            .map(|pt| error_scale(&pt, &reference))
            .unwrap_or(facts.room_mean_y);
        for (what, method) in [("pt", Method::Pt), ("pssmlt", p.default_method())] {
            let Some(study) = m.study(setting, method) else {
                continue;
            };
            let film = film_of(m, &image_name(scene, what))?;
            let f = format!("{}.png", image_name(scene, what));
            save_png(&film, &dir, &f, exposure)?;
            let caption = format!(
                "{}, {} in {} s",
                if method == Method::Pt {
                    "path tracing"
                } else {
                    "PSSMLT"
                },
                work(p, method),
                num(first_seconds(study))
            );
            row.push((f, caption.clone()));
            let emap = format!("{}_error.png", image_name(scene, what));
            film.error_map(&reference)
                .save_png_false_colour(dir.join(&emap), emax)
                .map_err(|e| Error::failed(format!("{emap}: {e}")))?;
            maps.push((emap, format!("|Y − Y_ref|, {caption}")));
        }
        report.text(&format!(
            "**`{}`** ({}×{}, replicate 0 of each method; exposure: the camera room's mean \
             luminance at middle grey, brighter parts clipped). Error maps: |Y − Y_ref| from 0 \
             (black) to ≥ {} (pale yellow), the 99th percentile of path tracing's error, the same \
             scale for both; the reference's own noise is in them too.",
            scene.name(),
            setting.width,
            setting.height,
            num(emax)
        ));
        report.images_side_by_side(&row, setting.width);
        report.images_side_by_side(&maps, setting.width);
    }

    // --- Error against run time.
    report.heading("Error against run time");
    report.text(
        "Mean relative MSE over replicates with its 95% band (Student t), against the median \
         sampling time; PSSMLT's curve includes its bootstrap. The reference's own error is \
         subtracted.",
    );
    for scene in [Scene::Door, Scene::Open] {
        let setting = p.main(scene);
        let mut figs = Vec::new();
        for metric in Metric::ALL {
            let mut chart = LineChart::new(
                format!("{}: {}", setting.label(), metric.label()),
                "run time (s)",
                "relative MSE",
            )
            .log_log()
            .legend_at(Corner::LowerLeft);
            for method in [Method::Pt, p.default_method()] {
                let Some(s) = m.study(setting, method) else {
                    continue;
                };
                let mean = squared(&corrected(m, s, metric)).mean();
                let name = if method == Method::Pt {
                    "path tracing"
                } else {
                    "PSSMLT"
                };
                chart = chart.line(Line::mean_vs_time(name, &mean));
                report.series(
                    &format!(
                        "relative_mse_vs_time:{}:{}:{}",
                        scene.name(),
                        if method == Method::Pt { "pt" } else { "pssmlt" },
                        metric.key()
                    ),
                    &vs_time(&mean),
                );
            }
            let stem = format!("{}_{}_vs_time", scene.name(), metric.key());
            figs.push((chart.save(&dir, &stem)?, metric.label().to_string()));
        }
        report.figures_side_by_side(&figs);
    }

    // --- Efficiency table.
    report.heading("Efficiency at equal time");
    let mut rows = Vec::new();
    for scene in [Scene::Door, Scene::Open] {
        let setting = p.main(scene);
        let (Some(pt), Some(mlt)) = (
            m.study(setting, Method::Pt),
            m.study(setting, p.default_method()),
        ) else {
            continue;
        };
        for metric in Metric::ALL {
            let Some(r) = ratio(run, setting, metric) else {
                continue;
            };
            let slope = |s: &Study| corrected(m, s, metric).time_slope();
            let fin = |s: &Study| {
                let e: Vec<f64> = corrected(m, s, metric)
                    .final_errors()
                    .iter()
                    .map(|x| x * x)
                    .collect();
                let e = interval::mean(&e);
                pm(e.value, e.half_width())
            };
            rows.push(vec![
                scene.name().to_string(),
                metric.label().to_string(),
                fin(pt),
                fin(mlt),
                format!("{} / {}", num(seconds(pt)), num(seconds(mlt))),
                format!("{} / {}", num(slope(pt).value), num(slope(mlt).value)),
                show_ci(&r),
            ]);
            report.result(
                &format!("efficiency_ratio:{}:{}", scene.name(), metric.key()),
                r,
            );
        }
    }
    report.table(
        &[
            "scene",
            "metric",
            "path tracing, final relative MSE",
            "PSSMLT, final relative MSE",
            "median time PT / PSSMLT (s)",
            "slope of ln MSE vs ln t, PT / PSSMLT",
            "PSSMLT / PT efficiency [95%]",
        ],
        &rows,
    );
    if let (Some(pt), Some(mlt)) = (m.study(door, Method::Pt), m.study(door, p.default_method())) {
        let slope = |s: &Study| corrected(m, s, PRIMARY).time_slope();
        let (sp, sm) = (slope(pt), slope(mlt));
        report.text(&format!(
            "Efficiency 1/(MSE·t) is a constant only where MSE ∝ 1/t. Over the last decade of the \
             runs on `door` the per-pixel MSE of path tracing falls as t^{} [{}, {}], PSSMLT's as \
             t^{} [{}, {}] (jackknife over replicates): where PSSMLT's slope is steeper than −1 its \
             chains are still spreading over the image and its efficiency still rising when the runs \
             end, so these ratios describe runs of this length ({} spp); the slides' runs were longer \
             (210 samples per pixel), which this experiment does not reach.",
            num(sp.value),
            num(sp.lo),
            num(sp.hi),
            num(sm.value),
            num(sm.lo),
            num(sm.hi),
            p.pt_spp
        ));
    }
    let mut facts_rows = Vec::new();
    for scene in [Scene::Door, Scene::Open] {
        let setting = p.main(scene);
        let (Some(pt), Some(mlt), Some(f)) = (
            m.study(setting, Method::Pt),
            m.study(setting, p.default_method()),
            m.facts(setting),
        ) else {
            continue;
        };
        let px = setting.pixels() as f64;
        let rate = |s: &Study, per_pixel: f64| per_pixel * px / seconds(s);
        let b = interval::mean(&mlt.b);
        let b_rel_var = metro::stats::variance(&mlt.b) / (f.mean_y * f.mean_y);
        let whole_final = metro::stats::mean(
            &corrected(m, mlt, Metric::Whole)
                .final_errors()
                .iter()
                .map(|x| x * x)
                .collect::<Vec<_>>(),
        );
        let acc = |v: &[Option<f64>]| {
            let v: Vec<f64> = v.iter().flatten().copied().collect();
            if v.is_empty() {
                "–".to_string()
            } else {
                num(metro::stats::mean(&v))
            }
        };
        facts_rows.push(vec![
            scene.name().to_string(),
            num(rate(pt, p.pt_spp as f64)),
            num(rate(mlt, p.mutations_per_pixel)),
            format!("{} ({})", pm(b.value, b.half_width()), num(f.mean_y)),
            format!("{}%", num(100.0 * b_rel_var / whole_final)),
            acc(&mlt.accept_large),
            acc(&mlt.accept_small),
        ]);
    }
    report.table(
        &[
            "scene",
            "path tracing samples/s",
            "PSSMLT mutations/s (bootstrap time included)",
            "b̂ per pixel (reference mean Y)",
            "share of PSSMLT's whole-image MSE that is b̂'s variance",
            "large-step acceptance",
            "small-step acceptance",
        ],
        &facts_rows,
    );

    // --- Ergodicity.
    report.heading("Ergodicity: PSSMLT without large steps (slide 57)");
    if let (Some(f), Some(p0)) = (m.facts(door), m.study(door, p.no_large_steps())) {
        let exposure = MIDDLE_GREY / f.room_mean_y;
        let img = film_of(m, &image_name(Scene::Door, "pssmlt_p0"))?;
        let file = format!("{}.png", image_name(Scene::Door, "pssmlt_p0"));
        save_png(&img, &dir, &file, exposure)?;
        let mut row = vec![(
            format!("{}.png", image_name(Scene::Door, "reference")),
            "reference".to_string(),
        )];
        row.push((
            file,
            format!(
                "PSSMLT, p_large = 0, {} in {} s",
                work(p, p.no_large_steps()),
                num(first_seconds(p0))
            ),
        ));
        row.push((
            format!("{}.png", image_name(Scene::Door, "pssmlt")),
            format!("PSSMLT, p_large = {}", p.p_large),
        ));
        report.text(&format!(
            "Each chain starts at a light-carrying path of the bootstrap and, without large steps, \
             moves only by small steps: it explores the paths near its start and can cross a region \
             of zero contribution only by a step that lands on light again. The film is cut into \
             {} × {} tiles; {} of them are lit (reference luminance ≥ {} × the image mean). A run \
             misses a lit tile where its estimate is below {} × the reference's.",
            p.tile_columns,
            f.tiles / p.tile_columns,
            f.lit_tiles,
            p.lit_tile,
            p.missed_tile
        ));
        report.images_side_by_side(&row, door.width);
        let mut rows = Vec::new();
        for method in [Method::Pt, p.no_large_steps(), p.default_method()] {
            let Some(s) = m.study(door, method) else {
                continue;
            };
            let e = interval::mean(&s.missed);
            let pix = squared(&corrected(m, s, PRIMARY)).final_errors();
            let pix = interval::mean(&pix);
            rows.push(vec![
                method.label(),
                work(p, method),
                pm(e.value, e.half_width()),
                pm(pix.value, pix.half_width()),
            ]);
        }
        report.table(
            &[
                "method",
                "work",
                "fraction of lit tiles missed (mean ± 95%)",
                "per-pixel relative MSE (mean ± 95%)",
            ],
            &rows,
        );
    }

    // --- The scales the door verdict depends on.
    report.heading("Where the door verdict holds: film resolution and door gap");
    report.text(&format!(
        "The same work per pixel ({} spp against {} mutations per pixel) on `door` at other film \
         sizes (gap {}) and other gaps ({}×{}). A ratio above 1 means PSSMLT reaches a given error \
         sooner. The slide comparison's width and gap are marked.",
        p.pt_spp,
        num(p.mutations_per_pixel),
        p.gap,
        p.sweep_width,
        p.sweep_width * 3 / 4
    ));
    let scale_chart = |title: String,
                       x_label: &str,
                       settings: &[Setting],
                       x: &dyn Fn(&Setting) -> f64,
                       mark: (f64, &str),
                       key: &str,
                       corner: Corner,
                       report: &mut Report|
     -> Result<(String, Vec<Vec<String>>)> {
        let mut chart = LineChart::new(title, x_label, "PSSMLT / path tracing efficiency")
            .log_log()
            .hline(1.0, "equal efficiency")
            .legend_at(corner);
        let mut rows = Vec::new();
        let (mut ymin, mut ymax) = (f64::INFINITY, 0.0f64);
        for metric in Metric::ALL {
            let mut pts = Vec::new();
            let mut band = Vec::new();
            for s in settings {
                if let Some(r) = ratio(run, *s, metric) {
                    pts.push((x(s), r.value));
                    band.push((x(s), r.lo.max(r.value / 20.0), r.hi));
                    ymin = ymin.min(r.lo.max(r.value / 20.0));
                    ymax = ymax.max(r.hi);
                }
            }
            report.series(&format!("efficiency_ratio_vs_{key}:{}", metric.key()), &pts);
            chart = chart.line(Line::new(metric.label(), pts).with_band(band).markers());
        }
        for s in settings {
            let mut row = vec![s.label()];
            for metric in Metric::ALL {
                row.push(ratio(run, *s, metric).map_or("–".into(), |r| show_ci(&r)));
            }
            let boot = p.bootstrap as f64;
            row.push(format!(
                "{}%",
                num(100.0 * boot / (boot + p.mutations_per_pixel * s.pixels() as f64))
            ));
            rows.push(row);
        }
        if ymax > 0.0 {
            chart = chart.line(
                Line::new(
                    mark.1,
                    vec![(mark.0, ymin.min(1.0) * 0.9), (mark.0, ymax.max(1.0) * 1.1)],
                )
                .dashed(),
            );
        }
        Ok((chart.save(&dir, &format!("efficiency_vs_{key}"))?, rows))
    };
    let res = resolution_settings(p, m);
    let gaps = gap_settings(p, m);
    let (fig_res, rows_res) = scale_chart(
        format!("door, gap {}: efficiency ratio against film width", p.gap),
        "film width (pixels; height 3/4 of it)",
        &res,
        &|s| s.width as f64,
        (p.width as f64, "the slide comparison's width"),
        "width",
        Corner::LowerRight,
        report,
    )?;
    let (fig_gap, rows_gap) = scale_chart(
        format!(
            "door, {}×{}: efficiency ratio against door gap",
            p.sweep_width,
            p.sweep_width * 3 / 4
        ),
        "door gap (door width 0.4)",
        &gaps,
        &|s| s.gap,
        (p.gap, "the slide comparison's gap"),
        "gap",
        Corner::UpperRight,
        report,
    )?;
    report.figures_side_by_side(&[
        (fig_res, "against film resolution".into()),
        (fig_gap, "against door gap".into()),
    ]);
    let headers: Vec<String> = std::iter::once("setting".to_string())
        .chain(Metric::ALL.iter().map(|mt| format!("{} [95%]", mt.label())))
        .chain(std::iter::once(
            "PSSMLT's camera samples spent on its bootstrap".to_string(),
        ))
        .collect();
    let h: Vec<&str> = headers.iter().map(String::as_str).collect();
    let all_rows: Vec<Vec<String>> = rows_res.into_iter().chain(rows_gap).collect();
    report.table(&h, &all_rows);
    // Where the slides' door claim holds, by metric.
    let mut settings: Vec<Setting> = Vec::new();
    for s in res.iter().chain(&gaps) {
        if !settings.contains(s) {
            settings.push(*s);
        }
    }
    let mut rows = Vec::new();
    for metric in Metric::ALL {
        let mut by = [Vec::new(), Vec::new(), Vec::new()];
        for s in &settings {
            if let Some(r) = ratio(run, *s, metric) {
                let k = if r.lo > 1.0 {
                    0
                } else if r.hi < 1.0 {
                    1
                } else {
                    2
                };
                by[k].push(format!("{}×{} gap {}", s.width, s.height, s.gap));
            }
        }
        let list = |v: &Vec<String>| {
            if v.is_empty() {
                "–".to_string()
            } else {
                v.join(", ")
            }
        };
        rows.push(vec![
            metric.label().to_string(),
            list(&by[0]),
            list(&by[1]),
            list(&by[2]),
        ]);
    }
    report.text(
        "Where PSSMLT beats path tracing at equal time on `door` (the whole 95% interval of the \
         efficiency ratio above 1), where path tracing wins (below 1), and where the interval \
         straddles 1:",
    );
    report.table(
        &["metric", "PSSMLT wins", "path tracing wins", "undecided"],
        &rows,
    );

    // --- The sweeps.
    report.heading("The s2 and p_large sweeps (slides 43–44 and 57 in primary sample space)");
    report.text(&format!(
        "PSSMLT on {} at {} mutations per pixel, {} replicates per value: the per-pixel relative \
         MSE at equal work (left; its claim is judged from these), the efficiency ratio against \
         path tracing at equal time on the same setting (middle), and the fraction of lit tiles \
         the runs miss, as in the ergodicity study (right; at this film size a tile holds fewer \
         pixels, so sparse coverage counts as well as non-ergodicity).",
        p.sweep_setting().label(),
        num(p.mutations_per_pixel),
        p.sweep_replicates
    ));
    let pt_sweep = m.study(p.sweep_setting(), Method::Pt);
    for sw in Swept::BOTH {
        let (name, log_x) = (sw.name(), sw == Swept::S2);
        let studies = sw.studies(p, m);
        let (mut err_pts, mut err_band, mut eff_pts, mut eff_band) =
            (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        let (mut miss_pts, mut miss_band) = (Vec::new(), Vec::new());
        let mut rows = Vec::new();
        for (v, s) in &studies {
            let e = interval::mean(&squared(&corrected(m, s, PRIMARY)).final_errors());
            err_pts.push((*v, e.value));
            err_band.push((*v, e.lo.max(e.value / 20.0), e.hi));
            let r = pt_sweep.map(|pt| {
                metro::curve::efficiency_ratio(
                    &corrected(m, s, PRIMARY),
                    &corrected(m, pt, PRIMARY),
                )
            });
            if let Some(r) = r {
                eff_pts.push((*v, r.value));
                eff_band.push((*v, r.lo.max(r.value / 20.0), r.hi));
            }
            let missed = interval::mean(&s.missed);
            miss_pts.push((*v, missed.value));
            miss_band.push((*v, missed.lo.max(0.0), missed.hi.min(1.0)));
            let acc = |v: &[Option<f64>]| {
                let v: Vec<f64> = v.iter().flatten().copied().collect();
                if v.is_empty() {
                    "–".to_string()
                } else {
                    num(metro::stats::mean(&v))
                }
            };
            rows.push(vec![
                if name == "s2" {
                    format!("1/{}", fmt_inverse(*v))
                } else {
                    num(*v)
                },
                pm(e.value, e.half_width()),
                r.map_or("–".into(), |r| show_ci(&r)),
                pm(missed.value, missed.half_width()),
                acc(&s.accept_large),
                acc(&s.accept_small),
            ]);
        }
        report.series(&format!("{name}_sweep:pixel_relative_mse"), &err_pts);
        report.series(&format!("{name}_sweep:efficiency_ratio"), &eff_pts);
        let x_label = if name == "s2" {
            "s2, largest small step (unit-cube units, s1 = 1/1024)"
        } else {
            "p_large, probability of a large step"
        };
        let mut c1 = LineChart::new(
            format!("{name} sweep: per-pixel relative MSE at equal work"),
            x_label,
            "per-pixel relative MSE (mean, 95% band)",
        )
        .log_y()
        .line(Line::new("PSSMLT", err_pts).with_band(err_band).markers());
        let mut c2 = LineChart::new(
            format!("{name} sweep: PSSMLT / path tracing efficiency"),
            x_label,
            "efficiency ratio, per pixel (95% band)",
        )
        .log_y()
        .hline(1.0, "equal efficiency")
        .line(
            Line::new("PSSMLT / path tracing", eff_pts)
                .with_band(eff_band)
                .markers(),
        );
        report.series(&format!("{name}_sweep:lit_tiles_missed"), &miss_pts);
        let mut c3 = LineChart::new(
            format!("{name} sweep: regions missed at equal work"),
            x_label,
            "fraction of lit tiles missed (mean, 95% band)",
        )
        .line(Line::new("PSSMLT", miss_pts).with_band(miss_band).markers());
        if log_x {
            c1 = c1.log_x();
            c2 = c2.log_x();
            c3 = c3.log_x();
        }
        let f1 = c1.save(&dir, &format!("{name}_sweep_error"))?;
        let f2 = c2.save(&dir, &format!("{name}_sweep_efficiency"))?;
        let f3 = c3.save(&dir, &format!("{name}_sweep_missed"))?;
        report.figures_side_by_side(&[
            (f1, format!("{name}: error at equal work")),
            (f2, format!("{name}: efficiency against path tracing")),
            (f3, format!("{name}: regions missed")),
        ]);
        report.table(
            &[
                name,
                "per-pixel relative MSE (mean ± 95%)",
                "PSSMLT / PT efficiency [95%]",
                "fraction of lit tiles missed",
                "large-step acceptance",
                "small-step acceptance",
            ],
            &rows,
        );
    }

    // --- Bookkeeping of the reference correction.
    let mut notes = Vec::new();
    for s in &m.studies {
        for metric in Metric::ALL {
            let c = clamped(m, s, metric);
            if c > 0 {
                notes.push(format!(
                    "{} on {}, {}: {c} checkpoints",
                    s.method.label(),
                    s.setting.label(),
                    metric.key()
                ));
            }
        }
    }
    report.heading("References");
    let rows: Vec<Vec<String>> = m
        .references
        .iter()
        .map(|f| {
            vec![
                f.setting.label(),
                f.spp.to_string(),
                num(f.mean_y),
                num(f.room_mean_y),
                format!("{}%", num(100.0 * f.brightest_share)),
                num(f.own.pixel),
                num(f.own.room),
                num(f.own.whole),
            ]
        })
        .collect();
    report.table(
        &[
            "setting",
            "spp",
            "mean Y",
            "camera room's mean Y",
            "ΣY² in the brightest 1%",
            "own error, per pixel",
            "own error, room",
            "own error, whole",
        ],
        &rows,
    );
    report.text(&if notes.is_empty() {
        "The subtraction of the reference's own error never reached its floor (1% of the raw \
         squared error)."
            .to_string()
    } else {
        format!(
            "Where the reference was about as noisy as a run, the subtraction was floored at 1% \
             of the raw squared error: {}.",
            notes.join("; ")
        )
    });
    Ok(())
}

/// The 99th percentile of `|Y − Y_ref|` of `film`: the top of an error
/// map's colour scale, so that only the worst 1% of its pixels saturate.
fn error_scale(film: &Film, reference: &Film) -> f64 {
    let mut e: Vec<f64> = film
        .error_map(reference)
        .luminance_image()
        .into_iter()
        .filter(|v| v.is_finite())
        .collect();
    if e.is_empty() {
        return 1.0;
    }
    e.sort_by(f64::total_cmp);
    e[(e.len() * 99 / 100).min(e.len() - 1)].max(f64::MIN_POSITIVE)
}

fn save_png(film: &Film, dir: &std::path::Path, file: &str, exposure: f64) -> Result<()> {
    film.save_png(dir.join(file), exposure)
        .map_err(|e| Error::failed(format!("{file}: {e}")))
}
