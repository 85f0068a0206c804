//! What `motion-blur` and `exponential-mutation` share (slides 38–45): the
//! `[setup]` parameters, the study built from them (scene, reference,
//! regions, checkpoints) with the replicated runs of each method, and the
//! numbers their analyses state of each method, and the images, crops and
//! table cells of their reports.

pub mod draw;
pub mod setup;
pub mod study;
pub mod summary;

pub use setup::{ImageSetup, height_for, slide_time_step};
pub use study::{ImageStudy, MethodRuns, Region, RunRecord};
pub use summary::{Efficiency, MethodSummary};
