//! [`StudyError`], what can go wrong in a study: each variant holds the typed error of the step
//! that failed (a file read or written, the settings, a sweep, a merge, a run, a plot).
//! Like the rest of `study`, nothing here depends on wgpu except the `render` feature's variant.

use super::{merge, plot, sweep, BadRun, MAX_STUDY_RUNS};
use std::path::PathBuf;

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
        /// What is wrong, naming the setting: the study's typed error where it has one (a
        /// limit, a size), else the check's own sentence.
        source: Box<dyn std::error::Error + Send + Sync>,
    },
    /// A sweep's settings that do not fit its scenario (the message names the key or value).
    #[error(transparent)]
    Sweep(#[from] sweep::SweepError),
    /// More runs than [`MAX_STUDY_RUNS`].
    #[error(
        "the study has {0:.3e} runs (replicates × points), more than the limit of \
         {MAX_STUDY_RUNS:e} (study::MAX_STUDY_RUNS; raise it in src/study/mod.rs and rebuild); \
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
    pub fn settings(
        study: &'static str,
        e: impl Into<Box<dyn std::error::Error + Send + Sync>>,
    ) -> StudyError {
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
