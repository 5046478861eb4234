//! Appending numbers and CSV fields to a `String` without allocating: the row writers of
//! the energy series, the impact table and the contact network reuse one buffer.

use std::fmt::Write as _;

/// Appends `v` as [`super::fmt_num`] formats it (the shortest text that reads back to the
/// same `f64`; exponent form below 1e-5 and from 1e15), without allocating.
pub(crate) fn push_number(out: &mut String, v: f64) {
    let a = v.abs();
    let _ = if v == 0.0 || !v.is_finite() || (1e-5..1e15).contains(&a) {
        write!(out, "{v}")
    } else {
        write!(out, "{v:e}")
    };
}

/// Appends `values` separated by `separator`.
pub(crate) fn push_numbers(out: &mut String, values: &[f64], separator: char) {
    for (i, v) in values.iter().enumerate() {
        if i > 0 {
            out.push(separator);
        }
        push_number(out, *v);
    }
}

/// Appends an integer.
pub(crate) fn push_integer(out: &mut String, v: impl std::fmt::Display) {
    let _ = write!(out, "{v}");
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_read_back_exactly() {
        let mut out = String::new();
        for v in [0.0, -2.5, 0.117, 1e-9, 3.3e-12, 1.0e20, 12345.678] {
            out.clear();
            push_number(&mut out, v);
            assert_eq!(out.parse::<f64>().unwrap(), v, "{out}");
            assert_eq!(out, super::super::fmt_num(v));
        }
        out.clear();
        push_numbers(&mut out, &[1.0, 2.5], ',');
        assert_eq!(out, "1,2.5");
    }
}
