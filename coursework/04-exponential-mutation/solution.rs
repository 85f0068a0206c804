//! Assignment 04 — the exponential mutation (slides 43–45). Fill in
//! `propose` and `ln_density`, then grade:
//!
//! ```text
//! cargo run --release -- grade 04
//! ```
//!
//! The task, the slides and the hints are in README.md beside this file.

use metro::engine::{Kinds, Mutation, Proposal};
use metro::rng::{Generator, uniform};

/// x′ = x ± r with a random sign and r = rmax·e^(−ln(rmax/rmin)·ξ) (slide
/// 44): every scale from rmin to rmax is tried equally often (ln r is uniform,
/// the density of r is ∝ 1/r), so big steps are tried and rejected when too
/// big, and small ones keep the chain moving where big ones fail.
#[derive(Debug, Clone, Copy)]
pub struct ExpMutation {
    pub rmin: f64,
    pub rmax: f64,
}

impl ExpMutation {
    /// Requires 0 < rmin < rmax.
    pub fn new(rmin: f64, rmax: f64) -> ExpMutation {
        ExpMutation { rmin, rmax }
    }
}

impl Mutation<f64> for ExpMutation {
    /// T(x → x′) depends only on |x′ − x|: symmetric.
    fn is_symmetric(&self) -> bool {
        true
    }

    /// x ± r: one uniform number for r, another for the sign. Near the edge
    /// of [0, 1] leave x′ outside (the engine rejects it) or wrap it around
    /// (x′ mod 1); never clamp it onto the edge (README.md).
    fn propose(&self, x: &f64, rng: &mut Generator) -> Proposal<f64> {
        let _ = (x, uniform(rng));
        todo!("fill in `ExpMutation::propose`")
    }

    /// ln T(x → y): r = |y − x| has density 1/(r·ln(rmax/rmin)) on
    /// [rmin, rmax], and the sign halves it; −∞ outside.
    fn ln_density(&self, x: &f64, y: &f64) -> f64 {
        let _ = (x, y);
        todo!("fill in `ExpMutation::ln_density`")
    }

    fn kinds(&self) -> Kinds {
        Kinds::one("exponential")
    }
}
