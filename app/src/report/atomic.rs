//! Files written atomically: an [`AtomicFile`] is a temporary file beside its target, written
//! (through a buffer) as the run goes, synced, and renamed over the target only when
//! committed. A reader never sees half a file, and a run that fails or is killed leaves the old
//! file (or none): an uncommitted temporary file is removed when dropped.
//!
//! [`CsvStream`] is an atomic file of CSV rows that remembers its first write error, so a
//! recorder (which cannot fail) can write rows during a run and report the error at the end.
//!
//! **Limits.** A process killed outright (SIGKILL) leaves its temporary files
//! (`.<name>.tmp-*`) beside the targets.

use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use tempfile::NamedTempFile;

/// A file being written atomically (see the module docs).
#[derive(Debug)]
pub struct AtomicFile {
    path: PathBuf,
    tmp: BufWriter<NamedTempFile>,
}

impl AtomicFile {
    /// Starts `path`: a temporary file in the same directory, with the permissions of a file
    /// created plainly (0o666 less the umask), not a temporary file's owner-only 0o600.
    pub fn create(path: &Path) -> std::io::Result<AtomicFile> {
        let dir = match path.parent() {
            Some(d) if !d.as_os_str().is_empty() => d,
            _ => Path::new("."),
        };
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let prefix = format!(".{name}.tmp-");
        let mut builder = tempfile::Builder::new();
        builder.prefix(&prefix);
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            builder.permissions(std::fs::Permissions::from_mode(0o666));
        }
        Ok(AtomicFile {
            path: path.to_path_buf(),
            tmp: BufWriter::with_capacity(1 << 16, builder.tempfile_in(dir)?),
        })
    }

    /// Where the file goes when committed.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Flushes, syncs and renames the file over its target.
    pub fn commit(self) -> std::io::Result<()> {
        let tmp = self.tmp.into_inner().map_err(|e| e.into_error())?;
        tmp.as_file().sync_all()?;
        tmp.persist(&self.path).map(|_| ()).map_err(|e| e.error)
    }
}

impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.tmp.write(buf)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.tmp.flush()
    }
}

/// Writes `bytes` to `path` atomically. On failure the temporary file is removed and `path` is
/// untouched.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let mut f = AtomicFile::create(path)?;
    f.write_all(bytes)?;
    f.commit()
}

/// An atomic file of text lines that keeps its first write error for [`CsvStream::commit`].
#[derive(Debug)]
pub struct CsvStream {
    file: AtomicFile,
    line: String,
    error: Option<std::io::Error>,
}

impl CsvStream {
    /// Starts `path` with its `header` line.
    pub fn create(path: &Path, header: &str) -> std::io::Result<CsvStream> {
        let mut s = CsvStream {
            file: AtomicFile::create(path)?,
            line: String::new(),
            error: None,
        };
        s.line.push_str(header);
        s.end_line();
        Ok(s)
    }

    /// The line being built (without its newline).
    pub fn line(&mut self) -> &mut String {
        &mut self.line
    }

    /// Writes the line built and starts the next.
    pub fn end_line(&mut self) {
        self.line.push('\n');
        if self.error.is_none()
            && let Err(e) = self.file.write_all(self.line.as_bytes())
        {
            self.error = Some(e);
        }
        self.line.clear();
    }

    /// Commits the file, or returns the first error (naming the file) and leaves the target as
    /// it was.
    pub fn commit(self) -> Result<(), String> {
        let path = self.file.path().to_path_buf();
        match self.error {
            Some(e) => Err(e),
            None => self.file.commit(),
        }
        .map_err(|e| format!("cannot write {}: {e}", path.display()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn atomic_write_replaces_whole_files() {
        let dir = std::env::temp_dir().join(format!("boresight-atomic-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("x.csv");
        write_atomic(&p, b"one").unwrap();
        write_atomic(&p, b"two").unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"two");
        assert_eq!(
            std::fs::read_dir(&dir).unwrap().count(),
            1,
            "no temporary left"
        );
        // Readable as a plainly created file is (the umask applies to both).
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            let plain = dir.join("plain");
            std::fs::write(&plain, b"p").unwrap();
            let mode = |p: &Path| std::fs::metadata(p).unwrap().permissions().mode() & 0o777;
            assert_eq!(mode(&p), mode(&plain));
            std::fs::remove_file(&plain).unwrap();
        }
        // A directory in the way: an error, nothing left behind.
        assert!(write_atomic(&dir, b"x").is_err());
        // A stream dropped before its commit leaves the old file and no temporary.
        let mut s = CsvStream::create(&p, "a,b").unwrap();
        s.line().push_str("1,2");
        s.end_line();
        drop(s);
        assert_eq!(std::fs::read(&p).unwrap(), b"two");
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 1);
        let mut s = CsvStream::create(&p, "a,b").unwrap();
        s.line().push_str("1,2");
        s.end_line();
        s.commit().unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"a,b\n1,2\n");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
