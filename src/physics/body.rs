//! The UAV bodies of the world: the point model (a ball with locked rotations, driven by one
//! force) and the quadrotor (a free rigid body with the airframe's mass and inertia, a central
//! box and four rotor discs, driven by its rotor thrusts), and the world's methods that only
//! the quadrotor has.
//!
//! A quadrotor's five shapes are one compound collider (subshape 0 the box, 1..=4 the rotor
//! discs in rotor order), not five colliders: one broad-phase leaf per UAV instead of five made
//! Rapier's step 3.5–4× cheaper for 1 000 quadrotors (measured: 1.8 → 0.5 ms hovering,
//! 3.9 → 1.1 ms cruising). The part that touched comes from the contact manifold's subshape.

use glam::{DQuat, DVec3, Vec3};
use rapier3d::prelude::*;

use super::airframe::Airframe;
use super::contact::{Owner, Part};
use super::quadrotor::{motor_keep, motor_step_keeping, rotor_position_m, rotor_spin, QuadState};
use super::{World, GROUP_GROUND, GROUP_SENSOR, GROUP_UAV};

/// A UAV body to create (the point model; see [`UavSpec`] for the choice of model).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UavBody {
    /// Starting position, metres.
    pub position: DVec3,
    /// Collider radius, metres.
    pub radius_m: f64,
    /// Mass, kg.
    pub mass_kg: f64,
}

/// How a UAV is simulated.
#[derive(Clone, Debug, PartialEq)]
pub enum BodyModel {
    /// A ball of `radius_m` and `mass_kg` with locked rotations, driven by
    /// [`World::set_force`]: the model every UAV had before the quadrotor.
    Point {
        /// Ball radius, metres.
        radius_m: f64,
        /// Mass, kg.
        mass_kg: f64,
    },
    /// A rigid quadrotor of this airframe (checked with [`Airframe::check`] before use), driven
    /// by [`World::set_rotor_thrusts`].
    Quadrotor(Box<Airframe>),
}

impl BodyModel {
    /// The hull's radius: the ball's, or the quadrotor's span radius (rotor tip to centre).
    pub fn hull_radius_m(&self) -> f64 {
        match self {
            BodyModel::Point { radius_m, .. } => *radius_m,
            BodyModel::Quadrotor(a) => a.span_radius_m(),
        }
    }
}

/// A UAV to create: where it starts and how it is simulated.
#[derive(Clone, Debug, PartialEq)]
pub struct UavSpec {
    /// Starting position (centre of mass), metres; a quadrotor starts level, yaw 0, at rest,
    /// its rotors at hover thrust (no force is applied before [`World::set_rotor_thrusts`]).
    pub position: DVec3,
    /// The body model.
    pub model: BodyModel,
}

impl From<UavBody> for UavSpec {
    fn from(u: UavBody) -> UavSpec {
        UavSpec {
            position: u.position,
            model: BodyModel::Point {
                radius_m: u.radius_m,
                mass_kg: u.mass_kg,
            },
        }
    }
}

/// Collision groups of every UAV collider.
fn uav_groups() -> InteractionGroups {
    InteractionGroups::new(
        GROUP_UAV,
        GROUP_UAV | GROUP_GROUND | GROUP_SENSOR,
        InteractionTestMode::And,
    )
}

/// Rotor disc thickness as a fraction of its radius (the disc is a collision shape, not a
/// propeller: thin enough to stand for the swept disc).
const ROTOR_DISC_THICKNESS_PER_RADIUS: f64 = 0.1;

impl World {
    /// Inserts UAV `i` of `spec`; returns its hull radius (ball radius or span radius), metres.
    pub(super) fn insert_uav(&mut self, i: usize, spec: &UavSpec) -> f64 {
        let ccd = self.settings.ccd;
        match &spec.model {
            BodyModel::Point { radius_m, mass_kg } => {
                let body = RigidBodyBuilder::dynamic()
                    .translation(spec.position.as_vec3())
                    .lock_rotations()
                    .ccd_enabled(ccd)
                    .build();
                let h = self.world.insert_body(body);
                let collider = ColliderBuilder::ball(*radius_m as f32)
                    .mass(*mass_kg as f32)
                    .collision_groups(uav_groups())
                    .active_events(
                        ActiveEvents::COLLISION_EVENTS | ActiveEvents::CONTACT_FORCE_EVENTS,
                    )
                    .contact_force_event_threshold(0.0)
                    .user_data(Owner::Uav(i).encode())
                    .build();
                self.world.insert_collider(collider, Some(h));
                self.uav_bodies.push(h);
                self.uav_mass_kg.push(*mass_kg as f32);
                self.airframes.push(None);
                self.motor_keep.push(None);
                *radius_m
            }
            BodyModel::Quadrotor(af) => {
                let [ixx, iyy, izz] = af.inertia_kgm2;
                let body = RigidBodyBuilder::dynamic()
                    .translation(spec.position.as_vec3())
                    .additional_mass_properties(MassProperties::new(
                        Vec3::ZERO,
                        af.mass_kg as f32,
                        Vec3::new(ixx as f32, iyy as f32, izz as f32),
                    ))
                    .ccd_enabled(ccd)
                    .build();
                let h = self.world.insert_body(body);
                let events = ActiveEvents::COLLISION_EVENTS | ActiveEvents::CONTACT_FORCE_EVENTS;
                let [hx, hy, hz] = af.body_half_extents_m;
                let r = af.rotor_radius_m;
                let half_h = 0.5 * ROTOR_DISC_THICKNESS_PER_RADIUS * r;
                // Rapier's cylinder axis is y: turn it a quarter about x onto body z.
                let disc_turn = glam::Quat::from_rotation_x(std::f32::consts::FRAC_PI_2);
                let mut shapes = Vec::with_capacity(5);
                shapes.push((
                    Pose::from_translation(Vec3::ZERO),
                    SharedShape::cuboid(hx as f32, hy as f32, hz as f32),
                ));
                for k in 0..4 {
                    shapes.push((
                        Pose::from_parts(rotor_position_m(af, k).as_vec3(), disc_turn),
                        SharedShape::cylinder(half_h as f32, r as f32),
                    ));
                }
                let hull = ColliderBuilder::compound(shapes)
                    .density(0.0)
                    .collision_groups(uav_groups())
                    .active_events(events)
                    .contact_force_event_threshold(0.0)
                    .user_data(Owner::Uav(i).encode_part(Part::Body))
                    .build();
                self.world.insert_collider(hull, Some(h));
                self.uav_bodies.push(h);
                self.uav_mass_kg.push(af.mass_kg as f32);
                self.airframes.push(Some(Box::new(**af)));
                self.motor_keep
                    .push(motor_keep(af.motor_time_constant_s, self.settings.dt_s));
                af.span_radius_m()
            }
        }
    }

    /// Whether UAV `i` is a quadrotor (not the point model).
    pub fn is_quadrotor(&self, i: usize) -> bool {
        self.airframes[i].is_some()
    }

    /// The airframe of UAV `i`, or `None` for a point-model UAV.
    pub fn uav_airframe(&self, i: usize) -> Option<&Airframe> {
        self.airframes[i].as_deref()
    }

    /// Radius of the ball about UAV `i`'s centre that holds its colliders, metres: the ball's
    /// radius for the point model, the span radius (arm + rotor radius) for a quadrotor.
    pub fn uav_hull_radius_m(&self, i: usize) -> f64 {
        self.hull_radius_m[i]
    }

    /// Attitude of UAV `i`, `world_from_body` (identity for the point model).
    pub fn uav_attitude(&self, i: usize) -> DQuat {
        self.motion(i).rotation.as_dquat()
    }

    /// Angular velocity of UAV `i`, world frame, rad/s.
    pub fn uav_angular_velocity(&self, i: usize) -> DVec3 {
        self.motion(i).angvel.as_dvec3()
    }

    /// Everything the quadrotor controller reads of UAV `i` (one body lookup).
    pub fn uav_quad_state(&self, i: usize) -> QuadState {
        let m = self.motion(i);
        QuadState {
            position: m.position.as_dvec3(),
            velocity: m.velocity.as_dvec3(),
            attitude: m.rotation.as_dquat(),
            angular_velocity: m.angvel.as_dvec3(),
        }
    }

    /// The rotor thrusts of UAV `i` now (after the motor lag), newtons; zeros for a point UAV.
    pub fn uav_rotor_thrusts_n(&self, i: usize) -> [f64; 4] {
        self.rotor_thrust_n[i]
    }

    /// Drives quadrotor `i` for the coming step: each rotor's thrust follows `command_n` through
    /// the airframe's motor lag over one physics step, and the body gets each rotor's thrust
    /// along body z at its arm end (summed here in f64 as one force at the centre of mass and
    /// the moment `Σ r_k × f_k`, what `add_force_at_point` per rotor would give), the rotors' summed drag torque about body z, and the linear
    /// drag `−c ⊙ v` at its current velocity. Call it once before every [`World::step`]: the
    /// drag and the lag are integrated per physics step, and the forces replace the previous
    /// ones. Returns `false`, doing nothing, for a point-model UAV.
    pub fn set_rotor_thrusts(&mut self, i: usize, command_n: [f64; 4]) -> bool {
        let Some(af) = self.airframes[i].as_deref() else {
            return false;
        };
        let thrust = motor_step_keeping(self.rotor_thrust_n[i], command_n, self.motor_keep[i]);
        self.rotor_thrust_n[i] = thrust;
        let m = self.motion(i);
        let q = m.rotation.as_dquat();
        let v = m.velocity.as_dvec3();
        let up = q * DVec3::Z;
        // Body frame: rotor k at r_k = (x_k, y_k, 0) pushing f_k along z gives the moment
        // r_k × f_k ẑ = (y_k f_k, −x_k f_k, 0); its drag adds spin_k · km · f_k about z. One
        // rotation to the world frame for the sum.
        let mut total = 0.0;
        let mut moment = DVec3::ZERO;
        for (k, &f) in thrust.iter().enumerate() {
            let r = rotor_position_m(af, k);
            total += f;
            moment += DVec3::new(
                r.y * f,
                -r.x * f,
                rotor_spin(k) * af.yaw_torque_per_thrust_m * f,
            );
        }
        let [cxy, cz] = af.linear_drag_n_per_mps;
        let force = up * total - DVec3::new(cxy * v.x, cxy * v.y, cz * v.z);
        let torque = q * moment;
        self.applied[i] = force.as_vec3();
        self.applied_torque[i] = torque.as_vec3();
        self.forces_sent += 1;
        if !self.is_free(i) {
            let b = &mut self.world.bodies[self.uav_bodies[i]];
            b.reset_forces(false);
            b.reset_torques(false);
            b.add_force(force.as_vec3(), true);
            b.add_torque(torque.as_vec3(), true);
        }
        true
    }
}
