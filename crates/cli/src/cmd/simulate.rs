//! `raildyn simulate`: a wagon run through a track in the time domain (`raildyn-simulation`),
//! writing every wheel's Y and Q in the input format of `raildyn criteria`; and
//! `raildyn simulate static`: the static wheel loads.

use crate::cmd::track::{IrregularityArgs, MeasuredLayoutArgs, layout_from};
use crate::plot::{Colour, Figure, Layer, Panel, Stroke, Style};
use anyhow::{Context, Result, anyhow, bail};
use clap::{Args, Subcommand};
use raildyn::io::format::significant;
use raildyn::simulation::SimulationError;
use raildyn::simulation::file::{Vehicle, VehicleOptions, parse_override, read};
use raildyn::simulation::geometry::{KNOT_SPACING, TrackGeometry};
use raildyn::simulation::model::DOF;
use raildyn::simulation::model::TrackInput;
use raildyn::simulation::run::{
    IRREGULARITY_STEP, RunError, RunOptions, Sample, Travel, integrate_ramp, static_equilibrium,
    travel,
};
use raildyn::track::synthesis::steps;
use serde_json::{Map, Value, json};
use std::io::Write as _;
use std::path::PathBuf;
use std::time::Instant;

/// Options of `raildyn simulate`.
#[derive(Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub(crate) struct SimulateArgs {
    #[command(subcommand)]
    command: Option<SimulateCommand>,
    #[command(flatten)]
    run: RunArgs,
}

#[derive(Subcommand)]
enum SimulateCommand {
    /// Static wheel loads on straight level track (friction unloaded).
    Static(StaticArgs),
    /// Quasi-static curving: the equilibrium in a constant curve, every friction element sticking.
    Steady(Box<crate::cmd::simulate_steady::SteadyArgs>),
}

/// What changes a vehicle file's wagon (shared by `simulate` and `simulate static`).
#[derive(Args)]
pub(crate) struct WagonArgs {
    /// Vehicle file (TOML; keys in crates/simulation/src/file.rs).
    #[arg(long, value_name = "FILE.toml")]
    vehicle: Option<PathBuf>,
    /// Lenoir-link failure at a wheel (W1L … W4R): its tagged tare spring and friction removed.
    #[arg(long, value_name = "W4R")]
    lenoir_failure: Option<String>,
    /// Lateral offset of the cargo's centre of gravity along y (+ left) [m].
    #[arg(
        long,
        value_name = "E",
        default_value_t = 0.0,
        allow_negative_numbers = true
    )]
    cargo_offset_m: f64,
    /// Braking torque per wheelset [N·m].
    #[arg(
        long,
        value_name = "T",
        default_value_t = 0.0,
        allow_negative_numbers = true
    )]
    braking_torque_nm: f64,
    /// Override a value of the vehicle file: contact.KEY=V, body.NAME.KEY=V, element.NAME.KEY=V.
    #[arg(long = "set", value_name = "PATH=VALUE")]
    set: Vec<String>,
}

#[derive(Args)]
struct StaticArgs {
    #[command(flatten)]
    wagon: WagonArgs,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
}

#[derive(Args)]
struct RunArgs {
    #[command(flatten)]
    wagon: WagonArgs,
    /// Layout file (TOML, or a measured CSV as for `track build`).
    #[arg(long, value_name = "FILE.toml", required = true)]
    layout: Option<PathBuf>,
    #[command(flatten)]
    measured: MeasuredLayoutArgs,
    #[command(flatten)]
    irregularity: IrregularityArgs,
    /// Length of track from the layout's start over which the irregularities are faded in
    /// (raised cosine) [m]: the run starts from the static equilibrium on ideal track.
    #[arg(
        long,
        value_name = "M",
        default_value_t = 20.0,
        allow_negative_numbers = true
    )]
    fade_in_m: f64,
    /// Speed [km/h].
    #[arg(
        long,
        value_name = "V",
        required_unless_present = "speed_ramp_kmh",
        conflicts_with = "speed_ramp_kmh",
        allow_negative_numbers = true
    )]
    speed_kmh: Option<f64>,
    /// Instead of --speed-kmh: the speed ramped at constant acceleration from FROM at the start
    /// of the run to TO at its end [km/h] (the frames' acceleration felt as an inertial force).
    #[arg(long, value_name = "FROM:TO")]
    speed_ramp_kmh: Option<String>,
    /// An initial lateral displacement of the leading wheelset [mm] (a kick for hunting runs).
    #[arg(
        long,
        value_name = "MM",
        default_value_t = 0.0,
        allow_negative_numbers = true
    )]
    kick_mm: f64,
    /// Integration step [ms].
    #[arg(
        long,
        value_name = "MS",
        default_value_t = 0.5,
        allow_negative_numbers = true
    )]
    step_ms: f64,
    /// Output rate [Hz].
    #[arg(
        long,
        value_name = "HZ",
        default_value_t = 1000.0,
        allow_negative_numbers = true
    )]
    sample_hz: f64,
    /// Section of the track over which the JSON means are taken, FROM:TO in metres (default:
    /// the whole run).
    #[arg(long, value_name = "FROM:TO")]
    section_m: Option<String>,
    /// Forces CSV to write: time,distance,Y_1L,Q_1L,…,Y_4R,Q_4R [s, m, N].
    #[arg(long, value_name = "FORCES.csv", required = true)]
    output: Option<PathBuf>,
    /// Also write the bodies' displacements (x, y, z, roll, pitch, yaw per body) [m, rad].
    #[arg(long, value_name = "FILE.csv")]
    states: Option<PathBuf>,
    /// Also draw Y and Q of every wheel against distance (SVG).
    #[arg(long, value_name = "FILE.svg")]
    plot: Option<PathBuf>,
    /// Print JSON instead of a summary line.
    #[arg(long)]
    json: bool,
    /// Friction elements: `coulomb` (limit μN, sliders slip) or `stick` (every element sticks
    /// from the static state, as `simulate steady` solves).
    #[arg(long, value_name = "LAW", default_value = "coulomb", value_parser = ["coulomb", "stick"])]
    friction: String,
}

/// Run `raildyn simulate`.
pub(crate) fn run(args: &SimulateArgs) -> Result<String> {
    match &args.command {
        Some(SimulateCommand::Static(a)) => static_command(a),
        Some(SimulateCommand::Steady(a)) => crate::cmd::simulate_steady::run(a),
        None => run_command(&args.run),
    }
}

pub(crate) fn vehicle(a: &WagonArgs) -> Result<Vehicle> {
    let path = a
        .vehicle
        .as_ref()
        .ok_or_else(|| anyhow!("--vehicle: a vehicle file is needed"))?;
    let overrides = a
        .set
        .iter()
        .map(|s| parse_override(s).map_err(|e| anyhow!("--set: {e}")))
        .collect::<Result<Vec<_>>>()?;
    let options = VehicleOptions {
        cargo_offset: a.cargo_offset_m,
        lenoir_failure: a.lenoir_failure.clone(),
        braking_torque: a.braking_torque_nm,
        overrides,
    };
    for (name, v) in [
        ("--cargo-offset-m", a.cargo_offset_m),
        ("--braking-torque-nm", a.braking_torque_nm),
    ] {
        if !v.is_finite() {
            bail!("{name}: must be finite, got {v}");
        }
    }
    read(path, &options).map_err(|e| anyhow!("--vehicle {}: {e}", path.display()))
}

/// The irregularities of `args` over a layout spanning (`start`, `end`) [m], on the grid of
/// [`IRREGULARITY_STEP`] from `start` (every body's travel; the end rounded down to the grid).
pub(crate) fn irregularities_over(
    args: &IrregularityArgs,
    start: f64,
    end: f64,
) -> Result<raildyn::track::Irregularities> {
    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
    let count_guess = ((end - start) / IRREGULARITY_STEP).floor() as usize;
    #[allow(clippy::cast_precision_loss)]
    let hi = start + IRREGULARITY_STEP * count_guess as f64;
    let count = steps(start, hi, IRREGULARITY_STEP).map_err(|e| anyhow!("--layout: {e}"))? + 1;
    args.build(start, hi, IRREGULARITY_STEP, count)
}

/// Wheel labels of the assessed wagon: 1L, 1R, 2L, …
fn labels(v: &Vehicle) -> Vec<String> {
    (1..=v.assessed.len())
        .flat_map(|w| [format!("{w}L"), format!("{w}R")])
        .collect()
}

fn static_command(a: &StaticArgs) -> Result<String> {
    let mut v = vehicle(&a.wagon)?;
    let statics = static_equilibrium(&mut v.model)?;
    let loads: Vec<f64> = v
        .assessed
        .iter()
        .flat_map(|&w| [statics.wheels[w][0].q, statics.wheels[w][1].q])
        .collect();
    let names = labels(&v);
    if a.json {
        let mut wheels = Map::new();
        for (name, q) in names.iter().zip(&loads) {
            wheels.insert(name.clone(), json!({ "q": q }));
        }
        // Every element's force on its `from` body at rest (that body's frame: x forward,
        // y left, z up) [N]; a friction element's normal force N too.
        let mut elements = Map::new();
        for ((e, f), normal) in v
            .model
            .elements()
            .iter()
            .zip(&statics.element_forces)
            .zip(&statics.friction_normals)
        {
            let mut entry = Map::new();
            entry.insert("force_n".to_owned(), json!(f));
            if let Some(n) = normal {
                entry.insert("normal_n".to_owned(), json!(n));
            }
            elements.insert(e.name.clone(), Value::Object(entry));
        }
        return Ok(format!(
            "{}\n",
            serde_json::to_string_pretty(&json!({
                "total_mass": v.model.total_mass(),
                "wheels": Value::Object(wheels),
                "elements": Value::Object(elements),
            }))?
        ));
    }
    let mut out = format!(
        "{}: static wheel loads on straight level track ({} kg, {} Newton iterations{})\n\nwheel       Q [kN]\n",
        v.name,
        significant(v.model.total_mass()),
        statics.iterations,
        if v.removed.is_empty() {
            String::new()
        } else {
            format!("; removed: {}", v.removed.join(", "))
        }
    );
    for (name, q) in names.iter().zip(&loads) {
        out += &format!("{name:<8} {:>9}\n", significant(q / 1e3));
    }
    Ok(out)
}

fn section(text: &str) -> Result<(f64, f64)> {
    let (a, b) = text
        .split_once(':')
        .ok_or_else(|| anyhow!("--section-m: expected FROM:TO in metres, got '{text}'"))?;
    let number = |x: &str| {
        x.trim()
            .parse::<f64>()
            .map_err(|_| anyhow!("--section-m: '{}' is not a number", x.trim()))
    };
    let (from, to) = (number(a)?, number(b)?);
    if from.is_nan() || to.is_nan() || from >= to {
        bail!("--section-m: FROM must be below TO, got {text}");
    }
    Ok((from, to))
}

/// Per wheel over the section: sums and counts for the JSON summary.
#[derive(Clone, Copy, Default)]
struct WheelStats {
    y: f64,
    q: f64,
    q_min: f64,
    lifted: bool,
    lift_events: usize,
}

fn run_command(a: &RunArgs) -> Result<String> {
    let mut v = vehicle(&a.wagon)?;
    let layout_path = a
        .layout
        .as_ref()
        .ok_or_else(|| anyhow!("--layout: a layout is needed"))?;
    let layout = layout_from(layout_path, &a.measured).map_err(|e| anyhow!("--layout: {e}"))?;
    let (speed_kmh, end_kmh) = match (&a.speed_kmh, &a.speed_ramp_kmh) {
        (Some(v), None) => (*v, *v),
        (None, Some(text)) => {
            let bad = || anyhow!("--speed-ramp-kmh '{text}' must be FROM:TO in km/h");
            let (from, to) = text.split_once(':').ok_or_else(bad)?;
            let num = |s: &str| s.trim().parse::<f64>().map_err(|_| bad());
            let (from, to) = (num(from)?, num(to)?);
            if !(to.is_finite() && to > 0.0) {
                bail!("--speed-ramp-kmh: TO must be finite and > 0, got {to}");
            }
            (from, to)
        }
        _ => bail!("--speed-kmh: a speed (or --speed-ramp-kmh) is needed"),
    };
    if !(speed_kmh.is_finite() && speed_kmh > 0.0) {
        bail!("--speed-kmh: must be finite and > 0, got {speed_kmh}");
    }
    if !a.kick_mm.is_finite() {
        bail!("--kick-mm: must be finite, got {}", a.kick_mm);
    }
    let speed = speed_kmh / 3.6;
    let end_speed = end_kmh / 3.6;
    let output = a
        .output
        .as_ref()
        .ok_or_else(|| anyhow!("--output: a forces file is needed"))?;
    let statics = static_equilibrium(&mut v.model)?;
    if a.friction == "stick" {
        v.model.set_friction_stick(true);
    }
    // The vehicle's reference point runs so that every body stays on the layout.
    let (start, end) = layout.range();
    let Some(Travel {
        range: (from, to),
        front,
        ..
    }) = travel(&v.model, (start, end))
    else {
        let xs = v.model.bodies().iter().map(|b| b.position[0]);
        let length = xs.clone().fold(f64::MIN, f64::max) - xs.fold(f64::MAX, f64::min);
        bail!(
            "--layout: {} m long, shorter than the vehicle ({} m)",
            significant(end - start),
            significant(length)
        );
    };
    let irregularities = irregularities_over(&a.irregularity, start, end)?;
    let section = match &a.section_m {
        Some(text) => section(text)?,
        None => (from, to),
    };
    if !(a.fade_in_m.is_finite() && a.fade_in_m >= 0.0) {
        bail!("--fade-in-m: must be finite and ≥ 0, got {}", a.fade_in_m);
    }
    let geometry = TrackGeometry::new(&layout, KNOT_SPACING)?;
    let track = TrackInput {
        geometry: &geometry,
        irregularities: Some(&irregularities),
        speed,
        // From where the leading body stands at the start: every wheel starts on ideal track.
        fade_in: Some((from + front, a.fade_in_m)),
    };
    let options = RunOptions {
        speed,
        step: a.step_ms * 1e-3,
        sample_rate: a.sample_hz,
        range: (from, to),
    };
    let names = labels(&v);
    let file = std::fs::File::create(output)
        .with_context(|| format!("--output: cannot write {}", output.display()))?;
    let mut forces = std::io::BufWriter::new(file);
    let mut header = String::from("time,distance");
    for name in &names {
        header += &format!(",Y_{name},Q_{name}");
    }
    writeln!(forces, "{header}")?;
    let mut states = match &a.states {
        Some(path) => {
            let file = std::fs::File::create(path)
                .with_context(|| format!("--states: cannot write {}", path.display()))?;
            let mut w = std::io::BufWriter::new(file);
            let mut header = String::from("time,distance");
            for b in v.model.bodies() {
                for q in ["x", "y", "z", "roll", "pitch", "yaw"] {
                    header += &format!(",{}_{q}", b.name);
                }
            }
            writeln!(w, "{header}")?;
            Some(w)
        }
        None => None,
    };
    let mut stats = vec![
        WheelStats {
            q_min: f64::INFINITY,
            ..WheelStats::default()
        };
        names.len()
    ];
    let mut in_section = 0_usize;
    // Distance [m], then Y and Q per wheel [kN], for the plot.
    let mut plot_data: (Vec<f64>, Vec<Vec<f64>>, Vec<Vec<f64>>) = (
        Vec::new(),
        vec![Vec::new(); names.len()],
        vec![Vec::new(); names.len()],
    );
    let assessed = v.assessed.clone();
    let started = Instant::now();
    let mut initial = statics.state.clone();
    if let Some(&leading) = v.model.wheelsets.first() {
        initial[DOF * leading + 1] += a.kick_mm * 1e-3;
    }
    let outcome = integrate_ramp(
        &v.model,
        &track,
        &options,
        end_speed,
        &initial,
        |sample: &Sample| -> std::io::Result<()> {
            let wheels: Vec<_> = assessed
                .iter()
                .flat_map(|&w| [sample.wheels[w][0], sample.wheels[w][1]])
                .collect();
            let mut line = format!("{},{}", sample.time, sample.distance);
            for w in &wheels {
                line += &format!(",{},{}", w.y, w.q);
            }
            writeln!(forces, "{line}")?;
            if let Some(out) = states.as_mut() {
                let mut line = format!("{},{}", sample.time, sample.distance);
                for q in &sample.positions {
                    line += &format!(",{q}");
                }
                writeln!(out, "{line}")?;
            }
            if sample.distance >= section.0 && sample.distance <= section.1 {
                in_section += 1;
                for (s, w) in stats.iter_mut().zip(&wheels) {
                    s.y += w.y;
                    s.q += w.q;
                    s.q_min = s.q_min.min(w.q);
                    let lifted = w.q <= 0.0;
                    if lifted && !s.lifted {
                        s.lift_events += 1;
                    }
                    s.lifted = lifted;
                }
            }
            if a.plot.is_some() {
                plot_data.0.push(sample.distance);
                for (k, w) in wheels.iter().enumerate() {
                    plot_data.1[k].push(w.y / 1e3);
                    plot_data.2[k].push(w.q / 1e3);
                }
            }
            Ok(())
        },
    );
    let cpu = started.elapsed().as_secs_f64();
    forces.flush()?;
    if let Some(mut s) = states {
        s.flush()?;
    }
    let summary = match outcome {
        Ok((summary, _)) => summary,
        Err(RunError::Simulation(e @ SimulationError::Diverged { .. })) => {
            bail!("{e} (the samples up to it are in {})", output.display())
        }
        Err(RunError::Simulation(SimulationError::Invalid {
            name,
            expected,
            value,
        })) if name.starts_with("step") || name.starts_with("sample") => {
            let option = if name.starts_with("step") {
                "--step-ms"
            } else {
                "--sample-hz"
            };
            bail!("{option}: {name} must be {expected}, got {value}")
        }
        Err(RunError::Simulation(e)) => bail!("{e}"),
        Err(RunError::Sink(e)) => bail!("--output: {e}"),
    };
    if let Some(path) = &a.plot {
        plot(&v, &names, &plot_data).write(path, "--plot")?;
    }
    #[allow(clippy::cast_precision_loss)]
    let n = in_section.max(1) as f64;
    if a.json {
        let mut wheels = Map::new();
        for (name, s) in names.iter().zip(&stats) {
            wheels.insert(
                name.clone(),
                json!({ "y_mean": s.y / n, "q_mean": s.q / n, "q_min": if in_section > 0 { s.q_min } else { f64::NAN }, "lift_events": s.lift_events }),
            );
        }
        return Ok(format!(
            "{}\n",
            serde_json::to_string_pretty(&json!({
                "steps": summary.steps,
                "step_s": options.step,
                "simulated_s": summary.simulated,
                "cpu_s": cpu,
                "section": { "from": section.0, "to": section.1 },
                "sum_y_mean": stats.iter().map(|s| s.y).sum::<f64>() / n,
                "sum_q_mean": stats.iter().map(|s| s.q).sum::<f64>() / n,
                "wheels": Value::Object(wheels),
            }))?
        ));
    }
    Ok(format!(
        "{} on {} at {} km/h, irregularities {}: {} s simulated in {} steps of {} ms ({} s CPU, {} × real time) → {}\n",
        v.name,
        layout.name(),
        if a.speed_ramp_kmh.is_some() {
            format!("{} → {}", significant(speed_kmh), significant(end_kmh))
        } else {
            significant(speed_kmh)
        },
        a.irregularity.describe(),
        significant(summary.simulated),
        summary.steps,
        significant(a.step_ms),
        significant(cpu),
        significant(summary.simulated / cpu.max(1e-9)),
        output.display()
    ))
}

fn plot<'a>(
    v: &Vehicle,
    names: &[String],
    (distance, y, q): &'a (Vec<f64>, Vec<Vec<f64>>, Vec<Vec<f64>>),
) -> Figure<'a> {
    let mut lateral = Panel::new(
        "lateral force on the rail Y (+ left)",
        "distance [m]",
        "Y [kN]",
    );
    let mut vertical = Panel::new("vertical force on the rail Q", "distance [m]", "Q [kN]");
    for (k, name) in names.iter().enumerate() {
        let stroke = if name.ends_with('R') {
            Stroke::Dashed
        } else {
            Stroke::Solid
        };
        let style = Style::new(Colour::Series(k / 2), stroke);
        lateral = lateral.with(Layer::Samples {
            label: format!("Y_{name}"),
            x: distance,
            y: &y[k],
            style,
            class: "wheel-y",
        });
        vertical = vertical.with(Layer::Samples {
            label: format!("Q_{name}"),
            x: distance,
            y: &q[k],
            style,
            class: "wheel-q",
        });
    }
    Figure::grid(
        format!("{}: wheel–rail forces", v.name),
        vec![lateral, vertical],
        1,
    )
}
