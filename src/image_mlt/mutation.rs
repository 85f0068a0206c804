//! Mutations of a film sample: a completely new `(u, v, t)`, or a local
//! perturbation — a fixed box, or the exponentially distributed step whose
//! radius and time step are [`ExpStep`]s. All of them are symmetric.
//! Proposals outside Ω are not wrapped: `L = 0` there, so the engine rejects
//! them (`a = 0`).

use crate::engine::{Kinds, Mutation, Proposal};
use crate::mutations::{ExpStep, ln_mixture, on_atom};
use crate::render::Scene;
use crate::rng::{Generator, uniform};

use super::state::{Shaded, Uvt};

/// The exponential perturbation's two step sizes: the radius `r` of the
/// `(u, v)` step and `|dt|`, each `max·e^(−ln(max/min)ξ)` (density ∝ 1/r on
/// `[min, max]`), i.e. each an [`ExpStep`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExpScale {
    pub r: ExpStep,
    pub t: ExpStep,
}

impl ExpScale {
    /// Requires `0 < min ≤ max < ∞` for both pairs; `min = max` is a fixed
    /// size. Messages name `rmin`, `rmax`, `tmin`, `tmax`.
    pub fn new(rmin: f64, rmax: f64, tmin: f64, tmax: f64) -> Result<Self, String> {
        Ok(ExpScale {
            r: ExpStep::new(rmin, rmax).map_err(|e| e.to_string())?,
            t: ExpStep::of("t", tmin, tmax).map_err(|e| e.to_string())?,
        })
    }
    pub fn rmin(&self) -> f64 {
        self.r.rmin()
    }
    pub fn rmax(&self) -> f64 {
        self.r.rmax()
    }
    pub fn tmin(&self) -> f64 {
        self.t.rmin()
    }
    pub fn tmax(&self) -> f64 {
        self.t.rmax()
    }
    /// `r(ξ)` for `ξ ∈ [0, 1)`: in `(rmin, rmax]`.
    #[inline(always)]
    pub fn radius(&self, xi: f64) -> f64 {
        self.r.radius(xi)
    }
    /// `|dt|(ξ)` for `ξ ∈ [0, 1)`: in `(tmin, tmax]`.
    #[inline(always)]
    pub fn time(&self, xi: f64) -> f64 {
        self.t.radius(xi)
    }
    /// `E[r] = (rmax − rmin) / ln(rmax/rmin)` (`rmax` when they are equal).
    pub fn mean_radius(&self) -> f64 {
        self.r.mean()
    }
}

/// The local (small-step) mutation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Local {
    /// `u' = u + du(2ξ−1)`, `v' = v + du(2ξ−1)`, `t' = t + dt(2ξ−1)`.
    Fixed { du: f64, dt: f64 },
    /// `(u, v) += r(sin θ, cos θ)`, `θ = 2πξ`, `t ± |dt|`.
    Exp(ExpScale),
}

impl Local {
    /// ln of the perturbation's density at `y`: a box `1/(8 du² dt)`; the
    /// exponential step `1/(2π r² ln(rmax/rmin))` in (u, v) (density ∝ 1/r
    /// in r, spread over the circle of length 2πr) times `1/(2|dt| ln(tmax/tmin))`
    /// in t. A fixed radius or time step is singular there: +inf on it.
    pub fn ln_density(&self, x: &Uvt, y: &Uvt) -> f64 {
        let (du, dv, dt) = (y.u - x.u, y.v - x.v, y.t - x.t);
        match *self {
            Local::Fixed { du: h, dt: k } => {
                if du.abs() <= h && dv.abs() <= h && dt.abs() <= k {
                    -(8.0 * h * h * k).ln()
                } else {
                    f64::NEG_INFINITY
                }
            }
            Local::Exp(e) => {
                let r = du.hypot(dv);
                let scale = x.u.abs().max(x.v.abs()).max(y.u.abs()).max(y.v.abs());
                let ln_r = if e.r.ln_ratio() == 0.0 {
                    if on_atom(r, e.r.rmax(), scale) {
                        f64::INFINITY
                    } else {
                        f64::NEG_INFINITY
                    }
                } else if r >= e.rmin() && r <= e.rmax() {
                    -(std::f64::consts::TAU * r * r * e.r.ln_ratio()).ln()
                } else {
                    f64::NEG_INFINITY
                };
                // The time step is slide 44's 1D step, ExpStep's own density.
                ln_r + e.t.ln_density(&x.t, &y.t)
            }
        }
    }

    /// `x` moved by the perturbation.
    #[inline(always)]
    pub fn perturb(&self, x: &Uvt, rng: &mut Generator) -> Uvt {
        match *self {
            Local::Fixed { du, dt } => Uvt {
                u: x.u + du * (2.0 * uniform(rng) - 1.0),
                v: x.v + du * (2.0 * uniform(rng) - 1.0),
                t: x.t + dt * (2.0 * uniform(rng) - 1.0),
            },
            Local::Exp(e) => {
                let r = e.radius(uniform(rng));
                let (sin, cos) = (std::f64::consts::TAU * uniform(rng)).sin_cos();
                let (xi, minus) = crate::rng::uniform_and_sign(rng);
                let dt = e.time(xi);
                Uvt {
                    u: x.u + r * sin,
                    v: x.v + r * cos,
                    t: if minus { x.t - dt } else { x.t + dt },
                }
            }
        }
    }
}

/// A completely new `(u, v, t)` with probability `p_new`, else the local
/// mutation. Both are symmetric, so the mixture is (kinds: 0 = new, 1 = local).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Strategy {
    pub p_new: f64,
    pub local: Local,
    width: f64,
    height: f64,
}

impl Strategy {
    pub fn new(scene: &Scene, p_new: f64, local: Local) -> Strategy {
        Strategy {
            p_new,
            local,
            width: scene.width() as f64,
            height: scene.height() as f64,
        }
    }

    /// A uniform point of Ω.
    #[inline(always)]
    pub fn fresh(width: f64, height: f64, rng: &mut Generator) -> Uvt {
        Uvt {
            u: width * uniform(rng),
            v: height * uniform(rng),
            t: uniform(rng),
        }
    }
}

impl Mutation<Uvt> for Strategy {
    fn is_symmetric(&self) -> bool {
        true
    }

    #[inline(always)]
    fn propose(&self, x: &Uvt, rng: &mut Generator) -> Proposal<Uvt> {
        if uniform(rng) < self.p_new {
            return Proposal {
                state: Strategy::fresh(self.width, self.height, rng),
                kind: 0,
            };
        }
        Proposal {
            state: self.local.perturb(x, rng),
            kind: 1,
        }
    }

    /// `T(x → y) = p_new/|Ω| + (1 − p_new)·T_local(x → y)`, |Ω| = W·H·1.
    fn ln_density(&self, x: &Uvt, y: &Uvt) -> f64 {
        let inside = (0.0..=self.width).contains(&y.u)
            && (0.0..=self.height).contains(&y.v)
            && (0.0..=1.0).contains(&y.t);
        let ln_new = if inside {
            -(self.width * self.height).ln()
        } else {
            f64::NEG_INFINITY
        };
        ln_mixture([
            (self.p_new, ln_new),
            (1.0 - self.p_new, self.local.ln_density(x, y)),
        ])
    }

    fn kinds(&self) -> Kinds {
        match self.local {
            Local::Fixed { .. } => Kinds::new(&["new (u,v,t)", "perturb"]),
            Local::Exp(_) => Kinds::new(&["new (u,v,t)", "exponential"]),
        }
    }
}

/// Lifts a mutation of `Uvt` to the traced state: the proposal's radiance is
/// computed once, here.
#[derive(Clone, Copy, Debug)]
pub struct Traced<'s, M> {
    pub scene: &'s Scene,
    pub m: M,
}

impl<M: Mutation<Uvt>> Mutation<Shaded> for Traced<'_, M> {
    #[inline(always)]
    fn propose(&self, s: &Shaded, rng: &mut Generator) -> Proposal<Shaded> {
        let p = self.m.propose(&s.x, rng);
        Proposal {
            state: Shaded::trace(self.scene, p.state),
            kind: p.kind,
        }
    }
    fn ln_density(&self, a: &Shaded, b: &Shaded) -> f64 {
        self.m.ln_density(&a.x, &b.x)
    }
    fn is_symmetric(&self) -> bool {
        self.m.is_symmetric()
    }
    #[inline(always)]
    fn observe(&mut self, kind: usize, accepted: bool) {
        self.m.observe(kind, accepted);
    }
    fn kinds(&self) -> Kinds {
        self.m.kinds()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exp_scale_validates_and_bounds() {
        assert!(ExpScale::new(0.0, 1.0, 0.1, 0.1).is_err());
        assert!(ExpScale::new(-1.0, 1.0, 0.1, 0.1).is_err());
        assert!(ExpScale::new(2.0, 1.0, 0.1, 0.1).is_err());
        assert!(ExpScale::new(1.0, 2.0, 0.1, 0.01).is_err());
        assert!(ExpScale::new(f64::NAN, 2.0, 0.1, 0.1).is_err());
        assert!(ExpScale::new(1.0, f64::INFINITY, 0.1, 0.1).is_err());
        let e = ExpScale::new(5e-324, 1e300, 0.1, 0.1).unwrap();
        assert!(e.radius(0.0) == 1e300 && e.radius(0.999_999).is_finite());
        let f = ExpScale::new(3.0, 3.0, 0.1, 0.1).unwrap();
        assert_eq!(
            (f.radius(0.0), f.radius(0.7), f.mean_radius()),
            (3.0, 3.0, 3.0)
        );
    }

    #[test]
    fn the_local_densities_are_what_the_perturbations_draw() {
        use crate::testing::proposals_fit_density;
        let x = Uvt {
            u: 50.0,
            v: 40.0,
            t: 0.5,
        };
        let e = ExpScale::new(0.5, 20.0, 0.01, 0.3).unwrap();
        let local = Local::Exp(e);
        // The radius r = |(du, dv)| has density 2πr·T_uv(r), from the
        // density at a point of that radius with dt fixed out.
        let radial = |r: f64| {
            let y = Uvt {
                u: x.u + r,
                v: x.v,
                t: x.t + 0.1,
            };
            let t_part = e.t.ln_density(&x.t, &y.t);
            std::f64::consts::TAU * r * (local.ln_density(&x, &y) - t_part).exp()
        };
        let p = proposals_fit_density(
            |rng| {
                let y = local.perturb(&x, rng);
                (y.u - x.u).hypot(y.v - x.v)
            },
            radial,
            (0.0, 25.0),
            &[0.5, 20.0],
            50,
            200_000,
            4,
        )
        .p_value;
        assert!(p > 1e-3, "p = {p}");
        // The box: constant 1/(8 du² dt) inside, nothing outside.
        let b = Local::Fixed { du: 2.0, dt: 0.1 };
        let near = Uvt {
            u: 51.0,
            v: 38.5,
            t: 0.45,
        };
        assert!((b.ln_density(&x, &near) + (8.0f64 * 4.0 * 0.1).ln()).abs() < 1e-15);
        let far = Uvt { u: 53.0, ..near };
        assert_eq!(b.ln_density(&x, &far), f64::NEG_INFINITY);
    }

    #[test]
    fn the_image_radius_is_slide_44s_log_uniform_r() {
        // r = rmax·e^(−ln(rmax/rmin)ξ): rmax at ξ = 0, the geometric mean at
        // ξ = 1/2, rmin as ξ → 1, and ln r uniform in between (a linear
        // r = rmin + (rmax − rmin)ξ passes the ends and fails the middle).
        let e = ExpScale::new(0.5, 80.0, 0.001, 0.5).unwrap();
        assert_eq!(e.radius(0.0), 80.0);
        assert!((e.radius(0.5) - (0.5f64 * 80.0).sqrt()).abs() < 1e-12);
        assert!((e.radius(1.0 - 1e-12) - 0.5).abs() < 1e-9);
        assert!((e.time(0.5) - (0.001f64 * 0.5).sqrt()).abs() < 1e-15);
        let (lo, hi) = (0.5f64.ln(), 80.0f64.ln());
        let mut bins = [0usize; 10];
        for i in 0..10_000 {
            let r = e.radius((i as f64 + 0.5) / 10_000.0);
            bins[(((r.ln() - lo) / (hi - lo)) * 10.0) as usize] += 1;
        }
        assert!(bins.iter().all(|&b| (990..=1010).contains(&b)), "{bins:?}");
    }
}
