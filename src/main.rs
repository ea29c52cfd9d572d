//! `mdlsim`, the command line: thin wiring of argument parsing, reports and pictures over the
//! library crates. Nothing here is needed to use the library.

mod paint_example;
mod render;

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{bail, Context, Result};
use clap::{Parser, Subcommand};
use mdl_core::metrics::MapMetrics;
use mdl_core::paint::{PaintMode, Painter};
use mdl_core::tdt::{Tdt, TdtKind};
use mdl_core::{GridSpec, LocalMap, RobotSpec};

#[derive(Parser)]
#[command(
    name = "mdlsim",
    version,
    about = "Cooperative multi-robot mapping with after-the-fact map correction"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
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
        /// TDT used for the correction: linear, linear-positions, stepped, scaled-stepped, log.
        #[arg(long, default_value = "linear")]
        tdt: String,
    },
}

fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::PaintExample {
            out,
            drift,
            cells,
            tdt,
        } => paint_example_command(out, drift, cells, &tdt),
    }
}

fn paint_example_command(out: PathBuf, drift: f64, cells: u32, tdt: &str) -> Result<()> {
    if !(drift.is_finite() && drift >= 0.0) {
        bail!("--drift must be a finite number >= 0, got {drift}");
    }
    let engine = TdtKind::from_name(tdt).context("--tdt")?;
    let grid = GridSpec::square(100.0, cells).context("--cells")?;
    let robot = RobotSpec::paper_robot();
    let painter = Painter::new(&robot)?;
    let truth = paint_example::truth(grid);
    let log =
        paint_example::corrected_journey(&robot, paint_example::Drift::scaled(drift), &engine);

    let mut raw = LocalMap::new(grid)?;
    let mut corrected = LocalMap::new(grid)?;
    painter.paint_log(&log, PaintMode::Raw, &mut raw);
    painter.paint_log(&log, PaintMode::Corrected, &mut corrected);
    let m_raw = MapMetrics::compute(raw.view(), &truth)?;
    let m_cor = MapMetrics::compute(corrected.view(), &truth)?;

    std::fs::create_dir_all(&out).with_context(|| format!("cannot create {}", out.display()))?;
    let k = (400 / cells as usize).max(1);
    let raw_pic = render::map_picture(raw.view()).scaled(k);
    let cor_pic = render::map_picture(corrected.view()).scaled(k);
    raw_pic.write_png(&out.join("raw.png"))?;
    cor_pic.write_png(&out.join("corrected.png"))?;
    let overlay = render::Picture::side_by_side(
        &[
            render::overlay_picture(raw.view(), &truth).scaled(k),
            render::overlay_picture(corrected.view(), &truth).scaled(k),
        ],
        8,
    );
    overlay.write_png(&out.join("overlay.png"))?;

    let fix = log
        .applied_fixes()
        .last()
        .expect("the journey ends with a fix");
    println!(
        "rectangle journey of §4.9: {} statements, drift x{drift}, {cells}x{cells} map, TDT {}",
        log.len(),
        engine.name()
    );
    println!(
        "detected error at the fix: dx {:+.3}, dy {:+.3}",
        fix.delta.dx, fix.delta.dy
    );
    let opt = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.4}"));
    println!("{:<34} {:>12} {:>12}", "metric", "raw", "corrected");
    println!(
        "{:<34} {:>12.1} {:>12.1}",
        "coverage Cov (Eq. 36, lower=better)", m_raw.paper_coverage, m_cor.paper_coverage
    );
    println!(
        "{:<34} {:>12} {:>12}",
        "known-cell accuracy",
        opt(m_raw.known_accuracy),
        opt(m_cor.known_accuracy)
    );
    println!(
        "{:<34} {:>12} {:>12}",
        "occupied IoU",
        opt(m_raw.occupied_iou),
        opt(m_cor.occupied_iou)
    );
    println!(
        "{:<34} {:>12} {:>12}",
        "mean obstacle-to-truth distance",
        opt(m_raw.mean_obstacle_distance),
        opt(m_cor.mean_obstacle_distance)
    );
    println!(
        "wrote {}, {} and {}",
        out.join("raw.png").display(),
        out.join("corrected.png").display(),
        out.join("overlay.png").display()
    );
    Ok(())
}
