//! `covey network FILE.toml`'s file (issue 46): a static layout of radios and its traffic.
//!
//! ```toml
//! [network]                  # the scenario's [network] keys (model is ignored)
//! rate_mbps = 6
//! [traffic]
//! mode = "broadcast"         # or "unicast", with flows = [[src, dst, interval_s], …]
//! packet_bytes = 200         # UDP payload
//! interval_s = 0.01
//! jitter_s = 0.0
//! duration_s = 10.0          # packets made in [0, duration_s), then 1 s to drain
//! seed = 1
//! senders = "all"            # or a list of node indices
//! [[node]]
//! position = [0.0, 0.0, 0.0] # index = order
//! ```

use glam::DVec3;
use serde::Deserialize;

use super::error::{self, FieldPath, Issue, Location, ScenarioError};
use crate::network::traffic::{Flow, Layout, Mode, Traffic};
use crate::network::NetworkSettings;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct LayoutFile {
    #[serde(default)]
    network: NetworkSettings,
    traffic: TrafficFile,
    node: Vec<NodeFile>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "lowercase")]
enum ModeFile {
    Broadcast,
    Unicast,
}

#[derive(Debug, Deserialize)]
#[serde(untagged)]
enum Senders {
    Named(String),
    List(Vec<i64>),
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct TrafficFile {
    mode: ModeFile,
    #[serde(default = "default_bytes")]
    packet_bytes: i64,
    #[serde(default = "default_interval")]
    interval_s: f64,
    #[serde(default)]
    jitter_s: f64,
    #[serde(default = "default_duration")]
    duration_s: f64,
    #[serde(default = "default_seed")]
    seed: i64,
    #[serde(default)]
    senders: Option<Senders>,
    #[serde(default)]
    flows: Vec<(i64, i64, f64)>,
}

fn default_bytes() -> i64 {
    200
}
fn default_interval() -> f64 {
    0.01
}
fn default_duration() -> f64 {
    10.0
}
fn default_seed() -> i64 {
    1
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct NodeFile {
    position: [f64; 3],
}

/// The largest UDP payload a frame carries here (2 304-byte MSDU less IP and UDP), bytes.
pub const MAX_PACKET_BYTES: i64 = 2304 - 28;

/// Reads and checks the layout at `path`.
pub fn load_layout(path: &std::path::Path) -> Result<Layout, ScenarioError> {
    let source = crate::input::read_file(path)?;
    parse_layout(&source, &path.display().to_string())
}

/// Issues found in a layout, each placed in its text.
struct Issues<'s> {
    source: &'s str,
    doc: Option<toml::Spanned<toml::de::DeTable<'s>>>,
    list: Vec<Issue>,
}

impl Issues<'_> {
    fn add(&mut self, path: FieldPath, message: String) {
        let location = self
            .doc
            .as_ref()
            .and_then(|d| error::locate(d, &path))
            .map(|s| Location::of(self.source, s));
        self.list.push(Issue {
            field: path.to_string(),
            message,
            location,
        });
    }
}

/// Parses and checks layout text; `file` names it in errors.
pub fn parse_layout(source: &str, file: &str) -> Result<Layout, ScenarioError> {
    let invalid = |issues: Vec<Issue>| ScenarioError::Invalid {
        file: file.to_string(),
        issues,
    };
    let parsed: LayoutFile =
        toml::from_str(source).map_err(|e| invalid(vec![super::toml_issue(source, &e)]))?;
    let mut issues = Issues {
        source,
        doc: toml::de::DeTable::parse(source).ok(),
        list: Vec::new(),
    };
    let net = FieldPath::key("network");
    for e in parsed.network.check() {
        issues.add(net.k(e.key), format!("expected {}", e.expected));
    }
    let n = parsed.node.len();
    if n < 2 {
        issues.add(
            FieldPath::key("node"),
            format!("expected at least 2 [[node]] entries, got {n}"),
        );
    }
    let mut nodes = Vec::with_capacity(n);
    for (i, node) in parsed.node.iter().enumerate() {
        if node
            .position
            .iter()
            .any(|x| !x.is_finite() || x.abs() > 1e7)
        {
            issues.add(
                FieldPath::key("node").i(i).k("position"),
                "expected finite coordinates within ±1e7 m".into(),
            );
        }
        nodes.push(DVec3::from_array(node.position));
    }
    let traffic = traffic(&parsed.traffic, n, &mut issues);
    if !issues.list.is_empty() {
        return Err(invalid(issues.list));
    }
    let radio = parsed
        .network
        .radio(crate::comms::NLOS_LOSS_DB)
        .expect("a checked rate");
    Ok(Layout {
        radio,
        nodes,
        traffic,
    })
}

/// `[traffic]` checked against `n` nodes.
fn traffic(t: &TrafficFile, n: usize, issues: &mut Issues<'_>) -> Traffic {
    let tp = FieldPath::key("traffic");
    if !(1..=MAX_PACKET_BYTES).contains(&t.packet_bytes) {
        issues.add(
            tp.k("packet_bytes"),
            format!(
                "expected a whole number of bytes in [1, {MAX_PACKET_BYTES}], got {}",
                t.packet_bytes
            ),
        );
    }
    let interval_ok = |x: f64| x.is_finite() && (1e-4..=3600.0).contains(&x);
    if !interval_ok(t.interval_s) {
        issues.add(
            tp.k("interval_s"),
            "expected a number of seconds in [1e-4, 3600]".into(),
        );
    }
    if !(t.jitter_s.is_finite() && (0.0..=3600.0).contains(&t.jitter_s)) {
        issues.add(
            tp.k("jitter_s"),
            "expected a number of seconds in [0, 3600]".into(),
        );
    }
    if !(t.duration_s.is_finite() && t.duration_s > 0.0 && t.duration_s <= 3600.0) {
        issues.add(
            tp.k("duration_s"),
            "expected a number of seconds in (0, 3600]".into(),
        );
    }
    if t.seed < 0 {
        issues.add(tp.k("seed"), "expected a whole number ≥ 0".into());
    }
    let mode = match t.mode {
        ModeFile::Broadcast => Mode::Broadcast,
        ModeFile::Unicast => Mode::Unicast,
    };
    let senders = senders(t, n, issues);
    let flows = flows(t, mode, n, issues, interval_ok);
    Traffic {
        mode,
        packet_bytes: t.packet_bytes.clamp(1, MAX_PACKET_BYTES) as u32,
        interval_s: t.interval_s,
        jitter_s: t.jitter_s,
        duration_s: t.duration_s,
        seed: t.seed.max(0) as u64,
        senders,
        flows,
    }
}

fn index(v: i64, n: usize) -> Option<usize> {
    usize::try_from(v).ok().filter(|&i| i < n)
}

/// `traffic.senders`: "all" (the default) or node indices.
fn senders(t: &TrafficFile, n: usize, issues: &mut Issues<'_>) -> Vec<usize> {
    let at = FieldPath::key("traffic").k("senders");
    match &t.senders {
        None => (0..n).collect(),
        Some(Senders::Named(s)) if s == "all" => (0..n).collect(),
        Some(Senders::Named(s)) => {
            issues.add(
                at,
                format!("expected \"all\" or a list of node indices, got \"{s}\""),
            );
            Vec::new()
        }
        Some(Senders::List(list)) => list
            .iter()
            .enumerate()
            .filter_map(|(k, &v)| {
                let i = index(v, n);
                if i.is_none() {
                    issues.add(
                        at.i(k),
                        format!(
                            "expected a node index in [0, {}], got {v}",
                            n.saturating_sub(1)
                        ),
                    );
                }
                i
            })
            .collect(),
    }
}

/// `traffic.flows`, required in unicast mode and refused in broadcast.
fn flows(
    t: &TrafficFile,
    mode: Mode,
    n: usize,
    issues: &mut Issues<'_>,
    interval_ok: impl Fn(f64) -> bool,
) -> Vec<Flow> {
    let tp = FieldPath::key("traffic");
    if mode == Mode::Unicast && t.flows.is_empty() {
        issues.add(
            tp.k("flows"),
            "expected at least one [src, dst, interval_s] flow in unicast mode".into(),
        );
    }
    if mode == Mode::Broadcast && !t.flows.is_empty() {
        issues.add(
            tp.k("flows"),
            "expected no flows in broadcast mode (mode = \"unicast\" uses them)".into(),
        );
    }
    let mut flows = Vec::new();
    for (k, &(src, dst, interval_s)) in t.flows.iter().enumerate() {
        let at = tp.k("flows").i(k);
        match (index(src, n), index(dst, n)) {
            (Some(s), Some(d)) if s != d && interval_ok(interval_s) => flows.push(Flow {
                src: s,
                dst: d,
                interval_s,
            }),
            (Some(s), Some(d)) if s == d => issues.add(
                at,
                format!("expected two different nodes, got {s} to itself"),
            ),
            (Some(_), Some(_)) => issues.add(at, "expected an interval_s in [1e-4, 3600]".into()),
            _ => issues.add(
                at,
                format!(
                    "expected node indices in [0, {}], got [{src}, {dst}]",
                    n.saturating_sub(1)
                ),
            ),
        }
    }
    flows
}
