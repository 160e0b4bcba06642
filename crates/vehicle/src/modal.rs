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
    buffer: MemBuffer,
    vectors: bool,
    s_re: Diag<f64>,
    s_im: Diag<f64>,
    u: Mat<f64>,
    dense: Vec<f64>,
}

impl std::fmt::Debug for Eigensolver {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Eigensolver")
            .field("n", &self.n)
            .field("vectors", &self.vectors)
            .finish_non_exhaustive()
    }
}

impl Eigensolver {
    /// A solver for n×n matrices; `vectors` selects whether eigenvectors are computed.
    #[must_use]
    pub fn new(n: usize, vectors: bool) -> Self {
        let right = if vectors {
            ComputeEigenvectors::Yes
        } else {
            ComputeEigenvectors::No
        };
        let req = evd::evd_scratch::<f64>(
            n,
            ComputeEigenvectors::No,
            right,
            Par::Seq,
            Default::default(),
        );
        Self {
            n,
            buffer: MemBuffer::new(req),
            vectors,
            s_re: Diag::zeros(n),
            s_im: Diag::zeros(n),
            u: Mat::zeros(n, if vectors { n } else { 0 }),
            dense: vec![0.0; n * n],
        }
    }

    fn solve(&mut self, s: &Mat<f64>, speed: f64) -> Result<()> {
        let u = if self.vectors {
            Some(self.u.as_mut())
        } else {
            None
        };
        evd::evd_real(
            s.as_ref(),
            self.s_re.as_mut(),
            self.s_im.as_mut(),
            None,
            u,
            Par::Seq,
            MemStack::new(&mut self.buffer),
            Default::default(),
        )
        .map_err(|_| VehicleError::EigenFailure { speed })
    }

    /// All 2n eigenvalues of the state matrix at speed V [m/s] (conjugate pairs adjacent), by the
    /// allocation-free balanced Hessenberg–QR path of [`crate::hqr`].
    ///
    /// # Errors
    /// [`VehicleError::InvalidSpeed`] for V ≤ 0 or non-finite; [`VehicleError::EigenFailure`]
    /// when the QR iteration does not converge.
    pub fn eigenvalues(&mut self, model: &Assembled, speed: f64) -> Result<Vec<Complex>> {
        let n = self.n;
        model.state_matrix_into(speed, &mut self.dense)?;
        debug_assert_eq!(self.dense.len(), n * n);
        crate::hqr::eigenvalues_in_place(&mut self.dense, n)
            .ok_or(VehicleError::EigenFailure { speed })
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
        if !self.vectors {
            return Err(VehicleError::InvalidModel(
                "eigensolver was built without eigenvectors".into(),
            ));
        }
        let s = model.state_matrix(speed)?;
        self.solve(&s, speed)?;
        let n = self.n;
        let mut out = Vec::with_capacity(n);
        let mut j = 0;
        while j < n {
            let (re, im) = (self.s_re[j], self.s_im[j]);
            if im == 0.0 || j + 1 == n {
                let v: Vec<Complex> = (0..n).map(|i| (self.u[(i, j)], 0.0)).collect();
                out.push(((re, 0.0), normalised(v)));
                j += 1;
            } else {
                // faer's real layout: columns j, j+1 hold Re and Im of the vector of λ_j.
                let v: Vec<Complex> = (0..n)
                    .map(|i| (self.u[(i, j)], self.u[(i, j + 1)]))
                    .collect();
                let w: Vec<Complex> = v.iter().map(|&(a, b)| (a, -b)).collect();
                out.push(((re, im), normalised(v)));
                out.push(((re, -im), normalised(w)));
                j += 2;
            }
        }
        Ok(out)
    }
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
