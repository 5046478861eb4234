//! A triangle mesh as contact features ([`WallGeometry`]): what each face, edge and vertex of
//! a mesh carries, so that the regions of [`crate::contact::geometry::features`] tile the
//! space around the surface with no gap and no double count.
//!
//! **Faces.** One triangle, one [`Face`]: its three corners, the normal of its winding
//! (counter-clockwise seen from the front). A mesh is **two-sided** by default
//! ([`MeshSides::TwoSided`]): STL orientation cannot be trusted, and a sheet (a baffle, a
//! silo wall) is touched from both sides; the face's normal then turns to the rod's side.
//! [`MeshSides::OneSided`] trusts the winding: rods touch each triangle from its front only.
//!
//! **Edges.** Sides are grouped by their two vertices (by sorting, not by comparing pairs).
//! Around an edge shared by k triangles, the triangles are ordered by the angle of their
//! half-planes about the edge line, and each of the k wedges of free space between two
//! consecutive ones is classified by its opening angle ω:
//!
//! - **flat** (ω ≈ 180°): the two triangles are one plane. They get no edge; their shared
//!   side is closed on the triangle of lower index only (a rod end on it counts once) and
//!   marked [`FaceEdge::continued`] (a cap crossing it is handed over, not faded out). Both
//!   sides are replaced by one plane, the bisector of the two triangles' side planes (each
//!   weighted by its triangle's height over the edge, so a sliver follows its big
//!   neighbour), with opposite normals through one point: the two prisms then meet exactly
//!   (`(p - q)·b` and `(p - q)·(-b)` are exact negatives), with no gap in which a rod's end
//!   would fall through and no overlap, even where the two triangles' planes differ by the
//!   flatness tolerance; a rod lying exactly along the side belongs to the closed one.
//! - **convex** (ω > 180°): an [`Edge`] with the two triangles' inward side normals; its
//!   region is the part of the wedge outside both prisms.
//! - **concave** (ω < 180°): nothing; both prisms cover the wedge, a rod in the corner
//!   touches both faces.
//!
//! A side of one triangle only (a boundary, an orifice's rim) gets an edge with one face. For
//! a two-sided mesh every wedge counts, so a fold that is concave on one side gets its edge
//! for the other; for a one-sided one only wedges that both triangles face into (the others
//! are inside the solid). **Flatness** is a distance, not an angle: a wedge is flat when the
//! far corner of the narrower of its two triangles lies within the mesh's tolerance
//! ([`WallMesh::tolerance`], the weld tolerance) of the other's plane, i.e. when the surface
//! departs from a plane by less than the resolution the mesh is welded to. An angle would
//! call a sliver of a flat CAD face (whose normal `f32` rounding tilts by its height over its
//! length) a crease, and put a spurious edge across a flat face.
//!
//! **Non-manifold edges** (three or more triangles: a baffle standing on a floor) follow the
//! same rule, wedge by wedge: a T-junction's two floor triangles are flat under the floor and
//! meet the baffle in two concave corners above. A side is paired as flat at most once.
//!
//! **Vertices.** A vertex that ends at least one edge feature gets a [`Vertex`] when some
//! space has it as its nearest point of the surface: the normal cone `{x: x·d <= 0}` over
//! the directions `d` of *all* the mesh edges leaving it (not only the edge features: at an
//! orifice's corner, where the floor turns by 270°, the two rim edges alone would give the
//! vertex a quadrant of the floor that the floor's own faces already carry). The cone is
//! found from the point of the edge directions' convex hull nearest the origin (parry's GJK):
//! none (the origin in the hull: a saddle, a straight rim, a reflex corner) or one whose
//! cone is narrower than 1e-9 rad (rounding) gives no vertex. The vertex keeps the cone's
//! extreme directions, at most [`MAX_VERTEX_EDGES`]; a vertex with more (the tip of a finely
//! tessellated cone) keeps eight spread around it, its region then a little larger.

use super::mesh::WallMesh;
use super::WallGeometry;
use crate::contact::geometry::features::MAX_VERTEX_EDGES;
use crate::contact::geometry::{Edge, Face, FaceEdge, Vertex};
use crate::error::DemError;
use rapier3d_f64::math::{Pose, Vector};
use rapier3d_f64::parry::query::gjk::{project_origin, CsoPoint, VoronoiSimplex};
use rapier3d_f64::parry::shape::SupportMap;
use std::f64::consts::{FRAC_PI_2, PI, TAU};

/// From which sides rods touch a mesh.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum MeshSides {
    /// Both sides of every triangle (the default: STL orientation cannot be trusted).
    #[default]
    TwoSided,
    /// The front of each triangle only (counter-clockwise seen from the front); the winding
    /// must be consistent across every edge of two triangles.
    OneSided,
}

/// The narrowest vertex cone kept (rad): narrower ones come from rounding.
const MIN_VERTEX_CONE: f64 = 1e-9;

/// One triangle around an edge.
#[derive(Clone, Copy, Debug)]
struct Around {
    triangle: usize,
    side: usize,
    /// Inward side normal at the edge.
    inward: Vector,
    /// Height of the triangle's far corner over the edge (m).
    height: f64,
    /// Angle of its half-plane about the edge (rad, [0, 2π)).
    angle: f64,
}

/// The contact features of `mesh` (its frame), rods touching it from `sides`.
pub fn mesh_geometry(mesh: &WallMesh, sides: MeshSides) -> Result<WallGeometry, DemError> {
    let v = mesh.vertices();
    let triangles = mesh.triangles();
    let two_sided = sides == MeshSides::TwoSided;
    let mut faces: Vec<Face> = (0..triangles.len())
        .map(|t| {
            let [a, b, c] = mesh.corners(t);
            let mut f = Face::polygon(&[a, b, c], (b - a).cross(c - a).normalize());
            f.two_sided = two_sided;
            f
        })
        .collect();
    // every side, keyed by its vertices in increasing order
    let mut sides_by_edge: Vec<(u32, u32, u32, u8)> = Vec::with_capacity(3 * triangles.len());
    for (t, tri) in triangles.iter().enumerate() {
        for s in 0..3 {
            let (a, b) = (tri[s], tri[(s + 1) % 3]);
            sides_by_edge.push((a.min(b), a.max(b), t as u32, s as u8));
        }
    }
    sides_by_edge.sort_unstable();
    let mut geometry = WallGeometry::default();
    let mut ends_feature = vec![false; v.len()];
    let mut paired = vec![[false; 3]; triangles.len()];
    let mut around: Vec<Around> = Vec::new();
    for group in sides_by_edge.chunk_by(|x, y| (x.0, x.1) == (y.0, y.1)) {
        let (lo, hi) = (group[0].0 as usize, group[0].1 as usize);
        let (q, end) = (v[lo], v[hi]);
        if let [(_, _, t, s)] = group {
            let inward = faces[*t as usize].boundary[*s as usize].inward;
            geometry.edges.push(Edge::new(q, end, &[inward]));
            ends_feature[lo] = true;
            ends_feature[hi] = true;
            continue;
        }
        if !two_sided {
            check_winding(group, triangles)?;
        }
        let e = (end - q).normalize();
        around.clear();
        for &(_, _, t, s) in group {
            let (t, s) = (t as usize, s as usize);
            let inward = faces[t].boundary[s].inward;
            let far = mesh.corners(t)[(s + 2) % 3];
            around.push(Around {
                triangle: t,
                side: s,
                inward,
                height: (far - q).dot(inward),
                angle: 0.0,
            });
        }
        let u = around[0].inward;
        let w = e.cross(u);
        for (k, a) in around.iter_mut().enumerate() {
            if k > 0 {
                let angle = a.inward.dot(w).atan2(a.inward.dot(u));
                a.angle = if angle < 0.0 { angle + TAU } else { angle };
            }
        }
        around.sort_by(|a, b| a.angle.total_cmp(&b.angle));
        let k = around.len();
        for j in 0..k {
            let (a, b) = (around[j], around[(j + 1) % k]);
            let opening = if j + 1 < k {
                b.angle - a.angle
            } else {
                TAU - a.angle + b.angle
            };
            // the wedge turns from a's half-plane about e to b's: in a one-sided mesh it is
            // free space if both fronts face into it
            let faces_in = |x: &Around, sign: f64| {
                faces[x.triangle].normal.dot(e.cross(x.inward)) * sign > 0.0
            };
            let free = two_sided || (faces_in(&a, 1.0) && faces_in(&b, -1.0));
            if !free {
                continue;
            }
            let departure = opening - PI;
            let flat = departure.abs() < FRAC_PI_2
                && a.height.min(b.height) * departure.sin().abs() <= mesh.tolerance();
            if flat {
                if !paired[a.triangle][a.side] && !paired[b.triangle][b.side] {
                    paired[a.triangle][a.side] = true;
                    paired[b.triangle][b.side] = true;
                    let plane = a.inward * a.height - b.inward * b.height;
                    let plane = (plane - e * plane.dot(e)).normalize();
                    for (x, inward, closed) in [
                        (a, plane, a.triangle < b.triangle),
                        (b, -plane, b.triangle < a.triangle),
                    ] {
                        // one point for both: the two planes are then exactly one
                        faces[x.triangle].boundary[x.side] = FaceEdge {
                            point: q,
                            inward,
                            closed,
                            continued: true,
                        };
                    }
                }
            } else if opening > PI {
                geometry
                    .edges
                    .push(Edge::new(q, end, &[a.inward, b.inward]));
                ends_feature[lo] = true;
                ends_feature[hi] = true;
            }
        }
    }
    geometry.vertices = mesh_vertices(v, &sides_by_edge, &ends_feature);
    geometry.faces = faces;
    Ok(geometry)
}

/// In a one-sided mesh, two triangles sharing an edge must run along it in opposite
/// directions (a consistent winding); three or more are not checked (no orientation is
/// consistent around a T-junction), their wedges decide.
fn check_winding(group: &[(u32, u32, u32, u8)], triangles: &[[u32; 3]]) -> Result<(), DemError> {
    if let [(lo, hi, t1, s1), (_, _, t2, s2)] = group {
        let forward = |t: u32, s: u8| triangles[t as usize][s as usize] == *lo;
        if forward(*t1, *s1) == forward(*t2, *s2) {
            return Err(DemError::invalid(
                format!("mesh.triangles[{t2}]"),
                format!("{:?}", triangles[*t2 as usize]),
                &format!(
                    "is wound against triangle {t1} across their edge ({lo}, {hi}): a one-sided \
                     mesh needs a consistent winding (or make it two-sided)"
                ),
            ));
        }
    }
    Ok(())
}

/// The vertices that end an edge feature and have a normal cone, with its extreme directions.
fn mesh_vertices(
    v: &[Vector],
    sides_by_edge: &[(u32, u32, u32, u8)],
    ends_feature: &[bool],
) -> Vec<Vertex> {
    // every mesh edge leaving each vertex, found by sorting
    let mut leaving: Vec<(u32, u32)> = Vec::new();
    for group in sides_by_edge.chunk_by(|x, y| (x.0, x.1) == (y.0, y.1)) {
        let (a, b) = (group[0].0, group[0].1);
        if ends_feature[a as usize] {
            leaving.push((a, b));
        }
        if ends_feature[b as usize] {
            leaving.push((b, a));
        }
    }
    leaving.sort_unstable();
    let mut vertices = Vec::new();
    let mut directions = Vec::new();
    for group in leaving.chunk_by(|x, y| x.0 == y.0) {
        let p = v[group[0].0 as usize];
        directions.clear();
        directions.extend(group.iter().map(|&(_, b)| (v[b as usize] - p).normalize()));
        if let Some(away) = normal_cone(&directions) {
            vertices.push(Vertex::new(p, &away));
        }
    }
    vertices
}

/// Unit vectors as a point cloud for GJK.
struct Directions<'a>(&'a [Vector]);

impl SupportMap for Directions<'_> {
    fn local_support_point(&self, dir: Vector) -> Vector {
        self.0
            .iter()
            .copied()
            .max_by(|a, b| a.dot(dir).total_cmp(&b.dot(dir)))
            .unwrap_or(Vector::ZERO)
    }
}

/// The extreme directions (at most [`MAX_VERTEX_EDGES`]) of the cone spanned by the unit
/// `directions`, if it is pointed (all of them strictly within a half-space by more than
/// [`MIN_VERTEX_CONE`]), else `None`.
fn normal_cone(directions: &[Vector]) -> Option<Vec<Vector>> {
    let first = *directions.first()?;
    let mut simplex = VoronoiSimplex::new();
    simplex.reset(CsoPoint::single_point(first));
    let nearest = project_origin(&Pose::IDENTITY, &Directions(directions), &mut simplex)?;
    let inside = -nearest.try_normalize()?; // strictly inside the normal cone
    let margin = directions
        .iter()
        .map(|d| -d.dot(inside))
        .fold(f64::INFINITY, f64::min);
    if margin <= MIN_VERTEX_CONE {
        return None;
    }
    // the extreme directions (the others add no constraint): the hull of their central
    // projections onto a plane across the cone
    let (x, y) = inside.any_orthonormal_pair();
    let projected: Vec<[f64; 2]> = directions
        .iter()
        .map(|d| {
            let h = -d.dot(inside);
            [d.dot(x) / h, d.dot(y) / h]
        })
        .collect();
    let hull = convex_hull_2d(&projected);
    let keep = if hull.len() > MAX_VERTEX_EDGES {
        (0..MAX_VERTEX_EDGES)
            .map(|j| hull[j * hull.len() / MAX_VERTEX_EDGES])
            .collect()
    } else {
        hull
    };
    Some(keep.into_iter().map(|i| directions[i]).collect())
}

/// Indices of the corners of the convex hull of `points`, counter-clockwise, without points
/// on its sides (Andrew's monotone chain).
fn convex_hull_2d(points: &[[f64; 2]]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..points.len()).collect();
    order.sort_by(|&i, &j| {
        (points[i][0], points[i][1])
            .partial_cmp(&(points[j][0], points[j][1]))
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    if order.len() < 3 {
        return order;
    }
    let cross = |o: usize, a: usize, b: usize| {
        let (o, a, b) = (points[o], points[a], points[b]);
        (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
    };
    let mut hull: Vec<usize> = Vec::with_capacity(2 * order.len());
    let chain = |points: &mut dyn Iterator<Item = usize>, hull: &mut Vec<usize>| {
        let start = hull.len();
        for i in points {
            while hull.len() >= start + 2
                && cross(hull[hull.len() - 2], hull[hull.len() - 1], i) <= 0.0
            {
                hull.pop();
            }
            hull.push(i);
        }
        hull.pop(); // the last point starts the other chain
    };
    chain(&mut order.iter().copied(), &mut hull); // lower
    chain(&mut order.iter().rev().copied(), &mut hull); // upper
    hull
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cube(inward: bool) -> WallMesh {
        let c =
            |i: usize| Vector::new((i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64);
        // counter-clockwise seen from outside
        let quads = [
            [0, 2, 3, 1], // z = 0
            [4, 5, 7, 6], // z = 1
            [0, 1, 5, 4], // y = 0
            [2, 6, 7, 3], // y = 1
            [0, 4, 6, 2], // x = 0
            [1, 3, 7, 5], // x = 1
        ];
        let mut tris = Vec::new();
        for q in quads {
            for t in [[q[0], q[1], q[2]], [q[0], q[2], q[3]]] {
                let mut t = t.map(|i| c(i as usize));
                if inward {
                    t.swap(1, 2);
                }
                tris.push(t);
            }
        }
        WallMesh::from_triangles(&tris, None, "cube").unwrap()
    }

    #[test]
    fn a_cube_has_the_cuboids_twelve_edges_and_eight_vertices() {
        for sides in [MeshSides::TwoSided, MeshSides::OneSided] {
            let g = mesh_geometry(&cube(false), sides).unwrap();
            assert_eq!(
                (g.faces.len(), g.edges.len(), g.vertices.len()),
                (12, 12, 8)
            );
            for vx in &g.vertices {
                assert_eq!(vx.edges, 3, "{vx:?}");
            }
            // each diagonal: one closed side, one open, both continued, opposite planes
            let continued: Vec<&FaceEdge> = g
                .faces
                .iter()
                .flat_map(|f| f.sides())
                .filter(|s| s.continued)
                .collect();
            assert_eq!(continued.len(), 12);
            assert_eq!(continued.iter().filter(|s| s.closed).count(), 6);
        }
        // seen from inside, every edge is concave
        let g = mesh_geometry(&cube(true), MeshSides::OneSided).unwrap();
        assert_eq!((g.edges.len(), g.vertices.len()), (0, 0));
    }

    #[test]
    fn a_one_sided_mesh_wound_both_ways_is_refused() {
        let tris = [
            [Vector::ZERO, Vector::X, Vector::Y],
            [Vector::ZERO, Vector::X, Vector::new(0.0, -1.0, 0.0)],
        ];
        let m = WallMesh::from_triangles(&tris, None, "m").unwrap();
        let e = mesh_geometry(&m, MeshSides::OneSided)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("mesh.triangles[1]") && e.contains("wound"),
            "{e}"
        );
        assert!(mesh_geometry(&m, MeshSides::TwoSided).is_ok());
    }

    /// A plate with a square hole: the hole's corners turn the floor by 270°, so they are no
    /// vertices (their rim edges meet in a concave corner of the plate); the plate's outer
    /// corners are.
    #[test]
    fn a_reflex_corner_of_a_plate_is_no_vertex() {
        let p = |x: f64, y: f64| Vector::new(x, y, 0.0);
        // 3x3 plate of unit cells without the middle one
        let mut tris = Vec::new();
        for i in 0..3 {
            for j in 0..3 {
                if (i, j) == (1, 1) {
                    continue;
                }
                let (x, y) = (i as f64, j as f64);
                tris.push([p(x, y), p(x + 1.0, y), p(x + 1.0, y + 1.0)]);
                tris.push([p(x, y), p(x + 1.0, y + 1.0), p(x, y + 1.0)]);
            }
        }
        let m = WallMesh::from_triangles(&tris, None, "plate").unwrap();
        let g = mesh_geometry(&m, MeshSides::TwoSided).unwrap();
        assert_eq!(g.edges.len(), 12 + 4);
        let mut corners: Vec<(f64, f64)> = g
            .vertices
            .iter()
            .map(|v| (v.position.x, v.position.y))
            .collect();
        corners.sort_by(|a, b| a.partial_cmp(b).unwrap());
        assert_eq!(
            corners,
            vec![(0.0, 0.0), (0.0, 3.0), (3.0, 0.0), (3.0, 3.0)]
        );
    }

    #[test]
    fn a_cone_of_many_directions_keeps_its_extreme_ones() {
        // twelve directions around a cone of half-angle 60° about -z, and the axis itself
        let mut d: Vec<Vector> = (0..12)
            .map(|i| {
                let a = i as f64 * TAU / 12.0;
                Vector::new(0.8 * a.cos(), 0.8 * a.sin(), -0.6).normalize()
            })
            .collect();
        d.push(-Vector::Z);
        let away = normal_cone(&d).unwrap();
        assert_eq!(away.len(), MAX_VERTEX_EDGES);
        assert!(away.iter().all(|a| a.z > -0.99), "the axis is not extreme");
        // opposite directions span no pointed cone
        assert!(normal_cone(&[Vector::X, -Vector::X, Vector::Y]).is_none());
    }
}
