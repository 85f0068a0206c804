//! Verdicts: a slide's claim judged from an interval over replicates.
//!
//! A claim says a measured quantity lies above, below, inside or outside a
//! threshold. It **holds** when its whole 95% interval does, **fails** when the
//! whole interval says the opposite, and is **unresolved** otherwise; an
//! unresolved verdict says how many replicates would settle it if the
//! estimate stayed where it is (intervals narrow as 1/√n). One seed decides
//! nothing that a second seed could reverse.

use std::fmt::Write as _;

use serde::{Deserialize, Serialize};

use crate::report::num;
use crate::stats::Estimate;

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
        match *self {
            Threshold::Above(t) | Threshold::Below(t) => (v - t).abs(),
            Threshold::Within(a, b) | Threshold::Outside(a, b) => (v - a).abs().min((v - b).abs()),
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
        }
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
        }
    }

    /// How many replicates would narrow the interval enough to decide, if the
    /// estimate stayed: n·(half-width / margin)², or None when no number
    /// would (the estimate sits on the threshold) or nothing is measured.
    pub fn replicates_to_settle(&self) -> Option<usize> {
        let (e, t) = (self.estimate?, self.threshold?);
        let margin = self.decisive.unwrap_or_else(|| t.margin(e.value));
        let h = e.half_width();
        if margin.is_nan() || margin <= 0.0 || !h.is_finite() || e.n == 0 {
            return None;
        }
        let n = (e.n as f64 * (h / margin).powi(2) * 1.1).ceil();
        (n.is_finite() && n < 1e12).then_some((n as usize).max(e.n + 1))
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

    /// The claim "this differs from `target`" (a bias): it holds when the
    /// interval excludes `target`, fails when the interval covers it and lies
    /// within `target ± tolerance` (no difference worth the name), and is
    /// unresolved otherwise.
    pub fn differs(self, target: f64, tolerance: f64) -> Test {
        let covers = self.lo <= target && target <= self.hi;
        let inside = target - tolerance <= self.lo && self.hi <= target + tolerance;
        let status = match (covers, inside) {
            (false, _) => Status::Holds,
            (true, true) => Status::Fails,
            (true, false) => Status::Unresolved,
        };
        Test {
            status,
            estimate: Some(self),
            threshold: Some(Threshold::Outside(target, target)),
            replicates: self.n,
            decisive: None,
        }
    }
}

/// A statement of the lecture, checked against measured numbers.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Claim {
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

    /// A claim that holds when every part does; its estimate is that of the
    /// part that decides it (the first failing one, else the least settled
    /// unresolved one, else the closest call).
    pub fn all(claim: impl Into<String>, tests: Vec<Test>, evidence: impl Into<String>) -> Claim {
        let status = Status::all(tests.iter().map(|t| t.status));
        let replicates = tests.iter().map(|t| t.replicates).min().unwrap_or(0);
        let key = match status {
            Status::Fails => tests.iter().find(|t| t.status == Status::Fails),
            Status::Unresolved => tests
                .iter()
                .filter(|t| t.status == Status::Unresolved)
                .max_by_key(|t| t.replicates_to_settle().unwrap_or(usize::MAX)),
            Status::Holds => tests
                .iter()
                .filter(|t| t.estimate.is_some())
                .min_by(|a, b| a.slack().total_cmp(&b.slack())),
        };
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
            match key.and_then(Test::replicates_to_settle) {
                Some(n) => format!(
                    "{parts}about {n} replicates (now {}) would settle it if the estimate stays",
                    key.map_or(0, |t| t.replicates)
                ),
                None => format!(
                    "{parts}no number of replicates settles it: the estimate sits on the threshold"
                ),
            }
        });
        let e = key.and_then(|t| t.estimate);
        Claim {
            claim: claim.into(),
            status,
            holds: status == Status::Holds,
            replicates,
            evidence: evidence.into(),
            estimate: e.map(|e| e.value),
            ci: e.map(|e| [e.lo, e.hi]),
            threshold: key.and_then(|t| t.threshold),
            settle,
            wall_clock: false,
        }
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
        Estimate {
            value,
            lo,
            hi,
            n: 10,
        }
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
        assert_eq!(e(0.1, 0.05, 0.15).differs(0.0, 0.05).status, Status::Holds);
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
        // Half-width 0.3 at n = 10, margin 0.1: about 10·9·1.1 ≈ 100.
        let t = e(0.1, -0.2, 0.4).above(0.0);
        assert_eq!(t.replicates_to_settle(), Some(100));
        let c = Claim::new("x > 0", t, "test");
        assert_eq!(c.status, Status::Unresolved);
        assert!(!c.holds);
        assert!(
            c.settle
                .as_deref()
                .unwrap()
                .contains("about 100 replicates")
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
}
