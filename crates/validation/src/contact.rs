//! Evaluators of `raildyn-contact` cases: Hertz (CONTACT examples), Kalker's table, Nadal, the
//! S1002 flange angle, the cone identity and the EN 15302 conicity cases.

use raildyn_contact::conicity::{ConicityMethod, DeltaRTable, conicity_curve};
use raildyn_contact::geometry::{RollModel, WheelsetTrack, WheelsetTrackSpec};
use raildyn_contact::hertz::hertz as solve_hertz;
use raildyn_contact::kalker::kalker_coefficients;
use raildyn_contact::profile::{Profile, RailProfile, WheelProfile, s1002_wheel};
use raildyn_contact::{ElasticMaterial, combined, nadal_limit};
use std::collections::HashMap;
use std::sync::{Mutex, OnceLock};

/// Lateral range of the Δr sweep of a conicity case [m] (EN 15302 amplitudes reach 7.5 mm).
const SWEEP_HALF_RANGE: f64 = 0.010;
/// Points of the sweep: 0.01 mm steps.
const SWEEP_POINTS: usize = 2001;

fn err(e: impl std::fmt::Display) -> String {
    e.to_string()
}

/// A Hertz output of two identical bodies.
pub(super) fn hertz(
    load: f64,
    curvature_rolling: f64,
    curvature_lateral: f64,
    youngs_modulus: f64,
    poisson_ratio: f64,
    output: &str,
) -> Result<f64, String> {
    let m = ElasticMaterial::new(youngs_modulus, poisson_ratio).map_err(err)?;
    let pair = combined(&m, &m).map_err(err)?;
    let p = solve_hertz(load, curvature_rolling, curvature_lateral, &pair).map_err(err)?;
    match output {
        "a" => Ok(p.semi_axis_rolling()),
        "b" => Ok(p.semi_axis_lateral()),
        "max_pressure" => Ok(p.max_pressure()),
        "approach" => Ok(p.approach()),
        other => Err(format!(
            "unknown hertz output '{other}' (a, b, max_pressure, approach)"
        )),
    }
}

/// One of Kalker's coefficients.
pub(super) fn kalker(
    axis_ratio: f64,
    poisson_ratio: f64,
    coefficient: &str,
) -> Result<f64, String> {
    let c = kalker_coefficients(axis_ratio, poisson_ratio).map_err(err)?;
    match coefficient {
        "c11" => Ok(c.c11),
        "c22" => Ok(c.c22),
        "c23" => Ok(c.c23),
        "c33" => Ok(c.c33),
        other => Err(format!(
            "unknown kalker coefficient '{other}' (c11, c22, c23, c33)"
        )),
    }
}

/// Nadal's limit.
pub(super) fn nadal(flange_angle: f64, friction: f64) -> Result<f64, String> {
    nadal_limit(flange_angle, friction).map_err(err)
}

/// Flange angle of a built-in wheel.
pub(super) fn flange_angle(wheel: &str) -> Result<f64, String> {
    match wheel {
        "s1002" => Ok(s1002_wheel().map_err(err)?.flange_angle()),
        other => Err(format!("unknown built-in wheel '{other}' (s1002)")),
    }
}

fn method(name: &str) -> Result<ConicityMethod, String> {
    ConicityMethod::from_name(name)
        .ok_or_else(|| format!("unknown conicity method '{name}' (en15302, regression, harmonic)"))
}

/// The cone identity: Δr = 2λy on ±10 mm at 0.01 mm.
pub(super) fn cone_conicity(slope: f64, amplitude: f64, method_name: &str) -> Result<f64, String> {
    let y: Vec<f64> = (0..SWEEP_POINTS)
        .map(|i| -SWEEP_HALF_RANGE + 2.0 * SWEEP_HALF_RANGE * i as f64 / (SWEEP_POINTS - 1) as f64)
        .collect();
    let d = y.iter().map(|y| 2.0 * slope * y).collect();
    let table = DeltaRTable::new(y, d).map_err(err)?;
    let c = conicity_curve(&table, &[amplitude], method(method_name)?).map_err(err)?;
    Ok(c.points[0].tan_gamma_e)
}

/// A conicity case on profile files.
pub(super) struct TrackCase<'a> {
    /// Left wheel profile file.
    pub(super) wheel: &'a str,
    pub(super) right_wheel: &'a str,
    pub(super) rail: &'a str,
    pub(super) gauge: f64,
    pub(super) flange_back: f64,
    /// Left wheel radius [m].
    pub(super) wheel_radius: f64,
    pub(super) right_wheel_radius: f64,
    /// `solved` or `neglected`.
    pub(super) roll: &'a str,
    pub(super) amplitude: f64,
    pub(super) method: &'a str,
}

fn read_profile(name: &str) -> Result<Profile, String> {
    let path = super::fixtures().join(name);
    let text = std::fs::read_to_string(&path)
        .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    Profile::from_mm_text(&text).map_err(|e| format!("{}: {e}", path.display()))
}

/// Δr tables already built, by their inputs (a sweep, or a table file): the EN 15302 cases ask
/// 14 amplitudes of each.
type TableCache = Mutex<HashMap<String, DeltaRTable>>;

/// The cached table of `key`, or `build`'s, cached.
fn cached(
    key: String,
    build: impl FnOnce() -> Result<DeltaRTable, String>,
) -> Result<DeltaRTable, String> {
    static CACHE: OnceLock<TableCache> = OnceLock::new();
    let cache = CACHE.get_or_init(|| Mutex::new(HashMap::new()));
    if let Some(t) = cache.lock().map_err(err)?.get(&key) {
        return Ok(t.clone());
    }
    let table = build()?;
    cache.lock().map_err(err)?.insert(key, table.clone());
    Ok(table)
}

fn sweep(case: &TrackCase<'_>) -> Result<DeltaRTable, String> {
    let key = format!(
        "{}|{}|{}|{}|{}|{}|{}|{}",
        case.wheel,
        case.right_wheel,
        case.rail,
        case.gauge,
        case.flange_back,
        case.wheel_radius,
        case.right_wheel_radius,
        case.roll
    );
    cached(key, || sweep_uncached(case))
}

fn sweep_uncached(case: &TrackCase<'_>) -> Result<DeltaRTable, String> {
    let roll = RollModel::from_name(case.roll)
        .ok_or_else(|| format!("unknown roll model '{}' (solved, neglected)", case.roll))?;
    let left = WheelProfile::new(read_profile(case.wheel)?).map_err(err)?;
    let right = WheelProfile::new(read_profile(case.right_wheel)?).map_err(err)?;
    let rail = RailProfile::in_track_frame(read_profile(case.rail)?).map_err(err)?;
    let track = WheelsetTrack::new(&WheelsetTrackSpec {
        left_wheel: &left,
        right_wheel: &right,
        left_rail: &rail,
        right_rail: &rail,
        gauge: case.gauge,
        flange_back: case.flange_back,
        left_radius: case.wheel_radius,
        right_radius: case.right_wheel_radius,
    })
    .map_err(err)?
    .with_roll_model(roll);
    let points = track
        .sweep(-SWEEP_HALF_RANGE, SWEEP_HALF_RANGE, SWEEP_POINTS)
        .map_err(err)?;
    DeltaRTable::from_geometry(&points).map_err(err)
}

/// tan γe of a wheelset on track from profile files.
pub(super) fn conicity(case: &TrackCase<'_>) -> Result<f64, String> {
    let table = sweep(case)?;
    let c = conicity_curve(&table, &[case.amplitude], method(case.method)?).map_err(err)?;
    Ok(c.points[0].tan_gamma_e)
}

/// tan γe from a Δr table file (`y_mm,delta_r_mm`) under `fixtures/`.
pub(super) fn table_conicity(file: &str, amplitude: f64, method_name: &str) -> Result<f64, String> {
    let table = cached(format!("table|{file}"), || {
        let path = super::fixtures().join(file);
        DeltaRTable::read_csv_mm(&path).map_err(|e| e.to_string())
    })?;
    let c = conicity_curve(&table, &[amplitude], method(method_name)?).map_err(err)?;
    Ok(c.points[0].tan_gamma_e)
}
