//! The JSON front ends: `covey solve` (one formation problem in, its coalitions out) and
//! `covey beamform` (one relay-beamforming problem in, its solution out).
//!
//! Each parses and checks its input and calls the library; printing and exit codes belong to the
//! binary. Nothing here depends on physics, the mission or rendering.

pub mod beamform;
pub mod locate;
pub mod solve;
