//! The small ray tracer of the image experiments (slides 38–45).
//!
//! - [`geometry`]: `Vec3`, `Ray`, spheres and parallelograms, closest hit over
//!   a small list (also meant for a photon tracer with diffuse walls).

pub mod geometry;

pub use geometry::{Quad, Ray, Shape, Sphere, Vec3};
