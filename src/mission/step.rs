//! The mission's step: [`Mission::run`] runs steps to an end time, [`Mission::step`] walks the
//! phases of [`SCHEDULE`] that are due, each through the one timing wrapper, and the phase
//! bodies: each reads the state, works out what happened or is due and applies it; the records
//! phase writes the timeseries and trajectory samples and ends the mission once every target
//! is settled.
//!
//! Plain state transitions; it never depends on rendering.

use super::{
    watch, EndReason, Fault, Mission, MissionError, MissionEvent, Phase, TargetProgress,
    TimeseriesRow, TrajectoryRow, UavActivity, SCHEDULE,
};

/// The two moments of a step: its start and its end (after Rapier's step).
#[derive(Clone, Copy, Debug)]
struct Moments {
    now: f64,
    next: f64,
}

impl Mission {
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
    pub(super) fn step_asking(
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
            Phase::Radio => self.radio_step(t),
            Phase::Game => {
                if self.radio.is_some() {
                    if self.negotiation_due(t) {
                        let mut tasks = self.take_negotiation();
                        let radio = self.radio.as_ref().expect("the radio");
                        tasks.retain(|&k| !radio.open(k));
                        self.radio_propose(t, tasks);
                    }
                    self.radio_close(t, stop)?;
                    self.radio_progress(t)?;
                } else if self.negotiation_due(t) {
                    let tasks = self.take_negotiation();
                    if !tasks.is_empty() {
                        let attempt = self.begin_attempt();
                        let agreed = self.negotiation(t, &tasks, attempt, stop, None)?;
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
        if t + 1e-9 >= self.out.timeseries_next_s {
            self.out.timeseries.push(self.row(t));
            self.out.timeseries_next_s += self.scenario.mission().timeseries_interval_s;
        }
        if self.out.trajectories.due(t) {
            let rows: Vec<TrajectoryRow> = self.trajectory_rows(t).collect();
            self.out.trajectories.write(rows);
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

    pub(super) fn finish(&mut self, reason: EndReason) {
        if self.ended.is_some() {
            return;
        }
        let t = self.time_s();
        self.out.timeseries.push(self.row(t));
        self.out.log.push(
            t,
            MissionEvent::End {
                reason,
                completed: self.totals.completed,
                failed: self.totals.failed,
            },
        );
        self.ended = Some(reason);
    }

    pub(super) fn row(&self, t: f64) -> TimeseriesRow {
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
}
