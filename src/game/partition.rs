//! The partition the joint methods (`switch`, `matching`) rearrange: each pending task's
//! coalition with its running sums ([`Accumulator`]), where each follower is, and the layered
//! max-weight matching both start from. Every move costs O(types) plus the relay SNR's update:
//! `v(S ∪ i)` and `v(S ∖ i)` come from the sums without rebuilding a coalition.

use super::{Accumulator, GameError, TaskContext};
use crate::model::UavId;
use pathfinding::prelude::{kuhn_munkres, Matrix};
use std::collections::{BTreeMap, BTreeSet};

/// Every pending task's coalition and where each follower is.
pub(super) struct Partition<'c, 'a> {
    pub tasks: &'c [TaskContext<'a>],
    acc: Vec<Accumulator>,
    /// Per task, its members as candidate indices (the leader, 0, first).
    pub members: Vec<Vec<usize>>,
    /// Per task, `v(S_k)` of `members`.
    pub value: Vec<f64>,
    /// Per follower, every (task, candidate index) it bid for, by task.
    pub options: BTreeMap<UavId, Vec<(usize, usize)>>,
    /// Where each placed follower is: (task, candidate index).
    pub at: BTreeMap<UavId, (usize, usize)>,
}

impl<'c, 'a> Partition<'c, 'a> {
    /// Every leader alone.
    pub fn new(tasks: &'c [TaskContext<'a>]) -> Result<Self, GameError> {
        let mut acc = Vec::with_capacity(tasks.len());
        let mut value = Vec::with_capacity(tasks.len());
        let mut options: BTreeMap<UavId, Vec<(usize, usize)>> = BTreeMap::new();
        for (k, ctx) in tasks.iter().enumerate() {
            let mut a = Accumulator::of(ctx, &[0]);
            value.push(a.value(ctx)?.total);
            acc.push(a);
            for (i, c) in ctx.candidates.iter().enumerate().skip(1) {
                options.entry(c.id).or_default().push((k, i));
            }
        }
        Ok(Partition {
            tasks,
            acc,
            members: vec![vec![0]; tasks.len()],
            value,
            options,
            at: BTreeMap::new(),
        })
    }

    /// `v(S_k ∪ i) − v(S_k)`.
    pub fn gain_with(&mut self, k: usize, i: usize) -> Result<f64, GameError> {
        Ok(self.acc[k].value_with(&self.tasks[k], i)?.total - self.value[k])
    }

    /// `v(S_k ∖ i) − v(S_k)`.
    pub fn gain_without(&mut self, k: usize, i: usize) -> Result<f64, GameError> {
        Ok(self.acc[k].value_without(&self.tasks[k], &[i])?.total - self.value[k])
    }

    /// Puts follower `id` (candidate `i` of task `k`) into `S_k`.
    pub fn join(&mut self, id: UavId, k: usize, i: usize) -> Result<(), GameError> {
        let ctx = &self.tasks[k];
        self.acc[k].add(ctx, i);
        self.members[k].push(i);
        self.value[k] = self.acc[k].value(ctx)?.total;
        self.at.insert(id, (k, i));
        Ok(())
    }

    /// Takes follower `id` out of its coalition (it must be placed).
    pub fn leave(&mut self, id: UavId) -> Result<(), GameError> {
        let Some((k, i)) = self.at.remove(&id) else {
            return Ok(());
        };
        let ctx = &self.tasks[k];
        self.acc[k].remove(ctx, i);
        self.members[k].retain(|&m| m != i);
        self.value[k] = self.acc[k].value(ctx)?.total;
        Ok(())
    }

    /// The tolerance a change of `Σ v` must beat to count (values reach `−L`).
    pub fn tolerance(&self, ks: &[usize]) -> f64 {
        1e-9 * (1.0 + ks.iter().map(|&k| self.value[k].abs()).sum::<f64>())
    }

    /// Layered max-weight matching (the 2024 methods' start): in each layer every task takes
    /// at most one free follower, chosen by a maximum-weight assignment (Kuhn–Munkres) of
    /// marginal gains `v(S_k ∪ i) − v(S_k)`; layers repeat while some gain is positive.
    /// `barred` pairs (task, UAV) are never matched. O(layers · tasks · followers) evaluations
    /// plus one O(n³) assignment per layer.
    pub fn layered_matching(&mut self, barred: &BTreeSet<(usize, UavId)>) -> Result<(), GameError> {
        loop {
            if let Some(ctx) = self.tasks.first() {
                ctx.check_stop()?;
            }
            let free: Vec<UavId> = self
                .options
                .keys()
                .filter(|&u| !self.at.contains_key(u))
                .copied()
                .collect();
            let (n, m) = (self.tasks.len(), free.len());
            if n == 0 || m == 0 {
                return Ok(());
            }
            // gains[k][u]: the candidate index and gain of free follower u joining task k.
            let mut gains: Vec<Vec<Option<(usize, f64)>>> = vec![vec![None; m]; n];
            let mut best = 0.0f64;
            for (u, id) in free.iter().enumerate() {
                for &(k, i) in &self.options[id].clone() {
                    if barred.contains(&(k, *id)) {
                        continue;
                    }
                    let g = self.gain_with(k, i)?;
                    if g > self.tolerance(&[k]) {
                        gains[k][u] = Some((i, g));
                        best = best.max(g);
                    }
                }
            }
            if best <= 0.0 {
                return Ok(());
            }
            // Integer weights for Kuhn–Munkres: gains scaled so the largest is 10^12.
            let scale = 1e12 / best;
            let w =
                |k: usize, u: usize| gains[k][u].map_or(0i64, |(_, g)| (g * scale).round() as i64);
            let pairs: Vec<(usize, usize)> = if n <= m {
                let weights = Matrix::from_fn(n, m, |(k, u)| w(k, u));
                kuhn_munkres(&weights).1.into_iter().enumerate().collect()
            } else {
                let weights = Matrix::from_fn(m, n, |(u, k)| w(k, u));
                kuhn_munkres(&weights)
                    .1
                    .into_iter()
                    .enumerate()
                    .map(|(u, k)| (k, u))
                    .collect()
            };
            let mut joined = false;
            for (k, u) in pairs {
                if let Some((i, _)) = gains[k][u] {
                    self.join(free[u], k, i)?;
                    joined = true;
                }
            }
            if !joined {
                return Ok(());
            }
        }
    }

    /// Each task's members, the leader first.
    pub fn into_members(self) -> Vec<Vec<usize>> {
        self.members
    }
}
