//! `covey network FILE.toml`: a static layout's traffic over the radio, per-link CSV on stdout.

use std::path::Path;
use std::time::Instant;

use crate::BadInput;

pub fn run(file: &Path, bench: bool, ns3_input: bool) -> anyhow::Result<()> {
    let layout = covey::scenario::load_layout(file).map_err(|e| BadInput(e.to_string()))?;
    if ns3_input {
        outln!("{}", covey::network::traffic::ns3_input(&layout).trim_end())?;
        return Ok(());
    }
    let started = Instant::now();
    let rows = covey::network::traffic::run(&layout);
    let wall_s = started.elapsed().as_secs_f64();
    let csv = covey::network::traffic::csv(layout.traffic.mode, &rows);
    outln!("{}", csv.trim_end())?;
    if bench {
        let simulated_s = layout.traffic.duration_s + covey::network::traffic::DRAIN_S;
        eprintln!(
            "network: {} nodes, {simulated_s:.1} s simulated in {wall_s:.3} s wall ({:.0}× real time)",
            layout.nodes.len(),
            simulated_s / wall_s.max(1e-9)
        );
    }
    Ok(())
}
