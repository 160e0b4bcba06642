//! `raildyn rsm fit`: a response surface fitted to CSV data, with its significance tests,
//! optional stepwise selection and the optimum in the design region (`raildyn-doe-rsm`, freight
//! derailment paper §4.3–5, eq. 8–11, Tables 5–9).

use crate::plot::{Figure, Grid, Layer, Panel};
use anyhow::{Context, Result, anyhow};
use clap::{Args, Subcommand, ValueEnum};
use raildyn::doe_rsm::{
    Action, DataTable, Model, ModelSpec, QuadraticSurface, Region, Regression, Sense, Step,
    StepwiseOptions, stepwise,
};
use raildyn::io::format::significant;
use serde_json::{Value, json};
use std::path::PathBuf;

/// Options of `raildyn rsm`.
#[derive(Args)]
pub(crate) struct RsmArgs {
    #[command(subcommand)]
    command: RsmCommand,
}

#[derive(Subcommand)]
enum RsmCommand {
    /// Fit a polynomial response surface by QR least squares, with ANOVA and t-tests.
    Fit(FitArgs),
}

#[derive(Clone, Copy, ValueEnum)]
enum ModelArg {
    /// 1, x1 … xk.
    Linear,
    /// Linear plus two-factor interactions.
    Interaction,
    /// Linear plus pure squares.
    PureQuadratic,
    /// The full quadratic (eq. 9).
    Quadratic,
}

#[derive(Clone, Copy, ValueEnum)]
enum OptimizeArg {
    Max,
    Min,
}

#[derive(Clone, Copy, ValueEnum)]
enum RegionArg {
    /// [−a, a]^k.
    Box,
    /// ‖x‖ ≤ a.
    Sphere,
}

#[derive(Args)]
struct FitArgs {
    /// CSV file with a header: one column per coded factor and the response.
    #[arg(long, value_name = "FILE.csv")]
    data: PathBuf,
    /// The coded factor columns, comma-separated (their names name the terms).
    #[arg(long, value_name = "x1,x2,x3", value_delimiter = ',')]
    factors: Vec<String>,
    /// The response column.
    #[arg(long, value_name = "NAME")]
    response: String,
    /// The model (upper model for --stepwise).
    #[arg(long, value_enum, default_value = "quadratic")]
    model: ModelArg,
    /// Stepwise selection from the constant model (partial F-tests).
    #[arg(long)]
    stepwise: bool,
    /// p-to-enter of --stepwise.
    #[arg(long, default_value_t = 0.05, requires = "stepwise", value_name = "P")]
    p_enter: f64,
    /// p-to-remove of --stepwise.
    #[arg(long, default_value_t = 0.10, requires = "stepwise", value_name = "P")]
    p_remove: f64,
    /// Enforce term hierarchy in --stepwise.
    #[arg(long, requires = "stepwise")]
    hierarchy: bool,
    /// Find the maximum or minimum of the fitted surface in the region.
    #[arg(long, value_enum)]
    optimize: Option<OptimizeArg>,
    /// The region of --optimize.
    #[arg(long, value_enum, default_value = "box")]
    region: RegionArg,
    /// Half-width or radius of the region in coded units (default: the largest |coded level|
    /// in the data, α for a central composite design).
    #[arg(long, value_name = "A")]
    region_size: Option<f64>,
    /// Draw the fitted surface over two factors as contours (the paper's Fig. 12) to an SVG file,
    /// the other factors at the optimum (with --optimize) or at 0, the optimum marked.
    #[arg(long, value_name = "FILE.svg")]
    plot: Option<PathBuf>,
    /// The two factors of --plot (default: the first two).
    #[arg(long, value_name = "A,B", value_delimiter = ',', requires = "plot")]
    plot_factors: Vec<String>,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

pub(crate) fn run(args: &RsmArgs) -> Result<String> {
    match &args.command {
        RsmCommand::Fit(a) => fit(a),
    }
}

fn step_json(s: &Step) -> Value {
    json!({
        "action": match s.action { Action::Add => "add", Action::Remove => "remove" },
        "term": s.term,
        "f": s.f,
        "p": s.p,
    })
}

fn fit(a: &FitArgs) -> Result<String> {
    let table = DataTable::read_csv(&a.data).context("--data")?;
    if a.factors.is_empty() {
        return Err(anyhow!("--factors: give at least one factor column"));
    }
    let points = table.points(&a.factors).context("--factors")?;
    let y = table.column(&a.response).context("--response")?;
    let spec = match a.model {
        ModelArg::Linear => ModelSpec::Linear,
        ModelArg::Interaction => ModelSpec::Interaction,
        ModelArg::PureQuadratic => ModelSpec::PureQuadratic,
        ModelArg::Quadratic => ModelSpec::Quadratic,
    };
    let model = Model::new(&a.factors, &spec).context("--factors")?;
    let (fit, steps): (Regression, Option<Vec<Step>>) = if a.stepwise {
        let options = StepwiseOptions::new(a.p_enter, a.p_remove)
            .context("--p-enter/--p-remove")?
            .with_hierarchy(a.hierarchy);
        let s = stepwise(&model, &points, y, options)?;
        (s.fit, Some(s.steps))
    } else {
        (Regression::fit(&model, &points, y)?, None)
    };
    let optimum = match a.optimize {
        None => None,
        Some(o) => {
            let size = a.region_size.unwrap_or_else(|| {
                points
                    .iter()
                    .flat_map(|p| p.iter())
                    .fold(0.0_f64, |m, v| m.max(v.abs()))
            });
            let region = match a.region {
                RegionArg::Box => Region::Box(size),
                RegionArg::Sphere => Region::Sphere(size),
            };
            let sense = match o {
                OptimizeArg::Max => Sense::Maximize,
                OptimizeArg::Min => Sense::Minimize,
            };
            let surface = QuadraticSurface::from_regression(&fit)?;
            let exact = surface
                .optimize_exact(region, sense)
                .context("--region-size")?;
            let ip = surface.optimize_interior_point(region, sense)?;
            Some((exact, ip, size))
        }
    };
    if let Some(path) = &a.plot {
        let size = optimum.as_ref().map_or_else(
            || {
                points
                    .iter()
                    .flat_map(|p| p.iter())
                    .fold(0.0_f64, |m, v| m.max(v.abs()))
            },
            |o| o.2,
        );
        let pair = if a.plot_factors.is_empty() {
            a.factors.iter().take(2).cloned().collect()
        } else {
            a.plot_factors.clone()
        };
        let index = |n: &String| {
            a.factors
                .iter()
                .position(|f| f == n)
                .ok_or_else(|| anyhow!("--plot-factors: '{n}' is not one of --factors"))
        };
        if pair.len() != 2 {
            return Err(anyhow!(
                "--plot-factors: give two factors, got {}",
                pair.len()
            ));
        }
        let (i, j) = (index(&pair[0])?, index(&pair[1])?);
        if i == j {
            return Err(anyhow!("--plot-factors: the two factors must differ"));
        }
        let base = optimum
            .as_ref()
            .map_or_else(|| vec![0.0; a.factors.len()], |o| o.0.coded.clone());
        contour_figure(
            &fit,
            &base,
            (i, j),
            (&pair[0], &pair[1]),
            size,
            optimum.as_ref().map(|o| &o.0.coded[..]),
        )
        .write(path, "--plot")?;
    }
    let an = fit.anova();
    if a.json {
        let terms: Vec<Value> = fit
            .coefficients()
            .iter()
            .map(|c| {
                json!({"term": c.term, "estimate": c.estimate, "std_error": c.std_error, "t": c.t, "p": c.p})
            })
            .collect();
        let vif: serde_json::Map<String, Value> = fit
            .coefficients()
            .iter()
            .filter_map(|c| c.vif.map(|v| (c.term.clone(), json!(v))))
            .collect();
        let mut out = json!({
            "terms": terms,
            "anova": {
                "regression": {"dof": an.regression.dof, "ss": an.regression.ss, "ms": an.regression.ms, "f": an.regression.f, "p": an.regression.p},
                "residual": {"dof": an.residual.dof, "ss": an.residual.ss, "ms": an.residual.ms},
                "total": {"dof": an.total.dof, "ss": an.total.ss},
            },
            "r_squared": fit.r_squared(),
            "adj_r_squared": fit.adj_r_squared(),
            "press": fit.press(),
            "pred_r_squared": fit.pred_r_squared(),
            "optimum": optimum.as_ref().map(|(e, _, _)| json!({"coded": e.coded, "value": e.value})),
            "vif": vif,
        });
        if let Some(l) = an.lack_of_fit {
            out["anova"]["lack_of_fit"] = json!({"dof": l.lack_of_fit.dof, "ss": l.lack_of_fit.ss, "ms": l.lack_of_fit.ms, "f": l.lack_of_fit.f, "p": l.lack_of_fit.p});
            out["anova"]["pure_error"] =
                json!({"dof": l.pure_error.dof, "ss": l.pure_error.ss, "ms": l.pure_error.ms});
        }
        if let Some(s) = &steps {
            out["steps"] = Value::Array(s.iter().map(step_json).collect());
        }
        if let Some((_, ip, size)) = &optimum {
            out["interior_point"] = json!({"coded": ip.coded, "value": ip.value, "iterations": ip.iterations, "converged": ip.converged});
            out["region_size"] = json!(size);
        }
        return Ok(format!("{}\n", serde_json::to_string_pretty(&out)?));
    }
    let mut s = String::new();
    if let Some(st) = &steps {
        s.push_str("stepwise path (p-enter ");
        s.push_str(&significant(a.p_enter));
        s.push_str(", p-remove ");
        s.push_str(&significant(a.p_remove));
        s.push_str(")\n");
        for step in st {
            let verb = match step.action {
                Action::Add => "add   ",
                Action::Remove => "remove",
            };
            s.push_str(&format!(
                "  {verb} {:<10} F = {:<12} p = {}\n",
                step.term,
                significant(step.f),
                significant(step.p)
            ));
        }
        s.push('\n');
    }
    s.push_str(&format!(
        "{:<12}{:>14}{:>14}{:>14}{:>14}{:>10}\n",
        "term", "estimate", "std error", "t", "p", "VIF"
    ));
    for c in fit.coefficients() {
        s.push_str(&format!(
            "{:<12}{:>14}{:>14}{:>14}{:>14}{:>10}\n",
            c.term,
            significant(c.estimate),
            significant(c.std_error),
            significant(c.t),
            significant(c.p),
            c.vif.map_or(String::new(), significant)
        ));
    }
    s.push_str(&format!(
        "\n{:<12}{:>6}{:>14}{:>14}{:>14}{:>14}\n",
        "source", "dof", "SS", "MS", "F0", "p"
    ));
    let r = an.regression;
    s.push_str(&format!(
        "{:<12}{:>6}{:>14}{:>14}{:>14}{:>14}\n",
        "regression",
        r.dof,
        significant(r.ss),
        significant(r.ms),
        significant(r.f),
        significant(r.p)
    ));
    if let Some(l) = an.lack_of_fit {
        let t = l.lack_of_fit;
        s.push_str(&format!(
            "{:<12}{:>6}{:>14}{:>14}{:>14}{:>14}\n",
            "lack of fit",
            t.dof,
            significant(t.ss),
            significant(t.ms),
            significant(t.f),
            significant(t.p)
        ));
        s.push_str(&format!(
            "{:<12}{:>6}{:>14}{:>14}\n",
            "pure error",
            l.pure_error.dof,
            significant(l.pure_error.ss),
            significant(l.pure_error.ms)
        ));
    }
    s.push_str(&format!(
        "{:<12}{:>6}{:>14}{:>14}\n",
        "residual",
        an.residual.dof,
        significant(an.residual.ss),
        significant(an.residual.ms)
    ));
    s.push_str(&format!(
        "{:<12}{:>6}{:>14}\n\n",
        "total",
        an.total.dof,
        significant(an.total.ss)
    ));
    s.push_str(&format!(
        "R² = {}, adjusted R² = {}, PRESS = {}, predicted R² = {}\n",
        significant(fit.r_squared()),
        significant(fit.adj_r_squared()),
        fit.press().map_or("undefined".into(), significant),
        fit.pred_r_squared().map_or("undefined".into(), significant)
    ));
    if let Some((e, ip, size)) = &optimum {
        let fmt = |x: &[f64]| {
            x.iter()
                .map(|v| significant(*v))
                .collect::<Vec<_>>()
                .join(", ")
        };
        s.push_str(&format!(
            "optimum in the {} of size {}: y = {} at coded ({}) (exact); interior point: y = {} at ({}), {} Newton steps\n",
            match a.region {
                RegionArg::Box => "box",
                RegionArg::Sphere => "sphere",
            },
            significant(*size),
            significant(e.value),
            fmt(&e.coded),
            significant(ip.value),
            fmt(&ip.coded),
            ip.iterations
        ));
    }
    Ok(s)
}

/// The plot of y over factors (i, j) on [−size, size]², the others at `base`: a shaded grid,
/// contour lines by marching squares at nine levels, and the optimum as a circle.
fn contour_figure(
    fit: &Regression,
    base: &[f64],
    (i, j): (usize, usize),
    (name_i, name_j): (&str, &str),
    size: f64,
    optimum: Option<&[f64]>,
) -> Figure<'static> {
    const N: usize = 60;
    #[allow(clippy::cast_precision_loss)]
    let coord = |k: usize| -size + 2.0 * size * k as f64 / N as f64;
    let axis: Vec<f64> = (0..=N).map(coord).collect();
    let mut x = base.to_vec();
    let z = axis
        .iter()
        .map(|&a| {
            axis.iter()
                .map(|&b| {
                    x[i] = a;
                    x[j] = b;
                    fit.value_at(&x)
                })
                .collect()
        })
        .collect();
    let mut panel = Panel::new(
        format!("fitted surface over {name_i} and {name_j}"),
        &format!("{name_i} (coded, ±{})", significant(size)),
        &format!("{name_j} (coded)"),
    )
    .with(Layer::Field {
        label: "fitted y".into(),
        grid: Grid {
            x: axis.clone(),
            y: axis,
            z,
        },
        contours: 9,
    });
    panel.x_range = Some((-size, size));
    panel.y_range = Some((-size, size));
    if let Some(o) = optimum {
        panel = panel.with(Layer::Marker {
            label: "optimum".into(),
            x: o[i],
            y: o[j],
        });
    }
    let mut figure = Figure::single(panel);
    figure.panel_height = 600.0;
    figure
}
