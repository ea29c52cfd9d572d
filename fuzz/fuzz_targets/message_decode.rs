//! libFuzzer binary of target `message_decode` (its body: `mdl_fuzz::message_decode`).
#![no_main]

use mdl_fuzz::alloc::{CappedAlloc, DEFAULT_CAP};

#[global_allocator]
static ALLOC: CappedAlloc = CappedAlloc::new(DEFAULT_CAP);

libfuzzer_sys::fuzz_target!(|data: &[u8]| mdl_fuzz::message_decode(data));
