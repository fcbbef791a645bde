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
//! Three more attack classes (issue 44) keep the same rules: **motion parameters** (a seed that
//! writes out every motion model and point-controller constant, for the mutator to replace),
//! **sizes of every command** (one flag of `rounds`, `run`, `render`, `solve --bound` or a tiny
//! study given a hostile value: exit 0, or exit 2 naming the flag with no output left) and
//! **repeated studies into one folder** (a second sweep into a sweep's folder
//! extends it, reusing every finished run, exactly when its grid holds them all, and is otherwise
//! exit 2 leaving the folder byte-identical).
//!
//! `scripts/test.sh` runs a few cases (`COVEY_FUZZ_CASES`, default 12); a longer hunt is
//! `COVEY_FUZZ_CASES=2000 cargo test --release --test hardening_fuzz`. A failure prints the
//! mutated input, which proptest shrinks to the smallest one that still fails.

mod common;

use common::cli::{files_except, stderr, stdout, under_sh};
use proptest::prelude::*;
use proptest::test_runner::{Config, TestCaseError, TestRng, TestRunner};
use std::path::Path;

/// The inputs the mutator starts from: (file, what reads it).
const SEEDS: &[(&str, Reader)] = &[
    ("scenarios/paper.toml", Reader::Scenario),
    ("scenarios/small-mixed.toml", Reader::Scenario),
    // Every motion model and point-controller constant written out (issue 44).
    ("tests/data/fuzz-motion.toml", Reader::Scenario),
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

/// The runner of every class: `COVEY_FUZZ_CASES` cases (12 by default) from a fixed stream, so
/// CI sees the same cases every time; more cases explore further.
fn runner() -> TestRunner {
    let cases = std::env::var("COVEY_FUZZ_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(12);
    let config = Config {
        cases,
        failure_persistence: None,
        ..Config::default()
    };
    let rng = TestRng::deterministic_rng(config.rng_algorithm);
    TestRunner::new_with_rng(config, rng)
}

/// Runs `covey ARGS` under the memory cap and the timeout: (exit code, stdout, stderr).
fn covey(args: &[&str]) -> (i32, String, String) {
    let out = under_sh("ulimit -v 4194304; exec timeout -k 5 60 \"$0\" \"$@\"")
        .args(args)
        .env("RAYON_NUM_THREADS", "2")
        .output()
        .expect("sh runs");
    (out.status.code().unwrap_or(-1), stdout(&out), stderr(&out))
}

/// Exit 0 or 2: no hang (timeout), no SIGTERM ignored (killed 5 s after the timeout), no panic,
/// no allocation failure under the memory cap.
fn exits_cleanly(
    code: i32,
    stderr: &str,
    context: &dyn Fn() -> String,
) -> Result<(), TestCaseError> {
    prop_assert!(code != 124, "hung (timeout): {}", context());
    prop_assert!(code != 137 && code != -1, "ignored SIGTERM: {}", context());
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
    Ok(())
}

/// An exit 2 of a command given one hostile flag: its message names `flag`, and `out`, where
/// it would have written, does not exist.
fn refused_naming(
    flag: &str,
    stderr: &str,
    out: &Path,
    context: &dyn Fn() -> String,
) -> Result<(), TestCaseError> {
    prop_assert!(
        stderr.contains(flag),
        "exit 2 not naming {flag}: {}",
        context()
    );
    prop_assert!(
        !out.exists(),
        "refused but left {} behind: {}",
        out.display(),
        context()
    );
    Ok(())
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
    exits_cleanly(code, &stderr, &context)?;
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
    let mut runner = runner();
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

/// Issue 44, attack class "sizes of every study command": a study, tiny but for one flag, and
/// the flag given a hostile value.
const STUDY_FLAGS: &[(&[&str], &str)] = &[
    (
        &["study", "scale", "--no-frames", "--sim-s", "0.05"],
        "--fleet-sizes",
    ),
    (
        &["study", "scale", "--no-frames", "--fleet-sizes", "10"],
        "--sim-s",
    ),
    (
        &["study", "paper", "--rounds", "1", "--no-render"],
        "--seeds",
    ),
    (
        &["study", "paper", "--seeds", "1", "--no-render"],
        "--rounds",
    ),
    (
        &["study", "optimality", "--instances", "1", "--no-paper"],
        "--bidders",
    ),
    (
        &["study", "optimality", "--bidders", "4", "--no-paper"],
        "--instances",
    ),
    (
        &["study", "optimality", "--bidders", "4", "--instances", "1"],
        "--paper-rounds",
    ),
    (
        &["study", "baselines", "--sizes", "10x3", "--seeds", "1"],
        "--bound-nodes",
    ),
    (&["study", "baselines", "--sizes", "10x3"], "--seeds"),
    (
        &[
            "study",
            "selfish",
            "--trust",
            "off",
            "--rounds",
            "1",
            "--no-control",
        ],
        "--seeds",
    ),
    (
        &[
            "study", "selfish", "--trust", "off", "--rounds", "1", "--seeds", "1",
        ],
        "--fractions",
    ),
    (
        &[
            "study", "selfish", "--trust", "off", "--rounds", "1", "--seeds", "1",
        ],
        "--withholding",
    ),
    (
        &[
            "study", "selfish", "--trust", "off", "--rounds", "1", "--seeds", "1",
        ],
        "--defect-after",
    ),
    (
        &[
            "study",
            "sweep",
            "paper",
            "--set",
            "game.alpha1=0.2",
            "--mode",
            "rounds",
            "--rounds",
            "1",
        ],
        "--seeds",
    ),
];

/// The collision study's flags, each on two-member rings flown 5 s once, without the fit.
const COLLISION_FLAGS: &[&str] = &[
    "--sizes",
    "--speeds",
    "--radii",
    "--replicates",
    "--duration",
    "--alpha5",
    "--loss-above",
];

/// `covey study …` with one flag hostile, into a fresh folder: exit 0, or exit 2 naming the flag
/// with no output folder left; never a panic, the memory cap or a hang (the rules of [`judge`]).
fn check_study_flag(which: usize, v: usize) -> Result<(), TestCaseError> {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("o");
    let o = out.to_str().expect("utf-8 temp path");
    let n = STUDY_FLAGS.len() + COLLISION_FLAGS.len();
    let (mut args, flag): (Vec<&str>, &str) = match which % n {
        k if k < STUDY_FLAGS.len() => (STUDY_FLAGS[k].0.to_vec(), STUDY_FLAGS[k].1),
        k => {
            let flag = COLLISION_FLAGS[k - STUDY_FLAGS.len()];
            let mut a = vec!["study", "collisions", "--approaches", "direct", "--no-fit"];
            for (f, x) in [("--sizes", "2"), ("--replicates", "1"), ("--duration", "5")] {
                if f != flag {
                    a.extend([f, x]);
                }
            }
            (a, flag)
        }
    };
    // `--flag=V`, so that a value such as -1 is not read as a flag.
    let given = format!("{flag}={}", HOSTILE[v]);
    args.extend([given.as_str(), "--quiet", "--out", o]);
    let (code, stdout, stderr) = covey(&args);
    let what = args.join(" ");
    let context = || format!("{what}: exit {code}\nstderr: {stderr}");
    if std::env::var_os("COVEY_FUZZ_VERBOSE").is_some() {
        eprintln!(
            "{what}: exit {code}: {}",
            stderr.lines().next().unwrap_or("")
        );
    }
    exits_cleanly(code, &stderr, &context)?;
    if code == 2 {
        refused_naming(flag, &stderr, &out, &context)?;
    } else {
        prop_assert!(
            stdout.contains("run now"),
            "exit 0 without a study: {}",
            context()
        );
    }
    Ok(())
}

#[test]
fn every_study_flag_takes_hostile_sizes_with_exit_0_or_a_named_refusal() {
    let mut runner = runner();
    let strategy = (any::<usize>(), 0..HOSTILE.len());
    runner
        .run(&strategy, |(which, v)| check_study_flag(which, v))
        .unwrap();
}

/// Issue 44, attack class "sizes of every command" outside the studies: (the command, the flag
/// given a hostile value, the output it writes: `None` for standard output, else the flag of its
/// path). `render` needs a GPU adapter or lavapipe, and is left out under COVEY_SKIP_GPU_TESTS.
const COMMAND_FLAGS: &[(&[&str], &str, Option<&str>)] = &[
    (&["rounds", "paper", "--quiet"], "--rounds", Some("--out")),
    (&["run", "paper", "--quiet"], "--until", Some("--out")),
    (
        &["solve", "scripts/outputs/solve_hand.json", "--bound"],
        "--bound-nodes",
        None,
    ),
    (
        &["render", "paper", "--size", "32x32"],
        "--at",
        Some("--out"),
    ),
    (
        &[
            "render", "paper", "--mode", "rounds", "--at", "1", "--size", "32x32",
        ],
        "--rounds",
        Some("--out"),
    ),
    (&["render", "paper", "--at", "1"], "--size", Some("--out")),
];

/// `covey …` with one flag hostile: exit 0, or exit 2 naming the flag with nothing written.
fn check_command_flag(which: usize, v: usize) -> Result<(), TestCaseError> {
    let gpu = std::env::var_os("COVEY_SKIP_GPU_TESTS").is_none();
    let usable: Vec<_> = COMMAND_FLAGS
        .iter()
        .filter(|(a, _, _)| gpu || a[0] != "render")
        .collect();
    let (base, flag, out_flag) = usable[which % usable.len()];
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir
        .path()
        .join(if base[0] == "render" { "f.png" } else { "o" });
    let o = out.to_str().expect("utf-8 temp path");
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut args: Vec<String> = base
        .iter()
        .map(|a| {
            if a.ends_with(".json") {
                root.join(a).to_string_lossy().into_owned()
            } else {
                a.to_string()
            }
        })
        .collect();
    args.push(format!("{flag}={}", HOSTILE[v]));
    if let Some(f) = out_flag {
        args.extend([f.to_string(), o.to_string()]);
    }
    let a: Vec<&str> = args.iter().map(String::as_str).collect();
    let (code, stdout, stderr) = covey(&a);
    let what = args.join(" ");
    let context = || format!("{what}: exit {code}\nstderr: {stderr}");
    exits_cleanly(code, &stderr, &context)?;
    if code == 2 {
        refused_naming(flag, &stderr, &out, &context)?;
        prop_assert!(stdout.is_empty(), "refused but printed: {}", context());
    } else if out_flag.is_none() {
        let v: serde_json::Value = serde_json::from_str(&stdout)
            .map_err(|e| TestCaseError::fail(format!("stdout is not JSON ({e}): {}", context())))?;
        prop_assert!(!holds_null(&v), "output holds null: {}", context());
    }
    // A refusal may echo the value it refuses; what a command that ran writes may not.
    for t in [&stdout, &stderr].into_iter().filter(|_| code == 0) {
        prop_assert!(
            !t.contains(" inf ") && !t.contains("NaN") && !t.contains("-inf"),
            "a non-finite number in the text: {}\nstdout: {stdout}",
            context()
        );
    }
    Ok(())
}

#[test]
fn every_command_size_flag_takes_hostile_values_with_exit_0_or_a_named_refusal() {
    let mut runner = runner();
    let strategy = (any::<usize>(), 0..HOSTILE.len());
    runner
        .run(&strategy, |(which, v)| check_command_flag(which, v))
        .unwrap();
}

/// Issue 44, attack class "repeated studies into one folder": a rounds sweep over some values
/// of `game.alpha1` and seeds, then another into the same folder. The second extends the folder
/// (exit 0, every finished run found done) exactly when its grid holds every value and replicate
/// of the first; otherwise it is exit 2 naming `--out` and the folder is byte-identical.
fn check_repeated(
    first: (Vec<&str>, usize),
    second: (Vec<&str>, usize),
) -> Result<(), TestCaseError> {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("sw");
    let o = out.to_str().expect("utf-8 temp path");
    let sweep = |(values, seeds): &(Vec<&str>, usize)| {
        let set = format!("game.alpha1={}", values.join(","));
        let seeds = seeds.to_string();
        covey(&[
            "study", "sweep", "paper", "--set", &set, "--seeds", &seeds, "--mode", "rounds",
            "--rounds", "1", "--quiet", "--out", o,
        ])
    };
    let (code, _, stderr) = sweep(&first);
    prop_assert!(code == 0, "first sweep {first:?}: exit {code}: {stderr}");
    let before = files_except(&out, &[]);
    let (code, stdout, stderr) = sweep(&second);
    let context =
        || format!("{first:?} then {second:?}: exit {code}\nstdout: {stdout}\nstderr: {stderr}");
    prop_assert!(code != 124 && code != 137 && code != 101, "{}", context());
    let holds = first.0.iter().all(|v| second.0.contains(v)) && second.1 >= first.1;
    if holds {
        let done = format!("{} found done", first.0.len() * first.1);
        prop_assert!(
            code == 0 && stdout.contains(&done),
            "want {done}: {}",
            context()
        );
    } else {
        prop_assert!(
            code == 2 && stderr.contains("--out"),
            "want a refusal: {}",
            context()
        );
        prop_assert!(
            files_except(&out, &[]) == before,
            "the refused rerun changed the folder: {}",
            context()
        );
    }
    Ok(())
}

#[test]
fn repeated_sweeps_into_one_folder_extend_it_or_are_refused_leaving_it_as_it_was() {
    let mut runner = runner();
    let pool = vec!["0.1", "0.2", "0.3", "0.4"];
    let grid = || {
        (
            proptest::sample::subsequence(pool.clone(), 1..=4).prop_shuffle(),
            1..=3usize,
        )
    };
    runner
        .run(&(grid(), grid()), |(a, b)| check_repeated(a, b))
        .unwrap();
}
