//! Writing output files: atomic writes through a uniquely named temporary file, output folders
//! put in place whole ([`Staged`]), CSV tables with their header from the row type
//! ([`csv_table`], [`IdList`]), and write errors that name their file.
//!
//! Used by rounds, the mission's outputs, the frames of `covey render` and the studies. It
//! depends on nothing else in the crate.

pub mod sink;

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// A file or folder that could not be written. Its message holds the I/O error's, which is
/// therefore not also given as its `source` (a chain printed whole would say it twice).
#[derive(Debug, thiserror::Error)]
#[error("writing {}: {error}", path.display())]
pub struct WriteError {
    /// The file or folder.
    pub path: PathBuf,
    /// The I/O error.
    pub error: std::io::Error,
}

/// Wraps an I/O error on `path` into a [`WriteError`] (for `map_err`).
pub fn write_err(path: &Path) -> impl FnOnce(std::io::Error) -> WriteError + '_ {
    move |error| WriteError {
        path: path.to_path_buf(),
        error,
    }
}

/// A file or folder that could not be read. Its message holds the I/O error's, as
/// [`WriteError`]'s does.
#[derive(Debug, thiserror::Error)]
#[error("reading {}: {error}", path.display())]
pub struct ReadError {
    /// The file or folder.
    pub path: PathBuf,
    /// The I/O error.
    pub error: std::io::Error,
}

/// Wraps an I/O error on `path` into a [`ReadError`] (for `map_err`).
pub fn read_err(path: &Path) -> impl FnOnce(std::io::Error) -> ReadError + '_ {
    move |error| ReadError {
        path: path.to_path_buf(),
        error,
    }
}

/// Reads `path` whole as text; the error names the file.
pub fn read_to_string(path: &Path) -> Result<String, ReadError> {
    std::fs::read_to_string(path).map_err(read_err(path))
}

/// Writes `bytes` to `path` through a temporary file beside it and a rename, so a reader never
/// sees a half-written file, and a failed write (a full disk) leaves the old file and no
/// temporary. The temporary name is unique per process and call, so concurrent writers of the
/// same folder never share one. The error names `path`, never the temporary.
pub fn write_atomic(path: &Path, bytes: impl AsRef<[u8]>) -> Result<(), WriteError> {
    static NEXT: AtomicU64 = AtomicU64::new(0);
    let n = NEXT.fetch_add(1, Ordering::Relaxed);
    let mut name = path.file_name().unwrap_or_default().to_os_string();
    name.push(format!(".{}.{n}.tmp", std::process::id()));
    let tmp = path.with_file_name(name);
    if let Err(error) = std::fs::write(&tmp, bytes) {
        let _ = std::fs::remove_file(&tmp);
        return Err(write_err(path)(error));
    }
    finish_partial(&tmp, path)
}

/// Puts a complete temporary file `partial` in place as `path` by a rename (the last step of
/// [`write_atomic`], and of a file streamed into a temporary, such as a video); if the rename
/// fails the temporary is removed. The error names `path`.
pub fn finish_partial(partial: &Path, path: &Path) -> Result<(), WriteError> {
    std::fs::rename(partial, path).map_err(|error| {
        let _ = std::fs::remove_file(partial);
        write_err(path)(error)
    })
}

/// Which names in an output folder belong to the output being written. Replacing a folder whole
/// is only done when everything in it is the output's own, so `--out` pointed at a folder that
/// holds anything else never loses it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Contents {
    /// These file names (and the temporaries earlier versions left beside them: the name
    /// followed by `.part`, or by anything ending in `.tmp`).
    Files(&'static [&'static str]),
    /// `PREFIX<digits>EXT`, e.g. `frame_0001.png`, and the files named in `also`.
    Numbered {
        /// Before the number.
        prefix: &'static str,
        /// After the number.
        ext: &'static str,
        /// Other files of the output (e.g. `run.json`).
        also: &'static [&'static str],
    },
}

impl Contents {
    /// Whether `name` is one of this output's files.
    pub fn owns(&self, name: &str) -> bool {
        match *self {
            Contents::Files(names) => names.iter().any(|n| {
                name == *n
                    || name.strip_prefix(n).is_some_and(|rest| {
                        rest == ".part" || (rest.starts_with('.') && rest.ends_with(".tmp"))
                    })
            }),
            Contents::Numbered { prefix, ext, also } => {
                also.contains(&name)
                    || name
                        .strip_prefix(prefix)
                        .and_then(|r| r.strip_suffix(ext))
                        .is_some_and(|d| !d.is_empty() && d.bytes().all(|b| b.is_ascii_digit()))
            }
        }
    }
}

/// How a [`Staged`] folder is put in place.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Place {
    /// No folder there yet: the staging folder is renamed to it.
    New,
    /// A folder of this output's files only: renamed aside, the staging folder renamed in, the
    /// old one removed.
    Replace,
    /// A folder that also holds other things (or a mount point, or a link): the staging folder
    /// sits inside it and each finished file is renamed in; this output's stale files are removed.
    Merge,
}

/// An output folder written whole or not at all (issue 12, case 11).
///
/// Every file is written into a hidden staging folder beside the target, `.NAME.tmp-<pid>`, and
/// only [`Staged::commit`] puts them in place, after all are complete; dropping it uncommitted
/// (a write failed, a full disk) removes the staging folder and leaves the previous folder as it
/// was. Replacing a previous run renames it aside to `.NAME.old-<pid>`, renames the new folder
/// in and then removes the old one: between the two renames (microseconds) the folder is absent,
/// never half old and half new. Where the target also holds files this output does not own, is
/// a mount point or a link, nothing else in it is touched: the staging folder is made inside
/// it and each finished file renamed in, so each file is whole and the set changes within
/// microseconds. A process killed outright (SIGKILL, power loss) can leave a hidden staging
/// folder behind but never a half-written visible file.
#[derive(Debug)]
pub struct Staged {
    target: PathBuf,
    staging: PathBuf,
    /// Where [`Place::Replace`] moves the old folder: `.NAME.old-<pid>` beside it.
    aside: PathBuf,
    place: Place,
    contents: Contents,
    committed: bool,
}

/// Removes the staging folders beside `staging` (same name but for the pid) that a process which
/// no longer runs left behind: a second SIGINT/SIGTERM ends `covey` at once (issue 28, case 3),
/// before it can clean up. Only `…tmp-PID` folders, never an `…old-PID` one (which may hold the
/// previous output), and only where a process's liveness can be told (Linux's `/proc`).
fn remove_dead_staging(staging: &Path) {
    if !cfg!(target_os = "linux") || !Path::new("/proc/self").exists() {
        return;
    }
    let (Some(parent), Some(name)) = (staging.parent(), staging.file_name()) else {
        return;
    };
    let name = name.to_string_lossy();
    let Some(stem) = name.rfind('-').map(|k| &name[..=k]) else {
        return;
    };
    let Ok(entries) = std::fs::read_dir(parent) else {
        return;
    };
    for e in entries.flatten() {
        let other = e.file_name();
        let other = other.to_string_lossy();
        let Some(pid) = other.strip_prefix(stem).and_then(|p| p.parse::<u32>().ok()) else {
            continue;
        };
        let alive = Path::new("/proc").join(pid.to_string()).exists();
        if pid != std::process::id() && !alive {
            let _ = std::fs::remove_dir_all(e.path());
        }
    }
}

impl Staged {
    /// Starts writing output folder `target`, whose files are `contents`: creates its parent if
    /// needed and the staging folder. Fails if `target` exists and is not a folder.
    pub fn new(target: &Path, contents: Contents) -> Result<Staged, WriteError> {
        let err = |error| WriteError {
            path: target.to_path_buf(),
            error,
        };
        let target = match target.file_name() {
            Some(_) => target.to_path_buf(),
            // `.` or `..`: name it by what it is.
            None => std::fs::canonicalize(target).map_err(err)?,
        };
        let pid = std::process::id();
        let (place, staging, aside) = match (target.parent(), target.file_name()) {
            (Some(parent), Some(name)) => {
                let parent = if parent.as_os_str().is_empty() {
                    Path::new(".")
                } else {
                    parent
                };
                std::fs::create_dir_all(parent).map_err(write_err(parent))?;
                let place = Self::place_of(&target, parent, contents).map_err(err)?;
                let hidden = |what: &str| {
                    let mut h = std::ffi::OsString::from(".");
                    h.push(name);
                    h.push(format!(".{what}-{pid}"));
                    parent.join(h)
                };
                let staging = match place {
                    Place::Merge => target.join(format!(".covey.tmp-{pid}")),
                    _ => hidden("tmp"),
                };
                (place, staging, hidden("old"))
            }
            // The root folder.
            _ => (
                Place::Merge,
                target.join(format!(".covey.tmp-{pid}")),
                PathBuf::new(),
            ),
        };
        // A folder of that name can only be left by a killed process of the same pid.
        if staging.exists() {
            std::fs::remove_dir_all(&staging).map_err(write_err(&staging))?;
        }
        remove_dead_staging(&staging);
        std::fs::create_dir(&staging).map_err(write_err(&target))?;
        Ok(Staged {
            target,
            staging,
            aside,
            place,
            contents,
            committed: false,
        })
    }

    fn place_of(target: &Path, parent: &Path, contents: Contents) -> std::io::Result<Place> {
        let meta = match std::fs::symlink_metadata(target) {
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Place::New),
            other => other?,
        };
        let followed = if meta.file_type().is_symlink() {
            std::fs::metadata(target)?
        } else {
            meta.clone()
        };
        if !followed.is_dir() {
            return Err(std::io::Error::other(
                "exists and is not a folder (choose another output path)",
            ));
        }
        if meta.file_type().is_symlink() || is_mount_point(&meta, parent) {
            return Ok(Place::Merge);
        }
        for e in std::fs::read_dir(target)? {
            let name = e?.file_name();
            let name = name.to_string_lossy();
            if !(contents.owns(&name) || name.starts_with(".covey.tmp-")) {
                return Ok(Place::Merge);
            }
        }
        Ok(Place::Replace)
    }

    /// The output folder, as it will be named once committed.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Where file `name` is written until the commit.
    pub fn path(&self, name: &str) -> PathBuf {
        self.staging.join(name)
    }

    /// Creates file `name` in the staging folder for streaming; errors name its final path.
    pub fn create(&self, name: &str) -> Result<std::fs::File, WriteError> {
        std::fs::File::create(self.path(name)).map_err(write_err(&self.target.join(name)))
    }

    /// Writes file `name` whole into the staging folder; errors name its final path.
    pub fn write(&self, name: &str, bytes: impl AsRef<[u8]>) -> Result<(), WriteError> {
        std::fs::write(self.path(name), bytes).map_err(write_err(&self.target.join(name)))
    }

    /// Renames staged file `from` to `to` (frame names widened once their count is known).
    pub fn rename(&self, from: &str, to: &str) -> Result<(), WriteError> {
        std::fs::rename(self.path(from), self.path(to)).map_err(write_err(&self.target.join(to)))
    }

    /// Puts the staged files in place, as described on [`Staged`].
    pub fn commit(mut self) -> Result<(), WriteError> {
        let target = self.target.clone();
        let err = write_err(&target);
        match self.place {
            Place::New => std::fs::rename(&self.staging, &target).map_err(err)?,
            Place::Replace => {
                let aside = self.aside.clone();
                if aside.exists() {
                    let _ = std::fs::remove_dir_all(&aside);
                }
                std::fs::rename(&target, &aside).map_err(write_err(&target))?;
                if let Err(e) = std::fs::rename(&self.staging, &target) {
                    let _ = std::fs::rename(&aside, &target);
                    return Err(err(e));
                }
                let _ = std::fs::remove_dir_all(&aside);
            }
            Place::Merge => {
                let mut names = Vec::new();
                for e in std::fs::read_dir(&self.staging).map_err(write_err(&self.staging))? {
                    let e = e.map_err(write_err(&self.staging))?;
                    names.push(e.file_name());
                }
                names.sort();
                for n in &names {
                    let to = target.join(n);
                    std::fs::rename(self.staging.join(n), &to).map_err(write_err(&to))?;
                }
                for e in std::fs::read_dir(&target).map_err(write_err(&target))? {
                    let e = e.map_err(write_err(&target))?;
                    let name = e.file_name();
                    if self.contents.owns(&name.to_string_lossy()) && !names.contains(&name) {
                        let _ = std::fs::remove_file(e.path());
                    }
                }
                let _ = std::fs::remove_dir(&self.staging);
            }
        }
        self.committed = true;
        Ok(())
    }
}

impl Drop for Staged {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_dir_all(&self.staging);
        }
    }
}

#[cfg(unix)]
fn is_mount_point(meta: &std::fs::Metadata, parent: &Path) -> bool {
    use std::os::unix::fs::MetadataExt as _;
    std::fs::metadata(parent).is_ok_and(|p| p.dev() != meta.dev())
}

#[cfg(not(unix))]
fn is_mount_point(_: &std::fs::Metadata, _: &Path) -> bool {
    false
}

/// A CSV table of `rows` with its header taken from the row type's field names (the `csv` crate
/// with serde), so header and rows cannot drift apart. An empty table still has its header: the
/// field names are read off a `T::default()` row that is not written.
pub fn csv_table<T: serde::Serialize + Default>(rows: &[T]) -> String {
    fn write<T: serde::Serialize>(rows: &[T]) -> Vec<u8> {
        let mut w = csv::WriterBuilder::new()
            .terminator(csv::Terminator::Any(b'\n'))
            .from_writer(Vec::new());
        for r in rows {
            // Rows of plain fields serialise into memory; a type that cannot (a nested list) is a
            // bug in the row type, caught by every test that writes one.
            w.serialize(r)
                .unwrap_or_else(|e| panic!("a CSV row type must hold plain fields: {e}"));
        }
        w.into_inner().unwrap_or_default()
    }
    let bytes = if rows.is_empty() {
        let mut one = write(&[T::default()]);
        let header = one.iter().position(|&b| b == b'\n').map_or(0, |i| i + 1);
        one.truncate(header);
        one
    } else {
        write(rows)
    };
    String::from_utf8(bytes).unwrap_or_default()
}

/// A list of ids in one CSV field, written as a JSON array (`"[1,4,5]"`) so that the column
/// keeps one cell per row and reads back with any JSON parser.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct IdList<T = u32>(pub Vec<T>);

impl<T: std::fmt::Display> serde::Serialize for IdList<T> {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let ids: Vec<String> = self.0.iter().map(T::to_string).collect();
        s.collect_str(&format_args!("[{}]", ids.join(",")))
    }
}

impl<'de, T: serde::de::DeserializeOwned> serde::Deserialize<'de> for IdList<T> {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let text = String::deserialize(d)?;
        serde_json::from_str(&text).map(IdList).map_err(|e| {
            serde::de::Error::custom(format!(
                "expected a JSON array of ids such as [1,4,5], got {text:?}: {e}"
            ))
        })
    }
}

/// `x` in three significant digits for a message (`0.8`, `2375`, `2.95`, `1.50e9`): no
/// trailing zeros, scientific below 1e-4 and from 1e7.
pub fn significant(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let e = x.abs().log10().floor() as i32;
    if !(-4..7).contains(&e) {
        return format!("{x:.2e}");
    }
    let decimals = (2 - e).max(0) as usize;
    let s = format!("{x:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// Seconds for a message: one decimal (`30.0`) below 10⁷, three significant digits above
/// (`1.00e308`), never 300 digits.
pub fn seconds(x: f64) -> String {
    if x.abs() < 1e7 {
        format!("{x:.1}")
    } else {
        significant(x)
    }
}

/// A power ratio in decibels for a message (`-13.0 dB`), or `no signal` at 0 (never `-inf dB`,
/// issue 44) and `unbounded` for an infinite or undefined ratio.
pub fn decibels(ratio: f64) -> String {
    if ratio > 0.0 && ratio.is_finite() {
        format!("{:.1} dB", 10.0 * ratio.log10())
    } else if ratio <= 0.0 {
        "no signal".into()
    } else {
        "unbounded".into()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decibels_never_read_inf() {
        assert_eq!(decibels(0.05), "-13.0 dB");
        assert_eq!(decibels(0.0), "no signal");
        assert_eq!(decibels(f64::INFINITY), "unbounded");
        assert_eq!(decibels(f64::NAN), "unbounded");
    }

    #[test]
    fn write_atomic_replaces_and_leaves_no_temporary() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("a.csv");
        write_atomic(&path, "one").unwrap();
        write_atomic(&path, "two").unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "two");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }

    #[test]
    fn a_failed_atomic_write_names_the_file_not_its_temporary() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("no-such-folder").join("a.csv");
        let e = write_atomic(&path, "x").unwrap_err();
        assert_eq!(e.path, path);
        let m = e.to_string();
        assert!(
            m.starts_with("writing ") && m.contains("no-such-folder/a.csv"),
            "{m}"
        );
        assert!(!m.contains("a.csv."), "{m}");
        // A partial file put in place; a failed rename removes it and names the destination.
        let part = dir.path().join(".b.csv.partial");
        std::fs::write(&part, "b").unwrap();
        finish_partial(&part, &dir.path().join("b.csv")).unwrap();
        assert_eq!(
            std::fs::read_to_string(dir.path().join("b.csv")).unwrap(),
            "b"
        );
        std::fs::write(&part, "c").unwrap();
        let e = finish_partial(&part, &path).unwrap_err();
        assert_eq!(e.path, path);
        assert!(!part.exists(), "the partial file is removed");
        let e = read_to_string(&path).unwrap_err();
        assert!(e.to_string().starts_with("reading "), "{e}");
    }

    const OWN: Contents = Contents::Files(&["a.csv", "b.csv"]);

    fn names(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    #[test]
    fn contents_own_their_files_and_old_temporaries_only() {
        assert!(OWN.owns("a.csv") && OWN.owns("a.csv.part") && OWN.owns("a.csv.12.0.tmp"));
        assert!(!OWN.owns("c.csv") && !OWN.owns("a.csvx") && !OWN.owns("a.csv.bak"));
        let frames = Contents::Numbered {
            also: &[],
            prefix: "frame_",
            ext: ".png",
        };
        assert!(frames.owns("frame_0001.png") && frames.owns("frame_10000.png"));
        assert!(!frames.owns("frame_.png") && !frames.owns("frame_01a.png"));
    }

    #[test]
    fn a_staged_folder_appears_whole_on_commit_and_not_at_all_on_drop() {
        let tmp = tempfile::tempdir().unwrap();
        let out = tmp.path().join("out");
        let s = Staged::new(&out, OWN).unwrap();
        s.write("a.csv", "1").unwrap();
        assert!(!out.exists(), "nothing visible before the commit");
        drop(s);
        assert_eq!(names(tmp.path()), Vec::<String>::new(), "dropped: no trace");
        let s = Staged::new(&out, OWN).unwrap();
        s.write("a.csv", "1").unwrap();
        s.write("b.csv", "2").unwrap();
        s.commit().unwrap();
        assert_eq!(names(&out), ["a.csv", "b.csv"]);
        // Replacing: a new folder whole, the old one's extra own file gone.
        let s = Staged::new(&out, OWN).unwrap();
        s.write("a.csv", "3").unwrap();
        s.commit().unwrap();
        assert_eq!(names(&out), ["a.csv"]);
        assert_eq!(std::fs::read_to_string(out.join("a.csv")).unwrap(), "3");
        assert_eq!(names(tmp.path()), ["out"]);
    }

    #[test]
    fn a_folder_holding_other_files_keeps_them() {
        let tmp = tempfile::tempdir().unwrap();
        let out = tmp.path().join("out");
        std::fs::create_dir(&out).unwrap();
        std::fs::write(out.join("mine.txt"), "keep").unwrap();
        std::fs::write(out.join("b.csv"), "stale").unwrap();
        let s = Staged::new(&out, OWN).unwrap();
        s.write("a.csv", "1").unwrap();
        s.commit().unwrap();
        assert_eq!(names(&out), ["a.csv", "mine.txt"]);
        // A failed staging leaves it as it was.
        let s = Staged::new(&out, OWN).unwrap();
        s.write("a.csv", "2").unwrap();
        drop(s);
        assert_eq!(names(&out), ["a.csv", "mine.txt"]);
        assert_eq!(std::fs::read_to_string(out.join("a.csv")).unwrap(), "1");
    }

    #[test]
    fn a_file_in_the_way_is_an_error_that_names_it() {
        let tmp = tempfile::tempdir().unwrap();
        let out = tmp.path().join("out");
        std::fs::write(&out, "x").unwrap();
        let e = Staged::new(&out, OWN).unwrap_err();
        assert!(e.to_string().contains("not a folder"), "{e}");
        assert_eq!(e.path, out);
        // A file where the staging folder goes: an error, the old folder untouched.
        std::fs::remove_file(&out).unwrap();
        std::fs::create_dir(&out).unwrap();
        std::fs::write(out.join("a.csv"), "old").unwrap();
        let blocker = tmp.path().join(format!(".out.tmp-{}", std::process::id()));
        std::fs::write(&blocker, "").unwrap();
        assert!(Staged::new(&out, OWN).is_err());
        assert_eq!(std::fs::read_to_string(out.join("a.csv")).unwrap(), "old");
    }

    #[derive(serde::Serialize, serde::Deserialize, Default, Debug, PartialEq)]
    struct Row {
        a: u32,
        members: IdList,
        x: Option<f64>,
    }

    #[test]
    fn csv_tables_take_their_header_from_the_row_type() {
        assert_eq!(csv_table::<Row>(&[]), "a,members,x\n");
        let rows = [
            Row {
                a: 1,
                members: IdList(vec![1, 4, 5]),
                x: Some(0.5),
            },
            Row {
                a: 2,
                members: IdList(vec![]),
                x: None,
            },
        ];
        let text = csv_table(&rows);
        assert_eq!(text, "a,members,x\n1,\"[1,4,5]\",0.5\n2,[],\n");
        let back: Vec<Row> = csv::Reader::from_reader(text.as_bytes())
            .deserialize()
            .collect::<Result<_, _>>()
            .unwrap();
        assert_eq!(back, rows);
    }
}
