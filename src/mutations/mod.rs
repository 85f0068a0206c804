//! Mutations of a number on an interval, and mixtures of mutations.
//!
//! Each mutation is a small type, a distribution over x' conditioned on x:
//! `mutate1` of slide 24 is [`Uniform`], `mutate2` of slide 25 is [`Walk`],
//! slide 44's exponential step is [`ExpStep`]. [`Mix2`] composes two with a
//! probability, statically, for the compiled experiments; [`Step1D`] and
//! [`Mixture`] choose them at run time, for mixtures typed by a user. The
//! constructors refuse parameters a mutation has no meaning for (NaN, a
//! negative width, rmin > rmax) with an [`InvalidMutation`].

use crate::engine::{Kinds, MAX_KINDS, Mutation, Proposal};
use crate::rng::{Generator, uniform};
use rand::Rng as _;

mod invalid;
#[cfg(test)]
mod tests;

pub use invalid::InvalidMutation;
use invalid::{checked_width, interval};

/// mutate1: x' = lo + width·ξ, an entirely new x; T = 1/width.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Uniform {
    lo: f64,
    width: f64,
}

/// mutate2: x' = x + width·(ξ − 1/2); T = 1/width on |x' − x| <= width/2.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Walk {
    width: f64,
}

/// x' = x ± r with r = rmax·e^(−ln(rmax/rmin)·ξ): a density ∝ 1/r on
/// [rmin, rmax], so every scale between them is tried equally often.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExpStep {
    rmax: f64,
    /// ln(rmax/rmin); 0 for a fixed step size.
    ln_ratio: f64,
}

/// A Gaussian walk: x' = x + σ·z, z standard normal (rand_distr's); its
/// density depends only on |x' − x|, so it is symmetric.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gauss {
    sigma: f64,
}

/// An independence sampler with p(x') = 2(x' − lo)/width²: not symmetric,
/// so it exercises the transition-density path of the engine.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ramp {
    lo: f64,
    width: f64,
}

impl Uniform {
    /// Uniform on [lo, hi]; requires lo < hi, both finite.
    pub fn new(lo: f64, hi: f64) -> Result<Uniform, InvalidMutation> {
        let width = interval("uniform", lo, hi)?;
        Ok(Uniform { lo, width })
    }
    pub fn lo(&self) -> f64 {
        self.lo
    }
    pub fn width(&self) -> f64 {
        self.width
    }
}

impl Walk {
    /// Requires a finite width >= 0.
    pub fn new(width: f64) -> Result<Walk, InvalidMutation> {
        Ok(Walk {
            width: checked_width("walk", width)?,
        })
    }
    pub fn width(&self) -> f64 {
        self.width
    }
}

impl Gauss {
    /// Requires a finite σ > 0.
    pub fn new(sigma: f64) -> Result<Gauss, InvalidMutation> {
        InvalidMutation::check(
            sigma.is_finite() && sigma > 0.0,
            "gauss sigma",
            || "finite and > 0".into(),
            sigma,
        )?;
        Ok(Gauss { sigma })
    }
    pub fn sigma(&self) -> f64 {
        self.sigma
    }
}

impl Ramp {
    /// The ramp rising on [lo, hi]; requires lo < hi, both finite.
    pub fn new(lo: f64, hi: f64) -> Result<Ramp, InvalidMutation> {
        let width = interval("ramp", lo, hi)?;
        Ok(Ramp { lo, width })
    }
    pub fn lo(&self) -> f64 {
        self.lo
    }
    pub fn width(&self) -> f64 {
        self.width
    }
}

impl ExpStep {
    /// Requires `0 < rmin <= rmax < ∞`; `rmin == rmax` is a fixed step
    /// size. Where `rmax / rmin` overflows (a subnormal `rmin`) the log
    /// ratio is `ln rmax − ln rmin`, still finite.
    pub fn new(rmin: f64, rmax: f64) -> Result<ExpStep, InvalidMutation> {
        ExpStep::of("r", rmin, rmax)
    }

    /// [`ExpStep::new`] of a step whose symbol is `symbol`: an error names
    /// the bounds `{symbol}min` and `{symbol}max` (`tmin` for a time step).
    pub fn of(symbol: &str, rmin: f64, rmax: f64) -> Result<ExpStep, InvalidMutation> {
        let (min, max) = (format!("{symbol}min"), format!("{symbol}max"));
        InvalidMutation::check(
            rmin > 0.0 && rmin.is_finite(),
            &min,
            || "> 0 and finite".into(),
            rmin,
        )?;
        InvalidMutation::check(
            rmax.is_finite() && rmax >= rmin,
            &max,
            || format!("finite and >= {min} = {rmin}"),
            rmax,
        )?;
        let ratio = rmax / rmin;
        Ok(ExpStep {
            rmax,
            ln_ratio: if ratio.is_finite() {
                ratio.ln()
            } else {
                rmax.ln() - rmin.ln()
            },
        })
    }

    pub fn rmax(&self) -> f64 {
        self.rmax
    }

    /// ln(rmax/rmin); 0 for a fixed step size.
    pub fn ln_ratio(&self) -> f64 {
        self.ln_ratio
    }

    /// E[r] = (rmax − rmin) / ln(rmax/rmin) (`rmax` for a fixed size).
    pub fn mean(&self) -> f64 {
        if self.ln_ratio == 0.0 {
            self.rmax
        } else {
            (self.rmax - self.rmin()) / self.ln_ratio
        }
    }

    /// r = rmax·e^(−ln(rmax/rmin)·ξ) for ξ in [0, 1).
    #[inline(always)]
    pub fn radius(&self, xi: f64) -> f64 {
        self.rmax * (-self.ln_ratio * xi).exp()
    }

    pub fn rmin(&self) -> f64 {
        self.rmax * (-self.ln_ratio).exp()
    }
}

impl Mutation<f64> for Uniform {
    fn is_symmetric(&self) -> bool {
        true
    }
    #[inline(always)]
    fn propose(&self, _x: &f64, rng: &mut Generator) -> Proposal<f64> {
        Proposal {
            state: self.lo + self.width * uniform(rng),
            kind: 0,
        }
    }
    fn ln_density(&self, _x: &f64, &y: &f64) -> f64 {
        if y >= self.lo && y <= self.lo + self.width {
            -self.width.ln()
        } else {
            f64::NEG_INFINITY
        }
    }
    fn kinds(&self) -> Kinds {
        Kinds::one("uniform")
    }
}

impl Mutation<f64> for Walk {
    fn is_symmetric(&self) -> bool {
        true
    }
    #[inline(always)]
    fn propose(&self, &x: &f64, rng: &mut Generator) -> Proposal<f64> {
        Proposal {
            state: x + self.width * (uniform(rng) - 0.5),
            kind: 0,
        }
    }
    fn ln_density(&self, &x: &f64, &y: &f64) -> f64 {
        if (y - x).abs() <= 0.5 * self.width {
            -self.width.ln()
        } else {
            f64::NEG_INFINITY
        }
    }
    fn kinds(&self) -> Kinds {
        Kinds::one("walk")
    }
}

impl Mutation<f64> for ExpStep {
    fn is_symmetric(&self) -> bool {
        true
    }
    #[inline(always)]
    fn propose(&self, &x: &f64, rng: &mut Generator) -> Proposal<f64> {
        let (xi, minus) = crate::rng::uniform_and_sign(rng);
        let r = self.radius(xi);
        Proposal {
            state: if minus { x - r } else { x + r },
            kind: 0,
        }
    }
    fn ln_density(&self, &x: &f64, &y: &f64) -> f64 {
        let r = (y - x).abs();
        if self.ln_ratio == 0.0 {
            // A fixed step puts mass ½ on each of x ± rmax: atoms, +inf
            // against Lebesgue measure, and nothing anywhere else.
            if on_atom(r, self.rmax, x.abs().max(y.abs())) {
                f64::INFINITY
            } else {
                f64::NEG_INFINITY
            }
        } else if r >= self.rmin() && r <= self.rmax {
            -(2.0 * r * self.ln_ratio).ln()
        } else {
            f64::NEG_INFINITY
        }
    }
    fn kinds(&self) -> Kinds {
        Kinds::one("exp")
    }
}

impl Mutation<f64> for Gauss {
    fn is_symmetric(&self) -> bool {
        true
    }
    #[inline(always)]
    fn propose(&self, &x: &f64, rng: &mut Generator) -> Proposal<f64> {
        use rand_distr::Distribution;
        Proposal {
            state: x + self.sigma * Distribution::<f64>::sample(&rand_distr::StandardNormal, rng),
            kind: 0,
        }
    }
    fn ln_density(&self, &x: &f64, &y: &f64) -> f64 {
        let z = (y - x) / self.sigma;
        -0.5 * z * z - (self.sigma * (2.0 * std::f64::consts::PI).sqrt()).ln()
    }
    fn kinds(&self) -> Kinds {
        Kinds::one("gauss")
    }
}

impl Mutation<f64> for Ramp {
    fn is_symmetric(&self) -> bool {
        false
    }
    #[inline(always)]
    fn propose(&self, _x: &f64, rng: &mut Generator) -> Proposal<f64> {
        Proposal {
            state: self.lo + self.width * uniform(rng).sqrt(),
            kind: 0,
        }
    }
    fn ln_density(&self, _x: &f64, &y: &f64) -> f64 {
        let s = (y - self.lo) / self.width;
        if (0.0..=1.0).contains(&s) {
            (2.0 * s / self.width).ln()
        } else {
            f64::NEG_INFINITY
        }
    }
    fn kinds(&self) -> Kinds {
        Kinds::one("ramp")
    }
}

/// `a` with probability p, else `b`, composed at compile time.
///
/// Where either side is asymmetric, T(x -> x') = p·T_a + (1 − p)·T_b.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mix2<A, B> {
    p: f64,
    /// a is chosen iff the top 53 bits of a draw are below p·2^53: the same
    /// event as ξ < p, without the conversion to a float.
    threshold: u64,
    a: A,
    b: B,
    /// Number of kinds `a` reports; `b`'s kinds follow them.
    kinds_a: usize,
}

impl<A: Mutation<f64>, B: Mutation<f64>> Mix2<A, B> {
    /// Requires p in [0, 1], and a and b to have at most [`MAX_KINDS`]
    /// kinds between them.
    pub fn new(p: f64, a: A, b: B) -> Result<Mix2<A, B>, InvalidMutation> {
        InvalidMutation::check(
            (0.0..=1.0).contains(&p),
            "mixture probability",
            || "in [0, 1]".into(),
            p,
        )?;
        // Checked once here, so `kinds` can compose them again unchecked;
        // the names stay out of the struct the chain's loop carries.
        if let Err(e) = a.kinds().then(b.kinds()) {
            return Err(InvalidMutation::new(
                "mixture kinds",
                format!("at most {MAX_KINDS}"),
                e.0 as f64,
            ));
        }
        let threshold = (p * (1u64 << 53) as f64) as u64;
        Ok(Mix2 {
            p,
            threshold,
            kinds_a: a.kinds().len(),
            a,
            b,
        })
    }
    pub fn probability(&self) -> f64 {
        self.p
    }
    pub fn a(&self) -> &A {
        &self.a
    }
    pub fn b(&self) -> &B {
        &self.b
    }
}

impl<A: Mutation<f64>, B: Mutation<f64>> Mutation<f64> for Mix2<A, B> {
    #[inline(always)]
    fn propose(&self, x: &f64, rng: &mut Generator) -> Proposal<f64> {
        if (rng.next_u64() >> 11) < self.threshold {
            self.a.propose(x, rng)
        } else {
            let p = self.b.propose(x, rng);
            Proposal {
                state: p.state,
                kind: self.kinds_a + p.kind,
            }
        }
    }

    fn ln_density(&self, x: &f64, y: &f64) -> f64 {
        ln_mixture([
            (self.p, self.a.ln_density(x, y)),
            (1.0 - self.p, self.b.ln_density(x, y)),
        ])
    }

    fn is_symmetric(&self) -> bool {
        self.a.is_symmetric() && self.b.is_symmetric()
    }

    #[inline(always)]
    fn observe(&mut self, kind: usize, accepted: bool) {
        if kind < self.kinds_a {
            self.a.observe(kind, accepted);
        } else {
            self.b.observe(kind - self.kinds_a, accepted);
        }
    }

    fn kinds(&self) -> Kinds {
        (self.a.kinds().then(self.b.kinds())).expect("Mix2::new checked the kinds fit")
    }
}

/// An entirely new x uniform on [lo, hi] with probability `p_uniform`, else
/// a random walk of `width` (slides 24–25's two mutations and their mixes),
/// composed statically so the chain runs at the engine's full speed.
pub fn uniform_or_walk(
    p_uniform: f64,
    lo: f64,
    hi: f64,
    width: f64,
) -> Result<Mix2<Uniform, Walk>, InvalidMutation> {
    Mix2::new(p_uniform, Uniform::new(lo, hi)?, Walk::new(width)?)
}

/// One of the 1D mutations, chosen at run time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Step1D {
    Uniform(Uniform),
    Walk(Walk),
    Exp(ExpStep),
    Ramp(Ramp),
    Gauss(Gauss),
}

/// Each validates as the type's own `new` does.
impl Step1D {
    pub fn uniform(lo: f64, hi: f64) -> Result<Step1D, InvalidMutation> {
        Uniform::new(lo, hi).map(Step1D::Uniform)
    }
    pub fn walk(width: f64) -> Result<Step1D, InvalidMutation> {
        Walk::new(width).map(Step1D::Walk)
    }
    pub fn exp(rmin: f64, rmax: f64) -> Result<Step1D, InvalidMutation> {
        ExpStep::new(rmin, rmax).map(Step1D::Exp)
    }
    pub fn ramp(lo: f64, hi: f64) -> Result<Step1D, InvalidMutation> {
        Ramp::new(lo, hi).map(Step1D::Ramp)
    }
    pub fn gauss(sigma: f64) -> Result<Step1D, InvalidMutation> {
        Gauss::new(sigma).map(Step1D::Gauss)
    }
}

impl Mutation<f64> for Step1D {
    #[inline(always)]
    fn propose(&self, x: &f64, rng: &mut Generator) -> Proposal<f64> {
        match self {
            Step1D::Uniform(m) => m.propose(x, rng),
            Step1D::Walk(m) => m.propose(x, rng),
            Step1D::Exp(m) => m.propose(x, rng),
            Step1D::Ramp(m) => m.propose(x, rng),
            Step1D::Gauss(m) => m.propose(x, rng),
        }
    }
    fn ln_density(&self, x: &f64, y: &f64) -> f64 {
        match self {
            Step1D::Uniform(m) => m.ln_density(x, y),
            Step1D::Walk(m) => m.ln_density(x, y),
            Step1D::Exp(m) => m.ln_density(x, y),
            Step1D::Ramp(m) => m.ln_density(x, y),
            Step1D::Gauss(m) => m.ln_density(x, y),
        }
    }
    fn is_symmetric(&self) -> bool {
        !matches!(self, Step1D::Ramp(_))
    }
    fn kinds(&self) -> Kinds {
        match self {
            Step1D::Uniform(m) => m.kinds(),
            Step1D::Walk(m) => m.kinds(),
            Step1D::Exp(m) => m.kinds(),
            Step1D::Ramp(m) => m.kinds(),
            Step1D::Gauss(m) => m.kinds(),
        }
    }
}

/// x wrapped onto [0, 1), the circle of image coordinates and primary
/// samples. `x − floor(x)` alone is not enough: for x = −1e-17 it rounds to
/// exactly 1.0, a coordinate outside the space; that 1.0 is the point 0 of
/// the circle. NaN and ±inf give NaN, for the target check to name.
#[inline(always)]
pub fn wrap01(x: f64) -> f64 {
    let y = x - x.floor();
    if y >= 1.0 { 0.0 } else { y }
}

/// A walk on the circle [0, 1): x' = wrap01(x + width·(ξ − 1/2)), the 1D
/// model of an image-plane perturbation that wraps at the film's edge.
/// Symmetric: the circle has no boundary to reject at.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WrapWalk {
    width: f64,
}

impl WrapWalk {
    /// Requires a finite width >= 0; widths beyond 1 wrap more than once.
    pub fn new(width: f64) -> Result<WrapWalk, InvalidMutation> {
        Ok(WrapWalk {
            width: checked_width("wrap-walk", width)?,
        })
    }
    pub fn width(&self) -> f64 {
        self.width
    }
}

impl Mutation<f64> for WrapWalk {
    fn is_symmetric(&self) -> bool {
        true
    }

    #[inline(always)]
    fn propose(&self, &x: &f64, rng: &mut Generator) -> Proposal<f64> {
        Proposal {
            state: wrap01(x + self.width * (uniform(rng) - 0.5)),
            kind: 0,
        }
    }

    /// `(number of wrapped preimages of y) / width`: the displacements
    /// `y − x + k` (k an integer) inside `(−width/2, width/2)`.
    fn ln_density(&self, &x: &f64, &y: &f64) -> f64 {
        let d = y - x;
        if self.width == 0.0 {
            return if wrap01(d) == 0.0 {
                f64::INFINITY
            } else {
                f64::NEG_INFINITY
            };
        }
        let half = 0.5 * self.width;
        let preimages = (half - d).ceil() - (-half - d).floor() - 1.0;
        (preimages.max(0.0) / self.width).ln()
    }

    fn kinds(&self) -> Kinds {
        Kinds::one("wrap-walk")
    }
}

/// ln Σ_k p_k T_k from the terms `(p_k, ln T_k)`, without leaving the log
/// domain: a path of many coordinates has densities far beyond e^709, and a
/// term of probability 0 contributes nothing even where its T_k is an atom.
pub fn ln_mixture(terms: impl IntoIterator<Item = (f64, f64)>) -> f64 {
    // One pass, rescaling the running sum whenever a larger term arrives.
    let (mut max, mut sum) = (f64::NEG_INFINITY, 0.0);
    for (p, ln_t) in terms {
        // p NaN counts as no term, like p = 0.
        if p.is_nan() || p <= 0.0 || ln_t == f64::NEG_INFINITY {
            continue;
        }
        let l = p.ln() + ln_t;
        if !l.is_finite() {
            // An atom (+inf) outweighs any density; NaN is passed on.
            return l;
        }
        if l > max {
            sum = sum * (max - l).exp() + 1.0;
            max = l;
        } else {
            sum += (l - max).exp();
        }
    }
    if sum == 0.0 {
        f64::NEG_INFINITY
    } else {
        max + sum.ln()
    }
}

/// Whether a step of length `r` is the fixed length `size`, to the rounding
/// of `x ± size` at coordinates of magnitude `scale`.
#[inline]
pub fn on_atom(r: f64, size: f64, scale: f64) -> bool {
    (r - size).abs() <= 4.0 * f64::EPSILON * scale.max(size)
}

/// The two displacements on the circle [0, 1) that take x to y: `d` forward
/// and `1 − d` backward, `d = wrap01(y − x)`; a step shorter than 1 took
/// one of them.
#[inline]
pub fn circle_displacements(x: f64, y: f64) -> [f64; 2] {
    let d = wrap01(y - x);
    [d, 1.0 - d]
}

/// Mutation k chosen with probability p_k each step, from a list made at
/// run time (e.g. typed on the command line). For components of different
/// types, box them: `Mixture::new(vec![(0.9, boxed(walk)), (0.1, boxed(mine))])`.
///
/// Where any component is asymmetric the mixture's transition density is
/// T(x -> x') = Σ_k p_k T_k(x -> x'), so every component's density enters the
/// acceptance, whichever component made the proposal.
#[derive(Debug, Clone)]
pub struct Mixture<M> {
    components: Vec<M>,
    /// Cumulative probabilities; the last is 1.
    cumulative: Vec<f64>,
    probabilities: Vec<f64>,
    /// The index, among the mixture's kinds, of component k's first kind.
    first_kind: Vec<usize>,
    /// For each of the mixture's kinds, its component and that component's
    /// own kind: `observe` runs every step, so it looks up, never searches.
    owner: [(usize, usize); MAX_KINDS],
    kinds: Kinds,
}

impl<M> Mixture<M> {
    /// Components with non-negative weights, normalised to probabilities.
    pub fn new<S>(weighted: Vec<(f64, M)>) -> Result<Self, String>
    where
        M: Mutation<S>,
    {
        if weighted.is_empty() {
            return Err("a mixture needs at least one mutation".into());
        }
        // The mixture's kinds are its components' kinds, in order: a component
        // of two kinds keeps both, numbered after the components before it.
        let mut kinds = Kinds::new(&[]);
        let mut first_kind = Vec::with_capacity(weighted.len());
        let mut owner = [(0, 0); MAX_KINDS];
        for (c, (_, m)) in weighted.iter().enumerate() {
            let first = kinds.len();
            kinds = kinds.then(m.kinds()).map_err(|e| {
                format!(
                    "at most {MAX_KINDS} mutation kinds in a mixture, got {}",
                    e.0
                )
            })?;
            first_kind.push(first);
            // `then` kept first + own below MAX_KINDS.
            for own in 0..m.kinds().len() {
                owner[first + own] = (c, own);
            }
        }
        if weighted.iter().any(|(w, _)| !(w.is_finite() && *w >= 0.0)) {
            return Err("mutation weights must be finite and >= 0".into());
        }
        let total: f64 = weighted.iter().map(|(w, _)| w).sum();
        if total <= 0.0 {
            return Err("the mutation weights sum to zero".into());
        }
        let probabilities: Vec<f64> = weighted.iter().map(|(w, _)| w / total).collect();
        let mut acc = 0.0;
        let mut cumulative: Vec<f64> = probabilities
            .iter()
            .map(|p| {
                acc += p;
                acc
            })
            .collect();
        *cumulative.last_mut().unwrap() = 1.0;
        Ok(Mixture {
            components: weighted.into_iter().map(|(_, m)| m).collect(),
            cumulative,
            probabilities,
            first_kind,
            owner,
            kinds,
        })
    }

    pub fn probabilities(&self) -> &[f64] {
        &self.probabilities
    }
    pub fn components(&self) -> &[M] {
        &self.components
    }
}

impl<S, M: Mutation<S>> Mutation<S> for Mixture<M> {
    #[inline(always)]
    fn propose(&self, x: &S, rng: &mut Generator) -> Proposal<S> {
        let kind = match self.cumulative.len() {
            1 => 0,
            // The slides' two-mutation mixes: one comparison, no loop.
            2 => (uniform(rng) >= self.cumulative[0]) as usize,
            n => {
                let u = uniform(rng);
                self.cumulative[..n - 1]
                    .iter()
                    .take_while(|&&c| u >= c)
                    .count()
            }
        };
        let p = self.components[kind].propose(x, rng);
        Proposal {
            state: p.state,
            kind: self.first_kind[kind] + p.kind,
        }
    }

    fn ln_density(&self, x: &S, y: &S) -> f64 {
        ln_mixture(
            self.probabilities
                .iter()
                .zip(&self.components)
                .map(|(&p, m)| (p, m.ln_density(x, y))),
        )
    }

    fn is_symmetric(&self) -> bool {
        self.components.iter().all(|m| m.is_symmetric())
    }

    #[inline(always)]
    fn observe(&mut self, kind: usize, accepted: bool) {
        if let Some(&(c, own)) = self.owner.get(kind)
            && let Some(m) = self.components.get_mut(c)
        {
            m.observe(own, accepted);
        }
    }

    fn kinds(&self) -> Kinds {
        self.kinds
    }
}

/// A mutation with its type erased, so that one [`Mixture`] can hold
/// mutations of different types ([`boxed`]).
pub trait AnyMutation<S>: Send + Sync {
    fn propose_any(&self, x: &S, rng: &mut Generator) -> Proposal<S>;
    fn ln_density_any(&self, x: &S, y: &S) -> f64;
    fn is_symmetric_any(&self) -> bool;
    fn observe_any(&mut self, kind: usize, accepted: bool);
    fn kinds_any(&self) -> Kinds;
    fn clone_box(&self) -> Box<dyn AnyMutation<S>>;
}

impl<S, M: Mutation<S> + Clone + Send + Sync + 'static> AnyMutation<S> for M {
    fn propose_any(&self, x: &S, rng: &mut Generator) -> Proposal<S> {
        self.propose(x, rng)
    }
    fn ln_density_any(&self, x: &S, y: &S) -> f64 {
        self.ln_density(x, y)
    }
    fn is_symmetric_any(&self) -> bool {
        self.is_symmetric()
    }
    fn observe_any(&mut self, kind: usize, accepted: bool) {
        self.observe(kind, accepted);
    }
    fn kinds_any(&self) -> Kinds {
        self.kinds()
    }
    fn clone_box(&self) -> Box<dyn AnyMutation<S>> {
        Box::new(self.clone())
    }
}

/// `m` with its type erased, for a mixture of different types.
pub fn boxed<S, M: Mutation<S> + Clone + Send + Sync + 'static>(m: M) -> Box<dyn AnyMutation<S>> {
    Box::new(m)
}

impl<S: 'static> Clone for Box<dyn AnyMutation<S>> {
    fn clone(&self) -> Self {
        (**self).clone_box()
    }
}

impl<S: 'static> std::fmt::Debug for Box<dyn AnyMutation<S>> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "AnyMutation({})", (**self).kinds_any())
    }
}

// `(**self)` throughout: the box is itself a `Mutation`, hence an
// `AnyMutation` by the blanket impl, and `self.propose_any` would call the
// box's own impl, which calls this one: an endless loop.

/// Whether the boxed mutation is symmetric is known only at run time, so
/// the type says "maybe not" and `is_symmetric` answers for the instance.
impl<S: 'static> Mutation<S> for Box<dyn AnyMutation<S>> {
    fn propose(&self, x: &S, rng: &mut Generator) -> Proposal<S> {
        (**self).propose_any(x, rng)
    }
    fn ln_density(&self, x: &S, y: &S) -> f64 {
        (**self).ln_density_any(x, y)
    }
    fn is_symmetric(&self) -> bool {
        (**self).is_symmetric_any()
    }
    fn observe(&mut self, kind: usize, accepted: bool) {
        (**self).observe_any(kind, accepted);
    }
    fn kinds(&self) -> Kinds {
        (**self).kinds_any()
    }
}
