//! The reference solutions: what `metro grade all --reference` grades (and
//! CI with it), and what an instructor compares with. Try the assignment
//! before you read them.

mod adaptive;
mod exponential;
mod integration;
mod ramp;
mod start;
mod step;

pub use adaptive::adapt;
pub use exponential::ExpMutation;
pub use integration::{metropolis, standard_mc};
pub use ramp::Ramp;
pub use start::resampled_start;
pub use step::step;
