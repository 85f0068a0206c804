//! The motion-blur scene: moving primitives, one light and the radiance
//! `L(u, v, t)` along a camera ray — the image contribution function's `L`
//! (slides 38–40). Its surfaces are [`Surface`]s; an emitter here is seen
//! from either side.
//!
//! # Film coordinates
//! `(u, v)` are the film point in pixels ([`crate::render::camera`]);
//! `t ∈ [0, 1]` is the shutter time. `L = 0` outside `Ω = [0,W]×[0,H]×[0,1]`
//! (slide 38), so a mutation that leaves Ω is simply rejected (f = 0).
//!
//! # Shading (what `L` is)
//! Emission seen directly plus direct lighting of diffuse surfaces by the one
//! [`Light`] of the scene, with exactly one shadow ray per light sample.
//! Metropolis needs `f(x)` to be a *deterministic* function of the state
//! `x = (u, v, t)` (the acceptance ratio compares `f(x')` with `f(x)`; a noisy
//! `f` would be a different, noise-inflated target). So no random numbers
//! are drawn here:
//! - [`Light::Point`] (used by the default scene): one shadow ray, hard
//!   shadows; `L` is exactly a function of `(u, v, t)`.
//! - [`Light::Area`]: a parallelogram emitter sampled at the *fixed* centres of
//!   an `n × n` grid of cells (n² shadow rays, same points for every state).
//!   This is a deterministic quadrature of the soft shadow; its error is
//!   irrelevant to the experiments because the stratified reference and the
//!   Metropolis estimate integrate the very same `L`. A random light sample
//!   (or a hash of `(u, v, t)`) was rejected: it would make `L` a noise field
//!   and the Metropolis chain would concentrate on lucky light samples.
//!
//! Emitters are seen directly (from either side) but do not light
//! other surfaces; they do cast shadows. Rays that hit nothing get the
//! scene's `background` (black in every built-in scene).
//!
//! # Motion
//! Static primitives live in `Scene::objects`; moving ones in
//! `Scene::moving`, each with a [`Motion`]: a rigid transform of the shutter
//! time — optional rotation by `angle·t` about an axis through `pivot`,
//! followed by translation `translation·t`. A moving primitive is intersected
//! by carrying the ray into its object space at time `t` (a rigid transform
//! keeps the ray parameter). A static scene has an empty `moving` list, so
//! `radiance` ignores `t` and pays nothing for it.

use super::camera::Camera;
use super::geometry::{Intersect, Quad, Ray, Shape, Sphere, Vec3, luminance};
use super::quad_scene::Surface;

/// Ray-tracing epsilon for secondary rays (scene units ~1).
const EPS: f64 = 1e-7;

/// A static primitive.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Object {
    pub shape: Shape,
    pub surface: Surface,
}

impl Object {
    pub fn new(shape: impl Into<Shape>, surface: Surface) -> Object {
        Object {
            shape: shape.into(),
            surface,
        }
    }
}

impl Intersect for Object {
    #[inline(always)]
    fn intersect(&self, ray: &Ray, t_min: f64, t_max: f64) -> Option<f64> {
        self.shape.intersect(ray, t_min, t_max)
    }
}

/// Rotation by `angle·t` radians (right-handed) about the unit `axis`
/// through `pivot` (world coordinates at t = 0).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rotation {
    pub axis: Vec3,
    pub pivot: Vec3,
    pub angle: f64,
}

/// Rigid motion over the shutter: at time `t` a point `p` of the object (as
/// placed at t = 0) is at `R(angle·t)(p − pivot) + pivot + translation·t`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Motion {
    /// Displacement over the whole shutter, t = 0 → 1.
    pub translation: Vec3,
    pub rotation: Option<Rotation>,
}

impl Motion {
    /// Linear translation by `displacement` over the shutter.
    pub fn linear(displacement: Vec3) -> Motion {
        Motion {
            translation: displacement,
            rotation: None,
        }
    }
    /// Carry a world ray into object space at time `t`; also returns the
    /// rotation (cos, sin) to bring normals back (identity when none).
    #[inline(always)]
    fn object_ray(&self, ray: &Ray, t: f64) -> (Ray, f64, f64) {
        let o = ray.o - self.translation * t;
        match self.rotation {
            None => (Ray::new(o, ray.d), 1.0, 0.0),
            Some(r) => {
                let (sin, cos) = (r.angle * t).sin_cos();
                // Inverse rotation: angle −θ.
                let o = (o - r.pivot).rotated(r.axis, cos, -sin) + r.pivot;
                let d = ray.d.rotated(r.axis, cos, -sin);
                (Ray::new(o, d), cos, sin)
            }
        }
    }
}

/// A primitive moving during the shutter.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MovingObject {
    /// The primitive as placed at t = 0.
    pub object: Object,
    pub motion: Motion,
}

impl MovingObject {
    /// Nearest hit at shutter time `t`.
    #[inline(always)]
    pub fn intersect_at(&self, ray: &Ray, time: f64, t_min: f64, t_max: f64) -> Option<f64> {
        let (r, _, _) = self.motion.object_ray(ray, time);
        self.object.shape.intersect(&r, t_min, t_max)
    }
    /// Unit world normal at ray parameter `s` of a hit at time `time`.
    #[inline(always)]
    fn normal_at(&self, ray: &Ray, time: f64, s: f64) -> Vec3 {
        let (r, cos, sin) = self.motion.object_ray(ray, time);
        let n = self.object.shape.normal(r.at(s));
        match self.motion.rotation {
            None => n,
            Some(rot) => n.rotated(rot.axis, cos, sin),
        }
    }
    /// Where the primitive's reference point (sphere centre, quad origin) is
    /// at time `t`.
    pub fn position_at(&self, t: f64) -> Vec3 {
        let p = match self.object.shape {
            Shape::Sphere(s) => s.center,
            Shape::Quad(q) => q.origin,
        };
        let p = match self.motion.rotation {
            None => p,
            Some(r) => {
                let (sin, cos) = (r.angle * t).sin_cos();
                (p - r.pivot).rotated(r.axis, cos, sin) + r.pivot
            }
        };
        p + self.motion.translation * t
    }
}

/// The scene's light for direct illumination.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Light {
    /// No light: diffuse surfaces are black.
    None,
    /// Isotropic point light of radiant intensity `intensity` (W/sr per
    /// channel): irradiance `I cosθ / d²`.
    Point { position: Vec3, intensity: Vec3 },
    /// One-sided parallelogram emitter of radiance `radiance` on the side of
    /// `quad.normal()`, sampled at the centres of a fixed
    /// `samples_per_axis²` grid (deterministic; see the module docs).
    /// It is not visible to camera rays — add an emissive `Object` with the
    /// same quad for that (shadow rays stop just short of the light point).
    Area {
        quad: Quad,
        radiance: Vec3,
        samples_per_axis: u32,
    },
}

/// Camera, primitives and light.
#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    pub camera: Camera,
    /// Static primitives (ignore time).
    pub objects: Vec<Object>,
    /// Moving primitives (evaluated at the sample's time).
    pub moving: Vec<MovingObject>,
    pub light: Light,
    /// Radiance of rays that hit nothing.
    pub background: Vec3,
}

/// Which primitive a camera ray hit.
#[derive(Clone, Copy)]
enum Hit {
    Static(usize),
    Moving(usize),
}

impl Scene {
    /// An empty scene (black background, no light) seen by `camera`.
    pub fn new(camera: Camera) -> Scene {
        Scene {
            camera,
            objects: Vec::new(),
            moving: Vec::new(),
            light: Light::None,
            background: Vec3::ZERO,
        }
    }
    pub fn width(&self) -> usize {
        self.camera.width()
    }
    pub fn height(&self) -> usize {
        self.camera.height()
    }
    /// True when nothing moves: `L` does not depend on `t`.
    pub fn is_static(&self) -> bool {
        self.moving.is_empty()
    }

    /// Radiance `L(u, v, t)` along the camera ray through film point `(u, v)`
    /// at shutter time `t`; zero outside Ω. Deterministic, allocation-free.
    #[inline]
    pub fn radiance(&self, u: f64, v: f64, t: f64) -> Vec3 {
        // Also rejects NaN coordinates.
        let inside = (0.0..=self.camera.width() as f64).contains(&u)
            && (0.0..=self.camera.height() as f64).contains(&v)
            && (0.0..=1.0).contains(&t);
        if !inside {
            return Vec3::ZERO;
        }
        let ray = self.camera.ray(u, v);
        let mut t_best = f64::INFINITY;
        let mut hit = None;
        for (i, o) in self.objects.iter().enumerate() {
            if let Some(s) = o.shape.intersect(&ray, 0.0, t_best) {
                t_best = s;
                hit = Some(Hit::Static(i));
            }
        }
        for (i, m) in self.moving.iter().enumerate() {
            if let Some(s) = m.intersect_at(&ray, t, 0.0, t_best) {
                t_best = s;
                hit = Some(Hit::Moving(i));
            }
        }
        let (albedo, normal) = match hit {
            None => return self.background,
            Some(Hit::Static(i)) => {
                let o = &self.objects[i];
                match o.surface {
                    Surface::Emitter { radiance } => return radiance,
                    Surface::Diffuse { albedo } => (albedo, o.shape.normal(ray.at(t_best))),
                }
            }
            Some(Hit::Moving(i)) => {
                let m = &self.moving[i];
                match m.object.surface {
                    Surface::Emitter { radiance } => return radiance,
                    Surface::Diffuse { albedo } => (albedo, m.normal_at(&ray, t, t_best)),
                }
            }
        };
        let p = ray.at(t_best);
        // Face the normal towards the viewer.
        let n = if normal.dot(ray.d) > 0.0 {
            -normal
        } else {
            normal
        };
        albedo * (1.0 / std::f64::consts::PI) * self.irradiance(p, n, t)
    }

    /// Luminance of [`Scene::radiance`] — the scalar target `f(x)` of the
    /// image experiments.
    #[inline]
    pub fn luminance(&self, u: f64, v: f64, t: f64) -> f64 {
        luminance(self.radiance(u, v, t))
    }

    /// Irradiance at `p` (unit normal `n` facing the viewer) from the light.
    #[inline(always)]
    fn irradiance(&self, p: Vec3, n: Vec3, t: f64) -> Vec3 {
        match self.light {
            Light::None => Vec3::ZERO,
            Light::Point {
                position,
                intensity,
            } => {
                let wi = position - p; // unnormalised
                let ndotw = n.dot(wi);
                if ndotw <= 0.0 || !self.visible(p, wi, t) {
                    return Vec3::ZERO;
                }
                let d2 = wi.length_squared();
                // I · cosθ / d² with cosθ = n·wi / |wi|.
                intensity * (ndotw / (d2 * d2.sqrt()))
            }
            Light::Area {
                quad,
                radiance,
                samples_per_axis,
            } => {
                let k = samples_per_axis.max(1);
                let nl = quad.normal();
                let da = quad.area() / (k * k) as f64;
                let mut e = 0.0;
                for i in 0..k {
                    for j in 0..k {
                        let a = (i as f64 + 0.5) / k as f64;
                        let b = (j as f64 + 0.5) / k as f64;
                        let wi = quad.point(a, b) - p;
                        let ndotw = n.dot(wi);
                        let ldotw = -nl.dot(wi); // emitter faces p when > 0
                        if ndotw <= 0.0 || ldotw <= 0.0 || !self.visible(p, wi, t) {
                            continue;
                        }
                        let d2 = wi.length_squared();
                        // cosθ cosθ' dA / d² = (n·wi)(−nl·wi) dA / d⁴.
                        e += ndotw * ldotw / (d2 * d2) * da;
                    }
                }
                radiance * e
            }
        }
    }

    /// Whether the segment `p → p + wi` is unoccluded at time `t`.
    #[inline(always)]
    fn visible(&self, p: Vec3, wi: Vec3, t: f64) -> bool {
        let ray = Ray::new(p, wi);
        let t_max = 1.0 - EPS;
        !self
            .objects
            .iter()
            .any(|o| o.shape.intersect(&ray, EPS, t_max).is_some())
            && !self
                .moving
                .iter()
                .any(|m| m.intersect_at(&ray, t, EPS, t_max).is_some())
    }
}

/// The built-in scenes.
impl Scene {
    /// The motion-blur scene of slides 38–45: a mostly black frame with five
    /// small, very bright emissive balls moving during the shutter at
    /// different speeds and in different directions — a fast one across the
    /// top, a diagonal one, one rising, one coming towards the camera, a slow
    /// one — leaving streaks from about twice a ball's width to most of the
    /// frame (where Metropolis concentrates its samples), above a dim diffuse
    /// floor lit weakly by one point light, with the balls' blurred shadows on
    /// it (the dim region, where Metropolis should not win). Nothing else:
    /// one quad, five spheres, one light.
    ///
    /// Camera: eye (0, 1.2, −6) looking at (0, 0.6, 0) (+z), y up, vertical
    /// FOV 30°, so world +x appears on the film's left; 3:2 films show the
    /// framing it was made for. Floor: y = 0, x ∈ [−4, 4], z ∈ [−3, 6],
    /// albedo 0.5, radiance ≈ 0.01–0.05. Point light (1, 4, −1), intensity 5.
    /// Balls: radius 0.09–0.12 (≈ 10 px at 576×384), luminance ≈ 16–23.
    pub fn default_motion_blur(width: usize, height: usize) -> Scene {
        let camera = Camera::look_at(
            Vec3::new(0.0, 1.2, -6.0),
            Vec3::new(0.0, 0.6, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
            30.0,
            width,
            height,
        );
        let mut scene = Scene::new(camera);
        scene.objects.push(Object::new(
            Quad::rect_xz(-4.0, 4.0, -3.0, 6.0, 0.0),
            Surface::Diffuse {
                albedo: Vec3::splat(0.5),
            },
        ));
        let ball = |c: Vec3, r: f64, rad: Vec3, disp: Vec3| MovingObject {
            object: Object::new(Sphere::new(c, r), Surface::Emitter { radiance: rad }),
            motion: Motion::linear(disp),
        };
        // Fast, across the top, right to left on the film.
        scene.moving.push(ball(
            Vec3::new(-2.3, 1.65, 0.5),
            0.1,
            Vec3::new(40.0, 20.0, 6.0),
            Vec3::new(4.4, 0.0, 0.0),
        ));
        // Diagonal, falling from the top left.
        scene.moving.push(ball(
            Vec3::new(1.9, 1.9, 0.0),
            0.12,
            Vec3::new(6.0, 18.0, 36.0),
            Vec3::new(-2.6, -1.1, 0.0),
        ));
        // Rising from the lower middle.
        scene.moving.push(ball(
            Vec3::new(-0.2, 0.2, -1.5),
            0.09,
            Vec3::new(45.0, 8.0, 6.0),
            Vec3::new(-1.5, 0.8, 0.0),
        ));
        // Coming towards the camera.
        scene.moving.push(ball(
            Vec3::new(0.8, 0.8, 3.5),
            0.11,
            Vec3::new(6.0, 24.0, 8.0),
            Vec3::new(0.5, 0.15, -3.5),
        ));
        // Slow: a ball smeared over about twice its width.
        scene.moving.push(ball(
            Vec3::new(-1.3, 0.45, -2.0),
            0.1,
            Vec3::new(20.0, 20.0, 19.0),
            Vec3::new(0.25, 0.0, 0.0),
        ));
        scene.light = Light::Point {
            position: Vec3::new(1.0, 4.0, -1.0),
            intensity: Vec3::splat(5.0),
        };
        scene
    }

    /// [`Scene::default_motion_blur`] at 16×12, for tests.
    pub fn tiny() -> Scene {
        Scene::default_motion_blur(16, 12)
    }

    /// The default scene's geometry, all primitives diffuse and no light: an
    /// all-zero image (moving primitives included, so the time path runs).
    pub fn black(width: usize, height: usize) -> Scene {
        let mut s = Scene::default_motion_blur(width, height);
        s.light = Light::None;
        for m in &mut s.moving {
            m.object.surface = Surface::Diffuse {
                albedo: Vec3::splat(0.8),
            };
        }
        s
    }

    /// A static black scene with one tiny (diameter ≈ 0.3 px), very bright
    /// (radiance 1e4) emissive sphere centred in pixel (W/2, H/2): almost all
    /// of `∫L` sits inside one pixel. For stability tests.
    pub fn single_bright_pixel(width: usize, height: usize) -> Scene {
        let camera = Camera::look_at(
            Vec3::ZERO,
            Vec3::new(0.0, 0.0, 1.0),
            Vec3::new(0.0, 1.0, 0.0),
            30.0,
            width,
            height,
        );
        let (cu, cv) = ((width / 2) as f64 + 0.5, (height / 2) as f64 + 0.5);
        let dir = camera.ray(cu, cv).d;
        let dist = 10.0;
        let center = camera.origin() + dir * (dist / dir.length());
        // Film extent of one pixel at distance `dist`.
        let pixel = camera.pixel_size() * dist;
        let mut s = Scene::new(camera);
        s.objects.push(Object::new(
            Sphere::new(center, 0.15 * pixel),
            Surface::Emitter {
                radiance: Vec3::splat(1e4),
            },
        ));
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn project_inverts_the_camera_ray() {
        let s = Scene::default_motion_blur(96, 64);
        for (u, v, depth) in [(10.5, 20.25, 3.0), (90.0, 1.0, 7.5), (48.0, 32.0, 1.0)] {
            let r = s.camera.ray(u, v);
            let (pu, pv, ps) = s.camera.project(r.o + r.d * depth).unwrap();
            assert!((pu - u).abs() < 1e-9 && (pv - v).abs() < 1e-9 && (ps - depth).abs() < 1e-9);
        }
        let behind = s.camera.origin() - Vec3::new(0.0, 0.0, 1.0);
        assert!(s.camera.project(behind).is_none());
    }

    #[test]
    fn static_scene_radiance_ignores_time() {
        let mut s = Scene::tiny();
        s.moving.clear();
        assert!(s.is_static());
        let mut nonzero = 0;
        for j in 0..12 {
            for i in 0..16 {
                let (u, v) = (i as f64 + 0.37, j as f64 + 0.61);
                let l0 = s.radiance(u, v, 0.0);
                assert_eq!(l0, s.radiance(u, v, 0.5));
                assert_eq!(l0, s.radiance(u, v, 1.0));
                nonzero += (luminance(l0) > 0.0) as usize;
            }
        }
        assert!(nonzero > 50, "the floor should be lit: {nonzero}");
    }

    #[test]
    fn motion_moves_an_object() {
        let s = Scene::default_motion_blur(192, 128);
        // Find where the first ball is at t = 0 and t = 1 by scanning a row.
        let m = s.moving[0];
        let bright = |t: f64| -> Vec<usize> {
            (0..192 * 128)
                .filter(|k| {
                    let (i, j) = (k % 192, k / 192);
                    s.radiance(i as f64 + 0.5, j as f64 + 0.5, t) == m.object.emitted()
                })
                .collect()
        };
        let at0 = bright(0.0);
        let at1 = bright(1.0);
        assert!(!at0.is_empty() && !at1.is_empty());
        // A pixel covered at t = 0 is not covered at t = 1.
        let k = at0[0];
        let (u, v) = ((k % 192) as f64 + 0.5, (k / 192) as f64 + 0.5);
        assert_ne!(s.radiance(u, v, 0.0), s.radiance(u, v, 1.0));
        assert!(at0.iter().all(|k| !at1.contains(k)));
        // The covered pixels moved far along u (world +x is film −u: the
        // camera looks along +z with y up).
        let mean_u = |v: &[usize]| v.iter().map(|k| (k % 192) as f64).sum::<f64>() / v.len() as f64;
        assert!((mean_u(&at0) - mean_u(&at1)).abs() > 60.0);
        assert!(
            (m.position_at(1.0) - m.position_at(0.0) - Vec3::new(4.4, 0.0, 0.0)).length() < 1e-12
        );
    }

    #[test]
    fn rotation_motion_turns_a_quad() {
        // A thin vertical card rotating a quarter turn about y: seen edge-on
        // at t = 1 (miss), face-on at t = 0 (hit).
        let cam = Camera::look_at(
            Vec3::new(0.0, 0.0, -5.0),
            Vec3::ZERO,
            Vec3::new(0.0, 1.0, 0.0),
            40.0,
            32,
            32,
        );
        let mut s = Scene::new(cam);
        s.moving.push(MovingObject {
            object: Object::new(
                Quad::rect_xy(-0.3, 0.3, -1.0, 1.0, 0.0),
                Surface::Emitter {
                    radiance: Vec3::splat(1.0),
                },
            ),
            motion: Motion {
                translation: Vec3::ZERO,
                rotation: Some(Rotation {
                    axis: Vec3::new(0.0, 1.0, 0.0),
                    pivot: Vec3::ZERO,
                    angle: std::f64::consts::FRAC_PI_2,
                }),
            },
        });
        // Half a pixel off centre: at t = 1 the card lies in the plane x = 0,
        // which this ray crosses only at the eye.
        assert_eq!(s.radiance(16.5, 16.0, 0.0), Vec3::splat(1.0));
        assert_eq!(s.radiance(16.5, 16.0, 1.0), Vec3::ZERO);
        // Its edge at t = 0 (x = ±0.3 → ±2.6 px) has turned away at t = ½
        // (x = ±0.3 cos 45°).
        assert_eq!(s.radiance(16.0 + 2.4, 16.0, 0.0), Vec3::splat(1.0));
        assert_eq!(s.radiance(16.0 + 2.4, 16.0, 0.5), Vec3::ZERO);
        assert_eq!(s.radiance(16.0 - 1.5, 16.0, 0.5), Vec3::splat(1.0));
    }

    #[test]
    fn radiance_is_zero_outside_omega_and_finite_inside() {
        let s = Scene::tiny();
        assert_eq!(s.radiance(-0.1, 5.0, 0.5), Vec3::ZERO);
        assert_eq!(s.radiance(16.1, 5.0, 0.5), Vec3::ZERO);
        assert_eq!(s.radiance(5.0, 12.1, 0.5), Vec3::ZERO);
        assert_eq!(s.radiance(5.0, 5.0, 1.1), Vec3::ZERO);
        assert_eq!(s.radiance(f64::NAN, 5.0, 0.5), Vec3::ZERO);
        for k in 0..1000 {
            let x = (k as f64 * 0.618_034) % 1.0;
            let y = (k as f64 * 0.754_877) % 1.0;
            let z = (k as f64 * 0.569_840) % 1.0;
            let l = s.radiance(16.0 * x, 12.0 * y, z);
            assert!(
                l.to_array().iter().all(|c| c.is_finite() && *c >= 0.0),
                "{l:?}"
            );
        }
    }

    #[test]
    fn area_light_matches_point_light_far_away() {
        // A small area light far above a floor ≈ a point light of intensity
        // L·A (cosine-weighted straight down).
        let cam = Camera::look_at(
            Vec3::new(0.0, 1.0, -1.0),
            Vec3::ZERO,
            Vec3::new(0.0, 1.0, 0.0),
            30.0,
            8,
            8,
        );
        let mut s = Scene::new(cam);
        s.objects.push(Object::new(
            Quad::rect_xz(-5.0, 5.0, -5.0, 5.0, 0.0),
            Surface::Diffuse {
                albedo: Vec3::splat(1.0),
            },
        ));
        // Light faces down: rect_xz faces +y, so flip its edges.
        let q = Quad::new(
            Vec3::new(-0.05, 20.0, -0.05),
            Vec3::new(0.1, 0.0, 0.0),
            Vec3::new(0.0, 0.0, 0.1),
        );
        assert!(q.normal().y < 0.0);
        s.light = Light::Area {
            quad: q,
            radiance: Vec3::splat(100.0),
            samples_per_axis: 2,
        };
        let la = s.luminance(4.0, 4.0, 0.0);
        s.light = Light::Point {
            position: Vec3::new(0.0, 20.0, 0.0),
            intensity: Vec3::splat(100.0 * 0.01),
        };
        let lp = s.luminance(4.0, 4.0, 0.0);
        assert!(la > 0.0 && ((la - lp) / lp).abs() < 0.01, "{la} vs {lp}");
    }

    #[test]
    fn shadows_and_black_scene() {
        let b = Scene::black(16, 12);
        for j in 0..12 {
            for i in 0..16 {
                assert_eq!(b.radiance(i as f64 + 0.5, j as f64 + 0.5, 0.3), Vec3::ZERO);
            }
        }
        // The floor right under the light is lit; a point on the floor
        // behind a moving ball (as seen from the light) is in shadow while
        // the ball is there, and lit once it has moved on.
        let s = Scene::default_motion_blur(192, 128);
        let Light::Point { position, .. } = s.light else {
            panic!()
        };
        let Shape::Sphere(ball) = s.moving[0].object.shape else {
            panic!()
        };
        let dir = ball.center - position;
        let shadow_pt = position + dir * (position.y / (position.y - ball.center.y));
        assert!(shadow_pt.y.abs() < 1e-12);
        assert!(!s.visible(shadow_pt, position - shadow_pt, 0.0));
        assert!(s.visible(shadow_pt, position - shadow_pt, 1.0));
        assert!(s.visible(
            Vec3::new(-1.0, 0.0, 0.0),
            position - Vec3::new(-1.0, 0.0, 0.0),
            0.0
        ));
    }

    #[test]
    fn single_bright_pixel_is_in_the_middle_pixel() {
        let s = Scene::single_bright_pixel(16, 12);
        assert!(s.luminance(8.5, 6.5, 0.0) > 1e3);
        assert_eq!(s.luminance(8.1, 6.5, 0.0), 0.0);
        assert_eq!(s.luminance(7.5, 6.5, 0.0), 0.0);
        assert_eq!(s.luminance(8.5, 5.5, 0.0), 0.0);
    }

    impl Object {
        fn emitted(&self) -> Vec3 {
            match self.surface {
                Surface::Emitter { radiance } => radiance,
                _ => Vec3::splat(f64::NAN),
            }
        }
    }
}
