//! Primary sample space (slides 55–56): a path is a deterministic function
//! of a point u of the unit hypercube, read one coordinate at a time through
//! [`Coords`], and turned into directions by the warps here. Path tracing,
//! BDPT and photon tracing all read their u through this one reader, so
//! PSSMLT and the photon chains mutate the same kind of point.

use crate::rng::{Generator, uniform};

use super::geometry::Vec3;

/// The next coordinate of u, created if the path needs one it has not seen.
pub trait Coords {
    fn next(&mut self) -> f64;
}

/// A fresh uniform point: every coordinate straight from the generator.
pub struct Fresh<'a>(pub &'a mut Generator);

impl Coords for Fresh<'_> {
    #[inline(always)]
    fn next(&mut self) -> f64 {
        uniform(self.0)
    }
}

/// A stored point u: coordinates beyond `u.len()` are drawn uniformly when
/// first asked for and appended (lazy creation, exact because unused
/// coordinates are independent uniforms under the target too).
pub struct Lazy<'a> {
    pub u: &'a mut Vec<f64>,
    pub rng: &'a mut Generator,
    pub k: usize,
}

impl Coords for Lazy<'_> {
    #[inline(always)]
    fn next(&mut self) -> f64 {
        let k = self.k;
        self.k += 1;
        if k < self.u.len() {
            self.u[k]
        } else {
            let x = uniform(self.rng);
            self.u.push(x);
            x
        }
    }
}

/// Orthonormal frame around unit `n` (Duff et al. 2017, branchless).
#[inline(always)]
pub fn frame(n: Vec3) -> (Vec3, Vec3) {
    let sign = 1f64.copysign(n.z);
    let a = -1.0 / (sign + n.z);
    let b = n.x * n.y * a;
    (
        Vec3::new(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x),
        Vec3::new(b, sign + n.y * n.y * a, -n.y),
    )
}

/// Cosine-weighted direction about unit `n` from two uniforms.
#[inline(always)]
pub fn cosine_direction(n: Vec3, u1: f64, u2: f64) -> Vec3 {
    let (t, b) = frame(n);
    let r = u1.sqrt();
    let (s, c) = (std::f64::consts::TAU * u2).sin_cos();
    t * (r * c) + b * (r * s) + n * (1.0 - u1).max(0.0).sqrt()
}

/// Uniform direction in the cone cos θ ≥ `cos_max` about unit `n`.
#[inline(always)]
pub fn cone_direction(n: Vec3, cos_max: f64, u1: f64, u2: f64) -> Vec3 {
    let (t, b) = frame(n);
    let cos = 1.0 - u1 * (1.0 - cos_max);
    let sin = (1.0 - cos * cos).max(0.0).sqrt();
    let (s, c) = (std::f64::consts::TAU * u2).sin_cos();
    t * (sin * c) + b * (sin * s) + n * cos
}
