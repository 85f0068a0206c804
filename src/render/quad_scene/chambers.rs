//! The photon scenes of slides 66–71: openings made by leaving a hole in a
//! wall, black light chambers behind them, and the camera that fixes the
//! measurement points.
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

use crate::render::camera::Camera;
use crate::render::geometry::{Quad, Vec3};
use crate::render::sampling::frame;

use super::{Emission, FRONT, Opening, QuadScene, RED, WHITE};

/// Albedo of the camera room's green wall (the other is [`RED`]). The
/// camera's "right" is forward × up = −x, so the red wall `x = 1` is on the
/// left of the image and the green wall `x = 0` (with the `slit` chamber
/// behind it) on the right.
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

/// A square opening in an axis-aligned wall: centre (in the wall's two free
/// coordinates) and side length; side 0 shuts it.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Hole {
    c1: f64,
    c2: f64,
    side: f64,
}

impl Hole {
    const NONE: Hole = Hole {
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

impl QuadScene {
    /// A photon scene's start: the camera in the room, off the room's axis
    /// ([`Camera::room`]), so that no pixel centre lands on a corner edge,
    /// where the hit could go to a chamber's coplanar wall behind it. It
    /// stands near the front wall and sees the part `z ≳ 0`, so paths are
    /// not lost through an open front.
    fn room_view(name: &str, width: usize, height: usize) -> QuadScene {
        QuadScene::empty(name, Camera::room(width, height))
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
    pub fn open(width: usize, height: usize) -> QuadScene {
        let mut s = QuadScene::room_view("open", width, height);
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
    pub fn slit(width: usize, height: usize, slit: f64) -> QuadScene {
        let mut s = QuadScene::room_view("slit", width, height);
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
    pub fn spot(width: usize, height: usize, cos_max: f64) -> QuadScene {
        assert!((0.0..1.0).contains(&cos_max), "cos_max {cos_max}");
        let mut s = QuadScene::room_view("spot", width, height);
        s.room_shell();
        s.side_wall(1.0, Hole::NONE, RED);
        let (c, _) = QuadScene::spot_hole();
        let hole = s.side_wall(
            0.0,
            Hole {
                c1: c.y,
                c2: c.z,
                side: SPOT_HOLE,
            },
            GREEN,
        );
        debug_assert_eq!(hole, Some(QuadScene::spot_hole().1));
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
        let axis = QuadScene::spot_axis();
        let centre = c - axis * SPOT_DISTANCE;
        let (t, b) = frame(axis);
        let (t, b) = if t.cross(b).dot(axis) > 0.0 {
            (t, b)
        } else {
            (b, t)
        };
        let h = SPOT_LAMP / 2.0;
        let quad = Quad::new(centre - t * h - b * h, t * SPOT_LAMP, b * SPOT_LAMP);
        s.add_light(quad, Emission::Cone { cos_max });
        s.opening(0, hole);
        s
    }

    /// `slit` with the hole shut: no photon can reach the camera room.
    pub fn closed(width: usize, height: usize) -> QuadScene {
        let mut s = QuadScene::slit(width, height, 0.0);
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
    pub fn two_slits(width: usize, height: usize, slit: f64) -> QuadScene {
        let mut s = QuadScene::room_view("two-slits", width, height);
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
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Groups and lights stay parallel to what they describe, and only the
    /// sealed scenes' lights have openings and a bound on leaving.
    #[test]
    fn openings_seal_their_lights() {
        let open = QuadScene::open(8, 8);
        assert_eq!(open.groups.len(), open.quads.len());
        assert!(open.openings.is_empty() && open.leave_cos == [-1.0]);
        let slit = QuadScene::slit(8, 8, 0.05);
        assert_eq!(slit.openings.len(), 1);
        assert!(slit.leave_cos[0] > 0.0);
        let two = QuadScene::two_slits(8, 8, 0.08);
        assert_eq!((two.lights.len(), two.openings.len()), (2, 2));
        let closed = QuadScene::closed(8, 8);
        assert!(closed.openings.is_empty() && closed.name == "closed");
        assert!(QuadScene::by_name("slit", 8, 8, 0.05).unwrap() == slit);
    }
}
