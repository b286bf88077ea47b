//! Atomic output files: every output of the workspace (traces, plans, CSVs,
//! figures, reports) is written to a temporary file in its target folder
//! and renamed over the target only once it is complete, so a killed run
//! or a failed write never leaves a partial file that looks like a short
//! one. A failure (or a drop without [`AtomicFile::commit`]) removes the
//! temporary; a process killed outright leaves only a hidden
//! `.NAME.*.partial` file beside the target.
//!
//! A target that exists and is not a regular file (`/dev/null`, a FIFO, a
//! terminal) is written in place: it cannot be replaced by a rename, and
//! must not be. A symbolic link is followed: its target is replaced.

use crate::StudyError;
use std::fs::File;
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use tempfile::NamedTempFile;

/// An output file being written: a temporary in the target's folder,
/// renamed to the target by [`AtomicFile::commit`].
#[derive(Debug)]
pub struct AtomicFile {
    inner: Inner,
    path: PathBuf,
}

#[derive(Debug)]
enum Inner {
    /// A temporary, renamed to `target` (the path, or the file a link points to).
    Temp { temp: NamedTempFile, target: PathBuf },
    /// A device or FIFO, written in place.
    Direct(File),
}

fn io_error(path: &Path) -> impl FnOnce(io::Error) -> StudyError + '_ {
    move |source| StudyError::Io { path: path.to_owned(), source }
}

impl AtomicFile {
    /// Starts writing `path` (its folder is created if missing); nothing
    /// appears at `path` until [`AtomicFile::commit`].
    pub fn create(path: &Path) -> Result<Self, StudyError> {
        if std::fs::metadata(path).is_ok_and(|m| !m.is_file() && !m.is_dir()) {
            let file = std::fs::OpenOptions::new().write(true).open(path).map_err(io_error(path))?;
            return Ok(AtomicFile { inner: Inner::Direct(file), path: path.to_owned() });
        }
        let target = match std::fs::symlink_metadata(path) {
            Ok(m) if m.file_type().is_symlink() => std::fs::canonicalize(path).map_err(io_error(path))?,
            _ => path.to_owned(),
        };
        let dir = match target.parent() {
            Some(d) if !d.as_os_str().is_empty() => d,
            _ => Path::new("."),
        };
        std::fs::create_dir_all(dir).map_err(io_error(dir))?;
        let name = target.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        let prefix = format!(".{name}.");
        let mut builder = tempfile::Builder::new();
        builder.prefix(&prefix).suffix(".partial");
        #[cfg(unix)]
        {
            // what `File::create` gives (less the umask), not tempfile's 0600
            use std::os::unix::fs::PermissionsExt;
            builder.permissions(std::fs::Permissions::from_mode(0o644));
        }
        let temp = builder.tempfile_in(dir).map_err(io_error(path))?;
        Ok(AtomicFile { inner: Inner::Temp { temp, target }, path: path.to_owned() })
    }

    /// The target path.
    #[must_use]
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The temporary file's path (for a library that writes to a path);
    /// the target itself if it is written in place.
    #[must_use]
    pub fn temp_path(&self) -> &Path {
        match &self.inner {
            Inner::Temp { temp, .. } => temp.path(),
            Inner::Direct(_) => &self.path,
        }
    }

    /// The file written.
    pub fn file(&mut self) -> &mut File {
        match &mut self.inner {
            Inner::Temp { temp, .. } => temp.as_file_mut(),
            Inner::Direct(f) => f,
        }
    }

    /// Flushes the temporary to disk and renames it to the target.
    pub fn commit(mut self) -> Result<(), StudyError> {
        self.file().flush().map_err(io_error(&self.path))?;
        let path = self.path;
        match self.inner {
            Inner::Temp { temp, target } => {
                temp.as_file().sync_all().map_err(io_error(&path))?;
                temp.persist(&target).map_err(|e| StudyError::Io { path: path.clone(), source: e.error })?;
            }
            Inner::Direct(_) => {}
        }
        Ok(())
    }
}

impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        self.file().write(buf)
    }

    fn write_all(&mut self, buf: &[u8]) -> io::Result<()> {
        self.file().write_all(buf)
    }

    fn flush(&mut self) -> io::Result<()> {
        self.file().flush()
    }
}

/// Writes `bytes` to `path` atomically (creating its folder).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), StudyError> {
    let mut f = AtomicFile::create(path)?;
    f.write_all(bytes).map_err(io_error(path))?;
    f.commit()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn entries(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    #[test]
    fn nothing_appears_before_commit_and_a_drop_leaves_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("out.csv");
        std::fs::write(&target, "old").unwrap();
        let mut f = AtomicFile::create(&target).unwrap();
        f.write_all(b"half a file").unwrap();
        assert_eq!(std::fs::read_to_string(&target).unwrap(), "old", "the target is untouched");
        assert_eq!(entries(dir.path()).len(), 2, "one temporary beside it");
        assert!(f.temp_path().file_name().unwrap().to_string_lossy().starts_with(".out.csv."));
        drop(f);
        assert_eq!(entries(dir.path()), ["out.csv"], "the temporary is removed");
        assert_eq!(std::fs::read_to_string(&target).unwrap(), "old");
        let mut f = AtomicFile::create(&target).unwrap();
        f.write_all(b"new").unwrap();
        f.commit().unwrap();
        assert_eq!(std::fs::read_to_string(&target).unwrap(), "new");
        assert_eq!(entries(dir.path()), ["out.csv"]);
    }

    #[cfg(unix)]
    #[test]
    fn devices_are_written_in_place_and_links_followed() {
        use std::os::unix::fs::FileTypeExt;
        // `--trace /dev/null` must not replace /dev/null by a regular file
        write_atomic(Path::new("/dev/null"), b"discarded").unwrap();
        assert!(std::fs::metadata("/dev/null").unwrap().file_type().is_char_device());
        let dir = tempfile::tempdir().unwrap();
        let real = dir.path().join("real.csv");
        let link = dir.path().join("link.csv");
        std::fs::write(&real, "old").unwrap();
        std::os::unix::fs::symlink(&real, &link).unwrap();
        write_atomic(&link, b"new").unwrap();
        assert!(std::fs::symlink_metadata(&link).unwrap().file_type().is_symlink(), "the link stays");
        assert_eq!(std::fs::read_to_string(&real).unwrap(), "new");
    }

    #[test]
    fn write_atomic_creates_the_folder_and_reports_failures_by_path() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("a/b/report.md");
        write_atomic(&target, b"# report").unwrap();
        assert_eq!(std::fs::read_to_string(&target).unwrap(), "# report");
        // a folder in the way of the target: the rename fails, the temporary goes
        let blocked = dir.path().join("a/b/dir");
        std::fs::create_dir_all(blocked.join("x")).unwrap();
        let err = write_atomic(&blocked, b"x").unwrap_err();
        assert!(err.to_string().starts_with(&blocked.display().to_string()), "{err}");
        assert_eq!(entries(&dir.path().join("a/b")), ["dir", "report.md"]);
    }
}
