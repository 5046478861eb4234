//! What the three bulk cases share: a variant's scene, its run as a child `rapier-rods run`
//! (resumed when its folder already holds the same scene's finished run), and the results file.

use rapier_rods::app::scene::Scene;
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

/// One finished run of a variant.
pub struct Outcome {
    /// The run's folder (`rapier-rods run --out`).
    pub run_dir: PathBuf,
    /// `summary.json` of the run.
    pub summary: Value,
    /// `bulk_summary.json` of the run.
    pub bulk: Value,
    /// Wall time of the run (s), as measured when it ran.
    pub wall_s: f64,
}

/// The `rapier-rods` binary: `RAPIER_RODS_BIN`, else the one beside this example's folder
/// (`target/release/examples/bulk` -> `target/release/rapier-rods`).
pub fn binary() -> PathBuf {
    if let Some(p) = std::env::var_os("RAPIER_RODS_BIN") {
        return PathBuf::from(p);
    }
    let exe = std::env::current_exe().expect("current_exe");
    exe.parent()
        .and_then(Path::parent)
        .map(|d| d.join("rapier-rods"))
        .expect("target folder")
}

/// Sets the scene's `time_step` to `fraction` of its shortest contact duration (the automatic
/// step is 1/30; bulk DEM commonly takes 1/10, still twice inside the 1/5 stability limit).
/// Returns the step (s).
pub fn set_step_fraction(scene: &mut Value, fraction: f64) -> Result<f64, String> {
    scene["time_step"] = Value::from("auto");
    let parsed = Scene::from_json(&scene.to_string()).map_err(|e| e.to_string())?;
    let built = parsed.build().map_err(|e| e.to_string())?;
    let dt = built.world.time_step_report().shortest_contact * fraction;
    scene["time_step"] = Value::from(dt);
    Ok(dt)
}

/// Runs `scene` in `dir` (writing `dir/scene.json`, the run in `dir/run`), unless `dir`
/// already holds a finished run of the same scene. The wall time goes to `dir/wall_time_s`.
/// `None`: not done, and a stop was requested ([`stop_requested`]), so not started.
pub fn run_variant(dir: &Path, scene: &Value) -> Result<Option<Outcome>, String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let text = serde_json::to_string_pretty(scene).expect("json");
    let scene_path = dir.join("scene.json");
    let run_dir = dir.join("run");
    let wall_path = dir.join("wall_time_s");
    // the same scene (as JSON values, so that formatting does not count)
    let same = std::fs::read_to_string(&scene_path)
        .ok()
        .and_then(|t| serde_json::from_str::<Value>(&t).ok())
        .is_some_and(|old| &old == scene);
    let mine = in_my_shard();
    if !(same && wall_path.exists() && run_dir.join("bulk_summary.json").exists()) {
        if stop_requested() {
            eprintln!("stop file found: not starting {}", dir.display());
            return Ok(None);
        }
        if !mine {
            return Ok(None);
        }
        std::fs::write(&scene_path, &text).map_err(|e| e.to_string())?;
        let _ = std::fs::remove_file(&wall_path);
        let start = Instant::now();
        let status = Command::new(binary())
            .arg("run")
            .arg(&scene_path)
            .arg("--out")
            .arg(&run_dir)
            .arg("--quiet")
            .status()
            .map_err(|e| format!("{}: {e}", binary().display()))?;
        if !status.success() {
            return Err(format!(
                "{}: rapier-rods run failed ({status})",
                dir.display()
            ));
        }
        let wall = start.elapsed().as_secs_f64();
        std::fs::write(&wall_path, format!("{wall}\n")).map_err(|e| e.to_string())?;
    }
    let read = |name: &str| -> Result<Value, String> {
        let p = run_dir.join(name);
        let t = std::fs::read_to_string(&p).map_err(|e| format!("{}: {e}", p.display()))?;
        serde_json::from_str(&t).map_err(|e| format!("{}: {e}", p.display()))
    };
    let wall_s = std::fs::read_to_string(&wall_path)
        .ok()
        .and_then(|t| t.trim().parse().ok())
        .unwrap_or(f64::NAN);
    Ok(Some(Outcome {
        summary: read("summary.json")?,
        bulk: read("bulk_summary.json")?,
        run_dir,
        wall_s,
    }))
}

/// A measurement's means over the second half of its samples, from `bulk_summary.json`.
pub fn second_half<'a>(bulk: &'a Value, name: &str) -> Option<&'a Value> {
    bulk["measurements"]
        .as_array()?
        .iter()
        .find(|m| m["name"] == name)
        .map(|m| &m["second_half"])
}

/// The last sample of a measurement, from `bulk_summary.json`.
pub fn last<'a>(bulk: &'a Value, name: &str) -> Option<&'a Value> {
    bulk["measurements"]
        .as_array()?
        .iter()
        .find(|m| m["name"] == name)
        .map(|m| &m["last"])
}

pub use rapier_rods::app::measure::mean_sd;

/// Writes `text` to `path` (creating its folder).
pub fn write(path: &Path, text: &str) {
    if let Some(d) = path.parent() {
        std::fs::create_dir_all(d).expect("results folder");
    }
    std::fs::write(path, text).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
}

/// Whether this process may start the variant of the current call of [`run_variant`]:
/// `BULK_SHARD=k/n` lets it start only the calls k, k + n, k + 2n, ... (0-based, in the case's
/// order), so that n processes on one work folder share a case's variants, each collecting
/// only what is finished (a last run without the variable collects them all). Not for the
/// silo, whose discharges start from its fill. Unset: every variant.
fn in_my_shard() -> bool {
    use std::sync::atomic::{AtomicUsize, Ordering};
    static CALLS: AtomicUsize = AtomicUsize::new(0);
    let call = CALLS.fetch_add(1, Ordering::Relaxed);
    let Ok(shard) = std::env::var("BULK_SHARD") else {
        return true;
    };
    let parsed = shard
        .split_once('/')
        .and_then(|(k, n)| Some((k.parse::<usize>().ok()?, n.parse::<usize>().ok()?)))
        .filter(|&(k, n)| n > 0 && k < n);
    match parsed {
        Some((k, n)) => call % n == k,
        None => {
            eprintln!("error: BULK_SHARD={shard:?}: expected k/n with 0 <= k < n");
            std::process::exit(2)
        }
    }
}

/// Whether the file named by `BULK_STOP_FILE` exists: then a case starts no new variant (it
/// writes the results of those done), so that a time-boxed session can move on.
pub fn stop_requested() -> bool {
    std::env::var_os("BULK_STOP_FILE").is_some_and(|p| Path::new(&p).exists())
}
