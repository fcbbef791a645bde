//! The GPU-free snapshot of what to draw (STYLE.md's house: `scene ─► render`).
//!
//! A [`Scene`] is plain data: where every UAV and target is at one instant, what each UAV is doing,
//! which coalitions exist with their Table 1 rows, relay powers and SNR. A [`Timeline`] is a
//! sequence of scenes with the event log and the credit history; a [`SceneSource`] produces scenes
//! one at a time so a live simulation can feed the window. Rounds mode fills them through
//! [`crate::rounds::RoundScenes`]; the mission fills them from the physics world.
//!
//! This module must never depend on wgpu, winit or egui: the renderer reads it, not the reverse.

use crate::game::CoverageRow;
use crate::model::{TaskId, UavId};
use crate::scenario::Field;
use glam::DVec3;
use serde::Serialize;

/// Everything the renderer draws at one instant.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Scene {
    /// Simulation time, seconds (rounds mode: the round number).
    pub time_s: f64,
    /// A title for the frame, e.g. `"paper · round 3"`.
    pub title: String,
    /// The field the UAVs search.
    pub field: Field,
    /// The base station's position, metres.
    pub base: DVec3,
    /// The resource types' names, in scenario order (indexes of `resources` and `requirement`).
    pub resource_names: Vec<String>,
    /// Every UAV, ascending by id.
    pub uavs: Vec<SceneUav>,
    /// Every target, ascending by id.
    pub targets: Vec<SceneTarget>,
    /// Every coalition, ascending by task.
    pub coalitions: Vec<SceneCoalition>,
}

/// One UAV as drawn.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SceneUav {
    /// `i`.
    pub id: UavId,
    /// Position, metres (z up).
    pub position: DVec3,
    /// Velocity, metres per second (zero in rounds mode).
    pub velocity: DVec3,
    /// What it is doing.
    pub state: UavState,
    /// The task of the coalition it belongs to, if any.
    pub coalition: Option<TaskId>,
    /// Whether it leads that coalition.
    pub leader: bool,
    /// Sensing radius, metres.
    pub sensing_radius_m: f64,
    /// Resource vector `r_i`, one entry per resource type.
    pub resources: Vec<f64>,
    /// Cooperation credit `C_i`.
    pub credit: f64,
    /// Whether it is selfish.
    pub selfish: bool,
}

/// What a UAV is doing.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum UavState {
    /// Searching the field; in no coalition.
    Searching,
    /// A leader or bidder in a negotiation that has not formed a coalition.
    Negotiating,
    /// A coalition member flying to its target.
    Flying,
    /// A coalition member executing its task (and relaying).
    Executing,
    /// Flying back to the base.
    Returning,
    /// Out of action (collision, no energy): drawn dimmed.
    Disabled,
}

impl UavState {
    /// A short lower-case name for tables and logs.
    pub fn name(self) -> &'static str {
        match self {
            UavState::Searching => "searching",
            UavState::Negotiating => "negotiating",
            UavState::Flying => "flying",
            UavState::Executing => "executing",
            UavState::Returning => "returning",
            UavState::Disabled => "disabled",
        }
    }
}

/// One target as drawn.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SceneTarget {
    /// `k`, also its task's id.
    pub id: TaskId,
    /// Position, metres.
    pub position: DVec3,
    /// Requirement `Γ_k`, one entry per resource type.
    pub requirement: Vec<f64>,
    /// Where it stands.
    pub status: TargetStatus,
}

/// Where a target stands.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum TargetStatus {
    /// No UAV has sensed it yet.
    Undetected,
    /// Detected; its leader is negotiating or found no feasible coalition.
    Detected,
    /// A coalition is on its way or executing.
    Served,
    /// The task was completed.
    Done,
    /// The coalition executed but fell short (e.g. selfish withholding).
    Failed,
}

impl TargetStatus {
    /// A short lower-case name for tables and logs.
    pub fn name(self) -> &'static str {
        match self {
            TargetStatus::Undetected => "undetected",
            TargetStatus::Detected => "detected",
            TargetStatus::Served => "served",
            TargetStatus::Done => "done",
            TargetStatus::Failed => "failed",
        }
    }
}

/// One coalition `S_k` as drawn, with its beam links and Table 1.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SceneCoalition {
    /// `k`: the task.
    pub task: TaskId,
    /// Its leader.
    pub leader: UavId,
    /// Members, leader included, ascending.
    pub members: Vec<UavId>,
    /// Each member's relay power `P_i`, watts, in `members` order (from `comms::solve`).
    pub relay_power_w: Vec<f64>,
    /// The relay SNR at the base, linear.
    pub snr: f64,
    /// The efficiency factor (MODEL.md §9).
    pub efficiency_factor: f64,
    /// Table 1's rows: per required resource, available vs required.
    pub table: Vec<CoverageRow>,
    /// Whether the members' resources cover the task.
    pub covers: bool,
}

impl SceneCoalition {
    /// The paper's Fig. 2 label: `S1{U1,U3,U5}`.
    pub fn label(&self) -> String {
        let m: Vec<String> = self.members.iter().map(|m| format!("U{m}")).collect();
        format!("S{}{{{}}}", self.task, m.join(","))
    }

    /// The largest relay power of the coalition, watts (0 when empty).
    pub fn max_power_w(&self) -> f64 {
        self.relay_power_w.iter().copied().fold(0.0, f64::max)
    }
}

impl Scene {
    /// The UAV with `id` (UAVs are ascending by id).
    pub fn uav(&self, id: UavId) -> Option<&SceneUav> {
        self.uavs
            .binary_search_by_key(&id, |u| u.id)
            .ok()
            .map(|i| &self.uavs[i])
    }

    /// The target with `id`.
    pub fn target(&self, id: TaskId) -> Option<&SceneTarget> {
        self.targets.iter().find(|t| t.id == id)
    }

    /// The coalition of task `task`.
    pub fn coalition(&self, task: TaskId) -> Option<&SceneCoalition> {
        self.coalitions.iter().find(|c| c.task == task)
    }

    /// A synthetic swarm for benchmarks and snapshot tests: `n` UAVs on a deterministic
    /// golden-angle spiral in a field of radius `radius_m`, with one target per 10 UAVs, each served
    /// by the 10 UAVs nearest in index (so every UAV relays), powers and states varying by index.
    /// No randomness: the same `n` always gives the same scene.
    pub fn synthetic_swarm(n: usize) -> Scene {
        let radius_m = 120.0 * (n.max(1) as f64).sqrt();
        let field = Field {
            radius_m,
            altitude_min_m: 50.0,
            altitude_max_m: 150.0,
        };
        let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
        let per = 10usize;
        let n_targets = n.div_ceil(per);
        let mut uavs = Vec::with_capacity(n);
        for i in 0..n {
            let r = radius_m * ((i as f64 + 0.5) / n as f64).sqrt();
            let th = i as f64 * golden;
            let z = 50.0 + 100.0 * (((i * 7919) % 101) as f64 / 100.0);
            let task = (i / per) as TaskId + 1;
            let in_coalition = (i / per) % 4 != 3;
            let state = match i % 37 {
                0 => UavState::Disabled,
                _ if !in_coalition => UavState::Searching,
                _ if i % 3 == 0 => UavState::Flying,
                _ => UavState::Executing,
            };
            uavs.push(SceneUav {
                id: i as UavId + 1,
                position: DVec3::new(r * th.cos(), r * th.sin(), z),
                velocity: DVec3::ZERO,
                state,
                coalition: in_coalition.then_some(task),
                leader: in_coalition && i % per == 0,
                sensing_radius_m: 60.0,
                resources: vec![0.5; 3],
                credit: 1.0,
                selfish: i % 11 == 5,
            });
        }
        let mut targets = Vec::with_capacity(n_targets);
        let mut coalitions = Vec::new();
        for k in 0..n_targets {
            let members: Vec<&SceneUav> = uavs[k * per..((k + 1) * per).min(n)].iter().collect();
            let centre = members.iter().map(|u| u.position).sum::<DVec3>() / members.len() as f64;
            let in_coalition = k % 4 != 3;
            targets.push(SceneTarget {
                id: k as TaskId + 1,
                position: DVec3::new(centre.x + 30.0, centre.y - 20.0, 0.0),
                requirement: vec![1.0; 3],
                status: if in_coalition {
                    TargetStatus::Served
                } else {
                    TargetStatus::Detected
                },
            });
            if in_coalition {
                coalitions.push(SceneCoalition {
                    task: k as TaskId + 1,
                    leader: members[0].id,
                    members: members.iter().map(|u| u.id).collect(),
                    relay_power_w: members
                        .iter()
                        .map(|u| 10.0 * ((u.id % 5) as f64 + 1.0) / 5.0)
                        .collect(),
                    snr: 1.0,
                    efficiency_factor: 1.0,
                    table: Vec::new(),
                    covers: true,
                });
            }
        }
        Scene {
            time_s: 0.0,
            title: format!("synthetic swarm · {n} UAVs"),
            field,
            base: DVec3::ZERO,
            resource_names: vec!["r1".into(), "r2".into(), "r3".into()],
            uavs,
            targets,
            coalitions,
        }
    }
}

/// A sequence of scenes the window plays and `covey render --at/--every` picks from, with the
/// event log and the credit history. Trails are derived from earlier frames, not stored.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Timeline {
    /// Frames in time order.
    pub frames: Vec<Scene>,
    /// `(time_s, message)` in time order.
    pub events: Vec<(f64, String)>,
    /// `(time_s, [(uav, credit)])`: every UAV's credit after each step, ascending by UAV.
    pub credits: Vec<(f64, Vec<(UavId, f64)>)>,
}

impl Timeline {
    /// The index of the last frame at or before `time_s` (the first frame if all are later), or
    /// `None` when there are no frames.
    pub fn index_at(&self, time_s: f64) -> Option<usize> {
        if self.frames.is_empty() {
            return None;
        }
        let after = self.frames.partition_point(|f| f.time_s <= time_s + 1e-9);
        Some(after.saturating_sub(1))
    }

    /// The frame at or before `time_s`.
    pub fn at(&self, time_s: f64) -> Option<&Scene> {
        self.index_at(time_s).map(|i| &self.frames[i])
    }

    /// The positions of UAV `id` over frames `frame + 1 - len ..= frame`, oldest first: the trail
    /// drawn behind it.
    pub fn trail(&self, id: UavId, frame: usize, len: usize) -> Vec<DVec3> {
        let end = (frame + 1).min(self.frames.len());
        let start = end.saturating_sub(len);
        self.frames[start..end]
            .iter()
            .filter_map(|f| f.uav(id).map(|u| u.position))
            .collect()
    }

    /// Appends one produced step.
    pub fn push(&mut self, step: Step) {
        self.events.extend(step.events);
        self.credits.push((step.scene.time_s, step.credits));
        self.frames.push(step.scene);
    }
}

/// One step a [`SceneSource`] produces: a scene, what happened since the previous one, and the
/// credits after it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Step {
    /// The scene.
    pub scene: Scene,
    /// `(time_s, message)` events since the previous step.
    pub events: Vec<(f64, String)>,
    /// Every UAV's credit after the step, ascending by UAV.
    pub credits: Vec<(UavId, f64)>,
}

/// Produces steps one at a time, so the window can play a simulation while it runs.
pub trait SceneSource {
    /// The next step, `Ok(None)` when the source is exhausted.
    fn next_step(&mut self) -> Result<Option<Step>, SourceError>;

    /// Whether consecutive frames are one continuous flight (trails make sense) rather than
    /// independent draws (rounds mode).
    fn continuous(&self) -> bool;
}

/// Why a source could not produce its next step.
#[derive(Debug, thiserror::Error)]
pub enum SourceError {
    /// The coalition game failed.
    #[error(transparent)]
    Game(#[from] crate::game::GameError),
    /// The relay beamformer failed.
    #[error("relay powers for task {task}: {error}")]
    Comms {
        /// The coalition's task.
        task: TaskId,
        /// The solver's error.
        error: crate::comms::CommsError,
    },
    /// The simulation behind the source stopped on an error.
    #[error(transparent)]
    Simulation(Box<dyn std::error::Error + Send + Sync>),
}

/// Drains `source` into a timeline, stopping after `max_steps` steps.
pub fn collect(source: &mut dyn SceneSource, max_steps: usize) -> Result<Timeline, SourceError> {
    let mut t = Timeline::default();
    while t.frames.len() < max_steps {
        match source.next_step()? {
            Some(s) => t.push(s),
            None => break,
        }
    }
    Ok(t)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn label_is_fig2_style() {
        let c = SceneCoalition {
            task: 1,
            leader: 1,
            members: vec![1, 3, 5],
            relay_power_w: vec![1.0, 2.0, 0.5],
            snr: 1.0,
            efficiency_factor: 1.0,
            table: vec![],
            covers: true,
        };
        assert_eq!(c.label(), "S1{U1,U3,U5}");
        assert_eq!(c.max_power_w(), 2.0);
    }

    #[test]
    fn index_at_picks_the_frame_at_or_before() {
        let mut t = Timeline::default();
        for i in 1..=3 {
            let mut s = Scene::synthetic_swarm(3);
            s.time_s = i as f64;
            t.frames.push(s);
        }
        assert_eq!(t.index_at(0.5), Some(0));
        assert_eq!(t.index_at(2.0), Some(1));
        assert_eq!(t.index_at(2.5), Some(1));
        assert_eq!(t.index_at(9.0), Some(2));
        assert_eq!(t.trail(1, 2, 2).len(), 2);
        assert_eq!(Timeline::default().index_at(1.0), None);
    }

    #[test]
    fn synthetic_swarm_is_consistent() {
        let s = Scene::synthetic_swarm(1000);
        assert_eq!(s.uavs.len(), 1000);
        assert_eq!(s.targets.len(), 100);
        for c in &s.coalitions {
            assert_eq!(c.members.len(), c.relay_power_w.len());
            for m in &c.members {
                assert_eq!(s.uav(*m).unwrap().coalition, Some(c.task));
            }
        }
    }
}
