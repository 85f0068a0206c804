//! Every interval the calibration report states, computed once: each cell's
//! coverage with its Clopper–Pearson interval, each claim rule's shares of
//! wrong verdicts, and every claim's parts at 95% and at the Bonferroni
//! level.

use serde::Serialize;

use metro::experiment::RunOf;
use metro::stats::Estimate;
use metro::stats::calibration::{self, ClaimKind, Dist, Kind};
use metro::verdict::Parts;

use super::{Calibration, ClaimCell, CoverageCell, Measurements, stand_in};

/// One cell of the coverage table.
#[derive(Debug, Clone, Serialize)]
pub struct CoverageOf {
    pub kind: Kind,
    /// The function that computes it, and the data, as the report names them.
    pub api: String,
    pub dist: Dist,
    pub data: String,
    pub n: usize,
    pub in_domain: bool,
    /// covered / total.
    pub coverage: f64,
    /// The coverage with its 95% Clopper–Pearson interval.
    pub estimate: Estimate,
    pub low_misses: u64,
    pub high_misses: u64,
    pub total: u64,
}

/// Cells of the coverage table judged together: indices into
/// [`Analysis::coverage`] and their coverages at both levels.
#[derive(Debug, Clone, Serialize)]
pub struct CoverageGroup {
    pub cells: Vec<usize>,
    pub parts: Parts,
    /// The cells of lowest and highest coverage.
    pub lowest: usize,
    pub highest: usize,
}

/// One interval kind in use: its cells inside its domain and beyond it.
#[derive(Debug, Clone, Serialize)]
pub struct KindCoverage {
    pub kind: Kind,
    pub sizes: Vec<usize>,
    pub inside: Option<CoverageGroup>,
    pub outside: Option<CoverageGroup>,
    /// The distributions of the cells beyond the domain, by label.
    pub outside_dists: Vec<String>,
}

/// One row of the false-rates table: shares of verdicts with 95% intervals.
#[derive(Debug, Clone, Serialize)]
pub struct RuleCell {
    pub kind: ClaimKind,
    pub n: usize,
    /// Holds with the claim false on its threshold, fails with it true there.
    pub false_holds: Estimate,
    pub false_fails: Estimate,
}

/// One claim rule at every simulated n.
#[derive(Debug, Clone, Serialize)]
pub struct RuleRates {
    pub kind: ClaimKind,
    /// The largest share of false holds and of false fails, and the n of each.
    pub worst_false_holds: Option<(usize, f64)>,
    pub worst_false_fails: Option<(usize, f64)>,
    /// The uncorrected rule: its false holds at each n. Every other rule:
    /// false holds then false fails at each n.
    pub parts: Parts,
}

/// How often a claim true by the margin is decided at the smallest n.
#[derive(Debug, Clone, Serialize)]
pub struct MarginDecided {
    pub n: usize,
    pub total: u64,
    /// The share that holds, with its 95% interval.
    pub holds: Estimate,
    pub holds_share: f64,
    pub unresolved_share: f64,
    pub fails_share: f64,
}

/// One experiment at its own replicate counts.
#[derive(Debug, Clone, Serialize)]
pub struct ExperimentTrust {
    pub experiment: String,
    /// "parameter = n" for each of its replicate counts.
    pub counts: Vec<String>,
    /// Coverage cells (indices into [`Analysis::coverage`]) in their domains.
    pub coverage_cells: Vec<usize>,
    /// Claim-rule cells judged (every rule at the experiment's n).
    pub rule_cells: usize,
    /// The coverage cell of lowest coverage.
    pub lowest: Option<usize>,
    /// Where a smaller simulated n stands in for the experiment's.
    pub stand_ins: Vec<String>,
    /// Coverages, then the rules' false holds.
    pub parts: Parts,
}

/// Every statistic `calibration` states.
#[derive(Debug, Clone, Serialize)]
pub struct Analysis {
    pub coverage: Vec<CoverageOf>,
    /// Each kind in use, in [`Kind::ALL`]'s order.
    pub kinds: Vec<KindCoverage>,
    /// The percentile bootstrap at its smallest n: (n, its cells).
    pub broken: Option<(usize, CoverageGroup)>,
    /// The replicate counts claims were simulated at.
    pub claim_sizes: Vec<usize>,
    pub rule_cells: Vec<RuleCell>,
    pub rules: Vec<RuleRates>,
    pub margin: Option<MarginDecided>,
    pub experiments: Vec<ExperimentTrust>,
}

/// `cells`' coverages as one claim's parts, with its extremes.
fn group(m: &Measurements, cells: &[&CoverageCell]) -> Option<CoverageGroup> {
    let index = |c: &CoverageCell| {
        m.coverage
            .iter()
            .position(|x| std::ptr::eq(x, c))
            .expect("a cell of the table")
    };
    let lowest = cells
        .iter()
        .min_by(|a, b| a.coverage.rate().total_cmp(&b.coverage.rate()))?;
    let highest = cells
        .iter()
        .max_by(|a, b| a.coverage.rate().total_cmp(&b.coverage.rate()))?;
    Some(CoverageGroup {
        cells: cells.iter().map(|c| index(c)).collect(),
        parts: Parts::of(|level| {
            cells
                .iter()
                .map(|c| c.coverage.estimate_at(level))
                .collect()
        }),
        lowest: index(lowest),
        highest: index(highest),
    })
}

fn coverage_of(c: &CoverageCell) -> CoverageOf {
    CoverageOf {
        kind: c.kind,
        api: c.kind.api().into(),
        dist: c.dist,
        data: c.dist.label(),
        n: c.n,
        in_domain: calibration::in_domain(c.kind, &c.dist, c.n),
        coverage: c.coverage.rate(),
        estimate: c.coverage.estimate(),
        low_misses: c.coverage.low_misses,
        high_misses: c.coverage.high_misses,
        total: c.coverage.total,
    }
}

fn kind_coverage(m: &Measurements, kind: Kind) -> KindCoverage {
    let (inside, outside): (Vec<&CoverageCell>, Vec<&CoverageCell>) = m
        .cells(kind)
        .partition(|c| calibration::in_domain(kind, &c.dist, c.n));
    let mut outside_dists: Vec<String> = outside.iter().map(|c| c.dist.label()).collect();
    outside_dists.dedup();
    KindCoverage {
        kind,
        sizes: m.sizes(kind),
        inside: group(m, &inside),
        outside: group(m, &outside),
        outside_dists,
    }
}

fn rule_rates(m: &Measurements, kind: ClaimKind) -> RuleRates {
    let rows: Vec<&ClaimCell> = m.claims.iter().filter(|c| c.kind == kind).collect();
    let worst = |f: fn(&ClaimCell) -> (u64, u64)| {
        rows.iter()
            .map(|c| {
                let (k, t) = f(c);
                (c.n, k as f64 / t as f64)
            })
            .max_by(|a, b| a.1.total_cmp(&b.1))
    };
    let parts = if let ClaimKind::AnyUncorrected(_) = kind {
        Parts::of(|level| {
            rows.iter()
                .map(|c| c.false_holds.share_at(c.false_holds.holds, level))
                .collect()
        })
    } else {
        Parts::of(|level| {
            rows.iter()
                .flat_map(|c| {
                    [
                        c.false_holds.share_at(c.false_holds.holds, level),
                        c.false_fails.share_at(c.false_fails.fails, level),
                    ]
                })
                .collect()
        })
    };
    RuleRates {
        kind,
        worst_false_holds: worst(|c| (c.false_holds.holds, c.false_holds.total())),
        worst_false_fails: worst(|c| (c.false_fails.fails, c.false_fails.total())),
        parts,
    }
}

/// Each experiment at its own replicate counts: the coverage cells of the
/// kinds it uses (at the largest simulated n not above its own), and every
/// claim rule's false holds there.
fn experiments(m: &Measurements) -> Vec<ExperimentTrust> {
    let ns = m.claim_sizes();
    let mut names: Vec<&str> = Vec::new();
    for r in &m.replicates {
        if !names.contains(&r.experiment.as_str()) {
            names.push(&r.experiment);
        }
    }
    let rules: Vec<ClaimKind> = m
        .claim_kinds()
        .into_iter()
        .filter(|k| !matches!(k, ClaimKind::AnyUncorrected(_)))
        .collect();
    let mut out = Vec::new();
    for name in names {
        let rows: Vec<_> = m
            .replicates
            .iter()
            .filter(|r| r.experiment == name)
            .collect();
        let mut cells: Vec<&CoverageCell> = Vec::new();
        let mut rule_cells: Vec<&ClaimCell> = Vec::new();
        let mut notes = Vec::new();
        for r in &rows {
            for &kind in &r.kinds {
                let Some(at) = stand_in(&m.sizes(kind), r.full) else {
                    continue;
                };
                if at != r.full {
                    notes.push(format!("{} at n = {at} for its {}", kind.label(), r.full));
                }
                for c in m.cells(kind).filter(|c| c.n == at) {
                    if calibration::in_domain(kind, &c.dist, c.n) && !cells.contains(&c) {
                        cells.push(c);
                    }
                }
            }
            if let Some(at) = stand_in(&ns, r.full) {
                if at != r.full {
                    notes.push(format!("claim rules at n = {at} for its {}", r.full));
                }
                for &k in &rules {
                    if let Some(c) = m.claim(k, at)
                        && !rule_cells.contains(&c)
                    {
                        rule_cells.push(c);
                    }
                }
            }
        }
        if cells.is_empty() && rule_cells.is_empty() {
            continue;
        }
        notes.dedup();
        let index = |c: &CoverageCell| {
            m.coverage
                .iter()
                .position(|x| std::ptr::eq(x, c))
                .expect("a cell of the table")
        };
        let lowest = cells
            .iter()
            .min_by(|a, b| a.coverage.rate().total_cmp(&b.coverage.rate()))
            .map(|c| index(c));
        out.push(ExperimentTrust {
            experiment: name.to_string(),
            counts: rows
                .iter()
                .map(|r| format!("{} = {}", r.parameter, r.full))
                .collect(),
            coverage_cells: cells.iter().map(|c| index(c)).collect(),
            rule_cells: rule_cells.len(),
            lowest,
            stand_ins: notes,
            parts: Parts::of(|level| {
                cells
                    .iter()
                    .map(|c| c.coverage.estimate_at(level))
                    .chain(
                        rule_cells
                            .iter()
                            .map(|c| c.false_holds.share_at(c.false_holds.holds, level)),
                    )
                    .collect()
            }),
        });
    }
    out
}

pub fn analyse(run: &RunOf<Calibration>) -> Analysis {
    let m = &run.measurements;
    let broken = m
        .sizes(Kind::PercentileBootstrap)
        .first()
        .copied()
        .and_then(|n0| {
            let cells: Vec<&CoverageCell> = m
                .cells(Kind::PercentileBootstrap)
                .filter(|c| c.n == n0)
                .collect();
            group(m, &cells).map(|g| (n0, g))
        });
    let ns = m.claim_sizes();
    let margin = ns
        .first()
        .and_then(|&n| m.claim(ClaimKind::Above, n))
        .map(|c| {
            let v = &c.margin;
            MarginDecided {
                n: c.n,
                total: v.total(),
                holds: v.share(v.holds),
                holds_share: v.holds as f64 / v.total() as f64,
                unresolved_share: v.unresolved as f64 / v.total() as f64,
                fails_share: v.fails as f64 / v.total() as f64,
            }
        });
    let mut rule_cells = Vec::new();
    for kind in m.claim_kinds() {
        for &n in &ns {
            let Some(c) = m.claim(kind, n) else { continue };
            rule_cells.push(RuleCell {
                kind,
                n,
                false_holds: c.false_holds.share(c.false_holds.holds),
                false_fails: c.false_fails.share(c.false_fails.fails),
            });
        }
    }
    Analysis {
        coverage: m.coverage.iter().map(coverage_of).collect(),
        kinds: Kind::ALL
            .into_iter()
            .filter(|&k| k != Kind::PercentileBootstrap)
            .map(|k| kind_coverage(m, k))
            .collect(),
        broken,
        claim_sizes: ns,
        rule_cells,
        rules: m
            .claim_kinds()
            .into_iter()
            .map(|k| rule_rates(m, k))
            .collect(),
        margin,
        experiments: experiments(m),
    }
}

impl Analysis {
    /// The coverage of `kind` on `dist` at `n`, if simulated.
    pub fn cell(&self, kind: Kind, dist: &Dist, n: usize) -> Option<&CoverageOf> {
        self.coverage
            .iter()
            .find(|c| c.kind == kind && c.dist == *dist && c.n == n)
    }
}
