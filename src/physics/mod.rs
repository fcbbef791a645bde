//! The Rapier world of a mission: UAVs as dynamic rigid bodies driven by a flight controller
//! through forces, targets as kinematic bodies carrying the detection sensors, the ground, and
//! the contact and intersection events the mission reacts to.
//!
//! What the broad phase tracks is kept small on purpose (the mission's speed targets): the sensors
//! sit on the few targets rather than on every UAV (a UAV is within its sensing radius of a
//! target exactly when the target's sensor ball of that radius contains it), collision groups
//! keep sensors from pairing with each other or the ground, UAV rotations are locked (a
//! multirotor's attitude is not simulated, only its translation), and CCD is off by default.
//!
//! This module knows nothing of the game, the mission's states or rendering.

mod avoidance;
mod flight;
mod settings;

pub use avoidance::{Agent, Orca};
pub use flight::{thrust, FlightLimits};
pub use settings::PhysicsSettings;

use glam::{DVec3, Vec3};
use rapier3d::prelude::*;
use std::sync::Mutex;

/// Thrust changes below this, per kg of the UAV's mass (newtons), are not sent to Rapier:
/// 1e-3 N/kg is 1e-4 g, far under any controller's resolution.
pub const FORCE_DEADBAND_N_PER_KG: f32 = 1e-3;

/// Half extents of the base station's mast, metres (3 m × 3 m, 12 m tall).
pub const BASE_MAST_HALF_EXTENTS_M: [f32; 3] = [1.5, 1.5, 6.0];

const GROUP_UAV: Group = Group::GROUP_1;
const GROUP_GROUND: Group = Group::GROUP_2;
const GROUP_SENSOR: Group = Group::GROUP_3;

/// What a collider belongs to, stored in its `user_data`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Owner {
    /// UAV at this index of the world's UAV list.
    Uav(usize),
    /// The sensor of the target at this index of the world's target list.
    Target(usize),
    /// The ground.
    Ground,
    /// The base station's mast.
    Base,
}

impl Owner {
    fn encode(self) -> u128 {
        match self {
            Owner::Uav(i) => (1u128 << 64) | i as u128,
            Owner::Target(i) => (2u128 << 64) | i as u128,
            Owner::Ground => 3u128 << 64,
            Owner::Base => 4u128 << 64,
        }
    }
    fn decode(d: u128) -> Option<Owner> {
        let i = (d & u64::MAX as u128) as usize;
        match d >> 64 {
            1 => Some(Owner::Uav(i)),
            2 => Some(Owner::Target(i)),
            3 => Some(Owner::Ground),
            4 => Some(Owner::Base),
            _ => None,
        }
    }
}

/// A contact or sensor change reported by Rapier during a step, with its owners in a fixed
/// order (smaller first).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Contact {
    /// Two UAV hulls started touching.
    UavUav(usize, usize),
    /// A UAV touched the ground.
    UavGround(usize),
    /// A UAV touched the base station's mast.
    UavBase(usize),
    /// A UAV entered the sensor ball of a target.
    SensorEnter { target: usize, uav: usize },
    /// A UAV left the sensor ball of a target.
    SensorExit { target: usize, uav: usize },
}

/// A UAV body to create.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UavBody {
    /// Starting position, metres.
    pub position: DVec3,
    /// Collider radius, metres.
    pub radius_m: f64,
    /// Mass, kg.
    pub mass_kg: f64,
}

#[derive(Default)]
struct Collector(Mutex<Vec<CollisionEvent>>);

impl EventHandler for Collector {
    fn handle_collision_event(
        &self,
        _bodies: &RigidBodySet,
        _colliders: &ColliderSet,
        event: CollisionEvent,
        _contact_pair: Option<&ContactPair>,
    ) {
        self.0.lock().unwrap_or_else(|e| e.into_inner()).push(event);
    }
    fn handle_contact_force_event(
        &self,
        _dt: Real,
        _bodies: &RigidBodySet,
        _colliders: &ColliderSet,
        _contact_pair: &ContactPair,
        _total_force_magnitude: Real,
    ) {
    }
    fn handle_soft_body_tear_event(&self, _soft_bodies: &SoftBodySet, _event: &SoftBodyTearEvent) {}
}

/// The Rapier world of a mission.
pub struct World {
    world: PhysicsWorld,
    uav_bodies: Vec<RigidBodyHandle>,
    uav_mass_kg: Vec<f32>,
    applied: Vec<Vec3>,
    forces_sent: u64,
    target_bodies: Vec<Option<RigidBodyHandle>>,
    collector: Collector,
    contacts: Vec<Contact>,
    quarantined: Vec<usize>,
    settings: PhysicsSettings,
    steps: u64,
}

fn v32(p: DVec3) -> Vec3 {
    p.as_vec3()
}

impl World {
    /// A world with the ground under a field of horizontal radius `field_radius_m` and one
    /// body per entry of `uavs` (index = position in `uavs`).
    pub fn new(settings: &PhysicsSettings, field_radius_m: f64, uavs: &[UavBody]) -> World {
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
            applied: vec![Vec3::ZERO; uavs.len()],
            forces_sent: 0,
            target_bodies: Vec::new(),
            collector: Collector::default(),
            contacts: Vec::new(),
            quarantined: Vec::new(),
            settings: *settings,
            steps: 0,
        };
        for (i, u) in uavs.iter().enumerate() {
            let body = RigidBodyBuilder::dynamic()
                .translation(v32(u.position))
                .lock_rotations()
                .ccd_enabled(settings.ccd)
                .build();
            let h = w.world.insert_body(body);
            let collider = ColliderBuilder::ball(u.radius_m as f32)
                .mass(u.mass_kg as f32)
                .collision_groups(InteractionGroups::new(
                    GROUP_UAV,
                    GROUP_UAV | GROUP_GROUND | GROUP_SENSOR,
                    InteractionTestMode::And,
                ))
                .active_events(ActiveEvents::COLLISION_EVENTS)
                .user_data(Owner::Uav(i).encode())
                .build();
            w.world.insert_collider(collider, Some(h));
            w.uav_bodies.push(h);
            w.uav_mass_kg.push(u.mass_kg as f32);
        }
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

    /// Adds the kinematic body of target `index` at `position` with a sensor ball of
    /// `sensor_radius_m` (the largest sensing radius in the fleet).
    pub fn add_target(&mut self, index: usize, position: DVec3, sensor_radius_m: f64) {
        if self.target_bodies.len() <= index {
            self.target_bodies.resize(index + 1, None);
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
    }

    /// Removes target `index`'s body and sensor (a target that has been handled).
    pub fn remove_target(&mut self, index: usize) {
        if let Some(h) = self.target_bodies.get_mut(index).and_then(Option::take) {
            self.world.remove_body_with_colliders(h, true);
        }
    }

    /// Moves target `index` to `position` over the next step.
    pub fn move_target(&mut self, index: usize, position: DVec3) {
        if let Some(Some(h)) = self.target_bodies.get(index) {
            if let Some(b) = self.world.bodies.get_mut(*h) {
                b.set_next_kinematic_translation(v32(position));
            }
        }
    }

    /// Position of UAV `i`, metres.
    pub fn uav_position(&self, i: usize) -> DVec3 {
        self.world.bodies[self.uav_bodies[i]]
            .translation()
            .as_dvec3()
    }

    /// Position and velocity of UAV `i` (one body lookup).
    pub fn uav_state(&self, i: usize) -> (DVec3, DVec3) {
        let b = &self.world.bodies[self.uav_bodies[i]];
        (b.translation().as_dvec3(), b.linvel().as_dvec3())
    }

    /// Velocity of UAV `i`, m/s.
    pub fn uav_velocity(&self, i: usize) -> DVec3 {
        self.world.bodies[self.uav_bodies[i]].linvel().as_dvec3()
    }

    /// Mass of UAV `i`, kg.
    pub fn uav_mass_kg(&self, i: usize) -> f64 {
        f64::from(self.uav_mass_kg[i])
    }

    /// Sets the force on UAV `i` for the coming steps (it replaces the previous one). A change
    /// smaller than [`FORCE_DEADBAND_N_PER_KG`] × mass is not sent to Rapier: touching a body
    /// marks it as modified and costs Rapier a pass over it, and a cruising UAV's thrust is
    /// steady. Returns whether the force was sent.
    pub fn set_force(&mut self, i: usize, force: DVec3) -> bool {
        let f = force.as_vec3();
        if (f - self.applied[i]).length() <= FORCE_DEADBAND_N_PER_KG * self.uav_mass_kg[i] {
            return false;
        }
        self.applied[i] = f;
        self.forces_sent += 1;
        let b = &mut self.world.bodies[self.uav_bodies[i]];
        b.reset_forces(false);
        b.add_force(f, true);
        true
    }

    /// Sets UAV `i`'s velocity, m/s (the bare-Rapier baseline's cruise).
    pub fn set_velocity(&mut self, i: usize, velocity: DVec3) {
        self.world.bodies[self.uav_bodies[i]].set_linvel(velocity.as_vec3(), true);
    }

    /// Cuts UAV `i`'s thrust: it falls under gravity from now on.
    pub fn cut_thrust(&mut self, i: usize) {
        self.applied[i] = Vec3::ZERO;
        self.world.bodies[self.uav_bodies[i]].reset_forces(true);
    }

    /// Sets every UAV's force to what holds it against gravity (the bare-Rapier baseline).
    pub fn hover_all(&mut self) {
        let g = self.settings.gravity_mps2;
        for i in 0..self.uav_bodies.len() {
            let m = self.uav_mass_kg(i);
            self.set_force(i, DVec3::new(0.0, 0.0, m * g));
        }
    }

    /// Advances one step and gathers what Rapier reported, in a fixed order.
    pub fn step(&mut self) {
        self.world.step_with_events(&(), &self.collector);
        self.steps += 1;
        let mut raw =
            std::mem::take(&mut *self.collector.0.lock().unwrap_or_else(|e| e.into_inner()));
        self.contacts.clear();
        for e in raw.drain(..) {
            let owner = |h: ColliderHandle| {
                self.world
                    .colliders
                    .get(h)
                    .and_then(|c| Owner::decode(c.user_data))
            };
            let (a, b) = match (owner(e.collider1()), owner(e.collider2())) {
                (Some(a), Some(b)) => (a.min(b), a.max(b)),
                // A collider removed during the step: its pair is gone with it.
                _ => continue,
            };
            let c = match (a, b, e.started()) {
                (Owner::Uav(x), Owner::Uav(y), true) => Contact::UavUav(x, y),
                (Owner::Uav(x), Owner::Ground, true) => Contact::UavGround(x),
                (Owner::Uav(x), Owner::Base, true) => Contact::UavBase(x),
                (Owner::Uav(uav), Owner::Target(target), true) => {
                    Contact::SensorEnter { target, uav }
                }
                (Owner::Uav(uav), Owner::Target(target), false) => {
                    Contact::SensorExit { target, uav }
                }
                _ => continue,
            };
            self.contacts.push(c);
        }
        self.contacts.sort_unstable();
        self.quarantined.clear();
        let quarantine = self.world.quarantine();
        for h in quarantine.bodies() {
            if let Some(i) = self.uav_bodies.iter().position(|b| b == h) {
                self.quarantined.push(i);
            }
        }
        self.quarantined.sort_unstable();
    }

    /// The contacts and sensor changes of the last step, sorted.
    pub fn contacts(&self) -> &[Contact] {
        &self.contacts
    }

    /// UAVs whose state went non-finite in the last step (Rapier disabled their bodies).
    pub fn quarantined(&self) -> &[usize] {
        &self.quarantined
    }

    /// UAVs whose hull is within `gap_m` of UAV `i`'s hull, with that gap (negative when
    /// touching), found through the broad phase's BVH rather than a loop over the fleet.
    pub fn uavs_near(&self, i: usize, gap_m: f64, out: &mut Vec<(usize, f64)>) {
        out.clear();
        let body = &self.world.bodies[self.uav_bodies[i]];
        let p = body.translation();
        let Some(ch) = body.colliders().first() else {
            return;
        };
        let r = self.world.colliders[*ch]
            .shape()
            .as_ball()
            .map_or(0.5, |b| b.radius);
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
                let rj = c.shape().as_ball().map_or(0.5, |b| b.radius);
                let d = f64::from(c.position().translation.distance(p)) - f64::from(r + rj);
                out.push((j, d));
            }
        }
        out.sort_unstable_by_key(|x| x.0);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn body(x: f64, z: f64) -> UavBody {
        UavBody {
            position: DVec3::new(x, 0.0, z),
            radius_m: 0.5,
            mass_kg: 1.5,
        }
    }

    #[test]
    fn hovering_bodies_stay_put_and_free_ones_fall() {
        let s = PhysicsSettings::default();
        let mut w = World::new(&s, 100.0, &[body(0.0, 10.0), body(10.0, 10.0)]);
        w.set_force(0, DVec3::new(0.0, 0.0, 1.5 * 9.81));
        for _ in 0..240 {
            w.step();
        }
        assert!(
            (w.uav_position(0).z - 10.0).abs() < 1e-3,
            "{}",
            w.uav_position(0)
        );
        // Free fall for 1 s: 10 − g/2 ≈ 5.1 m (symplectic Euler: within a step's worth).
        assert!((w.uav_position(1).z - (10.0 - 0.5 * 9.81)).abs() < 0.05);
    }

    #[test]
    fn uav_contacts_and_sensor_entries_are_reported() {
        let s = PhysicsSettings {
            gravity_mps2: 0.0,
            ..Default::default()
        };
        let mut w = World::new(
            &s,
            100.0,
            &[body(0.0, 10.0), body(3.0, 10.0), body(50.0, 10.0)],
        );
        w.add_target(0, DVec3::new(0.0, 0.0, 0.0), 20.0);
        w.set_force(0, DVec3::new(30.0, 0.0, 0.0));
        let mut seen = Vec::new();
        for _ in 0..480 {
            w.step();
            seen.extend_from_slice(w.contacts());
        }
        assert!(seen.contains(&Contact::SensorEnter { target: 0, uav: 0 }));
        assert!(seen.contains(&Contact::SensorEnter { target: 0, uav: 1 }));
        assert!(seen.contains(&Contact::UavUav(0, 1)), "{seen:?}");
        assert!(!seen
            .iter()
            .any(|c| matches!(c, Contact::SensorEnter { uav: 2, .. })));
        let mut near = Vec::new();
        w.uavs_near(2, 100.0, &mut near);
        assert!(!near.is_empty());
    }

    #[test]
    fn the_base_mast_is_solid_to_uavs() {
        let s = PhysicsSettings {
            gravity_mps2: 0.0,
            ..Default::default()
        };
        let mut w = World::new(&s, 100.0, &[body(-10.0, 5.0)]);
        w.add_base(DVec3::ZERO);
        w.set_velocity(0, DVec3::new(10.0, 0.0, 0.0));
        let mut hit = false;
        for _ in 0..480 {
            w.step();
            hit |= w.contacts().contains(&Contact::UavBase(0));
        }
        assert!(hit, "flying into the mast is a contact");
        assert!(
            w.uav_position(0).x < 0.0,
            "and the mast stops it: {}",
            w.uav_position(0)
        );
    }

    #[test]
    fn owners_round_trip() {
        for o in [Owner::Uav(7), Owner::Target(3), Owner::Ground, Owner::Base] {
            assert_eq!(Owner::decode(o.encode()), Some(o));
        }
    }
}
