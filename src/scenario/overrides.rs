//! The settings a command line or a Python call puts in place of a scenario's own (`--method`,
//! `--seed`, `--trust`, `--approach`, …), applied in one step through [`Scenario::edited`], so
//! the file a run records (`run.json`'s `scenario`) is the one that ran, the method included.
//!
//! Plain data over the scenario's file types; it never depends on the mission or rendering.

use super::{Approach, Avoidance, CollisionPolicy, Scenario, ScenarioError};
use crate::game::{Method, TrustMode};
use crate::physics::{AirframeName, LevelOfDetail, PhysicsModel};

/// What replaces a scenario's settings; `None` keeps the scenario's.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Overrides {
    /// `game.method`.
    pub method: Option<Method>,
    /// `scenario.seed`.
    pub seed: Option<u64>,
    /// `game.trust`.
    pub trust: Option<TrustMode>,
    /// `mission.approach`.
    pub approach: Option<Approach>,
    /// `mission.collisions`.
    pub collisions: Option<CollisionPolicy>,
    /// `mission.avoidance`.
    pub avoidance: Option<Avoidance>,
    /// `physics.model` (UAVs that name their own model keep it).
    pub model: Option<PhysicsModel>,
    /// `physics.airframe`.
    pub airframe: Option<AirframeName>,
    /// `physics.level_of_detail`.
    pub level_of_detail: Option<LevelOfDetail>,
}

impl Overrides {
    /// Only the method.
    pub fn method(method: Method) -> Overrides {
        Overrides {
            method: Some(method),
            ..Overrides::default()
        }
    }

    /// `s` with every override applied, through its file and checked as a file is: one
    /// [`Scenario::edited`], or `s` itself when nothing is overridden.
    pub fn apply(&self, s: Scenario) -> Result<Scenario, ScenarioError> {
        if *self == Overrides::default() {
            return Ok(s);
        }
        let o = *self;
        s.edited(|f| {
            if let Some(m) = o.method {
                f.game.method = m;
            }
            if let Some(seed) = o.seed {
                f.scenario.seed = seed;
            }
            if let Some(t) = o.trust {
                f.game.trust = t;
            }
            if let Some(a) = o.approach {
                f.mission.approach = a;
            }
            if let Some(c) = o.collisions {
                f.mission.collisions = c;
            }
            if let Some(v) = o.avoidance {
                f.mission.avoidance = v;
            }
            if let Some(m) = o.model {
                f.physics.model = m;
            }
            if let Some(a) = o.airframe {
                f.physics.airframe = a;
            }
            if let Some(l) = o.level_of_detail {
                f.physics.level_of_detail = l;
            }
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_override_lands_in_the_file_the_run_records() {
        let s = super::super::resolve("paper").unwrap();
        let o = Overrides {
            method: Some(Method::Closest),
            seed: Some(99),
            trust: Some(TrustMode::Off),
            ..Overrides::default()
        };
        let edited = o.apply(s.clone()).unwrap();
        assert_eq!(edited.game().method, Method::Closest);
        assert_eq!(edited.seed(), 99);
        assert_eq!(edited.file().game.method, Method::Closest);
        assert_eq!(edited.file().game.trust, TrustMode::Off);
        // Nothing overridden: the scenario itself.
        assert_eq!(
            Overrides::default().apply(s.clone()).unwrap().file(),
            s.file()
        );
    }
}
