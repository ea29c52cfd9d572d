//! Runs the `replay` binary as a child process, so that a panic, an abort at the memory cap or a
//! hang in one input is reported with its input instead of taking the test process down.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

/// How long one replay may take before it counts as a hang. A hang cannot fail a test any other
/// way; the limit is not a performance requirement: it is six times the fuzzer's per-input limit
/// of 10 s, and thousands of times what any of these inputs takes when it does not hang
/// (milliseconds).
pub const HANG_LIMIT: Duration = Duration::from_secs(60);

pub fn crate_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Runs `replay args…`; `Err` tells how it ended and the end of what it printed.
pub fn replay(args: &[&str]) -> Result<String, String> {
    // Tests run on several threads: each call gets files of its own.
    static CALLS: AtomicUsize = AtomicUsize::new(0);
    let call = CALLS.fetch_add(1, Ordering::Relaxed);
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"));
    let name = format!("replay-{}-{call}", std::process::id());
    let out_path = dir.join(format!("{name}.out"));
    let err_path = dir.join(format!("{name}.err"));
    let mut child = Command::new(env!("CARGO_BIN_EXE_replay"))
        .args(args)
        .env("RUST_BACKTRACE", "0")
        .stdin(Stdio::null())
        .stdout(std::fs::File::create(&out_path).expect("create stdout file"))
        .stderr(std::fs::File::create(&err_path).expect("create stderr file"))
        .spawn()
        .expect("run the replay binary");
    let start = Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().expect("wait for the replay") {
            break Some(status);
        }
        if start.elapsed() > HANG_LIMIT {
            let _ = child.kill();
            let _ = child.wait();
            break None;
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    let out = std::fs::read_to_string(&out_path).unwrap_or_default();
    let err = std::fs::read_to_string(&err_path).unwrap_or_default();
    let _ = std::fs::remove_file(&out_path);
    let _ = std::fs::remove_file(&err_path);
    let why = reason(&err);
    match status {
        Some(s) if s.success() => Ok(out),
        Some(s) => Err(format!("{s}\n{why}")),
        None => Err(format!(
            "hung: still running after {} s\n{why}",
            HANG_LIMIT.as_secs()
        )),
    }
}

/// The lines of `stderr` that say what went wrong: from the panic or allocation failure message
/// up to the backtrace, or the last few lines when there is neither.
fn reason(stderr: &str) -> String {
    let lines: Vec<&str> = stderr.lines().collect();
    let start = lines
        .iter()
        .position(|l| l.contains("panicked at") || l.starts_with("memory allocation of"));
    let picked: Vec<&str> = match start {
        Some(i) => lines[i..]
            .iter()
            .take_while(|l| !l.starts_with("stack backtrace:") && !l.starts_with("note: "))
            .take(8)
            .copied()
            .collect(),
        None => lines[lines.len().saturating_sub(8)..].to_vec(),
    };
    picked.join("\n")
}
