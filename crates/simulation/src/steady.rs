//! Steady curving of the nonlinear model: the quasi-static equilibrium of [`Model`] in a
//! constant curve at a constant speed (issue 27), the second solution beside the time-domain
//! run that VAMPIRE's and SIMPACK's quasi-static curving analyses give.
//!
//! # Model
//! The same model as a run (contact tables, creep law, force elements, the frames' loads of
//! `crate::model`'s equations of motion), with every friction element sticking from the
//! static state ([`Model::set_friction_stick`]: the limit μN taken as infinite, each slider
//! held at its static value, the force the stick spring's k_s·(u − z)). On a constant curve
//! (κ, cant angle φ_t and dκ/ds = 0 equal under every body) the frames' loads do not depend on
//! s, so a steady state exists in which every body stands still in its own track-following
//! frame while the vehicle's reference point runs at V.
//!
//! # Equations
//! With every velocity zero but each wheelset's spin-rate perturbation β̇ (the wheel rolls on
//! its actual radius in the curve, so its spin differs from V/r₀; β̇ enters the longitudinal
//! creepage ξ_x = 1 − r/r₀ − r·β̇/V − s·η·V·κ/V of `model::wheels`), every acceleration of
//! `Model::rates` vanishes:
//!
//! ```text
//! F_b,a(q, β̇) = 0            for every body b and axis a (x, y, z, roll, pitch, yaw)
//! ```
//! (a wheelset's pitch equation is its spin: the creep torques against the braking torque).
//! Unknowns: every body's displacement but a wheelset's spin angle β (which no force sees), and
//! each wheelset's β̇: as many as equations.
//!
//! A vehicle without an anchor element has nothing that restores the whole vehicle's
//! longitudinal position: curving resistance and braking then decelerate it, and no steady state
//! at constant V exists. Such a vehicle is solved as the quasi-steady state of a constant
//! acceleration a of the frames (the loads of [`crate::run::integrate_ramp`]: −m·a along every
//! body's x, −a/r₀ on every wheelset's spin): the first body's x is held at 0 and a is the
//! unknown in its place, reported in [`Steady::longitudinal_acceleration`]. With an anchor
//! (the files in `fixtures/wagons/`), a = 0 and every x is free.
//!
//! # Solution
//! A continuation in the curve's curvature and cant, both scaled by λ (the cant deficiency
//! scales with them), from the static state ([`crate::run::static_equilibrium`], λ = 0) to the
//! curve (λ = 1): the branch of equilibria through the static state. Each step solves
//! F(q, β̇; λ) = 0 by Newton's method from a secant prediction, the Jacobian by central
//! differences ([`DIFFERENCE_STEP`]), each step halved until the largest residual falls (at most
//! [`MAX_HALVINGS`] times; a trial beyond the contact tables counts as not falling), else a
//! Levenberg–Marquardt step (JᵀJ + μ·diag JᵀJ)·d = −Jᵀr with μ raised until ‖r‖₂ falls, to
//! [`TOLERANCE`] N (forces) and N·m (moments) within [`MAX_ITERATIONS`] iterations. The first
//! step is [`FIRST_CONTINUATION_STEP`]; a step that converges lets the next grow by
//! [`CONTINUATION_GROWTH`] (to [`LARGEST_CONTINUATION_STEP`]), one that fails is halved. Newton
//! directly at λ = 1 may converge to an equilibrium on another branch, hence the small first
//! step.
//!
//! Where the step falls below [`MIN_CONTINUATION_STEP`] the branch has a fold (a turning point:
//! the Jacobian turns singular, Newton's residual stalls at a few N however small the step, and
//! no solution of the branch exists just beyond that λ; a run would jump to another branch
//! there). The continuation then follows the branch by its arc length (Keller's
//! pseudo-arclength: F = 0 together with ⟨t, z − z_pred⟩ = 0 for z = (q, β̇, λ), the secant t
//! in a norm scaled by 1 mm, 1 mrad, 0.1 rad/s) around the fold to λ = 1
//! ([`Steady::folded`]). With every friction element sticking the Shimms wagon's branch folds
//! at 89–96 % of the freight paper's R 601 m curvature (30–90 km/h) and at 60 % of R 400 m's.
//!
//! # Stability
//! The solution's [`Stability`]: the eigenvalues of the Jacobian of [`Model::rates`] about it
//! (as [`crate::hunting`]'s linearisation). An equilibrium with a growth rate above
//! [`STABILITY_TOLERANCE`] is unstable: a time-domain run does not settle on it, and its means
//! (a limit cycle's) need not be this solution. With every friction element sticking the
//! Lenoir links and side bearers no longer dissipate, and the Shimms wagon hunts in the paper's
//! R 601 m curve at 90 km/h (a limit cycle at 7.4 Hz, Q of wheel 1R 133 ± 86 kN before the
//! Lenoir revision of issue 27, 88 ± 81 kN with a 38 Hz peak after it, the same at 0.5 and
//! 0.25 ms steps): its steady solution there is an unstable equilibrium (48 1/s at 48 Hz).
//!
//! ## References
//! - Freight derailment paper (shared/papers/freight-derailment-rsm.txt) §2.2–2.3, Appendix A:
//!   the wagon and its elements; research note shared/research/simulator.md §1–5: the model.
//! - Quasi-static curving as a solution of the dynamic model's equations with the time
//!   derivatives set to zero: VAMPIRE's and SIMPACK's quasi-static analyses (their manuals'
//!   descriptions; not reproduced numerically here).

use crate::error::{Result, SimulationError};
use crate::geometry::{KNOT_SPACING, TrackGeometry};
use crate::model::{DOF, ElementKind, Model, TrackInput, WheelForces, Workspace};
use crate::run::{solve, static_equilibrium};
use raildyn_track::{CurveDirection, Element as TrackElement, Layout};

/// Largest residual force [N] (or moment [N·m]) at which Newton's method stops.
pub const TOLERANCE: f64 = 1e-2;
/// Newton iterations allowed per continuation step.
pub const MAX_ITERATIONS: usize = 25;
/// Halvings of Newton's step allowed per iteration before a damped step is tried.
pub const MAX_HALVINGS: usize = 6;
/// Levenberg–Marquardt's first damping μ in an iteration [-] (relative to the diagonal of JᵀJ).
pub const INITIAL_DAMPING: f64 = 1e-6;
/// Factor on μ after a damped trial that does not reduce ‖r‖₂ [-].
pub const DAMPING_RISE: f64 = 10.0;
/// Damped trials per iteration.
pub const MAX_DAMPINGS: usize = 16;
/// Central-difference step of the Jacobian, in the unknown's unit [m, rad, rad/s, m/s²].
pub const DIFFERENCE_STEP: f64 = 1e-7;
/// The first continuation step Δλ [-]: small, so that the continuation follows the branch of
/// solutions through the static state (Newton directly at λ = 1 may converge to another
/// equilibrium: wheels lifted, Y/Q near 2, strongly unstable).
pub const FIRST_CONTINUATION_STEP: f64 = 1.0 / 16.0;
/// The largest continuation step Δλ [-].
pub const LARGEST_CONTINUATION_STEP: f64 = 1.0 / 8.0;
/// Factor on the continuation step Δλ after a step that converges [-].
pub const CONTINUATION_GROWTH: f64 = 2.0;
/// Smallest continuation step Δλ [-]: below it the branch is taken to fold, and the
/// continuation goes on by arc length.
pub const MIN_CONTINUATION_STEP: f64 = 1.0 / 512.0;
/// How far a constant curve's curvature may vary under the vehicle [1/m] (rounding of the
/// sampled geometry; a curve of 10 km radius is 1e-4 1/m).
pub const CURVATURE_TOLERANCE: f64 = 1e-12;
/// How far its cant angle may vary under the vehicle [rad].
pub const CANT_TOLERANCE: f64 = 1e-12;

/// Where a steady curving solution is sought.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SteadyOptions {
    /// Speed V [m/s] (finite, > 0).
    pub speed: f64,
    /// The vehicle's reference distance S along the layout [m]: each body sits at S + X_b, on a
    /// constant curve.
    pub distance: f64,
}

/// A wheelset's attitude relative to the track.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WheelsetAttitude {
    /// Lateral displacement of the wheelset's centre from the track's centre line y [m] (+ left,
    /// in the track plane).
    pub lateral: f64,
    /// Yaw relative to the track's tangent at the wheelset ψ [rad] (+ nose left, about the
    /// track normal; the body's state is relative to its own track-following frame, so this is
    /// its yaw slot).
    pub yaw: f64,
    /// Angle of attack α [rad]: the yaw relative to the tangent, positive when the wheelset is
    /// turned towards the outer rail (the leading outer flange running into it): α = −ψ in a
    /// left-hand curve (κ ≥ 0, tangent track included), α = ψ in a right-hand one.
    pub angle_of_attack: f64,
}

/// The steady curving solution.
#[derive(Debug, Clone, PartialEq)]
pub struct Steady {
    /// The state (positions; velocities 0 but each wheelset's spin-rate perturbation β̇ in its
    /// pitch velocity slot [rad/s]; sliders at their static values), as [`Model::state_len`].
    pub state: Vec<f64>,
    /// Wheel forces per wheelset, leading first: (left, right) (Y on the rail + left, Q
    /// downward [N]).
    pub wheels: Vec<[WheelForces; 2]>,
    /// Per wheelset, leading first: its attitude relative to the track.
    pub wheelsets: Vec<WheelsetAttitude>,
    /// Newton iterations, summed over the continuation's steps.
    pub iterations: usize,
    /// Largest residual force or moment at the solution [N or N·m].
    pub residual: f64,
    /// Continuation steps: the curvatures (and cants) solved on the way from the static state,
    /// the last the curve's own.
    pub continuation: usize,
    /// The smallest continuation step Δλ taken [-].
    pub smallest_step: f64,
    /// Whether the branch through the static state folded on the way (module docs, # Solution):
    /// the solution lies beyond a turning point, on a branch that a run reaches by a jump.
    pub folded: bool,
    /// The equilibrium's stability: the eigenvalues of the linearisation of [`Model::rates`]
    /// about it (module docs, # Stability).
    pub stability: Stability,
    /// The friction elements whose stuck force exceeds their Coulomb limit μN at the solution
    /// (in the order of the model's elements): friction that can slide would not hold this
    /// state (a VAMPIRE-like quasi-static run lets them slide).
    pub overloaded: Vec<Overloaded>,
    /// Whether an anchor element restrains the whole vehicle's longitudinal position.
    pub anchored: bool,
    /// Acceleration a of the frames [m/s²] for a vehicle without an anchor (module docs; −: a
    /// deceleration); 0 with one.
    pub longitudinal_acceleration: f64,
}

/// A stuck friction element carrying more than its Coulomb limit.
#[derive(Debug, Clone, PartialEq)]
pub struct Overloaded {
    /// The element's name (as in the vehicle file).
    pub name: String,
    /// The size of its force [N].
    pub force: f64,
    /// Its limit μN at the solution [N].
    pub limit: f64,
}

/// The stability of a steady solution: the eigenvalues λ of J = ∂f/∂x of [`Model::rates`] about
/// it (every state, velocities and sliders included; central differences as
/// [`crate::hunting::jacobian`]), those with |λ| < [`crate::hunting::SLOWEST`] left out (the
/// free motions: the spin angles, the sliders held by sticking friction, a longitudinal drift).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stability {
    /// The largest growth rate max Re λ [1/s] (< 0: every motion decays).
    pub growth_rate: f64,
    /// That eigenvalue's frequency |Im λ|/2π [Hz] (0 for a real one).
    pub frequency: f64,
    /// Whether the growth rate is at most [`STABILITY_TOLERANCE`]: a run started near the
    /// solution returns to it; otherwise the solution is an unstable equilibrium, which a
    /// time-domain run leaves (a limit cycle, hunting).
    pub stable: bool,
}

/// Largest growth rate [1/s] of a stable solution (the differences' rounding moves the
/// eigenvalues by about 1e-3 1/s).
pub const STABILITY_TOLERANCE: f64 = 1e-2;

/// The [`Stability`] of `state` at `speed` [m/s] on ideal track `geometry` at `s` [m].
fn stability(
    model: &Model,
    geometry: &TrackGeometry,
    s: f64,
    state: &[f64],
    speed: f64,
) -> Result<Stability> {
    let j = crate::hunting::jacobian(model, geometry, s, state, speed)?;
    let invalid = || SimulationError::Invalid {
        name: "eigenvalues of the steady solution's linearisation at V [m/s]",
        expected: "a convergent eigensolver and finite eigenvalues",
        value: speed,
    };
    let values = j.eigenvalues().map_err(|_| invalid())?;
    if values
        .iter()
        .any(|z| !(z.re.is_finite() && z.im.is_finite()))
    {
        return Err(invalid());
    }
    let (growth_rate, omega) = values
        .iter()
        .filter(|z| z.norm() >= crate::hunting::SLOWEST)
        .map(|z| (z.re, z.im.abs()))
        .fold((f64::NEG_INFINITY, 0.0), |best, z| {
            if z.0 > best.0 { z } else { best }
        });
    Ok(Stability {
        growth_rate,
        frequency: omega / std::f64::consts::TAU,
        stable: growth_rate <= STABILITY_TOLERANCE,
    })
}

/// What Newton's method solves for: the state's slots and, for a vehicle without an anchor, the
/// frames' acceleration.
struct Problem<'a> {
    model: &'a Model,
    /// Indices into the state.
    slots: Vec<usize>,
    /// Whether the acceleration is the last unknown.
    accelerating: bool,
    /// Per body, (m, I_y) [kg, kg·m²].
    inertia: Vec<(f64, f64)>,
}

impl Problem<'_> {
    fn unknowns(&self) -> usize {
        self.slots.len() + usize::from(self.accelerating)
    }

    /// The residual at unknowns `x` (written into `state`).
    fn residual(
        &self,
        track: &TrackInput<'_>,
        s: f64,
        x: &[f64],
        state: &mut [f64],
        ws: &mut Workspace,
    ) -> Result<Vec<f64>> {
        for (&i, &v) in self.slots.iter().zip(x) {
            state[i] = v;
        }
        let a = if self.accelerating {
            x[self.slots.len()]
        } else {
            0.0
        };
        self.model.forces(track, s, state, false, ws)?;
        let r0 = self.model.contact.radius;
        let mut r = Vec::with_capacity(DOF * self.inertia.len());
        for (b, body) in self.model.bodies().iter().enumerate() {
            let (m, iy) = self.inertia[b];
            for axis in 0..DOF {
                let mut f = ws.forces[b][axis];
                if axis == 0 {
                    f -= m * a;
                }
                if axis == 4 && body.wheelset {
                    f -= iy * a / r0;
                }
                r.push(f);
            }
        }
        Ok(r)
    }
}

/// The largest |residual|, NaN if any is NaN (a NaN force must not read as converged).
fn largest(r: &[f64]) -> f64 {
    r.iter()
        .map(|v| v.abs())
        .fold(0.0_f64, |m, v| if v > m || v.is_nan() { v } else { m })
}

/// The residual's Euclidean norm [N, N·m mixed] (NaN if any is NaN).
fn norm(r: &[f64]) -> f64 {
    r.iter().map(|v| v * v).sum::<f64>().sqrt()
}

/// Checks that the curve under every body at reference distance `s` is constant.
/// The foremost and the rearmost body's x [m].
fn check_constant(model: &Model, geometry: &TrackGeometry, s: f64) -> Result<(f64, f64)> {
    let not_constant = |body: &str, what: String| SimulationError::SteadyNotConstant {
        distance: s,
        body: body.to_owned(),
        what,
    };
    let xs = model.bodies().iter().map(|b| b.position[0]);
    let (front, rear) = (
        xs.clone().fold(f64::MIN, f64::max),
        xs.fold(f64::MAX, f64::min),
    );
    let reference = geometry
        .at(s + rear)
        .map_err(|_| not_constant("the rearmost body", "outside the layout".to_owned()))?;
    // Every body's position, and every knot between the rearmost and the foremost.
    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
    let knots = ((front - rear) / KNOT_SPACING).ceil() as usize;
    #[allow(clippy::cast_precision_loss)]
    let between = (0..=knots).map(|k| {
        (
            "the track between the bodies",
            (rear + KNOT_SPACING * k as f64).min(front),
        )
    });
    let bodies = model
        .bodies()
        .iter()
        .map(|b| (b.name.as_str(), b.position[0]));
    for (name, x) in bodies.chain(between) {
        let g = geometry
            .at(s + x)
            .map_err(|_| not_constant(name, format!("s = {} m is outside the layout", s + x)))?;
        if (g.curvature - reference.curvature).abs() > CURVATURE_TOLERANCE
            || g.curvature_rate.abs() > CURVATURE_TOLERANCE
        {
            return Err(not_constant(
                name,
                format!(
                    "curvature {} 1/m at s = {} m, {} 1/m at s = {} m",
                    g.curvature,
                    s + x,
                    reference.curvature,
                    s + rear
                ),
            ));
        }
        if (g.cant_angle - reference.cant_angle).abs() > CANT_TOLERANCE {
            return Err(not_constant(
                name,
                format!(
                    "cant angle {} rad at s = {} m, {} rad at s = {} m",
                    g.cant_angle,
                    s + x,
                    reference.cant_angle,
                    s + rear
                ),
            ));
        }
    }
    Ok((front, rear))
}

/// The steady curving solution of `model` at `options.distance` on `layout` (ideal track, sampled
/// as a run samples it: [`TrackGeometry`] at [`KNOT_SPACING`]) at `options.speed` (module
/// docs). The model is left in static equilibrium (its static signals set) with its friction
/// elements sticking ([`Model::set_friction_stick`]).
///
/// # Errors
/// [`SimulationError::Invalid`] for a speed not finite and > 0;
/// [`SimulationError::SteadyNotConstant`] if the curve's curvature or cant varies under the
/// vehicle (or a body is off the layout) at S; the statics' and the layout's errors;
/// [`SimulationError::Steady`] if Newton's method fails at every continuation;
/// [`SimulationError::SteadyNotFinite`] if a residual is NaN or infinite.
///
/// # Examples
/// ```
/// use raildyn_simulation::file::{VehicleOptions, read};
/// use raildyn_simulation::steady::{SteadyOptions, TOLERANCE, steady_curving};
/// use raildyn_track::Layout;
///
/// let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures");
/// let mut v = read(&root.join("wagons/shimms-y21.toml"), &VehicleOptions::default())?;
/// let layout = Layout::read_toml(&root.join("track/freight-curve-r601.toml"))?;
/// let options = SteadyOptions { speed: 90.0 / 3.6, distance: 350.0 };
/// let steady = steady_curving(&mut v.model, &layout, &options)?;
/// assert!(steady.residual <= TOLERANCE);
/// // A left-hand curve above its balance speed: the wheels push the rails outwards (right).
/// let sum_y: f64 = steady.wheels.iter().map(|w| w[0].y + w[1].y).sum();
/// assert!(sum_y < 0.0);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn steady_curving(
    model: &mut Model,
    layout: &Layout,
    options: &SteadyOptions,
) -> Result<Steady> {
    let SteadyOptions { speed, distance } = *options;
    if !(speed.is_finite() && speed > 0.0) {
        return Err(SimulationError::Invalid {
            name: "speed V [m/s]",
            expected: "finite and > 0",
            value: speed,
        });
    }
    let geometry = TrackGeometry::new(layout, KNOT_SPACING)?;
    let (front, rear) = check_constant(model, &geometry, distance)?;
    let here = layout.at(distance + rear)?;
    let statics = static_equilibrium(model)?;
    model.set_friction_stick(true);
    let model: &Model = model;
    let nb = model.bodies().len();
    let anchored = model
        .elements()
        .iter()
        .any(|e| matches!(e.kind, ElementKind::Anchor { stiffness, .. } if stiffness > 0.0));
    let slots: Vec<usize> = (0..nb)
        .flat_map(|b| {
            let wheelset = model.bodies()[b].wheelset;
            (0..DOF)
                .filter(move |&a| !(wheelset && a == 4))
                .filter(move |&a| anchored || !(b == 0 && a == 0))
                .map(move |a| DOF * b + a)
                .chain(wheelset.then_some(DOF * (nb + b) + 4))
        })
        .collect();
    let problem = Problem {
        model,
        slots,
        accelerating: !anchored,
        inertia: model
            .bodies()
            .iter()
            .map(|b| (b.mass, b.inertia[1]))
            .collect(),
    };
    let mut ws = model.workspace();
    // The curve scaled by λ (curvature and cant: the cant deficiency scales with it), on a
    // layout of that curve alone, with the vehicle's rearmost body 10 m from its start.
    let margin = 10.0;
    let scaled = |lambda: f64| -> Result<TrackGeometry> {
        let element = if here.curvature == 0.0 {
            TrackElement::Tangent {
                length: front - rear + 2.0 * margin,
            }
        } else {
            TrackElement::Curve {
                length: front - rear + 2.0 * margin,
                radius: 1.0 / (lambda * here.curvature.abs()),
                direction: if here.curvature > 0.0 {
                    CurveDirection::Left
                } else {
                    CurveDirection::Right
                },
                cant: lambda * here.cant.abs(),
            }
        };
        let curve = Layout::new(
            "steady curving continuation",
            layout.gauge(),
            layout.rail_distance(),
            &[element],
        )?;
        TrackGeometry::new(&curve, KNOT_SPACING)
    };
    // Natural continuation in λ from the static state (λ = 0) to the curve (λ = 1), with a
    // secant predictor; a step whose Newton iterations fail is halved, one that converges lets
    // the next grow by CONTINUATION_GROWTH.
    let mut state = statics.state.clone();
    let mut x: Vec<f64> = problem.slots.iter().map(|&i| state[i]).collect();
    if problem.accelerating {
        x.push(0.0);
    }
    let mut iterations = 0;
    let (mut lambda, mut step) = (0.0_f64, FIRST_CONTINUATION_STEP);
    let mut previous: Option<(f64, Vec<f64>)> = None;
    let mut stages = 0;
    let mut smallest_step = FIRST_CONTINUATION_STEP;
    let mut folds = 0;
    while lambda < 1.0 {
        let next = (lambda + step).min(1.0);
        let mut trial = x.clone();
        if let Some((lp, xp)) = &previous {
            let f = (next - lambda) / (lambda - lp);
            for (t, (v, p)) in trial.iter_mut().zip(x.iter().zip(xp)) {
                *t = v + f * (v - p);
            }
        }
        let g = scaled(next)?;
        let outcome = newton(
            &problem,
            &ideal(&g, speed),
            margin - rear,
            &mut trial,
            &mut state,
            &mut ws,
            &mut iterations,
        );
        match outcome {
            Ok(_) => {
                stages += 1;
                smallest_step = smallest_step.min(next - lambda);
                previous = Some((lambda, std::mem::replace(&mut x, trial)));
                lambda = next;
                step = (step * CONTINUATION_GROWTH).min(LARGEST_CONTINUATION_STEP);
            }
            Err(e @ SimulationError::SteadyNotFinite { .. }) => return Err(e),
            Err(SimulationError::Steady { residual, .. }) => {
                step *= 0.5;
                if step >= MIN_CONTINUATION_STEP {
                    continue;
                }
                // A fold: the branch turns back in λ. Follow it by its arc length from the
                // last two solutions.
                let Some((lp, xp)) = &previous else {
                    return Err(SimulationError::Steady {
                        what: "the continuation in curvature stalls at its first step",
                        iterations,
                        residual,
                    });
                };
                let geometry_at = |l: f64| scaled(l);
                x = arclength(
                    &problem,
                    &geometry_at,
                    speed,
                    margin - rear,
                    ((xp, *lp), (&x, lambda)),
                    &mut state,
                    &mut ws,
                    &mut iterations,
                )?;
                folds += 1;
                lambda = 1.0;
            }
            Err(e) => return Err(e),
        }
    }
    // The curve itself (the layout's own sampling at S).
    let residual = newton(
        &problem,
        &ideal(&geometry, speed),
        distance,
        &mut x,
        &mut state,
        &mut ws,
        &mut iterations,
    )?;
    problem.residual(&ideal(&geometry, speed), distance, &x, &mut state, &mut ws)?;
    let left = here.curvature >= 0.0;
    let wheelsets = model
        .wheelsets
        .iter()
        .map(|&b| {
            let (lateral, yaw) = (state[DOF * b + 1], state[DOF * b + 5]);
            WheelsetAttitude {
                lateral,
                yaw,
                angle_of_attack: if left { -yaw } else { yaw },
            }
        })
        .collect();
    let wheels = ws.wheels.clone();
    // The stuck friction elements that carry more than μN: a state that friction able to
    // slide could not hold.
    let forces =
        model.element_forces_at(&ideal(&geometry, speed), distance, &state, false, &mut ws)?;
    let normals = model.friction_normals(&ws);
    let overloaded = model
        .elements()
        .iter()
        .zip(&forces)
        .zip(&normals)
        .filter_map(|((e, f), normal)| match (&e.kind, normal) {
            (ElementKind::Friction { friction, .. }, Some(n)) => {
                let force = (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt();
                let limit = friction * n;
                (force > limit).then(|| Overloaded {
                    name: e.name.clone(),
                    force,
                    limit,
                })
            }
            _ => None,
        })
        .collect();
    let stability = stability(model, &geometry, distance, &state, speed)?;
    Ok(Steady {
        overloaded,
        wheels,
        stability,
        state,
        wheelsets,
        iterations,
        residual,
        continuation: stages,
        smallest_step,
        folded: folds > 0,
        anchored,
        longitudinal_acceleration: if problem.accelerating {
            x[problem.slots.len()]
        } else {
            0.0
        },
    })
}

/// A weighted inner product's scale σ of each unknown (module docs): 1 mm or 1 mrad for a
/// displacement, 0.1 rad/s for a spin rate, 0.01 m/s² for the acceleration; λ's is 1.
fn arc_scales(problem: &Problem<'_>) -> Vec<f64> {
    let positions = DOF * problem.inertia.len();
    let mut scales: Vec<f64> = problem
        .slots
        .iter()
        .map(|&i| if i < positions { 1e-3 } else { 0.1 })
        .collect();
    if problem.accelerating {
        scales.push(0.01);
    }
    scales.push(1.0);
    scales
}

/// A solution of the continuation: the unknowns and λ.
type Solution<'a> = (&'a [f64], f64);

/// Pseudo-arclength continuation (Keller) from the solutions `before` = (x₀, λ₀) and `last` =
/// (x₁, λ₁) along the branch they lie on, to λ = 1: each step predicts z = (x, λ) along the
/// secant, then solves F(x, λ) = 0 with ⟨t, z − z_pred⟩ = 0 (the hyperplane through the
/// prediction normal to the secant t, in the norm of [`arc_scales`]) by Newton's method. The
/// unknowns at λ = 1.
#[allow(clippy::too_many_arguments)]
fn arclength(
    problem: &Problem<'_>,
    geometry_at: &dyn Fn(f64) -> Result<TrackGeometry>,
    speed: f64,
    s: f64,
    (before, last): (Solution<'_>, Solution<'_>),
    state: &mut [f64],
    ws: &mut Workspace,
    iterations: &mut usize,
) -> Result<Vec<f64>> {
    let n = problem.unknowns();
    let sigma = arc_scales(problem);
    let stalled = |iterations, residual| SimulationError::Steady {
        what: "the continuation past a fold of the branch stalls",
        iterations,
        residual,
    };
    let join = |x: &[f64], l: f64| -> Vec<f64> { x.iter().copied().chain([l]).collect() };
    let weighted = |a: &[f64], b: &[f64]| -> f64 {
        a.iter()
            .zip(b)
            .zip(&sigma)
            .map(|((u, v), w)| u * v / (w * w))
            .sum()
    };
    let mut z = join(last.0, last.1);
    let mut tangent: Vec<f64> = z
        .iter()
        .zip(join(before.0, before.1))
        .map(|(a, b)| a - b)
        .collect();
    let mut length = weighted(&tangent, &tangent).sqrt();
    tangent.iter_mut().for_each(|t| *t /= length);
    let residual_at = |z: &[f64], state: &mut [f64], ws: &mut Workspace| -> Result<Vec<f64>> {
        // λ ≤ 0 (or NaN): the branch has turned back past the straight track.
        if z[n].is_nan() || z[n] <= 0.0 {
            return Err(stalled(0, f64::NAN));
        }
        let g = geometry_at(z[n])?;
        problem.residual(&ideal(&g, speed), s, &z[..n], state, ws)
    };
    let mut last_residual = f64::NAN;
    for _ in 0..ARC_STEPS {
        let prediction: Vec<f64> = z
            .iter()
            .zip(&tangent)
            .map(|(v, t)| v + length * t)
            .collect();
        let mut trial = prediction.clone();
        let mut converged = false;
        let mut r = residual_at(&trial, state, ws).ok();
        for _ in 0..ARC_ITERATIONS {
            let Some(rr) = r.clone() else { break };
            last_residual = largest(&rr);
            if last_residual <= TOLERANCE {
                converged = true;
                break;
            }
            *iterations += 1;
            // [∂F/∂x  ∂F/∂λ; t/σ²]·Δz = −[F; ⟨t, z − z_pred⟩].
            let m = n + 1;
            let mut a = vec![0.0; m * m];
            let mut failed = false;
            for c in 0..m {
                let h = if c == n { 1e-6 } else { DIFFERENCE_STEP };
                let keep = trial[c];
                trial[c] = keep + h;
                let plus = residual_at(&trial, state, ws);
                trial[c] = keep - h;
                let minus = residual_at(&trial, state, ws);
                trial[c] = keep;
                let (Ok(plus), Ok(minus)) = (plus, minus) else {
                    failed = true;
                    break;
                };
                for row in 0..n {
                    a[row * m + c] = (plus[row] - minus[row]) / (2.0 * h);
                }
                a[n * m + c] = tangent[c] / (sigma[c] * sigma[c]);
            }
            if failed {
                break;
            }
            let offset: Vec<f64> = trial.iter().zip(&prediction).map(|(v, p)| v - p).collect();
            let mut step: Vec<f64> = rr
                .iter()
                .map(|v| -v)
                .chain([-weighted(&tangent, &offset)])
                .collect();
            if !solve(&mut a, &mut step, m) {
                break;
            }
            let mut factor = 1.0;
            let mut accepted = false;
            for _ in 0..=MAX_HALVINGS {
                let candidate: Vec<f64> = trial
                    .iter()
                    .zip(&step)
                    .map(|(v, d)| v + factor * d)
                    .collect();
                if let Ok(rc) = residual_at(&candidate, state, ws)
                    && (largest(&rc) < largest(&rr) || norm(&rc) < norm(&rr))
                {
                    trial = candidate;
                    r = Some(rc);
                    accepted = true;
                    break;
                }
                factor *= 0.5;
            }
            if !accepted {
                break;
            }
        }
        if !converged {
            length *= 0.5;
            if length < ARC_MIN_STEP {
                return Err(stalled(*iterations, last_residual));
            }
            continue;
        }
        if trial[n] >= 1.0 {
            // Past λ = 1: interpolate to it along the last step and solve there.
            let f = (1.0 - z[n]) / (trial[n] - z[n]);
            let mut x: Vec<f64> = z[..n]
                .iter()
                .zip(&trial[..n])
                .map(|(a, b)| a + f * (b - a))
                .collect();
            let g = geometry_at(1.0)?;
            newton(problem, &ideal(&g, speed), s, &mut x, state, ws, iterations)?;
            return Ok(x);
        }
        let secant: Vec<f64> = trial.iter().zip(&z).map(|(a, b)| a - b).collect();
        let size = weighted(&secant, &secant).sqrt();
        tangent = secant.iter().map(|v| v / size).collect();
        z = trial;
        length = (length * CONTINUATION_GROWTH).min(ARC_MAX_STEP);
    }
    Err(stalled(*iterations, last_residual))
}

/// Arc-length steps allowed past a fold.
pub const ARC_STEPS: usize = 400;
/// Newton iterations per arc-length step.
pub const ARC_ITERATIONS: usize = 15;
/// Smallest arc-length step (in the norm of the scales σ) [-].
pub const ARC_MIN_STEP: f64 = 1e-4;
/// Largest arc-length step [-].
pub const ARC_MAX_STEP: f64 = 0.5;

/// Ideal track on `geometry` at `speed` [m/s].
fn ideal(geometry: &TrackGeometry, speed: f64) -> TrackInput<'_> {
    TrackInput {
        geometry,
        irregularities: None,
        speed,
        fade_in: None,
    }
}

/// Newton's method at one speed from `x`; the largest residual at the solution, the iterations
/// added to `iterations`.
fn newton(
    problem: &Problem<'_>,
    track: &TrackInput<'_>,
    s: f64,
    x: &mut Vec<f64>,
    state: &mut [f64],
    ws: &mut Workspace,
    iterations: &mut usize,
) -> Result<f64> {
    let n = problem.unknowns();
    let failed = |what, iterations, residual| SimulationError::Steady {
        what,
        iterations,
        residual,
    };
    let mut r = problem.residual(track, s, x, state, ws).map_err(|_| {
        failed(
            "the start is beyond the contact tables",
            *iterations,
            f64::NAN,
        )
    })?;
    let mut done = 0;
    // A NaN residual enters the loop and is reported there.
    while largest(&r).is_nan() || largest(&r) > TOLERANCE {
        if !largest(&r).is_finite() {
            return Err(SimulationError::SteadyNotFinite {
                iterations: *iterations,
            });
        }
        if done == MAX_ITERATIONS {
            return Err(failed("no convergence", *iterations, largest(&r)));
        }
        done += 1;
        *iterations += 1;
        let mut jacobian = vec![0.0; n * n];
        for c in 0..n {
            let keep = x[c];
            x[c] = keep + DIFFERENCE_STEP;
            let plus = problem.residual(track, s, x, state, ws);
            x[c] = keep - DIFFERENCE_STEP;
            let minus = problem.residual(track, s, x, state, ws);
            x[c] = keep;
            let (Ok(plus), Ok(minus)) = (plus, minus) else {
                return Err(failed(
                    "a difference step of the Jacobian is beyond the contact tables",
                    *iterations,
                    largest(&r),
                ));
            };
            for row in 0..n {
                jacobian[row * n + c] = (plus[row] - minus[row]) / (2.0 * DIFFERENCE_STEP);
            }
        }
        let before = largest(&r);
        let before_norm = norm(&r);
        let mut accepted = false;
        // Newton's step, halved at most MAX_HALVINGS times until the residual falls.
        let mut step: Vec<f64> = r.iter().map(|v| -v).collect();
        let mut factor = 1.0;
        if solve(&mut jacobian.clone(), &mut step, n) {
            for _ in 0..=MAX_HALVINGS {
                let trial: Vec<f64> = x.iter().zip(&step).map(|(v, d)| v + factor * d).collect();
                // A trial beyond the contact tables is as bad as one that does not reduce the
                // residual: the step is halved.
                if let Ok(rt) = problem.residual(track, s, &trial, state, ws)
                    && (largest(&rt) < before || norm(&rt) < before_norm)
                {
                    *x = trial;
                    r = rt;
                    accepted = true;
                    break;
                }
                factor *= 0.5;
            }
        }
        // Else Levenberg–Marquardt steps, (JᵀJ + μ·diag JᵀJ)·d = −Jᵀr, μ raised until ‖r‖₂
        // falls.
        let mut damped = 0;
        if !accepted {
            let (normal, gradient) = normal_equations(&jacobian, &r, n);
            let floor = 1e-12 * (0..n).fold(0.0_f64, |m, i| m.max(normal[i * n + i]));
            let mut damping = INITIAL_DAMPING;
            while damped < MAX_DAMPINGS && !accepted {
                damped += 1;
                let mut a = normal.clone();
                for i in 0..n {
                    a[i * n + i] += damping * normal[i * n + i].max(floor);
                }
                let mut step = gradient.clone();
                if solve(&mut a, &mut step, n) {
                    let trial: Vec<f64> = x.iter().zip(&step).map(|(v, d)| v + d).collect();
                    if let Ok(rt) = problem.residual(track, s, &trial, state, ws)
                        && norm(&rt) < before_norm
                    {
                        *x = trial;
                        r = rt;
                        accepted = true;
                    }
                }
                damping *= DAMPING_RISE;
            }
        }
        if !accepted {
            return Err(failed(
                "neither Newton's step nor a damped one reduces the residual",
                *iterations,
                before,
            ));
        }
    }
    // The state holds the last trial's unknowns: write the accepted ones.
    for (&i, &v) in problem.slots.iter().zip(x.iter()) {
        state[i] = v;
    }
    Ok(largest(&r))
}

/// JᵀJ and −Jᵀr of the n×n row-major `jacobian` and the residual `r`.
fn normal_equations(jacobian: &[f64], r: &[f64], n: usize) -> (Vec<f64>, Vec<f64>) {
    let mut normal = vec![0.0; n * n];
    let mut gradient = vec![0.0; n];
    for k in 0..n {
        let row = &jacobian[k * n..(k + 1) * n];
        for (i, &jki) in row.iter().enumerate() {
            if jki == 0.0 {
                continue;
            }
            gradient[i] -= jki * r[k];
            for (entry, &jkj) in normal[i * n..(i + 1) * n].iter_mut().zip(row) {
                *entry += jki * jkj;
            }
        }
    }
    (normal, gradient)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::file::{VehicleOptions, read};
    use raildyn_track::Layout;

    fn fixtures() -> std::path::PathBuf {
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures")
    }

    fn layout() -> Layout {
        Layout::read_toml(&fixtures().join("track/freight-curve-r601.toml")).expect("fixture")
    }

    fn wagon(options: &VehicleOptions) -> Model {
        read(&fixtures().join("wagons/shimms-y21.toml"), options)
            .expect("fixture")
            .model
    }

    /// The freight paper's wagon in its curve at 90 km/h: converged, every residual below the
    /// tolerance, the wheel loads summing to the weight's component along the track normal plus
    /// the centrifugal one (the frames' loads balance the contact's).
    #[test]
    fn the_wagon_in_the_papers_curve() {
        let mut model = wagon(&VehicleOptions::default());
        let speed = 90.0 / 3.6;
        let steady = steady_curving(
            &mut model,
            &layout(),
            &SteadyOptions {
                speed,
                distance: 350.0,
            },
        )
        .expect("solves");
        // The frames' lateral load −M·a_q is carried by the rails: ΣY = −M·a_q to the
        // frames' small relative rotations (the bodies' frames head along their own tangents).
        let curve = layout().at(350.0).expect("fixture");
        let a_q = speed * speed * curve.curvature * curve.cant_angle.cos()
            - crate::model::GRAVITY * curve.cant_angle.sin();
        let sum_y: f64 = steady.wheels.iter().map(|w| w[0].y + w[1].y).sum();
        let expected = -model.total_mass() * a_q;
        assert!(
            (sum_y - expected).abs() < 0.01 * expected.abs(),
            "ΣY {sum_y} N, −M·a_q {expected} N"
        );
        assert!(steady.residual <= TOLERANCE);
        assert!(model.friction_sticks());
        assert!(steady.anchored);
        // Stuck, the wagon hunts there (a 7.4 Hz limit cycle in the time domain, module docs):
        // the branch through the static state folds before the curve, and the solution past
        // the fold is an unstable equilibrium.
        assert!(steady.folded);
        // Stuck, the friction holds far more than μN somewhere (the bogies' yaw against the
        // body): not a state that sliding friction could hold.
        assert!(
            steady.overloaded.iter().any(|o| o.force > 2.0 * o.limit),
            "{:?}",
            steady.overloaded
        );
        assert!(!steady.stability.stable, "{:?}", steady.stability);
    }

    /// The Manchester coach (no friction elements, its primary and secondary suspensions
    /// damped) in a standard-gauge curve of the paper's radius and cant at 90 km/h: a stable
    /// equilibrium, reached without a fold (its linearisation's critical speed on tangent track
    /// is 312 km/h, README's `hunting`).
    #[test]
    fn the_coach_in_a_curve_is_a_stable_equilibrium() {
        let mut model = read(
            &fixtures().join("wagons/manchester-vehicle1.toml"),
            &VehicleOptions::default(),
        )
        .expect("fixture")
        .model;
        let curve = Layout::new(
            "R 601 m, standard gauge",
            1.435,
            1.5,
            &[TrackElement::Curve {
                length: 100.0,
                radius: 601.0,
                direction: CurveDirection::Left,
                cant: 0.1185,
            }],
        )
        .expect("test input");
        let steady = steady_curving(
            &mut model,
            &curve,
            &SteadyOptions {
                speed: 90.0 / 3.6,
                distance: 50.0,
            },
        )
        .expect("solves");
        assert!(steady.residual <= TOLERANCE);
        assert!(!steady.folded);
        assert!(steady.stability.stable, "{:?}", steady.stability);
    }

    /// S = 150 m lies in the entry transition of the paper's curve: refused, naming S.
    #[test]
    fn a_curve_that_varies_under_the_vehicle_is_refused() {
        let mut model = wagon(&VehicleOptions::default());
        let r = steady_curving(
            &mut model,
            &layout(),
            &SteadyOptions {
                speed: 25.0,
                distance: 150.0,
            },
        );
        assert!(
            matches!(r, Err(SimulationError::SteadyNotConstant { distance, .. }) if distance.to_bits() == 150.0_f64.to_bits()),
            "{r:?}"
        );
        let message = r.expect_err("refused").to_string();
        assert!(message.contains("S = 150 m"), "{message}");
    }

    /// A speed that is not finite and > 0 is refused.
    #[test]
    fn a_bad_speed_is_refused() {
        let mut model = wagon(&VehicleOptions::default());
        for speed in [0.0, -1.0, f64::NAN] {
            let r = steady_curving(
                &mut model,
                &layout(),
                &SteadyOptions {
                    speed,
                    distance: 350.0,
                },
            );
            assert!(
                matches!(r, Err(SimulationError::Invalid { .. })),
                "{speed}: {r:?}"
            );
        }
    }
}
