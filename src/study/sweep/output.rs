//! A sweep's outputs: `raw.csv`, `summary.csv`, one plot per metric and `report.md`.

use super::{Outcome, SweepRecord, SweepStudy};
use crate::study::plot::{LinePlot, Series};
use crate::study::stats::summary;
use crate::study::{write_output, StudyError};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// A CSV table built row by row through the `csv` crate (the columns depend on the grid).
struct Table {
    w: csv::Writer<Vec<u8>>,
}

impl Table {
    fn new(header: &[String]) -> Table {
        let mut w = csv::WriterBuilder::new().from_writer(Vec::new());
        w.write_record(header).expect("writing to memory");
        Table { w }
    }

    fn row(&mut self, cells: &[String]) {
        self.w.write_record(cells).expect("writing to memory");
    }

    fn text(self) -> String {
        let bytes = self.w.into_inner().expect("writing to memory");
        String::from_utf8(bytes).expect("the cells are UTF-8")
    }
}

/// A number as CSV writes it: the shortest round-trip form, empty for none.
fn num(x: Option<f64>) -> String {
    x.map_or(String::new(), |x| format!("{x}"))
}

pub(super) fn write(
    study: &SweepStudy,
    records: &[SweepRecord],
    dir: &Path,
) -> Result<Vec<PathBuf>, StudyError> {
    let mut out = vec![write_output(dir, "raw.csv", &raw_table(study, records))?];
    let (sum, means) = summary_table(study, records);
    out.push(write_output(dir, "summary.csv", &sum)?);
    let plotted = plot_metrics(study, &means, dir, &mut out)?;
    out.push(write_output(
        dir,
        "report.md",
        &report(study, records, &means, &plotted),
    )?);
    Ok(out)
}

/// The header of a table: `point`, the axes' keys, then `rest`.
fn header(study: &SweepStudy, rest: impl IntoIterator<Item = String>) -> Vec<String> {
    let mut header = vec!["point".to_string()];
    header.extend(study.config.axes.iter().map(|a| a.key.clone()));
    header.extend(rest);
    header
}

/// `raw.csv`: one row per run.
fn raw_table(study: &SweepStudy, records: &[SweepRecord]) -> String {
    let header = header(
        study,
        ["replicate", "scenario_seed", "status", "executed", "reason"]
            .iter()
            .map(|s| s.to_string())
            .chain(study.metrics.iter().map(|m| m.to_string())),
    );
    let mut raw = Table::new(&header);
    for (i, r) in records.iter().enumerate() {
        let (p, _) = study.place(i);
        let mut row = vec![p.to_string()];
        row.extend(study.assignments(p).iter().map(|(_, v)| v.to_string()));
        row.push(r.replicate.to_string());
        row.push(r.scenario_seed.to_string());
        match &r.outcome {
            Outcome::Ok {
                metrics, executed, ..
            } => {
                row.extend(["ok".into(), executed.to_string(), String::new()]);
                row.extend(
                    study
                        .metrics
                        .iter()
                        .map(|m| num(metrics.get(*m).copied().flatten())),
                );
            }
            Outcome::Failed { reason } => {
                row.extend(["failed".into(), String::new(), reason.clone()]);
                row.extend(study.metrics.iter().map(|_| String::new()));
            }
        }
        raw.row(&row);
    }
    raw.text()
}

/// `summary.csv` (per point and metric) and, per metric and point, the (mean, low, high) the
/// plots draw.
fn summary_table(study: &SweepStudy, records: &[SweepRecord]) -> (String, Vec<Vec<PointMean>>) {
    let c = &study.config;
    let header = header(
        study,
        [
            "metric",
            "runs",
            "failed",
            "n",
            "mean",
            "sd",
            "ci95_low",
            "ci95_high",
            "ci95_all_equal",
            "min",
            "max",
        ]
        .iter()
        .map(|s| s.to_string()),
    );
    let mut sum = Table::new(&header);
    // Per metric, per point: (mean, low, high) for the plots.
    let mut means: Vec<Vec<PointMean>> = vec![Vec::new(); study.metrics.len()];
    for p in 0..study.points.len() {
        let mine = &records[p * c.seeds..(p + 1) * c.seeds];
        let failed = mine
            .iter()
            .filter(|r| matches!(r.outcome, Outcome::Failed { .. }))
            .count();
        for (k, m) in study.metrics.iter().enumerate() {
            let xs: Vec<f64> = mine
                .iter()
                .filter_map(|r| match &r.outcome {
                    Outcome::Ok { metrics, .. } => metrics.get(*m).copied().flatten(),
                    Outcome::Failed { .. } => None,
                })
                .collect();
            let mut row = vec![p.to_string()];
            row.extend(study.assignments(p).iter().map(|(_, v)| v.to_string()));
            row.extend([m.to_string(), c.seeds.to_string(), failed.to_string()]);
            if xs.is_empty() {
                row.extend([0.to_string()]);
                row.extend((0..7).map(|_| String::new()));
                means[k].push(None);
            } else {
                let s = summary(&xs);
                row.extend([
                    s.n.to_string(),
                    num(Some(s.mean)),
                    num(Some(s.sd)),
                    num(Some(s.mean - s.ci95)),
                    num(Some(s.mean + s.ci95)),
                    s.all_equal.to_string(),
                    num(Some(s.min)),
                    num(Some(s.max)),
                ]);
                means[k].push(Some((s.mean, s.mean - s.ci95, s.mean + s.ci95)));
            }
            sum.row(&row);
        }
    }
    (sum.text(), means)
}

/// One plot per metric against the first axis, when its values are numbers: a line per
/// combination of the other axes. Returns the metrics plotted.
fn plot_metrics(
    study: &SweepStudy,
    means: &[Vec<PointMean>],
    dir: &Path,
    out: &mut Vec<PathBuf>,
) -> Result<Vec<&'static str>, StudyError> {
    let c = &study.config;
    let first = c.axes.first();
    let xs: Option<Vec<f64>> =
        first.and_then(|a| a.values.iter().map(|v| v.parse::<f64>().ok()).collect());
    let mut plotted = Vec::new();
    if let (Some(axis), Some(xs)) = (first, &xs) {
        let per_x = study.points.len() / axis.values.len();
        for (k, m) in study.metrics.iter().enumerate() {
            let mut series = Vec::new();
            for line in 0..per_x {
                let mut s = Series {
                    name: line_name(study, line),
                    markers: true,
                    ..Default::default()
                };
                for (xi, &x) in xs.iter().enumerate() {
                    if let Some((mean, lo, hi)) = means[k][xi * per_x + line] {
                        s.points.push((x, mean));
                        s.band.push((x, lo, hi));
                    }
                }
                if !s.points.is_empty() {
                    series.push(s);
                }
            }
            if series.is_empty() {
                continue;
            }
            let plot = LinePlot {
                x_label: axis.key.clone(),
                y_label: m.to_string(),
                series,
                x_integer: xs.iter().all(|x| x.fract() == 0.0),
                // Every metric a sweep writes is a count, a time, a rate or a ratio.
                y_floor: Some(0.0),
                ..Default::default()
            };
            out.extend(plot.write(dir, m)?);
            plotted.push(*m);
        }
    }
    Ok(plotted)
}

/// The legend entry of line `line` (a combination of every axis but the first).
fn line_name(study: &SweepStudy, line: usize) -> String {
    let rest: Vec<String> = study.config.axes[1..]
        .iter()
        .zip(&study.points[line][1..])
        .map(|(a, &v)| format!("{}={}", a.key, a.values[v]))
        .collect();
    if rest.is_empty() {
        "mean".to_string()
    } else {
        rest.join(", ")
    }
}

/// One point's mean of one metric with its 95 % interval `(mean, low, high)` (`None`: no run
/// of the point gave the metric).
type PointMean = Option<(f64, f64, f64)>;

fn report(
    study: &SweepStudy,
    records: &[SweepRecord],
    means: &[Vec<PointMean>],
    plotted: &[&str],
) -> String {
    let c = &study.config;
    let mut r = String::new();
    let _ = writeln!(r, "# Sweep over `{}`\n", c.scenario_name);
    let _ = writeln!(
        r,
        "{} points × {} seeds = {} runs, {} mode{}; study seed {}. Replicate `r` plays the same \
         scenario seed at every point (paired).\n",
        study.points.len(),
        c.seeds,
        records.len(),
        c.mode.name(),
        if c.mode == super::SweepMode::Rounds {
            format!(" ({} rounds per run, merge-and-split)", c.rounds)
        } else {
            String::new()
        },
        c.seed
    );
    for a in &c.axes {
        let _ = writeln!(r, "- `{}` = {}", a.key, a.values.join(", "));
    }
    let _ = writeln!(r, "\n## Means per point (95 % CI in `summary.csv`)\n");
    let keys: Vec<&str> = c.axes.iter().map(|a| a.key.as_str()).collect();
    let _ = writeln!(
        r,
        "| {} | {} |",
        keys.iter()
            .map(|k| format!("`{k}`"))
            .collect::<Vec<_>>()
            .join(" | "),
        study.metrics.join(" | ")
    );
    let _ = writeln!(
        r,
        "|{}",
        "---|".repeat(keys.len() + study.metrics.len()).as_str()
    );
    for p in 0..study.points.len() {
        let values: Vec<String> = study
            .assignments(p)
            .iter()
            .map(|(_, v)| v.to_string())
            .collect();
        let cells: Vec<String> = (0..study.metrics.len())
            .map(|k| means[k][p].map_or("–".to_string(), |(m, _, _)| format!("{m:.4}")))
            .collect();
        let _ = writeln!(r, "| {} | {} |", values.join(" | "), cells.join(" | "));
    }
    r += &wide_intervals(study, means);
    // Every run that failed or executed no task, with its reason.
    let mut listed = Vec::new();
    for (i, rec) in records.iter().enumerate() {
        let (p, _) = study.place(i);
        let at: Vec<String> = study
            .assignments(p)
            .iter()
            .map(|(k, v)| format!("{k}={v}"))
            .collect();
        match &rec.outcome {
            Outcome::Failed { reason } => listed.push(format!(
                "- run {i} ({}, replicate {}): **failed**: {reason}",
                at.join(", "),
                rec.replicate
            )),
            Outcome::Ok { executed: 0, .. } => listed.push(format!(
                "- run {i} ({}, replicate {}): no task was executed",
                at.join(", "),
                rec.replicate
            )),
            Outcome::Ok { .. } => {}
        }
    }
    if let Some(line) = lost_to_the_clock(records) {
        let _ = writeln!(r, "\n{line}");
    }
    let _ = writeln!(r, "\n## Runs that failed or executed no task\n");
    if listed.is_empty() {
        let _ = writeln!(
            r,
            "None: every run finished and executed at least one task."
        );
    } else {
        for l in listed {
            let _ = writeln!(r, "{l}");
        }
    }
    let _ = writeln!(r, "\n## Figures\n");
    if plotted.is_empty() {
        let _ = writeln!(
            r,
            "None: the first axis is not numeric (or no point has a value), so there is no x \
             axis to plot against; `summary.csv` has every figure."
        );
    } else {
        for m in plotted {
            let _ = writeln!(
                r,
                "- `{m}.svg` / `{m}.png`: {m} against `{}`, mean over the seeds with its 95 % \
                 confidence band, one line per value of the other keys.",
                keys[0]
            );
        }
    }
    let _ = writeln!(
        r,
        "\nExtend this folder with more `--seeds` or more values of the same keys: the runs \
         already here are reused."
    );
    r
}

/// Runs the report lists by index before it says "and N more".
const RUNS_SHOWN: usize = 10;

/// The report's line on targets that never appeared because they appear at or after
/// `mission.duration_s` (`None` when no run lost one, so such a report keeps its bytes).
fn lost_to_the_clock(records: &[SweepRecord]) -> Option<String> {
    let runs: Vec<(usize, u32)> = records
        .iter()
        .enumerate()
        .filter_map(|(i, rec)| match rec.outcome {
            Outcome::Ok { never_appeared, .. } if never_appeared > 0 => Some((i, never_appeared)),
            _ => None,
        })
        .collect();
    if runs.is_empty() {
        return None;
    }
    let targets: u32 = runs.iter().map(|r| r.1).sum();
    let mut listed: Vec<String> = runs
        .iter()
        .take(RUNS_SHOWN)
        .map(|r| r.0.to_string())
        .collect();
    if runs.len() > RUNS_SHOWN {
        listed.push(format!("and {} more", runs.len() - RUNS_SHOWN));
    }
    Some(format!(
        "**The clock:** {targets} {} in {} {} never appeared: they appear at or after \
         mission.duration_s, where the runs end, so the figures above count only the targets \
         before it; raise mission.duration_s (runs {}).",
        if targets == 1 { "target" } else { "targets" },
        runs.len(),
        if runs.len() == 1 { "run" } else { "runs" },
        listed.join(", ")
    ))
}

/// Per metric, a warning when its points' 95 % intervals are too wide to tell the points apart:
/// the mean half-width over the points at least half the spread of their means (two points are
/// told apart when their means differ by more than both half-widths), with the seeds that would
/// do. Empty when every metric's points are told apart, or a sweep has one point.
fn wide_intervals(study: &SweepStudy, means: &[Vec<PointMean>]) -> String {
    let mut r = String::new();
    for (k, m) in study.metrics.iter().enumerate() {
        let pts: Vec<(f64, f64)> = means[k]
            .iter()
            .flatten()
            .map(|&(mean, _, high)| (mean, high - mean))
            .collect();
        let Some((half, spread)) = crate::study::stats::unresolved(&pts) else {
            continue;
        };
        let seeds = study.config.seeds;
        let more = match crate::study::stats::seeds_to_resolve(seeds, 2.0 * half, spread) {
            Some(n) => format!("about {n} seeds would tell them apart (`--seeds {n}`)"),
            None => "the points do not differ enough for any number of seeds".to_string(),
        };
        let _ = writeln!(
            r,
            "\n**Too few seeds for `{m}`.** With {seeds} seeds its 95 % intervals are {half:.3} \
             wide on average (half-width), against a spread of {spread:.3} between the points' \
             means: the points are not told apart; {more} (unpaired; the replicates are paired, \
             so comparing them seed by seed in `raw.csv` can do with fewer)."
        );
    }
    r
}
