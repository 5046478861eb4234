//! Which colliders the DEM owns: rods and walls, looked up by collider index in O(1).

use crate::material::MaterialId;
use crate::rod::RodShape;
use rapier3d_f64::dynamics::RigidBodyHandle;
use rapier3d_f64::geometry::ColliderHandle;

/// What a DEM collider is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum EntityKind {
    /// A rod, with its index in the pipeline's rod list.
    Rod { shape: RodShape, index: u32 },
    /// A wall, with its index in the pipeline's wall list.
    Wall { index: u32 },
}

/// A collider the DEM owns.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Entity {
    pub collider: ColliderHandle,
    pub body: Option<RigidBodyHandle>,
    pub material: MaterialId,
    pub kind: EntityKind,
}

/// DEM colliders by collider arena index (the handle's generation is checked).
#[derive(Clone, Debug, Default)]
pub(crate) struct Registry {
    by_index: Vec<Option<Entity>>,
}

impl Registry {
    pub fn insert(&mut self, entity: Entity) {
        let i = entity.collider.into_raw_parts().0 as usize;
        if self.by_index.len() <= i {
            self.by_index.resize(i + 1, None);
        }
        self.by_index[i] = Some(entity);
    }

    /// Forgets a collider (its rod or wall was removed).
    pub fn remove(&mut self, collider: ColliderHandle) {
        let i = collider.into_raw_parts().0 as usize;
        if self
            .by_index
            .get(i)
            .is_some_and(|e| e.is_some_and(|e| e.collider == collider))
        {
            self.by_index[i] = None;
        }
    }

    #[inline]
    pub fn get(&self, collider: ColliderHandle) -> Option<&Entity> {
        self.by_index
            .get(collider.into_raw_parts().0 as usize)?
            .as_ref()
            .filter(|e| e.collider == collider)
    }

    /// Whether the DEM computes this pair's contact: both colliders are DEM colliders and at
    /// least one is a rod.
    pub fn handles_pair(&self, c1: ColliderHandle, c2: ColliderHandle) -> bool {
        match (self.get(c1), self.get(c2)) {
            (Some(a), Some(b)) => {
                matches!(a.kind, EntityKind::Rod { .. }) || matches!(b.kind, EntityKind::Rod { .. })
            }
            _ => false,
        }
    }
}
