//! The tables of a run's output, declared once: each file's name and where its rows come from.
//! A folder ([`crate::io::sink::FolderSink`]) and memory ([`crate::io::sink::MemorySink`], read
//! by name from Python) are filled from these lists by the same code, so adding a table is one
//! row type (with the function that makes its rows) and one entry here.

use crate::io::sink::{csv_bytes, file_names, json_bytes, Rows, Table};
use crate::io::Contents;
use crate::mission::{member_rows, task_rows, Finished};
use crate::rounds::RoundsResult;
use crate::scenario::provenance::RUN_JSON;

/// `events.jsonl`: every event of the mission as it happened, streamed.
pub const EVENTS: &str = "events.jsonl";
/// `trajectories.csv`: every UAV every `mission.trajectory_interval_s`, streamed, when asked.
pub const TRAJECTORIES: &str = "trajectories.csv";

/// `messages.csv`: every frame of the negotiation, when it goes over the radio
/// (`network.model = "radio"`, MODEL.md §8c).
pub const MESSAGES: &str = "messages.csv";

/// A mission run's tables (`covey run`, `covey.run`), in the order they are written.
pub const RUN_TABLES: &[Table<Finished>] = &[
    Table {
        file: EVENTS,
        rows: Rows::Streamed,
    },
    Table {
        file: "timeseries.csv",
        rows: Rows::Whole(|f| csv_bytes(&f.timeseries)),
    },
    Table {
        file: "tasks.csv",
        rows: Rows::Whole(|f| csv_bytes(&task_rows(&f.records, &f.summary.targets))),
    },
    Table {
        file: "targets.csv",
        rows: Rows::Whole(|f| csv_bytes(&f.summary.targets)),
    },
    Table {
        file: "members.csv",
        rows: Rows::Whole(|f| csv_bytes(&member_rows(&f.records))),
    },
    Table {
        file: TRAJECTORIES,
        rows: Rows::Streamed,
    },
    Table {
        file: MESSAGES,
        rows: Rows::WholeIf(|f| f.messages.as_ref().map(|m| csv_bytes(m))),
    },
    Table {
        file: "summary.json",
        rows: Rows::Whole(|f| json_bytes(&f.summary)),
    },
];

/// A rounds run's tables (`covey rounds`, `covey.rounds`).
pub const ROUNDS_TABLES: &[Table<RoundsResult>] = &[
    Table {
        file: "rounds.csv",
        rows: Rows::Whole(|r| csv_bytes(&r.round_rows())),
    },
    Table {
        file: "members.csv",
        rows: Rows::Whole(|r| csv_bytes(&r.member_rows())),
    },
    Table {
        file: "credits.csv",
        rows: Rows::Whole(|r| csv_bytes(&r.credit_rows())),
    },
];

const RUN_NAMES: [&str; RUN_TABLES.len() + 1] = file_names(RUN_TABLES, RUN_JSON);
const ROUNDS_NAMES: [&str; ROUNDS_TABLES.len() + 1] = file_names(ROUNDS_TABLES, RUN_JSON);

/// The files of a run's output folder (`trajectories.csv` only when asked for, `messages.csv`
/// only over the radio).
pub const RUN_FILES: Contents = Contents::Files(&RUN_NAMES);

/// The files of a rounds run's output folder.
pub const ROUNDS_FILES: Contents = Contents::Files(&ROUNDS_NAMES);
