//! The default method finds a feasible coalition whenever the bidders hold one (MODEL.md §4,
//! docs/readings.md): a scenario that names no method forms with `merge-split-plus`, which
//! crosses merge-and-split's `−L` plateau; on instances where the bidders can cover the task
//! only together with several of them (two or more types short, one about four UAVs' worth),
//! merge-and-split as printed stops on the plateau while the default covers every one the
//! exhaustive optimum covers. The paper scenario states the paper's method and `α5 = 0`, so
//! its figures do not move.

use covey::game::{
    exhaustive, merge_split, merge_split_plus, random_instance, GameSettings, InstanceTask, Method,
    TaskContext,
};
use covey::rng::{stream, Purpose};

#[test]
fn a_scenario_that_names_no_method_forms_with_merge_split_plus() {
    assert_eq!(GameSettings::default().method, Method::MergeSplitPlus);
    let paper = covey::scenario::resolve("paper").unwrap();
    assert_eq!(paper.game().method, Method::MergeSplit);
    assert_eq!(paper.game().alpha5, 0.0);
    // The game as a scenario without [game] gets it.
    let mine = covey::scenario::parse(
        "[scenario]\nname = \"m\"\n[[resource]]\nname = \"fuel\"\n[[uav]]\ncount = 3\n\
         resources = [0.5]\n[[target]]\nid = 1\nrequirement = [1.0]\n",
        "mine.toml",
    )
    .unwrap();
    assert_eq!(mine.game().method, Method::MergeSplitPlus);
    assert!(mine.game().alpha5 > 0.0);
}

#[test]
fn the_default_covers_wherever_the_optimum_does_and_merge_split_does_not_always() {
    let (mut feasible, mut plateau) = (0, 0);
    for seed in 0..120u64 {
        let n = 6 + (seed % 7) as usize;
        let mut rng = stream(seed, Purpose::TargetGenerator, &[n as u64, 42]);
        let mut inst = random_instance(&mut rng, n + 1, 400.0, InstanceTask::Drawn, seed);
        inst.game = GameSettings {
            kappa: 2.5,
            snr_threshold: 0.05,
            ..GameSettings::default()
        };
        // Two or three types needed, each about four UAVs' worth of it (bidders hold [0, 1)).
        let types = 2 + (seed % 2) as usize;
        for (j, r) in inst.tasks[0].requirement.iter_mut().enumerate() {
            *r = if j < types {
                1.2 + 0.6 * (j as f64)
            } else {
                0.0
            };
        }
        let p = inst.problem();
        let ctx = TaskContext::new(&p, inst.task(), &inst.bidders()).unwrap();
        let ex = exhaustive(&ctx, &[]).unwrap();
        if !ex.value.feasible {
            continue;
        }
        feasible += 1;
        let plus = merge_split_plus(&ctx, &[]).unwrap();
        assert!(
            plus.value.feasible,
            "seed {seed}: the optimum {:?} is feasible (v = {}), the default found {:?} (v = {})",
            ex.members, ex.value.total, plus.members, plus.value.total
        );
        if !merge_split(&ctx, &[]).unwrap().value.feasible {
            plateau += 1;
        }
    }
    assert!(feasible >= 30, "{feasible} feasible instances");
    assert!(
        plateau > 0,
        "merge-and-split as printed stops on the plateau somewhere ({plateau} of {feasible})"
    );
}
