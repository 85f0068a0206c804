//! The light-transport scenes of slides 58–61: one one-sided Lambertian
//! light each.
//!
//! `door`, `door_seen` and `door_lit_inside` share their geometry: a camera
//! room `A = [0,1] × [0,1] × [−1.3, 1]` and beside it, behind the wall
//! `x = 1`, a second room `B = [1,2] × [0,1] × [0,1]`. The rooms are joined
//! by a doorway in that wall whose door leaf is swung into `A` just far
//! enough to leave a gap of width `gap` between its free edge and the jamb.
//! The camera room holds a few diffuse objects (a table on a column, two
//! blocks), so that noise reads against structure. What differs is where
//! the light is and what the camera sees:
//! - `door` (Veach's scene of slides 60–61): the light on `B`'s ceiling,
//!   the camera by the door wall looking across `A` away from the door, so
//!   it sees only the camera room — lit by light that came through the gap
//!   (a streak on the floor near the door, the rest after bounces) — and
//!   neither the gap nor the lit room behind it. A shadow ray from almost
//!   any point the camera sees is blocked by the wall or the leaf, and a
//!   camera path reaches the light only through the gap.
//! - `door_seen`: the same light, with the camera at the front wall looking
//!   down the room, so that it sees the doorway and, through the gap, a
//!   sliver of the lit next room: a few pixels hold most of the image's
//!   light (the counterexample to the slide's set-up).
//! - `door_lit_inside`: the light on `A`'s ceiling, behind `door_seen`'s
//!   camera's field of view, so direct light dominates and every shadow ray
//!   from the visible walls succeeds (the light-transport experiments'
//!   `open` setting).
//!
//! `tiny` is a small closed box with a ceiling light and a panel that shades
//! part of the floor, for tests.

use crate::error::{Result, ensure};
use crate::render::camera::Camera;
use crate::render::geometry::{Quad, Vec3, closest_hit};

use super::{FRONT, QuadScene, RED, WHITE};

/// A wooden door leaf.
const WOOD: Vec3 = Vec3::new(0.45, 0.3, 0.18);
/// Side of the square light.
const LIGHT_SIZE: f64 = 0.3;
/// The doorway in the wall `x = 1`: `z ∈ [DOOR_Z0, DOOR_Z0 + DOOR_WIDTH]`,
/// `y ∈ [0, DOOR_HEIGHT]`.
const DOOR_Z0: f64 = 0.2;
/// Width of the doorway and of its leaf: the largest allowed gap.
pub const DOOR_WIDTH: f64 = 0.4;
const DOOR_HEIGHT: f64 = 0.8;
/// Default gap between the door's free edge and the jamb: 5% of the door's
/// width, a door barely open.
pub const DEFAULT_GAP: f64 = 0.02;
/// The table's top, the blocks' colours.
const TABLE: Vec3 = Vec3::new(0.55, 0.42, 0.3);
const BLUE: Vec3 = Vec3::new(0.2, 0.3, 0.6);
const OCHRE: Vec3 = Vec3::new(0.7, 0.5, 0.15);

/// Which room holds the light of the two-room scenes, and where the camera
/// looks from.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Setup {
    /// Light in `B`; camera by the door wall, the gap out of view.
    GapHidden,
    /// Light in `B`; camera at the front wall, the gap in view.
    GapSeen,
    /// Light in `A`; camera as for `GapSeen`.
    LightInside,
}

impl QuadScene {
    /// An axis-aligned box on `[x0,x1] × [y0,y1] × [z0,z1]`: its top and
    /// the sides not listed in `skip` (0: x = x0, 1: x = x1, 2: z = z0,
    /// 3: z = z1), never a bottom: every box stands on the floor, and a side
    /// against a wall would only cost intersection tests.
    fn block(&mut self, x: (f64, f64), y: (f64, f64), z: (f64, f64), skip: &[usize], albedo: Vec3) {
        let sides = [
            Quad::rect_yz(y.0, y.1, z.0, z.1, x.0),
            Quad::rect_yz(y.0, y.1, z.0, z.1, x.1),
            Quad::rect_xy(x.0, x.1, y.0, y.1, z.0),
            Quad::rect_xy(x.0, x.1, y.0, y.1, z.1),
        ];
        for (k, q) in sides.into_iter().enumerate() {
            if !skip.contains(&k) {
                self.wall(q, albedo);
            }
        }
        self.wall(Quad::rect_xz(x.0, x.1, z.0, z.1, y.1), albedo);
    }

    /// The camera room's furniture, all in `door`'s view: a table (a thin
    /// two-sided top on a column of two crossed panels) and two blocks, one
    /// against the wall x = 0. Eleven quads: every quad costs every ray a
    /// test, so the objects are as few faces as still read as solids.
    fn furniture(&mut self) {
        let (y_top, x_mid, z_mid) = (0.31, 0.42, -0.575);
        self.wall(Quad::rect_xz(0.22, 0.62, -0.8, -0.35, y_top), TABLE);
        self.wall(
            Quad::rect_yz(0.0, y_top, z_mid - 0.06, z_mid + 0.06, x_mid),
            TABLE,
        );
        self.wall(
            Quad::rect_xy(x_mid - 0.06, x_mid + 0.06, 0.0, y_top, z_mid),
            TABLE,
        );
        self.block((0.12, 0.32), (0.0, 0.18), (-0.2, 0.0), &[], BLUE);
        self.block((0.0, 0.16), (0.0, 0.45), (-0.75, -0.6), &[0], OCHRE);
    }

    /// The two rooms, the doorway and the leaf (see the module docs).
    fn two_rooms(name: &str, width: usize, height: usize, gap: f64, at: Setup) -> Result<Self> {
        ensure(gap.is_finite() && (0.0..=DOOR_WIDTH).contains(&gap), || {
            format!("door gap must be in 0..={DOOR_WIDTH}, got {gap}")
        })?;
        ensure(width > 0 && height > 0, || {
            format!("film must have pixels, got {width}×{height}")
        })?;
        let camera = match at {
            // By the door wall, a little in front of the doorway, looking
            // across the room at the wall x = 0: the wall x = 1 (doorway,
            // leaf, gap) is behind the camera.
            Setup::GapHidden => Camera::look_at(
                Vec3::new(0.96, 0.55, -0.45),
                Vec3::new(0.0, 0.22, -0.42),
                Vec3::new(0.0, 1.0, 0.0),
                52.0,
                width,
                height,
            ),
            Setup::GapSeen | Setup::LightInside => Camera::room(width, height),
        };
        let mut s = QuadScene::empty(name, camera);
        // Order matters for speed only: a shadow ray stops at the first
        // occluder it finds, and from the camera room the light in the next
        // room is almost always behind the wall x = 1 or the leaf, so they
        // come first.
        // The wall x = 1 around the doorway: before it, after it, the lintel.
        let (z0, z1) = (DOOR_Z0, DOOR_Z0 + DOOR_WIDTH);
        s.wall(Quad::rect_yz(0.0, 1.0, FRONT, z0, 1.0), WHITE);
        s.wall(Quad::rect_yz(0.0, 1.0, z1, 1.0, 1.0), WHITE);
        s.wall(Quad::rect_yz(DOOR_HEIGHT, 1.0, z0, z1, 1.0), WHITE);
        // The leaf, hinged at the far jamb (x = 1, z = z1) and swung into the
        // camera room by θ; its free edge is 2·D·sin(θ/2) = gap from the
        // near jamb (x = 1, z = z0).
        let theta = 2.0 * (gap / (2.0 * DOOR_WIDTH)).asin();
        s.wall(
            Quad::new(
                Vec3::new(1.0, 0.0, z1),
                Vec3::new(0.0, DOOR_HEIGHT, 0.0),
                Vec3::new(-theta.sin(), 0.0, -theta.cos()) * DOOR_WIDTH,
            ),
            WOOD,
        );
        // Camera room: floor, ceiling, far and front walls, the wall x = 0.
        s.wall(Quad::rect_xz(0.0, 1.0, FRONT, 1.0, 0.0), WHITE);
        s.wall(Quad::rect_xz(0.0, 1.0, FRONT, 1.0, 1.0), WHITE);
        s.wall(Quad::rect_xy(0.0, 1.0, 0.0, 1.0, 1.0), WHITE);
        s.wall(Quad::rect_xy(0.0, 1.0, 0.0, 1.0, FRONT), WHITE);
        s.wall(Quad::rect_yz(0.0, 1.0, FRONT, 1.0, 0.0), WHITE);
        // The next room: floor, ceiling, its two walls along x, the far wall.
        s.wall(Quad::rect_xz(1.0, 2.0, 0.0, 1.0, 0.0), WHITE);
        s.wall(Quad::rect_xz(1.0, 2.0, 0.0, 1.0, 1.0), WHITE);
        s.wall(Quad::rect_xy(1.0, 2.0, 0.0, 1.0, 0.0), WHITE);
        s.wall(Quad::rect_xy(1.0, 2.0, 0.0, 1.0, 1.0), WHITE);
        s.wall(Quad::rect_yz(0.0, 1.0, 0.0, 1.0, 2.0), WHITE);
        s.furniture();
        match at {
            // Behind the camera's view of the ceiling (it sees z ≳ 0).
            Setup::LightInside => s.ceiling_light(0.5, -0.3, LIGHT_SIZE),
            Setup::GapHidden | Setup::GapSeen => s.ceiling_light(1.5, 0.5, LIGHT_SIZE),
        }
        Ok(s)
    }

    /// Veach's door scene: the light in the next room, reaching the camera
    /// room only through a gap of width `gap` (0 ..= [`DOOR_WIDTH`]; 0 shuts
    /// the door and leaves the camera room black); the camera sees only the
    /// camera room.
    pub fn door(width: usize, height: usize, gap: f64) -> Result<QuadScene> {
        QuadScene::two_rooms("door", width, height, gap, Setup::GapHidden)
    }

    /// The door scene seen from the front wall: the gap and a sliver of the
    /// lit next room are in view.
    pub fn door_seen(width: usize, height: usize, gap: f64) -> Result<QuadScene> {
        QuadScene::two_rooms("door_seen", width, height, gap, Setup::GapSeen)
    }

    /// The same rooms with the light on the camera room's ceiling, seen as
    /// `door_seen` sees them.
    pub fn door_lit_inside(width: usize, height: usize, gap: f64) -> Result<QuadScene> {
        QuadScene::two_rooms("door_lit_inside", width, height, gap, Setup::LightInside)
    }

    /// A closed box `[0,1] × [0,1] × [−0.2, 1]` at 16 × 12 pixels: a red wall,
    /// a ceiling light and a horizontal panel under part of it, so direct
    /// light has a shadow and indirect light a colour.
    pub fn tiny() -> QuadScene {
        let camera = Camera::look_at(
            Vec3::new(0.5, 0.48, -0.15),
            Vec3::new(0.5, 0.45, 1.0),
            Vec3::new(0.0, 1.0, 0.0),
            70.0,
            16,
            12,
        );
        let mut s = QuadScene::empty("tiny", camera);
        s.wall(Quad::rect_xz(0.0, 1.0, -0.2, 1.0, 0.0), WHITE);
        s.wall(Quad::rect_xz(0.0, 1.0, -0.2, 1.0, 1.0), WHITE);
        s.wall(Quad::rect_xy(0.0, 1.0, 0.0, 1.0, 1.0), WHITE);
        s.wall(Quad::rect_xy(0.0, 1.0, 0.0, 1.0, -0.2), WHITE);
        s.wall(Quad::rect_yz(0.0, 1.0, -0.2, 1.0, 0.0), WHITE);
        s.wall(Quad::rect_yz(0.0, 1.0, -0.2, 1.0, 1.0), RED);
        s.wall(Quad::rect_xz(0.2, 0.55, 0.35, 0.75, 0.55), WHITE);
        s.ceiling_light(0.5, 0.5, LIGHT_SIZE);
        s
    }

    /// Pixels that see only the camera room (`x ≤ 1`): every one of the
    /// `sub × sub` rays through a grid of points of the pixel first hits
    /// the camera room (or nothing), so a pixel that straddles the doorway's
    /// edge is not room.
    pub fn room_mask(&self, sub: usize) -> Vec<bool> {
        let (w, h) = (self.width(), self.height());
        let sub = sub.max(1);
        (0..h)
            .flat_map(|k| (0..w).map(move |i| (i, k)))
            .map(|(i, k)| {
                (0..sub * sub).all(|s| {
                    let fx = i as f64 + ((s % sub) as f64 + 0.5) / sub as f64;
                    let fy = k as f64 + ((s / sub) as f64 + 0.5) / sub as f64;
                    let ray = self.camera.ray(fx, fy);
                    closest_hit(&self.quads, &ray, 1e-9, f64::INFINITY)
                        .is_none_or(|(_, t)| ray.at(t).x <= 1.0 + 1e-9)
                })
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gap_is_checked_and_changes_the_fingerprint() {
        assert!(QuadScene::door(8, 6, -0.01).is_err());
        assert!(QuadScene::door(8, 6, DOOR_WIDTH + 0.01).is_err());
        assert!(QuadScene::door(8, 6, f64::NAN).is_err());
        assert!(QuadScene::by_name("attic", 8, 6, 0.1).is_err());
        let a = QuadScene::door(8, 6, 0.02).unwrap();
        assert_eq!(
            a.fingerprint(),
            QuadScene::door(8, 6, 0.02).unwrap().fingerprint()
        );
        assert_ne!(
            a.fingerprint(),
            QuadScene::door(8, 6, 0.03).unwrap().fingerprint()
        );
        assert_ne!(
            a.fingerprint(),
            QuadScene::door_lit_inside(8, 6, 0.02)
                .unwrap()
                .fingerprint()
        );
        assert_ne!(
            a.fingerprint(),
            QuadScene::door(9, 6, 0.02).unwrap().fingerprint()
        );
    }

    /// `door` sees the camera room alone; `door_seen` sees through the gap.
    #[test]
    fn door_hides_the_gap_and_door_seen_shows_it() {
        let door = QuadScene::door(64, 48, 0.2).unwrap();
        assert!(door.room_mask(3).iter().all(|&b| b));
        let seen = QuadScene::door_seen(64, 48, 0.2).unwrap();
        assert!(seen.room_mask(3).iter().any(|&b| !b));
    }

    /// Every light-transport scene has the one light its renderers sample,
    /// and its face is the last quad (so the light is found last by a
    /// shadow ray's occlusion scan, and the quad order is the one the
    /// pinned pixels were made with).
    #[test]
    fn one_light_whose_face_is_the_last_quad() {
        for s in [
            QuadScene::tiny(),
            QuadScene::door(8, 6, 0.02).unwrap(),
            QuadScene::door_seen(8, 6, 0.02).unwrap(),
            QuadScene::door_lit_inside(8, 6, 0.02).unwrap(),
        ] {
            assert_eq!(s.lights.len(), 1);
            assert_eq!(s.quads.last(), Some(&s.light().quad));
            assert!(s.openings.is_empty() && s.leave_cos == [-1.0]);
            assert_eq!(s.groups.len(), s.quads.len());
        }
    }
}
