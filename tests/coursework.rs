//! The coursework grader: the reference solutions pass every check at any
//! seed, every mistake class a check lists is rejected by a wrong answer
//! with the diagnosis that names it, correct answers written differently
//! pass, and an untouched skeleton is "not implemented yet", never a panic
//! trace. CI never needs a student's code.

use std::path::PathBuf;
use std::time::Duration;

use metro::error::Result;
use metro::experiment::DEFAULT_SEED;
use metro::grade::{Check, Grading, Outcome, Solution, grade};
use metro_assignments::all;
use metro_coursework::checks;
use metro_coursework::wrong;

const TIMEOUT: Duration = Duration::from_secs(600);

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("metro-test-grade-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn every_reference_solution_passes() {
    let out = tmp("reference");
    for a in all() {
        let (o, dir) = grade(&a, Solution::Reference, &out, DEFAULT_SEED, TIMEOUT).unwrap();
        assert!(o.passed(), "{}: {o:?}", a.id);
        assert!(dir.join("README.md").exists());
    }
    let _ = std::fs::remove_dir_all(&out);
}

/// The thresholds come from each statistic's sampling distribution, not from
/// one seed: a sample of the seeds 1…50 (all 50 are swept by hand, see
/// coursework/README.md).
#[test]
fn every_reference_solution_passes_at_other_seeds() {
    let out = tmp("seeds");
    for seed in [3, 17, 31, 45] {
        for a in all() {
            let (o, _) = grade(&a, Solution::Reference, &out, seed, TIMEOUT).unwrap();
            assert!(o.passed(), "{} at seed {seed}: {o:?}", a.id);
        }
    }
    let _ = std::fs::remove_dir_all(&out);
}

/// Grade an answer and return its checks.
fn graded(name: &str, run: impl Fn(&Grading) -> Result<(Vec<Check>, Vec<String>)>) -> Vec<Check> {
    let dir = tmp(name);
    let g = Grading {
        solution: Solution::Student,
        dir: &dir,
        seed: DEFAULT_SEED,
    };
    let (checks, _) = run(&g).unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    checks
}

/// The wrong answer fails, and some failing check's diagnosis says `says`.
fn rejected_with(name: &str, says: &str, checks: &[Check]) {
    let fails: Vec<&Check> = checks.iter().filter(|c| !c.passed).collect();
    assert!(!fails.is_empty(), "{name} passed every check: {checks:#?}");
    // Shown with --nocapture: what a student who made this mistake reads.
    for c in &fails {
        println!(
            "{name}: ❌ {}: {} → {}",
            c.name,
            c.measured,
            c.diagnosis.as_deref().unwrap_or("")
        );
    }
    assert!(
        fails
            .iter()
            .any(|c| c.diagnosis.as_deref().is_some_and(|d| d.contains(says))),
        "{name}: no diagnosis says {says:?}: {fails:#?}"
    );
}

/// A correct answer written differently passes every check.
fn accepted(name: &str, checks: &[Check]) {
    let fails: Vec<&Check> = checks.iter().filter(|c| !c.passed).collect();
    assert!(fails.is_empty(), "{name} is correct but failed: {fails:#?}");
}

#[test]
fn metropolis_steps() {
    use wrong::step::*;
    let g = |name: &str, s: checks::step::StepFn| graded(name, |g| checks::step::grade(s, g));
    rejected_with(
        "forgot 1 − a",
        "records only x′",
        &g("01a", forgot_one_minus_a),
    );
    rejected_with(
        "accepts when ξ > a",
        "accepts when ξ > a",
        &g("01b", accepts_above),
    );
    rejected_with("always moves", "always moves", &g("01c", always_moves));
    rejected_with("uncapped acceptance", "capped", &g("01d", uncapped));
    rejected_with("0/0 where f(x) = f(x′) = 0", "0/0", &g("01e", clamp_nan));
    rejected_with(
        "plain recording",
        "slide 13's plain recording",
        &g("01f", plain_recording),
    );
    rejected_with("swapped weights", "swapped", &g("01g", swapped));
    rejected_with("f(x)/f(x′)", "upside down", &g("01h", inverted_ratio));
    rejected_with(
        "records after deciding",
        "after the accept decision",
        &g("01i", records_after),
    );
    rejected_with(
        "Barker's acceptance",
        "cannot tell which",
        &g("01j", barker),
    );
    accepted("omits zero-weight records", &g("01k", skips_zero_weights));
    accepted("x′ first, a by a branch", &g("01l", branch_first));
}

#[test]
fn asymmetric_mutations() {
    use wrong::ramp::*;
    rejected_with(
        "ramp without T",
        "leans toward where proposals come from: is T(x′→x) missing",
        &graded("02a", |g| checks::ramp::grade(WithoutT, g)),
    );
    rejected_with(
        "density of x",
        "does not depend on x",
        &graded("02b", |g| checks::ramp::grade(DensityOfX, g)),
    );
    rejected_with(
        "uniform proposals",
        "proposals are uniform",
        &graded("02c", |g| checks::ramp::grade(UniformProposals, g)),
    );
    rejected_with(
        "x′ = ξ²",
        "lean toward 0",
        &graded("02d", |g| checks::ramp::grade(SquaredProposals, g)),
    );
    rejected_with(
        "ln(2y) everywhere",
        "returned NaN at x = 0.2, y = -0.5",
        &graded("02e", |g| checks::ramp::grade(LnEverywhere, g)),
    );
    rejected_with(
        "ln y",
        "missing the 2",
        &graded("02f", |g| checks::ramp::grade(MissingTwo, g)),
    );
    rejected_with(
        "2y, not ln",
        "returns T, not ln T",
        &graded("02g", |g| checks::ramp::grade(NoLog, g)),
    );
    rejected_with(
        "kind 1 of one",
        "Proposal.kind is the index",
        &graded("02h", |g| checks::ramp::grade(KindOutOfRange, g)),
    );
    accepted(
        "max of two uniforms",
        &graded("02i", |g| checks::ramp::grade(MaxOfTwo, g)),
    );
}

#[test]
fn resampled_starts() {
    use wrong::start::*;
    let g = |name: &str, s: checks::start::StartFn| graded(name, |g| checks::start::grade(s, g));
    rejected_with(
        "weight of the chosen candidate",
        "chosen candidate's w_J",
        &g("03a", chosen_weight),
    );
    rejected_with("unweighted start", "a weight of 1", &g("03b", unweighted));
    rejected_with("Σ w_i", "w̄ is Σ w_i", &g("03c", sum_of_weights));
    rejected_with("÷ (n − 1)", "divides by n − 1", &g("03d", n_minus_one));
    rejected_with("uniform pick", "x0 looks uniform", &g("03e", uniform_pick));
    rejected_with("the largest w_i", "largest w_i", &g("03f", largest_weight));
    rejected_with("one off", "one off", &g("03g", off_by_one));
    rejected_with(
        "0/0 in a black run",
        "returned NaN where every w_i = 0",
        &g("03h", black_nan),
    );
    accepted("weighted reservoir", &g("03i", reservoir));
}

#[test]
fn exponential_mutations() {
    use wrong::exponential::*;
    fn g<M: metro::engine::Mutation<f64> + Send + Sync + 'static>(
        name: &str,
        new: fn(f64, f64) -> M,
    ) -> Vec<Check> {
        graded(name, |g| checks::exponential::grade(new, g))
    }
    rejected_with(
        "uniform r instead of 1/r",
        "uniform on [rmin, rmax], so nearly every step is big",
        &g("04a", UniformSize::new),
    );
    rejected_with(
        "one-way steps",
        "every step goes the same way",
        &g("04b", OneWay::new),
    );
    rejected_with(
        "one way: T asymmetric",
        "T(x → y) ≠ T(y → x)",
        &g("04b2", OneWay::new),
    );
    rejected_with(
        "rmin and rmax swapped",
        "are rmin and rmax swapped",
        &g("04c", SwappedBounds::new),
    );
    rejected_with(
        "lopsided coin",
        "not equally likely",
        &g("04d", Lopsided::new),
    );
    rejected_with(
        "one uniform for size and sign",
        "Does one uniform number decide both",
        &g("04e", SharedUniform::new),
    );
    rejected_with("clamped to [0, 1]", "clamped", &g("04f", Clamped::new));
    rejected_with(
        "density without the ½",
        "∫ T dy = 2",
        &g("04g", MissingHalf::new),
    );
    rejected_with(
        "no cutoff at rmin",
        "your ln_density returned inf at x = 0.3, y = 0.3000",
        &g("04k", NoLowerCutoff::new),
    );
    accepted("wrap-around", &g("04h", WrapAround::new));
    accepted("r drawn from rmin up", &g("04i", FromRmin::new));
    accepted("ξ and sign from one draw", &g("04j", OneDraw::new));
}

#[test]
fn estimators() {
    use wrong::integration::*;
    let right_mc = metro_coursework::answers::standard_mc;
    let right_met = metro_coursework::answers::metropolis;
    let mc = |name: &str, s: checks::integration::StandardFn| {
        graded(name, |g| checks::integration::grade(s, right_met, g))
    };
    let met = |name: &str, m: checks::integration::MetropolisFn| {
        graded(name, |g| checks::integration::grade(right_mc, m, g))
    };
    rejected_with(
        "standard MC without 1/p",
        "divide each f(x_i)·g(x_i) by p(x_i)",
        &mc("05a", without_p),
    );
    rejected_with("× p", "multiplies by p(x_i)", &mc("05b", times_p));
    rejected_with("Σ", "a sum, not a mean", &mc("05c", sum_not_mean));
    rejected_with("g/p", "f is missing", &mc("05d", without_f));
    rejected_with(
        "Metropolis without I(f)",
        "multiply it by I(f)",
        &met("05e", without_i_f),
    );
    rejected_with(
        "Metropolis ÷ I(f)",
        "divides by I(f)",
        &met("05f", divided_by_i_f),
    );
    rejected_with(
        "Metropolis per record",
        "sum of the weights",
        &met("05g", per_record),
    );
    rejected_with(
        "weights ignored",
        "the weights are ignored",
        &met("05h", ignores_weights),
    );
    rejected_with(
        "proposals only",
        "only the proposals' records",
        &met("05i", proposals_only),
    );
    rejected_with("1.5·I(f)", "not a constant", &met("05j", fixed_multiple));
    accepted("Σ w as the number of steps", &met("05k", per_step));
}

#[test]
fn adaptations() {
    use wrong::adaptive::*;
    let g =
        |name: &str, a: checks::adaptive::AdaptFn| graded(name, |g| checks::adaptive::grade(a, g));
    rejected_with(
        "θ adapted the wrong way",
        "moves the wrong way",
        &g("06a", wrong_sign),
    );
    rejected_with("no 1/i", "divide it by i", &g("06b", no_decay));
    rejected_with(
        "integer division",
        "integer division",
        &g("06c", integer_division),
    );
    rejected_with(
        "rejection rate",
        "rejection rate",
        &g("06d", rejection_rate),
    );
    rejected_with(
        "floor before the correction",
        "the max last",
        &g("06e", floor_first),
    );
    rejected_with("no floor", "not kept at least", &g("06f", no_floor));
    rejected_with(
        "÷ the rejections",
        "your adapt returned inf at θ = 0.3, accepted = 7, i = 7",
        &g("06h", per_rejection),
    );
    rejected_with(
        "a multiplicative rule",
        "cannot tell which",
        &g("06g", multiplicative),
    );
}

#[test]
fn an_untouched_skeleton_is_not_implemented_not_a_panic() {
    let out = tmp("skeleton");
    for a in all() {
        let (o, _) = grade(&a, Solution::Student, &out, DEFAULT_SEED, TIMEOUT).unwrap();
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

#[test]
fn a_bad_timeout_is_one_line_and_exit_2() {
    for bad in ["0", "-1", "abc", "inf"] {
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_metro"))
            .args(["grade", "01", "--reference", "--timeout", bad])
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "--timeout {bad}: {stderr}");
        assert_eq!(
            stderr.trim().lines().count(),
            1,
            "--timeout {bad}: {stderr}"
        );
        assert!(!stderr.contains("panicked"), "{stderr}");
    }
}

/// A grading that outlives its deadline is reported as such, through the
/// same path as `metro grade`, while its thread is left running.
#[test]
fn a_solution_that_never_finishes_times_out() {
    fn endless(_: &Grading) -> Result<(Vec<Check>, Vec<String>)> {
        loop {
            std::thread::sleep(Duration::from_secs(1));
        }
    }
    let out = tmp("timeout");
    let a = metro::grade::Assignment {
        id: "01",
        folder: "01-metropolis-step",
        title: "endless",
        slides: "13",
        grade: endless,
    };
    let t = Duration::from_millis(500);
    let (o, dir) = grade(&a, Solution::Student, &out, DEFAULT_SEED, t).unwrap();
    assert_eq!(o, Outcome::TimedOut(t));
    let s = metro::grade::summary(&a, Solution::Student, &o);
    assert!(s.contains("your solution did not finish in 0.5 s"), "{s}");
    assert!(
        std::fs::read_to_string(dir.join("README.md"))
            .unwrap()
            .contains("did not finish")
    );
    let _ = std::fs::remove_dir_all(&out);
}
