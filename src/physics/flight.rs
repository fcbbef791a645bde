//! The flight controller: a cascaded P (position) / P (velocity) loop with speed, climb and
//! acceleration limits, whose output is the force the rotors apply (gravity compensated).
//! Pure: a function of the body's state and the setpoint. Its position stage,
//! [`desired_velocity`], is shared with the quadrotor model's controller.

use glam::DVec3;

/// The limits and gains of one UAV's controller.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FlightLimits {
    /// Horizontal speed limit `v_i`, m/s.
    pub speed_mps: f64,
    /// Climb and descent limit, m/s.
    pub climb_mps: f64,
    /// Commanded acceleration limit, m/s².
    pub accel_mps2: f64,
    /// Outer-loop gain, 1/s.
    pub position_gain: f64,
    /// Inner-loop gain, 1/s.
    pub velocity_gain: f64,
    /// Mass, kg.
    pub mass_kg: f64,
    /// Gravity, m/s².
    pub gravity_mps2: f64,
}

/// The position loop alone, the first stage of [`thrust`] and of the quadrotor's controller:
/// `v* = k_p (setpoint − p)` limited to `speed_mps` horizontally and `climb_mps` vertically
/// (m/s, world frame). Only `position_gain`, `speed_mps` and `climb_mps` of `l` are read.
pub fn desired_velocity(position: DVec3, setpoint: DVec3, l: &FlightLimits) -> DVec3 {
    tracking_velocity(position, setpoint, DVec3::ZERO, l)
}

/// [`desired_velocity`] towards a setpoint that moves at `setpoint_velocity` (a service point
/// above a moving target): `v* = v_sp + k_p (setpoint − p)`, limited the same way, so a UAV
/// holds a moving point instead of trailing it by `|v_sp| / k_p`. With `v_sp = 0` it is
/// [`desired_velocity`] bit for bit.
pub fn tracking_velocity(
    position: DVec3,
    setpoint: DVec3,
    setpoint_velocity: DVec3,
    l: &FlightLimits,
) -> DVec3 {
    let error = setpoint - position;
    let mut v = error * l.position_gain;
    if setpoint_velocity != DVec3::ZERO {
        v += setpoint_velocity;
    }
    let horizontal = v.truncate().length();
    if horizontal > l.speed_mps {
        let s = l.speed_mps / horizontal;
        v.x *= s;
        v.y *= s;
    }
    v.z = v.z.clamp(-l.climb_mps, l.climb_mps);
    v
}

/// The force that steers a body at `position` moving at `velocity` towards `setpoint`:
/// `v* = k_p (setpoint − p)` limited to `speed_mps` horizontally and `climb_mps` vertically,
/// `a = k_v (v* − v)` limited to `accel_mps2`, `F = m (a + g ẑ)`. A non-finite result (a gain
/// that overflows) is returned as is; the caller reports it as a fault.
pub fn thrust(position: DVec3, velocity: DVec3, setpoint: DVec3, l: &FlightLimits) -> DVec3 {
    velocity_thrust(velocity, desired_velocity(position, setpoint, l), l)
}

/// The velocity loop alone, the second stage of [`thrust`]: the force that takes a body moving
/// at `velocity` to `desired` (m/s): `a = k_v (desired − v)` limited to `accel_mps2`,
/// `F = m (a + g ẑ)`. Given ORCA's adjusted velocity instead of the position loop's, it is the
/// point model's controller under avoidance.
pub fn velocity_thrust(velocity: DVec3, desired: DVec3, l: &FlightLimits) -> DVec3 {
    let v = desired;
    let mut a = (v - velocity) * l.velocity_gain;
    let n = a.length();
    if n > l.accel_mps2 {
        a *= l.accel_mps2 / n;
    }
    (a + DVec3::new(0.0, 0.0, l.gravity_mps2)) * l.mass_kg
}

#[cfg(test)]
mod tests {
    use super::*;

    fn limits() -> FlightLimits {
        FlightLimits {
            speed_mps: 10.0,
            climb_mps: 2.0,
            accel_mps2: 5.0,
            position_gain: 0.5,
            velocity_gain: 3.0,
            mass_kg: 2.0,
            gravity_mps2: 9.81,
        }
    }

    #[test]
    fn hover_at_the_setpoint_is_weight() {
        let p = DVec3::new(1.0, 2.0, 3.0);
        let f = thrust(p, DVec3::ZERO, p, &limits());
        assert_eq!(f, DVec3::new(0.0, 0.0, 2.0 * 9.81));
    }

    #[test]
    fn far_setpoints_saturate_speed_climb_and_acceleration() {
        // 100 m east, 100 m up: v* = (10, 0, 2) after the limits; a = 3·v* = (30, 0, 6) is cut
        // to length 5: (4.903…, 0, 0.9806…); F = 2·(a + g ẑ).
        let f = thrust(
            DVec3::ZERO,
            DVec3::ZERO,
            DVec3::new(100.0, 0.0, 100.0),
            &limits(),
        );
        let a = DVec3::new(30.0, 0.0, 6.0).normalize() * 5.0;
        assert!((f - (a + DVec3::new(0.0, 0.0, 9.81)) * 2.0).length() < 1e-12);
    }

    #[test]
    fn an_overflowing_gain_gives_a_non_finite_force() {
        let l = FlightLimits {
            velocity_gain: f64::MAX,
            ..limits()
        };
        let f = thrust(DVec3::ZERO, DVec3::new(-9.0, 0.0, 0.0), DVec3::X * 50.0, &l);
        assert!(!f.is_finite());
    }
}
