//! Checks of assignment 02, the ramp independence sampler: its symmetry
//! claim, its proposals, its density, and the chain it drives.
//!
//! Mistake classes, each caught by a wrong answer in `wrong` (tests/coursework.rs):
//! - **declared symmetric**, so the engine never asks for T (`WithoutT`).
//! - **proposals** (χ² of 100,000 from one state): uniform, x′ = ξ
//!   (`UniformProposals`); leaning to 0, x′ = ξ² (`SquaredProposals`); a
//!   `kind` that names no kind (`KindOutOfRange`). Any way of drawing 2x′
//!   passes, max(ξ₁, ξ₂) for one (`MaxOfTwo`, accepted).
//! - **density**: p(x) instead of p(y) (`DensityOfX`); not −∞ outside
//!   [0, 1] (`LnEverywhere`); the 2 missing (`MissingTwo`); the density
//!   instead of its log (`NoLog`); NaN anywhere is named with where.
//! - **the chain** on f = x² (χ² of 20,000 chains), naming the lean toward
//!   f·p that a missing T ratio gives.

use metro::engine::Mutation;
use metro::error::Error;
use metro::grade::{Check, Graded, Grading};
use metro::report::num;
use metro::stats::{Histogram, chi_square};
use metro::testing::{density_1d, gof_1d};

use crate::common::{Erased, P_MIN, histogram_figure, non_finite};

/// The target the chain samples: f(x) = x², pdf 3x², whose ratio to the
/// proposal density 2x is bounded, so the sampler mixes at once.
fn f(x: f64) -> f64 {
    x * x
}

fn proposals(m: &Erased, g: &Grading) -> Check {
    let name = "proposals have density p(x′) = 2x′ on [0, 1]";
    let kinds = m.kinds().len();
    let mut rng = metro::rng::stream(g.seed, 2);
    let mut h = Histogram::new(0.0, 1.0, 40);
    let n = 100_000;
    let mut sum = 0.0;
    for _ in 0..n {
        let p = m.propose(&0.3, &mut rng);
        if !p.state.is_finite() {
            return non_finite(name, "propose", p.state, "x = 0.3");
        }
        if p.kind >= kinds {
            return Check::new(
                name,
                false,
                format!("a proposal of kind {} with {kinds} kind name(s)", p.kind),
            )
            .diagnose("Proposal.kind is the index in kinds() of the kind that proposed: 0 for a mutation of one kind");
        }
        sum += p.state;
        h.add(p.state, 1.0);
    }
    let edges = h.edges();
    let ramp: Vec<f64> = edges
        .windows(2)
        .map(|e| e[1] * e[1] - e[0] * e[0])
        .collect();
    let c = chi_square(&h.weights(), &ramp);
    let outside = h.outside();
    // The mean of 2x′ is 2/3 with a standard error of 0.0007 here; the
    // mistakes below miss it by more than 100 of them.
    let mean = sum / n as f64;
    Check::new(
        name,
        c.p_value > P_MIN && outside == 0.0,
        format!(
            "χ² of {n} proposals against 2x′: {:.1} on {} dof, p = {:.3e} (passes above {P_MIN:.0e}); mean {} (2/3 expected); {outside} outside [0, 1]",
            c.statistic,
            c.dof,
            c.p_value,
            num(mean)
        ),
    )
    .diagnose(if outside > 0.0 {
        "proposals outside [0, 1]: the ramp proposes only inside".to_string()
    } else if (mean - 0.5).abs() < 0.01 {
        "proposals are uniform, as mutate1's x′ = ξ: the CDF of 2x′ is x′², so by the inverse CDF x′ = √ξ".to_string()
    } else if mean < 0.5 {
        "proposals lean toward 0, where 2x′ is smallest: x′ = ξ² inverts the wrong way; the CDF of 2x′ is x′², so x′ = √ξ".to_string()
    } else {
        format!(
            "proposals are not distributed as 2x′ (their mean is {}, not 2/3): the check cannot tell which mistake this is; the CDF of 2x′ is x′², so x′ = √ξ",
            num(mean)
        )
    })
}

fn density(m: &Erased) -> Check {
    let name = "ln_density(x, y) = ln(2y) on [0, 1], −∞ outside, the same from every x";
    let xs = [0.2, 0.7];
    let probes: Vec<f64> = (1..40).map(|k| k as f64 / 40.0).collect();
    for &x in &xs {
        for &y in &probes {
            let l = m.ln_density(&x, &y);
            if !l.is_finite() {
                return non_finite(name, "ln_density", l, &format!("x = {x}, y = {y}"));
            }
        }
    }
    let depends_on_x = probes
        .iter()
        .any(|&y| (m.ln_density(&0.2, &y) - m.ln_density(&0.7, &y)).abs() > 1e-9);
    if depends_on_x {
        return Check::new(
            name,
            false,
            format!(
                "ln T(0.2 → 0.5) = {} but ln T(0.7 → 0.5) = {}",
                num(m.ln_density(&0.2, &0.5)),
                num(m.ln_density(&0.7, &0.5))
            ),
        )
        .diagnose("ln_density(x, y) is the density of proposing y from x: an independence sampler's does not depend on x (is it p(x) instead of p(y)?)");
    }
    // Outside the ramp's support the density is 0: a mutation's density is
    // a statement about every y, and the engine of a mixture asks for it
    // wherever another component proposed.
    for &x in &xs {
        for y in [-0.5, -1e-3, 1.001, 1.5] {
            let l = m.ln_density(&x, &y);
            if l.is_nan() {
                return non_finite(name, "ln_density", l, &format!("x = {x}, y = {y}"))
                    .diagnose(format!("your ln_density returned NaN at x = {x}, y = {y}, outside [0, 1]: there T = 0, so return −∞ (ln of a negative number is NaN)"));
            }
            if l > f64::NEG_INFINITY {
                return Check::new(
                    name,
                    false,
                    format!("ln T({x} → {y}) = {}", num(l)),
                )
                .diagnose(format!("ln_density({x}, {y}) = {} outside [0, 1]: the ramp never proposes there, so T = 0 and ln T = −∞", num(l)));
            }
        }
    }
    let at = density_1d(m, &xs, (0.0, 1.0), &[]);
    let integral = at[0].integral;
    // Written so that a NaN integral fails.
    let ok = at.iter().all(|d| (d.integral - 1.0).abs() < 1e-6);
    let l_half = m.ln_density(&0.2, &0.5);
    Check::new(
        name,
        ok,
        format!(
            "∫ T(x → y) dy = {} from x = 0.2 and {} from x = 0.7; the same from both; −∞ outside [0, 1]",
            num(at[0].integral),
            num(at[1].integral)
        ),
    )
    .diagnose(if (integral - 0.5).abs() < 1e-6 {
        "∫ T dy = ½: ln y is missing the 2; T(x → y) = 2y, ln T = ln 2 + ln y".to_string()
    } else if (l_half - 1.0).abs() < 1e-9 {
        "ln_density(0.2, 0.5) = 1 = 2·0.5: it returns T, not ln T; return ln(2y)".to_string()
    } else {
        format!(
            "∫ T(x → y) dy = {} where it must be 1: T(x → y) = 2y on [0, 1], so ln T = ln(2y); the check cannot tell which mistake this is",
            num(integral)
        )
    })
}

/// Grade a ramp mutation (the wrapper that a solution's crate compiles).
pub fn grade<M: Mutation<f64> + Send + Sync + 'static>(m: M, g: &Grading) -> Graded {
    grade_erased(Erased::new(m), g)
}

/// Grade a ramp mutation behind [`Erased`]: compiled once, here.
pub fn grade_erased(m: Erased, g: &Grading) -> Graded {
    let mut checks = vec![
        Check::new(
            "declared asymmetric (is_symmetric() is false)",
            !m.is_symmetric(),
            format!("is_symmetric() = {}", m.is_symmetric()),
        )
        .diagnose("a ramp is not symmetric — T(x → x′) = 2x′ but T(x′ → x) = 2x — so the engine must use ln_density: return false from is_symmetric"),
        proposals(&m, g),
        density(&m),
    ];
    let earlier = checks.iter().any(|c| !c.passed);
    let name = "its chain samples f(x) = x² (χ² of 20,000 chains' final states)";
    let gof = match gof_1d(f, (0.0, 1.0), &m, 200, 20_000, 40, g.seed) {
        Ok(gof) => gof,
        // The engine refuses a NaN state: said as the other NaNs are.
        Err(e) => {
            checks.push(Check::new(name, false, e.to_string()).diagnose(
                "the chain met a state where f is not finite: your propose returned NaN or ∞",
            ));
            return Ok((checks, Vec::new()));
        }
    };
    if !gof.chi_square.p_value.is_finite() {
        return Err(Error::failed("the χ² of the chain is not finite"));
    }
    // Without T(x′ → x)/T(x → x′) an independence sampler keeps f·p, not f,
    // invariant: here 2x³, "leaning toward where proposals come from".
    let (to_f, to_fp) = (gof.l1, gof.l1_to(|x| x * x * x));
    checks.push(
        Check::new(
            name,
            gof.chi_square.p_value > P_MIN,
            format!(
                "χ² = {:.1} on {} dof, p = {:.3e} (passes above {P_MIN:.0e}); L1 to f {} and to f·p {}",
                gof.chi_square.statistic,
                gof.chi_square.dof,
                gof.chi_square.p_value,
                num(to_f),
                num(to_fp)
            ),
        )
        .diagnose(if to_fp < to_f {
            "the histogram leans toward where proposals come from: is T(x′→x) missing from the acceptance (slide 18)?"
        } else if earlier {
            "follows from the failures above"
        } else {
            "the chain's states do not follow f although the checks above pass: the check cannot tell which mistake it is"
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

/// The common wrong answers, and correct ones written differently.
pub mod wrong {
    use metro::engine::{Kinds, Mutation, Proposal};
    use metro::rng::{Generator, uniform};

    fn ramp(y: f64) -> f64 {
        if (0.0..=1.0).contains(&y) {
            (2.0 * y).ln()
        } else {
            f64::NEG_INFINITY
        }
    }

    /// A ramp mutation from its parts: symmetric claim, proposal, density.
    macro_rules! mutation {
        ($(#[$doc:meta])* $name:ident, $sym:expr, |$x:ident, $rng:ident| $propose:expr, |$dx:ident, $dy:ident| $density:expr) => {
            $(#[$doc])*
            #[derive(Debug, Clone, Copy)]
            pub struct $name;
            impl Mutation<f64> for $name {
                fn is_symmetric(&self) -> bool {
                    $sym
                }
                #[allow(unused_variables)]
                fn propose(&self, $x: &f64, $rng: &mut Generator) -> Proposal<f64> {
                    Proposal { state: $propose, kind: 0 }
                }
                #[allow(unused_variables)]
                fn ln_density(&self, $dx: &f64, $dy: &f64) -> f64 {
                    $density
                }
                fn kinds(&self) -> Kinds {
                    Kinds::one(stringify!($name))
                }
            }
        };
    }

    mutation!(
        /// Forgets its density: claims to be symmetric.
        WithoutT, true, |x, rng| uniform(rng).sqrt(), |x, y| 0.0
    );
    mutation!(
        /// The density of the current state instead of the proposal.
        DensityOfX, false, |x, rng| uniform(rng).sqrt(), |x, y| (2.0 * x).ln()
    );
    mutation!(
        /// Uniform proposals with the ramp's density.
        UniformProposals, false, |x, rng| uniform(rng), |x, y| ramp(*y)
    );
    mutation!(
        /// x′ = ξ²: the CDF inverted the wrong way.
        SquaredProposals, false, |x, rng| uniform(rng).powi(2), |x, y| ramp(*y)
    );
    mutation!(
        /// ln(2y) everywhere: NaN below 0, a density above 1.
        LnEverywhere, false, |x, rng| uniform(rng).sqrt(), |x, y| (2.0 * y).ln()
    );
    mutation!(
        /// ln y: the 2 forgotten (the chain is unharmed, the density is not one).
        MissingTwo, false, |x, rng| uniform(rng).sqrt(), |x, y| if (0.0..=1.0).contains(y) { y.ln() } else { f64::NEG_INFINITY }
    );
    mutation!(
        /// 2y, not its log.
        NoLog, false, |x, rng| uniform(rng).sqrt(), |x, y| if (0.0..=1.0).contains(y) { 2.0 * y } else { f64::NEG_INFINITY }
    );
    mutation!(
        /// Correct: the larger of two uniforms has density 2x′ too.
        MaxOfTwo, false, |x, rng| uniform(rng).max(uniform(rng)), |x, y| ramp(*y)
    );

    /// Right proposals and density, but its one kind numbered 1.
    #[derive(Debug, Clone, Copy)]
    pub struct KindOutOfRange;

    impl Mutation<f64> for KindOutOfRange {
        fn is_symmetric(&self) -> bool {
            false
        }
        fn propose(&self, _x: &f64, rng: &mut Generator) -> Proposal<f64> {
            Proposal {
                state: uniform(rng).sqrt(),
                kind: 1,
            }
        }
        fn ln_density(&self, _x: &f64, y: &f64) -> f64 {
            ramp(*y)
        }
        fn kinds(&self) -> Kinds {
            Kinds::one("ramp")
        }
    }
}
