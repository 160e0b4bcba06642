//! The layout sampled for a run: curvature, its rate, cant angle, heading and plan position on a
//! fine grid, so that each right-hand side asks for every body's frame in O(1) instead of
//! integrating the plan (`Layout::position`) each time.
//!
//! # Interpolation
//! Curvature, its rate and the cant angle are linear between knots (exact for the curvature of
//! clothoids; the cant angle asin(D/2b₀) of a linear ramp is off by about 4·10⁻¹¹ rad; Bloss
//! shapes are cubic, an error below 3·10⁻⁴ of their change over a knot spacing of 0.1 m in a
//! 60 m transition). Heading and plan position are cubic Hermite with the
//! derivatives the layout gives (dθ/ds = κ, dx/ds = cos θ, dy/ds = sin θ): an error of order
//! κ'·h⁴, below 10⁻¹² m for the freight curve at h = 0.1 m.

use crate::error::{Result, SimulationError};
use raildyn_track::Layout;

/// Default knot spacing [m].
pub const KNOT_SPACING: f64 = 0.1;

/// One knot.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct Knot {
    curvature: f64,
    curvature_rate: f64,
    cant_angle: f64,
    heading: f64,
    /// sin and cos of the heading and of the cant angle.
    heading_trig: (f64, f64),
    cant_trig: (f64, f64),
    x: f64,
    y: f64,
}

/// The geometry of a body's frame at one distance.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FramePoint {
    /// Curvature κ [1/m].
    pub curvature: f64,
    /// dκ/ds [1/m²].
    pub curvature_rate: f64,
    /// Cant angle φ_t [rad].
    pub cant_angle: f64,
    /// Heading θ [rad].
    pub heading: f64,
    /// sin θ, cos θ [-].
    pub heading_trig: (f64, f64),
    /// sin φ_t, cos φ_t [-].
    pub cant_trig: (f64, f64),
    /// Plan position (x, y) [m].
    pub plan: (f64, f64),
}

/// A layout sampled on knots every `spacing` over its range.
#[derive(Debug, Clone, PartialEq)]
pub struct TrackGeometry {
    start: f64,
    spacing: f64,
    knots: Vec<Knot>,
}

impl TrackGeometry {
    /// Samples `layout` every `spacing` [m] (the last knot at its end).
    ///
    /// # Errors
    /// [`SimulationError::Invalid`] for a spacing that is not finite and > 0; the layout's
    /// errors.
    pub fn new(layout: &Layout, spacing: f64) -> Result<Self> {
        if !(spacing.is_finite() && spacing > 0.0) {
            return Err(SimulationError::Invalid {
                name: "track geometry knot spacing [m]",
                expected: "finite and > 0",
                value: spacing,
            });
        }
        let (start, end) = layout.range();
        #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
        let count = ((end - start) / spacing).ceil() as usize + 1;
        let mut knots = Vec::with_capacity(count);
        for i in 0..count {
            #[allow(clippy::cast_precision_loss)]
            let s = (start + spacing * i as f64).min(end);
            let g = layout.at(s)?;
            let (x, y) = layout.position(s)?;
            knots.push(Knot {
                curvature: g.curvature,
                curvature_rate: g.curvature_rate,
                cant_angle: g.cant_angle,
                heading: g.heading,
                heading_trig: g.heading.sin_cos(),
                cant_trig: g.cant_angle.sin_cos(),
                x,
                y,
            });
        }
        Ok(Self {
            start,
            spacing,
            knots,
        })
    }

    /// The covered range (start, end) [m].
    pub fn range(&self) -> (f64, f64) {
        #[allow(clippy::cast_precision_loss)]
        let end = self.start + self.spacing * (self.knots.len() - 1) as f64;
        (self.start, end)
    }

    /// The frame geometry at `s` [m] (module docs).
    ///
    /// # Errors
    /// [`SimulationError::Invalid`] outside the range (or NaN).
    #[inline]
    pub fn at(&self, s: f64) -> Result<FramePoint> {
        let u = (s - self.start) / self.spacing;
        #[allow(clippy::cast_precision_loss)]
        let last = (self.knots.len() - 1) as f64;
        if !(u >= 0.0 && u <= last) {
            return Err(SimulationError::Invalid {
                name: "distance of a body along the layout [m]",
                expected: "within the layout",
                value: s,
            });
        }
        let i = whole_and_fraction(u).0.min(self.knots.len() - 2);
        let t = fraction(u, i);
        let (a, b) = (&self.knots[i], &self.knots[i + 1]);
        let h = self.spacing;
        let lerp = |p: f64, q: f64| p + t * (q - p);
        // Cubic Hermite basis.
        let (t2, t3) = (t * t, t * t * t);
        let (h00, h10, h01, h11) = (
            2.0 * t3 - 3.0 * t2 + 1.0,
            t3 - 2.0 * t2 + t,
            -2.0 * t3 + 3.0 * t2,
            t3 - t2,
        );
        let hermite =
            |p0: f64, d0: f64, p1: f64, d1: f64| h00 * p0 + h10 * h * d0 + h01 * p1 + h11 * h * d1;
        let (sa, ca) = a.heading_trig;
        let (sb, cb) = b.heading_trig;
        let heading = hermite(a.heading, a.curvature, b.heading, b.curvature);
        let cant_angle = lerp(a.cant_angle, b.cant_angle);
        Ok(FramePoint {
            curvature: lerp(a.curvature, b.curvature),
            curvature_rate: lerp(a.curvature_rate, b.curvature_rate),
            cant_angle,
            heading,
            heading_trig: turned(a.heading_trig, heading - a.heading),
            cant_trig: turned(a.cant_trig, cant_angle - a.cant_angle),
            plan: (hermite(a.x, ca, b.x, cb), hermite(a.y, sa, b.y, sb)),
        })
    }
}

/// ⌊x⌋ as an index and the fraction x − ⌊x⌋ [-], for x ≥ 0 (not NaN; ⌊x⌋ saturates at
/// 2⁶³ − 1): the values of `x as usize` and `x - i as f64`, through i64, which x86-64 converts
/// in one instruction each way (u64 takes several).
#[inline]
pub(crate) fn whole_and_fraction(x: f64) -> (usize, f64) {
    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
    let i = x as i64 as usize;
    (i, fraction(x, i))
}

/// x − i [-] for an index i = ⌊x⌋ (or below it) of [`whole_and_fraction`].
#[inline]
pub(crate) fn fraction(x: f64, i: usize) -> f64 {
    #[allow(clippy::cast_possible_wrap, clippy::cast_precision_loss)]
    let whole = i as i64 as f64;
    x - whole
}

/// (sin, cos) of α + δ from those of α and a small δ (|δ| ≤ 10⁻³ rad between knots: the series
/// to δ⁴ is exact to 10⁻¹⁶).
#[inline]
fn turned((sin, cos): (f64, f64), delta: f64) -> (f64, f64) {
    let d2 = delta * delta;
    // d²/12 as (d²/6)/2: halving is exact, so one division gives both quotients' bits.
    let sixth = d2 / 6.0;
    let c = 1.0 - 0.5 * d2 * (1.0 - 0.5 * sixth);
    let s = delta * (1.0 - sixth);
    (sin * c + cos * s, cos * c - sin * s)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Against the layout's own queries along the freight paper's curve (tangent, clothoid,
    /// circle, clothoid, tangent), at points between knots: curvature and cant angle to 1e-12
    /// (linear pieces), heading to 1e-12 rad and plan position to 1e-9 m.
    #[test]
    fn the_sampled_layout_matches_the_layout() {
        let text = include_str!("../../../fixtures/track/freight-curve-r601.toml");
        let layout = Layout::from_toml_str(text, "freight-curve-r601.toml").unwrap();
        let g = TrackGeometry::new(&layout, KNOT_SPACING).unwrap();
        let (start, end) = layout.range();
        let mut s = start + 0.0137;
        while s < end {
            let exact = layout.at(s).unwrap();
            let (x, y) = layout.position(s).unwrap();
            let p = g.at(s).unwrap();
            assert!((p.curvature - exact.curvature).abs() < 1e-12, "{s}");
            // φ = asin(D/2b₀) is not linear in a linear ramp: h²/8·φ'' ≈ 4e-11 rad here.
            assert!((p.cant_angle - exact.cant_angle).abs() < 1e-10, "{s}");
            assert!(
                (p.heading - exact.heading).abs() < 1e-12,
                "{s}: {}",
                p.heading - exact.heading
            );
            assert!(
                (p.plan.0 - x).abs() < 1e-9 && (p.plan.1 - y).abs() < 1e-9,
                "{s}: {} {}",
                p.plan.0 - x,
                p.plan.1 - y
            );
            let (hs, hc) = p.heading.sin_cos();
            let (cs, cc) = p.cant_angle.sin_cos();
            assert!((p.heading_trig.0 - hs).abs() < 1e-15 && (p.heading_trig.1 - hc).abs() < 1e-15);
            assert!((p.cant_trig.0 - cs).abs() < 1e-15 && (p.cant_trig.1 - cc).abs() < 1e-15);
            s += 1.713;
        }
        assert!(g.at(end + 1.0).is_err() && g.at(f64::NAN).is_err());
    }
}
