//! Checks of assignment 02, the ramp independence sampler: its symmetry
//! claim, its proposals, its density, and the chain it drives.

use metro::engine::Mutation;
use metro::error::{Error, Result};
use metro::grade::{Check, Grading};
use metro::report::num;
use metro::stats::{Histogram, chi_square};
use metro::testing::{density_1d, gof_1d};

use crate::common::histogram_figure;

/// The target the chain samples: f(x) = x², pdf 3x², whose ratio to the
/// proposal density 2x is bounded, so the sampler mixes at once.
fn f(x: f64) -> f64 {
    x * x
}

pub fn grade<M: Mutation<f64> + Clone + Sync>(
    m: M,
    g: &Grading,
) -> Result<(Vec<Check>, Vec<String>)> {
    let mut checks = vec![
        Check::new(
            "declared asymmetric (SYMMETRIC = false)",
            !M::SYMMETRIC && !m.is_symmetric(),
            format!("SYMMETRIC = {}", M::SYMMETRIC),
        )
        .diagnose("a ramp is not symmetric — T(x → x′) = 2x′ but T(x′ → x) = 2x — so the engine must use ln_density: set SYMMETRIC = false"),
    ];

    // Proposals from one state, binned against 2x′.
    let mut rng = metro::rng::stream(g.seed, 2);
    let mut h = Histogram::new(0.0, 1.0, 40);
    let n = 100_000;
    for _ in 0..n {
        h.add(m.propose(&0.3, &mut rng).state, 1.0);
    }
    let edges = h.edges();
    let ramp: Vec<f64> = edges
        .windows(2)
        .map(|e| e[1] * e[1] - e[0] * e[0])
        .collect();
    let c = chi_square(&h.weights(), &ramp);
    let outside = h.outside();
    checks.push(
        Check::new(
            "proposals have density p(x′) = 2x′ on [0, 1]",
            c.p_value > 1e-3 && outside == 0.0,
            format!(
                "χ² of {n} proposals against 2x′: {:.1} on {} dof, p = {:.3e}; {} outside [0, 1]",
                c.statistic, c.dof, c.p_value, outside
            ),
        )
        .diagnose("proposals are not distributed as 2x′: its CDF is x′², so by the inverse CDF x′ = √ξ (x′ = ξ would be mutate1's uniform)"),
    );

    // The density: a density in y, the same from every x.
    let at = density_1d(&m, &[0.2, 0.7], (0.0, 1.0), &[]);
    let worst = at
        .iter()
        .map(|d| (d.integral - 1.0).abs())
        .fold(0.0f64, f64::max);
    let probes: Vec<f64> = (1..40).map(|k| k as f64 / 40.0).collect();
    let depends_on_x = probes
        .iter()
        .any(|&y| (m.ln_density(&0.2, &y) - m.ln_density(&0.7, &y)).abs() > 1e-9);
    checks.push(
        Check::new(
            "ln_density(x, y) is the log of a density in y, the same from every x",
            worst < 1e-6 && !depends_on_x,
            format!(
                "∫ T(x → y) dy = {} from x = 0.2 and {} from x = 0.7; depends on x: {depends_on_x}",
                num(at[0].integral),
                num(at[1].integral)
            ),
        )
        .diagnose(if depends_on_x {
            "ln_density(x, y) is the density of proposing y from x: an independence sampler's does not depend on x (is it p(x) instead of p(y)?)"
        } else {
            "∫ T(x → y) dy must be 1: T(x → y) = 2y on [0, 1], so ln T = ln(2y), and −∞ outside"
        }),
    );

    let gof = gof_1d(f, (0.0, 1.0), &m, 200, 20_000, 40, g.seed)
        .map_err(|e| Error::failed(e.to_string()))?;
    // Without T(x′ → x)/T(x → x′) an independence sampler keeps f·p, not f,
    // invariant: here 2x³, "leaning toward where proposals come from".
    let (to_f, to_fp) = (gof.l1, gof.l1_to(|x| x * x * x));
    checks.push(
        Check::new(
            "its chain samples f(x) = x² (χ² of 20,000 chains' final states)",
            gof.passes(),
            format!(
                "χ² = {:.1} on {} dof, p = {:.3e}; L1 to f {} and to f·p {}",
                gof.chi_square.statistic,
                gof.chi_square.dof,
                gof.chi_square.p_value,
                num(to_f),
                num(to_fp)
            ),
        )
        .diagnose(if to_fp < to_f {
            "the histogram leans toward where proposals come from: is T(x′→x) missing from the acceptance (slide 18)?"
        } else {
            "the chain's states do not follow f: check the proposals and the density"
        }),
    );
    let fig = histogram_figure(
        g,
        "states",
        &format!(
            "Final states of 20,000 chains on f = x² (χ² p = {:.3})",
            gof.chi_square.p_value
        ),
        &gof.edges,
        &gof.masses,
        |x| 3.0 * x * x,
        "f normalised: 3x²",
    )?;
    Ok((checks, vec![fig]))
}

/// The common wrong answers.
pub mod wrong {
    use metro::engine::{Mutation, Proposal};
    use metro::rng::{Rng, uniform};

    /// Forgets its density: claims to be symmetric.
    #[derive(Debug, Clone, Copy)]
    pub struct WithoutT;

    impl Mutation<f64> for WithoutT {
        const SYMMETRIC: bool = true;
        fn propose(&self, _x: &f64, rng: &mut Rng) -> Proposal<f64> {
            Proposal {
                state: uniform(rng).sqrt(),
                kind: 0,
            }
        }
        fn ln_density(&self, _x: &f64, _y: &f64) -> f64 {
            0.0
        }
        fn kind_names(&self) -> Vec<String> {
            vec!["ramp without T".into()]
        }
    }

    /// The density of the current state instead of the proposal.
    #[derive(Debug, Clone, Copy)]
    pub struct DensityOfX;

    impl Mutation<f64> for DensityOfX {
        const SYMMETRIC: bool = false;
        fn propose(&self, _x: &f64, rng: &mut Rng) -> Proposal<f64> {
            Proposal {
                state: uniform(rng).sqrt(),
                kind: 0,
            }
        }
        fn ln_density(&self, x: &f64, _y: &f64) -> f64 {
            (2.0 * x).ln()
        }
        fn kind_names(&self) -> Vec<String> {
            vec!["ramp with p(x)".into()]
        }
    }

    /// Uniform proposals with the ramp's density.
    #[derive(Debug, Clone, Copy)]
    pub struct UniformProposals;

    impl Mutation<f64> for UniformProposals {
        const SYMMETRIC: bool = false;
        fn propose(&self, _x: &f64, rng: &mut Rng) -> Proposal<f64> {
            Proposal {
                state: uniform(rng),
                kind: 0,
            }
        }
        fn ln_density(&self, _x: &f64, y: &f64) -> f64 {
            if (0.0..=1.0).contains(y) {
                (2.0 * y).ln()
            } else {
                f64::NEG_INFINITY
            }
        }
        fn kind_names(&self) -> Vec<String> {
            vec!["uniform with a ramp's density".into()]
        }
    }
}
