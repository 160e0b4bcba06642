//! Tabulated elastic wheel–rail contact: one table per wheel and rail pair over the wheel's
//! lateral position relative to its own rail, with up to four patches per wheel (tread, flange
//! root and flange flank: zones split where the single contact jumps), Hertz normal contact and
//! Kalker's linear coefficients at a reference load.
//!
//! # Model
//! Per side, lateral coordinates η are measured outwards from the track centre and z upwards, as
//! in `raildyn_contact::geometry`: a wheel profile point (p_y, p_z) lies in the wheelset frame at
//! η_w = f/2 + (p_y − p_fb), ζ_w = (p_z − p_tape) − r₀, a rail point at η_r = g/2 + (q_y − q_gp),
//! z_r = q_z − q_top. With the wheel displaced outwards by d relative to its rail and its axle at
//! height z_a, the vertical gap at η is
//! ```text
//! G(η) = z_a + ζ_w(η − d) − z_r(η)
//! ```
//! The wheel profile is split into up to [`PATCHES`] zones (tread, flange root, flank) in the
//! middles of the largest jumps of the single contact point across the range (no single
//! contact moves across a split); each zone's smallest gap
//! h_p(d) = min_η (ζ_w(η − d) − z_r(η)) over the zone is a candidate patch p (the minimum of the
//! difference of two polylines lies at a vertex of one of them, so every vertex is tried). The
//! minimum over a fixed part of the wheel is continuous in d, so every patch appears and
//! disappears with its own geometry (no step, and no ramp between table rows). The tables are
//! normalised so that the tread gap of the centred wheel is 0: a wheel whose axle stands z above
//! its nominal height has the vertical gap z + h_p(d) at patch p.
//!
//! Two neighbouring patches whose overlaps join are one contact region, not two (on S1002/54E1
//! the flange root's zone comes within 0.07 mm of the tread's contact just before the 22 mm jump,
//! on S1002/60E1 1:40 the tread's two zones within 0.01 mm at the centred position, while a
//! loaded patch overlaps by 0.05–0.1 mm): between the minima of zones k and k + 1 the table keeps
//! the saddle g_S (the largest gap between them, where the regions meet) and its place. With
//! the overlaps u_p = −(z + h_p) and the saddle's e = −(z + g_S) > 0 (the regions joined), the
//! excess e below the saddle is shared in proportion to the valleys' depths D_p = g_S − h_p:
//! ```text
//! u_k ← u_k − (1 − θ)·e,  u_{k+1} ← u_{k+1} − θ·e,  θ = (D_k + ε)/(D_k + D_{k+1} + 2ε)
//! ```
//! so a zone whose minimum lies on its edge (D = 0: the neighbour's contact seen across the
//! split) carries almost nothing (ε = [`SHARE_FLOOR`] keeps θ continuous where both valleys
//! vanish), two equal valleys share the joined region half and half, and each patch keeps its
//! own overlap while the regions are apart (e ≤ 0): [`shared_overlaps`]. The shares are
//! continuous in (d, z); they are not the gradient of one potential (each patch's force still
//! acts along its own normal while θ and the saddle vary with d), a departure from the
//! conservative single patch that is confined to joined regions.
//!
//! At each patch: the contact angle δ (slope angle of the rail there, positive when the rail
//! rises outwards, i.e. towards the flange), the rolling radius r = −ζ_w, the contact position
//! η_c, and the Hertz patch of a reference load N_ref from the relative curvatures
//! A = cos δ/(2r) (rolling direction; the rail is straight) and B = ½·G''(η_c)·cos³δ (lateral,
//! from the polylines over ±[`CURVATURE_HALF_BASE`]). Elastic normal contact along the normal,
//! whose approach is the vertical overlap times cos δ (Hertz, Johnson 1985 §4.2):
//! ```text
//! N = K·(−(z + h_p)·cos δ)^{3/2},  K = N_ref / δ_ref^{3/2}
//! a, b ∝ N^{1/3},  f₁₁, f₂₂ ∝ N^{2/3},  f₂₃ ∝ N,  f₃₃ ∝ N^{4/3}
//! ```
//! (Kalker 1990: f₁₁ = G·a·b·C₁₁, f₂₂ = G·a·b·C₂₂, f₂₃ = G·(ab)^{3/2}·C₂₃, f₃₃ = G·(ab)²·C₃₃ with
//! C fixed by a/b, which does not change with the load). A wheel whose gaps are all open carries
//! nothing: it has lifted.
//!
//! Between rows the gap is the cubic Hermite interpolant of the rows' gaps and slopes
//! dh_p/dd = −tan δ (C¹ in d), and the contact angle is that interpolant's own,
//! tan δ = −dh_p/dd: the normal force's direction (−s·sin δ, cos δ) is then the gradient of the
//! overlap −(z + h_p(d)) at every d, so a patch's normal force does no work around a closed path
//! in (d, z) beyond what the Hertz constant's change along d gives (O(overlap) of it). The other
//! fields (radius, Hertz and Kalker constants) are interpolated linearly. With a table spacing
//! halved three times from 0.05 mm, each wheel's mean Y and Q in the freight paper's curve move
//! by at most 0.8 kN, then 0.3 kN (`tests/simulation_contact.rs`). The zones are found on a
//! grid of [`JUMP_STEP`] whatever the table's spacing.
//!
//! Where a patch is nearly conformal (B/A outside [1/25, 25], about a/b outside the range of
//! Kalker's table) B is limited to that range; the table counts such rows
//! ([`WheelRailTable::limited_rows`]).

use crate::error::{Result, SimulationError};
use raildyn_contact::hertz::hertz;
use raildyn_contact::kalker::creep_coefficients;
use raildyn_contact::material::CombinedMaterial;
use raildyn_contact::profile::{RailProfile, WheelProfile};

/// Half-base of the three-point estimate of the profiles' lateral curvature at a contact [m].
pub const CURVATURE_HALF_BASE: f64 = 1.0e-3;
/// Reference load of the tabulated Hertz patches and creep coefficients [N].
pub const REFERENCE_LOAD: f64 = 50.0e3;
/// Range of B/A kept at a patch (about a/b ∈ [0.13, 7.6], inside Kalker's table) [-].
pub const CURVATURE_RATIO_LIMITS: (f64, f64) = (1.0 / 25.0, 25.0);

/// How far a patch that exists in one row only is lifted towards the row where it does not
/// [m]: 1 mm. Only a zone that leaves the rail's lateral extent between two rows exists in one
/// row only (its gap there is many millimetres: it carries nothing either way).
pub const OPENING: f64 = 1.0e-3;

/// Gaps from this on mark a patch as open (no contact of its own) [m].
pub const OPEN_FROM: f64 = 0.5 * OPEN;

/// Spacing of the outward displacements on which the single contact's jumps are found [m]
/// (independent of the table's spacing).
pub const JUMP_STEP: f64 = 2.5e-5;

/// Smallest jump of the single contact on the wheel that places the zone split [m].
pub const MIN_JUMP: f64 = 2.0e-3;

/// The gap of a zone that does not overlap its rail at all [m] (open by far).
pub const OPEN: f64 = 1.0;

/// Halley iterations allowed for the series contact–support spring ([`TrackSupport`]; three
/// suffice from D = 10⁻³ to 10⁴).
pub const SERIES_ITERATIONS: usize = 12;

/// Patches per wheel: the wheel split into zones where the single contact jumps (the three
/// largest jumps: on S1002/54E1 1:20 tread, flange root, the root's steep part and the flank);
/// a wheel–rail pair with fewer jumps leaves the last zones empty.
pub const PATCHES: usize = 4;

/// One patch's tabulated quantities at one displacement.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PatchRow {
    /// Smallest vertical gap h_p(d) of the zone, normalised [m].
    pub gap: f64,
    /// Contact angle δ [rad], positive towards the flange.
    pub angle: f64,
    /// Rolling radius r [m].
    pub radius: f64,
    /// Contact position η_c, outwards from the track centre, in the wheelset frame with d = 0
    /// [m] (the wheel point's η_w).
    pub eta: f64,
    /// sin δ and cos δ [-] (between rows: from tan δ = −dh_p/dd of the interpolated gap).
    pub trig: (f64, f64),
    /// tan δ = −dh_p/dd [-] (the envelope's slope; between rows the derivative of the cubic
    /// Hermite gap, so that the force's direction is the gap's gradient).
    pub tangent: f64,
    /// Hertz constant K = N_ref/δ_ref^{3/2} [N/m^{3/2}].
    pub stiffness: f64,
    /// (K/N_ref)^{1/3} [m^{-1/2}]: a patch at Hertz approach x has the size of the reference
    /// patch times this·√x (a, b ∝ N^{1/3} = (K·x^{3/2})^{1/3}).
    pub size: f64,
    /// Semi-axes a (rolling), b (lateral) at N_ref [m].
    pub semi_axes: (f64, f64),
    /// Kalker's f₁₁, f₂₂ [N], f₂₃ [N·m], f₃₃ [N·m²] at N_ref.
    pub coefficients: [f64; 4],
}

/// The fields of a tabulated patch that [`WheelRailTable::rest`] gives (units as
/// [`PatchRow`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PatchRest {
    /// sin δ [-].
    pub sin: f64,
    /// cos δ [-] (the bits of [`WheelRailTable::head`]'s).
    pub cos: f64,
    /// Rolling radius r [m].
    pub radius: f64,
    /// Hertz constant K [N/m^{3/2}].
    pub stiffness: f64,
    /// (K/N_ref)^{1/3} [m^{-1/2}].
    pub size: f64,
    /// Semi-axes (a, b) at N_ref [m].
    pub semi_axes: (f64, f64),
    /// Kalker's f₁₁, f₂₂ [N], f₂₃ [N·m], f₃₃ [N·m²] at N_ref.
    pub coefficients: [f64; 4],
}

/// A patch at the current load: what the creep law and the force assembly need.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PatchAt {
    /// Normal force N [N] (0 when open).
    pub normal: f64,
    /// Contact angle δ [rad].
    pub angle: f64,
    /// sin δ and cos δ [-].
    pub trig: (f64, f64),
    /// Rolling radius r [m].
    pub radius: f64,
    /// Contact position η_c [m] (outwards, wheelset frame).
    pub eta: f64,
    /// Semi-axes (a, b) [m] at this load.
    pub semi_axes: (f64, f64),
    /// f₁₁, f₂₂ [N], f₂₃ [N·m], f₃₃ [N·m²] at this load.
    pub coefficients: [f64; 4],
}

/// The contact table of one wheel on one rail.
#[derive(Debug, Clone, PartialEq)]
pub struct WheelRailTable {
    /// First outward displacement d₀ [m].
    start: f64,
    /// Spacing Δd [m].
    step: f64,
    /// Rows × patches, row-major.
    rows: Vec<[PatchRow; PATCHES]>,
    /// Per row, the saddle between patches k and k + 1: (gap g_S [m], normalised as the gaps;
    /// η_w [m]); the gap is [`OPEN`] where either patch is beside the rail.
    saddles: Vec<[(f64, f64); PATCHES - 1]>,
    /// Rows whose curvature ratio was limited.
    limited: usize,
    /// Nominal radius r₀ [m].
    nominal_radius: f64,
}

/// A profile placed in the outward frame, with linear interpolation.
struct Placed {
    eta: Vec<f64>,
    z: Vec<f64>,
}

impl Placed {
    fn height(&self, eta: f64) -> Option<f64> {
        let (first, last) = (self.eta[0], self.eta[self.eta.len() - 1]);
        if !(eta >= first && eta <= last) {
            return None;
        }
        let i = self
            .eta
            .partition_point(|&v| v <= eta)
            .clamp(1, self.eta.len() - 1);
        let (e0, e1) = (self.eta[i - 1], self.eta[i]);
        let t = (eta - e0) / (e1 - e0);
        Some(self.z[i - 1] + t * (self.z[i] - self.z[i - 1]))
    }

    /// As [`Placed::height`] for increasing `eta` from call to call: `segment` is advanced
    /// from where the previous call left it (a sweep over a sorted sequence, O(1) per call).
    fn height_walk(&self, eta: f64, segment: &mut usize) -> Option<f64> {
        let n = self.eta.len();
        if !(eta >= self.eta[0] && eta <= self.eta[n - 1]) {
            return None;
        }
        while *segment + 2 < n && self.eta[*segment + 1] < eta {
            *segment += 1;
        }
        let i = *segment;
        let (e0, e1) = (self.eta[i], self.eta[i + 1]);
        let t = (eta - e0) / (e1 - e0);
        Some(self.z[i] + t * (self.z[i + 1] - self.z[i]))
    }

    fn slope(&self, eta: f64) -> f64 {
        let i = self
            .eta
            .partition_point(|&v| v <= eta)
            .clamp(1, self.eta.len() - 1);
        (self.z[i] - self.z[i - 1]) / (self.eta[i] - self.eta[i - 1])
    }
}

/// What defines a wheel–rail table: the profiles and the placement.
#[derive(Debug, Clone, Copy)]
pub struct TableSpec<'a> {
    /// The wheel.
    pub wheel: &'a WheelProfile,
    /// The rail (already inclined).
    pub rail: &'a RailProfile,
    /// Track gauge g [m].
    pub gauge: f64,
    /// Flange-back distance f [m].
    pub flange_back: f64,
    /// Nominal rolling radius r₀ [m] at the taping line.
    pub radius: f64,
    /// Elastic constants of the pair.
    pub material: &'a CombinedMaterial,
    /// Outward displacements covered, (from, to) [m].
    pub range: (f64, f64),
    /// Spacing of the rows [m].
    pub step: f64,
}

impl WheelRailTable {
    /// Builds the table (module docs).
    ///
    /// # Errors
    /// [`SimulationError::Invalid`] for a range or step that is not finite and increasing, or a
    /// displacement at which the wheel does not overlap its rail; the contact crate's errors for
    /// a Hertz or Kalker evaluation that fails.
    pub fn new(spec: &TableSpec<'_>) -> Result<Self> {
        let (from, to) = spec.range;
        if !(from.is_finite() && to.is_finite() && from < to) {
            return Err(SimulationError::Invalid {
                name: "contact table range (from < to) [m]",
                expected: "finite and increasing",
                value: to - from,
            });
        }
        if !(spec.step.is_finite() && spec.step > 0.0 && spec.step < to - from) {
            return Err(SimulationError::Invalid {
                name: "contact table step [m]",
                expected: "finite, > 0 and less than the range",
                value: spec.step,
            });
        }
        let wp = spec.wheel.profile();
        let wheel = Placed {
            eta: wp
                .lateral()
                .iter()
                .map(|p| 0.5 * spec.flange_back + (p - spec.wheel.flange_back()))
                .collect(),
            z: wp
                .height()
                .iter()
                .map(|z| (z - spec.wheel.taping_height()) - spec.radius)
                .collect(),
        };
        let rp = spec.rail.profile();
        let rail = Placed {
            eta: rp
                .lateral()
                .iter()
                .map(|q| 0.5 * spec.gauge + (q - spec.rail.gauge_point()))
                .collect(),
            z: rp.height().iter().map(|z| z - spec.rail.top()).collect(),
        };
        #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
        let count = ((to - from) / spec.step).round() as usize + 1;
        #[allow(clippy::cast_precision_loss)]
        let at = |i: usize| from + spec.step * i as f64;
        // The zone splits, in the wheelset frame: the middles of the (up to PATCHES − 1) largest
        // jumps of the single (smallest-gap) contact on the wheel over the range — parts of the
        // profile that no single contact reaches (tread to flange root, root to flank), so that
        // no contact moves across a split; without a jump of at least `MIN_JUMP`, one split at
        // the midpoint between the flank's steepest point and the taping line. The jumps are
        // found on a grid of `JUMP_STEP` whatever the table's spacing, so that the zones (and
        // with them every patch) do not move with it.
        #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
        let fine = ((to - from) / JUMP_STEP).round() as usize + 1;
        let mut previous: Option<f64> = None;
        let mut jumps: Vec<(f64, f64)> = Vec::new();
        for i in 0..fine {
            #[allow(clippy::cast_precision_loss)]
            let d = (from + JUMP_STEP * i as f64).min(to);
            if let Some((_, eta_w)) = smallest_gap(&wheel, &rail, d, |_| true) {
                if let Some(p) = previous
                    && (p - eta_w).abs() >= MIN_JUMP
                {
                    jumps.push(((p - eta_w).abs(), 0.5 * (p + eta_w)));
                }
                previous = Some(eta_w);
            }
        }
        jumps.sort_by(|a, b| b.0.total_cmp(&a.0));
        let mut splits: Vec<f64> = jumps.iter().take(PATCHES - 1).map(|j| j.1).collect();
        if splits.is_empty() {
            let taping = 0.5 * spec.flange_back + 0.070 * spec.wheel.length_scale();
            let flank = 0.5 * spec.flange_back
                + (spec.wheel.flange_flank_position() - spec.wheel.flange_back());
            splits.push(0.5 * (taping + flank));
        }
        splits.sort_by(|a, b| b.total_cmp(a));
        // Zone z spans [lower(z), upper(z)) of η_w: the tread outermost.
        let upper = |z: usize| {
            if z == 0 {
                f64::INFINITY
            } else {
                splits.get(z - 1).copied().unwrap_or(f64::NEG_INFINITY)
            }
        };
        let lower = |z: usize| splits.get(z).copied().unwrap_or(f64::NEG_INFINITY);
        // Pass 1: each zone's smallest gap, where it is, the radius there and the gap's second
        // derivative; `None` for a zone beside the rail.
        #[derive(Clone, Copy)]
        struct Raw {
            gap: f64,
            eta_w: f64,
            radius: f64,
            second: f64,
            slope: f64,
        }
        let mut raw: Vec<[Option<Raw>; PATCHES]> = Vec::with_capacity(count);
        let mut saddle_raw: Vec<[Option<(f64, f64)>; PATCHES - 1]> = Vec::with_capacity(count);
        for i in 0..count {
            let d = at(i);
            let mut row = [None; PATCHES];
            for (zone, slot) in row.iter_mut().enumerate() {
                let (lo, hi) = (lower(zone), upper(zone));
                if lo >= hi {
                    // A zone the splits leave empty (fewer jumps than patches).
                    continue;
                }
                let in_zone = |eta_w: f64| eta_w >= lo && eta_w < hi;
                let Some((gap, eta_w)) = smallest_gap(&wheel, &rail, d, in_zone) else {
                    if zone == 0 {
                        return Err(SimulationError::Invalid {
                            name: "outward wheel displacement d [m] (the tread must overlap its rail)",
                            expected: "within the profiles' lateral extent",
                            value: d,
                        });
                    }
                    continue;
                };
                let eta = eta_w + d;
                let g = |e: f64| -> Option<f64> { Some(wheel.height(e - d)? - rail.height(e)?) };
                let hb = CURVATURE_HALF_BASE;
                let second = match (g(eta - hb), g(eta), g(eta + hb)) {
                    (Some(a), Some(b), Some(c)) => (a - 2.0 * b + c) / (hb * hb),
                    _ => 0.0,
                };
                *slot = Some(Raw {
                    gap,
                    eta_w,
                    radius: -wheel.height(eta_w).unwrap_or(-spec.radius),
                    second,
                    slope: rail.slope(eta),
                });
            }
            // The gap at the split between neighbouring zones, where their regions meet
            // (module docs).
            saddle_raw.push(std::array::from_fn(|k| {
                match (row[k], row[k + 1], splits.get(k)) {
                    (Some(_), Some(_), Some(&at)) => {
                        Some((wheel.height(at)? - rail.height(at + d)?, at))
                            .filter(|g| g.0.is_finite())
                    }
                    _ => None,
                }
            }));
            raw.push(row);
        }
        // Pass 2: the contact angle from the envelope of the gap, tan δ = −dh_p/dd (the gap of a
        // rigid contact falls with the outward displacement at the slope of the surfaces at the
        // contact; the polylines' own slope at the contact vertex is piecewise constant), by
        // central differences over the neighbouring rows where the patch exists (one-sided at an
        // end), else the rail's slope; then the Hertz patch at that angle.
        let mut rows = Vec::with_capacity(count);
        let mut limited = 0;
        for i in 0..count {
            let mut row = [PatchRow::default(); PATCHES];
            for zone in 0..PATCHES {
                let Some(r) = raw[i][zone] else {
                    // The flange zone beside the rail: open, with the tread's other values.
                    row[zone] = PatchRow {
                        gap: OPEN,
                        ..row[0]
                    };
                    continue;
                };
                let near = |j: usize| raw.get(j).and_then(|x| x[zone]).map(|x| (at(j), x.gap));
                let before = i.checked_sub(1).and_then(near);
                let after = near(i + 1);
                let here = (at(i), r.gap);
                let derivative = match (before, after) {
                    (Some(b), Some(a)) => Some((a.1 - b.1) / (a.0 - b.0)),
                    (Some(b), None) => Some((here.1 - b.1) / (here.0 - b.0)),
                    (None, Some(a)) => Some((a.1 - here.1) / (a.0 - here.0)),
                    (None, None) => None,
                };
                let angle = derivative.map_or(r.slope.atan(), |dh| (-dh).atan());
                let cos = angle.cos();
                let a_curv = cos / (2.0 * r.radius);
                let mut b_curv = 0.5 * r.second * cos * cos * cos;
                let (lo, hi) = CURVATURE_RATIO_LIMITS;
                if !(b_curv >= lo * a_curv && b_curv <= hi * a_curv) {
                    b_curv = b_curv.clamp(lo * a_curv, hi * a_curv);
                    limited += 1;
                }
                let patch = hertz(REFERENCE_LOAD, a_curv, b_curv, spec.material)?;
                let f = creep_coefficients(&patch, spec.material)?;
                row[zone] = PatchRow {
                    gap: r.gap,
                    angle,
                    trig: angle.sin_cos(),
                    tangent: angle.tan(),
                    radius: r.radius,
                    eta: r.eta_w,
                    stiffness: REFERENCE_LOAD / patch.approach().powf(1.5),
                    size: 1.0 / patch.approach().sqrt(),
                    semi_axes: (patch.semi_axis_rolling(), patch.semi_axis_lateral()),
                    coefficients: [f.f11, f.f22, f.f23, f.f33],
                };
            }
            rows.push(row);
        }
        // Normalise: the centred wheel's tread gap is 0.
        #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
        let centre = ((-from / spec.step).round() as usize).min(count - 1);
        let reference = rows[centre][0].gap;
        for row in &mut rows {
            for patch in row.iter_mut() {
                patch.gap -= reference;
            }
        }
        let saddles = saddle_raw
            .iter()
            .map(|row| row.map(|x| x.map_or((OPEN, 0.0), |(g, eta)| (g - reference, eta))))
            .collect();
        Ok(Self {
            saddles,
            start: from,
            step: spec.step,
            rows,
            limited,
            nominal_radius: spec.radius,
        })
    }

    /// Outward displacements covered (from, to) [m].
    pub fn range(&self) -> (f64, f64) {
        #[allow(clippy::cast_precision_loss)]
        let end = self.start + self.step * (self.rows.len() - 1) as f64;
        (self.start, end)
    }

    /// Rows whose lateral curvature was limited (module docs).
    pub fn limited_rows(&self) -> usize {
        self.limited
    }

    /// Nominal rolling radius r₀ [m].
    pub fn nominal_radius(&self) -> f64 {
        self.nominal_radius
    }

    /// The tabulated patches at outward displacement `d` [m], linearly interpolated; `None`
    /// outside the table.
    #[inline]
    pub fn rows_at(&self, d: f64) -> Option<[PatchRow; PATCHES]> {
        let at = self.locate(d)?;
        Some(std::array::from_fn(|p| self.row(at, p)))
    }

    /// Where outward displacement `d` [m] falls: the row below it and the fraction [-] of the
    /// way to the next; `None` outside the table.
    #[inline]
    pub fn locate(&self, d: f64) -> Option<(usize, f64)> {
        let x = (d - self.start) / self.step;
        if x.is_nan() || x < 0.0 {
            return None;
        }
        let (i, t) = crate::geometry::whole_and_fraction(x);
        if i + 1 >= self.rows.len() {
            return None;
        }
        Some((i, t))
    }

    /// Patch `p`'s gap [m], lateral offset η [m] and cos δ [-] at `at` from
    /// [`WheelRailTable::locate`]: the fields of [`WheelRailTable::row`] that decide whether the
    /// patch is loaded, computed alike. Between two rows where the patch exists the gap is the
    /// cubic Hermite interpolant of the rows' gaps and slopes dh/dd = −tan δ, and the contact
    /// angle is that interpolant's: tan δ = −dh/dd, cos δ = 1/√(1 + tan²δ). The normal force
    /// along (−s·sin δ, cos δ) is then the gradient of the gap's potential (module docs).
    #[inline]
    pub fn head(&self, at: (usize, f64), p: usize) -> (f64, f64, f64) {
        match self.blend(at, p) {
            Blend::Kept(row, gap) => (gap, row.eta, row.trig.1),
            Blend::Between(a, b, t) => {
                let (gap, tangent) = self.hermite(a, b, t);
                let cos = 1.0 / (1.0 + tangent * tangent).sqrt();
                (gap, a.eta + t * (b.eta - a.eta), cos)
            }
        }
    }

    /// The saddle between patches `k` and `k + 1` at `at` from [`WheelRailTable::locate`]:
    /// (gap g_S [m], normalised as the gaps; η_w [m]), linearly interpolated; a gap of at least
    /// [`OPEN_FROM`] where either patch is beside the rail in either row.
    #[inline]
    pub fn saddle(&self, (i, t): (usize, f64), k: usize) -> (f64, f64) {
        let (a, b) = (self.saddles[i][k], self.saddles[i + 1][k]);
        if a.0 >= OPEN_FROM || b.0 >= OPEN_FROM {
            return (OPEN, a.1);
        }
        (a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1))
    }

    /// The cubic Hermite gap [m] and tan δ = −dh/dd [-] at fraction `t` between rows `a` and
    /// `b` (slopes −tan δ at the rows; Hermite basis h₀₀ = 2t³ − 3t² + 1, h₁₀ = t³ − 2t² + t,
    /// h₀₁ = 3t² − 2t³, h₁₁ = t³ − t²).
    #[inline]
    fn hermite(&self, a: &PatchRow, b: &PatchRow, t: f64) -> (f64, f64) {
        (self.hermite_gap(a, b, t), self.hermite_tangent(a, b, t))
    }

    /// The cubic Hermite gap [m] of [`WheelRailTable::hermite`].
    #[inline]
    fn hermite_gap(&self, a: &PatchRow, b: &PatchRow, t: f64) -> f64 {
        let t2 = t * t;
        let rise = b.gap - a.gap;
        let h10 = t * (1.0 - t) * (1.0 - t);
        let h11 = t2 * (t - 1.0);
        a.gap + t2 * (3.0 - 2.0 * t) * rise - self.step * (h10 * a.tangent + h11 * b.tangent)
    }

    /// tan δ = −dh/dd [-] of [`WheelRailTable::hermite`].
    #[inline]
    fn hermite_tangent(&self, a: &PatchRow, b: &PatchRow, t: f64) -> f64 {
        let t2 = t * t;
        let rise = b.gap - a.gap;
        -6.0 * t * (1.0 - t) * rise / self.step
            + (3.0 * t2 - 4.0 * t + 1.0) * a.tangent
            + (3.0 * t2 - 2.0 * t) * b.tangent
    }

    /// Patch `p`'s gap [m] and lateral offset η [m] at `at`: [`WheelRailTable::head`]'s first
    /// two fields alone (the same bits), what decides whether the patch touches.
    #[inline]
    pub fn gap_eta(&self, at: (usize, f64), p: usize) -> (f64, f64) {
        match self.blend(at, p) {
            Blend::Kept(row, gap) => (gap, row.eta),
            Blend::Between(a, b, t) => (self.hermite_gap(a, b, t), a.eta + t * (b.eta - a.eta)),
        }
    }

    /// A lower bound of patch `p`'s gap at `at` [m] from its two rows alone: the cubic Hermite
    /// gap lies above the smaller row gap less Δd·(4/27)·(|tan δ_i| + |tan δ_i+1|) (h₀₀ + h₀₁ = 1,
    /// both ≥ 0, and |h₁₀|, |h₁₁| ≤ 4/27 on [0, 1]); a patch whose bound leaves it open need not
    /// be interpolated.
    #[inline]
    pub fn gap_floor(&self, (i, _): (usize, f64), p: usize) -> f64 {
        let (a, b) = (&self.rows[i][p], &self.rows[i + 1][p]);
        a.gap.min(b.gap) - self.step * (4.0 / 27.0) * (a.tangent.abs() + b.tangent.abs())
    }

    /// The fields of patch `p` at `at` beyond [`WheelRailTable::head`]'s that a loaded patch
    /// needs: (sin δ [-], r [m], K [N/m^{3/2}], size [m^{-1/2}], (a, b) [m], Kalker's
    /// coefficients), computed as [`WheelRailTable::row`] computes them (sin δ from the
    /// Hermite gap's tan δ, as [`WheelRailTable::head`]'s cos δ; the rest linearly).
    #[inline]
    pub fn rest(&self, at: (usize, f64), p: usize) -> PatchRest {
        match self.blend(at, p) {
            Blend::Kept(row, _) => PatchRest {
                sin: row.trig.0,
                cos: row.trig.1,
                radius: row.radius,
                stiffness: row.stiffness,
                size: row.size,
                semi_axes: row.semi_axes,
                coefficients: row.coefficients,
            },
            Blend::Between(a, b, t) => {
                let lerp = |a: f64, b: f64| a + t * (b - a);
                let tangent = self.hermite_tangent(a, b, t);
                let cos = 1.0 / (1.0 + tangent * tangent).sqrt();
                PatchRest {
                    sin: tangent * cos,
                    cos,
                    radius: lerp(a.radius, b.radius),
                    stiffness: lerp(a.stiffness, b.stiffness),
                    size: lerp(a.size, b.size),
                    semi_axes: (
                        lerp(a.semi_axes.0, b.semi_axes.0),
                        lerp(a.semi_axes.1, b.semi_axes.1),
                    ),
                    coefficients: std::array::from_fn(|k| {
                        lerp(a.coefficients[k], b.coefficients[k])
                    }),
                }
            }
        }
    }

    /// Patch `p` at `at` from [`WheelRailTable::locate`], interpolated between its rows
    /// ([`WheelRailTable::head`], [`WheelRailTable::rest`] and the contact angle
    /// δ = atan(tan δ)).
    #[inline]
    pub fn row(&self, at: (usize, f64), p: usize) -> PatchRow {
        let (gap, eta, cos) = self.head(at, p);
        let rest = self.rest(at, p);
        let tangent = match self.blend(at, p) {
            Blend::Kept(row, _) => row.tangent,
            Blend::Between(a, b, t) => self.hermite(a, b, t).1,
        };
        let angle = match self.blend(at, p) {
            Blend::Kept(row, _) => row.angle,
            Blend::Between(..) => tangent.atan(),
        };
        PatchRow {
            gap,
            angle,
            trig: (rest.sin, cos),
            tangent,
            radius: rest.radius,
            eta,
            stiffness: rest.stiffness,
            size: rest.size,
            semi_axes: rest.semi_axes,
            coefficients: rest.coefficients,
        }
    }

    /// How patch `p` is taken between rows i and i + 1 at fraction t.
    #[inline]
    fn blend(&self, (i, t): (usize, f64), p: usize) -> Blend<'_> {
        let (a, b) = (&self.rows[i][p], &self.rows[i + 1][p]);
        // A patch that exists in one row only keeps that row's values across the interval,
        // its gap rising by OPENING towards the other row: it separates continuously
        // (a step to "open" would be a jump of the force that RK4 steps across).
        match (a.gap >= OPEN_FROM, b.gap >= OPEN_FROM) {
            // Open in both rows: only the gap matters (it keeps the patch unloaded).
            (true, true) => Blend::Kept(a, a.gap + t * (b.gap - a.gap)),
            (false, true) => Blend::Kept(a, a.gap + t * OPENING),
            (true, false) => Blend::Kept(b, b.gap + (1.0 - t) * OPENING),
            (false, false) => Blend::Between(a, b, t),
        }
    }
}

/// A patch between two rows of a [`WheelRailTable`]: one row's values with their own gap, or
/// both rows' values and the fraction between them.
enum Blend<'a> {
    Kept(&'a PatchRow, f64),
    Between(&'a PatchRow, &'a PatchRow, f64),
}

/// The rails' support under one wheel: a massless spring and damper to the ground, vertical and
/// lateral, in series with the contact.
///
/// Along a patch's normal (contact angle δ) the support acts as k_n = 1/(cos²δ/k_v + sin²δ/k_y),
/// c_n likewise; the normal force N solves K·x^{3/2} = k_n·(Δ − x) for the Hertz approach x of
/// the total approach Δ (Halley's method from a rough cube root), plus the
/// damping c_n·Δ̇, never below 0. The damper on Δ̇ is the limit of a rail damper in series with
/// a contact much stiffer than the support (dN/dx ≈ 2·10⁹ N/m against k_n ≈ 10⁸ N/m); the rail
/// has no mass and no state, and the creep forces do not move it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackSupport {
    /// Vertical stiffness k_v [N/m] and damping c_v [N·s/m].
    pub vertical: (f64, f64),
    /// Lateral stiffness k_y [N/m] and damping c_y [N·s/m].
    pub lateral: (f64, f64),
}

impl PatchRow {
    /// The patch with its axle `z` [m] above nominal on rigid rails: the normal force from the
    /// vertical overlap (module docs), and the semi-axes and creep coefficients scaled to it.
    #[inline]
    pub fn loaded(&self, z: f64) -> PatchAt {
        self.loaded_on(z, 0.0, None)
    }

    /// As [`PatchRow::loaded`] on rails with `support` ([`TrackSupport`]), the approach
    /// growing at `approach_rate` Δ̇ [m/s].
    #[inline]
    pub fn loaded_on(&self, z: f64, approach_rate: f64, support: Option<&TrackSupport>) -> PatchAt {
        self.loaded_with(-(z + self.gap), approach_rate, support)
    }

    /// As [`PatchRow::loaded_on`] for a vertical overlap `overlap` [m] (−(z + h_p), or its share
    /// of a joined region: [`shared_overlaps`]).
    #[inline]
    pub fn loaded_with(
        &self,
        overlap: f64,
        approach_rate: f64,
        support: Option<&TrackSupport>,
    ) -> PatchAt {
        let (sin, cos) = self.trig;
        let approach = overlap * cos;
        // The Hertz approach x and the normal force.
        let (x, normal) = if approach <= 0.0 {
            (0.0, 0.0)
        } else if let Some(t) = support {
            let (c2, s2) = (cos * cos, sin * sin);
            // k = 1/(cos²δ/k_v + sin²δ/k_y) = k_v·k_y/(cos²δ·k_y + sin²δ·k_v), c likewise.
            let ((kv, cv), (ky, cy)) = (t.vertical, t.lateral);
            // (A damper of zero in the series leaves none: 0, where the product form is 0/0.)
            let c = if cv * cy > 0.0 {
                cv * cy / (c2 * cy + s2 * cv)
            } else {
                0.0
            };
            // K·x^{3/2} + k·x = k·Δ in the units x = (k/K)²·Y², Δ = (k/K)²·D: Y³ + Y² = D,
            // by Halley's method from a rough cube root of D (a bit-level estimate, within
            // 4 %): cubic convergence, so a step below 1e-6·Y leaves an error near 1e-18·Y
            // (three steps from D = 1 to 10⁴, to the last bit).
            let compliance = c2 * ky + s2 * kv;
            let ratio = kv * ky / (compliance * self.stiffness);
            let inverse = compliance * self.stiffness / (kv * ky);
            let d = approach * (inverse * inverse);
            let unit = ratio * ratio;
            let mut y = rough_cbrt(d);
            for _ in 0..SERIES_ITERATIONS {
                let f = y * y * (y + 1.0) - d;
                let slope = y * (3.0 * y + 2.0);
                let step = 2.0 * f * slope / (2.0 * slope * slope - f * (6.0 * y + 2.0));
                y -= step;
                if step.abs() <= 1e-6 * y {
                    break;
                }
            }
            let x = unit * y * y;
            let elastic = self.stiffness * x * ratio * y;
            return self.at_load(
                (elastic + c * approach_rate).max(0.0),
                self.size * ratio * y,
            );
        } else {
            (approach, self.stiffness * approach * approach.sqrt())
        };
        let scale = if normal > 0.0 {
            self.size * x.sqrt()
        } else {
            0.0
        };
        self.at_load(normal, scale)
    }

    /// The patch carrying `normal` [N] with its size scaled by `scale` (a, b ∝ scale).
    #[inline]
    fn at_load(&self, normal: f64, scale: f64) -> PatchAt {
        let scale = if normal > 0.0 { scale } else { 0.0 };
        let s2 = scale * scale;
        PatchAt {
            normal,
            angle: self.angle,
            trig: self.trig,
            radius: self.radius,
            eta: self.eta,
            semi_axes: (self.semi_axes.0 * scale, self.semi_axes.1 * scale),
            coefficients: [
                self.coefficients[0] * s2,
                self.coefficients[1] * s2,
                self.coefficients[2] * s2 * scale,
                self.coefficients[3] * s2 * s2,
            ],
        }
    }
}

/// A cube root of d > 0 within about 4 % (Kahan's bit-level estimate: a third of the exponent
/// and mantissa bits), as the start of an iteration.
#[inline]
pub(crate) fn rough_cbrt(d: f64) -> f64 {
    const MAGIC: u64 = 0x2A9F_7893_782D_A1CE;
    f64::from_bits(d.to_bits() / 3 + MAGIC)
}

/// The depth [m] added to both valleys in the share θ = (D_k + ε)/(D_k + D_k+1 + 2ε) of a
/// joined region, ε = 1 µm: without it θ has no limit where both valleys vanish (0/0); with it
/// a zone whose minimum lies on its edge keeps ε/(D + 2ε) of the excess (1 % beside a
/// neighbour's valley 0.1 mm deep).
pub const SHARE_FLOOR: f64 = 1.0e-6;

/// The patches' vertical overlaps [m] with neighbouring regions joined (module docs): `overlap`
/// u_p = −(z_p + h_p) per patch, `gap` h_p per patch, and per pair of neighbours k, k + 1 the
/// saddle's gap g_S and overlap e = −(z_S + g_S) [m]; the excess e > 0 is shared in proportion
/// to the valleys' depths D_p = max(0, g_S − h_p), each regularised by [`SHARE_FLOOR`].
#[inline]
#[must_use]
pub fn shared_overlaps(
    overlap: [f64; PATCHES],
    gap: [f64; PATCHES],
    saddles: [(f64, f64); PATCHES - 1],
) -> [f64; PATCHES] {
    let mut out = overlap;
    for (k, &(saddle, excess)) in saddles.iter().enumerate() {
        if excess > 0.0 && saddle < OPEN_FROM {
            let (da, db) = ((saddle - gap[k]).max(0.0), (saddle - gap[k + 1]).max(0.0));
            // Regularised by SHARE_FLOOR so that θ is continuous where both valleys vanish.
            let theta = (da + SHARE_FLOOR) / (da + db + 2.0 * SHARE_FLOOR);
            out[k] -= (1.0 - theta) * excess;
            out[k + 1] -= theta * excess;
        }
    }
    out
}

/// The smallest gap ζ_w(η − d) − z_r(η) over the wheel points of a zone, and the wheel point
/// (η_w) where it is; `None` when the zone does not overlap the rail.
fn smallest_gap(
    wheel: &Placed,
    rail: &Placed,
    d: f64,
    in_zone: impl Fn(f64) -> bool,
) -> Option<(f64, f64)> {
    let mut best: Option<(f64, f64)> = None;
    let mut consider = |gap: f64, eta_w: f64| {
        if best.is_none_or(|(g, _)| gap < g) {
            best = Some((gap, eta_w));
        }
    };
    let mut segment = 0;
    for (&eta_w, &zw) in wheel.eta.iter().zip(&wheel.z) {
        if in_zone(eta_w)
            && let Some(zr) = rail.height_walk(eta_w + d, &mut segment)
        {
            consider(zw - zr, eta_w);
        }
    }
    let mut segment = 0;
    for (&eta_r, &zr) in rail.eta.iter().zip(&rail.z) {
        let eta_w = eta_r - d;
        if in_zone(eta_w)
            && let Some(zw) = wheel.height_walk(eta_w, &mut segment)
        {
            consider(zw - zr, eta_w);
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use raildyn_contact::material::{ElasticMaterial, combined};
    use raildyn_contact::profile::{Inclination, RailHead, rail_head, s1002_wheel};

    fn table() -> WheelRailTable {
        let wheel = s1002_wheel().unwrap();
        let rail = rail_head(RailHead::R60E1, Inclination::OneIn(40.0)).unwrap();
        let steel = ElasticMaterial::new(2.0 * 82.0e9 * 1.28, 0.28).unwrap();
        let pair = combined(&steel, &steel).unwrap();
        WheelRailTable::new(&TableSpec {
            wheel: &wheel,
            rail: &rail,
            gauge: 1.435,
            flange_back: 1.360,
            radius: 0.46,
            material: &pair,
            range: (-0.02, 0.03),
            step: 1e-4,
        })
        .unwrap()
    }

    /// The centred wheel touches on the tread at the nominal radius, with a small contact angle,
    /// and its flange zones are open; pushed outwards by 10 mm (beyond the flangeway), the
    /// flank's zone touches first at a steep angle (S1002's flank is 70°).
    #[test]
    fn tread_in_the_middle_flange_at_the_side() {
        let t = table();
        let centre = t.rows_at(0.0).unwrap();
        assert!(centre[0].gap.abs() < 1e-12);
        assert!(
            (centre[0].radius - 0.46).abs() < 2e-3,
            "{}",
            centre[0].radius
        );
        assert!(centre[0].angle.abs() < 0.06);
        // S1002 on 60E1 1:40 at 1 435/1 360 mm: the single contact's two largest jumps lie on
        // either side of the taping line (11 mm at η_w 727 mm, 10 mm at 747 mm), so the middle
        // zone is the tread's inner part, which touches within 0.01 mm of the tread when centred
        // (the 10 mm jump lies near d = 0); the flange's zone is open.
        assert!(
            centre[1].gap >= 0.0 && centre[1].gap < 1e-5 && centre[2].gap > 3e-4,
            "zone gaps {:?}",
            centre.map(|p| p.gap)
        );
        let out = t.rows_at(0.010).unwrap();
        let flank = out[PATCHES - 1];
        assert!(flank.gap < out[0].gap, "{out:?}");
        assert!(
            flank.angle.to_degrees() > 55.0,
            "{}",
            flank.angle.to_degrees()
        );
        assert!(t.rows_at(0.031).is_none() && t.rows_at(-0.021).is_none());
    }

    /// Joined regions: a zone whose minimum lies on its edge (its valley 0 deep below the
    /// split) gives its whole overlap to its neighbour; equal valleys share the excess half and
    /// half; regions apart keep their overlaps; the shares are continuous as the saddle's
    /// overlap crosses 0. And on the table: the centred S1002 wheel on 60E1 1:40, whose tread's
    /// two zones both touch (within 0.01 mm), loads the inner zone with a small share only.
    #[test]
    fn joined_regions_are_shared() {
        let open = (OPEN, 0.0);
        // Zone 1's minimum on its edge: h₁ = g_S.
        let u = shared_overlaps(
            [1e-4, 4e-5, -1e-3, -1e-3],
            [-1e-4, -4e-5, 0.0, 0.0],
            [(-4e-5, 4e-5), open, open],
        );
        // θ = (6e-5 + ε)/(6e-5 + 2ε): zone 1 keeps ε/(6e-5 + 2ε) of the excess 4e-5.
        let keep = 4e-5 * SHARE_FLOOR / (6e-5 + 2.0 * SHARE_FLOOR);
        assert!(
            (u[0] - (1e-4 - keep)).abs() < 1e-15 && (u[1] - keep).abs() < 1e-15,
            "{u:?}"
        );
        // Equal valleys 2e-5 deep, the saddle overlapped by 3e-5.
        let u = shared_overlaps(
            [5e-5, 5e-5, 0.0, 0.0],
            [-5e-5, -5e-5, 0.0, 0.0],
            [(-3e-5, 3e-5), open, open],
        );
        assert!(
            (u[0] - 3.5e-5).abs() < 1e-18 && (u[1] - 3.5e-5).abs() < 1e-18,
            "{u:?}"
        );
        // Apart: the saddle open.
        let apart = [5e-5, 1e-5, 0.0, 0.0];
        let kept = shared_overlaps(apart, [-5e-5, -1e-5, 0.0, 0.0], [(2e-5, -2e-5), open, open]);
        assert_eq!(kept.map(f64::to_bits), apart.map(f64::to_bits));
        let near = shared_overlaps(apart, [-5e-5, -1e-5, 0.0, 0.0], [(2e-5, 1e-12), open, open]);
        assert!((near[0] - apart[0]).abs() < 1e-11 && (near[1] - apart[1]).abs() < 1e-11);
        // The centred wheel: both tread zones overlap under its load, the inner one takes a
        // small share of the joined region.
        let t = table();
        let at = t.locate(0.0).unwrap();
        let rows = t.rows_at(0.0).unwrap();
        let z = -8e-5; // the axle lowered by a loaded tread's overlap
        let overlap = rows.map(|r| -(z + r.gap));
        let saddles: [(f64, f64); PATCHES - 1] = std::array::from_fn(|k| {
            let (g, _) = t.saddle(at, k);
            (g, -(z + g))
        });
        let u = shared_overlaps(overlap, rows.map(|r| r.gap), saddles);
        assert!(overlap[1] > 7e-5, "{overlap:?}");
        assert!(
            u[1] < 0.2 * u[0] && u[0] > 7e-5,
            "shared {u:?} of {overlap:?}"
        );
    }

    /// The rough cube root is within 4 % over the range of the series solve (D from 1e-9 to
    /// 1e12), and the series solve gives K·x^{3/2} = k·(Δ − x) to 1e-10 of the load.
    #[test]
    fn series_contact_and_support() {
        let mut d = 1e-9;
        while d < 1e12 {
            let r = rough_cbrt(d) / d.cbrt();
            assert!((r - 1.0).abs() < 0.04, "{d}: {r}");
            d *= 1.37;
        }
        let t = table();
        let row = t.rows_at(0.0).unwrap()[0];
        let support = TrackSupport {
            vertical: (1e8, 0.0),
            lateral: (5e7, 0.0),
        };
        let (sin, cos) = row.trig;
        let k = 1.0 / (cos * cos / 1e8 + sin * sin / 5e7);
        for z in [-1e-5, -1e-4, -5e-4, -2e-3] {
            let at = row.loaded_on(z, 0.0, Some(&support));
            let total = -z * cos;
            // The support's share: u = N/k; Hertz: N = K·(Δ − u)^{3/2}.
            let u = at.normal / k;
            let hertz = row.stiffness * (total - u).powf(1.5);
            assert!(
                (hertz / at.normal - 1.0).abs() < 1e-10,
                "{z}: {hertz} vs {}",
                at.normal
            );
        }
    }

    /// Hertz: the load at an overlap follows N ∝ δ^{3/2}, and the reference load's overlap
    /// gives the reference load.
    #[test]
    fn hertz_load_of_an_overlap() {
        let t = table();
        let row = t.rows_at(0.0).unwrap()[0];
        let reference = (REFERENCE_LOAD / row.stiffness).powf(2.0 / 3.0) / row.angle.cos();
        let at = row.loaded(-reference);
        assert!((at.normal / REFERENCE_LOAD - 1.0).abs() < 1e-12);
        assert!((at.coefficients[0] / row.coefficients[0] - 1.0).abs() < 1e-12);
        let double = row.loaded(-reference * 2f64.powf(2.0 / 3.0));
        assert!((double.normal / (2.0 * REFERENCE_LOAD) - 1.0).abs() < 1e-12);
        assert!(row.loaded(1e-6).normal <= 0.0);
    }

    /// `head` gives the bits of `row`'s gap, η and cos δ, and `rows_at` is `row` patch by
    /// patch, at every 37th µm across the table (rows where a patch opens or closes included),
    /// at its ends, and `locate` refuses what lies outside.
    #[test]
    fn head_and_row_agree() {
        let t = table();
        let (from, to) = t.range();
        let mut d = from;
        let mut opened = 0;
        while d < to {
            let at = t.locate(d).unwrap();
            let rows = t.rows_at(d).unwrap();
            for (p, full) in rows.iter().enumerate() {
                let row = t.row(at, p);
                let (gap, eta, cos) = t.head(at, p);
                assert_eq!(
                    [gap, eta, cos].map(f64::to_bits),
                    [row.gap, row.eta, row.trig.1].map(f64::to_bits),
                    "d = {d}, patch {p}"
                );
                assert_eq!(row.gap.to_bits(), full.gap.to_bits());
                assert_eq!(
                    row.coefficients.map(f64::to_bits),
                    full.coefficients.map(f64::to_bits)
                );
                if row.gap >= OPEN_FROM {
                    opened += 1;
                }
            }
            d += 37e-6;
        }
        assert!(opened > 0, "some patch is open somewhere");
        assert!(t.locate(to + 1e-6).is_none() && t.locate(from - 1e-6).is_none());
        assert!(t.locate(f64::NAN).is_none());
    }
}
