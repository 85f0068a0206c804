//! Photon tracing aimed through the openings: the same estimator of the
//! radiance at the measurement points as uniform photon tracing, with the
//! emission direction importance-sampled towards the opening a light's
//! photons must pass (its chamber is black, so no other photon of it ever
//! reaches a measurement point).
//!
//! Uniform tracing draws a point on the light (density 1/A_l) and a
//! direction of density p_e(θ_l) per steradian (cos θ_l / π for a Lambertian
//! light, 1/Ω inside a spot lamp's cone). Here the
//! direction is that towards a uniform point of the opening (density
//! d² / (A_h cos θ_h) per steradian), so the photon carries the extra weight
//!
//!   w = p_e(θ_l) · A_h cos θ_h / d²,
//!
//! and every traced path passes the opening: the cost per visible path no
//! longer grows as 1/V_c. The same weight makes V_c = E[w · V(u)] (the
//! fraction of uniform paths that are visible) an importance-sampled mean.
//! This is what the references of the small-V_c scenes are computed with;
//! it is not a method under comparison.

use crate::render::geometry::{Ray, Vec3};
use crate::rng::{Generator, uniform};

use super::grid::MeasurementGrid;
use super::tracer::propagate;
use crate::render::QuadScene;
use crate::render::sampling::Fresh;

/// What one aimed path gave.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AimedPath {
    /// The importance weight w (0 when the light faces away from the point
    /// drawn on the opening).
    pub weight: f64,
    /// Whether any photon of it reached a measurement point.
    pub visible: bool,
    pub light: usize,
}

/// Trace one path aimed through an opening of its light; contributions go
/// to `sink` already weighted. `None` when the scene has no opening.
#[inline]
pub fn trace_aimed(
    scene: &QuadScene,
    grid: &MeasurementGrid,
    rng: &mut Generator,
    mut sink: impl FnMut(u32, Vec3),
) -> Option<AimedPath> {
    if scene.openings.is_empty() {
        return None;
    }
    let n_lights = scene.lights.len();
    let light = if n_lights > 1 {
        ((uniform(rng) * n_lights as f64) as usize).min(n_lights - 1)
    } else {
        0
    };
    let l = &scene.lights[light];
    let p = l.quad.point(uniform(rng), uniform(rng));
    // The light's openings, one picked uniformly (weight × their number).
    let k = scene.openings.iter().filter(|o| o.light == light).count();
    if k == 0 {
        return Some(AimedPath {
            weight: 0.0,
            visible: false,
            light,
        });
    }
    let pick = ((uniform(rng) * k as f64) as usize).min(k - 1);
    let hole = scene
        .openings
        .iter()
        .filter(|o| o.light == light)
        .nth(pick)
        .expect("k openings")
        .quad;
    let h = hole.point(uniform(rng), uniform(rng));
    let to = h - p;
    let d2 = to.length_squared();
    let dir = to * (1.0 / d2.sqrt());
    let cos_l = l.quad.normal().dot(dir);
    if cos_l <= 0.0 {
        return Some(AimedPath {
            weight: 0.0,
            visible: false,
            light,
        });
    }
    let cos_h = hole.normal().dot(dir).abs();
    let weight = k as f64 * l.emission.density(cos_l) * hole.area() * cos_h / d2;
    let flux = l.power() * (n_lights as f64 * weight);
    let info = propagate(
        scene,
        grid,
        Ray::new(p, dir),
        flux,
        &mut Fresh(rng),
        &mut sink,
    );
    Some(AimedPath {
        weight,
        visible: info.visible(),
        light,
    })
}

/// Aimed photon tracing: L_j ≈ (1/N) Σ_paths w · (photons near j).
pub struct Aimed<'s> {
    scene: &'s QuadScene,
    grid: &'s MeasurementGrid,
    rng: Generator,
    pub sum: Vec<Vec3>,
    pub paths: u64,
    /// Σ w·V and Σ (w·V)²: V_c's importance-sampled estimate and its spread.
    pub vc_sum: f64,
    pub vc_sum_sq: f64,
    /// Σ w·V over the paths of light 0.
    pub vc_sum_light0: f64,
    pub visible: u64,
}

impl<'s> Aimed<'s> {
    /// None when the scene has no opening to aim at.
    pub fn new(
        scene: &'s QuadScene,
        grid: &'s MeasurementGrid,
        rng: Generator,
    ) -> Option<Aimed<'s>> {
        (!scene.openings.is_empty()).then(|| Aimed {
            scene,
            grid,
            rng,
            sum: vec![Vec3::ZERO; grid.points.len()],
            paths: 0,
            vc_sum: 0.0,
            vc_sum_sq: 0.0,
            vc_sum_light0: 0.0,
            visible: 0,
        })
    }

    pub fn run(&mut self, n: u64) {
        let sum = &mut self.sum;
        for _ in 0..n {
            let a = trace_aimed(self.scene, self.grid, &mut self.rng, |j, v| {
                sum[j as usize] += v
            })
            .expect("the scene has openings");
            let wv = if a.visible { a.weight } else { 0.0 };
            self.vc_sum += wv;
            self.vc_sum_sq += wv * wv;
            if a.light == 0 {
                self.vc_sum_light0 += wv;
            }
            self.visible += a.visible as u64;
        }
        self.paths += n;
    }

    pub fn estimate(&self) -> Vec<Vec3> {
        let k = 1.0 / self.paths.max(1) as f64;
        self.sum.iter().map(|&s| s * k).collect()
    }

    /// V_c = E[w·V].
    pub fn vc(&self) -> f64 {
        self.vc_sum / self.paths.max(1) as f64
    }
}
