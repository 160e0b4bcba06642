//! `raildyn criteria`: EN 14363 running-safety assessment of wheel–rail force channels from a CSV
//! file (`raildyn-criteria`, freight derailment paper §3.3). Also the CSV reader `raildyn filter`
//! shares.
//!
//! The CSV has a header row: `time` [s] and/or `distance` [m], then `Y_1L,Q_1L,…` [N]; cells are
//! plain numbers separated by commas. Speeds are given in km/h on the command line and converted
//! here, once.

use super::filter::LowPassArgs;
use anyhow::{Result, anyhow, bail};
use clap::{Args, ValueEnum};
use raildyn::criteria::{
    Assessed, Assessment, FilterMode, Limit, QuantileMethod, Run, Sampling, Settings, VehicleKind,
    WheelChannels, WheelId, WindowSettings,
};
use raildyn::io::NumericTable;
use raildyn::io::format::significant;
use serde_json::{Map, Value, json};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Source named for a Nadal limit.
const NADAL_SOURCE: &str =
    "Nadal (Y/Q)lim = (tan δ − μ)/(1 + μ·tan δ), freight paper eq. (2) (raildyn-contact)";

/// km/h → m/s.
const KMH: f64 = 1.0 / 3.6;

/// Options of `raildyn criteria`.
#[derive(Args)]
pub(crate) struct CriteriaArgs {
    /// CSV file: `time` [s] and/or `distance` [m], then `Y_1L,Q_1L,…` [N].
    #[arg(long, value_name = "FILE.csv")]
    input: PathBuf,
    /// Constant speed [km/h] (for a `time` column without `distance`, or a `distance` column
    /// without `time`, where it turns fc into a spatial cut-off).
    #[arg(long, value_name = "V", allow_negative_numbers = true)]
    speed_kmh: Option<f64>,
    /// Static wheel loads Q0 [N]: `1L=…,1R=…,…` for every wheel, or one VALUE for all.
    #[arg(long, value_name = "1L=Q0,…|VALUE", allow_negative_numbers = true)]
    static_load_n: String,
    #[command(flatten)]
    pub(crate) low_pass: LowPassArgs,
    /// Sliding-window length [m].
    #[arg(
        long,
        value_name = "M",
        default_value_t = 2.0,
        allow_negative_numbers = true
    )]
    window_m: f64,
    /// Window step [m].
    #[arg(
        long,
        value_name = "M",
        default_value_t = 0.5,
        allow_negative_numbers = true
    )]
    step_m: f64,
    /// Resampling grid [m].
    #[arg(
        long,
        value_name = "M",
        default_value_t = 0.05,
        allow_negative_numbers = true
    )]
    grid_m: f64,
    /// Section FROM:TO [m] the statistics are taken over (default: the whole run).
    #[arg(long, value_name = "FROM:TO", allow_hyphen_values = true)]
    section_m: Option<String>,
    /// Quantile estimator: inverted-cdf (1), hazen (5), weibull (6), linear (7), median-unbiased (8).
    #[arg(long, value_name = "METHOD", default_value = "linear")]
    quantile_method: String,
    /// Vehicle kind, for α of (ΣY)lim (wagon 0.85, passenger and locomotive 1).
    #[arg(long, value_enum, default_value_t = Kind::Wagon)]
    vehicle_kind: Kind,
    /// A user (Y/Q)lim instead of EN 14363's 0.8 (e.g. a Nadal value).
    #[arg(long, value_name = "LIMIT", allow_negative_numbers = true)]
    y_over_q_limit: Option<f64>,
    /// Nadal's (Y/Q)lim instead of 0.8: flange angle δ [degrees] (with --nadal-friction).
    #[arg(
        long,
        value_name = "DEG",
        allow_negative_numbers = true,
        requires = "nadal_friction",
        conflicts_with = "y_over_q_limit"
    )]
    nadal_flange_angle_deg: Option<f64>,
    /// Nadal's (Y/Q)lim: wheel–rail friction coefficient μ at the flange (with --nadal-flange-angle-deg).
    #[arg(
        long,
        value_name = "MU",
        allow_negative_numbers = true,
        requires = "nadal_flange_angle_deg"
    )]
    nadal_friction: Option<f64>,
    /// A user limit on ΔQ/Q0 (EN 14363 sets none for running).
    #[arg(long, value_name = "LIMIT", allow_negative_numbers = true)]
    delta_q_limit: Option<f64>,
    /// Draw the 2 m means of Y/Q and ΔQ/Q0 against distance, with the section and the
    /// percentiles, into an SVG file.
    #[arg(long, value_name = "FILE.svg")]
    plot: Option<PathBuf>,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
}

#[derive(Clone, Copy, ValueEnum)]
enum Kind {
    /// Freight wagon: α = 0.85.
    Wagon,
    /// Passenger vehicle: α = 1.
    Passenger,
    /// Locomotive: α = 1.
    Locomotive,
}

impl Kind {
    fn vehicle(self) -> VehicleKind {
        match self {
            Kind::Wagon => VehicleKind::Wagon,
            Kind::Passenger => VehicleKind::Passenger,
            Kind::Locomotive => VehicleKind::Locomotive,
        }
    }
    fn name(self) -> &'static str {
        match self {
            Kind::Wagon => "wagon",
            Kind::Passenger => "passenger",
            Kind::Locomotive => "locomotive",
        }
    }
}

/// Read a numeric CSV with a header row through raildyn's one CSV path; an error names the
/// option, the file, the line, the column and the value.
pub(crate) fn read_csv(option: &str, path: &Path) -> Result<NumericTable> {
    NumericTable::from_path(path).map_err(|e| anyhow!("{option}: {e}"))
}

fn static_loads(text: &str, wheels: &[WheelId]) -> Result<BTreeMap<WheelId, f64>> {
    let parse = |s: &str| -> Result<f64> {
        s.trim()
            .parse::<f64>()
            .map_err(|_| anyhow!("--static-load-n: '{}' is not a number", s.trim()))
    };
    if !text.contains('=') {
        let v = parse(text)?;
        return Ok(wheels.iter().map(|w| (*w, v)).collect());
    }
    let mut loads = BTreeMap::new();
    for item in text.split(',') {
        let (name, value) = item
            .split_once('=')
            .ok_or_else(|| anyhow!("--static-load-n: '{item}' is not WHEEL=VALUE"))?;
        let wheel = WheelId::parse(name).map_err(|e| anyhow!("--static-load-n: {e}"))?;
        if loads.insert(wheel, parse(value)?).is_some() {
            bail!("--static-load-n: wheel {wheel} is given twice");
        }
    }
    for w in wheels {
        if !loads.contains_key(w) {
            bail!(
                "--static-load-n: no static load for wheel {w} (give one per wheel, or one VALUE for all)"
            );
        }
    }
    if let Some(extra) = loads.keys().find(|k| !wheels.contains(k)) {
        bail!("--static-load-n: wheel {extra} has no Y_/Q_ channels in the input");
    }
    Ok(loads)
}

fn sampling(args: &CriteriaArgs, table: &NumericTable) -> Result<Sampling> {
    let speed = match args.speed_kmh {
        Some(v) if !(v.is_finite() && v > 0.0) => {
            bail!("--speed-kmh: speed must be finite and > 0 km/h, got {v}")
        }
        v => v.map(|v| v * KMH),
    };
    let input = |e: raildyn::criteria::CriteriaError| anyhow!("--input: {e}");
    match (table.get("time"), table.get("distance"), speed) {
        (Some(_), Some(_), Some(_)) => {
            bail!("--speed-kmh: the input has a distance column already; give one or the other")
        }
        (Some(t), Some(d), None) => Sampling::from_time_and_distance(t, d).map_err(input),
        (Some(t), None, Some(v)) => Sampling::from_time(t, v).map_err(input),
        (None, Some(d), Some(v)) => Sampling::from_distance(d, v).map_err(input),
        (Some(_), None, None) => {
            bail!("--speed-kmh: a time-sampled input without a distance column needs a speed")
        }
        (None, Some(_), None) => bail!(
            "--speed-kmh: a distance-sampled input needs the speed to turn the {} Hz cut-off into a spatial one",
            args.low_pass.cutoff_hz
        ),
        (None, None, _) => bail!("--input: the CSV needs a `time` [s] or `distance` [m] column"),
    }
}

/// A wheel's Y and Q columns as they are found.
type Pair = (Option<Vec<f64>>, Option<Vec<f64>>);

fn load_run(args: &CriteriaArgs) -> Result<Run> {
    let table = read_csv("--input", &args.input)?;
    let sampling = sampling(args, &table)?;
    let mut channels: BTreeMap<WheelId, Pair> = BTreeMap::new();
    let (names, columns) = table.into_numeric_columns();
    for (name, column) in names.iter().zip(columns) {
        if name == "time" || name == "distance" {
            continue;
        }
        let (kind, wheel) = name
            .split_once('_')
            .filter(|(k, _)| *k == "Y" || *k == "Q")
            .ok_or_else(|| {
                anyhow!("--input: column '{name}' is not time, distance, Y_<wheel> or Q_<wheel>")
            })?;
        let wheel = WheelId::parse(wheel).map_err(|e| anyhow!("--input: column '{name}': {e}"))?;
        let entry = channels.entry(wheel).or_default();
        if kind == "Y" {
            entry.0 = Some(column);
        } else {
            entry.1 = Some(column);
        }
    }
    let ids: Vec<WheelId> = channels.keys().copied().collect();
    let loads = static_loads(&args.static_load_n, &ids)?;
    let mut wheels = Vec::new();
    for (wheel, (y, q)) in channels {
        let (lateral, vertical) = match (y, q) {
            (Some(y), Some(q)) => (y, q),
            (Some(_), None) => bail!("--input: wheel {wheel}: Y_{wheel} has no Q_{wheel}"),
            (None, _) => bail!("--input: wheel {wheel}: Q_{wheel} has no Y_{wheel}"),
        };
        wheels.push(WheelChannels {
            wheel,
            lateral,
            vertical,
            static_load: loads[&wheel],
        });
    }
    Run::new(sampling, wheels).map_err(|e| match e {
        raildyn::criteria::CriteriaError::NonPositive { .. } => anyhow!("--static-load-n: {e}"),
        other => anyhow!("--input: {other}"),
    })
}

fn settings(args: &CriteriaArgs) -> Result<Settings> {
    let window = WindowSettings::new(args.grid_m, args.window_m, args.step_m)
        .map_err(|e| anyhow!("--window-m/--step-m/--grid-m: {e}"))?;
    let section = match &args.section_m {
        None => None,
        Some(s) => {
            let (a, b) = s
                .split_once(':')
                .ok_or_else(|| anyhow!("--section-m: expected FROM:TO in metres, got '{s}'"))?;
            let num = |x: &str| {
                x.trim()
                    .parse::<f64>()
                    .map_err(|_| anyhow!("--section-m: '{}' is not a number", x.trim()))
            };
            Some((num(a)?, num(b)?))
        }
    };
    let quantile = QuantileMethod::from_name(&args.quantile_method)
        .map_err(|e| anyhow!("--quantile-method: {e}"))?;
    let y_over_q_limit = match (
        args.y_over_q_limit,
        args.nadal_flange_angle_deg,
        args.nadal_friction,
    ) {
        (Some(v), _, _) => Limit::user(v).map_err(|e| anyhow!("--y-over-q-limit: {e}"))?,
        (None, Some(delta_deg), Some(mu)) => {
            // Degrees exist only here, at the edge: converted once.
            let value = raildyn::contact::nadal_limit(delta_deg.to_radians(), mu)
                .map_err(|e| anyhow!("--nadal-flange-angle-deg/--nadal-friction: {e}"))?;
            Limit::user_with_source(value, NADAL_SOURCE)
                .map_err(|e| anyhow!("--nadal-flange-angle-deg/--nadal-friction: {e}"))?
        }
        _ => Limit::en14363_y_over_q(),
    };
    let delta_q_limit = args
        .delta_q_limit
        .map(Limit::user)
        .transpose()
        .map_err(|e| anyhow!("--delta-q-limit: {e}"))?;
    Ok(Settings {
        order: args.low_pass.order,
        cutoff: args.low_pass.cutoff_hz,
        mode: if args.low_pass.causal {
            FilterMode::Causal
        } else {
            FilterMode::ZeroPhase
        },
        window,
        section,
        quantile,
        vehicle_kind: args.vehicle_kind.vehicle(),
        y_over_q_limit,
        delta_q_limit,
    })
}

/// Run `raildyn criteria`: the text or JSON to print.
pub(crate) fn run(args: &CriteriaArgs) -> Result<String> {
    let run = load_run(args)?;
    let settings = settings(args)?;
    let assessment = raildyn::criteria::assess(&run, &settings).map_err(|e| {
        use raildyn::criteria::CriteriaError as E;
        match e {
            E::InvalidFilterOrder(_) => anyhow!("--order: {e}"),
            E::CutoffAboveNyquist { .. } => anyhow!("--cutoff-hz: {e}"),
            E::NonPositive { name, .. } if name.contains("fc") => anyhow!("--cutoff-hz: {e}"),
            E::SectionOutsideData { .. } => anyhow!("--section-m: {e}"),
            other => anyhow!("--input: {other}"),
        }
    })?;
    if let Some(path) = &args.plot {
        let processed =
            raildyn::criteria::process(&run, &settings).map_err(|e| anyhow!("--plot: {e}"))?;
        let samples = raildyn::criteria::filtered_samples(&run, &settings)
            .map_err(|e| anyhow!("--plot: {e}"))?;
        super::criteria_plot::write(
            path,
            &processed,
            &samples,
            run.sampling().distance(),
            &assessment,
        )?;
    }
    let sample_rate = run.sampling().sample_rate();
    if args.json {
        let out = to_json(args, &settings, sample_rate, &assessment);
        return Ok(format!("{}\n", serde_json::to_string_pretty(&out)?));
    }
    Ok(text_report(args, &settings, sample_rate, &assessment))
}

fn stats_json(a: &Assessed, with_limit: bool) -> Value {
    let s = &a.statistics;
    let mut m = Map::new();
    m.insert("p99_85".into(), json!(s.p99_85));
    m.insert("p0_15".into(), json!(s.p0_15));
    m.insert("median".into(), json!(s.median));
    m.insert("max".into(), json!(s.max));
    m.insert("min".into(), json!(s.min));
    m.insert("windows".into(), json!(s.count));
    if with_limit {
        m.insert("value".into(), json!(a.value));
        m.insert("limit".into(), json!(a.limit.map(|l| l.value())));
        m.insert("limit_source".into(), json!(a.limit.map(|l| l.source())));
        m.insert("margin".into(), json!(a.margin));
        m.insert("passed".into(), json!(a.passed));
        m.insert("excluded_windows".into(), json!(a.excluded_windows));
    }
    Value::Object(m)
}

fn to_json(args: &CriteriaArgs, s: &Settings, sample_rate: f64, a: &Assessment) -> Value {
    let mut wheels = Map::new();
    for w in &a.wheels {
        wheels.insert(
            w.wheel.to_string(),
            json!({
                "static_load_n": w.static_load,
                "y_over_q": stats_json(&w.y_over_q, true),
                "delta_q_over_q0": stats_json(&w.delta_q_over_q0, true),
                "q": stats_json(&w.q, false),
                "lift_events": w.lift_events,
                "lifted_samples": w.lifted_samples,
            }),
        );
    }
    let mut wheelsets = Map::new();
    for ws in &a.wheelsets {
        wheelsets.insert(
            ws.wheelset.to_string(),
            json!({
                "static_load_n": ws.static_load,
                "sum_y": stats_json(&ws.sum_y, true),
            }),
        );
    }
    json!({
        "settings": {
            "input": args.input.display().to_string(),
            "sample_rate_hz": sample_rate,
            "filter": "butterworth",
            "order": s.order,
            "cutoff_hz": s.cutoff,
            "mode": if s.mode == FilterMode::Causal { "causal" } else { "zero-phase" },
            "window_m": s.window.length(),
            "step_m": s.window.step(),
            "grid_m": s.window.grid(),
            "section_m": [a.section.0, a.section.1],
            "quantile_method": s.quantile.name(),
            "hyndman_fan_type": s.quantile.hyndman_fan_type(),
            "upper_probability": raildyn::criteria::stats::UPPER_PROBABILITY,
            "lower_probability": raildyn::criteria::stats::LOWER_PROBABILITY,
            "vehicle_kind": args.vehicle_kind.name(),
            "y_over_q_limit": s.y_over_q_limit.value(),
            "y_over_q_limit_source": s.y_over_q_limit.source(),
            "delta_q_limit": s.delta_q_limit.map(|l| l.value()),
        },
        "windows": a.windows,
        "wheels": wheels,
        "wheelsets": wheelsets,
        "passed": a.passed,
    })
}

fn verdict(p: Option<bool>) -> &'static str {
    match p {
        Some(true) => "pass",
        Some(false) => "FAIL",
        None => "-",
    }
}

fn opt(v: Option<f64>) -> String {
    v.map_or_else(|| "-".into(), significant)
}

fn text_report(args: &CriteriaArgs, s: &Settings, sample_rate: f64, a: &Assessment) -> String {
    use std::fmt::Write as _;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "EN 14363 assessment of {}: Butterworth N = {}, fc = {} Hz, {} at fs = {} Hz; \
         {} m windows every {} m (grid {} m); section {} m to {} m ({} windows); \
         percentiles {} (Hyndman–Fan type {}); {}",
        args.input.display(),
        s.order,
        significant(s.cutoff),
        if s.mode == FilterMode::Causal {
            "causal"
        } else {
            "zero phase"
        },
        significant(sample_rate),
        significant(s.window.length()),
        significant(s.window.step()),
        significant(s.window.grid()),
        significant(a.section.0),
        significant(a.section.1),
        a.windows,
        s.quantile.name(),
        s.quantile.hyndman_fan_type(),
        args.vehicle_kind.name()
    );
    let _ = writeln!(
        out,
        "\n{:<5}  {:>10}  {:>10}  {:>10}  {:>8}  {:>9}  {:<6}  {:>12}  {:>12}  {:>10}  {:>5}",
        "wheel",
        "Y/Q p99.85",
        "Y/Q max",
        "limit",
        "margin",
        "",
        "",
        "ΔQ/Q0 p99.85",
        "Q p99.85 [N]",
        "Q0 [N]",
        "lifts"
    );
    for w in &a.wheels {
        let y = &w.y_over_q;
        let _ = writeln!(
            out,
            "{:<5}  {:>10}  {:>10}  {:>10}  {:>10}  {:<6}  {:>12}  {:>12}  {:>10}  {:>5}",
            w.wheel.to_string(),
            significant(y.statistics.p99_85),
            significant(y.statistics.max),
            opt(y.limit.map(|l| l.value())),
            opt(y.margin),
            verdict(y.passed),
            significant(w.delta_q_over_q0.statistics.p99_85),
            significant(w.q.statistics.p99_85),
            significant(w.static_load),
            w.lift_events
        );
    }
    let _ = writeln!(
        out,
        "\n{:<8}  {:>12}  {:>12}  {:>12}  {:>12}  {:<6}",
        "wheelset", "ΣY p99.85 [N]", "ΣY p0.15 [N]", "limit [N]", "margin [N]", ""
    );
    for ws in &a.wheelsets {
        let sy = &ws.sum_y;
        let _ = writeln!(
            out,
            "{:<8}  {:>12}  {:>12}  {:>12}  {:>12}  {:<6}",
            ws.wheelset,
            significant(sy.statistics.p99_85),
            significant(sy.statistics.p0_15),
            opt(sy.limit.map(|l| l.value())),
            opt(sy.margin),
            verdict(sy.passed)
        );
    }
    let _ = writeln!(
        out,
        "\nlimits: {}; {}; ΔQ/Q0: {}",
        s.y_over_q_limit.source(),
        raildyn::criteria::limits::SUM_Y_SOURCE,
        s.delta_q_limit.map_or_else(
            || "no EN 14363 running limit".to_owned(),
            |l| format!("{} (user)", significant(l.value()))
        )
    );
    let _ = writeln!(out, "overall: {}", if a.passed { "pass" } else { "FAIL" });
    out
}
