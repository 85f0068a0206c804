//! The verdicts. Every claim was written down here before the run it reads:
//! slides 60–61 at the slide pair; the regime claims read from the map
//! (PSSMLT wins at the slide's cell with the gap hidden, loses at a few
//! mutations per pixel, loses when the camera sees the lit gap, gains as
//! the door closes and as the budget grows); the film size; path tracing's
//! home ground; slide 57's ergodicity.

use metro::experiment::RunOf;
use metro::light::Spread;
use metro::light::spread::{efficiency_ratio_at, efficiency_ratio_at_checkpoint, off_regime};
use metro::report::num;
use metro::stats::Estimate;
use metro::stats::interval::{self, Scale, jackknife_at};
use metro::verdict::Claim;

use super::metrics::Metric;
use super::setting::{Method, Scene, Setting};
use super::{LightTransport, Measurements, Params};

/// The metric the slides' claim is judged by (see [`super::metrics`]).
pub const PRIMARY: Metric = Metric::Room;

/// The spread of `method` on `setting` in `metric`.
pub fn spread(
    m: &Measurements,
    setting: Setting,
    method: Method,
    metric: Metric,
) -> Option<&Spread> {
    m.study(setting, method)?.spread(metric)
}

/// `a`'s efficiency over `b`'s on `setting`, each fitted over the last
/// decade of its runs.
pub fn ratio(
    m: &Measurements,
    setting: Setting,
    (a, b): (Method, Method),
    metric: Metric,
    level: f64,
) -> Option<Estimate> {
    Some(efficiency_ratio_at(
        spread(m, setting, a, metric)?,
        spread(m, setting, b, metric)?,
        level,
    ))
}

/// Why [`ratio`] is no statement about equal time, if it is not.
pub fn guard_of(
    m: &Measurements,
    setting: Setting,
    (a, b): (Method, Method),
    metric: Metric,
) -> Option<String> {
    off_regime(
        (a.label(), spread(m, setting, a, metric)?),
        (b.label(), spread(m, setting, b, metric)?),
    )
}

/// PSSMLT's efficiency over path tracing's on `setting`, each fitted over
/// the last decade of its runs.
pub fn fitted(m: &Measurements, setting: Setting, metric: Metric, level: f64) -> Option<Estimate> {
    ratio(m, setting, (Method::Pssmlt, Method::Pt), metric, level)
}

/// Why [`fitted`] is no statement about equal time, if it is not.
pub fn guard(m: &Measurements, setting: Setting, metric: Metric) -> Option<String> {
    guard_of(m, setting, (Method::Pssmlt, Method::Pt), metric)
}

/// PSSMLT's efficiency over path tracing's at the checkpoint of `spp`
/// samples per pixel (a regime-map cell), in the room metric.
pub fn cell(m: &Measurements, setting: Setting, spp: usize, level: f64) -> Option<Estimate> {
    let a = spread(m, setting, Method::Pssmlt, PRIMARY)?;
    let b = spread(m, setting, Method::Pt, PRIMARY)?;
    let k = m
        .study(setting, Method::Pt)?
        .spp
        .iter()
        .position(|&s| s == spp)?;
    Some(efficiency_ratio_at_checkpoint(a, k, b, k, level))
}

/// The cell ratio at `spp` on `a` over the cell ratio at `spp_b` on `b`,
/// jackknife-t over the four groups of runs (log scale); when `a == b` the
/// two cells share their runs, and the jackknife leaves a run out of both.
pub fn ratio_of_cells(
    m: &Measurements,
    (a, spp_a): (Setting, usize),
    (b, spp_b): (Setting, usize),
    level: f64,
) -> Option<Estimate> {
    let get = |s: Setting, method: Method| spread(m, s, method, PRIMARY);
    let k = |s: Setting, spp: usize| m.study(s, Method::Pt)?.spp.iter().position(|&x| x == spp);
    let (ka, kb) = (k(a, spp_a)?, k(b, spp_b)?);
    let (ma, pa, mb, pb) = (
        get(a, Method::Pssmlt)?,
        get(a, Method::Pt)?,
        get(b, Method::Pssmlt)?,
        get(b, Method::Pt)?,
    );
    if a == b {
        return Some(jackknife_at(
            &[ma.len(), pa.len()],
            Scale::Log,
            level,
            |ix| {
                let r = |k| ma.ln_efficiency_at(k, ix[0]) - pa.ln_efficiency_at(k, ix[1]);
                (r(ka) - r(kb)).exp()
            },
        ));
    }
    Some(jackknife_at(
        &[ma.len(), pa.len(), mb.len(), pb.len()],
        Scale::Log,
        level,
        |ix| {
            let ra = ma.ln_efficiency_at(ka, ix[0]) - pa.ln_efficiency_at(ka, ix[1]);
            let rb = mb.ln_efficiency_at(kb, ix[2]) - pb.ln_efficiency_at(kb, ix[3]);
            (ra - rb).exp()
        },
    ))
}

/// The map's settings of one view, by ascending gap.
pub fn map_rows(p: &Params, scene: Scene) -> Vec<Setting> {
    let mut gaps = p.map_gaps.clone();
    gaps.sort_by(f64::total_cmp);
    gaps.dedup();
    gaps.iter().map(|&g| p.map_setting(scene, g)).collect()
}

/// The map's largest budget.
pub fn top_spp(p: &Params) -> usize {
    p.map_spp.iter().copied().max().unwrap_or(1)
}

fn show(e: Option<Estimate>) -> String {
    e.map_or("not measured".into(), |e| e.show())
}

pub fn claims(run: &RunOf<LightTransport>) -> Vec<Claim> {
    let (p, m) = (&run.params, &run.measurements);
    let mut claims = Vec::new();
    let slide = p.slide();
    let last = p.pt_spp.last().copied().unwrap_or(0);
    let pair = format!(
        "{last} spp against {} mutations per pixel, {}",
        num(last as f64 * p.mutations_per_spp),
        slide.label()
    );

    // Slides 60–61 at the slide pair, in the primary metric, then the
    // secondary one.
    for (metric, text) in [
        (
            Metric::Room,
            "Slides 60–61: on `door` (the gap hidden) PSSMLT beats path tracing at equal time in the camera room's relative MSE",
        ),
        (
            Metric::Pixel,
            "…and per pixel, each pixel's relative error weighted alike (floor ε)",
        ),
    ] {
        if let Some(r) = fitted(m, slide, metric, interval::LEVEL) {
            claims.push(
                Claim::new(
                    text,
                    r.above(1.0).unless(guard(m, slide, metric)),
                    format!(
                        "PSSMLT / path tracing efficiency 1/(MSE·t), each fitted over the last decade of its runs, {}, {pair}: {}; {} replicates each, error from their spread (no reference)",
                        metric.label(),
                        r.show(),
                        p.replicates
                    ),
                )
                .timed(),
            );
        }
    }

    // The regime map.
    let top = top_spp(p);
    let low = p.map_spp.iter().copied().min().unwrap_or(1);
    let hidden = p.map_setting(Scene::Door, p.gap);
    let seen = p.map_setting(Scene::DoorSeen, p.gap);
    let mix = |spp: usize| num(spp as f64 * p.mutations_per_spp);
    if let Some(r) = cell(m, hidden, top, interval::LEVEL) {
        claims.push(
            Claim::new(
                format!(
                    "Regime map, the slide's cell: with the gap hidden, at gap {} and the map's largest budget ({top} spp against {} mutations per pixel), PSSMLT beats path tracing at equal time",
                    p.gap,
                    mix(top)
                ),
                r.above(1.0),
                format!(
                    "efficiency ratio (MSE·t of path tracing over PSSMLT's) in the camera room's relative MSE, {}: {}; {} replicates each",
                    hidden.label(),
                    r.show(),
                    p.sweep_replicates
                ),
            )
            .timed(),
        );
    }
    let rows = map_rows(p, Scene::Door);
    if rows
        .iter()
        .all(|&s| cell(m, s, low, interval::LEVEL).is_some())
    {
        claims.push(
            Claim::every(
                format!(
                    "Regime map: PSSMLT loses at a few mutations per pixel — at {low} spp against {} mutations per pixel (its bootstrap included in its time) path tracing beats it at every gap, the gap hidden",
                    mix(low)
                ),
                |level| {
                    rows.iter()
                        .filter_map(|&s| Some(cell(m, s, low, level)?.below(1.0)))
                        .collect()
                },
                format!(
                    "efficiency ratio PSSMLT / path tracing at {low} spp by gap: {}",
                    rows.iter()
                        .map(|&s| format!("{} {}", s.gap, show(cell(m, s, low, interval::LEVEL))))
                        .collect::<Vec<_>>()
                        .join("; ")
                ),
            )
            .timed(),
        );
    }
    if let Some(r) = cell(m, seen, top, interval::LEVEL) {
        let share = m.facts(seen).map_or(f64::NAN, |f| f.room_share);
        claims.push(
            Claim::new(
                format!(
                    "Regime map, the counterexample: when the camera sees the lit gap (`door_seen`, gap {}), PSSMLT loses to path tracing in the camera room at the map's largest budget",
                    p.gap
                ),
                r.below(1.0),
                format!(
                    "efficiency ratio PSSMLT / path tracing in the camera room, {} at {top} spp: {}; the camera room holds {}% of the image's ΣY, so that share of PSSMLT's mutations lands there",
                    seen.label(),
                    r.show(),
                    num(100.0 * share)
                ),
            )
            .timed(),
        );
    }
    if let (Some(narrow), Some(wide)) = (rows.first(), rows.last())
        && narrow != wide
        && let Some(e) = ratio_of_cells(m, (*narrow, top), (*wide, top), interval::LEVEL)
    {
        claims.push(
            Claim::new(
                format!(
                    "Regime map: PSSMLT gains on path tracing as the door closes — its efficiency ratio at gap {} is higher than at gap {} (gap hidden, {top} spp; the camera room holds all of ΣY at every gap)",
                    narrow.gap, wide.gap
                ),
                e.above(1.0),
                format!(
                    "ratio of the two cells' efficiency ratios: {}; cells {} and {}",
                    e.show(),
                    show(cell(m, *narrow, top, interval::LEVEL)),
                    show(cell(m, *wide, top, interval::LEVEL))
                ),
            )
            .timed(),
        );
    }
    if low != top
        && let Some(e) = ratio_of_cells(m, (hidden, top), (hidden, low), interval::LEVEL)
    {
        claims.push(
            Claim::new(
                format!(
                    "Regime map: PSSMLT gains on path tracing as the budget grows — at gap {}, gap hidden, its efficiency ratio at {top} spp is higher than at {low} spp (the same runs' checkpoints)",
                    p.gap
                ),
                e.above(1.0),
                format!("ratio of the two cells' efficiency ratios: {}", e.show()),
            )
            .timed(),
        );
    }

    // The film size: the slide pair's film against the map's, same work per
    // pixel and per chain.
    if p.width != p.map_width
        && let Some(e) = ratio_of_cells(
            m,
            (slide, p.film_spp),
            (hidden, p.film_spp),
            interval::LEVEL,
        )
    {
        let (big, small) = if p.width > p.map_width {
            (slide, hidden)
        } else {
            (hidden, slide)
        };
        let e = if p.width > p.map_width {
            e
        } else {
            e.map(|x| 1.0 / x)
        };
        claims.push(
            Claim::new(
                format!(
                    "PSSMLT gains on path tracing as the film grows: its efficiency ratio at {}×{} is higher than at {}×{} (gap hidden, {} spp against {} mutations per pixel, chains in proportion to pixels so mutations per chain are equal too)",
                    big.width,
                    big.height,
                    small.width,
                    small.height,
                    p.film_spp,
                    mix(p.film_spp)
                ),
                e.above(1.0),
                format!(
                    "ratio of the two efficiency ratios (larger film over smaller): {}; cells {} and {}",
                    e.show(),
                    show(cell(m, big, p.film_spp, interval::LEVEL)),
                    show(cell(m, small, p.film_spp, interval::LEVEL))
                ),
            )
            .timed(),
        );
    }

    // Path tracing's home ground.
    let open = p.open();
    let tests: Vec<(Metric, Estimate)> = Metric::ALL
        .iter()
        .filter_map(|&mt| fitted(m, open, mt, interval::LEVEL).map(|r| (mt, r)))
        .collect();
    if !tests.is_empty() {
        claims.push(
            Claim::every(
                format!(
                    "On `open` (the light in the camera room) path tracing beats or matches PSSMLT at equal time in both metrics (PSSMLT's efficiency at most {}× path tracing's): robustness is not \"always faster\"",
                    num(1.0 + p.match_tolerance)
                ),
                |level| {
                    tests
                        .iter()
                        .filter_map(|&(mt, _)| {
                            let r = fitted(m, open, mt, level)?;
                            Some(r.below(1.0 + p.match_tolerance).unless(guard(m, open, mt)))
                        })
                        .collect()
                },
                format!(
                    "PSSMLT / path tracing efficiency, fitted, {} to {top} spp: {}",
                    open.label(),
                    tests
                        .iter()
                        .map(|(mt, r)| format!("{} {}", mt.key(), r.show()))
                        .collect::<Vec<_>>()
                        .join("; ")
                ),
            )
            .timed(),
        );
    }

    // Slide 57: ergodicity.
    if let (Some(p0), Some(pd), Some(pt)) = (
        m.study(hidden, Method::PssmltNoLarge),
        m.study(hidden, Method::Pssmlt),
        m.study(hidden, Method::Pt),
    ) {
        let lit = m.facts(hidden).map_or(0, |f| f.lit_tiles);
        claims.push(Claim::every(
            format!(
                "Slide 57: without large steps (p_large = 0) PSSMLT is not ergodic in practice on `door`: on average more than {}% of the regions path tracing lights are left black or below {}% of path tracing's estimate; with large steps (p_large = {}) fewer than {}% are",
                num(100.0 * p.not_ergodic_above),
                num(100.0 * p.missed_tile),
                p.p_large,
                num(100.0 * p.ergodic_below)
            ),
            |level| {
                vec![
                    interval::mean_at(&p0.missed, level).above(p.not_ergodic_above),
                    interval::mean_at(&pd.missed, level).below(p.ergodic_below),
                ]
            },
            format!(
                "fraction of the {lit} lit tiles missed ({} tiles across, {}) after {} mutations per pixel, mean over {} replicates: p_large = 0 {}, p_large = {} {}; path tracing's own runs at {top} spp {}",
                p.tile_columns,
                hidden.label(),
                mix(top),
                p0.missed.len(),
                interval::mean(&p0.missed).show(),
                p.p_large,
                interval::mean(&pd.missed).show(),
                interval::mean(&pt.missed).show()
            ),
        ));
        let d = interval::difference(&p0.missed, &pd.missed);
        claims.push(Claim::new(
            format!(
                "Large steps reduce the regions PSSMLT misses on `door`: p_large = {} misses fewer lit tiles than p_large = 0 at the same work",
                p.p_large
            ),
            d.above(0.0),
            format!(
                "difference of the fractions missed, p_large = 0 minus p_large = {}: {}",
                p.p_large,
                d.show()
            ),
        ));
    }
    claims
}
