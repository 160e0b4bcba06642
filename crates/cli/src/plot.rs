//! The one plotting module of the command line: every `--plot` and `--plot-dir` draws with it.
//!
//! A [`Figure`] is a grid of [`Panel`]s; a panel is a list of [`Layer`]s (lines, dense traces
//! decimated per pixel column, reference lines, markers, a scalar field with contours). One
//! axis code serves every panel: the range of its layers, padded, widened to a nice step of 1, 2
//! or 5 × 10ᵏ (Heckbert's "nice numbers", *Graphics Gems* I, 1990) with tick labels at the
//! step's decimals; one legend code names every layer that carries a label, beside the plot
//! area, with a swatch drawn in the layer's own style.
//!
//! Plain SVG written by hand, not `plotters`: the plots are a few polylines, text and
//! rectangles; the dense traces are decimated to the smallest and largest value per pixel column
//! (so no peak is lost) before they are written; and the command-line tests read the SVG's
//! classes and titles.

use raildyn::io::format::significant;
use std::fmt::Write as _;
use std::path::Path;

/// Series colours (matplotlib's "tab10").
const PALETTE: [&str; 10] = [
    "#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f",
    "#bcbd22", "#17becf",
];

/// Space around a panel's plot area [px]: left (y ticks and label), right (the legend, at
/// least; wider for long labels), top (the panel title), bottom (x ticks and label).
const LEFT: f64 = 72.0;
const RIGHT: f64 = 180.0;
/// Width of a legend character at the 12 px font, generously [px].
const CHARACTER: f64 = 6.8;
const TOP: f64 = 40.0;
const BOTTOM: f64 = 52.0;
/// Height of the figure title [px].
const TITLE: f64 = 28.0;
/// Height of one legend entry [px].
const ENTRY: f64 = 16.0;

/// A layer's colour.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Colour {
    /// The k-th colour of the palette (cycled).
    Series(usize),
    /// Red, for limits and the critical speed.
    Limit,
    /// Grey, for bounds and guides.
    Guide,
}

impl Colour {
    fn css(self) -> &'static str {
        match self {
            Self::Series(k) => PALETTE[k % PALETTE.len()],
            Self::Limit => "#d00000",
            Self::Guide => "#555555",
        }
    }
}

/// How a line is stroked.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Stroke {
    /// Solid, 1.2 px.
    Solid,
    /// Dashed, 1.2 px.
    Dashed,
    /// Dotted, 1 px.
    Dotted,
    /// Light (30 % opacity), 0.8 px: dense per-sample traces under their means.
    Light,
}

impl Stroke {
    fn attributes(self) -> &'static str {
        match self {
            Self::Solid => r#"stroke-width="1.2""#,
            Self::Dashed => r#"stroke-width="1.2" stroke-dasharray="6,4""#,
            Self::Dotted => r#"stroke-width="1" stroke-dasharray="2,3""#,
            Self::Light => r#"stroke-width="0.8" stroke-opacity="0.3""#,
        }
    }
}

/// A style: colour and stroke.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Style {
    /// The colour.
    pub(crate) colour: Colour,
    /// The stroke.
    pub(crate) stroke: Stroke,
}

impl Style {
    /// The k-th series colour, solid; from the 11th series on, dashed (so no two of 20
    /// series look alike).
    pub(crate) fn series(k: usize) -> Self {
        Self {
            colour: Colour::Series(k),
            stroke: if k < PALETTE.len() {
                Stroke::Solid
            } else {
                Stroke::Dashed
            },
        }
    }

    /// The given colour and stroke.
    pub(crate) fn new(colour: Colour, stroke: Stroke) -> Self {
        Self { colour, stroke }
    }
}

/// A scalar field z(x, y) on a grid: `z[i][j]` at (`x[i]`, `y[j]`).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Grid {
    /// Grid abscissae, increasing.
    pub(crate) x: Vec<f64>,
    /// Grid ordinates, increasing.
    pub(crate) y: Vec<f64>,
    /// Values, one row per abscissa.
    pub(crate) z: Vec<Vec<f64>>,
}

/// One thing drawn in a panel. Every layer has a label, and the legend names it.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Layer<'a> {
    /// A polyline through points, broken where a point is not finite. `class` goes into the
    /// SVG (`<polyline class="…">`) for readers of the file.
    Line {
        /// Legend text.
        label: String,
        /// (x, y) points.
        points: Vec<(f64, f64)>,
        /// Colour and stroke.
        style: Style,
        /// SVG class of the polyline.
        class: &'static str,
    },
    /// A dense trace, x increasing, decimated to the smallest and largest value per pixel
    /// column in sample order (so that peaks survive), broken where a value is not finite.
    Samples {
        /// Legend text.
        label: String,
        /// Abscissae, increasing.
        x: &'a [f64],
        /// Values.
        y: &'a [f64],
        /// Colour and stroke.
        style: Style,
        /// SVG class of the polylines.
        class: &'static str,
    },
    /// A horizontal line across the plot area at `y`.
    Horizontal {
        /// Legend text.
        label: String,
        /// Ordinate.
        y: f64,
        /// Colour and stroke.
        style: Style,
    },
    /// A vertical line across the plot area at `x`.
    Vertical {
        /// Legend text.
        label: String,
        /// Abscissa.
        x: f64,
        /// Colour and stroke.
        style: Style,
    },
    /// A circled point (an optimum); the label is also the point's SVG title.
    Marker {
        /// Legend text.
        label: String,
        /// Abscissa.
        x: f64,
        /// Ordinate.
        y: f64,
    },
    /// Bars from 0 to each value, centred on `x` with `width` (one series of a grouped bar
    /// chart: offset the series' x by their share of the group).
    Bars {
        /// Legend text.
        label: String,
        /// Bar centres.
        x: Vec<f64>,
        /// Bar heights (non-finite: no bar).
        heights: Vec<f64>,
        /// Bar width, in x units.
        width: f64,
        /// Colour (the stroke is ignored).
        style: Style,
    },
    /// A scalar field as a heat map (blue low, red high) with `contours` levels of iso-lines.
    Field {
        /// Legend text (the range of the values is added).
        label: String,
        /// The field.
        grid: Grid,
        /// Number of contour levels, evenly spaced between the extremes.
        contours: usize,
    },
}

impl Layer<'_> {
    fn label(&self) -> &str {
        match self {
            Self::Line { label, .. }
            | Self::Samples { label, .. }
            | Self::Horizontal { label, .. }
            | Self::Vertical { label, .. }
            | Self::Marker { label, .. }
            | Self::Bars { label, .. }
            | Self::Field { label, .. } => label,
        }
    }

    /// The layer's extent: (x range, y range), each `None` where it has none.
    fn extent(&self) -> (Span, Span) {
        match self {
            Self::Line { points, .. } => (
                span(points.iter().map(|p| p.0)),
                span(points.iter().filter(|p| p.0.is_finite()).map(|p| p.1)),
            ),
            Self::Samples { x, y, .. } => (span(x.iter().copied()), span(y.iter().copied())),
            Self::Horizontal { y, .. } => (None, span([*y].into_iter())),
            Self::Vertical { x, .. } => (span([*x].into_iter()), None),
            Self::Marker { x, y, .. } => (span([*x].into_iter()), span([*y].into_iter())),
            Self::Bars {
                x, heights, width, ..
            } => (
                union(
                    span(x.iter().map(|c| c - width / 2.0)),
                    span(x.iter().map(|c| c + width / 2.0)),
                ),
                union(span(heights.iter().copied()), Some((0.0, 0.0))),
            ),
            Self::Field { grid, .. } => {
                (span(grid.x.iter().copied()), span(grid.y.iter().copied()))
            }
        }
    }
}

/// A data range (min, max), `None` for no finite data.
type Span = Option<(f64, f64)>;

/// The finite minimum and maximum of `values`, `None` if there is no finite value.
fn span(values: impl Iterator<Item = f64>) -> Span {
    values.filter(|v| v.is_finite()).fold(None, |acc: Span, v| {
        Some(acc.map_or((v, v), |(a, b)| (a.min(v), b.max(v))))
    })
}

fn union(a: Span, b: Span) -> Span {
    match (a, b) {
        (Some(a), Some(b)) => Some((a.0.min(b.0), a.1.max(b.1))),
        (a, b) => a.or(b),
    }
}

/// One panel: a plot area with its axes, title, layers and legend.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Panel<'a> {
    /// Title above the plot area.
    pub(crate) title: String,
    /// Label of the x axis, with its unit.
    pub(crate) x_label: String,
    /// Label of the y axis, with its unit.
    pub(crate) y_label: String,
    /// The layers, drawn in order (later on top).
    pub(crate) layers: Vec<Layer<'a>>,
    /// A fixed x range instead of the layers' extent (still widened to nice ticks).
    pub(crate) x_range: Option<(f64, f64)>,
    /// A fixed y range instead of the layers' extent.
    pub(crate) y_range: Option<(f64, f64)>,
}

impl<'a> Panel<'a> {
    /// A panel without layers.
    pub(crate) fn new(title: impl Into<String>, x_label: &str, y_label: &str) -> Self {
        Self {
            title: title.into(),
            x_label: x_label.to_owned(),
            y_label: y_label.to_owned(),
            layers: Vec::new(),
            x_range: None,
            y_range: None,
        }
    }

    /// Add a layer.
    pub(crate) fn with(mut self, layer: Layer<'a>) -> Self {
        self.layers.push(layer);
        self
    }

    /// Add a line (`class` "series").
    pub(crate) fn line(
        self,
        label: impl Into<String>,
        points: Vec<(f64, f64)>,
        style: Style,
    ) -> Self {
        self.with(Layer::Line {
            label: label.into(),
            points,
            style,
            class: "series",
        })
    }
}

/// A figure: panels in a grid of `columns`, each `panel_width` × `panel_height` px.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Figure<'a> {
    /// Title over the whole figure (none if empty).
    pub(crate) title: String,
    /// The panels, row by row.
    pub(crate) panels: Vec<Panel<'a>>,
    /// Panels per row.
    pub(crate) columns: usize,
    /// Width of one panel, legend included [px].
    pub(crate) panel_width: f64,
    /// Height of one panel [px].
    pub(crate) panel_height: f64,
}

impl<'a> Figure<'a> {
    /// One panel of 900 × 480 px.
    pub(crate) fn single(panel: Panel<'a>) -> Self {
        Self::grid(String::new(), vec![panel], 1)
    }

    /// Panels in `columns` columns, 900 × 480 px each.
    pub(crate) fn grid(title: String, panels: Vec<Panel<'a>>, columns: usize) -> Self {
        Self {
            title,
            panels,
            columns: columns.max(1),
            panel_width: 900.0,
            panel_height: 480.0,
        }
    }

    /// The SVG document.
    pub(crate) fn svg(&self) -> String {
        let rows = self.panels.len().div_ceil(self.columns).max(1);
        let title_height = if self.title.is_empty() { 0.0 } else { TITLE };
        #[allow(clippy::cast_precision_loss)]
        let (width, height) = (
            self.columns as f64 * self.panel_width,
            title_height + rows as f64 * self.panel_height,
        );
        let mut s = String::new();
        let _ = writeln!(
            s,
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" font-family="sans-serif" font-size="12">"#
        );
        let _ = writeln!(s, r#"<rect width="100%" height="100%" fill="white"/>"#);
        if !self.title.is_empty() {
            let _ = writeln!(
                s,
                r#"<text x="{}" y="19" text-anchor="middle" font-size="15">{}</text>"#,
                width / 2.0,
                escape(&self.title)
            );
        }
        for (k, panel) in self.panels.iter().enumerate() {
            #[allow(clippy::cast_precision_loss)]
            let origin = (
                (k % self.columns) as f64 * self.panel_width,
                title_height + (k / self.columns) as f64 * self.panel_height,
            );
            draw_panel(&mut s, panel, origin, (self.panel_width, self.panel_height));
        }
        s.push_str("</svg>\n");
        s
    }

    /// Write the SVG document to `path`; `option` names the command-line option in the error.
    pub(crate) fn write(&self, path: &Path, option: &str) -> anyhow::Result<()> {
        std::fs::write(path, self.svg())
            .map_err(|e| anyhow::anyhow!("{option}: cannot write {}: {e}", path.display()))
    }
}

/// Text for SVG: `&`, `<`, `>` and `"` escaped.
fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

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
/// single value), then widened to whole multiples of a step of 1, 2 or 5 × 10ᵏ giving about
/// five intervals. Labels have the step's decimals, so they read 0.02, 0.04 … rather than the
/// float noise of 0.04000000001; very small or large steps fall back to [`significant`].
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

/// The map from data to pixels of one panel's plot area.
#[derive(Debug, Clone, Copy)]
struct Frame {
    /// Plot area: left, top, width, height [px].
    left: f64,
    top: f64,
    width: f64,
    height: f64,
    /// Data ranges of the axes.
    x: (f64, f64),
    y: (f64, f64),
}

impl Frame {
    fn sx(&self, x: f64) -> f64 {
        self.left + (x - self.x.0) / (self.x.1 - self.x.0) * self.width
    }
    fn sy(&self, y: f64) -> f64 {
        self.top + self.height - (y - self.y.0) / (self.y.1 - self.y.0) * self.height
    }
    fn right(&self) -> f64 {
        self.left + self.width
    }
    fn bottom(&self) -> f64 {
        self.top + self.height
    }
}

fn draw_panel(s: &mut String, panel: &Panel<'_>, origin: (f64, f64), size: (f64, f64)) {
    let (mut xs, mut ys) = (None, None);
    for layer in &panel.layers {
        let (x, y) = layer.extent();
        xs = union(xs, x);
        ys = union(ys, y);
    }
    let xs = panel.x_range.or(xs).unwrap_or((f64::NAN, f64::NAN));
    let ys = panel.y_range.or(ys).unwrap_or((f64::NAN, f64::NAN));
    let (x_axis, y_axis) = (axis(xs.0, xs.1), axis(ys.0, ys.1));
    // The legend's room: its swatch, gap and longest entry.
    #[allow(clippy::cast_precision_loss)]
    let longest = panel
        .layers
        .iter()
        .map(|l| legend_text(l).chars().count())
        .max()
        .unwrap_or(0) as f64;
    let right = RIGHT.max(52.0 + CHARACTER * longest);
    let frame = Frame {
        left: origin.0 + LEFT,
        top: origin.1 + TOP,
        width: size.0 - LEFT - right,
        height: size.1 - TOP - BOTTOM,
        x: (x_axis.from, x_axis.to),
        y: (y_axis.from, y_axis.to),
    };
    let _ = writeln!(
        s,
        r#"<text x="{}" y="{}" font-size="13">{}</text>"#,
        frame.left,
        frame.top - 12.0,
        escape(&panel.title)
    );
    // Fields first (they fill the area), then the frame, ticks and lines over them.
    for layer in &panel.layers {
        if let Layer::Field { grid, contours, .. } = layer {
            draw_field(s, &frame, grid, *contours);
        }
    }
    let _ = writeln!(
        s,
        r#"<rect x="{}" y="{}" width="{}" height="{}" fill="none" stroke="black"/>"#,
        frame.left, frame.top, frame.width, frame.height
    );
    for (x, label) in &x_axis.ticks {
        let px = frame.sx(*x);
        let _ = writeln!(
            s,
            r#"<line x1="{px:.1}" x2="{px:.1}" y1="{b}" y2="{b2}" stroke="black"/><text x="{px:.1}" y="{}" text-anchor="middle">{label}</text>"#,
            frame.bottom() + 18.0,
            b = frame.bottom(),
            b2 = frame.bottom() + 4.0,
        );
    }
    for (y, label) in &y_axis.ticks {
        let py = frame.sy(*y);
        let _ = writeln!(
            s,
            r#"<line x1="{l2}" x2="{l}" y1="{py:.1}" y2="{py:.1}" stroke="black"/><text x="{}" y="{:.1}" text-anchor="end">{label}</text>"#,
            frame.left - 6.0,
            py + 4.0,
            l = frame.left,
            l2 = frame.left - 4.0,
        );
    }
    let _ = writeln!(
        s,
        r#"<text x="{}" y="{}" text-anchor="middle">{}</text>"#,
        frame.left + frame.width / 2.0,
        frame.bottom() + 38.0,
        escape(&panel.x_label)
    );
    let (lx, ly) = (origin.0 + 16.0, frame.top + frame.height / 2.0);
    let _ = writeln!(
        s,
        r#"<text x="{lx}" y="{ly}" text-anchor="middle" transform="rotate(-90 {lx} {ly})">{}</text>"#,
        escape(&panel.y_label)
    );
    let has_field = panel
        .layers
        .iter()
        .any(|l| matches!(l, Layer::Field { .. }));
    if !has_field && frame.y.0 < 0.0 && frame.y.1 > 0.0 {
        let _ = writeln!(
            s,
            r##"<line x1="{}" x2="{}" y1="{y:.1}" y2="{y:.1}" stroke="#aaa" stroke-dasharray="4 3"/>"##,
            frame.left,
            frame.right(),
            y = frame.sy(0.0)
        );
    }
    for layer in &panel.layers {
        draw_layer(s, &frame, layer);
    }
    draw_legend(s, &frame, &panel.layers);
}

fn draw_layer(s: &mut String, frame: &Frame, layer: &Layer<'_>) {
    match layer {
        Layer::Line {
            points,
            style,
            class,
            ..
        } => {
            let mut run = String::new();
            for &(x, y) in points {
                if x.is_finite() && y.is_finite() {
                    let _ = write!(run, "{:.1},{:.1} ", frame.sx(x), frame.sy(y));
                } else if !run.is_empty() {
                    polyline(s, class, *style, run.trim_end());
                    run.clear();
                }
            }
            if !run.is_empty() {
                polyline(s, class, *style, run.trim_end());
            }
        }
        Layer::Samples {
            x, y, style, class, ..
        } => {
            for run in decimated(x, y, |v| frame.sx(v), |v| frame.sy(v)) {
                polyline(s, class, *style, run.trim_end());
            }
        }
        Layer::Horizontal { y, style, .. } => {
            let py = frame.sy(*y);
            let _ = writeln!(
                s,
                r#"<line class="reference" x1="{}" x2="{}" y1="{py:.1}" y2="{py:.1}" stroke="{}" {}/>"#,
                frame.left,
                frame.right(),
                style.colour.css(),
                style.stroke.attributes()
            );
        }
        Layer::Vertical { x, style, .. } => {
            let px = frame.sx(*x);
            let _ = writeln!(
                s,
                r#"<line class="reference" x1="{px:.1}" x2="{px:.1}" y1="{}" y2="{}" stroke="{}" {}/>"#,
                frame.top,
                frame.bottom(),
                style.colour.css(),
                style.stroke.attributes()
            );
        }
        Layer::Marker { label, x, y } => {
            let _ = writeln!(
                s,
                r#"<circle cx="{:.2}" cy="{:.2}" r="6" fill="white" stroke="black" stroke-width="2"><title>{}</title></circle>"#,
                frame.sx(*x),
                frame.sy(*y),
                escape(label)
            );
        }
        Layer::Bars {
            x,
            heights,
            width,
            style,
            label,
        } => {
            let zero = frame.sy(0.0);
            for (&c, &h) in x.iter().zip(heights) {
                if !(c.is_finite() && h.is_finite()) {
                    continue;
                }
                let (left, right) = (frame.sx(c - width / 2.0), frame.sx(c + width / 2.0));
                let top = frame.sy(h);
                let _ = writeln!(
                    s,
                    r#"<rect class="bar" x="{:.1}" y="{:.1}" width="{:.1}" height="{:.1}" fill="{}"><title>{}: {}</title></rect>"#,
                    left,
                    top.min(zero),
                    (right - left).max(0.5),
                    (zero - top).abs(),
                    style.colour.css(),
                    escape(label),
                    significant(h)
                );
            }
        }
        Layer::Field { .. } => {}
    }
}

fn polyline(s: &mut String, class: &str, style: Style, points: &str) {
    let _ = writeln!(
        s,
        r#"<polyline class="{class}" fill="none" stroke="{}" {} points="{points}"/>"#,
        style.colour.css(),
        style.stroke.attributes()
    );
}

/// The legend: one entry per labelled layer, beside the plot area, each with a swatch in the
/// layer's style. A field's entry gives its range of values.
fn draw_legend(s: &mut String, frame: &Frame, layers: &[Layer<'_>]) {
    let x = frame.right() + 12.0;
    let _ = writeln!(s, r#"<g class="legend">"#);
    let mut k = 0.0;
    for layer in layers {
        let label = layer.label();
        if label.is_empty() {
            continue;
        }
        let y = frame.top + 10.0 + ENTRY * k;
        k += 1.0;
        let swatch = |style: Style| {
            format!(
                r#"<line x1="{x}" x2="{}" y1="{y}" y2="{y}" stroke="{}" {}/>"#,
                x + 22.0,
                style.colour.css(),
                match style.stroke {
                    // A light trace's swatch is drawn opaque enough to be seen.
                    Stroke::Light => r#"stroke-width="3" stroke-opacity="0.4""#,
                    other => other.attributes(),
                }
            )
        };
        let (mark, text) = match layer {
            Layer::Line { style, .. }
            | Layer::Samples { style, .. }
            | Layer::Horizontal { style, .. }
            | Layer::Vertical { style, .. } => (swatch(*style), label.to_owned()),
            Layer::Bars { style, .. } => (
                format!(
                    r#"<rect x="{x}" y="{}" width="22" height="10" fill="{}"/>"#,
                    y - 5.0,
                    style.colour.css()
                ),
                label.to_owned(),
            ),
            Layer::Marker { .. } => (
                format!(
                    r#"<circle cx="{}" cy="{y}" r="5" fill="white" stroke="black" stroke-width="2"/>"#,
                    x + 11.0
                ),
                label.to_owned(),
            ),
            Layer::Field { .. } => (
                format!(
                    r#"<rect x="{x}" y="{}" width="11" height="10" fill="{}"/><rect x="{}" y="{}" width="11" height="10" fill="{}"/>"#,
                    y - 5.0,
                    heat(0.0),
                    x + 11.0,
                    y - 5.0,
                    heat(1.0)
                ),
                legend_text(layer),
            ),
        };
        let _ = writeln!(
            s,
            r#"{mark}<text class="legend-entry" x="{}" y="{}">{}</text>"#,
            x + 28.0,
            y + 4.0,
            escape(&text)
        );
    }
    let _ = writeln!(s, "</g>");
}

/// A layer's legend entry: its label, and for a field the range of its values.
fn legend_text(layer: &Layer<'_>) -> String {
    match layer {
        Layer::Field { label, grid, .. } if !label.is_empty() => {
            let (lo, hi) = span(grid.z.iter().flatten().copied()).unwrap_or((0.0, 0.0));
            format!("{label} ({} … {})", significant(lo), significant(hi))
        }
        other => other.label().to_owned(),
    }
}

/// A colour from blue (t = 0) through a light middle to red (t = 1).
fn heat(t: f64) -> String {
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.5
    };
    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
    let channel = |v: f64| v.round() as u8;
    format!(
        "rgb({},{},{})",
        channel(40.0 + 215.0 * t),
        channel(80.0 + 100.0 * (1.0 - (2.0 * t - 1.0).abs())),
        channel(255.0 - 215.0 * t)
    )
}

/// The field as cells coloured by their mean value, then its iso-lines by marching squares
/// (each cell edge crossing of a level, joined in pairs), each level's path titled with it.
fn draw_field(s: &mut String, frame: &Frame, grid: &Grid, contours: usize) {
    let (nx, ny) = (grid.x.len(), grid.y.len());
    if nx < 2 || ny < 2 || grid.z.len() != nx || grid.z.iter().any(|r| r.len() != ny) {
        return;
    }
    let (lo, hi) = span(grid.z.iter().flatten().copied()).unwrap_or((0.0, 1.0));
    let z = &grid.z;
    for a in 0..nx - 1 {
        for b in 0..ny - 1 {
            let v = 0.25 * (z[a][b] + z[a + 1][b] + z[a][b + 1] + z[a + 1][b + 1]);
            let t = if hi > lo { (v - lo) / (hi - lo) } else { 0.5 };
            let (x0, x1) = (frame.sx(grid.x[a]), frame.sx(grid.x[a + 1]));
            let (y0, y1) = (frame.sy(grid.y[b + 1]), frame.sy(grid.y[b]));
            let _ = writeln!(
                s,
                r#"<rect x="{x0:.2}" y="{y0:.2}" width="{:.2}" height="{:.2}" fill="{}"/>"#,
                // Overlapping by a pixel, so that no seam shows between cells.
                x1 - x0 + 1.0,
                y1 - y0 + 1.0,
                heat(t)
            );
        }
    }
    #[allow(clippy::cast_precision_loss)]
    for l in 1..=contours {
        let level = lo + (hi - lo) * l as f64 / (contours + 1) as f64;
        let mut d = String::new();
        for a in 0..nx - 1 {
            for b in 0..ny - 1 {
                let corners = [
                    (grid.x[a], grid.y[b], z[a][b]),
                    (grid.x[a + 1], grid.y[b], z[a + 1][b]),
                    (grid.x[a + 1], grid.y[b + 1], z[a + 1][b + 1]),
                    (grid.x[a], grid.y[b + 1], z[a][b + 1]),
                ];
                let mut cross = Vec::with_capacity(4);
                for e in 0..4 {
                    let (x0, y0, v0) = corners[e];
                    let (x1, y1, v1) = corners[(e + 1) % 4];
                    if (v0 >= level) != (v1 >= level) {
                        let t = (level - v0) / (v1 - v0);
                        cross.push((x0 + t * (x1 - x0), y0 + t * (y1 - y0)));
                    }
                }
                for pair in cross.chunks(2) {
                    if let [p, q] = pair {
                        let _ = write!(
                            d,
                            "M{:.2} {:.2}L{:.2} {:.2}",
                            frame.sx(p.0),
                            frame.sy(p.1),
                            frame.sx(q.0),
                            frame.sy(q.1)
                        );
                    }
                }
            }
        }
        if !d.is_empty() {
            let _ = writeln!(
                s,
                r#"<path class="contour" d="{d}" stroke="black" stroke-width="0.8" fill="none"><title>{}</title></path>"#,
                significant(level)
            );
        }
    }
}

/// A pixel column of a decimated trace: its index and the (sample index, value) of its smallest
/// and largest value.
type Column = (i64, (usize, f64), (usize, f64));

/// The per-sample trace as SVG point lists in pixels: per pixel column the smallest and
/// largest value in sample order (so that peaks survive the decimation), broken where a value
/// is not finite (a lifted wheel's Y/Q).
fn decimated(
    x: &[f64],
    y: &[f64],
    sx: impl Fn(f64) -> f64,
    sy: impl Fn(f64) -> f64,
) -> Vec<String> {
    let mut lines = Vec::new();
    let mut points = String::new();
    let mut column: Option<Column> = None;
    let flush = |points: &mut String, column: &mut Option<Column>| {
        if let Some((c, lo, hi)) = column.take() {
            #[allow(clippy::cast_precision_loss)]
            let px = c as f64 + 0.5;
            let (first, second) = if lo.0 <= hi.0 { (lo, hi) } else { (hi, lo) };
            let _ = write!(points, "{px:.1},{:.1} ", sy(first.1));
            if second.0 != first.0 {
                let _ = write!(points, "{px:.1},{:.1} ", sy(second.1));
            }
        }
    };
    for (i, (&d, &v)) in x.iter().zip(y).enumerate() {
        if !(v.is_finite() && d.is_finite()) {
            flush(&mut points, &mut column);
            if !points.is_empty() {
                lines.push(std::mem::take(&mut points));
            }
            continue;
        }
        #[allow(clippy::cast_possible_truncation)]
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

    fn legend_entries(svg: &str) -> Vec<String> {
        svg.split(r#"<text class="legend-entry""#)
            .skip(1)
            .map(|rest| {
                let text = rest.split('>').nth(1).unwrap_or("");
                text.split('<').next().unwrap_or("").to_owned()
            })
            .collect()
    }

    /// Every kind of layer is drawn and named in its panel's legend, in order; text is
    /// escaped.
    #[test]
    fn every_layer_is_named_in_the_legend() {
        let x: Vec<f64> = (0..2000).map(|i| f64::from(i) * 0.01).collect();
        let y: Vec<f64> = x.iter().map(|v| v.sin()).collect();
        let grid = Grid {
            x: vec![-1.0, 0.0, 1.0],
            y: vec![-1.0, 0.0, 1.0],
            z: vec![
                vec![0.0, 1.0, 2.0],
                vec![1.0, 2.0, 3.0],
                vec![2.0, 3.0, 4.0],
            ],
        };
        let lines = Panel::new("lines & marks", "s [m]", "y [-]")
            .line("a <mean>", vec![(0.0, 0.0), (10.0, 1.0)], Style::series(0))
            .with(Layer::Samples {
                label: "samples".into(),
                x: &x,
                y: &y,
                style: Style::new(Colour::Series(1), Stroke::Light),
                class: "samples",
            })
            .with(Layer::Horizontal {
                label: "limit 0.8".into(),
                y: 0.8,
                style: Style::new(Colour::Limit, Stroke::Solid),
            })
            .with(Layer::Vertical {
                label: "section start".into(),
                x: 5.0,
                style: Style::new(Colour::Guide, Stroke::Dotted),
            });
        let field = Panel::new("field", "x1 [-]", "x2 [-]")
            .with(Layer::Field {
                label: "surface".into(),
                grid,
                contours: 3,
            })
            .with(Layer::Marker {
                label: "optimum".into(),
                x: 1.0,
                y: 1.0,
            });
        let svg = Figure::grid("two panels".into(), vec![lines, field], 2).svg();
        assert!(svg.starts_with("<svg") && svg.ends_with("</svg>\n"));
        assert_eq!(
            legend_entries(&svg),
            [
                "a &lt;mean&gt;",
                "samples",
                "limit 0.8",
                "section start",
                "surface (0 … 4)",
                "optimum"
            ]
        );
        assert!(svg.contains("lines &amp; marks"));
        assert!(svg.contains("<title>optimum</title>"));
        assert_eq!(svg.matches(r#"class="contour""#).count(), 3);
        // 2000 samples over 518 of the 648 px of the plot area (the axis runs to 25 m): at
        // least one and at most two points per pixel column.
        let samples = svg
            .split(r#"<polyline class="samples""#)
            .nth(1)
            .and_then(|r| r.split("points=\"").nth(1))
            .and_then(|r| r.split('"').next())
            .map_or(0, |p| p.split_whitespace().count());
        assert!((500..=2 * 520).contains(&samples), "{samples}");
    }

    /// A trace broken by a non-finite value is drawn as two polylines; the decimation keeps
    /// each column's extremes in sample order.
    #[test]
    fn decimation_keeps_peaks_and_breaks_at_gaps() {
        let x = [0.0, 0.1, 0.2, 0.3, 5.0, 6.0];
        let y = [0.0, 9.0, -9.0, 0.0, f64::NAN, 1.0];
        let runs = decimated(&x, &y, |v| v, |v| v);
        assert_eq!(runs.len(), 2);
        assert_eq!(runs[0].trim(), "0.5,9.0 0.5,-9.0");
        assert_eq!(runs[1].trim(), "6.5,1.0");
    }
}
