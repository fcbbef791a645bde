//! What the leaders negotiate: the tasks due, the attempt, the UAVs no leader may ask, and the
//! formation itself with each formed coalition's Table 1 and relay powers (MODEL.md §2 steps
//! 3–7). [`Mission::negotiation`] reads the mission and changes nothing; the application of
//! what it agreed is in `tasks.rs`.

use super::tasks::{Agreed, Negotiated};
use super::{Mission, MissionError, UavActivity};
use crate::comms;
use crate::game::{coverage_table, explain, form_coalitions_by, Explanation, Problem};
use crate::model::{Task, TaskId, Uav, UavId};
use glam::DVec3;
use std::collections::{BTreeMap, BTreeSet};

impl Mission {
    /// Brings every UAV's game position up to date with the physics.
    fn sync_positions(&mut self) {
        for (i, u) in self.uavs.iter_mut().enumerate() {
            u.uav.position = self.world.uav_position(i);
        }
    }

    /// Takes the tasks due for negotiation (the window closed), plus every waiting leader's when
    /// UAVs freed up, and closes the window; empty when none is due.
    pub(super) fn take_negotiation(&mut self) -> BTreeSet<TaskId> {
        self.queue.negotiation_close_s = None;
        let clock = std::mem::take(&mut self.queue.retry_clock);
        // Over the radio a leader cannot know that a UAV far away became free: every waiting
        // leader retries on the clock, and each one when it hears standings (`radio.rs`).
        let retry = std::mem::take(&mut self.queue.retry_due) && (self.radio.is_none() || clock);
        let mut tasks: BTreeSet<TaskId> = std::mem::take(&mut self.queue.to_negotiate);
        if retry {
            tasks.extend(self.uavs.iter().filter_map(|u| match u.activity {
                UavActivity::Waiting(k) => Some(k),
                _ => None,
            }));
        }
        tasks
    }

    /// Starts negotiation attempt `attempt + 1` (its channel draws) with every UAV where the
    /// physics has it; returns the attempt's number.
    pub(super) fn begin_attempt(&mut self) -> u32 {
        self.sync_positions();
        self.queue.attempt += 1;
        self.queue.attempt
    }

    /// [`Mission::begin_attempt`] with the UAVs where `positions` has them (a radio leader forms
    /// with the positions as of its proposal).
    pub(super) fn begin_attempt_at(&mut self, positions: &[DVec3]) -> u32 {
        for (u, &p) in self.uavs.iter_mut().zip(positions) {
            u.uav.position = p;
        }
        self.queue.attempt += 1;
        self.queue.attempt
    }

    /// Negotiates `tasks` as attempt `attempt` ([`Mission::begin_attempt`]): forms their
    /// coalitions with the mission's method and computes each formed coalition's Table 1 and
    /// relay powers; with `heard` (the radio), a leader asks only the UAVs whose bids it
    /// received. Reads the mission; changes nothing.
    pub(super) fn negotiation(
        &self,
        t: f64,
        tasks: &BTreeSet<TaskId>,
        attempt: u32,
        stop: Option<crate::game::StopCheck<'_>>,
        heard: Option<&BTreeMap<TaskId, BTreeSet<UavId>>>,
    ) -> Result<Negotiated, MissionError> {
        let scenario = &self.scenario;
        let game_tasks: Vec<Task> = tasks
            .iter()
            .filter_map(|k| self.active.get(k))
            .map(|a| self.task_now(a))
            .collect();
        let uavs: Vec<Uav> = self
            .uavs
            .iter()
            .filter(|u| u.activity != UavActivity::Disabled)
            .map(|u| u.uav.clone())
            .collect();
        let busy = self.busy(&game_tasks);
        let channels = self.sighted(|| scenario.channels(attempt, &uavs, &game_tasks, &busy));
        let declines: Vec<(TaskId, UavId)> = heard.map_or_else(Vec::new, |h| {
            let all = uavs.iter().map(|u| u.id);
            h.iter()
                .flat_map(|(&k, bids)| {
                    all.clone()
                        .filter(|u| !bids.contains(u))
                        .map(move |u| (k, u))
                })
                .collect()
        });
        let problem = Problem {
            busy: &busy,
            declines: &declines,
            stop,
            time_s: t,
            ..scenario.problem(&uavs, &game_tasks, &channels)
        };
        let first_task = game_tasks.first().map_or(TaskId(0), |x| x.id);
        let formation =
            form_coalitions_by(&problem, self.former()).map_err(|source| MissionError::Game {
                t_s: t,
                task: first_task,
                source,
            })?;
        let mut coalitions = Vec::with_capacity(formation.coalitions.len());
        let mut whys: BTreeMap<TaskId, Explanation> = if self.explain {
            formation
                .coalitions
                .iter()
                .filter_map(|c| explain(&formation, c.task).map(|e| (c.task, e)))
                .collect()
        } else {
            BTreeMap::new()
        };
        for c in formation.coalitions {
            let why = whys.remove(&c.task);
            if !c.formed {
                coalitions.push(Agreed {
                    coalition: c,
                    table: Vec::new(),
                    relay_power_w: Vec::new(),
                    why,
                });
                continue;
            }
            let game_task = game_tasks
                .iter()
                .find(|x| x.id == c.task)
                .cloned()
                .unwrap_or_else(|| self.task_now(&self.active[&c.task]));
            let members: Vec<&Uav> = c
                .members
                .iter()
                .filter_map(|m| uavs.iter().find(|u| u.id == *m))
                .collect();
            let table = coverage_table(&game_task, &members, scenario.resources());
            let relays = problem.relays(&game_task, &members);
            let relay_power_w = comms::solve(&relays, scenario.base().noise, scenario.comms())
                .map_err(|source| MissionError::Beamforming {
                    t_s: t,
                    task: c.task,
                    source,
                })?
                .power_w;
            coalitions.push(Agreed {
                coalition: c,
                table,
                relay_power_w,
                why,
            });
        }
        Ok(Negotiated {
            events: formation.events,
            coalitions,
            channels,
        })
    }

    /// The UAVs no leader of `tasks` may ask: every active UAV that is not searching, and, with
    /// a finite comms range, the searching ones out of range of every leader; by id.
    fn busy(&self, tasks: &[Task]) -> Vec<UavId> {
        let leaders: BTreeSet<UavId> = tasks.iter().map(|x| x.leader).collect();
        let range = self.scenario.mission().comms_range_m;
        let leader_positions: Vec<DVec3> = tasks
            .iter()
            .map(|x| self.world.uav_position(self.uav_index[&x.leader]))
            .collect();
        let mut busy: Vec<UavId> = self
            .uavs
            .iter()
            .filter(|u| u.activity != UavActivity::Disabled && !leaders.contains(&u.uav.id))
            .filter(|u| {
                u.activity != UavActivity::Searching
                    || (range > 0.0
                        && leader_positions
                            .iter()
                            .all(|p| p.distance(u.uav.position) > range))
            })
            .map(|u| u.uav.id)
            .collect();
        // Over the radio, UAVs that said Yes to a leader are held for it.
        busy.extend(self.radio.iter().flat_map(|r| r.held()));
        busy.sort_unstable();
        busy.dedup();
        busy
    }
}

impl Negotiated {
    /// The negotiation's events and the coalitions that did not form (settled at once), and
    /// each formed coalition alone (asked over the radio first).
    pub(super) fn split(self) -> (Negotiated, Vec<Negotiated>) {
        let (formed, rest): (Vec<_>, Vec<_>) = self
            .coalitions
            .into_iter()
            .partition(|a| a.coalition.formed);
        let held = formed
            .into_iter()
            .map(|a| Negotiated {
                events: Vec::new(),
                coalitions: vec![a],
                channels: self.channels.clone(),
            })
            .collect();
        let now = Negotiated {
            events: self.events,
            coalitions: rest,
            channels: self.channels,
        };
        (now, held)
    }

    /// The task, leader and members of a negotiation holding one formed coalition.
    pub(super) fn formed_coalition(&self) -> (TaskId, UavId, Vec<UavId>) {
        let c = &self.coalitions[0].coalition;
        (c.task, c.leader, c.members.clone())
    }
}
