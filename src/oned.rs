//! Studies of chains on an interval: many independent runs of one mutation
//! strategy, with the error of their histograms at checkpoints.

use crate::engine::{Acceptance, Chain, InvalidTarget, Mutation, Recorder, Target, run_parallel};
use crate::rng::{Rng, uniform};
use crate::stats::{ErrorCurve, ErrorPoint, Histogram, Trace, l1_error};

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

/// Independent runs of one strategy, each recording expected values into a
/// histogram of `reference.len()` bins on [lo, hi] and measuring the L1
/// error against the reference bin probabilities at every checkpoint.
pub struct L1Study<'a> {
    pub lo: f64,
    pub hi: f64,
    pub reference: &'a [f64],
    pub checkpoints: &'a [u64],
    pub runs: usize,
    pub start: Start,
}

/// What the runs of an [`L1Study`] measured.
#[derive(Debug, Clone)]
pub struct L1Outcome {
    pub curve: ErrorCurve,
    pub acceptance: Acceptance,
    pub kinds: Vec<String>,
    /// Each run's L1 error at the last checkpoint.
    pub final_errors: Vec<f64>,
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
            let mut rec = (Histogram::new(self.lo, self.hi, bins), extra());
            let mut chain = Chain::new(target, mutation.clone(), x0, rng)?;
            let mut measured = Vec::with_capacity(self.checkpoints.len());
            let points = chain.run_checkpoints(self.checkpoints, &mut rec, |(h, r)| {
                measured.push(measure(r));
                l1_error(&h.masses(), self.reference)
            })?;
            Ok((points, chain.stats, measured))
        });
        let mut per_run: Vec<Vec<ErrorPoint>> = Vec::with_capacity(runs.len());
        let mut measured = Vec::with_capacity(runs.len());
        let mut acceptance = Acceptance::default();
        for r in runs {
            let (points, stats, m) = r?;
            acceptance.merge(&stats);
            per_run.push(points);
            measured.push(m);
        }
        let final_errors = per_run
            .iter()
            .map(|r| r.last().map_or(f64::NAN, |p| p.error))
            .collect();
        Ok((
            L1Outcome {
                curve: ErrorCurve::average(&per_run),
                acceptance,
                kinds: mutation.kind_names(),
                final_errors,
            },
            measured,
        ))
    }
}

/// Effective sample size per step of a strategy: the mean over `runs`
/// chains of `steps` steps of ESS(x)/steps (trace thinned to 2^16 values).
pub fn ess_per_step<T, M>(
    target: &T,
    mutation: &M,
    start: Start,
    steps: u64,
    runs: usize,
    seed: u64,
) -> Result<f64, InvalidTarget>
where
    T: Target<f64> + Sync,
    M: Mutation<f64> + Clone + Sync,
{
    let ess = run_parallel(runs, seed, |_, mut rng| {
        let x0 = start.draw(&mut rng);
        let mut trace = Trace::new(1 << 16);
        let mut chain = Chain::new(target, mutation.clone(), x0, rng)?;
        chain.run(steps, &mut trace)?;
        Ok(trace.ess() / steps as f64)
    });
    let ess: Result<Vec<f64>, InvalidTarget> = ess.into_iter().collect();
    Ok(crate::stats::mean(&ess?))
}
