//! The coursework grader: the reference solutions pass every check, the
//! common wrong answers of each assignment are rejected with the right
//! diagnosis, and an untouched skeleton is "not implemented yet", never a
//! panic trace. CI never needs a student's code.

use std::path::PathBuf;

use metro::error::Result;
use metro::experiment::DEFAULT_SEED;
use metro::grade::{Check, Grading, Outcome, Solution, grade};
use metro_coursework::checks;
use metro_coursework::wrong;

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("metro-test-grade-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn every_reference_solution_passes() {
    let out = tmp("reference");
    for a in metro_coursework::all() {
        let (o, dir) = grade(&a, Solution::Reference, &out, DEFAULT_SEED).unwrap();
        assert!(o.passed(), "{}: {o:?}", a.id);
        assert!(dir.join("README.md").exists());
    }
    let _ = std::fs::remove_dir_all(&out);
}

/// Grade a wrong answer and return the checks that failed.
fn failed(name: &str, run: impl Fn(&Grading) -> Result<(Vec<Check>, Vec<String>)>) -> Vec<Check> {
    let dir = tmp(name);
    let g = Grading {
        solution: Solution::Student,
        dir: &dir,
        seed: DEFAULT_SEED,
    };
    let (checks, _) = run(&g).unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    checks.into_iter().filter(|c| !c.passed).collect()
}

/// The wrong answer fails, and some failing check's diagnosis says `says`.
fn rejected_with(name: &str, says: &str, fails: &[Check]) {
    assert!(!fails.is_empty(), "{name} passed every check");
    assert!(
        fails
            .iter()
            .any(|c| c.diagnosis.as_deref().is_some_and(|d| d.contains(says))),
        "{name}: no diagnosis says {says:?}: {fails:#?}"
    );
}

#[test]
fn wrong_metropolis_steps_are_caught() {
    use wrong::step::*;
    rejected_with(
        "forgot 1 − a",
        "records only x′",
        &failed("01a", |g| checks::step::grade(forgot_one_minus_a, g)),
    );
    rejected_with(
        "accepts when ξ > a",
        "accept exactly when ξ < a",
        &failed("01b", |g| checks::step::grade(accepts_above, g)),
    );
    rejected_with(
        "uncapped acceptance",
        "capped",
        &failed("01c", |g| checks::step::grade(uncapped, g)),
    );
}

#[test]
fn wrong_asymmetric_mutations_are_caught() {
    use wrong::ramp::*;
    rejected_with(
        "ramp without T",
        "leans toward where proposals come from: is T(x′→x) missing",
        &failed("02a", |g| checks::ramp::grade(WithoutT, g)),
    );
    rejected_with(
        "density of x",
        "does not depend on x",
        &failed("02b", |g| checks::ramp::grade(DensityOfX, g)),
    );
    rejected_with(
        "uniform proposals",
        "inverse CDF",
        &failed("02c", |g| checks::ramp::grade(UniformProposals, g)),
    );
}

#[test]
fn wrong_resampled_starts_are_caught() {
    use wrong::start::*;
    rejected_with(
        "weight of the chosen candidate",
        "chosen candidate's w_J",
        &failed("03a", |g| checks::start::grade(chosen_weight, g)),
    );
    rejected_with(
        "uniform pick",
        "in proportion to w_i",
        &failed("03b", |g| checks::start::grade(uniform_pick, g)),
    );
    rejected_with(
        "unweighted start",
        "a weight of 1",
        &failed("03c", |g| checks::start::grade(unweighted, g)),
    );
}

#[test]
fn wrong_exponential_mutations_are_caught() {
    use wrong::exponential::*;
    rejected_with(
        "uniform r instead of 1/r",
        "uniform on [rmin, rmax], so nearly every step is big",
        &failed("04a", |g| checks::exponential::grade(UniformSize::new, g)),
    );
    rejected_with(
        "one-way steps",
        "choose the sign",
        &failed("04b", |g| checks::exponential::grade(OneWay::new, g)),
    );
}

#[test]
fn wrong_estimators_are_caught() {
    use wrong::integration::*;
    let right_mc = metro_coursework::answers::standard_mc;
    let right_met = metro_coursework::answers::metropolis;
    rejected_with(
        "standard MC without 1/p",
        "divide each f(x_i)·g(x_i) by p(x_i)",
        &failed("05a", |g| {
            checks::integration::grade(without_p, right_met, g)
        }),
    );
    rejected_with(
        "Metropolis without I(f)",
        "multiply it by I(f)",
        &failed("05b", |g| {
            checks::integration::grade(right_mc, without_i_f, g)
        }),
    );
    rejected_with(
        "Metropolis per record",
        "sum of the weights",
        &failed("05c", |g| {
            checks::integration::grade(right_mc, per_record, g)
        }),
    );
}

#[test]
fn wrong_adaptations_are_caught() {
    use wrong::adaptive::*;
    rejected_with(
        "θ adapted the wrong way",
        "moves the wrong way",
        &failed("06a", |g| checks::adaptive::grade(wrong_sign, g)),
    );
    rejected_with(
        "no 1/i",
        "divide the correction by i",
        &failed("06b", |g| checks::adaptive::grade(no_decay, g)),
    );
}

#[test]
fn an_untouched_skeleton_is_not_implemented_not_a_panic() {
    let out = tmp("skeleton");
    for a in metro_coursework::all() {
        let (o, _) = grade(&a, Solution::Student, &out, DEFAULT_SEED).unwrap();
        assert!(matches!(o, Outcome::NotImplemented(_)), "{}: {o:?}", a.id);
    }
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_metro"))
        .args(["grade", "01", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    let (stdout, stderr) = (
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr),
    );
    assert!(
        stdout.contains(
            "not implemented yet: fill in `step` in coursework/01-metropolis-step/solution.rs"
        ),
        "{stdout}"
    );
    assert!(
        !stderr.contains("panicked") && !stdout.contains("panicked"),
        "{stderr}"
    );
    let list = std::process::Command::new(env!("CARGO_BIN_EXE_metro"))
        .args(["grade", "--list"])
        .output()
        .unwrap();
    assert!(list.status.success());
    assert_eq!(String::from_utf8_lossy(&list.stdout).lines().count(), 6);
    let _ = std::fs::remove_dir_all(&out);
}
