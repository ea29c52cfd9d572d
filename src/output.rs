//! Where the command line's output goes, and what happens when it cannot go there.
//!
//! Results go to standard output through [`out`], which reports a failed write as a
//! [`StdoutError`] instead of panicking as `println!` does: `main` ends quietly when the reader has
//! gone away (a broken pipe, e.g. `mdlsim run … --json | head -c 100`) and with a one-line error
//! for anything else (e.g. `> /dev/full`). Notes and errors go to standard error through [`note`],
//! which drops a failed write: there is nowhere left to report it.

use std::fmt;
use std::io::{self, Write as _};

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
