//! The page: one self-contained HTML file (inline script, style and data, nothing fetched)
//! holding any number of flights, each one click away (`#flight-ID`).
//!
//! What must hold:
//! - the page needs no network and no build step: the script and the style are the files of
//!   `assets/`, inlined as they are; each flight is a JSON document in its own
//!   `<script type="application/json" class="quadload-flight">`, parsed only when shown;
//! - long columns (vertices, segments, series) are base64 of little-endian `f32` (7
//!   significant digits: 1 µm over a 10 m world), the times of little-endian `f64` (exact),
//!   everything else plain JSON; each event carries its `frame` and `end_frame` (the last
//!   frame at or before its start and end), so a click lands on the frame Rust found;
//! - nothing in the data can end its script element or inject markup: `<`, `>` and `&` are
//!   written as JSON escapes, and the title is HTML-escaped;
//! - every flight satisfies [`Flight::check`] and the ids are unique, or nothing is written.
//!
//! The page family grows by sections: the flights now; a campaign section (success maps,
//! failures by cause, each failed run linking to its replay as `#flight-ID`) joins the same
//! page data (`quadload-page`) later.

use std::path::Path;

use base64::Engine as _;
use serde_json::{json, Value};

use crate::error::ViewerError;
use crate::flight::{Flight, FlightError, Point, Quad};

const TEMPLATE: &str = include_str!("../assets/page.html");
const STYLE: &str = include_str!("../assets/viewer.css");
const PLOTS_SCRIPT: &str = include_str!("../assets/plots.js");
const VIEWER_SCRIPT: &str = include_str!("../assets/viewer.js");

/// A page of flights.
#[derive(Clone, Debug, PartialEq)]
pub struct Page {
    pub title: String,
    /// Shown in this order; the first one when the page opens without `#flight-ID`.
    pub flights: Vec<Flight>,
}

/// Base64 of the values as little-endian `f32`.
pub fn packed(values: impl IntoIterator<Item = f64>) -> String {
    let bytes: Vec<u8> = values
        .into_iter()
        .flat_map(|v| (v as f32).to_le_bytes())
        .collect();
    base64::engine::general_purpose::STANDARD.encode(bytes)
}

/// Base64 of the values as little-endian `f64` (the times: exact, so a time found in Rust
/// names the same frame in the page).
pub fn packed_f64(values: impl IntoIterator<Item = f64>) -> String {
    let bytes: Vec<u8> = values.into_iter().flat_map(f64::to_le_bytes).collect();
    base64::engine::general_purpose::STANDARD.encode(bytes)
}

/// The frame shown at time `t`: the last whose time is at most `t` (the first before it).
pub fn frame_at(time: &[f64], t: f64) -> usize {
    time.partition_point(|&tk| tk <= t).saturating_sub(1)
}

fn packed_quads(quads: &[Quad]) -> String {
    packed(quads.iter().flat_map(|q| q.iter().flat_map(|p| *p)))
}

fn packed_segments(segments: &[[Point; 2]]) -> String {
    packed(segments.iter().flat_map(|s| s.iter().flat_map(|p| *p)))
}

fn packed_points(points: &[Point]) -> String {
    packed(points.iter().flat_map(|p| *p))
}

/// The JSON document of one flight, as the page's script reads it.
pub fn flight_json(f: &Flight) -> Value {
    json!({
        "id": f.id,
        "title": f.title,
        "vehicle": f.vehicle,
        "world": f.world,
        "frames": f.frames(),
        "time": packed_f64(f.time.iter().copied()),
        "bodies": f.bodies.iter().map(|b| json!({
            "name": b.name,
            "flown": packed_quads(&b.flown),
            "reference": b.reference.as_deref().map(packed_quads),
        })).collect::<Vec<_>>(),
        "cable": f.cable.as_ref().map(|c| json!({
            "flown": packed_segments(&c.flown),
            "slack": packed(c.slack.iter().map(|s| if *s { 1.0 } else { 0.0 })),
            "reference": c.reference.as_deref().map(packed_segments),
        })),
        "paths": f.paths.iter().map(|p| json!({
            "label": p.label,
            "kind": p.kind,
            "points": packed_points(&p.points),
        })).collect::<Vec<_>>(),
        "corridor": f.corridor,
        "panels": f.panels.iter().map(|p| json!({
            "id": p.id,
            "title": p.title,
            "unit": p.unit,
            "limits": p.limits,
            "range": p.range,
            "series": p.series.iter().map(|s| json!({
                "label": s.label,
                "values": packed(s.values.iter().copied()),
            })).collect::<Vec<_>>(),
        })).collect::<Vec<_>>(),
        "events": f.events.iter().map(|e| {
            let mut v = json!(e);
            v["frame"] = json!(frame_at(&f.time, e.start));
            v["end_frame"] = json!(frame_at(&f.time, e.end));
            v
        }).collect::<Vec<_>>(),
        "facts": f.facts,
    })
}

/// JSON text that is safe inside a `<script>` element.
fn script_json(value: &Value) -> String {
    let text = serde_json::to_string(value).unwrap_or_else(|_| "null".into());
    // `<`, `>` and `&` occur in JSON only inside strings, where their escapes mean the same.
    text.replace('<', "\\u003c")
        .replace('>', "\\u003e")
        .replace('&', "\\u0026")
}

fn html_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// The template with each `{{KEY}}` replaced by its value, in one pass (a value is never
/// searched for placeholders).
fn fill(template: &str, values: &[(&str, &str)]) -> String {
    let mut out =
        String::with_capacity(template.len() + values.iter().map(|v| v.1.len()).sum::<usize>());
    let mut rest = template;
    while let Some(open) = rest.find("{{") {
        out.push_str(&rest[..open]);
        let after = &rest[open + 2..];
        let Some(close) = after.find("}}") else {
            out.push_str(&rest[open..]);
            return out;
        };
        let key = &after[..close];
        match values.iter().find(|(k, _)| *k == key) {
            Some((_, v)) => out.push_str(v),
            None => out.push_str(&rest[open..open + close + 4]),
        }
        rest = &after[close + 2..];
    }
    out.push_str(rest);
    out
}

/// The page's HTML.
pub fn render(page: &Page) -> Result<String, ViewerError> {
    if page.flights.is_empty() {
        return Err(FlightError::Inconsistent {
            flight: String::new(),
            what: "a page needs at least one flight".into(),
        }
        .into());
    }
    let mut ids = std::collections::HashSet::new();
    for f in &page.flights {
        f.check()?;
        if !ids.insert(f.id.as_str()) {
            return Err(FlightError::Inconsistent {
                flight: f.id.clone(),
                what: "two flights of the page have this id".into(),
            }
            .into());
        }
    }
    let index = json!({
        "title": page.title,
        "flights": page.flights.iter().map(|f| json!({"id": f.id, "title": f.title})).collect::<Vec<_>>(),
    });
    let flights: Vec<String> = page
        .flights
        .iter()
        .map(|f| {
            format!(
                "<script type=\"application/json\" class=\"quadload-flight\" data-id=\"{}\">{}</script>",
                html_escape(&f.id),
                script_json(&flight_json(f))
            )
        })
        .collect();
    let script = format!("{PLOTS_SCRIPT}\n{VIEWER_SCRIPT}");
    let title = html_escape(&page.title);
    let index = script_json(&index);
    let flights = flights.join("\n");
    let html = fill(
        TEMPLATE,
        &[
            ("STYLE", STYLE),
            ("TITLE", &title),
            ("SCRIPT", &script),
            ("PAGE", &index),
            ("FLIGHTS", &flights),
        ],
    );
    Ok(html)
}

/// Writes the page to `path` (creating its folder); returns its size in bytes.
pub fn write(page: &Page, path: &Path) -> Result<u64, ViewerError> {
    let html = render(page)?;
    let io = |e: std::io::Error| ViewerError::Io {
        path: path.to_path_buf(),
        message: e.to_string(),
    };
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(io)?;
    }
    std::fs::write(path, &html).map_err(io)?;
    Ok(html.len() as u64)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_assets_cannot_end_their_script_or_style_element() {
        for (name, text) in [
            ("plots.js", PLOTS_SCRIPT),
            ("viewer.js", VIEWER_SCRIPT),
            ("viewer.css", STYLE),
        ] {
            let lower = text.to_lowercase();
            assert!(
                !lower.contains("</script") && !lower.contains("</style") && !text.contains("{{"),
                "{name}"
            );
        }
    }

    #[test]
    fn packed_values_are_little_endian_f32_in_base64() {
        let text = packed([1.0, -2.5]);
        let bytes = base64::engine::general_purpose::STANDARD
            .decode(text)
            .unwrap();
        assert_eq!(bytes.len(), 8);
        assert_eq!(f32::from_le_bytes(bytes[0..4].try_into().unwrap()), 1.0);
        assert_eq!(f32::from_le_bytes(bytes[4..8].try_into().unwrap()), -2.5);
    }

    #[test]
    fn markup_in_the_data_is_escaped() {
        let v = json!({"name": "</script><b>&"});
        let s = script_json(&v);
        assert!(
            !s.contains('<') && !s.contains('>') && !s.contains('&'),
            "{s}"
        );
        let back: Value = serde_json::from_str(&s).unwrap();
        assert_eq!(back, v);
    }
}
