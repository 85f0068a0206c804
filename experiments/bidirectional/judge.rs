//! The verdicts, written down before the run they read: slides 58–59 at
//! the slide pair (PSSMLT over BDPT beats BDPT at equal time, in both
//! metrics); bidirectional sampling beats path tracing where the light comes
//! through a gap, alone and under PSSMLT; and across the door's gap.

use metro::experiment::RunOf;
use metro::report::num;
use metro::stats::Estimate;
use metro::verdict::Claim;

use crate::light_transport::Method;
use crate::light_transport::metrics::Metric;

use super::analyse::{Analysis, GAP_PAIRS};
use super::{Bidirectional, Params};

/// The metric the slides' claim is judged by (as light-transport's).
pub const PRIMARY: Metric = Metric::Room;

pub fn claims(run: &RunOf<Bidirectional>, a: &Analysis) -> Vec<Claim> {
    let p = &run.params;
    let t = &a.tables;
    let mut claims = Vec::new();
    let slide = p.slide();
    let last = p.spp.last().copied().unwrap_or(0);
    let pair = format!(
        "{last} spp against {} mutations per pixel, {}",
        num(last as f64 * p.mutations_per_spp),
        slide.label()
    );
    let mut claim = |text: &str, pair_of: (Method, Method), metric: Metric, id: &str| {
        if let Some(r) = t.ratio(slide, pair_of, metric) {
            claims.push(
                Claim::new(
                    text,
                    r.above(1.0).unless(t.guard(slide, pair_of, metric)),
                    format!(
                        "{} / {} efficiency 1/(MSE·t), each fitted over the last decade of its runs, {}, {pair}: {}; {} replicates each, error from their spread (no reference)",
                        pair_of.0.label(),
                        pair_of.1.label(),
                        metric.label(),
                        r.show(),
                        p.replicates
                    ),
                )
                .id(id)
                .timed(),
            );
        }
    };
    claim(
        "Slides 58–59: on `door` (the gap hidden) PSSMLT over BDPT beats BDPT at equal time in the camera room's relative MSE",
        (Method::PssmltBdpt, Method::Bdpt),
        Metric::Room,
        "slide58-pssmlt-bdpt-beats-bdpt-room",
    );
    claim(
        "…and per pixel, each pixel's relative error weighted alike (floor ε)",
        (Method::PssmltBdpt, Method::Bdpt),
        Metric::Pixel,
        "slide58-pssmlt-bdpt-beats-bdpt-per-pixel",
    );
    claim(
        "Light through a gap is what bidirectional sampling is for: on `door` BDPT beats path tracing at equal time",
        (Method::Bdpt, Method::Pt),
        PRIMARY,
        "bdpt-beats-pt",
    );
    claim(
        "…and under PSSMLT too: PSSMLT over BDPT beats PSSMLT over path tracing at equal time",
        (Method::PssmltBdpt, Method::Pssmlt),
        PRIMARY,
        "pssmlt-bdpt-beats-pssmlt-pt",
    );

    // The film size, at the rows' equal budget: first the largest film,
    // the one nearest the slides' (about 400 pixels wide), alone.
    let films = p.film_rows();
    if let Some(&large) = films.last() {
        let pair_of = (Method::PssmltBdpt, Method::Bdpt);
        if let Some(r) = t.ratio(large, pair_of, PRIMARY) {
            let spp = p.film_spp.last().copied().unwrap_or(0);
            claims.push(
                Claim::new(
                    format!(
                        "Slides 58–59 on a film of about the slides' width ({}×{}, at the film rows' budget): PSSMLT over BDPT beats BDPT at equal time",
                        large.width, large.height
                    ),
                    r.above(1.0).unless(t.guard(large, pair_of, PRIMARY)),
                    format!(
                        "PSSMLT over BDPT / BDPT efficiency, fitted, camera room's relative MSE, {spp} spp against {} mutations per pixel, {}: {}; {} replicates each",
                        num(spp as f64 * p.film_mix),
                        large.label(),
                        r.show(),
                        p.replicates
                    ),
                )
                .id("slide58-film-of-slides-width")
                .timed(),
            );
        }
    }
    if let (Some(&small), Some(&large)) = (films.first(), films.last())
        && small != large
        && let Some(r) = a.film_growth
    {
        let cell = |s| {
            t.ratio(s, (Method::PssmltBdpt, Method::Bdpt), PRIMARY)
                .map_or("–".into(), |e: Estimate| e.show())
        };
        claims.push(
            Claim::new(
                format!(
                    "PSSMLT over BDPT gains on BDPT as the film grows: its efficiency ratio at {}×{} is higher than at {}×{} (gap {}, {} spp against {} mutations per pixel)",
                    large.width,
                    large.height,
                    small.width,
                    small.height,
                    p.gap,
                    p.film_spp.last().copied().unwrap_or(0),
                    num(p.film_spp.last().copied().unwrap_or(0) as f64 * p.film_mix)
                ),
                r.above(1.0),
                format!(
                    "ratio of the two films' efficiency ratios (camera room's relative MSE): {}; cells {} and {}; {} replicates each",
                    r.show(),
                    cell(large),
                    cell(small),
                    p.replicates
                ),
            )
            .id("film-size-pssmlt-bdpt-gains")
            .timed(),
        );
    }

    // Across the gap, on the rows' smaller film.
    let rows = p.gap_rows();
    if let (Some(&narrow), Some(&wide)) = (rows.first(), rows.last())
        && narrow != wide
    {
        for (((x, y), text, id), r) in GAP_PAIRS
            .into_iter()
            .zip([
                (
                    "BDPT gains on path tracing as the door closes",
                    "gap-bdpt-gains-on-pt",
                ),
                (
                    "PSSMLT over BDPT gains on BDPT as the door closes",
                    "gap-pssmlt-bdpt-gains-on-bdpt",
                ),
            ])
            .map(|(pair, (text, id))| (pair, text, id))
            .zip(&a.gap_closing)
        {
            if let Some(r) = *r {
                let cell = |s| {
                    t.ratio(s, (x, y), PRIMARY)
                        .map_or("–".into(), |e: Estimate| e.show())
                };
                claims.push(
                    Claim::new(
                        format!(
                            "{text}: its efficiency ratio at gap {} is higher than at gap {} ({}×{}, to {} spp)",
                            narrow.gap,
                            wide.gap,
                            narrow.width,
                            narrow.height,
                            p.gap_spp.last().copied().unwrap_or(0)
                        ),
                        r.above(1.0),
                        format!(
                            "ratio of the two settings' efficiency ratios ({} / {}, camera room's relative MSE): {}; cells {} and {}; {} replicates each",
                            x.label(),
                            y.label(),
                            r.show(),
                            cell(narrow),
                            cell(wide),
                            p.replicates
                        ),
                    )
                    .id(id)
                    .timed(),
                );
            }
        }
    }
    claims
}

/// Whether `params` were the slides' own (used by the page).
pub fn slides_budget(p: &Params) -> bool {
    p.spp.last() == Some(&40) && (p.mutations_per_spp - super::SLIDES_MIX).abs() < 1e-12
}
