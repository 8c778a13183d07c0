//! No allocation in the step: once the buffers have reached their size, stepping —
//! including neighbour rebuilds, with the contact history carried over, and the rebuild
//! after a removal, when the springs are detached and attached again — allocates nothing.
//! A counting global allocator counts the allocations made on this test's thread.

use silodem_core::Accumulation;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;

thread_local! {
    static COUNTING: Cell<bool> = const { Cell::new(false) };
    static COUNT: Cell<u64> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        note();
        unsafe { System.alloc(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        note();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

fn note() {
    let _ = COUNTING.try_with(|on| {
        if on.get() {
            let _ = COUNT.try_with(|c| c.set(c.get() + 1));
        }
    });
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

/// Allocations made on this thread while `f` runs.
fn allocations(f: impl FnOnce()) -> u64 {
    COUNT.with(|c| c.set(0));
    COUNTING.with(|on| on.set(true));
    f();
    COUNTING.with(|on| on.set(false));
    COUNT.with(|c| c.get())
}

#[test]
fn the_step_allocates_nothing_in_steady_state() {
    for mode in [Accumulation::Fixed, Accumulation::Float] {
        // 3000 spheres packed at rest in the paper's silo, the bottom turning at 1 Hz:
        // pair, wall and spring counts stay put, so every buffer has its size after warm-up.
        let mut w = silodem_benches::packed_silo_mode(3000, 1.0, 0.0, mode);
        w.run(50).unwrap();
        w.force_rebuild();
        let mut removed = Vec::with_capacity(16);
        // The detached path once outside the count (its scratch grows the first time).
        w.remove_where(|w, k| w.particles().id[k] == 2999, &mut removed);
        w.run(5).unwrap();
        assert!(w.spring_count() > 1000, "the scene must carry springs");
        let top = w.len() as u32;
        let n = allocations(|| {
            w.run(100).unwrap();
            // A rebuild carries the springs over (the attached path)...
            w.force_rebuild();
            w.run(100).unwrap();
            // ...and one after a removal detaches and re-attaches them.
            w.remove_where(|w, k| w.particles().id[k] + 2 == top, &mut removed);
            w.run(100).unwrap();
        });
        assert_eq!(removed.len(), 2);
        assert!(w.neighbour_builds() >= 4);
        assert_eq!(
            n, 0,
            "{mode:?}: {n} allocations in 300 steps with two rebuilds"
        );
    }
}
