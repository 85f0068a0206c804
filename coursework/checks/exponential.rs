//! Checks of assignment 04, the exponential mutation: its step sizes are
//! log-uniform on [rmin, rmax] for the steps of each sign, both directions
//! are taken, it piles nothing on the domain's edge, its density is a
//! symmetric density, and its chain samples an asymmetric target.
//!
//! Mistake classes, each caught by a wrong answer in `wrong` (tests/coursework.rs):
//! - **sizes outside [rmin, rmax]**: rmin and rmax swapped in the formula
//!   (`SwappedBounds`).
//! - **sizes not log-uniform**: r uniform (`UniformSize`).
//! - **sign**: one way only (`OneWay`); a lopsided coin (`Lopsided`); the
//!   sign decided by the same uniform as the size (`SharedUniform`: each
//!   sign then gets half the scales, so T is not symmetric).
//! - **the edge**: x ± r clamped to [0, 1] (`Clamped`: proposals pile on 0
//!   and 1). Leaving x′ outside (the target is 0 there) or wrapping it
//!   around (`WrapAround`, accepted) both keep T symmetric.
//! - **density**: the sign's ½ missing (`MissingHalf`); T not symmetric
//!   (`OneWay`); the cutoff at rmin forgotten, +∞ at y = x
//!   (`NoLowerCutoff`), and any NaN, named with where.
//! - **the chain** on the asymmetric f(x) = (x − 0.3)² (χ² of 20,000 chains).
//!
//! Any valid use of the generator passes: r drawn up from rmin
//! (`FromRmin`), the sign and ξ from one draw by `uniform_and_sign`
//! (`OneDraw`), both accepted.

use metro::engine::Mutation;

use metro::grade::{Check, Graded, Grading};
use metro::report::num;
use metro::stats::{Histogram, chi_square};
use metro::testing::{density_1d, gof_1d};

use crate::common::{Erased, P_MIN, Z, histogram_figure, non_finite};

const RMIN: f64 = 1e-4;
const RMAX: f64 = 0.5;
/// The chain's target: asymmetric about ½, so a mutation that drifts one
/// way is not hidden by a target that looks the same from both sides.
fn target(x: f64) -> f64 {
    (x - 0.3).powi(2)
}
/// ∫₀¹ (x − 0.3)² dx.
const TARGET_INTEGRAL: f64 = (0.7 * 0.7 * 0.7 + 0.3 * 0.3 * 0.3) / 3.0;

/// Grade an exponential mutation made by `new(rmin, rmax)` (the wrapper
/// that a solution's crate compiles).
pub fn grade<M: Mutation<f64> + Send + Sync + 'static>(
    new: fn(f64, f64) -> M,
    g: &Grading,
) -> Graded {
    grade_erased(Erased::new(new(RMIN, RMAX)), g)
}

/// Grade an exponential mutation with rmin = 1e-4 and rmax = 0.5 behind
/// [`Erased`]: compiled once, here.
pub fn grade_erased(m: Erased, g: &Grading) -> Graded {
    let mut rng = metro::rng::stream(g.seed, 4);
    let n = 200_000;
    let decades = (RMAX / RMIN).log10();
    // Steps from x = ½, where x ± r stays inside [0, 1] for every r < rmax:
    // no edge rule changes them. log r in 8 equal bins, for each sign.
    let x = 0.5;
    let bins = || Histogram::new(RMIN.log10(), RMAX.log10(), 8);
    let (mut all, mut pos, mut neg) = (bins(), bins(), bins());
    let (mut plus, mut outside, mut lo, mut hi) = (0u64, 0u64, f64::INFINITY, 0.0f64);
    let name_sizes = format!("every step size r = |x′ − x| is in [rmin, rmax] = [{RMIN}, {RMAX}]");
    for _ in 0..n {
        let y = m.propose(&x, &mut rng).state;
        if !y.is_finite() {
            let checks = vec![non_finite(name_sizes, "propose", y, "x = 0.5")];
            return Ok((checks, Vec::new()));
        }
        let d = y - x;
        let r = d.abs();
        plus += (d > 0.0) as u64;
        outside += !(RMIN * (1.0 - 1e-9)..=RMAX * (1.0 + 1e-9)).contains(&r) as u64;
        lo = lo.min(r);
        hi = hi.max(r);
        all.add(r.log10(), 1.0);
        if d > 0.0 { &mut pos } else { &mut neg }.add(r.log10(), 1.0);
    }
    let uniform8 = [1.0 / 8.0; 8];
    let c = chi_square(&all.weights(), &uniform8);
    let (cp, cn) = (
        chi_square(&pos.weights(), &uniform8),
        chi_square(&neg.weights(), &uniform8),
    );
    // Where the sizes pile up: a uniform r has nearly all of them in the
    // top bin.
    let top = all.masses()[7];
    let share = plus as f64 / n as f64;
    // The share of positive steps is binomial: its standard error is
    // √(¼/n) = 0.0011, so Z of them is ±0.56%.
    let z = (share - 0.5) / (0.25 / n as f64).sqrt();
    let both_ways = z.abs() < Z;
    let mut checks = vec![
        Check::new(
            name_sizes,
            outside == 0,
            format!(
                "{n} proposals from x = 0.5: r from {} to {}, {outside} outside",
                num(lo),
                num(hi)
            ),
        )
        .diagnose(if hi > RMAX {
            "r above rmax: r = rmax·e^(−ln(rmax/rmin)·ξ) lies in (rmin, rmax] for ξ in [0, 1) (are rmin and rmax swapped?)"
        } else {
            "r below rmin: r = rmax·e^(−ln(rmax/rmin)·ξ) lies in (rmin, rmax] for ξ in [0, 1)"
        }),
        Check::new(
            "ln r is uniform, for the steps of each sign: every scale between rmin and rmax is tried equally often either way",
            c.p_value > P_MIN && cp.p_value > P_MIN && cn.p_value > P_MIN,
            format!(
                "χ² of log10 r over 8 equal bins of {:.1} decades: all steps p = {:.3e}, positive p = {:.3e}, negative p = {:.3e} (each passes above {P_MIN:.0e}); {}% in the top bin (12.5% expected)",
                decades,
                c.p_value,
                cp.p_value,
                cn.p_value,
                num(100.0 * top)
            ),
        )
        .diagnose(if top > 0.5 {
            "r is uniform on [rmin, rmax], so nearly every step is big: slide 44's r = rmax·e^(−ln(rmax/rmin)·ξ) makes ln r uniform"
        } else if c.p_value > P_MIN && both_ways {
            "ln r is uniform over all steps but not for each sign: the sign depends on the size. Does one uniform number decide both? Draw the sign from a second one, or T(x → x′) ≠ T(x′ → x)"
        } else if !both_ways {
            "follows from the sign: see the check below"
        } else {
            "ln r should be uniform on [ln rmin, ln rmax]: r = rmax·e^(−ln(rmax/rmin)·ξ)"
        }),
        Check::new(
            "steps go both ways, half of them each",
            both_ways,
            format!(
                "{}% of the steps positive (z = {z:.1}, passes within ±{Z})",
                num(100.0 * share)
            ),
        )
        .diagnose(if share == 0.0 || share == 1.0 {
            "every step goes the same way: x′ = x ± r, the sign from a second uniform number, or the chain drifts one way"
        } else {
            "the two signs are not equally likely: x′ = x + r when a uniform ξ₂ < ½, x − r otherwise"
        }),
    ];

    // Near the edge: x ± r may leave [0, 1]. Left outside it is rejected
    // (f = 0 there), wrapped around it lands inside; clamped, it lands on
    // the edge itself, an atom that no density describes.
    let mut on_edge = 0u64;
    let near_edge = 20_000u64;
    for k in 0..near_edge {
        let x = if k % 2 == 0 { 0.02 } else { 0.98 };
        let y = m.propose(&x, &mut rng).state;
        on_edge += (y == 0.0 || y == 1.0) as u64;
    }
    checks.push(
        Check::new(
            "no proposal lands exactly on the edge 0 or 1 (the edge rule keeps T symmetric)",
            on_edge == 0,
            format!("{on_edge} of {near_edge} proposals from x = 0.02 and 0.98 exactly on 0 or 1"),
        )
        .diagnose("x ± r clamped to [0, 1] piles the proposals that would leave onto the edge: T is then not symmetric and the chain keeps too much mass there. Leave x′ outside (the target is 0 there, so the engine rejects it) or wrap it around (x′ mod 1)"),
    );

    // The density on the ball |y − x| ≤ rmax around three states, where
    // every edge rule agrees (the grader asks for no other y).
    let name_density = "ln_density is a symmetric density: ∫ T(x → y) dy = 1 over |y − x| ≤ rmax, and T(x → y) = T(y → x)";
    let xs = [0.3, 0.5, 0.6];
    let mut bad = None;
    for &x in &xs {
        for k in 0..=64 {
            let y = x - RMAX + 2.0 * RMAX * k as f64 / 64.0;
            let l = m.ln_density(&x, &y);
            if bad.is_none() && (l.is_nan() || l == f64::INFINITY) {
                bad = Some(non_finite(
                    name_density,
                    "ln_density",
                    l,
                    &format!("x = {x}, y = {}", num(y)),
                ));
            }
        }
    }
    if let Some(b) = bad {
        checks.push(b);
    } else {
        let at: Vec<_> = xs
            .iter()
            .map(|&x| density_1d(&m, &[x], (x - RMAX, x + RMAX), &[RMIN, RMAX])[0])
            .collect();
        let integral = at[1].integral;
        let worst = at
            .iter()
            .map(|d| (d.integral - 1.0).abs())
            .fold(0.0f64, |a, b| if b.is_nan() { b } else { a.max(b) });
        let asym = at
            .iter()
            .map(|d| d.asymmetry)
            .fold(0.0f64, |a, b| if b.is_nan() { b } else { a.max(b) });
        checks.push(
            Check::new(
                name_density,
                worst < 1e-4 && asym < 1e-9,
                format!(
                    "∫ T dy = {}, {} and {} from x = 0.3, 0.5, 0.6; largest |ln T(x→y) − ln T(y→x)| = {}",
                    num(at[0].integral),
                    num(at[1].integral),
                    num(at[2].integral),
                    num(asym)
                ),
            )
            .diagnose(if asym >= 1e-9 {
                "T(x → y) ≠ T(y → x): it must depend only on r = |y − x| (both signs, each with half the density)".to_string()
            } else if (integral - 2.0).abs() < 1e-3 {
                "∫ T dy = 2: the sign halves the density, T = 1/(2·r·ln(rmax/rmin))".to_string()
            } else if (integral - 0.5).abs() < 1e-3 {
                "∫ T dy = ½: the sign halves the density once, T = 1/(2·r·ln(rmax/rmin)), not 1/(4·…)".to_string()
            } else {
                format!(
                    "∫ T dy = {} where it must be 1: T(x → y) = 1/(2·r·ln(rmax/rmin)) for r = |y − x| in [rmin, rmax], −∞ outside (ln_density returns its log); the check cannot tell which mistake this is",
                    num(integral)
                )
            }),
        );
    }
    let earlier = checks.iter().any(|c| !c.passed);
    let name_chain = "its chain samples f(x) = (x − 0.3)² (χ² of 20,000 chains' final states)";
    let gof = match gof_1d(target, (0.0, 1.0), &m, 2_000, 20_000, 40, g.seed) {
        Ok(gof) => gof,
        Err(e) => {
            checks.push(Check::new(name_chain, false, e.to_string()).diagnose(
                "the chain met a state where f is not finite: your propose returned NaN or ∞",
            ));
            return Ok((checks, Vec::new()));
        }
    };
    checks.push(
        Check::new(
            name_chain,
            gof.chi_square.p_value > P_MIN,
            format!(
                "χ² = {:.1} on {} dof, p = {:.3e} (passes above {P_MIN:.0e}); acceptance {}",
                gof.chi_square.statistic,
                gof.chi_square.dof,
                gof.chi_square.p_value,
                num(gof.acceptance)
            ),
        )
        .diagnose(if earlier {
            "follows from the failures above"
        } else {
            "the chain's states do not follow f although every check above passes: the check cannot tell which mistake it is"
        }),
    );
    let edges = all.edges();
    let fig_r = histogram_figure(
        g,
        "log_r",
        &format!("log10 of {n} step sizes (χ² p = {:.3})", c.p_value),
        &edges,
        &all.masses(),
        |_| 1.0 / decades,
        "log-uniform: 1/decades",
    )?;
    let fig = histogram_figure(
        g,
        "states",
        &format!(
            "Final states of 20,000 chains on (x − 0.3)² (χ² p = {:.3})",
            gof.chi_square.p_value
        ),
        &gof.edges,
        &gof.masses,
        |x| target(x) / TARGET_INTEGRAL,
        "f normalised",
    )?;
    Ok((checks, vec![fig_r, fig]))
}

/// The common wrong answers, and correct ones written differently.
pub mod wrong {
    use metro::engine::{Kinds, Mutation, Proposal};
    use metro::rng::{Generator, uniform, uniform_and_sign};

    /// ln T of the right mutation: ½ · 1/(r ln(rmax/rmin)) on [rmin, rmax].
    pub fn ln_t(rmin: f64, rmax: f64, r: f64) -> f64 {
        if r >= rmin && r <= rmax {
            -(2.0 * r * (rmax / rmin).ln()).ln()
        } else {
            f64::NEG_INFINITY
        }
    }

    /// The right size from ξ.
    pub fn size(rmin: f64, rmax: f64, xi: f64) -> f64 {
        rmax * (-(rmax / rmin).ln() * xi).exp()
    }

    /// An exponential-mutation variant from its proposal and density.
    macro_rules! variant {
        ($(#[$doc:meta])* $name:ident, |$m:ident, $x:ident, $rng:ident| $propose:expr, |$dm:ident, $dx:ident, $dy:ident| $density:expr) => {
            $(#[$doc])*
            #[derive(Debug, Clone, Copy)]
            pub struct $name {
                pub rmin: f64,
                pub rmax: f64,
            }
            impl $name {
                pub fn new(rmin: f64, rmax: f64) -> $name {
                    $name { rmin, rmax }
                }
            }
            impl Mutation<f64> for $name {
                fn is_symmetric(&self) -> bool {
                    true
                }
                fn propose(&self, $x: &f64, $rng: &mut Generator) -> Proposal<f64> {
                    let $m = self;
                    Proposal { state: $propose, kind: 0 }
                }
                fn ln_density(&self, $dx: &f64, $dy: &f64) -> f64 {
                    let $dm = self;
                    $density
                }
                fn kinds(&self) -> Kinds {
                    Kinds::one(stringify!($name))
                }
            }
        };
    }

    fn signed(x: f64, r: f64, plus: bool) -> f64 {
        if plus { x + r } else { x - r }
    }

    variant!(
        /// r uniform on [rmin, rmax].
        UniformSize,
        |m, x, rng| {
            let r = m.rmin + (m.rmax - m.rmin) * uniform(rng);
            signed(*x, r, uniform(rng) < 0.5)
        },
        |m, x, y| {
            let r = (y - x).abs();
            if r >= m.rmin && r <= m.rmax { -(2.0 * (m.rmax - m.rmin)).ln() } else { f64::NEG_INFINITY }
        }
    );
    variant!(
        /// Only positive steps.
        OneWay,
        |m, x, rng| x + size(m.rmin, m.rmax, uniform(rng)),
        |m, x, y| {
            let r = y - x;
            if r >= m.rmin && r <= m.rmax { -(r * (m.rmax / m.rmin).ln()).ln() } else { f64::NEG_INFINITY }
        }
    );
    variant!(
        /// rmin and rmax swapped in the size: r = rmax·e^(−ln(rmin/rmax)·ξ).
        SwappedBounds,
        |m, x, rng| signed(*x, m.rmax * (-(m.rmin / m.rmax).ln() * uniform(rng)).exp(), uniform(rng) < 0.5),
        |m, x, y| ln_t(m.rmin, m.rmax, (y - x).abs())
    );
    variant!(
        /// A lopsided coin: + with probability 0.4.
        Lopsided,
        |m, x, rng| signed(*x, size(m.rmin, m.rmax, uniform(rng)), uniform(rng) < 0.4),
        |m, x, y| ln_t(m.rmin, m.rmax, (y - x).abs())
    );
    variant!(
        /// The sign from the size's own ξ: big steps go up, small ones down.
        SharedUniform,
        |m, x, rng| {
            let xi = uniform(rng);
            signed(*x, size(m.rmin, m.rmax, xi), xi < 0.5)
        },
        |m, x, y| ln_t(m.rmin, m.rmax, (y - x).abs())
    );
    variant!(
        /// x ± r clamped to [0, 1].
        Clamped,
        |m, x, rng| signed(*x, size(m.rmin, m.rmax, uniform(rng)), uniform(rng) < 0.5).clamp(0.0, 1.0),
        |m, x, y| ln_t(m.rmin, m.rmax, (y - x).abs())
    );
    variant!(
        /// The density without the sign's ½.
        MissingHalf,
        |m, x, rng| signed(*x, size(m.rmin, m.rmax, uniform(rng)), uniform(rng) < 0.5),
        |m, x, y| {
            let r = (y - x).abs();
            if r >= m.rmin && r <= m.rmax { -(r * (m.rmax / m.rmin).ln()).ln() } else { f64::NEG_INFINITY }
        }
    );
    variant!(
        /// The density without its lower cutoff: +∞ at y = x.
        NoLowerCutoff,
        |m, x, rng| signed(*x, size(m.rmin, m.rmax, uniform(rng)), uniform(rng) < 0.5),
        |m, x, y| {
            let r = (y - x).abs();
            if r <= m.rmax { -(2.0 * r * (m.rmax / m.rmin).ln()).ln() } else { f64::NEG_INFINITY }
        }
    );
    variant!(
        /// Correct: x ± r wrapped around into [0, 1), its density over the
        /// circular distance.
        WrapAround,
        |m, x, rng| signed(*x, size(m.rmin, m.rmax, uniform(rng)), uniform(rng) < 0.5).rem_euclid(1.0),
        |m, x, y| {
            let d = (y - x).rem_euclid(1.0);
            ln_t(m.rmin, m.rmax, d.min(1.0 - d))
        }
    );
    variant!(
        /// Correct: r = rmin·e^(ln(rmax/rmin)·ξ), drawn up from rmin, the
        /// sign first.
        FromRmin,
        |m, x, rng| {
            let plus = uniform(rng) < 0.5;
            signed(*x, m.rmin * ((m.rmax / m.rmin).ln() * uniform(rng)).exp(), plus)
        },
        |m, x, y| ln_t(m.rmin, m.rmax, (y - x).abs())
    );
    variant!(
        /// Correct: ξ and the sign from one generator call.
        OneDraw,
        |m, x, rng| {
            let (xi, plus) = uniform_and_sign(rng);
            signed(*x, size(m.rmin, m.rmax, xi), plus)
        },
        |m, x, y| ln_t(m.rmin, m.rmax, (y - x).abs())
    );
}
