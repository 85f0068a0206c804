//! Analyse: every efficiency ratio between the four samplers on every
//! setting ([`Tables`], light-transport's), and the ratios of ratios the
//! film-size and gap claims compare, computed once.

use serde::{Deserialize, Serialize};

use metro::experiment::RunOf;
use metro::stats::Estimate;
use metro::stats::interval::{self, Scale, jackknife_at};

use crate::light_transport::analyse::{Tables, spread};
use crate::light_transport::{Measurements, Method, Setting};

use super::judge::PRIMARY;
use super::{Bidirectional, SAMPLERS};

/// Everything judge and draw read.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Analysis {
    /// Every ordered pair of samplers on every setting, in both metrics.
    pub tables: Tables,
    /// PSSMLT over BDPT / BDPT on the largest film over the same on the
    /// smallest.
    pub film_growth: Option<Estimate>,
    /// The ratio at the narrowest gap over the widest: BDPT / path tracing,
    /// then PSSMLT over BDPT / BDPT.
    pub gap_closing: Vec<Option<Estimate>>,
    /// The most efficient sampler at the slide pair (primary metric).
    pub best_sampler: Option<Method>,
}

/// The pairs the gap claims compare, in the order of `gap_closing`.
pub const GAP_PAIRS: [(Method, Method); 2] = [
    (Method::Bdpt, Method::Pt),
    (Method::PssmltBdpt, Method::Bdpt),
];

pub fn analyse(run: &RunOf<Bidirectional>) -> Analysis {
    let (p, m) = (&run.params, &run.measurements);
    let pairs: Vec<(Method, Method)> = SAMPLERS
        .iter()
        .flat_map(|&a| {
            SAMPLERS
                .iter()
                .filter(move |&&b| b != a)
                .map(move |&b| (a, b))
        })
        .collect();
    let tables = Tables::of(m, &pairs);
    let films = p.film_rows();
    let film_growth = match (films.first(), films.last()) {
        (Some(&small), Some(&large)) if small != large => ratio_of_ratios(
            m,
            (large, small),
            (Method::PssmltBdpt, Method::Bdpt),
            interval::LEVEL,
        ),
        _ => None,
    };
    let rows = p.gap_rows();
    let gap_closing = match (rows.first(), rows.last()) {
        (Some(&narrow), Some(&wide)) if narrow != wide => GAP_PAIRS
            .iter()
            .map(|&pair| ratio_of_ratios(m, (narrow, wide), pair, interval::LEVEL))
            .collect(),
        _ => Vec::new(),
    };
    let best_sampler = ranked(&tables, p.slide()).first().map(|&(a, _)| a);
    Analysis {
        tables,
        film_growth,
        gap_closing,
        best_sampler,
    }
}

/// The samplers measured on `s` by efficiency over path tracing's (primary
/// metric), highest first.
pub fn ranked(t: &Tables, s: Setting) -> Vec<(Method, f64)> {
    let mut order: Vec<(Method, f64)> = SAMPLERS
        .iter()
        .filter_map(|&a| {
            let e = if a == Method::Pt {
                1.0
            } else {
                t.ratio(s, (a, Method::Pt), PRIMARY)?.value
            };
            Some((a, e))
        })
        .collect();
    order.sort_by(|a, b| b.1.total_cmp(&a.1));
    order
}

/// The ratio `(a over b on sa) / (a over b on sb)`, jackknife-t over the
/// four groups of runs (log scale).
fn ratio_of_ratios(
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
