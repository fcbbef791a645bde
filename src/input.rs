//! Reading input files (scenarios, `solve` and `beamform` JSON, sweep files) with a size cap, so
//! that `/dev/zero`, a FIFO that never ends or a runaway generated file is an error naming the
//! file instead of a read that runs until memory is exhausted.

use std::io::Read;
use std::path::Path;

/// The largest input covey reads: 256 MiB, well above any scenario the fleet and target limits
/// admit (MODEL.md §10).
pub const INPUT_MAX_BYTES: u64 = 256 * 1024 * 1024;

/// Why an input could not be read.
#[derive(Debug, thiserror::Error)]
pub enum InputError {
    /// The operating system refused or failed the read.
    #[error("{name}: cannot read: {source}")]
    Io {
        /// The file, or `<stdin>`.
        name: String,
        /// The error.
        source: std::io::Error,
    },
    /// More than [`INPUT_MAX_BYTES`].
    #[error("{name}: larger than {} MiB, the most covey reads from one input", INPUT_MAX_BYTES >> 20)]
    TooLarge {
        /// The file, or `<stdin>`.
        name: String,
    },
    /// Not UTF-8 text.
    #[error("{name}: not UTF-8 text (invalid byte at offset {offset})")]
    NotText {
        /// The file, or `<stdin>`.
        name: String,
        /// The first invalid byte.
        offset: usize,
    },
}

impl InputError {
    /// The input it is about: the file as given, or `<stdin>`.
    pub fn name(&self) -> &str {
        match self {
            InputError::Io { name, .. }
            | InputError::TooLarge { name }
            | InputError::NotText { name, .. } => name,
        }
    }
}

/// Reads all of `reader`, at most [`INPUT_MAX_BYTES`], as UTF-8; `name` names it in errors.
pub fn read_capped(reader: impl Read, name: &str) -> Result<String, InputError> {
    let mut bytes = Vec::new();
    reader
        .take(INPUT_MAX_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(|source| InputError::Io {
            name: name.to_string(),
            source,
        })?;
    if bytes.len() as u64 > INPUT_MAX_BYTES {
        return Err(InputError::TooLarge {
            name: name.to_string(),
        });
    }
    String::from_utf8(bytes).map_err(|e| InputError::NotText {
        name: name.to_string(),
        offset: e.utf8_error().valid_up_to(),
    })
}

/// Reads the file at `path` with [`read_capped`], named by its path.
pub fn read_file(path: &Path) -> Result<String, InputError> {
    let name = path.display().to_string();
    let file = std::fs::File::open(path).map_err(|source| InputError::Io {
        name: name.clone(),
        source,
    })?;
    read_capped(file, &name)
}

/// Reads standard input with [`read_capped`], named `<stdin>`.
pub fn read_stdin() -> Result<String, InputError> {
    read_capped(std::io::stdin().lock(), "<stdin>")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_endless_input_stops_at_the_cap() {
        let err = read_capped(std::io::repeat(b'x'), "endless").unwrap_err();
        assert!(matches!(err, InputError::TooLarge { .. }), "{err}");
        assert!(err.to_string().starts_with("endless: larger than"), "{err}");
    }

    #[test]
    fn text_within_the_cap_reads_whole() {
        assert_eq!(read_capped(&b"a = 1\n"[..], "f").unwrap(), "a = 1\n");
        let err = read_capped(&b"a\xffb"[..], "f").unwrap_err();
        assert_eq!(
            err.to_string(),
            "f: not UTF-8 text (invalid byte at offset 1)"
        );
    }
}
