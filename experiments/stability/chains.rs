//! The 1D cases' runner: `runs` chains of one mutation on a target over
//! [0, 1], a histogram of a window compared with reference bin masses, and a
//! watch on what must never happen (NaN, states or weights outside the
//! domain), on crossings of a split point and on the first step.

use serde::{Deserialize, Serialize};

use metro::engine::{Acceptance, Chain, InvalidTarget, Mutation, Recorder, Target, run_parallel};
use metro::error::Result;
use metro::rng::Generator;
use metro::stats::{Histogram, Trace, l1_error};

/// f(x) on [0, 1], zero outside (where f itself is not evaluated).
#[derive(Clone, Copy)]
pub struct Interval01<F>(pub F);

impl<F: Fn(f64) -> f64> Target<f64> for Interval01<F> {
    #[inline(always)]
    fn f(&self, x: &f64) -> f64 {
        if (0.0..=1.0).contains(x) {
            (self.0)(*x)
        } else {
            0.0
        }
    }
}

/// Bin masses of `f` on [0, 1] by the midpoint rule, 8192 points a bin: exact
/// enough for f1 (error ~1e-12) and right for the staircase f1·1e-320 is
/// stored as, where adaptive quadrature would chase every step.
pub fn own_masses(f: impl Fn(f64) -> f64, bins: usize) -> Vec<f64> {
    let n = bins * 8192;
    let mut m = vec![0.0; bins];
    for i in 0..n {
        let x = (i as f64 + 0.5) / n as f64;
        m[((x * bins as f64) as usize).min(bins - 1)] += f(x);
    }
    let total = metro::stats::sum(&m);
    m.iter().map(|v| v / total).collect()
}

/// One case: `runs` chains of `steps` mutations, a histogram of `window`
/// compared with `reference`, a watch on `domain` and on crossings of `split`.
#[derive(Clone, Copy)]
pub struct Case<'a> {
    pub window: (f64, f64),
    pub reference: &'a [f64],
    pub domain: (f64, f64),
    pub split: f64,
    pub steps: u64,
    pub runs: usize,
}

/// Values of a chain's trace kept for a figure.
const TRACE_SHOWN: usize = 400;

/// What the runs of a case measured, per run unless said otherwise.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Outcome {
    pub l1: Vec<f64>,
    /// The pooled histogram's bin masses (all runs).
    pub masses: Vec<f64>,
    pub ess_per_step: Vec<f64>,
    pub acceptance: Vec<Acceptance>,
    /// Fraction of the weight left of `split`.
    pub left: Vec<f64>,
    pub crossings: Vec<u64>,
    /// The first values of the first two chains' thinned traces, and their
    /// strides, for figures; R̂ is computed in `measure` from whole traces.
    pub traces: Vec<(Vec<f64>, u64)>,
    #[serde(with = "metro::nonfinite")]
    pub rhat: f64,
    /// Runs whose first move was accepted, and the weight recorded at x0.
    pub first_accepted: u64,
    pub first_weights: Vec<Option<f64>>,
    /// Totals over runs of what must never happen.
    pub nonfinite: u64,
    pub states_outside: u64,
    pub weight_outside: f64,
}

impl Outcome {
    /// Each run's acceptance rate.
    pub fn acceptance_rates(&self) -> Vec<f64> {
        self.acceptance.iter().map(|a| a.rate()).collect()
    }
    /// The acceptance of all runs together.
    pub fn pooled_acceptance(&self) -> f64 {
        let mut a = Acceptance::default();
        for r in &self.acceptance {
            a.merge(r);
        }
        a.rate()
    }
}

impl Case<'_> {
    /// Run the case; `extra` gets each run's histogram masses (for an L1
    /// against a second reference).
    pub fn run<T, M>(
        &self,
        target: &T,
        mutation: &M,
        start: impl Fn(usize, &mut Generator) -> f64 + Sync,
        seed: u64,
    ) -> Result<(Outcome, Vec<Vec<f64>>)>
    where
        T: Target<f64> + Sync,
        M: Mutation<f64> + Clone + Sync,
    {
        let bins = self.reference.len();
        let runs = run_parallel(self.runs, seed, |k, mut rng| {
            let x0 = start(k, &mut rng);
            let mut rec = (
                Histogram::new(self.window.0, self.window.1, bins),
                (Trace::new(1 << 14), Watch::new(self.domain, self.split)),
            );
            let mut chain = Chain::new(target, mutation.clone(), x0, rng)?;
            chain.run(1, &mut rec)?;
            let first = chain.stats.total_accepted();
            chain.run(self.steps - 1, &mut rec)?;
            let (hist, (trace, watch)) = rec;
            Ok::<_, InvalidTarget>((hist, trace, watch, chain.stats, first))
        });
        let mut pooled = Histogram::new(self.window.0, self.window.1, bins);
        let mut o = Outcome {
            l1: Vec::new(),
            masses: Vec::new(),
            ess_per_step: Vec::new(),
            acceptance: Vec::new(),
            left: Vec::new(),
            crossings: Vec::new(),
            traces: Vec::new(),
            rhat: f64::NAN,
            first_accepted: 0,
            first_weights: Vec::new(),
            nonfinite: 0,
            states_outside: 0,
            weight_outside: 0.0,
        };
        let mut run_masses = Vec::new();
        let mut traces = Vec::new();
        for r in runs {
            let (hist, trace, watch, stats, first) = r?;
            o.l1.push(l1_error(&hist.masses(), self.reference));
            run_masses.push(hist.masses());
            o.ess_per_step.push(trace.ess() / self.steps as f64);
            o.acceptance.push(stats);
            pooled.merge(&hist);
            o.left.push(watch.left / (watch.left + watch.right));
            o.crossings.push(watch.crossings);
            o.first_weights.push(watch.first_weight);
            o.first_accepted += first;
            o.nonfinite += watch.nonfinite;
            o.states_outside += watch.states_outside;
            o.weight_outside += watch.weight_outside;
            if o.traces.len() < 2 {
                o.traces.push((
                    trace.values.iter().copied().take(TRACE_SHOWN).collect(),
                    trace.stride,
                ));
            }
            traces.push(trace.values);
        }
        o.rhat = metro::stats::gelman_rubin(&traces);
        o.masses = pooled.masses();
        Ok((o, run_masses))
    }
}

/// Watches a chain for what must never happen — a NaN or infinite weight or
/// state, a state or weight outside the domain — and counts crossings of
/// `split` and the weight on either side of it.
#[derive(Debug, Clone)]
struct Watch {
    domain: (f64, f64),
    split: f64,
    side: Option<bool>,
    crossings: u64,
    nonfinite: u64,
    states_outside: u64,
    weight_outside: f64,
    left: f64,
    right: f64,
    first_weight: Option<f64>,
}

impl Watch {
    fn new(domain: (f64, f64), split: f64) -> Watch {
        Watch {
            domain,
            split,
            side: None,
            crossings: 0,
            nonfinite: 0,
            states_outside: 0,
            weight_outside: 0.0,
            left: 0.0,
            right: 0.0,
            first_weight: None,
        }
    }
}

impl Recorder<f64> for Watch {
    #[inline(always)]
    fn record(&mut self, x: &f64, w: f64) {
        self.first_weight.get_or_insert(w);
        self.nonfinite += !(x.is_finite() && w.is_finite()) as u64;
        if !(self.domain.0..=self.domain.1).contains(x) {
            self.weight_outside += w;
        } else if *x < self.split {
            self.left += w;
        } else {
            self.right += w;
        }
    }
    #[inline(always)]
    fn end_step(&mut self, x: &f64) {
        self.states_outside += !(self.domain.0..=self.domain.1).contains(x) as u64;
        let side = *x < self.split;
        if self.side.is_some_and(|s| s != side) {
            self.crossings += 1;
        }
        self.side = Some(side);
    }
}
