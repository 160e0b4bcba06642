//! Eigenvalues and eigenvectors of the first-order state matrix, and the modes they describe.
//!
//! A trial solution q ∝ exp(λt) of eq. (2) turns it into the characteristic equation (eq. 9),
//! solved here as the standard eigenproblem of the state matrix S(V) (see
//! [`Assembled::state_matrix`](crate::model::Assembled::state_matrix)) with faer's real
//! nonsymmetric eigensolver (Hessenberg reduction, Francis QR, back-substitution for vectors).
//!
//! # Formula
//! ```text
//! λ = σ + iω          σ = Re λ [1/s],  ω = Im λ [rad/s]
//! f = ω/2π [Hz],      ζ = −σ/|λ| [-]   (damping ratio)
//! mode shape: the displacement half of the eigenvector, scaled so its largest entry is 1
//! ```
//! A rigid-body (zero) mode has |λ| below [`RIGID_BODY_TOLERANCE`] times the spectrum's scale;
//! it is recognised and never reported as an instability.

use crate::error::{Result, VehicleError};
use crate::model::Assembled;
use faer::Mat;
use faer::Par;
use faer::diag::Diag;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::evd::{self, ComputeEigenvectors};

/// A complex number as `(re, im)`: eigenvalue [1/s] or a mode-shape entry [-].
pub type Complex = (f64, f64);

/// |λ| below this fraction of the largest |λ| is a rigid-body (zero) mode: the eigensolver's
/// backward error is a few ulps of ‖S‖, far below any physical eigenvalue of a rail vehicle.
pub const RIGID_BODY_TOLERANCE: f64 = 1e-9;

/// |Im λ| below this fraction of |λ| makes a mode non-oscillatory (a real eigenvalue).
pub const OSCILLATORY_TOLERANCE: f64 = 1e-9;

/// What kind of motion an eigenvalue describes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ModeKind {
    /// A complex pair: an oscillation at ω = Im λ.
    Oscillatory,
    /// A real eigenvalue: an exponential (creep-damped, or a divergence if positive).
    Aperiodic,
    /// λ = 0 within tolerance: a free rigid-body motion, not an instability.
    RigidBody,
}

/// One eigensolution.
#[derive(Debug, Clone, PartialEq)]
pub struct Mode {
    /// Eigenvalue λ = (σ, ω) [1/s, rad/s].
    pub eigenvalue: Complex,
    /// What kind of motion it is.
    pub kind: ModeKind,
    /// Displacement shape over the model's coordinates, largest entry 1 [-].
    pub shape: Vec<Complex>,
}

impl Mode {
    /// Angular frequency ω = Im λ [rad/s].
    #[must_use]
    pub fn omega(&self) -> f64 {
        self.eigenvalue.1
    }

    /// Frequency f = ω/2π [Hz].
    #[must_use]
    pub fn frequency_hz(&self) -> f64 {
        self.eigenvalue.1 / (2.0 * std::f64::consts::PI)
    }

    /// Damping ratio ζ = −σ/|λ| [-] (0 for a rigid-body mode).
    #[must_use]
    pub fn damping_ratio(&self) -> f64 {
        let m = self.eigenvalue.0.hypot(self.eigenvalue.1);
        if m > 0.0 { -self.eigenvalue.0 / m } else { 0.0 }
    }

    /// Indices of the coordinates whose shape magnitude is at least `fraction` of the largest,
    /// largest first.
    #[must_use]
    pub fn dominant(&self, fraction: f64) -> Vec<usize> {
        let mut idx: Vec<(usize, f64)> = self
            .shape
            .iter()
            .enumerate()
            .map(|(i, c)| (i, c.0.hypot(c.1)))
            .filter(|&(_, m)| m >= fraction)
            .collect();
        idx.sort_by(|a, b| b.1.total_cmp(&a.1));
        idx.into_iter().map(|(i, _)| i).collect()
    }
}

/// A reusable eigensolver for state matrices of one size (buffers allocated once).
pub struct Eigensolver {
    n: usize,
    /// faer's eigendecomposition, when eigenvectors are wanted.
    vectors: Option<Vectors>,
    dense: Vec<f64>,
    hqr: crate::hqr::Workspace,
}

/// Buffers of faer's eigendecomposition with right eigenvectors.
struct Vectors {
    buffer: MemBuffer,
    s_re: Diag<f64>,
    s_im: Diag<f64>,
    u: Mat<f64>,
}

impl std::fmt::Debug for Eigensolver {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Eigensolver")
            .field("n", &self.n)
            .field("vectors", &self.vectors.is_some())
            .finish_non_exhaustive()
    }
}

impl Eigensolver {
    /// A solver for n×n matrices; `vectors` selects whether eigenvectors are computed.
    #[must_use]
    pub fn new(n: usize, vectors: bool) -> Self {
        let vectors = vectors.then(|| {
            let req = evd::evd_scratch::<f64>(
                n,
                ComputeEigenvectors::No,
                ComputeEigenvectors::Yes,
                Par::Seq,
                Default::default(),
            );
            Vectors {
                buffer: MemBuffer::new(req),
                s_re: Diag::zeros(n),
                s_im: Diag::zeros(n),
                u: Mat::zeros(n, n),
            }
        });
        Self {
            n,
            vectors,
            dense: vec![0.0; n * n],
            hqr: crate::hqr::Workspace::new(n),
        }
    }

    /// All 2n eigenvalues of the state matrix at speed V [m/s] (conjugate pairs adjacent), by the
    /// allocation-free balanced Hessenberg–QR path of [`crate::hqr`].
    ///
    /// # Errors
    /// [`VehicleError::InvalidSpeed`] for V ≤ 0 or non-finite; [`VehicleError::EigenFailure`]
    /// when the QR iteration does not converge.
    pub fn eigenvalues(&mut self, model: &Assembled, speed: f64) -> Result<Vec<Complex>> {
        let mut out = Vec::with_capacity(self.n);
        self.eigenvalues_into(model, speed, &mut out)?;
        Ok(out)
    }

    /// As [`Eigensolver::eigenvalues`], written to `out` (no allocation once it has room for 2n
    /// values).
    ///
    /// # Errors
    /// As [`Eigensolver::eigenvalues`].
    pub fn eigenvalues_into(
        &mut self,
        model: &Assembled,
        speed: f64,
        out: &mut Vec<Complex>,
    ) -> Result<()> {
        model.state_matrix_into(speed, &mut self.dense)?;
        debug_assert_eq!(self.dense.len(), self.n * self.n);
        // A NaN eigenvalue is a failure, never a value (its real part would fall out of every
        // max and comparison downstream).
        if self.hqr.eigenvalues(&mut self.dense, out)
            && out.iter().all(|l| l.0.is_finite() && l.1.is_finite())
        {
            Ok(())
        } else {
            Err(VehicleError::EigenFailure { speed })
        }
    }

    /// All 2n eigenpairs at speed V: eigenvalue and full state eigenvector (unit 2-norm).
    ///
    /// # Errors
    /// As [`Eigensolver::eigenvalues`]; also when the solver was made without vectors.
    pub fn eigenpairs(
        &mut self,
        model: &Assembled,
        speed: f64,
    ) -> Result<Vec<(Complex, Vec<Complex>)>> {
        let Some(f) = self.vectors.as_mut() else {
            return Err(VehicleError::InvalidModel(
                "eigensolver was built without eigenvectors".into(),
            ));
        };
        let s = model.state_matrix(speed)?;
        evd::evd_real(
            s.as_ref(),
            f.s_re.as_mut(),
            f.s_im.as_mut(),
            None,
            Some(f.u.as_mut()),
            Par::Seq,
            MemStack::new(&mut f.buffer),
            Default::default(),
        )
        .map_err(|_| VehicleError::EigenFailure { speed })?;
        let n = self.n;
        // A NaN eigenvalue or vector entry is a failure, never a value.
        let finite = (0..n).all(|j| {
            f.s_re[j].is_finite()
                && f.s_im[j].is_finite()
                && (0..n).all(|i| f.u[(i, j)].is_finite())
        });
        if !finite {
            return Err(VehicleError::EigenFailure { speed });
        }
        let mut out = Vec::with_capacity(n);
        let mut j = 0;
        while j < n {
            let (re, im) = (f.s_re[j], f.s_im[j]);
            if im == 0.0 || j + 1 == n {
                let v: Vec<Complex> = (0..n).map(|i| (f.u[(i, j)], 0.0)).collect();
                out.push(((re, 0.0), normalised(v)));
                j += 1;
            } else {
                // faer's real layout: columns j, j+1 hold Re and Im of the vector of λ_j.
                let v: Vec<Complex> = (0..n).map(|i| (f.u[(i, j)], f.u[(i, j + 1)])).collect();
                let w: Vec<Complex> = v.iter().map(|&(a, b)| (a, -b)).collect();
                out.push(((re, im), normalised(v)));
                out.push(((re, -im), normalised(w)));
                j += 2;
            }
        }
        Ok(out)
    }
}

/// The unit state eigenvector of the state matrix `s` (row-major 2n×2n, of the form
/// [0 I; X Y] of [`Assembled::state_matrix`]) for its eigenvalue μ, from the second-order form:
///
/// ```text
/// S·(x, y) = μ·(x, y)  ⇔  y = μ·x  and  (μ²·I − μ·Y − X)·x = 0
/// ```
/// so one n×n complex inverse iteration ([`crate::hqr`]) replaces a 2n×2n one; v = (x, μx),
/// scaled to unit 2-norm [-].
pub(crate) fn state_eigenvector(s: &[f64], dof: usize, mu: Complex) -> Vec<Complex> {
    let (n, w) = (dof, 2 * dof);
    let mu2 = (mu.0 * mu.0 - mu.1 * mu.1, 2.0 * mu.0 * mu.1);
    let mut scale = mu2.0.hypot(mu2.1);
    let mut q = vec![(0.0, 0.0); n * n];
    for i in 0..n {
        let row = &s[(n + i) * w..(n + i + 1) * w];
        for j in 0..n {
            let (x, y) = (row[j], row[n + j]);
            scale = scale.max(x.abs()).max(y.abs() * mu.0.hypot(mu.1));
            q[i * n + j] = (-x - mu.0 * y, -mu.1 * y);
        }
        q[i * n + i].0 += mu2.0;
        q[i * n + i].1 += mu2.1;
    }
    let x = crate::hqr::null_vector(q, n, scale);
    let mut v = Vec::with_capacity(w);
    v.extend_from_slice(&x);
    v.extend(
        x.iter()
            .map(|&(a, b)| (mu.0 * a - mu.1 * b, mu.0 * b + mu.1 * a)),
    );
    normalised(v)
}

/// The mode of eigenvalue λ of the state matrix at speed V [m/s]: its shape from
/// [`state_eigenvector`], its kind against the spectrum's scale `scale` (largest |λ| [1/s]).
///
/// # Errors
/// [`VehicleError::InvalidSpeed`] for V ≤ 0 or non-finite.
pub(crate) fn mode_of(
    model: &Assembled,
    speed: f64,
    eigenvalue: Complex,
    scale: f64,
) -> Result<Mode> {
    let mut s = Vec::new();
    model.state_matrix_into(speed, &mut s)?;
    let v = state_eigenvector(&s, model.dof(), eigenvalue);
    Ok(Mode {
        eigenvalue,
        kind: classify(eigenvalue, scale),
        shape: displacement_shape(&v, model.dof()),
    })
}

/// Scale to unit 2-norm.
fn normalised(v: Vec<Complex>) -> Vec<Complex> {
    let norm = v.iter().map(|c| c.0 * c.0 + c.1 * c.1).sum::<f64>().sqrt();
    if norm > 0.0 {
        v.into_iter().map(|(a, b)| (a / norm, b / norm)).collect()
    } else {
        v
    }
}

/// Classify an eigenvalue against the spectrum's scale (largest |λ|).
#[must_use]
pub fn classify(eigenvalue: Complex, scale: f64) -> ModeKind {
    let m = eigenvalue.0.hypot(eigenvalue.1);
    if m <= RIGID_BODY_TOLERANCE * scale {
        ModeKind::RigidBody
    } else if eigenvalue.1.abs() <= OSCILLATORY_TOLERANCE * m {
        ModeKind::Aperiodic
    } else {
        ModeKind::Oscillatory
    }
}

/// The displacement shape of a state eigenvector: its first n entries, scaled so the largest
/// has magnitude 1 and is real and positive.
#[must_use]
pub fn displacement_shape(state_vector: &[Complex], dof: usize) -> Vec<Complex> {
    let q = &state_vector[..dof.min(state_vector.len())];
    let (mut best, mut best_m) = ((1.0, 0.0), 0.0);
    for &c in q {
        let m = c.0.hypot(c.1);
        if m > best_m {
            best_m = m;
            best = c;
        }
    }
    if best_m == 0.0 {
        return q.to_vec();
    }
    // Divide by the largest entry: z / b = z·conj(b)/|b|².
    let d = best_m * best_m;
    q.iter()
        .map(|&(a, b)| ((a * best.0 + b * best.1) / d, (b * best.0 - a * best.1) / d))
        .collect()
}

/// The modes at speed V with Im λ ≥ 0 (one of each conjugate pair), sorted by decreasing real
/// part: the least stable first.
///
/// # Errors
/// As [`Eigensolver::eigenpairs`].
pub fn modes(model: &Assembled, speed: f64) -> Result<Vec<Mode>> {
    let n = 2 * model.dof();
    let mut solver = Eigensolver::new(n, true);
    let pairs = solver.eigenpairs(model, speed)?;
    let scale = pairs
        .iter()
        .map(|(l, _)| l.0.hypot(l.1))
        .fold(0.0, f64::max);
    let mut out: Vec<Mode> = pairs
        .into_iter()
        .filter(|(l, _)| l.1 >= 0.0)
        .map(|(l, v)| Mode {
            eigenvalue: l,
            kind: classify(l, scale),
            shape: displacement_shape(&v, model.dof()),
        })
        .collect();
    out.sort_by(|a, b| b.eigenvalue.0.total_cmp(&a.eigenvalue.0));
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Inverse iteration at an eigenvalue from the QR iteration: the residual is rounding of
    /// ‖S‖ (up to 1e5 here at low speed, where B/V is large).
    const RESIDUAL: f64 = 1e-9;
    /// Two unit eigenvectors of one simple eigenvalue differ by a phase only.
    const PARALLEL: f64 = 1e-8;

    #[test]
    fn second_order_eigenvectors_are_the_state_eigenvectors() {
        let model = crate::paper_vehicle("roller-rig");
        let n = 2 * model.dof();
        for speed in [0.5, 10.0, 38.0, 90.0] {
            let mut s = Vec::new();
            model
                .state_matrix_into(speed, &mut s)
                .expect("state matrix");
            let norm = s.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
            let pairs = Eigensolver::new(n, true)
                .eigenpairs(&model, speed)
                .expect("faer");
            for (mu, reference) in pairs {
                let v = state_eigenvector(&s, model.dof(), mu);
                let worst = crate::hqr::residual(&s, n, mu, &v);
                assert!(worst <= RESIDUAL * norm, "V = {speed}, λ = {mu:?}");
                let (mut re, mut im) = (0.0, 0.0);
                for (a, b) in reference.iter().zip(&v) {
                    re += a.0 * b.0 + a.1 * b.1;
                    im += a.0 * b.1 - a.1 * b.0;
                }
                assert!(
                    1.0 - re.hypot(im) <= PARALLEL,
                    "V = {speed}, λ = {mu:?}: |⟨v, v_faer⟩| = {}",
                    re.hypot(im)
                );
            }
        }
    }
}
