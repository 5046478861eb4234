//! A uniform grid of rod centres for the overlap test of random sequential addition: cells at
//! least as wide as the largest reach between two rods (half extents plus the clearance), so
//! that every rod a candidate could touch has its centre in one of the 27 cells around the
//! candidate's. One test costs O(rods per cell), independent of the number of rods.

use crate::contact::geometry::{closest_axis_parameters, RodAxis};
use rapier3d_f64::math::Vector;

/// Above this many cells the cells are made wider (the grid stays a few tens of MB at most).
const MAX_CELLS: usize = 1 << 22;

/// Marks an empty cell or the end of a cell's chain.
const NONE: u32 = u32::MAX;

/// Rod centres binned in cells; each cell is a chain through `next` (no allocation per rod
/// once the buffers have grown).
#[derive(Clone, Debug, Default)]
pub struct RodGrid {
    origin: Vector,
    cell: f64,
    dims: [usize; 3],
    heads: Vec<u32>,
    next: Vec<u32>,
    rods: Vec<RodAxis>,
}

impl RodGrid {
    /// Empties the grid and lays cells of at least `reach` (m) over `[lo, hi]` grown by one
    /// cell; rods whose centres fall outside are left out by [`RodGrid::insert`] (they can
    /// touch no rod centred in `[lo, hi]`).
    pub fn reset(&mut self, lo: Vector, hi: Vector, reach: f64) {
        let span = hi - lo;
        let mut cell = reach.max(1e-300);
        let count = |cell: f64| {
            let d = |x: f64| (x / cell).floor() as usize + 3;
            (d(span.x), d(span.y), d(span.z))
        };
        let (mut nx, mut ny, mut nz) = count(cell);
        let total = nx as f64 * ny as f64 * nz as f64;
        if total > MAX_CELLS as f64 {
            cell *= (total / MAX_CELLS as f64).cbrt() * 1.01;
            (nx, ny, nz) = count(cell);
        }
        self.origin = lo - Vector::splat(cell);
        self.cell = cell;
        self.dims = [nx, ny, nz];
        self.heads.clear();
        self.heads.resize(nx * ny * nz, NONE);
        self.next.clear();
        self.rods.clear();
    }

    fn cell_of(&self, p: Vector) -> Option<[usize; 3]> {
        let q = (p - self.origin) / self.cell;
        let mut c = [0; 3];
        for k in 0..3 {
            if !(q[k] >= 0.0 && q[k] < self.dims[k] as f64) {
                return None;
            }
            c[k] = q[k] as usize;
        }
        Some(c)
    }

    /// Adds a rod; whether its centre lies within the grid (otherwise it is left out).
    pub fn insert(&mut self, rod: RodAxis) -> bool {
        let Some([x, y, z]) = self.cell_of(rod.center) else {
            return false;
        };
        let c = (z * self.dims[1] + y) * self.dims[0] + x;
        self.next.push(self.heads[c]);
        self.heads[c] = self.rods.len() as u32;
        self.rods.push(rod);
        true
    }

    /// Number of rods in the grid.
    pub fn len(&self) -> usize {
        self.rods.len()
    }

    /// Whether the grid holds no rod.
    pub fn is_empty(&self) -> bool {
        self.rods.is_empty()
    }

    /// Whether `rod` comes closer than `clearance` (m) to a rod of the grid. `rod`'s centre
    /// must lie within the grid's `[lo, hi]`.
    pub fn overlaps(&self, rod: &RodAxis, clearance: f64) -> bool {
        let Some(c) = self.cell_of(rod.center) else {
            return false;
        };
        let [nx, ny, nz] = self.dims;
        for z in c[2].saturating_sub(1)..(c[2] + 2).min(nz) {
            for y in c[1].saturating_sub(1)..(c[1] + 2).min(ny) {
                for x in c[0].saturating_sub(1)..(c[0] + 2).min(nx) {
                    let mut k = self.heads[(z * ny + y) * nx + x];
                    while k != NONE {
                        if too_close(rod, &self.rods[k as usize], clearance) {
                            return true;
                        }
                        k = self.next[k as usize];
                    }
                }
            }
        }
        false
    }
}

/// Whether two rods are closer than `clearance` (m): their axis segments closer than
/// `r1 + r2 + clearance`.
pub fn too_close(a: &RodAxis, b: &RodAxis, clearance: f64) -> bool {
    let reach = a.half_length + a.radius + b.half_length + b.radius + clearance;
    if (a.center - b.center).length_squared() >= reach * reach {
        return false;
    }
    let (s, t) = closest_axis_parameters(a, b);
    let gap = a.radius + b.radius + clearance;
    (a.point(s) - b.point(t)).length_squared() < gap * gap
}
