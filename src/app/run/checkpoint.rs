//! The checkpoint file of a run (`checkpoint.json` in its folder): everything
//! `rapier-rods resume` needs to continue the run so that its files come out byte for byte
//! as those of the unbroken run.
//!
//! **Content.** The scene as read; the run's options that shape its files (contact model,
//! duration, label, checkpoint interval, step cap, `--steps`); the world ([`crate::WorldSnapshot`]:
//! bodies, contact states with their tangential and rolling histories, moving walls, step
//! count, time, step); each action's state (the pours' counts, from which their seeded
//! random streams continue, and the sinks' and measurements' samples); each recorder's state
//! (how far each table and frame series had been written: a table is cut back to it on
//! resume); the guards' state; the wall time spent so far.
//!
//! **Writing.** Whole, by temporary file, fsync and rename ([`write_atomic`]), after every
//! recorder has flushed: the files on disk then hold at least what the checkpoint says.
//!
//! **Version rule.** [`CHECKPOINT_VERSION`] changes whenever a field is added, removed or
//! changes meaning (the world snapshot inside has its own version,
//! [`crate::world::WORLD_SNAPSHOT_VERSION`]); a checkpoint of a version this build does not
//! read, or of another format, is refused with a message naming the versions. An older
//! version whose fields are a subset of this one's is still read (version 1: no `--steps`).

use super::guards::GuardState;
use super::RunError;
use crate::app::output::write_atomic;
use crate::app::scene::Scene;
use crate::world::{ContactModel, WorldSnapshot};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

/// The `format` of every checkpoint.
pub const CHECKPOINT_FORMAT: &str = "rapier-rods checkpoint";

/// The checkpoint layout this build writes (see the module doc). Version 2 added `--steps`
/// to the run's options ([`RunSettings::steps`]).
pub const CHECKPOINT_VERSION: u32 = 2;

/// The oldest layout this build reads: version 1 is version 2 without `--steps` (a run
/// started without it).
const OLDEST_READ_VERSION: u32 = 1;

/// The name of the checkpoint in the run's folder.
pub const CHECKPOINT_FILE: &str = "checkpoint.json";

/// A checkpoint (see the module doc).
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Checkpoint {
    /// Always [`CHECKPOINT_FORMAT`].
    pub format: String,
    /// [`CHECKPOINT_VERSION`] of the build that wrote it.
    pub version: u32,
    /// The scene.
    pub scene: Scene,
    /// The options of the run.
    pub run: RunSettings,
    /// The world.
    pub world: WorldSnapshot,
    /// Each action's state, by name.
    pub actions: BTreeMap<String, serde_json::Value>,
    /// Each recorder's state, by name.
    pub recorders: BTreeMap<String, serde_json::Value>,
    /// The guards' state.
    pub guards: GuardState,
    /// Wall-clock time of the stepping so far (s).
    pub wall_time_s: f64,
}

/// The options of a run kept in its checkpoint.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RunSettings {
    /// The contact model.
    pub model: ContactModel,
    /// Simulated time to reach (s).
    pub duration: f64,
    /// Titles' label.
    pub label: String,
    /// Simulated time between checkpoints (s), if periodic.
    pub checkpoint_every: Option<f64>,
    /// The step cap.
    pub max_steps: f64,
    /// `--steps`: the run ends after this many steps, as if its duration were reached; a
    /// resumed run keeps the end unless given a `--duration` (absent in older checkpoints).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub steps: Option<u64>,
}

fn bad(path: &Path, message: String) -> RunError {
    RunError::Checkpoint {
        path: path.to_path_buf(),
        message,
    }
}

impl Checkpoint {
    /// Writes it atomically to `path`.
    pub fn write(&self, path: &Path) -> Result<(), RunError> {
        let json = serde_json::to_vec(self).map_err(|e| bad(path, e.to_string()))?;
        write_atomic(path, |w| w.write_all(&json))?;
        Ok(())
    }

    /// Reads a checkpoint; refuses another format or version.
    pub fn read(path: &Path) -> Result<Checkpoint, RunError> {
        let text = std::fs::read_to_string(path).map_err(|e| bad(path, e.to_string()))?;
        let value: serde_json::Value = serde_json::from_str(&text)
            .map_err(|e| bad(path, format!("not a checkpoint (not JSON: {e})")))?;
        let format = value.get("format").and_then(|f| f.as_str()).unwrap_or("");
        if format != CHECKPOINT_FORMAT {
            return Err(bad(
                path,
                format!(
                    "not a checkpoint: format = \"{format}\" (expected \"{CHECKPOINT_FORMAT}\")"
                ),
            ));
        }
        let version = value.get("version").and_then(|v| v.as_u64());
        let readable = u64::from(OLDEST_READ_VERSION)..=u64::from(CHECKPOINT_VERSION);
        if !version.is_some_and(|v| readable.contains(&v)) {
            return Err(bad(
                path,
                format!(
                    "checkpoint version {}: this rapier-rods reads versions \
                     {OLDEST_READ_VERSION} to {CHECKPOINT_VERSION} (resume it with the \
                     rapier-rods that wrote it)",
                    version.map_or("(none)".to_string(), |v| v.to_string())
                ),
            ));
        }
        let checkpoint: Checkpoint =
            serde_json::from_value(value).map_err(|e| bad(path, e.to_string()))?;
        checkpoint.world.check_version()?;
        Ok(checkpoint)
    }
}
