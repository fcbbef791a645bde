//! covey: coalition formation for heterogeneous UAV networks.
//!
//! The crate follows the data flow of `STYLE.md`'s house: [`scenario`] files are parsed and
//! validated into plain [`model`] data; the [`game`] forms coalitions (value function,
//! merge-and-split, negotiation between leaders, follower choice, execution, cooperation credit);
//! [`comms`] computes the relay SNR by amplify-and-forward beamforming; [`rounds`] runs the paper's
//! operation rounds without physics and [`json`] answers one formation or beamforming problem
//! given as JSON.
//! [`study`] turns many runs into the paper's table and figures and new sweeps.
//! [`scene`] is the GPU-free snapshot of what to draw; `render` (feature `render`) draws it with
//! wgpu into any texture view or a PNG, and `window` (feature `window`) plays it in a winit + egui
//! window.
//!
//! Nothing but `render` and `window` depends on wgpu, winit or egui.

pub mod assets;
pub mod comms;
pub mod game;
pub mod io;
pub mod json;
pub mod mission;
pub mod model;
pub mod physics;
pub mod progress;
pub mod rng;
pub mod rounds;
pub mod scenario;
pub mod scene;
pub mod study;

#[cfg(feature = "render")]
pub mod render;
#[cfg(feature = "window")]
pub mod window;
