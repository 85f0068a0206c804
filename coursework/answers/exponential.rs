//! Assignment 04's reference solution.

use metro::engine::{Kinds, Mutation, Proposal};
use metro::rng::{Generator, uniform};

/// x′ = x ± rmax·e^(−ln(rmax/rmin)·ξ) (slide 44).
#[derive(Debug, Clone, Copy)]
pub struct ExpMutation {
    pub rmin: f64,
    pub rmax: f64,
}

impl ExpMutation {
    pub fn new(rmin: f64, rmax: f64) -> ExpMutation {
        ExpMutation { rmin, rmax }
    }
}

impl Mutation<f64> for ExpMutation {
    fn is_symmetric(&self) -> bool {
        true
    }

    fn propose(&self, x: &f64, rng: &mut Generator) -> Proposal<f64> {
        let r = self.rmax * (-(self.rmax / self.rmin).ln() * uniform(rng)).exp();
        let state = if uniform(rng) < 0.5 { x + r } else { x - r };
        Proposal { state, kind: 0 }
    }

    fn ln_density(&self, x: &f64, y: &f64) -> f64 {
        let r = (y - x).abs();
        if r >= self.rmin && r <= self.rmax {
            -(2.0 * r * (self.rmax / self.rmin).ln()).ln()
        } else {
            f64::NEG_INFINITY
        }
    }

    fn kinds(&self) -> Kinds {
        Kinds::one("exponential")
    }
}
