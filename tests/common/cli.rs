//! Running the `covey` binary and reading what it writes, for the command-line tests.

use std::path::Path;
use std::process::{Command, Output};

/// `covey ARGS` run in the repository root (where `scenarios/` is), its output captured.
pub fn covey(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_covey"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("covey runs")
}

/// Bytes of an output stream as text.
pub fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

/// Every row of the CSV file at `path`, read strictly into `R`.
pub fn read_csv<R: serde::de::DeserializeOwned>(path: &Path) -> Vec<R> {
    csv::Reader::from_path(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .deserialize()
        .collect::<Result<_, _>>()
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}
