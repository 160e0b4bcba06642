//! `raildyn simulate steady`: the quasi-static curving equilibrium of the time-domain model
//! (`raildyn_simulation::steady`) in a constant curve, every friction element sticking from
//! the static state; each wheel's Y, Q and Y/Q and each wheelset's attitude.

use crate::cmd::simulate::{WagonArgs, vehicle};
use crate::cmd::track::{MeasuredLayoutArgs, layout_from};
use anyhow::{Result, anyhow, bail};
use clap::Args;
use raildyn::io::format::significant;
use raildyn::simulation::SimulationError;
use raildyn::simulation::steady::{SteadyOptions, TOLERANCE, steady_curving};
use serde_json::{Map, Value, json};
use std::path::PathBuf;

/// Options of `raildyn simulate steady`.
#[derive(Args)]
pub(crate) struct SteadyArgs {
    #[command(flatten)]
    wagon: WagonArgs,
    /// Layout file (TOML, or a measured CSV as for `track build`).
    #[arg(long, value_name = "FILE.toml")]
    layout: PathBuf,
    #[command(flatten)]
    measured: MeasuredLayoutArgs,
    /// Speed [km/h].
    #[arg(long, value_name = "V", allow_negative_numbers = true)]
    speed_kmh: f64,
    /// The vehicle's reference distance along the layout [m]: every body must stand on the
    /// same constant curve.
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    at_m: f64,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
}

/// Run `raildyn simulate steady`.
pub(crate) fn run(a: &SteadyArgs) -> Result<String> {
    let mut v = vehicle(&a.wagon)?;
    let layout = layout_from(&a.layout, &a.measured).map_err(|e| anyhow!("--layout: {e}"))?;
    if !(a.speed_kmh.is_finite() && a.speed_kmh > 0.0) {
        bail!("--speed-kmh: must be finite and > 0, got {}", a.speed_kmh);
    }
    if !a.at_m.is_finite() {
        bail!("--at-m: must be finite, got {}", a.at_m);
    }
    let options = SteadyOptions {
        speed: a.speed_kmh / 3.6,
        distance: a.at_m,
    };
    let steady = match steady_curving(&mut v.model, &layout, &options) {
        Ok(s) => s,
        Err(e @ SimulationError::SteadyNotConstant { .. }) => {
            bail!("--at-m {}: {e}", a.at_m)
        }
        Err(e) => bail!("{e}"),
    };
    let names: Vec<String> = (1..=v.assessed.len())
        .flat_map(|w| [format!("{w}L"), format!("{w}R")])
        .collect();
    let wheels: Vec<_> = v
        .assessed
        .iter()
        .flat_map(|&w| [steady.wheels[w][0], steady.wheels[w][1]])
        .collect();
    // Y/Q on the field side (criteria's convention): the right wheel's Y negated.
    // A lifted wheel (Q = 0) has no Y/Q.
    let ratio = |k: usize| {
        let w = wheels[k];
        let side = if k.is_multiple_of(2) { 1.0 } else { -1.0 };
        (w.q > 0.0).then(|| side * w.y / w.q)
    };
    let sum_y: f64 = wheels.iter().map(|w| w.y).sum();
    let sum_q: f64 = wheels.iter().map(|w| w.q).sum();
    if a.json {
        let mut per_wheel = Map::new();
        for (k, name) in names.iter().enumerate() {
            per_wheel.insert(
                name.clone(),
                json!({ "y": wheels[k].y, "q": wheels[k].q, "y_over_q": ratio(k) }),
            );
        }
        let mut per_wheelset = Map::new();
        for (i, &w) in v.assessed.iter().enumerate() {
            let s = steady.wheelsets[w];
            per_wheelset.insert(
                (i + 1).to_string(),
                json!({
                    "lateral_mm": s.lateral * 1e3,
                    "yaw_mrad": s.yaw * 1e3,
                    "angle_of_attack_mrad": s.angle_of_attack * 1e3,
                }),
            );
        }
        return Ok(format!(
            "{}\n",
            serde_json::to_string_pretty(&json!({
                "sum_y": sum_y,
                "sum_q": sum_q,
                "wheels": Value::Object(per_wheel),
                "wheelsets": Value::Object(per_wheelset),
                "friction": "stick",
                "overloaded_friction": steady
                    .overloaded
                    .iter()
                    .map(|o| json!({ "name": o.name, "force_n": o.force, "limit_n": o.limit }))
                    .collect::<Vec<_>>(),
                "iterations": steady.iterations,
                "residual": steady.residual,
            }))?
        ));
    }
    let stability = &steady.stability;
    let mut out = format!(
        "{} on {} at {} km/h, s = {} m: quasi-static equilibrium with every friction element sticking from the static state\nNewton: {} iterations (continuation over {} curvatures, smallest step {}{}), residual {} N (tolerance {} N){}{}\n{}\n\nwheel       Y [kN]     Q [kN]      Y/Q\n",
        v.name,
        layout.name(),
        significant(a.speed_kmh),
        significant(a.at_m),
        steady.iterations,
        steady.continuation,
        significant(steady.smallest_step),
        if steady.folded {
            ", past a fold of the branch"
        } else {
            ""
        },
        significant(steady.residual),
        significant(TOLERANCE),
        if steady.anchored {
            String::new()
        } else {
            format!(
                "; no anchor: the vehicle accelerates at {} m/s² (the frames' inertial load)",
                significant(steady.longitudinal_acceleration)
            )
        },
        if v.removed.is_empty() {
            String::new()
        } else {
            format!("; removed: {}", v.removed.join(", "))
        },
        if stability.stable {
            format!(
                "stable equilibrium (largest growth rate {} 1/s)",
                significant(stability.growth_rate)
            )
        } else {
            format!(
                "unstable equilibrium (largest growth rate {} 1/s at {} Hz): a run leaves it (a limit cycle or a drift), so a run's means need not be this solution",
                significant(stability.growth_rate),
                significant(stability.frequency)
            )
        }
    );
    if let Some(worst) = steady
        .overloaded
        .iter()
        .max_by(|a, b| (a.force - a.limit).total_cmp(&(b.force - b.limit)))
    {
        // Inserted before the table's blank line.
        let at = out.find("\n\nwheel ").unwrap_or(out.len());
        out.insert_str(
            at,
            &format!(
                "\n{} of the friction elements carry more than μN stuck (most: {}, {} kN against μN = {} kN): friction that can slide would not hold this state",
                steady.overloaded.len(),
                worst.name,
                significant(worst.force / 1e3),
                significant(worst.limit / 1e3)
            ),
        );
    }
    for (k, name) in names.iter().enumerate() {
        out += &format!(
            "{name:<8} {:>9}  {:>9}  {:>9}\n",
            significant(wheels[k].y / 1e3),
            significant(wheels[k].q / 1e3),
            ratio(k).map_or_else(|| "lifted".to_owned(), significant)
        );
    }
    out += &format!(
        "ΣY {} kN (+ left), ΣQ {} kN\n\nwheelset  lateral [mm]  yaw [mrad]  angle of attack [mrad]\n",
        significant(sum_y / 1e3),
        significant(sum_q / 1e3)
    );
    for (i, &w) in v.assessed.iter().enumerate() {
        let s = steady.wheelsets[w];
        out += &format!(
            "{:<8}  {:>12}  {:>10}  {:>22}\n",
            i + 1,
            significant(s.lateral * 1e3),
            significant(s.yaw * 1e3),
            significant(s.angle_of_attack * 1e3)
        );
    }
    Ok(out)
}
