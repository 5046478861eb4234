//! Pouring and sinks ([`crate::app::bulk::BulkRun::before_step`]) as an action. Moving walls
//! are not here: the world moves them itself ([`crate::RodWorld::step`]) and its snapshot
//! keeps their schedules.

use super::super::action::Action;
use super::super::recorders::SharedBulk;
use super::super::RunError;
use crate::app::bulk::BulkState;
use crate::world::RodWorld;

/// The pours and sinks of a bulk scene; saves the whole [`BulkState`] (its measurements'
/// samples included, which [`super::super::recorders::BulkFiles`] writes at the end).
pub struct BulkActions {
    bulk: SharedBulk,
}

impl BulkActions {
    /// The actions of `bulk`.
    pub fn new(bulk: SharedBulk) -> Self {
        BulkActions { bulk }
    }
}

impl Action for BulkActions {
    fn name(&self) -> &'static str {
        "bulk"
    }

    fn adds_energy(&self) -> bool {
        // a poured rod brings its energy in; a removed one takes its (possibly negative)
        // gravitational energy out
        let bulk = self.bulk.borrow();
        !bulk.pours().is_empty() || !bulk.sinks().is_empty()
    }

    fn before_step(
        &mut self,
        world: &mut RodWorld,
        _step: u64,
        _time: f64,
    ) -> Result<(), RunError> {
        self.bulk
            .borrow_mut()
            .before_step(world)
            .map_err(|e| RunError::Scene(e.into()))
    }

    fn save(&self) -> serde_json::Value {
        serde_json::to_value(self.bulk.borrow().state()).expect("bulk state serialises")
    }

    fn restore(&mut self, state: &serde_json::Value) -> Result<(), RunError> {
        let bad = |message: String| RunError::Checkpoint {
            path: "checkpoint (actions.bulk)".into(),
            message,
        };
        let state: BulkState =
            serde_json::from_value(state.clone()).map_err(|e| bad(e.to_string()))?;
        self.bulk.borrow_mut().set_state(&state).map_err(bad)
    }
}
