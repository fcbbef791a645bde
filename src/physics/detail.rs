//! Level of detail (`physics.level_of_detail = "auto"`, docs/physics-detail.md): a UAV that no
//! other UAV, the ground, the base mast, an obstacle or a target's sensor can reach within the
//! next control period leaves Rapier's pipeline (its body disabled: no broad-phase leaf, no
//! island, no solver slot) and is advanced by the integrator below, Rapier's own scheme
//! (symplectic Euler over the same substeps, the same linearised rotation update); it re-enters
//! Rapier, its state written back, at the first check where its neighbourhood meets anything's.
//!
//! The check runs every few control periods (at least [`HORIZON_S`]), at a step where the
//! controllers have just set the forces. What a UAV can reach until the next is bounded by its speed and a bound on
//! its acceleration: `reach = hull + |v| T + a_max T² / 2`; two UAVs whose reaches plus
//! [`MARGIN_M`] meet, a UAV whose reach meets the ground, the mast, an obstacle grown by it or a
//! sensor ball grown by the target's own motion, are simulated by Rapier for the period. The
//! neighbours come from a hashed horizontal grid ([`Grid`]) rebuilt after every step, which
//! also answers [`World::uavs_near`] while some UAVs are outside the broad phase.

use glam::{DVec3, Quat, Vec3};
use rapier3d::prelude::*;

use super::grid::Grid;
use super::{Obstacles, World, BASE_MAST_HALF_EXTENTS_M};

/// Slack added to every reach, metres: covers Rapier's contact prediction and the sensor's
/// test on the collider rather than its centre, with room to spare.
pub const MARGIN_M: f32 = 1.0;

/// The least time between two checks, seconds: a check runs every control period, or every
/// so many control periods as make at least this (at 240 Hz and 60 Hz control, every 24 steps),
/// and bounds what each UAV can reach until the next. A longer horizon grows every reach (by
/// `|v|` times it: 1.5 m at 15 m/s) and checks less often.
pub const HORIZON_S: f64 = 0.1;

/// The least and the largest grid cell, metres: between them, the cell in which the fleet's
/// bounding rectangle shared evenly gives each UAV one ([`Grid::fitting_cell`]), so a pair
/// query visits a few cells of about one UAV each and a sensor ball a few dozen cells.
const MIN_CELL_M: f32 = 8.0;
const MAX_CELL_M: f32 = 256.0;

/// What the level of detail did, for the benchmark.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DetailStats {
    /// UAV-steps advanced outside Rapier.
    pub free_uav_steps: u64,
    /// UAV-steps in all.
    pub uav_steps: u64,
    /// Times a UAV left Rapier, and times one re-entered it.
    pub exits: u64,
    /// … re-entered it.
    pub entries: u64,
    /// Wall time of the checks, the free integration and the grid, seconds (only when
    /// profiling: see [`World::enable_profile`]).
    pub wall_s: f64,
}

/// A target's sensor as the checks see it.
#[derive(Clone, Copy, Debug)]
struct Sensor {
    centre: Vec3,
    radius_m: f32,
    speed_mps: f32,
}

/// The state of the level of detail: which UAVs are free, their state while they are, and the
/// static world the checks test against.
pub(super) struct Detail {
    period: u64,
    free: Vec<bool>,
    /// Free UAVs whose state went non-finite (no longer integrated, like a quarantined body).
    dead: Vec<bool>,
    pos: Vec<Vec3>,
    vel: Vec<Vec3>,
    rot: Vec<Quat>,
    angvel: Vec<Vec3>,
    /// Body-frame inverse principal inertia (zero for a point UAV: its rotations are locked).
    inv_inertia: Vec<Vec3>,
    accel_bound: Vec<f32>,
    need: Vec<bool>,
    reach: Vec<f32>,
    points: Vec<Option<Vec3>>,
    grid: Grid,
    base: Option<(Vec3, Vec3)>,
    obstacles: Option<std::sync::Arc<Obstacles>>,
    sensors: Vec<Option<Sensor>>,
    /// The widest UAV hull, metres (how far past a probe a neighbour's centre may lie).
    widest_hull_m: f64,
    /// Free UAVs whose state went non-finite in the last step.
    newly_dead: Vec<usize>,
    /// UAVs outside Rapier now.
    free_count: u64,
    /// The step the grid was built at, and how far any UAV may have moved per second since
    /// (its fastest speed then) and its largest acceleration bound.
    grid_step: u64,
    grid_speed_mps: f32,
    grid_accel_mps2: f32,
    /// The widest reach at the last check.
    max_reach_m: f32,
    /// Scratch: the free UAVs a new sensor admits.
    admitted: Vec<usize>,
    stats: DetailStats,
    profile: bool,
}

/// Everything the integrator and the readers need of one UAV's motion.
#[derive(Clone, Copy, Debug)]
pub(super) struct Motion {
    pub position: Vec3,
    pub velocity: Vec3,
    pub rotation: Quat,
    pub angvel: Vec3,
}

impl Detail {
    /// For `n` UAVs whose controllers run every `control_every` steps of `dt_s`.
    pub fn new(n: usize, control_every: u64, dt_s: f64) -> Detail {
        let every = control_every.max(1);
        let periods = (HORIZON_S / (every as f64 * dt_s)).ceil().max(1.0) as u64;
        Detail {
            period: every * periods,
            free: vec![false; n],
            dead: vec![false; n],
            pos: vec![Vec3::ZERO; n],
            vel: vec![Vec3::ZERO; n],
            rot: vec![Quat::IDENTITY; n],
            angvel: vec![Vec3::ZERO; n],
            inv_inertia: vec![Vec3::ZERO; n],
            accel_bound: vec![0.0; n],
            need: vec![false; n],
            reach: vec![0.0; n],
            points: vec![None; n],
            grid: Grid::default(),
            base: None,
            obstacles: None,
            sensors: Vec::new(),
            widest_hull_m: 0.0,
            newly_dead: Vec::new(),
            free_count: 0,
            grid_step: 0,
            grid_speed_mps: 0.0,
            grid_accel_mps2: 0.0,
            max_reach_m: 0.0,
            admitted: Vec::new(),
            stats: DetailStats::default(),
            profile: false,
        }
    }

    /// Sets UAV `i`'s bounds: its largest acceleration, m/s², and its body-frame inverse
    /// inertia (zero for locked rotations).
    pub fn set_bounds(&mut self, i: usize, hull_m: f64, accel_bound: f32, inv_inertia: Vec3) {
        self.accel_bound[i] = accel_bound;
        self.inv_inertia[i] = inv_inertia;
        self.widest_hull_m = self.widest_hull_m.max(hull_m);
    }

    /// The free UAVs whose state went non-finite in the last step (taken once).
    pub fn take_dead(&mut self) -> Vec<usize> {
        std::mem::take(&mut self.newly_dead)
    }

    /// UAV `i`'s motion if it is outside Rapier now.
    pub fn motion(&self, i: usize) -> Option<Motion> {
        self.free[i].then(|| Motion {
            position: self.pos[i],
            velocity: self.vel[i],
            rotation: self.rot[i],
            angvel: self.angvel[i],
        })
    }

    /// Whether UAV `i` is outside Rapier now.
    pub fn is_free(&self, i: usize) -> bool {
        self.free[i]
    }

    /// Sets a free UAV's velocity.
    pub fn set_velocity(&mut self, i: usize, v: Vec3) {
        self.vel[i] = v;
    }

    pub fn note_base(&mut self, position: DVec3) {
        let [hx, hy, hz] = BASE_MAST_HALF_EXTENTS_M;
        let p = position.as_vec3();
        self.base = Some((p - Vec3::new(hx, hy, 0.0), p + Vec3::new(hx, hy, 2.0 * hz)));
    }

    pub fn note_obstacles(&mut self, obstacles: std::sync::Arc<Obstacles>) {
        self.obstacles = Some(obstacles);
    }

    pub fn note_sensor(&mut self, index: usize, centre: DVec3, radius_m: f64) {
        if self.sensors.len() <= index {
            self.sensors.resize(index + 1, None);
        }
        self.sensors[index] = Some(Sensor {
            centre: centre.as_vec3(),
            radius_m: radius_m as f32,
            speed_mps: 0.0,
        });
    }

    /// How far any UAV can have moved since the grid was built, `now_step` steps of `dt_s` in:
    /// what a query on the grid grows its probe by.
    fn grid_slack_m(&self, now_step: u64, dt_s: f64) -> f32 {
        let age = ((now_step - self.grid_step) as f64 * dt_s) as f32;
        2.0 * (self.grid_speed_mps * age + 0.5 * self.grid_accel_mps2 * age * age)
    }

    /// Target `index` moves to `centre` over the next step of `dt_s`.
    pub fn note_move(&mut self, index: usize, centre: DVec3, dt_s: f64) {
        if let Some(Some(s)) = self.sensors.get_mut(index) {
            let c = centre.as_vec3();
            s.speed_mps = s.speed_mps.max(c.distance(s.centre) / dt_s as f32);
            s.centre = c;
        }
    }

    pub fn forget_sensor(&mut self, index: usize) {
        if let Some(s) = self.sensors.get_mut(index) {
            *s = None;
        }
    }

    pub fn stats(&self) -> DetailStats {
        self.stats
    }
}

impl World {
    /// Times the level of detail's own work (the benchmark's phase line).
    pub fn enable_profile(&mut self) {
        if let Some(d) = &mut self.detail {
            d.profile = true;
        }
    }

    /// What the level of detail did so far (`None` with `level_of_detail = "off"`).
    pub fn detail_stats(&self) -> Option<DetailStats> {
        self.detail.as_ref().map(Detail::stats)
    }

    /// UAV `i`'s motion from wherever it is simulated now.
    pub(super) fn motion(&self, i: usize) -> Motion {
        if let Some(m) = self.detail.as_ref().and_then(|d| d.motion(i)) {
            return m;
        }
        let b = &self.world.bodies[self.uav_bodies[i]];
        Motion {
            position: b.translation(),
            velocity: b.linvel(),
            rotation: *b.rotation(),
            angvel: b.angvel(),
        }
    }

    /// UAV `i`'s position now, as [`World::motion`] gives it, reading nothing else.
    fn position_now(&self, d: &Detail, i: usize) -> Vec3 {
        if d.free[i] {
            d.pos[i]
        } else {
            self.world.bodies[self.uav_bodies[i]].translation()
        }
    }

    /// Whether UAV `i` flies outside Rapier now (its body disabled, its forces held here).
    pub(super) fn is_free(&self, i: usize) -> bool {
        self.detail.as_ref().is_some_and(|d| d.is_free(i))
    }

    /// The level of detail's part of a step, before Rapier's: the check at each control
    /// period, then the free UAVs advanced by one step.
    pub(super) fn detail_before_step(&mut self) {
        let clock = self.detail_clock();
        if self.steps % self.detail.as_ref().map_or(1, |d| d.period) == 0 {
            self.check_detail();
        }
        self.integrate_free();
        self.add_detail_time(clock);
    }

    /// … and after it: the counts.
    pub(super) fn detail_after_step(&mut self) {
        if let Some(d) = &mut self.detail {
            d.stats.free_uav_steps += d.free_count;
            d.stats.uav_steps += d.free.len() as u64;
        }
    }

    fn detail_clock(&self) -> Option<std::time::Instant> {
        self.detail
            .as_ref()
            .filter(|d| d.profile)
            .map(|_| std::time::Instant::now())
    }

    fn add_detail_time(&mut self, clock: Option<std::time::Instant>) {
        if let (Some(c), Some(d)) = (clock, &mut self.detail) {
            d.stats.wall_s += c.elapsed().as_secs_f64();
        }
    }

    /// Refills the grid's points from every UAV still simulated and rebuilds it, with cells of
    /// at least `cell_m` (default: the last build's, or [`MIN_CELL_M`]).
    pub(super) fn rebuild_grid(&mut self, cell_m: Option<f32>) {
        let Some(mut d) = self.detail.take() else {
            return;
        };
        for i in 0..d.points.len() {
            d.points[i] = if d.free[i] {
                (!d.dead[i]).then_some(d.pos[i])
            } else {
                let b = &self.world.bodies[self.uav_bodies[i]];
                b.is_enabled().then(|| b.translation())
            };
        }
        let fit = Grid::fitting_cell(&d.points, MIN_CELL_M, MAX_CELL_M);
        d.grid.build(cell_m.unwrap_or(0.0).max(fit), &d.points);
        d.grid_step = self.steps;
        self.detail = Some(d);
    }

    /// Decides which UAVs fly outside Rapier until the next check and moves them
    /// across: out of Rapier with their state copied, back in with it written to the body.
    fn check_detail(&mut self) {
        let Some(mut d) = self.detail.take() else {
            return;
        };
        let t = (d.period as f64 * self.settings.dt_s) as f32;
        let n = d.free.len();
        let mut max_reach = 0.0f32;
        let (mut max_speed, mut max_accel) = (0.0f32, 0.0f32);
        for i in 0..n {
            let v = if d.free[i] {
                d.vel[i]
            } else {
                self.world.bodies[self.uav_bodies[i]].linvel()
            };
            let speed = v.length();
            d.reach[i] = self.hull_radius_m[i] as f32 + speed * t + 0.5 * d.accel_bound[i] * t * t;
            max_reach = max_reach.max(d.reach[i]);
            max_speed = max_speed.max(speed);
            max_accel = max_accel.max(d.accel_bound[i]);
            d.need[i] = false;
        }
        d.grid_speed_mps = max_speed;
        d.max_reach_m = max_reach;
        d.grid_accel_mps2 = max_accel;
        // Pairs need cells at least as wide as the widest pair distance.
        self.detail = Some(d);
        self.rebuild_grid(Some(2.0 * max_reach + MARGIN_M));
        let mut d = self.detail.take().expect("detail was just put back");
        let Detail {
            need,
            reach,
            points,
            grid,
            base,
            obstacles,
            sensors,
            ..
        } = &mut d;
        let top = base
            .map_or(0.0, |b| b.1.z)
            .max(obstacles.as_ref().map_or(0.0, |o| o.tallest_m() as f32));
        for i in 0..n {
            let Some(p) = points[i] else { continue };
            let r = reach[i] + MARGIN_M;
            if p.z - r > top {
                continue;
            }
            let near_base = base.is_some_and(|(lo, hi)| {
                let q = p.clamp(lo, hi);
                q.distance(p) <= r
            });
            let near_obstacle = obstacles
                .as_ref()
                .is_some_and(|o| o.holding(p.as_dvec3(), f64::from(r)).is_some());
            need[i] |= p.z <= r || near_base || near_obstacle;
        }
        for s in sensors.iter().flatten() {
            let grow = s.speed_mps * t + MARGIN_M;
            grid.for_each_within_at(s.centre, s.radius_m + max_reach + grow, |j, p| {
                if p.distance(s.centre) <= s.radius_m + reach[j] + grow {
                    need[j] = true;
                }
            });
        }
        // In the grid's order (space order within columns), not the fleet's: each UAV's
        // answer is its own, and neighbours in space share the buckets their queries read.
        for (i, p) in grid.items() {
            let mut hit = false;
            grid.for_each_within_at(p, reach[i] + max_reach + MARGIN_M, |j, q| {
                if j != i {
                    hit |= p.distance(q) <= reach[i] + reach[j] + MARGIN_M;
                }
            });
            need[i] |= hit;
        }
        for i in 0..n {
            if d.dead[i] {
                continue;
            }
            let in_rapier = !d.free[i];
            if d.need[i] && !in_rapier {
                self.enter_rapier(&mut d, i);
            } else if !d.need[i] && in_rapier && self.world.bodies[self.uav_bodies[i]].is_enabled()
            {
                self.leave_rapier(&mut d, i);
            }
        }
        self.detail = Some(d);
    }

    /// A sensor that appears (target `index`): the free UAVs it could reach before the next
    /// check re-enter Rapier now, so that Rapier reports them entering it in the coming step
    /// as without level of detail. Only the grid cells around it are looked at; the regular
    /// check decides the rest of the fleet as always.
    pub(super) fn admit_near_sensor(&mut self, index: usize) {
        let Some(mut d) = self.detail.take() else {
            return;
        };
        if let Some(Some(s)) = d.sensors.get(index).copied() {
            let slack = d.grid_slack_m(self.steps, self.settings.dt_s);
            let mut admitted = std::mem::take(&mut d.admitted);
            admitted.clear();
            let probe = s.radius_m + d.max_reach_m + slack + MARGIN_M;
            d.grid.for_each_within(s.centre, probe, |j| {
                // Where it is now, against how far it may go until the next check.
                if d.free[j]
                    && !d.dead[j]
                    && d.pos[j].distance(s.centre) <= s.radius_m + d.reach[j] + MARGIN_M
                {
                    admitted.push(j);
                }
            });
            admitted.sort_unstable();
            for &j in &admitted {
                self.enter_rapier(&mut d, j);
            }
            d.admitted = admitted;
        }
        self.detail = Some(d);
    }

    fn enter_rapier(&mut self, d: &mut Detail, i: usize) {
        d.free[i] = false;
        d.free_count -= 1;
        d.stats.entries += 1;
        let torque = self.applied_torque[i];
        let force = self.applied[i];
        let b = &mut self.world.bodies[self.uav_bodies[i]];
        b.set_enabled(true);
        b.set_position(Pose::from_parts(d.pos[i], d.rot[i]), false);
        b.set_linvel(d.vel[i], false);
        b.set_angvel(d.angvel[i], false);
        b.reset_forces(false);
        b.reset_torques(false);
        b.add_force(force, false);
        b.add_torque(torque, false);
        b.wake_up(true);
    }

    fn leave_rapier(&mut self, d: &mut Detail, i: usize) {
        let b = &mut self.world.bodies[self.uav_bodies[i]];
        d.pos[i] = b.translation();
        d.vel[i] = b.linvel();
        d.rot[i] = *b.rotation();
        d.angvel[i] = b.angvel();
        b.set_enabled(false);
        d.free[i] = true;
        d.free_count += 1;
        d.stats.exits += 1;
    }

    /// One step of every free UAV: Rapier's symplectic Euler over its substeps, the rotation
    /// by the same linearised update, under the force and torque last set. A state that goes
    /// non-finite stops being integrated and is reported as quarantined, as Rapier does.
    fn integrate_free(&mut self) {
        let Some(d) = &mut self.detail else {
            return;
        };
        let substeps = self.settings.solver_iterations.max(1);
        let h = (self.settings.dt_s / f64::from(substeps)) as f32;
        let g = Vec3::new(0.0, 0.0, -(self.settings.gravity_mps2 as f32));
        for i in 0..d.free.len() {
            if !d.free[i] || d.dead[i] {
                continue;
            }
            let a = self.applied[i] / self.uav_mass_kg[i] + g;
            let (mut x, mut v) = (d.pos[i], d.vel[i]);
            if d.inv_inertia[i] == Vec3::ZERO {
                for _ in 0..substeps {
                    v += a * h;
                    x += v * h;
                }
            } else {
                let (mut q, mut w) = (d.rot[i], d.angvel[i]);
                // World-frame angular acceleration: R diag(I⁻¹) Rᵀ τ, at the step's attitude.
                let alpha = q * (d.inv_inertia[i] * (q.inverse() * self.applied_torque[i]));
                for _ in 0..substeps {
                    v += a * h;
                    w += alpha * h;
                    x += v * h;
                    let hw = w * (0.5 * h);
                    q = (Quat::from_xyzw(hw.x, hw.y, hw.z, 1.0) * q).normalize();
                }
                d.rot[i] = q;
                d.angvel[i] = w;
            }
            d.pos[i] = x;
            d.vel[i] = v;
            if !(x.is_finite() && v.is_finite() && d.rot[i].is_finite()) {
                d.dead[i] = true;
                d.newly_dead.push(i);
            }
        }
    }

    /// [`World::uavs_near`] from the grid: every UAV still simulated whose hull is within
    /// `gap_m` of UAV `i`'s, measured where they are now. The grid is as old as the last check,
    /// so the probe is grown by how far any UAV can have moved since.
    pub(super) fn uavs_near_in_grid(
        &self,
        d: &Detail,
        i: usize,
        gap_m: f64,
        out: &mut Vec<(usize, f64)>,
    ) {
        if d.points[i].is_none() {
            return;
        }
        let p = self.position_now(d, i);
        let r = self.hull_radius_m[i];
        let slack = d.grid_slack_m(self.steps, self.settings.dt_s);
        let probe = (r + gap_m + d.widest_hull_m) as f32 + slack;
        // Every item of the grid was simulated at its build (`points` is Some for each).
        d.grid.for_each_within(p, probe, |j| {
            if j == i {
                return;
            }
            let q = self.position_now(d, j);
            let gap = f64::from(p.distance(q)) - (r + self.hull_radius_m[j]);
            if gap <= gap_m {
                out.push((j, gap));
            }
        });
        out.sort_unstable_by_key(|x| x.0);
    }
}
