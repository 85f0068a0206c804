//! A run killed half way (SIGKILL, or Ctrl-C's SIGINT) leaves the previous
//! report byte for byte as it was, shows nothing half-written, and the next
//! run clears what the killed one left behind.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

fn metro() -> Command {
    Command::new(env!("CARGO_BIN_EXE_metro"))
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("metro-test-int-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Every file under `dir` (relative path → bytes).
fn snapshot(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    fn walk(root: &Path, dir: &Path, out: &mut BTreeMap<PathBuf, Vec<u8>>) {
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                walk(root, &p, out);
            } else {
                out.insert(
                    p.strip_prefix(root).unwrap().into(),
                    std::fs::read(&p).unwrap(),
                );
            }
        }
    }
    let mut out = BTreeMap::new();
    walk(dir, dir, &mut out);
    out
}

fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

fn quick_run(out: &Path) {
    let s = metro()
        .args(["run", "mutate-mix", "--quick", "--threads", "1", "--out"])
        .arg(out)
        .status()
        .unwrap();
    assert!(s.success());
}

/// Start a slow run (bigger than --quick) and wait until it is half way: its
/// temporary folder exists (the runner makes it before measuring, and fills
/// it only when the measurements are done), and it has measured a while.
fn start_slow_run(out: &Path) -> Child {
    let child = metro()
        .args([
            "run",
            "mutate-mix",
            "--quick",
            "--threads",
            "1",
            "--set",
            "mutations=20000000",
            "--set",
            "runs=8",
            "--out",
        ])
        .arg(out)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let tmp = out.join(format!(".mutate-mix.tmp-{}", child.id()));
    // A generous bound for a loaded machine: the folder comes at once.
    let deadline = Instant::now() + Duration::from_secs(120);
    while !tmp.exists() {
        assert!(Instant::now() < deadline, "the run never started measuring");
        std::thread::sleep(Duration::from_millis(20));
    }
    std::thread::sleep(Duration::from_millis(300));
    assert!(
        !tmp.join("measurements.json").exists(),
        "the slow run finished before it could be interrupted"
    );
    child
}

fn interrupted_run_keeps_report(signal: &str) {
    let out = tmp(signal);
    quick_run(&out);
    let before = snapshot(&out);
    assert!(before.contains_key(Path::new("mutate-mix/results.json")));

    let mut child = start_slow_run(&out);
    let pid = child.id();
    if signal == "KILL" {
        child.kill().unwrap();
    } else {
        let s = Command::new("kill")
            .args([format!("-{signal}"), pid.to_string()])
            .status()
            .unwrap();
        assert!(s.success());
    }
    let status = child.wait().unwrap();
    assert!(!status.success(), "the run finished before it was killed");

    // The previous report, byte for byte; the only other entries are hidden.
    let visible: Vec<String> = names(&out)
        .into_iter()
        .filter(|n| !n.starts_with('.'))
        .collect();
    assert_eq!(visible, vec!["README.md", "mutate-mix"]);
    let after: BTreeMap<PathBuf, Vec<u8>> = snapshot(&out)
        .into_iter()
        .filter(|(p, _)| !p.to_string_lossy().starts_with('.'))
        .collect();
    assert_eq!(
        after.keys().collect::<Vec<_>>(),
        before.keys().collect::<Vec<_>>()
    );
    assert!(after == before, "the previous report changed");
    assert!(
        out.join(format!(".mutate-mix.tmp-{pid}")).exists(),
        "expected the killed run's temporary folder (the test would prove nothing)"
    );

    // The next run replaces the report and removes the leftovers.
    quick_run(&out);
    assert_nothing_hidden(&out);
}

#[test]
fn sigkill_half_way_leaves_the_previous_report() {
    interrupted_run_keeps_report("KILL");
}

#[test]
fn sigint_half_way_leaves_the_previous_report() {
    interrupted_run_keeps_report("INT");
}

/// Killed between moving the old report aside and moving the new one in:
/// the next run puts the old report back before anything else.
#[test]
fn a_report_moved_aside_by_a_killed_run_is_restored() {
    let out = tmp("aside");
    quick_run(&out);
    let before = snapshot(&out.join("mutate-mix"));
    // A pid that is not running: beyond the kernel's default pid_max.
    let dead = 4_194_999u32;
    std::fs::rename(
        out.join("mutate-mix"),
        out.join(format!(".mutate-mix.old-{dead}")),
    )
    .unwrap();
    std::fs::create_dir(out.join(format!(".mutate-mix.tmp-{dead}"))).unwrap();
    std::fs::write(out.join(format!(".README.md.tmp-{dead}")), "half").unwrap();
    // A failing run (bad input) must not touch anything...
    let s = metro()
        .args(["run", "mutate-mix", "--quick", "--set", "runs=0", "--out"])
        .arg(&out)
        .status()
        .unwrap();
    assert_eq!(s.code(), Some(2));
    assert!(!out.join("mutate-mix").exists());
    // ...a real one restores, then replaces.
    let runner_restores = {
        metro::runner::clean_stale(&out, "mutate-mix").unwrap();
        snapshot(&out.join("mutate-mix"))
    };
    assert!(
        runner_restores == before,
        "the old report was not put back as it was"
    );
    quick_run(&out);
    assert_nothing_hidden(&out);
}

/// Folders of a run that is still going are not touched.
#[test]
fn a_live_runs_folder_is_left_alone() {
    let out = tmp("live");
    let mut sleeper = Command::new("sleep").arg("30").spawn().unwrap();
    let live = out.join(format!(".mutate-mix.tmp-{}", sleeper.id()));
    std::fs::create_dir(&live).unwrap();
    metro::runner::clean_stale(&out, "mutate-mix").unwrap();
    let kept = live.exists();
    sleeper.kill().unwrap();
    sleeper.wait().unwrap();
    assert!(kept, "a live run's folder was removed");
    metro::runner::clean_stale(&out, "mutate-mix").unwrap();
    assert!(!live.exists(), "a dead run's folder was kept");
}

/// No hidden (temporary or moved-aside) entries are left in `out`.
fn assert_nothing_hidden(out: &Path) {
    let hidden: Vec<String> = names(out)
        .into_iter()
        .filter(|n| n.starts_with('.'))
        .collect();
    assert!(hidden.is_empty(), "left behind: {hidden:?}");
}
