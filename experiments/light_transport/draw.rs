//! The report: one function per section; `page` only lists them.

use metro::curve::{CurvePoint, Seconds, vs_time};
use metro::error::{Error, Result};
use metro::experiment::RunOf;
use metro::light::Spread;
use metro::plot::{
    Corner, ErrorMap, Line, LineChart, RatioMap, Strip, Tone, format_number as short,
};
use metro::render::Film;
use metro::report::{Report, num, pm};
use metro::stats::Estimate;

use super::analyse::{Analysis, StudySummary, Tables, spread};
use super::judge::{PRIMARY, map_rows, top_spp};
use super::metrics::Metric;
use super::setting::{FILTER, Method, Scene, Setting};
use super::{
    ERGODICITY_IMAGES, LightTransport, Measurements, Params, SEEN_IMAGES, SLIDE_IMAGES, image_name,
};

/// Tone mapping of the images: the camera room's mean luminance lands on
/// photographic middle grey.
const MIDDLE_GREY: f64 = 0.18;

type Run = RunOf<LightTransport>;

pub fn page(run: &Run, a: &Analysis, report: &mut Report) -> Result<()> {
    intro(run, report);
    slide_pair(run, a, report)?;
    regime_map(run, a, report)?;
    counterexample(run, a, report)?;
    film_size(run, a, report);
    open(run, a, report);
    ergodicity(run, a, report)?;
    settings_table(run, report);
    Ok(())
}

pub(crate) fn show_ci(e: &Estimate) -> String {
    format!("{} [{}, {}]", num(e.value), num(e.lo), num(e.hi))
}

fn film_of(m: &Measurements, name: &str) -> Result<Film> {
    m.image(name)
        .map(|i| i.to_film(FILTER))
        .ok_or_else(|| Error::failed(format!("light-transport: image {name} not measured")))
}

fn save_png(film: &Film, report: &Report, file: &str, exposure: f64) -> Result<()> {
    film.save_png(report.dir().join(file), exposure)
        .map_err(|e| Error::failed(format!("{file}: {e}")))
}

/// A spread's mean relative MSE at each checkpoint with its interval,
/// against the mean run time.
pub(crate) fn curve(s: &Spread) -> Vec<CurvePoint> {
    let all: Vec<usize> = (0..s.len()).collect();
    (0..s.steps.len())
        .map(|k| CurvePoint {
            steps: s.steps[k],
            seconds: Seconds(s.seconds_of(k, &all)),
            error: s.mse_at(k),
        })
        .collect()
}

pub(crate) fn last_seconds(s: &Spread) -> f64 {
    let all: Vec<usize> = (0..s.len()).collect();
    s.seconds_of(s.steps.len() - 1, &all)
}

fn mix(p: &Params, spp: usize) -> String {
    num(spp as f64 * p.mutations_per_spp)
}

fn intro(run: &Run, report: &mut Report) {
    let p = &run.params;
    let last = p.pt_spp.last().copied().unwrap_or(0);
    report.text(&format!(
        "**What is compared.** Kelemen et al.'s *primary sample space* MLT (PSSMLT, slides 55–57) \
         over **unidirectional path tracing** with next-event estimation, against that path tracer \
         itself. The state is the point u of [0,1)^D the path tracer's camera path is a function of; \
         a small step moves every coordinate by ±s2·e^(−ln(s2/s1)ξ) (slide 44's exponential \
         distribution, s1 = 1/{s1}, s2 = 1/{s2}), a large step (probability {pl}) draws u afresh; \
         the target is the luminance of the path's contribution, slide 15's expected values splat x \
         and x′, b̂ and slide 37's resampled start of each chain come from a bootstrap of {bpp} \
         uniform path(s) per pixel, and there is one chain per {ppc} pixels, so both grow with the \
         film. **This is not Veach's MLT**, whose images slides 58–61 show. Veach's MLT (slides \
         49–54) mutates paths in path space with *bidirectional* mutations (delete a subpath, \
         regenerate it, reconnect with a shadow ray: a mutation can change the path's length and \
         which vertices connect to the light and the camera), *lens* and *caustic perturbations* \
         (small moves of the camera or light end that keep a specular chain intact, and keep image \
         samples from clumping), and it rests on bidirectional path tracing, which connects light \
         subpaths to eye subpaths. PSSMLT can only perturb the random numbers of a camera path, so \
         a path through the gap must be found from the camera side, by path tracing's own \
         sampling; its large steps here carry no MIS weights. Bidirectional path tracing and \
         PSSMLT over it, on this door scene beside these two samplers (slides 58–59), are the \
         [bidirectional](../bidirectional/README.md) experiment's.\n\n\
         **The scene** (Veach's door, slides 60–61): two rooms, diffuse walls, one square area light \
         on the next room's ceiling; the door between them barely open (gap {gap} of a 0.4-wide \
         door); in the camera room a table and two blocks. The camera stands by the door wall and \
         looks across the room: it sees **only the camera room**, lit by light that came through the \
         gap, never the gap or the lit room behind it. The counterexample `door_seen` is the same \
         scene seen from the front wall, the gap and a sliver of the lit next room in view.\n\n\
         **Budgets.** The slide pair: path tracing to {last} samples per pixel, PSSMLT to {mpp} \
         mutations per pixel (the slides' 100 per 210), on a {w}×{h} film, {reps} replicates of each, \
         replicates of the methods interleaved; runs are measured at checkpoints of {spps:?} spp \
         (PSSMLT at {mix_ratio}× those). A PSSMLT mutation costs about as much as a path-traced \
         sample here, so PSSMLT's runs are the shorter ({time_share} of path tracing's time in the \
         slide pair, means over replicates): every comparison is of *efficiency*, \
         1/(MSE·t), from the measured sampling times on {threads} thread(s) (bootstrap included), \
         which is a statement about equal time where MSE ∝ 1/t (fitted slope of ln MSE against ln t \
         within −1 ± 0.25; otherwise the claim says so).\n\n\
         **Errors without a reference** (`metro::light::spread`). Both methods are unbiased, so each \
         one's MSE is its variance: from the n runs of a method, Û = Σ_(r≠s) Σ_j w_j (Y_rj − \
         Y_sj)² / (2n(n−1)) estimates Σ_j w_j Var Y_j without bias, with no reference to be noisy. \
         Û is a U-statistic of the runs, so its interval is the delete-one jackknife of Û itself \
         (each left-out run removed from every pair it is in), not of per-run errors. The weights \
         normalise by the **pooled mean** P of all runs of both methods (the same for both, so it \
         cancels in every ratio). **Primary metric:** the camera room's relative MSE, Σ_room Var Y / \
         Σ_room P². **Secondary:** the per-pixel relative MSE, mean over the room's pixels of Var \
         Y_j/(P_j² + ε²), ε = {floor} × the room's mean P, so that a pixel darker than a quarter of \
         the room's mean counts its error as an absolute one at that brightness. The camera room is \
         the pixels all of whose 2×2 sub-pixel rays see it (all of `door`'s pixels).",
        s1 = super::setting::fmt_inverse(p.s1),
        s2 = super::setting::fmt_inverse(p.s2),
        pl = p.p_large,
        bpp = num(p.bootstrap_per_pixel),
        ppc = num(p.pixels_per_chain),
        gap = p.gap,
        last = last,
        mpp = mix(p, last),
        w = p.slide().width,
        h = p.slide().height,
        reps = p.replicates,
        spps = p.pt_spp,
        mix_ratio = num(p.mutations_per_spp),
        threads = run.threads,
        floor = p.pixel_floor,
        time_share = match (
            spread(&run.measurements, p.slide(), Method::Pssmlt, PRIMARY),
            spread(&run.measurements, p.slide(), Method::Pt, PRIMARY),
        ) {
            (Some(a), Some(b)) => format!("{}%", num(100.0 * last_seconds(a) / last_seconds(b))),
            _ => "?".into(),
        },
    ));
}

/// Images of one setting at native size and their error maps with colour
/// bars, against the pooled reference of the runs not shown.
pub(crate) fn images_and_maps(
    m: &Measurements,
    t: &Tables,
    report: &mut Report,
    setting: Setting,
    prefix: &str,
    methods: &[Method],
) -> Result<()> {
    let Some(facts) = m.facts(setting) else {
        return Ok(());
    };
    let exposure = MIDDLE_GREY / facts.room_mean_y;
    let reference = film_of(m, &image_name(prefix, "reference"))?;
    let ref_file = format!("{}.png", image_name(prefix, "reference"));
    save_png(&reference, report, &ref_file, exposure)?;
    let n_ref = m
        .shown
        .iter()
        .find(|s| s.setting == setting)
        .map_or(0, |s| s.reference_runs);
    let mut row = vec![(
        ref_file,
        format!("reference: the mean of the {n_ref} runs not shown (not converged)"),
    )];
    let ry = reference.luminance_image();
    let rel = |film: &Film| -> Vec<f64> {
        film.luminance_image()
            .iter()
            .zip(&ry)
            .map(|(a, b)| (a - b).abs() / facts.room_mean_y)
            .collect()
    };
    // One colour scale for every map: the 99th percentile of path tracing's.
    let scale = film_of(m, &image_name(prefix, Method::Pt.key()))
        .map(|f| percentile99(&rel(&f)))
        .unwrap_or(1.0);
    let mut maps = Vec::new();
    let mut rows = Vec::new();
    let mut films = vec![(row[0].1.clone(), reference.clone())];
    let mut errors = Vec::new();
    for &method in methods {
        let (Some(shown), Ok(film)) = (
            m.shown(setting, method),
            film_of(m, &image_name(prefix, method.key())),
        ) else {
            continue;
        };
        let stem = image_name(prefix, method.key());
        save_png(&film, report, &format!("{stem}.png"), exposure)?;
        let study = m.study(setting, method);
        let work = study.map_or(String::new(), |s| match method.independent() {
            true => format!("{} spp", s.per_pixel.last().copied().unwrap_or(0.0)),
            false => format!(
                "{} mutations per pixel",
                num(s.per_pixel.last().copied().unwrap_or(0.0))
            ),
        });
        let caption = format!("{}, {work} in {} s", method.label(), num(shown.seconds.0));
        row.push((format!("{stem}.png"), caption.clone()));
        let file = format!("{stem}_error.png");
        let error = rel(&film);
        errors.push((
            caption.clone(),
            Film::grey(setting.width, setting.height, &error),
        ));
        ErrorMap {
            title: caption.clone(),
            width: setting.width,
            height: setting.height,
            values: error,
            max: scale,
            scale: 1,
            bar_label: "|Y − Y_ref|, × the room's mean luminance".into(),
        }
        .save(report.dir(), &format!("{stem}_error"))?;
        maps.push((file, format!("|Y − Y_ref| / room mean: {caption}")));
        films.push((caption, film));
        if method.unbiased() {
            let own = t.reference_error(setting);
            let var = t.spread(setting, method, PRIMARY).map(|s| s.final_mse);
            rows.push(vec![
                method.label().to_string(),
                num(shown.room),
                own.map_or("–".into(), |e| show_ci(&e)),
                own.map_or("–".into(), |e| num(shown.room - e.value)),
                var.map_or("–".into(), |e| show_ci(&e)),
            ]);
        }
    }
    report.text(&format!(
        "`{}` ({}×{}, replicate 0 of each method; exposure: the camera room's mean luminance at \
         middle grey, brighter parts clipped). Error maps: |Y − Y_ref| in units of the camera room's \
         mean luminance, one colour scale for all (its top, {}, is the 99th percentile of path \
         tracing's map); the reference's own noise is in them too (table below).",
        setting.scene.name(),
        setting.width,
        setting.height,
        num(scale)
    ));
    report.strip(
        &format!("{prefix}_images"),
        &Strip::new(
            format!(
                "{}: the reference and each method at the same time",
                setting.scene.name()
            ),
            &films,
            Tone::Exposure(exposure),
            "radiance (white at 1 / exposure)",
        ),
        &row,
    )?;
    report.strip(
        &format!("{prefix}_errors"),
        &Strip::new(
            format!(
                "{}: |Y − Y_ref| / the room's mean luminance",
                setting.scene.name()
            ),
            &errors,
            Tone::FalseColour(scale),
            "|Y − Y_ref| / room mean",
        ),
        &maps,
    )?;
    if !rows.is_empty() {
        report.table(
            &[
                "shown run",
                "room relative MSE against the reference",
                "the reference's own (estimated, 95%)",
                "the shown run's own, the difference",
                "the method's MSE from its spread (95%)",
            ],
            &rows,
        );
    }
    Ok(())
}

fn percentile99(v: &[f64]) -> f64 {
    let mut e: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
    if e.is_empty() {
        return 1.0;
    }
    e.sort_by(f64::total_cmp);
    e[(e.len() * 99 / 100).min(e.len() - 1)].max(f64::MIN_POSITIVE)
}

fn slide_pair(run: &Run, a: &Analysis, report: &mut Report) -> Result<()> {
    let (p, m) = (&run.params, &run.measurements);
    let slide = p.slide();
    let last = p.pt_spp.last().copied().unwrap_or(0);
    report.heading("The slide pair (slides 60–61)");
    report.text(&format!(
        "Slide 60 shows path tracing at 210 samples per pixel, slide 61 MLT at 100 mutations per \
         pixel in the same time, on Veach's door scene. Here: path tracing at {last} spp beside \
         PSSMLT at {} mutations per pixel.",
        mix(p, last)
    ));
    images_and_maps(
        &run.measurements,
        &a.tables,
        report,
        slide,
        SLIDE_IMAGES,
        &[Method::Pt, Method::Pssmlt],
    )?;

    let figs = time_charts(
        m,
        report,
        slide,
        SLIDE_IMAGES,
        &[Method::Pt, Method::Pssmlt],
        Method::label,
    )?;
    report.text(
        "Error against sampling time, each checkpoint's Û over the replicates with its jackknife \
         interval, at the mean time of the runs to that checkpoint (PSSMLT's includes its bootstrap).",
    );
    report.figures_side_by_side(&figs);

    let mut rows = Vec::new();
    for metric in Metric::ALL {
        let t = &a.tables;
        let (Some(pt), Some(ml), Some(spt), Some(sml), Some(f)) = (
            spread(m, slide, Method::Pt, metric),
            spread(m, slide, Method::Pssmlt, metric),
            t.spread(slide, Method::Pt, metric),
            t.spread(slide, Method::Pssmlt, metric),
            a.fitted(slide, metric),
        ) else {
            continue;
        };
        rows.push(vec![
            metric.label().to_string(),
            show_ci(&spt.final_mse),
            show_ci(&sml.final_mse),
            format!("{} / {}", num(last_seconds(pt)), num(last_seconds(ml))),
            format!(
                "{} / {}",
                show_ci(&spt.time_slope),
                show_ci(&sml.time_slope)
            ),
            show_ci(&f.ratio),
        ]);
    }
    report.table(
        &[
            "metric",
            "path tracing, final relative MSE",
            "PSSMLT, final relative MSE",
            "mean time PT / PSSMLT (s)",
            "slope of ln MSE vs ln t, PT / PSSMLT",
            "PSSMLT / PT efficiency, fitted [95%]",
        ],
        &rows,
    );
    if let Some(s) = a.tables.study(slide, Method::Pssmlt) {
        report.text(&pssmlt_facts(m, slide, s));
    }
    Ok(())
}

/// One chart per metric of the error of `methods` on `setting` against
/// sampling time (`{prefix}_{metric}_vs_time`), each curve's numbers saved
/// as a series; the charts with their captions.
pub(crate) fn time_charts(
    m: &Measurements,
    report: &mut Report,
    setting: Setting,
    prefix: &str,
    methods: &[Method],
    name: impl Fn(Method) -> &'static str,
) -> Result<Vec<(String, String)>> {
    let mut figs = Vec::new();
    for metric in Metric::ALL {
        let mut chart = LineChart::new(
            format!("{}: {}", setting.label(), metric.label()),
            "sampling time (s)",
            "relative MSE (mean, 95% band)",
        )
        .log_log()
        .legend_at(Corner::LowerLeft);
        for &method in methods {
            let Some(s) = spread(m, setting, method, metric) else {
                continue;
            };
            let c = curve(s);
            report.series(
                &format!(
                    "relative_mse_vs_time:{prefix}:{}:{}",
                    method.key(),
                    metric.key()
                ),
                &vs_time(&c),
            );
            chart = chart.line(Line::mean_vs_time(name(method), &c));
        }
        let stem = format!("{prefix}_{}_vs_time", metric.key());
        figs.push((chart.save(report.dir(), &stem)?, metric.label().to_string()));
    }
    Ok(figs)
}

/// b̂ against the pooled image, and the acceptances.
pub(crate) fn pssmlt_facts(m: &Measurements, setting: Setting, s: &StudySummary) -> String {
    let acc = |v: Option<f64>| v.map_or_else(|| "–".to_string(), num);
    let b = s.b;
    format!(
        "PSSMLT on {}: b̂ per pixel {} (the pooled image's mean luminance {}), {} bootstrap paths, \
         {} chains; acceptance of large steps {}, of small steps {}.",
        setting.label(),
        pm(b.value, b.half_width()),
        m.facts(setting).map_or("?".into(), |f| num(f.mean_y)),
        m.facts(setting).map_or(0, |f| f.bootstrap),
        m.facts(setting).map_or(0, |f| f.chains),
        acc(s.accept_large),
        acc(s.accept_small)
    )
}

fn regime_map(run: &Run, a: &Analysis, report: &mut Report) -> Result<()> {
    let (p, m) = (&run.params, &run.measurements);
    let top = top_spp(p);
    report.heading("The regime map: budget × door gap × what the camera sees");
    report.text(&format!(
        "Each cell is PSSMLT's efficiency over path tracing's, (MSE·t of path tracing)/(MSE·t of \
         PSSMLT) in the camera room's relative MSE, at one checkpoint of the same progressive runs \
         ({} replicates of each method per gap, {}×{} film): the column is path tracing's samples per \
         pixel, PSSMLT's mutations per pixel being {} × that (the slides' mix); PSSMLT's time \
         includes its bootstrap of {} path(s) per pixel, which is most of its time in the first \
         columns. Red: PSSMLT better; blue: path tracing better; the black line is ratio = 1 \
         (interpolated between cell centres). The outlined cell is the slide's: the door barely \
         open (gap {}), the largest budget ({} spp against {} mutations per pixel; the slides' is 210 \
         against 100, measured at 256 px in the slide pair above).",
        p.sweep_replicates,
        p.map_width,
        p.map_width * 3 / 4,
        num(p.mutations_per_spp),
        num(p.bootstrap_per_pixel),
        p.gap,
        top,
        mix(p, top),
    ));
    let mut spps = p.map_spp.clone();
    spps.sort();
    let mut figs = Vec::new();
    let mut table = Vec::new();
    for scene in [Scene::Door, Scene::DoorSeen] {
        let rows = map_rows(p, scene);
        let cells: Vec<Vec<Option<Estimate>>> = rows
            .iter()
            .map(|&s| spps.iter().map(|&k| a.cell(s, k)).collect())
            .collect();
        for (s, row) in rows.iter().zip(&cells) {
            let pts: Vec<(f64, f64)> = spps
                .iter()
                .zip(row)
                .filter_map(|(&k, e)| e.map(|e| (k as f64, e.value)))
                .collect();
            report.series(
                &format!(
                    "regime_efficiency_ratio_vs_spp:{}:gap={}",
                    scene.name(),
                    s.gap
                ),
                &pts,
            );
            let share = m.facts(*s).map_or(f64::NAN, |f| f.room_share);
            let mut line = vec![
                scene.view().to_string(),
                s.gap.to_string(),
                format!("{}%", num(100.0 * share)),
            ];
            line.extend(row.iter().map(|e| e.map_or("–".into(), |e| show_ci(&e))));
            table.push(line);
        }
        let mark = rows
            .iter()
            .position(|s| s.gap == p.gap)
            .zip(spps.iter().position(|&k| k == top))
            .map(|(r, c)| (r, c, "the slide's cell".to_string()));
        let map = RatioMap {
            title: format!(
                "{}: PSSMLT / path tracing efficiency, camera room ({})",
                scene.name(),
                scene.view()
            ),
            x_label: format!(
                "budget: path-traced spp (PSSMLT: {}× as many mutations per pixel)",
                short(p.mutations_per_spp)
            ),
            y_label: "door gap (door 0.4 wide)".into(),
            columns: spps.iter().map(|k| k.to_string()).collect(),
            rows: rows.iter().map(|s| short(s.gap)).collect(),
            cells,
            mark,
        };
        let stem = format!("regime_map_{}", scene.name());
        figs.push((
            map.save(report.dir(), &stem)?,
            format!("{}: {}", scene.name(), scene.view()),
        ));
    }
    for (f, caption) in &figs {
        report.figure(f, caption);
    }
    let mut headers = vec![
        "view".to_string(),
        "gap".to_string(),
        "camera room's share of ΣY".to_string(),
    ];
    headers.extend(spps.iter().map(|k| format!("{k} spp")));
    let h: Vec<&str> = headers.iter().map(String::as_str).collect();
    report.text(
        "The cells with their 95% intervals (jackknife-t over both methods' runs, log scale), and the \
         camera room's share of the image's ΣY: PSSMLT spends its mutations in proportion to \
         brightness, so that share of them lands in the camera room. With the gap hidden the share \
         is 100% at every gap, so the gap changes only how hard the room is to light.",
    );
    report.table(&h, &table);
    Ok(())
}

fn counterexample(run: &Run, a: &Analysis, report: &mut Report) -> Result<()> {
    let (p, m) = (&run.params, &run.measurements);
    let seen = p.map_setting(Scene::DoorSeen, p.gap);
    let hidden = p.map_setting(Scene::Door, p.gap);
    report.heading("The counterexample: the camera sees the lit gap");
    let share = |s: Setting| {
        m.facts(s)
            .map_or("?".into(), |f| format!("{}%", num(100.0 * f.room_share)))
    };
    let bright = m.facts(seen).map_or("?".into(), |f| {
        format!("{}%", num(100.0 * f.brightest_share))
    });
    report.text(&format!(
        "`door_seen` is the view of the previous report (issue 15), with the furniture: the camera at \
         the front wall sees the \
         doorway and, through the gap, a sliver of the lit next room. The brightest 1% of its pixels \
         hold {bright} of ΣY²; the camera room holds {} of ΣY (against {} with the gap hidden), so \
         only that share of PSSMLT's mutations improves the camera room, while path tracing spends \
         its samples evenly. Its images at the map's film and budget ({} spp against {} mutations per \
         pixel):",
        share(seen),
        share(hidden),
        top_spp(p),
        mix(p, top_spp(p))
    ));
    images_and_maps(
        &run.measurements,
        &a.tables,
        report,
        seen,
        SEEN_IMAGES,
        &[Method::Pt, Method::Pssmlt],
    )
}

fn film_size(run: &Run, a: &Analysis, report: &mut Report) {
    let (p, m) = (&run.params, &run.measurements);
    let (slide, hidden) = (p.slide(), p.map_setting(Scene::Door, p.gap));
    report.heading("Film size");
    let row = |s: Setting| {
        let f = m.facts(s);
        vec![
            format!("{}×{}", s.width, s.height),
            f.map_or("?".into(), |f| {
                format!(
                    "{} ({} pixels each)",
                    f.chains,
                    num(s.pixels() as f64 / f.chains as f64)
                )
            }),
            f.map_or("?".into(), |f| f.bootstrap.to_string()),
            f.map_or("?".into(), |f| {
                let work = p.film_spp as f64 * p.mutations_per_spp * s.pixels() as f64;
                format!(
                    "{}%",
                    num(100.0 * f.bootstrap as f64 / (f.bootstrap as f64 + work))
                )
            }),
            format!("{} px", num(p.s2 * s.width as f64)),
            a.cell(s, p.film_spp).map_or("–".into(), |e| show_ci(&e)),
        ]
    };
    report.text(&format!(
        "The slide pair's film against the map's, at the checkpoint both have ({} spp against {} \
         mutations per pixel), gap {} hidden. PSSMLT's chains and bootstrap grow with the pixel \
         count (one chain per {} pixels, rounded), so equal mutations per pixel are equal mutations \
         per chain too, to the rounding of the chain count. What does not scale \
         is the small step: s2 is fixed in primary-sample units, so on the larger film a small step \
         moves the film point over more pixels.",
        p.film_spp,
        mix(p, p.film_spp),
        p.gap,
        num(p.pixels_per_chain)
    ));
    report.table(
        &[
            "film",
            "chains",
            "bootstrap paths",
            "bootstrap's share of PSSMLT's camera samples",
            "s2 in pixels across",
            "PSSMLT / PT efficiency [95%]",
        ],
        &[row(hidden), row(slide)],
    );
}

fn open(run: &Run, a: &Analysis, report: &mut Report) {
    let (p, m) = (&run.params, &run.measurements);
    let open = p.open();
    report.heading("Path tracing's home ground: the light in the camera room");
    let rows: Vec<Vec<String>> = Metric::ALL
        .iter()
        .filter_map(|&mt| {
            let r = a.fitted(open, mt)?.ratio;
            let pt = spread(m, open, Method::Pt, mt)?;
            let ml = spread(m, open, Method::Pssmlt, mt)?;
            let t = &a.tables;
            Some(vec![
                mt.label().to_string(),
                show_ci(&t.spread(open, Method::Pt, mt)?.final_mse),
                show_ci(&t.spread(open, Method::Pssmlt, mt)?.final_mse),
                format!("{} / {}", num(last_seconds(pt)), num(last_seconds(ml))),
                show_ci(&r),
            ])
        })
        .collect();
    report.text(&format!(
        "`open`: the same rooms and camera as `door_seen`, the light on the camera room's ceiling out \
         of view, so every shadow ray from the visible walls succeeds; {}, runs to {} spp against {} \
         mutations per pixel.",
        open.label(),
        top_spp(p),
        mix(p, top_spp(p))
    ));
    report.table(
        &[
            "metric",
            "path tracing, final relative MSE",
            "PSSMLT, final relative MSE",
            "mean time PT / PSSMLT (s)",
            "PSSMLT / PT efficiency, fitted [95%]",
        ],
        &rows,
    );
}

fn ergodicity(run: &Run, a: &Analysis, report: &mut Report) -> Result<()> {
    let (p, m) = (&run.params, &run.measurements);
    let hidden = p.map_setting(Scene::Door, p.gap);
    report.heading("Ergodicity: PSSMLT without large steps (slide 57)");
    let Some(f) = m.facts(hidden) else {
        return Ok(());
    };
    report.text(&format!(
        "Each chain starts at a light-carrying path of the bootstrap and, without large steps, moves \
         only by small steps: it explores the paths near its start and can cross a region of zero \
         contribution only by a step that lands on light again. PSSMLT without large steps is \
         biased (what it misses, its spread cannot show), so it is judged by the regions it misses: \
         the film is cut into {} × {} tiles, {} of them lit (the pooled path-traced image ≥ {} × its \
         mean); a run misses a lit tile where its estimate is below {} × path tracing's. {} at {} \
         mutations per pixel.",
        p.tile_columns,
        f.tiles / p.tile_columns.max(1),
        f.lit_tiles,
        p.lit_tile,
        p.missed_tile,
        hidden.label(),
        mix(p, top_spp(p))
    ));
    let exposure = MIDDLE_GREY / f.room_mean_y;
    let mut row = Vec::new();
    let mut films = Vec::new();
    for (what, caption) in [
        (
            "reference",
            "reference: the pooled runs not shown".to_string(),
        ),
        (Method::Pt.key(), "path tracing".to_string()),
        (
            Method::Pssmlt.key(),
            format!("PSSMLT, p_large = {}", p.p_large),
        ),
        (
            Method::PssmltNoLarge.key(),
            "PSSMLT, p_large = 0".to_string(),
        ),
    ] {
        let name = image_name(ERGODICITY_IMAGES, what);
        if let Ok(film) = film_of(m, &name) {
            save_png(&film, report, &format!("{name}.png"), exposure)?;
            row.push((format!("{name}.png"), caption.clone()));
            films.push((caption, film));
        }
    }
    report.strip(
        &format!("{ERGODICITY_IMAGES}_images"),
        &Strip::new(
            format!(
                "{}: the pooled reference and one run of each method",
                hidden.scene.name()
            ),
            &films,
            Tone::Exposure(exposure),
            "radiance (white at 1 / exposure)",
        ),
        &row,
    )?;
    let mut rows = Vec::new();
    for method in [Method::Pt, Method::Pssmlt, Method::PssmltNoLarge] {
        let Some(s) = a.tables.study(hidden, method) else {
            continue;
        };
        let (e, r) = (s.missed, s.room_vs_pooled);
        rows.push(vec![
            method.label().to_string(),
            pm(e.value, e.half_width()),
            pm(r.value, r.half_width()),
        ]);
    }
    report.table(
        &[
            "method",
            "fraction of lit tiles missed (mean ± 95%)",
            "room relative MSE against the pooled image of PT and PSSMLT (mean ± 95%; includes the pooled image's own noise)",
        ],
        &rows,
    );
    Ok(())
}

fn settings_table(run: &Run, report: &mut Report) {
    let m = &run.measurements;
    report.heading("Settings");
    let rows: Vec<Vec<String>> = m
        .facts
        .iter()
        .map(|f| {
            vec![
                f.setting.label(),
                f.setting.scene.view().to_string(),
                f.pooled_runs.to_string(),
                format!("{} of {}", f.room_pixels, f.setting.pixels()),
                format!("{}%", num(100.0 * f.room_share)),
                format!("{}%", num(100.0 * f.brightest_share)),
                num(f.room_mean_y),
                num(f.eps),
                f.bootstrap.to_string(),
                f.chains.to_string(),
            ]
        })
        .collect();
    report.table(
        &[
            "setting",
            "view",
            "runs pooled",
            "camera-room pixels",
            "room's share of ΣY",
            "ΣY² in the brightest 1%",
            "room's mean Y",
            "ε",
            "PSSMLT bootstrap paths",
            "PSSMLT chains",
        ],
        &rows,
    );
}
