//! The `[mission]` settings of a scenario: search pattern, approach, collision policy, stopping.
//!
//! Plain settings with their defaults and range checks; they depend on nothing but
//! [`crate::model`], so the mission reads them without the scenario reaching up into the mission.

use crate::model::SettingError;
use serde::{Deserialize, Serialize};

crate::names::closed_set! {
    /// How free UAVs sweep the field.
    #[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
    pub enum SearchPattern {
        /// The field is cut into one angular sector per UAV; each sweeps its sector in arcs spaced
        /// by its sensing footprint, alternating direction (a lawnmower in polar form).
        #[default]
        Lawnmower = "lawnmower",
        /// Each UAV flies to uniform random points of the field, one after another.
        RandomWaypoint = "random_waypoint",
    }
}

crate::names::closed_set! {
    /// Where coalition members fly to serve a target.
    #[derive(Clone, Copy, Debug, Default, PartialEq, Eq, PartialOrd, Ord)]
    pub enum Approach {
        /// Every member flies to the same service point above the target.
        Direct = "direct",
        /// Members take distinct slots on a ring of `slot_radius_m` around the service point.
        #[default]
        Slots = "slots",
    }
}

crate::names::closed_set! {
    /// What a UAV–UAV or UAV–ground contact does.
    #[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
    pub enum CollisionPolicy {
        /// Counted; the UAVs fly on.
        #[default]
        Count = "count",
        /// Counted; a UAV in a collision drops out (its thrust stops) and its coalition re-forms
        /// without it.
        Disable = "disable",
    }
}

crate::names::closed_set! {
    /// How a UAV's desired velocity is adjusted against its neighbours before the controller.
    #[derive(Clone, Copy, Debug, Default, PartialEq, Eq, PartialOrd, Ord)]
    pub enum Avoidance {
        /// Not at all: each UAV flies straight for its setpoint.
        #[default]
        None = "none",
        /// ORCA, optimal reciprocal collision avoidance (the `dodgy_3d` crate), against the
        /// `orca_max_neighbours` nearest UAVs within `orca_neighbour_radius_m`.
        Orca = "orca",
    }
}

/// `[mission]`: how the physics mission runs (MODEL.md §2 in flight).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MissionSettings {
    /// The mission ends at this sim time, seconds, or earlier when every target has been
    /// handled (`end_when_done`).
    pub duration_s: f64,
    /// Stop as soon as every target has appeared and been completed.
    pub end_when_done: bool,
    /// `"lawnmower"` or `"random_waypoint"`.
    pub search: SearchPattern,
    /// `"direct"` or `"slots"`.
    pub approach: Approach,
    /// Radius of the slot ring around the service point, metres.
    pub slot_radius_m: f64,
    /// Height above the target at which members serve it, metres.
    pub service_altitude_m: f64,
    /// A member within this distance of its service point has arrived, metres.
    pub arrival_radius_m: f64,
    /// Once every member has arrived, the task is executed after they have held their service
    /// points this long, seconds (0: at the last arrival).
    pub service_time_s: f64,
    /// `"count"` or `"disable"`.
    pub collisions: CollisionPolicy,
    /// With `collisions = "disable"`, only a contact whose relative speed at impact exceeds this
    /// disables the UAVs in it, m/s (0: every contact; a slower graze is counted only).
    pub disable_above_mps: f64,
    /// `"none"` or `"orca"`: how desired velocities are adjusted against neighbours.
    pub avoidance: Avoidance,
    /// ORCA's time horizon: collisions within this many seconds are avoided.
    pub orca_time_horizon_s: f64,
    /// ORCA considers UAVs whose hulls are within this of a UAV's hull, metres.
    pub orca_neighbour_radius_m: f64,
    /// … and at most this many of them, the nearest.
    pub orca_max_neighbours: u32,
    /// A near miss: two UAV hulls closer than this without touching, metres.
    pub safety_distance_m: f64,
    /// Proposals reach UAVs within this distance of the leader, metres (0: unlimited, the
    /// paper's broadcast).
    pub comms_range_m: f64,
    /// UAVs holding less than `replenish_below` of what they started with of some resource type
    /// fly back to the base and refill.
    pub replenish: bool,
    /// Fraction of its starting amount of a type under which a UAV goes to replenish.
    pub replenish_below: f64,
    /// A UAV farther than this outside the field (horizontally) or its altitude band is
    /// reported as having left the field, metres.
    pub field_margin_m: f64,
    /// Interval between rows of `timeseries.csv`, seconds.
    pub timeseries_interval_s: f64,
    /// Interval between the samples of `trajectories.csv` (each UAV's position, velocity,
    /// state and task), seconds.
    pub trajectory_interval_s: f64,
    /// A target whose coalitions fell short or were released this many times is abandoned (an
    /// event says so).
    pub max_attempts_per_target: u32,
    /// Waiting leaders are retried at least this often, seconds, besides whenever a UAV
    /// becomes free (MODEL.md §2c).
    pub retry_interval_s: f64,
    /// A member that has not come 1 m closer to its service point in this long is stuck,
    /// seconds (MODEL.md §2c).
    pub stuck_after_s: f64,
    /// Where the world has obstacles (MODEL.md §8b): the distance search and service paths
    /// keep from walls and roofs, metres. UAVs cruise above the tallest roof plus this. Written
    /// only when it is not the default, so a scenario without obstacles records the same bytes
    /// as before it existed.
    #[serde(skip_serializing_if = "is_default_clearance")]
    pub obstacle_clearance_m: f64,
}

/// The default `obstacle_clearance_m`, metres.
pub const OBSTACLE_CLEARANCE_M: f64 = 5.0;

fn is_default_clearance(x: &f64) -> bool {
    *x == OBSTACLE_CLEARANCE_M
}

impl Default for MissionSettings {
    fn default() -> Self {
        MissionSettings {
            duration_s: 600.0,
            end_when_done: true,
            search: SearchPattern::Lawnmower,
            approach: Approach::Slots,
            slot_radius_m: 8.0,
            service_altitude_m: 20.0,
            arrival_radius_m: 1.5,
            service_time_s: 2.0,
            collisions: CollisionPolicy::Count,
            disable_above_mps: 0.0,
            avoidance: Avoidance::None,
            orca_time_horizon_s: 2.0,
            orca_neighbour_radius_m: 15.0,
            orca_max_neighbours: 10,
            safety_distance_m: 2.0,
            comms_range_m: 0.0,
            replenish: false,
            replenish_below: 0.2,
            field_margin_m: 50.0,
            timeseries_interval_s: 1.0,
            trajectory_interval_s: 1.0,
            max_attempts_per_target: 10,
            retry_interval_s: 15.0,
            stuck_after_s: 20.0,
            obstacle_clearance_m: OBSTACLE_CLEARANCE_M,
        }
    }
}

impl MissionSettings {
    /// The clearance ORCA keeps around each UAV's hull, metres: half the safety distance, so
    /// two UAVs that both do their part keep their hulls a safety distance apart.
    pub fn orca_margin_m(&self) -> f64 {
        0.5 * self.safety_distance_m
    }

    /// Every out-of-range setting, in declaration order.
    pub fn check(&self) -> Vec<SettingError> {
        let mut errs = Vec::new();
        let positive = |x: f64| x.is_finite() && x > 0.0;
        let non_negative = |x: f64| x.is_finite() && x >= 0.0;
        if !positive(self.duration_s) {
            errs.push(("duration_s", "a finite number > 0").into());
        }
        for (key, x) in [
            ("slot_radius_m", self.slot_radius_m),
            ("service_altitude_m", self.service_altitude_m),
            ("safety_distance_m", self.safety_distance_m),
            ("service_time_s", self.service_time_s),
            ("comms_range_m", self.comms_range_m),
            ("field_margin_m", self.field_margin_m),
            ("disable_above_mps", self.disable_above_mps),
            ("obstacle_clearance_m", self.obstacle_clearance_m),
        ] {
            if !non_negative(x) {
                errs.push((key, "a finite number ≥ 0").into());
            }
        }
        if !positive(self.arrival_radius_m) {
            errs.push(("arrival_radius_m", "a finite number > 0").into());
        }
        if !(self.replenish_below.is_finite() && (0.0..1.0).contains(&self.replenish_below)) {
            errs.push(("replenish_below", "a fraction in [0, 1)").into());
        }
        if !positive(self.timeseries_interval_s) {
            errs.push(("timeseries_interval_s", "a finite number > 0").into());
        }
        if !positive(self.trajectory_interval_s) {
            errs.push(("trajectory_interval_s", "a finite number > 0").into());
        }
        if !(positive(self.orca_time_horizon_s) && self.orca_time_horizon_s <= 60.0) {
            errs.push(("orca_time_horizon_s", "seconds in (0, 60]").into());
        }
        if !(positive(self.orca_neighbour_radius_m) && self.orca_neighbour_radius_m <= 1000.0) {
            errs.push(("orca_neighbour_radius_m", "metres in (0, 1000]").into());
        }
        if !(positive(self.retry_interval_s) && self.retry_interval_s <= 1e6) {
            errs.push(("retry_interval_s", "seconds in (0, 1e6]").into());
        }
        if !(positive(self.stuck_after_s) && self.stuck_after_s <= 1e6) {
            errs.push(("stuck_after_s", "seconds in (0, 1e6]").into());
        }
        if !(1..=64).contains(&self.orca_max_neighbours) {
            errs.push(("orca_max_neighbours", "an integer in 1..=64").into());
        }
        if self.max_attempts_per_target == 0 {
            errs.push(("max_attempts_per_target", "an integer ≥ 1").into());
        }
        errs
    }
}

#[cfg(test)]
mod tests {
    use super::MissionSettings;

    #[test]
    fn a_trajectory_interval_must_be_a_positive_number() {
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            let m = MissionSettings {
                trajectory_interval_s: bad,
                ..MissionSettings::default()
            };
            let keys: Vec<&str> = m.check().iter().map(|e| e.key).collect();
            assert_eq!(keys, ["trajectory_interval_s"], "{bad}");
        }
        assert!(MissionSettings::default().check().is_empty());
    }
}
