//! What the image chain moves and what it samples: the film sample `x =
//! (u, v, t)`, the state that carries its radiance, and the target `Y(L(x))`.

use crate::engine::Target;
use crate::render::splatting::Splattable;
use crate::render::{Film, Scene, Vec3, luminance};

/// A film sample: `u ∈ [0, W]`, `v ∈ [0, H]` in pixels, shutter time `t ∈ [0, 1]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Uvt {
    pub u: f64,
    pub v: f64,
    pub t: f64,
}

/// The chain's state: a film sample and its radiance `L(x)` (a deterministic
/// function of `x`, cached so it is traced once per proposal).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Shaded {
    pub x: Uvt,
    pub l: Vec3,
}

/// Image-space MLT targets the luminance of the radiance at (u, v, t).
impl Splattable for Shaded {
    #[inline(always)]
    fn target_value(&self) -> f64 {
        luminance(self.l)
    }
    #[inline(always)]
    fn splat(&self, film: &mut Film, weight: f64) {
        film.splat(self.x.u, self.x.v, self.l, weight);
    }
}

impl Shaded {
    #[inline(always)]
    pub fn trace(scene: &Scene, x: Uvt) -> Shaded {
        Shaded {
            x,
            l: scene.radiance(x.u, x.v, x.t),
        }
    }
}

/// The target `f(x) = Y(L(x))`, the luminance of the cached radiance.
#[derive(Clone, Copy, Debug, Default)]
pub struct Luminance;

impl Target<Shaded> for Luminance {
    #[inline(always)]
    fn f(&self, s: &Shaded) -> f64 {
        luminance(s.l)
    }
}
