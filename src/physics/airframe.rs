//! Airframe constants of a quadrotor in X configuration (SI units) and the gains of its cascaded
//! controller, with the two airframes covey ships (`cf2x`, `f450`) and their sources.
//! Plain data: no Rapier, nothing above the physics layer.

use serde::{Deserialize, Serialize};

/// Gains and limits of the cascaded controller of [`crate::physics::QuadController`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct QuadGains {
    /// Velocity loop, proportional: commanded acceleration per m/s of error [xy, z], 1/s.
    pub velocity_p: [f64; 2],
    /// Velocity loop, integral: acceleration per m of integrated error [xy, z], 1/s².
    pub velocity_i: [f64; 2],
    /// Largest acceleration the velocity loop may command [xy, z], m/s².
    pub max_accel_mps2: [f64; 2],
    /// Attitude loop, proportional: body rate per rad of attitude error [roll, pitch, yaw], 1/s.
    pub attitude_p: [f64; 3],
    /// Largest commanded body rate [roll/pitch, yaw], rad/s.
    pub max_rate_radps: [f64; 2],
    /// Rate loop, proportional: angular acceleration per rad/s of rate error
    /// [roll, pitch, yaw], 1/s (the torque is this × the principal inertia).
    pub rate_p: [f64; 3],
    /// Rate loop, integral: angular acceleration per rad of integrated rate error
    /// [roll, pitch, yaw], 1/s².
    pub rate_i: [f64; 3],
}

/// A quadrotor in X configuration, body frame x forward, y left, z up; rotor k (0..4) sits at
/// azimuth 45° + 90°·k and spins so that its drag torque on the body about +z is
/// `(−1)^k · yaw_torque_per_thrust_m · thrust`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Airframe {
    /// Total mass, kg.
    pub mass_kg: f64,
    /// Principal moments of inertia [ixx, iyy, izz] about the centre of mass, kg·m².
    pub inertia_kgm2: [f64; 3],
    /// Distance from the centre to each rotor axis, metres.
    pub arm_m: f64,
    /// Rotor (propeller) radius, metres.
    pub rotor_radius_m: f64,
    /// Half extents of the central box collider [x, y, z], metres.
    pub body_half_extents_m: [f64; 3],
    /// Largest thrust one rotor gives, newtons.
    pub max_thrust_per_rotor_n: f64,
    /// Rotor drag torque per newton of thrust (km / kf), metres.
    pub yaw_torque_per_thrust_m: f64,
    /// First-order lag of a rotor's thrust behind its command, seconds (0: no lag).
    pub motor_time_constant_s: f64,
    /// Linear drag per axis [xy, z]: force = −c · v, N per m/s.
    pub linear_drag_n_per_mps: [f64; 2],
    /// Horizontal speed limit of the position loop, m/s.
    pub max_speed_mps: f64,
    /// Climb and descent limit of the position loop, m/s.
    pub max_climb_mps: f64,
    /// Largest tilt of the thrust axis from the vertical the controller commands, degrees.
    pub max_tilt_deg: f64,
    /// The controller's gains.
    pub gains: QuadGains,
}

impl Airframe {
    /// The speed a UAV of this airframe flies when `asked_mps` is asked: no faster than the
    /// airframe can (the scenario builder plans with it, the collision study's legend says it).
    pub fn flown_speed_mps(&self, asked_mps: f64) -> f64 {
        asked_mps.min(self.max_speed_mps)
    }

    /// Bitcraze Crazyflie 2.x as modelled by gym-pybullet-drones (utiasDSL,
    /// `gym_pybullet_drones/assets/cf2x.urdf`, `BaseAviary.py`, snapshot 90b178a; see
    /// `AIRFRAMES.md`): m = 0.027 kg, J = diag(1.4e-5, 1.4e-5, 2.17e-5) kg·m², arm 0.0397 m,
    /// propeller radius 0.0231348 m, thrust-to-weight 2.25, kf = 3.16e-10 N/RPM²,
    /// km = 7.94e-12 N·m/RPM², max speed 30 km/h.
    ///
    /// Derived: max thrust per rotor = 2.25 · m · 9.8 / 4 = 0.148838 N (g = 9.8 as
    /// gym-pybullet-drones takes it); km / kf = 0.0251266 m; no motor lag (BaseAviary applies the
    /// RPM at once). Drag: gym-pybullet-drones' drag is `−k · Σ ω_rotor · v` with k = 9.1785e-7
    /// (xy), 10.311e-7 (z) and ω in rad/s; at hover RPM √(m·9.8 / (4 kf)) = 14 469 rev/min,
    /// Σ ω = 4 · 1 515.1 rad/s, giving 5.563e-3 (xy) and 6.249e-3 (z) N per m/s, applied here in the
    /// world frame. Central box: 20 × 20 × 25 mm (half 0.01, 0.01, 0.0125; the URDF's collision
    /// cylinder is 25 mm tall). Max tilt 45° and climb 2 m/s are covey's choices. Gains: tuned
    /// here (the DSLPIDControl gains are in PWM units of a different loop structure).
    pub fn cf2x() -> Airframe {
        Airframe {
            mass_kg: 0.027,
            inertia_kgm2: [1.4e-5, 1.4e-5, 2.17e-5],
            arm_m: 0.0397,
            rotor_radius_m: 0.0231348,
            body_half_extents_m: [0.01, 0.01, 0.0125],
            max_thrust_per_rotor_n: 2.25 * 0.027 * 9.8 / 4.0,
            yaw_torque_per_thrust_m: 7.94e-12 / 3.16e-10,
            motor_time_constant_s: 0.0,
            linear_drag_n_per_mps: [5.563e-3, 6.249e-3],
            max_speed_mps: 30.0 / 3.6,
            max_climb_mps: 2.0,
            max_tilt_deg: 45.0,
            gains: QuadGains {
                velocity_p: [2.0, 3.0],
                velocity_i: [0.4, 1.0],
                max_accel_mps2: [9.0, 5.0],
                attitude_p: [10.0, 10.0, 4.0],
                max_rate_radps: [10.0, 3.0],
                rate_p: [60.0, 60.0, 20.0],
                rate_i: [20.0, 20.0, 5.0],
            },
        }
    }

    /// A 1.5 kg, 450 mm-class quadrotor: the 3DR Iris of PX4's Gazebo-classic SITL,
    /// `PX4/PX4-SITL_gazebo-classic`, `models/iris/iris.sdf.jinja` (commit 032df71):
    /// base_link mass 1.5 kg, inertia ixx = iyy = 0.029125, izz = 0.055225 kg·m²; rotors at
    /// (±0.13, ±0.22 / ±0.20, 0.023) m, collision cylinders r = 0.128 m; `motorConstant`
    /// kf = 5.84e-6 N/(rad/s)², `momentConstant` 0.06 m, `maxRotVelocity` 1100 rad/s,
    /// `timeConstantUp` 0.0125 s (`timeConstantDown` 0.025 s), `rotorDragCoefficient`
    /// 1.75e-4 N/(m/s)/(rad/s); base collision box 0.47 × 0.47 × 0.11 m.
    ///
    /// Derived: mass 1.5 kg (the four 5 g rotors and the 15 g IMU link left out); arm = mean of
    /// √(0.13² + 0.22²) = 0.2555 and √(0.13² + 0.20²) = 0.2385 → 0.247 m, on the symmetric X;
    /// max thrust per rotor = kf · 1100² = 7.0664 N (thrust-to-weight 1.92); yaw torque per
    /// thrust = momentConstant = 0.06 m; motor lag = timeConstantUp 0.0125 s (one constant for
    /// both directions); drag xy = 4 · 1.75e-4 · ω_hover with ω_hover = √(m g / (4 kf)) = 793.6
    /// rad/s → 0.5555 N per m/s (the plugin's drag acts across the rotor axis only; z: the same
    /// value, covey's choice); central box 0.2 × 0.2 × 0.11 m (the SDF's box spans the arms,
    /// which the rotor discs stand for here). Max speed 12 m/s and max tilt 45° are PX4's
    /// `MPC_XY_VEL_MAX` and `MPC_TILTMAX_AIR` defaults; climb 3 m/s is `MPC_Z_VEL_MAX_UP`.
    /// Gains: tuned here.
    pub fn f450() -> Airframe {
        let kf: f64 = 5.84e-6;
        let mass_kg = 1.5;
        let w_hover = (mass_kg * 9.81 / (4.0 * kf)).sqrt();
        let drag = 4.0 * 1.75e-4 * w_hover;
        Airframe {
            mass_kg,
            inertia_kgm2: [0.029125, 0.029125, 0.055225],
            arm_m: 0.247,
            rotor_radius_m: 0.128,
            body_half_extents_m: [0.1, 0.1, 0.055],
            max_thrust_per_rotor_n: kf * 1100.0 * 1100.0,
            yaw_torque_per_thrust_m: 0.06,
            motor_time_constant_s: 0.0125,
            linear_drag_n_per_mps: [drag, drag],
            max_speed_mps: 12.0,
            max_climb_mps: 3.0,
            max_tilt_deg: 45.0,
            gains: QuadGains {
                velocity_p: [1.8, 3.0],
                velocity_i: [0.3, 1.0],
                max_accel_mps2: [8.0, 4.0],
                attitude_p: [6.5, 6.5, 2.8],
                max_rate_radps: [3.8, 1.6],
                rate_p: [25.0, 25.0, 10.0],
                rate_i: [10.0, 10.0, 2.0],
            },
        }
    }

    /// Radius of the ball about the centre that encloses the rotors: arm + rotor radius, metres.
    pub fn span_radius_m(&self) -> f64 {
        self.arm_m + self.rotor_radius_m
    }

    /// Thrust per rotor that holds the airframe level against gravity `gravity_mps2`, newtons.
    pub fn hover_thrust_per_rotor_n(&self, gravity_mps2: f64) -> f64 {
        self.mass_kg * gravity_mps2 / 4.0
    }

    /// Every out-of-range field as `(key, expected)`, in declaration order; thrust-to-weight is
    /// checked at gravity `gravity_mps2`.
    pub fn check(&self, gravity_mps2: f64) -> Vec<(&'static str, &'static str)> {
        // Physical bounds (issue 28, case 7): within orders of magnitude of real airframes,
        // from a 1 g nano quadrotor to a 1 t heavy lifter, so that no constant passes the check
        // and then freezes or kills the fleet (an inertia of 1e-30 hovered in place, a mass of
        // 1e300 was disabled by faults at the first step). docs/scenarios.md's limits table states them.
        let mut errs = Vec::new();
        let within = |x: f64, lo: f64, hi: f64| x.is_finite() && x >= lo && x <= hi;
        let above = |x: f64, hi: f64| x.is_finite() && x > 0.0 && x <= hi;
        if !within(self.mass_kg, 1e-3, 1e3) {
            errs.push(("mass_kg", "a mass in [0.001, 1000] kg"));
        }
        if !self.inertia_kgm2.iter().all(|&x| within(x, 1e-8, 1e3)) {
            errs.push(("inertia_kgm2", "three moments in [1e-8, 1000] kg·m²"));
        }
        if !within(self.arm_m, 0.01, 10.0) {
            errs.push(("arm_m", "a length in [0.01, 10] m"));
        }
        if !(within(self.rotor_radius_m, 1e-3, 5.0) && self.rotor_radius_m < self.arm_m * 2.0) {
            errs.push((
                "rotor_radius_m",
                "a radius in [0.001, 5] m and under 2 · arm_m",
            ));
        }
        if !self
            .body_half_extents_m
            .iter()
            .all(|&x| within(x, 1e-3, 10.0))
        {
            errs.push(("body_half_extents_m", "three half extents in [0.001, 10] m"));
        }
        let weight_n = self.mass_kg * gravity_mps2;
        let thrust_to_weight = 4.0 * self.max_thrust_per_rotor_n / weight_n;
        if !(self.max_thrust_per_rotor_n.is_finite()
            && self.max_thrust_per_rotor_n > 0.0
            && (thrust_to_weight > 1.0 || weight_n == 0.0)
            && (thrust_to_weight <= 20.0 || weight_n == 0.0))
        {
            errs.push((
                "max_thrust_per_rotor_n",
                "a thrust > 0 whose four-rotor total exceeds the weight, at most 20 times it",
            ));
        }
        if !above(self.yaw_torque_per_thrust_m, 1.0) {
            errs.push(("yaw_torque_per_thrust_m", "a number in (0, 1] m"));
        }
        if !within(self.motor_time_constant_s, 0.0, 1.0) {
            errs.push(("motor_time_constant_s", "a time in [0, 1] s"));
        }
        if !self
            .linear_drag_n_per_mps
            .iter()
            .all(|&x| within(x, 0.0, 100.0))
        {
            errs.push(("linear_drag_n_per_mps", "two numbers in [0, 100] N/(m/s)"));
        }
        if !above(self.max_speed_mps, 100.0) {
            errs.push(("max_speed_mps", "a speed in (0, 100] m/s"));
        }
        if !above(self.max_climb_mps, 50.0) {
            errs.push(("max_climb_mps", "a speed in (0, 50] m/s"));
        }
        if !(above(self.max_tilt_deg, 80.0) && self.max_tilt_deg < 80.0) {
            errs.push(("max_tilt_deg", "an angle in (0, 80) degrees"));
        }
        let g = &self.gains;
        let all = |xs: &[f64], hi: f64, zero: bool| {
            xs.iter()
                .all(|&x| x.is_finite() && x <= hi && (x > 0.0 || (zero && x == 0.0)))
        };
        if !(all(&g.velocity_p, 50.0, false)
            && all(&g.velocity_i, 50.0, true)
            && all(&g.max_accel_mps2, 100.0, false))
        {
            errs.push((
                "gains.velocity",
                "velocity_p in (0, 50], velocity_i in [0, 50], max_accel_mps2 in (0, 100]",
            ));
        }
        if !(all(&g.attitude_p, 100.0, false) && all(&g.max_rate_radps, 50.0, false)) {
            errs.push((
                "gains.attitude",
                "attitude_p in (0, 100], max_rate_radps in (0, 50]",
            ));
        }
        if !(all(&g.rate_p, 1000.0, false) && all(&g.rate_i, 1000.0, true)) {
            errs.push(("gains.rate", "rate_p in (0, 1000], rate_i in [0, 1000]"));
        }
        errs
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shipped_airframes_pass_their_checks_and_round_trip() {
        use crate::physics::AirframeName;
        for name in AirframeName::ALL {
            let a = name.airframe();
            assert_eq!(a.check(9.81), Vec::new(), "{name:?}");
            let text = toml::to_string(&a).expect("serialises");
            let back: Airframe = toml::from_str(&text).expect("parses");
            assert_eq!(back, a);
        }
        assert!(serde_json::from_str::<AirframeName>("\"x8\"").is_err());
    }

    #[test]
    fn derived_constants() {
        let cf = Airframe::cf2x();
        // 2.25 · 0.027 · 9.8 / 4 = 0.14883750 N; km/kf = 7.94e-12 / 3.16e-10 = 0.0251266 m.
        assert!((cf.max_thrust_per_rotor_n - 0.1488375).abs() < 1e-9);
        assert!((cf.yaw_torque_per_thrust_m - 0.0251266).abs() < 1e-6);
        assert!((cf.span_radius_m() - 0.0628348).abs() < 1e-12);
        let f = Airframe::f450();
        // 5.84e-6 · 1100² = 7.0664 N; hover 1.5 · 9.81 / 4 = 3.67875 N.
        assert!((f.max_thrust_per_rotor_n - 7.0664).abs() < 1e-9);
        assert!((f.hover_thrust_per_rotor_n(9.81) - 3.67875).abs() < 1e-12);
        assert!((f.linear_drag_n_per_mps[0] - 0.5555).abs() < 1e-3);
    }

    #[test]
    fn a_weak_airframe_is_caught() {
        let a = Airframe {
            max_thrust_per_rotor_n: 0.05,
            max_tilt_deg: 90.0,
            ..Airframe::cf2x()
        };
        let keys: Vec<_> = a.check(9.81).into_iter().map(|e| e.0).collect();
        assert_eq!(keys, ["max_thrust_per_rotor_n", "max_tilt_deg"]);
    }
}
