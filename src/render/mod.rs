//! The small ray tracer of the image experiments (slides 38–45).
//!
//! - [`geometry`]: `Vec3`, `Ray`, spheres and parallelograms, closest hit over
//!   a small list (also meant for a photon tracer with diffuse walls).
//! - [`scene`]: pinhole camera, materials, moving primitives, one light;
//!   `Scene::radiance(u, v, t)` is deterministic in the state.
//! - [`film`]: `Film`, `Filter`, PNG / false-colour / EXR output, errors.

pub mod film;
pub mod geometry;
pub mod scene;

pub use film::{Film, Filter};
pub use geometry::{Quad, Ray, Shape, Sphere, Vec3};
pub use scene::{
    Camera, Light, Material, Motion, MovingObject, Object, Rgb, Rotation, Scene, luminance,
};
