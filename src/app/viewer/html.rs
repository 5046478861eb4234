//! The page: `assets/viewer/page.html` with the data block, three.js and the viewer's script
//! put in, each escaped so that nothing it contains can end the element it sits in.

use std::borrow::Cow;

/// The page's skeleton: markup, style and the three markers below.
const PAGE: &str = include_str!("../../../assets/viewer/page.html");
/// three.js and its OrbitControls as one script defining `RapierRodsThree` (see
/// `assets/vendor/three/README.md` for the version and how it is made).
pub const THREE_JS: &str = include_str!("../../../assets/vendor/three/three-orbit.iife.min.js");
/// The viewer itself: scene, playback, controls and the test hook.
pub const VIEWER_JS: &str = include_str!("../../../assets/viewer/viewer.js");

const TITLE_MARKER: &str = "@@TITLE@@";
const DATA_MARKER: &str = "@@DATA@@";
const SCRIPT_MARKER: &str = "@@SCRIPT@@";

/// The whole page for a data block (`json`, the JSON text of `data::encode`).
pub fn page(title: &str, json: &str) -> String {
    let script = format!("{}\n{}", escape_script(THREE_JS), escape_script(VIEWER_JS));
    let data = escape_json(json);
    let title = escape_text(title);
    let mut out = String::with_capacity(PAGE.len() + script.len() + data.len() + title.len());
    // One pass over the skeleton: text put in is never searched for markers again.
    let mut rest = PAGE;
    while let Some(at) = rest.find("@@") {
        out.push_str(&rest[..at]);
        let tail = &rest[at..];
        let (value, marker): (&str, &str) = if tail.starts_with(TITLE_MARKER) {
            (&title, TITLE_MARKER)
        } else if tail.starts_with(DATA_MARKER) {
            (&data, DATA_MARKER)
        } else if tail.starts_with(SCRIPT_MARKER) {
            (&script, SCRIPT_MARKER)
        } else {
            ("@@", "@@")
        };
        out.push_str(value);
        rest = &tail[marker.len()..];
    }
    out.push_str(rest);
    out
}

/// JSON made safe inside `<script type="application/json">`: `<`, `>` and `&` occur only in
/// JSON strings, where their `\u` escapes mean the same, so no `</script>` or `<!--` is left.
pub fn escape_json(json: &str) -> Cow<'_, str> {
    if !json.contains(['<', '>', '&']) {
        return Cow::Borrowed(json);
    }
    Cow::Owned(
        json.replace('<', "\\u003c")
            .replace('>', "\\u003e")
            .replace('&', "\\u0026"),
    )
}

/// JavaScript made safe inside `<script>`: `</script` (any case) becomes `<\/script` and
/// `<!--` becomes `<\x21--`, which read the same inside strings, template literals and
/// regular expressions, the only places a script can hold them. (The scripts inlined here
/// hold neither, which a test checks; this keeps it so if a new three.js should.)
pub fn escape_script(js: &str) -> Cow<'_, str> {
    let lower = js.to_ascii_lowercase();
    if !lower.contains("</script") && !lower.contains("<!--") {
        return Cow::Borrowed(js);
    }
    let mut out = String::with_capacity(js.len() + 16);
    let mut i = 0;
    while i < js.len() {
        if lower[i..].starts_with("</script") {
            out.push_str("<\\/");
            i += 2;
        } else if lower[i..].starts_with("<!--") {
            out.push_str("<\\x21--");
            i += 4;
        } else {
            let c = js[i..].chars().next().expect("i is on a char boundary");
            out.push(c);
            i += c.len_utf8();
        }
    }
    Cow::Owned(out)
}

/// Text made safe in HTML element content.
pub fn escape_text(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_marker_is_in_the_skeleton_once() {
        for m in [TITLE_MARKER, DATA_MARKER, SCRIPT_MARKER] {
            assert_eq!(PAGE.matches(m).count(), 1, "{m}");
        }
    }

    #[test]
    fn the_inlined_scripts_hold_nothing_to_escape() {
        for js in [THREE_JS, VIEWER_JS] {
            assert!(matches!(escape_script(js), Cow::Borrowed(_)));
        }
    }

    #[test]
    fn the_bundle_exports_every_three_class_the_viewer_uses() {
        // viewer.js calls three.js as `T.Name`; viewer/vendor_three.mjs bundles exactly
        // those, and esbuild lists each export as `Name:()=>`.
        let mut rest = VIEWER_JS;
        let mut used = 0;
        while let Some(at) = rest.find("T.") {
            let name: String = rest[at + 2..]
                .chars()
                .take_while(|c| c.is_ascii_alphanumeric())
                .collect();
            let starts_word = at == 0 || !rest.as_bytes()[at - 1].is_ascii_alphanumeric();
            if starts_word && name.starts_with(|c: char| c.is_ascii_uppercase()) {
                assert!(
                    THREE_JS.contains(&format!("{name}:()=>")),
                    "viewer.js uses T.{name}, which the bundle lacks: run `npm run vendor` in viewer/"
                );
                used += 1;
            }
            rest = &rest[at + 2..];
        }
        assert!(used > 20, "{used}");
    }

    #[test]
    fn scripts_and_json_cannot_end_their_element() {
        let js = "const a = '</SCRIPT><script>alert(1)</script>'; const b = /<!--/;";
        let safe = escape_script(js);
        assert!(!safe.to_ascii_lowercase().contains("</script"), "{safe}");
        assert!(!safe.contains("<!--"), "{safe}");
        assert_eq!(
            safe,
            "const a = '<\\/SCRIPT><script>alert(1)<\\/script>'; const b = /<\\x21--/;"
        );
        let json = r#"{"title":"a </script> & <!-- b"}"#;
        let safe = escape_json(json);
        assert!(!safe.contains('<') && !safe.contains('&'));
        let back: serde_json::Value = serde_json::from_str(&safe).unwrap();
        assert_eq!(back["title"], "a </script> & <!-- b");
    }

    #[test]
    fn text_put_in_is_not_searched_for_markers() {
        let html = page("@@DATA@@ <b>", r#"{"x":"@@SCRIPT@@"}"#);
        assert!(html.contains("<title>@@DATA@@ &lt;b&gt;"), "title");
        assert!(html.contains(r#"{"x":"@@SCRIPT@@"}"#));
        assert_eq!(html.matches("RapierRodsThree=").count(), 1);
    }
}
