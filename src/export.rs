//! `mdlsim export`: one map of a mission as a ROS map_server map (binary PGM plus its YAML, written
//! by `mdl_report::ros_map`) and as PNG.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use clap::ValueEnum;
use mdl_core::GridSpec;

use crate::render;

/// Which map to export.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum MapKind {
    /// The robot's corrected local map.
    Local,
    /// The robot's raw (uncorrected) local map.
    LocalRaw,
    /// The robot's fused global map.
    Global,
    /// The robot's global map against the truth: agreement, disagreement, unknown.
    Coverage,
}

impl MapKind {
    pub fn name(self) -> &'static str {
        match self {
            MapKind::Local => "local",
            MapKind::LocalRaw => "local-raw",
            MapKind::Global => "global",
            MapKind::Coverage => "coverage",
        }
    }
}

/// Writes `<stem>.pgm`, `<stem>.yaml` and `<stem>.png` into `dir`; returns their paths.
pub fn write_map(
    dir: &Path,
    stem: &str,
    spec: &GridSpec,
    cells: &[u8],
    picture: &render::Picture,
) -> Result<[PathBuf; 3]> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let [pgm, yaml] = mdl_report::ros_map::write_ros_map(dir, stem, spec, cells)?;
    let png = dir.join(format!("{stem}.png"));
    picture.write_png(&png)?;
    Ok([pgm, yaml, png])
}
