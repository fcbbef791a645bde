//! The protocol in flight (MODEL.md §2): targets appear, a searching UAV in range detects one and
//! leads its task, the leaders negotiate through the game, members fly out and arrive, the task
//! is executed and credited, spent members refill at the base, and a disabled member makes its
//! coalition form again. Each `*s()` phase reads the state and returns what is due; the step
//! passes it to the matching action here. A beamforming failure is a [`MissionError`], never
//! zero relay power.

use super::{
    ActiveTask, DisableReason, HandoverReason, Mission, MissionError, MissionEvent, TargetIx,
    TargetProgress, TaskRecord, TrustChange, UavActivity, UavIx,
};
use crate::game::{
    execute_spending, settle, Attempt, Channels, Coalition, CoverageRow, Explanation,
    NegotiationEvent, Settled,
};
use crate::model::{Standing, Task, TaskId, Trust, Uav, UavId};
use std::collections::BTreeMap;

/// A searching UAV whose sensor sees an undetected target (MODEL.md §2b).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Detection {
    target: usize,
    uav: usize,
    distance_m: f64,
}

/// What a negotiation agreed, with everything computed that its application needs.
pub(super) struct Negotiated {
    pub(super) events: Vec<NegotiationEvent>,
    pub(super) coalitions: Vec<Agreed>,
    /// The channels' sources, with every bidder's line of sight (MODEL.md §8b).
    pub(super) channels: Channels,
}

/// One coalition of a negotiation and, when it formed, its Table 1 and relay powers.
pub(super) struct Agreed {
    pub(super) coalition: Coalition,
    pub(super) table: Vec<CoverageRow>,
    pub(super) relay_power_w: Vec<f64>,
    pub(super) why: Option<Explanation>,
}

impl Mission {
    /// Puts the targets due by `t` into the field.
    pub(super) fn appear_targets(&mut self, t: f64) {
        while self.appeared < self.appear_order.len() {
            let k = self.appear_order[self.appeared];
            if self.targets[k].appear_s > t + 1e-9 {
                break;
            }
            self.appeared += 1;
            let target = &mut self.targets[k];
            target.enter(TargetProgress::Undetected, t);
            let (id, p) = (target.id, target.position);
            self.world.add_target(k, p, self.sensor_radius_m);
            self.out.log.push(
                t,
                MissionEvent::Appear {
                    task: id,
                    position: p.to_array(),
                },
            );
        }
    }

    /// Searching UAVs whose own sensor sees an undetected target ([`crate::model::Sensor::sees`],
    /// the exact test), among the pairs Rapier's broad phase reports within the largest reach.
    pub(super) fn detections(&self) -> Vec<Detection> {
        let mut found = Vec::new();
        for &(TargetIx(k), UavIx(i)) in &self.sensing.in_range {
            let target = &self.targets[k];
            if target.progress != TargetProgress::Undetected
                || self.uavs[i].activity != UavActivity::Searching
            {
                continue;
            }
            let at = self.world.uav_position(i);
            let offset = target.position - at;
            // In a world with obstacles, only with line of sight (MODEL.md §2b, §8b).
            if self.uavs[i].sensor.sees(offset) && self.target_sees(k, i, at) {
                let d = offset.length();
                found.push(Detection {
                    target: k,
                    uav: i,
                    distance_m: d,
                });
            }
        }
        found
    }

    /// The detector leads the target's task and the negotiation window opens. A UAV leads one
    /// task and a target is led once, so a detection made stale by an earlier one is dropped.
    pub(super) fn start_task(&mut self, t: f64, d: Detection) {
        let (k, i) = (d.target, d.uav);
        if self.targets[k].progress != TargetProgress::Undetected
            || self.uavs[i].activity != UavActivity::Searching
        {
            return;
        }
        let (task, leader) = (self.targets[k].id, self.uavs[i].uav.id);
        self.targets[k].enter(TargetProgress::Detected, t);
        self.uavs[i].activity = UavActivity::Leading(task);
        self.detected.insert(task);
        self.out.log.push(
            t,
            MissionEvent::Detection {
                uav: leader,
                task,
                distance_m: d.distance_m,
            },
        );
        self.active
            .insert(task, ActiveTask::detected(task, k, leader, t));
        self.queue.to_negotiate.insert(task);
        self.queue
            .negotiation_close_s
            .get_or_insert(t + self.scenario.game().negotiation_window_s);
    }

    /// Whether the leaders negotiate at `t`: their window closed, or UAVs freed up while no
    /// window is open.
    pub(super) fn negotiation_due(&self, t: f64) -> bool {
        match self.queue.negotiation_close_s {
            Some(close) => t + 1e-9 >= close,
            None => self.queue.retry_due,
        }
    }

    /// The task of `a` as the game sees it now.
    pub(super) fn task_now(&self, a: &ActiveTask) -> Task {
        let target = &self.targets[a.target];
        Task {
            id: a.task,
            leader: a.leader,
            position: target.position,
            requirement: target.requirement.clone(),
        }
    }

    /// Logs the negotiation and puts its coalitions to work: formed ones fly out, leaders with
    /// no feasible coalition wait.
    pub(super) fn apply_negotiation(&mut self, t: f64, n: Negotiated) -> Result<(), MissionError> {
        for e in &n.events {
            if let NegotiationEvent::Filtered(f) = e {
                if self.queue.filtered_once.insert(f.uav) {
                    self.out.log.push(t, MissionEvent::Filtered(f.clone()));
                }
            }
            for event in MissionEvent::from_negotiation(e) {
                self.out.log.push(t, event.with_sight(&n.channels));
            }
        }
        let formed = n
            .coalitions
            .iter()
            .map(|a| &a.coalition)
            .filter(|c| c.formed);
        self.tally_sight(&n.channels, formed);
        for Agreed {
            coalition: c,
            table,
            relay_power_w,
            why,
        } in n.coalitions
        {
            let task = c.task;
            if c.handed_over_from.is_some() {
                self.take_over(task, c.leader);
            }
            if !c.formed {
                // An unassigned task's untrusted detector holds it until a trusted UAV is free;
                // the negotiation already logged why.
                let leader = self.uav_index[&c.leader];
                self.uavs[leader].activity = UavActivity::Waiting(task);
                if c.unassigned {
                    continue;
                }
                let reason = c
                    .infeasibility
                    .as_ref()
                    .map(|x| x.sentence_by(self.scenario.resources(), self.method_name()));
                if let Some(a) = self.active.get(&task) {
                    self.targets[a.target].infeasible = reason.clone();
                }
                self.out.log.push(
                    t,
                    MissionEvent::Infeasible {
                        task,
                        leader: c.leader,
                        reason: reason.unwrap_or_default(),
                    },
                );
                continue;
            }
            self.out.log.push(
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
                self.uavs[k].activity = UavActivity::Flying(task);
            }
            if let Some(a) = self.active.get_mut(&task) {
                a.members = c.members.clone();
                a.size = a.size.max(c.members.len());
                a.formed_s = t;
                a.relay_power_w = relay_power_w;
                a.table = table;
                a.coalition = Some(c);
                a.why = why;
                // A coalition formed again (after a member dropped out) starts its approach
                // afresh, with its one re-assignment unspent.
                a.approach.clear();
                a.reassigned = false;
                let target = &mut self.targets[a.target];
                target.enter(TargetProgress::Served, t);
                target.infeasible = None;
            }
            self.assign_slots(t, task)?;
        }
        Ok(())
    }

    /// `to` leads `task` in place of its untrusted detector (MODEL.md §7b), which goes back to
    /// searching.
    fn take_over(&mut self, task: TaskId, to: UavId) {
        let Some(a) = self.active.get_mut(&task) else {
            return;
        };
        let from = std::mem::replace(&mut a.leader, to);
        let i = self.uav_index[&from];
        if self.uavs[i].activity.task() == Some(task) {
            self.uavs[i].activity = UavActivity::Searching;
            self.next_search_setpoint(i, true);
        }
        let k = self.uav_index[&to];
        self.uavs[k].activity = UavActivity::Leading(task);
    }

    /// Tasks whose members have all served for the service time by `t`.
    pub(super) fn executions_due(&self, t: f64) -> Vec<TaskId> {
        let service = self.scenario.mission().service_time_s;
        self.buffers
            .controlled_tasks
            .iter()
            .filter(|task| {
                self.active.get(*task).is_some_and(|a| {
                    a.coalition.is_some()
                        && !a.members.is_empty()
                        && a.all_arrived_s
                            .is_some_and(|since| t + 1e-9 >= since + service)
                })
            })
            .copied()
            .collect()
    }

    /// Executes `task` (MODEL.md §6): members spend what they hold, credits are updated
    /// (MODEL.md §7), the task is recorded, and members go back to searching or to refill.
    pub(super) fn execute(&mut self, task: TaskId, t: f64) {
        let Some(a) = self.active.remove(&task) else {
            return;
        };
        let scenario = std::sync::Arc::clone(&self.scenario);
        let game_task = self.task_now(&a);
        let member_index: Vec<usize> = a.members.iter().map(|m| self.uav_index[m]).collect();
        for &i in &member_index {
            self.uavs[i].uav.position = self.world.uav_position(i);
        }
        // Failed attempts at this target before this one: keys the withholding draws, and this
        // execution is attempt `failed_before + 1` in tasks.csv.
        let failed_before = self.targets[a.target].attempts();
        let outcome = {
            let members: Vec<&Uav> = member_index.iter().map(|&i| &self.uavs[i].uav).collect();
            execute_spending(
                &game_task,
                &members,
                scenario.resources(),
                Attempt {
                    seed: scenario.seed(),
                    attempt: u64::from(failed_before),
                },
                scenario.game().shortfall_spends,
            )
        };
        for (m, &i) in member_index.iter().enumerate() {
            for (r, s) in self.uavs[i].uav.resources.iter_mut().zip(&outcome.spent[m]) {
                *r = (*r - s).max(0.0);
            }
        }
        let completed = outcome.completed();
        self.out.log.push(
            t,
            MissionEvent::Execution {
                task,
                members: a.members.clone(),
                completed,
                shortfall: outcome
                    .shortfall
                    .iter()
                    .map(|&j| scenario.resources()[j].name.clone())
                    .collect(),
            },
        );
        self.settle_execution(task, t, &outcome, &game_task, &a.members);
        self.radio_standings(t, task, a.leader, a.members.len());
        self.settle_target(a.target, completed, t);
        self.out.records.push(TaskRecord {
            task,
            attempt: failed_before + 1,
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
            obstacle_collisions: a.obstacle_collisions,
            impacts: a.impacts,
        });
        for &i in &member_index {
            self.release(i, t);
        }
        self.queue.retry_due = true;
    }

    /// Credits and trust after `task`'s execution (`outcome`, by `members`), written back to the
    /// fleet and logged.
    fn settle_execution(
        &mut self,
        task: TaskId,
        t: f64,
        outcome: &crate::game::Outcome,
        game_task: &Task,
        members: &[UavId],
    ) {
        let scenario = std::sync::Arc::clone(&self.scenario);
        let mut standings: BTreeMap<UavId, Standing> = self
            .uavs
            .iter()
            .map(|u| {
                let s = Standing {
                    credit: u.uav.credit,
                    trust: u.uav.trust,
                };
                (u.uav.id, s)
            })
            .collect();
        let Settled {
            credits: updates,
            trust: changes,
        } = settle(
            &mut standings,
            std::slice::from_ref(outcome),
            &[game_task],
            scenario.resources(),
            scenario.game(),
        );
        for u in &mut self.uavs {
            let s = standings[&u.uav.id];
            (u.uav.credit, u.uav.trust) = (s.credit, s.trust);
        }
        if !updates.is_empty() {
            self.out.log.push(
                t,
                MissionEvent::CreditUpdate {
                    task,
                    members: updates
                        .iter()
                        .filter(|u| members.contains(&u.uav))
                        .map(Into::into)
                        .collect(),
                },
            );
        }
        if !changes.is_empty() {
            let pooled = crate::game::pooled_share(
                scenario.game().expect_prior,
                standings.iter().map(|(&u, s)| (u, s.trust)),
            );
            self.out.log.push(
                t,
                MissionEvent::TrustUpdate {
                    task,
                    members: changes
                        .iter()
                        .map(|c| TrustChange {
                            uav: c.uav,
                            delivered: c.delivered,
                            w: c.weight,
                            shortfall_theirs: c.blamed,
                            trust: scenario.game().trust_of(c.after),
                            s: c.after.s,
                            f: c.after.f,
                            expected: c.after.expected().unwrap_or(pooled),
                        })
                        .collect(),
                },
            );
        }
    }

    /// A target after its execution: done and out of the world, or a failed attempt
    /// ([`Mission::count_attempt`]).
    fn settle_target(&mut self, k: usize, completed: bool, t: f64) {
        let target = &mut self.targets[k];
        if completed {
            target.enter(TargetProgress::Done, t);
            self.totals.completed += 1;
            self.world.remove_target(k);
            self.sensing.in_range.retain(|&(x, _)| x != TargetIx(k));
        } else {
            target.shortfalls += 1;
            self.totals.failed += 1;
            self.count_attempt(k, t);
        }
    }

    /// A member after an execution: back to the base when it holds less than
    /// `replenish_below` of what it started with of some resource type (a type it has run out of
    /// makes it useless to every task that needs it), else back to searching.
    fn release(&mut self, i: usize, t: f64) {
        let ms = self.scenario.mission();
        let u = &self.uavs[i];
        let low = u
            .uav
            .resources
            .iter()
            .zip(&u.start_resources)
            .any(|(&left, &start)| start > 0.0 && left < ms.replenish_below * start);
        if ms.replenish && low {
            self.uavs[i].activity = UavActivity::Returning;
            let id = self.uavs[i].uav.id;
            self.out.log.push(t, MissionEvent::Replenishing { uav: id });
        } else {
            self.uavs[i].activity = UavActivity::Searching;
            self.next_search_setpoint(i, true);
        }
    }

    /// Returning UAVs at their refill slot.
    pub(super) fn refills_due(&self) -> Vec<usize> {
        let arrival = self.scenario.mission().arrival_radius_m;
        (0..self.uavs.len())
            .filter(|&i| {
                self.uavs[i].activity == UavActivity::Returning
                    && self.world.uav_position(i).distance(self.refill_point(i)) <= arrival
            })
            .collect()
    }

    /// UAV `i` refills and searches again.
    pub(super) fn refill(&mut self, t: f64, i: usize) {
        let u = &mut self.uavs[i];
        u.uav.resources = u.start_resources.clone();
        u.activity = UavActivity::Searching;
        let id = u.uav.id;
        self.out.log.push(t, MissionEvent::Replenished { uav: id });
        self.next_search_setpoint(i, true);
        self.queue.retry_due = true;
    }

    /// Credits now, by UAV.
    pub fn credits(&self) -> BTreeMap<UavId, f64> {
        self.uavs.iter().map(|u| (u.uav.id, u.uav.credit)).collect()
    }

    /// Trust evidence now, by UAV (MODEL.md §7b).
    pub fn trust(&self) -> BTreeMap<UavId, Trust> {
        self.uavs.iter().map(|u| (u.uav.id, u.uav.trust)).collect()
    }

    /// Takes UAV `i` out of the mission; its coalition forms again without it (a member takes
    /// over a task whose leader dropped out; a task with no member left is abandoned).
    pub(super) fn disable(&mut self, i: usize, t: f64, reason: DisableReason) {
        let before = self.uavs[i].activity;
        self.uavs[i].activity = UavActivity::Disabled;
        self.world.cut_thrust(i);
        let id = self.uavs[i].uav.id;
        self.out
            .log
            .push(t, MissionEvent::Disabled { uav: id, reason });
        self.sensing.in_range.retain(|&(_, u)| u != UavIx(i));
        let Some(task) = before.task() else {
            return;
        };
        let Some(mut a) = self.active.remove(&task) else {
            return;
        };
        a.members.retain(|&m| m != id);
        a.arrived.remove(&id);
        let leader = if a.leader == id {
            let Some(next) = a.members.first().copied() else {
                self.out.log.push(t, MissionEvent::Abandoned { task });
                self.targets[a.target].enter(TargetProgress::Undetected, t);
                self.queue.retry_due = true;
                return;
            };
            self.out.log.push(
                t,
                MissionEvent::LeaderHandover {
                    task,
                    from: id,
                    to: next,
                    reason: HandoverReason::Disabled,
                },
            );
            next
        } else {
            a.leader
        };
        if a.coalition.is_some() {
            self.out
                .log
                .push(t, MissionEvent::Reformation { task, without: id });
        }
        // The remaining members are released and the leader negotiates again now.
        for &m in &a.members {
            let k = self.uav_index[&m];
            if m != leader {
                self.uavs[k].activity = UavActivity::Searching;
                self.next_search_setpoint(k, true);
            }
        }
        let k = self.uav_index[&leader];
        self.uavs[k].activity = UavActivity::Leading(task);
        a.leader = leader;
        a.members.clear();
        a.arrived.clear();
        a.all_arrived_s = None;
        a.coalition = None;
        self.targets[a.target].enter(TargetProgress::Detected, t);
        self.active.insert(task, a);
        self.queue.to_negotiate.insert(task);
        self.queue.negotiation_close_s.get_or_insert(t);
        self.queue.retry_due = true;
    }
}
