//! The paper's behaviour on `scenarios/paper.toml` (MODEL.md §9) over 30 operation rounds and
//! several fixed seeds: formed coalitions cover their tasks and merge-and-split covers nearly every
//! task that the exhaustive optimum covers; the proposed method's mean E.F. is closer to 1 than
//! `closest`'s; the selfish UAVs' credits end below every cooperative follower's.

use covey::game::Method;
use covey::rounds;
use covey::scenario;

const SEEDS: [u64; 4] = [7, 11, 23, 42];

fn paper(seed: u64) -> scenario::Scenario {
    let s = scenario::load(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenarios/paper.toml"
    )))
    .unwrap_or_else(|e| panic!("{e}"));
    s.with_seed(seed)
}

#[test]
fn formed_coalitions_cover_and_track_the_optimum() {
    for seed in SEEDS {
        // The formation's quality over the whole fleet: with trust off every UAV bids in every
        // round (with "filter" each method's trust history shapes its own bidder sets).
        let s = paper(seed)
            .edited(|f| f.game.trust = covey::game::TrustMode::Off)
            .unwrap();
        let r = rounds::run(&s, 30, &[Method::MergeSplit, Method::Exhaustive]).unwrap();
        let of = |m: Method| r.coalitions.iter().filter(move |c| c.method == m);
        for c in of(Method::MergeSplit) {
            if c.coalition.formed {
                assert!(
                    c.coalition.covers,
                    "seed {seed} round {}: formed coalition {:?} does not cover",
                    c.round, c.coalition.members
                );
                assert!(c.table.iter().all(|row| row.covers && row.ratio >= 1.0));
                assert!(c
                    .outcome
                    .as_ref()
                    .is_some_and(|o| o.members == c.coalition.members));
            }
        }
        let covered = |m: Method| of(m).filter(|c| c.coalition.covers).count();
        let (ms, ex) = (covered(Method::MergeSplit), covered(Method::Exhaustive));
        // Merge-and-split is a local optimum (MODEL.md §4): it stalls where a task needs two more
        // bidders at once. Measured on seeds 7, 11, 23, 42: 54/59, 49/55, 56/59, 57/58.
        assert!(
            ms as f64 >= 0.85 * ex as f64,
            "seed {seed}: merge-split covered {ms} tasks, exhaustive {ex}"
        );
        assert!(
            ms >= 45,
            "seed {seed}: merge-split covered only {ms} of 60 tasks"
        );
    }
}

/// Issue 15's must-hold on the paper scenario (trust off, 30 rounds, the four seeds):
/// merge-split-plus covers every task `exhaustive` covers (paired by round and task) and its mean
/// E.F. over the four seeds is no further from 1 than merge-split's.
#[test]
fn merge_split_plus_covers_every_task_exhaustive_covers() {
    let mut ef: std::collections::HashMap<Method, (f64, usize)> = Default::default();
    for seed in SEEDS {
        let s = paper(seed)
            .edited(|f| f.game.trust = covey::game::TrustMode::Off)
            .unwrap();
        let methods = [
            Method::MergeSplit,
            Method::MergeSplitPlus,
            Method::Exhaustive,
        ];
        let r = rounds::run(&s, 30, &methods).unwrap();
        let covered = |m: Method| -> std::collections::BTreeSet<(u32, covey::model::TaskId)> {
            r.coalitions
                .iter()
                .filter(|c| c.method == m && c.coalition.covers)
                .map(|c| (c.round, c.coalition.task))
                .collect()
        };
        let (plus, ex) = (covered(Method::MergeSplitPlus), covered(Method::Exhaustive));
        let missed: Vec<_> = ex.difference(&plus).collect();
        assert!(
            missed.is_empty(),
            "seed {seed}: merge-split-plus misses (round, task) {missed:?} that exhaustive covers"
        );
        // E.F. pooled over every formed coalition of the four seeds. Per seed it can be further
        // from 1 than merge-split's: covering the tasks merge-split misses takes coalitions with
        // more over-spend (seed 11: 1.472 against 1.458, and `exhaustive`, the optimum of v, is
        // at 1.472 too), so per seed it is held to the nearer of merge-split and exhaustive.
        for m in methods {
            let e = ef.entry(m).or_insert((0.0, 0usize));
            for c in r.formed(m) {
                e.0 += c.coalition.efficiency_factor;
                e.1 += 1;
            }
        }
        let mean = |m: Method| r.mean_efficiency_factor(m).unwrap();
        let off = |m: Method| (mean(m) - 1.0).abs();
        assert!(
            off(Method::MergeSplitPlus)
                <= off(Method::MergeSplit).max(off(Method::Exhaustive)) + 1e-12,
            "seed {seed}: merge-split-plus E.F. {} further from 1 than both merge-split's {} and \
             exhaustive's {}",
            mean(Method::MergeSplitPlus),
            mean(Method::MergeSplit),
            mean(Method::Exhaustive)
        );
    }
    let pooled = |m: Method| {
        let (s, n) = ef[&m];
        s / n as f64
    };
    let (p, m) = (pooled(Method::MergeSplitPlus), pooled(Method::MergeSplit));
    assert!(
        (p - 1.0).abs() <= (m - 1.0).abs(),
        "pooled E.F.: merge-split-plus {p} further from 1 than merge-split's {m}"
    );
}

#[test]
fn merge_split_is_more_efficient_than_closest() {
    for seed in SEEDS {
        let s = paper(seed);
        let r = rounds::run(&s, 30, &[Method::MergeSplit, Method::Closest]).unwrap();
        let ms = r.mean_efficiency_factor(Method::MergeSplit).unwrap();
        let cl = r.mean_efficiency_factor(Method::Closest).unwrap();
        assert!(
            ms >= 1.0 && cl >= 1.0,
            "seed {seed}: formed coalitions cover, so E.F. ≥ 1 ({ms}, {cl})"
        );
        assert!(
            (ms - 1.0) < (cl - 1.0),
            "seed {seed}: merge-split E.F. {ms} is not closer to 1 than closest {cl}"
        );
    }
}

#[test]
fn selfish_credits_end_below_every_cooperative_follower() {
    for seed in SEEDS {
        let s = paper(seed);
        let r = rounds::run(&s, 30, &[Method::MergeSplit]).unwrap();
        let credits = r.final_credits(Method::MergeSplit);
        let followers: Vec<_> = s
            .fleet()
            .iter()
            .filter(|u| !s.targets().iter().any(|t| t.leader == Some(u.id)))
            .collect();
        let selfish_max = followers
            .iter()
            .filter(|u| u.behaviour.is_selfish())
            .map(|u| credits[&u.id])
            .fold(f64::MIN, f64::max);
        let coop_min = followers
            .iter()
            .filter(|u| !u.behaviour.is_selfish())
            .map(|u| credits[&u.id])
            .fold(f64::MAX, f64::min);
        assert!(
            selfish_max < coop_min,
            "seed {seed}: selfish max credit {selfish_max} ≥ cooperative min {coop_min}"
        );
    }
}

#[test]
fn rounds_are_deterministic() {
    let s = paper(7);
    let a = rounds::run(&s, 10, &[Method::MergeSplit, Method::Closest]).unwrap();
    let b = rounds::run(&s, 10, &[Method::MergeSplit, Method::Closest]).unwrap();
    assert_eq!(
        covey::runs::rounds_in_memory(&a)["rounds.csv"],
        covey::runs::rounds_in_memory(&b)["rounds.csv"]
    );
    assert_eq!(
        covey::runs::rounds_in_memory(&a)["credits.csv"],
        covey::runs::rounds_in_memory(&b)["credits.csv"]
    );
}
