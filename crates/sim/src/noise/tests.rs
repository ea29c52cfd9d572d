//! The error model's distributions, magnitudes, draw counts and validation.

use super::*;
use crate::rng::Stream;

const N: usize = 100_000;

fn rng(stream: Stream) -> StreamRng {
    StreamRng::new(2001, 0, stream)
}

/// Trapezoid rule with `steps` intervals.
fn integrate(f: impl Fn(f64) -> f64, a: f64, b: f64, steps: usize) -> f64 {
    let h = (b - a) / steps as f64;
    let inner: f64 = (1..steps).map(|i| f(a + i as f64 * h)).sum();
    h * (0.5 * (f(a) + f(b)) + inner)
}

/// Abramowitz & Stegun 7.1.26, |error| ≤ 1.5e-7 for x ≥ 0.
fn erf(x: f64) -> f64 {
    let t = 1.0 / (1.0 + 0.327_591_1 * x);
    let poly = t
        * (0.254_829_592
            + t * (-0.284_496_736
                + t * (1.421_413_741 + t * (-1.453_152_027 + t * 1.061_405_429))));
    1.0 - poly * math::exp(-x * x)
}

/// The unnormalised density of `err` for the paper's base: the half-normal of σ = 0.4 on [0, 1].
fn half_normal(x: f64) -> f64 {
    const SIGMA: f64 = 0.4;
    math::exp(-x * x / (2.0 * SIGMA * SIGMA))
}

/// The mean of `err` for the paper's base, by numerical integration of the density (independent
/// of both the sampler and the closed form).
fn folded_mean_numeric() -> f64 {
    let z = integrate(half_normal, 0.0, 1.0, 100_000);
    integrate(|x| x * half_normal(x), 0.0, 1.0, 100_000) / z
}

fn mean_sd(xs: &[f64]) -> (f64, f64) {
    let n = xs.len() as f64;
    let mean = xs.iter().sum::<f64>() / n;
    let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0);
    (mean, var.sqrt())
}

#[test]
fn analytic_folded_mean_agrees_with_closed_form() {
    // Truncated half-normal: mean = σ·√(2/π)·(1 − e^{−1/(2σ²)}) / erf(1/(σ√2)).
    let sigma: f64 = 0.4;
    let closed = sigma
        * (2.0 / std::f64::consts::PI).sqrt()
        * (1.0 - math::exp(-1.0 / (2.0 * sigma * sigma)))
        / erf(1.0 / (sigma * std::f64::consts::SQRT_2));
    let numeric = folded_mean_numeric();
    assert!((closed - numeric).abs() < 1e-6, "{closed} vs {numeric}");
    assert!((numeric - 0.308_97).abs() < 1e-4, "{numeric}");
}

#[test]
fn folded_paper_base_support_and_mean() {
    let model = ErrorModel::paper(2.0, 0.2);
    let mut r = rng(Stream::Move);
    let xs: Vec<f64> = (0..N).map(|_| model.folded(&mut r)).collect();
    assert!(xs.iter().all(|x| (0.0..=1.0).contains(x)));
    let min = xs.iter().copied().fold(f64::INFINITY, f64::min);
    let max = xs.iter().copied().fold(0.0, f64::max);
    assert!(min < 1e-3, "min {min}");
    assert!(max > 0.9, "max {max}");
    let (mean, _) = mean_sd(&xs);
    let analytic = folded_mean_numeric();
    // Standard error ≈ 0.24/√N ≈ 0.0008.
    assert!((mean - analytic).abs() < 0.005, "mean {mean} vs {analytic}");
}

#[test]
fn folded_paper_base_histogram_matches_half_normal() {
    let model = ErrorModel::paper(2.0, 0.2);
    let mut r = rng(Stream::Move);
    let mut counts = [0usize; 10];
    for _ in 0..N {
        let x = model.folded(&mut r);
        counts[((x * 10.0) as usize).min(9)] += 1;
    }
    let z = integrate(half_normal, 0.0, 1.0, 100_000);
    let observed: Vec<f64> = counts.iter().map(|&c| c as f64 / N as f64).collect();
    for (i, &obs) in observed.iter().enumerate() {
        let lo = i as f64 / 10.0;
        let expected = integrate(half_normal, lo, lo + 0.1, 10_000) / z;
        // Binomial standard error is at most √(0.25/N) ≈ 0.0016 (≈ 0.0012 for the largest bin).
        assert!(
            (obs - expected).abs() < 0.006,
            "bin {i}: observed {obs}, expected {expected}"
        );
    }
    // Fig. 29's shape: the density falls from its maximum at 0.
    for w in observed.windows(2) {
        assert!(w[0] > w[1], "histogram not decreasing: {observed:?}");
    }
}

#[test]
fn gaussian_base_matches_truncated_moments() {
    let model = ErrorModel::paper(2.0, 0.2);
    let mut r = rng(Stream::Sonar);
    let xs: Vec<f64> = (0..N).map(|_| model.base_sample(&mut r)).collect();
    assert!(xs.iter().all(|x| (0.0..=1.0).contains(x)));
    let density = |x: f64| math::exp(-(x - 0.5) * (x - 0.5) / (2.0 * 0.04));
    let z = integrate(density, 0.0, 1.0, 100_000);
    let mean_a = integrate(|x| x * density(x), 0.0, 1.0, 100_000) / z;
    let var_a = integrate(|x| (x - mean_a).powi(2) * density(x), 0.0, 1.0, 100_000) / z;
    let sd_a = var_a.sqrt();
    // Truncation at ±2.5 sd trims the sd a little: σ·√(1 − 2·2.5·φ(2.5)/(2Φ(2.5) − 1)) ≈ 0.1909.
    assert!((mean_a - 0.5).abs() < 1e-9);
    assert!((sd_a - 0.190_92).abs() < 1e-4, "analytic sd {sd_a}");
    let (mean, sd) = mean_sd(&xs);
    // Standard errors: mean ≈ 0.0006, sd ≈ 0.0004.
    assert!((mean - mean_a).abs() < 0.003, "mean {mean}");
    assert!((sd - sd_a).abs() < 0.003, "sd {sd} vs {sd_a}");
    assert!(sd < 0.2);
}

#[test]
fn uniform_and_exponential_bases() {
    let uniform = BaseDistribution::Uniform;
    let mut r = rng(Stream::Program);
    let xs: Vec<f64> = (0..N).map(|_| uniform.sample(&mut r)).collect();
    assert!(xs.iter().all(|x| (0.0..1.0).contains(x)));
    assert!((mean_sd(&xs).0 - 0.5).abs() < 0.005);
    let xs: Vec<f64> = (0..N).map(|_| uniform.folded(&mut r)).collect();
    assert!(xs.iter().all(|x| (0.0..=1.0).contains(x)));
    assert!((mean_sd(&xs).0 - 0.5).abs() < 0.005);

    // Exponential of rate λ conditioned on [0, 1]: mean = 1/λ − e^{−λ}/(1 − e^{−λ}).
    for rate in [3.0_f64, 1e-9, 50.0] {
        let exp = BaseDistribution::Exponential { rate };
        let analytic = if rate < 1e-6 {
            0.5 // the limit λ → 0 is the uniform
        } else {
            1.0 / rate - math::exp(-rate) / (1.0 - math::exp(-rate))
        };
        let xs: Vec<f64> = (0..N).map(|_| exp.sample(&mut r)).collect();
        assert!(xs.iter().all(|x| (0.0..=1.0).contains(x)));
        let mean = mean_sd(&xs).0;
        assert!(
            (mean - analytic).abs() < 0.005,
            "rate {rate}: {mean} vs {analytic}"
        );
    }
    assert!((1.0 / 3.0 - math::exp(-3.0f64) / (1.0 - math::exp(-3.0f64)) - 0.280_94).abs() < 1e-5);

    // The exponential is used unfolded.
    let exp = BaseDistribution::Exponential { rate: 3.0 };
    let (mut a, mut b) = (rng(Stream::Move), rng(Stream::Move));
    for _ in 0..100 {
        assert_eq!(exp.folded(&mut a), exp.sample(&mut b));
    }
}

#[test]
fn sonar_error_is_eq39_symmetric_in_half_range() {
    let model = ErrorModel::paper(2.0, 0.0);
    let (mut a, mut b) = (rng(Stream::Sonar), rng(Stream::Sonar));
    let xs: Vec<f64> = (0..N).map(|_| model.sonar_error(&mut a)).collect();
    for &x in &xs {
        let g = model.base_sample(&mut b);
        assert_eq!(x, 2.0 * g - 1.0);
        assert!((-1.0..=1.0).contains(&x));
    }
    let (mean, _) = mean_sd(&xs);
    assert!(mean.abs() < 0.005, "mean {mean}");
    let neg = xs.iter().filter(|&&x| x < 0.0).count() as f64 / N as f64;
    assert!((neg - 0.5).abs() < 0.01, "fraction negative {neg}");
    assert!(xs.iter().any(|&x| x < -0.8) && xs.iter().any(|&x| x > 0.8));
}

#[test]
fn laser_error_is_half_the_sonar_error() {
    let model = ErrorModel::paper(2.0, 0.0);
    let (mut a, mut b) = (rng(Stream::Laser), rng(Stream::Laser));
    for _ in 0..10_000 {
        let laser = model.laser_error(&mut a);
        assert_eq!(laser, model.sonar_error(&mut b) / 2.0);
        assert!((-0.5..=0.5).contains(&laser));
    }
}

#[test]
fn rotation_error_is_eq40_in_radians() {
    let model = ErrorModel::paper(2.0, 0.0);
    let (mut a, mut b) = (rng(Stream::Rotate), rng(Stream::Rotate));
    let half_range = 1.0_f64.to_radians();
    let mut extreme = 0.0_f64;
    for _ in 0..10_000 {
        let e = model.rotation_error(&mut a);
        let g = model.base_sample(&mut b);
        assert_eq!(e, (2.0 * g - 1.0).to_radians());
        assert!(e.abs() <= half_range);
        extreme = extreme.max(e.abs());
    }
    // Radians, not degrees: the largest is about 1° = 0.01745 rad.
    assert!(extreme > 0.8 * half_range && extreme < 0.02, "{extreme}");
}

#[test]
fn a_move_fixed_error_replaces_p_in_the_move_loss_only() {
    let paper = ErrorModel::paper(2.0, 0.2);
    let proportional = ErrorModel {
        move_fixed_error: Some(0.0),
        ..paper.clone()
    };
    let (mut a, mut b, mut c) = (rng(Stream::Move), rng(Stream::Move), rng(Stream::Move));
    let fixed_only = ErrorModel {
        movement_error: 0.0,
        ..paper.clone()
    };
    for i in 0..1000 {
        let d = (i % 13) as f64;
        let with_p = paper.movement_loss(&mut a, d, 1.0);
        let without = proportional.movement_loss(&mut b, d, 1.0);
        let p_part = fixed_only.movement_loss(&mut c, d, 1.0);
        // The same draw each time: with P gone only the distance part is left, in
        // proportion to the distance (nothing at all for a zero-length move).
        assert!(
            (with_p - (without + p_part)).abs() < 1e-12,
            "{with_p} {without} {p_part}"
        );
        if d == 0.0 {
            assert_eq!(without, 0.0);
        }
    }
    // The sonar keeps its P.
    let (mut s1, mut s2) = (rng(Stream::Sonar), rng(Stream::Sonar));
    assert_eq!(
        paper.sonar_error(&mut s1),
        proportional.sonar_error(&mut s2)
    );
    // Validated like P, and left out of a written scenario when not set.
    let bad = ErrorModel {
        move_fixed_error: Some(-1.0),
        ..paper.clone()
    };
    assert!(
        message(&bad).starts_with("move_fixed_error is -1"),
        "{}",
        message(&bad)
    );
    assert!(!toml::to_string(&paper).unwrap().contains("move_fixed"));
}

#[test]
fn movement_loss_bounds_terrain_and_mean() {
    let model = ErrorModel::paper(2.0, 0.2);
    let mut r = rng(Stream::Move);
    for i in 0..10_000 {
        let d = (i % 37) as f64;
        let t = [0.0, 0.5, 1.0, 2.0][i % 4];
        let loss = model.movement_loss(&mut r, d, t);
        assert!(
            loss >= 0.0 && loss <= 2.0 + 0.2 * d * t,
            "loss {loss} d {d} t {t}"
        );
        let moved = moved_distance(d, loss);
        assert!(moved >= 0.0 && moved <= d);
    }

    // Movement part only (P = 0): traction 2 doubles every loss, hence the mean, exactly.
    let slip = ErrorModel::paper(0.0, 0.2);
    let (mut a, mut b) = (rng(Stream::Move), rng(Stream::Move));
    let mut sums = (0.0, 0.0);
    for _ in 0..N {
        let one = slip.movement_loss(&mut a, 10.0, 1.0);
        let two = slip.movement_loss(&mut b, 10.0, 2.0);
        assert_eq!(two, 2.0 * one);
        sums.0 += one;
        sums.1 += two;
    }
    // Mean loss on normal ground: M·d·E[err] = 0.2·10·0.30897 ≈ 0.6179 (Eq. 37's example: the
    // loss ranges over [0, 2]).
    let expected = 0.2 * 10.0 * folded_mean_numeric();
    let (m1, m2) = (sums.0 / N as f64, sums.1 / N as f64);
    assert!((m1 - expected).abs() < 0.01, "{m1} vs {expected}");
    assert!(
        (m2 - 2.0 * expected).abs() < 0.02,
        "{m2} vs {}",
        2.0 * expected
    );
}

#[test]
fn moved_distance_never_passes_zero() {
    assert_eq!(moved_distance(10.0, 2.0), 8.0);
    assert_eq!(moved_distance(1.0, 3.0), 0.0);
    assert_eq!(moved_distance(-10.0, 2.0), -8.0);
    assert_eq!(moved_distance(-1.0, 3.0), 0.0);
    assert_eq!(moved_distance(0.0, 0.7), 0.0);
    assert_eq!(moved_distance(0.1 + 0.2, 0.0), 0.1 + 0.2);
}

#[test]
fn odometry_model_of_the_full_set_matches_the_closed_form() {
    let m = ErrorModel::paper(2.0, 0.25).odometry_model(0.1);
    let d = mdl_core::pose_fit::OdometryModel::default();
    // The defaults are the closed forms (a half-normal of σ = 0.4 and a gaussian of sd 0.2,
    // both truncated to [0, 1]); 65,536 draws come within 1 %.
    assert!(
        (m.loss_mean - d.loss_mean).abs() < 0.01 * d.loss_mean,
        "{m:?}"
    );
    assert!((m.loss_sd - d.loss_sd).abs() < 0.01 * d.loss_sd, "{m:?}");
    assert!(
        (m.rotation_sd - d.rotation_sd).abs() < 0.01 * d.rotation_sd,
        "{m:?}"
    );
    assert_eq!((m.move_loss_fixed, m.move_loss_per_distance), (2.0, 0.25));
    assert_eq!(m.range_sd, d.range_sd);
    let none = ErrorModel::none().odometry_model(0.1);
    assert_eq!((none.rotation_sd, none.move_loss_fixed), (0.0, 0.0));
}

#[test]
fn zero_model_gives_exact_zeros() {
    let model = ErrorModel::none();
    let mut r = rng(Stream::Move);
    for i in 0..10_000 {
        let d = i as f64 * 0.37 - 100.0;
        assert_eq!(model.sonar_error(&mut r).to_bits(), 0);
        assert_eq!(model.laser_error(&mut r).to_bits(), 0);
        assert_eq!(model.rotation_error(&mut r).to_bits(), 0);
        let loss = model.movement_loss(&mut r, d, 2.0);
        assert_eq!(loss.to_bits(), 0);
        assert_eq!(moved_distance(d, loss).to_bits(), d.to_bits());
    }
}

#[test]
fn draw_count_does_not_depend_on_magnitudes() {
    let models = [
        ErrorModel::none(),
        ErrorModel::paper(2.0, 0.2),
        ErrorModel::paper(0.0, 0.2),
    ];
    let mut ends = Vec::new();
    for model in &models {
        let mut r = rng(Stream::Program);
        for _ in 0..1000 {
            model.sonar_error(&mut r);
            model.laser_error(&mut r);
            model.rotation_error(&mut r);
            model.movement_loss(&mut r, 5.0, 1.0);
        }
        ends.push(r.next_u64());
    }
    assert!(ends.windows(2).all(|w| w[0] == w[1]), "{ends:?}");
}

fn message(model: &ErrorModel) -> String {
    model.validate().unwrap_err().to_string()
}

#[test]
fn validation_names_field_and_value() {
    assert!(ErrorModel::none().validate().is_ok());
    assert!(ErrorModel::paper(2.0, 0.2).validate().is_ok());

    let mut m = ErrorModel::paper(2.0, 0.2);
    m.movement_error = -0.1;
    assert_eq!(
        message(&m),
        "movement_error is -0.1: must be a finite number in [0, 1000]"
    );
    let mut m = ErrorModel::none();
    m.position_error = f64::NAN;
    assert!(message(&m).starts_with("position_error is NaN"));
    let mut m = ErrorModel::none();
    m.rotation_error_deg = f64::INFINITY;
    assert!(message(&m).starts_with("rotation_error_deg is inf"));

    for (base, prefix) in [
        (
            BaseDistribution::Gaussian { mean: 0.5, sd: 0.0 },
            "base.sd is 0",
        ),
        (
            BaseDistribution::Gaussian { mean: 0.5, sd: 3.0 },
            "base.sd is 3",
        ),
        (
            BaseDistribution::Gaussian { mean: 1.0, sd: 0.2 },
            "base.mean is 1",
        ),
        (
            BaseDistribution::Gaussian { mean: 0.0, sd: 0.2 },
            "base.mean is 0",
        ),
        (
            BaseDistribution::Exponential { rate: 0.0 },
            "base.rate is 0",
        ),
        (
            BaseDistribution::Exponential { rate: -2.0 },
            "base.rate is -2",
        ),
    ] {
        let m = ErrorModel {
            base,
            ..ErrorModel::none()
        };
        let msg = message(&m);
        assert!(msg.starts_with(prefix), "{msg}");
    }
}

#[test]
fn serde_defaults_and_unknown_fields() {
    let m: ErrorModel = toml::from_str("").unwrap();
    assert_eq!(m, ErrorModel::none());
    let m: ErrorModel =
        toml::from_str("position_error = 2.0\nrotation_error_deg = 2.0\nmovement_error = 0.2\n")
            .unwrap();
    assert_eq!(m, ErrorModel::paper(2.0, 0.2));
    let m: ErrorModel = toml::from_str("[base]\nkind = \"gaussian\"\n").unwrap();
    assert_eq!(m.base, BaseDistribution::default());
    let m: ErrorModel = toml::from_str("[base]\nkind = \"exponential\"\nrate = 3.0\n").unwrap();
    assert_eq!(m.base, BaseDistribution::Exponential { rate: 3.0 });
    let m: ErrorModel = toml::from_str("base = { kind = \"uniform\" }\n").unwrap();
    assert_eq!(m.base, BaseDistribution::Uniform);

    let e = toml::from_str::<ErrorModel>("movement_eror = 0.2\n").unwrap_err();
    assert!(e.to_string().contains("movement_eror"), "{e}");
    let e = toml::from_str::<ErrorModel>("[base]\nkind = \"gaussian\"\nsigma = 0.2\n").unwrap_err();
    assert!(e.to_string().contains("sigma"), "{e}");
    let e = toml::from_str::<ErrorModel>("[base]\nkind = \"cauchy\"\n").unwrap_err();
    assert!(e.to_string().contains("cauchy"), "{e}");

    let round: ErrorModel =
        toml::from_str(&toml::to_string(&ErrorModel::paper(2.0, 0.2)).unwrap()).unwrap();
    assert_eq!(round, ErrorModel::paper(2.0, 0.2));
}
