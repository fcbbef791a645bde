//! covey's side of the comparison with the 2024 methods' reference code
//! (houhuawei23/swarm-uav-task-assignment; `scripts/compare-reference.sh`, docs/formation.md
//! "The ports against the reference code"): draws the baselines study's instances, writes each
//! as a test case in the reference's JSON format (with covey's leaders beside it), and runs
//! covey's ports and their ablations on them.
//!
//! Writes into `OUT`: `instance-NN.json` (one per instance), `covey.csv` (instance, method,
//! covered, tasks) and `eviction.csv` (per instance, how many members of the layered matching's
//! coalitions each eviction rule would evict in its first round). Prints one line per method.
//!
//! `cargo run --no-default-features --example compare_reference -- OUT [--seeds 20]
//! [--size 50x20] [--seed 1]`
//!
//! The instances are those of `covey study baselines --sizes 50x20 --seeds 20` (study seed 1):
//! instance `r` is drawn from `run_seed(1, r)`.

use covey::game::{
    baseline_instance, form_coalitions_by, Former, Instance, LayeredMatching, Method,
    NegotiationEvent, TaskContext,
};
use covey::model::{TaskId, UavId};
use covey::rng::{run_seed, stream, Purpose};
use serde_json::json;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::PathBuf;

/// The reference's coordinates are positive (its path cost divides by the map's extent from the
/// origin): covey's instances lie in [−500, 500]², so they are shifted by this much in x and y.
const SHIFT_M: f64 = 500.0;

fn main() {
    let mut args = std::env::args().skip(1);
    let (mut out, mut seeds, mut size, mut seed) = (None, 20usize, "50x20".to_string(), 1u64);
    while let Some(a) = args.next() {
        let mut value = |name: &str| {
            args.next()
                .unwrap_or_else(|| panic!("{name} needs a value"))
        };
        match a.as_str() {
            "--seeds" => seeds = value("--seeds").parse().expect("--seeds: a count"),
            "--size" => size = value("--size"),
            "--seed" => seed = value("--seed").parse().expect("--seed: a number"),
            _ if out.is_none() && !a.starts_with('-') => out = Some(PathBuf::from(a)),
            _ => panic!("unknown argument {a}; usage: compare_reference OUT [--seeds N] [--size UxT] [--seed S]"),
        }
    }
    let out = out.expect("usage: compare_reference OUT [--seeds N] [--size UxT] [--seed S]");
    std::fs::create_dir_all(&out).expect("create OUT");
    let (uavs, tasks): (usize, usize) = size
        .split_once('x')
        .and_then(|(u, t)| Some((u.parse().ok()?, t.parse().ok()?)))
        .expect("--size: UAVSxTASKS, e.g. 50x20");

    let methods: Vec<(&str, Former<'static>)> = vec![
        ("switch", Method::Switch.former()),
        ("matching", Method::Matching.former()),
        ("layered-matching", Former::Joint(&LayeredMatching)),
        ("merge-split-plus", Method::MergeSplitPlus.former()),
    ];
    let mut csv = String::from("instance,method,covered,tasks\n");
    let mut evict = String::from("instance,members,nonpositive_marginal,better_elsewhere\n");
    let mut totals: BTreeMap<&str, usize> = BTreeMap::new();
    let (mut all_tasks, mut all_members, mut all_old, mut all_new) = (0, 0, 0, 0);
    for r in 0..seeds {
        // As `BaselinesStudy::instance` draws run `r` of a one-size study.
        let run = run_seed(seed, r);
        let mut rng = stream(run, Purpose::TargetGenerator, &[uavs as u64, tasks as u64]);
        let inst = baseline_instance(&mut rng, uavs, tasks, run);
        std::fs::write(
            out.join(format!("instance-{r:02}.json")),
            serde_json::to_string_pretty(&reference_case(&inst)).expect("json"),
        )
        .expect("write instance");
        let p = inst.problem();
        for (name, former) in &methods {
            let f = form_coalitions_by(&p, *former).expect("formation");
            let covered = f.coalitions.iter().filter(|c| c.formed && c.covers).count();
            *totals.entry(name).or_default() += covered;
            writeln!(csv, "{r},{name},{covered},{}", inst.tasks.len()).unwrap();
        }
        all_tasks += inst.tasks.len();
        let (members, old, new) = eviction_counts(&inst);
        (all_members, all_old, all_new) = (all_members + members, all_old + old, all_new + new);
        writeln!(evict, "{r},{members},{old},{new}").unwrap();
    }
    std::fs::write(out.join("covey.csv"), csv).expect("write covey.csv");
    std::fs::write(out.join("eviction.csv"), evict).expect("write eviction.csv");
    for (name, _) in &methods {
        println!(
            "{name:<18} completion {:.4} ({} of {all_tasks})",
            totals[name] as f64 / all_tasks as f64,
            totals[name]
        );
    }
    println!(
        "layered matching's coalitions: {all_members} followers; the eviction rule `v(S) − v(S∖i) ≤ 0` \
         would evict {all_old}, the reference's `better elsewhere` rule {all_new}"
    );
}

/// The instance as a test case of the reference code (`test_cases/*.json`: `resources_num`,
/// `uavs`, `tasks`), its attributes that covey's instances lack set so that they drop out of its
/// utilities: every UAV worth 1 with mass and energy rates 1, every task without threat, a time
/// window no UAV misses and a unit execution time. `covey_leaders` (task id → UAV id) is covey's.
fn reference_case(inst: &Instance) -> serde_json::Value {
    let uavs: Vec<_> = inst
        .uavs
        .iter()
        .map(|u| {
            json!({
                "id": u.id.get(),
                "resources": u.resources,
                "position": [u.position.x + SHIFT_M, u.position.y + SHIFT_M, u.position.z],
                "value": 1.0,
                "max_speed": u.speed_mps,
                "mass": 1.0,
                "fly_energy_per_time": 1.0,
                "hover_energy_per_time": 1.0,
            })
        })
        .collect();
    let tasks: Vec<_> = inst
        .tasks
        .iter()
        .map(|t| {
            json!({
                "id": t.id.get(),
                "required_resources": t.requirement,
                "position": [t.position.x + SHIFT_M, t.position.y + SHIFT_M, t.position.z],
                "time_window": [0.0, 1.0e9],
                "threat": 0.0,
                "execution_time": 1.0,
            })
        })
        .collect();
    let leaders: BTreeMap<String, u32> = inst
        .tasks
        .iter()
        .map(|t| (t.id.get().to_string(), t.leader.get()))
        .collect();
    json!({
        "resources_num": inst.resources.len(),
        "uavs": uavs,
        "tasks": tasks,
        "covey_leaders": leaders,
    })
}

/// On the layered matching's partition of `inst` (the start both ports share): its followers,
/// how many the port's former rule would evict in its first round (`v(S) − v(S ∖ i) ≤ 0`, to the
/// partition's tolerance), and how many the reference's `check_stability` rule would (some other
/// task `q` it bid for gains more from it, `v(S_q ∪ i) − v(S_q)`, or no coalition, 0, does).
fn eviction_counts(inst: &Instance) -> (usize, usize, usize) {
    let p = inst.problem();
    let f = form_coalitions_by(&p, Former::Joint(&LayeredMatching)).expect("formation");
    let mut bidders: BTreeMap<TaskId, Vec<UavId>> = BTreeMap::new();
    let mut parts: BTreeMap<TaskId, Vec<UavId>> = BTreeMap::new();
    for e in &f.events {
        match e {
            NegotiationEvent::Proposal {
                task, bidders: b, ..
            } => {
                bidders.insert(*task, b.clone());
            }
            NegotiationEvent::Formation(s) => {
                parts.insert(s.task, s.members.clone());
            }
            _ => {}
        }
    }
    let ctxs: BTreeMap<TaskId, TaskContext<'_>> = inst
        .tasks
        .iter()
        .filter(|t| parts.contains_key(&t.id))
        .map(|t| {
            (
                t.id,
                TaskContext::new(&p, t, &bidders[&t.id]).expect("context"),
            )
        })
        .collect();
    let index = |k: TaskId, id: UavId| ctxs[&k].candidates.iter().position(|c| c.id == id);
    let value = |k: TaskId, ids: &[UavId]| -> f64 {
        let mut idx: Vec<usize> = ids.iter().map(|&id| index(k, id).unwrap()).collect();
        idx.sort_unstable();
        ctxs[&k].value(&idx).expect("value").total
    };
    let tol = |vs: &[f64]| 1e-9 * (1.0 + vs.iter().map(|v| v.abs()).sum::<f64>());
    let (mut members, mut old, mut new) = (0, 0, 0);
    for (&k, ms) in &parts {
        let v_p = value(k, ms);
        for &u in &ms[1..] {
            members += 1;
            let without: Vec<UavId> = ms.iter().copied().filter(|&m| m != u).collect();
            let here = v_p - value(k, &without);
            if here <= tol(&[v_p]) {
                old += 1;
            }
            let elsewhere = parts.iter().any(|(&q, qs)| {
                if q == k || index(q, u).is_none() {
                    return false;
                }
                let v_q = value(q, qs);
                let mut with = qs.clone();
                with.push(u);
                value(q, &with) - v_q - here > tol(&[v_p, v_q])
            });
            if -here > tol(&[v_p]) || elsewhere {
                new += 1;
            }
        }
    }
    (members, old, new)
}
