//! Issue 28, case 9 (the smaller ones): a scenario name that cannot name an output folder of its
//! own (`""`, `"."`, `".."`, `"..."`, 300 characters) is a located error at `scenario check`
//! instead of a later "File name too long" or a shared `out/scenario/`; `beamform` never prints
//! `-0.0`; `beamform` has a relay limit per solver (200 000 SOCP relays ran past a minute);
//! `rounds` prints at most 24 credits a line, not one per UAV of the fleet.

mod common;

use common::cli::{covey_in, text};

const BODY: &str = "\n[[resource]]\nname = \"fuel\"\n[[uav]]\ncount = 40\nresources = [1.0]\n\
                    [[target]]\nid = 1\nrequirement = [1.5]\n";

#[test]
fn a_scenario_name_must_name_a_folder_of_its_own() {
    let tmp = tempfile::tempdir().unwrap();
    let long = "n".repeat(300);
    for name in ["", ".", "..", "...", long.as_str()] {
        let path = tmp.path().join("s.toml");
        std::fs::write(&path, format!("[scenario]\nname = \"{name}\"\n{BODY}")).unwrap();
        let out = covey_in(tmp.path(), &["scenario", "check", "s.toml"]);
        let err = text(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{name:?}: {err}");
        assert!(err.contains("s.toml:2:8: scenario.name"), "located: {err}");
        assert!(err.contains("at least one letter or digit"), "{err}");
    }
    std::fs::write(
        tmp.path().join("s.toml"),
        format!("[scenario]\nname = \"ok.1\"\n{BODY}"),
    )
    .unwrap();
    let out = covey_in(tmp.path(), &["scenario", "check", "s.toml"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
}

#[test]
fn beamform_prints_no_negative_zero_and_bounds_its_relays() {
    let tmp = tempfile::tempdir().unwrap();
    let zero = r#"{"h_tu": [[0.0, 0.0]], "h_ub": [[0.0, 0.0]], "relay_noise": [1.0],
                   "power_max_w": [1.0], "base_noise": 1.0}"#;
    std::fs::write(tmp.path().join("zero.json"), zero).unwrap();
    let out = covey_in(tmp.path(), &["beamform", "zero.json"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let printed = text(&out.stdout);
    assert!(!printed.contains("-0"), "{printed}");
    assert!(printed.contains("\"upper_bound\": 0.0"), "{printed}");

    let n = covey::json::beamform::MAX_RELAYS_SOCP + 1;
    let many = |x: &str| vec![x; n].join(",");
    let big = format!(
        r#"{{"solver": "socp", "h_tu": [{}], "h_ub": [{}], "relay_noise": [{}],
             "power_max_w": [{}], "base_noise": 1.0}}"#,
        many("[1.0, 0.0]"),
        many("[1.0, 0.0]"),
        many("1.0"),
        many("1.0")
    );
    std::fs::write(tmp.path().join("big.json"), big).unwrap();
    let out = covey_in(tmp.path(), &["beamform", "big.json"]);
    let err = text(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("h_tu") && err.contains("at most 10000 relays for the socp solver"),
        "{err}"
    );
}

#[test]
fn rounds_print_at_most_24_credits_a_line() {
    let tmp = tempfile::tempdir().unwrap();
    std::fs::write(
        tmp.path().join("s.toml"),
        format!("[scenario]\nname = \"wide\"\n{BODY}"),
    )
    .unwrap();
    let out = covey_in(
        tmp.path(),
        &["rounds", "s.toml", "--rounds", "1", "--quiet", "--out", "r"],
    );
    assert!(out.status.success(), "{}", text(&out.stderr));
    let printed = text(&out.stdout);
    let credits = printed
        .lines()
        .find(|l| l.contains("final credits:"))
        .unwrap_or_else(|| panic!("{printed}"));
    assert_eq!(credits.matches(" U").count(), 24, "{credits}");
    assert!(credits.contains("… and 16 more (credits.csv)"), "{credits}");
    let trust = printed
        .lines()
        .find(|l| l.contains("final trust:"))
        .unwrap();
    assert!(trust.contains("… and 16 more"), "{trust}");
}

#[test]
fn a_derived_limit_points_at_the_key_that_was_set() {
    // paper.toml sets mission.duration_s but no physics.dt_s: duration_s = 1e9 used to give an
    // error about dt_s with no line, and one about timeseries_interval_s at the [mission] header.
    let tmp = tempfile::tempdir().unwrap();
    let paper = covey::scenario::PAPER_SCENARIO;
    let (line, _) = paper
        .lines()
        .enumerate()
        .find(|(_, l)| l.starts_with("duration_s"))
        .expect("paper.toml sets duration_s");
    let edited = paper.replacen(paper.lines().nth(line).unwrap(), "duration_s = 1e9", 1);
    std::fs::write(tmp.path().join("p.toml"), edited).unwrap();
    let out = covey_in(tmp.path(), &["scenario", "check", "p.toml"]);
    let err = text(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    let at = format!("p.toml:{}:", line + 1);
    let located: Vec<&str> = err
        .lines()
        .filter(|l| l.contains("physics steps") || l.contains("timeseries"))
        .collect();
    assert!(!located.is_empty(), "{err}");
    for l in located {
        assert!(
            l.contains(&at) && l.contains("mission.duration_s"),
            "located at duration_s: {l}\n{err}"
        );
    }
}
