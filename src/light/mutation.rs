//! Kelemen et al.'s mutations in primary sample space (slide 57): small
//! steps that perturb every coordinate of u with slide 44's exponential
//! distribution, and large steps that draw u afresh. Both are symmetric, so
//! the engine never asks for T.
//!
//! A state u here is a *prefix*: coordinates beyond `u.len()` are
//! independent uniforms that exist once a path reads them (see
//! [`crate::render::sampling::Lazy`]). That makes the large step the empty
//! prefix, every coordinate created fresh as the path asks for it, and lets
//! the small step perturb only the coordinates that exist: perturbing an
//! absent uniform coordinate on the circle gives a uniform coordinate,
//! which is what lazy creation draws.

use crate::engine::{Kinds, Mutation, Proposal};
use crate::error::{Result, ensure};
use crate::mutations::{circle_displacements, ln_mixture, on_atom, wrap01};
use crate::rng::{Generator, uniform};

/// Kelemen's smallest small-step size `s1` (unit-cube units). The step
/// constants live with the step, so that [`super::pssmlt`] depends on this
/// module and not the other way round.
pub const S1: f64 = 1.0 / 1024.0;
/// Kelemen's largest small-step size `s2`.
pub const S2: f64 = 1.0 / 64.0;
/// Probability of a large step (Kelemen's and pbrt's 0.3).
pub const P_LARGE: f64 = 0.3;

/// One coordinate's small step: `u' = wrap(u ± Δ)` with
/// `Δ = s2 · exp(−ln(s2/s1) · ξ)`, so `|Δ|` has density `1 / (Δ ln(s2/s1))`
/// on `[s1, s2]` (slide 44's `r = r_max e^(−log(r_max/r_min) ξ)`), and either
/// sign with probability ½. Symmetric: `Δ` and `−Δ` are equally likely, and
/// wrapping is a translation of the circle `[0, 1)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SmallStep {
    s2: f64,
    /// `ln s2 − ln s1` (finite where `s2 / s1` might overflow).
    ln_ratio: f64,
}

impl SmallStep {
    /// Requires `0 < s1 ≤ s2 ≤ 1`; `s1 = s2` is a fixed size.
    pub fn new(s1: f64, s2: f64) -> Result<SmallStep> {
        ensure(s1 > 0.0 && s1.is_finite(), || {
            format!("s1 must be > 0 and finite, got {s1}")
        })?;
        ensure(s2 >= s1 && s2 <= 1.0, || {
            format!("s2 must be in s1..=1 = {s1}..=1, got {s2}")
        })?;
        Ok(SmallStep {
            s2,
            ln_ratio: s2.ln() - s1.ln(),
        })
    }
    pub fn s1(&self) -> f64 {
        self.s2 * (-self.ln_ratio).exp()
    }
    pub fn s2(&self) -> f64 {
        self.s2
    }
    /// `|Δ|(ξ)` for `ξ ∈ [0, 1)`: in `(s1, s2]`.
    #[inline(always)]
    pub fn size(&self, xi: f64) -> f64 {
        self.s2 * (-self.ln_ratio * xi).exp()
    }
    /// ln of the density of `v = wrap(u ± Δ)` on the circle: both
    /// displacements that reach v, each `1 / (2 r ln(s2/s1))` where
    /// `r ∈ [s1, s2]`; a fixed size is an atom (+inf) at `r = s2`.
    pub fn ln_density(&self, u: f64, v: f64) -> f64 {
        let mut density = 0.0;
        for r in circle_displacements(u, v) {
            if self.ln_ratio == 0.0 {
                if on_atom(r, self.s2, 1.0) {
                    return f64::INFINITY;
                }
            } else if r >= self.s1() && r <= self.s2 {
                density += 1.0 / (2.0 * r * self.ln_ratio);
            }
        }
        density.ln()
    }
    /// `wrap(u ± Δ)`.
    #[inline(always)]
    pub fn perturb(&self, u: f64, rng: &mut Generator) -> f64 {
        use rand::Rng as _;
        // 53 bits for ξ, the lowest bit for the sign.
        let bits = rng.next_u64();
        let delta = self.size((bits >> 11) as f64 * (1.0 / (1u64 << 53) as f64));
        wrap01(if bits & 1 == 0 { u + delta } else { u - delta })
    }
}

/// Slide 57's mixture: with probability `p_large` a large step (u drawn
/// afresh: the empty prefix), else a small step of every coordinate.
/// Kinds: 0 = large, 1 = small.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Kelemen {
    pub p_large: f64,
    pub small: SmallStep,
}

impl Kelemen {
    pub fn new(s1: f64, s2: f64, p_large: f64) -> Result<Kelemen> {
        ensure((0.0..=1.0).contains(&p_large), || {
            format!("p_large must be a probability in [0, 1], got {p_large}")
        })?;
        Ok(Kelemen {
            p_large,
            small: SmallStep::new(s1, s2)?,
        })
    }
}

impl Default for Kelemen {
    fn default() -> Kelemen {
        Kelemen::new(S1, S2, P_LARGE).expect("Kelemen's defaults are valid")
    }
}

impl Mutation<Vec<f64>> for Kelemen {
    fn is_symmetric(&self) -> bool {
        true
    }

    #[inline]
    fn propose(&self, u: &Vec<f64>, rng: &mut Generator) -> Proposal<Vec<f64>> {
        if uniform(rng) < self.p_large {
            return Proposal {
                // Capacity only: the path will create about as many.
                state: Vec::with_capacity(u.len()),
                kind: 0,
            };
        }
        let mut v = Vec::with_capacity(u.len());
        v.extend(u.iter().map(|&x| self.small.perturb(x, rng)));
        Proposal { state: v, kind: 1 }
    }

    /// `T(u → v) = p_large + (1 − p_large)·Π_i T_small(u_i → v_i)` over the
    /// coordinates both prefixes hold: beyond them a coordinate is a fresh
    /// uniform under either step, density 1.
    fn ln_density(&self, u: &Vec<f64>, v: &Vec<f64>) -> f64 {
        let small: f64 = u
            .iter()
            .zip(v)
            .map(|(&a, &b)| self.small.ln_density(a, b))
            .sum();
        ln_mixture([(self.p_large, 0.0), (1.0 - self.p_large, small)])
    }

    fn kinds(&self) -> Kinds {
        Kinds::new(&["large step", "small step"])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::stream;

    #[test]
    fn small_step_validates_and_stays_on_the_circle() {
        assert!(SmallStep::new(0.0, 0.1).is_err());
        assert!(SmallStep::new(0.2, 0.1).is_err());
        assert!(SmallStep::new(0.1, 1.5).is_err());
        assert!(SmallStep::new(f64::NAN, 0.1).is_err());
        assert!(Kelemen::new(S1, S2, -0.1).is_err());
        let s = SmallStep::new(S1, S2).unwrap();
        assert!((s.s1() - S1).abs() < 1e-15 && s.s2() == S2);
        assert_eq!(s.size(0.0), S2);
        let fixed = SmallStep::new(0.25, 0.25).unwrap();
        assert_eq!((fixed.size(0.0), fixed.size(0.9)), (0.25, 0.25));
        let mut rng = stream(3, 0);
        for &u in &[0.0, 1e-9, 0.5, 1.0 - 1e-12] {
            for _ in 0..1000 {
                let v = s.perturb(u, &mut rng);
                assert!((0.0..1.0).contains(&v), "{u} -> {v}");
            }
        }
        let m = Kelemen::new(S1, S2, 1.0).unwrap();
        assert!(m.propose(&vec![0.5; 4], &mut rng).state.is_empty());
    }

    #[test]
    fn the_small_step_has_its_density_around_the_circle() {
        use crate::testing::proposals_fit_density;
        let s = SmallStep::new(0.01, 0.3).unwrap();
        // Near 0, so half the steps wrap round.
        let u = 0.05;
        let hints: Vec<f64> = [-0.3, -0.01, 0.0, 0.01, 0.3]
            .iter()
            .map(|d| wrap01(u + d))
            .collect();
        let fit = |density: &dyn Fn(f64) -> f64| {
            proposals_fit_density(
                |r| s.perturb(u, r),
                density,
                (0.0, 1.0),
                &hints,
                40,
                200_000,
                9,
            )
            .p_value
        };
        let p = fit(&|v| s.ln_density(u, v).exp());
        assert!(p > 1e-3, "p = {p}");
        // Without the steps that wrapped, mass is missing.
        let unwrapped = |v: f64| {
            let r = (v - u).abs();
            if (0.01..=0.3).contains(&r) {
                1.0 / (2.0 * r * s.ln_ratio)
            } else {
                0.0
            }
        };
        let q = fit(&unwrapped);
        assert!(q < 1e-6, "q = {q}");

        let fixed = SmallStep::new(0.25, 0.25).unwrap();
        let v = fixed.perturb(0.9, &mut stream(1, 0));
        assert_eq!(fixed.ln_density(0.9, v), f64::INFINITY);
        assert_eq!(fixed.ln_density(0.9, 0.5), f64::NEG_INFINITY);
    }

    #[test]
    fn kelemen_mixes_the_large_and_the_small_step_over_the_common_prefix() {
        let m = Kelemen::new(0.01, 0.3, 0.25).unwrap();
        let (u, v) = (vec![0.5, 0.2], vec![0.6, 0.15, 0.9]);
        let small = (m.small.ln_density(0.5, 0.6) + m.small.ln_density(0.2, 0.15)).exp();
        let t = m.ln_density(&u, &v).exp();
        assert!((t - (0.25 + 0.75 * small)).abs() < 1e-12 * t, "{t}");
        // Out of the small step's reach only the large step remains.
        assert!((m.ln_density(&u, &vec![0.5, 0.9]) - 0.25f64.ln()).abs() < 1e-15);
        // 200 coordinates: a small-step density far beyond e^709, finite.
        let long = vec![0.5; 200];
        let near: Vec<f64> = long.iter().map(|x| x + 0.011).collect();
        assert!(m.ln_density(&long, &near).is_finite());
    }
}
