//! The paper study's tables and figures: Table 1 (`table1.{csv,md}`), Fig. 3
//! (`fig3_efficiency.*`) and Fig. 4 (`fig4_credits.*`, `fig4_selfish_share.csv`).

use super::{PaperRecord, PaperStudy, METHODS, TRUST_MODES};
use crate::game::TrustMode;
use crate::study::plot::{Figure, LinePlot, Series};
use crate::study::stats::summary;
use crate::study::{write_output, StudyError};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Table 1 of run 0 (`table1.csv`, `table1.md`); returns each coalition's label and E.F.
pub(super) fn table1(
    first: &PaperRecord,
    dir: &Path,
    out: &mut Vec<PathBuf>,
) -> Result<Vec<(String, f64)>, StudyError> {
    // `coalition` in the CSV is `S1{U1 U3 U5}` (spaces: the field must not hold commas).
    let mut csv =
        String::from("coalition,resource,available,required,covers,ratio,efficiency_factor\n");
    let mut md = format!(
            "Table 1 (covey): run 0 (scenario seed {}), operation round 1, merge-and-split.\n\n\
             | coalition | resource | available R | required τ | R ≥ τ | R/τ |\n|---|---|---:|---:|:-:|---:|\n",
            first.scenario_seed
        );
    let mut efs: Vec<(String, f64)> = Vec::new();
    for r in &first.table {
        let _ = writeln!(
            csv,
            "{},{},{},{},{},{},{}",
            r.coalition.replace(',', " "),
            r.resource,
            r.available,
            r.required,
            r.covers,
            r.ratio,
            r.efficiency_factor
        );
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
    out.push(write_output(dir, "table1.csv", &csv)?);
    out.push(write_output(dir, "table1.md", &md)?);
    Ok(efs)
}

impl PaperStudy {
    /// Fig. 3: E.F. per round, mean over runs with a min–max band; returns the means by method
    /// and round.
    pub(super) fn fig3(
        &self,
        records: &[PaperRecord],
        dir: &Path,
        out: &mut Vec<PathBuf>,
    ) -> Result<BTreeMap<String, BTreeMap<u32, f64>>, StudyError> {
        let mut csv = String::from(
            "run,scenario_seed,round,method,efficiency_factor,formed,tasks,covering\n",
        );
        let mut by: BTreeMap<(String, u32), Vec<f64>> = BTreeMap::new();
        for (i, rec) in records.iter().enumerate() {
            for p in &rec.rounds {
                let _ = writeln!(
                    csv,
                    "{i},{},{},{},{},{},{},{}",
                    rec.scenario_seed,
                    p.round,
                    p.method,
                    p.efficiency_factor.map_or(String::new(), |e| e.to_string()),
                    p.formed,
                    p.tasks,
                    p.covering
                );
                if let Some(e) = p.efficiency_factor {
                    by.entry((p.method.clone(), p.round)).or_default().push(e);
                }
            }
        }
        out.push(write_output(dir, "fig3_efficiency.csv", &csv)?);
        let mut plot = LinePlot {
            title: format!("Fig. 3: E.F. per operation round ({} seeds)", records.len()),
            x_label: "operation round".into(),
            y_label: "efficiency factor (mean, band: min–max)".into(),
            reference_y: Some(1.0),
            ..Default::default()
        };
        let mut means: BTreeMap<String, BTreeMap<u32, f64>> = BTreeMap::new();
        for m in METHODS {
            let mut s = Series {
                name: m.name().into(),
                markers: true,
                ..Default::default()
            };
            for round in 1..=self.config.rounds {
                if let Some(v) = by.get(&(m.name().to_string(), round)) {
                    let st = summary(v);
                    s.points.push((round as f64, st.mean));
                    s.band.push((round as f64, st.min, st.max));
                    means
                        .entry(m.name().into())
                        .or_default()
                        .insert(round, st.mean);
                }
            }
            plot.series.push(s);
        }
        out.extend(plot.write(dir, "fig3_efficiency")?);
        Ok(means)
    }
}

/// Fig. 4: (a) the followers' credits of run 0 under `trust = "off"`, every run's in
/// `fig4_credits.csv`; (b) the share of formed coalitions holding a selfish UAV per round, mean
/// over runs with a 95 % confidence band, `off` against `filter`, every run's in
/// `fig4_selfish_share.csv`.
pub(super) fn fig4(
    records: &[PaperRecord],
    dir: &Path,
    out: &mut Vec<PathBuf>,
) -> Result<(), StudyError> {
    let mut csv = String::from("run,round,uav,selfish,credit\n");
    for (i, rec) in records.iter().enumerate() {
        for c in &rec.credits {
            let _ = writeln!(csv, "{i},{},{},{},{}", c.round, c.uav, c.selfish, c.credit);
        }
    }
    out.push(write_output(dir, "fig4_credits.csv", &csv)?);
    let mut csv = String::from("run,round,trust,formed,with_selfish,completed\n");
    for (i, rec) in records.iter().enumerate() {
        for p in &rec.selfish_share {
            let _ = writeln!(
                csv,
                "{i},{},{},{},{},{}",
                p.round, p.trust, p.formed, p.with_selfish, p.completed
            );
        }
    }
    out.push(write_output(dir, "fig4_selfish_share.csv", &csv)?);
    let mut uavs: BTreeMap<u32, Series> = BTreeMap::new();
    for c in &records[0].credits {
        let s = uavs.entry(c.uav).or_insert_with(|| Series {
            name: format!("U{}{}", c.uav, if c.selfish { " (selfish)" } else { "" }),
            thin: c.selfish,
            ..Default::default()
        });
        s.points.push((c.round as f64, c.credit));
    }
    let credits = LinePlot {
        title: "(a) followers' credits, trust off (run 0)".into(),
        x_label: "operation round".into(),
        y_label: "cooperation credit (§7a)".into(),
        series: uavs.into_values().collect(),
        reference_y: None,
    };
    let mut share = LinePlot {
        title: format!(
            "(b) coalitions holding a selfish UAV ({} seeds)",
            records.len()
        ),
        x_label: "operation round".into(),
        y_label: "share of formed coalitions (mean, 95 % CI)".into(),
        series: Vec::new(),
        reference_y: Some(0.0),
    };
    for mode in TRUST_MODES {
        let mut series = Series {
            name: format!("trust = {mode}"),
            markers: true,
            ..Default::default()
        };
        let rounds = records[0].selfish_share.iter().map(|p| p.round).max();
        for round in 1..=rounds.unwrap_or(0) {
            let v: Vec<f64> = records
                .iter()
                .flat_map(|r| r.selfish_share.iter())
                .filter(|p| p.round == round && p.trust == mode.name() && p.formed > 0)
                .map(|p| p.with_selfish as f64 / p.formed as f64)
                .collect();
            if v.is_empty() {
                continue;
            }
            let st = summary(&v);
            series.points.push((round as f64, st.mean));
            series.band.push((
                round as f64,
                (st.mean - st.ci95).max(0.0),
                (st.mean + st.ci95).min(1.0),
            ));
        }
        share.series.push(series);
    }
    let figure = Figure {
        panels: vec![credits, share],
    };
    out.extend(figure.write(dir, "fig4_credits")?);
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
