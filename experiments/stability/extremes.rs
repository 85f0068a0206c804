//! Mutation extremes: exponential steps with rmin/rmax = 1e-15 and with
//! rmin = rmax, and wrap-around on [0, 1) that never gives 1.0.

use serde::{Deserialize, Serialize};

use metro::engine::{Mutation, acceptance_general};
use metro::error::Result;
use metro::experiment::Ctx;
use metro::mutations::{Step1D, WrapWalk, wrap01};
use metro::report::num;
use metro::rng::uniform;
use metro::stats::{chi_square, interval};

use super::chains::{Interval01, Outcome};
use super::{Check, Params, Row, f1_bins, sci, slide_mix};

/// What the proposals of an exponential step from x = 0 (where x ± r is
/// exact) looked like.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Draws {
    pub rmin: f64,
    pub rmax: f64,
    pub r_min: f64,
    pub r_max: f64,
    pub nan: u64,
    pub off_fixed: u64,
    /// χ² p-value of log r against uniform (None for a fixed size).
    pub p_log_uniform: Option<f64>,
    /// ln T at both ends of the range gives a usable acceptance: finite
    /// densities for a range, the same point mass (+∞) both ways for a
    /// fixed size, and a = 1 between equal f either way.
    pub density_sane: bool,
}

/// How wrap-around fared on inputs built to hit 1.0.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Wrap {
    pub tried: u64,
    pub walk_tried: u64,
    pub bad: u64,
    pub naive_ones: u64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Measured {
    /// Each step's proposals, and the f1 histogram of the slide's mix with
    /// that step instead of the walk.
    pub steps: Vec<(Draws, Outcome)>,
    pub wrap: Wrap,
}

fn draws(m: &Step1D, rmin: f64, rmax: f64, n: u64, seed: u64) -> Draws {
    let mut rng = metro::rng::stream(seed, 0);
    let decades = ((rmax / rmin).log10().round() as usize).max(1);
    let mut counts = vec![0.0; decades];
    let (mut r_min, mut r_max, mut nan, mut off_fixed) = (f64::INFINITY, 0.0f64, 0, 0);
    for _ in 0..n {
        let r = m.propose(&0.0, &mut rng).state.abs();
        if r.is_nan() {
            nan += 1;
            continue;
        }
        r_min = r_min.min(r);
        r_max = r_max.max(r);
        off_fixed += (r != rmax) as u64;
        let k = ((rmax / r).log10().floor() as usize).min(decades - 1);
        counts[k] += 1.0;
    }
    let p_log_uniform =
        (rmin < rmax).then(|| chi_square(&counts, &vec![1.0 / decades as f64; decades]).p_value);
    // ln T at both ends of the range, and the extreme ξ of both ends. A
    // fixed size is a point mass: +∞ both ways, which the acceptance must
    // read as a ratio of 1, not as ∞ − ∞.
    let xi_max = ((1u64 << 53) - 1) as f64 / (1u64 << 53) as f64;
    let mut density_sane = true;
    if let Step1D::Exp(e) = *m {
        for r in [e.radius(0.0), e.radius(xi_max)] {
            r_min = r_min.min(r);
            r_max = r_max.max(r);
            let (forward, reverse) = (m.ln_density(&0.0, &r), m.ln_density(&r, &0.0));
            let kind_ok = if rmin < rmax {
                forward.is_finite() && reverse.is_finite()
            } else {
                forward == f64::INFINITY && reverse == f64::INFINITY
            };
            density_sane &= kind_ok && acceptance_general(1.0, 1.0, forward, reverse) == 1.0;
        }
    }
    Draws {
        rmin,
        rmax,
        r_min,
        r_max,
        nan,
        off_fixed,
        p_log_uniform,
        density_sane,
    }
}

fn wrap_check(n: u64, seed: u64) -> Wrap {
    let mut rng = metro::rng::stream(seed, 0);
    let mut w = Wrap {
        tried: 0,
        walk_tried: 0,
        bad: 0,
        naive_ones: 0,
    };
    let below_one = 1.0 - f64::EPSILON / 2.0;
    let check = |x: f64, w: &mut Wrap| {
        let y = wrap01(x);
        w.tried += 1;
        w.bad += !(0.0..1.0).contains(&y) as u64;
        w.naive_ones += (x - x.floor() == 1.0) as u64;
    };
    let fixed = [
        -1e-17,
        -1e-300,
        -5e-324,
        -0.0,
        0.0,
        1.0,
        below_one,
        -1.0,
        2.0,
        -f64::EPSILON / 4.0,
        3.0 - 4.0 * f64::EPSILON,
        -7.0 - 1e-16,
    ];
    for x in fixed {
        check(x, &mut w);
    }
    // Steps from near 0 and near 1 of sizes from 1 down to the denormals.
    for _ in 0..n / 2 {
        let u = uniform(&mut rng);
        let base = if u < 1.0 / 3.0 {
            uniform(&mut rng) * 1e-15
        } else if u < 2.0 / 3.0 {
            below_one - uniform(&mut rng) * 1e-15
        } else {
            uniform(&mut rng)
        };
        let size = 10f64.powf(-(uniform(&mut rng) * 323.0));
        let sign = if uniform(&mut rng) < 0.5 { 1.0 } else { -1.0 };
        check(base + sign * size, &mut w);
    }
    // The mutation itself, from the same kind of states, tiny and big widths.
    let mut x = 0.0;
    for i in 0..n / 2 {
        let width = [1e-17, 1e-300, 0.1, 2.0][(i % 4) as usize];
        let m = WrapWalk::new(width).expect("finite widths >= 0, however small or big");
        if i % 64 == 0 {
            x = [0.0, below_one, 5e-324][(i / 64 % 3) as usize];
        }
        x = m.propose(&x, &mut rng).state;
        w.walk_tried += 1;
        w.tried += 1;
        w.bad += !(0.0..1.0).contains(&x) as u64;
    }
    w
}

fn label(d: &Draws, p: &Params) -> String {
    if d.rmin == d.rmax {
        "exponential step, rmin = rmax".to_string()
    } else {
        format!("exponential step, rmin/rmax = {}", sci(p.extreme_ratio))
    }
}

pub fn measure(p: &Params, ctx: &Ctx) -> Result<Measured> {
    let exact = f1_bins(p.bins);
    let unit = super::scale::unit(p, &exact);
    let rmax = p.exp_rmax;
    let mut steps = Vec::new();
    for rmin in [rmax * p.extreme_ratio, rmax] {
        let m = Step1D::exp(rmin, rmax)?;
        let name = if rmin == rmax { "fixed" } else { "extreme" };
        let d = draws(&m, rmin, rmax, p.extreme_proposals, ctx.seed_for(name));
        let (mix, _) = unit.run(
            &Interval01(metro::targets::f1),
            &slide_mix(p, m),
            |_, rng| uniform(rng),
            ctx.seed_for(name),
        )?;
        steps.push((d, mix));
    }
    Ok(Measured {
        steps,
        wrap: wrap_check(p.extreme_proposals, ctx.seed_for("wrap")),
    })
}

pub fn rows(p: &Params, m: &Measured) -> Vec<Row> {
    let mut rows = Vec::new();
    for (d, mix) in &m.steps {
        let l1 = interval::mean(&mix.l1);
        let fixed = d.rmin == d.rmax;
        let (expected, shape_ok, shape) = if fixed {
            (
                "every proposal is x ± rmax exactly".to_string(),
                d.off_fixed == 0,
                format!("{} proposals ≠ ±rmax", d.off_fixed),
            )
        } else {
            let pv = d.p_log_uniform.unwrap_or(f64::NAN);
            (
                "r in [rmin, rmax], log r uniform (χ² p > 0.001)".to_string(),
                pv > 1e-3,
                format!("log r uniform: χ² p = {}", num(pv)),
            )
        };
        let sane = d.nan == 0
            && d.r_min >= d.rmin * (1.0 - 1e-12)
            && d.r_max <= d.rmax
            && d.density_sane
            && mix.nonfinite == 0;
        rows.push(Row {
            group: "mutation extremes",
            case: label(d, p),
            expected: format!("{expected}; no NaN; ln T usable (finite over a range, the same point mass both ways for a fixed size: a = 1 between equal f); f1 histogram of the mix with it: L1 below {}", num(p.l1_limit)),
            measured: format!(
                "r in [{}, {}] over {} proposals from x = 0; {shape}; NaN {}; ln T usable: {}; f1 mix L1 {}",
                sci(d.r_min),
                sci(d.r_max),
                p.extreme_proposals,
                d.nan,
                d.density_sane,
                l1.show()
            ),
            checks: vec![Check::fact(shape_ok && sane, 1), Check::below(l1, p.l1_limit)],
        });
    }
    let w = m.wrap;
    rows.push(Row {
        group: "mutation extremes",
        case: "wrap-around on [0, 1): mutations::wrap01 and WrapWalk".into(),
        expected: "no coordinate equals 1.0 or leaves [0, 1); a naive x − floor(x) is shown to fail on the same inputs".into(),
        measured: format!(
            "{} of {} wrapped values outside [0, 1) ({} of them WrapWalk proposals); naive x − floor(x): {} equal 1.0",
            w.bad, w.tried, w.walk_tried, w.naive_ones
        ),
        checks: vec![Check::fact(w.bad == 0 && w.naive_ones > 0, 1)],
    });
    rows
}
