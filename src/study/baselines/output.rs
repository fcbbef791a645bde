//! The baselines study's outputs: `raw.csv`, `summary.csv`, `report.md` and the `completion`
//! plot (deterministic), and the wall-clock `timings.csv`.

use super::{BaselinesConfig, BaselinesRecord, BaselinesTiming, Size};
use crate::study::plot::{Line, LinePlot, Series};
use crate::study::stats::{summary, wilson_ci95};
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
    /// The bound's proven `dual_bound / tasks`: no assignment completes more (the optimum when
    /// `bound_optimal`).
    pub bound_completion: f64,
    /// The solver's best assignment, `incumbent / tasks`.
    pub bound_incumbent_completion: f64,
    /// The bound is the proven optimum (incumbent = dual bound).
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
    /// What the method is (`Method::origin`): where it comes from, what it optimises.
    pub origin: String,
    /// Mean completion (tasks covered over tasks, pooled: every instance of a size has the same
    /// task count).
    pub completion: f64,
    /// Sample standard deviation of the instances' completions.
    pub completion_sd: f64,
    /// Lower end of the Wilson 95 % interval of the pooled completion (covered of all tasks).
    pub completion_low: f64,
    /// Its upper end (inside [0, 1] by construction).
    pub completion_high: f64,
    /// Mean resource use over the instances with a covering coalition.
    pub resource_use: Option<f64>,
    /// Mean members per covering coalition.
    pub members_per_covered: Option<f64>,
    /// Mean Σ member–target distance, metres.
    pub distance_m: f64,
    /// Mean gap to the bound.
    pub gap_to_bound: f64,
    /// Mean bound completion (proven dual bounds).
    pub bound_completion: f64,
    /// Instances whose bound is not proven optimal (its dual bound counts).
    pub bound_unproven: usize,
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
        let bound = r.bound.completion();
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
                bound_incumbent_completion: r.bound.incumbent as f64 / tasks,
                bound_optimal: r.bound.optimal,
                gap_to_bound: bound - completion,
            });
        }
    }
    let sizes: Vec<Size> = config.sizes.clone();
    let names: Vec<(String, &str)> = config
        .methods
        .iter()
        .map(|m| (m.name().to_string(), m.origin()))
        .collect();
    let mut rows = Vec::new();
    for size in &sizes {
        let of_size: Vec<&BaselinesRecord> = records.iter().filter(|r| r.size == *size).collect();
        for (k, (name, origin)) in names.iter().enumerate() {
            let cells: Vec<(&super::MethodResult, &BaselinesRecord)> = of_size
                .iter()
                .filter_map(|r| r.methods.get(k).map(|m| (m, *r)))
                .collect();
            let completion: Vec<f64> = cells
                .iter()
                .map(|(m, r)| m.covered as f64 / r.size.tasks as f64)
                .collect();
            let s = summary(&completion);
            let covered: usize = cells.iter().map(|(m, _)| m.covered).sum();
            let wilson = wilson_ci95(covered as u64, (cells.len() * size.tasks) as u64);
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
            let bound: Vec<f64> = cells.iter().map(|(_, r)| r.bound.completion()).collect();
            rows.push(SummaryRow {
                uavs: size.uavs,
                tasks: size.tasks,
                method: name.clone(),
                runs: cells.len(),
                origin: (*origin).to_string(),
                completion: s.mean,
                completion_sd: s.sd,
                completion_low: wilson.map_or(0.0, |w| w.low),
                completion_high: wilson.map_or(1.0, |w| w.high),
                resource_use: some(&|m| m.resource_use),
                members_per_covered: some(&|m| m.members_per_covered),
                distance_m: mean(&cells.iter().map(|(m, _)| m.distance_m).collect::<Vec<_>>()),
                gap_to_bound: mean(&bound) - s.mean,
                bound_completion: mean(&bound),
                bound_unproven: cells.iter().filter(|(_, r)| !r.bound.optimal).count(),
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

/// A p-value as a table shows it: three decimals, `< 0.001` below.
fn p_text(p: f64) -> String {
    if p < 0.001 {
        "p < 0.001".into()
    } else {
        format!("p = {p:.3}")
    }
}

/// The bound of a size's rows, as the report writes it: its mean completion and how many of the
/// instances' bounds are not proven (their dual bound counts).
fn bound_text(r: &SummaryRow) -> String {
    if r.bound_unproven == 0 {
        format!(
            "{:.3}, proven optimal on all {}",
            r.bound_completion, r.runs
        )
    } else {
        format!(
            "{:.3}†, not proven on {} of {} (their dual bound counts)",
            r.bound_completion, r.bound_unproven, r.runs
        )
    }
}

/// A warning when the first and second methods' 95 % completion intervals overlap and they do
/// not tie: the instances run do not resolve the difference (with how many would); the sign
/// test beside it is the paired comparison. Empty otherwise.
fn overlap(first: &SummaryRow, second: &SummaryRow, instances: usize) -> String {
    let half = |r: &SummaryRow| 0.5 * (r.completion_high - r.completion_low);
    let (h, effect) = (
        half(first) + half(second),
        first.completion - second.completion,
    );
    // A tie (`+0.000`) says itself.
    if h <= effect || effect <= 0.0 {
        return String::new();
    }
    let more = match crate::study::stats::seeds_to_resolve(instances, h, effect) {
        Some(n) => format!("about {n} instances (`--seeds {n}`) would separate them"),
        None => "no number of instances would separate a difference this small".to_string(),
    };
    format!(
        " (**too few instances to rank them**: their 95 % intervals overlap; {more}; the paired sign \
         tests beside it compare them instance by instance)"
    )
}

/// `report.md`: one line per size (who is first, the bound, then every method against the
/// reference with its sign test), then the table.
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
        let Some(first) = ranked.first() else {
            continue;
        };
        let lead = match ranked.get(1) {
            Some(second) => format!(
                ", {:+.3} over {} ({:.3}){}",
                first.completion - second.completion,
                second.method,
                second.completion,
                overlap(first, second, config.seeds)
            ),
            None => String::new(),
        };
        let pairs: Vec<String> = at
            .iter()
            .filter_map(|r| {
                r.sign_p
                    .map(|p| format!("{} {}–{} ({})", r.method, r.wins, r.losses, p_text(p)))
            })
            .collect();
        let against = if pairs.is_empty() {
            String::new()
        } else {
            format!(
                " Against {reference} (wins–losses, two-sided sign test, ties dropped): {}.",
                pairs.join("; ")
            )
        };
        let _ = writeln!(
            md,
            "- **{}×{}**: {} first ({:.3} completion){lead}; bound {}.{against}",
            size.uavs,
            size.tasks,
            first.method,
            first.completion,
            bound_text(first),
        );
    }
    let _ = writeln!(
        md,
        "\n# covey study baselines\n\n{} instances per size (study seed {}), every method from the \
         same leaders on the same instance. The ported methods run the published searches on \
         covey's coalition value, not their papers' utilities (docs/formation.md). The bound is \
         the coverage MILP solved by HiGHS (at most {} branch-and-bound nodes, one thread): the \
         proven optimum where it is proven, otherwise its proven dual bound, marked †. \
         Completion intervals are Wilson 95 % intervals of the pooled proportion of tasks \
         covered. Paired sign tests against `{reference}`, ties dropped.\n",
        config.seeds, config.seed, config.bound_nodes
    );
    let _ = writeln!(
        md,
        "| size | method | what it is | completion (Wilson 95 %) | resource use | members/covered | distance m | gap to bound | bound | wins–losses | p |\n|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|"
    );
    let opt = |v: Option<f64>| v.map_or("–".into(), |v| format!("{v:.3}"));
    for r in rows {
        let bound = if r.bound_unproven == 0 {
            format!("{:.3}", r.bound_completion)
        } else {
            format!("{:.3}† ({} unproven)", r.bound_completion, r.bound_unproven)
        };
        let _ = writeln!(
            md,
            "| {}×{} | {} | {} | {:.3} [{:.3}, {:.3}] | {} | {} | {:.0} | {:.3} | {bound} | {}–{} | {} |",
            r.uavs,
            r.tasks,
            r.method,
            r.origin,
            r.completion,
            r.completion_low,
            r.completion_high,
            opt(r.resource_use),
            r.members_per_covered
                .map_or("–".into(), |v| format!("{v:.2}")),
            r.distance_m,
            r.gap_to_bound,
            r.wins,
            r.losses,
            r.sign_p.map_or("–".into(), p_text),
        );
    }
    let _ = writeln!(
        md,
        "\n`completion.png`/`.svg`: mean completion (Wilson 95 % interval) against the number of \
         tasks of each size (x: UAVs × tasks where two sizes share a task count), one line per \
         method, the exact bound dashed (a marker where there is one size); a size where any bound is not proven \
         has a second marker of its own (legend: \"bound not proven\"). Formation times: `timings.csv` (wall-clock, not \
         reproducible)."
    );
    md
}

/// Completion against size, one line per method, and the bound.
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
            name: config.methods[k].described(),
            markers: true,
            color: Some(k),
            ..Default::default()
        });
        s.points.push((x(r), r.completion));
        s.errors.push((x(r), r.completion_low, r.completion_high));
    }
    let mut series: Vec<Series> = by_method.into_values().collect();
    // The bound is the same for every method: drawn once, from the reference's rows, dashed;
    // a single size has no line to draw, so there it is a marker.
    let reference = config.methods[0].name();
    let bound_rows: Vec<&SummaryRow> = rows.iter().filter(|r| r.method == reference).collect();
    series.push(Series {
        name: "exact bound (HiGHS MILP)".into(),
        points: bound_rows
            .iter()
            .map(|r| (x(r), r.bound_completion))
            .collect(),
        markers: bound_rows.len() < 2,
        line: Line::Fit,
        color: Some(config.methods.len()),
        ..Default::default()
    });
    let unproven: Vec<(f64, f64)> = bound_rows
        .iter()
        .filter(|r| r.bound_unproven > 0)
        .map(|r| (x(r), r.bound_completion))
        .collect();
    if !unproven.is_empty() {
        series.push(Series {
            name: "bound not proven at this size (dual bound)".into(),
            points: unproven,
            markers: true,
            line: Line::Hidden,
            // On the bound's line, in its colour: a mark on it, not a method of its own.
            color: Some(config.methods.len()),
            anchored: true,
            ..Default::default()
        });
    }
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
