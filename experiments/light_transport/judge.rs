//! The verdicts: slides 60–61 on `door`, path tracing's strength on `open`,
//! slide 57's ergodicity, the scales the door verdict depends on, and the
//! optima of the two sweeps.

use metro::curve::{Runs, efficiency_ratio_at, off_regime};
use metro::experiment::RunOf;
use metro::report::num;
use metro::stats::Estimate;
use metro::stats::interval::{self, Scale, jackknife, jackknife_at};
use metro::verdict::Claim;

use super::metrics::Metric;
use super::setting::{Method, Scene, Setting};
use super::study::Study;
use super::{LightTransport, Measurements, Params};

/// The metric the slides' claim is judged by (see the module docs).
pub const PRIMARY: Metric = Metric::Pixel;

/// A study's runs in `metric` with the reference's own error taken out
/// ([`Runs::less_reference`]).
pub fn corrected(m: &Measurements, s: &Study, metric: Metric) -> Runs {
    raw(s, metric).less_reference(own(m, s, metric))
}

/// Checkpoints where the floor of [`corrected`] bound, over all runs.
pub fn clamped(m: &Measurements, s: &Study, metric: Metric) -> usize {
    raw(s, metric).floored(own(m, s, metric))
}

fn own(m: &Measurements, s: &Study, metric: Metric) -> f64 {
    m.facts(s.setting).map_or(0.0, |f| metric.of(&f.own))
}

fn raw(s: &Study, metric: Metric) -> &Runs {
    match metric {
        Metric::Whole => &s.whole,
        Metric::Room => &s.room,
        Metric::Pixel => &s.pixel,
    }
}

/// PSSMLT's efficiency over path tracing's on `setting` in `metric`.
pub fn ratio(run: &RunOf<LightTransport>, setting: Setting, metric: Metric) -> Option<Estimate> {
    ratio_at(run, setting, metric, interval::LEVEL)
}

/// [`ratio`] at another two-sided level.
pub fn ratio_at(
    run: &RunOf<LightTransport>,
    setting: Setting,
    metric: Metric,
    level: f64,
) -> Option<Estimate> {
    let (p, m) = (&run.params, &run.measurements);
    let pt = m.study(setting, Method::Pt)?;
    let mlt = m.study(setting, p.default_method())?;
    Some(efficiency_ratio_at(
        &corrected(m, mlt, metric),
        &corrected(m, pt, metric),
        level,
    ))
}

/// Why PSSMLT's efficiency ratio on `setting` in `metric` is no statement
/// about equal time, if it is not ([`metro::curve::off_regime`]).
pub fn regime(run: &RunOf<LightTransport>, setting: Setting, metric: Metric) -> Option<String> {
    let (p, m) = (&run.params, &run.measurements);
    let pt = m.study(setting, Method::Pt)?;
    let mlt = m.study(setting, p.default_method())?;
    off_regime(
        ("PSSMLT", &corrected(m, mlt, metric)),
        ("path tracing", &corrected(m, pt, metric)),
    )
}

/// The door settings of the resolution sweep (at `gap`), by width.
pub fn resolution_settings(p: &Params, m: &Measurements) -> Vec<Setting> {
    let mut v: Vec<Setting> = m
        .studies
        .iter()
        .map(|s| s.setting)
        .filter(|s| s.scene == Scene::Door && s.gap == p.gap)
        .collect();
    v.sort_by_key(|s| s.width);
    v.dedup();
    v
}

/// The door settings of the gap sweep (at `sweep_width`), by gap.
pub fn gap_settings(p: &Params, m: &Measurements) -> Vec<Setting> {
    let mut v: Vec<Setting> = m
        .studies
        .iter()
        .map(|s| s.setting)
        .filter(|s| s.scene == Scene::Door && s.width == p.sweep_width)
        .collect();
    v.sort_by(|a, b| a.gap.total_cmp(&b.gap));
    v.dedup();
    v
}

/// The two parameter sweeps of PSSMLT on the sweep setting.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Swept {
    /// The largest small step s2, at `p_large`.
    S2,
    /// The large-step probability, at `s2`.
    PLarge,
}

impl Swept {
    pub const BOTH: [Swept; 2] = [Swept::S2, Swept::PLarge];

    pub fn name(self) -> &'static str {
        match self {
            Swept::S2 => "s2",
            Swept::PLarge => "p_large",
        }
    }

    pub fn method(self, p: &Params, v: f64) -> Method {
        match self {
            Swept::S2 => Method::Pssmlt {
                s2: v,
                p_large: p.p_large,
            },
            Swept::PLarge => Method::Pssmlt {
                s2: p.s2,
                p_large: v,
            },
        }
    }

    /// The sweep's studies, (swept value, study), by ascending value.
    pub fn studies<'a>(self, p: &Params, m: &'a Measurements) -> Vec<(f64, &'a Study)> {
        let mut values = match self {
            Swept::S2 => p.s2_sweep.clone(),
            Swept::PLarge => p.p_large_sweep.clone(),
        };
        values.sort_by(f64::total_cmp);
        values.dedup();
        values
            .iter()
            .filter_map(|&v| {
                m.study(p.sweep_setting(), self.method(p, v))
                    .map(|s| (v, s))
            })
            .collect()
    }
}

/// Each run's corrected squared error in `metric` at its last checkpoint.
pub fn final_mse(m: &Measurements, s: &Study, metric: Metric) -> Vec<f64> {
    corrected(m, s, metric)
        .final_errors()
        .iter()
        .map(|e| e * e)
        .collect()
}

/// Interior value `i`'s mean final squared error over the smaller of the
/// two ends' means, jackknife-t on the log scale at `level`: below 1 when
/// `i` beats both ends.
fn interior_vs_ends(finals: &[Vec<f64>], i: usize, level: f64) -> Estimate {
    let n = finals.len();
    let groups = [&finals[i], &finals[0], &finals[n - 1]];
    let sizes: Vec<usize> = groups.iter().map(|g| g.len()).collect();
    jackknife_at(&sizes, Scale::Log, level, |ix| {
        let m = |k: usize| interval::mean_of(groups[k], ix[k]);
        m(0) / m(1).min(m(2))
    })
}

/// PSSMLT's efficiency ratio over path tracing's on `a`, divided by the
/// same on `b`, jackknife-t over the four groups of runs (log scale): above
/// 1 when PSSMLT gains on path tracing going from `b` to `a`.
fn ratio_of_ratios(
    m: &Measurements,
    p: &Params,
    a: Setting,
    b: Setting,
    metric: Metric,
) -> Option<Estimate> {
    let runs = |s: Setting, method: Method| m.study(s, method).map(|st| corrected(m, st, metric));
    let g = [
        runs(a, p.default_method())?,
        runs(a, Method::Pt)?,
        runs(b, p.default_method())?,
        runs(b, Method::Pt)?,
    ];
    let sizes: Vec<usize> = g.iter().map(Runs::len).collect();
    Some(jackknife(&sizes, Scale::Log, |ix| {
        let e: Vec<f64> = g
            .iter()
            .zip(ix)
            .map(|(r, ix)| r.efficiency_of(ix))
            .collect();
        (e[0] / e[1]) / (e[2] / e[3])
    }))
}

pub fn claims(run: &RunOf<LightTransport>) -> Vec<Claim> {
    let (p, m) = (&run.params, &run.measurements);
    let mut claims = Vec::new();
    let door = p.main(Scene::Door);
    let open = p.main(Scene::Open);
    let budget = format!(
        "{} spp against {} mutations per pixel, {}",
        p.pt_spp,
        num(p.mutations_per_pixel),
        door.label()
    );

    // Slides 60–61, in the metric the images show first; the other two
    // readings of the same claim are one claim together.
    if let Some(r) = ratio(run, door, PRIMARY) {
        claims.push(
            Claim::new(
                "Slides 60–61: on `door` PSSMLT beats path tracing at equal time, per pixel in the camera room (the noise the images show)",
                r.above(1.0).unless(regime(run, door, PRIMARY)),
                format!(
                    "PSSMLT / path tracing efficiency 1/(MSE·t) in the {}, {}: {}; {} replicates each, reference error subtracted",
                    PRIMARY.label(),
                    budget,
                    r.show(),
                    p.replicates
                ),
            )
            .timed(),
        );
    }
    let others: Vec<Metric> = Metric::ALL
        .iter()
        .copied()
        .filter(|&mt| mt != PRIMARY && ratio(run, door, mt).is_some())
        .collect();
    if !others.is_empty() {
        claims.push(
            Claim::every(
                format!(
                    "…and in the {} (the slides' claim read the other ways)",
                    others
                        .iter()
                        .map(|mt| mt.label())
                        .collect::<Vec<_>>()
                        .join(" and ")
                ),
                |level| {
                    others
                        .iter()
                        .filter_map(|&mt| {
                            let r = ratio_at(run, door, mt, level)?;
                            Some(r.above(1.0).unless(regime(run, door, mt)))
                        })
                        .collect()
                },
                format!(
                    "PSSMLT / path tracing efficiency, {budget}: {}",
                    others
                        .iter()
                        .filter_map(|&mt| Some(format!(
                            "{} {}",
                            mt.key(),
                            ratio(run, door, mt)?.show()
                        )))
                        .collect::<Vec<_>>()
                        .join("; ")
                ),
            )
            .timed(),
        );
    }

    // Path tracing's home ground.
    let tests: Vec<(Metric, Estimate)> = Metric::ALL
        .iter()
        .filter_map(|&mt| ratio(run, open, mt).map(|r| (mt, r)))
        .collect();
    if !tests.is_empty() {
        claims.push(
            Claim::every(
                format!(
                    "On `open` path tracing beats or matches PSSMLT at equal time in every metric (PSSMLT's efficiency at most {}× path tracing's): robustness is not \"always faster\"",
                    num(1.0 + p.match_tolerance)
                ),
                |level| {
                    tests
                        .iter()
                        .filter_map(|&(mt, _)| {
                            let r = ratio_at(run, open, mt, level)?;
                            Some(r.below(1.0 + p.match_tolerance).unless(regime(run, open, mt)))
                        })
                        .collect()
                },
                format!(
                    "PSSMLT / path tracing efficiency, {}: {}",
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
        m.study(door, p.no_large_steps()),
        m.study(door, p.default_method()),
        m.study(door, Method::Pt),
    ) {
        let (e0, ed, ept) = (
            interval::mean(&p0.missed),
            interval::mean(&pd.missed),
            interval::mean(&pt.missed),
        );
        let lit = m.facts(door).map_or(0, |f| f.lit_tiles);
        claims.push(Claim::every(
            format!(
                "Slide 57: without large steps (p_large = 0) PSSMLT is not ergodic in practice on `door`: on average more than {}% of the regions the reference lights are left black or below {}% of the reference; with large steps (p_large = {}) fewer than {}% are",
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
                "fraction of the {lit} lit tiles missed ({} tiles across) after {} mutations per pixel, mean over {} replicates: p_large = 0 {}, p_large = {} {}, path tracing at {} spp {}",
                p.tile_columns,
                num(p.mutations_per_pixel),
                p0.missed.len(),
                e0.show(),
                p.p_large,
                ed.show(),
                p.pt_spp,
                ept.show()
            ),
        ));
    }

    if let (Some(p0), Some(pd)) = (
        m.study(door, p.no_large_steps()),
        m.study(door, p.default_method()),
    ) {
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

    // The scales the door verdict depends on.
    let res = resolution_settings(p, m);
    if res.len() >= 2 {
        let (lo, hi) = (res[0], res[res.len() - 1]);
        if let Some(e) = ratio_of_ratios(m, p, hi, lo, PRIMARY) {
            claims.push(
                Claim::new(
                    format!(
                        "PSSMLT gains on path tracing as the film grows: its efficiency ratio per pixel is higher at {}×{} than at {}×{} (same work per pixel)",
                        hi.width, hi.height, lo.width, lo.height
                    ),
                    e.above(1.0),
                    format!("ratio of the two efficiency ratios: {}", e.show()),
                )
                .timed(),
            );
        }
    }
    let gaps = gap_settings(p, m);
    if gaps.len() >= 2 {
        let (narrow, wide) = (gaps[0], gaps[gaps.len() - 1]);
        if let Some(e) = ratio_of_ratios(m, p, narrow, wide, PRIMARY) {
            claims.push(
                Claim::new(
                    format!(
                        "PSSMLT gains on path tracing as the door closes: its efficiency ratio per pixel is higher at gap {} than at gap {} ({}×{})",
                        narrow.gap, wide.gap, narrow.width, narrow.height
                    ),
                    e.above(1.0),
                    format!("ratio of the two efficiency ratios: {}", e.show()),
                )
                .timed(),
            );
        }
    }

    // The sweeps: optima between their ends, at equal work.
    for sw in Swept::BOTH {
        let name = sw.name();
        let studies = sw.studies(p, m);
        if studies.len() < 3 {
            continue;
        }
        let finals: Vec<Vec<f64>> = studies
            .iter()
            .map(|(_, s)| final_mse(m, s, PRIMARY))
            .collect();
        let means: Vec<String> = studies
            .iter()
            .zip(&finals)
            .map(|((v, _), f)| format!("{} {}", num(*v), num(metro::stats::mean(f))))
            .collect();
        let (first, last) = (studies[0].0, studies[studies.len() - 1].0);
        let interior = 1..finals.len() - 1;
        claims.push(Claim::any(
            format!(
                "The {name} sweep has an optimum between its ends: some {name} strictly between {} and {} gives lower per-pixel error than both ({} at {} mutations per pixel)",
                num(first),
                num(last),
                p.sweep_setting().label(),
                num(p.mutations_per_pixel)
            ),
            |level| {
                interior
                    .clone()
                    .map(|i| interior_vs_ends(&finals, i, level).below(1.0))
                    .collect()
            },
            format!(
                "interior mean / smaller end mean of the per-pixel relative MSE, for the interior value that decides; means by {name}: {}; {} replicates each",
                means.join(", "),
                p.sweep_replicates
            ),
        ));
    }
    claims
}
