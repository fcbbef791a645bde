//! Playback state of the window: the scene source, the newest part of the timeline produced so
//! far ([`kept_frames`]), the clock, the camera and the draw options the panels toggle. Plain
//! state, no wgpu or winit.

use crate::model::UavId;
use crate::render::{Camera, CameraPreset, DrawOptions, Frame, Framing};
use crate::scene::{Evidence, Scene, SceneSource, SourceError, Timeline};
use std::path::PathBuf;

/// Playback and UI state.
pub(super) struct Player {
    pub(super) source: Box<dyn SceneSource>,
    pub(super) exhausted: bool,
    pub(super) timeline: Timeline,
    pub(super) time_s: f64,
    pub(super) playing: bool,
    pub(super) speed: f64,
    pub(super) options: DrawOptions,
    pub(super) camera: Camera,
    pub(super) preset: CameraPreset,
    pub(super) camera_placed: bool,
    pub(super) selected: Option<UavId>,
    pub(super) screenshot: Option<(PathBuf, u32)>,
    pub(super) frames_drawn: u32,
    /// What the scenario shows (its `description`), under the panel's heading.
    pub(super) about: String,
    /// Frames the timeline keeps ([`kept_frames`] of the first scene; 0 before it).
    pub(super) keep: usize,
    /// The coalition whose "why" the panel shows (its task).
    pub(super) coalition: Option<crate::model::TaskId>,
    /// The formation step of that coalition the panel points at.
    pub(super) why_step: usize,
    /// Whether the side panel is shown.
    pub(super) panel_open: bool,
    /// Whether the event log is shown.
    pub(super) log_open: bool,
    /// The area the panels leave, where the 3-D view is drawn, egui points (set every frame).
    pub(super) view: egui::Rect,
}

/// Scene items (UAVs, targets and coalition members) the window's history may hold. A kept
/// frame of the paper scenario (16 items) measured about 40 KB of resident memory with its
/// credits, trust, strings and the allocator's overhead, so this is some 250 MB at most (twice
/// this held between drops) and far less for small scenes, which [`MAX_KEPT_FRAMES`] caps.
pub const KEPT_ITEMS: usize = 100_000;

/// At most this many frames are kept for the time slider, however small the scene.
pub const MAX_KEPT_FRAMES: usize = 500;

/// Events kept for the event log panel (the newest).
pub const KEPT_EVENTS: usize = 10_000;

/// How many frames the window keeps behind the newest, for its time slider and trails
/// (issue 12, case 10: memory bounded by what is drawn, not by history): [`KEPT_ITEMS`] shared
/// out over a scene like `first`, at most [`MAX_KEPT_FRAMES`] and never fewer than a trail needs.
/// The timeline holds between this and twice this ([`crate::scene::Timeline::push_bounded`]).
pub fn kept_frames(first: &Scene, trail_frames: usize) -> usize {
    let items = first.uavs.len()
        + first.targets.len()
        + first
            .coalitions
            .iter()
            .map(|c| c.members.len() + 1)
            .sum::<usize>();
    (KEPT_ITEMS / items.max(1)).clamp(trail_frames + 1, MAX_KEPT_FRAMES.max(trail_frames + 1))
}

impl Player {
    /// A paused player of `source` with `options`, nothing produced yet (the window's and the
    /// tests' starting point).
    pub(super) fn new(
        source: Box<dyn SceneSource>,
        options: DrawOptions,
        preset: CameraPreset,
    ) -> Player {
        Player {
            source,
            exhausted: false,
            timeline: Timeline::default(),
            time_s: 0.0,
            playing: false,
            speed: 1.0,
            options,
            camera: Camera::preset(
                CameraPreset::default(),
                Framing::Field,
                &Scene::synthetic_swarm(1),
                1.0,
            ),
            preset,
            camera_placed: false,
            selected: None,
            screenshot: None,
            frames_drawn: 0,
            about: String::new(),
            keep: 0,
            coalition: None,
            why_step: 0,
            panel_open: true,
            log_open: true,
            view: egui::Rect::NOTHING,
        }
    }

    /// Pulls steps until a frame at or after `time_s` exists (at most `budget` steps).
    pub(super) fn produce_until(&mut self, time_s: f64, budget: usize) -> Result<(), SourceError> {
        for _ in 0..budget {
            if self.exhausted
                || self
                    .timeline
                    .frames
                    .last()
                    .is_some_and(|f| f.time_s >= time_s - 1e-9)
            {
                break;
            }
            match self.source.next_step()? {
                Some(s) => {
                    if self.keep == 0 {
                        self.keep = kept_frames(&s.scene, self.options.trail_frames);
                    }
                    self.timeline.push_bounded(s, self.keep, KEPT_EVENTS);
                }
                None => self.exhausted = true,
            }
        }
        Ok(())
    }

    pub(super) fn index(&self) -> Option<usize> {
        self.timeline.index_at(self.time_s)
    }

    pub(super) fn step_forward(&mut self) -> Result<(), SourceError> {
        let i = self.index().map_or(0, |i| i + 1);
        if i >= self.timeline.frames.len() && !self.exhausted {
            self.produce_until(f64::INFINITY, 1)?;
        }
        if let Some(f) = self.timeline.frames.get(i) {
            self.time_s = f.time_s;
        }
        Ok(())
    }

    /// Advances the playback clock by `dt` wall seconds (times the speed) when playing,
    /// producing the frames that needs; stops at the end of an exhausted source.
    pub(super) fn advance(&mut self, dt: f64) -> Result<(), SourceError> {
        if !self.playing {
            return Ok(());
        }
        self.time_s += dt * self.speed;
        self.produce_until(self.time_s, 4)?;
        let last = self.timeline.frames.last().map(|f| f.time_s);
        if self.exhausted && last.is_some_and(|l| self.time_s > l) {
            self.time_s = last.unwrap_or(0.0);
            self.playing = false;
        }
        Ok(())
    }

    /// Places the camera on its preset for frame `idx` at a view of `aspect` (width / height),
    /// unless already placed.
    pub(super) fn place_camera(&mut self, idx: usize, aspect: f32) {
        if self.camera_placed {
            return;
        }
        let scene = &self.timeline.frames[idx];
        self.camera = Camera::preset(self.preset, Framing::Field, scene, aspect);
        self.camera_placed = true;
    }

    /// The UAV of frame `idx` drawn nearest to `at` (window points), within 14 points, in the
    /// 3-D view.
    pub(super) fn uav_at(&self, idx: usize, at: egui::Pos2) -> Option<UavId> {
        let view = self.view;
        if !view.contains(at) {
            return None;
        }
        let size = [view.width(), view.height()];
        let m = self.camera.clip_from_world(size[0] / size[1].max(1.0));
        let local = at - view.min.to_vec2();
        self.timeline.frames[idx]
            .uavs
            .iter()
            .filter_map(|u| {
                crate::render::labels::project(m, u.position.as_vec3(), size)
                    .map(|q| (u.id, q.distance(local)))
            })
            .filter(|(_, d)| *d < 14.0)
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(id, _)| id)
    }

    /// UAV `id`'s trust after frame `idx`, when the source reports it.
    pub(super) fn trust_of(&self, idx: usize, id: UavId) -> Option<f64> {
        self.timeline
            .trust
            .get(idx)
            .and_then(|(_, v)| v.iter().find(|x| x.0 == id))
            .map(|x| x.1)
    }

    /// UAV `id`'s latest trust evidence at or before frame `idx`, with its time.
    pub(super) fn evidence_of(&self, idx: usize, id: UavId) -> Option<(f64, Evidence)> {
        let now = self.timeline.frames.get(idx)?.time_s;
        self.timeline
            .evidence
            .iter()
            .rev()
            .find(|(t, e)| *t <= now + 1e-9 && e.uav == id)
            .copied()
    }

    /// Frame `idx` as drawn now: its scene, the frames before it, the camera, the options and
    /// the selection.
    pub(super) fn frame(&self, idx: usize) -> Frame<'_> {
        Frame {
            scene: &self.timeline.frames[idx],
            history: &self.timeline.frames[..idx],
            camera: self.camera,
            options: self.options,
            selected: self.selected,
            caption: None,
        }
    }
}
