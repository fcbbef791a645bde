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

/// Parses and checks layout text; `file` names it in errors.
pub fn parse_layout(source: &str, file: &str) -> Result<Layout, ScenarioError> {
    let invalid = |issues: Vec<Issue>| ScenarioError::Invalid {
        file: file.to_string(),
        issues,
    };
    let parsed: LayoutFile =
        toml::from_str(source).map_err(|e| invalid(vec![super::toml_issue(source, &e)]))?;
    let doc = toml::de::DeTable::parse(source).ok();
    let mut issues = Vec::new();
    let mut issue = |path: FieldPath, message: String| {
        let location = doc
            .as_ref()
            .and_then(|d| error::locate(d, &path))
            .map(|s| Location::of(source, s));
        issues.push(Issue {
            field: path.to_string(),
            message,
            location,
        });
    };
    let net = FieldPath::key("network");
    for e in parsed.network.check() {
        issue(net.k(e.key), format!("expected {}", e.expected));
    }
    let n = parsed.node.len();
    if n < 2 {
        issue(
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
            issue(
                FieldPath::key("node").i(i).k("position"),
                "expected finite coordinates within ±1e7 m".into(),
            );
        }
        nodes.push(DVec3::from_array(node.position));
    }
    let t = &parsed.traffic;
    let tp = FieldPath::key("traffic");
    if !(1..=MAX_PACKET_BYTES).contains(&t.packet_bytes) {
        issue(
            tp.k("packet_bytes"),
            format!(
                "expected a whole number of bytes in [1, {MAX_PACKET_BYTES}], got {}",
                t.packet_bytes
            ),
        );
    }
    let interval_ok = |x: f64| x.is_finite() && (1e-4..=3600.0).contains(&x);
    if !interval_ok(t.interval_s) {
        issue(
            tp.k("interval_s"),
            "expected a number of seconds in [1e-4, 3600]".into(),
        );
    }
    if !(t.jitter_s.is_finite() && (0.0..=3600.0).contains(&t.jitter_s)) {
        issue(
            tp.k("jitter_s"),
            "expected a number of seconds in [0, 3600]".into(),
        );
    }
    if !(t.duration_s.is_finite() && t.duration_s > 0.0 && t.duration_s <= 3600.0) {
        issue(
            tp.k("duration_s"),
            "expected a number of seconds in (0, 3600]".into(),
        );
    }
    if t.seed < 0 {
        issue(tp.k("seed"), "expected a whole number ≥ 0".into());
    }
    let index = |v: i64| usize::try_from(v).ok().filter(|&i| i < n);
    let mode = match t.mode {
        ModeFile::Broadcast => Mode::Broadcast,
        ModeFile::Unicast => Mode::Unicast,
    };
    let mut senders = Vec::new();
    match &t.senders {
        None => senders = (0..n).collect(),
        Some(Senders::Named(s)) if s == "all" => senders = (0..n).collect(),
        Some(Senders::Named(s)) => issue(
            tp.k("senders"),
            format!("expected \"all\" or a list of node indices, got \"{s}\""),
        ),
        Some(Senders::List(list)) => {
            for (k, &v) in list.iter().enumerate() {
                match index(v) {
                    Some(i) => senders.push(i),
                    None => issue(
                        tp.k("senders").i(k),
                        format!(
                            "expected a node index in [0, {}], got {v}",
                            n.saturating_sub(1)
                        ),
                    ),
                }
            }
        }
    }
    let mut flows = Vec::new();
    if mode == Mode::Unicast && t.flows.is_empty() {
        issue(
            tp.k("flows"),
            "expected at least one [src, dst, interval_s] flow in unicast mode".into(),
        );
    }
    if mode == Mode::Broadcast && !t.flows.is_empty() {
        issue(
            tp.k("flows"),
            "expected no flows in broadcast mode (mode = \"unicast\" uses them)".into(),
        );
    }
    for (k, &(src, dst, interval_s)) in t.flows.iter().enumerate() {
        let at = tp.k("flows").i(k);
        match (index(src), index(dst)) {
            (Some(s), Some(d)) if s != d && interval_ok(interval_s) => flows.push(Flow {
                src: s,
                dst: d,
                interval_s,
            }),
            (Some(s), Some(d)) if s == d => issue(
                at,
                format!("expected two different nodes, got {s} to itself"),
            ),
            (Some(_), Some(_)) => issue(at, "expected an interval_s in [1e-4, 3600]".into()),
            _ => issue(
                at,
                format!(
                    "expected node indices in [0, {}], got [{src}, {dst}]",
                    n.saturating_sub(1)
                ),
            ),
        }
    }
    drop(issue);
    if !issues.is_empty() {
        return Err(invalid(issues));
    }
    let radio = parsed
        .network
        .radio(crate::comms::NLOS_LOSS_DB)
        .expect("a checked rate");
    Ok(Layout {
        radio,
        nodes,
        traffic: Traffic {
            mode,
            packet_bytes: t.packet_bytes as u32,
            interval_s: t.interval_s,
            jitter_s: t.jitter_s,
            duration_s: t.duration_s,
            seed: t.seed as u64,
            senders,
            flows,
        },
    })
}
