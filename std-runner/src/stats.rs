//! Small statistics shared by every analysis: the Student-t quantile and the mean with
//! the half-width of its 95 % interval. (Flow rates, coarse-grained fields, the sweep
//! report and the trade study all use these; none keeps its own copy.)

/// Two-sided 95 % Student-t quantile for `dof` degrees of freedom.
pub fn student_t95(dof: usize) -> f64 {
    const T: [f64; 30] = [
        12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160,
        2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056,
        2.052, 2.048, 2.045, 2.042,
    ];
    match dof {
        0 => f64::INFINITY,
        1..=30 => T[dof - 1],
        31..=60 => 2.000 + (2.042 - 2.000) * (60 - dof) as f64 / 30.0,
        _ => 1.960,
    }
}

/// The mean of `values` and the half-width of its 95 % interval from their spread,
/// t₀.₉₅(n − 1) · √(s² / n) with the sample variance s² (n ≥ 2; one value gives an
/// infinite half-width). The operations are in a fixed order, so the bits are stable.
pub fn mean_ci95(values: &[f64]) -> (f64, f64) {
    let n = values.len();
    let mean = values.iter().sum::<f64>() / n as f64;
    let var = values.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / (n - 1) as f64;
    (mean, student_t95(n - 1) * (var / n as f64).sqrt())
}

/// The half-width of the 95 % interval of the mean of independent estimates, from their
/// own half-widths: they add in quadrature, √(Σ hᵢ²) / n.
pub fn combined_ci95(half_widths: &[f64]) -> f64 {
    half_widths.iter().map(|h| h * h).sum::<f64>().sqrt() / half_widths.len() as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_quantile_falls_to_the_normal_one() {
        assert_eq!(student_t95(0), f64::INFINITY);
        assert_eq!(student_t95(1), 12.706);
        assert_eq!(student_t95(30), 2.042);
        assert_eq!(student_t95(60), 2.0);
        assert_eq!(student_t95(1000), 1.96);
    }

    #[test]
    fn mean_and_interval_of_a_small_sample() {
        let (m, h) = mean_ci95(&[1.0, 2.0, 3.0]);
        assert_eq!(m, 2.0);
        // s² = 1, n = 3: t(2) · √(1/3).
        assert!((h - 4.303 * (1.0f64 / 3.0).sqrt()).abs() < 1e-15);
    }
}
