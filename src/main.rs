//! The `mdlsim` binary: everything it does is in the library's [`mdlsim::main`].

use std::process::ExitCode;

fn main() -> ExitCode {
    mdlsim::main()
}
