//! `covey render --every S --video out.gif|out.mp4|out.webm`: the frames of `--every` streamed
//! into one animation, each with the latest event along its bottom.

use crate::args::RenderArgs;
use crate::frames::{fit, options, source};
use crate::interrupt::Stop;
use crate::BadInput;
use covey::render::{Framing, Gpu, Headless, VideoFormat, VideoWriter};
use covey::scene::{FrameSchedule, When};
use std::collections::VecDeque;

/// How many recent events are kept to caption the frames.
const EVENTS_KEPT: usize = 256;

/// `covey render … --video FILE`.
pub fn render_video(a: RenderArgs) -> anyhow::Result<()> {
    let path = a.video.clone().expect("called with --video");
    VideoFormat::of(&path).map_err(|e| BadInput(e.to_string()))?;
    if !(a.fps.is_finite() && a.fps > 0.0 && a.fps <= 120.0) {
        return Err(BadInput(format!(
            "--fps: expected frames per second in (0, 120], got {}",
            a.fps
        ))
        .into());
    }
    let every = match (a.every, a.speed) {
        (Some(e), None) => e,
        (None, Some(s)) if s.is_finite() && s > 0.0 => s / a.fps,
        (None, Some(s)) => {
            return Err(BadInput(format!("--speed: expected sim-seconds per video second > 0, got {s}")).into())
        }
        _ => {
            return Err(BadInput(
                "--video needs --every SECS (sim-seconds between frames) or --speed X (sim-seconds per video second)"
                    .into(),
            )
            .into())
        }
    };
    let (mut src, scenario) = source(&a.source, None, None, false)?;
    crate::frames::check_frames(&a.source, &scenario, every)?;
    let opts = options(&a.source, src.continuous());
    let gpu = Gpu::headless()?;
    let size = fit(&a.size, &gpu)?;
    let adapter = gpu.adapter_summary();
    let mut out = Headless::new(gpu, size);
    let mut video = VideoWriter::create(&path, size, a.fps)?;
    let mut schedule = FrameSchedule::new(When::Every(every), opts.trail_frames + 1);
    let stop = Stop::catch()?;
    let mut events: VecDeque<(f64, String)> = VecDeque::new();
    loop {
        if stop.asked() {
            break;
        }
        let next = src.next_step()?;
        let end = next.is_none();
        let scene = next.map(|step| {
            events.extend(step.events);
            while events.len() > EVENTS_KEPT {
                events.pop_front();
            }
            step.scene
        });
        let due = schedule.feed(scene).map_err(|e| BadInput(e.to_string()))?;
        for _ in due.numbers.clone() {
            let (scene, history) = due.frames.split_last().expect("a frame to draw");
            let caption = events
                .iter()
                .rev()
                .find(|(t, _)| *t <= scene.time_s + 1e-9)
                .map(|(t, m)| format!("{t:.1} s  {m}"));
            let px = out.rgba(
                scene,
                history,
                (a.source.camera, Framing::Field),
                opts,
                caption.as_deref(),
            )?;
            video.push(&px)?;
        }
        if end {
            break;
        }
    }
    stop.check(|| "no video was written (an interrupted video is not kept)".into())?;
    let frames = video.finish()?;
    outln!(
        "wrote {} ({frames} frames, {}x{}, {} fps, a frame every {every:.3} sim-s) on {adapter}",
        path.display(),
        size[0],
        size[1],
        a.fps
    )?;
    Ok(())
}
