//! The aligned text table of `cargo xtask validate`, grouped by paper.

use super::{Row, Status, tally};
use raildyn_io::format::significant as number;
use std::fmt::Write as _;

/// An error or tolerance: two significant digits in scientific notation.
fn small(x: f64) -> String {
    if x == 0.0 {
        "0".into()
    } else {
        format!("{x:.1e}")
    }
}

/// Render rows as an aligned table grouped by paper group, with the notes of non-`ok` rows below
/// each group and a closing tally line.
#[must_use]
pub fn render_table(rows: &[Row]) -> String {
    const HEADER: [&str; 8] = [
        "case",
        "source",
        "quantity",
        "paper",
        "computed",
        "error",
        "tolerance",
        "status",
    ];
    let cells: Vec<[String; 8]> = rows
        .iter()
        .map(|r| {
            [
                r.case.clone(),
                r.source.clone(),
                r.quantity.clone(),
                number(r.paper),
                r.computed.map_or_else(|| "—".into(), number),
                r.error.map_or_else(|| "—".into(), small),
                format!("{} {}", r.tolerance_kind.label(), small(r.tolerance)),
                r.status.label().to_owned(),
            ]
        })
        .collect();
    let mut width = HEADER.map(|h| h.chars().count());
    for row in &cells {
        for (w, c) in width.iter_mut().zip(row) {
            *w = (*w).max(c.chars().count());
        }
    }
    let line = |out: &mut String, fields: &[&str]| {
        let mut s = String::new();
        for (i, (f, w)) in fields.iter().zip(width).enumerate() {
            let pad = w.saturating_sub(f.chars().count());
            // Numbers right-aligned, text left-aligned.
            if (3..=6).contains(&i) {
                s.push_str(&" ".repeat(pad));
                s.push_str(f);
            } else {
                s.push_str(f);
                s.push_str(&" ".repeat(pad));
            }
            s.push_str("  ");
        }
        let _ = writeln!(out, "{}", s.trim_end());
    };
    let mut out = String::new();
    let mut start = 0;
    while start < rows.len() {
        let group = &rows[start].group;
        let end = rows[start..]
            .iter()
            .position(|r| &r.group != group)
            .map_or(rows.len(), |n| start + n);
        let (ok, differs, fail) = tally(&rows[start..end]);
        let _ = writeln!(
            out,
            "{group} (crate {}): {} cases, {ok} ok, {differs} differs from paper, {fail} FAIL",
            rows[start].crate_name,
            end - start
        );
        line(&mut out, &HEADER);
        let rule: Vec<String> = width.iter().map(|w| "-".repeat(*w)).collect();
        line(
            &mut out,
            &rule.iter().map(String::as_str).collect::<Vec<_>>(),
        );
        for row in &cells[start..end] {
            line(
                &mut out,
                &row.iter().map(String::as_str).collect::<Vec<_>>(),
            );
        }
        for r in &rows[start..end] {
            if r.status != Status::Ok
                && let Some(note) = &r.note
            {
                let _ = writeln!(out, "  {} [{}]: {note}", r.case, r.status.label());
            }
        }
        out.push('\n');
        start = end;
    }
    let (ok, differs, fail) = tally(rows);
    let _ = writeln!(
        out,
        "{} cases: {ok} ok, {differs} differs from paper, {fail} FAIL",
        rows.len()
    );
    out
}
