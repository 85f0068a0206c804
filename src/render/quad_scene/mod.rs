//! The one scene under light transport and photon tracing (slides 58–71), as
//! SmallVCM keeps one scene under all its algorithms: diffuse quads from
//! [`crate::render::geometry`], area lights, the pinhole
//! [`crate::render::Camera`], and for the photon scenes the openings of
//! sealed light chambers and the grouping of quads into surfaces.
//!
//! - [`QuadScene`]: parallel lists of quads, their [`Surface`]s and groups;
//!   the [`AreaLight`]s; the [`Opening`]s.
//! - [`rooms`]: Veach's door scene and its variants (`door`, `door_seen`,
//!   `door_lit_inside`), and `tiny` for tests: one light each, what path
//!   tracing, BDPT and PSSMLT render.
//! - [`chambers`]: the photon scenes (`open`, `slit`, `spot`, `two-slits`,
//!   `closed`): a camera room and black light chambers opening into it,
//!   what the photon tracers trace.
//!
//! Every renderer reads its primary samples through
//! [`crate::render::sampling`]. Scenes are built in a fixed order of quads:
//! the order changes no expectation, but it is part of every seeded result
//! (which of two coincident hits wins, and a shadow ray stops at the first
//! occluder found).
//!
//! The motion-blur scene ([`crate::render::Scene`]) is not one of these:
//! spheres moving over the shutter, a point light and a deterministic
//! quadrature of direct light only, evaluated as `L(u, v, t)` with no random
//! numbers; it shares the [`Surface`] enum, nothing else.

pub mod chambers;
pub mod rooms;

use crate::error::{Error, Result};
use crate::render::camera::Camera;
use crate::render::geometry::{Intersect, Quad, Ray, Vec3};

pub use chambers::{SPOT_DISTANCE, SPOT_HOLE};
pub use rooms::{DEFAULT_GAP, DOOR_WIDTH};

/// Albedo of the white walls.
const WHITE: Vec3 = Vec3::new(0.65, 0.65, 0.65);
/// A red wall: `tiny`'s, and the camera room's `x = 1` in the photon scenes.
const RED: Vec3 = Vec3::new(0.63, 0.065, 0.05);
/// Emitted radiance of every light (all channels).
const LIGHT_RADIANCE: f64 = 10.0;
/// Gap between a ceiling light and the ceiling, so the two never coincide.
const LIGHT_GAP: f64 = 1e-4;
/// Both families' camera room spans `z ∈ [FRONT, 1]`.
const FRONT: f64 = -1.3;

/// How a light's photons leave it, about `quad.normal()`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Emission {
    /// Cosine-weighted over the hemisphere (a Lambertian emitter).
    Lambertian,
    /// Uniform over the cone cos θ ≥ `cos_max` (a spot lamp of constant
    /// intensity inside its cone).
    Cone { cos_max: f64 },
}

impl Emission {
    /// Solid angle of the emitted directions, weighted as the power is:
    /// π for a Lambertian emitter, Ω = 2π(1 − cos_max) for a cone.
    pub fn solid_angle(self) -> f64 {
        match self {
            Emission::Lambertian => std::f64::consts::PI,
            Emission::Cone { cos_max } => std::f64::consts::TAU * (1.0 - cos_max),
        }
    }
    /// Density (per steradian) of an emitted direction at cos θ = `cos`
    /// from the light's normal.
    #[inline(always)]
    pub fn density(self, cos: f64) -> f64 {
        match self {
            Emission::Lambertian => cos.max(0.0) / std::f64::consts::PI,
            Emission::Cone { cos_max } => {
                if cos >= cos_max {
                    1.0 / self.solid_angle()
                } else {
                    0.0
                }
            }
        }
    }
}

/// A one-sided area light: radiance `radiance` leaves the side of
/// `quad.normal()` as `emission` says; total power Φ = Ω · area · radiance
/// (Ω of [`Emission::solid_angle`]: π · area · radiance when Lambertian).
/// Its face is also a quad of the scene, an [`Surface::Emitter`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AreaLight {
    pub quad: Quad,
    pub radiance: Vec3,
    pub emission: Emission,
}

impl AreaLight {
    pub fn power(&self) -> Vec3 {
        self.radiance * (self.emission.solid_angle() * self.quad.area())
    }
}

/// What a surface does with a path.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Surface {
    /// Lambertian reflector, BRDF ρ/π, both sides.
    Diffuse { albedo: Vec3 },
    /// An emitter of radiance `radiance`; reflects nothing, absorbs photons,
    /// holds no measurement point. A quad scene's emitter is the face of an
    /// [`AreaLight`] and shines from its front; the motion-blur scene's
    /// emissive balls are seen from every side.
    Emitter { radiance: Vec3 },
}

/// An opening through which every photon of light `light` that can reach
/// the camera room must pass straight from the light (the light's chamber
/// is black): what lets a photon tracer aim photons at it (`photon::portal`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Opening {
    pub light: usize,
    pub quad: Quad,
}

/// Geometry, materials, lights and the camera of one scene.
#[derive(Clone, Debug, PartialEq)]
pub struct QuadScene {
    pub name: String,
    pub camera: Camera,
    /// Parallel lists, so [`crate::render::geometry::closest_hit`] scans bare quads.
    pub quads: Vec<Quad>,
    pub surfaces: Vec<Surface>,
    /// Surface id of each quad: the pieces of one wall share it. A photon
    /// reaches only measurement points of its own surface, so no light leaks
    /// around a corner or through a (zero-thickness) wall to a coplanar floor.
    pub groups: Vec<u32>,
    pub lights: Vec<AreaLight>,
    /// The openings of black light chambers (none in an unsealed scene).
    pub openings: Vec<Opening>,
    /// Per light: a photon whose direction has cos θ below this (θ from the
    /// light's normal) cannot pass any of its openings; −1 for a light that
    /// is not sealed. A bound that lets a sealed scene's invisible photons
    /// die before their direction is even computed.
    pub leave_cos: Vec<f64>,
}

impl QuadScene {
    /// A scene with nothing in it yet.
    fn empty(name: &str, camera: Camera) -> QuadScene {
        QuadScene {
            name: name.to_string(),
            camera,
            quads: Vec::new(),
            surfaces: Vec::new(),
            groups: Vec::new(),
            lights: Vec::new(),
            openings: Vec::new(),
            leave_cos: Vec::new(),
        }
    }

    pub fn width(&self) -> usize {
        self.camera.width()
    }
    pub fn height(&self) -> usize {
        self.camera.height()
    }

    /// The light of a scene with one (every [`rooms`] scene): path tracing,
    /// BDPT and PSSMLT sample that one light.
    #[inline(always)]
    pub fn light(&self) -> &AreaLight {
        debug_assert_eq!(self.lights.len(), 1, "scene `{}`", self.name);
        &self.lights[0]
    }

    /// A scene by name: the light-transport scenes `door`, `door_seen`,
    /// `door_lit_inside` (`size` is the door's gap) and `tiny`; the photon
    /// scenes `open`, `slit`, `two-slits` (`size` is the slit's side) and
    /// `closed`.
    pub fn by_name(name: &str, width: usize, height: usize, size: f64) -> Result<QuadScene> {
        match name {
            "door" => QuadScene::door(width, height, size),
            "door_seen" => QuadScene::door_seen(width, height, size),
            "door_lit_inside" => QuadScene::door_lit_inside(width, height, size),
            "tiny" => Ok(QuadScene::tiny()),
            "open" => Ok(QuadScene::open(width, height)),
            "slit" => Ok(QuadScene::slit(width, height, size)),
            "two-slits" => Ok(QuadScene::two_slits(width, height, size)),
            "closed" => Ok(QuadScene::closed(width, height)),
            _ => Err(Error::bad(format!(
                "unknown scene {name:?} (door, door_seen, door_lit_inside, tiny, open, slit, \
                 two-slits, closed)"
            ))),
        }
    }

    fn next_group(&self) -> u32 {
        self.groups.last().map_or(0, |g| g + 1)
    }

    /// A diffuse quad that is a surface of its own.
    fn wall(&mut self, q: Quad, albedo: Vec3) {
        let g = self.next_group();
        self.wall_piece(q, albedo, g);
    }

    /// A diffuse quad that is part of surface `group`.
    fn wall_piece(&mut self, q: Quad, albedo: Vec3, group: u32) {
        self.quads.push(q);
        self.surfaces.push(Surface::Diffuse { albedo });
        self.groups.push(group);
    }

    /// A `size × size` Lambertian light just below the ceiling `y = 1`,
    /// centred at `(x, z)`, facing down, with its face as an emitter quad.
    fn ceiling_light(&mut self, x: f64, z: f64, size: f64) {
        let h = size / 2.0;
        // edge_u × edge_v = (size,0,0) × (0,0,size) points along −y.
        let quad = Quad::new(
            Vec3::new(x - h, 1.0 - LIGHT_GAP, z - h),
            Vec3::new(size, 0.0, 0.0),
            Vec3::new(0.0, 0.0, size),
        );
        self.add_light(quad, Emission::Lambertian);
    }

    /// A light of radiance [`LIGHT_RADIANCE`] on `quad`, unsealed until an
    /// [`Opening`] says otherwise, and its face: hit like any quad, so
    /// camera rays see it and paths that reach it end there.
    fn add_light(&mut self, quad: Quad, emission: Emission) {
        let radiance = Vec3::splat(LIGHT_RADIANCE);
        self.lights.push(AreaLight {
            quad,
            radiance,
            emission,
        });
        self.leave_cos.push(-1.0);
        let g = self.next_group();
        self.quads.push(quad);
        self.surfaces.push(Surface::Emitter { radiance });
        self.groups.push(g);
    }

    /// Whether a photon of light `light` leaving along `ray` can reach a
    /// measurement point: a light with openings is sealed in a black chamber
    /// ([`Opening`]), so only a ray through one of them can.
    #[inline]
    pub fn may_leave(&self, light: usize, ray: &Ray) -> bool {
        let mut sealed = false;
        for o in &self.openings {
            if o.light == light {
                sealed = true;
                if o.quad.intersect(ray, 0.0, f64::INFINITY).is_some() {
                    return true;
                }
            }
        }
        !sealed
    }

    /// A stable fingerprint of the scene (its `Debug` form prints every float
    /// exactly), for reference caches.
    pub fn fingerprint(&self) -> u64 {
        crate::rng::fnv1a(format!("{self:?}").as_bytes())
    }
}
