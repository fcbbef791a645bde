//! The mission's step, declared once (avian's `PhysicsStepSet`): its phases in the order they
//! run ([`SCHEDULE`]), how often each runs ([`Cadence`], counted in physics steps by the
//! [`Clock`], the one place the mission reads `physics.dt_s`), and one timing wrapper
//! ([`Timing`]) that every phase goes through, whose figures `covey run --bench` prints phase by
//! phase. [`super::Mission::step`] walks the list; each phase reads the state, works out what
//! happened or is due and applies it, and no phase calls another.
//!
//! Plain data and the wall clock of the profile; it never depends on rendering.

use crate::physics::PhysicsSettings;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

/// Near misses, field exits and refills are checked at this rate, Hz (a query per committed UAV).
pub const PROXIMITY_CHECK_HZ: f64 = 20.0;

crate::names::closed_set! {
    /// A phase of the mission's step, named as `covey run --bench` prints it.
    #[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
    pub enum Phase {
        /// Targets appear and move.
        Targets = "targets",
        /// Setpoints, avoidance and each UAV's controller.
        Controls = "controls",
        /// The quadrotors' rotor thrusts.
        Rotors = "rotors",
        /// Rapier's step (and the level of detail's free flight).
        Physics = "rapier",
        /// Rapier's contacts and sensor changes applied: collisions, faults, detections.
        Sensors = "sensors and contacts",
        /// The radio (`network.model = "radio"`): frames on the channel and what UAVs heard.
        Radio = "radio",
        /// The game: negotiations, arrivals and executions.
        Game = "game",
        /// Field crossings, refills, near misses, stuck members and the retry timer.
        Proximity = "proximity",
        /// The sensors' missed detections, sampled once a simulated second.
        Misses = "sensor misses",
        /// The timeseries and trajectory records and the end check.
        Records = "records",
    }
}

/// How often a phase runs, in physics steps.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Cadence {
    /// Every step.
    Step,
    /// Every control step (`physics.control_hz`).
    Control,
    /// At [`PROXIMITY_CHECK_HZ`].
    Proximity,
    /// Once a simulated second.
    Second,
}

/// The mission's step: its phases in order, each with its cadence.
pub const SCHEDULE: [(Phase, Cadence); 10] = [
    (Phase::Targets, Cadence::Step),
    (Phase::Controls, Cadence::Control),
    (Phase::Rotors, Cadence::Step),
    (Phase::Physics, Cadence::Step),
    (Phase::Sensors, Cadence::Step),
    (Phase::Radio, Cadence::Step),
    (Phase::Game, Cadence::Step),
    (Phase::Proximity, Cadence::Proximity),
    (Phase::Misses, Cadence::Second),
    (Phase::Records, Cadence::Step),
];

impl Phase {
    /// Its place in [`SCHEDULE`].
    fn index(self) -> usize {
        self as usize
    }
}

/// The mission's sense of time: the physics step and every cadence, counted once from the
/// physics settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Clock {
    dt_s: f64,
    control_every: u64,
    proximity_every: u64,
    second_every: u64,
}

impl Clock {
    /// The clock of `physics`.
    pub fn new(physics: &PhysicsSettings) -> Clock {
        let dt_s = physics.dt_s;
        let every = |period_s: f64| (period_s / dt_s).round().max(1.0) as u64;
        Clock {
            dt_s,
            control_every: physics.control_every(),
            proximity_every: every(1.0 / PROXIMITY_CHECK_HZ),
            second_every: every(1.0),
        }
    }

    /// The physics step, seconds.
    pub fn dt_s(&self) -> f64 {
        self.dt_s
    }

    /// Physics steps per control step.
    pub fn control_every(&self) -> u64 {
        self.control_every
    }

    /// Physics steps per simulated second.
    pub fn second_every(&self) -> u64 {
        self.second_every
    }

    /// Whether a phase of `cadence` runs when `steps` physics steps have been taken.
    pub fn due(&self, cadence: Cadence, steps: u64) -> bool {
        let every = match cadence {
            Cadence::Step => 1,
            Cadence::Control => self.control_every,
            Cadence::Proximity => self.proximity_every,
            Cadence::Second => self.second_every,
        };
        steps % every == 0
    }

    /// The sim time after `steps` steps, to the microsecond (so a time prints as `13.804167`,
    /// not `13.804166666666665`: the shortest text that names its step, for any step of 2 µs
    /// or more).
    pub fn time_after(&self, steps: u64) -> f64 {
        (steps as f64 * self.dt_s * 1e6).round() / 1e6
    }
}

/// Wall time per phase of the mission's steps, seconds, with two parts of phases measured
/// inside them.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PhaseTimes {
    by_phase: [f64; SCHEDULE.len()],
    /// Of the controls: ORCA, finding each UAV's neighbours and adjusting its velocity (0
    /// without avoidance).
    pub avoidance_s: f64,
    /// Of the controls and the reactions: the line-of-sight ray casts and obstacle routing (0
    /// in a world without obstacles).
    pub sight_s: f64,
}

impl PhaseTimes {
    /// The wall time of `phase`, s.
    pub fn of(&self, phase: Phase) -> f64 {
        self.by_phase[phase.index()]
    }

    /// Every phase with its wall time, in the order of [`SCHEDULE`].
    pub fn phases(&self) -> impl Iterator<Item = (Phase, f64)> + '_ {
        SCHEDULE.iter().map(|&(p, _)| (p, self.of(p)))
    }

    /// The time of every phase after physics: what the mission does with Rapier's step.
    pub fn reactions_s(&self) -> f64 {
        self.phases()
            .filter(|(p, _)| *p > Phase::Physics)
            .map(|(_, s)| s)
            .sum()
    }
}

/// The profile of a mission that is timed (`covey run --bench`): every phase through
/// [`Timing::phase`], and the parts measured inside phases (on the controller's pool too, so
/// atomics).
#[derive(Debug, Default)]
pub struct Timing {
    times: Option<PhaseTimes>,
    /// Line-of-sight work of this step, ns.
    sight_ns: AtomicU64,
    /// Avoidance work of this step, ns.
    avoidance_ns: AtomicU64,
}

/// A part of a phase timed inside it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Part {
    /// Line-of-sight casts and obstacle routing.
    Sight,
    /// ORCA avoidance.
    Avoidance,
}

impl Timing {
    /// Times from now on.
    pub fn enable(&mut self) {
        self.times = Some(PhaseTimes::default());
    }

    /// Whether the mission is timed.
    pub fn on(&self) -> bool {
        self.times.is_some()
    }

    /// The times so far (`None` when not timed).
    pub fn times(&self) -> Option<PhaseTimes> {
        self.times
    }

    /// When timed, the start of a phase.
    pub fn start(&self) -> Option<Instant> {
        self.on().then(Instant::now)
    }

    /// Adds the wall time since `started` to `phase` (nothing when not timed).
    pub fn phase(&mut self, phase: Phase, started: Option<Instant>) {
        if let (Some(t), Some(c)) = (self.times.as_mut(), started) {
            t.by_phase[phase.index()] += c.elapsed().as_secs_f64();
        }
    }

    /// `f()`, its wall time added to `part` when timed (callable from the controller's pool).
    pub fn part<T>(&self, part: Part, f: impl FnOnce() -> T) -> T {
        if !self.on() {
            return f();
        }
        let c = Instant::now();
        let out = f();
        let ns = c.elapsed().as_nanos() as u64;
        self.counter(part).fetch_add(ns, Ordering::Relaxed);
        out
    }

    /// Adds `s` seconds to `part` (a part timed by someone else).
    pub fn add_part(&self, part: Part, s: f64) {
        if self.on() {
            self.counter(part)
                .fetch_add((s * 1e9) as u64, Ordering::Relaxed);
        }
    }

    /// Moves the parts measured in this step into the times.
    pub fn end_step(&mut self) {
        if !self.on() {
            return;
        }
        let sight = self.sight_ns.swap(0, Ordering::Relaxed) as f64 * 1e-9;
        let avoidance = self.avoidance_ns.swap(0, Ordering::Relaxed) as f64 * 1e-9;
        if let Some(t) = self.times.as_mut() {
            t.sight_s += sight;
            t.avoidance_s += avoidance;
        }
    }

    fn counter(&self, part: Part) -> &AtomicU64 {
        match part {
            Part::Sight => &self.sight_ns,
            Part::Avoidance => &self.avoidance_ns,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_schedule_lists_every_phase_once_in_declaration_order() {
        assert_eq!(SCHEDULE.len(), Phase::ALL.len());
        for (i, (p, _)) in SCHEDULE.iter().enumerate() {
            assert_eq!(p.index(), i, "{p:?} is out of place");
            assert_eq!(Phase::ALL[i], *p);
        }
    }

    #[test]
    fn cadences_count_in_physics_steps() {
        // 240 Hz physics, 60 Hz control: every 4th step controls, every 12th checks
        // proximity (20 Hz), every 240th samples misses.
        let c = Clock::new(&PhysicsSettings::default());
        assert_eq!(c.dt_s(), PhysicsSettings::default().dt_s);
        let steps = |cadence| (1..=240).filter(|&s| c.due(cadence, s)).count();
        assert_eq!(steps(Cadence::Step), 240);
        assert_eq!(steps(Cadence::Control) as u64, 240 / c.control_every());
        assert_eq!(steps(Cadence::Proximity), 20);
        assert_eq!(steps(Cadence::Second), 1);
        assert_eq!(c.time_after(3), (3.0 * c.dt_s() * 1e6_f64).round() / 1e6);
    }
}
