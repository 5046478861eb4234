//! Atomic file writing: write a temporary beside the target, fsync, rename over it; or, where
//! only a crash of the program (not of the machine) must leave no half-written file (a run's
//! many VTK frames), the same without the fsync.

use std::fs::{self, File, OpenOptions};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use super::OutputError;

/// Counter that makes temporary names unique between threads of one process.
static TEMP_COUNTER: AtomicU64 = AtomicU64::new(0);

/// A temporary file that is removed when dropped, unless it was renamed away.
/// Removal on drop also covers a panic inside the caller's closure.
struct TempFile {
    path: PathBuf,
    armed: bool,
}

impl Drop for TempFile {
    fn drop(&mut self) {
        if self.armed {
            let _ = fs::remove_file(&self.path);
        }
    }
}

fn io_error(path: &Path, source: io::Error) -> OutputError {
    OutputError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// Folder and file name of `path`; creates the folder if it is missing.
fn prepare(path: &Path) -> Result<(PathBuf, String), OutputError> {
    let (dir, name) = split(path)?;
    fs::create_dir_all(&dir).map_err(|e| io_error(&dir, e))?;
    Ok((dir, name))
}

/// Folder and file name of `path`.
fn split(path: &Path) -> Result<(PathBuf, String), OutputError> {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .ok_or_else(|| {
            io_error(
                path,
                io::Error::new(io::ErrorKind::InvalidInput, "path has no file name"),
            )
        })?;
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    Ok((dir, name))
}

/// Temporary path beside the target: `.NAME.PID-N.tmp` followed by `suffix`.
fn temp_path(dir: &Path, name: &str, suffix: &str) -> PathBuf {
    let n = TEMP_COUNTER.fetch_add(1, Ordering::Relaxed);
    dir.join(format!(".{name}.{}-{n}.tmp{suffix}", std::process::id()))
}

/// Renames the finished temporary over `path` and makes the rename durable
/// (fsync of the folder, best effort: some file systems refuse it).
fn commit(tmp: &mut TempFile, dir: &Path, path: &Path) -> Result<(), OutputError> {
    fs::rename(&tmp.path, path).map_err(|e| io_error(path, e))?;
    tmp.armed = false;
    if let Ok(d) = File::open(dir) {
        let _ = d.sync_all();
    }
    Ok(())
}

/// Writes a file whole, so that no half-written file is ever seen under `path`.
///
/// The closure writes the content into a temporary file in the same folder (its
/// name starts with `.` and ends with `.tmp`); the temporary is flushed and
/// fsynced, then renamed over `path`. On any error, from the closure or from the
/// file system, the temporary is removed and `path` is left as it was. A missing
/// parent folder is created.
pub fn write_atomic(
    path: &Path,
    write: impl FnOnce(&mut dyn Write) -> io::Result<()>,
) -> Result<(), OutputError> {
    let (dir, name) = prepare(path)?;
    let mut tmp = write_temp(&dir, &name, path, write, true)?;
    commit(&mut tmp, &dir, path)
}

/// Writes a file whole like [`write_atomic`], without the fsyncs: a reader never sees a
/// half-written file under `path` and a program that dies leaves none, but after a power
/// failure the file may be empty or missing. For the many frames of a run, where one fsync
/// per file costs more than the whole simulation (about 7 ms each on a typical disk).
pub fn write_replace(
    path: &Path,
    write: impl FnOnce(&mut dyn Write) -> io::Result<()>,
) -> Result<(), OutputError> {
    let (dir, name) = split(path)?;
    let mut tmp = write_temp(&dir, &name, path, write, false)?;
    fs::rename(&tmp.path, path).map_err(|e| io_error(path, e))?;
    tmp.armed = false;
    Ok(())
}

/// The content `write` makes, in a new temporary file beside `path` (removed again if
/// anything fails, or if the caller drops it before renaming it), flushed, and fsynced if
/// `sync`.
fn write_temp(
    dir: &Path,
    name: &str,
    path: &Path,
    write: impl FnOnce(&mut dyn Write) -> io::Result<()>,
    sync: bool,
) -> Result<TempFile, OutputError> {
    let mut tmp = TempFile {
        path: temp_path(dir, name, ""),
        armed: false,
    };
    let file = OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&tmp.path)
        .map_err(|e| io_error(&tmp.path, e))?;
    tmp.armed = true;
    let mut out = BufWriter::new(file);
    write(&mut out).map_err(|e| io_error(path, e))?;
    let file = out
        .into_inner()
        .map_err(|e| io_error(path, e.into_error()))?;
    if sync {
        file.sync_all().map_err(|e| io_error(path, e))?;
    }
    Ok(tmp)
}

/// Writes a PNG image whole, like [`write_atomic`].
///
/// The closure gets a temporary path to draw into (e.g. with plotters'
/// `BitMapBackend::new(tmp_path, ...)`); the name starts with `.` and ends with
/// `.tmp.png`, since the image encoder picks the format from the extension. After
/// the closure returns `Ok`, the file is fsynced and renamed over `path`; if it
/// returns `Err(message)` (or creates no file) the temporary is removed and
/// [`OutputError::Plot`] carries the message.
pub fn write_atomic_png(
    path: &Path,
    draw: impl FnOnce(&Path) -> Result<(), String>,
) -> Result<(), OutputError> {
    let (dir, name) = prepare(path)?;
    let mut tmp = TempFile {
        path: temp_path(&dir, &name, ".png"),
        armed: true,
    };
    draw(&tmp.path).map_err(|message| OutputError::Plot {
        path: path.to_path_buf(),
        message,
    })?;
    let file = File::open(&tmp.path).map_err(|e| OutputError::Plot {
        path: path.to_path_buf(),
        message: format!("the drawing produced no image file: {e}"),
    })?;
    file.sync_all().map_err(|e| io_error(path, e))?;
    drop(file);
    commit(&mut tmp, &dir, path)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::app::output::{list_dir, test_dir};

    #[test]
    fn success_leaves_only_the_file() {
        let dir = test_dir("atomic-ok");
        let path = dir.join("a.txt");
        write_atomic(&path, |w| w.write_all(b"hello\n")).unwrap();
        assert_eq!(fs::read_to_string(&path).unwrap(), "hello\n");
        // Overwrite an existing file.
        write_atomic(&path, |w| w.write_all(b"second\n")).unwrap();
        assert_eq!(fs::read_to_string(&path).unwrap(), "second\n");
        assert_eq!(list_dir(&dir), vec!["a.txt"]);
    }

    #[test]
    fn failing_closure_leaves_nothing_and_keeps_old_file() {
        let dir = test_dir("atomic-fail");
        let path = dir.join("b.csv");
        let err = write_atomic(&path, |w| {
            w.write_all(b"partial")?;
            Err(io::Error::other("boom"))
        })
        .unwrap_err();
        assert!(err.to_string().contains("b.csv"), "{err}");
        assert!(err.to_string().contains("boom"), "{err}");
        assert!(list_dir(&dir).is_empty(), "{:?}", list_dir(&dir));

        write_atomic(&path, |w| w.write_all(b"old")).unwrap();
        let _ = write_atomic(&path, |_| Err(io::Error::other("again")));
        assert_eq!(fs::read_to_string(&path).unwrap(), "old");
        assert_eq!(list_dir(&dir), vec!["b.csv"]);
    }

    #[test]
    fn panicking_closure_leaves_nothing() {
        let dir = test_dir("atomic-panic");
        let path = dir.join("c.txt");
        let r = std::panic::catch_unwind(|| {
            let _ = write_atomic(&path, |w| {
                w.write_all(b"x")?;
                panic!("inside closure");
            });
        });
        assert!(r.is_err());
        assert!(list_dir(&dir).is_empty(), "{:?}", list_dir(&dir));
    }

    #[test]
    fn creates_missing_folder() {
        let dir = test_dir("atomic-mkdir");
        let path = dir.join("sub").join("d.txt");
        write_atomic(&path, |w| w.write_all(b"x")).unwrap();
        assert_eq!(list_dir(&dir.join("sub")), vec!["d.txt"]);
    }

    #[test]
    fn png_failure_and_missing_image_leave_nothing() {
        let dir = test_dir("atomic-png");
        let path = dir.join("p.png");
        let err = write_atomic_png(&path, |tmp| {
            assert!(tmp.file_name().unwrap().to_string_lossy().starts_with('.'));
            fs::write(tmp, b"half").map_err(|e| e.to_string())?;
            Err("drawing failed".to_string())
        })
        .unwrap_err();
        assert!(matches!(err, OutputError::Plot { .. }), "{err}");
        assert!(list_dir(&dir).is_empty(), "{:?}", list_dir(&dir));

        let err = write_atomic_png(&path, |_| Ok(())).unwrap_err();
        assert!(err.to_string().contains("no image file"), "{err}");
        assert!(list_dir(&dir).is_empty());

        write_atomic_png(&path, |tmp| {
            fs::write(tmp, b"png").map_err(|e| e.to_string())
        })
        .unwrap();
        assert_eq!(list_dir(&dir), vec!["p.png"]);
    }

    #[test]
    fn path_without_file_name_is_an_error() {
        let err = write_atomic(Path::new("/"), |_| Ok(())).unwrap_err();
        assert!(err.to_string().contains("no file name"), "{err}");
    }
}
