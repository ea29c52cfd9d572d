//! libFuzzer binary of target `overrides_apply` (its body: `mdl_fuzz::overrides_apply`).
#![no_main]

use mdl_fuzz::alloc::{CappedAlloc, DEFAULT_CAP};

#[global_allocator]
static ALLOC: CappedAlloc = CappedAlloc::new(DEFAULT_CAP);

libfuzzer_sys::fuzz_target!(|data: &[u8]| mdl_fuzz::overrides_apply(data));
