//! The study file (TOML): factors with their natural ranges, the design, the categorical levels,
//! the simulator, the criteria settings, the responses and the analysis, every value checked with
//! an error that names the key.
//!
//! ```toml
//! name = "Freight derailment study"
//!
//! [design]
//! kind = "ccd"                 # central composite (the paper's §4.2), or "box-behnken", "full-factorial"
//! alpha = "rotatable"          # rotatable, orthogonal, face-centred, spherical, or a number
//! center_points = 1
//!
//! [[factor]]                   # x1, x2, … in this order
//! name = "cargo_offset"
//! unit = "m"
//! low = -0.08                  # natural values at the design's extreme coded levels (±α for a
//! high = 0.08                  # CCD: the paper's Table 3)
//! drives = "cargo-offset-m"    # or braking-torque-nm, speed-kmh, set:element.NAME.KEY …
//! simulator_scale = -1.0       # the simulator's value = scale × natural (default 1)
//!
//! [categorical]
//! name = "lenoir"
//! levels = ["none", "W2R", "W4R"]
//! drives = "lenoir-failure"    # "none" is no failure
//!
//! [simulator]
//! kind = "embedded"            # or "command" with `command = "… {output} …"`
//! vehicle = "../wagons/shimms-y21.toml"
//! layout = "../track/freight-curve-r601.toml"
//! irregularity = "erri-high"
//! seed = 1
//!
//! [criteria]
//! section_m = [150, 450]
//!
//! [[response]]
//! quantity = "delta_q_over_q0"
//! wheels = ["1L", "2L", "3L", "4L"]
//! ```
//!
//! Paths are relative to the study file. Natural values are in the unit the `drives` target
//! takes (m, N·m, km/h), converted once when a run is set up.

use crate::error::{Result, StudyError};
use raildyn_doe_rsm::{Alpha, Design, FactorCoding, Placement};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The two derailment quantities a response can be (EN 14363, freight paper §3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum Quantity {
    /// Y/Q at the 99.85 % percentile of the 2 m means [-].
    #[serde(rename = "y_over_q")]
    YOverQ,
    /// ΔQ/Q0 at the 99.85 % percentile of the 2 m means [-].
    #[serde(rename = "delta_q_over_q0")]
    DeltaQOverQ0,
}

impl Quantity {
    /// The name in files and JSON (`y_over_q`, `delta_q_over_q0`).
    pub fn key(self) -> &'static str {
        match self {
            Self::YOverQ => "y_over_q",
            Self::DeltaQOverQ0 => "delta_q_over_q0",
        }
    }

    /// The name in tables (`Y/Q`, `ΔQ/Q0`).
    pub fn label(self) -> &'static str {
        match self {
            Self::YOverQ => "Y/Q",
            Self::DeltaQOverQ0 => "ΔQ/Q0",
        }
    }
}

/// What a factor sets in a run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub enum Drive {
    /// The cargo's lateral offset along y (+ left) [m].
    CargoOffset,
    /// The braking torque per wheelset [N·m].
    BrakingTorque,
    /// The speed [km/h].
    Speed,
    /// A vehicle-file override `PATH` (`element.NAME.KEY`, `body.NAME.KEY`, `contact.KEY`), in
    /// that key's unit.
    Set(String),
    /// A `{name}` placeholder of an external command only.
    Placeholder,
}

/// A continuous factor.
#[derive(Debug, Clone, PartialEq)]
pub struct Factor {
    /// Name (a placeholder `{name}` of an external command).
    pub name: String,
    /// Unit of the natural values, as written.
    pub unit: String,
    /// Description.
    pub description: String,
    /// Coding between natural values and coded levels (low and high at the design's extreme).
    pub coding: FactorCoding,
    /// What the factor sets.
    pub drive: Drive,
    /// The simulator's value is `simulator_scale × natural` [-].
    pub simulator_scale: f64,
}

/// The categorical factor: the design is replicated over its levels.
#[derive(Debug, Clone, PartialEq)]
pub struct Categorical {
    /// Name (a placeholder of an external command).
    pub name: String,
    /// The levels, in order.
    pub levels: Vec<String>,
    /// Whether the level is the Lenoir-link failure (`none`: no failure) or only a placeholder.
    pub lenoir_failure: bool,
}

/// The embedded simulator's settings.
#[derive(Debug, Clone, PartialEq)]
pub struct Embedded {
    /// Vehicle file.
    pub vehicle: PathBuf,
    /// Layout file (TOML).
    pub layout: PathBuf,
    /// Irregularity spectrum name (`none`, `erri-low`, `erri-high`, `fra-1` … `fra-6`).
    pub irregularity: String,
    /// Seed of the synthesis.
    pub seed: u64,
    /// Factor on the spectrum's densities [-].
    pub scale: f64,
    /// Wavelength band (shortest, longest) [m].
    pub band: (f64, f64),
    /// Integration step [s].
    pub step: f64,
    /// Output rate [Hz].
    pub sample_rate: f64,
    /// Length of the fade-in of the irregularities [m].
    pub fade_in: f64,
    /// Speed [m/s] when no factor drives it.
    pub speed: Option<f64>,
    /// Vehicle-file overrides applied to every run (`PATH=VALUE`).
    pub set: Vec<String>,
}

/// An external simulator: a command template.
#[derive(Debug, Clone, PartialEq)]
pub struct Command {
    /// The command line, split on whitespace, with `{placeholders}`: every factor's and the
    /// categorical factor's name, `{id}`, `{output}` (the forces CSV to write), `{dir}`.
    pub template: String,
    /// Static wheel load Q0 [N] of every wheel (the criteria's reference).
    pub static_load: f64,
    /// Speed [m/s] of a time-sampled forces file without a distance column (when no factor
    /// drives it).
    pub speed: Option<f64>,
}

/// Which simulator a study runs.
#[derive(Debug, Clone, PartialEq)]
pub enum Simulator {
    /// raildyn's own.
    Embedded(Embedded),
    /// A command that writes a forces CSV in the `criteria` format.
    Command(Command),
}

/// EN 14363 processing settings (the freight paper's by default).
#[derive(Debug, Clone, PartialEq)]
pub struct CriteriaSettings {
    /// Butterworth order [-].
    pub order: usize,
    /// Low-pass cut-off [Hz].
    pub cutoff: f64,
    /// Resampling grid [m].
    pub grid: f64,
    /// Sliding window length [m].
    pub window: f64,
    /// Window step [m].
    pub step: f64,
    /// Section (from, to) [m] of the layout that is assessed; `None`: the whole run.
    pub section: Option<(f64, f64)>,
}

/// One response group: a quantity on some wheels.
#[derive(Debug, Clone, PartialEq)]
pub struct Response {
    /// The quantity.
    pub quantity: Quantity,
    /// The wheels (`1L` …).
    pub wheels: Vec<String>,
}

/// The analysis of `collect`.
#[derive(Debug, Clone, PartialEq)]
pub struct Analysis {
    /// p-to-enter of the stepwise selection [-].
    pub p_enter: f64,
    /// p-to-remove [-].
    pub p_remove: f64,
    /// Whether the selection keeps the term hierarchy.
    pub hierarchy: bool,
    /// Significance level of the terms reported as significant [-].
    pub significance: f64,
}

/// What a reference value is of.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum ReferenceKind {
    /// A surface's maximum (the paper's Table 5).
    Maximum,
    /// A simulation at a surface's optimum (the paper's Table 9).
    Verified,
}

/// A published value to compare the study's with (the report prints both).
#[derive(Debug, Clone, PartialEq)]
pub struct Reference {
    /// Maximum or verified.
    pub kind: ReferenceKind,
    /// The quantity.
    pub quantity: Quantity,
    /// The wheel.
    pub wheel: String,
    /// The level, if the study has levels.
    pub level: Option<String>,
    /// The value [-].
    pub value: f64,
    /// Where it is printed.
    pub source: String,
}

/// What the report draws as contour plots: one surface over two factors, per level.
#[derive(Debug, Clone, PartialEq)]
pub struct ContourSpec {
    /// The quantity.
    pub quantity: Quantity,
    /// The wheel.
    pub wheel: String,
    /// The factors on the x and y axes (indices into the factors).
    pub axes: (usize, usize),
}

/// A checked study.
#[derive(Debug, Clone, PartialEq)]
pub struct Study {
    /// Name.
    pub name: String,
    /// The study file.
    pub path: PathBuf,
    /// The design in coded units (before replication).
    pub design: Design,
    /// The continuous factors x1 … xk.
    pub factors: Vec<Factor>,
    /// The categorical factor, if any.
    pub categorical: Option<Categorical>,
    /// The simulator.
    pub simulator: Simulator,
    /// The criteria settings.
    pub criteria: CriteriaSettings,
    /// The responses.
    pub responses: Vec<Response>,
    /// The analysis.
    pub analysis: Analysis,
    /// Published values to compare with.
    pub references: Vec<Reference>,
    /// The report's contour plots.
    pub contour: ContourSpec,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawStudy {
    name: String,
    #[serde(default)]
    #[allow(dead_code)]
    source: Option<String>,
    design: RawDesign,
    factor: Vec<RawFactor>,
    categorical: Option<RawCategorical>,
    simulator: toml::Table,
    #[serde(default)]
    criteria: RawCriteria,
    response: Vec<RawResponse>,
    #[serde(default)]
    analysis: RawAnalysis,
    #[serde(default)]
    reference: Vec<RawReference>,
    #[serde(default)]
    report: RawReport,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawReference {
    kind: String,
    quantity: Quantity,
    wheel: String,
    level: Option<String>,
    value: f64,
    source: String,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct RawReport {
    contour_quantity: Option<Quantity>,
    contour_wheel: Option<String>,
    contour_axes: Option<[String; 2]>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawDesign {
    kind: String,
    alpha: Option<toml::Value>,
    placement: Option<String>,
    center_points: Option<i64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFactor {
    name: String,
    #[serde(default)]
    unit: String,
    #[serde(default)]
    description: String,
    low: f64,
    high: f64,
    drives: String,
    simulator_scale: Option<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawCategorical {
    name: String,
    levels: Vec<String>,
    drives: String,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawEmbedded {
    kind: String,
    vehicle: String,
    layout: String,
    #[serde(default = "none")]
    irregularity: String,
    #[serde(default)]
    seed: u64,
    scale: Option<f64>,
    band_m: Option<[f64; 2]>,
    step_ms: Option<f64>,
    sample_hz: Option<f64>,
    fade_in_m: Option<f64>,
    speed_kmh: Option<f64>,
    #[serde(default)]
    set: Vec<String>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawCommand {
    kind: String,
    command: String,
    static_load_n: f64,
    speed_kmh: Option<f64>,
}

fn none() -> String {
    "none".to_owned()
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct RawCriteria {
    order: Option<i64>,
    cutoff_hz: Option<f64>,
    grid_m: Option<f64>,
    window_m: Option<f64>,
    step_m: Option<f64>,
    section_m: Option<[f64; 2]>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawResponse {
    quantity: Quantity,
    wheels: Vec<String>,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct RawAnalysis {
    p_enter: Option<f64>,
    p_remove: Option<f64>,
    hierarchy: Option<bool>,
    significance: Option<f64>,
}

/// Wheel names a response can list: 1L … 9R.
fn is_wheel(name: &str) -> bool {
    let b = name.as_bytes();
    b.len() == 2 && (b'1'..=b'9').contains(&b[0]) && (b[1] == b'L' || b[1] == b'R')
}

impl Study {
    /// Reads and checks a study file.
    ///
    /// # Errors
    /// [`StudyError::File`] for an unreadable or unparsable file; [`StudyError::Invalid`]
    /// naming the key of a bad value (a range with low ≥ high, an unknown drive, a placeholder
    /// the command lacks, a wheel name, a p-value outside (0, 1) …).
    pub fn read(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| StudyError::io(path, e))?;
        Self::parse(&text, path)
    }

    /// Parses and checks a study file's text; `path` names it and anchors relative paths.
    ///
    /// # Errors
    /// As [`Study::read`].
    pub fn parse(text: &str, path: &Path) -> Result<Self> {
        let file = path.display().to_string();
        let raw: RawStudy = toml::from_str(text).map_err(|e| StudyError::File {
            path: file.clone(),
            message: e.to_string(),
        })?;
        let bad = |key: String, message: String| StudyError::Invalid {
            file: file.clone(),
            key,
            message,
        };
        let base = path.parent().unwrap_or_else(|| Path::new("."));
        // A positive value with a default, or an error naming `key`.
        let positive = |key: &str, v: Option<f64>, default: f64| -> Result<f64> {
            let v = v.unwrap_or(default);
            if v.is_finite() && v > 0.0 {
                Ok(v)
            } else {
                Err(bad(key.to_owned(), format!("must be > 0, got {v}")))
            }
        };
        // The design.
        let k = raw.factor.len();
        let center_points = match raw.design.center_points {
            None => 1,
            Some(n) => usize::try_from(n).map_err(|_| {
                bad(
                    "design.center_points".into(),
                    format!("must be ≥ 0, got {n}"),
                )
            })?,
        };
        let design = match raw.design.kind.as_str() {
            "ccd" => {
                let alpha = match &raw.design.alpha {
                    None => Alpha::Rotatable,
                    Some(toml::Value::String(s)) => match s.as_str() {
                        "rotatable" => Alpha::Rotatable,
                        "orthogonal" => Alpha::Orthogonal,
                        "face-centred" => Alpha::FaceCentred,
                        "spherical" => Alpha::Spherical,
                        other => {
                            return Err(bad(
                                "design.alpha".into(),
                                format!(
                                    "expected rotatable, orthogonal, face-centred, spherical or a number, got '{other}'"
                                ),
                            ));
                        }
                    },
                    Some(toml::Value::Float(a)) => Alpha::Value(*a),
                    #[allow(clippy::cast_precision_loss)]
                    Some(toml::Value::Integer(a)) => Alpha::Value(*a as f64),
                    Some(other) => {
                        return Err(bad(
                            "design.alpha".into(),
                            format!("expected a name or a number, got {other}"),
                        ));
                    }
                };
                let placement = match raw.design.placement.as_deref() {
                    None | Some("circumscribed") => Placement::Circumscribed,
                    Some("inscribed") => Placement::Inscribed,
                    Some(other) => {
                        return Err(bad(
                            "design.placement".into(),
                            format!("expected circumscribed or inscribed, got '{other}'"),
                        ));
                    }
                };
                Design::central_composite(k, alpha, placement, center_points)
            }
            "box-behnken" => Design::box_behnken(k, center_points),
            "full-factorial" => Design::full_factorial(k, center_points),
            other => {
                return Err(bad(
                    "design.kind".into(),
                    format!("expected ccd, box-behnken or full-factorial, got '{other}'"),
                ));
            }
        }
        .map_err(|e| bad("design".into(), format!("{e} (with {k} factors)")))?;
        let extreme = design.extreme();
        // Factors.
        let mut factors = Vec::with_capacity(k);
        for (i, f) in raw.factor.iter().enumerate() {
            let key = |name: &str| format!("factor[{i}].{name}");
            if !is_name(&f.name) {
                return Err(bad(
                    key("name"),
                    format!(
                        "must be letters, digits and _ (a placeholder), got '{}'",
                        f.name
                    ),
                ));
            }
            if factors.iter().any(|g: &Factor| g.name == f.name) {
                return Err(bad(key("name"), format!("'{}' is given twice", f.name)));
            }
            let coding = FactorCoding::new(f.low, f.high, extreme)
                .map_err(|e| bad(key("low/high"), e.to_string()))?;
            let drive = match f.drives.as_str() {
                "cargo-offset-m" => Drive::CargoOffset,
                "braking-torque-nm" => Drive::BrakingTorque,
                "speed-kmh" => Drive::Speed,
                "placeholder" => Drive::Placeholder,
                other => match other.strip_prefix("set:") {
                    Some(p) if !p.is_empty() => Drive::Set(p.to_owned()),
                    _ => {
                        return Err(bad(
                            key("drives"),
                            format!(
                                "expected cargo-offset-m, braking-torque-nm, speed-kmh, set:PATH or placeholder, got '{other}'"
                            ),
                        ));
                    }
                },
            };
            if drive != Drive::Placeholder
                && !matches!(drive, Drive::Set(_))
                && factors.iter().any(|g: &Factor| g.drive == drive)
            {
                return Err(bad(
                    key("drives"),
                    format!("'{}' is driven by another factor already", f.drives),
                ));
            }
            let scale = f.simulator_scale.unwrap_or(1.0);
            if !(scale.is_finite() && scale != 0.0) {
                return Err(bad(
                    key("simulator_scale"),
                    format!("must be finite and non-zero, got {scale}"),
                ));
            }
            if drive == Drive::Speed && f.low <= 0.0 {
                return Err(bad(
                    key("low"),
                    format!("a speed must be > 0 km/h over the range, got {}", f.low),
                ));
            }
            factors.push(Factor {
                name: f.name.clone(),
                unit: f.unit.clone(),
                description: f.description.clone(),
                coding,
                drive,
                simulator_scale: scale,
            });
        }
        // The categorical factor.
        let categorical = match &raw.categorical {
            None => None,
            Some(c) => {
                if !is_name(&c.name) || factors.iter().any(|f| f.name == c.name) {
                    return Err(bad(
                        "categorical.name".into(),
                        format!(
                            "must be a new name of letters, digits and _, got '{}'",
                            c.name
                        ),
                    ));
                }
                if c.levels.is_empty() {
                    return Err(bad("categorical.levels".into(), "give at least one".into()));
                }
                for (i, l) in c.levels.iter().enumerate() {
                    if !is_name(l) || c.levels[..i].contains(l) {
                        return Err(bad(
                            format!("categorical.levels[{i}]"),
                            format!("must be a distinct name of letters, digits and _, got '{l}'"),
                        ));
                    }
                }
                let lenoir_failure = match c.drives.as_str() {
                    "lenoir-failure" => true,
                    "placeholder" => false,
                    other => {
                        return Err(bad(
                            "categorical.drives".into(),
                            format!("expected lenoir-failure or placeholder, got '{other}'"),
                        ));
                    }
                };
                if lenoir_failure {
                    for (i, l) in c.levels.iter().enumerate() {
                        let wheel = l.strip_prefix('W').unwrap_or("");
                        if l != "none" && !is_wheel(wheel) {
                            return Err(bad(
                                format!("categorical.levels[{i}]"),
                                format!("a Lenoir failure is none or W1L … W4R, got '{l}'"),
                            ));
                        }
                    }
                }
                Some(Categorical {
                    name: c.name.clone(),
                    levels: c.levels.clone(),
                    lenoir_failure,
                })
            }
        };
        let speed_driven = factors.iter().any(|f| f.drive == Drive::Speed);
        let speed_of = |key: &str, kmh: Option<f64>| -> Result<Option<f64>> {
            match (kmh, speed_driven) {
                (Some(_), true) => Err(bad(
                    key.into(),
                    "a factor drives the speed already; leave this out".into(),
                )),
                (None, true) => Ok(None),
                (Some(v), false) if v.is_finite() && v > 0.0 => Ok(Some(v / 3.6)),
                (Some(v), false) => Err(bad(key.into(), format!("must be > 0 km/h, got {v}"))),
                (None, false) => Err(bad(
                    key.into(),
                    "no factor drives the speed: give it here".into(),
                )),
            }
        };
        // The simulator.
        let kind = raw
            .simulator
            .get("kind")
            .and_then(toml::Value::as_str)
            .unwrap_or("")
            .to_owned();
        let table = toml::Value::Table(raw.simulator.clone());
        let simulator = match kind.as_str() {
            "embedded" => {
                let s: RawEmbedded = table
                    .try_into()
                    .map_err(|e| bad("simulator".into(), e.to_string()))?;
                debug_assert_eq!(s.kind, "embedded");
                if factors.iter().any(|f| f.drive == Drive::Placeholder) {
                    return Err(bad(
                        "factor.drives".into(),
                        "a placeholder factor needs an external command (the embedded simulator would ignore it)".into(),
                    ));
                }
                if categorical.as_ref().is_some_and(|c| !c.lenoir_failure) {
                    return Err(bad(
                        "categorical.drives".into(),
                        "a placeholder level needs an external command".into(),
                    ));
                }
                let positive =
                    |key: &str, v, default| positive(&format!("simulator.{key}"), v, default);
                let band = s.band_m.unwrap_or([1.0, 150.0]);
                if !(band[0] > 0.0 && band[0] < band[1] && band[1].is_finite()) {
                    return Err(bad(
                        "simulator.band_m".into(),
                        format!("must be 0 < shortest < longest, got {band:?}"),
                    ));
                }
                let fade_in = s.fade_in_m.unwrap_or(20.0);
                if !(fade_in.is_finite() && fade_in >= 0.0) {
                    return Err(bad(
                        "simulator.fade_in_m".into(),
                        format!("must be ≥ 0, got {fade_in}"),
                    ));
                }
                Simulator::Embedded(Embedded {
                    vehicle: base.join(&s.vehicle),
                    layout: base.join(&s.layout),
                    irregularity: s.irregularity,
                    seed: s.seed,
                    scale: positive("scale", s.scale, 1.0)?,
                    band: (band[0], band[1]),
                    step: positive("step_ms", s.step_ms, 0.5)? * 1e-3,
                    sample_rate: positive("sample_hz", s.sample_hz, 1000.0)?,
                    fade_in,
                    speed: speed_of("simulator.speed_kmh", s.speed_kmh)?,
                    set: s.set,
                })
            }
            "command" => {
                let s: RawCommand = table
                    .try_into()
                    .map_err(|e| bad("simulator".into(), e.to_string()))?;
                debug_assert_eq!(s.kind, "command");
                if !s.command.contains("{output}") {
                    return Err(bad(
                        "simulator.command".into(),
                        "must contain {output}, the forces CSV the command writes".into(),
                    ));
                }
                let known: Vec<&str> = factors
                    .iter()
                    .map(|f| f.name.as_str())
                    .chain(categorical.iter().map(|c| c.name.as_str()))
                    .chain(["id", "output", "dir"])
                    .collect();
                for p in placeholders(&s.command) {
                    if !known.contains(&p.as_str()) {
                        return Err(bad(
                            "simulator.command".into(),
                            format!("unknown placeholder {{{p}}} (known: {})", known.join(", ")),
                        ));
                    }
                }
                if !(s.static_load_n.is_finite() && s.static_load_n > 0.0) {
                    return Err(bad(
                        "simulator.static_load_n".into(),
                        format!("must be > 0 N, got {}", s.static_load_n),
                    ));
                }
                Simulator::Command(Command {
                    template: s.command,
                    static_load: s.static_load_n,
                    // Needed only for a forces file without a distance column.
                    speed: match s.speed_kmh {
                        None => None,
                        kmh => speed_of("simulator.speed_kmh", kmh)?,
                    },
                })
            }
            other => {
                return Err(bad(
                    "simulator.kind".into(),
                    format!("expected embedded or command, got '{other}'"),
                ));
            }
        };
        // Criteria.
        let c = &raw.criteria;
        let positive = |key: &str, v, default| positive(&format!("criteria.{key}"), v, default);
        let order = match c.order {
            None => 4,
            Some(n) if (1..=8).contains(&n) => usize::try_from(n).unwrap_or(4),
            Some(n) => {
                return Err(bad(
                    "criteria.order".into(),
                    format!("must be 1 … 8, got {n}"),
                ));
            }
        };
        let section = match c.section_m {
            None => None,
            Some([a, b]) if a.is_finite() && b.is_finite() && a < b => Some((a, b)),
            Some(s) => {
                return Err(bad(
                    "criteria.section_m".into(),
                    format!("must be [FROM, TO] with FROM < TO, got {s:?}"),
                ));
            }
        };
        let criteria = CriteriaSettings {
            order,
            cutoff: positive("cutoff_hz", c.cutoff_hz, 20.0)?,
            grid: positive("grid_m", c.grid_m, 0.05)?,
            window: positive("window_m", c.window_m, 2.0)?,
            step: positive("step_m", c.step_m, 0.5)?,
            section,
        };
        // Responses.
        if raw.response.is_empty() {
            return Err(bad("response".into(), "give at least one".into()));
        }
        let mut responses = Vec::new();
        for (i, r) in raw.response.iter().enumerate() {
            if r.wheels.is_empty() {
                return Err(bad(
                    format!("response[{i}].wheels"),
                    "give at least one".into(),
                ));
            }
            for (j, w) in r.wheels.iter().enumerate() {
                if !is_wheel(w) || r.wheels[..j].contains(w) {
                    return Err(bad(
                        format!("response[{i}].wheels[{j}]"),
                        format!("must be a distinct wheel 1L … 9R, got '{w}'"),
                    ));
                }
            }
            responses.push(Response {
                quantity: r.quantity,
                wheels: r.wheels.clone(),
            });
        }
        // Analysis.
        let a = &raw.analysis;
        let probability = |key: &str, v: Option<f64>, default: f64| -> Result<f64> {
            let v = v.unwrap_or(default);
            if v > 0.0 && v < 1.0 {
                Ok(v)
            } else {
                Err(bad(
                    format!("analysis.{key}"),
                    format!("must be in (0, 1), got {v}"),
                ))
            }
        };
        let analysis = Analysis {
            p_enter: probability("p_enter", a.p_enter, 0.05)?,
            p_remove: probability("p_remove", a.p_remove, 0.10)?,
            hierarchy: a.hierarchy.unwrap_or(false),
            significance: probability("significance", a.significance, 0.05)?,
        };
        if analysis.p_enter > analysis.p_remove {
            return Err(bad(
                "analysis.p_enter".into(),
                format!(
                    "must not exceed p_remove ({}), got {} (the selection could cycle)",
                    analysis.p_remove, analysis.p_enter
                ),
            ));
        }
        // References.
        let mut references = Vec::new();
        for (i, r) in raw.reference.iter().enumerate() {
            let key = |k: &str| format!("reference[{i}].{k}");
            let kind = match r.kind.as_str() {
                "maximum" => ReferenceKind::Maximum,
                "verified" => ReferenceKind::Verified,
                other => {
                    return Err(bad(
                        key("kind"),
                        format!("expected maximum or verified, got '{other}'"),
                    ));
                }
            };
            if !responses
                .iter()
                .any(|x| x.quantity == r.quantity && x.wheels.contains(&r.wheel))
            {
                return Err(bad(
                    key("wheel"),
                    format!(
                        "{} on '{}' is not a response of the study",
                        r.quantity.key(),
                        r.wheel
                    ),
                ));
            }
            let known = match &categorical {
                None => r.level.is_none(),
                Some(c) => r.level.as_ref().is_some_and(|l| c.levels.contains(l)),
            };
            if !known {
                return Err(bad(
                    key("level"),
                    format!("{:?} is not a level of the study", r.level),
                ));
            }
            if !r.value.is_finite() {
                return Err(bad(
                    key("value"),
                    format!("must be finite, got {}", r.value),
                ));
            }
            references.push(Reference {
                kind,
                quantity: r.quantity,
                wheel: r.wheel.clone(),
                level: r.level.clone(),
                value: r.value,
                source: r.source.clone(),
            });
        }
        // The report's contours: by default the first response's first wheel over the first
        // and the last factor.
        let report = &raw.report;
        let quantity = report.contour_quantity.unwrap_or(responses[0].quantity);
        let wheel = report
            .contour_wheel
            .clone()
            .unwrap_or_else(|| responses[0].wheels[0].clone());
        if !responses
            .iter()
            .any(|x| x.quantity == quantity && x.wheels.contains(&wheel))
        {
            return Err(bad(
                "report.contour_wheel".into(),
                format!(
                    "{} on '{wheel}' is not a response of the study",
                    quantity.key()
                ),
            ));
        }
        let axes = match &report.contour_axes {
            None => (0, factors.len() - 1),
            Some([a, b]) => {
                let find = |n: &String| {
                    factors.iter().position(|f| f.name == *n).ok_or_else(|| {
                        bad(
                            "report.contour_axes".into(),
                            format!("'{n}' is not a factor"),
                        )
                    })
                };
                let (i, j) = (find(a)?, find(b)?);
                if i == j {
                    return Err(bad(
                        "report.contour_axes".into(),
                        "the two axes must be different factors".into(),
                    ));
                }
                (i, j)
            }
        };
        Ok(Self {
            references,
            contour: ContourSpec {
                quantity,
                wheel,
                axes,
            },
            name: raw.name,
            path: path.to_path_buf(),
            design,
            factors,
            categorical,
            simulator,
            criteria,
            responses,
            analysis,
        })
    }

    /// The levels the design is replicated over (one unnamed level without a categorical
    /// factor).
    pub fn levels(&self) -> Vec<Option<String>> {
        match &self.categorical {
            None => vec![None],
            Some(c) => c.levels.iter().cloned().map(Some).collect(),
        }
    }
}

/// A name usable as a placeholder and in a run id: letters, digits, `_`, `-`.
fn is_name(s: &str) -> bool {
    !s.is_empty()
        && s.chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
}

/// The `{names}` of a template.
pub(crate) fn placeholders(template: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut rest = template;
    while let Some(open) = rest.find('{') {
        let after = &rest[open + 1..];
        let Some(close) = after.find('}') else { break };
        out.push(after[..close].to_owned());
        rest = &after[close + 1..];
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    const MINIMAL: &str = r#"
name = "t"
[design]
kind = "ccd"
[[factor]]
name = "a"
low = -1.0
high = 1.0
drives = "cargo-offset-m"
[[factor]]
name = "v"
low = 90.0
high = 110.0
drives = "speed-kmh"
[simulator]
kind = "embedded"
vehicle = "v.toml"
layout = "l.toml"
[[response]]
quantity = "y_over_q"
wheels = ["1R"]
"#;

    fn parse(text: &str) -> Result<Study> {
        Study::parse(text, Path::new("dir/study.toml"))
    }

    #[test]
    fn a_minimal_study_takes_the_papers_defaults() {
        let s = parse(MINIMAL).expect("parses");
        assert_eq!(s.design.runs().len(), 9);
        assert_eq!(s.levels(), vec![None]);
        assert!((s.criteria.cutoff - 20.0).abs() < 1e-15);
        assert!((s.criteria.window - 2.0).abs() < 1e-15);
        let Simulator::Embedded(e) = &s.simulator else {
            panic!("embedded")
        };
        assert_eq!(e.vehicle, Path::new("dir/v.toml"));
        assert!((e.step - 5e-4).abs() < 1e-15);
        // Natural low/high at ±α (√2 for k = 2, rotatable).
        let x = s.factors[1].coding.to_natural(2_f64.sqrt()).expect("coded");
        assert!((x - 110.0).abs() < 1e-12, "{x}");
    }

    #[test]
    fn bad_values_are_named_by_key() {
        for (from, to, key) in [
            ("high = 1.0\n", "high = -2.0\n", "factor[0].low/high"),
            ("kind = \"ccd\"", "kind = \"lhs\"", "design.kind"),
            (
                "drives = \"cargo-offset-m\"",
                "drives = \"mass\"",
                "factor[0].drives",
            ),
            (
                "drives = \"cargo-offset-m\"",
                "drives = \"speed-kmh\"",
                "factor[0].low",
            ),
            (
                "wheels = [\"1R\"]",
                "wheels = [\"1X\"]",
                "response[0].wheels[0]",
            ),
            (
                "kind = \"embedded\"",
                "kind = \"vampire\"",
                "simulator.kind",
            ),
        ] {
            let text = MINIMAL.replacen(from, to, 1);
            match parse(&text) {
                Err(StudyError::Invalid {
                    key: k, message, ..
                }) => {
                    assert_eq!(k, key, "{message}");
                }
                other => panic!("{to}: {other:?}"),
            }
        }
    }

    #[test]
    fn a_command_must_write_its_output_and_know_its_placeholders() {
        let command = MINIMAL.replace(
            "kind = \"embedded\"\nvehicle = \"v.toml\"\nlayout = \"l.toml\"",
            "kind = \"command\"\nstatic_load_n = 87628.0\ncommand = \"sim --a {a} --v {v} --out {output} --x {nope}\"",
        );
        let Err(StudyError::Invalid { key, message, .. }) = parse(&command) else {
            panic!("must fail")
        };
        assert_eq!(key, "simulator.command");
        assert!(message.contains("{nope}"), "{message}");
        let ok = command.replace(" --x {nope}", "");
        assert!(matches!(
            parse(&ok).expect("parses").simulator,
            Simulator::Command(_)
        ));
        let no_output = ok.replace("{output}", "f.csv");
        assert!(parse(&no_output).is_err());
    }

    #[test]
    fn placeholders_are_found_in_order() {
        assert_eq!(
            placeholders("run {id} --o {output} {x}{y}"),
            ["id", "output", "x", "y"]
        );
    }
}
