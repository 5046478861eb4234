//! Complete elliptic integrals, for the inclined-cylinder stiffness (eqs 15 and 17).
//!
//! Both integrals are computed with the arithmetic-geometric mean (Abramowitz & Stegun 17.6),
//! which converges quadratically: six iterations reach f64 round-off for any modulus `a < 1`.

use std::f64::consts::FRAC_PI_2;

/// `K(a) = ∫_0^{π/2} dφ / sqrt(1 - a² sin² φ)` (eq 15), complete integral of the first kind,
/// for modulus `0 <= a < 1`.
pub fn complete_first_kind(a: f64) -> f64 {
    complete_integrals(a).0
}

/// `S(a) = ∫_0^{π/2} sqrt(1 - a² sin² φ) dφ` (eq 17), complete integral of the second kind
/// (usually written E(a); the paper calls it S), for modulus `0 <= a <= 1`.
pub fn complete_second_kind(a: f64) -> f64 {
    complete_integrals(a).1
}

/// Both complete integrals `(K(a), S(a))` from one arithmetic-geometric mean sequence.
pub fn complete_integrals(a: f64) -> (f64, f64) {
    debug_assert!((0.0..=1.0).contains(&a), "modulus {a} outside [0, 1]");
    if a >= 1.0 {
        return (f64::INFINITY, 1.0);
    }
    let mut x = 1.0;
    let mut y = (1.0 - a * a).sqrt();
    // S = K (1 - Σ 2^(n-1) c_n²), with c_0 = a (A&S 17.6.4).
    let mut sum = 0.5 * a * a;
    let mut pow = 0.5;
    for _ in 0..32 {
        let c = 0.5 * (x - y);
        let x_next = 0.5 * (x + y);
        y = (x * y).sqrt();
        x = x_next;
        pow *= 2.0;
        sum += pow * c * c;
        if c.abs() < 1e-17 * x {
            break;
        }
    }
    let k = FRAC_PI_2 / x;
    (k, k * (1.0 - sum))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Reference values: Abramowitz & Stegun table 17.1 (modular angle 45°, a = sin 45°),
    /// and the circle limit K = S = π/2.
    #[test]
    fn matches_tabulated_values() {
        let (k, s) = complete_integrals(0.0);
        assert!((k - FRAC_PI_2).abs() < 1e-15 && (s - FRAC_PI_2).abs() < 1e-15);
        let (k, s) = complete_integrals(std::f64::consts::FRAC_1_SQRT_2);
        assert!((k - 1.854_074_677_301_372).abs() < 1e-13, "K = {k}");
        assert!((s - 1.350_643_881_047_675).abs() < 1e-13, "S = {s}");
        // Modular angle 80°: K = 3.153385251887839, E = 1.040114395706011 (A&S 17.1).
        let (k, s) = complete_integrals(80f64.to_radians().sin());
        assert!((k - 3.153_385_251_887_839).abs() < 1e-12, "K = {k}");
        assert!((s - 1.040_114_395_706_011).abs() < 1e-12, "S = {s}");
    }

    /// Legendre's relation E K' + E' K - K K' = π/2 ties the two kinds together at
    /// complementary moduli: an identity the AGM code does not use.
    #[test]
    fn satisfies_legendre_relation() {
        for a in [0.1, 0.3, 0.5, 0.7, 0.9, 0.99] {
            let (k, e) = complete_integrals(a);
            let (kp, ep) = complete_integrals((1.0 - a * a).sqrt());
            let lhs = e * kp + ep * k - k * kp;
            assert!((lhs - FRAC_PI_2).abs() < 1e-12, "a = {a}: {lhs}");
        }
    }
}
