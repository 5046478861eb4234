//! Coordination number from the contact list.

use super::RodState;
use crate::app::region::Region;
use crate::pipeline::{ContactOther, ContactRecord};

/// Contacts per rod over the rods whose centre is in the region.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Coordination {
    /// Rods counted.
    pub rods: usize,
    /// Mean number of rod-rod contacts per rod (each contact counts for both its rods).
    pub rod_contacts: f64,
    /// Mean number of rod-wall contacts per rod.
    pub wall_contacts: f64,
}

impl Coordination {
    /// Rod and wall contacts together, per rod.
    pub fn total(&self) -> f64 {
        self.rod_contacts + self.wall_contacts
    }
}

/// The coordination of the rods whose centre is in the region, counting the records whose
/// normal force exceeds `min_normal_force` (N; 0 keeps every loaded contact). `in_region` is
/// a scratch buffer (one flag per rod index), kept by the caller to avoid an allocation.
pub fn coordination(
    rods: &[RodState],
    contacts: &[ContactRecord],
    region: &Region,
    min_normal_force: f64,
    in_region: &mut Vec<bool>,
) -> Coordination {
    let size = rods.iter().map(|r| r.index + 1).max().unwrap_or(0);
    in_region.clear();
    in_region.resize(size, false);
    let mut n = 0;
    for r in rods {
        if region.contains(r.axis.center) {
            in_region[r.index] = true;
            n += 1;
        }
    }
    let inside = |i: u32| in_region.get(i as usize).copied().unwrap_or(false);
    let (mut rod_ends, mut wall) = (0usize, 0usize);
    for c in contacts
        .iter()
        .filter(|c| c.forces.normal_force > min_normal_force)
    {
        match c.other {
            ContactOther::Rod(j) => {
                rod_ends += inside(c.rod1) as usize + inside(j) as usize;
            }
            ContactOther::Wall(..) => wall += inside(c.rod1) as usize,
        }
    }
    if n == 0 {
        return Coordination::default();
    }
    Coordination {
        rods: n,
        rod_contacts: rod_ends as f64 / n as f64,
        wall_contacts: wall as f64 / n as f64,
    }
}
