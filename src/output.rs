//! Where the command line's output goes, and what happens when it cannot go there.
//!
//! Results go to standard output through [`out`], which reports a failed write as a
//! [`StdoutError`] instead of panicking as `println!` does: `main` ends quietly when the reader has
//! gone away (a broken pipe, e.g. `mdlsim run … --json | head -c 100`) and with a one-line error
//! for anything else (e.g. `> /dev/full`). Notes and errors go to standard error through [`note`],
//! which drops a failed write: there is nowhere left to report it.
//!
//! Output paths are checked by [`prepare_dir`] and [`prepare_file`] before a mission runs, so a
//! path that cannot be written fails in milliseconds instead of after the whole mission.

use std::fmt;
use std::io::{self, Write as _};
use std::path::Path;

use anyhow::{anyhow, Result};

/// A write to standard output failed.
#[derive(Debug)]
pub struct StdoutError(pub io::Error);

impl fmt::Display for StdoutError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("writing to standard output")
    }
}

impl std::error::Error for StdoutError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        Some(&self.0)
    }
}

impl StdoutError {
    /// The reader closed its end: not a failure of ours, nothing to say.
    pub fn is_broken_pipe(&self) -> bool {
        self.0.kind() == io::ErrorKind::BrokenPipe
    }
}

/// Writes `text` to standard output and flushes it, so the error (if any) surfaces here and not
/// in a flush at exit that nobody checks.
pub fn out(text: &str) -> Result<(), StdoutError> {
    let mut stdout = io::stdout().lock();
    stdout
        .write_all(text.as_bytes())
        .and_then(|()| stdout.flush())
        .map_err(StdoutError)
}

/// `println!` that returns the error instead of panicking.
macro_rules! outln {
    ($($arg:tt)*) => {
        $crate::output::out(&format!("{}\n", format_args!($($arg)*)))
    };
}
pub(crate) use outln;

/// `eprintln!` that never panics: a note or an error nobody can read is dropped.
pub fn note(text: &str) {
    let mut stderr = io::stderr().lock();
    let _ = writeln!(stderr, "{text}");
    let _ = stderr.flush();
}

/// `create_dir_all`, with a reason that says what is wrong when the path is taken by a file (the
/// OS says only "File exists").
fn create_dir(dir: &Path) -> io::Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| {
        if dir.exists() && !dir.is_dir() {
            io::Error::new(
                e.kind(),
                "a file of that name exists and is not a directory",
            )
        } else {
            e
        }
    })
}

/// Creates `dir` (and its parents) and proves it writable by creating and removing a probe file.
/// `flag` names the option the path came from, for the message.
pub fn prepare_dir(flag: &str, dir: &Path) -> Result<()> {
    create_dir(dir)
        .map_err(|e| anyhow!("{flag} {}: cannot create the directory: {e}", dir.display()))?;
    // The process id keeps two runs writing into one directory from removing each other's probe.
    let probe = dir.join(format!(".mdlsim-write-probe-{}", std::process::id()));
    std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&probe)
        .map_err(|e| {
            anyhow!(
                "{flag} {}: the directory is not writable: {e}",
                dir.display()
            )
        })?;
    std::fs::remove_file(&probe).map_err(|e| {
        anyhow!(
            "{flag} {}: cannot remove the probe file {}: {e}",
            dir.display(),
            probe.display()
        )
    })
}

/// Creates `file`'s parent directory and proves the file can be opened for writing, without
/// truncating it (an existing file keeps its contents until the new one is written) and without
/// leaving an empty file behind if it did not exist.
pub fn prepare_file(flag: &str, file: &Path) -> Result<()> {
    if let Some(dir) = file.parent().filter(|d| !d.as_os_str().is_empty()) {
        create_dir(dir).map_err(|e| {
            anyhow!(
                "{flag} {}: cannot create the directory {}: {e}",
                file.display(),
                dir.display()
            )
        })?;
    }
    let existed = file.exists();
    std::fs::OpenOptions::new()
        .write(true)
        .create(true)
        .truncate(false)
        .open(file)
        .map_err(|e| anyhow!("{flag} {}: cannot open for writing: {e}", file.display()))?;
    if !existed {
        std::fs::remove_file(file).map_err(|e| {
            anyhow!(
                "{flag} {}: cannot remove the probe file: {e}",
                file.display()
            )
        })?;
    }
    Ok(())
}

/// The error and its causes on one line, `outer: inner: …`, each said once. A library error often
/// repeats its source in its own message (thiserror's `#[error("world.{0}")]` on a `#[from]`
/// field) while also handing it out as its `source()`, so anyhow's `{:#}` would print it twice or
/// three times; a cause whose text the previous message already contains adds nothing and is
/// left out.
pub fn error_text(e: &anyhow::Error) -> String {
    let mut parts: Vec<String> = Vec::new();
    for cause in e.chain() {
        let text = cause.to_string();
        if parts.last().is_some_and(|last| last.contains(&text)) {
            continue;
        }
        parts.push(text);
    }
    parts.join(": ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug)]
    struct Quoting(std::io::Error);

    impl fmt::Display for Quoting {
        fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
            write!(f, "world.{}", self.0)
        }
    }

    impl std::error::Error for Quoting {
        fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
            Some(&self.0)
        }
    }

    #[test]
    fn a_cause_the_message_already_quotes_is_said_once() {
        let inner = std::io::Error::other("width is -1");
        let e = anyhow::Error::new(Quoting(inner)).context("scenario f.toml");
        assert_eq!(
            format!("{e:#}"),
            "scenario f.toml: world.width is -1: width is -1"
        );
        assert_eq!(error_text(&e), "scenario f.toml: world.width is -1");
        // Causes that add something are all kept.
        let e = anyhow::Error::new(std::io::Error::other("disk full")).context("cannot write x");
        assert_eq!(error_text(&e), "cannot write x: disk full");
    }
}
