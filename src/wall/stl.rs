//! Reading STL files, ASCII and binary, into a triangle soup (three corners per triangle, in
//! the file's units and winding).
//!
//! **Which format.** A binary STL is an 80-byte header, a little-endian `u32` triangle count
//! and 50 bytes per triangle; an ASCII one starts with `solid`. Many binary exporters also
//! begin their header with `solid`, so the start alone decides nothing: a file whose length is
//! exactly `84 + 50 n` for the count `n` it declares is binary; otherwise a file that starts
//! with `solid` and is plain text (ASCII printable characters and white space only) is ASCII;
//! anything else is read as binary and reported as such (too short, truncated, or trailing
//! bytes).
//!
//! **What is checked.** Every coordinate must be a finite number (NaN and infinities are
//! refused, naming the line or the triangle); an ASCII facet must have exactly three vertices
//! and its keywords in order. The facet normals are not read: the winding gives the normal
//! (STL normals are often zero or stale). Nothing here panics on any input; every error names
//! the file and where in it.

use crate::error::DemError;
use rapier3d_f64::math::Vector;

/// Bytes before the triangles of a binary STL: the header and the count.
const BINARY_HEADER: usize = 84;
/// Bytes per triangle of a binary STL: normal, three corners (12 `f32`) and a `u16`.
const BINARY_TRIANGLE: usize = 50;

/// The triangles of an STL file's bytes; `path` names the file in errors.
pub fn parse_stl(bytes: &[u8], path: &str) -> Result<Vec<[Vector; 3]>, DemError> {
    if declared_binary_length(bytes) == Some(bytes.len()) {
        return parse_binary(bytes, path);
    }
    let starts_solid = bytes
        .iter()
        .position(|b| !b.is_ascii_whitespace())
        .is_some_and(|i| bytes[i..].starts_with(b"solid"));
    let text = bytes
        .iter()
        .all(|&b| b.is_ascii_graphic() || b.is_ascii_whitespace());
    if starts_solid && text {
        // ASCII bytes are valid UTF-8
        let s = std::str::from_utf8(bytes).map_err(|_| DemError::file(path, "not text"))?;
        return parse_ascii(s, path);
    }
    parse_binary(bytes, path)
}

/// The length a binary STL with the count it declares would have, if it has a count.
fn declared_binary_length(bytes: &[u8]) -> Option<usize> {
    let count = u32::from_le_bytes(bytes.get(80..84)?.try_into().ok()?) as usize;
    count
        .checked_mul(BINARY_TRIANGLE)?
        .checked_add(BINARY_HEADER)
}

fn parse_binary(bytes: &[u8], path: &str) -> Result<Vec<[Vector; 3]>, DemError> {
    let Some(expected) = declared_binary_length(bytes) else {
        return Err(DemError::file(
            path,
            format!(
                "{} bytes: neither an ASCII STL (starting with \"solid\", plain text) nor a \
                 binary one (at least {BINARY_HEADER} bytes)",
                bytes.len()
            ),
        ));
    };
    let count = (expected - BINARY_HEADER) / BINARY_TRIANGLE;
    if bytes.len() != expected {
        let what = if bytes.len() < expected {
            "truncated"
        } else {
            "trailing bytes"
        };
        return Err(DemError::file(
            path,
            format!(
                "binary STL {what}: the header declares {count} triangles ({expected} bytes), \
                 the file has {} bytes",
                bytes.len()
            ),
        ));
    }
    let mut triangles = Vec::with_capacity(count);
    for (t, record) in bytes[BINARY_HEADER..]
        .chunks_exact(BINARY_TRIANGLE)
        .enumerate()
    {
        let value = |k: usize| {
            let at = 12 + 4 * k; // after the normal
            f32::from_le_bytes([record[at], record[at + 1], record[at + 2], record[at + 3]])
        };
        let mut corners = [Vector::ZERO; 3];
        for (c, corner) in corners.iter_mut().enumerate() {
            for axis in 0..3 {
                let v = value(3 * c + axis);
                if !v.is_finite() {
                    return Err(DemError::file(
                        path,
                        format!(
                            "triangle {t}: vertex {c} coordinate {} is {v}, not a finite number",
                            ["x", "y", "z"][axis]
                        ),
                    ));
                }
                corner[axis] = f64::from(v);
            }
        }
        triangles.push(corners);
    }
    Ok(triangles)
}

/// The words of a text with their line numbers (from 1).
struct Words<'a> {
    lines: std::iter::Enumerate<std::str::Lines<'a>>,
    current: Option<(usize, std::str::SplitAsciiWhitespace<'a>)>,
    last_line: usize,
}

impl<'a> Words<'a> {
    fn new(text: &'a str) -> Self {
        Words {
            lines: text.lines().enumerate(),
            current: None,
            last_line: 1,
        }
    }

    /// The next word and its line.
    fn next(&mut self) -> Option<(usize, &'a str)> {
        loop {
            if let Some((line, words)) = &mut self.current {
                if let Some(w) = words.next() {
                    return Some((*line, w));
                }
            }
            let (i, line) = self.lines.next()?;
            self.last_line = i + 1;
            self.current = Some((i + 1, line.split_ascii_whitespace()));
        }
    }

    /// The rest of the current line (a solid's name, ignored).
    fn skip_line(&mut self) {
        self.current = None;
    }
}

fn parse_ascii(text: &str, path: &str) -> Result<Vec<[Vector; 3]>, DemError> {
    let mut words = Words::new(text);
    let mut triangles = Vec::new();
    let err = |line: usize, reason: String| DemError::file(path, format!("line {line}: {reason}"));
    let expect = |words: &mut Words, keyword: &str| -> Result<usize, DemError> {
        match words.next() {
            Some((line, w)) if w.eq_ignore_ascii_case(keyword) => Ok(line),
            Some((line, w)) => Err(err(line, format!("expected \"{keyword}\", found \"{w}\""))),
            None => Err(err(
                words.last_line,
                format!("file ends where \"{keyword}\" is expected"),
            )),
        }
    };
    let mut solids = 0;
    while let Some((line, w)) = words.next() {
        if !w.eq_ignore_ascii_case("solid") {
            return Err(err(line, format!("expected \"solid\", found \"{w}\"")));
        }
        solids += 1;
        words.skip_line();
        loop {
            let Some((line, w)) = words.next() else {
                return Err(err(
                    words.last_line,
                    "file ends inside a solid (no \"endsolid\")".into(),
                ));
            };
            if w.eq_ignore_ascii_case("endsolid") {
                words.skip_line();
                break;
            }
            if !w.eq_ignore_ascii_case("facet") {
                return Err(err(
                    line,
                    format!("expected \"facet\" or \"endsolid\", found \"{w}\""),
                ));
            }
            expect(&mut words, "normal")?;
            for _ in 0..3 {
                // the normal's components: not used (the winding gives the normal), but present
                if words.next().is_none() {
                    return Err(err(
                        words.last_line,
                        "file ends inside a facet normal".into(),
                    ));
                }
            }
            expect(&mut words, "outer")?;
            expect(&mut words, "loop")?;
            let mut corners = [Vector::ZERO; 3];
            for (c, corner) in corners.iter_mut().enumerate() {
                let line = expect(&mut words, "vertex").map_err(|e| match e {
                    DemError::File { path, reason } if c > 0 => DemError::File {
                        path,
                        reason: format!("{reason} (a facet has exactly three vertices)"),
                    },
                    e => e,
                })?;
                for axis in 0..3 {
                    let Some((l, w)) = words.next() else {
                        return Err(err(line, "file ends inside a vertex".into()));
                    };
                    let v: f64 = w.parse().map_err(|_| {
                        err(l, format!("vertex coordinate \"{w}\" is not a number"))
                    })?;
                    if !v.is_finite() {
                        return Err(err(
                            l,
                            format!("vertex coordinate \"{w}\" is not a finite number"),
                        ));
                    }
                    corner[axis] = v;
                }
            }
            expect(&mut words, "endloop").map_err(|e| match e {
                DemError::File { path, reason } => DemError::File {
                    path,
                    reason: format!("{reason} (a facet has exactly three vertices)"),
                },
                e => e,
            })?;
            expect(&mut words, "endfacet")?;
            triangles.push(corners);
        }
    }
    if solids == 0 {
        return Err(DemError::file(path, "empty: no \"solid\""));
    }
    Ok(triangles)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ascii_facets_are_read_with_their_winding() {
        let text =
            "solid t\n facet normal 0 0 0\n  outer loop\n   vertex 0 0 0\n   vertex 1 0 0\n   \
                    vertex 0 1 0.5e-1\n  endloop\n endfacet\nendsolid t\n";
        let t = parse_stl(text.as_bytes(), "t.stl").unwrap();
        assert_eq!(
            t,
            vec![[Vector::ZERO, Vector::X, Vector::new(0.0, 1.0, 0.05)]]
        );
    }

    #[test]
    fn a_fourth_vertex_is_named_with_its_line() {
        let text =
            "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\n\
                    vertex 1 1 0\nendloop\nendfacet\nendsolid\n";
        let e = parse_stl(text.as_bytes(), "t.stl").unwrap_err().to_string();
        assert!(
            e.contains("t.stl: line 7") && e.contains("three vertices"),
            "{e}"
        );
    }
}
