//! Blending two laws where their domains meet.
//!
//! Two kinds of boundary exist between the paper's laws:
//!
//! - **Validity** boundaries, where a law stops describing the contact: the line law of eqs
//!   4/13 on a stretch not much longer than its own contact width (its log term turns
//!   negative below 0.3 of the half-width), eq 14 once its ellipse no longer fits on the
//!   cylinders. These are always blended: a law is never used outside its domain.
//! - **Junctions** between point patterns, where the paper's own laws give different forces
//!   for the same overlap: crossed cylinders (eq 14) meeting cap on cylinder (eq 11) where
//!   the closest point reaches a cylinder's end, eq 11 meeting cap on cap (eq 10), and the
//!   parallel/inclined switch. [`Junctions::Paper`] switches there as the paper's pattern
//!   classification does (the force jumps by the ratio of the two laws, 0.849 at 90° and
//!   about 0.04 at 1° for eq 11/eq 14); [`Junctions::Blended`] blends over the size of the
//!   contact patch.

/// The smooth step `3x² - 2x³` on [0, 1], 0 below, 1 above: continuous with a bounded slope
/// (at most 1.5), so a blended force changes by at most 1.5 times the difference of the two
/// laws per unit of the blend variable.
#[inline]
pub fn smoothstep(x: f64) -> f64 {
    if x <= 0.0 {
        0.0
    } else if x >= 1.0 {
        1.0
    } else {
        x * x * (3.0 - 2.0 * x)
    }
}

/// How the point patterns meet.
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "snake_case")]
pub enum Junctions {
    /// The paper's classification by closest points: the law changes where the closest point
    /// crosses from a cylinder onto a cap, and the parallel line law takes over where the
    /// Hertz ellipse spans the common stretch (see [`super::rod_rod`]).
    Paper,
    /// The laws blended across each junction over the extent of the contact patch: eq 14's
    /// ellipse semi-axis where it runs onto a cap, the Hertz patch diameter between eq 11 and
    /// eq 10, half the parallel switch ratio between eq 14 and the line law. The patches are
    /// sized at a fixed reference overlap, [`BLEND_OVERLAP`] times the effective radius,
    /// rather than at the contact's own: a blend weight that changed with the overlap would
    /// make the stiffness change during an impact that does not move along the surfaces,
    /// and the stored energy `(2/5) F δ` of a Hertz law would no longer be the work done.
    #[default]
    Blended,
}

/// The reference overlap of the blends, relative to the effective radius R* of the pair:
/// 1e-3 R*, the order of the overlaps of impacts at 0.1-1 m/s between the paper's materials
/// (1e-7 to 1e-5 m on rods of r = 1-2 mm).
pub const BLEND_OVERLAP: f64 = 1e-3;

impl Junctions {
    /// The overlap (m) at which the patch sizes of the blends are taken, for a contact of
    /// overlap `overlap` and effective radius `reduced` (m): the contact's own under the
    /// paper's switches (the switch rule is the ellipse at that overlap), the reference
    /// overlap when blended.
    pub fn sizing_overlap(self, overlap: f64, reduced: f64) -> f64 {
        match self {
            Junctions::Paper => overlap,
            Junctions::Blended => BLEND_OVERLAP * reduced,
        }
    }

    /// Weight of the parallel (line) regime at `ratio`, the Hertz ellipse's major axis over
    /// the common stretch of the two rods (the paper switch is at 1).
    pub fn parallel_weight(self, ratio: f64) -> f64 {
        match self {
            Junctions::Paper => {
                if ratio >= 1.0 {
                    1.0
                } else {
                    0.0
                }
            }
            Junctions::Blended => smoothstep((ratio - 0.5) / 0.5),
        }
    }

    /// Weight of the cap law for one rod, given the signed distance `room` (m) from the
    /// contact's centre to the rod's cylinder end (negative beyond the end, on the cap) and
    /// the patch half-extent `patch` (m) along the rod; `at_end` is the paper's test (the
    /// closest point is the axis end).
    pub fn cap_weight(self, room: f64, patch: f64, at_end: bool) -> f64 {
        match self {
            Junctions::Paper => {
                if at_end {
                    1.0
                } else {
                    0.0
                }
            }
            Junctions::Blended => {
                if patch > 0.0 && patch.is_finite() {
                    smoothstep(1.0 - room / patch)
                } else if room > 0.0 {
                    0.0
                } else {
                    1.0
                }
            }
        }
    }
}

/// The validity weight of a line law whose loaded length is `length` (m) and whose contact
/// half-width is at least `half_width` (m): 0 (the point law alone) for a stretch up to two
/// half-widths, 1 (the line law alone) from six, smooth between. Eq 4/13 describes a strip
/// much longer than wide; at two half-widths the strip is as long as it is wide and its log
/// term `1.8864 + ln(L/2w)` is small (1.2) though still positive, so the line law is never
/// evaluated where it breaks down (below `L = 0.3 w`).
pub fn line_validity(length: f64, half_width: f64) -> f64 {
    if half_width <= 0.0 {
        return if length > 0.0 { 1.0 } else { 0.0 };
    }
    smoothstep((length / half_width - LINE_MIN_WIDTHS) / (LINE_FULL_WIDTHS - LINE_MIN_WIDTHS))
}

/// Below this many contact half-widths a loaded stretch carries no line law.
pub const LINE_MIN_WIDTHS: f64 = 2.0;
/// From this many contact half-widths a loaded stretch carries the line law alone.
pub const LINE_FULL_WIDTHS: f64 = 6.0;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn smoothstep_is_continuous_and_monotone() {
        assert_eq!(smoothstep(-1.0), 0.0);
        assert_eq!(smoothstep(2.0), 1.0);
        assert_eq!(smoothstep(0.5), 0.5);
        let mut last = 0.0;
        for i in 0..=1000 {
            let v = smoothstep(i as f64 / 1000.0);
            assert!(v >= last && v - last <= 1.5 / 1000.0 + 1e-12);
            last = v;
        }
    }

    #[test]
    fn paper_junctions_switch_and_blended_ones_do_not() {
        assert_eq!(Junctions::Paper.parallel_weight(0.999), 0.0);
        assert_eq!(Junctions::Paper.parallel_weight(1.0), 1.0);
        assert_eq!(Junctions::Blended.parallel_weight(0.5), 0.0);
        assert_eq!(Junctions::Blended.parallel_weight(1.0), 1.0);
        assert_eq!(Junctions::Paper.cap_weight(1e-6, 1e-3, false), 0.0);
        assert_eq!(Junctions::Blended.cap_weight(1e-3, 1e-3, false), 0.0);
        assert_eq!(Junctions::Blended.cap_weight(0.0, 1e-3, false), 1.0);
        assert!((Junctions::Blended.cap_weight(5e-4, 1e-3, false) - 0.5).abs() < 1e-12);
    }
}
