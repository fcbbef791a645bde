//! Merge-and-split for one leader with 10, 100, 1 000 and 10 000 bidders (issue "The coalition
//! game", Speed). `merge_split` times the algorithm on a prepared task context; `formation`
//! includes building that context (bids, distances and channel draws) as a leader would.
//! Run: `cargo bench --bench merge_split`.

use covey::comms::CommsSettings;
use covey::game::{
    consumable_types, merge_split, random_uavs, Channels, GameSettings, Problem, TaskContext,
};
use covey::model::{Base, ResourceType, Task, Uav};
use covey::rng::{stream, Purpose};
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use glam::DVec3;
use std::hint::black_box;

fn fleet(n: usize) -> (Vec<ResourceType>, Vec<Uav>, Vec<Task>) {
    let mut r = stream(1, Purpose::TargetGenerator, &[n as u64]);
    let resources = consumable_types(5);
    let uavs = random_uavs(&mut r, n + 1, 500.0, 5);
    let tasks = vec![Task {
        id: 1,
        leader: 1,
        position: DVec3::new(10.0, -20.0, 0.0),
        requirement: vec![1.5; 5],
    }];
    (resources, uavs, tasks)
}

fn bench(c: &mut Criterion) {
    let game = GameSettings {
        kappa: 2.5,
        snr_threshold: 0.05,
        ..Default::default()
    };
    let comms = CommsSettings::default();
    let channels = Channels::drawn(7, 0);
    let mut g = c.benchmark_group("merge_split");
    for n in [10usize, 100, 1_000, 10_000] {
        let (resources, uavs, tasks) = fleet(n);
        let problem = Problem {
            resources: &resources,
            uavs: &uavs,
            tasks: &tasks,
            base: Base::default(),
            field_radius_m: 500.0,
            game: &game,
            comms: &comms,
            channels: &channels,
            busy: &[],
        };
        let bidders: Vec<u32> = (2..=n as u32 + 1).collect();
        let ctx = TaskContext::new(&problem, &tasks[0], &bidders).unwrap();
        let formed = merge_split(&ctx, &[]).unwrap();
        eprintln!(
            "n = {n}: coalition of {} (merges {}, splits {}), v = {:.4}",
            formed.members.len(),
            formed.merges,
            formed.splits,
            formed.value.total
        );
        g.throughput(Throughput::Elements(n as u64));
        g.bench_with_input(BenchmarkId::new("merge_split", n), &n, |b, _| {
            b.iter(|| black_box(merge_split(&ctx, &[]).unwrap()))
        });
        g.bench_with_input(BenchmarkId::new("formation", n), &n, |b, _| {
            b.iter(|| {
                let ctx = TaskContext::new(&problem, &tasks[0], &bidders).unwrap();
                black_box(merge_split(&ctx, &[]).unwrap())
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
