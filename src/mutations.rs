//! Mutations of a number on an interval, and mixtures of mutations.
//!
//! `mutate1` and `mutate2` of slides 24–25 are [`Step1D::Uniform`] and
//! [`Step1D::Walk`]; slide 44's exponential step is [`Step1D::Exp`].

use crate::engine::{Mutation, Proposal};
use crate::rng::{Rng, uniform};
use rand::Rng as _;

/// One mutation of x in the domain [lo, lo + width].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Step1D {
    /// mutate1: x' = lo + width·ξ, an entirely new x (T = 1/width).
    Uniform { lo: f64, width: f64 },
    /// mutate2: x' = x + width·(ξ − 1/2) (T = 1/width on |x' − x| <= width/2).
    Walk { width: f64 },
    /// x' = x ± r, r = rmax·e^(−ln(rmax/rmin)·ξ): density ∝ 1/r on [rmin, rmax].
    Exp { rmax: f64, ln_ratio: f64 },
    /// An independence sampler with p(x') = 2(x' − lo)/width²; not symmetric,
    /// so it exercises the transition-density path of the engine.
    Ramp { lo: f64, width: f64 },
}

impl Step1D {
    pub fn uniform(lo: f64, hi: f64) -> Step1D {
        Step1D::Uniform { lo, width: hi - lo }
    }
    pub fn walk(width: f64) -> Step1D {
        Step1D::Walk { width }
    }
    /// Exponential step; `rmin == rmax` is a fixed step size.
    pub fn exp(rmin: f64, rmax: f64) -> Step1D {
        Step1D::Exp {
            rmax,
            ln_ratio: (rmax / rmin).ln(),
        }
    }
    pub fn ramp(lo: f64, hi: f64) -> Step1D {
        Step1D::Ramp { lo, width: hi - lo }
    }

    pub fn name(&self) -> &'static str {
        match self {
            Step1D::Uniform { .. } => "uniform",
            Step1D::Walk { .. } => "walk",
            Step1D::Exp { .. } => "exp",
            Step1D::Ramp { .. } => "ramp",
        }
    }

    /// r = rmax·e^(−ln(rmax/rmin)·ξ) for ξ in [0, 1).
    #[inline(always)]
    pub fn exp_radius(rmax: f64, ln_ratio: f64, xi: f64) -> f64 {
        rmax * (-ln_ratio * xi).exp()
    }
}

impl Mutation<f64> for Step1D {
    const SYMMETRIC: bool = false;

    #[inline(always)]
    fn propose(&self, &x: &f64, rng: &mut Rng) -> Proposal<f64> {
        let state = match *self {
            Step1D::Uniform { lo, width } => lo + width * uniform(rng),
            Step1D::Walk { width } => x + width * (uniform(rng) - 0.5),
            Step1D::Exp { rmax, ln_ratio } => {
                // 53 bits for ξ, the lowest bit for the sign.
                let bits = rng.next_u64();
                let xi = (bits >> 11) as f64 * (1.0 / (1u64 << 53) as f64);
                let r = Step1D::exp_radius(rmax, ln_ratio, xi);
                if bits & 1 == 0 { x + r } else { x - r }
            }
            Step1D::Ramp { lo, width } => lo + width * uniform(rng).sqrt(),
        };
        Proposal { state, kind: 0 }
    }

    fn ln_density(&self, &x: &f64, &y: &f64) -> f64 {
        match *self {
            Step1D::Uniform { lo, width } => {
                if y >= lo && y <= lo + width {
                    -width.ln()
                } else {
                    f64::NEG_INFINITY
                }
            }
            Step1D::Walk { width } => {
                if (y - x).abs() <= 0.5 * width {
                    -width.ln()
                } else {
                    f64::NEG_INFINITY
                }
            }
            Step1D::Exp { rmax, ln_ratio } => {
                let r = (y - x).abs();
                let rmin = rmax * (-ln_ratio).exp();
                if ln_ratio == 0.0 {
                    // A fixed step is a point mass; only its symmetry matters.
                    0.0
                } else if r >= rmin && r <= rmax {
                    -(2.0 * r * ln_ratio).ln()
                } else {
                    f64::NEG_INFINITY
                }
            }
            Step1D::Ramp { lo, width } => {
                let s = (y - lo) / width;
                if (0.0..=1.0).contains(&s) {
                    (2.0 * s / width).ln()
                } else {
                    f64::NEG_INFINITY
                }
            }
        }
    }

    fn is_symmetric(&self) -> bool {
        !matches!(self, Step1D::Ramp { .. })
    }

    fn kind_names(&self) -> Vec<String> {
        vec![self.name().to_string()]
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

/// Mutation k chosen with probability p_k each step.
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
        if weighted.len() > crate::engine::MAX_KINDS {
            return Err(format!(
                "at most {} mutations in a mixture, got {}",
                crate::engine::MAX_KINDS,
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
        let mut kind = 0;
        if self.components.len() > 1 {
            let u = uniform(rng);
            while kind + 1 < self.cumulative.len() && u >= self.cumulative[kind] {
                kind += 1;
            }
        }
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
