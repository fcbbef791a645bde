//! The input fuzzer (issue 12): a proptest-driven mutator over the shipped scenarios and JSON
//! examples, run against the release-shaped binary as a user would run it.
//!
//! Each case takes one seed input, replaces some of its numbers with hostile values (huge, tiny,
//! negative, subnormal, integers past `u32`), deletes or repeats lines, and runs the command that
//! reads it: `scenario check`, a one-second `run` and two operation rounds for scenarios,
//! `solve` and `beamform` for JSON. Every run must hold:
//!
//! - exit 0, or exit 2 with a message that names the file and says where (line, column or field);
//!   the one exit 1 allowed is the paper's SOCP bisection stopping on a badly scaled input
//!   (Clarabel's status named), and then the exact solver must answer the same input;
//! - no panic (exit 101, "panicked");
//! - bounded memory: the child runs under `ulimit -v` (an address-space cap, 4 GiB), so a
//!   blow-up is an allocation failure the test sees, not a machine brought down;
//! - no hang: each child runs under `timeout -k 5 60`: SIGTERM at 60 s, which covey must honour
//!   (issue 28: it writes what it has and exits 143), and SIGKILL 5 s later if it does not;
//! - finite outputs: a successful `solve` or `beamform` prints JSON without a `null` (what
//!   serde_json writes for a non-finite float).
//!
//! `scripts/test.sh` runs a few cases (`COVEY_FUZZ_CASES`, default 12); a longer hunt is
//! `COVEY_FUZZ_CASES=2000 cargo test --release --test hardening_fuzz`. A failure prints the
//! mutated input, which proptest shrinks to the smallest one that still fails.

use proptest::prelude::*;
use proptest::test_runner::{Config, TestCaseError, TestRng, TestRunner};
use std::path::Path;
use std::process::Command;

/// The inputs the mutator starts from: (file, what reads it).
const SEEDS: &[(&str, Reader)] = &[
    ("scenarios/paper.toml", Reader::Scenario),
    ("scenarios/small-mixed.toml", Reader::Scenario),
    ("scripts/outputs/solve_hand.json", Reader::Solve),
    ("scripts/outputs/bf.json", Reader::Beamform),
    ("scripts/outputs/bf_socp.json", Reader::Beamform),
];

#[derive(Clone, Copy, Debug)]
enum Reader {
    Scenario,
    Solve,
    Beamform,
}

/// Values a hostile input puts where a number was.
const HOSTILE: &[&str] = &[
    "0",
    "-1",
    "1e308",
    "-1e308",
    "1e-310",
    "1e-12",
    "4294967297",
    "1000000000",
    "1e9",
    "1e155",
    "0.5",
    "-0.0",
    "18446744073709551616",
    "1e400",
    "\"x\"",
    "[]",
    "nan",
    "inf",
];

/// One edit of the text.
#[derive(Clone, Debug)]
enum Mutation {
    /// Replace the `n`-th number (mod the count) with `HOSTILE[v]`.
    Number { n: usize, v: usize },
    /// Delete line `n` (mod the line count).
    DeleteLine { n: usize },
    /// Repeat line `n` (mod the line count).
    RepeatLine { n: usize },
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        6 => (any::<usize>(), 0..HOSTILE.len()).prop_map(|(n, v)| Mutation::Number { n, v }),
        1 => any::<usize>().prop_map(|n| Mutation::DeleteLine { n }),
        1 => any::<usize>().prop_map(|n| Mutation::RepeatLine { n }),
    ]
}

/// The byte ranges of the number literals in `text` (outside strings and comments).
fn numbers(text: &str) -> Vec<std::ops::Range<usize>> {
    let b = text.as_bytes();
    let (mut out, mut i, mut in_str) = (Vec::new(), 0, false);
    while i < b.len() {
        let c = b[i];
        if in_str {
            in_str = c != b'"';
            i += 1 + usize::from(c == b'\\');
            continue;
        }
        match c {
            b'"' => in_str = true,
            b'#' => {
                while i < b.len() && b[i] != b'\n' {
                    i += 1;
                }
                continue;
            }
            b'0'..=b'9' | b'-'
                if i == 0 || !b[i - 1].is_ascii_alphanumeric() && b[i - 1] != b'_' =>
            {
                let start = i;
                while i < b.len()
                    && matches!(b[i], b'0'..=b'9' | b'.' | b'e' | b'E' | b'-' | b'+' | b'_')
                {
                    i += 1;
                }
                if b[start..i].iter().any(u8::is_ascii_digit) {
                    out.push(start..i);
                }
                continue;
            }
            _ => {}
        }
        i += 1;
    }
    out
}

fn apply(text: &str, m: &Mutation) -> String {
    match *m {
        Mutation::Number { n, v } => {
            let nums = numbers(text);
            if nums.is_empty() {
                return text.to_string();
            }
            let r = nums[n % nums.len()].clone();
            format!("{}{}{}", &text[..r.start], HOSTILE[v], &text[r.end..])
        }
        Mutation::DeleteLine { n } | Mutation::RepeatLine { n } => {
            let mut lines: Vec<&str> = text.lines().collect();
            let k = n % lines.len().max(1);
            if lines.is_empty() {
                return String::new();
            }
            if matches!(m, Mutation::DeleteLine { .. }) {
                lines.remove(k);
            } else {
                lines.insert(k, lines[k]);
            }
            lines.join("\n") + "\n"
        }
    }
}

/// Runs `covey ARGS` under the memory cap and the timeout: (exit code, stdout, stderr).
fn covey(args: &[&str]) -> (i32, String, String) {
    let out = Command::new("sh")
        .arg("-c")
        .arg("ulimit -v 4194304; exec timeout -k 5 60 \"$0\" \"$@\"")
        .arg(env!("CARGO_BIN_EXE_covey"))
        .args(args)
        .env("RAYON_NUM_THREADS", "2")
        .output()
        .expect("sh runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// The rules every run must keep; `name` is the input's path as given on the command line.
fn judge(
    what: &str,
    name: &str,
    input: &str,
    (code, stdout, stderr): (i32, String, String),
) -> Result<(), TestCaseError> {
    if std::env::var_os("COVEY_FUZZ_VERBOSE").is_some() {
        eprintln!(
            "{what}: exit {code}: {}",
            stderr.lines().next().unwrap_or("")
        );
    }
    let context = || format!("{what} on\n---\n{input}\n---\nexit {code}\nstderr: {stderr}");
    prop_assert!(code != 124, "hung (timeout): {}", context());
    prop_assert!(
        code != 137 && code != -1,
        "ignored SIGTERM (killed 5 s after the timeout): {}",
        context()
    );
    prop_assert!(
        !stderr.contains("panicked") && code != 101,
        "panicked: {}",
        context()
    );
    prop_assert!(
        !stderr.contains("memory allocation"),
        "memory cap hit: {}",
        context()
    );
    prop_assert!(
        code == 0 || code == 2,
        "exit {code} (want 0 or 2): {}",
        context()
    );
    if code == 2 {
        let located = stderr.contains(name)
            && (stderr.contains(" line ")
                || stderr.contains(&format!("{name}:"))
                || stderr.contains("column"));
        prop_assert!(located, "exit 2 without a located message: {}", context());
    }
    if code == 0 && matches!(what, "solve" | "beamform" | "beamform (exact)") {
        // serde_json writes a non-finite float as `null`, and solve and beamform print no
        // other null: any is a number that failed.
        let v: serde_json::Value = serde_json::from_str(&stdout)
            .map_err(|e| TestCaseError::fail(format!("stdout is not JSON ({e}): {}", context())))?;
        prop_assert!(
            !holds_null(&v),
            "output holds null: {}\nstdout: {stdout}",
            context()
        );
    }
    Ok(())
}

fn holds_null(v: &serde_json::Value) -> bool {
    match v {
        serde_json::Value::Null => true,
        serde_json::Value::Array(a) => a.iter().any(holds_null),
        serde_json::Value::Object(o) => o.values().any(holds_null),
        _ => false,
    }
}

fn check_one(seed: usize, muts: &[Mutation]) -> Result<(), TestCaseError> {
    let (file, reader) = SEEDS[seed % SEEDS.len()];
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut text = std::fs::read_to_string(root.join(file)).expect("seed input");
    for m in muts {
        text = apply(&text, m);
    }
    let dir = tempfile::tempdir().expect("temp dir");
    let ext = if matches!(reader, Reader::Scenario) {
        "toml"
    } else {
        "json"
    };
    let path = dir.path().join(format!("fuzz.{ext}"));
    std::fs::write(&path, &text).expect("write input");
    let p = path.to_str().expect("utf-8 temp path");
    match reader {
        Reader::Scenario => {
            let check = covey(&["scenario", "check", p]);
            let ok = check.0 == 0;
            judge("scenario check", p, &text, check)?;
            if ok {
                let out = dir.path().join("run");
                let o = out.to_str().expect("utf-8");
                judge(
                    "run --until 1",
                    p,
                    &text,
                    covey(&["run", p, "--until", "1", "--out", o]),
                )?;
                let out = dir.path().join("rounds");
                let o = out.to_str().expect("utf-8");
                judge(
                    "rounds --rounds 2",
                    p,
                    &text,
                    covey(&["rounds", p, "--rounds", "2", "--quiet", "--out", o]),
                )?;
            }
        }
        Reader::Solve => judge("solve", p, &text, covey(&["solve", p]))?,
        Reader::Beamform => {
            let run = covey(&["beamform", p]);
            if run.0 == 1 && run.2.contains("SOCP solver stopped") {
                // The paper's interior-point bisection may stop on a badly scaled (but valid)
                // input; that is exit 1 naming Clarabel's status, never a wrong answer. The
                // exact solver must then answer the same input.
                let exact = text.replace("\"socp\"", "\"exact\"");
                std::fs::write(&path, &exact).expect("write input");
                judge("beamform (exact)", p, &exact, covey(&["beamform", p]))?;
            } else {
                judge("beamform", p, &text, run)?;
            }
        }
    }
    Ok(())
}

#[test]
fn mutated_inputs_exit_cleanly_with_located_errors_and_finite_outputs() {
    let cases = std::env::var("COVEY_FUZZ_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(12);
    let config = Config {
        cases,
        failure_persistence: None,
        ..Config::default()
    };
    // A fixed stream, so CI sees the same cases every time; more cases explore further.
    let rng = TestRng::deterministic_rng(config.rng_algorithm);
    let mut runner = TestRunner::new_with_rng(config, rng);
    let strategy = (0..SEEDS.len(), proptest::collection::vec(mutation(), 1..4));
    runner
        .run(&strategy, |(seed, muts)| check_one(seed, &muts))
        .unwrap();
}

#[test]
fn the_mutator_finds_the_numbers_of_every_seed() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    for (file, _) in SEEDS {
        let text = std::fs::read_to_string(root.join(file)).unwrap();
        let nums = numbers(&text);
        assert!(nums.len() >= 5, "{file}: {} numbers", nums.len());
        for r in nums {
            let lit = &text[r];
            assert!(
                lit.replace('_', "").parse::<f64>().is_ok() || lit.contains('-'),
                "{file}: {lit:?}"
            );
        }
    }
}
