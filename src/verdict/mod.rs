//! Verdicts: a slide's claim judged from an interval over replicates.
//!
//! A claim says a measured quantity lies above, below, inside or outside a
//! threshold. It **holds** when its whole 95% interval does, **fails** when the
//! whole interval says the opposite, and is **unresolved** otherwise; an
//! unresolved verdict says how many replicates would settle it if the
//! estimate stayed where it is. One seed decides nothing that a second seed
//! could reverse.
//!
//! One rule per claim kind:
//! - one quantity against a threshold ([`Claim::new`]): its 95% interval;
//! - every part holds ([`Claim::every`]): each part's 95% interval, no
//!   correction (all k must clear, which is already stricter than one); the
//!   claim fails when some part fails at the Bonferroni level 1 − 0.05/k, so
//!   that "fails" is as rare as 1 in 40 when the claim is true;
//! - some part holds ([`Claim::any`]): holds when a part holds at the
//!   Bonferroni level, fails only when every part fails at 95%, and stays
//!   unresolved while any part is undecided;
//! - "equals" ([`Estimate::equals`]) and "differs" ([`Estimate::differs`])
//!   are the two sides of one equivalence band target ± tolerance: one holds
//!   only where the other fails, and an interval across an edge of the band
//!   decides neither.

use std::fmt::Write as _;

use serde::{Deserialize, Serialize};

use crate::format::num;
use crate::stats::Estimate;
use crate::stats::interval::{Interval, LEVEL, bonferroni};

/// The three outcomes of a claim.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Status {
    Holds,
    Fails,
    Unresolved,
}

impl Status {
    /// Every part must hold; one failing part fails the whole.
    pub fn all(parts: impl IntoIterator<Item = Status>) -> Status {
        let mut out = Status::Holds;
        for s in parts {
            match s {
                Status::Fails => return Status::Fails,
                Status::Unresolved => out = Status::Unresolved,
                Status::Holds => {}
            }
        }
        out
    }

    /// The mark and word a report shows.
    pub fn mark(self) -> &'static str {
        match self {
            Status::Holds => "✅ holds",
            Status::Fails => "❌ fails",
            Status::Unresolved => "⚠️ unresolved",
        }
    }
}

/// What a claim says of its estimate.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Threshold {
    Above(f64),
    Below(f64),
    /// Inside [lo, hi].
    Within(f64, f64),
    /// Outside [lo, hi].
    Outside(f64, f64),
}

impl Threshold {
    fn status(&self, e: &Estimate) -> Status {
        let (lo, hi) = (e.lo, e.hi);
        if !(e.value.is_finite() || lo.is_finite() || hi.is_finite()) {
            return Status::Unresolved;
        }
        match *self {
            Threshold::Above(t) if lo > t => Status::Holds,
            Threshold::Above(t) if hi < t => Status::Fails,
            Threshold::Below(t) if hi < t => Status::Holds,
            Threshold::Below(t) if lo > t => Status::Fails,
            Threshold::Within(a, b) if a <= lo && hi <= b => Status::Holds,
            Threshold::Within(a, b) if hi < a || lo > b => Status::Fails,
            Threshold::Outside(a, b) if hi < a || lo > b => Status::Holds,
            Threshold::Outside(a, b) if a <= lo && hi <= b => Status::Fails,
            _ => Status::Unresolved,
        }
    }

    /// Distance from the estimate to the nearest edge that would decide it.
    fn margin(&self, v: f64) -> f64 {
        (v - self.nearest_edge(v)).abs()
    }

    /// The edge nearest to the estimate.
    fn nearest_edge(&self, v: f64) -> f64 {
        match *self {
            Threshold::Above(t) | Threshold::Below(t) => t,
            Threshold::Within(a, b) | Threshold::Outside(a, b) => {
                if (v - a).abs() <= (v - b).abs() { a } else { b }
            }
        }
    }

    /// `> 0`, `< 1`, `in [0.45, 0.55]`.
    pub fn show(&self) -> String {
        match *self {
            Threshold::Above(t) => format!("> {}", num(t)),
            Threshold::Below(t) => format!("< {}", num(t)),
            Threshold::Within(a, b) => format!("in [{}, {}]", num(a), num(b)),
            Threshold::Outside(a, b) if a == b => format!("≠ {}", num(a)),
            Threshold::Outside(a, b) => format!("outside [{}, {}]", num(a), num(b)),
        }
    }
}

/// One comparison of an estimate with a threshold, or a fact.
#[derive(Debug, Clone, PartialEq)]
pub struct Test {
    pub status: Status,
    pub estimate: Option<Estimate>,
    pub threshold: Option<Threshold>,
    /// Replicates the test rests on.
    pub replicates: usize,
    /// The distance from the estimate the interval must shrink below to
    /// decide, when it is not the distance to the threshold (see
    /// [`Estimate::equals`]).
    pub decisive: Option<f64>,
    /// Why the comparison decides nothing, when a condition of the claim
    /// is not met (an efficiency off the MSE ∝ 1/t regime): the test is
    /// then unresolved whatever its interval says.
    pub unmet: Option<String>,
}

impl Test {
    /// Compare `e` with `threshold`.
    pub fn of(e: Estimate, threshold: Threshold) -> Test {
        Test {
            status: threshold.status(&e),
            estimate: Some(e),
            threshold: Some(threshold),
            replicates: e.n,
            decisive: None,
            unmet: None,
        }
    }

    /// The test, unless `unmet` names a condition of the claim that does not
    /// hold: then it is unresolved, and the claim says why.
    pub fn unless(mut self, unmet: Option<String>) -> Test {
        if unmet.is_some() {
            self.status = Status::Unresolved;
            self.unmet = unmet;
        }
        self
    }

    /// A fact checked exactly over `replicates` runs (every run stayed on its
    /// side; the error message came after exactly N tries): no interval.
    pub fn fact(ok: bool, replicates: usize) -> Test {
        Test {
            status: if ok { Status::Holds } else { Status::Fails },
            estimate: None,
            threshold: None,
            replicates,
            decisive: None,
            unmet: None,
        }
    }

    /// How many replicates would decide, if the estimate and the spread of
    /// the runs stayed as they are: the smallest n′ at which the half-width
    /// on the threshold's side, h·(t(n′−1)/t(n−1))·√(n/n′), is below the
    /// distance from the estimate to the threshold. The side matters for an
    /// interval that is not symmetric (a ratio on the log scale), and so
    /// does the t quantile, which shrinks with n′. None when no number would
    /// (the estimate sits on the threshold), nothing is measured, or the
    /// interval is unbounded.
    pub fn replicates_to_settle(&self) -> Option<usize> {
        let (e, t) = (self.estimate?, self.threshold?);
        if self.unmet.is_some() || e.n < 2 {
            return None;
        }
        let (margin, side) = match self.decisive {
            // An equality settles once its interval fits in the band.
            Some(tol) => (tol, e.half_width()),
            None => {
                let edge = t.nearest_edge(e.value);
                let side = if edge >= e.value {
                    e.hi - e.value
                } else {
                    e.value - e.lo
                };
                ((e.value - edge).abs(), side)
            }
        };
        if margin.is_nan() || margin <= 0.0 || !side.is_finite() || side <= 0.0 {
            return None;
        }
        let n = e.n as f64;
        let t_now = crate::stats::interval::t_quantile(0.975, n - 1.0);
        // The width at n′ of an interval of the same spread.
        let width = |m: f64| {
            side * crate::stats::interval::t_quantile(0.975, m - 1.0) / t_now * (n / m).sqrt()
        };
        if width(1e12) >= margin {
            return None;
        }
        let (mut lo, mut hi) = (n, n.max(2.0));
        while width(hi) >= margin {
            lo = hi;
            hi *= 2.0;
        }
        while hi - lo > 1.0 {
            let mid = (0.5 * (lo + hi)).floor();
            if width(mid) >= margin {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        Some((hi as usize).max(e.n + 1))
    }

    /// How close to undecided a holding test is: margin over half-width.
    fn slack(&self) -> f64 {
        match (self.estimate, self.threshold) {
            (Some(e), Some(t)) if e.half_width() > 0.0 => t.margin(e.value) / e.half_width(),
            _ => f64::INFINITY,
        }
    }
}

impl Estimate {
    /// The claim "this is above `t`".
    pub fn above(self, t: f64) -> Test {
        Test::of(self, Threshold::Above(t))
    }
    /// The claim "this is below `t`".
    pub fn below(self, t: f64) -> Test {
        Test::of(self, Threshold::Below(t))
    }
    /// The claim "this lies in [lo, hi]".
    pub fn within(self, lo: f64, hi: f64) -> Test {
        Test::of(self, Threshold::Within(lo, hi))
    }
    /// The claim "this lies outside [lo, hi]".
    pub fn outside(self, lo: f64, hi: f64) -> Test {
        Test::of(self, Threshold::Outside(lo, hi))
    }

    /// The claim "this is `target`" (an unbiased estimator, a known
    /// probability), decided to `tolerance`: it holds when the interval lies
    /// within `target ± tolerance`, fails when it lies wholly outside, and is
    /// unresolved otherwise (an equivalence test).
    ///
    /// Failing as soon as the interval misses `target` exactly would fail a
    /// true claim in one seed of twenty, and flip with the seed; a bias
    /// smaller than the tolerance is below what the claim states anyway.
    /// An unresolved equality is settled once the interval is narrower than
    /// the tolerance: the estimate of an unbiased quantity drifts towards its
    /// target as replicates grow, so "if the estimate stays" would mislead.
    pub fn equals(self, target: f64, tolerance: f64) -> Test {
        let mut t = Test::of(
            self,
            Threshold::Within(target - tolerance, target + tolerance),
        );
        t.decisive = Some(tolerance);
        t
    }

    /// The claim "this differs from `target`" (a bias), the other side of
    /// [`Estimate::equals`]'s band: it holds when the interval lies wholly
    /// outside `target ± tolerance`, fails when it lies within it, and is
    /// unresolved otherwise. An interval that merely excludes `target` but
    /// reaches into the band is a difference smaller than the claim's
    /// tolerance may be, so it decides nothing (and the same interval can
    /// then never make "equals" and "differs" hold together).
    pub fn differs(self, target: f64, tolerance: f64) -> Test {
        Test::of(
            self,
            Threshold::Outside(target - tolerance, target + tolerance),
        )
    }
}

fn tests_of(parts: &Parts, level: f64, test: &impl Fn(usize, Estimate) -> Test) -> Vec<Test> {
    parts
        .at(level)
        .iter()
        .enumerate()
        .map(|(i, &e)| test(i, e))
        .collect()
}

/// Give every claim of experiment `name` its full id, `name/local`: each
/// local id is lower-case letters, digits and hyphens, none missing and
/// none twice.
pub fn identify(name: &str, claims: &mut [Claim]) -> Result<(), String> {
    let mut seen = std::collections::BTreeSet::new();
    for c in claims.iter_mut() {
        if c.id.is_empty() {
            return Err(format!("{name}: the claim \"{}\" has no id", c.claim));
        }
        let ok =
            c.id.chars()
                .all(|ch| ch.is_ascii_lowercase() || ch.is_ascii_digit() || ch == '-');
        if !ok || c.id.starts_with('-') || c.id.ends_with('-') {
            return Err(format!(
                "{name}: claim id `{}` is not lower-case words joined by hyphens",
                c.id
            ));
        }
        if !seen.insert(c.id.clone()) {
            return Err(format!("{name}: two claims share the id `{}`", c.id));
        }
        c.id = format!("{name}/{}", c.id);
    }
    Ok(())
}

/// Each part judged at two levels: `strict` (the Bonferroni level over the
/// parts) decides the outcome `on_strict`, 95% decides `on_loose`, and a
/// part that neither decides is unresolved (with the strict interval
/// where that is the claim's harder side).
fn two_levels(parts: impl Fn(f64) -> Vec<Test>, on_strict: Status, on_loose: Status) -> Vec<Test> {
    let loose = parts(LEVEL);
    let strict = parts(bonferroni(loose.len()));
    loose
        .into_iter()
        .zip(strict)
        .map(|(l, s)| {
            if s.status == on_strict {
                s
            } else if l.status == on_loose {
                l
            } else {
                let shown = if on_strict == Status::Holds { s } else { l };
                Test {
                    status: Status::Unresolved,
                    ..shown
                }
            }
        })
        .collect()
}

/// The unresolved test that needs the most replicates to settle.
fn least_settled(tests: &[Test]) -> Option<&Test> {
    tests
        .iter()
        .filter(|t| t.status == Status::Unresolved)
        .max_by_key(|t| t.replicates_to_settle().unwrap_or(usize::MAX))
}

/// The holding test nearest to undecided.
fn closest_call(tests: &[Test]) -> Option<&Test> {
    tests
        .iter()
        .filter(|t| t.estimate.is_some())
        .min_by(|a, b| a.slack().total_cmp(&b.slack()))
}

/// The estimates of a claim's k parts at both levels its verdict reads
/// ([`Claim::every_of`], [`Claim::any_of`]): 95%, and the Bonferroni level
/// 1 − 0.05/k. An experiment's analysis computes them once; its judge only
/// compares them with thresholds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Parts {
    pub at_95: Vec<Estimate>,
    pub corrected: Vec<Estimate>,
}

impl Parts {
    /// The parts `estimates(level)` gives, at both levels.
    pub fn of(estimates: impl Fn(f64) -> Vec<Estimate>) -> Parts {
        let at_95 = estimates(LEVEL);
        let corrected = estimates(bonferroni(at_95.len()));
        Parts { at_95, corrected }
    }

    pub fn len(&self) -> usize {
        self.at_95.len()
    }

    pub fn is_empty(&self) -> bool {
        self.at_95.is_empty()
    }

    /// The parts at `level`: one of the two this holds.
    fn at(&self, level: f64) -> &[Estimate] {
        if level == LEVEL {
            &self.at_95
        } else {
            debug_assert_eq!(level, bonferroni(self.len()), "a level Parts does not hold");
            &self.corrected
        }
    }
}

/// A statement of the lecture, checked against measured numbers.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Claim {
    /// Stable name, `experiment/what-it-claims`, by which a verdict is
    /// followed across runs and seeds (the sentence may be reworded).
    #[serde(default)]
    pub id: String,
    pub claim: String,
    pub status: Status,
    /// True exactly when `status` is `holds`.
    pub holds: bool,
    /// Independent runs the verdict rests on.
    pub replicates: usize,
    pub evidence: String,
    /// The quantity compared with the threshold, and its 95% interval.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub estimate: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub ci: Option<[f64; 2]>,
    /// The interval's two-sided level and how it was made.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub level: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub interval: Option<Interval>,
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub threshold: Option<Threshold>,
    /// For an unresolved claim: what sample size would settle it.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub settle: Option<String>,
    /// The verdict rests on wall-clock times, so it may differ between runs
    /// and thread counts of the same seed (nothing else may).
    pub wall_clock: bool,
}

impl Claim {
    /// A claim decided by one test.
    pub fn new(claim: impl Into<String>, test: Test, evidence: impl Into<String>) -> Claim {
        Claim::all(claim, vec![test], evidence)
    }

    /// A claim that holds when every part does and fails when one fails, the
    /// parts taken as given; its estimate is that of the part that decides
    /// it (the first failing one, else the least settled unresolved one,
    /// else the closest call). For parts that are intervals, prefer
    /// [`Claim::every`], which also corrects the "fails" direction.
    pub fn all(claim: impl Into<String>, tests: Vec<Test>, evidence: impl Into<String>) -> Claim {
        let status = Status::all(tests.iter().map(|t| t.status));
        let key = match status {
            Status::Fails => tests.iter().find(|t| t.status == Status::Fails),
            Status::Unresolved => least_settled(&tests),
            Status::Holds => closest_call(&tests),
        };
        Claim::assemble(claim.into(), status, key, &tests, evidence.into())
    }

    /// "Every part holds", the parts built by `parts(level)` at a two-sided
    /// level: it holds when every part holds at 95% (no correction: all k
    /// must clear, which is stricter than one), and fails when some part
    /// fails at the Bonferroni level 1 − 0.05/k, so that a true claim is
    /// failed at most 1 time in 40.
    pub fn every(
        claim: impl Into<String>,
        parts: impl Fn(f64) -> Vec<Test>,
        evidence: impl Into<String>,
    ) -> Claim {
        // A part fails on its Bonferroni interval and holds on its 95% one.
        let tests = two_levels(parts, Status::Fails, Status::Holds);
        Claim::all(claim, tests, evidence)
    }

    /// "Some part holds" (some point of a sweep is above a line), the parts
    /// built by `parts(level)`: it holds when a part holds at the Bonferroni
    /// level 1 − 0.05/k, so that k chances at a false "holds" add up to 1 in
    /// 40; it fails only when every part fails at 95%, and stays unresolved
    /// while any part is undecided.
    pub fn any(
        claim: impl Into<String>,
        parts: impl Fn(f64) -> Vec<Test>,
        evidence: impl Into<String>,
    ) -> Claim {
        // A part holds on its Bonferroni interval and fails on its 95% one.
        let tests = two_levels(parts, Status::Holds, Status::Fails);
        let status = if tests.iter().any(|t| t.status == Status::Holds) {
            Status::Holds
        } else if !tests.is_empty() && tests.iter().all(|t| t.status == Status::Fails) {
            Status::Fails
        } else {
            Status::Unresolved
        };
        let key = match status {
            Status::Holds => tests
                .iter()
                .filter(|t| t.status == Status::Holds)
                .max_by(|a, b| a.slack().total_cmp(&b.slack())),
            Status::Fails => tests.iter().min_by(|a, b| a.slack().total_cmp(&b.slack())),
            Status::Unresolved => tests
                .iter()
                .filter(|t| t.status == Status::Unresolved)
                .min_by_key(|t| t.replicates_to_settle().unwrap_or(usize::MAX)),
        };
        Claim::assemble(claim.into(), status, key, &tests, evidence.into())
    }

    fn assemble(
        claim: String,
        status: Status,
        key: Option<&Test>,
        tests: &[Test],
        evidence: String,
    ) -> Claim {
        let replicates = tests.iter().map(|t| t.replicates).min().unwrap_or(0);
        let settle = (status == Status::Unresolved).then(|| {
            let unresolved = tests
                .iter()
                .filter(|t| t.status == Status::Unresolved)
                .count();
            let parts = if tests.len() > 1 {
                format!("{unresolved} of {} parts undecided; ", tests.len())
            } else {
                String::new()
            };
            let unmet: Vec<&str> = tests.iter().filter_map(|t| t.unmet.as_deref()).collect();
            if !unmet.is_empty() {
                return format!("{parts}{}", unmet.join("; "));
            }
            match key {
                Some(t) if t.estimate.is_some_and(|e| !e.half_width().is_finite()) => format!(
                    "{parts}the interval is unbounded (fewer than 2 replicates, or a replicate gave a non-finite value)"
                ),
                Some(t) => match t.replicates_to_settle() {
                    Some(n) => format!(
                        "{parts}about {n} replicates (now {}) would settle it if the estimate stays",
                        t.replicates
                    ),
                    None => format!(
                        "{parts}no number of replicates settles it: the estimate sits on the threshold"
                    ),
                },
                None => format!("{parts}nothing measured decides it"),
            }
        });
        let e = key.and_then(|t| t.estimate);
        Claim {
            id: String::new(),
            claim,
            status,
            holds: status == Status::Holds,
            replicates,
            evidence,
            estimate: e.map(|e| e.value),
            ci: e.map(|e| [e.lo, e.hi]),
            level: e.map(|e| e.level),
            interval: e.map(|e| e.interval),
            threshold: key.and_then(|t| t.threshold),
            settle,
            wall_clock: false,
        }
    }

    /// [`Claim::every`] over parts computed in the analysis: `test(i, e)`
    /// compares part `i` with its threshold.
    pub fn every_of(
        claim: impl Into<String>,
        parts: &Parts,
        test: impl Fn(usize, Estimate) -> Test,
        evidence: impl Into<String>,
    ) -> Claim {
        Claim::every(claim, |level| tests_of(parts, level, &test), evidence)
    }

    /// [`Claim::any`] over parts computed in the analysis.
    pub fn any_of(
        claim: impl Into<String>,
        parts: &Parts,
        test: impl Fn(usize, Estimate) -> Test,
        evidence: impl Into<String>,
    ) -> Claim {
        Claim::any(claim, |level| tests_of(parts, level, &test), evidence)
    }

    /// Name the claim: `local` is its part of the id after the experiment's
    /// name, lower-case words joined by hyphens (`slide27-mix-vs-mutate1`).
    pub fn id(mut self, local: &str) -> Claim {
        self.id = local.to_string();
        self
    }

    /// Mark the claim as resting on wall-clock times.
    pub fn timed(mut self) -> Claim {
        self.wall_clock = true;
        self
    }

    /// One markdown bullet: mark, claim, estimate against threshold, evidence.
    pub fn markdown(&self) -> String {
        let mut s = format!("- **{}** — {}", self.status.mark(), self.claim);
        if let (Some(v), Some(t)) = (self.estimate, self.threshold) {
            let ci = self.ci.filter(|c| c[0] != c[1]).map_or(String::new(), |c| {
                format!(" [{}, {}]", num(c[0]), num(c[1]))
            });
            let _ = write!(s, " — measured {}{ci}, claim {}", num(v), t.show());
        }
        let _ = write!(
            s,
            "; {} replicate{}",
            self.replicates,
            if self.replicates == 1 { "" } else { "s" }
        );
        if self.wall_clock {
            s.push_str(", wall clock");
        }
        let _ = write!(s, " ({})", self.evidence);
        if let Some(settle) = &self.settle {
            let _ = write!(s, ". *{settle}.*");
        }
        s
    }
}

#[cfg(test)]
mod tests;
