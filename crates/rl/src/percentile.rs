//! Percentiles as `numpy.percentile` computes them (default method `"linear"`).

use crate::error::RlError;

/// The `q`-th percentile of `values` by numpy's default linear interpolation.
///
/// With the values sorted, `x₀ ≤ … ≤ x_{n−1}`: the virtual index is `i = (n − 1)·q/100`,
/// `j = ⌊i⌋`, `γ = i − j`, and the result is `x_j + γ (x_{j+1} − x_j)`, evaluated as numpy's
/// `_lerp` does (`x_{j+1} − (1 − γ)(x_{j+1} − x_j)` when `γ ≥ 0.5`) so the rounding matches.
/// `q ∈ [0, 100]`; the values must be finite and not empty.
pub fn percentile(values: &[f64], q: f64) -> Result<f64, RlError> {
    if values.is_empty() {
        return Err(RlError::InvalidConfig { field: "percentile.values".into(), reason: "no values".into() });
    }
    if !(0.0..=100.0).contains(&q) {
        return Err(RlError::InvalidConfig { field: "percentile.q".into(), reason: format!("must be in [0, 100], found {q}") });
    }
    if let Some(v) = values.iter().find(|v| !v.is_finite()) {
        return Err(RlError::InvalidConfig { field: "percentile.values".into(), reason: format!("non-finite value {v}") });
    }
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    let n = sorted.len();
    let virtual_index = (n - 1) as f64 * (q / 100.0);
    let lower = virtual_index.floor();
    let gamma = virtual_index - lower;
    let j = (lower as usize).min(n - 1);
    let (a, b) = (sorted[j], sorted[(j + 1).min(n - 1)]);
    let diff = b - a;
    Ok(if gamma >= 0.5 { b - diff * (1.0 - gamma) } else { a + diff * gamma })
}

#[cfg(test)]
mod tests {
    use super::percentile;

    /// Values numpy 1.26/2.x gives for `np.percentile(a, q)`, worked by hand through its
    /// algorithm (virtual index (n−1)q/100, then `_lerp`). Exact equality where every step
    /// is exact in binary; otherwise the last-digit value numpy prints.
    #[test]
    fn matches_numpy_linear() {
        let ten: Vec<f64> = (1..=10).map(f64::from).collect();
        // i = 9·0.7 = 6.3 → 7 + 0.3 = 7.3
        assert_eq!(percentile(&ten, 70.0).unwrap(), 7.3);
        // i = 9·0.5 = 4.5 → γ = 0.5 takes the upper form: 6 − 0.5·1 = 5.5
        assert_eq!(percentile(&ten, 50.0).unwrap(), 5.5);
        assert_eq!(percentile(&ten, 0.0).unwrap(), 1.0);
        assert_eq!(percentile(&ten, 100.0).unwrap(), 10.0);
        // Unsorted input; i = 2·0.7 = 1.4 → 2.4
        assert_eq!(percentile(&[3.0, 1.0, 2.0], 70.0).unwrap(), 2.4);
        // i = 0.75, γ ≥ 0.5: 10 − 0.25·10 = 7.5
        assert_eq!(percentile(&[10.0, 0.0], 75.0).unwrap(), 7.5);
        // i = 4·0.7 = 2.8 (2.7999999999999998), γ = 0.7999999999999998:
        // 8 − 6·0.20000000000000018 = 6.799999999999999 (numpy prints the same).
        assert_eq!(percentile(&[100.0, -5.0, 1.5, 8.0, 2.0], 70.0).unwrap(), 6.799999999999999);
        // Ties, n = 10, p70: sorted [0,0,0,0,0,0,0,1,1,1], i = 6.3, γ = 6.3 − 6 =
        // 0.2999999999999998 (6.3 is not exact in binary), result 0 + γ·1: numpy prints
        // 0.2999999999999998 here too, not 0.3.
        let ties = [1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0];
        assert_eq!(percentile(&ties, 70.0).unwrap(), 0.2999999999999998);
        assert_eq!(percentile(&[4.2], 70.0).unwrap(), 4.2);
    }

    #[test]
    fn rejects_bad_input() {
        assert!(percentile(&[], 50.0).is_err());
        assert!(percentile(&[1.0], 101.0).is_err());
        assert!(percentile(&[1.0], f64::NAN).is_err());
        assert!(percentile(&[1.0, f64::NAN], 50.0).is_err());
    }
}
