//! Goodness of fit: Pearson's chi-square test of counts against bin
//! probabilities, the check behind every "the sampler is right" test.

use serde::{Deserialize, Serialize};
use statrs::distribution::{ChiSquared, ContinuousCDF};

/// Pearson's chi-square test of observed counts against bin probabilities.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ChiSquare {
    pub statistic: f64,
    pub dof: usize,
    pub p_value: f64,
}

/// Bins with expected count below 5 are pooled into their neighbours so the
/// chi-square approximation holds.
///
/// A count in a bin of probability exactly 0 is impossible under the
/// hypothesis: p = 0 then, rather than pooling it into a neighbour where a
/// missing mass next door could hide it.
pub fn chi_square(counts: &[f64], probabilities: &[f64]) -> ChiSquare {
    assert_eq!(counts.len(), probabilities.len());
    if counts
        .iter()
        .zip(probabilities)
        .any(|(&c, &p)| p == 0.0 && c > 0.0)
    {
        return ChiSquare {
            statistic: f64::INFINITY,
            dof: counts.len().saturating_sub(1),
            p_value: 0.0,
        };
    }
    let n: f64 = counts.iter().sum();
    let (mut pooled_o, mut pooled_e) = (Vec::new(), Vec::new());
    let (mut o, mut e) = (0.0, 0.0);
    for (&c, &p) in counts.iter().zip(probabilities) {
        o += c;
        e += p * n;
        if e >= 5.0 {
            pooled_o.push(o);
            pooled_e.push(e);
            o = 0.0;
            e = 0.0;
        }
    }
    if let (Some(lo), Some(le)) = (pooled_o.last_mut(), pooled_e.last_mut()) {
        *lo += o;
        *le += e;
    } else {
        pooled_o.push(o);
        pooled_e.push(e);
    }
    let statistic: f64 = pooled_o
        .iter()
        .zip(&pooled_e)
        .map(|(o, e)| if *e > 0.0 { (o - e) * (o - e) / e } else { 0.0 })
        .sum();
    let dof = pooled_o.len().saturating_sub(1).max(1);
    let p_value = ChiSquared::new(dof as f64)
        .map(|d| d.sf(statistic))
        .unwrap_or(f64::NAN);
    ChiSquare {
        statistic,
        dof,
        p_value,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chi_square_pools_small_bins() {
        let c = chi_square(&[50.0, 50.0, 0.0], &[0.5, 0.5, 0.0]);
        assert!(c.p_value > 0.9);
        // An observation where nothing can be is a rejection, pooled or not.
        let c = chi_square(&[50.0, 49.0, 1.0], &[0.5, 0.5, 0.0]);
        assert_eq!(c.p_value, 0.0);
    }

    #[test]
    fn chi_square_p_values_match_tables() {
        // 2 dof at 5.991 and 99 dof at 123.225 both have p = 0.05.
        let p2 = ChiSquared::new(2.0).unwrap().sf(5.991_464_5);
        let p99 = ChiSquared::new(99.0).unwrap().sf(123.225);
        assert!((p2 - 0.05).abs() < 1e-6 && (p99 - 0.05).abs() < 1e-3);
        // A clear misfit is rejected.
        let c = chi_square(&[90.0, 10.0], &[0.5, 0.5]);
        assert!(c.p_value < 1e-10, "{}", c.p_value);
    }
}
