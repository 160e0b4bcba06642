//! The force elements four at a time.
//!
//! The shear springs, bumpstops, friction elements and spring–dampers of a model are grouped at
//! assembly into [`Batch`]es of up to [`LANES`] elements of one kind (a stop's axis, a friction
//! element's axes alike within a batch) that join the same two bodies, and each batch is
//! evaluated side by side in four lanes: 256-bit vectors where the machine has AVX2 and `RAILDYN_SIMD` allows it (`raildyn-simd`)
//! ([`pulp::x86::V3`]), four scalars otherwise ([`Portable`]). Each lane performs the IEEE-754
//! operations of the element formulas (the deflection of [`deflection`], the kinds' laws,
//! the force and its moment about both centres of gravity) in the same order, never a fused
//! multiply–add, so both give the same bits (a proptest compares them).
//!
//! The lanes of a batch share their bodies, whose state is broadcast rather than gathered. The
//! lanes' forces and moments are summed, (l₀ + l₁) + (l₂ + l₃), the idle lanes (an open stop,
//! an unloaded friction element) and unused ones as zeros, and the sums added to the two bodies
//! (a wheelset's spin slot takes no moment: its axleboxes do not spin). The order of evaluation
//! is: rotational springs and anchors in element order, then the batches, the groups of one kind
//! and body pair in order of their first element, the friction elements' after all the others'
//! (their loads read the others' signals). Unused lanes of a group's last batch repeat its
//! first element. The sliders are laid out in the friction batches' order, lane by lane, so a
//! full 1-D batch's four are consecutive states, loaded and stored as one vector. Frames do not pitch against each other, so the relative rotation is
//! ρ = (ρ_x, 0, ρ_z) and its cross products skip the zero; where ρ = 0 (the two frames on
//! tangent or constant curve without a cant ramp between them) its terms are skipped.

use super::{DOF, Fast, Model, Workspace};

/// Elements evaluated side by side.
pub(super) const LANES: usize = 4;

/// One value per lane.
pub(super) type Lanes = [f64; LANES];

/// Four lanes and the arithmetic of the elements: 256-bit vectors where the machine has AVX2,
/// four scalars otherwise; both give the same bits (module docs).
pub(super) trait Quad: Copy {
    /// Four f64.
    type V: Copy;
    /// Four lane conditions.
    type M: Copy;
    fn load(self, a: Lanes) -> Self::V;
    fn store(self, v: Self::V) -> Lanes;
    fn splat(self, x: f64) -> Self::V;
    fn add(self, a: Self::V, b: Self::V) -> Self::V;
    fn sub(self, a: Self::V, b: Self::V) -> Self::V;
    fn mul(self, a: Self::V, b: Self::V) -> Self::V;
    fn div(self, a: Self::V, b: Self::V) -> Self::V;
    fn abs(self, a: Self::V) -> Self::V;
    /// −a (the sign bit flipped, as the scalar negation).
    fn neg(self, a: Self::V) -> Self::V;
    fn sqrt(self, a: Self::V) -> Self::V;
    fn lt(self, a: Self::V, b: Self::V) -> Self::M;
    fn le(self, a: Self::V, b: Self::V) -> Self::M;
    fn eq(self, a: Self::V, b: Self::V) -> Self::M;
    fn and(self, a: Self::M, b: Self::M) -> Self::M;
    fn or(self, a: Self::M, b: Self::M) -> Self::M;
    fn not(self, a: Self::M) -> Self::M;
    /// Whether `m` holds in any lane.
    fn any(self, m: Self::M) -> bool;
    /// `a` where `m` holds, else `b`.
    fn select(self, m: Self::M, a: Self::V, b: Self::V) -> Self::V;
    /// Each vector's lanes summed, (x₀ + x₁) + (x₂ + x₃).
    fn sum4(self, v: [Self::V; 4]) -> Lanes;
}

/// Four scalars: the [`Quad`] of machines without AVX2.
#[derive(Debug, Clone, Copy)]
pub(super) struct Portable;

impl Quad for Portable {
    type V = Lanes;
    type M = [bool; LANES];
    #[inline(always)]
    fn load(self, a: Lanes) -> Lanes {
        a
    }
    #[inline(always)]
    fn store(self, v: Lanes) -> Lanes {
        v
    }
    #[inline(always)]
    fn splat(self, x: f64) -> Lanes {
        [x; LANES]
    }
    #[inline(always)]
    fn add(self, a: Lanes, b: Lanes) -> Lanes {
        std::array::from_fn(|k| a[k] + b[k])
    }
    #[inline(always)]
    fn sub(self, a: Lanes, b: Lanes) -> Lanes {
        std::array::from_fn(|k| a[k] - b[k])
    }
    #[inline(always)]
    fn mul(self, a: Lanes, b: Lanes) -> Lanes {
        std::array::from_fn(|k| a[k] * b[k])
    }
    #[inline(always)]
    fn div(self, a: Lanes, b: Lanes) -> Lanes {
        std::array::from_fn(|k| a[k] / b[k])
    }
    #[inline(always)]
    fn abs(self, a: Lanes) -> Lanes {
        a.map(f64::abs)
    }
    #[inline(always)]
    fn neg(self, a: Lanes) -> Lanes {
        a.map(|x| -x)
    }
    #[inline(always)]
    fn sqrt(self, a: Lanes) -> Lanes {
        a.map(f64::sqrt)
    }
    #[inline(always)]
    fn lt(self, a: Lanes, b: Lanes) -> [bool; LANES] {
        std::array::from_fn(|k| a[k] < b[k])
    }
    #[inline(always)]
    fn le(self, a: Lanes, b: Lanes) -> [bool; LANES] {
        std::array::from_fn(|k| a[k] <= b[k])
    }
    #[inline(always)]
    #[allow(clippy::float_cmp)] // the scalar formulas' exact tests
    fn eq(self, a: Lanes, b: Lanes) -> [bool; LANES] {
        std::array::from_fn(|k| a[k] == b[k])
    }
    #[inline(always)]
    fn and(self, a: [bool; LANES], b: [bool; LANES]) -> [bool; LANES] {
        std::array::from_fn(|k| a[k] && b[k])
    }
    #[inline(always)]
    fn or(self, a: [bool; LANES], b: [bool; LANES]) -> [bool; LANES] {
        std::array::from_fn(|k| a[k] || b[k])
    }
    #[inline(always)]
    fn not(self, a: [bool; LANES]) -> [bool; LANES] {
        a.map(|x| !x)
    }
    #[inline(always)]
    fn any(self, m: [bool; LANES]) -> bool {
        m.iter().any(|&x| x)
    }
    #[inline(always)]
    fn select(self, m: [bool; LANES], a: Lanes, b: Lanes) -> Lanes {
        std::array::from_fn(|k| if m[k] { a[k] } else { b[k] })
    }
    #[inline(always)]
    fn sum4(self, v: [Lanes; 4]) -> Lanes {
        v.map(|x| (x[0] + x[1]) + (x[2] + x[3]))
    }
}

#[cfg(target_arch = "x86_64")]
impl Quad for pulp::x86::V3 {
    type V = pulp::f64x4;
    type M = pulp::m64x4;
    #[inline(always)]
    fn load(self, a: Lanes) -> pulp::f64x4 {
        pulp::bytemuck::cast(a)
    }
    #[inline(always)]
    fn store(self, v: pulp::f64x4) -> Lanes {
        pulp::bytemuck::cast(v)
    }
    #[inline(always)]
    fn splat(self, x: f64) -> pulp::f64x4 {
        self.splat_f64x4(x)
    }
    #[inline(always)]
    fn add(self, a: pulp::f64x4, b: pulp::f64x4) -> pulp::f64x4 {
        self.add_f64x4(a, b)
    }
    #[inline(always)]
    fn sub(self, a: pulp::f64x4, b: pulp::f64x4) -> pulp::f64x4 {
        self.sub_f64x4(a, b)
    }
    #[inline(always)]
    fn mul(self, a: pulp::f64x4, b: pulp::f64x4) -> pulp::f64x4 {
        self.mul_f64x4(a, b)
    }
    #[inline(always)]
    fn div(self, a: pulp::f64x4, b: pulp::f64x4) -> pulp::f64x4 {
        self.div_f64x4(a, b)
    }
    #[inline(always)]
    fn abs(self, a: pulp::f64x4) -> pulp::f64x4 {
        self.abs_f64x4(a)
    }
    #[inline(always)]
    fn neg(self, a: pulp::f64x4) -> pulp::f64x4 {
        let sign = pulp::bytemuck::cast(self.splat_f64x4(-0.0));
        pulp::bytemuck::cast(self.avx._mm256_xor_pd(pulp::bytemuck::cast(a), sign))
    }
    #[inline(always)]
    fn sqrt(self, a: pulp::f64x4) -> pulp::f64x4 {
        self.sqrt_f64x4(a)
    }
    #[inline(always)]
    fn lt(self, a: pulp::f64x4, b: pulp::f64x4) -> pulp::m64x4 {
        self.cmp_lt_f64x4(a, b)
    }
    #[inline(always)]
    fn le(self, a: pulp::f64x4, b: pulp::f64x4) -> pulp::m64x4 {
        self.cmp_le_f64x4(a, b)
    }
    #[inline(always)]
    fn eq(self, a: pulp::f64x4, b: pulp::f64x4) -> pulp::m64x4 {
        self.cmp_eq_f64x4(a, b)
    }
    #[inline(always)]
    fn and(self, a: pulp::m64x4, b: pulp::m64x4) -> pulp::m64x4 {
        self.and_m64x4(a, b)
    }
    #[inline(always)]
    fn or(self, a: pulp::m64x4, b: pulp::m64x4) -> pulp::m64x4 {
        self.or_m64x4(a, b)
    }
    #[inline(always)]
    fn not(self, a: pulp::m64x4) -> pulp::m64x4 {
        self.not_m64x4(a)
    }
    #[inline(always)]
    fn any(self, m: pulp::m64x4) -> bool {
        self.avx._mm256_movemask_pd(pulp::bytemuck::cast(m)) != 0
    }
    #[inline(always)]
    fn select(self, m: pulp::m64x4, a: pulp::f64x4, b: pulp::f64x4) -> pulp::f64x4 {
        self.select_f64x4(m, a, b)
    }
    #[inline(always)]
    fn sum4(self, v: [pulp::f64x4; 4]) -> Lanes {
        // hadd: (x₀ + x₁) of two vectors per 128-bit half; then the halves' pairs added.
        let v = v.map(pulp::bytemuck::cast::<pulp::f64x4, std::arch::x86_64::__m256d>);
        let low = self.avx._mm256_hadd_pd(v[0], v[1]);
        let high = self.avx._mm256_hadd_pd(v[2], v[3]);
        let crossed = self.avx._mm256_permute2f128_pd::<0x21>(low, high);
        let kept = self.avx._mm256_blend_pd::<0b1100>(low, high);
        pulp::bytemuck::cast(self.avx._mm256_add_pd(kept, crossed))
    }
}

/// Three components, one vector each.
type V3<Q> = [<Q as Quad>::V; 3];

/// What a kind's law gives a batch: the force, the signal, the couple (shear springs), and the
/// value whose zero means that the element adds nothing (stops, friction).
type Law<Q> = (V3<Q>, <Q as Quad>::V, Option<V3<Q>>, Option<<Q as Quad>::V>);

#[inline(always)]
fn add3<Q: Quad>(q: Q, a: V3<Q>, b: V3<Q>) -> V3<Q> {
    [q.add(a[0], b[0]), q.add(a[1], b[1]), q.add(a[2], b[2])]
}

#[inline(always)]
fn sub3<Q: Quad>(q: Q, a: V3<Q>, b: V3<Q>) -> V3<Q> {
    [q.sub(a[0], b[0]), q.sub(a[1], b[1]), q.sub(a[2], b[2])]
}

#[inline(always)]
fn scale3<Q: Quad>(q: Q, a: V3<Q>, k: Q::V) -> V3<Q> {
    [q.mul(a[0], k), q.mul(a[1], k), q.mul(a[2], k)]
}

#[inline(always)]
fn dot3<Q: Quad>(q: Q, a: V3<Q>, b: V3<Q>) -> Q::V {
    q.add(
        q.add(q.mul(a[0], b[0]), q.mul(a[1], b[1])),
        q.mul(a[2], b[2]),
    )
}

#[inline(always)]
fn cross3<Q: Quad>(q: Q, a: V3<Q>, b: V3<Q>) -> V3<Q> {
    [
        cross_c(q, a, b, 0),
        cross_c(q, a, b, 1),
        cross_c(q, a, b, 2),
    ]
}

/// Component `c` of a × b ([`cross3`]).
#[inline(always)]
fn cross_c<Q: Quad>(q: Q, a: V3<Q>, b: V3<Q>, c: usize) -> Q::V {
    match c {
        0 => q.sub(q.mul(a[1], b[2]), q.mul(a[2], b[1])),
        1 => q.sub(q.mul(a[2], b[0]), q.mul(a[0], b[2])),
        _ => q.sub(q.mul(a[0], b[1]), q.mul(a[1], b[0])),
    }
}

#[inline(always)]
fn load3<Q: Quad>(q: Q, a: &[Lanes; 3]) -> V3<Q> {
    [q.load(a[0]), q.load(a[1]), q.load(a[2])]
}

/// Up to [`LANES`] elements of one kind, their data by field and lane.
#[derive(Debug, Clone)]
pub(super) struct Batch {
    /// Lanes in use (1 to [`LANES`]); the others repeat lane 0.
    count: usize,
    /// 1 in the lanes in use, 0 in the others.
    used: Lanes,
    /// Each lane's element index (its signal).
    k: [usize; LANES],
    /// The bodies every lane joins, their pair, and whether each is a wheelset.
    bi: usize,
    bj: usize,
    pair: usize,
    wheelset_i: bool,
    wheelset_j: bool,
    /// Attachments relative to the centres of gravity, body j's in its frame [m].
    ai: [Lanes; 3],
    aj: [Lanes; 3],
    pj: [Lanes; 3],
    kind: Kind,
}

/// The kind of a [`Batch`] and its parameters by lane (units as [`super::ElementKind`]).
#[derive(Debug, Clone)]
enum Kind {
    Shear {
        shear: [Lanes; 2],
        axial: Lanes,
        free_length: Lanes,
        unit: [Lanes; 3],
        length: Lanes,
        span: [Lanes; 3],
    },
    Stop {
        axis: usize,
        /// The clearance on the negative side, negated, and on the positive side [m].
        low: Lanes,
        high: Lanes,
        stiffness: Lanes,
        preload: Lanes,
        smoothing: Lanes,
        /// Solid stiffness [N/m] and travel [m] (+∞ travel: no solid).
        solid_stiffness: Lanes,
        solid_travel: Lanes,
        /// A linked stop's load links (absolute signals: references 0), empty for plain stops.
        links: Vec<Link>,
        /// A linked stop's deflection along its axis at rest [m] ([`Batches::set_rest`]).
        rest: Lanes,
    },
    Friction {
        axes: [usize; 2],
        n: usize,
        friction: Lanes,
        normal: Lanes,
        stick: Lanes,
        /// The load links, link by link.
        links: Vec<Link>,
        /// Each lane's first slider in the state's slider block (unused lanes: lane 0's).
        offset: [usize; LANES],
        /// Whether the sliders are `offset[0]..offset[0] + LANES`, one per lane (1-D, every
        /// lane used), loaded and stored as one vector.
        contiguous: bool,
    },
    Spring {
        stiffness: [Lanes; 3],
        damping: [Lanes; 3],
        preload: [Lanes; 3],
    },
}

/// One load link of a friction batch, by lane.
#[derive(Debug, Clone)]
struct Link {
    /// The linked element.
    k: [usize; LANES],
    /// c_k [-].
    c: Lanes,
    /// 1 where the lane has this link (0: none, the term left out).
    has: Lanes,
    /// The linked element's static signal F_k,static [N] ([`Model::static_signals`]).
    reference: Lanes,
}

/// The batches of a model: the plain elements, the linked stops (whose preloads read the plain
/// elements' signals), then the friction elements (whose loads read both).
#[derive(Debug, Clone, Default)]
pub(super) struct Batches {
    pub(super) before: Vec<Batch>,
    pub(super) linked: Vec<Batch>,
    pub(super) friction: Vec<Batch>,
}

/// What the elements of one batch share: (kind, a stop's axis or a friction element's number
/// of axes, its axes, the body pair).
type Key = (u8, usize, usize, usize, usize);

/// An element's [`Key`]; `None` for the kinds evaluated one by one.
fn key(fast: &Fast, pair: usize) -> Option<Key> {
    match *fast {
        Fast::Shear { .. } => Some((0, 0, 0, 0, pair)),
        Fast::Stop { axis, links, .. } if links.0 != links.1 => Some((4, axis, 0, 0, pair)),
        Fast::Stop { axis, .. } => Some((1, axis, 0, 0, pair)),
        Fast::Friction { axes, n, .. } => Some((2, n, axes[0], axes[1], pair)),
        Fast::Spring { .. } => Some((3, 0, 0, 0, pair)),
        Fast::Rotational { .. } | Fast::Anchor { .. } => None,
    }
}

impl Batches {
    /// Groups the compiled elements (module docs).
    pub(super) fn new(compiled: &[super::Compiled], links: &[(usize, f64)]) -> Self {
        let mut groups: Vec<(Key, Vec<usize>)> = Vec::new();
        for (slot, c) in compiled.iter().enumerate() {
            let Some(key) = key(&c.fast, c.pair) else {
                continue;
            };
            match groups.iter_mut().find(|(k, _)| *k == key) {
                Some((_, slots)) => slots.push(slot),
                None => groups.push((key, vec![slot])),
            }
        }
        let mut out = Self::default();
        for (key, slots) in groups {
            for chunk in slots.chunks(LANES) {
                let batch = Batch::new(compiled, links, chunk);
                if key.0 == 2 {
                    out.friction.push(batch);
                } else if key.0 == 4 {
                    out.linked.push(batch);
                } else {
                    out.before.push(batch);
                }
            }
        }
        // The sliders in batch order, lane by lane (each element's axes together), so that a
        // full 1-D batch's are four consecutive states.
        let mut next = 0;
        for b in &mut out.friction {
            if let Kind::Friction {
                n,
                offset,
                contiguous,
                ..
            } = &mut b.kind
            {
                let first = next;
                for (l, at) in offset.iter_mut().enumerate() {
                    *at = if l < b.count {
                        next += *n;
                        next - *n
                    } else {
                        first
                    };
                }
                *contiguous = *n == 1 && b.count == LANES;
            }
        }
        out
    }

    /// Number of slider states (the friction elements' axes).
    pub(super) fn sliders(&self) -> usize {
        self.friction
            .iter()
            .map(|b| match &b.kind {
                Kind::Friction { n, .. } => n * b.count,
                _ => 0,
            })
            .sum()
    }
}

impl Batches {
    /// Every linked stop's deflection at rest from the bodies' displacements `pos` (a state's
    /// first block), with the relative frames of the last evaluation in `ws`.
    pub(super) fn set_rest(&mut self, pos: &[f64], ws: &Workspace) {
        for b in &mut self.linked {
            let delta = deflection_at(Portable, b, pos, ws);
            if let Kind::Stop { axis, rest, .. } = &mut b.kind {
                *rest = delta[*axis];
            }
        }
    }

    /// Every friction batch's link references set from the elements' static signals `signals`
    /// [N] (one per element).
    pub(super) fn set_references(&mut self, signals: &[f64]) {
        for b in &mut self.friction {
            if let Kind::Friction { links, .. } = &mut b.kind {
                for link in links {
                    link.reference = std::array::from_fn(|l| signals[link.k[l]]);
                }
            }
        }
    }
}

impl Batch {
    /// The batch of the compiled elements at `slots` (1 to [`LANES`], one [`Key`]).
    fn new(compiled: &[super::Compiled], all_links: &[(usize, f64)], slots: &[usize]) -> Self {
        let lane = |l: usize| &compiled[slots[if l < slots.len() { l } else { 0 }]];
        let by3 = |f: &dyn Fn(&super::Compiled) -> [f64; 3]| -> [Lanes; 3] {
            std::array::from_fn(|a| std::array::from_fn(|l| f(lane(l))[a]))
        };
        let index = |f: &dyn Fn(&super::Compiled) -> usize| -> [usize; LANES] {
            std::array::from_fn(|l| f(lane(l)))
        };
        let kind = match lane(0).fast {
            Fast::Shear { .. } => {
                let get = |l: usize| match lane(l).fast {
                    Fast::Shear {
                        shear,
                        axial,
                        free_length,
                        unit,
                        length,
                        span,
                    } => (shear, axial, free_length, unit, length, span),
                    _ => unreachable!("a batch holds one kind"),
                };
                Kind::Shear {
                    shear: std::array::from_fn(|a| std::array::from_fn(|l| get(l).0[a])),
                    axial: std::array::from_fn(|l| get(l).1),
                    free_length: std::array::from_fn(|l| get(l).2),
                    unit: std::array::from_fn(|a| std::array::from_fn(|l| get(l).3[a])),
                    length: std::array::from_fn(|l| get(l).4),
                    span: std::array::from_fn(|a| std::array::from_fn(|l| get(l).5[a])),
                }
            }
            Fast::Stop { axis, .. } => {
                let get = |l: usize| match lane(l).fast {
                    Fast::Stop {
                        clearance,
                        stiffness,
                        preload,
                        smoothing,
                        solid,
                        ..
                    } => (clearance, stiffness, preload, smoothing, solid),
                    _ => unreachable!("a batch holds one kind"),
                };
                let links_of = |l: usize| match lane(l).fast {
                    Fast::Stop {
                        links: (from, to), ..
                    } => &all_links[from..to],
                    _ => unreachable!("a batch holds one kind"),
                };
                Kind::Stop {
                    axis,
                    low: std::array::from_fn(|l| -get(l).0.0),
                    high: std::array::from_fn(|l| get(l).0.1),
                    stiffness: std::array::from_fn(|l| get(l).1),
                    preload: std::array::from_fn(|l| get(l).2),
                    smoothing: std::array::from_fn(|l| get(l).3),
                    solid_stiffness: std::array::from_fn(|l| get(l).4.map_or(0.0, |s| s.0)),
                    solid_travel: std::array::from_fn(|l| get(l).4.map_or(f64::INFINITY, |s| s.1)),
                    links: links_by_lane(&links_of),
                    rest: [0.0; LANES],
                }
            }
            Fast::Friction { axes, n, .. } => {
                let get = |l: usize| match lane(l).fast {
                    Fast::Friction {
                        friction,
                        normal,
                        stick,
                        links,
                        ..
                    } => (friction, normal, stick, links),
                    _ => unreachable!("a batch holds one kind"),
                };
                Kind::Friction {
                    axes,
                    n,
                    friction: std::array::from_fn(|l| get(l).0),
                    normal: std::array::from_fn(|l| get(l).1),
                    stick: std::array::from_fn(|l| get(l).2),
                    links: links_by_lane(&|l: usize| {
                        let (from, to) = get(l).3;
                        &all_links[from..to]
                    }),
                    // Set by `Batches::new`.
                    offset: [0; LANES],
                    contiguous: false,
                }
            }
            Fast::Spring { .. } => {
                let get = |l: usize| match lane(l).fast {
                    Fast::Spring {
                        stiffness,
                        damping,
                        preload,
                    } => (stiffness, damping, preload),
                    _ => unreachable!("a batch holds one kind"),
                };
                Kind::Spring {
                    stiffness: std::array::from_fn(|a| std::array::from_fn(|l| get(l).0[a])),
                    damping: std::array::from_fn(|a| std::array::from_fn(|l| get(l).1[a])),
                    preload: std::array::from_fn(|a| std::array::from_fn(|l| get(l).2[a])),
                }
            }
            Fast::Rotational { .. } | Fast::Anchor { .. } => {
                unreachable!("rotational springs and anchors are not batched")
            }
        };
        let first = lane(0);
        Self {
            count: slots.len(),
            used: std::array::from_fn(|l| if l < slots.len() { 1.0 } else { 0.0 }),
            k: index(&|c| c.k),
            bi: first.bi,
            bj: first.bj,
            pair: first.pair,
            wheelset_i: first.wheelset_i,
            wheelset_j: first.wheelset_j,
            ai: by3(&|c| c.ai),
            aj: by3(&|c| c.aj),
            pj: by3(&|c| c.pj),
            kind,
        }
    }
}

/// The load links of a batch's lanes (`of(l)`: lane l's links), link by link (references 0).
fn links_by_lane<'a>(of: &dyn Fn(usize) -> &'a [(usize, f64)]) -> Vec<Link> {
    let most = (0..LANES).map(|l| of(l).len()).max().unwrap_or(0);
    (0..most)
        .map(|m| {
            let at = |l: usize| of(l).get(m).copied();
            Link {
                k: std::array::from_fn(|l| at(l).map_or(0, |x| x.0)),
                c: std::array::from_fn(|l| at(l).map_or(0.0, |x| x.1)),
                has: std::array::from_fn(|l| if at(l).is_some() { 1.0 } else { 0.0 }),
                reference: [0.0; LANES],
            }
        })
        .collect()
}

/// A stop's force magnitude at a penetration `p` [m] beyond its clearance (negative while open),
/// lane by lane: the ramp F₀ + k·p, never negative, joined to 0 by a parabola over the force
/// band |F₀ + k·p| < W/2, W = k·w (C¹, and exactly the ramp once F₀ + k·p ≥ W/2), plus
/// (k₂ − k)·(p − t₂) beyond the solid travel t₂. Every branch is computed
/// and the taken one kept.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn stop_force<Q: Quad>(
    q: Q,
    p: Q::V,
    k: Q::V,
    preload: Q::V,
    w: Q::V,
    solid_stiffness: Q::V,
    solid_travel: Q::V,
) -> Q::V {
    let zero = q.splat(0.0);
    let x = q.add(preload, q.mul(k, p));
    let band = q.mul(k, w);
    let half = q.mul(q.splat(0.5), band);
    let above = q.le(half, x);
    let inside = q.lt(q.mul(q.splat(-0.5), band), x);
    // The parabola (and its division) only where a lane is in the band.
    let below = if q.any(q.and(inside, q.not(above))) {
        let rise = q.add(x, half);
        let parabola = q.div(q.mul(rise, rise), q.mul(q.splat(2.0), band));
        q.select(inside, parabola, zero)
    } else {
        zero
    };
    let ramp = q.select(above, x, below);
    let hard = q.select(
        q.lt(solid_travel, p),
        q.mul(q.sub(solid_stiffness, k), q.sub(p, solid_travel)),
        zero,
    );
    q.add(ramp, hard)
}

/// A body's displacement (or rate) and rotation (or angular rate), in every lane.
#[inline(always)]
fn body<Q: Quad>(q: Q, x: &[f64; DOF]) -> (V3<Q>, V3<Q>) {
    (
        [q.splat(x[0]), q.splat(x[1]), q.splat(x[2])],
        [q.splat(x[3]), q.splat(x[4]), q.splat(x[5])],
    )
}

/// Frame j's rotation relative to frame i as a small rotation ρ = (ρ_x, 0, ρ_z) (the cant
/// and heading differences; frames do not pitch against each other): (ρ_x, ρ_z) in every lane,
/// or `None` where ρ = 0 (on tangent and constant-curvature track without a cant ramp between
/// the two frames), where the terms in ρ vanish and are skipped.
type Turn<Q> = Option<(<Q as Quad>::V, <Q as Quad>::V)>;

/// The [`Turn`] of a pair's relative rotation.
#[inline(always)]
fn turn<Q: Quad>(q: Q, rotation: [f64; 3]) -> Turn<Q> {
    #[allow(clippy::float_cmp)] // exactly no rotation
    if rotation[0] == 0.0 && rotation[2] == 0.0 {
        None
    } else {
        Some((q.splat(rotation[0]), q.splat(rotation[2])))
    }
}

/// a + ρ × x: the cross product's terms in ρ_y = 0 left out (their products are zeros, so
/// the sums are the same but for the sign of a zero).
#[inline(always)]
fn plus_turned<Q: Quad>(q: Q, rotation: Turn<Q>, a: V3<Q>, x: V3<Q>) -> V3<Q> {
    match rotation {
        None => a,
        Some(rotation) => add3(q, a, turned(q, rotation, x)),
    }
}

/// ρ × x for ρ = (ρ_x, 0, ρ_z) ([`plus_turned`]).
#[inline(always)]
fn turned<Q: Quad>(q: Q, rotation: (Q::V, Q::V), x: V3<Q>) -> V3<Q> {
    [
        turned_c(q, rotation, x, 0),
        turned_c(q, rotation, x, 1),
        turned_c(q, rotation, x, 2),
    ]
}

/// Component `c` of ρ × x ([`turned`]): x's components other than `c` read.
#[inline(always)]
fn turned_c<Q: Quad>(q: Q, (rx, rz): (Q::V, Q::V), x: V3<Q>, c: usize) -> Q::V {
    match c {
        0 => q.sub(q.splat(0.0), q.mul(rz, x[1])),
        1 => q.sub(q.mul(rz, x[0]), q.mul(rx, x[2])),
        _ => q.mul(rx, x[1]),
    }
}

/// A vector in every lane.
#[inline(always)]
fn splat3<Q: Quad>(q: Q, x: [f64; 3]) -> V3<Q> {
    [q.splat(x[0]), q.splat(x[1]), q.splat(x[2])]
}

/// Each lane's deflection δ = r_j − r_i − (P_j − P_i) in body i's frame, from the bodies' seen
/// displacements (u, θ), the attachments' offsets a from the centres of gravity and frame j's
/// place relative to frame i (offset o, small rotation ρ):
/// ```text
/// δ = o + (u_j − u_i) + θ_j × a_j − θ_i × a_i + ρ × r_j,   r_j = p_j + u_j + θ_j × a_j
/// ```
/// (p_j the attachment's nominal place in frame j), written without the large nominal
/// coordinates so that nothing cancels; with the turns θ × a of both attachments and the
/// relative rotation, which the forces' application reuses.
#[inline(always)]
fn deflection<Q: Quad>(
    q: Q,
    b: &Batch,
    state_i: &[f64; DOF],
    state_j: &[f64; DOF],
    (offset, rotation): ([f64; 3], [f64; 3]),
) -> (V3<Q>, V3<Q>, V3<Q>, Turn<Q>) {
    let (ui, thi) = body(q, state_i);
    let (uj, thj) = body(q, state_j);
    let offset = splat3(q, offset);
    let rotation = turn(q, rotation);
    let (ai, aj, pj) = (load3(q, &b.ai), load3(q, &b.aj), load3(q, &b.pj));
    let turn_j = cross3(q, thj, aj);
    let turn_i = cross3(q, thi, ai);
    let moved_j = add3(q, uj, turn_j);
    let rj = add3(q, pj, moved_j);
    let delta = plus_turned(
        q,
        rotation,
        add3(q, offset, sub3(q, moved_j, add3(q, ui, turn_i))),
        rj,
    );
    (delta, turn_i, turn_j, rotation)
}

/// The lanes' [`deflection`] at the bodies' displacements `pos` (a state's first block, spin
/// slots as stored), with the relative frames of the last evaluation in `ws`.
#[inline(always)]
fn deflection_at<Q: Quad>(q: Q, b: &Batch, pos: &[f64], ws: &Workspace) -> V3<Q> {
    let state_i = super::body_state(pos, b.bi, b.wheelset_i);
    let state_j = super::body_state(pos, b.bj, b.wheelset_j);
    deflection(q, b, &state_i, &state_j, ws.relative[b.pair]).0
}

/// The deflection's rate, without the frames' own rates.
#[inline(always)]
fn rate<Q: Quad>(
    q: Q,
    vel: &[[f64; DOF]],
    b: &Batch,
    ai: V3<Q>,
    aj: V3<Q>,
    rotation: Turn<Q>,
) -> V3<Q> {
    let (vi, wi) = body(q, &vel[b.bi]);
    let (vj, wj) = body(q, &vel[b.bj]);
    let vri = add3(q, vi, cross3(q, wi, ai));
    let vrj = add3(q, vj, cross3(q, wj, aj));
    sub3(q, plus_turned(q, rotation, vrj, vrj), vri)
}

/// Component `a` of [`rate`] alone, computed as there (a 1-D friction element reads no other).
#[inline(always)]
fn rate_axis<Q: Quad>(
    q: Q,
    vel: &[[f64; DOF]],
    b: &Batch,
    ai: V3<Q>,
    aj: V3<Q>,
    rotation: Turn<Q>,
    a: usize,
) -> Q::V {
    let (vi, wi) = body(q, &vel[b.bi]);
    let (vj, wj) = body(q, &vel[b.bj]);
    let vri = q.add(vi[a], cross_c(q, wi, ai, a));
    let vrj = match rotation {
        None => q.add(vj[a], cross_c(q, wj, aj, a)),
        Some(rotation) => {
            // ρ × v_rj reads v_rj's components other than `a` (y for x and z; x and z for y).
            let zero = q.splat(0.0);
            let mut v = [zero; 3];
            for c in 0..3 {
                if c == a || (c == 1) != (a == 1) {
                    v[c] = q.add(vj[c], cross_c(q, wj, aj, c));
                }
            }
            q.add(v[a], turned_c(q, rotation, v, a))
        }
    };
    q.sub(vrj, vri)
}

/// The stick force k_s·(u − z) of slider `m` of each lane.
#[inline(always)]
fn trial<Q: Quad>(
    q: Q,
    stick: Q::V,
    u: Q::V,
    slider: &[f64],
    (offset, contiguous): (&[usize; LANES], bool),
    m: usize,
) -> Q::V {
    q.mul(stick, q.sub(u, sliders(q, slider, offset, contiguous, m)))
}

/// Slider `m` of each lane.
#[inline(always)]
fn sliders<Q: Quad>(
    q: Q,
    slider: &[f64],
    offset: &[usize; LANES],
    contiguous: bool,
    m: usize,
) -> Q::V {
    match slider.get(offset[0]..offset[0] + LANES) {
        Some(z) if contiguous => q.load(std::array::from_fn(|l| z[l])),
        _ => q.load(std::array::from_fn(|l| slider[offset[l] + m])),
    }
}

/// `v` where `on` holds, else 0.
#[inline(always)]
fn mask3<Q: Quad>(q: Q, on: Q::M, v: V3<Q>) -> V3<Q> {
    let zero = q.splat(0.0);
    [
        q.select(on, v[0], zero),
        q.select(on, v[1], zero),
        q.select(on, v[2], zero),
    ]
}

/// [`Model::all_batches`] on AVX2, for [`pulp::x86::V3::vectorize`]: a closure would be
/// compiled without the target features and could not inline the vector operations; this
/// `call`, always inlined, takes them from `vectorize`'s function.
#[cfg(target_arch = "x86_64")]
struct Avx2<'a> {
    model: &'a Model,
    v3: pulp::x86::V3,
    slider: &'a [f64],
    statics: bool,
    ws: &'a mut Workspace,
}

#[cfg(target_arch = "x86_64")]
impl pulp::NullaryFnOnce for Avx2<'_> {
    type Output = ();
    #[inline(always)]
    fn call(self) {
        self.model
            .all_batches(self.v3, self.slider, self.statics, self.ws);
    }
}

/// [`Model::all_projections`] on AVX2 (as [`Avx2`]).
#[cfg(target_arch = "x86_64")]
struct Avx2Projection<'a> {
    model: &'a Model,
    v3: pulp::x86::V3,
    pos: &'a [f64],
    slider: &'a mut [f64],
    ws: &'a Workspace,
}

#[cfg(target_arch = "x86_64")]
impl pulp::NullaryFnOnce for Avx2Projection<'_> {
    type Output = ();
    #[inline(always)]
    fn call(self) {
        self.model
            .all_projections(self.v3, self.pos, self.slider, self.ws);
    }
}

impl Model {
    /// Each lane's friction limit μN, N = max(0, N₀ + Σ c_k·(F_k − F_k,static))
    /// ([`Model::stick_slip`]: the same sum, link by link from −0).
    #[inline(always)]
    fn limit<Q: Quad>(
        &self,
        q: Q,
        friction: &Lanes,
        normal: &Lanes,
        links: &[Link],
        signals: &[f64],
    ) -> Q::V {
        if self.friction_stick {
            // Every element sticks: no limit.
            return q.splat(f64::INFINITY);
        }
        let zero = q.splat(0.0);
        let mut sum = q.splat(-0.0);
        for link in links {
            let signal = q.load(std::array::from_fn(|l| signals[link.k[l]]));
            let term = q.add(
                sum,
                q.mul(q.load(link.c), q.sub(signal, q.load(link.reference))),
            );
            sum = q.select(q.lt(zero, q.load(link.has)), term, sum);
        }
        // f64::max(x, 0): x where x > 0, else 0 (NaN included).
        let n = q.add(q.load(*normal), sum);
        q.mul(q.load(*friction), q.select(q.lt(zero, n), n, zero))
    }

    /// Every friction element's sliders set to its deflection at the bodies' displacements
    /// `pos` ([`Model::unload_sliders`]; once, after the statics: four scalars).
    pub(super) fn unload_batches(&self, pos: &[f64], slider: &mut [f64], ws: &Workspace) {
        let q = Portable;
        for b in &self.batches.friction {
            let Kind::Friction {
                axes, n, offset, ..
            } = &b.kind
            else {
                continue;
            };
            let delta = deflection_at(q, b, pos, ws);
            for m in 0..*n {
                let u = q.store(delta[axes[m]]);
                for l in 0..b.count {
                    slider[offset[l] + m] = u[l];
                }
            }
        }
    }

    /// The return mapping of every friction element ([`Model::project_sliders`]) at the bodies'
    /// displacements `pos`, with the loads and relative frames of the last evaluation in `ws`.
    pub(super) fn project_batches(&self, pos: &[f64], slider: &mut [f64], ws: &Workspace) {
        #[cfg(target_arch = "x86_64")]
        if let Some(v3) = raildyn_simd::v3() {
            v3.vectorize(Avx2Projection {
                model: self,
                v3,
                pos,
                slider,
                ws,
            });
            return;
        }
        self.all_projections(Portable, pos, slider, ws);
    }

    #[inline(always)]
    fn all_projections<Q: Quad>(&self, q: Q, pos: &[f64], slider: &mut [f64], ws: &Workspace) {
        let zero = q.splat(0.0);
        for b in &self.batches.friction {
            let Kind::Friction {
                axes,
                n,
                friction,
                normal,
                stick,
                links,
                offset,
                contiguous,
            } = &b.kind
            else {
                continue;
            };
            let delta = deflection_at(q, b, pos, ws);
            let limit = self.limit(q, friction, normal, links, &ws.signals);
            let stick = q.load(*stick);
            // `StickSlip::project`: the trial force on the first n axes, 0 beyond.
            let mut u = [zero; 2];
            let mut z = [zero; 2];
            let mut t = [zero; 2];
            for m in 0..*n {
                u[m] = delta[axes[m]];
                z[m] = sliders(q, slider, offset, *contiguous, m);
                t[m] = q.mul(stick, q.sub(u[m], z[m]));
            }
            let size = q.sqrt(q.add(q.mul(t[0], t[0]), q.mul(t[1], t[1])));
            let saturated = q.and(q.lt(limit, size), q.lt(zero, size));
            // Every lane sticking: its sliders stay (and the division is not needed).
            if !q.any(saturated) {
                continue;
            }
            let keep = q.div(limit, size);
            for m in 0..*n {
                let moved = q.sub(u[m], q.div(q.mul(t[m], keep), stick));
                let out = q.store(q.select(saturated, moved, z[m]));
                if *contiguous {
                    slider[offset[0]..offset[0] + LANES].copy_from_slice(&out);
                } else {
                    for l in 0..b.count {
                        slider[offset[l] + m] = out[l];
                    }
                }
            }
        }
    }

    /// Evaluates every batch (module docs): signals and slider rates into `ws`, forces and
    /// moments added to `ws.forces`; in `statics`, friction elements carry nothing.
    pub(super) fn batched_forces(&self, slider: &[f64], statics: bool, ws: &mut Workspace) {
        #[cfg(target_arch = "x86_64")]
        if let Some(v3) = raildyn_simd::v3() {
            v3.vectorize(Avx2 {
                model: self,
                v3,
                slider,
                statics,
                ws,
            });
            return;
        }
        self.all_batches(Portable, slider, statics, ws);
    }

    #[inline(always)]
    fn all_batches<Q: Quad>(&self, q: Q, slider: &[f64], statics: bool, ws: &mut Workspace) {
        for b in &self.batches.before {
            self.batch(q, b, slider, false, ws);
        }
        for b in &self.batches.linked {
            self.batch(q, b, slider, statics, ws);
        }
        if statics {
            for b in &self.batches.friction {
                for l in 0..b.count {
                    ws.signals[b.k[l]] = 0.0;
                }
            }
        } else {
            for b in &self.batches.friction {
                self.batch(q, b, slider, false, ws);
            }
        }
    }

    /// One batch: the deflection, the kind's law, the forces and moments on both bodies.
    #[inline(always)]
    #[allow(clippy::too_many_lines)]
    fn batch<Q: Quad>(&self, q: Q, b: &Batch, slider: &[f64], statics: bool, ws: &mut Workspace) {
        // (No closure calls the vector operations: a closure is compiled without the target
        // features of the function it is written in, and could not inline them.)
        let zero = q.splat(0.0);
        let (ai, aj) = (load3(q, &b.ai), load3(q, &b.aj));
        let (delta, turn_i, turn_j, rotation) = deflection(
            q,
            b,
            &ws.seen_pos[b.bi],
            &ws.seen_pos[b.bj],
            ws.relative[b.pair],
        );
        let mut slider_rates: Option<([usize; LANES], usize, [Lanes; 2], bool)> = None;
        let (force, signal, couple, test): Law<Q> = match &b.kind {
            Kind::Shear {
                shear,
                axial,
                free_length,
                unit,
                length,
                span,
            } => {
                let unit = load3(q, unit);
                let free_length = q.load(*free_length);
                let along = dot3(q, delta, unit);
                let length = q.sub(q.load(*length), along);
                let compression = q.select(
                    q.lt(length, free_length),
                    q.mul(q.load(*axial), q.sub(free_length, length)),
                    zero,
                );
                let across = sub3(q, delta, scale3(q, unit, along));
                let f = add3(
                    q,
                    [
                        q.mul(q.load(shear[0]), across[0]),
                        q.mul(q.load(shear[1]), across[1]),
                        zero,
                    ],
                    scale3(q, unit, compression),
                );
                let length_vector = sub3(q, load3(q, span), delta);
                let couple = scale3(q, cross3(q, length_vector, f), q.splat(-0.5));
                (f, compression, Some(couple), None)
            }
            Kind::Stop {
                axis,
                low,
                high,
                stiffness,
                preload,
                smoothing,
                solid_stiffness,
                solid_travel,
                links,
                rest,
            } => {
                let d = delta[*axis];
                let (k, w) = (q.load(*stiffness), q.load(*smoothing));
                let (k2, t2) = (q.load(*solid_stiffness), q.load(*solid_travel));
                let (positive, negative) = if links.is_empty() {
                    let f0 = q.load(*preload);
                    (
                        stop_force(q, q.sub(d, q.load(*high)), k, f0, w, k2, t2),
                        stop_force(q, q.sub(q.load(*low), d), k, f0, w, k2, t2),
                    )
                } else {
                    // A linked stop: preload F₀ + Σ c_k·F_k, penetration from the rest
                    // deflection (0 in the statics) on its one side (`ElementKind::Bumpstop`).
                    let mut f0 = q.load(*preload);
                    for link in links {
                        let signal = q.load(std::array::from_fn(|l| ws.signals[link.k[l]]));
                        let term = q.add(f0, q.mul(q.load(link.c), signal));
                        f0 = q.select(q.lt(zero, q.load(link.has)), term, f0);
                    }
                    let p = if statics {
                        zero
                    } else {
                        q.sub(d, q.load(*rest))
                    };
                    let infinity = q.splat(f64::INFINITY);
                    let on_high = q.lt(q.load(*high), infinity);
                    let pushed = stop_force(q, p, k, f0, w, k2, t2);
                    let pulled = stop_force(q, q.neg(p), k, f0, w, k2, t2);
                    (
                        q.select(on_high, pushed, zero),
                        q.select(on_high, zero, pulled),
                    )
                };
                let mut f = [zero; 3];
                f[*axis] = q.sub(positive, negative);
                (f, q.add(positive, negative), None, Some(f[*axis]))
            }
            Kind::Friction {
                axes,
                n,
                friction,
                normal,
                stick,
                links,
                offset,
                contiguous,
            } => {
                let limit = self.limit(q, friction, normal, links, &ws.signals);
                let place = (offset, *contiguous);
                let stick = q.load(*stick);
                let mut f = [zero; 3];
                if *n == 1 {
                    // `StickSlip::force` and `slider_rate` on one axis: |t| for √(t² + 0²).
                    let a = axes[0];
                    let t = trial(q, stick, delta[a], slider, place, 0);
                    let size = q.abs(t);
                    let saturated = q.and(q.lt(limit, size), q.lt(zero, size));
                    // The division only where a lane slips.
                    f[a] = if q.any(saturated) {
                        q.select(saturated, q.mul(t, q.div(limit, size)), t)
                    } else {
                        t
                    };
                    let rate = rate_axis(q, &ws.seen_vel, b, ai, aj, rotation, a);
                    let loading = q.and(
                        q.le(limit, size),
                        q.or(q.eq(size, zero), q.le(zero, q.mul(t, rate))),
                    );
                    let dz = q.store(q.select(loading, rate, zero));
                    slider_rates = Some((*offset, 1, [dz, [0.0; LANES]], *contiguous));
                    let size = q.abs(f[a]);
                    (f, size, None, Some(size))
                } else {
                    let rate = rate(q, &ws.seen_vel, b, ai, aj, rotation);
                    let t = [
                        trial(q, stick, delta[axes[0]], slider, place, 0),
                        trial(q, stick, delta[axes[1]], slider, place, 1),
                    ];
                    let size = q.sqrt(q.add(q.mul(t[0], t[0]), q.mul(t[1], t[1])));
                    let saturated = q.and(q.lt(limit, size), q.lt(zero, size));
                    let keep = q.div(limit, size);
                    let sizing = q.le(limit, size);
                    let mut dz = [[0.0; LANES]; 2];
                    for m in 0..2 {
                        let a = axes[m];
                        f[a] = q.select(saturated, q.mul(t[m], keep), t[m]);
                        let loading = q.and(
                            sizing,
                            q.or(q.eq(size, zero), q.le(zero, q.mul(t[m], rate[a]))),
                        );
                        dz[m] = q.store(q.select(loading, rate[a], zero));
                    }
                    slider_rates = Some((*offset, 2, dz, false));
                    let size = q.sqrt(dot3(q, f, f));
                    (f, size, None, Some(size))
                }
            }
            Kind::Spring {
                stiffness,
                damping,
                preload,
            } => {
                let rate = rate(q, &ws.seen_vel, b, ai, aj, rotation);
                let mut f = [zero; 3];
                for a in 0..3 {
                    f[a] = q.add(
                        q.add(
                            q.mul(q.load(stiffness[a]), delta[a]),
                            q.mul(q.load(damping[a]), rate[a]),
                        ),
                        q.load(preload[a]),
                    );
                }
                (f, f[2], None, None)
            }
        };
        // Every lane stored: an unused lane repeats lane 0's element and its value, bit for bit.
        let signal = q.store(signal);
        for (&k, &x) in b.k.iter().zip(&signal) {
            ws.signals[k] = x;
        }
        match slider_rates {
            Some((offset, _, [dz, _], true)) => {
                ws.slider_rates[offset[0]..offset[0] + LANES].copy_from_slice(&dz);
            }
            Some((offset, n, dz, false)) => {
                for (l, &at) in offset.iter().enumerate() {
                    for (m, dz) in dz.iter().enumerate().take(n) {
                        ws.slider_rates[at + m] = dz[l];
                    }
                }
            }
            None => {}
        }
        if let Some(record) = ws.element_forces.as_mut() {
            let f = [q.store(force[0]), q.store(force[1]), q.store(force[2])];
            for l in 0..b.count {
                record[b.k[l]] = [f[0][l], f[1][l], f[2][l]];
            }
        }
        // An open stop or an unloaded friction element (its value exactly 0) adds nothing; a
        // batch of them, nothing to compute. The lanes that add: used and not idle.
        let used = q.lt(zero, q.load(b.used));
        let on = match test {
            Some(t) => q.and(used, q.not(q.eq(t, zero))),
            None => used,
        };
        if !q.any(on) {
            return;
        }
        // The force on body j (frame i) and the moments about both centres of gravity, the
        // arms carried by the bodies' rotations (`turn_i`, `turn_j`).
        let arm_i = add3(q, ai, turn_i);
        let arm_j = add3(q, aj, turn_j);
        let fj = match rotation {
            Some(rotation) => sub3(q, turned(q, rotation, force), force),
            // ρ × f − f with ρ = 0.
            None => sub3(q, splat3(q, [0.0; 3]), force),
        };
        let (mi, mj) = match couple {
            Some(couple) => {
                let couple_j = match rotation {
                    Some(rotation) => sub3(q, couple, turned(q, rotation, couple)),
                    None => couple,
                };
                (
                    add3(q, cross3(q, arm_i, force), couple),
                    add3(q, cross3(q, arm_j, fj), couple_j),
                )
            }
            None => (cross3(q, arm_i, force), cross3(q, arm_j, fj)),
        };
        // The lanes' sums, idle and unused lanes left out, added to the two bodies (a
        // wheelset's spin slot takes no moment: its axleboxes do not spin).
        let (force, mi) = (mask3(q, on, force), mask3(q, on, mi));
        let (fj, mj) = (mask3(q, on, fj), mask3(q, on, mj));
        let first = q.sum4([force[0], force[1], force[2], mi[0]]);
        let second = q.sum4([mi[1], mi[2], fj[0], fj[1]]);
        let third = q.sum4([fj[2], mj[0], mj[1], mj[2]]);
        let total = &mut ws.forces[b.bi];
        for a in 0..4 {
            total[a] += first[a];
        }
        if !b.wheelset_i {
            total[4] += second[0];
        }
        total[5] += second[1];
        let total = &mut ws.forces[b.bj];
        total[0] += second[2];
        total[1] += second[3];
        total[2] += third[0];
        total[3] += third[1];
        if !b.wheelset_j {
            total[4] += third[2];
        }
        total[5] += third[3];
    }
}

#[cfg(all(test, target_arch = "x86_64"))]
mod tests {
    use super::*;
    use crate::file::{VehicleOptions, read};
    use crate::geometry::TrackGeometry;
    use crate::model::TrackInput;
    use proptest::prelude::*;
    use std::sync::OnceLock;

    /// The Shimms wagon (Lenoir links with a failed one, so that friction loads differ) in
    /// static equilibrium, and the freight paper's curve.
    fn setup() -> &'static (Model, Vec<f64>, TrackGeometry) {
        static SETUP: OnceLock<(Model, Vec<f64>, TrackGeometry)> = OnceLock::new();
        SETUP.get_or_init(|| {
            let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("../../fixtures/wagons/shimms-y21.toml");
            let options = VehicleOptions {
                lenoir_failure: Some("1L".to_owned()),
                ..VehicleOptions::default()
            };
            let mut vehicle = read(&path, &options).expect("the fixture reads");
            let statics =
                crate::run::static_equilibrium(&mut vehicle.model).expect("statics converge");
            let geometry = crate::model::test_curve();
            (vehicle.model, statics.state, geometry)
        })
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        /// The four lanes give the same bits in 256-bit vectors and in four scalars: every
        /// body's forces, every signal and slider rate, and the projected sliders, at states
        /// off the equilibrium (up to 3 mm, 3 mrad, 0.3 m/s, 0.3 rad/s; sliders up to 1 mm off)
        /// anywhere from the tangent into the transition and the curve (where the frames turn).
        #[test]
        fn vectors_and_scalars_give_the_same_bits(
            s in 40.0..280.0_f64,
            offsets in proptest::collection::vec(-1.0..1.0_f64, 200),
        ) {
            let Some(v3) = pulp::x86::V3::try_new() else {
                return Ok(()); // a machine without AVX2 runs the scalars only
            };
            let (model, rest, geometry) = setup();
            let nb = model.bodies().len();
            let mut state = rest.clone();
            for (i, x) in state.iter_mut().enumerate() {
                let o = offsets[i % offsets.len()];
                *x += if i < DOF * nb {
                    3e-3 * o
                } else if i < 2 * DOF * nb {
                    0.3 * o
                } else {
                    1e-3 * o
                };
            }
            let track = TrackInput {
                geometry,
                irregularities: None,
                speed: 25.0,
                fade_in: None,
            };
            let mut ws = model.workspace();
            model.forces(&track, s, &state, false, &mut ws).expect("on the tables");
            let slider = &state[2 * DOF * nb..];
            let (mut scalar, mut vector) = (ws.clone(), ws);
            model.all_batches(Portable, slider, false, &mut scalar);
            v3.vectorize(Avx2 { model, v3, slider, statics: false, ws: &mut vector });
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            let flat = |f: &[[f64; DOF]]| bits(&f.concat());
            prop_assert_eq!(flat(&scalar.forces), flat(&vector.forces));
            prop_assert_eq!(bits(&scalar.signals), bits(&vector.signals));
            prop_assert_eq!(bits(&scalar.slider_rates), bits(&vector.slider_rates));
            let pos = &state[..DOF * nb];
            let (mut z_scalar, mut z_vector) = (slider.to_vec(), slider.to_vec());
            model.all_projections(Portable, pos, &mut z_scalar, &scalar);
            v3.vectorize(Avx2Projection { model, v3, pos, slider: &mut z_vector, ws: &scalar });
            prop_assert_eq!(bits(&z_scalar), bits(&z_vector));
            // And the projection did something somewhere (sliders 1 mm off their stick range).
            prop_assert!(z_scalar.iter().zip(slider).any(|(a, b)| a.to_bits() != b.to_bits()));
        }
    }
}
