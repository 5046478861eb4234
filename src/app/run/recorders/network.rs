//! `vtk/network_NNNN.vtp` and `vtk/network.pvd`: the contact network at every VTK frame (a
//! line between the centres of touching bodies, a wall contact from the rod's centre to the
//! contact point, with normal force, overlap and pattern), see
//! [`crate::app::output::network`].

use super::super::recorder::{Frame, Recorder};
use super::super::{RunError, RunResult};
use super::{io_error, state_of};
use crate::app::output::{write_atomic, write_replace, ContactNetwork};
use crate::world::ContactModel;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

const DIR: &str = "vtk";
const PVD: &str = "network.pvd";

fn frame_file(k: usize) -> String {
    format!("network_{k:04}.vtp")
}

/// The network frames.
pub struct NetworkFrames {
    every: u64,
    dir: Option<PathBuf>,
    times: Vec<f64>,
    network: ContactNetwork,
    text: String,
}

impl NetworkFrames {
    /// A frame every `every` steps (the VTK frames' interval).
    pub fn new(every: u64) -> Self {
        NetworkFrames {
            every,
            dir: None,
            times: Vec::new(),
            network: ContactNetwork::new(),
            text: String::new(),
        }
    }

    fn write_collection(&self) -> Result<(), RunError> {
        let Some(dir) = &self.dir else {
            return Ok(());
        };
        let mut pvd = String::from(
            "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" \
             byte_order=\"LittleEndian\">\n  <Collection>\n",
        );
        for (k, t) in self.times.iter().enumerate() {
            let _ = writeln!(
                pvd,
                "    <DataSet timestep=\"{t}\" group=\"\" part=\"0\" file=\"{}\"/>",
                frame_file(k)
            );
        }
        pvd.push_str("  </Collection>\n</VTKFile>\n");
        write_atomic(&dir.join(PVD), |w| w.write_all(pvd.as_bytes()))?;
        Ok(())
    }
}

impl Recorder for NetworkFrames {
    fn name(&self) -> &'static str {
        "network"
    }

    fn files(&self) -> Vec<PathBuf> {
        // inside the VTK frames' folder, which that recorder claims
        Vec::new()
    }

    fn interval(&self) -> u64 {
        self.every
    }

    fn at_end(&self) -> bool {
        true
    }

    fn start(&mut self, dir: Option<&Path>, frame: &Frame) -> Result<(), RunError> {
        if let (Some(dir), ContactModel::Paper) = (dir, frame.world.contact_model()) {
            let dir = dir.join(DIR);
            std::fs::create_dir_all(&dir).map_err(|e| io_error(&dir, e))?;
            self.dir = Some(dir);
        }
        Ok(())
    }

    fn resume(&mut self, dir: &Path, state: &serde_json::Value) -> Result<(), RunError> {
        if state.is_null() {
            return Ok(());
        }
        let dir = dir.join(DIR);
        self.times = state_of(state, "times", &dir)?;
        // frames written after the checkpoint go
        let mut k = self.times.len();
        while dir.join(frame_file(k)).is_file() {
            let path = dir.join(frame_file(k));
            std::fs::remove_file(&path).map_err(|e| io_error(&path, e))?;
            k += 1;
        }
        self.dir = Some(dir);
        self.write_collection()
    }

    fn sample(&mut self, frame: &Frame) -> Result<(), RunError> {
        let Some(dir) = &self.dir else {
            return Ok(());
        };
        if self.times.last() == Some(&frame.time) {
            return Ok(()); // the last step fell on the interval: one frame
        }
        self.network.fill(frame.world);
        self.text.clear();
        self.network.push_vtp(&mut self.text, frame.time);
        let path = dir.join(frame_file(self.times.len()));
        write_replace(&path, |w| w.write_all(self.text.as_bytes()))?;
        self.times.push(frame.time);
        Ok(())
    }

    fn flush(&mut self) -> Result<serde_json::Value, RunError> {
        if self.dir.is_none() {
            return Ok(serde_json::Value::Null);
        }
        self.write_collection()?;
        Ok(serde_json::json!({ "times": self.times }))
    }

    fn finish(&mut self, _frame: &Frame, _result: &mut RunResult) -> Result<(), RunError> {
        self.flush().map(drop)
    }
}
