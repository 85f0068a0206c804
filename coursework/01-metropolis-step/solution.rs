//! Assignment 01 — the Metropolis step with expected-values recording
//! (slides 13–20). Fill in `step`, then grade it:
//!
//! ```text
//! cargo run --release -- grade 01
//! ```
//!
//! The task, the slides and the hints are in README.md beside this file.

/// One step of the chain from `x` towards the proposal `y`, which a
/// symmetric mutation drew, so T(x → y) = T(y → x) cancels (slide 20):
///
/// 1. the acceptance a = min(1, f(y) / f(x)) (slide 18); where f(x) = 0 the
///    chain accepts (a = 1), also where f(y) = 0 too;
/// 2. expected-values recording (slide 15): `record(x, 1 − a)` and
///    `record(y, a)`, before the decision (a record of weight 0 may be
///    left out);
/// 3. the next state: `y` if `xi < a`, else `x` (slide 13), where `xi` is a
///    uniform random number in [0, 1).
pub fn step(
    f: &dyn Fn(f64) -> f64,
    x: f64,
    y: f64,
    xi: f64,
    record: &mut dyn FnMut(f64, f64),
) -> f64 {
    let _ = (f, x, y, xi, record);
    todo!("fill in `step`")
}
