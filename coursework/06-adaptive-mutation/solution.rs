//! Assignment 06 — the adaptive mutation size of Hachisuka & Jensen 2011
//! (slides 66–71). Fill in `adapt`, then grade:
//!
//! ```text
//! cargo run --release -- grade 06
//! ```
//!
//! The task, the slides and the hints are in README.md beside this file.

/// Slide 69: adapt the mutation size to the acceptance. After the i-th
/// mutation (i = 1, 2, …), of which `accepted` were accepted so far, the
/// cumulative acceptance rate is A = accepted / i; return the new size
/// θ ← θ + (A − target) / i, kept at least `floor`. A rate above the target
/// grows θ (the steps are too timid), below it shrinks θ; the 1/i makes the
/// corrections die out, so θ settles and the chain stays a valid sampler.
/// `accepted` and `i` are integers: `accepted / i` would be integer
/// division, so convert them to f64 first.
pub fn adapt(theta: f64, accepted: u64, i: u64, target: f64, floor: f64) -> f64 {
    let _ = (theta, accepted, i, target, floor);
    todo!("fill in `adapt`")
}
