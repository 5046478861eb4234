//! JSON pointers (RFC 6901) into a scene, with one extension: a segment that is exactly `*`
//! stands for every member of an object or every element of an array, so that
//! `/pairs/*/friction` sets the friction of every pair at once.
//!
//! Setting a value follows JSON Patch's `replace` for existing locations and `add` for a new
//! member of an existing object: every segment but the last must exist, and an array index
//! must be within the array. A missing optional field (`/rods/0/velocity`) can be given whole;
//! its parts (`/rods/0/velocity/0`) cannot, since nothing would say what the other parts are.

use serde_json::Value;
use std::fmt;

/// A parsed pointer: its text as written and its unescaped segments.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Pointer {
    text: String,
    segments: Vec<String>,
}

impl fmt::Display for Pointer {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.text)
    }
}

/// Escapes one segment for a pointer's text (`~` as `~0`, `/` as `~1`).
fn escape(segment: &str) -> String {
    segment.replace('~', "~0").replace('/', "~1")
}

fn kind(v: &Value) -> &'static str {
    match v {
        Value::Null => "null",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Array(_) => "an array",
        Value::Object(_) => "an object",
    }
}

/// The index of an array element, as RFC 6901 writes it (digits, no leading zero).
fn array_index(segment: &str) -> Option<usize> {
    let digits = !segment.is_empty() && segment.bytes().all(|b| b.is_ascii_digit());
    if !digits || (segment.len() > 1 && segment.starts_with('0')) {
        return None;
    }
    segment.parse().ok()
}

impl Pointer {
    /// Parses a pointer. It must start with `/` (the empty pointer, the whole scene, is
    /// refused: a sweep changes values in a scene, it does not replace it) and may use the
    /// escapes `~0` (`~`) and `~1` (`/`).
    pub fn parse(text: &str) -> Result<Pointer, String> {
        if text.is_empty() {
            return Err("the empty pointer would replace the whole scene; \
                        address a value inside it, e.g. \"/duration\""
                .to_string());
        }
        let Some(rest) = text.strip_prefix('/') else {
            return Err("a JSON pointer starts with '/', e.g. \"/pairs/default/friction\"".into());
        };
        let mut segments = Vec::new();
        for raw in rest.split('/') {
            let mut s = String::with_capacity(raw.len());
            let mut chars = raw.chars();
            while let Some(c) = chars.next() {
                if c != '~' {
                    s.push(c);
                    continue;
                }
                match chars.next() {
                    Some('0') => s.push('~'),
                    Some('1') => s.push('/'),
                    _ => {
                        return Err(format!(
                            "segment \"{raw}\": '~' must be followed by 0 (for '~') or 1 (for '/')"
                        ))
                    }
                }
            }
            segments.push(s);
        }
        Ok(Pointer {
            text: text.to_string(),
            segments,
        })
    }

    fn from_segments(segments: Vec<String>) -> Pointer {
        let text = segments.iter().map(|s| format!("/{}", escape(s))).collect();
        Pointer { text, segments }
    }

    /// The pointer's text, as written.
    pub fn as_str(&self) -> &str {
        &self.text
    }

    /// Whether a segment is the wildcard `*`.
    pub fn has_wildcard(&self) -> bool {
        self.segments.iter().any(|s| s == "*")
    }

    /// The concrete locations this pointer addresses in `doc`: itself without a wildcard,
    /// else one per member or element matched, in document order. Every location's parent
    /// must exist (see the module documentation); a wildcard must match at least one.
    pub fn expand(&self, doc: &Value) -> Result<Vec<Pointer>, String> {
        let mut found = Vec::new();
        self.expand_from(doc, 0, &mut Vec::new(), &mut found)?;
        Ok(found)
    }

    fn expand_from(
        &self,
        node: &Value,
        depth: usize,
        prefix: &mut Vec<String>,
        found: &mut Vec<Pointer>,
    ) -> Result<(), String> {
        let here = || Pointer::from_segments(prefix.clone()).text;
        let at = |p: String| {
            if p.is_empty() {
                "the scene".to_string()
            } else {
                p
            }
        };
        let segment = &self.segments[depth];
        let last = depth + 1 == self.segments.len();
        if segment == "*" {
            let children: Vec<(String, &Value)> = match node {
                Value::Object(m) => m.iter().map(|(k, v)| (k.clone(), v)).collect(),
                Value::Array(a) => a
                    .iter()
                    .enumerate()
                    .map(|(i, v)| (i.to_string(), v))
                    .collect(),
                other => {
                    return Err(format!(
                        "'*' needs an object or an array, and {} is {}",
                        at(here()),
                        kind(other)
                    ))
                }
            };
            if children.is_empty() {
                return Err(format!("'*' matches nothing: {} is empty", at(here())));
            }
            for (key, child) in children {
                prefix.push(key);
                if last {
                    found.push(Pointer::from_segments(prefix.clone()));
                } else {
                    self.expand_from(child, depth + 1, prefix, found)?;
                }
                prefix.pop();
            }
            return Ok(());
        }
        let child = match node {
            Value::Object(m) => match m.get(segment) {
                Some(c) => Some(c),
                None if last => None,
                None => {
                    let keys: Vec<&str> = m.keys().map(String::as_str).collect();
                    return Err(format!(
                        "{} has no member \"{segment}\" (members: {})",
                        at(here()),
                        if keys.is_empty() {
                            "none".to_string()
                        } else {
                            keys.join(", ")
                        }
                    ));
                }
            },
            Value::Array(a) => {
                let Some(i) = array_index(segment) else {
                    return Err(format!(
                        "{} is an array: \"{segment}\" is not an index (0, 1, ...)",
                        at(here())
                    ));
                };
                match a.get(i) {
                    Some(c) => Some(c),
                    None => {
                        return Err(format!(
                            "{} has {} element(s), no index {i}",
                            at(here()),
                            a.len()
                        ))
                    }
                }
            }
            other => {
                return Err(format!(
                    "{} is {}, which has no member \"{segment}\"",
                    at(here()),
                    kind(other)
                ))
            }
        };
        prefix.push(segment.clone());
        let result = match child {
            _ if last => {
                found.push(Pointer::from_segments(prefix.clone()));
                Ok(())
            }
            Some(c) => self.expand_from(c, depth + 1, prefix, found),
            None => unreachable!("a missing member is an error before the last segment"),
        };
        prefix.pop();
        result
    }

    /// The value at this (concrete) location, if any.
    pub fn get<'a>(&self, doc: &'a Value) -> Option<&'a Value> {
        let mut node = doc;
        for s in &self.segments {
            node = match node {
                Value::Object(m) => m.get(s)?,
                Value::Array(a) => a.get(array_index(s)?)?,
                _ => return None,
            };
        }
        Some(node)
    }

    /// Sets the value at this concrete location (no wildcard; see [`Pointer::expand`]):
    /// replaces an existing value or adds a new member to an existing object.
    pub fn set(&self, doc: &mut Value, value: Value) -> Result<(), String> {
        let Some((last, parents)) = self.segments.split_last() else {
            return Err("the empty pointer addresses the whole scene".to_string());
        };
        let mut node = doc;
        for s in parents {
            node = match node {
                Value::Object(m) => m.get_mut(s),
                Value::Array(a) => array_index(s).and_then(|i| a.get_mut(i)),
                _ => None,
            }
            .ok_or_else(|| format!("{}: no such location", self.text))?;
        }
        match node {
            Value::Object(m) => {
                m.insert(last.clone(), value);
                Ok(())
            }
            Value::Array(a) => {
                let slot = array_index(last).and_then(|i| a.get_mut(i));
                let slot = slot.ok_or_else(|| format!("{}: no such array element", self.text))?;
                *slot = value;
                Ok(())
            }
            other => Err(format!(
                "{}: the parent is {}, not an object or array",
                self.text,
                kind(other)
            )),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn doc() -> Value {
        json!({
            "pairs": { "default": { "friction": 0.3 }, "a-b": { "friction": 0.4 } },
            "rods": [ { "position": [0.1, 0.0, 0.002] }, { "position": [0.2, 0.0, 0.002] } ],
            "duration": 0.5,
            "odd/key~": 1
        })
    }

    #[test]
    fn parses_escapes_and_refuses_bad_text() {
        let p = Pointer::parse("/odd~1key~0").unwrap();
        assert_eq!(p.get(&doc()), Some(&json!(1)));
        assert!(Pointer::parse("").unwrap_err().contains("whole scene"));
        assert!(Pointer::parse("pairs")
            .unwrap_err()
            .contains("starts with '/'"));
        assert!(Pointer::parse("/a~2").unwrap_err().contains("'~'"));
    }

    #[test]
    fn wildcards_expand_in_document_order() {
        let p = Pointer::parse("/pairs/*/friction").unwrap();
        let found: Vec<String> = p
            .expand(&doc())
            .unwrap()
            .iter()
            .map(|p| p.to_string())
            .collect();
        assert_eq!(found, ["/pairs/a-b/friction", "/pairs/default/friction"]);
        let p = Pointer::parse("/rods/*/position/0").unwrap();
        assert_eq!(p.expand(&doc()).unwrap().len(), 2);
        let err = Pointer::parse("/duration/*")
            .unwrap()
            .expand(&doc())
            .unwrap_err();
        assert!(err.contains("/duration is a number"), "{err}");
    }

    #[test]
    fn bad_locations_are_explained() {
        let e = |t: &str| Pointer::parse(t).unwrap().expand(&doc()).unwrap_err();
        assert!(e("/rods/5/position").contains("/rods has 2 element(s), no index 5"));
        assert!(e("/rods/x").contains("not an index"));
        assert!(e("/rods/01").contains("not an index"));
        let m = e("/pairs/brass-abs/friction");
        assert!(
            m.contains("/pairs has no member \"brass-abs\"") && m.contains("default"),
            "{m}"
        );
        assert!(e("/duration/0").contains("/duration is a number"));
        // A new member of an existing object is a location (the scene decides if it is known).
        assert!(Pointer::parse("/rods/0/velocity")
            .unwrap()
            .expand(&doc())
            .is_ok());
        assert!(e("/rods/0/velocity/0").contains("/rods/0 has no member \"velocity\""));
    }

    #[test]
    fn set_replaces_and_adds() {
        let mut d = doc();
        Pointer::parse("/rods/1/position/0")
            .unwrap()
            .set(&mut d, json!(0.25))
            .unwrap();
        assert_eq!(d["rods"][1]["position"][0], json!(0.25));
        Pointer::parse("/rods/0/velocity")
            .unwrap()
            .set(&mut d, json!([1, 0, 0]))
            .unwrap();
        assert_eq!(d["rods"][0]["velocity"], json!([1, 0, 0]));
        assert!(Pointer::parse("/rods/9")
            .unwrap()
            .set(&mut d, json!(1))
            .is_err());
    }
}
