//! The six contact patterns of the paper (Figs 2 and 3).

use serde::{Deserialize, Serialize};

/// Which part of a rod touches what, and so which law applies.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ContactPattern {
    /// Fig 2a: the cylindrical part lies on a wall; line contact, eqs 3-5.
    CylinderWall,
    /// Fig 2b: a hemispherical cap on a wall; Hertz, eqs 8-9.
    CapWall,
    /// Fig 3a: cap on cap; Hertz, eqs 8 and 10.
    CapCap,
    /// Fig 3b: cap on the cylindrical part of another rod; Hertz, eqs 8 and 11.
    CapCylinder,
    /// Fig 3c: cylinders with parallel axes; line contact, eqs 12-13 and 5.
    ParallelCylinders,
    /// Fig 3d: cylinders with crossing axes; Hertz elliptic contact, eqs 8 and 14-19.
    InclinedCylinders,
}

impl ContactPattern {
    /// All six, in the paper's order.
    pub const ALL: [ContactPattern; 6] = [
        ContactPattern::CylinderWall,
        ContactPattern::CapWall,
        ContactPattern::CapCap,
        ContactPattern::CapCylinder,
        ContactPattern::ParallelCylinders,
        ContactPattern::InclinedCylinders,
    ];

    /// The snake_case name used in files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            ContactPattern::CylinderWall => "cylinder_wall",
            ContactPattern::CapWall => "cap_wall",
            ContactPattern::CapCap => "cap_cap",
            ContactPattern::CapCylinder => "cap_cylinder",
            ContactPattern::ParallelCylinders => "parallel_cylinders",
            ContactPattern::InclinedCylinders => "inclined_cylinders",
        }
    }

    /// Whether the law is Hertz's `k δ^1.5` (eq 8) rather than the linear `k δ` (eq 5).
    pub fn is_hertz(self) -> bool {
        !matches!(
            self,
            ContactPattern::CylinderWall | ContactPattern::ParallelCylinders
        )
    }

    /// Whether one of the two bodies is a wall.
    pub fn is_wall(self) -> bool {
        matches!(self, ContactPattern::CylinderWall | ContactPattern::CapWall)
    }

    /// Index in [`ContactPattern::ALL`].
    pub fn index(self) -> usize {
        self as usize
    }
}

impl std::fmt::Display for ContactPattern {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}
