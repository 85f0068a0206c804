//! The error of a mutation built with parameters it is not defined for.

/// A mutation's parameter outside the values it is defined for: NaN or
/// infinite, a negative width, an empty interval, `rmin <= 0` or
/// `rmin > rmax`, a probability outside [0, 1]. Extreme but meaningful
/// values (huge widths, subnormal `rmin`) are valid.
#[derive(Debug, Clone, PartialEq)]
pub struct InvalidMutation {
    /// As the message names it: `walk width`, `rmin`.
    parameter: String,
    /// What it must be: `finite and >= 0`.
    requirement: String,
    value: f64,
}

impl InvalidMutation {
    pub(super) fn new(
        parameter: &str,
        requirement: impl Into<String>,
        value: f64,
    ) -> InvalidMutation {
        InvalidMutation {
            parameter: parameter.into(),
            requirement: requirement.into(),
            value,
        }
    }

    /// `Ok(())` if `ok`, else the error.
    pub(super) fn check(
        ok: bool,
        parameter: &str,
        requirement: impl FnOnce() -> String,
        value: f64,
    ) -> Result<(), InvalidMutation> {
        if ok {
            Ok(())
        } else {
            Err(InvalidMutation::new(parameter, requirement(), value))
        }
    }

    pub fn parameter(&self) -> &str {
        &self.parameter
    }
    pub fn value(&self) -> f64 {
        self.value
    }
}

impl std::fmt::Display for InvalidMutation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} must be {}, got {}",
            self.parameter, self.requirement, self.value
        )
    }
}

impl std::error::Error for InvalidMutation {}

/// `lo < hi`, both finite: the interval of [`Uniform`] and [`Ramp`] (whose
/// densities 1/width and 2s/width have no value on an empty one).
pub(super) fn interval(name: &str, lo: f64, hi: f64) -> Result<f64, InvalidMutation> {
    InvalidMutation::check(
        lo.is_finite(),
        &format!("{name} lo"),
        || "finite".into(),
        lo,
    )?;
    InvalidMutation::check(
        hi.is_finite() && hi > lo,
        &format!("{name} hi"),
        || format!("finite and > lo = {lo}"),
        hi,
    )?;
    Ok(hi - lo)
}

/// A width that is finite and >= 0; 0 is the atom x' = x.
pub(super) fn checked_width(name: &str, width: f64) -> Result<f64, InvalidMutation> {
    InvalidMutation::check(
        width.is_finite() && width >= 0.0,
        &format!("{name} width"),
        || "finite and >= 0".into(),
        width,
    )?;
    Ok(width)
}
