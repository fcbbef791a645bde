//! What the benchmark reads of a mission: its bodies, the bare-Rapier baseline built from them,
//! and the wall time of each phase ([`super::schedule::Timing`]).

use super::{Mission, PhaseTimes};
use crate::physics::{UavSpec, World};
use glam::DVec3;

impl Mission {
    /// Every UAV body as it stands now (position and model), in fleet order.
    pub fn uav_specs(&self) -> Vec<UavSpec> {
        (0..self.uavs.len())
            .map(|i| UavSpec {
                position: self.world.uav_position(i),
                model: self.scenario.fleet()[i].body.clone(),
            })
            .collect()
    }

    /// A new Rapier world with the same ground, base, obstacles and UAV bodies as this
    /// mission's, as they stand now, and nothing else: the bare-Rapier baseline of the
    /// benchmarks (every body a dynamic Rapier body: no level of detail, whatever the scenario
    /// says).
    pub fn bare_world(&self) -> World {
        let s = &self.scenario;
        let physics = crate::physics::PhysicsSettings {
            level_of_detail: crate::physics::LevelOfDetail::Off,
            ..*s.physics()
        };
        let mut w = World::with_models(&physics, s.field().radius_m, &self.uav_specs());
        w.add_base(s.base().position);
        w.add_obstacles(s.shared_obstacles());
        w
    }

    /// [`Mission::bare_world`] set up as the benchmark's baseline for `sim_s` simulated seconds:
    /// the targets that appear by then, every body held against gravity and sent cruising at its
    /// own speed towards its first search setpoint, so the broad phase tracks the same motion.
    pub fn bare_baseline(&self, sim_s: f64) -> World {
        let mut bare = self.bare_world();
        for (k, t) in self.targets.iter().enumerate() {
            if t.appear_s <= sim_s {
                bare.add_target(k, t.position, self.sensor_radius_m);
            }
        }
        bare.hover_all();
        let bodies = self.uav_specs();
        for (i, u) in self.uavs.iter().enumerate() {
            let d = u.setpoint - bodies[i].position;
            let v = if d.length() > 0.0 {
                d.normalize() * u.uav.speed_mps
            } else {
                DVec3::ZERO
            };
            bare.set_velocity(i, v);
        }
        bare
    }

    /// Starts timing the phases of each step (benchmarks); see [`Mission::phase_times`].
    pub fn enable_profile(&mut self) {
        self.timing.enable();
        self.world.enable_profile();
    }

    /// Wall time spent per phase since [`Mission::enable_profile`].
    pub fn phase_times(&self) -> Option<PhaseTimes> {
        self.timing.times()
    }
}
