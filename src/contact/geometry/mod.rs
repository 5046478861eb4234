//! What touches: the typed contact of a rod with another rod or with a wall feature.
//!
//! Geometry answers one question per pair of bodies, "what is in contact, and how deep",
//! before any material enters. The answer is a [`Contact`]: a **point part** (a Hertz
//! contact: cap on wall, cap on cap, cap on cylinder, crossed cylinders, a rod on a wall's
//! edge or vertex) and/or a **line part** (a linear line contact: cylinder on wall, parallel
//! cylinders, a rod along a wall edge), each with the weight it carries. A contact deep inside
//! one law's domain has one part of weight 1; where two laws meet (a line contact too short to
//! be a line, an ellipse that runs off the end of a cylinder, a rod sliding off a face) the
//! weights blend the two laws continuously, so that no law is used where it does not hold and
//! the force never jumps (see [`rod_rod`] and [`rod_wall`] for the rules, [`blend`] for the
//! blend function).
//!
//! | module | what |
//! |---|---|
//! | [`segment`] | axis segments, closest points, common stretch, line profiles |
//! | [`rod_rod`] | two rods: the six patterns' rod-rod half and their blends |
//! | [`rod_wall`] | a rod on a wall face, edge or vertex |
//! | [`features`] | the planar faces, edges and vertices walls are made of |
//! | [`blend`] | the smooth step and the junction modes |

pub mod blend;
pub mod features;
pub mod rod_rod;
pub mod rod_wall;
pub mod segment;

pub use blend::{smoothstep, Junctions};
pub use features::{Edge, Face, FaceEdge, Vertex};
pub use rod_rod::{
    rod_rod_contact, rod_rod_contact_at, rod_rod_contact_of_radii, ClosestPoints, RodPairRadii,
};
pub use rod_wall::{
    face_inside_margin, rod_edge_contact, rod_face_contact, rod_face_contact_over,
    rod_vertex_contact,
};
pub use segment::{
    any_perpendicular, axis_overlap, closest_axis_parameters, line_profile, line_profile_3,
    LineProfile, RodAxis,
};

use super::pattern::ContactPattern;
use rapier3d_f64::math::Vector;

/// The Hertz part of a contact: one point, its overlap, and the geometric factor of its
/// stiffness.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PointPart {
    /// Contact point (m), midway through the overlap.
    pub point: Vector,
    /// Overlap δ at the point (m).
    pub overlap: f64,
    /// `k / E*` (m^0.5): the Hertz constant of eq 8 divided by the effective modulus, the
    /// purely geometric part of eqs 9, 10, 11 and 14 (`(4/3) sqrt(R)` times eq 11's
    /// ellipticity correction or eq 14's elliptic factor), blended where patterns meet.
    pub stiffness_per_modulus: f64,
    /// Share of the contact this part carries, in (0, 1].
    pub weight: f64,
    /// The direction of this part's force where it differs from the contact's normal (unit):
    /// two rods whose line part shares the load, the closest points' normal, along which the
    /// point part acts through both axes. `None`: the contact's normal.
    pub normal: Option<Vector>,
}

/// The linear part of a contact: a straight stretch loaded by a penetration profile.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinePart {
    /// Point on the contact line at the centroid of the loaded penetration (m).
    pub center: Vector,
    /// Unit direction of the line (the rod's axis).
    pub direction: Vector,
    /// The `L` of eq 4 / eq 13 (m), from which the spring per unit length is taken: the
    /// rod's cylinder length on a wall, the common stretch of two rods.
    pub stiffness_length: f64,
    /// Effective radius of the line contact (m): `r` on a wall (eq 3), `r1 r2/(r1 + r2)` for
    /// two rods (`r/2`, eq 12).
    pub effective_radius: f64,
    /// The loaded part of the stretch.
    pub profile: LineProfile,
    /// What is known of the line's spring before the law: the geometry knows nothing, the
    /// pipeline fills in what it keeps (see [`LineSpring`]).
    pub spring: LineSpring,
    /// Share of the contact this part carries, in (0, 1].
    pub weight: f64,
    /// The two Gauss points' own points and normals (m, unit), where they differ from
    /// `center ± offset` and the contact's normal: two skewed rods, whose separation turns
    /// along the stretch. Each point lies on the line joining the two axes at its station
    /// and its force acts along that line, so that no frictionless force has a moment about
    /// either rod's axis. `None` on walls.
    pub spots: Option<[(Vector, Vector); 2]>,
}

/// What is known of a line's spring before the law computes it from eq 4 / eq 13: what the
/// pipeline keeps, so that the per-step path does not recompute what does not change (a wall
/// line's whole spring; a rod pair's strip, which leaves the law one logarithm, of the
/// stretch's length, instead of two).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum LineSpring {
    /// Nothing: the law computes the spring from the line's length, radius and modulus.
    #[default]
    Unknown,
    /// The spring per unit length (N/m²): a rod on a wall, whose `stiffness_length` is the
    /// rod's cylinder length, the same at every step.
    PerLength(f64),
    /// The fitted law's strip at the top of its load range, the logarithm of its half-width
    /// in metres ([`LineFitStrip::log_half_width`](crate::contact::stiffness::LineFitStrip),
    /// for the pair's effective radius and modulus and the settings' load range): two rods,
    /// whose common stretch changes every step but whose radii and materials do not.
    FitLogHalfWidth(f64),
}

/// A contact of body 1 (a rod) on body 2 (a rod or a wall feature): what touches, how deep,
/// and which laws carry it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Contact {
    /// The pattern that carries most of the load (for records and counts).
    pub pattern: ContactPattern,
    /// Unit normal, from body 2 towards body 1.
    pub normal: Vector,
    /// Largest overlap of the contact (m).
    pub overlap: f64,
    /// The line part, if any.
    pub line: Option<LinePart>,
    /// The Hertz parts: one for rods and wall edges and vertices, the two caps on a face.
    pub points: [Option<PointPart>; 2],
}

impl Contact {
    /// The contact moved from a wall's frame into the world by the wall's `pose`.
    pub fn transformed(mut self, pose: &rapier3d_f64::math::Pose) -> Contact {
        self.normal = pose.rotation * self.normal;
        if let Some(line) = &mut self.line {
            line.center = pose.transform_point(line.center);
            line.direction = pose.rotation * line.direction;
            if let Some(spots) = &mut line.spots {
                for (point, normal) in spots.iter_mut() {
                    *point = pose.transform_point(*point);
                    *normal = pose.rotation * *normal;
                }
            }
        }
        for p in self.points.iter_mut().flatten() {
            p.point = pose.transform_point(p.point);
            p.normal = p.normal.map(|n| pose.rotation * n);
        }
        self
    }

    /// Loaded length of the line part (m), 0 without one.
    pub fn line_length(&self) -> f64 {
        self.line.map_or(0.0, |l| l.profile.loaded_length)
    }
}
