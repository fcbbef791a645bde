//! The physics-backed mission (MODEL.md §2 in flight): free UAVs search, a sensor detection
//! makes the detector a leader, the leaders negotiate through the game with positions from the
//! physics and SNR from `comms`, members fly to the target, the task is executed when every
//! member has arrived, credits are updated and the members go back to searching.
//!
//! The loop is a fixed-step event loop over a [`World`]. [`Mission::step`] calls each phase in
//! order; a phase reads the state and returns what happened or what is due (incidents,
//! detections, a negotiation's result, arrivals, executions, refills, near pairs) and the step
//! hands that to the action that applies it, so no phase calls another. The phases live in
//! `flight` (target motion, setpoints, thrust), `watch` (contacts, faults, near misses, field
//! exits) and `tasks` (detection, negotiation, arrival, execution, refill, disabling); `state`
//! holds the plain per-UAV, per-target and per-task state. Each UAV's thrust depends only on its
//! own state, so the controller runs in parallel when asked without changing a bit. All
//! iteration is in index or id order and all randomness comes from named streams, so the same
//! scenario and seed give the same event log byte for byte. This module never depends on
//! rendering.

mod arrival;
mod baseline;
mod control;
mod describe;
mod error;
mod events;
mod flight;
mod liveness;
mod messages;
mod negotiate;
mod options;
mod outcome;
mod output;
mod radio;
mod report;
mod scenes;
mod schedule;
mod search;
mod sight;
mod slots;
mod state;
mod step;
mod tasks;
mod trajectory;
mod watch;

pub use error::MissionError;
pub use events::{
    CreditChange, DisableReason, EndReason, EventLine, EventLog, Fault, HandoverReason,
    MissionEvent, Obstacle, ReleaseReason, TrustChange, EVENT_KINDS,
};
pub use messages::{KindSummary, MessageKind, MessageRow, NetworkSummary};
pub use options::{RunOptions, Threads, ThreadsError};
pub use outcome::{Outcome, TargetOutcome};
pub use report::{
    member_rows, task_rows, CoalitionSizeRow, Finished, NeverAppeared, Summary, TaskCsvRow,
    TaskMemberRow, TaskRecord, TimeseriesRow, UavCredit, UavTrust,
};
pub use scenes::{scene_of, MissionScenes};
pub use schedule::{Cadence, Clock, Phase, PhaseTimes, PROXIMITY_CHECK_HZ, SCHEDULE};
pub use search::{footprint_m, random_point, Lawnmower, Sweep};
pub use state::{
    ActiveTask, Approaching, ImpactTally, MissionTarget, MissionUav, SearcherWatch, TargetProgress,
    UavActivity,
};
pub use trajectory::{TrajectoryLog, TrajectoryRow, UavState, TRAJECTORIES_AUTO_MAX_UAVS};

use crate::game::{CustomMethod, Former, Method};
use crate::model::{TaskId, UavId};
use crate::physics::World;
use crate::scenario::Scenario;
use crate::scenario::{Approach, CollisionPolicy, SearchPattern};
use glam::DVec3;
use state::{NearPair, TargetIx, UavIx};
use std::collections::{BTreeMap, BTreeSet};
use std::sync::Arc;

/// What the mission has counted so far.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Totals {
    /// UAV–UAV and UAV–ground/mast collisions, searching UAVs included.
    pub collisions: u64,
    /// Their relative speeds at impact (those Rapier gave a contact manifold for).
    pub impacts: ImpactTally,
    /// Near misses.
    pub near_misses: u64,
    /// Tasks executed with every requirement met.
    pub completed: u32,
    /// Executions that fell short.
    pub failed: u32,
    /// Members (leaders included) of the coalitions formed, and how many of them lacked line
    /// of sight to the target or to the base when they formed (MODEL.md §8b; counted only in a
    /// world with obstacles).
    pub formed_members: u64,
    /// … of which NLOS on some link.
    pub formed_nlos: u64,
}

/// A running mission.
pub struct Mission {
    scenario: Arc<Scenario>,
    options: RunOptions,
    /// The caller's formation method, used instead of the scenario's `game.method` when set.
    custom: Option<CustomMethod>,
    /// Whether agreed coalitions keep why they are what they are ([`ActiveTask::why`]; for the
    /// scenes that draw it, not the runs that only write files).
    explain: bool,
    world: World,
    /// The fleet, in id order.
    uavs: Vec<MissionUav>,
    /// The targets, in id order.
    targets: Vec<MissionTarget>,
    /// Tasks being handled, by id.
    active: BTreeMap<TaskId, ActiveTask>,
    uav_index: BTreeMap<UavId, usize>,
    appear_order: Vec<usize>,
    appeared: usize,
    /// The physics step and every phase's cadence.
    clock: Clock,
    totals: Totals,
    detected: BTreeSet<TaskId>,
    sensor_radius_m: f64,
    /// Each UAV's hardest impact so far (relative speed at the contact, m/s; 0: none).
    hardest_impact_mps: Vec<f64>,
    rotors: control::Rotors,
    /// The searching fleet's layers (MODEL.md §2d).
    layers: state::Layers,
    /// The phases' wall times, when timed (`covey run --bench`).
    timing: schedule::Timing,
    ended: Option<EndReason>,
    /// Tasks waiting for the next negotiation and the retry clock.
    queue: state::NegotiationQueue,
    /// The controller's per-step buffers.
    buffers: state::ControlBuffers,
    /// What the sensors and the proximity check keep between steps.
    sensing: state::Sensing,
    /// What the mission emits: its events, trajectory samples, executed tasks and timeseries.
    out: state::Outputs,
    /// The radio the negotiation goes through (`network.model = "radio"`; `None`: ideal).
    radio: Option<radio::RadioNet>,
}

impl Mission {
    /// Sets up the mission of `scenario`: the fleet placed and drawn as in round 0, the bodies
    /// in a Rapier world, the search plans, and `log` as the event sink.
    pub fn new(scenario: &Scenario, options: RunOptions, log: EventLog) -> Mission {
        let scenario = Arc::new(scenario.clone());
        let (bodies, uavs, layers) = state::fleet(&scenario);
        let targets = state::targets(&scenario);
        let ps = scenario.physics();
        let mut world = World::with_models(ps, scenario.field().radius_m, &bodies);
        world.add_base(scenario.base().position);
        world.add_obstacles(scenario.shared_obstacles());
        let n = uavs.len();
        let rotors = control::Rotors::new(&world, n, ps.gravity_mps2);
        let mut appear_order: Vec<usize> = (0..targets.len()).collect();
        appear_order.sort_by(|&a, &b| {
            targets[a]
                .appear_s
                .total_cmp(&targets[b].appear_s)
                .then(targets[a].id.cmp(&targets[b].id))
        });
        let mut m = Mission {
            options,
            custom: None,
            explain: false,
            world,
            uav_index: uavs
                .iter()
                .enumerate()
                .map(|(i, u)| (u.uav.id, i))
                .collect(),
            sensor_radius_m: uavs.iter().map(|u| u.sensor.reach_m()).fold(0.0, f64::max),
            hardest_impact_mps: vec![0.0; n],
            rotors,
            layers,
            uavs,
            targets,
            active: BTreeMap::new(),
            appear_order,
            appeared: 0,
            clock: Clock::new(ps),
            totals: Totals::default(),
            detected: BTreeSet::new(),
            timing: Default::default(),
            ended: None,
            scenario: Arc::clone(&scenario),
            queue: state::NegotiationQueue {
                negotiation_close_s: None,
                to_negotiate: BTreeSet::new(),
                retry_due: false,
                retry_clock: false,
                next_retry_s: scenario.mission().retry_interval_s,
                attempt: 0,
                filtered_once: BTreeSet::new(),
            },
            buffers: state::ControlBuffers {
                commands: vec![control::Command::Off; n],
                rotor_commands: Vec::with_capacity(n),
                positions: Vec::with_capacity(n),
                velocities: Vec::with_capacity(n),
                service: vec![DVec3::ZERO; n],
                controlled_tasks: Vec::new(),
            },
            sensing: state::Sensing {
                in_range: BTreeSet::new(),
                near: BTreeMap::new(),
                sight_cache: Default::default(),
            },
            out: state::Outputs {
                log,
                trajectories: TrajectoryLog::off(),
                records: Vec::new(),
                timeseries: Vec::new(),
                timeseries_next_s: 0.0,
            },
            radio: None,
        };
        let net = scenario.network();
        if net.model == crate::network::NetworkModel::Radio {
            let nlos = scenario
                .comms()
                .nlos_loss_db
                .unwrap_or(crate::comms::NLOS_LOSS_DB);
            if let Some(r) = net.radio(nlos) {
                let positions = (0..n).map(|i| m.world.uav_position(i)).collect();
                let j = scenario.resources().len();
                m.radio = Some(radio::RadioNet::new(*net, r, positions, j, scenario.seed()));
            }
        }
        for i in 0..m.uavs.len() {
            m.next_search_setpoint(i, true);
        }
        m
    }

    /// Sim time now, seconds: the steps taken × `physics.dt_s`, to the microsecond (so a time
    /// prints as `13.804167`, not `13.804166666666665`: the shortest text that names its step,
    /// for any step of 2 µs or more).
    pub fn time_s(&self) -> f64 {
        self.time_after(self.world.steps())
    }

    /// The sim time after `steps` steps, to the microsecond ([`Mission::time_s`]).
    fn time_after(&self, steps: u64) -> f64 {
        self.clock.time_after(steps)
    }

    /// The physics step, seconds (the mission's [`Clock`], the one place it reads
    /// `physics.dt_s`).
    pub fn dt_s(&self) -> f64 {
        self.clock.dt_s()
    }

    /// The physics world.
    pub fn world(&self) -> &World {
        &self.world
    }

    /// The scenario.
    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }

    /// How the mission runs.
    pub fn options(&self) -> &RunOptions {
        &self.options
    }

    /// The formation method of covey's the leaders use: the scenario's `game.method`.
    fn method(&self) -> Method {
        self.scenario.game().method
    }

    /// This mission with its leaders forming coalitions by `custom` instead of the scenario's
    /// `game.method` (`covey.run(..., method=f)` from Python).
    pub fn with_method(mut self, custom: CustomMethod) -> Mission {
        self.custom = Some(custom);
        self
    }

    /// This mission with every agreed coalition's explanation kept in [`ActiveTask::why`] (the
    /// window's "why this coalition"; [`MissionScenes`] asks for it).
    pub fn explaining(mut self) -> Mission {
        self.explain = true;
        self
    }

    /// How the leaders form coalitions.
    pub fn former(&self) -> Former<'_> {
        match &self.custom {
            Some(c) => c.former(),
            None => self.method().former(),
        }
    }

    /// The name of the formation method, as the outputs record it.
    pub fn method_name(&self) -> &str {
        match &self.custom {
            Some(c) => &c.name,
            None => self.method().name(),
        }
    }

    /// Position of UAV `i` (fleet order), metres.
    pub fn uav_position(&self, i: usize) -> DVec3 {
        self.world.uav_position(i)
    }

    /// Velocity of UAV `i` (fleet order), m/s.
    pub fn uav_velocity(&self, i: usize) -> DVec3 {
        self.world.uav_velocity(i)
    }

    /// Why the mission ended, once it has.
    pub fn ended(&self) -> Option<EndReason> {
        self.ended
    }

    /// `f()`, its wall time added to the line-of-sight phase while profiling.
    fn sighted<T>(&self, f: impl FnOnce() -> T) -> T {
        self.timing.part(schedule::Part::Sight, f)
    }

    /// The end-of-run summary (deterministic: no wall-clock figures).
    pub fn summary(&self) -> Summary {
        Summary::new(self)
    }

    /// Takes UAV `id` out of the mission now, as a hardware fault would: its thrust is cut, a
    /// `disabled` event is logged with `reason` and its coalition re-forms without it. Returns
    /// false when no such UAV is active.
    pub fn inject_fault(&mut self, id: UavId, reason: &str) -> bool {
        match self.uav_index.get(&id).copied() {
            Some(i) if !self.disabled(i) => {
                let t = self.time_s();
                self.disable(i, t, DisableReason::Injected(reason.to_string()));
                true
            }
            _ => false,
        }
    }

    /// The active task with id `task`.
    pub fn task(&self, task: TaskId) -> Option<&ActiveTask> {
        self.active.get(&task)
    }

    /// The active task with id `task`, to change past the game's rules: for tests of the
    /// mission's fault paths (slots crossed on purpose), never for a run a user makes.
    #[doc(hidden)]
    pub fn task_mut_unchecked(&mut self, task: TaskId) -> Option<&mut ActiveTask> {
        self.active.get_mut(&task)
    }

    /// The tasks being handled, by id.
    pub fn active_tasks(&self) -> &BTreeMap<TaskId, ActiveTask> {
        &self.active
    }

    /// The fleet, in fleet order.
    pub fn uavs(&self) -> &[MissionUav] {
        &self.uavs
    }

    /// The targets, in id order.
    pub fn targets(&self) -> &[MissionTarget] {
        &self.targets
    }

    /// The tasks executed so far, in order.
    pub fn records(&self) -> &[TaskRecord] {
        &self.out.records
    }

    /// The timeseries so far.
    pub fn timeseries(&self) -> &[TimeseriesRow] {
        &self.out.timeseries
    }

    /// What the mission has counted so far.
    pub fn totals(&self) -> Totals {
        self.totals
    }

    /// UAV `i`'s (fleet order) hardest impact so far: the largest relative speed of its
    /// collisions, m/s (0 when it has had none).
    pub fn hardest_impact_mps(&self, i: usize) -> f64 {
        self.hardest_impact_mps[i]
    }

    /// Physics steps UAV `i`'s rotors spent with one at its thrust limit (0 for the point
    /// model).
    pub fn rotor_saturated_steps(&self, i: usize) -> u64 {
        self.rotors.saturated_steps[i]
    }

    /// Ids of the targets ever detected.
    pub fn detected(&self) -> &BTreeSet<TaskId> {
        &self.detected
    }
}
