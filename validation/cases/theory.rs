//! Expected values, computed without the crate's stiffness, damping or friction code: the
//! paper's equations typed again as printed (Saeki & Arai, eqs 3-4, 9-14, 15-19), Hertz and
//! linear-oscillator impact theory, the rigid-body impulse solution of an oblique impact with
//! Coulomb friction, and the mass and inertia of a spherocylinder.
//!
//! Only material constants (Table 1) and geometry enter; densities are the model's documented
//! inputs (Table 1 gives none).

use std::f64::consts::PI;

/// Rod radius of the paper (m).
pub const R: f64 = 1.98e-3;
/// Cylinder length of the paper's rod (m), caps excluded.
pub const L: f64 = 117.04e-3;
/// Upper end of the fitted line-load range (N/m): the model's documented default.
pub const MAX_LINE_LOAD: f64 = 10.0;

/// An elastic material: E (Pa), ν, ρ (kg/m³).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mat {
    /// Young's modulus (Pa).
    pub e: f64,
    /// Poisson's ratio.
    pub nu: f64,
    /// Density (kg/m³).
    pub rho: f64,
}

/// Table 1, acrylic resin (density: the model's 1190 kg/m³).
pub const ACRYLIC: Mat = Mat {
    e: 3.14e9,
    nu: 0.35,
    rho: 1190.0,
};
/// Table 1, brass (density: the model's 8530 kg/m³).
pub const BRASS: Mat = Mat {
    e: 103e9,
    nu: 0.35,
    rho: 8530.0,
};
/// Table 1, ABS (density: the model's 1050 kg/m³).
pub const ABS: Mat = Mat {
    e: 2.65e9,
    nu: 0.35,
    rho: 1050.0,
};

/// `(1 - ν²)/E` (1/Pa).
pub fn compliance(m: Mat) -> f64 {
    (1.0 - m.nu * m.nu) / m.e
}

/// Eq 3 and eq 4 as printed: the approach δ (m) of a cylinder of radius `r` and length `len`
/// pressed on a wall with force `p` (N); `c_sum = (1-ν_p²)/E_p + (1-ν_w²)/E_w`.
pub fn eq4_deflection(p: f64, len: f64, r: f64, c_sum: f64) -> f64 {
    let w = (4.0 * r * p / (PI * len) * c_sum).sqrt(); // eq 3
    p / (PI * len) * c_sum * (1.8864 + (len / (2.0 * w)).ln()) // eq 4
}

/// Eq 12 and eq 13 as printed: two parallel cylinders of radius `r`, one material.
pub fn eq13_deflection(p: f64, len: f64, r: f64, m: Mat) -> f64 {
    let w = (4.0 * r * p / (PI * len * m.e) * (1.0 - m.nu * m.nu)).sqrt(); // eq 12
    2.0 * p / (PI * len) * ((1.0 - m.nu * m.nu) / m.e) * (1.8864 + (len / (2.0 * w)).ln())
}

/// Least-squares slope through the origin of P against δ, and the R² of that line
/// (`1 - Σ(P - kδ)²/ΣP²`), over loads `P_i = P_max i/n`, i = 1..n (`n` = 200, the grid the model
/// documents for its fit).
pub fn lsq_through_origin(p_max: f64, n: usize, delta: impl Fn(f64) -> f64) -> (f64, f64) {
    let pts: Vec<(f64, f64)> = (1..=n)
        .map(|i| {
            let p = p_max * i as f64 / n as f64;
            (p, delta(p))
        })
        .collect();
    let spd: f64 = pts.iter().map(|&(p, d)| p * d).sum();
    let sdd: f64 = pts.iter().map(|&(_, d)| d * d).sum();
    let spp: f64 = pts.iter().map(|&(p, _)| p * p).sum();
    let k = spd / sdd;
    let sse: f64 = pts.iter().map(|&(p, d)| (p - k * d).powi(2)).sum();
    (k, 1.0 - sse / spp)
}

/// Line stiffness (N/m) and R² of eq 4, cylinder on wall, over line loads up to `max_line_load`.
pub fn eq4_k(len: f64, r: f64, c_sum: f64, max_line_load: f64) -> (f64, f64) {
    lsq_through_origin(max_line_load * len, 200, |p| {
        eq4_deflection(p, len, r, c_sum)
    })
}

/// Line stiffness (N/m) and R² of eq 13, parallel cylinders.
pub fn eq13_k(len: f64, r: f64, m: Mat, max_line_load: f64) -> (f64, f64) {
    lsq_through_origin(max_line_load * len, 200, |p| eq13_deflection(p, len, r, m))
}

/// Eq 9 as printed: cap on wall (N/m^1.5).
pub fn eq9_k(r: f64, p: Mat, w: Mat) -> f64 {
    4.0 * r.sqrt() / 3.0 * p.e * w.e / ((1.0 - p.nu * p.nu) * w.e + (1.0 - w.nu * w.nu) * p.e)
}

/// Eq 10 as printed: cap on cap, one material (N/m^1.5).
pub fn eq10_k(r: f64, m: Mat) -> f64 {
    (2.0 * r).sqrt() * m.e / (3.0 * (1.0 - m.nu * m.nu))
}

/// Eq 11 as printed: cap on cylinder, one material (N/m^1.5).
pub fn eq11_k(r: f64, m: Mat) -> f64 {
    0.974f64.powf(-1.5) * (8.0 * r / 27.0).sqrt() * m.e / (1.0 - m.nu * m.nu)
}

/// Eq 14 as printed, with eqs 15-19 solved here (own quadrature and root finding):
/// two cylinders of one material crossing at `theta` (rad).
pub fn eq14_k(r: f64, m: Mat, theta: f64) -> f64 {
    2.0 / 3.0 * r.sqrt() * eq14_factor(theta) * m.e / (1.0 - m.nu * m.nu)
}

/// Adaptive Simpson quadrature of `f` on [a, b] to absolute tolerance `tol`.
pub fn adaptive_simpson(f: &dyn Fn(f64) -> f64, a: f64, b: f64, tol: f64) -> f64 {
    #[allow(clippy::too_many_arguments)]
    fn rec(
        f: &dyn Fn(f64) -> f64,
        a: f64,
        b: f64,
        fa: f64,
        fm: f64,
        fb: f64,
        whole: f64,
        tol: f64,
        depth: u32,
    ) -> f64 {
        let m = 0.5 * (a + b);
        let (lm, rm) = (0.5 * (a + m), 0.5 * (m + b));
        let (flm, frm) = (f(lm), f(rm));
        let left = (m - a) / 6.0 * (fa + 4.0 * flm + fm);
        let right = (b - m) / 6.0 * (fm + 4.0 * frm + fb);
        let delta = left + right - whole;
        if depth == 0 || delta.abs() <= 15.0 * tol {
            left + right + delta / 15.0
        } else {
            rec(f, a, m, fa, flm, fm, left, 0.5 * tol, depth - 1)
                + rec(f, m, b, fm, frm, fb, right, 0.5 * tol, depth - 1)
        }
    }
    let (fa, fb, fm) = (f(a), f(b), f(0.5 * (a + b)));
    let whole = (b - a) / 6.0 * (fa + 4.0 * fm + fb);
    rec(f, a, b, fa, fm, fb, whole, tol, 60)
}

/// Gauss-Legendre nodes and weights on [-1, 1] (20 points), by Newton's method on P_20.
fn gauss_legendre_20() -> &'static [(f64, f64)] {
    static GL: std::sync::OnceLock<Vec<(f64, f64)>> = std::sync::OnceLock::new();
    GL.get_or_init(|| {
        let n = 20;
        (0..n)
            .map(|i| {
                let mut x = (PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
                let mut dp = 1.0;
                for _ in 0..100 {
                    let (mut p0, mut p1) = (1.0, x);
                    for k in 2..=n {
                        let p2 = ((2 * k - 1) as f64 * x * p1 - (k - 1) as f64 * p0) / k as f64;
                        p0 = p1;
                        p1 = p2;
                    }
                    dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
                    let dx = p1 / dp;
                    x -= dx;
                    if dx.abs() < 1e-16 {
                        break;
                    }
                }
                (x, 2.0 / ((1.0 - x * x) * dp * dp))
            })
            .collect()
    })
}

/// ∫ f over [0, b], split geometrically at w, 2w, 4w, ... (20-point Gauss-Legendre on each
/// piece), for integrands that vary on the scale `w` near 0 and slowly further out.
fn geometric_quadrature(f: &dyn Fn(f64) -> f64, b: f64, w: f64) -> f64 {
    let gl = gauss_legendre_20();
    let mut edges = vec![0.0];
    let mut x = w.min(b);
    while x < b {
        edges.push(x);
        x *= 2.0;
    }
    edges.push(b);
    edges
        .windows(2)
        .map(|e| {
            let (c, h) = (0.5 * (e[0] + e[1]), 0.5 * (e[1] - e[0]));
            gl.iter().map(|&(t, wt)| wt * f(c + h * t)).sum::<f64>() * h
        })
        .sum()
}

/// K (eq 15) and S (eq 17) by quadrature, written with the complementary parameter
/// `m1 = 1 - a²` and φ → π/2 - ψ, so that `1 - a² sin²φ = m1 + a² sin²ψ` keeps its digits
/// when a is close to 1 (the integrand of K then peaks within sqrt(m1) of ψ = 0).
pub fn elliptic_ks(m1: f64) -> (f64, f64) {
    let a2 = 1.0 - m1;
    let g = move |psi: f64| m1 + a2 * psi.sin().powi(2);
    let w = m1.sqrt().min(0.5);
    let k = geometric_quadrature(&|psi| 1.0 / g(psi).sqrt(), 0.5 * PI, w);
    let s = geometric_quadrature(&|psi| g(psi).sqrt(), 0.5 * PI, w);
    (k, s)
}

/// Eq 18-19: the complementary parameter `1 - a²` for crossing angle `theta` (rad):
/// eq 18 gives `b = cos θ`; eq 19, `b = ((2 - a²)S - 2(1 - a²)K)/(a² S)`, is solved by bisection
/// on ln(1 - a²), using `1 - b = 2 m1 (K - S)/((1 - m1) S)` (eq 19 rearranged).
pub fn eq19_complement(theta: f64) -> f64 {
    let target = 1.0 - theta.cos();
    let (mut lo, mut hi) = (-60.0f64, 0.0f64); // ln m1
    for _ in 0..80 {
        let mid = 0.5 * (lo + hi);
        let m1 = mid.exp();
        let (k, s) = elliptic_ks(m1);
        let one_minus_b = 2.0 * m1 * (k - s) / ((1.0 - m1) * s);
        if one_minus_b < target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    (0.5 * (lo + hi)).exp()
}

/// The factor `(2K/(π ε))^(-3/2)` of eq 14, with ε from eq 16.
pub fn eq14_factor(theta: f64) -> f64 {
    if (theta - 0.5 * PI).abs() < 1e-15 {
        return 1.0; // a = 0: K = S = π/2, ε = 1
    }
    let m1 = eq19_complement(theta);
    let (k, s) = elliptic_ks(m1);
    let eps = (1.0 / m1 * 2.0 * s / PI).cbrt(); // eq 16
    (2.0 * k / (PI * eps)).powf(-1.5)
}

/// The constant of the undamped Hertz impact duration, `t_c = C (m*²/(k² v))^(1/5)`:
/// `C = 2 (5/4)^(2/5) ∫_0^1 dx / sqrt(1 - x^(5/2))` (Johnson, *Contact Mechanics*, §11.4:
/// `t_c = 2.94 δ_max / v`), integrated here with x = 1 - u² to remove the end singularity.
pub fn hertz_duration_constant() -> f64 {
    let f = |u: f64| {
        let x: f64 = 1.0 - u * u;
        let d = 1.0 - x.max(0.0).powf(2.5);
        if d <= 0.0 {
            // limit u -> 0: 2u / sqrt(5/2 u²)
            2.0 / 2.5f64.sqrt()
        } else {
            2.0 * u / d.sqrt()
        }
    };
    2.0 * 1.25f64.powf(0.4) * adaptive_simpson(&f, 0.0, 1.0, 1e-14)
}

/// Undamped Hertz impact `m ẍ = -k x^1.5` at approach speed `v`: (duration, peak overlap,
/// peak force). Peak overlap from energy, `½ m v² = (2/5) k δ^2.5`.
pub fn hertz_impact(m: f64, k: f64, v: f64) -> (f64, f64, f64) {
    let dmax = (5.0 * m * v * v / (4.0 * k)).powf(0.4);
    let tc = hertz_duration_constant() * (m * m / (k * k * v)).powf(0.2);
    (tc, dmax, k * dmax.powf(1.5))
}

/// Undamped linear impact `m ẍ = -k x`: (duration π sqrt(m/k), peak overlap v sqrt(m/k),
/// peak force k δ_max).
pub fn linear_impact(m: f64, k: f64, v: f64) -> (f64, f64, f64) {
    let w = (m / k).sqrt();
    (PI * w, v * w, k * v * w)
}

/// Force-time curve of the undamped Hertz impact (RK4 on the dimensionless equation), as
/// (t, F) points in (s, N).
pub fn hertz_force_curve(m: f64, k: f64, v: f64) -> Vec<(f64, f64)> {
    let t0 = (m * m / (k * k * v)).powf(0.2);
    let x0 = v * t0;
    let h = 1e-3;
    let (mut x, mut u, mut t) = (0.0f64, 1.0f64, 0.0f64);
    let acc = |x: f64| -x.max(0.0).powf(1.5);
    let mut pts = vec![(0.0, 0.0)];
    loop {
        let (k1x, k1v) = (u, acc(x));
        let (k2x, k2v) = (u + 0.5 * h * k1v, acc(x + 0.5 * h * k1x));
        let (k3x, k3v) = (u + 0.5 * h * k2v, acc(x + 0.5 * h * k2x));
        let (k4x, k4v) = (u + h * k3v, acc(x + h * k3x));
        x += h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
        u += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
        t += h;
        if x <= 0.0 {
            pts.push((t * t0, 0.0));
            break;
        }
        pts.push((t * t0, k * (x * x0).powf(1.5)));
    }
    pts
}

/// Force-time curve of the undamped linear impact, (t, F) in (s, N).
pub fn linear_force_curve(m: f64, k: f64, v: f64) -> Vec<(f64, f64)> {
    let w = (k / m).sqrt();
    (0..=200)
        .map(|i| {
            let t = PI / w * i as f64 / 200.0;
            (t, k * v / w * (w * t).sin())
        })
        .collect()
}

/// Mass of a spherocylinder (kg): `ρ (π r² L + 4/3 π r³)`.
pub fn rod_mass(r: f64, len: f64, rho: f64) -> f64 {
    rho * (PI * r * r * len + 4.0 / 3.0 * PI * r * r * r)
}

/// Principal moments `(I_x, I_z)` of a spherocylinder (kg m²), z along the axis: cylinder
/// `m_c (L²/12 + r²/4)`, `m_c r²/2`; each hemisphere `(83/320) m_h r²` about its centroid
/// (3r/8 from its flat face) carried by parallel axes to the centre, `(2/5) m_h r²` about the
/// axis.
pub fn rod_inertia(r: f64, len: f64, rho: f64) -> (f64, f64) {
    let mc = rho * PI * r * r * len;
    let mh = rho * 2.0 / 3.0 * PI * r * r * r; // one hemisphere
    let iz = 0.5 * mc * r * r + 2.0 * 0.4 * mh * r * r;
    let arm = 0.5 * len + 3.0 * r / 8.0;
    let ix = mc * (len * len / 12.0 + r * r / 4.0) + 2.0 * mh * (83.0 / 320.0 * r * r + arm * arm);
    (ix, iz)
}

/// A body in a planar oblique impact: mass, moment of inertia about the axis normal to the
/// plane of motion, and the distance from its centre of mass to the contact point, along
/// the contact normal. `mass = ∞` for a wall.
#[derive(Clone, Copy, Debug)]
pub struct ImpactBody {
    /// Mass (kg), infinite for a wall.
    pub mass: f64,
    /// Moment of inertia (kg m²), infinite for a wall.
    pub inertia: f64,
    /// Lever arm (m).
    pub arm: f64,
}

impl ImpactBody {
    /// An immovable wall.
    pub const WALL: ImpactBody = ImpactBody {
        mass: f64::INFINITY,
        inertia: f64::INFINITY,
        arm: 0.0,
    };
}

/// Velocities of a body in the plane (x tangential, z along the normal) and its spin about y.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Planar {
    /// Tangential velocity (m/s).
    pub vt: f64,
    /// Normal velocity (m/s).
    pub vn: f64,
    /// Spin about y (rad/s).
    pub w: f64,
}

/// The rigid-body impulse solution of a planar impact with Coulomb friction and a normal
/// restitution `e` (Newton), body 1 above body 2 (normal +z from 2 to 1), contact point at
/// `-arm1 z` from body 1's centre and `+arm2 z` from body 2's: the normal impulse is
/// `(1 + e) m* v_approach`; the tangential impulse stops the slip of the contact points if
/// `μ J_n` suffices (then the contact rolls: no reversal, no tangential compliance), and is
/// `μ J_n` against the slip otherwise (gross sliding). With `1/m_t = Σ 1/m_i + a_i²/I_i`
/// (`7/(2m)` for a solid sphere on a wall), the sliding limit is `|u| = μ (1+e) v_n m_t⁻¹ m*`.
pub fn oblique_impact(
    b1: ImpactBody,
    s1: Planar,
    b2: ImpactBody,
    s2: Planar,
    e: f64,
    mu: f64,
) -> (Planar, Planar) {
    let inv = |m: f64| if m.is_finite() { 1.0 / m } else { 0.0 };
    let m_star = 1.0 / (inv(b1.mass) + inv(b2.mass));
    let approach = s2.vn - s1.vn; // > 0 when closing
    let jn = (1.0 + e) * m_star * approach.max(0.0);
    let inv_mt = inv(b1.mass)
        + b1.arm * b1.arm * inv(b1.inertia)
        + inv(b2.mass)
        + b2.arm * b2.arm * inv(b2.inertia);
    // contact-point slip: u1 - u2, u1 = vt1 - w1 a1, u2 = vt2 + w2 a2 (spin about +y)
    let u = (s1.vt - s1.w * b1.arm) - (s2.vt + s2.w * b2.arm);
    let stick = u.abs() / inv_mt;
    let jt = -u.signum() * stick.min(mu * jn);
    let after1 = Planar {
        vt: s1.vt + jt * inv(b1.mass),
        vn: s1.vn + jn * inv(b1.mass),
        w: s1.w - b1.arm * jt * inv(b1.inertia),
    };
    let after2 = Planar {
        vt: s2.vt - jt * inv(b2.mass),
        vn: s2.vn - jn * inv(b2.mass),
        w: s2.w - b2.arm * jt * inv(b2.inertia),
    };
    (after1, after2)
}

/// Contact-point tangential velocity of body 1 (above the contact).
pub fn contact_velocity_1(b: ImpactBody, s: Planar) -> f64 {
    s.vt - s.w * b.arm
}

/// The rebound of a sphere (radius `r`, mass `m`, I = 2/5 m r²) on a flat wall under Hertz
/// (effective modulus `e_star`) and the no-slip Mindlin tangential spring `k_t = 8 G* a`
/// (a = sqrt(r δ)) capped by Coulomb (μ), no damping: the ratio of the centre's tangential
/// velocity after and before, for an impact at `speed` (m/s) `deg` degrees from the normal.
/// Integrated here with RK4 on (δ, δ̇, F_t, u) where u is the contact point's tangential
/// velocity, `m_t u̇ = F_t` with `1/m_t = 1/m + r²/I`, `Ḟ_t = -k_t u` (the incremental
/// force-history form), independently of the crate's stepping.
pub fn hertz_mindlin_tangential_restitution(
    r: f64,
    m: f64,
    e_star: f64,
    g_star: f64,
    mu: f64,
    speed: f64,
    deg: f64,
) -> f64 {
    let k = 4.0 / 3.0 * e_star * r.sqrt();
    let mt = m / 3.5;
    let t = deg.to_radians();
    let (vn, vt) = (speed * t.cos(), speed * t.sin());
    // state: overlap, its rate, tangential force, contact-point tangential velocity, impulse
    let deriv = |s: [f64; 5]| {
        let d = s[0].max(0.0);
        let fn_ = k * d * d.sqrt();
        let kt = 8.0 * g_star * (r * d).sqrt();
        [s[1], -fn_ / m, -kt * s[3], s[2] / mt, s[2]]
    };
    let duration = 3.2181 * (m * m / (k * k * vn)).powf(0.2);
    let h = duration / 20_000.0;
    let mut s = [0.0, vn, 0.0, vt, 0.0];
    loop {
        let add = |a: [f64; 5], b: [f64; 5], f: f64| {
            let mut o = a;
            for i in 0..5 {
                o[i] += b[i] * f;
            }
            o
        };
        let k1 = deriv(s);
        let k2 = deriv(add(s, k1, 0.5 * h));
        let k3 = deriv(add(s, k2, 0.5 * h));
        let k4 = deriv(add(s, k3, h));
        for i in 0..5 {
            s[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        let d = s[0].max(0.0);
        let limit = mu * k * d * d.sqrt();
        if s[2].abs() > limit {
            s[2] = limit.copysign(s[2]);
        }
        if s[0] <= 0.0 && s[1] < 0.0 {
            break;
        }
    }
    (vt + s[4] / m) / vt
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hertz_constant() {
        assert!((hertz_duration_constant() - 3.2181).abs() < 2e-4);
    }

    /// Abramowitz & Stegun table 17.1: modular angle 45° (m1 = 1/2) and 80°.
    #[test]
    fn elliptic_integrals_match_tables() {
        let (k, s) = elliptic_ks(0.5);
        assert!(
            (k - 1.854_074_677_301_372).abs() < 1e-13 && (s - 1.350_643_881_047_675).abs() < 1e-13
        );
        let m1 = 10f64.to_radians().sin().powi(2);
        let (k, s) = elliptic_ks(m1);
        assert!(
            (k - 3.153_385_251_887_839).abs() < 1e-12 && (s - 1.040_114_395_706_011).abs() < 1e-12
        );
    }
}
