//! `raildyn hertz`: Hertz normal contact and Kalker's creep coefficients of a wheel–rail (or
//! wheel–roller) contact of two identical steels (`raildyn-contact`). All values SI.

use anyhow::{Result, anyhow, bail};
use clap::Args;
use raildyn::contact::hertz::{ContactRadii, hertz};
use raildyn::contact::kalker::creep_coefficients;
use raildyn::contact::{ElasticMaterial, combined};
use raildyn::io::format::significant;
use serde_json::json;

/// Options of `raildyn hertz`.
#[derive(Args)]
pub(crate) struct HertzArgs {
    /// Normal load N [N].
    #[arg(long, allow_negative_numbers = true, value_name = "N")]
    load: f64,
    /// Curvature sum A along the rolling direction [1/m] (gap h = A·x² + B·y²).
    #[arg(
        long,
        allow_negative_numbers = true,
        value_name = "A",
        conflicts_with = "wheel_radius"
    )]
    curvature_rolling: Option<f64>,
    /// Curvature sum B lateral [1/m].
    #[arg(
        long,
        allow_negative_numbers = true,
        value_name = "B",
        conflicts_with = "wheel_radius"
    )]
    curvature_lateral: Option<f64>,
    /// Wheel rolling radius [m] (instead of the curvature sums).
    #[arg(long, allow_negative_numbers = true, value_name = "M")]
    wheel_radius: Option<f64>,
    /// Wheel transverse radius [m]: negative when concave, `inf` for a cone (default inf).
    #[arg(long, allow_negative_numbers = true, value_name = "M", default_value_t = f64::INFINITY)]
    wheel_transverse_radius: f64,
    /// Rail crown radius [m] (default inf: flat head), with --wheel-radius.
    #[arg(long, allow_negative_numbers = true, value_name = "M", default_value_t = f64::INFINITY)]
    rail_crown_radius: f64,
    /// Roller radius [m] of a roller rig (default inf: track), with --wheel-radius.
    #[arg(long, allow_negative_numbers = true, value_name = "M", default_value_t = f64::INFINITY)]
    roller_radius: f64,
    /// Young's modulus E [Pa] of both bodies.
    #[arg(long, allow_negative_numbers = true, value_name = "E")]
    youngs: f64,
    /// Poisson's ratio ν [-] of both bodies.
    #[arg(long, allow_negative_numbers = true, value_name = "NU")]
    poisson: f64,
    /// Print JSON instead of text.
    #[arg(long)]
    json: bool,
}

/// Run `raildyn hertz`.
pub(crate) fn run(args: &HertzArgs) -> Result<String> {
    let steel = ElasticMaterial::new(args.youngs, args.poisson).map_err(|e| {
        let option = if matches!(e, raildyn::contact::ContactError::InvalidPoissonRatio(_)) {
            "--poisson"
        } else {
            "--youngs"
        };
        anyhow!("{option}: {e}")
    })?;
    let pair = combined(&steel, &steel)?;
    let (a, b) = match (
        args.curvature_rolling,
        args.curvature_lateral,
        args.wheel_radius,
    ) {
        (Some(a), Some(b), None) => (a, b),
        (None, None, Some(r)) => ContactRadii {
            wheel_rolling_radius: r,
            wheel_transverse_radius: args.wheel_transverse_radius,
            rail_crown_radius: args.rail_crown_radius,
            roller_radius: args.roller_radius,
        }
        .curvature_sums()
        .map_err(|e| anyhow!("radii: {e}"))?,
        _ => bail!(
            "give --curvature-rolling and --curvature-lateral, or --wheel-radius (with \
             --wheel-transverse-radius, --rail-crown-radius, --roller-radius)"
        ),
    };
    let patch = hertz(args.load, a, b, &pair).map_err(|e| {
        let option = match e {
            raildyn::contact::ContactError::InvalidHertzInput { name, .. }
                if name.starts_with("normal") =>
            {
                "--load"
            }
            _ => "curvature",
        };
        anyhow!("{option}: {e}")
    })?;
    let f = creep_coefficients(&patch, &pair).map_err(|e| anyhow!("creep coefficients: {e}"))?;
    if args.json {
        let out = json!({
            "a": patch.semi_axis_rolling(),
            "b": patch.semi_axis_lateral(),
            "max_pressure": patch.max_pressure(),
            "approach": patch.approach(),
            "f11": f.f11,
            "f22": f.f22,
            "f23": f.f23,
            "f33": f.f33,
        });
        return Ok(format!("{}\n", serde_json::to_string_pretty(&out)?));
    }
    let rows = [
        ("curvature sum A (rolling)", a, "1/m"),
        ("curvature sum B (lateral)", b, "1/m"),
        ("semi-axis a (rolling)", patch.semi_axis_rolling(), "m"),
        ("semi-axis b (lateral)", patch.semi_axis_lateral(), "m"),
        ("maximum pressure p0", patch.max_pressure(), "Pa"),
        ("approach", patch.approach(), "m"),
        ("Kalker C11", f.kalker.c11, "-"),
        ("Kalker C22", f.kalker.c22, "-"),
        ("Kalker C23", f.kalker.c23, "-"),
        ("Kalker C33", f.kalker.c33, "-"),
        ("f11", f.f11, "N"),
        ("f22", f.f22, "N"),
        ("f23", f.f23, "N·m"),
        ("f33", f.f33, "N·m²"),
    ];
    let mut text = String::new();
    for (name, value, unit) in rows {
        text += &format!("{name:<28} {:>14}  {unit}\n", significant(value));
    }
    Ok(text)
}
