//! Assignment 02 — an asymmetric mutation and its transition density
//! (slides 16–21, 26). Fill in `propose` and `ln_density`, then grade:
//!
//! ```text
//! cargo run --release -- grade 02
//! ```
//!
//! The task, the slides and the hints are in README.md beside this file.

use metro::engine::{Kinds, Mutation, Proposal};
use metro::rng::{Generator, uniform};

/// An independence sampler on [0, 1] (slide 21): whatever the current x, it
/// proposes x′ with density p(x′) = 2x′, a ramp. So T(x → x′) = p(x′) and
/// T(x′ → x) = p(x) differ, and the acceptance needs their ratio (slide 18).
#[derive(Debug, Clone, Copy)]
pub struct Ramp;

impl Mutation<f64> for Ramp {
    /// A ramp is not symmetric: the engine must use `ln_density`.
    fn is_symmetric(&self) -> bool {
        false
    }

    /// Draw x′ with density 2x′ on [0, 1] from one uniform number. `kind`
    /// is the index in `kinds()` of the kind that proposed: 0 here.
    fn propose(&self, x: &f64, rng: &mut Generator) -> Proposal<f64> {
        let _ = (x, uniform(rng));
        todo!("fill in `Ramp::propose`")
    }

    /// ln T(x → y): the log of the density of proposing y from x; −∞ where
    /// y cannot be proposed (every y outside [0, 1]), never NaN.
    fn ln_density(&self, x: &f64, y: &f64) -> f64 {
        let _ = (x, y);
        todo!("fill in `Ramp::ln_density`")
    }

    fn kinds(&self) -> Kinds {
        Kinds::one("ramp")
    }
}
