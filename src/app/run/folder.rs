//! The run's folder: created and checked writable before the first step, and refused if it
//! holds an earlier run's files unless `--force`, which deletes exactly those files.

use super::RunError;
use std::path::{Path, PathBuf};

/// The files every run writes besides its recorders': `summary.json`, and the checkpoints.
const SUMMARY: &str = "summary.json";
/// The replay `rapier-rods view` writes of a run: an earlier run's, kept beside a new run, would
/// replay the old one.
const VIEWER: &str = "viewer.html";
/// Every checkpoint's name starts with this.
pub const CHECKPOINT_PREFIX: &str = "checkpoint";

/// Whether `name`, an entry of the run's folder, is a file of a run: one of `files` (the
/// recorders' files of this run), `summary.json`, `viewer.html`, a checkpoint, or a bulk file
/// of a run with other names (`measure_*`, `sink_*`).
fn is_run_file(name: &str, files: &[PathBuf]) -> bool {
    let bulk = (name.starts_with("measure_") || name.starts_with("sink_"))
        && (name.ends_with(".csv") || name.ends_with(".png"));
    files.iter().any(|f| f.as_os_str() == name)
        || name == SUMMARY
        || name == VIEWER
        || name.starts_with(CHECKPOINT_PREFIX)
        || bulk
}

fn folder_error(dir: &Path, message: String) -> RunError {
    RunError::Folder {
        path: dir.to_path_buf(),
        message,
    }
}

/// Checks, writing nothing, that [`prepare`] would take `dir` for a run writing `files`: that
/// it is a folder or does not exist yet, and that it holds no run's files unless `force`.
pub fn check(dir: &Path, files: &[PathBuf], force: bool) -> Result<(), RunError> {
    refuse_non_folder(dir)?;
    if !dir.exists() || force {
        return Ok(());
    }
    refuse_earlier(dir, &earlier_files(dir, files)?)
}

/// Makes `dir` ready for a fresh run writing `files` (relative to it): creates it, checks
/// that a file can be written in it, and refuses it if it holds a run's files, unless
/// `force` (then those files and folders are deleted, nothing else).
pub fn prepare(dir: &Path, files: &[PathBuf], force: bool) -> Result<(), RunError> {
    refuse_non_folder(dir)?;
    std::fs::create_dir_all(dir)
        .map_err(|e| folder_error(dir, format!("cannot be created: {e}")))?;
    check_writable(dir)?;
    let earlier = earlier_files(dir, files)?;
    if !force {
        return refuse_earlier(dir, &earlier);
    }
    for path in earlier {
        let removed = if path.is_dir() {
            std::fs::remove_dir_all(&path)
        } else {
            std::fs::remove_file(&path)
        };
        removed.map_err(|e| folder_error(dir, format!("cannot delete {}: {e}", path.display())))?;
    }
    Ok(())
}

/// The error for a `dir` that exists and is not a folder.
fn refuse_non_folder(dir: &Path) -> Result<(), RunError> {
    if dir.exists() && !dir.is_dir() {
        return Err(folder_error(dir, "is not a folder".to_string()));
    }
    Ok(())
}

/// The entries of `dir` that are a run's files, sorted.
fn earlier_files(dir: &Path, files: &[PathBuf]) -> Result<Vec<PathBuf>, RunError> {
    let entries =
        std::fs::read_dir(dir).map_err(|e| folder_error(dir, format!("cannot be read: {e}")))?;
    let mut earlier: Vec<PathBuf> = entries
        .flatten()
        .filter(|e| is_run_file(&e.file_name().to_string_lossy(), files))
        .map(|e| e.path())
        .collect();
    earlier.sort();
    Ok(earlier)
}

/// The error for a folder holding `earlier` run files, if any.
fn refuse_earlier(dir: &Path, earlier: &[PathBuf]) -> Result<(), RunError> {
    if earlier.is_empty() {
        return Ok(());
    }
    let names: Vec<String> = earlier
        .iter()
        .take(5)
        .map(|p| {
            p.file_name()
                .unwrap_or_default()
                .to_string_lossy()
                .into_owned()
        })
        .collect();
    let more = match earlier.len() {
        n if n > 5 => format!(" and {} more", n - 5),
        _ => String::new(),
    };
    Err(folder_error(
        dir,
        format!(
            "holds an earlier run's files ({}{more}): choose another --out, or pass --force to \
             delete them first",
            names.join(", ")
        ),
    ))
}

/// Writes and deletes a probe file.
fn check_writable(dir: &Path) -> Result<(), RunError> {
    let probe = dir.join(format!(".rapier-rods-probe-{}", std::process::id()));
    std::fs::write(&probe, b"probe")
        .map_err(|e| folder_error(dir, format!("is not writable: {e}")))?;
    let _ = std::fs::remove_file(&probe);
    Ok(())
}
