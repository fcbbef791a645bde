//! Studies: many runs turned into tables and figures (MODEL.md §9).
//!
//! A study is a list of independent runs, each a pure function of (study config, run index): its
//! seed is drawn from the stream `(study seed, StudyRun, [index])`, so a run's result does not
//! depend on thread count, sharding or which runs were done before. Each finished run is written
//! atomically to `DIR/runs/NNNNNN.json`, a [`runs::RunFile`] carrying its index, the study's
//! [`runs::fingerprint`] (kind, every parameter, covey version) and a checksum. A restarted study
//! reuses only the run files that pass all three checks and redoes the others (missing,
//! truncated, another run's, another study's or version's, altered), listing the latter in
//! [`ExecReport::redone`]. `--shard k/n` runs the indices `i` with `i % n == k − 1` and writes
//! their run files also as the lines of `DIR/shard-k-of-n.jsonl`, which [`merge()`] checks and
//! puts back together. The final CSV, plots and report are built from all run records in index
//! order, so sharded-and-merged, resumed and straight runs give the same bytes.
//!
//! Wall-clock figures (run times) are not reproducible, so they never enter a run record or a
//! deterministic output: a study that measures time returns them beside the record (its
//! [`Study::Timing`]), they go to `DIR/runs/timings-NNNNNN.json` (and `timings-shard-k-of-n.jsonl`
//! beside a shard file), and only the outputs whose names start with `timings` (`timings.csv`,
//! `timings_*.{png,svg}`) are drawn from them. Every other file of a study folder is the same
//! bytes from run to run.
//!
//! This module and its studies never import wgpu, winit or egui except behind
//! `#[cfg(feature = "render")]` (Fig. 2 and the frame time of the scale study).

pub mod authored;
pub mod baselines;
pub mod collisions;
mod error;
mod merge;
pub mod optimality;
pub mod paper;
pub mod plot;
mod provenance;
pub mod runs;
pub mod scale;
pub mod selfish;
pub mod stats;
pub mod sweep;

pub use error::{SettingsError, StudyError};
pub use merge::{merge, MergeError, ShardLineError};
pub use provenance::write_run_json;
pub use runs::{BadRun, Redone};

use crate::io::{read_err, write_atomic, write_err};
use crate::progress::Progress;
use rayon::prelude::*;
use runs::{fingerprint, run_path, timing_path, RunFile};
use serde::de::DeserializeOwned;
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

/// `k/n`: the `k`-th of `n` deterministic slices (1-based), runs with `index % n == k − 1`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// Which slice, 1..=n.
    pub k: usize,
    /// How many slices.
    pub n: usize,
}

/// A `--shard` that is not `K/N` with 1 ≤ K ≤ N.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("--shard: expected K/N with 1 ≤ K ≤ N, got `{given}`")]
pub struct BadShard {
    /// What was given.
    pub given: String,
}

impl std::str::FromStr for Shard {
    type Err = BadShard;
    fn from_str(s: &str) -> Result<Shard, BadShard> {
        let bad = || BadShard { given: s.into() };
        let (k, n) = s.split_once('/').ok_or_else(bad)?;
        let (k, n): (usize, usize) = (
            k.trim().parse().map_err(|_| bad())?,
            n.trim().parse().map_err(|_| bad())?,
        );
        if k == 0 || n == 0 || k > n {
            return Err(bad());
        }
        Ok(Shard { k, n })
    }
}

impl Shard {
    /// Whether run `index` belongs to this slice.
    pub fn has(self, index: usize) -> bool {
        index % self.n == self.k - 1
    }

    fn file_name(self) -> String {
        format!("shard-{}-of-{}.jsonl", self.k, self.n)
    }

    fn timings_file_name(self) -> String {
        format!("timings-{}", self.file_name())
    }
}

/// How to execute a study (none of it changes the results).
#[derive(Clone, Debug, Default)]
pub struct ExecOptions {
    /// Run only this slice and write its shard file; no final outputs.
    pub shard: Option<Shard>,
    /// Worker threads (default: rayon's).
    pub threads: Option<usize>,
    /// Draw a progress bar on stderr.
    pub progress: bool,
    /// Test hook: stop after this many new runs, as if killed, writing no final outputs.
    pub stop_after: Option<usize>,
    /// The command line `run.json` records once the study has written outputs (`None`: no
    /// `run.json`).
    pub argv: Option<Vec<String>>,
}

/// What an execution did.
#[derive(Clone, Debug, PartialEq)]
pub struct ExecReport {
    /// The study's folder.
    pub dir: PathBuf,
    /// Runs in the whole study.
    pub runs: usize,
    /// Runs done by this execution.
    pub ran: usize,
    /// Runs found done already.
    pub reused: usize,
    /// Runs whose file was there but unusable (truncated, another run's or study's, altered):
    /// redone, and counted in `ran`.
    pub redone: Vec<Redone>,
    /// Runs whose wall-clock figures are missing (their timing file was lost): left out of the
    /// `timings*` outputs, which nothing else depends on.
    pub untimed: usize,
    /// Final outputs written (empty for a shard or a stopped execution).
    pub outputs: Vec<PathBuf>,
}

crate::names::closed_set! {
    /// Every study's settings, as written to `DIR/study.json`; its kind ([`StudyKind`]) is the
    /// study's name, as in `study.json` and on the command line.
    #[derive(Clone, Debug, PartialEq)]
    #[serde(tag = "study", deny_unknown_fields)]
    pub enum StudyConfig with kind StudyKind {
        /// The paper's §IV: Table 1, Figs. 2–4.
        Paper(paper::PaperConfig) = "paper",
        /// Collisions against coalition size.
        Collisions(collisions::CollisionsConfig) = "collisions",
        /// Merge-and-split against the baselines on random instances.
        Optimality(optimality::OptimalityConfig) = "optimality",
        /// covey's methods against the 2024 methods and the exact bound.
        Baselines(baselines::BaselinesConfig) = "baselines",
        /// Time against fleet size.
        Scale(scale::ScaleConfig) = "scale",
        /// Selfish fractions and withholding against trust off and filter.
        Selfish(selfish::SelfishConfig) = "selfish",
        /// A grid over any scenario keys.
        Sweep(sweep::SweepConfig) = "sweep",
    }
}

/// One study: its runs and how their results become outputs.
pub trait Study: Sync {
    /// One run's result: a function of the study config and the run index only.
    type Record: Serialize + DeserializeOwned + Send;
    /// One run's wall-clock figures (not reproducible; `()` for a study that times nothing).
    type Timing: Serialize + DeserializeOwned + Send;
    /// The study seed.
    fn seed(&self) -> u64;
    /// Runs in the study.
    fn runs(&self) -> usize;
    /// Run `index` with its derived `seed`: the record, and the timing where the study measures
    /// one.
    fn run(
        &self,
        index: usize,
        seed: u64,
    ) -> Result<(Self::Record, Option<Self::Timing>), StudyError>;
    /// Writes the outputs from every run's record, in index order; returns the files written.
    /// None of them may depend on a wall clock.
    fn finish(&self, records: &[Self::Record], dir: &Path) -> Result<Vec<PathBuf>, StudyError>;
    /// Writes the `timings*` outputs from the records and the timings found (`None` where a
    /// run's timing file is missing); returns the files written. Nothing by default.
    fn finish_timings(
        &self,
        _records: &[Self::Record],
        _timings: &[Option<Self::Timing>],
        _dir: &Path,
    ) -> Result<Vec<PathBuf>, StudyError> {
        Ok(Vec::new())
    }
}

/// Most runs one study may have (replicates × points): each is a file under `runs/`, and a
/// million are hours of work and gigabytes of records. Checked before anything is allocated
/// or written (issue 28, case 1: `--seeds 1000000000000` aborted on allocation).
pub const MAX_STUDY_RUNS: f64 = 1e6;

/// A study of `runs` runs (counted in `f64`, so no product overflows) is within
/// [`MAX_STUDY_RUNS`].
pub fn check_runs(runs: f64) -> Result<(), StudyError> {
    if runs.is_nan() || runs > MAX_STUDY_RUNS {
        return Err(StudyError::TooManyRuns(runs));
    }
    Ok(())
}

pub use crate::rng::run_seed;

/// Runs (or resumes, or shards) `config` into `dir` on `opts.threads` worker threads (checked
/// first, against the same limit as every thread count), and once it has written outputs, its
/// `run.json` (with `opts.argv`).
pub fn execute(
    config: &StudyConfig,
    dir: &Path,
    opts: &ExecOptions,
) -> Result<ExecReport, StudyError> {
    if let Some(n) = opts.threads {
        crate::scenario::limits::check_threads(n).map_err(StudyError::Threads)?;
    }
    let mut report = execute_config(config, dir, opts)?;
    if let (false, Some(argv)) = (report.outputs.is_empty(), &opts.argv) {
        report.outputs.push(write_run_json(dir, argv.clone())?);
    }
    Ok(report)
}

/// [`execute`] without the checks and the record: the study `config` names.
fn execute_config(
    config: &StudyConfig,
    dir: &Path,
    opts: &ExecOptions,
) -> Result<ExecReport, StudyError> {
    match config {
        StudyConfig::Paper(c) => {
            execute_study(&paper::PaperStudy::new(c.clone())?, config, dir, opts)
        }
        StudyConfig::Collisions(c) => execute_study(
            &collisions::CollisionsStudy::new(c.clone())?,
            config,
            dir,
            opts,
        ),
        StudyConfig::Optimality(c) => execute_study(
            &optimality::OptimalityStudy::new(c.clone())?,
            config,
            dir,
            opts,
        ),
        StudyConfig::Baselines(c) => execute_study(
            &baselines::BaselinesStudy::new(c.clone())?,
            config,
            dir,
            opts,
        ),
        StudyConfig::Scale(c) => {
            execute_study(&scale::ScaleStudy::new(c.clone())?, config, dir, opts)
        }
        StudyConfig::Selfish(c) => {
            execute_study(&selfish::SelfishStudy::new(c.clone())?, config, dir, opts)
        }
        StudyConfig::Sweep(c) => {
            let study = sweep::SweepStudy::new(c.clone())?;
            sweep::extend(&study, dir)?;
            execute_study(&study, config, dir, opts)
        }
    }
}

pub(crate) fn config_json(config: &StudyConfig) -> String {
    serde_json::to_string_pretty(config).expect("a study config serialises") + "\n"
}

/// Writes `DIR/study.json`, or checks that the one there is the same study.
pub(crate) fn claim_dir(config: &StudyConfig, dir: &Path) -> Result<(), StudyError> {
    std::fs::create_dir_all(dir.join("runs")).map_err(write_err(dir))?;
    let path = dir.join("study.json");
    let text = config_json(config);
    match std::fs::read_to_string(&path) {
        Ok(old) if old == text => Ok(()),
        Ok(_) => Err(StudyError::ConfigMismatch {
            dir: dir.to_path_buf(),
        }),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            // Shards of a Slurm array may claim the same folder at once: each writes its own
            // temporary file, and the renames leave the same bytes whoever wins.
            Ok(write_atomic(&path, &text)?)
        }
        Err(e) => Err(read_err(&path)(e).into()),
    }
}

/// Run `index`'s record from its file, which must pass every check.
fn load_record<R: DeserializeOwned>(dir: &Path, index: usize, fp: &str) -> Result<R, StudyError> {
    let path = run_path(dir, index);
    runs::load(&path, index, fp).map_err(|reason| StudyError::BadRun {
        path,
        index,
        reason,
    })
}

/// Writes the run file of run `index` (and its timing file, if it measured one).
fn save_run<S: Study>(
    dir: &Path,
    index: usize,
    fp: &str,
    (record, timing): &(S::Record, Option<S::Timing>),
) -> Result<(), StudyError> {
    if let Some(t) = timing {
        let path = timing_path(dir, index);
        let file = RunFile::new(index, fp, t).map_err(StudyError::run(index))?;
        write_atomic(&path, file.to_line())?;
    }
    let path = run_path(dir, index);
    let file = RunFile::new(index, fp, record).map_err(StudyError::run(index))?;
    Ok(write_atomic(&path, file.to_line())?)
}

/// The runs of `mine` still to do, and those among them whose file was there but unusable.
fn scan<S: Study>(dir: &Path, fp: &str, mine: &[usize]) -> (Vec<usize>, Vec<Redone>) {
    let mut todo = Vec::new();
    let mut redone = Vec::new();
    for &i in mine {
        let path = run_path(dir, i);
        match runs::load::<S::Record>(&path, i, fp) {
            Ok(_) => {}
            Err(BadRun::Missing) => todo.push(i),
            Err(reason) => {
                todo.push(i);
                redone.push(Redone {
                    index: i,
                    path,
                    reason,
                });
            }
        }
    }
    (todo, redone)
}

/// Writes `DIR/shard-k-of-n.jsonl` (the run files of the shard, one a line, as they are) and,
/// where the runs were timed, `DIR/timings-shard-k-of-n.jsonl`.
fn write_shard<S: Study>(
    dir: &Path,
    fp: &str,
    shard: Shard,
    mine: &[usize],
) -> Result<Vec<PathBuf>, StudyError> {
    let mut text = String::new();
    let mut timings = String::new();
    for &i in mine {
        load_record::<S::Record>(dir, i, fp)?;
        let path = run_path(dir, i);
        text += crate::io::read_to_string(&path)?.trim_end();
        text.push('\n');
        if let Ok(t) = RunFile::read(&timing_path(dir, i)) {
            if t.check(i, fp).is_ok() {
                timings += &t.to_line();
            }
        }
    }
    let path = dir.join(shard.file_name());
    write_atomic(&path, &text)?;
    let tpath = dir.join(shard.timings_file_name());
    if timings.is_empty() {
        match std::fs::remove_file(&tpath) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
                return Err(write_err(&tpath)(e).into())
            }
            _ => {}
        }
        Ok(vec![path])
    } else {
        write_atomic(&tpath, &timings)?;
        Ok(vec![path, tpath])
    }
}

fn execute_study<S: Study>(
    study: &S,
    config: &StudyConfig,
    dir: &Path,
    opts: &ExecOptions,
) -> Result<ExecReport, StudyError> {
    let total = study.runs();
    check_runs(total as f64)?;
    claim_dir(config, dir)?;
    let fp = fingerprint(config);
    let mine: Vec<usize> = (0..total)
        .filter(|&i| opts.shard.is_none_or(|s| s.has(i)))
        .collect();
    let (mut pending, mut redone) = scan::<S>(dir, &fp, &mine);
    let reused = mine.len() - pending.len();
    let stopped = opts.stop_after.is_some_and(|k| k < pending.len());
    if let Some(k) = opts.stop_after {
        pending.truncate(k);
        redone.retain(|r| pending.contains(&r.index));
    }
    let done = AtomicUsize::new(0);
    let bar = Mutex::new(Progress::new("study", pending.len() as f64, opts.progress));
    let work = || {
        pending.par_iter().try_for_each(|&i| {
            let ran = study.run(i, run_seed(study.seed(), i))?;
            save_run::<S>(dir, i, &fp, &ran)?;
            let d = done.fetch_add(1, Ordering::Relaxed) + 1;
            if let Ok(mut b) = bar.lock() {
                b.update(d as f64, &format!("{d}/{} runs", pending.len()));
            }
            Ok::<(), StudyError>(())
        })
    };
    match opts.threads {
        Some(t) => rayon::ThreadPoolBuilder::new()
            .num_threads(t.max(1))
            .build()
            .map_err(StudyError::ThreadPool)?
            .install(work)?,
        None => work()?,
    }
    bar.lock().map(|mut b| b.finish()).ok();
    let mut report = ExecReport {
        dir: dir.to_path_buf(),
        runs: total,
        ran: pending.len(),
        reused,
        redone,
        untimed: 0,
        outputs: Vec::new(),
    };
    if stopped {
        return Ok(report);
    }
    if let Some(shard) = opts.shard {
        report.outputs = write_shard::<S>(dir, &fp, shard, &mine)?;
        return Ok(report);
    }
    let records: Vec<S::Record> = (0..total)
        .map(|i| load_record(dir, i, &fp))
        .collect::<Result<_, _>>()?;
    let timings: Vec<Option<S::Timing>> = (0..total)
        .map(|i| runs::load(&timing_path(dir, i), i, &fp).ok())
        .collect();
    report.outputs = study.finish(&records, dir)?;
    let timed = study.finish_timings(&records, &timings, dir)?;
    if !timed.is_empty() {
        report.untimed = timings.iter().filter(|t| t.is_none()).count();
    }
    report.outputs.extend(timed);
    Ok(report)
}

pub(crate) fn runs_of(config: &StudyConfig) -> Result<usize, StudyError> {
    Ok(match config {
        StudyConfig::Paper(c) => paper::PaperStudy::new(c.clone())?.runs(),
        StudyConfig::Collisions(c) => collisions::CollisionsStudy::new(c.clone())?.runs(),
        StudyConfig::Optimality(c) => optimality::OptimalityStudy::new(c.clone())?.runs(),
        StudyConfig::Baselines(c) => baselines::BaselinesStudy::new(c.clone())?.runs(),
        StudyConfig::Scale(c) => scale::ScaleStudy::new(c.clone())?.runs(),
        StudyConfig::Selfish(c) => selfish::SelfishStudy::new(c.clone())?.runs(),
        StudyConfig::Sweep(c) => sweep::SweepStudy::new(c.clone())?.runs(),
    })
}

/// Writes `text` to `dir/name` atomically and returns the path.
pub(crate) fn write_output(dir: &Path, name: &str, text: &str) -> Result<PathBuf, StudyError> {
    let path = dir.join(name);
    write_atomic(&path, text)?;
    Ok(path)
}

/// Writes `rows` as `dir/name` through the `csv` crate: the header is the row struct's field
/// names (serde), every field quoted where it must be; an empty table still has its header
/// (taken from `R::default()`). The one place the studies write CSV.
pub(crate) fn write_csv<R: Serialize + Default>(
    dir: &Path,
    name: &str,
    rows: &[R],
) -> Result<PathBuf, StudyError> {
    let path = dir.join(name);
    let fail = |source| StudyError::Csv {
        path: path.clone(),
        source,
    };
    let mut w = csv::Writer::from_writer(Vec::new());
    if rows.is_empty() {
        let mut probe = csv::Writer::from_writer(Vec::new());
        probe.serialize(R::default()).map_err(fail)?;
        let bytes = probe
            .into_inner()
            .map_err(|e| fail(e.into_error().into()))?;
        let text = String::from_utf8_lossy(&bytes);
        let header = text.lines().next().unwrap_or_default();
        return write_output(dir, name, &format!("{header}\n"));
    }
    for r in rows {
        w.serialize(r).map_err(fail)?;
    }
    let bytes = w.into_inner().map_err(|e| fail(e.into_error().into()))?;
    write_atomic(&path, &bytes)?;
    Ok(path)
}

/// A list of ids as one CSV cell: a JSON array, `[1,4,5]`.
pub(crate) fn id_list(ids: &[u32]) -> String {
    let v: Vec<String> = ids.iter().map(|i| i.to_string()).collect();
    format!("[{}]", v.join(","))
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde::Deserialize;

    #[derive(Default, Serialize, Deserialize, PartialEq, Debug)]
    struct Row {
        name: String,
        ids: String,
        x: Option<f64>,
    }

    #[test]
    fn csv_rows_round_trip_with_their_header() {
        let dir = tempfile::tempdir().unwrap();
        let rows = vec![
            Row {
                name: "S1{U1,U3}".into(),
                ids: id_list(&[1, 4, 5]),
                x: Some(0.5),
            },
            Row {
                name: "b".into(),
                ids: id_list(&[]),
                x: None,
            },
        ];
        let p = write_csv(dir.path(), "t.csv", &rows).unwrap();
        let text = std::fs::read_to_string(&p).unwrap();
        assert!(
            text.starts_with("name,ids,x\n\"S1{U1,U3}\",\"[1,4,5]\",0.5\n"),
            "{text}"
        );
        let back: Vec<Row> = csv::Reader::from_path(&p)
            .unwrap()
            .deserialize()
            .collect::<Result<_, _>>()
            .unwrap();
        assert_eq!(back, rows);
        let p = write_csv::<Row>(dir.path(), "e.csv", &[]).unwrap();
        assert_eq!(std::fs::read_to_string(p).unwrap(), "name,ids,x\n");
    }

    #[test]
    fn shards_partition_the_runs() {
        let shards: Vec<Shard> = (1..=3).map(|k| Shard { k, n: 3 }).collect();
        for i in 0..20 {
            assert_eq!(shards.iter().filter(|s| s.has(i)).count(), 1);
        }
        assert_eq!("2/3".parse::<Shard>(), Ok(Shard { k: 2, n: 3 }));
        assert!("0/3".parse::<Shard>().is_err());
        assert!("4/3".parse::<Shard>().is_err());
        assert!("x".parse::<Shard>().is_err());
    }

    #[test]
    fn run_seeds_depend_on_seed_and_index_only() {
        assert_eq!(run_seed(1, 5), run_seed(1, 5));
        assert_ne!(run_seed(1, 5), run_seed(1, 6));
        assert_ne!(run_seed(1, 5), run_seed(2, 5));
    }
}
