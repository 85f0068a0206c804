//! Graded coursework on the lecture "Metropolis Sampling" (Pharr, cs348b):
//! the checks behind `metro grade` and the reference solutions.
//!
//! Each assignment is a folder `NN-name/` with a `README.md` (the task, the
//! slides, what to implement, how it is graded, hints) and a `solution.rs`
//! the student fills in; the crate `metro-assignments` (`assignments/`)
//! joins each solution with its checks, in `checks/`, and with its built-in
//! reference solution (for `metro grade all --reference`, and for
//! instructors), in `answers/`. The students' files are not part of this
//! crate, so editing one never recompiles it.

pub mod answers;
pub mod checks;
mod common;

pub use checks::wrong;
pub use common::{Erased, ObjectMutation};
