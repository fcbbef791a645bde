//! The scenario side of the `covey` command line: `covey scenario --defaults` prints a scenario
//! that parses; `covey scenario check` accepts every shipped file and rejects a bad one with exit
//! code 2 and a `file:line:col:` message; `covey rounds` writes `rounds.csv` (members as a JSON
//! array) and `credits.csv`
//! with the documented headers and row counts, byte-identical across runs, doubled by
//! `--compare`, and rejects an unknown method listing the known ones.

mod common;

use common::cli::{covey, text};
use std::path::{Path, PathBuf};
use std::process::Output;

const ROUNDS_HEADER: &str =
    "round,method,task,leader,handed_over_from,members,value,efficiency_factor,covers,formed,snr,completed,negotiation_rounds";
const CREDITS_HEADER: &str = "round,method,uav,credit,trust,s,f,expected,selfish";

fn assert_ok(out: &Output, what: &str) {
    assert!(
        out.status.success(),
        "{what} failed ({:?}):\nstdout:\n{}\nstderr:\n{}",
        out.status,
        text(&out.stdout),
        text(&out.stderr)
    );
}

/// Runs `covey rounds SCENARIO --out DIR --quiet EXTRA…` and returns (rounds.csv, credits.csv).
fn rounds(scenario: &str, out: &Path, extra: &[&str]) -> (String, String) {
    let dir = out.to_str().unwrap();
    let mut args = vec!["rounds", scenario, "--out", dir, "--quiet"];
    args.extend_from_slice(extra);
    let o = covey(&args);
    assert_ok(&o, &format!("covey {}", args.join(" ")));
    let read = |name: &str| {
        std::fs::read_to_string(out.join(name))
            .unwrap_or_else(|e| panic!("{name} was not written: {e}"))
    };
    (read("rounds.csv"), read("credits.csv"))
}

fn rows(csv: &str) -> Vec<&str> {
    csv.lines().skip(1).collect()
}

#[test]
fn defaults_prints_a_scenario_that_parses() {
    let out = covey(&["scenario", "--defaults"]);
    assert_ok(&out, "covey scenario --defaults");
    let printed = text(&out.stdout);
    let s = covey::scenario::parse(&printed, "<stdout>").unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(printed, covey::scenario::DEFAULTS_SCENARIO);
    assert_eq!(s.game(), &covey::game::GameSettings::default());
}

#[test]
fn check_accepts_every_shipped_scenario() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    assert!(files.iter().any(|f| f.ends_with("paper.toml")));
    for f in files {
        let rel = format!("scenarios/{}", f.file_name().unwrap().to_str().unwrap());
        let out = covey(&["scenario", "check", &rel]);
        assert_ok(&out, &format!("covey scenario check {rel}"));
        assert!(
            text(&out.stdout).starts_with(&format!("{rel}: ok")),
            "{}",
            text(&out.stdout)
        );
    }
    let out = covey(&["scenario", "check", "scenarios/paper.toml"]);
    assert!(
        text(&out.stdout).contains("5 resource types, 8 UAVs, 2 targets"),
        "{}",
        text(&out.stdout)
    );
}

#[test]
fn check_rejects_a_bad_file_with_its_location() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("broken.toml");
    // Line 6 `resources = [-1]`: the amount at column 14.
    std::fs::write(
        &path,
        "[scenario]\nname = \"broken\"\n[[resource]]\nname = \"r1\"\n[[uav]]\nresources = [-1]\n",
    )
    .unwrap();
    let shown = path.display().to_string();
    let out = covey(&["scenario", "check", &shown]);
    let err = text(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "stderr:\n{err}");
    assert!(out.stdout.is_empty(), "{}", text(&out.stdout));
    assert!(
        err.contains(&format!(
            "{shown}:6:14: uav[0].resources[0]: expected 0 or a number in [1e-12, 1e12], got -1"
        )),
        "{err}"
    );
    assert!(
        err.contains("6 | resources = [-1]"),
        "the source line is shown:\n{err}"
    );
    // A syntax error, too.
    std::fs::write(&path, "[scenario\n").unwrap();
    let out = covey(&["scenario", "check", &shown]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        text(&out.stderr).contains(&format!("{shown}:1:")),
        "{}",
        text(&out.stderr)
    );
    // A file that is not there.
    let missing = dir.path().join("absent.toml");
    let out = covey(&["scenario", "check", missing.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        text(&out.stderr).contains("cannot read"),
        "{}",
        text(&out.stderr)
    );
}

#[test]
fn scenario_without_an_action_is_bad_input() {
    let out = covey(&["scenario"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        text(&out.stderr).contains("covey scenario --defaults"),
        "{}",
        text(&out.stderr)
    );
}

#[test]
fn rounds_writes_both_tables() {
    let dir = tempfile::tempdir().unwrap();
    let (r, c) = rounds("scenarios/paper.toml", dir.path(), &["--rounds", "3"]);
    assert_eq!(r.lines().next(), Some(ROUNDS_HEADER));
    assert_eq!(c.lines().next(), Some(CREDITS_HEADER));
    // 3 rounds × 2 tasks; (3 rounds + the starting credits) × 8 UAVs.
    assert_eq!(rows(&r).len(), 6, "{r}");
    assert_eq!(rows(&c).len(), 4 * 8, "{c}");
    for row in csv::Reader::from_reader(r.as_bytes()).records() {
        let row = row.unwrap();
        assert_eq!(row.len(), 13, "{row:?}");
        assert_eq!(row.get(1), Some("merge-split"), "{row:?}");
        // `members` is a JSON array of ids.
        let members: Vec<u32> = serde_json::from_str(&row[5]).unwrap();
        assert!(!members.is_empty(), "{row:?}");
    }
    // Credits rows: round 0..=3, UAVs 1..=8 in order, U5 and U6 flagged selfish.
    let expected: Vec<(String, String, String)> = (0..=3)
        .flat_map(|round| {
            (1..=8).map(move |u| {
                (
                    round.to_string(),
                    u.to_string(),
                    (u == 5 || u == 6).to_string(),
                )
            })
        })
        .collect();
    let got: Vec<(String, String, String)> = rows(&c)
        .iter()
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            assert_eq!(f.len(), 9, "{l}");
            assert_eq!(f[1], "merge-split");
            let (trust, s, fw): (f64, f64, f64) = (
                f[4].parse().unwrap(),
                f[5].parse().unwrap(),
                f[6].parse().unwrap(),
            );
            assert!((trust - (s + 1.0) / (s + fw + 2.0)).abs() < 1e-12, "{l}");
            let expected: f64 = f[7].parse().unwrap();
            assert!((0.0..=1.0).contains(&expected), "{l}");
            (f[0].to_string(), f[2].to_string(), f[8].to_string())
        })
        .collect();
    assert_eq!(got, expected);
}

#[test]
fn rounds_is_byte_identical_across_runs() {
    let (a, b) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    let first = rounds("scenarios/paper.toml", a.path(), &["--rounds", "3"]);
    let second = rounds("scenarios/paper.toml", b.path(), &["--rounds", "3"]);
    assert_eq!(first, second);
    // The embedded paper scenario is the same file.
    let c = tempfile::tempdir().unwrap();
    assert_eq!(rounds("paper", c.path(), &["--rounds", "3"]), first);
}

#[test]
fn compare_doubles_the_rows() {
    let dir = tempfile::tempdir().unwrap();
    let (single_r, single_c) = rounds("scenarios/paper.toml", dir.path(), &["--rounds", "3"]);
    let dir2 = tempfile::tempdir().unwrap();
    let (r, c) = rounds(
        "scenarios/paper.toml",
        dir2.path(),
        &["--rounds", "3", "--compare", "closest"],
    );
    assert_eq!(rows(&r).len(), 2 * 6, "{r}");
    assert_eq!(rows(&c).len(), 2 * 4 * 8, "{c}");
    let method = |l: &&str| l.split(',').nth(1).unwrap().to_string();
    assert_eq!(
        rows(&r).iter().filter(|l| method(l) == "closest").count(),
        6
    );
    assert_eq!(
        rows(&c).iter().filter(|l| method(l) == "closest").count(),
        32
    );
    // The merge-split rows are those of the single-method run: the comparison is paired.
    let ms = |csv: &str| {
        rows(csv)
            .into_iter()
            .filter(|l| method(l) == "merge-split")
            .collect::<Vec<_>>()
            .join("\n")
    };
    assert_eq!(ms(&r), ms(&single_r));
    assert_eq!(ms(&c), ms(&single_c));
}

#[test]
fn rounds_on_the_mixed_scenario() {
    let dir = tempfile::tempdir().unwrap();
    let (r, c) = rounds("scenarios/small-mixed.toml", dir.path(), &["--rounds", "2"]);
    // 5 targets and 12 UAVs: every target gets a leader.
    assert_eq!(rows(&r).len(), 2 * 5, "{r}");
    assert_eq!(rows(&c).len(), 3 * 12, "{c}");
}

/// `--seed N` runs the scenario as if its file said `seed = N`: every draw, including the
/// once-per-run draws of `speed_mps` and `power_max_w` ranges, follows the seed.
#[test]
fn seed_override_equals_the_seed_in_the_file() {
    let src = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/small-mixed.toml"),
    )
    .unwrap();
    assert!(src.contains("\nseed = 11\n"));
    let dir = tempfile::tempdir().unwrap();
    let reseeded = dir.path().join("reseeded.toml");
    std::fs::write(&reseeded, src.replace("\nseed = 11\n", "\nseed = 5\n")).unwrap();
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    let from_file = rounds(reseeded.to_str().unwrap(), &a, &["--rounds", "2"]);
    let from_flag = rounds(
        "scenarios/small-mixed.toml",
        &b,
        &["--rounds", "2", "--seed", "5"],
    );
    for ((name, flag), file) in ["rounds.csv", "credits.csv"]
        .into_iter()
        .zip([&from_flag.0, &from_flag.1])
        .zip([&from_file.0, &from_file.1])
    {
        let first_difference = flag.lines().zip(file.lines()).find(|(a, b)| a != b);
        assert_eq!(
            first_difference, None,
            "{name}: first line that differs, as (`--seed 5`, `seed = 5` in the file)"
        );
        assert_eq!(flag, file, "{name}");
    }
}

#[test]
fn unknown_method_lists_the_methods() {
    let dir = tempfile::tempdir().unwrap();
    let out = covey(&[
        "rounds",
        "scenarios/paper.toml",
        "--method",
        "foo",
        "--out",
        dir.path().to_str().unwrap(),
    ]);
    let err = text(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("foo"), "{err}");
    for m in [
        "merge-split",
        "merge-split-plus",
        "closest",
        "closest-prune",
        "exhaustive",
    ] {
        assert!(err.contains(m), "{m} missing from:\n{err}");
    }
    assert!(!dir.path().join("rounds.csv").exists());
}

/// `[game] method` picks the formation method of `covey rounds` (and run, render, view, the
/// sweep), and `--method` overrides it.
#[test]
fn the_scenario_names_the_method_and_the_command_line_overrides_it() {
    let dir = tempfile::tempdir().unwrap();
    let text_of =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/paper.toml"))
            .unwrap();
    let edited = text_of.replacen(
        "method = \"merge-split\"",
        "method = \"merge-split-plus\"",
        1,
    );
    assert_ne!(edited, text_of, "the paper scenario states its method");
    assert_ne!(edited, text_of, "paper.toml has a [game] table");
    let file = dir.path().join("plus.toml");
    std::fs::write(&file, edited).unwrap();
    let methods = |csv: &str| -> std::collections::BTreeSet<String> {
        csv.lines()
            .skip(1)
            .map(|l| l.split(',').nth(1).unwrap().to_string())
            .collect()
    };
    let (r, _) = rounds(
        file.to_str().unwrap(),
        &dir.path().join("a"),
        &["--rounds", "2"],
    );
    assert_eq!(methods(&r), ["merge-split-plus".to_string()].into());
    let (r, _) = rounds(
        file.to_str().unwrap(),
        &dir.path().join("b"),
        &["--rounds", "2", "--method", "closest"],
    );
    assert_eq!(methods(&r), ["closest".to_string()].into());
    // A method the game does not know is bad input naming the field.
    let bad = dir.path().join("bad.toml");
    std::fs::write(
        &bad,
        text_of.replacen("method = \"merge-split\"", "method = \"greedy\"", 1),
    )
    .unwrap();
    let out = covey(&["scenario", "check", bad.to_str().unwrap()]);
    let err = text(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("greedy") && err.contains("merge-split-plus"),
        "{err}"
    );
}

#[test]
fn scenario_list_names_every_built_in_scenario_and_each_runs_by_name() {
    let out = covey(&["scenario", "list"]);
    assert_ok(&out, "covey scenario list");
    let listed = text(&out.stdout);
    for e in covey::scenario::EMBEDDED {
        let line = listed
            .lines()
            .find(|l| l.starts_with(e.name))
            .unwrap_or_else(|| panic!("{} not listed:\n{listed}", e.name));
        assert!(line.contains(e.file), "{line}");
        let check = covey(&["scenario", "check", e.file]);
        assert_ok(&check, e.file);
    }
    let d = tempfile::tempdir().unwrap();
    let dir = d.path().join("r");
    let run = covey(&[
        "run",
        "demo:chase",
        "--until",
        "20",
        "--out",
        dir.to_str().unwrap(),
        "--quiet",
    ]);
    assert_ok(&run, "covey run demo:chase");
    assert!(
        text(&run.stdout).contains("mission `demo-chase`"),
        "{}",
        text(&run.stdout)
    );
    let bad = covey(&["run", "demo:nope"]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(
        text(&bad.stderr).contains("demo:trust"),
        "{}",
        text(&bad.stderr)
    );
}

/// A misspelt scenario name gets the closest one (issue 30), and `render` defaults to `paper`
/// like `run` and `rounds`.
#[test]
fn a_misspelt_scenario_gets_the_closest_name() {
    let o = covey(&["run", "papr", "--until", "1"]);
    assert_eq!(o.status.code(), Some(2));
    let err = text(&o.stderr);
    assert!(
        err.contains("cannot read") && err.contains("did you mean `paper`?"),
        "{err}"
    );
    // Issue 49: a misspelt demo, and a shipped file named without its folder and extension.
    for (asked, meant) in [
        ("demo:swarn", "demo:swarm"),
        ("swarm-1k-city", "scenarios/swarm-1k-city.toml"),
    ] {
        let o = covey(&["run", asked, "--until", "1"]);
        assert_eq!(o.status.code(), Some(2), "{asked}");
        let err = text(&o.stderr);
        assert!(
            err.contains(&format!("did you mean `{meant}`?")),
            "{asked}: {err}"
        );
    }
}
