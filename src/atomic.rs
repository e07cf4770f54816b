//! Atomic file writes shared by every writer of the crate (`io`'s
//! formats, the site table, gravity maps and tables, the demo project).
//!
//! A writer streams into a temporary file next to the target (same
//! directory, so the final `rename` cannot cross file systems), flushes and
//! syncs it, then renames it over the target. A reader never sees a half
//! file, and a failed write — a full disk, a serialisation error, a panic
//! in the middle — leaves neither the target nor the temporary file.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// The temporary path used while `path` is written: `.<name>.tmp<pid>` in
/// the same directory.
fn temp_path(path: &Path) -> std::io::Result<PathBuf> {
    let name = path
        .file_name()
        .ok_or_else(|| std::io::Error::new(std::io::ErrorKind::InvalidInput, "not a file path"))?;
    let mut tmp = std::ffi::OsString::from(".");
    tmp.push(name);
    tmp.push(format!(".tmp{}", std::process::id()));
    Ok(path.with_file_name(tmp))
}

/// Removes the temporary file unless the write completed.
struct Cleanup(Option<PathBuf>);

impl Drop for Cleanup {
    fn drop(&mut self) {
        if let Some(p) = self.0.take() {
            let _ = std::fs::remove_file(p);
        }
    }
}

/// Writes `path` atomically with `fill`, which writes the content into a
/// buffered writer. The error of `fill` is returned as is; I/O errors of
/// the file itself are converted with `E: From<std::io::Error>`.
///
/// ```
/// use std::io::Write;
/// let dir = std::env::temp_dir().join(format!("terrane-atomic-doc-{}", std::process::id()));
/// std::fs::create_dir_all(&dir).unwrap();
/// let path = dir.join("a.txt");
/// terrane::atomic::write_with(&path, |w| writeln!(w, "hello")).unwrap();
/// assert_eq!(std::fs::read_to_string(&path).unwrap(), "hello\n");
/// // A failing writer leaves nothing behind.
/// let bad = dir.join("b.txt");
/// let r = terrane::atomic::write_with(&bad, |w| {
///     write!(w, "half")?;
///     Err(std::io::Error::other("serialisation failed"))
/// });
/// assert!(r.is_err() && !bad.exists());
/// assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 1);
/// # std::fs::remove_dir_all(&dir).unwrap();
/// ```
pub fn write_with<E, F>(path: &Path, fill: F) -> Result<(), E>
where
    E: From<std::io::Error>,
    F: FnOnce(&mut BufWriter<File>) -> Result<(), E>,
{
    let tmp = temp_path(path)?;
    let mut guard = Cleanup(Some(tmp.clone()));
    let mut w = BufWriter::new(File::create(&tmp)?);
    fill(&mut w)?;
    let f = w.into_inner().map_err(|e| e.into_error())?;
    f.sync_all()?;
    drop(f);
    std::fs::rename(&tmp, path)?;
    guard.0 = None;
    Ok(())
}

/// Writes `bytes` to `path` atomically.
///
/// ```
/// let path = std::env::temp_dir().join(format!("terrane-atomic-bytes-{}", std::process::id()));
/// terrane::atomic::write_bytes(&path, b"abc").unwrap();
/// assert_eq!(std::fs::read(&path).unwrap(), b"abc");
/// # std::fs::remove_file(&path).unwrap();
/// ```
pub fn write_bytes(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    write_with(path, |w| w.write_all(bytes))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_panicking_writer_leaves_no_file() {
        let dir = std::env::temp_dir().join(format!("terrane-atomic-panic-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("x.bin");
        let r = std::panic::catch_unwind(|| {
            let _ = write_with::<std::io::Error, _>(&path, |w| {
                w.write_all(b"partial")?;
                panic!("writer bug");
            });
        });
        assert!(r.is_err());
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn replaces_an_existing_file_whole() {
        let dir = std::env::temp_dir().join(format!("terrane-atomic-repl-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("x.txt");
        write_bytes(&path, b"old content, longer").unwrap();
        write_bytes(&path, b"new").unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"new");
        let r = write_with(&path, |w| {
            w.write_all(b"broken")?;
            Err(std::io::Error::other("no"))
        });
        assert!(r.is_err());
        assert_eq!(std::fs::read(&path).unwrap(), b"new");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
