//! `raildyn doe ccd|factorial|box-behnken|lhs`: designs of experiments in coded and natural units
//! (`raildyn-doe-rsm`, freight derailment paper §4.2, eq. 4–7, Tables 3–4).

use anyhow::{Context, Result, anyhow, bail};
use clap::{Args, Subcommand, ValueEnum};
use raildyn::doe_rsm::{Alpha, Design, FactorCoding, Placement, RunKind};
use raildyn::io::format::significant;
use serde_json::{Map, Value, json};

/// Options of `raildyn doe`.
#[derive(Args)]
pub(crate) struct DoeArgs {
    #[command(subcommand)]
    design: DesignCommand,
}

#[derive(Subcommand)]
enum DesignCommand {
    /// Central composite design: 2^k factorial (Yates order), 2k axial runs, centre runs (eq. 7).
    Ccd(CcdArgs),
    /// 2^k full factorial in standard (Yates) order, factor 1 fastest.
    Factorial(Common),
    /// Box–Behnken design (k = 3…7), pairwise construction.
    BoxBehnken(Common),
    /// Latin hypercube on [−1, 1]^k, seeded.
    Lhs(LhsArgs),
}

#[derive(Args)]
struct CcdArgs {
    /// Axial distance: rotatable, orthogonal, face-centred, spherical, or a number.
    #[arg(long, default_value = "rotatable", value_name = "ALPHA")]
    alpha: String,
    /// Circumscribed (axial runs at ±α) or inscribed (axial runs at ±1).
    #[arg(long, value_enum, default_value = "circumscribed")]
    placement: PlacementArg,
    #[command(flatten)]
    common: Common,
}

#[derive(Args)]
struct LhsArgs {
    /// Number of runs.
    #[arg(long, value_name = "N")]
    runs: usize,
    #[command(flatten)]
    common: Common,
}

#[derive(Clone, Copy, ValueEnum)]
enum PlacementArg {
    Circumscribed,
    Inscribed,
}

#[derive(Clone, Copy, ValueEnum, PartialEq, Eq)]
enum RangeAt {
    /// The range ends map to the design's extreme coded level (±α for a CCD; Table 3).
    Extreme,
    /// The range ends map to ±1.
    Unit,
}

#[derive(Args)]
struct Common {
    /// Number of continuous factors k (2…10).
    #[arg(long, value_name = "K")]
    factors: usize,
    /// Centre runs, placed last (default 1 for ccd and box-behnken, 0 otherwise).
    #[arg(long, value_name = "N")]
    center_points: Option<usize>,
    /// A factor's name and natural range, in the order of the design's columns (repeat k times).
    #[arg(
        long = "factor",
        value_name = "NAME=LOW:HIGH",
        allow_hyphen_values = true
    )]
    factor: Vec<String>,
    /// Which coded level the natural ranges map to.
    #[arg(long, value_enum, default_value = "extreme")]
    range_at: RangeAt,
    /// A categorical factor: the design is replicated for each level (Table 4).
    #[arg(long, value_name = "NAME=a,b,c")]
    levels: Option<String>,
    /// Randomise the run order (needs --seed).
    #[arg(long, requires = "seed")]
    randomize: bool,
    /// Seed of the run-order randomisation and of the Latin hypercube.
    #[arg(long, value_name = "N")]
    seed: Option<u64>,
    /// Print JSON.
    #[arg(long, conflicts_with = "csv")]
    json: bool,
    /// Print CSV.
    #[arg(long)]
    csv: bool,
}

/// A `NAME=LOW:HIGH` option, checked.
fn parse_factor(text: &str) -> Result<(String, f64, f64)> {
    let (name, range) = text
        .split_once('=')
        .ok_or_else(|| anyhow!("--factor: expected NAME=LOW:HIGH, got '{text}'"))?;
    let (low, high) = range
        .split_once(':')
        .ok_or_else(|| anyhow!("--factor {name}: expected LOW:HIGH, got '{range}'"))?;
    let num = |s: &str| -> Result<f64> {
        s.trim()
            .parse()
            .map_err(|_| anyhow!("--factor {name}: '{s}' is not a number"))
    };
    Ok((name.trim().to_owned(), num(low)?, num(high)?))
}

fn kind_name(kind: RunKind) -> &'static str {
    match kind {
        RunKind::Factorial => "factorial",
        RunKind::Axial => "axial",
        RunKind::Centre => "centre",
        RunKind::Sample => "sample",
    }
}

pub(crate) fn run(args: &DoeArgs) -> Result<String> {
    let (name, design, common) = match &args.design {
        DesignCommand::Ccd(a) => {
            let alpha = match a.alpha.as_str() {
                "rotatable" => Alpha::Rotatable,
                "orthogonal" => Alpha::Orthogonal,
                "face-centred" | "face-centered" => Alpha::FaceCentred,
                "spherical" => Alpha::Spherical,
                other => Alpha::Value(other.parse().map_err(|_| {
                    anyhow!(
                        "--alpha: expected rotatable, orthogonal, face-centred, spherical or a number, got '{other}'"
                    )
                })?),
            };
            let placement = match a.placement {
                PlacementArg::Circumscribed => Placement::Circumscribed,
                PlacementArg::Inscribed => Placement::Inscribed,
            };
            let n0 = a.common.center_points.unwrap_or(1);
            let d = Design::central_composite(a.common.factors, alpha, placement, n0)
                .context("--factors/--alpha")?;
            ("ccd", d, &a.common)
        }
        DesignCommand::Factorial(c) => (
            "factorial",
            Design::full_factorial(c.factors, c.center_points.unwrap_or(0)).context("--factors")?,
            c,
        ),
        DesignCommand::BoxBehnken(c) => (
            "box-behnken",
            Design::box_behnken(c.factors, c.center_points.unwrap_or(1)).context("--factors")?,
            c,
        ),
        DesignCommand::Lhs(a) => (
            "lhs",
            Design::latin_hypercube(a.common.factors, a.runs, a.common.seed.unwrap_or(0))
                .context("--factors/--runs")?,
            &a.common,
        ),
    };
    let k = design.factors();
    let parsed = common
        .factor
        .iter()
        .map(|f| parse_factor(f))
        .collect::<Result<Vec<_>>>()?;
    if !parsed.is_empty() && parsed.len() != k {
        bail!("--factor: give one per factor ({k}), got {}", parsed.len());
    }
    let names: Vec<String> = if parsed.is_empty() {
        (1..=k).map(|j| format!("x{j}")).collect()
    } else {
        parsed.iter().map(|p| p.0.clone()).collect()
    };
    for (i, n) in names.iter().enumerate() {
        if n.is_empty() {
            bail!("--factor: empty factor name");
        }
        if names[..i].contains(n) {
            bail!("--factor: duplicate factor name '{n}'");
        }
    }
    let extreme = match common.range_at {
        RangeAt::Extreme => design.extreme(),
        RangeAt::Unit => 1.0,
    };
    let codings = parsed
        .iter()
        .map(|(n, lo, hi)| {
            FactorCoding::new(*lo, *hi, extreme).with_context(|| format!("--factor {n}"))
        })
        .collect::<Result<Vec<_>>>()?;
    let mut design = design;
    let mut level_name = None;
    if let Some(spec) = &common.levels {
        let (lname, list) = spec
            .split_once('=')
            .ok_or_else(|| anyhow!("--levels: expected NAME=a,b,c, got '{spec}'"))?;
        let levels: Vec<&str> = list.split(',').map(str::trim).collect();
        design = design
            .replicate_over(&levels)
            .with_context(|| format!("--levels {lname}"))?;
        level_name = Some(lname.trim().to_owned());
    }
    if common.randomize {
        design = design.randomized(common.seed.unwrap_or(0));
    }
    let natural: Option<Vec<Vec<f64>>> = if codings.is_empty() {
        None
    } else {
        Some(design.natural(&codings).context("natural values")?)
    };
    if common.json {
        let runs: Vec<Value> = design
            .runs()
            .iter()
            .enumerate()
            .map(|(i, r)| {
                let nat = natural.as_ref().map(|n| {
                    let mut m = Map::new();
                    for (name, v) in names.iter().zip(&n[i]) {
                        m.insert(name.clone(), json!(v));
                    }
                    Value::Object(m)
                });
                json!({
                    "id": r.id,
                    "standard_order": r.standard_order,
                    "kind": kind_name(r.kind),
                    "coded": r.coded,
                    "natural": nat,
                    "level": r.level,
                })
            })
            .collect();
        let out = json!({
            "design": name,
            "factors": names,
            "categorical": level_name,
            "alpha": design.alpha(),
            "runs": runs,
        });
        return Ok(format!("{}\n", serde_json::to_string_pretty(&out)?));
    }
    let mut header = vec!["id".to_owned(), "standard_order".into(), "kind".into()];
    if let Some(l) = &level_name {
        header.push(l.clone());
    }
    header.extend(names.iter().cloned());
    if natural.is_some() {
        header.extend(names.iter().map(|n| format!("{n}_natural")));
    }
    let rows: Vec<Vec<String>> = design
        .runs()
        .iter()
        .enumerate()
        .map(|(i, r)| {
            let mut row = vec![
                r.id.to_string(),
                r.standard_order.to_string(),
                kind_name(r.kind).to_owned(),
            ];
            if level_name.is_some() {
                row.push(r.level.clone().unwrap_or_default());
            }
            let fmt = |v: f64| {
                if common.csv {
                    format!("{v:?}")
                } else {
                    significant(v)
                }
            };
            row.extend(r.coded.iter().map(|&v| fmt(v)));
            if let Some(n) = &natural {
                row.extend(n[i].iter().map(|&v| fmt(v)));
            }
            row
        })
        .collect();
    if common.csv {
        let mut s = header.join(",");
        s.push('\n');
        for r in rows {
            s.push_str(&r.join(","));
            s.push('\n');
        }
        return Ok(s);
    }
    let mut s = format!("design {name}: k = {k}, {} runs", design.runs().len());
    if let Some(a) = design.alpha() {
        s.push_str(&format!(", α = {}", significant(a)));
    }
    s.push_str("\n\n");
    let widths: Vec<usize> = (0..header.len())
        .map(|c| {
            rows.iter()
                .map(|r| r[c].chars().count())
                .chain([header[c].chars().count()])
                .max()
                .unwrap_or(0)
        })
        .collect();
    let line = |cells: &[String]| -> String {
        cells
            .iter()
            .zip(&widths)
            .map(|(c, w)| format!("{c:>w$}"))
            .collect::<Vec<_>>()
            .join("  ")
    };
    s.push_str(&line(&header));
    s.push('\n');
    for r in &rows {
        s.push_str(&line(r));
        s.push('\n');
    }
    Ok(s)
}
