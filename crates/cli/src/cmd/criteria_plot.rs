//! `raildyn criteria --plot FILE.svg`: the filtered Y/Q and ΔQ/Q0 against distance, one colour
//! per wheel — the per-sample signals (light, decimated to the smallest and largest value per
//! pixel column so that no peak is lost) under their 2 m means (solid) — with the section's
//! bounds, each wheel's 99.85 % percentile over the section (dashed) and the limit (red). Drawn
//! with the command line's plotting module; the signals come from
//! `raildyn::criteria::filtered_samples`.

use crate::plot::{Colour, Figure, Layer, Panel, Stroke, Style};
use anyhow::Result;
use raildyn::criteria::{
    Assessed, Assessment, Processed, WheelAssessment, WheelSamples, WheelSeries, Windowed,
};
use raildyn::io::format::significant;
use std::path::Path;

/// The panel of one quantity: `pick` chooses, per wheel, its 2 m means, its per-sample values
/// and its assessment; the limit is the first wheel's.
fn panel<'a>(
    title: &str,
    y_label: &str,
    (processed, samples, distance, assessment): (
        &'a Processed,
        &'a [WheelSamples],
        &'a [f64],
        &'a Assessment,
    ),
    pick: impl Fn(
        &'a WheelSeries,
        &'a WheelSamples,
        &'a WheelAssessment,
    ) -> (&'a Windowed, &'a Vec<f64>, &'a Assessed),
) -> Panel<'a> {
    let mut panel = Panel::new(title, "distance [m]", y_label);
    let wheels = processed.wheels.iter().zip(samples).zip(&assessment.wheels);
    // The per-sample signals first, so that the means are drawn over them.
    for (k, ((w, s), a)) in wheels.clone().enumerate() {
        let (_, values, _) = pick(w, s, a);
        panel = panel.with(Layer::Samples {
            label: format!("{} filtered samples", w.wheel),
            x: distance,
            y: values,
            style: Style::new(Colour::Series(k), Stroke::Light),
            class: "samples",
        });
    }
    let (from, to) = assessment.section;
    let mut limit = None;
    for (k, ((w, s), a)) in wheels.enumerate() {
        let (means, _, assessed) = pick(w, s, a);
        if k == 0 {
            limit = assessed.limit.map(|l| l.value());
        }
        let p99 = assessed.statistics.p99_85;
        panel = panel
            .with(Layer::Line {
                label: format!("{} 2 m means", w.wheel),
                points: means
                    .centres
                    .iter()
                    .copied()
                    .zip(means.means.iter().copied())
                    .collect(),
                style: Style::new(Colour::Series(k), Stroke::Solid),
                class: "means",
            })
            .with(Layer::Line {
                label: format!("{} p99.85 = {}", w.wheel, significant(p99)),
                points: vec![(from, p99), (to, p99)],
                style: Style::new(Colour::Series(k), Stroke::Dashed),
                class: "percentile",
            });
    }
    for (bound, name) in [(from, "section start"), (to, "section end")] {
        panel = panel.with(Layer::Vertical {
            label: format!("{name} {} m", significant(bound)),
            x: bound,
            style: Style::new(Colour::Guide, Stroke::Dotted),
        });
    }
    if let Some(limit) = limit {
        panel = panel.with(Layer::Horizontal {
            label: format!("limit {}", significant(limit)),
            y: limit,
            style: Style::new(Colour::Limit, Stroke::Solid),
        });
    }
    panel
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
    let data = (processed, samples, distance, assessment);
    let y_over_q = panel(
        "Y/Q: filtered samples (light), 2 m means (solid), p99.85 over the section (dashed)",
        "Y/Q [-]",
        data,
        |w, s, a| (&w.y_over_q, &s.y_over_q, &a.y_over_q),
    );
    let unloading = panel(
        "ΔQ/Q0: filtered samples (light), 2 m means (solid), p99.85 over the section (dashed)",
        "ΔQ/Q0 [-]",
        data,
        |w, s, a| (&w.delta_q_over_q0, &s.delta_q_over_q0, &a.delta_q_over_q0),
    );
    let mut figure = Figure::grid(String::new(), vec![y_over_q, unloading], 1);
    // Tall enough for a legend of three entries per wheel (four wheelsets of two wheels), and
    // a plot area of 748 px: at most 1 498 decimated points per trace.
    figure.panel_height = 560.0;
    figure.panel_width = 1000.0;
    figure.write(path, "--plot")
}
