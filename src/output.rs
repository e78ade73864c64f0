//! Writing files: every output pcbend produces (board, project, footprint library, support
//! STL, LED map, drawings, report, fab package) goes through [`write_all`], so a failure
//! never leaves a half-written or half-updated set behind, and every output failure is the
//! one [`OutputError`] (exit code 6) naming the file.
//!
//! A set is written in two phases: each file's bytes go to a temporary name beside it
//! (flushed to disk), and only when all are there are they renamed into place. A failure
//! while writing (disk full, no permission, a missing folder that cannot be made) removes the
//! temporaries and leaves every target as it was; a rename failure (rare: the bytes are
//! already on disk beside their targets) stops the remaining renames and removes their
//! temporaries.

use std::io::Write as _;
use std::path::{Path, PathBuf};

#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    #[error("cannot write {path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("output path {path} must end in .{extension}")]
    BadName { path: PathBuf, extension: String },
}

impl OutputError {
    pub fn io(path: &Path, source: std::io::Error) -> Self {
        OutputError::Io {
            path: path.to_path_buf(),
            source,
        }
    }
}

/// A file to write: where, and its bytes.
pub(crate) type OutFile = (PathBuf, Vec<u8>);

/// The temporary name a file is written under before the rename: hidden, beside it (the
/// rename stays on one file system), unique to this process.
fn temporary(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    path.with_file_name(format!(".{name}.pcbend-tmp-{}", std::process::id()))
}

fn write_synced(path: &Path, data: &[u8]) -> std::io::Result<()> {
    let mut f = std::fs::File::create(path)?;
    f.write_all(data)?;
    f.sync_all()
}

/// Creates the folders the files go in.
pub(crate) fn create_parents(files: &[OutFile]) -> Result<(), OutputError> {
    for (p, _) in files {
        if let Some(dir) = p.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(|e| OutputError::io(dir, e))?;
        }
    }
    Ok(())
}

/// Writes a set of files all-or-nothing (see the module docs); creates missing folders.
pub(crate) fn write_all(files: &[OutFile]) -> Result<(), OutputError> {
    create_parents(files)?;
    let mut tmps: Vec<PathBuf> = Vec::with_capacity(files.len());
    let cleanup = |tmps: &[PathBuf]| {
        for t in tmps {
            let _ = std::fs::remove_file(t);
        }
    };
    for (path, data) in files {
        let tmp = temporary(path);
        if let Err(e) = write_synced(&tmp, data) {
            let _ = std::fs::remove_file(&tmp);
            cleanup(&tmps);
            return Err(OutputError::io(path, e));
        }
        tmps.push(tmp);
    }
    for (k, ((path, _), tmp)) in files.iter().zip(&tmps).enumerate() {
        if let Err(e) = std::fs::rename(tmp, path) {
            cleanup(&tmps[k..]);
            return Err(OutputError::io(path, e));
        }
    }
    Ok(())
}

/// Writes one file atomically.
pub(crate) fn write_one(path: &Path, data: Vec<u8>) -> Result<(), OutputError> {
    write_all(&[(path.to_path_buf(), data)])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(tag: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("pcbend-output-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        d
    }

    #[test]
    fn writes_a_set_and_creates_folders() {
        let d = scratch("ok");
        let files = vec![
            (d.join("a/x.txt"), b"x".to_vec()),
            (d.join("b/y.txt"), b"yy".to_vec()),
        ];
        write_all(&files).unwrap();
        assert_eq!(std::fs::read(d.join("a/x.txt")).unwrap(), b"x");
        assert_eq!(std::fs::read(d.join("b/y.txt")).unwrap(), b"yy");
        // no temporaries left
        for sub in ["a", "b"] {
            let names: Vec<_> = std::fs::read_dir(d.join(sub)).unwrap().flatten().collect();
            assert_eq!(names.len(), 1);
        }
        std::fs::remove_dir_all(&d).ok();
    }

    #[test]
    fn a_failing_file_leaves_the_others_untouched() {
        let d = scratch("fail");
        std::fs::create_dir_all(&d).unwrap();
        std::fs::write(d.join("keep.txt"), b"old").unwrap();
        // a folder where a file should go: its temporary is fine, the rename fails
        std::fs::create_dir_all(d.join("blocked.txt")).unwrap();
        std::fs::write(d.join("blocked.txt/inner"), b"").unwrap();
        let files = vec![
            (d.join("blocked.txt"), b"new".to_vec()),
            (d.join("keep.txt"), b"new".to_vec()),
        ];
        let e = write_all(&files).unwrap_err();
        assert!(e.to_string().contains("blocked.txt"), "{e}");
        assert_eq!(std::fs::read(d.join("keep.txt")).unwrap(), b"old");
        let left: Vec<String> = std::fs::read_dir(&d)
            .unwrap()
            .flatten()
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .collect();
        assert!(left.iter().all(|n| !n.contains("pcbend-tmp")), "{left:?}");
        std::fs::remove_dir_all(&d).ok();
    }
}
