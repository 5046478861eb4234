//! Where a run's recorders and actions are listed: one line each. A new output is a type
//! implementing [`Recorder`] with a constructor taking the [`RunContext`], and one line
//! `Box::new(MyRecorder::new(ctx)),` in [`recorders`].

use super::action::Action;
use super::actions::BulkActions;
use super::recorder::Recorder;
use super::recorders::{
    BulkFiles, Contacts, EnergyFile, Geometry, Impacts, NetworkFrames, SharedBulk, Snapshots,
    Statistics, Trajectory, VtkFrames,
};
use crate::app::scene::{ChuteInfo, Scene};
use crate::world::ContactModel;

/// What a recorder or action may need to know of the run when it is made.
pub struct RunContext<'a> {
    /// The scene.
    pub scene: &'a Scene,
    /// The contact model.
    pub model: ContactModel,
    /// The step (s).
    pub time_step: f64,
    /// Steps of the whole run.
    pub total_steps: u64,
    /// Short name for titles.
    pub label: String,
    /// The chute, if any.
    pub chute: Option<ChuteInfo>,
    /// The pours, sinks and measurements of the scene.
    pub bulk: SharedBulk,
}

impl RunContext<'_> {
    /// Steps in `interval` seconds, at least 1.
    pub fn every(&self, interval: f64) -> u64 {
        ((interval / self.time_step).round() as u64).max(1)
    }

    /// The scene's name (or "scene").
    pub fn scene_name(&self) -> String {
        super::scene_name(self.scene)
    }
}

/// The recorders of a run, in the order they sample.
pub fn recorders(ctx: &RunContext) -> Vec<Box<dyn Recorder>> {
    let out = &ctx.scene.output;
    let model = match ctx.model {
        ContactModel::Paper => "Paper",
        ContactModel::Rapier => "Rapier",
    };
    let snapshot_title = format!(
        "{}: rods seen from above ({model} contacts)",
        ctx.scene_name()
    );
    let extent = ctx
        .chute
        .map(|c| ((0.0, c.length), (-0.5 * c.width, 0.5 * c.width)));
    let mut list: Vec<Box<dyn Recorder>> = vec![
        Box::new(Trajectory::new(
            ctx.every(out.sample_interval),
            ctx.label.clone(),
        )),
        Box::new(Contacts::new(ctx.every(out.contact_interval))),
        Box::new(VtkFrames::new(ctx.every(out.vtk_interval))),
        Box::new(Snapshots::new(
            (ctx.total_steps / 5).max(1),
            snapshot_title,
            extent,
        )),
        Box::new(Statistics::new()),
        Box::new(Geometry::new(ctx.every(out.sample_interval))),
        Box::new(BulkFiles::new(ctx.bulk.clone())),
        Box::new(EnergyFile::new(ctx.every(out.sample_interval))),
        // more recorders: one line each
    ];
    if out.network {
        list.push(Box::new(NetworkFrames::new(ctx.every(out.vtk_interval))));
    }
    if out.impacts {
        list.push(Box::new(Impacts::new()));
    }
    list
}

/// The actions of a run, in the order they act before each step.
pub fn actions(ctx: &RunContext) -> Vec<Box<dyn Action>> {
    vec![Box::new(BulkActions::new(ctx.bulk.clone()))]
}
