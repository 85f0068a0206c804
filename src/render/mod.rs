//! The rendering layer under every renderer: geometry and colour, the
//! camera, the scenes, the primary-sample reader, the film. The algorithms
//! live elsewhere (`image_mlt`, `light`, `photon`) and import from here,
//! never the other way round.
//!
//! - [`geometry`]: `Vec3` (points, directions and the one colour type,
//!   with [`luminance`]), `Ray`, spheres and parallelograms, closest hit
//!   over a small list.
//! - [`camera`]: the pinhole camera and its film coordinates.
//! - [`quad_scene`]: [`QuadScene`], the one scene of light transport and
//!   photon tracing (diffuse quads, [`Surface`], area lights, openings,
//!   groups) and its builders.
//! - [`scene`]: the motion-blur scene of slides 38–45 (moving primitives,
//!   one light); `Scene::radiance(u, v, t)` is deterministic in the state.
//! - [`sampling`]: the primary-sample reader ([`sampling::Coords`], fresh and
//!   lazy draws) and the direction warps every path function uses.
//! - [`film`]: `Film`, `Filter`, PNG / false-colour / EXR output, errors.
//! - [`stratified`]: `render_stratified`, the cached reference, a timing helper.

pub mod camera;
pub mod film;
pub mod geometry;
pub mod quad_scene;
pub mod sampling;
pub mod scene;
pub mod splatting;
pub mod stratified;

pub use camera::Camera;
pub use film::{Film, Filter};
pub use geometry::{Quad, Ray, Shape, Sphere, Vec3, luminance};
pub use quad_scene::{AreaLight, Emission, Opening, QuadScene, Surface};
pub use scene::{Light, Motion, MovingObject, Object, Rotation, Scene};
pub use stratified::{bench_samples, for_each_row_sample, reference, render_stratified};
