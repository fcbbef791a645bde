//! Why a mission stops early.

use crate::comms::CommsError;
use crate::game::GameError;
use crate::model::{TaskId, UavId};

/// Why a mission stopped early.
#[derive(Debug, thiserror::Error)]
pub enum MissionError {
    /// A formation failed (a game error: an inconsistent problem, a solver failure).
    #[error("at t = {t_s:.3} s, forming the coalition of task {task}: {source}")]
    Game {
        /// Sim time.
        t_s: f64,
        /// The first task of the negotiation.
        task: TaskId,
        /// What failed.
        #[source]
        source: GameError,
    },
    /// The relay beamforming of an agreed coalition could not be solved.
    #[error("at t = {t_s:.3} s, beamforming the relays of task {task}: {source}")]
    Beamforming {
        /// Sim time.
        t_s: f64,
        /// The task whose coalition was agreed.
        task: TaskId,
        /// What failed.
        #[source]
        source: CommsError,
    },
    /// A UAV's body state went non-finite in the physics (Rapier quarantined it): the run stops
    /// with everything up to then, rather than fly on with a fleet that cannot move (issue 28).
    #[error(
        "at t = {t_s:.3} s, UAV {uav}'s body state went non-finite and Rapier quarantined it: \
         a mass, inertia or gain far outside real airframes (docs/scenarios.md, limits) or a \
         solver blow-up; the run stops here"
    )]
    NonFinite {
        /// Sim time.
        t_s: f64,
        /// The first such UAV.
        uav: UavId,
    },
    /// A target's position or velocity went non-finite (a motion far outside the checked
    /// bounds, issue 44, case 1): the run stops with everything up to then.
    #[error(
        "at t = {t_s:.3} s, target {task}'s position or velocity went non-finite: a motion far \
         outside scenario::limits::MAX_SPEED_MPS; the run stops here"
    )]
    TargetNonFinite {
        /// Sim time.
        t_s: f64,
        /// The target's task.
        task: TaskId,
    },
    /// A coalition's members could not be given their service slots (a non-finite position).
    #[error("at t = {t_s:.3} s, assigning the service slots of task {task}: {source}")]
    Slots {
        /// Sim time.
        t_s: f64,
        /// The task.
        task: TaskId,
        /// What was not finite.
        #[source]
        source: super::slots::NonFinitePoint,
    },
    /// The time a run was asked to end at is not a finite number ≥ 0 (a NaN would never end it
    /// by duration).
    #[error("the run's end time must be a finite number of seconds ≥ 0, not {until_s}")]
    BadUntil {
        /// What was asked.
        until_s: f64,
    },
}
