//! The mission as a scene source for the renderer and the window: a [`Scene`] every
//! `frame_s` of sim time with the events and credits in between (`covey render --mode mission`,
//! `covey view`). GPU-free like the scene it fills.

use super::{EventLog, Mission, RunOptions, TargetProgress, UavActivity as A};
use crate::scenario::Scenario;
use crate::scene::{
    Evidence, Mark, Scene, SceneCoalition, SceneSource, SceneTarget, SceneUav, SourceError, Step,
    TargetStatus, UavState,
};

/// A mission played a frame at a time.
pub struct MissionScenes {
    mission: Mission,
    frame_s: f64,
    until_s: f64,
    next_s: f64,
    done: bool,
}

impl MissionScenes {
    /// Plays `scenario` up to `until_s` (or its mission's end) with a frame every `frame_s`
    /// seconds, a frame at t = 0 and one at the end.
    pub fn new(scenario: &Scenario, options: RunOptions, frame_s: f64, until_s: f64) -> Self {
        MissionScenes {
            mission: Mission::new(scenario, options, EventLog::in_memory()).explaining(),
            frame_s: frame_s.max(scenario.physics().dt_s),
            until_s,
            next_s: 0.0,
            done: false,
        }
    }

    /// The mission being played.
    pub fn mission(&self) -> &Mission {
        &self.mission
    }
}

/// The scene of `m` now.
pub fn scene_of(m: &Mission) -> Scene {
    let s = m.scenario();
    let mut member_of = std::collections::BTreeMap::new();
    let mut coalitions = Vec::new();
    for a in m.active.values() {
        let Some(c) = &a.coalition else { continue };
        for &u in &a.members {
            member_of.insert(u, (a.task, u == a.leader));
        }
        coalitions.push(SceneCoalition {
            task: a.task,
            leader: a.leader,
            members: a.members.clone(),
            relay_power_w: a.relay_power_w.clone(),
            snr: c.value.snr,
            efficiency_factor: c.efficiency_factor,
            table: a.table.clone(),
            delivered: None,
            covers: c.covers,
            value: c.value.total,
            terms: c.value.terms,
            why: a.why.clone(),
            colour: SceneCoalition::own_colour(a.task),
        });
    }
    let uavs = m
        .uavs
        .iter()
        .enumerate()
        .map(|(i, u)| {
            let (coalition, leader) = member_of
                .get(&u.uav.id)
                .map_or((None, false), |&(t, l)| (Some(t), l));
            SceneUav {
                id: u.uav.id,
                position: m.uav_position(i),
                velocity: m.uav_velocity(i),
                state: match u.activity {
                    A::Searching => UavState::Searching,
                    A::Leading(_) | A::Waiting(_) => UavState::Negotiating,
                    A::Flying(_) => UavState::Flying,
                    A::Serving(_) => UavState::Executing,
                    A::Returning => UavState::Returning,
                    A::Disabled => UavState::Disabled,
                },
                coalition,
                leader,
                sensor: u.sensor,
                resources: u.uav.resources.clone(),
                credit: u.uav.credit,
                selfish: u.uav.behaviour.is_selfish(),
                attitude: m.world().is_quadrotor(i).then(|| m.world().uav_attitude(i)),
            }
        })
        .collect();
    let targets = m
        .targets
        .iter()
        .filter(|t| t.progress != TargetProgress::Pending)
        .map(|t| SceneTarget {
            id: t.id,
            position: t.position,
            requirement: t.requirement.clone(),
            status: match t.progress {
                TargetProgress::Undetected if t.shortfalls > 0 => TargetStatus::Failed,
                TargetProgress::Pending | TargetProgress::Undetected => TargetStatus::Undetected,
                TargetProgress::Detected => TargetStatus::Detected,
                TargetProgress::Served => TargetStatus::Served,
                TargetProgress::Done => TargetStatus::Done,
                TargetProgress::Abandoned => TargetStatus::Failed,
            },
        })
        .collect();
    let title = format!(
        "{} · t = {:.1} s · {}",
        s.name(),
        m.time_s(),
        m.method_name()
    );
    Scene {
        uavs,
        targets,
        coalitions,
        ..Scene::header(
            m.time_s(),
            title,
            *s.field(),
            s.base(),
            s.resources(),
            s.shared_obstacles(),
            s.mean_uav_radius_m(),
        )
    }
}

impl SceneSource for MissionScenes {
    fn next_step(&mut self) -> Result<Option<Step>, SourceError> {
        if self.done {
            return Ok(None);
        }
        let dt = self.mission.dt_s();
        let target = self.next_s.min(self.until_s);
        while self.mission.time_s() + 0.5 * dt < target && self.mission.ended().is_none() {
            self.mission
                .step()
                .map_err(|e| SourceError::Simulation(Box::new(e)))?;
        }
        let t = self.mission.time_s();
        if self.mission.ended().is_some() || t + 0.5 * dt >= self.until_s {
            self.done = true;
        }
        self.next_s += self.frame_s;
        let kept: Vec<(f64, super::MissionEvent)> = self
            .mission
            .out
            .log
            .drain_kept()
            .into_iter()
            .filter(|(_, e)| !matches!(e, super::MissionEvent::Bid { .. }))
            .collect();
        let marks = kept
            .iter()
            .filter_map(|(t, e)| {
                use super::MissionEvent as E;
                let mark = match e {
                    E::Detection { .. } => Mark::Detection,
                    E::Coalition { .. } => Mark::Formation,
                    E::Execution { .. } => Mark::Execution,
                    E::Collision { .. } | E::GroundCollision { .. } => Mark::Collision,
                    _ => return None,
                };
                Some((*t, mark))
            })
            .collect();
        let evidence = kept
            .iter()
            .filter_map(|(t, e)| match e {
                super::MissionEvent::TrustUpdate { members, .. } => Some((*t, members)),
                _ => None,
            })
            .flat_map(|(t, members)| {
                members.iter().map(move |c| {
                    (
                        t,
                        Evidence {
                            uav: c.uav,
                            delivered: c.delivered,
                            w: c.w,
                            theirs: c.shortfall_theirs,
                        },
                    )
                })
            })
            .collect();
        let events = kept.into_iter().map(|(t, e)| (t, e.describe())).collect();
        Ok(Some(Step {
            marks,
            scene: scene_of(&self.mission),
            events,
            credits: self.mission.credits().into_iter().collect(),
            trust: self
                .mission
                .trust()
                .into_iter()
                .map(|(u, t)| (u, self.mission.scenario().game().trust_of(t)))
                .collect(),
            evidence,
        }))
    }

    fn continuous(&self) -> bool {
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::collect;

    #[test]
    fn the_paper_mission_plays_as_frames() {
        let s = crate::scenario::parse(crate::scenario::PAPER_SCENARIO, "paper.toml").unwrap();
        let mut src = MissionScenes::new(&s, RunOptions::default(), 1.0, 30.0);
        let t = collect(&mut src, usize::MAX).unwrap();
        assert_eq!(t.frames.len(), 31, "frames at 0, 1, …, 30 s");
        assert!((t.frames[30].time_s - 30.0).abs() < 1e-9);
        let last = &t.frames[30];
        assert_eq!(last.uavs.len(), 8);
        assert_eq!(last.targets.len(), 2);
        assert!(
            !last.coalitions.is_empty(),
            "a coalition is flying by t = 30 s"
        );
        for c in &last.coalitions {
            assert_eq!(c.members.len(), c.relay_power_w.len());
            for m in &c.members {
                assert_eq!(last.uav(*m).unwrap().coalition, Some(c.task));
            }
        }
        assert!(t.events.iter().any(|(_, e)| e.contains("detects target")));
        // Bookmarks: the detections and the agreements, in time order.
        for m in [Mark::Detection, Mark::Formation] {
            assert!(t.marks.iter().any(|x| x.1 == m), "{m:?}");
        }
        assert!(t.marks.windows(2).all(|w| w[0].0 <= w[1].0));
        // Flight is continuous: no UAV jumps more than its speed allows between frames.
        for w in t.frames.windows(2) {
            for (a, b) in w[0].uavs.iter().zip(&w[1].uavs) {
                assert!(a.position.distance(b.position) < 25.0);
            }
        }
    }
}
