//! Issue 12, cases 10, 11 and the frame names of 13: output folders are whole or absent. A run
//! killed with SIGTERM (or SIGINT) leaves a complete, loadable folder of what was simulated,
//! marked `"ended": "interrupted"`, and exits 128 + signal; a write that fails part-way (a file
//! size limit standing in for a full disk) exits 1 naming the file and leaves the previous folder
//! byte for byte as it was, with no temporary beside it; frame names sort in frame order; and the
//! window's timeline keeps a bounded number of frames however far the source has run.

mod common;

use common::cli::{command, file_names, text, under_sh};
use covey::scene::frame_file_name;
use std::collections::BTreeMap;
use std::path::Path;
use std::process::{Child, Command, Output, Stdio};
use std::time::Duration;

/// CPU seconds `pid` has used (Linux `/proc/PID/stat`), or `None` where that is not readable.
fn cpu_s(pid: u32) -> Option<f64> {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
    let rest = &stat[stat.rfind(')')? + 2..];
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks: f64 = f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?;
    Some(ticks / 100.0)
}

/// Waits until `child` has worked a while (so it is past its set-up and stepping), then sends
/// it `signal` with the `kill` command and collects it (killing it outright, and failing, if it
/// does not stop within minutes).
fn signal_when_busy(mut child: Child, signal: &str, ready: impl Fn() -> bool) -> Output {
    for _ in 0..600 {
        if let Ok(Some(status)) = child.try_wait() {
            panic!("covey ended before it was signalled: {status:?}");
        }
        if ready() && cpu_s(child.id()).is_none_or(|s| s >= 0.5) {
            break;
        }
        std::thread::sleep(Duration::from_millis(100));
    }
    let pid = child.id().to_string();
    let killed = Command::new("kill")
        .args([signal, &pid])
        .status()
        .expect("kill runs");
    assert!(killed.success());
    for _ in 0..3000 {
        if child.try_wait().unwrap().is_some() {
            return child.wait_with_output().unwrap();
        }
        std::thread::sleep(Duration::from_millis(100));
    }
    let _ = child.kill();
    panic!("covey did not stop within 300 s of {signal}");
}

/// Every line of `path` parsed strictly as JSON.
fn jsonl(path: &Path) -> Vec<serde_json::Value> {
    let body = std::fs::read_to_string(path).unwrap();
    assert!(body.ends_with('\n'), "{} ends mid-line", path.display());
    body.lines()
        .enumerate()
        .map(|(i, l)| {
            serde_json::from_str(l).unwrap_or_else(|e| panic!("{}:{}: {e}", path.display(), i + 1))
        })
        .collect()
}

/// `path` as CSV rows, every row as wide as the header and every cell a finite number.
fn numeric_csv(path: &Path) -> Vec<Vec<f64>> {
    let body = std::fs::read_to_string(path).unwrap();
    let mut lines = body.lines();
    let width = lines.next().expect("a header").split(',').count();
    lines
        .enumerate()
        .map(|(i, l)| {
            let cells: Vec<f64> = l
                .split(',')
                .map(|c| {
                    let v: f64 = c.parse().unwrap_or_else(|_| {
                        panic!("{}:{}: `{c}` is not a number", path.display(), i + 2)
                    });
                    assert!(v.is_finite(), "{}:{}: {c}", path.display(), i + 2);
                    v
                })
                .collect();
            assert_eq!(cells.len(), width, "{}:{}", path.display(), i + 2);
            cells
        })
        .collect()
}

/// Every file of `dir` with its bytes.
fn snapshot(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    file_names(dir)
        .into_iter()
        .map(|n| {
            let b = std::fs::read(dir.join(&n)).unwrap();
            (n, b)
        })
        .collect()
}

/// `covey run` of the paper scenario written into `dir` as `paper.toml`, flown on after its
/// targets are done so it runs until stopped, into `out`; sent `signal` once it is busy
/// writing into its staging folder.
fn endless_run_signalled(dir: &Path, out: &Path, signal: &str) -> Output {
    let paper =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/paper.toml"))
            .unwrap();
    let endless = paper.replacen("[mission]\n", "[mission]\nend_when_done = false\n", 1);
    assert_ne!(endless, paper);
    let file = dir.join("paper.toml");
    std::fs::write(&file, endless).unwrap();
    let child = command()
        .args(["run", "--until", "100000", "--quiet"])
        .arg(&file)
        .arg("--out")
        .arg(out)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("covey runs");
    let staging = dir.join(format!(".run.tmp-{}", child.id()));
    signal_when_busy(child, signal, || staging.exists())
}

#[test]
fn sigterm_leaves_a_complete_loadable_run_marked_interrupted() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("run");
    let o = endless_run_signalled(tmp.path(), &out, "-TERM");
    let err = text(&o.stderr);
    assert_eq!(o.status.code(), Some(143), "{err}");
    assert!(err.contains("interrupted by SIGTERM"), "{err}");
    assert_eq!(
        file_names(&out),
        [
            "events.jsonl",
            "members.csv",
            "run.json",
            "summary.json",
            "targets.csv",
            "tasks.csv",
            "timeseries.csv",
            "trajectories.csv"
        ],
        "only the finished files"
    );
    assert_eq!(
        file_names(tmp.path()),
        ["paper.toml", "run"],
        "no staging folder left"
    );

    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["ended"], "interrupted");
    let sim_s = summary["sim_time_s"].as_f64().unwrap();
    assert!(
        sim_s > 0.0 && sim_s < 100000.0,
        "stopped part-way, at {sim_s} s"
    );
    let events = jsonl(&out.join("events.jsonl"));
    let last = events.last().expect("events");
    assert_eq!(last["kind"], "end");
    assert_eq!(last["reason"], "interrupted");
    assert_eq!(last["t"].as_f64(), Some(sim_s));
    let rows = numeric_csv(&out.join("timeseries.csv"));
    assert_eq!(
        rows.last().map(|r| r[0]),
        Some(sim_s),
        "a last row at the stop"
    );
}

#[test]
fn sigint_stops_rounds_with_every_played_round_written() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("rounds");
    let child = command()
        .args(["rounds", "paper", "--rounds", "100000", "--quiet"])
        .arg("--out")
        .arg(&out)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("covey runs");
    let o = signal_when_busy(child, "-INT", || true);
    let err = text(&o.stderr);
    assert_eq!(o.status.code(), Some(130), "{err}");
    assert!(err.contains("interrupted by SIGINT"), "{err}");
    assert_eq!(
        file_names(&out),
        ["credits.csv", "members.csv", "rounds.csv", "run.json"]
    );
    // Every round in credits.csv has a row per UAV: no round is half written.
    let credits = std::fs::read_to_string(out.join("credits.csv")).unwrap();
    let mut per_round: BTreeMap<u32, usize> = BTreeMap::new();
    for l in credits.lines().skip(1) {
        let round: u32 = l.split(',').next().unwrap().parse().unwrap();
        *per_round.entry(round).or_default() += 1;
    }
    let played = *per_round.keys().last().unwrap();
    assert!((1..4_000_000).contains(&played), "{played} rounds");
    let uavs = per_round[&0];
    assert!(per_round.values().all(|&n| n == uavs), "{per_round:?}");
    let rounds = std::fs::read_to_string(out.join("rounds.csv")).unwrap();
    let last: u32 = rounds
        .lines()
        .last()
        .unwrap()
        .split(',')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert_eq!(last, played);
    // run.json says the run was stopped, and how far each method got.
    let record: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("run.json")).unwrap()).unwrap();
    let said = record["interrupted"]
        .as_str()
        .expect("run.json marks the run interrupted");
    assert!(
        said.contains(&format!("merge-split {played} of 100000")),
        "{said}"
    );
}

/// `covey ARGS` under a file size limit of a few hundred bytes (writes past it fail with EFBIG,
/// as they would on a full disk; unlike permissions, this also holds for root).
fn covey_with_small_file_limit(args: &[&str]) -> Output {
    under_sh(r#"trap '' XFSZ; ulimit -f 1 && exec "$0" "$@""#)
        .args(args)
        .output()
        .expect("sh runs")
}

#[test]
fn a_failed_write_leaves_the_previous_run_intact() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("run");
    let dir = out.to_str().unwrap();
    let first = command()
        .args(["run", "paper", "--until", "2", "--quiet", "--out", dir])
        .output()
        .unwrap();
    assert!(first.status.success(), "{}", text(&first.stderr));
    let before = snapshot(&out);
    assert_eq!(before.len(), 8);

    let args = [
        "run", "paper", "--until", "20", "--seed", "9", "--quiet", "--out", dir,
    ];
    let o = covey_with_small_file_limit(&args);
    let err = text(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains(dir), "names the path: {err}");
    assert!(!err.contains("panicked"), "{err}");
    assert_eq!(snapshot(&out), before, "the previous run is untouched");
    assert_eq!(
        file_names(tmp.path()),
        ["run"],
        "no temporary left beside it"
    );

    // The same for rounds.
    let rounds = tmp.path().join("rounds");
    let rdir = rounds.to_str().unwrap();
    let ok = command()
        .args(["rounds", "paper", "--rounds", "2", "--quiet", "--out", rdir])
        .output()
        .unwrap();
    assert!(ok.status.success(), "{}", text(&ok.stderr));
    let before = snapshot(&rounds);
    let o = covey_with_small_file_limit(&["rounds", "paper", "--rounds", "40", "--out", rdir]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o.stderr));
    assert_eq!(snapshot(&rounds), before);
    assert_eq!(file_names(tmp.path()), ["rounds", "run"]);
}

#[test]
fn a_rerun_replaces_the_folder_whole_and_keeps_what_is_not_its_own() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("run");
    let dir = out.to_str().unwrap();
    let run = |seed: &str| {
        let o = command()
            .args([
                "run", "paper", "--until", "2", "--quiet", "--seed", seed, "--out", dir,
            ])
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", text(&o.stderr));
    };
    run("1");
    // What an older covey could leave behind is the run's own and goes with it.
    std::fs::write(out.join("events.jsonl.part"), "").unwrap();
    run("2");
    assert_eq!(
        file_names(&out),
        [
            "events.jsonl",
            "members.csv",
            "run.json",
            "summary.json",
            "targets.csv",
            "tasks.csv",
            "timeseries.csv",
            "trajectories.csv"
        ]
    );
    // Anything else in the folder stays; the run's files are replaced.
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    let old = std::fs::read(out.join("summary.json")).unwrap();
    run("3");
    assert_eq!(
        std::fs::read_to_string(out.join("notes.txt")).unwrap(),
        "mine"
    );
    assert_ne!(std::fs::read(out.join("summary.json")).unwrap(), old);
    assert_eq!(file_names(tmp.path()), ["run"]);
    // A file where the folder should be is an error naming it, and stays.
    let file = tmp.path().join("file");
    std::fs::write(&file, "keep").unwrap();
    let o = command()
        .args(["run", "paper", "--until", "1", "--quiet", "--out"])
        .arg(&file)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    assert!(
        text(&o.stderr).contains("not a folder"),
        "{}",
        text(&o.stderr)
    );
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "keep");
}

#[test]
fn frame_names_sort_in_frame_order() {
    for count in [1, 9, 10, 999, 9_999, 10_000, 10_001, 100_000] {
        let names: Vec<String> = (0..count).map(|n| frame_file_name(n, count)).collect();
        let mut sorted = names.clone();
        sorted.sort();
        assert_eq!(sorted, names, "{count} frames");
        assert_eq!(names[0].len(), names[count - 1].len(), "one width");
    }
    assert_eq!(frame_file_name(0, 3), "frame_0001.png");
    assert_eq!(frame_file_name(9_999, 10_000), "frame_10000.png");
    assert_eq!(frame_file_name(0, 10_000), "frame_00001.png");
}

#[cfg(feature = "window")]
#[test]
fn the_view_keeps_a_bounded_history_however_far_it_plays() {
    use covey::game::Method;
    use covey::rounds::RoundScenes;
    use covey::scene::{SceneSource, Timeline};
    use covey::window::{kept_frames, MAX_KEPT_FRAMES};
    let paper = covey::scenario::resolve("paper").unwrap();
    // The window keeps a trail's worth at least, and a bounded number however small the scene.
    let mut src = RoundScenes::new(paper.clone(), Method::MergeSplit, 1);
    let first = src.next_step().unwrap().unwrap().scene;
    let keep = kept_frames(&first, 40);
    assert!((41..=MAX_KEPT_FRAMES).contains(&keep), "{keep}");
    let swarm = covey::scene::Scene::synthetic_swarm(100_000);
    assert_eq!(
        kept_frames(&swarm, 40),
        41,
        "a huge swarm keeps just its trail"
    );

    // Played far past the bound, the timeline holds at most twice it, credits and trust
    // alongside, and no event older than its oldest frame.
    let (keep, keep_events) = (8, 30);
    let rounds = 60;
    let mut src = RoundScenes::new(paper, Method::MergeSplit, rounds);
    let mut t = Timeline::default();
    let mut most = 0;
    while let Some(step) = src.next_step().unwrap() {
        t.push_bounded(step, keep, keep_events);
        most = most.max(t.frames.len());
        assert!(t.events.len() < 2 * keep_events);
    }
    assert!(most < 2 * keep, "held {most} frames");
    assert!(t.frames.len() >= keep);
    assert_eq!(t.frames.len(), t.credits.len());
    assert_eq!(t.frames.len(), t.trust.len());
    assert_eq!(t.frames.last().unwrap().time_s, f64::from(rounds));
    let oldest = t.frames[0].time_s;
    assert!(t.events.iter().all(|(s, _)| *s >= oldest - 1e-9));
    assert!(t.index_at(f64::from(rounds)).is_some());
}

#[test]
fn sighup_is_handled_like_sigterm() {
    // Issue 44: a closed terminal's SIGHUP ended `run` at once (exit 129, the time flown lost).
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("run");
    let o = endless_run_signalled(tmp.path(), &out, "-HUP");
    let err = text(&o.stderr);
    assert_eq!(o.status.code(), Some(129), "{err}");
    assert!(err.contains("interrupted by SIGHUP"), "{err}");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["ended"], "interrupted");
    assert!(
        summary["sim_time_s"].as_f64().unwrap() > 0.0,
        "the time flown is kept"
    );
}
