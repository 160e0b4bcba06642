//! Evaluators of `raildyn-criteria` cases (EN 14363 processing, freight derailment paper §3):
//! the filter against scipy and against its closed-form gain, quantile definitions, window means
//! of ramps and steps, the chain on synthetic runs, and the paper's processing settings.
//!
//! The case inputs are SI (Hz, m, m/s, N); each `kind` is one struct here, read from
//! `fixtures/cases/criteria-en14363.toml`.

use raildyn_criteria::{
    Butterworth, FilterMode, QuantileMethod, Resampler, Run, Sampling, Settings, VehicleKind,
    WheelChannels, WheelId, WindowSettings, Windowed, assess, sliding_means,
    stats::UPPER_PROBABILITY, sum_y_limit,
};
use serde::Deserialize;
use std::f64::consts::PI;

fn text(e: impl std::fmt::Display) -> String {
    e.to_string()
}

/// `criteria-butter-sos`: the largest absolute difference between raildyn's sections and
/// scipy's `butter(N, fc, fs=fs, output="sos")` (printed by
/// `fixtures/criteria/make_scipy_reference.py`).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ButterSosCase {
    /// Order N [-].
    pub order: usize,
    /// Cut-off fc [Hz].
    pub cutoff_hz: f64,
    /// Sample rate fs [Hz].
    pub sample_rate_hz: f64,
    /// scipy's sections, rows `[b0, b1, b2, a0, a1, a2]`.
    pub scipy: Vec<[f64; 6]>,
}

/// max |sos − scipy| [-].
pub(super) fn butter_sos(c: &ButterSosCase) -> Result<f64, String> {
    let filter = Butterworth::new(c.order, c.cutoff_hz, c.sample_rate_hz).map_err(text)?;
    if filter.sections().len() != c.scipy.len() {
        return Err(format!(
            "{} sections, scipy has {}",
            filter.sections().len(),
            c.scipy.len()
        ));
    }
    Ok(filter
        .sections()
        .iter()
        .zip(&c.scipy)
        .flat_map(|(a, b)| a.iter().zip(b).map(|(x, y)| (x - y).abs()))
        .fold(0.0, f64::max))
}

/// `criteria-sinusoid-gain`: a unit sinusoid of f [Hz] sampled at fs for 20 s, filtered; the
/// amplitude of the output over the middle 10 s by projection on sin and cos (whole periods).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SinusoidGainCase {
    /// Order N [-].
    pub order: usize,
    /// Cut-off fc [Hz].
    pub cutoff_hz: f64,
    /// Sample rate fs [Hz].
    pub sample_rate_hz: f64,
    /// Frequency of the sinusoid f [Hz]; f·10 s must be whole periods.
    pub frequency_hz: f64,
    /// `"zero-phase"` or `"causal"`.
    pub mode: String,
}

/// Output amplitude / input amplitude [-].
pub(super) fn sinusoid_gain(c: &SinusoidGainCase) -> Result<f64, String> {
    let filter = Butterworth::new(c.order, c.cutoff_hz, c.sample_rate_hz).map_err(text)?;
    let mode = match c.mode.as_str() {
        "zero-phase" => FilterMode::ZeroPhase,
        "causal" => FilterMode::Causal,
        other => return Err(format!("mode must be zero-phase or causal, got '{other}'")),
    };
    let fs = c.sample_rate_hz;
    let n = (20.0 * fs).round() as usize;
    let omega = 2.0 * PI * c.frequency_hz / fs;
    let x: Vec<f64> = (0..n).map(|i| (omega * i as f64).sin()).collect();
    let y = filter.apply(&x, mode).map_err(text)?;
    let (start, len) = (n / 4, n / 2);
    let (mut a, mut b) = (0.0, 0.0);
    for (i, v) in y.iter().enumerate().skip(start).take(len) {
        a += v * (omega * i as f64).sin();
        b += v * (omega * i as f64).cos();
    }
    Ok(2.0 / len as f64 * a.hypot(b))
}

/// `criteria-quantile`: the p-quantile of a sample by a named Hyndman–Fan method.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct QuantileCase {
    /// The sample.
    pub sample: Vec<f64>,
    /// Probability p [-].
    pub probability: f64,
    /// Method name (`linear`, `hazen`, …, or the type number).
    pub method: String,
}

/// Q(p) in the sample's unit.
pub(super) fn quantile(c: &QuantileCase) -> Result<f64, String> {
    let method = QuantileMethod::from_name(&c.method).map_err(text)?;
    let mut x = c.sample.clone();
    raildyn_criteria::quantile(&mut x, c.probability, method).map_err(text)
}

/// `criteria-window-mean`: samples of a ramp `level + slope·s` or of a step (0 before `at_m`,
/// `level` from it) every `spacing_m` from `start_m` to `end_m`, resampled and windowed with the
/// default settings; the mean of the window centred at `centre_m`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WindowMeanCase {
    /// `"ramp"` or `"step"`.
    pub signal: String,
    /// Sample spacing [m].
    pub spacing_m: f64,
    /// First sample [m].
    pub start_m: f64,
    /// Last sample [m] (at most).
    pub end_m: f64,
    /// Ramp: value at s = 0; step: height.
    pub level: f64,
    /// Ramp slope [1/m] (ramp only).
    #[serde(default)]
    pub slope: f64,
    /// Step position [m] (step only).
    #[serde(default)]
    pub at_m: f64,
    /// The centre of the window to report [m].
    pub centre_m: f64,
}

/// The window mean, in the signal's unit.
pub(super) fn window_mean(c: &WindowMeanCase) -> Result<f64, String> {
    if !(c.spacing_m > 0.0 && c.end_m > c.start_m) {
        return Err("spacing_m must be > 0 and end_m > start_m".into());
    }
    let n = ((c.end_m - c.start_m) / c.spacing_m).floor() as usize + 1;
    let distance: Vec<f64> = (0..n).map(|i| c.start_m + c.spacing_m * i as f64).collect();
    let values: Vec<f64> = match c.signal.as_str() {
        "ramp" => distance.iter().map(|s| c.level + c.slope * s).collect(),
        "step" => distance
            .iter()
            .map(|&s| if s >= c.at_m { c.level } else { 0.0 })
            .collect(),
        other => return Err(format!("signal must be ramp or step, got '{other}'")),
    };
    let settings = WindowSettings::default();
    let resampler = Resampler::new(&distance, settings.grid()).map_err(text)?;
    let mut grid = Vec::new();
    resampler.resample_into(&values, &mut grid);
    let mut w = Windowed::default();
    sliding_means(&grid, resampler.first_index(), &settings, &mut w);
    w.centres
        .iter()
        .position(|x| (x - c.centre_m).abs() < 1e-9)
        .map(|k| w.means[k])
        .ok_or_else(|| format!("no window centred at {} m", c.centre_m))
}

/// `criteria-synthetic-run`: two wheelsets sampled in time at constant speed with
/// Q = q_mean + q_amplitude·sin(2π·s/wavelength) and Y = ratio·Q on every wheel; a statistic of
/// one wheel's quantity after the default chain.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SyntheticRunCase {
    /// Speed v [m/s].
    pub speed: f64,
    /// Sample rate fs [Hz].
    pub sample_rate_hz: f64,
    /// Run length [m].
    pub length_m: f64,
    /// Mean vertical force [N].
    pub q_mean: f64,
    /// Amplitude of the vertical force [N].
    pub q_amplitude: f64,
    /// Wavelength of the vertical force [m].
    pub wavelength_m: f64,
    /// Y/Q ratio of the lateral force [-].
    pub ratio: f64,
    /// Static wheel load Q0 [N].
    pub static_load: f64,
    /// Wheel, e.g. `"1L"`.
    pub wheel: String,
    /// `"y_over_q"`, `"delta_q_over_q0"` or `"q"`.
    pub quantity: String,
    /// `"p99_85"`, `"p0_15"`, `"median"` or `"max"`.
    pub statistic: String,
}

/// The statistic, in the quantity's unit.
pub(super) fn synthetic_run(c: &SyntheticRunCase) -> Result<f64, String> {
    let n = (c.length_m / c.speed * c.sample_rate_hz).floor() as usize;
    let sampling = Sampling::time_at_speed(n, c.sample_rate_hz, c.speed, 0.0).map_err(text)?;
    let q: Vec<f64> = sampling
        .distance()
        .iter()
        .map(|s| c.q_mean + c.q_amplitude * (2.0 * PI * s / c.wavelength_m).sin())
        .collect();
    let wheels = ["1L", "1R", "2L", "2R"]
        .iter()
        .map(|name| {
            Ok(WheelChannels {
                wheel: WheelId::parse(name)?,
                lateral: q.iter().map(|v| c.ratio * v).collect(),
                vertical: q.clone(),
                static_load: c.static_load,
            })
        })
        .collect::<Result<Vec<_>, raildyn_criteria::CriteriaError>>()
        .map_err(text)?;
    let run = Run::new(sampling, wheels).map_err(text)?;
    let a = assess(&run, &Settings::default()).map_err(text)?;
    let id = WheelId::parse(&c.wheel).map_err(text)?;
    let w = a
        .wheels
        .iter()
        .find(|w| w.wheel == id)
        .ok_or_else(|| format!("no wheel {id}"))?;
    let s = match c.quantity.as_str() {
        "y_over_q" => w.y_over_q.statistics,
        "delta_q_over_q0" => w.delta_q_over_q0.statistics,
        "q" => w.q.statistics,
        other => return Err(format!("unknown quantity '{other}'")),
    };
    match c.statistic.as_str() {
        "p99_85" => Ok(s.p99_85),
        "p0_15" => Ok(s.p0_15),
        "median" => Ok(s.median),
        "max" => Ok(s.max),
        other => Err(format!("unknown statistic '{other}'")),
    }
}

/// `criteria-setting`: a default of [`Settings`] or a limit.
///
/// Settings: `cutoff_hz`, `order`, `window_m`, `step_m`, `grid_m`, `upper_percentile`,
/// `y_over_q_limit`, `sum_y_limit` (needs `static_wheelset_load` [N] and `vehicle_kind`).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SettingCase {
    /// The setting's name.
    pub setting: String,
    /// P0 [N] for `sum_y_limit`.
    #[serde(default)]
    pub static_wheelset_load: Option<f64>,
    /// `"wagon"`, `"passenger"` or `"locomotive"` for `sum_y_limit`.
    #[serde(default)]
    pub vehicle_kind: Option<String>,
}

/// The setting's value in SI.
pub(super) fn setting(c: &SettingCase) -> Result<f64, String> {
    let d = Settings::default();
    match c.setting.as_str() {
        "cutoff_hz" => Ok(d.cutoff),
        "order" => Ok(d.order as f64),
        "window_m" => Ok(d.window.length()),
        "step_m" => Ok(d.window.step()),
        "grid_m" => Ok(d.window.grid()),
        "upper_percentile" => Ok(UPPER_PROBABILITY),
        "zero_phase" => Ok(if d.mode == FilterMode::ZeroPhase {
            1.0
        } else {
            0.0
        }),
        "y_over_q_limit" => Ok(d.y_over_q_limit.value()),
        "sum_y_limit" => {
            let p0 = c
                .static_wheelset_load
                .ok_or("sum_y_limit needs static_wheelset_load")?;
            let kind = match c.vehicle_kind.as_deref() {
                Some("wagon") => VehicleKind::Wagon,
                Some("passenger") => VehicleKind::Passenger,
                Some("locomotive") => VehicleKind::Locomotive,
                other => {
                    return Err(format!(
                        "vehicle_kind must be wagon, passenger or locomotive, got {other:?}"
                    ));
                }
            };
            Ok(sum_y_limit(p0, kind).map_err(text)?.value())
        }
        other => Err(format!("unknown setting '{other}'")),
    }
}
