//! Real roots of small polynomials (degree <= 4) in an interval, without allocation: the
//! roots of the derivative split the interval into monotone pieces, each bisected where it
//! changes sign. A double root (a tangency) shows as a critical point where the polynomial
//! is zero to rounding, and is kept too.

/// Highest degree handled.
pub const MAX_DEGREE: usize = 4;

/// `p(x)` for coefficients in ascending order.
fn eval(c: &[f64], x: f64) -> f64 {
    c.iter().rev().fold(0.0, |acc, &k| acc * x + k)
}

/// The real roots of `Σ c_k x^k` in `[a, b]`, ascending, written into `out`; returns how many.
/// Leading coefficients that are zero compared with the others (1e-14 of the largest) are
/// dropped, so a degenerate quartic is solved as the cubic or quadratic it is.
pub fn roots_in(c: &[f64], a: f64, b: f64, out: &mut [f64; MAX_DEGREE]) -> usize {
    let scale = c.iter().fold(0.0f64, |m, k| m.max(k.abs()));
    if scale == 0.0 || a.is_nan() || b.is_nan() || b <= a {
        return 0;
    }
    let mut n = c.len().min(MAX_DEGREE + 1);
    while n > 1 && c[n - 1].abs() <= 1e-14 * scale {
        n -= 1;
    }
    let c = &c[..n];
    match n {
        0 | 1 => 0,
        2 => {
            let x = -c[0] / c[1];
            if x >= a && x <= b {
                out[0] = x;
                1
            } else {
                0
            }
        }
        _ => {
            let mut d = [0.0f64; MAX_DEGREE];
            for k in 1..n {
                d[k - 1] = c[k] * k as f64;
            }
            let mut crit = [0.0f64; MAX_DEGREE];
            let m = roots_in(&d[..n - 1], a, b, &mut crit);
            let mut points = [0.0f64; MAX_DEGREE + 2];
            points[0] = a;
            points[1..=m].copy_from_slice(&crit[..m]);
            points[m + 1] = b;
            let points = &points[..m + 2];
            let tiny = 1e-13 * scale;
            let mut found = 0;
            let mut push = |x: f64, found: &mut usize| {
                if *found < MAX_DEGREE && (*found == 0 || x > out[*found - 1]) {
                    out[*found] = x;
                    *found += 1;
                }
            };
            for w in points.windows(2) {
                let (mut lo, mut hi) = (w[0], w[1]);
                let (flo, fhi) = (eval(c, lo), eval(c, hi));
                if flo.abs() <= tiny {
                    push(lo, &mut found);
                }
                if (flo < 0.0) != (fhi < 0.0) && flo.abs() > tiny && fhi.abs() > tiny {
                    for _ in 0..200 {
                        let mid = 0.5 * (lo + hi);
                        if !(mid > lo && mid < hi) {
                            break;
                        }
                        if (eval(c, mid) < 0.0) == (flo < 0.0) {
                            lo = mid;
                        } else {
                            hi = mid;
                        }
                    }
                    push(0.5 * (lo + hi), &mut found);
                }
            }
            let last = points[points.len() - 1];
            if eval(c, last).abs() <= tiny {
                push(last, &mut found);
            }
            found
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn roots_of_products() {
        let mut out = [0.0; 4];
        // (x - 0.1)(x + 0.5)(x - 0.7)(x - 2) = expanded
        let r = [0.1, -0.5, 0.7, 2.0];
        let mut c = [1.0, 0.0, 0.0, 0.0, 0.0];
        for root in r {
            let mut next = [0.0; 5];
            for k in 0..5 {
                next[k] = -root * c[k] + if k > 0 { c[k - 1] } else { 0.0 };
            }
            c = next;
        }
        let n = roots_in(&c, -1.0, 1.0, &mut out);
        assert_eq!(n, 3);
        for (x, e) in out[..3].iter().zip([-0.5, 0.1, 0.7]) {
            assert!((x - e).abs() < 1e-12, "{x} {e}");
        }
        // a double root: (x - 0.3)²
        let n = roots_in(&[0.09, -0.6, 1.0], -1.0, 1.0, &mut out);
        assert!(n >= 1 && (out[0] - 0.3).abs() < 1e-7, "{:?}", &out[..n]);
    }
}
