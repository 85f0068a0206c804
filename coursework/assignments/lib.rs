//! The assignments of the coursework on the lecture "Metropolis Sampling"
//! (Pharr, cs348b): the students' `coursework/NN-name/solution.rs`, each
//! joined with its checks and its reference solution.
//!
//! This crate is kept to the solutions and the list on purpose: an edit of a
//! `solution.rs` recompiles only it (and relinks the `metro` command), while
//! the checks, the reference solutions and the engine code they run are
//! compiled once, in `metro-coursework`. So the graders take functions, or a
//! mutation behind one type (`Erased`), never a generic the solution's type
//! would instantiate here. The folders' names start with their number, which
//! is not a Rust module name, so each solution is included by its path.

use metro::grade::{Assignment, Grading, Solution};
use metro_coursework::{answers, checks};

#[path = "../01-metropolis-step/solution.rs"]
pub mod metropolis_step;

#[path = "../02-asymmetric-mutation/solution.rs"]
pub mod asymmetric_mutation;

#[path = "../03-resampled-start/solution.rs"]
pub mod resampled_start;

#[path = "../04-exponential-mutation/solution.rs"]
pub mod exponential_mutation;

#[path = "../05-integration/solution.rs"]
pub mod integration;

#[path = "../06-adaptive-mutation/solution.rs"]
pub mod adaptive_mutation;

/// Every assignment, in lecture order.
pub fn all() -> Vec<Assignment> {
    vec![
        Assignment {
            id: "01",
            folder: "01-metropolis-step",
            title: "The Metropolis step with expected-values recording",
            slides: "13–20",
            grade: |g: &Grading| match g.solution {
                Solution::Student => checks::step::grade(metropolis_step::step, g),
                Solution::Reference => checks::step::grade(answers::step, g),
            },
        },
        Assignment {
            id: "02",
            folder: "02-asymmetric-mutation",
            title: "An asymmetric mutation and its transition density",
            slides: "16–21, 26",
            grade: |g: &Grading| match g.solution {
                Solution::Student => checks::ramp::grade(asymmetric_mutation::Ramp, g),
                Solution::Reference => checks::ramp::grade(answers::Ramp, g),
            },
        },
        Assignment {
            id: "03",
            folder: "03-resampled-start",
            title: "The resampled start that removes start-up bias",
            slides: "34–37",
            grade: |g: &Grading| match g.solution {
                Solution::Student => checks::start::grade(resampled_start::resampled_start, g),
                Solution::Reference => checks::start::grade(answers::resampled_start, g),
            },
        },
        Assignment {
            id: "04",
            folder: "04-exponential-mutation",
            title: "The exponential mutation: every scale from rmin to rmax",
            slides: "43–45",
            grade: |g: &Grading| match g.solution {
                Solution::Student => {
                    checks::exponential::grade(exponential_mutation::ExpMutation::new, g)
                }
                Solution::Reference => checks::exponential::grade(answers::ExpMutation::new, g),
            },
        },
        Assignment {
            id: "05",
            folder: "05-integration",
            title: "Integration: standard Monte Carlo and the Metropolis estimator",
            slides: "31–33",
            grade: |g: &Grading| match g.solution {
                Solution::Student => {
                    checks::integration::grade(integration::standard_mc, integration::metropolis, g)
                }
                Solution::Reference => {
                    checks::integration::grade(answers::standard_mc, answers::metropolis, g)
                }
            },
        },
        Assignment {
            id: "06",
            folder: "06-adaptive-mutation",
            title: "The adaptive mutation size of Hachisuka & Jensen",
            slides: "66–71",
            grade: |g: &Grading| match g.solution {
                Solution::Student => checks::adaptive::grade(adaptive_mutation::adapt, g),
                Solution::Reference => checks::adaptive::grade(answers::adapt, g),
            },
        },
    ]
}
