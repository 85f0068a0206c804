//! What `motion-blur` and `exponential-mutation` share (slides 38–45): the
//! `[setup]` parameters, the study built from them (scene, reference,
//! regions, checkpoints) with the replicated runs of each method, and the
//! images, crops and table rows of their reports.

pub mod draw;
pub mod setup;
pub mod study;

pub use setup::{ImageSetup, height_for, slide_time_step};
pub use study::{ImageStudy, MethodRuns, Region, RunRecord};
