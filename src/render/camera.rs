//! The pinhole camera every scene is seen through: the motion-blur scene's,
//! the light-transport scenes' and the photon scenes' (whose camera fixes
//! the measurement points).
//!
//! # Film coordinates
//! `(u, v)` are in pixels: `u ∈ [0, W]` to the right, `v ∈ [0, H]` down; pixel
//! `(i, j)` covers `[i, i+1) × [j, j+1)` and its centre is `(i + ½, j + ½)`.

use super::geometry::{Ray, Vec3};

/// A pinhole camera with a `width × height` pixel film.
#[derive(Clone, Debug, PartialEq)]
pub struct Camera {
    width: usize,
    height: usize,
    origin: Vec3,
    /// Ray direction through film point (0, 0) (top-left corner).
    dir00: Vec3,
    /// Change of direction per pixel in u (right) and v (down).
    du: Vec3,
    dv: Vec3,
}

impl Camera {
    /// The view into the unit room `[0,1]³` (open towards −z) that the
    /// photon and light-transport scenes share: from `z = −1.2`, slightly
    /// off the room's axis of symmetry so that no pixel centre lands
    /// exactly on a corner edge, 45° vertical field of view.
    pub fn room(width: usize, height: usize) -> Camera {
        Camera::look_at(
            Vec3::new(0.5, 0.47, -1.2),
            Vec3::new(0.5, 0.5, 0.5),
            Vec3::new(0.0, 1.0, 0.0),
            45.0,
            width,
            height,
        )
    }

    /// Camera at `eye` looking at `target`, `up` roughly up, vertical field of
    /// view `vfov_deg` degrees; square pixels (aspect = width / height).
    pub fn look_at(
        eye: Vec3,
        target: Vec3,
        up: Vec3,
        vfov_deg: f64,
        width: usize,
        height: usize,
    ) -> Camera {
        assert!(width > 0 && height > 0, "empty film {width}×{height}");
        let forward = (target - eye).normalized();
        let right = forward.cross(up).normalized();
        let true_up = right.cross(forward);
        let half_h = (vfov_deg.to_radians() * 0.5).tan();
        let pixel = 2.0 * half_h / height as f64; // film extent of one pixel at distance 1
        let du = right * pixel;
        let dv = true_up * -pixel;
        let dir00 = forward - du * (width as f64 * 0.5) - dv * (height as f64 * 0.5);
        Camera {
            width,
            height,
            origin: eye,
            dir00,
            du,
            dv,
        }
    }
    pub fn width(&self) -> usize {
        self.width
    }
    pub fn height(&self) -> usize {
        self.height
    }
    pub fn origin(&self) -> Vec3 {
        self.origin
    }
    /// The ray through film point `(u, v)` (direction not normalised: length
    /// ≥ 1, exactly 1 at the image centre).
    #[inline(always)]
    pub fn ray(&self, u: f64, v: f64) -> Ray {
        Ray::new(self.origin, self.dir00 + self.du * u + self.dv * v)
    }

    /// The inverse of [`Camera::ray`], linear in the world point: `p − eye =
    /// s·(dir00 + u·du + v·dv)` solved for `(s, s·u, s·v)` (`s` is the depth
    /// along the viewing axis). Rows of the inverse matrix, so a point moving
    /// linearly maps to a linear function of time.
    pub fn film_rows(&self) -> [Vec3; 3] {
        let (a, b, c) = (self.dir00, self.du, self.dv);
        let det = a.dot(b.cross(c));
        [
            b.cross(c) * (1.0 / det),
            c.cross(a) * (1.0 / det),
            a.cross(b) * (1.0 / det),
        ]
    }

    /// Film point `(u, v)` and depth `s` of world point `p`; None behind the eye.
    pub fn project(&self, p: Vec3) -> Option<(f64, f64, f64)> {
        let d = p - self.origin;
        let [r0, r1, r2] = self.film_rows();
        let s = r0.dot(d);
        (s > 0.0).then(|| (r1.dot(d) / s, r2.dot(d) / s, s))
    }

    /// Width of one pixel on the plane at depth 1.
    pub fn pixel_size(&self) -> f64 {
        self.du.length()
    }

    /// The viewing axis (unit): `du × dv` points along it.
    #[inline(always)]
    pub fn forward(&self) -> Vec3 {
        self.du.cross(self.dv).normalized()
    }

    /// Area of the film on the plane at depth 1.
    #[inline(always)]
    pub fn film_area(&self) -> f64 {
        self.width as f64 * self.height as f64 * self.du.length() * self.dv.length()
    }

    /// Density per solid angle of the direction `d` (any length) of a ray
    /// through a film point uniform on the film: `1 / (A · cos³θ)`, `A` the
    /// film's area at depth 1 and θ the angle to the viewing axis (a solid
    /// angle `dω` spans `cos³θ dA` of that plane). Zero behind the eye; a
    /// direction outside the film is the caller's to exclude.
    #[inline(always)]
    pub fn direction_pdf(&self, d: Vec3) -> f64 {
        let cos = self.forward().dot(d) / d.length();
        if cos <= 0.0 {
            return 0.0;
        }
        1.0 / (self.film_area() * cos * cos * cos)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn camera_maps_film_centre_to_forward() {
        let c = Camera::look_at(
            Vec3::ZERO,
            Vec3::new(0.0, 0.0, 1.0),
            Vec3::new(0.0, 1.0, 0.0),
            90.0,
            20,
            10,
        );
        let d = c.ray(10.0, 5.0).d;
        assert!((d - Vec3::new(0.0, 0.0, 1.0)).length() < 1e-12);
        // v down, u right (right-handed with y up, z forward: right = −x).
        assert!(c.ray(10.0, 0.0).d.y > 0.0 && c.ray(10.0, 10.0).d.y < 0.0);
        let right = c.ray(20.0, 5.0).d;
        let left = c.ray(0.0, 5.0).d;
        assert!((right.x + left.x).abs() < 1e-12 && right.x != 0.0);
        // 90° vertical FOV: top edge at 45°.
        assert!((c.ray(10.0, 0.0).d.y - 1.0).abs() < 1e-12);
    }
}
