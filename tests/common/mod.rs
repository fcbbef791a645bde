//! Helpers shared by the integration tests: running the binary and reading its CSV (`cli`),
//! merge-and-split's split candidates (`game`), a mission scenario built as a value (`scenario`),
//! and for the GPU tests an adapter or a failure saying what to install, and the comparison of an
//! image with its golden under `tests/snapshots/` (`gpu`, with the `render` feature only).
#![allow(dead_code)]

pub mod cli;
pub mod game;
#[cfg(feature = "render")]
mod gpu;
pub mod scenario;
pub mod schema;

#[cfg(feature = "render")]
#[allow(unused_imports)]
pub use gpu::*;
