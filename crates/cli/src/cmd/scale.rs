//! `raildyn scale`: similarity factors of a scaled roller rig and scaling of parameter files
//! (`raildyn-scaling`, DLR paper §0.2).
//!
//! With `--params`, each parameter prints its quantity: the named key (`stiffness`), or for a
//! parameter given by `dimension = [mass, length, time]` (controller gains) the dimension
//! (`M L T⁻²`) and its SI base unit. In `--json` each entry keeps `name`, `quantity` (null when
//! given by dimension), `value`, `scaled`, and adds `dimension` (`[mass, length, time]`).

use anyhow::{Context, Result, anyhow};
use clap::{Args, ValueEnum};
use raildyn::io::format::significant;
use raildyn::scaling::{
    Direction, Factor, ParameterSet, ScaledParameter, ScalingError, SimilarityFactors,
};
use serde_json::json;
use std::path::PathBuf;

/// Options of `raildyn scale`.
#[derive(Args)]
pub(crate) struct ScaleArgs {
    /// Length factor φ_l = l_full / l_model (5 for a 1/5 rig).
    #[arg(long, allow_negative_numbers = true, value_name = "PHI")]
    length_factor: f64,
    /// Density factor φ_ρ = ρ_full / ρ_model: selects the DLR/Jaschinski strategy (φ_v = √φ_l).
    #[arg(long, allow_negative_numbers = true, value_name = "PHI", conflicts_with_all = ["time_factor", "mass_factor"])]
    density_factor: Option<f64>,
    /// Time factor φ_t: with --mass-factor, selects a user-defined strategy.
    #[arg(
        long,
        allow_negative_numbers = true,
        value_name = "PHI",
        requires = "mass_factor"
    )]
    time_factor: Option<f64>,
    /// Mass factor φ_m: with --time-factor, selects a user-defined strategy.
    #[arg(
        long,
        allow_negative_numbers = true,
        value_name = "PHI",
        requires = "time_factor"
    )]
    mass_factor: Option<f64>,
    /// Young's-modulus factor φ_E (default 1, same material); ≠ 1 makes the strategy user-defined.
    #[arg(long, allow_negative_numbers = true, value_name = "PHI")]
    modulus_factor: Option<f64>,
    /// A TOML parameter file ([[parameter]] name, quantity key or dimension = [mass, length,
    /// time], value in SI) to scale.
    #[arg(long, value_name = "FILE", requires = "to")]
    params: Option<PathBuf>,
    /// Direction for --params: full size → model, or model → full size.
    #[arg(long, value_enum, requires = "params")]
    to: Option<Target>,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
}

#[derive(Clone, Copy, ValueEnum)]
enum Target {
    /// Full size → model: q_model = q_full / φ.
    Model,
    /// Model → full size: q_full = q_model · φ.
    Full,
}

/// The option a factor comes from, for error messages.
const fn option_of(factor: Factor) -> &'static str {
    match factor {
        Factor::Length => "--length-factor",
        Factor::Density => "--density-factor",
        Factor::Time => "--time-factor",
        Factor::Mass => "--mass-factor",
        Factor::Modulus => "--modulus-factor",
        _ => "a factor option",
    }
}

fn with_option(e: ScalingError) -> anyhow::Error {
    match e {
        ScalingError::InvalidFactor { factor, .. } => anyhow!("{}: {e}", option_of(factor)),
        other => anyhow!(other),
    }
}

fn factors(args: &ScaleArgs) -> Result<SimilarityFactors> {
    let f = match (args.density_factor, args.time_factor, args.mass_factor) {
        (Some(density), None, None) => SimilarityFactors::dlr(args.length_factor, density)
            .map_err(|e| match e {
                // φ_m = φ_ρ·φ_l³ is derived here: its overflow comes from both options.
                ScalingError::InvalidFactor {
                    factor: Factor::Mass,
                    ..
                } => anyhow!("--length-factor and --density-factor: {e} (φ_m = φ_ρ·φ_l³)"),
                other => with_option(other),
            })?,
        (None, Some(time), Some(mass)) => {
            SimilarityFactors::user_defined(args.length_factor, time, mass).map_err(with_option)?
        }
        _ => {
            return Err(anyhow!(
                "give --density-factor (DLR/Jaschinski strategy) or both --time-factor and \
                 --mass-factor (user-defined strategy)"
            ));
        }
    };
    match args.modulus_factor {
        Some(e) => f.with_modulus_factor(e).map_err(with_option),
        None => Ok(f),
    }
}

/// Run `raildyn scale`: the text or JSON to print.
pub(crate) fn run(args: &ScaleArgs) -> Result<String> {
    let f = factors(args)?;
    let scaled = match (&args.params, args.to) {
        (Some(path), Some(to)) => {
            let text = std::fs::read_to_string(path)
                .with_context(|| format!("--params: cannot read {}", path.display()))?;
            let set = ParameterSet::from_toml_str(&text)
                .map_err(|e| anyhow!("--params {}: {e}", path.display()))?;
            let direction = match to {
                Target::Model => Direction::ToModel,
                Target::Full => Direction::ToFull,
            };
            Some((direction, set.scale(&f, direction)))
        }
        _ => None,
    };
    if args.json {
        let mut out = json!({
            "strategy": f.strategy().id(),
            "length_factor": f.length(),
            "density_factor": f.density(),
            "time_factor": f.time(),
            "mass_factor": f.mass(),
            "modulus_factor": f.modulus(),
            "factors": f.table(),
            "similarity": f.similarity(),
        });
        if let Some((direction, parameters)) = &scaled {
            out["direction"] = json!(direction);
            out["parameters"] = json!(parameters);
        }
        return Ok(format!("{}\n", serde_json::to_string_pretty(&out)?));
    }
    Ok(text_report(&f, scaled.as_ref()))
}

fn text_report(
    f: &SimilarityFactors,
    scaled: Option<&(Direction, Vec<ScaledParameter>)>,
) -> String {
    use std::fmt::Write as _;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "strategy {}: φ_l = {}, φ_ρ = {}, φ_t = {}, φ_m = {}, φ_E = {}",
        f.strategy(),
        significant(f.length()),
        significant(f.density()),
        significant(f.time()),
        significant(f.mass()),
        significant(f.modulus())
    );
    let _ = writeln!(out, "\n{:<22}  {:>12}", "quantity", "φ = full/model");
    for (key, value) in f.table().rows() {
        let _ = writeln!(out, "{key:<22}  {:>12}", significant(value));
    }
    let d = f.similarity();
    let _ = writeln!(out, "\nsimilarity defect (1 = similar)");
    let _ = writeln!(
        out,
        "  contact ellipse φ_e/φ_l          {:>10}",
        significant(d.contact_ellipse_ratio)
    );
    let _ = writeln!(
        out,
        "  creep coefficients φ_G·φ_e²/φ_T  {:>10}",
        significant(d.creep_coefficient_ratio)
    );
    let _ = writeln!(
        out,
        "  Froude number φ_v²/φ_l           {:>10}",
        significant(d.froude_factor)
    );
    let _ = writeln!(
        out,
        "  perfect density φ_ρ = φ_E/φ_l    {:>10}   ({})",
        significant(d.perfect_density_factor),
        if d.exact {
            "exact similarity"
        } else {
            "compromise"
        }
    );
    if let Some((direction, parameters)) = scaled {
        let header = match direction {
            Direction::ToModel => ("full size", "model"),
            Direction::ToFull => ("model", "full size"),
        };
        let name_width = parameters
            .iter()
            .map(|p| p.name.chars().count())
            .chain([9])
            .max()
            .unwrap_or(9);
        let _ = writeln!(
            out,
            "\n{:<name_width$}  {:<22}  {:<10}  {:>12}  {:>12}",
            "parameter", "quantity", "unit", header.0, header.1
        );
        for p in parameters {
            let _ = writeln!(
                out,
                "{:<name_width$}  {:<22}  {:<10}  {:>12}  {:>12}",
                p.name,
                // The named key, or the dimension (`M L T⁻²`) of a dimension-given parameter.
                p.quantity.to_string(),
                p.quantity.unit(),
                significant(p.value),
                significant(p.scaled)
            );
        }
    }
    out
}
