//! `covey solve FILE`: one formation problem in as JSON (the shape `src/json/solve.rs`
//! documents), the coalitions out as JSON. Guards a hand-checked instance (members, each term of `v(S)`, the SNR),
//! determinism with drawn channels, every method name, exhaustive ≥ the others, the leader that
//! covers alone, disjoint coalitions when two leaders want the same follower, and bad input: exit
//! code 2 with a message that names the file and the field.

mod common;

use common::cli::{covey, text, with_stdin};
use serde_json::{json, Value};
use std::path::Path;
use std::process::Output;

/// Runs `covey solve` on `input` written to a temporary `.json` file; returns the output and the
/// file's path as the error messages print it.
fn solve_text(input: &str) -> (Output, String) {
    let file = tempfile::Builder::new()
        .suffix(".json")
        .tempfile()
        .expect("a temp file");
    std::fs::write(file.path(), input).expect("writing the problem");
    let path = file.path().display().to_string();
    (covey(&["solve", &path]), path)
}

/// The output of a problem that must solve.
fn solve(input: &Value) -> Value {
    let (out, path) = solve_text(&input.to_string());
    assert!(
        out.status.success(),
        "covey solve {path} failed ({:?}):\n{}",
        out.status,
        text(&out.stderr)
    );
    serde_json::from_slice(&out.stdout)
        .unwrap_or_else(|e| panic!("stdout is not JSON: {e}\n{}", text(&out.stdout)))
}

/// The stderr of a problem that must be rejected as bad input (exit code 2); it names the file.
fn reject(input: &str) -> String {
    let (out, path) = solve_text(input);
    let err = text(&out.stderr);
    assert_eq!(
        out.status.code(),
        Some(2),
        "expected exit code 2, stderr:\n{err}"
    );
    assert!(
        out.stdout.is_empty(),
        "nothing on stdout on failure: {}",
        text(&out.stdout)
    );
    assert!(err.contains(&path), "stderr does not name {path}:\n{err}");
    err
}

/// Two required consumables `r1`, `r2` and an unrequired `r3`; task 1 at the origin needs
/// `τ = [1, 1, 0]`. Leader U1 at (30, 0, 0) has `[0.5, 0.5, 0]` (short on both); U2 at (0, 40, 0)
/// has `[0.5, 0, 0]`; U3 at (0, 0, 50) has `[0, 0.5, 0]`; U4 at (0, −20, 0) carries only `r3`, so
/// it holds no required type, is no bidder and must not join. Speeds 10 m/s, credits 1, power 2 W,
/// noise 1; every channel `h_tu = h_ub = 1`.
fn hand_instance() -> Value {
    let uav = |id: u32, p: [f64; 3], r: [f64; 3]| json!({"id": id, "position": p, "speed_mps": 10.0, "resources": r, "credit": 1.0, "power_max_w": 2.0, "noise": 1.0});
    let one = |uav: u32| json!({"task": 1, "uav": uav, "h_tu": [1.0, 0.0], "h_ub": [1.0, 0.0]});
    json!({
        "resources": [
            {"name": "r1", "consumable": true},
            {"name": "r2", "consumable": true},
            {"name": "r3", "consumable": true}
        ],
        "game": {"alpha1": 0.2, "snr_threshold": 0.5, "kappa": 1.0},
        "field": {"radius_m": 100.0},
        "base": {"position": [0, 0, 0], "noise": 1.0},
        "uavs": [
            uav(1, [30.0, 0.0, 0.0], [0.5, 0.5, 0.0]),
            uav(2, [0.0, 40.0, 0.0], [0.5, 0.0, 0.0]),
            uav(3, [0.0, 0.0, 50.0], [0.0, 0.5, 0.0]),
            uav(4, [0.0, -20.0, 0.0], [0.0, 0.0, 5.0])
        ],
        "tasks": [{"id": 1, "leader": 1, "position": [0, 0, 0], "requirement": [1.0, 1.0, 0.0]}],
        "channels": [one(1), one(2), one(3), one(4)],
        "method": "merge-split",
        "seed": 7
    })
}

/// One leader short on three types and eight followers holding parts of them; channels drawn.
fn larger_instance(method: &str) -> Value {
    let f = |id: u32, x: f64, y: f64, r: [f64; 3], p: f64| json!({"id": id, "position": [x, y, 100.0], "resources": r, "power_max_w": p});
    json!({
        "resources": [{"name": "r1"}, {"name": "r2"}, {"name": "r3"}],
        "game": {"snr_threshold": 0.5},
        "uavs": [
            f(1, 0.0, 0.0, [0.2, 0.2, 0.2], 1.0),
            f(2, -157.0, 26.5, [0.3, 0.48, 0.5], 0.79),
            f(3, -292.0, 202.5, [0.21, 0.19, 0.8], 2.62),
            f(4, 201.9, -14.2, [0.51, 0.12, 0.51], 4.41),
            f(5, 13.9, 144.8, [0.54, 0.05, 0.61], 3.16),
            f(6, -119.2, -281.4, [0.69, 0.38, 0.58], 4.45),
            f(7, 128.5, 252.7, [0.32, 0.64, 0.36], 4.71),
            f(8, 227.3, -241.5, [0.11, 0.17, 0.77], 2.46),
            f(9, 76.0, -119.4, [0.41, 0.31, 0.28], 3.13)
        ],
        "tasks": [{"id": 1, "leader": 1, "position": [50, 50, 0], "requirement": [1.2, 1.0, 0.8]}],
        "method": method,
        "seed": 7
    })
}

fn coalitions(out: &Value) -> &Vec<Value> {
    out["coalitions"].as_array().expect("a coalitions array")
}

fn members(c: &Value) -> Vec<u64> {
    c["members"]
        .as_array()
        .expect("members")
        .iter()
        .map(|m| m.as_u64().unwrap())
        .collect()
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

/// Members ascending, the leader among them, the terms adding up to the value.
fn check_coalition(c: &Value) {
    let m = members(c);
    assert!(
        m.windows(2).all(|w| w[0] < w[1]),
        "members not sorted: {m:?}"
    );
    assert!(
        m.contains(&c["leader"].as_u64().unwrap()),
        "leader not a member: {c}"
    );
    let t = &c["terms"];
    let sum = f(&t["credit"])
        + f(&t["snr"])
        + f(&t["resources"])
        + f(&t["deadline"])
        + f(&t["collision"]);
    assert!(
        (sum - f(&c["value"])).abs() < 1e-9,
        "terms add to {sum}, value {}",
        c["value"]
    );
}

/// v({U1, U2, U3}) by hand (MODEL.md §3):
/// credit α1 (C_2 + C_3) = 0.2 · 2 = 0.4 (the leader's credit is not counted);
/// SNR: every relay has a = |h_ub h_tu| / σ = 1, b = |h_ub|² = 1, c = |h_tu|²/σ² + 1 = 2 and
/// u = √(P/c) = 1, so all three saturate and SNR = (Σ a u)² / (Σ b u² + σ²) = 9 / 4 = 2.25;
/// term α2 γ(0.5 / 2.25) = 2/9;
/// resources R = [1, 1] against τ = [1, 1]: α3 (1/1 + 1/1) = 2;
/// deadline f_δ = κ ρ / v̄ = 1 · 100 / 10 = 10 s, slowest δ = 50 m / 10 m/s = 5 s: −0.5;
/// collision at the default α5 = 0.1 (MODEL.md §3c), three members, three pairs: −0.3.
/// Total 0.4 + 2/9 + 2 − 0.5 − 0.3 = 1.8222….
#[test]
fn hand_checked_instance() {
    let out = solve(&hand_instance());
    let cs = coalitions(&out);
    assert_eq!(cs.len(), 1);
    let c = &cs[0];
    check_coalition(c);
    assert_eq!(
        (c["task"].as_u64(), c["leader"].as_u64()),
        (Some(1), Some(1))
    );
    assert_eq!(
        members(c),
        [1, 2, 3],
        "U4 carries nothing required and must not join"
    );
    let t = &c["terms"];
    assert!((f(&t["credit"]) - 0.4).abs() < 1e-9, "{t}");
    assert!((f(&t["snr"]) - 2.0 / 9.0).abs() < 1e-9, "{t}");
    assert!((f(&t["resources"]) - 2.0).abs() < 1e-9, "{t}");
    assert!((f(&t["deadline"]) + 0.5).abs() < 1e-9, "{t}");
    assert!((f(&t["collision"]) + 0.3).abs() < 1e-9, "{t}");
    assert!(
        (f(&c["value"]) - (0.4 + 2.0 / 9.0 + 2.0 - 0.5 - 0.3)).abs() < 1e-9,
        "{c}"
    );
    assert!((f(&c["snr"]) - 2.25).abs() < 1e-9, "{c}");
    // E.F. = mean of R/τ over the required types = (1 + 1) / 2.
    assert!((f(&c["efficiency_factor"]) - 1.0).abs() < 1e-9, "{c}");
    assert_eq!(c["covers"], true);
    assert_eq!(c["formed"], true);
    assert_eq!(c["alone"], false);
    assert_eq!(out["negotiation_rounds"], 1);
    assert_eq!(out["no_answers"], 0);
}

#[test]
fn drawn_channels_solve_deterministically() {
    let mut input = hand_instance();
    input.as_object_mut().unwrap().remove("channels");
    let text_in = input.to_string();
    let (a, _) = solve_text(&text_in);
    let (b, _) = solve_text(&text_in);
    assert!(a.status.success(), "{}", text(&a.stderr));
    assert_eq!(a.stdout, b.stdout, "two runs of the same problem differ");
    let out: Value = serde_json::from_slice(&a.stdout).unwrap();
    let c = &coalitions(&out)[0];
    check_coalition(c);
    assert!(!members(c).contains(&4), "U4 holds no required type: {c}");
    if c["formed"] == true {
        assert_eq!(c["covers"], true, "{c}");
    }
    // The seed is the channels' source: another seed draws another SNR.
    input["seed"] = json!(8);
    let other = solve(&input);
    assert_ne!(
        coalitions(&other)[0]["snr"],
        c["snr"],
        "seed 8 drew the same channels as seed 7"
    );
}

#[test]
fn every_method_name_works() {
    for method in [
        "merge-split",
        "merge-split-plus",
        "closest",
        "closest-prune",
        "exhaustive",
    ] {
        let mut input = hand_instance();
        input["method"] = json!(method);
        let out = solve(&input);
        let c = &coalitions(&out)[0];
        check_coalition(c);
        // {U1, U2, U3} is the only coalition that covers the task.
        assert_eq!(members(c), [1, 2, 3], "{method}");
    }
    // The method may be left out: merge-split.
    let mut input = hand_instance();
    input.as_object_mut().unwrap().remove("method");
    let (default, _) = solve_text(&input.to_string());
    let (named, _) = solve_text(&hand_instance().to_string());
    assert_eq!(default.stdout, named.stdout);
}

#[test]
fn exhaustive_is_at_least_every_other_method() {
    let value = |method: &str| {
        let out = solve(&larger_instance(method));
        let c = &coalitions(&out)[0];
        check_coalition(c);
        assert_eq!(c["formed"], true, "{method}: {c}");
        assert_eq!(c["covers"], true, "{method}: {c}");
        f(&c["value"])
    };
    let best = value("exhaustive");
    for method in [
        "merge-split",
        "merge-split-plus",
        "closest",
        "closest-prune",
    ] {
        let v = value(method);
        assert!(best >= v - 1e-9, "exhaustive {best} < {method} {v}");
    }
}

#[test]
fn unknown_method_is_rejected() {
    let mut input = hand_instance();
    input["method"] = json!("greedy");
    let err = reject(&input.to_string());
    assert!(
        err.contains("greedy") && err.contains("merge-split"),
        "{err}"
    );
}

#[test]
fn leader_that_covers_alone() {
    let mut input = hand_instance();
    input["uavs"][0]["resources"] = json!([1.0, 1.0, 0.0]);
    let out = solve(&input);
    let c = &coalitions(&out)[0];
    check_coalition(c);
    assert_eq!(members(c), [1]);
    assert_eq!(c["alone"], true);
    assert_eq!(c["formed"], true);
    assert_eq!(c["covers"], true);
    // No follower was asked: no negotiation round, and no credit term.
    assert_eq!(out["negotiation_rounds"], 0);
    assert_eq!(f(&c["terms"]["credit"]), 0.0);
}

/// Two leaders whose tasks each need 1 of `r1`, with 0.5 each; U3 (0.6, between them) is the
/// only follower that helps, so at most one of them gets it and the coalitions never overlap.
#[test]
fn competing_tasks_get_disjoint_coalitions() {
    let input = json!({
        "resources": [{"name": "r1"}, {"name": "r2"}],
        "game": {"snr_threshold": 0.5},
        "uavs": [
            {"id": 1, "position": [30, 0, 100], "resources": [0.5, 0]},
            {"id": 2, "position": [-30, 0, 100], "resources": [0.5, 0]},
            {"id": 3, "position": [0, 10, 100], "resources": [0.6, 0]},
            {"id": 4, "position": [0, -400, 100], "resources": [0, 1]}
        ],
        "tasks": [
            {"id": 1, "leader": 1, "position": [40, 0, 0], "requirement": [1, 0]},
            {"id": 2, "leader": 2, "position": [-40, 0, 0], "requirement": [1, 0]}
        ],
        "seed": 7
    });
    let out = solve(&input);
    let cs = coalitions(&out);
    assert_eq!(
        cs.iter()
            .map(|c| c["task"].as_u64().unwrap())
            .collect::<Vec<_>>(),
        [1, 2]
    );
    let mut seen = std::collections::BTreeSet::new();
    for c in cs {
        check_coalition(c);
        for m in members(c) {
            assert!(seen.insert(m), "UAV {m} is in two coalitions: {out}");
        }
        if c["formed"] == true {
            assert_eq!(c["covers"], true, "{c}");
        }
    }
    assert!(seen.contains(&3), "U3 joins one of them: {out}");
    // Both leaders asked U3; one got a No and had to form again.
    assert!(out["no_answers"].as_u64().unwrap() >= 1, "{out}");
    assert!(out["negotiation_rounds"].as_u64().unwrap() >= 2, "{out}");
}

#[test]
fn problem_from_stdin() {
    let out = with_stdin(&["solve", "-"], &hand_instance().to_string(), None);
    assert!(out.status.success());
    let (from_file, _) = solve_text(&hand_instance().to_string());
    assert_eq!(out.stdout, from_file.stdout);
}

#[test]
fn resources_of_the_wrong_length() {
    let mut input = hand_instance();
    input["uavs"][0]["resources"] = json!([1.0, 1.0]);
    let err = reject(&input.to_string());
    assert!(
        err.contains("uavs[0].resources") && err.contains("3 amounts"),
        "{err}"
    );
}

#[test]
fn unknown_leader() {
    let mut input = hand_instance();
    input["tasks"][0]["leader"] = json!(9);
    let err = reject(&input.to_string());
    assert!(
        err.contains("tasks[0].leader") && err.contains("a UAV in `uavs`"),
        "{err}"
    );
}

#[test]
fn negative_noise() {
    let mut input = hand_instance();
    input["uavs"][2]["noise"] = json!(-1.0);
    let err = reject(&input.to_string());
    assert!(
        err.contains("uavs[2].noise")
            && err.contains("[1e-30, 1e30]")
            && err.contains("at line 1 column"),
        "{err}"
    );
}

#[test]
fn unknown_key_is_located() {
    // Line 2; serde reports the column just past the key `"colour"`, the 71st character of
    // ` "uavs": [{"id": 1, "position": [0, 0, 100], "resources": [1], "colour": "red"}],`.
    let input = r#"{"resources": [{"name": "r1"}],
 "uavs": [{"id": 1, "position": [0, 0, 100], "resources": [1], "colour": "red"}],
 "tasks": [{"id": 1, "leader": 1, "position": [0, 0, 0], "requirement": [1]}]}"#;
    let err = reject(input);
    assert!(err.contains("unknown field `colour`"), "{err}");
    assert!(
        err.contains("`resources`"),
        "the message lists the known fields: {err}"
    );
    assert!(err.contains("at line 2 column 71"), "{err}");
}

#[test]
fn not_json_at_all() {
    // serde_json reads `t` as the start of `true` and stops at the `h`: line 1, column 2.
    let err = reject("this is not a formation problem\n");
    assert!(err.contains("line 1 column 2"), "{err}");
    let err = reject("<problem/>");
    assert!(err.contains("expected value at line 1 column 1"), "{err}");
    let err = reject("");
    assert!(err.contains("EOF"), "{err}");
}

#[test]
fn missing_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("no-such-problem.json");
    let out = covey(&["solve", path.to_str().unwrap()]);
    let err = text(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains(&path.display().to_string()) && err.contains("cannot read"),
        "{err}"
    );
    assert!(!Path::new(&path).exists());
}

/// `"comms"` settings are validated as a scenario's `[comms]` is: out-of-range values are bad
/// input naming the key, not a silently unformed coalition (a negative or zero reference
/// distance makes every drawn channel zero) or an internal error.
#[test]
fn comms_settings_out_of_range() {
    for (comms, key) in [
        (
            json!({"reference_distance_m": -100.0}),
            "comms.reference_distance_m",
        ),
        (
            json!({"reference_distance_m": 0.0}),
            "comms.reference_distance_m",
        ),
        (
            json!({"path_loss_exponent": -1.0}),
            "comms.path_loss_exponent",
        ),
        (
            json!({"solver": "socp", "tolerance": 0.0}),
            "comms.tolerance",
        ),
    ] {
        let mut input = hand_instance();
        input.as_object_mut().unwrap().remove("channels");
        input["comms"] = comms.clone();
        let (out, _) = solve_text(&input.to_string());
        let err = text(&out.stderr);
        assert_eq!(
            out.status.code(),
            Some(2),
            "{comms}: expected exit code 2 naming {key}, got {:?} with stderr {err:?}",
            out.status
        );
        assert!(err.contains(key), "{comms}: {err}");
    }
}

/// `exhaustive` over more bidders than it enumerates fails with a message that says so.
#[test]
fn exhaustive_with_too_many_bidders() {
    let mut input = hand_instance();
    input.as_object_mut().unwrap().remove("channels");
    input["method"] = json!("exhaustive");
    let uavs = input["uavs"].as_array_mut().unwrap();
    for id in 10..32 {
        uavs.push(
            json!({"id": id, "position": [id as f64, 0.0, 100.0], "resources": [0.1, 0.1, 0.0]}),
        );
    }
    let (out, _) = solve_text(&input.to_string());
    let err = text(&out.stderr);
    assert!(!out.status.success(), "{}", text(&out.stdout));
    assert!(out.stdout.is_empty());
    assert!(
        err.contains("24 bidders") && err.contains("at most 20"),
        "{err}"
    );
    assert_eq!(
        err.matches("at most 20").count(),
        1,
        "the message repeats itself: {err}"
    );
}

/// Trust evidence in the input (MODEL.md §7b): without probation, U2 having withheld everything
/// once (`s = 0, f = 1`: trust 1/3) is no bidder, and the output says who was filtered and why;
/// on probation (the default) it is a bidder planned at nothing, so nobody is filtered; an
/// untrusted leader hands the task to the most trusted bidder. With `trust = "off"` nobody is
/// filtered.
#[test]
fn trust_evidence_filters_bidders_and_hands_untrusted_leaders_over() {
    let mut input = hand_instance();
    input["uavs"][1]["trust"] = json!({"s": 0.0, "f": 1.0});
    let on_probation = solve(&input);
    assert!(
        on_probation["filtered"].as_array().unwrap().is_empty(),
        "{on_probation}"
    );
    input["game"]["trust_probation"] = json!(false);
    let out = solve(&input);
    let filtered = out["filtered"].as_array().expect("a filtered array");
    assert_eq!(filtered.len(), 1, "{out}");
    assert_eq!(filtered[0]["uav"], 2);
    assert_eq!(filtered[0]["reason"], "untrusted");
    assert!((f(&filtered[0]["trust"]) - 1.0 / 3.0).abs() < 1e-12);
    assert!(!members(&coalitions(&out)[0]).contains(&2));
    assert!((f(&out["trust"]["2"]) - 1.0 / 3.0).abs() < 1e-12);

    input["game"]["trust"] = json!("off");
    let off = solve(&input);
    assert!(off["filtered"].as_array().unwrap().is_empty());

    let mut input = hand_instance();
    input["uavs"][0]["trust"] = json!({"s": 0.0, "f": 2.0});
    input["uavs"][2]["trust"] = json!({"s": 1.0, "f": 0.0});
    let out = solve(&input);
    let h = &out["handovers"][0];
    assert_eq!(
        (h["from"].as_u64(), h["to"].as_u64()),
        (Some(1), Some(3)),
        "{out}"
    );
    let c = &coalitions(&out)[0];
    assert_eq!(c["leader"], 3);
    assert_eq!(c["handed_over_from"], 1);

    let mut bad = hand_instance();
    bad["uavs"][1]["trust"] = json!({"s": -1.0, "f": 0.0});
    let err = reject(&bad.to_string());
    assert!(err.contains("uavs[1].trust.s"), "{err}");
}
