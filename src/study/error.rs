//! [`StudyError`], what can go wrong in a study: each variant holds the typed error of the step
//! that failed (a file read or written, the settings, a sweep, a merge, a run, a plot).
//! Like the rest of `study`, nothing here depends on wgpu except the `render` feature's variant.

use super::{merge, plot, scale, sweep, BadRun, MAX_STUDY_RUNS};
use crate::scenario::{num, ScenarioError};
use std::path::PathBuf;

/// A study's settings out of range or inconsistent; each message names the flag, with its field
/// of `study.json` in parentheses where the two differ (`--seeds (seeds) 0: expected at least 1`).
#[derive(Debug, thiserror::Error)]
pub enum SettingsError {
    /// A list given no value.
    #[error("{flag}: give at least one {what}")]
    NoValues {
        /// The flag (and field).
        flag: &'static str,
        /// What a value is.
        what: &'static str,
    },
    /// A value out of its range.
    #[error("{flag} {value}: expected {expected}")]
    Expected {
        /// The flag (and field).
        flag: &'static str,
        /// The value, as written.
        value: String,
        /// What it must be.
        expected: &'static str,
    },
    /// A value that a limit's check refuses, with that check's error.
    #[error("{flag} {value}: {source}")]
    Limit {
        /// The flag (and field).
        flag: &'static str,
        /// The value, as written.
        value: String,
        /// The check's error (a [`crate::scenario::limits::LimitError`], a size's).
        source: Box<dyn std::error::Error + Send + Sync>,
    },
    /// A value whose own error names it.
    #[error("{flag} {source}")]
    Invalid {
        /// The flag (and field).
        flag: &'static str,
        /// The value's error, which starts with the value.
        source: Box<dyn std::error::Error + Send + Sync>,
    },
    /// A value listed twice.
    #[error("{flag}: `{value}` is given twice")]
    Twice {
        /// The flag.
        flag: &'static str,
        /// The value.
        value: String,
    },
    /// Settings that contradict each other or miss something, in a sentence of their own.
    #[error("{0}")]
    Rule(&'static str),
    /// A setting whose mission does not validate (the collision study's probe).
    #[error(
        "{flag}: the mission flown with it ({uavs} UAVs) is invalid: {first}{}",
        more_like_it(*.more)
    )]
    InvalidMission {
        /// The flag and value tried.
        flag: String,
        /// UAVs of the mission.
        uavs: usize,
        /// The mission's first issue.
        first: String,
        /// How many more issues it has.
        more: usize,
    },
    /// An `alpha5` whose effect run is invalid.
    #[error(
        "--alpha5 {}: the effect run plays 10 × α5 = {}, which is invalid: {}",
        num(*.alpha5),
        num(10.0 * *.alpha5),
        .error.to_string().replace('\n', "; ")
    )]
    InvalidEffect {
        /// The α5 asked for.
        alpha5: f64,
        /// Why the scenario with 10 × α5 is invalid.
        error: ScenarioError,
    },
    /// More selfish UAVs than the fleet may have.
    #[error(
        "--fractions (fractions) {fraction}: makes {selfish} of the {fleet}-UAV fleet selfish, but \
         only {eligible} may be (the paper fleet's leaders U1, U2 stay cooperative)"
    )]
    TooManySelfish {
        /// The fraction.
        fraction: f64,
        /// Selfish UAVs it makes.
        selfish: usize,
        /// The fleet's size.
        fleet: usize,
        /// UAVs that may be selfish.
        eligible: usize,
    },
    /// The scale study's work.
    #[error(transparent)]
    Scale(#[from] scale::ScaleError),
}

/// ` (and N more like it)`, or nothing for none.
fn more_like_it(n: usize) -> String {
    if n > 0 {
        format!(" (and {n} more like it)")
    } else {
        String::new()
    }
}

/// What can go wrong in a study.
#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    /// Reading a file or folder.
    #[error(transparent)]
    Read(#[from] crate::io::ReadError),
    /// Writing a file or folder.
    #[error(transparent)]
    Write(#[from] crate::io::WriteError),
    /// The folder holds another study's runs.
    #[error(
        "--out {}: holds a different study (its study.json differs from these settings); \
         nothing was changed: rerun with the settings in its study.json to resume it, or use \
         another --out",
        dir.display()
    )]
    ConfigMismatch {
        /// The folder.
        dir: PathBuf,
    },
    /// A sweep rerun into a folder whose finished runs its grid would drop.
    #[error(
        "--out {}: holds a sweep over `{held}` whose {dropped} finished run(s) the grid asked for \
         now (`{asked}`) has no place for; finished runs are never deleted: give at least the \
         folder's values and seeds (more values and more --seeds extend it), or use another --out",
        dir.display()
    )]
    Narrowed {
        /// The folder.
        dir: PathBuf,
        /// The grid the folder holds, as flags (`--set KEY=V1,V2 --seeds N`).
        held: String,
        /// The grid asked for now, as flags.
        asked: String,
        /// Finished runs the new grid has no place for.
        dropped: usize,
    },
    /// A study's settings out of range or inconsistent.
    #[error("{study} study: {source}")]
    Settings {
        /// Which study (`paper`, `collisions`, …).
        study: &'static str,
        /// What is wrong, naming the setting.
        source: SettingsError,
    },
    /// A sweep's settings that do not fit its scenario (the message names the key or value).
    #[error(transparent)]
    Sweep(#[from] sweep::SweepError),
    /// More runs than [`MAX_STUDY_RUNS`].
    #[error(
        "the study has {0:.3e} runs (replicates × points), more than the limit of \
         {MAX_STUDY_RUNS:e} (study::MAX_STUDY_RUNS, a limit built into covey); \
         ask for fewer replicates (--seeds, --replicates, --instances) or fewer points (--set \
         values, sizes, fractions, …)"
    )]
    TooManyRuns(f64),
    /// The scenario a study starts from is invalid.
    #[error(transparent)]
    Scenario(#[from] crate::scenario::ScenarioError),
    /// A `study.json` that does not read back as a study's settings.
    #[error("{}: {source}", path.display())]
    StudyJson {
        /// The file.
        path: PathBuf,
        /// Why.
        source: serde_json::Error,
    },
    /// The study's settings could not be written as JSON.
    #[error("the study's settings: {0}")]
    SettingsJson(#[source] serde_json::Error),
    /// A worker-thread count outside the limit.
    #[error("worker threads: {0}")]
    Threads(#[source] crate::scenario::limits::LimitError),
    /// The worker threads could not be started.
    #[error("thread pool: {0}")]
    ThreadPool(#[from] rayon::ThreadPoolBuildError),
    /// The collision study's last step, the effect of the fitted cost on the paper's rounds.
    #[error("collision-cost effect {step}: {source}")]
    CostEffect {
        /// `scenario` or `run`.
        step: &'static str,
        /// What failed.
        source: Box<dyn std::error::Error + Send + Sync>,
    },
    /// Shards that do not add up to the whole study.
    #[error("merge: {0}")]
    Merge(#[from] merge::MergeError),
    /// A shard line that cannot be merged.
    #[error("merge: {}:{line}: {problem}", path.display())]
    Shard {
        /// The shard file.
        path: PathBuf,
        /// Its line, 1-based.
        line: usize,
        /// What is wrong with it, naming the run index where there is one.
        problem: merge::ShardLineError,
    },
    /// A run file that went bad while the study was running.
    #[error("{}: run {index}: the file {reason}", path.display())]
    BadRun {
        /// The file.
        path: PathBuf,
        /// The run.
        index: usize,
        /// What is wrong with it.
        reason: BadRun,
    },
    /// One run failed.
    #[error("run {index}: {source}")]
    Run {
        /// The run.
        index: usize,
        /// What went wrong (the scenario, the game, the mission, the record's JSON, …).
        source: Box<dyn std::error::Error + Send + Sync>,
    },
    /// A CSV row could not be written.
    #[error("{}: {source}", path.display())]
    Csv {
        /// The file.
        path: PathBuf,
        /// The error.
        source: csv::Error,
    },
    /// A plot could not be drawn.
    #[error("plot {}: {source}", path.display())]
    Plot {
        /// The file.
        path: PathBuf,
        /// What went wrong.
        source: plot::PlotError,
    },
    /// A figure could not be rendered by wgpu.
    #[cfg(feature = "render")]
    #[error("plot {}: {source}", path.display())]
    Render {
        /// The file.
        path: PathBuf,
        /// What went wrong.
        source: crate::render::RenderError,
    },
}

impl StudyError {
    /// A [`StudyError::Settings`] of `study`.
    pub fn settings(study: &'static str, e: impl Into<SettingsError>) -> StudyError {
        StudyError::Settings {
            study,
            source: e.into(),
        }
    }

    /// Wraps the error that failed run `index` into a [`StudyError::Run`] (for `map_err`).
    pub fn run<E: Into<Box<dyn std::error::Error + Send + Sync>>>(
        index: usize,
    ) -> impl FnOnce(E) -> StudyError {
        move |e| StudyError::Run {
            index,
            source: e.into(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn settings_messages_read_as_the_sentences_they_replace() {
        let e = StudyError::settings(
            "paper",
            SettingsError::Expected {
                flag: "--seeds (seeds)",
                value: "0".into(),
                expected: "at least 1 run",
            },
        );
        assert_eq!(
            e.to_string(),
            "paper study: --seeds (seeds) 0: expected at least 1 run"
        );
        let e = SettingsError::NoValues {
            flag: "--trust",
            what: "trust mode",
        };
        assert_eq!(e.to_string(), "--trust: give at least one trust mode");
        let e = SettingsError::Limit {
            flag: "--rounds (rounds)",
            value: "0".into(),
            source: crate::scenario::limits::check_rounds(0).unwrap_err().into(),
        };
        assert!(
            e.to_string()
                .starts_with("--rounds (rounds) 0: expected 1 to 100000 operation rounds, got 0"),
            "{e}"
        );
        let e = SettingsError::InvalidMission {
            flag: "--speeds (speeds_mps) 5".into(),
            uavs: 4,
            first: "uav[0].speed_mps: bad".into(),
            more: 2,
        };
        assert_eq!(
            e.to_string(),
            "--speeds (speeds_mps) 5: the mission flown with it (4 UAVs) is invalid: \
             uav[0].speed_mps: bad (and 2 more like it)"
        );
        let e = SettingsError::TooManySelfish {
            fraction: 0.875,
            selfish: 7,
            fleet: 8,
            eligible: 6,
        };
        assert_eq!(
            e.to_string(),
            "--fractions (fractions) 0.875: makes 7 of the 8-UAV fleet selfish, but only 6 may be \
             (the paper fleet's leaders U1, U2 stay cooperative)"
        );
    }
}
