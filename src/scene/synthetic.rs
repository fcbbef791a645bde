//! Synthetic swarms for benchmarks and snapshot tests: deterministic scenes of any size, with no
//! simulation behind them. Depends only on the scene types.

use super::{Scene, SceneCoalition, SceneTarget, SceneUav, TargetStatus, UavState};
use crate::model::Field;
use crate::model::{TaskId, UavId};
use glam::DVec3;

impl Scene {
    /// A synthetic swarm for benchmarks and snapshot tests: `n` UAVs on a deterministic
    /// golden-angle spiral in a field of radius `radius_m`, with one target per 10 UAVs, each served
    /// by the 10 UAVs nearest in index (so every UAV relays), powers and states varying by index.
    /// No randomness: the same `n` always gives the same scene.
    pub fn synthetic_swarm(n: usize) -> Scene {
        let radius_m = 120.0 * (n.max(1) as f64).sqrt();
        let field = Field {
            radius_m,
            altitude_min_m: 50.0,
            altitude_max_m: 150.0,
        };
        let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
        let per = 10usize;
        let n_targets = n.div_ceil(per);
        let mut uavs = Vec::with_capacity(n);
        for i in 0..n {
            let r = radius_m * ((i as f64 + 0.5) / n as f64).sqrt();
            let th = i as f64 * golden;
            let z = 50.0 + 100.0 * (((i * 7919) % 101) as f64 / 100.0);
            let task = TaskId((i / per) as u32 + 1);
            let in_coalition = (i / per) % 4 != 3;
            let state = match i % 37 {
                0 => UavState::Disabled,
                _ if !in_coalition => UavState::Searching,
                _ if i % 3 == 0 => UavState::Flying,
                _ => UavState::Executing,
            };
            uavs.push(SceneUav {
                id: UavId(i as u32 + 1),
                position: DVec3::new(r * th.cos(), r * th.sin(), z),
                velocity: DVec3::ZERO,
                state,
                coalition: in_coalition.then_some(task),
                leader: in_coalition && i % per == 0,
                sensor: crate::model::Sensor::Sphere { radius_m: 60.0 },
                resources: vec![0.5; 3],
                credit: 1.0,
                selfish: i % 11 == 5,
                attitude: None,
            });
        }
        let mut targets = Vec::with_capacity(n_targets);
        let mut coalitions = Vec::new();
        for k in 0..n_targets {
            let members: Vec<&SceneUav> = uavs[k * per..((k + 1) * per).min(n)].iter().collect();
            let centre = members.iter().map(|u| u.position).sum::<DVec3>() / members.len() as f64;
            let in_coalition = k % 4 != 3;
            targets.push(SceneTarget {
                id: TaskId(k as u32 + 1),
                position: DVec3::new(centre.x + 30.0, centre.y - 20.0, 0.0),
                requirement: vec![1.0; 3],
                status: if in_coalition {
                    TargetStatus::Served
                } else {
                    TargetStatus::Detected
                },
            });
            if in_coalition {
                coalitions.push(SceneCoalition {
                    task: TaskId(k as u32 + 1),
                    leader: members[0].id,
                    members: members.iter().map(|u| u.id).collect(),
                    relay_power_w: members
                        .iter()
                        .map(|u| 10.0 * ((u.id.get() % 5) as f64 + 1.0) / 5.0)
                        .collect(),
                    snr: 1.0,
                    efficiency_factor: 1.0,
                    table: Vec::new(),
                    delivered: None,
                    covers: true,
                    value: 1.0,
                    terms: crate::game::Terms::default(),
                    why: None,
                    colour: SceneCoalition::own_colour(TaskId(k as u32 + 1)),
                });
            }
        }
        Scene {
            time_s: 0.0,
            title: format!("synthetic swarm · {n} UAVs"),
            field,
            base: DVec3::ZERO,
            resource_names: vec!["r1".into(), "r2".into(), "r3".into()],
            uavs,
            targets,
            coalitions,
            obstacles: Default::default(),
            uav_radius_m: 0.5,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn synthetic_swarm_is_consistent() {
        let s = Scene::synthetic_swarm(1000);
        assert_eq!(s.uavs.len(), 1000);
        assert_eq!(s.targets.len(), 100);
        for c in &s.coalitions {
            assert_eq!(c.members.len(), c.relay_power_w.len());
            for m in &c.members {
                assert_eq!(s.uav(*m).unwrap().coalition, Some(c.task));
            }
        }
    }
}
