//! Metropolis workbench: the reusable machinery behind the experiments of
//! Pharr's "Metropolis Sampling" lecture (cs348b, 2003).

pub mod bench;
pub mod engine;
pub mod estimators;
pub mod expr;
pub mod image_mlt;
pub mod image_setup;
pub mod mutations;
pub mod quadrature;
pub mod render;
pub mod rng;
pub mod stats;
pub mod targets;

pub mod cli;
pub mod error;
pub mod experiment;
pub mod oned;
pub mod photon;
pub mod plot;
pub mod report;
pub mod runner;
pub mod sample;
