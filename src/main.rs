//! The `covey` command line: parse arguments, call the library, map errors to exit codes
//! (0 success, 2 bad input, 1 anything else).

use anyhow::Context as _;
use clap::{Parser, Subcommand};
use covey::game::Method;
use covey::mission::{self, RunOptions};
use covey::scenario::{Approach, CollisionPolicy};
use covey::rounds::{self, RoundsResult};
use covey::scenario::{self, Scenario};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "covey",
    version,
    about = "Coalition formation for heterogeneous UAV networks"
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Print a complete annotated scenario, or check one.
    Scenario {
        /// Print every setting at its default, annotated.
        #[arg(long)]
        defaults: bool,
        #[command(subcommand)]
        action: Option<ScenarioAction>,
    },
    /// Run the paper's operation rounds without physics (MODEL.md §9).
    Rounds {
        /// Scenario file (`paper` for the embedded paper scenario).
        scenario: String,
        /// Number of operation rounds.
        #[arg(long, default_value_t = 30)]
        rounds: u32,
        /// Formation method: merge-split, closest, closest-prune or exhaustive.
        #[arg(long, default_value = "merge-split", value_parser = parse_method)]
        method: Method,
        /// Also run this method on the same draws.
        #[arg(long, value_parser = parse_method)]
        compare: Option<Method>,
        /// Override the scenario's seed.
        #[arg(long)]
        seed: Option<u64>,
        /// Output folder for rounds.csv and credits.csv.
        #[arg(long, default_value = "out/rounds")]
        out: PathBuf,
        /// Print only the summary, not each coalition's table.
        #[arg(long)]
        quiet: bool,
    },
    /// Fly a mission with Rapier physics: search, detection, negotiation, flight, execution.
    /// Writes DIR/events.jsonl, DIR/timeseries.csv and DIR/summary.json.
    Run {
        /// Scenario file (`paper` for the embedded paper scenario).
        scenario: String,
        /// Stop at this sim time, seconds (default: the scenario's mission.duration_s).
        #[arg(long)]
        until: Option<f64>,
        /// Output folder (default: out/<scenario name>).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Formation method: merge-split, closest, closest-prune or exhaustive.
        #[arg(long, default_value = "merge-split", value_parser = parse_method)]
        method: Method,
        /// Override the scenario's seed.
        #[arg(long)]
        seed: Option<u64>,
        /// Override mission.approach: direct or slots.
        #[arg(long, value_parser = parse_approach)]
        approach: Option<Approach>,
        /// Override mission.collisions: count or disable.
        #[arg(long, value_parser = parse_policy)]
        collisions: Option<CollisionPolicy>,
        /// Threads for the per-UAV controller (the output does not depend on it).
        #[arg(long, default_value_t = 1)]
        threads: usize,
        /// Benchmark instead: time the mission against bare Rapier on the same bodies for
        /// --until seconds (default 60) and print the real-time factors; writes nothing.
        #[arg(long)]
        bench: bool,
        /// No progress bar and no summary on stdout.
        #[arg(long)]
        quiet: bool,
    },
    /// Solve one formation problem given as JSON; the coalitions go to stdout as JSON.
    Solve {
        /// The problem (`-` for stdin).
        file: PathBuf,
    },
    /// Solve one relay-beamforming problem given as JSON; the weights go to stdout as JSON.
    Beamform {
        /// The problem.
        file: PathBuf,
    },
    // ---- renderer (issue 5): `render` and `view`; their code is in the block at the end ----
    /// Render frames of a scenario to PNG offscreen (no display needed; Mesa lavapipe works).
    ///
    /// Time: in mission mode (the default) simulated seconds; with `--mode rounds` operation
    /// round r is at t = r seconds, so `--at 3` is round 3.
    #[cfg(feature = "render")]
    Render(Box<RenderArgs>),
    /// Play a scenario in a window: orbit (left drag), pan (right drag), zoom (wheel), egui panels.
    ///
    /// Time: in mission mode (the default) simulated seconds; with `--mode rounds` round r is at
    /// t = r seconds.
    #[cfg(feature = "window")]
    View(Box<ViewArgs>),
    // ---- studies (issue 6): `study paper|collisions|optimality|scale|merge`; block at the end ----
    /// Turn many runs into tables and figures: the paper's §IV, collisions, optimality, scale.
    #[command(subcommand)]
    Study(study_cli::StudyCommand),
}

#[derive(Subcommand)]
enum ScenarioAction {
    /// Validate a scenario file.
    Check {
        /// The file.
        file: PathBuf,
    },
}

fn parse_method(s: &str) -> Result<Method, String> {
    Method::from_name(s).ok_or_else(|| {
        let names: Vec<&str> = Method::ALL.iter().map(|m| m.name()).collect();
        format!("unknown method `{s}`; expected one of {}", names.join(", "))
    })
}

fn parse_approach(s: &str) -> Result<Approach, String> {
    match s {
        "direct" => Ok(Approach::Direct),
        "slots" => Ok(Approach::Slots),
        _ => Err(format!("unknown approach `{s}`; expected direct or slots")),
    }
}

fn parse_policy(s: &str) -> Result<CollisionPolicy, String> {
    match s {
        "count" => Ok(CollisionPolicy::Count),
        "disable" => Ok(CollisionPolicy::Disable),
        _ => Err(format!(
            "unknown collision policy `{s}`; expected count or disable"
        )),
    }
}

struct MissionArgs {
    until: Option<f64>,
    out: PathBuf,
    options: RunOptions,
    bench: bool,
    quiet: bool,
}

fn run_mission(s: &Scenario, a: MissionArgs) -> anyhow::Result<()> {
    if let Some(u) = a.until {
        if !(u.is_finite() && u > 0.0) {
            return Err(BadInput(format!("--until: expected seconds > 0, got {u}")).into());
        }
    }
    if a.options.threads == 0 {
        return Err(BadInput("--threads: expected at least 1".into()).into());
    }
    if a.bench {
        let report = mission::bench(s, a.options, a.until.unwrap_or(60.0))?;
        print!("{}", report.text(s, a.options.threads));
        return Ok(());
    }
    let summary = mission::run_to_dir(s, a.options, a.until, &a.out, !a.quiet)?;
    if !a.quiet {
        print!("{}", summary.text());
        println!(
            "wrote {}, {} and {}",
            a.out.join("events.jsonl").display(),
            a.out.join("timeseries.csv").display(),
            a.out.join("summary.json").display()
        );
    }
    Ok(())
}

/// An error that is the input's fault: exit code 2.
#[derive(Debug)]
struct BadInput(String);

impl std::fmt::Display for BadInput {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for BadInput {}

fn load_scenario(name: &str) -> anyhow::Result<Scenario> {
    scenario::resolve(name).map_err(|e| BadInput(e.to_string()).into())
}

fn read_input(file: &Path) -> anyhow::Result<(String, String)> {
    if file == Path::new("-") {
        let mut s = String::new();
        std::io::Read::read_to_string(&mut std::io::stdin(), &mut s).context("reading stdin")?;
        Ok((s, "<stdin>".into()))
    } else {
        let s = std::fs::read_to_string(file)
            .map_err(|e| BadInput(format!("{}: cannot read: {e}", file.display())))?;
        Ok((s, file.display().to_string()))
    }
}

struct RoundsArgs<'a> {
    scenario: &'a Scenario,
    rounds: u32,
    methods: Vec<Method>,
    out: &'a Path,
    tables: Tables,
}

#[derive(Clone, Copy, PartialEq)]
enum Tables {
    All,
    FirstRound,
    None,
}

fn run_rounds(a: RoundsArgs<'_>) -> anyhow::Result<()> {
    let result: RoundsResult = rounds::run(a.scenario, a.rounds, &a.methods)?;
    for r in &result.coalitions {
        if a.tables == Tables::All || (a.tables == Tables::FirstRound && r.round == 1) {
            println!("{}", rounds::format_table(r, &a.scenario.resources));
        }
    }
    result
        .write(a.out)
        .with_context(|| format!("writing results to {}", a.out.display()))?;
    print!(
        "{}",
        result.summary_text(a.scenario, a.rounds, &a.methods)
    );
    println!(
        "wrote {} and {}",
        a.out.join("rounds.csv").display(),
        a.out.join("credits.csv").display()
    );
    Ok(())
}

fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        None => {
            // The main job: the embedded paper scenario flown as a physics mission.
            let s = load_scenario("paper")?;
            run_mission(
                &s,
                MissionArgs {
                    until: None,
                    out: PathBuf::from("out/paper"),
                    options: RunOptions::default(),
                    bench: false,
                    quiet: false,
                },
            )
        }
        Some(Command::Run {
            scenario,
            until,
            out,
            method,
            seed,
            approach,
            collisions,
            threads,
            bench,
            quiet,
        }) => {
            let mut s = load_scenario(&scenario)?;
            if let Some(seed) = seed {
                s = s.with_seed(seed);
            }
            if let Some(a) = approach {
                s.mission.approach = a;
            }
            if let Some(c) = collisions {
                s.mission.collisions = c;
            }
            let out = out.unwrap_or_else(|| Path::new("out").join(&s.name));
            run_mission(
                &s,
                MissionArgs {
                    until,
                    out,
                    options: RunOptions { method, threads },
                    bench,
                    quiet,
                },
            )
        }
        Some(Command::Scenario { defaults, action }) => match (defaults, action) {
            (true, None) => {
                print!("{}", scenario::DEFAULTS_SCENARIO);
                Ok(())
            }
            (false, Some(ScenarioAction::Check { file })) => {
                let s = load_scenario(&file.display().to_string())?;
                println!(
                    "{}: ok — scenario `{}`, {} resource types, {} UAVs, {} targets",
                    file.display(),
                    s.name,
                    s.resources.len(),
                    s.fleet.len(),
                    s.targets.len()
                );
                Ok(())
            }
            _ => Err(BadInput(
                "use `covey scenario --defaults` or `covey scenario check FILE`".into(),
            )
            .into()),
        },
        Some(Command::Rounds {
            scenario,
            rounds,
            method,
            compare,
            seed,
            out,
            quiet,
        }) => {
            let mut s = load_scenario(&scenario)?;
            if let Some(seed) = seed {
                s = s.with_seed(seed);
            }
            let mut methods = vec![method];
            methods.extend(compare.filter(|c| *c != method));
            run_rounds(RoundsArgs {
                scenario: &s,
                rounds,
                methods,
                out: &out,
                tables: if quiet { Tables::None } else { Tables::All },
            })
        }
        Some(Command::Solve { file }) => {
            let (text, name) = read_input(&file)?;
            let out = covey::json::solve::solve_json(&text, &name).map_err(|e| match e {
                covey::json::solve::SolveError::Game { .. } => anyhow::Error::from(e),
                other => BadInput(other.to_string()).into(),
            })?;
            println!("{}", serde_json::to_string_pretty(&out)?);
            Ok(())
        }
        Some(Command::Study(c)) => study_cli::run(c),
        #[cfg(feature = "render")]
        Some(Command::Render(a)) => render_cli::render(*a),
        #[cfg(feature = "window")]
        Some(Command::View(a)) => render_cli::view(*a),
        Some(Command::Beamform { file }) => {
            use covey::json::beamform::BeamformInputError as E;
            let out = covey::json::beamform::run_file(&file).map_err(|e| match &e {
                // A solver failure on valid input is not the input's fault: exit code 1.
                E::InFile { source, .. } if matches!(**source, E::Solve(_)) => {
                    anyhow::anyhow!("{e}")
                }
                _ => BadInput(e.to_string()).into(),
            })?;
            println!("{}", out.trim_end());
            Ok(())
        }
    }
}

// ---- renderer (issue 5) -------------------------------------------------------------------------

/// Where the frames come from: one variant per scene source.
#[cfg(feature = "render")]
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
enum SourceMode {
    /// The physics mission (`covey run`): t is simulated time.
    Mission,
    /// The paper's operation rounds without physics: round r at t = r s.
    Rounds,
}

/// What `render` and `view` share: the scenario and how its scenes are produced.
#[cfg(feature = "render")]
#[derive(clap::Args, Debug)]
struct SourceArgs {
    /// Scenario file (`paper` for the embedded paper scenario).
    scenario: Option<String>,
    /// Where the scenes come from.
    #[arg(long, value_enum, default_value = "mission")]
    mode: SourceMode,
    /// Mission mode: seconds of sim time between frames (trails and the window's time slider).
    #[arg(long, default_value_t = 0.5)]
    frame_s: f64,
    /// Mission mode: simulate up to this time (default: `--at` for `render`, else the
    /// scenario's mission.duration_s).
    #[arg(long)]
    until: Option<f64>,
    /// Formation method: merge-split, closest, closest-prune or exhaustive.
    #[arg(long, default_value = "merge-split", value_parser = parse_method)]
    method: Method,
    /// Operation rounds to play (rounds mode; default: enough for `--at`, else 30).
    #[arg(long)]
    rounds: Option<u32>,
    /// Override the scenario's seed.
    #[arg(long)]
    seed: Option<u64>,
    /// Camera: `orbit`, `orbit:DEGREES`, `top` or `follow:K` (coalition of task K).
    #[arg(long, default_value = "orbit")]
    camera: String,
    /// Draw the sensing radii.
    #[arg(long)]
    sensing: bool,
    /// Draw flight trails (default: on when frames are one continuous flight, off in rounds mode).
    #[arg(long)]
    trails: Option<bool>,
    /// Leave out the labels.
    #[arg(long)]
    no_labels: bool,
}

/// `covey render`.
#[cfg(feature = "render")]
#[derive(clap::Args, Debug)]
struct RenderArgs {
    #[command(flatten)]
    source: SourceArgs,
    /// The time of the frame, seconds (rounds mode: the round).
    #[arg(long, conflicts_with = "every")]
    at: Option<f64>,
    /// Render a frame every SECS seconds into `--out-dir`.
    #[arg(long, requires = "out_dir")]
    every: Option<f64>,
    /// Folder for `--every` frames (frame_0001.png, ...).
    #[arg(long)]
    out_dir: Option<PathBuf>,
    /// Image size, WIDTHxHEIGHT.
    #[arg(long, default_value = "1280x720")]
    size: String,
    /// Output PNG of `--at`.
    #[arg(long, default_value = "frame.png")]
    out: PathBuf,
    /// Print frames per second for the paper scenario and 1 000 / 10 000-UAV swarms at `--size`
    /// (offscreen, readback included) instead of rendering.
    #[arg(long)]
    bench: bool,
}

/// `covey view`.
#[cfg(feature = "window")]
#[derive(clap::Args, Debug)]
struct ViewArgs {
    #[command(flatten)]
    source: SourceArgs,
    /// Window size, WIDTHxHEIGHT.
    #[arg(long, default_value = "1280x720")]
    size: String,
    /// Capture the window's contents to this PNG after `--frames` frames, then exit.
    #[arg(long, requires = "frames")]
    screenshot: Option<PathBuf>,
    /// Frames to run before the screenshot.
    #[arg(long)]
    frames: Option<u32>,
    /// Start at this time, seconds (rounds mode: the round).
    #[arg(long)]
    at: Option<f64>,
}

#[cfg(feature = "render")]
mod render_cli {
    use super::{load_scenario, BadInput, RenderArgs, SourceArgs, SourceMode};
    use anyhow::Context as _;
    use covey::render::{self, Camera, CameraPreset, DrawOptions, Frame, Gpu, Offscreen, Renderer};
    use covey::scene::{self, Scene, SceneSource};

    /// Builds the scene source of `a`, playing at least `min_rounds` rounds.
    pub(super) fn source(
        a: &SourceArgs,
        min_time_s: Option<f64>,
    ) -> anyhow::Result<Box<dyn SceneSource>> {
        let name = a.scenario.as_deref().ok_or_else(|| {
            BadInput("a scenario is required (a file, or `paper` for the embedded one)".into())
        })?;
        let mut s = load_scenario(name)?;
        if let Some(seed) = a.seed {
            s = s.with_seed(seed);
        }
        match a.mode {
            SourceMode::Mission => {
                if !(a.frame_s.is_finite() && a.frame_s > 0.0) {
                    return Err(BadInput(format!(
                        "--frame-s must be > 0 seconds, not {}",
                        a.frame_s
                    ))
                    .into());
                }
                if let Some(u) = a.until {
                    if !(u.is_finite() && u > 0.0) {
                        return Err(
                            BadInput(format!("--until must be > 0 seconds, not {u}")).into()
                        );
                    }
                }
                let until = a.until.or(min_time_s).unwrap_or(s.mission.duration_s);
                if let Some(t) = min_time_s {
                    if t > until + 1e-9 {
                        return Err(
                            BadInput(format!("time {t} s is beyond --until {until}")).into()
                        );
                    }
                }
                let options = covey::mission::RunOptions {
                    method: a.method,
                    threads: 1,
                };
                Ok(Box::new(covey::mission::MissionScenes::new(
                    &s, options, a.frame_s, until,
                )))
            }
            SourceMode::Rounds => {
                let need = min_time_s.map_or(1, |t| (t.ceil() as u32).max(1));
                let rounds = a
                    .rounds
                    .unwrap_or(if min_time_s.is_some() { need } else { 30 });
                if rounds < need {
                    return Err(BadInput(format!(
                        "time {} s is round {need}, beyond --rounds {rounds}",
                        min_time_s.unwrap_or(0.0)
                    ))
                    .into());
                }
                Ok(Box::new(covey::rounds::RoundScenes::new(
                    s, a.method, rounds,
                )))
            }
        }
    }

    pub(super) fn preset(a: &SourceArgs) -> anyhow::Result<CameraPreset> {
        a.camera
            .parse::<CameraPreset>()
            .map_err(|e| BadInput(e.to_string()).into())
    }

    pub(super) fn options(a: &SourceArgs, continuous: bool) -> DrawOptions {
        DrawOptions {
            sensing: a.sensing,
            trails: a.trails.unwrap_or(continuous),
            labels: !a.no_labels,
            ..DrawOptions::default()
        }
    }

    fn check_time(t: f64, what: &str) -> anyhow::Result<()> {
        if !t.is_finite() || t < 0.0 {
            return Err(BadInput(format!("{what} must be a time ≥ 0 seconds, not {t}")).into());
        }
        Ok(())
    }

    fn size(given: &str, gpu: Option<&Gpu>) -> anyhow::Result<[u32; 2]> {
        let max = gpu.map_or(8192, |g| g.max_texture_side());
        render::parse_size(given, max).map_err(|e| BadInput(e.to_string()).into())
    }

    pub(super) fn render(a: RenderArgs) -> anyhow::Result<()> {
        // Validate everything the input can get wrong before touching the GPU.
        let size_checked = size(&a.size, None)?;
        if a.bench {
            return bench(size_checked);
        }
        let preset = preset(&a.source)?;
        if let Some(t) = a.at {
            check_time(t, "--at")?;
        }
        if let Some(e) = a.every {
            check_time(e, "--every")?;
            if e <= 0.0 {
                return Err(BadInput("--every must be > 0 seconds".into()).into());
            }
        }
        // Without --every, one frame at --at (default t = 1): fly no further than that.
        let at = a.at.or(if a.every.is_none() { Some(1.0) } else { None });
        let mut src = source(&a.source, at)?;
        let continuous = src.continuous();
        let gpu = Gpu::headless()?;
        // Checked again against this adapter's texture limit.
        let size = size(&a.size, Some(&gpu))?;
        let mut renderer = Renderer::new(&gpu, render::COLOR_FORMAT);
        let target = Offscreen::new(&gpu, size);
        let opts = options(&a.source, continuous);
        let mut draw = |frames: &[Scene], path: &std::path::Path| -> anyhow::Result<f64> {
            let (scene, history) = frames.split_last().expect("a frame to draw");
            let frame = Frame {
                scene,
                history,
                camera: Camera::preset(preset, scene, size[0] as f32 / size[1] as f32),
                options: opts,
                selected: None,
            };
            let px = render::render_rgba(&gpu, &mut renderer, &target, &frame)?;
            render::write_png(path, size, &px)?;
            Ok(scene.time_s)
        };
        // Frames are drawn as the source produces them, keeping only what the trails need, so
        // a long mission or a large swarm is never held in memory whole. The frame drawn for a
        // time t is the last one at or before t (the first one if all are later).
        let keep = opts.trail_frames + 1;
        let mut frames: Vec<Scene> = Vec::with_capacity(keep + 1);
        let mut first_s = None;
        let due = |frames: &[Scene], n: usize, first: f64| -> Option<f64> {
            match a.every {
                Some(every) => Some(first + n as f64 * every),
                None => (n == 0)
                    .then(|| at.unwrap_or(1.0))
                    .map(|t| t.max(frames[0].time_s)),
            }
        };
        let dir = a.out_dir.clone();
        if let Some(dir) = &dir {
            std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        }
        let path = |n: usize| match &dir {
            Some(d) => d.join(format!("frame_{:04}.png", n + 1)),
            None => a.out.clone(),
        };
        let mut written = 0usize;
        let mut last_s = 0.0;
        loop {
            let next = src.next_step()?.map(|s| s.scene);
            if frames.is_empty() {
                match next {
                    Some(scene) => {
                        first_s = Some(scene.time_s);
                        frames.push(scene);
                        continue;
                    }
                    None => return Err(BadInput("the scenario produced no frames".into()).into()),
                }
            }
            let first = first_s.unwrap_or(0.0);
            // Draw every due time the newest frame is the answer for.
            while let Some(t) = due(&frames, written, first) {
                let newest = frames.last().map_or(0.0, |f| f.time_s);
                let answered = match &next {
                    Some(n) => n.time_s > t + 1e-9,
                    None => newest + 1e-9 >= t || a.every.is_none(),
                };
                if !answered {
                    break;
                }
                last_s = draw(&frames, &path(written))?;
                written += 1;
            }
            match next {
                Some(scene) => {
                    frames.push(scene);
                    if frames.len() > keep {
                        frames.remove(0);
                    }
                }
                None => break,
            }
        }
        match &dir {
            Some(d) => println!(
                "wrote {written} frames ({}x{}) to {} on {}",
                size[0],
                size[1],
                d.display(),
                gpu.adapter_summary()
            ),
            None => println!(
                "wrote {} ({}x{}, t = {last_s} s) on {}",
                a.out.display(),
                size[0],
                size[1],
                gpu.adapter_summary()
            ),
        }
        Ok(())
    }

    fn bench(size: [u32; 2]) -> anyhow::Result<()> {
        let gpu = Gpu::headless()?;
        let mut renderer = Renderer::new(&gpu, render::COLOR_FORMAT);
        let target = Offscreen::new(&gpu, size);
        let paper = load_scenario("paper")?;
        let mut src = covey::rounds::RoundScenes::new(paper, covey::game::Method::MergeSplit, 1);
        let timeline = scene::collect(&mut src, 1)?;
        println!(
            "covey render --bench: {}x{} offscreen, readback included, on {}",
            size[0],
            size[1],
            gpu.adapter_summary()
        );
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
        println!(
            "{:<16} {:>7} {:>7} {:>7} {:>10} {:>8}",
            "scene", "UAVs", "beams", "frames", "ms/frame", "fps"
        );
        for (name, scene, frames) in cases {
            let r = render::bench::time_scene(&gpu, &mut renderer, &target, &name, &scene, frames)?;
            println!(
                "{:<16} {:>7} {:>7} {:>7} {:>10.1} {:>8.1}",
                r.name,
                r.uavs,
                r.beams,
                r.frames,
                r.secs_per_frame * 1e3,
                r.fps()
            );
        }
        Ok(())
    }

    #[cfg(feature = "window")]
    pub(super) fn view(a: super::ViewArgs) -> anyhow::Result<()> {
        let size = size(&a.size, None)?;
        let preset = preset(&a.source)?;
        if let Some(t) = a.at {
            check_time(t, "--at")?;
        }
        if a.frames == Some(0) {
            return Err(BadInput("--frames must be at least 1".into()).into());
        }
        let src = source(&a.source, a.at)?;
        let opts = options(&a.source, src.continuous());
        covey::window::run(covey::window::ViewConfig {
            source: src,
            size,
            camera: preset,
            options: opts,
            start_time_s: a.at,
            screenshot: a.screenshot.zip(a.frames),
        })?;
        Ok(())
    }
}

// ---- studies (issue 6) --------------------------------------------------------------------------

mod study_cli {
    use super::BadInput;
    use covey::study::{
        self, collisions::CollisionsConfig, optimality::OptimalityConfig, paper::PaperConfig,
        scale::ScaleConfig, ExecOptions, Shard, StudyConfig, StudyError,
    };
    use std::path::{Path, PathBuf};

    /// What every study shares: where, which slice, how many threads.
    #[derive(clap::Args, Debug)]
    pub struct Common {
        /// Output folder (per-run results under DIR/runs/; a rerun resumes).
        #[arg(long)]
        out: PathBuf,
        /// Run only slice K of N (1-based) and write DIR/shard-K-of-N.jsonl; combine with
        /// `covey study merge`.
        #[arg(long)]
        shard: Option<Shard>,
        /// Worker threads (default: all cores; results do not depend on it).
        #[arg(long)]
        threads: Option<usize>,
        /// Study seed (run seeds derive from it and the run index).
        #[arg(long)]
        seed: Option<u64>,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
    }

    #[derive(clap::Subcommand, Debug)]
    pub enum StudyCommand {
        /// The paper's §IV: Table 1, Figs. 2–4 and DIR/report.md beside the paper's numbers.
        Paper {
            #[command(flatten)]
            common: Common,
            /// Scenario file (`paper` for the embedded paper scenario).
            #[arg(long, default_value = "paper")]
            scenario: String,
            /// Runs (seeds).
            #[arg(long, default_value_t = 10)]
            seeds: usize,
            /// Operation rounds per run.
            #[arg(long, default_value_t = 30)]
            rounds: u32,
            /// Skip Fig. 2 (the rendered view; needs a GPU adapter or Mesa lavapipe).
            #[arg(long)]
            no_render: bool,
        },
        /// Physics missions sweeping coalition size (and approach, speed, radius): collisions and
        /// near misses per task, a fitted collision-cost curve and what it changes.
        Collisions {
            #[command(flatten)]
            common: Common,
            /// A sweep file (TOML with the keys of the flags below: sizes, approaches,
            /// speeds_mps, radii_m, replicates, duration_s, fit, alpha5); flags override it.
            #[arg(long)]
            sweep: Option<PathBuf>,
            /// Coalition sizes, e.g. 2,4,6,8.
            #[arg(long, value_delimiter = ',')]
            sizes: Option<Vec<usize>>,
            /// Approaches: direct,slots.
            #[arg(long, value_delimiter = ',', value_parser = super::parse_approach)]
            approaches: Option<Vec<covey::scenario::Approach>>,
            /// UAV speeds, m/s, e.g. 8,12.
            #[arg(long, value_delimiter = ',')]
            speeds: Option<Vec<f64>>,
            /// UAV radii, m, e.g. 0.5,1.
            #[arg(long, value_delimiter = ',')]
            radii: Option<Vec<f64>>,
            /// Replicates per setting.
            #[arg(long)]
            replicates: Option<usize>,
            /// Mission length, s.
            #[arg(long)]
            duration: Option<f64>,
            /// α5 of the effect run.
            #[arg(long)]
            alpha5: Option<f64>,
            /// No fitted collision-cost curve.
            #[arg(long)]
            no_fit: bool,
        },
        /// Merge-and-split against exhaustive, closest and closest-prune on random instances.
        Optimality {
            #[command(flatten)]
            common: Common,
            /// Bidder counts, e.g. 4,8,12,16,20.
            #[arg(long, value_delimiter = ',')]
            bidders: Option<Vec<usize>>,
            /// Instances per bidder count.
            #[arg(long, default_value_t = 20)]
            instances: usize,
        },
        /// Formation, physics step and frame time against fleet size (log-log, fitted slope).
        Scale {
            #[command(flatten)]
            common: Common,
            /// Fleet sizes, e.g. 10,100,1000.
            #[arg(long, value_delimiter = ',')]
            fleet_sizes: Option<Vec<usize>>,
            /// Simulated seconds per physics run.
            #[arg(long, default_value_t = 10.0)]
            sim_s: f64,
            /// Skip the frame time (needs a GPU adapter or Mesa lavapipe).
            #[arg(long)]
            no_frames: bool,
        },
        /// Combine shard files (or folders holding them) into DIR and write the final outputs.
        Merge {
            /// Shard files or folders.
            #[arg(required = true)]
            inputs: Vec<PathBuf>,
            /// Output folder.
            #[arg(long)]
            out: PathBuf,
            /// Worker threads.
            #[arg(long)]
            threads: Option<usize>,
        },
    }

    fn exec(config: StudyConfig, c: &Common) -> anyhow::Result<()> {
        let opts = ExecOptions {
            shard: c.shard,
            threads: c.threads,
            progress: !c.quiet,
            stop_after: None,
        };
        let r = study::execute(&config, &c.out, &opts).map_err(err)?;
        report(&r, &c.out);
        Ok(())
    }

    fn report(r: &study::ExecReport, out: &Path) {
        println!(
            "{}: {} runs ({} run now, {} found done); wrote {} files",
            out.display(),
            r.runs,
            r.ran,
            r.reused,
            r.outputs.len()
        );
        for p in &r.outputs {
            println!("  {}", p.display());
        }
    }

    fn err(e: StudyError) -> anyhow::Error {
        match e {
            StudyError::Invalid(_) | StudyError::ConfigMismatch { .. } | StudyError::Merge(_) => {
                BadInput(e.to_string()).into()
            }
            other => other.into(),
        }
    }

    pub fn run(cmd: StudyCommand) -> anyhow::Result<()> {
        match cmd {
            StudyCommand::Paper {
                common,
                scenario,
                seeds,
                rounds,
                no_render,
            } => {
                let d = PaperConfig::default();
                let config = PaperConfig {
                    scenario,
                    seed: common.seed.unwrap_or(d.seed),
                    seeds,
                    rounds,
                    render: d.render && !no_render,
                };
                exec(StudyConfig::Paper(config), &common)
            }
            StudyCommand::Collisions {
                common,
                sweep,
                sizes,
                approaches,
                speeds,
                radii,
                replicates,
                duration,
                alpha5,
                no_fit,
            } => {
                let mut c = match sweep {
                    Some(p) => {
                        let text = std::fs::read_to_string(&p)
                            .map_err(|e| BadInput(format!("{}: {e}", p.display())))?;
                        toml::from_str::<CollisionsConfig>(&text)
                            .map_err(|e| BadInput(format!("{}: {e}", p.display())))?
                    }
                    None => CollisionsConfig::default(),
                };
                c.seed = common.seed.unwrap_or(c.seed);
                c.sizes = sizes.unwrap_or(c.sizes);
                c.approaches = approaches.unwrap_or(c.approaches);
                c.speeds_mps = speeds.unwrap_or(c.speeds_mps);
                c.radii_m = radii.unwrap_or(c.radii_m);
                c.replicates = replicates.unwrap_or(c.replicates);
                c.duration_s = duration.unwrap_or(c.duration_s);
                c.alpha5 = alpha5.unwrap_or(c.alpha5);
                c.fit &= !no_fit;
                exec(StudyConfig::Collisions(c), &common)
            }
            StudyCommand::Optimality {
                common,
                bidders,
                instances,
            } => {
                let d = OptimalityConfig::default();
                let config = OptimalityConfig {
                    seed: common.seed.unwrap_or(d.seed),
                    bidders: bidders.unwrap_or(d.bidders),
                    instances,
                };
                exec(StudyConfig::Optimality(config), &common)
            }
            StudyCommand::Scale {
                common,
                fleet_sizes,
                sim_s,
                no_frames,
            } => {
                let d = ScaleConfig::default();
                let config = ScaleConfig {
                    seed: common.seed.unwrap_or(d.seed),
                    fleet_sizes: fleet_sizes.unwrap_or(d.fleet_sizes),
                    sim_s,
                    formation_reps: d.formation_reps,
                    frames: d.frames && !no_frames,
                };
                exec(StudyConfig::Scale(config), &common)
            }
            StudyCommand::Merge {
                inputs,
                out,
                threads,
            } => {
                let opts = ExecOptions {
                    threads,
                    ..Default::default()
                };
                let r = study::merge(&inputs, &out, &opts).map_err(err)?;
                report(&r, &out);
                Ok(())
            }
        }
    }
}

fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            if e.downcast_ref::<BadInput>().is_some() {
                ExitCode::from(2)
            } else {
                ExitCode::FAILURE
            }
        }
    }
}
