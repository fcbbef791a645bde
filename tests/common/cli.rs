//! Running the `covey` binary and reading what it writes, for the command-line tests.

use std::io::Write as _;
use std::path::Path;
use std::process::{Command, Output, Stdio};

/// The `covey` binary under test, for a test that starts it through another program (`sh`,
/// `xvfb-run`).
pub const EXE: &str = env!("CARGO_BIN_EXE_covey");

/// `covey` as a command in the repository root (where `scenarios/` is), to be given arguments,
/// stdin, an environment or another working folder before it is run or spawned.
pub fn command() -> Command {
    let mut c = Command::new(EXE);
    c.current_dir(env!("CARGO_MANIFEST_DIR"));
    c
}

/// `covey ARGS` run in the repository root (where `scenarios/` is), its output captured.
pub fn covey(args: &[&str]) -> Output {
    command().args(args).output().expect("covey runs")
}

/// `covey ARGS` run in the repository root, which must succeed; its output.
pub fn covey_ok(args: &[&str]) -> Output {
    let out = covey(args);
    assert!(
        out.status.success(),
        "covey {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// `covey ARGS` run in `dir`, its output captured.
pub fn covey_in(dir: &Path, args: &[&str]) -> Output {
    command()
        .current_dir(dir)
        .args(args)
        .output()
        .expect("covey runs")
}

/// `covey ARGS` run in the repository root with `input` on stdin and `stdout` (default: a pipe)
/// as standard output, its output captured. A child that does not read its stdin (`scenario
/// --defaults`) may exit before the input is written: a broken pipe there is the child's
/// business, not the test's.
pub fn with_stdin(args: &[&str], input: &str, stdout: Option<std::fs::File>) -> Output {
    let mut child = command()
        .args(args)
        .stdin(Stdio::piped())
        .stdout(stdout.map_or_else(Stdio::piped, Stdio::from))
        .stderr(Stdio::piped())
        .spawn()
        .expect("covey runs");
    let written = child.stdin.take().unwrap().write_all(input.as_bytes());
    if let Err(e) = written {
        assert_eq!(
            e.kind(),
            std::io::ErrorKind::BrokenPipe,
            "writing covey's stdin: {e}"
        );
    }
    child.wait_with_output().unwrap()
}

/// `sh -c SCRIPT` in the repository root with `$0` the `covey` binary: a run under limits the
/// shell sets (`ulimit -v N; exec "$0" "$@"`); arguments added to the command are `$1`, ….
pub fn under_sh(script: &str) -> Command {
    let mut c = Command::new("sh");
    c.arg("-c")
        .arg(script)
        .arg(EXE)
        .current_dir(env!("CARGO_MANIFEST_DIR"));
    c
}

/// Bytes of an output stream as text.
pub fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

/// What a run wrote to standard output, as text.
pub fn stdout(o: &Output) -> String {
    text(&o.stdout)
}

/// What a run wrote to standard error, as text.
pub fn stderr(o: &Output) -> String {
    text(&o.stderr)
}

/// The names in `dir` (files and folders), sorted.
pub fn file_names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// Every file under `dir` (relative path → bytes) whose path contains none of `skip` (e.g. the
/// wall-clock `timing` files and `shard-` files of a study folder).
pub fn files_except(dir: &Path, skip: &[&str]) -> std::collections::BTreeMap<String, Vec<u8>> {
    let mut out = std::collections::BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap_or_else(|e| panic!("{}: {e}", d.display())) {
            let p = e.expect("a folder entry").path();
            if p.is_dir() {
                stack.push(p);
                continue;
            }
            let rel = p
                .strip_prefix(dir)
                .expect("under dir")
                .display()
                .to_string();
            if !skip.iter().any(|s| rel.contains(s)) {
                out.insert(rel, std::fs::read(&p).expect("readable"));
            }
        }
    }
    out
}

/// Every row of the CSV file at `path`, read strictly into `R`.
pub fn read_csv<R: serde::de::DeserializeOwned>(path: &Path) -> Vec<R> {
    csv::Reader::from_path(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .deserialize()
        .collect::<Result<_, _>>()
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}
