//! covey's radio against ns-3 3.37 (issue 46, MODEL.md §8c): the same static layouts and traffic
//! run through `covey network FILE.toml` and through `tests/ns3/reference.cc` (built by
//! `scripts/ns3-reference.sh` with Debian's libns3-dev), compared link by link. Must hold: the
//! broadcast range edge within 1 %, delivery ratios within ±0.05 (each layout's, and each link's
//! with enough packets), mean delays within 25 %. The layouts are MODEL.md §8c's (N = 2…50
//! broadcasters in a 10 m disk, hidden terminals, the range edge, unicast against distance) and
//! some of covey's own (random positions, several rates and sizes).
//!
//! Without libns3-dev the test fails saying what to install; `COVEY_SKIP_NS3_TESTS=1` skips it
//! explicitly.

mod common;

use common::cli::{covey_ok, stdout};
use rand::{Rng, SeedableRng};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

struct Layout {
    name: String,
    nodes: Vec<[f64; 3]>,
    /// (key, value as TOML) of [traffic].
    traffic: Vec<(&'static str, String)>,
    /// (key, value) of [network].
    network: Vec<(&'static str, String)>,
    /// Whether each link is compared too: where senders contend with periodic traffic, which
    /// pairs collide depends on their drawn start times (covey's and ns-3's differ), so only
    /// the layout's total is comparable.
    per_link: bool,
}

impl Layout {
    fn toml(&self) -> String {
        let mut s = String::from("[network]\n");
        for (k, v) in &self.network {
            s += &format!("{k} = {v}\n");
        }
        s += "[traffic]\n";
        for (k, v) in &self.traffic {
            s += &format!("{k} = {v}\n");
        }
        for p in &self.nodes {
            s += &format!("[[node]]\nposition = [{}, {}, {}]\n", p[0], p[1], p[2]);
        }
        s
    }
}

#[derive(Debug, Clone, Copy)]
struct Row {
    src: usize,
    dst: usize,
    sent: u64,
    received: u64,
    delay_s: f64,
}

fn rows(csv: &str) -> Vec<Row> {
    let mut lines = csv.lines();
    let header = lines.next().expect("a header");
    assert!(
        header.starts_with("src,dst,distance_m,sent,received,mean_delay_s"),
        "{header}"
    );
    lines
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            Row {
                src: f[0].parse().unwrap(),
                dst: f[1].parse().unwrap(),
                sent: f[3].parse().unwrap(),
                received: f[4].parse().unwrap(),
                delay_s: f[5].parse().unwrap_or(f64::NAN),
            }
        })
        .collect()
}

fn reference() -> Option<PathBuf> {
    if std::env::var("COVEY_SKIP_NS3_TESTS").as_deref() == Ok("1") {
        eprintln!("COVEY_SKIP_NS3_TESTS=1: the comparison with ns-3 is skipped on request");
        return None;
    }
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let built = Command::new("bash")
        .arg(root.join("scripts/ns3-reference.sh"))
        .arg("--build")
        .status()
        .expect("bash runs");
    assert!(
        built.success(),
        "could not build tests/ns3/reference.cc: install ns-3 3.37 (sudo apt-get install -y \
         libns3-dev g++), or skip explicitly with COVEY_SKIP_NS3_TESTS=1"
    );
    Some(root.join("target/ns3-reference"))
}

/// The layout in ns-3: `covey network FILE --ns3-input` into the reference.
fn run_ns3(bin: &Path, file: &Path, l: &Layout) -> Vec<Row> {
    use std::io::Write;
    let input = stdout(&covey_ok(&[
        "network",
        file.to_str().unwrap(),
        "--ns3-input",
    ]));
    let mut child = Command::new(bin)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the reference starts");
    child
        .stdin
        .take()
        .unwrap()
        .write_all(input.as_bytes())
        .unwrap();
    let out = child.wait_with_output().unwrap();
    assert!(
        out.status.success(),
        "ns-3 on {}: {}",
        l.name,
        String::from_utf8_lossy(&out.stderr)
    );
    rows(&String::from_utf8(out.stdout).unwrap())
}

fn run_covey(file: &Path) -> Vec<Row> {
    rows(&stdout(&covey_ok(&["network", file.to_str().unwrap()])))
}

fn totals(rows: &[Row]) -> (f64, f64) {
    let sent: u64 = rows.iter().map(|r| r.sent).sum();
    let got: u64 = rows.iter().map(|r| r.received).sum();
    let delay: f64 = rows
        .iter()
        .filter(|r| r.received > 0)
        .map(|r| r.delay_s * r.received as f64)
        .sum();
    (got as f64 / sent as f64, delay / got.max(1) as f64)
}

fn compare(
    dir: &Path,
    bin: &Path,
    l: &Layout,
    report: &mut Vec<String>,
    failures: &mut Vec<String>,
) {
    let file = dir.join(format!("{}.toml", l.name));
    std::fs::write(&file, l.toml()).unwrap();
    let (ours, theirs) = (run_covey(&file), run_ns3(bin, &file, l));
    assert_eq!(ours.len(), theirs.len(), "{}: link rows", l.name);
    let (d_ours, t_ours) = totals(&ours);
    let (d_ns3, t_ns3) = totals(&theirs);
    report.push(format!(
        "{:<14} delivery {d_ours:.3} (ns-3 {d_ns3:.3})  mean delay {:.3} ms (ns-3 {:.3} ms)",
        l.name,
        t_ours * 1e3,
        t_ns3 * 1e3
    ));
    if (d_ours - d_ns3).abs() > 0.05 {
        failures.push(format!("{}: delivery {d_ours:.3}, ns-3 {d_ns3:.3}", l.name));
    }
    if d_ns3 > 0.0 && (t_ours - t_ns3).abs() > 0.25 * t_ns3 {
        failures.push(format!(
            "{}: mean delay {t_ours:e} s, ns-3 {t_ns3:e} s",
            l.name
        ));
    }
    for (a, b) in ours.iter().zip(&theirs) {
        assert_eq!((a.src, a.dst, a.sent), (b.src, b.dst, b.sent), "{}", l.name);
        if l.per_link && a.sent > 0 {
            let (ra, rb) = (
                a.received as f64 / a.sent as f64,
                b.received as f64 / b.sent as f64,
            );
            if (ra - rb).abs() > 0.05 {
                failures.push(format!(
                    "{} link {}→{}: {ra:.3}, ns-3 {rb:.3}",
                    l.name, a.src, a.dst
                ));
            }
        }
    }
}

fn broadcast(name: &str, nodes: Vec<[f64; 3]>, extra: &[(&'static str, String)]) -> Layout {
    let mut traffic = vec![
        ("mode", "\"broadcast\"".to_string()),
        ("packet_bytes", "200".into()),
        ("interval_s", "0.01".into()),
        ("duration_s", "3.0".into()),
        ("seed", "1".into()),
    ];
    for (k, v) in extra {
        traffic.retain(|(key, _)| key != k);
        traffic.push((k, v.clone()));
    }
    Layout {
        name: name.into(),
        nodes,
        traffic,
        network: Vec::new(),
        per_link: false,
    }
}

fn disk(n: usize, radius_m: f64, seed: u64) -> Vec<[f64; 3]> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|_| {
            let r = radius_m * rng.random::<f64>().sqrt();
            let a = std::f64::consts::TAU * rng.random::<f64>();
            [r * a.cos(), r * a.sin(), 50.0]
        })
        .collect()
}

#[test]
fn covey_radio_matches_ns3_on_the_specified_and_own_layouts() {
    let Some(bin) = reference() else { return };
    let dir = tempfile::tempdir().unwrap();
    let mut report = Vec::new();
    let mut layouts = Vec::new();
    for n in [2, 5, 10, 20, 50] {
        let duration = if n == 50 { "2.0" } else { "3.0" };
        layouts.push(broadcast(
            &format!("disk{n}"),
            disk(n, 10.0, n as u64),
            &[("duration_s", duration.into())],
        ));
    }
    layouts.push(broadcast(
        "hidden",
        vec![[-400.0, 0.0, 50.0], [400.0, 0.0, 50.0], [0.0, 0.0, 50.0]],
        &[
            ("interval_s", "0.005".into()),
            ("jitter_s", "0.005".into()),
            ("duration_s", "5.0".into()),
            ("senders", "[0, 1]".into()),
        ],
    ));
    layouts.last_mut().unwrap().per_link = true;
    // The edge: 583.6 m at the defaults; 1 % either side is 577.8 and 589.4 m.
    let mut edge = vec![[0.0, 0.0, 0.0]];
    edge.extend([577.0, 583.0, 584.5, 590.0].map(|d| [d, 0.0, 0.0]));
    let mut edge = broadcast("edge", edge, &[("senders", "[0]".into())]);
    edge.per_link = true;
    layouts.push(edge);
    // Unicast against distance: five pairs far apart from one another.
    let ds = [100.0, 400.0, 550.0, 580.0, 600.0];
    let mut nodes = Vec::new();
    for (i, d) in ds.iter().enumerate() {
        let y = 30_000.0 * i as f64;
        nodes.push([0.0, y, 0.0]);
        nodes.push([*d, y, 0.0]);
    }
    let flows: Vec<String> = (0..ds.len())
        .map(|i| format!("[{}, {}, 0.01]", 2 * i, 2 * i + 1))
        .collect();
    layouts.push(Layout {
        name: "unicast".into(),
        nodes,
        traffic: vec![
            ("mode", "\"unicast\"".into()),
            ("packet_bytes", "200".into()),
            ("duration_s", "2.0".into()),
            ("seed", "1".into()),
            ("flows", format!("[{}]", flows.join(", "))),
        ],
        network: Vec::new(),
        per_link: true,
    });
    // covey's own: random positions, other rates and sizes, contention and range together. With
    // jitter, so that which packets meet does not hang on the drawn start times alone (covey's
    // and ns-3's draws differ; strictly periodic contending flows keep whatever pattern of
    // overlaps their starts gave them for the whole run).
    for (k, (rate, bytes, radius)) in [(12, 100, 300.0), (24, 1000, 150.0), (54, 500, 60.0)]
        .into_iter()
        .enumerate()
    {
        let mut l = broadcast(
            &format!("own{k}-{rate}Mbps"),
            disk(12, radius, 100 + k as u64),
            &[
                ("packet_bytes", bytes.to_string()),
                ("interval_s", "0.005".into()),
                ("jitter_s", "0.005".into()),
            ],
        );
        l.network.push(("rate_mbps", rate.to_string()));
        layouts.push(l);
    }
    let mut contended = Layout {
        name: "own-unicast".into(),
        nodes: disk(8, 200.0, 7),
        traffic: vec![
            ("mode", "\"unicast\"".into()),
            ("packet_bytes", "300".into()),
            ("jitter_s", "0.004".into()),
            ("duration_s", "3.0".into()),
            ("seed", "3".into()),
            (
                "flows",
                "[[0, 1, 0.004], [2, 3, 0.004], [4, 5, 0.004], [6, 7, 0.004], [1, 6, 0.01]]".into(),
            ),
        ],
        network: vec![("rate_mbps", "18".into())],
        per_link: false,
    };
    contended.name = "own-unicast".into();
    layouts.push(contended);
    let mut failures = Vec::new();
    for l in &layouts {
        compare(dir.path(), &bin, l, &mut report, &mut failures);
    }
    eprintln!("{}", report.join("\n"));
    assert!(
        failures.is_empty(),
        "against ns-3:\n{}",
        failures.join("\n")
    );
}
