//! Intervals with a measured coverage. Every interval kind the claims use is
//! run on 2,000 simulated experiments per cell, at the replicate counts the
//! experiments use (n = 4, 6, 8, 16 runs per group; 2,000 and 10,000
//! trials for a proportion), on data like theirs (log-normal per-run MSEs
//! with σ 0.3 to 1, χ²₁-tailed squared errors, ratios of two such groups,
//! error curves with MSE ∝ 1/t): on each kind's documented domain
//! (`calibration::in_domain`) its nominal 95% interval must cover 93–97.5%.
//!
//! Each statistical check here also shows that it can fail: the
//! percentile bootstrap the jackknife-t replaced covers less than 93% at
//! four runs, cells outside the domains fall out of the band, and the
//! uncorrected "some part holds" rule gives far more than 2.5% false holds.
//!
//! The seeds are those of the `calibration` experiment's default run (seed
//! 2003), so these cells are the ones its report shows.

use metro::experiment::DEFAULT_SEED;
use metro::stats::calibration::{
    self, BAND_HI, BAND_LO, ClaimKind, ClaimSetup, Coverage, Curve, Data, Dist, Kind, Scenario,
};

const EXPERIMENTS: usize = 2000;
const SIZES: [usize; 4] = [4, 6, 8, 16];
const TRIALS: [usize; 2] = [2000, 10_000];
const SIGMAS: [f64; 3] = [0.3, 0.6, 1.0];
const PROBABILITIES: [f64; 3] = [0.01, 0.1, 0.5];

fn cover(kind: Kind, dist: Dist, n: usize) -> Coverage {
    let seed = calibration::coverage_seed(DEFAULT_SEED, kind, &dist, n);
    calibration::coverage(kind, dist, n, EXPERIMENTS, seed)
}

/// Every (kind, data, n) cell on the domain of a kind in `kinds`.
fn domain_cells(kinds: &[Kind]) -> Vec<(Kind, Dist, usize)> {
    calibration::cells(&SIGMAS, &PROBABILITIES)
        .into_iter()
        .filter(|(k, _)| kinds.contains(k))
        .flat_map(|(k, d)| {
            let sizes: &[usize] = if k == Kind::Proportion {
                &TRIALS
            } else {
                &SIZES
            };
            sizes.iter().map(move |&n| (k, d, n))
        })
        .filter(|(k, d, n)| calibration::in_domain(*k, d, *n))
        .collect()
}

/// The cells whose coverage is not in [lo, hi], one line each.
fn outside(cells: &[(Kind, Dist, usize)], lo: f64, hi: f64) -> Vec<String> {
    cells
        .iter()
        .filter_map(|&(k, d, n)| {
            let c = cover(k, d, n);
            (!(lo..=hi).contains(&c.rate())).then(|| {
                format!(
                    "{} on {} at n = {n}: {:.1}% ({} low, {} high misses)",
                    k.label(),
                    d.label(),
                    100.0 * c.rate(),
                    c.low_misses,
                    c.high_misses
                )
            })
        })
        .collect()
}

/// Student's t, Welch's t, Clopper–Pearson, the jackknife-t of a ratio of
/// means, of a ratio of spreads, of an efficiency and of an efficiency ratio: 93–97.5% on every
/// cell of their domains (the default run measures 93.5–96.9%).
#[test]
fn every_interval_kind_covers_93_to_97_5_percent_on_its_domain() {
    let cells = domain_cells(&[
        Kind::Mean,
        Kind::Difference,
        Kind::Proportion,
        Kind::RatioOfMeans,
        Kind::SdRatio,
        Kind::Efficiency,
        Kind::EfficiencyRatio,
    ]);
    assert!(cells.len() >= 40, "only {} cells", cells.len());
    let bad = outside(&cells, BAND_LO, BAND_HI);
    assert!(
        bad.is_empty(),
        "outside {BAND_LO}–{BAND_HI}:\n{}",
        bad.join("\n")
    );
}

/// The slopes' jackknife-t (`Runs::time_slope`, `Runs::steps_slope`) covers
/// a little less than the band asks: 90.4–94.6% on running-mean curves and
/// on curves whose runs differ by a factor, the time slope lowest where run
/// time jitter alone moves it (the jackknife of a median of run times is
/// rough). The `calibration` report shows it as a failing claim; this pins
/// that it gets no worse than 90%.
#[test]
fn slopes_cover_at_least_90_percent() {
    let cells = domain_cells(&[Kind::TimeSlope, Kind::StepsSlope]);
    assert!(cells.len() >= 16, "only {} cells", cells.len());
    let bad = outside(&cells, 0.90, BAND_HI);
    assert!(
        bad.is_empty(),
        "outside 0.90–{BAND_HI}:\n{}",
        bad.join("\n")
    );
}

/// The broken variant: a percentile bootstrap of a ratio of means covers
/// 84.5–85.9% at four runs a group (too narrow: the resampled spread is
/// (n−1)/n of the sample's, and its quantiles are the normal's, not t's).
#[test]
fn the_percentile_bootstrap_covers_less_than_93_percent_at_four_runs() {
    let ln = |sigma| Data::LogNormal { sigma };
    let chi = Data::ChiSquare { k: 1 };
    for d in [ln(0.3), ln(1.0), chi] {
        let dist = Dist::Two(d, d);
        let c = cover(Kind::PercentileBootstrap, dist, 4);
        assert!(
            c.rate() < 0.90,
            "{}: {:.1}%",
            dist.label(),
            100.0 * c.rate()
        );
        // The jackknife-t on the same kind of data is in the band.
        let j = cover(Kind::RatioOfMeans, dist, 4);
        assert!(
            j.rate() >= BAND_LO,
            "{}: {:.1}%",
            dist.label(),
            100.0 * j.rate()
        );
    }
}

/// The domains end where the intervals stop covering: a ratio of groups of
/// unequal spread (σ 1 against 0.3) covers 89–91%, Student's t on
/// log-normal σ = 1 runs 82–85%, and on both sides the misses are almost all
/// on one side (the interval underestimates).
#[test]
fn beyond_their_domains_intervals_cover_less() {
    let ln = |sigma| Data::LogNormal { sigma };
    for n in [4, 16] {
        let r = cover(Kind::RatioOfMeans, Dist::Two(ln(1.0), ln(0.3)), n);
        assert!(r.rate() < BAND_LO, "ratio σ 1 vs 0.3 at n = {n}: {r:?}");
        assert!(r.low_misses > 5 * r.high_misses, "{r:?}");
        let t = cover(Kind::Mean, Dist::One(ln(1.0)), n);
        assert!(t.rate() < 0.88, "mean σ 1 at n = {n}: {t:?}");
        assert!(t.low_misses > 20 * t.high_misses.max(1), "{t:?}");
    }
    // A single efficiency of running-mean curves (χ²₁ errors) is too high
    // too often: 90.3–92.0%, its misses above the truth.
    let e = cover(
        Kind::Efficiency,
        Dist::Curve(Curve::Running { sigma: 0.0 }),
        8,
    );
    assert!(
        e.rate() < BAND_LO && e.high_misses > 5 * e.low_misses,
        "{e:?}"
    );
}

/// The claim rules, their truth on the threshold, at 6 and 16 replicates
/// (16: `adaptive-photon`; the `calibration` report covers every count in
/// use, light-transport's 4 among them): false holds and
/// false fails at most 5% (nominal 2.5%; the default run measures 0–3.5%);
/// the uncorrected "some one of 7" rule, 15.8–18.6% false holds.
#[test]
fn claim_rules_keep_false_holds_and_fails_near_2_5_percent() {
    let setup = ClaimSetup {
        data: Data::LogNormal { sigma: 0.6 },
        curve: Curve::Running { sigma: 0.6 },
        tolerance: 0.5,
        margin: 2.0,
    };
    let rate = |kind, scenario, n| {
        let seed = calibration::claim_seed(DEFAULT_SEED, kind, scenario, n);
        let v = calibration::verdicts(kind, scenario, n, &setup, EXPERIMENTS, seed);
        assert_eq!(v.total(), EXPERIMENTS as u64);
        v.wrong(scenario) as f64 / v.total() as f64
    };
    for n in [6, 16] {
        for kind in [
            ClaimKind::Above,
            ClaimKind::Equals,
            ClaimKind::Differs,
            ClaimKind::Every(3),
            ClaimKind::Any(4),
            ClaimKind::Any(7),
            ClaimKind::EfficiencyAbove,
        ] {
            for scenario in [Scenario::FalseHolds, Scenario::FalseFails] {
                let r = rate(kind, scenario, n);
                assert!(
                    r <= 0.05,
                    "{} {scenario:?} at n = {n}: {:.1}%",
                    kind.label(),
                    100.0 * r
                );
            }
        }
        let old = rate(ClaimKind::AnyUncorrected(7), Scenario::FalseHolds, n);
        assert!(
            old > 0.12,
            "uncorrected some-of-7 at n = {n}: {:.1}%",
            100.0 * old
        );
    }
}
