//! Studies of chains on an interval: many independent runs of one mutation
//! strategy, with the error of their histograms at checkpoints.

use serde::{Deserialize, Serialize};

use crate::curve::{ErrorPoint, Runs};
use crate::engine::{
    Acceptance, Chain, InvalidTarget, Kinds, Mutation, Recorder, Target, Visited, run_parallel,
};
use crate::rng::{Generator, uniform};
use crate::stats::ess::batch_count;
use crate::stats::{
    BatchedHistogram, Histogram, HistogramMixing, MIN_ESS_PER_CHAIN, RANK_RHAT_LIMIT, RHAT_LIMIT,
    RankDiagnostics, Trace, histogram_mixing, l1_error, rank_diagnostics,
};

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
    pub fn draw(&self, rng: &mut Generator) -> f64 {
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

/// What one run of an [`L1Study`] measured.
#[derive(Debug, Clone, PartialEq)]
pub struct L1Run<X> {
    /// The L1 error at every checkpoint.
    pub errors: Vec<ErrorPoint>,
    pub acceptance: Acceptance,
    /// The second recorder's measurement at every checkpoint
    /// ([`L1Study::run_with`]).
    pub measured: Vec<X>,
}

impl L1Outcome {
    /// The outcome of runs 0, 1, … of one strategy, whose mutation kinds are
    /// `kinds`, with the second recorder's measurements per run: the first
    /// error of any run, if one failed.
    pub fn collect<X>(
        runs: Vec<Result<L1Run<X>, InvalidTarget>>,
        kinds: Kinds,
    ) -> Result<(L1Outcome, Vec<Vec<X>>), InvalidTarget> {
        let mut per_run: Vec<Vec<ErrorPoint>> = Vec::with_capacity(runs.len());
        let mut measured = Vec::with_capacity(runs.len());
        let mut acceptance = Vec::with_capacity(runs.len());
        for r in runs {
            let r = r?;
            acceptance.push(r.acceptance);
            per_run.push(r.errors);
            measured.push(r.measured);
        }
        Ok((
            L1Outcome {
                runs: Runs::new(per_run),
                acceptance,
                kinds: kinds.to_strings(),
            },
            measured,
        ))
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
        let runs = run_parallel(self.runs, seed, |_, rng| {
            self.run_one_with(target, mutation, rng, &extra, &measure)
        });
        L1Outcome::collect(runs, mutation.kinds())
    }

    /// Several strategies on one target, `(mutation, seed)` each, timed in
    /// interleaved rounds ([`interleaved`]): run k of every strategy in
    /// round k. Each strategy's outcome is, but for its run times, the
    /// very one [`L1Study::run`] gives with its seed.
    pub fn run_interleaved<T, M>(
        &self,
        target: &T,
        strategies: &[(M, u64)],
    ) -> Result<Vec<L1Outcome>, InvalidTarget>
    where
        T: Target<f64> + Sync,
        M: Mutation<f64> + Clone + Sync,
    {
        let per_strategy = interleaved(self.runs, strategies, |(m, seed), k| {
            self.run_one_with(
                target,
                m,
                crate::rng::stream(*seed, k as u64),
                &|| (),
                &|_: &()| (),
            )
        });
        strategies
            .iter()
            .zip(per_strategy)
            .map(|((m, _), runs)| L1Outcome::collect(runs, m.kinds()).map(|(o, _)| o))
            .collect()
    }

    /// One run from the generator `rng`: run k of [`L1Study::run_with`] is
    /// this with `rng::stream(seed, k)`, so runs can be scheduled in any
    /// order ([`interleaved`]) and keep their numbers.
    pub fn run_one_with<T, M, R, X, E, F>(
        &self,
        target: &T,
        mutation: &M,
        mut rng: Generator,
        extra: &E,
        measure: &F,
    ) -> Result<L1Run<X>, InvalidTarget>
    where
        T: Target<f64>,
        M: Mutation<f64> + Clone,
        R: Recorder<f64>,
        E: Fn() -> R,
        F: Fn(&R) -> X,
    {
        let bins = self.reference.len();
        let x0 = self.start.draw(&mut rng);
        let hist = Histogram::new(self.lo, self.hi, bins);
        let mut chain = Chain::new(target, mutation.clone(), x0, rng)?;
        let mut measured = Vec::with_capacity(self.checkpoints.len());
        let errors = match self.recording {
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
        Ok(L1Run {
            errors,
            acceptance: chain.stats,
            measured,
        })
    }
}

/// Replicate k of every arm (a method, a strategy, a case) for k in
/// 0..`rounds`, in interleaved rounds: round k runs the arms one after the
/// other from arm k mod A on (k, k + 1, …, mod A), so every arm goes first
/// in every A-th round and none always runs first or last. Rounds run in
/// parallel, like the runs of
/// [`run_parallel`]. Returns `out[arm][k]`.
///
/// Why: timed one arm after another, whatever the machine was doing while
/// one arm ran (another job, a clock that throttles) is charged to that arm
/// alone and reads as a difference between methods. In rounds, drifting
/// load falls on every arm alike. `run(arm, k)` must take its numbers from
/// the arm and k alone (a generator derived from them), never from the
/// order, so that only run times see the schedule.
pub fn interleaved<A, R, F>(rounds: usize, arms: &[A], run: F) -> Vec<Vec<R>>
where
    A: Sync,
    R: Send,
    F: Fn(&A, usize) -> R + Sync,
{
    use rayon::prelude::*;
    let n = arms.len();
    let by_round: Vec<Vec<Option<R>>> = (0..rounds)
        .into_par_iter()
        .map(|k| {
            let mut out: Vec<Option<R>> = (0..n).map(|_| None).collect();
            for j in 0..n {
                let a = (k + j) % n;
                out[a] = Some(run(&arms[a], k));
            }
            out
        })
        .collect();
    let mut per_arm: Vec<Vec<R>> = (0..n).map(|_| Vec::with_capacity(rounds)).collect();
    for round in by_round {
        for (a, r) in round.into_iter().enumerate() {
            per_arm[a].push(r.expect("every arm ran in every round"));
        }
    }
    per_arm
}

/// `f` of every item, in parallel (rayon), returned in the items' order:
/// for studies independent of one another whose results must not depend on
/// the thread count (each takes its generator from its own seed).
pub fn each_in_parallel<A, R, F>(items: &[A], f: F) -> Vec<R>
where
    A: Sync,
    R: Send,
    F: Fn(&A) -> R + Sync,
{
    use rayon::prelude::*;
    items.par_iter().map(&f).collect()
}

/// `n` starts spread over [lo, hi]: one uniform draw in each of `n` equal
/// strata, so chains begin apart and a stuck one cannot hide behind the others.
pub fn stratified_starts(lo: f64, hi: f64, n: usize, rng: &mut Generator) -> Vec<f64> {
    (0..n)
        .map(|c| lo + (hi - lo) * (c as f64 + uniform(rng)) / n as f64)
        .collect()
}

/// Most states of x one chain of [`mixing_of`] keeps (as `metro sample`):
/// a longer chain keeps every 2nd, 4th, … state ([`Trace`]).
pub const TRACE_PER_CHAIN: usize = 1 << 16;

/// Most states all chains of [`mixing_of`] keep together (32 MiB).
pub const TRACE_VALUES: usize = 1 << 22;

/// How well chains started apart agree: on the histogram (its ESS, worst
/// bin and split R̂ from about √n batches per chain) and on x (the
/// rank-normalised split R̂, bulk ESS and tail ESS of Stan and ArviZ), with
/// which of Stan's and the histogram's rules flag them. Every number is
/// written to JSON so that an infinite or undefined one reads back as
/// itself ([`crate::nonfinite`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Mixing {
    pub chains: usize,
    /// Steps of each chain: `batches` × the batch length.
    pub steps: u64,
    /// Batches per chain ([`batch_count`]).
    pub batches: usize,
    /// The histogram's ESS, Σ p̂(1 − p̂) / Σ Var(p̂) over its bins
    /// ([`HistogramMixing::ess`]), in states of all chains together.
    #[serde(with = "crate::nonfinite")]
    pub histogram_ess: f64,
    /// The bin of lowest ESS ([`HistogramMixing::worst_bin`]).
    pub worst_bin: Option<usize>,
    #[serde(with = "crate::nonfinite")]
    pub worst_bin_ess: f64,
    /// Split-chain R̂ of the batch masses, variances summed over bins.
    #[serde(with = "crate::nonfinite")]
    pub histogram_rhat: f64,
    /// x's rank-normalised split R̂ ([`RankDiagnostics::rhat`]) and its two
    /// parts.
    #[serde(with = "crate::nonfinite")]
    pub rank_rhat: f64,
    #[serde(with = "crate::nonfinite")]
    pub rank_rhat_bulk: f64,
    #[serde(with = "crate::nonfinite")]
    pub rank_rhat_folded: f64,
    /// x's bulk and tail ESS, in kept states of all chains.
    #[serde(with = "crate::nonfinite")]
    pub bulk_ess: f64,
    #[serde(with = "crate::nonfinite")]
    pub tail_ess: f64,
    /// The traces keep every `trace_stride`-th state, `trace_draws` per chain.
    pub trace_stride: u64,
    pub trace_draws: usize,
}

impl Mixing {
    fn new(
        chains: usize,
        steps: u64,
        batches: usize,
        h: HistogramMixing,
        x: RankDiagnostics,
        (trace_stride, trace_draws): (u64, usize),
    ) -> Mixing {
        Mixing {
            chains,
            steps,
            batches,
            histogram_ess: h.ess,
            worst_bin: h.worst_bin.map(|w| w.bin),
            worst_bin_ess: h.worst_bin.map_or(f64::NAN, |w| w.ess),
            histogram_rhat: h.rhat,
            rank_rhat: x.rhat,
            rank_rhat_bulk: x.rhat_bulk,
            rank_rhat_folded: x.rhat_folded,
            bulk_ess: x.bulk_ess,
            tail_ess: x.tail_ess,
            trace_stride,
            trace_draws,
        }
    }

    /// The bulk and tail ESS below which the chains are flagged:
    /// [`MIN_ESS_PER_CHAIN`] per chain.
    pub fn min_ess(&self) -> f64 {
        MIN_ESS_PER_CHAIN * self.chains as f64
    }

    /// Which rule flags these chains: Stan's (rank R̂ above
    /// [`RANK_RHAT_LIMIT`], bulk or tail ESS below [`Mixing::min_ess`]) and
    /// the histogram's (its R̂ above [`RHAT_LIMIT`]). A diagnostic that
    /// could not be computed (NaN) flags too.
    pub fn flags(&self) -> MixingFlags {
        let min = self.min_ess();
        MixingFlags {
            rank_rhat: self.rank_rhat.is_nan() || self.rank_rhat > RANK_RHAT_LIMIT,
            bulk_ess: self.bulk_ess.is_nan() || self.bulk_ess < min,
            tail_ess: self.tail_ess.is_nan() || self.tail_ess < min,
            histogram_rhat: self.histogram_rhat.is_nan() || self.histogram_rhat > RHAT_LIMIT,
        }
    }

    /// What flags these chains, in words ("rank R̂ 1.73 > 1.01"); empty
    /// when nothing does.
    pub fn flagged_by(&self) -> Vec<String> {
        let (f, min) = (self.flags(), self.min_ess());
        let r = crate::format::num;
        [
            (
                f.rank_rhat,
                format!("rank R̂ {} > {RANK_RHAT_LIMIT}", r(self.rank_rhat)),
            ),
            (f.bulk_ess, format!("bulk ESS {} < {min}", r(self.bulk_ess))),
            (f.tail_ess, format!("tail ESS {} < {min}", r(self.tail_ess))),
            (
                f.histogram_rhat,
                format!("histogram R̂ {} > {RHAT_LIMIT}", r(self.histogram_rhat)),
            ),
        ]
        .into_iter()
        .filter_map(|(on, text)| on.then_some(text))
        .collect()
    }
}

/// Which diagnostics of a [`Mixing`] flag its chains.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct MixingFlags {
    pub rank_rhat: bool,
    pub bulk_ess: bool,
    pub tail_ess: bool,
    pub histogram_rhat: bool,
}

/// How well `chains` chains of about `steps` steps, started at stratified
/// points of [lo, hi], mix ([`Mixing`]): the histogram of `bins` bins from
/// [`batch_count`] equal batches per chain (about √steps; the few steps past
/// the last whole batch are not run), and x from each chain's trace, thinned
/// to at most [`TRACE_PER_CHAIN`] states. The histogram's ESS is the iid
/// variance of the bin masses over their measured variance, its R̂ the
/// split-chain Gelman–Rubin R̂ of the batch masses with variances summed
/// over bins ([`histogram_mixing`]). Chains run in parallel; the result does
/// not depend on the thread count.
pub fn mixing_of<T, M>(
    target: &T,
    mutation: &M,
    (lo, hi): (f64, f64),
    bins: usize,
    steps: u64,
    chains: usize,
    seed: u64,
) -> Result<Mixing, InvalidTarget>
where
    T: Target<f64> + Sync,
    M: Mutation<f64> + Clone + Sync,
{
    let starts = stratified_starts(lo, hi, chains, &mut crate::rng::stream(seed, u64::MAX));
    let batches = batch_count(steps, chains, bins);
    let len = (steps / batches as u64).max(1);
    let capacity = (TRACE_VALUES / chains.max(1)).min(TRACE_PER_CHAIN);
    let runs = run_parallel(chains, seed, |c, rng| {
        let mut rec = (
            BatchedHistogram::new(lo, hi, bins, batches, len),
            Trace::new(capacity),
        );
        let mut chain = Chain::new(target, mutation.clone(), starts[c], rng)?;
        chain.run(len * batches as u64, &mut rec)?;
        Ok((rec.0.masses(), rec.1))
    });
    let (mut masses, mut traces, mut stride) = (Vec::new(), Vec::new(), 1);
    for r in runs {
        let (m, t): (_, Trace) = r?;
        masses.push(m);
        stride = t.stride;
        traces.push(t.values);
    }
    let draws = traces.iter().map(Vec::len).min().unwrap_or(0);
    Ok(Mixing::new(
        chains,
        len * batches as u64,
        batches,
        histogram_mixing(&masses),
        rank_diagnostics(&traces),
        (stride, draws),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mutations::{Uniform, Walk};
    use std::sync::Mutex;

    fn f1(x: f64) -> f64 {
        (x - 0.5) * (x - 0.5)
    }

    #[test]
    fn interleaved_rounds_rotate_the_order_and_keep_each_arms_results() {
        let order = Mutex::new(Vec::new());
        let arms = ["a", "b", "c"];
        let out = interleaved(7, &arms, |a, k| {
            order.lock().unwrap().push((k, *a));
            format!("{a}{k}")
        });
        for (a, name) in arms.iter().enumerate() {
            let expected: Vec<String> = (0..7).map(|k| format!("{name}{k}")).collect();
            assert_eq!(out[a], expected);
        }
        // Within each round the arms run from arm k mod 3 on.
        let order = order.into_inner().unwrap();
        for k in 0..7 {
            let round: Vec<&str> = order.iter().filter(|o| o.0 == k).map(|o| o.1).collect();
            let expected: Vec<&str> = (0..3).map(|j| arms[(k + j) % 3]).collect();
            assert_eq!(round, expected, "round {k}");
        }
    }

    /// Run times hidden: the outcome's numbers alone.
    fn numbers(o: &L1Outcome) -> String {
        crate::curve::without_clock(|| serde_json::to_string(o).unwrap())
    }

    #[test]
    fn interleaved_strategies_give_the_numbers_of_separate_studies() {
        let target = Interval {
            lo: 0.0,
            hi: 1.0,
            f: f1,
        };
        let reference: Vec<f64> = (0..10)
            .map(|k| {
                let cube = |x: f64| 4.0 * (x - 0.5).powi(3);
                cube((k + 1) as f64 / 10.0) - cube(k as f64 / 10.0)
            })
            .collect();
        let study = L1Study {
            lo: 0.0,
            hi: 1.0,
            reference: &reference,
            checkpoints: &[100, 1000, 3000],
            runs: 5,
            start: Start::Uniform { lo: 0.0, hi: 1.0 },
            recording: Recording::ExpectedValues,
        };
        let arms: Vec<(crate::mutations::Mix2<Uniform, Walk>, u64)> = [0.0, 0.1, 1.0]
            .iter()
            .enumerate()
            .map(|(i, &p)| {
                (
                    crate::mutations::uniform_or_walk(p, 0.0, 1.0, 0.1).unwrap(),
                    40 + i as u64,
                )
            })
            .collect();
        let together = study.run_interleaved(&target, &arms).unwrap();
        for ((m, seed), o) in arms.iter().zip(&together) {
            let alone = study.run(&target, m, *seed).unwrap();
            assert_eq!(numbers(o), numbers(&alone));
        }
        // The comparison can fail: another seed's numbers differ.
        let other = study.run(&target, &arms[1].0, 7).unwrap();
        assert_ne!(numbers(&together[1]), numbers(&other));
    }

    #[test]
    fn mixing_flags_chains_stuck_on_either_side_of_a_gap() {
        // f1 set to 0 within 0.1 of 0.5: a walk of reach ±0.05 never crosses.
        let gap = Interval {
            lo: 0.0,
            hi: 1.0,
            f: |x: f64| if (x - 0.5).abs() < 0.1 { 0.0 } else { f1(x) },
        };
        let stuck =
            mixing_of(&gap, &Walk::new(0.1).unwrap(), (0.0, 1.0), 20, 40_000, 4, 3).unwrap();
        let free = mixing_of(
            &gap,
            &Uniform::new(0.0, 1.0).unwrap(),
            (0.0, 1.0),
            20,
            40_000,
            4,
            3,
        )
        .unwrap();
        assert_eq!((stuck.batches, stuck.steps), (200, 40_000));
        assert!(
            stuck.rank_rhat > 1.2 && stuck.histogram_rhat > 1.2,
            "{stuck:?}"
        );
        let f = stuck.flags();
        assert!(f.rank_rhat && f.bulk_ess && f.histogram_rhat, "{stuck:?}");
        assert!(free.flagged_by().is_empty(), "{free:?}");
        assert!(free.bulk_ess > 20.0 * stuck.bulk_ess, "{stuck:?} {free:?}");
        assert!(stuck.worst_bin_ess <= stuck.histogram_ess);
        // What is written to JSON reads back as itself, infinities too.
        let odd = Mixing {
            histogram_rhat: f64::INFINITY,
            ..stuck
        };
        let back: Mixing = serde_json::from_str(&serde_json::to_string(&odd).unwrap()).unwrap();
        assert_eq!(back, odd);
    }
}
