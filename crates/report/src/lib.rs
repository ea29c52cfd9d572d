//! What a finished sweep becomes: the tables printed beside the dissertation's, the result files
//! (`runs.csv`, `runs.json`, `tables.txt`), the SVG figures, missions' maps as ROS map_server
//! maps ([`ros_map`]) and a mission's JSON summary ([`summary`]).
//!
//! It owns the formats of those files, so that every front end that runs a sweep — the `mdlsim`
//! CLI, the Python module's local and Ray backends — writes them byte for byte alike from the same
//! rows. It depends on `mdl-agents` for the rows (and nothing above it); it never runs a mission,
//! draws a progress bar or parses arguments: the rows come in finished and in job order.

#![warn(missing_docs)]

mod files;
mod plots;
pub mod ros_map;
pub mod summary;
mod tables;

use std::path::Path;

use anyhow::Result;
use mdl_agents::sweep::{GridFile, GridRow, RunRow};

pub use files::{write_grid_outputs, write_outputs};
pub use plots::write_plots;
pub use tables::{grid_report, report};

/// Writes everything the dissertation's sweep leaves in `dir` (the result files and the figures)
/// and returns the tables, for printing.
pub fn write_sweep(dir: &Path, rows: &[RunRow], seeds: u64) -> Result<String> {
    let tables = report(rows, seeds);
    write_outputs(dir, rows, &tables)?;
    write_plots(dir, rows, seeds)?;
    Ok(tables)
}

/// Writes everything a grid sweep leaves in `dir` and returns its table, for printing.
pub fn write_grid(dir: &Path, grid: &GridFile, rows: &[GridRow], seeds: u64) -> Result<String> {
    let tables = grid_report(grid, rows, seeds);
    write_grid_outputs(dir, grid, rows, &tables)?;
    Ok(tables)
}
