//! The two random walks of bidirectional path tracing: the camera subpath
//! `z₀ z₁ …` from the pinhole and the light subpath `y₀ y₁ …` from the area
//! light, each vertex with its throughput and the area densities with which
//! either walk would have made it.
//!
//! # Densities (area measure, Veach 1997, §10.2)
//! `pdf_fwd` of a vertex is the density of the walk that made it: the
//! direction density at its predecessor converted to area,
//! `p_ω · |cos θ| / d²`. `pdf_rev` is the density of the *other* walk
//! making it from its successor (a cosine-weighted direction there), known
//! as soon as the successor exists; the two ends of a connection get theirs
//! from [`super::connect`]. Russian roulette is left out of both: the MIS
//! weights need only be the same function of the path for every strategy,
//! and the estimators divide by the survival probabilities themselves.

use std::f64::consts::PI;

use crate::render::geometry::{Ray, Vec3, closest_hit};
use crate::render::sampling::{Coords, cosine_direction};

use super::super::path::reflect;
use super::MAX_DEPTH;
use crate::render::{QuadScene, Surface};

/// Offset of a new ray's origin, against self-intersection (as the path tracer's).
pub const EPS: f64 = 1e-9;
/// Most vertices a subpath holds: the end on the camera or the light, the
/// interior vertices, and (camera subpaths) a last vertex on the light.
pub const MAX_SUBPATH: usize = MAX_DEPTH + 2;

/// What a vertex is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Kind {
    /// `z₀`, the pinhole.
    Camera,
    /// `y₀`, a point on the light sampled by area.
    Light,
    /// A diffuse surface point (BRDF ρ/π on the side the walk arrived from).
    Diffuse { albedo: Vec3 },
    /// The front of the light, hit by a camera subpath (its last vertex).
    Emitter,
}

/// A subpath vertex.
#[derive(Clone, Copy, Debug)]
pub struct Vertex {
    pub kind: Kind,
    pub p: Vec3,
    /// Unit normal, on the side the walk arrived from (the light's front
    /// for `Light` and `Emitter`; unused for `Camera`).
    pub n: Vec3,
    /// Throughput: the walk's estimate up to and including this vertex's
    /// position (importance for the camera walk, `L_e·A` for `y₀`).
    pub alpha: Vec3,
    pub pdf_fwd: f64,
    pub pdf_rev: f64,
}

impl Vertex {
    const EMPTY: Vertex = Vertex {
        kind: Kind::Camera,
        p: Vec3::ZERO,
        n: Vec3::ZERO,
        alpha: Vec3::ZERO,
        pdf_fwd: 0.0,
        pdf_rev: 0.0,
    };

    /// Density of a cosine-weighted direction from this vertex towards
    /// `to`, converted to area at `to` (whose unit normal is `n_to`): the
    /// density either walk has of sampling `to` from here. Zero behind the
    /// surface.
    #[inline(always)]
    pub fn pdf_area_to(&self, to: Vec3, n_to: Vec3) -> f64 {
        let d = to - self.p;
        let d2 = d.length_squared();
        let cos_here = self.n.dot(d);
        if cos_here <= 0.0 {
            return 0.0;
        }
        // cos_here / |d| / π · |cos_to| / d², with both cosines unnormalised.
        cos_here * n_to.dot(d).abs() / (PI * d2 * d2)
    }
}

/// A subpath: up to [`MAX_SUBPATH`] vertices on the stack.
#[derive(Clone, Debug)]
pub struct Subpath {
    pub v: [Vertex; MAX_SUBPATH],
    pub len: usize,
}

impl Subpath {
    fn new() -> Subpath {
        Subpath {
            v: [Vertex::EMPTY; MAX_SUBPATH],
            len: 0,
        }
    }
    #[cfg(test)]
    pub fn new_for_tests() -> Subpath {
        Subpath::new()
    }
    #[cfg(test)]
    pub fn push_for_tests(&mut self, x: Vertex) {
        self.push(x)
    }
    #[inline(always)]
    fn push(&mut self, x: Vertex) {
        self.v[self.len] = x;
        self.len += 1;
    }
}

/// The film point and the camera subpath of its ray; coordinates: the film
/// point, then per diffuse vertex a direction (2) and roulette (1).
pub fn camera_subpath<C: Coords>(scene: &QuadScene, coords: &mut C) -> ((f64, f64), Subpath) {
    let cam = &scene.camera;
    let film = (
        cam.width() as f64 * coords.next(),
        cam.height() as f64 * coords.next(),
    );
    let ray = cam.ray(film.0, film.1);
    let mut path = Subpath::new();
    path.push(Vertex {
        kind: Kind::Camera,
        p: cam.origin(),
        n: Vec3::ZERO,
        alpha: Vec3::splat(1.0),
        pdf_fwd: 1.0,
        pdf_rev: 0.0,
    });
    // The film point is uniform on the film: the ray's direction density.
    let pdf_dir = cam.direction_pdf(ray.d);
    walk(
        scene,
        ray,
        pdf_dir,
        Vec3::splat(1.0),
        coords,
        &mut path,
        true,
    );
    (film, path)
}

/// The light subpath; coordinates: the point on the light (2), its
/// cosine-weighted direction (2), then per diffuse vertex a direction (2)
/// and roulette (1).
pub fn light_subpath<C: Coords>(scene: &QuadScene, coords: &mut C) -> Subpath {
    let light = scene.light();
    let area = light.quad.area();
    let n = light.quad.normal();
    let (a, b) = (coords.next(), coords.next());
    let p = light.quad.point(a, b);
    let le_a = light.radiance * area;
    let mut path = Subpath::new();
    path.push(Vertex {
        kind: Kind::Light,
        p,
        n,
        alpha: le_a,
        pdf_fwd: 1.0 / area,
        pdf_rev: 0.0,
    });
    let (d1, d2) = (coords.next(), coords.next());
    let d = cosine_direction(n, d1, d2);
    // L_e·A · cos θ / (cos θ / π): the emitted direction's weight.
    walk(
        scene,
        Ray::new(p, d),
        n.dot(d) / PI,
        le_a * PI,
        coords,
        &mut path,
        false,
    );
    path
}

/// Extend `path` along `ray` (direction density `pdf_dir` per solid angle
/// at the last vertex, throughput `beta` after it) until it escapes, is
/// absorbed, hits the light, or holds [`MAX_DEPTH`] interior vertices.
#[inline]
fn walk<C: Coords>(
    scene: &QuadScene,
    mut ray: Ray,
    mut pdf_dir: f64,
    mut beta: Vec3,
    coords: &mut C,
    path: &mut Subpath,
    camera: bool,
) {
    let mut interior = 0;
    loop {
        let Some((q, t)) = closest_hit(&scene.quads, &ray, EPS, f64::INFINITY) else {
            return;
        };
        let x = ray.at(t);
        let nq = scene.quads[q].normal();
        let facing = nq.dot(ray.d) < 0.0;
        let n = if facing { nq } else { -nq };
        let prev = path.len - 1;
        let d = x - path.v[prev].p;
        let d2 = d.length_squared();
        // p_ω · |cos| / d², the cosine unnormalised: |n·d| / |d|³.
        let pdf_fwd = pdf_dir * n.dot(d).abs() / (d2 * d2.sqrt());
        let kind = match scene.surfaces[q] {
            Surface::Diffuse { albedo } => Kind::Diffuse { albedo },
            // Only a camera walk can use the light's front; the back, or a
            // light walk returning to the light, reflects nothing.
            Surface::Emitter { .. } => {
                if camera && facing {
                    Kind::Emitter
                } else {
                    return;
                }
            }
        };
        let here = Vertex {
            kind,
            p: x,
            n,
            alpha: beta,
            pdf_fwd,
            pdf_rev: 0.0,
        };
        // The other walk would reach the predecessor from here with a
        // cosine-weighted direction (a diffuse vertex) — or, from the
        // light's face, with the light's own cosine-weighted emission.
        if path.v[prev].kind != Kind::Camera {
            path.v[prev].pdf_rev = here.pdf_area_to(path.v[prev].p, path.v[prev].n);
        }
        path.push(here);
        let Kind::Diffuse { albedo } = kind else {
            return;
        };
        interior += 1;
        if interior == MAX_DEPTH {
            return;
        }
        let (d1, d2) = (coords.next(), coords.next());
        let xi = coords.next();
        let Some(b) = reflect(beta, albedo, interior, xi) else {
            return;
        };
        beta = b;
        let wi = cosine_direction(n, d1, d2);
        pdf_dir = n.dot(wi) / PI;
        ray = Ray::new(x, wi);
    }
}
