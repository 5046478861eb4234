//! Regions of space for insertion, measurement and sinks: an axis-aligned box, or a finite
//! circular cylinder with any axis. Both are convex, which the callers rely on: a rod
//! (segment ⊕ ball) lies inside a convex region with clearance `c` exactly when both ends of
//! its axis lie inside the region shrunk by `r + c`, and a line meets it in one interval.

use crate::contact::geometry::{any_perpendicular, RodAxis};
use crate::error::DemError;
use rapier3d_f64::math::Vector;
use std::f64::consts::PI;

/// A region, as written in scene files:
///
/// - `{"box": {"min": [x, y, z], "max": [x, y, z]}}` (m), axis-aligned, `min < max`;
/// - `{"cylinder": {"base": [x, y, z], "axis": [x, y, z], "radius": R, "height": H}}`: the
///   disk of radius `R` (m) centred on `base`, perpendicular to `axis` (any length,
///   normalised by [`Region::checked`]), swept a height `H` (m) along `axis`.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Region {
    /// An axis-aligned box.
    Box {
        /// Lowest corner (m).
        min: [f64; 3],
        /// Highest corner (m).
        max: [f64; 3],
    },
    /// A finite circular cylinder.
    Cylinder {
        /// Centre of the bottom disk (m).
        base: [f64; 3],
        /// Direction from the bottom disk to the top disk.
        axis: [f64; 3],
        /// Radius (m).
        radius: f64,
        /// Height (m).
        height: f64,
    },
}

/// Where the centre of a rod of a given orientation may go so that the whole rod is inside
/// the region with its clearance: sampled uniformly by [`CentreSampler::sample`].
#[derive(Clone, Copy, Debug)]
pub enum CentreSampler {
    /// A box of centres.
    Box {
        /// Lowest feasible centre.
        lo: Vector,
        /// Highest feasible centre.
        hi: Vector,
    },
    /// Centres `base + t a + p`, `t` in `[t_lo, t_hi]`, `p` in the lens where both axis ends
    /// lie within `room` of the axis.
    Cylinder {
        /// The region's base.
        base: Vector,
        /// The region's unit axis.
        axis: Vector,
        /// Feasible range along the axis.
        t_lo: f64,
        /// Feasible range along the axis.
        t_hi: f64,
        /// The rod's half axis projected across the region's axis.
        half_across: Vector,
        /// Unit vector across the region's axis, perpendicular to `half_across`.
        side: Vector,
        /// Radius available to the axis ends (m).
        room: f64,
    },
}

fn v3(a: [f64; 3]) -> Vector {
    Vector::new(a[0], a[1], a[2])
}

impl Region {
    /// The region checked (finite numbers, positive sizes; field names start with `what`),
    /// with a cylinder's axis normalised.
    pub fn checked(&self, what: &str) -> Result<Region, DemError> {
        let finite = |name: &str, a: [f64; 3]| {
            if a.iter().all(|x| x.is_finite()) {
                Ok(())
            } else {
                Err(DemError::invalid(
                    format!("{what}.{name}"),
                    format!("{a:?}"),
                    "must be three finite numbers",
                ))
            }
        };
        match *self {
            Region::Box { min, max } => {
                finite("box.min", min)?;
                finite("box.max", max)?;
                for (k, name) in ["x", "y", "z"].iter().enumerate() {
                    if max[k] <= min[k] {
                        return Err(DemError::invalid(
                            format!("{what}.box.max"),
                            format!("{max:?}"),
                            &format!("must exceed min = {min:?} in {name}"),
                        ));
                    }
                }
                Ok(*self)
            }
            Region::Cylinder {
                base,
                axis,
                radius,
                height,
            } => {
                finite("cylinder.base", base)?;
                finite("cylinder.axis", axis)?;
                let a = v3(axis);
                let n = a.length();
                if !(n > 0.0 && n.is_finite()) {
                    return Err(DemError::invalid(
                        format!("{what}.cylinder.axis"),
                        format!("{axis:?}"),
                        "must be a non-zero direction",
                    ));
                }
                for (name, v) in [("radius", radius), ("height", height)] {
                    if !(v > 0.0 && v.is_finite()) {
                        return Err(DemError::invalid(
                            format!("{what}.cylinder.{name}"),
                            v,
                            "must be a positive length in metres",
                        ));
                    }
                }
                Ok(Region::Cylinder {
                    base,
                    axis: (a / n).to_array(),
                    radius,
                    height,
                })
            }
        }
    }

    /// Volume (m³).
    pub fn volume(&self) -> f64 {
        match *self {
            Region::Box { min, max } => (0..3).map(|k| max[k] - min[k]).product(),
            Region::Cylinder { radius, height, .. } => PI * radius * radius * height,
        }
    }

    /// Whether the point is inside (boundary included).
    pub fn contains(&self, p: Vector) -> bool {
        self.depth(p) >= 0.0
    }

    /// Distance from `p` to the region's boundary, positive inside, negative outside (for a
    /// point outside, the most violated constraint: a lower bound of the distance).
    pub fn depth(&self, p: Vector) -> f64 {
        match *self {
            Region::Box { min, max } => (0..3)
                .map(|k| (p[k] - min[k]).min(max[k] - p[k]))
                .fold(f64::INFINITY, f64::min),
            Region::Cylinder {
                base,
                axis,
                radius,
                height,
            } => {
                let (b, a) = (v3(base), v3(axis));
                let d = p - b;
                let t = d.dot(a);
                let across = (d - a * t).length();
                (radius - across).min(t).min(height - t)
            }
        }
    }

    /// Whether the whole rod (axis segment grown by its radius) is inside with `clearance`
    /// (m) to spare.
    pub fn contains_rod(&self, rod: &RodAxis, clearance: f64) -> bool {
        let m = rod.radius + clearance;
        self.depth(rod.point(-rod.half_length)) >= m && self.depth(rod.point(rod.half_length)) >= m
    }

    /// Axis-aligned bounds `(lo, hi)` (m).
    pub fn bounds(&self) -> (Vector, Vector) {
        match *self {
            Region::Box { min, max } => (v3(min), v3(max)),
            Region::Cylinder {
                base,
                axis,
                radius,
                height,
            } => {
                let (b, a) = (v3(base), v3(axis));
                // A disk of radius R perpendicular to a reaches R sqrt(1 - a_k²) along k.
                let reach = Vector::new(
                    (1.0 - a.x * a.x).max(0.0).sqrt(),
                    (1.0 - a.y * a.y).max(0.0).sqrt(),
                    (1.0 - a.z * a.z).max(0.0).sqrt(),
                ) * radius;
                let top = b + a * height;
                (b.min(top) - reach, b.max(top) + reach)
            }
        }
    }

    /// The feasible centres of a rod along unit `axis` with half length `half_length` whose
    /// ends must keep `margin` (m; the radius plus the clearance) inside; `None` when no
    /// centre fits (the rod is too long or too thick for the region in that orientation).
    pub fn centre_sampler(
        &self,
        axis: Vector,
        half_length: f64,
        margin: f64,
    ) -> Option<CentreSampler> {
        match *self {
            Region::Box { min, max } => {
                let reach = axis.abs() * half_length + Vector::splat(margin);
                let (lo, hi) = (v3(min) + reach, v3(max) - reach);
                (lo.cmple(hi).all()).then_some(CentreSampler::Box { lo, hi })
            }
            Region::Cylinder {
                base,
                axis: a,
                radius,
                height,
            } => {
                let a = v3(a);
                let along = axis.dot(a) * half_length;
                let (t_lo, t_hi) = (margin + along.abs(), height - margin - along.abs());
                let half_across = (axis - a * axis.dot(a)) * half_length;
                let room = radius - margin;
                if t_lo > t_hi || room < half_across.length() {
                    return None;
                }
                let side = if half_across.length() > 0.0 {
                    a.cross(half_across).normalize()
                } else {
                    any_perpendicular(a)
                };
                Some(CentreSampler::Cylinder {
                    base: v3(base),
                    axis: a,
                    t_lo,
                    t_hi,
                    half_across,
                    side,
                    room,
                })
            }
        }
    }

    /// The parameters `[t0, t1]` for which `origin + t dir` is inside (`dir` need not be
    /// unit), or `None` if the line misses. A slab the line runs parallel to is all in or all
    /// out.
    pub fn line_interval(&self, origin: Vector, dir: Vector) -> Option<(f64, f64)> {
        match *self {
            Region::Box { min, max } => {
                let (mut t0, mut t1) = (f64::NEG_INFINITY, f64::INFINITY);
                for k in 0..3 {
                    (t0, t1) = clip_slab(origin[k], dir[k], min[k], max[k], t0, t1)?;
                }
                Some((t0, t1))
            }
            Region::Cylinder {
                base,
                axis,
                radius,
                height,
            } => {
                let (b, a) = (v3(base), v3(axis));
                let d0 = origin - b;
                let (t0, t1) = clip_slab(
                    d0.dot(a),
                    dir.dot(a),
                    0.0,
                    height,
                    f64::NEG_INFINITY,
                    f64::INFINITY,
                )?;
                let w0 = d0 - a * d0.dot(a);
                let wd = dir - a * dir.dot(a);
                let (lo, hi) = quadratic_interval(
                    wd.length_squared(),
                    w0.dot(wd),
                    w0.length_squared() - radius * radius,
                )?;
                let (t0, t1) = (t0.max(lo), t1.min(hi));
                (t0 <= t1).then_some((t0, t1))
            }
        }
    }
}

/// `[t0, t1]` narrowed to where `x0 + t dx` lies in `[lo, hi]`; `None` if empty.
pub(crate) fn clip_slab(
    x0: f64,
    dx: f64,
    lo: f64,
    hi: f64,
    t0: f64,
    t1: f64,
) -> Option<(f64, f64)> {
    if dx == 0.0 {
        return (lo <= x0 && x0 <= hi).then_some((t0, t1));
    }
    let (a, b) = ((lo - x0) / dx, (hi - x0) / dx);
    let (a, b) = if a <= b { (a, b) } else { (b, a) };
    let (t0, t1) = (t0.max(a), t1.min(b));
    (t0 <= t1).then_some((t0, t1))
}

/// The `t` where `qa t² + 2 qb t + qc <= 0` (`qa >= 0`), as an interval; unbounded when
/// `qa = 0` and `qc <= 0` (a line parallel to the cylinder's axis, inside it).
pub(crate) fn quadratic_interval(qa: f64, qb: f64, qc: f64) -> Option<(f64, f64)> {
    if qa == 0.0 {
        return (qc <= 0.0).then_some((f64::NEG_INFINITY, f64::INFINITY));
    }
    let disc = qb * qb - qa * qc;
    if disc < 0.0 {
        return None;
    }
    let root = disc.sqrt();
    // The numerically stable pair of roots.
    let q = -(qb + qb.signum() * root);
    if q == 0.0 {
        return Some((0.0, 0.0));
    }
    let (r1, r2) = (q / qa, qc / q);
    Some((r1.min(r2), r1.max(r2)))
}

impl CentreSampler {
    /// A uniformly distributed feasible centre; `uniform` gives independent numbers in
    /// `[0, 1)`. The cylinder's lens is sampled by rejection from its bounding rectangle
    /// (at least 2/3 of which it fills), so a few numbers may be drawn.
    pub fn sample(&self, uniform: &mut impl FnMut() -> f64) -> Vector {
        match *self {
            CentreSampler::Box { lo, hi } => {
                let (x, y, z) = (uniform(), uniform(), uniform());
                lo + (hi - lo) * Vector::new(x, y, z)
            }
            CentreSampler::Cylinder {
                base,
                axis,
                t_lo,
                t_hi,
                half_across,
                side,
                room,
            } => {
                let t = t_lo + (t_hi - t_lo) * uniform();
                let h = half_across.length();
                let along = if h > 0.0 {
                    half_across / h
                } else {
                    axis.cross(side)
                };
                // The lens: points within `room` of both ends ±half_across. It spans
                // ±(room - h) along `along` and ±sqrt(room² - h²) along `side`.
                let (ea, es) = (room - h, (room * room - h * h).max(0.0).sqrt());
                loop {
                    let p = along * (ea * (2.0 * uniform() - 1.0))
                        + side * (es * (2.0 * uniform() - 1.0));
                    if (p - half_across).length_squared() <= room * room
                        && (p + half_across).length_squared() <= room * room
                    {
                        return base + axis * t + p;
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cylinder() -> Region {
        Region::Cylinder {
            base: [0.1, -0.2, 0.3],
            axis: [1.0, 2.0, 2.0],
            radius: 0.5,
            height: 2.0,
        }
        .checked("r")
        .unwrap()
    }

    #[test]
    fn bad_regions_are_named() {
        let e = Region::Box {
            min: [0.0; 3],
            max: [1.0, 0.0, 1.0],
        }
        .checked("insert.region")
        .unwrap_err();
        assert!(e.to_string().starts_with("insert.region.box.max"), "{e}");
        let e = Region::Cylinder {
            base: [0.0; 3],
            axis: [0.0; 3],
            radius: 1.0,
            height: 1.0,
        }
        .checked("r")
        .unwrap_err();
        assert!(e.to_string().contains("r.cylinder.axis"), "{e}");
    }

    #[test]
    fn line_interval_matches_point_tests() {
        let regions = [
            Region::Box {
                min: [-1.0, 0.0, 0.5],
                max: [2.0, 1.0, 1.5],
            },
            cylinder(),
        ];
        let lines = [
            (Vector::new(0.3, 0.2, 0.9), Vector::new(0.3, -0.4, 0.8)),
            (Vector::new(0.4, 0.3, 1.0), Vector::new(1.0, 0.0, 0.0)),
            (Vector::new(0.2, 0.1, 0.4), Vector::new(-0.2, 0.9, 0.1)),
        ];
        for region in &regions {
            for (o, d) in lines {
                let iv = region.line_interval(o, d);
                for k in -400..=400 {
                    let t = k as f64 * 0.01;
                    let inside = region.contains(o + d * t);
                    let in_iv = iv.is_some_and(|(a, b)| a <= t && t <= b);
                    // points within rounding of the boundary may disagree
                    if region.depth(o + d * t).abs() > 1e-12 {
                        assert_eq!(inside, in_iv, "{region:?} t = {t} {iv:?}");
                    }
                }
            }
        }
    }

    #[test]
    fn sampled_centres_keep_the_rod_inside() {
        let mut state = 12345u64;
        let mut uniform = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let axis = Vector::new(0.3, -0.5, 0.8).normalize();
        for region in [
            Region::Box {
                min: [0.0; 3],
                max: [1.0, 0.6, 0.8],
            },
            cylinder(),
        ] {
            let s = region.centre_sampler(axis, 0.2, 0.05).expect("fits");
            for _ in 0..2000 {
                let rod = RodAxis {
                    center: s.sample(&mut uniform),
                    axis,
                    half_length: 0.2,
                    radius: 0.04,
                };
                assert!(region.contains_rod(&rod, 0.0099), "{region:?} {rod:?}");
            }
            assert!(region.centre_sampler(axis, 5.0, 0.05).is_none());
        }
    }
}
