//! The 1D experiments of slides 28–37: their quick reports, and the
//! statistical claims of the start-up bias strategies, with fixed seeds.

use metro::engine::Chain;
use metro::estimators::{BiasMse, MeanOf, resampled_start, uniform_draw};
use metro::params::ParamSet;
use metro::rng::{Generator, stream, uniform};
use metro::stats::interval::z_quantile;
use metro_experiments::startup_bias::{Params, Setup, Strategy, estimates, g};

const RUNS: usize = 20_000;

fn setup() -> Setup {
    Setup::new(&Params::defaults(true))
}

#[test]
fn quick_runs_write_their_reports() {
    let out = std::env::temp_dir().join(format!("metro-exp1d-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let status = std::process::Command::new(env!("CARGO_BIN_EXE_metro"))
        .args([
            "run",
            "ergodicity",
            "startup-bias",
            "integration",
            "--quick",
        ])
        .arg("--out")
        .arg(&out)
        .status()
        .expect("metro runs");
    assert!(status.success());
    for (name, figures) in [
        (
            "ergodicity",
            &[
                "histograms",
                "start_side_mass",
                "crossings",
                "gap_l1_vs_time",
            ][..],
        ),
        (
            "startup-bias",
            &[
                "bias_vs_length",
                "bias_weighted_starts",
                "mse_vs_time",
                "variance_vs_candidates",
            ][..],
        ),
        (
            "integration",
            &[
                "rmse_vs_time_0",
                "rmse_vs_samples_0",
                "rmse_vs_time_1",
                "rmse_vs_samples_1",
            ][..],
        ),
    ] {
        let dir = out.join(name);
        let readme = std::fs::read_to_string(dir.join("README.md")).expect("README.md");
        assert!(readme.contains(&format!("## `{name}`")), "{name}: title");
        let results: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join("results.json")).unwrap())
                .unwrap();
        assert_eq!(results["experiment"], name);
        assert_eq!(results["quick"], true);
        let claims = results["claims"].as_array().expect("claims");
        assert!(claims.len() >= 4, "{name}: {} claims", claims.len());
        assert!(!results["series"].as_object().unwrap().is_empty());
        for f in figures {
            assert!(
                readme.contains(&format!("{f}.png")),
                "{name}: {f} not shown"
            );
            for ext in ["png", "svg"] {
                let meta = std::fs::metadata(dir.join(format!("{f}.{ext}"))).expect(f);
                assert!(meta.len() > 1000, "{name}: {f}.{ext} is empty");
            }
        }
    }
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn bad_parameter_is_a_one_line_error() {
    let out = std::env::temp_dir().join(format!("metro-exp1d-bad-{}", std::process::id()));
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_metro"))
        .args(["run", "startup-bias", "--quick", "--set", "x0=0.5", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("x0") && !err.contains("panicked"), "{err}");
    let _ = std::fs::remove_dir_all(&out);
}

/// The experiment's bias statistics of `RUNS` runs of a strategy.
fn stats_of(s: &Setup, st: Strategy, n: u64, seed: u64) -> BiasMse {
    let (est, _) = estimates(s, st, n, RUNS, 50, seed).unwrap();
    BiasMse::new(&est, s.truth)
}

#[test]
fn weighted_starts_are_unbiased_and_a_fixed_start_is_not() {
    let s = setup();
    let z_family = z_quantile(1.0 - 0.05 / 12.0);
    for (k, n) in [1u64, 10, 100].into_iter().enumerate() {
        for st in [Strategy::Weighted, Strategy::Resampled(8)] {
            let b = stats_of(&s, st, n, 11 + k as u64);
            println!("{st:?} N = {n}: bias/se = {:.2}", b.z());
            // |z| ~ N(0, 1): 4 is far out for a correct estimator.
            assert!(b.z().abs() < 4.0, "{st:?} at N = {n}: z = {}", b.z());
            assert!(b.covers(z_family));
        }
    }
    for n in [1u64, 10, 100] {
        let b = stats_of(&s, Strategy::Fixed, n, 5);
        println!(
            "Fixed N = {n}: bias/truth = {:.3}, z = {:.1}",
            b.bias / s.truth,
            b.z()
        );
        assert!(b.z() < -20.0, "fixed start at N = {n}: z = {}", b.z());
        assert!(!b.covers(z_family));
    }
}

#[test]
fn strategy_3_is_strategy_4_with_one_candidate() {
    let s = setup();
    let (a, _) = estimates(&s, Strategy::Weighted, 20, 500, 50, 9).unwrap();
    let (b, _) = estimates(&s, Strategy::Resampled(1), 20, 500, 50, 9).unwrap();
    assert_eq!(a, b);
}

/// Deliberately wrong weighted starts, which the same check must reject.
#[derive(Clone, Copy, Debug)]
enum Broken {
    /// Strategy 3 without its weight: x0 ~ p, contributions × I(f).
    Unweighted,
    /// Strategy 4 weighted by the largest w_i instead of their mean.
    MaxWeight(usize),
}

fn broken_estimate(s: &Setup, v: Broken, n: u64, rng: &mut Generator) -> f64 {
    let p = uniform_draw(0.0, 1.0);
    let (x0, weight) = match v {
        Broken::Unweighted => {
            let st = resampled_start(&s.target, 1, rng, p).unwrap();
            (st.x0, s.i_f)
        }
        Broken::MaxWeight(k) => {
            let (mut chosen, mut total, mut max) = (0.0, 0.0, 0.0f64);
            for j in 0..k {
                let (y, py) = p(rng);
                let w = s.target.f(&y) / py;
                total += w;
                max = max.max(w);
                if j == 0 || (w > 0.0 && uniform(rng) * total < w) {
                    chosen = y;
                }
            }
            (chosen, max)
        }
    };
    if weight == 0.0 {
        return 0.0;
    }
    let mut chain = Chain::new(&s.target, s.mutation.clone(), x0, rng.clone()).unwrap();
    let mut mean = MeanOf::new(|x: &f64| g(*x));
    chain.run(n, &mut mean).unwrap();
    *rng = chain.rng;
    weight * mean.mean()
}

use metro::engine::Target as _;

#[test]
fn the_unbiasedness_check_rejects_broken_weights() {
    let s = setup();
    let z_family = z_quantile(1.0 - 0.05 / 12.0);
    for v in [Broken::Unweighted, Broken::MaxWeight(8)] {
        for n in [1u64, 10] {
            let mut rng = stream(21, 0);
            let est: Vec<f64> = (0..RUNS)
                .map(|_| broken_estimate(&s, v, n, &mut rng))
                .collect();
            let b = BiasMse::new(&est, s.truth);
            println!(
                "{v:?} N = {n}: bias/truth = {:.3}, z = {:.1}",
                b.bias / s.truth,
                b.z()
            );
            assert!(b.z().abs() > 8.0, "{v:?} at N = {n} passed: z = {}", b.z());
            assert!(!b.covers(z_family));
        }
    }
}
