//! The `[game]` settings (MODEL.md §10), with their defaults in one place.

use crate::model::{SettingError, Trust};
use serde::{Deserialize, Serialize};

crate::names::closed_set! {
    /// What a task that ends with a shortfall does to the credits (MODEL.md §7a).
    #[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
    pub enum CreditOnShortfall {
        /// The paper: credits are updated only after a task is completed.
        #[default]
        None = "none",
        /// The same formula as a completed task.
        Update = "update",
    }
}

crate::names::closed_set! {
    /// How trust (MODEL.md §7b) is used.
    #[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
    pub enum TrustMode {
        /// The paper: trust is computed and reported but not used.
        Off = "off",
        /// Observed UAVs under `trust_min` do not lead and are planned at nothing (on probation;
        /// without it, they do not bid) (MODEL.md §7b).
        Filter = "filter",
        /// `filter`, and leaders plan coverage with each bidder's delivered share so far, and
        /// UAVs nobody has observed at the fleet's pooled share (MODEL.md §7c).
        #[default]
        Expect = "expect",
    }
}

crate::names::closed_set! {
    /// What a task that falls short spends (MODEL.md §6).
    #[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
    pub enum ShortfallSpends {
        /// Every member spends what it contributed to the types that fell short (the reading
        /// before issue 47).
        All = "all",
        /// The coalition pools its contributions before it acts and, seeing one short, calls
        /// the task off: nothing is spent.
        #[default]
        Nothing = "nothing",
    }
}

/// The largest weight, `L` or starting credit accepted: large enough for any study, small enough
/// that `v(S)` over thousands of members stays finite.
pub const MAX_WEIGHT: f64 = 1e12;

/// The default `α5` (MODEL.md §3c, §10: calibrated; 0 is the paper's value).
pub const ALPHA5_DEFAULT: f64 = 0.1;

/// Every game setting a scenario or `covey solve` input may override.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GameSettings {
    /// `α1`: weight of the followers' credits.
    pub alpha1: f64,
    /// `α2`: weight of the relay-SNR term.
    pub alpha2: f64,
    /// `α3`: weight of the resource-coverage term.
    pub alpha3: f64,
    /// `α4`: the follower's travel-time weight, per second (MODEL.md §5).
    pub alpha4: f64,
    /// `α5`: weight of the collision cost (covey extension; 0 reproduces the paper).
    pub alpha5: f64,
    /// `L`: the penalty of an unmet term.
    pub big_l: f64,
    /// `ε` of `γ_{L,ε}`: how far above 1 a ratio may go before it counts as unmet (0 is the
    /// paper's `γ_L = γ_{L,0}`).
    pub gamma_epsilon: f64,
    /// `κ`: the deadline `f_δ(ρ) = κ ρ / v̄`.
    pub kappa: f64,
    /// `SNR_thr`, linear (1.0 = 0 dB).
    pub snr_threshold: f64,
    /// `C`: credits start here and live in `[0, C]`.
    pub initial_credit: f64,
    /// Bidders whose credit is below this are ignored (0: no filter).
    pub min_credit: f64,
    /// What a shortfall does to the credits (MODEL.md §7a).
    pub credit_on_shortfall: CreditOnShortfall,
    /// Whether trust (MODEL.md §7b) filters bidders and leaders, and whether leaders plan with
    /// expected delivery (§7c).
    pub trust: TrustMode,
    /// The trust under which an observed UAV does not lead and, on probation, is planned at
    /// nothing (without probation: does not bid) (`filter` and `expect`).
    pub trust_min: f64,
    /// Evidence `s + f` a UAV needs before it can be filtered (MODEL.md §7b).
    pub trust_min_evidence: f64,
    /// `[a₀, b₀]`: the Beta prior of trust (MODEL.md §7b).
    pub trust_prior: [f64; 2],
    /// `[a₀, b₀]`: the prior of the expected delivered share (MODEL.md §7c).
    pub expect_prior: [f64; 2],
    /// `λ`: the evidence decay per observation, in `(0, 1]`.
    pub trust_forgetting: f64,
    /// `ω`: once the fleet has seen a promise broken, leaders first plan each never-observed
    /// member to deliver this share of what it holds, and only the tasks that leaves unformed
    /// are negotiated again at the pooled share (`expect`; MODEL.md §7c). 1: one pass.
    pub first_contact_share: f64,
    /// Whether a UAV under `trust_min` may still bid on probation, planned at nothing, so that
    /// its shortfall cannot sink a task and evidence keeps coming (MODEL.md §7b).
    pub trust_probation: bool,
    /// Whether a detector never observed hands its task to an observed, trusted UAV that can
    /// bid (MODEL.md §7b).
    pub lead_observed: bool,
    /// What a task that falls short spends (MODEL.md §6).
    pub shortfall_spends: ShortfallSpends,
    /// `ε_v`: the margin a merge or split must gain.
    pub value_epsilon: f64,
    /// The largest subset a split tries to drop (when splits are not exhaustive).
    pub split_max: usize,
    /// Coalition size under which splits try every subset.
    pub split_exhaustive_below: usize,
    /// `collision_cost(n)` for coalition sizes `n = 1, 2, …` (the last entry extends to larger
    /// sizes). Empty: the number of member pairs, `n(n−1)/2`. Read by the `α5` term.
    pub collision_cost: Vec<f64>,
    /// Leaders whose proposals fall within this many seconds negotiate together (mission mode;
    /// 0: the same physics step). Rounds mode negotiates each round's leaders together.
    pub negotiation_window_s: f64,
    /// How leaders pick their coalitions (MODEL.md §4, docs/formation.md); `--method` on the
    /// command line overrides it.
    pub method: super::Method,
}

impl Default for GameSettings {
    fn default() -> Self {
        GameSettings {
            alpha1: 0.2,
            alpha2: 1.0,
            alpha3: 1.0,
            alpha4: 0.01,
            // Calibrated (MODEL.md §3c, docs/readings.md; `cargo run --release --example
            // calibrate_defaults`): with every credit at 1 the credit term pays α1 = 0.2 a
            // follower, the pairs' collision cost charges α5 (n − 1) for the n-th, so surplus
            // members stop at about α1 / α5 + 1.
            alpha5: ALPHA5_DEFAULT,
            big_l: 1000.0,
            gamma_epsilon: 0.0,
            // Calibrated (MODEL.md §10): on scenarios written from the README's example alone
            // (`cargo run --release --example calibrate_defaults`, docs/scenarios.md "What the defaults
            // do"). κ = 3 lets a UAV of 2/3 the fleet's mean speed cross the field in time;
            // SNR_thr = 0.1 (−10 dB) is what coalitions of 1 W relays reach.
            kappa: 3.0,
            snr_threshold: 0.1,
            initial_credit: 1.0,
            min_credit: 0.0,
            credit_on_shortfall: CreditOnShortfall::None,
            // Measured (MODEL.md §7b, §7c; README "Trust"; `covey study selfish --fleet
            // paper,half,nearest,50,50-half`, tests/trust.rs): "expect" keeps completion within
            // 3 % of the better of "trust off" and "the fleet without its selfish UAVs" on every
            // fleet of issue 47; "filter" does not at q = 0.25. trust_min 0.55 (0.5 in issue 27)
            // keeps on-off attackers (m = 5) out of late coalitions: 4 of 155 hold one, against
            // 9 of 159 with 0.5 once the wary first pass forms more coalitions.
            trust: TrustMode::Expect,
            trust_min: 0.55,
            trust_min_evidence: 1.0,
            trust_prior: [1.0, 1.0],
            expect_prior: [1.0, 0.0],
            trust_forgetting: 0.9,
            // Measured (MODEL.md §6, §7b, §7c; issue 47): ω = 0.35 takes 12 of 50 UAVs selfish
            // at q = 1 from 93 % to 97 % of the fleet without them; probation takes half the
            // paper fleet selfish at q = 0.25 from 68 % to 163 % of trust off; a short task that
            // spends nothing takes the 24-UAV mission without refuelling from 77 % to 102 %.
            // Handing a never-observed detector's task over did not pay (off).
            first_contact_share: 0.35,
            trust_probation: true,
            lead_observed: false,
            shortfall_spends: ShortfallSpends::Nothing,
            value_epsilon: 1e-9,
            split_max: 2,
            split_exhaustive_below: 12,
            collision_cost: Vec::new(),
            negotiation_window_s: 0.0,
            // Calibrated (MODEL.md §4, docs/readings.md): it crosses merge-and-split's −L
            // plateau, so a feasible coalition of the bidders is found.
            method: super::Method::MergeSplitPlus,
        }
    }
}

impl GameSettings {
    /// Whether a UAV with `trust` may bid and lead: always with `trust = "off"` and while it is
    /// not observed (evidence under `trust_min_evidence`), else when its trust is at least
    /// `trust_min` (MODEL.md §7b).
    pub fn trusted(&self, trust: Trust) -> bool {
        self.trust == TrustMode::Off
            || trust.evidence() < self.trust_min_evidence
            || self.trust_of(trust) >= self.trust_min
    }

    /// `t_i` under this game's prior (MODEL.md §7b).
    pub fn trust_of(&self, trust: Trust) -> f64 {
        trust.value(self.trust_prior)
    }

    /// The share of its resources a leader plans with for a UAV with `trust`: `t̂_i` with
    /// `trust = "expect"` (MODEL.md §7c), else 1.
    pub fn planned_share(&self, trust: Trust, unobserved: f64) -> f64 {
        if self.trust_probation && !self.trusted(trust) {
            return 0.0;
        }
        match self.trust {
            TrustMode::Expect => trust.expected().unwrap_or(unobserved),
            TrustMode::Off | TrustMode::Filter => 1.0,
        }
    }

    /// Whether formation takes the wary first pass of MODEL.md §7c: `trust = "expect"`,
    /// `first_contact_share < 1`, and the fleet's pooled share `unobserved` below 1 (a promise
    /// was broken).
    pub fn wary_first_contact(&self, unobserved: f64) -> bool {
        self.trust == TrustMode::Expect && self.first_contact_share < 1.0 && unobserved < 1.0
    }

    /// Whether a UAV with `trust` never observed is handed no task to lead while an observed,
    /// trusted one can lead it (`lead_observed`, MODEL.md §7b).
    pub fn hands_over_unobserved(&self, trust: Trust) -> bool {
        self.lead_observed && self.trust != TrustMode::Off && trust.evidence() <= 0.0
    }

    /// The trust a UAV that always delivers tends to, `(a₀ + 1/(1−λ)) / (a₀ + b₀ + 1/(1−λ))`
    /// (1 with `λ = 1`): a `trust_min` at or above it filters such a UAV for ever (MODEL.md §7b).
    pub fn trust_ceiling(&self) -> f64 {
        let [a, b] = self.trust_prior;
        if self.trust_forgetting >= 1.0 {
            1.0
        } else {
            let n = 1.0 / (1.0 - self.trust_forgetting);
            (a + n) / (a + b + n)
        }
    }

    /// The trust of a UAV that kept its first promise, `(1 + a₀) / (1 + a₀ + b₀)`: a `trust_min`
    /// at or above it filters such a UAV (the checker warns).
    pub fn trust_after_one_kept(&self) -> f64 {
        let [a, b] = self.trust_prior;
        (1.0 + a) / (1.0 + a + b)
    }

    /// The collision term of `v(S)` for a coalition of `n`: `−α5 collision_cost(n)`, never
    /// below `−L/2` (docs/readings.md §3c: a soft term never outweighs an unmet one, so a task
    /// that needs hundreds of members is still formed under the calibrated `α5`).
    pub fn collision_term(&self, n: usize) -> f64 {
        0.0 - (self.alpha5 * self.collision_cost_of(n)).min(0.5 * self.big_l.max(0.0))
    }

    /// `collision_cost(n)` (MODEL.md §3, covey extension).
    pub fn collision_cost_of(&self, n: usize) -> f64 {
        if self.collision_cost.is_empty() {
            (n * n.saturating_sub(1)) as f64 / 2.0
        } else {
            let i = n.clamp(1, self.collision_cost.len()) - 1;
            self.collision_cost[i]
        }
    }

    /// Every out-of-range setting, in key order.
    pub fn check(&self) -> Vec<SettingError> {
        let mut errs = Vec::new();
        self.check_weights(&mut errs);
        self.check_trust(&mut errs);
        self.check_formation(&mut errs);
        errs
    }

    /// The weights, `L`, `κ`, the SNR threshold and the starting credit.
    fn check_weights(&self, errs: &mut Vec<SettingError>) {
        // The weights, L and C multiply sums of up to thousands of terms: bounded so that v(S)
        // stays finite (1e308 would print `null`/`inf`).
        let weight = |x: f64| x <= MAX_WEIGHT;
        need(
            errs,
            pos(self.alpha1) && weight(self.alpha1),
            "alpha1",
            "a number in (0, 1e12]",
        );
        need(
            errs,
            pos(self.alpha2) && weight(self.alpha2),
            "alpha2",
            "a number in (0, 1e12]",
        );
        need(
            errs,
            pos(self.alpha3) && weight(self.alpha3),
            "alpha3",
            "a number in (0, 1e12]",
        );
        need(
            errs,
            nonneg(self.alpha4) && weight(self.alpha4),
            "alpha4",
            "a number in [0, 1e12]",
        );
        need(
            errs,
            nonneg(self.alpha5) && weight(self.alpha5),
            "alpha5",
            "a number in [0, 1e12]",
        );
        need(
            errs,
            pos(self.big_l) && weight(self.big_l),
            "big_l",
            "a number in (0, 1e12]",
        );
        need(
            errs,
            nonneg(self.gamma_epsilon),
            "gamma_epsilon",
            "a finite number ≥ 0",
        );
        need(errs, pos(self.kappa), "kappa", "a finite number > 0");
        need(
            errs,
            pos(self.snr_threshold),
            "snr_threshold",
            "a finite number > 0",
        );
        need(
            errs,
            pos(self.initial_credit) && weight(self.initial_credit),
            "initial_credit",
            "a number in (0, 1e12]",
        );
    }

    /// The credit floor and trust: `trust_min`, the priors, the evidence floor, forgetting.
    fn check_trust(&self, errs: &mut Vec<SettingError>) {
        need(
            errs,
            nonneg(self.min_credit) && self.min_credit <= self.initial_credit,
            "min_credit",
            "a number in [0, initial_credit]",
        );
        need(
            errs,
            nonneg(self.trust_min) && self.trust_min <= 1.0,
            "trust_min",
            "a number in [0, 1]",
        );
        let prior =
            |p: [f64; 2]| p.iter().all(|&x| nonneg(x) && x <= MAX_WEIGHT) && p[0] + p[1] > 0.0;
        need(
            errs,
            prior(self.trust_prior),
            "trust_prior",
            "[a0, b0]: two numbers in [0, 1e12], not both 0",
        );
        need(
            errs,
            prior(self.expect_prior),
            "expect_prior",
            "[a0, b0]: two numbers in [0, 1e12], not both 0",
        );
        need(
            errs,
            nonneg(self.trust_min_evidence) && self.trust_min_evidence <= MAX_WEIGHT,
            "trust_min_evidence",
            "a number in [0, 1e12]",
        );
        need(
            errs,
            pos(self.trust_forgetting) && self.trust_forgetting <= 1.0,
            "trust_forgetting",
            "a number in (0, 1]",
        );
        need(
            errs,
            nonneg(self.first_contact_share) && self.first_contact_share <= 1.0,
            "first_contact_share",
            "a share in [0, 1] (1: one pass, no wary first contact)",
        );
        // Only once λ and the prior are in range is the ceiling meaningful.
        let parts_ok = prior(self.trust_prior)
            && pos(self.trust_forgetting)
            && self.trust_forgetting <= 1.0
            && nonneg(self.trust_min);
        if parts_ok {
            need(
                errs,
                self.trust_min <= self.trust_after_one_kept(),
                "trust_min",
                "a number at most (1 + a0)/(1 + a0 + b0) (2/3 with trust_prior = [1, 1]), the \
                 trust of a UAV that kept its first promise: above it, every UAV that keeps \
                 its promises is filtered after its first task (MODEL.md §7b)",
            );
        }
    }

    /// The formation's tolerances and bounds, the negotiation window and the collision cost.
    fn check_formation(&self, errs: &mut Vec<SettingError>) {
        need(
            errs,
            nonneg(self.value_epsilon),
            "value_epsilon",
            "a finite number ≥ 0",
        );
        need(errs, self.split_max >= 1, "split_max", "an integer ≥ 1");
        need(
            errs,
            self.split_exhaustive_below <= 24,
            "split_exhaustive_below",
            "an integer ≤ 24 (exhaustive splits cost 2^(n−1))",
        );
        need(
            errs,
            nonneg(self.negotiation_window_s),
            "negotiation_window_s",
            "a finite number ≥ 0",
        );
        for (i, &c) in self.collision_cost.iter().enumerate() {
            if !nonneg(c) {
                errs.push(SettingError {
                    key: "collision_cost",
                    index: Some(i),
                    expected: "a finite number ≥ 0",
                });
            }
        }
    }
}

/// Records `key` with what was `expected` unless `ok`.
fn need(errs: &mut Vec<SettingError>, ok: bool, key: &'static str, expected: &'static str) {
    if !ok {
        errs.push(SettingError::new(key, expected));
    }
}

/// A finite number > 0.
fn pos(x: f64) -> bool {
    x.is_finite() && x > 0.0
}

/// A finite number ≥ 0.
fn nonneg(x: f64) -> bool {
    x.is_finite() && x >= 0.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn collision_cost_defaults_to_pairs() {
        let g = GameSettings::default();
        // n(n−1)/2: 1 → 0, 2 → 1, 4 → 6.
        assert_eq!(g.collision_cost_of(1), 0.0);
        assert_eq!(g.collision_cost_of(2), 1.0);
        assert_eq!(g.collision_cost_of(4), 6.0);
        let t = GameSettings {
            collision_cost: vec![0.0, 0.5, 2.0],
            ..g
        };
        assert_eq!(t.collision_cost_of(2), 0.5);
        assert_eq!(t.collision_cost_of(9), 2.0);
    }

    #[test]
    fn the_collision_term_never_outweighs_an_unmet_one() {
        // α5 = 0.1, pairs: 3 members → −0.3; 400 members would be −7 980, held at −L/2 = −500.
        let g = GameSettings::default();
        assert_eq!(g.alpha5, 0.1);
        assert!((g.collision_term(3) + 0.3).abs() < 1e-12);
        assert_eq!(g.collision_term(400), -500.0);
        // The paper's α5 = 0 gives +0.0 (not −0.0), as before the term had a floor.
        let paper = GameSettings { alpha5: 0.0, ..g };
        assert_eq!(paper.collision_term(400).to_bits(), 0.0f64.to_bits());
    }

    #[test]
    fn defaults_are_in_range() {
        assert!(GameSettings::default().check().is_empty());
        let bad = GameSettings {
            alpha1: 0.0,
            min_credit: 2.0,
            ..Default::default()
        };
        let keys: Vec<_> = bad.check().into_iter().map(|e| e.key).collect();
        assert_eq!(keys, ["alpha1", "min_credit"]);
    }
}
