//! [`Action`]: something a run does to the world before every step (pour rods, remove them
//! at a sink, move a wall), with its own state (a random stream, a counter) saved in
//! checkpoints so that a resumed run does exactly what the unbroken one did.
//!
//! Add an action by implementing this trait and registering it in
//! [`super::registry::actions`]; its [`Action::save`] must hold everything its next
//! [`Action::before_step`] depends on (for a seeded stream: the generator's state, e.g. a
//! `rand_chacha` generator, which serialises with its `serde` feature, or its seed and the
//! number of draws taken).

use super::RunError;
use crate::world::RodWorld;

/// A per-step action of a run (see the module doc).
pub trait Action {
    /// A short name, unique among the run's actions: the key of its state in checkpoints.
    fn name(&self) -> &'static str;

    /// Whether it can add energy to the rods (inserting them, moving walls): the run then
    /// does not warn of energy growing without a source.
    fn adds_energy(&self) -> bool;

    /// Acts on the world before step `step + 1` (`step` steps taken, `time` s simulated).
    fn before_step(&mut self, world: &mut RodWorld, step: u64, time: f64) -> Result<(), RunError>;

    /// Its state, for a checkpoint.
    fn save(&self) -> serde_json::Value;

    /// Takes the state a checkpoint saved.
    fn restore(&mut self, state: &serde_json::Value) -> Result<(), RunError>;
}
