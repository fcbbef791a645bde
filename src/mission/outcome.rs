//! Every target's outcome at the end of a mission, with a reason for each one not completed
//! (MODEL.md §2c): `summary.json`'s `targets`, `targets.csv`, and `tasks.csv`'s
//! `target_outcome`. Read from the mission's state; nothing here changes it.

use super::{EndReason, Mission, TargetProgress, UavActivity};
use crate::model::TaskId;
use serde::{Deserialize, Serialize};

crate::names::closed_set! {
    /// How a target ended.
    #[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
    pub enum Outcome {
        /// Executed with every requirement met.
        Completed = "completed",
        /// No sensor ever saw it.
        NeverDetected = "never_detected",
        /// Its leader waits: no coalition of the UAVs free is feasible.
        Infeasible = "infeasible",
        /// Given up after `mission.max_attempts_per_target` attempts.
        Abandoned = "abandoned",
        /// Still being handled (or not yet appeared, or undetected again after an attempt).
        #[default]
        InProgress = "in_progress",
    }
}

/// One target's outcome: a row of `targets.csv` and an entry of `summary.json`'s `targets`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TargetOutcome {
    /// The target (and task) id.
    pub id: TaskId,
    /// How it ended.
    pub outcome: Outcome,
    /// Why, with its numbers, for every outcome but `completed` (empty then).
    pub reason: Option<String>,
}

/// Why a target that has not appeared has not: the clock (MODEL.md §2c's reasons).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum NotYet {
    /// The run goes on (or was interrupted): it may still appear.
    Later,
    /// It appears at or after `mission.duration_s`, where the run ended: it never appears.
    AfterDuration {
        /// `mission.duration_s`.
        duration_s: f64,
    },
    /// The run was given another end (`--until`, Python's `until=`) and it appears after that.
    AfterRun {
        /// Where the run ended, s.
        end_s: f64,
    },
}

impl Mission {
    /// Why a target appearing at `appear_s` that has not appeared has not: a run that ended at
    /// its end time ([`EndReason::Duration`]) ended before it. That end is `mission.duration_s`
    /// unless the run was given another (`--until`) more than a step away from it; a target at
    /// or after `mission.duration_s` counts against the duration even in a run stopped earlier.
    pub(super) fn not_yet(&self, appear_s: f64) -> NotYet {
        if self.ended != Some(EndReason::Duration) {
            return NotYet::Later;
        }
        let (end_s, duration_s, step) = (
            self.time_s(),
            self.scenario.mission().duration_s,
            self.dt_s(),
        );
        let stopped_early = end_s + step < duration_s && appear_s + step < duration_s;
        if end_s > duration_s + step || stopped_early {
            NotYet::AfterRun { end_s }
        } else {
            NotYet::AfterDuration { duration_s }
        }
    }

    /// For each appeared target never detected: how far the nearest active UAV's sensor is from
    /// seeing it now ([`crate::model::Sensor::miss_m`]), and whether sensors whose own test
    /// passed were all blocked by a building (MODEL.md §8b), by target index.
    pub(super) fn sensor_misses(&self) -> Vec<(usize, f64, bool)> {
        let obstacles = self.scenario.obstacles();
        let mut out = Vec::new();
        for (k, target) in self.targets.iter().enumerate() {
            if target.progress != TargetProgress::Undetected || self.detected.contains(&target.id) {
                continue;
            }
            let (mut miss, mut over, mut seen) = (f64::INFINITY, false, false);
            for (i, u) in self.uavs.iter().enumerate() {
                if u.activity == UavActivity::Disabled {
                    continue;
                }
                let at = self.world.uav_position(i);
                let m = u.sensor.miss_m(target.position - at);
                miss = miss.min(m);
                if m <= 0.0 && !obstacles.is_empty() {
                    over = true;
                    seen |= self.target_sees(k, i, at);
                }
            }
            out.push((k, miss, over && !seen));
        }
        out
    }

    /// Keeps each target's closest sensor approach, counts the samples buildings blocked,
    /// and how many UAVs searched (MODEL.md §2c).
    pub(super) fn apply_misses(&mut self, misses: &[(usize, f64, bool)]) {
        if misses.is_empty() {
            return;
        }
        let (mut searching, mut active) = (0u32, 0u32);
        for u in &self.uavs {
            searching += u32::from(u.activity == UavActivity::Searching);
            active += u32::from(u.activity != UavActivity::Disabled);
        }
        let coalitions: Vec<(TaskId, usize)> = self
            .active
            .values()
            .filter(|a| !a.members.is_empty())
            .map(|a| (a.task, a.members.len()))
            .collect();
        for &(k, miss, blocked) in misses {
            let t = &mut self.targets[k];
            t.closest_miss_m = t.closest_miss_m.min(miss);
            t.blocked_samples += u32::from(blocked);
            t.searchers.note(searching, active, &coalitions);
        }
    }

    /// Every target's outcome now, in id order.
    pub fn target_outcomes(&self) -> Vec<TargetOutcome> {
        self.targets
            .iter()
            .enumerate()
            .map(|(k, t)| {
                let (outcome, reason) = self.outcome_of(k);
                TargetOutcome {
                    id: t.id,
                    outcome,
                    reason,
                }
            })
            .collect()
    }

    fn outcome_of(&self, k: usize) -> (Outcome, Option<String>) {
        let t = &self.targets[k];
        let attempts = || {
            let mut s = format!("{} attempts", t.attempts());
            if t.attempts() > 0 {
                s.push_str(&format!(
                    " ({} fell short, {} released)",
                    t.shortfalls, t.released
                ));
            }
            s
        };
        match t.progress {
            TargetProgress::Done => (Outcome::Completed, None),
            TargetProgress::Abandoned => (
                Outcome::Abandoned,
                Some(format!(
                    "abandoned at {:.1} s after {} (mission.max_attempts_per_target = {})",
                    t.since_s,
                    attempts(),
                    self.scenario.mission().max_attempts_per_target
                )),
            ),
            TargetProgress::Pending => {
                let mut why = if t.appear_s.is_finite() {
                    format!(
                        "not yet appeared: appears at {} s",
                        crate::io::seconds(t.appear_s)
                    )
                } else {
                    "never appears".to_string()
                };
                match self.not_yet(t.appear_s) {
                    NotYet::Later => {}
                    NotYet::AfterDuration { duration_s } => why.push_str(&format!(
                        ", after the mission's end at {duration_s:.1} s; raise mission.duration_s"
                    )),
                    NotYet::AfterRun { end_s } => {
                        why.push_str(&format!(", after the run's end at {end_s:.1} s (--until)"))
                    }
                }
                (Outcome::InProgress, Some(why))
            }
            TargetProgress::Undetected if !self.detected.contains(&t.id) => {
                let reach = self
                    .uavs
                    .iter()
                    .map(|u| u.sensor.reach_m())
                    .fold(0.0, f64::max);
                let closest = if t.blocked_samples > 0 && t.closest_miss_m <= 0.0 {
                    format!(
                        "sensors were over it at {} of the once-a-second samples, but buildings blocked their line of sight every time",
                        t.blocked_samples
                    )
                } else if t.closest_miss_m.is_finite() {
                    format!(
                        "the closest any sensor came was {:.1} m from seeing it",
                        t.closest_miss_m
                    )
                } else {
                    "it was in the field for less than a second".to_string()
                };
                let closest = match t.searchers.scarcity() {
                    Some(scarce) => format!("{scarce}; {closest}"),
                    None => closest,
                };
                (
                    Outcome::NeverDetected,
                    Some(format!(
                        "never detected in {:.1} s since it appeared at {:.1} s: {closest} \
                         (sensors reach {reach:.0} m; UAVs search at {:.0}–{:.0} m)",
                        (self.time_s() - t.appear_s).max(0.0),
                        t.appear_s,
                        self.scenario
                            .cruise_floor_m()
                            .unwrap_or(f64::NEG_INFINITY)
                            .max(self.scenario.field().altitude_min_m),
                        self.scenario.field().altitude_max_m
                    )),
                )
            }
            TargetProgress::Undetected => (
                Outcome::InProgress,
                Some(format!(
                    "undetected again since {:.1} s after {}",
                    t.since_s,
                    attempts()
                )),
            ),
            TargetProgress::Detected => {
                let waiting = self.active.get(&t.id).is_some_and(|a| {
                    self.uavs[self.uav_index[&a.leader]].activity == UavActivity::Waiting(t.id)
                });
                match (&t.infeasible, waiting) {
                    (Some(why), true) => (
                        Outcome::Infeasible,
                        Some(format!("infeasible since {:.1} s: {why}", t.since_s)),
                    ),
                    _ => (
                        Outcome::InProgress,
                        Some(format!("detected at {:.1} s; negotiating", t.since_s)),
                    ),
                }
            }
            TargetProgress::Served => {
                let (members, arrived) = self
                    .active
                    .get(&t.id)
                    .map_or((0, 0), |a| (a.members.len(), a.arrived.len()));
                (
                    Outcome::InProgress,
                    Some(format!(
                        "a coalition of {members} formed at {:.1} s; {arrived} of {members} at \
                         their service points",
                        t.since_s
                    )),
                )
            }
        }
    }
}
