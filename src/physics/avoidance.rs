//! ORCA, optimal reciprocal collision avoidance (van den Berg et al. 2011), through the
//! `dodgy_3d` crate: a UAV's preferred velocity adjusted so that, if its neighbours do their
//! half, no two hulls (grown by a margin) meet within the time horizon.
//!
//! Head-on pairs are a blind spot of ORCA: with the relative velocity on (or, in `f32`, within
//! a few milliradians of) the velocity obstacle's axis neither leg is nearer, and `dodgy_3d`
//! then adds no usable constraint. A neighbour that is closing within [`KEEP_RIGHT`] radians of
//! the axis is therefore seen that angle to the left of where it is (left of the line between
//! the two, horizontally), which breaks the tie the same way for both: they pass on their
//! right, as ships and aircraft do. Every other neighbour is seen where it is.
//!
//! Positions reach `dodgy_3d` relative to the UAV (so `f32` keeps millimetres anywhere in the
//! field). `dodgy_3d` works in its own glam (0.29, `f32`); values cross as arrays. It draws a random
//! direction in one degenerate case only: two agents exactly on top of each other with a
//! relative velocity exactly that of the cut-off sphere's centre. Such a neighbour (zero
//! separation) is left out here, so the result is a pure function of its inputs: the same
//! scenario and seed give the same bytes.

use glam::DVec3;
use std::borrow::Cow;

/// The head-on tie-break, radians: a neighbour closing within this of the line between the
/// two is seen this far to the left (0.02 rad: 2 cm at 1 m; in `f32` ORCA's cone needs ≳ 5 mrad
/// at the neighbour radii used here).
pub const KEEP_RIGHT: f64 = 0.02;

/// Where a UAV sees a neighbour `d` away closing at `v` (relative): `d` itself, or for a
/// near head-on approach `d` turned [`KEEP_RIGHT`] to the left (horizontally; a neighbour
/// straight above or below is moved towards +y).
fn seen(d: DVec3, v: DVec3) -> DVec3 {
    let (dl, vl) = (d.length(), v.length());
    if v.dot(d) <= 0.0 || d.cross(v).length() >= KEEP_RIGHT * dl * vl {
        return d;
    }
    let left = DVec3::Z.cross(d);
    let left = if left.length_squared() > 0.0 {
        left.normalize()
    } else {
        DVec3::Y
    };
    d + left * (KEEP_RIGHT * dl)
}

/// One UAV as ORCA sees it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Agent {
    /// Position, metres.
    pub position: DVec3,
    /// Velocity, m/s.
    pub velocity: DVec3,
    /// Radius kept clear around its centre, metres (the hull radius and a margin).
    pub radius_m: f64,
}

/// ORCA's settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Orca {
    /// Collisions within this many seconds are avoided.
    pub time_horizon_s: f64,
    /// The controller period, seconds: how soon an overlap already there is to be undone.
    pub time_step_s: f64,
}

fn to_dodgy(v: DVec3) -> dodgy_3d::Vec3 {
    dodgy_3d::Vec3::from_array(v.as_vec3().to_array())
}

fn agent(a: &Agent, origin: DVec3) -> dodgy_3d::Agent {
    dodgy_3d::Agent {
        position: to_dodgy(a.position - origin),
        velocity: to_dodgy(a.velocity),
        radius: a.radius_m as f32,
        avoidance_responsibility: 1.0,
    }
}

impl Orca {
    /// The velocity closest to `preferred` that avoids `neighbours` (shared responsibility:
    /// each of two UAVs takes half of the change), at most `max_speed_mps` long. Neighbours at
    /// the same position as `me` are left out (see the module's note).
    pub fn avoid(
        &self,
        me: &Agent,
        neighbours: &[Agent],
        preferred: DVec3,
        max_speed_mps: f64,
    ) -> DVec3 {
        let others: Vec<Cow<'_, dodgy_3d::Agent>> = neighbours
            .iter()
            .filter(|n| n.position != me.position)
            .map(|n| {
                let d = seen(n.position - me.position, me.velocity - n.velocity);
                let seen = Agent {
                    position: me.position + d,
                    ..*n
                };
                Cow::Owned(agent(&seen, me.position))
            })
            .collect();
        let v = agent(me, me.position).compute_avoiding_velocity(
            &others,
            to_dodgy(preferred),
            max_speed_mps as f32,
            self.time_step_s as f32,
            &dodgy_3d::AvoidanceOptions {
                time_horizon: self.time_horizon_s as f32,
            },
        );
        DVec3::from_array(v.to_array().map(f64::from))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const ORCA: Orca = Orca {
        time_horizon_s: 3.0,
        time_step_s: 1.0 / 60.0,
    };

    fn at(x: f64, vx: f64) -> Agent {
        Agent {
            position: DVec3::new(x, 0.0, 10.0),
            velocity: DVec3::new(vx, 0.0, 0.0),
            radius_m: 1.0,
        }
    }

    #[test]
    fn alone_a_uav_keeps_its_preferred_velocity() {
        let v = ORCA.avoid(&at(0.0, 5.0), &[], DVec3::new(5.0, 0.0, 0.0), 10.0);
        assert!((v - DVec3::new(5.0, 0.0, 0.0)).length() < 1e-5, "{v}");
    }

    #[test]
    fn head_on_uavs_turn_aside_symmetrically_and_the_result_repeats() {
        let (a, b) = (at(-10.0, 5.0), at(10.0, -5.0));
        let va = ORCA.avoid(&a, &[b], DVec3::new(5.0, 0.0, 0.0), 10.0);
        let vb = ORCA.avoid(&b, &[a], DVec3::new(-5.0, 0.0, 0.0), 10.0);
        // Closing at 10 m/s from 18 m between hulls: within the horizon, so each turns to its
        // right (a moves +x: its right is −y; b moves −x: its right is +y).
        assert!(va.y < -0.1 && vb.y > 0.1, "{va} {vb}");
        assert!((va + vb).length() < 1e-4, "reciprocal: {va} vs {vb}");
        assert_eq!(va, ORCA.avoid(&a, &[b], DVec3::new(5.0, 0.0, 0.0), 10.0));
    }

    #[test]
    fn the_speed_limit_holds_and_a_coincident_neighbour_is_left_out() {
        let v = ORCA.avoid(
            &at(0.0, 0.0),
            &[at(0.0, 0.0)],
            DVec3::new(50.0, 0.0, 0.0),
            10.0,
        );
        assert!((v.length() - 10.0).abs() < 1e-4, "{v}");
    }
}
