//! The run's own recorders (see [`super::recorder::Recorder`]): the trajectory table and its
//! x history, the contact table, the VTK frames, the summary's statistics, the snapshots
//! plot, the viewer's geometry, the bulk files (measurements, sinks, packing), the energy
//! balance, the impact log and the contact network.

mod bulk;
mod contacts;
mod energy;
mod geometry;
mod impacts;
mod network;
mod snapshots;
mod statistics;
mod trajectory;
mod vtk;

pub use bulk::{BulkFiles, SharedBulk};
pub use contacts::Contacts;
pub use energy::EnergyFile;
pub use geometry::Geometry;
pub use impacts::Impacts;
pub use network::NetworkFrames;
pub use snapshots::Snapshots;
pub use statistics::Statistics;
pub use trajectory::Trajectory;
pub use vtk::VtkFrames;

use super::RunError;
use crate::app::output::{CsvMark, OutputError};
use std::path::Path;

/// An I/O error on `path` as a run error.
pub(crate) fn io_error(path: &Path, source: std::io::Error) -> RunError {
    RunError::Output(OutputError::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// `{key: mark}`, a recorder's state for a checkpoint.
pub(crate) fn mark_value(key: &str, mark: CsvMark) -> serde_json::Value {
    serde_json::json!({ key: mark })
}

/// The mark under `key` of a recorder's checkpoint state; `path` names the table in errors.
pub(crate) fn mark_of(
    state: &serde_json::Value,
    key: &str,
    path: &Path,
) -> Result<CsvMark, RunError> {
    state_of(state, key, path)
}

/// The value under `key` of a recorder's checkpoint state, deserialised.
pub(crate) fn state_of<T: serde::de::DeserializeOwned>(
    state: &serde_json::Value,
    key: &str,
    path: &Path,
) -> Result<T, RunError> {
    let value = state.get(key).ok_or_else(|| RunError::Checkpoint {
        path: path.to_path_buf(),
        message: format!("the checkpoint holds no \"{key}\" for this file"),
    })?;
    serde_json::from_value(value.clone()).map_err(|e| RunError::Checkpoint {
        path: path.to_path_buf(),
        message: format!("\"{key}\": {e}"),
    })
}
