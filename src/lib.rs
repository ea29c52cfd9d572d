//! `mdlsim`, the command line: thin wiring of argument parsing, reports and pictures over the
//! library crates. Nothing here is needed to use the library.
//!
//! It owns the CLI's grammar (`args`), its commands (`sweep`, `run`, `export`,
//! `presets`, `paint-example`), the recording writer (`run --record`), the pictures and the
//! progress bars. It depends on every library crate but the viewer and the Python module, and no
//! library crate depends on it. The binary (`src/main.rs`) only calls [`main`].

#![warn(missing_docs)]

mod args;
mod commands;
mod export;
mod output;
mod paint_example;
mod progress;
mod record;
mod render;

use std::process::ExitCode;

use anyhow::Result;
use clap::Parser;

use args::{Cli, Command};
use commands::{export_command, paint_example_command, run_command, sweep_command};
use output::outln;

/// Runs the command line on the process's arguments and says how it ended: 0 on success, 2 on a
/// usage error, 141 when the reader of its output went away, 1 on any other error (printed on
/// standard error).
pub fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => return clap_error(e),
    };
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        // The reader of our output went away (`mdlsim … | head`): nothing is wrong on our side and
        // nobody is left to tell. 141 is what a shell reports for a program ended by SIGPIPE, the
        // conventional way out of this (a pipeline under `pipefail` still sees the cut).
        Err(e)
            if e.downcast_ref::<output::StdoutError>()
                .is_some_and(output::StdoutError::is_broken_pipe) =>
        {
            ExitCode::from(141)
        }
        Err(e) => {
            output::note(&format!("error: {}", output::error_text(&e)));
            ExitCode::FAILURE
        }
    }
}

/// Help and version go to stdout as clap prints them; a usage error becomes one line (clap's
/// message and its tip, if any) on stderr, exit code 2.
fn clap_error(e: clap::Error) -> ExitCode {
    use clap::error::ErrorKind;
    if matches!(
        e.kind(),
        ErrorKind::DisplayHelp
            | ErrorKind::DisplayVersion
            | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
    ) {
        // Help or version that cannot be written to stdout is handled as any other result (a
        // broken pipe quietly, anything else as an error); the usage on a missing subcommand
        // goes to stderr, where a failure has nowhere to be reported.
        match e.print() {
            Err(err) if !e.use_stderr() => {
                let err = output::StdoutError(err);
                if err.is_broken_pipe() {
                    return ExitCode::from(141);
                }
                output::note(&format!("error: {}", output::error_text(&err.into())));
                return ExitCode::FAILURE;
            }
            _ => {}
        }
        return if e.kind() == ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand {
            ExitCode::from(2)
        } else {
            ExitCode::SUCCESS
        };
    }
    let text = e.render().to_string();
    let line = text
        .lines()
        .map(str::trim)
        .take_while(|l| !l.starts_with("Usage:") && !l.starts_with("For more information"))
        .filter(|l| !l.is_empty())
        .collect::<Vec<_>>()
        .join(" ");
    let line = line.trim_start_matches("error: ");
    output::note(&format!("error: {line} (see `mdlsim --help`)"));
    ExitCode::from(2)
}

fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Sweep {
            seeds,
            threads,
            grid,
            out,
            quiet,
            set,
        } => sweep_command(seeds, threads, grid, out, quiet, set),
        Command::Run {
            scenario,
            seed,
            json,
            set,
            png,
            record,
        } => run_command(&scenario, seed, json, &set, png, record),
        Command::Export {
            scenario,
            map,
            robot,
            out,
            set,
        } => export_command(&scenario, map, robot, &out, &set),
        Command::Presets => {
            for (name, _) in mdl_agents::PRESETS {
                outln!("{name}")?;
            }
            Ok(())
        }
        Command::PaintExample {
            out,
            drift,
            cells,
            tdt,
        } => paint_example_command(out, drift, cells, &tdt),
    }
}
