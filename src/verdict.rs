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
mod tests {
    use super::*;

    fn e(value: f64, lo: f64, hi: f64) -> Estimate {
        Estimate::new(value, [lo, hi], 10, 0.95, Interval::StudentT)
    }

    #[test]
    fn three_states_from_the_interval() {
        assert_eq!(e(0.5, 0.2, 0.8).above(0.0).status, Status::Holds);
        assert_eq!(e(-0.5, -0.8, -0.2).above(0.0).status, Status::Fails);
        assert_eq!(e(0.1, -0.2, 0.4).above(0.0).status, Status::Unresolved);
        assert_eq!(e(0.5, 0.46, 0.54).within(0.45, 0.55).status, Status::Holds);
        assert_eq!(e(0.7, 0.6, 0.8).within(0.45, 0.55).status, Status::Fails);
        assert_eq!(e(0.7, 0.6, 0.8).outside(0.45, 0.55).status, Status::Holds);
        assert_eq!(
            e(0.5, 0.4, 0.6).outside(0.45, 0.55).status,
            Status::Unresolved
        );
    }

    #[test]
    fn equality_and_difference_with_a_tolerance() {
        assert_eq!(e(0.01, -0.02, 0.04).equals(0.0, 0.05).status, Status::Holds);
        assert_eq!(e(0.1, 0.06, 0.15).equals(0.0, 0.05).status, Status::Fails);
        // Missing the target by less than the tolerance is not a failure.
        assert_eq!(e(0.03, 0.01, 0.04).equals(0.0, 0.05).status, Status::Holds);
        assert_eq!(
            e(0.01, -0.2, 0.2).equals(0.0, 0.05).status,
            Status::Unresolved
        );
        assert_eq!(e(0.1, 0.06, 0.15).differs(0.0, 0.05).status, Status::Holds);
        // Excluding the target but reaching into the band decides nothing,
        // and "equals" and "differs" never hold together.
        for iv in [
            (0.025, 0.01, 0.04),
            (0.05, 0.03, 0.08),
            (0.1, 0.06, 0.15),
            (0.0, -0.3, 0.3),
        ] {
            let x = e(iv.0, iv.1, iv.2);
            let (eq, df) = (x.equals(0.0, 0.05).status, x.differs(0.0, 0.05).status);
            assert!(!(eq == Status::Holds && df == Status::Holds), "{iv:?}");
            assert_eq!(eq == Status::Holds, df == Status::Fails, "{iv:?}");
        }
        assert_eq!(
            e(0.025, 0.01, 0.04).differs(0.0, 0.05).status,
            Status::Fails
        );
        assert_eq!(
            e(0.05, 0.03, 0.08).differs(0.0, 0.05).status,
            Status::Unresolved
        );
        assert_eq!(
            e(0.01, -0.02, 0.04).differs(0.0, 0.05).status,
            Status::Fails
        );
        assert_eq!(
            e(0.01, -0.2, 0.2).differs(0.0, 0.05).status,
            Status::Unresolved
        );
    }

    #[test]
    fn unresolved_says_how_many_replicates_settle_it() {
        // Half-width 0.3 at n = 10, margin 0.1: (0.3/0.1)² · 10 = 90 with a
        // fixed quantile, fewer as t(n′−1) falls from 2.26 towards 1.97:
        // 10 · (1.97 · 3 / 2.26)² ≈ 69.
        let t = e(0.1, -0.2, 0.4).above(0.0);
        let n = t.replicates_to_settle().unwrap();
        assert!((66..=72).contains(&n), "{n}");
        // The side of the threshold counts: the same margin below a long
        // upper tail settles sooner than above it.
        let skew = e(0.1, 0.0, 0.9);
        assert!(
            skew.above(0.0).replicates_to_settle().unwrap()
                < skew.below(0.2).replicates_to_settle().unwrap()
        );
        let c = Claim::new("x > 0", t, "test");
        assert_eq!(c.status, Status::Unresolved);
        assert!(!c.holds);
        assert!(
            c.settle
                .as_deref()
                .unwrap()
                .contains(&format!("about {n} replicates"))
        );
        let on = Claim::new("x > 0", e(0.0, -0.1, 0.1).above(0.0), "test");
        assert!(on.settle.unwrap().contains("no number"));
    }

    #[test]
    fn combined_claims_fail_on_any_part_and_report_the_decider() {
        let c = Claim::all(
            "both",
            vec![e(0.5, 0.2, 0.8).above(0.0), e(-1.0, -2.0, -0.5).above(0.0)],
            "",
        );
        assert_eq!(c.status, Status::Fails);
        assert_eq!(c.estimate, Some(-1.0));
        let c = Claim::all(
            "both",
            vec![e(0.5, 0.2, 0.8).above(0.0), e(0.3, 0.01, 0.6).above(0.0)],
            "",
        );
        assert_eq!(c.status, Status::Holds);
        assert_eq!(c.estimate, Some(0.3));
        let f = Claim::all(
            "fact and test",
            vec![Test::fact(true, 64), e(0.5, 0.2, 0.8).above(0.0)],
            "",
        );
        assert_eq!((f.status, f.replicates), (Status::Holds, 10));
    }

    #[test]
    fn every_corrects_its_fails_and_any_its_holds() {
        // A part that misses at 95% but not at the Bonferroni level: "every"
        // leaves the claim unresolved instead of failing it.
        let part = |level: f64| {
            let h = if level > 0.96 { 0.3 } else { 0.15 };
            e(-0.2, -0.2 - h, -0.2 + h).above(0.0)
        };
        let c = Claim::every("all", |l| vec![part(l), e(1.0, 0.5, 1.5).above(0.0)], "");
        assert_eq!(c.status, Status::Unresolved);
        let c = Claim::all("raw", vec![part(0.95), e(1.0, 0.5, 1.5).above(0.0)], "");
        assert_eq!(c.status, Status::Fails);
        // One point clears at 95% but not at the Bonferroni level: "any"
        // does not hold on it; nor does it fail while a point is undecided.
        let point = |level: f64| {
            let h = if level > 0.96 { 0.3 } else { 0.15 };
            e(0.2, 0.2 - h, 0.2 + h).above(0.0)
        };
        let c = Claim::any(
            "some",
            |l| vec![point(l), e(-1.0, -1.5, -0.5).above(0.0)],
            "",
        );
        assert_eq!(c.status, Status::Unresolved);
        assert!(c.settle.unwrap().contains("1 of 2 parts undecided"));
        let c = Claim::any("some", |_| vec![e(1.0, 0.5, 1.5).above(0.0)], "");
        assert_eq!(c.status, Status::Holds);
        let c = Claim::any(
            "some",
            |_| {
                vec![
                    e(-1.0, -1.5, -0.5).above(0.0),
                    e(-2.0, -3.0, -1.0).above(0.0),
                ]
            },
            "",
        );
        assert_eq!((c.status, c.estimate), (Status::Fails, Some(-1.0)));
        // A condition not met leaves any interval undecided, and says why.
        let c = Claim::new(
            "ratio > 1",
            e(2.0, 1.5, 2.5)
                .above(1.0)
                .unless(Some("slope −0.3".into())),
            "",
        );
        assert_eq!(c.status, Status::Unresolved);
        assert_eq!(c.settle.as_deref(), Some("slope −0.3"));
    }

    #[test]
    fn json_shape() {
        let c = Claim::new("x > 0", e(0.5, 0.2, 0.8).above(0.0), "ev").timed();
        let v = serde_json::to_value(&c).unwrap();
        assert_eq!(v["status"], "holds");
        assert_eq!(v["holds"], true);
        assert_eq!(v["ci"], serde_json::json!([0.2, 0.8]));
        assert_eq!(v["threshold"], serde_json::json!({"above": 0.0}));
        assert_eq!(v["wall_clock"], true);
        let back: Claim = serde_json::from_value(v).unwrap();
        assert_eq!(back, c);
    }

    #[test]
    fn claims_get_their_experiment_s_prefix_and_bad_ids_are_refused() {
        let claim = |id: &str| Claim::new("c", e(1.0, 0.5, 1.5).above(0.0), "").id(id);
        let mut ok = vec![claim("slide27-mix-vs-mutate1"), claim("slide28")];
        identify("mutate-mix", &mut ok).unwrap();
        assert_eq!(ok[0].id, "mutate-mix/slide27-mix-vs-mutate1");
        for bad in [
            vec![claim("a"), claim("a")],
            vec![Claim::new("no id", e(1.0, 0.5, 1.5).above(0.0), "")],
            vec![claim("Slide 27")],
            vec![claim("-leading")],
        ] {
            let mut bad = bad;
            assert!(identify("x", &mut bad).is_err(), "{:?}", bad[0].id);
        }
    }

    #[test]
    fn parts_judged_once_decide_as_the_closure_form_does() {
        // Three parts whose 95% intervals all clear 0 but whose corrected
        // intervals do not: `every` holds on 95%, fails only on the corrected.
        let at = |level: f64| {
            let h = if level > LEVEL { 0.6 } else { 0.4 };
            vec![
                e(0.5, 0.5 - h, 0.5 + h),
                e(1.0, 0.6, 1.4),
                e(-0.5, -0.5 - h, -0.5 + h),
            ]
        };
        let est = |level: f64| -> Vec<Estimate> {
            at(level)
                .into_iter()
                .map(|x| Estimate { level, ..x })
                .collect()
        };
        let parts = Parts::of(est);
        assert_eq!(parts.len(), 3);
        assert_eq!(parts.corrected[0].level, bonferroni(3));
        let test = |_: usize, x: Estimate| x.above(0.0);
        let by_parts = Claim::every_of("c", &parts, test, "");
        let by_closure = Claim::every(
            "c",
            |l| est(l).into_iter().map(|x| x.above(0.0)).collect(),
            "",
        );
        assert_eq!(by_parts, by_closure);
        let any_parts = Claim::any_of("c", &parts, test, "");
        let any_closure = Claim::any(
            "c",
            |l| est(l).into_iter().map(|x| x.above(0.0)).collect(),
            "",
        );
        assert_eq!(any_parts, any_closure);
        // "Some part holds" on the first and last parts alone: the first
        // clears 0 at 95% but not at the corrected level, so it is
        // unresolved; a broken Parts holding the 95% intervals twice would
        // call it held.
        let two = Parts::of(|level| {
            let all = est(level);
            vec![all[0], all[2]]
        });
        let any_two = Claim::any_of("c", &two, test, "");
        assert_eq!(any_two.status, Status::Unresolved);
        let broken = Parts {
            at_95: two.at_95.clone(),
            corrected: two.at_95.clone(),
        };
        assert_eq!(Claim::any_of("c", &broken, test, "").status, Status::Holds);
    }
}
