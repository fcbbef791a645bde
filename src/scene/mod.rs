//! The GPU-free snapshot of what to draw (STYLE.md's house: `scene ─► render`).
//!
//! A [`Scene`] is plain data: where every UAV and target is at one instant, what each UAV is doing,
//! which coalitions exist with their Table 1 rows, relay powers and SNR. A [`Timeline`] is a
//! sequence of scenes with the event log and the credit history; a [`SceneSource`] produces scenes
//! one at a time so a live simulation can feed the window (`timeline.rs`); a [`FrameSchedule`] says
//! which of them `covey render --at/--every` draws (`schedule.rs`); [`Scene::synthetic_swarm`] makes
//! test and benchmark scenes (`synthetic.rs`). Rounds mode fills them through
//! [`crate::rounds::RoundScenes`]; the mission fills them from the physics world.
//!
//! This module must never depend on wgpu, winit or egui: the renderer reads it, not the reverse.

mod schedule;
mod synthetic;
mod timeline;

pub use schedule::{frame_file_name, Due, FrameSchedule, NoFrames, When, FRAME_FILES};
pub use timeline::{collect, Colours, Evidence, Mark, SceneSource, SourceError, Step, Timeline};

use crate::game::{CoverageRow, Explanation, Terms};
use crate::model::{Base, Field, ResourceType, TaskId, UavId};
use crate::physics::Obstacles;
use glam::DVec3;
use serde::Serialize;
use std::sync::Arc;

fn no_obstacles(o: &Arc<Obstacles>) -> bool {
    o.is_empty()
}

fn obstacle_list<S: serde::Serializer>(o: &Arc<Obstacles>, s: S) -> Result<S::Ok, S::Error> {
    o.list().serialize(s)
}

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
    /// The static obstacles (MODEL.md §8b), the scenario's own (shared, with their BVH: no
    /// frame copies or rebuilds them); written as their list.
    #[serde(skip_serializing_if = "no_obstacles", serialize_with = "obstacle_list")]
    pub obstacles: Arc<Obstacles>,
    /// The UAVs' mean hull radius, metres (the scenario's): what the drawn glyphs are enlarged
    /// from ([`crate::render::geometry::uav_enlargement`]). Not written: it is the scenario's.
    #[serde(skip)]
    pub uav_radius_m: f64,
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
    /// Its sensor (MODEL.md §2b).
    pub sensor: crate::model::Sensor,
    /// Resource vector `r_i`, one entry per resource type.
    pub resources: Vec<f64>,
    /// Cooperation credit `C_i`.
    pub credit: f64,
    /// Whether it is selfish.
    pub selfish: bool,
    /// A quadrotor's attitude, `world_from_body` (`None`: the point model, whose attitude is
    /// not simulated, or rounds mode).
    pub attitude: Option<glam::DQuat>,
}

crate::names::closed_set! {
    /// What a UAV is doing.
    #[derive(Clone, Copy, Debug, PartialEq, Eq)]
    pub enum UavState {
        /// Searching the field; in no coalition.
        Searching = "searching",
        /// A leader or bidder in a negotiation that has not formed a coalition.
        Negotiating = "negotiating",
        /// A coalition member flying to its target.
        Flying = "flying",
        /// A coalition member executing its task (and relaying).
        Executing = "executing",
        /// Flying back to the base.
        Returning = "returning",
        /// Out of action (collision, no energy): drawn dimmed.
        Disabled = "disabled",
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

crate::names::closed_set! {
    /// Where a target stands.
    #[derive(Clone, Copy, Debug, PartialEq, Eq)]
    pub enum TargetStatus {
        /// No UAV has sensed it yet.
        Undetected = "undetected",
        /// Detected; its leader is negotiating or found no feasible coalition.
        Detected = "detected",
        /// A coalition is on its way or executing.
        Served = "served",
        /// The task was completed.
        Done = "done",
        /// The coalition executed but fell short (e.g. selfish withholding).
        Failed = "failed",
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
    /// Per resource type, what the members delivered once the task was executed (`None`
    /// before, and in a mission's frames): Table 1's `available` is what they committed.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub delivered: Option<Vec<f64>>,
    /// Whether the members' resources cover the task.
    pub covers: bool,
    /// `v(S_k)` and its weighted terms (the numbers `covey solve` reports).
    pub value: f64,
    /// The terms of `value`.
    pub terms: Terms,
    /// Why the coalition is what it is: its candidates' fates and the formation's steps.
    pub why: Option<Explanation>,
    /// Its colour slot (an index into the renderer's coalition palette): the task's own
    /// ([`SceneCoalition::own_colour`]) unless a coalition alive at the same time holds it, so
    /// coalitions on screen together never share a colour ([`crate::scene::Timeline::push`]
    /// assigns them; a scene built alone keeps the task's own).
    pub colour: u32,
}

impl SceneCoalition {
    /// Coalitions' own colour slots cycle through this many (the renderer's base palette).
    pub const OWN_COLOURS: u32 = 10;

    /// The colour slot coalition `S_k` takes when no coalition alive beside it holds it:
    /// `(k − 1) mod 10`.
    pub fn own_colour(task: TaskId) -> u32 {
        task.get().wrapping_sub(1) % Self::OWN_COLOURS
    }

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
    /// The frame of a scene at `time_s`: its title, the field, the base and the resource names,
    /// with no UAV, target or coalition yet (the mission and rounds sources build theirs on it);
    /// `uav_radius_m` the fleet's mean hull radius.
    pub fn header(
        time_s: f64,
        title: String,
        field: Field,
        base: &Base,
        resources: &[ResourceType],
        obstacles: Arc<Obstacles>,
        uav_radius_m: f64,
    ) -> Scene {
        Scene {
            obstacles,
            uav_radius_m,
            time_s,
            title,
            field,
            base: base.position,
            resource_names: resources.iter().map(|r| r.name.clone()).collect(),
            uavs: Vec::new(),
            targets: Vec::new(),
            coalitions: Vec::new(),
        }
    }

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
}

#[cfg(test)]
mod tests {
    use super::*;
    #[allow(unused_imports)]
    use crate::model::{TaskId, UavId};

    #[test]
    fn label_is_fig2_style() {
        let c = SceneCoalition {
            task: TaskId(1),
            leader: UavId(1),
            members: vec![UavId(1), UavId(3), UavId(5)],
            relay_power_w: vec![1.0, 2.0, 0.5],
            snr: 1.0,
            efficiency_factor: 1.0,
            table: vec![],
            delivered: None,
            covers: true,
            value: 1.0,
            terms: Terms::default(),
            why: None,
            colour: 0,
        };
        assert_eq!(c.label(), "S1{U1,U3,U5}");
        assert_eq!(c.max_power_w(), 2.0);
    }
}
