//! The checks of each assignment, and the common wrong answers they are
//! shown to catch (tests/coursework.rs).

pub mod adaptive;
pub mod exponential;
pub mod integration;
pub mod ramp;
pub mod start;
pub mod step;

/// The common wrong answers of every assignment.
pub mod wrong {
    pub use super::adaptive::wrong as adaptive;
    pub use super::exponential::wrong as exponential;
    pub use super::integration::wrong as integration;
    pub use super::ramp::wrong as ramp;
    pub use super::start::wrong as start;
    pub use super::step::wrong as step;
}
