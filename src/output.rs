//! Writing output files, shared by every command: the output directory,
//! atomic text and CSV writes, JSON text, the crate version stamp and the
//! error of a failed write.

use std::path::{Path, PathBuf};

use serde::Serialize;

/// The crate version written into every report.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

/// Why an output could not be written.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    #[error("cannot create output directory {path}: {reason}")]
    CreateDir { path: String, reason: String },
    #[error("cannot write {path}: {reason}")]
    Write { path: String, reason: String },
    #[error("cannot read {path}: {reason}")]
    Read { path: String, reason: String },
    #[error("cannot encode {what}: {reason}")]
    Encode { what: String, reason: String },
}

impl OutputError {
    pub fn write(path: &Path, reason: impl ToString) -> Self {
        OutputError::Write {
            path: path.display().to_string(),
            reason: reason.to_string(),
        }
    }
}

/// Pretty JSON text of `value` (one object, trailing newline).
pub fn to_json<T: Serialize + ?Sized>(value: &T) -> Result<String, OutputError> {
    let mut text = serde_json::to_string_pretty(value).map_err(|e| OutputError::Encode {
        what: "JSON".to_string(),
        reason: e.to_string(),
    })?;
    text.push('\n');
    Ok(text)
}

/// Create `dir` (and its parents) if needed.
pub fn create_out_dir(dir: &Path) -> Result<(), OutputError> {
    std::fs::create_dir_all(dir).map_err(|e| OutputError::CreateDir {
        path: dir.display().to_string(),
        reason: e.to_string(),
    })
}

/// Write `text` to `path` atomically: into `path` + `.tmp` beside it, then
/// renamed over `path`, so a reader (or a run killed mid-write) sees the old
/// file or the new one, never half of one.
pub fn write_text(path: &Path, text: &str) -> Result<(), OutputError> {
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".tmp");
    let tmp = PathBuf::from(tmp);
    std::fs::write(&tmp, text).map_err(|e| OutputError::write(&tmp, e))?;
    std::fs::rename(&tmp, path).map_err(|e| OutputError::write(path, e))
}

/// Write CSV `records` (the header first) to `path` atomically, as
/// [`write_text`] does.
pub fn write_csv_atomic<R, T>(
    path: &Path,
    records: impl IntoIterator<Item = R>,
) -> Result<(), OutputError>
where
    R: IntoIterator<Item = T>,
    T: AsRef<[u8]>,
{
    let encode = |e: &dyn std::fmt::Display| OutputError::write(path, e);
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in records {
        w.write_record(r).map_err(|e| encode(&e))?;
    }
    let bytes = w.into_inner().map_err(|e| encode(&e))?;
    let text = String::from_utf8(bytes).map_err(|e| encode(&e))?;
    write_text(path, &text)
}

#[cfg(test)]
mod atomic_tests {
    use super::write_text;

    #[test]
    fn write_text_replaces_the_file_and_leaves_no_temporary() {
        let dir = std::env::temp_dir().join(format!("flapopt-atomic-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("summary.json");
        write_text(&path, "old").unwrap();
        write_text(&path, "new").unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "new");
        let names: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, vec![std::ffi::OsString::from("summary.json")]);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
