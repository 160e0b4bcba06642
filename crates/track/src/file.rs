//! Layout files: the designed layout in TOML, a measured one in CSV. Millimetres exist only here
//! (`gauge_mm`, `cant_mm`), converted once.
//!
//! ```toml
//! name = "freight curve R 601 m"
//! gauge_mm = 1668
//! rail_distance_m = 1.735     # optional for 1 435 mm gauge (then 1.5 m), required otherwise
//!
//! [[element]]
//! kind = "tangent"            # tangent | transition | curve
//! length_m = 100
//!
//! [[element]]
//! kind = "transition"
//! length_m = 100
//! shape = "clothoid"          # clothoid (default) | bloss
//!
//! [[element]]
//! kind = "curve"
//! length_m = 300
//! radius_m = 601
//! direction = "left"          # left | right
//! cant_mm = 118.5
//! ```
//!
//! A measured layout is CSV with the columns `distance,curvature,cant` in SI (m, 1/m, m), read
//! through `raildyn-io`.

use crate::error::{Result, TrackError};
use crate::layout::{CurveDirection, Element, Layout, TransitionShape};
use raildyn_io::NumericTable;
use serde::Deserialize;
use std::path::Path;

/// Gauge whose rail distance defaults to 1.5 m: 1 435 mm [m].
const STANDARD_GAUGE: f64 = 1.435;
/// The rail distance of standard gauge, 2b₀ = 1.5 m (EN 13803).
const STANDARD_RAIL_DISTANCE: f64 = 1.5;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawLayout {
    name: String,
    gauge_mm: f64,
    #[serde(default)]
    rail_distance_m: Option<f64>,
    #[serde(default)]
    element: Vec<RawElement>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawElement {
    kind: String,
    length_m: f64,
    #[serde(default)]
    radius_m: Option<f64>,
    #[serde(default)]
    direction: Option<String>,
    #[serde(default)]
    cant_mm: Option<f64>,
    #[serde(default)]
    shape: Option<String>,
}

impl RawElement {
    /// The element, every key checked against its kind.
    fn element(&self, index: usize) -> std::result::Result<Element, String> {
        let forbid = |present: bool, key: &str| {
            if present {
                Err(format!("element {index}: a {} takes no `{key}`", self.kind))
            } else {
                Ok(())
            }
        };
        let require = |value: Option<f64>, key: &str| {
            value.ok_or_else(|| format!("element {index}: a {} needs `{key}`", self.kind))
        };
        match self.kind.as_str() {
            "tangent" => {
                forbid(self.radius_m.is_some(), "radius_m")?;
                forbid(self.direction.is_some(), "direction")?;
                forbid(self.cant_mm.is_some(), "cant_mm")?;
                forbid(self.shape.is_some(), "shape")?;
                Ok(Element::Tangent {
                    length: self.length_m,
                })
            }
            "transition" => {
                forbid(self.radius_m.is_some(), "radius_m")?;
                forbid(self.direction.is_some(), "direction")?;
                forbid(self.cant_mm.is_some(), "cant_mm")?;
                let shape = match self.shape.as_deref().unwrap_or("clothoid") {
                    "clothoid" => TransitionShape::Clothoid,
                    "bloss" => TransitionShape::Bloss,
                    other => {
                        return Err(format!(
                            "element {index}: shape '{other}' is not one of clothoid, bloss"
                        ));
                    }
                };
                Ok(Element::Transition {
                    length: self.length_m,
                    shape,
                })
            }
            "curve" => {
                forbid(self.shape.is_some(), "shape")?;
                let direction = match self.direction.as_deref() {
                    Some("left") => CurveDirection::Left,
                    Some("right") => CurveDirection::Right,
                    Some(other) => {
                        return Err(format!(
                            "element {index}: direction '{other}' is not one of left, right"
                        ));
                    }
                    None => return Err(format!("element {index}: a curve needs `direction`")),
                };
                Ok(Element::Curve {
                    length: self.length_m,
                    radius: require(self.radius_m, "radius_m")?,
                    direction,
                    cant: require(self.cant_mm, "cant_mm")? * 1e-3,
                })
            }
            other => Err(format!(
                "element {index}: kind '{other}' is not one of tangent, transition, curve"
            )),
        }
    }
}

/// The rail distance: given, or 1.5 m for 1 435 mm gauge.
fn rail_distance(gauge: f64, given: Option<f64>, file: &str) -> Result<f64> {
    match given {
        Some(d) => Ok(d),
        None if (gauge - STANDARD_GAUGE).abs() < 1e-9 => Ok(STANDARD_RAIL_DISTANCE),
        None => Err(TrackError::File {
            file: file.to_owned(),
            message: format!(
                "`rail_distance_m` is required for a gauge of {} mm (it defaults to 1.5 m only for 1 435 mm)",
                gauge * 1e3
            ),
        }),
    }
}

impl Layout {
    /// Read a layout file (TOML, keys above); `file` names it in errors.
    ///
    /// # Errors
    /// [`TrackError::File`] for TOML that is not the layout (unknown or missing keys, a key
    /// that the element's kind does not take, an unknown kind, shape or direction) and for every
    /// error of [`Layout::new`], naming the file, the element and the key.
    ///
    /// # Examples
    /// ```
    /// use raildyn_track::Layout;
    ///
    /// let text = "name = \"s\"\ngauge_mm = 1435\n\n[[element]]\nkind = \"curve\"\nlength_m = 50\nradius_m = 500\ndirection = \"right\"\ncant_mm = 100\n";
    /// let layout = Layout::from_toml_str(text, "s.toml")?;
    /// assert_eq!(layout.rail_distance(), 1.5);
    /// assert_eq!(layout.at(25.0)?.cant, -0.1);
    /// let bad = Layout::from_toml_str(&text.replace("500", "-500"), "s.toml").unwrap_err();
    /// assert_eq!(bad.to_string(), "s.toml: element 0: radius_m must be finite and > 0, got -500");
    /// # Ok::<(), raildyn_track::TrackError>(())
    /// ```
    pub fn from_toml_str(text: &str, file: &str) -> Result<Self> {
        let fail = |message: String| TrackError::File {
            file: file.to_owned(),
            message,
        };
        let raw: RawLayout = toml::from_str(text).map_err(|e| fail(e.message().to_owned()))?;
        let elements = raw
            .element
            .iter()
            .enumerate()
            .map(|(i, e)| e.element(i))
            .collect::<std::result::Result<Vec<_>, _>>()
            .map_err(fail)?;
        if !(raw.gauge_mm.is_finite() && raw.gauge_mm > 0.0) {
            return Err(fail(format!(
                "`gauge_mm` must be finite and > 0, got {}",
                raw.gauge_mm
            )));
        }
        let gauge = raw.gauge_mm * 1e-3;
        let distance = rail_distance(gauge, raw.rail_distance_m, file)?;
        Self::new(&raw.name, gauge, distance, &elements).map_err(|e| fail(e.to_string()))
    }

    /// Read a layout file from `path`.
    ///
    /// # Errors
    /// [`TrackError::File`] if it cannot be read; then as [`Layout::from_toml_str`].
    pub fn read_toml(path: &Path) -> Result<Self> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| TrackError::File {
            file: file.clone(),
            message: format!("cannot read: {e}"),
        })?;
        Self::from_toml_str(&text, &file)
    }

    /// A measured layout from a CSV table with the columns `distance,curvature,cant` (SI).
    ///
    /// # Errors
    /// [`TrackError::Table`] for a missing column; [`TrackError::Measured`] naming the line for
    /// a value that is not finite or a distance that does not increase; then as
    /// [`Layout::measured`].
    pub fn from_table(table: &NumericTable, gauge: f64, rail_distance: f64) -> Result<Self> {
        let (s, k, d) = (
            table.column("distance")?,
            table.column("curvature")?,
            table.column("cant")?,
        );
        for row in 0..table.rows() {
            let line = table.line(row).unwrap_or(0);
            let problem = if !(s[row].is_finite() && k[row].is_finite() && d[row].is_finite()) {
                Some("a value is not finite".to_owned())
            } else if row > 0 && s[row] <= s[row - 1] {
                Some(format!(
                    "distance {} m does not increase on {} m",
                    s[row],
                    s[row - 1]
                ))
            } else {
                None
            };
            if let Some(what) = problem {
                return Err(TrackError::Measured {
                    file: table.file().to_owned(),
                    line,
                    what,
                });
            }
        }
        Self::measured(table.file(), gauge, rail_distance, s, k, d)
    }

    /// Read a measured layout from the CSV file at `path` (columns `distance,curvature,cant`).
    ///
    /// # Errors
    /// As [`Layout::from_table`], and [`TrackError::Table`] if the file cannot be read.
    pub fn read_csv(path: &Path, gauge: f64, rail_distance: f64) -> Result<Self> {
        Self::from_table(&NumericTable::from_path(path)?, gauge, rail_distance)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const FIXTURE: &str = include_str!("../../../fixtures/track/freight-curve-r601.toml");

    /// The paper's curve (§2.1): R = 601 m, cant 118.5 mm, 1 668 mm gauge, with the assumed
    /// 100 m tangents and transitions and 300 m of circle.
    #[test]
    fn the_fixture_reads_as_the_papers_curve() {
        let layout = Layout::from_toml_str(FIXTURE, "freight-curve-r601.toml").unwrap();
        assert_eq!(layout.range(), (0.0, 700.0));
        assert!((layout.gauge() - 1.668).abs() < 1e-15);
        let g = layout.at(350.0).unwrap();
        assert!((g.curvature - 1.0 / 601.0).abs() < 1e-18);
        assert!((g.cant - 0.1185).abs() < 1e-15);
    }

    #[test]
    fn bad_files_name_the_element_and_key() {
        let message = |text: &str| {
            Layout::from_toml_str(text, "f.toml")
                .unwrap_err()
                .to_string()
        };
        let head = "name = \"x\"\ngauge_mm = 1435\n";
        assert_eq!(
            message(&format!(
                "{head}[[element]]\nkind = \"tangent\"\nlength_m = 5\nradius_m = 3\n"
            )),
            "f.toml: element 0: a tangent takes no `radius_m`"
        );
        assert_eq!(
            message(&format!(
                "{head}[[element]]\nkind = \"curve\"\nlength_m = 5\nradius_m = 300\ncant_mm = 10\n"
            )),
            "f.toml: element 0: a curve needs `direction`"
        );
        assert_eq!(
            message(&format!(
                "{head}[[element]]\nkind = \"spiral\"\nlength_m = 5\n"
            )),
            "f.toml: element 0: kind 'spiral' is not one of tangent, transition, curve"
        );
        assert_eq!(
            message(&format!(
                "{head}[[element]]\nkind = \"tangent\"\nlength_m = 5\n[[element]]\nkind = \"transition\"\nlength_m = 5\n"
            )),
            "f.toml: element 1: a transition joins the curvature and cant of its neighbours, but it has no tangent or curve after it"
        );
        assert!(
            message(&format!("{head}[[element]]\nkind = \"curve\"\nlength_m = 5\nradius_m = 300\ndirection = \"left\"\ncant_mm = 201\n"))
                .contains("element 0: cant_mm must be in [0, 200] mm, got 201")
        );
        assert!(
            message(
                "name = \"x\"\ngauge_mm = 1668\n[[element]]\nkind = \"tangent\"\nlength_m = 5\n"
            )
            .contains("`rail_distance_m` is required")
        );
        assert!(message(&format!("{head}colour = 3\n")).contains("colour"));
    }

    #[test]
    fn measured_csv_names_the_line() {
        let table = NumericTable::from_text(
            "distance,curvature,cant\n0,0,0\n10,0.001,0.05\n10,0.001,0.05\n",
            "m.csv",
        )
        .unwrap();
        let e = Layout::from_table(&table, 1.435, 1.5).unwrap_err();
        assert_eq!(
            e.to_string(),
            "m.csv: line 4: distance 10 m does not increase on 10 m"
        );
        let table =
            NumericTable::from_text("distance,curvature,cant\n0,0,0\n10,NaN,0\n", "m.csv").unwrap();
        assert!(matches!(
            Layout::from_table(&table, 1.435, 1.5),
            Err(TrackError::Measured { line: 3, .. })
        ));
        let table = NumericTable::from_text("distance,curvature\n0,0\n", "m.csv").unwrap();
        assert!(matches!(
            Layout::from_table(&table, 1.435, 1.5),
            Err(TrackError::Table(_))
        ));
    }
}
