//! Crash-safe file writing: write a temporary file next to the target, then
//! rename it over the target.

use std::fs::{self, File};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use crate::IoError;

/// Writes a file through `fill`, atomically replacing `path` on success.
///
/// The data goes to a hidden temporary file in the same directory (so the
/// final rename never crosses file systems), is flushed and synced, and only
/// then renamed to `path`. On any error the temporary file is removed and
/// `path` is left untouched.
pub(crate) fn write_atomic<F>(path: &Path, fill: F) -> Result<(), IoError>
where
    F: FnOnce(&mut BufWriter<File>) -> std::io::Result<()>,
{
    let file_name = path.file_name().ok_or_else(|| {
        IoError::InvalidParameter(format!("`{}` does not name a file", path.display()))
    })?;
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let mut tmp_name = std::ffi::OsString::from(".");
    tmp_name.push(file_name);
    tmp_name.push(format!(".{}.tmp", std::process::id()));
    let tmp = dir.join(tmp_name);

    let result = (|| -> std::io::Result<()> {
        let file = File::create(&tmp)?;
        let mut writer = BufWriter::with_capacity(1 << 16, file);
        fill(&mut writer)?;
        writer.flush()?;
        let file = writer.into_inner().map_err(|e| e.into_error())?;
        file.sync_all()?;
        Ok(())
    })();
    if let Err(e) = result {
        let _ = fs::remove_file(&tmp);
        return Err(IoError::io(path, e));
    }
    fs::rename(&tmp, path).map_err(|e| {
        let _ = fs::remove_file(&tmp);
        IoError::io(path, e)
    })
}

/// Makes sure `dir` is a folder this process can write: creates it (and its
/// parents) if needed, then writes and removes a small probe file, so that
/// a run learns of an unwritable output folder before its first step
/// rather than at its first frame.
///
/// # Errors
/// [`IoError::Unwritable`] naming the folder: a file (or a file among its
/// parents) is in the way, it cannot be created, or a file cannot be
/// written in it (permissions, a read-only or full file system).
pub fn writable_dir(dir: &Path) -> Result<(), IoError> {
    let unwritable = |reason: String| IoError::Unwritable {
        path: dir.to_path_buf(),
        reason,
    };
    if dir.exists() && !dir.is_dir() {
        return Err(unwritable("is a file, not a folder".into()));
    }
    fs::create_dir_all(dir).map_err(|e| unwritable(format!("cannot be created: {e}")))?;
    let probe = dir.join(format!(".write-probe.{}", std::process::id()));
    let written = (|| -> std::io::Result<()> {
        let mut f = File::create(&probe)?;
        f.write_all(b"sph output probe\n")?;
        f.sync_all()
    })();
    let _ = fs::remove_file(&probe);
    written.map_err(|e| unwritable(format!("a file cannot be written in it: {e}")))
}
