//! The paper's contact model (section 3), as pure functions of geometry, materials and
//! velocities: no rapier sets or handles, so each law can be tested on its own.
//!
//! | pattern | module, function | equations |
//! |---|---|---|
//! | cylinder on wall | [`stiffness::line_stiffness`], [`law::rod_wall_forces`] | 3, 4, 5 |
//! | cap on wall | [`stiffness::cap_wall_stiffness`] | 8, 9 |
//! | cap on cap | [`stiffness::cap_cap_stiffness`] | 8, 10 |
//! | cap on cylinder | [`stiffness::cap_cylinder_stiffness`] | 8, 11 |
//! | parallel cylinders | [`stiffness::line_stiffness`], [`law::rod_rod_forces`] | 12, 13, 5 |
//! | inclined cylinders | [`stiffness::inclined_cylinder_stiffness`] | 8, 14-19 |
//!
//! Damping (eq 6, Tsuji's α for eq 8) is in [`damping`], friction (eq 7) in [`friction`],
//! the classification of a contact into a pattern in [`geometry`] and [`law`].

pub mod damping;
pub mod elliptic;
pub mod friction;
pub mod geometry;
pub mod law;
pub mod pattern;
pub mod stiffness;

pub use damping::ContactEnd;
pub use law::{ContactForces, Kinematics, LawSettings, PairConstants, PointForce};
pub use pattern::ContactPattern;
pub use stiffness::LineLaw;
