//! End to end: `mdlsim paint-example` writes its pictures, the correction it shows improves the map
//! at every drift scale, and bad arguments fail with one clear line.

mod common;

use common::mdlsim;

/// The (raw, corrected) pair printed on the line starting with `label`.
fn row(stdout: &str, label: &str) -> (f64, f64) {
    let line = stdout
        .lines()
        .find(|l| l.starts_with(label))
        .unwrap_or_else(|| panic!("no `{label}` line in:\n{stdout}"));
    let v: Vec<f64> = line
        .split_whitespace()
        .rev()
        .take(2)
        .map(|s| s.parse().unwrap())
        .collect();
    (v[1], v[0])
}

#[test]
fn writes_pictures_and_the_correction_helps_at_every_drift() {
    let dir = std::env::temp_dir().join(format!("mdlsim-paint-example-{}", std::process::id()));
    for drift in ["0.5", "1", "2", "3"] {
        for tdt in ["linear", "scaled-stepped"] {
            let out = mdlsim(&[
                "paint-example",
                "--out",
                dir.to_str().unwrap(),
                "--drift",
                drift,
                "--tdt",
                tdt,
            ]);
            let stdout = String::from_utf8_lossy(&out.stdout);
            assert!(
                out.status.success(),
                "{stdout}\n{}",
                String::from_utf8_lossy(&out.stderr)
            );
            let (cov_raw, cov_cor) = row(&stdout, "coverage Cov");
            let (d_raw, d_cor) = row(&stdout, "mean obstacle-to-truth");
            assert!(
                cov_cor < cov_raw,
                "drift {drift} {tdt}: Cov {cov_raw} -> {cov_cor}"
            );
            assert!(
                d_cor < d_raw,
                "drift {drift} {tdt}: distance {d_raw} -> {d_cor}"
            );
        }
    }
    for name in ["raw.png", "corrected.png", "overlay.png"] {
        let file = std::fs::File::open(dir.join(name)).unwrap();
        let reader = png::Decoder::new(std::io::BufReader::new(file))
            .read_info()
            .unwrap();
        let info = reader.info();
        assert!(
            info.width >= 200 && info.height >= 200,
            "{name}: {}x{}",
            info.width,
            info.height
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_arguments_fail_with_a_clear_line() {
    for (args, needle) in [
        (vec!["paint-example", "--drift", "NaN"], "--drift"),
        (vec!["paint-example", "--drift=-1"], "--drift"),
        (vec!["paint-example", "--cells", "0"], "0 x 0"),
        (vec!["paint-example", "--tdt", "cubic"], "cubic"),
        (vec!["no-such-command"], "no-such-command"),
    ] {
        let out = mdlsim(&args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{args:?} succeeded");
        assert!(stderr.contains(needle), "{args:?}: {stderr}");
        assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
    }
}
