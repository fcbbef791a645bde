//! Line of sight in the mission (MODEL.md §8b): the sensor's ray cast, kept per (target, UAV)
//! pair for a control step, and the tally of formed coalitions' members without it. The
//! negotiation's casts are the game's (`game::Channels::with_sight`), once per pair each time.

use super::Mission;
use crate::comms::Sight;
use crate::game::{Channels, Coalition};
use glam::DVec3;
use std::collections::HashMap;

/// The sensor casts of one control step: `(target, UAV)` by fleet and target index → clear.
#[derive(Debug, Default)]
pub(super) struct SightCache {
    tick: u64,
    clear: HashMap<(usize, usize), bool>,
}

impl Mission {
    /// Whether target `k` sees UAV `i`, which is at `at`: always in a world without obstacles,
    /// else by one cast per pair per control step (a UAV moves a few centimetres in one).
    pub(super) fn target_sees(&self, k: usize, i: usize, at: DVec3) -> bool {
        let obstacles = self.scenario.obstacles();
        if obstacles.is_empty() {
            return true;
        }
        let tick = self.world.steps() / self.clock.control_every();
        let mut cache = self
            .sensing
            .sight_cache
            .lock()
            .unwrap_or_else(|e| e.into_inner());
        if cache.tick != tick {
            cache.clear.clear();
            cache.tick = tick;
        }
        let from = self.targets[k].position;
        *cache
            .clear
            .entry((k, i))
            .or_insert_with(|| self.sighted(|| obstacles.line_of_sight(from, at)))
    }

    /// Counts the members of the `formed` coalitions and those of them that lacked sight of
    /// the target or the base in `channels` (nothing in a world without obstacles).
    pub(super) fn tally_sight<'c>(
        &mut self,
        channels: &Channels,
        formed: impl Iterator<Item = &'c Coalition>,
    ) {
        if channels.sight.is_empty() {
            return;
        }
        for c in formed {
            self.totals.formed_members += c.members.len() as u64;
            self.totals.formed_nlos += c
                .members
                .iter()
                .filter(|&&m| channels.sight_of(c.task, m) != Sight::CLEAR)
                .count() as u64;
        }
    }
}
