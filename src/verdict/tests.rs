//! The verdict rules on hand-made intervals: three states, combined parts,
//! claim ids, and the replicates that would settle a claim.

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
