//! `raildyn bifurcation`: the describing-function bifurcation diagram of a vehicle file — λe(ŷ)
//! from wheel and rail profiles or a Δr(y) table (`raildyn-contact`, harmonic linearisation; the
//! profile options are those of `raildyn conicity`), then the linear critical speed at each
//! amplitude (`raildyn-vehicle`). Composition only: the physics is in the two crates.

use super::conicity::DeltaRArgs;
use crate::plot::{Colour, Figure, Layer, Panel, Stroke, Style};
use anyhow::{Result, anyhow};
use clap::Args;
use raildyn::contact::conicity::{ConicityMethod, conicity_curve};
use raildyn::io::format::significant;
use raildyn::vehicle::{SearchOptions, bifurcation};
use serde_json::json;
use std::fmt::Write as _;
use std::path::PathBuf;

/// Options of `raildyn bifurcation`.
#[derive(Args)]
pub(crate) struct BifurcationArgs {
    /// Vehicle file (TOML, SI; keys in fixtures/vehicles/README.md).
    #[arg(long, value_name = "FILE")]
    vehicle: PathBuf,
    /// Override a parameter, `section.key=value` in SI (repeatable).
    #[arg(long = "set", value_name = "SECTION.KEY=VALUE")]
    set: Vec<String>,
    /// Profiles (as in `raildyn conicity`) or a Δr table.
    #[command(flatten)]
    source: DeltaRArgs,
    /// Amplitudes ŷ in mm: FROM:TO:STEP or a comma list.
    #[arg(long, value_name = "FROM:TO:STEP", default_value = "0.5:10:0.5")]
    amplitudes_mm: String,
    /// Highest speed of each critical-speed search [m/s].
    #[arg(long, default_value_t = 100.0)]
    max_speed: f64,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
    /// Draw the limit-cycle amplitude against speed (SVG).
    #[arg(long, value_name = "FILE.svg")]
    plot: Option<PathBuf>,
}

/// Run `raildyn bifurcation`.
pub(crate) fn run(args: &BifurcationArgs) -> Result<String> {
    let vehicle = super::stability::load_vehicle(&args.vehicle, &args.set)?;
    let amplitudes = super::conicity::amplitudes(&args.amplitudes_mm)?;
    let largest = amplitudes.iter().copied().fold(0.0, f64::max);
    let table = args.source.table(largest)?;
    let curve = conicity_curve(&table, &amplitudes, ConicityMethod::Harmonic)
        .map_err(|e| anyhow!("--amplitudes-mm: {e}"))?;
    let pairs: Vec<(f64, f64)> = curve
        .points
        .iter()
        .map(|p| (p.amplitude, p.tan_gamma_e))
        .collect();
    if !(args.max_speed.is_finite() && args.max_speed > 0.1) {
        return Err(anyhow!(
            "--max-speed must be finite and > 0.1 m/s, got {}",
            args.max_speed
        ));
    }
    let options = SearchOptions {
        to: args.max_speed,
        ..SearchOptions::default()
    };
    let diagram = bifurcation(&vehicle, &pairs, &options)?;
    if let Some(path) = &args.plot {
        let points: Vec<(f64, f64)> = diagram
            .points
            .iter()
            .filter_map(|p| p.critical_speed.map(|v| (v, p.amplitude * 1e3)))
            .collect();
        let mut panel = Panel::new(
            format!(
                "{}: limit-cycle amplitude (describing function)",
                vehicle.name
            ),
            "V [m/s]",
            "amplitude ŷ [mm]",
        )
        .line("limit cycles V*(ŷ)", points, Style::series(0));
        if let Some((v, _)) = diagram.lowest_limit_cycle {
            panel = panel.with(Layer::Vertical {
                label: format!("lowest limit cycle {} m/s", significant(v)),
                x: v,
                style: Style::new(Colour::Limit, Stroke::Dashed),
            });
        }
        Figure::single(panel).write(path, "--plot")?;
    }
    if args.json {
        let mut out = json!({
            "vehicle": vehicle.name,
            "method": "harmonic",
            "branches": diagram.points.iter().map(|p| json!({
                "amplitude_mm": p.amplitude * 1e3,
                "conicity": p.conicity,
                "critical_speed": p.critical_speed,
                "omega": p.omega,
                "stable": p.stable,
            })).collect::<Vec<_>>(),
            "lowest_limit_cycle": diagram.lowest_limit_cycle.map(|(v, a)| json!({
                "speed": v,
                "amplitude_mm": a * 1e3,
            })),
            "flange_contact_mm": curve.flange_contact_amplitude.map(|a| a * 1e3),
        });
        if !args.source.is_table() {
            out["roll"] = json!(args.source.roll());
        }
        return Ok(format!("{}\n", serde_json::to_string_pretty(&out)?));
    }
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{}: describing-function bifurcation (λe by harmonic linearisation)",
        vehicle.name
    );
    let _ = writeln!(
        out,
        "\n{:>8}  {:>10}  {:>10}  {:>10}  branch",
        "ŷ [mm]", "λe [-]", "V* [m/s]", "ω [rad/s]"
    );
    for p in &diagram.points {
        let _ = writeln!(
            out,
            "{:>8}  {:>10}  {:>10}  {:>10}  {}",
            significant(p.amplitude * 1e3),
            significant(p.conicity),
            p.critical_speed
                .map_or_else(|| "stable".into(), significant),
            p.omega.map_or_else(|| "—".into(), significant),
            match p.stable {
                Some(true) => "stable",
                Some(false) => "unstable",
                None => "—",
            }
        );
    }
    match diagram.lowest_limit_cycle {
        Some((v, a)) => {
            let _ = writeln!(
                out,
                "\nlowest speed with a limit cycle: {} m/s at ŷ = {} mm",
                significant(v),
                significant(a * 1e3)
            );
        }
        None => {
            let _ = writeln!(
                out,
                "\nno limit cycle below {} m/s",
                significant(args.max_speed)
            );
        }
    }
    if let Some(f) = curve.flange_contact_amplitude {
        let _ = writeln!(out, "flange contact from ŷ = {} mm", significant(f * 1e3));
    }
    Ok(out)
}
