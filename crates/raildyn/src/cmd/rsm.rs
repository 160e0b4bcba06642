//! `raildyn rsm fit`: a response surface fitted to CSV data, with its significance tests,
//! optional stepwise selection and the optimum in the design region (`raildyn-doe-rsm`, freight
//! derailment paper §4.3–5, eq. 8–11, Tables 5–9).

use anyhow::{Context, Result, anyhow};
use clap::{Args, Subcommand, ValueEnum};
use raildyn::doe_rsm::{
    Action, DataTable, Model, ModelSpec, QuadraticSurface, Region, Regression, Sense, Step,
    StepwiseOptions, stepwise,
};
use raildyn::format::significant;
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
    let text = std::fs::read_to_string(&a.data)
        .with_context(|| format!("--data: cannot read {}", a.data.display()))?;
    let table =
        DataTable::from_csv_str(&text).with_context(|| format!("--data {}", a.data.display()))?;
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
        let svg = contour_svg(
            &fit,
            &base,
            (i, j),
            (&pair[0], &pair[1]),
            size,
            optimum.as_ref().map(|o| &o.0.coded[..]),
        );
        std::fs::write(path, svg)
            .with_context(|| format!("--plot: cannot write {}", path.display()))?;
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

/// An SVG of y over factors (i, j) on [−size, size]²: a shaded grid, contour lines by marching
/// squares at ten levels, and the optimum as a dot.
fn contour_svg(
    fit: &Regression,
    base: &[f64],
    (i, j): (usize, usize),
    (name_i, name_j): (&str, &str),
    size: f64,
    optimum: Option<&[f64]>,
) -> String {
    const N: usize = 60;
    const W: f64 = 480.0;
    const M: f64 = 50.0;
    let coord = |k: usize| -size + 2.0 * size * k as f64 / N as f64;
    let mut z = vec![vec![0.0; N + 1]; N + 1];
    let mut x = base.to_vec();
    for (a, row) in z.iter_mut().enumerate() {
        for (b, v) in row.iter_mut().enumerate() {
            x[i] = coord(a);
            x[j] = coord(b);
            *v = fit.value_at(&x);
        }
    }
    let (lo, hi) = z
        .iter()
        .flatten()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| {
            (l.min(v), h.max(v))
        });
    let px = |a: f64| M + (a + size) / (2.0 * size) * W;
    let py = |b: f64| M + W - (b + size) / (2.0 * size) * W;
    let mut s = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{}\" height=\"{}\" font-family=\"sans-serif\" font-size=\"12\">\n",
        W + 2.0 * M,
        W + 2.0 * M
    );
    let cell = W / N as f64;
    for a in 0..N {
        for b in 0..N {
            let v = 0.25 * (z[a][b] + z[a + 1][b] + z[a][b + 1] + z[a + 1][b + 1]);
            let t = if hi > lo { (v - lo) / (hi - lo) } else { 0.5 };
            let (r, g, bl) = (
                (40.0 + 215.0 * t) as u8,
                (80.0 + 100.0 * (1.0 - (2.0 * t - 1.0).abs())) as u8,
                (255.0 - 215.0 * t) as u8,
            );
            s.push_str(&format!(
                "<rect x=\"{:.2}\" y=\"{:.2}\" width=\"{:.2}\" height=\"{:.2}\" fill=\"rgb({r},{g},{bl})\"/>\n",
                px(coord(a)),
                py(coord(b + 1)),
                cell + 0.3,
                cell + 0.3
            ));
        }
    }
    // Marching squares: each cell edge crossing of a level, joined in pairs.
    for l in 1..10 {
        let level = lo + (hi - lo) * l as f64 / 10.0;
        let mut d = String::new();
        for a in 0..N {
            for b in 0..N {
                let corners = [
                    (coord(a), coord(b), z[a][b]),
                    (coord(a + 1), coord(b), z[a + 1][b]),
                    (coord(a + 1), coord(b + 1), z[a + 1][b + 1]),
                    (coord(a), coord(b + 1), z[a][b + 1]),
                ];
                let mut cross = Vec::new();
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
                        d.push_str(&format!(
                            "M{:.2} {:.2}L{:.2} {:.2}",
                            px(p.0),
                            py(p.1),
                            px(q.0),
                            py(q.1)
                        ));
                    }
                }
            }
        }
        if !d.is_empty() {
            s.push_str(&format!(
                "<path d=\"{d}\" stroke=\"black\" stroke-width=\"0.8\" fill=\"none\"><title>{}</title></path>\n",
                significant(level)
            ));
        }
    }
    if let Some(o) = optimum {
        s.push_str(&format!(
            "<circle cx=\"{:.2}\" cy=\"{:.2}\" r=\"6\" fill=\"white\" stroke=\"black\" stroke-width=\"2\"><title>optimum</title></circle>\n",
            px(o[i]),
            py(o[j])
        ));
    }
    s.push_str(&format!(
        "<rect x=\"{M}\" y=\"{M}\" width=\"{W}\" height=\"{W}\" fill=\"none\" stroke=\"black\"/>\n\
         <text x=\"{}\" y=\"{}\" text-anchor=\"middle\">{name_i} (coded, ±{})</text>\n\
         <text x=\"14\" y=\"{}\" transform=\"rotate(-90 14 {})\" text-anchor=\"middle\">{name_j} (coded)</text>\n\
         <text x=\"{}\" y=\"30\" text-anchor=\"middle\">fitted surface: {} … {}</text>\n</svg>\n",
        M + W / 2.0,
        W + M + 35.0,
        significant(size),
        M + W / 2.0,
        M + W / 2.0,
        M + W / 2.0,
        significant(lo),
        significant(hi)
    ));
    s
}
