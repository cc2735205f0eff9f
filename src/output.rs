//! Writing files so that nothing is ever half-written and a failure replaces nothing: write to a
//! temporary file next to the target, then rename it into place. A writer dropped without
//! [`AtomicFile::commit`] leaves no trace.
//!
//! Several outputs of one job go together: each is written and synced to its temporary file
//! ([`AtomicFile::stage`]), and only when all of them are does a [`Batch`] rename them into
//! place, so a job that fails half-way (a full disk, a file-size limit) leaves the previous
//! job's outputs as they were. Targets that are not regular files — a device, a FIFO,
//! `/dev/stdout`, or a symbolic link to one — are written directly: renaming over them would
//! replace them with a file. Every temporary file is registered until it is renamed or
//! dropped, so that an exit the process can still catch (a second Ctrl-C, SIGTERM) removes
//! them ([`remove_temporaries`]).

use crate::error::{Error, Result};
use std::collections::BTreeSet;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// The temporary files in flight.
static TEMPORARIES: Mutex<BTreeSet<PathBuf>> = Mutex::new(BTreeSet::new());

/// A temporary file's place in [`TEMPORARIES`], given up when dropped.
struct Registered(PathBuf);

impl Registered {
    fn new(p: &Path) -> Self {
        TEMPORARIES.lock().unwrap_or_else(|e| e.into_inner()).insert(p.to_path_buf());
        Registered(p.to_path_buf())
    }
}

impl Drop for Registered {
    fn drop(&mut self) {
        TEMPORARIES.lock().unwrap_or_else(|e| e.into_inner()).remove(&self.0);
    }
}

/// Removes every temporary file still in flight (for an exit that skips the destructors).
pub fn remove_temporaries() {
    let paths = std::mem::take(&mut *TEMPORARIES.lock().unwrap_or_else(|e| e.into_inner()));
    for p in paths {
        let _ = std::fs::remove_file(p);
    }
}

/// Where the bytes go.
enum Sink {
    /// A temporary file, renamed into place on commit.
    Temp(BufWriter<File>, tempfile::TempPath),
    /// The target itself (a device or a FIFO), written in place.
    Direct(BufWriter<File>),
}

/// A file being written; it appears under its name only on [`AtomicFile::commit`].
pub struct AtomicFile {
    path: PathBuf,
    sink: Sink,
    registered: Option<Registered>,
}

impl AtomicFile {
    /// Starts writing `path` (its directory is created if missing).
    ///
    /// # Errors
    /// [`Error::Io`] when the directory or the temporary file cannot be made, or `path` is a
    /// directory.
    pub fn create(path: &Path) -> Result<Self> {
        if let Ok(m) = std::fs::metadata(path) {
            if m.is_dir() {
                return Err(Error::io(path, std::io::Error::other("is a directory, not a file")));
            }
            if !m.is_file() {
                // A device, a FIFO, a socket (perhaps behind a symbolic link): write it in place.
                let f = std::fs::OpenOptions::new().write(true).open(path).map_err(|e| Error::io(path, e))?;
                let sink = Sink::Direct(BufWriter::new(f));
                return Ok(AtomicFile { path: path.to_path_buf(), sink, registered: None });
            }
        }
        let dir = match path.parent() {
            Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
            _ => PathBuf::from("."),
        };
        std::fs::create_dir_all(&dir).map_err(|e| Error::io(&dir, e))?;
        let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("out");
        let prefix = format!(".{name}.");
        let mut builder = tempfile::Builder::new();
        builder.prefix(&prefix).suffix(".tmp");
        // A temporary file is private (0600); the output is an ordinary file: 0666 less umask.
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            builder.permissions(std::fs::Permissions::from_mode(0o666));
        }
        let tmp = builder.tempfile_in(&dir).map_err(|e| Error::io(&dir, e))?;
        let registered = Some(Registered::new(tmp.path()));
        // The file and its path apart: errors of writing then name the output, not the temporary.
        let (file, tmp_path) = tmp.into_parts();
        let sink = Sink::Temp(BufWriter::with_capacity(1 << 16, file), tmp_path);
        Ok(AtomicFile { path: path.to_path_buf(), sink, registered })
    }

    /// The final path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Flushes and syncs the bytes, not yet in place: [`Staged::commit`] renames them there.
    ///
    /// # Errors
    /// [`Error::Io`] when the data cannot be flushed.
    pub fn stage(self) -> Result<Staged> {
        let (path, registered) = (self.path, self.registered);
        match self.sink {
            Sink::Temp(out, tmp) => {
                let file = out.into_inner().map_err(|e| Error::io(&path, e.into_error()))?;
                file.sync_all().map_err(|e| Error::io(&path, e))?;
                Ok(Staged { path, tmp: Some(tmp), _registered: registered })
            }
            Sink::Direct(mut out) => {
                out.flush().map_err(|e| Error::io(&path, e))?;
                Ok(Staged { path, tmp: None, _registered: None })
            }
        }
    }

    /// Flushes, syncs and renames the file into place.
    ///
    /// # Errors
    /// [`Error::Io`] when the data cannot be flushed or the rename fails.
    pub fn commit(self) -> Result<PathBuf> {
        self.stage()?.commit()
    }
}

impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        match &mut self.sink {
            Sink::Temp(w, _) => w.write(buf),
            Sink::Direct(w) => w.write(buf),
        }
    }
    fn flush(&mut self) -> std::io::Result<()> {
        match &mut self.sink {
            Sink::Temp(w, _) => w.flush(),
            Sink::Direct(w) => w.flush(),
        }
    }
}

impl std::io::Seek for AtomicFile {
    fn seek(&mut self, pos: std::io::SeekFrom) -> std::io::Result<u64> {
        match &mut self.sink {
            Sink::Temp(w, _) => w.seek(pos),
            Sink::Direct(w) => w.seek(pos),
        }
    }
}

/// A file written in full whose bytes wait to be renamed into place.
pub struct Staged {
    path: PathBuf,
    tmp: Option<tempfile::TempPath>,
    _registered: Option<Registered>,
}

impl Staged {
    /// The final path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Renames the file into place.
    ///
    /// # Errors
    /// [`Error::Io`] when the rename fails.
    pub fn commit(self) -> Result<PathBuf> {
        if let Some(tmp) = self.tmp {
            tmp.persist(&self.path).map_err(|e| Error::io(&self.path, e.error))?;
        }
        Ok(self.path)
    }
}

/// Outputs of one job, renamed into place together once all are written.
#[derive(Default)]
pub struct Batch(Vec<Staged>);

impl Batch {
    /// An empty batch.
    pub fn new() -> Self {
        Batch(Vec::new())
    }

    /// Adds a staged file.
    pub fn push(&mut self, s: Staged) {
        self.0.push(s);
    }

    /// Writes `bytes` to `path`'s temporary file and adds it.
    ///
    /// # Errors
    /// [`Error::Io`] when it cannot be written.
    pub fn write(&mut self, path: &Path, bytes: &[u8]) -> Result<()> {
        self.push(stage_bytes(path, bytes)?);
        Ok(())
    }

    /// Adds every file of `other`, after this one's.
    pub fn append(&mut self, other: Batch) {
        self.0.extend(other.0);
    }

    /// The final paths, in order.
    pub fn paths(&self) -> Vec<PathBuf> {
        self.0.iter().map(|s| s.path.clone()).collect()
    }

    /// Renames every file into place, in order; returns their paths.
    ///
    /// # Errors
    /// [`Error::Io`] for the first rename that fails (the files after it are not renamed).
    pub fn commit(self) -> Result<Vec<PathBuf>> {
        self.0.into_iter().map(Staged::commit).collect()
    }
}

impl std::fmt::Debug for Batch {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_tuple("Batch").field(&self.paths()).finish()
    }
}

/// Writes `bytes` to a temporary file for `path`, not yet renamed.
///
/// # Errors
/// [`Error::Io`] when it cannot be written.
pub fn stage_bytes(path: &Path, bytes: &[u8]) -> Result<Staged> {
    let mut f = AtomicFile::create(path)?;
    f.write_all(bytes).map_err(|e| Error::io(path, e))?;
    f.stage()
}

/// Writes `bytes` to `path` atomically.
///
/// # Errors
/// [`Error::Io`] when it cannot be written.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<PathBuf> {
    stage_bytes(path, bytes)?.commit()
}

/// Checks that no two of `outputs` are the same file, and that none is one of `inputs`;
/// `outputs` are (what, path), `inputs` likewise. Paths are compared after resolving their
/// directories, so `a/../b.json` and `b.json` are the same.
///
/// # Errors
/// [`Error::ConfigInvalid`] naming both.
pub fn check_collisions(outputs: &[(&str, &Path)], inputs: &[(&str, &Path)]) -> Result<()> {
    let key = |p: &Path| -> PathBuf {
        if let Ok(c) = std::fs::canonicalize(p) {
            return c;
        }
        let parent = match p.parent() {
            Some(d) if !d.as_os_str().is_empty() => d,
            _ => Path::new("."),
        };
        let dir = std::fs::canonicalize(parent).unwrap_or_else(|_| parent.to_path_buf());
        dir.join(p.file_name().unwrap_or_default())
    };
    let outs: Vec<(&str, PathBuf)> = outputs.iter().map(|(w, p)| (*w, key(p))).collect();
    for (i, (a, pa)) in outs.iter().enumerate() {
        if let Some((b, _)) = outs[..i].iter().find(|(_, pb)| pb == pa) {
            return Err(Error::OutputClash {
                what: a.to_string(),
                reason: format!("{} would also be the {b}; give them different paths", pa.display()),
            });
        }
        for (b, pb) in inputs {
            if key(pb) == *pa {
                return Err(Error::OutputClash {
                    what: a.to_string(),
                    reason: format!("{} is the {b} itself; it would be overwritten", pa.display()),
                });
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nothing_appears_until_commit() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("sub/out.txt");
        let mut f = AtomicFile::create(&p).unwrap();
        f.write_all(b"hello").unwrap();
        assert!(!p.exists());
        f.commit().unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"hello");
        let mut g = AtomicFile::create(&p).unwrap();
        g.write_all(b"half").unwrap();
        drop(g);
        assert_eq!(std::fs::read(&p).unwrap(), b"hello");
        let left: Vec<_> = std::fs::read_dir(p.parent().unwrap()).unwrap().collect();
        assert_eq!(left.len(), 1, "temporary file left behind");
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            let mode = std::fs::metadata(&p).unwrap().permissions().mode();
            assert_eq!(mode & 0o044, 0o044 & !umask(), "outputs are readable like any file: {mode:o}");
        }
    }

    #[test]
    fn a_batch_renames_all_or_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let (a, b) = (dir.path().join("a"), dir.path().join("b"));
        std::fs::write(&a, "old a").unwrap();
        let mut batch = Batch::new();
        batch.write(&a, b"new a").unwrap();
        batch.write(&b, b"new b").unwrap();
        // A job that fails after staging drops its batch: nothing replaced, nothing left over.
        drop(batch);
        assert_eq!(std::fs::read_to_string(&a).unwrap(), "old a");
        assert!(!b.exists());
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
        let mut batch = Batch::new();
        batch.write(&a, b"new a").unwrap();
        batch.write(&b, b"new b").unwrap();
        assert_eq!(batch.commit().unwrap(), vec![a.clone(), b.clone()]);
        assert_eq!(std::fs::read_to_string(&b).unwrap(), "new b");
    }

    #[cfg(unix)]
    #[test]
    fn devices_are_written_in_place() {
        let p = Path::new("/dev/null");
        let mut f = AtomicFile::create(p).unwrap();
        f.write_all(b"discarded").unwrap();
        assert_eq!(f.commit().unwrap(), p);
        assert!(!std::fs::metadata(p).unwrap().file_type().is_file(), "/dev/null is still a device");
    }

    #[test]
    fn collisions_are_refused() {
        let dir = tempfile::tempdir().unwrap();
        let a = dir.path().join("a.json");
        let b = dir.path().join("sub/../a.json");
        std::fs::create_dir(dir.path().join("sub")).unwrap();
        assert!(check_collisions(&[("map", &a), ("log", &dir.path().join("b"))], &[]).is_ok());
        let e = check_collisions(&[("map", &a), ("--log", &b)], &[]).unwrap_err().to_string();
        assert!(e.contains("--log") && e.contains("map"), "{e}");
        std::fs::write(&a, "{}").unwrap();
        let e = check_collisions(&[("-o", &b)], &[("input map", &a)]).unwrap_err().to_string();
        assert!(e.contains("input map"), "{e}");
    }

    /// The process umask, read from /proc (Linux), else the usual 022.
    #[cfg(unix)]
    fn umask() -> u32 {
        std::fs::read_to_string("/proc/self/status")
            .ok()
            .and_then(|s| s.lines().find_map(|l| l.strip_prefix("Umask:").map(|v| v.trim().to_string())))
            .and_then(|v| u32::from_str_radix(&v, 8).ok())
            .unwrap_or(0o022)
    }
}
