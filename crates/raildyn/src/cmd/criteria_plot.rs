//! `raildyn criteria --plot FILE.svg`: the 2 m means of Y/Q and ΔQ/Q0 against distance, one line
//! per wheel, with the section's bounds, each wheel's 99.85 % percentile over the section (dashed)
//! and the Y/Q limit (red). Plain SVG, no plotting dependency.

use anyhow::{Context, Result};
use raildyn::criteria::{Assessment, Processed, Windowed};
use raildyn::format::significant;
use std::fmt::Write as _;
use std::path::Path;

const WIDTH: f64 = 900.0;
const PANEL: f64 = 300.0;
const MARGIN: f64 = 70.0;
const COLOURS: [&str; 8] = [
    "#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f", "#17becf",
];

struct Panel<'a> {
    title: &'a str,
    series: Vec<(&'a Windowed, String, f64)>,
    limit: Option<f64>,
}

fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if !(lo.is_finite() && hi.is_finite()) || hi <= lo {
        return (lo.min(hi) - 1.0, lo.max(hi) + 1.0);
    }
    let pad = 0.08 * (hi - lo);
    (lo - pad, hi + pad)
}

/// Write the plot of `processed` with the statistics of `assessment`.
pub(crate) fn write(path: &Path, processed: &Processed, assessment: &Assessment) -> Result<()> {
    let y_over_q = Panel {
        title: "Y/Q [-], 2 m means",
        series: processed
            .wheels
            .iter()
            .zip(&assessment.wheels)
            .map(|(w, a)| {
                (
                    &w.y_over_q,
                    w.wheel.to_string(),
                    a.y_over_q.statistics.p99_85,
                )
            })
            .collect(),
        limit: assessment
            .wheels
            .first()
            .and_then(|a| a.y_over_q.limit.map(|l| l.value())),
    };
    let unloading = Panel {
        title: "ΔQ/Q0 [-], 2 m means",
        series: processed
            .wheels
            .iter()
            .zip(&assessment.wheels)
            .map(|(w, a)| {
                (
                    &w.delta_q_over_q0,
                    w.wheel.to_string(),
                    a.delta_q_over_q0.statistics.p99_85,
                )
            })
            .collect(),
        limit: assessment
            .wheels
            .first()
            .and_then(|a| a.delta_q_over_q0.limit.map(|l| l.value())),
    };
    let (x0, x1) = range(
        processed
            .wheels
            .iter()
            .flat_map(|w| w.y_over_q.centres.iter().copied()),
    );
    let height = 2.0 * (PANEL + MARGIN) + MARGIN;
    let mut svg = String::new();
    let _ = writeln!(
        svg,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{WIDTH}" height="{height}" font-family="sans-serif" font-size="12">"#
    );
    let _ = writeln!(svg, r#"<rect width="100%" height="100%" fill="white"/>"#);
    for (k, panel) in [y_over_q, unloading].iter().enumerate() {
        let top = MARGIN + k as f64 * (PANEL + MARGIN);
        let (y0, y1) = range(
            panel
                .series
                .iter()
                .flat_map(|(w, _, p)| w.means.iter().copied().chain([*p]))
                .chain(panel.limit),
        );
        let sx = |x: f64| MARGIN + (x - x0) / (x1 - x0) * (WIDTH - 2.0 * MARGIN);
        let sy = |y: f64| top + PANEL - (y - y0) / (y1 - y0) * PANEL;
        let _ = writeln!(
            svg,
            r#"<rect x="{MARGIN}" y="{top}" width="{}" height="{PANEL}" fill="none" stroke="black"/>"#,
            WIDTH - 2.0 * MARGIN
        );
        let _ = writeln!(
            svg,
            r#"<text x="{MARGIN}" y="{}">{}</text>"#,
            top - 8.0,
            panel.title
        );
        for i in 0..=4 {
            let y = y0 + (y1 - y0) * f64::from(i) / 4.0;
            let x = x0 + (x1 - x0) * f64::from(i) / 4.0;
            let _ = writeln!(
                svg,
                r#"<text x="{}" y="{}" text-anchor="end">{}</text><text x="{}" y="{}" text-anchor="middle">{}</text>"#,
                MARGIN - 4.0,
                sy(y) + 4.0,
                significant(y),
                sx(x),
                top + PANEL + 16.0,
                significant(x)
            );
        }
        let _ = writeln!(
            svg,
            r#"<text x="{}" y="{}" text-anchor="middle">distance [m]</text>"#,
            WIDTH / 2.0,
            top + PANEL + 34.0
        );
        for bound in [assessment.section.0, assessment.section.1] {
            let _ = writeln!(
                svg,
                r##"<line x1="{x}" y1="{top}" x2="{x}" y2="{}" stroke="#444" stroke-dasharray="2,3"/>"##,
                top + PANEL,
                x = sx(bound)
            );
        }
        if let Some(limit) = panel.limit {
            let _ = writeln!(
                svg,
                r#"<line x1="{MARGIN}" y1="{y}" x2="{}" y2="{y}" stroke="red"/><text x="{}" y="{}" fill="red">limit {}</text>"#,
                WIDTH - MARGIN,
                WIDTH - MARGIN - 80.0,
                sy(limit) - 4.0,
                significant(limit),
                y = sy(limit)
            );
        }
        for (i, (w, label, p99)) in panel.series.iter().enumerate() {
            let colour = COLOURS[i % COLOURS.len()];
            let mut points = String::new();
            for (c, m) in w.centres.iter().zip(&w.means) {
                if m.is_finite() {
                    let _ = write!(points, "{:.1},{:.1} ", sx(*c), sy(*m));
                }
            }
            let _ = writeln!(
                svg,
                r#"<polyline fill="none" stroke="{colour}" stroke-width="1.2" points="{points}"/>"#
            );
            let _ = writeln!(
                svg,
                r#"<line x1="{}" y1="{y}" x2="{}" y2="{y}" stroke="{colour}" stroke-dasharray="6,4"/>"#,
                sx(assessment.section.0),
                sx(assessment.section.1),
                y = sy(*p99)
            );
            let _ = writeln!(
                svg,
                r#"<text x="{}" y="{}" fill="{colour}">{label} p99.85 = {}</text>"#,
                MARGIN + 8.0,
                top + 14.0 + 14.0 * i as f64,
                significant(*p99)
            );
        }
    }
    svg.push_str("</svg>\n");
    std::fs::write(path, svg).with_context(|| format!("--plot: cannot write {}", path.display()))
}
