//! Mutations of a number on an interval, and mixtures of mutations.
//!
//! Each mutation is a small type, a distribution over x' conditioned on x:
//! `mutate1` of slide 24 is [`Uniform`], `mutate2` of slide 25 is [`Walk`],
//! slide 44's exponential step is [`ExpStep`]. [`Mix2`] composes two with a
//! probability, statically, for the compiled experiments; [`Step1D`] and
//! [`Mixture`] choose them at run time, for mixtures typed by a user.

use crate::engine::{MAX_KINDS, Mutation, Proposal};
use crate::rng::{Rng, uniform};
use rand::Rng as _;

/// mutate1: x' = lo + width·ξ, an entirely new x; T = 1/width.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Uniform {
    pub lo: f64,
    pub width: f64,
}

/// mutate2: x' = x + width·(ξ − 1/2); T = 1/width on |x' − x| <= width/2.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Walk {
    pub width: f64,
}

/// x' = x ± r with r = rmax·e^(−ln(rmax/rmin)·ξ): a density ∝ 1/r on
/// [rmin, rmax], so every scale between them is tried equally often.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExpStep {
    pub rmax: f64,
    /// ln(rmax/rmin); 0 for a fixed step size.
    pub ln_ratio: f64,
}

/// An independence sampler with p(x') = 2(x' − lo)/width²: not symmetric,
/// so it exercises the transition-density path of the engine.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ramp {
    pub lo: f64,
    pub width: f64,
}

impl Uniform {
    pub fn new(lo: f64, hi: f64) -> Uniform {
        Uniform { lo, width: hi - lo }
    }
}

impl ExpStep {
    /// `rmin == rmax` is a fixed step size; callers check 0 < rmin <= rmax.
    pub fn new(rmin: f64, rmax: f64) -> ExpStep {
        ExpStep {
            rmax,
            ln_ratio: (rmax / rmin).ln(),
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
    const SYMMETRIC: bool = true;
    #[inline(always)]
    fn propose(&self, _x: &f64, rng: &mut Rng) -> Proposal<f64> {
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
    fn kind_names(&self) -> Vec<String> {
        vec!["uniform".into()]
    }
}

impl Mutation<f64> for Walk {
    const SYMMETRIC: bool = true;
    #[inline(always)]
    fn propose(&self, &x: &f64, rng: &mut Rng) -> Proposal<f64> {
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
    fn kind_names(&self) -> Vec<String> {
        vec!["walk".into()]
    }
}

impl Mutation<f64> for ExpStep {
    const SYMMETRIC: bool = true;
    #[inline(always)]
    fn propose(&self, &x: &f64, rng: &mut Rng) -> Proposal<f64> {
        // 53 bits for ξ, the lowest bit for the sign.
        let bits = rng.next_u64();
        let xi = (bits >> 11) as f64 * (1.0 / (1u64 << 53) as f64);
        let r = self.radius(xi);
        Proposal {
            state: if bits & 1 == 0 { x + r } else { x - r },
            kind: 0,
        }
    }
    fn ln_density(&self, &x: &f64, &y: &f64) -> f64 {
        let r = (y - x).abs();
        if self.ln_ratio == 0.0 {
            // A fixed step is a point mass; only its symmetry matters.
            0.0
        } else if r >= self.rmin() && r <= self.rmax {
            -(2.0 * r * self.ln_ratio).ln()
        } else {
            f64::NEG_INFINITY
        }
    }
    fn kind_names(&self) -> Vec<String> {
        vec!["exp".into()]
    }
}

impl Mutation<f64> for Ramp {
    const SYMMETRIC: bool = false;
    #[inline(always)]
    fn propose(&self, _x: &f64, rng: &mut Rng) -> Proposal<f64> {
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
    fn kind_names(&self) -> Vec<String> {
        vec!["ramp".into()]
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
    pub a: A,
    pub b: B,
    /// Number of kinds `a` reports; `b`'s kinds follow them.
    kinds_a: usize,
}

impl<A: Mutation<f64>, B: Mutation<f64>> Mix2<A, B> {
    pub fn new(p: f64, a: A, b: B) -> Mix2<A, B> {
        assert!(
            (0.0..=1.0).contains(&p),
            "mixture probability {p} outside [0, 1]"
        );
        let kinds_a = a.kind_names().len();
        let threshold = (p * (1u64 << 53) as f64) as u64;
        Mix2 {
            p,
            threshold,
            a,
            b,
            kinds_a,
        }
    }
    pub fn probability(&self) -> f64 {
        self.p
    }
}

impl<A: Mutation<f64>, B: Mutation<f64>> Mutation<f64> for Mix2<A, B> {
    const SYMMETRIC: bool = A::SYMMETRIC && B::SYMMETRIC;

    #[inline(always)]
    fn propose(&self, x: &f64, rng: &mut Rng) -> Proposal<f64> {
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
        let t =
            self.p * self.a.ln_density(x, y).exp() + (1.0 - self.p) * self.b.ln_density(x, y).exp();
        t.ln()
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

    fn kind_names(&self) -> Vec<String> {
        let mut names = self.a.kind_names();
        names.extend(self.b.kind_names());
        names
    }
}

/// One of the 1D mutations, chosen at run time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Step1D {
    Uniform(Uniform),
    Walk(Walk),
    Exp(ExpStep),
    Ramp(Ramp),
}

impl Step1D {
    pub fn uniform(lo: f64, hi: f64) -> Step1D {
        Step1D::Uniform(Uniform::new(lo, hi))
    }
    pub fn walk(width: f64) -> Step1D {
        Step1D::Walk(Walk { width })
    }
    pub fn exp(rmin: f64, rmax: f64) -> Step1D {
        Step1D::Exp(ExpStep::new(rmin, rmax))
    }
    pub fn ramp(lo: f64, hi: f64) -> Step1D {
        Step1D::Ramp(Ramp { lo, width: hi - lo })
    }
}

impl Mutation<f64> for Step1D {
    const SYMMETRIC: bool = false;

    #[inline(always)]
    fn propose(&self, x: &f64, rng: &mut Rng) -> Proposal<f64> {
        match self {
            Step1D::Uniform(m) => m.propose(x, rng),
            Step1D::Walk(m) => m.propose(x, rng),
            Step1D::Exp(m) => m.propose(x, rng),
            Step1D::Ramp(m) => m.propose(x, rng),
        }
    }
    fn ln_density(&self, x: &f64, y: &f64) -> f64 {
        match self {
            Step1D::Uniform(m) => m.ln_density(x, y),
            Step1D::Walk(m) => m.ln_density(x, y),
            Step1D::Exp(m) => m.ln_density(x, y),
            Step1D::Ramp(m) => m.ln_density(x, y),
        }
    }
    fn is_symmetric(&self) -> bool {
        !matches!(self, Step1D::Ramp(_))
    }
    fn kind_names(&self) -> Vec<String> {
        match self {
            Step1D::Uniform(m) => m.kind_names(),
            Step1D::Walk(m) => m.kind_names(),
            Step1D::Exp(m) => m.kind_names(),
            Step1D::Ramp(m) => m.kind_names(),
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
    pub width: f64,
}

impl Mutation<f64> for WrapWalk {
    const SYMMETRIC: bool = true;

    #[inline(always)]
    fn propose(&self, &x: &f64, rng: &mut Rng) -> Proposal<f64> {
        Proposal {
            state: wrap01(x + self.width * (uniform(rng) - 0.5)),
            kind: 0,
        }
    }

    fn kind_names(&self) -> Vec<String> {
        vec!["wrap-walk".into()]
    }
}

/// Mutation k chosen with probability p_k each step, from a list made at
/// run time (e.g. typed on the command line).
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
    names: Vec<String>,
}

impl<M: Mutation<f64>> Mixture<M> {
    /// Components with non-negative weights, normalised to probabilities.
    pub fn new(weighted: Vec<(f64, M)>) -> Result<Self, String> {
        if weighted.is_empty() {
            return Err("a mixture needs at least one mutation".into());
        }
        if weighted.len() > MAX_KINDS {
            return Err(format!(
                "at most {MAX_KINDS} mutations in a mixture, got {}",
                weighted.len()
            ));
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
        let names = weighted
            .iter()
            .map(|(_, m)| m.kind_names().join("+"))
            .collect();
        Ok(Mixture {
            components: weighted.into_iter().map(|(_, m)| m).collect(),
            cumulative,
            probabilities,
            names,
        })
    }

    pub fn probabilities(&self) -> &[f64] {
        &self.probabilities
    }
    pub fn components(&self) -> &[M] {
        &self.components
    }
}

impl<M: Mutation<f64>> Mutation<f64> for Mixture<M> {
    const SYMMETRIC: bool = M::SYMMETRIC;

    #[inline(always)]
    fn propose(&self, x: &f64, rng: &mut Rng) -> Proposal<f64> {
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
        let state = self.components[kind].propose(x, rng).state;
        Proposal { state, kind }
    }

    fn ln_density(&self, x: &f64, y: &f64) -> f64 {
        let t: f64 = self
            .components
            .iter()
            .zip(&self.probabilities)
            .map(|(m, p)| p * m.ln_density(x, y).exp())
            .sum();
        t.ln()
    }

    fn is_symmetric(&self) -> bool {
        self.components.iter().all(|m| m.is_symmetric())
    }

    fn kind_names(&self) -> Vec<String> {
        self.names.clone()
    }
}
