//! Building a [`Scenario`] from a validated file (the once-per-run draws) and the per-round
//! draws of the operation rounds: [`Scenario::uavs_for_round`], [`Scenario::target_for_round`]
//! and [`Scenario::tasks_for_round`].
//!
//! Every draw comes from a stream keyed by (seed, purpose, round, id). It depends on the model
//! and the RNG only; never on the mission or physics' world.

use super::file::{BehaviourName, ScenarioFile};
use super::problems::Problems;
use super::validate::resolve_vector;
use super::{FieldPath, Scenario, TargetPlan, UavPlan};
use crate::game::{Channels, Problem};
use crate::model::{Behaviour, Standing, Task, TaskId, Uav, UavId};
use crate::physics::BodyModel;
use crate::rng::{self, Purpose};
use glam::DVec3;
use std::collections::{BTreeMap, BTreeSet};

/// Builds the scenario from a file that passed validation and the world its validation built.
pub(super) fn build(f: ScenarioFile, obstacles: crate::physics::Obstacles) -> Scenario {
    let mut ignore = Problems::default();
    let mut fleet = Vec::new();
    for (u, ids) in f.uav.iter().zip(f.uav_ids()) {
        let resources =
            resolve_vector(&mut ignore, FieldPath::default(), &u.resources, &f.resource);
        let airframe = u.quadrotor_airframe(&f.physics);
        for id in ids.clone().map(|id| UavId(id as u32)) {
            let mut s = rng::stream(f.scenario.seed, Purpose::UavStatic, &[u64::from(id)]);
            let speed_mps = u.speed_mps.draw(&mut s);
            fleet.push(UavPlan {
                id,
                position: u.position.map(DVec3::from_array),
                // A quadrotor flies no faster than its airframe can (the game plans with it).
                speed_mps: airframe.map_or(speed_mps, |a| a.flown_speed_mps(speed_mps)),
                power_max_w: u.power_max_w.draw(&mut s),
                resources: resources.clone(),
                credit: u.credit.unwrap_or(f.game.initial_credit),
                noise: u.noise,
                sensor: u.sensor(),
                radius_m: airframe.map_or_else(
                    || u.radius_m.unwrap_or(f.physics.uav_radius_m),
                    |a| a.span_radius_m(),
                ),
                mass_kg: airframe
                    .map_or_else(|| u.mass_kg.unwrap_or(f.physics.uav_mass_kg), |a| a.mass_kg),
                velocity_gain: u.velocity_gain.unwrap_or(f.physics.velocity_gain),
                body: match airframe {
                    Some(a) => BodyModel::Quadrotor(Box::new(a)),
                    None => BodyModel::Point {
                        radius_m: u.radius_m.unwrap_or(f.physics.uav_radius_m),
                        mass_kg: u.mass_kg.unwrap_or(f.physics.uav_mass_kg),
                    },
                },
                behaviour: match u.behaviour {
                    BehaviourName::Cooperative => Behaviour::Cooperative,
                    BehaviourName::Selfish => Behaviour::Selfish {
                        withholding: u.withholding.unwrap_or(1.0),
                        defect_after_tasks: u.defect_after_tasks.unwrap_or(0),
                    },
                },
            });
        }
    }
    fleet.sort_by_key(|u| u.id);
    let mut targets: Vec<TargetPlan> = f
        .target
        .iter()
        .map(|t| TargetPlan {
            id: TaskId(t.id),
            time_s: t.time_s,
            position: t.position.map(DVec3::from_array),
            requirement: resolve_vector(
                &mut ignore,
                FieldPath::default(),
                &t.requirement,
                &f.resource,
            ),
            leader: t.leader.map(UavId),
            motion: t.motion.clone(),
        })
        .collect();
    if let Some(g) = &f.target_generator {
        let first = g.first_id.map_or(
            targets
                .iter()
                .map(|t| u64::from(t.id) + 1)
                .max()
                .unwrap_or(1),
            u64::from,
        );
        let requirement = resolve_vector(
            &mut ignore,
            FieldPath::default(),
            &g.requirement,
            &f.resource,
        );
        for n in 0..g.count {
            targets.push(TargetPlan {
                id: TaskId((first + u64::from(n)) as u32),
                time_s: g.time_s(n),
                position: None,
                requirement: requirement.clone(),
                leader: None,
                motion: g.motion.clone(),
            });
        }
    }
    targets.sort_by_key(|t| t.id);
    Scenario {
        obstacles: std::sync::Arc::new(obstacles),
        name: f.scenario.name.clone(),
        seed: f.scenario.seed,
        field: f.field,
        base: f.base,
        resources: f.resource.clone(),
        game: f.game.clone(),
        comms: f.comms,
        physics: f.physics,
        mission: f.mission,
        fleet,
        targets,
        warnings: Vec::new(),
        file: f,
    }
}

impl Scenario {
    /// The formation problem of `uavs` and `tasks` under this scenario's settings, with the
    /// channels `channels`: the one place a [`Problem`] is built from a scenario (missions and
    /// rounds set `busy`, `declines` and `stop` on it).
    pub fn problem<'a>(
        &'a self,
        uavs: &'a [Uav],
        tasks: &'a [Task],
        channels: &'a Channels,
    ) -> Problem<'a> {
        Problem {
            resources: &self.resources,
            uavs,
            tasks,
            base: self.base,
            field_radius_m: self.field.radius_m,
            game: &self.game,
            comms: &self.comms,
            channels,
            busy: &[],
            declines: &[],
            stop: None,
            time_s: 0.0,
            first_contact: None,
        }
    }

    /// The channel source of negotiation `n` (the mission's attempt, the rounds' round) among
    /// `uavs` for `tasks`: drawn from this scenario's streams, with the line of sight of every
    /// UAV not in `busy` (sorted) where the world has obstacles (MODEL.md §8b). The one place
    /// a run's channels are set up.
    pub fn channels(&self, n: u32, uavs: &[Uav], tasks: &[Task], busy: &[UavId]) -> Channels {
        Channels::drawn(self.seed, n).with_sight(
            &self.obstacles,
            tasks,
            uavs,
            busy,
            self.base.position,
        )
    }

    /// The same scenario under another seed, with every draw (once-per-run ones included) redone,
    /// exactly as if the file said `seed = seed`.
    pub fn with_seed(&self, seed: u64) -> Scenario {
        let mut f = self.file.clone();
        f.scenario.seed = seed;
        let obstacles = super::world::obstacles(&f);
        Scenario {
            warnings: self.warnings.clone(),
            ..build(f, obstacles)
        }
    }

    /// A uniform point in the field's disc at altitude `z`.
    fn point_in_field(&self, rng: &mut impl rand::RngCore, z: f64) -> DVec3 {
        let r = self.field.radius_m * rng::uniform(rng, 0.0, 1.0).sqrt();
        let th = rng::uniform(rng, 0.0, std::f64::consts::TAU);
        DVec3::new(r * th.cos(), r * th.sin(), z)
    }

    /// The fleet as it stands in operation round `round`: positions and resource ranges drawn
    /// from streams keyed by (seed, round, UAV), credits and trust from `standings` (missing: the
    /// plan's credit and no trust evidence).
    pub fn uavs_for_round(&self, round: u32, standings: &BTreeMap<UavId, Standing>) -> Vec<Uav> {
        self.fleet
            .iter()
            .map(|u| {
                let key = [u64::from(round), u64::from(u.id)];
                let mut ps = rng::stream(self.seed, Purpose::UavPlacement, &key);
                let position = u.position.unwrap_or_else(|| {
                    let z = rng::uniform(
                        &mut ps,
                        self.field.altitude_min_m,
                        self.field.altitude_max_m,
                    );
                    // Never inside a building (MODEL.md §8b): out of it or over its roof.
                    let p = self.point_in_field(&mut ps, z);
                    self.obstacles
                        .free_point(p, self.mission.obstacle_clearance_m, true)
                        .unwrap_or(p)
                });
                let mut rs = rng::stream(self.seed, Purpose::UavResources, &key);
                Uav {
                    id: u.id,
                    position,
                    speed_mps: u.speed_mps,
                    resources: u.resources.iter().map(|a| a.draw(&mut rs)).collect(),
                    credit: standings.get(&u.id).map_or(u.credit, |s| s.credit),
                    power_max_w: u.power_max_w,
                    noise: u.noise,
                    behaviour: u.behaviour,
                    trust: standings
                        .get(&u.id)
                        .map_or_else(Default::default, |s| s.trust),
                }
            })
            .collect()
    }

    /// The position and requirement of `target` in round `round`.
    pub fn target_for_round(&self, target: &TargetPlan, round: u32) -> (DVec3, Vec<f64>) {
        let key = [u64::from(round), u64::from(target.id)];
        let mut ps = rng::stream(self.seed, Purpose::TargetPlacement, &key);
        // A drawn target inside a building stands at the nearest street point instead.
        let position = target.position.unwrap_or_else(|| {
            let p = self.point_in_field(&mut ps, 0.0);
            self.obstacles
                .free_point(p, self.mission.obstacle_clearance_m, false)
                .unwrap_or(p)
        });
        let mut rs = rng::stream(self.seed, Purpose::TargetRequirement, &key);
        (
            position,
            target.requirement.iter().map(|a| a.draw(&mut rs)).collect(),
        )
    }

    /// Every target of round `round` as a task with its leader: the named one, else the nearest
    /// UAV that leads nothing yet (ties by id). Targets beyond the fleet's size get no leader and
    /// are left out.
    pub fn tasks_for_round(&self, round: u32, uavs: &[Uav]) -> Vec<Task> {
        let mut taken: BTreeSet<UavId> = self.targets.iter().filter_map(|t| t.leader).collect();
        let mut tasks = Vec::new();
        for t in &self.targets {
            let (position, requirement) = self.target_for_round(t, round);
            let leader = t.leader.or_else(|| {
                let best = uavs
                    .iter()
                    .filter(|u| !taken.contains(&u.id))
                    .min_by(|a, b| {
                        a.position
                            .distance(position)
                            .total_cmp(&b.position.distance(position))
                            .then(a.id.cmp(&b.id))
                    })?
                    .id;
                taken.insert(best);
                Some(best)
            });
            if let Some(leader) = leader {
                tasks.push(Task {
                    id: t.id,
                    leader,
                    position,
                    requirement,
                });
            }
        }
        tasks
    }
}
