//! The vehicle model: rigid bodies on track-following frames, force elements between them, and
//! the wheelsets' contact with the rails.
//!
//! # Frames and states
//! Each body b has its own frame at s_b = s + X_b (X_b its centre of gravity's longitudinal
//! position in the vehicle, s the vehicle's reference distance along the track, s = s₀ + V·t):
//! origin on the track centre line at rail level, x along the track, y left in the track plane,
//! z along the track normal (up), rolled by the cant angle φ_t(s_b) (the left rail is lower by
//! D = 2b₀·sin φ_t) and headed along the track. A body's state is its small displacement
//! (x, y, z) and rotation (φ roll, θ pitch, ψ yaw; right-handed about x, y, z) relative to its
//! frame, and their rates. A wheelset's θ slot is its spin perturbation β (β̇ adds to the rolling
//! spin V/r₀; the axleboxes do not turn with it, so force elements see a wheelset's roll and yaw
//! only).
//!
//! # Equations of motion (small motions, each body in its own frame)
//! ```text
//! m·(ẍ, ÿ, z̈)  = F_elements + F_contact + m·(0,  g·sin φ_t − V²κ·cos φ_t,  −(g·cos φ_t + V²κ·sin φ_t))
//! I_x·φ̈ = M_x + I_y,w·Ω·(ψ̇ + Vκ)        (wheelsets: gyroscopic, Ω = V/r₀)
//! I_y·θ̈ = M_y                            (wheelsets: creep torques and the braking torque)
//! I_z·ψ̈ = M_z − I_y,w·Ω·φ̇ − I_z·V²·dκ/ds
//! ```
//! The frame's acceleration gives the track-plane load −m·a_q, a_q = V²κ·cos φ_t − g·sin φ_t
//! (research note §4.2), and the normal load; its yaw acceleration V²·dκ/ds in transitions gives
//! the last term. The frames' roll rate in cant ramps (V·dφ_t/ds, constant inside a linear ramp)
//! and the Coriolis terms of the relative motion are neglected (second order in small motions).
//!
//! # Force elements
//! An element joins a point P_i of body i to a point P_j of body j (vehicle coordinates). Both
//! are carried into body i's frame: r = C_b + u_b + a + θ_b × a with a = P − C_b, and frame j
//! placed relative to frame i by the layout (the plan offset of its origin rotated into frame i,
//! the heading and cant differences as a small rotation), so a curve's versine, the yaw between
//! a bogie's wheelsets and the track's twist deflect the elements as they should. The deflection
//! is δ = r_j − r_i − (P_j − P_i); its rate is taken without the frames' own rates.
//!
//! # Evaluation
//! [`Model::forces`] takes the terms of s alone first (each body's frame, gravity and the
//! frames' inertia, each pair's relative frame, the rails under each wheelset; a run's
//! workspace reuses them between evaluations at the same s and speed, RK4's second and third
//! stages and its fourth and the next step's first), then the force elements four at a time
//! (`model::lanes`), then the wheel–rail contact four patches at a time (`model::wheels`). Both lane
//! evaluations perform the scalar formulas' IEEE operations in their order, so a run's bits do
//! not depend on the machine or on the grouping.

use crate::creep::CreepModel;
use crate::error::{Result, SimulationError};
use crate::geometry::TrackGeometry;
use crate::wheel_rail::{PATCHES, TrackSupport, WheelRailTable};
use raildyn_track::Irregularities;

mod lanes;
mod wheels;

/// Standard gravity g [m/s²] (the track crate's and EN 14363's value).
pub const GRAVITY: f64 = 9.81;

/// Degrees of freedom of a body (x, y, z, φ, θ, ψ).
pub const DOF: usize = 6;

/// One axis of a body or element frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Axis {
    /// Longitudinal.
    X,
    /// Lateral.
    Y,
    /// Vertical.
    Z,
}

impl Axis {
    /// Index 0, 1, 2.
    pub fn index(self) -> usize {
        match self {
            Self::X => 0,
            Self::Y => 1,
            Self::Z => 2,
        }
    }
}

/// A rigid body.
#[derive(Debug, Clone, PartialEq)]
pub struct Body {
    /// Name (as in the vehicle file).
    pub name: String,
    /// Mass m [kg].
    pub mass: f64,
    /// Principal moments of inertia about the centre of gravity (roll, pitch, yaw) [kg·m²]; a
    /// wheelset's pitch is its spin inertia.
    pub inertia: [f64; 3],
    /// Centre of gravity in vehicle coordinates (x forward, y left, z above rail) [m].
    pub position: [f64; 3],
    /// Whether this body is a wheelset (in contact with the rails).
    pub wheelset: bool,
}

/// What an element does.
#[derive(Debug, Clone, PartialEq)]
pub enum ElementKind {
    /// Linear spring and damper on three axes with a preload: the force on body i is
    /// F = K·δ + C·δ̇ + F₀ (K, C diagonal), −F on body j (δ = r_j − r_i − (P_j − P_i)).
    SpringDamper {
        /// Stiffnesses (k_x, k_y, k_z) [N/m].
        stiffness: [f64; 3],
        /// Damping (c_x, c_y, c_z) [N·s/m].
        damping: [f64; 3],
        /// Preload F₀: the force on body i at zero deflection [N] (a spring carrying its share of
        /// the weight at the nominal geometry).
        preload: [f64; 3],
    },
    /// A coil spring stack between two seats (the freight paper's Appendix A.3 shear spring): axial
    /// along P_j → P_i (unit e), compression force k_a·(l₀ − L) while the stack is shorter than its
    /// free length l₀ and 0 beyond (it lifts off its seat: a laden spring engages after a travel),
    /// and shear stiffnesses across the axis. Its shear force acts at both seats, offset by the
    /// spring's length L: each body also takes the couple −½·L×F that keeps the massless spring in
    /// equilibrium.
    ShearSpring {
        /// Shear stiffnesses along the element's x and y [N/m].
        shear: [f64; 2],
        /// Axial stiffness k_a [N/m].
        axial: f64,
        /// Free length l₀ [m].
        free_length: f64,
    },
    /// A stop on one axis: no force while the deflection lies within (−c₋, c₊); at a
    /// penetration p beyond it the force F₀ + k·p resists, smoothed over a travel w where it
    /// starts (see `stop_force`). A preload F₀ is the force at p = 0: a stop assembled
    /// compressed (the pusher of a Lenoir link, which touches at rest), open again once
    /// extended by F₀/k.
    Bumpstop {
        /// The axis.
        axis: Axis,
        /// Clearances (c₋, c₊) [m] on the negative and positive side; infinite for a one-sided
        /// stop.
        clearance: (f64, f64),
        /// Stiffness k [N/m].
        stiffness: f64,
        /// Preload F₀ [N].
        preload: f64,
        /// Smoothing travel w [m] (> 0).
        smoothing: f64,
        /// A second stiffness k₂ [N/m] from a travel t₂ beyond contact (elastic, then solid: a
        /// side bearer), or `None`.
        solid: Option<(f64, f64)>,
        /// Load links (index into the model's elements, coefficient c_k [-]); empty for a plain
        /// stop. A linked stop (the pusher of a Lenoir link, freight paper §2.2 eq. 1 and
        /// Appendix A.4–A.5) is one-sided and touches at rest: its force is the stop law at the
        /// penetration p − p_rest with the preload F₀ + Σ c_k·F_k (the linked elements' signals
        /// now, not their changes), p_rest its penetration in the static equilibrium
        /// ([`Model::set_rest_deflections`]); in the statics p − p_rest = 0, so that the stop
        /// carries F₀ + Σ c_k·F_k there whatever the axlebox's position (the compliance k acts
        /// from the static state on, it does not relax the preload).
        links: Vec<(usize, f64)>,
    },
    /// Coulomb friction on one axis (or in the plane of two) with a stick spring in series with
    /// a slider (research note §1.3): F_trial = k_s·(u − z); |F| ≤ μN, the slider z moving when
    /// it saturates. N = max(0, N₀ + Σ c_k·(F_k − F_k,static)), a linear combination of other
    /// elements' signals (the Lenoir link: tan 21° of the tare spring's force and the pusher's).
    Friction {
        /// The axes (one, or two for a 2-D element).
        axes: Vec<Axis>,
        /// Friction coefficient μ [-].
        friction: f64,
        /// Static normal force N₀ [N].
        normal: f64,
        /// Stick stiffness k_s [N/m].
        stick: f64,
        /// The linked elements (index into the model's elements) and coefficients c_k [-].
        links: Vec<(usize, f64)>,
    },
    /// A rotational spring and damper between the two bodies (a bogie's yaw resistance, an
    /// anti-roll bar, a bush's rotational stiffness): the moment on body i is
    /// M = K·Φ + C·Φ̇, −M on body j, with Φ = θ_j + ρ − θ_i the rotation of body j relative to
    /// body i (ρ the rotation of j's frame relative to i's: a curve's yaw, the track's twist).
    Rotational {
        /// Stiffnesses (roll, pitch, yaw) [N·m/rad].
        stiffness: [f64; 3],
        /// Damping (roll, pitch, yaw) [N·m·s/rad].
        damping: [f64; 3],
    },
    /// A longitudinal spring–damper from body i to a point moving with its frame at V: holds a
    /// braked wagon at the study's constant speed.
    Anchor {
        /// Stiffness [N/m].
        stiffness: f64,
        /// Damping [N·s/m].
        damping: f64,
    },
}

/// A force element between two bodies.
#[derive(Debug, Clone, PartialEq)]
pub struct Element {
    /// Name (as in the vehicle file).
    pub name: String,
    /// What it does.
    pub kind: ElementKind,
    /// Body i (index).
    pub body_i: usize,
    /// Body j (index; equal to i for an anchor).
    pub body_j: usize,
    /// Attachment on body i, vehicle coordinates [m].
    pub at_i: [f64; 3],
    /// Attachment on body j, vehicle coordinates [m].
    pub at_j: [f64; 3],
}

/// The wheel–rail side of the model.
#[derive(Debug, Clone)]
pub struct Contact {
    /// Left wheel on the left rail (outward displacement, outward lateral η).
    pub left: WheelRailTable,
    /// Right wheel on the right rail.
    pub right: WheelRailTable,
    /// The creep law and the friction coefficient.
    pub creep: CreepModel,
    /// Nominal rolling radius r₀ [m].
    pub radius: f64,
    /// The rails' support, or `None` for rigid rails.
    pub support: Option<TrackSupport>,
}

/// A complete vehicle: bodies, elements, contact.
#[derive(Debug, Clone)]
pub struct Model {
    /// The bodies (read with [`Model::bodies`]: the evaluation plan is built from them).
    bodies: Vec<Body>,
    /// The elements (read with [`Model::elements`]).
    elements: Vec<Element>,
    /// The contact.
    pub contact: Contact,
    /// Wheelset bodies, leading first (largest x).
    pub wheelsets: Vec<usize>,
    /// Braking torque per wheelset [N·m] (opposes the rolling; the reaction acts on the body
    /// the wheelset's elements join first).
    pub braking_torque: f64,
    /// Number of slider states.
    sliders: usize,
    /// Per wheelset, the body that takes the braking torque's reaction.
    brake_reaction: Vec<Option<usize>>,
    /// Static signals F_k,static of the elements (from the static equilibrium) [N].
    static_signals: Vec<f64>,
    /// Whether every friction element sticks (its limit μN taken as infinite:
    /// [`Model::set_friction_stick`]).
    friction_stick: bool,
    /// The distinct (body i, body j) pairs that elements join.
    pairs: Vec<(usize, usize)>,
    /// Per body, (m, m, m, I_x, I_y, I_z) [kg, kg·m²]: the divisors of the forces and moments.
    divisors: Vec<f64>,
    /// The elements compiled to flat records (see [`Compiled`]), friction elements last; they
    /// are evaluated in the order of [`lanes`].
    compiled: Vec<Compiled>,
    /// The compiled elements evaluated four at a time ([`lanes`]).
    batches: lanes::Batches,
    /// The positions of the others (rotational springs, anchors) in evaluation order.
    singles: Vec<usize>,
}

/// The track a run sees: the layout's geometry (sampled), irregularities (sampled), speed.
#[derive(Debug, Clone, Copy)]
pub struct TrackInput<'a> {
    /// Plan and cant.
    pub geometry: &'a TrackGeometry,
    /// Irregularities on a grid covering every wheel's travel, or `None` for ideal track.
    pub irregularities: Option<&'a Irregularities>,
    /// Speed V [m/s] (≥ 0; 0 for statics).
    pub speed: f64,
    /// The irregularities faded in over (from, length) [m] of track by a raised cosine, so that
    /// a vehicle in static equilibrium on ideal track starts on the real one smoothly; `None`
    /// for no fading.
    pub fade_in: Option<(f64, f64)>,
}

/// Per wheel and patch: what the run records.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct WheelForces {
    /// Lateral force on the rail along the track's y (+ left) [N].
    pub y: f64,
    /// Vertical force on the rail (downward, ≥ 0) [N].
    pub q: f64,
    /// Normal force of each patch (tread, flange) [N].
    pub normal: [f64; PATCHES],
}

/// Rails under one wheelset: vertical and lateral positions and their rates along s.
#[derive(Debug, Clone, Copy, Default)]
struct Rails {
    /// (z_R, z_L, y_R, y_L) [m].
    position: [f64; 4],
    /// Their derivatives along s [m/m].
    slope: [f64; 4],
}

/// The layout seen from one body's frame.
#[derive(Debug, Clone, Copy, Default)]
struct FrameGeometry {
    curvature: f64,
    /// sin and cos of the cant angle.
    cant: (f64, f64),
    /// sin and cos of the heading.
    heading_trig: (f64, f64),
    cant_angle: f64,
    heading: f64,
    /// Plan position [m].
    plan: (f64, f64),
}

/// Scratch of one right-hand side evaluation.
#[derive(Debug, Clone)]
pub struct Workspace {
    frames: Vec<FrameGeometry>,
    /// Per body pair: frame j's offset and rotation relative to frame i.
    relative: Vec<([f64; 3], [f64; 3])>,
    pub(crate) signals: Vec<f64>,
    /// When `Some`, each element's force on its body i (`from`) in body i's frame [N], recorded
    /// by the evaluation ([`Model::element_forces_at`]); `None` in runs.
    element_forces: Option<Vec<[f64; 3]>>,
    pub(crate) forces: Vec<[f64; DOF]>,
    /// The sliders' rates of the last evaluation [m/s].
    slider_rates: Vec<f64>,
    /// Per body, the displacements and rates the force elements see (a wheelset's spin slot
    /// zeroed), filled at the start of each evaluation.
    seen_pos: Vec<[f64; DOF]>,
    seen_vel: Vec<[f64; DOF]>,
    /// Per wheelset, (left, right) wheel forces of the last evaluation.
    pub wheels: Vec<[WheelForces; 2]>,
    /// The patches queued for the contact lanes and their results.
    contact: wheels::ContactBuffers,
    /// Per wheelset, the rails under it (irregularities faded in) at the last evaluation's s.
    rails: Vec<Rails>,
    /// Per body, the forces that depend on s alone (gravity, the frames' inertia) [N, N·m].
    track_forces: Vec<[f64; DOF]>,
    /// What `frames`, `relative`, `rails` and `track_forces` were computed for, when
    /// [`Workspace::reuse_track`] allows their reuse; `None` otherwise.
    track_key: Option<TrackKey>,
    /// Whether an evaluation at the key's track and distance reuses them.
    reuse_track: bool,
}

/// The track input and distance that a [`Workspace`]'s track terms were computed for: the
/// addresses of the geometry and the irregularities, and the bits of s, the speed and the fade.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct TrackKey {
    geometry: usize,
    irregularities: usize,
    s: u64,
    speed: u64,
    fade: Option<(u64, u64)>,
}

impl TrackKey {
    fn new(track: &TrackInput<'_>, s: f64) -> Self {
        Self {
            geometry: std::ptr::from_ref(track.geometry) as usize,
            irregularities: track
                .irregularities
                .map_or(0, |i| std::ptr::from_ref(i) as usize),
            s: s.to_bits(),
            speed: track.speed.to_bits(),
            fade: track.fade_in.map(|(a, b)| (a.to_bits(), b.to_bits())),
        }
    }
}

impl Workspace {
    /// Lets evaluations at the same track input and distance as the last one (RK4's second and
    /// third stages; its fourth and the next step's first) reuse the terms that depend on s
    /// alone: the frames, the rails and gravity. Only for a caller that keeps the track's
    /// geometry and irregularities borrowed, unchanged, for as long as it uses this workspace
    /// (the run loop): the key compares their addresses.
    pub(crate) fn reuse_track(&mut self) {
        self.reuse_track = true;
        self.track_key = None;
    }
}

impl Model {
    /// Checks and assembles a model.
    ///
    /// # Errors
    /// [`SimulationError::InvalidItem`] naming a body or element whose value is out of range,
    /// an element joining an unknown body, a friction link to an unknown or later friction
    /// element, or a vehicle without wheelsets.
    pub fn new(
        bodies: Vec<Body>,
        elements: Vec<Element>,
        contact: Contact,
        braking_torque: f64,
    ) -> Result<Self> {
        let bad =
            |item: String, key: &str, expected: &str, value: f64| SimulationError::InvalidItem {
                item,
                key: key.to_owned(),
                expected: expected.to_owned(),
                value: value.to_string(),
            };
        for b in &bodies {
            let item = format!("body \"{}\"", b.name);
            if !(b.mass.is_finite() && b.mass > 0.0) {
                return Err(bad(item, "mass_kg", "finite and > 0", b.mass));
            }
            for (k, i) in b.inertia.iter().enumerate() {
                if !(i.is_finite() && *i > 0.0) {
                    return Err(bad(
                        item,
                        ["inertia roll", "inertia pitch", "inertia yaw"][k],
                        "finite and > 0",
                        *i,
                    ));
                }
            }
            if let Some(p) = b.position.iter().find(|p| !p.is_finite()) {
                return Err(bad(item, "position_m", "finite", *p));
            }
        }
        if !braking_torque.is_finite() {
            return Err(SimulationError::Invalid {
                name: "braking torque [N·m]",
                expected: "finite",
                value: braking_torque,
            });
        }
        for (index, e) in elements.iter().enumerate() {
            let item = format!("element {index} \"{}\"", e.name);
            for b in [e.body_i, e.body_j] {
                if b >= bodies.len() {
                    #[allow(clippy::cast_precision_loss)]
                    return Err(bad(item, "body", "a body of the vehicle", b as f64));
                }
            }
            check_element(e, index, elements.len())
                .map_err(|(key, expected, value)| bad(item, key, expected, value))?;
        }
        let mut wheelsets: Vec<usize> = (0..bodies.len()).filter(|&b| bodies[b].wheelset).collect();
        if wheelsets.is_empty() {
            return Err(SimulationError::Invalid {
                name: "wheelsets of the vehicle",
                expected: "at least one",
                value: 0.0,
            });
        }
        // A linked stop is evaluated after the plain elements and before the friction elements
        // (`lanes`): it may link to neither a friction element nor another linked stop.
        let linked_stop = |e: &Element| matches!(&e.kind, ElementKind::Bumpstop { links, .. } if !links.is_empty());
        for (index, e) in elements.iter().enumerate() {
            if let ElementKind::Bumpstop { links, .. } = &e.kind {
                for &(l, _) in links {
                    let target = &elements[l];
                    if linked_stop(target) || matches!(target.kind, ElementKind::Friction { .. }) {
                        return Err(SimulationError::InvalidItem {
                            item: format!("element {index} \"{}\"", e.name),
                            key: "links.element".to_owned(),
                            expected:
                                "an element that is neither a friction element nor a linked stop"
                                    .to_owned(),
                            value: target.name.clone(),
                        });
                    }
                }
            }
        }
        wheelsets.sort_by(|&a, &b| bodies[b].position[0].total_cmp(&bodies[a].position[0]));
        // The order of evaluation: friction elements after the elements they link to (links to
        // friction elements are refused by `check_element`).
        let mut order: Vec<usize> = (0..elements.len())
            .filter(|&k| !matches!(elements[k].kind, ElementKind::Friction { .. }))
            .collect();
        order.extend(
            (0..elements.len())
                .filter(|&k| matches!(elements[k].kind, ElementKind::Friction { .. })),
        );
        let brake_reaction = wheelsets
            .iter()
            .map(|&w| {
                elements.iter().find_map(|e| {
                    if e.body_j == w && e.body_i != w {
                        Some(e.body_i)
                    } else if e.body_i == w && e.body_j != w {
                        Some(e.body_j)
                    } else {
                        None
                    }
                })
            })
            .collect();
        let n = elements.len();
        let mut pairs: Vec<(usize, usize)> = Vec::new();
        let element_pair: Vec<usize> = elements
            .iter()
            .map(|e| {
                let pair = (e.body_i, e.body_j);
                pairs.iter().position(|p| *p == pair).unwrap_or_else(|| {
                    pairs.push(pair);
                    pairs.len() - 1
                })
            })
            .collect();
        let prepared: Vec<Prepared> = elements
            .iter()
            .map(|e| {
                let (ci, cj) = (bodies[e.body_i].position, bodies[e.body_j].position);
                let axis = sub(e.at_i, e.at_j);
                let length = norm(axis);
                Prepared {
                    ai: sub(e.at_i, ci),
                    aj: sub(e.at_j, cj),
                    pj: [e.at_j[0] - cj[0], e.at_j[1], e.at_j[2]],
                    unit: if length > 0.0 {
                        scale(axis, 1.0 / length)
                    } else {
                        [0.0; 3]
                    },
                    length,
                }
            })
            .collect();
        let mut compiled_links = Vec::new();
        let compiled: Vec<Compiled> = order
            .iter()
            .map(|&k| {
                Compiled::new(
                    k,
                    &elements[k],
                    &prepared[k],
                    &bodies,
                    element_pair[k],
                    &mut compiled_links,
                )
            })
            .collect();
        let batches = lanes::Batches::new(&compiled, &compiled_links);
        // The sliders in the batches' order (`lanes`).
        let sliders = batches.sliders();
        let singles = (0..compiled.len())
            .filter(|&slot| {
                matches!(
                    compiled[slot].fast,
                    Fast::Rotational { .. } | Fast::Anchor { .. }
                )
            })
            .collect();
        let divisors = bodies
            .iter()
            .flat_map(|b| {
                [
                    b.mass,
                    b.mass,
                    b.mass,
                    b.inertia[0],
                    b.inertia[1],
                    b.inertia[2],
                ]
            })
            .collect();
        Ok(Self {
            divisors,
            compiled,
            batches,
            singles,
            bodies,
            elements,
            contact,
            wheelsets,
            braking_torque,
            sliders,
            brake_reaction,
            static_signals: vec![0.0; n],
            friction_stick: false,
            pairs,
        })
    }

    /// The bodies.
    pub fn bodies(&self) -> &[Body] {
        &self.bodies
    }

    /// The elements.
    pub fn elements(&self) -> &[Element] {
        &self.elements
    }

    /// Length of the state vector: positions and rates of every body, then the sliders (in the
    /// order of the friction batches, `model::lanes`).
    pub fn state_len(&self) -> usize {
        2 * DOF * self.bodies.len() + self.sliders
    }

    /// Number of slider states.
    pub fn sliders(&self) -> usize {
        self.sliders
    }

    /// A workspace for [`Model::rates`].
    pub fn workspace(&self) -> Workspace {
        Workspace {
            frames: vec![FrameGeometry::default(); self.bodies.len()],
            relative: vec![([0.0; 3], [0.0; 3]); self.pairs.len()],
            signals: vec![0.0; self.elements.len()],
            element_forces: None,
            slider_rates: vec![0.0; self.sliders],
            seen_pos: vec![[0.0; DOF]; self.bodies.len()],
            seen_vel: vec![[0.0; DOF]; self.bodies.len()],
            forces: vec![[0.0; DOF]; self.bodies.len()],
            wheels: vec![[WheelForces::default(); 2]; self.wheelsets.len()],
            contact: wheels::ContactBuffers::new(self.wheelsets.len()),
            rails: vec![Rails::default(); self.wheelsets.len()],
            track_forces: vec![[0.0; DOF]; self.bodies.len()],
            track_key: None,
            reuse_track: false,
        }
    }

    /// The vehicle's total mass [kg].
    pub fn total_mass(&self) -> f64 {
        self.bodies.iter().map(|b| b.mass).sum()
    }

    /// The generalised forces on every body (into `ws.forces`) and the wheel forces (into
    /// `ws.wheels`) at distance `s` [m] for `state`; `statics` leaves out friction (sliders
    /// follow) and creep.
    ///
    /// # Errors
    /// [`SimulationError::Invalid`] for a body outside the layout; [`SimulationError::Diverged`]
    /// for a wheel beyond its contact table.
    pub fn forces(
        &self,
        track: &TrackInput<'_>,
        s: f64,
        state: &[f64],
        statics: bool,
        ws: &mut Workspace,
    ) -> Result<()> {
        self.element_forces(track, s, state, statics, ws)?;
        let nb = self.bodies.len();
        let (pos, rest) = state.split_at(DOF * nb);
        self.contact_forces(track, s, pos, &rest[..DOF * nb], statics, ws)
    }

    /// [`Model::forces`] without the wheel–rail contact: the frames, gravity and the frames'
    /// inertia, and the force elements.
    fn element_forces(
        &self,
        track: &TrackInput<'_>,
        s: f64,
        state: &[f64],
        statics: bool,
        ws: &mut Workspace,
    ) -> Result<()> {
        let nb = self.bodies.len();
        let (pos, rest) = state.split_at(DOF * nb);
        let (vel, slider) = rest.split_at(DOF * nb);
        for (b, body) in self.bodies.iter().enumerate() {
            ws.seen_pos[b] = body_state(pos, b, body.wheelset);
            ws.seen_vel[b] = body_state(vel, b, body.wheelset);
        }
        let key = TrackKey::new(track, s);
        if ws.reuse_track && ws.track_key == Some(key) {
            ws.forces.copy_from_slice(&ws.track_forces);
        } else {
            ws.track_key = None;
            self.track_terms(track, s, ws)?;
            if ws.reuse_track {
                ws.track_key = Some(key);
            }
        }
        for &slot in &self.singles {
            self.single_forces(slot, ws);
        }
        self.batched_forces(slider, statics, ws);
        Ok(())
    }

    /// The terms of an evaluation that depend on s alone: every body's frame (and gravity and
    /// the frame's inertia into `ws.forces` and `ws.track_forces`), every pair's relative frame
    /// and the rails under every wheelset.
    fn track_terms(&self, track: &TrackInput<'_>, s: f64, ws: &mut Workspace) -> Result<()> {
        let v = track.speed;
        for (b, body) in self.bodies.iter().enumerate() {
            let sb = s + body.position[0];
            let g = track.geometry.at(sb)?;
            let (sin, cos) = g.cant_trig;
            ws.frames[b] = FrameGeometry {
                curvature: g.curvature,
                cant_angle: g.cant_angle,
                cant: g.cant_trig,
                heading: g.heading,
                heading_trig: g.heading_trig,
                plan: g.plan,
            };
            let m = body.mass;
            let mut f = [0.0; DOF];
            f[1] = m * (GRAVITY * sin - v * v * g.curvature * cos);
            f[2] = -m * (GRAVITY * cos + v * v * g.curvature * sin);
            f[5] = -body.inertia[2] * v * v * g.curvature_rate;
            ws.forces[b] = f;
            ws.track_forces[b] = f;
        }
        for (p, &(bi, bj)) in self.pairs.iter().enumerate() {
            let spacing = self.bodies[bj].position[0] - self.bodies[bi].position[0];
            ws.relative[p] = relative_frame(&ws.frames[bi], &ws.frames[bj], spacing);
        }
        for (w, &b) in self.wheelsets.iter().enumerate() {
            let sb = s + self.bodies[b].position[0];
            ws.rails[w] = faded(rails_at(track.irregularities, sb), track.fade_in, sb);
        }
        Ok(())
    }

    /// Adds a rotational spring's or an anchor's forces and moments to its bodies (the kinds
    /// evaluated one by one; the others are evaluated four at a time, [`lanes`]).
    fn single_forces(&self, slot: usize, ws: &mut Workspace) {
        let c = &self.compiled[slot];
        let (qi, qj) = (ws.seen_pos[c.bi], ws.seen_pos[c.bj]);
        let (vi, vj) = (ws.seen_vel[c.bi], ws.seen_vel[c.bj]);
        match c.fast {
            Fast::Rotational { stiffness, damping } => {
                let rotation = ws.relative[c.pair].1;
                let phi: [f64; 3] = std::array::from_fn(|a| qj[3 + a] + rotation[a] - qi[3 + a]);
                let rate: [f64; 3] = std::array::from_fn(|a| vj[3 + a] - vi[3 + a]);
                let m: [f64; 3] =
                    std::array::from_fn(|a| stiffness[a] * phi[a] + damping[a] * rate[a]);
                let mj = sub(cross(rotation, m), m);
                for (b, wheelset, moment) in [(c.bi, c.wheelset_i, m), (c.bj, c.wheelset_j, mj)] {
                    apply(&mut ws.forces[b], [0.0; 3], moment, wheelset);
                }
                ws.signals[c.k] = m[2];
                if let Some(record) = ws.element_forces.as_mut() {
                    record[c.k] = [0.0; 3];
                }
            }
            Fast::Anchor { stiffness, damping } => {
                // Body i's x against its frame: the force on i is −k·x − c·ẋ (the point stays,
                // the body moves).
                let f = -stiffness * qi[0] - damping * vi[0];
                ws.forces[c.bi][0] += f;
                ws.signals[c.k] = f;
                if let Some(record) = ws.element_forces.as_mut() {
                    record[c.k] = [f, 0.0, 0.0];
                }
            }
            Fast::Shear { .. }
            | Fast::Stop { .. }
            | Fast::Friction { .. }
            | Fast::Spring { .. } => {}
        }
    }

    /// The state's time derivative at time `t` (s = s₀ + V·t) into `out`.
    ///
    /// # Errors
    /// As [`Model::forces`].
    pub fn rates(
        &self,
        track: &TrackInput<'_>,
        s: f64,
        state: &[f64],
        out: &mut [f64],
        ws: &mut Workspace,
    ) -> Result<()> {
        self.forces(track, s, state, false, ws)?;
        let nb = self.bodies.len();
        let vel = &state[DOF * nb..2 * DOF * nb];
        let (dpos, drest) = out.split_at_mut(DOF * nb);
        let (dvel, dslider) = drest.split_at_mut(DOF * nb);
        dpos.copy_from_slice(vel);
        // F/m and M/I, body by body (one flat division, which the compiler vectorises).
        for ((d, f), m) in dvel
            .iter_mut()
            .zip(ws.forces.as_flattened())
            .zip(&self.divisors)
        {
            *d = f / m;
        }
        // Sliders: still while the stick force is below μN, else following the deflection (as
        // the friction lanes found them).
        dslider.copy_from_slice(&ws.slider_rates);
        Ok(())
    }

    /// Sets every slider to its element's current deflection (friction unloaded), as after the
    /// static equilibrium.
    pub fn unload_sliders(&self, state: &mut [f64], ws: &Workspace) {
        let nb = self.bodies.len();
        let (head, slider) = state.split_at_mut(2 * DOF * nb);
        self.unload_batches(&head[..DOF * nb], slider, ws);
    }

    /// The return mapping after a step: every slider moved so that its stick force is at most
    /// μN (elastic–perfectly-plastic; research note §1.3).
    pub fn project_sliders(&self, state: &mut [f64], ws: &Workspace) {
        if self.sliders == 0 {
            return;
        }
        let nb = self.bodies.len();
        let (head, slider) = state.split_at_mut(2 * DOF * nb);
        self.project_batches(&head[..DOF * nb], slider, ws);
    }

    /// The elements' static signals F_k,static [N], element by element (zeros until
    /// [`Model::set_static_signals`]; the static equilibrium sets them): the references of the
    /// friction elements' load links.
    pub fn static_signals(&self) -> &[f64] {
        &self.static_signals
    }

    /// Sets the elements' static signals F_k,static [N], one per element (as
    /// [`Model::signals`] gives them).
    ///
    /// # Errors
    /// [`SimulationError::Invalid`] for a length other than the number of elements.
    pub fn set_static_signals(&mut self, signals: &[f64]) -> Result<()> {
        if signals.len() != self.elements.len() {
            #[allow(clippy::cast_precision_loss)]
            return Err(SimulationError::Invalid {
                name: "number of static signals",
                expected: "one per element",
                value: signals.len() as f64,
            });
        }
        self.static_signals = signals.to_vec();
        self.batches.set_references(signals);
        Ok(())
    }

    /// Makes every friction element stick (`true`): its limit μN is taken as infinite, so its
    /// slider never moves and its force is the stick spring's k_s·(u − z) however large — the
    /// friction model of a quasi-static curving analysis (`raildyn simulate --friction stick`,
    /// [`crate::steady`]); `false` (the default) restores Coulomb's limit.
    pub fn set_friction_stick(&mut self, stick: bool) {
        self.friction_stick = stick;
    }

    /// Whether every friction element sticks ([`Model::set_friction_stick`]).
    pub fn friction_sticks(&self) -> bool {
        self.friction_stick
    }

    /// Sets each linked stop's penetration at rest p_rest (the pushers of
    /// [`ElementKind::Bumpstop`]'s `links`) from the bodies' displacements `pos` [m, rad] (a
    /// state's first block) with the relative frames of the last evaluation in `ws`: once, after
    /// the static equilibrium.
    pub fn set_rest_deflections(&mut self, pos: &[f64], ws: &Workspace) {
        let mut batches = std::mem::take(&mut self.batches);
        batches.set_rest(pos, ws);
        self.batches = batches;
    }

    /// Every element's force on its body i (`from`), in body i's track-following frame (x
    /// forward, y left, z up) [N], element by element, at distance `s` [m] and `state` (as
    /// [`Model::forces`] with `statics`); a rotational spring's is zero (it carries a moment).
    ///
    /// # Errors
    /// As [`Model::forces`].
    pub fn element_forces_at(
        &self,
        track: &TrackInput<'_>,
        s: f64,
        state: &[f64],
        statics: bool,
        ws: &mut Workspace,
    ) -> Result<Vec<[f64; 3]>> {
        ws.element_forces = Some(vec![[0.0; 3]; self.elements.len()]);
        let outcome = self.forces(track, s, state, statics, ws);
        let recorded = ws.element_forces.take().unwrap_or_default();
        outcome.map(|()| recorded)
    }

    /// Each friction element's normal force N = max(0, N₀ + Σ c_k·(F_k − F_k,static)) [N] from
    /// the signals of the last evaluation in `ws` (element by element; `None` for the other
    /// kinds).
    pub fn friction_normals(&self, ws: &Workspace) -> Vec<Option<f64>> {
        self.elements
            .iter()
            .map(|e| match &e.kind {
                ElementKind::Friction { normal, links, .. } => {
                    let sum: f64 = links
                        .iter()
                        .map(|&(k, c)| c * (ws.signals[k] - self.static_signals[k]))
                        .sum();
                    Some((normal + sum).max(0.0))
                }
                _ => None,
            })
            .collect()
    }

    /// The signals of the last evaluation (element k's axial, stop or friction force) [N].
    pub fn signals<'a>(&self, ws: &'a Workspace) -> &'a [f64] {
        &ws.signals
    }
}

/// An element compiled for the right-hand side: its bodies, pair and geometry inline, and the
/// parameters of the kinds that a wagon has by the dozen (shear springs, stops, friction) in
/// flat form: what [`lanes`] groups into batches, and what the kinds evaluated one by one
/// (rotational springs, anchors) read.
#[derive(Debug, Clone, Copy)]
struct Compiled {
    /// Element index.
    k: usize,
    bi: usize,
    bj: usize,
    /// Index of (bi, bj) in the model's pairs.
    pair: usize,
    wheelset_i: bool,
    wheelset_j: bool,
    /// Attachments relative to the centres of gravity, and body j's in its frame [m].
    ai: [f64; 3],
    aj: [f64; 3],
    pj: [f64; 3],
    fast: Fast,
}

/// The kind-specific part of a [`Compiled`] element.
#[derive(Debug, Clone, Copy)]
enum Fast {
    Shear {
        shear: [f64; 2],
        axial: f64,
        free_length: f64,
        unit: [f64; 3],
        length: f64,
        /// P_i − P_j at the nominal geometry [m].
        span: [f64; 3],
    },
    Stop {
        axis: usize,
        clearance: (f64, f64),
        stiffness: f64,
        preload: f64,
        smoothing: f64,
        solid: Option<(f64, f64)>,
        /// Range of its load links in the model's flat list (empty: a plain stop).
        links: (usize, usize),
    },
    Friction {
        axes: [usize; 2],
        n: usize,
        friction: f64,
        normal: f64,
        stick: f64,
        /// Range of its links in the model's flat list.
        links: (usize, usize),
    },
    Spring {
        stiffness: [f64; 3],
        damping: [f64; 3],
        preload: [f64; 3],
    },
    Rotational {
        stiffness: [f64; 3],
        damping: [f64; 3],
    },
    Anchor {
        stiffness: f64,
        damping: f64,
    },
}

impl Compiled {
    fn new(
        k: usize,
        e: &Element,
        g: &Prepared,
        bodies: &[Body],
        pair: usize,
        links_out: &mut Vec<(usize, f64)>,
    ) -> Self {
        let fast = match &e.kind {
            ElementKind::ShearSpring {
                shear,
                axial,
                free_length,
            } => Fast::Shear {
                shear: *shear,
                axial: *axial,
                free_length: *free_length,
                unit: g.unit,
                length: g.length,
                span: sub(e.at_i, e.at_j),
            },
            ElementKind::Bumpstop {
                axis,
                clearance,
                stiffness,
                preload,
                smoothing,
                solid,
                links,
            } => {
                let from = links_out.len();
                links_out.extend_from_slice(links);
                Fast::Stop {
                    axis: axis.index(),
                    clearance: *clearance,
                    stiffness: *stiffness,
                    preload: *preload,
                    smoothing: *smoothing,
                    solid: *solid,
                    links: (from, links_out.len()),
                }
            }
            ElementKind::Friction {
                axes,
                friction,
                normal,
                stick,
                links,
            } if axes.len() <= 2 => {
                let from = links_out.len();
                links_out.extend_from_slice(links);
                let mut a = [0; 2];
                for (m, ax) in axes.iter().enumerate() {
                    a[m] = ax.index();
                }
                Fast::Friction {
                    axes: a,
                    n: axes.len(),
                    friction: *friction,
                    normal: *normal,
                    stick: *stick,
                    links: (from, links_out.len()),
                }
            }
            ElementKind::SpringDamper {
                stiffness,
                damping,
                preload,
            } => Fast::Spring {
                stiffness: *stiffness,
                damping: *damping,
                preload: *preload,
            },
            ElementKind::Rotational { stiffness, damping } => Fast::Rotational {
                stiffness: *stiffness,
                damping: *damping,
            },
            ElementKind::Anchor { stiffness, damping } => Fast::Anchor {
                stiffness: *stiffness,
                damping: *damping,
            },
            // Refused by `check_element`; evaluated as a free element.
            ElementKind::Friction { .. } => Fast::Anchor {
                stiffness: 0.0,
                damping: 0.0,
            },
        };
        Self {
            k,
            bi: e.body_i,
            bj: e.body_j,
            pair,
            wheelset_i: bodies[e.body_i].wheelset,
            wheelset_j: bodies[e.body_j].wheelset,
            ai: g.ai,
            aj: g.aj,
            pj: g.pj,
            fast,
        }
    }
}

/// An element's constant geometry: attachments relative to the centres of gravity, body j's
/// attachment in its frame, and the axis P_j → P_i (unit, length).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Prepared {
    ai: [f64; 3],
    aj: [f64; 3],
    pj: [f64; 3],
    unit: [f64; 3],
    length: f64,
}

/// The stick–slip law of a friction element on one or two axes (research note §1.3): a stick
/// spring k_s in series with a slider z; the trial force k_s·(u − z) holds while its size is
/// at most μN, else it is scaled back to μN and the slider follows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StickSlip {
    /// Stick stiffness k_s [N/m].
    pub stick: f64,
    /// Friction limit μN [N].
    pub limit: f64,
}

impl StickSlip {
    /// The stick force and its size over the first `n` axes.
    fn trial(&self, u: [f64; 2], z: [f64; 2], n: usize) -> ([f64; 2], f64) {
        let mut t = [0.0; 2];
        for m in 0..n {
            t[m] = self.stick * (u[m] - z[m]);
        }
        let size = (t[0] * t[0] + t[1] * t[1]).sqrt();
        (t, size)
    }

    /// The friction force [N] at deflection u [m] with the sliders at z [m] (on the first `n`
    /// axes): the trial force, limited to μN in size.
    pub fn force(&self, u: [f64; 2], z: [f64; 2], n: usize) -> [f64; 2] {
        let (t, size) = self.trial(u, z, n);
        if size > self.limit && size > 0.0 {
            let keep = self.limit / size;
            [t[0] * keep, t[1] * keep]
        } else {
            t
        }
    }

    /// The sliders' rate [m/s] at deflection rate u̇ [m/s]: 0 while sticking (|F| < μN) or
    /// unloading, u̇ along an axis whose force is saturated and still loading.
    pub fn slider_rate(&self, u: [f64; 2], z: [f64; 2], rate: [f64; 2], n: usize) -> [f64; 2] {
        let (t, size) = self.trial(u, z, n);
        let mut dz = [0.0; 2];
        if size >= self.limit {
            for m in 0..n {
                if size == 0.0 || t[m] * rate[m] >= 0.0 {
                    dz[m] = rate[m];
                }
            }
        }
        dz
    }

    /// The return mapping [m]: the sliders moved (along the trial force) so that the stick
    /// force is at most μN in size.
    pub fn project(&self, u: [f64; 2], z: [f64; 2], n: usize) -> [f64; 2] {
        let (t, size) = self.trial(u, z, n);
        if size > self.limit && size > 0.0 {
            let keep = self.limit / size;
            let mut out = z;
            for m in 0..n {
                out[m] = u[m] - t[m] * keep / self.stick;
            }
            out
        } else {
            z
        }
    }
}

/// The curve of the lanes' tests: 50 m of tangent, a 60 m clothoid and 200 m of R = 250 m to the
/// left with 150 mm cant, on 1 435 mm gauge, sampled as a run samples it.
#[cfg(test)]
fn test_curve() -> crate::geometry::TrackGeometry {
    use raildyn_track::{CurveDirection, Element as TrackElement, Layout, TransitionShape};
    let layout = Layout::new(
        "curve",
        1.435,
        1.5,
        &[
            TrackElement::Tangent { length: 50.0 },
            TrackElement::Transition {
                length: 60.0,
                shape: TransitionShape::Clothoid,
            },
            TrackElement::Curve {
                length: 200.0,
                radius: 250.0,
                direction: CurveDirection::Left,
                cant: 0.15,
            },
        ],
    )
    .expect("a valid layout");
    crate::geometry::TrackGeometry::new(&layout, crate::geometry::KNOT_SPACING)
        .expect("a valid geometry")
}

/// A body's six position (or rate) values, with a wheelset's spin slot zeroed (force elements
/// see the axleboxes, which do not spin).
fn body_state(values: &[f64], b: usize, wheelset: bool) -> [f64; DOF] {
    let mut q: [f64; DOF] = std::array::from_fn(|a| values[DOF * b + a]);
    if wheelset {
        q[4] = 0.0;
    }
    q
}

/// The offset of frame j's origin relative to frame i's, less the nominal longitudinal spacing
/// `spacing`, in frame i, and frame j's rotation relative to frame i (roll, pitch, yaw) [rad].
fn relative_frame(fi: &FrameGeometry, fj: &FrameGeometry, spacing: f64) -> ([f64; 3], [f64; 3]) {
    let (dx, dy) = (fj.plan.0 - fi.plan.0, fj.plan.1 - fi.plan.1);
    let (sin_h, cos_h) = fi.heading_trig;
    let along = dx * cos_h + dy * sin_h;
    let left = -dx * sin_h + dy * cos_h;
    let (sin_c, cos_c) = fi.cant;
    (
        [along - spacing, left * cos_c, left * sin_c],
        [
            -(fj.cant_angle - fi.cant_angle),
            0.0,
            fj.heading - fi.heading,
        ],
    )
}

/// The rails under a wheelset at s [m]: positions (z_R, z_L, y_R, y_L) and their slopes, linear
/// between the irregularities' samples; zero on ideal track or outside the samples.
fn rails_at(irregularities: Option<&Irregularities>, s: f64) -> Rails {
    let Some(irr) = irregularities else {
        return Rails::default();
    };
    let n = irr.len();
    if n < 2 {
        return Rails::default();
    }
    let x = (s - irr.start) / irr.step;
    if x.is_nan() || x < 0.0 {
        return Rails::default();
    }
    let (i, t) = crate::geometry::whole_and_fraction(x);
    if i + 1 >= n {
        return Rails::default();
    }
    let (a, b) = (irr.rails(i), irr.rails(i + 1));
    let (a, b) = ([a.0, a.1, a.2, a.3], [b.0, b.1, b.2, b.3]);
    Rails {
        position: std::array::from_fn(|k| a[k] + t * (b[k] - a[k])),
        slope: std::array::from_fn(|k| (b[k] - a[k]) / irr.step),
    }
}

/// The rails with the irregularities weighted by w(s) = ½(1 − cos(π·(s − s₀)/L)) over the
/// fade (0 before it, 1 after), rates by the product rule.
fn faded(rails: Rails, fade: Option<(f64, f64)>, s: f64) -> Rails {
    let Some((from, length)) = fade else {
        return rails;
    };
    if s >= from + length {
        return rails;
    }
    if s <= from || length <= 0.0 {
        return Rails::default();
    }
    let phase = std::f64::consts::PI * (s - from) / length;
    let w = 0.5 * (1.0 - phase.cos());
    let dw = 0.5 * std::f64::consts::PI / length * phase.sin();
    Rails {
        position: rails.position.map(|p| w * p),
        slope: std::array::from_fn(|k| w * rails.slope[k] + dw * rails.position[k]),
    }
}

/// Checks an element's parameters: (key, expected, value) of the first bad one.
fn check_element(
    e: &Element,
    index: usize,
    count: usize,
) -> std::result::Result<(), (&'static str, &'static str, f64)> {
    let finite = |key, v: f64| {
        if v.is_finite() {
            Ok(())
        } else {
            Err((key, "finite", v))
        }
    };
    let non_negative = |key, v: f64| {
        if v.is_finite() && v >= 0.0 {
            Ok(())
        } else {
            Err((key, "finite and ≥ 0", v))
        }
    };
    let positive = |key, v: f64| {
        if v.is_finite() && v > 0.0 {
            Ok(())
        } else {
            Err((key, "finite and > 0", v))
        }
    };
    for v in e.at_i.iter().chain(&e.at_j) {
        finite("attachment point [m]", *v)?;
    }
    match &e.kind {
        ElementKind::SpringDamper {
            stiffness,
            damping,
            preload,
        } => {
            for v in stiffness {
                non_negative("stiffness", *v)?;
            }
            for v in damping {
                non_negative("damping", *v)?;
            }
            for v in preload {
                finite("preload", *v)?;
            }
        }
        ElementKind::ShearSpring {
            shear,
            axial,
            free_length,
        } => {
            for v in shear {
                non_negative("shear stiffness", *v)?;
            }
            positive("axial stiffness", *axial)?;
            positive("free length", *free_length)?;
            let length = norm(sub(e.at_i, e.at_j));
            if length.is_nan() || length <= 0.0 {
                return Err((
                    "attachment points (distinct, along the spring's axis) [m]",
                    "apart",
                    length,
                ));
            }
        }
        ElementKind::Bumpstop {
            clearance,
            stiffness,
            preload,
            smoothing,
            solid,
            links,
            ..
        } => {
            if !(clearance.0 >= 0.0 && clearance.1 >= 0.0) {
                return Err((
                    "clearance",
                    "≥ 0 (infinite for a one-sided stop)",
                    clearance.0.min(clearance.1),
                ));
            }
            positive("stiffness", *stiffness)?;
            non_negative("preload", *preload)?;
            positive("smoothing", *smoothing)?;
            if let Some((k2, travel)) = solid {
                positive("solid stiffness", *k2)?;
                non_negative("solid travel", *travel)?;
            }
            if !links.is_empty() && clearance.0.is_finite() == clearance.1.is_finite() {
                return Err((
                    "clearance (a linked stop acts on one side only)",
                    "infinite on exactly one side",
                    clearance.0.min(clearance.1),
                ));
            }
            for &(l, c) in links {
                finite("link coefficient", c)?;
                if l >= count || l == index {
                    #[allow(clippy::cast_precision_loss)]
                    return Err(("link", "another element of the vehicle", l as f64));
                }
            }
        }
        ElementKind::Friction {
            axes,
            friction,
            normal,
            stick,
            links,
        } => {
            if axes.is_empty() || axes.len() > 2 {
                #[allow(clippy::cast_precision_loss)]
                return Err(("axes", "one or two", axes.len() as f64));
            }
            positive("friction coefficient", *friction)?;
            non_negative("normal force", *normal)?;
            positive("stick stiffness", *stick)?;
            for &(l, c) in links {
                finite("link coefficient", c)?;
                if l >= count || l == index {
                    #[allow(clippy::cast_precision_loss)]
                    return Err(("link", "another element of the vehicle", l as f64));
                }
            }
        }
        ElementKind::Rotational { stiffness, damping } => {
            for v in stiffness {
                non_negative("stiffness", *v)?;
            }
            for v in damping {
                non_negative("damping", *v)?;
            }
        }
        ElementKind::Anchor { stiffness, damping } => {
            positive("stiffness", *stiffness)?;
            non_negative("damping", *damping)?;
        }
    }
    Ok(())
}

/// Adds a force and its moment to a body's totals; a wheelset's spin slot takes no moment (the
/// axleboxes do not spin).
#[inline]
fn apply(total: &mut [f64; DOF], f: [f64; 3], m: [f64; 3], wheelset: bool) {
    for axis in 0..3 {
        total[axis] += f[axis];
        if !(wheelset && axis == 1) {
            total[3 + axis] += m[axis];
        }
    }
}

#[cfg(test)]
fn add(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn scale(a: [f64; 3], k: f64) -> [f64; 3] {
    [a[0] * k, a[1] * k, a[2] * k]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn norm(a: [f64; 3]) -> f64 {
    dot(a, a).sqrt()
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Static signals of the wrong length are refused, naming the count; the right length is
    /// kept element by element.
    #[test]
    fn static_signals_of_the_wrong_length_are_refused() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../fixtures/wagons/shimms-y21.toml");
        let mut v = crate::file::read(&path, &crate::file::VehicleOptions::default()).unwrap();
        let n = v.model.elements().len();
        match v.model.set_static_signals(&vec![1.0; n - 1]) {
            Err(SimulationError::Invalid { name, value, .. }) => {
                assert_eq!(name, "number of static signals");
                #[allow(clippy::cast_precision_loss)]
                let expected = (n - 1) as f64;
                assert!((value - expected).abs() < 0.5);
            }
            other => panic!("expected Invalid, got {other:?}"),
        }
        let signals: Vec<f64> = (0..n)
            .map(|k| f64::from(u32::try_from(k).unwrap()))
            .collect();
        v.model.set_static_signals(&signals).unwrap();
        assert_eq!(v.model.static_signals(), &signals[..]);
    }

    /// A friction element driven through u = A·sin(2πt): it sticks below μN (F = k_s·u from
    /// rest), slips at μN, and its steady loop encloses 4·μN·(A − μN/k_s), the Coulomb loop less
    /// the stick travel. 200 000 steps per cycle: the loop area within 1e-4.
    #[test]
    fn friction_sticks_slips_and_dissipates_the_coulomb_loop() {
        let law = StickSlip {
            stick: 5.0e7,
            limit: 0.4 * 9.6e3,
        };
        let amplitude = 1.0e-3;
        let travel = law.limit / law.stick;
        let steps = 200_000;
        let h = 1.0 / f64::from(steps);
        let mut z = [0.0; 2];
        let mut area = 0.0;
        let mut previous: Option<(f64, f64)> = None;
        for i in 0..3 * steps {
            let t = f64::from(i) * h;
            let u = amplitude * (2.0 * std::f64::consts::PI * t).sin();
            let rate =
                amplitude * 2.0 * std::f64::consts::PI * (2.0 * std::f64::consts::PI * t).cos();
            let f = law.force([u, 0.0], z, 1)[0];
            if i < 1000 && u.abs() < 0.5 * travel {
                // Sticking from rest: the stick spring alone.
                assert!((f - law.stick * u).abs() < 1e-9 * law.limit, "{f}");
            }
            assert!(f.abs() <= law.limit * (1.0 + 1e-12));
            if i >= 2 * steps {
                if let Some((u0, f0)) = previous {
                    area += 0.5 * (f + f0) * (u - u0);
                }
                previous = Some((u, f));
            }
            let dz = law.slider_rate([u, 0.0], z, [rate, 0.0], 1);
            z[0] += h * dz[0];
            z = law.project([u, 0.0], z, 1);
        }
        let expected = 4.0 * law.limit * (amplitude - travel);
        assert!(
            (area.abs() / expected - 1.0).abs() < 1e-4,
            "{} vs {expected}",
            area.abs()
        );
    }

    /// In two dimensions the force stays on the circle |F| = μN while slipping, pointing along
    /// the stick spring's stretch.
    #[test]
    fn two_dimensional_friction_is_limited_to_the_circle() {
        let law = StickSlip {
            stick: 1.0e7,
            limit: 1000.0,
        };
        let f = law.force([1e-3, 1e-3], [0.0, 0.0], 2);
        assert!(((f[0] * f[0] + f[1] * f[1]).sqrt() - 1000.0).abs() < 1e-9);
        assert!((f[0] - f[1]).abs() < 1e-9);
        let z = law.project([1e-3, 1e-3], [0.0, 0.0], 2);
        let g = law.force([1e-3, 1e-3], z, 2);
        assert!((g[0] - f[0]).abs() < 1e-9 && (g[1] - f[1]).abs() < 1e-9);
        let stuck = law.force([1e-5, 0.0], [0.0, 0.0], 2);
        assert!((stuck[0] - 100.0).abs() < 1e-9 && stuck[1].abs() < 1e-15);
    }
}
