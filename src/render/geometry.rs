//! Vectors, rays and the two primitives of the workbench scenes: spheres and
//! parallelograms ("quads": rect lights, walls, floors, openings).
//!
//! Conventions
//! - A ray is `o + s·d` for `s` in the *open* interval `(t_min, t_max)`; `d`
//!   need not be unit length (the parameter `s` is then in units of `|d|`).
//! - Intersections are two-sided (a quad is hit from either side; a sphere is
//!   hit from outside or inside) and return the nearest parameter in range.
//! - Everything is `#[inline]`, allocation-free and statically dispatched:
//!   scenes hold a handful of primitives, so a linear scan ([`closest_hit`],
//!   [`occluded`]) beats any acceleration structure.

use std::ops::{Add, AddAssign, Div, Index, Mul, MulAssign, Neg, Sub, SubAssign};

/// A 3-vector of `f64`: points, directions, and the one colour type (linear
/// RGB radiance, albedo, flux; `x, y, z` = R, G, B). Serialised as
/// `[x, y, z]`.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(from = "[f64; 3]", into = "[f64; 3]")]
pub struct Vec3 {
    pub x: f64,
    pub y: f64,
    pub z: f64,
}

impl Vec3 {
    pub const ZERO: Vec3 = Vec3::new(0.0, 0.0, 0.0);

    #[inline(always)]
    pub const fn new(x: f64, y: f64, z: f64) -> Vec3 {
        Vec3 { x, y, z }
    }
    #[inline(always)]
    pub const fn splat(a: f64) -> Vec3 {
        Vec3::new(a, a, a)
    }
    #[inline(always)]
    pub const fn from_array(a: [f64; 3]) -> Vec3 {
        Vec3::new(a[0], a[1], a[2])
    }
    #[inline(always)]
    pub const fn to_array(self) -> [f64; 3] {
        [self.x, self.y, self.z]
    }
    #[inline(always)]
    pub fn dot(self, o: Vec3) -> f64 {
        self.x * o.x + self.y * o.y + self.z * o.z
    }
    #[inline(always)]
    pub fn cross(self, o: Vec3) -> Vec3 {
        Vec3::new(
            self.y * o.z - self.z * o.y,
            self.z * o.x - self.x * o.z,
            self.x * o.y - self.y * o.x,
        )
    }
    #[inline(always)]
    pub fn length_squared(self) -> f64 {
        self.dot(self)
    }
    #[inline(always)]
    pub fn length(self) -> f64 {
        self.length_squared().sqrt()
    }
    /// `self / |self|` (NaN for the zero vector).
    #[inline(always)]
    pub fn normalized(self) -> Vec3 {
        self * (1.0 / self.length())
    }
    #[inline(always)]
    pub fn max_component(self) -> f64 {
        self.x.max(self.y).max(self.z)
    }
    #[inline(always)]
    pub fn is_finite(self) -> bool {
        self.x.is_finite() && self.y.is_finite() && self.z.is_finite()
    }
    /// Rotation of `self` by `angle` (radians, right-handed) about the unit
    /// `axis`, given `cos`/`sin` of the angle (Rodrigues' formula).
    #[inline(always)]
    pub fn rotated(self, axis: Vec3, cos: f64, sin: f64) -> Vec3 {
        self * cos + axis.cross(self) * sin + axis * (axis.dot(self) * (1.0 - cos))
    }
}

impl From<[f64; 3]> for Vec3 {
    #[inline(always)]
    fn from(a: [f64; 3]) -> Vec3 {
        Vec3::from_array(a)
    }
}

impl From<Vec3> for [f64; 3] {
    #[inline(always)]
    fn from(v: Vec3) -> [f64; 3] {
        v.to_array()
    }
}

/// Component `i` (0: x or R, 1: y or G, 2: z or B).
impl Index<usize> for Vec3 {
    type Output = f64;
    #[inline(always)]
    fn index(&self, i: usize) -> &f64 {
        match i {
            0 => &self.x,
            1 => &self.y,
            2 => &self.z,
            _ => panic!("Vec3 index {i} out of range"),
        }
    }
}

/// Rec. 709 / sRGB luminance `0.2126 R + 0.7152 G + 0.0722 B` of a colour.
#[inline(always)]
pub fn luminance(c: Vec3) -> f64 {
    0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z
}

impl Add for Vec3 {
    type Output = Vec3;
    #[inline(always)]
    fn add(self, o: Vec3) -> Vec3 {
        Vec3::new(self.x + o.x, self.y + o.y, self.z + o.z)
    }
}
impl Sub for Vec3 {
    type Output = Vec3;
    #[inline(always)]
    fn sub(self, o: Vec3) -> Vec3 {
        Vec3::new(self.x - o.x, self.y - o.y, self.z - o.z)
    }
}
impl Neg for Vec3 {
    type Output = Vec3;
    #[inline(always)]
    fn neg(self) -> Vec3 {
        Vec3::new(-self.x, -self.y, -self.z)
    }
}
impl Mul<f64> for Vec3 {
    type Output = Vec3;
    #[inline(always)]
    fn mul(self, k: f64) -> Vec3 {
        Vec3::new(self.x * k, self.y * k, self.z * k)
    }
}
impl Mul<Vec3> for f64 {
    type Output = Vec3;
    #[inline(always)]
    fn mul(self, v: Vec3) -> Vec3 {
        v * self
    }
}
/// Component-wise product (colour × colour).
impl Mul<Vec3> for Vec3 {
    type Output = Vec3;
    #[inline(always)]
    fn mul(self, o: Vec3) -> Vec3 {
        Vec3::new(self.x * o.x, self.y * o.y, self.z * o.z)
    }
}
impl Div<f64> for Vec3 {
    type Output = Vec3;
    #[inline(always)]
    fn div(self, k: f64) -> Vec3 {
        self * (1.0 / k)
    }
}
impl AddAssign for Vec3 {
    #[inline(always)]
    fn add_assign(&mut self, o: Vec3) {
        *self = *self + o;
    }
}
impl SubAssign for Vec3 {
    #[inline(always)]
    fn sub_assign(&mut self, o: Vec3) {
        *self = *self - o;
    }
}
impl MulAssign<f64> for Vec3 {
    #[inline(always)]
    fn mul_assign(&mut self, k: f64) {
        *self = *self * k;
    }
}

/// The ray `o + s·d`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    pub o: Vec3,
    pub d: Vec3,
}

impl Ray {
    #[inline(always)]
    pub const fn new(o: Vec3, d: Vec3) -> Ray {
        Ray { o, d }
    }
    #[inline(always)]
    pub fn at(&self, s: f64) -> Vec3 {
        self.o + self.d * s
    }
}

/// Anything a ray can hit: returns the nearest parameter in `(t_min, t_max)`.
pub trait Intersect {
    fn intersect(&self, ray: &Ray, t_min: f64, t_max: f64) -> Option<f64>;
}

/// A sphere.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sphere {
    pub center: Vec3,
    pub radius: f64,
}

impl Sphere {
    pub const fn new(center: Vec3, radius: f64) -> Sphere {
        Sphere { center, radius }
    }
    /// Outward unit normal at a point `p` on the surface.
    #[inline(always)]
    pub fn normal(&self, p: Vec3) -> Vec3 {
        (p - self.center) * (1.0 / self.radius)
    }
}

impl Intersect for Sphere {
    /// Nearest root of `|o + s d - c|² = r²` in `(t_min, t_max)`: the near
    /// root from outside, the far root from inside; a tangent ray (zero
    /// discriminant) hits at the tangent point.
    #[inline(always)]
    fn intersect(&self, ray: &Ray, t_min: f64, t_max: f64) -> Option<f64> {
        let oc = ray.o - self.center;
        let a = ray.d.length_squared();
        let half_b = oc.dot(ray.d);
        let c = oc.length_squared() - self.radius * self.radius;
        let disc = half_b * half_b - a * c;
        if disc < 0.0 {
            return None;
        }
        let sq = disc.sqrt();
        let inv_a = 1.0 / a;
        let near = (-half_b - sq) * inv_a;
        if near > t_min && near < t_max {
            return Some(near);
        }
        let far = (-half_b + sq) * inv_a;
        if far > t_min && far < t_max {
            return Some(far);
        }
        None
    }
}

/// A parallelogram `origin + a·edge_u + b·edge_v`, `(a, b) ∈ [0,1]²`.
///
/// Rectangles (axis-aligned or not) are the case `edge_u ⊥ edge_v`. The
/// geometric normal `normal()` is `edge_u × edge_v` normalised (its side
/// matters only to one-sided emitters; intersection is two-sided).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Quad {
    pub origin: Vec3,
    pub edge_u: Vec3,
    pub edge_v: Vec3,
    /// `edge_u × edge_v` (not normalised).
    n: Vec3,
    /// `n / (n·n)`, for the in-plane coordinates.
    w: Vec3,
}

/// Where a ray meets a quad: parameter `t` and in-quad coordinates `(a, b)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct QuadHit {
    pub t: f64,
    pub a: f64,
    pub b: f64,
}

impl Quad {
    /// The parallelogram spanned by `edge_u`, `edge_v` at `origin`.
    /// Panics on a degenerate (zero-area) parallelogram.
    pub fn new(origin: Vec3, edge_u: Vec3, edge_v: Vec3) -> Quad {
        let n = edge_u.cross(edge_v);
        let nn = n.length_squared();
        assert!(
            nn > 0.0 && nn.is_finite(),
            "degenerate quad: {edge_u:?} × {edge_v:?}"
        );
        Quad {
            origin,
            edge_u,
            edge_v,
            n,
            w: n / nn,
        }
    }
    /// Axis-aligned rectangle `[x0,x1] × {y} × [z0,z1]` (floor, ceiling);
    /// normal +y when `x0 < x1`, `z0 < z1`.
    pub fn rect_xz(x0: f64, x1: f64, z0: f64, z1: f64, y: f64) -> Quad {
        Quad::new(
            Vec3::new(x0, y, z0),
            Vec3::new(0.0, 0.0, z1 - z0),
            Vec3::new(x1 - x0, 0.0, 0.0),
        )
    }
    /// Axis-aligned rectangle `[x0,x1] × [y0,y1] × {z}`; normal −z when
    /// `x0 < x1`, `y0 < y1` (facing a camera on the −z side).
    pub fn rect_xy(x0: f64, x1: f64, y0: f64, y1: f64, z: f64) -> Quad {
        Quad::new(
            Vec3::new(x0, y0, z),
            Vec3::new(0.0, y1 - y0, 0.0),
            Vec3::new(x1 - x0, 0.0, 0.0),
        )
    }
    /// Axis-aligned rectangle `{x} × [y0,y1] × [z0,z1]`; normal +x when
    /// `y0 < y1`, `z0 < z1`.
    pub fn rect_yz(y0: f64, y1: f64, z0: f64, z1: f64, x: f64) -> Quad {
        Quad::new(
            Vec3::new(x, y0, z0),
            Vec3::new(0.0, y1 - y0, 0.0),
            Vec3::new(0.0, 0.0, z1 - z0),
        )
    }
    /// Unit normal `edge_u × edge_v / |…|`.
    #[inline(always)]
    pub fn normal(&self) -> Vec3 {
        self.n.normalized()
    }
    #[inline(always)]
    pub fn area(&self) -> f64 {
        self.n.length()
    }
    /// The point with in-quad coordinates `(a, b)`.
    #[inline(always)]
    pub fn point(&self, a: f64, b: f64) -> Vec3 {
        self.origin + self.edge_u * a + self.edge_v * b
    }
    /// Intersection with in-quad coordinates. A ray parallel to the plane
    /// (including one lying in it) misses; edges are inclusive.
    #[inline(always)]
    pub fn intersect_uv(&self, ray: &Ray, t_min: f64, t_max: f64) -> Option<QuadHit> {
        let denom = self.n.dot(ray.d);
        if denom == 0.0 {
            return None;
        }
        let t = self.n.dot(self.origin - ray.o) / denom;
        // Written so that a NaN `t` fails too.
        if !(t > t_min && t < t_max) {
            return None;
        }
        let rel = ray.at(t) - self.origin;
        let a = self.w.dot(rel.cross(self.edge_v));
        let b = self.w.dot(self.edge_u.cross(rel));
        if (0.0..=1.0).contains(&a) && (0.0..=1.0).contains(&b) {
            Some(QuadHit { t, a, b })
        } else {
            None
        }
    }
}

impl Intersect for Quad {
    #[inline(always)]
    fn intersect(&self, ray: &Ray, t_min: f64, t_max: f64) -> Option<f64> {
        self.intersect_uv(ray, t_min, t_max).map(|h| h.t)
    }
}

/// A sphere or a quad (an enum, so a list of shapes is matched, not
/// dynamically dispatched).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Shape {
    Sphere(Sphere),
    Quad(Quad),
}

impl Shape {
    /// Unit geometric normal at a surface point `p` (outward for a sphere,
    /// `normal()` for a quad); not flipped towards the viewer.
    #[inline(always)]
    pub fn normal(&self, p: Vec3) -> Vec3 {
        match self {
            Shape::Sphere(s) => s.normal(p),
            Shape::Quad(q) => q.normal(),
        }
    }
}

impl Intersect for Shape {
    #[inline(always)]
    fn intersect(&self, ray: &Ray, t_min: f64, t_max: f64) -> Option<f64> {
        match self {
            Shape::Sphere(s) => s.intersect(ray, t_min, t_max),
            Shape::Quad(q) => q.intersect(ray, t_min, t_max),
        }
    }
}

impl From<Sphere> for Shape {
    fn from(s: Sphere) -> Shape {
        Shape::Sphere(s)
    }
}
impl From<Quad> for Shape {
    fn from(q: Quad) -> Shape {
        Shape::Quad(q)
    }
}

/// Nearest hit over a small list: `(index, t)` of the primitive hit first in
/// `(t_min, t_max)`, or `None`. Ties go to the lower index.
#[inline]
pub fn closest_hit<P: Intersect>(
    prims: &[P],
    ray: &Ray,
    t_min: f64,
    t_max: f64,
) -> Option<(usize, f64)> {
    let mut best = None;
    let mut t_best = t_max;
    for (i, p) in prims.iter().enumerate() {
        if let Some(t) = p.intersect(ray, t_min, t_best) {
            t_best = t;
            best = Some((i, t));
        }
    }
    best
}

/// Whether any primitive of the list is hit in `(t_min, t_max)` (shadow rays).
#[inline]
pub fn occluded<P: Intersect>(prims: &[P], ray: &Ray, t_min: f64, t_max: f64) -> bool {
    prims
        .iter()
        .any(|p| p.intersect(ray, t_min, t_max).is_some())
}

#[cfg(test)]
mod tests {
    use super::*;

    const INF: f64 = f64::INFINITY;

    fn unit_sphere() -> Sphere {
        Sphere::new(Vec3::new(0.0, 0.0, 5.0), 1.0)
    }

    #[test]
    fn vec3_ops() {
        let a = Vec3::new(1.0, 2.0, 3.0);
        let b = Vec3::new(-2.0, 0.5, 4.0);
        assert_eq!(a + b, Vec3::new(-1.0, 2.5, 7.0));
        assert_eq!(a - b, Vec3::new(3.0, 1.5, -1.0));
        assert_eq!(a * b, Vec3::new(-2.0, 1.0, 12.0));
        assert_eq!(2.0 * a, a * 2.0);
        assert_eq!(a.dot(b), 11.0);
        let c = a.cross(b);
        assert!(c.dot(a).abs() < 1e-12 && c.dot(b).abs() < 1e-12);
        assert!((Vec3::new(3.0, 4.0, 0.0).normalized().length() - 1.0).abs() < 1e-15);
        // A quarter turn about z takes x to y.
        let r = Vec3::new(1.0, 0.0, 0.0).rotated(Vec3::new(0.0, 0.0, 1.0), 0.0, 1.0);
        assert!((r - Vec3::new(0.0, 1.0, 0.0)).length() < 1e-15);
    }

    #[test]
    fn sphere_hit_from_outside_gives_near_root() {
        let s = unit_sphere();
        let r = Ray::new(Vec3::ZERO, Vec3::new(0.0, 0.0, 1.0));
        assert_eq!(s.intersect(&r, 0.0, INF), Some(4.0));
        // Unnormalised direction: parameter scales with 1/|d|.
        let r2 = Ray::new(Vec3::ZERO, Vec3::new(0.0, 0.0, 2.0));
        assert_eq!(s.intersect(&r2, 0.0, INF), Some(2.0));
        let p = r.at(4.0);
        assert!((s.normal(p) - Vec3::new(0.0, 0.0, -1.0)).length() < 1e-15);
    }

    #[test]
    fn sphere_miss_and_behind() {
        let s = unit_sphere();
        assert_eq!(
            s.intersect(&Ray::new(Vec3::ZERO, Vec3::new(0.0, 1.0, 0.0)), 0.0, INF),
            None
        );
        // Sphere behind the ray origin.
        assert_eq!(
            s.intersect(&Ray::new(Vec3::ZERO, Vec3::new(0.0, 0.0, -1.0)), 0.0, INF),
            None
        );
    }

    #[test]
    fn sphere_from_inside_gives_far_root() {
        let s = unit_sphere();
        let r = Ray::new(Vec3::new(0.0, 0.0, 5.0), Vec3::new(1.0, 0.0, 0.0));
        assert_eq!(s.intersect(&r, 0.0, INF), Some(1.0));
    }

    #[test]
    fn sphere_grazing() {
        let s = unit_sphere();
        // Tangent at (0, 1, 5): hits exactly once.
        let tangent = Ray::new(Vec3::new(-3.0, 1.0, 5.0), Vec3::new(1.0, 0.0, 0.0));
        assert_eq!(s.intersect(&tangent, 0.0, INF), Some(3.0));
        let off = Ray::new(Vec3::new(-3.0, 1.0 + 1e-9, 5.0), Vec3::new(1.0, 0.0, 0.0));
        assert_eq!(s.intersect(&off, 0.0, INF), None);
    }

    #[test]
    fn sphere_t_range() {
        let s = unit_sphere();
        let r = Ray::new(Vec3::ZERO, Vec3::new(0.0, 0.0, 1.0));
        // Near root excluded by t_min → far root.
        assert_eq!(s.intersect(&r, 4.5, INF), Some(6.0));
        // Both roots beyond t_max.
        assert_eq!(s.intersect(&r, 0.0, 3.9), None);
        // Open interval: a root equal to t_max is excluded.
        assert_eq!(s.intersect(&r, 0.0, 4.0), None);
        assert_eq!(s.intersect(&r, 4.0, 6.0), None);
    }

    #[test]
    fn quad_hit_with_coordinates() {
        // Unit square in z = 2, x,y ∈ [0,1].
        let q = Quad::rect_xy(0.0, 1.0, 0.0, 1.0, 2.0);
        let r = Ray::new(Vec3::new(0.25, 0.75, 0.0), Vec3::new(0.0, 0.0, 1.0));
        let h = q.intersect_uv(&r, 0.0, INF).unwrap();
        assert!((h.t - 2.0).abs() < 1e-15);
        // rect_xy: edge_u along y, edge_v along x.
        assert!((h.a - 0.75).abs() < 1e-15 && (h.b - 0.25).abs() < 1e-15);
        assert!((q.point(h.a, h.b) - r.at(h.t)).length() < 1e-15);
        assert!((q.normal() - Vec3::new(0.0, 0.0, -1.0)).length() < 1e-15);
        assert!((q.area() - 1.0).abs() < 1e-15);
        // Two-sided: hit from behind as well.
        let back = Ray::new(Vec3::new(0.5, 0.5, 4.0), Vec3::new(0.0, 0.0, -1.0));
        assert_eq!(q.intersect(&back, 0.0, INF), Some(2.0));
    }

    #[test]
    fn quad_miss_outside_edges_parallel_and_range() {
        let q = Quad::rect_xz(-1.0, 1.0, -1.0, 1.0, 0.0);
        let down = |x: f64, z: f64| Ray::new(Vec3::new(x, 1.0, z), Vec3::new(0.0, -1.0, 0.0));
        assert!(q.intersect(&down(0.0, 0.0), 0.0, INF).is_some());
        assert!(q.intersect(&down(1.0 + 1e-9, 0.0), 0.0, INF).is_none());
        assert!(q.intersect(&down(0.0, -1.0 - 1e-9), 0.0, INF).is_none());
        // On the edge: inclusive.
        assert!(q.intersect(&down(1.0, 1.0), 0.0, INF).is_some());
        // Grazing: parallel to the plane, in it or above it.
        let in_plane = Ray::new(Vec3::new(-2.0, 0.0, 0.0), Vec3::new(1.0, 0.0, 0.0));
        assert!(q.intersect(&in_plane, 0.0, INF).is_none());
        let above = Ray::new(Vec3::new(-2.0, 0.1, 0.0), Vec3::new(1.0, 0.0, 0.0));
        assert!(q.intersect(&above, 0.0, INF).is_none());
        // t range.
        assert!(q.intersect(&down(0.0, 0.0), 0.0, 0.5).is_none());
        assert!(q.intersect(&down(0.0, 0.0), 1.0, INF).is_none());
        // Plane behind the origin.
        let up = Ray::new(Vec3::new(0.0, 1.0, 0.0), Vec3::new(0.0, 1.0, 0.0));
        assert!(q.intersect(&up, 0.0, INF).is_none());
    }

    #[test]
    fn general_parallelogram() {
        // A slanted, sheared parallelogram.
        let q = Quad::new(
            Vec3::new(1.0, 0.0, 3.0),
            Vec3::new(2.0, 0.0, 1.0),
            Vec3::new(0.5, 1.5, 0.0),
        );
        for &(a, b) in &[(0.1, 0.2), (0.9, 0.5), (0.5, 0.99)] {
            let target = q.point(a, b);
            let o = Vec3::new(-1.0, 0.3, -2.0);
            let r = Ray::new(o, target - o);
            let h = q.intersect_uv(&r, 0.0, INF).unwrap();
            assert!((h.t - 1.0).abs() < 1e-12);
            assert!((h.a - a).abs() < 1e-12 && (h.b - b).abs() < 1e-12);
        }
        let o = Vec3::new(-1.0, 0.3, -2.0);
        let outside = q.point(1.1, 0.5);
        assert!(q.intersect(&Ray::new(o, outside - o), 0.0, INF).is_none());
    }

    #[test]
    fn closest_hit_and_occlusion_over_a_list() {
        let prims = [
            Shape::from(Quad::rect_xy(-5.0, 5.0, -5.0, 5.0, 10.0)),
            Shape::from(Sphere::new(Vec3::new(0.0, 0.0, 5.0), 1.0)),
            Shape::from(Sphere::new(Vec3::new(0.0, 0.0, 8.0), 1.0)),
        ];
        let r = Ray::new(Vec3::ZERO, Vec3::new(0.0, 0.0, 1.0));
        assert_eq!(closest_hit(&prims, &r, 0.0, INF), Some((1, 4.0)));
        assert_eq!(closest_hit(&prims, &r, 6.5, INF), Some((2, 7.0)));
        assert_eq!(closest_hit(&prims, &r, 9.5, INF).map(|h| h.0), Some(0));
        assert_eq!(closest_hit(&prims, &r, 0.0, 3.0), None);
        assert!(occluded(&prims, &r, 0.0, 4.5));
        assert!(!occluded(&prims, &r, 0.0, 3.5));
        let n = prims[1].normal(r.at(4.0));
        assert!((n - Vec3::new(0.0, 0.0, -1.0)).length() < 1e-15);
    }
}
