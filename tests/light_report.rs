//! `metro run light-transport --quick` writes a complete report: three-state
//! verdicts for every claim of issue 21, the slide pair's images at their
//! native size with error maps, error-against-time curves, the regime maps,
//! the counterexample's and the ergodicity study's images; and a second run
//! measures the very same bits (nothing is cached: no reference is rendered).

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("metro-test-light-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn run_quick(out: &Path, cache: &Path, threads: &str) {
    let status = Command::new(env!("CARGO_BIN_EXE_metro"))
        .env("METRO_CACHE_DIR", cache)
        .args([
            "run",
            "light-transport",
            "--quick",
            "--threads",
            threads,
            "--out",
        ])
        .arg(out)
        .status()
        .expect("metro runs");
    assert!(status.success());
}

/// What must agree between two runs of one seed: the measurements with
/// every run time and the thread count hidden, and the claims that do not
/// rest on the clock.
fn reproducible(dir: &Path) -> serde_json::Value {
    let entry = metro_experiments::all()
        .into_iter()
        .find(|e| e.name == "light-transport")
        .expect("light-transport is registered");
    metro::runner::reproducible(&entry, dir).unwrap()
}

/// Width and height of a PNG from its header.
fn png_size(path: &Path) -> (u32, u32) {
    let bytes = std::fs::read(path).unwrap();
    assert_eq!(&bytes[1..4], b"PNG", "{}", path.display());
    (
        u32::from_be_bytes(bytes[16..20].try_into().unwrap()),
        u32::from_be_bytes(bytes[20..24].try_into().unwrap()),
    )
}

#[test]
fn quick_run_writes_the_report_and_a_second_run_gives_the_same_measurements() {
    let (out, again, cache) = (tmp("out"), tmp("again"), tmp("cache"));
    run_quick(&out, &cache, "1");
    let dir = out.join("light-transport");
    let (readme, results, shown) = common::read_report(&dir);
    assert_eq!(results["experiment"], "light-transport");
    assert_eq!(results["quick"], true);
    assert!(readme.contains("## `light-transport` — slides 46–61"));
    // The report says what this is and what it is not.
    assert!(readme.contains("unidirectional path tracing"));
    assert!(readme.contains("bidirectional"));

    let claims = results["claims"].as_array().expect("claims");
    let find = |start: &str| {
        claims
            .iter()
            .find(|c| c["claim"].as_str().unwrap().starts_with(start))
            .unwrap_or_else(|| panic!("no claim starting {start:?}"))
    };
    for start in [
        "Slides 60–61: on `door` (the gap hidden) PSSMLT beats path tracing",
        "…and per pixel",
        "Regime map, the slide's cell",
        "Regime map: PSSMLT loses at a few mutations per pixel",
        "Regime map, the counterexample",
        "Regime map: PSSMLT gains on path tracing as the door closes",
        "Regime map: PSSMLT gains on path tracing as the budget grows",
        "PSSMLT gains on path tracing as the film grows",
        "On `open`",
        "Slide 57: without large steps",
        "Large steps reduce",
    ] {
        let c = find(start);
        // Every claim compares an interval with its threshold.
        assert!(c.get("ci").is_some(), "{c}");
    }
    assert_eq!(find("Slides 60–61")["wall_clock"], true);
    assert_eq!(find("Large steps reduce")["wall_clock"], false);

    // Images at native size beside their EXR; error maps as wide as the
    // film, with the colour bar under it.
    let width = results["params"]["width"].as_u64().unwrap() as u32;
    let map_width = results["params"]["map_width"].as_u64().unwrap() as u32;
    for (prefix, w, methods) in [
        ("door", width, &["pt", "pssmlt"][..]),
        ("door_seen", map_width, &["pt", "pssmlt"][..]),
        ("ergodicity", map_width, &["pt", "pssmlt", "pssmlt_p0"][..]),
    ] {
        for what in std::iter::once("reference").chain(methods.iter().copied()) {
            let png = dir.join(format!("{prefix}_{what}.png"));
            assert_eq!(png_size(&png), (w, w * 3 / 4), "{}", png.display());
            assert!(dir.join(format!("{prefix}_{what}.exr")).exists());
            assert!(readme.contains(&format!("({prefix}_{what}.png)")));
        }
        // The row as one labelled figure, at native size: the panels, their
        // gaps and the colour key.
        let n = methods.len() as u32 + 1;
        // Small films are enlarged until their labels fit over them.
        let w = w * metro::plot::MIN_PANEL.div_ceil(w).max(1);
        let strip = dir.join(format!("{prefix}_images.png"));
        let (sw, sh) = png_size(&strip);
        assert!(
            sw == n * w + (n - 1) * 10 + metro::plot::ERROR_MAP_BAR && sh > w * 3 / 4,
            "{}: {sw}×{sh}",
            strip.display()
        );
        assert!(readme.contains(&format!("]({prefix}_images.png)")));
    }
    for prefix in ["door", "door_seen"] {
        for what in ["pt", "pssmlt"] {
            let png = dir.join(format!("{prefix}_{what}_error.png"));
            let (w, h) = png_size(&png);
            let film = if prefix == "door" { width } else { map_width };
            let bar = metro::plot::ERROR_MAP_BAR;
            assert!(
                w == film + bar && h > film * 3 / 4,
                "{}: {w}×{h}",
                png.display()
            );
            assert!(readme.contains(&format!("{prefix}_{what}_error.png")));
        }
        assert!(readme.contains(&format!("]({prefix}_errors.png)")));
    }
    for metric in ["room", "pixel"] {
        assert!(readme.contains(&format!("door_{metric}_vs_time.png")));
        for method in ["pt", "pssmlt"] {
            let key = format!("relative_mse_vs_time:door:{method}:{metric}");
            let curve = results["series"][&key].as_array().expect(&key);
            assert!(curve.len() >= 3, "{key}");
        }
    }
    for f in ["regime_map_door", "regime_map_door_seen"] {
        assert!(readme.contains(&format!("{f}.png")), "{f} not shown");
        assert!(dir.join(format!("{f}.svg")).exists());
    }
    assert!(shown >= 14, "{shown} images shown");

    // No reference is rendered, so nothing is cached; another thread count
    // measures the same bits.
    let cached = std::fs::read_dir(&cache).map_or(0, |d| d.count());
    assert_eq!(cached, 0, "light-transport cached something");
    run_quick(&again, &cache, "2");
    assert!(
        reproducible(&dir) == reproducible(&again.join("light-transport")),
        "a second run measured different bits"
    );
    for d in [out, again, cache] {
        let _ = std::fs::remove_dir_all(d);
    }
}
