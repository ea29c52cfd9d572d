//! A memory cap that turns a blow-up into a crash at the allocation that crossed it.
//!
//! libFuzzer's `-malloc_limit_mb` only sees allocations through a sanitizer's hooks, which stable
//! Rust cannot build, and `-rss_limit_mb` is checked once a second, after the machine may already be
//! swapping. So every binary here installs [`CappedAlloc`] as its global allocator: it counts the
//! bytes live in Rust allocations and refuses one that would take the count over the cap. The
//! refusal ends in `handle_alloc_error`, which prints "memory allocation of N bytes failed" and
//! aborts; libFuzzer saves the input as a crash, and the replay reports the abort. An allocation
//! that overflows `isize` panics ("capacity overflow") before it gets here, which is also a crash.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

/// Live bytes allowed to one input's run: some 25 times what the largest seed of any target needs
/// (a mission or a recording of the 100 × 100 paper world peaks under 10 MiB of resident memory),
/// far below the machine. A 100-byte map message asking for a 2^28-cell map crosses it.
pub const DEFAULT_CAP: usize = 256 << 20;

/// The system allocator with a cap on live bytes.
pub struct CappedAlloc {
    cap: usize,
    live: AtomicUsize,
}

impl CappedAlloc {
    pub const fn new(cap: usize) -> Self {
        CappedAlloc {
            cap,
            live: AtomicUsize::new(0),
        }
    }

    /// Reserves `size` bytes against the cap; false when they do not fit.
    fn reserve(&self, size: usize) -> bool {
        let mut live = self.live.load(Ordering::Relaxed);
        loop {
            let Some(next) = live.checked_add(size).filter(|&n| n <= self.cap) else {
                return false;
            };
            match self
                .live
                .compare_exchange_weak(live, next, Ordering::Relaxed, Ordering::Relaxed)
            {
                Ok(_) => return true,
                Err(now) => live = now,
            }
        }
    }

    fn release(&self, size: usize) {
        self.live.fetch_sub(size, Ordering::Relaxed);
    }
}

// SAFETY: every call is forwarded to `System` unchanged; only the byte count is kept beside it.
unsafe impl GlobalAlloc for CappedAlloc {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if !self.reserve(layout.size()) {
            return std::ptr::null_mut();
        }
        let p = System.alloc(layout);
        if p.is_null() {
            self.release(layout.size());
        }
        p
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        if !self.reserve(layout.size()) {
            return std::ptr::null_mut();
        }
        let p = System.alloc_zeroed(layout);
        if p.is_null() {
            self.release(layout.size());
        }
        p
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        System.dealloc(ptr, layout);
        self.release(layout.size());
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let old = layout.size();
        if new_size > old && !self.reserve(new_size - old) {
            return std::ptr::null_mut();
        }
        let p = System.realloc(ptr, layout, new_size);
        if p.is_null() {
            if new_size > old {
                self.release(new_size - old);
            }
        } else if new_size < old {
            self.release(old - new_size);
        }
        p
    }
}
