//! `metro sample`: the coursework playground. A 1D target typed as an
//! expression, a mixture of mutations typed as specs, chains started at
//! stratified points, a histogram compared with the quadrature of the
//! normalised target — and the numbers that say whether to trust it: the
//! histogram's batch-means ESS (with its worst bin) and split R̂ across
//! chains, the rank-normalised split R̂, bulk ESS and tail ESS of x as Stan
//! and ArviZ compute them ([`crate::stats::rank`]), the mass and crossings of
//! each mode, and with `--repeat K` the mean and 95% interval of every number
//! over K seeds, so that two mixes can be compared honestly. `--traces`
//! writes the (thinned) states every chain went through, for ArviZ or any
//! other tool.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

use clap::Args;
use serde::Serialize;

use crate::engine::{Acceptance, Chain, Recorder, run_parallel};
use crate::error::{Error, Result};
use crate::expr::Expr;
use crate::mutations::{Mixture, Step1D};
// The states of x kept for the rank-normalised diagnostics and `--traces`
// are bounded as the 1D reports' (TRACE_VALUES in all, TRACE_PER_CHAIN a
// chain): a longer chain is thinned (every 2nd, 4th, ... state), which
// leaves R̂ as it is and costs ESS only where the chain's autocorrelation
// time is shorter than the stride.
use crate::oned::{Interval, TRACE_PER_CHAIN, TRACE_VALUES, stratified_starts};
use crate::plot::{HistPanel, Line, LineChart, save_histogram_and_chart_png};
use crate::rng::derive_seed;
use crate::stats::ess::batch_count;
use crate::stats::interval::{self, Estimate};
use crate::stats::{
    BatchedHistogram, Histogram, MIN_ESS_PER_CHAIN, RANK_RHAT_LIMIT, RHAT_LIMIT, Trace,
    histogram_mixing, l1_error, rank_diagnostics,
};

/// Probe points used to check the target before sampling.
pub const PROBES: usize = 64;
/// Most points of each chain's trace drawn by `--plot`.
const PLOT_POINTS: usize = 512;
/// Points of the grid on which modes are found.
const MODE_GRID: usize = 2048;
/// Two peaks are separate modes when f between them falls below this share
/// of the lower peak.
const MODE_DIP: f64 = 0.01;
/// Characters of the target shown in a figure's title.
const TITLE_CHARS: usize = 60;

#[derive(Args, Debug)]
#[command(
    after_help = "SPEC: uniform[@W] | walk:WIDTH[@W] | gauss:SIGMA[@W] | exp:RMIN:RMAX[@W]   (W: weight, default 1; weights are normalised)\n  \
    uniform        x' uniform on the domain (mutate1 of slide 24)\n  \
    walk:WIDTH     x' = x + WIDTH·(ξ − 0.5) (walk:0.1 is mutate2 of slide 25)\n  \
    gauss:SIGMA    x' = x + SIGMA·z, z standard normal\n  \
    exp:RMIN:RMAX  x' = x ± r, r = RMAX·e^(−ln(RMAX/RMIN)ξ), random sign (slide 44)\n\n\
    EXPR: a function of x with + - * / ^, parentheses, exp log sqrt abs sin cos min max, pi, e,\n  \
    comparisons < <= > >= == != (giving 1 or 0) and if(cond, a, b). Example:\n  \
    metro sample --target '(x-0.5)^2' --domain 0,1 --mutation uniform@0.1 --mutation walk:0.1@0.9 --plot f1.png\n\n\
    Chains start at stratified points of the domain (one per equal stratum) unless --start is given,\n\
    so a chain stuck in one mode shows as disagreement. Flagged: rank-normalised split R̂ of x above\n\
    1.01, bulk or tail ESS of x below 100 per chain (Stan's and ArviZ's rules, Vehtari et al. 2021),\n\
    or R̂ of the histogram's batch masses above 1.05. With --repeat K every number is the mean and\n\
    95% interval over K seeds."
)]
pub struct SampleArgs {
    /// Target f(x) >= 0 as an expression of x, e.g. '(x-0.5)^2'.
    #[arg(long, allow_hyphen_values = true)]
    target: String,
    /// State space [A, B] as A,B (f is 0 outside it).
    #[arg(long, value_name = "A,B", allow_hyphen_values = true)]
    domain: String,
    /// A mutation of the mixture (repeat for more). Default: uniform@0.1 walk:0.1@0.9.
    #[arg(long = "mutation", value_name = "SPEC")]
    mutations: Vec<String>,
    /// Mutations per chain.
    #[arg(long, default_value_t = 1_000_000, allow_hyphen_values = true)]
    steps: u64,
    /// Independent chains (seeds derived from --seed), started at stratified
    /// points of the domain; their histograms are summed, and their
    /// disagreement is what R̂ and the ESS measure.
    #[arg(long, default_value_t = 4, allow_hyphen_values = true)]
    chains: usize,
    /// Worker threads (default: all cores). Results do not depend on it.
    #[arg(long, allow_hyphen_values = true)]
    threads: Option<usize>,
    /// Start every chain here (default: one uniform point in each of `chains`
    /// equal strata of the domain, so a chain stuck in one mode shows).
    #[arg(long, allow_hyphen_values = true)]
    start: Option<f64>,
    /// Histogram bins.
    #[arg(long, default_value_t = 100, allow_hyphen_values = true)]
    bins: usize,
    /// Seed (repeat k uses a seed derived from it).
    #[arg(long, default_value_t = crate::experiment::DEFAULT_SEED, allow_hyphen_values = true)]
    seed: u64,
    /// Run K independent repeats (seeds derived from --seed) and report the
    /// mean and 95% interval of every number, to compare two mixes.
    #[arg(long, default_value_t = 1, allow_hyphen_values = true)]
    repeat: usize,
    /// Write the results as JSON to FILE (`-` for standard output, which then
    /// holds only the JSON; the summary goes to stderr).
    #[arg(long, value_name = "FILE")]
    json: Option<PathBuf>,
    /// Draw the histogram against the reference density, beside the chains'
    /// traces, into FILE.png (the first repeat).
    #[arg(long, value_name = "FILE.png")]
    plot: Option<PathBuf>,
    /// Write every chain's states as CSV (`chain,draw,x`, after a `#`
    /// comment line naming the thinning stride) into FILE: the states the
    /// rank-normalised diagnostics used, of the first repeat.
    #[arg(long, value_name = "FILE")]
    traces: Option<PathBuf>,
}

/// A region of the domain holding one mode of the target.
#[derive(Debug, Clone, Serialize)]
pub struct Mode {
    pub lo: f64,
    pub hi: f64,
    /// Its exact share of the target's mass (quadrature).
    pub exact_mass: f64,
    /// The share of the recorded weight the chains put there.
    pub mass: f64,
    /// Moves of a chain's state from one mode region to another, per chain.
    pub crossings_per_chain: f64,
}

/// The bin of the histogram whose mass has the lowest ESS.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct WorstBin {
    pub lo: f64,
    pub hi: f64,
    pub ess: f64,
}

/// The diagnostics of one run beyond the histogram's ESS and R̂.
#[derive(Debug, Clone, Serialize)]
pub struct Diagnostics {
    /// Rank-normalised split R̂ of x (Vehtari et al. 2021; ArviZ
    /// `rhat(method="rank")`): the larger of `rank_rhat_bulk` and
    /// `rank_rhat_folded`. Flagged above 1.01.
    pub rank_rhat: f64,
    /// R̂ of the rank-normalised split chains (locations).
    pub rank_rhat_bulk: f64,
    /// R̂ of the rank-normalised split chains folded about the median
    /// (spreads).
    pub rank_rhat_folded: f64,
    /// Bulk ESS of x, in kept states (ArviZ `ess(method="bulk")`). Flagged
    /// below 100 per chain.
    pub bulk_ess: f64,
    /// Tail ESS of x: the smaller ESS of I(x ≤ q05) and I(x ≤ q95), in kept
    /// states. Flagged below 100 per chain.
    pub tail_ess: f64,
    /// The rank diagnostics see every `trace_stride`-th state of each chain,
    /// `trace_draws` of them per chain (what `--traces` writes).
    pub trace_stride: u64,
    pub trace_draws: usize,
    /// The histogram's ESS and R̂ come from this many batches per chain.
    pub batches_per_chain: usize,
    /// The histogram bin of lowest ESS (none without 4 batches).
    pub worst_bin: Option<WorstBin>,
    /// What flagged the run: `rank_rhat`, `bulk_ess`, `tail_ess`, `rhat`
    /// (the histogram's); empty when nothing did.
    pub flagged_by: Vec<String>,
}

/// One run of all chains.
#[derive(Debug, Clone, Serialize)]
pub struct Once {
    pub seed: u64,
    pub acceptance_rate: f64,
    pub acceptance_by_mutation: BTreeMap<String, f64>,
    pub density: Vec<f64>,
    pub l1_error: f64,
    /// Effective sample size of the pooled histogram, from the batch masses
    /// of all chains around the pooled histogram and their multi-chain ESS
    /// ([`crate::stats::HistogramMixing`]).
    pub ess: f64,
    /// Split-chain Gelman–Rubin R̂ of the chains' batch masses; above 1.05
    /// the chains disagree and the histogram is not to be trusted.
    pub rhat: f64,
    #[serde(flatten)]
    pub diagnostics: Diagnostics,
    pub modes: Vec<Mode>,
    /// Every chain's kept states (the first repeat only).
    #[serde(skip)]
    traces: Vec<Vec<f64>>,
}

/// The mean and 95% interval of each number over the repeats.
#[derive(Debug, Clone, Serialize)]
pub struct Repeated {
    pub repeats: usize,
    pub l1_error: Estimate,
    pub ess: Estimate,
    pub rhat: Estimate,
    pub worst_bin_ess: Estimate,
    pub rank_rhat: Estimate,
    pub bulk_ess: Estimate,
    pub tail_ess: Estimate,
    /// Repeats flagged by anything, and by each diagnostic.
    pub flagged: usize,
    pub flagged_by: BTreeMap<String, usize>,
    pub acceptance_rate: Estimate,
    /// Per mode region: its share of the weight, and crossings per chain.
    pub mode_mass: Vec<Estimate>,
    pub mode_crossings: Vec<Estimate>,
}

/// What `--json` writes.
#[derive(Debug, Clone, Serialize)]
pub struct SampleResult {
    pub steps: u64,
    pub chains: usize,
    pub acceptance_rate: f64,
    pub acceptance_by_mutation: BTreeMap<String, f64>,
    pub edges: Vec<f64>,
    pub density: Vec<f64>,
    pub reference_density: Vec<f64>,
    pub l1_error: f64,
    pub ess: f64,
    pub rhat: f64,
    #[serde(flatten)]
    pub diagnostics: Diagnostics,
    pub modes: Vec<Mode>,
    /// With `--repeat K` > 1: every repeat, and their means with intervals.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub repeated: Option<Repeated>,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub repeats: Vec<Once>,
    pub elapsed_s: f64,
}

/// A mutation spec parsed: its label (the spec without weight), weight, mutation.
pub fn parse_mutation(spec: &str, lo: f64, hi: f64) -> Result<(String, f64, Step1D)> {
    let bad = |why: &str| Error::bad(format!("--mutation {spec:?}: {why}"));
    let (body, weight) = match spec.split_once('@') {
        Some((b, w)) => {
            let w: f64 = w
                .trim()
                .parse()
                .map_err(|_| bad("the weight after @ is not a number"))?;
            if !(w.is_finite() && w >= 0.0) {
                return Err(bad("the weight must be finite and >= 0"));
            }
            (b.trim(), w)
        }
        None => (spec.trim(), 1.0),
    };
    let parts: Vec<&str> = body.split(':').map(str::trim).collect();
    let number = |s: &str, name: &str| -> Result<f64> {
        let v: f64 = s
            .parse()
            .map_err(|_| bad(&format!("{name} {s:?} is not a number")))?;
        if v.is_finite() {
            Ok(v)
        } else {
            Err(bad(&format!("{name} must be finite")))
        }
    };
    let m = match parts.as_slice() {
        ["uniform"] => Step1D::uniform(lo, hi),
        ["walk", w] => {
            let w = number(w, "WIDTH")?;
            if w <= 0.0 {
                return Err(bad(&format!("WIDTH must be > 0, got {w}")));
            }
            Step1D::walk(w)
        }
        ["gauss", s] => {
            let s = number(s, "SIGMA")?;
            if s <= 0.0 {
                return Err(bad(&format!("SIGMA must be > 0, got {s}")));
            }
            Step1D::gauss(s)
        }
        ["exp", a, b] => {
            let (rmin, rmax) = (number(a, "RMIN")?, number(b, "RMAX")?);
            if rmin <= 0.0 {
                return Err(bad(&format!("RMIN must be > 0, got {rmin}")));
            }
            if rmin > rmax {
                return Err(bad(&format!("RMIN must be <= RMAX, got {rmin} > {rmax}")));
            }
            Step1D::exp(rmin, rmax)
        }
        _ => {
            return Err(bad(
                "expected uniform[@W], walk:WIDTH[@W], gauss:SIGMA[@W] or exp:RMIN:RMAX[@W]",
            ));
        }
    };
    Ok((body.to_string(), weight, m))
}

/// `A,B` with A < B, both finite.
pub fn parse_domain(s: &str) -> Result<(f64, f64)> {
    let bad = |why: &str| Error::bad(format!("--domain {s:?}: {why}"));
    let (a, b) = s.split_once(',').ok_or_else(|| bad("expected A,B"))?;
    let a: f64 = a.trim().parse().map_err(|_| bad("A is not a number"))?;
    let b: f64 = b.trim().parse().map_err(|_| bad("B is not a number"))?;
    if !(a.is_finite() && b.is_finite()) {
        return Err(bad("A and B must be finite"));
    }
    if a >= b {
        return Err(bad("the domain is empty or reversed: need A < B"));
    }
    if !(b - a).is_finite() {
        return Err(bad("B − A overflows"));
    }
    Ok((a, b))
}

/// A path the run will write: its folder must exist, so a typo fails before
/// the chains run rather than after.
fn writable(option: &str, path: &Path) -> Result<()> {
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    if !dir.is_dir() {
        return Err(Error::bad(format!(
            "{option} {}: the folder {} does not exist",
            path.display(),
            dir.display()
        )));
    }
    if path.is_dir() {
        return Err(Error::bad(format!(
            "{option} {}: is a folder, not a file",
            path.display()
        )));
    }
    Ok(())
}

/// The mode regions of f on [lo, hi]: between two neighbouring peaks of f
/// on a grid, a cut wherever f falls below `MODE_DIP` of the lower peak (at
/// the middle of the lowest stretch, so a zero gap is cut in its middle).
/// One region, the whole domain, when f has a single mode.
pub fn mode_regions(f: impl Fn(f64) -> f64, lo: f64, hi: f64) -> Vec<(f64, f64)> {
    let n = MODE_GRID;
    let h = (hi - lo) / n as f64;
    let x = |i: f64| lo + h * (i + 0.5);
    let y: Vec<f64> = (0..n).map(|i| f(x(i as f64))).collect();
    let maxima: Vec<usize> = (0..n)
        .filter(|&k| y[k] > 0.0 && (k == 0 || y[k] > y[k - 1]) && (k + 1 == n || y[k] >= y[k + 1]))
        .collect();
    let mut cuts = Vec::new();
    if let Some(&first) = maxima.first() {
        let (mut peak, mut at) = (y[first], first);
        for &m in &maxima[1..] {
            let dip = y[at..=m].iter().copied().fold(f64::INFINITY, f64::min);
            if dip < MODE_DIP * peak.min(y[m]) {
                let low: Vec<usize> = (at..=m).filter(|&k| y[k] == dip).collect();
                cuts.push(x((low[0] + low[low.len() - 1]) as f64 / 2.0));
                peak = y[m];
            } else {
                peak = peak.max(y[m]);
            }
            at = m;
        }
    }
    let mut bounds = vec![lo];
    bounds.extend(cuts);
    bounds.push(hi);
    bounds.windows(2).map(|w| (w[0], w[1])).collect()
}

/// Which mode region each state is in, and the moves between regions.
struct Regions {
    cuts: Vec<f64>,
    weight: Vec<f64>,
    current: Option<usize>,
    crossings: u64,
}

impl Regions {
    fn new(modes: &[(f64, f64)]) -> Regions {
        Regions {
            cuts: modes.iter().skip(1).map(|m| m.0).collect(),
            weight: vec![0.0; modes.len()],
            current: None,
            crossings: 0,
        }
    }
    fn of(&self, x: f64) -> usize {
        self.cuts.partition_point(|&c| c <= x)
    }
}

impl Recorder<f64> for Regions {
    #[inline(always)]
    fn record(&mut self, x: &f64, w: f64) {
        let k = self.of(*x);
        self.weight[k] += w;
    }
    #[inline(always)]
    fn end_step(&mut self, x: &f64) {
        let k = self.of(*x);
        if self.current.is_some_and(|c| c != k) {
            self.crossings += 1;
        }
        self.current = Some(k);
    }
}

pub fn run(args: SampleArgs) -> Result<()> {
    let (lo, hi) = parse_domain(&args.domain)?;
    let expr = Expr::parse(&args.target)
        .map_err(|e| Error::bad(format!("--target {:?}: {e}", args.target)))?;
    if args.bins == 0 || args.bins > 1_000_000 {
        return Err(Error::bad(format!(
            "--bins must be in 1..=1000000, got {}",
            args.bins
        )));
    }
    if args.chains == 0 || args.chains > 1_000_000 {
        return Err(Error::bad(format!(
            "--chains must be in 1..=1000000, got {}",
            args.chains
        )));
    }
    if args.steps == 0 {
        return Err(Error::bad("--steps must be >= 1, got 0"));
    }
    if args.repeat == 0 || args.repeat > 10_000 {
        return Err(Error::bad(format!(
            "--repeat must be in 1..=10000, got {}",
            args.repeat
        )));
    }
    crate::threads::thread_count(args.threads)?;
    if let Some(p) = args.json.as_ref().filter(|p| p.as_os_str() != "-") {
        writable("--json", p)?;
    }
    if let Some(p) = &args.plot {
        writable("--plot", p)?;
    }
    if let Some(p) = &args.traces {
        if p.as_os_str() == "-" {
            return Err(Error::bad(
                "--traces -: standard output is not supported, give a file",
            ));
        }
        writable("--traces", p)?;
    }
    let specs: Vec<String> = if args.mutations.is_empty() {
        vec!["uniform@0.1".into(), "walk:0.1@0.9".into()]
    } else {
        args.mutations.clone()
    };
    let mut labels = Vec::new();
    let mut bases: Vec<String> = Vec::new();
    let mut weighted = Vec::new();
    for s in &specs {
        let (label, w, m) = parse_mutation(s, lo, hi)?;
        // Repeats of one spec get #2, #3, ...; a spec that merely starts the
        // same way (walk:0.1 vs walk:0.15) is another mutation.
        let n = bases.iter().filter(|b| **b == label).count();
        bases.push(label.clone());
        labels.push(if n == 0 {
            label
        } else {
            format!("{label}#{}", n + 1)
        });
        weighted.push((w, m));
    }
    let mixture = Mixture::new(weighted).map_err(|e| Error::bad(format!("--mutation: {e}")))?;

    let f = |x: f64| expr.eval(x);
    let target = Interval { lo, hi, f };
    for x in (0..PROBES).map(|i| lo + (hi - lo) * (i as f64 + 0.5) / PROBES as f64) {
        let v = f(x);
        if !(v >= 0.0 && v.is_finite()) {
            return Err(Error::bad(format!(
                "--target {:?} is {v} at x = {x}: f must be finite and >= 0",
                args.target
            )));
        }
    }
    if let Some(x) = args.start
        && !(x >= lo && x <= hi)
    {
        return Err(Error::bad(format!(
            "--start {x} is outside the domain [{lo}, {hi}]"
        )));
    }
    // ∫ f over the domain, bin by bin: nothing to sample when it is 0, and no
    // normalised target when it is infinite or NaN.
    let edges = Histogram::new(lo, hi, args.bins).edges();
    let raw = crate::quadrature::bin_masses(f, &edges, Default::default());
    let total = crate::stats::sum(&raw);
    if !(total > 0.0 && total.is_finite()) {
        return Err(Error::bad(format!(
            "--target {:?}: its integral over [{lo}, {hi}] is {total}: there is no distribution to sample (f must integrate to a finite number > 0)",
            args.target
        )));
    }
    let reference: Vec<f64> = raw.iter().map(|m| m / total).collect();
    let regions = mode_regions(f, lo, hi);
    let exact_mode_mass: Vec<f64> = regions
        .iter()
        .map(|&(a, b)| crate::quadrature::integrate(f, a, b, Default::default()).value / total)
        .collect();

    let bad_target =
        |e: crate::engine::InvalidTarget| Error::bad(format!("--target {:?}: {e}", args.target));
    let batches = batch_count(args.steps, args.chains, args.bins);
    let batch = args.steps.div_ceil(batches as u64);
    let trace_capacity = (TRACE_VALUES / args.chains).min(TRACE_PER_CHAIN);
    let started = Instant::now();
    let once = |seed: u64, keep_traces: bool| -> Result<Once> {
        let starts = match args.start {
            Some(x) => vec![x; args.chains],
            None => stratified_starts(lo, hi, args.chains, &mut crate::rng::stream(seed, u64::MAX)),
        };
        let runs = run_parallel(args.chains, seed, |c, rng| {
            let mut rec = (
                (
                    Histogram::new(lo, hi, args.bins),
                    BatchedHistogram::new(lo, hi, args.bins, batches, batch),
                ),
                (Regions::new(&regions), Trace::new(trace_capacity)),
            );
            let mut chain = Chain::new(&target, mixture.clone(), starts[c], rng)?;
            chain.run(args.steps, &mut rec)?;
            let ((h, b), (r, t)) = rec;
            Ok((h, b.masses(), chain.stats, r, t))
        });
        let mut hist = Histogram::new(lo, hi, args.bins);
        let mut acceptance = Acceptance::default();
        let mut batches = Vec::new();
        let mut mode_weight = vec![0.0; regions.len()];
        let mut crossings = 0u64;
        let mut traces = Vec::new();
        let mut stride = 1;
        for r in runs {
            let (h, b, s, reg, t) = r.map_err(bad_target)?;
            hist.merge(&h);
            acceptance.merge(&s);
            // A chain shorter than the batches has empty ones: leave them out.
            batches.push(
                b.into_iter()
                    .filter(|m| m.iter().sum::<f64>() > 0.0)
                    .collect::<Vec<_>>(),
            );
            for (w, v) in mode_weight.iter_mut().zip(&reg.weight) {
                *w += v;
            }
            crossings += reg.crossings;
            stride = t.stride;
            traces.push(t.values);
        }
        let nb = batches.iter().map(Vec::len).min().unwrap_or(0);
        for b in &mut batches {
            b.truncate(nb);
        }
        let mixing = histogram_mixing(&batches);
        let rank = rank_diagnostics(&traces);
        let width = (hi - lo) / args.bins as f64;
        let min_ess = MIN_ESS_PER_CHAIN * args.chains as f64;
        let flagged_by = [
            ("rank_rhat", rank.rhat > RANK_RHAT_LIMIT),
            ("bulk_ess", rank.bulk_ess < min_ess),
            ("tail_ess", rank.tail_ess < min_ess),
            ("rhat", mixing.rhat > RHAT_LIMIT),
        ]
        .into_iter()
        .filter(|f| f.1)
        .map(|f| f.0.to_string())
        .collect();
        let diagnostics = Diagnostics {
            rank_rhat: rank.rhat,
            rank_rhat_bulk: rank.rhat_bulk,
            rank_rhat_folded: rank.rhat_folded,
            bulk_ess: rank.bulk_ess,
            tail_ess: rank.tail_ess,
            trace_stride: stride,
            trace_draws: traces.iter().map(Vec::len).min().unwrap_or(0),
            batches_per_chain: nb,
            worst_bin: mixing.worst_bin.map(|w| WorstBin {
                lo: edges[w.bin],
                hi: edges[w.bin + 1],
                ess: w.ess,
            }),
            flagged_by,
        };
        let weight: f64 = mode_weight.iter().sum();
        let masses = hist.masses();
        Ok(Once {
            seed,
            acceptance_rate: acceptance.rate(),
            acceptance_by_mutation: labels
                .iter()
                .enumerate()
                .map(|(k, l)| (l.clone(), acceptance.rate_of(k)))
                .collect(),
            density: masses.iter().map(|m| m / width).collect(),
            l1_error: l1_error(&masses, &reference),
            ess: mixing.ess,
            rhat: mixing.rhat,
            diagnostics,
            modes: regions
                .iter()
                .zip(&exact_mode_mass)
                .zip(&mode_weight)
                .map(|((&(a, b), &exact), &w)| Mode {
                    lo: a,
                    hi: b,
                    exact_mass: exact,
                    mass: w / weight,
                    crossings_per_chain: crossings as f64 / args.chains as f64,
                })
                .collect(),
            traces: if keep_traces { traces } else { Vec::new() },
        })
    };
    let all: Vec<Once> = crate::threads::with_threads(args.threads, |_| {
        (0..args.repeat)
            .map(|k| {
                let seed = if k == 0 {
                    args.seed
                } else {
                    derive_seed(args.seed, k as u64)
                };
                once(seed, k == 0)
            })
            .collect::<Result<Vec<_>>>()
    })??;
    let elapsed = started.elapsed().as_secs_f64();
    let first = &all[0];
    let width = (hi - lo) / args.bins as f64;
    let repeated = (args.repeat > 1).then(|| {
        let of = |g: &dyn Fn(&Once) -> f64| interval::mean(&all.iter().map(g).collect::<Vec<_>>());
        Repeated {
            repeats: args.repeat,
            l1_error: of(&|o| o.l1_error),
            ess: of(&|o| o.ess),
            rhat: of(&|o| o.rhat),
            worst_bin_ess: of(&|o| o.diagnostics.worst_bin.map_or(f64::NAN, |w| w.ess)),
            rank_rhat: of(&|o| o.diagnostics.rank_rhat),
            bulk_ess: of(&|o| o.diagnostics.bulk_ess),
            tail_ess: of(&|o| o.diagnostics.tail_ess),
            flagged: all
                .iter()
                .filter(|o| !o.diagnostics.flagged_by.is_empty())
                .count(),
            flagged_by: ["rank_rhat", "bulk_ess", "tail_ess", "rhat"]
                .into_iter()
                .map(|d| {
                    let n = all
                        .iter()
                        .filter(|o| o.diagnostics.flagged_by.iter().any(|f| f == d))
                        .count();
                    (d.to_string(), n)
                })
                .collect(),
            acceptance_rate: of(&|o| o.acceptance_rate),
            mode_mass: (0..regions.len())
                .map(|k| of(&|o| o.modes[k].mass))
                .collect(),
            mode_crossings: (0..regions.len())
                .map(|k| of(&|o| o.modes[k].crossings_per_chain))
                .collect(),
        }
    });
    let result = SampleResult {
        steps: args.steps,
        chains: args.chains,
        acceptance_rate: first.acceptance_rate,
        acceptance_by_mutation: first.acceptance_by_mutation.clone(),
        density: first.density.clone(),
        reference_density: reference.iter().map(|m| m / width).collect(),
        l1_error: first.l1_error,
        edges: edges.clone(),
        ess: first.ess,
        rhat: first.rhat,
        diagnostics: first.diagnostics.clone(),
        modes: first.modes.clone(),
        repeated,
        repeats: if args.repeat > 1 {
            all.clone()
        } else {
            Vec::new()
        },
        elapsed_s: elapsed,
    };

    // The summary goes to stdout, unless stdout is the JSON's.
    let to_stdout = args.json.as_ref().is_none_or(|p| p.as_os_str() != "-");
    let say = |text: &str| -> Result<()> {
        if to_stdout {
            crate::stdout::emit(text)
        } else {
            eprint!("{text}");
            Ok(())
        }
    };
    say(&summary(&args, &result, &labels, elapsed))?;
    if let Some(path) = &args.json {
        let text =
            serde_json::to_string_pretty(&result).map_err(|e| Error::failed(e.to_string()))? + "\n";
        if path.as_os_str() == "-" {
            crate::stdout::emit(&text)?;
        } else {
            std::fs::write(path, text)
                .map_err(|e| Error::bad(format!("--json {}: {e}", path.display())))?;
        }
    }
    if let Some(path) = &args.plot {
        plot(path, &args, &result, &first.traces)?;
    }
    if let Some(path) = &args.traces {
        write_traces(path, &args, &first.traces, result.diagnostics.trace_stride)
            .map_err(|e| Error::bad(format!("--traces {}: {e}", path.display())))?;
    }
    Ok(())
}

/// Every chain's kept states as CSV, `chain,draw,x`, both counted from 0,
/// after one `#` line that says which steps they are.
fn write_traces(
    path: &Path,
    args: &SampleArgs,
    traces: &[Vec<f64>],
    stride: u64,
) -> std::io::Result<()> {
    use std::io::Write as _;
    let mut w = std::io::BufWriter::new(std::fs::File::create(path)?);
    let target: String = args
        .target
        .chars()
        .map(|c| if c.is_control() { ' ' } else { c })
        .collect();
    writeln!(
        w,
        "# metro sample --target '{target}' --domain {} --seed {}: {} chains x {} draws; draw d is the state after step 1 + {stride}*d of {} (stride {stride})",
        args.domain.trim(),
        args.seed,
        traces.len(),
        traces.iter().map(Vec::len).min().unwrap_or(0),
        args.steps,
    )?;
    writeln!(w, "chain,draw,x")?;
    for (c, t) in traces.iter().enumerate() {
        for (d, x) in t.iter().enumerate() {
            writeln!(w, "{c},{d},{x}")?;
        }
    }
    w.flush()
}

/// How each flag reads on screen.
fn flag_text(flag: &str, d: &Diagnostics, rhat: f64, min_ess: f64) -> String {
    match flag {
        "rank_rhat" => format!("rank R̂ {:.3} > {RANK_RHAT_LIMIT}", d.rank_rhat),
        "bulk_ess" => format!("bulk ESS {:.0} < {min_ess:.0}", d.bulk_ess),
        "tail_ess" => format!("tail ESS {:.0} < {min_ess:.0}", d.tail_ess),
        "rhat" => format!("histogram R̂ {rhat:.3} > {RHAT_LIMIT}"),
        other => other.to_string(),
    }
}

/// The verdict lines of one run: what flagged it, or that nothing did.
fn flags(r: &SampleResult) -> String {
    let d = &r.diagnostics;
    let min_ess = MIN_ESS_PER_CHAIN * r.chains as f64;
    let mut s = String::new();
    if r.chains < 2 {
        s += "  ⚠ one chain: R̂ compares its two halves only, and cannot see a mode the chain never visits (use --chains 2 or more)\n";
    }
    if !d.flagged_by.is_empty() {
        let what: Vec<String> = d
            .flagged_by
            .iter()
            .map(|f| flag_text(f, d, r.rhat, min_ess))
            .collect();
        s += &format!(
            "  ⚠ flagged by {}: the chains have not mixed well enough to trust the histogram\n",
            what.join(", ")
        );
    } else if d.rank_rhat.is_nan() {
        s += "  ⚠ too few states per chain (4 or more) for the rank-normalised diagnostics\n";
    } else {
        s += &format!(
            "  not flagged: rank R̂ ≤ {RANK_RHAT_LIMIT}, bulk and tail ESS ≥ {min_ess:.0} ({MIN_ESS_PER_CHAIN} per chain), histogram R̂ ≤ {RHAT_LIMIT}\n"
        );
    }
    s
}

/// "every state", "every 2nd state", "every 16th state".
fn stride_text(stride: u64) -> String {
    format!("every {}", crate::format::nth_state(stride))
}

fn summary(args: &SampleArgs, r: &SampleResult, labels: &[String], elapsed: f64) -> String {
    use std::fmt::Write as _;
    let mut s = String::new();
    let d = &r.diagnostics;
    match &r.repeated {
        None => {
            let _ = writeln!(
                s,
                "{} steps × {} chain(s) in {:.3} s: acceptance {:.4}, L1 error {:.5} ({} bins)",
                r.steps, r.chains, elapsed, r.acceptance_rate, r.l1_error, args.bins,
            );
            let worst = d.worst_bin.map_or(String::new(), |w| {
                format!(" (worst bin [{:.4}, {:.4}]: {:.0})", w.lo, w.hi, w.ess)
            });
            let _ = writeln!(
                s,
                "  histogram, {} batches per chain: ESS {:.0}{worst}, split R̂ {:.3}",
                d.batches_per_chain, r.ess, r.rhat
            );
            let _ = writeln!(
                s,
                "  x, {} ({} per chain): rank-normalised split R̂ {:.3}, bulk ESS {:.0}, tail ESS {:.0}",
                stride_text(d.trace_stride),
                d.trace_draws,
                d.rank_rhat,
                d.bulk_ess,
                d.tail_ess
            );
            s += &flags(r);
            for (k, v) in &r.acceptance_by_mutation {
                let _ = writeln!(s, "  acceptance of {k}: {v:.4}");
            }
            if r.modes.len() > 1 {
                for m in &r.modes {
                    let _ = writeln!(
                        s,
                        "  mode [{:.4}, {:.4}]: mass {:.4} (exact {:.4})",
                        m.lo, m.hi, m.mass, m.exact_mass
                    );
                }
                let _ = writeln!(
                    s,
                    "  crossings between modes: {:.1} per chain",
                    r.modes[0].crossings_per_chain
                );
            }
        }
        Some(q) => {
            let _ = writeln!(
                s,
                "{} repeats of {} steps × {} chain(s) in {:.3} s, mean [95% interval]:",
                q.repeats, r.steps, r.chains, elapsed
            );
            let _ = writeln!(s, "  L1 error ({} bins): {}", args.bins, q.l1_error.show());
            let _ = writeln!(
                s,
                "  histogram ESS ({} batches per chain): {}",
                d.batches_per_chain,
                q.ess.show()
            );
            let _ = writeln!(s, "  ESS of the worst bin: {}", q.worst_bin_ess.show());
            let _ = writeln!(s, "  histogram split R̂: {}", q.rhat.show());
            let _ = writeln!(
                s,
                "  rank-normalised split R̂ of x ({}): {}",
                stride_text(d.trace_stride),
                q.rank_rhat.show()
            );
            let _ = writeln!(s, "  bulk ESS of x: {}", q.bulk_ess.show());
            let _ = writeln!(s, "  tail ESS of x: {}", q.tail_ess.show());
            let min_ess = MIN_ESS_PER_CHAIN * r.chains as f64;
            let by: Vec<String> = [
                ("rank_rhat", format!("rank R̂ > {RANK_RHAT_LIMIT}")),
                ("bulk_ess", format!("bulk ESS < {min_ess:.0}")),
                ("tail_ess", format!("tail ESS < {min_ess:.0}")),
                ("rhat", format!("histogram R̂ > {RHAT_LIMIT}")),
            ]
            .into_iter()
            .map(|(k, text)| format!("{text} in {}", q.flagged_by[k]))
            .collect();
            let _ = writeln!(
                s,
                "  {}flagged in {} of {} repeats ({})",
                if q.flagged > 0 { "⚠ " } else { "" },
                q.flagged,
                q.repeats,
                by.join(", ")
            );
            if r.chains < 2 {
                s += "  ⚠ one chain: R̂ compares its two halves only, and cannot see a mode the chain never visits (use --chains 2 or more)\n";
            }
            let _ = writeln!(s, "  acceptance: {}", q.acceptance_rate.show());
            for l in labels {
                let e = interval::mean(
                    &r.repeats
                        .iter()
                        .map(|o| o.acceptance_by_mutation.get(l).copied().unwrap_or(f64::NAN))
                        .collect::<Vec<_>>(),
                );
                let _ = writeln!(s, "  acceptance of {l}: {}", e.show());
            }
            if r.modes.len() > 1 {
                for (m, e) in r.modes.iter().zip(&q.mode_mass) {
                    let _ = writeln!(
                        s,
                        "  mode [{:.4}, {:.4}]: mass {} (exact {:.4})",
                        m.lo,
                        m.hi,
                        e.show(),
                        m.exact_mass
                    );
                }
                let _ = writeln!(
                    s,
                    "  crossings between modes per chain: {}",
                    q.mode_crossings[0].show()
                );
            }
        }
    }
    s
}

/// `text`, cut at `n` characters with an ellipsis at the end.
fn shorten(text: &str, n: usize) -> String {
    if text.chars().count() <= n {
        text.to_string()
    } else {
        format!("{}…", text.chars().take(n - 1).collect::<String>())
    }
}

fn plot(path: &Path, args: &SampleArgs, r: &SampleResult, traces: &[Vec<f64>]) -> Result<()> {
    let step: Vec<(f64, f64)> = r
        .edges
        .windows(2)
        .zip(&r.reference_density)
        .flat_map(|(e, &d)| [(e[0], d), (e[1], d)])
        .collect();
    let panel = HistPanel {
        // "R-hat": the combining hat of R̂ does not render in the plot font.
        title: format!(
            "L1 = {:.4}, acceptance {:.3}, rank R-hat = {:.3}{}",
            r.l1_error,
            r.acceptance_rate,
            r.diagnostics.rank_rhat,
            if r.diagnostics.flagged_by.is_empty() {
                String::new()
            } else {
                format!(" (flagged: {})", r.diagnostics.flagged_by.join(", "))
            }
        ),
        edges: r.edges.clone(),
        density: r.density.clone(),
        reference: step,
        reference_name: "normalised target (quadrature)".into(),
    };
    let mut chart = LineChart::new(
        format!("Traces of the {} chains (thinned)", traces.len().min(8)),
        "mutation",
        "x",
    );
    let stride = r.diagnostics.trace_stride;
    for (k, t) in traces.iter().take(8).enumerate() {
        let every = t.len().div_ceil(PLOT_POINTS).max(1);
        chart = chart.line(Line::new(
            format!("chain {}", k + 1),
            t.iter()
                .enumerate()
                .step_by(every)
                .map(|(d, &x)| ((1 + d as u64 * stride) as f64, x))
                .collect(),
        ));
    }
    let title = format!(
        "f(x) = {} — {} steps × {} chain(s)",
        shorten(&args.target, TITLE_CHARS),
        args.steps,
        args.chains
    );
    save_histogram_and_chart_png(path, &title, &panel, &chart)
        .map_err(|e| Error::bad(format!("--plot {}: {e}", path.display())))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn modes_split_at_zeros_and_deep_dips_only() {
        let two =
            |x: f64| (-((x - 0.25) / 0.02).powi(2)).exp() + (-((x - 0.75) / 0.02).powi(2)).exp();
        let m = mode_regions(two, 0.0, 1.0);
        assert_eq!(m.len(), 2, "{m:?}");
        assert!((m[0].1 - 0.5).abs() < 0.01, "{m:?}");
        let gap = |x: f64| if (x - 0.5).abs() < 0.1 { 0.0 } else { 1.0 };
        assert_eq!(mode_regions(gap, 0.0, 1.0).len(), 2);
        assert_eq!(
            mode_regions(|x| (x - 0.5) * (x - 0.5) + 0.1, 0.0, 1.0).len(),
            1
        );
        assert_eq!(
            mode_regions(|x| 1.0 + 0.5 * (10.0 * x).sin(), 0.0, 1.0).len(),
            1
        );
        assert_eq!(shorten("abcdef", 4), "abc…");
        let every: Vec<String> = [1, 2, 16, 32, 1 << 21].map(stride_text).to_vec();
        assert_eq!(
            every,
            [
                "every state",
                "every 2nd state",
                "every 16th state",
                "every 32nd state",
                "every 2097152nd state"
            ]
        );
    }
}
