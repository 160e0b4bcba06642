//! Critical speed: the lowest speed at which an oscillatory mode's real part crosses zero.
//!
//! The stability margin is g(V) = max Re λ over the oscillatory eigenvalues of S(V) (rigid-body
//! zero modes and real eigenvalues excluded). A scan over the speed range brackets every sign
//! change of g; each bracket is refined by the Illinois variant of regula falsi until it is
//! narrower than the tolerance (default 1e-6 m/s). The lowest + crossing is the critical speed;
//! later crossings (re-stabilisation, further instabilities) are listed. Failure to converge is
//! reported as data ([`Termination`]), not as an error.
//!
//! g needs eigenvalues only ([`crate::hqr`]); the scan's speeds are independent and solved eight
//! at a time, the QR iteration in lockstep on vector lanes, the batches in parallel (rayon); the
//! brackets' refinements, one speed after the other, also run in parallel. The one eigenvector,
//! of the mode at the critical speed, comes from inverse iteration on the second-order form.

use crate::error::{Result, VehicleError};
use crate::lanes::{LANES, SpeedBatches};
use crate::modal::{self, Complex, Eigensolver, Mode, ModeKind, classify};
use crate::model::Assembled;
use rayon::prelude::*;

/// How a critical-speed search ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Termination {
    /// The bracket of the lowest crossing is narrower than the tolerance.
    Converged,
    /// The iteration limit was reached first; the speed is the bracket's best estimate.
    MaxIterations,
    /// No oscillatory mode is unstable anywhere in the range: "stable up to V".
    StableInRange,
    /// Already unstable at the lowest speed of the range: the critical speed is below it.
    UnstableAtStart,
}

/// Whether a crossing makes the vehicle unstable or stable again.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Direction {
    /// g goes from negative to positive with increasing speed.
    Destabilising,
    /// g goes from positive to negative: re-stabilisation.
    Restabilising,
}

/// One zero crossing of the stability margin.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Crossing {
    /// Speed V [m/s].
    pub speed: f64,
    /// Angular frequency of the crossing mode ω [rad/s].
    pub omega: f64,
    /// Which way it crosses.
    pub direction: Direction,
    /// Regula-falsi iterations used.
    pub iterations: usize,
    /// Final bracket width [m/s].
    pub bracket: f64,
}

/// Options of the search.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SearchOptions {
    /// Lowest speed [m/s] (> 0).
    pub from: f64,
    /// Highest speed [m/s].
    pub to: f64,
    /// Number of scan intervals between them.
    pub scan_intervals: usize,
    /// Bracket width at which a crossing counts as converged [m/s].
    pub tolerance: f64,
    /// Regula-falsi iterations per crossing at most.
    pub max_iterations: usize,
}

impl Default for SearchOptions {
    /// 0.1 … 100 m/s, 50 scan intervals (≈ 2 m/s: an instability window narrower than that can
    /// be missed — raise `scan_intervals` to look closer), 1e-6 m/s, 100 iterations.
    fn default() -> Self {
        Self {
            from: 0.1,
            to: 100.0,
            scan_intervals: 50,
            tolerance: 1e-6,
            max_iterations: 100,
        }
    }
}

/// The result of a critical-speed search.
#[derive(Debug, Clone, PartialEq)]
pub struct CriticalSpeed {
    /// The critical speed V_c [m/s], or `None` when stable in the whole range.
    pub speed: Option<f64>,
    /// The unstable mode at V_c (eigenvalue, shape), when there is one.
    pub mode: Option<Mode>,
    /// Every crossing found in the range, in order of speed.
    pub crossings: Vec<Crossing>,
    /// The upper end of the range: "stable up to" when `speed` is `None`.
    pub searched_to: f64,
    /// How the search ended.
    pub termination: Termination,
    /// Eigenproblems solved.
    pub evaluations: usize,
}

impl CriticalSpeed {
    /// ω at the critical speed [rad/s].
    #[must_use]
    pub fn omega(&self) -> Option<f64> {
        self.mode.as_ref().map(Mode::omega)
    }
}

struct Margin<'a> {
    model: &'a Assembled,
    solver: Eigensolver,
    values: Vec<Complex>,
    evaluations: usize,
}

impl<'a> Margin<'a> {
    fn new(model: &'a Assembled) -> Self {
        let n = 2 * model.dof();
        Self {
            model,
            solver: Eigensolver::new(n, false),
            values: Vec::with_capacity(n),
            evaluations: 0,
        }
    }

    /// g(V) and the ω of the eigenvalue that sets it.
    fn at(&mut self, speed: f64) -> Result<(f64, f64)> {
        self.evaluations += 1;
        self.solver
            .eigenvalues_into(self.model, speed, &mut self.values)?;
        Ok(margin_of(&self.values))
    }
}

/// g = max Re λ over the oscillatory eigenvalues of a spectrum, and the ω of the eigenvalue that
/// sets it; −∞ when none is oscillatory.
fn margin_of(values: &[Complex]) -> (f64, f64) {
    let scale = spectral_scale(values);
    let mut best = (f64::NEG_INFINITY, 0.0);
    for &l in values {
        if classify(l, scale) == ModeKind::Oscillatory && l.1 > 0.0 && l.0 > best.0 {
            best = (l.0, l.1);
        }
    }
    best
}

/// The largest |λ| of a spectrum [1/s].
fn spectral_scale(values: &[Complex]) -> f64 {
    values.iter().map(|l| l.0.hypot(l.1)).fold(0.0, f64::max)
}

/// Find the critical speed of `model` in a speed range.
///
/// # Errors
/// [`VehicleError::InvalidSpeedRange`] for a bad range or zero scan intervals;
/// [`VehicleError::EigenFailure`] when an eigenproblem does not converge.
pub fn critical_speed(model: &Assembled, options: &SearchOptions) -> Result<CriticalSpeed> {
    let o = *options;
    let ok = o.from.is_finite() && o.to.is_finite() && o.from > 0.0 && o.to > o.from;
    if !ok || o.scan_intervals == 0 || o.tolerance.is_nan() || o.tolerance <= 0.0 {
        return Err(VehicleError::InvalidSpeedRange {
            from: o.from,
            to: o.to,
            step: (o.to - o.from) / o.scan_intervals.max(1) as f64,
        });
    }
    let step = (o.to - o.from) / o.scan_intervals as f64;
    #[allow(clippy::cast_precision_loss)]
    let scan: Vec<f64> = (0..=o.scan_intervals)
        .map(|k| {
            if k == o.scan_intervals {
                o.to
            } else {
                o.from + k as f64 * step
            }
        })
        .collect();
    // The scan in batches of LANES speeds (lockstep QR), the batches in parallel.
    let margins: Vec<f64> = scan
        .par_chunks(LANES)
        .map_init(
            || (SpeedBatches::new(model), Vec::new()),
            |(batch, values), speeds| {
                (0..speeds.len())
                    .map(|k| {
                        batch.solve(speeds, k, values)?;
                        Ok(margin_of(values).0)
                    })
                    .collect::<Result<Vec<f64>>>()
            },
        )
        .collect::<Result<Vec<_>>>()?
        .concat();
    let mut evaluations = scan.len();
    let brackets: Vec<((f64, f64), (f64, f64))> = scan
        .iter()
        .zip(&margins)
        .zip(scan.iter().zip(&margins).skip(1))
        .filter(|((_, g0), (_, g1))| (**g0 <= 0.0) != (**g1 <= 0.0))
        .map(|((&v0, &g0), (&v1, &g1))| ((v0, g0), (v1, g1)))
        .collect();
    let refined: Vec<(Crossing, bool, usize)> = brackets
        .par_iter()
        .map(|&(lo, hi)| {
            let mut g = Margin::new(model);
            refine(&mut g, lo, hi, &o).map(|(c, converged)| (c, converged, g.evaluations))
        })
        .collect::<Result<_>>()?;
    let unstable_at_start = margins[0] > 0.0;
    let termination = if unstable_at_start {
        Termination::UnstableAtStart
    } else {
        match refined.first() {
            Some((_, true, _)) => Termination::Converged,
            Some((_, false, _)) => Termination::MaxIterations,
            None => Termination::StableInRange,
        }
    };
    let mut crossings = Vec::with_capacity(refined.len());
    for (c, _, e) in refined {
        evaluations += e;
        crossings.push(c);
    }
    let first = crossings
        .iter()
        .find(|c| c.direction == Direction::Destabilising)
        .copied();
    let (speed, mode) = match (unstable_at_start, first) {
        (false, Some(c)) => (Some(c.speed), least_stable_mode(model, c.speed)?),
        _ => (None, None),
    };
    Ok(CriticalSpeed {
        speed,
        mode,
        crossings,
        searched_to: o.to,
        termination,
        evaluations,
    })
}

/// The oscillatory mode with the largest real part at speed V [m/s] (Im λ > 0), if any.
fn least_stable_mode(model: &Assembled, speed: f64) -> Result<Option<Mode>> {
    let values = Eigensolver::new(2 * model.dof(), false).eigenvalues(model, speed)?;
    let scale = spectral_scale(&values);
    values
        .iter()
        .copied()
        .filter(|&l| l.1 > 0.0 && classify(l, scale) == ModeKind::Oscillatory)
        .max_by(|a, b| a.0.total_cmp(&b.0))
        .map(|eigenvalue| modal::mode_of(model, speed, eigenvalue, scale))
        .transpose()
}

/// Illinois regula falsi on a bracket [a, b] with g(a)·g(b) < 0.
fn refine(
    g: &mut Margin<'_>,
    (mut a, mut ga): (f64, f64),
    (mut b, mut gb): (f64, f64),
    o: &SearchOptions,
) -> Result<(Crossing, bool)> {
    let direction = if ga <= 0.0 {
        Direction::Destabilising
    } else {
        Direction::Restabilising
    };
    let mut side = 0i8;
    let mut omega = 0.0;
    let mut iterations = 0;
    while (b - a).abs() > o.tolerance && iterations < o.max_iterations {
        iterations += 1;
        // Fall back to bisection when the margin jumps (a mode changing kind).
        let mut c = (a * gb - b * ga) / (gb - ga);
        if !(c > a.min(b) && c < a.max(b) && c.is_finite()) {
            c = 0.5 * (a + b);
        }
        let (gc, wc) = g.at(c)?;
        omega = wc;
        if (gc <= 0.0) == (ga <= 0.0) {
            (a, ga) = (c, gc);
            if side == -1 {
                gb *= 0.5;
            }
            side = -1;
        } else {
            (b, gb) = (c, gc);
            if side == 1 {
                ga *= 0.5;
            }
            side = 1;
        }
    }
    let converged = (b - a).abs() <= o.tolerance;
    // The crossing lies between a and b; report the end where g ≥ 0 side meets g ≤ 0: midpoint.
    let speed = 0.5 * (a + b);
    if omega == 0.0 {
        omega = g.at(speed)?.1;
    }
    Ok((
        Crossing {
            speed,
            omega,
            direction,
            iterations,
            bracket: (b - a).abs(),
        },
        converged,
    ))
}

/// A second, independent method for the same critical speed: Newton's method on the bordered
/// system of the stability boundary, with no eigendecomposition.
///
/// # Formula
/// ```text
/// unknowns  v ∈ ℂⁿ (state vector), ω, V          (2·(2n) + 2 real unknowns)
/// F₁ = (S(V) − iω·I)·v = 0                        the boundary: an eigenvalue λ = iω
/// F₂ = cᴴ·v − 1 = 0                               normalisation (c = v₀)
/// ∂S/∂V = −V⁻²·[0 0; 0 A⁻¹B]                      from S = … − A⁻¹(B/V + D)
/// ```
/// The real Jacobian is solved by LU with partial pivoting at each step.
#[derive(Debug, Clone, PartialEq)]
pub struct BoundaryPoint {
    /// Speed V on the boundary [m/s].
    pub speed: f64,
    /// Angular frequency ω there [rad/s].
    pub omega: f64,
    /// Newton iterations used.
    pub iterations: usize,
    /// Final residual ‖F‖∞ (relative to ‖S‖).
    pub residual: f64,
    /// Whether the residual fell below 1e-12 within the iteration limit.
    pub converged: bool,
}

/// Newton's method for the stability boundary from a starting speed and the unstable mode there
/// (typically from a coarse scan).
///
/// # Errors
/// [`VehicleError::InvalidSpeed`] when an iterate leaves V > 0; [`VehicleError::EigenFailure`]
/// when the start cannot be computed; [`VehicleError::NotFinite`] when a residual or a step is
/// NaN or infinite.
pub fn boundary_newton(model: &Assembled, speed: f64) -> Result<BoundaryPoint> {
    use faer::Mat;
    use faer::prelude::Solve;
    let n2 = 2 * model.dof();
    // Start from the least stable oscillatory eigenpair at `speed`.
    let mut solver = Eigensolver::new(n2, true);
    let pairs = solver.eigenpairs(model, speed)?;
    let scale = pairs
        .iter()
        .map(|(l, _)| l.0.hypot(l.1))
        .fold(0.0, f64::max);
    let (l0, v0) = pairs
        .into_iter()
        .filter(|(l, _)| l.1 > 0.0 && classify(*l, scale) == ModeKind::Oscillatory)
        .max_by(|a, b| a.0.0.total_cmp(&b.0.0))
        .ok_or(VehicleError::EigenFailure { speed })?;
    let c = v0.clone();
    let (mut v, mut omega, mut speed) = (v0, l0.1, speed);
    let size = 2 * n2 + 2;
    let mut iterations = 0;
    let mut residual = f64::INFINITY;
    let norm_s = {
        let s = model.state_matrix(speed)?;
        let mut m: f64 = 0.0;
        for i in 0..n2 {
            m = m.max((0..n2).map(|j| s[(i, j)].abs()).sum());
        }
        m.max(f64::MIN_POSITIVE)
    };
    while iterations < 50 {
        let s = model.state_matrix(speed)?;
        // dS/dV: only the lower-right block depends on V.
        let ds = {
            let s_hi = model.state_matrix(2.0 * speed)?;
            // S(V) lower-right = −A⁻¹D − A⁻¹B/V; difference between V and 2V is −A⁻¹B/(2V).
            // So −A⁻¹B = 2V·(S(V) − S(2V)) there, and dS/dV = A⁻¹B/V² = −2(S(V) − S(2V))/V.
            Mat::from_fn(n2, n2, |i, j| -2.0 * (s[(i, j)] - s_hi[(i, j)]) / speed)
        };
        // Residual F.
        let mut f = vec![0.0; size];
        for i in 0..n2 {
            let (mut re, mut im) = (0.0, 0.0);
            for j in 0..n2 {
                re += s[(i, j)] * v[j].0;
                im += s[(i, j)] * v[j].1;
            }
            // − iω v
            re += omega * v[i].1;
            im -= omega * v[i].0;
            f[i] = re;
            f[n2 + i] = im;
        }
        let (mut cr, mut ci) = (0.0, 0.0);
        for (a, b) in c.iter().zip(&v) {
            // conj(a)·b
            cr += a.0 * b.0 + a.1 * b.1;
            ci += a.0 * b.1 - a.1 * b.0;
        }
        f[2 * n2] = cr - 1.0;
        f[2 * n2 + 1] = ci;
        // NaN-propagating: a NaN entry of F must not read as a small residual.
        residual = f
            .iter()
            .map(|x| x.abs())
            .fold(0.0_f64, |m, x| if x > m || x.is_nan() { x } else { m })
            / norm_s;
        if !residual.is_finite() {
            return Err(VehicleError::NotFinite {
                what: format!("stability boundary (Newton): residual after {iterations} steps"),
                value: residual,
            });
        }
        if residual < 1e-12 {
            return Ok(BoundaryPoint {
                speed,
                omega,
                iterations,
                residual,
                converged: true,
            });
        }
        iterations += 1;
        // Jacobian: unknown order [Re v, Im v, ω, V].
        let mut jac = Mat::<f64>::zeros(size, size);
        for i in 0..n2 {
            for j in 0..n2 {
                jac[(i, j)] = s[(i, j)];
                jac[(n2 + i, n2 + j)] = s[(i, j)];
            }
            jac[(i, n2 + i)] += omega; // ∂Re/∂Im v_i from +ω·Im v
            jac[(n2 + i, i)] -= omega; // ∂Im/∂Re v_i from −ω·Re v
            jac[(i, 2 * n2)] = v[i].1;
            jac[(n2 + i, 2 * n2)] = -v[i].0;
            let (mut dr, mut di) = (0.0, 0.0);
            for j in 0..n2 {
                dr += ds[(i, j)] * v[j].0;
                di += ds[(i, j)] * v[j].1;
            }
            jac[(i, 2 * n2 + 1)] = dr;
            jac[(n2 + i, 2 * n2 + 1)] = di;
        }
        for (j, a) in c.iter().enumerate() {
            jac[(2 * n2, j)] = a.0;
            jac[(2 * n2, n2 + j)] = a.1;
            jac[(2 * n2 + 1, j)] = -a.1;
            jac[(2 * n2 + 1, n2 + j)] = a.0;
        }
        let rhs = Mat::from_fn(size, 1, |i, _| -f[i]);
        let dx = jac.partial_piv_lu().solve(&rhs);
        if let Some(i) = (0..size).find(|&i| !dx[(i, 0)].is_finite()) {
            return Err(VehicleError::NotFinite {
                what: format!("stability boundary (Newton): step {iterations}, unknown {i}"),
                value: dx[(i, 0)],
            });
        }
        for i in 0..n2 {
            v[i].0 += dx[(i, 0)];
            v[i].1 += dx[(n2 + i, 0)];
        }
        omega += dx[(2 * n2, 0)];
        speed += dx[(2 * n2 + 1, 0)];
        if !(speed.is_finite() && speed > 0.0) {
            return Err(VehicleError::InvalidSpeed(speed));
        }
    }
    Ok(BoundaryPoint {
        speed,
        omega,
        iterations,
        residual,
        converged: false,
    })
}
