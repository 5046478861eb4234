//! Triangle meshes for walls: [`WallMesh`] (welded vertices and triangles, in metres), read
//! from STL files ([`super::stl`]) or given as buffers, and turned into contact features by
//! [`super::mesh_features`].
//!
//! **Welding.** STL stores each triangle's three corners on their own, so neighbours share
//! corners only by value, and exporters round them (to `f32`, or to a printed precision).
//! Corners closer than the weld tolerance are merged into one vertex: by default
//! [`WELD_TOLERANCE`] (1e-6) times the diagonal of the mesh's bounding box, 16 times the
//! rounding of `f32` coordinates on a mesh around the origin and far below any length a mesh
//! means to model, so that welding does not depend on the mesh's units or scale. Welding uses
//! a hash grid of cells one tolerance wide (each corner looks in the 27 cells around its own),
//! so it costs O(n), not a search over all pairs. A corner joins the first vertex within the
//! tolerance (clusters are not chained).
//!
//! **Dropped triangles.** After welding, a triangle is *degenerate* if two of its corners
//! became one vertex or if it is thinner than the weld tolerance (its smallest height below
//! it: a line at the resolution the mesh is welded to), and a *duplicate* if it has the same
//! three vertices as an earlier one (in either winding). Both are skipped and counted
//! ([`WallMesh::dropped`]) rather than refused: they carry no area, and CAD exports often have
//! a few. A mesh with no triangle left is an error.

use super::stl::parse_stl;
use crate::error::DemError;
use rapier3d_f64::math::Vector;
use std::collections::HashMap;
use std::path::Path;

/// The default weld tolerance, relative to the diagonal of the mesh's bounding box.
pub const WELD_TOLERANCE: f64 = 1e-6;

/// Triangles skipped while a mesh was built.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct DroppedTriangles {
    /// Triangles with two corners welded together or thinner than the weld tolerance.
    pub degenerate: usize,
    /// Triangles with the same three vertices as an earlier one.
    pub duplicate: usize,
}

/// A welded triangle mesh (m): vertices and triangles of vertex indices, counter-clockwise
/// seen from the front (the side the winding's normal points to).
#[derive(Clone, Debug, PartialEq)]
pub struct WallMesh {
    vertices: Vec<Vector>,
    triangles: Vec<[u32; 3]>,
    tolerance: f64,
    dropped: DroppedTriangles,
}

impl WallMesh {
    /// A mesh from vertex and index buffers (m), welded at the default tolerance. Errors name
    /// the vertex or triangle at fault (`mesh.vertices[3]`, `mesh.triangles[7]`).
    pub fn new(vertices: Vec<Vector>, triangles: Vec<[u32; 3]>) -> Result<Self, DemError> {
        for (i, v) in vertices.iter().enumerate() {
            if !v.is_finite() {
                return Err(DemError::invalid(
                    format!("mesh.vertices[{i}]"),
                    format!("{v:?}"),
                    "must be finite (m)",
                ));
            }
        }
        let mut soup = Vec::with_capacity(triangles.len());
        for (t, tri) in triangles.iter().enumerate() {
            let corner = |k: usize| {
                vertices.get(tri[k] as usize).copied().ok_or_else(|| {
                    DemError::invalid(
                        format!("mesh.triangles[{t}]"),
                        format!("{tri:?}"),
                        &format!("indices must be below the {} vertices", vertices.len()),
                    )
                })
            };
            soup.push([corner(0)?, corner(1)?, corner(2)?]);
        }
        Self::from_soup(&soup, None, "mesh")
    }

    /// A mesh from triangles given by their corners (m), welded at `tolerance` (m; `None`:
    /// [`WELD_TOLERANCE`] times the bounding box's diagonal); `what` names the mesh in errors.
    pub fn from_triangles(
        triangles: &[[Vector; 3]],
        tolerance: Option<f64>,
        what: &str,
    ) -> Result<Self, DemError> {
        for (t, tri) in triangles.iter().enumerate() {
            if let Some(c) = tri.iter().position(|v| !v.is_finite()) {
                return Err(DemError::invalid(
                    format!("{what}.triangles[{t}][{c}]"),
                    format!("{:?}", tri[c]),
                    "must be finite (m)",
                ));
            }
        }
        Self::from_soup(triangles, tolerance, what)
    }

    /// Reads an STL file (ASCII or binary), its coordinates times `scale` (metres per file
    /// unit: STL has no units; 1e-3 for a file in millimetres), welded at the default
    /// tolerance. Errors name the file and where in it.
    pub fn read_stl(path: impl AsRef<Path>, scale: f64) -> Result<Self, DemError> {
        let path = path.as_ref();
        let name = path.display().to_string();
        let bytes = std::fs::read(path).map_err(|e| DemError::file(&name, e.to_string()))?;
        Self::parse_stl(&bytes, &name, scale)
    }

    /// An STL file's bytes as a mesh, as [`WallMesh::read_stl`]; `name` names it in errors.
    pub fn parse_stl(bytes: &[u8], name: &str, scale: f64) -> Result<Self, DemError> {
        check_scale(scale, "scale")?;
        let mut soup = parse_stl(bytes, name)?;
        for (t, tri) in soup.iter_mut().enumerate() {
            for c in tri.iter_mut() {
                *c *= scale;
                if !c.is_finite() {
                    return Err(DemError::file(
                        name,
                        format!("triangle {t}: a coordinate times the scale {scale} overflows"),
                    ));
                }
            }
        }
        Self::from_soup(&soup, None, name).map_err(|e| match e {
            DemError::Invalid { reason, .. } => DemError::file(name, reason),
            e => e,
        })
    }

    /// The same mesh with every coordinate times `factor` (> 0), welding unchanged.
    pub fn scaled(mut self, factor: f64) -> Result<Self, DemError> {
        check_scale(factor, "mesh.scale")?;
        for v in &mut self.vertices {
            *v *= factor;
        }
        self.tolerance *= factor;
        Ok(self)
    }

    /// A mesh already welded (vertices, triangles and tolerance of another mesh, e.g. from a
    /// snapshot), taken as it is.
    pub(crate) fn from_welded(
        vertices: Vec<Vector>,
        triangles: Vec<[u32; 3]>,
        tolerance: f64,
    ) -> Self {
        WallMesh {
            vertices,
            triangles,
            tolerance,
            dropped: DroppedTriangles::default(),
        }
    }

    /// The vertices (m).
    pub fn vertices(&self) -> &[Vector] {
        &self.vertices
    }

    /// The triangles, as indices into [`WallMesh::vertices`], counter-clockwise seen from the
    /// front.
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.triangles
    }

    /// The weld tolerance used (m): also the flatness tolerance of its edges.
    pub fn tolerance(&self) -> f64 {
        self.tolerance
    }

    /// The triangles skipped while building it.
    pub fn dropped(&self) -> DroppedTriangles {
        self.dropped
    }

    /// The corners of triangle `t`.
    pub fn corners(&self, t: usize) -> [Vector; 3] {
        self.triangles[t].map(|i| self.vertices[i as usize])
    }

    /// Lower and upper corners of the bounding box (m).
    pub fn bounds(&self) -> (Vector, Vector) {
        bounds(self.vertices.iter().copied())
    }

    fn from_soup(
        soup: &[[Vector; 3]],
        tolerance: Option<f64>,
        what: &str,
    ) -> Result<Self, DemError> {
        if soup.is_empty() {
            return Err(DemError::invalid(
                format!("{what}.triangles"),
                0,
                "a mesh needs at least one triangle",
            ));
        }
        let (lo, hi) = bounds(soup.iter().flatten().copied());
        let tolerance = match tolerance {
            Some(t) if t >= 0.0 && t.is_finite() => t,
            Some(t) => {
                return Err(DemError::invalid(
                    format!("{what}.weld_tolerance"),
                    t,
                    "must be a length >= 0 in metres",
                ))
            }
            None => WELD_TOLERANCE * (hi - lo).length(),
        };
        let mut welder = Welder::new(lo, tolerance);
        let mut triangles = Vec::with_capacity(soup.len());
        let mut dropped = DroppedTriangles::default();
        for tri in soup {
            let ids = tri.map(|c| welder.vertex(c));
            let [a, b, c] = ids.map(|i| welder.vertices[i as usize]);
            let welded = ids[0] == ids[1] || ids[1] == ids[2] || ids[0] == ids[2];
            if welded || is_degenerate(a, b, c, tolerance) {
                dropped.degenerate += 1;
            } else {
                triangles.push(ids);
            }
        }
        // duplicates: the same vertex set, found by sorting (not by comparing all pairs)
        let mut keys: Vec<([u32; 3], usize)> = triangles
            .iter()
            .enumerate()
            .map(|(t, tri)| {
                let mut k = *tri;
                k.sort_unstable();
                (k, t)
            })
            .collect();
        keys.sort_unstable();
        let mut keep = vec![true; triangles.len()];
        for w in keys.windows(2) {
            if w[0].0 == w[1].0 {
                keep[w[1].1] = false; // the later of the two (sorted by index within a key)
                dropped.duplicate += 1;
            }
        }
        let mut kept = keep.iter();
        triangles.retain(|_| *kept.next().unwrap_or(&false));
        if triangles.is_empty() {
            return Err(DemError::invalid(
                format!("{what}.triangles"),
                soup.len(),
                "every triangle is degenerate (zero area at the weld tolerance) or a duplicate",
            ));
        }
        // only the vertices of kept triangles, in their first use's order
        let mut index = vec![u32::MAX; welder.vertices.len()];
        let mut vertices = Vec::new();
        for tri in &mut triangles {
            for i in tri.iter_mut() {
                if index[*i as usize] == u32::MAX {
                    index[*i as usize] = vertices.len() as u32;
                    vertices.push(welder.vertices[*i as usize]);
                }
                *i = index[*i as usize];
            }
        }
        Ok(WallMesh {
            vertices,
            triangles,
            tolerance,
            dropped,
        })
    }
}

fn check_scale(scale: f64, field: &str) -> Result<(), DemError> {
    if scale > 0.0 && scale.is_finite() {
        Ok(())
    } else {
        Err(DemError::invalid(
            field,
            scale,
            "must be a positive number of metres per unit",
        ))
    }
}

/// A triangle is degenerate when its smallest height (twice its area over its longest side)
/// is at most `tolerance`, or it has no area at all.
fn is_degenerate(a: Vector, b: Vector, c: Vector, tolerance: f64) -> bool {
    let twice_area = (b - a).cross(c - a).length();
    let longest = (b - a).length().max((c - b).length()).max((a - c).length());
    !(twice_area > 0.0 && twice_area > tolerance * longest)
}

fn bounds(points: impl Iterator<Item = Vector>) -> (Vector, Vector) {
    let (mut lo, mut hi) = (
        Vector::splat(f64::INFINITY),
        Vector::splat(f64::NEG_INFINITY),
    );
    for p in points {
        lo = lo.min(p);
        hi = hi.max(p);
    }
    (lo, hi)
}

/// Merges points within a tolerance through a hash grid of cells that wide.
struct Welder {
    origin: Vector,
    cell: f64,
    tolerance_sq: f64,
    grid: HashMap<[i64; 3], Vec<u32>>,
    vertices: Vec<Vector>,
}

impl Welder {
    fn new(origin: Vector, tolerance: f64) -> Self {
        Welder {
            origin,
            cell: tolerance,
            tolerance_sq: tolerance * tolerance,
            grid: HashMap::new(),
            vertices: Vec::new(),
        }
    }

    fn key(&self, p: Vector) -> [i64; 3] {
        if self.cell > 0.0 {
            // cells of one tolerance; the mesh spans about 1/WELD_TOLERANCE of them by default,
            // and `as` saturates for a tiny explicit tolerance, which only merges less
            let q = (p - self.origin) / self.cell;
            [q.x.floor() as i64, q.y.floor() as i64, q.z.floor() as i64]
        } else {
            [
                p.x.to_bits() as i64,
                p.y.to_bits() as i64,
                p.z.to_bits() as i64,
            ]
        }
    }

    /// The index of the vertex `p` welds to, new if none is within the tolerance.
    fn vertex(&mut self, p: Vector) -> u32 {
        let key = self.key(p);
        if self.cell > 0.0 {
            for dx in -1..=1 {
                for dy in -1..=1 {
                    for dz in -1..=1 {
                        let k = [
                            key[0].saturating_add(dx),
                            key[1].saturating_add(dy),
                            key[2].saturating_add(dz),
                        ];
                        if let Some(ids) = self.grid.get(&k) {
                            for &i in ids {
                                if (self.vertices[i as usize] - p).length_squared()
                                    <= self.tolerance_sq
                                {
                                    return i;
                                }
                            }
                        }
                    }
                }
            }
        } else if let Some(ids) = self.grid.get(&key) {
            if let Some(&i) = ids.iter().find(|&&i| self.vertices[i as usize] == p) {
                return i;
            }
        }
        let i = self.vertices.len() as u32;
        self.vertices.push(p);
        self.grid.entry(key).or_default().push(i);
        i
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two triangles of a unit square, their shared corners 1e-9 apart (well under the
    /// tolerance of 1.4e-6), a third that repeats the first in reverse, and a sliver
    /// thinner than the tolerance.
    #[test]
    fn near_corners_weld_and_repeats_are_dropped() {
        let e = 1e-9;
        let soup = [
            [Vector::ZERO, Vector::X, Vector::new(1.0, 1.0, 0.0)],
            [
                Vector::new(e, 0.0, 0.0),
                Vector::new(1.0, 1.0 + e, 0.0),
                Vector::Y,
            ],
            [Vector::new(1.0, 1.0, 0.0), Vector::X, Vector::ZERO],
            [Vector::ZERO, Vector::X, Vector::new(0.5, 1e-7, 0.0)], // a sliver
        ];
        let m = WallMesh::from_triangles(&soup, None, "m").unwrap();
        assert_eq!(m.vertices().len(), 4, "{:?}", m.vertices());
        assert_eq!(m.triangles().len(), 2);
        assert_eq!(
            m.dropped(),
            DroppedTriangles {
                degenerate: 1,
                duplicate: 1
            }
        );
        assert_eq!(m.triangles()[1][0], m.triangles()[0][0]);
    }
}
