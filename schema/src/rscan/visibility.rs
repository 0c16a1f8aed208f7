//! `frame-XXXXXX.visibility.txt` of rio_renderer's mode 0 (docs/3rscan.md section 4):
//! `id t_in t_all t_ratio o_vis o_all o_ratio` per instance, ascending ids, numbers in C++'s
//! default stream formatting (`%g`, 6 significant digits).

use std::path::Path;

use crate::error::{Result, SchemaError};
use crate::io;
use crate::objects::InstanceId;

/// One line: truncation (pixels inside the original field of view / pixels in the doubled one)
/// and occlusion (pixels in the normal render / pixels when rendered alone).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VisibilityRow {
    /// Instance id (3DSSG `objects.json` id).
    pub id: InstanceId,
    /// Pixels of the instance inside the centre crop of the doubled field of view.
    pub truncation_inside: f32,
    /// Pixels of the instance in the doubled field of view.
    pub truncation_all: f32,
    /// `truncation_inside / truncation_all` (1 when the truncation half is missing).
    pub truncation_ratio: f32,
    /// Pixels of the instance in the normal render.
    pub occlusion_visible: f32,
    /// Pixels of the instance rendered alone.
    pub occlusion_all: f32,
    /// `occlusion_visible / occlusion_all` (1 when the occlusion half is missing).
    pub occlusion_ratio: f32,
}

impl VisibilityRow {
    /// Counts and their ratio as rio_renderer stores them (float32 division); `(0, 0)` gives the
    /// renderer's placeholder `0 0 1`.
    #[must_use]
    pub fn ratio(part: f32, all: f32) -> f32 {
        if all == 0.0 { 1.0 } else { part / all }
    }
}

/// Parses the text; `path` is used in messages.
///
/// # Errors
/// [`SchemaError::TextLine`] for a line without an integer id and 6 numbers.
pub fn parse_visibility(text: &str, path: &Path) -> Result<Vec<VisibilityRow>> {
    let mut rows = Vec::new();
    for (index, line) in text.lines().enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let bad = || SchemaError::TextLine {
            line: index + 1,
            expected: "`id t_in t_all t_ratio o_vis o_all o_ratio` (an integer and 6 numbers)"
                .to_owned(),
            found: line.to_owned(),
            path: path.to_path_buf(),
        };
        let mut parts = line.split_whitespace();
        let id: u32 = parts.next().and_then(|p| p.parse().ok()).ok_or_else(bad)?;
        let mut values = [0.0_f32; 6];
        for value in &mut values {
            *value = parts.next().and_then(|p| p.parse().ok()).ok_or_else(bad)?;
        }
        if parts.next().is_some() {
            return Err(bad());
        }
        rows.push(VisibilityRow {
            id: InstanceId(id),
            truncation_inside: values[0],
            truncation_all: values[1],
            truncation_ratio: values[2],
            occlusion_visible: values[3],
            occlusion_all: values[4],
            occlusion_ratio: values[5],
        });
    }
    Ok(rows)
}

/// Reads the file.
///
/// # Errors
/// Read or parse errors naming the file and the line.
pub fn read_visibility(path: &Path) -> Result<Vec<VisibilityRow>> {
    parse_visibility(&io::read_text(path)?, path)
}

/// The file's text: one line per row, numbers as C++ `operator<<` prints a float.
#[must_use]
pub fn visibility_text(rows: &[VisibilityRow]) -> String {
    let mut out = String::with_capacity(rows.len() * 40);
    let mut formatter = io::FloatFormatter::new();
    for row in rows {
        out.push_str(&row.id.0.to_string());
        for value in [
            row.truncation_inside,
            row.truncation_all,
            row.truncation_ratio,
            row.occlusion_visible,
            row.occlusion_all,
            row.occlusion_ratio,
        ] {
            out.push(' ');
            formatter.push_c_format_g(&mut out, f64::from(value), 6);
        }
        out.push('\n');
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_round_trip_in_cpp_format() {
        // 1 / 3 in float32 printed with 6 significant digits: 0.333333; 518400 stays whole.
        let row = VisibilityRow {
            id: InstanceId(7),
            truncation_inside: 518_400.0,
            truncation_all: 518_400.0,
            truncation_ratio: 1.0,
            occlusion_visible: 1.0,
            occlusion_all: 3.0,
            occlusion_ratio: VisibilityRow::ratio(1.0, 3.0),
        };
        let text = visibility_text(&[row]);
        assert_eq!(text, "7 518400 518400 1 1 3 0.333333\n");
        let parsed = parse_visibility(&text, Path::new("v.txt")).expect("parses");
        assert_eq!(parsed[0].id, InstanceId(7));
        assert!(parse_visibility("7 1 2 3", Path::new("v.txt")).is_err());
    }
}
