//! Damping from the coefficient of restitution: eq 6 for the linear laws and Tsuji's `α` for
//! the Hertz law (eq 8).
//!
//! **Tensile end.** The printed eq 6 gives the rebound `e` exactly only if the contact is allowed
//! to pull at its end (the dashpot goes on acting until the overlap is zero). A real contact of
//! these materials does not pull, so by default ([`ContactEnd::NonTensile`]) the normal force is
//! clamped at zero and the contact ends when the force does. Clamping alone would raise the
//! rebound above `e` (0.632 instead of 0.6, Schwager & Pöschel 2007), so the damping is calibrated for the
//! clamped law instead: the damping ratio (linear) or `α` (Hertz) is found by bisection on the
//! rebound of the dimensionless contact equation, integrated with RK4. Both ends are offered;
//! each matches `e`.
//!
//! **Mass.** `m` in eqs 6 and 8 is the effective mass of the contact: for a head-on impact of
//! two free bodies the reduced mass `m_i m_j / (m_i + m_j)` (the body's own mass against a wall
//! or a fixed rod), so that it rebounds at exactly `e`, as it does against a wall. Off-centre
//! contacts take the mass the contact point presents along the normal, which includes the
//! bodies' rotational inertia (see [`super::law`]): the functions here take that mass as an
//! argument.

use std::f64::consts::PI;

/// What the normal force does at the end of a contact.
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "snake_case")]
pub enum ContactEnd {
    /// The force is clamped at zero: no pull. Damping is calibrated for the clamped law.
    #[default]
    NonTensile,
    /// The force may pull while the overlap lasts (the paper's eq 6 as printed).
    Tensile,
}

/// Damping ratio `ζ = 1 / sqrt(1 + (π / ln e)²)` of eq 6, so that `c = 2 ζ sqrt(m k)`.
/// Exact for a tensile end; `e = 1` gives 0.
pub fn eq6_damping_ratio(restitution: f64) -> f64 {
    if restitution >= 1.0 {
        return 0.0;
    }
    1.0 / (1.0 + (PI / restitution.ln()).powi(2)).sqrt()
}

/// Damping coefficient `c` (N s/m) of eq 6: `c = 2 ζ sqrt(m k)`, for mass `mass` (kg), linear
/// spring `k` (N/m) and damping ratio `ζ` (from [`linear_damping_ratio`]).
pub fn linear_damping_coefficient(mass: f64, stiffness: f64, damping_ratio: f64) -> f64 {
    2.0 * damping_ratio * (mass * stiffness).sqrt()
}

/// Damping ratio `ζ` of the linear law (eqs 5-6) that gives the rebound `restitution`, for the
/// chosen contact end: eq 6 itself when tensile, calibrated when not.
pub fn linear_damping_ratio(restitution: f64, end: ContactEnd) -> f64 {
    match end {
        ContactEnd::Tensile => eq6_damping_ratio(restitution),
        ContactEnd::NonTensile => memoized(Law::Linear, restitution, end, || {
            calibrate(restitution, 4.0, |z| rebound(Law::Linear, z, end))
        }),
    }
}

/// Tsuji's `α` of eq 8, `F = k δ^1.5 + α sqrt(m k) δ^(1/4) δ̇`, that gives the rebound
/// `restitution` for the chosen end (Tsuji, Tanaka & Ishida 1992: `α` depends on `e` alone).
pub fn hertz_damping_alpha(restitution: f64, end: ContactEnd) -> f64 {
    memoized(Law::Hertz, restitution, end, || {
        calibrate(restitution, 8.0, |a| rebound(Law::Hertz, a, end))
    })
}

/// The calibrations, kept for the process: each is a bisection over integrated impacts
/// (about 0.1 s of one core), a pure function of (law, e, end), and every world built with
/// the same restitution needs the same value (a test suite or a sweep builds hundreds).
fn memoized(law: Law, restitution: f64, end: ContactEnd, compute: impl FnOnce() -> f64) -> f64 {
    use std::collections::HashMap;
    use std::sync::{Mutex, OnceLock};
    type Key = (bool, u64, bool);
    static CACHE: OnceLock<Mutex<HashMap<Key, f64>>> = OnceLock::new();
    let key = (
        matches!(law, Law::Hertz),
        restitution.to_bits(),
        end == ContactEnd::Tensile,
    );
    let cache = CACHE.get_or_init(Default::default);
    if let Some(&value) = cache.lock().unwrap_or_else(|e| e.into_inner()).get(&key) {
        return value;
    }
    // computed outside the lock: two threads may both compute it, to the same value
    let value = compute();
    cache
        .lock()
        .unwrap_or_else(|e| e.into_inner())
        .insert(key, value);
    value
}

#[derive(Clone, Copy)]
enum Law {
    Linear,
    Hertz,
}

/// Rebound ratio of the dimensionless impact `x'' = -f(x) - d g(x) x'`, `x(0) = 0`,
/// `x'(0) = 1`, with `f = x, g = 2` (linear, d = ζ) or `f = x^1.5, g = x^0.25` (Hertz, d = α).
/// Any linear or Hertz impact scales to this one (time by `sqrt(m/k)` or
/// `(m² / (k² v))^(1/5)`), which is why `e` depends on `ζ` or `α` alone.
pub fn rebound_ratio_linear(damping_ratio: f64, end: ContactEnd) -> f64 {
    rebound(Law::Linear, damping_ratio, end)
}

/// See [`rebound_ratio_linear`]; Hertz with Tsuji's damping.
pub fn rebound_ratio_hertz(alpha: f64, end: ContactEnd) -> f64 {
    rebound(Law::Hertz, alpha, end)
}

fn rebound(law: Law, d: f64, end: ContactEnd) -> f64 {
    let force = |x: f64, v: f64| -> f64 {
        let xp = x.max(0.0);
        match law {
            Law::Linear => xp + 2.0 * d * v,
            // x^1.5 and x^0.25 in exact algebraic forms: 5x cheaper than powf
            Law::Hertz => {
                let root = xp.sqrt();
                xp * root + d * root.sqrt() * v
            }
        }
    };
    let h = 2e-4;
    let (mut x, mut v) = (0.0f64, 1.0f64);
    let accel = |x: f64, v: f64| {
        let f = force(x, v);
        if end == ContactEnd::NonTensile && f < 0.0 {
            0.0
        } else {
            -f
        }
    };
    for _ in 0..1_000_000 {
        let (k1x, k1v) = (v, accel(x, v));
        let (k2x, k2v) = (
            v + 0.5 * h * k1v,
            accel(x + 0.5 * h * k1x, v + 0.5 * h * k1v),
        );
        let (k3x, k3v) = (
            v + 0.5 * h * k2v,
            accel(x + 0.5 * h * k2x, v + 0.5 * h * k2v),
        );
        let (k4x, k4v) = (v + h * k3v, accel(x + h * k3x, v + h * k3v));
        let xn = x + h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
        let vn = v + h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
        if xn <= 0.0 && vn < 0.0 {
            // Overlap closed: interpolate the velocity at x = 0.
            let f = x / (x - xn);
            return -(v + f * (vn - v));
        }
        if end == ContactEnd::NonTensile && vn < 0.0 && force(xn, vn) <= 0.0 {
            // Force back to zero: the bodies separate from here at constant speed.
            let (f0, f1) = (force(x, v), force(xn, vn));
            let f = if f0 > f1 { f0 / (f0 - f1) } else { 1.0 };
            return -(v + f * (vn - v));
        }
        x = xn;
        v = vn;
    }
    0.0
}

/// Bisection for the damping parameter whose rebound is `target`, from `[0, upper]` widened
/// until it brackets the target; the rebound falls monotonically with damping.
fn calibrate(target: f64, upper: f64, rebound_of: impl Fn(f64) -> f64) -> f64 {
    if target >= 1.0 {
        return 0.0;
    }
    let (mut lo, mut hi) = (0.0, upper);
    while rebound_of(hi) > target && hi < 1e4 {
        lo = hi;
        hi *= 2.0;
    }
    for _ in 0..48 {
        let mid = 0.5 * (lo + hi);
        if rebound_of(mid) > target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The linear oscillator with tensile end rebounds at exp(-ζπ/sqrt(1-ζ²)) (any vibration
    /// text), which eq 6 inverts: the integrator must find that value.
    #[test]
    fn tensile_linear_rebound_is_the_oscillator_decrement() {
        for e in [0.3, 0.6, 0.9] {
            let z = eq6_damping_ratio(e);
            let analytic = (-z * PI / (1.0 - z * z).sqrt()).exp();
            assert!((analytic - e).abs() < 1e-12);
            assert!((rebound_ratio_linear(z, ContactEnd::Tensile) - e).abs() < 1e-6);
        }
    }

    /// Schwager & Pöschel (2007, Phys. Rev. E 75, 051304) give the rebound of the clamped linear
    /// dashpot in closed form for ζ < 1/√2: e = exp(-ζ/ω (π - atan(2ζω/(1 - 2ζ²)))), ω = sqrt(1-ζ²).
    #[test]
    fn nontensile_linear_rebound_matches_schwager_poschel() {
        for z in [0.05, 0.2, 0.4, 0.6] {
            let w = (1.0f64 - z * z).sqrt();
            let e = (-z / w * (PI - (2.0 * z * w / (1.0 - 2.0 * z * z)).atan())).exp();
            let got = rebound_ratio_linear(z, ContactEnd::NonTensile);
            assert!((got - e).abs() < 1e-5, "ζ = {z}: {got} vs {e}");
        }
    }

    #[test]
    fn calibrations_return_the_requested_rebound() {
        for end in [ContactEnd::Tensile, ContactEnd::NonTensile] {
            for e in [0.005, 0.1, 0.3, 0.6, 0.9, 0.99] {
                let z = linear_damping_ratio(e, end);
                assert!((rebound_ratio_linear(z, end) - e).abs() < 1e-6);
                let a = hertz_damping_alpha(e, end);
                assert!((rebound_ratio_hertz(a, end) - e).abs() < 1e-6);
            }
        }
        assert_eq!(linear_damping_ratio(1.0, ContactEnd::NonTensile), 0.0);
        assert!((rebound_ratio_hertz(0.0, ContactEnd::NonTensile) - 1.0).abs() < 1e-6);
    }

    /// Weak damping, against first-order perturbation theory (independent of the bisection and
    /// of the RK4 integration): an impact loses the dashpot's work over the undamped impact,
    /// `ΔE = α ∮ x^¼ |ẋ| dx` with `ẋ² = 1 - 0.8 x^2.5`, which the substitution `u = 0.8 x^2.5`
    /// turns into `2α · 0.4 √1.25 · B(½, 3/2) = α π/√5`; and `e² = 1 - 2ΔE`, so
    /// `(1 - e)/α → π/√5` as `e → 1`, at both ends (the Hertz dashpot vanishes with the
    /// overlap, so the clamp matters only at second order). The calibrated α approaches the
    /// slope within `(1 - e)/2` (the second-order term); the bound is `1 - e`.
    #[test]
    fn weak_hertz_damping_matches_the_perturbation_slope() {
        let slope = PI / 5f64.sqrt();
        for end in [ContactEnd::Tensile, ContactEnd::NonTensile] {
            for e in [0.999, 0.9999] {
                let measured = (1.0 - e) / hertz_damping_alpha(e, end);
                assert!(
                    (measured / slope - 1.0).abs() < 1.0 - e,
                    "{end:?}, e = {e}: (1 - e)/α = {measured}, π/√5 = {slope}"
                );
            }
        }
    }

    /// Clamping the printed eq 6 raises the rebound: the reason for the calibration.
    #[test]
    fn clamped_eq6_overshoots() {
        let z = eq6_damping_ratio(0.6);
        assert!((rebound_ratio_linear(z, ContactEnd::NonTensile) - 0.632).abs() < 1e-3);
    }
}
