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
//! [`FLANGE_CONTACT_ANGLE`], when its contact point lies at or beyond (towards the flange tip)
//! the steepest point of its flange flank (a climbing flange), or when a second contact
//! (two-point contact) exists: a gap minimum more than [`TWO_POINT_SEPARATION`] from the first,
//! within [`TWO_POINT_CLEARANCE`] of touching.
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
    /// Roll angle φ [rad], positive with the left wheel up.
    pub roll: f64,
    /// Left wheel's contact.
    pub left: ContactPoint,
    /// Right wheel's contact.
    pub right: ContactPoint,
    /// Flange contact on either wheel (see the module docs).
    pub flange_contact: bool,
    /// Iterations of the roll search.
    pub iterations: usize,
    /// Final residual |d_L − d_R| [m] of the roll equation.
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
        Ok(Self {
            left: Side::new(
                spec.left_wheel,
                spec.left_rail,
                spec.gauge,
                spec.flange_back,
                spec.left_radius,
            ),
            right: Side::new(
                spec.right_wheel,
                spec.right_rail,
                spec.gauge,
                spec.flange_back,
                spec.right_radius,
            ),
            nominal_radii: (spec.left_radius, spec.right_radius),
        })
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
        if let Some((hl, hr)) = hint {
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
        let left = contact_point(&self.left, &l, &scratch.0.gaps);
        let right = contact_point(&self.right, &r, &scratch.1.gaps);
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

    /// Δr(y) at `count` displacements from `from` to `to` [m] (inclusive), continuing the roll
    /// search from point to point.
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
        let mut out = Vec::with_capacity(count);
        let (mut roll, mut previous_roll) = (0.0, 0.0);
        let mut hint = None;
        let mut scratch = (Scratch::default(), Scratch::default());
        for k in 0..count {
            let y = from + (to - from) * k as f64 / (count - 1) as f64;
            // Linear extrapolation of the roll from the last two points.
            let guess = if k >= 2 {
                2.0 * roll - previous_roll
            } else {
                roll
            };
            let (p, etas) = self.solve(y, guess, hint, &mut scratch)?;
            hint = Some(etas);
            previous_roll = roll;
            roll = p.roll;
            out.push(p);
        }
        Ok(out)
    }
}

/// The contact point of one side from its smallest-gap candidate and all candidate gaps.
fn contact_point(side: &Side, t: &Touch, gaps: &[(f64, f64)]) -> ContactPoint {
    let i = t.wheel_segment;
    let lerp = |v: &[f64]| v[i] + t.wheel_t * (v[i + 1] - v[i]);
    let j = t.rail_segment;
    let rail_slope =
        (side.rail_z[j + 1] - side.rail_z[j]) / (side.rail_eta[j + 1] - side.rail_eta[j]);
    let two_point = second_contact(gaps, t.eta).is_some_and(|g| g - t.gap <= TWO_POINT_CLEARANCE);
    let contact_angle = rail_slope.atan();
    let wheel_lateral = lerp(&side.wheel_own);
    ContactPoint {
        rolling_radius: -lerp(&side.wheel_zeta),
        contact_angle,
        wheel_lateral,
        rail_lateral: side.rail_own[j] + t.rail_t * (side.rail_own[j + 1] - side.rail_own[j]),
        two_point,
        flange: two_point
            || contact_angle >= FLANGE_CONTACT_ANGLE
            || wheel_lateral <= side.flange_flank,
    }
}

/// Reusable buffers of one side's gap evaluation.
#[derive(Debug, Default)]
struct Scratch {
    /// Transformed wheel points in the window: η [m].
    eta: Vec<f64>,
    /// Their heights z [m].
    z: Vec<f64>,
    /// The local minima (η, gap) of the wheel-vertex gaps of the last evaluation [m].
    gaps: Vec<(f64, f64)>,
}

/// The smallest vertical gap between the wheel of `side` (sign `s`) at pose (y, φ) and its rail;
/// `None` if the profiles do not overlap laterally. The local minima of the gaps are left in
/// `scratch.gaps` for the two-point check.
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
    // The η range searched: the rail, or its part inside the window.
    let (rail_first, rail_last) = match window {
        None => (re[0], re[re.len() - 1]),
        Some((a, b)) => (a.max(re[0]), b.min(re[re.len() - 1])),
    };
    if rail_first >= rail_last {
        return None;
    }
    // Window of wheel points that can lie over the rail: the rotation moves a point laterally by
    // at most |sin ψ|·max|ζ| + (1 − cos ψ)·max|η|.
    let margin = sin.abs() * side.max_zeta + (1.0 - cos) * side.max_eta + 1e-3;
    let first = we
        .partition_point(|&e| e < rail_first - margin - s * y)
        .saturating_sub(1);
    let last = (we.partition_point(|&e| e <= rail_last + margin - s * y) + 1).min(n);
    if last < first + 2 {
        return None;
    }
    scratch.eta.clear();
    scratch.z.clear();
    scratch.gaps.clear();
    for k in first..last {
        scratch.eta.push(s * y + we[k] * cos - wz[k] * sin);
        scratch.z.push(we[k] * sin + wz[k] * cos);
    }
    let (eta, z) = (&scratch.eta, &scratch.z);
    let m = eta.len();
    let rs_slope = &side.rail_slope;
    // Best candidate: (gap, wheel segment, wheel t, rail segment, rail t, at a wheel vertex).
    let mut best = (f64::INFINITY, 0_usize, 0.0_f64, 0_usize, 0.0_f64, true);
    // Wheel vertices against the rail segment under each (two predictable loops instead of one
    // merge); local minima of this sequence are kept for the two-point check.
    let mut j = re
        .partition_point(|&r| r < rail_first)
        .saturating_sub(1)
        .min(re.len() - 2);
    let (mut before, mut previous) = (f64::INFINITY, f64::INFINITY);
    for i in 0..m {
        let e = eta[i];
        if e < rail_first {
            continue;
        }
        if e > rail_last {
            break;
        }
        while re[j + 1] < e {
            j += 1;
        }
        let gap = z[i] - (rz[j] + rs_slope[j] * (e - re[j]));
        if previous <= before && previous < gap && i > 0 {
            scratch.gaps.push((eta[i - 1], previous));
        }
        before = previous;
        previous = gap;
        if gap < best.0 {
            let (segment, wt) = if i + 1 < m { (i, 0.0) } else { (i - 1, 1.0) };
            best = (gap, segment, wt, j, (e - re[j]) / (re[j + 1] - re[j]), true);
        }
    }
    // Rail vertices against the wheel segment over each.
    let mut i = 0_usize;
    let start = re.partition_point(|&r| r < rail_first);
    for (jj, (&e, &r)) in re.iter().zip(rz).enumerate().skip(start) {
        if e < eta[0] {
            continue;
        }
        if e > eta[m - 1] || e > rail_last {
            break;
        }
        while eta[i + 1] < e {
            i += 1;
        }
        let t = (e - eta[i]) / (eta[i + 1] - eta[i]);
        let gap = z[i] + t * (z[i + 1] - z[i]) - r;
        if gap < best.0 {
            let (segment, rt) = if jj + 1 < re.len() {
                (jj, 0.0)
            } else {
                (jj - 1, 1.0)
            };
            best = (gap, i, t, segment, rt, false);
        }
    }
    if !best.0.is_finite() {
        return None;
    }
    let (gap, ws, wt, rs, rt, at_wheel_vertex) = best;
    let k = first + ws;
    // ∂(η, z)/∂φ of the wheel point (∂ψ/∂φ = s), interpolated on its segment.
    let lerp = |a: f64, b: f64| a + wt * (b - a);
    let deta = |k: usize| s * (-we[k] * sin - wz[k] * cos);
    let dz = |k: usize| s * (we[k] * cos - wz[k] * sin);
    let rail_slope = (rz[rs + 1] - rz[rs]) / (re[rs + 1] - re[rs]);
    let wheel_slope = (z[ws + 1] - z[ws]) / (eta[ws + 1] - eta[ws]);
    // At a wheel vertex the point is fixed on the wheel and slides on the rail; at a rail vertex
    // the wheel point under it slides along the wheel segment.
    let slope = if at_wheel_vertex {
        rail_slope
    } else {
        wheel_slope
    };
    let slope_roll = lerp(dz(k), dz(k + 1)) - slope * lerp(deta(k), deta(k + 1));
    Some(Touch {
        gap,
        eta: lerp(eta[ws], eta[ws + 1]),
        wheel_segment: k,
        wheel_t: wt,
        rail_segment: rs,
        rail_t: rt,
        slope_roll,
    })
}

/// The smallest gap of a second contact: a local minimum of the gaps at the wheel vertices
/// (`gaps` holds only local minima) more than [`TWO_POINT_SEPARATION`] from the first contact at
/// `eta0`.
fn second_contact(gaps: &[(f64, f64)], eta0: f64) -> Option<f64> {
    gaps.iter()
        .filter(|g| (g.0 - eta0).abs() > TWO_POINT_SEPARATION)
        .map(|g| g.1)
        .min_by(f64::total_cmp)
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

    fn track<'a>(w: &'a WheelProfile, r: &'a RailProfile) -> WheelsetTrack {
        WheelsetTrack::new(&WheelsetTrackSpec {
            left_wheel: w,
            right_wheel: w,
            left_rail: r,
            right_rail: r,
            gauge: 1.435,
            flange_back: 1.360,
            left_radius: 0.46,
            right_radius: 0.46,
        })
        .expect("valid track")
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

    /// Unequal radii (EN 15302's 920/918 mm): centred, Δr(0) is the 1 mm radius difference
    /// amplified by the roll φ ≈ Δr/(2l) it causes, which shifts both contacts towards the larger
    /// wheel's flange (as in `cone_with_roll_follows_the_linear_theory`, a factor
    /// 1/(1 − λ(r₀ + R_r)/l) > 1 for a positive conicity; below 2 for λ < 0.5). The centred
    /// position y_c (Δr = 0) moves towards the smaller wheel (negative y: the right one).
    #[test]
    fn unequal_radii_shift_the_centre() {
        let w = s1002_wheel().unwrap();
        let r = rail_head(RailHead::R60E1, Inclination::OneIn(40.0)).unwrap();
        let t = WheelsetTrack::new(&WheelsetTrackSpec {
            left_wheel: &w,
            right_wheel: &w,
            left_rail: &r,
            right_rail: &r,
            gauge: 1.435,
            flange_back: 1.360,
            left_radius: 0.460,
            right_radius: 0.459,
        })
        .unwrap();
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
