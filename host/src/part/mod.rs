//! Parts: the part file of the CLI (`outer`, `holes`, `curve`, `material`,
//! `mesh`; see shared CLI.md), polygons with holes, and smooth closed curves.
//!
//! The part file's sections are all optional here so that every subcommand
//! takes the same file and checks only what it needs: `fixel regions` needs
//! `curve` or `outer`; a FEM subcommand needs `outer` (or `curve`),
//! `material` and `mesh`. Unknown top-level sections are ignored (so that
//! later subcommands can add their own); inside `curve` fields are strict.
//!
//! Curve forms (`"curve": {KIND: {...}}`), all with u ∈ [0, 2π):
//! * `ellipse`: `{"a", "b", "center"?}`: B = c + (a cos u, b sin u).
//! * `superellipse`: `{"a", "b", "n" > 1, "center"?}`:
//!   |x/a|^n + |y/b|^n = 1, B = c + (a sgn(cos u)|cos u|^{2/n}, b sgn(sin u)|sin u|^{2/n}).
//! * `fourier`: `{"x0"?, "y0"?, "x_cos", "x_sin", "y_cos", "y_sin"}` (lists,
//!   entry k−1 the coefficient of harmonic k): x(u) = x0 + Σ (x_cos cos ku + x_sin sin ku), y likewise.
//! * `polar_fourier`: `{"r0", "cos", "sin", "center"?}`: r(u) = r0 + Σ (cos_k cos ku + sin_k sin ku),
//!   B = c + r(u)(cos u, sin u); r must stay positive.
//! * `spline`: `{"points": [[x, y], ...]}` (≥ 4): the closed periodic cubic
//!   spline through the points, chord-length parameterized and scaled to
//!   [0, 2π) (the first point at u = 0).
//!
//! Either orientation is accepted: normals are made to point into the part
//! from the signed area ([`curve::Boundary`]).

#![allow(clippy::needless_range_loop)]

pub mod curve;

use crate::geom::PolygonError;
use curve::{Boundary, Fourier, PolarFourier, Spline, Superellipse};
use serde::{Deserialize, Serialize};

/// Why a part file does not describe a part.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum PartError {
    /// A field is missing, contradicts another or is out of range (the message names it).
    Invalid(String),
    /// The polygon outline or its holes are not a valid polygon.
    Polygon(PolygonError),
}

impl std::fmt::Display for PartError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            PartError::Invalid(m) => f.write_str(m),
            PartError::Polygon(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for PartError {}

impl From<PolygonError> for PartError {
    fn from(e: PolygonError) -> Self {
        PartError::Polygon(e)
    }
}

fn invalid(msg: impl Into<String>) -> PartError {
    PartError::Invalid(msg.into())
}

/// A polygon with holes. Either orientation in the input; [`Polygon::normalized`]
/// makes the outline counter-clockwise and the holes clockwise.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Polygon {
    /// Outline vertices.
    pub outer: Vec<[f64; 2]>,
    /// Hole outlines.
    #[serde(default)]
    pub holes: Vec<Vec<[f64; 2]>>,
}

/// One straight edge of a polygon with the part's inward normal.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Edge {
    /// Start vertex.
    pub a: [f64; 2],
    /// End vertex.
    pub b: [f64; 2],
    /// Inward unit normal.
    pub n: [f64; 2],
    /// Length.
    pub len: f64,
}

/// Signed area of a closed polyline (positive when counter-clockwise).
pub fn signed_area(pts: &[[f64; 2]]) -> f64 {
    let n = pts.len();
    (0..n)
        .map(|i| {
            let (p, q) = (pts[i], pts[(i + 1) % n]);
            p[0] * q[1] - p[1] * q[0]
        })
        .sum::<f64>()
        * 0.5
}

impl Polygon {
    /// Checks the outline and holes as every polygon input is checked
    /// ([`crate::geom::validate_polygon`]: vertex counts, finite points, no
    /// zero-length edge, no self-intersection, non-zero area, holes inside).
    pub fn validate(&self) -> Result<(), PolygonError> {
        crate::geom::validate_polygon(&self.outer, &self.holes)
    }
    /// The outline counter-clockwise, holes clockwise.
    pub fn normalized(&self) -> Polygon {
        let mut outer = self.outer.clone();
        if signed_area(&outer) < 0.0 {
            outer.reverse();
        }
        let holes = self
            .holes
            .iter()
            .map(|h| {
                let mut h = h.clone();
                if signed_area(&h) > 0.0 {
                    h.reverse();
                }
                h
            })
            .collect();
        Polygon { outer, holes }
    }
    /// All edges (outline first, then holes) with inward normals (the part's
    /// interior lies on the left of every normalized edge). Zero-length edges are skipped.
    pub fn edges(&self) -> Vec<Edge> {
        let p = self.normalized();
        let mut out = Vec::new();
        for ring in std::iter::once(&p.outer).chain(p.holes.iter()) {
            let n = ring.len();
            for i in 0..n {
                let (a, b) = (ring[i], ring[(i + 1) % n]);
                let d = [b[0] - a[0], b[1] - a[1]];
                let len = d[0].hypot(d[1]);
                if len > 0.0 {
                    out.push(Edge {
                        a,
                        b,
                        n: [-d[1] / len, d[0] / len],
                        len,
                    });
                }
            }
        }
        out
    }
    /// Area of the part (outline minus holes).
    pub fn area(&self) -> f64 {
        signed_area(&self.outer).abs()
            - self.holes.iter().map(|h| signed_area(h).abs()).sum::<f64>()
    }
}

/// A smooth closed boundary as written in the part file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum CurveSpec {
    /// B = c + (a cos u, b sin u).
    Ellipse {
        /// Semi-axis along x.
        a: f64,
        /// Semi-axis along y.
        b: f64,
        /// Centre (default origin).
        #[serde(default)]
        center: [f64; 2],
    },
    /// |x/a|^n + |y/b|^n = 1.
    Superellipse {
        /// Semi-axis along x.
        a: f64,
        /// Semi-axis along y.
        b: f64,
        /// Exponent n > 1.
        n: f64,
        /// Centre (default origin).
        #[serde(default)]
        center: [f64; 2],
    },
    /// Fourier series in x and y.
    Fourier {
        /// Constant term of x.
        #[serde(default)]
        x0: f64,
        /// Constant term of y.
        #[serde(default)]
        y0: f64,
        /// cos-coefficients of x, harmonics 1, 2, ...
        #[serde(default)]
        x_cos: Vec<f64>,
        /// sin-coefficients of x.
        #[serde(default)]
        x_sin: Vec<f64>,
        /// cos-coefficients of y.
        #[serde(default)]
        y_cos: Vec<f64>,
        /// sin-coefficients of y.
        #[serde(default)]
        y_sin: Vec<f64>,
    },
    /// Polar Fourier series r(u).
    PolarFourier {
        /// Constant radius term.
        r0: f64,
        /// cos-coefficients, harmonics 1, 2, ...
        #[serde(default)]
        cos: Vec<f64>,
        /// sin-coefficients.
        #[serde(default)]
        sin: Vec<f64>,
        /// Centre (default origin).
        #[serde(default)]
        center: [f64; 2],
    },
    /// Closed periodic cubic spline through the points.
    Spline {
        /// At least 4 points.
        points: Vec<[f64; 2]>,
    },
}

impl CurveSpec {
    /// Builds the boundary, or says which field is wrong (relative to `curve`).
    pub fn build(&self) -> Result<Boundary, String> {
        let fin = |x: f64, name: &str| -> Result<(), String> {
            if x.is_finite() {
                Ok(())
            } else {
                Err(format!("{name}: not a finite number"))
            }
        };
        let pos = |x: f64, name: &str| -> Result<(), String> {
            if x.is_finite() && x > 0.0 {
                Ok(())
            } else {
                Err(format!("{name}: must be a finite number > 0, got {x}"))
            }
        };
        let curve: Box<dyn curve::Curve> = match self {
            CurveSpec::Ellipse { a, b, center } => {
                pos(*a, "ellipse.a")?;
                pos(*b, "ellipse.b")?;
                fin(center[0], "ellipse.center")?;
                fin(center[1], "ellipse.center")?;
                Box::new(Fourier::ellipse(*a, *b, *center))
            }
            CurveSpec::Superellipse { a, b, n, center } => {
                pos(*a, "superellipse.a")?;
                pos(*b, "superellipse.b")?;
                if !(n.is_finite() && *n > 1.0) {
                    return Err(format!(
                        "superellipse.n: must be > 1 (a smooth convex curve), got {n}"
                    ));
                }
                fin(center[0], "superellipse.center")?;
                fin(center[1], "superellipse.center")?;
                Box::new(Superellipse::new(*a, *b, *n, *center))
            }
            CurveSpec::Fourier {
                x0,
                y0,
                x_cos,
                x_sin,
                y_cos,
                y_sin,
            } => {
                for (name, v) in [
                    ("x_cos", x_cos),
                    ("x_sin", x_sin),
                    ("y_cos", y_cos),
                    ("y_sin", y_sin),
                ] {
                    for (k, x) in v.iter().enumerate() {
                        fin(*x, &format!("fourier.{name}[{k}]"))?;
                    }
                }
                fin(*x0, "fourier.x0")?;
                fin(*y0, "fourier.y0")?;
                Box::new(Fourier::new(*x0, *y0, x_cos, x_sin, y_cos, y_sin))
            }
            CurveSpec::PolarFourier {
                r0,
                cos,
                sin,
                center,
            } => {
                pos(*r0, "polar_fourier.r0")?;
                for (name, v) in [("cos", cos), ("sin", sin)] {
                    for (k, x) in v.iter().enumerate() {
                        fin(*x, &format!("polar_fourier.{name}[{k}]"))?;
                    }
                }
                let c = PolarFourier::new(*r0, cos, sin, *center);
                if !(c.r_min_sampled() > 0.0) {
                    return Err("polar_fourier: r(u) must stay > 0 for all u".into());
                }
                Box::new(c)
            }
            CurveSpec::Spline { points } => {
                Box::new(Spline::new(points).map_err(|e| format!("spline.points: {e}"))?)
            }
        };
        Boundary::new(curve).map_err(|e| format!("{}: {e}", self.kind()))
    }
    /// The form's name.
    pub fn kind(&self) -> &'static str {
        match self {
            CurveSpec::Ellipse { .. } => "ellipse",
            CurveSpec::Superellipse { .. } => "superellipse",
            CurveSpec::Fourier { .. } => "fourier",
            CurveSpec::PolarFourier { .. } => "polar_fourier",
            CurveSpec::Spline { .. } => "spline",
        }
    }
}

/// Material constants (used by the FEM subcommands; unknown fields are ignored).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Material {
    /// Young's modulus E.
    pub youngs_modulus: f64,
    /// Poisson ratio ν.
    pub poisson_ratio: f64,
    /// Plate thickness (default 1).
    #[serde(default = "one")]
    pub thickness: f64,
    /// Elastic limit strain (default 1).
    #[serde(default = "one")]
    pub elastic_limit_strain: f64,
}

fn one() -> f64 {
    1.0
}

/// How to mesh the part: `{"max_area"}`, `{"size"}`, `{"file"}` or `{"nodes", "triangles"}`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum MeshSpec {
    /// Generate a mesh with this edge length.
    Size {
        /// Target element size.
        size: f64,
    },
    /// Generate a mesh with triangles of at most this area.
    MaxArea {
        /// Largest triangle area.
        max_area: f64,
    },
    /// Read a mesh file.
    File {
        /// Path (relative to the part file).
        file: String,
    },
    /// An explicit mesh.
    Explicit {
        /// Node coordinates.
        nodes: Vec<[f64; 2]>,
        /// Triangles as node indices.
        triangles: Vec<[usize; 3]>,
    },
}

/// The part file of the CLI (every section optional; see the module docs).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PartFile {
    /// Polygon outline, either orientation.
    #[serde(default)]
    pub outer: Option<Vec<[f64; 2]>>,
    /// Holes.
    #[serde(default)]
    pub holes: Vec<Vec<[f64; 2]>>,
    /// A smooth closed boundary instead of `outer`.
    #[serde(default)]
    pub curve: Option<CurveSpec>,
    /// Material constants.
    #[serde(default)]
    pub material: Option<Material>,
    /// Meshing instructions, kept raw so that each subcommand reads its own
    /// form ([`PartFile::mesh_spec`] reads the common ones).
    #[serde(default)]
    pub mesh: Option<serde_json::Value>,
}

/// The geometry of a part.
#[derive(Debug)]
pub enum Shape {
    /// A smooth closed curve.
    Curve(Boundary),
    /// A polygon with holes.
    Polygon(Polygon),
}

/// A validation message `"name: what is wrong"` as an input error naming
/// the field `prefix` + `name`.
fn field_error(prefix: &str, e: &str) -> PartError {
    match e.split_once(": ") {
        Some((name, what)) => invalid(format!("field `{prefix}{name}`: {what}")),
        None => invalid(format!("field `{}`: {e}", prefix.trim_end_matches('.'))),
    }
}

impl PartFile {
    /// The `mesh` section as one of the common forms (`None` when absent).
    pub fn mesh_spec(&self) -> Result<Option<MeshSpec>, PartError> {
        self.mesh
            .as_ref()
            .map(|v| {
                serde_json::from_value(v.clone()).map_err(|_| {
                    invalid("field `mesh`: expected {\"max_area\"}, {\"size\"}, {\"file\"} or {\"nodes\", \"triangles\"}")
                })
            })
            .transpose()
    }
    /// The part's shape: `curve` or `outer` (+ `holes`), exactly one of them.
    pub fn shape(&self) -> Result<Shape, PartError> {
        match (&self.curve, &self.outer) {
            (Some(_), Some(_)) => Err(invalid("give either `curve` or `outer`, not both")),
            (None, None) => Err(invalid("the part needs a `curve` or an `outer` outline")),
            (Some(c), None) => {
                if !self.holes.is_empty() {
                    return Err(invalid(
                        "field `holes`: holes are supported for polygon parts only",
                    ));
                }
                c.build()
                    .map(Shape::Curve)
                    .map_err(|e| field_error("curve.", &e))
            }
            (None, Some(o)) => {
                let p = Polygon {
                    outer: o.clone(),
                    holes: self.holes.clone(),
                };
                p.validate()?;
                Ok(Shape::Polygon(p))
            }
        }
    }
}
