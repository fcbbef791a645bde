//! Issue 12, cases 7 and 8: studies that cannot be fooled. `covey study optimality` run twice,
//! and sharded and merged, writes the same bytes in every file whose name does not start with
//! `timings` (the wall-clock run times live only there); a resumed study redoes, and says so on
//! stderr, a run file copied over another, cut short or altered, and reuses nothing after
//! `study.json` is deleted and the settings changed; `study merge` refuses conflicting duplicate
//! indices, out-of-range indices, lines of another study and altered lines, naming the file, the
//! line and the run (exit 2), and accepts identical duplicates. Everything runs the built binary
//! on small settings.

mod common;

use common::cli::{command, stderr, stdout};
use covey::study::runs::RunFile;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Output;

/// `covey ARGS --out OUT`.
fn covey(args: &[&str], out: &Path) -> Output {
    command()
        .args(args)
        .arg("--out")
        .arg(out)
        .output()
        .expect("running covey")
}

fn ok(o: Output) -> Output {
    assert!(o.status.success(), "covey failed: {}", stderr(&o));
    o
}

/// A small optimality study (16 random instances and one paper-scenario run of 2 rounds), with extra flags (`--seed` among them replaces 5).
fn optimality(out: &Path, extra: &[&str]) -> Output {
    let seed = extra
        .iter()
        .position(|a| *a == "--seed")
        .map_or("5", |i| extra[i + 1]);
    let mut args = vec![
        "study",
        "optimality",
        "--bidders",
        "4,7",
        "--instances",
        "8",
        "--seed",
        seed,
        "--paper-seeds",
        "7",
        "--paper-rounds",
        "2",
        "--quiet",
    ];
    let mut rest = extra.iter();
    while let Some(a) = rest.next() {
        match *a {
            "--seed" => {
                rest.next();
            }
            _ => args.push(a),
        }
    }
    covey(&args, out)
}

/// Every deterministic file under `dir` (relative path → bytes): names starting with `timings`
/// (wall-clock) and `shard-` (a shard's own list) left out, `run.json` without its `argv` (the
/// command line that finished the study, which names its own `--out` and `--shard`).
fn files(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    let mut out = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            let name = p.file_name().unwrap().to_str().unwrap().to_string();
            if p.is_dir() {
                stack.push(p);
            } else if !name.starts_with("timings") && !name.starts_with("shard-") {
                let rel = p.strip_prefix(dir).unwrap().display().to_string();
                let mut bytes = std::fs::read(&p).unwrap();
                if name == "run.json" {
                    let mut v: serde_json::Value = serde_json::from_slice(&bytes).unwrap();
                    v.as_object_mut().unwrap().remove("argv");
                    bytes = serde_json::to_vec(&v).unwrap();
                }
                out.insert(rel, bytes);
            }
        }
    }
    out
}

/// Asserts two file sets are equal, naming the files that differ.
fn same(a: &BTreeMap<String, Vec<u8>>, b: &BTreeMap<String, Vec<u8>>) {
    assert_eq!(
        a.keys().collect::<Vec<_>>(),
        b.keys().collect::<Vec<_>>(),
        "the same files"
    );
    let differ: Vec<&String> = a.keys().filter(|k| a[*k] != b[*k]).collect();
    assert!(differ.is_empty(), "files differ: {differ:?}");
}

/// The `warning: … redoing run …` lines of a command.
fn redone(o: &Output) -> Vec<String> {
    stderr(o)
        .lines()
        .filter(|l| l.contains("redoing run"))
        .map(str::to_string)
        .collect()
}

fn run_file(dir: &Path, i: usize) -> PathBuf {
    dir.join("runs").join(format!("{i:06}.json"))
}

#[test]
fn optimality_twice_and_sharded_and_merged_gives_the_same_bytes() {
    let root = tempfile::tempdir().unwrap();
    let (a, b) = (root.path().join("a"), root.path().join("b"));
    ok(optimality(&a, &["--threads", "1"]));
    ok(optimality(&b, &["--threads", "2"]));
    let whole = files(&a);
    for f in [
        "raw.csv",
        "summary.csv",
        "report.md",
        "optimality_gap.svg",
        "study.json",
        "runs/000015.json",
    ] {
        assert!(whole.contains_key(f), "{f} is among the compared files");
    }
    for f in [
        "timings.csv",
        "timings_optimality.svg",
        "runs/timings-000000.json",
    ] {
        assert!(a.join(f).is_file(), "{f} written");
    }
    same(&whole, &files(&b));

    // Three shards into one folder (as a Slurm array does), merged elsewhere and in place.
    let s = root.path().join("s");
    for k in 1..=3 {
        ok(optimality(&s, &["--shard", &format!("{k}/3")]));
        assert!(s.join(format!("timings-shard-{k}-of-3.jsonl")).is_file());
    }
    assert!(
        !s.join("raw.csv").exists(),
        "a shard writes no final outputs"
    );
    let m = root.path().join("m");
    let o = ok(covey(&["study", "merge", s.to_str().unwrap()], &m));
    assert!(redone(&o).is_empty(), "{}", stderr(&o));
    same(&files(&m), &whole);
    let t = std::fs::read_to_string(m.join("timings.csv")).unwrap();
    assert_eq!(
        t.lines().count(),
        1 + 16 * 5,
        "every instance run's times merged"
    );
    let t = std::fs::read_to_string(m.join("timings_paper.csv")).unwrap();
    assert_eq!(t.lines().count(), 1 + 5, "the paper run's times merged");
    ok(covey(&["study", "merge", s.to_str().unwrap()], &s));
    same(&files(&s), &whole);
}

#[test]
fn a_resumed_study_redoes_copied_truncated_and_altered_run_files_and_says_so() {
    let root = tempfile::tempdir().unwrap();
    let (a, d) = (root.path().join("a"), root.path().join("d"));
    ok(optimality(&a, &[]));
    let whole = files(&a);
    ok(optimality(&d, &[]));

    // `cp runs/000006.json runs/000005.json`: the copy says it is run 6.
    std::fs::copy(run_file(&d, 6), run_file(&d, 5)).unwrap();
    // A run file cut short, as by a full disk or a bad copy.
    let t = std::fs::read(run_file(&d, 2)).unwrap();
    std::fs::write(run_file(&d, 2), &t[..t.len() / 2]).unwrap();
    // A run file altered by hand: a value changed, its checksum not.
    let text = std::fs::read_to_string(run_file(&d, 9)).unwrap();
    let altered = text.replacen("\"size\":", "\"size\":1", 1);
    assert_ne!(altered, text);
    std::fs::write(run_file(&d, 9), altered).unwrap();
    // An empty file (killed before anything was written).
    std::fs::write(run_file(&d, 12), "").unwrap();

    let o = ok(optimality(&d, &[]));
    let lines = redone(&o);
    assert_eq!(lines.len(), 4, "one line per redone run: {lines:?}");
    let has = |i: usize, why: &str| {
        let name = format!("{i:06}.json");
        assert!(
            lines
                .iter()
                .any(|l| l.contains(&name) && l.contains(&format!("run {i}")) && l.contains(why)),
            "run {i} redone because {why}: {lines:?}"
        );
    };
    has(5, "holds run 6");
    has(2, "truncated");
    has(9, "checksum");
    has(12, "truncated");
    assert!(
        stdout(&o).contains("(4 run now, 13 found done)"),
        "{}",
        stdout(&o)
    );
    same(&files(&d), &whole);

    // Nothing is wrong any more: nothing is redone.
    let o = ok(optimality(&d, &[]));
    assert!(redone(&o).is_empty(), "{}", stderr(&o));
}

#[test]
fn a_deleted_study_json_and_changed_settings_reuse_no_run() {
    let root = tempfile::tempdir().unwrap();
    // Optimality, --seed 5 then --seed 99.
    let (d, fresh) = (root.path().join("d"), root.path().join("fresh"));
    ok(optimality(&d, &[]));
    std::fs::remove_file(d.join("study.json")).unwrap();
    let o = ok(optimality(&d, &["--seed", "99"]));
    let lines = redone(&o);
    assert_eq!(lines.len(), 17, "every run redone: {}", stderr(&o));
    assert!(
        lines.iter().all(|l| l.contains("another study")),
        "{lines:?}"
    );
    ok(optimality(&fresh, &["--seed", "99"]));
    same(&files(&d), &files(&fresh));

    // Paper, --rounds 3 then --rounds 4.
    let paper = |out: &Path, rounds: &str| {
        covey(
            &[
                "study",
                "paper",
                "--seeds",
                "2",
                "--rounds",
                rounds,
                "--no-render",
                "--quiet",
            ],
            out,
        )
    };
    let (p, pfresh) = (root.path().join("p"), root.path().join("pfresh"));
    ok(paper(&p, "3"));
    std::fs::remove_file(p.join("study.json")).unwrap();
    let o = ok(paper(&p, "4"));
    assert_eq!(redone(&o).len(), 2, "{}", stderr(&o));
    ok(paper(&pfresh, "4"));
    same(&files(&p), &files(&pfresh));
}

/// Appends `line` to `file`.
fn append(file: &Path, line: &str) {
    let mut t = std::fs::read_to_string(file).unwrap();
    t.push_str(line);
    std::fs::write(file, t).unwrap();
}

/// Lines in `file`.
fn line_count(file: &Path) -> usize {
    std::fs::read_to_string(file).unwrap().lines().count()
}

/// Runs `covey study merge` on `shards` and asserts exit 2 with `words` in the message.
fn refused(shards: &Path, out: &Path, words: &[&str]) {
    let o = covey(&["study", "merge", shards.to_str().unwrap()], out);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{e}");
    for w in words {
        assert!(e.contains(w), "`{w}` in: {e}");
    }
    assert!(!e.contains("panicked"), "{e}");
    assert!(!out.join("raw.csv").exists(), "nothing merged: {e}");
}

#[test]
fn merge_refuses_conflicts_out_of_range_indices_and_other_studies() {
    let root = tempfile::tempdir().unwrap();
    let s = root.path().join("s");
    for k in 1..=2 {
        ok(optimality(&s, &["--shard", &format!("{k}/2")]));
    }
    let (one, two) = (s.join("shard-1-of-2.jsonl"), s.join("shard-2-of-2.jsonl"));
    let pristine = (
        std::fs::read_to_string(&one).unwrap(),
        std::fs::read_to_string(&two).unwrap(),
    );
    let restore = || {
        std::fs::write(&one, &pristine.0).unwrap();
        std::fs::write(&two, &pristine.1).unwrap();
    };
    let first: Vec<RunFile> = pristine
        .0
        .lines()
        .map(|l| RunFile::parse(l).unwrap())
        .collect();
    assert_eq!(
        first.iter().map(|r| r.index).collect::<Vec<_>>(),
        [0, 2, 4, 6, 8, 10, 12, 14, 16]
    );
    let fp = first[0].fingerprint.clone();
    let next = line_count(&two) + 1;
    let at = format!("shard-2-of-2.jsonl:{next}:");

    // An identical duplicate is accepted.
    append(&two, &first[1].to_line());
    ok(covey(
        &["study", "merge", s.to_str().unwrap()],
        &root.path().join("dup"),
    ));

    // Run 0 again with run 2's result: a conflicting duplicate.
    restore();
    append(
        &two,
        &RunFile::new(0, &fp, &first[1].record).unwrap().to_line(),
    );
    refused(
        &s,
        &root.path().join("m1"),
        &[&at, "run 0", "conflicts", "shard-1-of-2.jsonl:1"],
    );

    // An index past the end.
    restore();
    append(
        &two,
        &RunFile::new(99, &fp, &first[1].record).unwrap().to_line(),
    );
    refused(
        &s,
        &root.path().join("m2"),
        &[&at, "run index 99", "out of range", "17 runs"],
    );

    // A line of the same study with another seed.
    restore();
    let other = root.path().join("other");
    ok(optimality(&other, &["--shard", "1/2", "--seed", "6"]));
    let line = std::fs::read_to_string(other.join("shard-1-of-2.jsonl")).unwrap();
    let line = line.lines().nth(1).unwrap().to_string() + "\n";
    append(&two, &line);
    refused(
        &s,
        &root.path().join("m3"),
        &[&at, "run 2", "another study"],
    );

    // A line altered by hand.
    restore();
    append(
        &two,
        &first[1].to_line().replacen("\"size\":", "\"size\":1", 1),
    );
    refused(&s, &root.path().join("m4"), &[&at, "checksum"]);

    // A line cut short.
    restore();
    let l = first[1].to_line();
    append(&two, &l[..l.len() / 2]);
    refused(&s, &root.path().join("m5"), &[&at, "truncated"]);

    // Back to the pristine shards: the merge goes through.
    restore();
    ok(covey(
        &["study", "merge", s.to_str().unwrap()],
        &root.path().join("m"),
    ));
}
