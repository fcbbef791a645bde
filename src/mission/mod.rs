//! The physics-backed mission (MODEL.md §2 in flight): free UAVs search, a sensor detection
//! makes the detector a leader, the leaders negotiate through the game with positions from the
//! physics and SNR from `comms`, members fly to the target, the task is executed when every
//! member has arrived, credits are updated and the members go back to searching.
//!
//! The loop is a fixed-step event loop over a [`World`](crate::physics::World): each step moves
//! the targets, computes every UAV's thrust (in parallel when asked: each UAV's force depends
//! only on its own state, so the thread count never changes a bit), steps Rapier, and reacts
//! to what Rapier reported (sensor entries, contacts, quarantined bodies). All iteration is in
//! index or id order and all randomness comes from named streams, so the same scenario and seed
//! give the same event log byte for byte. This module never depends on rendering.

mod events;
mod output;
mod report;
mod scenes;
mod search;

pub use events::{EventLog, MissionEvent};
pub use output::{bench, peak_rss_bytes, run_to_dir, BenchReport, RunError};
pub use report::{timeseries_csv, CoalitionSizeRow, Summary, TaskRecord, TimeseriesRow};
pub use scenes::{scene_of, MissionScenes};
pub use search::{footprint_m, lawnmower, random_point};
pub use crate::scenario::{Approach, CollisionPolicy, MissionSettings, SearchPattern};

use crate::comms::{self, Relay};
use crate::game::{
    execute, form_coalitions, update_credits, Channels, Coalition, CoverageRow, GameError, Method,
    NegotiationEvent, Problem,
};
use crate::model::{Behaviour, Task, TaskId, Uav, UavId};
use crate::physics::{thrust, Contact, FlightLimits, UavBody, World};
use crate::rng::{self, Purpose};
use crate::scenario::{Motion, Scenario};
use glam::DVec3;
use rand_chacha::ChaCha8Rng;
use std::collections::{BTreeMap, BTreeSet};

/// Near misses and field exits are checked at this rate, Hz (a query per committed UAV).
pub const PROXIMITY_CHECK_HZ: f64 = 20.0;

/// Why a mission stopped early.
#[derive(Debug, thiserror::Error)]
pub enum MissionError {
    /// A formation failed (a game error: an inconsistent problem, a solver failure).
    #[error("at t = {t_s:.3} s, forming the coalition of task {task}: {source}")]
    Game {
        /// Sim time.
        t_s: f64,
        /// The first task of the negotiation.
        task: TaskId,
        /// What failed.
        #[source]
        source: GameError,
    },
}

/// How to run a mission.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RunOptions {
    /// The formation method the leaders use.
    pub method: Method,
    /// Threads for the per-UAV controller (1: no thread pool).
    pub threads: usize,
}

impl Default for RunOptions {
    fn default() -> Self {
        RunOptions {
            method: Method::MergeSplit,
            threads: 1,
        }
    }
}

/// What a UAV is doing.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, serde::Serialize)]
#[serde(tag = "state", content = "task", rename_all = "snake_case")]
pub enum UavState {
    /// Sweeping the field.
    Searching,
    /// Detected a target and leads its task; negotiating.
    Leading(TaskId),
    /// Leads a task whose best coalition was infeasible; waits for UAVs to free up.
    Waiting(TaskId),
    /// Flying to its service point.
    Flying(TaskId),
    /// At its service point, waiting for the other members.
    Serving(TaskId),
    /// Flying back to the base to refill.
    Returning,
    /// Out of the mission.
    Disabled,
}

impl UavState {
    /// The task it is committed to, if any.
    pub fn task(self) -> Option<TaskId> {
        match self {
            UavState::Leading(t)
            | UavState::Waiting(t)
            | UavState::Flying(t)
            | UavState::Serving(t) => Some(t),
            _ => None,
        }
    }
}

/// What a target is doing.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum TargetState {
    /// Not yet appeared.
    Pending,
    /// In the field, not detected (or detected again after a shortfall).
    Undetected,
    /// Detected; its leader is negotiating or waiting.
    Detected,
    /// A coalition is on its way or serving it.
    Served,
    /// Executed with every requirement met.
    Done,
}

/// One UAV of the mission.
#[derive(Clone, Debug)]
pub struct MissionUav {
    /// Its id.
    pub id: UavId,
    /// What it is doing.
    pub state: UavState,
    /// Remaining resources, per type.
    pub resources: Vec<f64>,
    /// What it started with (refills restore it).
    pub start_resources: Vec<f64>,
    /// `v_i`, m/s.
    pub speed_mps: f64,
    /// `P_i^max`, W.
    pub power_max_w: f64,
    /// `σ_i²`.
    pub noise: f64,
    /// Sensing radius, m.
    pub sensing_radius_m: f64,
    /// Cooperative or selfish.
    pub behaviour: Behaviour,
    /// Search altitude, m.
    pub cruise_altitude_m: f64,
    limits: FlightLimits,
    waypoints: Vec<DVec3>,
    next_waypoint: usize,
    waypoint_count: u64,
    setpoint: DVec3,
    outside: bool,
}

/// One target of the mission.
#[derive(Clone, Debug)]
pub struct MissionTarget {
    /// Target (and task) id.
    pub id: TaskId,
    /// When it appears, s.
    pub appear_s: f64,
    /// Where it is now, m.
    pub position: DVec3,
    /// `Γ_k`.
    pub requirement: Vec<f64>,
    /// What it is doing.
    pub state: TargetState,
    /// Executions that fell short.
    pub shortfalls: u32,
    motion: Motion,
    velocity: DVec3,
    next_point: usize,
    rng: ChaCha8Rng,
}

/// A task being handled.
#[derive(Clone, Debug)]
pub struct ActiveTask {
    /// The task (= target) id.
    pub task: TaskId,
    /// Index into the targets.
    pub target: usize,
    /// Its leader.
    pub leader: UavId,
    /// Members, leader included, ascending (empty while negotiating).
    pub members: Vec<UavId>,
    /// The agreed coalition.
    pub coalition: Option<Coalition>,
    /// Each member's relay power at the agreed weights, W (member order).
    pub relay_power_w: Vec<f64>,
    /// Table 1 of the agreed coalition.
    pub table: Vec<CoverageRow>,
    /// When its target was detected, s.
    pub detected_s: f64,
    /// When the coalition was agreed, s.
    pub formed_s: f64,
    /// Members that have arrived.
    pub arrived: BTreeSet<UavId>,
    /// When the last member arrived, s.
    pub all_arrived_s: Option<f64>,
    /// UAV–UAV and UAV–ground collisions involving its members since formation.
    pub collisions: u32,
    /// Near misses involving its members since formation.
    pub near_misses: u32,
    /// The largest number of members it had (what collisions are counted against).
    pub size: usize,
}

/// Wall time per phase of the mission's steps, seconds.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PhaseTimes {
    /// Target motion, setpoints and thrust.
    pub controls_s: f64,
    /// Rapier's step and gathering its events.
    pub physics_s: f64,
    /// Reacting: contacts, detection, negotiation, arrivals, execution, proximity, timeseries.
    pub reactions_s: f64,
}

#[derive(Clone, Copy, Debug)]
struct NearPair {
    min_gap_m: f64,
    touched: bool,
}

/// A running mission.
pub struct Mission {
    scenario: std::sync::Arc<Scenario>,
    options: RunOptions,
    world: World,
    /// The fleet, in id order.
    pub uavs: Vec<MissionUav>,
    /// The targets, in id order.
    pub targets: Vec<MissionTarget>,
    /// Credits, by UAV.
    pub credits: BTreeMap<UavId, f64>,
    /// Tasks being handled, by id.
    pub active: BTreeMap<TaskId, ActiveTask>,
    /// Tasks finished (executed), in order.
    pub records: Vec<TaskRecord>,
    /// The timeseries so far.
    pub timeseries: Vec<TimeseriesRow>,
    /// The event log.
    pub log: EventLog,
    uav_index: BTreeMap<UavId, usize>,
    appear_order: Vec<usize>,
    appeared: usize,
    in_range: BTreeSet<(usize, usize)>,
    negotiation_close_s: Option<f64>,
    to_negotiate: BTreeSet<TaskId>,
    retry_due: bool,
    attempt: u32,
    near: BTreeMap<(usize, usize), NearPair>,
    proximity_every: u64,
    control_every: u64,
    timeseries_next_s: f64,
    collisions: u64,
    near_misses: u64,
    completed: u32,
    failed: u32,
    detected: BTreeSet<TaskId>,
    sensor_radius_m: f64,
    forces: Vec<DVec3>,
    positions: Vec<DVec3>,
    velocities: Vec<DVec3>,
    service: Vec<DVec3>,
    task_buf: Vec<TaskId>,
    pool: Option<rayon::ThreadPool>,
    profile: Option<PhaseTimes>,
    ended: Option<String>,
}

fn arr(p: DVec3) -> [f64; 3] {
    p.to_array()
}

impl Mission {
    /// Sets up the mission of `scenario`: the fleet placed and drawn as in round 0, the bodies
    /// in a Rapier world, the search plans, and `log` as the event sink.
    pub fn new(scenario: &Scenario, options: RunOptions, log: EventLog) -> Mission {
        let scenario = std::sync::Arc::new(scenario.clone());
        let credits: BTreeMap<UavId, f64> =
            scenario.fleet.iter().map(|u| (u.id, u.credit)).collect();
        let drawn = scenario.uavs_for_round(0, &credits);
        let ps = &scenario.physics;
        let ms = &scenario.mission;
        let field = &scenario.field;
        let bodies: Vec<UavBody> = drawn
            .iter()
            .zip(&scenario.fleet)
            .map(|(u, plan)| UavBody {
                position: u.position,
                radius_m: plan.radius_m,
                mass_kg: plan.mass_kg,
            })
            .collect();
        let mut world = World::new(ps, field.radius_m, &bodies);
        world.add_base(scenario.base.position);
        let n = drawn.len();
        let uavs: Vec<MissionUav> = drawn
            .iter()
            .zip(&scenario.fleet)
            .enumerate()
            .map(|(i, (u, plan))| {
                let alt = u
                    .position
                    .z
                    .clamp(field.altitude_min_m, field.altitude_max_m);
                let waypoints = match ms.search {
                    SearchPattern::Lawnmower => lawnmower(
                        i,
                        n,
                        field.radius_m,
                        footprint_m(plan.sensing_radius_m, alt),
                        alt,
                    ),
                    SearchPattern::RandomWaypoint => Vec::new(),
                };
                MissionUav {
                    id: u.id,
                    state: UavState::Searching,
                    resources: u.resources.clone(),
                    start_resources: u.resources.clone(),
                    speed_mps: u.speed_mps,
                    power_max_w: u.power_max_w,
                    noise: u.noise,
                    sensing_radius_m: plan.sensing_radius_m,
                    behaviour: u.behaviour,
                    cruise_altitude_m: alt,
                    limits: FlightLimits {
                        speed_mps: u.speed_mps,
                        climb_mps: ps.max_climb_mps,
                        accel_mps2: ps.max_accel_mps2,
                        position_gain: ps.position_gain,
                        velocity_gain: plan.velocity_gain,
                        mass_kg: plan.mass_kg,
                        gravity_mps2: ps.gravity_mps2,
                    },
                    waypoints,
                    next_waypoint: 0,
                    waypoint_count: 0,
                    setpoint: u.position,
                    outside: false,
                }
            })
            .collect();
        let targets: Vec<MissionTarget> = scenario
            .targets
            .iter()
            .map(|t| {
                let (position, requirement) = scenario.target_for_round(t, 0);
                MissionTarget {
                    id: t.id,
                    appear_s: t.time_s,
                    position,
                    requirement,
                    state: TargetState::Pending,
                    shortfalls: 0,
                    velocity: match &t.motion {
                        Motion::ConstantVelocity { velocity_mps } => {
                            DVec3::from_array(*velocity_mps)
                        }
                        _ => DVec3::ZERO,
                    },
                    motion: t.motion.clone(),
                    next_point: 0,
                    rng: rng::stream(scenario.seed, Purpose::TargetMotion, &[u64::from(t.id)]),
                }
            })
            .collect();
        let mut appear_order: Vec<usize> = (0..targets.len()).collect();
        appear_order.sort_by(|&a, &b| {
            targets[a]
                .appear_s
                .total_cmp(&targets[b].appear_s)
                .then(targets[a].id.cmp(&targets[b].id))
        });
        let dt = ps.dt_s;
        let pool = (options.threads > 1)
            .then(|| {
                rayon::ThreadPoolBuilder::new()
                    .num_threads(options.threads)
                    .build()
                    .ok()
            })
            .flatten();
        let mut m = Mission {
            scenario: std::sync::Arc::clone(&scenario),
            options,
            world,
            uav_index: uavs.iter().enumerate().map(|(i, u)| (u.id, i)).collect(),
            sensor_radius_m: uavs.iter().map(|u| u.sensing_radius_m).fold(0.0, f64::max),
            forces: vec![DVec3::ZERO; n],
            positions: Vec::with_capacity(n),
            velocities: Vec::with_capacity(n),
            service: vec![DVec3::ZERO; n],
            task_buf: Vec::new(),
            uavs,
            targets,
            credits,
            active: BTreeMap::new(),
            records: Vec::new(),
            timeseries: Vec::new(),
            log,
            appear_order,
            appeared: 0,
            in_range: BTreeSet::new(),
            negotiation_close_s: None,
            to_negotiate: BTreeSet::new(),
            retry_due: false,
            attempt: 0,
            near: BTreeMap::new(),
            proximity_every: ((1.0 / PROXIMITY_CHECK_HZ) / dt).round().max(1.0) as u64,
            control_every: ps.control_every(),
            timeseries_next_s: 0.0,
            collisions: 0,
            near_misses: 0,
            completed: 0,
            failed: 0,
            detected: BTreeSet::new(),
            pool,
            profile: None,
            ended: None,
        };
        for i in 0..m.uavs.len() {
            m.next_search_setpoint(i, true);
        }
        m
    }

    /// Sim time now, seconds.
    pub fn time_s(&self) -> f64 {
        self.world.steps() as f64 * self.scenario.physics.dt_s
    }

    /// The physics world.
    pub fn world(&self) -> &World {
        &self.world
    }

    /// The scenario.
    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }

    /// Position of UAV `i` (fleet order), metres.
    pub fn uav_position(&self, i: usize) -> DVec3 {
        self.world.uav_position(i)
    }

    /// Velocity of UAV `i` (fleet order), m/s.
    pub fn uav_velocity(&self, i: usize) -> DVec3 {
        self.world.uav_velocity(i)
    }

    /// Every UAV body as it stands now (position, radius, mass), in fleet order.
    pub fn uav_bodies(&self) -> Vec<UavBody> {
        (0..self.uavs.len())
            .map(|i| UavBody {
                position: self.world.uav_position(i),
                radius_m: self.scenario.fleet[i].radius_m,
                mass_kg: self.scenario.fleet[i].mass_kg,
            })
            .collect()
    }

    /// A new Rapier world with the same ground, base and UAV bodies as this mission's, as they
    /// stand now, and nothing else: the bare-Rapier baseline of the benchmarks.
    pub fn bare_world(&self) -> World {
        let s = &self.scenario;
        let mut w = World::new(&s.physics, s.field.radius_m, &self.uav_bodies());
        w.add_base(s.base.position);
        w
    }

    /// Why the mission ended, once it has.
    pub fn ended(&self) -> Option<&str> {
        self.ended.as_deref()
    }

    /// Runs until sim time `until_s` (or the scenario's duration, or the end of the mission),
    /// calling `progress` about every simulated second.
    pub fn run(
        &mut self,
        until_s: Option<f64>,
        mut progress: impl FnMut(&Mission),
    ) -> Result<(), MissionError> {
        let end = until_s.unwrap_or(self.scenario.mission.duration_s);
        let dt = self.scenario.physics.dt_s;
        let per_second = (1.0 / dt).round().max(1.0) as u64;
        while self.ended.is_none() {
            if self.time_s() + 0.5 * dt >= end {
                self.finish("duration");
                break;
            }
            self.step()?;
            if self.world.steps() % per_second == 0 {
                progress(self);
            }
        }
        Ok(())
    }

    /// Advances one physics step and reacts to it.
    pub fn step(&mut self) -> Result<(), MissionError> {
        let dt = self.scenario.physics.dt_s;
        let t_next = self.time_s() + dt;
        self.appear_targets(self.time_s());
        let clock = self.profile.as_ref().map(|_| std::time::Instant::now());
        self.move_targets(dt);
        if self.world.steps() % self.control_every == 0 {
            self.apply_controls();
        }
        let after_controls = clock.map(|_| std::time::Instant::now());
        self.world.step();
        let after_physics = clock.map(|_| std::time::Instant::now());
        let t = t_next;
        self.handle_contacts(t);
        self.handle_quarantine(t);
        self.detect(t);
        let window_closed = self.negotiation_close_s.is_some_and(|c| t + 1e-9 >= c);
        if window_closed || (self.negotiation_close_s.is_none() && self.retry_due) {
            self.negotiate(t)?;
        }
        self.check_arrivals(t);
        if self.world.steps() % self.proximity_every == 0 {
            self.check_proximity(t);
        }
        if t + 1e-9 >= self.timeseries_next_s {
            self.timeseries.push(self.row(t));
            self.timeseries_next_s += self.scenario.mission.timeseries_interval_s;
        }
        if self.scenario.mission.end_when_done
            && self.appeared == self.targets.len()
            && self.targets.iter().all(|x| x.state == TargetState::Done)
        {
            self.finish("all targets done");
        }
        if let (Some(p), Some(c0), Some(c1), Some(c2)) =
            (self.profile.as_mut(), clock, after_controls, after_physics)
        {
            p.controls_s += (c1 - c0).as_secs_f64();
            p.physics_s += (c2 - c1).as_secs_f64();
            p.reactions_s += c2.elapsed().as_secs_f64();
        }
        Ok(())
    }

    /// Starts timing the phases of each step (benchmarks); see [`Mission::phase_times`].
    pub fn enable_profile(&mut self) {
        self.profile = Some(PhaseTimes::default());
    }

    /// Wall time spent per phase since [`Mission::enable_profile`].
    pub fn phase_times(&self) -> Option<PhaseTimes> {
        self.profile
    }

    fn finish(&mut self, reason: &str) {
        if self.ended.is_some() {
            return;
        }
        let t = self.time_s();
        self.timeseries.push(self.row(t));
        self.log.push(
            t,
            MissionEvent::End {
                reason: reason.to_string(),
                completed: self.completed,
                failed: self.failed,
            },
        );
        self.ended = Some(reason.to_string());
    }

    fn appear_targets(&mut self, t: f64) {
        while self.appeared < self.appear_order.len() {
            let k = self.appear_order[self.appeared];
            if self.targets[k].appear_s > t + 1e-9 {
                break;
            }
            self.appeared += 1;
            let target = &mut self.targets[k];
            target.state = TargetState::Undetected;
            let (id, p) = (target.id, target.position);
            self.world.add_target(k, p, self.sensor_radius_m);
            self.log.push(
                t,
                MissionEvent::Appear {
                    target: id,
                    position: arr(p),
                },
            );
        }
    }

    fn move_targets(&mut self, dt: f64) {
        let r_field = self.scenario.field.radius_m;
        for (k, target) in self.targets.iter_mut().enumerate() {
            if matches!(target.state, TargetState::Pending | TargetState::Done) {
                continue;
            }
            let before = target.position;
            match &target.motion {
                Motion::Static => continue,
                Motion::ConstantVelocity { .. } => {}
                Motion::RandomWalk { sigma_mps } => {
                    let s = sigma_mps * dt.sqrt();
                    target.velocity.x += s * rng::standard_normal(&mut target.rng);
                    target.velocity.y += s * rng::standard_normal(&mut target.rng);
                }
                Motion::Waypoints { points, speed_mps } => {
                    let goal = DVec3::from_array(points[target.next_point % points.len()]);
                    let d = goal - target.position;
                    if d.length() <= speed_mps * dt {
                        target.next_point = (target.next_point + 1) % points.len();
                        target.velocity = DVec3::ZERO;
                        target.position = goal;
                    } else {
                        target.velocity = d.normalize() * *speed_mps;
                    }
                }
            }
            target.position += target.velocity * dt;
            // Targets stay in the field: reflect off its rim and stay on or above the ground.
            let h = target.position.truncate();
            if h.length() > r_field {
                let n = h.normalize();
                let v = target.velocity.truncate();
                let reflected = v - 2.0 * v.dot(n) * n;
                target.velocity.x = reflected.x;
                target.velocity.y = reflected.y;
                let inside = n * r_field;
                target.position.x = inside.x;
                target.position.y = inside.y;
            }
            if target.position.z < 0.0 {
                target.position.z = 0.0;
                target.velocity.z = target.velocity.z.abs();
            }
            if target.position != before {
                self.world.move_target(k, target.position);
            }
        }
    }

    /// Writes the service point of every UAV committed to `task` (its members, or its leader
    /// while it negotiates) into `self.service`: the point above the target for `direct`, or
    /// one slot each, in id order, on a ring around it for `slots`.
    fn place_service_points(&mut self, task: TaskId) {
        let Some(a) = self.active.get(&task) else {
            return;
        };
        let ms = &self.scenario.mission;
        let centre = self.targets[a.target].position + DVec3::Z * ms.service_altitude_m;
        let members = if a.members.is_empty() {
            std::slice::from_ref(&a.leader)
        } else {
            &a.members[..]
        };
        let n = members.len();
        if ms.approach == Approach::Direct || n <= 1 {
            for m in members {
                self.service[self.uav_index[m]] = centre;
            }
            return;
        }
        let r_body = members
            .iter()
            .map(|m| self.scenario.fleet[self.uav_index[m]].radius_m)
            .fold(0.0, f64::max);
        // Ring big enough that neighbours keep twice the safety distance between hulls.
        let ring = ms
            .slot_radius_m
            .max(n as f64 * (2.0 * r_body + 2.0 * ms.safety_distance_m) / std::f64::consts::TAU);
        for (k, m) in members.iter().enumerate() {
            let a = std::f64::consts::TAU * k as f64 / n as f64;
            self.service[self.uav_index[m]] =
                centre + DVec3::new(ring * a.cos(), ring * a.sin(), 0.0);
        }
    }

    /// Where UAV `i` refills: its own slot on a ring around the base at its cruise altitude,
    /// so that UAVs returning together do not converge on one point.
    fn refill_point(&self, i: usize) -> DVec3 {
        let n = self.uavs.len();
        let ms = &self.scenario.mission;
        let r_body = self.scenario.fleet[i].radius_m;
        let ring = ms
            .slot_radius_m
            .max(n as f64 * (2.0 * r_body + 2.0 * ms.safety_distance_m) / std::f64::consts::TAU);
        let a = std::f64::consts::TAU * i as f64 / n.max(1) as f64;
        let b = self.scenario.base.position;
        DVec3::new(
            b.x + ring * a.cos(),
            b.y + ring * a.sin(),
            self.uavs[i].cruise_altitude_m,
        )
    }

    fn next_search_setpoint(&mut self, i: usize, nearest: bool) {
        let r_field = self.scenario.field.radius_m;
        let seed = self.scenario.seed;
        let here = self.world.uav_position(i);
        let u = &mut self.uavs[i];
        match self.scenario.mission.search {
            SearchPattern::Lawnmower => {
                if u.waypoints.is_empty() {
                    return;
                }
                if nearest {
                    u.next_waypoint = u
                        .waypoints
                        .iter()
                        .enumerate()
                        .min_by(|a, b| a.1.distance(here).total_cmp(&b.1.distance(here)))
                        .map_or(0, |(k, _)| k);
                } else {
                    u.next_waypoint = (u.next_waypoint + 1) % u.waypoints.len();
                }
                u.setpoint = u.waypoints[u.next_waypoint];
            }
            SearchPattern::RandomWaypoint => {
                if nearest && u.waypoint_count > 0 {
                    return; // keep heading for the point it had
                }
                let mut s = rng::stream(
                    seed,
                    Purpose::SearchWaypoint,
                    &[u64::from(u.id), u.waypoint_count],
                );
                u.waypoint_count += 1;
                u.setpoint = random_point(&mut s, r_field, u.cruise_altitude_m);
            }
        }
    }

    fn apply_controls(&mut self) {
        // Setpoints first (they depend on the mission's state), then thrust (pure, parallel).
        let n = self.uavs.len();
        let mut positions = std::mem::take(&mut self.positions);
        let mut velocities = std::mem::take(&mut self.velocities);
        positions.clear();
        velocities.clear();
        for i in 0..n {
            let (p, v) = self.world.uav_state(i);
            positions.push(p);
            velocities.push(v);
        }
        let mut tasks = std::mem::take(&mut self.task_buf);
        tasks.clear();
        tasks.extend(self.active.keys().copied());
        for &task in &tasks {
            self.place_service_points(task);
        }
        self.task_buf = tasks;
        let search_tolerance = 2.0 * self.scenario.mission.arrival_radius_m;
        for (i, &p) in positions.iter().enumerate() {
            let state = self.uavs[i].state;
            let sp = match state {
                UavState::Disabled => continue,
                UavState::Searching => {
                    if p.distance(self.uavs[i].setpoint) < search_tolerance {
                        self.next_search_setpoint(i, false);
                    }
                    self.uavs[i].setpoint
                }
                UavState::Returning => self.refill_point(i),
                UavState::Leading(_)
                | UavState::Waiting(_)
                | UavState::Flying(_)
                | UavState::Serving(_) => self.service[i],
            };
            self.uavs[i].setpoint = sp;
        }
        let uavs = &self.uavs;
        let force = |i: usize| -> DVec3 {
            let u = &uavs[i];
            thrust(positions[i], velocities[i], u.setpoint, &u.limits)
        };
        match &self.pool {
            Some(pool) => {
                use rayon::prelude::*;
                let forces = &mut self.forces;
                pool.install(|| {
                    forces
                        .par_iter_mut()
                        .enumerate()
                        .for_each(|(i, f)| *f = force(i))
                });
            }
            None => {
                for i in 0..n {
                    self.forces[i] = force(i);
                }
            }
        }
        self.positions = positions;
        self.velocities = velocities;
        let t = self.time_s();
        for i in 0..n {
            if self.uavs[i].state == UavState::Disabled {
                continue;
            }
            let f = self.forces[i];
            if f.is_finite() {
                self.world.set_force(i, f);
            } else {
                let id = self.uavs[i].id;
                self.log.push(
                    t,
                    MissionEvent::Fault {
                        uav: id,
                        fault: format!(
                            "controller output is not finite ({:?}); thrust cut",
                            f.to_array()
                        ),
                    },
                );
                self.disable(i, t, "controller fault");
            }
        }
    }

    fn task_of(&self, i: usize) -> Option<TaskId> {
        match self.uavs[i].state {
            UavState::Flying(t) | UavState::Serving(t) => Some(t),
            _ => None,
        }
    }

    fn handle_contacts(&mut self, t: f64) {
        let contacts: Vec<Contact> = self.world.contacts().to_vec();
        for c in contacts {
            match c {
                Contact::SensorEnter { target, uav } => {
                    self.in_range.insert((target, uav));
                }
                Contact::SensorExit { target, uav } => {
                    self.in_range.remove(&(target, uav));
                }
                Contact::UavUav(a, b) => {
                    if self.uavs[a].state == UavState::Disabled
                        && self.uavs[b].state == UavState::Disabled
                    {
                        continue;
                    }
                    self.collisions += 1;
                    let (ta, tb) = (self.task_of(a), self.task_of(b));
                    for task in [ta, tb].into_iter().flatten().collect::<BTreeSet<_>>() {
                        if let Some(x) = self.active.get_mut(&task) {
                            x.collisions += 1;
                        }
                    }
                    if let Some(p) = self.near.get_mut(&(a, b)) {
                        p.touched = true;
                    }
                    let (ia, ib) = (self.uavs[a].id, self.uavs[b].id);
                    self.log.push(
                        t,
                        MissionEvent::Collision {
                            a: ia,
                            b: ib,
                            task_a: ta,
                            task_b: tb,
                        },
                    );
                    if self.scenario.mission.collisions == CollisionPolicy::Disable {
                        for i in [a, b] {
                            if self.uavs[i].state != UavState::Disabled {
                                self.disable(i, t, "collision");
                            }
                        }
                    }
                }
                Contact::UavGround(a) | Contact::UavBase(a) => {
                    let with = if matches!(c, Contact::UavBase(_)) {
                        "base"
                    } else {
                        "ground"
                    };
                    let id = self.uavs[a].id;
                    if self.uavs[a].state == UavState::Disabled {
                        self.log.push(t, MissionEvent::GroundImpact { uav: id });
                        continue;
                    }
                    self.collisions += 1;
                    let task = self.task_of(a);
                    if let Some(x) = task.and_then(|k| self.active.get_mut(&k)) {
                        x.collisions += 1;
                    }
                    self.log.push(
                        t,
                        MissionEvent::GroundCollision {
                            uav: id,
                            task,
                            with: with.to_string(),
                        },
                    );
                    if self.scenario.mission.collisions == CollisionPolicy::Disable {
                        self.disable(a, t, &format!("{with} collision"));
                    }
                }
            }
        }
    }

    fn handle_quarantine(&mut self, t: f64) {
        let q: Vec<usize> = self.world.quarantined().to_vec();
        for i in q {
            if self.uavs[i].state == UavState::Disabled {
                continue;
            }
            let id = self.uavs[i].id;
            self.log.push(
                t,
                MissionEvent::Fault {
                    uav: id,
                    fault: "body state went non-finite; Rapier quarantined it".to_string(),
                },
            );
            self.disable(i, t, "non-finite body state");
        }
    }

    /// Takes UAV `i` out of the mission; its coalition re-forms without it.
    fn disable(&mut self, i: usize, t: f64, reason: &str) {
        let before = self.uavs[i].state;
        self.uavs[i].state = UavState::Disabled;
        self.world.cut_thrust(i);
        let id = self.uavs[i].id;
        self.log.push(
            t,
            MissionEvent::Disabled {
                uav: id,
                reason: reason.to_string(),
            },
        );
        self.in_range.retain(|&(_, u)| u != i);
        let Some(task) = before.task() else {
            return;
        };
        let Some(mut a) = self.active.remove(&task) else {
            return;
        };
        a.members.retain(|&m| m != id);
        a.arrived.remove(&id);
        let leader = if a.leader == id {
            match a.members.first().copied() {
                Some(next) => {
                    self.log.push(
                        t,
                        MissionEvent::LeaderHandover {
                            task,
                            from: id,
                            to: next,
                        },
                    );
                    next
                }
                None => {
                    self.log.push(t, MissionEvent::Abandoned { task });
                    self.targets[a.target].state = TargetState::Undetected;
                    self.retry_due = true;
                    return;
                }
            }
        } else {
            a.leader
        };
        if a.coalition.is_some() {
            self.log
                .push(t, MissionEvent::Reformation { task, without: id });
        }
        // The remaining members are released and the leader negotiates again now.
        for &m in &a.members {
            let k = self.uav_index[&m];
            if m != leader {
                self.uavs[k].state = UavState::Searching;
                self.next_search_setpoint(k, true);
            }
        }
        let k = self.uav_index[&leader];
        self.uavs[k].state = UavState::Leading(task);
        a.leader = leader;
        a.members.clear();
        a.arrived.clear();
        a.all_arrived_s = None;
        a.coalition = None;
        self.targets[a.target].state = TargetState::Detected;
        self.active.insert(task, a);
        self.to_negotiate.insert(task);
        self.negotiation_close_s.get_or_insert(t);
        self.retry_due = true;
    }

    fn detect(&mut self, t: f64) {
        let mut found: Vec<(usize, usize, f64)> = Vec::new();
        for &(k, i) in &self.in_range {
            let target = &self.targets[k];
            if target.state != TargetState::Undetected || self.uavs[i].state != UavState::Searching
            {
                continue;
            }
            let d = self.world.uav_position(i).distance(target.position);
            if d <= self.uavs[i].sensing_radius_m {
                found.push((k, i, d));
            }
        }
        for (k, i, d) in found {
            if self.targets[k].state != TargetState::Undetected
                || self.uavs[i].state != UavState::Searching
            {
                continue; // a UAV leads one task; a target is led once
            }
            let (task, leader) = (self.targets[k].id, self.uavs[i].id);
            self.targets[k].state = TargetState::Detected;
            self.uavs[i].state = UavState::Leading(task);
            self.detected.insert(task);
            self.log.push(
                t,
                MissionEvent::Detection {
                    uav: leader,
                    target: task,
                    distance_m: d,
                },
            );
            self.active.insert(
                task,
                ActiveTask {
                    task,
                    target: k,
                    leader,
                    members: Vec::new(),
                    coalition: None,
                    relay_power_w: Vec::new(),
                    table: Vec::new(),
                    detected_s: t,
                    formed_s: t,
                    arrived: BTreeSet::new(),
                    all_arrived_s: None,
                    collisions: 0,
                    near_misses: 0,
                    size: 0,
                },
            );
            self.to_negotiate.insert(task);
            self.negotiation_close_s
                .get_or_insert(t + self.scenario.game.negotiation_window_s);
        }
    }

    /// The game's view of UAV `i` now.
    fn game_uav(&self, i: usize) -> Uav {
        let u = &self.uavs[i];
        Uav {
            id: u.id,
            position: self.world.uav_position(i),
            speed_mps: u.speed_mps,
            resources: u.resources.clone(),
            credit: self.credits[&u.id],
            power_max_w: u.power_max_w,
            noise: u.noise,
            behaviour: u.behaviour,
        }
    }

    fn task_now(&self, a: &ActiveTask) -> Task {
        let target = &self.targets[a.target];
        Task {
            id: a.task,
            leader: a.leader,
            position: target.position,
            requirement: target.requirement.clone(),
        }
    }

    fn negotiate(&mut self, t: f64) -> Result<(), MissionError> {
        self.negotiation_close_s = None;
        let retry = std::mem::take(&mut self.retry_due);
        let mut tasks: BTreeSet<TaskId> = std::mem::take(&mut self.to_negotiate);
        if retry {
            tasks.extend(self.uavs.iter().filter_map(|u| match u.state {
                UavState::Waiting(k) => Some(k),
                _ => None,
            }));
        }
        if tasks.is_empty() {
            return Ok(());
        }
        let scenario = std::sync::Arc::clone(&self.scenario);
        let game_tasks: Vec<Task> = tasks
            .iter()
            .filter_map(|k| self.active.get(k))
            .map(|a| self.task_now(a))
            .collect();
        let alive: Vec<usize> = (0..self.uavs.len())
            .filter(|&i| self.uavs[i].state != UavState::Disabled)
            .collect();
        let uavs: Vec<Uav> = alive.iter().map(|&i| self.game_uav(i)).collect();
        let leaders: BTreeSet<UavId> = game_tasks.iter().map(|x| x.leader).collect();
        let range = scenario.mission.comms_range_m;
        let leader_positions: Vec<DVec3> = game_tasks
            .iter()
            .map(|x| self.world.uav_position(self.uav_index[&x.leader]))
            .collect();
        let mut busy: Vec<UavId> = alive
            .iter()
            .zip(&uavs)
            .filter(|(&i, u)| {
                if leaders.contains(&u.id) {
                    return false;
                }
                if self.uavs[i].state != UavState::Searching {
                    return true;
                }
                range > 0.0
                    && leader_positions
                        .iter()
                        .all(|p| p.distance(u.position) > range)
            })
            .map(|(_, u)| u.id)
            .collect();
        busy.sort_unstable();
        self.attempt += 1;
        let channels = Channels::drawn(scenario.seed, self.attempt);
        let problem = Problem {
            resources: &scenario.resources,
            uavs: &uavs,
            tasks: &game_tasks,
            base: scenario.base,
            field_radius_m: scenario.field.radius_m,
            game: &scenario.game,
            comms: &scenario.comms,
            channels: &channels,
            busy: &busy,
        };
        let formation = form_coalitions(&problem, self.options.method).map_err(|source| {
            MissionError::Game {
                t_s: t,
                task: game_tasks.first().map_or(0, |x| x.id),
                source,
            }
        })?;
        for e in &formation.events {
            self.log_negotiation(t, e);
        }
        for c in formation.coalitions {
            let task = c.task;
            let leader_index = self.uav_index[&c.leader];
            if !c.formed {
                self.uavs[leader_index].state = UavState::Waiting(task);
                self.log.push(
                    t,
                    MissionEvent::Infeasible {
                        task,
                        leader: c.leader,
                    },
                );
                continue;
            }
            let game_task = game_tasks
                .iter()
                .find(|x| x.id == task)
                .cloned()
                .unwrap_or_else(|| self.task_now(&self.active[&task]));
            let members: Vec<&Uav> = c
                .members
                .iter()
                .filter_map(|m| uavs.iter().find(|u| u.id == *m))
                .collect();
            let table = crate::game::coverage_table(&game_task, &members, &scenario.resources);
            let relays: Vec<Relay> = members
                .iter()
                .map(|u| {
                    let ch = problem.channel(&game_task, u);
                    Relay {
                        h_tu: ch.h_tu,
                        h_ub: ch.h_ub,
                        noise: u.noise,
                        power_max_w: u.power_max_w,
                    }
                })
                .collect();
            let relay_power_w = comms::solve(&relays, scenario.base.noise, &scenario.comms)
                .map(|b| b.power_w)
                .unwrap_or_else(|_| vec![0.0; relays.len()]);
            self.log.push(
                t,
                MissionEvent::Coalition {
                    task,
                    leader: c.leader,
                    members: c.members.clone(),
                    value: c.value.total,
                    snr: c.value.snr,
                    efficiency_factor: c.efficiency_factor,
                },
            );
            for &m in &c.members {
                let k = self.uav_index[&m];
                self.uavs[k].state = UavState::Flying(task);
            }
            if let Some(a) = self.active.get_mut(&task) {
                a.members = c.members.clone();
                a.size = a.size.max(c.members.len());
                a.formed_s = t;
                a.relay_power_w = relay_power_w;
                a.table = table;
                a.coalition = Some(c);
                self.targets[a.target].state = TargetState::Served;
            }
        }
        Ok(())
    }

    fn log_negotiation(&mut self, t: f64, e: &NegotiationEvent) {
        let ev = match e {
            NegotiationEvent::Proposal {
                round,
                task,
                leader,
                bidders,
            } => {
                self.log.push(
                    t,
                    MissionEvent::Proposal {
                        round: *round,
                        task: *task,
                        leader: *leader,
                        bidders: bidders.len(),
                    },
                );
                for &uav in bidders {
                    self.log.push(
                        t,
                        MissionEvent::Bid {
                            round: *round,
                            task: *task,
                            uav,
                        },
                    );
                }
                return;
            }
            NegotiationEvent::Formation {
                round,
                task,
                members,
                value,
                feasible,
            } => MissionEvent::Formation {
                round: *round,
                task: *task,
                members: members.clone(),
                value: *value,
                feasible: *feasible,
            },
            NegotiationEvent::Request { round, task, uav } => MissionEvent::Request {
                round: *round,
                task: *task,
                uav: *uav,
            },
            NegotiationEvent::Answer {
                round,
                task,
                uav,
                yes,
            } => MissionEvent::Answer {
                round: *round,
                task: *task,
                uav: *uav,
                yes: *yes,
            },
            NegotiationEvent::Alone { task, leader } => MissionEvent::Alone {
                task: *task,
                leader: *leader,
            },
            // Reported once per coalition after the negotiation, with the leader.
            NegotiationEvent::Infeasible { .. } => return,
        };
        self.log.push(t, ev);
    }

    fn check_arrivals(&mut self, t: f64) {
        let radius = self.scenario.mission.arrival_radius_m;
        let mut ready = Vec::new();
        let tasks = std::mem::take(&mut self.task_buf);
        for &task in &tasks {
            let Some(a) = self.active.get(&task) else {
                continue;
            };
            if a.coalition.is_none() {
                continue;
            }
            // With `direct`, members share one point and cannot all reach it: a member has
            // arrived once inside the ball the whole coalition packs into (hull diameter ×
            // ∛n) plus the arrival radius.
            let tolerance = match self.scenario.mission.approach {
                Approach::Direct => {
                    let r_max = a
                        .members
                        .iter()
                        .map(|m| self.scenario.fleet[self.uav_index[m]].radius_m)
                        .fold(0.0, f64::max);
                    radius + 2.0 * r_max * (a.members.len() as f64).cbrt()
                }
                Approach::Slots => radius,
            };
            let mut newly = Vec::new();
            for &m in &a.members {
                let i = self.uav_index[&m];
                if self.uavs[i].state == UavState::Flying(task)
                    && self.world.uav_position(i).distance(self.service[i]) <= tolerance
                {
                    newly.push((i, m));
                }
            }
            for (i, m) in newly {
                self.uavs[i].state = UavState::Serving(task);
                self.log.push(t, MissionEvent::Arrival { task, uav: m });
                if let Some(a) = self.active.get_mut(&task) {
                    a.arrived.insert(m);
                }
            }
            let service = self.scenario.mission.service_time_s;
            if let Some(a) = self.active.get_mut(&task) {
                if !a.members.is_empty() && a.members.iter().all(|m| a.arrived.contains(m)) {
                    let since = *a.all_arrived_s.get_or_insert(t);
                    if t + 1e-9 >= since + service {
                        ready.push(task);
                    }
                }
            }
        }
        self.task_buf = tasks;
        for task in ready {
            self.execute(task, t);
        }
    }

    fn execute(&mut self, task: TaskId, t: f64) {
        let Some(a) = self.active.remove(&task) else {
            return;
        };
        let scenario = std::sync::Arc::clone(&self.scenario);
        let game_task = self.task_now(&a);
        let member_index: Vec<usize> = a.members.iter().map(|m| self.uav_index[m]).collect();
        let members: Vec<Uav> = member_index.iter().map(|&i| self.game_uav(i)).collect();
        let refs: Vec<&Uav> = members.iter().collect();
        let outcome = execute(&game_task, &refs, &scenario.resources);
        for (m, &i) in member_index.iter().enumerate() {
            for (r, s) in self.uavs[i].resources.iter_mut().zip(&outcome.spent[m]) {
                *r = (*r - s).max(0.0);
            }
        }
        let completed = outcome.completed();
        self.log.push(
            t,
            MissionEvent::Execution {
                task,
                members: a.members.clone(),
                completed,
                shortfall: outcome
                    .shortfall
                    .iter()
                    .map(|&j| scenario.resources[j].name.clone())
                    .collect(),
            },
        );
        let updates = update_credits(
            &mut self.credits,
            std::slice::from_ref(&outcome),
            &[&game_task],
            &scenario.resources,
            scenario.game.initial_credit,
        );
        self.log.push(
            t,
            MissionEvent::CreditUpdate {
                task,
                members: updates
                    .iter()
                    .filter(|u| a.members.contains(&u.uav))
                    .map(|u| (u.uav, u.gain, u.after))
                    .collect(),
            },
        );
        let target = &mut self.targets[a.target];
        if completed {
            target.state = TargetState::Done;
            self.completed += 1;
            self.world.remove_target(a.target);
            let k = a.target;
            self.in_range.retain(|&(x, _)| x != k);
        } else {
            target.state = TargetState::Undetected;
            target.shortfalls += 1;
            self.failed += 1;
        }
        self.records.push(TaskRecord {
            task,
            leader: a.leader,
            members: a.members.clone(),
            size: a.size.max(a.members.len()),
            detected_s: a.detected_s,
            formed_s: a.formed_s,
            executed_s: t,
            completed,
            efficiency_factor: a.coalition.as_ref().map_or(0.0, |c| c.efficiency_factor),
            collisions: a.collisions,
            near_misses: a.near_misses,
        });
        let ms = &scenario.mission;
        for &i in &member_index {
            let u = &self.uavs[i];
            let left: f64 = u.resources.iter().sum();
            let start: f64 = u.start_resources.iter().sum();
            if ms.replenish && start > 0.0 && left < ms.replenish_below * start {
                self.uavs[i].state = UavState::Returning;
                let id = self.uavs[i].id;
                self.log.push(t, MissionEvent::Replenishing { uav: id });
            } else {
                self.uavs[i].state = UavState::Searching;
                self.next_search_setpoint(i, true);
            }
        }
        self.retry_due = true;
    }

    fn check_proximity(&mut self, t: f64) {
        let safety = self.scenario.mission.safety_distance_m;
        let field = self.scenario.field;
        let margin = self.scenario.mission.field_margin_m;
        let arrival = self.scenario.mission.arrival_radius_m;
        let mut near_now: BTreeMap<(usize, usize), f64> = BTreeMap::new();
        let mut found = Vec::new();
        for i in 0..self.uavs.len() {
            let state = self.uavs[i].state;
            if state == UavState::Disabled {
                continue;
            }
            let p = self.world.uav_position(i);
            // Field exits.
            let outside = p.truncate().length() > field.radius_m + margin
                || p.z > field.altitude_max_m + margin;
            if outside != self.uavs[i].outside {
                self.uavs[i].outside = outside;
                let id = self.uavs[i].id;
                self.log.push(
                    t,
                    if outside {
                        MissionEvent::LeftField {
                            uav: id,
                            position: arr(p),
                        }
                    } else {
                        MissionEvent::EnteredField { uav: id }
                    },
                );
            }
            // Refills.
            if state == UavState::Returning && p.distance(self.refill_point(i)) <= arrival {
                let u = &mut self.uavs[i];
                u.resources = u.start_resources.clone();
                u.state = UavState::Searching;
                let id = u.id;
                self.log.push(t, MissionEvent::Replenished { uav: id });
                self.next_search_setpoint(i, true);
                self.retry_due = true;
            }
            // Near misses: only committed UAVs are probed (they are the ones converging).
            if self.task_of(i).is_none() {
                continue;
            }
            self.world.uavs_near(i, safety, &mut found);
            for &(j, gap) in &found {
                if self.uavs[j].state == UavState::Disabled {
                    continue;
                }
                let key = (i.min(j), i.max(j));
                let g = near_now.entry(key).or_insert(gap);
                *g = g.min(gap);
            }
        }
        for (&key, &gap) in &near_now {
            let e = self.near.entry(key).or_insert(NearPair {
                min_gap_m: gap,
                touched: false,
            });
            e.min_gap_m = e.min_gap_m.min(gap);
            if gap <= 0.0 {
                e.touched = true;
            }
        }
        let parted: Vec<(usize, usize)> = self
            .near
            .keys()
            .filter(|k| !near_now.contains_key(k))
            .copied()
            .collect();
        for key in parted {
            let Some(p) = self.near.remove(&key) else {
                continue;
            };
            if p.touched {
                continue;
            }
            self.near_misses += 1;
            let (ta, tb) = (self.task_of(key.0), self.task_of(key.1));
            for task in [ta, tb].into_iter().flatten().collect::<BTreeSet<_>>() {
                if let Some(x) = self.active.get_mut(&task) {
                    x.near_misses += 1;
                }
            }
            let (a, b) = (self.uavs[key.0].id, self.uavs[key.1].id);
            self.log.push(
                t,
                MissionEvent::NearMiss {
                    a,
                    b,
                    min_gap_m: p.min_gap_m,
                    task_a: ta,
                    task_b: tb,
                },
            );
        }
    }

    fn row(&self, t: f64) -> TimeseriesRow {
        let mut r = TimeseriesRow {
            t_s: t,
            ..Default::default()
        };
        for u in &self.uavs {
            match u.state {
                UavState::Searching => r.searching += 1,
                UavState::Leading(_) | UavState::Waiting(_) => r.negotiating += 1,
                UavState::Flying(_) => r.flying += 1,
                UavState::Serving(_) => r.serving += 1,
                UavState::Returning => r.returning += 1,
                UavState::Disabled => r.disabled += 1,
            }
        }
        r.open_tasks = self
            .targets
            .iter()
            .filter(|x| {
                matches!(
                    x.state,
                    TargetState::Undetected | TargetState::Detected | TargetState::Served
                )
            })
            .count() as u32;
        r.detected = self.detected.len() as u32;
        r.completed = self.completed;
        r.failed = self.failed;
        r.collisions = self.collisions;
        r.near_misses = self.near_misses;
        r
    }

    /// The end-of-run summary (deterministic: no wall-clock figures).
    pub fn summary(&self) -> Summary {
        Summary::new(self)
    }

    /// Takes UAV `id` out of the mission now, as a hardware fault would: its thrust is cut, a
    /// `disabled` event is logged and its coalition re-forms without it. Returns false when no
    /// such UAV is active.
    pub fn inject_fault(&mut self, id: UavId, reason: &str) -> bool {
        match self.uav_index.get(&id).copied() {
            Some(i) if self.uavs[i].state != UavState::Disabled => {
                let t = self.time_s();
                self.disable(i, t, reason);
                true
            }
            _ => false,
        }
    }

    /// The active task with id `task`.
    pub fn task(&self, task: TaskId) -> Option<&ActiveTask> {
        self.active.get(&task)
    }

    /// Totals so far: (collisions, near misses, completed, failed).
    pub fn totals(&self) -> (u64, u64, u32, u32) {
        (
            self.collisions,
            self.near_misses,
            self.completed,
            self.failed,
        )
    }

    /// Ids of the targets ever detected.
    pub fn detected(&self) -> &BTreeSet<TaskId> {
        &self.detected
    }
}
