//! The Iwnicki–Wickens bogie vehicle (paper §3, Fig. 4, eq. 1) built with the general assembler,
//! in four configurations.
//!
//! Coordinates, as in eq. (1): `y1 psi1 yb phib psib y2 psi2 yc phic psic y3 psi3 yd phid psid y4
//! psi4` (wheelset lateral and yaw; frame and body lateral, roll and yaw). x forward, y to the
//! left, z up; a rotation φ about x moves a point at height z laterally by −z·φ, a yaw ψ about z
//! moves a point at x laterally by x·ψ. Leading bogie b at x = +c, trailing d at −c; in a bogie
//! the leading wheelset at x = +h.
//!
//! # The 18 elements (rows of the compatibility matrix a, eq. 6)
//! Appendix 1 of the paper is missing from the text; this is our reading of Fig. 4b, with d₁ the
//! height of the frame's centre of mass above the primary lateral springs, d₂ the height of the
//! secondary lateral spring above the frame's centre of mass and d₃ the height of the body's
//! centre of mass above the secondary lateral spring:
//! ```text
//! per wheelset i at x = ±h in frame f:
//!   primary lateral   ε = y_i − (y_f ± h·ψ_f + d₁·φ_f)      k_y, d_y
//!   primary yaw       ε = ψ_i − ψ_f                          k_ψ, d_ψ
//!   primary roll      ε = φ_f                                k_φ, d_φ   (wheelsets do not roll)
//! per bogie frame f at x = ±c under the body c:
//!   secondary lateral ε = (y_f − d₂·φ_f) − (y_c ± c·ψ_c + d₃·φ_c)   k_yb, d_yb
//!   secondary yaw     ε = ψ_f − ψ_c                                  k_ψb, d_ψb
//!   secondary roll    ε = φ_f − φ_c                                  k_φb, d_φb
//! ```
//! Stiffness and damping values are per element (per wheelset in the primary, per bogie in the
//! secondary). A body coordinate that the configuration fixes is simply absent from the rows.

use crate::error::{Result, VehicleError};
use crate::model::{Coordinate, CreepWheelset, Element, LinearModel, Row};

/// Which bodies are free.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Configuration {
    /// Body and two bogies, four wheelsets: 17 coordinates (eq. 1).
    FullVehicle,
    /// One bogie under a body whose lateral motion is fixed (y_c = 0, paper §3.2), the body
    /// either clamped or pinned at its centre.
    RollerRig(BodyConstraint),
    /// One bogie whose frame is tied to ground through the secondary suspension.
    Bogie,
    /// One free wheelset: creep forces only.
    Wheelset,
}

/// How the roller rig holds the car body.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BodyConstraint {
    /// Body fixed: y_c = φ_c = ψ_c = 0 (7 coordinates).
    Clamped,
    /// Body pinned at its centre: free to roll and yaw, y_c = 0 (9 coordinates).
    Pinned,
}

/// Wheelset parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WheelsetParameters {
    /// Wheelset mass m [kg].
    pub mass: f64,
    /// Wheelset yaw moment of inertia I [kg·m²].
    pub yaw_inertia: f64,
    /// Rolling radius of the centred wheelset r₀ [m].
    pub rolling_radius: f64,
    /// Semi-distance between the contact points l [m].
    pub contact_semi_spacing: f64,
    /// Equivalent conicity λ [-].
    pub conicity: f64,
    /// Longitudinal creep coefficient f₁₁ [N].
    pub f11: f64,
    /// Lateral creep coefficient f₂₂ [N].
    pub f22: f64,
}

/// Bogie frame parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BogieParameters {
    /// Frame mass m_b [kg].
    pub mass: f64,
    /// Frame roll moment of inertia I_xb [kg·m²].
    pub roll_inertia: f64,
    /// Frame yaw moment of inertia I_zb [kg·m²].
    pub yaw_inertia: f64,
    /// Semi-distance between the wheelsets h [m].
    pub wheelset_semi_spacing: f64,
}

/// Car body parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyParameters {
    /// Body mass m_c [kg].
    pub mass: f64,
    /// Body roll moment of inertia I_xc [kg·m²].
    pub roll_inertia: f64,
    /// Body yaw moment of inertia I_zc [kg·m²].
    pub yaw_inertia: f64,
    /// Semi-distance between the bogie centres c [m].
    pub bogie_semi_spacing: f64,
}

/// One suspension stage: stiffness and damping per element.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Suspension {
    /// Lateral stiffness k_y [N/m].
    pub lateral_stiffness: f64,
    /// Yaw stiffness k_ψ [N·m/rad].
    pub yaw_stiffness: f64,
    /// Roll stiffness k_φ [N·m/rad].
    pub roll_stiffness: f64,
    /// Lateral damping d_y [N·s/m].
    pub lateral_damping: f64,
    /// Yaw damping d_ψ [N·m·s/rad].
    pub yaw_damping: f64,
    /// Roll damping d_φ [N·m·s/rad].
    pub roll_damping: f64,
}

/// Everything that defines the bogie vehicle of the paper, in SI.
#[derive(Debug, Clone, PartialEq)]
pub struct VehicleParameters {
    /// A name for reports.
    pub name: String,
    /// The configuration.
    pub configuration: Configuration,
    /// Wheelsets (all four alike).
    pub wheelset: WheelsetParameters,
    /// Bogie frames (both alike).
    pub bogie: BogieParameters,
    /// Car body.
    pub body: BodyParameters,
    /// Primary suspension (wheelset–frame), per wheelset.
    pub primary: Suspension,
    /// Height d₁ of the frame's centre of mass above the primary lateral springs [m].
    pub primary_height: f64,
    /// Secondary suspension (frame–body), per bogie.
    pub secondary: Suspension,
    /// Height d₂ of the secondary lateral spring above the frame's centre of mass [m].
    pub secondary_frame_height: f64,
    /// Height d₃ of the body's centre of mass above the secondary lateral spring [m].
    pub secondary_body_height: f64,
}

struct Builder {
    coordinates: Vec<Coordinate>,
    elements: Vec<Element>,
    wheelsets: Vec<CreepWheelset>,
}

impl Builder {
    fn coordinate(&mut self, name: &str, inertia: f64) -> usize {
        self.coordinates.push(Coordinate {
            name: name.to_owned(),
            inertia,
        });
        self.coordinates.len() - 1
    }

    fn element(&mut self, name: String, strain: Row, stiffness: f64, damping: f64) {
        self.elements.push(Element {
            name,
            strain,
            stiffness,
            damping,
        });
    }
}

/// The coordinates of one bogie frame.
#[derive(Clone, Copy)]
struct Frame {
    y: usize,
    phi: usize,
    psi: usize,
}

/// The free coordinates of the body (none when it is fixed).
#[derive(Clone, Copy, Default)]
struct Body {
    y: Option<usize>,
    phi: Option<usize>,
    psi: Option<usize>,
}

impl VehicleParameters {
    /// Build the linear model of this vehicle.
    ///
    /// # Errors
    /// [`VehicleError::InvalidParameter`] naming the element or coordinate when a value is
    /// non-physical (the file layer reports it earlier under its key).
    pub fn model(&self) -> Result<LinearModel> {
        let mut b = Builder {
            coordinates: Vec::new(),
            elements: Vec::new(),
            wheelsets: Vec::new(),
        };
        let w = &self.wheelset;
        let wheelset = |b: &mut Builder, i: usize| -> (usize, usize) {
            let y = b.coordinate(&format!("y{i}"), w.mass);
            let psi = b.coordinate(&format!("psi{i}"), w.yaw_inertia);
            b.wheelsets.push(CreepWheelset {
                name: format!("wheelset {i}"),
                lateral: vec![(y, 1.0)],
                yaw: vec![(psi, 1.0)],
                f11: w.f11,
                f22: w.f22,
                conicity: w.conicity,
                rolling_radius: w.rolling_radius,
                contact_semi_spacing: w.contact_semi_spacing,
            });
            (y, psi)
        };
        let frame = |b: &mut Builder, tag: &str| -> Frame {
            Frame {
                y: b.coordinate(&format!("y{tag}"), self.bogie.mass),
                phi: b.coordinate(&format!("phi{tag}"), self.bogie.roll_inertia),
                psi: b.coordinate(&format!("psi{tag}"), self.bogie.yaw_inertia),
            }
        };
        let primary = |b: &mut Builder, i: usize, ws: (usize, usize), f: Frame, x: f64| {
            let p = &self.primary;
            let d1 = self.primary_height;
            b.element(
                format!("primary lateral {i}"),
                vec![(ws.0, 1.0), (f.y, -1.0), (f.psi, -x), (f.phi, -d1)],
                p.lateral_stiffness,
                p.lateral_damping,
            );
            b.element(
                format!("primary yaw {i}"),
                vec![(ws.1, 1.0), (f.psi, -1.0)],
                p.yaw_stiffness,
                p.yaw_damping,
            );
            b.element(
                format!("primary roll {i}"),
                vec![(f.phi, 1.0)],
                p.roll_stiffness,
                p.roll_damping,
            );
        };
        let secondary = |b: &mut Builder, tag: &str, f: Frame, body: Body, x: f64| {
            let s = &self.secondary;
            let (d2, d3) = (self.secondary_frame_height, self.secondary_body_height);
            let mut lateral = vec![(f.y, 1.0), (f.phi, -d2)];
            lateral.extend(body.y.map(|i| (i, -1.0)));
            lateral.extend(body.psi.map(|i| (i, -x)));
            lateral.extend(body.phi.map(|i| (i, -d3)));
            b.element(
                format!("secondary lateral {tag}"),
                lateral,
                s.lateral_stiffness,
                s.lateral_damping,
            );
            let mut yaw = vec![(f.psi, 1.0)];
            yaw.extend(body.psi.map(|i| (i, -1.0)));
            b.element(
                format!("secondary yaw {tag}"),
                yaw,
                s.yaw_stiffness,
                s.yaw_damping,
            );
            let mut roll = vec![(f.phi, 1.0)];
            roll.extend(body.phi.map(|i| (i, -1.0)));
            b.element(
                format!("secondary roll {tag}"),
                roll,
                s.roll_stiffness,
                s.roll_damping,
            );
        };
        let (h, c) = (
            self.bogie.wheelset_semi_spacing,
            self.body.bogie_semi_spacing,
        );
        match self.configuration {
            Configuration::Wheelset => {
                wheelset(&mut b, 1);
            }
            Configuration::Bogie | Configuration::RollerRig(_) => {
                let w1 = wheelset(&mut b, 1);
                let fb = frame(&mut b, "b");
                let w2 = wheelset(&mut b, 2);
                let body = match self.configuration {
                    Configuration::RollerRig(BodyConstraint::Pinned) => Body {
                        y: None,
                        phi: Some(b.coordinate("phic", self.body.roll_inertia)),
                        psi: Some(b.coordinate("psic", self.body.yaw_inertia)),
                    },
                    _ => Body::default(),
                };
                primary(&mut b, 1, w1, fb, h);
                primary(&mut b, 2, w2, fb, -h);
                // In the bogie configuration the frame is tied to ground; in the rig, to the
                // body's centre (x = 0 relative to the pin): the leading bogie stands at +c.
                let x = if matches!(self.configuration, Configuration::Bogie) {
                    0.0
                } else {
                    c
                };
                secondary(&mut b, "b", fb, body, x);
            }
            Configuration::FullVehicle => {
                let w1 = wheelset(&mut b, 1);
                let fb = frame(&mut b, "b");
                let w2 = wheelset(&mut b, 2);
                let body = Body {
                    y: Some(b.coordinate("yc", self.body.mass)),
                    phi: Some(b.coordinate("phic", self.body.roll_inertia)),
                    psi: Some(b.coordinate("psic", self.body.yaw_inertia)),
                };
                let w3 = wheelset(&mut b, 3);
                let fd = frame(&mut b, "d");
                let w4 = wheelset(&mut b, 4);
                primary(&mut b, 1, w1, fb, h);
                primary(&mut b, 2, w2, fb, -h);
                primary(&mut b, 3, w3, fd, h);
                primary(&mut b, 4, w4, fd, -h);
                secondary(&mut b, "b", fb, body, c);
                secondary(&mut b, "d", fd, body, -c);
            }
        }
        LinearModel::new(b.coordinates, b.elements, b.wheelsets)
    }
}

/// Rejects a non-positive value under its file key.
pub(crate) fn require_positive(key: &str, value: f64) -> Result<()> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(VehicleError::InvalidParameter {
            key: key.to_owned(),
            requirement: "finite and > 0",
            value,
        })
    }
}

/// Rejects a negative value under its file key.
pub(crate) fn require_non_negative(key: &str, value: f64) -> Result<()> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(VehicleError::InvalidParameter {
            key: key.to_owned(),
            requirement: "finite and >= 0",
            value,
        })
    }
}

/// Rejects a non-finite value under its file key.
pub(crate) fn require_finite(key: &str, value: f64) -> Result<()> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(VehicleError::InvalidParameter {
            key: key.to_owned(),
            requirement: "finite",
            value,
        })
    }
}
