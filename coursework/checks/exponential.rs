//! Checks of assignment 04, the exponential mutation: its step sizes are
//! log-uniform on [rmin, rmax], both directions are taken, its density is a
//! symmetric density, and its chain samples a target.

use metro::engine::Mutation;
use metro::error::{Error, Result};
use metro::grade::{Check, Grading};
use metro::report::num;
use metro::stats::{Histogram, chi_square};
use metro::targets::{f1, f1_pdf};
use metro::testing::{density_1d, gof_1d};

use crate::common::histogram_figure;

const RMIN: f64 = 1e-4;
const RMAX: f64 = 0.5;

pub fn grade<M: Mutation<f64> + Clone + Sync>(
    new: fn(f64, f64) -> M,
    g: &Grading,
) -> Result<(Vec<Check>, Vec<String>)> {
    let m = new(RMIN, RMAX);
    let mut rng = metro::rng::stream(g.seed, 4);
    let n = 200_000;
    let decades = (RMAX / RMIN).log10();
    // Steps from x = 0, where x ± r is exact: log r in 8 equal bins.
    let mut logs = Histogram::new(RMIN.log10(), RMAX.log10(), 8);
    let (mut plus, mut outside, mut lo, mut hi) = (0u64, 0u64, f64::INFINITY, 0.0f64);
    for _ in 0..n {
        let d = m.propose(&0.0, &mut rng).state;
        let r = d.abs();
        plus += (d > 0.0) as u64;
        outside += !(RMIN * (1.0 - 1e-12)..=RMAX).contains(&r) as u64;
        lo = lo.min(r);
        hi = hi.max(r);
        logs.add(r.log10(), 1.0);
    }
    let c = chi_square(&logs.weights(), &[1.0 / 8.0; 8]);
    // Where the sizes pile up, in decades from rmax: a uniform r has nearly
    // all of them in the top decade.
    let top = logs.masses()[7];
    let mut checks = vec![
        Check::new(
            format!("every step size r = |x′ − x| is in [rmin, rmax] = [{RMIN}, {RMAX}]"),
            outside == 0,
            format!("{n} proposals from x = 0: r from {} to {}, {outside} outside", num(lo), num(hi)),
        )
        .diagnose("r = rmax·e^(−ln(rmax/rmin)·ξ) lies in (rmin, rmax] for ξ in [0, 1)"),
        Check::new(
            "ln r is uniform: every scale between rmin and rmax is tried equally often",
            c.p_value > 1e-3,
            format!(
                "χ² of log10 r over 8 equal bins of {:.1} decades: {:.1} on {} dof, p = {:.3e}; {}% in the top bin (12.5% expected)",
                decades,
                c.statistic,
                c.dof,
                c.p_value,
                num(100.0 * top)
            ),
        )
        .diagnose(if top > 0.5 {
            "r is uniform on [rmin, rmax], so nearly every step is big: slide 44's r = rmax·e^(−ln(rmax/rmin)·ξ) makes ln r uniform"
        } else {
            "ln r should be uniform on [ln rmin, ln rmax]: r = rmax·e^(−ln(rmax/rmin)·ξ)"
        }),
    ];
    let share = plus as f64 / n as f64;
    let z = (share - 0.5) / (0.25 / n as f64).sqrt();
    checks.push(
        Check::new(
            "steps go both ways, half of them each",
            z.abs() < 4.0,
            format!("{}% of the steps positive (z = {z:.1})", num(100.0 * share)),
        )
        .diagnose(
            "x′ = x ± r: choose the sign with a second uniform number, or the chain drifts one way",
        ),
    );
    let at = density_1d(&m, &[0.3, 0.6], (-1.0, 2.0), &[RMIN, RMAX]);
    let (worst, asym) = at.iter().fold((0.0f64, 0.0f64), |(w, a), d| {
        (w.max((d.integral - 1.0).abs()), a.max(d.asymmetry))
    });
    checks.push(
        Check::new(
            "ln_density is a symmetric density: ∫ T(x → y) dy = 1 and T(x → y) = T(y → x)",
            worst < 1e-4 && asym < 1e-12,
            format!(
                "∫ T dy = {} and {}; largest |ln T(x→y) − ln T(y→x)| = {}",
                num(at[0].integral),
                num(at[1].integral),
                num(asym)
            ),
        )
        .diagnose("T(x → y) = 1/(2·r·ln(rmax/rmin)) for r = |y − x| in [rmin, rmax] (the 2 is the sign), −∞ outside"),
    );
    let gof = gof_1d(f1, (0.0, 1.0), &m, 2_000, 20_000, 40, g.seed)
        .map_err(|e| Error::failed(e.to_string()))?;
    checks.push(
        Check::new(
            "its chain samples f1 = (x − 0.5)² (χ² of 20,000 chains' final states)",
            gof.passes(),
            format!(
                "χ² = {:.1} on {} dof, p = {:.3e}; acceptance {}",
                gof.chi_square.statistic,
                gof.chi_square.dof,
                gof.chi_square.p_value,
                num(gof.acceptance)
            ),
        )
        .diagnose("the chain's states do not follow f1: with a symmetric mutation the engine needs only its proposals"),
    );
    let edges = logs.edges();
    let fig_r = histogram_figure(
        g,
        "log_r",
        &format!("log10 of {n} step sizes (χ² p = {:.3})", c.p_value),
        &edges,
        &logs.masses(),
        |_| 1.0 / decades,
        "log-uniform: 1/decades",
    )?;
    let fig = histogram_figure(
        g,
        "states",
        &format!(
            "Final states of 20,000 chains on f1 (χ² p = {:.3})",
            gof.chi_square.p_value
        ),
        &gof.edges,
        &gof.masses,
        f1_pdf,
        "f1 normalised",
    )?;
    Ok((checks, vec![fig_r, fig]))
}

/// The common wrong answers.
pub mod wrong {
    use metro::engine::{Mutation, Proposal};
    use metro::rng::{Rng, uniform};

    /// r uniform on [rmin, rmax].
    #[derive(Debug, Clone, Copy)]
    pub struct UniformSize {
        pub rmin: f64,
        pub rmax: f64,
    }

    impl UniformSize {
        pub fn new(rmin: f64, rmax: f64) -> UniformSize {
            UniformSize { rmin, rmax }
        }
    }

    impl Mutation<f64> for UniformSize {
        const SYMMETRIC: bool = true;
        fn propose(&self, x: &f64, rng: &mut Rng) -> Proposal<f64> {
            let r = self.rmin + (self.rmax - self.rmin) * uniform(rng);
            let state = if uniform(rng) < 0.5 { x + r } else { x - r };
            Proposal { state, kind: 0 }
        }
        fn ln_density(&self, x: &f64, y: &f64) -> f64 {
            let r = (y - x).abs();
            if r >= self.rmin && r <= self.rmax {
                -(2.0 * (self.rmax - self.rmin)).ln()
            } else {
                f64::NEG_INFINITY
            }
        }
        fn kind_names(&self) -> Vec<String> {
            vec!["uniform size".into()]
        }
    }

    /// Only positive steps.
    #[derive(Debug, Clone, Copy)]
    pub struct OneWay {
        pub rmin: f64,
        pub rmax: f64,
    }

    impl OneWay {
        pub fn new(rmin: f64, rmax: f64) -> OneWay {
            OneWay { rmin, rmax }
        }
    }

    impl Mutation<f64> for OneWay {
        const SYMMETRIC: bool = true;
        fn propose(&self, x: &f64, rng: &mut Rng) -> Proposal<f64> {
            let r = self.rmax * (-(self.rmax / self.rmin).ln() * uniform(rng)).exp();
            Proposal {
                state: x + r,
                kind: 0,
            }
        }
        fn ln_density(&self, x: &f64, y: &f64) -> f64 {
            let r = y - x;
            if r >= self.rmin && r <= self.rmax {
                -(r * (self.rmax / self.rmin).ln()).ln()
            } else {
                f64::NEG_INFINITY
            }
        }
        fn kind_names(&self) -> Vec<String> {
            vec!["one way".into()]
        }
    }
}
