//! `covey render` (PNG frames offscreen, or `--bench`) and `covey view` (the window): the scene
//! source from the flags, the frame schedule, and what is printed.

use crate::args::{RenderArgs, SourceMode};
use crate::frames::{check_time, fit, options, source, Rerun};
use crate::interrupt::Stop;
use crate::{load_scenario, BadInput};
use covey::io::Staged;
use covey::render::{self, Framing, Gpu, Headless};
use covey::scenario::provenance::{Invocation, RunRecord, RUN_JSON};
use covey::scene::{self, FrameSchedule, When};

/// `--at` and `--every`, checked before anything is flown.
fn check_times(a: &RenderArgs) -> anyhow::Result<()> {
    if let Some(t) = a.at {
        check_time(t, "--at")?;
    }
    if let Some(e) = a.every {
        check_time(e, "--every")?;
        if e <= 0.0 {
            return Err(BadInput("--every must be > 0 seconds".into()).into());
        }
    }
    Ok(())
}

/// The output `a` writes (a folder, a video or a PNG) is not its scenario and holds it not.
fn refuse_output_over_input(a: &RenderArgs) -> anyhow::Result<()> {
    let Some(input) = &a.source.scenario else {
        return Ok(());
    };
    match (&a.out_dir, &a.video) {
        (Some(d), _) => crate::refuse_output_over_input(input, d, "--out-dir"),
        (None, Some(v)) => crate::refuse_output_over_input(input, v, "--video"),
        (None, None) => crate::refuse_output_over_input(input, &a.out, "--out"),
    }
}

/// `covey render`; `rerun` in place of the command line's scenario (`covey rerun`).
pub fn render(a: RenderArgs, rerun: Option<Rerun>) -> anyhow::Result<()> {
    // Validate everything the input can get wrong before touching the GPU.
    if a.bench {
        return bench(a.size.px);
    }
    check_times(&a)?;
    refuse_output_over_input(&a)?;
    if a.video.is_some() {
        return crate::video::render_video(a);
    }
    if a.every.is_some() && a.out_dir.is_none() {
        return Err(BadInput(
            "--every needs --out-dir DIR (a PNG sequence) or --video FILE".into(),
        )
        .into());
    }
    // Without --every, one frame at --at: fly no further than that.
    let at = a.at;
    let (mut src, scenario) = source(&a.source, rerun.as_ref().map(|r| &r.scenario), at, false)?;
    if let Some(every) = a.every {
        crate::frames::check_frames(&a.source, &scenario, every)?;
    }
    let when =
        match (a.every, at) {
            (Some(every), _) => When::Every(every),
            (None, Some(t)) => When::At(t),
            (None, None) => return Err(BadInput(
                "render needs --at SECS (one frame at that time) or --every SECS --out-dir DIR \
                 (a frame sequence)"
                    .into(),
            )
            .into()),
        };
    let opts = options(&a.source, src.continuous());
    let gpu = Gpu::headless()?;
    let size = fit(&a.size, &gpu)?;
    let mut out = Headless::new(gpu, size);
    let mut schedule = FrameSchedule::new(when, opts.trail_frames + 1);
    // The frames folder is written whole: staged under the frames' numbers, named once their
    // count is known (zero-padded to it), put in place at the end.
    let staged = match &a.out_dir {
        Some(d) => Some(Staged::new(d, scene::FRAME_FILES)?),
        None => None,
    };
    // Only a frames folder catches SIGINT/SIGTERM (a single PNG is done in one go).
    let stop = match &staged {
        Some(_) => Some(Stop::catch()?),
        None => None,
    };
    let asked = || stop.as_ref().is_some_and(Stop::asked);
    let path = |n: usize| match &staged {
        Some(st) => st.path(&format!("{n}.png")),
        None => a.out.clone(),
    };
    let mut last_s = 0.0;
    // The time of the last scene the source produced: a mission that ends before --at (every
    // target done) has no frame there.
    let mut source_end_s = 0.0;
    loop {
        if asked() {
            break;
        }
        let next = src.next_step()?.map(|s| s.scene);
        if let Some(scene) = &next {
            source_end_s = scene.time_s;
        }
        let end = next.is_none();
        if let (true, Some(t), SourceMode::Mission) = (end, at, a.source.mode) {
            if t > source_end_s + a.source.frame_s + 1e-9 {
                return Err(BadInput(format!(
                    "--at {t} s is past the end of the mission at {source_end_s:.3} s (it ends \
                     at mission.duration_s or once every target is done); choose --at ≤ \
                     {source_end_s:.3}"
                ))
                .into());
            }
        }
        let due = schedule.feed(next).map_err(|e| BadInput(e.to_string()))?;
        // One still frames its moment; a sequence keeps one view of the field.
        let framing = if staged.is_some() {
            Framing::Field
        } else {
            Framing::Action
        };
        for n in due.numbers.clone() {
            let (scene, history) = due.frames.split_last().expect("a frame to draw");
            note_unfollowed(staged.is_none(), a.source.camera, scene);
            out.png(scene, history, (a.source.camera, framing), opts, &path(n))?;
            last_s = scene.time_s;
        }
        if end {
            break;
        }
    }
    let adapter = out.gpu.adapter_summary();
    if let Some(st) = staged {
        let argv = rerun.map(|r| r.render_argv);
        finish_frames(st, &a, &scenario, argv, schedule.due_so_far())?;
    }
    match &a.out_dir {
        Some(d) => outln!(
            "wrote {} frames ({}x{}) to {} on {adapter}",
            schedule.due_so_far(),
            size[0],
            size[1],
            d.display(),
        )?,
        None => outln!(
            "wrote {} ({}x{}, t = {last_s} s) on {adapter}",
            a.out.display(),
            size[0],
            size[1],
        )?,
    }
    if let (Some(d), Some(stop)) = (&a.out_dir, &stop) {
        stop.check(|| format!("{} holds the frames drawn until then", d.display()))?;
    }
    Ok(())
}

/// Puts the staged frames folder in place: the frames named by their number zero-padded to
/// `count`, and its `run.json`.
fn finish_frames(
    st: Staged,
    a: &RenderArgs,
    scenario: &covey::scenario::Scenario,
    render_argv: Option<Vec<String>>,
    count: usize,
) -> anyhow::Result<()> {
    for n in 0..count {
        st.rename(&format!("{n}.png"), &scene::frame_file_name(n, count))?;
    }
    let record = RunRecord::new(
        scenario,
        Invocation::Render {
            every_s: a.every.unwrap_or(0.0),
            frames: count,
            render_argv: render_argv.unwrap_or_else(crate::run::argv),
        },
        crate::run::argv(),
    );
    st.write(RUN_JSON, record.json())?;
    st.commit()?;
    Ok(())
}

/// `covey render --bench`: frames per second of the paper scene and two synthetic swarms.
fn bench(size: [u32; 2]) -> anyhow::Result<()> {
    let mut out = Headless::new(Gpu::headless()?, size);
    let paper = load_scenario("paper")?;
    let mut src = covey::rounds::RoundScenes::new(paper, covey::game::Method::MergeSplit, 1);
    let timeline = scene::collect(&mut src, 1)?;
    outln!(
        "covey render --bench: {}x{} offscreen, readback included, on {}",
        size[0],
        size[1],
        out.gpu.adapter_summary()
    )?;
    let cases = [
        ("paper, round 1".to_string(), timeline.frames[0].clone(), 60),
        (
            "swarm 1 000".to_string(),
            scene::Scene::synthetic_swarm(1_000),
            40,
        ),
        (
            "swarm 10 000".to_string(),
            scene::Scene::synthetic_swarm(10_000),
            10,
        ),
    ];
    outln!(
        "{:<16} {:>7} {:>7} {:>7} {:>10} {:>8}",
        "scene",
        "UAVs",
        "beams",
        "frames",
        "ms/frame",
        "fps"
    )?;
    for (name, scene, frames) in cases {
        let r = render::bench::time_scene(
            &out.gpu,
            &mut out.renderer,
            &out.target,
            &name,
            &scene,
            frames,
        )?;
        outln!(
            "{:<16} {:>7} {:>7} {:>7} {:>10.1} {:>8.1}",
            r.name,
            r.uavs,
            r.beams,
            r.frames,
            r.secs_per_frame * 1e3,
            r.fps()
        )?;
    }
    Ok(())
}

/// `covey view`.
#[cfg(feature = "window")]
pub fn view(a: crate::args::ViewArgs) -> anyhow::Result<()> {
    if let Some(t) = a.at {
        check_time(t, "--at")?;
    }
    if a.frames == Some(0) {
        return Err(BadInput("--frames must be at least 1".into()).into());
    }
    let (src, scenario) = source(&a.source, None, a.at, true)?;
    let opts = options(&a.source, src.continuous());
    let about = &scenario.file().scenario.description;
    let title = if about.is_empty() {
        format!("covey view · {}", scenario.name())
    } else {
        format!("covey view · {} — {about}", scenario.name())
    };
    let about = if about.is_empty() {
        format!("scenario `{}`", scenario.name())
    } else {
        format!("scenario `{}`: {about}", scenario.name())
    };
    covey::window::run(covey::window::ViewConfig {
        title,
        about,
        source: src,
        size: a.size.px,
        camera: a.source.camera,
        options: opts,
        start_time_s: a.at,
        screenshot: a.screenshot.zip(a.frames),
    })?;
    Ok(())
}

/// Says on stderr when a `still`'s `follow:K` camera has no coalition K to follow at its time
/// (the frame is then drawn with the default orbit), and which coalitions there are.
fn note_unfollowed(still: bool, camera: render::CameraPreset, scene: &scene::Scene) {
    let (true, render::CameraPreset::Follow { task }) = (still, camera) else {
        return;
    };
    if scene.coalition(task).is_some() {
        return;
    }
    let formed: Vec<String> = scene
        .coalitions
        .iter()
        .take(12)
        .map(|c| format!("S{}", c.task))
        .collect();
    let more = scene.coalitions.len().saturating_sub(formed.len());
    let list = match (formed.is_empty(), more) {
        (true, _) => "there is none at that time".to_string(),
        (false, 0) => format!("those formed are {}", formed.join(", ")),
        (false, n) => format!("those formed include {} and {n} more", formed.join(", ")),
    };
    eprintln!(
        "note: --camera follow:{task}: no coalition S{task} (task {task}) at t = {:.1} s ({list}); \
         the frame is drawn with the default orbit camera",
        scene.time_s
    );
}
