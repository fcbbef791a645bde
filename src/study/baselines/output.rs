//! The baselines study's outputs: `raw.csv`, `summary.csv`, `report.md` and the `completion`
//! plot (deterministic), and the wall-clock `timings.csv`.

use super::{BaselinesConfig, BaselinesRecord, BaselinesTiming, Size};
use crate::study::plot::{Line, LinePlot, Series};
use crate::study::stats::summary;
use crate::study::{write_csv, write_output, StudyError};
use serde::{Deserialize, Serialize};
use statrs::distribution::{Binomial, DiscreteCDF};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// One row of `raw.csv`: one method on one instance.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct RawRow {
    /// Run index.
    pub run: usize,
    /// UAVs.
    pub uavs: usize,
    /// Tasks.
    pub tasks: usize,
    /// Instance number within the size.
    pub replicate: usize,
    /// Method name.
    pub method: String,
    /// Tasks whose coalition formed and covers.
    pub covered: usize,
    /// `covered / tasks`.
    pub completion: f64,
    /// `1 − surplus / contributed` over the covering coalitions (empty with none).
    pub resource_use: Option<f64>,
    /// Members per covering coalition (empty with none).
    pub members_per_covered: Option<f64>,
    /// Σ member–target distance over the covering coalitions, metres.
    pub distance_m: f64,
    /// The bound's `covered / tasks`.
    pub bound_completion: f64,
    /// The bound is the proven optimum.
    pub bound_optimal: bool,
    /// `bound_completion − completion`.
    pub gap_to_bound: f64,
}

/// One row of `summary.csv`: one method at one size.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct SummaryRow {
    /// UAVs.
    pub uavs: usize,
    /// Tasks.
    pub tasks: usize,
    /// Method name.
    pub method: String,
    /// Instances.
    pub runs: usize,
    /// Mean completion.
    pub completion: f64,
    /// Its sample standard deviation.
    pub completion_sd: f64,
    /// Half-width of its 95 % interval (Student's t).
    pub completion_ci95: f64,
    /// Mean resource use over the instances with a covering coalition.
    pub resource_use: Option<f64>,
    /// Mean members per covering coalition.
    pub members_per_covered: Option<f64>,
    /// Mean Σ member–target distance, metres.
    pub distance_m: f64,
    /// Mean gap to the bound.
    pub gap_to_bound: f64,
    /// Mean bound completion.
    pub bound_completion: f64,
    /// Share of instances whose bound is proven optimal.
    pub bound_optimal_share: f64,
    /// Instances where this method covers more tasks than the reference (the first method).
    pub wins: usize,
    /// Instances where it covers fewer.
    pub losses: usize,
    /// Two-sided sign test p-value against the reference (ties dropped; empty for the
    /// reference itself).
    pub sign_p: Option<f64>,
}

/// One row of `timings.csv` (wall-clock, not reproducible).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TimingRow {
    /// Run index.
    pub run: usize,
    /// UAVs.
    pub uavs: usize,
    /// Tasks.
    pub tasks: usize,
    /// Method name, or `bound`.
    pub method: String,
    /// Microseconds.
    pub time_us: f64,
}

/// Two-sided sign test of `wins` against `losses` (ties dropped): the probability under
/// Binomial(n, ½) of a split at least as uneven.
pub fn sign_test(wins: usize, losses: usize) -> f64 {
    let n = (wins + losses) as u64;
    if n == 0 {
        return 1.0;
    }
    let k = wins.min(losses) as u64;
    let b = Binomial::new(0.5, n).expect("p = 0.5 is a probability");
    (2.0 * b.cdf(k)).min(1.0)
}

fn mean(xs: &[f64]) -> f64 {
    if xs.is_empty() {
        0.0
    } else {
        xs.iter().sum::<f64>() / xs.len() as f64
    }
}

/// Every deterministic output.
pub(super) fn write(
    config: &BaselinesConfig,
    records: &[BaselinesRecord],
    dir: &Path,
) -> Result<Vec<PathBuf>, StudyError> {
    let mut raw = Vec::new();
    for (run, r) in records.iter().enumerate() {
        let tasks = r.size.tasks as f64;
        let bound = r.bound.covered as f64 / tasks;
        for m in &r.methods {
            let completion = m.covered as f64 / tasks;
            raw.push(RawRow {
                run,
                uavs: r.size.uavs,
                tasks: r.size.tasks,
                replicate: r.replicate,
                method: m.method.clone(),
                covered: m.covered,
                completion,
                resource_use: m.resource_use,
                members_per_covered: m.members_per_covered,
                distance_m: m.distance_m,
                bound_completion: bound,
                bound_optimal: r.bound.optimal,
                gap_to_bound: bound - completion,
            });
        }
    }
    let sizes: Vec<Size> = config.sizes.clone();
    let names: Vec<String> = config
        .methods
        .iter()
        .map(|m| m.name().to_string())
        .collect();
    let mut rows = Vec::new();
    for size in &sizes {
        let of_size: Vec<&BaselinesRecord> = records.iter().filter(|r| r.size == *size).collect();
        for (k, name) in names.iter().enumerate() {
            let cells: Vec<(&super::MethodResult, &BaselinesRecord)> = of_size
                .iter()
                .filter_map(|r| r.methods.get(k).map(|m| (m, *r)))
                .collect();
            let completion: Vec<f64> = cells
                .iter()
                .map(|(m, r)| m.covered as f64 / r.size.tasks as f64)
                .collect();
            let s = summary(&completion);
            let some = |f: &dyn Fn(&super::MethodResult) -> Option<f64>| {
                let v: Vec<f64> = cells.iter().filter_map(|(m, _)| f(m)).collect();
                (!v.is_empty()).then(|| mean(&v))
            };
            let (mut wins, mut losses) = (0, 0);
            for (m, r) in &cells {
                let reference = r.methods[0].covered;
                wins += usize::from(m.covered > reference);
                losses += usize::from(m.covered < reference);
            }
            let bound: Vec<f64> = cells
                .iter()
                .map(|(_, r)| r.bound.covered as f64 / r.size.tasks as f64)
                .collect();
            rows.push(SummaryRow {
                uavs: size.uavs,
                tasks: size.tasks,
                method: name.clone(),
                runs: cells.len(),
                completion: s.mean,
                completion_sd: s.sd,
                completion_ci95: s.ci95,
                resource_use: some(&|m| m.resource_use),
                members_per_covered: some(&|m| m.members_per_covered),
                distance_m: mean(&cells.iter().map(|(m, _)| m.distance_m).collect::<Vec<_>>()),
                gap_to_bound: mean(&bound) - s.mean,
                bound_completion: mean(&bound),
                bound_optimal_share: mean(
                    &cells
                        .iter()
                        .map(|(_, r)| f64::from(u8::from(r.bound.optimal)))
                        .collect::<Vec<_>>(),
                ),
                wins,
                losses,
                sign_p: (k > 0).then(|| sign_test(wins, losses)),
            });
        }
    }
    let mut out = vec![
        write_csv(dir, "raw.csv", &raw)?,
        write_csv(dir, "summary.csv", &rows)?,
    ];
    out.push(write_output(dir, "report.md", &report(config, &rows))?);
    out.extend(plot(config, &rows).write(dir, "completion")?);
    Ok(out)
}

/// `report.md`: one line per size (who wins, by how much, with p), then the table.
fn report(config: &BaselinesConfig, rows: &[SummaryRow]) -> String {
    let mut md = String::new();
    let reference = config.methods[0].name();
    for size in &config.sizes {
        let at: Vec<&SummaryRow> = rows
            .iter()
            .filter(|r| r.uavs == size.uavs && r.tasks == size.tasks)
            .collect();
        let mut ranked = at.clone();
        ranked.sort_by(|a, b| b.completion.total_cmp(&a.completion));
        let (Some(first), Some(second)) = (ranked.first(), ranked.get(1)) else {
            continue;
        };
        let against = |r: &SummaryRow| {
            r.sign_p
                .map(|p| {
                    format!(
                        "; against {reference}: {}–{} (sign test p = {p:.3})",
                        r.wins, r.losses
                    )
                })
                .unwrap_or_default()
        };
        let _ = writeln!(
            md,
            "- **{}×{}**: {} first ({:.3} completion), {:+.3} over {} ({:.3}){}; bound {:.3}.",
            size.uavs,
            size.tasks,
            first.method,
            first.completion,
            first.completion - second.completion,
            second.method,
            second.completion,
            against(first),
            first.bound_completion,
        );
    }
    let _ = writeln!(
        md,
        "\n# covey study baselines\n\n{} instances per size (study seed {}), every method from the \
         same leaders on the same instance; the bound is the coverage MILP (at most {} nodes; \
         `bound_optimal_share` says how often it was proven). Paired sign tests against \
         `{reference}`, ties dropped.\n",
        config.seeds, config.seed, config.bound_nodes
    );
    let _ = writeln!(
        md,
        "| size | method | completion (± 95 %) | resource use | members/covered | distance m | gap to bound | wins–losses | p |\n|---|---|---:|---:|---:|---:|---:|---:|---:|"
    );
    let opt = |v: Option<f64>| v.map_or("–".into(), |v| format!("{v:.3}"));
    for r in rows {
        let _ = writeln!(
            md,
            "| {}×{} | {} | {:.3} ± {:.3} | {} | {} | {:.0} | {:.3} | {}–{} | {} |",
            r.uavs,
            r.tasks,
            r.method,
            r.completion,
            r.completion_ci95,
            opt(r.resource_use),
            r.members_per_covered
                .map_or("–".into(), |v| format!("{v:.2}")),
            r.distance_m,
            r.gap_to_bound,
            r.wins,
            r.losses,
            opt(r.sign_p),
        );
    }
    let _ = writeln!(
        md,
        "\n`completion.png`/`.svg`: mean completion (95 % interval) against the number of tasks \
         of each size (x: UAVs × tasks where two sizes share a task count), one line per method, the exact bound dashed. \
         Formation times: `timings.csv` (wall-clock, not reproducible)."
    );
    md
}

/// Completion against size, one line per method.
fn plot(config: &BaselinesConfig, rows: &[SummaryRow]) -> LinePlot {
    let mut tasks: Vec<usize> = config.sizes.iter().map(|s| s.tasks).collect();
    tasks.sort_unstable();
    let unique = tasks.windows(2).all(|w| w[0] != w[1]);
    let x = |r: &SummaryRow| {
        if unique {
            r.tasks as f64
        } else {
            (r.uavs * r.tasks) as f64
        }
    };
    let mut by_method: BTreeMap<usize, Series> = BTreeMap::new();
    for r in rows {
        let k = config
            .methods
            .iter()
            .position(|m| m.name() == r.method)
            .unwrap_or(0);
        let s = by_method.entry(k).or_insert_with(|| Series {
            name: r.method.clone(),
            markers: true,
            color: Some(k),
            ..Default::default()
        });
        s.points.push((x(r), r.completion));
        s.errors.push((
            x(r),
            r.completion - r.completion_ci95,
            r.completion + r.completion_ci95,
        ));
    }
    let mut series: Vec<Series> = by_method.into_values().collect();
    // The bound is the same for every method: drawn once, from the reference's rows.
    let reference = config.methods[0].name();
    series.push(Series {
        name: "exact bound".into(),
        points: rows
            .iter()
            .filter(|r| r.method == reference)
            .map(|r| (x(r), r.bound_completion))
            .collect(),
        line: Line::Fit,
        color: Some(config.methods.len()),
        ..Default::default()
    });
    LinePlot {
        x_label: if unique {
            "tasks".into()
        } else {
            "UAVs × tasks".into()
        },
        y_label: "task completion".into(),
        series,
        x_integer: true,
        ..Default::default()
    }
}

/// `timings.csv`: each run's formation time per method and the bound's solve time.
pub(super) fn timings(
    config: &BaselinesConfig,
    records: &[BaselinesRecord],
    timings: &[Option<BaselinesTiming>],
    dir: &Path,
) -> Result<Vec<PathBuf>, StudyError> {
    let mut rows = Vec::new();
    for (run, (r, t)) in records.iter().zip(timings).enumerate() {
        let Some(t) = t else { continue };
        for (m, &us) in config.methods.iter().zip(&t.formation_us) {
            rows.push(TimingRow {
                run,
                uavs: r.size.uavs,
                tasks: r.size.tasks,
                method: m.name().into(),
                time_us: us,
            });
        }
        rows.push(TimingRow {
            run,
            uavs: r.size.uavs,
            tasks: r.size.tasks,
            method: "bound".into(),
            time_us: t.bound_us,
        });
    }
    Ok(vec![write_csv(dir, "timings.csv", &rows)?])
}

#[cfg(test)]
mod tests {
    use super::sign_test;

    /// By hand: 9 wins 1 loss is 2·(1 + 10)/1024 = 0.021484375; even splits are 1.
    #[test]
    fn the_sign_test_by_hand() {
        assert!((sign_test(9, 1) - 22.0 / 1024.0).abs() < 1e-12);
        assert!((sign_test(1, 9) - 22.0 / 1024.0).abs() < 1e-12);
        assert_eq!(sign_test(5, 5), 1.0);
        assert_eq!(sign_test(0, 0), 1.0);
    }
}
