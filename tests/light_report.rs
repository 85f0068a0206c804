//! `metro run light-transport --quick` writes a complete report: three-state
//! verdicts for every claim of issue 15, the equal-time images at their
//! native size with error maps, error-against-time curves, the scale and
//! parameter sweeps; and a second run on the cache the first one filled
//! measures the very same bits.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("metro-test-light-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn run_quick(out: &Path, cache: &Path) {
    let status = Command::new(env!("CARGO_BIN_EXE_metro"))
        .env("METRO_CACHE_DIR", cache)
        .args(["run", "light-transport", "--quick", "--out"])
        .arg(out)
        .status()
        .expect("metro runs");
    assert!(status.success());
}

/// measurements.json of `dir` with every run time hidden.
fn without_clock(dir: &Path) -> String {
    let entry = metro_experiments::all()
        .into_iter()
        .find(|e| e.name == "light-transport")
        .expect("light-transport is registered");
    let text = std::fs::read_to_string(dir.join("measurements.json")).unwrap();
    (entry.without_clock)(&text, dir).unwrap()
}

/// Width of a PNG from its header.
fn png_width(path: &Path) -> u32 {
    let bytes = std::fs::read(path).unwrap();
    assert_eq!(&bytes[1..4], b"PNG", "{}", path.display());
    u32::from_be_bytes(bytes[16..20].try_into().unwrap())
}

#[test]
fn quick_run_writes_the_report_and_a_warm_cache_gives_the_same_measurements() {
    let (out, warm, cache) = (tmp("out"), tmp("warm"), tmp("cache"));
    run_quick(&out, &cache);
    let dir = out.join("light-transport");
    let (readme, results, shown) = common::read_report(&dir);
    assert_eq!(results["experiment"], "light-transport");
    assert_eq!(results["quick"], true);
    assert!(readme.contains("## `light-transport` — slides 46–61"));

    let claims = results["claims"].as_array().expect("claims");
    let find = |start: &str| {
        claims
            .iter()
            .find(|c| c["claim"].as_str().unwrap().starts_with(start))
            .unwrap_or_else(|| panic!("no claim starting {start:?}"))
    };
    for start in [
        "Slides 60–61: on `door` PSSMLT beats path tracing",
        "On `open` path tracing beats or matches PSSMLT",
        "Slide 57: without large steps",
        "Large steps reduce",
        "PSSMLT gains on path tracing as the film grows",
        "PSSMLT gains on path tracing as the door closes",
        "The s2 sweep has an optimum",
        "The p_large sweep has an optimum",
    ] {
        let c = find(start);
        // Every claim compares an interval with its threshold.
        assert!(c.get("ci").is_some(), "{c}");
    }
    // The equal-time verdicts rest on the clock; the sweeps' do not.
    assert_eq!(find("Slides 60–61")["wall_clock"], true);
    assert_eq!(find("The s2 sweep")["wall_clock"], false);

    // Images at native size beside their EXR, error maps, curves, sweeps.
    let width = results["params"]["width"].as_u64().unwrap() as u32;
    for scene in ["door", "open"] {
        for what in ["reference", "pt", "pssmlt"] {
            let png = dir.join(format!("{scene}_{what}.png"));
            assert_eq!(png_width(&png), width, "{}", png.display());
            assert!(dir.join(format!("{scene}_{what}.exr")).exists());
            assert!(readme.contains(&format!("src=\"{scene}_{what}.png\" width=\"{width}\"")));
        }
        for what in ["pt", "pssmlt"] {
            assert!(readme.contains(&format!("{scene}_{what}_error.png")));
        }
        for metric in ["pixel", "room", "whole"] {
            assert!(readme.contains(&format!("{scene}_{metric}_vs_time.png")));
            for method in ["pt", "pssmlt"] {
                let key = format!("relative_mse_vs_time:{scene}:{method}:{metric}");
                let curve = results["series"][&key].as_array().expect(&key);
                assert!(curve.len() >= 3, "{key}");
            }
        }
    }
    assert!(readme.contains("door_pssmlt_p0.png"));
    for f in [
        "efficiency_vs_width",
        "efficiency_vs_gap",
        "s2_sweep_error",
        "s2_sweep_efficiency",
        "s2_sweep_missed",
        "p_large_sweep_missed",
        "p_large_sweep_error",
        "p_large_sweep_efficiency",
    ] {
        assert!(readme.contains(&format!("{f}.png")), "{f} not shown");
        assert!(dir.join(format!("{f}.svg")).exists());
    }
    assert!(shown >= 20, "{shown} images shown");

    // The references were cached; a run that reads them measures the same.
    let cached = std::fs::read_dir(&cache)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| {
            e.file_name()
                .to_string_lossy()
                .starts_with("light-reference-")
        })
        .count();
    assert!(cached >= 3, "{cached} references cached");
    run_quick(&warm, &cache);
    assert_eq!(
        without_clock(&dir),
        without_clock(&warm.join("light-transport")),
        "a cache hit measured different bits"
    );
    for d in [out, warm, cache] {
        let _ = std::fs::remove_dir_all(d);
    }
}
