//! The verdicts, written down before the run they read: slides 58–59 at
//! the slide pair (PSSMLT over BDPT beats BDPT at equal time, in both
//! metrics); bidirectional sampling beats path tracing where the light comes
//! through a gap, alone and under PSSMLT; and across the door's gap.

use metro::experiment::RunOf;
use metro::report::num;
use metro::stats::Estimate;
use metro::stats::interval::{self, Scale, jackknife_at};
use metro::verdict::Claim;

pub use crate::light_transport::judge::{guard_of as guard, ratio, spread};
use crate::light_transport::metrics::Metric;
use crate::light_transport::{Measurements, Method, Setting};

use super::{Bidirectional, Params};

/// The metric the slides' claim is judged by (as light-transport's).
pub const PRIMARY: Metric = Metric::Room;

/// The ratio `(a over b on sa) / (a over b on sb)`, jackknife-t over the
/// four groups of runs (log scale).
pub fn ratio_of_ratios(
    m: &Measurements,
    (sa, sb): (Setting, Setting),
    (a, b): (Method, Method),
    level: f64,
) -> Option<Estimate> {
    let get = |s, x| spread(m, s, x, PRIMARY);
    let (aa, ba, ab, bb) = (get(sa, a)?, get(sa, b)?, get(sb, a)?, get(sb, b)?);
    Some(jackknife_at(
        &[aa.len(), ba.len(), ab.len(), bb.len()],
        Scale::Log,
        level,
        |ix| {
            let ra = aa.ln_efficiency(ix[0]) - ba.ln_efficiency(ix[1]);
            let rb = ab.ln_efficiency(ix[2]) - bb.ln_efficiency(ix[3]);
            (ra - rb).exp()
        },
    ))
}

pub fn claims(run: &RunOf<Bidirectional>) -> Vec<Claim> {
    let (p, m) = (&run.params, &run.measurements);
    let mut claims = Vec::new();
    let slide = p.slide();
    let last = p.spp.last().copied().unwrap_or(0);
    let pair = format!(
        "{last} spp against {} mutations per pixel, {}",
        num(last as f64 * p.mutations_per_spp),
        slide.label()
    );
    let mut claim = |text: &str, pair_of: (Method, Method), metric: Metric| {
        if let Some(r) = ratio(m, slide, pair_of, metric, interval::LEVEL) {
            claims.push(
                Claim::new(
                    text,
                    r.above(1.0).unless(guard(m, slide, pair_of, metric)),
                    format!(
                        "{} / {} efficiency 1/(MSE·t), each fitted over the last decade of its runs, {}, {pair}: {}; {} replicates each, error from their spread (no reference)",
                        pair_of.0.label(),
                        pair_of.1.label(),
                        metric.label(),
                        r.show(),
                        p.replicates
                    ),
                )
                .timed(),
            );
        }
    };
    claim(
        "Slides 58–59: on `door` (the gap hidden) PSSMLT over BDPT beats BDPT at equal time in the camera room's relative MSE",
        (Method::PssmltBdpt, Method::Bdpt),
        Metric::Room,
    );
    claim(
        "…and per pixel, each pixel's relative error weighted alike (floor ε)",
        (Method::PssmltBdpt, Method::Bdpt),
        Metric::Pixel,
    );
    claim(
        "Light through a gap is what bidirectional sampling is for: on `door` BDPT beats path tracing at equal time",
        (Method::Bdpt, Method::Pt),
        PRIMARY,
    );
    claim(
        "…and under PSSMLT too: PSSMLT over BDPT beats PSSMLT over path tracing at equal time",
        (Method::PssmltBdpt, Method::Pssmlt),
        PRIMARY,
    );

    // The film size, at the rows' equal budget: first the largest film,
    // the one nearest the slides' (about 400 pixels wide), alone.
    let films = p.film_rows();
    if let Some(&large) = films.last() {
        let pair_of = (Method::PssmltBdpt, Method::Bdpt);
        if let Some(r) = ratio(m, large, pair_of, PRIMARY, interval::LEVEL) {
            let spp = p.film_spp.last().copied().unwrap_or(0);
            claims.push(
                Claim::new(
                    format!(
                        "Slides 58–59 on a film of about the slides' width ({}×{}, at the film rows' budget): PSSMLT over BDPT beats BDPT at equal time",
                        large.width, large.height
                    ),
                    r.above(1.0).unless(guard(m, large, pair_of, PRIMARY)),
                    format!(
                        "PSSMLT over BDPT / BDPT efficiency, fitted, camera room's relative MSE, {spp} spp against {} mutations per pixel, {}: {}; {} replicates each",
                        num(spp as f64 * p.film_mix),
                        large.label(),
                        r.show(),
                        p.replicates
                    ),
                )
                .timed(),
            );
        }
    }
    if let (Some(&small), Some(&large)) = (films.first(), films.last())
        && small != large
        && let Some(r) = ratio_of_ratios(
            m,
            (large, small),
            (Method::PssmltBdpt, Method::Bdpt),
            interval::LEVEL,
        )
    {
        let cell = |s| {
            ratio(
                m,
                s,
                (Method::PssmltBdpt, Method::Bdpt),
                PRIMARY,
                interval::LEVEL,
            )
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
            .timed(),
        );
    }

    // Across the gap, on the rows' smaller film.
    let rows = p.gap_rows();
    if let (Some(&narrow), Some(&wide)) = (rows.first(), rows.last())
        && narrow != wide
    {
        for (a, b, text) in [
            (
                Method::Bdpt,
                Method::Pt,
                "BDPT gains on path tracing as the door closes",
            ),
            (
                Method::PssmltBdpt,
                Method::Bdpt,
                "PSSMLT over BDPT gains on BDPT as the door closes",
            ),
        ] {
            if let Some(r) = ratio_of_ratios(m, (narrow, wide), (a, b), interval::LEVEL) {
                let cell = |s| {
                    ratio(m, s, (a, b), PRIMARY, interval::LEVEL)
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
                            a.label(),
                            b.label(),
                            r.show(),
                            cell(narrow),
                            cell(wide),
                            p.replicates
                        ),
                    )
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
