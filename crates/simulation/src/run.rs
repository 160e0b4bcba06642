//! Static equilibrium and the time integration.
//!
//! # Static equilibrium
//! On straight, level, ideal track at rest: Newton's method on the bodies' displacements (a
//! wheelset's pitch is its spin, which statics leaves alone, and its lateral displacement is held
//! at 0, as the rails' friction holds a standing wagon) with the friction elements unloaded
//! and no creep; the longitudinal and yaw displacements, which nothing restrains without creep
//! for a vehicle free to roll, are held by a tiny regularising stiffness ([`REGULARISATION`]).
//! The Jacobian is by central differences; each step is halved until the largest residual falls
//! (at most [`MAX_HALVINGS`] times; a trial beyond the contact tables counts as not falling). It starts from
//! every body lowered by the wheels' Hertz approach under the mean static wheel load, where the
//! contacts are already closed. Afterwards each element's signal is kept as its static value
//! (the reference of the friction elements' load links) and each slider is set where its stick
//! force is zero.
//!
//! # Integration
//! Classical fourth-order Runge–Kutta at a fixed step h (default 0.5 ms; research note §5: the
//! stiffest modes — Hertz contact at 1 400 rad/s, creep damping up to 2 000 1/s — keep |λh| below
//! RK4's 2.8 down to about 30 km/h); after each step the sliders are projected back onto
//! |F| ≤ μN (return mapping). The wheel forces are evaluated at each step's start and
//! interpolated linearly onto the output times t_k = k/f_s.

use crate::error::{Result, SimulationError};
use crate::geometry::{KNOT_SPACING, TrackGeometry};
use crate::model::{DOF, Model, TrackInput, WheelForces, Workspace};
use raildyn_track::{Element as TrackElement, Layout};

/// Largest residual force [N] (or moment [N·m]) at which the static equilibrium stops.
pub const STATIC_TOLERANCE: f64 = 1e-3;
/// Newton iterations allowed.
pub const MAX_ITERATIONS: usize = 60;
/// Step halvings allowed per Newton iteration.
pub const MAX_HALVINGS: usize = 30;
/// Stiffness that holds each body's longitudinal and yaw displacement in the static solve
/// [N/m, N·m/rad]: small enough that its force at the solution (below 1e-4 N) is under the
/// tolerance, large enough to make the Jacobian regular.
pub const REGULARISATION: f64 = 1.0;

/// The static equilibrium of a model.
#[derive(Debug, Clone, PartialEq)]
pub struct Statics {
    /// The state (velocities 0, sliders unloaded).
    pub state: Vec<f64>,
    /// Wheel forces per wheelset, leading first: (left, right).
    pub wheels: Vec<[WheelForces; 2]>,
    /// Newton iterations.
    pub iterations: usize,
    /// Largest residual [N or N·m].
    pub residual: f64,
    /// Every element's force on its body i (`from`) at rest, in body i's frame (x forward, y
    /// left, z up) [N] ([`Model::element_forces_at`]; friction elements carry nothing at rest).
    pub element_forces: Vec<[f64; 3]>,
    /// Every friction element's normal force N at rest [N] (`None` for the other kinds).
    pub friction_normals: Vec<Option<f64>>,
}

/// A straight level track of `length` [m] for the statics of `model`'s gauge.
fn straight(length: f64) -> Result<Layout> {
    Ok(Layout::new(
        "straight level track",
        1.435,
        1.5,
        &[TrackElement::Tangent { length }],
    )?)
}

/// The static equilibrium (module docs).
///
/// # Errors
/// [`SimulationError::Statics`] if Newton's method stalls or does not converge;
/// [`SimulationError::StaticsNotFinite`] if a residual force or moment is NaN or infinite.
pub fn static_equilibrium(model: &mut Model) -> Result<Statics> {
    let reach = model
        .bodies()
        .iter()
        .map(|b| b.position[0].abs())
        .fold(0.0, f64::max);
    let layout = straight(2.0 * reach + 10.0)?;
    let geometry = TrackGeometry::new(&layout, KNOT_SPACING)?;
    let track = TrackInput {
        geometry: &geometry,
        irregularities: None,
        speed: 0.0,
        fade_in: None,
    };
    let s = reach + 5.0;
    let nb = model.bodies().len();
    let mut ws = model.workspace();
    // The geometry is borrowed, unchanged, for as long as `ws` lives.
    ws.reuse_track();
    let mut state = vec![0.0; model.state_len()];
    // Start: every body lowered by the Hertz approach under the mean wheel load.
    #[allow(clippy::cast_precision_loss)]
    let q0 = model.total_mass() * crate::model::GRAVITY / (2.0 * model.wheelsets.len() as f64);
    let row = model
        .contact
        .left
        .rows_at(0.0)
        .ok_or(SimulationError::Invalid {
            name: "contact table (it must cover the centred wheel)",
            expected: "a range around 0",
            value: 0.0,
        })?[0];
    let approach = (q0 / row.stiffness).powf(2.0 / 3.0) / row.angle.cos();
    for b in 0..nb {
        state[DOF * b + 2] = -approach;
    }
    // Unknowns: every displacement but a wheelset's spin and lateral displacement (held at 0:
    // at rest the rails' friction holds the wheelsets sideways, and the wheel loads need no
    // lateral freedom of theirs; left free, an asymmetric load finds the wheelsets' small
    // gravitational stiffness and Newton's steps run off the contact tables). The longitudinal and yaw
    // displacements are held by a regularising stiffness of REGULARISATION (per body), so that a
    // vehicle free to roll (nothing restrains the whole vehicle's x or yaw without creep) has
    // a solution; its force at the solution is below the tolerance.
    let unknowns: Vec<usize> = (0..nb)
        .flat_map(|b| {
            let wheelset = model.bodies()[b].wheelset;
            (0..DOF)
                .filter(move |&a| !(wheelset && (a == 1 || a == 4)))
                .map(move |a| DOF * b + a)
        })
        .collect();
    let residual_of = |state: &[f64], ws: &mut Workspace| -> Result<Vec<f64>> {
        model.forces(&track, s, state, true, ws)?;
        Ok(unknowns
            .iter()
            .map(|&i| {
                let held = if matches!(i % DOF, 0 | 5) {
                    REGULARISATION * state[i]
                } else {
                    0.0
                };
                ws.forces[i / DOF][i % DOF] - held
            })
            .collect())
    };
    // The largest |residual|, NaN if any is NaN (a NaN force must not read as converged).
    let largest = |r: &[f64]| {
        r.iter()
            .map(|v| v.abs())
            .fold(0.0_f64, |m, v| if v > m || v.is_nan() { v } else { m })
    };
    let mut r = residual_of(&state, &mut ws)?;
    let mut iterations = 0;
    // A NaN residual enters the loop and is reported there.
    while largest(&r).is_nan() || largest(&r) > STATIC_TOLERANCE {
        if !largest(&r).is_finite() {
            return Err(SimulationError::StaticsNotFinite { iterations });
        }
        if iterations == MAX_ITERATIONS {
            return Err(SimulationError::Statics {
                what: "no convergence",
                iterations,
                residual: largest(&r),
            });
        }
        iterations += 1;
        let n = unknowns.len();
        let mut jacobian = vec![0.0; n * n];
        for (c, &i) in unknowns.iter().enumerate() {
            let h = 1e-7;
            let keep = state[i];
            state[i] = keep + h;
            let plus = residual_of(&state, &mut ws)?;
            state[i] = keep - h;
            let minus = residual_of(&state, &mut ws)?;
            state[i] = keep;
            for row in 0..n {
                jacobian[row * n + c] = (plus[row] - minus[row]) / (2.0 * h);
            }
        }
        let mut step: Vec<f64> = r.iter().map(|v| -v).collect();
        if !solve(&mut jacobian, &mut step, n) {
            return Err(SimulationError::Statics {
                what: "singular or non-finite Jacobian (a body without vertical or lateral support?)",
                iterations,
                residual: largest(&r),
            });
        }
        let before = largest(&r);
        let mut factor = 1.0;
        let mut accepted = false;
        for _ in 0..=MAX_HALVINGS {
            let mut trial = state.clone();
            for (k, &i) in unknowns.iter().enumerate() {
                trial[i] += factor * step[k];
            }
            // A trial that leaves the contact tables is as bad as one that does not reduce the
            // residual: the step is halved.
            if let Ok(rt) = residual_of(&trial, &mut ws)
                && largest(&rt) < before
            {
                state = trial;
                r = rt;
                accepted = true;
                break;
            }
            factor *= 0.5;
        }
        if !accepted {
            return Err(SimulationError::Statics {
                what: "Newton step does not reduce the residual",
                iterations,
                residual: before,
            });
        }
    }
    model.forces(&track, s, &state, true, &mut ws)?;
    let signals = model.signals(&ws).to_vec();
    model.set_static_signals(&signals)?;
    model.set_rest_deflections(&state[..DOF * nb], &ws);
    model.unload_sliders(&mut state, &ws);
    // The elements at rest, as a run starts from them (friction unloaded, linked stops at
    // their rest deflection).
    let element_forces = model.element_forces_at(&track, s, &state, false, &mut ws)?;
    let friction_normals = model.friction_normals(&ws);
    Ok(Statics {
        state,
        wheels: ws.wheels.clone(),
        iterations,
        residual: largest(&r),
        element_forces,
        friction_normals,
    })
}

/// Gaussian elimination with partial pivoting of the n×n row-major `a` against `b` (solution in
/// `b`); `false` if singular, or if an entry or the solution is NaN or infinite.
pub(crate) fn solve(a: &mut [f64], b: &mut [f64], n: usize) -> bool {
    // A NaN or infinite entry makes no pivot test meaningful (a max fold would skip a NaN).
    if a.iter().chain(b.iter()).any(|v| !v.is_finite()) {
        return false;
    }
    let scale = a.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    for col in 0..n {
        let pivot = (col..n)
            .max_by(|&i, &j| a[i * n + col].abs().total_cmp(&a[j * n + col].abs()))
            .unwrap_or(col);
        let size = a[pivot * n + col].abs();
        if size.is_nan() || size <= 1e-14 * scale {
            return false;
        }
        if pivot != col {
            for k in 0..n {
                a.swap(pivot * n + k, col * n + k);
            }
            b.swap(pivot, col);
        }
        for row in col + 1..n {
            let f = a[row * n + col] / a[col * n + col];
            if f != 0.0 {
                for k in col..n {
                    a[row * n + k] -= f * a[col * n + k];
                }
                b[row] -= f * b[col];
            }
        }
    }
    for col in (0..n).rev() {
        let mut v = b[col];
        for k in col + 1..n {
            v -= a[col * n + k] * b[k];
        }
        b[col] = v / a[col * n + col];
    }
    b.iter().all(|v| v.is_finite())
}

/// Spacing of the irregularities a run is given [m] (a 0.5 ms step at 100 km/h travels 14 mm;
/// the rails are interpolated linearly between samples).
pub const IRREGULARITY_STEP: f64 = 0.05;

/// How far the vehicle's reference point can travel over a layout with every body on it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Travel {
    /// The reference distance at the start and at the end [m] (0.5 m in from each end).
    pub range: (f64, f64),
    /// The foremost and the rearmost body's x relative to the reference point [m].
    pub front: f64,
    /// See `front`.
    pub rear: f64,
}

/// The travel of `model` over a layout spanning `(start, end)` [m], or `None` when the layout
/// is shorter than the vehicle.
pub fn travel(model: &Model, (start, end): (f64, f64)) -> Option<Travel> {
    let xs = model.bodies().iter().map(|b| b.position[0]);
    let front = xs.clone().fold(f64::MIN, f64::max);
    let rear = xs.fold(f64::MAX, f64::min);
    let (from, to) = (start - rear + 0.5, end - front - 0.5);
    (from < to).then_some(Travel {
        range: (from, to),
        front,
        rear,
    })
}

/// Options of a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunOptions {
    /// Speed V [m/s] (> 0).
    pub speed: f64,
    /// Integration step h [s] (default 0.5 ms).
    pub step: f64,
    /// Output rate f_s [Hz] (default 1 kHz).
    pub sample_rate: f64,
    /// The vehicle's reference distance at t = 0 and at the end [m].
    pub range: (f64, f64),
}

/// One output sample.
#[derive(Debug, Clone, PartialEq)]
pub struct Sample {
    /// Time t [s].
    pub time: f64,
    /// The vehicle's reference distance s [m].
    pub distance: f64,
    /// Per wheelset (leading first): (left, right).
    pub wheels: Vec<[WheelForces; 2]>,
    /// The bodies' displacements (x, y, z, φ, θ, ψ per body, in model order) [m, rad].
    pub positions: Vec<f64>,
}

/// What a run did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunSummary {
    /// Integration steps.
    pub steps: usize,
    /// Simulated time [s].
    pub simulated: f64,
    /// Samples written.
    pub samples: usize,
}

/// Integrates from `initial` over `options.range` and hands every output sample to `sink` as it
/// is made (a failed run keeps what was handed out).
///
/// # Errors
/// [`SimulationError::Invalid`] for bad options; [`SimulationError::Diverged`] for a
/// non-finite state or a wheel beyond its contact table (naming the time, distance and body);
/// the sink's error.
pub fn simulate<E>(
    model: &Model,
    track: &TrackInput<'_>,
    options: &RunOptions,
    initial: &[f64],
    sink: impl FnMut(&Sample) -> std::result::Result<(), E>,
) -> std::result::Result<RunSummary, RunError<E>> {
    integrate(model, track, options, initial, sink).map(|(summary, _)| summary)
}

/// As [`simulate`], and the state at the end (positions, velocities, sliders).
///
/// # Errors
/// As [`simulate`].
pub fn integrate<E>(
    model: &Model,
    track: &TrackInput<'_>,
    options: &RunOptions,
    initial: &[f64],
    sink: impl FnMut(&Sample) -> std::result::Result<(), E>,
) -> std::result::Result<(RunSummary, Vec<f64>), RunError<E>> {
    integrate_with(model, track, options, options.speed, initial, sink)
}

/// As [`integrate`] with the speed ramped from `options.speed` at the start of the range to
/// `end_speed` [m/s] at its end, at the constant acceleration a = (V₁² − V₀²)/(2L):
///
/// ```text
/// V(t) = V₀ + a·t,   s(t) = s₀ + V₀·t + a·t²/2,   T = (√(V₀² + 2aL) − V₀)/a
/// ```
/// Every body's frame then accelerates with the track-following point: each body feels the
/// inertial force −m·a along its frame's x, and each wheelset's spin perturbation −a/r₀ (its
/// nominal spin V/r₀ changes at a/r₀). With V₁ = V₀ this is [`integrate`], bit for bit.
///
/// # Errors
/// As [`simulate`]; [`SimulationError::Invalid`] for an end speed not finite and > 0.
pub fn integrate_ramp<E>(
    model: &Model,
    track: &TrackInput<'_>,
    options: &RunOptions,
    end_speed: f64,
    initial: &[f64],
    sink: impl FnMut(&Sample) -> std::result::Result<(), E>,
) -> std::result::Result<(RunSummary, Vec<f64>), RunError<E>> {
    if !(end_speed.is_finite() && end_speed > 0.0) {
        return Err(RunError::Simulation(SimulationError::Invalid {
            name: "end speed V₁ [m/s]",
            expected: "finite and > 0",
            value: end_speed,
        }));
    }
    integrate_with(model, track, options, end_speed, initial, sink)
}

fn integrate_with<E>(
    model: &Model,
    track: &TrackInput<'_>,
    options: &RunOptions,
    end_speed: f64,
    initial: &[f64],
    mut sink: impl FnMut(&Sample) -> std::result::Result<(), E>,
) -> std::result::Result<(RunSummary, Vec<f64>), RunError<E>> {
    let RunOptions {
        speed,
        step,
        sample_rate,
        range: (from, to),
    } = *options;
    let check = |name, expected, ok: bool, value: f64| {
        if ok {
            Ok(())
        } else {
            Err(RunError::Simulation(SimulationError::Invalid {
                name,
                expected,
                value,
            }))
        }
    };
    let positive = "finite and > 0";
    check(
        "speed V [m/s]",
        positive,
        speed.is_finite() && speed > 0.0,
        speed,
    )?;
    check("step h [s]", positive, step.is_finite() && step > 0.0, step)?;
    check(
        "sample rate [Hz]",
        "finite, > 0 and at most one sample per step (≤ 1/h)",
        sample_rate.is_finite() && sample_rate > 0.0 && sample_rate * step <= 1.0 + 1e-12,
        sample_rate,
    )?;
    check("range length [m]", positive, to - from > 0.0, to - from)?;
    // Constant acceleration over the range (0 for a constant speed: the same arithmetic, so an
    // exact comparison).
    #[allow(clippy::float_cmp)]
    let acceleration = if end_speed == speed {
        0.0
    } else {
        (end_speed * end_speed - speed * speed) / (2.0 * (to - from))
    };
    let duration = if acceleration == 0.0 {
        (to - from) / speed
    } else {
        ((speed * speed + 2.0 * acceleration * (to - from)).sqrt() - speed) / acceleration
    };
    let at = |t: f64| from + speed * t + 0.5 * acceleration * t * t;
    let stage = |t: f64| TrackInput {
        speed: speed + acceleration * t,
        ..*track
    };
    let r0 = model.contact.radius;
    let frame_acceleration = |out: &mut [f64]| {
        if acceleration != 0.0 {
            let nb = model.bodies().len();
            for b in 0..nb {
                out[DOF * (nb + b)] -= acceleration;
            }
            for &w in &model.wheelsets {
                out[DOF * (nb + w) + 4] -= acceleration / r0;
            }
        }
    };
    let n = initial.len();
    let mut y = initial.to_vec();
    let (mut k1, mut k2, mut k3, mut k4, mut tmp) = (
        vec![0.0; n],
        vec![0.0; n],
        vec![0.0; n],
        vec![0.0; n],
        vec![0.0; n],
    );
    let mut ws = model.workspace();
    // `track`'s geometry and irregularities are borrowed, unchanged, for as long as `ws` lives:
    // the second and third stages, and the fourth and the next step's first, share their track
    // terms.
    ws.reuse_track();
    let mut t = 0.0;
    let mut steps = 0;
    let mut samples = 0;
    // The last step's time, wheel forces and displacements, this step's, and the sample
    // between them: buffers reused from step to step.
    let mut previous: Option<f64> = None;
    let npos = DOF * model.bodies().len();
    let (mut before, mut now) = (ws.wheels.clone(), ws.wheels.clone());
    let (mut before_pos, mut now_pos) = (vec![0.0; npos], vec![0.0; npos]);
    let mut sample = Sample {
        time: 0.0,
        distance: from,
        wheels: Vec::with_capacity(now.len()),
        positions: Vec::with_capacity(npos),
    };
    let sample_time = |k: usize| {
        #[allow(clippy::cast_precision_loss)]
        let tk = k as f64 / sample_rate;
        tk
    };
    let diverged = |t: f64, what: String, body: String| {
        RunError::Simulation(SimulationError::Diverged {
            time: t,
            distance: at(t),
            body,
            what,
        })
    };
    let fix_time = |e: SimulationError, t: f64| match e {
        SimulationError::Diverged { body, what, .. } => diverged(t, what, body),
        other => RunError::Simulation(other),
    };
    loop {
        let s = at(t);
        model
            .rates(&stage(t), s, &y, &mut k1, &mut ws)
            .map_err(|e| fix_time(e, t))?;
        frame_acceleration(&mut k1);
        now.copy_from_slice(&ws.wheels);
        now_pos.copy_from_slice(&y[..npos]);
        // Samples in (t_prev, t] (and t = 0).
        match previous {
            None => {
                sample.wheels.clone_from(&now);
                sample.positions.clone_from(&now_pos);
                sink(&sample).map_err(RunError::Sink)?;
                samples = 1;
            }
            Some(tp) => {
                while sample_time(samples) <= t + 1e-12 && sample_time(samples) <= duration + 1e-12
                {
                    let tk = sample_time(samples);
                    let w = if t > tp { (tk - tp) / (t - tp) } else { 1.0 };
                    sample.time = tk;
                    sample.distance = at(tk);
                    sample.wheels.clear();
                    sample.wheels.extend(before.iter().zip(&now).map(|(a, b)| {
                        std::array::from_fn(|side| lerp_wheel(&a[side], &b[side], w))
                    }));
                    sample.positions.clear();
                    sample.positions.extend(
                        before_pos
                            .iter()
                            .zip(&now_pos)
                            .map(|(a, b)| a + w * (b - a)),
                    );
                    sink(&sample).map_err(RunError::Sink)?;
                    samples += 1;
                }
            }
        }
        if t >= duration - 1e-12 {
            break;
        }
        let h = step.min(duration - t);
        previous = Some(t);
        std::mem::swap(&mut before, &mut now);
        std::mem::swap(&mut before_pos, &mut now_pos);
        rk4(Rk4::Stage(&mut tmp, &y, 0.5 * h, &k1));
        model
            .rates(&stage(t + 0.5 * h), at(t + 0.5 * h), &tmp, &mut k2, &mut ws)
            .map_err(|e| fix_time(e, t))?;
        frame_acceleration(&mut k2);
        rk4(Rk4::Stage(&mut tmp, &y, 0.5 * h, &k2));
        model
            .rates(&stage(t + 0.5 * h), at(t + 0.5 * h), &tmp, &mut k3, &mut ws)
            .map_err(|e| fix_time(e, t))?;
        frame_acceleration(&mut k3);
        rk4(Rk4::Stage(&mut tmp, &y, h, &k3));
        model
            .rates(&stage(t + h), at(t + h), &tmp, &mut k4, &mut ws)
            .map_err(|e| fix_time(e, t))?;
        frame_acceleration(&mut k4);
        let finite = rk4(Rk4::Step(&mut y, h / 6.0, [&k1, &k2, &k3, &k4]));
        t += h;
        steps += 1;
        if !finite && let Some(i) = y.iter().position(|v| !v.is_finite()) {
            let b = (i / DOF) % model.bodies().len().max(1);
            let name = if i < 2 * DOF * model.bodies().len() {
                model.bodies()[b].name.clone()
            } else {
                "friction slider".to_owned()
            };
            return Err(diverged(t, "a state is not finite".to_owned(), name));
        }
        model.project_sliders(&mut y, &ws);
    }
    Ok((
        RunSummary {
            steps,
            simulated: t,
            samples,
        },
        y,
    ))
}

/// RK4's sums over the state (zipped slices, without bounds checks; the same operations as
/// indexed ones).
enum Rk4<'a> {
    /// A stage's input x = y + c·k.
    Stage(&'a mut [f64], &'a [f64], f64, &'a [f64]),
    /// The step y += c·((k₁ + 2·(k₂ + k₃)) + k₄), c = h/6.
    Step(&'a mut [f64], f64, [&'a [f64]; 4]),
}

impl pulp::NullaryFnOnce for Rk4<'_> {
    /// Whether every element of the result is finite.
    type Output = bool;
    #[inline(always)]
    fn call(self) -> bool {
        match self {
            Self::Stage(out, y, c, k) => {
                for ((x, &y), &k) in out.iter_mut().zip(y).zip(k) {
                    *x = y + c * k;
                }
                true
            }
            Self::Step(y, c, [k1, k2, k3, k4]) => {
                for ((((y, &k1), &k2), &k3), &k4) in y.iter_mut().zip(k1).zip(k2).zip(k3).zip(k4) {
                    *y += c * (k1 + 2.0 * (k2 + k3) + k4);
                }
                // (A reduction without an early exit, which the compiler vectorises.)
                y.iter().fold(true, |all, v| all & v.is_finite())
            }
        }
    }
}

/// [`Rk4`]'s sums, in 256-bit vectors where the machine has AVX2 (element by element, the
/// same IEEE operations, never a fused multiply–add: the same bits).
fn rk4(sums: Rk4<'_>) -> bool {
    #[cfg(target_arch = "x86_64")]
    if let Some(v3) = raildyn_simd::v3() {
        return v3.vectorize(sums);
    }
    pulp::NullaryFnOnce::call(sums)
}

fn lerp_wheel(a: &WheelForces, b: &WheelForces, w: f64) -> WheelForces {
    WheelForces {
        y: a.y + w * (b.y - a.y),
        q: a.q + w * (b.q - a.q),
        normal: std::array::from_fn(|p| a.normal[p] + w * (b.normal[p] - a.normal[p])),
    }
}

/// A run's error: the simulation's or the sink's.
#[derive(Debug)]
pub enum RunError<E> {
    /// The model or its input.
    Simulation(SimulationError),
    /// The sink (writing the output).
    Sink(E),
}

impl<E: std::fmt::Display> std::fmt::Display for RunError<E> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Simulation(e) => write!(f, "{e}"),
            Self::Sink(e) => write!(f, "writing the output: {e}"),
        }
    }
}

impl<E: std::fmt::Debug + std::fmt::Display> std::error::Error for RunError<E> {}

#[cfg(test)]
mod tests {
    use super::solve;

    #[test]
    fn the_static_solve_reports_a_nan_or_a_singular_matrix() {
        let mut a = vec![2.0, 1.0, 1.0, 3.0];
        let mut b = vec![3.0, 5.0];
        assert!(solve(&mut a, &mut b, 2));
        // x = (0.8, 1.4), to rounding.
        assert!(
            (b[0] - 0.8).abs() < 1e-15 && (b[1] - 1.4).abs() < 1e-15,
            "{b:?}"
        );
        for (i, bad) in [(1, f64::NAN), (3, f64::INFINITY)] {
            let mut a = vec![2.0, 1.0, 1.0, 3.0];
            a[i] = bad;
            assert!(!solve(&mut a, &mut [3.0, 5.0], 2), "a[{i}] = {bad}");
        }
        assert!(!solve(&mut [2.0, 1.0, 1.0, 3.0], &mut [f64::NAN, 5.0], 2));
        assert!(!solve(&mut [1.0, 2.0, 2.0, 4.0], &mut [1.0, 1.0], 2));
    }
}
