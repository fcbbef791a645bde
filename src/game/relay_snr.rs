//! The optimal relay SNR of a coalition kept up to date as members join and leave (MODEL.md §8,
//! "The exact optimum"), for the value function's SNR term.
//!
//! The threshold rule is `comms::exact`'s: with `a_i = |k_i|`, `b_i = D_ii`, `u_i` the weight cap
//! and `ρ_i = u_i b_i / a_i`, sort the usable relays by `ρ`; the saturated set is the first
//! prefix `p` with `ρ_p ≤ λ_p < ρ_{p+1}`, `λ_p = (σ² + Σ_{≤p} b u²) / Σ_{≤p} a u` (every relay
//! saturated if none), and `SNR* = (Σ_S a u)² / (σ² + Σ_S b u²) + Σ_{∉S} a²/b`.
//!
//! What makes it incremental, and exact:
//! - the per-relay terms `a u`, `b u²`, `a²/b` and `ρ` are computed once per task context (as
//!   `comms::exact` computes them) and their order by `(ρ, candidate index)` is fixed, so a
//!   coalition's relays are a sorted subsequence of one list;
//! - the three sums are exact integers on [`Grid`]s, so a prefix sum with one relay more or fewer
//!   is one addition, and rounds to the same double a from-scratch sum of that set gives;
//! - the prefix scan of `S ∪ {u}` (or `S \ T`) agrees with the scan of `S` on every prefix before
//!   `u`'s place (or the first dropped relay's), so when that place lies past `S`'s saturated
//!   prefix the answer is `S`'s head term plus the changed free sum: O(1). Otherwise the scan
//!   resumes at that place — O(saturated relays), which stays small in large coalitions because
//!   `σ² / Σ a u` shrinks as relays join.
//!
//! Compared with `comms::snr` (left-to-right double sums, ties in `ρ` by member order) the
//! result differs only by rounding. Pure; depends on `comms::Relay` only.

use super::exact_sum::Grid;
use crate::comms::Relay;

/// One usable relay of the reduced problem, its terms on the table's grids.
#[derive(Clone, Copy, Debug, Default)]
struct Reduced {
    rho: f64,
    au: i128,
    bu: i128,
    t: i128,
}

/// The reduced relay of every candidate of a task context, and the grids their sums live on.
#[derive(Clone, Debug)]
pub struct RelayTable {
    /// Per candidate: its rank in the order by `(ρ, index)`, `None` if it carries nothing
    /// (`a = 0`, `b = 0` or `u = 0`).
    rank: Vec<Option<u32>>,
    reduced: Vec<Reduced>,
    au: Grid,
    bu: Grid,
    t: Grid,
    /// `σ²` on the `bu` grid.
    noise: i128,
    noiseless: bool,
}

impl RelayTable {
    /// The table of `relays` (one per candidate, in candidate order) at base noise `σ²`.
    pub fn new<'r>(relays: impl IntoIterator<Item = &'r Relay>, base_noise: f64) -> Self {
        // The same per-relay arithmetic as `comms::exact::reduce` and `snr_split`.
        let raw: Vec<Option<(f64, f64, f64, f64)>> = relays
            .into_iter()
            .map(|r| {
                let a = r.k().norm();
                let b = r.d();
                let u = r.weight_cap();
                (a > 0.0 && b > 0.0 && u > 0.0).then(|| (u * b / a, a * u, b * u * u, a * (a / b)))
            })
            .collect();
        let usable = || raw.iter().flatten();
        let au = Grid::fitted(usable().map(|r| r.1));
        let bu = Grid::fitted(usable().map(|r| r.2).chain([base_noise]));
        let t = Grid::fitted(usable().map(|r| r.3));
        let reduced = raw
            .iter()
            .map(|r| {
                r.map_or_else(Reduced::default, |(rho, a_u, b_u, t_)| Reduced {
                    rho,
                    au: au.fix(a_u),
                    bu: bu.fix(b_u),
                    t: t.fix(t_),
                })
            })
            .collect();
        let mut order: Vec<(usize, f64)> = raw
            .iter()
            .enumerate()
            .filter_map(|(i, r)| r.map(|r| (i, r.0)))
            .collect();
        order.sort_by(|p, q| p.1.total_cmp(&q.1).then(p.0.cmp(&q.0)));
        let mut rank = vec![None; raw.len()];
        for (k, (i, _)) in order.into_iter().enumerate() {
            rank[i] = Some(k as u32);
        }
        RelayTable {
            rank,
            reduced,
            au,
            bu,
            t,
            noise: bu.fix(base_noise),
            noiseless: base_noise == 0.0,
        }
    }

    /// Candidate `u`'s free term `a²/b` as a double (0 when it carries nothing): what it adds to
    /// the SNR of a coalition in which it is a free relay.
    pub fn free_term(&self, u: usize) -> f64 {
        self.t.float(self.reduced[u].t)
    }

    /// `λ_p` from the prefix sums `n = σ² + Σ b u²`, `d = Σ a u`.
    fn lambda(&self, n: i128, d: i128) -> f64 {
        self.bu.float(n) / self.au.float(d)
    }

    /// The SNR of a saturated prefix with sums `(n, d)` (`sat` relays) and free sum `free`.
    fn snr(&self, sat: usize, n: i128, d: i128, free: i128) -> f64 {
        let head = if sat == 0 {
            0.0
        } else {
            let au = self.au.float(d);
            au / self.bu.float(n) * au
        };
        head + self.t.float(free)
    }

    /// The first prefix length in `start.max(1)..=len` meeting the threshold conditions, or
    /// `(len, false)` if none does (every relay saturated). `rho(i)` is the `i`-th relay's `ρ`
    /// (1-based), `prefix(p)` the sums `(σ² + Σ b u², Σ a u)` of the first `p`.
    fn first_met(
        &self,
        start: usize,
        len: usize,
        rho: impl Fn(usize) -> f64,
        prefix: impl Fn(usize) -> (i128, i128),
    ) -> (usize, bool) {
        for p in start.max(1)..=len {
            let (n, d) = prefix(p);
            let lambda = self.lambda(n, d);
            let next = if p < len { rho(p + 1) } else { f64::INFINITY };
            if rho(p) <= lambda && lambda < next {
                return (p, true);
            }
        }
        (len, false)
    }
}

/// The usable relays of one coalition in rank order, their prefix sums and the coalition's SNR.
#[derive(Clone, Debug, Default)]
pub struct RelaySet {
    members: Vec<usize>,
    ranks: Vec<u32>,
    rhos: Vec<f64>,
    /// Prefix sums over the first `p` relays, `p = 0..=m`: `σ² + Σ b u²`, `Σ a u`, `Σ a²/b`.
    pb: Vec<i128>,
    pa: Vec<i128>,
    pt: Vec<i128>,
    /// Saturated relays, and whether a prefix met the conditions (else all are saturated).
    sat: usize,
    found: bool,
    head: f64,
    snr: f64,
    added: Vec<usize>,
    removed: Vec<usize>,
    /// Per candidate: its place in `members` (settled; stale for non-members).
    place: Vec<u32>,
}

impl RelaySet {
    /// `i` joins (applied at the next [`RelaySet::settle`]).
    pub fn insert(&mut self, table: &RelayTable, i: usize) {
        if table.rank[i].is_some() {
            if let Some(k) = self.removed.iter().position(|&r| r == i) {
                self.removed.swap_remove(k);
            } else {
                self.added.push(i);
            }
        }
    }

    /// Member `i` leaves (applied at the next [`RelaySet::settle`]).
    pub fn remove(&mut self, table: &RelayTable, i: usize) {
        if table.rank[i].is_some() {
            if let Some(k) = self.added.iter().position(|&a| a == i) {
                self.added.swap_remove(k);
            } else {
                self.removed.push(i);
            }
        }
    }

    /// Applies pending joins and leaves: O(m + k log k) for k changes, then rescans the
    /// saturated prefix.
    pub fn settle(&mut self, table: &RelayTable) {
        if self.added.is_empty() && self.removed.is_empty() && !self.pb.is_empty() {
            return;
        }
        let rank = |i: usize| table.rank[i].expect("only usable relays are kept");
        let mut gone: Vec<u32> = self.removed.drain(..).map(rank).collect();
        gone.sort_unstable();
        let mut new: Vec<(u32, usize)> = self.added.drain(..).map(|i| (rank(i), i)).collect();
        new.sort_unstable();
        let old = std::mem::take(&mut self.members);
        let mut kept = old
            .into_iter()
            .filter(|&i| gone.binary_search(&rank(i)).is_err())
            .peekable();
        let mut new = new.into_iter().peekable();
        let mut members = Vec::with_capacity(kept.size_hint().0 + new.len());
        loop {
            let take_new = match (kept.peek(), new.peek()) {
                (Some(&k), Some(&(r, _))) => r < rank(k),
                (None, Some(_)) => true,
                (_, None) => false,
            };
            if take_new {
                members.push(new.next().expect("peeked").1);
            } else if let Some(k) = kept.next() {
                members.push(k);
            } else {
                break;
            }
        }
        self.members = members;
        self.ranks.clear();
        self.rhos.clear();
        self.pa.clear();
        self.pb.clear();
        self.pt.clear();
        let (mut a, mut b, mut t) = (0i128, table.noise, 0i128);
        self.pa.push(a);
        self.pb.push(b);
        self.pt.push(t);
        self.place.resize(table.rank.len(), 0);
        for (k, &i) in self.members.iter().enumerate() {
            self.place[i] = k as u32;
            let r = &table.reduced[i];
            a += r.au;
            b += r.bu;
            t += r.t;
            self.ranks.push(rank(i));
            self.rhos.push(r.rho);
            self.pa.push(a);
            self.pb.push(b);
            self.pt.push(t);
        }
        let m = self.members.len();
        (self.sat, self.found) = if table.noiseless {
            (0, true)
        } else {
            table.first_met(1, m, |i| self.rhos[i - 1], |p| (self.pb[p], self.pa[p]))
        };
        let s = self.sat;
        self.head = table.snr(s, self.pb[s], self.pa[s], 0);
        self.snr = self.head + table.t.float(self.pt[m] - self.pt[s]);
    }

    /// The SNR of the settled set.
    pub fn snr(&self) -> f64 {
        self.snr
    }

    /// The SNR with non-member `u` added (the set must be settled).
    pub fn snr_with(&self, table: &RelayTable, u: usize) -> f64 {
        let Some(r) = table.rank[u] else {
            return self.snr;
        };
        let x = &table.reduced[u];
        let m = self.members.len();
        let total_t = self.pt[m] + x.t;
        if table.noiseless {
            return table.t.float(total_t);
        }
        if self.found && self.sat < m && r > self.ranks[self.sat] {
            // `u` lands past the saturated prefix, which stays as it was: `u` is free.
            return self.head + table.t.float(total_t - self.pt[self.sat]);
        }
        let q = self.ranks.partition_point(|&k| k < r);
        let rho = |i: usize| match i.cmp(&(q + 1)) {
            std::cmp::Ordering::Less => self.rhos[i - 1],
            std::cmp::Ordering::Equal => x.rho,
            std::cmp::Ordering::Greater => self.rhos[i - 2],
        };
        let prefix = |p: usize| {
            if p <= q {
                (self.pb[p], self.pa[p])
            } else {
                (self.pb[p - 1] + x.bu, self.pa[p - 1] + x.au)
            }
        };
        let (sat, _) = table.first_met(q, m + 1, rho, prefix);
        let (n, d) = prefix(sat);
        let t_sat = if sat <= q {
            self.pt[sat]
        } else {
            self.pt[sat - 1] + x.t
        };
        table.snr(sat, n, d, total_t - t_sat)
    }

    /// The SNR with members `drop` removed (the set must be settled).
    pub fn snr_without(&self, table: &RelayTable, drop: &[usize]) -> f64 {
        // Positions of the dropped relays, on the stack for the usual one or two.
        let (mut stack, mut heap) = ([0usize; 8], Vec::new());
        let mut count = 0;
        for &i in drop.iter().filter(|&&i| table.rank[i].is_some()) {
            let p = self.place[i] as usize;
            if drop.len() <= stack.len() {
                stack[count] = p;
            } else {
                heap.push(p);
            }
            count += 1;
        }
        let pos: &mut [usize] = if drop.len() <= stack.len() {
            &mut stack[..count]
        } else {
            &mut heap
        };
        if pos.is_empty() {
            return self.snr;
        }
        pos.sort_unstable();
        let pos: &[usize] = pos;
        let m = self.members.len();
        let gone = |f: fn(&Reduced) -> i128| -> i128 {
            pos.iter()
                .map(|&p| f(&table.reduced[self.members[p]]))
                .sum()
        };
        let total_t = self.pt[m] - gone(|r| r.t);
        if table.noiseless {
            return table.t.float(total_t);
        }
        let q = pos[0];
        if self.found && self.sat < q {
            // Every dropped relay was free; the saturated prefix stays as it was.
            return self.head + table.t.float(total_t - self.pt[self.sat]);
        }
        // Prefix `p` of the remaining relays ends at original index `j(p)` (exclusive).
        let end = |p: usize| -> (usize, usize) {
            let mut c = 0;
            while c < pos.len() && pos[c] < p + c {
                c += 1;
            }
            (p + c, c)
        };
        let minus = |c: usize, f: fn(&Reduced) -> i128| -> i128 {
            pos[..c]
                .iter()
                .map(|&p| f(&table.reduced[self.members[p]]))
                .sum()
        };
        let rho = |i: usize| self.rhos[end(i).0 - 1];
        let prefix = |p: usize| {
            let (j, c) = end(p);
            (
                self.pb[j] - minus(c, |r| r.bu),
                self.pa[j] - minus(c, |r| r.au),
            )
        };
        let (sat, _) = table.first_met(q, m - pos.len(), rho, prefix);
        let (n, d) = prefix(sat);
        let (j, c) = end(sat);
        let t_sat = self.pt[j] - minus(c, |r| r.t);
        table.snr(sat, n, d, total_t - t_sat)
    }
}
