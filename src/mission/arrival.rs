//! Arrival at the service points: which flying members have reached theirs (or, under ORCA
//! with the `direct` approach, the cluster around a member already there), and what arriving
//! does.

use super::{Approach, Mission, MissionEvent, UavActivity};
use crate::model::TaskId;
use crate::scenario::Avoidance;

/// A member that reached its service point.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct Arrival {
    task: TaskId,
    uav: usize,
}

impl Mission {
    /// The tasks whose service points the last control step placed and whose coalition is
    /// agreed, in that order: the ones whose members fly or serve.
    pub(super) fn agreed_tasks(&self) -> impl Iterator<Item = (TaskId, &super::ActiveTask)> + '_ {
        self.buffers.controlled_tasks.iter().filter_map(|&task| {
            self.active
                .get(&task)
                .filter(|a| a.coalition.is_some())
                .map(|a| (task, a))
        })
    }

    /// Members that reached their service points, task by task. With `direct`, members share
    /// one point and cannot all reach it: a member has arrived once inside the ball the whole
    /// coalition packs into (hull diameter × ∛n) plus the arrival radius.
    pub(super) fn arrivals(&self) -> Vec<Arrival> {
        let radius = self.scenario.mission().arrival_radius_m;
        let mut out = Vec::new();
        for (task, a) in self.agreed_tasks() {
            let tolerance = match self.scenario.mission().approach {
                Approach::Direct => {
                    let r_max = a
                        .members
                        .iter()
                        .map(|m| self.scenario.fleet()[self.uav_index[m]].radius_m)
                        .fold(0.0, f64::max);
                    radius + 2.0 * r_max * (a.members.len() as f64).cbrt()
                }
                Approach::Slots => radius,
            };
            // Under ORCA several `direct` members cannot all reach one point: each keeps
            // `orca_margin_m` around its hull. A member also arrives by joining the cluster:
            // within the arrival radius of the spacing ORCA keeps from a member that has
            // already arrived.
            let cluster = self.scenario.mission().approach == Approach::Direct
                && self.scenario.mission().avoidance == Avoidance::Orca;
            let served: Vec<usize> = if cluster {
                a.members
                    .iter()
                    .map(|m| self.uav_index[m])
                    .filter(|&i| self.uavs[i].activity == UavActivity::Serving(task))
                    .collect()
            } else {
                Vec::new()
            };
            let margin = self.scenario.mission().orca_margin_m();
            let spacing = |i: usize, j: usize| {
                self.world.uav_hull_radius_m(i)
                    + self.world.uav_hull_radius_m(j)
                    + 2.0 * margin
                    + radius
            };
            for &m in &a.members {
                let i = self.uav_index[&m];
                if self.uavs[i].activity != UavActivity::Flying(task) {
                    continue;
                }
                let p = self.world.uav_position(i);
                if p.distance(self.buffers.service[i]) <= tolerance
                    || served
                        .iter()
                        .any(|&j| p.distance(self.world.uav_position(j)) <= spacing(i, j))
                {
                    out.push(Arrival { task, uav: i });
                }
            }
        }
        out
    }

    /// The member serves; when it is the last to arrive, the service time starts.
    pub(super) fn arrive(&mut self, t: f64, arrival: Arrival) {
        let Arrival { task, uav: i } = arrival;
        self.uavs[i].activity = UavActivity::Serving(task);
        let id = self.uavs[i].uav.id;
        self.out
            .log
            .push(t, MissionEvent::Arrival { task, uav: id });
        if let Some(a) = self.active.get_mut(&task) {
            a.arrived.insert(id);
            if a.members.iter().all(|m| a.arrived.contains(m)) {
                a.all_arrived_s.get_or_insert(t);
            }
        }
    }
}
