//! One run measured as `covey study sweep` measures it: the figures of a physics mission or of
//! operation rounds under any method, yours included. The CLI's sweep (`study::sweep`) and
//! Python's `covey.sweep` both call [`measure`], so the two report the same metrics by the same
//! definitions.

use crate::game::{FormBy, GameError};
use crate::mission::{EventLog, Mission, MissionError, RunOptions};
use crate::scenario::{Overrides, Scenario};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

crate::names::closed_set! {
    /// What one run plays.
    #[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
    pub enum SweepMode {
        /// The physics mission (`covey run`), to `mission.duration_s` or until every target is
        /// done.
        #[default]
        Mission = "mission",
        /// Operation rounds without physics (`covey rounds`).
        Rounds = "rounds",
        /// The physics mission with what its negotiation cost on the network beside
        /// (`covey study network`, MODEL.md §8c).
        Network = "network",
    }
}

/// The mission's metrics.
const MISSION_METRICS: [&str; 8] = [
    "sim_time_s",
    "tasks_completed",
    "tasks_failed",
    "targets_detected",
    "mean_efficiency_factor",
    "collisions",
    "near_misses",
    "uavs_disabled",
];

/// What network mode adds to them, in output order ([`network_metrics`] fills them).
const RADIO_METRICS: [&str; 5] = [
    "completion_rate",
    "negotiation_latency_s",
    "frames_per_task",
    "delivery_ratio",
    "channel_busy_share",
];

/// [`MISSION_METRICS`], then [`RADIO_METRICS`].
const NETWORK_METRICS: [&str; 13] = {
    let mut all = [""; 13];
    let mut i = 0;
    while i < all.len() {
        all[i] = if i < MISSION_METRICS.len() {
            MISSION_METRICS[i]
        } else {
            RADIO_METRICS[i - MISSION_METRICS.len()]
        };
        i += 1;
    }
    all
};

/// The metrics, of any mode, that count something: whole numbers, which Python's `covey.sweep`
/// hands back as integers (every metric crosses as an `f64`).
const COUNT_METRICS: [&str; 8] = [
    "tasks",
    "coalitions_formed",
    "tasks_completed",
    "tasks_failed",
    "targets_detected",
    "collisions",
    "near_misses",
    "uavs_disabled",
];

/// Whether `metric` counts something (a whole number) rather than measuring it.
pub fn is_count(metric: &str) -> bool {
    COUNT_METRICS.contains(&metric)
}

impl SweepMode {
    /// The per-run figures this mode produces, in output order.
    pub fn metrics(self) -> &'static [&'static str] {
        match self {
            SweepMode::Mission => &MISSION_METRICS,
            SweepMode::Network => &NETWORK_METRICS,
            SweepMode::Rounds => &[
                "tasks",
                "coalitions_formed",
                "tasks_completed",
                "completion_rate",
                "mean_efficiency_factor",
                "mean_coalition_size",
            ],
        }
    }
}

/// The outcome of one run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "status", rename_all = "snake_case", deny_unknown_fields)]
pub enum Outcome {
    /// The run finished; every metric of the mode (`None`: undefined, e.g. no E.F. without a
    /// completed task).
    Ok {
        /// By metric name.
        metrics: BTreeMap<String, Option<f64>>,
        /// Tasks executed (completed or short); 0 is reported as "never executed".
        executed: u32,
        /// Mission mode: targets that never appeared because they appear at or after
        /// `mission.duration_s`, where the run ended (written only when some did, so a run
        /// that lost none has the bytes it always had).
        #[serde(default, skip_serializing_if = "is_zero")]
        never_appeared: u32,
    },
    /// The point's scenario did not validate, or the run failed.
    Failed {
        /// Why.
        reason: String,
    },
}

fn is_zero(n: &u32) -> bool {
    *n == 0
}

/// Replicate `r`'s scenario seed in a sweep seeded `seed` (TOML integers are signed: the top bit
/// is cleared).
pub fn replicate_seed(seed: u64, r: usize) -> u64 {
    crate::rng::run_seed(seed, r) & i64::MAX as u64
}

/// Plays `s` once in `mode` (`rounds` operation rounds in rounds mode) with the leaders forming
/// by `by`, and measures it: every metric of [`SweepMode::metrics`]. A run that fails is
/// [`Outcome::Failed`] with the reason; an allocator that broke its contract or raised
/// ([`GameError::Allocator`]) is the error instead, since it is the method's bug, not the
/// point's outcome. Nothing panics.
pub fn measure(
    s: &Scenario,
    mode: SweepMode,
    rounds: u32,
    by: &FormBy,
) -> Result<Outcome, GameError> {
    let failed = |reason: String| Ok(Outcome::Failed { reason });
    let mut metrics = BTreeMap::new();
    let mut put = |k: &str, v: Option<f64>| {
        metrics.insert(k.to_string(), v);
    };
    let mut never_appeared = 0;
    let executed = match mode {
        SweepMode::Mission | SweepMode::Network => {
            let mut m = match by {
                FormBy::Covey(method) => match Overrides::method(*method).apply(s.clone()) {
                    Ok(s) => Mission::new(&s, RunOptions::default(), EventLog::discard()),
                    Err(e) => return failed(e.to_string()),
                },
                FormBy::Custom(c) => Mission::new(s, RunOptions::default(), EventLog::discard())
                    .with_method(c.clone()),
            };
            match m.run(None, |_| {}) {
                Err(MissionError::Game {
                    source: e @ GameError::Allocator { .. },
                    ..
                }) => return Err(e),
                Err(e) => return failed(e.to_string()),
                Ok(_) => {}
            }
            let r = m.summary();
            put("sim_time_s", Some(r.sim_time_s));
            put("tasks_completed", Some(r.completed.into()));
            put("tasks_failed", Some(r.failed.into()));
            put("targets_detected", Some(r.detected as f64));
            put("mean_efficiency_factor", r.mean_efficiency_factor);
            put("collisions", Some(r.collisions as f64));
            put("near_misses", Some(r.near_misses as f64));
            put("uavs_disabled", Some(r.disabled as f64));
            never_appeared = r.never_appeared.map_or(0, |n| n.targets as u32);
            if mode == SweepMode::Network {
                for (k, v) in network_metrics(&r) {
                    put(k, v);
                }
            }
            r.completed + r.failed
        }
        SweepMode::Rounds => {
            let label = by.label();
            let r = match crate::rounds::run_by(s, rounds, std::slice::from_ref(by), || false) {
                Ok(r) => r,
                Err(e @ GameError::Allocator { .. }) => return Err(e),
                Err(e) => return failed(e.to_string()),
            };
            let mine: Vec<_> = r.coalitions.iter().filter(|c| c.method == label).collect();
            let formed: Vec<_> = mine.iter().filter(|c| c.coalition.formed).collect();
            let completed = r.completed(label.clone());
            let tasks = mine.len();
            put("tasks", Some(tasks as f64));
            put("coalitions_formed", Some(formed.len() as f64));
            put("tasks_completed", Some(completed as f64));
            put(
                "completion_rate",
                (tasks > 0).then(|| completed as f64 / tasks as f64),
            );
            put(
                "mean_efficiency_factor",
                r.mean_efficiency_factor(label.clone()),
            );
            put(
                "mean_coalition_size",
                (!formed.is_empty()).then(|| {
                    formed
                        .iter()
                        .map(|c| c.coalition.members.len() as f64)
                        .sum::<f64>()
                        / formed.len() as f64
                }),
            );
            mine.iter().filter(|c| c.outcome.is_some()).count() as u32
        }
    };
    Ok(Outcome::Ok {
        metrics,
        executed,
        never_appeared,
    })
}

/// The network figures of a mission's summary: the share of targets completed, the mean
/// detection-to-formation time of the executed tasks, frames per executed task, the share of
/// receivers in range that got a frame (every kind together) and the channel's busy share. With
/// the ideal network: no frames, every message delivered, the channel never busy.
fn network_metrics(r: &crate::mission::Summary) -> [(&'static str, Option<f64>); 5] {
    let latency = (!r.tasks.is_empty()).then(|| {
        r.tasks
            .iter()
            .map(|t| t.formed_s - t.detected_s)
            .sum::<f64>()
            / r.tasks.len() as f64
    });
    let completion = (r.target_count > 0).then(|| f64::from(r.completed) / r.target_count as f64);
    let (frames, delivery, busy) = match &r.network {
        None => (Some(0.0), Some(1.0), Some(0.0)),
        Some(n) => {
            let weighed: Vec<(f64, usize)> = n
                .by_kind
                .iter()
                .filter_map(|k| k.delivery_ratio.map(|d| (d * k.frames as f64, k.frames)))
                .collect();
            let frames: usize = weighed.iter().map(|w| w.1).sum();
            let delivered: f64 = weighed.iter().map(|w| w.0).sum();
            (
                n.frames_per_task,
                (frames > 0).then(|| delivered / frames as f64),
                Some(n.channel_busy_share),
            )
        }
    };
    let values = [completion, latency, frames, delivery, busy];
    std::array::from_fn(|i| (RADIO_METRICS[i], values[i]))
}
