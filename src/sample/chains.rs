//! The chains of one `metro sample` run, in segments.
//!
//! A run is checked and prepared once ([`Settings::prepare`] gives a
//! [`Sampler`]), then [`Sampler::once`] runs every chain of one repeat. It
//! advances all chains to a stop, shows a [`Watch`] the run so far
//! ([`Progress`]), and goes on to the next stop. A chain keeps its state,
//! generator, counters and recorders between segments. Cutting `n` steps
//! into segments runs the same steps in the same order, so the numbers of a
//! run do not depend on where its stops are: `metro sample` makes one
//! segment, `metro serve` many, and both give the same bits
//! (`tests/serve_api.rs` checks it).

use std::collections::BTreeMap;

use rayon::prelude::*;

use crate::engine::{Acceptance, Chain, InvalidTarget, Recorder, Visited};
use crate::error::{Error, Result};
use crate::expr::Expr;
use crate::mutations::{Mixture, Step1D};
// The states of x kept for the rank-normalised diagnostics and `--traces`
// are bounded as the 1D reports' (TRACE_VALUES in all, TRACE_PER_CHAIN a
// chain): a longer chain is thinned (every 2nd, 4th, ... state), which
// leaves R̂ as it is and costs ESS only where the chain's autocorrelation
// time is shorter than the stride.
use crate::oned::{Interval, TRACE_PER_CHAIN, TRACE_VALUES, stratified_starts};
use crate::stats::ess::batch_count;
use crate::stats::{
    BatchedHistogram, Histogram, MIN_ESS_PER_CHAIN, RANK_RHAT_LIMIT, RHAT_LIMIT, RankDiagnostics,
    Trace, histogram_mixing, l1_error, rank_diagnostics,
};

use super::result::{Diagnostics, Mode, Once, WorstBin};
use super::settings::{Record, Settings, parse_domain, parse_mutation};

/// Probe points used to check the target before sampling.
pub const PROBES: usize = 64;
/// Points of the grid on which modes are found.
const MODE_GRID: usize = 2048;
/// Two peaks are separate modes when f between them falls below this share
/// of the lower peak.
const MODE_DIP: f64 = 0.01;

/// A run checked and ready: the parsed target and mixture, the reference
/// histogram, the mode regions and the batch layout.
pub struct Sampler {
    pub settings: Settings,
    pub lo: f64,
    pub hi: f64,
    expr: Expr,
    /// Each mutation's name in the acceptance counts, in mixture order.
    pub labels: Vec<String>,
    mixture: Mixture<Step1D>,
    /// Bin edges, `bins + 1` of them.
    pub edges: Vec<f64>,
    /// The normalised target's mass in each bin (quadrature).
    pub reference: Vec<f64>,
    /// The mode regions of f, and each one's exact share of the mass.
    pub regions: Vec<(f64, f64)>,
    exact_mode_mass: Vec<f64>,
    batches: usize,
    batch: u64,
    trace_capacity: usize,
}

/// What a run shows its watcher between segments, and whether it goes on.
pub trait Watch {
    /// The step count (per chain) of the next stop after `done` of `steps`;
    /// the run keeps it within `done + 1 ..= steps`. By default one stop,
    /// at the end.
    fn next_stop(&mut self, _done: u64, steps: u64) -> u64 {
        steps
    }
    /// The run so far, after every segment; `false` stops the run.
    fn seen(&mut self, _progress: &Progress) -> bool {
        true
    }
}

/// The watcher of a run nobody watches: one segment, never stopped.
impl Watch for () {}

/// The chains of a run between two segments.
pub struct Progress<'a> {
    /// Steps each chain has made.
    pub steps: u64,
    sampler: &'a Sampler,
    histograms: Vec<&'a Histogram>,
    acceptance: Acceptance,
    traces: Vec<&'a Trace>,
}

impl Progress<'_> {
    /// Every chain's histogram, pooled.
    pub fn histogram(&self) -> Histogram {
        self.sampler.pooled(self.histograms.iter().copied())
    }

    /// The pooled histogram's density, the page's histogram.
    pub fn density(&self) -> Vec<f64> {
        self.sampler.density(&self.histogram().masses())
    }

    /// L1 error of the pooled histogram against the reference.
    pub fn l1_error(&self) -> f64 {
        l1_error(&self.histogram().masses(), &self.sampler.reference)
    }

    /// All chains' proposal and acceptance counts.
    pub fn acceptance(&self) -> &Acceptance {
        &self.acceptance
    }

    /// Each mutation's acceptance rate so far.
    pub fn acceptance_by_mutation(&self) -> BTreeMap<String, f64> {
        self.sampler.acceptance_by_mutation(&self.acceptance)
    }

    /// Every chain's kept states so far (thinned by [`Progress::stride`]).
    pub fn traces(&self) -> Vec<&[f64]> {
        self.traces.iter().map(|t| t.values.as_slice()).collect()
    }

    /// Steps between two kept states.
    pub fn stride(&self) -> u64 {
        self.traces.first().map_or(1, |t| t.stride)
    }

    /// The rank-normalised diagnostics of the states so far (costly: it
    /// sorts every kept state).
    pub fn rank(&self) -> RankDiagnostics {
        let traces: Vec<Vec<f64>> = self.traces.iter().map(|t| t.values.clone()).collect();
        rank_diagnostics(&traces)
    }

    /// What flags the run so far by the rank diagnostics `rank` (the
    /// histogram's R̂ needs whole batches, so only the finished run has it).
    pub fn flagged_by(&self, rank: &RankDiagnostics) -> Vec<String> {
        flagged_by(rank, f64::NAN, self.sampler.settings.chains)
    }
}

/// The diagnostics that flag a run: Stan's and ArviZ's rules on x, and the
/// histogram's R̂ (NaN when not known yet).
pub fn flagged_by(rank: &RankDiagnostics, histogram_rhat: f64, chains: usize) -> Vec<String> {
    let min_ess = MIN_ESS_PER_CHAIN * chains as f64;
    [
        ("rank_rhat", rank.rhat > RANK_RHAT_LIMIT),
        ("bulk_ess", rank.bulk_ess < min_ess),
        ("tail_ess", rank.tail_ess < min_ess),
        ("rhat", histogram_rhat > RHAT_LIMIT),
    ]
    .into_iter()
    .filter(|f| f.1)
    .map(|f| f.0.to_string())
    .collect()
}

impl Settings {
    /// Check every setting and the target, and prepare the run: one line
    /// naming the option on any bad input, before a chain runs.
    pub fn prepare(&self) -> Result<Sampler> {
        let (lo, hi) = parse_domain(&self.domain)?;
        let expr = Expr::parse(&self.target)
            .map_err(|e| Error::bad(format!("--target {:?}: {e}", self.target)))?;
        self.check_counts()?;
        let mut labels = Vec::new();
        let mut bases: Vec<String> = Vec::new();
        let mut weighted = Vec::new();
        for s in &self.mutation_specs() {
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
        for x in (0..PROBES).map(|i| lo + (hi - lo) * (i as f64 + 0.5) / PROBES as f64) {
            let v = f(x);
            if !(v >= 0.0 && v.is_finite()) {
                return Err(Error::bad(format!(
                    "--target {:?} is {v} at x = {x}: f must be finite and >= 0",
                    self.target
                )));
            }
        }
        if let Some(x) = self.start
            && !(x >= lo && x <= hi)
        {
            return Err(Error::bad(format!(
                "--start {x} is outside the domain [{lo}, {hi}]"
            )));
        }
        // ∫ f over the domain, bin by bin: nothing to sample when it is 0, and no
        // normalised target when it is infinite or NaN.
        let edges = Histogram::new(lo, hi, self.bins).edges();
        let raw = crate::quadrature::bin_masses(f, &edges, Default::default());
        let total = crate::stats::sum(&raw);
        if !(total > 0.0 && total.is_finite()) {
            return Err(Error::bad(format!(
                "--target {:?}: its integral over [{lo}, {hi}] is {total}: there is no distribution to sample (f must integrate to a finite number > 0)",
                self.target
            )));
        }
        let reference: Vec<f64> = raw.iter().map(|m| m / total).collect();
        let regions = mode_regions(f, lo, hi);
        let exact_mode_mass: Vec<f64> = regions
            .iter()
            .map(|&(a, b)| crate::quadrature::integrate(f, a, b, Default::default()).value / total)
            .collect();
        let batches = batch_count(self.steps, self.chains, self.bins);
        Ok(Sampler {
            settings: self.clone(),
            lo,
            hi,
            labels,
            mixture,
            edges,
            reference,
            regions,
            exact_mode_mass,
            batches,
            batch: self.steps.div_ceil(batches as u64),
            trace_capacity: (TRACE_VALUES / self.chains).min(TRACE_PER_CHAIN),
            expr,
        })
    }
}

/// What one chain records: the histogram, its batches, the mode regions and
/// the thinned trace of x.
type Records = ((Histogram, BatchedHistogram), (Regions, Trace));

/// One chain of a run with what it has recorded so far.
struct Walker<'t, T> {
    chain: Chain<'t, f64, T, Mixture<Step1D>>,
    records: Records,
    failed: Option<InvalidTarget>,
}

impl<T: crate::engine::Target<f64>> Walker<'_, T> {
    fn advance(&mut self, n: u64, recording: Record) {
        let done = match recording {
            Record::ExpectedValues => self.chain.run(n, &mut self.records),
            Record::Visited => self.chain.run(n, &mut Visited(&mut self.records)),
        };
        self.failed = done.err();
    }
}

impl Sampler {
    /// Every chain of one repeat, seeded by `seed`, stopping where `watch`
    /// asks; `None` when the watcher stopped it. `keep_traces` keeps every
    /// chain's states in the result (for `--plot` and `--traces`).
    pub fn once(
        &self,
        seed: u64,
        keep_traces: bool,
        watch: &mut dyn Watch,
    ) -> Result<Option<Once>> {
        let s = &self.settings;
        let (lo, hi) = (self.lo, self.hi);
        let f = |x: f64| self.expr.eval(x);
        let target = Interval { lo, hi, f };
        let bad_target = |e: InvalidTarget| Error::bad(format!("--target {:?}: {e}", s.target));
        let starts = match s.start {
            Some(x) => vec![x; s.chains],
            None => stratified_starts(lo, hi, s.chains, &mut crate::rng::stream(seed, u64::MAX)),
        };
        // Chain c's generator is stream c of the seed (as engine::run_parallel
        // gives job c), so its numbers depend on nothing but the seed and c.
        let mut walkers = Vec::with_capacity(s.chains);
        for (c, &x0) in starts.iter().enumerate() {
            let rng = crate::rng::stream(seed, c as u64);
            let chain = Chain::new(&target, self.mixture.clone(), x0, rng).map_err(bad_target)?;
            walkers.push(Walker {
                chain,
                records: (
                    (
                        Histogram::new(lo, hi, s.bins),
                        BatchedHistogram::new(lo, hi, s.bins, self.batches, self.batch),
                    ),
                    (Regions::new(&self.regions), Trace::new(self.trace_capacity)),
                ),
                failed: None,
            });
        }
        let mut done = 0;
        while done < s.steps {
            let stop = watch.next_stop(done, s.steps).clamp(done + 1, s.steps);
            walkers
                .par_iter_mut()
                .for_each(|w| w.advance(stop - done, s.recording));
            done = stop;
            // The first chain in index order that met an invalid f names it.
            if let Some(e) = walkers.iter().find_map(|w| w.failed.clone()) {
                return Err(bad_target(e));
            }
            let mut acceptance = Acceptance::default();
            for w in &walkers {
                acceptance.merge(&w.chain.stats);
            }
            let progress = Progress {
                steps: done,
                sampler: self,
                histograms: walkers.iter().map(|w| &w.records.0.0).collect(),
                acceptance,
                traces: walkers.iter().map(|w| &w.records.1.1).collect(),
            };
            if !watch.seen(&progress) {
                return Ok(None);
            }
        }
        Ok(Some(self.finish(seed, keep_traces, walkers)))
    }

    /// The numbers of a finished repeat, every chain reduced in index order.
    fn finish<T>(&self, seed: u64, keep_traces: bool, walkers: Vec<Walker<'_, T>>) -> Once {
        let s = &self.settings;
        let mut acceptance = Acceptance::default();
        let mut batches = Vec::new();
        let mut mode_weight = vec![0.0; self.regions.len()];
        let mut crossings = 0u64;
        let mut traces = Vec::new();
        let mut stride = 1;
        let hist = self.pooled(walkers.iter().map(|w| &w.records.0.0));
        for w in walkers {
            let ((_, b), (reg, t)) = w.records;
            acceptance.merge(&w.chain.stats);
            // A chain shorter than the batches has empty ones: leave them out.
            batches.push(
                b.masses()
                    .into_iter()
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
                lo: self.edges[w.bin],
                hi: self.edges[w.bin + 1],
                ess: w.ess,
            }),
            flagged_by: flagged_by(&rank, mixing.rhat, s.chains),
        };
        let weight: f64 = mode_weight.iter().sum();
        let masses = hist.masses();
        Once {
            seed,
            acceptance_rate: acceptance.rate(),
            acceptance_by_mutation: self.acceptance_by_mutation(&acceptance),
            density: self.density(&masses),
            l1_error: l1_error(&masses, &self.reference),
            ess: mixing.ess,
            rhat: mixing.rhat,
            diagnostics,
            modes: self
                .regions
                .iter()
                .zip(&self.exact_mode_mass)
                .zip(&mode_weight)
                .map(|((&(a, b), &exact), &w)| Mode {
                    lo: a,
                    hi: b,
                    exact_mass: exact,
                    mass: w / weight,
                    crossings_per_chain: crossings as f64 / s.chains as f64,
                })
                .collect(),
            traces: if keep_traces { traces } else { Vec::new() },
        }
    }

    /// The chains' histograms summed, in index order.
    fn pooled<'h>(&self, histograms: impl Iterator<Item = &'h Histogram>) -> Histogram {
        let mut hist = Histogram::new(self.lo, self.hi, self.settings.bins);
        for h in histograms {
            hist.merge(h);
        }
        hist
    }

    /// Bin masses as a density (mass over bin width).
    pub fn density(&self, masses: &[f64]) -> Vec<f64> {
        let width = (self.hi - self.lo) / self.settings.bins as f64;
        masses.iter().map(|m| m / width).collect()
    }

    fn acceptance_by_mutation(&self, a: &Acceptance) -> BTreeMap<String, f64> {
        self.labels
            .iter()
            .enumerate()
            .map(|(k, l)| (l.clone(), a.rate_of(k)))
            .collect()
    }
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
    }

    /// Stops every few steps, at odd places: the numbers are those of one
    /// segment, bit for bit, in both recordings.
    struct Every(u64, usize);
    impl Watch for Every {
        fn next_stop(&mut self, done: u64, _steps: u64) -> u64 {
            done + self.0
        }
        fn seen(&mut self, _p: &Progress) -> bool {
            self.1 += 1;
            true
        }
    }

    #[test]
    fn segments_give_the_bits_of_one_run() {
        for recording in [Record::ExpectedValues, Record::Visited] {
            let s = Settings {
                target: "exp(-((x-0.3)/0.05)^2) + 0.2".into(),
                mutations: vec!["walk:0.05@0.8".into(), "exp:0.001:0.5@0.2".into()],
                steps: 20_011,
                chains: 3,
                recording,
                ..Settings::default()
            };
            let sampler = s.prepare().unwrap();
            let one = sampler.once(7, true, &mut ()).unwrap().unwrap();
            let mut watch = Every(997, 0);
            let many = sampler.once(7, true, &mut watch).unwrap().unwrap();
            assert_eq!(watch.1, 21);
            let json = |o: &Once| serde_json::to_string(o).unwrap();
            assert_eq!(json(&one), json(&many));
            assert_eq!(one.traces_kept(), many.traces_kept());
        }
    }
}
