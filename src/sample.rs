//! `metro sample`: the coursework playground. A 1D target typed as an
//! expression, a mixture of mutations typed as specs, a histogram compared
//! with the quadrature of the normalised target.

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::time::Instant;

use clap::Args;
use serde::Serialize;

use crate::engine::{Acceptance, Chain, run_parallel};
use crate::error::{Error, Result};
use crate::expr::Expr;
use crate::mutations::{Mixture, Step1D};
use crate::oned::Interval;
use crate::plot::{HistPanel, save_histograms_png};
use crate::stats::{Histogram, Trace, l1_error};

/// Probe points used to find a start and to check the target.
pub const PROBES: usize = 64;

#[derive(Args, Debug)]
#[command(
    after_help = "SPEC: uniform[@W] | walk:WIDTH[@W] | exp:RMIN:RMAX[@W]   (W: weight, default 1; weights are normalised)\n  \
    uniform        x' uniform on the domain (mutate1 of slide 24)\n  \
    walk:WIDTH     x' = x + WIDTH·(ξ − 0.5) (walk:0.1 is mutate2 of slide 25)\n  \
    exp:RMIN:RMAX  x' = x ± r, r = RMAX·e^(−ln(RMAX/RMIN)ξ), random sign (slide 44)\n\n\
    EXPR: a function of x with + - * / ^, parentheses, exp log sqrt abs sin cos min max, pi, e,\n  \
    comparisons < <= > >= == != (giving 1 or 0) and if(cond, a, b). Example:\n  \
    metro sample --target '(x-0.5)^2' --domain 0,1 --mutation uniform@0.1 --mutation walk:0.1@0.9 --plot f1.png"
)]
pub struct SampleArgs {
    /// Target f(x) >= 0 as an expression of x, e.g. '(x-0.5)^2'.
    #[arg(long, allow_hyphen_values = true)]
    target: String,
    /// State space [A, B] as A,B (f is 0 outside it).
    #[arg(long, value_name = "A,B", allow_hyphen_values = true)]
    domain: String,
    /// A mutation of the mixture (repeat for more). Default: uniform@0.1 walk:0.1@0.9.
    #[arg(long = "mutation", value_name = "SPEC")]
    mutations: Vec<String>,
    /// Mutations per chain.
    #[arg(long, default_value_t = 1_000_000)]
    steps: u64,
    /// Independent chains (seeds derived from --seed); their histograms are summed.
    #[arg(long, default_value_t = 1)]
    chains: usize,
    /// Worker threads (default: all cores). Results do not depend on it.
    #[arg(long)]
    threads: Option<usize>,
    /// Start state (default: the first of 64 evenly spaced points, the bin centres of 64 bins, with f > 0).
    #[arg(long, allow_hyphen_values = true)]
    start: Option<f64>,
    /// Histogram bins.
    #[arg(long, default_value_t = 100)]
    bins: usize,
    /// Seed.
    #[arg(long, default_value_t = crate::cli::DEFAULT_SEED)]
    seed: u64,
    /// Write the results as JSON to FILE (`-` for standard output).
    #[arg(long, value_name = "FILE")]
    json: Option<PathBuf>,
    /// Draw the histogram against the reference density into FILE.png.
    #[arg(long, value_name = "FILE.png")]
    plot: Option<PathBuf>,
}

/// What `--json` writes.
#[derive(Debug, Serialize)]
pub struct SampleResult {
    pub steps: u64,
    pub chains: usize,
    pub acceptance_rate: f64,
    pub acceptance_by_mutation: BTreeMap<String, f64>,
    pub edges: Vec<f64>,
    pub density: Vec<f64>,
    pub reference_density: Vec<f64>,
    pub l1_error: f64,
    pub ess: f64,
    pub elapsed_s: f64,
}

/// A mutation spec parsed: its label (the spec without weight), weight, mutation.
pub fn parse_mutation(spec: &str, lo: f64, hi: f64) -> Result<(String, f64, Step1D)> {
    let bad = |why: &str| Error::bad(format!("--mutation {spec:?}: {why}"));
    let (body, weight) = match spec.split_once('@') {
        Some((b, w)) => {
            let w: f64 = w
                .trim()
                .parse()
                .map_err(|_| bad("the weight after @ is not a number"))?;
            if !(w.is_finite() && w >= 0.0) {
                return Err(bad("the weight must be finite and >= 0"));
            }
            (b.trim(), w)
        }
        None => (spec.trim(), 1.0),
    };
    let parts: Vec<&str> = body.split(':').map(str::trim).collect();
    let number = |s: &str, name: &str| -> Result<f64> {
        let v: f64 = s
            .parse()
            .map_err(|_| bad(&format!("{name} {s:?} is not a number")))?;
        if v.is_finite() {
            Ok(v)
        } else {
            Err(bad(&format!("{name} must be finite")))
        }
    };
    let m = match parts.as_slice() {
        ["uniform"] => Step1D::uniform(lo, hi),
        ["walk", w] => {
            let w = number(w, "WIDTH")?;
            if w <= 0.0 {
                return Err(bad(&format!("WIDTH must be > 0, got {w}")));
            }
            Step1D::walk(w)
        }
        ["exp", a, b] => {
            let (rmin, rmax) = (number(a, "RMIN")?, number(b, "RMAX")?);
            if rmin <= 0.0 {
                return Err(bad(&format!("RMIN must be > 0, got {rmin}")));
            }
            if rmin > rmax {
                return Err(bad(&format!("RMIN must be <= RMAX, got {rmin} > {rmax}")));
            }
            Step1D::exp(rmin, rmax)
        }
        _ => {
            return Err(bad(
                "expected uniform[@W], walk:WIDTH[@W] or exp:RMIN:RMAX[@W]",
            ));
        }
    };
    Ok((body.to_string(), weight, m))
}

/// `A,B` with A < B, both finite.
pub fn parse_domain(s: &str) -> Result<(f64, f64)> {
    let bad = |why: &str| Error::bad(format!("--domain {s:?}: {why}"));
    let (a, b) = s.split_once(',').ok_or_else(|| bad("expected A,B"))?;
    let a: f64 = a.trim().parse().map_err(|_| bad("A is not a number"))?;
    let b: f64 = b.trim().parse().map_err(|_| bad("B is not a number"))?;
    if !(a.is_finite() && b.is_finite()) {
        return Err(bad("A and B must be finite"));
    }
    if a >= b {
        return Err(bad("the domain is empty or reversed: need A < B"));
    }
    if !(b - a).is_finite() {
        return Err(bad("B − A overflows"));
    }
    Ok((a, b))
}

pub fn run(args: SampleArgs) -> Result<()> {
    let (lo, hi) = parse_domain(&args.domain)?;
    let expr = Expr::parse(&args.target)
        .map_err(|e| Error::bad(format!("--target {:?}: {e}", args.target)))?;
    if args.bins == 0 || args.bins > 1_000_000 {
        return Err(Error::bad(format!(
            "--bins must be in 1..=1000000, got {}",
            args.bins
        )));
    }
    if args.chains == 0 || args.chains > 1_000_000 {
        return Err(Error::bad(format!(
            "--chains must be in 1..=1000000, got {}",
            args.chains
        )));
    }
    if args.steps == 0 {
        return Err(Error::bad("--steps must be >= 1, got 0"));
    }
    let specs: Vec<String> = if args.mutations.is_empty() {
        vec!["uniform@0.1".into(), "walk:0.1@0.9".into()]
    } else {
        args.mutations.clone()
    };
    let mut labels = Vec::new();
    let mut bases: Vec<String> = Vec::new();
    let mut weighted = Vec::new();
    for s in &specs {
        let (label, w, m) = parse_mutation(s, lo, hi)?;
        // Repeats of one spec get #2, #3, ...; a spec that merely starts the
        // same way (walk:0.1 vs walk:0.15) is another mutation.
        let n = bases.iter().filter(|b| **b == label).count();
        bases.push(label.clone());
        labels.push(if n == 0 {
            label
        } else {
            format!("{label}#{}", n + 1)
        });
        weighted.push((w, m));
    }
    let mixture = Mixture::new(weighted).map_err(|e| Error::bad(format!("--mutation: {e}")))?;

    let f = |x: f64| expr.eval(x);
    let target = Interval { lo, hi, f };
    let probes: Vec<f64> = (0..PROBES)
        .map(|i| lo + (hi - lo) * (i as f64 + 0.5) / PROBES as f64)
        .collect();
    for &x in &probes {
        let v = f(x);
        if !(v >= 0.0 && v.is_finite()) {
            return Err(Error::bad(format!(
                "--target {:?} is {v} at x = {x}: f must be finite and >= 0",
                args.target
            )));
        }
    }
    let x0 = match args.start {
        Some(x) => {
            if !(x >= lo && x <= hi) {
                return Err(Error::bad(format!("--start {x} is outside the domain [{lo}, {hi}]")));
            }
            x
        }
        None => *probes.iter().find(|&&x| f(x) > 0.0).ok_or_else(|| {
            Error::bad(format!(
                "--target {:?} is 0 at all {PROBES} probe points of [{lo}, {hi}]: give --start where f > 0",
                args.target
            ))
        })?,
    };
    let bad_target =
        |e: crate::engine::InvalidTarget| Error::bad(format!("--target {:?}: {e}", args.target));

    let started = Instant::now();
    let runs = crate::cli::with_threads(args.threads, |_| {
        run_parallel(args.chains, args.seed, |_, rng| {
            let mut rec = (Histogram::new(lo, hi, args.bins), Trace::new(1 << 16));
            let mut chain = Chain::new(&target, mixture.clone(), x0, rng)?;
            chain.run(args.steps, &mut rec)?;
            Ok((rec.0, rec.1.ess(), chain.stats))
        })
    })?;
    let elapsed = started.elapsed().as_secs_f64();
    let mut hist = Histogram::new(lo, hi, args.bins);
    let mut acceptance = Acceptance::default();
    let mut ess = 0.0;
    for r in runs {
        let (h, e, s) = r.map_err(bad_target)?;
        hist.merge(&h);
        acceptance.merge(&s);
        ess += e;
    }

    let edges = hist.edges();
    let reference = crate::stats::reference_masses(f, &edges);
    let width = (hi - lo) / args.bins as f64;
    let masses = hist.masses();
    let result = SampleResult {
        steps: args.steps,
        chains: args.chains,
        acceptance_rate: acceptance.rate(),
        acceptance_by_mutation: labels
            .iter()
            .enumerate()
            .map(|(k, l)| (l.clone(), acceptance.rate_of(k)))
            .collect(),
        density: masses.iter().map(|m| m / width).collect(),
        reference_density: reference.iter().map(|m| m / width).collect(),
        l1_error: l1_error(&masses, &reference),
        edges,
        ess,
        elapsed_s: elapsed,
    };

    crate::cli::emit(&format!(
        "{} steps × {} chain(s) in {:.3} s: acceptance {:.4}, L1 error {:.5} ({} bins), ESS {:.0}\n",
        result.steps,
        result.chains,
        elapsed,
        result.acceptance_rate,
        result.l1_error,
        args.bins,
        result.ess
    ))?;
    for (k, v) in &result.acceptance_by_mutation {
        crate::cli::emit(&format!("  acceptance of {k}: {v:.4}\n"))?;
    }
    if let Some(path) = &args.json {
        let text =
            serde_json::to_string_pretty(&result).map_err(|e| Error::failed(e.to_string()))? + "\n";
        if path.as_os_str() == "-" {
            crate::cli::emit(&text)?;
        } else {
            std::fs::write(path, text)
                .map_err(|e| Error::bad(format!("--json {}: {e}", path.display())))?;
        }
    }
    if let Some(path) = &args.plot {
        let step: Vec<(f64, f64)> = result
            .edges
            .windows(2)
            .zip(&result.reference_density)
            .flat_map(|(e, &d)| [(e[0], d), (e[1], d)])
            .collect();
        let panel = HistPanel {
            title: format!(
                "L1 = {:.4}, acceptance {:.3}",
                result.l1_error, result.acceptance_rate
            ),
            edges: result.edges.clone(),
            density: result.density.clone(),
            reference: step,
            reference_name: "normalised target (quadrature)".into(),
        };
        let title = format!(
            "f(x) = {} — {} steps × {} chain(s)",
            args.target, args.steps, args.chains
        );
        save_histograms_png(path, &title, &[panel], 1)
            .map_err(|e| Error::bad(format!("--plot {}: {e}", path.display())))?;
    }
    Ok(())
}
