//! Studies of chains on an interval: many independent runs of one mutation
//! strategy, with the error of their histograms at checkpoints.

use serde::{Deserialize, Serialize};

use crate::curve::{ErrorPoint, Runs};
use crate::engine::{
    Acceptance, Chain, InvalidTarget, Mutation, Recorder, Target, Visited, run_parallel,
};
use crate::rng::{Rng, uniform};
use crate::stats::{BatchedHistogram, Histogram, HistogramMixing, histogram_mixing, l1_error};

/// f restricted to [lo, hi]: zero outside, where f itself is never evaluated.
#[derive(Debug, Clone, Copy)]
pub struct Interval<F> {
    pub lo: f64,
    pub hi: f64,
    pub f: F,
}

impl<F: Fn(f64) -> f64> Target<f64> for Interval<F> {
    #[inline(always)]
    fn f(&self, x: &f64) -> f64 {
        if *x >= self.lo && *x <= self.hi {
            (self.f)(*x)
        } else {
            0.0
        }
    }
}

/// Where each run starts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Start {
    At(f64),
    /// Uniform on [lo, hi], drawn from the run's own generator.
    Uniform {
        lo: f64,
        hi: f64,
    },
}

impl Start {
    pub fn draw(&self, rng: &mut Rng) -> f64 {
        match *self {
            Start::At(x) => x,
            Start::Uniform { lo, hi } => lo + (hi - lo) * uniform(rng),
        }
    }
}

/// What a chain's histogram records each step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Recording {
    /// Slide 15: x with weight 1 − a and x′ with weight a.
    ExpectedValues,
    /// Slide 13: the state after the step, weight 1.
    Visited,
}

/// Independent runs of one strategy, each recording into a histogram of
/// `reference.len()` bins on [lo, hi] and measuring the L1 error against the
/// reference bin probabilities at every checkpoint.
pub struct L1Study<'a> {
    pub lo: f64,
    pub hi: f64,
    pub reference: &'a [f64],
    pub checkpoints: &'a [u64],
    pub runs: usize,
    pub start: Start,
    pub recording: Recording,
}

/// What the runs of an [`L1Study`] measured.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct L1Outcome {
    /// Each run's L1 error at every checkpoint.
    pub runs: Runs,
    /// Each run's proposal and acceptance counts.
    pub acceptance: Vec<Acceptance>,
    /// Names of the mutation kinds, as indexed in the counts.
    pub kinds: Vec<String>,
}

impl L1Outcome {
    /// The counts of all runs together.
    pub fn total_acceptance(&self) -> Acceptance {
        let mut a = Acceptance::default();
        for r in &self.acceptance {
            a.merge(r);
        }
        a
    }

    /// Each run's acceptance rate of the kind named `kind` (empty when no
    /// kind has that name).
    pub fn rates_of(&self, kind: &str) -> Vec<f64> {
        match self.kinds.iter().position(|k| k == kind) {
            Some(k) => self.acceptance.iter().map(|a| a.rate_of(k)).collect(),
            None => Vec::new(),
        }
    }
}

impl L1Study<'_> {
    pub fn run<T, M>(&self, target: &T, mutation: &M, seed: u64) -> Result<L1Outcome, InvalidTarget>
    where
        T: Target<f64> + Sync,
        M: Mutation<f64> + Clone + Sync,
    {
        self.run_with(target, mutation, seed, || (), |_| ())
            .map(|(o, _)| o)
    }

    /// [`L1Study::run`] with a second recorder beside each run's histogram:
    /// `extra()` makes it, `measure` reads it at every checkpoint. Returns,
    /// per run, the measurements at the checkpoints.
    pub fn run_with<T, M, R, X, E, F>(
        &self,
        target: &T,
        mutation: &M,
        seed: u64,
        extra: E,
        measure: F,
    ) -> Result<(L1Outcome, Vec<Vec<X>>), InvalidTarget>
    where
        T: Target<f64> + Sync,
        M: Mutation<f64> + Clone + Sync,
        R: Recorder<f64>,
        X: Send,
        E: Fn() -> R + Sync,
        F: Fn(&R) -> X + Sync,
    {
        let bins = self.reference.len();
        let runs = run_parallel(self.runs, seed, |_, mut rng| {
            let x0 = self.start.draw(&mut rng);
            let hist = Histogram::new(self.lo, self.hi, bins);
            let mut chain = Chain::new(target, mutation.clone(), x0, rng)?;
            let mut measured = Vec::with_capacity(self.checkpoints.len());
            let points = match self.recording {
                Recording::ExpectedValues => {
                    let mut rec = (hist, extra());
                    chain.run_checkpoints(self.checkpoints, &mut rec, |(h, r)| {
                        measured.push(measure(r));
                        l1_error(&h.masses(), self.reference)
                    })?
                }
                Recording::Visited => {
                    let mut rec = (Visited(hist), extra());
                    chain.run_checkpoints(self.checkpoints, &mut rec, |(h, r)| {
                        measured.push(measure(r));
                        l1_error(&h.0.masses(), self.reference)
                    })?
                }
            };
            Ok((points, chain.stats, measured))
        });
        let mut per_run: Vec<Vec<ErrorPoint>> = Vec::with_capacity(runs.len());
        let mut measured = Vec::with_capacity(runs.len());
        let mut acceptance = Vec::with_capacity(runs.len());
        for r in runs {
            let (points, stats, m) = r?;
            acceptance.push(stats);
            per_run.push(points);
            measured.push(m);
        }
        Ok((
            L1Outcome {
                runs: Runs::new(per_run),
                acceptance,
                kinds: mutation.kind_names(),
            },
            measured,
        ))
    }
}

/// `n` starts spread over [lo, hi]: one uniform draw in each of `n` equal
/// strata, so chains begin apart and a stuck one cannot hide behind the others.
pub fn stratified_starts(lo: f64, hi: f64, n: usize, rng: &mut Rng) -> Vec<f64> {
    (0..n)
        .map(|c| lo + (hi - lo) * (c as f64 + uniform(rng)) / n as f64)
        .collect()
}

/// How well `chains` chains of `steps` steps, started at stratified points of
/// [lo, hi], agree on the histogram of `bins` bins: the batch-means effective
/// sample size of the pooled histogram and the largest R̂ of its bins, from
/// `batches` equal batches per chain. Chains run in parallel; the result does
/// not depend on the thread count.
#[allow(clippy::too_many_arguments)]
pub fn histogram_mixing_of<T, M>(
    target: &T,
    mutation: &M,
    (lo, hi): (f64, f64),
    bins: usize,
    steps: u64,
    chains: usize,
    batches: usize,
    seed: u64,
) -> Result<HistogramMixing, InvalidTarget>
where
    T: Target<f64> + Sync,
    M: Mutation<f64> + Clone + Sync,
{
    let starts = stratified_starts(lo, hi, chains, &mut crate::rng::stream(seed, u64::MAX));
    let len = (steps / batches as u64).max(1);
    let masses = run_parallel(chains, seed, |c, rng| {
        let mut rec = BatchedHistogram::new(lo, hi, bins, batches, len);
        let mut chain = Chain::new(target, mutation.clone(), starts[c], rng)?;
        chain.run(len * batches as u64, &mut rec)?;
        Ok(rec.masses())
    });
    let masses: Result<Vec<_>, InvalidTarget> = masses.into_iter().collect();
    Ok(histogram_mixing(&masses?))
}
