//! The verdicts. Every claim was written down here before the run it reads:
//! slides 60–61 at the slide pair; the regime claims read from the map
//! (PSSMLT wins at the slide's cell with the gap hidden, loses at a few
//! mutations per pixel, loses when the camera sees the lit gap, gains as
//! the door closes and as the budget grows); the film size; path tracing's
//! home ground; slide 57's ergodicity. Each compares the analysis'
//! estimates ([`super::analyse`]) with its threshold.

use metro::experiment::RunOf;
use metro::report::num;
use metro::stats::Estimate;
use metro::verdict::Claim;

use super::analyse::Analysis;
use super::metrics::Metric;
use super::setting::{Method, Scene, Setting};
use super::{LightTransport, Params};

/// The metric the slides' claim is judged by (see [`super::metrics`]).
pub const PRIMARY: Metric = Metric::Room;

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

pub fn claims(run: &RunOf<LightTransport>, a: &Analysis) -> Vec<Claim> {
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
    for (metric, text, id) in [
        (
            Metric::Room,
            "Slides 60–61: on `door` (the gap hidden) PSSMLT beats path tracing at equal time in the camera room's relative MSE",
            "slide60-pssmlt-beats-pt-room",
        ),
        (
            Metric::Pixel,
            "…and per pixel, each pixel's relative error weighted alike (floor ε)",
            "slide60-pssmlt-beats-pt-per-pixel",
        ),
    ] {
        if let Some(f) = a.fitted(slide, metric) {
            let r = f.ratio;
            claims.push(
                Claim::new(
                    text,
                    r.above(1.0).unless(f.guard.clone()),
                    format!(
                        "PSSMLT / path tracing efficiency 1/(MSE·t), each fitted over the last decade of its runs, {}, {pair}: {}; {} replicates each, error from their spread (no reference)",
                        metric.label(),
                        r.show(),
                        p.replicates
                    ),
                )
                .id(id)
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
    if let Some(r) = a.cell(hidden, top) {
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
            .id("regime-map-slide-cell")
            .timed(),
        );
    }
    let rows = map_rows(p, Scene::Door);
    if let Some(parts) = &a.few_mutations {
        claims.push(
            Claim::every_of(
                format!(
                    "Regime map: PSSMLT loses at a few mutations per pixel — at {low} spp against {} mutations per pixel (its bootstrap included in its time) path tracing beats it at every gap, the gap hidden",
                    mix(low)
                ),
                parts,
                |_, e| e.below(1.0),
                format!(
                    "efficiency ratio PSSMLT / path tracing at {low} spp by gap: {}",
                    rows.iter()
                        .map(|&s| format!("{} {}", s.gap, show(a.cell(s, low))))
                        .collect::<Vec<_>>()
                        .join("; ")
                ),
            )
            .id("regime-map-pssmlt-loses-few-mutations")
            .timed(),
        );
    }
    if let Some(r) = a.cell(seen, top) {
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
            .id("regime-map-counterexample-gap-seen")
            .timed(),
        );
    }
    if let (Some(narrow), Some(wide)) = (rows.first(), rows.last())
        && narrow != wide
        && let Some(e) = a.closing_door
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
                    show(a.cell(*narrow, top)),
                    show(a.cell(*wide, top))
                ),
            )
            .id("regime-map-gains-as-door-closes")
            .timed(),
        );
    }
    if low != top
        && let Some(e) = a.growing_budget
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
            .id("regime-map-gains-as-budget-grows")
            .timed(),
        );
    }

    // The film size: the slide pair's film against the map's, same work per
    // pixel and per chain.
    if p.width != p.map_width
        && let Some(e) = a.growing_film
    {
        let (big, small) = if p.width > p.map_width {
            (slide, hidden)
        } else {
            (hidden, slide)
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
                    show(a.cell(big, p.film_spp)),
                    show(a.cell(small, p.film_spp))
                ),
            )
            .id("film-size-gains-as-film-grows")
            .timed(),
        );
    }

    // Path tracing's home ground.
    let open = p.open();
    let tests: Vec<(Metric, Estimate, Option<String>)> = Metric::ALL
        .iter()
        .filter_map(|&mt| a.fitted(open, mt).map(|f| (mt, f.ratio, f.guard.clone())))
        .collect();
    if !tests.is_empty() {
        claims.push(
            Claim::every_of(
                format!(
                    "On `open` (the light in the camera room) path tracing beats or matches PSSMLT at equal time in both metrics (PSSMLT's efficiency at most {}× path tracing's): robustness is not \"always faster\"",
                    num(1.0 + p.match_tolerance)
                ),
                &a.open,
                |i, e| e.below(1.0 + p.match_tolerance).unless(tests[i].2.clone()),
                format!(
                    "PSSMLT / path tracing efficiency, fitted, {} to {top} spp: {}",
                    open.label(),
                    tests
                        .iter()
                        .map(|(mt, r, _)| format!("{} {}", mt.key(), r.show()))
                        .collect::<Vec<_>>()
                        .join("; ")
                ),
            )
            .id("open-pt-beats-or-matches-pssmlt")
            .timed(),
        );
    }

    // Slide 57: ergodicity.
    if let (Some(e), Some(p0), Some(pt)) = (
        &a.ergodicity,
        m.study(hidden, Method::PssmltNoLarge),
        a.tables.study(hidden, Method::Pt),
    ) {
        let lit = m.facts(hidden).map_or(0, |f| f.lit_tiles);
        claims.push(
            Claim::every_of(
                format!(
                    "Slide 57: without large steps (p_large = 0) PSSMLT is not ergodic in practice on `door`: on average more than {}% of the regions path tracing lights are left black or below {}% of path tracing's estimate; with large steps (p_large = {}) fewer than {}% are",
                    num(100.0 * p.not_ergodic_above),
                    num(100.0 * p.missed_tile),
                    p.p_large,
                    num(100.0 * p.ergodic_below)
                ),
                &e.missed,
                |i, x| {
                    if i == 0 {
                        x.above(p.not_ergodic_above)
                    } else {
                        x.below(p.ergodic_below)
                    }
                },
                format!(
                    "fraction of the {lit} lit tiles missed ({} tiles across, {}) after {} mutations per pixel, mean over {} replicates: p_large = 0 {}, p_large = {} {}; path tracing's own runs at {top} spp {}",
                    p.tile_columns,
                    hidden.label(),
                    mix(top),
                    p0.missed.len(),
                    e.missed.at_95[0].show(),
                    p.p_large,
                    e.missed.at_95[1].show(),
                    pt.missed.show()
                ),
            )
            .id("slide57-no-large-steps-not-ergodic"),
        );
        let d = e.difference;
        claims.push(
            Claim::new(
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
            )
            .id("slide57-large-steps-miss-less"),
        );
    }
    claims
}
