//! What the viewer's test files share: reading what the side panel shows, and the CLI binary the
//! recordings come from. Each test binary uses some of them.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

use serde_json::Value;

use egui_kittest::kittest::{NodeT as _, Queryable};
use egui_kittest::Harness;
use mdl_viewer::ViewerApp;

/// The side panel's line for robot `i` ("robot i: Cov …, known … cells, … agree, position error
/// …").
pub fn shown(h: &Harness<'static, ViewerApp>, i: usize) -> String {
    let prefix = format!("robot {i}: Cov ");
    h.query_by_label_contains(&prefix)
        .and_then(|n| {
            let n = n.accesskit_node();
            n.label().or_else(|| n.value())
        })
        .unwrap_or_else(|| panic!("no coverage line for robot {i} on screen"))
}

/// The `mdlsim` binary of this workspace, built by cargo for this test's profile (once per test
/// process; cargo rebuilds only what changed).
pub fn mdlsim() -> &'static Path {
    static BIN: OnceLock<PathBuf> = OnceLock::new();
    BIN.get_or_init(|| {
        let mut cargo = Command::new(env!("CARGO"));
        cargo
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .args(["build", "-p", "mdlsim", "--bin", "mdlsim"])
            .arg("--message-format=json-render-diagnostics");
        if !cfg!(debug_assertions) {
            cargo.arg("--release");
        }
        let out = cargo.output().expect("cargo runs");
        assert!(
            out.status.success(),
            "cargo could not build mdlsim:\n{}",
            String::from_utf8_lossy(&out.stderr)
        );
        String::from_utf8_lossy(&out.stdout)
            .lines()
            .filter_map(|line| serde_json::from_str::<Value>(line).ok())
            .filter(|m| m["reason"] == "compiler-artifact" && m["target"]["name"] == "mdlsim")
            .find_map(|m| m["executable"].as_str().map(PathBuf::from))
            .expect("cargo names the mdlsim executable it built")
    })
}
