//! Globally adaptive Gauss–Kronrod (7-15) quadrature, as QUADPACK's QAG: the interval with the
//! largest error estimate (QUADPACK's, from `|K15 - G7|`) is bisected until the sum of the estimates is within
//! the tolerance. The intervals live in a fixed array on the stack (no allocation; this runs
//! inside nested integrals), so a budget of [`MAX_SEGMENTS`] caps the work: a jump the
//! caller did not split at converges only linearly, and stops there.

/// Most intervals one integral is cut into.
pub const MAX_SEGMENTS: usize = 96;

const XGK: [f64; 8] = [
    0.991_455_371_120_812_6,
    0.949_107_912_342_758_5,
    0.864_864_423_359_769_1,
    0.741_531_185_599_394_4,
    0.586_087_235_467_691_1,
    0.405_845_151_377_397_2,
    0.207_784_955_007_898_5,
    0.0,
];
const WGK: [f64; 8] = [
    0.022_935_322_010_529_22,
    0.063_092_092_629_978_55,
    0.104_790_010_322_250_2,
    0.140_653_259_715_525_9,
    0.169_004_726_639_267_9,
    0.190_350_578_064_785_4,
    0.204_432_940_075_298_9,
    0.209_482_141_084_727_8,
];
/// Gauss weights of the 7-point rule, at XGK[1], XGK[3], XGK[5], XGK[7].
const WG: [f64; 4] = [
    0.129_484_966_168_869_7,
    0.279_705_391_489_276_7,
    0.381_830_050_505_118_9,
    0.417_959_183_673_469_4,
];

/// `(K15, error estimate)` on `[a, b]`: QUADPACK's estimate, `|K15 - G7|` scaled by
/// `(200 |K15 - G7| / I_asc)^1.5` (`I_asc` the integral of `|f - mean|`), which is close to the
/// true error for smooth integrands and never above the plain difference's scale.
fn kronrod(f: &mut impl FnMut(f64) -> f64, a: f64, b: f64) -> (f64, f64) {
    let (c, h) = (0.5 * (a + b), 0.5 * (b - a));
    let fc = f(c);
    let mut values = [(0.0f64, 0.0f64); 7];
    let mut k = WGK[7] * fc;
    let mut g = WG[3] * fc;
    for i in 0..7 {
        let x = h * XGK[i];
        let (f1, f2) = (f(c - x), f(c + x));
        values[i] = (f1, f2);
        k += WGK[i] * (f1 + f2);
        if i % 2 == 1 {
            g += WG[i / 2] * (f1 + f2);
        }
    }
    let mean = 0.5 * k;
    let mut asc = WGK[7] * (fc - mean).abs();
    for i in 0..7 {
        asc += WGK[i] * ((values[i].0 - mean).abs() + (values[i].1 - mean).abs());
    }
    let asc = asc * h.abs();
    let mut err = ((k - g) * h).abs();
    if asc != 0.0 && err != 0.0 {
        err = asc * (200.0 * err / asc).powf(1.5).min(1.0);
    }
    (k * h, err)
}

/// `∫ f` over `[a, b]` to the absolute tolerance `tol`; returns the integral and the error
/// estimate left.
pub fn integrate(mut f: impl FnMut(f64) -> f64, a: f64, b: f64, tol: f64) -> (f64, f64) {
    if a.is_nan() || b.is_nan() || b <= a {
        return (0.0, 0.0);
    }
    let mut seg = [(0.0f64, 0.0f64, 0.0f64, 0.0f64); MAX_SEGMENTS];
    let (v, e) = kronrod(&mut f, a, b);
    seg[0] = (a, b, v, e);
    let mut n = 1;
    let mut error = e;
    while error > tol && n < MAX_SEGMENTS {
        let worst = (0..n)
            .max_by(|&i, &j| seg[i].3.total_cmp(&seg[j].3))
            .unwrap_or(0);
        let (lo, hi, _, e0) = seg[worst];
        let mid = 0.5 * (lo + hi);
        if !(mid > lo && mid < hi) {
            break; // at the resolution of f64
        }
        let (v1, e1) = kronrod(&mut f, lo, mid);
        let (v2, e2) = kronrod(&mut f, mid, hi);
        seg[worst] = (lo, mid, v1, e1);
        seg[n] = (mid, hi, v2, e2);
        n += 1;
        error += e1 + e2 - e0;
    }
    // Re-add: the running sums drift by rounding over many updates.
    let total = seg[..n].iter().map(|s| s.2).sum();
    let error = seg[..n].iter().map(|s| s.3).sum();
    (total, error)
}

/// `∫ f` over `[a, b]` after the change of variable `x = a + (b - a)(3t² - 2t³)`, whose
/// Jacobian `6t(1 - t)` vanishes at both ends: an end-point singularity `(x - a)^p`
/// becomes `t^(2p+1)`, so the square-root and power-3/2 ends that a slice or chord has where
/// a boundary starts to cut it no longer need dozens of bisections.
pub fn integrate_ends_smoothed(
    mut f: impl FnMut(f64) -> f64,
    a: f64,
    b: f64,
    tol: f64,
) -> (f64, f64) {
    if a.is_nan() || b.is_nan() || b <= a {
        return (0.0, 0.0);
    }
    let w = b - a;
    integrate(
        |t: f64| {
            let x = a + w * t * t * (3.0 - 2.0 * t);
            f(x) * 6.0 * w * t * (1.0 - t)
        },
        0.0,
        1.0,
        tol,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn smooth_and_singular_integrands() {
        let (v, _) = integrate(|x| x.sin(), 0.0, std::f64::consts::PI, 1e-13);
        assert!((v - 2.0).abs() < 1e-13, "{v}");
        // a square-root end point, as at a chord's end
        let (v, _) = integrate(|x| x.sqrt(), 0.0, 1.0, 1e-12);
        assert!((v - 2.0 / 3.0).abs() < 1e-11, "{v}");
        // a kink
        let (v, _) = integrate(|x: f64| (x - 0.3).abs(), 0.0, 1.0, 1e-13);
        assert!((v - (0.09 + 0.49) / 2.0).abs() < 1e-12, "{v}");
        let (v, _) = integrate_ends_smoothed(|x: f64| (1.0 - x * x).powf(1.5), 0.0, 1.0, 1e-14);
        assert!((v - 3.0 * std::f64::consts::PI / 16.0).abs() < 1e-13, "{v}");
    }
}
