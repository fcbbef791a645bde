//! covey: coalition formation for heterogeneous UAV networks.
//!
//! The crate follows the data flow of `STYLE.md`'s house: [`scenario`] files are parsed and
//! validated into plain [`model`] data; the [`game`] forms coalitions (value function,
//! merge-and-split and the other allocators, negotiation between leaders, follower choice,
//! execution, cooperation credit); [`comms`] computes the relay SNR by amplify-and-forward
//! beamforming; [`physics`] is the Rapier world the [`mission`] flies in; [`rounds`] runs the
//! paper's operation rounds without physics and [`json`] answers one formation or beamforming
//! problem given as JSON. [`scene`] is the GPU-free snapshot of what to draw; `render` (feature
//! `render`) draws it with wgpu into any texture view or a PNG, and `window` (feature `window`)
//! plays it in a winit + egui window. [`study`] turns many runs into the paper's table and
//! figures and new sweeps. The `covey` binary (`src/bin/covey/`) parses the command line and
//! calls these.
//!
//! # Layers
//!
//! Each module imports only modules of lower layers, never one of its own layer or above:
//! phases return data upward instead of calling up. `tests/layers.rs` reads this table and checks
//! every `crate::` path of every module against it, so the rule cannot silently break.
//!
//! | layer | modules | what they are |
//! |---|---|---|
//! | 0 | `names` | the names of closed sets, each spelled once beside its variant |
//! | 1 | `model`, `rng`, `io`, `input`, `assets`, `progress` | plain data, random streams, file writing, capped input reading, the shipped font, the progress bar |
//! | 2 | `comms`, `network`, `physics` | the beamforming solvers; the radio network (802.11a PHY and MAC, MODEL.md §8c); the Rapier world and flight controller |
//! | 3 | `game` | the coalition game: pure functions of plain data |
//! | 4 | `scenario`, `scene` | scenario files into model data; the snapshot of what to draw |
//! | 5 | `json`, `rounds`, `mission` | the runners: one problem as JSON, operation rounds, the physics mission |
//! | 6 | `render`, `runs` | wgpu drawing of scenes (feature `render`); a mission run to an output folder or into memory, with `run.json`, progress and peak RSS, and its benchmark |
//! | 7 | `window` | the interactive viewer (feature `window`) |
//! | 8 | `study` | sweeps, tables and figures over many runs (feature `study`, part of `cli`) |
//!
//! Nothing but `render` and `window` depends on wgpu, winit or egui.

pub mod assets;
pub mod comms;
pub mod game;
pub mod input;
pub mod io;
pub mod json;
pub mod mission;
pub mod model;
pub mod names;
pub mod network;
pub mod physics;
pub mod progress;
pub mod rng;
pub mod rounds;
pub mod runs;
pub mod scenario;
pub mod scene;
#[cfg(feature = "study")]
pub mod study;

#[cfg(feature = "render")]
pub mod render;
#[cfg(feature = "window")]
pub mod window;
