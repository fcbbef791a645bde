//! The paper study's tables and figures: Table 1 (`table1.{csv,md}`), Fig. 3
//! (`fig3_efficiency.*`, `fig3_paired.csv`) and Fig. 4 (`fig4_credits.*`,
//! `fig4_selfish_share.csv`). The figures are built by pure functions of the run records
//! ([`fig3_figure`], [`fig4_figure`]) so that a test can draw them from fixed records.

use super::{PaperRecord, PaperStudy, METHODS, TRUST_MODES};
use crate::game::{Method, TrustMode};
use crate::model::UavId;
use crate::study::plot::{Figure, Line, LinePlot, Series};
use crate::study::stats::{summary, Summary};
use crate::study::{write_csv, write_output, StudyError};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Table 1 of run 0 (`table1.csv`, `table1.md`); returns each coalition's label and E.F.
pub(super) fn table1(
    first: &PaperRecord,
    dir: &Path,
    out: &mut Vec<PathBuf>,
) -> Result<Vec<(String, f64)>, StudyError> {
    let mut md = format!(
            "Table 1 (covey): run 0 (scenario seed {}), operation round 1, merge-and-split.\n\n\
             | coalition | resource | available R | required τ | R ≥ τ | R/τ |\n|---|---|---:|---:|:-:|---:|\n",
            first.scenario_seed
        );
    let mut efs: Vec<(String, f64)> = Vec::new();
    for r in &first.table {
        let _ = writeln!(
            md,
            "| {} | {} | {:.2} | {:.2} | {} | {:.2} |",
            r.coalition,
            r.resource,
            r.available,
            r.required,
            if r.covers { "yes" } else { "no" },
            r.ratio
        );
        if efs.last().is_none_or(|e| e.0 != r.coalition) {
            efs.push((r.coalition.clone(), r.efficiency_factor));
        }
    }
    md.push('\n');
    for (c, ef) in &efs {
        let _ = writeln!(md, "E.F. of {c}: {ef:.2}  ");
    }
    out.push(write_csv(dir, "table1.csv", &first.table)?);
    out.push(write_output(dir, "table1.md", &md)?);
    Ok(efs)
}

/// One row of `fig3_efficiency.csv`: one run, round and method.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Fig3Row {
    /// Run index.
    pub run: usize,
    /// The run's scenario seed.
    pub scenario_seed: u64,
    /// Operation round.
    pub round: u32,
    /// Method name.
    pub method: String,
    /// Mean E.F. of the formed coalitions (empty: none formed).
    pub efficiency_factor: Option<f64>,
    /// Coalitions formed.
    pub formed: usize,
    /// Tasks in the round.
    pub tasks: usize,
    /// Formed coalitions covering their task.
    pub covering: usize,
}

/// One row of `fig3_paired.csv`: the per-seed difference merge-and-split − `closest` of one
/// round, summarised over the runs where both formed a coalition.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PairedRow {
    /// Operation round.
    pub round: u32,
    /// Runs with both E.F.s.
    pub runs: usize,
    /// Mean of the differences.
    pub mean_difference: f64,
    /// 95 % CI half-width (Student's t over the runs).
    pub ci95: f64,
    /// Every run's difference is the same (the CI is 0 for that reason, not certainty).
    pub all_equal: bool,
}

/// One row of `fig4_credits.csv`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct CreditRow {
    /// Run index.
    pub run: usize,
    /// Operation round (0: start).
    pub round: u32,
    /// The follower.
    pub uav: UavId,
    /// Whether it is selfish.
    pub selfish: bool,
    /// Its credit.
    pub credit: f64,
    /// Its credit never min–max rescaled: the start plus every `ΔC_i` (`fig4_rescale`).
    pub raw_credit: f64,
}

/// One row of `fig4_selfish_share.csv`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ShareRow {
    /// Run index.
    pub run: usize,
    /// Operation round.
    pub round: u32,
    /// `off`, `filter` or `expect`.
    pub trust: String,
    /// Coalitions formed.
    pub formed: usize,
    /// Of those, holding a selfish UAV.
    pub with_selfish: usize,
    /// Tasks completed.
    pub completed: usize,
}

/// `(x, mean)` and `(x, mean − ci, mean + ci)` of a summary, the band cut to `clip`.
fn mean_band(x: f64, st: &Summary, clip: (f64, f64)) -> ((f64, f64), (f64, f64, f64)) {
    (
        (x, st.mean),
        (
            x,
            (st.mean - st.ci95).max(clip.0),
            (st.mean + st.ci95).min(clip.1),
        ),
    )
}

/// The E.F. samples of every run by (method, round): the one grouping Fig. 3 and the report's
/// per-round means share.
fn ef_by_method_round(records: &[PaperRecord]) -> BTreeMap<(String, u32), Vec<f64>> {
    let mut by: BTreeMap<(String, u32), Vec<f64>> = BTreeMap::new();
    for p in records.iter().flat_map(|r| r.rounds.iter()) {
        if let Some(e) = p.efficiency_factor {
            by.entry((p.method.clone(), p.round)).or_default().push(e);
        }
    }
    by
}

/// Fig. 3 as drawn: (a) each method's E.F. per round, mean over runs with its 95 % CI band;
/// (b) the per-run paired difference merge-and-split − `closest`, mean with its 95 % CI band.
pub fn fig3_figure(records: &[PaperRecord], rounds: u32) -> (Figure, Vec<PairedRow>) {
    let by = ef_by_method_round(records);
    let mut diff: BTreeMap<u32, Vec<f64>> = BTreeMap::new();
    for rec in records {
        let ef = |m: Method, round: u32| {
            rec.rounds
                .iter()
                .find(|p| p.method == m.name() && p.round == round)
                .and_then(|p| p.efficiency_factor)
        };
        for round in 1..=rounds {
            if let (Some(a), Some(b)) = (ef(Method::MergeSplit, round), ef(Method::Closest, round))
            {
                diff.entry(round).or_default().push(a - b);
            }
        }
    }
    let free = (f64::NEG_INFINITY, f64::INFINITY);
    // An E.F. is a ratio of amounts: its band stops at 0, where small samples would pass it.
    let ratio = (0.0, f64::INFINITY);
    let mut level = LinePlot {
        tag: "(a)".into(),
        x_label: "operation round".into(),
        y_label: "efficiency factor".into(),
        reference_y: Some(1.0),
        x_integer: true,
        y_floor: Some(0.0),
        ..Default::default()
    };
    for (i, m) in METHODS.iter().enumerate() {
        let mut s = Series {
            name: format!("{} (mean, 95 % CI)", m.name()),
            markers: true,
            color: Some(i),
            ..Default::default()
        };
        for round in 1..=rounds {
            if let Some(v) = by.get(&(m.name().to_string(), round)) {
                let (p, b) = mean_band(round as f64, &summary(v), ratio);
                s.points.push(p);
                s.band.push(b);
            }
        }
        level.series.push(s);
    }
    let mut paired = Series {
        name: "merge-split − closest, same seed (mean, 95 % CI)".into(),
        markers: true,
        color: Some(2),
        ..Default::default()
    };
    let mut rows = Vec::new();
    for (round, v) in &diff {
        let st = summary(v);
        let (p, b) = mean_band(*round as f64, &st, free);
        paired.points.push(p);
        paired.band.push(b);
        rows.push(PairedRow {
            round: *round,
            runs: st.n,
            mean_difference: st.mean,
            ci95: st.ci95,
            all_equal: st.all_equal,
        });
    }
    let difference = LinePlot {
        tag: "(b)".into(),
        x_label: "operation round".into(),
        y_label: "paired E.F. difference".into(),
        reference_y: Some(0.0),
        x_integer: true,
        series: vec![paired],
        ..Default::default()
    };
    (
        Figure {
            panels: vec![level, difference],
        },
        rows,
    )
}

impl PaperStudy {
    /// Fig. 3 (`fig3_efficiency.*`, `fig3_paired.csv`); returns the means by method and round,
    /// and the warning [`wide_intervals`] gives.
    pub(super) fn fig3(
        &self,
        records: &[PaperRecord],
        dir: &Path,
        out: &mut Vec<PathBuf>,
    ) -> Result<(BTreeMap<String, BTreeMap<u32, f64>>, Option<String>), StudyError> {
        let mut rows = Vec::new();
        for (i, rec) in records.iter().enumerate() {
            for p in &rec.rounds {
                rows.push(Fig3Row {
                    run: i,
                    scenario_seed: rec.scenario_seed,
                    round: p.round,
                    method: p.method.clone(),
                    efficiency_factor: p.efficiency_factor,
                    formed: p.formed,
                    tasks: p.tasks,
                    covering: p.covering,
                });
            }
        }
        out.push(write_csv(dir, "fig3_efficiency.csv", &rows)?);
        let (figure, paired) = fig3_figure(records, self.config.rounds);
        out.push(write_csv(dir, "fig3_paired.csv", &paired)?);
        out.extend(figure.write(dir, "fig3_efficiency")?);
        let warning = wide_intervals(&paired, records.len());
        let mut means: BTreeMap<String, BTreeMap<u32, f64>> = BTreeMap::new();
        for ((m, round), v) in &ef_by_method_round(records) {
            means
                .entry(m.clone())
                .or_default()
                .insert(*round, summary(v).mean);
        }
        Ok((means, warning))
    }
}

/// A warning when Fig. 3(b)'s intervals are wider than the difference they show: the mean 95 %
/// half-width over the rounds above the mean absolute paired difference, with the seeds that
/// would bring it under (half-widths shrink as 1/√n).
pub fn wide_intervals(paired: &[PairedRow], seeds: usize) -> Option<String> {
    let rows: Vec<&PairedRow> = paired.iter().filter(|r| r.runs > 1).collect();
    if rows.is_empty() {
        return None;
    }
    let n = rows.len() as f64;
    let effect = rows.iter().map(|r| r.mean_difference).sum::<f64>().abs() / n;
    let half = rows.iter().map(|r| r.ci95).sum::<f64>() / n;
    if half <= effect {
        return None;
    }
    let more = match crate::study::stats::seeds_to_resolve(seeds, half, effect) {
        Some(need) => format!("about {need} seeds would bring them under it (`--seeds {need}`)"),
        None => "no number of seeds resolves a difference this close to 0".to_string(),
    };
    Some(format!(
        "**Too few seeds for Fig. 3's intervals.** With {seeds} seeds the per-round 95 % \
         intervals of the paired difference are {half:.2} wide on average (half-width), wider \
         than the difference they show ({effect:.2} on average): the bands say little; {more}."
    ))
}

/// The followers' credit under `trust = "off"`, cooperative against selfish: each run's mean over
/// the group, then the mean over runs with its 95 % CI band, the selfish bold and dashed. `raw`:
/// the credit never min–max rescaled (the start plus every `ΔC_i`), on an axis of its own.
fn credit_panel(records: &[PaperRecord], tag: &str, y_label: &str, raw: bool) -> LinePlot {
    // Per group (cooperative, selfish), round and run: the mean credit of the group's
    // followers; then the mean over runs with its CI.
    let mut by: BTreeMap<(bool, u32), BTreeMap<usize, Vec<f64>>> = BTreeMap::new();
    let mut ids: BTreeMap<bool, std::collections::BTreeSet<UavId>> = BTreeMap::new();
    for (run, rec) in records.iter().enumerate() {
        for c in &rec.credits {
            by.entry((c.selfish, c.round))
                .or_default()
                .entry(run)
                .or_default()
                .push(if raw { c.raw_credit } else { c.credit });
            ids.entry(c.selfish).or_default().insert(c.uav);
        }
    }
    let unit = if raw {
        (0.0, f64::INFINITY)
    } else {
        (0.0, 1.0)
    };
    let mut series = Vec::new();
    for (selfish, members) in &ids {
        let names: Vec<String> = members.iter().map(|u| format!("U{u}")).collect();
        let mut s = Series {
            name: format!(
                "{} followers ({})",
                if *selfish { "selfish" } else { "cooperative" },
                names.join(", ")
            ),
            line: if *selfish {
                Line::Emphasis
            } else {
                Line::Solid
            },
            color: Some(if *selfish { 1 } else { 0 }),
            ..Default::default()
        };
        for ((_, round), runs) in by.range((*selfish, 0)..=(*selfish, u32::MAX)) {
            let per_run: Vec<f64> = runs.values().map(|v| summary(v).mean).collect();
            let (p, b) = mean_band(*round as f64, &summary(&per_run), unit);
            s.points.push(p);
            s.band.push(b);
        }
        series.push(s);
    }
    LinePlot {
        tag: tag.into(),
        x_label: "operation round".into(),
        y_label: y_label.into(),
        series,
        x_integer: true,
        y_range: (!raw).then_some((-0.04, 1.04)),
        y_floor: raw.then_some(0.0),
        ..Default::default()
    }
}

/// What the min–max rescale does to Fig. 4a (`fig4_rescale.*`): (a) the credit as the paper
/// updates it, rescaled to `[0, C]` after every round; (b) the same followers' credit never
/// rescaled, the start plus every `ΔC_i` (MODEL.md §7a).
pub fn fig4_rescale_figure(records: &[PaperRecord]) -> Figure {
    Figure {
        panels: vec![
            credit_panel(records, "(a)", "credit, rescaled", false),
            credit_panel(records, "(b)", "credit, not rescaled", true),
        ],
    }
}

/// Fig. 4 as drawn: (a) the credit of the cooperative and of the selfish followers under
/// `trust = "off"` (each run's mean over the group's followers), mean over runs with its 95 % CI
/// band, the selfish bold and dashed; (b) the share of formed coalitions holding
/// a selfish UAV per round, mean over runs with its 95 % CI band, `off` against `filter` and
/// `expect`.
pub fn fig4_figure(records: &[PaperRecord]) -> Figure {
    let credits = credit_panel(records, "(a)", "cooperation credit", false);
    let unit = (0.0, 1.0);
    let mut share = LinePlot {
        tag: "(b)".into(),
        x_label: "operation round".into(),
        y_label: "share with a selfish member".into(),
        series: Vec::new(),
        reference_y: None,
        x_integer: true,
        y_range: Some((-0.04, 1.04)),
        ..Default::default()
    };
    let rounds = records
        .iter()
        .flat_map(|r| r.selfish_share.iter().map(|p| p.round))
        .max()
        .unwrap_or(0);
    for (i, mode) in TRUST_MODES.iter().enumerate() {
        let mut s = Series {
            name: format!("trust = {mode}"),
            markers: true,
            line: if *mode == TrustMode::Off {
                Line::Emphasis
            } else {
                Line::Solid
            },
            color: Some([1, 0, 2][i]),
            ..Default::default()
        };
        for round in 1..=rounds {
            let v: Vec<f64> = records
                .iter()
                .flat_map(|r| r.selfish_share.iter())
                .filter(|p| p.round == round && p.trust == mode.name() && p.formed > 0)
                .map(|p| p.with_selfish as f64 / p.formed as f64)
                .collect();
            if v.is_empty() {
                continue;
            }
            let (p, b) = mean_band(round as f64, &summary(&v), unit);
            s.points.push(p);
            s.band.push(b);
        }
        share.series.push(s);
    }
    Figure {
        panels: vec![credits, share],
    }
}

/// Fig. 4 (`fig4_credits.*`): every run's credits in `fig4_credits.csv`, every run's shares in
/// `fig4_selfish_share.csv`.
pub(super) fn fig4(
    records: &[PaperRecord],
    dir: &Path,
    out: &mut Vec<PathBuf>,
) -> Result<(), StudyError> {
    let mut credits = Vec::new();
    let mut shares = Vec::new();
    for (i, rec) in records.iter().enumerate() {
        credits.extend(rec.credits.iter().map(|c| CreditRow {
            run: i,
            round: c.round,
            uav: c.uav,
            selfish: c.selfish,
            credit: c.credit,
            raw_credit: c.raw_credit,
        }));
        shares.extend(rec.selfish_share.iter().map(|p| ShareRow {
            run: i,
            round: p.round,
            trust: p.trust.clone(),
            formed: p.formed,
            with_selfish: p.with_selfish,
            completed: p.completed,
        }));
    }
    out.push(write_csv(dir, "fig4_credits.csv", &credits)?);
    out.push(write_csv(dir, "fig4_selfish_share.csv", &shares)?);
    out.extend(fig4_figure(records).write(dir, "fig4_credits")?);
    out.extend(fig4_rescale_figure(records).write(dir, "fig4_rescale")?);
    Ok(())
}

/// Pooled over runs, the rounds after the first `after`, under `mode`: (formed coalitions,
/// those holding a selfish UAV, tasks completed, tasks).
pub fn selfish_figures(records: &[PaperRecord], mode: TrustMode, after: u32) -> [usize; 3] {
    let mut f = [0usize; 3];
    for p in records
        .iter()
        .flat_map(|r| r.selfish_share.iter())
        .filter(|p| p.trust == mode.name() && p.round > after)
    {
        f[0] += p.formed;
        f[1] += p.with_selfish;
        f[2] += p.completed;
    }
    f
}
