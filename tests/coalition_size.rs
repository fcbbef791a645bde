//! Coalitions sized to their task (MODEL.md §3c): a 200-UAV fleet whose targets need fuel 3–6,
//! payload 2–4 and a camera, flown with every game setting at its default. At least 85 % of
//! the targets are completed, every one missed is infeasible on resources (short of a type
//! with the fleet free) and none for "the method found none"; no executed coalition holds more
//! than half of the fleet; and from the same bids the default's coalition is never more than
//! twice the size of `closest-prune`'s (which stops adding once the task is covered). The
//! default is wrapped in an allocator of the test's own that also runs `closest-prune` on every
//! context the mission hands it.

use covey::game::{
    closest_prune, merge_split_plus, Allocator, CustomAllocator, CustomMethod, Formed, GameError,
    TaskContext,
};
use covey::mission::{EventLog, Mission, Outcome, RunOptions};
use covey::scenario::{self, Scenario};
use std::sync::{Arc, Mutex};

/// 200 UAVs (fuel, payload, a camera on half of them) and twelve targets over the first five
/// minutes, written as a user would from the README.
fn fleet_of_200() -> Scenario {
    let mut toml = String::from(
        r#"
[scenario]
name = "two hundred"
seed = 3

[field]
radius_m = 900.0

[[resource]]
name = "fuel"
[[resource]]
name = "payload"
[[resource]]
name = "camera"
consumable = false

[[uav]]
count = 100
resources = [[0.3, 1.0], [0.2, 0.8], 1.0]

[[uav]]
count = 100
speed_mps = [8.0, 12.0]
resources = [[0.3, 1.0], [0.2, 0.8], 0.0]
"#,
    );
    for k in 0..12 {
        toml.push_str(&format!(
            "\n[[target]]\nid = {}\ntime_s = {}\nrequirement = [[3.0, 6.0], [2.0, 4.0], 1.0]\n",
            k + 1,
            25 * k
        ));
    }
    scenario::parse(&toml, "two-hundred.toml").unwrap_or_else(|e| panic!("{e}"))
}

/// The default method, which also notes the size of `closest-prune`'s coalition from the same
/// bids beside its own.
struct Noting(Arc<Mutex<Vec<(usize, usize, bool)>>>);

impl Allocator for Noting {
    fn allocate(&self, ctx: &TaskContext<'_>, fixed: &[usize]) -> Result<Formed, GameError> {
        let ours = merge_split_plus(ctx, fixed)?;
        let theirs = closest_prune(ctx, fixed)?;
        self.0.lock().unwrap().push((
            ours.members.len(),
            theirs.members.len(),
            ours.value.feasible && ctx.covers(&theirs.members),
        ));
        Ok(ours)
    }
}

#[test]
fn a_fleet_of_200_forms_coalitions_the_size_of_its_tasks() {
    let s = fleet_of_200();
    assert_eq!(s.game().method, covey::game::Method::MergeSplitPlus);
    let sizes = Arc::new(Mutex::new(Vec::new()));
    let method = CustomMethod {
        name: "merge-split-plus".to_string(),
        allocator: CustomAllocator::Each(Arc::new(Noting(sizes.clone()))),
    };
    let mut m = Mission::new(&s, RunOptions::default(), EventLog::discard()).with_method(method);
    m.run(Some(900.0), |_| {}).unwrap();
    let outcomes = m.target_outcomes();
    let done = outcomes
        .iter()
        .filter(|t| t.outcome == Outcome::Completed)
        .count();
    for t in &outcomes {
        if t.outcome == Outcome::Completed {
            continue;
        }
        let reason = t.reason.as_deref().unwrap_or("");
        assert!(
            t.outcome == Outcome::Infeasible && reason.contains("resources:"),
            "target {} missed for another reason than resources: {:?} {reason}",
            t.id,
            t.outcome
        );
        assert!(!reason.contains("the method found none"), "{reason}");
    }
    assert!(
        done * 100 >= outcomes.len() * 85,
        "{done} of {} completed: {outcomes:?}",
        outcomes.len()
    );
    for r in m.records() {
        assert!(
            2 * r.members.len() <= s.fleet().len(),
            "task {} executed with {} of {} UAVs",
            r.task,
            r.members.len(),
            s.fleet().len()
        );
    }
    let sizes = sizes.lock().unwrap();
    let compared: Vec<_> = sizes.iter().filter(|s| s.2).collect();
    assert!(
        compared.len() >= 10,
        "{} formations compared",
        compared.len()
    );
    for &&(ours, theirs, _) in &compared {
        assert!(
            ours <= 2 * theirs,
            "the default took {ours} where closest-prune took {theirs}: {sizes:?}"
        );
    }
}
