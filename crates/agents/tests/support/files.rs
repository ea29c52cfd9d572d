//! Finding the shipped scenario files (included by the tests that read them).

use std::path::{Path, PathBuf};

/// The folder of grid files (`mdlsim sweep --grid`) among the scenarios.
pub const GRIDS: &str = "grids";

/// Every `.toml` file under `dir`, recursively, sorted, but for the grid files (in a `grids`
/// folder): the scenario files.
pub fn toml_files(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d).unwrap_or_else(|e| panic!("{}: {e}", d.display())) {
            let path = entry.unwrap().path();
            if path.is_dir() {
                if path.file_name().is_some_and(|n| n != GRIDS) {
                    stack.push(path);
                }
            } else if path.extension().is_some_and(|x| x == "toml") {
                out.push(path);
            }
        }
    }
    out.sort();
    out
}
