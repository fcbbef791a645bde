//! Why a leader found no feasible coalition (MODEL.md §2c: an infeasible target's reason): the
//! first term of v(S) (§3) that fails even for every bidder together. Pure: a function of the
//! task's context, like the value itself.

use super::{GameError, TaskContext};
use crate::comms::Sight;
use crate::io::significant as g;
use crate::model::ResourceType;
use serde::Serialize;

/// The term that keeps every coalition of a task infeasible.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "term", rename_all = "snake_case")]
pub enum Infeasibility {
    /// Every bidder and the leader together hold too little of a required type.
    Resources {
        /// The resource type (index into the scenario's types).
        resource: usize,
        /// `τ^j`.
        required: f64,
        /// `Σ r^j` over the leader and every bidder (non-consumable: how many have it).
        held: f64,
        /// The bidders (leader not counted).
        bidders: usize,
    },
    /// Enough is held, but not by UAVs that arrive within `f_δ(ρ)`.
    Deadline {
        /// The resource type short among the UAVs in time.
        resource: usize,
        /// `τ^j`.
        required: f64,
        /// `Σ r^j` over the leader and the bidders in time.
        held: f64,
        /// Bidders that arrive in time.
        in_time: usize,
        /// The bidders.
        bidders: usize,
        /// `f_δ(ρ)`, s.
        f_delta_s: f64,
    },
    /// Every bidder in time together relays too weak a signal to the base.
    Snr {
        /// The relay SNR of the leader and every bidder in time, linear.
        snr: f64,
        /// `game.snr_threshold`.
        threshold: f64,
        /// Where the world has obstacles (MODEL.md §8b): of those UAVs, how many saw both the
        /// target and the base, and how many they were (absent where every one of them did).
        #[serde(skip_serializing_if = "Option::is_none")]
        clear: Option<(usize, usize)>,
    },
    /// Some coalition of the bidders is feasible, but the formation method found none.
    Search {
        /// v(S) of the best coalition it found.
        value: f64,
        /// The bidders in time, who with the leader form a feasible coalition.
        in_time: usize,
    },
}

/// The first term that fails for the leader and every bidder of `ctx` together (resources,
/// then the deadline, then the SNR); [`Infeasibility::Search`] when all of them pass.
/// `best_value` is v(S) of what the formation method found.
pub fn diagnose(ctx: &TaskContext<'_>, best_value: f64) -> Result<Infeasibility, GameError> {
    let all: Vec<usize> = (0..ctx.len()).collect();
    let bidders = ctx.len().saturating_sub(1);
    if let Some((resource, required, held)) = shortest(ctx, &all) {
        return Ok(Infeasibility::Resources {
            resource,
            required,
            held,
            bidders,
        });
    }
    let in_time: Vec<usize> = all
        .iter()
        .copied()
        .filter(|&i| i == 0 || ctx.candidates[i].travel_s <= ctx.f_delta_s)
        .collect();
    if let Some((resource, required, held)) = shortest(ctx, &in_time) {
        return Ok(Infeasibility::Deadline {
            resource,
            required,
            held,
            in_time: in_time.len() - 1,
            bidders,
            f_delta_s: ctx.f_delta_s,
        });
    }
    let v = ctx.value(&in_time)?;
    let threshold = ctx.game().snr_threshold;
    if v.snr < threshold {
        let sighted = ctx.candidates.iter().any(|c| c.sight != Sight::CLEAR);
        let clear = sighted.then(|| {
            let n = in_time
                .iter()
                .filter(|&&i| ctx.candidates[i].sight == Sight::CLEAR)
                .count();
            (n, in_time.len())
        });
        return Ok(Infeasibility::Snr {
            snr: v.snr,
            threshold,
            clear,
        });
    }
    Ok(Infeasibility::Search {
        value: best_value,
        in_time: in_time.len() - 1,
    })
}

/// The required type `members` cover least, relative to its requirement, when they do not
/// cover the task: `(type, τ, held)`.
fn shortest(ctx: &TaskContext<'_>, members: &[usize]) -> Option<(usize, f64, f64)> {
    if ctx.covers(members) {
        return None;
    }
    let mut worst: Option<(usize, f64, f64, f64)> = None;
    for (jj, &j) in ctx.required.iter().enumerate() {
        let held: f64 = if ctx.consumable[jj] {
            members.iter().map(|&i| ctx.amounts(i)[jj]).sum()
        } else {
            members
                .iter()
                .filter(|&&i| ctx.amounts(i)[jj] > 0.0)
                .count() as f64
        };
        let need = if ctx.consumable[jj] { ctx.tau[jj] } else { 1.0 };
        let ratio = held / need;
        if ratio < 1.0 && worst.is_none_or(|w| ratio < w.3) {
            worst = Some((j, need, held, ratio));
        }
    }
    // Covers says short but every sum reaches its requirement: short within the acceptance
    // margin; name the lowest ratio anyway.
    worst.map(|(j, need, held, _)| (j, need, held)).or_else(|| {
        ctx.required.first().map(|&j| {
            let jj = 0;
            let held = members.iter().map(|&i| ctx.amounts(i)[jj]).sum();
            (j, ctx.tau[jj], held)
        })
    })
}

impl Infeasibility {
    /// [`Infeasibility::sentence`], and for [`Infeasibility::Search`] the formation method
    /// that missed the feasible coalition and which would find it (MODEL.md §2c, §4).
    pub fn sentence_by(&self, resources: &[ResourceType], method: &str) -> String {
        let sentence = self.sentence(resources);
        if !matches!(self, Infeasibility::Search { .. }) {
            return sentence;
        }
        let other = if method == super::Method::MergeSplitPlus.name() {
            "\"exhaustive\" (up to 20 bidders) or \"closest-prune\""
        } else {
            "\"merge-split-plus\" (the default: it crosses merge-and-split's −L plateau) or \
             \"closest-prune\""
        };
        format!("{sentence}; the method was {method}: game.method = {other} finds one")
    }

    /// The reason as a sentence with its numbers, naming types by `resources`.
    pub fn sentence(&self, resources: &[ResourceType]) -> String {
        let name = |j: usize| resources.get(j).map_or("?", |r| r.name.as_str());
        let consumable = |j: usize| resources.get(j).is_none_or(|r| r.consumable);
        let amount = |j: usize, required: f64, held: f64| {
            if consumable(j) {
                format!(
                    "short of {} by {} (needs {}, holds {})",
                    name(j),
                    g(required - held),
                    g(required),
                    g(held)
                )
            } else {
                format!("no UAV with {}", name(j))
            }
        };
        match *self {
            Infeasibility::Resources {
                resource,
                required,
                held,
                bidders,
            } => format!(
                "resources: the leader and every free UAV that could bid ({bidders}) together are {}",
                amount(resource, required, held)
            ),
            Infeasibility::Deadline {
                resource,
                required,
                held,
                in_time,
                bidders,
                f_delta_s,
            } => format!(
                "deadline: only {in_time} of {bidders} bidders arrive within f_δ = {} s, and with \
                 them the coalition is {}",
                g(f_delta_s),
                amount(resource, required, held)
            ),
            Infeasibility::Snr {
                snr,
                threshold,
                clear,
            } => format!(
                "SNR: every bidder in time together relays SNR {} ({}), under \
                 game.snr_threshold = {} ({}){}",
                g(snr),
                crate::io::decibels(snr),
                g(threshold),
                crate::io::decibels(threshold),
                clear.map_or(String::new(), |(n, of)| format!(
                    "; {n} of the {of} UAVs saw both the target and the base, the others' \
                     links blocked by buildings"
                ))
            ),
            Infeasibility::Search { value, in_time } => format!(
                "search: a feasible coalition of the bidders exists (the leader with the \
                 {in_time} bidders in time is one), but the method found none (best v(S) = {})",
                g(value)
            ),
        }
    }
}
