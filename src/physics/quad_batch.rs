//! The quadrotor attitude and rate loops four UAVs at a time (issue 34): the state of four
//! controllers gathered into `wide::f64x4` lanes, one lane per UAV (structure of arrays within
//! the batch), the loops' arithmetic done once for the four, the mixer per lane.
//!
//! Bit for bit what [`QuadController::update_attitude`] gives each UAV alone (tested on random
//! states): every operation is the scalar code's, in its order (glam's own formulas for the
//! quaternion products, rotations, `from_rotation_axes`, `from_rotation_arc`, `normalize`,
//! `normalize_or`, comparisons and selections for its `min`/`max`/`clamp`, no fused
//! multiply-add), IEEE addition, multiplication, division and square root being exact in SIMD
//! lanes as in scalar registers. The transcendental `atan2`, `sin` and `cos` are called per lane
//! (the SIMD approximations would not be the same bits), and so is the mixer, whose branches
//! differ per lane. A batch in which some UAV is upside down (glam's 180° branch of
//! `from_rotation_arc`) falls back to the scalar loop for its four.

use glam::{DQuat, DVec3};
use wide::f64x4;

use super::airframe::Airframe;
use super::quadrotor::{mix, QuadController, QuadState, RotorCommand, RATE_INTEGRAL_LIMIT};

type F = f64x4;

#[derive(Clone, Copy)]
struct V3 {
    x: F,
    y: F,
    z: F,
}

#[derive(Clone, Copy)]
struct Q {
    x: F,
    y: F,
    z: F,
    w: F,
}

fn lanes<T>(f: impl Fn(usize) -> T) -> [T; 4] {
    std::array::from_fn(f)
}

fn v3(v: [DVec3; 4]) -> V3 {
    V3 {
        x: F::new(lanes(|k| v[k].x)),
        y: F::new(lanes(|k| v[k].y)),
        z: F::new(lanes(|k| v[k].z)),
    }
}

fn q4(q: [DQuat; 4]) -> Q {
    Q {
        x: F::new(lanes(|k| q[k].x)),
        y: F::new(lanes(|k| q[k].y)),
        z: F::new(lanes(|k| q[k].z)),
        w: F::new(lanes(|k| q[k].w)),
    }
}

impl V3 {
    fn splat(v: DVec3) -> V3 {
        V3 {
            x: F::splat(v.x),
            y: F::splat(v.y),
            z: F::splat(v.z),
        }
    }
    fn dot(self, r: V3) -> F {
        (self.x * r.x) + (self.y * r.y) + (self.z * r.z)
    }
    fn cross(self, r: V3) -> V3 {
        V3 {
            x: self.y * r.z - r.y * self.z,
            y: self.z * r.x - r.z * self.x,
            z: self.x * r.y - r.x * self.y,
        }
    }
    fn scale(self, s: F) -> V3 {
        V3 {
            x: self.x * s,
            y: self.y * s,
            z: self.z * s,
        }
    }
    fn mul(self, r: V3) -> V3 {
        V3 {
            x: self.x * r.x,
            y: self.y * r.y,
            z: self.z * r.z,
        }
    }
    fn add(self, r: V3) -> V3 {
        V3 {
            x: self.x + r.x,
            y: self.y + r.y,
            z: self.z + r.z,
        }
    }
    fn sub(self, r: V3) -> V3 {
        V3 {
            x: self.x - r.x,
            y: self.y - r.y,
            z: self.z - r.z,
        }
    }
    fn neg(self) -> V3 {
        V3 {
            x: -self.x,
            y: -self.y,
            z: -self.z,
        }
    }
    /// glam's `normalize_or`: `self · (1 / |self|)` where that reciprocal is finite and > 0.
    fn normalize_or(self, fallback: DVec3) -> V3 {
        let rcp = F::splat(1.0) / self.dot(self).sqrt();
        let ok = rcp.simd_gt(F::splat(0.0)) & rcp.simd_lt(F::splat(f64::INFINITY));
        let n = self.scale(rcp);
        let f = V3::splat(fallback);
        V3 {
            x: ok.select(n.x, f.x),
            y: ok.select(n.y, f.y),
            z: ok.select(n.z, f.z),
        }
    }
    /// glam's `clamp`: `self.max(lo).min(hi)`, each a compare and select.
    fn clamp(self, lo: V3, hi: V3) -> V3 {
        let c = |x: F, lo: F, hi: F| {
            let m = x.simd_gt(lo).select(x, lo);
            m.simd_lt(hi).select(m, hi)
        };
        V3 {
            x: c(self.x, lo.x, hi.x),
            y: c(self.y, lo.y, hi.y),
            z: c(self.z, lo.z, hi.z),
        }
    }
    fn lane(self, k: usize) -> DVec3 {
        DVec3::new(
            self.x.to_array()[k],
            self.y.to_array()[k],
            self.z.to_array()[k],
        )
    }
}

impl Q {
    fn mul(self, r: Q) -> Q {
        let (x0, y0, z0, w0) = (self.x, self.y, self.z, self.w);
        let (x1, y1, z1, w1) = (r.x, r.y, r.z, r.w);
        Q {
            x: w0 * x1 + x0 * w1 + y0 * z1 - z0 * y1,
            y: w0 * y1 - x0 * z1 + y0 * w1 + z0 * x1,
            z: w0 * z1 + x0 * y1 - y0 * x1 + z0 * w1,
            w: w0 * w1 - x0 * x1 - y0 * y1 - z0 * z1,
        }
    }
    /// glam's `mul_vec3`.
    fn rotate(self, v: V3) -> V3 {
        let w = self.w;
        let b = V3 {
            x: self.x,
            y: self.y,
            z: self.z,
        };
        let b2 = b.dot(b);
        v.scale(w * w - b2)
            .add(b.scale(v.dot(b) * F::splat(2.0)))
            .add(b.cross(v).scale(w * F::splat(2.0)))
    }
    fn conjugate(self) -> Q {
        Q {
            x: -self.x,
            y: -self.y,
            z: -self.z,
            w: self.w,
        }
    }
    fn scale(self, s: F) -> Q {
        Q {
            x: self.x * s,
            y: self.y * s,
            z: self.z * s,
            w: self.w * s,
        }
    }
    /// glam's `normalize`: `self · (1 / |self|)`.
    fn normalize(self) -> Q {
        let d = (self.x * self.x) + (self.y * self.y) + (self.z * self.z) + (self.w * self.w);
        self.scale(F::splat(1.0) / d.sqrt())
    }
    /// `−self` (glam: `self · −1`) where `w < 0`.
    fn positive_w(self) -> Q {
        let neg = self.w.simd_lt(F::splat(0.0));
        let n = self.scale(F::splat(-1.0));
        Q {
            x: neg.select(n.x, self.x),
            y: neg.select(n.y, self.y),
            z: neg.select(n.z, self.z),
            w: neg.select(n.w, self.w),
        }
    }
    fn select(mask: F, a: Q, b: Q) -> Q {
        Q {
            x: mask.select(a.x, b.x),
            y: mask.select(a.y, b.y),
            z: mask.select(a.z, b.z),
            w: mask.select(a.w, b.w),
        }
    }
    /// glam's `from_rotation_axes` (DirectXMath's four branches, each lane its own).
    fn from_axes(xa: V3, ya: V3, za: V3) -> Q {
        let (m00, m01, m02) = (xa.x, xa.y, xa.z);
        let (m10, m11, m12) = (ya.x, ya.y, ya.z);
        let (m20, m21, m22) = (za.x, za.y, za.z);
        let (one, half, zero) = (F::splat(1.0), F::splat(0.5), F::splat(0.0));
        let dif10 = m11 - m00;
        let omm22 = one - m22;
        let four_xsq = omm22 - dif10;
        let inv4x = half / four_xsq.sqrt();
        let qx = Q {
            x: four_xsq * inv4x,
            y: (m01 + m10) * inv4x,
            z: (m02 + m20) * inv4x,
            w: (m12 - m21) * inv4x,
        };
        let four_ysq = omm22 + dif10;
        let inv4y = half / four_ysq.sqrt();
        let qy = Q {
            x: (m01 + m10) * inv4y,
            y: four_ysq * inv4y,
            z: (m12 + m21) * inv4y,
            w: (m20 - m02) * inv4y,
        };
        let sum10 = m11 + m00;
        let opm22 = one + m22;
        let four_zsq = opm22 - sum10;
        let inv4z = half / four_zsq.sqrt();
        let qz = Q {
            x: (m02 + m20) * inv4z,
            y: (m12 + m21) * inv4z,
            z: four_zsq * inv4z,
            w: (m01 - m10) * inv4z,
        };
        let four_wsq = opm22 + sum10;
        let inv4w = half / four_wsq.sqrt();
        let qw = Q {
            x: (m12 - m21) * inv4w,
            y: (m20 - m02) * inv4w,
            z: (m01 - m10) * inv4w,
            w: four_wsq * inv4w,
        };
        let low = Q::select(dif10.simd_le(zero), qx, qy);
        let high = Q::select(sum10.simd_le(zero), qz, qw);
        Q::select(m22.simd_le(zero), low, high)
    }
}

/// One UAV of a batch: its controller, airframe and state.
pub struct Lane<'a> {
    /// The controller, updated in place.
    pub ctrl: &'a mut QuadController,
    /// Its airframe.
    pub airframe: &'a Airframe,
    /// Its state now.
    pub state: QuadState,
}

/// [`QuadController::update_attitude`] for four UAVs at once, bit for bit.
pub fn update_attitude_x4(batch: [Lane<'_>; 4], dt_s: f64) -> [RotorCommand; 4] {
    let q = q4(lanes(|k| batch[k].state.attitude)).normalize();
    let t = v3(lanes(|k| batch[k].ctrl.thrust_sp_n));
    let z_d = t.normalize_or(DVec3::Z);
    let e_z = q.rotate(V3::splat(DVec3::Z));
    // from_rotation_arc(e_z, z_d): the 180° branch is left to the scalar loop.
    const ONE_MINUS_EPS: f64 = 1.0 - 2.0 * f64::EPSILON;
    let dot = e_z.dot(z_d);
    if dot.simd_lt(F::splat(-ONE_MINUS_EPS)).any() {
        return batch.map(|l| l.ctrl.update_attitude(l.airframe, &l.state, dt_s));
    }
    let c = e_z.cross(z_d);
    let arc = Q {
        x: c.x,
        y: c.y,
        z: c.z,
        w: F::splat(1.0) + dot,
    }
    .normalize();
    let identity = Q {
        x: F::splat(0.0),
        y: F::splat(0.0),
        z: F::splat(0.0),
        w: F::splat(1.0),
    };
    let arc = Q::select(dot.simd_gt(F::splat(ONE_MINUS_EPS)), identity, arc);
    let x_c = v3(lanes(|k| batch[k].ctrl.yaw_sp_dir));
    let y_d = z_d.cross(x_c).normalize_or(DVec3::Y);
    let x_d = y_d.cross(z_d);
    let q_d = Q::from_axes(x_d, y_d, z_d).normalize();
    let q_red = arc.mul(q).normalize();
    let q_mix = q_red.conjugate().mul(q_d).positive_w();
    // The yaw blend per lane: atan2, sin and cos are libm's.
    let (mz, mw) = (q_mix.z.to_array(), q_mix.w.to_array());
    let yaw: [(f64, f64); 4] = lanes(|k| {
        let g = &batch[k].airframe.gains;
        let yaw_w = (g.attitude_p[2] / g.attitude_p[0]).clamp(0.0, 1.0);
        let half = yaw_w * mz[k].clamp(-1.0, 1.0).atan2(mw[k].clamp(-1.0, 1.0));
        (half.sin(), half.cos())
    });
    let turn = Q {
        x: F::splat(0.0),
        y: F::splat(0.0),
        z: F::new(lanes(|k| yaw[k].0)),
        w: F::new(lanes(|k| yaw[k].1)),
    };
    let q_sp = q_red.mul(turn);
    let q_e = q.conjugate().mul(q_sp).positive_w();
    let kp_att = v3(lanes(|k| DVec3::from(batch[k].airframe.gains.attitude_p)));
    let rate_lim = v3(lanes(|k| {
        let [rxy, rz] = batch[k].airframe.gains.max_rate_radps;
        DVec3::new(rxy, rxy, rz)
    }));
    let rate_cmd = kp_att
        .scale(F::splat(2.0))
        .mul(V3 {
            x: q_e.x,
            y: q_e.y,
            z: q_e.z,
        })
        .clamp(rate_lim.neg(), rate_lim);
    let w_b = q
        .conjugate()
        .rotate(v3(lanes(|k| batch[k].state.angular_velocity)));
    let err = rate_cmd.sub(w_b);
    let integral = v3(lanes(|k| batch[k].ctrl.rate_integral));
    let lim = V3::splat(DVec3::splat(RATE_INTEGRAL_LIMIT));
    let grown = integral
        .add(err.scale(F::splat(dt_s)))
        .clamp(lim.neg(), lim);
    let frozen = F::new(lanes(|k| {
        if batch[k].ctrl.mixer_saturated {
            f64::from_bits(u64::MAX)
        } else {
            0.0
        }
    }));
    let integral = V3 {
        x: frozen.select(integral.x, grown.x),
        y: frozen.select(integral.y, grown.y),
        z: frozen.select(integral.z, grown.z),
    };
    let rate_p = v3(lanes(|k| DVec3::from(batch[k].airframe.gains.rate_p)));
    let rate_i = v3(lanes(|k| DVec3::from(batch[k].airframe.gains.rate_i)));
    let alpha = rate_p.mul(err).add(rate_i.mul(integral));
    let j = v3(lanes(|k| DVec3::from(batch[k].airframe.inertia_kgm2)));
    let torque = j.mul(alpha).add(w_b.cross(j.mul(w_b)));
    let along = t.dot(e_z).to_array();
    batch.map({
        let mut k = 0;
        move |l| {
            l.ctrl.rate_integral = integral.lane(k);
            let mut cmd = mix(l.airframe, along[k].max(0.0), torque.lane(k));
            l.ctrl.mixer_saturated = cmd.saturated;
            cmd.saturated |= l.ctrl.thrust_saturated;
            k += 1;
            cmd
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::{stream, uniform, Purpose};

    /// Random states, setpoints and integrators, both airframes mixed in one batch, a lane
    /// whose mixer is saturated: the batch gives the scalar loop's bits, command and memory.
    #[test]
    fn four_at_once_are_bit_for_bit_the_scalar_loop() {
        let frames = [Airframe::cf2x(), Airframe::f450()];
        let mut rng = stream(3, Purpose::Benchmark, &[]);
        let mut u = |lo: f64, hi: f64| uniform(&mut rng, lo, hi);
        for round in 0..2000 {
            let mut ctrls: Vec<QuadController> = Vec::new();
            let mut states = Vec::new();
            for k in 0..4 {
                let af = &frames[(round + k) % 2];
                let mut c = QuadController::new(af, 9.81);
                let tilt = if round % 7 == 0 { 2.9 } else { 0.6 };
                let s = QuadState {
                    position: DVec3::ZERO,
                    velocity: DVec3::new(u(-5.0, 5.0), u(-5.0, 5.0), u(-2.0, 2.0)),
                    attitude: DQuat::from_euler(
                        glam::EulerRot::ZYX,
                        u(-3.1, 3.1),
                        u(-tilt, tilt),
                        u(-tilt, tilt),
                    ),
                    angular_velocity: DVec3::new(u(-4.0, 4.0), u(-4.0, 4.0), u(-2.0, 2.0)),
                };
                let cmd = DVec3::new(u(-12.0, 12.0), u(-12.0, 12.0), u(-3.0, 3.0));
                c.update_velocity(af, &s, cmd, u(-3.0, 3.0), 1.0 / 60.0, 9.81);
                if k == 2 && round % 3 == 0 {
                    // A lane whose mixer saturated last step (its integrator frozen).
                    c.mixer_saturated = true;
                }
                for _ in 0..(round % 4) {
                    c.update_attitude(af, &s, 1.0 / 240.0);
                }
                ctrls.push(c);
                states.push(s);
            }
            let mut scalar = ctrls.clone();
            let want: Vec<RotorCommand> = (0..4)
                .map(|k| {
                    scalar[k].update_attitude(&frames[(round + k) % 2], &states[k], 1.0 / 240.0)
                })
                .collect();
            let mut batched = ctrls.clone();
            let got = {
                let mut it = batched.iter_mut();
                let batch: [Lane; 4] = std::array::from_fn(|k| Lane {
                    ctrl: it.next().expect("four controllers"),
                    airframe: &frames[(round + k) % 2],
                    state: states[k],
                });
                update_attitude_x4(batch, 1.0 / 240.0)
            };
            for k in 0..4 {
                let bits = |c: &RotorCommand| c.thrusts_n.map(f64::to_bits);
                assert_eq!(bits(&got[k]), bits(&want[k]), "round {round}, lane {k}");
                assert_eq!(
                    got[k].saturated, want[k].saturated,
                    "round {round}, lane {k}"
                );
                assert_eq!(
                    format!("{:?}", batched[k]),
                    format!("{:?}", scalar[k]),
                    "round {round}, lane {k}: the controllers' memory"
                );
            }
        }
    }
}
