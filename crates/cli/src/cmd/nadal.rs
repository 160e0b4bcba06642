//! `raildyn nadal`: Nadal's flange-climb limit (Y/Q)lim (`raildyn-contact`); the flange angle is
//! given in degrees (converted here, once) or taken from a wheel profile.

use anyhow::{Context, Result, anyhow, bail};
use clap::Args;
use raildyn::contact::nadal_limit;
use raildyn::contact::profile::{Profile, WheelProfile, s1002_wheel};
use raildyn::io::format::significant;
use serde_json::json;
use std::path::PathBuf;

/// Options of `raildyn nadal`.
#[derive(Args)]
pub(crate) struct NadalArgs {
    /// Flange angle δ [degrees], in (0, 90).
    #[arg(
        long,
        allow_negative_numbers = true,
        value_name = "DEG",
        conflicts_with = "wheel"
    )]
    flange_angle_deg: Option<f64>,
    /// Take δ from a wheel profile: `s1002` or a two-column file in mm.
    #[arg(long, value_name = "FILE|s1002")]
    wheel: Option<String>,
    /// Wheel–rail friction coefficient μ [-], ≥ 0.
    #[arg(long, allow_negative_numbers = true, value_name = "MU")]
    friction: f64,
    /// Print JSON instead of text.
    #[arg(long)]
    json: bool,
}

/// Run `raildyn nadal`.
pub(crate) fn run(args: &NadalArgs) -> Result<String> {
    let delta = match (args.flange_angle_deg, &args.wheel) {
        (Some(deg), None) => deg.to_radians(),
        (None, Some(w)) if w.eq_ignore_ascii_case("s1002") => s1002_wheel()?.flange_angle(),
        (None, Some(w)) => {
            let path = PathBuf::from(w);
            let text = std::fs::read_to_string(&path)
                .with_context(|| format!("--wheel: cannot read {}", path.display()))?;
            let profile = Profile::from_mm_text(&text).map_err(|e| anyhow!("--wheel {w}: {e}"))?;
            WheelProfile::new(profile)
                .map_err(|e| anyhow!("--wheel {w}: {e}"))?
                .flange_angle()
        }
        _ => bail!("give --flange-angle-deg or --wheel"),
    };
    let limit = nadal_limit(delta, args.friction).map_err(|e| {
        let option = if matches!(e, raildyn::contact::ContactError::InvalidFriction(_)) {
            "--friction".to_owned()
        } else {
            format!(
                "--flange-angle-deg ({} degrees)",
                significant(delta.to_degrees())
            )
        };
        anyhow!("{option}: {e}")
    })?;
    if args.json {
        let out = json!({ "limit": limit });
        return Ok(format!("{}\n", serde_json::to_string_pretty(&out)?));
    }
    Ok(format!(
        "Nadal (Y/Q)lim = {} for flange angle {}° and μ = {}\n",
        significant(limit),
        significant(delta.to_degrees()),
        significant(args.friction)
    ))
}
