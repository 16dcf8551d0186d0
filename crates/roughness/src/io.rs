//! Reading (and writing) height maps as CSV or JSON text.
//!
//! The layouts are stated on [`Format`].

use std::path::Path;

use serde_json::Value;

use crate::error::RoughnessError;
use crate::height_map::HeightMap;

/// Which text format a height map is in.
///
/// # CSV
/// One line per x, holding the `ly` heights `h(x, 0), …, h(x, ly−1)`
/// separated by commas, so line `x` is `heights[x]`. Whitespace around
/// values is ignored, blank lines are skipped and `#` starts a comment that
/// runs to the end of the line. Every data line must have the same number of
/// values, and every value must be a finite number.
///
/// ```text
/// # x = 0, 1, 2 (one line each); y = 0..3 along a line
/// 0.0, 1.0, 2.0, 1.5
/// 0.5, 1.5, 2.5, 2.0   # trailing comment
/// 1.0, 2.0, 3.0, 2.5
/// ```
///
/// # JSON
/// Either a bare nested array `[[h00, h01, …], [h10, …], …]` (`heights[x][y]`)
/// or an object with a `heights` field holding such an array; other fields
/// are ignored, so a beamfrac `summary.json` can be read directly.
///
/// [`parse_height_map`] and [`read_height_map`] choose the format from the
/// content: text whose first non-whitespace character is `[` or `{` is JSON,
/// anything else CSV.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// One line per x, comma-separated heights along y.
    Csv,
    /// A nested `heights[x][y]` array, bare or in a `heights` field.
    Json,
}

/// Guesses the format from the content: JSON if the first non-whitespace
/// character (after an optional byte-order mark) is `[` or `{`, else CSV.
pub fn detect_format(text: &str) -> Format {
    match strip_bom(text).trim_start().chars().next() {
        Some('[' | '{') => Format::Json,
        _ => Format::Csv,
    }
}

/// Parses a height map from CSV or JSON text, detecting the format with
/// [`detect_format`].
///
/// # Errors
/// As [`parse_csv`] or [`parse_json`].
pub fn parse_height_map(text: &str) -> Result<HeightMap, RoughnessError> {
    match detect_format(text) {
        Format::Csv => parse_csv(text),
        Format::Json => parse_json(text),
    }
}

/// Reads a height-map file (CSV or JSON, detected from the content).
///
/// # Errors
/// [`RoughnessError::Io`] if the file cannot be read (or is not UTF-8), and
/// the errors of [`parse_height_map`].
pub fn read_height_map(path: impl AsRef<Path>) -> Result<HeightMap, RoughnessError> {
    let path = path.as_ref();
    let text = std::fs::read_to_string(path).map_err(|e| RoughnessError::Io {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    parse_height_map(&text)
}

/// Parses CSV text: one line per x, comma-separated heights along y.
///
/// # Errors
/// [`RoughnessError::NoData`] if there is no data line,
/// [`RoughnessError::Csv`] (with the 1-based line number) for an empty
/// field, a non-numeric or non-finite value, or a line whose number of
/// values differs from the first data line.
pub fn parse_csv(text: &str) -> Result<HeightMap, RoughnessError> {
    let mut values = Vec::new();
    let mut lx = 0usize;
    let mut ly = 0usize;
    for (index, raw) in strip_bom(text).lines().enumerate() {
        let line_no = index + 1;
        let data = raw.split_once('#').map_or(raw, |(d, _)| d).trim();
        if data.is_empty() {
            continue;
        }
        let mut count = 0usize;
        for (field_no, field) in data.split(',').enumerate() {
            let field = field.trim();
            let csv_err = |message: String| RoughnessError::Csv {
                line: line_no,
                message,
            };
            if field.is_empty() {
                return Err(csv_err(format!("field {} is empty", field_no + 1)));
            }
            let v: f64 = field.parse().map_err(|_| {
                csv_err(format!("field {} `{field}` is not a number", field_no + 1))
            })?;
            if !v.is_finite() {
                return Err(csv_err(format!(
                    "field {} `{field}` is not a finite number",
                    field_no + 1
                )));
            }
            values.push(v);
            count += 1;
        }
        if lx == 0 {
            ly = count;
        } else if count != ly {
            return Err(RoughnessError::Csv {
                line: line_no,
                message: format!(
                    "ragged rows: this line (x = {lx}) has {count} values, the first data line has {ly}"
                ),
            });
        }
        lx += 1;
    }
    if lx == 0 {
        return Err(RoughnessError::NoData);
    }
    HeightMap::new(lx, ly, values)
}

/// Parses JSON text: a bare `heights[x][y]` array or an object with a
/// `heights` field.
///
/// # Errors
/// [`RoughnessError::Json`] for invalid JSON (including NaN, which JSON
/// cannot express), a missing `heights` field, a non-array row or a
/// non-numeric entry; [`RoughnessError::NoData`] for an empty outer array;
/// and the errors of [`HeightMap::from_nested`] (ragged or empty rows).
pub fn parse_json(text: &str) -> Result<HeightMap, RoughnessError> {
    let json_err = |message: String| RoughnessError::Json { message };
    let value: Value =
        serde_json::from_str(strip_bom(text)).map_err(|e| json_err(e.to_string()))?;
    let heights = match &value {
        Value::Array(_) => &value,
        Value::Object(map) => map
            .get("heights")
            .ok_or_else(|| json_err("object has no `heights` field".to_owned()))?,
        _ => {
            return Err(json_err(
                "expected an array of rows or an object with a `heights` field".to_owned(),
            ));
        }
    };
    let rows = heights
        .as_array()
        .ok_or_else(|| json_err("`heights` is not an array of rows".to_owned()))?;
    if rows.is_empty() {
        return Err(RoughnessError::NoData);
    }
    let mut nested = Vec::with_capacity(rows.len());
    for (x, row) in rows.iter().enumerate() {
        let row = row
            .as_array()
            .ok_or_else(|| json_err(format!("heights[{x}] is not an array")))?;
        let mut out = Vec::with_capacity(row.len());
        for (y, v) in row.iter().enumerate() {
            let h = v
                .as_f64()
                .ok_or_else(|| json_err(format!("heights[{x}][{y}] = {v} is not a number")))?;
            out.push(h);
        }
        nested.push(out);
    }
    HeightMap::from_nested(&nested)
}

/// Formats a map as CSV (one line per x, the layout of [`Format::Csv`]).
/// Values are written in Rust's shortest round-trip form, so
/// `parse_csv(&to_csv(&m))` reproduces `m` exactly.
pub fn to_csv(map: &HeightMap) -> String {
    let mut out = String::new();
    for x in 0..map.lx() {
        let line: Vec<String> = map.y_trace(x).iter().map(|v| format!("{v:?}")).collect();
        out.push_str(&line.join(","));
        out.push('\n');
    }
    out
}

fn strip_bom(text: &str) -> &str {
    text.strip_prefix('\u{feff}').unwrap_or(text)
}
