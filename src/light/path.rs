//! A camera path as a deterministic function of a point u of the unit
//! hypercube (primary sample space, slides 55–56): the one path function
//! that path tracing and PSSMLT share.
//!
//! # Coordinates, in the order the path consumes them
//! - `u₀, u₁`: the film point `(W·u₀, H·u₁)` in pixels;
//! - per surface vertex `k = 0, 1, …` (a diffuse hit):
//!   - `2 + 5k`, `3 + 5k`: the point `quad.point(·, ·)` on the light
//!     (next-event estimation; read at every vertex, used or not, so a
//!     coordinate's index always means the same thing);
//!   - `4 + 5k`, `5 + 5k`: the cosine-weighted direction of the next ray;
//!   - `6 + 5k`: Russian roulette (from vertex [`ROULETTE_FROM`] on, survive
//!     with `q = max ρ`, throughput × ρ/q; before it, throughput × ρ).
//!
//! The last vertex a path may have ([`MAX_VERTICES`]) reads only its light
//! coordinates. A path ends when it escapes, when it hits the light (which
//! reflects nothing), at roulette, or at that cap (the same bias for every
//! method, since they all trace this function).
//!
//! # Direct light: emission on camera rays, next-event estimation elsewhere
//! With [`Lighting::NextEvent`] the light's emission `L_e` is counted only
//! where the camera ray itself hits the light; at every diffuse vertex `x`
//! the light is sampled by area, `y = light(u_a, u_b)`, pdf `1/A`:
//!
//! `β · (ρ/π) · L_e · cos θ_x · cos θ_y / |x − y|² · A · V(x, y)`.
//!
//! Every path `x₀ … x_k y` with `k ≥ 1` surface vertices is then counted
//! once, by the light sample of `x_k`, and never by a continuation that
//! happens to hit the light: unbiased without weights (there are only
//! diffuse surfaces, so no specular vertex could need the hit instead).
//! [`Lighting::Emission`] is plain path tracing: emission counted at every
//! hit of the light's front, no light samples. [`Lighting::DoubleCounted`]
//! does both and so counts direct light twice: a deliberate mistake, kept so
//! tests (and students) can watch it be rejected.

use crate::render::geometry::{Ray, Vec3, closest_hit, occluded};
use crate::render::luminance;
use crate::render::sampling::{Coords, cosine_direction};

use crate::render::{QuadScene, Surface};

/// Surface vertices after which a path is cut.
pub const MAX_VERTICES: usize = 16;
/// Vertices `0 .. ROULETTE_FROM` always continue (pbrt's "depth > 3").
pub const ROULETTE_FROM: usize = 3;
/// Most coordinates a path can use: the film point, 5 per vertex but the
/// last, which reads 2.
pub const MAX_DIM: usize = 2 + 5 * (MAX_VERTICES - 1) + 2;
/// Offset of a new ray's origin, against self-intersection.
const EPS: f64 = 1e-9;

/// How a path counts the light it reaches (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Lighting {
    /// Light samples at every vertex; emission only on camera-ray hits.
    NextEvent,
    /// Plain path tracing: emission at every hit, no light samples.
    Emission,
    /// Both: direct light counted twice (deliberately biased).
    DoubleCounted,
}

/// What one traced path carries to the film.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PathValue {
    /// Film point in pixels.
    pub film: (f64, f64),
    /// The path's contribution `F(u)` to the radiance at `film` (RGB).
    pub l: Vec3,
    /// Coordinates of u the path read.
    pub dims: usize,
    /// Surface vertices (diffuse hits).
    pub vertices: usize,
}

impl PathValue {
    /// The scalar contribution `I(u) = Y(F(u))` (slide 56's target).
    #[inline(always)]
    pub fn luminance(&self) -> f64 {
        luminance(self.l)
    }
}

/// The throughput after diffuse vertex number `vertex` (1-based) of albedo
/// `albedo`, Russian roulette from vertex [`ROULETTE_FROM`] + 1 on (survive
/// with `q = max ρ` when `xi < q`, throughput × ρ/q): `None` when absorbed.
#[inline(always)]
pub fn reflect(beta: Vec3, albedo: Vec3, vertex: usize, xi: f64) -> Option<Vec3> {
    if vertex > ROULETTE_FROM {
        let q = albedo.max_component();
        (xi < q).then(|| beta * albedo * (1.0 / q))
    } else {
        Some(beta * albedo)
    }
}

/// Trace the camera path of u, read through `coords` in the documented order.
#[inline]
pub fn trace<C: Coords>(scene: &QuadScene, lighting: Lighting, coords: &mut C) -> PathValue {
    let (w, h) = (scene.width() as f64, scene.height() as f64);
    let film = (w * coords.next(), h * coords.next());
    let mut dims = 2;
    let mut ray = scene.camera.ray(film.0, film.1);
    let light = scene.light();
    let n_light = light.quad.normal();
    let area = light.quad.area();
    let sample_light = lighting != Lighting::Emission;
    let hit_emission = lighting != Lighting::NextEvent;
    let mut beta = Vec3::splat(1.0);
    let mut l = Vec3::ZERO;
    let mut vertices = 0;
    while vertices < MAX_VERTICES {
        let Some((q, t)) = closest_hit(&scene.quads, &ray, EPS, f64::INFINITY) else {
            break;
        };
        let Surface::Diffuse { albedo } = scene.surfaces[q] else {
            // The light's face; emits only from its front.
            if (vertices == 0 || hit_emission) && n_light.dot(ray.d) < 0.0 {
                l += beta * light.radiance;
            }
            break;
        };
        let x = ray.at(t);
        let nq = scene.quads[q].normal();
        let n = if nq.dot(ray.d) < 0.0 { nq } else { -nq };
        let (ua, ub) = (coords.next(), coords.next());
        dims += 2;
        vertices += 1;
        if sample_light {
            let d = light.quad.point(ua, ub) - x;
            let r2 = d.length_squared();
            let (cos_x, cos_y) = (n.dot(d), -n_light.dot(d));
            // The shadow ray stops short of the light's own quad (at s = 1).
            if cos_x > 0.0
                && cos_y > 0.0
                && !occluded(&scene.quads, &Ray::new(x, d), EPS, 1.0 - EPS)
            {
                let g = cos_x * cos_y / (r2 * r2);
                l += beta * albedo * light.radiance * (g * area / std::f64::consts::PI);
            }
        }
        if vertices == MAX_VERTICES {
            break;
        }
        let (d1, d2) = (coords.next(), coords.next());
        let xi = coords.next();
        dims += 3;
        let Some(b) = reflect(beta, albedo, vertices, xi) else {
            break;
        };
        beta = b;
        ray = Ray::new(x, cosine_direction(n, d1, d2));
    }
    PathValue {
        film,
        l,
        dims,
        vertices,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::sampling::Fresh;
    use crate::rng::stream;

    /// No light leaks through the seams: with the door shut, no camera
    /// path of `door` carries light, while `door_lit_inside` is lit nearly
    /// everywhere.
    #[test]
    fn a_shut_door_leaves_the_camera_room_black() {
        let shut = QuadScene::door(32, 24, 0.0).unwrap();
        let open = QuadScene::door_lit_inside(32, 24, 0.0).unwrap();
        let mut rng = stream(4, 0);
        let (mut dark, mut lit) = (0.0, 0);
        for _ in 0..20_000 {
            dark += trace(&shut, Lighting::NextEvent, &mut Fresh(&mut rng)).luminance();
            lit +=
                (trace(&open, Lighting::NextEvent, &mut Fresh(&mut rng)).luminance() > 0.0) as u32;
        }
        assert_eq!(dark, 0.0);
        assert!(lit > 19_000, "{lit}");
    }
}
