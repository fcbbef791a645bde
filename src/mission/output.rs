//! What the mission emits as it runs (rapier's `EventHandler`): its events into the log it was
//! given, trajectory samples into a row sink, and at the end the rows its tables are made of
//! ([`Mission::finished`]). The layer above picks the sinks and the file formats.
//!
//! Plain data; it never depends on rendering.

use super::{EventLog, Finished, Mission, TrajectoryLog, TrajectoryRow};

impl Mission {
    /// Hands a sample of every UAV to `out` every `mission.trajectory_interval_s` from now on.
    pub fn record_trajectories(&mut self, out: Box<dyn crate::io::sink::RowSink<TrajectoryRow>>) {
        self.out.trajectories =
            TrajectoryLog::to(out, self.scenario.mission().trajectory_interval_s);
    }

    /// Events from now on go to `log` (the one given to [`Mission::new`] is dropped).
    pub fn set_log(&mut self, log: EventLog) {
        self.out.log = log;
    }

    /// The event log.
    pub fn log(&self) -> &EventLog {
        &self.out.log
    }

    /// The event log, to take the events it keeps ([`EventLog::drain_kept`]).
    pub fn log_mut(&mut self) -> &mut EventLog {
        &mut self.out.log
    }

    /// Ends the mission's streams (events, trajectories): each flushed and closed, the first
    /// write error of each returned (`(events, trajectories)`); the log keeps its count.
    pub fn close_streams(&mut self) -> (std::io::Result<()>, std::io::Result<()>) {
        let events = self.out.log.finish();
        let count = self.out.log.count();
        self.out.log = EventLog::counted(count);
        (events, self.out.trajectories.finish())
    }

    /// What the finished mission hands its tables: the timeseries, the executed tasks and the
    /// summary (taken out of the mission; call once, at the end).
    pub fn finished(&mut self) -> Finished {
        Finished {
            summary: self.summary(),
            timeseries: std::mem::take(&mut self.out.timeseries),
            records: std::mem::take(&mut self.out.records),
            messages: self.radio.as_mut().map(|r| r.log.take_rows()),
        }
    }

    /// Every UAV's `trajectories.csv` row at sim time `t`, in fleet order.
    pub(super) fn trajectory_rows(&self, t: f64) -> impl Iterator<Item = TrajectoryRow> + '_ {
        self.uavs.iter().enumerate().map(move |(i, u)| {
            let (p, v) = self.world.uav_state(i);
            let (yaw, pitch, roll) = self.world.uav_attitude(i).to_euler(glam::EulerRot::ZYX);
            TrajectoryRow {
                t_s: t,
                uav: u.uav.id,
                // Rapier's f32 state, exactly (f64 → f32 is lossless here).
                x_m: p.x as f32,
                y_m: p.y as f32,
                z_m: p.z as f32,
                vx_mps: v.x as f32,
                vy_mps: v.y as f32,
                vz_mps: v.z as f32,
                roll_deg: roll.to_degrees() as f32,
                pitch_deg: pitch.to_degrees() as f32,
                yaw_deg: yaw.to_degrees() as f32,
                state: u.activity.into(),
                task: u.activity.task(),
            }
        })
    }
}
