//! Bidirectional samples as a function of primary sample space: the path
//! function PSSMLT over BDPT mutates (Kelemen et al. 2002 ran theirs over a
//! bidirectional sampler). One point u drives both walks, its two streams
//! interleaved (see [`super`]); the state is u with everything the sample
//! splats, and the chain's target is the luminance of it all, the
//! MIS-weighted sum over every strategy.

use crate::render::Film;
use crate::render::geometry::Vec3;
use crate::render::splatting::Splattable;
use crate::rng::{Generator, uniform};

use super::super::pssmlt::PathSpace;
use super::{Bdpt, Streams, sample};
use crate::render::QuadScene;

/// A stored prefix u read as two interleaved streams: stream `s`'s k-th
/// coordinate is `u[2k + s]`. A coordinate beyond the prefix is drawn when
/// first read, and any gap before it filled with fresh uniforms too (they
/// are independent uniforms under the target, being unread).
struct Interleaved<'a> {
    u: &'a mut Vec<f64>,
    rng: &'a mut Generator,
    k: [usize; 2],
    /// One past the highest index read.
    read: usize,
}

impl Streams for Interleaved<'_> {
    #[inline(always)]
    fn next(&mut self, stream: usize) -> f64 {
        let i = 2 * self.k[stream] + stream;
        self.k[stream] += 1;
        while self.u.len() <= i {
            self.u.push(uniform(self.rng));
        }
        self.read = self.read.max(i + 1);
        self.u[i]
    }
}

/// The chain's state: the prefix u and what its bidirectional sample splats.
#[derive(Clone, Debug, PartialEq)]
pub struct BidirectionalSample {
    pub u: Vec<f64>,
    /// The camera walk's film point and the `t ≥ 2` strategies' sum there.
    pub film: (f64, f64),
    pub camera: Vec3,
    /// The light tracing (`t = 1`) splats: film point and radiance.
    pub splats: Vec<(f64, f64, Vec3)>,
    /// The luminance of all of it, the chain's target.
    pub y: f64,
}

impl Splattable for BidirectionalSample {
    #[inline(always)]
    fn target_value(&self) -> f64 {
        self.y
    }
    #[inline]
    fn splat(&self, film: &mut Film, weight: f64) {
        film.splat(self.film.0, self.film.1, self.camera, weight);
        for &(u, v, c) in &self.splats {
            film.splat(u, v, c, weight);
        }
    }
}

/// Bidirectional samples of `scene`, weighted as `bdpt` says.
#[derive(Clone, Copy, Debug)]
pub struct Bidirectional<'s> {
    pub scene: &'s QuadScene,
    pub bdpt: Bdpt,
}

impl PathSpace for Bidirectional<'_> {
    type State = BidirectionalSample;
    fn scene(&self) -> &QuadScene {
        self.scene
    }
    #[inline]
    fn trace(&self, mut u: Vec<f64>, rng: &mut Generator) -> BidirectionalSample {
        let mut splats = Vec::new();
        let mut c = Interleaved {
            u: &mut u,
            rng,
            k: [0, 0],
            read: 0,
        };
        let v = sample(self.scene, self.bdpt, &mut c, |x, y, l| {
            splats.push((x, y, l))
        });
        let read = c.read;
        u.truncate(read);
        BidirectionalSample {
            u,
            film: v.film,
            camera: v.camera,
            splats,
            y: v.y,
        }
    }
    #[inline(always)]
    fn prefix(s: &BidirectionalSample) -> &Vec<f64> {
        &s.u
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::stream;

    /// A prefix traced again is the same sample, and the empty prefix is a
    /// fresh one: the large step is a bidirectional sample of its own.
    #[test]
    fn a_prefix_traced_again_is_the_same_sample() {
        let scene = QuadScene::tiny();
        let space = Bidirectional {
            scene: &scene,
            bdpt: Bdpt::default(),
        };
        let mut rng = stream(3, 0);
        for _ in 0..200 {
            let a = space.trace(Vec::new(), &mut rng);
            let b = space.trace(a.u.clone(), &mut stream(99, 0));
            assert_eq!(a, b);
            assert!(
                a.u.len() >= 4,
                "the film point and the light point at least"
            );
        }
    }
}
