//! The Rapier world of a mission: UAVs as dynamic rigid bodies driven by a flight controller
//! through forces, targets as kinematic bodies carrying the detection sensors, the ground, and
//! the contact and intersection events the mission reacts to.
//!
//! What the broad phase tracks is kept small on purpose (the mission's speed targets): the sensors
//! sit on the few targets rather than on every UAV (a UAV is within its sensing radius of a
//! target exactly when the target's sensor ball of that radius contains it), collision groups
//! keep sensors from pairing with each other or the ground, a point-model UAV's rotations are
//! locked (its attitude is not simulated, only its translation), and CCD is off by default.
//!
//! Each UAV is one of two body models ([`BodyModel`]): the point model (a ball pushed by one
//! force from [`thrust`]) or a quadrotor (a free rigid body of an [`Airframe`], a central box
//! and four rotor discs, pushed by its rotor thrusts from [`QuadController`]). Contacts carry
//! an [`Impact`] (point, approach speed, force, parts). [`Obstacles`] holds static boxes and
//! cylinders under one parry3d BVH for line-of-sight ray casts and the paths around them
//! (MODEL.md §8b); [`World::add_obstacles`] makes them fixed colliders.
//!
//! This module knows nothing of the game, the mission's states or rendering; it imports only
//! layers 0 and 1 (the names of closed sets, plain data).

mod airframe;
mod avoidance;
mod body;
mod contact;
mod detail;
mod flight;
mod grid;
mod naive;
mod obstacles;
mod quad_batch;
#[cfg(test)]
mod quad_tests;
mod quadrotor;
mod settings;

pub use airframe::{Airframe, QuadGains};
pub use avoidance::{Agent, Orca};
pub use body::{BodyModel, UavBody, UavSpec};
pub use contact::{Contact, Impact, Owner, Part};
pub use detail::DetailStats;
pub use flight::{desired_velocity, thrust, tracking_velocity, velocity_thrust, FlightLimits};
pub use naive::{naive_balls, NaiveLoop};
pub use obstacles::{Obstacle, Obstacles};
pub use quad_batch::{update_attitude_x4, Lane};
pub use quadrotor::{
    mix, motor_step, rotor_position_m, rotor_spin, tilt_rad, yaw_rad, QuadController, QuadState,
    RotorCommand,
};
pub use settings::{
    AirframeName, Bound, LevelOfDetail, PhysicsModel, PhysicsSettings, MASS_KG_BOUNDS,
    POSITION_GAIN_BOUNDS, VELOCITY_GAIN_BOUNDS,
};

use contact::Collector;
use glam::{DVec3, Vec3};
use rapier3d::prelude::*;

/// Thrust changes below this, per kg of the UAV's mass (newtons), are not sent to Rapier:
/// 1e-3 N/kg is 1e-4 g, far under any controller's resolution.
pub const FORCE_DEADBAND_N_PER_KG: f32 = 1e-3;

/// Half extents of the base station's mast, metres (3 m × 3 m, 12 m tall).
pub const BASE_MAST_HALF_EXTENTS_M: [f32; 3] = [1.5, 1.5, 6.0];

const GROUP_UAV: Group = Group::GROUP_1;
const GROUP_GROUND: Group = Group::GROUP_2;
const GROUP_SENSOR: Group = Group::GROUP_3;

/// The Rapier world of a mission.
pub struct World {
    world: PhysicsWorld,
    uav_bodies: Vec<RigidBodyHandle>,
    uav_mass_kg: Vec<f32>,
    /// Each UAV's airframe, boxed: the fleet's slots stay one word each, so the checks "is it
    /// a quadrotor" over 100 000 point-model UAVs read 800 kB, not the airframes' size each.
    airframes: Vec<Option<Box<Airframe>>>,
    /// Each quadrotor's motor-lag factor per step (`None`: no lag, or the point model).
    motor_keep: Vec<Option<f64>>,
    hull_radius_m: Vec<f64>,
    rotor_thrust_n: Vec<[f64; 4]>,
    applied: Vec<Vec3>,
    /// The torque last set on each UAV (quadrotors; zero for the point model).
    applied_torque: Vec<Vec3>,
    forces_sent: u64,
    target_bodies: Vec<Option<RigidBodyHandle>>,
    collector: Collector,
    contacts: Vec<Contact>,
    impacts: Vec<Option<Impact>>,
    pending: Vec<(Contact, Impact)>,
    settled: Vec<(Contact, Impact)>,
    quarantined: Vec<usize>,
    settings: PhysicsSettings,
    steps: u64,
    /// The level of detail's state (`None` with `physics.level_of_detail = "off"`).
    detail: Option<detail::Detail>,
}

/// The owners of a UAV contact, smaller first; `None` for a sensor change.
fn contact_owners(c: Contact) -> Option<(Owner, Owner)> {
    match c {
        Contact::UavUav(x, y) => Some((Owner::Uav(x), Owner::Uav(y))),
        Contact::UavGround(x) => Some((Owner::Uav(x), Owner::Ground)),
        Contact::UavBase(x) => Some((Owner::Uav(x), Owner::Base)),
        Contact::UavObstacle(x, k) => Some((Owner::Uav(x), Owner::Obstacle(k))),
        Contact::SensorEnter { .. } | Contact::SensorExit { .. } => None,
    }
}

/// The contact or sensor change an event between owners `a < b` is, `None` for a pair the
/// mission does not follow (a contact that ended).
fn contact_of(a: Owner, b: Owner, started: bool) -> Option<Contact> {
    Some(match (a, b, started) {
        (Owner::Uav(x), Owner::Uav(y), true) => Contact::UavUav(x, y),
        (Owner::Uav(x), Owner::Ground, true) => Contact::UavGround(x),
        (Owner::Uav(x), Owner::Base, true) => Contact::UavBase(x),
        (Owner::Uav(x), Owner::Obstacle(k), true) => Contact::UavObstacle(x, k),
        (Owner::Uav(uav), Owner::Target(target), true) => Contact::SensorEnter { target, uav },
        (Owner::Uav(uav), Owner::Target(target), false) => Contact::SensorExit { target, uav },
        _ => return None,
    })
}

fn v32(p: DVec3) -> Vec3 {
    p.as_vec3()
}

impl World {
    /// A world with the ground under a field of horizontal radius `field_radius_m` and one
    /// body per entry of `uavs` (index = position in `uavs`).
    pub fn new(settings: &PhysicsSettings, field_radius_m: f64, uavs: &[UavBody]) -> World {
        let specs: Vec<UavSpec> = uavs.iter().map(|&u| UavSpec::from(u)).collect();
        World::with_models(settings, field_radius_m, &specs)
    }

    /// A world with the ground under a field of horizontal radius `field_radius_m` and one
    /// UAV per entry of `uavs`, each of its own body model (index = position in `uavs`). Every
    /// airframe must have passed [`Airframe::check`].
    pub fn with_models(settings: &PhysicsSettings, field_radius_m: f64, uavs: &[UavSpec]) -> World {
        let mut world = PhysicsWorld::new();
        world.gravity = Vec3::new(0.0, 0.0, -(settings.gravity_mps2 as f32));
        world.integration_parameters.dt = settings.dt_s as f32;
        world.integration_parameters.num_solver_iterations = settings.solver_iterations as usize;
        if !settings.ccd {
            // CCD globally off: Rapier then skips its per-body fast-motion checks entirely.
            world.integration_parameters.max_ccd_substeps = 0;
        }
        // The ground: a thin slab under the field and a margin around it.
        let half = (field_radius_m * 1.5 + 100.0) as f32;
        let ground =
            world.insert_body(RigidBodyBuilder::fixed().translation(Vec3::new(0.0, 0.0, -1.0)));
        world.insert_collider(
            ColliderBuilder::cuboid(half, half, 1.0)
                .collision_groups(InteractionGroups::new(
                    GROUP_GROUND,
                    GROUP_UAV,
                    InteractionTestMode::And,
                ))
                .user_data(Owner::Ground.encode())
                .build(),
            Some(ground),
        );
        let mut w = World {
            world,
            uav_bodies: Vec::with_capacity(uavs.len()),
            uav_mass_kg: Vec::with_capacity(uavs.len()),
            airframes: Vec::with_capacity(uavs.len()),
            motor_keep: Vec::with_capacity(uavs.len()),
            hull_radius_m: Vec::with_capacity(uavs.len()),
            rotor_thrust_n: vec![[0.0; 4]; uavs.len()],
            applied: vec![Vec3::ZERO; uavs.len()],
            applied_torque: vec![Vec3::ZERO; uavs.len()],
            forces_sent: 0,
            target_bodies: Vec::new(),
            collector: Collector::default(),
            contacts: Vec::new(),
            impacts: Vec::new(),
            pending: Vec::new(),
            settled: Vec::new(),
            quarantined: Vec::new(),
            settings: *settings,
            steps: 0,
            detail: (settings.level_of_detail == LevelOfDetail::Auto)
                .then(|| detail::Detail::new(uavs.len(), settings.control_every(), settings.dt_s)),
        };
        for (i, u) in uavs.iter().enumerate() {
            let r = w.insert_uav(i, u);
            w.hull_radius_m.push(r);
            // A quadrotor starts with its rotors spun up to hover thrust (the motor lag's state).
            if let Some(af) = w.airframes[i].as_deref() {
                w.rotor_thrust_n[i] = [af.hover_thrust_per_rotor_n(settings.gravity_mps2); 4];
            }
            let g = settings.gravity_mps2;
            let (accel, inv_inertia) = match w.airframes[i].as_deref() {
                // Every rotor at full thrust, or falling, with gravity again for room.
                Some(af) => (
                    4.0 * af.max_thrust_per_rotor_n / af.mass_kg + 2.0 * g,
                    Vec3::from(af.inertia_kgm2.map(|x| (1.0 / x) as f32)),
                ),
                None => (settings.max_accel_mps2 + 2.0 * g, Vec3::ZERO),
            };
            if let Some(d) = &mut w.detail {
                d.set_bounds(i, r, accel as f32, inv_inertia);
            }
        }
        w.rebuild_grid(None);
        w
    }

    /// Thrust changes sent to Rapier so far (those above the dead band).
    pub fn forces_sent(&self) -> u64 {
        self.forces_sent
    }

    /// Steps taken so far.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Adds the base station: a fixed mast of [`BASE_MAST_HALF_EXTENTS_M`] standing on the
    /// ground at `position`, solid to UAVs.
    pub fn add_base(&mut self, position: DVec3) {
        if let Some(d) = &mut self.detail {
            d.note_base(position);
        }
        let [hx, hy, hz] = BASE_MAST_HALF_EXTENTS_M;
        let h = self.world.insert_body(
            RigidBodyBuilder::fixed()
                .translation(Vec3::new(
                    position.x as f32,
                    position.y as f32,
                    position.z as f32 + hz,
                ))
                .build(),
        );
        self.world.insert_collider(
            ColliderBuilder::cuboid(hx, hy, hz)
                .collision_groups(InteractionGroups::new(
                    GROUP_GROUND,
                    GROUP_UAV,
                    InteractionTestMode::And,
                ))
                .user_data(Owner::Base.encode())
                .build(),
            Some(h),
        );
    }

    /// Adds the static obstacles as fixed colliders solid to UAVs, of the very shapes and poses
    /// their line-of-sight BVH holds (index = position in the list; MODEL.md §8b).
    /// The level of detail keeps the same `Arc` for its checks (no copy of the BVH).
    pub fn add_obstacles(&mut self, obstacles: std::sync::Arc<Obstacles>) {
        if let Some(d) = &mut self.detail {
            d.note_obstacles(obstacles.clone());
        }
        for (k, (pose, shape)) in obstacles.shapes().iter().enumerate() {
            self.world.insert_collider(
                ColliderBuilder::new(shape.clone())
                    .position(*pose)
                    .collision_groups(InteractionGroups::new(
                        GROUP_GROUND,
                        GROUP_UAV,
                        InteractionTestMode::And,
                    ))
                    .user_data(Owner::Obstacle(k).encode())
                    .build(),
                None,
            );
        }
    }

    /// Adds the kinematic body of target `index` at `position` with a sensor ball of
    /// `sensor_radius_m` (the largest sensing radius in the fleet).
    pub fn add_target(&mut self, index: usize, position: DVec3, sensor_radius_m: f64) {
        if self.target_bodies.len() <= index {
            self.target_bodies.resize(index + 1, None);
        }
        if let Some(d) = &mut self.detail {
            d.note_sensor(index, position, sensor_radius_m);
        }
        let h = self.world.insert_body(
            RigidBodyBuilder::kinematic_position_based()
                .translation(v32(position))
                .build(),
        );
        self.world.insert_collider(
            ColliderBuilder::ball(sensor_radius_m as f32)
                .sensor(true)
                .collision_groups(InteractionGroups::new(
                    GROUP_SENSOR,
                    GROUP_UAV,
                    InteractionTestMode::And,
                ))
                .active_events(ActiveEvents::COLLISION_EVENTS)
                .user_data(Owner::Target(index).encode())
                .build(),
            Some(h),
        );
        self.target_bodies[index] = Some(h);
        self.admit_near_sensor(index);
    }

    /// Removes target `index`'s body and sensor (a target that has been handled).
    pub fn remove_target(&mut self, index: usize) {
        if let Some(d) = &mut self.detail {
            d.forget_sensor(index);
        }
        if let Some(h) = self.target_bodies.get_mut(index).and_then(Option::take) {
            self.world.remove_body_with_colliders(h, true);
        }
    }

    /// Moves target `index` to `position` over the next step.
    pub fn move_target(&mut self, index: usize, position: DVec3) {
        let dt = self.settings.dt_s;
        if let Some(d) = &mut self.detail {
            d.note_move(index, position, dt);
        }
        if let Some(Some(h)) = self.target_bodies.get(index) {
            if let Some(b) = self.world.bodies.get_mut(*h) {
                b.set_next_kinematic_translation(v32(position));
            }
        }
    }

    /// Position of UAV `i`, metres.
    pub fn uav_position(&self, i: usize) -> DVec3 {
        self.motion(i).position.as_dvec3()
    }

    /// Position and velocity of UAV `i` (one body lookup).
    pub fn uav_state(&self, i: usize) -> (DVec3, DVec3) {
        let m = self.motion(i);
        (m.position.as_dvec3(), m.velocity.as_dvec3())
    }

    /// Velocity of UAV `i`, m/s.
    pub fn uav_velocity(&self, i: usize) -> DVec3 {
        self.motion(i).velocity.as_dvec3()
    }

    /// Mass of UAV `i`, kg.
    pub fn uav_mass_kg(&self, i: usize) -> f64 {
        f64::from(self.uav_mass_kg[i])
    }

    /// Sets the force on UAV `i` for the coming steps (it replaces the previous one). A change
    /// smaller than [`FORCE_DEADBAND_N_PER_KG`] × mass is not sent to Rapier: touching a body
    /// marks it as modified and costs Rapier a pass over it, and a cruising UAV's thrust is
    /// steady. Returns whether the force was sent. This is the point model's drive; on a
    /// quadrotor it replaces the rotors' force (not their torque) with this one force at the
    /// centre of mass until the next [`World::set_rotor_thrusts`].
    pub fn set_force(&mut self, i: usize, force: DVec3) -> bool {
        let f = force.as_vec3();
        if (f - self.applied[i]).length() <= FORCE_DEADBAND_N_PER_KG * self.uav_mass_kg[i] {
            return false;
        }
        self.applied[i] = f;
        self.forces_sent += 1;
        if self.is_free(i) {
            return true;
        }
        let b = &mut self.world.bodies[self.uav_bodies[i]];
        b.reset_forces(false);
        b.add_force(f, true);
        true
    }

    /// Sets UAV `i`'s velocity, m/s (the bare-Rapier baseline's cruise).
    pub fn set_velocity(&mut self, i: usize, velocity: DVec3) {
        match &mut self.detail {
            Some(d) if d.is_free(i) => d.set_velocity(i, velocity.as_vec3()),
            _ => self.world.bodies[self.uav_bodies[i]].set_linvel(velocity.as_vec3(), true),
        }
    }

    /// Cuts UAV `i`'s thrust: it falls under gravity from now on.
    pub fn cut_thrust(&mut self, i: usize) {
        self.applied[i] = Vec3::ZERO;
        self.applied_torque[i] = Vec3::ZERO;
        self.rotor_thrust_n[i] = [0.0; 4];
        if self.is_free(i) {
            return;
        }
        let quadrotor = self.is_quadrotor(i);
        let b = &mut self.world.bodies[self.uav_bodies[i]];
        b.reset_forces(true);
        if quadrotor {
            b.reset_torques(true);
        }
    }

    /// Sets every UAV's force to what holds it against gravity (the bare-Rapier baseline); a
    /// quadrotor gets its hover thrust on each rotor (through its motor lag).
    pub fn hover_all(&mut self) {
        let g = self.settings.gravity_mps2;
        for i in 0..self.uav_bodies.len() {
            match self.airframes[i]
                .as_deref()
                .map(|a| a.hover_thrust_per_rotor_n(g))
            {
                Some(f) => {
                    self.set_rotor_thrusts(i, [f; 4]);
                }
                None => {
                    let m = self.uav_mass_kg(i);
                    self.set_force(i, DVec3::new(0.0, 0.0, m * g));
                }
            }
        }
    }

    /// Advances one step and gathers what Rapier reported, in a fixed order: the contacts and
    /// sensor changes sorted, one entry per owner pair (a quadrotor's several colliders touching
    /// the same thing in one step are one contact), each started contact with its [`Impact`].
    pub fn step(&mut self) {
        self.detail_before_step();
        self.world.step_with_events(&(), &self.collector);
        self.steps += 1;
        let raw = std::mem::take(
            &mut *self
                .collector
                .events
                .lock()
                .unwrap_or_else(|e| e.into_inner()),
        );
        let forces = std::mem::take(
            &mut *self
                .collector
                .forces
                .lock()
                .unwrap_or_else(|e| e.into_inner()),
        );
        let colliders = &self.world.colliders;
        let tag = |h: ColliderHandle| {
            colliders.get(h).and_then(|c| {
                Some((
                    Owner::decode(c.user_data)?,
                    Owner::decode_part(c.user_data)?,
                ))
            })
        };
        // Total contact force per owner pair this step, sorted by pair.
        let mut pair_force: Vec<((Owner, Owner), f64)> = forces
            .iter()
            .filter_map(|&(h1, h2, f)| {
                let (a, b) = (tag(h1)?.0, tag(h2)?.0);
                Some(((a.min(b), a.max(b)), f64::from(f)))
            })
            .collect();
        pair_force.sort_by_key(|x| x.0);
        pair_force.dedup_by(|later, first| {
            let same = later.0 == first.0;
            if same {
                first.1 += later.1;
            }
            same
        });
        let force_of = |pair: (Owner, Owner)| {
            pair_force
                .binary_search_by(|x| x.0.cmp(&pair))
                .map_or(0.0, |k| pair_force[k].1)
        };
        // Contacts that started last step: their peak force over both steps.
        self.settled.clear();
        for (c, mut imp) in self.pending.drain(..) {
            if let Some(pair) = contact_owners(c) {
                imp.peak_force_n = imp.peak_force_n.max(force_of(pair));
            }
            self.settled.push((c, imp));
        }
        let mut entries: Vec<(Contact, Option<Impact>)> = Vec::with_capacity(raw.len());
        for r in raw {
            let e = r.event;
            let (mut x, mut y) = match (tag(e.collider1()), tag(e.collider2())) {
                (Some(x), Some(y)) => (x, y),
                // A collider removed during the step: its pair is gone with it.
                _ => continue,
            };
            if let Some(t) = r.touch {
                (x.1, y.1) = (t.3, t.4);
            }
            let ((a, pa), (b, pb)) = (x.min(y), x.max(y));
            let Some(c) = contact_of(a, b, e.started()) else {
                continue;
            };
            let impact = match (c, r.touch) {
                (
                    Contact::UavUav(..)
                    | Contact::UavGround(_)
                    | Contact::UavBase(_)
                    | Contact::UavObstacle(..),
                    Some(t),
                ) => Some(Impact {
                    point_m: t.0.as_dvec3(),
                    normal_speed_mps: f64::from(t.1),
                    relative_speed_mps: f64::from(t.2),
                    peak_force_n: force_of((a, b)),
                    part_a: pa,
                    part_b: matches!(b, Owner::Uav(_)).then_some(pb),
                }),
                _ => None,
            };
            entries.push((c, impact));
        }
        // Sorted by contact; of one owner pair's several collider pairs, the fastest approach.
        let speed = |x: &Option<Impact>| x.map_or(0.0, |i| i.normal_speed_mps);
        entries.sort_by(|x, y| x.0.cmp(&y.0).then(speed(&y.1).total_cmp(&speed(&x.1))));
        entries.dedup_by(|later, first| later.0 == first.0);
        self.contacts.clear();
        self.impacts.clear();
        for (c, imp) in entries {
            self.contacts.push(c);
            self.impacts.push(imp);
            if let Some(i) = imp {
                self.pending.push((c, i));
            }
        }
        self.quarantined.clear();
        let quarantine = self.world.quarantine();
        for h in quarantine.bodies() {
            if let Some(i) = self.uav_bodies.iter().position(|b| b == h) {
                self.quarantined.push(i);
            }
        }
        if let Some(d) = &mut self.detail {
            self.quarantined.extend(d.take_dead());
        }
        self.quarantined.sort_unstable();
        self.detail_after_step();
    }

    /// The contacts and sensor changes of the last step, sorted.
    pub fn contacts(&self) -> &[Contact] {
        &self.contacts
    }

    /// The impacts of the last step's contacts, parallel to [`World::contacts`]: `Some` for a
    /// UAV contact that started (UAV–UAV, ground, mast), `None` for a sensor change.
    pub fn impacts(&self) -> &[Option<Impact>] {
        &self.impacts
    }

    /// The impact of `contact` if it is one of the last step's contacts and has one.
    pub fn impact(&self, contact: &Contact) -> Option<Impact> {
        let k = self.contacts.binary_search(contact).ok()?;
        self.impacts[k]
    }

    /// The impacts of the contacts that started the step before the last one, with their peak
    /// force now taken over both of their steps.
    pub fn settled_impacts(&self) -> &[(Contact, Impact)] {
        &self.settled
    }

    /// UAVs whose state went non-finite in the last step (Rapier disabled their bodies).
    pub fn quarantined(&self) -> &[usize] {
        &self.quarantined
    }

    /// UAVs whose hull is within `gap_m` of UAV `i`'s hull, with that gap (negative when
    /// touching), found through the broad phase's BVH rather than a loop over the fleet.
    pub fn uavs_near(&self, i: usize, gap_m: f64, out: &mut Vec<(usize, f64)>) {
        out.clear();
        if let Some(d) = &self.detail {
            return self.uavs_near_in_grid(d, i, gap_m, out);
        }
        let body = &self.world.bodies[self.uav_bodies[i]];
        let p = body.translation();
        if body.colliders().is_empty() {
            return;
        }
        let r = self.hull_radius_m[i] as f32;
        let probe = Ball::new(r + gap_m as f32);
        let filter = QueryFilter::new()
            .exclude_sensors()
            .groups(InteractionGroups::new(
                GROUP_UAV,
                GROUP_UAV,
                InteractionTestMode::And,
            ))
            .exclude_rigid_body(self.uav_bodies[i]);
        let qp = self.world.query_pipeline_with_filter(filter);
        for (_, c) in qp.intersect_shape(Pose::from_translation(p), &probe) {
            if let Some(Owner::Uav(j)) = Owner::decode(c.user_data) {
                let pj = self.world.bodies[self.uav_bodies[j]].translation();
                let rj = self.hull_radius_m[j] as f32;
                let d = f64::from(pj.distance(p)) - f64::from(r + rj);
                out.push((j, d));
            }
        }
        out.sort_unstable_by_key(|x| x.0);
        out.dedup_by_key(|x| x.0);
    }
}

#[cfg(test)]
mod world_tests;
