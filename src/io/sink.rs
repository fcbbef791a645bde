//! Where an output's tables go (rapier's `EventHandler`: the simulation hands rows over, the
//! sink decides where they land). A [`Table`] names one file of an output and how its rows are
//! produced; a [`Sink`] takes whole files and streams by name: [`FolderSink`] stages them in a
//! folder put in place whole ([`Staged`]), [`MemorySink`] keeps them in memory to be read back
//! by name (the Python package). The rows are turned into bytes here, once: CSV with the header
//! from the row type ([`csv_bytes`], [`CsvRows`]), JSON lines ([`JsonLines`]), pretty JSON
//! ([`json_bytes`]).
//!
//! Plain I/O over serde; it knows no table of its own.

use super::{Contents, Staged, WriteError};
use serde::Serialize;
use std::collections::BTreeMap;
use std::io::Write;
use std::sync::{Arc, Mutex};

/// One file of an output: its name and how its content comes from `S`, the finished run.
pub struct Table<S> {
    /// File name in the output folder (and the key a memory sink reads it by).
    pub file: &'static str,
    /// Where its rows come from.
    pub rows: Rows<S>,
}

/// How a [`Table`]'s rows reach its file.
pub enum Rows<S> {
    /// Streamed while the run goes (the caller opens [`Sink::stream`] and hands the writer to
    /// whatever emits the rows).
    Streamed,
    /// Written whole from the finished run, as bytes ([`csv_bytes`], [`json_bytes`]).
    Whole(fn(&S) -> Vec<u8>),
    /// Written whole when the run has it (`None`: no file).
    WholeIf(fn(&S) -> Option<Vec<u8>>),
}

/// The file names of `tables`, then `also` (e.g. `run.json`), for [`Contents::Files`]: `T` is
/// `tables.len() + 1` (a mismatch fails to compile).
pub const fn file_names<S, const T: usize>(
    tables: &[Table<S>],
    also: &'static str,
) -> [&'static str; T] {
    assert!(tables.len() + 1 == T, "T must be tables.len() + 1");
    let mut out = [""; T];
    let mut i = 0;
    while i < tables.len() {
        out[i] = tables[i].file;
        i += 1;
    }
    out[i] = also;
    out
}

/// Where the files of one output go, by name.
pub trait Sink {
    /// A writer for `file`, whose rows are streamed as they come.
    fn stream(&mut self, file: &'static str) -> Result<Box<dyn Write + Send>, WriteError>;
    /// `file`, whole.
    fn put(&mut self, file: &'static str, bytes: Vec<u8>) -> Result<(), WriteError>;
}

/// Writes every [`Rows::Whole`] table of `tables` from `run` into `sink`, in order.
pub fn put_whole<S>(sink: &mut dyn Sink, tables: &[Table<S>], run: &S) -> Result<(), WriteError> {
    for t in tables {
        match t.rows {
            Rows::Whole(bytes) => sink.put(t.file, bytes(run))?,
            Rows::WholeIf(bytes) => {
                if let Some(b) = bytes(run) {
                    sink.put(t.file, b)?;
                }
            }
            Rows::Streamed => {}
        }
    }
    Ok(())
}

/// A folder written whole or not at all: every file staged, put in place by [`FolderSink::commit`].
pub struct FolderSink {
    staged: Staged,
    contents: Contents,
    files: Vec<&'static str>,
}

/// What a folder sink put in place: the folder and its files, in the order of its contents.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Written {
    /// The folder.
    pub dir: std::path::PathBuf,
    /// Its files.
    pub files: Vec<&'static str>,
}

impl std::fmt::Display for Written {
    /// `DIR/{a, b, …}`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{{{}}}", self.dir.display(), self.files.join(", "))
    }
}

impl FolderSink {
    /// A sink for the folder `dir`, which will hold `contents` and nothing else.
    pub fn new(dir: &std::path::Path, contents: Contents) -> Result<FolderSink, WriteError> {
        Ok(FolderSink {
            staged: Staged::new(dir, contents)?,
            contents,
            files: Vec::new(),
        })
    }

    /// Where `file` ends up.
    pub fn target(&self, file: &str) -> std::path::PathBuf {
        self.staged.target().join(file)
    }

    /// Puts the folder in place and says what it holds.
    pub fn commit(self) -> Result<Written, WriteError> {
        let dir = self.staged.target().to_path_buf();
        let Contents::Files(order) = self.contents else {
            self.staged.commit()?;
            return Ok(Written {
                dir,
                files: self.files,
            });
        };
        self.staged.commit()?;
        let files = order
            .iter()
            .copied()
            .filter(|n| self.files.contains(n))
            .collect();
        Ok(Written { dir, files })
    }
}

impl Sink for FolderSink {
    fn stream(&mut self, file: &'static str) -> Result<Box<dyn Write + Send>, WriteError> {
        let f = self.staged.create(file)?;
        self.files.push(file);
        Ok(Box::new(std::io::BufWriter::with_capacity(1 << 20, f)))
    }

    fn put(&mut self, file: &'static str, bytes: Vec<u8>) -> Result<(), WriteError> {
        self.staged.write(file, bytes)?;
        self.files.push(file);
        Ok(())
    }
}

/// Files kept in memory, read back by name.
#[derive(Default)]
pub struct MemorySink {
    files: BTreeMap<&'static str, Shared>,
}

impl MemorySink {
    /// Every file written, by name (a stream's bytes as far as its writer was flushed: finish
    /// or drop the writers first).
    pub fn into_files(self) -> BTreeMap<&'static str, Vec<u8>> {
        self.files
            .into_iter()
            .map(|(k, v)| (k, std::mem::take(&mut *v.bytes())))
            .collect()
    }
}

impl Sink for MemorySink {
    fn stream(&mut self, file: &'static str) -> Result<Box<dyn Write + Send>, WriteError> {
        let buf = Shared::default();
        self.files.insert(file, buf.clone());
        // Buffered as a folder's streams are: a row is many small writes, each a lock here.
        Ok(Box::new(std::io::BufWriter::with_capacity(1 << 20, buf)))
    }

    fn put(&mut self, file: &'static str, bytes: Vec<u8>) -> Result<(), WriteError> {
        self.files.insert(file, Shared(Arc::new(Mutex::new(bytes))));
        Ok(())
    }
}

/// A writer into a buffer that stays readable after its writer is dropped.
#[derive(Clone, Default)]
struct Shared(Arc<Mutex<Vec<u8>>>);

impl Shared {
    fn bytes(&self) -> std::sync::MutexGuard<'_, Vec<u8>> {
        // A poisoned lock only means a writer panicked mid-write; the bytes are still the file's.
        self.0.lock().unwrap_or_else(|e| e.into_inner())
    }
}

impl Write for Shared {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.bytes().extend_from_slice(buf);
        Ok(buf.len())
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

/// Rows handed over one at a time (the mission's events and trajectory samples).
pub trait RowSink<R>: Send {
    /// Writes `row`.
    fn row(&mut self, row: &R) -> std::io::Result<()>;
    /// Flushes what was written.
    fn finish(&mut self) -> std::io::Result<()>;
}

/// Rows as JSON lines, one object a line.
pub struct JsonLines<W: Write + Send>(pub W);

impl<R: Serialize, W: Write + Send> RowSink<R> for JsonLines<W> {
    fn row(&mut self, row: &R) -> std::io::Result<()> {
        serde_json::to_writer(&mut self.0, row).map_err(std::io::Error::other)?;
        self.0.write_all(b"\n")
    }
    fn finish(&mut self) -> std::io::Result<()> {
        self.0.flush()
    }
}

/// Rows as CSV, the header (from the row type, as [`csv_bytes`] writes it) first.
pub struct CsvRows<W: Write + Send> {
    out: csv::Writer<W>,
}

impl<W: Write + Send> CsvRows<W> {
    /// A CSV stream of `R` rows into `out`, its header written now.
    pub fn new<R: Serialize + Default>(mut out: W) -> std::io::Result<CsvRows<W>> {
        out.write_all(&csv_bytes::<R>(&[]))?;
        Ok(CsvRows {
            out: csv::WriterBuilder::new()
                .has_headers(false)
                .terminator(csv::Terminator::Any(b'\n'))
                .from_writer(out),
        })
    }
}

impl<R: Serialize, W: Write + Send> RowSink<R> for CsvRows<W> {
    fn row(&mut self, row: &R) -> std::io::Result<()> {
        self.out.serialize(row).map_err(std::io::Error::other)
    }
    fn finish(&mut self) -> std::io::Result<()> {
        self.out.flush()
    }
}

/// A whole CSV table ([`super::csv_table`]) as bytes.
pub fn csv_bytes<R: Serialize + Default>(rows: &[R]) -> Vec<u8> {
    super::csv_table(rows).into_bytes()
}

/// `value` as pretty JSON and a final newline.
pub fn json_bytes<T: Serialize>(value: &T) -> Vec<u8> {
    let mut s = serde_json::to_string_pretty(value).unwrap_or_default();
    s.push('\n');
    s.into_bytes()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Clone, Debug, Default, PartialEq, Serialize)]
    struct Row {
        t_s: f64,
        uav: u32,
    }

    const TABLES: &[Table<Vec<Row>>] = &[
        Table {
            file: "a.jsonl",
            rows: Rows::Streamed,
        },
        Table {
            file: "b.csv",
            rows: Rows::Whole(|rows| csv_bytes(rows)),
        },
    ];
    const NAMES: [&str; TABLES.len() + 1] = file_names(TABLES, "run.json");

    /// The same rows through the folder sink and the memory sink give the same bytes, the
    /// memory's read back by name, and the folder says what it holds in the contents' order.
    #[test]
    fn folder_and_memory_sinks_hold_the_same_tables() {
        let rows = vec![Row { t_s: 0.5, uav: 3 }, Row { t_s: 1.0, uav: 4 }];
        let fill = |sink: &mut dyn Sink| {
            let mut lines = JsonLines(sink.stream("a.jsonl").unwrap());
            for r in &rows {
                lines.row(r).unwrap();
            }
            RowSink::<Row>::finish(&mut lines).unwrap();
            drop(lines);
            put_whole(sink, TABLES, &rows).unwrap();
        };
        let mut memory = MemorySink::default();
        fill(&mut memory);
        let files = memory.into_files();
        assert_eq!(files["b.csv"], b"t_s,uav\n0.5,3\n1.0,4\n");
        assert_eq!(
            files["a.jsonl"],
            b"{\"t_s\":0.5,\"uav\":3}\n{\"t_s\":1.0,\"uav\":4}\n"
        );
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path().join("out");
        let mut folder = FolderSink::new(&dir, Contents::Files(&NAMES)).unwrap();
        // Written in another order than the contents list: the report keeps the list's.
        folder.put("b.csv", csv_bytes(&rows)).unwrap();
        let mut lines = JsonLines(folder.stream("a.jsonl").unwrap());
        for r in &rows {
            lines.row(r).unwrap();
        }
        RowSink::<Row>::finish(&mut lines).unwrap();
        drop(lines);
        let written = folder.commit().unwrap();
        assert_eq!(written.files, vec!["a.jsonl", "b.csv"]);
        assert_eq!(
            written.to_string(),
            format!("{}/{{a.jsonl, b.csv}}", dir.display())
        );
        for (name, bytes) in &files {
            assert_eq!(&std::fs::read(dir.join(name)).unwrap(), bytes, "{name}");
        }
    }

    #[test]
    fn a_csv_stream_starts_with_its_header_even_without_rows() {
        let mut out = Vec::new();
        let mut rows = CsvRows::new::<Row>(&mut out).unwrap();
        RowSink::<Row>::finish(&mut rows).unwrap();
        drop(rows);
        assert_eq!(out, b"t_s,uav\n");
    }
}
