//! Graded coursework on the lecture "Metropolis Sampling" (Pharr, cs348b).
//!
//! Each assignment is a folder `NN-name/` with a `README.md` (the task, the
//! slides, what to implement, how it is graded, hints) and a `solution.rs`
//! you fill in; `cargo run --release -- grade NN` grades it. The folders'
//! names start with their number, which is not a Rust module name, so each
//! solution is included by its path. The checks are in `checks/`, the
//! built-in reference solutions (for `metro grade all --reference`, and for
//! instructors) in `answers/`.

use metro::grade::{Assignment, Grading, Solution};

pub mod answers;
pub mod checks;
mod common;

#[path = "01-metropolis-step/solution.rs"]
pub mod metropolis_step;

#[path = "02-asymmetric-mutation/solution.rs"]
pub mod asymmetric_mutation;

#[path = "03-resampled-start/solution.rs"]
pub mod resampled_start;

#[path = "04-exponential-mutation/solution.rs"]
pub mod exponential_mutation;

#[path = "05-integration/solution.rs"]
pub mod integration;

#[path = "06-adaptive-mutation/solution.rs"]
pub mod adaptive_mutation;

pub use checks::wrong;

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
