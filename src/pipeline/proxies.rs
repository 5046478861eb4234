//! Rod colliders under the neighbour list: in rapier's scene for its queries and for the app's
//! own colliders, without costing rapier a broad-phase update per rod per step.
//!
//! A collider attached to a moving body is moved by rapier after every step, and each move
//! updates its broad-phase leaf: about a quarter of a 1000-rod step when nothing else needs
//! the rods' colliders (measured, `examples/bench.rs`). So a rod's collider is a **proxy**
//! while the rod is far from every collider that is not the DEM's: a parentless collider that
//! the DEM moves to the rod only when some proxy's rod has moved its axis ends more than the
//! tolerance (half the skin) from it, and then with every proxy more than half the tolerance
//! behind (in batches: each step in which any collider moves costs rapier a broad-phase
//! pass), in collision groups that make no pair with anything. Rapier's
//! queries (ray casts, shape casts, intersection tests, which ignore collision groups unless
//! the query sets them) see the rod within that tolerance. A rod that comes within reach of
//! one of the app's own colliders (checked at every neighbour-list build, and whenever such a
//! collider has moved by half the skin or colliders were added) gets its collider **attached**
//! to its body again, in groups that meet the app's colliders: rapier's contacts act between
//! them as in any rapier app. The body carries the rod's mass, so attaching and detaching do
//! not change it.

use crate::neighbors::NeighborList;
use crate::pipeline::RodEntry;
use crate::registry::Registry;
use crate::DEM_GROUP;
use rapier3d_f64::dynamics::RigidBodySet;
use rapier3d_f64::geometry::{ColliderHandle, ColliderSet, Group, InteractionGroups};
use rapier3d_f64::math::Vector;
use rapier3d_f64::parry::bounding_volume::{Aabb, BoundingVolume};

/// Groups of a proxy: member of the DEM group, meets nothing.
pub(crate) fn proxy_groups() -> InteractionGroups {
    InteractionGroups::new(DEM_GROUP, Group::NONE, Default::default())
}

/// Groups of an attached rod collider or a DEM wall: meets every collider but the DEM's.
pub(crate) fn dem_groups() -> InteractionGroups {
    InteractionGroups::new(
        DEM_GROUP,
        Group::ALL.difference(DEM_GROUP),
        Default::default(),
    )
}

/// The proxies' bookkeeping.
#[derive(Clone, Debug, Default)]
pub(crate) struct Proxies {
    /// Whether each rod's collider is attached to its body.
    attached: Vec<bool>,
    /// Each proxy's axis end points when it was last moved.
    synced: Vec<[Vector; 2]>,
    /// The rods found (by [`Proxies::note`], in the pass that reads the poses) to have moved
    /// more than half the tolerance from their proxies this step, in index order; room for
    /// every rod is reserved, so noting never allocates.
    pending: Vec<u32>,
    /// Whether one of them has moved more than the whole tolerance: the noted proxies are
    /// moved this step.
    due: bool,
    /// The app's colliders that can move, and their boxes at the last check.
    moving: Vec<(ColliderHandle, Aabb)>,
    /// How many colliders the set held at the last check.
    known_colliders: usize,
    /// Rods near an app collider, at the last check (scratch).
    near: Vec<bool>,
}

impl Proxies {
    /// Makes room for one more rod, whose collider starts as a proxy at `ends`.
    pub fn add_rod(&mut self, ends: [Vector; 2]) {
        self.attached.push(false);
        self.synced.push(ends);
        self.pending
            .reserve(self.synced.len().saturating_sub(self.pending.len()));
        self.near.push(false);
        self.known_colliders = usize::MAX; // re-check at the next step
    }

    /// Whether rod `i`'s collider is attached to its body.
    pub fn is_attached(&self, i: usize) -> bool {
        self.attached[i]
    }

    /// Notes rod `i` for [`Proxies::sync`] if its proxy is detached and its axis ends `now`
    /// are more than half of `tolerance` (m) from the proxy's, and makes the sync due if
    /// they are more than the whole of it. Called for each rod by the pass that reads the
    /// poses, so that the sync needs no pass over the rods of its own.
    #[inline]
    pub fn note(&mut self, i: usize, now: &[Vector; 2], tolerance: f64) {
        if self.attached[i] {
            return;
        }
        let was = self.synced[i];
        let lag = (
            (now[0] - was[0]).length_squared(),
            (now[1] - was[1]).length_squared(),
        );
        let half_sq = 0.25 * tolerance * tolerance;
        if lag.0 <= half_sq && lag.1 <= half_sq {
            return;
        }
        self.pending.push(i as u32);
        let limit = tolerance * tolerance;
        if !(lag.0 <= limit && lag.1 <= limit) {
            self.due = true;
        }
    }

    /// On a step where a proxy has fallen more than the tolerance behind, moves every noted
    /// proxy (more than half of it behind; those still detached: an attachment may have
    /// changed since) to its body's pose; forgets the notes.
    ///
    /// In batches because a step in which colliders move costs rapier a broad-phase pass: on
    /// the 1000-rod gas of `examples/bench.rs`, moved one at a time the proxies cost rapier's
    /// step about 5 µs of its 113 µs (measured against never moving them), in batches about
    /// 1 µs. Moving at half the tolerance the proxies that are due soon makes the next due
    /// step at least half the tolerance of travel away, and no proxy is ever more than the
    /// tolerance behind, as before.
    pub fn sync(
        &mut self,
        rods: &[RodEntry],
        ends: &[[Vector; 2]],
        bodies: &RigidBodySet,
        colliders: &mut ColliderSet,
    ) {
        if !std::mem::take(&mut self.due) {
            self.pending.clear();
            return;
        }
        for &i in &self.pending {
            let i = i as usize;
            if self.attached[i] {
                continue;
            }
            let (Some(rb), Some(co)) = (
                bodies.get(rods[i].handle.body),
                colliders.get_mut(rods[i].handle.collider),
            ) else {
                continue;
            };
            co.set_position(*rb.position());
            self.synced[i] = ends[i];
        }
        self.pending.clear();
    }

    /// Whether the app's colliders changed enough since the last check that attachments must
    /// be decided again: colliders added or removed, or one that can move moved by more than
    /// `tolerance` (m).
    pub fn app_changed(&self, colliders: &ColliderSet, tolerance: f64) -> bool {
        if colliders.len() != self.known_colliders {
            return true;
        }
        self.moving.iter().any(|(h, was)| {
            colliders.get(*h).is_none_or(|c| {
                let now = c.compute_aabb();
                (now.mins - was.mins).abs().max_element() > tolerance
                    || (now.maxs - was.maxs).abs().max_element() > tolerance
            })
        })
    }

    /// Attaches the colliders of rods within `reach` (m) of an app collider and detaches the
    /// others. `list` holds the rods' bounding-volume tree of the last build.
    #[allow(clippy::too_many_arguments)]
    pub fn update_attachments(
        &mut self,
        rods: &[RodEntry],
        registry: &Registry,
        list: &NeighborList,
        bodies: &mut RigidBodySet,
        colliders: &mut ColliderSet,
        reach: f64,
    ) {
        self.near.iter_mut().for_each(|n| *n = false);
        self.moving.clear();
        for (handle, co) in colliders.iter() {
            if registry.get(handle).is_some() || !co.is_enabled() {
                continue;
            }
            let aabb = co.compute_aabb();
            if co
                .parent()
                .and_then(|p| bodies.get(p))
                .is_some_and(|b| !b.is_fixed())
            {
                self.moving.push((handle, aabb));
            }
            let near = &mut self.near;
            list.rods_in(&aabb.loosened(reach), |i| near[i] = true);
        }
        self.known_colliders = colliders.len();
        for (i, rod) in rods.iter().enumerate() {
            if self.near[i] == self.attached[i] || bodies.get(rod.handle.body).is_none() {
                continue;
            }
            let (handle, body) = (rod.handle.collider, rod.handle.body);
            if self.near[i] {
                colliders.set_parent(handle, Some(body), bodies);
                if let Some(co) = colliders.get_mut(handle) {
                    co.set_collision_groups(dem_groups());
                }
            } else {
                colliders.set_parent(handle, None, bodies);
                let pose = *bodies[body].position();
                if let Some(co) = colliders.get_mut(handle) {
                    co.set_collision_groups(proxy_groups());
                    co.set_position(pose);
                }
                let axis = pose.rotation * Vector::Z;
                let h = 0.5 * rod.shape.length;
                self.synced[i] = [pose.translation - axis * h, pose.translation + axis * h];
            }
            self.attached[i] = self.near[i];
        }
    }
}
