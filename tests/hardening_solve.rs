//! Issue 12, case 5: `solve` on a task that needs most of 1 000 bidders (each holding U(0, 0.1)
//! of five types) used to take 35 s, every candidate move re-evaluating the coalition from
//! scratch. Merge-and-split now values each move from running sums; this guards that the large
//! coalition it forms is still right: it covers the task, is feasible, its value is the
//! from-scratch value of its members bit for bit, no single merge or drop would gain more than
//! `ε_v` (the stopping rule), and `covey solve` gives the same coalition as the library (on 400
//! bidders, to keep the debug binary quick).
//! (Speed is the benchmark's business: `cargo bench --bench merge_split`, docs/performance.md.)

mod common;

use common::cli::{covey, text};
use covey::game::{
    bidders_for, crowd_instance, form_coalitions, merge_split, Accumulator, Instance, Method,
    TaskContext,
};
use covey::rng::{stream, Purpose};
use serde_json::{json, Value};
use std::collections::BTreeSet;

/// `bidders` bidders and their leader; the task needs 80 % of the fleet's expected amounts.
fn crowd(bidders: usize) -> Instance {
    let mut rng = stream(5, Purpose::TargetGenerator, &[bidders as u64 + 1]);
    crowd_instance(&mut rng, bidders + 1, 1, 0.8, 7)
}

#[test]
fn a_task_needing_most_of_1000_bidders_is_covered_with_the_from_scratch_value() {
    let inst = crowd(1_000);
    let p = inst.problem();
    let task = inst.task();
    let bidders = bidders_for(&p, task, &BTreeSet::new());
    assert_eq!(bidders.len(), 1_000);
    let ctx = TaskContext::new(&p, task, &bidders).unwrap();
    let formed = merge_split(&ctx, &[]).unwrap();
    let size = formed.members.len();
    assert!(
        size >= 700,
        "a task needing 80 % of everything takes most bidders, got {size}"
    );
    assert!(ctx.covers(&formed.members), "the coalition covers the task");
    assert!(formed.value.feasible, "{:?}", formed.value);
    assert_eq!(formed.value, ctx.value(&formed.members).unwrap());

    // Stopping rule: no bidder's joining and no member's leaving gains more than ε_v.
    let eps = ctx.game().value_epsilon;
    let mut acc = Accumulator::of(&ctx, &formed.members);
    for u in (1..ctx.len()).filter(|u| !formed.members.contains(u)) {
        let v = acc.value_with(&ctx, u).unwrap();
        assert!(v.total <= formed.value.total + eps, "merging {u} gains");
    }
    for &d in formed.members.iter().skip(1) {
        let v = acc.value_without(&ctx, &[d]).unwrap();
        assert!(v.total <= formed.value.total + eps, "dropping {d} gains");
    }
}

/// The same instance as `covey solve` input.
fn as_json(inst: &Instance) -> Value {
    let uavs: Vec<Value> = inst
        .uavs
        .iter()
        .map(|u| {
            json!({"id": u.id, "position": u.position.to_array(), "speed_mps": u.speed_mps,
                   "resources": u.resources, "credit": u.credit, "power_max_w": u.power_max_w,
                   "noise": u.noise})
        })
        .collect();
    let tasks: Vec<Value> = inst
        .tasks
        .iter()
        .map(|t| json!({"id": t.id, "leader": t.leader, "position": t.position.to_array(), "requirement": t.requirement}))
        .collect();
    json!({
        "resources": inst.resources.iter().map(|r| json!({"name": r.name})).collect::<Vec<_>>(),
        "game": {"kappa": inst.game.kappa, "snr_threshold": inst.game.snr_threshold,
                 "alpha5": inst.game.alpha5},
        "field": {"radius_m": 500.0},
        "uavs": uavs,
        "tasks": tasks,
        "method": "merge-split",
        "seed": inst.channels.seed
    })
}

#[test]
fn covey_solve_forms_the_library_coalition() {
    // 400 bidders keep the debug binary's run short; the library test above takes 1 000.
    let inst = crowd(400);
    let file = tempfile::Builder::new().suffix(".json").tempfile().unwrap();
    std::fs::write(file.path(), as_json(&inst).to_string()).unwrap();
    let out = covey(&["solve", &file.path().display().to_string()]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    let c = &v["coalitions"][0];
    let members: Vec<u64> = c["members"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m.as_u64().unwrap())
        .collect();
    let lib = form_coalitions(&inst.problem(), Method::MergeSplit).unwrap();
    let expected: Vec<u64> = lib.coalitions[0]
        .members
        .iter()
        .map(|&m| u64::from(m))
        .collect();
    assert_eq!(members, expected);
    assert!(members.len() >= 280, "{} members", members.len());
    assert_eq!(c["covers"], true, "{c}");
    assert_eq!(c["formed"], true, "{c}");
}
