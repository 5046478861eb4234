//! Running variants: each in its own process (`rapier-rods run` of the same binary, so that a
//! crash, an abort or a kill of one run leaves the others alone), its marker written after it
//! ends; locally on a pool of `--jobs` worker threads, or one per HyperQueue task through
//! `rapier-rods variant`.

use super::file::Law;
use super::folder::{self, Status};
use super::SweepError;
use std::fs::File;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::{Instant, SystemTime, UNIX_EPOCH};

/// The program that runs a variant: `RAPIER_RODS_BIN` if set (tools and tests that drive the
/// library from another executable), else this very executable. On Linux that is
/// `/proc/self/exe`, which names the running binary even after a rebuild has replaced the file
/// (`current_exe` then gives a path ending in " (deleted)"), so that every variant of a sweep
/// runs the code the sweep started with.
pub fn program() -> Result<PathBuf, SweepError> {
    if let Some(p) = std::env::var_os("RAPIER_RODS_BIN") {
        return Ok(PathBuf::from(p));
    }
    let own = Path::new("/proc/self/exe");
    if cfg!(target_os = "linux") && own.exists() {
        return Ok(own.to_path_buf());
    }
    std::env::current_exe().map_err(|source| SweepError::Io {
        path: PathBuf::from("(this executable)"),
        source,
    })
}

fn host() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .map(|s| s.trim().to_string())
        .or_else(|_| std::env::var("HOSTNAME"))
        .unwrap_or_default()
}

fn now_unix() -> f64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0.0, |d| d.as_secs_f64())
}

/// The run's own reason from its log: its last `error: ` line.
fn error_line(log: &Path) -> Option<String> {
    let text = std::fs::read_to_string(log).ok()?;
    text.lines()
        .rev()
        .find_map(|l| l.strip_prefix("error: "))
        .map(str::to_string)
}

#[cfg(unix)]
fn signal(status: &std::process::ExitStatus) -> Option<i32> {
    use std::os::unix::process::ExitStatusExt;
    status.signal()
}

#[cfg(not(unix))]
fn signal(_: &std::process::ExitStatus) -> Option<i32> {
    None
}

/// Runs one prepared variant in a fresh `run/` folder and writes its marker. The run is
/// `rapier-rods run scene.json --out run --quiet --law LAW` in the variant's folder (relative
/// paths, so that messages do not depend on where the sweep folder is), its output in
/// `run.log`. Returns the marker written; an error only when the folder itself is unusable.
pub fn run_variant(dir: &Path) -> Result<Status, SweepError> {
    let info = folder::read_info(dir)?;
    let law = Law::from_name(&info.law).ok_or_else(|| SweepError::Folder {
        path: dir.join(folder::VARIANT),
        message: format!("law = \"{}\": expected \"paper\" or \"rapier\"", info.law),
    })?;
    // A fresh start: an interrupted run may have left files (or temporaries) behind.
    for name in [folder::STATUS, folder::LOG] {
        let _ = std::fs::remove_file(dir.join(name));
    }
    let run = dir.join(folder::RUN);
    if run.exists() {
        std::fs::remove_dir_all(&run).map_err(|source| SweepError::Io { path: run, source })?;
    }
    let log_path = dir.join(folder::LOG);
    let io = |source| SweepError::Io {
        path: log_path.clone(),
        source,
    };
    let log = File::create(&log_path).map_err(io)?;
    let log_err = log.try_clone().map_err(io)?;
    let started = Instant::now();
    let outcome = program().and_then(|exe| {
        Command::new(&exe)
            .args([
                "run",
                folder::SCENE,
                "--out",
                folder::RUN,
                "--quiet",
                "--law",
                law.name(),
            ])
            .current_dir(dir)
            .stdin(Stdio::null())
            .stdout(log)
            .stderr(log_err)
            .status()
            .map_err(|source| SweepError::Io { path: exe, source })
    });
    let wall = started.elapsed().as_secs_f64();
    let (status, error, exit_code) = match outcome {
        Ok(s) if s.success() => ("done", None, Some(0)),
        Ok(s) => {
            let how = match (s.code(), signal(&s)) {
                (Some(c), _) => format!("exit code {c}"),
                (None, Some(sig)) => format!("killed by signal {sig}"),
                (None, None) => "ended abnormally".to_string(),
            };
            let error = match error_line(&log_path) {
                Some(line) => format!("{how}: {line}"),
                None => how,
            };
            ("failed", Some(error), s.code())
        }
        Err(e) => (
            "failed",
            Some(format!("could not start the run: {e}")),
            None,
        ),
    };
    let marker = Status {
        status: status.to_string(),
        error,
        exit_code,
        wall_time_s: wall,
        host: host(),
        finished_unix_s: now_unix(),
    };
    folder::write_status(dir, &marker)?;
    Ok(marker)
}

/// How a local sweep runs.
#[derive(Clone, Copy, Debug)]
pub struct LocalOptions {
    /// Variants run at once.
    pub jobs: usize,
    /// Print a line per variant on stderr.
    pub progress: bool,
}

/// The default `--jobs`: the cores this process may use.
pub fn default_jobs() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// Runs the variants `ids` of the sweep folder `dir`, `jobs` at a time. Returns each one's
/// marker, in the order of `ids`.
pub fn run_local(
    dir: &Path,
    ids: &[String],
    options: LocalOptions,
) -> Result<Vec<Status>, SweepError> {
    let next = AtomicUsize::new(0);
    let finished = AtomicUsize::new(0);
    let results: Mutex<Vec<Option<Result<Status, SweepError>>>> =
        Mutex::new((0..ids.len()).map(|_| None).collect());
    let workers = options.jobs.clamp(1, ids.len().max(1));
    std::thread::scope(|s| {
        for _ in 0..workers {
            s.spawn(|| loop {
                let i = next.fetch_add(1, Ordering::SeqCst);
                let Some(id) = ids.get(i) else { break };
                let r = run_variant(&folder::variant_dir(dir, id));
                let n = finished.fetch_add(1, Ordering::SeqCst) + 1;
                if options.progress {
                    match &r {
                        Ok(m) if m.status == "done" => {
                            eprintln!("[{n}/{}] {id} done in {:.2} s", ids.len(), m.wall_time_s)
                        }
                        Ok(m) => eprintln!(
                            "[{n}/{}] {id} failed: {}",
                            ids.len(),
                            m.error.as_deref().unwrap_or("?")
                        ),
                        Err(e) => eprintln!("[{n}/{}] {id}: {e}", ids.len()),
                    }
                }
                if let Ok(mut all) = results.lock() {
                    all[i] = Some(r);
                }
            });
        }
    });
    let all = results.into_inner().unwrap_or_default();
    all.into_iter()
        .zip(ids)
        .map(|(r, id)| {
            r.unwrap_or_else(|| {
                Err(SweepError::Folder {
                    path: folder::variant_dir(dir, id),
                    message: "its worker thread ended without a result".to_string(),
                })
            })
        })
        .collect()
}
