//! What a `metro sample` run is asked for, in one type read both from the
//! command line and from `metro serve`'s JSON, so that the page and the
//! command cannot drift apart: the same fields, defaults, parsers and error
//! messages. [`Settings::prepare`] checks everything before a chain runs;
//! [`Settings::command_line`] writes the settings back as the command that
//! reproduces them.

use clap::{Args, ValueEnum};
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::mutations::Step1D;

/// Mutations per chain when none is asked for.
pub const DEFAULT_STEPS: u64 = 1_000_000;
/// Chains when none is asked for.
pub const DEFAULT_CHAINS: usize = 4;
/// Histogram bins when none is asked for.
pub const DEFAULT_BINS: usize = 100;
/// The mixture when no `--mutation` is given: slide 27's 10%/90% mix of
/// mutate1 and mutate2.
pub const DEFAULT_MUTATIONS: [&str; 2] = ["uniform@0.1", "walk:0.1@0.9"];
/// Most histogram bins (memory: a few per chain and batch).
pub const MAX_BINS: usize = 1_000_000;
/// Most chains of one run.
pub const MAX_CHAINS: usize = 1_000_000;
/// Most repeats of one run.
pub const MAX_REPEAT: usize = 10_000;

/// What each step records into the histogram.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, ValueEnum, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Record {
    /// Slide 15: x with weight 1 − a and x′ with weight a.
    #[default]
    ExpectedValues,
    /// Slide 13: the state after the step, weight 1.
    Visited,
}

impl From<Record> for crate::oned::Recording {
    fn from(r: Record) -> Self {
        match r {
            Record::ExpectedValues => crate::oned::Recording::ExpectedValues,
            Record::Visited => crate::oned::Recording::Visited,
        }
    }
}

/// One run's settings: `metro sample`'s options and `metro serve`'s request.
#[derive(Args, Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Settings {
    /// Target f(x) >= 0 as an expression of x, e.g. '(x-0.5)^2'.
    #[arg(long, allow_hyphen_values = true)]
    pub target: String,
    /// State space [A, B] as A,B (f is 0 outside it).
    #[arg(long, value_name = "A,B", allow_hyphen_values = true)]
    pub domain: String,
    /// A mutation of the mixture (repeat for more). Default: uniform@0.1 walk:0.1@0.9.
    #[arg(long = "mutation", value_name = "SPEC")]
    pub mutations: Vec<String>,
    /// Mutations per chain.
    #[arg(long, default_value_t = DEFAULT_STEPS, allow_hyphen_values = true)]
    pub steps: u64,
    /// Independent chains (seeds derived from --seed), started at stratified
    /// points of the domain; their histograms are summed, and their
    /// disagreement is what R̂ and the ESS measure.
    #[arg(long, default_value_t = DEFAULT_CHAINS, allow_hyphen_values = true)]
    pub chains: usize,
    /// Start every chain here (default: one uniform point in each of `chains`
    /// equal strata of the domain, so a chain stuck in one mode shows).
    #[arg(long, allow_hyphen_values = true)]
    pub start: Option<f64>,
    /// Histogram bins.
    #[arg(long, default_value_t = DEFAULT_BINS, allow_hyphen_values = true)]
    pub bins: usize,
    /// Seed (repeat k uses a seed derived from it).
    #[arg(long, default_value_t = crate::experiment::DEFAULT_SEED, allow_hyphen_values = true)]
    pub seed: u64,
    /// Run K independent repeats (seeds derived from --seed) and report the
    /// mean and 95% interval of every number, to compare two mixes.
    #[arg(long, default_value_t = 1, allow_hyphen_values = true)]
    pub repeat: usize,
    /// What each step records: x with 1 − a and x′ with a (slide 15's
    /// expected values), or the state after the step with weight 1 (slide 13).
    #[arg(long, value_enum, default_value_t = Record::ExpectedValues)]
    pub recording: Record,
}

impl Default for Settings {
    /// The command line's defaults, with the slide's f1 on [0, 1].
    fn default() -> Self {
        Settings {
            target: "(x-0.5)^2".into(),
            domain: "0,1".into(),
            mutations: Vec::new(),
            steps: DEFAULT_STEPS,
            chains: DEFAULT_CHAINS,
            start: None,
            bins: DEFAULT_BINS,
            seed: crate::experiment::DEFAULT_SEED,
            repeat: 1,
            recording: Record::ExpectedValues,
        }
    }
}

impl Settings {
    /// The mutation specs, the default mixture when none is given.
    pub fn mutation_specs(&self) -> Vec<String> {
        if self.mutations.is_empty() {
            DEFAULT_MUTATIONS.iter().map(|s| s.to_string()).collect()
        } else {
            self.mutations.clone()
        }
    }

    /// Check the counts, each against its bound, naming the option.
    pub fn check_counts(&self) -> Result<()> {
        if self.bins == 0 || self.bins > MAX_BINS {
            return Err(Error::bad(format!(
                "--bins must be in 1..={MAX_BINS}, got {}",
                self.bins
            )));
        }
        if self.chains == 0 || self.chains > MAX_CHAINS {
            return Err(Error::bad(format!(
                "--chains must be in 1..={MAX_CHAINS}, got {}",
                self.chains
            )));
        }
        if self.steps == 0 {
            return Err(Error::bad("--steps must be >= 1, got 0"));
        }
        if self.repeat == 0 || self.repeat > MAX_REPEAT {
            return Err(Error::bad(format!(
                "--repeat must be in 1..={MAX_REPEAT}, got {}",
                self.repeat
            )));
        }
        Ok(())
    }

    /// The seed of repeat `k`: the run's own for the first, derived ones after.
    pub fn repeat_seed(&self, k: usize) -> u64 {
        if k == 0 {
            self.seed
        } else {
            crate::rng::derive_seed(self.seed, k as u64)
        }
    }

    /// The `metro sample` command that runs these settings: every option
    /// written out (defaults too, so the line still means the same if a
    /// default changes), each word quoted for a POSIX shell where needed.
    pub fn command_line(&self) -> String {
        let mut words: Vec<String> = vec!["metro".into(), "sample".into()];
        let mut opt = |name: &str, value: String| {
            words.push(format!("--{name}"));
            words.push(shell_word(&value));
        };
        opt("target", self.target.clone());
        opt("domain", self.domain.clone());
        for m in &self.mutation_specs() {
            opt("mutation", m.clone());
        }
        opt("steps", self.steps.to_string());
        opt("chains", self.chains.to_string());
        if let Some(x) = self.start {
            opt("start", x.to_string());
        }
        opt("bins", self.bins.to_string());
        opt("seed", self.seed.to_string());
        if self.repeat != 1 {
            opt("repeat", self.repeat.to_string());
        }
        if self.recording != Record::ExpectedValues {
            opt("recording", "visited".into());
        }
        words.join(" ")
    }
}

/// `s` as one word of a POSIX shell: as it is when it holds only characters
/// no shell treats specially, else in single quotes (a quote inside as '\'').
pub fn shell_word(s: &str) -> String {
    let plain = |c: char| c.is_ascii_alphanumeric() || "_.,:@%+=/-".contains(c);
    if !s.is_empty() && s.chars().all(plain) {
        s.to_string()
    } else {
        format!("'{}'", s.replace('\'', r"'\''"))
    }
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
    // The checks above name the spec's own words (WIDTH, RMIN); the
    // constructors' check is the backstop, in the same one-line form.
    let m = match parts.as_slice() {
        ["uniform"] => Step1D::uniform(lo, hi),
        ["walk", w] => {
            let w = number(w, "WIDTH")?;
            if w <= 0.0 {
                return Err(bad(&format!("WIDTH must be > 0, got {w}")));
            }
            Step1D::walk(w)
        }
        ["gauss", s] => {
            let s = number(s, "SIGMA")?;
            if s <= 0.0 {
                return Err(bad(&format!("SIGMA must be > 0, got {s}")));
            }
            Step1D::gauss(s)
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
                "expected uniform[@W], walk:WIDTH[@W], gauss:SIGMA[@W] or exp:RMIN:RMAX[@W]",
            ));
        }
    }
    .map_err(|e| bad(&e.to_string()))?;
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn command_lines_quote_what_a_shell_would_change() {
        assert_eq!(shell_word("walk:0.1@0.9"), "walk:0.1@0.9");
        assert_eq!(shell_word("-1,2"), "-1,2");
        assert_eq!(shell_word("(x-0.5)^2"), "'(x-0.5)^2'");
        assert_eq!(shell_word("it's"), r"'it'\''s'");
        assert_eq!(shell_word(""), "''");
        let s = Settings {
            recording: Record::Visited,
            repeat: 3,
            ..Settings::default()
        };
        assert_eq!(
            s.command_line(),
            "metro sample --target '(x-0.5)^2' --domain 0,1 --mutation uniform@0.1 \
             --mutation walk:0.1@0.9 --steps 1000000 --chains 4 --bins 100 --seed 2003 \
             --repeat 3 --recording visited"
        );
    }
}
