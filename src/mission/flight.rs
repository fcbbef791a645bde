//! Where everything flies: the targets' own motion, each UAV's setpoint (search waypoint,
//! service point or refill slot) and its thrust from the flight controller. The controller is
//! pure per UAV, so it runs in parallel when asked without changing a bit. A thrust that is not
//! finite is returned as an incident for the step to act on; nothing here disables a UAV.

use super::control::Command;
use super::watch::{Fault, Incident};
use super::{Approach, Mission, MissionError, SearchPattern, TargetProgress, UavActivity};
use crate::model::TaskId;
use crate::rng::{self, Purpose};
use crate::scenario::Motion;
use glam::DVec3;
use std::f64::consts::TAU;

/// The radius of a ring of `n` slots around a point: at least `slot_radius_m`, and big enough
/// that neighbours of hull radius `r_body` keep twice the safety distance between hulls.
fn ring_radius_m(slot_radius_m: f64, safety_distance_m: f64, n: usize, r_body: f64) -> f64 {
    slot_radius_m.max(n as f64 * (2.0 * r_body + 2.0 * safety_distance_m) / TAU)
}

impl Mission {
    /// Moves every appeared target by its motion model for `dt` seconds, keeping it in the field
    /// (reflected off the rim, on or above the ground).
    pub(super) fn move_targets(&mut self, t_s: f64, dt: f64) -> Result<(), MissionError> {
        let r_field = self.scenario.field().radius_m;
        for (k, target) in self.targets.iter_mut().enumerate() {
            if matches!(
                target.progress,
                TargetProgress::Pending | TargetProgress::Done | TargetProgress::Abandoned
            ) {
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
            // A wall stops it (MODEL.md §8b): it stays where it was and turns back.
            if self
                .scenario
                .obstacles()
                .holding(target.position, 0.0)
                .is_some()
            {
                target.position = before;
                target.velocity = -target.velocity;
            }
            if !(target.position.is_finite() && target.velocity.is_finite()) {
                return Err(MissionError::TargetNonFinite {
                    t_s,
                    task: target.id,
                });
            }
            if target.position != before {
                self.world.move_target(k, target.position);
            }
        }
        Ok(())
    }

    /// The service points of `task`'s coalition now: one per member, in slot order (the point
    /// above the target, repeated, for `direct` or a lone member; else the ring of `slots`).
    pub(super) fn slot_points(&self, task: TaskId) -> Vec<DVec3> {
        let Some(a) = self.active.get(&task) else {
            return Vec::new();
        };
        let ms = self.scenario.mission();
        let centre = self.targets[a.target].position + DVec3::Z * ms.service_altitude_m;
        let members = if a.members.is_empty() {
            std::slice::from_ref(&a.leader)
        } else {
            &a.members[..]
        };
        let n = members.len();
        if ms.approach == Approach::Direct || n <= 1 {
            return vec![self.clear_of_obstacles(centre); n];
        }
        let r_body = members
            .iter()
            .map(|m| self.scenario.fleet()[self.uav_index[m]].radius_m)
            .fold(0.0, f64::max);
        let ring = ring_radius_m(ms.slot_radius_m, ms.safety_distance_m, n, r_body);
        (0..n)
            .map(|k| {
                let a = TAU * k as f64 / n as f64;
                self.clear_of_obstacles(centre + DVec3::new(ring * a.cos(), ring * a.sin(), 0.0))
            })
            .collect()
    }

    /// `p`, or where a point inside a building (grown by `mission.obstacle_clearance_m`) moves
    /// to: the nearest free point, out through a wall or over the roof (MODEL.md §8b).
    fn clear_of_obstacles(&self, p: DVec3) -> DVec3 {
        self.scenario
            .obstacles()
            .free_point(p, self.scenario.mission().obstacle_clearance_m, true)
            .unwrap_or(p)
    }

    /// Gives `task`'s members their slots by least total distance from where they are now
    /// (MODEL.md §2c), kept in [`super::ActiveTask::slots`] until the next assignment.
    pub(super) fn assign_slots(&mut self, t_s: f64, task: TaskId) -> Result<(), MissionError> {
        let points = self.slot_points(task);
        let Some(a) = self.active.get(&task) else {
            return Ok(());
        };
        if a.members.len() != points.len() {
            return Ok(());
        }
        let from: Vec<DVec3> = a
            .members
            .iter()
            .map(|m| self.world.uav_position(self.uav_index[m]))
            .collect();
        let slots = super::slots::assign(&from, &points).map_err(|source| MissionError::Slots {
            t_s,
            task,
            source,
        })?;
        if let Some(a) = self.active.get_mut(&task) {
            a.slots = slots;
        }
        Ok(())
    }

    /// Writes the service point of every UAV committed to `task` (its members, or its leader
    /// while it negotiates) into `self.buffers.service`: the point above the target for `direct`, or
    /// each member's assigned slot on a ring around it for `slots`; each moves with the target,
    /// whose velocity becomes the UAV's setpoint velocity.
    fn place_service_points(&mut self, task: TaskId) {
        let points = self.slot_points(task);
        let Some(a) = self.active.get(&task) else {
            return;
        };
        let moving = self.targets[a.target].velocity;
        let members = if a.members.is_empty() {
            std::slice::from_ref(&a.leader)
        } else {
            &a.members[..]
        };
        for (k, m) in members.iter().enumerate() {
            let slot = if a.slots.len() == members.len() {
                a.slots[k]
            } else {
                k
            };
            let i = self.uav_index[m];
            self.buffers.service[i] = points[slot];
            self.uavs[i].setpoint_velocity = moving;
        }
    }

    /// Where UAV `i` refills: its own slot on a ring around the base at its cruise altitude,
    /// so that UAVs returning together do not converge on one point.
    pub(super) fn refill_point(&self, i: usize) -> DVec3 {
        let n = self.uavs.len();
        let ms = self.scenario.mission();
        let r_body = self.scenario.fleet()[i].radius_m;
        let ring = ring_radius_m(ms.slot_radius_m, ms.safety_distance_m, n, r_body);
        let a = TAU * i as f64 / n.max(1) as f64;
        let b = self.scenario.base().position;
        DVec3::new(
            b.x + ring * a.cos(),
            b.y + ring * a.sin(),
            self.uavs[i].cruise_altitude_m,
        )
    }

    /// Moves UAV `i`'s search setpoint on: to the waypoint nearest to it (`nearest`, when it
    /// goes back to searching) or to the next one of its plan.
    pub(super) fn next_search_setpoint(&mut self, i: usize, nearest: bool) {
        let r_field = self.scenario.field().radius_m;
        let seed = self.scenario.seed();
        let here = self.world.uav_position(i);
        let u = &mut self.uavs[i];
        u.in_transit = nearest || self.scenario.mission().search == SearchPattern::RandomWaypoint;
        match self.scenario.mission().search {
            SearchPattern::Lawnmower => {
                let Some((pattern, at)) = &mut u.lawnmower else {
                    return;
                };
                *at = if nearest {
                    pattern.nearest(here)
                } else {
                    pattern.next(*at)
                };
                u.waypoint = pattern.waypoint(*at);
                u.setpoint = u.waypoint;
            }
            SearchPattern::RandomWaypoint => {
                if nearest && u.waypoint_count > 0 {
                    return; // keep heading for the point it had
                }
                let mut s = rng::stream(
                    seed,
                    Purpose::SearchWaypoint,
                    &[u64::from(u.uav.id), u.waypoint_count],
                );
                u.waypoint_count += 1;
                u.waypoint = super::search::random_point(&mut s, r_field, u.cruise_altitude_m);
                u.setpoint = u.waypoint;
            }
        }
    }

    /// Sets every active UAV's setpoint from what it is doing, computes its thrust and sends
    /// it to Rapier. A thrust that is not finite is not sent: it comes back as a fault.
    pub(super) fn apply_controls(&mut self) -> Vec<Incident> {
        let n = self.uavs.len();
        let mut positions = std::mem::take(&mut self.buffers.positions);
        let mut velocities = std::mem::take(&mut self.buffers.velocities);
        positions.clear();
        velocities.clear();
        for i in 0..n {
            let (p, v) = self.world.uav_state(i);
            positions.push(p);
            velocities.push(v);
        }
        // The tasks whose service points are placed now; arrivals are judged against these
        // points until the next control step.
        let mut tasks = std::mem::take(&mut self.buffers.controlled_tasks);
        tasks.clear();
        tasks.extend(self.active.keys().copied());
        for &task in &tasks {
            self.place_service_points(task);
        }
        self.buffers.controlled_tasks = tasks;
        let search_tolerance = 2.0 * self.scenario.mission().arrival_radius_m;
        for (i, &p) in positions.iter().enumerate() {
            if self.uavs[i].activity.task().is_none() {
                // Committed UAVs' setpoints move with their targets (place_service_points).
                self.uavs[i].setpoint_velocity = DVec3::ZERO;
            }
            let sp = match self.uavs[i].activity {
                UavActivity::Disabled => continue,
                UavActivity::Searching => {
                    if p.distance(self.uavs[i].waypoint) < search_tolerance {
                        self.next_search_setpoint(i, false);
                    }
                    let u = &self.uavs[i];
                    if self.layers.holds(u, p.z) {
                        u.waypoint
                    } else {
                        // Off its layer (at the start, back from a task): it climbs or descends
                        // where it is, and flies on in its own layer (MODEL.md §2d).
                        DVec3::new(p.x, p.y, u.cruise_altitude_m)
                    }
                }
                UavActivity::Returning => self.refill_point(i),
                UavActivity::Leading(_)
                | UavActivity::Waiting(_)
                | UavActivity::Flying(_)
                | UavActivity::Serving(_) => self.buffers.service[i],
            };
            self.uavs[i].setpoint = sp;
        }
        self.compute_commands(&positions, &velocities);
        self.buffers.positions = positions;
        self.buffers.velocities = velocities;
        let mut faults = Vec::new();
        for i in 0..n {
            if let Command::Force(f) = self.buffers.commands[i] {
                if f.is_finite() {
                    self.world.set_force(i, f);
                } else {
                    faults.push(Incident::Fault {
                        uav: i,
                        fault: Fault::ControllerOutput(f.to_array()),
                    });
                }
            }
        }
        faults
    }
}
