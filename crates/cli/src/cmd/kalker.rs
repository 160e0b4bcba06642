//! `raildyn kalker`: Kalker's linear creep coefficients C11, C22, C23, C33 from his table
//! (`raildyn-contact`).

use anyhow::{Result, anyhow};
use clap::Args;
use raildyn::contact::ContactError;
use raildyn::contact::kalker::kalker_coefficients;
use raildyn::io::format::significant;
use serde_json::json;

/// Options of `raildyn kalker`.
#[derive(Args)]
pub(crate) struct KalkerArgs {
    /// Axis ratio g = a/b [-] of the contact ellipse (a along rolling), in [0.1, 10].
    #[arg(long, allow_negative_numbers = true, value_name = "G")]
    axis_ratio: f64,
    /// Poisson's ratio ν [-], in [0, 0.5).
    #[arg(long, allow_negative_numbers = true, value_name = "NU")]
    poisson: f64,
    /// Print JSON instead of text.
    #[arg(long)]
    json: bool,
}

/// Run `raildyn kalker`.
pub(crate) fn run(args: &KalkerArgs) -> Result<String> {
    let c = kalker_coefficients(args.axis_ratio, args.poisson).map_err(|e| {
        let option = if matches!(e, ContactError::InvalidPoissonRatio(_)) {
            "--poisson"
        } else {
            "--axis-ratio"
        };
        anyhow!("{option}: {e}")
    })?;
    if args.json {
        let out = json!({"c11": c.c11, "c22": c.c22, "c23": c.c23, "c33": c.c33});
        return Ok(format!("{}\n", serde_json::to_string_pretty(&out)?));
    }
    Ok(format!(
        "a/b = {}, ν = {}\nC11 {}\nC22 {}\nC23 {}\nC33 {}\n",
        significant(args.axis_ratio),
        significant(args.poisson),
        significant(c.c11),
        significant(c.c22),
        significant(c.c23),
        significant(c.c33)
    ))
}
