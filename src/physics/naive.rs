//! The naive bare-Rapier loop `covey run --bench` compares the mission with (issue 34): what a
//! user writing a swarm straight on Rapier would write. `n` balls of radius 0.3 m and 1.5 kg,
//! dynamic bodies of a default Rapier world with enhanced determinism (this crate's build of
//! rapier3d 0.36), drawn uniformly in a disc of 1 000 m at 20–120 m altitude; every step each
//! ball gets the force `3 · (15 m/s towards its own random goal − v)`; no gravity and no
//! ground (the force does not hold a ball up, so gravity would only drop the swarm onto a
//! floor); 240 Hz. Only the stepping is timed.

use glam::Vec3;
use rapier3d::prelude::*;

use crate::rng::{stream, uniform, Purpose};

/// What the loop measured.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NaiveLoop {
    /// Balls.
    pub balls: usize,
    /// Steps of 1/240 s.
    pub steps: u64,
    /// Wall seconds of the stepping (setting the forces included).
    pub wall_s: f64,
}

impl NaiveLoop {
    /// Simulated seconds per wall second.
    pub fn rtf(&self) -> f64 {
        self.steps as f64 / 240.0 / self.wall_s
    }

    /// Wall time of one step, seconds.
    pub fn step_s(&self) -> f64 {
        self.wall_s / self.steps as f64
    }
}

fn disc_point(rng: &mut impl rand::RngCore) -> Vec3 {
    let r = 1000.0 * uniform(rng, 0.0, 1.0).sqrt();
    let a = uniform(rng, 0.0, std::f64::consts::TAU);
    let z = uniform(rng, 20.0, 120.0);
    Vec3::new((r * a.cos()) as f32, (r * a.sin()) as f32, z as f32)
}

/// Runs the loop over `balls` balls for `sim_s` simulated seconds (balls and goals drawn from
/// `seed`).
pub fn naive_balls(balls: usize, sim_s: f64, seed: u64) -> NaiveLoop {
    let mut world = PhysicsWorld::new();
    world.gravity = Vec3::ZERO;
    world.integration_parameters.dt = 1.0 / 240.0;
    let mut handles = Vec::with_capacity(balls);
    let mut goals = Vec::with_capacity(balls);
    for k in 0..balls {
        let mut rng = stream(seed, Purpose::Benchmark, &[k as u64]);
        let start = disc_point(&mut rng);
        goals.push(disc_point(&mut rng));
        let h = world.insert_body(RigidBodyBuilder::dynamic().translation(start).build());
        world.insert_collider(ColliderBuilder::ball(0.3).mass(1.5).build(), Some(h));
        handles.push(h);
    }
    let steps = (sim_s * 240.0).round().max(1.0) as u64;
    let t0 = std::time::Instant::now();
    for _ in 0..steps {
        for (h, goal) in handles.iter().zip(&goals) {
            let b = &mut world.bodies[*h];
            let to_goal = *goal - b.translation();
            let want = to_goal.normalize_or_zero() * 15.0;
            let f = 3.0 * (want - b.linvel());
            b.reset_forces(false);
            b.add_force(f, true);
        }
        world.step();
    }
    NaiveLoop {
        balls,
        steps,
        wall_s: t0.elapsed().as_secs_f64(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_loop_steps_what_it_was_asked() {
        let l = naive_balls(20, 0.5, 1);
        assert_eq!((l.balls, l.steps), (20, 120));
        assert!(l.wall_s > 0.0 && l.rtf().is_finite());
    }
}
