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
mod outcome;
mod report;
mod scenes;
mod schedule;
mod search;
mod sight;
mod slots;
mod state;
mod tasks;
mod trajectory;
mod watch;

pub use error::MissionError;
pub use events::{
    CreditChange, DisableReason, EndReason, EventLine, EventLog, Fault, HandoverReason,
    MissionEvent, Obstacle, ReleaseReason, TrustChange, EVENT_KINDS,
};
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

/// How to run a mission.
#[derive(Clone, Debug, Default)]
pub struct RunOptions {
    /// Threads for the per-UAV controller (one: no thread pool).
    pub threads: Threads,
}

/// The per-UAV controller's worker threads, counted and started once ([`Threads::new`]): a
/// count outside the limit or a pool the system refuses is an error there, never a mission
/// that quietly runs on one thread.
#[derive(Clone, Debug)]
pub struct Threads {
    n: usize,
    pool: Option<Arc<rayon::ThreadPool>>,
}

impl Default for Threads {
    fn default() -> Self {
        Threads { n: 1, pool: None }
    }
}

/// Why [`Threads::new`] refused.
#[derive(Debug, thiserror::Error)]
pub enum ThreadsError {
    /// Outside the limit ([`crate::scenario::limits::check_threads`]).
    #[error("{0}")]
    Count(String),
    /// The system would not start the threads.
    #[error("could not start {n} threads: {source}")]
    Pool {
        /// Threads asked for.
        n: usize,
        /// Rayon's reason.
        #[source]
        source: rayon::ThreadPoolBuildError,
    },
}

impl Threads {
    /// `n` threads, checked against the limit and started (none for one thread).
    pub fn new(n: usize) -> Result<Threads, ThreadsError> {
        crate::scenario::limits::check_threads(n).map_err(ThreadsError::Count)?;
        if n == 1 {
            return Ok(Threads::default());
        }
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .map_err(|source| ThreadsError::Pool { n, source })?;
        Ok(Threads {
            n,
            pool: Some(Arc::new(pool)),
        })
    }

    /// How many.
    pub fn count(&self) -> usize {
        self.n
    }

    /// The pool, when more than one.
    pub(crate) fn pool(&self) -> Option<&rayon::ThreadPool> {
        self.pool.as_deref()
    }
}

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

/// The two moments of a step: its start and its end (after Rapier's step).
#[derive(Clone, Copy, Debug)]
struct Moments {
    now: f64,
    next: f64,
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
    pub uavs: Vec<MissionUav>,
    /// The targets, in id order.
    pub targets: Vec<MissionTarget>,
    /// Tasks being handled, by id.
    pub active: BTreeMap<TaskId, ActiveTask>,
    /// Tasks finished (executed), in order.
    pub records: Vec<TaskRecord>,
    /// The timeseries so far.
    pub timeseries: Vec<TimeseriesRow>,
    /// The event log.
    log: EventLog,
    /// Where trajectory samples go (off unless [`Mission::record_trajectories`]).
    trajectories: TrajectoryLog,
    uav_index: BTreeMap<UavId, usize>,
    appear_order: Vec<usize>,
    appeared: usize,
    /// `(target, uav)` pairs within the largest sensing radius, from Rapier's sensors.
    in_range: BTreeSet<(TargetIx, UavIx)>,
    negotiation_close_s: Option<f64>,
    to_negotiate: BTreeSet<TaskId>,
    retry_due: bool,
    /// When waiting leaders are next retried by the clock (`mission.retry_interval_s`).
    next_retry_s: f64,
    attempt: u32,
    /// UAVs the event log has already reported as filtered out of some task's bidders.
    filtered_once: BTreeSet<UavId>,
    /// Pairs of UAVs within the safety distance (the lower first) and their closest gap.
    near: BTreeMap<(UavIx, UavIx), NearPair>,
    /// The physics step and every phase's cadence.
    clock: Clock,
    timeseries_next_s: f64,
    totals: Totals,
    detected: BTreeSet<TaskId>,
    sensor_radius_m: f64,
    commands: Vec<control::Command>,
    rotor_commands: Vec<Option<crate::physics::RotorCommand>>,
    /// Each UAV's hardest impact so far (relative speed at the contact, m/s; 0: none).
    hardest_impact_mps: Vec<f64>,
    rotors: control::Rotors,
    /// The searching fleet's layers (MODEL.md §2d).
    layers: state::Layers,
    positions: Vec<DVec3>,
    velocities: Vec<DVec3>,
    /// Each committed UAV's service point, as placed at the last control step.
    service: Vec<DVec3>,
    /// The tasks whose service points the last control step placed.
    controlled_tasks: Vec<TaskId>,
    /// The phases' wall times, when timed (`covey run --bench`).
    timing: schedule::Timing,
    /// The sensor's line-of-sight casts of this control step.
    sight_cache: std::sync::Mutex<sight::SightCache>,
    ended: Option<EndReason>,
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
            commands: vec![control::Command::Off; n],
            rotor_commands: Vec::with_capacity(n),
            hardest_impact_mps: vec![0.0; n],
            rotors,
            layers,
            positions: Vec::with_capacity(n),
            velocities: Vec::with_capacity(n),
            service: vec![DVec3::ZERO; n],
            controlled_tasks: Vec::new(),
            uavs,
            targets,
            active: BTreeMap::new(),
            records: Vec::new(),
            timeseries: Vec::new(),
            log,
            trajectories: TrajectoryLog::off(),
            appear_order,
            appeared: 0,
            in_range: BTreeSet::new(),
            negotiation_close_s: None,
            to_negotiate: BTreeSet::new(),
            retry_due: false,
            next_retry_s: scenario.mission().retry_interval_s,
            attempt: 0,
            filtered_once: BTreeSet::new(),
            near: BTreeMap::new(),
            clock: Clock::new(ps),
            timeseries_next_s: 0.0,
            totals: Totals::default(),
            detected: BTreeSet::new(),
            timing: Default::default(),
            sight_cache: Default::default(),
            ended: None,
            scenario: Arc::clone(&scenario),
        };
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

    /// Runs until sim time `until_s` (or the scenario's duration, or the end of the mission),
    /// calling `progress` about every simulated second.
    pub fn run(
        &mut self,
        until_s: Option<f64>,
        progress: impl FnMut(&Mission),
    ) -> Result<(), MissionError> {
        self.run_until_stopped(until_s, || false, progress)
    }

    /// [`Mission::run`] that also asks `stop` before every step: once it says true the mission
    /// ends there as [`EndReason::Interrupted`], its last timeseries row and `end` event written
    /// as at any other end (`covey run` on SIGINT/SIGTERM).
    pub fn run_until_stopped(
        &mut self,
        until_s: Option<f64>,
        stop: impl Fn() -> bool + Sync,
        mut progress: impl FnMut(&Mission),
    ) -> Result<(), MissionError> {
        if let Some(u) = until_s.filter(|u| !(u.is_finite() && *u >= 0.0)) {
            return Err(MissionError::BadUntil { until_s: u });
        }
        let end = until_s.unwrap_or(self.scenario.mission().duration_s);
        let dt = self.dt_s();
        let per_second = self.clock.second_every();
        while self.ended.is_none() {
            if self.time_s() + 0.5 * dt >= end {
                self.finish(EndReason::Duration);
                break;
            }
            if stop() {
                self.finish(EndReason::Interrupted);
                break;
            }
            // A negotiation asked to stop midway leaves no coalition of it: the mission ends at
            // this step, interrupted.
            match self.step_asking(Some(crate::game::StopCheck(&stop))) {
                Err(MissionError::Game {
                    source: crate::game::GameError::Stopped,
                    ..
                }) => {
                    self.finish(EndReason::Interrupted);
                    break;
                }
                r => r?,
            }
            if self.world.steps() % per_second == 0 {
                progress(self);
            }
        }
        Ok(())
    }

    /// Advances one physics step and reacts to it, phase by phase.
    pub fn step(&mut self) -> Result<(), MissionError> {
        self.step_asking(None)
    }

    /// [`Mission::step`] whose negotiation asks `stop` before every merge-and-split move and
    /// request round ([`GameError::Stopped`] when it says stop): every phase of [`SCHEDULE`]
    /// that its cadence makes due, in order, each timed by the one wrapper.
    fn step_asking(
        &mut self,
        stop: Option<crate::game::StopCheck<'_>>,
    ) -> Result<(), MissionError> {
        let steps = self.world.steps();
        let at = Moments {
            now: self.time_s(),
            next: self.time_after(steps + 1),
        };
        for (phase, cadence) in SCHEDULE {
            // Phases after Rapier's step count the step it took.
            if !self.clock.due(cadence, self.world.steps()) {
                continue;
            }
            let started = self.timing.start();
            let done = self.phase(phase, at, stop);
            self.timing.phase(phase, started);
            done?;
        }
        self.timing.end_step();
        Ok(())
    }

    /// Runs `phase` of the step from `at.now` to `at.next`.
    fn phase(
        &mut self,
        phase: Phase,
        at: Moments,
        stop: Option<crate::game::StopCheck<'_>>,
    ) -> Result<(), MissionError> {
        let t = at.next;
        match phase {
            Phase::Targets => {
                self.appear_targets(at.now);
                self.move_targets(at.now, self.dt_s())?;
            }
            Phase::Controls => {
                for fault in self.apply_controls() {
                    self.apply_incident(at.now, fault);
                }
            }
            Phase::Rotors => {
                if self.rotors.any() {
                    self.drive_rotors();
                }
            }
            Phase::Physics => self.world.step(),
            Phase::Sensors => {
                let mut lost = None;
                for incident in self.incidents() {
                    if let watch::Incident::Fault {
                        uav,
                        fault: Fault::Quarantined,
                    } = incident
                    {
                        lost = lost.or(Some(self.uavs[uav].uav.id));
                    }
                    self.apply_incident(t, incident);
                }
                if let Some(uav) = lost {
                    return Err(MissionError::NonFinite { t_s: t, uav });
                }
                for detection in self.detections() {
                    self.start_task(t, detection);
                }
            }
            Phase::Game => {
                if self.negotiation_due(t) {
                    let tasks = self.take_negotiation();
                    if !tasks.is_empty() {
                        let attempt = self.begin_attempt();
                        let agreed = self.negotiation(t, &tasks, attempt, stop)?;
                        self.apply_negotiation(t, agreed)?;
                    }
                }
                for arrival in self.arrivals() {
                    self.arrive(t, arrival);
                }
                for task in self.executions_due(t) {
                    self.execute(task, t);
                }
            }
            Phase::Proximity => {
                let proximity = self.proximity();
                self.apply_crossings(t, &proximity.crossings);
                for i in self.refills_due() {
                    self.refill(t, i);
                }
                self.apply_near(t, &proximity.near);
                let approaches = self.approaches();
                for stuck in self.track_approaches(t, &approaches) {
                    self.apply_stuck(t, stuck)?;
                }
                if self.retry_timer_due(t) {
                    self.retry_now(t);
                }
            }
            Phase::Misses => {
                let misses = self.sensor_misses();
                self.apply_misses(&misses);
            }
            Phase::Records => self.record(t),
        }
        Ok(())
    }

    /// The records of the step ending at `t`: a timeseries row and trajectory samples when
    /// due, and the end once every target is settled (`mission.end_when_done`).
    fn record(&mut self, t: f64) {
        if t + 1e-9 >= self.timeseries_next_s {
            self.timeseries.push(self.row(t));
            self.timeseries_next_s += self.scenario.mission().timeseries_interval_s;
        }
        if self.trajectories.due(t) {
            let rows: Vec<TrajectoryRow> = self.trajectory_rows(t).collect();
            self.trajectories.write(rows);
        }
        if self.scenario.mission().end_when_done
            && self.appeared == self.targets.len()
            && self
                .targets
                .iter()
                .all(|x| matches!(x.progress, TargetProgress::Done | TargetProgress::Abandoned))
        {
            let abandoned = self
                .targets
                .iter()
                .any(|x| x.progress == TargetProgress::Abandoned);
            self.finish(if abandoned {
                EndReason::AllTargetsSettled
            } else {
                EndReason::AllTargetsDone
            });
        }
    }

    /// `f()`, its wall time added to the line-of-sight phase while profiling.
    fn sighted<T>(&self, f: impl FnOnce() -> T) -> T {
        self.timing.part(schedule::Part::Sight, f)
    }

    /// Hands a sample of every UAV to `out` every `mission.trajectory_interval_s` from now on.
    pub fn record_trajectories(&mut self, out: Box<dyn crate::io::sink::RowSink<TrajectoryRow>>) {
        self.trajectories = TrajectoryLog::to(out, self.scenario.mission().trajectory_interval_s);
    }

    /// Events from now on go to `log` (the one given to [`Mission::new`] is dropped).
    pub fn set_log(&mut self, log: EventLog) {
        self.log = log;
    }

    /// The event log.
    pub fn log(&self) -> &EventLog {
        &self.log
    }

    /// The event log, to take the events it keeps ([`EventLog::drain_kept`]).
    pub fn log_mut(&mut self) -> &mut EventLog {
        &mut self.log
    }

    /// Ends the mission's streams (events, trajectories): each flushed and closed, the first
    /// write error of each returned (`(events, trajectories)`); the log keeps its count.
    pub fn close_streams(&mut self) -> (std::io::Result<()>, std::io::Result<()>) {
        let events = self.log.finish();
        let count = self.log.count();
        self.log = EventLog::counted(count);
        (events, self.trajectories.finish())
    }

    /// What the finished mission hands its tables: the timeseries, the executed tasks and the
    /// summary (taken out of the mission; call once, at the end).
    pub fn finished(&mut self) -> Finished {
        Finished {
            summary: self.summary(),
            timeseries: std::mem::take(&mut self.timeseries),
            records: std::mem::take(&mut self.records),
        }
    }

    fn trajectory_rows(&self, t: f64) -> impl Iterator<Item = TrajectoryRow> + '_ {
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

    fn finish(&mut self, reason: EndReason) {
        if self.ended.is_some() {
            return;
        }
        let t = self.time_s();
        self.timeseries.push(self.row(t));
        self.log.push(
            t,
            MissionEvent::End {
                reason,
                completed: self.totals.completed,
                failed: self.totals.failed,
            },
        );
        self.ended = Some(reason);
    }

    fn row(&self, t: f64) -> TimeseriesRow {
        let mut r = TimeseriesRow {
            t_s: t,
            ..Default::default()
        };
        for u in &self.uavs {
            match u.activity {
                UavActivity::Searching => r.searching += 1,
                UavActivity::Leading(_) => r.leading += 1,
                UavActivity::Waiting(_) => r.waiting += 1,
                UavActivity::Flying(_) => r.flying += 1,
                UavActivity::Serving(_) => r.serving += 1,
                UavActivity::Returning => r.returning += 1,
                UavActivity::Disabled => r.disabled += 1,
            }
        }
        r.open_tasks = self
            .targets
            .iter()
            .filter(|x| {
                matches!(
                    x.progress,
                    TargetProgress::Undetected | TargetProgress::Detected | TargetProgress::Served
                )
            })
            .count() as u32;
        r.detected = self.detected.len() as u32;
        r.completed = self.totals.completed;
        r.failed = self.totals.failed;
        r.collisions = self.totals.collisions;
        r.near_misses = self.totals.near_misses;
        r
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
