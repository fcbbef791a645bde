//! `trajectories.csv`'s rows: every UAV's position, velocity, state and task every
//! `mission.trajectory_interval_s`, handed to a row sink as the mission runs (a 10 000-UAV
//! fleet would not fit in memory), with the first write error kept as [`super::EventLog`] does.
//! The layer above picks the sink (a CSV stream into a file or memory).
//!
//! Plain data; it never depends on rendering.

use super::UavActivity;
use crate::io::sink::RowSink;
use crate::model::{TaskId, UavId};
use serde::{Deserialize, Serialize};

/// Above this many UAVs `covey run` writes no `trajectories.csv` unless asked
/// (`--trajectories on`).
pub const TRAJECTORIES_AUTO_MAX_UAVS: usize = 100;

/// What a UAV is doing, as `trajectories.csv` writes it: [`UavActivity`] without its task.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum UavState {
    /// Sweeping the field.
    #[default]
    Searching,
    /// Leads a task that is negotiating.
    Leading,
    /// Leads a task whose best coalition was infeasible.
    Waiting,
    /// Flying to its service point.
    Flying,
    /// At its service point.
    Serving,
    /// Flying back to the base to refill.
    Returning,
    /// Out of the mission.
    Disabled,
}

impl From<UavActivity> for UavState {
    fn from(a: UavActivity) -> UavState {
        match a {
            UavActivity::Searching => UavState::Searching,
            UavActivity::Leading(_) => UavState::Leading,
            UavActivity::Waiting(_) => UavState::Waiting,
            UavActivity::Flying(_) => UavState::Flying,
            UavActivity::Serving(_) => UavState::Serving,
            UavActivity::Returning => UavState::Returning,
            UavActivity::Disabled => UavState::Disabled,
        }
    }
}

/// One row of `trajectories.csv`: one UAV at one sample time.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrajectoryRow {
    /// Sim time, s.
    pub t_s: f64,
    /// The UAV.
    pub uav: UavId,
    /// Position, m (f32: the physics' precision, written in its shortest form).
    pub x_m: f32,
    /// Position, m.
    pub y_m: f32,
    /// Altitude, m.
    pub z_m: f32,
    /// Velocity, m/s.
    pub vx_mps: f32,
    /// Velocity, m/s.
    pub vy_mps: f32,
    /// Velocity, m/s.
    pub vz_mps: f32,
    /// Roll (about body x, after yaw and pitch; Z-Y-X Euler angles), degrees (0 for the point
    /// model, whose attitude is not simulated).
    pub roll_deg: f32,
    /// Pitch (about body y), degrees.
    pub pitch_deg: f32,
    /// Yaw (about world z, from +x towards +y), degrees.
    pub yaw_deg: f32,
    /// What it is doing.
    pub state: UavState,
    /// The task it leads, flies for or serves (empty when none).
    pub task: Option<TaskId>,
}

/// Where trajectory samples go: nowhere (the default), or a CSV writer.
pub struct TrajectoryLog {
    out: Option<Box<dyn RowSink<TrajectoryRow>>>,
    interval_s: f64,
    next_s: f64,
    error: Option<std::io::Error>,
}

impl TrajectoryLog {
    /// A log that samples nothing.
    pub fn off() -> TrajectoryLog {
        TrajectoryLog {
            out: None,
            interval_s: 1.0,
            next_s: 0.0,
            error: None,
        }
    }

    /// A log handing a sample of every UAV to `out` every `interval_s`.
    pub fn to(out: Box<dyn RowSink<TrajectoryRow>>, interval_s: f64) -> TrajectoryLog {
        TrajectoryLog {
            out: Some(out),
            interval_s,
            next_s: 0.0,
            error: None,
        }
    }

    /// Whether a sample is due at sim time `t` (always false when off); when it is, the next
    /// one is scheduled.
    pub fn due(&mut self, t: f64) -> bool {
        if self.out.is_none() || t + 1e-9 < self.next_s {
            return false;
        }
        self.next_s += self.interval_s;
        true
    }

    /// Writes `rows`, keeping the first error.
    pub fn write(&mut self, rows: impl IntoIterator<Item = TrajectoryRow>) {
        let Some(out) = self.out.as_mut() else { return };
        if self.error.is_some() {
            return;
        }
        for r in rows {
            if let Err(e) = out.row(&r) {
                self.error = Some(e);
                return;
            }
        }
    }

    /// Flushes the writer, closes it and returns the first write error, if any.
    pub fn finish(&mut self) -> std::io::Result<()> {
        if let Some(e) = self.error.take() {
            return Err(e);
        }
        match self.out.take() {
            Some(mut out) => out.finish(),
            None => Ok(()),
        }
    }
}
