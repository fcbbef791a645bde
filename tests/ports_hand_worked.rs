//! The two 2024 ports on a partition worked by hand: the layered max-weight matching they share
//! ([`LayeredMatching`]) leaves a follower where it adds little and a task short, and then
//! `switch`'s single move (IROS 2024) and `matching`'s stability eviction (Sci. China 2024, the
//! reference code's `check_stability`: evict a member that would add more to another task) each
//! reach the partition that covers both tasks. It guards the published rules as ported
//! (docs/formation.md, "`switch` and `matching`"), in particular that `matching` evicts a member
//! whose marginal value is positive but smaller than what it adds elsewhere, which the former
//! rule (`v(S) − v(S ∖ i) ≤ 0`) did not.

use covey::game::{
    baseline_instance, form_coalitions, form_coalitions_by, Formation, Former, Instance,
    LayeredMatching, Method, NegotiationEvent,
};
use covey::model::{TaskId, UavId};
use covey::rng::{stream, Purpose};
use glam::DVec3;
use std::collections::BTreeMap;

/// Two tasks at (5, 5, 0), led by U1 and U2, who hold nothing; four followers. Types 1 and 2 of
/// the baseline instance's three (type 3 is required by neither task):
///
/// | UAV | type 1 | type 2 | credit | `α1 C` |
/// |---|---:|---:|---:|---:|
/// | U3 (A) | 1.0 | 0 | 0.05 | 0.010 |
/// | U4 (B) | 1.0 | 0 | 0.10 | 0.020 |
/// | U5 (D) | 1.2 | 0 | 0.02 | 0.004 |
/// | U6 (E) | 0.5 | 0.5 | 0.90 | 0.180 |
///
/// Task 1 needs 2.0 of type 1; task 2 needs 1.0 of type 1 and 0.4 of type 2. `κ = 10⁶` and
/// `SNR_thr = 10⁻⁹` make the deadline and relay terms smaller than 10⁻⁶, so to that precision
/// `v(S) = 0.2 Σ_followers C_i + Σ_{j required} γ_{−L}(τ_j / R_j)` with `L = 1000` (MODEL.md §3,
/// `α5 = 0`); every comparison below is decided by at least 0.002.
fn hand_instance() -> Instance {
    let mut rng = stream(3, Purpose::TargetGenerator, &[6, 2]);
    let mut inst = baseline_instance(&mut rng, 6, 2, 3);
    let followers = [
        ([0.0, 0.0, 0.0], 0.0),
        ([0.0, 0.0, 0.0], 0.0),
        ([1.0, 0.0, 0.0], 0.05),
        ([1.0, 0.0, 0.0], 0.10),
        ([1.2, 0.0, 0.0], 0.02),
        ([0.5, 0.5, 0.0], 0.90),
    ];
    for (u, (r, c)) in inst.uavs.iter_mut().zip(followers) {
        u.resources = r.to_vec();
        u.credit = c;
        u.position = DVec3::new(0.0, 10.0 * u.id.get() as f64, 60.0);
    }
    inst.tasks[0].leader = UavId(1);
    inst.tasks[1].leader = UavId(2);
    inst.tasks[0].requirement = vec![2.0, 0.0, 0.0];
    inst.tasks[1].requirement = vec![1.0, 0.4, 0.0];
    for t in &mut inst.tasks {
        t.position = DVec3::new(5.0, 5.0, 0.0);
    }
    inst.game.kappa = 1e6;
    inst.game.snr_threshold = 1e-9;
    inst
}

/// The partition a joint method chose (its formation steps, infeasible coalitions included), and
/// the tasks it covered.
fn partition(f: &Formation) -> (BTreeMap<TaskId, Vec<UavId>>, Vec<TaskId>) {
    let parts = f
        .events
        .iter()
        .filter_map(|e| match e {
            NegotiationEvent::Formation(s) => Some((s.task, s.members.clone())),
            _ => None,
        })
        .collect();
    let covered = f
        .coalitions
        .iter()
        .filter(|c| c.formed && c.covers)
        .map(|c| c.task)
        .collect();
    (parts, covered)
}

fn ids(v: &[u32]) -> Vec<UavId> {
    v.iter().copied().map(UavId).collect()
}

/// The layered matching alone. Leaders alone: `v(T1) = −1000`, `v(T2) = −2000`.
///
/// Layer 1, gains `v(S ∪ i) − v(S)`: into T1 (still short of 2.0) only the credit, A 0.010,
/// B 0.020, D 0.004, E 0.180; into T2 type 1 reaches 1.0 (A, B: +1000 + 1 + credit, so A
/// 1001.010, B 1001.020; D: 1/1.2, 1000.837) or E covers type 2 (+1000 + 0.4/0.5 + 0.180 =
/// 1000.980). Best assignment: B → T2 and E → T1 (1001.200; A → T2 with E → T1 gives 1001.190,
/// E → T2 with B → T1 1001.000).
///
/// Layer 2, free A and D: T1 at 0.5 gains only credit (A 0.010, D 0.004); T2 has type 1 at 1.0,
/// so more only over-spends (A: 1/2 − 1 + 0.010 < 0). A → T1.
///
/// Layer 3, free D: T1 reaches 0.5 + 1.0 + 1.2 = 2.7 ≥ 2 (+1000 + 2/2.7 + 0.004). D → T1. No
/// follower is left. T1 = {U1, A, D, E} covers; T2 = {U2, B} is short of type 2.
#[test]
fn the_layered_matching_leaves_task_2_short() {
    let inst = hand_instance();
    let f = form_coalitions_by(&inst.problem(), Former::Joint(&LayeredMatching)).unwrap();
    let (parts, covered) = partition(&f);
    assert_eq!(parts[&TaskId(1)], ids(&[1, 3, 5, 6]));
    assert_eq!(parts[&TaskId(2)], ids(&[2, 4]));
    assert_eq!(covered, vec![TaskId(1)]);
}

/// `switch` from the layered matching, followers visited by id. U3 (A), U4 (B) and U5 (D) are
/// each needed where they are (leaving makes their task short: −1000 or worse). U6 (E) leaving
/// T1 keeps it covered at 2.2: `−0.180 + 2/2.2 − 2/2.7 = −0.0116`; joining T2 covers it:
/// `v(T2 ∪ E) = 0.020 + 0.180 + 1/1.5 + 0.4/0.5 = 1.667` against `−998.980`, +1000.647. The
/// move gains +1000.635: E → T2. The next sweep finds no move (each follower's leaving makes its
/// task short), so `switch` ends at T1 = {U1, A, D} (2.2), T2 = {U2, B, E}: both covered.
#[test]
fn switch_moves_e_to_task_2() {
    let inst = hand_instance();
    let f = form_coalitions(&inst.problem(), Method::Switch).unwrap();
    let (parts, covered) = partition(&f);
    assert_eq!(parts[&TaskId(1)], ids(&[1, 3, 5]));
    assert_eq!(parts[&TaskId(2)], ids(&[2, 4, 6]));
    assert_eq!(covered, vec![TaskId(1), TaskId(2)]);
}

/// `matching` from the layered matching. Eviction, T1's members by id: A and D are needed there
/// (marginal value ≈ 1000) and add nothing to T2 (type 1 over-spent, type 2 still short). E's
/// marginal value in T1 is `v(T1) − v(T1 ∖ E) = (0.194 + 2/2.7) − (0.014 + 2/2.2) = +0.0116`:
/// positive, so the former rule (evict when ≤ 0) kept it, but it would add +1000.647 to T2, so
/// the published rule evicts it and bars (T1, E). T2's B is needed there. The matching runs again
/// over the one free follower: E → T2 (+1000.647). The next eviction round evicts nobody (each
/// member's leaving makes its task short). `matching` ends where `switch` does: T1 = {U1, A, D},
/// T2 = {U2, B, E}, both covered.
#[test]
fn matching_evicts_e_and_rematches_it_to_task_2() {
    let inst = hand_instance();
    let f = form_coalitions(&inst.problem(), Method::Matching).unwrap();
    let (parts, covered) = partition(&f);
    assert_eq!(parts[&TaskId(1)], ids(&[1, 3, 5]));
    assert_eq!(parts[&TaskId(2)], ids(&[2, 4, 6]));
    assert_eq!(covered, vec![TaskId(1), TaskId(2)]);
}

/// The terms the comments above rely on, from covey's value itself: E's marginal value in T1
/// is positive and small, and the deadline and relay terms are below 10⁻⁶.
#[test]
fn the_hand_worked_values_hold() {
    let inst = hand_instance();
    let p = inst.problem();
    let t1 = &inst.tasks[0];
    let ctx = covey::game::TaskContext::new(&p, t1, &ids(&[3, 4, 5, 6])).unwrap();
    let at = |id: u32| {
        ctx.candidates
            .iter()
            .position(|c| c.id == UavId(id))
            .unwrap()
    };
    let v = |m: &[u32]| {
        let mut idx: Vec<usize> = std::iter::once(0).chain(m.iter().map(|&u| at(u))).collect();
        idx.sort_unstable();
        ctx.value(&idx).unwrap()
    };
    let with_e = v(&[3, 5, 6]);
    let without_e = v(&[3, 5]);
    assert!(
        (with_e.total - (0.194 + 2.0 / 2.7)).abs() < 1e-6,
        "{}",
        with_e.total
    );
    assert!((without_e.total - (0.014 + 2.0 / 2.2)).abs() < 1e-6);
    let marginal = with_e.total - without_e.total;
    assert!(marginal > 0.01 && marginal < 0.013, "{marginal}");
    assert!(with_e.terms.deadline.abs() < 1e-6 && with_e.terms.snr.abs() < 1e-6);
}
