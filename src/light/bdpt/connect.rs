//! Connecting a light subpath's `y_{s−1}` with a camera subpath's `z_{t−1}`:
//! the unweighted contribution `C*_{s,t}` of strategy `(s, t)` and its
//! multiple-importance weight by the power heuristic (Veach 1997, §10.2–10.3).
//!
//! Write the full path of `n = s + t` vertices from the light,
//! `x₀ … x_{n−1}` = `y₀ … y_{s−1} z_{t−1} … z₀`, with `p←(x_i)` and `p→(x_i)`
//! the area densities with which the light walk and the camera walk make
//! `x_i`. Strategy `s'` samples the path with density
//! `p_{s'} = Π_{i<s'} p←(x_i) · Π_{i≥s'} p→(x_i)`, and
//! `p_{s'+1} / p_{s'} = p←(x_{s'}) / p→(x_{s'})`, so the weight
//! `w_s = p_s² / Σ_{s'} p_{s'}²` needs only the two densities of every vertex:
//! the subpaths hold them, except at the connection's two ends, computed
//! here. A strategy no walk can take has density 0 and drops out: `t = 0`
//! (the pinhole is never hit), and `s = 0` at the deepest paths (the camera
//! walk stops at [`MAX_DEPTH`] interior vertices before it could hit the
//! light).

use std::f64::consts::PI;

use crate::render::geometry::{Ray, Vec3, occluded};

use super::subpath::{EPS, Kind, MAX_SUBPATH, Subpath, Vertex};
use super::{Flaw, MAX_DEPTH};
use crate::render::QuadScene;

/// Where a strategy's contribution lands.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Landing {
    /// At the camera subpath's film point (`t ≥ 2`).
    Camera,
    /// At the film point `(u, v)` where `y_{s−1}` projects (`t = 1`).
    Film(f64, f64),
}

/// A strategy's unweighted contribution and where it lands.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Connection {
    pub c: Vec3,
    pub landing: Landing,
}

/// The BRDF-like factor of a light-side end: the light's emission
/// direction factor (1 in front, the `L_e·A` already in α) or ρ/π.
#[inline(always)]
fn f_light_side(y: &Vertex) -> Vec3 {
    match y.kind {
        Kind::Light => Vec3::splat(1.0),
        Kind::Diffuse { albedo } => albedo * (1.0 / PI),
        Kind::Camera | Kind::Emitter => Vec3::ZERO,
    }
}

/// `C*_{s,t}`, visibility included; `None` when it is zero.
pub fn contribution(
    scene: &QuadScene,
    light: &Subpath,
    camera: &Subpath,
    s: usize,
    t: usize,
    flaw: Flaw,
) -> Option<Connection> {
    let z = &camera.v[t - 1];
    if s == 0 {
        // The camera walk hit the light's front.
        return (z.kind == Kind::Emitter).then(|| Connection {
            c: z.alpha * scene.light().radiance,
            landing: Landing::Camera,
        });
    }
    let y = &light.v[s - 1];
    if t == 1 {
        // Light tracing: y seen by the pinhole, the camera's importance
        // 1 / (A · cos³θ) per solid angle (as `Camera::direction_pdf`).
        let cam = &scene.camera;
        let (u, v, depth) = cam.project(y.p)?;
        if !(0.0..=cam.width() as f64).contains(&u) || !(0.0..=cam.height() as f64).contains(&v) {
            return None;
        }
        let d = z.p - y.p;
        let d2 = d.length_squared();
        let dist = d2.sqrt();
        let cos_y = y.n.dot(d) / dist;
        if cos_y <= 0.0 {
            return None;
        }
        let cos_cam = depth / dist;
        let c = y.alpha
            * f_light_side(y)
            * (cos_y / (d2 * cam.film_area() * cos_cam * cos_cam * cos_cam));
        if occluded(&scene.quads, &Ray::new(y.p, d), EPS, 1.0 - EPS) {
            return None;
        }
        return Some(Connection {
            c,
            landing: Landing::Film(u, v),
        });
    }
    let Kind::Diffuse { albedo } = z.kind else {
        return None;
    };
    let d = y.p - z.p;
    let (cos_z, cos_y) = (z.n.dot(d), -y.n.dot(d));
    if cos_z <= 0.0 || cos_y <= 0.0 {
        return None;
    }
    let d2 = d.length_squared();
    // Both cosines unnormalised: G = cos_z cos_y / |d|² = (n_z·d)(−n_y·d) / |d|⁴.
    let g = match flaw {
        Flaw::MissingCosine => cos_z / (d2 * d2.sqrt()),
        _ => cos_z * cos_y / (d2 * d2),
    };
    let c = y.alpha * f_light_side(y) * (albedo * (1.0 / PI)) * z.alpha * g;
    if occluded(&scene.quads, &Ray::new(z.p, d), EPS, 1.0 - EPS) {
        return None;
    }
    Some(Connection {
        c,
        landing: Landing::Camera,
    })
}

/// The two densities `(p←(x_i), p→(x_i))` of every vertex of the full path
/// of strategy `(s, t)`, the connection's ends included.
pub fn densities(
    scene: &QuadScene,
    light: &Subpath,
    camera: &Subpath,
    s: usize,
    t: usize,
    flaw: Flaw,
) -> ([f64; 2 * MAX_SUBPATH], [f64; 2 * MAX_SUBPATH]) {
    let n = s + t;
    let (mut pl, mut pe) = ([0.0; 2 * MAX_SUBPATH], [0.0; 2 * MAX_SUBPATH]);
    for (i, y) in light.v[..s].iter().enumerate() {
        pl[i] = y.pdf_fwd;
        pe[i] = y.pdf_rev;
    }
    for (j, z) in camera.v[..t].iter().enumerate() {
        pl[n - 1 - j] = z.pdf_rev;
        pe[n - 1 - j] = z.pdf_fwd;
    }
    let z = &camera.v[t - 1];
    if s == 0 {
        // The light would have sampled the point z by area.
        pl[0] = 1.0 / scene.light().quad.area();
        return (pl, pe);
    }
    let y = &light.v[s - 1];
    // p→(y): z's (or the pinhole's) direction density towards y, in area at y.
    pe[s - 1] = if t == 1 {
        let d = y.p - z.p;
        scene.camera.direction_pdf(d) * y.n.dot(d).abs() / (d.length_squared() * d.length())
    } else {
        z.pdf_area_to(y.p, y.n)
    };
    // p←(z): y's direction density towards z (the light's cosine-weighted
    // emission for y₀, a diffuse bounce otherwise); 0 for the pinhole.
    pl[s] = if t == 1 {
        0.0
    } else if flaw == Flaw::SolidAngleDensity {
        // The mistake: a solid-angle density left unconverted to area.
        let d = (z.p - y.p).normalized();
        y.n.dot(d).max(0.0) / PI
    } else {
        y.pdf_area_to(z.p, z.n)
    };
    // The neighbours' reverse densities are the walks' own: a diffuse
    // vertex's cosine density does not depend on where the path came from.
    (pl, pe)
}

/// The power-heuristic weight `w_s = p_s² / Σ_{s'} p_{s'}²` of strategy
/// `s` from the full path's densities ([`densities`]).
pub fn power_weight(pl: &[f64], pe: &[f64], s: usize, t: usize) -> f64 {
    let n = s + t;
    let deepest = n - 2 == MAX_DEPTH;
    let mut sum = 1.0;
    // Towards the camera: s' = s + 1, …, n − 1 (t' ≥ 1).
    let mut r = 1.0;
    for i in s..n - 1 {
        if pe[i] <= 0.0 {
            return 0.0;
        }
        r *= pl[i] / pe[i];
        sum += r * r;
    }
    // Towards the light: s' = s − 1, …, 0.
    r = 1.0;
    for i in (0..s).rev() {
        if pl[i] <= 0.0 {
            return 0.0;
        }
        r *= pe[i] / pl[i];
        if !(i == 0 && deepest) {
            sum += r * r;
        }
    }
    let w = 1.0 / sum;
    if w.is_finite() { w } else { 0.0 }
}

#[cfg(test)]
mod tests {
    use super::super::subpath::{camera_subpath, light_subpath};
    use super::*;
    use crate::render::sampling::Fresh;
    use crate::rng::stream;

    /// The subpaths strategy `(s, n − s)` would have walked to make the full
    /// path `x` (from the light), their densities computed afresh from the
    /// geometry, as an independent check of the walks and of [`densities`].
    fn split(scene: &QuadScene, x: &[Vertex], s: usize) -> (Subpath, Subpath) {
        let n = x.len();
        let mut light = Subpath::new_for_tests();
        let mut camera = Subpath::new_for_tests();
        for (i, v) in x[..s].iter().enumerate() {
            let mut v = *v;
            if i == 0 {
                v.kind = Kind::Light;
                v.pdf_fwd = 1.0 / scene.light().quad.area();
            } else {
                v.pdf_fwd = x[i - 1].pdf_area_to(v.p, v.n);
            }
            v.pdf_rev = if i + 1 < n && i + 1 < s {
                x[i + 1].pdf_area_to(v.p, v.n)
            } else {
                0.0
            };
            light.push_for_tests(v);
        }
        for j in 0..n - s {
            let i = n - 1 - j;
            let mut v = x[i];
            if j == 0 {
                v.kind = Kind::Camera;
                v.pdf_fwd = 1.0;
            } else if j == 1 {
                let d = v.p - x[n - 1].p;
                v.pdf_fwd = scene.camera.direction_pdf(d) * v.n.dot(d).abs()
                    / (d.length_squared() * d.length());
            } else {
                v.pdf_fwd = x[i + 1].pdf_area_to(v.p, v.n);
            }
            if s == 0 && i == 0 {
                v.kind = Kind::Emitter;
            }
            v.pdf_rev = if j >= 1 && i >= 1 && i > s {
                x[i - 1].pdf_area_to(v.p, v.n)
            } else {
                0.0
            };
            camera.push_for_tests(v);
        }
        (light, camera)
    }

    /// Full paths of the tiny scene made by every strategy, and the sum of
    /// the weights every strategy gives each, computed from its own walks.
    fn weight_sums(flaw: Flaw) -> Vec<f64> {
        let scene = QuadScene::tiny();
        let mut rng = stream(31, 0);
        let mut sums = Vec::new();
        while sums.len() < 200 {
            let (_, cam) = camera_subpath(&scene, &mut Fresh(&mut rng));
            let lit = light_subpath(&scene, &mut Fresh(&mut rng));
            for t in 2..=cam.len {
                for s in 0..=lit.len {
                    if s + t - 2 > MAX_DEPTH
                        || contribution(&scene, &lit, &cam, s, t, Flaw::None).is_none()
                    {
                        continue;
                    }
                    // The full path, from the light.
                    let mut x: Vec<Vertex> = lit.v[..s].to_vec();
                    x.extend(cam.v[..t].iter().rev());
                    let n = x.len();
                    let mut sum = 0.0;
                    for s2 in 0..n {
                        if s2 == 0 && (x[0].kind != Kind::Emitter && x[0].kind != Kind::Light) {
                            continue;
                        }
                        if s2 == 0 && n - 2 == MAX_DEPTH {
                            continue;
                        }
                        let (l2, c2) = split(&scene, &x, s2);
                        let (pl, pe) = densities(&scene, &l2, &c2, s2, n - s2, flaw);
                        sum += power_weight(&pl, &pe, s2, n - s2);
                    }
                    sums.push(sum);
                }
            }
        }
        sums
    }

    #[test]
    fn the_weights_of_one_paths_strategies_sum_to_one_and_a_density_per_solid_angle_breaks_them() {
        let good = weight_sums(Flaw::None);
        let worst = good.iter().map(|w| (w - 1.0).abs()).fold(0.0, f64::max);
        assert!(worst < 1e-9, "weights sum to 1 within {worst}");
        let bad = weight_sums(Flaw::SolidAngleDensity);
        let off = bad.iter().filter(|w| (*w - 1.0).abs() > 1e-3).count();
        assert!(off * 2 > bad.len(), "{off} of {} sums off 1", bad.len());
    }
}
