//! The cross-platform reference scene on a Cortex-M4F (QEMU `mps2-an386`): builds the
//! scene of `scene.rs` with silodem-core, runs it, prints the state hash at each
//! checkpoint over ARM semihosting and exits. The host test
//! `tests/tests/cross_platform.rs` builds the same scene on x86_64 and compares.
//!
//! f64 is soft-float on this target (the FPU is single precision), so equal hashes mean
//! the kernel really uses only portable, correctly rounded operations.
//!
//! Output, one line per checkpoint, then a final line:
//! ```text
//! silodem-embedded hash <steps> <16 hex digits>       (the reference scene)
//! silodem-embedded mesh-hash <steps> <16 hex digits>  (the scene with a mesh)
//! silodem-embedded posed-hash <steps> <16 hex digits> (its mesh turning about a tilted line)
//! silodem-embedded done
//! ```

#![no_std]
#![no_main]

extern crate alloc;

mod scene;

use core::mem::MaybeUninit;
use cortex_m_rt::entry;
use cortex_m_semihosting::{debug, hprintln};
use embedded_alloc::LlffHeap as Heap;
use panic_semihosting as _;

#[global_allocator]
static HEAP: Heap = Heap::empty();

/// Heap for the world (64 particles need well under 100 KiB).
const HEAP_SIZE: usize = 1024 * 1024;

fn fail(what: &str, why: &dyn core::fmt::Display) -> ! {
    hprintln!("silodem-embedded error: {}: {}", what, why);
    debug::exit(debug::EXIT_FAILURE);
    #[allow(clippy::empty_loop)]
    loop {}
}

#[entry]
fn main() -> ! {
    {
        static mut HEAP_MEM: [MaybeUninit<u8>; HEAP_SIZE] = [MaybeUninit::uninit(); HEAP_SIZE];
        // SAFETY: called once, before any allocation; HEAP_MEM is used only by the heap.
        unsafe { HEAP.init(core::ptr::addr_of_mut!(HEAP_MEM) as usize, HEAP_SIZE) }
    }
    // The reference scene, the same with a mesh wall, and that mesh posed and turning.
    for (kind, world) in [
        ("hash", scene::world()),
        ("mesh-hash", scene::mesh_world()),
        ("posed-hash", scene::posed_mesh_world()),
    ] {
        let mut world = match world {
            Ok(w) => w,
            Err(e) => fail("scene", &e),
        };
        for target in scene::CHECKPOINTS {
            let todo = target - world.steps();
            if let Err(e) = world.run(todo) {
                fail("step", &e);
            }
            hprintln!(
                "silodem-embedded {} {} {:016x}",
                kind,
                world.steps(),
                world.state_hash()
            );
        }
    }
    hprintln!("silodem-embedded done");
    debug::exit(debug::EXIT_SUCCESS);
    #[allow(clippy::empty_loop)]
    loop {}
}
