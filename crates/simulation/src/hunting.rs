//! Hunting in the time domain: the nonlinear critical speed as VAMPIRE and SIMPACK users find
//! it, and the critical speed of the simulator's own linearisation to check it against.
//!
//! # Time domain
//! At each speed the vehicle runs on a tangent (with or without irregularities) from its running
//! equilibrium ([`running_equilibrium`]: the static state settled for 100 m at that speed) with
//! an initial lateral kick of the leading wheelset. Each wheelset's lateral
//! displacement y(t) over the run is cut into quarters; in the last two the oscillation's
//! amplitude A₃, A₄ (half the peak-to-peak range) and, in the last, its frequency (upward
//! crossings of the mean, f = (crossings − 1)/(time between the first and the last)) are
//! measured. A wheelset's motion is *sustained* (a limit cycle, or growth) when
//! ```text
//! A₄ ≥ floor   and   A₄ ≥ (1 − ε)·A₃
//! ```
//! (floor 0.5 mm and ε = 0.02 by default: a decay of more than 2 % per quarter is decay), else it
//! decays; the run's verdict applies the rule to the root sum of squares of all wheelsets'
//! amplitudes (two bogies hunting at nearly equal frequencies beat, moving the amplitude from
//! one wheelset to another over minutes, while the sum hardly changes). The nonlinear critical speed is the lowest speed with a sustained motion: the scan
//! brackets it, bisection refines it to the tolerance (the bracket's width when it stops).
//!
//! # Linearisation
//! The Jacobian J = ∂f/∂x of [`Model::rates`] about the running equilibrium on ideal tangent
//! track (not the static state: at speed the wheels' spins settle to their actual rolling
//! radii, which moves every creep force's operating point), by central differences (step 1e-7 of each state's scale, at least 1e-9), gives the
//! eigenvalues of the linearised vehicle; the margin g(V) = max Re λ over the oscillatory ones
//! (Im λ > 1e-3·|λ| and > 0.1 rad/s) is scanned and its first + crossing refined by bisection.
//! For a vehicle whose suspension is linear and whose contact is linear (a cone within its
//! flangeway, Kalker's linear creep) the time-domain critical speed must equal it to the
//! bisection tolerance (tests/simulation_hunting.rs). Friction sliders make the right-hand side
//! non-smooth; their linearisation is that of the stuck state.

use crate::error::{Result, SimulationError};
use crate::geometry::TrackGeometry;
use crate::model::{DOF, Model, TrackInput};
use crate::run::{RunError, RunOptions, integrate, simulate};
use faer::Mat;
use raildyn_track::Irregularities;

/// |Im λ| below this fraction of |λ| makes an eigenvalue of the linearisation real.
pub const OSCILLATORY: f64 = 1e-3;

/// ω below this [rad/s] (0.016 Hz) is a drift of the free rigid-body motions (the vehicle's
/// longitudinal position, its wheels' spins), not a mode: the differences' rounding gives
/// those zero eigenvalues imaginary parts of 1e-6 rad/s.
pub const SLOWEST: f64 = 0.1;

/// Distance run on ideal track before a run's kick and before a linearisation, so that the
/// wheels' spins settle (see [`running_equilibrium`]) [m].
pub const SETTLE: f64 = 100.0;

/// Options of the time-domain search.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HuntingOptions {
    /// Length of each run [m].
    pub length: f64,
    /// Initial lateral displacement of the leading wheelset [m].
    pub kick: f64,
    /// Integration step [s].
    pub step: f64,
    /// Rate of the analysed samples [Hz].
    pub sample_rate: f64,
    /// Amplitude below which a motion has died out [m].
    pub floor: f64,
    /// Decay per quarter of the run that still counts as sustained [-].
    pub decay: f64,
    /// Bisection tolerance on the speed [m/s].
    pub tolerance: f64,
}

impl Default for HuntingOptions {
    /// 1000 m runs, a 3 mm kick, 0.5 ms steps, 200 Hz analysis, 0.5 mm floor, 2 % decay,
    /// 0.1 m/s tolerance.
    fn default() -> Self {
        Self {
            length: 1000.0,
            kick: 3e-3,
            step: 5e-4,
            sample_rate: 200.0,
            floor: 5e-4,
            decay: 0.02,
            tolerance: 0.1,
        }
    }
}

/// One wheelset's lateral motion at the end of a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WheelsetMotion {
    /// Index of the wheelset body in the model.
    pub body: usize,
    /// Amplitude in the third quarter A₃ [m].
    pub previous_amplitude: f64,
    /// Amplitude in the last quarter A₄ [m].
    pub amplitude: f64,
    /// Frequency in the last quarter [Hz] (0 without two crossings).
    pub frequency: f64,
    /// A₄ ≥ floor and A₄ ≥ (1 − ε)·A₃.
    pub sustained: bool,
}

/// A run at one speed.
#[derive(Debug, Clone, PartialEq)]
pub struct SpeedRun {
    /// Speed V [m/s].
    pub speed: f64,
    /// Per wheelset, leading first.
    pub wheelsets: Vec<WheelsetMotion>,
    /// Whether the motion is sustained: the rule of the module docs on the root sum of squares
    /// of the wheelsets' amplitudes.
    pub sustained: bool,
    /// Why the run stopped early (a divergence is hunting into the flange and beyond: counted
    /// as sustained).
    pub stopped: Option<String>,
}

/// The track a hunting run uses.
#[derive(Debug, Clone, Copy)]
pub struct HuntingTrack<'a> {
    /// A tangent at least as long as the runs plus the vehicle.
    pub geometry: &'a TrackGeometry,
    /// Irregularities, or `None` for ideal track.
    pub irregularities: Option<&'a Irregularities>,
    /// Where the vehicle's reference point starts [m].
    pub start: f64,
}

fn amplitude_and_frequency(t: &[f64], y: &[f64]) -> (f64, f64) {
    if y.is_empty() {
        return (0.0, 0.0);
    }
    let (lo, hi) = y
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| {
            (l.min(v), h.max(v))
        });
    #[allow(clippy::cast_precision_loss)]
    let mean = y.iter().sum::<f64>() / y.len() as f64;
    let mut crossings = Vec::new();
    for k in 1..y.len() {
        if y[k - 1] < mean && y[k] >= mean {
            let w = (mean - y[k - 1]) / (y[k] - y[k - 1]);
            crossings.push(t[k - 1] + w * (t[k] - t[k - 1]));
        }
    }
    let frequency = match (crossings.first(), crossings.last()) {
        (Some(a), Some(b)) if crossings.len() >= 2 && b > a => {
            #[allow(clippy::cast_precision_loss)]
            let cycles = (crossings.len() - 1) as f64;
            cycles / (b - a)
        }
        _ => 0.0,
    };
    (0.5 * (hi - lo), frequency)
}

/// Runs `model` from `equilibrium` (the static state) at `speed` with the leading wheelset
/// kicked, and measures each wheelset's motion (module docs).
///
/// # Errors
/// [`SimulationError::Invalid`] for bad options or a track shorter than the run.
pub fn run_at(
    model: &Model,
    track: &HuntingTrack<'_>,
    equilibrium: &[f64],
    speed: f64,
    options: &HuntingOptions,
) -> Result<SpeedRun> {
    let invalid = |name: &'static str, value: f64| SimulationError::Invalid {
        name,
        expected: "finite and > 0",
        value,
    };
    for (name, value) in [
        ("hunting run length [m]", options.length),
        ("hunting step [s]", options.step),
        ("hunting sample rate [Hz]", options.sample_rate),
        ("hunting amplitude floor [m]", options.floor),
        ("hunting tolerance [m/s]", options.tolerance),
        ("speed V [m/s]", speed),
    ] {
        if !(value.is_finite() && value > 0.0) {
            return Err(invalid(name, value));
        }
    }
    if !(options.kick.is_finite()
        && options.decay.is_finite()
        && (0.0..1.0).contains(&options.decay))
    {
        return Err(SimulationError::Invalid {
            name: "hunting kick [m] and decay [-]",
            expected: "finite, decay in [0, 1)",
            value: options.decay,
        });
    }
    let wheelsets = model.wheelsets.clone();
    let Some(&leading) = wheelsets.first() else {
        return Err(SimulationError::Invalid {
            name: "wheelsets",
            expected: "at least one",
            value: 0.0,
        });
    };
    let mut x0 = running_equilibrium(
        model,
        track.geometry,
        track.start,
        equilibrium,
        speed,
        SETTLE,
    )?;
    x0[DOF * leading + 1] += options.kick;
    let start = track.start + SETTLE;
    let input = TrackInput {
        geometry: track.geometry,
        irregularities: track.irregularities,
        speed,
        fade_in: None,
    };
    let run = RunOptions {
        speed,
        step: options.step,
        sample_rate: options.sample_rate,
        range: (start, start + options.length),
    };
    let mut times = Vec::new();
    let mut lateral: Vec<Vec<f64>> = vec![Vec::new(); wheelsets.len()];
    let outcome = simulate(model, &input, &run, &x0, |s| {
        times.push(s.time);
        for (w, &b) in wheelsets.iter().enumerate() {
            lateral[w].push(s.positions[DOF * b + 1]);
        }
        Ok::<(), std::convert::Infallible>(())
    });
    let stopped = match outcome {
        Ok(_) => None,
        Err(RunError::Simulation(e @ SimulationError::Diverged { .. })) => Some(e.to_string()),
        Err(RunError::Simulation(e)) => return Err(e),
        Err(RunError::Sink(never)) => match never {},
    };
    let n = times.len();
    let motions: Vec<WheelsetMotion> = wheelsets
        .iter()
        .zip(&lateral)
        .map(|(&body, y)| {
            let (q3, q4) = (n / 2..3 * n / 4, 3 * n / 4..n);
            let (previous_amplitude, _) = amplitude_and_frequency(&times[q3.clone()], &y[q3]);
            let (amplitude, frequency) = amplitude_and_frequency(&times[q4.clone()], &y[q4]);
            WheelsetMotion {
                body,
                previous_amplitude,
                amplitude,
                frequency,
                sustained: stopped.is_some()
                    || (amplitude >= options.floor
                        && amplitude >= (1.0 - options.decay) * previous_amplitude),
            }
        })
        .collect();
    // The run's verdict on the wheelsets together: the root sum of squares of their
    // amplitudes, which the beating of two nearly equal modes (the two bogies hunting at
    // frequencies a few mHz apart) moves between wheelsets but hardly changes.
    let total =
        |f: fn(&WheelsetMotion) -> f64| motions.iter().map(|m| f(m).powi(2)).sum::<f64>().sqrt();
    let (a3, a4) = (total(|m| m.previous_amplitude), total(|m| m.amplitude));
    Ok(SpeedRun {
        speed,
        sustained: stopped.is_some() || (a4 >= options.floor && a4 >= (1.0 - options.decay) * a3),
        wheelsets: motions,
        stopped,
    })
}

/// The time-domain search: every speed of `speeds` (ascending), run in parallel, then bisection
/// between the highest decaying speed below the first sustained one and that one.
#[derive(Debug, Clone, PartialEq)]
pub struct HuntingSearch {
    /// The scan's runs, by speed.
    pub runs: Vec<SpeedRun>,
    /// The bisection's runs, in order.
    pub bisection: Vec<SpeedRun>,
    /// The lowest speed with a sustained motion, to the tolerance [m/s]; `None` when every
    /// speed decays.
    pub critical_speed: Option<f64>,
    /// The final bracket (decaying, sustained) [m/s].
    pub bracket: Option<(f64, f64)>,
}

/// Scan `speeds` and bisect (module docs).
///
/// # Errors
/// As [`run_at`]; [`SimulationError::Invalid`] for speeds not ascending.
pub fn search(
    model: &Model,
    track: &HuntingTrack<'_>,
    equilibrium: &[f64],
    speeds: &[f64],
    options: &HuntingOptions,
) -> Result<HuntingSearch> {
    use rayon::prelude::*;
    if speeds.windows(2).any(|w| w[1] <= w[0]) {
        return Err(SimulationError::Invalid {
            name: "hunting speeds",
            expected: "ascending",
            value: f64::NAN,
        });
    }
    let runs = speeds
        .par_iter()
        .map(|&v| run_at(model, track, equilibrium, v, options))
        .collect::<Result<Vec<_>>>()?;
    let mut bisection = Vec::new();
    let Some(first) = runs.iter().position(|r| r.sustained) else {
        return Ok(HuntingSearch {
            runs,
            bisection,
            critical_speed: None,
            bracket: None,
        });
    };
    if first == 0 {
        return Ok(HuntingSearch {
            critical_speed: Some(runs[0].speed),
            bracket: None,
            runs,
            bisection,
        });
    }
    let (mut lo, mut hi) = (runs[first - 1].speed, runs[first].speed);
    while hi - lo > options.tolerance {
        let mid = 0.5 * (lo + hi);
        let r = run_at(model, track, equilibrium, mid, options)?;
        if r.sustained {
            hi = mid;
        } else {
            lo = mid;
        }
        bisection.push(r);
    }
    Ok(HuntingSearch {
        runs,
        bisection,
        critical_speed: Some(hi),
        bracket: Some((lo, hi)),
    })
}

/// The running equilibrium at `speed`: the static state `equilibrium`, run `length` [m] on
/// ideal track from `start` without a kick, so that every wheelset's spin settles to rolling
/// on its actual radius (a static state has the nominal r₀'s spin: at speed its wheels creep
/// longitudinally until the spin perturbation turns at its steady rate) and the other
/// transients decay. The spin angles and the longitudinal positions then drift at constant
/// rates, which no force sees.
///
/// # Errors
/// As [`Model::rates`]; [`SimulationError::Diverged`] if the settling run diverges.
pub fn running_equilibrium(
    model: &Model,
    geometry: &TrackGeometry,
    start: f64,
    equilibrium: &[f64],
    speed: f64,
    length: f64,
) -> Result<Vec<f64>> {
    let input = TrackInput {
        geometry,
        irregularities: None,
        speed,
        fade_in: None,
    };
    let run = RunOptions {
        speed,
        step: 5e-4,
        sample_rate: 1.0 / 5e-4,
        range: (start, start + length),
    };
    match integrate(model, &input, &run, equilibrium, |_| {
        Ok::<(), std::convert::Infallible>(())
    }) {
        Ok((_, state)) => Ok(state),
        Err(RunError::Simulation(e)) => Err(e),
        Err(RunError::Sink(never)) => match never {},
    }
}

/// The Jacobian of the model's rates about `state` at `speed` on ideal track at `s` (module
/// docs), row-major n×n.
///
/// # Errors
/// As [`Model::rates`].
pub fn jacobian(
    model: &Model,
    geometry: &TrackGeometry,
    s: f64,
    state: &[f64],
    speed: f64,
) -> Result<Mat<f64>> {
    let track = TrackInput {
        geometry,
        irregularities: None,
        speed,
        fade_in: None,
    };
    let n = state.len();
    let mut ws = model.workspace();
    let (mut plus, mut minus) = (vec![0.0; n], vec![0.0; n]);
    let mut x = state.to_vec();
    let mut j = Mat::zeros(n, n);
    for k in 0..n {
        let h = (1e-7 * state[k].abs()).max(1e-9);
        x[k] = state[k] + h;
        model.rates(&track, s, &x, &mut plus, &mut ws)?;
        x[k] = state[k] - h;
        model.rates(&track, s, &x, &mut minus, &mut ws)?;
        x[k] = state[k];
        for i in 0..n {
            j[(i, k)] = (plus[i] - minus[i]) / (2.0 * h);
        }
    }
    Ok(j)
}

/// The stability margin g(V) = max Re λ over the oscillatory eigenvalues of the linearisation
/// about the running equilibrium at V ([`running_equilibrium`] from the static `state`, run
/// from `s`) [1/s], and that eigenvalue's ω [rad/s].
///
/// # Errors
/// As [`jacobian`]; [`SimulationError::Invalid`] if the eigenvalues cannot be computed.
pub fn linear_margin(
    model: &Model,
    geometry: &TrackGeometry,
    s: f64,
    state: &[f64],
    speed: f64,
) -> Result<(f64, f64)> {
    let running = running_equilibrium(model, geometry, s, state, speed, SETTLE)?;
    let j = jacobian(model, geometry, s + SETTLE, &running, speed)?;
    let values = j.eigenvalues().map_err(|_| SimulationError::Invalid {
        name: "linearisation eigenvalues at V [m/s]",
        expected: "a convergent eigensolver",
        value: speed,
    })?;
    if values
        .iter()
        .any(|z| !(z.re.is_finite() && z.im.is_finite()))
    {
        return Err(SimulationError::Invalid {
            name: "linearisation eigenvalues at V [m/s]",
            expected: "finite eigenvalues (a NaN or infinite entry of the Jacobian?)",
            value: speed,
        });
    }
    Ok(values
        .iter()
        .filter(|z| z.im > OSCILLATORY * z.norm() && z.im > SLOWEST)
        .map(|z| (z.re, z.im))
        .fold((f64::NEG_INFINITY, 0.0), |best, z| {
            if z.0 > best.0 { z } else { best }
        }))
}

/// The linearisation's critical speed: the scan over `speeds` (ascending), then bisection on
/// the sign of g(V) to `tolerance` [m/s]; `None` when g < 0 throughout. Returns (V_c, ω).
///
/// # Errors
/// As [`linear_margin`].
pub fn linear_critical_speed(
    model: &Model,
    geometry: &TrackGeometry,
    s: f64,
    state: &[f64],
    speeds: &[f64],
    tolerance: f64,
) -> Result<Option<(f64, f64)>> {
    use rayon::prelude::*;
    let margins = speeds
        .par_iter()
        .map(|&v| linear_margin(model, geometry, s, state, v))
        .collect::<Result<Vec<_>>>()?;
    let Some(first) = margins.iter().position(|m| m.0 >= 0.0) else {
        return Ok(None);
    };
    if first == 0 {
        return Ok(Some((speeds[0], margins[0].1)));
    }
    let (mut lo, mut hi) = (speeds[first - 1], speeds[first]);
    let mut omega = margins[first].1;
    while hi - lo > tolerance {
        let mid = 0.5 * (lo + hi);
        let m = linear_margin(model, geometry, s, state, mid)?;
        if m.0 >= 0.0 {
            hi = mid;
            omega = m.1;
        } else {
            lo = mid;
        }
    }
    Ok(Some((hi, omega)))
}
