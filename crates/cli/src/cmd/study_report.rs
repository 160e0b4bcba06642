//! `raildyn study report DIR --output REPORT.md`: the study as Markdown with SVG figures — the
//! design (the paper's Table 4), each wheel's values per run as bar charts (Figs. 8 and 10), the
//! surfaces' maxima (Table 5), one surface per level as contours (Fig. 12) with its coefficient
//! tests (Tables 6–8) and the verification at the optima (Table 9), each beside the published
//! values the study file lists as references.

use crate::plot::{Colour, Figure, Grid, Layer, Panel, Stroke, Style};
use anyhow::{Context, Result, anyhow};
use raildyn::io::format::significant;
use raildyn::study::collect::{self, Surface, Verification};
use raildyn::study::execute::RunResult;
use raildyn::study::file::{Quantity, ReferenceKind};
use raildyn::study::{Plan, Study};
use std::fmt::Write as _;
use std::path::Path;

/// The published value of `kind` for (quantity, wheel, level), if the study file lists one.
fn reference<'a>(
    study: &'a Study,
    kind: ReferenceKind,
    quantity: Quantity,
    wheel: &str,
    level: Option<&str>,
) -> Option<&'a raildyn::study::file::Reference> {
    study.references.iter().find(|r| {
        r.kind == kind && r.quantity == quantity && r.wheel == wheel && r.level.as_deref() == level
    })
}

fn level_name(level: Option<&str>) -> &str {
    level.unwrap_or("-")
}

fn value_of(w: &raildyn::study::execute::WheelValues, q: Quantity) -> f64 {
    match q {
        Quantity::YOverQ => w.y_over_q,
        Quantity::DeltaQOverQ0 => w.delta_q_over_q0,
    }
}

/// Bars of `quantity` on every wheel for each run, a panel per level.
fn bars(study: &Study, plan: &Plan, results: &[RunResult], quantity: Quantity) -> Figure<'static> {
    let wheels: Vec<String> = results
        .first()
        .map(|r| r.wheels.keys().cloned().collect())
        .unwrap_or_default();
    let n = wheels.len().max(1);
    #[allow(clippy::cast_precision_loss)]
    let width = 0.8 / n as f64;
    let panels = study
        .levels()
        .into_iter()
        .map(|level| {
            let runs: Vec<(usize, &RunResult)> = plan
                .runs
                .iter()
                .zip(results)
                .filter(|(p, _)| p.level == level)
                .map(|(p, r)| (p.design_run, r))
                .collect();
            let mut panel = Panel::new(
                format!(
                    "{} per run, {}",
                    quantity.label(),
                    level_name(level.as_deref())
                ),
                "run of the design",
                &format!("{} (99.85 %)", quantity.label()),
            );
            for (k, wheel) in wheels.iter().enumerate() {
                #[allow(clippy::cast_precision_loss)]
                let offset = -0.4 + width * (k as f64 + 0.5);
                #[allow(clippy::cast_precision_loss)]
                let x = runs.iter().map(|(d, _)| *d as f64 + offset).collect();
                let heights = runs
                    .iter()
                    .map(|(_, r)| {
                        r.wheels
                            .get(wheel)
                            .map_or(f64::NAN, |w| value_of(w, quantity))
                    })
                    .collect();
                panel = panel.with(Layer::Bars {
                    label: format!("W{wheel}"),
                    x,
                    heights,
                    width: width * 0.9,
                    style: Style::new(Colour::Series(k), Stroke::Solid),
                });
            }
            panel
        })
        .collect();
    let mut figure = Figure::grid(
        format!("{} on every wheel, run by run", quantity.label()),
        panels,
        1,
    );
    figure.panel_height = 300.0;
    figure
}

/// The contour spec's surface at each level over its two factors (natural units), the other
/// factors at the level's optimum, the optimum marked.
fn contours(study: &Study, plan: &Plan, surfaces: &[Surface]) -> Result<Figure<'static>> {
    const N: usize = 60;
    let spec = &study.contour;
    let (i, j) = spec.axes;
    let a = plan.extreme;
    let mut panels = Vec::new();
    for s in surfaces
        .iter()
        .filter(|s| s.quantity == spec.quantity && s.wheel == spec.wheel)
    {
        #[allow(clippy::cast_precision_loss)]
        let coded: Vec<f64> = (0..=N)
            .map(|k| -a + 2.0 * a * k as f64 / N as f64)
            .collect();
        let natural = |f: usize, x: f64| study.factors[f].coding.to_natural(x);
        let xs = coded
            .iter()
            .map(|&x| natural(i, x))
            .collect::<raildyn::doe_rsm::Result<Vec<f64>>>()?;
        let ys = coded
            .iter()
            .map(|&y| natural(j, y))
            .collect::<raildyn::doe_rsm::Result<Vec<f64>>>()?;
        let mut point = s.optimum_coded.clone();
        let z = coded
            .iter()
            .map(|&u| {
                coded
                    .iter()
                    .map(|&v| {
                        point[i] = u;
                        point[j] = v;
                        s.selected.value_at(&point)
                    })
                    .collect()
            })
            .collect();
        let label = |f: usize| {
            let factor = &study.factors[f];
            if factor.unit.is_empty() {
                factor.name.clone()
            } else {
                format!("{} [{}]", factor.name, factor.unit)
            }
        };
        let mut panel = Panel::new(
            format!(
                "{} W{}, {}",
                s.quantity.label(),
                s.wheel,
                level_name(s.level.as_deref())
            ),
            &label(i),
            &label(j),
        )
        .with(Layer::Field {
            label: "surface".into(),
            grid: Grid {
                x: xs.clone(),
                y: ys.clone(),
                z,
            },
            contours: 9,
        })
        .with(Layer::Marker {
            label: format!("maximum {}", significant(s.optimum_value)),
            x: s.optimum_natural[i],
            y: s.optimum_natural[j],
        });
        panel.x_range = Some((xs[0], xs[N]));
        panel.y_range = Some((ys[0], ys[N]));
        panels.push(panel);
    }
    if panels.is_empty() {
        return Err(anyhow!("no surface of the report's contour response"));
    }
    let mut figure = Figure::grid(
        format!(
            "the {} surface of W{} per level (other factors at the level's maximum)",
            spec.quantity.label(),
            spec.wheel
        ),
        panels,
        1,
    );
    figure.panel_height = 420.0;
    Ok(figure)
}

/// `path` relative to the working directory when it lies inside it (a report names its files
/// as the reader's checkout does).
fn relative(path: &Path) -> std::path::PathBuf {
    let absolute = std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf());
    std::env::current_dir()
        .ok()
        .and_then(|cwd| absolute.strip_prefix(cwd).ok().map(Path::to_path_buf))
        .unwrap_or(absolute)
}

/// The report's Markdown, writing its figures into `figures` (named relative to the report as
/// `link`).
pub(crate) fn report(
    study: &Study,
    plan: &Plan,
    dir: &Path,
    figures: &Path,
    link: &str,
    jobs: usize,
) -> Result<String> {
    let results = collect::results(plan, dir)?;
    let surfaces = collect::surfaces(study, plan, dir)?;
    let verified: Vec<Verification> = collect::verify(study, plan, dir, jobs, &|_| {})?;
    std::fs::create_dir_all(figures)
        .with_context(|| format!("--output: cannot create {}", figures.display()))?;
    let mut md = String::new();
    let _ = writeln!(md, "# {}\n", study.name);
    let _ = writeln!(
        md,
        "Written by `raildyn study report` from `{}` ({} runs). Every number below is computed; the paper's, where the study file lists them as references, stand beside ours.\n",
        relative(&study.path).display(),
        plan.runs.len(),
    );
    // The design.
    let _ = writeln!(md, "## The design (the paper's Table 4)\n");
    let levels = study.levels();
    let mut head = String::from("| run |");
    let mut rule = String::from("| --- |");
    for l in &levels {
        let _ = write!(head, " id {} |", level_name(l.as_deref()));
        rule += " --- |";
    }
    for (f, unit) in plan.factors.iter().zip(&plan.units) {
        let _ = write!(head, " {f} [{unit}] |");
        rule += " ---: |";
    }
    let _ = writeln!(md, "{head}\n{rule}");
    let per_level = study.design.runs().len();
    for k in 0..per_level {
        let mut row = format!("| {} |", k + 1);
        for (li, _) in levels.iter().enumerate() {
            let _ = write!(row, " {} |", plan.runs[li * per_level + k].id);
        }
        for v in &plan.runs[k].natural {
            let _ = write!(row, " {} |", significant(*v));
        }
        let _ = writeln!(md, "{row}");
    }
    // Bars.
    let _ = writeln!(
        md,
        "\n## Every wheel, run by run (the paper's Figs. 8 and 10)\n"
    );
    let mut quantities: Vec<Quantity> = study.responses.iter().map(|r| r.quantity).collect();
    quantities.dedup();
    for q in quantities {
        let name = format!("bars-{}.svg", q.key());
        bars(study, plan, &results, q).write(&figures.join(&name), "--output")?;
        let _ = writeln!(
            md,
            "![{} on every wheel per run]({link}/{name})\n",
            q.label()
        );
    }
    // Table 5.
    let _ = writeln!(
        md,
        "## The surfaces' maxima (the paper's Table 5)\n\nStepwise selection (p-enter {}, p-remove {}), the maximum of the selected surface on the box ±{} (coded). Significant: p < {}.\n",
        study.analysis.p_enter,
        study.analysis.p_remove,
        significant(plan.extreme),
        study.analysis.significance
    );
    let mut head = String::from("| quantity | wheel | level |");
    let mut rule = String::from("| --- | --- | --- |");
    for f in &plan.factors {
        let _ = write!(head, " {f} |");
        rule += " ---: |";
    }
    let _ = writeln!(
        md,
        "{head} maximum | R² | significant | paper | ours − paper |\n{rule} ---: | ---: | --- | ---: | ---: |"
    );
    for s in &surfaces {
        let mut row = format!(
            "| {} | {} | {} |",
            s.quantity.label(),
            s.wheel,
            level_name(s.level.as_deref())
        );
        for v in &s.optimum_natural {
            let _ = write!(row, " {} |", significant(*v));
        }
        let paper = reference(
            study,
            ReferenceKind::Maximum,
            s.quantity,
            &s.wheel,
            s.level.as_deref(),
        );
        let _ = writeln!(
            md,
            "{row} {:.3} | {:.3} | {} | {} | {} |",
            s.optimum_value,
            s.selected.r_squared(),
            if s.significant.is_empty() {
                "—".to_owned()
            } else {
                s.significant.join(", ")
            },
            paper.map_or("".to_owned(), |p| format!("{:.3}", p.value)),
            paper.map_or("".to_owned(), |p| format!(
                "{:+.3}",
                s.optimum_value - p.value
            ))
        );
    }
    // How the maxima compare with the paper's, per quantity.
    for q in [Quantity::YOverQ, Quantity::DeltaQOverQ0] {
        let d: Vec<f64> = surfaces
            .iter()
            .filter(|s| s.quantity == q)
            .filter_map(|s| {
                reference(
                    study,
                    ReferenceKind::Maximum,
                    q,
                    &s.wheel,
                    s.level.as_deref(),
                )
                .map(|p| s.optimum_value - p.value)
            })
            .collect();
        if d.is_empty() {
            continue;
        }
        let below = d.iter().filter(|x| **x < 0.0).count();
        let (lo, hi) = d
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                (a.min(x), b.max(x))
            });
        let _ = writeln!(
            md,
            "\n{}: of {} maxima with a published value, {} are below the paper's and {} above; ours − paper from {:+.3} to {:+.3}.",
            q.label(),
            d.len(),
            below,
            d.len() - below,
            lo,
            hi
        );
    }
    // Contours and coefficient tests.
    let spec = &study.contour;
    let _ = writeln!(
        md,
        "\n## The {} surface of W{} (the paper's Fig. 12 and Tables 6–8)\n",
        spec.quantity.label(),
        spec.wheel
    );
    contours(study, plan, &surfaces)?.write(&figures.join("contours.svg"), "--output")?;
    let _ = writeln!(md, "![the surfaces per level]({link}/contours.svg)\n");
    for s in surfaces
        .iter()
        .filter(|s| s.quantity == spec.quantity && s.wheel == spec.wheel)
    {
        let anova = s.selected.anova();
        let _ = writeln!(
            md,
            "**{}**: regression {} d.o.f., SS {}, F0 {}, p {}; residual {} d.o.f., MS {}.\n\n| term | coefficient | std. error | t0 | p |\n| --- | ---: | ---: | ---: | ---: |",
            level_name(s.level.as_deref()),
            anova.regression.dof,
            significant(anova.regression.ss),
            significant(anova.regression.f),
            significant(anova.regression.p),
            anova.residual.dof,
            significant(anova.residual.ms)
        );
        for c in s.selected.coefficients() {
            let _ = writeln!(
                md,
                "| {} | {:.6} | {:.6} | {:.3} | {} |",
                c.term,
                c.estimate,
                c.std_error,
                c.t,
                significant(c.p)
            );
        }
        let _ = writeln!(md);
    }
    // Table 9.
    let _ = writeln!(
        md,
        "## The maxima verified by simulation (the paper's Table 9)\n\nEach surface's optimum simulated; relative difference = (predicted − simulated)/simulated.\n"
    );
    let _ = writeln!(
        md,
        "| quantity | wheel | level | predicted | simulated | difference | paper predicted | paper simulated | paper difference |\n| --- | --- | --- | ---: | ---: | ---: | ---: | ---: | ---: |"
    );
    for v in &verified {
        let level = v.level.as_deref();
        let predicted = reference(study, ReferenceKind::Maximum, v.quantity, &v.wheel, level);
        let simulated = reference(study, ReferenceKind::Verified, v.quantity, &v.wheel, level);
        let paper_difference = match (predicted, simulated) {
            (Some(p), Some(s)) => format!("{:+.1} %", 100.0 * (p.value - s.value) / s.value),
            _ => String::new(),
        };
        let (ours, difference) = match (&v.simulated, v.relative_difference()) {
            (Ok(s), Some(d)) => (format!("{s:.3}"), format!("{:+.1} %", 100.0 * d)),
            (Err(e), _) => (format!("failed: {e}"), String::new()),
            _ => (String::new(), String::new()),
        };
        let _ = writeln!(
            md,
            "| {} | {} | {} | {:.3} | {ours} | {difference} | {} | {} | {paper_difference} |",
            v.quantity.label(),
            v.wheel,
            level_name(level),
            v.predicted,
            predicted.map_or(String::new(), |p| format!("{:.3}", p.value)),
            simulated.map_or(String::new(), |p| format!("{:.3}", p.value)),
        );
    }
    let ours: Vec<f64> = verified
        .iter()
        .filter_map(Verification::relative_difference)
        .collect();
    if !ours.is_empty() {
        let (lo, hi) = ours
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                (a.min(x), b.max(x))
            });
        let _ = writeln!(
            md,
            "\nThe surfaces predict the simulations at their optima within {:+.1} % … {:+.1} % ({} optima).",
            100.0 * lo,
            100.0 * hi,
            ours.len()
        );
    }
    let sources: Vec<&str> = {
        let mut s: Vec<&str> = study.references.iter().map(|r| r.source.as_str()).collect();
        s.sort_unstable();
        s.dedup();
        s
    };
    if !sources.is_empty() {
        let _ = writeln!(md, "\nThe paper's values: {}.", sources.join("; "));
    }
    Ok(md)
}
