//! The output boundary: every number a command prints is finite, or the command fails naming
//! the quantity (issue 26).
//!
//! The solvers check their own results (a NaN pivot, singular value or residual is a typed
//! error there); this is the last guard, for whatever a check upstream missed:
//! - **JSON**: `serde_json` writes a NaN or ±∞ as `null`, silently. A `null` is therefore refused
//!   unless its path is one the command documents as nullable (an absent critical speed, an
//!   infinite bound: [`may_be_null`]); the error names the key's full path, e.g.
//!   `speeds[0].wheelsets[1].wheels[0].creep_force_longitudinal`.
//! - **Text**: a field `NaN`, `inf` or `-inf` (Rust's formatting of non-finite numbers) is
//!   refused, with its line and the header of its column where the line is part of a table.

use serde_json::Value;

/// A printed result that is not finite.
#[derive(Debug, PartialEq, Eq)]
pub(crate) struct NotFinite(pub(crate) String);

impl std::fmt::Display for NotFinite {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "a result is not finite (NaN or infinite): {}; nothing was printed to stdout (files \
             the command wrote before may hold it)",
            self.0
        )
    }
}

impl std::error::Error for NotFinite {}

/// Checks the output `text` of a command whose JSON keys in `nullable` may be `null`.
///
/// # Errors
/// [`NotFinite`] naming the first non-finite quantity.
pub(crate) fn check(text: &str, nullable: &[&str]) -> Result<(), NotFinite> {
    let trimmed = text.trim_start();
    if (trimmed.starts_with('{') || trimmed.starts_with('['))
        && let Ok(value) = serde_json::from_str::<Value>(trimmed)
    {
        return check_json(&value, "", nullable);
    }
    check_text(text)
}

fn check_json(value: &Value, path: &str, nullable: &[&str]) -> Result<(), NotFinite> {
    match value {
        Value::Null => {
            if nullable.iter().any(|entry| may_be_null(path, entry)) {
                Ok(())
            } else {
                Err(NotFinite(format!("JSON key {path} is null")))
            }
        }
        Value::Array(items) => items
            .iter()
            .enumerate()
            .try_for_each(|(i, v)| check_json(v, &format!("{path}[{i}]"), nullable)),
        Value::Object(map) => map.iter().try_for_each(|(k, v)| {
            let inner = if path.is_empty() {
                k.clone()
            } else {
                format!("{path}.{k}")
            };
            check_json(v, &inner, nullable)
        }),
        Value::Bool(_) | Value::Number(_) | Value::String(_) => Ok(()),
    }
}

/// Whether the null at `path` (`a.b[3].c`) is one that `entry` documents: `entry` is the path's
/// tail with indices written `[]` (`b[].c` matches `x.b[3].c`, not `x.c`), or, after `$.`, the
/// whole path (`$.omega` is the top-level `omega` only). A null element of an array
/// (`bracket[1]`) is never "absent" and matches nothing.
fn may_be_null(path: &str, entry: &str) -> bool {
    if path.ends_with(']') {
        return false;
    }
    let mut general = String::with_capacity(path.len());
    let mut in_index = false;
    for c in path.chars() {
        match c {
            '[' => {
                in_index = true;
                general.push_str("[]");
            }
            ']' => in_index = false,
            _ if in_index => {}
            _ => general.push(c),
        }
    }
    match entry.strip_prefix("$.") {
        Some(whole) => general == whole,
        None => {
            general == entry
                || general
                    .strip_suffix(entry)
                    .is_some_and(|head| head.ends_with('.'))
        }
    }
}

/// The number-like tokens of a whitespace-separated field: split at every character that is no
/// part of a number (`x=NaN`, `1,NaN,2`, `|NaN|`, `[inf]`), a trailing `%`, `:` or `.` and a
/// complex `i` dropped (`NaN%`, `inf:`, `NaNi`). A range `A:B` is one token: a bound the user
/// gave (`0:inf`) is echoed, not computed.
fn tokens(field: &str) -> impl Iterator<Item = &str> {
    field
        .split(|c: char| !(c.is_ascii_alphanumeric() || matches!(c, '.' | '+' | '-' | ':')))
        .map(|t| t.trim_end_matches(['%', '.']))
        .filter(|t| !t.is_empty())
        .map(|t| match t.strip_suffix(':') {
            Some(head) => head,
            None => t,
        })
}

/// The field without the punctuation around it, for the error message.
fn bare(field: &str) -> &str {
    tokens(field).find(|t| is_non_finite(t)).unwrap_or(field)
}

fn is_non_finite(token: &str) -> bool {
    let t = token.strip_suffix('i').unwrap_or(token);
    matches!(t, "NaN" | "-NaN" | "+NaN" | "inf" | "+inf" | "-inf")
}

/// A whitespace-separated field that holds Rust's formatting of a non-finite `f64`.
fn non_finite(field: &str) -> bool {
    tokens(field).any(is_non_finite)
}

fn check_text(text: &str) -> Result<(), NotFinite> {
    let lines: Vec<&str> = text.lines().collect();
    for (number, line) in lines.iter().enumerate() {
        let Some((start, field)) = fields(line).find(|(_, f)| non_finite(f)) else {
            continue;
        };
        // The column's header: the nearest cell above that spans this field's start and holds
        // a word.
        let end = start + field.len();
        let header = lines[..number].iter().rev().find_map(|above| {
            cells(above)
                .find(|(s, c)| *s < end && s + c.len() > start)
                .map(|(_, c)| c)
                .filter(|c| {
                    c.chars().any(char::is_alphabetic)
                        && c.parse::<f64>().is_err()
                        && !fields(c).any(|(_, f)| non_finite(f))
                })
        });
        let row = cells(line).next().map_or("", |(_, c)| c);
        let field = bare(field);
        return Err(NotFinite(match header {
            Some(h) => format!("'{field}' under '{h}' in row '{row}' (line {})", number + 1),
            None => format!("'{field}' in line {}: {}", number + 1, line.trim()),
        }));
    }
    Ok(())
}

/// The whitespace-separated fields of a line with their byte offsets.
fn fields(line: &str) -> impl Iterator<Item = (usize, &str)> {
    line.split_whitespace()
        .map(move |f| (f.as_ptr() as usize - line.as_ptr() as usize, f))
}

/// The cells of a table line (text separated by two or more spaces) with their byte offsets.
fn cells(line: &str) -> impl Iterator<Item = (usize, &str)> {
    let mut out = Vec::new();
    let mut cell: Option<(usize, usize)> = None;
    let mut gap = 0;
    for (i, c) in line.char_indices() {
        if c.is_whitespace() {
            gap += 1;
            continue;
        }
        match cell {
            Some((s, _)) if gap < 2 => cell = Some((s, i + c.len_utf8())),
            _ => {
                if let Some((s, e)) = cell {
                    out.push((s, &line[s..e]));
                }
                cell = Some((i, i + c.len_utf8()));
            }
        }
        gap = 0;
    }
    if let Some((s, e)) = cell {
        out.push((s, &line[s..e]));
    }
    out.into_iter()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_null_is_refused_with_its_path_unless_nullable() {
        let json =
            r#"{"speeds": [{"wheelsets": [{"lateral_offset": 1.0, "wheels": [{"fx": null}]}]}]}"#;
        let e = check(json, &[]).unwrap_err();
        assert_eq!(e.0, "JSON key speeds[0].wheelsets[0].wheels[0].fx is null");
        assert_eq!(check(json, &["fx"]), Ok(()));
        assert_eq!(check(json, &["wheels[].fx"]), Ok(()));
        assert!(check(json, &["$.fx"]).is_err(), "anchored at the root");
        assert!(check(json, &["x.fx"]).is_err(), "another parent");
        assert!(
            check(r#"{"afx": null}"#, &["fx"]).is_err(),
            "a whole key, not a suffix"
        );
        let stability = r#"{"omega": null, "crossings": [{"omega": null}]}"#;
        let e = check(stability, &["$.omega"]).unwrap_err();
        assert_eq!(e.0, "JSON key crossings[0].omega is null");
        // A null element of a nullable array is not absent: it is refused.
        assert!(check(r#"{"bracket": [1.0, null]}"#, &["bracket"]).is_err());
        assert_eq!(
            check(
                r#"{"critical_speed": null, "omega": 2.0}"#,
                &["critical_speed"]
            ),
            Ok(())
        );
        assert!(check("[1.0, null]", &[]).is_err());
    }

    #[test]
    fn a_non_finite_field_of_a_table_is_named_by_its_column() {
        let table = "  wheelset        y [mm]   ψ [mrad]\n  wheelset 1         NaN        0.1\n";
        let e = check(table, &[]).unwrap_err();
        assert_eq!(e.0, "'NaN' under 'y [mm]' in row 'wheelset 1' (line 2)");
        let e = check("critical speed inf m/s\n", &[]).unwrap_err();
        assert_eq!(e.0, "'inf' in line 1: critical speed inf m/s");
        assert!(check("margin -inf\n", &[]).is_err());
        assert!(check("x (NaN)\n", &[]).is_err());
        for text in [
            "x=NaN\n",
            "1,NaN,2\n",
            "|NaN|\n",
            "+ NaNi\n",
            "NaN%\n",
            "number inf: a\n",
            "is NaN.\n",
        ] {
            assert!(check(text, &[]).is_err(), "{text}");
        }
    }

    #[test]
    fn words_and_bounds_that_contain_inf_pass() {
        let text = "bounds 0:inf and -inf:inf; information, infinite, Infinity\nNaNs: none\n";
        assert_eq!(check(text, &[]), Ok(()));
    }
}
