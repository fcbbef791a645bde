//! Run files: one finished run of a study, as `DIR/runs/NNNNNN.json` and as one line of a shard
//! file (the same bytes). Each carries its index, the study's fingerprint (its kind, every
//! parameter and the covey version) and a checksum, so that resume and merge can tell a run file
//! that belongs here from one copied over another run, left by another study or covey version,
//! cut short or altered, and never trust the latter.
//!
//! Wall-clock figures never go in a run file: a run that measures time writes them to its timing
//! file `DIR/runs/timings-NNNNNN.json` (same layout), which only the `timings*` outputs read.
//!
//! Depends on the study configuration and nothing else of the crate.

use super::StudyConfig;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The fingerprint of a study: `KIND-VERSION-CRC`, where CRC is the CRC-32 of the canonical
/// `study.json` (every parameter) and the covey version. Two studies share it only if they would
/// compute the same runs.
pub fn fingerprint(config: &StudyConfig) -> String {
    let version = env!("CARGO_PKG_VERSION");
    let mut h = crc32fast::Hasher::new();
    h.update(super::config_json(config).as_bytes());
    h.update(version.as_bytes());
    format!("{}-{version}-{:08x}", config.kind(), h.finalize())
}

/// `DIR/runs/NNNNNN.json`.
pub fn run_path(dir: &Path, index: usize) -> PathBuf {
    dir.join("runs").join(format!("{index:06}.json"))
}

/// `DIR/runs/timings-NNNNNN.json`: the run's wall-clock figures (not reproducible).
pub fn timing_path(dir: &Path, index: usize) -> PathBuf {
    dir.join("runs").join(format!("timings-{index:06}.json"))
}

/// Why a run file cannot be used (and the run is redone, or the merge refused).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum BadRun {
    /// There is no file.
    #[error("does not exist")]
    Missing,
    /// The file exists but cannot be read.
    #[error("cannot be read ({0})")]
    Unreadable(String),
    /// The file ends before its JSON does.
    #[error("is truncated ({0})")]
    Truncated(String),
    /// The file is not a run file.
    #[error("is not a run file ({0})")]
    NotRunFile(String),
    /// The checksum does not match the content.
    #[error("does not match its checksum (altered or corrupted)")]
    BadChecksum,
    /// The file is another run's.
    #[error("holds run {found}, not run {expected} (copied from another run?)")]
    WrongIndex {
        /// The index in the file.
        found: usize,
        /// The index its name says.
        expected: usize,
    },
    /// The file was written by another study, or by another covey version.
    #[error(
        "belongs to another study or covey version (fingerprint {found}, this study's is {expected})"
    )]
    ForeignStudy {
        /// The fingerprint in the file.
        found: String,
        /// This study's.
        expected: String,
    },
    /// The record does not have this study's shape.
    #[error("holds a record that does not fit this study ({0})")]
    BadRecord(String),
}

/// One run's file: index, fingerprint, checksum and the record.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunFile {
    /// Run index.
    pub index: usize,
    /// The study's [`fingerprint`].
    pub fingerprint: String,
    /// CRC-32 (hex) of the index, the fingerprint and the record's canonical JSON.
    pub checksum: String,
    /// The run's result (the study's record, or its timing).
    pub record: serde_json::Value,
}

fn checksum(index: usize, fingerprint: &str, record: &serde_json::Value) -> String {
    let mut h = crc32fast::Hasher::new();
    h.update(format!("{index}\n{fingerprint}\n").as_bytes());
    // A `Value` serialises canonically: keys sorted, numbers as the shortest round-trip form.
    h.update(record.to_string().as_bytes());
    format!("{:08x}", h.finalize())
}

impl RunFile {
    /// The file of run `index` of the study fingerprinted `fingerprint`.
    pub fn new<R: Serialize>(
        index: usize,
        fingerprint: &str,
        record: &R,
    ) -> Result<RunFile, serde_json::Error> {
        let record = serde_json::to_value(record)?;
        Ok(RunFile {
            index,
            fingerprint: fingerprint.to_string(),
            checksum: checksum(index, fingerprint, &record),
            record,
        })
    }

    /// The file's text: one line, newline-terminated (a shard file is these lines).
    pub fn to_line(&self) -> String {
        let mut s = serde_json::to_string(self).expect("a run file serialises");
        s.push('\n');
        s
    }

    /// Parses one run file (or shard line) and checks its checksum.
    pub fn parse(text: &str) -> Result<RunFile, BadRun> {
        let f: RunFile = serde_json::from_str(text).map_err(|e| {
            if e.is_eof() {
                BadRun::Truncated(e.to_string())
            } else {
                BadRun::NotRunFile(e.to_string())
            }
        })?;
        if checksum(f.index, &f.fingerprint, &f.record) != f.checksum {
            return Err(BadRun::BadChecksum);
        }
        Ok(f)
    }

    /// Reads and parses `path` ([`BadRun::Missing`] when there is no file).
    pub fn read(path: &Path) -> Result<RunFile, BadRun> {
        match std::fs::read_to_string(path) {
            Ok(text) => RunFile::parse(&text),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Err(BadRun::Missing),
            Err(e) => Err(BadRun::Unreadable(e.to_string())),
        }
    }

    /// Checks that this is run `index` of the study fingerprinted `fingerprint`.
    pub fn check(&self, index: usize, fingerprint: &str) -> Result<(), BadRun> {
        if self.index != index {
            return Err(BadRun::WrongIndex {
                found: self.index,
                expected: index,
            });
        }
        self.check_study(fingerprint)
    }

    /// Checks that this run belongs to the study fingerprinted `fingerprint`.
    pub fn check_study(&self, fingerprint: &str) -> Result<(), BadRun> {
        if self.fingerprint != fingerprint {
            return Err(BadRun::ForeignStudy {
                found: self.fingerprint.clone(),
                expected: fingerprint.to_string(),
            });
        }
        Ok(())
    }

    /// The record as the study's type.
    pub fn record<R: DeserializeOwned>(&self) -> Result<R, BadRun> {
        R::deserialize(&self.record).map_err(|e| BadRun::BadRecord(e.to_string()))
    }
}

/// Reads `path` as run `index` of the study fingerprinted `fingerprint` and returns its record.
pub fn load<R: DeserializeOwned>(
    path: &Path,
    index: usize,
    fingerprint: &str,
) -> Result<R, BadRun> {
    let f = RunFile::read(path)?;
    f.check(index, fingerprint)?;
    f.record()
}

/// A run whose file was there but could not be used, so it was run again.
#[derive(Clone, Debug, PartialEq)]
pub struct Redone {
    /// The run.
    pub index: usize,
    /// Its file.
    pub path: PathBuf,
    /// What was wrong with it.
    pub reason: BadRun,
}

impl std::fmt::Display for Redone {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{}: redoing run {}: the file {}",
            self.path.display(),
            self.index,
            self.reason
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_run_file_round_trips_and_catches_every_kind_of_damage() {
        let rec = serde_json::json!({"b": 1.5, "a": [1, 2], "n": null});
        let f = RunFile::new(5, "optimality-0.1.0-00000000", &rec).unwrap();
        let line = f.to_line();
        assert!(line.ends_with("}\n") && line.matches('\n').count() == 1);
        let back = RunFile::parse(&line).unwrap();
        assert_eq!(back, f);
        assert_eq!(back.check(5, &f.fingerprint), Ok(()));
        assert!(matches!(
            back.check(6, &f.fingerprint),
            Err(BadRun::WrongIndex {
                found: 5,
                expected: 6
            })
        ));
        assert!(matches!(
            back.check(5, "x"),
            Err(BadRun::ForeignStudy { .. })
        ));
        assert!(matches!(
            RunFile::parse(&line[..line.len() / 2]),
            Err(BadRun::Truncated(_))
        ));
        assert!(matches!(
            RunFile::parse(&line.replace("1.5", "1.6")),
            Err(BadRun::BadChecksum)
        ));
        assert!(matches!(
            RunFile::parse(&line.replace("\"index\":5", "\"index\":4")),
            Err(BadRun::BadChecksum)
        ));
        assert!(matches!(RunFile::parse("[1]"), Err(BadRun::NotRunFile(_))));
    }
}
