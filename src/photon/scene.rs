//! The photon scenes of slides 66–71: diffuse walls (parallelograms from
//! [`crate::render::geometry`]), one-sided area lights, openings made by
//! leaving a hole in a wall, and the pinhole camera of [`crate::render::Camera`]
//! that fixes the measurement points.
//!
//! Every scene shares the camera room `[0,1] × [0,1] × [−1.3, 1]`, closed, the
//! camera in it at `z = −1.2` looking at the far part. What differs is where
//! the light is:
//! - `open`: on the room's own ceiling, so nearly every photon path lands on a
//!   surface the camera sees (V_c near 1);
//! - `slit`: in a closed black chamber beside the room, whose only opening
//!   into it is a small square hole in the dividing wall (V_c ~ 1e-4–1e-3);
//! - `two-slits`: a black chamber on each side, each with its own light and
//!   its own hole at a different place, so the visible paths form two islands
//!   in primary sample space (which light, and where its photons go);
//! - `closed`: the `slit` scene with the hole shut (V_c = 0, for the error path);
//! - `spot`: the family that varies only V_c. A fixed hole, a small lamp far
//!   behind it in a black corridor, aimed at it, emitting uniformly into a cone
//!   of solid angle Ω; its power grows with Ω, so the photons through the hole,
//!   and so the room's image, are the same for every Ω, while V_c = Ω_hole/Ω
//!   (the share of emitted photons that pass) falls as the cone widens.

use crate::render::geometry::{Quad, Vec3};
use crate::render::scene::Camera;

/// Albedo of the white walls.
const WHITE: Vec3 = Vec3::new(0.65, 0.65, 0.65);
/// Albedo of the red and green walls of the camera room. The camera's
/// "right" is forward × up = −x, so the red wall `x = 1` is on the left of
/// the image and the green wall `x = 0` (with the `slit` chamber behind it)
/// on the right.
const RED: Vec3 = Vec3::new(0.63, 0.065, 0.05);
const GREEN: Vec3 = Vec3::new(0.14, 0.45, 0.09);
const BLACK: Vec3 = Vec3::ZERO;
/// Side of the small lamp of `slit`: nearly a point, so the visible set is
/// mostly a window of emission directions, not a thin sheet coupling the
/// emission point with the direction.
const SLIT_LAMP: f64 = 0.05;
/// Side of the fixed hole of the `spot` family.
pub const SPOT_HOLE: f64 = 0.1;
/// Distance from the `spot` lamp to its hole: far enough that a hemisphere of
/// emission leaves V_c ≈ 8e-6, so the family reaches 1e-5.
pub const SPOT_DISTANCE: f64 = 10.0;
/// Side of the `spot` lamp (from the lamp, the hole spans at most 0.43° off
/// the axis, inside the narrowest cone of the family's default, 1.8°, so
/// every lamp point lights the whole hole).
const SPOT_LAMP: f64 = 0.05;
/// The camera room spans `z ∈ [FRONT, 1]`; the camera stands in it near the
/// front wall and sees the part `z ≳ 0`, so paths are not lost through an
/// open front.
const FRONT: f64 = -1.3;
/// Emitted radiance of every light (all channels).
const LIGHT_RADIANCE: f64 = 10.0;
/// Gap between a ceiling light and the ceiling, so the two never coincide.
const LIGHT_GAP: f64 = 1e-4;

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

/// What a surface does with a photon or a camera ray.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Surface {
    /// Lambertian reflector, BRDF ρ/π.
    Diffuse { albedo: Vec3 },
    /// The visible face of a light: absorbs photons, shows `radiance` to the
    /// camera, holds no measurement point.
    Emitter { radiance: Vec3 },
}

/// An opening through which every photon of light `light` that can reach
/// the camera room must pass straight from the light (the light's chamber
/// is black): what lets [`crate::photon::portal`] aim photons at it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Opening {
    pub light: usize,
    pub quad: Quad,
}

/// Geometry, materials, lights and the camera of one photon scene.
#[derive(Clone, Debug, PartialEq)]
pub struct PhotonScene {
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
    /// The openings of black light chambers (none in `open`).
    pub openings: Vec<Opening>,
    /// Per light: a photon whose direction has cos θ below this (θ from the
    /// light's normal) cannot pass any of its openings; −1 for a light that
    /// is not sealed. A bound that lets a sealed scene's invisible photons
    /// die before their direction is even computed.
    pub leave_cos: Vec<f64>,
}

/// A square opening in an axis-aligned wall: centre (in the wall's two free
/// coordinates) and side length; side 0 shuts it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hole {
    pub c1: f64,
    pub c2: f64,
    pub side: f64,
}

impl Hole {
    pub const NONE: Hole = Hole {
        c1: 0.0,
        c2: 0.0,
        side: 0.0,
    };
}

/// The smallest cos θ (from the light's normal) of a direction from a
/// point of `light` to a point of `hole`: every such direction lies within
/// asin((r_l + r_h)/L) of the axis between their centres (r: the radii of
/// their bounding spheres, L: the centres' distance), so θ is at most the
/// axis's angle plus that. −1 (no bound) when the spheres are too close.
fn leave_bound(light: &Quad, hole: &Quad) -> f64 {
    let centre = |q: &Quad| q.point(0.5, 0.5);
    let radius = |q: &Quad| {
        (q.point(1.0, 1.0) - q.point(0.0, 0.0))
            .length()
            .max((q.point(1.0, 0.0) - q.point(0.0, 1.0)).length())
            / 2.0
    };
    let axis = centre(hole) - centre(light);
    let l = axis.length();
    let spread = radius(light) + radius(hole);
    if l <= spread {
        return -1.0;
    }
    let theta = light.normal().dot(axis * (1.0 / l)).clamp(-1.0, 1.0).acos() + (spread / l).asin();
    // A hair wider than the exact bound, against rounding.
    if theta >= std::f64::consts::PI {
        -1.0
    } else {
        (theta * (1.0 + 1e-9) + 1e-12)
            .min(std::f64::consts::PI)
            .cos()
    }
}

impl PhotonScene {
    fn empty(name: &str, width: usize, height: usize) -> PhotonScene {
        PhotonScene {
            name: name.to_string(),
            // Off the room's axis (Camera::room), so that no pixel centre
            // lands on a corner edge, where the hit could go to a chamber's
            // coplanar wall behind it.
            camera: Camera::room(width, height),
            quads: Vec::new(),
            surfaces: Vec::new(),
            groups: Vec::new(),
            lights: Vec::new(),
            openings: Vec::new(),
            leave_cos: Vec::new(),
        }
    }

    fn next_group(&self) -> u32 {
        self.groups.last().map_or(0, |g| g + 1)
    }

    fn wall(&mut self, q: Quad, albedo: Vec3) {
        let g = self.next_group();
        self.wall_piece(q, albedo, g);
    }

    fn wall_piece(&mut self, q: Quad, albedo: Vec3, group: u32) {
        self.quads.push(q);
        self.surfaces.push(Surface::Diffuse { albedo });
        self.groups.push(group);
    }

    /// A `size × size` light just below the ceiling `y = 1`, centred at
    /// `(x, z)`, facing down; also a visible emitter face.
    fn ceiling_light(&mut self, x: f64, z: f64, size: f64) {
        let h = size / 2.0;
        // edge_u × edge_v = (size,0,0) × (0,0,size) points along −y.
        let quad = Quad::new(
            Vec3::new(x - h, 1.0 - LIGHT_GAP, z - h),
            Vec3::new(size, 0.0, 0.0),
            Vec3::new(0.0, 0.0, size),
        );
        let radiance = Vec3::splat(LIGHT_RADIANCE);
        self.lights.push(AreaLight {
            quad,
            radiance,
            emission: Emission::Lambertian,
        });
        self.leave_cos.push(-1.0);
        let g = self.next_group();
        self.quads.push(quad);
        self.surfaces.push(Surface::Emitter { radiance });
        self.groups.push(g);
    }

    /// The side wall `x = x` of the camera room (`y ∈ [0,1]`, `z ∈ [FRONT,1]`),
    /// with a hole (centre `(y, z)`); its pieces form one surface. Returns
    /// the hole as a quad (None when shut).
    fn side_wall(&mut self, x: f64, hole: Hole, albedo: Vec3) -> Option<Quad> {
        let g = self.next_group();
        if hole.side <= 0.0 {
            self.wall_piece(Quad::rect_yz(0.0, 1.0, FRONT, 1.0, x), albedo, g);
            return None;
        }
        let (y0, y1) = (hole.c1 - hole.side / 2.0, hole.c1 + hole.side / 2.0);
        let (z0, z1) = (hole.c2 - hole.side / 2.0, hole.c2 + hole.side / 2.0);
        self.wall_piece(Quad::rect_yz(0.0, y0, FRONT, 1.0, x), albedo, g);
        self.wall_piece(Quad::rect_yz(y1, 1.0, FRONT, 1.0, x), albedo, g);
        self.wall_piece(Quad::rect_yz(y0, y1, FRONT, z0, x), albedo, g);
        self.wall_piece(Quad::rect_yz(y0, y1, z1, 1.0, x), albedo, g);
        Some(Quad::rect_yz(y0, y1, z0, z1, x))
    }

    /// Light `light` reaches the room only through `hole` (if open).
    fn opening(&mut self, light: usize, hole: Option<Quad>) {
        let Some(quad) = hole else { return };
        let first = !self.openings.iter().any(|o| o.light == light);
        self.openings.push(Opening { light, quad });
        let bound = leave_bound(&self.lights[light].quad, &quad);
        let c = &mut self.leave_cos[light];
        *c = if first { bound } else { c.min(bound) };
    }

    /// Floor, ceiling, back and front of the camera room.
    fn room_shell(&mut self) {
        self.wall(Quad::rect_xz(0.0, 1.0, FRONT, 1.0, 0.0), WHITE);
        self.wall(Quad::rect_xz(0.0, 1.0, FRONT, 1.0, 1.0), WHITE);
        self.wall(Quad::rect_xy(0.0, 1.0, 0.0, 1.0, 1.0), WHITE);
        self.wall(Quad::rect_xy(0.0, 1.0, 0.0, 1.0, FRONT), WHITE);
    }

    /// A closed chamber `[x0,x1] × [0,1] × [0,1]` beside the room (its wall
    /// towards the room is the room's side wall), walls of albedo `albedo`,
    /// with a ceiling light.
    fn chamber(&mut self, x0: f64, x1: f64, outer_x: f64, albedo: Vec3, light_size: f64) {
        self.wall(Quad::rect_xz(x0, x1, 0.0, 1.0, 0.0), albedo);
        self.wall(Quad::rect_xz(x0, x1, 0.0, 1.0, 1.0), albedo);
        self.wall(Quad::rect_xy(x0, x1, 0.0, 1.0, 1.0), albedo);
        self.wall(Quad::rect_xy(x0, x1, 0.0, 1.0, 0.0), albedo);
        self.wall(Quad::rect_yz(0.0, 1.0, 0.0, 1.0, outer_x), albedo);
        self.ceiling_light((x0 + x1) / 2.0, 0.5, light_size);
    }

    /// The easy scene: the light on the camera room's own ceiling.
    pub fn open(width: usize, height: usize) -> PhotonScene {
        let mut s = PhotonScene::empty("open", width, height);
        s.room_shell();
        s.side_wall(0.0, Hole::NONE, GREEN);
        s.side_wall(1.0, Hole::NONE, RED);
        s.ceiling_light(0.5, 0.5, 0.25);
        s
    }

    /// The light in a closed black chamber beside the room (x < 0), reaching
    /// it only through a square hole of side `slit` centred at mid-height in
    /// the green dividing wall `x = 0`: only photons emitted straight at the
    /// hole get in (a pinhole image of the light on the floor, then indirect
    /// light in the room).
    pub fn slit(width: usize, height: usize, slit: f64) -> PhotonScene {
        let mut s = PhotonScene::empty("slit", width, height);
        s.room_shell();
        s.side_wall(1.0, Hole::NONE, RED);
        let hole = s.side_wall(
            0.0,
            Hole {
                c1: 0.5,
                c2: 0.5,
                side: slit,
            },
            GREEN,
        );
        s.chamber(-0.6, 0.0, -0.6, BLACK, SLIT_LAMP);
        s.opening(0, hole);
        s
    }

    /// The hole of `spot`: its centre and its quad.
    fn spot_hole() -> (Vec3, Quad) {
        let c = Vec3::new(0.0, 0.5, 0.5);
        let h = SPOT_HOLE / 2.0;
        (c, Quad::rect_yz(c.y - h, c.y + h, c.z - h, c.z + h, 0.0))
    }

    /// Unit direction from the `spot` lamp to its hole: the `slit` lamp's
    /// direction to its hole, so the beam lands on the same floor spot.
    fn spot_axis() -> Vec3 {
        Vec3::new(0.3, -0.5, 0.0).normalized()
    }

    /// The `spot` family member with emission cone cos θ ≥ `cos_max`: the
    /// camera room of `slit`, a hole of side [`SPOT_HOLE`] in its green wall,
    /// and behind it a black corridor with a small lamp [`SPOT_DISTANCE`]
    /// away, facing the hole. The lamp's radiance is the same for every cone
    /// (an intensity of radiance × area per steradian inside it), so its
    /// power grows with Ω while the light through the hole and the room's
    /// image stay the same; only V_c changes.
    pub fn spot(width: usize, height: usize, cos_max: f64) -> PhotonScene {
        assert!((0.0..1.0).contains(&cos_max), "cos_max {cos_max}");
        let mut s = PhotonScene::empty("spot", width, height);
        s.room_shell();
        s.side_wall(1.0, Hole::NONE, RED);
        let (c, _) = PhotonScene::spot_hole();
        let hole = s.side_wall(
            0.0,
            Hole {
                c1: c.y,
                c2: c.z,
                side: SPOT_HOLE,
            },
            GREEN,
        );
        debug_assert_eq!(hole, Some(PhotonScene::spot_hole().1));
        // The black corridor [−5.7, 0] × [0, 9.7] × [0, 1] around the lamp
        // at (−5.14, 9.07, 0.5): its side x = 0 is the room's wall below
        // y = 1 and a black panel above.
        let (x0, y1) = (-5.7, 9.7);
        s.wall(Quad::rect_xz(x0, 0.0, 0.0, 1.0, 0.0), BLACK);
        s.wall(Quad::rect_xz(x0, 0.0, 0.0, 1.0, y1), BLACK);
        s.wall(Quad::rect_xy(x0, 0.0, 0.0, y1, 0.0), BLACK);
        s.wall(Quad::rect_xy(x0, 0.0, 0.0, y1, 1.0), BLACK);
        s.wall(Quad::rect_yz(0.0, y1, 0.0, 1.0, x0), BLACK);
        s.wall(Quad::rect_yz(1.0, y1, 0.0, 1.0, 0.0), BLACK);
        // The lamp: a square facing the hole, centred SPOT_DISTANCE back
        // along the axis.
        let axis = PhotonScene::spot_axis();
        let centre = c - axis * SPOT_DISTANCE;
        let (t, b) = crate::render::sampling::frame(axis);
        let (t, b) = if t.cross(b).dot(axis) > 0.0 {
            (t, b)
        } else {
            (b, t)
        };
        let h = SPOT_LAMP / 2.0;
        let quad = Quad::new(centre - t * h - b * h, t * SPOT_LAMP, b * SPOT_LAMP);
        let emission = Emission::Cone { cos_max };
        let radiance = Vec3::splat(LIGHT_RADIANCE);
        s.lights.push(AreaLight {
            quad,
            radiance,
            emission,
        });
        s.leave_cos.push(-1.0);
        let g = s.next_group();
        s.quads.push(quad);
        s.surfaces.push(Surface::Emitter { radiance });
        s.groups.push(g);
        s.opening(0, hole);
        s
    }

    /// `slit` with the hole shut: no photon can reach the camera room.
    pub fn closed(width: usize, height: usize) -> PhotonScene {
        let mut s = PhotonScene::slit(width, height, 0.0);
        s.name = "closed".into();
        s
    }

    /// A chamber on each side, each with its own light and black walls (so
    /// only photons aimed straight at its hole get out, from the half of the
    /// light a baffle leaves in view); the hole of the
    /// x < 0 chamber low and near the front, the other high and near the
    /// back. Both lights have the same orientation, so the light-local
    /// coordinates of one hole's paths aim at a wall from the other light:
    /// the visible paths are two islands of primary sample space, apart in
    /// the light choice *and* the emission direction.
    pub fn two_slits(width: usize, height: usize, slit: f64) -> PhotonScene {
        let mut s = PhotonScene::empty("two-slits", width, height);
        s.room_shell();
        let hole0 = s.side_wall(
            0.0,
            Hole {
                c1: 0.35,
                c2: 0.35,
                side: slit,
            },
            GREEN,
        );
        let hole1 = s.side_wall(
            1.0,
            Hole {
                c1: 0.65,
                c2: 0.65,
                side: slit,
            },
            RED,
        );
        s.chamber(-0.6, 0.0, -0.6, BLACK, 0.3);
        s.chamber(1.0, 1.6, 1.6, BLACK, 0.3);
        s.opening(0, hole0);
        s.opening(1, hole1);
        // A black baffle hanging under each light's centre line: only the
        // half of the light nearer the room sees the hole, so the islands
        // also differ in the emission position (the near half of one light
        // is the far half of the other in light-local coordinates).
        for x in [-0.3, 1.3] {
            s.wall(Quad::rect_yz(0.6, 1.0, 0.0, 1.0, x), BLACK);
        }
        s
    }

    /// A scene by name: `open`, `slit`, `two-slits`, `closed`.
    pub fn by_name(name: &str, width: usize, height: usize, slit: f64) -> Option<PhotonScene> {
        match name {
            "open" => Some(PhotonScene::open(width, height)),
            "slit" => Some(PhotonScene::slit(width, height, slit)),
            "two-slits" => Some(PhotonScene::two_slits(width, height, slit)),
            "closed" => Some(PhotonScene::closed(width, height)),
            _ => None,
        }
    }

    /// Whether a photon of light `light` leaving along `ray` can reach a
    /// measurement point: a light with openings is sealed in a black chamber
    /// ([`Opening`]), so only a ray through one of them can.
    #[inline]
    pub fn may_leave(&self, light: usize, ray: &crate::render::geometry::Ray) -> bool {
        use crate::render::geometry::Intersect;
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
