//! The quadrotor's cascaded controller, after PX4's multicopter controller (and gym-pybullet-
//! drones' DSLPIDControl): velocity command → velocity PI → acceleration (limited; tilt and total
//! thrust limits) → thrust vector + yaw → desired attitude → attitude P (tilt first, yaw blended
//! in, as PX4's `AttitudeControl`) → body-rate command (limited) → rate PI → torques → X mixer
//! (roll/pitch first, then collective, yaw last) → four rotor thrusts, and the motors'
//! first-order lag.
//!
//! Rates: [`QuadController::update_velocity`] is meant to run at `physics.control_hz` (the
//! position/velocity loop of an autopilot) and [`QuadController::update_attitude`] every physics
//! step: the cf2x's inertia is so small (1.4e-5 kg·m²) that an attitude loop held for 4 steps of
//! 1/240 s is not stable at useful gains. Pure: plain data in, plain data out; f64 throughout.

use glam::{DMat3, DQuat, DVec2, DVec3};

use super::airframe::Airframe;

/// Azimuth sign pattern of the mixer: the rotor k's x·√2/arm, y·√2/arm and drag-torque sign.
const ROTOR_SX: [f64; 4] = [1.0, -1.0, -1.0, 1.0];
const ROTOR_SY: [f64; 4] = [1.0, 1.0, -1.0, -1.0];
const ROTOR_SPIN: [f64; 4] = [1.0, -1.0, 1.0, -1.0];

/// The rigid-body state the controller reads.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct QuadState {
    /// Position of the centre of mass, world frame, metres.
    pub position: DVec3,
    /// Velocity, world frame, m/s.
    pub velocity: DVec3,
    /// Attitude, `world_from_body`.
    pub attitude: DQuat,
    /// Angular velocity, world frame, rad/s.
    pub angular_velocity: DVec3,
}

/// What the controller asks of the four rotors.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RotorCommand {
    /// Commanded thrust of rotor k, newtons, in `[0, max_thrust_per_rotor_n]`.
    pub thrusts_n: [f64; 4],
    /// The rotors could not give what was asked: a rotor was clipped at 0 or at its maximum
    /// (roll and pitch, collective or yaw cut back to fit), or the velocity loop's thrust vector
    /// was cut to the rotors' total thrust. The velocity loop's own acceleration and tilt
    /// limits are not saturation.
    pub saturated: bool,
}

/// Body-frame position of rotor k of `airframe` (x forward, y left, z up), metres: azimuth
/// 45° + 90°·k at the arm's length.
pub fn rotor_position_m(airframe: &Airframe, k: usize) -> DVec3 {
    let a = airframe.arm_m * std::f64::consts::FRAC_1_SQRT_2;
    DVec3::new(a * ROTOR_SX[k], a * ROTOR_SY[k], 0.0)
}

/// Sign of rotor k's drag torque on the body about body +z: `(−1)^k`.
pub fn rotor_spin(k: usize) -> f64 {
    ROTOR_SPIN[k]
}

/// Tilt of the body's z axis from the world's vertical, radians.
pub fn tilt_rad(attitude: DQuat) -> f64 {
    (attitude * DVec3::Z).z.clamp(-1.0, 1.0).acos()
}

/// Yaw of the body's x axis about the world's z axis, radians in (−π, π].
pub fn yaw_rad(attitude: DQuat) -> f64 {
    let x = attitude * DVec3::X;
    x.y.atan2(x.x)
}

/// The rotors' thrusts one physics step of `dt_s` later: each follows its command with the
/// first-order lag `tau_s`, integrated exactly for a command held over the step
/// (`f ← c + (f − c)·e^(−dt/τ)`); with `tau_s = 0` the command applies at once.
pub fn motor_step(actual_n: [f64; 4], command_n: [f64; 4], tau_s: f64, dt_s: f64) -> [f64; 4] {
    motor_step_keeping(actual_n, command_n, motor_keep(tau_s, dt_s))
}

/// The share of the gap to its command a rotor keeps over one step, `e^(−dt/τ)` (`None`
/// without a lag): computed once per airframe, it is all [`motor_step_keeping`] needs.
pub fn motor_keep(tau_s: f64, dt_s: f64) -> Option<f64> {
    (tau_s > 0.0).then(|| (-dt_s / tau_s).exp())
}

/// [`motor_step`] with the lag's factor [`motor_keep`] already computed.
pub fn motor_step_keeping(actual_n: [f64; 4], command_n: [f64; 4], keep: Option<f64>) -> [f64; 4] {
    match keep {
        None => command_n,
        Some(keep) => std::array::from_fn(|k| command_n[k] + (actual_n[k] - command_n[k]) * keep),
    }
}

/// X mixer: the four rotor thrusts that give `collective_n` newtons along body z and
/// `torque_nm` (body frame, N·m), clipped to `[0, max_thrust_per_rotor_n]` with PX4's
/// priorities: roll and pitch are scaled down only when their spread alone exceeds the rotor
/// range, the collective is then shifted to fit them, and yaw is cut to what is left.
pub fn mix(airframe: &Airframe, collective_n: f64, torque_nm: DVec3) -> RotorCommand {
    let fmax = airframe.max_thrust_per_rotor_n;
    let a = airframe.arm_m * std::f64::consts::FRAC_1_SQRT_2;
    let km = airframe.yaw_torque_per_thrust_m;
    // τx = a Σ sy_k f_k, τy = −a Σ sx_k f_k, τz = km Σ spin_k f_k, F = Σ f_k; the sign vectors
    // are orthogonal with squared norm 4, so the inverse is a quarter of the transpose.
    let mut rp: [f64; 4] = std::array::from_fn(|k| {
        (torque_nm.x * ROTOR_SY[k] - torque_nm.y * ROTOR_SX[k]) / (4.0 * a)
    });
    let yaw: [f64; 4] = std::array::from_fn(|k| torque_nm.z * ROTOR_SPIN[k] / (4.0 * km));
    let mut saturated = false;
    let spread = |v: &[f64; 4]| {
        v.iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &x| {
                (lo.min(x), hi.max(x))
            })
    };
    let (mut lo, mut hi) = spread(&rp);
    if hi - lo > fmax {
        let s = fmax / (hi - lo);
        rp.iter_mut().for_each(|x| *x *= s);
        (lo, hi) = spread(&rp);
        saturated = true;
    }
    let c = collective_n / 4.0;
    let c_fit = c.min(fmax - hi).max(-lo);
    saturated |= c_fit != c;
    let u: [f64; 4] = std::array::from_fn(|k| c_fit + rp[k]);
    let mut s = 1.0f64;
    for k in 0..4 {
        if yaw[k] > 0.0 {
            s = s.min(((fmax - u[k]) / yaw[k]).max(0.0));
        } else if yaw[k] < 0.0 {
            s = s.min((u[k] / -yaw[k]).max(0.0));
        }
    }
    saturated |= s < 1.0;
    RotorCommand {
        thrusts_n: std::array::from_fn(|k| (u[k] + s * yaw[k]).clamp(0.0, fmax)),
        saturated,
    }
}

/// The controller's memory: integrators and the setpoints the velocity loop hands the attitude
/// loop.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct QuadController {
    velocity_integral: DVec3,
    pub(super) rate_integral: DVec3,
    pub(super) thrust_sp_n: DVec3,
    yaw_sp_rad: f64,
    /// `(cos, sin, 0)` of `yaw_sp_rad`, set with it by the velocity loop.
    pub(super) yaw_sp_dir: DVec3,
    limited: bool,
    pub(super) thrust_saturated: bool,
    pub(super) mixer_saturated: bool,
}

/// Bound on each rate integrator, rad (the integrated rate error).
pub(super) const RATE_INTEGRAL_LIMIT: f64 = 0.3;

impl QuadController {
    /// A controller at rest: integrators empty, thrust setpoint the hover thrust at gravity
    /// `gravity_mps2`, yaw 0.
    pub fn new(airframe: &Airframe, gravity_mps2: f64) -> QuadController {
        QuadController {
            velocity_integral: DVec3::ZERO,
            rate_integral: DVec3::ZERO,
            thrust_sp_n: DVec3::new(0.0, 0.0, airframe.mass_kg * gravity_mps2),
            yaw_sp_rad: 0.0,
            yaw_sp_dir: DVec3::X,
            limited: false,
            thrust_saturated: false,
            mixer_saturated: false,
        }
    }

    /// The thrust vector the velocity loop asks for, world frame, newtons.
    pub fn thrust_setpoint_n(&self) -> DVec3 {
        self.thrust_sp_n
    }

    /// The velocity loop (run at `physics.control_hz`, `dt_s` = its period): PI on the velocity
    /// error with a drag feed-forward, acceleration limited to `gains.max_accel_mps2`, thrust
    /// vector `m (a + g ẑ)` with its vertical part in [0.1 m g, 4 f_max] and its horizontal part
    /// within the tilt limit and the rotors' total (vertical first, as PX4). The integrators stop
    /// while the output is limited (conditional integration).
    pub fn update_velocity(
        &mut self,
        airframe: &Airframe,
        state: &QuadState,
        velocity_cmd: DVec3,
        yaw_cmd_rad: f64,
        dt_s: f64,
        gravity_mps2: f64,
    ) {
        let g = &airframe.gains;
        let m = airframe.mass_kg;
        let err = velocity_cmd - state.velocity;
        if !(self.limited || self.mixer_saturated) {
            self.velocity_integral += err * dt_s;
        }
        let [cxy, cz] = airframe.linear_drag_n_per_mps;
        let kp = DVec3::new(g.velocity_p[0], g.velocity_p[0], g.velocity_p[1]);
        let ki = DVec3::new(g.velocity_i[0], g.velocity_i[0], g.velocity_i[1]);
        let drag_ff = DVec3::new(cxy, cxy, cz) * velocity_cmd / m;
        let mut a = kp * err + ki * self.velocity_integral + drag_ff;
        let mut limited = false;
        let axy = a.truncate();
        if axy.length() > g.max_accel_mps2[0] {
            let s = g.max_accel_mps2[0] / axy.length();
            a.x *= s;
            a.y *= s;
            limited = true;
        }
        if a.z.abs() > g.max_accel_mps2[1] {
            a.z = a.z.clamp(-g.max_accel_mps2[1], g.max_accel_mps2[1]);
            limited = true;
        }
        let total_max = 4.0 * airframe.max_thrust_per_rotor_n;
        let tz_want = m * (a.z + gravity_mps2);
        let tz = tz_want.clamp(0.1 * m * gravity_mps2, total_max);
        limited |= tz != tz_want;
        let mut saturated = tz_want > total_max;
        let txy_want = DVec2::new(a.x, a.y) * m;
        let txy_tilt = tz * airframe.max_tilt_deg.to_radians().tan();
        let txy_total = (total_max * total_max - tz * tz).max(0.0).sqrt();
        let txy_max = txy_tilt.min(txy_total);
        let txy = if txy_want.length() > txy_max {
            limited = true;
            saturated |= txy_total < txy_tilt;
            txy_want * (txy_max / txy_want.length())
        } else {
            txy_want
        };
        self.thrust_sp_n = DVec3::new(txy.x, txy.y, tz);
        if yaw_cmd_rad != self.yaw_sp_rad {
            self.yaw_sp_rad = yaw_cmd_rad;
            self.yaw_sp_dir = DVec3::new(yaw_cmd_rad.cos(), yaw_cmd_rad.sin(), 0.0);
        }
        self.limited = limited;
        self.thrust_saturated = saturated;
    }

    /// The attitude and rate loops and the mixer (run every physics step of `dt_s`): desired
    /// attitude from the thrust setpoint and yaw; tilt error corrected first and yaw blended in
    /// with weight `attitude_p[2] / attitude_p[0]` (PX4); body-rate command `2 k ⊙ q_e.xyz`
    /// clamped to `max_rate_radps`; angular acceleration `k_p ⊙ (ω* − ω) + k_i ⊙ ∫`, torque
    /// `J α + ω × J ω`; collective = thrust setpoint projected on the body z axis.
    pub fn update_attitude(
        &mut self,
        airframe: &Airframe,
        state: &QuadState,
        dt_s: f64,
    ) -> RotorCommand {
        let g = &airframe.gains;
        let q = state.attitude.normalize();
        let t = self.thrust_sp_n;
        let z_d = t.normalize_or(DVec3::Z);
        let x_c = self.yaw_sp_dir;
        let y_d = z_d.cross(x_c).normalize_or(DVec3::Y);
        let x_d = y_d.cross(z_d);
        let q_d = DQuat::from_mat3(&DMat3::from_cols(x_d, y_d, z_d)).normalize();
        // Reduced attitude: the shortest rotation taking the body z axis to z_d.
        let e_z = q * DVec3::Z;
        let q_red = (DQuat::from_rotation_arc(e_z, z_d) * q).normalize();
        let mut q_mix = q_red.conjugate() * q_d;
        if q_mix.w < 0.0 {
            q_mix = -q_mix;
        }
        let yaw_w = (g.attitude_p[2] / g.attitude_p[0]).clamp(0.0, 1.0);
        let half = yaw_w * q_mix.z.clamp(-1.0, 1.0).atan2(q_mix.w.clamp(-1.0, 1.0));
        let q_sp = q_red * DQuat::from_xyzw(0.0, 0.0, half.sin(), half.cos());
        let mut q_e = q.conjugate() * q_sp;
        if q_e.w < 0.0 {
            q_e = -q_e;
        }
        let kp_att = DVec3::from(g.attitude_p);
        let [rxy, rz] = g.max_rate_radps;
        let rate_lim = DVec3::new(rxy, rxy, rz);
        let rate_cmd = (2.0 * kp_att * DVec3::new(q_e.x, q_e.y, q_e.z)).clamp(-rate_lim, rate_lim);
        let w_b = q.conjugate() * state.angular_velocity;
        let err = rate_cmd - w_b;
        if !self.mixer_saturated {
            let lim = DVec3::splat(RATE_INTEGRAL_LIMIT);
            self.rate_integral = (self.rate_integral + err * dt_s).clamp(-lim, lim);
        }
        let alpha = DVec3::from(g.rate_p) * err + DVec3::from(g.rate_i) * self.rate_integral;
        let j = DVec3::from(airframe.inertia_kgm2);
        let torque = j * alpha + w_b.cross(j * w_b);
        let collective = t.dot(e_z).max(0.0);
        let mut cmd = mix(airframe, collective, torque);
        self.mixer_saturated = cmd.saturated;
        cmd.saturated |= self.thrust_saturated;
        cmd
    }

    /// Both loops in one call (velocity loop and attitude loop at the same `dt_s`).
    #[allow(clippy::too_many_arguments)]
    pub fn update(
        &mut self,
        airframe: &Airframe,
        state: &QuadState,
        velocity_cmd: DVec3,
        yaw_cmd_rad: f64,
        dt_s: f64,
        gravity_mps2: f64,
    ) -> RotorCommand {
        self.update_velocity(
            airframe,
            state,
            velocity_cmd,
            yaw_cmd_rad,
            dt_s,
            gravity_mps2,
        );
        self.update_attitude(airframe, state, dt_s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_mixer_inverts_the_rotor_geometry() {
        let af = Airframe::f450();
        let cmd = mix(&af, 16.0, DVec3::new(0.3, -0.2, 0.05));
        assert!(!cmd.saturated);
        // Forward map: τ = Σ r_k × (0, 0, f_k) + spin_k km f_k ẑ.
        let mut tau = DVec3::ZERO;
        let mut f = 0.0;
        for k in 0..4 {
            let t = cmd.thrusts_n[k];
            tau += rotor_position_m(&af, k).cross(DVec3::Z * t)
                + DVec3::Z * rotor_spin(k) * af.yaw_torque_per_thrust_m * t;
            f += t;
        }
        assert!((f - 16.0).abs() < 1e-12);
        assert!(
            (tau - DVec3::new(0.3, -0.2, 0.05)).length() < 1e-12,
            "{tau}"
        );
    }

    #[test]
    fn the_mixer_gives_up_yaw_before_roll_and_collective() {
        let af = Airframe::f450();
        // Hover collective with a yaw torque far past what the rotors can give.
        let cmd = mix(&af, 14.7, DVec3::new(0.2, 0.0, 10.0));
        assert!(cmd.saturated);
        let sum: f64 = cmd.thrusts_n.iter().sum();
        assert!((sum - 14.7).abs() < 1e-9, "collective kept: {sum}");
        let a = af.arm_m * std::f64::consts::FRAC_1_SQRT_2;
        let t = cmd.thrusts_n;
        let tau_x = a * (t[0] + t[1] - t[2] - t[3]);
        assert!((tau_x - 0.2).abs() < 1e-9, "roll kept: {tau_x}");
        assert!(t
            .iter()
            .all(|&x| (0.0..=af.max_thrust_per_rotor_n).contains(&x)));
    }

    #[test]
    fn motors_lag_exactly() {
        // τ = 0.0125 s, dt = 1/240: one step keeps e^(−0.3333) = 0.716531 of the gap.
        let f = motor_step([0.0; 4], [1.0; 4], 0.0125, 1.0 / 240.0);
        assert!((f[0] - (1.0 - (-1.0f64 / 3.0).exp())).abs() < 1e-15);
        assert_eq!(motor_step([0.0; 4], [2.0; 4], 0.0, 0.1), [2.0; 4]);
    }

    #[test]
    fn level_hover_commands_equal_rotors() {
        let af = Airframe::cf2x();
        let mut c = QuadController::new(&af, 9.81);
        let s = QuadState {
            position: DVec3::new(0.0, 0.0, 10.0),
            velocity: DVec3::ZERO,
            attitude: DQuat::IDENTITY,
            angular_velocity: DVec3::ZERO,
        };
        let cmd = c.update(&af, &s, DVec3::ZERO, 0.0, 1.0 / 240.0, 9.81);
        let h = af.hover_thrust_per_rotor_n(9.81);
        assert!(
            cmd.thrusts_n.iter().all(|&f| (f - h).abs() < 1e-12),
            "{cmd:?}"
        );
        assert!(!cmd.saturated);
    }
}
