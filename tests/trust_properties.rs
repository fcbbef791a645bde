//! Properties of trust (MODEL.md §7b): it stays in (0, 1) for any evidence, forgetting and
//! positive prior, and the expected share in [0, 1]; and for any `trust_min` the checker
//! accepts (at most the trust of one kept promise), a UAV that always delivers is never
//! filtered.

use covey::game::{GameSettings, TrustMode};
use covey::model::Trust;
use proptest::prelude::*;

proptest! {
    #[test]
    fn trust_stays_between_zero_and_one(
        steps in prop::collection::vec((0.0f64..=1.0, any::<bool>()), 0..200),
        lambda in 0.01f64..=1.0,
        a in 0.01f64..10.0,
        b in 0.01f64..10.0,
    ) {
        let mut t = Trust::default();
        for (o, blamed) in steps {
            let w = if blamed { 0.0 } else { o };
            t = t.observed(o, w, lambda);
            let v = t.value([a, b]);
            prop_assert!(v > 0.0 && v < 1.0, "t = {v} for {t:?}");
            let e = t.expected().expect("observed");
            prop_assert!((0.0..=1.0).contains(&e), "t̂ = {e} for {t:?}");
            prop_assert!(t.s >= 0.0 && t.f >= 0.0 && t.d <= t.evidence() + 1e-9);
        }
    }

    #[test]
    fn a_uav_that_always_delivers_is_never_filtered_under_an_accepted_trust_min(
        trust_min in 0.0f64..=1.0,
        lambda in 0.05f64..=1.0,
        a in 0.1f64..5.0,
        b in 0.1f64..5.0,
        kept in 1usize..300,
        mode in prop::sample::select(vec![TrustMode::Filter, TrustMode::Expect]),
    ) {
        let g = GameSettings {
            trust: mode,
            trust_min,
            trust_forgetting: lambda,
            trust_prior: [a, b],
            ..GameSettings::default()
        };
        let rejected = g.check().iter().any(|e| e.key == "trust_min");
        prop_assert_eq!(rejected, trust_min > g.trust_after_one_kept());
        prop_assume!(!rejected);
        let mut t = Trust::default();
        prop_assert!(g.trusted(t), "never observed: never filtered");
        for k in 1..=kept {
            t = t.observed(1.0, 1.0, lambda);
            prop_assert!(g.trusted(t), "filtered after {} kept promises: t = {}", k, g.trust_of(t));
        }
    }
}

/// The checker's bound with the defaults (MODEL.md §7b): above 2/3, the trust of a UAV that
/// kept its first promise, `trust_min` is rejected; the ceiling a UAV that always delivers
/// tends to (11/12) is above it.
#[test]
fn the_checker_rejects_a_trust_min_above_one_kept_promise() {
    let g = GameSettings::default();
    assert!((g.trust_ceiling() - 11.0 / 12.0).abs() < 1e-12);
    assert!((g.trust_after_one_kept() - 2.0 / 3.0).abs() < 1e-12);
    let with = |trust_min: f64| GameSettings {
        trust_min,
        ..GameSettings::default()
    };
    assert!(with(0.666).check().is_empty());
    assert!(with(2.0 / 3.0).check().is_empty());
    let e = with(0.7).check();
    assert_eq!(e.len(), 1);
    assert_eq!(e[0].key, "trust_min");
    assert!(
        e[0].expected.contains("kept its first promise"),
        "{}",
        e[0].expected
    );
}
