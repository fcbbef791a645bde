//! Empty on purpose: it exists so that `[build-dependencies]` (memchr, with the `bound` feature)
//! align the host features of HiGHS's bindgen with the root crate's, and the test wheel reuses
//! the HiGHS that `cargo test` built (python/Cargo.toml says why).
fn main() {}
