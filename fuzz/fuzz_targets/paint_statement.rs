//! libFuzzer binary of target `paint_statement` (its body: `mdl_fuzz::paint_statement`).
#![no_main]

use mdl_fuzz::alloc::{CappedAlloc, DEFAULT_CAP};

#[global_allocator]
static ALLOC: CappedAlloc = CappedAlloc::new(DEFAULT_CAP);

libfuzzer_sys::fuzz_target!(|data: &[u8]| mdl_fuzz::paint_statement(data));
