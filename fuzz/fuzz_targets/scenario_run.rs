//! libFuzzer binary of target `scenario_run` (its body: `mdl_fuzz::scenario_run`).
#![no_main]

use mdl_fuzz::alloc::{CappedAlloc, DEFAULT_CAP};

#[global_allocator]
static ALLOC: CappedAlloc = CappedAlloc::new(DEFAULT_CAP);

libfuzzer_sys::fuzz_target!(|data: &[u8]| mdl_fuzz::scenario_run(data));
