//! A mission's runs above the simulation: to an output folder (`covey run`: the files staged and
//! put in place whole, `run.json`, the progress bar), into memory (the Python package) and the
//! real-time benchmark against bare Rapier (`covey run --bench`, with the peak RSS). The
//! [`crate::mission`] below returns data and streams its events into the [`EventLog`] it is
//! given; nothing there opens a file, draws a bar or reads the process's memory. [`measure`]
//! plays one run and measures it as `covey study sweep` does (the CLI's sweep and Python's
//! `covey.sweep`).

pub mod measure;
mod request;
pub use request::{Request, RequestError};

mod tables;
pub use tables::{ROUNDS_FILES, ROUNDS_TABLES, RUN_FILES, RUN_TABLES};

use crate::io::sink::{put_whole, CsvRows, FolderSink, JsonLines, MemorySink, Sink, Written};
use crate::io::{write_err, WriteError};
use crate::mission::{EventLog, Mission, MissionError, Summary, Totals, TrajectoryRow};
use crate::progress::Progress;
use crate::rounds::RoundsResult;
use crate::scenario::provenance::{RunRecord, RUN_JSON};
use crate::scenario::Scenario;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Why `covey run` could not finish.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The output folder or a file in it could not be written.
    #[error(transparent)]
    Write(#[from] WriteError),
    /// The mission stopped on an error; what it had computed was written first.
    #[error("{source} (the events, timeseries and summary up to then were written to {dir})")]
    Mission {
        /// The output folder.
        dir: PathBuf,
        /// What failed.
        #[source]
        source: MissionError,
    },
}

/// Where and what [`run_to_dir`] writes.
#[derive(Clone, Copy, Debug)]
pub struct RunOutput<'a> {
    /// The output folder.
    pub dir: &'a Path,
    /// The run's provenance, written as `run.json`.
    pub record: &'a RunRecord,
    /// Whether to write `trajectories.csv`.
    pub trajectories: bool,
    /// Whether to show a progress bar on standard error.
    pub show_progress: bool,
}

/// Flies `mission` until `until_s` (default: the scenario's duration) with its streams
/// ([`RUN_TABLES`]' streamed tables: the events, and the trajectories when asked) opened in
/// `sink`, then puts every whole table of the finished mission there. `stop` is asked before
/// every step and `progress` called about every simulated second. Returns the mission's result
/// beside its summary: on a mission error everything computed up to then is in `sink` too.
fn fly_into(
    sink: &mut dyn Sink,
    mut mission: Mission,
    until_s: Option<f64>,
    trajectories: bool,
    stop: impl Fn() -> bool + Sync,
    progress: impl FnMut(&Mission),
) -> Result<(Result<(), MissionError>, Summary), StreamError> {
    let events = sink.stream(tables::EVENTS)?;
    mission.set_log(EventLog::to(Box::new(JsonLines(events))));
    if trajectories {
        let out = sink.stream(tables::TRAJECTORIES)?;
        let rows = CsvRows::new::<TrajectoryRow>(out).map_err(|e| StreamError::Io {
            file: tables::TRAJECTORIES,
            error: e,
        })?;
        mission.record_trajectories(Box::new(rows));
    }
    let result = mission.run_until_stopped(until_s, stop, progress);
    // The writers hold their files open until dropped: closed here, before any rename.
    let (events, traj) = mission.close_streams();
    events.map_err(|error| StreamError::Io {
        file: tables::EVENTS,
        error,
    })?;
    traj.map_err(|error| StreamError::Io {
        file: tables::TRAJECTORIES,
        error,
    })?;
    let finished = mission.finished();
    put_whole(sink, RUN_TABLES, &finished)?;
    Ok((result, finished.summary))
}

/// A file of a run that could not be written.
#[derive(Debug, thiserror::Error)]
pub enum StreamError {
    /// The sink refused a file.
    #[error(transparent)]
    Write(#[from] WriteError),
    /// A streamed file's writer failed.
    #[error("{file}: {error}")]
    Io {
        /// The file.
        file: &'static str,
        /// The I/O error.
        error: std::io::Error,
    },
}

/// Runs the request's scenario until its end time (default: its duration) and writes the
/// folder `out.dir`, returning the summary and what the folder holds ([`Written`]): every
/// table of [`RUN_TABLES`] (`trajectories.csv` when asked) and `run.json`, the folder whole or
/// not at all: everything is written into a hidden staging
/// folder (the event log and trajectories streamed) and put in place only once every file is
/// complete ([`FolderSink`]), so a failed write (a full disk) leaves the previous run as it
/// was. `stop` is asked before every step: once it says true the mission ends there
/// ([`crate::mission::EndReason::Interrupted`]) and what was simulated is written the same way.
/// On a mission error everything computed up to then is still written before the error returns.
pub fn run_to_dir(
    request: &Request,
    out: RunOutput<'_>,
    stop: impl Fn() -> bool + Sync,
) -> Result<(Summary, Written), RunError> {
    let dir = out.dir;
    let mut sink = FolderSink::new(dir, RUN_FILES)?;
    let mission = Mission::new(
        request.scenario(),
        request.options().clone(),
        EventLog::discard(),
    );
    let mut bar = Progress::new("covey run", request.end_s(), out.show_progress);
    let started = Instant::now();
    let flown = fly_into(
        &mut sink,
        mission,
        request.until_s(),
        out.trajectories,
        stop,
        |m| {
            let t = m.time_s();
            let Totals {
                collisions,
                completed,
                ..
            } = m.totals();
            let rtf = t / started.elapsed().as_secs_f64().max(1e-9);
            bar.update(
                t,
                &format!(
                    "t = {t:.0} s, {completed} done, {collisions} collisions, {rtf:.1}× real time"
                ),
            );
        },
    );
    bar.finish();
    let (result, summary) = flown.map_err(|e| match e {
        StreamError::Write(w) => w,
        StreamError::Io { file, error } => write_err(&sink.target(file))(error),
    })?;
    sink.put(RUN_JSON, out.record.json().into_bytes())?;
    let written = sink.commit()?;
    result.map_err(|source| RunError::Mission {
        dir: dir.to_path_buf(),
        source,
    })?;
    Ok((summary, written))
}

/// Writes the tables of a finished rounds run ([`ROUNDS_TABLES`]) and `run.json` (`record`)
/// as the folder `dir`, whole or not at all ([`FolderSink`]: a failed write leaves the previous
/// folder as it was).
pub fn rounds_to_dir(
    result: &RoundsResult,
    dir: &Path,
    record: &RunRecord,
) -> Result<Written, WriteError> {
    let mut sink = FolderSink::new(dir, ROUNDS_FILES)?;
    put_whole(&mut sink, ROUNDS_TABLES, result)?;
    sink.put(RUN_JSON, record.json().into_bytes())?;
    sink.commit()
}

/// The tables of a finished rounds run in memory, by file name (the Python package).
pub fn rounds_in_memory(result: &RoundsResult) -> BTreeMap<&'static str, Vec<u8>> {
    let mut sink = MemorySink::default();
    // A memory sink takes every file.
    let _ = put_whole(&mut sink, ROUNDS_TABLES, result);
    sink.into_files()
}

/// Why [`run_in_memory`] returned no run.
#[derive(Debug, thiserror::Error)]
pub enum MemoryRunError {
    /// The mission stopped on an error.
    #[error(transparent)]
    Mission(#[from] MissionError),
    /// A file could not be written (memory takes every file; kept for the sink's contract).
    #[error(transparent)]
    Output(#[from] StreamError),
}

/// A mission run kept in memory (the Python package's `covey.run`): the files `covey run`
/// writes (`run.json` aside), byte for byte, by name, and the summary.
#[derive(Clone, Debug)]
pub struct MemoryRun {
    /// Every table of [`RUN_TABLES`] written (`trajectories.csv` only when asked for), by name.
    pub files: BTreeMap<&'static str, Vec<u8>>,
    /// `summary.json`'s content.
    pub summary: Summary,
}

impl MemoryRun {
    /// The bytes of `file` (`events.jsonl`, `tasks.csv`, …), when the run wrote it.
    pub fn file(&self, name: &str) -> Option<&[u8]> {
        self.files.get(name).map(Vec::as_slice)
    }
}

/// Flies `mission` (built by [`Mission::new`]; its log is replaced) until `until_s` (default:
/// the scenario's duration) and returns what [`run_to_dir`] would have written, in memory, the
/// same bytes. `stop` is asked before every step as there and `progress` is called about every
/// simulated second. On a mission error nothing is returned but the error: a half-run is not a
/// result.
pub fn run_in_memory(
    mission: Mission,
    until_s: Option<f64>,
    trajectories: bool,
    stop: impl Fn() -> bool + Sync,
    progress: impl FnMut(&Mission),
) -> Result<MemoryRun, MemoryRunError> {
    let mut sink = MemorySink::default();
    let (result, summary) = fly_into(&mut sink, mission, until_s, trajectories, stop, progress)?;
    result?;
    Ok(MemoryRun {
        files: sink.into_files(),
        summary,
    })
}

/// Figures of `covey run --bench`.
#[derive(Clone, Debug, PartialEq)]
pub struct BenchReport {
    /// UAV bodies.
    pub uavs: usize,
    /// Physics steps run by each side.
    pub steps: u64,
    /// Simulated seconds.
    pub sim_s: f64,
    /// Wall seconds of the bare-Rapier baseline (same bodies, stepping only).
    pub bare_wall_s: f64,
    /// Wall seconds of the mission.
    pub mission_wall_s: f64,
    /// Events the mission produced.
    pub events: u64,
    /// Where the mission's time went.
    pub phases: Option<crate::mission::PhaseTimes>,
    /// Thrust changes the mission sent to Rapier (the rest fell in the dead band).
    pub forces_sent: u64,
    /// Peak resident memory of the process at the end, bytes (Linux `VmHWM`), if known.
    pub peak_rss_bytes: Option<u64>,
    /// What the level of detail did (`None` when it is off).
    pub detail: Option<crate::physics::DetailStats>,
    /// The naive bare-Rapier loop over as many balls, run in the same process.
    pub naive: Option<crate::physics::NaiveLoop>,
}

impl BenchReport {
    /// The mission's real-time factor (sim-s per wall-s).
    pub fn mission_rtf(&self) -> f64 {
        self.sim_s / self.mission_wall_s
    }
    /// The baseline's real-time factor.
    pub fn bare_rtf(&self) -> f64 {
        self.sim_s / self.bare_wall_s
    }
    /// The figures as printed, ending with the `real-time factor:` line.
    pub fn text(&self, scenario: &Scenario, threads: usize) -> String {
        let per_step = |w: f64| 1e6 * w / self.steps as f64;
        let mut s = format!(
            "bench: scenario `{}`, {} UAVs, physics at {:.0} Hz, {:.1} s simulated ({} steps), {} thread(s)\n",
            scenario.name(),
            self.uavs,
            1.0 / scenario.physics().dt_s,
            self.sim_s,
            self.steps,
            threads
        );
        s += &format!(
            "bare rapier (same bodies cruising, stepping only): {:.2} s wall, {:.1} µs/step, {:.2}× real time\n",
            self.bare_wall_s,
            per_step(self.bare_wall_s),
            self.bare_rtf()
        );
        s += &format!(
            "mission (controller, sensors, game, events):       {:.2} s wall, {:.1} µs/step, {:.2}× real time, {} events\n",
            self.mission_wall_s,
            per_step(self.mission_wall_s),
            self.mission_rtf(),
            self.events
        );
        if let Some(p) = self.phases {
            // One line per phase of the mission's schedule, in its order.
            let phases: Vec<String> = p
                .phases()
                .map(|(phase, wall_s)| {
                    format!(
                        "{} {:.1} µs ({:.1} %)",
                        phase.name(),
                        per_step(wall_s),
                        100.0 * wall_s / self.mission_wall_s
                    )
                })
                .collect();
            s += &format!("mission phases per step: {}\n", phases.join(", "));
            s += &format!(
                "of which avoidance (in controls) {:.1} µs; after rapier's step {:.1} µs in all\n",
                per_step(p.avoidance_s),
                per_step(p.reactions_s())
            );
            if let Some(d) = self.detail {
                s += &format!(
                    "level of detail: {:.1} % of UAV-steps outside Rapier ({} exits, {} entries); its checks, free flight and grid {:.1} µs/step ({:.1} % of the mission step, inside rapier above)\n",
                    100.0 * d.free_uav_steps as f64 / (d.uav_steps.max(1)) as f64,
                    d.exits,
                    d.entries,
                    per_step(d.wall_s),
                    100.0 * d.wall_s / self.mission_wall_s
                );
            }
            if !scenario.obstacles().is_empty() {
                s += &format!(
                    "line of sight and obstacle routing ({} obstacles, parry3d BVH): {:.1} µs/step, {:.1} % of the mission step\n",
                    scenario.obstacles().len(),
                    per_step(p.sight_s),
                    100.0 * p.sight_s / self.mission_wall_s
                );
            }
        }
        s += &format!(
            "thrust updates sent to Rapier: {:.1} % of UAV-steps\n",
            100.0 * self.forces_sent as f64 / (self.steps as f64 * self.uavs as f64)
        );
        s += &format!(
            "mission / bare wall time: {:.3} ({:+.1} %)\n",
            self.mission_wall_s / self.bare_wall_s,
            100.0 * (self.mission_wall_s / self.bare_wall_s - 1.0)
        );
        if let Some(n) = self.naive {
            s += &format!(
                "naive rapier loop ({} balls of 0.3 m, 1.5 kg, a force set on each every step, 240 Hz, {:.0} s): {:.1} µs/step, {:.2}× real time\n",
                n.balls,
                n.steps as f64 / 240.0,
                1e6 * n.step_s(),
                n.rtf()
            );
            s += &format!(
                "mission against the naive loop: {:.2}× its speed; a mission step takes {:.2} of a naive step\n",
                self.mission_rtf() / n.rtf(),
                self.mission_wall_s / self.steps as f64 / n.step_s()
            );
        }
        if let Some(b) = self.peak_rss_bytes {
            s += &format!(
                "peak memory (VmHWM): {:.1} MiB\n",
                b as f64 / (1024.0 * 1024.0)
            );
        }
        s += &format!(
            "real-time factor: {:.2}× (sim-s per wall-s)\n",
            self.mission_rtf()
        );
        s
    }
}

/// Peak resident set size of this process, bytes (Linux only).
pub fn peak_rss_bytes() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

/// Runs the bare-Rapier baseline ([`Mission::bare_baseline`]: no controller, no sensors'
/// consumers, no game and no log) and then the mission for `sim_s` simulated seconds each, on
/// the same bodies, and times both; then, with `naive_s > 0`, the naive bare-Rapier loop over
/// as many balls for `naive_s` simulated seconds ([`crate::physics::naive_balls`]).
pub fn bench(request: &Request, sim_s: f64, naive_s: f64) -> Result<BenchReport, MissionError> {
    let scenario = request.scenario();
    let dt = scenario.physics().dt_s;
    let steps = (sim_s / dt).round().max(1.0) as u64;
    // The mission first builds its world; the baseline copies its bodies and first setpoints.
    let mut mission = Mission::new(scenario, request.options().clone(), EventLog::discard());
    mission.enable_profile();
    let mut bare = mission.bare_baseline(sim_s);
    let t0 = Instant::now();
    for _ in 0..steps {
        bare.step();
    }
    let bare_wall_s = t0.elapsed().as_secs_f64();
    drop(bare);
    let t0 = Instant::now();
    for _ in 0..steps {
        if mission.ended().is_some() {
            break;
        }
        mission.step()?;
    }
    let mission_wall_s = t0.elapsed().as_secs_f64();
    let done = mission.world().steps();
    let detail = mission.world().detail_stats();
    let uavs = mission.uavs().len();
    let events = mission.log().count();
    let forces_sent = mission.world().forces_sent();
    let phases = mission.phase_times();
    drop(mission);
    let naive =
        (naive_s > 0.0).then(|| crate::physics::naive_balls(uavs, naive_s, scenario.seed()));
    Ok(BenchReport {
        uavs,
        steps: done,
        sim_s: done as f64 * dt,
        bare_wall_s: bare_wall_s * done as f64 / steps as f64,
        mission_wall_s,
        events,
        forces_sent,
        phases,
        peak_rss_bytes: peak_rss_bytes(),
        detail,
        naive,
    })
}
