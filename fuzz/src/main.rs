//! libFuzzer's entry point for every target of `tlo2m-fuzz`: the target is named by
//! `TLO2M_FUZZ_TARGET` (`scripts/fuzz.sh` sets it). Allocations go through a counting allocator
//! that aborts, as a finding libFuzzer records with its input, when one allocation or all live
//! ones together pass [`LIMIT`]: libFuzzer's own `-malloc_limit_mb` needs a sanitizer's
//! allocator, and its RSS limit misses a huge allocation whose pages are never touched.

#![no_main]

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::OnceLock;
use std::sync::atomic::{AtomicUsize, Ordering};

/// The memory one input may hold, bytes (2 GiB).
const LIMIT: usize = 2 << 30;

struct Capped {
    live: AtomicUsize,
}

impl Capped {
    fn admit(&self, size: usize) {
        let live = self.live.fetch_add(size, Ordering::Relaxed) + size;
        if size > LIMIT || live > LIMIT {
            // No formatting here: it would allocate.
            let msg: &[u8] = b"tlo2m-fuzz: an allocation past the 2 GiB limit\n";
            let _ = std::io::Write::write_all(&mut std::io::stderr(), msg);
            std::process::abort();
        }
    }
}

// SAFETY: every call is forwarded to `System` with its own arguments; the counter only reads
// the sizes.
unsafe impl GlobalAlloc for Capped {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        self.admit(layout.size());
        // SAFETY: the caller's contract, passed on.
        unsafe { System.alloc(layout) }
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        self.admit(layout.size());
        // SAFETY: the caller's contract, passed on.
        unsafe { System.alloc_zeroed(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        self.live.fetch_sub(layout.size(), Ordering::Relaxed);
        // SAFETY: the caller's contract, passed on.
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        self.live.fetch_sub(layout.size(), Ordering::Relaxed);
        self.admit(new_size);
        // SAFETY: the caller's contract, passed on.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static ALLOCATOR: Capped = Capped { live: AtomicUsize::new(0) };

static TARGET: OnceLock<&'static tlo2m_fuzz::Target> = OnceLock::new();

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let target = TARGET.get_or_init(|| {
        let name = std::env::var("TLO2M_FUZZ_TARGET").unwrap_or_default();
        tlo2m_fuzz::target(&name).unwrap_or_else(|| {
            let names: Vec<&str> = tlo2m_fuzz::TARGETS.iter().map(|t| t.name).collect();
            eprintln!("TLO2M_FUZZ_TARGET={name:?}: expected one of {}", names.join(", "));
            std::process::exit(2)
        })
    });
    target.run(data);
});
