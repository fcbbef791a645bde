//! What the physics reported, turned into mission terms: sensor ranges, UAV–UAV contacts,
//! contacts with the ground or the base's mast, bodies Rapier quarantined, near misses and field
//! exits. The phases here read the world and return data ([`Incident`], [`Proximity`]); the step
//! applies it in order ([`Mission::apply_incident`]), so a contact is judged against the state
//! left by the contacts before it in the same step.

pub use super::events::{DisableReason, Fault, Obstacle};
use super::{CollisionPolicy, Mission, MissionEvent, NearPair, TargetIx, UavActivity, UavIx};
use crate::model::TaskId;
use crate::physics::{Contact, Impact};
use std::collections::{BTreeMap, BTreeSet};

/// One thing that happened to UAVs in a step, by fleet index, for the step to act on: a
/// Rapier contact or sensor change as the world reported it, or a failed controller or body.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Incident {
    /// What Rapier reported, with how it struck for a UAV contact that started.
    Contact(Contact, Option<Impact>),
    /// A UAV's controller or body state failed.
    Fault { uav: usize, fault: Fault },
}

/// A UAV that crossed the field's boundary (with its margin) since the last check.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FieldCrossing {
    /// Fleet index.
    pub uav: usize,
    /// Whether it is outside now.
    pub outside: bool,
}

/// What the proximity check found: field crossings and the smallest gap of every pair of UAVs
/// within the safety distance now (at least one of them committed to a task).
#[derive(Clone, Debug, Default)]
pub struct Proximity {
    /// Field crossings, in fleet order.
    pub crossings: Vec<FieldCrossing>,
    /// `(i, j)` with `i < j` → smallest hull gap now, m.
    pub(super) near: BTreeMap<(UavIx, UavIx), f64>,
}

impl Mission {
    /// Counts one collision of `uavs`: in the totals and once in each distinct task of
    /// `tasks`, with its impact speed (if it has one) there and in each UAV's hardest impact.
    /// `obstacle`: the other party is the ground, the base or a building, not a UAV.
    fn charge_collision(
        &mut self,
        uavs: &[usize],
        tasks: &[Option<TaskId>],
        imp: Option<Impact>,
        obstacle: bool,
    ) {
        let speed = imp.map(|i| i.relative_speed_mps);
        self.totals.collisions += 1;
        if let Some(v) = speed {
            self.totals.impacts.add(v);
            for &u in uavs {
                let m = &mut self.hardest_impact_mps[u];
                *m = m.max(v);
            }
        }
        let set: BTreeSet<TaskId> = tasks.iter().flatten().copied().collect();
        for task in set {
            if let Some(x) = self.active.get_mut(&task) {
                x.collisions += 1;
                x.obstacle_collisions += u32::from(obstacle);
                if let Some(v) = speed {
                    x.impacts.add(v);
                }
            }
        }
    }

    /// Rapier's reports of the last step: the UAV contacts that settled (began the step
    /// before), the contacts without an impact and the sensor events of this step, then the
    /// bodies it quarantined.
    pub(super) fn incidents(&self) -> Vec<Incident> {
        // A UAV contact with an impact is reported once it has settled, a step after it began,
        // with the peak of Rapier's contact force over both steps (the solver's impulse can
        // land in either); one without (no manifold) and every sensor change at once.
        let mut out: Vec<Incident> = self
            .world
            .settled_impacts()
            .iter()
            .map(|&(c, i)| Incident::Contact(c, Some(i)))
            .collect();
        out.extend(
            self.world
                .contacts()
                .iter()
                .zip(self.world.impacts())
                .filter(|(_, i)| i.is_none())
                .map(|(&c, _)| Incident::Contact(c, None)),
        );
        out.extend(self.world.quarantined().iter().map(|&uav| Incident::Fault {
            uav,
            fault: Fault::Quarantined,
        }));
        out
    }

    /// Acts on one incident at sim time `t`: keeps the sensor ranges, counts and logs contacts
    /// (charging the tasks the UAVs fly for), and disables UAVs as the collision policy and
    /// faults require.
    pub(super) fn apply_incident(&mut self, t: f64, incident: Incident) {
        let ms = self.scenario.mission();
        let policy_disable = ms.collisions == CollisionPolicy::Disable;
        let above = ms.disable_above_mps;
        // A contact disables under the policy when it is fast enough (an unknown speed counts
        // as fast: the policy errs towards losing the UAV, as before the threshold existed).
        let disables = |imp: Option<Impact>| {
            policy_disable && (above == 0.0 || imp.is_none_or(|i| i.relative_speed_mps > above))
        };
        match incident {
            Incident::Contact(Contact::SensorEnter { target, uav }, _) => {
                self.sensing.in_range.insert((TargetIx(target), UavIx(uav)));
            }
            Incident::Contact(Contact::SensorExit { target, uav }, _) => {
                self.sensing
                    .in_range
                    .remove(&(TargetIx(target), UavIx(uav)));
            }
            Incident::Contact(Contact::UavUav(a, b), imp) => {
                if self.disabled(a) && self.disabled(b) {
                    return;
                }
                let (ta, tb) = (self.member_of(a), self.member_of(b));
                self.charge_collision(&[a, b], &[ta, tb], imp, false);
                if let Some(p) = self.sensing.near.get_mut(&(UavIx(a), UavIx(b))) {
                    p.touched = true;
                }
                let (ia, ib) = (self.uavs[a].uav.id, self.uavs[b].uav.id);
                self.out.log.push(
                    t,
                    MissionEvent::Collision {
                        uav: ia,
                        other: ib,
                        task: ta,
                        other_task: tb,
                        impact: imp.into(),
                        part: imp.map(|i| i.part_a),
                        other_part: imp.and_then(|i| i.part_b),
                    },
                );
                if disables(imp) {
                    for i in [a, b] {
                        if !self.disabled(i) {
                            self.disable(i, t, DisableReason::Collision);
                        }
                    }
                }
            }
            Incident::Contact(
                c
                @ (Contact::UavGround(uav) | Contact::UavBase(uav) | Contact::UavObstacle(uav, _)),
                imp,
            ) => {
                let id = self.uavs[uav].uav.id;
                if self.disabled(uav) {
                    self.out.log.push(t, MissionEvent::GroundImpact { uav: id });
                    return;
                }
                let task = self.member_of(uav);
                self.charge_collision(&[uav], &[task], imp, true);
                let (with, event) = match c {
                    Contact::UavObstacle(_, obstacle) => (
                        Obstacle::Obstacle,
                        MissionEvent::ObstacleCollision {
                            uav: id,
                            other: super::events::ObstacleTag,
                            obstacle,
                            task,
                            other_task: None,
                            impact: imp.into(),
                            part: imp.map(|i| i.part_a),
                            other_part: None,
                        },
                    ),
                    _ => {
                        let with = if matches!(c, Contact::UavBase(_)) {
                            Obstacle::Base
                        } else {
                            Obstacle::Ground
                        };
                        let e = MissionEvent::GroundCollision {
                            uav: id,
                            task,
                            with,
                            impact: imp.into(),
                            part: imp.map(|i| i.part_a),
                        };
                        (with, e)
                    }
                };
                self.out.log.push(t, event);
                if disables(imp) {
                    self.disable(uav, t, DisableReason::Obstacle(with));
                }
            }
            Incident::Fault { uav, fault } => {
                if self.disabled(uav) {
                    return;
                }
                let id = self.uavs[uav].uav.id;
                self.out.log.push(t, MissionEvent::Fault { uav: id, fault });
                let reason = match fault {
                    Fault::ControllerOutput(_) => DisableReason::ControllerFault,
                    Fault::Quarantined => DisableReason::NonFiniteState,
                };
                self.disable(uav, t, reason);
            }
        }
    }

    /// Field crossings and the pairs within the safety distance now. Only UAVs committed to a
    /// task are probed (they are the ones converging), through Rapier's BVH.
    pub(super) fn proximity(&self) -> Proximity {
        let safety = self.scenario.mission().safety_distance_m;
        let field = self.scenario.field();
        let margin = self.scenario.mission().field_margin_m;
        let mut out = Proximity::default();
        let mut found = Vec::new();
        for (i, u) in self.uavs.iter().enumerate() {
            if u.activity == UavActivity::Disabled {
                continue;
            }
            let p = self.world.uav_position(i);
            let outside = p.truncate().length() > field.radius_m + margin
                || p.z > field.altitude_max_m + margin;
            if outside != u.outside {
                out.crossings.push(FieldCrossing { uav: i, outside });
            }
            if u.activity.member_of().is_none() {
                continue;
            }
            self.world.uavs_near(i, safety, &mut found);
            for &(j, gap) in &found {
                if self.disabled(j) {
                    continue;
                }
                let g = out
                    .near
                    .entry((UavIx(i.min(j)), UavIx(i.max(j))))
                    .or_insert(gap);
                *g = g.min(gap);
            }
        }
        out
    }

    /// Logs the field crossings.
    pub(super) fn apply_crossings(&mut self, t: f64, crossings: &[FieldCrossing]) {
        for c in crossings {
            self.uavs[c.uav].outside = c.outside;
            let id = self.uavs[c.uav].uav.id;
            let event = if c.outside {
                MissionEvent::LeftField {
                    uav: id,
                    position: self.world.uav_position(c.uav).to_array(),
                }
            } else {
                MissionEvent::EnteredField { uav: id }
            };
            self.out.log.push(t, event);
        }
    }

    /// Keeps the closest gap of every pair still near, and counts a near miss for each pair
    /// that parted without touching.
    pub(super) fn apply_near(&mut self, t: f64, near_now: &BTreeMap<(UavIx, UavIx), f64>) {
        for (&key, &gap) in near_now {
            let e = self.sensing.near.entry(key).or_insert(NearPair {
                min_gap_m: gap,
                touched: false,
            });
            e.min_gap_m = e.min_gap_m.min(gap);
            if gap <= 0.0 {
                e.touched = true;
            }
        }
        let parted: Vec<(UavIx, UavIx)> = self
            .sensing
            .near
            .keys()
            .filter(|k| !near_now.contains_key(k))
            .copied()
            .collect();
        for key in parted {
            let Some(p) = self.sensing.near.remove(&key) else {
                continue;
            };
            if p.touched {
                continue;
            }
            self.totals.near_misses += 1;
            let (UavIx(i), UavIx(j)) = key;
            let (ta, tb) = (self.member_of(i), self.member_of(j));
            for task in [ta, tb].into_iter().flatten().collect::<BTreeSet<_>>() {
                if let Some(x) = self.active.get_mut(&task) {
                    x.near_misses += 1;
                }
            }
            let (a, b) = (self.uavs[i].uav.id, self.uavs[j].uav.id);
            self.out.log.push(
                t,
                MissionEvent::NearMiss {
                    uav: a,
                    other: b,
                    min_gap_m: p.min_gap_m,
                    task: ta,
                    other_task: tb,
                },
            );
        }
    }

    /// Whether UAV `i` is out of the mission.
    pub(super) fn disabled(&self, i: usize) -> bool {
        self.uavs[i].activity == UavActivity::Disabled
    }

    /// The task UAV `i` flies for or serves.
    pub(super) fn member_of(&self, i: usize) -> Option<crate::model::TaskId> {
        self.uavs[i].activity.member_of()
    }
}
