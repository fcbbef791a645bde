//! From setpoints to what drives the bodies. At each control step every active UAV's desired
//! velocity comes from the position loop ([`tracking_velocity`]: a committed member's service
//! point moves with its target, whose velocity is fed forward); with `mission.avoidance =
//! "orca"` it is adjusted against the UAV's nearest neighbours ([`Orca`]; neighbours found
//! through Rapier's query pipeline, never a scan of the fleet); a point-model UAV turns it into
//! one force ([`velocity_thrust`]), a quadrotor into a thrust vector through its velocity loop.
//! Every physics step, each quadrotor's attitude and rate loops turn that thrust vector into
//! four rotor thrusts ([`Mission::drive_rotors`]).
//!
//! Without avoidance and towards a still setpoint, a point-model UAV's force is exactly
//! [`crate::physics::thrust`] of its setpoint, as before avoidance existed. Each UAV's command depends only on the world as the
//! step found it and on its own controller, so the thread pool changes no bit.

use super::schedule::Part;
use super::{Mission, UavActivity};
use crate::physics::{
    tracking_velocity, update_attitude_x4, velocity_thrust, Agent, Lane, Orca, QuadController,
    RotorCommand, World,
};
use crate::scenario::Avoidance;
use glam::DVec3;

/// What one UAV is commanded at a control step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Command {
    /// A point-model UAV's force, newtons (not finite: a controller fault).
    Force(DVec3),
    /// A quadrotor's velocity command for its velocity loop, m/s.
    Velocity(DVec3),
    /// Disabled: nothing.
    Off,
}

/// Each UAV's quadrotor controller (`None` for the point model) and how many physics steps its
/// rotors spent saturated.
#[derive(Debug, Default)]
pub(super) struct Rotors {
    pub controllers: Vec<Option<QuadController>>,
    pub saturated_steps: Vec<u64>,
    any: bool,
}

impl Rotors {
    /// A controller for each quadrotor of `world`; no slots at all for a fleet without one
    /// (at 100 000 point-model UAVs the empty slots alone were 13 MB), which nothing reads:
    /// every reader asks [`Rotors::any`] first.
    pub fn new(world: &World, n: usize, gravity_mps2: f64) -> Rotors {
        let any = (0..n).any(|i| world.is_quadrotor(i));
        let controllers: Vec<Option<QuadController>> = if any {
            (0..n)
                .map(|i| {
                    world
                        .uav_airframe(i)
                        .map(|a| QuadController::new(a, gravity_mps2))
                })
                .collect()
        } else {
            Vec::new()
        };
        Rotors {
            any,
            controllers,
            saturated_steps: vec![0; n],
        }
    }

    /// Whether any UAV is a quadrotor.
    pub fn any(&self) -> bool {
        self.any
    }
}

/// What one command needs besides the world, reused from UAV to UAV (one per thread): the
/// neighbours found and the ORCA agents made of them.
#[derive(Default)]
struct Scratch {
    near: Vec<(usize, f64)>,
    agents: Vec<Agent>,
}

/// The `max` nearest neighbours of UAV `i` within `radius_m` (hull to hull) as ORCA agents, each
/// kept `margin_m` clear, nearest first (ties by index), into `scratch.agents`.
fn neighbours(
    world: &World,
    i: usize,
    radius_m: f64,
    max: usize,
    margin_m: f64,
    scratch: &mut Scratch,
) {
    let near = &mut scratch.near;
    world.uavs_near(i, radius_m, near);
    near.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
    near.truncate(max);
    scratch.agents.clear();
    scratch.agents.extend(near.iter().map(|&(j, _)| {
        let (position, velocity) = world.uav_state(j);
        Agent {
            position,
            velocity,
            radius_m: world.uav_hull_radius_m(j) + margin_m,
        }
    }));
}

impl Mission {
    /// Every UAV's command for this control step, from its setpoint and the state the step
    /// found (`positions`, `velocities`), into `self.buffers.commands`; on the thread pool if any.
    pub(super) fn compute_commands(&mut self, positions: &[DVec3], velocities: &[DVec3]) {
        let ms = self.scenario.mission();
        let dt_control = self.clock.control_every() as f64 * self.dt_s();
        let started = self.timing.start();
        let avoids = self.avoiding(positions);
        let orca = (!avoids.is_empty()).then_some(Orca {
            time_horizon_s: ms.orca_time_horizon_s,
            time_step_s: dt_control,
        });
        let clock = started.filter(|_| orca.is_some());
        let margin = ms.orca_margin_m();
        let uavs = &self.uavs;
        let world = &self.world;
        // Around buildings by the path (MODEL.md §8b): ORCA below handles only other UAVs.
        let obstacles = self.scenario.obstacles();
        let transit = self.scenario.cruise_floor_m();
        let clearance = ms.obstacle_clearance_m;
        let timing = &self.timing;
        let (radius_m, most) = (ms.orca_neighbour_radius_m, ms.orca_max_neighbours as usize);
        // Each UAV's neighbours are found where its command is made (on its thread), from the
        // world as the step found it: no list of every UAV's neighbours is built.
        let command = |i: usize, scratch: &mut Scratch| -> Command {
            let u = &uavs[i];
            if u.activity == UavActivity::Disabled {
                return Command::Off;
            }
            let l = &u.limits;
            let (goal, goal_velocity) = match transit {
                None => (u.setpoint, u.setpoint_velocity),
                Some(transit) => {
                    let via = timing.part(Part::Sight, || {
                        obstacles.route(positions[i], u.setpoint, clearance, transit)
                    });
                    if via == u.setpoint {
                        (u.setpoint, u.setpoint_velocity)
                    } else {
                        (via, DVec3::ZERO)
                    }
                }
            };
            let mut v = tracking_velocity(positions[i], goal, goal_velocity, l);
            if let (Some(orca), true) = (&orca, avoids.get(i) == Some(&true)) {
                let me = Agent {
                    position: positions[i],
                    velocity: velocities[i],
                    radius_m: world.uav_hull_radius_m(i) + margin,
                };
                neighbours(world, i, radius_m, most, margin, scratch);
                v = orca.avoid(&me, &scratch.agents, v, l.speed_mps.hypot(l.climb_mps));
            }
            if world.is_quadrotor(i) {
                Command::Velocity(v)
            } else {
                Command::Force(velocity_thrust(velocities[i], v, l))
            }
        };
        match self.options.threads.pool() {
            Some(pool) => {
                use rayon::prelude::*;
                let commands = &mut self.buffers.commands;
                pool.install(|| {
                    commands
                        .par_iter_mut()
                        .enumerate()
                        .for_each_init(Scratch::default, |scratch, (i, c)| *c = command(i, scratch))
                });
            }
            None => {
                let mut scratch = Scratch::default();
                for (i, c) in self.buffers.commands.iter_mut().enumerate() {
                    *c = command(i, &mut scratch);
                }
            }
        }
        if let Some(c) = clock {
            // The commands' own controller arithmetic is counted with avoidance here: it is a
            // few multiplications per UAV beside each ORCA solve.
            self.timing
                .add_part(Part::Avoidance, c.elapsed().as_secs_f64());
        }
        if !self.rotors.any() {
            // No quadrotor: nothing below to look at (at 100 000 UAVs a pass over every
            // controller slot only to find it empty streams megabytes).
            return;
        }
        let g = self.scenario.physics().gravity_mps2;
        for (i, c) in self.buffers.commands.iter().enumerate() {
            if let (Command::Velocity(v), Some(ctrl), Some(af)) = (
                c,
                self.rotors.controllers[i].as_mut(),
                self.world.uav_airframe(i),
            ) {
                let state = self.world.uav_quad_state(i);
                ctrl.update_velocity(af, &state, *v, 0.0, dt_control, g);
            }
        }
    }

    /// Which UAVs avoid their neighbours at this control step (empty when none does): every
    /// active UAV with `mission.avoidance = "orca"`; otherwise the searching UAVs on their way
    /// across other sectors in their layer, where the fleet has more UAVs than layers (MODEL.md
    /// §2d). Either looks `mission.orca_neighbour_radius_m` far.
    fn avoiding(&self, positions: &[DVec3]) -> Vec<bool> {
        let ms = self.scenario.mission();
        let everyone = ms.avoidance == Avoidance::Orca;
        if !everyone && !self.layers.shared {
            return Vec::new();
        }
        // In its layer: a UAV still climbing to it moves only up or down where it is.
        let transit = |u: &super::MissionUav, p: DVec3| {
            u.activity == UavActivity::Searching && u.in_transit && self.layers.holds(u, p.z)
        };
        let avoids: Vec<bool> = self
            .uavs
            .iter()
            .zip(positions)
            .map(|(u, &p)| u.activity != UavActivity::Disabled && (everyone || transit(u, p)))
            .collect();
        if !avoids.iter().any(|&a| a) {
            return Vec::new();
        }
        avoids
    }

    /// Every active quadrotor's attitude and rate loops for the coming physics step (on the
    /// thread pool if any: each reads only its own body), their rotor thrusts then sent to
    /// Rapier in fleet order; steps with a rotor at its limit are counted per UAV.
    pub(super) fn drive_rotors(&mut self) {
        let dt = self.dt_s();
        let world = &self.world;
        let uavs = &self.uavs;
        // Four consecutive UAVs at a time: when all four fly a quadrotor, the batch's attitude
        // loop (f64x4 lanes, bit for bit the scalar loop); otherwise each alone.
        let attitude = |first: usize,
                        ctrls: &mut [Option<QuadController>],
                        out: &mut [Option<RotorCommand>]| {
            let live = |k: usize, c: &Option<QuadController>| {
                c.is_some() && uavs[first + k].activity != UavActivity::Disabled
            };
            if ctrls.len() == 4 && ctrls.iter().enumerate().all(|(k, c)| live(k, c)) {
                let mut it = ctrls.iter_mut().enumerate();
                let batch: [Lane<'_>; 4] = std::array::from_fn(|_| {
                    let (k, c) = it.next().expect("four controllers");
                    let i = first + k;
                    Lane {
                        ctrl: c.as_mut().expect("a live quadrotor has a controller"),
                        airframe: world.uav_airframe(i).expect("a quadrotor has an airframe"),
                        state: world.uav_quad_state(i),
                    }
                });
                for (o, cmd) in out.iter_mut().zip(update_attitude_x4(batch, dt)) {
                    *o = Some(cmd);
                }
                return;
            }
            for (k, (c, o)) in ctrls.iter_mut().zip(out.iter_mut()).enumerate() {
                let i = first + k;
                *o = match (live(k, c), c.as_mut(), world.uav_airframe(i)) {
                    (true, Some(c), Some(af)) => {
                        Some(c.update_attitude(af, &world.uav_quad_state(i), dt))
                    }
                    _ => None,
                };
            }
        };
        let mut cmds = std::mem::take(&mut self.buffers.rotor_commands);
        cmds.clear();
        cmds.resize(uavs.len(), None);
        let controllers = &mut self.rotors.controllers;
        match self.options.threads.pool() {
            Some(pool) => {
                use rayon::prelude::*;
                pool.install(|| {
                    controllers
                        .par_chunks_mut(4)
                        .zip(cmds.par_chunks_mut(4))
                        .enumerate()
                        .for_each(|(b, (c, o))| attitude(4 * b, c, o))
                });
            }
            None => {
                for (b, (c, o)) in controllers
                    .chunks_mut(4)
                    .zip(cmds.chunks_mut(4))
                    .enumerate()
                {
                    attitude(4 * b, c, o);
                }
            }
        }
        for (i, cmd) in cmds.iter().enumerate() {
            if let Some(cmd) = cmd {
                if cmd.saturated {
                    self.rotors.saturated_steps[i] += 1;
                }
                self.world.set_rotor_thrusts(i, cmd.thrusts_n);
            }
        }
        self.buffers.rotor_commands = cmds;
    }
}
