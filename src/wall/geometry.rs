//! A wall's geometry as contact features (faces, edges, vertices) in its collider's frame.
//!
//! A half-space is one unbounded face. A cuboid is six rectangular faces, twelve edges and
//! eight vertices, all convex: a rod lying over its top face near an edge is carried by the
//! face, and once its centre of mass is past the edge it pivots on the edge and tips off,
//! instead of being held by an unbounded plane. Triangle meshes add their own faces, convex
//! edges and vertices ([`super::mesh`]).

use crate::contact::geometry::{
    rod_edge_contact, rod_face_contact, rod_vertex_contact, Contact, Edge, Face, RodAxis, Vertex,
};
use rapier3d_f64::math::{Matrix, Pose, Vector};
use rapier3d_f64::parry::bounding_volume::Aabb;

/// Which feature of a wall.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Feature {
    /// A face, by index.
    Face(u32),
    /// An edge, by index.
    Edge(u32),
    /// A vertex, by index.
    Vertex(u32),
}

/// The contact features of one wall, in the wall collider's frame.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct WallGeometry {
    /// The faces.
    pub faces: Vec<Face>,
    /// The convex and boundary edges.
    pub edges: Vec<Edge>,
    /// The vertices where such edges meet.
    pub vertices: Vec<Vertex>,
}

impl WallGeometry {
    /// The half-space below the plane through the origin with unit normal `normal`.
    pub fn half_space(normal: Vector) -> Self {
        WallGeometry {
            faces: vec![Face::plane(Vector::ZERO, normal)],
            ..Default::default()
        }
    }

    /// The box of half extents `h` centred on the origin: six faces, twelve edges, eight
    /// vertices.
    pub fn cuboid(h: Vector) -> Self {
        let mut g = WallGeometry::default();
        let corner = |signs: [f64; 3]| Vector::new(signs[0] * h.x, signs[1] * h.y, signs[2] * h.z);
        for axis in 0..3 {
            let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
            for sign in [-1.0, 1.0] {
                let mut normal = Vector::ZERO;
                normal[axis] = sign;
                // corners counter-clockwise seen from outside
                let mut corners = [[0.0; 3]; 4];
                for (k, (a, b)) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
                    .into_iter()
                    .enumerate()
                {
                    corners[k][axis] = sign;
                    corners[k][u] = a;
                    corners[k][v] = b * sign;
                }
                let corners = corners.map(corner);
                g.faces.push(Face::polygon(&corners, normal));
            }
        }
        // edges: along each axis, at the four (±, ±) positions of the other two
        for axis in 0..3 {
            let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
            for su in [-1.0, 1.0] {
                for sv in [-1.0, 1.0] {
                    let mut a = [0.0; 3];
                    a[axis] = -1.0;
                    a[u] = su;
                    a[v] = sv;
                    let mut b = a;
                    b[axis] = 1.0;
                    // the adjacent faces (normals ±u and ±v) have inward side normals -u, -v
                    let mut in_u = Vector::ZERO;
                    in_u[u] = -su;
                    let mut in_v = Vector::ZERO;
                    in_v[v] = -sv;
                    g.edges.push(Edge::new(corner(a), corner(b), &[in_v, in_u]));
                }
            }
        }
        for sx in [-1.0, 1.0] {
            for sy in [-1.0, 1.0] {
                for sz in [-1.0, 1.0] {
                    let away = [
                        Vector::new(-sx, 0.0, 0.0),
                        Vector::new(0.0, -sy, 0.0),
                        Vector::new(0.0, 0.0, -sz),
                    ];
                    g.vertices.push(Vertex::new(corner([sx, sy, sz]), &away));
                }
            }
        }
        g
    }

    /// Every feature, faces first.
    pub fn features(&self) -> impl Iterator<Item = Feature> + '_ {
        let faces = (0..self.faces.len() as u32).map(Feature::Face);
        let edges = (0..self.edges.len() as u32).map(Feature::Edge);
        let vertices = (0..self.vertices.len() as u32).map(Feature::Vertex);
        faces.chain(edges).chain(vertices)
    }

    /// The feature of leaf index `k` in the order of [`WallGeometry::features`].
    pub fn feature(&self, k: u32) -> Feature {
        let (faces, edges) = (self.faces.len() as u32, self.edges.len() as u32);
        if k < faces {
            Feature::Face(k)
        } else if k < faces + edges {
            Feature::Edge(k - faces)
        } else {
            Feature::Vertex(k - faces - edges)
        }
    }

    /// Whether the wall is bounded (not a half-space).
    pub fn is_bounded(&self) -> bool {
        self.faces.iter().all(|f| f.sides > 0)
    }

    /// The bounding box of a feature (`None`: an unbounded face).
    pub fn feature_bounds(&self, feature: Feature) -> Option<Aabb> {
        match feature {
            Feature::Face(i) => {
                let f = &self.faces[i as usize];
                if f.sides == 0 {
                    return None;
                }
                Some(points_aabb(face_corners(f)))
            }
            Feature::Edge(i) => {
                let e = &self.edges[i as usize];
                Some(points_aabb(
                    [e.start, e.start + e.direction * e.length].into_iter(),
                ))
            }
            Feature::Vertex(i) => {
                let p = self.vertices[i as usize].position;
                Some(Aabb::new(p, p))
            }
        }
    }

    /// The contact of a rod (axis in this wall's frame) with a feature.
    pub fn contact(
        &self,
        feature: Feature,
        rod: &RodAxis,
        line_half_width: f64,
    ) -> Option<Contact> {
        match feature {
            Feature::Face(i) => rod_face_contact(rod, &self.faces[i as usize]),
            Feature::Edge(i) => rod_edge_contact(rod, &self.edges[i as usize], line_half_width),
            Feature::Vertex(i) => rod_vertex_contact(rod, &self.vertices[i as usize]),
        }
    }

    /// Writes into `out` these features moved by `pose` (the wall's frame into the world),
    /// reusing `out`'s buffers: contacts are computed against world features, so a static wall
    /// is moved once and a rod's axis never is.
    pub fn transform_into(&self, pose: &Pose, out: &mut WallGeometry) {
        let point = |p: Vector| pose.transform_point(p);
        let dir = |v: Vector| pose.rotation * v;
        out.faces.clear();
        out.faces.extend(self.faces.iter().map(|f| {
            let mut g = *f;
            g.point = point(f.point);
            g.normal = dir(f.normal);
            for e in g.boundary.iter_mut() {
                e.point = point(e.point);
                e.inward = dir(e.inward);
            }
            g
        }));
        out.edges.clear();
        out.edges.extend(self.edges.iter().map(|e| {
            let mut g = *e;
            g.start = point(e.start);
            g.direction = dir(e.direction);
            for m in g.outside_of.iter_mut() {
                *m = dir(*m);
            }
            g
        }));
        out.vertices.clear();
        out.vertices.extend(self.vertices.iter().map(|v| {
            let mut g = *v;
            g.position = point(v.position);
            for d in g.away.iter_mut() {
                *d = dir(*d);
            }
            g
        }));
    }

    /// Largest distance of a corner from the frame's origin (m), 0 for a half-space: how far
    /// a turn of the wall moves its points.
    pub fn radius(&self) -> f64 {
        self.faces
            .iter()
            .flat_map(|f| face_corners(f).map(|c| c.length()))
            .fold(0.0, f64::max)
    }
}

/// The corners of a face's polygon: where consecutive sides meet in the face's plane. A
/// side's point is any point of it (two coplanar mesh triangles give their shared side one
/// point, so that their prisms meet exactly), not necessarily the corner where it starts.
fn face_corners(f: &Face) -> impl Iterator<Item = Vector> + '_ {
    let sides = f.sides();
    (0..sides.len()).map(move |i| {
        let (p, q) = (&sides[(i + sides.len() - 1) % sides.len()], &sides[i]);
        // (c - p.point)·p.inward = 0, (c - q.point)·q.inward = 0, (c - f.point)·n = 0
        let rows = Matrix::from_cols(p.inward, q.inward, f.normal).transpose();
        let rhs = Vector::new(
            p.point.dot(p.inward),
            q.point.dot(q.inward),
            f.point.dot(f.normal),
        );
        let corner = rows.inverse() * rhs;
        if corner.is_finite() {
            corner
        } else {
            q.point // parallel sides: no corner between them (not a valid polygon)
        }
    })
}

fn points_aabb(points: impl Iterator<Item = Vector>) -> Aabb {
    let (mut lo, mut hi) = (
        Vector::splat(f64::INFINITY),
        Vector::splat(f64::NEG_INFINITY),
    );
    for p in points {
        lo = lo.min(p);
        hi = hi.max(p);
    }
    Aabb::new(lo, hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cuboid_faces_point_outwards_and_edges_lie_on_the_box() {
        let h = Vector::new(1.0, 2.0, 3.0);
        let g = WallGeometry::cuboid(h);
        assert_eq!((g.faces.len(), g.edges.len(), g.vertices.len()), (6, 12, 8));
        for f in &g.faces {
            // every corner on the face's plane, the plane at the half extent along its normal
            for e in f.sides() {
                assert!((e.point - f.point).dot(f.normal).abs() < 1e-12);
                assert!((e.point.dot(f.normal) - h.dot(f.normal.abs())).abs() < 1e-12);
            }
            // the face's centre is inside its polygon
            assert!(f.contains(f.normal * h.dot(f.normal.abs())));
        }
        for e in &g.edges {
            let end = e.start + e.direction * e.length;
            for p in [e.start, end] {
                assert!((p.abs() - h).abs().max_element() < 1e-12);
            }
        }
    }
}
