//! The wheel–rail contact four patches at a time.
//!
//! [`Model::contact_forces`] evaluates every wheelset's contact in three passes:
//! 1. wheelset by wheelset, left wheel then right (scalars): the rails under the wheelset (from
//!    the frames' pass, [`Model::element_forces`]), the wheel's displacement
//!    d = s·(y + r₀·φ − y_rail) against its rail, each patch's gap, η and cos δ at d
//!    ([`WheelRailTable::head`]), its vertical overlap u = −(z + h_p), the overlaps of regions
//!    joined across a split shared ([`shared_overlaps`], with the saddles of
//!    [`WheelRailTable::saddle`]) and the approach Δ = u·cos δ; the patches that touch (Δ > 0,
//!    or NaN, which then propagates) are queued with what their force needs (the rest of the
//!    table's row, [`WheelRailTable::row`]: the fields of [`WheelRailTable::rows_at`]);
//! 2. the queued patches four at a time ([`Quad`]: 256-bit vectors where the machine has AVX2 and `RAILDYN_SIMD` allows it (`raildyn-simd`),
//!    four scalars otherwise): the normal force and the patch at that load
//!    ([`PatchRow::loaded_with`]: Halley's iteration with a lane's steps stopped once it has
//!    converged), the creepages, the creep law (Kalker and Shen–Hedrick–Elkins in the lanes,
//!    Polach lane by lane through [`CreepModel::forces`]), and the force on the wheel with its
//!    moment about the wheelset's centre;
//! 3. wheelset by wheelset again (scalars): the patches' sums in the order of pass 1, the wheel
//!    forces Y and Q, the spin torque, the braking torque and the gyroscopic couples.
//!
//! Each lane performs the IEEE-754 operations of the scalar formulas in their order, never a
//! fused multiply–add, so the result has the bits of the patch-by-patch evaluation (a test
//! compares them, and the vectors with the scalars).
//!
//! [`WheelRailTable::rows_at`]: crate::wheel_rail::WheelRailTable::rows_at
//! [`WheelRailTable::head`]: crate::wheel_rail::WheelRailTable::head
//! [`WheelRailTable::saddle`]: crate::wheel_rail::WheelRailTable::saddle
//! [`WheelRailTable::row`]: crate::wheel_rail::WheelRailTable::row
//! [`PatchRow::loaded_with`]: crate::wheel_rail::PatchRow::loaded_with
//! [`CreepModel::forces`]: crate::creep::CreepModel::forces

use super::lanes::{LANES, Lanes, Portable, Quad};
use super::{DOF, Model, TrackInput, WheelForces, Workspace};
use crate::error::{Result, SimulationError};
use crate::wheel_rail::{PATCHES, PatchAt, SERIES_ITERATIONS, rough_cbrt, shared_overlaps};

/// A patch's approach rate [m/s] scaled as its overlap where a joined region is shared: `rate`
/// times `shared`/`overlap` when the share is smaller (module docs of `wheel_rail`).
#[inline]
pub(super) fn share_rate(rate: f64, shared: f64, overlap: f64) -> f64 {
    if shared < overlap {
        rate * (shared / overlap)
    } else {
        rate
    }
}
use raildyn_contact::creep::CreepLaw;

/// Where a patch's inputs are in a [`Queued`] group.
mod input {
    /// Approach Δ [m].
    pub(super) const APPROACH: usize = 0;
    /// Approach rate Δ̇ [m/s].
    pub(super) const RATE: usize = 1;
    /// Wheel velocity relative to the rail at the patch across the track and up [m/s].
    pub(super) const LATERAL: usize = 2;
    pub(super) const VERTICAL: usize = 3;
    /// +1 left, −1 right.
    pub(super) const SIDE: usize = 4;
    /// sin δ, cos δ [-].
    pub(super) const SIN: usize = 5;
    pub(super) const COS: usize = 6;
    /// Rolling radius [m], contact position η_c [m].
    pub(super) const RADIUS: usize = 7;
    pub(super) const ETA: usize = 8;
    /// The row's Hertz constant, size factor, semi-axes and creep coefficients (units as
    /// [`crate::wheel_rail::PatchRow`]).
    pub(super) const STIFFNESS: usize = 9;
    pub(super) const SIZE: usize = 10;
    pub(super) const SEMI_AXES: usize = 11;
    pub(super) const COEFFICIENTS: usize = 13;
    /// The wheelset's yaw rate with the frame's (ψ̇ + V·κ) [rad/s], its ẋ [m/s] and spin rate
    /// [rad/s].
    pub(super) const YAW_RATE: usize = 17;
    pub(super) const DX: usize = 18;
    pub(super) const SPIN_RATE: usize = 19;
    pub(super) const COUNT: usize = 20;
}

/// Where a patch's results are in a [`Done`] group.
mod output {
    /// Normal force N [N].
    pub(super) const NORMAL: usize = 0;
    /// Force on the wheel (x, y, z) [N] and its moment about the centre [N·m].
    pub(super) const FORCE: usize = 1;
    pub(super) const MOMENT: usize = 4;
    pub(super) const COUNT: usize = 7;
}

/// Four queued patches' inputs, by field ([`input`]) and lane.
pub(super) type Queued = [Lanes; input::COUNT];

/// Four patches' results, by field ([`output`]) and lane.
pub(super) type Done = [Lanes; output::COUNT];

/// A patch that was not queued (open).
pub(super) const OPEN: usize = usize::MAX;

/// The contact buffers of a [`Workspace`].
#[derive(Debug, Clone, Default)]
pub(super) struct ContactBuffers {
    /// Queued patches, four per group.
    queued: Vec<Queued>,
    done: Vec<Done>,
    /// Per wheelset, wheel (left, right) and patch: the queue position, or [`OPEN`].
    slots: Vec<[[usize; PATCHES]; 2]>,
}

impl ContactBuffers {
    /// Buffers for `wheelsets` wheelsets.
    pub(super) fn new(wheelsets: usize) -> Self {
        let groups = (2 * PATCHES * wheelsets).div_ceil(LANES);
        Self {
            queued: vec![[[0.0; LANES]; input::COUNT]; groups],
            done: vec![[[0.0; LANES]; output::COUNT]; groups],
            slots: vec![[[OPEN; PATCHES]; 2]; wheelsets],
        }
    }
}

/// Pass 2 on AVX2 (as the force elements' entry in [`super::lanes`]: a closure would lose
/// the target features).
#[cfg(target_arch = "x86_64")]
struct Avx2<'a> {
    model: &'a Model,
    v3: pulp::x86::V3,
    groups: usize,
    statics: bool,
    speed: f64,
    buffers: &'a mut ContactBuffers,
}

#[cfg(target_arch = "x86_64")]
impl pulp::NullaryFnOnce for Avx2<'_> {
    type Output = ();
    #[inline(always)]
    fn call(self) {
        let ContactBuffers { queued, done, .. } = self.buffers;
        self.model.patches(
            self.v3,
            &queued[..self.groups],
            &mut done[..self.groups],
            self.statics,
            self.speed,
        );
    }
}

impl Model {
    /// Adds every wheelset's contact forces to `ws.forces` and records its wheel forces in
    /// `ws.wheels` (module docs), at distance `s` [m], displacements `pos` and rates `vel`;
    /// `statics` leaves out creep. After [`Model::element_forces`] at the same `s`, whose
    /// frames and rails it reads.
    ///
    /// # Errors
    /// [`SimulationError::Diverged`] for a wheel beyond its contact table (the first in
    /// wheelset order, left before right).
    pub(super) fn contact_forces(
        &self,
        track: &TrackInput<'_>,
        s: f64,
        pos: &[f64],
        vel: &[f64],
        statics: bool,
        ws: &mut Workspace,
    ) -> Result<()> {
        let queued = self.queue_patches(track, s, pos, vel, ws)?;
        let groups = queued.div_ceil(LANES);
        // The last group's unused lanes repeat its first patch (results unread).
        let used = queued % LANES;
        if used != 0 {
            for field in &mut ws.contact.queued[groups - 1] {
                let first = field[0];
                *field = std::array::from_fn(|l| if l < used { field[l] } else { first });
            }
        }
        let speed = track.speed;
        #[cfg(target_arch = "x86_64")]
        if let Some(v3) = raildyn_simd::v3() {
            v3.vectorize(Avx2 {
                model: self,
                v3,
                groups,
                statics,
                speed,
                buffers: &mut ws.contact,
            });
            self.add_patches(vel, statics, speed, ws);
            return Ok(());
        }
        let ContactBuffers { queued, done, .. } = &mut ws.contact;
        self.patches(
            Portable,
            &queued[..groups],
            &mut done[..groups],
            statics,
            speed,
        );
        self.add_patches(vel, statics, speed, ws);
        Ok(())
    }

    /// Pass 1 (module docs): the number of patches queued.
    fn queue_patches(
        &self,
        track: &TrackInput<'_>,
        s: f64,
        pos: &[f64],
        vel: &[f64],
        ws: &mut Workspace,
    ) -> Result<usize> {
        let v = track.speed;
        let r0 = self.contact.radius;
        let mut n = 0;
        for (w, &b) in self.wheelsets.iter().enumerate() {
            let body = &self.bodies[b];
            let q = &pos[DOF * b..DOF * (b + 1)];
            let dq = &vel[DOF * b..DOF * (b + 1)];
            let rails = ws.rails[w];
            let yaw_rate = dq[5] + v * ws.frames[b].curvature;
            for (wheel, side, table) in [
                (0, 1.0_f64, &self.contact.left),
                (1, -1.0_f64, &self.contact.right),
            ] {
                let (iz, iy) = if side > 0.0 { (1, 3) } else { (0, 2) };
                let (z_rail, y_rail) = (rails.position[iz], rails.position[iy]);
                let (dz_rail, dy_rail) = (v * rails.slope[iz], v * rails.slope[iy]);
                let d = side * (q[1] + r0 * q[3] - y_rail);
                let at = table.locate(d).ok_or_else(|| SimulationError::Diverged {
                    time: f64::NAN,
                    distance: s,
                    body: format!(
                        "{} {} wheel",
                        body.name,
                        if side > 0.0 { "left" } else { "right" }
                    ),
                    what: format!(
                        "wheel {} mm outwards of its rail, beyond the contact table",
                        d * 1e3
                    ),
                })?;
                // The fields that decide whether a patch is loaded first (the others only for
                // a loaded one): the overlaps, joined regions shared (`shared_overlaps`).
                // A patch whose gap's lower bound leaves it open (above the highest place the
                // wheel reaches, |roll| at the flange's η bounded by 2 m) is not interpolated
                // unless a saddle beside it can overlap (its gap below that place): its overlap
                // is then taken from the bound, ≤ 0, and no region joins it — the result of
                // the full evaluation, bit for bit.
                let reach = -(q[2] - z_rail) + 2.0 * q[3].abs();
                let saddle_at: [(f64, f64); PATCHES - 1] =
                    std::array::from_fn(|k| table.saddle(at, k));
                let near = |k: usize| saddle_at[k].0 < reach;
                let heads: [(f64, f64); PATCHES] = std::array::from_fn(|p| {
                    let floor = table.gap_floor(at, p);
                    let joined = (p > 0 && near(p - 1)) || (p + 1 < PATCHES && near(p));
                    if floor > reach && !joined {
                        (floor, f64::NAN)
                    } else {
                        table.gap_eta(at, p)
                    }
                });
                let overlap: [f64; PATCHES] = std::array::from_fn(|p| {
                    let (gap, eta) = heads[p];
                    if eta.is_nan() {
                        -(gap - reach)
                    } else {
                        -((q[2] + side * q[3] * eta - z_rail) + gap)
                    }
                });
                let saddles: [(f64, f64); PATCHES - 1] = std::array::from_fn(|k| {
                    let (gap, eta) = saddle_at[k];
                    if near(k) {
                        (gap, -((q[2] + side * q[3] * eta - z_rail) + gap))
                    } else {
                        (gap, f64::NEG_INFINITY)
                    }
                });
                let shared = shared_overlaps(overlap, heads.map(|h| h.0), saddles);
                for p in 0..PATCHES {
                    // `PatchRow::loaded_with`: no force unless Δ = u·cos δ > 0, i.e. u > 0
                    // (cos δ > 0; a NaN goes on).
                    if shared[p] <= 0.0 {
                        ws.contact.slots[w][wheel][p] = OPEN;
                        continue;
                    }
                    let eta = heads[p].1;
                    let row = table.rest(at, p);
                    let cos = row.cos;
                    let approach = shared[p] * cos;
                    let sin = row.sin;
                    // The wheel's velocity relative to the rail at the patch, across (y) and
                    // up (z); the approach rate along the normal n = (0, −s·sin δ, cos δ): −v·n,
                    // with the lateral rate of d = s·(y + r₀·φ − y_rail) (ẏ + r₀·φ̇ − ẏ_rail),
                    // scaled as the overlap where a joined region is shared.
                    let lateral = dq[1] + dq[3] * row.radius - dy_rail - v * q[5];
                    let vertical = dq[2] + side * dq[3] * eta - dz_rail;
                    let rate = side * sin * (dq[1] + r0 * dq[3] - dy_rail) - cos * vertical;
                    let approach_rate = share_rate(rate, shared[p], overlap[p]);
                    let values = [
                        approach,
                        approach_rate,
                        lateral,
                        vertical,
                        side,
                        sin,
                        cos,
                        row.radius,
                        eta,
                        row.stiffness,
                        row.size,
                        row.semi_axes.0,
                        row.semi_axes.1,
                        row.coefficients[0],
                        row.coefficients[1],
                        row.coefficients[2],
                        row.coefficients[3],
                        yaw_rate,
                        dq[0],
                        dq[4],
                    ];
                    let (group, lane) = (n / LANES, n % LANES);
                    let fields = &mut ws.contact.queued[group];
                    for (field, value) in fields.iter_mut().zip(values) {
                        field[lane] = value;
                    }
                    ws.contact.slots[w][wheel][p] = n;
                    n += 1;
                }
            }
        }
        Ok(n)
    }

    /// Pass 2 (module docs): each group's normal forces, forces and moments.
    #[inline(always)]
    fn patches<Q: Quad>(&self, q: Q, queued: &[Queued], done: &mut [Done], statics: bool, v: f64) {
        use input as i;
        let zero = q.splat(0.0);
        let r0 = self.contact.radius;
        let creep = !statics && v > 0.0;
        for (fields, out) in queued.iter().zip(done.iter_mut()) {
            let get = |k: usize| q.load(fields[k]);
            let (side, sin, cos) = (get(i::SIDE), get(i::SIN), get(i::COS));
            let (radius, eta) = (get(i::RADIUS), get(i::ETA));
            let (normal, scale) = self.normal_force(q, fields);
            // `PatchRow::at_load`.
            let scale = q.select(q.lt(zero, normal), scale, zero);
            let s2 = q.mul(scale, scale);
            let c = |k: usize| get(i::COEFFICIENTS + k);
            let coefficients = [
                q.mul(c(0), s2),
                q.mul(c(1), s2),
                q.mul(q.mul(c(2), s2), scale),
                q.mul(q.mul(c(3), s2), s2),
            ];
            let semi_axes = [
                q.mul(get(i::SEMI_AXES), scale),
                q.mul(get(i::SEMI_AXES + 1), scale),
            ];
            let (tx, ty, mz) = if creep {
                let speed = q.splat(v);
                let yaw_rate = get(i::YAW_RATE);
                let xi_x = q.add(
                    q.sub(
                        q.sub(
                            q.sub(q.splat(1.0), q.div(radius, q.splat(r0))),
                            q.div(q.mul(radius, get(i::SPIN_RATE)), speed),
                        ),
                        q.div(q.mul(q.mul(side, eta), yaw_rate), speed),
                    ),
                    q.div(get(i::DX), speed),
                );
                let xi_y = q.div(
                    q.add(
                        q.mul(get(i::LATERAL), cos),
                        q.mul(q.mul(get(i::VERTICAL), side), sin),
                    ),
                    speed,
                );
                let spin = q.add(
                    q.div(q.mul(q.neg(side), sin), q.splat(r0)),
                    q.div(q.mul(yaw_rate, cos), speed),
                );
                self.creep_forces(
                    q,
                    normal,
                    coefficients,
                    semi_axes,
                    [xi_x, xi_y, spin],
                    v,
                    fields,
                )
            } else {
                (zero, zero, zero)
            };
            // Force on the wheel: T_x e_x + T_y t + N n, n = (0, −s·sin δ, cos δ),
            // t = (0, cos δ, s·sin δ); at r_c = (0, s·η_c, −r).
            let f = [
                tx,
                q.sub(q.mul(ty, cos), q.mul(q.mul(normal, side), sin)),
                q.add(q.mul(normal, cos), q.mul(q.mul(ty, side), sin)),
            ];
            let rc = [zero, q.mul(side, eta), q.neg(radius)];
            let moment = [
                q.add(
                    q.sub(q.mul(rc[1], f[2]), q.mul(rc[2], f[1])),
                    q.mul(zero, mz),
                ),
                q.add(
                    q.sub(q.mul(rc[2], f[0]), q.mul(rc[0], f[2])),
                    q.mul(q.mul(q.neg(side), sin), mz),
                ),
                q.add(
                    q.sub(q.mul(rc[0], f[1]), q.mul(rc[1], f[0])),
                    q.mul(cos, mz),
                ),
            ];
            out[output::NORMAL] = q.store(normal);
            for a in 0..3 {
                out[output::FORCE + a] = q.store(f[a]);
                out[output::MOMENT + a] = q.store(moment[a]);
            }
        }
    }

    /// [`crate::wheel_rail::PatchRow::loaded_on`] in the lanes: the normal force N [N] and the
    /// size factor of the patch (a, b ∝ it; before the lifted patch's zero).
    #[inline(always)]
    fn normal_force<Q: Quad>(&self, q: Q, fields: &Queued) -> (Q::V, Q::V) {
        use input as i;
        let get = |k: usize| q.load(fields[k]);
        let zero = q.splat(0.0);
        let (approach, stiffness, size) = (get(i::APPROACH), get(i::STIFFNESS), get(i::SIZE));
        let Some(t) = self.contact.support.as_ref() else {
            let normal = q.mul(q.mul(stiffness, approach), q.sqrt(approach));
            let scale = q.select(q.lt(zero, normal), q.mul(size, q.sqrt(approach)), zero);
            return (normal, scale);
        };
        let (sin, cos) = (get(i::SIN), get(i::COS));
        let (c2, s2) = (q.mul(cos, cos), q.mul(sin, sin));
        let ((kv, cv), (ky, cy)) = (t.vertical, t.lateral);
        let c = if cv * cy > 0.0 {
            q.div(
                q.splat(cv * cy),
                q.add(q.mul(c2, q.splat(cy)), q.mul(s2, q.splat(cv))),
            )
        } else {
            zero
        };
        let compliance = q.add(q.mul(c2, q.splat(ky)), q.mul(s2, q.splat(kv)));
        let series = q.mul(compliance, stiffness);
        let ratio = q.div(q.splat(kv * ky), series);
        let inverse = q.div(series, q.splat(kv * ky));
        let d = q.mul(approach, q.mul(inverse, inverse));
        let unit = q.mul(ratio, ratio);
        // Halley's method on Y³ + Y² = D lane by lane, each lane's steps stopped once its step
        // is below 1e-6·Y.
        let start = q.store(d).map(rough_cbrt);
        let mut y = q.load(start);
        let (one, two) = (q.splat(1.0), q.splat(2.0));
        let (three, six) = (q.splat(3.0), q.splat(6.0));
        let tolerance = q.splat(1e-6);
        let mut going = q.le(zero, one);
        for _ in 0..SERIES_ITERATIONS {
            let f = q.sub(q.mul(q.mul(y, y), q.add(y, one)), d);
            let slope = q.mul(y, q.add(q.mul(three, y), two));
            let step = q.div(
                q.mul(q.mul(two, f), slope),
                q.sub(
                    q.mul(q.mul(two, slope), slope),
                    q.mul(f, q.add(q.mul(six, y), two)),
                ),
            );
            let moved = q.sub(y, step);
            y = q.select(going, moved, y);
            going = q.and(going, q.not(q.le(q.abs(step), q.mul(tolerance, moved))));
            if !q.any(going) {
                break;
            }
        }
        let x = q.mul(q.mul(unit, y), y);
        let elastic = q.mul(q.mul(q.mul(stiffness, x), ratio), y);
        let total = q.add(elastic, q.mul(c, get(i::RATE)));
        // f64::max(x, 0): x where x > 0, else 0 (NaN included).
        let normal = q.select(q.lt(zero, total), total, zero);
        (normal, q.mul(q.mul(size, ratio), y))
    }

    /// [`crate::creep::CreepModel::forces`] in the lanes: (T_x, T_y, M_z) on the wheel, zero
    /// where the patch is refused (a non-finite load or coefficient) or μN = 0; unread where
    /// N ≤ 0.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn creep_forces<Q: Quad>(
        &self,
        q: Q,
        normal: Q::V,
        [f11, f22, f23, f33]: [Q::V; 4],
        semi_axes: [Q::V; 2],
        [xi_x, xi_y, spin]: [Q::V; 3],
        v: f64,
        fields: &Queued,
    ) -> (Q::V, Q::V, Q::V) {
        let zero = q.splat(0.0);
        let mu = self.contact.creep.friction;
        let law = self.contact.creep.law;
        if !(mu.is_finite() && mu >= 0.0) {
            return (zero, zero, zero); // `Patch::new` refuses every patch
        }
        if let CreepLaw::Polach(_) = law {
            // Lane by lane through the scalar law.
            let (normal, xi_x, xi_y, spin) =
                (q.store(normal), q.store(xi_x), q.store(xi_y), q.store(spin));
            let (a, b) = (q.store(semi_axes[0]), q.store(semi_axes[1]));
            let k = [q.store(f11), q.store(f22), q.store(f23), q.store(f33)];
            let (sin, cos) = (fields[input::SIN], fields[input::COS]);
            let mut out = [[0.0; LANES]; 3];
            for l in 0..LANES {
                let at = PatchAt {
                    normal: normal[l],
                    angle: f64::NAN, // unread by the creep law
                    trig: (sin[l], cos[l]),
                    radius: fields[input::RADIUS][l],
                    eta: fields[input::ETA][l],
                    semi_axes: (a[l], b[l]),
                    coefficients: [k[0][l], k[1][l], k[2][l], k[3][l]],
                };
                let (tx, ty, mz) = self.contact.creep.forces(&at, xi_x[l], xi_y[l], spin[l], v);
                (out[0][l], out[1][l], out[2][l]) = (tx, ty, mz);
            }
            return (q.load(out[0]), q.load(out[1]), q.load(out[2]));
        }
        // `Patch::new`: N finite, f₁₁, f₂₂, f₃₃, a, b finite and > 0, f₂₃ finite and ≥ 0.
        let infinity = q.splat(f64::INFINITY);
        let finite = |x: Q::V| q.lt(q.abs(x), infinity);
        let positive = |x: Q::V| q.and(finite(x), q.lt(zero, x));
        let valid = q.and(
            q.and(
                q.and(finite(normal), positive(f11)),
                q.and(positive(f22), positive(f33)),
            ),
            q.and(
                q.and(positive(semi_axes[0]), positive(semi_axes[1])),
                q.and(finite(f23), q.le(zero, f23)),
            ),
        );
        // Kalker's linear law.
        let tx = q.mul(q.neg(f11), xi_x);
        let ty = q.sub(q.mul(q.neg(f22), xi_y), q.mul(f23, spin));
        let mz = q.sub(q.mul(f23, xi_y), q.mul(f33, spin));
        let (tx, ty, mz, valid) = match law {
            CreepLaw::ShenHedrickElkins => {
                let limit = q.mul(q.splat(mu), normal);
                let resultant = q.sqrt(q.add(q.mul(tx, tx), q.mul(ty, ty)));
                let u = q.div(resultant, limit);
                // T_sat/τ = 1 − u/3 + u²/27 (u < 3), 1/u (u ≥ 3).
                let one = q.splat(1.0);
                let ratio = q.select(
                    q.lt(u, q.splat(3.0)),
                    q.sub(
                        one,
                        q.mul(u, q.sub(q.splat(1.0 / 3.0), q.div(u, q.splat(27.0)))),
                    ),
                    q.div(one, u),
                );
                let valid = q.and(valid, q.not(q.eq(limit, zero)));
                (q.mul(ratio, tx), q.mul(ratio, ty), q.mul(ratio, mz), valid)
            }
            _ => (tx, ty, mz, valid),
        };
        (
            q.select(valid, tx, zero),
            q.select(valid, ty, zero),
            q.select(valid, mz, zero),
        )
    }

    /// Pass 3 (module docs).
    fn add_patches(&self, vel: &[f64], statics: bool, v: f64, ws: &mut Workspace) {
        for (w, &b) in self.wheelsets.iter().enumerate() {
            let mut total = [0.0; DOF];
            let mut spin_torque = 0.0;
            for wheel in 0..2 {
                let mut forces = WheelForces::default();
                for p in 0..PATCHES {
                    let slot = ws.contact.slots[w][wheel][p];
                    if slot == OPEN {
                        forces.normal[p] = 0.0;
                        continue;
                    }
                    let out = &ws.contact.done[slot / LANES];
                    let lane = slot % LANES;
                    let normal = out[output::NORMAL][lane];
                    forces.normal[p] = normal;
                    if normal <= 0.0 {
                        continue;
                    }
                    for a in 0..3 {
                        total[a] += out[output::FORCE + a][lane];
                        total[3 + a] += out[output::MOMENT + a][lane];
                    }
                    spin_torque += out[output::MOMENT + 1][lane];
                    forces.y -= out[output::FORCE + 1][lane];
                    forces.q += out[output::FORCE + 2][lane];
                }
                ws.wheels[w][wheel] = forces;
            }
            let dq = &vel[DOF * b..DOF * (b + 1)];
            self.add_wheelset(w, b, (total, spin_torque), dq, statics, v, ws);
        }
    }

    /// Adds wheelset `w`'s (body `b`'s) contact totals to its forces: the patches' forces and
    /// moments `total`, its spin slot taking the creep torques `spin_torque` and the braking
    /// torque (the reaction on the brake body), and the gyroscopic couples of the spinning
    /// wheelset at rates `dq` (none in `statics` or at rest).
    #[allow(clippy::too_many_arguments)]
    fn add_wheelset(
        &self,
        w: usize,
        b: usize,
        (total, spin_torque): ([f64; DOF], f64),
        dq: &[f64],
        statics: bool,
        v: f64,
        ws: &mut Workspace,
    ) {
        let fw = &mut ws.forces[b];
        for a in 0..DOF {
            fw[a] += total[a];
        }
        fw[4] = fw[4] - total[4] + spin_torque;
        if !statics && v > 0.0 {
            fw[4] -= self.braking_torque;
            if let Some(r) = self.brake_reaction[w] {
                ws.forces[r][4] += self.braking_torque;
            }
            let omega = v / self.contact.radius;
            let iy = self.bodies[b].inertia[1];
            let curvature = ws.frames[b].curvature;
            let fw = &mut ws.forces[b];
            fw[3] += iy * omega * (dq[5] + v * curvature);
            fw[5] -= iy * omega * dq[3];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::file::{VehicleOptions, read};
    use crate::geometry::TrackGeometry;
    use crate::model::{add, cross, faded, rails_at, scale};
    use proptest::prelude::*;
    use raildyn_track::{Irregularities, Spectrum, SynthesisOptions, synthesize};
    use std::sync::OnceLock;

    /// The contact of one wheelset patch by patch: the scalar formulas of
    /// [`crate::wheel_rail::PatchRow::loaded_on`] and [`crate::creep::CreepModel::forces`]
    /// that the lanes reproduce.
    #[allow(clippy::too_many_arguments)]
    fn reference(
        model: &Model,
        w: usize,
        b: usize,
        track: &TrackInput<'_>,
        s: f64,
        pos: &[f64],
        vel: &[f64],
        statics: bool,
        ws: &mut Workspace,
    ) -> Option<()> {
        let body = &model.bodies[b];
        let q = &pos[DOF * b..DOF * (b + 1)];
        let dq = &vel[DOF * b..DOF * (b + 1)];
        let sb = s + body.position[0];
        let rails = faded(rails_at(track.irregularities, sb), track.fade_in, sb);
        let v = track.speed;
        let frame = ws.frames[b];
        let r0 = model.contact.radius;
        let mut total = [0.0; DOF];
        let mut spin_torque = 0.0;
        for (side, table) in [
            (1.0_f64, &model.contact.left),
            (-1.0_f64, &model.contact.right),
        ] {
            let (iz, iy) = if side > 0.0 { (1, 3) } else { (0, 2) };
            let (z_rail, y_rail) = (rails.position[iz], rails.position[iy]);
            let (dz_rail, dy_rail) = (v * rails.slope[iz], v * rails.slope[iy]);
            let d = side * (q[1] + r0 * q[3] - y_rail);
            let rows = table.rows_at(d)?;
            let located = table.locate(d)?;
            let overlap = rows.map(|row| -((q[2] + side * q[3] * row.eta - z_rail) + row.gap));
            let saddles: [(f64, f64); PATCHES - 1] = std::array::from_fn(|k| {
                let (gap, eta) = table.saddle(located, k);
                (gap, -((q[2] + side * q[3] * eta - z_rail) + gap))
            });
            let shared = shared_overlaps(overlap, rows.map(|r| r.gap), saddles);
            let mut wheel = WheelForces::default();
            for (p, row) in rows.iter().enumerate() {
                let (sin, cos) = row.trig;
                let lateral = dq[1] + dq[3] * row.radius - dy_rail - v * q[5];
                let vertical = dq[2] + side * dq[3] * row.eta - dz_rail;
                let rate = side * sin * (dq[1] + r0 * dq[3] - dy_rail) - cos * vertical;
                let approach_rate = share_rate(rate, shared[p], overlap[p]);
                let at = row.loaded_with(shared[p], approach_rate, model.contact.support.as_ref());
                wheel.normal[p] = at.normal;
                if at.normal <= 0.0 {
                    continue;
                }
                let (tx, ty, mz) = if statics || v <= 0.0 {
                    (0.0, 0.0, 0.0)
                } else {
                    let yaw_rate = dq[5] + v * frame.curvature;
                    let xi_x = (1.0 - at.radius / r0)
                        - at.radius * dq[4] / v
                        - side * at.eta * yaw_rate / v
                        + dq[0] / v;
                    let xi_y = (lateral * cos + vertical * side * sin) / v;
                    let spin = -side * sin / r0 + yaw_rate * cos / v;
                    model.contact.creep.forces(&at, xi_x, xi_y, spin, v)
                };
                let f = [
                    tx,
                    ty * cos - at.normal * side * sin,
                    at.normal * cos + ty * side * sin,
                ];
                let rc = [0.0, side * at.eta, -at.radius];
                let moment = add(cross(rc, f), scale([0.0, -side * sin, cos], mz));
                for a in 0..3 {
                    total[a] += f[a];
                    total[3 + a] += moment[a];
                }
                spin_torque += moment[1];
                wheel.y -= f[1];
                wheel.q += f[2];
            }
            ws.wheels[w][usize::from(side < 0.0)] = wheel;
        }
        model.add_wheelset(w, b, (total, spin_torque), dq, statics, v, ws);
        Some(())
    }

    /// The models in static equilibrium (model, state), the track's geometry and its
    /// irregularities.
    type Setup = (Vec<(Model, Vec<f64>)>, TrackGeometry, Irregularities);

    /// The Shimms wagon in static equilibrium on rails with and without their support, the
    /// freight paper's curve and ERRI-high irregularities.
    fn setup() -> &'static Setup {
        static SETUP: OnceLock<Setup> = OnceLock::new();
        SETUP.get_or_init(|| {
            let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("../../fixtures/wagons/shimms-y21.toml");
            let models = [None, Some("rigid")]
                .into_iter()
                .map(|rails| {
                    let mut vehicle = read(&path, &VehicleOptions::default()).expect("reads");
                    if rails.is_some() {
                        vehicle.model.contact.support = None;
                    }
                    let statics =
                        crate::run::static_equilibrium(&mut vehicle.model).expect("statics");
                    (vehicle.model, statics.state)
                })
                .collect();
            let geometry = crate::model::test_curve();
            // Short waves only (1–10 m): rails that move against each other and under each
            // wheelset by about a millimetre, rather than lifted or lowered as a whole.
            let erri = Spectrum::from_name("erri-high", 1.0).expect("a spectrum");
            let options = SynthesisOptions {
                band: (1.0, 10.0),
                ..SynthesisOptions::default()
            };
            let irregularities = synthesize(&erri, 0.0, 320.0, 0.05, &options).expect("synth");
            (models, geometry, irregularities)
        })
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(96))]
        /// The patches in lanes (vectors where the machine has AVX2, and four scalars) give the
        /// bits of the patch-by-patch formulas: every body's forces and every wheel's Y, Q and
        /// patch loads, at states off the equilibrium (across and in yaw up to 8 mm and 8 mrad,
        /// so that wheels reach the flange; otherwise up to 1 mm and 1 mrad, so that some patches
        /// open; rates up to 0.1 m/s and rad/s) on supported and rigid rails, with
        /// each creep law, in the statics and running.
        #[test]
        fn lanes_give_the_bits_of_the_scalar_contact(
            s in 40.0..280.0_f64,
            offsets in proptest::collection::vec(-1.0..1.0_f64, 200),
            rigid in any::<bool>(),
            law in 0..3_usize,
            statics in any::<bool>(),
        ) {
            let (models, geometry, irregularities) = setup();
            let (model, rest) = &models[usize::from(rigid)];
            let mut model = model.clone();
            model.contact.creep.law = match law {
                0 => CreepLaw::KalkerLinear,
                1 => CreepLaw::ShenHedrickElkins,
                _ => CreepLaw::Polach(raildyn_contact::creep::PolachParameters::dry()),
            };
            let nb = model.bodies().len();
            let mut state = rest.clone();
            for (i, x) in state.iter_mut().enumerate().take(2 * DOF * nb) {
                let o = offsets[i % offsets.len()];
                // Across and in yaw by millimetres (to the flange), up and in roll by less
                // than the static deflection (some patches open, most loaded).
                let a = i % DOF;
                *x += if i >= DOF * nb {
                    0.1 * o
                } else if a == 1 || a == 5 {
                    8e-3 * o
                } else {
                    1e-3 * o
                };
            }
            let track = TrackInput {
                geometry,
                irregularities: Some(irregularities),
                speed: 25.0,
                fade_in: None,
            };
            let (pos, vel) = state[..2 * DOF * nb].split_at(DOF * nb);
            let mut ws = model.workspace();
            model.element_forces(&track, s, &state, statics, &mut ws).expect("on the layout");
            let (mut expected, mut portable) = (ws.clone(), ws.clone());
            for (w, &b) in model.wheelsets.iter().enumerate() {
                reference(&model, w, b, &track, s, pos, vel, statics, &mut expected)
                    .expect("on the tables");
            }
            model.contact_forces(&track, s, pos, vel, statics, &mut ws).expect("on the tables");
            let n = model.queue_patches(&track, s, pos, vel, &mut portable).expect("on");
            let groups = n.div_ceil(LANES);
            if n % LANES != 0 {
                let group = &mut portable.contact.queued[groups - 1];
                for field in group.iter_mut() {
                    for l in n % LANES..LANES { field[l] = field[0]; }
                }
            }
            let ContactBuffers { queued, done, .. } = &mut portable.contact;
            model.patches(Portable, &queued[..groups], &mut done[..groups], statics, 25.0);
            model.add_patches(vel, statics, 25.0, &mut portable);
            let bits = |f: &[[f64; DOF]]| f.concat().iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            let wheels = |w: &[[WheelForces; 2]]| w.iter().flatten()
                .flat_map(|f| [f.y, f.q, f.normal[0], f.normal[1], f.normal[2]])
                .map(f64::to_bits).collect::<Vec<_>>();
            prop_assert_eq!(bits(&expected.forces), bits(&ws.forces));
            prop_assert_eq!(bits(&expected.forces), bits(&portable.forces));
            prop_assert_eq!(wheels(&expected.wheels), wheels(&ws.wheels));
            prop_assert_eq!(wheels(&expected.wheels), wheels(&portable.wheels));
            // A case counts where something touched: on rigid rails a dip of the
            // irregularities under every wheel (their approach is a tenth of a millimetre) can
            // lift them all, and then the bits compared are zeros (proptest tries another).
            prop_assume!(expected.wheels.iter().flatten().any(|f| f.q > 0.0));
        }
    }
}
