//! `metro grade`: the machinery behind graded coursework.
//!
//! An [`Assignment`] is a function that runs fixed-seed checks on one
//! solution — the student's, or the built-in reference — and returns them,
//! each with what it measured and, when it fails, a diagnosis of the mistake
//! it sees. This module runs it, turns a skeleton's `todo!()` into "not
//! implemented yet", and any other panic into one line, prints one line per
//! check, and writes a small report (the checks and the figures the
//! assignment drew) into the output folder. A solution that never returns is
//! stopped waiting for after a deadline: a thread cannot be killed, so the
//! grading runs on a worker thread and the caller, told it timed out, ends
//! the process.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Duration;

use crate::error::{Error, Result};

/// Whose code is graded.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Solution {
    /// The student's `coursework/NN-…/solution.rs`.
    Student,
    /// The built-in reference solution (what `--reference` grades; CI uses it).
    Reference,
}

/// What an assignment's grader gets.
pub struct Grading<'a> {
    pub solution: Solution,
    /// The report folder, for figures.
    pub dir: &'a Path,
    pub seed: u64,
}

/// One check of a solution.
#[derive(Debug, Clone, PartialEq)]
pub struct Check {
    pub name: String,
    pub passed: bool,
    /// What was measured, in numbers.
    pub measured: String,
    /// The mistake the check sees, when it fails.
    pub diagnosis: Option<String>,
}

impl Check {
    pub fn new(name: impl Into<String>, passed: bool, measured: impl Into<String>) -> Check {
        Check {
            name: name.into(),
            passed,
            measured: measured.into(),
            diagnosis: None,
        }
    }

    /// Name the likely mistake; kept only when the check fails.
    pub fn diagnose(mut self, text: impl Into<String>) -> Check {
        if !self.passed {
            self.diagnosis = Some(text.into());
        }
        self
    }
}

/// What a grader returns: the checks, and the figures (PNG names) it wrote
/// into the report folder.
pub type Graded = Result<(Vec<Check>, Vec<String>)>;

/// A graded assignment.
pub struct Assignment {
    /// Short id: `01`.
    pub id: &'static str,
    /// Its folder under `coursework/`: `01-metropolis-step`.
    pub folder: &'static str,
    pub title: &'static str,
    pub slides: &'static str,
    pub grade: fn(&Grading) -> Graded,
}

/// How a grading went.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    Graded(Vec<Check>),
    /// The solution still has a `todo!()`: what it says.
    NotImplemented(String),
    /// The solution panicked otherwise: the message and where.
    Panicked(String),
    /// The grading did not finish within the deadline (its worker thread is
    /// still running: the caller must not wait for it).
    TimedOut(Duration),
}

impl Outcome {
    pub fn passed(&self) -> bool {
        matches!(self, Outcome::Graded(c) if c.iter().all(|c| c.passed))
    }
}

/// Grade one assignment into `out/<folder>/` (replaced as a whole), waiting
/// at most `timeout` for it.
pub fn grade(
    a: &Assignment,
    solution: Solution,
    out: &Path,
    seed: u64,
    timeout: Duration,
) -> Result<(Outcome, PathBuf)> {
    let dir = out.join(a.folder);
    if dir.exists() {
        std::fs::remove_dir_all(&dir)?;
    }
    std::fs::create_dir_all(&dir)
        .map_err(|e| Error::bad(format!("--out {}: {e}", out.display())))?;
    let (grader, worker_dir) = (a.grade, dir.clone());
    let done = crate::panics::quietly_within(format!("grade {}", a.id), timeout, move || {
        grader(&Grading {
            solution,
            dir: &worker_dir,
            seed,
        })
    })?;
    let (outcome, figures) = match done {
        None => (Outcome::TimedOut(timeout), Vec::new()),
        Some(Ok(Ok((checks, figures)))) => (Outcome::Graded(checks), figures),
        Some(Ok(Err(e))) => return Err(e),
        Some(Err(msg)) if msg.starts_with("not yet implemented") => (
            Outcome::NotImplemented(
                msg.trim_start_matches("not yet implemented")
                    .trim_start_matches(':')
                    .split(" at ")
                    .next()
                    .unwrap_or("")
                    .trim()
                    .to_string(),
            ),
            Vec::new(),
        ),
        Some(Err(msg)) => (Outcome::Panicked(msg), Vec::new()),
    };
    std::fs::write(
        dir.join("README.md"),
        markdown(a, solution, &outcome, &figures),
    )?;
    Ok((outcome, dir))
}

/// "30 s", "1.5 s": a deadline as the student gave it.
pub fn seconds(d: Duration) -> String {
    format!("{} s", d.as_secs_f64())
}

/// Lines for the terminal: the verdict, then one line per check.
pub fn summary(a: &Assignment, solution: Solution, outcome: &Outcome) -> String {
    let whose = match solution {
        Solution::Student => format!("coursework/{}/solution.rs", a.folder),
        Solution::Reference => "the reference solution".to_string(),
    };
    let mut s = String::new();
    match outcome {
        Outcome::NotImplemented(what) => {
            let what = if what.is_empty() {
                "the skeleton"
            } else {
                what
            };
            let _ = writeln!(
                s,
                "{} {}: not implemented yet: {what} in {whose}",
                a.id, a.title
            );
        }
        Outcome::Panicked(msg) => {
            let _ = writeln!(s, "{} {}: {whose} panicked: {msg}", a.id, a.title);
        }
        Outcome::TimedOut(d) => {
            let _ = writeln!(
                s,
                "{} {}: your solution did not finish in {} ({whose}): does a loop never end? (`--timeout SECONDS` allows longer)",
                a.id,
                a.title,
                seconds(*d)
            );
        }
        Outcome::Graded(checks) => {
            let passed = checks.iter().filter(|c| c.passed).count();
            let _ = writeln!(
                s,
                "{} {}: {passed}/{} checks pass ({whose})",
                a.id,
                a.title,
                checks.len()
            );
            for c in checks {
                let _ = writeln!(
                    s,
                    "  {} {}: {}",
                    if c.passed { "✅" } else { "❌" },
                    c.name,
                    c.measured
                );
                if let Some(d) = &c.diagnosis {
                    let _ = writeln!(s, "     → {d}");
                }
            }
        }
    }
    s
}

fn markdown(a: &Assignment, solution: Solution, outcome: &Outcome, figures: &[String]) -> String {
    let mut s = format!(
        "## Assignment {} — {} (slides {})\n\n*Graded: {}. Regenerate with `metro grade {}{}`.*\n\n",
        a.id,
        a.title,
        a.slides,
        match solution {
            Solution::Student => format!("`coursework/{}/solution.rs`", a.folder),
            Solution::Reference => "the built-in reference solution".into(),
        },
        a.id,
        if solution == Solution::Reference {
            " --reference"
        } else {
            ""
        }
    );
    match outcome {
        Outcome::NotImplemented(what) => {
            let _ = writeln!(s, "**Not implemented yet**: {what}.");
        }
        Outcome::Panicked(msg) => {
            let _ = writeln!(s, "**The solution panicked**: `{msg}`.");
        }
        Outcome::TimedOut(d) => {
            let _ = writeln!(
                s,
                "**The solution did not finish in {}**: grading stopped there.",
                seconds(*d)
            );
        }
        Outcome::Graded(checks) => {
            s.push_str("| check | measured | verdict |\n|---|---|---|\n");
            for c in checks {
                let verdict = match (&c.diagnosis, c.passed) {
                    (_, true) => "✅ pass".to_string(),
                    (Some(d), false) => format!("❌ {d}"),
                    (None, false) => "❌ fail".to_string(),
                };
                let _ = writeln!(
                    s,
                    "| {} | {} | {} |",
                    c.name.replace('|', "\\|"),
                    c.measured.replace('|', "\\|"),
                    verdict.replace('|', "\\|")
                );
            }
            s.push('\n');
            for f in figures {
                let _ = writeln!(s, "![{f}]({f})\n");
            }
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn todo_grader(_: &Grading) -> Result<(Vec<Check>, Vec<String>)> {
        todo!("fill in `step`")
    }
    fn panicking_grader(_: &Grading) -> Result<(Vec<Check>, Vec<String>)> {
        let v: Vec<u8> = Vec::new();
        let _ = v[3];
        unreachable!()
    }

    fn endless_grader(_: &Grading) -> Result<(Vec<Check>, Vec<String>)> {
        loop {
            std::thread::sleep(Duration::from_secs(1));
        }
    }

    #[test]
    fn a_solution_that_never_returns_times_out() {
        let out = std::env::temp_dir().join(format!("metro-grade-t-{}", std::process::id()));
        let a = Assignment {
            id: "98",
            folder: "98-test",
            title: "test",
            slides: "0",
            grade: endless_grader,
        };
        let t = Duration::from_millis(300);
        let (o, dir) = grade(&a, Solution::Student, &out, 1, t).unwrap();
        assert_eq!(o, Outcome::TimedOut(t));
        assert!(!o.passed());
        assert!(
            summary(&a, Solution::Student, &o).contains("your solution did not finish in 0.3 s")
        );
        assert!(dir.join("README.md").exists());
        let _ = std::fs::remove_dir_all(&out);
    }

    #[test]
    fn a_skeleton_is_not_implemented_and_a_panic_is_one_line() {
        let out = std::env::temp_dir().join(format!("metro-grade-{}", std::process::id()));
        let a = Assignment {
            id: "99",
            folder: "99-test",
            title: "test",
            slides: "0",
            grade: todo_grader,
        };
        let (o, dir) = grade(&a, Solution::Student, &out, 1, Duration::from_secs(60)).unwrap();
        assert_eq!(o, Outcome::NotImplemented("fill in `step`".into()));
        assert!(
            summary(&a, Solution::Student, &o)
                .contains("not implemented yet: fill in `step` in coursework/99-test/solution.rs")
        );
        assert!(dir.join("README.md").exists());
        let b = Assignment {
            grade: panicking_grader,
            ..a
        };
        let (o, _) = grade(&b, Solution::Student, &out, 1, Duration::from_secs(60)).unwrap();
        match o {
            Outcome::Panicked(m) => assert!(
                m.contains("index out of bounds") && !m.contains('\n'),
                "{m}"
            ),
            other => panic!("{other:?}"),
        }
        let _ = std::fs::remove_dir_all(&out);
    }
}
