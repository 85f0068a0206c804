//! The report: one function per section; `page` only lists them.

use metro::error::Result;
use metro::experiment::RunOf;
use metro::plot::{Line, LineChart};
use metro::report::{Report, num};
use metro::stats::Estimate;

use crate::light_transport::analyse::{Tables, spread};
use crate::light_transport::draw::{
    images_and_maps, last_seconds, pssmlt_facts, show_ci, time_charts,
};
use crate::light_transport::metrics::Metric;
use crate::light_transport::{Method, Setting};

use super::analyse::{Analysis, ranked};
use super::judge::{PRIMARY, slides_budget};
use super::{Bidirectional, IMAGES, Params, SAMPLERS};

type Run = RunOf<Bidirectional>;

pub fn page(run: &Run, a: &Analysis, report: &mut Report) -> Result<()> {
    intro(run, report);
    slide_pair(run, a, report)?;
    four_samplers(run, a, report);
    film_size(run, a, report)?;
    gaps(run, a, report);
    Ok(())
}

/// The report's name of a sampler (the light-transport experiment's
/// "PSSMLT" is over path tracing).
fn name(m: Method) -> &'static str {
    match m {
        Method::Pssmlt => "PSSMLT over PT",
        Method::Pt => "path tracing",
        other => other.label(),
    }
}

fn mix(p: &Params, spp: usize) -> String {
    num(spp as f64 * p.mutations_per_spp)
}

fn intro(run: &Run, report: &mut Report) {
    let p = &run.params;
    let last = p.spp.last().copied().unwrap_or(0);
    report.text(&format!(
        "**What is compared.** *Bidirectional path tracing* (BDPT; Veach 1997, ch. 10; \
         `metro::light::bdpt`): each sample is a camera walk from the pinhole and a light walk from \
         the lamp, joined in every way — strategy (s, t) takes s light and t camera vertices: s = 0 \
         is the camera walk hitting the light, s = 1 next-event estimation, t = 1 the light walk's \
         vertex seen by the pinhole and splatted where it projects (light tracing); t = 0 is \
         impossible with a pinhole. Every contribution is weighted by the power heuristic over all \
         strategies that could have made the same path, so the weights of one path sum to 1 \
         (`tests/bdpt.rs` and the unit tests check this, each strategy alone, and two broken \
         variants). *PSSMLT over BDPT* is Kelemen et al.'s construction: the point u of primary \
         sample space drives both walks (two interleaved streams of coordinates), the target is \
         the luminance of the MIS-weighted sum of all strategies, and each state splats its camera \
         point and its light-tracing points with slide 15's expected values. Beside them: path \
         tracing with next-event estimation and PSSMLT over it, the light-transport experiment's \
         pair. All four trace the same paths (at most 16 interior diffuse vertices, Russian roulette \
         from the 4th), so they estimate the same image; s1 = 1/{}, s2 = 1/{}, p_large = {}, a \
         bootstrap of {} sample(s) per pixel for each Metropolis sampler, one chain per {} pixels.",
        crate::light_transport::setting::fmt_inverse(p.s1),
        crate::light_transport::setting::fmt_inverse(p.s2),
        num(p.p_large),
        num(p.bootstrap_per_pixel),
        num(p.pixels_per_chain)
    ));
    report.text(&format!(
        "**The scene** is the light-transport experiment's `door` (Veach's, slides 58–61): the \
         light in the next room, the door barely open (gap {} of a 0.4-wide door), the camera \
         seeing only the camera room. **Budgets.** Slides 58–59 show BDPT at 40 samples per pixel \
         and MLT at 250 mutations per pixel in the same time, because a mutation of Veach's MLT \
         costs a fraction of a bidirectional sample. Here a PSSMLT mutation traces a whole sample \
         of its sampler, so at the slides' counts ({last} spp against {} mutations per pixel, \
         {}×{}) the Metropolis runs take several times longer: every comparison is of \
         *efficiency*, 1/(MSE·t) from the measured sampling times (bootstrap included), each \
         fitted over the last decade of its runs, a statement about equal time where MSE ∝ 1/t \
         (the fitted slopes are in the tables; a claim off that regime says so). **Errors** are \
         measured without a reference, from the spread of {} independent runs of each sampler, in \
         the light-transport experiment's metrics: the camera room's relative MSE (primary) and \
         the per-pixel relative MSE with floor ε = {} × the room's mean (see \
         [light-transport](../light-transport/README.md)).",
        p.gap,
        mix(p, last),
        p.width,
        p.width * 3 / 4,
        p.replicates,
        num(p.pixel_floor)
    ));
    if !slides_budget(p) {
        report
            .text("*This run's budget is not the slides' 40 spp against 250 mutations per pixel.*");
    }
}

fn slide_pair(run: &Run, a: &Analysis, report: &mut Report) -> Result<()> {
    let (p, m) = (&run.params, &run.measurements);
    let slide = p.slide();
    let last = p.spp.last().copied().unwrap_or(0);
    report.heading("The slide pair (slides 58–59) and the four samplers' images");
    report.text(&format!(
        "Slide 58 shows BDPT at 40 samples per pixel, slide 59 MLT at 250 mutations per pixel in \
         the same time. Here: BDPT at {last} spp and PSSMLT over BDPT at {} mutations per pixel, \
         with path tracing at {last} spp and PSSMLT over it at {} mutations per pixel beside them \
         (the times differ: see the efficiencies below).",
        mix(p, last),
        mix(p, last)
    ));
    images_and_maps(m, &a.tables, report, slide, IMAGES, &SAMPLERS)?;
    if let Some(f) = m.facts(slide) {
        report.text(&format!(
            "Where the metric's weight lies: the camera room is all of `door`'s {} pixels, and \
             its brightest 1% hold {}% of ΣY² of the pooled image, so the room's relative MSE is \
             not a few pixels' (the per-pixel metric, which weights every pixel alike, is \
             judged beside it).",
            f.room_pixels,
            num(100.0 * f.brightest_share)
        ));
    }

    let figs = time_charts(m, report, slide, IMAGES, &SAMPLERS, name)?;
    report.text(
        "Error against sampling time, each checkpoint's Û over the replicates with its jackknife \
         interval, at the mean time of the runs to that checkpoint (the Metropolis samplers' \
         includes their bootstrap).",
    );
    report.figures_side_by_side(&figs);
    Ok(())
}

/// Each sampler's final error, time, slope and efficiency over path
/// tracing's and BDPT's, and which one wins.
fn four_samplers(run: &Run, a: &Analysis, report: &mut Report) {
    let (p, m, t) = (&run.params, &run.measurements, &a.tables);
    let slide = p.slide();
    report.heading("The four samplers at the slides' budget");
    for metric in Metric::ALL {
        let mut rows = Vec::new();
        for method in SAMPLERS {
            let (Some(s), Some(summary)) = (
                spread(m, slide, method, metric),
                t.spread(slide, method, metric),
            ) else {
                continue;
            };
            let over = |b| {
                if b == method {
                    return "1 (itself)".to_string();
                }
                t.ratio(slide, (method, b), metric)
                    .map_or("–".into(), |e: Estimate| show_ci(&e))
            };
            let work = m
                .study(slide, method)
                .and_then(|st| st.per_pixel.last().copied())
                .unwrap_or(0.0);
            rows.push(vec![
                name(method).to_string(),
                if method.independent() {
                    format!("{} spp", num(work))
                } else {
                    format!("{} mutations/px", num(work))
                },
                show_ci(&summary.final_mse),
                num(last_seconds(s)),
                show_ci(&summary.time_slope),
                over(Method::Pt),
                over(Method::Bdpt),
            ]);
        }
        report.text(&format!("**{}**, {}:", metric.label(), slide.label()));
        report.table(
            &[
                "sampler",
                "work",
                "final relative MSE [95%]",
                "mean time (s)",
                "slope of ln MSE vs ln t",
                "efficiency over path tracing [95%]",
                "efficiency over BDPT [95%]",
            ],
            &rows,
        );
    }
    // Who wins: the sampler of highest efficiency, and how surely.
    let order = ranked(t, slide);
    if let [(best, _), (second, _), ..] = order[..]
        && let Some(r) = t.ratio(slide, (best, second), PRIMARY)
    {
        let sure = if r.lo > 1.0 {
            "its whole 95% interval above 1"
        } else {
            "but the interval reaches 1: not settled by these runs"
        };
        report.text(&format!(
            "**Where each sampler wins.** In the camera room's relative MSE the most efficient \
             here is {}, ahead of {} by {} ({sure}). The order, by efficiency over path \
             tracing: {}.",
            name(best),
            name(second),
            show_ci(&r),
            order
                .iter()
                .map(|(a, e)| format!("{} {}", name(*a), num(*e)))
                .collect::<Vec<_>>()
                .join(" > ")
        ));
    }
    for method in [Method::Pssmlt, Method::PssmltBdpt] {
        if let Some(s) = t.study(slide, method) {
            report.text(&format!("{} — {}", name(method), pssmlt_facts(m, slide, s)));
        }
    }
}

/// BDPT against PSSMLT over BDPT as the film grows, at one equal budget.
fn film_size(run: &Run, a: &Analysis, report: &mut Report) -> Result<()> {
    let (p, m, t) = (&run.params, &run.measurements, &a.tables);
    let rows = p.film_rows();
    if rows.is_empty() {
        return Ok(());
    }
    let last = p.film_spp.last().copied().unwrap_or(0);
    report.heading("Film size");
    report.text(&format!(
        "The pair again on films from {} to {} pixels wide (the slides' are about 400), gap {}, \
         each to {last} spp against {} mutations per pixel (about equal time: a mutation traces \
         one bidirectional sample), {} replicates each. PSSMLT's chains and bootstrap grow with \
         the pixel count, so equal mutations per pixel are equal mutations per chain; what does \
         not scale is the small step, s2 = 1/{} of the unit square of film coordinates, which \
         moves the film point over more pixels on a larger film.",
        rows[0].width,
        rows[rows.len() - 1].width,
        p.gap,
        num(last as f64 * p.film_mix),
        p.replicates,
        crate::light_transport::setting::fmt_inverse(p.s2)
    ));
    let mut table = Vec::new();
    let (mut points, mut band) = (Vec::new(), Vec::new());
    for s in &rows {
        let (Some(b), Some(ml), Some(sb), Some(sml), Some(r)) = (
            spread(m, *s, Method::Bdpt, PRIMARY),
            spread(m, *s, Method::PssmltBdpt, PRIMARY),
            t.spread(*s, Method::Bdpt, PRIMARY),
            t.spread(*s, Method::PssmltBdpt, PRIMARY),
            t.ratio(*s, (Method::PssmltBdpt, Method::Bdpt), PRIMARY),
        ) else {
            continue;
        };
        let chains = m.facts(*s).map_or(0, |f| f.chains);
        table.push(vec![
            format!("{}×{}", s.width, s.height),
            chains.to_string(),
            format!("{} px", num(s.width as f64 * p.s2)),
            show_ci(&sb.final_mse),
            show_ci(&sml.final_mse),
            format!("{} / {}", num(last_seconds(b)), num(last_seconds(ml))),
            show_ci(&r),
        ]);
        points.push((s.width as f64, r.value));
        band.push((s.width as f64, r.lo, r.hi));
    }
    report.table(
        &[
            "film",
            "chains",
            "s2 across the film",
            "BDPT, final relative MSE",
            "PSSMLT over BDPT, final relative MSE",
            "mean time BDPT / PSSMLT over BDPT (s)",
            "PSSMLT over BDPT / BDPT efficiency [95%]",
        ],
        &table,
    );
    // Where the slides' claim holds: each film's verdict from its interval.
    let verdicts: Vec<String> = rows
        .iter()
        .filter_map(|s| {
            let r = t.ratio(*s, (Method::PssmltBdpt, Method::Bdpt), PRIMARY)?;
            let v = if r.lo > 1.0 {
                "PSSMLT over BDPT wins"
            } else if r.hi < 1.0 {
                "BDPT wins"
            } else {
                "not settled"
            };
            Some(format!("{} px wide: {v}", s.width))
        })
        .collect();
    if !verdicts.is_empty() {
        report.text(&format!(
            "**Where the slides' claim holds** (the whole 95% interval of the efficiency ratio on \
             one side of 1): {}.",
            verdicts.join("; ")
        ));
    }
    if points.len() >= 2 {
        report.series("efficiency_ratio_vs_width", &points);
        let chart = LineChart::new(
            format!("PSSMLT over BDPT / BDPT on door, gap {}", p.gap),
            "film width (pixels)",
            "efficiency ratio (95% band)",
        )
        .log_y()
        .hline(1.0, "equal efficiency")
        .line(
            Line::new("PSSMLT over BDPT / BDPT", points)
                .with_band(band)
                .markers(),
        );
        let file = chart.save(report.dir(), "film_size")?;
        report.figure(&file, "efficiency ratio against film width");
    }
    Ok(())
}

/// The four samplers across the door's gap.
fn gaps(run: &Run, a: &Analysis, report: &mut Report) {
    let (p, t) = (&run.params, &a.tables);
    let rows: Vec<Setting> = p.gap_rows();
    if rows.is_empty() {
        return;
    }
    report.heading("Across the door's gap");
    let last = p.gap_spp.last().copied().unwrap_or(0);
    report.text(&format!(
        "The same four samplers on a {}×{} film to {last} spp (the Metropolis samplers to {} \
         mutations per pixel), {} replicates each, at every gap: efficiency over path tracing in \
         the camera room's relative MSE, fitted over each run's last decade.",
        rows[0].width,
        rows[0].height,
        mix(p, last),
        p.replicates
    ));
    let mut table = Vec::new();
    for s in &rows {
        let mut row = vec![num(s.gap)];
        for method in [Method::Bdpt, Method::Pssmlt, Method::PssmltBdpt] {
            row.push(
                t.ratio(*s, (method, Method::Pt), PRIMARY)
                    .map_or("–".into(), |e| show_ci(&e)),
            );
        }
        row.push(
            t.ratio(*s, (Method::PssmltBdpt, Method::Bdpt), PRIMARY)
                .map_or("–".into(), |e| show_ci(&e)),
        );
        row.push(winner(t, *s));
        table.push(row);
    }
    report.table(
        &[
            "gap",
            "BDPT / path tracing",
            "PSSMLT over PT / path tracing",
            "PSSMLT over BDPT / path tracing",
            "PSSMLT over BDPT / BDPT",
            "most efficient (interval against the next)",
        ],
        &table,
    );
}

/// The sampler of highest efficiency on `s` and whether the runs settle it
/// against the next best.
fn winner(t: &Tables, s: Setting) -> String {
    let [(best, _), (next, _), ..] = ranked(t, s)[..] else {
        return "–".into();
    };
    match t.ratio(s, (best, next), PRIMARY) {
        Some(r) => format!(
            "{} (over {}: {}, {})",
            name(best),
            name(next),
            show_ci(&r),
            if r.lo > 1.0 { "settled" } else { "not settled" }
        ),
        None => name(best).to_string(),
    }
}
