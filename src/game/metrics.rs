//! The efficiency factor and the per-resource coverage table of the paper's Table 1
//! (MODEL.md §9).

use crate::model::{ResourceType, Task, Uav};
use serde::Serialize;

/// One row of Table 1: a required resource type of a task.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CoverageRow {
    /// Index of the resource type.
    pub resource: usize,
    /// `R_k^j = Σ_{i ∈ S_k} r_i^j`: available in the coalition.
    pub available: f64,
    /// `τ_k^j`: required.
    pub required: f64,
    /// `R ≥ τ` (for a non-consumable: some member has it).
    pub covers: bool,
    /// `R / τ` (for a non-consumable: 1 when covered, else 0).
    pub ratio: f64,
    /// Whether the type is consumed (false: a capability, held or not, which a ratio does not
    /// describe).
    pub consumable: bool,
}

/// Table 1's rows for `members` on `task`, one per required type.
pub fn coverage_table(
    task: &Task,
    members: &[&Uav],
    resources: &[ResourceType],
) -> Vec<CoverageRow> {
    task.required_types()
        .map(|j| {
            let available: f64 = members.iter().map(|u| u.resources[j]).sum();
            let required = task.requirement[j];
            let (covers, ratio) = if resources[j].consumable {
                (available >= required, available / required)
            } else {
                let has = available > 0.0;
                (has, if has { 1.0 } else { 0.0 })
            };
            CoverageRow {
                resource: j,
                available,
                required,
                covers,
                ratio,
                consumable: resources[j].consumable,
            }
        })
        .collect()
}

/// `E.F. = (1/|J_k|) Σ_{j ∈ J_k} R_k^j / τ_k^j` (paper §IV; a non-consumable type counts 1 when
/// covered, 0 when not). 0 for a task with no requirement.
pub fn efficiency_factor(task: &Task, members: &[&Uav], resources: &[ResourceType]) -> f64 {
    let rows = coverage_table(task, members, resources);
    if rows.is_empty() {
        return 0.0;
    }
    rows.iter().map(|r| r.ratio).sum::<f64>() / rows.len() as f64
}

#[cfg(test)]
mod tests {
    use super::super::fixtures::*;
    use super::*;

    /// Members U1, U2 on τ = [2, 1]: R = [2.5, 1], ratios 1.25 and 1 → E.F. = 1.125.
    #[test]
    fn efficiency_factor_by_hand() {
        let (r, u, t) = (resources(), uavs(), task());
        let rows = coverage_table(&t, &[&u[0], &u[1]], &r);
        assert_eq!(rows.len(), 2);
        assert!(rows.iter().all(|r| r.covers));
        assert!((efficiency_factor(&t, &[&u[0], &u[1]], &r) - 1.125).abs() < 1e-12);
        // U1 alone: R = [1, 0] → ratios 0.5, 0 → 0.25, not covering.
        assert!((efficiency_factor(&t, &[&u[0]], &r) - 0.25).abs() < 1e-12);
    }
}
