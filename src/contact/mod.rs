//! The paper's contact model (section 3), as pure functions of geometry, materials, state and
//! velocities: no rapier sets or handles, so each law can be tested on its own.
//!
//! A contact is computed in two stages. [`geometry`] finds what touches, as a typed
//! [`Contact`]: a Hertz point part and/or a linear line part, each with the weight it
//! carries where two laws meet. [`law`] turns that into forces: the pattern's elastic law,
//! damping with the effective mass at the contact point, the tangential force (Coulomb or a
//! Mindlin spring) and rolling resistance, updating the contact's [`ContactState`].
//!
//! | pattern | geometry | law | equations |
//! |---|---|---|---|
//! | cylinder on wall | [`geometry::rod_face_contact`] (line part) | [`stiffness::line_stiffness`] | 3, 4, 5 |
//! | cap on wall | [`geometry::rod_face_contact`] (points) | [`stiffness::cap_wall_stiffness`] | 8, 9 |
//! | cap on cap | [`geometry::rod_rod_contact`] | [`stiffness::cap_cap_stiffness`] | 8, 10 |
//! | cap on cylinder | [`geometry::rod_rod_contact`] | [`stiffness::cap_cylinder_stiffness`] | 8, 11 |
//! | parallel cylinders | [`geometry::rod_rod_contact`] (line part) | [`stiffness::line_stiffness`] | 12, 13, 5 |
//! | inclined cylinders | [`geometry::rod_rod_contact`] | [`stiffness::inclined_cylinder_stiffness`] | 8, 14-19 |
//!
//! Damping (eq 6, Tsuji's α for eq 8) is in [`damping`], Coulomb friction (eq 7) in
//! [`friction`], the Mindlin tangential spring in [`tangential`], rolling resistance (Ai et
//! al. 2011) in [`rolling`], the per-contact history in [`state`].

pub mod damping;
pub mod elliptic;
pub mod friction;
pub mod geometry;
pub mod law;
pub mod pattern;
pub mod rolling;
pub mod state;
pub mod stiffness;
pub mod tangential;

pub use damping::ContactEnd;
pub use geometry::{Contact, Junctions, LinePart, LineSpring, PointPart};
pub use law::{contact_forces, ContactForces, Kinematics, LawSettings, PairConstants};
pub use pattern::ContactPattern;
pub use rolling::RollingAxis;
pub use state::ContactState;
pub use stiffness::LineLaw;
pub use tangential::TangentialModel;
