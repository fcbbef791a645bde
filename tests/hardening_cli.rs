//! Issue 12, first cases: the command line never panics on its own output. A closed pipe
//! downstream (`covey … | head -c1`) ends the command quietly with exit 0, as Unix tools do; a full
//! disk (`> /dev/full`) exits 1 naming standard output; `--threads` is bounded by the machine;
//! `beamform -` reads stdin as `solve -` does; and GPU commands print no "XDG_RUNTIME_DIR" noise
//! where that variable is not set.

mod common;

use common::cli::{command, text, with_stdin};
use std::io::Read;
use std::process::{Output, Stdio};

fn no_panic(out: &Output) {
    let err = text(&out.stderr);
    assert!(
        !err.contains("panicked") && out.status.code() != Some(101),
        "{:?}\n{err}",
        out.status
    );
}

#[test]
fn a_full_disk_on_stdout_exits_1_naming_it() {
    for args in [&["scenario", "--defaults"][..], &["solve", "-"][..]] {
        let full = std::fs::OpenOptions::new()
            .write(true)
            .open("/dev/full")
            .expect("/dev/full");
        let problem = r#"{"resources":[{"name":"r1"}],"uavs":[{"id":1,"position":[0,0,100],"resources":[1.0]}],"tasks":[{"id":1,"leader":1,"position":[0,0,0],"requirement":[0.5]}]}"#;
        let out = with_stdin(args, problem, Some(full));
        no_panic(&out);
        assert_eq!(
            out.status.code(),
            Some(1),
            "{args:?}: {}",
            text(&out.stderr)
        );
        assert!(
            text(&out.stderr).contains("writing to standard output"),
            "{args:?}: {}",
            text(&out.stderr)
        );
    }
}

#[test]
fn a_closed_pipe_downstream_exits_0_quietly() {
    let dir = tempfile::tempdir().unwrap();
    let out_dir = dir.path().to_str().unwrap();
    // 300 rounds of tables: far more than a pipe buffer holds, so the writes after the reader
    // left fail with EPIPE.
    let mut child = command()
        .args(["rounds", "paper", "--rounds", "300", "--out", out_dir])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("covey runs");
    let mut stdout = child.stdout.take().unwrap();
    let mut one = [0u8; 1];
    stdout.read_exact(&mut one).unwrap();
    drop(stdout);
    let out = child.wait_with_output().unwrap();
    no_panic(&out);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    assert!(out.stderr.is_empty(), "quiet: {}", text(&out.stderr));
}

#[test]
fn threads_are_bounded_by_the_machine() {
    for args in [
        &["run", "paper", "--until", "1", "--threads", "100000"][..],
        &[
            "study",
            "optimality",
            "--out",
            "unused",
            "--threads",
            "100000",
        ][..],
    ] {
        let out = command().args(args).output().unwrap();
        no_panic(&out);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = text(&out.stderr);
        assert!(err.contains("--threads: expected 1 to"), "{args:?}: {err}");
    }
}

#[test]
fn beamform_reads_stdin() {
    let input = r#"{"h_tu":[[1,0],[0.5,0.5]],"h_ub":[[1,0],[0.2,0.1]],"relay_noise":[1,1],"base_noise":1,"power_max_w":[2,2]}"#;
    let out = with_stdin(&["beamform", "-"], input, None);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["status"], "solved");
    assert!(v["snr"].as_f64().is_some_and(|x| x > 0.0), "{v}");
    // Bad input on stdin is named as such.
    let out = with_stdin(&["beamform", "-"], "{", None);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        text(&out.stderr).contains("<stdin>"),
        "{}",
        text(&out.stderr)
    );
}

#[cfg(feature = "render")]
#[test]
fn gpu_commands_print_no_xdg_noise_without_a_runtime_dir() {
    let dir = tempfile::tempdir().unwrap();
    let png = dir.path().join("f.png");
    let out = command()
        .args(["render", "paper", "--at", "1", "--size", "64x64", "--out"])
        .arg(&png)
        .env_remove("XDG_RUNTIME_DIR")
        .env_remove("NODEVICE_SELECT")
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "covey render failed (no GPU adapter? install mesa-vulkan-drivers):\n{}",
        text(&out.stderr)
    );
    assert!(
        !text(&out.stderr).contains("XDG_RUNTIME_DIR"),
        "{}",
        text(&out.stderr)
    );
}

#[test]
fn a_scenario_name_cannot_write_outside_out() {
    let dir = tempfile::tempdir().unwrap();
    let paper =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/paper.toml"))
            .unwrap();
    let evil = paper.replace("name = \"paper\"", "name = \"../../escaped\"");
    assert_ne!(evil, paper);
    let file = dir.path().join("evil.toml");
    std::fs::write(&file, evil).unwrap();
    let work = dir.path().join("a/b");
    std::fs::create_dir_all(&work).unwrap();
    let out = command()
        .current_dir(&work)
        .args(["run", file.to_str().unwrap(), "--until", "0.5", "--quiet"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(!dir.path().join("escaped").exists(), "wrote outside out/");
    assert!(work.join("out/_.._escaped/run/events.jsonl").is_file());
    // Issue 13: one convention, `out/<scenario name>/<command>`, for rounds too.
    let out = command()
        .current_dir(&work)
        .args(["rounds", file.to_str().unwrap(), "--rounds", "1", "--quiet"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(work.join("out/_.._escaped/rounds/rounds.csv").is_file());
    assert!(
        text(&out.stdout).contains("out/_.._escaped/rounds/{rounds.csv"),
        "--quiet still prints the summary and what was written: {}",
        text(&out.stdout)
    );
}

/// Issue 12, case 6: inputs whose products leave double precision are refused (exit 2, naming
/// the fields), never reported as `"solved"` with `null` numbers; game weights that would make
/// `v(S)` overflow are refused by the checker.
#[test]
fn non_numbers_are_errors_not_answers() {
    let input = r#"{"h_tu":[[1,1],[2,0]],"h_ub":[[1,0],[1e308,1]],"relay_noise":[2,4],"base_noise":1,"power_max_w":[18,0.5]}"#;
    let out = with_stdin(&["beamform", "-"], input, None);
    no_panic(&out);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out.stdout));
    assert!(out.stdout.is_empty(), "no answer: {}", text(&out.stdout));
    let err = text(&out.stderr);
    assert!(
        err.contains("h_ub[1][0]") && err.contains("[1e-30, 1e30]") && err.contains("line 1"),
        "{err}"
    );

    // The other ranges of the report: h_ub = 1e155 (whose square overflows), a subnormal relay
    // noise, a power cap of 1e308. Each is named and located; none is solved.
    for (input, field) in [
        (
            r#"{"h_tu":[[1,0]],"h_ub":[[1e155,0]],"relay_noise":[1],"base_noise":1,"power_max_w":[1]}"#,
            "h_ub[0][0]",
        ),
        (
            r#"{"h_tu":[[1,0]],"h_ub":[[1,0]],"relay_noise":[1e-310],"base_noise":1,"power_max_w":[18]}"#,
            "relay_noise[0]",
        ),
        (
            r#"{"h_tu":[[1,0]],"h_ub":[[1,0]],"relay_noise":[1],"base_noise":1,"power_max_w":[1e308]}"#,
            "power_max_w[0]",
        ),
    ] {
        let out = with_stdin(&["beamform", "-"], input, None);
        no_panic(&out);
        assert_eq!(out.status.code(), Some(2), "{input}: {}", text(&out.stdout));
        let err = text(&out.stderr);
        assert!(
            err.contains(field) && err.contains("column"),
            "{input}: {err}"
        );
    }

    // At the edges of the ranges every number of the answer is finite and the SNR is right:
    // one relay, k = |h_ub||h_tu|/σ, so the SNR is at most t_up = |h_tu|²/σ².
    let edge = r#"{"h_tu":[[1e30,0]],"h_ub":[[1e-30,0]],"relay_noise":[1e-30],"base_noise":1e-30,"power_max_w":[1e30]}"#;
    let out = with_stdin(&["beamform", "-"], edge, None);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let answer: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let snr = answer["snr"].as_f64().expect("a number");
    let bound = answer["upper_bound"].as_f64().expect("a number");
    assert!(
        snr.is_finite() && snr > 0.0 && snr <= bound * (1.0 + 1e-12),
        "{answer}"
    );

    let problem = r#"{"resources":[{"name":"r1"}],"game":{"alpha1":1e308},"uavs":[{"id":1,"position":[0,0,100],"resources":[1.0]}],"tasks":[{"id":1,"leader":1,"position":[0,0,0],"requirement":[0.5]}]}"#;
    let out = with_stdin(&["solve", "-"], problem, None);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out.stdout));
    assert!(
        text(&out.stderr).contains("alpha1"),
        "{}",
        text(&out.stderr)
    );
}
