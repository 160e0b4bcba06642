//! `raildyn calibrate`: which values of a vehicle file's free parameters give a measured critical
//! speed and hunting frequency (`raildyn-vehicle`'s bounded least squares, issue 17).

use crate::cmd::stability::load_vehicle_file;
use anyhow::{Result, anyhow};
use clap::Args;
use raildyn::io::format::significant;
use raildyn::vehicle::VehicleError;
use raildyn::vehicle::calibrate::{
    self, Bound, Calibration, CalibrationOptions, CalibrationProblem, Targets,
};
use raildyn::vehicle::file;
use serde_json::{Map, Value, json};
use std::fmt::Write as _;
use std::path::PathBuf;

/// Options of `raildyn calibrate`.
#[derive(Args)]
pub(crate) struct CalibrateArgs {
    /// Vehicle file (TOML, SI; keys in fixtures/vehicles/README.md).
    #[arg(long, value_name = "FILE")]
    vehicle: PathBuf,
    /// Override a parameter, `section.key=value` in SI (repeatable); a free parameter's override
    /// is its start value.
    #[arg(long = "set", value_name = "SECTION.KEY=VALUE")]
    set: Vec<String>,
    /// Target critical speed V [m/s] (the measured onset of hunting).
    #[arg(long, allow_negative_numbers = true, value_name = "V")]
    target_critical_speed: f64,
    /// Target hunting frequency F [Hz].
    #[arg(long, allow_negative_numbers = true, value_name = "F")]
    target_frequency_hz: f64,
    /// Free parameters, `section.key[,section.key…]` (repeatable); `a.b+c.d` ties keys to one value.
    #[arg(
        long,
        value_name = "SECTION.KEY,…",
        value_delimiter = ',',
        required = true
    )]
    free: Vec<String>,
    /// Bounds of a free parameter, `section.key=LO:HI` in SI (repeatable; default 0:inf for keys
    /// that must be ≥ 0, -inf:inf otherwise).
    #[arg(long, value_name = "SECTION.KEY=LO:HI", allow_hyphen_values = true)]
    bounds: Vec<String>,
    /// Speed range of each critical-speed search, FROM:TO in m/s (default V/100:5·V).
    #[arg(long, value_name = "FROM:TO")]
    speeds: Option<String>,
    /// Print JSON instead of a report.
    #[arg(long)]
    json: bool,
}

fn parse_range(text: &str) -> Result<(f64, f64)> {
    let bad = || anyhow!("--speeds '{text}' must be FROM:TO in m/s, e.g. 0.5:50");
    let (a, b) = text.split_once(':').ok_or_else(bad)?;
    Ok((
        a.trim().parse().map_err(|_| bad())?,
        b.trim().parse().map_err(|_| bad())?,
    ))
}

/// Run `raildyn calibrate`.
pub(crate) fn run(args: &CalibrateArgs) -> Result<String> {
    // The file as given must load (errors name --vehicle or --set and the key).
    let vehicle = load_vehicle_file(&args.vehicle, &args.set)?;
    let params = file::parse(&vehicle.text, &vehicle.overrides)
        .map_err(|e| anyhow!("--vehicle {}: {e}", args.vehicle.display()))?;
    let targets = Targets::new(args.target_critical_speed, args.target_frequency_hz)
        .map_err(|e| anyhow!("--target-critical-speed/--target-frequency-hz: {e}"))?;
    let free = calibrate::free_parameters(&args.free, &args.bounds)
        .map_err(|e| anyhow!("--free/--bounds: {e}"))?;
    let options = CalibrationOptions {
        speed_range: args.speeds.as_deref().map(parse_range).transpose()?,
        ..CalibrationOptions::default()
    };
    let problem =
        CalibrationProblem::new(vehicle, targets, free, options).map_err(|e| match e {
            VehicleError::InvalidSpeedRange { .. } => anyhow!("--speeds: {e}"),
            _ => anyhow!("--free/--bounds: {e}"),
        })?;
    let result = calibrate::calibrate(&problem).map_err(|e| anyhow!("calibrate: {e}"))?;
    if args.json {
        return Ok(format!(
            "{}\n",
            serde_json::to_string(&to_json(&params.name, &problem, &result))?
        ));
    }
    Ok(report(&params.name, &problem, &result))
}

/// A finite number, or JSON null (±∞ bounds, an infinite condition number).
fn finite(x: f64) -> Value {
    if x.is_finite() { json!(x) } else { Value::Null }
}

fn bound_label(b: Option<Bound>) -> Value {
    match b {
        Some(Bound::Lower) => json!("lower"),
        Some(Bound::Upper) => json!("upper"),
        None => Value::Null,
    }
}

fn to_json(name: &str, problem: &CalibrationProblem, c: &Calibration) -> Value {
    let mut parameters = Map::new();
    let mut jacobian = Map::new();
    let mut free = Vec::new();
    for (p, checked) in c.parameters.iter().zip(problem.parameters()) {
        for key in &p.keys {
            parameters.insert(key.clone(), json!(p.value));
        }
        jacobian.insert(
            p.name.clone(),
            json!({
                "critical_speed": p.critical_speed_sensitivity,
                "frequency_hz": p.frequency_sensitivity,
            }),
        );
        free.push(json!({
            "name": p.name,
            "keys": p.keys,
            "start": p.start,
            "value": p.value,
            "lower": finite(p.lower),
            "upper": finite(p.upper),
            "at_bound": bound_label(p.at_bound),
            "scaling": match checked.scaling {
                calibrate::Scaling::Log => "log",
                calibrate::Scaling::Linear(_) => "linear",
            },
            "scaled_jacobian": p.scaled_sensitivity,
            "smooth": p.smooth,
        }));
    }
    let id = &c.identifiability;
    let null_directions: Vec<Value> = id
        .null_directions
        .iter()
        .map(|d| {
            Value::Object(
                c.parameters
                    .iter()
                    .zip(d)
                    .map(|(p, x)| (p.name.clone(), json!(x)))
                    .collect(),
            )
        })
        .collect();
    let search = problem.search();
    json!({
        "vehicle": name,
        "parameters": parameters,
        "critical_speed": c.achieved.critical_speed,
        "frequency_hz": c.achieved.frequency_hz,
        "omega": c.achieved.omega,
        "residual": {
            "critical_speed": c.residual[0],
            "frequency_hz": c.residual[1],
            "norm": c.residual_norm,
        },
        "jacobian": jacobian,
        "rank": id.rank,
        "singular_values": id.singular_values,
        "condition_number": finite(id.condition_number),
        "unique": id.unique,
        "null_directions": null_directions,
        "targets": {
            "critical_speed": c.targets.critical_speed,
            "frequency_hz": c.targets.frequency_hz,
        },
        "free": free,
        "termination": c.termination.label(),
        "iterations": c.iterations,
        "searches": c.searches,
        "speed_range": [search.from, search.to],
    })
}

fn report(name: &str, problem: &CalibrationProblem, c: &Calibration) -> String {
    let mut out = String::new();
    let t = c.targets;
    let _ = writeln!(
        out,
        "{name}: calibrated to V = {} m/s, F = {} Hz — {} after {} iterations ({} critical-speed searches in {}–{} m/s)",
        significant(t.critical_speed),
        significant(t.frequency_hz),
        c.termination.label(),
        c.iterations,
        c.searches,
        significant(problem.search().from),
        significant(problem.search().to),
    );
    let _ = writeln!(
        out,
        "\n{:<28} {:>12} {:>12} {:>20} {:>14} {:>14}",
        "parameter", "start", "value", "bounds", "∂V_c/∂p", "∂f/∂p"
    );
    for p in &c.parameters {
        let bounds = format!("{}:{}", significant(p.lower), significant(p.upper));
        let flag = match (p.at_bound, p.smooth) {
            (Some(Bound::Lower), _) => "  at lower bound",
            (Some(Bound::Upper), _) => "  at upper bound",
            (None, false) => "  kink: V_c or f changes mode here",
            (None, true) => "",
        };
        let _ = writeln!(
            out,
            "{:<28} {:>12} {:>12} {:>20} {:>14} {:>14}{flag}",
            p.name,
            significant(p.start),
            significant(p.value),
            bounds,
            significant(p.critical_speed_sensitivity),
            significant(p.frequency_sensitivity),
        );
    }
    let _ = writeln!(
        out,
        "(sensitivities in m/s and Hz per unit of the parameter)\n\ncritical speed {} m/s (residual {}), frequency {} Hz (residual {}), ω/V = {} rad/m",
        significant(c.achieved.critical_speed),
        significant(c.residual[0]),
        significant(c.achieved.frequency_hz),
        significant(c.residual[1]),
        significant(c.achieved.omega / c.achieved.critical_speed),
    );
    let id = &c.identifiability;
    let singular: Vec<String> = id.singular_values.iter().map(|s| significant(*s)).collect();
    let _ = writeln!(
        out,
        "scaled Jacobian ∂r/∂x: singular values {}; rank {} of {}, condition number {}: {}",
        singular.join(", "),
        id.rank,
        c.parameters.len(),
        if id.condition_number == f64::INFINITY {
            "∞ (σ_min = 0)".to_owned()
        } else {
            significant(id.condition_number)
        },
        if id.unique { "unique" } else { "not unique" }
    );
    for d in &id.null_directions {
        let terms: Vec<String> = c
            .parameters
            .iter()
            .zip(d)
            .filter(|(_, x)| x.abs() >= 1e-3)
            .map(|(p, x)| format!("{} {}", significant(*x), p.name))
            .collect();
        let _ = writeln!(
            out,
            "  null direction (in ln p, or p/|p₀| for a signed parameter): {}",
            terms.join(" + ")
        );
    }
    out
}
