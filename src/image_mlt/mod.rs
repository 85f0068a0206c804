//! Metropolis sampling of the image contribution function.
//!
//! The state is a film sample `x = (u, v, t)` in `Ω = [0, W] × [0, H] × [0, 1]`
//! (pixels, pixels, shutter time). The chain samples `x ∝ Y(L(x))`, the
//! luminance of the radiance along the camera ray, and every pixel is
//! estimated from the same chain:
//!
//! `I_j ≈ (b / N) Σ_i h_j(x_i) · L(x_i) / Y(L(x_i))`, with `b = ∫_Ω Y(L) dΩ`,
//!
//! where the sum runs over the expected-values pairs (x with weight `1 − a`,
//! x' with weight `a`) of all `N` steps. `b` is estimated by standard Monte
//! Carlo with stratified samples, and the same samples are the start-up
//! candidates: chain `k` starts at a candidate drawn ∝ `w_i = Y(x_i) / p(x_i)`
//! and its contributions are weighted by `w̄ = (1/n) Σ w_i = b̂`. That
//! estimator is unbiased for any chain length, so there are no dummy
//! iterations.
//!
//! One idea per file:
//! - [`state`]: [`Uvt`] (what mutations move), [`Shaded`] (the chain state: a
//!   `Uvt` with its radiance, traced once when proposed) and the target
//!   [`Luminance`];
//! - [`mutation`]: [`Strategy`] = a completely new `(u, v, t)` with
//!   probability `p_new`, else a [`Local`] perturbation (a fixed box, or the
//!   exponential step [`ExpScale`] built on [`crate::mutations::ExpStep`]);
//!   [`Traced`] lifts any `Mutation<Uvt>` to `Mutation<Shaded>`;
//! - [`follow`]: the perturbation that follows the motion,
//!   `Δ(u, v) = v(x)·Δt + ε`, with the scene's image-plane velocity field
//!   [`MotionField`] (not symmetric: it carries its transition density);
//! - [`startup`]: [`StartUp`], b̂ and the start states;
//! - [`render`]: the recorder [`Splat`], [`render_metropolis`] (chains in
//!   parallel, the image at checkpoints of total camera samples) and
//!   [`stratified_curve`] (the baseline at several sample counts);
//! - [`metrics`]: [`Regions`] and [`Metrics`], errors of the whole image and
//!   of its bright and dim parts against a reference;
//! - [`mechanism`]: why a perturbation mixes well or badly: acceptance of its
//!   `(u, v)` and `t` parts on their own, and how far a chain travels along a
//!   moving object's streak.

pub mod follow;
pub mod mechanism;
pub mod metrics;
pub mod mutation;
pub mod render;
pub mod startup;
pub mod state;

pub use follow::{Follow, MotionField, Mover};
pub use mechanism::{Mechanism, MechanismSummary, measure_mechanism};
pub use metrics::{Metrics, Regions};
pub use mutation::{ExpScale, Local, Strategy, Traced};
pub use render::{
    MltRun, MltSettings, Splat, filter_from_radius, render_metropolis, stratified_curve,
};
pub use startup::StartUp;
pub use state::{Luminance, Shaded, Uvt};
