//! Issue 44, cases 7 and 10: outputs never overwrite inputs, and the process ends with a message
//! and a whole previous folder whatever stops it. `covey render mine.toml --at 1 --out mine.toml`
//! replaced the scenario with a PNG; a run into the folder holding its scenario deleted it with
//! the folder it replaced; a file over `ulimit -f` ended covey by SIGXFSZ without a word; a
//! fixed-length array written too long (a fourth coordinate) was dropped silently; a generated
//! target past the float range read "appears at inf s".

mod common;

use common::cli::{covey, file_names, text, under_sh};

const MIXED: &str = include_str!("../scenarios/small-mixed.toml");

#[test]
fn a_picture_path_must_end_in_png_and_no_output_may_be_its_input() {
    let dir = tempfile::tempdir().unwrap();
    let mine = dir.path().join("mine.toml");
    std::fs::write(&mine, MIXED).unwrap();
    let m = mine.to_str().unwrap();
    let r = covey(&["render", m, "--at", "1", "--out", m]);
    assert_eq!(r.status.code(), Some(2), "{}", text(&r.stderr));
    assert!(text(&r.stderr).contains(".png"), "{}", text(&r.stderr));
    assert_eq!(
        std::fs::read_to_string(&mine).unwrap(),
        MIXED,
        "the input is untouched"
    );

    // A folder replaced whole may not hold the scenario it was given.
    let inside = dir.path().join("out");
    std::fs::create_dir(&inside).unwrap();
    let kept = inside.join("mine.toml");
    std::fs::write(&kept, MIXED).unwrap();
    for args in [
        vec!["run", kept.to_str().unwrap(), "--until", "1"],
        vec!["rounds", kept.to_str().unwrap(), "--rounds", "1"],
        vec![
            "render",
            kept.to_str().unwrap(),
            "--every",
            "1",
            "--until",
            "1",
        ],
    ] {
        let flag = if args[0] == "render" {
            "--out-dir"
        } else {
            "--out"
        };
        let mut a = args.clone();
        a.extend([flag, inside.to_str().unwrap()]);
        let r = covey(&a);
        let err = text(&r.stderr);
        assert_eq!(r.status.code(), Some(2), "{a:?}: {err}");
        assert!(
            err.contains(flag) && err.contains("holds the input"),
            "{a:?}: {err}"
        );
        assert_eq!(std::fs::read_to_string(&kept).unwrap(), MIXED, "{a:?}");
    }
}

#[test]
fn a_file_over_the_size_limit_is_a_message_and_the_previous_folder_stays_whole() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    std::fs::create_dir(&out).unwrap();
    std::fs::write(out.join("earlier.txt"), "kept").unwrap();
    // events.jsonl of the paper mission is over 10 KiB.
    let o = under_sh("ulimit -f 10; exec \"$0\" run paper --quiet --out \"$1\"")
        .arg(&out)
        .output()
        .unwrap();
    let err = text(&o.stderr);
    assert_eq!(
        o.status.code(),
        Some(1),
        "ended by a signal? {:?}: {err}",
        o.status
    );
    assert!(
        err.contains("File too large") && err.contains("events.jsonl"),
        "{err}"
    );
    let names = file_names(&out);
    assert_eq!(names, ["earlier.txt"], "the previous folder, whole");
    let left = file_names(dir.path());
    assert_eq!(left, ["run"], "no staging folder left");
}

#[test]
fn fixed_length_arrays_written_too_long_are_errors_at_their_keys() {
    let base = MIXED.replace(
        "position = [0.0, 0.0, 10.0]    # a mast",
        "position = [0.0, 0.0, 10.0, 7.0]    # a mast",
    );
    assert_ne!(base, MIXED);
    let obstacle = format!(
        "{MIXED}\n[[obstacle]]\nkind = \"box\"\ncentre = [100.0, 100.0]\nsize = [10.0, 10.0, 20.0, 5.0]\n"
    );
    let prior = MIXED.replacen("[game]", "[game]\ntrust_prior = [1.0, 1.0, 1.0]", 1);
    for (file, key, line) in [
        (base, "base.position", 18),
        (
            obstacle.clone(),
            "obstacle[0].size",
            obstacle.lines().count(),
        ),
        (prior, "game.trust_prior", 32),
    ] {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("mine.toml");
        std::fs::write(&path, &file).unwrap();
        let r = covey(&["scenario", "check", path.to_str().unwrap()]);
        let err = text(&r.stderr);
        assert_eq!(r.status.code(), Some(2), "{key}: {err}");
        let want = format!("mine.toml:{line}:");
        assert!(
            err.contains(&format!("{key}: expected")) && err.contains(&want),
            "{key} at line {line}: {err}"
        );
        assert!(err.contains("numbers, got"), "{err}");
    }
}

#[test]
fn a_target_that_never_appears_says_never_not_inf() {
    // Generated targets 1e308 s apart: the third's time overflows to infinity.
    let f = MIXED.replace("interval_s = ", "interval_s = 1e308 # ");
    assert_ne!(f, MIXED, "small-mixed has a generator interval");
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("mine.toml");
    std::fs::write(&path, f).unwrap();
    let out = dir.path().join("run");
    let r = covey(&[
        "run",
        path.to_str().unwrap(),
        "--until",
        "2",
        "--out",
        out.to_str().unwrap(),
    ]);
    let all = format!("{}{}", text(&r.stdout), text(&r.stderr));
    assert_eq!(r.status.code(), Some(0), "{all}");
    let targets = std::fs::read_to_string(out.join("targets.csv")).unwrap();
    for t in [&all, &targets] {
        assert!(!t.contains("inf s") && !t.contains("NaN"), "{t}");
        assert!(!t.contains("0000000000000"), "a time in 300 digits: {t}");
    }
    assert!(targets.contains("never appears"), "{targets}");
}
