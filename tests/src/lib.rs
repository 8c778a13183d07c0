//! shared helpers for the cross-crate tests

// The embedded scene is `no_std` code written against `alloc`.
extern crate alloc;

pub mod build;
pub mod golden;

/// The cross-platform reference scene, the very file the Cortex-M4F program compiles
/// (`embedded/src/scene.rs`), so host and target build the same scene.
#[path = "../../embedded/src/scene.rs"]
pub mod embedded_scene;
