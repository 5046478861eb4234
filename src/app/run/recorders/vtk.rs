//! `vtk/`: a VTK frame of every rod (pose, velocities, contact force and torque, contact
//! count) every `output.vtk_interval` and at the end, with the `.pvd` and `.vtk.series`
//! collections rewritten at every flush.

use super::super::recorder::{Frame, Recorder};
use super::super::{RunError, RunResult};
use super::state_of;
use crate::app::output::{RodPose, VtkSeries};
use crate::pipeline::ContactOther;
use rapier3d_f64::math::Vector;
use std::path::{Path, PathBuf};

const DIR: &str = "vtk";

/// The VTK frames.
pub struct VtkFrames {
    every: u64,
    series: Option<VtkSeries>,
    poses: Vec<RodPose>,
    /// Per rod: force, torque, contacts (reused between frames).
    loads: Vec<(Vector, Vector, u32)>,
}

impl VtkFrames {
    /// A frame every `every` steps.
    pub fn new(every: u64) -> Self {
        VtkFrames {
            every,
            series: None,
            poses: Vec::new(),
            loads: Vec::new(),
        }
    }

    /// The sums of the contact forces and torques on every rod, and its contact count.
    fn sum_loads(&mut self, frame: &Frame) {
        self.loads.clear();
        self.loads
            .resize(frame.rods.shapes.len(), (Vector::ZERO, Vector::ZERO, 0));
        for c in frame.world.contacts() {
            let f = &c.forces;
            if let Some(l) = self.loads.get_mut(c.rod1 as usize) {
                *l = (l.0 + f.force, l.1 + f.torque1, l.2 + 1);
            }
            if let ContactOther::Rod(j) = c.other {
                if let Some(l) = self.loads.get_mut(j as usize) {
                    *l = (l.0 - f.force, l.1 + f.torque2, l.2 + 1);
                }
            }
        }
    }
}

impl Recorder for VtkFrames {
    fn name(&self) -> &'static str {
        "vtk"
    }

    fn files(&self) -> Vec<PathBuf> {
        vec![DIR.into()]
    }

    fn interval(&self) -> u64 {
        self.every
    }

    fn at_end(&self) -> bool {
        true
    }

    fn start(&mut self, dir: Option<&Path>, _frame: &Frame) -> Result<(), RunError> {
        if let Some(dir) = dir {
            self.series = Some(VtkSeries::create(&dir.join(DIR))?);
        }
        Ok(())
    }

    fn resume(&mut self, dir: &Path, state: &serde_json::Value) -> Result<(), RunError> {
        let path = dir.join(DIR);
        let times: Vec<f64> = state_of(state, "times", &path)?;
        self.series = Some(VtkSeries::reopen(&path, times)?);
        Ok(())
    }

    fn sample(&mut self, frame: &Frame) -> Result<(), RunError> {
        let Some(series) = &mut self.series else {
            return Ok(());
        };
        if series.times().last().is_some_and(|&t| t == frame.time) {
            return Ok(()); // the last step fell on the interval: one frame
        }
        self.loads.clear();
        if frame.world.contact_model() == crate::world::ContactModel::Paper {
            self.sum_loads(frame);
        }
        self.poses.clear();
        for (i, (h, shape, _)) in frame.world.dem.rods().enumerate() {
            if !frame.rods.present[i] {
                continue;
            }
            let rb = frame.world.rod_body(h);
            let (force, torque, contacts) =
                self.loads
                    .get(i)
                    .copied()
                    .unwrap_or((Vector::ZERO, Vector::ZERO, 0));
            self.poses.push(RodPose {
                center: rb.translation().to_array(),
                axis: (*rb.rotation() * Vector::Z).to_array(),
                half_length: 0.5 * shape.length,
                radius: shape.radius,
                fixed: frame.rods.fixed[i],
                velocity: rb.linvel().to_array(),
                angular_velocity: rb.angvel().to_array(),
                force: force.to_array(),
                torque: torque.to_array(),
                contacts,
            });
        }
        if self.poses.is_empty() {
            return Ok(()); // every rod has left (a sink) or none has come yet (a pour)
        }
        let series = self.series.as_mut().expect("checked above");
        series.write_frame(frame.time, &self.poses)?;
        Ok(())
    }

    fn flush(&mut self) -> Result<serde_json::Value, RunError> {
        match &self.series {
            Some(series) => {
                series.write_collections()?;
                Ok(serde_json::json!({ "times": series.times() }))
            }
            None => Ok(serde_json::Value::Null),
        }
    }

    fn finish(&mut self, _frame: &Frame, _result: &mut RunResult) -> Result<(), RunError> {
        self.flush().map(drop)
    }
}
