//! The two ways a command fails: bad input (exit 2) or anything else (exit 1).

use std::fmt;

#[derive(Debug, Clone, PartialEq)]
pub enum Error {
    /// The user's input is wrong: a one-line message that names it.
    BadInput(String),
    /// The work failed for another reason (I/O, a defect).
    Failed(String),
}

impl Error {
    pub fn bad(msg: impl Into<String>) -> Error {
        Error::BadInput(msg.into())
    }
    pub fn failed(msg: impl Into<String>) -> Error {
        Error::Failed(msg.into())
    }
    pub fn exit_code(&self) -> i32 {
        match self {
            Error::BadInput(_) => 2,
            Error::Failed(_) => 1,
        }
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::BadInput(m) | Error::Failed(m) => f.write_str(m),
        }
    }
}

impl std::error::Error for Error {}

impl From<std::io::Error> for Error {
    fn from(e: std::io::Error) -> Error {
        Error::Failed(format!("I/O error: {e}"))
    }
}

/// A target that returned NaN, a negative or an infinite value inside a
/// built-in experiment is a defect of the experiment, not of the input.
impl From<crate::engine::InvalidTarget> for Error {
    fn from(e: crate::engine::InvalidTarget) -> Error {
        Error::Failed(e.to_string())
    }
}

/// A mutation's parameters come from the user (params.toml, the command
/// line): one outside its domain is bad input.
impl From<crate::mutations::InvalidMutation> for Error {
    fn from(e: crate::mutations::InvalidMutation) -> Error {
        Error::BadInput(e.to_string())
    }
}

pub type Result<T> = std::result::Result<T, Error>;

/// `Err(BadInput)` unless `ok`; for parameter checks that name the parameter.
pub fn ensure(ok: bool, msg: impl FnOnce() -> String) -> Result<()> {
    if ok {
        Ok(())
    } else {
        Err(Error::BadInput(msg()))
    }
}

/// `Err(BadInput)` naming `name` unless `lo <= value <= hi`.
pub fn ensure_in<T: PartialOrd + std::fmt::Display>(
    name: &str,
    value: T,
    lo: T,
    hi: T,
) -> Result<()> {
    ensure(value >= lo && value <= hi, || {
        format!("{name} must be in {lo}..={hi}, got {value}")
    })
}

/// `Err(BadInput)` naming `name` unless every value is a probability.
pub fn ensure_probabilities(name: &str, values: &[f64]) -> Result<()> {
    for &p in values {
        ensure((0.0..=1.0).contains(&p), || {
            format!("{name} values must be probabilities in [0, 1], got {p}")
        })?;
    }
    Ok(())
}
