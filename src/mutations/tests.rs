use super::*;
use crate::engine::acceptance_general;
use crate::testing::proposals_fit_density;

/// Proposals of `m` from x against exp(ln_density(x, ·)) on [0, 1).
fn fit(m: &impl Mutation<f64>, x: f64, density: impl Fn(f64) -> f64, hints: &[f64]) -> f64 {
    proposals_fit_density(
        |rng| m.propose(&x, rng).state,
        density,
        (0.0, 1.0),
        hints,
        40,
        200_000,
        5,
    )
    .p_value
}

#[test]
fn a_wrapped_walk_has_the_density_of_every_preimage() {
    // 1.7 wraps more than once: most of the circle has two preimages.
    for (width, x) in [(0.3, 0.9), (0.3, 0.05), (1.7, 0.4)] {
        let m = WrapWalk::new(width).unwrap();
        let ends: Vec<f64> = [-0.5, 0.5].iter().map(|s| wrap01(x + s * width)).collect();
        let p = fit(&m, x, |y| m.ln_density(&x, &y).exp(), &ends);
        assert!(p > 1e-3, "width {width} at {x}: p = {p}");
    }
    // The unwrapped walk's density misses the mass that wrapped round.
    let (m, x) = (WrapWalk::new(0.3).unwrap(), 0.9);
    let walk = Walk::new(0.3).unwrap();
    let p = fit(&m, x, |y| walk.ln_density(&x, &y).exp(), &[0.75, 0.05]);
    assert!(p < 1e-6, "p = {p}");
}

#[test]
fn the_exponential_step_has_its_density_and_the_fixed_one_its_atoms() {
    let (m, x) = (ExpStep::new(0.01, 0.2).unwrap(), 0.5);
    let hints = [0.3, 0.49, 0.51, 0.7];
    assert!(fit(&m, x, |y| m.ln_density(&x, &y).exp(), &hints) > 1e-3);
    // Uniform in r instead of ∝ 1/r: the trap of coursework 04.
    let wrong = |y: f64| {
        let r = (y - x).abs();
        if (0.01..=0.2).contains(&r) {
            0.5 / 0.19
        } else {
            0.0
        }
    };
    assert!(fit(&m, x, wrong, &hints) < 1e-6);

    let fixed = ExpStep::new(0.1, 0.1).unwrap();
    let mut rng = crate::rng::stream(1, 0);
    for x in [0.3, 1e-300, 7.0, 1e9] {
        let y = fixed.propose(&x, &mut rng).state;
        let (forward, reverse) = (fixed.ln_density(&x, &y), fixed.ln_density(&y, &x));
        assert_eq!(
            (forward, reverse),
            (f64::INFINITY, f64::INFINITY),
            "{x} -> {y}"
        );
        assert_eq!(fixed.ln_density(&x, &(x + 0.05)), f64::NEG_INFINITY);
        // Equal atoms either way: the acceptance is f's ratio alone.
        assert_eq!(acceptance_general(2.0, 1.0, forward, reverse), 0.5);
    }
}

#[test]
fn constructors_refuse_only_what_has_no_meaning() {
    let msg = |e: InvalidMutation| e.to_string();
    assert_eq!(
        msg(Walk::new(f64::NAN).unwrap_err()),
        "walk width must be finite and >= 0, got NaN"
    );
    assert_eq!(
        msg(WrapWalk::new(-1.0).unwrap_err()),
        "wrap-walk width must be finite and >= 0, got -1"
    );
    assert_eq!(
        msg(ExpStep::new(0.0, 1.0).unwrap_err()),
        "rmin must be > 0 and finite, got 0"
    );
    assert_eq!(
        msg(ExpStep::of("t", 0.5, 0.1).unwrap_err()),
        "tmax must be finite and >= tmin = 0.5, got 0.1"
    );
    assert_eq!(
        msg(Gauss::new(0.0).unwrap_err()),
        "gauss sigma must be finite and > 0, got 0"
    );
    assert_eq!(
        msg(Uniform::new(1.0, 1.0).unwrap_err()),
        "uniform hi must be finite and > lo = 1, got 1"
    );
    assert!(Ramp::new(f64::NEG_INFINITY, 1.0).is_err());
    let (u, w) = (Uniform::new(0.0, 1.0).unwrap(), Walk::new(0.1).unwrap());
    assert_eq!(
        msg(Mix2::new(1.5, u, w).unwrap_err()),
        "mixture probability must be in [0, 1], got 1.5"
    );
    assert!(Mix2::new(f64::NAN, u, w).is_err());
    // The extremes `stability` builds on purpose stay constructible.
    assert!(WrapWalk::new(0.0).is_ok() && WrapWalk::new(1e300).is_ok());
    let e = ExpStep::new(5e-324, 0.1).unwrap();
    assert!(e.ln_ratio().is_finite() && e.rmax() == 0.1);
    assert!(Mix2::new(0.0, u, w).is_ok() && Mix2::new(1.0, u, w).is_ok());
}

#[test]
fn mixtures_add_densities_in_the_log_domain() {
    let naive = (0.3 * 2.0f64 + 0.7 * 0.5).ln();
    let l = ln_mixture([(0.3, 2.0f64.ln()), (0.7, 0.5f64.ln())]);
    assert!((l - naive).abs() < 1e-15);
    // Path densities beyond e^709 stay finite.
    let big = ln_mixture([(0.5, 1000.0), (0.5, 1000.0)]);
    assert!((big - 1000.0).abs() < 1e-12, "{big}");
    // A zero-probability atom contributes nothing; a real one dominates.
    assert_eq!(ln_mixture([(0.0, f64::INFINITY), (1.0, 0.0)]), 0.0);
    assert_eq!(
        ln_mixture([(0.5, f64::INFINITY), (0.5, 0.0)]),
        f64::INFINITY
    );
    assert_eq!(ln_mixture([(0.5, f64::NEG_INFINITY)]), f64::NEG_INFINITY);
    assert_eq!(ln_mixture(std::iter::empty()), f64::NEG_INFINITY);
}

/// A walk that counts what the chain tells it, kind by kind.
#[derive(Clone)]
struct Observed {
    walk: Walk,
    told: [u32; 2],
}

impl Mutation<f64> for Observed {
    fn propose(&self, x: &f64, rng: &mut Generator) -> Proposal<f64> {
        self.walk.propose(x, rng)
    }
    fn ln_density(&self, x: &f64, y: &f64) -> f64 {
        self.walk.ln_density(x, y)
    }
    fn is_symmetric(&self) -> bool {
        true
    }
    fn observe(&mut self, kind: usize, _accepted: bool) {
        self.told[kind] += 1;
    }
    fn kinds(&self) -> Kinds {
        Kinds::one("observed walk")
    }
}

#[test]
fn a_mixture_numbers_its_components_kinds_one_after_another() {
    let uniform_or_walk = Mix2::new(
        0.5,
        Uniform::new(0.0, 1.0).unwrap(),
        Walk::new(0.1).unwrap(),
    );
    let observed = Observed {
        walk: Walk::new(0.2).unwrap(),
        told: [0; 2],
    };
    let mut m = Mixture::new(vec![
        (0.5, boxed(uniform_or_walk.unwrap())),
        (0.5, boxed(observed.clone())),
    ])
    .unwrap();
    assert_eq!(m.kinds().as_slice(), ["uniform", "walk", "observed walk"]);
    let mut rng = crate::rng::stream(27, 0);
    let mut proposed = [0u32; 3];
    for _ in 0..4000 {
        let kind = m.propose(&0.5, &mut rng).kind;
        proposed[kind] += 1;
        m.observe(kind, true);
    }
    // 1/4, 1/4, 1/2 of 4000: each far from its neighbour's share.
    assert!((800..1200).contains(&proposed[0]), "{proposed:?}");
    assert!((800..1200).contains(&proposed[1]), "{proposed:?}");
    assert!((1800..2200).contains(&proposed[2]), "{proposed:?}");
    // Kind 1 of two one-kind components is the second component's kind 0.
    let mut pair = Mixture::new(vec![(0.5, observed.clone()), (0.5, observed)]).unwrap();
    pair.observe(1, true);
    pair.observe(1, false);
    pair.observe(0, true);
    let told: Vec<[u32; 2]> = pair.components().iter().map(|c| c.told).collect();
    assert_eq!(told, [[1, 0], [2, 0]]);

    let too_many: Vec<(f64, Mix2<Uniform, Walk>)> = (0..5)
        .map(|_| {
            (
                1.0,
                Mix2::new(
                    0.5,
                    Uniform::new(0.0, 1.0).unwrap(),
                    Walk::new(0.1).unwrap(),
                )
                .unwrap(),
            )
        })
        .collect();
    let e = Mixture::new(too_many).unwrap_err();
    assert_eq!(e, "at most 8 mutation kinds in a mixture, got 10");
    let two = Mix2::new(
        0.5,
        Uniform::new(0.0, 1.0).unwrap(),
        Walk::new(0.1).unwrap(),
    )
    .unwrap();
    let four = Mix2::new(0.5, two, two).unwrap();
    let eight = Mix2::new(0.5, four, four).unwrap();
    assert_eq!(eight.kinds().len(), 8);
    let e = Mix2::new(0.5, eight, Walk::new(0.1).unwrap()).unwrap_err();
    assert_eq!(e.to_string(), "mixture kinds must be at most 8, got 9");
}
