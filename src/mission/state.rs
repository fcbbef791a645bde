//! What the mission knows about each UAV, target and task between steps: plain state that the
//! phases read and the step updates. It is built once from the scenario (round 0's draws); no
//! physics and no game logic here, and nothing here depends on rendering.

use super::search::{self, footprint_m, Lawnmower, Sweep};
use super::SearchPattern;
use crate::game::{Coalition, CoverageRow, Explanation};
use crate::model::{TaskId, Uav, UavId};
use crate::physics::{BodyModel, FlightLimits, UavSpec};
use crate::rng::{self, Purpose};
use crate::scenario::{Motion, Scenario};
use glam::DVec3;
use rand_chacha::ChaCha8Rng;
use std::collections::{BTreeMap, BTreeSet};

/// What a UAV is doing, with the task it is committed to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, serde::Serialize)]
#[serde(tag = "state", content = "task", rename_all = "snake_case")]
pub enum UavActivity {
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

impl UavActivity {
    /// The task it is committed to, if any.
    pub fn task(self) -> Option<TaskId> {
        match self {
            UavActivity::Leading(t)
            | UavActivity::Waiting(t)
            | UavActivity::Flying(t)
            | UavActivity::Serving(t) => Some(t),
            _ => None,
        }
    }

    /// The task it flies for or serves (what its collisions are counted against).
    pub fn member_of(self) -> Option<TaskId> {
        match self {
            UavActivity::Flying(t) | UavActivity::Serving(t) => Some(t),
            _ => None,
        }
    }
}

/// Where a target is in its life.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum TargetProgress {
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
    /// Given up after `mission.max_attempts_per_target` shortfalls.
    Abandoned,
}

/// One UAV of the mission.
///
/// Laid out as written (`repr(C)`), what every control step reads first: at 100 000 UAVs the
/// fleet's pass in index order streams from memory, so the fields it reads share two or three
/// cache lines instead of lying wherever the compiler put them among the game's state.
#[derive(Clone, Debug)]
#[repr(C)]
pub struct MissionUav {
    /// What it is doing.
    pub activity: UavActivity,
    /// Whether it is on its way into its search pattern (from its start, back from a task) or
    /// flying the random waypoint search, across other UAVs' sectors: then, where layers are
    /// shared ([`Layers::shared`]), it avoids the UAVs near it (MODEL.md §2d), whatever
    /// `mission.avoidance` says.
    pub(super) in_transit: bool,
    pub(super) outside: bool,
    /// Search altitude, m: its layer (MODEL.md §2d).
    pub cruise_altitude_m: f64,
    /// The search waypoint it flies to (its setpoint, but while it changes layer).
    pub(super) waypoint: DVec3,
    pub(super) setpoint: DVec3,
    /// How fast the setpoint moves, m/s: the target's velocity for a committed UAV, else zero.
    pub(super) setpoint_velocity: DVec3,
    pub(super) limits: FlightLimits,
    /// The game's view of it: id, speed, remaining resources, credit, power, noise and
    /// behaviour. Its `position` is brought up to date from the physics before every game call
    /// ([`crate::mission::Mission::uav_position`] is the live one).
    pub uav: Uav,
    /// What it started with (refills restore it).
    pub start_resources: Vec<f64>,
    /// Its sensor (MODEL.md §2b).
    pub sensor: crate::model::Sensor,
    /// The lawnmower pattern and where the UAV is in it (`None` for the random waypoint).
    pub(super) lawnmower: Option<(Lawnmower, Sweep)>,
    pub(super) waypoint_count: u64,
}

/// How many UAVs searched while a target went undetected, sampled with the sensor misses once
/// a second (MODEL.md §2c: "never detected" while searchers were scarce says so).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SearcherWatch {
    /// Samples taken.
    pub samples: u32,
    /// Samples at which no UAV searched.
    pub none: u32,
    /// Samples at which fewer than [`SearcherWatch::SCARCE`] of the active fleet searched
    /// (those with none among them).
    pub scarce: u32,
    /// The fewest UAVs searching at a sample, and how many were active then.
    pub fewest: Option<(u32, u32)>,
    /// The coalitions that held UAVs at the scarce samples: the most members each held then.
    pub holders: BTreeMap<TaskId, usize>,
}

impl SearcherWatch {
    /// Searchers are scarce under this share of the active fleet.
    pub const SCARCE: f64 = 0.25;

    /// Notes one sample: `searching` of `active` UAVs searched while `coalitions` (task and
    /// member count) held others.
    pub fn note(&mut self, searching: u32, active: u32, coalitions: &[(TaskId, usize)]) {
        self.samples += 1;
        if self.fewest.is_none_or(|(f, _)| searching < f) {
            self.fewest = Some((searching, active));
        }
        if searching == 0 && active > 0 {
            self.none += 1;
        }
        if f64::from(searching) < Self::SCARCE * f64::from(active) {
            self.scarce += 1;
            for &(task, members) in coalitions {
                let held = self.holders.entry(task).or_insert(0);
                *held = (*held).max(members);
            }
        }
    }

    /// What the searchers were, when they were scarce for at least a tenth of the samples:
    /// for how long none and how few searched, and the largest coalitions that held the fleet.
    pub fn scarcity(&self) -> Option<String> {
        if self.scarce == 0 || 10 * self.scarce < self.samples {
            return None;
        }
        let mut s = if self.none > 0 {
            format!("for {} s of it no UAV searched", self.none)
        } else {
            String::new()
        };
        if self.scarce > self.none {
            if !s.is_empty() {
                s.push_str(", and ");
            }
            s.push_str(&format!(
                "for {} s {}fewer than a quarter of the active UAVs did",
                self.scarce - self.none,
                if self.none > 0 { "more " } else { "" }
            ));
            if let Some((fewest, active)) = self.fewest {
                s.push_str(&format!(" (as few as {fewest} of {active})"));
            }
        }
        let mut holders: Vec<(TaskId, usize)> =
            self.holders.iter().map(|(&t, &n)| (t, n)).collect();
        holders.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(&b.0)));
        if !holders.is_empty() {
            let mut named: Vec<String> = holders
                .iter()
                .take(3)
                .map(|(t, n)| format!("{t} ({n} UAV{})", if *n == 1 { "" } else { "s" }))
                .collect();
            if holders.len() > 3 {
                named.push(format!("{} more", holders.len() - 3));
            }
            let list = match named.split_last() {
                Some((last, rest)) if !rest.is_empty() => format!("{} and {last}", rest.join(", ")),
                _ => named.join(""),
            };
            s.push_str(&format!(
                ": the fleet was held by the coalition{} of target{} {list}",
                if holders.len() == 1 { "" } else { "s" },
                if holders.len() == 1 { "" } else { "s" },
            ));
        }
        Some(s)
    }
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
    /// Where it is in its life.
    pub progress: TargetProgress,
    /// Executions that fell short.
    pub shortfalls: u32,
    /// Coalitions released before executing (a member stuck twice, MODEL.md §2c).
    pub released: u32,
    /// When it entered its present [`TargetProgress`], s.
    pub since_s: f64,
    /// How far the nearest sensor came from seeing it while it went undetected, metres
    /// ([`crate::model::Sensor::miss_m`], sampled each second; infinite before the first sample).
    pub closest_miss_m: f64,
    /// Of the once-a-second samples while it went undetected, those at which some sensor's own
    /// test passed but a building blocked every such sensor's line of sight (MODEL.md §8b).
    pub blocked_samples: u32,
    /// How many UAVs searched while it went undetected (MODEL.md §2c).
    pub searchers: SearcherWatch,
    /// Why its leader's best coalition was last infeasible, while it waits.
    pub infeasible: Option<String>,
    pub(super) motion: Motion,
    pub(super) velocity: DVec3,
    pub(super) next_point: usize,
    pub(super) rng: ChaCha8Rng,
}

impl MissionTarget {
    /// Its failed attempts: shortfalls and released coalitions.
    pub fn attempts(&self) -> u32 {
        self.shortfalls + self.released
    }

    /// Enters `progress` at `t`: the one place [`MissionTarget::progress`] changes once the
    /// mission runs, so [`MissionTarget::since_s`] always says since when.
    pub(super) fn enter(&mut self, progress: TargetProgress, t: f64) {
        self.progress = progress;
        self.since_s = t;
    }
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
    /// Why it is what it is (its candidates' fates and the formation steps); kept only by a
    /// mission that is [`super::Mission::explaining`].
    pub why: Option<Explanation>,
    /// Each member's relay power at the agreed weights, W (member order).
    pub relay_power_w: Vec<f64>,
    /// Table 1 of the agreed coalition.
    pub table: Vec<CoverageRow>,
    /// When its target was detected, s.
    pub detected_s: f64,
    /// When the coalition was agreed, s.
    pub formed_s: f64,
    /// Each member's slot on the service ring (member order; empty: in member order), from
    /// the least-distance assignment at formation (MODEL.md §2c).
    pub slots: Vec<usize>,
    /// Each flying member's approach: the least distance to its service point so far and when
    /// it last came 1 m closer (MODEL.md §2c's stuck rule).
    pub approach: BTreeMap<UavId, Approaching>,
    /// Whether the slots were already re-assigned after a member got stuck.
    pub reassigned: bool,
    /// Members that have arrived.
    pub arrived: BTreeSet<UavId>,
    /// When the last member arrived, s.
    pub all_arrived_s: Option<f64>,
    /// UAV–UAV and UAV–ground collisions involving its members since formation.
    pub collisions: u32,
    /// Of those, the ones with the ground, the base or a building (the rest: UAV–UAV).
    pub obstacle_collisions: u32,
    /// Near misses involving its members since formation.
    pub near_misses: u32,
    /// The largest number of members it had (what collisions are counted against).
    pub size: usize,
    /// Sum and count of the normal impact speeds of its collisions that had one, m/s.
    pub impacts: ImpactTally,
}

/// A flying member's progress towards its service point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Approaching {
    /// The least distance to its service point so far, m.
    pub best_m: f64,
    /// When it last came 1 m closer than the best before, s.
    pub since_s: f64,
}

/// A running sum of impact speeds.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ImpactTally {
    /// Σ relative speed at impact, m/s.
    pub sum_mps: f64,
    /// Impacts summed.
    pub count: u32,
}

impl ImpactTally {
    /// Adds one impact speed.
    pub fn add(&mut self, speed_mps: f64) {
        self.sum_mps += speed_mps;
        self.count += 1;
    }

    /// Adds every impact of `other`.
    pub fn absorb(&mut self, other: ImpactTally) {
        self.sum_mps += other.sum_mps;
        self.count += other.count;
    }

    /// The mean, if any impact was summed.
    pub fn mean(&self) -> Option<f64> {
        (self.count > 0).then(|| self.sum_mps / f64::from(self.count))
    }
}

impl ActiveTask {
    /// A task just detected by `leader` at `t`, with no coalition yet.
    pub(super) fn detected(task: TaskId, target: usize, leader: UavId, t: f64) -> ActiveTask {
        ActiveTask {
            task,
            target,
            leader,
            members: Vec::new(),
            coalition: None,
            why: None,
            relay_power_w: Vec::new(),
            table: Vec::new(),
            detected_s: t,
            formed_s: t,
            slots: Vec::new(),
            approach: BTreeMap::new(),
            reassigned: false,
            arrived: BTreeSet::new(),
            all_arrived_s: None,
            collisions: 0,
            near_misses: 0,
            obstacle_collisions: 0,
            size: 0,
            impacts: ImpactTally::default(),
        }
    }
}

/// Two UAVs within the safety distance of each other: the smallest gap seen, and whether they
/// touched (then their parting is no near miss).
/// (Keyed by a pair of [`UavIx`], the lower first.)
#[derive(Clone, Copy, Debug)]
pub(super) struct NearPair {
    pub(super) min_gap_m: f64,
    pub(super) touched: bool,
}

/// The searching fleet's altitude layers (MODEL.md §2d), one value for the whole fleet.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Layers {
    /// Farther than this from its layer a searching UAV climbs or descends where it is before
    /// it flies on (half the layer spacing less the widest body), m.
    pub(super) tolerance_m: f64,
    /// Whether the fleet has more UAVs than its band has layers, so that UAVs share them.
    pub(super) shared: bool,
}

impl Layers {
    /// Whether `u`, at altitude `z_m`, is in its layer.
    pub(super) fn holds(&self, u: &MissionUav, z_m: f64) -> bool {
        (z_m - u.cruise_altitude_m).abs() <= self.tolerance_m
    }
}

/// The fleet as drawn for round 0: each UAV's body for the physics and its mission state with
/// its search plan, in fleet order, and the layers it searches in.
pub(super) fn fleet(scenario: &Scenario) -> (Vec<UavSpec>, Vec<MissionUav>, Layers) {
    let drawn = scenario.uavs_for_round(0, &BTreeMap::new());
    let (ps, field) = (scenario.physics(), scenario.field());
    let n = drawn.len();
    // Layers a body plus the safety distance apart, and sweeps that turn as far inside their
    // sectors (MODEL.md §2d).
    let widest_m = scenario
        .fleet()
        .iter()
        .map(|p| p.body.hull_radius_m())
        .fold(0.0, f64::max);
    let spacing_m = 2.0 * widest_m + scenario.mission().safety_distance_m;
    let (lo, hi) = (field.altitude_min_m, field.altitude_max_m);
    // Where there are obstacles, above the tallest roof plus the clearance (MODEL.md §8b;
    // validation keeps that within the band).
    let lo = scenario.cruise_floor_m().map_or(lo, |floor| floor.max(lo));
    let bodies = drawn
        .iter()
        .zip(scenario.fleet())
        .map(|(u, plan)| UavSpec {
            position: u.position,
            model: plan.body.clone(),
        })
        .collect();
    let uavs = drawn
        .into_iter()
        .zip(scenario.fleet())
        .enumerate()
        .map(|(i, (u, plan))| {
            let alt = search::layer_altitude_m(i, n, lo, hi, spacing_m);
            let lawnmower = match scenario.mission().search {
                SearchPattern::Lawnmower => {
                    let p =
                        Lawnmower::new(i, n, field.radius_m, footprint_m(&plan.sensor, alt), alt)
                            .inset(spacing_m, n);
                    let start = p.start();
                    Some((p, start))
                }
                SearchPattern::RandomWaypoint => None,
            };
            MissionUav {
                activity: UavActivity::Searching,
                start_resources: u.resources.clone(),
                sensor: plan.sensor,
                cruise_altitude_m: alt,
                waypoint: u.position,
                in_transit: true,
                limits: FlightLimits {
                    speed_mps: u.speed_mps,
                    climb_mps: match &plan.body {
                        BodyModel::Quadrotor(a) => a.max_climb_mps,
                        BodyModel::Point { .. } => ps.max_climb_mps,
                    },
                    accel_mps2: ps.max_accel_mps2,
                    position_gain: ps.position_gain,
                    velocity_gain: plan.velocity_gain,
                    mass_kg: plan.mass_kg,
                    gravity_mps2: ps.gravity_mps2,
                },
                lawnmower,
                waypoint_count: 0,
                setpoint: u.position,
                setpoint_velocity: DVec3::ZERO,
                outside: false,
                uav: u,
            }
        })
        .collect();
    let layers = Layers {
        tolerance_m: (0.5 * spacing_m - widest_m).max(0.5),
        shared: n > search::layer_count(lo, hi, spacing_m),
    };
    (bodies, uavs, layers)
}

/// The targets as drawn for round 0, in id order, none appeared yet.
pub(super) fn targets(scenario: &Scenario) -> Vec<MissionTarget> {
    scenario
        .targets()
        .iter()
        .map(|t| {
            let (position, requirement) = scenario.target_for_round(t, 0);
            MissionTarget {
                id: t.id,
                appear_s: t.time_s,
                position,
                requirement,
                progress: TargetProgress::Pending,
                shortfalls: 0,
                released: 0,
                since_s: 0.0,
                closest_miss_m: f64::INFINITY,
                blocked_samples: 0,
                searchers: SearcherWatch::default(),
                infeasible: None,
                velocity: match &t.motion {
                    Motion::ConstantVelocity { velocity_mps } => DVec3::from_array(*velocity_mps),
                    _ => DVec3::ZERO,
                },
                motion: t.motion.clone(),
                next_point: 0,
                rng: rng::stream(scenario.seed(), Purpose::TargetMotion, &[u64::from(t.id)]),
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scarce_searchers_are_named_with_the_coalitions_that_held_the_fleet() {
        let mut w = SearcherWatch::default();
        // 60 samples: 40 with nobody searching (target 1's coalition of 200 holds them all),
        // 10 with 20 of 200, 10 with everyone searching.
        for _ in 0..40 {
            w.note(0, 200, &[(TaskId(1), 200)]);
        }
        for _ in 0..10 {
            w.note(20, 200, &[(TaskId(1), 170), (TaskId(3), 10)]);
        }
        for _ in 0..10 {
            w.note(200, 200, &[]);
        }
        assert_eq!((w.samples, w.none, w.scarce), (60, 40, 50));
        assert_eq!(
            w.scarcity().unwrap(),
            "for 40 s of it no UAV searched, and for 10 s more fewer than a quarter of the \
             active UAVs did (as few as 0 of 200): the fleet was held by the coalitions of \
             targets 1 (200 UAVs) and 3 (10 UAVs)"
        );
        // Searchers plentiful but for a moment: nothing to say.
        let mut w = SearcherWatch::default();
        w.note(0, 10, &[(TaskId(2), 10)]);
        for _ in 0..20 {
            w.note(8, 10, &[(TaskId(2), 2)]);
        }
        assert_eq!(w.scarcity(), None);
    }
}

/// A UAV's place in the fleet: fleet order, the order the physics world numbers its bodies
/// (not its id, [`crate::model::UavId`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub(super) struct UavIx(pub(super) usize);

/// A target's place in the mission's target list (id order; not its id).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub(super) struct TargetIx(pub(super) usize);

/// Tasks waiting for the next negotiation, and the clock that retries waiting leaders
/// (`mission.negotiation_window_s`, `mission.retry_interval_s`).
pub(super) struct NegotiationQueue {
    /// When the open negotiation window closes (`None`: none open).
    pub(super) negotiation_close_s: Option<f64>,
    /// The tasks that negotiate when it closes.
    pub(super) to_negotiate: BTreeSet<TaskId>,
    /// Whether waiting leaders are retried at the next negotiation.
    pub(super) retry_due: bool,
    /// Whether that retry is the clock's (`mission.retry_interval_s`): over the radio the only
    /// one that retries every waiting leader (a leader otherwise retries when it hears
    /// standings, i.e. UAVs it can reach became free).
    pub(super) retry_clock: bool,
    /// When waiting leaders are next retried by the clock.
    pub(super) next_retry_s: f64,
    /// Negotiations held so far (each one's attempt number).
    pub(super) attempt: u32,
    /// UAVs the event log has already reported as filtered out of some task's bidders.
    pub(super) filtered_once: BTreeSet<UavId>,
}

/// The controller's buffers, reused every control step (no allocation per step).
pub(super) struct ControlBuffers {
    /// Each UAV's command of this control step.
    pub(super) commands: Vec<super::control::Command>,
    /// Each quadrotor's rotor command of this step.
    pub(super) rotor_commands: Vec<Option<crate::physics::RotorCommand>>,
    /// Every UAV's position as this control step found it.
    pub(super) positions: Vec<DVec3>,
    /// … and velocity.
    pub(super) velocities: Vec<DVec3>,
    /// Each committed UAV's service point, as placed at the last control step.
    pub(super) service: Vec<DVec3>,
    /// The tasks whose service points the last control step placed.
    pub(super) controlled_tasks: Vec<TaskId>,
}

/// What the sensors and the proximity check keep between steps.
pub(super) struct Sensing {
    /// `(target, uav)` pairs within the largest sensing radius, from Rapier's sensors.
    pub(super) in_range: BTreeSet<(TargetIx, UavIx)>,
    /// Pairs of UAVs within the safety distance (the lower first) and their closest gap.
    pub(super) near: BTreeMap<(UavIx, UavIx), NearPair>,
    /// The sensor's line-of-sight casts of this control step.
    pub(super) sight_cache: std::sync::Mutex<super::sight::SightCache>,
}

/// What the mission emits as it runs ([`super::output`]).
pub(super) struct Outputs {
    /// The event log.
    pub(super) log: super::EventLog,
    /// Where trajectory samples go (off unless asked for).
    pub(super) trajectories: super::TrajectoryLog,
    /// Tasks finished (executed), in order.
    pub(super) records: Vec<super::TaskRecord>,
    /// The timeseries so far.
    pub(super) timeseries: Vec<super::TimeseriesRow>,
    /// When the next timeseries row is due, s.
    pub(super) timeseries_next_s: f64,
}
