//! Analyse: the efficiency ratios, regime-map cells, final errors, slopes
//! and means the claims compare and the page shows, computed once from the
//! measurements. [`Tables`] holds what every setting's runs give (the
//! `bidirectional` experiment builds one over its own pairs of samplers);
//! [`Analysis`] adds this experiment's cells and multi-part claims.

use serde::{Deserialize, Serialize};

use metro::experiment::RunOf;
use metro::light::Spread;
use metro::light::spread::{efficiency_ratio_at, efficiency_ratio_at_checkpoint, off_regime};
use metro::stats::Estimate;
use metro::stats::interval::{self, Scale, jackknife, jackknife_at};
use metro::verdict::Parts;

use super::judge::{PRIMARY, map_rows, top_spp};
use super::metrics::Metric;
use super::setting::{Method, Scene, Setting};
use super::{LightTransport, Measurements};

/// `pair.0`'s efficiency over `pair.1`'s on a setting in one metric, each
/// fitted over the last decade of its runs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Fitted {
    pub setting: Setting,
    pub pair: (Method, Method),
    pub metric: Metric,
    pub ratio: Estimate,
    /// Why the ratio is no statement about equal time, if it is not.
    pub guard: Option<String>,
}

/// One method's spread on a setting in one metric, summarised.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SpreadSummary {
    pub setting: Setting,
    pub method: Method,
    pub metric: Metric,
    /// Relative MSE at the last checkpoint, jackknife.
    pub final_mse: Estimate,
    /// Slope of ln MSE against ln t.
    pub time_slope: Estimate,
}

/// What one method's runs on a setting give besides their spread.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StudySummary {
    pub setting: Setting,
    pub method: Method,
    /// Fraction of lit tiles missed, mean over runs.
    pub missed: Estimate,
    /// Room relative MSE against the pooled image, mean over runs.
    pub room_vs_pooled: Estimate,
    /// PSSMLT: b̂ per pixel, mean over runs.
    pub b: Estimate,
    /// PSSMLT: mean acceptance of large and of small steps.
    pub accept_large: Option<f64>,
    pub accept_small: Option<f64>,
}

/// The pooled reference's own error on a setting, in the primary metric.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReferenceError {
    pub setting: Setting,
    pub error: Estimate,
}

/// Every setting's efficiency ratios (over `pairs`), spreads, study means
/// and, where images are shown, the reference's own error.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Tables {
    pub fitted: Vec<Fitted>,
    pub spreads: Vec<SpreadSummary>,
    pub studies: Vec<StudySummary>,
    pub reference_errors: Vec<ReferenceError>,
}

impl Tables {
    pub fn of(m: &Measurements, pairs: &[(Method, Method)]) -> Tables {
        let mut settings: Vec<Setting> = Vec::new();
        for st in &m.studies {
            if !settings.contains(&st.setting) {
                settings.push(st.setting);
            }
        }
        let mut fitted = Vec::new();
        for &setting in &settings {
            for metric in Metric::ALL {
                for &pair in pairs {
                    let (Some(a), Some(b)) = (
                        spread(m, setting, pair.0, metric),
                        spread(m, setting, pair.1, metric),
                    ) else {
                        continue;
                    };
                    fitted.push(Fitted {
                        setting,
                        pair,
                        metric,
                        ratio: efficiency_ratio_at(a, b, interval::LEVEL),
                        guard: off_regime((pair.0.label(), a), (pair.1.label(), b)),
                    });
                }
            }
        }
        let spreads = m
            .studies
            .iter()
            .flat_map(|st| {
                Metric::ALL.into_iter().filter_map(move |metric| {
                    let s = st.spread(metric)?;
                    Some(SpreadSummary {
                        setting: st.setting,
                        method: st.method,
                        metric,
                        final_mse: s.mse_at(s.steps.len() - 1),
                        time_slope: s.time_slope_at(interval::LEVEL),
                    })
                })
            })
            .collect();
        let acc = |v: &[Option<f64>]| {
            let v: Vec<f64> = v.iter().flatten().copied().collect();
            (!v.is_empty()).then(|| metro::stats::mean(&v))
        };
        let studies = m
            .studies
            .iter()
            .map(|st| StudySummary {
                setting: st.setting,
                method: st.method,
                missed: interval::mean(&st.missed),
                room_vs_pooled: interval::mean(&st.room_vs_pooled),
                b: interval::mean(&st.b),
                accept_large: acc(&st.accept_large),
                accept_small: acc(&st.accept_small),
            })
            .collect();
        let mut shown: Vec<Setting> = Vec::new();
        for s in &m.shown {
            if !shown.contains(&s.setting) {
                shown.push(s.setting);
            }
        }
        let reference_errors = shown
            .into_iter()
            .filter_map(|setting| {
                Some(ReferenceError {
                    setting,
                    error: reference_error(m, setting, PRIMARY)?,
                })
            })
            .collect();
        Tables {
            fitted,
            spreads,
            studies,
            reference_errors,
        }
    }

    pub fn fitted(
        &self,
        setting: Setting,
        pair: (Method, Method),
        metric: Metric,
    ) -> Option<&Fitted> {
        self.fitted
            .iter()
            .find(|f| f.setting == setting && f.pair == pair && f.metric == metric)
    }

    /// `pair.0`'s efficiency over `pair.1`'s (see [`Fitted`]).
    pub fn ratio(
        &self,
        setting: Setting,
        pair: (Method, Method),
        metric: Metric,
    ) -> Option<Estimate> {
        self.fitted(setting, pair, metric).map(|f| f.ratio)
    }

    pub fn guard(
        &self,
        setting: Setting,
        pair: (Method, Method),
        metric: Metric,
    ) -> Option<String> {
        self.fitted(setting, pair, metric)?.guard.clone()
    }

    pub fn spread(
        &self,
        setting: Setting,
        method: Method,
        metric: Metric,
    ) -> Option<&SpreadSummary> {
        self.spreads
            .iter()
            .find(|s| s.setting == setting && s.method == method && s.metric == metric)
    }

    pub fn study(&self, setting: Setting, method: Method) -> Option<&StudySummary> {
        self.studies
            .iter()
            .find(|s| s.setting == setting && s.method == method)
    }

    pub fn reference_error(&self, setting: Setting) -> Option<Estimate> {
        self.reference_errors
            .iter()
            .find(|r| r.setting == setting)
            .map(|r| r.error)
    }
}

/// One regime-map cell: PSSMLT's efficiency over path tracing's at the
/// checkpoint of `spp` samples per pixel, in the room metric.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Cell {
    pub setting: Setting,
    pub spp: usize,
    pub ratio: Estimate,
}

/// Slide 57: the fractions of lit tiles missed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Ergodicity {
    /// Mean missed without large steps, and with them.
    pub missed: Parts,
    /// Without minus with large steps.
    pub difference: Estimate,
}

/// Everything judge and draw read.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Analysis {
    pub tables: Tables,
    /// The regime map's cells (both views, every gap, every budget), and
    /// the film size's.
    pub cells: Vec<Cell>,
    /// At the map's smallest budget, one cell per gap (gap hidden), when
    /// every gap has it.
    pub few_mutations: Option<Parts>,
    /// The narrowest gap's cell over the widest's, the map's largest budget.
    pub closing_door: Option<Estimate>,
    /// At the slide's gap, the largest budget's cell over the smallest's.
    pub growing_budget: Option<Estimate>,
    /// The larger film's cell over the smaller's at the film budget.
    pub growing_film: Option<Estimate>,
    /// On `open`, the fitted ratio in every metric measured.
    pub open: Parts,
    pub ergodicity: Option<Ergodicity>,
}

impl Analysis {
    pub fn cell(&self, setting: Setting, spp: usize) -> Option<Estimate> {
        self.cells
            .iter()
            .find(|c| c.setting == setting && c.spp == spp)
            .map(|c| c.ratio)
    }

    /// PSSMLT's efficiency over path tracing's, fitted.
    pub fn fitted(&self, setting: Setting, metric: Metric) -> Option<&Fitted> {
        self.tables
            .fitted(setting, (Method::Pssmlt, Method::Pt), metric)
    }
}

pub fn analyse(run: &RunOf<LightTransport>) -> Analysis {
    let (p, m) = (&run.params, &run.measurements);
    let top = top_spp(p);
    let low = p.map_spp.iter().copied().min().unwrap_or(1);
    let hidden = p.map_setting(Scene::Door, p.gap);
    let slide = p.slide();
    let mut spps = p.map_spp.clone();
    spps.sort();
    let mut cells = Vec::new();
    let mut push = |setting: Setting, spp: usize| {
        if let Some(ratio) = cell(m, setting, spp, interval::LEVEL)
            && !cells
                .iter()
                .any(|c: &Cell| c.setting == setting && c.spp == spp)
        {
            cells.push(Cell {
                setting,
                spp,
                ratio,
            });
        }
    };
    for scene in [Scene::Door, Scene::DoorSeen] {
        for s in map_rows(p, scene) {
            for &k in &spps {
                push(s, k);
            }
        }
    }
    push(hidden, p.film_spp);
    push(slide, p.film_spp);
    let rows = map_rows(p, Scene::Door);
    let few_mutations = rows
        .iter()
        .all(|&s| cell(m, s, low, interval::LEVEL).is_some())
        .then(|| {
            Parts::of(|level| {
                rows.iter()
                    .filter_map(|&s| cell(m, s, low, level))
                    .collect()
            })
        });
    let closing_door = match (rows.first(), rows.last()) {
        (Some(narrow), Some(wide)) if narrow != wide => {
            ratio_of_cells(m, (*narrow, top), (*wide, top), interval::LEVEL)
        }
        _ => None,
    };
    let growing_budget = (low != top)
        .then(|| ratio_of_cells(m, (hidden, top), (hidden, low), interval::LEVEL))
        .flatten();
    let growing_film = (p.width != p.map_width)
        .then(|| {
            ratio_of_cells(
                m,
                (slide, p.film_spp),
                (hidden, p.film_spp),
                interval::LEVEL,
            )
        })
        .flatten()
        .map(|e| {
            if p.width > p.map_width {
                e
            } else {
                e.map(|x| 1.0 / x)
            }
        });
    let open = p.open();
    let ergodicity = match (
        m.study(hidden, Method::PssmltNoLarge),
        m.study(hidden, Method::Pssmlt),
    ) {
        (Some(p0), Some(pd)) if m.study(hidden, Method::Pt).is_some() => Some(Ergodicity {
            missed: Parts::of(|level| {
                vec![
                    interval::mean_at(&p0.missed, level),
                    interval::mean_at(&pd.missed, level),
                ]
            }),
            difference: interval::difference(&p0.missed, &pd.missed),
        }),
        _ => None,
    };
    Analysis {
        tables: Tables::of(m, &[(Method::Pssmlt, Method::Pt)]),
        cells,
        few_mutations,
        closing_door,
        growing_budget,
        growing_film,
        open: Parts::of(|level| {
            Metric::ALL
                .iter()
                .filter_map(|&mt| {
                    Some(efficiency_ratio_at(
                        spread(m, open, Method::Pssmlt, mt)?,
                        spread(m, open, Method::Pt, mt)?,
                        level,
                    ))
                })
                .collect()
        }),
        ergodicity,
    }
}

/// The spread of `method` on `setting` in `metric`.
pub fn spread(
    m: &Measurements,
    setting: Setting,
    method: Method,
    metric: Metric,
) -> Option<&Spread> {
    m.study(setting, method)?.spread(metric)
}

/// PSSMLT's efficiency over path tracing's at the checkpoint of `spp`
/// samples per pixel (a regime-map cell), in the room metric.
fn cell(m: &Measurements, setting: Setting, spp: usize, level: f64) -> Option<Estimate> {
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
fn ratio_of_cells(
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

/// The reference the error maps are drawn against is the pooled mean of
/// the runs not shown; its own error in `metric`, Var P = Σ_m (n_m − 1)
/// MSE_m / N² (N = Σ_m (n_m − 1)), from the same spreads, with its
/// jackknife interval.
fn reference_error(m: &Measurements, s: Setting, metric: Metric) -> Option<Estimate> {
    // Every unbiased method's runs on the setting, in the order measured.
    let spreads: Vec<&Spread> = m
        .studies
        .iter()
        .filter(|st| st.setting == s && st.method.unbiased())
        .filter_map(|st| st.spread(metric))
        .collect();
    let first = spreads.first()?;
    let k = first.steps.len() - 1;
    let n: Vec<f64> = spreads.iter().map(|x| x.len() as f64 - 1.0).collect();
    let total: f64 = n.iter().sum();
    let n2 = total * total;
    let sizes: Vec<usize> = spreads.iter().map(|x| x.len()).collect();
    Some(jackknife(&sizes, Scale::Log, |ix| {
        spreads
            .iter()
            .zip(&n)
            .enumerate()
            .map(|(g, (x, nm))| nm * x.mse_of(k, ix[g]))
            .sum::<f64>()
            / n2
    }))
}
