//! The fuzz targets of mdlsim, one function per target. Each takes the fuzzer's bytes and returns
//! normally whatever they are; a panic, an abort (see [`alloc`]) or a hang is a finding. The same
//! function is what the libFuzzer binary of the target calls (`fuzz_targets/`), what the `replay`
//! binary runs on saved inputs, and what `cargo test` here runs on every file under
//! `regressions/<target>/` and on a fixed set of inputs made from the seed corpus.
//!
//! Each target bounds its own work up front (input bytes, map cells, robots, simulated seconds), so
//! that a slow input is a finding about the code under test and not about the size of what was
//! asked for.
//! The bounds are the constants below; the README lists them.

pub mod alloc;
pub mod mutate;

pub mod message;
pub mod paint;
pub mod recording;
pub mod scenario;

pub use message::{message_decode, message_mutate};
pub use paint::paint_statement;
pub use recording::{recording_json, recording_read};
pub use scenario::{overrides_apply, scenario_run};

/// One fuzz target: its name (the binary's, and the folder under `corpus/` and `regressions/`) and
/// its body.
#[derive(Clone, Copy)]
pub struct Target {
    pub name: &'static str,
    pub run: fn(&[u8]),
    /// Longest input worth trying (libFuzzer's `-max_len`): the target ignores anything longer.
    pub max_len: usize,
}

/// Every target, in the order `make fuzz` runs them.
pub const TARGETS: [Target; 7] = [
    Target {
        name: "scenario_run",
        run: scenario_run,
        max_len: scenario::MAX_BYTES,
    },
    Target {
        name: "overrides_apply",
        run: overrides_apply,
        max_len: scenario::MAX_OVERRIDE_BYTES,
    },
    Target {
        name: "message_decode",
        run: message_decode,
        max_len: message::MAX_BYTES,
    },
    Target {
        name: "message_mutate",
        run: message_mutate,
        max_len: 4096,
    },
    Target {
        name: "recording_read",
        run: recording_read,
        max_len: recording::MAX_BYTES,
    },
    Target {
        name: "recording_json",
        run: recording_json,
        max_len: recording::MAX_BYTES,
    },
    Target {
        name: "paint_statement",
        run: paint_statement,
        max_len: 4096,
    },
];

/// The target called `name`.
pub fn target(name: &str) -> Option<Target> {
    TARGETS.iter().copied().find(|t| t.name == name)
}

pub use scenario::{
    MAX_BYTES as SCENARIO_MAX_BYTES, MAX_CELLS as SCENARIO_MAX_CELLS,
    MAX_ROBOTS as SCENARIO_MAX_ROBOTS, MAX_SECONDS as SCENARIO_MAX_SECONDS,
};
