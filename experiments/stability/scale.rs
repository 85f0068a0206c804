//! Scale: the target c·f1 for c = 1e-300, 1e300 and 1e-320 (denormal) must
//! sample f1's shape, with the symmetric mix and with an asymmetric one (the
//! engine's log-domain path), paired run by run with f1 itself.

use serde::{Deserialize, Serialize};

use metro::error::Result;
use metro::experiment::Ctx;
use metro::mutations::{Mixture, Step1D};
use metro::report::num;
use metro::rng::uniform;
use metro::stats::{interval, l1_error, mean};
use metro::targets::f1;

use super::chains::{Case, Interval01, Outcome, own_masses};
use super::{Check, Params, Row, f1_bins, sci, slide_mix};

/// One factor c with one mixture.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Scaled {
    pub c: f64,
    pub mutation: String,
    pub outcome: Outcome,
    /// Each run's L1 against f1's exact masses (not c·f1's own).
    pub l1_to_f1: Vec<f64>,
    /// L1 between c·f1's own bin masses and f1's: what storing c·f1 loses.
    pub representation: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Measured {
    /// f1 itself with the symmetric mix, and with the asymmetric ramp mix
    /// (same seeds as every scaled run).
    pub base: Outcome,
    pub base_ramp: Outcome,
    pub cases: Vec<Scaled>,
}

/// The ramp independence sampler makes the mix asymmetric, so the
/// acceptance takes the log-domain path of the engine.
fn ramp_mix(p: &Params) -> Result<Mixture<Step1D>> {
    Ok(Mixture::new(vec![
        (p.mix_uniform, Step1D::ramp(0.0, 1.0)?),
        (1.0 - p.mix_uniform, Step1D::walk(p.walk_width)?),
    ])
    .expect("probabilities validated"))
}

/// The unit case: `runs` chains on [0, 1] measured against f1's bins.
pub fn unit<'a>(p: &Params, reference: &'a [f64]) -> Case<'a> {
    Case {
        window: (0.0, 1.0),
        reference,
        domain: (0.0, 1.0),
        split: 0.5,
        steps: p.mutations,
        runs: p.runs,
    }
}

pub fn measure(p: &Params, ctx: &Ctx) -> Result<Measured> {
    let exact = f1_bins(p.bins);
    let case = unit(p, &exact);
    let anywhere = |_: usize, rng: &mut metro::rng::Generator| uniform(rng);
    let scaled = |c: f64| Interval01(move |x: f64| c * f1(x));
    let (sym, ramp) = (slide_mix(p, Step1D::walk(p.walk_width)?), ramp_mix(p)?);
    let seed = ctx.seed_for("scale");
    let base = case.run(&scaled(1.0), &sym, anywhere, seed)?.0;
    let base_ramp = case.run(&scaled(1.0), &ramp, anywhere, seed)?.0;
    let mut cases = Vec::new();
    for &c in &p.scales {
        for (label, m) in [("symmetric mix", &sym), ("asymmetric ramp mix", &ramp)] {
            // c·f1 as stored: near 1e-320 only ~500 levels are left, so the
            // target itself is f1 only to that resolution.
            let own = own_masses(|x| c * f1(x), p.bins);
            let (outcome, masses) = Case {
                reference: &own,
                ..case
            }
            .run(&scaled(c), m, anywhere, seed)?;
            cases.push(Scaled {
                c,
                mutation: label.into(),
                l1_to_f1: masses.iter().map(|m| l1_error(m, &exact)).collect(),
                representation: l1_error(&own, &exact),
                outcome,
            });
        }
    }
    Ok(Measured {
        base,
        base_ramp,
        cases,
    })
}

pub fn rows(p: &Params, m: &Measured) -> Vec<Row> {
    m.cases
        .iter()
        .map(|s| {
            let reference = if s.mutation.starts_with("asymmetric") {
                &m.base_ramp
            } else {
                &m.base
            };
            // Same seeds: the paired difference of the L1 errors, run by run.
            let d: Vec<f64> = s
                .outcome
                .l1
                .iter()
                .zip(&reference.l1)
                .map(|(a, b)| a - b)
                .collect();
            let l0 = mean(&reference.l1);
            let diff = interval::mean(&d);
            let finite = s.outcome.nonfinite == 0 && s.outcome.masses.iter().all(|x| x.is_finite());
            Row {
                group: "scale",
                case: format!("{} × f1, {}", sci(s.c), s.mutation),
                expected: format!(
                    "samples c·f1 as well as f1: the L1 error against c·f1's own bin masses minus f1's, run by run on the same seeds, within ±{}% of f1's L1 {}; no NaN or inf",
                    num(100.0 * p.equal_tolerance),
                    num(l0)
                ),
                measured: format!(
                    "L1 {} (unscaled {}); paired difference {}; against f1's masses {}, of which c·f1's representation accounts for {}; NaN/inf {}",
                    num(mean(&s.outcome.l1)),
                    num(l0),
                    diff.show(),
                    num(mean(&s.l1_to_f1)),
                    num(s.representation),
                    s.outcome.nonfinite
                ),
                checks: vec![
                    Check::equals(diff, 0.0, p.equal_tolerance * l0),
                    Check::fact(finite, p.runs),
                ],
            }
        })
        .collect()
}
