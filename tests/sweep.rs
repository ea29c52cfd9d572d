//! End to end: the sweep gives byte-identical outputs whatever the thread count, `run` runs presets
//! and files, and bad arguments fail with one clear line.

use std::process::Command;

fn mdlsim(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_mdlsim"))
        .args(args)
        .output()
        .expect("mdlsim runs")
}

#[test]
fn sweep_outputs_do_not_depend_on_the_thread_count() {
    let base = std::env::temp_dir().join(format!("mdlsim-sweep-{}", std::process::id()));
    let mut outputs = Vec::new();
    for threads in ["1", "2"] {
        let dir = base.join(threads);
        let out = mdlsim(&[
            "sweep",
            "--seeds",
            "2",
            "--threads",
            threads,
            "--quiet",
            "--out",
            dir.to_str().unwrap(),
        ]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let stdout = String::from_utf8_lossy(&out.stdout).to_string();
        assert!(
            stdout.contains("Table 9") && stdout.contains("Table 13"),
            "{stdout}"
        );
        let csv = std::fs::read(dir.join("runs.csv")).unwrap();
        let json = std::fs::read(dir.join("runs.json")).unwrap();
        // 40 cells × 2 seeds × 3 TDTs, plus the header.
        assert_eq!(
            String::from_utf8_lossy(&csv).lines().count(),
            1 + 40 * 2 * 3
        );
        outputs.push((csv, json));
    }
    assert!(
        outputs[0] == outputs[1],
        "runs differ between 1 and 2 threads"
    );
    std::fs::remove_dir_all(&base).ok();
}

#[test]
fn run_prints_a_summary_and_json() {
    let out = mdlsim(&["run", "exp1-potato", "--seed", "3", "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["seed"], 3);
    assert_eq!(v["end"], "completed");
    assert!(v["robots"][0]["coverage_gain"].as_f64().unwrap() > 0.0);
    let file = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenarios/paper/exp2-2robots-full.toml"
    );
    let out = mdlsim(&["run", file]);
    assert!(out.status.success());
    assert!(String::from_utf8_lossy(&out.stdout).contains("experiment two"));
}

#[test]
fn bad_run_and_sweep_arguments_fail_with_one_clear_line() {
    for (args, needle) in [
        (vec!["run", "no-such-preset"], "no-such-preset"),
        (vec!["sweep", "--seeds", "0"], "--seeds"),
        (vec!["sweep", "--threads", "0"], "--threads"),
    ] {
        let out = mdlsim(&args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{args:?}");
        assert!(stderr.contains(needle), "{args:?}: {stderr}");
        assert!(!stderr.contains("panicked"), "{stderr}");
    }
}
