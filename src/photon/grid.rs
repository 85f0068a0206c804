//! Measurement points (the first non-specular camera hit of each pixel,
//! fixed for the run) and the spatial hash grid that finds the ones within
//! radius R of a photon.
//!
//! Each point is inserted into every cell its R-ball overlaps (cells of side
//! 2R, so at most 8), and a photon looks up only its own cell: one hash and a
//! short list per deposit. Hash collisions only add candidates, which the
//! distance test removes.

use crate::render::geometry::{Vec3, closest_hit};

use crate::render::{QuadScene, Surface};

/// What the camera ray through a pixel centre sees first.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PixelHit {
    /// A diffuse surface: measurement point number `index`.
    Point(usize),
    /// A light's face (shown with its radiance, not estimated).
    Emitter(Vec3),
    /// Nothing, or a black surface.
    Void,
}

/// A measurement point: position, the surface normal turned towards the
/// camera, and the factor ρ/(π · πR²) that turns an arriving photon's flux
/// into reflected radiance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MeasurementPoint {
    pub position: Vec3,
    pub normal: Vec3,
    pub pixel: usize,
    pub kernel: Vec3,
    /// Surface id ([`QuadScene::groups`]) of the surface it lies on.
    pub group: u32,
}

/// All measurement points of a scene for radius `radius`, in a hash grid.
#[derive(Clone, Debug)]
pub struct MeasurementGrid {
    pub radius: f64,
    pub width: usize,
    pub height: usize,
    pub points: Vec<MeasurementPoint>,
    /// Per pixel, row-major.
    pub pixels: Vec<PixelHit>,
    inv_cell: f64,
    mask: usize,
    /// CSR lists: bucket b holds `entries[starts[b]..starts[b + 1]]`.
    starts: Vec<u32>,
    entries: Vec<u32>,
}

#[inline(always)]
fn cell_hash(ix: i64, iy: i64, iz: i64) -> usize {
    // The classic primes of Teschner et al. 2003.
    ((ix.wrapping_mul(73_856_093)) ^ (iy.wrapping_mul(19_349_663)) ^ (iz.wrapping_mul(83_492_791)))
        as usize
}

/// The median side of a pixel's footprint at the measurement points
/// (perpendicular to the view, at the point's depth): the natural unit of a
/// gather radius, since a smaller one leaves points between photons' discs
/// and a larger one blurs the image over several pixels.
pub fn pixel_footprint(scene: &QuadScene) -> f64 {
    let cam = &scene.camera;
    let (w, h) = (cam.width(), cam.height());
    let pixel = (cam.ray(1.0, 0.0).d - cam.ray(0.0, 0.0).d).length();
    let depth = cam.film_rows()[0];
    let mut sides: Vec<f64> = Vec::with_capacity(w * h);
    for k in 0..h {
        for i in 0..w {
            let ray = cam.ray(i as f64 + 0.5, k as f64 + 0.5);
            if let Some((q, t)) = closest_hit(&scene.quads, &ray, 0.0, f64::INFINITY)
                && matches!(scene.surfaces[q], Surface::Diffuse { albedo } if albedo.max_component() > 0.0)
            {
                sides.push(depth.dot(ray.at(t) - cam.origin()) * pixel);
            }
        }
    }
    crate::stats::median(&sides)
}

impl MeasurementGrid {
    /// Trace the camera ray through each pixel centre; diffuse hits become
    /// measurement points. `radius` must be > 0 and finite.
    pub fn new(scene: &QuadScene, radius: f64) -> MeasurementGrid {
        assert!(radius > 0.0 && radius.is_finite(), "radius {radius}");
        let cam = &scene.camera;
        let (w, h) = (cam.width(), cam.height());
        let kernel_scale = 1.0 / (std::f64::consts::PI * std::f64::consts::PI * radius * radius);
        let mut points = Vec::new();
        let mut pixels = Vec::with_capacity(w * h);
        for k in 0..h {
            for i in 0..w {
                let ray = cam.ray(i as f64 + 0.5, k as f64 + 0.5);
                let hit = closest_hit(&scene.quads, &ray, 0.0, f64::INFINITY)
                    .map(|(q, t)| (q, ray.at(t), scene.quads[q].normal()));
                pixels.push(match hit {
                    None => PixelHit::Void,
                    Some((q, p, n)) => match scene.surfaces[q] {
                        Surface::Emitter { radiance } => PixelHit::Emitter(radiance),
                        // A black surface reflects nothing: no point to estimate.
                        Surface::Diffuse { albedo } if albedo.max_component() <= 0.0 => {
                            PixelHit::Void
                        }
                        Surface::Diffuse { albedo } => {
                            let facing = if n.dot(ray.d) < 0.0 { n } else { -n };
                            points.push(MeasurementPoint {
                                position: p,
                                normal: facing,
                                pixel: k * w + i,
                                kernel: albedo * kernel_scale,
                                group: scene.groups[q],
                            });
                            PixelHit::Point(points.len() - 1)
                        }
                    },
                });
            }
        }
        let inv_cell = 1.0 / (2.0 * radius);
        let cell = |x: f64| (x * inv_cell).floor() as i64;
        // (bucket, point) pairs for every cell each R-ball overlaps.
        let mut pairs: Vec<(usize, u32)> = Vec::with_capacity(points.len() * 8);
        let buckets = (points.len() * 8).max(16).next_power_of_two();
        let mask = buckets - 1;
        for (j, mp) in points.iter().enumerate() {
            let lo = mp.position - Vec3::splat(radius);
            let hi = mp.position + Vec3::splat(radius);
            let mut seen: [usize; 8] = [usize::MAX; 8];
            let mut n = 0;
            for ix in cell(lo.x)..=cell(hi.x) {
                for iy in cell(lo.y)..=cell(hi.y) {
                    for iz in cell(lo.z)..=cell(hi.z) {
                        let b = cell_hash(ix, iy, iz) & mask;
                        // Two cells of one ball may share a bucket: list it once.
                        if !seen[..n].contains(&b) {
                            seen[n] = b;
                            n += 1;
                            pairs.push((b, j as u32));
                        }
                    }
                }
            }
        }
        pairs.sort_unstable();
        let mut starts = vec![0u32; buckets + 1];
        for &(b, _) in &pairs {
            starts[b + 1] += 1;
        }
        for b in 0..buckets {
            starts[b + 1] += starts[b];
        }
        let entries = pairs.into_iter().map(|(_, j)| j).collect();
        MeasurementGrid {
            radius,
            width: w,
            height: h,
            points,
            pixels,
            inv_cell,
            mask,
            starts,
            entries,
        }
    }

    /// Call `f(j, kernel_j)` for every measurement point `j` a photon at `p`
    /// on surface `group`, travelling along `dir`, contributes to: same
    /// surface, within distance R, arriving on the side the camera sees.
    /// Returns how many.
    #[inline]
    pub fn for_each_near(
        &self,
        p: Vec3,
        dir: Vec3,
        group: u32,
        mut f: impl FnMut(u32, Vec3),
    ) -> u32 {
        let c = |x: f64| (x * self.inv_cell).floor() as i64;
        let b = cell_hash(c(p.x), c(p.y), c(p.z)) & self.mask;
        let r2 = self.radius * self.radius;
        let mut n = 0;
        for &j in &self.entries[self.starts[b] as usize..self.starts[b + 1] as usize] {
            let mp = &self.points[j as usize];
            if mp.group == group
                && (mp.position - p).length_squared() < r2
                && mp.normal.dot(dir) < 0.0
            {
                f(j, mp.kernel);
                n += 1;
            }
        }
        n
    }

    /// The points within R of `p` by brute force (for tests of the grid).
    pub fn near_brute_force(&self, p: Vec3, dir: Vec3, group: u32) -> Vec<u32> {
        let r2 = self.radius * self.radius;
        (0..self.points.len() as u32)
            .filter(|&j| {
                let mp = &self.points[j as usize];
                mp.group == group
                    && (mp.position - p).length_squared() < r2
                    && mp.normal.dot(dir) < 0.0
            })
            .collect()
    }
}

/// A named group of measurement points.
#[derive(Clone, Debug, PartialEq)]
pub struct Region {
    pub name: &'static str,
    pub points: Vec<u32>,
}

impl MeasurementGrid {
    /// The measurement points grouped by the room surface they lie on, told
    /// apart by the direction their normal faces (the rooms are axis-aligned
    /// boxes): floor, ceiling, back wall and the two side walls. Empty groups
    /// are left out.
    pub fn surface_regions(&self) -> Vec<Region> {
        const NAMES: [&str; 6] = [
            "floor",
            "ceiling",
            "back wall",
            "wall x = 0",
            "wall x = 1",
            "front wall",
        ];
        let mut points: Vec<Vec<u32>> = vec![Vec::new(); NAMES.len()];
        for (j, mp) in self.points.iter().enumerate() {
            let n = mp.normal;
            let k = if n.y > 0.5 {
                0
            } else if n.y < -0.5 {
                1
            } else if n.z < -0.5 {
                2
            } else if n.x > 0.5 {
                3
            } else if n.x < -0.5 {
                4
            } else {
                5
            };
            points[k].push(j as u32);
        }
        NAMES
            .iter()
            .zip(points)
            .filter(|(_, p)| !p.is_empty())
            .map(|(&name, points)| Region { name, points })
            .collect()
    }
}
