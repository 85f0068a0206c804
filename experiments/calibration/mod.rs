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
//!
//! `analyse.rs` computes every coverage and false-rate interval once;
//! `judge.rs` compares them with the band and the limit; `draw.rs` lays out
//! the tables and figures.

use serde::{Deserialize, Serialize};

use metro::error::Result;
use metro::experiment::{Ctx, Experiment, RunOf};
use metro::params::{ParamSet, above, in_range, left_open, list, open};
use metro::report::Report;
use metro::stats::Estimate;
use metro::stats::calibration::{
    self, ClaimKind, ClaimSetup, Coverage, Curve, Data, Dist, Kind, Scenario, Verdicts,
};
use metro::verdict::Claim;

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
mod analyse;
mod draw;
mod judge;

pub use analyse::Analysis;

/// A share as a percentage, one decimal.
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

impl Experiment for Calibration {
    const NAME: &'static str = "calibration";
    const SLIDES: &'static str = "—";
    const SUMMARY: &'static str = "how far to trust a verdict: the coverage of every interval kind the claims use (t, Welch, Clopper–Pearson, jackknife-t of ratios, efficiencies and slopes) on simulated data at 4–16 runs, and the false-holds / false-fails rate of every claim rule at each experiment's replicate count";
    type Params = Params;
    type Measurements = Measurements;
    type Analysis = Analysis;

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

    fn analyse(run: &RunOf<Self>) -> Analysis {
        analyse::analyse(run)
    }

    fn judge(run: &RunOf<Self>, a: &Analysis) -> Vec<Claim> {
        judge::judge(&run.params, a)
    }

    fn draw(run: &RunOf<Self>, a: &Analysis, report: &mut Report) -> Result<()> {
        draw::draw(run, a, report)
    }
}
