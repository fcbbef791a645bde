//! The optimality study's outputs: `raw.csv`, `summary.csv`, `paper.csv`, `report.md` and the
//! `optimality_*` plots (deterministic), and the wall-clock `timings*` files.

use super::{InstanceRecord, OptimalityRecord, OptimalityTiming, PaperRecord, METHODS};
use crate::game::Method;
use crate::study::plot::{Line, LinePlot, Series};
use crate::study::stats::summary;
use crate::study::{write_csv, write_output, StudyError};
use serde::{Deserialize, Serialize};
use statrs::statistics::{Data, Median};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Every deterministic output of the study.
pub(super) fn write(
    records: &[OptimalityRecord],
    paper_rounds: u32,
    dir: &Path,
) -> Result<Vec<PathBuf>, StudyError> {
    let (raw, acc) = accumulate(records);
    let (sum, mut md) = tables(&acc);
    let papers: Vec<&PaperRecord> = records
        .iter()
        .filter_map(|r| match r {
            OptimalityRecord::Paper(p) => Some(p),
            OptimalityRecord::Instance(_) => None,
        })
        .collect();
    let paper_rows = paper_table(&papers, paper_rounds, &mut md);
    figure_captions(&mut md);
    let mut out = vec![
        write_csv(dir, "raw.csv", &raw)?,
        write_csv(dir, "summary.csv", &sum)?,
    ];
    if !paper_rows.is_empty() {
        out.push(write_csv(dir, "paper.csv", &paper_rows)?);
    }
    out.push(write_output(dir, "report.md", &md)?);
    plots(&acc, dir, &mut out)?;
    Ok(out)
}

/// The random instances of `records`, with their run indices.
fn instances(records: &[OptimalityRecord]) -> impl Iterator<Item = (usize, &InstanceRecord)> {
    records.iter().enumerate().filter_map(|(i, r)| match r {
        OptimalityRecord::Instance(x) => Some((i, x)),
        OptimalityRecord::Paper(_) => None,
    })
}

/// The samples of one (method, bidders) cell.
#[derive(Default)]
struct Acc {
    gap: Vec<f64>,
    optimal: Vec<f64>,
    ef: Vec<f64>,
    covers: Vec<f64>,
    /// Over the instances `exhaustive` covers: 1 if this method covers too.
    covers_where_exhaustive_covers: Vec<f64>,
    /// `exhaustive` ran on these instances.
    exhaustive_ran: bool,
}

/// One row of `raw.csv`: one method on one instance.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct RawRow {
    /// Run index.
    pub run: usize,
    /// Bidders (leader excluded).
    pub bidders: usize,
    /// Method name.
    pub method: String,
    /// `v(S)`.
    pub value: f64,
    /// Best value on the instance minus this one.
    pub value_gap: f64,
    /// The gap is 0 (to rounding).
    pub optimal: bool,
    /// Members, leader included.
    pub size: usize,
    /// E.F. of the coalition.
    pub efficiency_factor: f64,
    /// Whether it covers the task.
    pub covers: bool,
}

/// One row of `summary.csv`: one method and bidder count.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct SummaryRow {
    /// Method name.
    pub method: String,
    /// Bidders.
    pub bidders: usize,
    /// Instances.
    pub instances: usize,
    /// Mean value gap.
    pub mean_value_gap: f64,
    /// Median value gap.
    pub median_value_gap: f64,
    /// Share of instances solved optimally.
    pub optimal_rate: f64,
    /// Mean E.F.
    pub mean_efficiency_factor: f64,
    /// 95 % CI half-width of the mean E.F. (Student's t).
    pub ef_ci95: f64,
    /// Every instance's E.F. is the same (the CI is 0 for that reason).
    pub ef_all_equal: bool,
    /// Share of instances covered.
    pub coverage_rate: f64,
    /// Instances whose `exhaustive` coalition covers the task (empty where it did not run).
    pub exhaustive_covered: Option<usize>,
    /// Share of those this method covers too (empty where `exhaustive` did not run or covered
    /// none).
    pub coverage_of_exhaustive: Option<f64>,
}

/// One row of `timings.csv` (wall-clock, not reproducible).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TimingRow {
    /// Run index.
    pub run: usize,
    /// Bidders.
    pub bidders: usize,
    /// Method name.
    pub method: String,
    /// Run time, µs.
    pub time_us: f64,
}

/// One row of `timings_paper.csv`: one method over one seed of the paper scenario's rounds
/// (wall-clock, not reproducible).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TimingPaperRow {
    /// Run index.
    pub run: usize,
    /// The scenario seed.
    pub seed: u64,
    /// Method name.
    pub method: String,
    /// Run time of every round, µs.
    pub time_us: f64,
}

/// One row of `timings_summary.csv`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TimingSummaryRow {
    /// Method name.
    pub method: String,
    /// Bidders.
    pub bidders: usize,
    /// Instances timed.
    pub instances: usize,
    /// Mean run time, µs.
    pub mean_time_us: f64,
}

/// `raw.csv`'s rows and the samples by (method, bidders).
fn accumulate(records: &[OptimalityRecord]) -> (Vec<RawRow>, BTreeMap<(String, usize), Acc>) {
    let mut csv = Vec::new();
    let mut acc: BTreeMap<(String, usize), Acc> = BTreeMap::new();
    for (i, rec) in instances(records) {
        let best = rec
            .methods
            .iter()
            .map(|m| m.value)
            .fold(f64::NEG_INFINITY, f64::max);
        let exhaustive_covers = rec
            .methods
            .iter()
            .find(|m| m.method == Method::Exhaustive.name())
            .map(|m| m.covers);
        for m in &rec.methods {
            let gap = best - m.value;
            let optimal = gap <= 1e-9 * best.abs().max(1.0);
            csv.push(RawRow {
                run: i,
                bidders: rec.bidders,
                method: m.method.clone(),
                value: m.value,
                value_gap: gap,
                optimal,
                size: m.size,
                efficiency_factor: m.efficiency_factor,
                covers: m.covers,
            });
            let a = acc.entry((m.method.clone(), rec.bidders)).or_default();
            a.gap.push(gap);
            a.optimal.push(optimal as u8 as f64);
            a.ef.push(m.efficiency_factor);
            a.covers.push(m.covers as u8 as f64);
            a.exhaustive_ran |= exhaustive_covers.is_some();
            if exhaustive_covers == Some(true) {
                a.covers_where_exhaustive_covers.push(m.covers as u8 as f64);
            }
        }
    }
    (csv, acc)
}

/// `summary.csv`'s rows and the start of `report.md` (the random instances' table).
fn tables(acc: &BTreeMap<(String, usize), Acc>) -> (Vec<SummaryRow>, String) {
    let mut sum = Vec::new();
    let mut md = String::from(
        "# Optimality: merge-and-split against the baselines\n\n\
         ## Random one-task instances\n\n\
         Value gap: best value found on the instance (the exhaustive optimum where it ran) minus \
         the method's. *Covers where exhaustive does*: the share of the instances whose \
         `exhaustive` coalition covers the task that this method covers too. Run times are \
         wall-clock and not reproducible, so they are not here: see `timings.csv` and \
         `timings_optimality.svg`.\n\n\
         | method | bidders | instances | mean gap | median gap | optimal | mean E.F. | covers | covers where exhaustive does |\n\
         |---|---:|---:|---:|---:|---:|---:|---:|---:|\n",
    );
    for ((m, n), a) in acc {
        let (g, o, e, c) = (
            summary(&a.gap),
            summary(&a.optimal),
            summary(&a.ef),
            summary(&a.covers),
        );
        let median_gap = Data::new(a.gap.clone()).median();
        let exhaustive_covered = a
            .exhaustive_ran
            .then_some(a.covers_where_exhaustive_covers.len());
        let of_exhaustive = (!a.covers_where_exhaustive_covers.is_empty())
            .then(|| summary(&a.covers_where_exhaustive_covers).mean);
        sum.push(SummaryRow {
            method: m.clone(),
            bidders: *n,
            instances: g.n,
            mean_value_gap: g.mean,
            median_value_gap: median_gap,
            optimal_rate: o.mean,
            mean_efficiency_factor: e.mean,
            ef_ci95: e.ci95,
            ef_all_equal: e.all_equal,
            coverage_rate: c.mean,
            exhaustive_covered,
            coverage_of_exhaustive: of_exhaustive,
        });
        let of = match (exhaustive_covered, of_exhaustive) {
            (Some(k), Some(r)) => format!("{:.1} % of {k}", 100.0 * r),
            (Some(_), None) => "— (exhaustive covers none)".into(),
            _ => "— (exhaustive not run)".into(),
        };
        let _ = writeln!(
            md,
            "| {m} | {n} | {} | {:.4} | {:.4} | {:.0} % | {:.3} | {:.0} % | {of} |",
            g.n,
            g.mean,
            median_gap,
            100.0 * o.mean,
            e.mean,
            100.0 * c.mean
        );
    }
    (sum, md)
}

/// One row of `paper.csv`: one method on one seed of the paper scenario's rounds.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PaperRow {
    /// The scenario seed.
    pub seed: u64,
    /// Method name.
    pub method: String,
    /// Rounds played.
    pub rounds: u32,
    /// Tasks negotiated.
    pub tasks: usize,
    /// Tasks whose coalition covers the task.
    pub covered: usize,
    /// Tasks `exhaustive` covers (same round, same task).
    pub exhaustive_covered: usize,
    /// Of those, the tasks this method covers too.
    pub covered_where_exhaustive_covers: usize,
    /// Coalitions formed (the leader not alone).
    pub formed: usize,
    /// Mean E.F. of the coalitions formed (empty when none formed).
    pub mean_efficiency_factor: Option<f64>,
}

/// `paper.csv`'s rows, and the paper scenario's section of `report.md`.
fn paper_table(papers: &[&PaperRecord], rounds: u32, md: &mut String) -> Vec<PaperRow> {
    let mut rows = Vec::new();
    if papers.is_empty() {
        return rows;
    }
    let seeds: Vec<String> = papers.iter().map(|p| p.seed.to_string()).collect();
    let _ = write!(
        md,
        "\n## The paper scenario's rounds\n\n\
         `scenarios/paper.toml` with trust off (every UAV bids in every round), {rounds} rounds, \
         seeds {}. A task is paired with `exhaustive`'s by round and task id; each method keeps \
         its own credits, so later rounds differ a little between methods. Mean E.F. over the \
         coalitions formed; |E.F. − 1| is how far it is from an exact match.\n\n\
         | method | seed | tasks | covered | covered where exhaustive covers | mean E.F. | \\|E.F. − 1\\| |\n\
         |---|---:|---:|---:|---:|---:|---:|\n",
        seeds.join(", ")
    );
    for m in METHODS {
        for p in papers {
            let Some(x) = p.methods.iter().find(|x| x.method == m.name()) else {
                continue;
            };
            let ef = x
                .mean_efficiency_factor
                .map_or("—".into(), |e| format!("{e:.3}"));
            let off = x
                .mean_efficiency_factor
                .map_or("—".into(), |e| format!("{:.3}", (e - 1.0).abs()));
            let _ = writeln!(
                md,
                "| {} | {} | {} | {} | {} / {} | {ef} | {off} |",
                x.method,
                p.seed,
                x.tasks,
                x.covered,
                x.covered_where_exhaustive_covers,
                x.exhaustive_covered
            );
            rows.push(PaperRow {
                seed: p.seed,
                method: x.method.clone(),
                rounds,
                tasks: x.tasks,
                covered: x.covered,
                exhaustive_covered: x.exhaustive_covered,
                covered_where_exhaustive_covers: x.covered_where_exhaustive_covers,
                formed: x.formed,
                mean_efficiency_factor: x.mean_efficiency_factor,
            });
        }
    }
    // Every seed together: counts summed, E.F. pooled over the coalitions formed.
    md.push_str(
        "\nAll seeds together (E.F. pooled over every coalition formed):\n\n\
         | method | tasks | covered | covered where exhaustive covers | mean E.F. | \\|E.F. − 1\\| |\n\
         |---|---:|---:|---:|---:|---:|\n",
    );
    for m in METHODS {
        let mine: Vec<&PaperRow> = rows.iter().filter(|r| r.method == m.name()).collect();
        if mine.is_empty() {
            continue;
        }
        let sum = |f: &dyn Fn(&PaperRow) -> usize| mine.iter().map(|r| f(r)).sum::<usize>();
        let formed = sum(&|r| r.formed);
        let ef_sum: f64 = mine
            .iter()
            .filter_map(|r| r.mean_efficiency_factor.map(|e| e * r.formed as f64))
            .sum();
        let (ef, off) = if formed > 0 {
            let e = ef_sum / formed as f64;
            (format!("{e:.3}"), format!("{:.3}", (e - 1.0).abs()))
        } else {
            ("—".into(), "—".into())
        };
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} / {} | {ef} | {off} |",
            m.name(),
            sum(&|r| r.tasks),
            sum(&|r| r.covered),
            sum(&|r| r.covered_where_exhaustive_covers),
            sum(&|r| r.exhaustive_covered),
        );
    }
    rows
}

/// The figures' captions, at the end of `report.md`.
fn figure_captions(md: &mut String) {
    md.push_str(
        "\n## Figures\n\nEach figure is `NAME.{svg,png}` (3.5 in) and `NAME_wide.{svg,png}` \
         (7.16 in), PNG at 300 dpi; bands are 95 % confidence intervals of the mean over the \
         instances (Student's t), left out where every instance gave the same value.\n\n\
         - **`optimality_gap`**: value gap to the best coalition found, per method, against the \
         number of bidders.\n\
         - **`optimality_median_gap`**: the median of the same gap (the mean is dominated by the \
         instances a method leaves uncovered, each about `α3 L` short).\n\
         - **`optimality_ef`**: efficiency factor of the formed coalition (dashed: E.F. = 1).\n\
         - **`optimality_coverage`**: share of instances whose coalition covers the task.\n\
         - **`optimality_coverage_of_exhaustive`**: share of the instances `exhaustive` covers \
         that the method covers too (where `exhaustive` ran).\n\
         - **`timings_optimality`** (wall-clock, not reproducible): log10 of the mean run time.\n",
    );
}

/// `merge-split-plus`, the method the study is about, is drawn bold and dashed; every series is
/// drawn in reverse [`METHODS`] order, so that it and `merge-split` end on top where lines meet.
fn line_of(m: Method) -> Line {
    if m == Method::MergeSplitPlus {
        Line::Emphasis
    } else {
        Line::Solid
    }
}

/// The gap, E.F. and coverage plots against bidders.
fn plots(
    acc: &BTreeMap<(String, usize), Acc>,
    dir: &Path,
    out: &mut Vec<PathBuf>,
) -> Result<(), StudyError> {
    let series = |f: &dyn Fn(&Acc) -> Option<(f64, f64)>| -> Vec<Series> {
        METHODS
            .iter()
            .enumerate()
            .rev()
            .map(|(i, m)| {
                let mut s = Series {
                    name: m.name().into(),
                    markers: true,
                    color: Some(i),
                    line: line_of(*m),
                    ..Default::default()
                };
                for ((mm, n), a) in acc {
                    if mm != m.name() {
                        continue;
                    }
                    if let Some((y, ci)) = f(a) {
                        s.points.push((*n as f64, y));
                        if ci > 0.0 {
                            s.band.push((*n as f64, y - ci, y + ci));
                        }
                    }
                }
                s
            })
            .filter(|s| !s.points.is_empty())
            .collect()
    };
    let plots = [
        (
            "optimality_gap",
            "value gap to the best",
            series(&|a: &Acc| {
                let s = summary(&a.gap);
                Some((s.mean, s.ci95))
            }),
            None,
        ),
        (
            "optimality_median_gap",
            "median value gap",
            series(&|a: &Acc| Some((Data::new(a.gap.clone()).median(), 0.0))),
            None,
        ),
        (
            "optimality_ef",
            "efficiency factor",
            series(&|a: &Acc| {
                let s = summary(&a.ef);
                Some((s.mean, s.ci95))
            }),
            Some(1.0),
        ),
        (
            "optimality_coverage",
            "share of instances covered",
            series(&|a: &Acc| Some((summary(&a.covers).mean, 0.0))),
            None,
        ),
        (
            "optimality_coverage_of_exhaustive",
            "covered / exhaustive's",
            series(&|a: &Acc| {
                let x = &a.covers_where_exhaustive_covers;
                (!x.is_empty()).then(|| (summary(x).mean, 0.0))
            })
            .into_iter()
            .filter(|s| s.name != Method::Exhaustive.name())
            .collect(),
            None,
        ),
    ];
    for (stem, y, s, reference_y) in plots {
        let p = LinePlot {
            x_label: "bidders".into(),
            y_label: y.into(),
            series: s,
            reference_y,
            x_integer: true,
            ..Default::default()
        };
        out.extend(p.write(dir, stem)?);
    }
    Ok(())
}

/// `timings.csv` (every random instance's time per method), `timings_summary.csv` (the mean per
/// method and bidder count), `timings_paper.csv` (each paper-scenario run's time per method) and
/// the `timings_optimality` plot: wall-clock, not reproducible. Runs whose timing is missing are
/// left out.
pub(super) fn timings(
    records: &[OptimalityRecord],
    timings: &[Option<OptimalityTiming>],
    dir: &Path,
) -> Result<Vec<PathBuf>, StudyError> {
    let mut csv = Vec::new();
    let mut paper = Vec::new();
    let mut cells: BTreeMap<(String, usize), Vec<f64>> = BTreeMap::new();
    for (i, (rec, t)) in records.iter().zip(timings).enumerate() {
        let Some(t) = t else { continue };
        let rec = match rec {
            OptimalityRecord::Instance(x) => x,
            OptimalityRecord::Paper(p) => {
                for (m, us) in p.methods.iter().zip(&t.time_us) {
                    paper.push(TimingPaperRow {
                        run: i,
                        seed: p.seed,
                        method: m.method.clone(),
                        time_us: *us,
                    });
                }
                continue;
            }
        };
        for (m, us) in rec.methods.iter().zip(&t.time_us) {
            csv.push(TimingRow {
                run: i,
                bidders: rec.bidders,
                method: m.method.clone(),
                time_us: *us,
            });
            cells
                .entry((m.method.clone(), rec.bidders))
                .or_default()
                .push(*us);
        }
    }
    let sum: Vec<TimingSummaryRow> = cells
        .iter()
        .map(|((m, n), v)| {
            let s = summary(v);
            TimingSummaryRow {
                method: m.clone(),
                bidders: *n,
                instances: s.n,
                mean_time_us: s.mean,
            }
        })
        .collect();
    let mut out = vec![
        write_csv(dir, "timings.csv", &csv)?,
        write_csv(dir, "timings_summary.csv", &sum)?,
    ];
    if !paper.is_empty() {
        out.push(write_csv(dir, "timings_paper.csv", &paper)?);
    }
    let series: Vec<Series> = METHODS
        .iter()
        .enumerate()
        .map(|(i, m)| Series {
            name: m.name().into(),
            markers: true,
            color: Some(i),
            points: cells
                .iter()
                .filter(|((mm, _), _)| mm == m.name())
                .map(|((_, n), v)| (*n as f64, summary(v).mean.max(1e-3).log10()))
                .collect(),
            ..Default::default()
        })
        .filter(|s| !s.points.is_empty())
        .collect();
    if !series.is_empty() {
        let p = LinePlot {
            x_label: "bidders".into(),
            y_label: "log10 run time, µs".into(),
            series,
            x_integer: true,
            ..Default::default()
        };
        out.extend(p.write(dir, "timings_optimality")?);
    }
    Ok(out)
}
