//! Contact stiffness of each pattern (paper section 3): line contacts (eqs 3-4, 12-13),
//! Hertz point contacts (eqs 9, 10, 11) and the elliptic contact of inclined cylinders
//! (eqs 14-19).
//!
//! The paper writes every law for one rod material against one other material. Here each law
//! is written with the effective modulus `E* = 1 / ((1 - ν₁²)/E₁ + (1 - ν₂²)/E₂)` (Johnson,
//! *Contact Mechanics*, eq 4.22) and, for rod on rod, the effective radius of Hertz theory, so
//! that two different materials or radii can touch; for equal rods of one material each
//! function reduces exactly to the paper's printed formula (the unit tests check that).

use super::elliptic::complete_integrals;
use std::f64::consts::PI;
use std::sync::OnceLock;

/// Effective modulus `E*` of two bodies in contact (Pa): the factor
/// `E_p E_w / ((1 - ν_p²) E_w + (1 - ν_w²) E_p)` of eq 9, and `E_p / (2 (1 - ν_p²))` for two
/// bodies of one material (eqs 10, 11, 14).
pub fn effective_modulus(e1: f64, nu1: f64, e2: f64, nu2: f64) -> f64 {
    1.0 / ((1.0 - nu1 * nu1) / e1 + (1.0 - nu2 * nu2) / e2)
}

/// Half-width `w` (m) of the contact strip of a line contact under load `load` (N) over the
/// length `length` (m): eq 3 for a cylinder on a wall (`effective_radius = r`) and eq 12 for two
/// parallel cylinders (`effective_radius = r/2`, `e_star = E/(2(1-ν²))`):
/// `w = sqrt(4 R* P / (π L E*))`.
pub fn line_contact_half_width(load: f64, length: f64, effective_radius: f64, e_star: f64) -> f64 {
    (4.0 * effective_radius * load / (PI * length * e_star)).sqrt()
}

/// Approach `δ_n` (m) of a line contact under load `load` (N), eq 4 (cylinder on wall) and
/// eq 13 (parallel cylinders), as printed in the paper:
/// `δ = P / (π L E*) (1.8864 + ln(L / 2w))` with `w` from eq 3 / 12.
///
/// Eq 13 reads `2P/(πL) (1-ν²)/E`, which is `P/(π L E*)` for one material, the form used here.
/// The paper's line approach is half of some textbook forms of the same result (Johnson
/// eq 5.39 counts the approach of both bodies' far fields); the paper's form is kept.
pub fn line_contact_deformation(load: f64, length: f64, effective_radius: f64, e_star: f64) -> f64 {
    if load <= 0.0 {
        return 0.0;
    }
    let w = line_contact_half_width(load, length, effective_radius, e_star);
    load / (PI * length * e_star) * (LINE_LOG_CONSTANT + (length / (2.0 * w)).ln())
}

/// The constant of eqs 4 and 13.
pub const LINE_LOG_CONSTANT: f64 = 1.8864;

/// Exact load `P` (N) of a line contact at approach `deformation` (m): the inverse of eq 4 /
/// eq 13, solved by Newton's method on `u = P/(π L E*)`, where `δ = u (C - ln(u)/2)` with
/// `C = 1.8864 + ln(L/2) - ln(4 R*)/2` is strictly increasing while `w < L e^1.39`, that is
/// for every load that keeps the strip narrower than the rod.
pub fn line_contact_load(deformation: f64, length: f64, effective_radius: f64, e_star: f64) -> f64 {
    if deformation <= 0.0 || length <= 0.0 {
        return 0.0;
    }
    let c = LINE_LOG_CONSTANT + (0.5 * length).ln() - 0.5 * (4.0 * effective_radius).ln();
    // Start from the root of δ = u C' with the log frozen at u = δ/C.
    let mut u = deformation / (c - 0.5 * (deformation / c).ln()).max(1.0);
    for _ in 0..30 {
        let f = u * (c - 0.5 * u.ln()) - deformation;
        let df = c - 0.5 * u.ln() - 0.5;
        let next = (u - f / df).max(0.1 * u);
        if (next - u).abs() <= 1e-15 * u {
            u = next;
            break;
        }
        u = next;
    }
    PI * length * e_star * u
}

/// How the linear spring of a line contact is taken from the non-linear eq 4 / eq 13.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LineLaw {
    /// The paper's choice (Figs 4, 5, eq 5): `F = k δ` with `k` the least-squares slope
    /// through the origin of `P` against `δ` for loads from 0 to `max_line_load * L`.
    Fitted {
        /// Upper end of the fitted load range per unit contact length (N/m).
        max_line_load: f64,
    },
    /// The exact inverse of eq 4 / eq 13, `P(δ)` (see [`line_contact_load`]).
    Exact,
}

impl Default for LineLaw {
    /// A line load up to 10 N/m, about 1.2 N on the paper's 117.04 mm rod: ten times the weight
    /// of the brass rod, the range of the forces in the chute.
    fn default() -> Self {
        LineLaw::Fitted {
            max_line_load: DEFAULT_MAX_LINE_LOAD,
        }
    }
}

/// Default upper end of the fitted line-load range (N/m), see [`LineLaw::default`].
pub const DEFAULT_MAX_LINE_LOAD: f64 = 10.0;

/// Number of load samples of the line fit (uniform in P, from P_max/N to P_max).
const LINE_FIT_SAMPLES: usize = 200;

/// Slope `k` (N/m) of `P` against `δ` of eq 4 / eq 13 fitted through the origin by least
/// squares for loads `P = L p`, `0 < p <= max_line_load` (Figs 4 and 5), and the R² of that
/// line (through the origin: `1 - Σ(P - kδ)² / Σ P²`).
///
/// Because `δ = p (A(p) + ln L) / (π E*)` with `A(p) = 1.8864 - ln 2 - ln w(p)`, the fit has a
/// closed form in three moments of the sample grid, which [`line_stiffness`] uses per contact;
/// this function does the fit by brute force over the samples, for validation.
pub fn line_stiffness_fit(
    length: f64,
    effective_radius: f64,
    e_star: f64,
    max_line_load: f64,
) -> (f64, f64) {
    let (mut spd, mut sdd, mut spp) = (0.0, 0.0, 0.0);
    let samples: Vec<(f64, f64)> = (1..=LINE_FIT_SAMPLES)
        .map(|i| {
            let p = length * max_line_load * i as f64 / LINE_FIT_SAMPLES as f64;
            (
                p,
                line_contact_deformation(p, length, effective_radius, e_star),
            )
        })
        .collect();
    for &(p, d) in &samples {
        spd += p * d;
        sdd += d * d;
        spp += p * p;
    }
    let k = spd / sdd;
    let sse: f64 = samples.iter().map(|&(p, d)| (p - k * d).powi(2)).sum();
    (k, 1.0 - sse / spp)
}

/// Moments of the fit grid, independent of material and geometry: `Σ q²`, `Σ q² B(q)`,
/// `Σ q² B(q)²` with `q = i/N` and `B(q) = 1.8864 - ln 2 - ln(q)/2`.
fn line_fit_moments() -> &'static [f64; 3] {
    static MOMENTS: OnceLock<[f64; 3]> = OnceLock::new();
    MOMENTS.get_or_init(|| {
        let mut m = [0.0; 3];
        for i in 1..=LINE_FIT_SAMPLES {
            let q = i as f64 / LINE_FIT_SAMPLES as f64;
            let b = LINE_LOG_CONSTANT - 2f64.ln() - 0.5 * q.ln();
            m[0] += q * q;
            m[1] += q * q * b;
            m[2] += q * q * b * b;
        }
        m
    })
}

/// Linear spring `k` (N/m) of a line contact of length `length` (m), eq 5 with the slope of
/// eq 4 (cylinder on wall, `effective_radius = r`) or eq 13 (parallel cylinders,
/// `effective_radius = r1 r2 / (r1 + r2)`), fitted as in [`line_stiffness_fit`] over line loads
/// up to `max_line_load` (N/m), in closed form (no sampling per contact).
pub fn line_stiffness(length: f64, effective_radius: f64, e_star: f64, max_line_load: f64) -> f64 {
    let strip = LineFitStrip::of(effective_radius, e_star, max_line_load);
    line_stiffness_on_strip(length, strip.log_half_width, e_star)
}

/// [`line_stiffness`] for a pair whose strip at the top of the fitted range is known:
/// `log_half_width` is [`LineFitStrip::log_half_width`] of the pair's effective radius and
/// modulus. Two rods' common stretch changes every step but their strip does not, so the
/// pipeline keeps the strip per pair and the law takes one logarithm per contact, not two.
pub fn line_stiffness_on_strip(length: f64, log_half_width: f64, e_star: f64) -> f64 {
    if length <= 0.0 {
        return 0.0;
    }
    let [m0, n1, n2] = *line_fit_moments();
    // δ_i = p_i (B_i + c) / (π E*), with c = ln L - ln(4 R* p_max / (π E*)) / 2.
    let c = length.ln() - log_half_width;
    length * PI * e_star * (n1 + c * m0) / (n2 + 2.0 * c * n1 + c * c * m0)
}

/// The strip of a line contact at the top of the fitted load range (eq 3 / eq 12 at the line
/// load `p_max`): what the fitted law (eq 5) takes from a pair's effective radius and modulus
/// alone, whatever the contact's length.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LineFitStrip {
    /// Half-width `w_max = sqrt(4 R* p_max / (π E*))` (m), see [`line_fit_half_width`].
    pub half_width: f64,
    /// `ln(4 R* p_max / (π E*)) / 2 = ln(w_max / 1 m)`: the logarithm of `w_max` in eq 5's
    /// fitted slope (dimensionless, `w_max` in metres).
    pub log_half_width: f64,
}

impl LineFitStrip {
    /// The strip of a pair of effective radius `effective_radius` (m) and effective modulus
    /// `e_star` (Pa) at the line load `max_line_load` (N/m).
    pub fn of(effective_radius: f64, e_star: f64, max_line_load: f64) -> LineFitStrip {
        let squared = 4.0 * effective_radius * max_line_load / (PI * e_star);
        LineFitStrip {
            half_width: squared.sqrt(),
            log_half_width: 0.5 * squared.ln(),
        }
    }
}

/// Half-width (m) of the line contact strip at the top of the fitted load range,
/// `sqrt(4 R* p_max / (π E*))` (eq 3 / eq 12 at the line load `p_max`): the fitted spring of
/// [`line_stiffness`] is built from strips up to this wide, and turns negative on a stretch
/// shorter than about 0.26 of it, so no stretch under a few of it is treated as a line.
pub fn line_fit_half_width(effective_radius: f64, e_star: f64, law: LineLaw) -> f64 {
    match law {
        LineLaw::Fitted { max_line_load } => {
            LineFitStrip::of(effective_radius, e_star, max_line_load).half_width
        }
        LineLaw::Exact => 0.0,
    }
}

/// Hertz constant `k` (N/m^1.5) of a hemispherical cap of radius `radius` (m) on a flat wall,
/// eq 9: `k = (4/3) sqrt(r) E*`.
pub fn cap_wall_stiffness(radius: f64, e_star: f64) -> f64 {
    4.0 / 3.0 * radius.sqrt() * e_star
}

/// Hertz constant `k` (N/m^1.5) of two hemispherical caps, eq 10: `k = (4/3) E* sqrt(R*)`,
/// `R* = r1 r2 / (r1 + r2)`; for equal caps of one material `sqrt(2r) E / (3 (1 - ν²))`.
pub fn cap_cap_stiffness(radius1: f64, radius2: f64, e_star: f64) -> f64 {
    4.0 / 3.0 * e_star * (radius1 * radius2 / (radius1 + radius2)).sqrt()
}

/// The ellipticity correction of eq 11: `0.974^(-3/2)`.
pub const CAP_CYLINDER_ELLIPTICITY: f64 = 0.974;

/// `0.974^(-3/2)`, eq 11's factor, as a literal (a `powf` per contact is wasted work; the
/// tests check it against `CAP_CYLINDER_ELLIPTICITY.powf(-1.5)`).
pub const CAP_CYLINDER_CORRECTION: f64 = 1.040_307_105_184_516_3;

/// Semi-major axis (m) of the contact ellipse of two cylinders of radii `r1`, `r2` (m)
/// crossing at `angle` (rad) with overlap `overlap` (m): `sqrt(δ / (2A))`, with `A` the smaller
/// principal relative curvature, `A = ((A+B) - (B-A))/2`, `A+B = (1/r1 + 1/r2)/2`,
/// `B-A = sqrt(1/r1² + 1/r2² + 2 cos 2θ/(r1 r2))/2` (Johnson eq 4.3); `sqrt(δ/(2A))` is the
/// Hertz radius `sqrt(R δ)` of a circular contact, applied to the major axis. Infinite for
/// parallel axes.
pub fn crossed_cylinder_major_semi_axis(r1: f64, r2: f64, angle: f64, overlap: f64) -> f64 {
    let sum = 0.5 * (1.0 / r1 + 1.0 / r2);
    let diff = 0.5
        * (1.0 / (r1 * r1) + 1.0 / (r2 * r2) + 2.0 * (2.0 * angle).cos() / (r1 * r2))
            .max(0.0)
            .sqrt();
    // sum - diff loses every digit at small angles; sum² - diff² = sin²θ / (r1 r2) exactly.
    let a = 0.5 * angle.sin().powi(2) / (r1 * r2) / (sum + diff);
    if a <= 0.0 {
        f64::INFINITY
    } else {
        (overlap / (2.0 * a)).sqrt()
    }
}

/// [`crossed_cylinder_major_semi_axis`] from the cosine of the crossing angle, with no
/// trigonometric call: `cos 2θ = 2 cos²θ - 1`, `sin²θ = 1 - cos²θ` (as precise as the angle
/// form for a cosine from a dot product of unit vectors: either way `sin²θ` carries an
/// absolute error of a few 1e-16).
pub fn crossed_cylinder_major_semi_axis_at_cos(r1: f64, r2: f64, cos: f64, overlap: f64) -> f64 {
    CrossedCurvatures::of(r1, r2).major_semi_axis_at_cos(cos, overlap)
}

/// The terms of two crossed cylinders' relative curvatures (eq 14's ellipse; Johnson,
/// *Contact Mechanics*, 4.3) that depend on their radii alone (the half sum `A + B`,
/// `1/r1² + 1/r2²`, `r1 r2`): a rod pair's contact takes them once per pair, not once per
/// step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CrossedCurvatures {
    /// `A + B = (1/r1 + 1/r2)/2` (1/m).
    half_sum: f64,
    /// `1/r1² + 1/r2²` (1/m²).
    inverse_squares: f64,
    /// `r1 r2` (m²).
    product: f64,
}

impl CrossedCurvatures {
    /// The terms of cylinders of radii `r1` and `r2` (m).
    pub fn of(r1: f64, r2: f64) -> CrossedCurvatures {
        CrossedCurvatures {
            half_sum: 0.5 * (1.0 / r1 + 1.0 / r2),
            inverse_squares: 1.0 / (r1 * r1) + 1.0 / (r2 * r2),
            product: r1 * r2,
        }
    }

    /// [`crossed_cylinder_major_semi_axis_at_cos`] of these cylinders (m).
    pub fn major_semi_axis_at_cos(&self, cos: f64, overlap: f64) -> f64 {
        let cos_sq = (cos * cos).min(1.0);
        let diff = 0.5
            * (self.inverse_squares + 2.0 * (2.0 * cos_sq - 1.0) / self.product)
                .max(0.0)
                .sqrt();
        // sum - diff loses every digit at small angles; sum² - diff² = sin²θ / (r1 r2) exactly.
        let a = 0.5 * (1.0 - cos_sq) / self.product / (self.half_sum + diff);
        if a <= 0.0 {
            f64::INFINITY
        } else {
            (overlap / (2.0 * a)).sqrt()
        }
    }
}

/// Hertz constant `k` (N/m^1.5) of a cap of radius `cap_radius` on the cylindrical part of a
/// rod of radius `cylinder_radius`, eq 11: `k = 0.974^(-3/2) (4/3) E* sqrt(R_e)` with the
/// mean-curvature radius `1/R_e = (2/r_cap + 1/r_cyl)/2` (`R_e = 2r/3` for equal radii, so that
/// the paper's `0.974^(-3/2) sqrt(8r/27) E/(1-ν²)` comes back). The 0.974 correction belongs
/// to the 2:1 curvature ratio of equal radii; for unequal radii it is kept as an approximation.
pub fn cap_cylinder_stiffness(cap_radius: f64, cylinder_radius: f64, e_star: f64) -> f64 {
    let re = 2.0 / (2.0 / cap_radius + 1.0 / cylinder_radius);
    CAP_CYLINDER_CORRECTION * 4.0 / 3.0 * e_star * re.sqrt()
}

/// Modulus `a` of the elliptic integrals for two cylinders crossing at `angle` (rad, in
/// (0, π/2]): the root of eq 19 with `b = cos θ` (eq 18 inverted: `cos 2θ = 2b² - 1`).
///
/// Returns `(a², 1 - a²)`; the complement is solved for directly, by bisection on its
/// logarithm, because it falls below 1e-10 for crossing angles under a degree.
pub fn inclined_cylinder_modulus(angle: f64) -> (f64, f64) {
    let target = 2.0 * (0.5 * angle).sin().powi(2); // 1 - b = 1 - cos θ
    if target >= 1.0 - 1e-15 {
        return (0.0, 1.0);
    }
    // 1 - b(m1) = 2 m1 (K - S) / ((1 - m1) S), with m1 = 1 - a²: rises from 0 (m1 -> 0) to 1.
    let one_minus_b = |m1: f64| {
        let (k, s) = integrals_of_complement(m1);
        2.0 * m1 * (k - s) / ((1.0 - m1) * s)
    };
    let (mut lo, mut hi) = (-700.0f64, 0.0f64); // ln m1
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if one_minus_b(mid.exp()) < target {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo < 1e-14 {
            break;
        }
    }
    let m1 = (0.5 * (lo + hi)).exp();
    (1.0 - m1, m1)
}

/// K and S of eqs 15 and 17 at the complementary parameter `m1 = 1 - a²`.
fn integrals_of_complement(m1: f64) -> (f64, f64) {
    if m1 < 1e-280 {
        return (f64::INFINITY, 1.0);
    }
    if m1 > 1e-3 {
        return complete_integrals((1.0 - m1).sqrt());
    }
    // Near a = 1, a from sqrt(1 - m1) loses m1's digits: use the AGM of (1, sqrt(m1)) directly.
    let (mut x, mut y) = (1.0f64, m1.sqrt());
    let a2 = 1.0 - m1;
    let mut sum = 0.5 * a2;
    let mut pow = 0.5;
    for _ in 0..64 {
        let c = 0.5 * (x - y);
        let xn = 0.5 * (x + y);
        y = (x * y).sqrt();
        x = xn;
        pow *= 2.0;
        sum += pow * c * c;
        if c.abs() < 1e-17 * x {
            break;
        }
    }
    let k = 0.5 * PI / x;
    (k, k * (1.0 - sum))
}

/// The factor `(2K / (π ε))^(-3/2)` of eq 14 at crossing angle `angle` (rad), with K, S, ε
/// from eqs 15-17 and the modulus from eq 19. It is 1 at 90° and grows without bound as the
/// angle falls.
pub fn inclined_cylinder_factor(angle: f64) -> f64 {
    let (_, m1) = inclined_cylinder_modulus(angle);
    let (k, s) = integrals_of_complement(m1);
    let eps = (2.0 * s / (PI * m1)).cbrt(); // eq 16
    (2.0 * k / (PI * eps)).powf(-1.5)
}

/// Smallest crossing angle (rad) eq 14 is tabulated for, 1e-4°. The classifier
/// ([`crate::contact::geometry::rod_rod_contact`]) makes cylinders that cross at small angles
/// parallel long before that for any overlap above 1e-14 m; below it the table's last value
/// is used.
pub const MIN_INCLINED_ANGLE: f64 = 1e-4 * PI / 180.0;

const TABLE_SIZE: usize = 8192;

/// `ln` of [`inclined_cylinder_factor`] tabulated uniformly in `ln θ` from
/// [`MIN_INCLINED_ANGLE`] to 90°, so the per-contact cost is one interpolation.
fn inclined_factor_table() -> &'static [f64] {
    static TABLE: OnceLock<Vec<f64>> = OnceLock::new();
    TABLE.get_or_init(|| {
        let (l0, l1) = (MIN_INCLINED_ANGLE.ln(), (0.5 * PI).ln());
        (0..TABLE_SIZE)
            .map(|i| {
                let t = l0 + (l1 - l0) * i as f64 / (TABLE_SIZE - 1) as f64;
                inclined_cylinder_factor(t.exp()).ln()
            })
            .collect()
    })
}

/// [`inclined_cylinder_factor`] from a table (relative error below 1e-6, checked in the
/// tests); angles below [`MIN_INCLINED_ANGLE`] are clamped to it.
pub fn inclined_cylinder_factor_fast(angle: f64) -> f64 {
    let table = inclined_factor_table();
    let (l0, l1) = (MIN_INCLINED_ANGLE.ln(), (0.5 * PI).ln());
    let x = ((angle.clamp(MIN_INCLINED_ANGLE, 0.5 * PI).ln() - l0) / (l1 - l0))
        * (TABLE_SIZE - 1) as f64;
    let i = (x.floor() as usize).min(TABLE_SIZE - 2);
    let f = x - i as f64;
    (table[i] * (1.0 - f) + table[i + 1] * f).exp()
}

/// Hertz constant `k` (N/m^1.5) of two cylinders crossing at `angle` (rad), eq 14:
/// `k = (2/3) sqrt(r) (2K/(π ε))^(-3/2) E/(1-ν²)`, here `(4/3) E* sqrt(r) (2K/(πε))^(-3/2)`
/// with `r = sqrt(r1 r2)` for unequal radii (the paper has one radius; exact for equal radii,
/// an approximation otherwise, where the ellipse is not circular even at 90°).
pub fn inclined_cylinder_stiffness(radius1: f64, radius2: f64, e_star: f64, angle: f64) -> f64 {
    4.0 / 3.0 * e_star * (radius1 * radius2).sqrt().sqrt() * inclined_cylinder_factor_fast(angle)
}

#[cfg(test)]
mod tests {
    use super::*;

    const R: f64 = 1.98e-3;
    const L: f64 = 117.04e-3;

    fn rel(a: f64, b: f64) -> f64 {
        ((a - b) / b).abs()
    }

    #[test]
    fn the_eq_11_correction_literal_is_its_power() {
        let exact = CAP_CYLINDER_ELLIPTICITY.powf(-1.5);
        assert!((CAP_CYLINDER_CORRECTION - exact).abs() <= 2.0 * f64::EPSILON * exact);
        // and the semi-axis from the cosine agrees with the one from the angle
        for deg in [0.5f64, 5.0, 30.0, 60.0, 89.0, 90.0] {
            let t = deg.to_radians();
            let (a, b) = (
                crossed_cylinder_major_semi_axis(1e-3, 2e-3, t, 1e-7),
                crossed_cylinder_major_semi_axis_at_cos(1e-3, 2e-3, t.cos(), 1e-7),
            );
            assert!(rel(a, b) < 1e-9, "{deg}: {a} {b}");
        }
    }

    #[test]
    fn point_laws_reduce_to_the_printed_formulas() {
        let (e, nu) = (103e9, 0.35);
        let es = effective_modulus(e, nu, e, nu);
        // eq 10 as printed
        let eq10 = (2.0 * R).sqrt() * e / (3.0 * (1.0 - nu * nu));
        assert!(rel(cap_cap_stiffness(R, R, es), eq10) < 1e-14);
        // eq 11 as printed
        let eq11 = 0.974f64.powf(-1.5) * (8.0 * R / 27.0).sqrt() * e / (1.0 - nu * nu);
        assert!(rel(cap_cylinder_stiffness(R, R, es), eq11) < 1e-14);
        // eq 9 as printed, brass on ABS
        let (ew, nuw) = (2.65e9, 0.35);
        let eq9 = 4.0 * R.sqrt() / 3.0 * e * ew / ((1.0 - nu * nu) * ew + (1.0 - nuw * nuw) * e);
        assert!(
            rel(
                cap_wall_stiffness(R, effective_modulus(e, nu, ew, nuw)),
                eq9
            ) < 1e-14
        );
    }

    /// Eq 10 is Hertz's sphere-on-sphere law (Johnson eq 4.22): k = (4/3) E* sqrt(R/2) for
    /// two spheres of radius R; eq 11 is Hertz with the mean-curvature radius 2r/3.
    #[test]
    fn point_laws_are_hertz() {
        let es = 1e9;
        assert!(
            rel(
                cap_cap_stiffness(R, R, es),
                4.0 / 3.0 * es * (R / 2.0).sqrt()
            ) < 1e-14
        );
        let hertz_2r3 = 4.0 / 3.0 * es * (2.0 * R / 3.0).sqrt();
        assert!(
            rel(
                cap_cylinder_stiffness(R, R, es) * 0.974f64.powf(1.5),
                hertz_2r3
            ) < 1e-14
        );
    }

    /// At 90° eq 19 gives a = 0, K = S = π/2, ε = 1: the crossed-cylinder limit
    /// (2/3) sqrt(r) E/(1-ν²), which equals the sphere of radius r on a flat (Johnson §4.2).
    #[test]
    fn inclined_law_at_right_angle_is_crossed_cylinders() {
        let (e, nu) = (3.14e9, 0.35);
        let es = effective_modulus(e, nu, e, nu);
        let k = inclined_cylinder_stiffness(R, R, es, 0.5 * PI);
        assert!(rel(k, 2.0 / 3.0 * R.sqrt() * e / (1.0 - nu * nu)) < 1e-9);
        assert!((inclined_cylinder_factor(0.5 * PI) - 1.0).abs() < 1e-12);
    }

    /// Eq 19 with a known modulus: choose a, compute b from the printed expression directly
    /// with the plain AGM integrals, take θ = acos(b), and solve back.
    #[test]
    fn modulus_solves_eq19() {
        for a in [0.2f64, 0.5, 0.8, 0.95, 0.999] {
            let (k, s) = complete_integrals(a);
            let a2 = a * a;
            let b = ((2.0 - a2) * s - 2.0 * (1.0 - a2) * k) / (a2 * s);
            let (a2_solved, _) = inclined_cylinder_modulus(b.acos());
            assert!((a2_solved - a2).abs() < 1e-9, "a = {a}: {a2_solved}");
        }
    }

    #[test]
    fn inclined_factor_grows_as_angle_falls_and_table_matches() {
        let mut last = 0.0;
        for deg in [90.0, 60.0, 45.0, 30.0, 15.0, 5.0, 1.0, 0.1] {
            let t = f64::to_radians(deg);
            let f = inclined_cylinder_factor(t);
            assert!(f > last, "{deg}°: {f} <= {last}");
            last = f;
        }
        for i in 0..500 {
            let t =
                MIN_INCLINED_ANGLE + (0.5 * PI - MIN_INCLINED_ANGLE) * (i as f64 + 0.37) / 500.0;
            let exact = inclined_cylinder_factor(t);
            assert!(
                rel(inclined_cylinder_factor_fast(t), exact) < 1e-6,
                "θ = {t}"
            );
        }
    }

    #[test]
    fn exact_line_load_inverts_eq4() {
        let es = effective_modulus(103e9, 0.35, 2.65e9, 0.35);
        for p in [1e-4, 0.01, 0.12, 1.0, 30.0] {
            let d = line_contact_deformation(p, L, R, es);
            assert!(rel(line_contact_load(d, L, R, es), p) < 1e-10, "P = {p}");
        }
    }

    #[test]
    fn closed_form_line_fit_equals_sampled_fit() {
        for (e1, e2) in [(3.14e9, 2.65e9), (103e9, 2.65e9), (103e9, 103e9)] {
            let es = effective_modulus(e1, 0.35, e2, 0.35);
            for (len, re) in [(L, R), (L, R / 2.0), (0.02, R / 2.0)] {
                let (k, r2) = line_stiffness_fit(len, re, es, DEFAULT_MAX_LINE_LOAD);
                assert!(rel(line_stiffness(len, re, es, DEFAULT_MAX_LINE_LOAD), k) < 1e-12);
                assert!(r2 > 0.99, "R² = {r2}");
            }
        }
    }

    /// Fig 4 (cylinder on wall, r = 1.98 mm, L = 117.04 mm): k from the slope of eq 4, checked
    /// against the secant P/δ of eq 4 evaluated by hand at the middle of the load range.
    /// At P = 0.585 N (p = 5 N/m), brass on ABS: w = sqrt(4 r P / (π L E*)),
    /// δ = P (1.8864 + ln(L/2w)) / (π L E*).
    #[test]
    fn line_k_of_fig4() {
        let es = 1.0 / (2.0 * (1.0 - 0.35f64 * 0.35) / 103e9 * 0.5 + (1.0 - 0.35 * 0.35) / 2.65e9);
        let p = 0.5 * DEFAULT_MAX_LINE_LOAD * L;
        let w = (4.0 * R * p / (PI * L * es)).sqrt();
        let secant = PI * L * es / (1.8864 + (L / (2.0 * w)).ln());
        let k = line_stiffness(L, R, es, DEFAULT_MAX_LINE_LOAD);
        // the slope over the range is within a few percent of the mid-range secant
        assert!(rel(k, secant) < 0.03, "k = {k}, secant {secant}");
        assert!(k > 7e7 && k < 1.2e8, "brass on ABS k = {k}");
    }
}
