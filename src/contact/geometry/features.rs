//! The pieces walls are made of: planar faces bounded by convex polygons, the edges where two
//! faces meet at a convex angle (or a face ends), and the vertices where such edges meet.
//!
//! Each feature owns a region of space, as in a Voronoi partition of the space outside a
//! convex solid: a face the prism above it (points that project inside its polygon), an edge
//! the wedge outside both its faces and within its length, a vertex the cone beyond all of
//! its edges. A rod's axis is split by these regions, and each piece touches only the
//! feature whose region holds it ([`super::rod_wall`]), so a rod crossing from a face over an
//! edge is carried by the face, then the edge, never twice. Boundaries belong to faces before
//! edges and to edges before vertices; between two coplanar faces of a mesh the shared
//! boundary belongs to one of them ([`FaceEdge::closed`]).

use super::segment::RodAxis;
use rapier3d_f64::math::Vector;

/// One side of a face's polygon: the half-plane `(p - point) · inward >= 0` (or `> 0` if not
/// closed) within the face's plane.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FaceEdge {
    /// A point of the side.
    pub point: Vector,
    /// Unit normal of the side, in the face's plane, pointing into the face.
    pub inward: Vector,
    /// Whether points on the side belong to this face (one of two coplanar neighbours owns
    /// their shared side, so a rod end on it is counted once).
    pub closed: bool,
    /// Whether the wall's surface goes on past this side in the same plane (the side a mesh
    /// triangle shares with a coplanar neighbour). No edge takes over a cap that crosses such a
    /// side, the neighbour does, so the cap does not fade out there
    /// ([`Face::fade_distance`]).
    pub continued: bool,
}

/// Largest number of sides of a face polygon (triangles and rectangles).
pub const MAX_FACE_SIDES: usize = 4;

/// A planar face: a plane, the side rods touch it from, and its polygon (none: an unbounded
/// plane, a half-space).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Face {
    /// A point of the plane.
    pub point: Vector,
    /// Unit normal on the side rods touch.
    pub normal: Vector,
    /// Whether rods may touch from both sides (a thin shell, e.g. an STL surface whose
    /// orientation is not known); the normal then flips to the rod's side.
    pub two_sided: bool,
    /// The polygon's sides; the first `sides` are used, none for an unbounded plane.
    pub boundary: [FaceEdge; MAX_FACE_SIDES],
    /// Number of sides.
    pub sides: usize,
}

impl Face {
    /// The unbounded plane through `point` with unit normal `normal`.
    pub fn plane(point: Vector, normal: Vector) -> Self {
        let unused = FaceEdge {
            point,
            inward: normal,
            closed: true,
            continued: false,
        };
        Face {
            point,
            normal,
            two_sided: false,
            boundary: [unused; MAX_FACE_SIDES],
            sides: 0,
        }
    }

    /// The convex polygon with corners `corners` (counter-clockwise seen from the normal's
    /// side), all of whose sides are closed.
    pub fn polygon(corners: &[Vector], normal: Vector) -> Self {
        assert!(
            (3..=MAX_FACE_SIDES).contains(&corners.len()),
            "a face has 3 or 4 corners"
        );
        let mut face = Face::plane(corners[0], normal);
        for (i, &p) in corners.iter().enumerate() {
            let q = corners[(i + 1) % corners.len()];
            face.boundary[i] = FaceEdge {
                point: p,
                inward: normal.cross(q - p).normalize(),
                closed: true,
                continued: false,
            };
        }
        face.sides = corners.len();
        face
    }

    /// The polygon's sides in use.
    pub fn sides(&self) -> &[FaceEdge] {
        &self.boundary[..self.sides]
    }

    /// Whether `p` projects into the polygon.
    pub fn contains(&self, p: Vector) -> bool {
        self.contains_and_fade(p).0
    }

    /// How far (m) `p` projects inside the polygon: the smallest distance to its sides
    /// (negative outside, infinite for an unbounded plane).
    pub fn inside_distance(&self, p: Vector) -> f64 {
        self.sides()
            .iter()
            .map(|e| (p - e.point).dot(e.inward))
            .fold(f64::INFINITY, f64::min)
    }

    /// How far (m) `p` projects inside the polygon from the sides where the surface ends (all
    /// but the [`FaceEdge::continued`] ones): where a cap on the face hands over to an edge
    /// (infinite if no side ends the surface).
    pub fn fade_distance(&self, p: Vector) -> f64 {
        self.contains_and_fade(p).1
    }

    /// [`Face::contains`] and [`Face::fade_distance`] (m) of `p` at once: a cap's end needs
    /// both, and each side's distance is then taken once, not twice.
    pub fn contains_and_fade(&self, p: Vector) -> (bool, f64) {
        let (mut inside, mut fade) = (true, f64::INFINITY);
        for e in self.sides() {
            let d = (p - e.point).dot(e.inward);
            inside &= d > 0.0 || (e.closed && d == 0.0);
            if !e.continued {
                fade = fade.min(d);
            }
        }
        (inside, fade)
    }

    /// How far (m) the rod's axis lies inside the polygon: the smallest distance of its two
    /// end points to the sides (negative if one is outside, infinite for an unbounded plane).
    /// As [`Face::inside_distance`] of the ends, up to rounding.
    pub fn axis_inside_distance(&self, rod: &RodAxis) -> f64 {
        self.sides()
            .iter()
            .map(|e| {
                (rod.center - e.point).dot(e.inward)
                    - rod.half_length * rod.axis.dot(e.inward).abs()
            })
            .fold(f64::INFINITY, f64::min)
    }

    /// The largest coordinate (m, in magnitude) of the face's points: the scale of the
    /// rounding in its distances.
    pub fn magnitude(&self) -> f64 {
        self.sides()
            .iter()
            .map(|e| e.point.abs().max_element())
            .fold(self.point.abs().max_element(), f64::max)
    }

    /// The stretch `[lo, hi]` of the rod's axis parameters (within `[-L/2, L/2]`) whose points
    /// project into the polygon, or `None`.
    #[inline]
    pub fn clip(&self, rod: &RodAxis) -> Option<(f64, f64)> {
        let mut range = (-rod.half_length, rod.half_length);
        for e in self.sides() {
            // an axis lying exactly in the plane of a side shared by two coplanar faces
            // belongs to the one that owns the side, as its ends do in `contains`
            range = if e.closed {
                clip_half_line(range, rod, e.point, e.inward)?
            } else {
                clip_open_half_line(range, rod, e.point, e.inward)?
            };
        }
        Some(range)
    }
}

/// An edge: a straight segment where two faces meet at a convex angle, or where a face ends.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Edge {
    /// One end.
    pub start: Vector,
    /// Unit direction from `start` to the other end.
    pub direction: Vector,
    /// Length (m).
    pub length: f64,
    /// The inward side normals ([`FaceEdge::inward`]) that the one or two adjacent faces have
    /// at this edge; the edge's region lies outside all of them.
    pub outside_of: [Vector; 2],
    /// How many faces meet here (1 or 2).
    pub faces: usize,
}

impl Edge {
    /// The edge from `a` to `b` between faces whose inward side normals here are `inward`.
    pub fn new(a: Vector, b: Vector, inward: &[Vector]) -> Self {
        assert!(
            matches!(inward.len(), 1 | 2),
            "an edge has one or two faces"
        );
        let d = b - a;
        let mut outside_of = [inward[0]; 2];
        outside_of[..inward.len()].copy_from_slice(inward);
        Edge {
            start: a,
            direction: d.normalize(),
            length: d.length(),
            outside_of,
            faces: inward.len(),
        }
    }

    /// The stretch of the rod's axis parameters in this edge's region, or `None`.
    #[inline]
    pub fn clip(&self, rod: &RodAxis) -> Option<(f64, f64)> {
        let range = (-rod.half_length, rod.half_length);
        let range = clip_half_line(range, rod, self.start, self.direction)?;
        let end = self.start + self.direction * self.length;
        let mut range = clip_half_line(range, rod, end, -self.direction)?;
        for m in &self.outside_of[..self.faces] {
            range = clip_open_half_line(range, rod, self.start, -*m)?;
        }
        Some(range)
    }
}

/// Largest number of edges meeting at a vertex that the vertex keeps.
pub const MAX_VERTEX_EDGES: usize = 8;

/// A vertex where edges meet.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Vertex {
    /// Position (m).
    pub position: Vector,
    /// Unit directions of the edges leaving the vertex (the first `edges`).
    pub away: [Vector; MAX_VERTEX_EDGES],
    /// Number of edges.
    pub edges: usize,
}

impl Vertex {
    /// A vertex at `position` with edges leaving along `away` (any length; at most
    /// [`MAX_VERTEX_EDGES`] are kept, the region then being a little larger).
    pub fn new(position: Vector, away: &[Vector]) -> Self {
        let mut v = Vertex {
            position,
            away: [Vector::ZERO; MAX_VERTEX_EDGES],
            edges: 0,
        };
        for &d in away.iter().take(MAX_VERTEX_EDGES) {
            v.away[v.edges] = d.normalize();
            v.edges += 1;
        }
        v
    }

    /// The stretch of the rod's axis parameters in this vertex's region (beyond the vertex
    /// along every edge), or `None`.
    #[inline]
    pub fn clip(&self, rod: &RodAxis) -> Option<(f64, f64)> {
        let mut range = (-rod.half_length, rod.half_length);
        for d in &self.away[..self.edges] {
            range = clip_open_half_line(range, rod, self.position, -*d)?;
        }
        Some(range)
    }
}

/// `range` of axis parameters restricted to `(p(s) - q) · m >= 0`.
fn clip_half_line(range: (f64, f64), rod: &RodAxis, q: Vector, m: Vector) -> Option<(f64, f64)> {
    clip(range, (rod.center - q).dot(m), rod.axis.dot(m), false)
}

/// `range` restricted to `(p(s) - q) · m > 0`.
fn clip_open_half_line(
    range: (f64, f64),
    rod: &RodAxis,
    q: Vector,
    m: Vector,
) -> Option<(f64, f64)> {
    clip(range, (rod.center - q).dot(m), rod.axis.dot(m), true)
}

/// `range` restricted to `c0 + s c1 >= 0` (`> 0` if `open`).
fn clip((lo, hi): (f64, f64), c0: f64, c1: f64, open: bool) -> Option<(f64, f64)> {
    let keep = |v: f64| v > 0.0 || (!open && v == 0.0);
    if c1 == 0.0 {
        return keep(c0).then_some((lo, hi));
    }
    if c0 + lo * c1 > 0.0 && c0 + hi * c1 > 0.0 {
        // both ends well on the kept side (a rod inside a face): nothing to cut, no division
        return Some((lo, hi));
    }
    let root = -c0 / c1;
    let (lo, hi) = if c1 > 0.0 {
        (lo.max(root), hi)
    } else {
        (lo, hi.min(root))
    };
    if hi < lo || (hi == lo && !keep(c0 + lo * c1)) {
        return None;
    }
    Some((lo, hi))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rod(center: Vector, axis: Vector) -> RodAxis {
        RodAxis {
            center,
            axis: axis.normalize(),
            half_length: 0.05,
            radius: 0.002,
        }
    }

    /// The unit square's top face, a rod along x whose axis runs from -0.05 to 0.05: the part
    /// over the face is [-0.05, 0.5] clipped to the rod, i.e. x in [0, 0.05].
    #[test]
    fn a_face_clips_the_axis_to_its_polygon() {
        let n = Vector::Z;
        let corners = [
            Vector::new(0.0, 0.0, 0.0),
            Vector::new(1.0, 0.0, 0.0),
            Vector::new(1.0, 1.0, 0.0),
            Vector::new(0.0, 1.0, 0.0),
        ];
        let f = Face::polygon(&corners, n);
        let r = rod(Vector::new(0.0, 0.5, 0.002), Vector::X);
        assert_eq!(f.clip(&r), Some((0.0, 0.05)));
        assert!(f.contains(Vector::new(0.5, 0.5, 3.0)));
        assert!(!f.contains(Vector::new(-0.1, 0.5, 0.0)));
        let off = rod(Vector::new(-0.06, 0.5, 0.002), Vector::X);
        assert_eq!(f.clip(&off), None);
        assert_eq!(Face::plane(Vector::ZERO, n).clip(&off), Some((-0.05, 0.05)));
    }

    /// Two triangles of a square share its diagonal, closed on the first: a rod lying exactly
    /// along the diagonal is over the first only (over both, it would be carried twice).
    #[test]
    fn an_axis_on_a_shared_side_belongs_to_the_face_that_owns_it() {
        let [a, b, c, d] = [
            Vector::new(0.0, 0.0, 0.0),
            Vector::new(1.0, 0.0, 0.0),
            Vector::new(1.0, 1.0, 0.0),
            Vector::new(0.0, 1.0, 0.0),
        ];
        let lower = Face::polygon(&[a, b, c], Vector::Z);
        let mut upper = Face::polygon(&[c, d, a], Vector::Z);
        // the same plane as the lower face's side c -> a, opposite normal, open
        upper.boundary[2] = FaceEdge {
            point: lower.boundary[2].point,
            inward: -lower.boundary[2].inward,
            closed: false,
            continued: true,
        };
        let along = rod(Vector::new(0.5, 0.5, 0.001), Vector::new(1.0, 1.0, 0.0));
        assert_eq!(lower.clip(&along), Some((-0.05, 0.05)));
        assert_eq!(upper.clip(&along), None);
        // a rod crossing the diagonal is split between the two at the same parameter
        let across = rod(Vector::new(0.5, 0.5, 0.001), Vector::X);
        let (l, u) = (lower.clip(&across).unwrap(), upper.clip(&across).unwrap());
        assert_eq!((l.0, u.1), (0.0, 0.0));
    }

    /// A box edge along y between the top (+z) and the side (+x) of the unit cube: its region
    /// is x > 1, z > 1, 0 <= y <= 1.
    #[test]
    fn an_edge_region_lies_outside_both_faces() {
        let e = Edge::new(
            Vector::new(1.0, 0.0, 1.0),
            Vector::new(1.0, 1.0, 1.0),
            &[-Vector::X, -Vector::Z],
        );
        let r = rod(Vector::new(1.0, 0.5, 1.001), Vector::X);
        // x > 1 means s > 0 (strictly)
        let (lo, hi) = e.clip(&r).unwrap();
        assert!(lo == 0.0 && hi == 0.05);
        let below = rod(Vector::new(1.0, 0.5, 0.999), Vector::X);
        assert_eq!(e.clip(&below), None);
        let v = Vertex::new(
            Vector::new(1.0, 1.0, 1.0),
            &[-Vector::X, -Vector::Y, -Vector::Z],
        );
        let diag = rod(Vector::new(1.0, 1.001, 1.001), Vector::X);
        let (lo, _) = v.clip(&diag).unwrap();
        assert_eq!(lo, 0.0);
    }
}
