//! A formation method from outside covey (what the Python package's `covey.run(..., method=f)`
//! plugs in): a `CustomMethod` flies a mission exactly as the built-in method it reimplements,
//! ids are checked, and the in-memory run is byte for byte the run folder.

use covey::game::{
    formed_from_ids, Allocator, CustomAllocator, CustomMethod, Formed, GameError, Method,
    TaskContext,
};
use covey::mission::{EventLog, Mission, RunOptions};
use covey::model::UavId;
use covey::runs::{self, RunOutput};
use covey::scenario::provenance::{Invocation, RunRecord};
use std::sync::Arc;

/// `closest` written against the allocator interface by ids, as a Python user writes it.
struct ClosestById;

impl Allocator for ClosestById {
    fn allocate(&self, ctx: &TaskContext<'_>, fixed: &[usize]) -> Result<Formed, GameError> {
        let mut chosen: Vec<usize> = std::iter::once(0).chain(fixed.iter().copied()).collect();
        let mut order: Vec<usize> = (1..ctx.len()).collect();
        order.sort_by(|&a, &b| {
            let (p, q) = (&ctx.candidates[a], &ctx.candidates[b]);
            p.distance_m.total_cmp(&q.distance_m).then(p.id.cmp(&q.id))
        });
        for i in order {
            let mut sorted = chosen.clone();
            sorted.sort_unstable();
            if ctx.covers(&sorted) {
                break;
            }
            if !chosen.contains(&i) {
                chosen.push(i);
            }
        }
        let ids: Vec<UavId> = chosen.iter().map(|&i| ctx.candidates[i].id).collect();
        formed_from_ids(ctx, fixed, &ids, "closest")
    }
}

/// Returns a UAV that is not a candidate.
struct Stranger;

impl Allocator for Stranger {
    fn allocate(&self, ctx: &TaskContext<'_>, fixed: &[usize]) -> Result<Formed, GameError> {
        formed_from_ids(ctx, fixed, &[UavId(999)], "stranger")
    }
}

fn paper() -> covey::scenario::Scenario {
    covey::scenario::resolve("paper").unwrap()
}

fn in_memory(m: Mission, until: f64) -> runs::MemoryRun {
    runs::run_in_memory(m, Some(until), true, || false, |_| {}).unwrap()
}

#[test]
fn a_custom_method_flies_as_the_method_it_reimplements() {
    let s = paper();
    let closest = covey::scenario::Overrides::method(Method::Closest)
        .apply(s.clone())
        .unwrap();
    let builtin = in_memory(
        Mission::new(&closest, RunOptions::default(), EventLog::discard()),
        200.0,
    );
    let custom =
        Mission::new(&s, RunOptions::default(), EventLog::discard()).with_method(CustomMethod {
            name: "closest".into(),
            allocator: CustomAllocator::Each(Arc::new(ClosestById)),
        });
    assert_eq!(custom.method_name(), "closest");
    let custom = in_memory(custom, 200.0);
    assert!(builtin.summary.completed + builtin.summary.failed > 0);
    for f in ["events.jsonl", "tasks.csv", "summary.json"] {
        assert_eq!(custom.file(f), builtin.file(f), "{f}");
    }
}

#[test]
fn ids_that_did_not_bid_are_an_error_naming_them() {
    let s = paper();
    let m =
        Mission::new(&s, RunOptions::default(), EventLog::discard()).with_method(CustomMethod {
            name: "stranger".into(),
            allocator: CustomAllocator::Each(Arc::new(Stranger)),
        });
    let e = runs::run_in_memory(m, Some(100.0), false, || false, |_| {}).unwrap_err();
    let text = e.to_string();
    assert!(
        text.contains("the allocator `stranger` failed on task"),
        "{text}"
    );
    assert!(text.contains("UAV(s) 999 that did not bid"), "{text}");
}

#[test]
fn the_in_memory_run_is_the_run_folder() {
    let s = paper();
    let dir = tempfile::tempdir().unwrap();
    let record = RunRecord::new(
        &s,
        Invocation::Run {
            until_s: Some(120.0),
            trajectories: true,
        },
        vec!["covey".into()],
    );
    let out = RunOutput {
        dir: dir.path(),
        record: &record,
        trajectories: true,
        show_progress: false,
    };
    let request = runs::Request::new(s.clone(), &Default::default())
        .and_then(|r| r.until(Some(120.0), "until"))
        .unwrap();
    runs::run_to_dir(&request, out, || false).unwrap();
    let mem = in_memory(
        Mission::new(&s, RunOptions::default(), EventLog::discard()),
        120.0,
    );
    let read = |n: &str| std::fs::read(dir.path().join(n)).ok();
    // Every table of the run's list, in memory as in the folder (both without messages.csv:
    // the ideal network), and nothing else.
    for t in runs::RUN_TABLES {
        assert_eq!(
            mem.file(t.file).map(<[u8]>::to_vec),
            read(t.file),
            "{}",
            t.file
        );
    }
    assert!(read("messages.csv").is_none());
    let written = runs::RUN_TABLES
        .iter()
        .filter(|t| read(t.file).is_some())
        .count();
    assert_eq!(mem.files.len(), written);
    assert_eq!(written, runs::RUN_TABLES.len() - 1);
}
