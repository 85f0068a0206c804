//! Assignment 02's reference solution.

use metro::engine::{Kinds, Mutation, Proposal};
use metro::rng::{Generator, uniform};

/// Proposes x′ ~ 2x′ on [0, 1], whatever x.
#[derive(Debug, Clone, Copy)]
pub struct Ramp;

impl Mutation<f64> for Ramp {
    fn is_symmetric(&self) -> bool {
        false
    }

    /// The inverse of the CDF x′²: x′ = √ξ.
    fn propose(&self, _x: &f64, rng: &mut Generator) -> Proposal<f64> {
        Proposal {
            state: uniform(rng).sqrt(),
            kind: 0,
        }
    }

    fn ln_density(&self, _x: &f64, y: &f64) -> f64 {
        if (0.0..=1.0).contains(y) {
            (2.0 * y).ln()
        } else {
            f64::NEG_INFINITY
        }
    }

    fn kinds(&self) -> Kinds {
        Kinds::one("ramp")
    }
}
