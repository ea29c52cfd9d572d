//! Helpers the CLI's end-to-end tests share: running the binary, a fresh scratch folder, a
//! recording, and the potato mission run in-process. Each test binary uses some of them.
#![allow(dead_code)]

use std::path::PathBuf;
use std::process::{Command, Output};
use std::sync::atomic::{AtomicUsize, Ordering};

/// `mdlsim ARGS`, its output captured.
pub fn mdlsim(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_mdlsim"))
        .args(args)
        .output()
        .expect("mdlsim runs")
}

/// An empty scratch folder of this test process, named `name`.
pub fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("mdlsim-cli-{name}-{}", std::process::id()));
    std::fs::remove_dir_all(&dir).ok();
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The bytes `mdlsim run ARGS --record FILE` writes (the run must succeed); each call records to
/// a file of its own, as tests run at once.
pub fn record(args: &[&str]) -> Vec<u8> {
    static NEXT: AtomicUsize = AtomicUsize::new(0);
    let dir = std::env::temp_dir().join(format!("mdlsim-record-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(format!("{}.mcap", NEXT.fetch_add(1, Ordering::Relaxed)));
    let out = Command::new(env!("CARGO_BIN_EXE_mdlsim"))
        .arg("run")
        .args(args)
        .arg("--record")
        .arg(&path)
        .output()
        .expect("mdlsim runs");
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let bytes = std::fs::read(&path).unwrap();
    let _ = std::fs::remove_file(&path);
    bytes
}

/// The dissertation's potato (experiment one), run in-process.
pub fn potato() -> mdl_agents::MissionResult {
    let text = include_str!("../../scenarios/paper/exp1-potato.toml");
    mdl_agents::run(&mdl_agents::Scenario::from_toml_str(text).unwrap()).unwrap()
}
