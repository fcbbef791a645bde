//! What a collider belongs to (its owner and, for a UAV, the part of the airframe), the contacts
//! and sensor changes the world reports, their impacts (where, how fast, how hard, which parts),
//! and the event collector Rapier fills during a step. Knows nothing above the physics layer.

use glam::{DVec3, Vec3};
use rapier3d::prelude::*;
use std::sync::Mutex;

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
    /// The static obstacle at this index of the world's obstacle list (MODEL.md §8b).
    Obstacle(usize),
}

/// Which part of a UAV touched: a collider's part (in its `user_data`), or for a quadrotor's
/// compound hull the part its contact manifold's subshape names (`"body"` or `"rotor"` in the
/// event log).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Part {
    /// The central body (the whole ball of a point-model UAV).
    Body,
    /// One of a quadrotor's rotor discs.
    Rotor,
}

/// Bits 64..72 of `user_data`: the owner's kind; bits 72..80: the part; bits 0..64: the index.
const KIND_SHIFT: u32 = 64;
const PART_SHIFT: u32 = 72;

impl Owner {
    /// `user_data` of a collider of this owner that is the part `Part::Body`.
    pub(super) fn encode(self) -> u128 {
        self.encode_part(Part::Body)
    }
    /// `user_data` of a collider of this owner and part.
    pub(super) fn encode_part(self, part: Part) -> u128 {
        let p: u128 = match part {
            Part::Body => 0,
            Part::Rotor => 1,
        };
        let (kind, i): (u128, u128) = match self {
            Owner::Uav(i) => (1, i as u128),
            Owner::Target(i) => (2, i as u128),
            Owner::Ground => (3, 0),
            Owner::Base => (4, 0),
            Owner::Obstacle(i) => (5, i as u128),
        };
        (p << PART_SHIFT) | (kind << KIND_SHIFT) | i
    }
    /// The owner encoded in `d`, whatever its part.
    pub(super) fn decode(d: u128) -> Option<Owner> {
        let i = (d & u64::MAX as u128) as usize;
        match (d >> KIND_SHIFT) & 0xff {
            1 => Some(Owner::Uav(i)),
            2 => Some(Owner::Target(i)),
            3 => Some(Owner::Ground),
            4 => Some(Owner::Base),
            5 => Some(Owner::Obstacle(i)),
            _ => None,
        }
    }
    /// The part encoded in `d`.
    pub(super) fn decode_part(d: u128) -> Option<Part> {
        match (d >> PART_SHIFT) & 0xff {
            0 => Some(Part::Body),
            1 => Some(Part::Rotor),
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
    /// A UAV (first) touched a static obstacle (second, its index).
    UavObstacle(usize, usize),
    /// A UAV entered the sensor ball of a target.
    SensorEnter { target: usize, uav: usize },
    /// A UAV left the sensor ball of a target.
    SensorExit { target: usize, uav: usize },
}

/// How a contact that started this step struck.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Impact {
    /// The deepest contact point of the pair, world frame, metres.
    pub point_m: DVec3,
    /// Approach speed along the contact normal at that point, m/s (≥ 0): the two bodies'
    /// velocities at the point as the narrow phase found the contact, before the solver
    /// resolved it.
    pub normal_speed_mps: f64,
    /// Magnitude of the two bodies' relative velocity at that point, m/s, at the same instant
    /// (the closing speed whatever the normal: a rotor disc's edge striking another's face has
    /// a normal far from the line of flight).
    pub relative_speed_mps: f64,
    /// Largest total contact force between the two owners, newtons, over the step the contact
    /// started and the step after it (Rapier's contact-force events: the solver's impulse / dt
    /// summed over the owners' touching collider pairs). Until that second step has run, the
    /// first step's value.
    pub peak_force_n: f64,
    /// The part of the first UAV of the contact (the smaller index for `UavUav`).
    pub part_a: Part,
    /// The part of the second UAV of a `UavUav` contact; `None` for the ground, the mast or an
    /// obstacle.
    pub part_b: Option<Part>,
}

/// Where a contact started and how fast: the deepest point (world), the approach speed along
/// the normal (≥ 0), the relative speed there, and the part of collider 1 and of collider 2
/// that touched.
pub(super) type Touch = (Vec3, f32, f32, Part, Part);

/// The part a contact manifold's subshape index names: a quadrotor's hull is one compound
/// collider whose subshape 0 is the central box and 1..=4 the rotor discs; every other
/// collider is a single shape (subshape 0), the body.
pub(super) fn part_of_subshape(subshape: u32) -> Part {
    if subshape == 0 {
        Part::Body
    } else {
        Part::Rotor
    }
}

/// A collision event with, for a contact that started, its deepest point and approach speed.
pub(super) struct Raw {
    pub event: CollisionEvent,
    pub touch: Option<Touch>,
}

/// Collects Rapier's events during a step (Rapier calls it through `&self`).
#[derive(Default)]
pub(super) struct Collector {
    pub events: Mutex<Vec<Raw>>,
    pub forces: Mutex<Vec<(ColliderHandle, ColliderHandle, f32)>>,
}

/// The deepest contact point of `pair` in the world frame and the approach speed of the two
/// bodies there along the normal (from collider 1 to collider 2), clamped at 0, and their
/// relative speed there.
fn touch(bodies: &RigidBodySet, colliders: &ColliderSet, pair: &ContactPair) -> Option<Touch> {
    let (manifold, contact) = pair.find_deepest_contact()?;
    let c1 = colliders.get(pair.collider1)?;
    let c2 = colliders.get(pair.collider2)?;
    let point = c1.position().transform_point(contact.local_p1);
    let vel = |c: &Collider| {
        c.parent()
            .and_then(|h| bodies.get(h))
            .map_or(Vec3::ZERO, |b| b.velocity_at_point(point))
    };
    let n = manifold.data.normal;
    let rel = vel(c1) - vel(c2);
    Some((
        point,
        rel.dot(n).max(0.0),
        rel.length(),
        part_of_subshape(manifold.subshape1),
        part_of_subshape(manifold.subshape2),
    ))
}

impl EventHandler for Collector {
    fn handle_collision_event(
        &self,
        bodies: &RigidBodySet,
        colliders: &ColliderSet,
        event: CollisionEvent,
        contact_pair: Option<&ContactPair>,
    ) {
        let touch = match (event.started(), contact_pair) {
            (true, Some(pair)) if !event.sensor() => touch(bodies, colliders, pair),
            _ => None,
        };
        self.events
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .push(Raw { event, touch });
    }
    fn handle_contact_force_event(
        &self,
        _dt: Real,
        _bodies: &RigidBodySet,
        _colliders: &ColliderSet,
        contact_pair: &ContactPair,
        total_force_magnitude: Real,
    ) {
        self.forces.lock().unwrap_or_else(|e| e.into_inner()).push((
            contact_pair.collider1,
            contact_pair.collider2,
            total_force_magnitude,
        ));
    }
    fn handle_soft_body_tear_event(&self, _soft_bodies: &SoftBodySet, _event: &SoftBodyTearEvent) {}
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn owners_and_parts_round_trip() {
        for o in [
            Owner::Uav(7),
            Owner::Target(3),
            Owner::Ground,
            Owner::Base,
            Owner::Obstacle(11),
        ] {
            assert_eq!(Owner::decode(o.encode()), Some(o));
            for p in [Part::Body, Part::Rotor] {
                let d = o.encode_part(p);
                assert_eq!(
                    (Owner::decode(d), Owner::decode_part(d)),
                    (Some(o), Some(p))
                );
            }
        }
        // The body part encodes as before the parts existed.
        assert_eq!(Owner::Uav(5).encode(), (1u128 << 64) | 5);
    }
}
