//! `raildyn conicity`: equivalent conicity tan γe(ŷ) of a wheelset on track from wheel and rail
//! profiles, or from a Δr(y) table (`raildyn-contact`). Millimetres exist only here: options with
//! `-mm` are converted to metres once, results are converted back for printing.

use crate::plot::{Colour, Figure, Layer, Panel, Stroke, Style};
use anyhow::{Context, Result, anyhow, bail};
use clap::Args;
use raildyn::contact::conicity::{ConicityCurve, ConicityMethod, DeltaRTable, conicity_curve};
use raildyn::contact::geometry::{RollModel, WheelsetTrack, WheelsetTrackSpec};
use raildyn::contact::profile::{
    Inclination, Profile, RailHead, RailProfile, WheelProfile, rail_head, s1002_wheel,
};
use raildyn::io::format::significant;
use serde_json::json;
use std::path::{Path, PathBuf};

/// Step of the Δr(y) sweep [m]: 0.01 mm.
const SWEEP_STEP: f64 = 1e-5;
/// Margin of the sweep beyond the largest amplitude [m]: room for an off-centre motion.
const SWEEP_MARGIN: f64 = 3e-3;

/// Where Δr(y) comes from: wheel and rail profiles (a rigid-contact sweep, `raildyn-contact`) or
/// a table. Shared by `raildyn conicity` and `raildyn bifurcation`.
#[derive(Args)]
pub(crate) struct DeltaRArgs {
    /// Wheel profile (both wheels unless --right-wheel): `s1002` or a two-column file in mm.
    #[arg(long, value_name = "FILE|s1002", required_unless_present = "rdf")]
    wheel: Option<String>,
    /// Right wheel profile, when it differs from the left.
    #[arg(long, value_name = "FILE|s1002")]
    right_wheel: Option<String>,
    /// Rail profile (both rails): `60E1`, `54E1`, `60E2` or a two-column file in mm.
    #[arg(
        long,
        value_name = "FILE|60E1|54E1|60E2",
        required_unless_present = "rdf"
    )]
    rail: Option<String>,
    /// Rail inclination: `none` (a file already in the track frame) or `1:n` (1:20, 1:40).
    #[arg(long, value_name = "none|1:n", required_unless_present = "rdf")]
    inclination: Option<String>,
    /// Track gauge [mm], 14 mm below the running surface.
    #[arg(
        long,
        allow_negative_numbers = true,
        value_name = "MM",
        default_value_t = 1435.0
    )]
    gauge_mm: f64,
    /// Flange-back distance [mm].
    #[arg(
        long,
        allow_negative_numbers = true,
        value_name = "MM",
        default_value_t = 1360.0
    )]
    flange_back_mm: f64,
    /// Wheel diameters at the taping line [mm]: one value, or left,right (e.g. 920,918).
    #[arg(long, value_name = "MM[,MM]", default_value = "920")]
    wheel_diameters_mm: String,
    /// Wheelset roll in the contact search: `neglected` (translation only, the convention of the
    /// EN 15302 reference Δr functions) or `solved` (rigid wheelset rolling about its axle centre).
    #[arg(long, value_name = "neglected|solved", default_value = "neglected")]
    roll: String,
    /// A Δr(y) table (CSV, header `y_mm,delta_r_mm`) instead of the profiles.
    #[arg(long, value_name = "FILE.csv", conflicts_with_all = ["wheel", "right_wheel", "rail", "inclination"])]
    rdf: Option<PathBuf>,
}

/// Options of `raildyn conicity`.
#[derive(Args)]
pub(crate) struct ConicityArgs {
    /// Profiles or a Δr table.
    #[command(flatten)]
    source: DeltaRArgs,
    /// Amplitudes [mm]: start:stop:step (inclusive) or a comma list.
    #[arg(long, value_name = "LIST|A:B:STEP", default_value = "1:7:0.5")]
    amplitudes_mm: String,
    /// Method: en15302 (reference, kinematic motion), regression, harmonic (describing function).
    #[arg(long, value_name = "METHOD", default_value = "en15302")]
    method: String,
    /// Draw Δr(y) and tan γe(ŷ) side by side in this SVG file.
    #[arg(long, value_name = "FILE.svg")]
    plot: Option<PathBuf>,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
}

fn read(path: &Path, option: &str) -> Result<String> {
    std::fs::read_to_string(path)
        .with_context(|| format!("{option}: cannot read {}", path.display()))
}

fn wheel(spec: &str, option: &str) -> Result<WheelProfile> {
    if spec.eq_ignore_ascii_case("s1002") {
        return Ok(s1002_wheel()?);
    }
    let profile = Profile::from_mm_text(&read(Path::new(spec), option)?)
        .map_err(|e| anyhow!("{option} {spec}: {e}"))?;
    WheelProfile::new(profile).map_err(|e| anyhow!("{option} {spec}: {e}"))
}

fn rail(spec: &str, inclination: Inclination) -> Result<RailProfile> {
    if let Some(head) = RailHead::from_name(spec) {
        return rail_head(head, inclination).map_err(|e| anyhow!("--rail {spec}: {e}"));
    }
    let profile = Profile::from_mm_text(&read(Path::new(spec), "--rail")?)
        .map_err(|e| anyhow!("--rail {spec}: {e}"))?;
    match inclination {
        Inclination::None => RailProfile::in_track_frame(profile),
        Inclination::OneIn(_) => profile.inclined(inclination).and_then(RailProfile::new),
    }
    .map_err(|e| anyhow!("--rail {spec}: {e}"))
}

fn number(text: &str, option: &str) -> Result<f64> {
    text.trim()
        .parse::<f64>()
        .map_err(|_| anyhow!("{option}: '{text}' is not a number"))
}

/// A length [m] in millimetres, rounded to the nanometre so that the metre round trip of the
/// user's millimetres prints as they were given (2.35, not 2.3499999999999996).
pub(crate) fn millimetres(metres: f64) -> f64 {
    (metres * 1e9).round() / 1e6
}

/// Amplitudes [m] from `a:b:step` or a comma list in mm.
pub(crate) fn amplitudes(text: &str) -> Result<Vec<f64>> {
    const OPTION: &str = "--amplitudes-mm";
    let parts: Vec<&str> = text.split(':').collect();
    let mm = match parts.as_slice() {
        [start, stop, step] => {
            let (a, b, s) = (
                number(start, OPTION)?,
                number(stop, OPTION)?,
                number(step, OPTION)?,
            );
            if !(a.is_finite() && b.is_finite() && s.is_finite() && s > 0.0 && b >= a) {
                bail!("{OPTION}: need start ≤ stop and step > 0, got {text}");
            }
            let n = ((b - a) / s + 1e-9).floor() as usize;
            (0..=n).map(|k| a + s * k as f64).collect()
        }
        [list] => list
            .split(',')
            .map(|v| number(v, OPTION))
            .collect::<Result<Vec<_>>>()?,
        _ => bail!("{OPTION}: expected start:stop:step or a comma list, got {text}"),
    };
    if let Some(bad) = mm.iter().find(|a| !(a.is_finite() && **a > 0.0)) {
        bail!("{OPTION}: amplitudes must be finite and > 0 mm, got {bad}");
    }
    Ok(mm.iter().map(|a| a * 1e-3).collect())
}

impl DeltaRArgs {
    /// Whether Δr comes from a table (`--rdf`) rather than from profiles.
    pub(crate) fn is_table(&self) -> bool {
        self.rdf.is_some()
    }

    /// The roll model of the contact search, as given by `--roll`.
    pub(crate) fn roll(&self) -> &str {
        &self.roll
    }

    /// Δr(y): the `--rdf` table, or the profiles swept over ±(`largest` + margin) [m].
    pub(crate) fn table(&self, largest: f64) -> Result<DeltaRTable> {
        table(self, largest)
    }
}

fn table(args: &DeltaRArgs, largest: f64) -> Result<DeltaRTable> {
    if let Some(path) = &args.rdf {
        return DeltaRTable::read_csv_mm(path).map_err(|e| anyhow!("--rdf: {e}"));
    }
    let (Some(left), Some(rail_spec), Some(incl)) = (&args.wheel, &args.rail, &args.inclination)
    else {
        bail!("give --wheel, --rail and --inclination, or --rdf");
    };
    let inclination = Inclination::parse(incl).map_err(|e| anyhow!("--inclination: {e}"))?;
    let roll = RollModel::from_name(&args.roll)
        .ok_or_else(|| anyhow!("--roll: '{}' is not one of neglected, solved", args.roll))?;
    let left_wheel = wheel(left, "--wheel")?;
    let right_wheel = match &args.right_wheel {
        Some(r) => wheel(r, "--right-wheel")?,
        None => left_wheel.clone(),
    };
    let rail = rail(rail_spec, inclination)?;
    let diameters: Vec<f64> = args
        .wheel_diameters_mm
        .split(',')
        .map(|d| number(d, "--wheel-diameters-mm"))
        .collect::<Result<_>>()?;
    let (dl, dr) = match diameters.as_slice() {
        [d] => (*d, *d),
        [l, r] => (*l, *r),
        _ => bail!(
            "--wheel-diameters-mm: one value or left,right, got {}",
            args.wheel_diameters_mm
        ),
    };
    let track = WheelsetTrack::new(&WheelsetTrackSpec {
        left_wheel: &left_wheel,
        right_wheel: &right_wheel,
        left_rail: &rail,
        right_rail: &rail,
        gauge: args.gauge_mm * 1e-3,
        flange_back: args.flange_back_mm * 1e-3,
        left_radius: 0.5 * dl * 1e-3,
        right_radius: 0.5 * dr * 1e-3,
    })
    .map_err(|e| anyhow!("--gauge-mm/--flange-back-mm/--wheel-diameters-mm: {e}"))?
    .with_roll_model(roll);
    let half = largest + SWEEP_MARGIN;
    let count = (2.0 * half / SWEEP_STEP).round() as usize + 1;
    let points = track.sweep(-half, half, count)?;
    Ok(DeltaRTable::from_geometry(&points)?)
}

/// Run `raildyn conicity`.
pub(crate) fn run(args: &ConicityArgs) -> Result<String> {
    let method = ConicityMethod::from_name(&args.method).ok_or_else(|| {
        anyhow!(
            "--method: '{}' is not one of en15302, regression, harmonic",
            args.method
        )
    })?;
    let amplitudes = amplitudes(&args.amplitudes_mm)?;
    let largest = amplitudes.iter().copied().fold(0.0, f64::max);
    let table = args.source.table(largest)?;
    let curve =
        conicity_curve(&table, &amplitudes, method).map_err(|e| anyhow!("--amplitudes-mm: {e}"))?;
    let flange_mm = curve.flange_contact_amplitude.map(millimetres);
    if let Some(path) = &args.plot {
        plot(&table, &curve, largest).write(path, "--plot")?;
    }
    if args.json {
        let points: Vec<_> = curve
            .points
            .iter()
            .map(
                |p| json!({"amplitude_mm": millimetres(p.amplitude), "tan_gamma_e": p.tan_gamma_e}),
            )
            .collect();
        let mut out = json!({
            "method": method.name(),
            "points": points,
            "flange_contact_mm": flange_mm,
        });
        if !args.source.is_table() {
            out["roll"] = json!(args.source.roll());
        }
        return Ok(format!("{}\n", serde_json::to_string_pretty(&out)?));
    }
    let mut text = format!(
        "method {}: centred at y = {} mm; flange contact from ŷ = {}\n\namplitude_mm  tan_gamma_e\n",
        method.name(),
        significant(curve.centre * 1e3),
        flange_mm.map_or("— (not in the data)".to_owned(), |f| format!(
            "{} mm",
            significant(f)
        ))
    );
    for p in &curve.points {
        text += &format!(
            "{:>12}  {:>11}\n",
            significant(p.amplitude * 1e3),
            significant(p.tan_gamma_e)
        );
    }
    Ok(text)
}

/// The `--plot` document: Δr(y) over the motion's reach (left) and tan γe(ŷ) with the start of
/// flange contact marked (right), in millimetres.
fn plot(table: &DeltaRTable, curve: &ConicityCurve, largest: f64) -> Figure<'static> {
    let reach = (curve.centre - 2.0 * largest, curve.centre + 2.0 * largest);
    let delta_r: Vec<(f64, f64)> = table
        .displacement()
        .iter()
        .zip(table.delta_r())
        .filter(|(y, _)| **y >= reach.0 && **y <= reach.1)
        .map(|(y, d)| (y * 1e3, d * 1e3))
        .collect();
    let conicity: Vec<(f64, f64)> = curve
        .points
        .iter()
        .map(|p| (p.amplitude * 1e3, p.tan_gamma_e))
        .collect();
    let left = Panel::new("rolling-radius difference", "y [mm]", "Δr [mm]").line(
        "Δr(y)",
        delta_r,
        Style::series(0),
    );
    let mut right = Panel::new(
        format!("equivalent conicity ({})", curve.method.name()),
        "ŷ [mm]",
        "tan γe [-]",
    )
    .line("tan γe(ŷ)", conicity, Style::series(1));
    if let Some(a) = curve.flange_contact_amplitude {
        right = right.with(Layer::Vertical {
            label: format!("flange contact {} mm", significant(a * 1e3)),
            x: a * 1e3,
            style: Style::new(Colour::Limit, Stroke::Dashed),
        });
    }
    Figure::grid(String::new(), vec![left, right], 2)
}
