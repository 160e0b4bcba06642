//! Wheelset–track geometry: the rigid contact-point search over the wheelset's lateral
//! displacement, giving the rolling-radius difference Δr(y), contact angles, contact positions,
//! the roll angle and flange contact.
//!
//! # Model
//! Two rigid wheels on a rigid axle stand on two rigid rails. Per side, lateral coordinates η are
//! measured outwards from the track centre and z upwards. A wheel profile point (p_y, p_z) lies in
//! the wheelset frame at
//! ```text
//! η_w = f/2 + (p_y − p_fb)          f: flange-back distance, p_fb: the profile's flange back
//! ζ_w = (p_z − p_tape) − r₀         r₀: nominal radius at the taping line; −ζ_w is the radius
//! ```
//! and a rail point (q_y, q_z) in the track frame at η_r = g/2 + (q_y − q_gp), z_r = q_z − q_top
//! (g: track gauge, q_gp: the gauge point). The wheelset displaced by y (towards the left rail)
//! and rolled by φ (left wheel up) carries a wheel point of side s (+1 left, −1 right) to
//! ```text
//! η = s·y + η_w·cos ψ − ζ_w·sin ψ,   z = η_w·sin ψ + ζ_w·cos ψ + z₀,   ψ = s·φ
//! ```
//! Each wheel touches its rail where the vertical gap between the two polylines is smallest (the
//! minimum of the difference of two piecewise-linear functions lies at a vertex of one of them, so
//! every vertex of both is tried). The roll φ is the root of d_L(φ) − d_R(φ) = 0, d_s the smallest
//! gap of side s, so that both wheels touch at one height z₀ (safeguarded Newton with bracketing;
//! the iterations and the residual are returned as data). Then
//! ```text
//! Δr(y) = r_L − r_R,   r_s = −ζ_w at the contact point of side s
//! ```
//! and the contact angle is the slope angle of the rail at the contact point in the track frame,
//! positive when the surface rises outwards (the flange side of a wheel).
//!
//! Flange contact on a wheel is reported when its contact angle reaches
//! [`FLANGE_CONTACT_ANGLE`] or when its contact point lies at or beyond (towards the flange tip)
//! the steepest point of its flange flank (a climbing flange). A second contact (two-point
//! contact: a gap minimum more than [`TWO_POINT_SEPARATION`] from the first, within
//! [`TWO_POINT_CLEARANCE`] of touching) is reported on its own: it also happens where the contact
//! jumps from the tread to the flange root, which is not flange contact.
//!
//! ## Roll: solved or neglected ([`RollModel`])
//! [`RollModel::Solved`] is the rigid wheelset above: y is the lateral displacement of the axle
//! centre and the roll φ rotates the wheels about it, which moves both contact zones sideways by
//! about r₀·φ. [`RollModel::Neglected`] translates the wheelset by y only (φ = 0) and lets each
//! wheel touch its rail at its own smallest gap. The latter is the convention of the EN 15302
//! reference Δr functions (Annex E): the standard's tabulated Δr of cases E1–E9, computed from the
//! same reference profiles, are reproduced with a median deviation of 0.0002–0.026 mm with the
//! roll neglected, against 0.04–0.25 mm with it solved, whose Δr(y) runs ahead by Δy ≈ r₀·φ
//! (≈ 0.3 mm of y at the flange of wheel A; `fixtures/README.md`, section `en15302/`). The roll
//! itself is small (< 1 mrad on the tread).
//!
//! ## References
//! - EN 15302, *Method for determining the equivalent conicity*, §5–6 (rigid contact, wheelset
//!   roll included, Δr function).
//! - J.J. Kalker & others; A.H. Wickens (2003), *Fundamentals of Rail Vehicle Dynamics*, §2.2
//!   (wheel–rail geometry, contact angle and roll).

use crate::error::{ContactError, Result};
use crate::profile::{RailProfile, WheelProfile};

/// Contact angle from which a single contact counts as flange contact [rad]: 60°, above any tread
/// or flange-root contact of real profiles and below the 65°–70° of flange flanks.
pub const FLANGE_CONTACT_ANGLE: f64 = 60.0 * std::f64::consts::PI / 180.0;
/// Lateral separation beyond which a second gap minimum is a separate (two-point) contact [m]:
/// 15 mm, more than the conformal tread zone of new profiles (S1002 on 60E1 1:40 keeps gaps
/// within a few µm over about 10 mm) and less than the ~35 mm from tread to flange.
pub const TWO_POINT_SEPARATION: f64 = 0.015;
/// Clearance within which a second gap minimum counts as touching [m]: 5 µm, the order of the
/// profiles' measurement resolution.
pub const TWO_POINT_CLEARANCE: f64 = 5e-6;
/// Roll-equation residual |d_L − d_R| at which the search stops [m].
pub const ROLL_TOLERANCE: f64 = 1e-12;
/// Half-width of the windows around the previous contacts in which a sweep first solves the
/// roll [m]; the result is always checked by a search over the whole profiles.
pub const LOCAL_HALF_WIDTH: f64 = 0.002;
/// Iteration cap of the roll search; reaching it is reported, not an error.
pub const MAX_ROLL_ITERATIONS: usize = 60;

/// How the wheelset's roll enters the contact search (see the module documentation).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum RollModel {
    /// Roll solved so that both wheels touch at one height; the wheelset rotates about its axle
    /// centre, and y is the axle centre's lateral displacement (the rigid wheelset).
    #[default]
    Solved,
    /// Roll neglected: the wheelset is translated by y only and each wheel touches its rail at
    /// its own smallest gap (the convention of the EN 15302 reference Δr functions).
    Neglected,
}

impl RollModel {
    /// `solved` or `neglected`.
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "solved" => Some(Self::Solved),
            "neglected" => Some(Self::Neglected),
            _ => None,
        }
    }

    /// The name [`RollModel::from_name`] reads.
    pub fn name(self) -> &'static str {
        match self {
            Self::Solved => "solved",
            Self::Neglected => "neglected",
        }
    }
}

/// Wheel and rail of one side.
#[derive(Debug, Clone, PartialEq)]
struct Side {
    /// Wheel points in the wheelset frame: η_w [m].
    wheel_eta: Vec<f64>,
    /// ζ_w [m] (−radius).
    wheel_zeta: Vec<f64>,
    /// Wheel profile's own lateral coordinate of each point [m].
    wheel_own: Vec<f64>,
    /// Rail points in the track frame: η_r [m].
    rail_eta: Vec<f64>,
    /// z_r [m].
    rail_z: Vec<f64>,
    /// Rail profile's own lateral coordinate of each point [m].
    rail_own: Vec<f64>,
    /// Wheel profile's own coordinate of its steepest flange-flank point [m].
    flange_flank: f64,
    /// Largest |ζ_w| of the wheel [m].
    max_zeta: f64,
    /// Largest |η_w| of the wheel [m].
    max_eta: f64,
    /// Slope dz/dη of each rail segment [-].
    rail_slope: Vec<f64>,
    /// Range minima of ζ_w (bounds of the wheel's height over an index range).
    wheel_zeta_min: RangeMin,
    /// Range maxima of z_r, as minima of −z_r.
    rail_z_max: RangeMin,
    /// Buckets over η_r.
    rail_buckets: Buckets,
    /// Buckets over η_w.
    wheel_buckets: Buckets,
}

/// Uniform buckets over a strictly increasing sequence: the index of the last point before a
/// value in O(1) (the bucket's first index, then a step or two).
#[derive(Debug, Clone, PartialEq)]
struct Buckets {
    origin: f64,
    inverse_width: f64,
    first: Vec<usize>,
}

impl Buckets {
    fn new(xs: &[f64]) -> Self {
        let count = xs.len().max(2);
        let origin = xs[0];
        let inverse_width = (count - 1) as f64 / (xs[xs.len() - 1] - origin);
        let first = (0..count)
            .map(|k| {
                xs.partition_point(|&x| x < origin + k as f64 / inverse_width)
                    .saturating_sub(1)
            })
            .collect();
        Self {
            origin,
            inverse_width,
            first,
        }
    }

    /// The largest i < `xs.len() − 1` with xs\[i\] < `value`, or 0 (`xs` the sequence of `new`).
    fn locate(&self, xs: &[f64], value: f64) -> usize {
        let k = ((value - self.origin) * self.inverse_width).max(0.0) as usize;
        let mut i = self.first[k.min(self.first.len() - 1)];
        while i + 2 < xs.len() && xs[i + 1] < value {
            i += 1;
        }
        while i > 0 && xs[i] >= value {
            i -= 1;
        }
        i
    }
}

/// Range minima of a sequence in O(1) per query (a sparse table: level l holds the minima of
/// the windows of 2ˡ points).
#[derive(Debug, Clone, PartialEq)]
struct RangeMin {
    levels: Vec<Vec<f64>>,
}

impl RangeMin {
    fn new(values: &[f64]) -> Self {
        let mut levels = vec![values.to_vec()];
        let mut width = 1;
        while 2 * width <= values.len() {
            let previous = &levels[levels.len() - 1];
            let next = (0..=values.len() - 2 * width)
                .map(|i| previous[i].min(previous[i + width]))
                .collect();
            levels.push(next);
            width *= 2;
        }
        Self { levels }
    }

    /// The minimum over indices `a..=b` (a ≤ b).
    fn min(&self, a: usize, b: usize) -> f64 {
        let level = (usize::BITS - 1 - (b - a + 1).leading_zeros()) as usize;
        let row = &self.levels[level];
        row[a].min(row[b + 1 - (1 << level)])
    }
}

impl Side {
    fn new(
        wheel: &WheelProfile,
        rail: &RailProfile,
        gauge: f64,
        flange_back: f64,
        radius: f64,
    ) -> Self {
        let wp = wheel.profile();
        let rp = rail.profile();
        let wheel_eta: Vec<f64> = wp
            .lateral()
            .iter()
            .map(|p| 0.5 * flange_back + (p - wheel.flange_back()))
            .collect();
        let wheel_zeta: Vec<f64> = wp
            .height()
            .iter()
            .map(|z| (z - wheel.taping_height()) - radius)
            .collect();
        let max_zeta = wheel_zeta.iter().fold(0.0_f64, |a, z| a.max(z.abs()));
        let max_eta = wheel_eta.iter().fold(0.0_f64, |a, e| a.max(e.abs()));
        let rail_eta: Vec<f64> = rp
            .lateral()
            .iter()
            .map(|q| 0.5 * gauge + (q - rail.gauge_point()))
            .collect();
        let rail_z: Vec<f64> = rp.height().iter().map(|z| z - rail.top()).collect();
        let rail_slope = rail_eta
            .windows(2)
            .zip(rail_z.windows(2))
            .map(|(e, z)| (z[1] - z[0]) / (e[1] - e[0]))
            .collect();
        Self {
            max_zeta,
            max_eta,
            rail_slope,
            wheel_zeta_min: RangeMin::new(&wheel_zeta),
            rail_z_max: RangeMin::new(&rail_z.iter().map(|z| -z).collect::<Vec<_>>()),
            rail_buckets: Buckets::new(&rail_eta),
            wheel_buckets: Buckets::new(&wheel_eta),
            wheel_eta,
            wheel_zeta,
            wheel_own: wp.lateral().to_vec(),
            rail_eta,
            rail_z,
            rail_own: rp.lateral().to_vec(),
            flange_flank: wheel.flange_flank_position(),
        }
    }
}

/// The smallest gap of one side at one pose, and where it is.
#[derive(Debug, Clone, Copy)]
struct Touch {
    /// Smallest vertical gap wheel − rail [m] (before the common height z₀).
    gap: f64,
    /// Its track-frame lateral position η [m].
    eta: f64,
    /// Wheel segment index and parameter of the contact point.
    wheel_segment: usize,
    wheel_t: f64,
    /// Rail segment index and parameter.
    rail_segment: usize,
    rail_t: f64,
    /// ∂gap/∂φ at the contact point [m/rad].
    slope_roll: f64,
}

/// One wheel's contact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactPoint {
    /// Rolling radius r [m] at the contact point.
    pub rolling_radius: f64,
    /// Contact angle γ [rad] in the track frame, positive on the flange side.
    pub contact_angle: f64,
    /// Contact position on the wheel profile, in the wheel profile's own lateral coordinate [m].
    pub wheel_lateral: f64,
    /// Contact position on the rail profile, in the rail profile's own lateral coordinate [m].
    pub rail_lateral: f64,
    /// Whether a second, separate contact on this wheel also touches (two-point contact).
    pub two_point: bool,
    /// Whether this is flange contact (see the module docs).
    pub flange: bool,
}

/// The wheelset's contact geometry at one lateral displacement.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GeometryPoint {
    /// Lateral displacement y [m] of the wheelset, positive towards the left rail.
    pub displacement: f64,
    /// Rolling-radius difference Δr = r_L − r_R [m].
    pub delta_r: f64,
    /// Roll angle φ [rad], positive with the left wheel up (0 with [`RollModel::Neglected`]).
    pub roll: f64,
    /// Left wheel's contact.
    pub left: ContactPoint,
    /// Right wheel's contact.
    pub right: ContactPoint,
    /// Flange contact on either wheel (see the module docs).
    pub flange_contact: bool,
    /// Iterations of the roll search (0 with [`RollModel::Neglected`]).
    pub iterations: usize,
    /// Final residual |d_L − d_R| [m] of the roll equation (0 with [`RollModel::Neglected`],
    /// where each wheel is lowered onto its rail on its own).
    pub residual: f64,
}

/// A wheelset on a track, ready for the contact-point search.
///
/// | Name | Symbol | Unit | Range |
/// | --- | --- | --- | --- |
/// | `gauge` | g | m | finite, > flange-back distance |
/// | `flange_back` | f | m | finite, > 0 |
/// | `left_radius`, `right_radius` | r₀ | m | finite, > 0 (nominal radii at the taping line) |
#[derive(Debug, Clone, PartialEq)]
pub struct WheelsetTrack {
    left: Side,
    right: Side,
    nominal_radii: (f64, f64),
    roll_model: RollModel,
    /// Whether the two sides are mirror images (equal wheels, rails and radii): the geometry at
    /// −y is then the mirror image of that at y.
    symmetric: bool,
}

/// The wheels, rails and dimensions of a [`WheelsetTrack`].
#[derive(Debug, Clone, Copy)]
pub struct WheelsetTrackSpec<'a> {
    /// Left wheel profile.
    pub left_wheel: &'a WheelProfile,
    /// Right wheel profile (in the same outward frame as the left: a mirror image is implied).
    pub right_wheel: &'a WheelProfile,
    /// Left rail (already inclined as wanted).
    pub left_rail: &'a RailProfile,
    /// Right rail.
    pub right_rail: &'a RailProfile,
    /// Track gauge g [m] between the gauge points.
    pub gauge: f64,
    /// Flange-back distance f [m].
    pub flange_back: f64,
    /// Left wheel's nominal radius at the taping line r₀ [m].
    pub left_radius: f64,
    /// Right wheel's nominal radius at the taping line r₀ [m].
    pub right_radius: f64,
}

impl WheelsetTrack {
    /// Checks the dimensions and places the profiles by their reference points.
    ///
    /// # Errors
    /// [`ContactError::InvalidGeometry`] naming the dimension that is not finite and positive, or
    /// a gauge not larger than the flange-back distance.
    pub fn new(spec: &WheelsetTrackSpec<'_>) -> Result<Self> {
        let positive = |name, value: f64| {
            if value.is_finite() && value > 0.0 {
                Ok(())
            } else {
                Err(ContactError::InvalidGeometry {
                    name,
                    expected: "finite and > 0",
                    value,
                })
            }
        };
        positive("track gauge g [m]", spec.gauge)?;
        positive("flange-back distance f [m]", spec.flange_back)?;
        positive("left wheel radius r₀ [m]", spec.left_radius)?;
        positive("right wheel radius r₀ [m]", spec.right_radius)?;
        if spec.gauge <= spec.flange_back {
            return Err(ContactError::InvalidGeometry {
                name: "track gauge g [m]",
                expected: "larger than the flange-back distance",
                value: spec.gauge,
            });
        }
        let left = Side::new(
            spec.left_wheel,
            spec.left_rail,
            spec.gauge,
            spec.flange_back,
            spec.left_radius,
        );
        let right = Side::new(
            spec.right_wheel,
            spec.right_rail,
            spec.gauge,
            spec.flange_back,
            spec.right_radius,
        );
        let symmetric = left == right;
        Ok(Self {
            left,
            right,
            nominal_radii: (spec.left_radius, spec.right_radius),
            roll_model: RollModel::default(),
            symmetric,
        })
    }

    /// The same track with the roll treated by `roll_model` (the default is
    /// [`RollModel::Solved`]).
    #[must_use]
    pub fn with_roll_model(mut self, roll_model: RollModel) -> Self {
        self.roll_model = roll_model;
        self
    }

    /// How the roll is treated.
    pub fn roll_model(&self) -> RollModel {
        self.roll_model
    }

    /// Nominal radii (left, right) r₀ [m].
    pub fn nominal_radii(&self) -> (f64, f64) {
        self.nominal_radii
    }

    /// The contact geometry at lateral displacement `displacement` y [m], starting the roll
    /// search from `roll_guess` [rad] (0, or the previous point's roll in a sweep).
    ///
    /// # Errors
    /// [`ContactError::InvalidGeometry`] for a non-finite y; [`ContactError::NoContact`] when a
    /// wheel does not overlap its rail laterally (gauge too wide, displacement too large).
    pub fn contact_at(&self, displacement: f64, roll_guess: f64) -> Result<GeometryPoint> {
        let mut scratch = (Scratch::default(), Scratch::default());
        Ok(self.solve(displacement, roll_guess, None, &mut scratch)?.0)
    }

    /// The contact geometry; with `hint` = the previous contacts' lateral positions (η left,
    /// η right) [m], the roll is first solved on windows of ±[`LOCAL_HALF_WIDTH`] around them and
    /// then checked by one search over the whole profiles (redone globally if a lower contact
    /// lies outside the windows), so the result is that of the global search.
    fn solve(
        &self,
        displacement: f64,
        roll_guess: f64,
        hint: Option<(f64, f64)>,
        scratch: &mut (Scratch, Scratch),
    ) -> Result<(GeometryPoint, (f64, f64))> {
        if !displacement.is_finite() {
            return Err(ContactError::InvalidGeometry {
                name: "lateral displacement y [m]",
                expected: "finite",
                value: displacement,
            });
        }
        let phi0 = if roll_guess.is_finite() {
            roll_guess
        } else {
            0.0
        };
        let mut solution = None;
        if self.roll_model == RollModel::Neglected {
            // One global search per side at φ = 0: nothing to iterate.
            let (_, l, r) = self.residual(displacement, 0.0, None, scratch)?;
            solution = Some((0.0, 0.0, l, r, 0));
        } else if let Some((hl, hr)) = hint {
            let windows = [
                (hl - LOCAL_HALF_WIDTH, hl + LOCAL_HALF_WIDTH),
                (hr - LOCAL_HALF_WIDTH, hr + LOCAL_HALF_WIDTH),
            ];
            if let Ok((phi, _, l, r, iterations)) =
                self.newton(displacement, phi0, Some(windows), scratch)
            {
                // One global search at the converged roll.
                let (gf, gl, gr) = self.residual(displacement, phi, None, scratch)?;
                // The global search sees every local candidate: equal gaps mean the windows held
                // the contacts.
                if gl.gap >= l.gap && gr.gap >= r.gap {
                    solution = Some((phi, gf, gl, gr, iterations));
                }
            }
        }
        let (phi, f, l, r, iterations) = match solution {
            Some(s) => s,
            None => self.newton(displacement, phi0, None, scratch)?,
        };
        let left = contact_point(&self.left, &l, &scratch.0);
        let right = contact_point(&self.right, &r, &scratch.1);
        let flange_contact = left.flange || right.flange;
        Ok((
            GeometryPoint {
                displacement,
                delta_r: left.rolling_radius - right.rolling_radius,
                roll: phi,
                left,
                right,
                flange_contact,
                iterations,
                residual: f.abs(),
            },
            (l.eta, r.eta),
        ))
    }

    /// f(φ) = d_L − d_R and both touches, on optional η windows.
    fn residual(
        &self,
        displacement: f64,
        phi: f64,
        windows: Option<[(f64, f64); 2]>,
        scratch: &mut (Scratch, Scratch),
    ) -> Result<(f64, Touch, Touch)> {
        let no_contact = |side| ContactError::NoContact { displacement, side };
        let l = touch(
            &self.left,
            1.0,
            displacement,
            phi,
            windows.map(|w| w[0]),
            &mut scratch.0,
        )
        .ok_or(no_contact("left"))?;
        let r = touch(
            &self.right,
            -1.0,
            displacement,
            phi,
            windows.map(|w| w[1]),
            &mut scratch.1,
        )
        .ok_or(no_contact("right"))?;
        Ok((l.gap - r.gap, l, r))
    }

    /// Safeguarded Newton on f(φ) = d_L − d_R (increasing in φ) from `phi`.
    fn newton(
        &self,
        displacement: f64,
        mut phi: f64,
        windows: Option<[(f64, f64); 2]>,
        scratch: &mut (Scratch, Scratch),
    ) -> Result<(f64, f64, Touch, Touch, usize)> {
        let (mut f, mut l, mut r) = self.residual(displacement, phi, windows, scratch)?;
        let (mut low, mut high) = (f64::NEG_INFINITY, f64::INFINITY);
        let mut iterations = 0;
        while f.abs() > ROLL_TOLERANCE && iterations < MAX_ROLL_ITERATIONS {
            iterations += 1;
            if f > 0.0 {
                high = high.min(phi);
            } else {
                low = low.max(phi);
            }
            let derivative = l.slope_roll - r.slope_roll;
            let mut next = if derivative > 0.0 {
                phi - f / derivative
            } else {
                f64::NAN
            };
            if low.is_finite() && high.is_finite() {
                if !(next > low && next < high) {
                    next = 0.5 * (low + high);
                }
                if high - low <= 4.0 * f64::EPSILON * (1.0 + phi.abs()) {
                    break;
                }
            } else if !next.is_finite() {
                next = phi - f / 1.5;
            }
            phi = next;
            (f, l, r) = self.residual(displacement, phi, windows, scratch)?;
        }
        Ok((phi, f, l, r, iterations))
    }

    /// Whether the two sides are mirror images of each other — equal wheel profiles, rail
    /// profiles and nominal radii — so that the geometry at −y is the mirror image of that at y.
    pub fn is_symmetric(&self) -> bool {
        self.symmetric
    }

    /// Δr(y) at `count` displacements from `from` to `to` [m] (inclusive), continuing the roll
    /// search from point to point.
    ///
    /// The displacements are yₖ = from + (to − from)·k/(count − 1) in the lower half of the range
    /// and yₖ = to − (to − from)·(count − 1 − k)/(count − 1) in the upper half: both ends are
    /// exact, and a range symmetric about 0 gives y₍count−1−k₎ = −yₖ to the bit.
    ///
    /// # Mirror images
    /// On a symmetric wheelset and track ([`WheelsetTrack::is_symmetric`]) the contact at −y is
    /// that at y mirrored: the left and right contacts exchanged, Δr and φ negated. A point whose
    /// mirror −yₖ was already solved in the sweep is taken from it instead of being solved again,
    /// which halves the work of a range symmetric about 0. With [`RollModel::Neglected`] this is
    /// the direct result to the bit (each side is lowered onto its rail on its own, and the right
    /// side at y is computed exactly as the left at −y); with [`RollModel::Solved`] the mirrored
    /// roll satisfies the roll equation to the same tolerance ([`ROLL_TOLERANCE`]) as a direct
    /// solution, and makes Δr(−y) = −Δr(y) exact, as the symmetry requires.
    ///
    /// # Errors
    /// As [`WheelsetTrack::contact_at`]; [`ContactError::InvalidGeometry`] for a non-finite or
    /// empty range, or `count` < 2.
    pub fn sweep(&self, from: f64, to: f64, count: usize) -> Result<Vec<GeometryPoint>> {
        if !(from.is_finite() && to.is_finite() && to > from) || count < 2 {
            return Err(ContactError::InvalidGeometry {
                name: "sweep range end y [m]",
                expected: "finite and above the start, with at least 2 points",
                value: to,
            });
        }
        let last = count - 1;
        // Exact at both ends, and antisymmetric to the bit about the middle of a range symmetric
        // about 0: fl(−a − b) = −fl(a + b).
        #[allow(clippy::cast_precision_loss)]
        let at = |k: usize| {
            if 2 * k <= last {
                from + (to - from) * k as f64 / last as f64
            } else {
                to - (to - from) * (last - k) as f64 / last as f64
            }
        };
        let mut out: Vec<GeometryPoint> = Vec::with_capacity(count);
        let (mut roll, mut previous_roll, mut solved) = (0.0, 0.0, 0_usize);
        let mut hint = None;
        let mut scratch = (Scratch::default(), Scratch::default());
        for k in 0..count {
            let y = at(k);
            // The mirror image −y, when it is a point already solved.
            #[allow(clippy::float_cmp)]
            let mirror = (self.symmetric && last - k < k)
                .then(|| &out[last - k])
                .filter(|m| m.displacement == -y);
            if let Some(m) = mirror {
                let p = GeometryPoint {
                    displacement: y,
                    delta_r: -m.delta_r,
                    roll: -m.roll,
                    left: m.right,
                    right: m.left,
                    ..*m
                };
                out.push(p);
                continue;
            }
            // Linear extrapolation of the roll from the last two points solved.
            let guess = if solved >= 2 {
                2.0 * roll - previous_roll
            } else {
                roll
            };
            let (p, etas) = self.solve(y, guess, hint, &mut scratch)?;
            hint = Some(etas);
            previous_roll = roll;
            roll = p.roll;
            solved += 1;
            out.push(p);
        }
        Ok(out)
    }
}

/// The contact point of one side from its smallest-gap candidate and all candidate gaps.
fn contact_point(side: &Side, t: &Touch, scratch: &Scratch) -> ContactPoint {
    let i = t.wheel_segment;
    let lerp = |v: &[f64]| v[i] + t.wheel_t * (v[i + 1] - v[i]);
    let j = t.rail_segment;
    let rail_slope =
        (side.rail_z[j + 1] - side.rail_z[j]) / (side.rail_eta[j + 1] - side.rail_eta[j]);
    let two_point =
        second_contact(side, scratch, t.eta).is_some_and(|g| g - t.gap <= TWO_POINT_CLEARANCE);
    let contact_angle = rail_slope.atan();
    let wheel_lateral = lerp(&side.wheel_own);
    ContactPoint {
        rolling_radius: -lerp(&side.wheel_zeta),
        contact_angle,
        wheel_lateral,
        rail_lateral: side.rail_own[j] + t.rail_t * (side.rail_own[j + 1] - side.rail_own[j]),
        two_point,
        flange: contact_angle >= FLANGE_CONTACT_ANGLE || wheel_lateral <= side.flange_flank,
    }
}

/// Reusable buffers of one side's gap evaluation.
#[derive(Debug, Default)]
struct Scratch {
    /// The gap at each wheel point searched [m] (indexed like the wheel profile; other entries
    /// are stale).
    gap: Vec<f64>,
    /// The first wheel point of the last evaluation's window.
    first: usize,
    /// The wheel points over the rail: indices [i0, i1).
    in_rail: (usize, usize),
    /// The blocks of the search: (lower bound of the gap [m], pass 1 or 2, first and end index,
    /// the other profile's segment at the first point).
    blocks: Vec<(f64, u8, usize, usize, usize)>,
    /// Whether each block of pass 1 (wheel points) was searched.
    searched: Vec<bool>,
    /// The pose of the last evaluation: (s, y [m], sin ψ, cos ψ).
    eta_of_contact: (f64, f64, f64, f64),
}

/// Points per block of the branch-and-bound contact search.
const BLOCK: usize = 32;

/// The smallest vertical gap between the wheel of `side` (sign `s`) at pose (y, φ) and its rail;
/// `None` if the profiles do not overlap laterally. The gaps at the wheel vertices that the
/// two-point check can use are left in `scratch`.
///
/// The minimum of the difference of two polylines lies at a vertex of one of them, so two passes
/// are searched: wheel vertices against the rail segment under each, rail vertices against the
/// wheel segment over each. Both are split into blocks of [`BLOCK`] points with a lower bound of
/// the gap in each (the block's lowest wheel point against the highest rail point under its
/// span, from range-minimum tables, in O(1)); the block of the smallest bound is searched first
/// and then only the blocks whose bound is within [`TWO_POINT_CLEARANCE`] of the best gap found.
/// The result — the minimum, where it is, and every gap the two-point check can use — is that
/// of the exhaustive search, at a fraction of its cost (the rotated wheel points are computed
/// only in the blocks searched). Equal gaps go to the lower index, as in the exhaustive search,
/// hence the exact float comparison.
#[allow(clippy::float_cmp)]
fn touch(
    side: &Side,
    s: f64,
    y: f64,
    phi: f64,
    window: Option<(f64, f64)>,
    scratch: &mut Scratch,
) -> Option<Touch> {
    let (sin, cos) = (s * phi).sin_cos();
    let (we, wz) = (&side.wheel_eta, &side.wheel_zeta);
    let (re, rz) = (&side.rail_eta, &side.rail_z);
    let n = we.len();
    // The wheel point k at this pose (η, z).
    let eta = |k: usize| s * y + we[k] * cos - wz[k] * sin;
    let z = |k: usize| we[k] * sin + wz[k] * cos;
    // The η range searched: the rail, or its part inside the window.
    let (rail_first, rail_last) = match window {
        None => (re[0], re[re.len() - 1]),
        Some((a, b)) => (a.max(re[0]), b.min(re[re.len() - 1])),
    };
    if rail_first >= rail_last {
        return None;
    }
    // Wheel points that can lie over the rail: the rotation moves a point laterally by at most
    // |sin ψ|·max|ζ| + (1 − cos ψ)·max|η|.
    let margin = sin.abs() * side.max_zeta + (1.0 - cos) * side.max_eta + 1e-3;
    let first = we
        .partition_point(|&e| e < rail_first - margin - s * y)
        .saturating_sub(1);
    let last = (we.partition_point(|&e| e <= rail_last + margin - s * y) + 1).min(n);
    if last < first + 2 {
        return None;
    }
    // Pass 1 domain: wheel points over [rail_first, rail_last], [i0, i1) (η increases with k).
    let over = |bound: f64, strict: bool| {
        let (mut lo, mut hi) = (first, last);
        while lo < hi {
            let mid = lo + (hi - lo) / 2;
            let e = eta(mid);
            if e < bound || (!strict && e <= bound) {
                lo = mid + 1;
            } else {
                hi = mid;
            }
        }
        lo
    };
    let (i0, i1) = (over(rail_first, true), over(rail_last, false));
    let last_segment = re.len() - 2;
    let j_floor = side.rail_buckets.locate(re, rail_first).min(last_segment);
    let segment = |e: f64| side.rail_buckets.locate(re, e).clamp(j_floor, last_segment);
    // Pass 2 domain: rail vertices over the wheel points [first, last) and inside the range.
    let (eta_first, eta_last) = (eta(first), eta(last - 1));
    let start = re.partition_point(|&r| r < rail_first.max(eta_first));
    let end = re.partition_point(|&r| r <= rail_last.min(eta_last));
    // The wheel segment under η: from the buckets of the unrotated wheel (η_w ≈ (η − s·y)/cos ψ,
    // off by |ζ·sin ψ| < a point spacing or two), then stepped on the rotated points.
    let wheel_segment = |e: f64| {
        let mut k = side
            .wheel_buckets
            .locate(we, (e - s * y) / cos)
            .clamp(first, last - 2);
        while k + 2 < last && eta(k + 1) < e {
            k += 1;
        }
        while k > first && eta(k) >= e {
            k -= 1;
        }
        k
    };
    scratch.first = first;
    scratch.in_rail = (i0, i1);
    scratch.gap.resize(n, f64::INFINITY);
    // Lower bounds: (bound, pass, first index, end index, the other profile's segment at the
    // first point). z_k = η_w·sin ψ + ζ·cos ψ ≥ cos ψ·min ζ + the smaller end of η_w·sin ψ.
    scratch.blocks.clear();
    let lowest_wheel =
        |a: usize, b: usize| cos * side.wheel_zeta_min.min(a, b) + (we[a] * sin).min(we[b] * sin);
    // A block's span ends where the next one starts: the segment under the next block's first
    // point bounds the last one's (one segment more than needed at most, a valid bound).
    let mut a = i0;
    let mut ja = if a < i1 { segment(eta(a)) } else { 0 };
    while a < i1 {
        let b = (a + BLOCK).min(i1);
        let jb = if b < i1 {
            segment(eta(b))
        } else {
            segment(eta(b - 1))
        };
        let bound =
            lowest_wheel(a, b - 1) + side.rail_z_max.min(ja, (jb + 1).min(last_segment + 1));
        scratch.blocks.push((bound, 1, a, b, ja));
        (a, ja) = (b, jb);
    }
    let wheel_blocks = scratch.blocks.len();
    let mut a = start;
    let mut ka = if a < end { wheel_segment(re[a]) } else { 0 };
    while a < end {
        let b = (a + BLOCK).min(end);
        let kb = if b < end {
            wheel_segment(re[b])
        } else {
            wheel_segment(re[b - 1])
        };
        let bound = lowest_wheel(ka, (kb + 1).min(last - 1)) + side.rail_z_max.min(a, b - 1);
        scratch.blocks.push((bound, 2, a, b, ka));
        (a, ka) = (b, kb);
    }
    let (mut order, mut smallest) = (usize::MAX, f64::INFINITY);
    for (k, block) in scratch.blocks.iter().enumerate() {
        if block.0 < smallest {
            (order, smallest) = (k, block.0);
        }
    }
    if order == usize::MAX {
        return None;
    }
    scratch.searched.clear();
    scratch.searched.resize(wheel_blocks, false);
    // Best of each pass: (gap, index, other profile's segment).
    let mut best = [(f64::INFINITY, usize::MAX, 0_usize); 2];
    let search = |k: usize, scratch: &mut Scratch, best: &mut [(f64, usize, usize); 2]| {
        let (_, pass, a, b, other) = scratch.blocks[k];
        // Pointers move by conditional increments (the other profile is about twice as dense or
        // half as dense), then by a loop that is almost never entered: a data-dependent loop
        // would mispredict on every point.
        if pass == 1 {
            scratch.searched[k] = true;
            let (sy, slope) = (s * y, &side.rail_slope);
            let mut j = other;
            let mut found = best[0];
            let gaps = &mut scratch.gap[a..b];
            for (offset, ((&w_eta, &w_zeta), g)) in
                we[a..b].iter().zip(&wz[a..b]).zip(gaps).enumerate()
            {
                let e = sy + w_eta * cos - w_zeta * sin;
                j += usize::from(j < last_segment && re[j + 1] < e);
                j += usize::from(j < last_segment && re[j + 1] < e);
                while j < last_segment && re[j + 1] < e {
                    j += 1;
                }
                let gap = (w_eta * sin + w_zeta * cos) - (rz[j] + slope[j] * (e - re[j]));
                *g = gap;
                let i = a + offset;
                if gap < found.0 || (gap == found.0 && i < found.1) {
                    found = (gap, i, j);
                }
            }
            best[0] = found;
        } else {
            let mut i = other;
            let (mut e0, mut z0) = (eta(i), z(i));
            let (mut e1, mut z1) = (eta(i + 1), z(i + 1));
            let mut rate = (z1 - z0) / (e1 - e0);
            let mut found = best[1];
            for (jj, (&e, &r)) in re[a..b].iter().zip(&rz[a..b]).enumerate() {
                if i + 2 < last && e1 < e {
                    i += 1;
                    (e0, z0) = (e1, z1);
                    (e1, z1) = (eta(i + 1), z(i + 1));
                    while i + 2 < last && e1 < e {
                        i += 1;
                        (e0, z0) = (e1, z1);
                        (e1, z1) = (eta(i + 1), z(i + 1));
                    }
                    rate = (z1 - z0) / (e1 - e0);
                }
                let gap = z0 + rate * (e - e0) - r;
                let jj = a + jj;
                if gap < found.0 || (gap == found.0 && jj < found.1) {
                    found = (gap, jj, i);
                }
            }
            best[1] = found;
        }
    };
    search(order, scratch, &mut best);
    for k in 0..scratch.blocks.len() {
        let cut = best[0].0.min(best[1].0) + TWO_POINT_CLEARANCE;
        if k != order && scratch.blocks[k].0 <= cut {
            search(k, scratch, &mut best);
        }
    }
    let [wheel_best, rail_best] = best;
    // As the exhaustive search: a wheel vertex unless a rail vertex is strictly lower.
    let (gap, k, wt, rs, rt, at_wheel_vertex) =
        if wheel_best.1 != usize::MAX && wheel_best.0 <= rail_best.0 {
            let (gap, i, j) = wheel_best;
            let (segment, wt) = if i + 1 < last { (i, 0.0) } else { (i - 1, 1.0) };
            (
                gap,
                segment,
                wt,
                j,
                (eta(i) - re[j]) / (re[j + 1] - re[j]),
                true,
            )
        } else if rail_best.1 != usize::MAX {
            let (gap, jj, i) = rail_best;
            let t = (re[jj] - eta(i)) / (eta(i + 1) - eta(i));
            let (segment, rt) = if jj + 1 < re.len() {
                (jj, 0.0)
            } else {
                (jj - 1, 1.0)
            };
            (gap, i, t, segment, rt, false)
        } else {
            return None;
        };
    if !gap.is_finite() {
        return None;
    }
    // ∂(η, z)/∂φ of the wheel point (∂ψ/∂φ = s), interpolated on its segment.
    let lerp = |a: f64, b: f64| a + wt * (b - a);
    let deta = |k: usize| s * (-we[k] * sin - wz[k] * cos);
    let dz = |k: usize| s * (we[k] * cos - wz[k] * sin);
    let rail_slope = (rz[rs + 1] - rz[rs]) / (re[rs + 1] - re[rs]);
    let wheel_slope = (z(k + 1) - z(k)) / (eta(k + 1) - eta(k));
    // At a wheel vertex the point is fixed on the wheel and slides on the rail; at a rail vertex
    // the wheel point under it slides along the wheel segment.
    let slope = if at_wheel_vertex {
        rail_slope
    } else {
        wheel_slope
    };
    let slope_roll = lerp(dz(k), dz(k + 1)) - slope * lerp(deta(k), deta(k + 1));
    scratch.eta_of_contact = (s, y, sin, cos);
    Some(Touch {
        gap,
        eta: lerp(eta(k), eta(k + 1)),
        wheel_segment: k,
        wheel_t: wt,
        rail_segment: rs,
        rail_t: rt,
        slope_roll,
    })
}

/// The smallest gap of a second contact: a local minimum of the gaps at the wheel vertices over
/// the rail (the last evaluation's, in `scratch`) more than [`TWO_POINT_SEPARATION`] from the
/// first contact at `eta0`. Only the searched blocks hold gaps: any gap within
/// [`TWO_POINT_CLEARANCE`] of the minimum lies in one, and an unsearched neighbour is higher than
/// that, so it counts as infinite.
fn second_contact(side: &Side, scratch: &Scratch, eta0: f64) -> Option<f64> {
    let (i0, i1) = scratch.in_rail;
    let (s, y, sin, cos) = scratch.eta_of_contact;
    let (we, wz) = (&side.wheel_eta, &side.wheel_zeta);
    let eta = |i: usize| s * y + we[i] * cos - wz[i] * sin;
    let searched = |i: usize| {
        i >= i0 && i < i1 && scratch.searched.get((i - i0) / BLOCK).copied() == Some(true)
    };
    let gap = |i: usize| {
        if searched(i) {
            scratch.gap[i]
        } else {
            f64::INFINITY
        }
    };
    // The points within the separation of the contact: [near_a, near_b) (η increases with i).
    let first_beyond = |bound: f64| {
        let (mut lo, mut hi) = (i0, i1);
        while lo < hi {
            let mid = lo + (hi - lo) / 2;
            if eta(mid) <= bound {
                lo = mid + 1;
            } else {
                hi = mid;
            }
        }
        lo
    };
    let near_a = first_beyond(eta0 - TWO_POINT_SEPARATION - 1e-12);
    let near_b = first_beyond(eta0 + TWO_POINT_SEPARATION);
    let mut best: Option<f64> = None;
    for (block, _) in scratch.searched.iter().enumerate().filter(|(_, s)| **s) {
        let a = i0 + block * BLOCK;
        let b = (a + BLOCK).min(i1 - 1);
        // A local minimum of the sequence of gaps over the rail; its first point counts when it
        // is below the second, its last never (it has no successor).
        for i in (a..b).filter(|&i| i < near_a || i >= near_b) {
            let g = scratch.gap[i];
            let below_previous =
                i == i0 || (i > a && g <= scratch.gap[i - 1]) || (i == a && g <= gap(i - 1));
            let below_next = if i + 1 < a + BLOCK {
                g < scratch.gap[i + 1]
            } else {
                g < gap(i + 1)
            };
            if below_previous
                && below_next
                && (eta(i) - eta0).abs() > TWO_POINT_SEPARATION
                && best.is_none_or(|b| g < b)
            {
                best = Some(g);
            }
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::profile::{Inclination, Profile, RailHead, rail_head, s1002_wheel};

    /// Half the lateral spacing of the contact points of the test track [m] (1.5 m between the
    /// taping lines).
    const SEMI_SPACING: f64 = 0.75;

    fn cone_wheel(tan_gamma: f64) -> WheelProfile {
        // Flange back at −70 mm; a steep flange from −70 to −40 mm, then a cone.
        let mut y = Vec::new();
        let mut z = Vec::new();
        for k in 0..=1300 {
            let yy = -0.070 + k as f64 * 1e-4;
            y.push(yy);
            z.push(if yy < -0.040 { -0.028 } else { tan_gamma * yy });
        }
        // Make the flange region rise steeply towards the tread.
        for (yy, zz) in y.iter().zip(z.iter_mut()) {
            if *yy < -0.040 && *yy > -0.050 {
                *zz = -0.028 + (yy + 0.050) * (0.028 - 0.040 * tan_gamma) / 0.010;
            }
        }
        WheelProfile::new(Profile::new(y, z).expect("valid")).expect("has a flange")
    }

    fn spec<'a>(w: &'a WheelProfile, r: &'a RailProfile) -> WheelsetTrackSpec<'a> {
        WheelsetTrackSpec {
            left_wheel: w,
            right_wheel: w,
            left_rail: r,
            right_rail: r,
            gauge: 1.435,
            flange_back: 1.360,
            left_radius: 0.46,
            right_radius: 0.46,
        }
    }

    /// EN 15302's unequal radii: 920 mm left, 918 mm right.
    fn unequal_radii(w: &WheelProfile, r: &RailProfile) -> WheelsetTrack {
        WheelsetTrack::new(&WheelsetTrackSpec {
            right_radius: 0.459,
            ..spec(w, r)
        })
        .expect("valid track")
    }

    fn track(w: &WheelProfile, r: &RailProfile) -> WheelsetTrack {
        WheelsetTrack::new(&spec(w, r)).expect("valid track")
    }

    /// The exhaustive search the branch-and-bound [`touch`] must equal: every wheel vertex
    /// against the rail segment under it and every rail vertex against the wheel segment over it,
    /// at one pose; returns the smallest gap, its η and the smallest local-minimum gap of the
    /// wheel vertices more than [`TWO_POINT_SEPARATION`] from it.
    fn exhaustive(side: &Side, s: f64, y: f64, phi: f64) -> (f64, f64, Option<f64>) {
        let (sin, cos) = (s * phi).sin_cos();
        let eta: Vec<f64> = (0..side.wheel_eta.len())
            .map(|k| s * y + side.wheel_eta[k] * cos - side.wheel_zeta[k] * sin)
            .collect();
        let z: Vec<f64> = (0..side.wheel_eta.len())
            .map(|k| side.wheel_eta[k] * sin + side.wheel_zeta[k] * cos)
            .collect();
        let (re, rz) = (&side.rail_eta, &side.rail_z);
        let interpolate = |xs: &[f64], ys: &[f64], x: f64| {
            let i = xs.partition_point(|&v| v < x).clamp(1, xs.len() - 1);
            ys[i - 1] + (ys[i] - ys[i - 1]) * (x - xs[i - 1]) / (xs[i] - xs[i - 1])
        };
        let over: Vec<(f64, f64)> = eta
            .iter()
            .zip(&z)
            .filter(|(e, _)| **e >= re[0] && **e <= re[re.len() - 1])
            .map(|(&e, &zz)| (e, zz - interpolate(re, rz, e)))
            .collect();
        let mut best =
            over.iter().copied().fold(
                (f64::INFINITY, 0.0),
                |b, g| if g.1 < b.0 { (g.1, g.0) } else { b },
            );
        for (&e, &r) in re.iter().zip(rz) {
            if e >= eta[0] && e <= eta[eta.len() - 1] {
                let g = interpolate(&eta, &z, e) - r;
                if g < best.0 {
                    best = (g, e);
                }
            }
        }
        let second = (0..over.len().saturating_sub(1))
            .filter(|&i| (i == 0 || over[i].1 <= over[i - 1].1) && over[i].1 < over[i + 1].1)
            .filter(|&i| (over[i].0 - best.1).abs() > TWO_POINT_SEPARATION)
            .map(|i| over[i].1)
            .min_by(f64::total_cmp);
        (best.0, best.1, second)
    }

    /// Rounding of the two ways of interpolating a segment [m].
    const INTERPOLATION_ROUNDING: f64 = 1e-15;

    #[test]
    fn branch_and_bound_equals_the_exhaustive_search() {
        let w = s1002_wheel().unwrap();
        let r = rail_head(RailHead::R60E1, Inclination::OneIn(40.0)).unwrap();
        let cone = cone_wheel(0.05);
        // EN 15302 wheel B on rail A jumps from the tread to the flange root near y = 2.9 mm,
        // through a two-point contact.
        let file = |name: &str| {
            let path = format!(
                "{}/../../fixtures/en15302/{name}",
                env!("CARGO_MANIFEST_DIR")
            );
            Profile::from_mm_text(&std::fs::read_to_string(path).unwrap()).unwrap()
        };
        let b = WheelProfile::new(file("RUIC519B.dat")).unwrap();
        let rail_a = RailProfile::in_track_frame(file("SUIC519A.dat")).unwrap();
        let tracks = [track(&w, &r), track(&cone, &r), track(&b, &rail_a)];
        let mut scratch = Scratch::default();
        let mut second_contacts = 0;
        for t in &tracks {
            for (side, s) in [(&t.left, 1.0), (&t.right, -1.0)] {
                for k in -160..=160 {
                    let y = f64::from(k) * 5e-5 + 1.3e-7;
                    for phi in [0.0, 4e-4, -1.1e-3, 3e-3] {
                        let got = touch(side, s, y, phi, None, &mut scratch).expect("contact");
                        let (gap, eta, second) = exhaustive(side, s, y, phi);
                        assert!(
                            (got.gap - gap).abs() <= INTERPOLATION_ROUNDING,
                            "y {y} φ {phi}: {} vs {gap}",
                            got.gap
                        );
                        assert!((got.eta - eta).abs() <= 1e-9, "y {y} φ {phi}");
                        let mine = second_contact(side, &scratch, got.eta)
                            .filter(|g| g - got.gap <= TWO_POINT_CLEARANCE);
                        let theirs = second.filter(|g| g - gap <= TWO_POINT_CLEARANCE);
                        assert_eq!(mine.is_some(), theirs.is_some(), "y {y} φ {phi}");
                        second_contacts += usize::from(mine.is_some());
                    }
                }
            }
        }
        // The poses include two-point contacts, so the check above is not vacuous.
        assert!(second_contacts > 0);
    }

    #[test]
    fn centred_symmetric_wheelset_has_no_delta_r() {
        let w = s1002_wheel().unwrap();
        let r = rail_head(RailHead::R60E1, Inclination::OneIn(40.0)).unwrap();
        let p = track(&w, &r).contact_at(0.0, 0.0).unwrap();
        assert!(p.delta_r.abs() < 1e-9, "{}", p.delta_r);
        assert!(p.roll.abs() < 1e-9);
        assert!(!p.flange_contact, "{p:?}");
    }

    /// A cone (tan γ = λ) on a crowned rail (R_r = 300 mm at the contact) with roll: the roll φ =
    /// Δr/(2l) turns each cone by ±φ, which moves the contact across the wheel by r₀·φ and across
    /// the rail crown by R_r·φ, so Δr = 2λ·(y + (r₀ + R_r)·φ), i.e.
    /// Δr = 2λy / (1 − λ·(r₀ + R_r)/l) (first order in φ). On the 0.1 mm rail grid the contact
    /// sits on a vertex, at most one grid step from the smooth contact: |error| ≤ 2λ·step.
    #[test]
    fn cone_with_roll_follows_the_linear_theory() {
        let lambda = 0.05;
        let w = cone_wheel(lambda);
        let r = rail_head(RailHead::R60E1, Inclination::OneIn(20.0)).unwrap();
        let t = track(&w, &r);
        let factor = 1.0 / (1.0 - lambda * (0.46 + 0.300) / SEMI_SPACING);
        for y in [0.002, 0.003, 0.004, 0.005] {
            let p = t.contact_at(y, 0.0).unwrap();
            let expected = 2.0 * lambda * y * factor;
            let bound = 2.0 * lambda * crate::profile::ANALYTIC_STEP;
            assert!(
                (p.delta_r - expected).abs() <= bound,
                "y {y}: {} vs {expected}",
                p.delta_r
            );
        }
    }

    #[test]
    fn antisymmetric_in_y_for_a_symmetric_wheelset() {
        let w = s1002_wheel().unwrap();
        let r = rail_head(RailHead::R60E1, Inclination::OneIn(40.0)).unwrap();
        let t = track(&w, &r);
        for y in [0.002, 0.005] {
            let a = t.contact_at(y, 0.0).unwrap();
            let b = t.contact_at(-y, 0.0).unwrap();
            assert!((a.delta_r + b.delta_r).abs() < 1e-9 && (a.roll + b.roll).abs() < 1e-9);
        }
    }

    /// The windowed sweep returns what the global search gives at each point, across tread,
    /// jumps and flange contact.
    #[test]
    fn sweep_equals_global_search() {
        let w = s1002_wheel().unwrap();
        let r = rail_head(RailHead::R60E1, Inclination::OneIn(40.0)).unwrap();
        let t = track(&w, &r);
        let sweep = t.sweep(-0.009, 0.009, 181).unwrap();
        for p in sweep.iter().step_by(7) {
            let g = t.contact_at(p.displacement, p.roll).unwrap();
            assert!(
                (g.delta_r - p.delta_r).abs() < 1e-12,
                "y {}: {} vs {}",
                p.displacement,
                g.delta_r,
                p.delta_r
            );
            assert_eq!(g.flange_contact, p.flange_contact);
        }
    }

    /// A range symmetric about 0 gives exactly antisymmetric displacements with exact ends, and
    /// on a symmetric wheelset with the roll neglected the mirrored half of the sweep is, to the
    /// bit, what solving each point gives; with the roll solved Δr(−y) = −Δr(y) exactly.
    #[test]
    #[allow(clippy::float_cmp)]
    fn mirrored_sweep_is_the_direct_result() {
        let w = s1002_wheel().unwrap();
        let r = rail_head(RailHead::R60E1, Inclination::OneIn(40.0)).unwrap();
        let t = track(&w, &r);
        assert!(t.is_symmetric());
        let neglected = t.clone().with_roll_model(RollModel::Neglected);
        for count in [181, 200] {
            let sweep = neglected.sweep(-0.009, 0.009, count).unwrap();
            assert_eq!(sweep[0].displacement, -0.009);
            assert_eq!(sweep[count - 1].displacement, 0.009);
            for (k, p) in sweep.iter().enumerate() {
                assert_eq!(p.displacement, -sweep[count - 1 - k].displacement);
                assert_eq!(
                    *p,
                    neglected.contact_at(p.displacement, 0.0).unwrap(),
                    "{k}"
                );
            }
        }
        let solved = t.sweep(-0.009, 0.009, 181).unwrap();
        // All but the middle point (y = 0, its own mirror image, solved to the tolerance).
        for (p, m) in solved
            .iter()
            .zip(solved.iter().rev())
            .filter(|(p, _)| p.displacement != 0.0)
        {
            assert_eq!(p.delta_r, -m.delta_r);
            assert_eq!(p.roll, -m.roll);
            assert_eq!(p.left, m.right);
            assert!(p.residual <= ROLL_TOLERANCE);
        }
    }

    /// Unequal sides are solved point by point: with the roll neglected the sweep is the direct
    /// result to the bit.
    #[test]
    #[allow(clippy::float_cmp)]
    fn unequal_sides_are_not_mirrored() {
        let w = s1002_wheel().unwrap();
        let r = rail_head(RailHead::R60E1, Inclination::OneIn(40.0)).unwrap();
        let t = unequal_radii(&w, &r).with_roll_model(RollModel::Neglected);
        assert!(!t.is_symmetric());
        let sweep = t.sweep(-0.009, 0.009, 181).unwrap();
        for p in &sweep {
            assert_eq!(*p, t.contact_at(p.displacement, 0.0).unwrap());
        }
        assert!((sweep[0].delta_r + sweep[180].delta_r).abs() > 1e-4);
    }

    /// Unequal radii (EN 15302's 920/918 mm): centred, Δr(0) is the 1 mm radius difference
    /// amplified by the roll φ ≈ Δr/(2l) it causes, which shifts both contacts towards the larger
    /// wheel's flange (as in `cone_with_roll_follows_the_linear_theory`, a factor
    /// 1/(1 − λ(r₀ + R_r)/l) > 1 for a positive conicity; below 2 for λ < 0.5). The centred
    /// position y_c (Δr = 0) moves towards the smaller wheel (negative y: the right one).
    #[test]
    fn unequal_radii_shift_the_centre() {
        let w = s1002_wheel().unwrap();
        let r = rail_head(RailHead::R60E1, Inclination::OneIn(40.0)).unwrap();
        let t = unequal_radii(&w, &r);
        let p = t.contact_at(0.0, 0.0).unwrap();
        assert!(p.delta_r > 1.0e-3 && p.delta_r < 2.0e-3, "{}", p.delta_r);
        let table =
            crate::conicity::DeltaRTable::from_geometry(&t.sweep(-0.009, 0.009, 1801).unwrap())
                .unwrap();
        assert!(table.centre().unwrap() < -1e-3);
    }

    #[test]
    fn flange_contact_at_large_displacement() {
        let w = s1002_wheel().unwrap();
        let r = rail_head(RailHead::R60E1, Inclination::OneIn(40.0)).unwrap();
        let t = track(&w, &r);
        let p = t.contact_at(0.009, 0.0).unwrap();
        assert!(
            p.flange_contact && p.left.flange && !p.right.flange,
            "{p:?}"
        );
        let p = t.contact_at(0.003, 0.0).unwrap();
        assert!(!p.flange_contact, "{p:?}");
    }

    #[test]
    fn wheel_off_the_rail_is_an_error() {
        let w = s1002_wheel().unwrap();
        let r = rail_head(RailHead::R60E1, Inclination::None).unwrap();
        let wide = WheelsetTrack::new(&WheelsetTrackSpec {
            left_wheel: &w,
            right_wheel: &w,
            left_rail: &r,
            right_rail: &r,
            gauge: 1.8,
            flange_back: 1.360,
            left_radius: 0.46,
            right_radius: 0.46,
        })
        .unwrap();
        assert!(matches!(
            wide.contact_at(0.0, 0.0),
            Err(ContactError::NoContact { .. })
        ));
        assert!(matches!(
            WheelsetTrack::new(&WheelsetTrackSpec {
                left_wheel: &w,
                right_wheel: &w,
                left_rail: &r,
                right_rail: &r,
                gauge: 1.3,
                flange_back: 1.360,
                left_radius: 0.46,
                right_radius: 0.46,
            }),
            Err(ContactError::InvalidGeometry { .. })
        ));
    }
}
