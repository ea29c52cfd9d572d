//! The command line's grammar: its subcommands and options, as clap parses them (what `--help`
//! prints).

use std::path::PathBuf;

use clap::{Parser, Subcommand};

use crate::export;

#[derive(Parser)]
#[command(
    name = "mdlsim",
    version,
    about = "Cooperative multi-robot mapping with after-the-fact map correction"
)]
pub(crate) struct Cli {
    #[command(subcommand)]
    pub(crate) command: Command,
}

#[derive(Subcommand)]
pub(crate) enum Command {
    /// Reproduce the dissertation's experiments (Tables 9–13) on the built-in scenarios and print
    /// our numbers beside its own; write every run as CSV and JSON.
    Sweep {
        /// Seeds per cell (0..N); default 30, or the grid file's `seeds`.
        #[arg(long)]
        seeds: Option<u64>,
        /// Worker threads (default: every core). The numbers do not depend on it.
        #[arg(long)]
        threads: Option<usize>,
        /// Run a user-defined grid instead: a TOML file naming a base scenario, seeds, axes of
        /// scenario keys and values, and TDTs (see docs/cli.md). No plots are written for a grid.
        #[arg(long, value_name = "FILE.toml")]
        grid: Option<PathBuf>,
        /// Directory for runs.csv, runs.json, tables.txt and the SVG plots (fig37–39, fig52–53).
        #[arg(long, default_value = "out/sweep")]
        out: PathBuf,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
        /// Override a scenario key (dotted TOML path, e.g. `radio.loss=0.1`) in every built-in
        /// scenario before it runs; repeatable. The runs.csv columns keep the cell's nominal
        /// settings.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
    },
    /// Run one mission from a shipped preset or a scenario file and print its summary.
    Run {
        /// A preset name (see `mdlsim presets`) or a path to a scenario TOML file.
        scenario: String,
        /// Override the scenario's seed.
        #[arg(long)]
        seed: Option<u64>,
        /// Print the result's summary as one JSON object.
        #[arg(long)]
        json: bool,
        /// Override a scenario key by its dotted TOML path, e.g. `errors.movement_error=0.2`,
        /// `robots.0.start.x=12`, `waypoints.origin=[50,8]`; repeatable, applied in order.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// Write PNGs of the truth, every robot's raw and corrected local map, robot 0's global
        /// map and its coverage map into this directory.
        #[arg(long, value_name = "DIR")]
        png: Option<PathBuf>,
        /// Write the mission as an MCAP recording (JSON channels: every robot's statements,
        /// perceived poses, fixes, final true pose and map snapshots as foxglove.Grid; the truth;
        /// the radio counters). Log time is the mission's simulated time.
        #[arg(long, value_name = "FILE.mcap")]
        record: Option<PathBuf>,
    },
    /// Run one mission and write one of its maps as a ROS map_server map (PGM + YAML) and as PNG.
    Export {
        /// A preset name (see `mdlsim presets`) or a path to a scenario TOML file.
        scenario: String,
        /// Which map: the corrected local map, the raw local map, the fused global map, or the
        /// global map's agreement with the truth.
        #[arg(long, value_enum)]
        map: export::MapKind,
        /// Whose map (robots are numbered from 0).
        #[arg(long, default_value_t = 0)]
        robot: usize,
        /// Directory for MAP-ROBOT.pgm, .yaml and .png, one set per map (created if missing).
        #[arg(long, default_value = "out/export")]
        out: PathBuf,
        /// Override a scenario key by its dotted TOML path; repeatable (as for `run`).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
    },
    /// List the shipped scenario presets.
    Presets,
    /// Replay the rectangle journey of §4.9 with a known drift; write the raw map, the corrected
    /// map and both over the truth as PNG, and print how much the correction helped.
    PaintExample {
        /// Directory the pictures are written to (created if missing).
        #[arg(long, default_value = "out/paint-example")]
        out: PathBuf,
        /// Scale of the built-in drift (1 = default: 12 % slip along the bottom leg, 1–2 % on two others, one corner turned 1° too far).
        #[arg(long, default_value_t = 1.0)]
        drift: f64,
        /// Map cells per side of the 100 × 100 world.
        #[arg(long, default_value_t = 200)]
        cells: u32,
        /// TDT used for the correction: linear, linear-positions, stepped, scaled-stepped, log,
        /// traction.
        #[arg(long, default_value = "linear")]
        tdt: String,
    },
}
