//! The perturbation that follows the motion: `Δt = dt(2ξ−1)`, `Δ(u, v) =
//! v(x)·Δt + ε` with `ε` uniform in `[−du, du]²`, where `v(x)` is the image
//! velocity of the moving object seen at `x`. On a moving object the bright
//! set of `(u, v, t)` is a slanted tube, and this step slides along it; on
//! anything static `v = 0` and it is the plain box perturbation.
//!
//! `v(x)` changes where the state enters or leaves an object's image, so
//! the mutation is not symmetric: `T(x → y)` uses `v(x)` and `T(y → x)` uses
//! `v(y)`, and the chain needs both (one may be zero where the other is not).
//! Any deterministic `v(x)` gives a correct chain; this one costs a few
//! multiplications per moving object, no ray.

use crate::engine::{Kinds, Mutation, Proposal};
use crate::render::geometry::{Shape, Vec3};
use crate::render::{Camera, Scene};
use crate::rng::{Generator, uniform};

use super::mutation::Strategy;
use super::state::Uvt;

/// A moving sphere's image: centre `(u, v)` at time `t` from the linear map
/// `w(t) = a + b·t` of [`Camera::film_rows`] (`u = w₁/w₀`, `v = w₂/w₀`, depth
/// `w₀`), and its radius `radius / (w₀ · pixel)` in pixels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mover {
    a: Vec3,
    b: Vec3,
    /// World radius over the width of a pixel at depth 1.
    radius: f64,
    /// Film box that holds the image over the whole shutter (u0, u1, v0,
    /// v1): the centre moves on a line (a projected line), so its ends and
    /// the larger radius bound it.
    bounds: [f64; 4],
}

impl Mover {
    fn new(camera: &Camera, centre: Vec3, radius: f64, translation: Vec3) -> Mover {
        let rows = camera.film_rows();
        let d = centre - camera.origin();
        let w = |p: Vec3| Vec3::new(rows[0].dot(p), rows[1].dot(p), rows[2].dot(p));
        let mut m = Mover {
            a: w(d),
            b: w(translation),
            radius: radius / camera.pixel_size(),
            bounds: [0.0; 4],
        };
        let ((u0, v0, _, r0), (u1, v1, _, r1)) = (m.at(0.0), m.at(1.0));
        let r = r0.max(r1);
        m.bounds = [
            u0.min(u1) - r,
            u0.max(u1) + r,
            v0.min(v1) - r,
            v0.max(v1) + r,
        ];
        m
    }

    /// Image centre `(u, v)`, depth, and image radius at time `t`.
    #[inline(always)]
    pub fn at(&self, t: f64) -> (f64, f64, f64, f64) {
        let w = self.a + self.b * t;
        (w.y / w.x, w.z / w.x, w.x, self.radius / w.x)
    }

    /// Image velocity `d(u, v)/dt` in pixels per shutter at time `t`.
    #[inline(always)]
    pub fn velocity(&self, t: f64) -> (f64, f64) {
        let w = self.a + self.b * t;
        let s2 = w.x * w.x;
        (
            (self.b.y * w.x - w.y * self.b.x) / s2,
            (self.b.z * w.x - w.z * self.b.x) / s2,
        )
    }

    /// The streak: image displacement of the centre over the shutter (px).
    pub fn streak(&self) -> (f64, f64) {
        let (u0, v0, _, _) = self.at(0.0);
        let (u1, v1, _, _) = self.at(1.0);
        (u1 - u0, v1 - v0)
    }

    /// Whether the image ever comes within `margin` px of `(u, v)` during
    /// the shutter: the swept disc is inside the capsule around the centre's
    /// segment (a projected line) with the larger of the two end radii.
    pub fn sweeps_near(&self, u: f64, v: f64, margin: f64) -> bool {
        let ((u0, v0, _, r0), (u1, v1, _, r1)) = (self.at(0.0), self.at(1.0));
        let (du, dv) = (u1 - u0, v1 - v0);
        let len2 = du * du + dv * dv;
        let s = if len2 > 0.0 {
            (((u - u0) * du + (v - v0) * dv) / len2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let (eu, ev) = (u - (u0 + s * du), v - (v0 + s * dv));
        let r = r0.max(r1) + margin;
        eu * eu + ev * ev <= r * r
    }

    /// Mean image radius over the shutter (px).
    pub fn mean_radius(&self) -> f64 {
        0.5 * (self.at(0.0).3 + self.at(1.0).3)
    }
}

/// The image-plane velocity field `v(x)` of a scene's moving spheres (those
/// translating without rotation; other moving primitives count as static).
#[derive(Clone, Debug, PartialEq, Default)]
pub struct MotionField {
    pub movers: Vec<Mover>,
}

impl MotionField {
    pub fn of(scene: &Scene) -> MotionField {
        let movers = scene
            .moving
            .iter()
            .filter(|m| m.motion.rotation.is_none())
            .filter_map(|m| match m.object.shape {
                Shape::Sphere(s) => Some(Mover::new(
                    &scene.camera,
                    s.center,
                    s.radius,
                    m.motion.translation,
                )),
                _ => None,
            })
            .filter(|m| m.a.x > 0.0 && m.a.x + m.b.x > 0.0)
            .collect();
        MotionField { movers }
    }

    /// The nearest moving object whose image at time `x.t` covers `(x.u, x.v)`.
    #[inline(always)]
    pub fn mover_at(&self, x: &Uvt) -> Option<usize> {
        self.hit(x).map(|(k, _)| k)
    }

    /// [`MotionField::mover_at`] and the mover's `w(t)` there. The disc test
    /// `|(u, v) − centre| ≤ r` is multiplied through by the depth `w₀ > 0`,
    /// so it needs no division (it runs up to three times a step).
    #[inline(always)]
    fn hit(&self, x: &Uvt) -> Option<(usize, Vec3)> {
        let mut best: Option<(usize, Vec3)> = None;
        for (k, m) in self.movers.iter().enumerate() {
            let [u0, u1, v0, v1] = m.bounds;
            if x.u < u0 || x.u > u1 || x.v < v0 || x.v > v1 {
                continue;
            }
            let w = m.a + m.b * x.t;
            let (du, dv) = (x.u * w.x - w.y, x.v * w.x - w.z);
            let nearer = match best {
                Some((_, b)) => w.x < b.x,
                None => true,
            };
            if nearer && du * du + dv * dv <= m.radius * m.radius {
                best = Some((k, w));
            }
        }
        best
    }

    /// `v(x)`: the image velocity of the object seen at `x`, 0 off every one.
    #[inline(always)]
    pub fn velocity(&self, x: &Uvt) -> (f64, f64) {
        match self.hit(x) {
            Some((k, w)) => {
                let b = self.movers[k].b;
                let s2 = 1.0 / (w.x * w.x);
                ((b.y * w.x - w.y * b.x) * s2, (b.z * w.x - w.z * b.x) * s2)
            }
            None => (0.0, 0.0),
        }
    }
}

/// A completely new `(u, v, t)` with probability `p_new`, else the
/// motion-following perturbation (kinds: 0 = new, 1 = follow).
#[derive(Clone, Debug, PartialEq)]
pub struct Follow {
    pub p_new: f64,
    /// Half-width of `ε` in pixels.
    pub du: f64,
    /// Half-width of `Δt`.
    pub dt: f64,
    pub field: MotionField,
    width: f64,
    height: f64,
    /// ln T(x → y) off and inside the perturbation's support: the density
    /// takes only these two values.
    ln_t: [f64; 2],
}

/// Slack on the box's edges when the density re-derives `ε` from `y − x`
/// (rounding may put a proposal a few ulps outside the box it came from).
const EDGE: f64 = 1e-9;

impl Follow {
    pub fn new(scene: &Scene, p_new: f64, du: f64, dt: f64) -> Follow {
        let (width, height) = (scene.width() as f64, scene.height() as f64);
        let new = p_new / (width * height);
        let local = 1.0 / (2.0 * dt * 4.0 * du * du);
        Follow {
            p_new,
            du,
            dt,
            field: MotionField::of(scene),
            width,
            height,
            ln_t: [new.ln(), (new + (1.0 - p_new) * local).ln()],
        }
    }

    /// The perturbation's density `T_f(x → y)`: `1/(2dt·(2du)²)` where
    /// `|Δt| ≤ dt` and `ε = Δ(u, v) − v(x)Δt` is in the box, else 0.
    #[inline]
    pub fn local_density(&self, x: &Uvt, y: &Uvt) -> f64 {
        let dt = y.t - x.t;
        if dt.abs() > self.dt * (1.0 + EDGE) {
            return 0.0;
        }
        let (vu, vv) = self.field.velocity(x);
        let (eu, ev) = (y.u - x.u - vu * dt, y.v - x.v - vv * dt);
        let edge = self.du * (1.0 + EDGE);
        if eu.abs() > edge || ev.abs() > edge {
            return 0.0;
        }
        1.0 / (2.0 * self.dt * 4.0 * self.du * self.du)
    }

    /// `T(x → y) = p_new/|Ω| + (1 − p_new)·T_f(x → y)`, whose log
    /// [`Mutation::ln_density`] returns.
    pub fn density(&self, x: &Uvt, y: &Uvt) -> f64 {
        let new = self.p_new / (self.width * self.height);
        new + (1.0 - self.p_new) * self.local_density(x, y)
    }
}

impl Mutation<Uvt> for Follow {
    #[inline(always)]
    fn propose(&self, x: &Uvt, rng: &mut Generator) -> Proposal<Uvt> {
        if uniform(rng) < self.p_new {
            return Proposal {
                state: Strategy::fresh(self.width, self.height, rng),
                kind: 0,
            };
        }
        let dt = self.dt * (2.0 * uniform(rng) - 1.0);
        let (vu, vv) = self.field.velocity(x);
        Proposal {
            state: Uvt {
                u: x.u + vu * dt + self.du * (2.0 * uniform(rng) - 1.0),
                v: x.v + vv * dt + self.du * (2.0 * uniform(rng) - 1.0),
                t: x.t + dt,
            },
            kind: 1,
        }
    }

    /// `T(x → y) = p_new/|Ω| + (1 − p_new)·T_f(x → y)`.
    fn ln_density(&self, x: &Uvt, y: &Uvt) -> f64 {
        if self.local_density(x, y) > 0.0 {
            self.ln_t[1]
        } else {
            self.ln_t[0]
        }
    }

    /// Without moving objects `v = 0` everywhere: a symmetric box.
    fn is_symmetric(&self) -> bool {
        self.field.movers.is_empty()
    }

    fn kinds(&self) -> Kinds {
        Kinds::new(&["new (u,v,t)", "follow the motion"])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_field_finds_the_movers_where_the_renderer_sees_them() {
        // Where the field says a mover covers (u, v) at t, the ray hits an
        // emissive moving sphere (the default scene's movers are emissive).
        let s = Scene::default_motion_blur(192, 128);
        let f = MotionField::of(&s);
        assert_eq!(f.movers.len(), s.moving.len());
        let (mut inside, mut agree) = (0, 0);
        for k in 0..20_000 {
            let x = Uvt {
                u: 192.0 * ((k as f64 * 0.618_034) % 1.0),
                v: 128.0 * ((k as f64 * 0.754_877) % 1.0),
                t: (k as f64 * 0.569_840) % 1.0,
            };
            if f.mover_at(&x).is_some() {
                inside += 1;
                agree += (crate::render::luminance(s.radiance(x.u, x.v, x.t)) > 1.0) as u32;
            }
        }
        assert!(inside > 50, "{inside}");
        assert!(agree as f64 > 0.9 * inside as f64, "{agree} of {inside}");
    }

    #[test]
    fn the_local_density_integrates_to_one_and_covers_every_proposal() {
        // On a moving object the local part is a box sheared along the
        // velocity: ∫ T_f(x → y) dy over a bounding box of it, by uniform
        // sampling, is 1 (a missing factor 2 in dt or du reads 0.5 or 2), and
        // every local proposal lies where T_f > 0 (a wrong sign of the shear
        // puts them outside).
        let s = Scene::default_motion_blur(192, 128);
        let f = Follow::new(&s, 0.1, 4.0, 0.1);
        let mut rng = crate::rng::stream(3, 0);
        let m = f.field.movers[0];
        let (u, v, _, _) = m.at(0.4);
        let x = Uvt { u, v, t: 0.4 };
        let (vu, vv) = f.field.velocity(&x);
        assert!(vu.abs() + vv.abs() > 1.0, "x is on a moving object");
        let (hu, hv) = (vu.abs() * f.dt + f.du, vv.abs() * f.dt + f.du);
        let volume = 2.0 * hu * 2.0 * hv * 2.0 * f.dt;
        let n = 200_000;
        let mut sum = 0.0;
        for _ in 0..n {
            let y = Uvt {
                u: x.u + hu * (2.0 * uniform(&mut rng) - 1.0),
                v: x.v + hv * (2.0 * uniform(&mut rng) - 1.0),
                t: x.t + f.dt * (2.0 * uniform(&mut rng) - 1.0),
            };
            sum += f.local_density(&x, &y);
        }
        let integral = sum / n as f64 * volume;
        assert!((integral - 1.0).abs() < 0.03, "∫ T_f = {integral}");
        let mut local = 0;
        for _ in 0..1000 {
            let p = f.propose(&x, &mut rng);
            if p.kind == 1 {
                local += 1;
                assert!(f.local_density(&x, &p.state) > 0.0, "{:?}", p.state);
                assert_eq!(f.ln_density(&x, &p.state), f.ln_t[1]);
            }
        }
        assert!(local > 800, "{local} local proposals of 1000");
    }

    #[test]
    fn velocity_is_the_derivative_of_the_image_centre() {
        let s = Scene::default_motion_blur(192, 128);
        for m in MotionField::of(&s).movers {
            for t in [0.1, 0.5, 0.9] {
                let h = 1e-6;
                let (u1, v1, _, _) = m.at(t + h);
                let (u0, v0, _, _) = m.at(t - h);
                let (vu, vv) = m.velocity(t);
                assert!((vu - (u1 - u0) / (2.0 * h)).abs() < 1e-3 * (1.0 + vu.abs()));
                assert!((vv - (v1 - v0) / (2.0 * h)).abs() < 1e-3 * (1.0 + vv.abs()));
            }
        }
    }
}
