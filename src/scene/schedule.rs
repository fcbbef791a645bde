//! Which frames `covey render --at/--every` draws, and the earlier frames kept for their trails.
//!
//! Scenes are fed in as a source produces them, so a long mission or a large swarm is never held in
//! memory whole: only the newest `keep` scenes stay. The frame drawn for a due time `t` is the last
//! scene at or before `t` (the first one if all are later); a due time is answered once the next
//! scene lies past it, or the source has ended. Plain data in, plain data out: no GPU, no files.

use super::{Colours, Scene};
use crate::io::Contents;
use std::ops::Range;

/// The files of a `covey render --out-dir` folder: `frame_<digits>.png` and `run.json`.
pub const FRAME_FILES: Contents = Contents::Numbered {
    prefix: "frame_",
    ext: ".png",
    also: &["run.json"],
};

/// The file name of frame `number` (0-based) of `count`: `frame_0001.png` on, the number
/// zero-padded to the digits of `count` (at least four), so the names sort in frame order
/// (`frame_09999.png` before `frame_10000.png`). `covey render --every` learns `count` only at
/// the end, so it stages its frames under their numbers and names them once all are drawn.
pub fn frame_file_name(number: usize, count: usize) -> String {
    let width = count.max(number + 1).to_string().len().max(4);
    format!("frame_{:0width$}.png", number + 1)
}

/// When frames are due.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum When {
    /// One frame at this time, seconds (earlier than the first scene: the first scene).
    At(f64),
    /// A frame every this many seconds from the first scene's time on.
    Every(f64),
}

/// The frames due after one [`FrameSchedule::feed`]: each number in `numbers` (0-based, in order)
/// is drawn from `frames`, whose last scene is the one to draw and the rest its trail history.
#[derive(Clone, Debug)]
pub struct Due<'a> {
    /// The numbers of the frames due now (`0..0` when none).
    pub numbers: Range<usize>,
    /// The scenes kept, oldest first; the last is the one drawn.
    pub frames: &'a [Scene],
}

/// The source ended before producing a single scene.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[error("the scenario produced no frames")]
pub struct NoFrames;

/// Decides, scene by scene, which frames are due and keeps the scenes their trails need.
#[derive(Clone, Debug)]
pub struct FrameSchedule {
    when: When,
    keep: usize,
    frames: Vec<Scene>,
    first_s: f64,
    pending: Option<Scene>,
    due: usize,
    colours: Colours,
}

impl FrameSchedule {
    /// A schedule for `when` that keeps the newest `keep` scenes (at least one).
    pub fn new(when: When, keep: usize) -> Self {
        FrameSchedule {
            when,
            keep: keep.max(1),
            frames: Vec::with_capacity(keep + 1),
            first_s: 0.0,
            pending: None,
            due: 0,
            colours: Colours::default(),
        }
    }

    /// How many frames have been due so far.
    pub fn due_so_far(&self) -> usize {
        self.due
    }

    /// The time frame `n` is due at, or `None` when there is no frame `n`.
    fn due_time(&self, n: usize) -> Option<f64> {
        match self.when {
            When::Every(every) => Some(self.first_s + n as f64 * every),
            When::At(t) => (n == 0).then(|| t.max(self.frames[0].time_s)),
        }
    }

    /// Feeds the source's next scene (`None` once it has ended; its coalitions get their colour
    /// slots, [`Colours`]) and says which frames are due now, drawn from the scenes before
    /// `next`; `next` joins them on the following call.
    pub fn feed(&mut self, mut next: Option<Scene>) -> Result<Due<'_>, NoFrames> {
        if let Some(scene) = next.as_mut() {
            self.colours.assign(scene);
        }
        if let Some(p) = self.pending.take() {
            self.frames.push(p);
            if self.frames.len() > self.keep {
                self.frames.remove(0);
            }
        }
        let start = self.due;
        if self.frames.is_empty() {
            let first = next.ok_or(NoFrames)?;
            self.first_s = first.time_s;
            self.frames.push(first);
            return Ok(Due {
                numbers: start..start,
                frames: &self.frames,
            });
        }
        let newest = self.frames.last().map_or(0.0, |f| f.time_s);
        while let Some(t) = self.due_time(self.due) {
            let answered = match &next {
                Some(n) => n.time_s > t + 1e-9,
                None => newest + 1e-9 >= t || matches!(self.when, When::At(_)),
            };
            if !answered {
                break;
            }
            self.due += 1;
        }
        self.pending = next;
        Ok(Due {
            numbers: start..self.due,
            frames: &self.frames,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Feeds scenes at `times` and returns (frame number, time drawn, scenes kept) per due frame.
    fn run(when: When, keep: usize, times: &[f64]) -> Result<Vec<(usize, f64, usize)>, NoFrames> {
        let mut s = FrameSchedule::new(when, keep);
        let mut drawn = Vec::new();
        let mut scenes = times.iter().map(|&t| {
            let mut s = Scene::synthetic_swarm(2);
            s.time_s = t;
            s
        });
        loop {
            let next = scenes.next();
            let end = next.is_none();
            let due = s.feed(next)?;
            for n in due.numbers {
                let last = due.frames.last().map_or(f64::NAN, |f| f.time_s);
                drawn.push((n, last, due.frames.len()));
            }
            if end {
                return Ok(drawn);
            }
        }
    }

    #[test]
    fn every_draws_the_last_scene_at_or_before_each_due_time() {
        // Scenes at 0..=5 s, a frame every 2 s: due at 0, 2, 4 (6 is past the last scene).
        let times = [0.0, 1.0, 2.0, 3.0, 4.0, 5.0];
        let drawn = run(When::Every(2.0), 3, &times).unwrap();
        assert_eq!(drawn, [(0, 0.0, 1), (1, 2.0, 3), (2, 4.0, 3)]);
        // Every 1.5 s from 0: due at 0, 1.5 (drawn from 1), 3, 4.5 (drawn from 4).
        let drawn = run(When::Every(1.5), 2, &times).unwrap();
        let at: Vec<f64> = drawn.iter().map(|d| d.1).collect();
        assert_eq!(at, [0.0, 1.0, 3.0, 4.0]);
    }

    #[test]
    fn frame_names_are_padded_to_the_count_and_sort_in_order() {
        assert_eq!(frame_file_name(0, 1), "frame_0001.png");
        assert_eq!(frame_file_name(9998, 9999), "frame_9999.png");
        assert_eq!(frame_file_name(9998, 10_000), "frame_09999.png");
        assert_eq!(frame_file_name(9999, 10_000), "frame_10000.png");
        for count in [1, 9, 10, 9_999, 10_000, 123_456] {
            let names: Vec<String> = (0..count).map(|n| frame_file_name(n, count)).collect();
            assert!(names.windows(2).all(|w| w[0] < w[1]), "count {count}");
            assert!(names.iter().all(|n| FRAME_FILES.owns(n)));
        }
    }

    #[test]
    fn at_draws_one_frame_and_clamps_to_the_first_scene() {
        let times = [1.0, 2.0, 3.0];
        assert_eq!(run(When::At(2.5), 41, &times).unwrap(), [(0, 2.0, 2)]);
        assert_eq!(run(When::At(0.5), 41, &times).unwrap(), [(0, 1.0, 1)]);
        // Past the last scene: the last scene, once the source has ended.
        assert_eq!(run(When::At(9.0), 2, &times).unwrap(), [(0, 3.0, 2)]);
        assert_eq!(run(When::At(1.0), 2, &[]), Err(NoFrames));
    }

    /// `render` and `--video` draw from the schedule, not a timeline: the scenes fed get their
    /// colour slots there too, so S3 and S13 alive together do not share one.
    #[test]
    fn fed_scenes_get_distinct_colour_slots() {
        let mut scene = Scene::synthetic_swarm(30);
        scene.coalitions.truncate(2);
        scene.coalitions[0].task = crate::model::TaskId(3);
        scene.coalitions[1].task = crate::model::TaskId(13);
        for c in &mut scene.coalitions {
            c.colour = crate::scene::SceneCoalition::own_colour(c.task);
        }
        let mut later = scene.clone();
        later.time_s += 1.0;
        let mut s = FrameSchedule::new(When::At(1.0), 2);
        s.feed(Some(scene)).unwrap();
        s.feed(Some(later)).unwrap();
        let due = s.feed(None).unwrap();
        let colours: Vec<u32> = due.frames[1].coalitions.iter().map(|c| c.colour).collect();
        assert_eq!(colours, vec![2, 0]);
    }
}
