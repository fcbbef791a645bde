//! The physics mission's step against bare Rapier on the same bodies (the speed target of the README's performance table).
//! `mission/<scenario>` times one simulated second of the mission (controller, sensors, game,
//! events discarded); `bare/<scenario>` times one second of Rapier stepping the same bodies
//! with their thrust set once. Each iteration starts from the state the previous one left, so
//! the figures are of a mission in progress, not of its set-up.
//! `line_of_sight/swarm-1k-city` times one parry3d ray cast (MODEL.md §8b) among that scenario's
//! 200 blocks, from a UAV's altitude to a ground point, over 1 000 fixed segments.
//! Run: `cargo bench --bench mission`; the full-length figures come from
//! `covey run SCENARIO --bench`.

use covey::mission::{EventLog, Mission, RunOptions};
use covey::scenario::{self, Scenario};
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};

fn load(name: &str) -> Scenario {
    let path = format!("{}/scenarios/{name}.toml", env!("CARGO_MANIFEST_DIR"));
    scenario::load(std::path::Path::new(&path)).expect("scenario loads")
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("one_sim_second");
    g.sample_size(10);
    for name in ["paper", "swarm-1k"] {
        let s = load(name);
        let steps = (1.0 / s.physics().dt_s).round() as u64;
        g.throughput(Throughput::Elements(steps));
        let mut m = Mission::new(&s, RunOptions::default(), EventLog::discard());
        g.bench_function(BenchmarkId::new("mission", name), |b| {
            b.iter(|| {
                for _ in 0..steps {
                    m.step().expect("mission step");
                }
            })
        });
        let mut w = m.bare_world();
        w.hover_all();
        for i in 0..m.uavs().len() {
            w.set_velocity(i, m.uav_velocity(i));
        }
        g.bench_function(BenchmarkId::new("bare", name), |b| {
            b.iter(|| {
                for _ in 0..steps {
                    w.step();
                }
            })
        });
    }
    g.finish();
    let s = load("swarm-1k-city");
    let obstacles = s.obstacles();
    let mut r = covey::rng::stream(1, covey::rng::Purpose::AuthoredScenario, &[]);
    let mut point = |z: f64| {
        let (x, y) = (
            covey::rng::uniform(&mut r, -1300.0, 1300.0),
            covey::rng::uniform(&mut r, -1300.0, 1300.0),
        );
        glam::DVec3::new(x, y, z)
    };
    let segments: Vec<(glam::DVec3, glam::DVec3)> =
        (0..1000).map(|_| (point(90.0), point(0.0))).collect();
    let mut g = c.benchmark_group("line_of_sight");
    g.throughput(Throughput::Elements(segments.len() as u64));
    g.bench_function(BenchmarkId::new("cast", "swarm-1k-city"), |b| {
        b.iter(|| {
            segments
                .iter()
                .filter(|(a, b)| obstacles.line_of_sight(*a, *b))
                .count()
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
