//! Merge-and-split for one leader with 10, 100, 1 000 and 10 000 bidders (issue "The coalition
//! game", Speed). `merge_split` times the algorithm on a prepared task context; `formation`
//! includes building that context (bids, distances and channel draws) as a leader would.
//! `crowd` is issue 12's case 5: one task that needs most of 400 or 1 000 bidders holding
//! U(0, 0.1) of each type, so the coalition grows to hundreds of members; and the negotiation of
//! 200 such tasks over 800 UAVs.
//! Run: `cargo bench --bench merge_split`.

use covey::game::{
    crowd_instance, form_coalitions, merge_split, merge_split_plus, merge_split_with,
    random_instance, InstanceTask, Method, Scan, TaskContext,
};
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
        let every = merge_split_with(&ctx, &[], Scan::Every).unwrap();
        eprintln!(
            "n = {n}: coalition of {} (merges {}, splits {}), v = {:.4}, {} evaluations ({} \
             trying every move)",
            formed.members.len(),
            formed.merges,
            formed.splits,
            formed.value.total,
            formed.evaluations,
            every.evaluations
        );
        g.throughput(Throughput::Elements(n as u64));
        g.bench_with_input(BenchmarkId::new("merge_split", n), &n, |b, _| {
            b.iter(|| black_box(merge_split(&ctx, &[]).unwrap()))
        });
        g.bench_with_input(BenchmarkId::new("merge_split every move", n), &n, |b, _| {
            b.iter(|| black_box(merge_split_with(&ctx, &[], Scan::Every).unwrap()))
        });
        g.bench_with_input(BenchmarkId::new("merge_split_plus", n), &n, |b, _| {
            b.iter(|| black_box(merge_split_plus(&ctx, &[]).unwrap()))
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

fn crowd(c: &mut Criterion) {
    let mut g = c.benchmark_group("crowd");
    g.sample_size(20);
    for n in [400usize, 1_000] {
        let mut rng = stream(5, Purpose::TargetGenerator, &[n as u64 + 1]);
        let instance = crowd_instance(&mut rng, n + 1, 1, 0.8, 7);
        let problem = instance.problem();
        let task = instance.task();
        let bidders = instance.bidders();
        let ctx = TaskContext::new(&problem, task, &bidders).unwrap();
        let formed = merge_split(&ctx, &[]).unwrap();
        let every = merge_split_with(&ctx, &[], Scan::Every).unwrap();
        eprintln!(
            "crowd n = {n}: coalition of {} (merges {}, splits {}), v = {:.4}, feasible {}, \
             {} evaluations ({} trying every move)",
            formed.members.len(),
            formed.merges,
            formed.splits,
            formed.value.total,
            formed.value.feasible,
            formed.evaluations,
            every.evaluations
        );
        g.bench_with_input(BenchmarkId::new("merge_split", n), &n, |b, _| {
            b.iter(|| black_box(merge_split(&ctx, &[]).unwrap()))
        });
        g.bench_with_input(BenchmarkId::new("merge_split every move", n), &n, |b, _| {
            b.iter(|| black_box(merge_split_with(&ctx, &[], Scan::Every).unwrap()))
        });
        g.bench_with_input(BenchmarkId::new("merge_split_plus", n), &n, |b, _| {
            b.iter(|| black_box(merge_split_plus(&ctx, &[]).unwrap()))
        });
        g.bench_with_input(BenchmarkId::new("form_coalitions", n), &n, |b, _| {
            b.iter(|| black_box(form_coalitions(&problem, Method::MergeSplit).unwrap()))
        });
    }
    let mut rng = stream(5, Purpose::TargetGenerator, &[800, 200]);
    let instance = crowd_instance(&mut rng, 800, 200, 0.8, 7);
    let problem = instance.problem();
    let f = form_coalitions(&problem, Method::MergeSplit).unwrap();
    eprintln!(
        "crowd 200 tasks / 800 UAVs: {} rounds, {} No answers, {} formed",
        f.negotiation_rounds,
        f.no_answers,
        f.coalitions.iter().filter(|c| c.formed).count()
    );
    g.sample_size(10);
    g.bench_function("form_coalitions/200 tasks, 800 UAVs", |b| {
        b.iter(|| black_box(form_coalitions(&problem, Method::MergeSplit).unwrap()))
    });
    g.finish();
}

/// Where merge-split-plus does its extra work: instances whose merge-split coalition is
/// infeasible (every amount scaled down, so covering a type takes several bidders at once and
/// single merges stall), the seeds chosen by the eprintln'd check. Issue 15's target:
/// merge_split_plus ≤ 3× merge_split at 1 000 bidders.
fn stalled(c: &mut Criterion) {
    let mut g = c.benchmark_group("stalled");
    g.sample_size(20);
    for n in [100usize, 1_000] {
        let mut rng = stream(3, Purpose::TargetGenerator, &[n as u64]);
        let mut instance = random_instance(&mut rng, n + 1, 500.0, InstanceTask::Fixed, 7);
        // Type 1 needs 1.7; the leader holds none and every bidder 0.9, so one bidder leaves it
        // short (−L) and it takes two at once.
        instance.tasks[0].requirement = vec![1.7, 0.0, 0.0, 0.0, 0.0];
        for u in &mut instance.uavs {
            u.resources[0] = if u.id == 1 { 0.0 } else { 0.9 };
            u.credit *= 0.01;
        }
        let problem = instance.problem();
        let task = instance.task();
        let bidders = instance.bidders();
        let ctx = TaskContext::new(&problem, task, &bidders).unwrap();
        let ms = merge_split(&ctx, &[]).unwrap();
        let plus = merge_split_plus(&ctx, &[]).unwrap();
        eprintln!(
            "stalled n = {n}: merge-split {} members, feasible {}, v = {:.4}; merge-split-plus {} \
             members, feasible {}, v = {:.4}, {} evaluations",
            ms.members.len(),
            ms.value.feasible,
            ms.value.total,
            plus.members.len(),
            plus.value.feasible,
            plus.value.total,
            plus.evaluations
        );
        g.bench_with_input(BenchmarkId::new("merge_split", n), &n, |b, _| {
            b.iter(|| black_box(merge_split(&ctx, &[]).unwrap()))
        });
        g.bench_with_input(BenchmarkId::new("merge_split_plus", n), &n, |b, _| {
            b.iter(|| black_box(merge_split_plus(&ctx, &[]).unwrap()))
        });
    }
    g.finish();
}

criterion_group!(benches, bench, crowd, stalled);
criterion_main!(benches);
