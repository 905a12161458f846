//! Atomic output: write to a temporary file beside the target, then rename.

use super::IoError;
use std::fs::{self, File, OpenOptions};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

static COUNTER: AtomicU64 = AtomicU64::new(0);

/// True when `a` and `b` name the same existing file (after resolving links).
fn same_file(a: &Path, b: &Path) -> bool {
    match (fs::canonicalize(a), fs::canonicalize(b)) {
        (Ok(x), Ok(y)) => x == y,
        _ => false,
    }
}

/// Writes `path` atomically: `fill` writes into a temporary file in the same folder (so
/// the final rename stays on one file system), which is flushed, synced and renamed over
/// `path` only when everything succeeded; on failure it is removed and `path` is left as
/// it was. Refuses with [`IoError::WouldClobber`] when `path` is one of `inputs` (pass an
/// empty slice to allow an explicit in-place rewrite, which is still atomic).
pub fn write_atomic(
    path: &Path,
    inputs: &[&Path],
    fill: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<(), IoError> {
    let pending = PendingFile::create(path, inputs)?;
    let result = (|| -> std::io::Result<()> {
        let mut w = BufWriter::new(pending.file());
        fill(&mut w)?;
        w.flush()
    })();
    result.map_err(|e| IoError::io(path, e))?;
    pending.commit()
}

/// A temporary file beside its target, for outputs written piece by piece: renamed over
/// the target by [`PendingFile::commit`], removed when dropped without it.
#[derive(Debug)]
pub(crate) struct PendingFile {
    tmp: PathBuf,
    path: PathBuf,
    file: File,
    committed: bool,
}

impl PendingFile {
    /// Creates the temporary file for `path`, refusing with [`IoError::WouldClobber`]
    /// when `path` is one of `inputs`.
    pub(crate) fn create(path: &Path, inputs: &[&Path]) -> Result<PendingFile, IoError> {
        if inputs.iter().any(|i| same_file(i, path)) {
            return Err(IoError::WouldClobber {
                path: path.to_path_buf(),
            });
        }
        let dir = match path.parent() {
            Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
            _ => PathBuf::from("."),
        };
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| "out".to_string());
        let tmp = dir.join(format!(
            ".{name}.tmp-{}-{}",
            std::process::id(),
            COUNTER.fetch_add(1, Ordering::Relaxed)
        ));
        let file = OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&tmp)
            .map_err(|e| IoError::io(path, e))?;
        Ok(PendingFile {
            tmp,
            path: path.to_path_buf(),
            file,
            committed: false,
        })
    }

    /// The temporary file, to write into.
    pub(crate) fn file(&self) -> &File {
        &self.file
    }

    /// The final path.
    pub(crate) fn path(&self) -> &Path {
        &self.path
    }

    /// Syncs the temporary file and renames it over the target.
    pub(crate) fn commit(mut self) -> Result<(), IoError> {
        self.file
            .sync_all()
            .and_then(|()| fs::rename(&self.tmp, &self.path))
            .map_err(|e| IoError::io(&self.path, e))?;
        self.committed = true;
        Ok(())
    }
}

impl Drop for PendingFile {
    fn drop(&mut self) {
        if !self.committed {
            let _ = fs::remove_file(&self.tmp);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writes_and_refuses_to_clobber() {
        let dir = std::env::temp_dir().join(format!("halfmesh-atomic-{}", std::process::id()));
        fs::create_dir_all(&dir).unwrap();
        let p = dir.join("a.txt");
        write_atomic(&p, &[], |w| w.write_all(b"one")).unwrap();
        assert_eq!(fs::read(&p).unwrap(), b"one");
        let err = write_atomic(&p, &[&p], |w| w.write_all(b"two")).unwrap_err();
        assert!(matches!(err, IoError::WouldClobber { .. }));
        assert_eq!(fs::read(&p).unwrap(), b"one");
        // A failing writer leaves the target and no temporary behind.
        let err = write_atomic(&p, &[], |_| Err(std::io::Error::other("boom"))).unwrap_err();
        assert!(matches!(err, IoError::Io { .. }));
        assert_eq!(fs::read(&p).unwrap(), b"one");
        let left: Vec<_> = fs::read_dir(&dir).unwrap().collect();
        assert_eq!(left.len(), 1);
        fs::remove_dir_all(&dir).unwrap();
    }
}
