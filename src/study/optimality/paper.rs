//! The optimality study's paper-scenario runs: `scenarios/paper.toml` with trust off (every UAV
//! bids in every round, so the comparison is of the formation alone, not of trust histories), one
//! run per seed, each method over the same rounds. Each method keeps its own credits, so from
//! round 2 on the instances differ a little between methods; a task is paired with
//! `exhaustive`'s by (round, task id).

use super::{OptimalityRecord, OptimalityTiming, PaperPoint, PaperRecord, METHODS};
use crate::game::{Method, TrustMode};
use crate::model::TaskId;
use crate::study::StudyError;
use std::collections::BTreeSet;
use std::time::Instant;

/// Run `index` of the study: the paper scenario at `seed`, `rounds` rounds, every method.
pub(super) fn run(
    index: usize,
    seed: u64,
    rounds: u32,
) -> Result<(OptimalityRecord, Option<OptimalityTiming>), StudyError> {
    let s = crate::scenario::resolve("paper")
        .and_then(|s| {
            s.edited(|f| {
                f.scenario.seed = seed;
                f.game.trust = TrustMode::Off;
            })
        })
        .map_err(StudyError::run(index))?;
    let mut results = Vec::with_capacity(METHODS.len());
    let mut time_us = Vec::with_capacity(METHODS.len());
    for m in METHODS {
        let t0 = Instant::now();
        let r = crate::rounds::run(&s, rounds, &[m]).map_err(StudyError::run(index))?;
        time_us.push(t0.elapsed().as_secs_f64() * 1e6);
        results.push((m, r));
    }
    let covered = |m: Method| -> BTreeSet<(u32, TaskId)> {
        results
            .iter()
            .filter(|(mm, _)| *mm == m)
            .flat_map(|(_, r)| r.coalitions.iter())
            .filter(|c| c.coalition.covers)
            .map(|c| (c.round, c.coalition.task))
            .collect()
    };
    let by_exhaustive = covered(Method::Exhaustive);
    let methods = results
        .iter()
        .map(|(m, r)| {
            let mine = covered(*m);
            PaperPoint {
                method: m.name().into(),
                tasks: r.coalitions.len(),
                covered: mine.len(),
                exhaustive_covered: by_exhaustive.len(),
                covered_where_exhaustive_covers: by_exhaustive.intersection(&mine).count(),
                formed: r.formed(*m).count(),
                mean_efficiency_factor: r.mean_efficiency_factor(*m),
            }
        })
        .collect();
    Ok((
        OptimalityRecord::Paper(PaperRecord { seed, methods }),
        Some(OptimalityTiming { time_us }),
    ))
}
