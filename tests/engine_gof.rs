//! Goodness of fit of the engine's samplers with fixed seeds.
//!
//! Each test runs N independent chains for B steps and takes the final
//! states: for B far beyond the mixing time they are independent draws from
//! f/I(f), so Pearson's chi-square applies exactly (a single correlated chain
//! would need a variance correction). A correct sampler passes with p far
//! above 1e-3; the deliberately wrong ones fail with p below 1e-12.

use metro::engine::{Chain, Kinds, Mutation, Proposal, run_parallel};
use metro::mutations::{Mixture, Step1D};
use metro::oned::Interval;
use metro::rng::Generator;
use metro::stats::{ChiSquare, Histogram, chi_square};

const CHAINS: usize = 20_000;
const BINS: usize = 40;

/// Final states of `CHAINS` chains of `steps` steps, binned, against the
/// exact bin probabilities of the density `pdf_mass(a, b)`.
fn gof<M, F>(
    f: F,
    mutation: M,
    x0: f64,
    steps: u64,
    mass: impl Fn(f64, f64) -> f64,
    seed: u64,
) -> ChiSquare
where
    M: Mutation<f64> + Clone + Sync,
    F: Fn(f64) -> f64 + Sync + Copy,
{
    let target = Interval {
        lo: 0.0,
        hi: 1.0,
        f,
    };
    let finals = run_parallel(CHAINS, seed, |_, rng| {
        let mut chain = Chain::new(&target, mutation.clone(), x0, rng).unwrap();
        chain.run(steps, &mut ()).unwrap();
        chain.x
    });
    let mut h = Histogram::new(0.0, 1.0, BINS);
    for x in finals {
        h.add(x, 1.0);
    }
    let probs: Vec<f64> = (0..BINS)
        .map(|k| mass(k as f64 / BINS as f64, (k + 1) as f64 / BINS as f64))
        .collect();
    chi_square(&h.weights(), &probs)
}

fn f1(x: f64) -> f64 {
    (x - 0.5) * (x - 0.5)
}
fn f1_mass(a: f64, b: f64) -> f64 {
    4.0 * ((b - 0.5).powi(3) - (a - 0.5).powi(3))
}
/// A target without zeros, where mutate2 alone is ergodic and mixes.
fn bowl(x: f64) -> f64 {
    0.5 + (x - 0.5) * (x - 0.5)
}
fn bowl_mass(a: f64, b: f64) -> f64 {
    let c = |x: f64| 0.5 * x + (x - 0.5).powi(3) / 3.0;
    (c(b) - c(a)) / (c(1.0) - c(0.0))
}
/// f = x², pdf 3x²; the ramp proposal p(y) = 2y has bounded weights f/p on it.
fn square(x: f64) -> f64 {
    x * x
}
fn square_mass(a: f64, b: f64) -> f64 {
    b.powi(3) - a.powi(3)
}

fn assert_passes(c: ChiSquare, what: &str) {
    assert!(
        c.p_value > 1e-3,
        "{what}: chi2 = {:.1} on {} dof, p = {:.3e}",
        c.statistic,
        c.dof,
        c.p_value
    );
}
fn assert_rejected(c: ChiSquare, what: &str) {
    assert!(
        c.p_value < 1e-12,
        "{what} was not rejected: chi2 = {:.1} on {} dof, p = {:.3e}",
        c.statistic,
        c.dof,
        c.p_value
    );
}

#[test]
fn mutate1_samples_f1() {
    let c = gof(f1, Step1D::uniform(0.0, 1.0).unwrap(), 0.3, 200, f1_mass, 1);
    assert_passes(c, "mutate1 on f1");
}

#[test]
fn mutate2_samples_a_target_where_it_is_ergodic() {
    // Relaxation time of the width-0.1 walk on [0, 1] is ~250 steps.
    let c = gof(bowl, Step1D::walk(0.1).unwrap(), 0.05, 5_000, bowl_mass, 2);
    assert_passes(c, "mutate2 on 0.5 + (x-0.5)^2");
}

#[test]
fn slide_mix_samples_f1() {
    let mix = Mixture::new(vec![
        (0.1, Step1D::uniform(0.0, 1.0).unwrap()),
        (0.9, Step1D::walk(0.1).unwrap()),
    ])
    .unwrap();
    let c = gof(f1, mix, 0.3, 2_000, f1_mass, 3);
    assert_passes(c, "10/90 mix on f1");
}

#[test]
fn exponential_step_samples_f1() {
    let c = gof(f1, Step1D::exp(1e-4, 0.5).unwrap(), 0.3, 2_000, f1_mass, 4);
    assert_passes(c, "exp:1e-4:0.5 on f1");
}

#[test]
fn asymmetric_mutation_with_its_density_samples_correctly() {
    let c = gof(
        square,
        Step1D::ramp(0.0, 1.0).unwrap(),
        0.5,
        200,
        square_mass,
        5,
    );
    assert_passes(c, "ramp independence sampler on x^2");
}

#[test]
fn mixture_with_an_asymmetric_component_uses_the_mixture_density() {
    let mix = Mixture::new(vec![
        (0.5, Step1D::uniform(0.0, 1.0).unwrap()),
        (0.5, Step1D::ramp(0.0, 1.0).unwrap()),
    ])
    .unwrap();
    let c = gof(square, mix, 0.5, 200, square_mass, 6);
    assert_passes(c, "uniform + ramp mixture on x^2");
}

/// The ramp proposal that pretends to be symmetric: its T ratio is left out
/// of the acceptance, so it samples ∝ f·p = 2x³ instead of f.
#[derive(Clone)]
struct RampWithoutT(Step1D);

impl Mutation<f64> for RampWithoutT {
    fn is_symmetric(&self) -> bool {
        true
    }
    fn propose(&self, x: &f64, rng: &mut Generator) -> Proposal<f64> {
        self.0.propose(x, rng)
    }
    /// Never asked (the false `is_symmetric` is the defect).
    fn ln_density(&self, x: &f64, y: &f64) -> f64 {
        self.0.ln_density(x, y)
    }
    fn kinds(&self) -> Kinds {
        Kinds::one("ramp without T")
    }
}

#[test]
fn the_same_test_rejects_an_asymmetric_mutation_without_its_density() {
    let c = gof(
        square,
        RampWithoutT(Step1D::ramp(0.0, 1.0).unwrap()),
        0.5,
        200,
        square_mass,
        5,
    );
    assert_rejected(c, "ramp without T");
}

/// Each component's own T ratio instead of the mixture's Σ p_k T_k is still a
/// valid sampler; but leaving T out of a mixture with an asymmetric part is not.
#[derive(Clone)]
struct MixtureWithoutT(Mixture<Step1D>);

impl Mutation<f64> for MixtureWithoutT {
    fn is_symmetric(&self) -> bool {
        true
    }
    fn propose(&self, x: &f64, rng: &mut Generator) -> Proposal<f64> {
        self.0.propose(x, rng)
    }
    /// Never asked (the false `is_symmetric` is the defect).
    fn ln_density(&self, x: &f64, y: &f64) -> f64 {
        self.0.ln_density(x, y)
    }
    fn kinds(&self) -> Kinds {
        self.0.kinds()
    }
}

#[test]
fn the_same_test_rejects_a_mixture_without_its_density() {
    let mix = Mixture::new(vec![
        (0.5, Step1D::uniform(0.0, 1.0).unwrap()),
        (0.5, Step1D::ramp(0.0, 1.0).unwrap()),
    ])
    .unwrap();
    let c = gof(square, MixtureWithoutT(mix), 0.5, 200, square_mass, 6);
    assert_rejected(c, "mixture without T");
}

#[test]
fn the_same_test_rejects_a_chain_that_has_not_mixed() {
    // mutate2 alone from x0 = 0.05 after 100 steps is still near its start.
    let c = gof(bowl, Step1D::walk(0.1).unwrap(), 0.05, 100, bowl_mass, 2);
    assert_rejected(c, "unmixed mutate2 chain");
}

/// A Gaussian walk of the student's own type mixed with the ramp's
/// independence sampler: different types in one mixture, boxed. With the
/// walk's true density the mixture's Σ p_k T_k is right; with a walk that
/// returns ln T = 0 (a "symmetric" mutation that forgot its density) the
/// mixture's T is wrong and the test rejects it.
#[derive(Clone, Copy)]
struct MyGauss {
    sigma: f64,
    honest: bool,
}

impl Mutation<f64> for MyGauss {
    fn is_symmetric(&self) -> bool {
        true
    }
    fn propose(&self, x: &f64, rng: &mut Generator) -> Proposal<f64> {
        metro::mutations::Gauss::new(self.sigma)
            .unwrap()
            .propose(x, rng)
    }
    fn ln_density(&self, x: &f64, y: &f64) -> f64 {
        if self.honest {
            metro::mutations::Gauss::new(self.sigma)
                .unwrap()
                .ln_density(x, y)
        } else {
            0.0
        }
    }
    fn kinds(&self) -> Kinds {
        Kinds::one("my gauss")
    }
}

fn boxed_mix(honest: bool) -> Mixture<Box<dyn metro::mutations::AnyMutation<f64>>> {
    use metro::mutations::boxed;
    Mixture::new(vec![
        (0.5, boxed(MyGauss { sigma: 0.1, honest })),
        (0.5, boxed(Step1D::ramp(0.0, 1.0).unwrap())),
    ])
    .unwrap()
}

#[test]
fn a_mixture_of_different_types_samples_correctly() {
    let c = gof(square, boxed_mix(true), 0.5, 300, square_mass, 7);
    assert_passes(c, "boxed gauss + ramp");
}

#[test]
fn the_same_test_rejects_a_mixed_component_that_forgot_its_density() {
    let c = gof(square, boxed_mix(false), 0.5, 300, square_mass, 7);
    assert_rejected(c, "boxed gauss without its density + ramp");
}
