//! A photon path as a deterministic function of a point u of the unit
//! hypercube (primary sample space), and the state that holds u.
//!
//! Coordinates, in the order the path consumes them:
//! - light choice (only when the scene has more than one light): light ⌊n·u⌋;
//! - emission: two for the position on the light, two for the direction
//!   (cosine-weighted, or uniform in a spot lamp's cone);
//! - per diffuse bounce: one Russian-roulette number (survive with probability
//!   q = max ρ, flux × ρ/q) and two for the cosine-weighted new direction.
//!   The roulette number is also the scattering choice: with diffuse-only
//!   surfaces the only choices are "absorb" and "reflect diffusely" (a glass
//!   surface would add a real choice coordinate here).
//!
//! A photon is deposited at every diffuse hit, including the first (the
//! estimate is of all reflected light, direct included). Paths end at
//! absorption, escape, a light's face, or after [`MAX_BOUNCES`] hits.

use crate::render::geometry::{Ray, Vec3, closest_hit};
use crate::render::sampling::{Coords, cone_direction, cosine_direction};

use super::grid::MeasurementGrid;
use crate::render::{Emission, QuadScene, Surface};

/// Diffuse hits after which a path is cut (the same bias for every method).
pub const MAX_BOUNCES: usize = 16;
/// Most coordinates a path can use: light choice, emission, 3 per bounce.
pub const MAX_DIM: usize = 1 + 4 + 3 * MAX_BOUNCES;
/// Offset of a new ray's origin, against self-intersection.
const EPS: f64 = 1e-9;

/// What one traced path did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PathInfo {
    /// Coordinates of u the path used.
    pub dims: usize,
    /// Photons deposited (diffuse hits).
    pub deposits: u32,
    /// Deposits that reached at least one measurement point.
    pub contributing: u32,
    /// Index of the light the path started from.
    pub light: usize,
}

impl PathInfo {
    /// V(u): does any photon of the path contribute to any measurement point?
    #[inline(always)]
    pub fn visible(&self) -> bool {
        self.contributing > 0
    }
}

/// Trace the photon path of u (read through `coords`); every contribution
/// "measurement point j receives radiance `value`" (unscaled by the number
/// of paths) goes to `sink(j, value)`.
#[inline]
pub fn trace<C: Coords>(
    scene: &QuadScene,
    grid: &MeasurementGrid,
    coords: &mut C,
    sink: impl FnMut(u32, Vec3),
) -> PathInfo {
    let n_lights = scene.lights.len();
    let mut dims = 0;
    let light = if n_lights > 1 {
        dims += 1;
        ((coords.next() * n_lights as f64) as usize).min(n_lights - 1)
    } else {
        0
    };
    let l = &scene.lights[light];
    let (a, b) = (coords.next(), coords.next());
    let (d1, d2) = (coords.next(), coords.next());
    dims += 4;
    let cos = match l.emission {
        Emission::Lambertian => (1.0 - d1).max(0.0).sqrt(),
        Emission::Cone { cos_max } => 1.0 - d1 * (1.0 - cos_max),
    };
    let dead = PathInfo {
        dims,
        light,
        ..PathInfo::default()
    };
    if cos < scene.leave_cos[light] {
        // Sealed, and too far off the normal to pass any opening.
        return dead;
    }
    let n = l.quad.normal();
    let dir = match l.emission {
        Emission::Lambertian => cosine_direction(n, d1, d2),
        Emission::Cone { cos_max } => cone_direction(n, cos_max, d1, d2),
    };
    let ray = Ray::new(l.quad.point(a, b), dir);
    if !scene.may_leave(light, &ray) {
        // Sealed in a black chamber and not through its opening: the path
        // deposits nothing anywhere (exact; it skips only the trace).
        return dead;
    }
    // Φ of the chosen light over its choice probability 1/n.
    let flux = l.power() * n_lights as f64;
    let mut info = propagate(scene, grid, ray, flux, coords, sink);
    info.light = light;
    info.dims += dims;
    info
}

/// Follow a photon of flux `flux` leaving along `ray` through its diffuse
/// bounces (three coordinates of `coords` per bounce), depositing at every
/// diffuse hit. `info.dims` counts only the coordinates used here, and
/// `info.light` is left 0 for the caller to set.
#[inline]
pub fn propagate<C: Coords>(
    scene: &QuadScene,
    grid: &MeasurementGrid,
    mut ray: Ray,
    mut flux: Vec3,
    coords: &mut C,
    mut sink: impl FnMut(u32, Vec3),
) -> PathInfo {
    let mut info = PathInfo::default();
    let mut dims = 0;
    for _ in 0..MAX_BOUNCES {
        let Some((q, t)) = closest_hit(&scene.quads, &ray, EPS, f64::INFINITY) else {
            break;
        };
        let Surface::Diffuse { albedo } = scene.surfaces[q] else {
            break;
        };
        let p = ray.at(t);
        info.deposits += 1;
        let hits = grid.for_each_near(p, ray.d, scene.groups[q], |j, kernel| {
            sink(j, flux * kernel)
        });
        info.contributing += (hits > 0) as u32;
        let survive = albedo.max_component();
        dims += 1;
        if coords.next() >= survive {
            break;
        }
        flux = flux * albedo * (1.0 / survive);
        let nq = scene.quads[q].normal();
        let facing = if nq.dot(ray.d) < 0.0 { nq } else { -nq };
        let (u1, u2) = (coords.next(), coords.next());
        dims += 2;
        ray = Ray::new(p, cosine_direction(facing, u1, u2));
    }
    info.dims = dims;
    info
}
