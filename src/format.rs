//! How a number reads in a report: one place, below the report, the
//! verdicts and the statistics alike, so none of them imports another to
//! print a number.

/// Format a number for tables: 4 significant digits, scientific when far from 1.
pub fn num(x: f64) -> String {
    if x == 0.0 {
        "0".into()
    } else if !x.is_finite() {
        format!("{x}")
    } else if (1e-3..1e5).contains(&x.abs()) {
        let digits = (3 - x.abs().log10().floor() as i32).max(0) as usize;
        format!("{x:.digits$}")
    } else {
        format!("{x:.3e}")
    }
}

/// `a ± h` for a mean and the half-width of its interval.
pub fn pm(value: f64, half_width: f64) -> String {
    format!("{} ± {}", num(value), num(half_width))
}

/// "state", "2nd state", "16th state": which states a trace thinned by
/// `stride` keeps.
pub fn nth_state(stride: u64) -> String {
    let suffix = match (stride % 10, stride % 100) {
        (_, 11..=13) => "th",
        (1, _) => "st",
        (2, _) => "nd",
        (3, _) => "rd",
        _ => "th",
    };
    if stride == 1 {
        "state".into()
    } else {
        format!("{stride}{suffix} state")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers() {
        assert_eq!(num(0.0), "0");
        assert_eq!(num(0.012345), "0.01235");
        assert_eq!(num(123456.0), "1.235e5");
        assert_eq!(pm(0.5, 0.01), "0.5000 ± 0.01000");
        assert_eq!(nth_state(1), "state");
        assert_eq!(nth_state(2), "2nd state");
        assert_eq!(nth_state(12), "12th state");
        assert_eq!(nth_state(16), "16th state");
    }
}
