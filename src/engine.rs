//! The Metropolis engine: one loop for every state space.
//!
//! A [`Target`] gives f(x) >= 0, a [`Mutation`] proposes x' from x with density
//! T(x -> x'), and a [`Recorder`] receives the expected-values pairs of slide 15:
//! x with weight 1 - a and x' with weight a, every step. [`Chain::run`] is slide
//! 13/15's pseudo-code; everything else is bookkeeping around it.

use std::fmt::{self, Debug};

use std::time::Instant;

use crate::curve::{ErrorPoint, Seconds};
use crate::rng::{Generator, uniform};

pub use crate::kinds::{Kinds, MAX_KINDS};

/// The function whose normalised form f/I(f) the chain samples.
///
/// # Example
/// Any `Fn(&S) -> f64` is a target: slide 23's f1 on [0, 1].
/// ```
/// use metro::engine::Target;
/// let f1 = |x: &f64| if (0.0..=1.0).contains(x) { (x - 0.5).powi(2) } else { 0.0 };
/// assert_eq!(f1.f(&0.25), 0.0625);
/// assert_eq!(f1.f(&1.5), 0.0);
/// ```
pub trait Target<S> {
    fn f(&self, x: &S) -> f64;
}

impl<S, F: Fn(&S) -> f64> Target<S> for F {
    #[inline(always)]
    fn f(&self, x: &S) -> f64 {
        self(x)
    }
}

/// A proposed state and the index of the mutation kind that made it.
pub struct Proposal<S> {
    pub state: S,
    pub kind: usize,
}

/// A mutation is a distribution over x' conditioned on the current state x.
///
/// # Example
/// Slide 25's mutate2, a walk of width 0.1: its proposals stay within 0.05
/// of x, and it is symmetric, so the engine never asks for its density.
/// ```
/// use metro::engine::Mutation;
/// use metro::mutations::Walk;
/// use metro::rng::stream;
/// let walk = Walk::new(0.1).unwrap();
/// let mut rng = stream(2003, 0);
/// let p = walk.propose(&0.5, &mut rng);
/// assert!((p.state - 0.5).abs() <= 0.05);
/// assert!(walk.is_symmetric());
/// ```
pub trait Mutation<S> {
    /// Draw x' ~ T(x -> .).
    fn propose(&self, x: &S, rng: &mut Generator) -> Proposal<S>;

    /// ln T(x -> y), with respect to the measure the state space carries
    /// (Lebesgue in [0,1)^n; counting for a point mass, where a fixed-size
    /// step gives +inf on its atoms). Required of every mutation, symmetric
    /// or not: a mixture of a symmetric and an asymmetric component needs the
    /// symmetric one's density too (slide 26), and a forgotten density would
    /// otherwise bias the chain silently.
    fn ln_density(&self, x: &S, y: &S) -> f64;

    /// True when T(x -> x') = T(x' -> x) for every pair of states: the engine
    /// then never asks for a density (slides 20, 57). The one place a
    /// mutation says so, for this instance: a mixture of symmetric components
    /// is symmetric even when its type admits asymmetric ones. Saying true of
    /// an asymmetric mutation biases the chain; saying false of a symmetric
    /// one only costs two densities a step.
    fn is_symmetric(&self) -> bool;

    /// Told after every step whether the proposal was accepted (slide 69's
    /// adaptive mutations tune themselves here).
    #[inline(always)]
    fn observe(&mut self, _kind: usize, _accepted: bool) {}

    /// Names of the kinds, indexed as in [`Proposal::kind`]: which rule
    /// proposed, not its parameters ("walk", not "walk ±0.1").
    fn kinds(&self) -> Kinds;
}

/// Where the weighted samples go: a histogram, a film, photon deposits.
///
/// The chain calls [`Recorder::key`] once per proposal, [`Recorder::record_pair`]
/// once per step and [`Recorder::end_step`] after each decision; a recorder
/// gives only [`Recorder::record`] when it has no faster way to take a pair.
pub trait Recorder<S> {
    /// One weighted sample: state `x` with weight `w`.
    fn record(&mut self, x: &S, w: f64);
    /// What the recorder derives from a state alone (a histogram's bin). The
    /// chain computes it once per proposal and carries the current state's, so
    /// it is never computed twice for one state; 0 for recorders without one.
    #[inline(always)]
    fn key(&self, _x: &S) -> usize {
        0
    }
    /// A step's expected-values pair (slide 15): x with weight 1 − a, x' with
    /// a, given their keys `kx = self.key(x)` and `ky = self.key(y)`.
    #[inline(always)]
    fn record_pair(&mut self, x: &S, _kx: usize, wx: f64, y: &S, _ky: usize, wy: f64) {
        self.record(x, wx);
        self.record(y, wy);
    }
    /// Called once per step with the chain's state after the accept decision.
    #[inline(always)]
    fn end_step(&mut self, _x: &S) {}
}

impl<S> Recorder<S> for () {
    #[inline(always)]
    fn record(&mut self, _x: &S, _w: f64) {}
}

/// Both recorders take every sample; each its own keys.
impl<S, A: Recorder<S>, B: Recorder<S>> Recorder<S> for (A, B) {
    #[inline(always)]
    fn record(&mut self, x: &S, w: f64) {
        self.0.record(x, w);
        self.1.record(x, w);
    }
    #[inline(always)]
    fn record_pair(&mut self, x: &S, _kx: usize, wx: f64, y: &S, _ky: usize, wy: f64) {
        let (a, b) = (&mut self.0, &mut self.1);
        a.record_pair(x, a.key(x), wx, y, a.key(y), wy);
        b.record_pair(x, b.key(x), wx, y, b.key(y), wy);
    }
    #[inline(always)]
    fn end_step(&mut self, x: &S) {
        self.0.end_step(x);
        self.1.end_step(x);
    }
}

impl<S, R: Recorder<S> + ?Sized> Recorder<S> for &mut R {
    #[inline(always)]
    fn record(&mut self, x: &S, w: f64) {
        (**self).record(x, w);
    }
    #[inline(always)]
    fn key(&self, x: &S) -> usize {
        (**self).key(x)
    }
    #[inline(always)]
    fn record_pair(&mut self, x: &S, kx: usize, wx: f64, y: &S, ky: usize, wy: f64) {
        (**self).record_pair(x, kx, wx, y, ky, wy);
    }
    #[inline(always)]
    fn end_step(&mut self, x: &S) {
        (**self).end_step(x);
    }
}

/// Slide 13's recording: the state after each step, weight 1, instead of the
/// expected-values pairs of slide 15.
pub struct Visited<R>(pub R);

impl<S, R: Recorder<S>> Recorder<S> for Visited<R> {
    #[inline(always)]
    fn record(&mut self, _x: &S, _w: f64) {}
    #[inline(always)]
    fn record_pair(&mut self, _x: &S, _kx: usize, _wx: f64, _y: &S, _ky: usize, _wy: f64) {}
    #[inline(always)]
    fn end_step(&mut self, x: &S) {
        self.0.record(x, 1.0);
        self.0.end_step(x);
    }
}

/// A target value that is not a finite number >= 0, with the state it came from.
#[derive(Debug, Clone, PartialEq)]
pub struct InvalidTarget {
    pub state: String,
    pub value: f64,
}

impl fmt::Display for InvalidTarget {
    fn fmt(&self, fm: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            fm,
            "target f = {} at state {}: f must be finite and >= 0",
            self.value, self.state
        )
    }
}

impl std::error::Error for InvalidTarget {}

/// f(x) must be a finite number >= 0: one comparison pair rejects NaN,
/// negatives and +inf alike.
#[inline(always)]
fn valid(fx: f64) -> bool {
    (0.0..f64::INFINITY).contains(&fx)
}

#[cold]
#[inline(never)]
fn invalid<S: Debug>(x: &S, fx: f64) -> InvalidTarget {
    InvalidTarget {
        state: format!("{x:?}"),
        value: fx,
    }
}

fn check<S: Debug>(x: &S, fx: f64) -> Result<f64, InvalidTarget> {
    if valid(fx) {
        Ok(fx)
    } else {
        Err(invalid(x, fx))
    }
}

/// a(x -> x') of slide 20 for symmetric T: min(1, f(x')/f(x)).
///
/// Division by f(x) = 0 cannot hurt: 0/0 is NaN and `min` returns the other
/// operand, so a zero-valued current state accepts anything (and x/0 = inf
/// does the same). Values from 1e-300 to 1e300 only under- or overflow the
/// ratio towards 0 or inf, which `min` maps to the right acceptance.
#[inline(always)]
pub fn acceptance_symmetric(fx: f64, fy: f64) -> f64 {
    (fy / fx).min(1.0)
}

/// a(x -> x') of slide 18 in the log domain, where the transition densities
/// may differ by many orders of magnitude: min(1, f' T(x'->x) / (f T(x->x'))).
#[inline]
pub fn acceptance_general(fx: f64, fy: f64, ln_t_forward: f64, ln_t_reverse: f64) -> f64 {
    if fx == 0.0 {
        return 1.0;
    }
    if fy == 0.0 || ln_t_reverse == f64::NEG_INFINITY {
        return 0.0;
    }
    // Two atoms of equal mass (a fixed-size step forth and back): the ratio
    // of the point masses is 1, which inf - inf = NaN would lose.
    if ln_t_forward == f64::INFINITY && ln_t_reverse == f64::INFINITY {
        let ratio = fy / fx;
        return ratio.min(1.0);
    }
    let ln_a = fy.ln() - fx.ln() + ln_t_reverse - ln_t_forward;
    if ln_a >= 0.0 { 1.0 } else { ln_a.exp() }
}

/// Proposal and acceptance counts per mutation kind.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Acceptance {
    pub proposed: [u64; MAX_KINDS],
    pub accepted: [u64; MAX_KINDS],
}

impl Acceptance {
    pub fn merge(&mut self, other: &Acceptance) {
        for k in 0..MAX_KINDS {
            self.proposed[k] += other.proposed[k];
            self.accepted[k] += other.accepted[k];
        }
    }
    pub fn total_proposed(&self) -> u64 {
        self.proposed.iter().sum()
    }
    pub fn total_accepted(&self) -> u64 {
        self.accepted.iter().sum()
    }
    /// Fraction of all proposals accepted (0 when nothing was proposed).
    pub fn rate(&self) -> f64 {
        ratio(self.total_accepted(), self.total_proposed())
    }
    /// (name, acceptance rate) of every kind that proposed anything.
    pub fn rates_by_kind(&self, names: &[String]) -> Vec<(String, f64)> {
        names
            .iter()
            .enumerate()
            .filter(|&(k, _)| k < MAX_KINDS && self.proposed[k] > 0)
            .map(|(k, n)| (n.clone(), self.rate_of(k)))
            .collect()
    }

    /// Fraction of kind `k`'s proposals accepted (NaN when it proposed none).
    pub fn rate_of(&self, k: usize) -> f64 {
        if self.proposed[k] == 0 {
            f64::NAN
        } else {
            ratio(self.accepted[k], self.proposed[k])
        }
    }
}

fn ratio(a: u64, b: u64) -> f64 {
    if b == 0 { 0.0 } else { a as f64 / b as f64 }
}

/// One Markov chain: its state, its generator and its counters.
///
/// # Example
/// Slide 27's chain on f1: 10% mutate1, 90% mutate2, expected values
/// recorded into a histogram (slide 15), whose density approaches
/// f1 / I(f1) = 12 (x − ½)².
/// ```
/// use metro::engine::Chain;
/// use metro::mutations::uniform_or_walk;
/// use metro::rng::stream;
/// use metro::stats::Histogram;
/// let f1 = |x: &f64| if (0.0..=1.0).contains(x) { (x - 0.5).powi(2) } else { 0.0 };
/// let mix = uniform_or_walk(0.1, 0.0, 1.0, 0.1).unwrap();
/// let mut chain = Chain::new(&f1, mix, 0.5, stream(2003, 0)).unwrap();
/// let mut h = Histogram::new(0.0, 1.0, 10);
/// chain.run(200_000, &mut h).unwrap();
/// let d = h.density();
/// assert!((d[0] - 2.44).abs() < 0.2 && d[4] < 0.1, "{d:?}");
/// assert!(chain.stats.rate() > 0.5);
/// ```
pub struct Chain<'t, S, T: ?Sized, M> {
    target: &'t T,
    pub mutation: M,
    pub x: S,
    pub fx: f64,
    pub rng: Generator,
    pub stats: Acceptance,
    pub steps: u64,
}

impl<'t, S, T, M> Chain<'t, S, T, M>
where
    S: Clone + Debug,
    T: Target<S> + ?Sized,
    M: Mutation<S>,
{
    /// A chain at x0. f(x0) may be 0 (the chain then accepts its first move);
    /// it may not be NaN, negative or infinite.
    pub fn new(target: &'t T, mutation: M, x0: S, rng: Generator) -> Result<Self, InvalidTarget> {
        let fx = check(&x0, target.f(&x0))?;
        Ok(Chain {
            target,
            mutation,
            x: x0,
            fx,
            rng,
            stats: Acceptance::default(),
            steps: 0,
        })
    }

    /// Advance `n` steps, recording expected values into `rec`.
    pub fn run<R: Recorder<S>>(&mut self, n: u64, rec: &mut R) -> Result<(), InvalidTarget> {
        if self.mutation.is_symmetric() {
            self.run_loop::<R, true>(n, rec)
        } else {
            self.run_loop::<R, false>(n, rec)
        }
    }

    #[inline(always)]
    fn run_loop<R: Recorder<S>, const SYM: bool>(
        &mut self,
        n: u64,
        rec: &mut R,
    ) -> Result<(), InvalidTarget> {
        // Locals, not fields: the generator's state and the counters stay in
        // registers instead of round-tripping through memory every step.
        let mut x = self.x.clone();
        let mut fx = self.fx;
        let mut rng = self.rng.clone();
        let mut stats = self.stats;
        let mut kx = rec.key(&x);
        let mut result = Ok(());
        let mut done = 0;
        while done < n {
            // x' = mutate(x)
            let Proposal { state: y, kind } = self.mutation.propose(&x, &mut rng);
            let fy = self.target.f(&y);
            if !valid(fy) {
                result = Err(invalid(&y, fy));
                break;
            }
            // a = accept(x, x')
            let a = if SYM {
                acceptance_symmetric(fx, fy)
            } else {
                let forward = self.mutation.ln_density(&x, &y);
                let reverse = self.mutation.ln_density(&y, &x);
                acceptance_general(fx, fy, forward, reverse)
            };
            // record(x, 1 - a); record(x', a)
            let ky = rec.key(&y);
            rec.record_pair(&x, kx, 1.0 - a, &y, ky, a);
            // if random() < a: x = x'. (The form ξ·f(x) <= f(x') would keep the
            // division off the chain's critical path, but rounds to a few levels
            // for a subnormal f(x), as `stability` found. Hand-written copies of
            // this loop with the product test and a fallback near ties, with
            // branch-free selects, measured no faster than this one in
            // alternation with the C reference (issue 25): the branch on
            // acceptance lets the processor run ahead of the division, and
            // the loop is bound by instruction throughput.)
            let xi = uniform(&mut rng);
            let accepted = xi < a;
            // `Kinds` holds at most MAX_KINDS names, so a kind past them is a
            // mutation numbering outside its own list; the mask keeps the
            // index in bounds without a bounds check.
            debug_assert!(kind < MAX_KINDS, "kind {kind} >= {MAX_KINDS}");
            let k = kind & (MAX_KINDS - 1);
            stats.proposed[k] += 1;
            stats.accepted[k] += accepted as u64;
            self.mutation.observe(kind, accepted);
            fx = if accepted { fy } else { fx };
            kx = if accepted { ky } else { kx };
            x = if accepted { y } else { x };
            rec.end_step(&x);
            done += 1;
        }
        self.x = x;
        self.fx = fx;
        self.rng = rng;
        self.stats = stats;
        self.steps += done;
        result
    }
}

impl<'t, S, T, M> Chain<'t, S, T, M>
where
    S: Clone + Debug,
    T: Target<S> + ?Sized,
    M: Mutation<S>,
{
    /// Run to each checkpoint (a total step count of this chain), timing only
    /// the chain's own steps, and evaluate `error` on the recorder there.
    pub fn run_checkpoints<R, E>(
        &mut self,
        checkpoints: &[u64],
        rec: &mut R,
        mut error: E,
    ) -> Result<Vec<ErrorPoint>, InvalidTarget>
    where
        R: Recorder<S>,
        E: FnMut(&R) -> f64,
    {
        let mut seconds = Seconds(0.0);
        let mut points = Vec::with_capacity(checkpoints.len());
        for &c in checkpoints {
            let n = c.saturating_sub(self.steps);
            let start = Instant::now();
            self.run(n, rec)?;
            seconds += crate::curve::since(start);
            points.push(ErrorPoint {
                steps: self.steps,
                seconds,
                error: error(rec),
            });
        }
        Ok(points)
    }
}

/// Run `n` independent jobs in parallel; job `k` gets the generator of stream
/// `k` of `seed`. Results come back in index order, so anything reduced from
/// them in that order is the same whatever the number of threads.
pub fn run_parallel<T, F>(n: usize, seed: u64, job: F) -> Vec<T>
where
    T: Send,
    F: Fn(usize, Generator) -> T + Sync + Send,
{
    use rayon::prelude::*;
    (0..n)
        .into_par_iter()
        .map(|k| job(k, crate::rng::stream(seed, k as u64)))
        .collect()
}
