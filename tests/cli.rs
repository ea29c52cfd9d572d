//! End to end: `--set` overrides on `run`, `run --png` pictures, one-line errors for every kind
//! of bad input (each part said once), output paths checked before the mission, a closed or full
//! stdout or stderr, and the whole u64 range of seeds.

mod common;

use common::{mdlsim, temp_dir};

use std::path::Path;
use std::process::Command;

fn run_json(args: &[&str]) -> serde_json::Value {
    let out = mdlsim(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

/// Fails with exit code != 0 and one line on stderr containing every needle, no panic.
fn fails_with(args: &[&str], needles: &[&str]) -> String {
    let out = mdlsim(args);
    let stderr = String::from_utf8_lossy(&out.stderr).to_string();
    assert!(!out.status.success(), "{args:?} succeeded");
    for n in needles {
        assert!(stderr.contains(n), "{args:?}: no `{n}` in {stderr}");
    }
    assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
    assert_eq!(stderr.trim().lines().count(), 1, "{args:?}: {stderr}");
    stderr
}

#[test]
fn set_seed_changes_the_seed_and_the_results() {
    let a = run_json(&["run", "exp1-potato", "--json"]);
    let b = run_json(&["run", "exp1-potato", "--json", "--set", "seed=5"]);
    assert_eq!(a["seed"], 0);
    assert_eq!(b["seed"], 5);
    assert_ne!(a["robots"][0]["raw"], b["robots"][0]["raw"]);
    let c = run_json(&[
        "run",
        "exp1-potato",
        "--json",
        "--set",
        "tdt=stepped",
        "--set",
        "errors.movement_error=0.15",
    ]);
    assert_eq!(c["tdt"], "stepped");
    assert_ne!(a["robots"][0]["raw"], c["robots"][0]["raw"]);
}

#[test]
fn bad_overrides_fail_naming_the_argument() {
    fails_with(
        &["run", "exp1-potato", "--set", "errors.nope=1"],
        &["--set `errors.nope=1`", "nope", "did you mean"],
    );
    fails_with(
        &["run", "exp1-potato", "--set", "robots.0.start.x=500"],
        &["robots.0.start.x=500", "robots[0]"],
    );
    fails_with(
        &["run", "exp1-potato", "--set", "tdt=cubic"],
        &["tdt=cubic", "cubic"],
    );
    fails_with(&["run", "exp1-potato", "--set", "seed"], &["key=value"]);
    fails_with(
        &["sweep", "--seeds", "1", "--quiet", "--set", "radio.nope=1"],
        &["radio.nope=1", "nope"],
    );
    fails_with(
        &[
            "export",
            "exp1-potato",
            "--map",
            "local",
            "--set",
            "robots.3.start.x=5",
        ],
        &["robots.3.start.x=5", "index 3"],
    );
}

#[test]
fn bad_commands_and_files_fail_with_one_line() {
    fails_with(&["no-such-command"], &["no-such-command"]);
    fails_with(
        &["run", "no-such-preset"],
        &["no-such-preset", "exp1-potato"],
    );
    fails_with(&["run"], &["<SCENARIO>"]);
    fails_with(&["run", "exp1-potato", "--seed", "x"], &["--seed"]);
    let dir = std::env::temp_dir().join(format!("mdlsim-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.toml");
    std::fs::write(&bad, "seed = 1\n").unwrap();
    let out = mdlsim(&["run", bad.to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(stderr.contains("bad.toml"), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    // A directory exists but is not a readable file.
    fails_with(
        &["run", dir.to_str().unwrap()],
        &["cannot read scenario file"],
    );
    std::fs::remove_dir_all(&dir).ok();
}

fn decode(path: &Path) -> (u32, u32, Vec<u8>) {
    let file = std::fs::File::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut reader = png::Decoder::new(std::io::BufReader::new(file))
        .read_info()
        .unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    buf.truncate(info.buffer_size());
    assert_eq!(info.color_type, png::ColorType::Rgb);
    (info.width, info.height, buf)
}

#[test]
fn run_png_writes_every_picture_and_a_clean_run_covers_dark() {
    let dir = std::env::temp_dir().join(format!("mdlsim-cli-png-{}", std::process::id()));
    let out = mdlsim(&[
        "run",
        "exp2-2robots-full",
        "--set",
        "errors.position_error=0",
        "--set",
        "errors.rotation_error_deg=0",
        "--set",
        "errors.movement_error=0",
        "--json",
        "--png",
        dir.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    // 100 × 100 cells at 4 pixels per cell.
    for name in [
        "truth.png",
        "robot0-raw.png",
        "robot0-corrected.png",
        "robot1-raw.png",
        "robot1-corrected.png",
        "robot0-global.png",
        "coverage.png",
    ] {
        let (w, h, _) = decode(&dir.join(name));
        assert_eq!((w, h), (400, 400), "{name}");
    }
    let (_, _, px) = decode(&dir.join("coverage.png"));
    let (mut agree, mut disagree) = (0usize, 0usize);
    for p in px.chunks(3) {
        match p {
            [0, 0, 0] => agree += 1,
            [144, 238, 144] => disagree += 1,
            _ => {}
        }
    }
    let known = (agree + disagree) as f64;
    assert!(
        known > 0.5 * (400.0 * 400.0),
        "the team knows {known} pixels"
    );
    // Mostly dark: agreement (black) and unknown (dark grey) dominate.
    assert!(
        (disagree as f64) < 0.25 * known,
        "a zero-error run disagrees with the truth on {disagree} of {known} known pixels"
    );
    // The picture's agreement is the global map's known-cell accuracy.
    let accuracy = v["robots"][0]["global"]["known_accuracy"].as_f64().unwrap();
    assert!(
        (agree as f64 / known - accuracy).abs() < 1e-9,
        "picture {} vs known_accuracy {accuracy}",
        agree as f64 / known
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// Runs mdlsim with the given stdout and stderr (whichever is not given is captured).
fn mdlsim_to(
    args: &[&str],
    stdout: Option<std::process::Stdio>,
    stderr: Option<std::process::Stdio>,
) -> std::process::Output {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_mdlsim"));
    cmd.args(args);
    if let Some(s) = stdout {
        cmd.stdout(s);
    }
    if let Some(s) = stderr {
        cmd.stderr(s);
    }
    cmd.output().expect("mdlsim runs")
}

/// The write end of a pipe whose read end is already closed: every write to it fails with
/// EPIPE, as when `| head` has read what it wanted and gone.
fn closed_pipe() -> std::process::Stdio {
    let (reader, writer) = std::io::pipe().unwrap();
    drop(reader);
    writer.into()
}

/// A device that accepts the open and refuses every write with ENOSPC.
fn dev_full() -> std::process::Stdio {
    std::fs::OpenOptions::new()
        .write(true)
        .open("/dev/full")
        .expect("/dev/full")
        .into()
}

/// Every subcommand that prints results, each as short as it can be.
fn printing_commands(dir: &Path) -> Vec<Vec<String>> {
    let d = |s: &str| dir.join(s).to_str().unwrap().to_string();
    let v = |a: &[&str]| a.iter().map(|s| s.to_string()).collect::<Vec<_>>();
    vec![
        v(&["run", "exp1-potato", "--json"]),
        v(&["run", "exp1-potato", "--png", &d("png")]),
        v(&["presets"]),
        v(&[
            "export",
            "exp1-potato",
            "--map",
            "local",
            "--out",
            &d("export"),
        ]),
        v(&["paint-example", "--cells", "50", "--out", &d("paint")]),
        v(&["sweep", "--seeds", "1", "--quiet", "--out", &d("sweep")]),
        v(&["--help"]),
        v(&["--version"]),
    ]
}

#[test]
fn a_closed_stdout_ends_every_command_quietly() {
    let dir = temp_dir("pipe");
    for args in printing_commands(&dir) {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let out = mdlsim_to(&args, Some(closed_pipe()), None);
        let stderr = String::from_utf8_lossy(&out.stderr);
        // 141 is the status a shell shows for a program SIGPIPE ended: quiet, and still a cut
        // for `set -o pipefail`.
        assert_eq!(out.status.code(), Some(141), "{args:?}: {stderr}");
        assert!(
            !stderr.contains("error") && !stderr.contains("panicked"),
            "{args:?}: {stderr}"
        );
    }
    // The sweep wrote its files before it tried to print the tables nobody read.
    assert!(dir.join("sweep/runs.csv").is_file());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_full_stdout_fails_every_command_with_one_line() {
    let dir = temp_dir("full");
    for args in printing_commands(&dir) {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let out = mdlsim_to(&args, Some(dev_full()), None);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {stderr}");
        assert_eq!(
            stderr.trim(),
            "error: writing to standard output: No space left on device (os error 28)",
            "{args:?}"
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_full_disk_under_the_recording_fails_naming_it() {
    // /dev/full opens like a file and refuses every write, as a full disk does.
    fails_with(
        &["run", "exp1-potato", "--record", "/dev/full"],
        &["cannot write /dev/full", "No space left on device"],
    );
}

#[test]
fn a_full_stderr_does_not_panic() {
    let dir = temp_dir("stderr");
    let png = dir.join("png");
    // Success with a note on stderr ("wrote pictures into …") that cannot be written.
    let out = mdlsim_to(
        &["run", "exp1-potato", "--png", png.to_str().unwrap()],
        None,
        Some(dev_full()),
    );
    assert_eq!(out.status.code(), Some(0));
    assert!(png.join("truth.png").is_file());
    // A failure whose message cannot be written still fails, with its own status, not a panic's.
    let out = mdlsim_to(&["run", "no-such-preset"], None, Some(dev_full()));
    assert_eq!(out.status.code(), Some(1));
    let out = mdlsim_to(&["run"], None, Some(dev_full()));
    assert_eq!(out.status.code(), Some(2));
    // The sweep's progress bar writes to stderr too.
    let out = mdlsim_to(
        &[
            "sweep",
            "--seeds",
            "1",
            "--out",
            dir.join("sweep").to_str().unwrap(),
        ],
        None,
        Some(dev_full()),
    );
    assert_eq!(out.status.code(), Some(0));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn output_paths_are_checked_before_the_mission() {
    let dir = temp_dir("paths");
    // A regular file where a directory should be: nothing can be created below it.
    let blocker = dir.join("blocker");
    std::fs::write(&blocker, "").unwrap();
    let bad = blocker.join("x");
    let bad = bad.to_str().unwrap();
    let bad_mcap = format!("{bad}/r.mcap");
    for (args, flag, path) in [
        (vec!["run", "exp1-potato", "--png", bad], "--png", bad),
        (
            vec!["run", "exp1-potato", "--record", &bad_mcap],
            "--record",
            &bad_mcap,
        ),
        (
            vec!["export", "exp1-potato", "--map", "local", "--out", bad],
            "--out",
            bad,
        ),
        (
            vec!["sweep", "--seeds", "1", "--quiet", "--out", bad],
            "--out",
            bad,
        ),
        (vec!["paint-example", "--out", bad], "--out", bad),
    ] {
        let e = fails_with(&args, &[&format!("{flag} {path}:"), "Not a directory"]);
        assert!(!e.contains("(os error 20): "), "{e}");
    }
    // The path itself is a file, or a directory where a file should be.
    let blocker = blocker.to_str().unwrap();
    fails_with(
        &["run", "exp1-potato", "--png", blocker],
        &["--png", blocker, "is not a directory"],
    );
    let d = dir.to_str().unwrap();
    fails_with(
        &["run", "exp1-potato", "--record", d],
        &["--record", d, "Is a directory"],
    );
    // The pictures' directory was fine, the recording's was not: no mission ran, so no
    // pictures were written before the failure.
    let png = dir.join("png");
    fails_with(
        &[
            "run",
            "exp1-potato",
            "--png",
            png.to_str().unwrap(),
            "--record",
            &bad_mcap,
        ],
        &["--record", &bad_mcap],
    );
    assert!(!png.join("truth.png").exists());
    // A good recording path is probed without leaving a file behind when the run fails later,
    // and an existing file is not truncated by the probe.
    let existing = dir.join("old.mcap");
    std::fs::write(&existing, "old").unwrap();
    fails_with(
        &[
            "run",
            "exp1-potato",
            "--record",
            existing.to_str().unwrap(),
            "--set",
            "radio.loss=2",
        ],
        &["radio.loss"],
    );
    assert_eq!(std::fs::read_to_string(&existing).unwrap(), "old");
    std::fs::remove_dir_all(&dir).ok();
}

/// The paper's potato scenario with `from` replaced by `to` (which must occur once).
fn potato_with(dir: &Path, name: &str, from: &str, to: &str) -> String {
    let text = include_str!("../scenarios/paper/exp1-potato.toml");
    assert_eq!(text.matches(from).count(), 1, "{from}");
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, text.replacen(from, to, 1)).unwrap();
    path.to_str().unwrap().to_string()
}

#[test]
fn validation_errors_say_each_part_once() {
    let dir = temp_dir("twice");
    // (file edit, the message's own words, which must appear exactly once)
    for (from, to, words) in [
        (
            "wall_thickness = 1.0",
            "wall_thickness = -1.0",
            "must be in [0, 50)",
        ),
        ("loss = 0.0", "loss = 2.0", "must be a probability"),
        (
            "position_error = 2.0",
            "position_error = -1.0",
            "must be a finite number in [0, 1e6]",
        ),
        ("sd = 0.2", "sd = -1.0", "must be > 0 and <= 1"),
        (
            "radius = 18.0",
            "radius = -1.0",
            "must be a finite number in (0, 1e6]",
        ),
        ("dent = 0.3", "dent = 5.0", "must be in [0, 0.6)"),
        (
            "\nrange = 30.0",
            "\nrange = 0.0",
            "must be a finite number in (0, 1e6]",
        ),
        (
            "speed = 1.0",
            "speed = -1.0",
            "must be a finite number in (0, 1e6]",
        ),
        (
            "placed = [[50.0, 80.0]]",
            "placed = [[500.0, 80.0]]",
            "must lie in free space",
        ),
        (
            "x = 50.0\ny = 15.0",
            "x = 500.0\ny = 15.0",
            "overlaps a wall or obstacle",
        ),
    ] {
        let file = potato_with(&dir, "bad", from, to);
        let e = fails_with(&["run", &file], &[words]);
        assert_eq!(e.matches(words).count(), 1, "{to}: {e}");
    }
    // The same through `--set`.
    for (set, words) in [
        ("radio.loss=2", "must be a probability"),
        (
            "errors.position_error=-1",
            "must be a finite number in [0, 1e6]",
        ),
        ("world.wall_thickness=-1", "must be in [0, 50)"),
        ("waypoints.range=0", "must be a finite number in (0, 1e6]"),
        ("map.cells_per_unit=0", "must be a finite number > 0"),
        (
            "robots.0.body.radius=-1",
            "must be a finite number in (0, 1e6]",
        ),
    ] {
        let e = fails_with(&["run", "exp1-potato", "--set", set], &[set, words]);
        assert_eq!(e.matches(words).count(), 1, "{set}: {e}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn the_largest_seed_runs_from_a_file_and_from_seed() {
    let dir = temp_dir("seed");
    let file = potato_with(&dir, "seed", "seed = 0", "seed = 18446744073709551615");
    let a = run_json(&["run", &file, "--json"]);
    let b = run_json(&[
        "run",
        "exp1-potato",
        "--json",
        "--seed",
        "18446744073709551615",
    ]);
    assert_eq!(a["seed"].as_u64(), Some(u64::MAX));
    assert_eq!(a["robots"], b["robots"]);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn set_seed_takes_the_largest_seed() {
    let a = run_json(&[
        "run",
        "exp1-potato",
        "--json",
        "--set",
        "seed=18446744073709551615",
    ]);
    let b = run_json(&[
        "run",
        "exp1-potato",
        "--json",
        "--seed",
        "18446744073709551615",
    ]);
    assert_eq!(a["seed"].as_u64(), Some(u64::MAX));
    assert_eq!(a["robots"], b["robots"]);
    // Any override on a scenario whose seed is above i64::MAX (which the file accepts).
    let dir = temp_dir("set-seed");
    let file = potato_with(&dir, "seed", "seed = 0", "seed = 18446744073709551615");
    let c = run_json(&["run", &file, "--json", "--set", "tdt=stepped"]);
    assert_eq!(c["seed"].as_u64(), Some(u64::MAX));
    assert_eq!(c["tdt"], "stepped");
    std::fs::remove_dir_all(&dir).ok();
}
