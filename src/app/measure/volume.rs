//! The exact volume of a rod (spherocylinder) inside a region, and the volume fraction.
//!
//! **Method.** A rod is a stack of disks perpendicular to its axis: at axial position s
//! (from the centre) the disk of radius ρ(s) = r on the cylinder, sqrt(r² - (|s| - h)²) on
//! the caps (h = L/2). So `V = ∫ A(s) ds` with A(s) the area of that disk inside the region.
//! The area is itself `∫ chord dx` over lines across the disk, and a line meets the disk and
//! the (convex) region each in one interval known in closed form (slabs for a box, a
//! quadratic and a slab for a cylinder), so the chord is exact. Both integrals are adaptive
//! Gauss–Kronrod ([`super::quadrature`]) to tolerances of 1e-10 of the rod's volume
//! (outer) and 1e-11 of its cross-section (inner), with the substitution x = ρ sin α that
//! takes the disk's square-root edge out of the inner integrand, and on every piece a
//! change of variable whose Jacobian vanishes at the ends, for the power-law ends left where
//! a boundary starts to cut a slice or a chord. Where the integrands jump or
//! kink by geometry alone, the integrals are split: in s at the cap junctions ±h, at every
//! s where the slice plane passes a box vertex or the rim of a cylinder's end disk, and
//! where the disk becomes tangent to a flat face; in x at the face traces' meetings with the
//! disk's rim and with each other, and at the ends of a cylinder's elliptic trace; and the
//! lines are laid parallel to one box face (or across the cylinder's axis), whose constraint
//! then bounds x instead of cutting lines. What is left are tangencies of the disk with the
//! region's boundary, where the integrands are continuous. Rods wholly inside take the
//! closed form `π r² L + 4/3 π r³`; rods whose bounds miss the region's take 0.

use super::quadrature::integrate_ends_smoothed;
use super::roots::{roots_in, MAX_DEGREE};
use super::RodState;
use crate::app::region::{clip_slab, quadratic_interval, Region};
use crate::contact::geometry::{any_perpendicular, RodAxis};
use rapier3d_f64::math::Vector;
use std::f64::consts::PI;

/// Relative tolerance of the outer integral (of the rod's volume).
const OUTER_TOLERANCE: f64 = 1e-10;
/// Relative tolerance of the inner integral (of the rod's cross-section).
const INNER_TOLERANCE: f64 = 1e-11;
/// Room for the outer breakpoints: 8 box vertices and 36 face tangencies.
const BREAKS: usize = 48;

/// Volume (m³) of the part of the rod inside the region.
pub fn volume_inside(rod: &RodAxis, region: &Region) -> f64 {
    let r = rod.radius;
    let full = PI * r * r * (2.0 * rod.half_length) + 4.0 / 3.0 * PI * r * r * r;
    if region.contains_rod(rod, 0.0) {
        return full;
    }
    let (lo, hi) = region.bounds();
    let (a, b) = (rod.point(-rod.half_length), rod.point(rod.half_length));
    let (rlo, rhi) = (a.min(b) - Vector::splat(r), a.max(b) + Vector::splat(r));
    if !(rlo.cmple(hi).all() && rhi.cmpge(lo).all()) {
        return 0.0;
    }
    integrated_volume(rod, region)
}

/// The integral of the module doc, without the shortcuts (public within the crate for the
/// tests that check it against the closed forms).
pub(crate) fn integrated_volume(rod: &RodAxis, region: &Region) -> f64 {
    let slicer = Slicer::new(rod, region);
    let (h, r) = (rod.half_length, rod.radius);
    let full = PI * r * r * (2.0 * h) + 4.0 / 3.0 * PI * r * r * r;
    let mut cuts = [0.0f64; 4 + BREAKS];
    cuts[0] = -h - r;
    cuts[1] = h + r;
    let mut n = 2;
    let mut extra = [0.0f64; BREAKS];
    let m = slicer.plane_breaks(rod, region, &mut extra);
    for s in [-h, h].into_iter().chain(extra[..m].iter().copied()) {
        if s > -h - r && s < h + r {
            cuts[n] = s;
            n += 1;
        }
    }
    let cuts = &mut cuts[..n];
    cuts.sort_by(f64::total_cmp);
    let tol = OUTER_TOLERANCE * full / (n as f64);
    let inner_tol = INNER_TOLERANCE * PI * r * r;
    let mut total = 0.0;
    for w in cuts.windows(2) {
        total += integrate_ends_smoothed(|s| slicer.area(s, inner_tol), w[0], w[1], tol).0;
    }
    total.clamp(0.0, full)
}

/// The rod's frame for slicing: the axis u and the in-slice directions e1 (across the lines)
/// and e2 (along them).
struct Slicer<'a> {
    rod: &'a RodAxis,
    region: &'a Region,
    e1: Vector,
    e2: Vector,
    /// For a box: the axis whose slab bounds x (the lines run parallel to its faces).
    face: usize,
}

impl<'a> Slicer<'a> {
    fn new(rod: &'a RodAxis, region: &'a Region) -> Self {
        let u = rod.axis;
        let (toward, face) = match *region {
            Region::Box { .. } => {
                let k = (0..3)
                    .min_by(|&i, &j| u[i].abs().total_cmp(&u[j].abs()))
                    .unwrap_or(0);
                (Vector::AXES[k], k)
            }
            Region::Cylinder { axis, .. } => (Vector::from_array(axis), 0),
        };
        let across = toward - u * toward.dot(u);
        let e1 = if across.length_squared() > 1e-24 {
            across.normalize()
        } else {
            any_perpendicular(u)
        };
        Slicer {
            rod,
            region,
            e1,
            e2: u.cross(e1),
            face,
        }
    }

    /// The s where A(s) may jump or kink: where the slice plane passes a box vertex or a
    /// cylinder's end rim, and where the rod's disk becomes tangent to a flat face (there A
    /// goes as a power 3/2, which the quadrature would otherwise chase by bisection). Writes
    /// them into `out`; returns how many.
    fn plane_breaks(&self, rod: &RodAxis, region: &Region, out: &mut [f64; BREAKS]) -> usize {
        let u = rod.axis;
        let mut n = 0;
        match *region {
            Region::Box { min, max } => {
                for i in 0..8 {
                    let v = Vector::new(
                        if i & 1 == 0 { min[0] } else { max[0] },
                        if i & 2 == 0 { min[1] } else { max[1] },
                        if i & 4 == 0 { min[2] } else { max[2] },
                    );
                    out[n] = (v - rod.center).dot(u);
                    n += 1;
                }
                for k in 0..3 {
                    for c in [min[k], max[k]] {
                        n += tangencies(rod, Vector::AXES[k], c, &mut out[n..]);
                    }
                }
            }
            Region::Cylinder {
                base,
                axis,
                radius,
                height,
            } => {
                let (b, a) = (Vector::from_array(base), Vector::from_array(axis));
                let spread = radius * a.cross(u).length();
                let s0 = (b - rod.center).dot(u);
                let s1 = s0 + height * a.dot(u);
                for s in [s0 - spread, s0 + spread, s1 - spread, s1 + spread] {
                    out[n] = s;
                    n += 1;
                }
                for c in [a.dot(b), a.dot(b) + height] {
                    n += tangencies(rod, a, c, &mut out[n..]);
                }
            }
        }
        n
    }

    /// Area of the rod's disk at `s` inside the region (m²).
    fn area(&self, s: f64, tol: f64) -> f64 {
        let (h, r) = (self.rod.half_length, self.rod.radius);
        let beyond = (s.abs() - h).max(0.0);
        let rho2 = r * r - beyond * beyond;
        if rho2 <= 0.0 {
            return 0.0;
        }
        let rho = rho2.sqrt();
        let q = self.rod.point(s);
        // x-range from the constraint that does not depend on y
        let (x_lo, x_hi) = match *self.region {
            Region::Box { min, max } => {
                let k = self.face;
                match clip_slab(q[k], self.e1[k], min[k], max[k], -rho, rho) {
                    Some(r) => r,
                    None => return 0.0,
                }
            }
            Region::Cylinder {
                base, axis, height, ..
            } => {
                let a = Vector::from_array(axis);
                let t0 = (q - Vector::from_array(base)).dot(a);
                match clip_slab(t0, self.e1.dot(a), 0.0, height, -rho, rho) {
                    Some(r) => r,
                    None => return 0.0,
                }
            }
        };
        let a0 = (x_lo / rho).clamp(-1.0, 1.0).asin();
        let a1 = (x_hi / rho).clamp(-1.0, 1.0).asin();
        let chord = |alpha: f64| {
            let (sin, cos) = alpha.sin_cos();
            let (x, w) = (rho * sin, rho * cos);
            let origin = q + self.e1 * x;
            match self.line(origin) {
                Some((y0, y1)) => (y1.min(w) - y0.max(-w)).max(0.0) * w,
                None => 0.0,
            }
        };
        let mut xs = [0.0f64; 24];
        let n = self.inner_breaks(q, rho, &mut xs);
        let mut cuts = [0.0f64; 26];
        cuts[0] = a0;
        cuts[1] = a1;
        let mut m = 2;
        for &x in &xs[..n] {
            let alpha = (x / rho).clamp(-1.0, 1.0).asin();
            if alpha > a0 && alpha < a1 {
                cuts[m] = alpha;
                m += 1;
            }
        }
        let cuts = &mut cuts[..m];
        cuts.sort_by(f64::total_cmp);
        let piece_tol = tol / m as f64;
        cuts.windows(2)
            .map(|w| integrate_ends_smoothed(chord, w[0], w[1], piece_tol).0)
            .sum()
    }

    /// The x (across the lines, in the slice at `q` with disk radius `rho`) where the
    /// chord may kink or jump: where a region boundary meets the disk's rim, where two box
    /// faces' traces cross, where a cylinder's trace (an ellipse) starts and ends. Without
    /// them a boundary that clips a thin sliver off the disk could slip between the
    /// quadrature's nodes. Returns how many were written.
    fn inner_breaks(&self, q: Vector, rho: f64, out: &mut [f64; 24]) -> usize {
        let mut n = 0;
        let mut roots = [0.0f64; MAX_DEGREE];
        let (e1, e2) = (self.e1, self.e2);
        match *self.region {
            Region::Box { min, max } => {
                // each face trace: e1_j x + e2_j y = c
                let mut lines = [(0.0f64, 0.0f64, 0.0f64); 4];
                let mut nl = 0;
                for j in (0..3).filter(|&j| j != self.face) {
                    for bound in [min[j], max[j]] {
                        let (a, b, c) = (e1[j], e2[j], bound - q[j]);
                        lines[nl] = (a, b, c);
                        nl += 1;
                        if b == 0.0 {
                            if a != 0.0 {
                                out[n] = c / a;
                                n += 1;
                            }
                            continue;
                        }
                        // y = (c - a x)/b on x² + y² = ρ²
                        let k = roots_in(
                            &[
                                c * c / (b * b) - rho * rho,
                                -2.0 * a * c / (b * b),
                                1.0 + a * a / (b * b),
                            ],
                            -rho,
                            rho,
                            &mut roots,
                        );
                        for &x in &roots[..k] {
                            out[n] = x;
                            n += 1;
                        }
                    }
                }
                for i in 0..nl {
                    for j in i + 1..nl {
                        let ((a1, b1, c1), (a2, b2, c2)) = (lines[i], lines[j]);
                        let det = a1 * b2 - a2 * b1;
                        if det != 0.0 {
                            let x = (c1 * b2 - c2 * b1) / det;
                            if x.abs() < rho {
                                out[n] = x;
                                n += 1;
                            }
                        }
                    }
                }
            }
            Region::Cylinder {
                base, axis, radius, ..
            } => {
                // Across the axis the point q + x e1 + y e2 is at P + x E + y e2 (e2 ⊥ a, E ⊥
                // e2), so the trace is |P|² + 2x P·E + x²|E|² + 2y P·e2 + y² = R².
                let a = Vector::from_array(axis);
                let d0 = q - Vector::from_array(base);
                let p = d0 - a * d0.dot(a);
                let e = e1 - a * e1.dot(a);
                let (ee, pe, pf) = (e.length_squared(), p.dot(e), p.dot(e2));
                let c0 = p.length_squared() - radius * radius;
                // where the trace's y-interval closes: pf² = x² ee + 2 x pe + c0
                let k = roots_in(&[c0 - pf * pf, 2.0 * pe, ee], -rho, rho, &mut roots);
                for &x in &roots[..k] {
                    out[n] = x;
                    n += 1;
                }
                // where the trace meets the rim y² = ρ² - x²: subtracting, 2 y pf = -g(x) with
                // g = x² (ee - 1) + 2 x pe + c0 + ρ², hence g² = 4 pf² (ρ² - x²)
                let (g2, g1, g0) = (ee - 1.0, 2.0 * pe, c0 + rho * rho);
                let b2 = 4.0 * pf * pf;
                let quartic = [
                    g0 * g0 - b2 * rho * rho,
                    2.0 * g1 * g0,
                    g1 * g1 + 2.0 * g2 * g0 + b2,
                    2.0 * g2 * g1,
                    g2 * g2,
                ];
                let k = roots_in(&quartic, -rho, rho, &mut roots);
                for &x in &roots[..k] {
                    out[n] = x;
                    n += 1;
                }
            }
        }
        n
    }

    /// The y-interval of the line `origin + y e2` inside the region, the x-bounding
    /// constraint left out (already applied).
    fn line(&self, origin: Vector) -> Option<(f64, f64)> {
        let d = self.e2;
        match *self.region {
            Region::Box { min, max } => {
                let (mut t0, mut t1) = (f64::NEG_INFINITY, f64::INFINITY);
                for k in 0..3 {
                    if k != self.face {
                        (t0, t1) = clip_slab(origin[k], d[k], min[k], max[k], t0, t1)?;
                    }
                }
                Some((t0, t1))
            }
            Region::Cylinder {
                base, axis, radius, ..
            } => {
                let a = Vector::from_array(axis);
                let d0 = origin - Vector::from_array(base);
                let w0 = d0 - a * d0.dot(a);
                let wd = d - a * d.dot(a);
                quadratic_interval(
                    wd.length_squared(),
                    w0.dot(wd),
                    w0.length_squared() - radius * radius,
                )
            }
        }
    }
}

/// The s where the rod's disk touches the plane `normal · p = c` (unit normal): on the
/// cylinder part `|d0 + s ν| = r sqrt(1 - ν²)`, on a cap (σ = s ∓ h) the roots of
/// `σ² + 2 ν D σ + D² - r² (1 - ν²) = 0` with `D = d0 ± h ν`; `d0` is the centre's offset and
/// ν = normal · u. Writes up to six into `out`; returns how many.
fn tangencies(rod: &RodAxis, normal: Vector, c: f64, out: &mut [f64]) -> usize {
    let (h, r) = (rod.half_length, rod.radius);
    let d0 = normal.dot(rod.center) - c;
    let nu = normal.dot(rod.axis);
    let np = (1.0 - nu * nu).max(0.0).sqrt();
    let mut n = 0;
    let mut push = |s: f64, n: &mut usize| {
        if *n < out.len() {
            out[*n] = s;
            *n += 1;
        }
    };
    if nu != 0.0 {
        for sign in [-1.0, 1.0] {
            let s = (sign * r * np - d0) / nu;
            if s.abs() <= h {
                push(s, &mut n);
            }
        }
    }
    for end in [-1.0, 1.0] {
        let d = d0 + end * h * nu;
        let disc = r * r - d * d;
        if disc < 0.0 {
            continue;
        }
        for sign in [-1.0, 1.0] {
            let sigma = -nu * d + sign * np * disc.sqrt();
            if sigma * end >= 0.0 && sigma.abs() <= r {
                push(end * h + sigma, &mut n);
            }
        }
    }
    n
}

/// Volume fraction of the region filled by the rods (each rod's exact part inside), and the
/// rods' volume inside (m³).
pub fn volume_fraction(rods: &[RodState], region: &Region) -> (f64, f64) {
    let inside: f64 = rods.iter().map(|r| volume_inside(&r.axis, region)).sum();
    (inside / region.volume(), inside)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rod(center: Vector, axis: Vector, l: f64, r: f64) -> RodAxis {
        RodAxis {
            center,
            axis: axis.normalize(),
            half_length: 0.5 * l,
            radius: r,
        }
    }

    fn full(l: f64, r: f64) -> f64 {
        PI * r * r * l + 4.0 / 3.0 * PI * r * r * r
    }

    #[test]
    fn integral_of_a_rod_inside_is_its_volume() {
        let region = Region::Box {
            min: [-1.0; 3],
            max: [1.0; 3],
        };
        let a = rod(
            Vector::new(0.1, -0.2, 0.05),
            Vector::new(0.3, 0.5, -0.7),
            0.8,
            0.1,
        );
        let v = integrated_volume(&a, &region);
        assert!((v / full(0.8, 0.1) - 1.0).abs() < 1e-10, "{v}");
        let cyl = Region::Cylinder {
            base: [0.0, 0.0, -1.0],
            axis: [0.0, 0.6, 0.8],
            radius: 2.0,
            height: 2.5,
        };
        let v = integrated_volume(&a, &cyl);
        assert!((v / full(0.8, 0.1) - 1.0).abs() < 1e-10, "{v}");
    }

    /// A sphere on a cylinder's axis, wider than the cylinder: the sphere less the napkin
    /// ring, 4π/3 (r³ - (r² - R²)^(3/2)); the rod's axis is oblique so that the slices
    /// meet the curved surface in ellipses.
    #[test]
    fn sphere_in_a_narrower_cylinder() {
        let (r, big) = (0.3, 0.2);
        let cyl = Region::Cylinder {
            base: [0.0, 0.0, -1.0],
            axis: [0.0, 0.0, 1.0],
            radius: big,
            height: 2.0,
        };
        let expected = 4.0 * PI / 3.0 * (r * r * r - (r * r - big * big).powf(1.5));
        for axis in [Vector::new(0.3, 0.4, 0.5), Vector::Z, Vector::X] {
            let v = volume_inside(&rod(Vector::ZERO, axis, 0.0, r), &cyl);
            assert!(
                (v / expected - 1.0).abs() < 1e-9,
                "{axis:?}: {v} vs {expected}"
            );
        }
    }

    #[test]
    fn sphere_cut_by_a_plane_is_a_spherical_cap() {
        let r = 0.3;
        for d in [-0.25, -0.1, 0.0, 0.07, 0.2, 0.29] {
            // the face z = d cuts the sphere at the origin; the part above it is a cap of
            // height r - d
            let region = Region::Box {
                min: [-1.0, -1.0, d],
                max: [1.0, 1.0, 1.0],
            };
            let s = rod(Vector::ZERO, Vector::new(0.2, 0.3, 0.9), 0.0, r);
            let hc = r - d;
            let cap = PI * hc * hc * (3.0 * r - hc) / 3.0;
            let v = volume_inside(&s, &region);
            assert!((v / cap - 1.0).abs() < 1e-9, "d = {d}: {v} vs {cap}");
            // the same with a cylinder's end plane
            let cyl = Region::Cylinder {
                base: [0.0, 0.0, d],
                axis: [0.0, 0.0, 1.0],
                radius: 5.0,
                height: 3.0,
            };
            let v = volume_inside(&s, &cyl);
            assert!((v / cap - 1.0).abs() < 1e-9, "cyl d = {d}: {v} vs {cap}");
        }
    }

    #[test]
    fn rods_cut_in_halves() {
        let (l, r) = (0.6, 0.1);
        let region = Region::Box {
            min: [0.0, -1.0, -1.0],
            max: [2.0, 1.0, 1.0],
        };
        // axis across the face, centre on it; axis along the face, centre on it; oblique
        for axis in [Vector::X, Vector::Y, Vector::new(0.4, 0.5, -0.3)] {
            let v = volume_inside(&rod(Vector::ZERO, axis, l, r), &region);
            assert!((v / (0.5 * full(l, r)) - 1.0).abs() < 1e-9, "{axis:?}: {v}");
        }
        // a rod along a cylinder's axis, longer than it: the cylinder part only, π r² H
        let cyl = Region::Cylinder {
            base: [0.0, 0.0, -0.2],
            axis: [0.0, 0.0, 1.0],
            radius: 0.5,
            height: 0.4,
        };
        let v = volume_inside(&rod(Vector::ZERO, Vector::Z, 1.0, r), &cyl);
        let expected = PI * r * r * 0.4;
        assert!((v / expected - 1.0).abs() < 1e-9, "{v} vs {expected}");
        // a rod lying in a cylinder's end plane: half of it is inside
        let v = volume_inside(
            &rod(Vector::ZERO, Vector::X, 1.0, r),
            &Region::Cylinder {
                base: [0.0, 0.0, 0.0],
                axis: [0.0, 0.0, 1.0],
                radius: 2.0,
                height: 1.0,
            },
        );
        assert!((v / (0.5 * full(1.0, r)) - 1.0).abs() < 1e-9, "{v}");
    }

    /// Independent check on oblique cuts: Monte Carlo over the rod's bounding box, with an
    /// error bar from the binomial variance.
    #[test]
    fn oblique_cuts_match_monte_carlo() {
        let cases = [
            (
                rod(
                    Vector::new(0.95, 0.1, 0.98),
                    Vector::new(0.3, 0.7, 0.2),
                    0.5,
                    0.12,
                ),
                Region::Box {
                    min: [0.0; 3],
                    max: [1.0; 3],
                },
            ),
            (
                rod(
                    Vector::new(0.85, 0.2, 0.1),
                    Vector::new(0.6, -0.2, 0.7),
                    0.4,
                    0.1,
                ),
                Region::Cylinder {
                    base: [0.0, 0.0, 0.0],
                    axis: [0.0, 0.0, 1.0],
                    radius: 0.9,
                    height: 1.0,
                },
            ),
        ];
        let mut state = 987654321u64;
        let mut uniform = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        for (a, region) in cases {
            let region = region.checked("r").unwrap();
            let exact = volume_inside(&a, &region);
            let (p, q) = (a.point(-a.half_length), a.point(a.half_length));
            let lo = p.min(q) - Vector::splat(a.radius);
            let hi = p.max(q) + Vector::splat(a.radius);
            let n = 2_000_000;
            let mut hits = 0u64;
            for _ in 0..n {
                let x = lo + (hi - lo) * Vector::new(uniform(), uniform(), uniform());
                let (s, _) = crate::contact::geometry::closest_axis_parameters(
                    &a,
                    &RodAxis {
                        center: x,
                        axis: Vector::X,
                        half_length: 0.0,
                        radius: 0.0,
                    },
                );
                if (a.point(s) - x).length() <= a.radius && region.contains(x) {
                    hits += 1;
                }
            }
            let box_volume = (hi - lo).x * (hi - lo).y * (hi - lo).z;
            let f = hits as f64 / n as f64;
            let mc = f * box_volume;
            let sigma = (f * (1.0 - f) / n as f64).sqrt() * box_volume;
            assert!(exact > 0.0 && exact < full(2.0 * a.half_length, a.radius));
            assert!(
                (exact - mc).abs() < 4.0 * sigma,
                "{exact} vs {mc} ± {sigma}"
            );
        }
    }
}
