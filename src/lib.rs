//! Metropolis workbench: the reusable machinery behind the experiments of
//! Pharr's "Metropolis Sampling" lecture (cs348b, 2003).

pub mod expr;
pub mod quadrature;
pub mod render;
pub mod rng;
