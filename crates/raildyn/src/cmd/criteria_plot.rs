//! `raildyn criteria --plot FILE.svg`: the filtered Y/Q and ΔQ/Q0 against distance, one colour
//! per wheel — the per-sample signals (light, decimated to the smallest and largest value per
//! pixel column so that no peak is lost) under their 2 m means (solid) — with the section's
//! bounds, each wheel's 99.85 % percentile over the section (dashed) and the limits (red). Plain
//! SVG, no plotting dependency; the signals come from `raildyn::criteria::filtered_samples`.

use anyhow::{Context, Result};
use raildyn::criteria::{
    Assessed, Assessment, Processed, WheelAssessment, WheelSamples, WheelSeries, Windowed,
};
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
    /// Per wheel: the 2 m means, the per-sample values, the label and the p99.85.
    series: Vec<(&'a Windowed, &'a [f64], String, f64)>,
    limit: Option<f64>,
}

/// A pixel column of a decimated trace: its index and the (sample index, value) of its smallest
/// and largest value.
type Column = (i64, (usize, f64), (usize, f64));

/// The per-sample trace as SVG polylines in pixels: per pixel column the first, smallest and
/// largest value in sample order (so that peaks survive the decimation), broken where a value
/// is undefined (a lifted wheel's Y/Q).
fn decimated(
    distance: &[f64],
    values: &[f64],
    sx: impl Fn(f64) -> f64,
    sy: impl Fn(f64) -> f64,
) -> Vec<String> {
    let mut lines = Vec::new();
    let mut points = String::new();
    // The current column: its index and its (sample index, value) at the extremes.
    let mut column: Option<Column> = None;
    let flush = |points: &mut String, column: &mut Option<Column>| {
        if let Some((c, lo, hi)) = column.take() {
            let x = c as f64 + 0.5;
            let (first, second) = if lo.0 <= hi.0 { (lo, hi) } else { (hi, lo) };
            let _ = write!(points, "{x:.1},{:.1} ", sy(first.1));
            if second.0 != first.0 {
                let _ = write!(points, "{x:.1},{:.1} ", sy(second.1));
            }
        }
    };
    for (i, (&d, &v)) in distance.iter().zip(values).enumerate() {
        if !v.is_finite() {
            flush(&mut points, &mut column);
            if !points.is_empty() {
                lines.push(std::mem::take(&mut points));
            }
            continue;
        }
        let c = sx(d).floor() as i64;
        match &mut column {
            Some((current, lo, hi)) if *current == c => {
                if v < lo.1 {
                    *lo = (i, v);
                }
                if v > hi.1 {
                    *hi = (i, v);
                }
            }
            _ => {
                flush(&mut points, &mut column);
                column = Some((c, (i, v), (i, v)));
            }
        }
    }
    flush(&mut points, &mut column);
    if !points.is_empty() {
        lines.push(points);
    }
    lines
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

/// The panel of one quantity: `pick` chooses, per wheel, its 2 m means, its per-sample values and
/// its assessment; the limit is the first wheel's.
fn panel<'a>(
    title: &'a str,
    processed: &'a Processed,
    samples: &'a [WheelSamples],
    assessment: &'a Assessment,
    pick: impl Fn(
        &'a WheelSeries,
        &'a WheelSamples,
        &'a WheelAssessment,
    ) -> (&'a Windowed, &'a Vec<f64>, &'a Assessed),
) -> Panel<'a> {
    let mut limit = None;
    let series = processed
        .wheels
        .iter()
        .zip(samples)
        .zip(&assessment.wheels)
        .enumerate()
        .map(|(k, ((w, s), a))| {
            let (means, values, assessed) = pick(w, s, a);
            if k == 0 {
                limit = assessed.limit.map(|l| l.value());
            }
            (
                means,
                values.as_slice(),
                w.wheel.to_string(),
                assessed.statistics.p99_85,
            )
        })
        .collect();
    Panel {
        title,
        series,
        limit,
    }
}
/// Write the plot of `processed` and the per-sample `samples` (at `distance` [m]) with the
/// statistics of `assessment`.
pub(crate) fn write(
    path: &Path,
    processed: &Processed,
    samples: &[WheelSamples],
    distance: &[f64],
    assessment: &Assessment,
) -> Result<()> {
    let y_over_q = panel(
        "Y/Q [-]: filtered samples (light), 2 m means (solid)",
        processed,
        samples,
        assessment,
        |w, s, a| (&w.y_over_q, &s.y_over_q, &a.y_over_q),
    );
    let unloading = panel(
        "ΔQ/Q0 [-]: filtered samples (light), 2 m means (solid)",
        processed,
        samples,
        assessment,
        |w, s, a| (&w.delta_q_over_q0, &s.delta_q_over_q0, &a.delta_q_over_q0),
    );
    let (x0, x1) = range(
        processed
            .wheels
            .iter()
            .flat_map(|w| w.y_over_q.centres.iter().copied())
            .chain(distance.first().copied())
            .chain(distance.last().copied()),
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
                .flat_map(|(w, s, _, p)| w.means.iter().chain(s.iter()).copied().chain([*p]))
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
        // The per-sample signals first, so that the means are drawn over them.
        for (i, (_, values, _, _)) in panel.series.iter().enumerate() {
            let colour = COLOURS[i % COLOURS.len()];
            for points in decimated(distance, values, sx, sy) {
                let _ = writeln!(
                    svg,
                    r#"<polyline class="samples" fill="none" stroke="{colour}" stroke-opacity="0.3" stroke-width="0.8" points="{points}"/>"#
                );
            }
        }
        for (i, (w, _, label, p99)) in panel.series.iter().enumerate() {
            let colour = COLOURS[i % COLOURS.len()];
            let mut points = String::new();
            for (c, m) in w.centres.iter().zip(&w.means) {
                if m.is_finite() {
                    let _ = write!(points, "{:.1},{:.1} ", sx(*c), sy(*m));
                }
            }
            let _ = writeln!(
                svg,
                r#"<polyline class="means" fill="none" stroke="{colour}" stroke-width="1.2" points="{points}"/>"#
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
