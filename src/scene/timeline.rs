//! A sequence of scenes and the sources that produce them one step at a time.
//!
//! A [`Timeline`] is what the window plays; a [`SceneSource`] (the mission, the rounds) produces
//! [`Step`]s so a live simulation can feed it. Plain data, like the rest of `scene`: no wgpu,
//! winit or egui, and nothing of the simulation's internals beyond the error types it reports.

use super::Scene;
use crate::model::{TaskId, UavId};
use glam::DVec3;
use serde::Serialize;

/// A sequence of scenes the window plays and `covey render --at/--every` picks from, with the
/// event log and the credit history. Trails are derived from earlier frames, not stored.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Timeline {
    /// Frames in time order.
    pub frames: Vec<Scene>,
    /// `(time_s, message)` in time order.
    pub events: Vec<(f64, String)>,
    /// `(time_s, [(uav, credit)])`: every UAV's credit after each step, ascending by UAV.
    pub credits: Vec<(f64, Vec<(UavId, f64)>)>,
    /// `(time_s, [(uav, trust)])`: every UAV's trust (MODEL.md §7b) after each step.
    pub trust: Vec<(f64, Vec<(UavId, f64)>)>,
    /// `(time_s, evidence)`: every member's trust evidence, in time order.
    pub evidence: Vec<(f64, Evidence)>,
    /// Bookmarks for the time slider, in time order.
    pub marks: Vec<(f64, Mark)>,
    /// The coalitions' colour slots so far.
    #[serde(skip)]
    colours: Colours,
}

/// The colour slots of a sequence of scenes, as they are produced: a coalition alive in the
/// previous scene keeps its slot; a new one takes its own ([`SceneCoalition::own_colour`]) if no
/// other alive holds it, else the lowest slot none holds. So a coalition keeps one colour all its
/// life, and the coalitions of one scene never share one (however many there are). Every
/// consumer of a [`SceneSource`] colours through one: [`Timeline::push`] and
/// [`super::FrameSchedule::feed`].
///
/// [`SceneCoalition::own_colour`]: super::SceneCoalition::own_colour
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Colours(std::collections::BTreeMap<TaskId, u32>);

impl Colours {
    /// Colours `scene`'s coalitions, the next scene of the sequence.
    pub fn assign(&mut self, scene: &mut Scene) {
        let alive: std::collections::BTreeSet<TaskId> =
            scene.coalitions.iter().map(|c| c.task).collect();
        self.0.retain(|t, _| alive.contains(t));
        for c in &mut scene.coalitions {
            if let Some(&slot) = self.0.get(&c.task) {
                c.colour = slot;
                continue;
            }
            let held: std::collections::BTreeSet<u32> = self.0.values().copied().collect();
            let own = super::SceneCoalition::own_colour(c.task);
            c.colour = if held.contains(&own) {
                (0..).find(|s| !held.contains(s)).unwrap_or(own)
            } else {
                own
            };
            self.0.insert(c.task, c.colour);
        }
    }
}

crate::names::closed_set! {
    /// What a bookmark on the time slider marks.
    #[derive(Clone, Copy, Debug, PartialEq, Eq)]
    pub enum Mark {
        /// A target was detected.
        Detection = "detection",
        /// A coalition was agreed.
        Formation = "formation",
        /// A task was executed (completed or short).
        Execution = "execution",
        /// A collision.
        Collision = "collision",
    }
}

impl Timeline {
    /// The index of the last frame at or before `time_s` (the first frame if all are later), or
    /// `None` when there are no frames.
    pub fn index_at(&self, time_s: f64) -> Option<usize> {
        if self.frames.is_empty() {
            return None;
        }
        let after = self.frames.partition_point(|f| f.time_s <= time_s + 1e-9);
        Some(after.saturating_sub(1))
    }

    /// The frame at or before `time_s`.
    pub fn at(&self, time_s: f64) -> Option<&Scene> {
        self.index_at(time_s).map(|i| &self.frames[i])
    }

    /// The positions of UAV `id` over frames `frame + 1 - len ..= frame`, oldest first: the trail
    /// drawn behind it.
    pub fn trail(&self, id: UavId, frame: usize, len: usize) -> Vec<DVec3> {
        let end = (frame + 1).min(self.frames.len());
        let start = end.saturating_sub(len);
        self.frames[start..end]
            .iter()
            .filter_map(|f| f.uav(id).map(|u| u.position))
            .collect()
    }

    /// Appends one produced step, giving its coalitions colour slots distinct from every other
    /// coalition alive beside them ([`Colours`]).
    pub fn push(&mut self, mut step: Step) {
        self.colours.assign(&mut step.scene);
        self.events.extend(step.events);
        self.marks.extend(step.marks);
        self.credits.push((step.scene.time_s, step.credits));
        self.trust.push((step.scene.time_s, step.trust));
        self.evidence.extend(step.evidence);
        self.frames.push(step.scene);
    }

    /// Appends one produced step and forgets the oldest history, so memory is bounded by what is
    /// kept, not by how long the source has run (issue 12, case 10): once `2 × keep` frames are
    /// held the oldest are dropped down to `keep` (with their credits and trust, and the events
    /// before the oldest frame left), and the events are cut to the newest `keep_events` the same
    /// way. Dropping in batches keeps each push O(1) amortised; between drops up to `2 × keep`
    /// frames and `2 × keep_events` events are held.
    pub fn push_bounded(&mut self, step: Step, keep: usize, keep_events: usize) {
        self.push(step);
        let keep = keep.max(1);
        if self.frames.len() >= 2 * keep {
            let excess = self.frames.len() - keep;
            self.frames.drain(..excess);
            self.credits.drain(..excess);
            self.trust.drain(..excess);
            let first_s = self.frames[0].time_s;
            let before = self.events.partition_point(|(t, _)| *t < first_s - 1e-9);
            self.events.drain(..before);
            let before = self.marks.partition_point(|(t, _)| *t < first_s - 1e-9);
            self.marks.drain(..before);
            let before = self.evidence.partition_point(|(t, _)| *t < first_s - 1e-9);
            self.evidence.drain(..before);
        }
        if self.events.len() >= 2 * keep_events.max(1) {
            let excess = self.events.len() - keep_events.max(1);
            self.events.drain(..excess);
        }
    }
}

/// One step a [`SceneSource`] produces: a scene, what happened since the previous one, and the
/// credits after it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Step {
    /// The scene.
    pub scene: Scene,
    /// `(time_s, message)` events since the previous step.
    pub events: Vec<(f64, String)>,
    /// Bookmarks since the previous step.
    pub marks: Vec<(f64, Mark)>,
    /// Every UAV's credit after the step, ascending by UAV.
    pub credits: Vec<(UavId, f64)>,
    /// Every UAV's trust after the step, ascending by UAV.
    pub trust: Vec<(UavId, f64)>,
    /// `(time_s, evidence)`: the trust evidence members gained since the previous step.
    pub evidence: Vec<(f64, Evidence)>,
}

/// What one member's execution taught the fleet about it (MODEL.md §7b): what the window's hover
/// card and trust chart show.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Evidence {
    /// The member.
    pub uav: UavId,
    /// `o`: the share of its commitment it delivered.
    pub delivered: f64,
    /// `w`: the evidence weight (`o`, or 0 when the shortfall was its).
    pub w: f64,
    /// Whether the task fell short on a type its full delivery would have met.
    pub theirs: bool,
}

impl Evidence {
    /// `delivered 50 % · w 0.00, the shortfall was its`.
    pub fn describe(&self) -> String {
        format!(
            "delivered {:.0} % · w {:.2}{}",
            100.0 * self.delivered,
            self.w,
            if self.theirs {
                ", the shortfall was its"
            } else {
                ""
            }
        )
    }
}

/// Produces steps one at a time, so the window can play a simulation while it runs.
pub trait SceneSource {
    /// The next step, `Ok(None)` when the source is exhausted.
    fn next_step(&mut self) -> Result<Option<Step>, SourceError>;

    /// Whether consecutive frames are one continuous flight (trails make sense) rather than
    /// independent draws (rounds mode).
    fn continuous(&self) -> bool;
}

/// Why a source could not produce its next step.
#[derive(Debug, thiserror::Error)]
pub enum SourceError {
    /// The coalition game failed.
    #[error(transparent)]
    Game(#[from] crate::game::GameError),
    /// The relay beamformer failed.
    #[error("relay powers for task {task}: {error}")]
    Comms {
        /// The coalition's task.
        task: TaskId,
        /// The solver's error.
        error: crate::comms::CommsError,
    },
    /// The simulation behind the source stopped on an error.
    #[error(transparent)]
    Simulation(Box<dyn std::error::Error + Send + Sync>),
}

/// Drains `source` into a timeline, stopping after `max_steps` steps.
pub fn collect(source: &mut dyn SceneSource, max_steps: usize) -> Result<Timeline, SourceError> {
    let mut t = Timeline::default();
    while t.frames.len() < max_steps {
        match source.next_step()? {
            Some(s) => t.push(s),
            None => break,
        }
    }
    Ok(t)
}

#[cfg(test)]
mod tests {
    use super::*;
    #[allow(unused_imports)]
    use crate::model::{TaskId, UavId};

    #[test]
    fn index_at_picks_the_frame_at_or_before() {
        let mut t = Timeline::default();
        for i in 1..=3 {
            let mut s = Scene::synthetic_swarm(3);
            s.time_s = i as f64;
            t.frames.push(s);
        }
        assert_eq!(t.index_at(0.5), Some(0));
        assert_eq!(t.index_at(2.0), Some(1));
        assert_eq!(t.index_at(2.5), Some(1));
        assert_eq!(t.index_at(9.0), Some(2));
        assert_eq!(t.trail(UavId(1), 2, 2).len(), 2);
        assert_eq!(Timeline::default().index_at(1.0), None);
    }

    /// A step whose scene holds the coalitions of `tasks` (the synthetic swarm's, renumbered).
    fn step_with(tasks: &[u32]) -> Step {
        let mut scene = Scene::synthetic_swarm(1000);
        scene.coalitions.truncate(tasks.len());
        for (c, &k) in scene.coalitions.iter_mut().zip(tasks) {
            c.task = TaskId(k);
            c.colour = crate::scene::SceneCoalition::own_colour(c.task);
        }
        Step {
            scene,
            events: vec![],
            marks: vec![],
            credits: vec![],
            trust: vec![],
            evidence: vec![],
        }
    }

    #[test]
    fn coalitions_alive_together_never_share_a_colour_and_each_keeps_its_own() {
        let mut t = Timeline::default();
        t.push(step_with(&[3, 13]));
        let colours = |t: &Timeline| -> Vec<(u32, u32)> {
            let s = t.frames.last().unwrap();
            s.coalitions
                .iter()
                .map(|c| (c.task.get(), c.colour))
                .collect()
        };
        // S3 takes its own slot (2); S13 would too, so it takes the lowest free one.
        assert_eq!(colours(&t), vec![(3, 2), (13, 0)]);
        // S13 keeps slot 0 after S3 is gone; a new S1 (own slot 0) moves aside, S23 takes 2.
        t.push(step_with(&[13, 1, 23]));
        assert_eq!(colours(&t), vec![(13, 0), (1, 1), (23, 2)]);
        // Sixty coalitions at once: sixty colours.
        let many: Vec<u32> = (1..=60).map(|k| k * 10).collect();
        t.push(step_with(&many));
        let s = t.frames.last().unwrap();
        assert!(s.coalitions.len() >= 50, "{}", s.coalitions.len());
        let distinct: std::collections::BTreeSet<u32> =
            s.coalitions.iter().map(|c| c.colour).collect();
        assert_eq!(distinct.len(), s.coalitions.len());
    }
}
