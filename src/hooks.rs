//! [`DemHooks`]: the `PhysicsHooks` that hands the contacts of rods to the DEM.

use crate::material::MaterialSet;
use crate::registry::Registry;
use rapier3d_f64::geometry::SolverFlags;
use rapier3d_f64::pipeline::{ContactModificationContext, PairFilterContext, PhysicsHooks};

/// Rapier physics hooks that switch rapier's constraint contacts off for every pair the DEM
/// handles (rod on rod, rod on a DEM wall) and forward every other pair to `inner` (your own
/// hooks, `()` by default), so the rest of the app keeps stock rapier.
///
/// Returning `None` from the pair filter keeps the pair in the narrow phase's pair list (that
/// list, fed by the broad phase, is where [`crate::DemPipeline::apply_forces`] finds its
/// candidates) but computes no contact manifold for it. A rod touching a collider that is not
/// a DEM wall keeps rapier's contact: the DEM has no material for it.
///
/// Get one from [`crate::DemPipeline::hooks`] or [`crate::DemPipeline::hooks_with`] and pass
/// it to `PhysicsPipeline::step`.
pub struct DemHooks<'a, H: PhysicsHooks = ()> {
    pub(crate) registry: &'a Registry,
    pub(crate) inner: &'a H,
}

impl<H: PhysicsHooks> PhysicsHooks for DemHooks<'_, H> {
    fn filter_contact_pair(&self, context: &PairFilterContext) -> Option<SolverFlags> {
        if self
            .registry
            .handles_pair(context.collider1, context.collider2)
        {
            None
        } else {
            self.inner.filter_contact_pair(context)
        }
    }

    fn filter_intersection_pair(&self, context: &PairFilterContext) -> bool {
        self.inner.filter_intersection_pair(context)
    }

    fn modify_solver_contacts(&self, context: &mut ContactModificationContext) {
        self.inner.modify_solver_contacts(context)
    }
}

/// Rapier physics hooks for running a rod scene on **stock rapier contacts** (for comparison
/// with the paper's laws): every pair is solved by rapier's constraint solver, and a pair of
/// DEM colliders gets the friction and restitution of its two materials from the pair table
/// (instead of rapier's per-collider combine rules).
pub struct StockHooks<'a> {
    pub(crate) registry: &'a Registry,
    pub(crate) materials: &'a MaterialSet,
}

impl PhysicsHooks for StockHooks<'_> {
    fn filter_contact_pair(&self, _context: &PairFilterContext) -> Option<SolverFlags> {
        Some(SolverFlags::COMPUTE_RIGID_IMPULSES)
    }

    fn modify_solver_contacts(&self, context: &mut ContactModificationContext) {
        let (Some(a), Some(b)) = (
            self.registry.get(context.collider1),
            self.registry.get(context.collider2),
        ) else {
            return;
        };
        let props = self.materials.pair_of(a.material, b.material);
        if let Some(rigid) = context.rigid_mut() {
            *rigid.friction = props.friction;
            *rigid.restitution = props.restitution;
        }
    }
}
