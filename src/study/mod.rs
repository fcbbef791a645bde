//! Studies: many runs turned into tables and figures (MODEL.md §9).
//!
//! A study is a list of independent runs, each a pure function of (study config, run index): its
//! seed is drawn from the stream `(study seed, StudyRun, [index])`, so a run's result does not
//! depend on thread count, sharding or which runs were done before. Each finished run is written
//! atomically to `DIR/runs/NNNNNN.json`; a restarted study skips the runs whose file exists, and
//! `--shard k/n` runs the indices `i` with `i % n == k − 1` and writes them also as
//! `DIR/shard-k-of-n.jsonl`, which [`merge`] puts back together. The final CSV, plots and report
//! are built from all run results in index order, so sharded-and-merged, resumed and straight runs
//! give the same bytes.
//!
//! This module and its studies never import wgpu, winit or egui except behind
//! `#[cfg(feature = "render")]` (Fig. 2 and the frame time of the scale study).

pub mod collisions;
pub mod optimality;
pub mod paper;
pub mod plot;
pub mod scale;
pub mod selfish;
pub mod stats;

use crate::io::write_atomic;
use crate::progress::Progress;
use rand::RngCore;
use rayon::prelude::*;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

/// What can go wrong in a study.
#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    /// Reading or writing a file.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The error.
        source: std::io::Error,
    },
    /// A file that does not parse.
    #[error("{path}: cannot parse: {message}")]
    Parse {
        /// The file.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
    /// The folder holds another study's runs.
    #[error(
        "{dir}: holds a different study (its study.json differs); use another --out or delete it"
    )]
    ConfigMismatch {
        /// The folder.
        dir: PathBuf,
    },
    /// Bad settings.
    #[error("{0}")]
    Invalid(String),
    /// Shards that do not add up to the whole study.
    #[error("merge: {0}")]
    Merge(String),
    /// One run failed.
    #[error("run {index}: {message}")]
    Run {
        /// The run.
        index: usize,
        /// What went wrong.
        message: String,
    },
    /// A plot could not be drawn.
    #[error("plot {path}: {message}")]
    Plot {
        /// The file.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> StudyError + '_ {
    move |source| StudyError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// `k/n`: the `k`-th of `n` deterministic slices (1-based), runs with `index % n == k − 1`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// Which slice, 1..=n.
    pub k: usize,
    /// How many slices.
    pub n: usize,
}

impl std::str::FromStr for Shard {
    type Err = String;
    fn from_str(s: &str) -> Result<Shard, String> {
        let bad = || format!("--shard: expected K/N with 1 ≤ K ≤ N, got `{s}`");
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
}

/// What an execution did.
#[derive(Clone, Debug, PartialEq)]
pub struct ExecReport {
    /// Runs in the whole study.
    pub runs: usize,
    /// Runs done by this execution.
    pub ran: usize,
    /// Runs found done already.
    pub reused: usize,
    /// Final outputs written (empty for a shard or a stopped execution).
    pub outputs: Vec<PathBuf>,
}

/// Every study's settings, as written to `DIR/study.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "study", rename_all = "kebab-case", deny_unknown_fields)]
pub enum StudyConfig {
    /// The paper's §IV: Table 1, Figs. 2–4.
    Paper(paper::PaperConfig),
    /// Collisions against coalition size.
    Collisions(collisions::CollisionsConfig),
    /// Merge-and-split against the baselines on random instances.
    Optimality(optimality::OptimalityConfig),
    /// Time against fleet size.
    Scale(scale::ScaleConfig),
    /// Selfish fractions and withholding against trust off and filter.
    Selfish(selfish::SelfishConfig),
}

/// One study: its runs and how their results become outputs.
pub trait Study: Sync {
    /// One run's result.
    type Record: Serialize + DeserializeOwned + Send;
    /// The study seed.
    fn seed(&self) -> u64;
    /// Runs in the study.
    fn runs(&self) -> usize;
    /// Run `index` with its derived `seed`.
    fn run(&self, index: usize, seed: u64) -> Result<Self::Record, StudyError>;
    /// Writes the outputs from every run's record, in index order; returns the files written.
    fn finish(&self, records: &[Self::Record], dir: &Path) -> Result<Vec<PathBuf>, StudyError>;
}

/// The seed of run `index` of a study seeded `seed`.
pub fn run_seed(seed: u64, index: usize) -> u64 {
    crate::rng::stream(seed, crate::rng::Purpose::StudyRun, &[index as u64]).next_u64()
}

/// Runs (or resumes, or shards) `config` into `dir`.
pub fn execute(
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
        StudyConfig::Scale(c) => {
            execute_study(&scale::ScaleStudy::new(c.clone())?, config, dir, opts)
        }
        StudyConfig::Selfish(c) => {
            execute_study(&selfish::SelfishStudy::new(c.clone())?, config, dir, opts)
        }
    }
}

fn run_path(dir: &Path, index: usize) -> PathBuf {
    dir.join("runs").join(format!("{index:06}.json"))
}

fn config_json(config: &StudyConfig) -> String {
    serde_json::to_string_pretty(config).expect("a study config serialises") + "\n"
}

/// Writes `DIR/study.json`, or checks that the one there is the same study.
fn claim_dir(config: &StudyConfig, dir: &Path) -> Result<(), StudyError> {
    std::fs::create_dir_all(dir.join("runs")).map_err(io(dir))?;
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
            let tmp = path.with_extension(format!("json.{}.tmp", std::process::id()));
            std::fs::write(&tmp, &text)
                .and_then(|_| std::fs::rename(&tmp, &path))
                .map_err(io(&path))
        }
        Err(e) => Err(io(&path)(e)),
    }
}

fn read_record<R: DeserializeOwned>(path: &Path) -> Result<R, StudyError> {
    let text = std::fs::read_to_string(path).map_err(io(path))?;
    serde_json::from_str(&text).map_err(|e| StudyError::Parse {
        path: path.to_path_buf(),
        message: e.to_string(),
    })
}

fn execute_study<S: Study>(
    study: &S,
    config: &StudyConfig,
    dir: &Path,
    opts: &ExecOptions,
) -> Result<ExecReport, StudyError> {
    claim_dir(config, dir)?;
    let total = study.runs();
    let mine: Vec<usize> = (0..total)
        .filter(|&i| opts.shard.is_none_or(|s| s.has(i)))
        .collect();
    let mut pending: Vec<usize> = mine
        .iter()
        .copied()
        .filter(|&i| !run_path(dir, i).exists())
        .collect();
    let reused = mine.len() - pending.len();
    let stopped = opts.stop_after.is_some_and(|k| k < pending.len());
    if let Some(k) = opts.stop_after {
        pending.truncate(k);
    }
    let done = AtomicUsize::new(0);
    let bar = Mutex::new(Progress::new("study", pending.len() as f64, opts.progress));
    let work = || {
        pending.par_iter().try_for_each(|&i| {
            let record = study.run(i, run_seed(study.seed(), i))?;
            let path = run_path(dir, i);
            let text = serde_json::to_string(&record).expect("a record serialises") + "\n";
            write_atomic(&path, &text).map_err(io(&path))?;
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
            .map_err(|e| StudyError::Invalid(format!("thread pool: {e}")))?
            .install(work)?,
        None => work()?,
    }
    bar.lock().map(|mut b| b.finish()).ok();
    let mut report = ExecReport {
        runs: total,
        ran: pending.len(),
        reused,
        outputs: Vec::new(),
    };
    if stopped {
        return Ok(report);
    }
    if let Some(shard) = opts.shard {
        let path = dir.join(shard.file_name());
        let mut text = String::new();
        for &i in &mine {
            let rec = std::fs::read_to_string(run_path(dir, i)).map_err(io(&run_path(dir, i)))?;
            let line = ShardLine {
                index: i,
                record: rec.trim_end().to_string(),
            };
            text += &serde_json::to_string(&line).expect("serialises");
            text.push('\n');
        }
        write_atomic(&path, &text).map_err(io(&path))?;
        report.outputs.push(path);
        return Ok(report);
    }
    let records: Vec<S::Record> = (0..total)
        .map(|i| read_record(&run_path(dir, i)))
        .collect::<Result<_, _>>()?;
    report.outputs = study.finish(&records, dir)?;
    Ok(report)
}

/// One line of a shard file: the run's file as it was written (a string, so that merging gives
/// back the same bytes).
#[derive(Serialize, Deserialize)]
struct ShardLine {
    index: usize,
    record: String,
}

/// Combines shard files (or folders holding `study.json` and `shard-*.jsonl`) into `out` and
/// writes the study's final outputs there, exactly as an unsharded run would.
pub fn merge(inputs: &[PathBuf], out: &Path, opts: &ExecOptions) -> Result<ExecReport, StudyError> {
    let mut files: Vec<PathBuf> = Vec::new();
    for p in inputs {
        if p.is_dir() {
            let mut found: Vec<PathBuf> = std::fs::read_dir(p)
                .map_err(io(p))?
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|f| {
                    f.file_name()
                        .and_then(|n| n.to_str())
                        .is_some_and(|n| n.starts_with("shard-") && n.ends_with(".jsonl"))
                })
                .collect();
            found.sort();
            files.extend(found);
        } else {
            files.push(p.clone());
        }
    }
    if files.is_empty() {
        return Err(StudyError::Merge("no shard files given or found".into()));
    }
    let mut config: Option<StudyConfig> = None;
    let mut records: std::collections::BTreeMap<usize, String> = Default::default();
    for f in &files {
        let folder = f.parent().unwrap_or(Path::new("."));
        let cpath = folder.join("study.json");
        let text = std::fs::read_to_string(&cpath).map_err(io(&cpath))?;
        let c: StudyConfig = serde_json::from_str(&text).map_err(|e| StudyError::Parse {
            path: cpath.clone(),
            message: e.to_string(),
        })?;
        match &config {
            Some(old) if *old != c => {
                return Err(StudyError::Merge(format!(
                    "{} belongs to a different study than the first shard",
                    f.display()
                )))
            }
            _ => config = Some(c),
        }
        let text = std::fs::read_to_string(f).map_err(io(f))?;
        for (n, line) in text
            .lines()
            .enumerate()
            .filter(|(_, l)| !l.trim().is_empty())
        {
            let l: ShardLine = serde_json::from_str(line).map_err(|e| StudyError::Parse {
                path: f.clone(),
                message: format!("line {}: {e}", n + 1),
            })?;
            records.insert(l.index, l.record);
        }
    }
    let config = config.expect("at least one shard");
    let total = runs_of(&config)?;
    if let Some(missing) = (0..total).find(|i| !records.contains_key(i)) {
        return Err(StudyError::Merge(format!(
            "run {missing} of {total} is in none of the shards"
        )));
    }
    claim_dir(&config, out)?;
    for (i, text) in records.range(0..total) {
        let path = run_path(out, *i);
        write_atomic(&path, &format!("{text}\n")).map_err(io(&path))?;
    }
    execute(
        &config,
        out,
        &ExecOptions {
            shard: None,
            stop_after: None,
            ..opts.clone()
        },
    )
}

fn runs_of(config: &StudyConfig) -> Result<usize, StudyError> {
    Ok(match config {
        StudyConfig::Paper(c) => paper::PaperStudy::new(c.clone())?.runs(),
        StudyConfig::Collisions(c) => collisions::CollisionsStudy::new(c.clone())?.runs(),
        StudyConfig::Optimality(c) => optimality::OptimalityStudy::new(c.clone())?.runs(),
        StudyConfig::Scale(c) => scale::ScaleStudy::new(c.clone())?.runs(),
        StudyConfig::Selfish(c) => selfish::SelfishStudy::new(c.clone())?.runs(),
    })
}

/// Writes `text` to `dir/name` atomically and returns the path.
pub(crate) fn write_output(dir: &Path, name: &str, text: &str) -> Result<PathBuf, StudyError> {
    let path = dir.join(name);
    write_atomic(&path, text).map_err(io(&path))?;
    Ok(path)
}

#[cfg(test)]
mod tests {
    use super::*;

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
