//! No mission sits idle while work is possible (MODEL.md §2c): waiting leaders are retried at
//! least every `mission.retry_interval_s`, and a member that makes no progress to its service
//! point for `mission.stuck_after_s` is `stuck`: its coalition re-assigns the slots once, and
//! stuck again it is released, its target counting an attempt. The phases here read the state
//! and return what they found; the actions apply it.

use super::state::{Approaching, TargetIx};
use super::{Mission, MissionError, MissionEvent, ReleaseReason, TargetProgress, UavActivity};
use crate::model::{TaskId, UavId};

/// A flying member's distance to its service point at a proximity check.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Approach {
    task: TaskId,
    uav: UavId,
    distance_m: f64,
}

/// A member that came no closer than 1 m for `mission.stuck_after_s`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Stuck {
    task: TaskId,
    uav: UavId,
    distance_m: f64,
    stalled_s: f64,
}

/// What counts as progress: coming this much closer to the service point, metres.
pub const PROGRESS_M: f64 = 1.0;

impl Mission {
    /// Whether waiting leaders are due a retry by the clock at `t`: some leader waits and
    /// `mission.retry_interval_s` has passed since the last timed retry.
    pub(super) fn retry_timer_due(&self, t: f64) -> bool {
        t + 1e-9 >= self.queue.next_retry_s
            && self
                .uavs
                .iter()
                .any(|u| matches!(u.activity, UavActivity::Waiting(_)))
    }

    /// Marks waiting leaders for a retry now and sets the next timed retry.
    pub(super) fn retry_now(&mut self, t: f64) {
        self.queue.retry_due = true;
        self.queue.retry_clock = true;
        self.queue.next_retry_s = t + self.scenario.mission().retry_interval_s;
    }

    /// Every flying member's distance to its service point (as placed at the last control
    /// step), task by task.
    pub(super) fn approaches(&self) -> Vec<Approach> {
        let mut out = Vec::new();
        for (task, a) in self.agreed_tasks() {
            for &m in &a.members {
                let i = self.uav_index[&m];
                if self.uavs[i].activity == UavActivity::Flying(task) {
                    out.push(Approach {
                        task,
                        uav: m,
                        distance_m: self.world.uav_position(i).distance(self.buffers.service[i]),
                    });
                }
            }
        }
        out
    }

    /// Updates each member's approach record and returns the members stuck at `t`.
    pub(super) fn track_approaches(&mut self, t: f64, approaches: &[Approach]) -> Vec<Stuck> {
        let after = self.scenario.mission().stuck_after_s;
        let mut stuck = Vec::new();
        for ap in approaches {
            let Some(a) = self.active.get_mut(&ap.task) else {
                continue;
            };
            let rec = a.approach.entry(ap.uav).or_insert(Approaching {
                best_m: ap.distance_m,
                since_s: t,
            });
            if ap.distance_m < rec.best_m - PROGRESS_M {
                *rec = Approaching {
                    best_m: ap.distance_m,
                    since_s: t,
                };
            } else if t - rec.since_s >= after {
                stuck.push(Stuck {
                    task: ap.task,
                    uav: ap.uav,
                    distance_m: ap.distance_m,
                    stalled_s: t - rec.since_s,
                });
            }
        }
        // One stuck member per task per check is enough to act on.
        stuck.dedup_by_key(|s| s.task);
        stuck
    }

    /// A stuck member: the first time, its coalition's slots are re-assigned from where the
    /// members are now and every approach starts over; the second time, the coalition is
    /// released.
    pub(super) fn apply_stuck(&mut self, t: f64, s: Stuck) -> Result<(), MissionError> {
        let Some(a) = self.active.get_mut(&s.task) else {
            return Ok(());
        };
        self.out.log.push(
            t,
            MissionEvent::Stuck {
                task: s.task,
                uav: s.uav,
                distance_m: s.distance_m,
                stalled_s: s.stalled_s,
            },
        );
        if !a.reassigned {
            a.reassigned = true;
            a.approach.clear();
            return self.assign_slots(t, s.task);
        }
        self.release_coalition(t, s.task, ReleaseReason::Stuck);
        Ok(())
    }

    /// Releases `task`'s coalition: every member goes back to searching, the target can be
    /// detected again, and this counts as one of its attempts (abandoned after
    /// `mission.max_attempts_per_target`).
    pub(super) fn release_coalition(&mut self, t: f64, task: TaskId, reason: ReleaseReason) {
        let Some(a) = self.active.remove(&task) else {
            return;
        };
        let mut members = a.members.clone();
        if !members.contains(&a.leader) {
            members.push(a.leader);
            members.sort_unstable();
        }
        self.out.log.push(
            t,
            MissionEvent::CoalitionReleased {
                task,
                leader: a.leader,
                members: members.clone(),
                reason,
            },
        );
        for m in members {
            let i = self.uav_index[&m];
            if self.uavs[i].activity.task() == Some(task) {
                self.uavs[i].activity = UavActivity::Searching;
                self.next_search_setpoint(i, true);
            }
        }
        self.targets[a.target].released += 1;
        self.count_attempt(a.target, t);
        self.queue.retry_due = true;
    }

    /// A target after a failed attempt (a shortfall or a released coalition): back to
    /// undetected, or after `mission.max_attempts_per_target` attempts abandoned and out of the
    /// world.
    pub(super) fn count_attempt(&mut self, k: usize, t: f64) {
        let max_attempts = self.scenario.mission().max_attempts_per_target;
        let target = &mut self.targets[k];
        if target.attempts() < max_attempts {
            target.enter(TargetProgress::Undetected, t);
            return;
        }
        target.enter(TargetProgress::Abandoned, t);
        let (task, attempts) = (target.id, target.attempts());
        self.out
            .log
            .push(t, MissionEvent::TargetAbandoned { task, attempts });
        self.world.remove_target(k);
        self.sensing.in_range.retain(|&(x, _)| x != TargetIx(k));
    }
}
