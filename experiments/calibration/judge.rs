//! The calibration's verdicts: the analysis' coverages against the band,
//! its false-rate shares against the limit.

use metro::stats::calibration::{BAND_HI, BAND_LO, ClaimKind, Kind};
use metro::verdict::Claim;

use super::analyse::{Analysis, CoverageGroup};
use super::{Params, pct, pct_ci};

/// A claim id's words from a kind's Rust name: `RatioOfMeans` →
/// `ratio-of-means`, `Every(3)` → `every-3`.
fn slug(name: &str) -> String {
    let mut s = String::new();
    for ch in name.chars() {
        if ch.is_ascii_uppercase() {
            if !s.is_empty() {
                s.push('-');
            }
            s.push(ch.to_ascii_lowercase());
        } else if ch == '(' {
            s.push('-');
        } else if ch.is_ascii_alphanumeric() {
            s.push(ch);
        }
    }
    s
}

/// Evidence of a claim over coverage cells: how many, and the extremes.
fn describe(p: &Params, a: &Analysis, g: &CoverageGroup) -> String {
    let (lo, hi) = (&a.coverage[g.lowest], &a.coverage[g.highest]);
    format!(
        "{} cells of {} simulated experiments each; lowest {} at n = {}: {}%, highest {} at n = {}: {}% (Clopper–Pearson intervals, Bonferroni for fails)",
        g.cells.len(),
        p.experiments,
        lo.data,
        lo.n,
        pct_ci(&lo.estimate),
        hi.data,
        hi.n,
        pct_ci(&hi.estimate)
    )
}

pub fn judge(p: &Params, a: &Analysis) -> Vec<Claim> {
    let band = format!("{}–{}%", pct(BAND_LO), pct(BAND_HI));
    let mut claims = Vec::new();
    let in_band = |claim: String, g: &CoverageGroup| {
        Claim::every_of(
            claim,
            &g.parts,
            |_, e| e.within(BAND_LO, BAND_HI),
            describe(p, a, g),
        )
    };

    // 1. Each kind in use, on its domain; and beyond it.
    for k in &a.kinds {
        let kind = k.kind;
        let sizes: Vec<String> = k.sizes.iter().map(|n| n.to_string()).collect();
        let what = if kind == Kind::Proportion {
            "trials"
        } else {
            "runs"
        };
        let id = slug(&format!("{kind:?}"));
        if let Some(g) = &k.inside {
            claims.push(
                in_band(
                    format!(
                        "`{}` ({}) covers {band} on its domain ({}) at {what} = {}",
                        kind.api(),
                        kind.label(),
                        metro::stats::calibration::domain(kind),
                        sizes.join(", ")
                    ),
                    g,
                )
                .id(&format!("coverage-{id}-in-domain")),
            );
        }
        if let Some(g) = &k.outside {
            claims.push(
                in_band(
                    format!(
                        "`{}` covers {band} beyond its domain too ({})",
                        kind.api(),
                        k.outside_dists.join("; ")
                    ),
                    g,
                )
                .id(&format!("coverage-{id}-beyond-domain")),
            );
        }
    }

    // 2. The broken variant: the coverage test can fail.
    if let Some((n0, g)) = &a.broken {
        claims.push(
            Claim::every_of(
                format!(
                    "The percentile bootstrap that the jackknife-t replaced covers less than {}% at n = {n0} (the test catches a broken interval)",
                    pct(BAND_LO)
                ),
                &g.parts,
                |_, e| e.below(BAND_LO),
                describe(p, a, g),
            )
            .id("coverage-percentile-bootstrap-broken"),
        );
    }

    // 3. Each claim rule's worst cases, at every simulated n.
    let limit = p.false_rate_limit;
    let ns_text: Vec<String> = a.claim_sizes.iter().map(|n| n.to_string()).collect();
    let worst = |w: Option<(usize, f64)>| {
        w.map_or(String::new(), |(n, r)| format!("{}% at n = {n}", pct(r)))
    };
    for r in &a.rules {
        let kind = r.kind;
        let evidence = format!(
            "{} simulated claims per cell, parts ratios of means of log-normal σ {} groups; worst false holds {}, worst false fails {}",
            p.claim_experiments,
            p.claim_sigma,
            worst(r.worst_false_holds),
            worst(r.worst_false_fails)
        );
        let id = slug(&format!("{kind:?}"));
        if let ClaimKind::AnyUncorrected(_) = kind {
            claims.push(
                Claim::every_of(
                    format!(
                        "The uncorrected rule \"{}\" gives false holds above {}% at n = {} (the rule Claim::any replaced is broken)",
                        kind.label(),
                        pct(limit),
                        ns_text.join(", ")
                    ),
                    &r.parts,
                    |_, e| e.above(limit),
                    evidence,
                )
                .id(&format!("rule-{id}-broken")),
            );
            continue;
        }
        claims.push(
            Claim::every_of(
                format!(
                    "\"{}\": false holds and false fails both below {}% at n = {}",
                    kind.label(),
                    pct(limit),
                    ns_text.join(", ")
                ),
                &r.parts,
                |_, e| e.below(limit),
                evidence,
            )
            .id(&format!("rule-{id}-false-rates")),
        );
    }

    // 4. Why four runs do not decide a claim.
    if let Some(v) = &a.margin {
        claims.push(
            Claim::new(
                format!(
                    "With n = {} runs per group, a ratio truly {}× above 1 is decided (holds) in fewer than half of the experiments",
                    v.n, p.margin
                ),
                v.holds.below(0.5),
                format!(
                    "{} simulated claims: {}% hold, {}% unresolved, {}% fail",
                    v.total,
                    pct(v.holds_share),
                    pct(v.unresolved_share),
                    pct(v.fails_share)
                ),
            )
            .id("few-runs-rarely-decide"),
        );
    }

    // 5. Each experiment, at its own replicate counts.
    for e in &a.experiments {
        let low = e.lowest.map_or(String::new(), |i| {
            let c = &a.coverage[i];
            format!(
                "; lowest coverage {} on {} at n = {}: {}%",
                c.kind.label(),
                c.data,
                c.n,
                pct(c.coverage)
            )
        });
        let cells = e.coverage_cells.len();
        claims.push(
            Claim::every_of(
                format!(
                    "`{}` ({}): the intervals its verdicts use cover {band} on their domains, and no claim rule gives false holds above {}% at its replicate count",
                    e.experiment,
                    e.counts.join(", "),
                    pct(limit)
                ),
                &e.parts,
                |i, x| {
                    if i < cells {
                        x.within(BAND_LO, BAND_HI)
                    } else {
                        x.below(limit)
                    }
                },
                format!(
                    "{} coverage cells and {} claim-rule cells{low}{}",
                    cells,
                    e.rule_cells,
                    if e.stand_ins.is_empty() {
                        String::new()
                    } else {
                        format!(
                            "; stand-ins (the largest simulated n below): {}",
                            e.stand_ins.join(", ")
                        )
                    }
                ),
            )
            .id(&format!("experiment-{}", e.experiment)),
        );
    }
    claims
}

#[cfg(test)]
mod tests {
    use super::slug;

    #[test]
    fn slugs_are_claim_id_words() {
        assert_eq!(slug("RatioOfMeans"), "ratio-of-means");
        assert_eq!(slug("Every(3)"), "every-3");
        assert_eq!(slug("AnyUncorrected(4)"), "any-uncorrected-4");
    }
}
