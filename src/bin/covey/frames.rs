//! What `covey render`, `covey render --video` and `covey view` share: the scene source a
//! command line asks for (mission or rounds, with its overrides), the draw options and the
//! image size checked against the adapter.

use crate::args::{Size, SourceArgs, SourceMode};
use crate::{load_scenario, BadInput};
use covey::render::{self, DrawOptions, Gpu};
use covey::scenario::Scenario;
use covey::scene::SceneSource;

/// What `covey rerun` of a frames folder puts in place of its command line's scenario: the one
/// its run.json recorded, and the `covey render` command line it repeats (recorded again).
pub(crate) struct Rerun {
    /// The recorded scenario.
    pub scenario: Scenario,
    /// The recorded `covey render` command line.
    pub render_argv: Vec<String>,
}

/// The scene source of `a`, flown or played at least to `min_time_s`, and the scenario it flies
/// (`recorded`, or the one `a` names; every override applied); `browse` (the window) plays
/// rounds mode to `--rounds` (30 by default) even with `--at`, so the rounds can be stepped.
pub(crate) fn source(
    a: &SourceArgs,
    recorded: Option<&Scenario>,
    min_time_s: Option<f64>,
    browse: bool,
) -> anyhow::Result<(Box<dyn SceneSource>, Scenario)> {
    let s = match recorded {
        Some(s) => s.clone(),
        // Like `run` and `rounds`, the embedded paper scenario unless one is named (issue 30).
        None => load_scenario(a.scenario.as_deref().unwrap_or("paper"))?,
    };
    let request = crate::run::resolve(s, &a.game.overrides())?;
    match a.mode {
        SourceMode::Mission => {
            if a.negotiation_steps {
                return Err(BadInput(
                    "--negotiation-steps draws the request rounds of rounds mode: add --mode rounds"
                        .into(),
                )
                .into());
            }
            if !(a.frame_s.is_finite() && a.frame_s > 0.0) {
                return Err(
                    BadInput(format!("--frame-s must be > 0 seconds, not {}", a.frame_s)).into(),
                );
            }
            // The window flies on past --at (frames are pulled as it plays); a render stops there.
            let request = request
                .until(a.until.until, "--until")
                .map_err(crate::run::bad)?;
            let until = request
                .until_s()
                .or(min_time_s.filter(|_| !browse))
                .unwrap_or(request.end_s());
            if let Some(t) = min_time_s {
                if t > until + 1e-9 {
                    return Err(BadInput(format!("time {t} s is beyond --until {until}")).into());
                }
            }
            let s = request.scenario();
            let src =
                covey::mission::MissionScenes::new(s, request.options().clone(), a.frame_s, until);
            Ok((Box::new(src), s.clone()))
        }
        SourceMode::Rounds => {
            let need = min_time_s.map_or(1, |t| (t.ceil() as u32).max(1));
            let rounds = a.rounds.unwrap_or(match (min_time_s, browse) {
                (Some(_), false) => need,
                _ => need.max(30),
            });
            if rounds < need {
                return Err(BadInput(format!(
                    "time {} s is round {need}, beyond --rounds {rounds}",
                    min_time_s.unwrap_or(0.0)
                ))
                .into());
            }
            let s = request.scenario().clone();
            let mut src = covey::rounds::RoundScenes::new(s.clone(), s.game().method, rounds);
            if a.negotiation_steps {
                src = src.with_negotiation_steps();
            }
            Ok((Box::new(src), s))
        }
    }
}

pub(crate) fn options(a: &SourceArgs, continuous: bool) -> DrawOptions {
    DrawOptions {
        sensing: a.sensing,
        trails: a.trails.is_on(continuous),
        labels: !a.no_labels,
        legend: a.legend,
        theme: a.theme,
        ..DrawOptions::default()
    }
}

pub(crate) fn check_time(t: f64, what: &str) -> anyhow::Result<()> {
    if !t.is_finite() || t < 0.0 {
        return Err(BadInput(format!("{what} must be a time ≥ 0 seconds, not {t}")).into());
    }
    Ok(())
}

/// `size` checked again against the adapter's texture limit.
pub(crate) fn fit(size: &Size, gpu: &Gpu) -> anyhow::Result<[u32; 2]> {
    render::parse_size(&size.given, gpu.max_texture_side())
        .map_err(|e| BadInput(e.to_string()).into())
}

/// The frame sequence of a frame every `every_s` over what `a` flies of `scenario` (`--until` or
/// mission.duration_s; rounds mode: its rounds) stays within the frame limit, counted before the
/// first frame is drawn.
pub(crate) fn check_frames(
    a: &SourceArgs,
    scenario: &Scenario,
    every_s: f64,
) -> anyhow::Result<()> {
    let (span_s, span) = match a.mode {
        SourceMode::Mission => {
            let s = a.until.until.unwrap_or(scenario.mission().duration_s);
            (s, format!("{s} s of mission"))
        }
        SourceMode::Rounds => {
            let r = f64::from(a.rounds.unwrap_or(30));
            (r, format!("{r} rounds"))
        }
    };
    covey::scenario::limits::check_frame_count(every_s, span_s, &span)
        .map_err(|e| BadInput(e.to_string()).into())
}
