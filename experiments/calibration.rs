//! How far to trust a verdict. Every verdict of the other experiments rests
//! on a 95% interval over a few replicates (4 to 16 runs or seeds, up to
//! 100 for the cheap 1D studies): Student's t, Welch's t, Clopper–Pearson,
//! the jackknife-t of ratios, efficiencies and slopes. Here each kind is run
//! on thousands of simulated experiments whose truth is known, at the
//! experiments' sample sizes and on data like theirs (log-normal per-run
//! MSEs, χ²₁-tailed squared errors, error curves with MSE ∝ 1/t), and the
//! report shows how often its interval really contains the truth: the
//! coverage table, inside each kind's documented domain and beyond it.
//!
//! Then each claim rule of `metro::verdict` is simulated with its truth
//! sitting exactly on the threshold: how often it says "holds" when the
//! claim is (just) false, "fails" when it is (just) true, and how often a
//! claim true by a factor of two is decided at all — which is why four runs
//! do not decide a claim. The machinery is `metro::stats::calibration`.

use serde::{Deserialize, Serialize};

use metro::error::Result;
use metro::experiment::{Ctx, Experiment, RunOf};
use metro::params::{ParamSet, above, in_range, left_open, list, open};
use metro::plot::{Corner, Line, LineChart};
use metro::report::Report;
use metro::stats::Estimate;
use metro::stats::calibration::{
    self, BAND_HI, BAND_LO, ClaimKind, ClaimSetup, Coverage, Curve, Data, Dist, Kind, Scenario,
    Verdicts,
};
use metro::verdict::{Claim, Status, Test};

metro::params! {
    /// Parameters of `calibration`.
    pub struct Params (quick) {
        /// Simulated experiments per cell of the coverage table (kind ×
        /// distribution × n); each cell's coverage gets a Clopper–Pearson
        /// interval about ±1% wide at 2,000.
        experiments: usize = if quick { 200 } else { 2000 }, in_range(10, 1_000_000);
        /// Runs per group of a simulated experiment: the replicate counts
        /// of the experiments that compare a few expensive runs.
        sizes: Vec<usize> = if quick { vec![4, 8] } else { vec![4, 6, 8, 16] },
            list(1, 12, in_range(2, 1000));
        /// Log-normal σ of the simulated per-run values (0.3: close to
        /// normal; 1: runs a factor e apart are common).
        sigmas: Vec<f64> = vec![0.3, 0.6, 1.0], list(1, 6, left_open(0.0, 3.0));
        /// Trials of the simulated proportions (the experiments count
        /// thousands of runs or millions of photon paths).
        trials: Vec<usize> = if quick { vec![16, 2000] } else { vec![16, 2000, 10_000] },
            list(1, 8, in_range(1, 100_000_000));
        /// Probabilities of the simulated proportions.
        probabilities: Vec<f64> = vec![0.01, 0.1, 0.5], list(1, 6, open(0.0, 1.0));
        /// Simulated claims per cell of the false-rates table (claim kind ×
        /// n × where the truth sits).
        claim_experiments: usize = if quick { 200 } else { 2000 }, in_range(10, 1_000_000);
        /// Claims are simulated at each replicate count the experiments use
        /// (full runs) up to this one.
        claim_max_n: usize = if quick { 8 } else { 48 }, in_range(2, 1000);
        /// Log-normal σ of each group behind a simulated claim's ratios, and
        /// of the per-run factor of its running-mean curves.
        claim_sigma: f64 = 0.6, left_open(0.0, 3.0);
        /// Half-width of the band of "equals" and "differs" around 1.
        tolerance: f64 = 0.5, open(0.0, 1.0);
        /// "True with a margin": a true part's ratio is this factor past its
        /// threshold.
        margin: f64 = 2.0, above(1.0);
        /// Parts of the simulated "every part holds" claim.
        every_parts: usize = 3, in_range(2, 50);
        /// Parts of the simulated "some part holds" claims (the issue
        /// measured 11% and 17% false holds for the uncorrected rule at 4
        /// and 7).
        any_parts: Vec<usize> = vec![4, 7], list(1, 4, in_range(2, 50));
        /// A claim rule is trusted when its worst-case false holds and false
        /// fails stay below this share (the 95% interval's one side is
        /// built for 2.5%).
        false_rate_limit: f64 = 0.05, open(0.0, 1.0);
    }
}

/// One replicate count of one experiment, and the interval kinds its
/// verdicts rest on.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Replicates {
    pub experiment: String,
    /// The parameter that sets it.
    pub parameter: String,
    pub full: usize,
    pub quick: usize,
    pub kinds: Vec<Kind>,
}

/// The replicate counts of every experiment, read from their parameters'
/// defaults, with the interval kinds their claims use (from reading their
/// `judge`; `TimeSlope` wherever an equal-time claim passes the MSE ∝ 1/t
/// guard; proportions of photon paths are over 10⁵–10⁶ paths, not runs).
pub fn replicates_in_use() -> Vec<Replicates> {
    use Kind::*;
    let row =
        |experiment: &str, parameter: &str, n: fn(bool) -> usize, kinds: &[Kind]| Replicates {
            experiment: experiment.into(),
            parameter: parameter.into(),
            full: n(false),
            quick: n(true),
            kinds: kinds.to_vec(),
        };
    vec![
        row(
            "mutate-mix",
            "runs",
            |q| crate::mutate_mix::Params::defaults(q).runs,
            &[Mean, Difference, EfficiencyRatio, TimeSlope],
        ),
        row(
            "mutate-mix",
            "sweep_runs",
            |q| crate::mutate_mix::Params::defaults(q).sweep_runs,
            &[Mean, Difference, RatioOfMeans],
        ),
        row(
            "mutate-mix",
            "regime_runs",
            |q| crate::mutate_mix::Params::defaults(q).regime_runs,
            &[Mean, Difference],
        ),
        row(
            "ergodicity",
            "runs",
            |q| crate::ergodicity::Params::defaults(q).runs,
            &[Mean, RatioOfMeans],
        ),
        row(
            "integration",
            "runs",
            |q| crate::integration::Params::defaults(q).runs,
            &[EfficiencyRatio, TimeSlope, StepsSlope],
        ),
        row(
            "startup-bias",
            "runs",
            |q| crate::startup_bias::Params::defaults(q).runs,
            &[Proportion],
        ),
        row(
            "motion-blur",
            "setup.seeds",
            |q| crate::motion_blur::Params::defaults(q).setup.seeds,
            &[Mean, RatioOfMeans, EfficiencyRatio, TimeSlope],
        ),
        row(
            "motion-blur",
            "regime_seeds",
            |q| crate::motion_blur::Params::defaults(q).regime_seeds,
            &[RatioOfMeans],
        ),
        row(
            "exponential-mutation",
            "setup.seeds",
            |q| crate::exponential_mutation::Params::defaults(q).setup.seeds,
            &[Difference, RatioOfMeans, EfficiencyRatio, TimeSlope],
        ),
        row(
            "light-transport",
            "replicates",
            |q| crate::light_transport::Params::defaults(q).replicates,
            &[EfficiencyRatio, TimeSlope],
        ),
        row(
            "light-transport",
            "sweep_replicates",
            |q| crate::light_transport::Params::defaults(q).sweep_replicates,
            &[Mean, Difference, RatioOfMeans, EfficiencyRatio],
        ),
        row(
            "adaptive-photon",
            "runs",
            |q| crate::adaptive_photon::Params::defaults(q).runs,
            &[
                Mean,
                Difference,
                Proportion,
                RatioOfMeans,
                SdRatio,
                EfficiencyRatio,
                TimeSlope,
            ],
        ),
        row(
            "stability",
            "runs",
            |q| crate::stability::Params::defaults(q).runs,
            &[Mean, Difference],
        ),
        row(
            "stability",
            "stiff_runs",
            |q| crate::stability::Params::defaults(q).stiff_runs,
            &[Mean],
        ),
    ]
}

/// One cell of the coverage table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CoverageCell {
    pub kind: Kind,
    pub dist: Dist,
    /// Runs per group (trials, for a proportion).
    pub n: usize,
    pub coverage: Coverage,
}

/// One row of the false-rates table: a claim kind at n runs per group.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ClaimCell {
    pub kind: ClaimKind,
    pub n: usize,
    /// Verdicts with the claim false on its threshold (holds are wrong)…
    pub false_holds: Verdicts,
    /// …with the claim true on its threshold (fails are wrong)…
    pub false_fails: Verdicts,
    /// …and with the claim true by the margin.
    pub margin: Verdicts,
}

/// Everything `calibration` measured.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Measurements {
    pub replicates: Vec<Replicates>,
    pub setup: ClaimSetup,
    pub coverage: Vec<CoverageCell>,
    pub claims: Vec<ClaimCell>,
}

impl Measurements {
    fn cells(&self, kind: Kind) -> impl Iterator<Item = &CoverageCell> {
        self.coverage.iter().filter(move |c| c.kind == kind)
    }

    /// The distributions of `kind`, in table order.
    fn dists(&self, kind: Kind) -> Vec<Dist> {
        let mut out: Vec<Dist> = Vec::new();
        for c in self.cells(kind) {
            if !out.contains(&c.dist) {
                out.push(c.dist);
            }
        }
        out
    }

    /// The sizes at which `kind` was simulated, ascending.
    fn sizes(&self, kind: Kind) -> Vec<usize> {
        let mut n: Vec<usize> = self.cells(kind).map(|c| c.n).collect();
        n.sort_unstable();
        n.dedup();
        n
    }

    fn cell(&self, kind: Kind, dist: &Dist, n: usize) -> Option<&CoverageCell> {
        self.cells(kind).find(|c| c.dist == *dist && c.n == n)
    }

    fn claim(&self, kind: ClaimKind, n: usize) -> Option<&ClaimCell> {
        self.claims.iter().find(|c| c.kind == kind && c.n == n)
    }

    fn claim_kinds(&self) -> Vec<ClaimKind> {
        let mut out: Vec<ClaimKind> = Vec::new();
        for c in &self.claims {
            if !out.contains(&c.kind) {
                out.push(c.kind);
            }
        }
        out
    }

    fn claim_sizes(&self) -> Vec<usize> {
        let mut n: Vec<usize> = self.claims.iter().map(|c| c.n).collect();
        n.sort_unstable();
        n.dedup();
        n
    }
}

/// The replicate counts at which claims are simulated: every full-run count
/// of the experiments up to `max`.
fn claim_sizes(replicates: &[Replicates], max: usize) -> Vec<usize> {
    let mut n: Vec<usize> = replicates
        .iter()
        .map(|r| r.full)
        .filter(|&n| n <= max)
        .collect();
    n.sort_unstable();
    n.dedup();
    n
}

/// The claim kinds simulated.
fn claim_kinds(p: &Params) -> Vec<ClaimKind> {
    let mut out = vec![
        ClaimKind::Above,
        ClaimKind::Equals,
        ClaimKind::Differs,
        ClaimKind::Every(p.every_parts),
    ];
    out.extend(p.any_parts.iter().map(|&k| ClaimKind::Any(k)));
    out.push(ClaimKind::EfficiencyAbove);
    out.extend(p.any_parts.iter().map(|&k| ClaimKind::AnyUncorrected(k)));
    out
}

pub struct Calibration;

/// ✅ in the band, ❌ outside it, ⚠️ undecided, from the Clopper–Pearson
/// interval of the coverage.
fn mark(s: Status) -> &'static str {
    match s {
        Status::Holds => "✅",
        Status::Fails => "❌",
        Status::Unresolved => "⚠️",
    }
}

fn pct(x: f64) -> String {
    format!("{:.1}", 100.0 * x)
}

fn pct_ci(e: &Estimate) -> String {
    format!("{} [{}, {}]", pct(e.value), pct(e.lo), pct(e.hi))
}

/// The largest of `sizes` not above `n`.
fn stand_in(sizes: &[usize], n: usize) -> Option<usize> {
    sizes.iter().copied().filter(|&s| s <= n).max()
}

/// A claim kind's name in a figure's legend.
fn short(kind: ClaimKind) -> String {
    match kind {
        ClaimKind::Above => "ratio > 1".into(),
        ClaimKind::Equals => "ratio = 1 ± tolerance".into(),
        ClaimKind::Differs => "ratio ≠ 1 ± tolerance".into(),
        ClaimKind::Every(k) => format!("every one of {k}"),
        ClaimKind::Any(k) => format!("some one of {k}"),
        ClaimKind::AnyUncorrected(k) => format!("some one of {k}, uncorrected"),
        ClaimKind::EfficiencyAbove => "efficiency ratio > 1".into(),
    }
}

/// A chart's x range from `x0` to `x1` widened by `share` of itself on the
/// right (on the log scale when `log`), so the legend can sit beside the
/// curves.
fn room(x0: f64, x1: f64, log: bool, share: f64) -> f64 {
    if log {
        10f64.powf(x1.log10() + share * (x1.log10() - x0.log10()))
    } else {
        x1 + share * (x1 - x0)
    }
}

/// The corner of `chart` whose legend box would hide the fewest points of
/// its lines (sampled along each segment), for charts whose curves may lie
/// anywhere.
fn legend_corner(chart: &LineChart) -> Corner {
    let axis = |v: f64, log: bool| if log { v.log10() } else { v };
    let pts: Vec<Vec<(f64, f64)>> = chart
        .lines
        .iter()
        .map(|l| {
            l.points
                .iter()
                .map(|&(x, y)| (axis(x, chart.log_x), axis(y, chart.log_y)))
                .filter(|p| p.0.is_finite() && p.1.is_finite())
                .collect()
        })
        .collect();
    let span = |v: &mut dyn Iterator<Item = f64>| {
        let (lo, hi) = v.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
            (a.min(x), b.max(x))
        });
        let pad = 0.04 * (hi - lo).max(1e-9);
        (lo - pad, hi + pad)
    };
    let (x0, x1) = span(&mut pts.iter().flatten().map(|p| p.0));
    let (y0, y1) = span(
        &mut pts
            .iter()
            .flatten()
            .map(|p| p.1)
            .chain(
                chart
                    .lines
                    .iter()
                    .flat_map(|l| l.band.iter().flat_map(|b| [b.1, b.2])),
            )
            .chain(chart.hlines.iter().map(|h| h.0)),
    );
    let labels = chart
        .lines
        .iter()
        .map(|l| l.name.chars().count())
        .chain(chart.hlines.iter().map(|h| h.1.chars().count()));
    let entries = chart.lines.len() + chart.hlines.len();
    // The legend's size as a share of the plotting area (about 800 × 440
    // pixels, 14-pixel labels).
    let w = ((labels.max().unwrap_or(0) as f64 * 7.5 + 50.0) / 800.0).min(0.9);
    let h = ((entries as f64 * 20.0 + 16.0) / 440.0).min(0.9);
    let hidden = |right: bool, upper: bool| {
        let inside = |x: f64, y: f64| {
            let (u, v) = ((x - x0) / (x1 - x0), (y - y0) / (y1 - y0));
            (if right { u >= 1.0 - w } else { u <= w })
                && (if upper { v >= 1.0 - h } else { v <= h })
        };
        pts.iter()
            .map(|line| {
                line.windows(2)
                    .map(|s| {
                        (0..=20)
                            .filter(|&k| {
                                let t = k as f64 / 20.0;
                                inside(
                                    s[0].0 + t * (s[1].0 - s[0].0),
                                    s[0].1 + t * (s[1].1 - s[0].1),
                                )
                            })
                            .count()
                    })
                    .sum::<usize>()
                    + line.iter().filter(|p| inside(p.0, p.1)).count()
            })
            .sum::<usize>()
    };
    [
        (Corner::LowerRight, true, false),
        (Corner::UpperRight, true, true),
        (Corner::LowerLeft, false, false),
        (Corner::UpperLeft, false, true),
    ]
    .into_iter()
    .min_by_key(|&(_, r, u)| hidden(r, u))
    .map_or(Corner::UpperRight, |c| c.0)
}

impl Experiment for Calibration {
    const NAME: &'static str = "calibration";
    const SLIDES: &'static str = "—";
    const SUMMARY: &'static str = "how far to trust a verdict: the coverage of every interval kind the claims use (t, Welch, Clopper–Pearson, jackknife-t of ratios, efficiencies and slopes) on simulated data at 4–16 runs, and the false-holds / false-fails rate of every claim rule at each experiment's replicate count";
    type Params = Params;
    type Measurements = Measurements;
    type Analysis = ();

    fn work(p: &Params) -> Option<f64> {
        let sizes: f64 = p.sizes.iter().map(|&n| n as f64).sum();
        let trials: f64 = p.trials.iter().map(|&n| n as f64).sum();
        Some(
            p.experiments as f64
                * (sizes * p.sigmas.len() as f64 + trials * p.probabilities.len() as f64 / 100.0)
                + p.claim_experiments as f64 * p.claim_max_n as f64,
        )
    }

    fn measure(p: &Params, ctx: &Ctx) -> Result<Measurements> {
        let replicates = replicates_in_use();
        let setup = ClaimSetup {
            data: Data::LogNormal {
                sigma: p.claim_sigma,
            },
            curve: Curve::Running {
                sigma: p.claim_sigma,
            },
            tolerance: p.tolerance,
            margin: p.margin,
        };
        let cells = calibration::cells(&p.sigmas, &p.probabilities);
        let jobs: Vec<(Kind, Dist, usize)> = cells
            .iter()
            .flat_map(|&(kind, dist)| {
                let sizes = if kind == Kind::Proportion {
                    &p.trials
                } else {
                    &p.sizes
                };
                sizes.iter().map(move |&n| (kind, dist, n))
            })
            .collect();
        let sizes = claim_sizes(&replicates, p.claim_max_n);
        let kinds = claim_kinds(p);
        let bar = ctx.progress((jobs.len() + sizes.len() * kinds.len()) as u64, Self::NAME);
        let mut coverage = Vec::with_capacity(jobs.len());
        for (kind, dist, n) in jobs {
            let seed = calibration::coverage_seed(ctx.seed, kind, &dist, n);
            coverage.push(CoverageCell {
                kind,
                dist,
                n,
                coverage: calibration::coverage(kind, dist, n, p.experiments, seed),
            });
            bar.inc(1);
        }
        let mut claims = Vec::new();
        for &kind in &kinds {
            for &n in &sizes {
                let run = |scenario: Scenario| {
                    let seed = calibration::claim_seed(ctx.seed, kind, scenario, n);
                    calibration::verdicts(kind, scenario, n, &setup, p.claim_experiments, seed)
                };
                let false_holds = run(Scenario::FalseHolds);
                // A claim of one part sits on the same threshold either way.
                let same = calibration::part_truths(kind, Scenario::FalseHolds, &setup)
                    == calibration::part_truths(kind, Scenario::FalseFails, &setup);
                let false_fails = if same {
                    false_holds
                } else {
                    run(Scenario::FalseFails)
                };
                claims.push(ClaimCell {
                    kind,
                    n,
                    false_holds,
                    false_fails,
                    margin: run(Scenario::Margin),
                });
                bar.inc(1);
            }
        }
        bar.finish_and_clear();
        Ok(Measurements {
            replicates,
            setup,
            coverage,
            claims,
        })
    }

    fn analyse(_run: &RunOf<Self>) {}

    fn judge(run: &RunOf<Self>, _analysis: &()) -> Vec<Claim> {
        let (p, m) = (&run.params, &run.measurements);
        let band = format!("{}–{}%", pct(BAND_LO), pct(BAND_HI));
        let mut claims = Vec::new();
        let describe = |cells: &[&CoverageCell]| {
            let lo = cells
                .iter()
                .min_by(|a, b| a.coverage.rate().total_cmp(&b.coverage.rate()));
            let hi = cells
                .iter()
                .max_by(|a, b| a.coverage.rate().total_cmp(&b.coverage.rate()));
            match (lo, hi) {
                (Some(lo), Some(hi)) => format!(
                    "{} cells of {} simulated experiments each; lowest {} at n = {}: {}%, highest {} at n = {}: {}% (Clopper–Pearson intervals, Bonferroni for fails)",
                    cells.len(),
                    p.experiments,
                    lo.dist.label(),
                    lo.n,
                    pct_ci(&lo.coverage.estimate()),
                    hi.dist.label(),
                    hi.n,
                    pct_ci(&hi.coverage.estimate())
                ),
                _ => "no cells".into(),
            }
        };
        let every_cell =
            |claim: String, cells: &[&CoverageCell], test: fn(&Coverage, f64) -> Test| {
                let tests = |level: f64| cells.iter().map(|c| test(&c.coverage, level)).collect();
                Claim::every(claim, tests, describe(cells))
            };

        // 1. Each kind in use, on its domain; and beyond it.
        for kind in Kind::ALL
            .into_iter()
            .filter(|&k| k != Kind::PercentileBootstrap)
        {
            let (inside, outside): (Vec<&CoverageCell>, Vec<&CoverageCell>) = m
                .cells(kind)
                .partition(|c| calibration::in_domain(kind, &c.dist, c.n));
            let sizes: Vec<String> = m.sizes(kind).iter().map(|n| n.to_string()).collect();
            let what = if kind == Kind::Proportion {
                "trials"
            } else {
                "runs"
            };
            if !inside.is_empty() {
                claims.push(every_cell(
                    format!(
                        "`{}` ({}) covers {band} on its domain ({}) at {what} = {}",
                        kind.api(),
                        kind.label(),
                        calibration::domain(kind),
                        sizes.join(", ")
                    ),
                    &inside,
                    Coverage::in_band,
                ));
            }
            if !outside.is_empty() {
                let mut dists: Vec<String> = outside.iter().map(|c| c.dist.label()).collect();
                dists.dedup();
                claims.push(every_cell(
                    format!(
                        "`{}` covers {band} beyond its domain too ({})",
                        kind.api(),
                        dists.join("; ")
                    ),
                    &outside,
                    Coverage::in_band,
                ));
            }
        }

        // 2. The broken variant: the coverage test can fail.
        let smallest = m.sizes(Kind::PercentileBootstrap).first().copied();
        if let Some(n0) = smallest {
            let cells: Vec<&CoverageCell> = m
                .cells(Kind::PercentileBootstrap)
                .filter(|c| c.n == n0)
                .collect();
            claims.push(every_cell(
                format!(
                    "The percentile bootstrap that the jackknife-t replaced covers less than {}% at n = {n0} (the test catches a broken interval)",
                    pct(BAND_LO)
                ),
                &cells,
                |c, level| c.estimate_at(level).below(BAND_LO),
            ));
        }

        // 3. Each claim rule's worst cases, at every simulated n.
        let limit = p.false_rate_limit;
        let ns = m.claim_sizes();
        let ns_text: Vec<String> = ns.iter().map(|n| n.to_string()).collect();
        for kind in m.claim_kinds() {
            let rows: Vec<&ClaimCell> = m.claims.iter().filter(|c| c.kind == kind).collect();
            let worst = |f: fn(&ClaimCell) -> (u64, u64)| {
                rows.iter()
                    .map(|c| {
                        let (k, t) = f(c);
                        (c.n, k as f64 / t as f64)
                    })
                    .max_by(|a, b| a.1.total_cmp(&b.1))
                    .map_or(String::new(), |(n, r)| format!("{}% at n = {n}", pct(r)))
            };
            let fh = |c: &ClaimCell| (c.false_holds.holds, c.false_holds.total());
            let ff = |c: &ClaimCell| (c.false_fails.fails, c.false_fails.total());
            let evidence = format!(
                "{} simulated claims per cell, parts ratios of means of log-normal σ {} groups; worst false holds {}, worst false fails {}",
                p.claim_experiments,
                p.claim_sigma,
                worst(fh),
                worst(ff)
            );
            if let ClaimKind::AnyUncorrected(_) = kind {
                let tests = |level: f64| {
                    rows.iter()
                        .map(|c| {
                            c.false_holds
                                .share_at(c.false_holds.holds, level)
                                .above(limit)
                        })
                        .collect()
                };
                claims.push(Claim::every(
                    format!(
                        "The uncorrected rule \"{}\" gives false holds above {}% at n = {} (the rule Claim::any replaced is broken)",
                        kind.label(),
                        pct(limit),
                        ns_text.join(", ")
                    ),
                    tests,
                    evidence,
                ));
                continue;
            }
            let tests = |level: f64| {
                rows.iter()
                    .flat_map(|c| {
                        [
                            c.false_holds
                                .share_at(c.false_holds.holds, level)
                                .below(limit),
                            c.false_fails
                                .share_at(c.false_fails.fails, level)
                                .below(limit),
                        ]
                    })
                    .collect()
            };
            claims.push(Claim::every(
                format!(
                    "\"{}\": false holds and false fails both below {}% at n = {}",
                    kind.label(),
                    pct(limit),
                    ns_text.join(", ")
                ),
                tests,
                evidence,
            ));
        }

        // 4. Why four runs do not decide a claim.
        if let Some(c) = ns.first().and_then(|&n| m.claim(ClaimKind::Above, n)) {
            let v = &c.margin;
            claims.push(Claim::new(
                format!(
                    "With n = {} runs per group, a ratio truly {}× above 1 is decided (holds) in fewer than half of the experiments",
                    c.n, p.margin
                ),
                v.share(v.holds).below(0.5),
                format!(
                    "{} simulated claims: {}% hold, {}% unresolved, {}% fail",
                    v.total(),
                    pct(v.holds as f64 / v.total() as f64),
                    pct(v.unresolved as f64 / v.total() as f64),
                    pct(v.fails as f64 / v.total() as f64)
                ),
            ));
        }

        // 5. Each experiment, at its own replicate counts.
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
        for name in names {
            let rows: Vec<&Replicates> = m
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
            let counts: Vec<String> = rows
                .iter()
                .map(|r| format!("{} = {}", r.parameter, r.full))
                .collect();
            let tests = |level: f64| {
                cells
                    .iter()
                    .map(|c| c.coverage.in_band(level))
                    .chain(rule_cells.iter().map(|c| {
                        c.false_holds
                            .share_at(c.false_holds.holds, level)
                            .below(limit)
                    }))
                    .collect()
            };
            let low = cells
                .iter()
                .min_by(|a, b| a.coverage.rate().total_cmp(&b.coverage.rate()))
                .map_or(String::new(), |c| {
                    format!(
                        "; lowest coverage {} on {} at n = {}: {}%",
                        c.kind.label(),
                        c.dist.label(),
                        c.n,
                        pct(c.coverage.rate())
                    )
                });
            claims.push(Claim::every(
                format!(
                    "`{name}` ({}): the intervals its verdicts use cover {band} on their domains, and no claim rule gives false holds above {}% at its replicate count",
                    counts.join(", "),
                    pct(limit)
                ),
                tests,
                format!(
                    "{} coverage cells and {} claim-rule cells{low}{}",
                    cells.len(),
                    rule_cells.len(),
                    if notes.is_empty() {
                        String::new()
                    } else {
                        format!("; stand-ins (the largest simulated n below): {}", notes.join(", "))
                    }
                ),
            ));
        }
        claims
    }

    fn draw(
        run: &RunOf<Self>,
        _analysis: &(),
        _claims: &[Claim],
        report: &mut Report,
    ) -> Result<()> {
        let (p, m) = (&run.params, &run.measurements);
        let dir = report.dir().to_path_buf();
        let band = format!("{}–{}%", pct(BAND_LO), pct(BAND_HI));
        report.text(&format!(
            "Each cell of the coverage table is {e} simulated experiments with a known truth: n runs per \
             group drawn from the distribution, the interval computed exactly as the experiments compute it, \
             and the share of experiments whose 95% interval contains the truth, with its Clopper–Pearson \
             interval. A nominal 95% interval should cover {band} (✅: the whole interval of the coverage in \
             the band, ❌: wholly outside, ⚠️: undecided). Per-run values have mean 1: log-normal exp(σz − σ²/2) \
             (a per-run MSE that varies by a factor), χ²₁ (the squared error of one run of a Gaussian \
             estimator), or normal; a ratio compares two independent groups with the same mean, so its truth \
             is 1. Curves run from {c0} to {c1} steps ({pd} checkpoints per decade) with MSE = c·f_r/t: \
             \"MSE ∝ f_r/t\" curves differ between runs only by the log-normal factor f_r, \"running mean\" \
             curves are running means of normal draws (χ²₁-tailed, correlated along the run, as a Monte Carlo \
             estimator's), times f_r; run times vary by {tr} between runs and {tj} between checkpoints (log \
             standard deviations, as measured on the `integration` report). Efficiencies are fitted over \
             the last decade, time slopes too, steps slopes from {sf} steps.",
            e = p.experiments,
            c0 = calibration::CURVE_STEPS.0,
            c1 = calibration::CURVE_STEPS.1,
            pd = calibration::CURVE_STEPS.2,
            tr = calibration::TIMING_RUN,
            tj = calibration::TIMING_JITTER,
            sf = calibration::SLOPE_FROM,
        ));

        // Coverage table (runs), then the proportions (trials).
        report.heading("Coverage of each interval kind");
        for props in [false, true] {
            let kinds: Vec<Kind> = Kind::ALL
                .into_iter()
                .filter(|&k| (k == Kind::Proportion) == props)
                .collect();
            let mut sizes: Vec<usize> = kinds.iter().flat_map(|&k| m.sizes(k)).collect();
            sizes.sort_unstable();
            sizes.dedup();
            if sizes.is_empty() {
                continue;
            }
            let mut headers: Vec<String> = vec!["interval".into(), "data".into(), "domain".into()];
            let what = if props { "trials" } else { "n" };
            headers.extend(
                sizes
                    .iter()
                    .map(|n| format!("{what} = {n}: coverage % [95%]")),
            );
            headers.push("misses below / above the truth, all n".into());
            let mut rows = Vec::new();
            for &kind in &kinds {
                for dist in m.dists(kind) {
                    let mut row = vec![
                        format!("{} (`{}`)", kind.label(), kind.api()),
                        dist.label(),
                        String::new(),
                    ];
                    let mut domain = Vec::new();
                    let (mut low, mut high, mut total) = (0u64, 0u64, 0u64);
                    for &n in &sizes {
                        match m.cell(kind, &dist, n) {
                            Some(c) => {
                                let e = c.coverage.estimate();
                                row.push(format!(
                                    "{} {}",
                                    pct_ci(&e),
                                    mark(c.coverage.in_band(metro::stats::interval::LEVEL).status)
                                ));
                                domain.push(calibration::in_domain(kind, &dist, n));
                                low += c.coverage.low_misses;
                                high += c.coverage.high_misses;
                                total += c.coverage.total;
                            }
                            None => row.push("—".into()),
                        }
                    }
                    row[2] = if domain.iter().all(|&d| d) {
                        "yes".into()
                    } else if domain.iter().any(|&d| d) {
                        "at larger n".into()
                    } else {
                        "no".into()
                    };
                    row.push(format!(
                        "{}% / {}%",
                        pct(low as f64 / total as f64),
                        pct(high as f64 / total as f64)
                    ));
                    rows.push(row);
                }
            }
            let hdr: Vec<&str> = headers.iter().map(String::as_str).collect();
            report.table(&hdr, &rows);
        }
        report.text(&format!(
            "\"Misses below\": the whole interval lies below the truth (it underestimates); \"above\": over. \
             A nominal interval misses 2.5% each way. The domains: {}.",
            Kind::ALL
                .into_iter()
                .map(|k| format!("{}: {}", k.label(), calibration::domain(k)))
                .collect::<Vec<_>>()
                .join("; ")
        ));

        // Coverage figures, one per kind.
        let mut figs = Vec::new();
        for kind in Kind::ALL {
            let sizes = m.sizes(kind);
            if sizes.is_empty() {
                continue;
            }
            let (x0, x1) = (sizes[0] as f64, sizes[sizes.len() - 1] as f64);
            let (x0, x1) = if x0 == x1 {
                (x0 / 1.5, x1 * 1.5)
            } else {
                (x0, x1)
            };
            // The band runs on past the last n: room for the legend.
            let x1 = room(x0, x1, kind == Kind::Proportion, 0.7);
            let mut chart = LineChart::new(
                format!("Coverage: {}", kind.label()),
                if kind == Kind::Proportion {
                    "trials n"
                } else {
                    "runs per group n"
                },
                "coverage of the nominal 95% interval (%)",
            )
            .line(
                Line::new(
                    format!("nominal 95%, band {band}"),
                    vec![(x0, 95.0), (x1, 95.0)],
                )
                .with_band(vec![
                    (x0, 100.0 * BAND_LO, 100.0 * BAND_HI),
                    (x1, 100.0 * BAND_LO, 100.0 * BAND_HI),
                ]),
            );
            for dist in m.dists(kind) {
                let pts: Vec<(f64, f64, f64, f64)> = sizes
                    .iter()
                    .filter_map(|&n| m.cell(kind, &dist, n))
                    .map(|c| {
                        let e = c.coverage.estimate();
                        (c.n as f64, 100.0 * e.value, 100.0 * e.lo, 100.0 * e.hi)
                    })
                    .collect();
                let outside: Vec<String> = sizes
                    .iter()
                    .filter(|&&n| !calibration::in_domain(kind, &dist, n))
                    .map(|n| n.to_string())
                    .collect();
                let name = if outside.is_empty() {
                    dist.label()
                } else if outside.len() == sizes.len() {
                    format!("{} (outside domain)", dist.label())
                } else {
                    format!(
                        "{} (outside domain at n = {})",
                        dist.label(),
                        outside.join(", ")
                    )
                };
                report.series(
                    &format!("coverage:{}:{}", kind.api(), dist.label()),
                    &pts.iter().map(|q| (q.0, q.1)).collect::<Vec<_>>(),
                );
                let mut line = Line::new(name, pts.iter().map(|q| (q.0, q.1)).collect()).markers();
                if !sizes
                    .iter()
                    .any(|&n| calibration::in_domain(kind, &dist, n))
                {
                    line = line.dashed();
                }
                chart = chart.line(line);
            }
            if kind == Kind::Proportion {
                chart = chart.log_x();
            }
            let corner = legend_corner(&chart);
            chart = chart.legend_at(corner);
            let stem = format!("coverage_{}", format!("{kind:?}").to_lowercase());
            figs.push((
                chart.save(&dir, &stem)?,
                format!("coverage of {} against n", kind.label()),
            ));
        }
        report.text(
            "In the figures, solid lines are distributions inside the kind's domain and dashed lines \
             those outside it; the shaded band is where a 95% interval should be.",
        );
        for pair in figs.chunks(2) {
            report.figures_side_by_side(pair);
        }

        // Claim rules.
        report.heading("False holds and false fails of each claim rule");
        let s = &m.setup;
        report.text(&format!(
            "Each simulated claim compares ratios of means of two independent groups of n runs ({}) with \
             1, or efficiency ratios of two methods' curves ({}). **False holds**: the claim false, as near \
             to true as it gets (one part's true ratio exactly 1; for \"every\" the other parts true by the \
             margin, for \"some\" every part at 1; for equals/differs the truth on the band's edge 1 + {}): \
             the share that says \"holds\". **False fails**: the claim true, as near to false as it gets \
             (for \"every\" each part at 1, for \"some\" one part at 1 and the others false by the margin): \
             the share that says \"fails\". Both should be at most 2.5%, one side of a 95% interval. \
             **True by the margin**: every true part {}× past its threshold (equals: the truth at the band's \
             centre): how often the claim is decided at all. {} simulated claims per cell; the replicate \
             counts are those of the experiments' full runs up to {}.",
            s.data.label(),
            s.curve.label(),
            s.tolerance,
            s.margin,
            p.claim_experiments,
            p.claim_max_n
        ));
        let ns = m.claim_sizes();
        let mut rows = Vec::new();
        for kind in m.claim_kinds() {
            for &n in &ns {
                let Some(c) = m.claim(kind, n) else { continue };
                let share = |v: &Verdicts, k: u64| pct(k as f64 / v.total() as f64);
                rows.push(vec![
                    kind.label(),
                    n.to_string(),
                    pct_ci(&c.false_holds.share(c.false_holds.holds)),
                    pct_ci(&c.false_fails.share(c.false_fails.fails)),
                    format!(
                        "{} / {} / {}",
                        share(&c.margin, c.margin.holds),
                        share(&c.margin, c.margin.unresolved),
                        share(&c.margin, c.margin.fails)
                    ),
                ]);
            }
        }
        report.table(
            &[
                "claim rule",
                "n per group",
                "false holds % [95%]",
                "false fails % [95%]",
                &format!("true by {}×: holds / unresolved / fails %", s.margin),
            ],
            &rows,
        );
        let mut cfigs = Vec::new();
        for (stem, title, y, pick) in [
            (
                "false_holds",
                "False holds: the claim false, its truth on the threshold",
                "claims that hold (%)",
                (|c: &ClaimCell| (c.false_holds.holds, c.false_holds.total()))
                    as fn(&ClaimCell) -> (u64, u64),
            ),
            (
                "false_fails",
                "False fails: the claim true, its truth on the threshold",
                "claims that fail (%)",
                |c: &ClaimCell| (c.false_fails.fails, c.false_fails.total()),
            ),
            (
                "decided_with_margin",
                "Claims true by the margin that hold",
                "claims that hold (%)",
                |c: &ClaimCell| (c.margin.holds, c.margin.total()),
            ),
        ] {
            let mut chart = LineChart::new(title, "runs per group n", y);
            for kind in m.claim_kinds() {
                if stem == "decided_with_margin" && matches!(kind, ClaimKind::AnyUncorrected(_)) {
                    // True by the margin, the old rule holds as often as one
                    // part alone does.
                    continue;
                }
                let pts: Vec<(f64, f64)> = ns
                    .iter()
                    .filter_map(|&n| m.claim(kind, n))
                    .map(|c| {
                        let (k, t) = pick(c);
                        (c.n as f64, 100.0 * k as f64 / t as f64)
                    })
                    .collect();
                report.series(&format!("{stem}:{}", kind.label()), &pts);
                let mut line = Line::new(short(kind), pts).markers();
                if matches!(kind, ClaimKind::AnyUncorrected(_)) {
                    line = line.dashed();
                }
                chart = chart.line(line);
            }
            // Reference lines that run on past the last n: room for the legend.
            if let (Some(&a), Some(&b)) = (ns.first(), ns.last()) {
                let (x0, x1) = (
                    a as f64,
                    room(a as f64, (b as f64).max(a as f64 + 1.0), false, 0.5),
                );
                let (y, label) = if stem == "decided_with_margin" {
                    (50.0, "half of the claims")
                } else {
                    (2.5, "nominal 2.5%")
                };
                chart = chart.line(Line::new(label, vec![(x0, y), (x1, y)]).dashed());
            }
            if stem != "decided_with_margin" {
                chart = chart.hline(
                    100.0 * p.false_rate_limit,
                    format!("limit {}%", pct(p.false_rate_limit)),
                );
            }
            let corner = legend_corner(&chart);
            chart = chart.legend_at(corner);
            cfigs.push((chart.save(&dir, stem)?, title.to_string()));
        }
        report.figures_side_by_side(&cfigs[..2]);
        report.figure(&cfigs[2].0, &cfigs[2].1);

        // The experiments' replicate counts.
        report.heading("The replicate counts the experiments use");
        let sizes_all: Vec<usize> = {
            let mut v: Vec<usize> = Kind::ALL.iter().flat_map(|&k| m.sizes(k)).collect();
            v.sort_unstable();
            v.dedup();
            v
        };
        let rows: Vec<Vec<String>> = m
            .replicates
            .iter()
            .map(|r| {
                let worst = stand_in(&ns, r.full).map_or("not simulated".to_string(), |at| {
                    let w = m
                        .claim_kinds()
                        .into_iter()
                        .filter(|k| !matches!(k, ClaimKind::AnyUncorrected(_)))
                        .filter_map(|k| m.claim(k, at))
                        .map(|c| c.false_holds.holds as f64 / c.false_holds.total() as f64)
                        .fold(0.0f64, f64::max);
                    format!(
                        "{}%{}",
                        pct(w),
                        if at == r.full {
                            String::new()
                        } else {
                            format!(" (at n = {at})")
                        }
                    )
                });
                let cov_at = stand_in(&sizes_all, r.full).map_or("—".into(), |at| {
                    if at == r.full {
                        at.to_string()
                    } else {
                        format!("{at} (largest below)")
                    }
                });
                vec![
                    format!("`{}`", r.experiment),
                    format!("`{}`", r.parameter),
                    r.full.to_string(),
                    r.quick.to_string(),
                    r.kinds
                        .iter()
                        .map(|k| k.label())
                        .collect::<Vec<_>>()
                        .join(", "),
                    cov_at,
                    worst,
                ]
            })
            .collect();
        report.table(
            &[
                "experiment",
                "parameter",
                "full run",
                "--quick",
                "interval kinds its claims use",
                "coverage measured at n",
                "worst false holds of a claim rule",
            ],
            &rows,
        );
        report.text(
            "Counts are read from each experiment's parameters; the interval kinds from its `judge`. \
             Proportions are judged with Clopper–Pearson over thousands of runs (`startup-bias`) or 10⁵–10⁶ \
             photon paths (`adaptive-photon`), where the table shows it in its band; the normal interval \
             (`interval::normal`) of `startup-bias`'s means over thousands of runs is not simulated here. \
             Replicate counts \
             above the largest simulated n are shown at that n: for the kinds in their domain coverage \
             only approaches 95% as n grows, but for skewed data outside it the table's largest n is \
             not a bound.",
        );
        report.result(
            "coverage",
            m.coverage
                .iter()
                .map(|c| {
                    serde_json::json!({
                        "kind": c.kind.api(),
                        "data": c.dist.label(),
                        "n": c.n,
                        "in_domain": calibration::in_domain(c.kind, &c.dist, c.n),
                        "coverage": c.coverage.rate(),
                        "ci": [c.coverage.estimate().lo, c.coverage.estimate().hi],
                        "low_misses": c.coverage.low_misses,
                        "high_misses": c.coverage.high_misses,
                        "total": c.coverage.total,
                    })
                })
                .collect::<Vec<_>>(),
        );
        Ok(())
    }
}
