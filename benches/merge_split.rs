//! Merge-and-split for one leader with 10, 100, 1 000 and 10 000 bidders (issue "The coalition
//! game", Speed). `merge_split` times the algorithm on a prepared task context; `formation`
//! includes building that context (bids, distances and channel draws) as a leader would.
//! Run: `cargo bench --bench merge_split`.

use covey::game::{merge_split, random_instance, InstanceTask, TaskContext};
use covey::rng::{stream, Purpose};
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("merge_split");
    for n in [10usize, 100, 1_000, 10_000] {
        let mut rng = stream(1, Purpose::TargetGenerator, &[n as u64]);
        let instance = random_instance(&mut rng, n + 1, 500.0, InstanceTask::Fixed, 7);
        let problem = instance.problem();
        let task = instance.task();
        let bidders = instance.bidders();
        let ctx = TaskContext::new(&problem, task, &bidders).unwrap();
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
                let ctx = TaskContext::new(&problem, task, &bidders).unwrap();
                black_box(merge_split(&ctx, &[]).unwrap())
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
