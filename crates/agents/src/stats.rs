//! The sweep statistics, in one place: the mean, its standard error and the half-width of its
//! two-sided 95 % confidence interval with Student's t (the tables have 30 seeds a cell, where the
//! normal approximation's 1.96 would be 4 % too narrow). The CLI's tables and plots, the fault
//! matrix and the statistical tests all use these.

/// The mean of `values`, its standard error and how many values it is over. Non-finite values are
/// left out (a mission that recorded no statement has no position error). The standard error is
/// NaN for fewer than two values, and both are NaN for none.
pub fn mean_se(values: &[f64]) -> (f64, f64, usize) {
    let finite: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
    let n = finite.len();
    if n == 0 {
        return (f64::NAN, f64::NAN, 0);
    }
    let mean = finite.iter().sum::<f64>() / n as f64;
    if n == 1 {
        return (mean, f64::NAN, 1);
    }
    let var = finite.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / (n - 1) as f64;
    (mean, (var / n as f64).sqrt(), n)
}

/// The mean of `values` and the half-width of its 95 % confidence interval (Student's t with
/// n − 1 degrees of freedom), over the finite values; the half-width is NaN for fewer than two.
pub fn mean_ci(values: &[f64]) -> (f64, f64) {
    let (mean, se, n) = mean_se(values);
    (mean, t975(n.saturating_sub(1)) * se)
}

/// The 97.5 % quantile of Student's t with `df` degrees of freedom (NaN for 0).
pub fn t975(df: usize) -> f64 {
    const T: [f64; 30] = [
        12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160,
        2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056,
        2.052, 2.048, 2.045, 2.042,
    ];
    match df {
        0 => f64::NAN,
        1..=30 => T[df - 1],
        // Within 0.005 of the exact value from here on.
        _ => 1.960 + 2.4 / df as f64,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hand_computed() {
        // 1, 2, 3, 4: mean 2.5, sample variance 5/3, SE √(5/12).
        let (m, se, n) = mean_se(&[1.0, 2.0, 3.0, 4.0, f64::NAN]);
        assert_eq!((m, n), (2.5, 4));
        assert!((se - (5.0f64 / 12.0).sqrt()).abs() < 1e-15);
        let (m, half) = mean_ci(&[1.0, 2.0, 3.0, 4.0]);
        assert_eq!(m, 2.5);
        assert!((half - 3.182 * (5.0f64 / 12.0).sqrt()).abs() < 1e-12);
        assert!(mean_ci(&[7.0]).1.is_nan());
        assert!(mean_se(&[]).0.is_nan());
    }

    #[test]
    fn t_quantiles_meet_the_normal_one() {
        assert_eq!(t975(29), 2.045);
        assert!(t975(0).is_nan());
        // The tail formula joins the table and tends to 1.96 (exact t(60) = 2.000, t(120) = 1.980).
        assert!((t975(31) - 2.040).abs() < 0.005);
        assert!((t975(60) - 2.000).abs() < 0.005);
        assert!((t975(120) - 1.980).abs() < 0.005);
        assert!((2..200).all(|d| t975(d) < t975(d - 1)));
    }
}
