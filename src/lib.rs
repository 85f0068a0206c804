//! Metropolis workbench: the reusable machinery behind the experiments of
//! Pharr's "Metropolis Sampling" lecture (cs348b, 2003). Nothing here knows
//! of a slide; the experiments crate (`experiments/`) does.

// Sampling.
pub mod engine;
pub mod estimators;
pub mod kinds;
pub mod mutations;
pub mod oned;
pub mod rng;
pub mod targets;

// Measuring and judging.
pub mod curve;
pub mod quadrature;
pub mod stats;
pub mod verdict;

// Rendering and photons.
pub mod image_mlt;
pub mod light;
pub mod photon;
pub mod render;

// Running, reporting and the command line.
pub mod artefact;
pub mod bench;
pub mod cache;
pub mod cli;
pub mod entry;
pub mod error;
pub mod experiment;
pub mod expr;
pub mod format;
pub mod grade;
pub mod nonfinite;
pub mod page;
pub mod panics;
pub mod params;
pub mod plot;
pub mod progress;
pub mod report;
pub mod runner;
pub mod sample;
pub mod serve;
pub mod stdout;
pub mod testing;
pub mod threads;
