//! `covey study merge`: shard files back into one study folder, trusting nothing it reads. Every
//! line must be a whole run file of this study (its checksum, the fingerprint of the
//! `study.json` beside the shard, an index below the study's run count); the same index twice is
//! accepted only with the same record. The first line that fails is a [`StudyError::Shard`]
//! naming the file, the line and the run index. Timing lines (`timings-shard-*.jsonl`, beside a
//! shard) are checked the same way, except that two timings of one run may differ (a run done
//! twice takes different times): the first is kept.

use super::runs::{fingerprint, run_path, timing_path, BadRun, RunFile};
use super::{claim_dir, execute, runs_of, ExecOptions, ExecReport, StudyConfig, StudyError};
use crate::io::{read_err, write_atomic};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Shard files that do not make up one whole study.
#[derive(Debug, thiserror::Error)]
pub enum MergeError {
    /// A timings file given in place of its shard.
    #[error(
        "{}: a timings file, not a shard; give its shard file (the timings beside it are merged \
         with it)",
        .0.display()
    )]
    TimingsFile(PathBuf),
    /// Nothing to merge.
    #[error("no shard files given or found")]
    NoShards,
    /// A shard's folder without a readable `study.json`.
    #[error(
        "{}: {error} (a shard is merged from the folder it was run in, beside its study.json)",
        path.display()
    )]
    NoStudyJson {
        /// The `study.json` looked for.
        path: PathBuf,
        /// The I/O error.
        error: std::io::Error,
    },
    /// A `study.json` that is not a study's settings.
    #[error("{}: cannot parse: {error}", path.display())]
    BadStudyJson {
        /// The file.
        path: PathBuf,
        /// serde's error.
        error: serde_json::Error,
    },
    /// Shards of two studies.
    #[error(
        "{} belongs to a different study than {} (their study.json differ)",
        file.display(),
        first.display()
    )]
    OtherStudy {
        /// The shard of the other study.
        file: PathBuf,
        /// The first shard.
        first: PathBuf,
    },
    /// Runs that no shard holds.
    #[error("{}", missing_message(.missing, *.total, .files))]
    Missing {
        /// The runs no shard holds.
        missing: Vec<usize>,
        /// Runs in the study.
        total: usize,
        /// The shard files given.
        files: Vec<PathBuf>,
    },
}

/// The shard files named by `inputs`: files as given, folders as the `shard-*.jsonl` they hold.
fn shard_files(inputs: &[PathBuf]) -> Result<Vec<PathBuf>, StudyError> {
    let mut files: Vec<PathBuf> = Vec::new();
    for p in inputs {
        if p.is_dir() {
            let mut found: Vec<PathBuf> = std::fs::read_dir(p)
                .map_err(read_err(p))?
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|f| {
                    f.file_name()
                        .and_then(|n| n.to_str())
                        .is_some_and(|n| n.starts_with("shard-") && n.ends_with(".jsonl"))
                })
                .collect();
            found.sort();
            files.extend(found);
        } else if p
            .file_name()
            .and_then(|n| n.to_str())
            .is_some_and(|n| n.starts_with("timings-"))
        {
            return Err(MergeError::TimingsFile(p.clone()).into());
        } else {
            files.push(p.clone());
        }
    }
    if files.is_empty() {
        return Err(MergeError::NoShards.into());
    }
    Ok(files)
}

/// The study of shard file `f`: the `study.json` in its folder.
fn study_of(f: &Path) -> Result<StudyConfig, StudyError> {
    let folder = f.parent().unwrap_or(Path::new("."));
    let cpath = folder.join("study.json");
    let text = std::fs::read_to_string(&cpath).map_err(|error| MergeError::NoStudyJson {
        path: cpath.clone(),
        error,
    })?;
    serde_json::from_str(&text).map_err(|error| {
        MergeError::BadStudyJson {
            path: cpath.clone(),
            error,
        }
        .into()
    })
}

/// What is wrong with one line of a shard file.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ShardLineError {
    /// Not a whole run file (truncated, not JSON, a bad checksum).
    #[error("the line {0}")]
    NotRunFile(BadRun),
    /// A run file of another study or covey version.
    #[error("run {index}: the line {reason}")]
    OtherStudy {
        /// The run.
        index: usize,
        /// Why.
        reason: BadRun,
    },
    /// An index the study does not have.
    #[error(
        "run index {index} is out of range: this study has {total} runs (0 to {})",
        .total - 1
    )]
    OutOfRange {
        /// The run index of the line.
        index: usize,
        /// Runs in the study.
        total: usize,
    },
    /// The same run as an earlier line with another result.
    #[error(
        "run {index} conflicts with {}:{first_line}: the same index with a different result",
        first_path.display()
    )]
    Conflict {
        /// The run.
        index: usize,
        /// The shard file of the earlier line.
        first_path: PathBuf,
        /// The earlier line, 1-based.
        first_line: usize,
    },
}

/// Where a line came from.
#[derive(Clone)]
struct At {
    path: PathBuf,
    line: usize,
}

/// The checked run files of one merge, by index.
struct Lines {
    fingerprint: String,
    total: usize,
    runs: BTreeMap<usize, (RunFile, At)>,
    timings: BTreeMap<usize, RunFile>,
}

impl Lines {
    /// Reads `f` (run lines) or, with `timings`, its timing lines, checking each.
    fn add_file(&mut self, f: &Path, timings: bool) -> Result<(), StudyError> {
        let text = crate::io::read_to_string(f)?;
        for (n, line) in text.lines().enumerate() {
            if line.trim().is_empty() {
                continue;
            }
            let at = At {
                path: f.to_path_buf(),
                line: n + 1,
            };
            let fail = |problem| StudyError::Shard {
                path: at.path.clone(),
                line: at.line,
                problem,
            };
            let run = RunFile::parse(line).map_err(|e| fail(ShardLineError::NotRunFile(e)))?;
            let i = run.index;
            run.check_study(&self.fingerprint)
                .map_err(|reason| fail(ShardLineError::OtherStudy { index: i, reason }))?;
            if i >= self.total {
                return Err(fail(ShardLineError::OutOfRange {
                    index: i,
                    total: self.total,
                }));
            }
            if timings {
                self.timings.entry(i).or_insert(run);
                continue;
            }
            match self.runs.get(&i) {
                Some((old, first)) if old.record != run.record => {
                    return Err(fail(ShardLineError::Conflict {
                        index: i,
                        first_path: first.path.clone(),
                        first_line: first.line,
                    }))
                }
                Some(_) => {}
                None => {
                    self.runs.insert(i, (run, at));
                }
            }
        }
        Ok(())
    }
}

/// `(k, n)` of a file named `shard-k-of-n.jsonl`.
fn shard_of(f: &Path) -> Option<(usize, usize)> {
    let name = f.file_name()?.to_str()?;
    let (k, n) = name
        .strip_prefix("shard-")?
        .strip_suffix(".jsonl")?
        .split_once("-of-")?;
    Some((k.parse().ok()?, n.parse().ok()?))
}

/// Why a merge cannot finish: the runs no shard holds and, where the shard files agree on how
/// many slices there are, the slices those runs belong to (`--shard k/n` runs `i % n == k − 1`),
/// each said to be missing or incomplete.
fn missing_message(missing: &[usize], total: usize, files: &[PathBuf]) -> String {
    let list = |v: &[usize]| {
        let shown: Vec<String> = v.iter().take(10).map(|i| i.to_string()).collect();
        let more = v.len().saturating_sub(10);
        if more > 0 {
            format!("{} and {more} more", shown.join(", "))
        } else {
            shown.join(", ")
        }
    };
    let runs = if missing.len() == 1 {
        format!("run {} of {total} is in none of the shards", missing[0])
    } else {
        format!(
            "{} of the {total} runs are in none of the shards (runs {})",
            missing.len(),
            list(missing)
        )
    };
    let found: Vec<(usize, usize)> = files.iter().filter_map(|f| shard_of(f)).collect();
    let Some(&(_, n)) = found.first() else {
        return runs;
    };
    if found.iter().any(|s| s.1 != n) {
        return runs;
    }
    let mut slices: Vec<usize> = missing.iter().map(|i| i % n + 1).collect();
    slices.dedup();
    slices.sort_unstable();
    slices.dedup();
    let said: Vec<String> = slices
        .iter()
        .map(|&k| {
            let state = if found.iter().any(|s| s.0 == k) {
                "incomplete"
            } else {
                "missing"
            };
            format!("{k} ({state})")
        })
        .collect();
    format!(
        "{runs}: shard(s) {} of {n} not done; run them (`--shard K/{n}` into the same folder \
         resumes) and merge again",
        said.join(", ")
    )
}

/// Combines shard files (or folders holding `study.json` and `shard-*.jsonl`) into `out` and
/// writes the study's final outputs there, exactly as an unsharded run would. Refuses lines that
/// are not whole run files of this study, out-of-range indices and conflicting duplicates.
pub fn merge(inputs: &[PathBuf], out: &Path, opts: &ExecOptions) -> Result<ExecReport, StudyError> {
    let files = shard_files(inputs)?;
    let config = study_of(&files[0])?;
    for f in &files[1..] {
        if study_of(f)? != config {
            return Err(MergeError::OtherStudy {
                file: f.clone(),
                first: files[0].clone(),
            }
            .into());
        }
    }
    let total = runs_of(&config)?;
    let mut lines = Lines {
        fingerprint: fingerprint(&config),
        total,
        runs: BTreeMap::new(),
        timings: BTreeMap::new(),
    };
    for f in &files {
        lines.add_file(f, false)?;
        let name = f.file_name().and_then(|n| n.to_str()).unwrap_or_default();
        let t = f.with_file_name(format!("timings-{name}"));
        if t.is_file() {
            lines.add_file(&t, true)?;
        }
    }
    let missing: Vec<usize> = (0..total).filter(|i| !lines.runs.contains_key(i)).collect();
    if !missing.is_empty() {
        return Err(MergeError::Missing {
            missing,
            total,
            files,
        }
        .into());
    }
    claim_dir(&config, out)?;
    for (i, (run, _)) in &lines.runs {
        let path = run_path(out, *i);
        write_atomic(&path, run.to_line())?;
    }
    for (i, t) in &lines.timings {
        let path = timing_path(out, *i);
        write_atomic(&path, t.to_line())?;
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
