//! The small ray tracer of the image experiments (slides 38–45): the image
//! contribution function `L(u, v, t)` of a scene with motion blur, the film
//! with its reconstruction filters `h_j`, and stratified distribution ray
//! tracing as baseline and reference.
//!
//! - [`geometry`]: `Vec3`, `Ray`, spheres and parallelograms, closest hit over
//!   a small list (also meant for a photon tracer with diffuse walls).
//! - [`scene`]: pinhole camera, materials, moving primitives, one light;
//!   `Scene::radiance(u, v, t)` is deterministic in the state.
//! - [`sampling`]: the primary-sample reader ([`sampling::Coords`], fresh and
//!   lazy draws) and the direction warps every path function uses.
//! - [`film`]: `Film`, `Filter`, PNG / false-colour / EXR output, errors.
//! - [`stratified`]: `render_stratified`, the cached reference, a timing helper.

pub mod film;
pub mod geometry;
pub mod sampling;
pub mod scene;
pub mod splatting;
pub mod stratified;

pub use film::{Film, Filter};
pub use geometry::{Quad, Ray, Shape, Sphere, Vec3, luminance};
pub use scene::{Camera, Light, Material, Motion, MovingObject, Object, Rotation, Scene};
pub use stratified::{bench_samples, for_each_row_sample, reference, render_stratified};
