//! The parser frees what it allocates: parsing 10,000 times holds no more
//! memory than parsing once. (chumsky's `Recursive::declare`/`define` keep a
//! reference cycle alive per parser built, about 10 KB a parse; a preview
//! server re-parses on every save and a fuzzer millions of times.)
//!
//! A counting global allocator measures the bytes live in this test binary;
//! it has one test, so nothing else allocates meanwhile.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicIsize, Ordering};

struct Counting;

static LIVE_BYTES: AtomicIsize = AtomicIsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        LIVE_BYTES.fetch_add(layout.size() as isize, Ordering::Relaxed);
        unsafe { System.alloc(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        LIVE_BYTES.fetch_sub(layout.size() as isize, Ordering::Relaxed);
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        LIVE_BYTES.fetch_add(
            new_size as isize - layout.size() as isize,
            Ordering::Relaxed,
        );
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

#[test]
fn parsing_ten_thousand_times_does_not_leak() {
    let source = include_str!("../examples/stone.texl");
    // Warm up: anything allocated once (thread-locals, lazy statics) is
    // allocated now.
    for _ in 0..10 {
        let (module, errors) = texl::syntax::parser::parse(source);
        assert!(errors.is_empty() && !module.items.is_empty());
    }
    let before = LIVE_BYTES.load(Ordering::Relaxed);
    for _ in 0..10_000 {
        let (module, errors) = texl::syntax::parser::parse(source);
        assert!(errors.is_empty() && !module.items.is_empty());
    }
    let growth = LIVE_BYTES.load(Ordering::Relaxed) - before;
    // A leak of even 8 bytes a parse would show as 80 KB.
    assert!(
        growth < 16 * 1024,
        "{growth} bytes still allocated after 10,000 parses ({} per parse)",
        growth / 10_000
    );
}
