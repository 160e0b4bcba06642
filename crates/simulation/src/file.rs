//! Vehicles as data: the TOML vehicle file.
//!
//! ```toml
//! name = "…"
//! assessed_wheelsets = ["wheelset-5", …]   # optional: the assessed wagon's (all by default)
//! [contact]                      # the wheel–rail pair (defaults in brackets)
//! wheel = "s1002"                # the analytic S1002 (EN 13715), or "cone:λ" (a cone of slope λ)
//! rail = "54E1"                  # 60E1, 54E1 or 60E2 (EN 13674-1)
//! inclination = "1:20"           # or "1:40", "none"
//! gauge_mm = 1668
//! flange_back_mm = 1598
//! wheel_radius_m = 0.46
//! friction = 0.36                # wheel–rail μ
//! creep_law = "shen-hedrick-elkins"   # or "kalker-linear", "polach"
//! youngs_modulus_gpa = 210       # [210]
//! poisson_ratio = 0.28           # [0.28]
//! table_mm = [-20, 35, 0.05]     # outward displacements covered and spacing [[-20, 35, 0.05]]
//! rigid_track = false            # [false]: rails on massless springs and dampers, per wheel:
//! track_vertical_kn_per_mm = 100 # [100], and track_vertical_kns_per_m [100]
//! track_lateral_kn_per_mm = 50   # [50], and track_lateral_kns_per_m [50]
//!
//! [[body]]
//! name = "body"
//! kind = "rigid"                 # or "wheelset"
//! mass_kg = 14100
//! inertia_kgm2 = [15900, 204500, 207300]   # roll, pitch (a wheelset's spin), yaw
//! position_m = [0, 0, 1.541]     # x forward, y left, z above rail
//! rigid_to = "body"              # optional: merged into that body (the coils)
//! cargo = true                   # optional: moved by the cargo offset
//!
//! [[element]]
//! kind = "shear-spring"          # spring-damper, shear-spring, bumpstop, friction,
//!                                # rotational-spring, anchor
//! name = "tare 1L outer"         # unique
//! from = "frame-1"               # body i
//! to = "wheelset-1"              # body j
//! from_m = [4.815, 1.085, 0.544] # P_i, vehicle coordinates
//! to_m = [4.815, 1.085, 0.326]   # P_j [from_m]
//! tags = ["lenoir:1L"]           # optional: removed by a Lenoir-link failure at W1L
//! ```
//! Keys per kind (the unit is in the name, converted once to SI):
//!
//! | kind | keys |
//! | --- | --- |
//! | `spring-damper` | `stiffness_kn_per_m` [3], `damping_kns_per_m` [3] (0), `preload_kn` [3] (0) |
//! | `shear-spring` | `shear_kn_per_m` [2], `axial_kn_per_m`, `free_length_m` |
//! | `bumpstop` | `axis` (x, y, z), `clearance_mm` [minus, plus] (−1 for none on that side), `stiffness_kn_per_m`, `preload_kn` (0), `smoothing_mm` (0.1), `solid_kn_per_m` and `solid_travel_mm` (none), `links` = [{ element, coefficient }] (none: a linked stop, one-sided, whose preload is `preload_kn` + Σ coefficient × the element's force and whose stiffness acts from the static state: the Lenoir pusher) |
//! | `friction` | `axes` ([\"z\"] or two), `friction`, `normal_kn`, `stick_kn_per_m` (50 000), `links` = [{ element, coefficient }] |
//! | `rotational-spring` | `stiffness_knm_per_rad` [3] (roll, pitch, yaw), `damping_knms_per_rad` [3] (0) |
//! | `anchor` | `stiffness_kn_per_m`, `damping_kns_per_m` (0): `from` only |
//!
//! Every value is checked; an error names the body or element and the key.
//!
//! # Overrides
//! `contact.KEY=V`, `body.NAME.KEY=V`, `element.NAME.KEY=V`; `KEY[i]=V` for one entry of an
//! array (0-based). Values in the file's units.

use crate::creep::CreepModel;
use crate::error::{Result, SimulationError};
use crate::model::{Axis, Body, Contact, Element, ElementKind, Model};
use crate::wheel_rail::{TableSpec, TrackSupport, WheelRailTable};
use raildyn_contact::creep::CreepLaw;
use raildyn_contact::material::{ElasticMaterial, combined};
use raildyn_contact::profile::{Inclination, RailHead, conical_wheel, rail_head, s1002_wheel};
use serde::Deserialize;

/// How a study modifies a vehicle file's wagon.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct VehicleOptions {
    /// Lateral offset of the cargo bodies' centre of gravity (+ left) [m].
    pub cargo_offset: f64,
    /// Lenoir-link failure at a wheel (`1L` … `4R`, optional `W`): elements tagged
    /// `lenoir:<wheel>` are removed.
    pub lenoir_failure: Option<String>,
    /// Braking torque per wheelset [N·m].
    pub braking_torque: f64,
    /// Overrides (module docs): (path, value).
    pub overrides: Vec<(String, f64)>,
}

/// A vehicle read from a file.
#[derive(Debug, Clone)]
pub struct Vehicle {
    /// Its name.
    pub name: String,
    /// The model.
    pub model: Model,
    /// Elements removed by the options (names).
    pub removed: Vec<String>,
    /// The assessed wagon's wheelsets, as positions in `model.wheelsets` (leading first): the
    /// file's `assessed_wheelsets` (names), or every wheelset. Its wheels are numbered 1, 2, …
    /// in this order.
    pub assessed: Vec<usize>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FileRoot {
    name: String,
    #[serde(default)]
    source: Option<String>,
    #[serde(default)]
    notes: Option<String>,
    contact: FileContact,
    #[serde(default)]
    assessed_wheelsets: Vec<String>,
    body: Vec<FileBody>,
    #[serde(default)]
    element: Vec<FileElement>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FileContact {
    wheel: String,
    rail: String,
    inclination: String,
    gauge_mm: f64,
    flange_back_mm: f64,
    wheel_radius_m: f64,
    friction: f64,
    #[serde(default = "default_law")]
    creep_law: String,
    #[serde(default = "default_modulus")]
    youngs_modulus_gpa: f64,
    #[serde(default = "default_poisson")]
    poisson_ratio: f64,
    #[serde(default = "default_table")]
    table_mm: [f64; 3],
    #[serde(default)]
    rigid_track: bool,
    #[serde(default = "default_track_vertical")]
    track_vertical_kn_per_mm: f64,
    #[serde(default = "default_track_vertical")]
    track_vertical_kns_per_m: f64,
    #[serde(default = "default_track_lateral")]
    track_lateral_kn_per_mm: f64,
    #[serde(default = "default_track_lateral")]
    track_lateral_kns_per_m: f64,
}

/// Default support of a rail under one wheel, vertical: 100 kN/mm and 100 kN·s/m (ballasted
/// track with pads, the order of magnitude of Knothe & Grassie, *Modelling of railway track and
/// vehicle/track interaction at high frequencies*, VSD 22 (1993) [not re-read]; the freight
/// paper's VAMPIRE defaults are not printed).
fn default_track_vertical() -> f64 {
    100.0
}
/// Default lateral support: half the vertical (same source, an assumption).
fn default_track_lateral() -> f64 {
    50.0
}

fn default_law() -> String {
    "shen-hedrick-elkins".to_owned()
}
fn default_modulus() -> f64 {
    210.0
}
fn default_poisson() -> f64 {
    0.28
}
fn default_table() -> [f64; 3] {
    [-20.0, 35.0, 0.05]
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FileBody {
    name: String,
    #[serde(default)]
    kind: Option<String>,
    mass_kg: f64,
    inertia_kgm2: [f64; 3],
    position_m: [f64; 3],
    #[serde(default)]
    rigid_to: Option<String>,
    #[serde(default)]
    cargo: bool,
    #[serde(default)]
    note: Option<String>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FileLink {
    element: String,
    coefficient: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FileElement {
    kind: String,
    name: String,
    from: String,
    #[serde(default)]
    to: Option<String>,
    from_m: [f64; 3],
    #[serde(default)]
    to_m: Option<[f64; 3]>,
    #[serde(default)]
    tags: Vec<String>,
    #[serde(default)]
    note: Option<String>,
    #[serde(default)]
    stiffness_kn_per_m: Option<toml::Value>,
    #[serde(default)]
    damping_kns_per_m: Option<toml::Value>,
    #[serde(default)]
    preload_kn: Option<toml::Value>,
    #[serde(default)]
    stiffness_knm_per_rad: Option<toml::Value>,
    #[serde(default)]
    damping_knms_per_rad: Option<toml::Value>,
    #[serde(default)]
    shear_kn_per_m: Option<[f64; 2]>,
    #[serde(default)]
    axial_kn_per_m: Option<f64>,
    #[serde(default)]
    free_length_m: Option<f64>,
    #[serde(default)]
    axis: Option<String>,
    #[serde(default)]
    clearance_mm: Option<[f64; 2]>,
    #[serde(default)]
    smoothing_mm: Option<f64>,
    #[serde(default)]
    solid_kn_per_m: Option<f64>,
    #[serde(default)]
    solid_travel_mm: Option<f64>,
    #[serde(default)]
    axes: Option<Vec<String>>,
    #[serde(default)]
    friction: Option<f64>,
    #[serde(default)]
    normal_kn: Option<f64>,
    #[serde(default)]
    stick_kn_per_m: Option<f64>,
    #[serde(default)]
    links: Vec<FileLink>,
}

/// Parses an override `PATH=VALUE` (module docs).
///
/// # Errors
/// [`SimulationError::InvalidItem`] for a text without `=` or a value that is not a number.
pub fn parse_override(text: &str) -> Result<(String, f64)> {
    let bad = || SimulationError::InvalidItem {
        item: "override".to_owned(),
        key: text.to_owned(),
        expected:
            "PATH=VALUE (contact.KEY, body.NAME.KEY or element.NAME.KEY; KEY[i] for an array entry)"
                .to_owned(),
        value: text.to_owned(),
    };
    let (path, value) = text.split_once('=').ok_or_else(bad)?;
    let value: f64 = value.trim().parse().map_err(|_| bad())?;
    Ok((path.trim().to_owned(), value))
}

/// Applies one override to the parsed file.
fn apply_override(root: &mut toml::Table, path: &str, value: f64) -> Result<()> {
    let unknown = |what: &str| SimulationError::InvalidItem {
        item: "override".to_owned(),
        key: path.to_owned(),
        expected: what.to_owned(),
        value: value.to_string(),
    };
    let parts: Vec<&str> = path.split('.').collect();
    let (table, key): (&mut toml::Table, &str) = match parts.as_slice() {
        ["contact", key] => (
            root.get_mut("contact")
                .and_then(toml::Value::as_table_mut)
                .ok_or_else(|| unknown("a [contact] table in the file"))?,
            key,
        ),
        [section @ ("body" | "element"), name, key] => {
            let list = root
                .get_mut(*section)
                .and_then(toml::Value::as_array_mut)
                .ok_or_else(|| unknown("a body or element list in the file"))?;
            let item = list
                .iter_mut()
                .filter_map(toml::Value::as_table_mut)
                .find(|t| t.get("name").and_then(toml::Value::as_str) == Some(*name))
                .ok_or_else(|| unknown(&format!("the name of a {section} of the file")))?;
            (item, key)
        }
        _ => return Err(unknown("contact.KEY, body.NAME.KEY or element.NAME.KEY")),
    };
    let number = toml::Value::Float(value);
    if let Some((key, index)) = key.strip_suffix(']').and_then(|k| k.split_once('[')) {
        let i: usize = index
            .parse()
            .map_err(|_| unknown("KEY[i] with i a whole number"))?;
        // An array the file leaves at its default is overridden entry by entry from the
        // default (contact.table_mm).
        if !table.contains_key(key)
            && let Some(default) = default_array(parts[0], key)
        {
            table.insert(
                key.to_owned(),
                toml::Value::Array(default.iter().map(|&v| toml::Value::Float(v)).collect()),
            );
        }
        let array = table
            .get_mut(key)
            .and_then(toml::Value::as_array_mut)
            .ok_or_else(|| unknown("an array key of that item"))?;
        let slot = array
            .get_mut(i)
            .ok_or_else(|| unknown("an index inside the array"))?;
        *slot = number;
    } else {
        table.insert(key.to_owned(), number);
    }
    Ok(())
}

/// The default of an array key that a file may leave out, for an override of one of its
/// entries: `contact.table_mm`.
fn default_array(section: &str, key: &str) -> Option<Vec<f64>> {
    match (section, key) {
        ("contact", "table_mm") => Some(default_table().to_vec()),
        _ => None,
    }
}

/// Reads a vehicle from TOML text (`file` names it in errors) with `options` (module docs).
///
/// # Errors
/// [`SimulationError::File`] for malformed TOML or unknown keys (with line and column);
/// [`SimulationError::InvalidItem`] naming the body or element and key of a bad value, an
/// unknown body, element or link name, or a duplicate name; the contact tables' errors.
pub fn parse(text: &str, file: &str, options: &VehicleOptions) -> Result<Vehicle> {
    let file_error = |message: String| SimulationError::File {
        file: file.to_owned(),
        message,
    };
    let mut table: toml::Table = text
        .parse()
        .map_err(|e: toml::de::Error| file_error(e.to_string()))?;
    for (path, value) in &options.overrides {
        apply_override(&mut table, path, *value)?;
    }
    let root: FileRoot = FileRoot::deserialize(table).map_err(|e| file_error(e.to_string()))?;
    let _ = (&root.source, &root.notes);
    let item_error =
        |item: String, key: &str, expected: &str, value: String| SimulationError::InvalidItem {
            item,
            key: key.to_owned(),
            expected: expected.to_owned(),
            value,
        };
    // Bodies: cargo offset, then merging.
    let mut names: Vec<String> = Vec::new();
    for b in &root.body {
        if names.contains(&b.name) {
            return Err(item_error(
                format!("body \"{}\"", b.name),
                "name",
                "unique",
                b.name.clone(),
            ));
        }
        names.push(b.name.clone());
        let _ = &b.note;
    }
    let mut bodies: Vec<Body> = Vec::new();
    let mut index_of: Vec<(String, usize)> = Vec::new();
    for b in root.body.iter().filter(|b| b.rigid_to.is_none()) {
        let wheelset = match b.kind.as_deref() {
            None | Some("rigid") => false,
            Some("wheelset") => true,
            Some(other) => {
                return Err(item_error(
                    format!("body \"{}\"", b.name),
                    "kind",
                    "rigid or wheelset",
                    other.to_owned(),
                ));
            }
        };
        let mut position = b.position_m;
        if b.cargo {
            position[1] += options.cargo_offset;
        }
        index_of.push((b.name.clone(), bodies.len()));
        bodies.push(Body {
            name: b.name.clone(),
            mass: b.mass_kg,
            inertia: b.inertia_kgm2,
            position,
            wheelset,
        });
    }
    // Rigidly attached bodies merged into their hosts (parallel axes, principal axes kept).
    for b in root.body.iter().filter(|b| b.rigid_to.is_some()) {
        let host_name = b.rigid_to.as_deref().unwrap_or_default();
        let host = index_of
            .iter()
            .find(|(n, _)| n == host_name)
            .map(|&(_, i)| i)
            .ok_or_else(|| {
                item_error(
                    format!("body \"{}\"", b.name),
                    "rigid_to",
                    "a body of the file that is not itself attached",
                    host_name.to_owned(),
                )
            })?;
        if !(b.mass_kg.is_finite() && b.mass_kg > 0.0) {
            return Err(item_error(
                format!("body \"{}\"", b.name),
                "mass_kg",
                "finite and > 0",
                b.mass_kg.to_string(),
            ));
        }
        let mut p = b.position_m;
        if b.cargo {
            p[1] += options.cargo_offset;
        }
        let h = &mut bodies[host];
        let (m1, m2) = (h.mass, b.mass_kg);
        let m = m1 + m2;
        let c: [f64; 3] = std::array::from_fn(|k| (m1 * h.position[k] + m2 * p[k]) / m);
        let d1: [f64; 3] = std::array::from_fn(|k| h.position[k] - c[k]);
        let d2: [f64; 3] = std::array::from_fn(|k| p[k] - c[k]);
        let parallel = |d: [f64; 3], mass: f64| {
            [
                mass * (d[1] * d[1] + d[2] * d[2]),
                mass * (d[0] * d[0] + d[2] * d[2]),
                mass * (d[0] * d[0] + d[1] * d[1]),
            ]
        };
        let (p1, p2) = (parallel(d1, m1), parallel(d2, m2));
        h.inertia = std::array::from_fn(|k| h.inertia[k] + b.inertia_kgm2[k] + p1[k] + p2[k]);
        h.mass = m;
        h.position = c;
        index_of.push((b.name.clone(), host));
    }
    let body_index = |item: &str, key: &str, name: &str| {
        index_of
            .iter()
            .find(|(n, _)| n == name)
            .map(|&(_, i)| i)
            .ok_or_else(|| item_error(item.to_owned(), key, "a body of the file", name.to_owned()))
    };
    // Elements, less those the Lenoir failure removes.
    let failure = match &options.lenoir_failure {
        None => None,
        Some(w) => {
            let w = w.trim_start_matches(['W', 'w']).to_ascii_uppercase();
            let ok = w.len() == 2
                && w.as_bytes()[0].is_ascii_digit()
                && matches!(w.as_bytes()[1], b'L' | b'R');
            if !ok {
                return Err(SimulationError::InvalidItem {
                    item: "Lenoir-link failure".to_owned(),
                    key: "wheel".to_owned(),
                    expected: "a wheel W1L … W4R".to_owned(),
                    value: w,
                });
            }
            Some(format!("lenoir:{w}"))
        }
    };
    let kept: Vec<&FileElement> = root
        .element
        .iter()
        .filter(|e| failure.as_ref().is_none_or(|tag| !e.tags.contains(tag)))
        .collect();
    let removed: Vec<String> = root
        .element
        .iter()
        .filter(|e| failure.as_ref().is_some_and(|tag| e.tags.contains(tag)))
        .map(|e| e.name.clone())
        .collect();
    if let Some(tag) = &failure
        && removed.is_empty()
    {
        return Err(SimulationError::InvalidItem {
            item: "Lenoir-link failure".to_owned(),
            key: "wheel".to_owned(),
            expected: format!("a wheel whose elements carry the tag {tag} in the file"),
            value: options.lenoir_failure.clone().unwrap_or_default(),
        });
    }
    let mut element_names: Vec<&str> = Vec::new();
    for e in &root.element {
        if element_names.contains(&e.name.as_str()) {
            return Err(item_error(
                format!("element \"{}\"", e.name),
                "name",
                "unique",
                e.name.clone(),
            ));
        }
        element_names.push(&e.name);
    }
    // An element's load links as (element index, coefficient); a link to an element the failure
    // removed is dropped with it.
    let links_of = |links: &[FileLink], item: &str| -> Result<Vec<(usize, f64)>> {
        let mut out = Vec::new();
        for link in links {
            if removed.contains(&link.element) {
                continue;
            }
            let l = kept
                .iter()
                .position(|k| k.name == link.element)
                .ok_or_else(|| {
                    item_error(
                        item.to_owned(),
                        "links.element",
                        "an element of the file",
                        link.element.clone(),
                    )
                })?;
            out.push((l, link.coefficient));
        }
        Ok(out)
    };
    let mut elements = Vec::with_capacity(kept.len());
    for (index, e) in kept.iter().enumerate() {
        let item = format!("element {index} \"{}\"", e.name);
        let bi = body_index(&item, "from", &e.from)?;
        let bj = match &e.to {
            Some(to) => body_index(&item, "to", to)?,
            None if e.kind == "anchor" => bi,
            None => {
                return Err(item_error(
                    item,
                    "to",
                    "a body (every kind but anchor joins two)",
                    "missing".to_owned(),
                ));
            }
        };
        if bi == bj && e.kind != "anchor" {
            return Err(item_error(
                item,
                "to",
                "a body other than `from`",
                e.to.clone().unwrap_or_default(),
            ));
        }
        let need = |key: &str, v: Option<f64>| {
            v.ok_or_else(|| item_error(item.clone(), key, "given", "missing".to_owned()))
        };
        let triple =
            |key: &str, v: &Option<toml::Value>, default: Option<f64>| -> Result<[f64; 3]> {
                match v {
                    None => default.map(|d| [d; 3]).ok_or_else(|| {
                        item_error(item.clone(), key, "given", "missing".to_owned())
                    }),
                    Some(toml::Value::Array(a)) if a.len() == 3 => {
                        let mut out = [0.0; 3];
                        for (k, x) in a.iter().enumerate() {
                            out[k] = x
                                .as_float()
                                .or_else(|| x.as_integer().map(|i| i as f64))
                                .ok_or_else(|| {
                                    item_error(item.clone(), key, "three numbers", x.to_string())
                                })?;
                        }
                        Ok(out)
                    }
                    Some(toml::Value::Float(x)) => Ok([*x; 3]),
                    Some(toml::Value::Integer(x)) => Ok([*x as f64; 3]),
                    Some(other) => Err(item_error(
                        item.clone(),
                        key,
                        "a number or three",
                        other.to_string(),
                    )),
                }
            };
        let axis_of = |key: &str, name: &str| match name {
            "x" => Ok(Axis::X),
            "y" => Ok(Axis::Y),
            "z" => Ok(Axis::Z),
            other => Err(item_error(item.clone(), key, "x, y or z", other.to_owned())),
        };
        let kind = match e.kind.as_str() {
            "spring-damper" => ElementKind::SpringDamper {
                stiffness: triple("stiffness_kn_per_m", &e.stiffness_kn_per_m, None)?
                    .map(|k| k * 1e3),
                damping: triple("damping_kns_per_m", &e.damping_kns_per_m, Some(0.0))?
                    .map(|c| c * 1e3),
                preload: triple("preload_kn", &e.preload_kn, Some(0.0))?.map(|f| f * 1e3),
            },
            "shear-spring" => ElementKind::ShearSpring {
                shear: e
                    .shear_kn_per_m
                    .ok_or_else(|| {
                        item_error(
                            item.clone(),
                            "shear_kn_per_m",
                            "given",
                            "missing".to_owned(),
                        )
                    })?
                    .map(|k| k * 1e3),
                axial: need("axial_kn_per_m", e.axial_kn_per_m)? * 1e3,
                free_length: need("free_length_m", e.free_length_m)?,
            },
            "bumpstop" => {
                let [minus, plus] = e.clearance_mm.ok_or_else(|| {
                    item_error(item.clone(), "clearance_mm", "given", "missing".to_owned())
                })?;
                let side = |c: f64| if c < 0.0 { f64::INFINITY } else { c * 1e-3 };
                let stiffness = triple("stiffness_kn_per_m", &e.stiffness_kn_per_m, None)?[0] * 1e3;
                let links = links_of(&e.links, &item)?;
                ElementKind::Bumpstop {
                    axis: axis_of("axis", e.axis.as_deref().unwrap_or("missing"))?,
                    clearance: (side(minus), side(plus)),
                    stiffness,
                    preload: triple("preload_kn", &e.preload_kn, Some(0.0))?[0] * 1e3,
                    smoothing: e.smoothing_mm.unwrap_or(0.1) * 1e-3,
                    solid: match (e.solid_kn_per_m, e.solid_travel_mm) {
                        (Some(k), Some(t)) => Some((k * 1e3, t * 1e-3)),
                        (None, None) => None,
                        _ => {
                            return Err(item_error(
                                item,
                                "solid_kn_per_m",
                                "given with solid_travel_mm (both or neither)",
                                "one of them".to_owned(),
                            ));
                        }
                    },
                    links,
                }
            }
            "friction" => {
                let axes = e
                    .axes
                    .clone()
                    .unwrap_or_else(|| vec!["z".to_owned()])
                    .iter()
                    .map(|a| axis_of("axes", a))
                    .collect::<Result<Vec<_>>>()?;
                let links = links_of(&e.links, &item)?;
                ElementKind::Friction {
                    axes,
                    friction: need("friction", e.friction)?,
                    normal: need("normal_kn", e.normal_kn)? * 1e3,
                    stick: e.stick_kn_per_m.unwrap_or(50_000.0) * 1e3,
                    links,
                }
            }
            "rotational-spring" => ElementKind::Rotational {
                stiffness: triple("stiffness_knm_per_rad", &e.stiffness_knm_per_rad, None)?
                    .map(|k| k * 1e3),
                damping: triple("damping_knms_per_rad", &e.damping_knms_per_rad, Some(0.0))?
                    .map(|c| c * 1e3),
            },
            "anchor" => ElementKind::Anchor {
                stiffness: triple("stiffness_kn_per_m", &e.stiffness_kn_per_m, None)?[0] * 1e3,
                damping: triple("damping_kns_per_m", &e.damping_kns_per_m, Some(0.0))?[0] * 1e3,
            },
            other => {
                return Err(item_error(
                    item,
                    "kind",
                    "spring-damper, shear-spring, bumpstop, friction, rotational-spring or anchor",
                    other.to_owned(),
                ));
            }
        };
        let _ = &e.note;
        elements.push(Element {
            name: e.name.clone(),
            kind,
            body_i: bi,
            body_j: bj,
            at_i: e.from_m,
            at_j: e.to_m.unwrap_or(e.from_m),
        });
    }
    let contact = contact_of(&root.contact)?;
    let model = Model::new(bodies, elements, contact, options.braking_torque)?;
    let assessed = if root.assessed_wheelsets.is_empty() {
        (0..model.wheelsets.len()).collect()
    } else {
        let mut list = Vec::new();
        for name in &root.assessed_wheelsets {
            let position = model
                .wheelsets
                .iter()
                .position(|&b| model.bodies()[b].name == *name)
                .ok_or_else(|| {
                    item_error(
                        "assessed_wheelsets".to_owned(),
                        "name",
                        "a wheelset of the file",
                        name.clone(),
                    )
                })?;
            list.push(position);
        }
        list.sort_unstable();
        list
    };
    Ok(Vehicle {
        name: root.name,
        model,
        removed,
        assessed,
    })
}

/// Reads a vehicle file (module docs).
///
/// # Errors
/// As [`parse`]; [`SimulationError::File`] if it cannot be read.
pub fn read(path: &std::path::Path, options: &VehicleOptions) -> Result<Vehicle> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| SimulationError::File {
        file: file.clone(),
        message: e.to_string(),
    })?;
    parse(&text, &file, options)
}

fn contact_of(c: &FileContact) -> Result<Contact> {
    let bad = |key: &str, expected: &str, value: String| SimulationError::InvalidItem {
        item: "[contact]".to_owned(),
        key: key.to_owned(),
        expected: expected.to_owned(),
        value,
    };
    let name = c.wheel.to_ascii_lowercase();
    let wheel = match name.as_str() {
        "s1002" => s1002_wheel()?,
        // A cone of slope λ with a flange (`raildyn_contact::profile::conical_wheel`): linear
        // contact geometry within its flangeway, Δr = 2λy.
        other if other.starts_with("cone:") => {
            let slope: f64 = other["cone:".len()..]
                .trim()
                .parse()
                .map_err(|_| bad("wheel", "s1002 or cone:λ (e.g. cone:0.1)", c.wheel.clone()))?;
            conical_wheel(slope)?
        }
        other => {
            return Err(bad(
                "wheel",
                "s1002 or cone:λ (e.g. cone:0.1)",
                other.to_owned(),
            ));
        }
    };
    let head = RailHead::from_name(&c.rail)
        .ok_or_else(|| bad("rail", "60E1, 54E1 or 60E2", c.rail.clone()))?;
    let rail = rail_head(head, Inclination::parse(&c.inclination)?)?;
    for (key, v) in [
        ("track_vertical_kn_per_mm", c.track_vertical_kn_per_mm),
        ("track_vertical_kns_per_m", c.track_vertical_kns_per_m),
        ("track_lateral_kn_per_mm", c.track_lateral_kn_per_mm),
        ("track_lateral_kns_per_m", c.track_lateral_kns_per_m),
        ("gauge_mm", c.gauge_mm),
        ("flange_back_mm", c.flange_back_mm),
        ("wheel_radius_m", c.wheel_radius_m),
        ("friction", c.friction),
        ("youngs_modulus_gpa", c.youngs_modulus_gpa),
    ] {
        if !(v.is_finite() && v > 0.0) {
            return Err(bad(key, "finite and > 0", v.to_string()));
        }
    }
    let steel = ElasticMaterial::new(c.youngs_modulus_gpa * 1e9, c.poisson_ratio)?;
    let pair = combined(&steel, &steel)?;
    let [from, to, step] = c.table_mm;
    let table = WheelRailTable::new(&TableSpec {
        wheel: &wheel,
        rail: &rail,
        gauge: c.gauge_mm * 1e-3,
        flange_back: c.flange_back_mm * 1e-3,
        radius: c.wheel_radius_m,
        material: &pair,
        range: (from * 1e-3, to * 1e-3),
        step: step * 1e-3,
    })?;
    let law = CreepLaw::from_name(&c.creep_law).ok_or_else(|| {
        bad(
            "creep_law",
            "kalker-linear, shen-hedrick-elkins or polach",
            c.creep_law.clone(),
        )
    })?;
    Ok(Contact {
        left: table.clone(),
        right: table,
        creep: CreepModel {
            law,
            friction: c.friction,
        },
        radius: c.wheel_radius_m,
        support: if c.rigid_track {
            None
        } else {
            Some(TrackSupport {
                vertical: (
                    c.track_vertical_kn_per_mm * 1e6,
                    c.track_vertical_kns_per_m * 1e3,
                ),
                lateral: (
                    c.track_lateral_kn_per_mm * 1e6,
                    c.track_lateral_kns_per_m * 1e3,
                ),
            })
        },
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::GRAVITY;
    use crate::run::static_equilibrium;

    const MANCHESTER: &str = include_str!("../../../fixtures/wagons/manchester-vehicle1.toml");

    /// The coach's static wheel loads: ΣQ equals the weight to 0.05 N (the Newton tolerance is
    /// 1e-3 N per equation), and each wheel carries an eighth of it (the coach is symmetric)
    /// to 1e-6.
    #[test]
    fn manchester_static_loads_are_an_eighth_of_the_weight() {
        let mut v = parse(
            MANCHESTER,
            "manchester-vehicle1.toml",
            &VehicleOptions::default(),
        )
        .unwrap();
        let weight = v.model.total_mass() * GRAVITY;
        assert!((v.model.total_mass() - 44_482.0).abs() < 1e-9);
        let s = static_equilibrium(&mut v.model).unwrap();
        let total: f64 = s.wheels.iter().flatten().map(|w| w.q).sum();
        assert!(
            (total - weight).abs() < 0.05,
            "{total} vs {weight} ({} iterations)",
            s.iterations
        );
        for w in s.wheels.iter().flatten() {
            assert!(
                (w.q / (weight / 8.0) - 1.0).abs() < 1e-6,
                "{} vs {}",
                w.q,
                weight / 8.0
            );
        }
        // Each wheel pushes its rail outwards by N·sin δ (the tread's contact angle, 1.4° here);
        // the two wheels of a wheelset balance.
        for [left, right] in &s.wheels {
            assert!(
                left.y > 1000.0 && (left.y + right.y).abs() < 1e-3,
                "{} {}",
                left.y,
                right.y
            );
        }
    }

    /// `contact.table_mm[2]` overrides the table's spacing of a file that leaves `table_mm` at
    /// its default (the range stays the default's).
    #[test]
    fn table_spacing_overrides_the_default() {
        assert!(!MANCHESTER.contains("table_mm"));
        let with = |overrides: Vec<(String, f64)>| {
            parse(
                MANCHESTER,
                "m.toml",
                &VehicleOptions {
                    overrides,
                    ..VehicleOptions::default()
                },
            )
            .unwrap()
        };
        let default = with(Vec::new());
        let finer = with(vec![("contact.table_mm[2]".into(), 0.025)]);
        assert_eq!(
            default.model.contact.left.range(),
            finer.model.contact.left.range()
        );
        let (from, to) = finer.model.contact.left.range();
        // Rows at 0.025 mm: (to − from)/0.025 mm intervals; at 0.05 mm half as many.
        let rows = |t: &crate::wheel_rail::WheelRailTable| t.locate(to - 1e-9).unwrap().0;
        assert_eq!(
            rows(&finer.model.contact.left),
            2 * rows(&default.model.contact.left) + 1
        );
        assert!(
            ((to - from) / 0.025e-3 - 1.0 - rows(&finer.model.contact.left) as f64).abs() < 1e-6
        );
        let e = parse(
            MANCHESTER,
            "m.toml",
            &VehicleOptions {
                overrides: vec![("contact.table_mm[3]".into(), 0.025)],
                ..VehicleOptions::default()
            },
        )
        .unwrap_err();
        assert!(e.to_string().contains("an index inside the array"), "{e}");
    }

    #[test]
    fn bad_values_are_named() {
        let bad = MANCHESTER.replace("mass_kg = 2615", "mass_kg = -2615");
        let e = parse(&bad, "m.toml", &VehicleOptions::default()).unwrap_err();
        assert!(
            e.to_string()
                .contains("body \"bogie-1\": mass_kg must be finite and > 0, got -2615"),
            "{e}"
        );
        let e = parse(
            MANCHESTER,
            "m.toml",
            &VehicleOptions {
                overrides: vec![("element.primary 1L.stiffness_kn_per_m[2]".into(), -5.0)],
                ..VehicleOptions::default()
            },
        )
        .unwrap_err();
        assert!(
            e.to_string()
                .contains("element 0 \"primary 1L\": stiffness must be finite and ≥ 0, got -5000"),
            "{e}"
        );
        let e = parse(
            &MANCHESTER.replace("to = \"wheelset-1\"", "to = \"wheelset-9\""),
            "m.toml",
            &VehicleOptions::default(),
        )
        .unwrap_err();
        assert!(
            e.to_string()
                .contains("to must be a body of the file, got wheelset-9"),
            "{e}"
        );
    }
}

#[cfg(test)]
mod curving {
    use super::*;
    use crate::model::{DOF, GRAVITY, TrackInput};
    use crate::run::{RunOptions, Sample, simulate, static_equilibrium};
    use raildyn_track::{CurveDirection, Element as TrackElement, Layout};

    const MANCHESTER: &str = include_str!("../../../fixtures/wagons/manchester-vehicle1.toml");

    /// Steady curving on an ideal curve (R = 601 m, cant 118.5 mm on 1.5 m, constant along the
    /// whole layout): after 300 m the forces on the rails balance the frame's loads,
    /// ΣY = −M·a_q (the rails are pushed outwards, to the right of a left-hand curve) and
    /// ΣQ = M·(g·cos φ + V²κ·sin φ), within 0.5 % of M·g·(a_q/g) and 1e-4 of ΣQ (what is left of
    /// the entry transient, whose slowest modes are damped by creep); at the balance speed
    /// ΣY is below 0.5 % of the weight.
    #[test]
    fn steady_curving_balances_the_frame_loads() {
        let layout = Layout::new(
            "ideal curve",
            1.435,
            1.5,
            &[TrackElement::Curve {
                length: 400.0,
                radius: 601.0,
                direction: CurveDirection::Left,
                cant: 0.1185,
            }],
        )
        .unwrap();
        let mut v = parse(
            MANCHESTER,
            "manchester-vehicle1.toml",
            &VehicleOptions::default(),
        )
        .unwrap();
        let statics = static_equilibrium(&mut v.model).unwrap();
        let mass = v.model.total_mass();
        let geometry =
            crate::geometry::TrackGeometry::new(&layout, crate::geometry::KNOT_SPACING).unwrap();
        let phi = (0.1185_f64 / 1.5).asin();
        let kappa = 1.0 / 601.0;
        let balance = (GRAVITY * phi.tan() / kappa).sqrt();
        for speed in [20.0, balance, 30.0] {
            let track = TrackInput {
                geometry: &geometry,
                irregularities: None,
                speed,
                fade_in: None,
            };
            let options = RunOptions {
                speed,
                step: 5e-4,
                sample_rate: 200.0,
                range: (20.0, 320.0),
            };
            let mut last = None;
            simulate(&v.model, &track, &options, &statics.state, |s: &Sample| {
                last = Some(s.clone());
                Ok::<(), ()>(())
            })
            .unwrap();
            let last = last.unwrap();
            let (sy, sq): (f64, f64) = last
                .wheels
                .iter()
                .flatten()
                .fold((0.0, 0.0), |(y, q), w| (y + w.y, q + w.q));
            let aq = speed * speed * kappa * phi.cos() - GRAVITY * phi.sin();
            let q_expected = mass * (GRAVITY * phi.cos() + speed * speed * kappa * phi.sin());
            assert!(
                (sq / q_expected - 1.0).abs() < 1e-4,
                "V {speed}: ΣQ {sq} vs {q_expected}"
            );
            assert!(
                (sy + mass * aq).abs() < 5e-3 * mass * GRAVITY,
                "V {speed}: ΣY {sy} vs {}",
                -mass * aq
            );
            eprintln!(
                "V {speed:.2}: ΣY {sy:.1} expected {:.1}; ΣQ {sq:.1} expected {q_expected:.1}; Y1L {:.0} Y1R {:.0} Q1L {:.0} Q1R {:.0}",
                -mass * aq,
                last.wheels[0][0].y,
                last.wheels[0][1].y,
                last.wheels[0][0].q,
                last.wheels[0][1].q
            );
            eprintln!(
                "  ws1 y {:.2} mm psi {:.3} mrad; ws2 y {:.2} psi {:.3}; ws1 normals L {:?} R {:?}",
                last.positions[DOF * 3 + 1] * 1e3,
                last.positions[DOF * 3 + 5] * 1e3,
                last.positions[DOF * 4 + 1] * 1e3,
                last.positions[DOF * 4 + 5] * 1e3,
                last.wheels[0][0].normal,
                last.wheels[0][1].normal
            );
            let _ = DOF;
        }
    }
}

#[cfg(test)]
mod rotational {
    use super::*;
    use crate::geometry::{KNOT_SPACING, TrackGeometry};
    use crate::model::{DOF, TrackInput};
    use raildyn_track::{Element as TrackElement, Layout};

    const MANCHESTER: &str = include_str!("../../../fixtures/wagons/manchester-vehicle1.toml");

    /// The coach's body–bogie rotational springs: a bogie yawed (rolled) by 1 mrad adds
    /// 10.5 N·m (940 N·m) to the moment on the body and takes as much from the bogie's, the
    /// difference against the same coach with that spring's stiffness overridden to 0; on
    /// straight track, at rest.
    #[test]
    fn a_rotational_spring_resists_the_relative_rotation() {
        let layout = Layout::new(
            "tangent",
            1.435,
            1.5,
            &[TrackElement::Tangent { length: 60.0 }],
        )
        .unwrap();
        let geometry = TrackGeometry::new(&layout, KNOT_SPACING).unwrap();
        let track = TrackInput {
            geometry: &geometry,
            irregularities: None,
            speed: 0.0,
            fade_in: None,
        };
        for (axis, index, k) in [(5, 2, 10.5e3), (3, 0, 940e3)] {
            let moments = |overrides: Vec<(String, f64)>| {
                let v = parse(
                    MANCHESTER,
                    "m.toml",
                    &VehicleOptions {
                        overrides,
                        ..VehicleOptions::default()
                    },
                )
                .unwrap();
                let bogie = v
                    .model
                    .bodies()
                    .iter()
                    .position(|b| b.name == "bogie-1")
                    .unwrap();
                let mut state = vec![0.0; v.model.state_len()];
                state[DOF * bogie + axis] = 1e-3;
                let mut ws = v.model.workspace();
                v.model.forces(&track, 30.0, &state, true, &mut ws).unwrap();
                (ws.forces[0][axis], ws.forces[bogie][axis])
            };
            let with = moments(Vec::new());
            let without = moments(vec![(
                format!("element.yaw and anti-roll 1.stiffness_knm_per_rad[{index}]"),
                0.0,
            )]);
            let (body, bogie) = (with.0 - without.0, with.1 - without.1);
            assert!(
                (body - k * 1e-3).abs() < 1e-9 * k,
                "axis {axis}: body {body}"
            );
            assert!(
                (bogie + k * 1e-3).abs() < 1e-9 * k,
                "axis {axis}: bogie {bogie}"
            );
        }
    }
}
