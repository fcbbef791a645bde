//! covey: coalition formation for heterogeneous UAV networks.
//!
//! The crate follows the data flow of `STYLE.md`'s house: [`scenario`] files are parsed and
//! validated into plain [`model`] data; the [`game`] forms coalitions (value function,
//! merge-and-split, negotiation between leaders, follower choice, execution, cooperation credit);
//! [`comms`] computes the relay SNR by amplify-and-forward beamforming; [`rounds`] runs the paper's
//! operation rounds without physics and [`solve`] answers one formation problem given as JSON.
//!
//! Nothing in these modules depends on wgpu, winit or egui.

pub mod comms;
pub mod game;
pub mod model;
pub mod rng;
pub mod rounds;
pub mod scenario;
pub mod scene;
pub mod solve;
