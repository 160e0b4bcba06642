//! Minimal SVG line plots for the command line's `--plot` options (no plotting dependency: a
//! plot is a few polylines, axes and tick labels).

use anyhow::{Context, Result};
use raildyn::format::significant;
use raildyn::vehicle::RootLocus;
use std::fmt::Write as _;
use std::path::Path;

/// One series: points and a label.
pub(crate) struct Series<'a> {
    /// (x, y) points.
    pub(crate) points: Vec<(f64, f64)>,
    /// Legend text (empty for none).
    pub(crate) label: &'a str,
}

const W: f64 = 720.0;
const H: f64 = 480.0;
const M: f64 = 72.0;

/// An axis: its range and its ticks, each with its label.
#[derive(Debug, PartialEq)]
struct Axis {
    /// Lower end (the first tick).
    from: f64,
    /// Upper end (the last tick).
    to: f64,
    /// Tick values and labels.
    ticks: Vec<(f64, String)>,
}

/// The axis over data from `lo` to `hi`: the range padded by 5 % (not across 0; ±1 around a
/// single value),
/// then widened to whole multiples of a step of 1, 2 or 5 × 10ᵏ giving about five intervals
/// (Heckbert's "nice numbers", *Graphics Gems* I, 1990). Labels have the step's decimals, so
/// they read 0.02, 0.04 … rather than the float noise of 0.04000000001; very small or large
/// steps fall back to the significant digits of [`significant`].
fn axis(lo: f64, hi: f64) -> Axis {
    let (lo, hi) = if !(lo.is_finite() && hi.is_finite()) {
        (-1.0, 1.0)
    } else if hi <= lo {
        (lo.min(hi) - 1.0, lo.max(hi) + 1.0)
    } else {
        // The padding does not cross zero: data ≥ 0 keeps an axis ≥ 0.
        let pad = 0.05 * (hi - lo);
        let from = if lo >= 0.0 {
            (lo - pad).max(0.0)
        } else {
            lo - pad
        };
        let to = if hi <= 0.0 {
            (hi + pad).min(0.0)
        } else {
            hi + pad
        };
        (from, to)
    };
    let raw = (hi - lo) / 5.0;
    let magnitude = 10_f64.powf(raw.log10().floor());
    let fraction = raw / magnitude;
    let step = magnitude
        * if fraction < 1.5 {
            1.0
        } else if fraction < 3.5 {
            2.0
        } else if fraction < 7.5 {
            5.0
        } else {
            10.0
        };
    let (first, last) = ((lo / step).floor(), (hi / step).ceil());
    // Decimals of the step (1, 2 or 5 × 10ᵏ): −k for k < 0.
    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
    let decimals = (-step.log10().floor()).max(0.0) as usize;
    let plain = (1e-4..1e6).contains(&step);
    #[allow(clippy::cast_possible_truncation)]
    let ticks = (first as i64..=last as i64)
        .map(|k| {
            #[allow(clippy::cast_precision_loss)]
            let v = k as f64 * step;
            let label = if plain {
                format!("{v:.decimals$}")
            } else {
                significant(v)
            };
            (v, label)
        })
        .collect();
    Axis {
        from: first * step,
        to: last * step,
        ticks,
    }
}

/// An SVG document with axes, ticks and the series as polylines.
pub(crate) fn svg(
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series<'_>],
    marker_x: Option<f64>,
) -> String {
    let all = series
        .iter()
        .flat_map(|s| s.points.iter())
        .filter(|p| p.0.is_finite() && p.1.is_finite());
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for &(x, y) in all {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    let (x_axis, y_axis) = (axis(x0, x1), axis(y0, y1));
    let (x0, x1, y0, y1) = (x_axis.from, x_axis.to, y_axis.from, y_axis.to);
    let sx = |x: f64| M + (x - x0) / (x1 - x0) * (W - 2.0 * M);
    let sy = |y: f64| H - M - (y - y0) / (y1 - y0) * (H - 2.0 * M);
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}" font-family="sans-serif" font-size="12">"#
    );
    let _ = writeln!(s, r#"<rect width="100%" height="100%" fill="white"/>"#);
    let _ = writeln!(
        s,
        r#"<text x="{}" y="20" text-anchor="middle" font-size="14">{title}</text>"#,
        W / 2.0
    );
    let _ = writeln!(
        s,
        r#"<rect x="{M}" y="{M}" width="{}" height="{}" fill="none" stroke="black"/>"#,
        W - 2.0 * M,
        H - 2.0 * M
    );
    for (fx, label) in &x_axis.ticks {
        let _ = writeln!(
            s,
            r#"<text x="{:.1}" y="{:.1}" text-anchor="middle">{label}</text>"#,
            sx(*fx),
            H - M + 18.0,
        );
    }
    for (fy, label) in &y_axis.ticks {
        let _ = writeln!(
            s,
            r#"<text x="{:.1}" y="{:.1}" text-anchor="end">{label}</text>"#,
            M - 6.0,
            sy(*fy) + 4.0,
        );
    }
    if y0 < 0.0 && y1 > 0.0 {
        let _ = writeln!(
            s,
            r##"<line x1="{M}" x2="{}" y1="{:.1}" y2="{:.1}" stroke="#888" stroke-dasharray="4 3"/>"##,
            W - M,
            sy(0.0),
            sy(0.0)
        );
    }
    if let Some(x) = marker_x.filter(|x| *x >= x0 && *x <= x1) {
        let _ = writeln!(
            s,
            r##"<line x1="{:.1}" x2="{:.1}" y1="{M}" y2="{}" stroke="#c00" stroke-dasharray="6 3"/>"##,
            sx(x),
            sx(x),
            H - M
        );
        let _ = writeln!(
            s,
            r##"<text x="{:.1}" y="{}" fill="#c00">{}</text>"##,
            sx(x) + 4.0,
            M + 14.0,
            significant(x)
        );
    }
    let _ = writeln!(
        s,
        r#"<text x="{}" y="{}" text-anchor="middle">{x_label}</text>"#,
        W / 2.0,
        H - 15.0
    );
    let _ = writeln!(
        s,
        r#"<text x="15" y="{}" text-anchor="middle" transform="rotate(-90 15 {})">{y_label}</text>"#,
        H / 2.0,
        H / 2.0
    );
    let palette = [
        "#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f",
        "#bcbd22", "#17becf",
    ];
    for (k, ser) in series.iter().enumerate() {
        let pts: Vec<String> = ser
            .points
            .iter()
            .filter(|p| p.0.is_finite() && p.1.is_finite())
            .map(|&(x, y)| format!("{:.1},{:.1}", sx(x), sy(y)))
            .collect();
        let _ = writeln!(
            s,
            r#"<polyline fill="none" stroke="{}" stroke-width="1.2" points="{}"/>"#,
            palette[k % palette.len()],
            pts.join(" ")
        );
        if !ser.label.is_empty() {
            let _ = writeln!(
                s,
                r#"<text x="{}" y="{}" fill="{}">{}</text>"#,
                W - M - 120.0,
                M + 16.0 + 14.0 * k as f64,
                palette[k % palette.len()],
                ser.label
            );
        }
    }
    s.push_str("</svg>\n");
    s
}

/// Write `root-locus-real.svg` (Re λ against V, the paper's Fig. 6) and `root-locus-complex.svg`
/// (Re against Im, Fig. 7) for the oscillatory branches (Im λ > 0) of a locus.
pub(crate) fn root_locus_svgs(
    dir: &Path,
    name: &str,
    locus: &RootLocus,
    critical: Option<f64>,
) -> Result<()> {
    std::fs::create_dir_all(dir)
        .with_context(|| format!("--plot-dir: cannot create {}", dir.display()))?;
    let branches: Vec<usize> = (0..locus.branches())
        .filter(|&j| locus.branch(j).iter().any(|l| l.1 > 1e-9))
        // Keep the slow modes readable: branches whose |λ| stays below 200 1/s somewhere.
        .filter(|&j| locus.branch(j).iter().any(|l| l.0.hypot(l.1) < 200.0))
        .collect();
    let real: Vec<Series<'_>> = branches
        .iter()
        .map(|&j| Series {
            points: locus
                .speeds
                .iter()
                .zip(locus.branch(j))
                .map(|(v, l)| (*v, l.0))
                .collect(),
            label: "",
        })
        .collect();
    let complex: Vec<Series<'_>> = branches
        .iter()
        .map(|&j| Series {
            points: locus.branch(j).iter().map(|l| (l.0, l.1)).collect(),
            label: "",
        })
        .collect();
    let a = svg(
        &format!("{name}: real part against speed"),
        "V [m/s]",
        "Re λ [1/s]",
        &real,
        critical,
    );
    let b = svg(
        &format!("{name}: root locus"),
        "Re λ [1/s]",
        "Im λ [rad/s]",
        &complex,
        None,
    );
    for (file, text) in [("root-locus-real.svg", a), ("root-locus-complex.svg", b)] {
        let path = dir.join(file);
        std::fs::write(&path, text).with_context(|| format!("cannot write {}", path.display()))?;
    }
    Ok(())
}

/// Two plots of [`svg`] side by side in one SVG document.
pub(crate) fn side_by_side(left: &str, right: &str) -> String {
    let inner = |doc: &str, x: f64| doc.replacen("<svg ", &format!(r#"<svg x="{x}" y="0" "#), 1);
    format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{}\" height=\"{H}\">\n{}{}</svg>\n",
        2.0 * W,
        inner(left, 0.0),
        inner(right, W)
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn labels(a: &Axis) -> Vec<&str> {
        a.ticks.iter().map(|t| t.1.as_str()).collect()
    }

    #[test]
    fn ticks_are_round_multiples_of_a_nice_step() {
        // 0…4.3 padded to 0…4.515 (not below 0): step 1, axis 0…5.
        let a = axis(0.0, 4.3);
        assert_eq!(labels(&a), ["0", "1", "2", "3", "4", "5"]);
        assert!(a.from.abs() < 1e-12 && (a.to - 5.0).abs() < 1e-12);
        // −3.2…−0.5 padded to −3.335…−0.365: step 0.5, axis −3.5…0.
        let a = axis(-3.2, -0.5);
        assert_eq!(
            labels(&a),
            [
                "-3.5", "-3.0", "-2.5", "-2.0", "-1.5", "-1.0", "-0.5", "0.0"
            ]
        );
        // A span of 0.06: step 0.01, two decimals, no float noise.
        let a = axis(-0.0123, 0.0456);
        assert_eq!(labels(&a)[..3], ["-0.02", "-0.01", "0.00"]);
        assert!(a.ticks.iter().all(|t| t.1.len() <= 5), "{a:?}");
        // A single value, and no data at all.
        assert_eq!(labels(&axis(3.0, 3.0)), ["2.0", "2.5", "3.0", "3.5", "4.0"]);
        assert_eq!(
            labels(&axis(f64::INFINITY, f64::NEG_INFINITY)),
            ["-1.0", "-0.5", "0.0", "0.5", "1.0"]
        );
    }

    #[test]
    fn extreme_steps_keep_significant_digits() {
        let a = axis(0.0, 3e-6);
        assert!(a.ticks.len() >= 4 && a.ticks.len() <= 9, "{a:?}");
        assert!(a.ticks.iter().all(|t| t.1.len() < 12), "{a:?}");
    }
}
