//! Parts: the one part file of the CLI (`outer`, `holes`, `curve`, `material`,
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

use crate::fem::mesh::{Mesh, MeshError, mesh_polygon};
use crate::geom::outline::ARC_SAGITTA;
use crate::geom::{Loop, Outline, P2, Polygon, PolygonError};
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

/// The Young's moduli a material may have (any unit system's real ones lie
/// far inside): outside it the FEM's products over- or underflow.
pub const MODULUS_RANGE: (f64, f64) = (1e-100, 1e100);

/// The thicknesses a material may have (E·t³ stays inside 1e±190).
pub const THICKNESS_RANGE: (f64, f64) = (1e-30, 1e30);

/// The area of the equilateral triangle of edge `size`: the largest
/// triangle area of a mesh of element size `size`.
pub fn size_area(size: f64) -> f64 {
    3f64.sqrt() / 4.0 * size * size
}

/// The element size of a mesh of largest triangle area `max_area` (the
/// inverse of [`size_area`]).
pub fn area_size(max_area: f64) -> f64 {
    (max_area * 4.0 / 3f64.sqrt()).sqrt()
}

fn invalid(msg: impl Into<String>) -> PartError {
    PartError::Invalid(msg.into())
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

/// The material of a part: one type for every subcommand. Plane-stress FEM
/// (`fixel deform`) needs the elastic limit; a sheet (`fixel unilateral`)
/// needs its thickness; each asks for what it needs ([`Material::elastic_limit`],
/// [`Material::sheet_thickness`]), so a missing value is an error, never a default.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Material {
    /// Young's modulus E (> 0).
    pub youngs_modulus: f64,
    /// Poisson ratio ν (−1 < ν < 0.5).
    pub poisson_ratio: f64,
    /// Thickness t (> 0); plane stress takes 1 when it is not given.
    #[serde(default)]
    pub thickness: Option<f64>,
    /// Elastic-limit strain e_L (> 0): the largest absolute principal strain.
    #[serde(default)]
    pub elastic_limit_strain: Option<f64>,
}

impl Material {
    /// Checks the ranges of what is given, naming the bad field.
    pub fn validate(&self) -> Result<(), PartError> {
        let bad = |f: &str, m: &str| Err(invalid(format!("field `material.{f}`: {m}")));
        let positive = |x: f64| x.is_finite() && x > 0.0;
        if !positive(self.youngs_modulus) {
            return bad("youngs_modulus", "must be a positive number");
        }
        // Stiffness entries are E·t (plane stress) or E·t³ (plates) times
        // factors of order one in any drawing unit: these ranges keep every
        // product of the FEM and its factorization finite and normal.
        if !(MODULUS_RANGE.0..=MODULUS_RANGE.1).contains(&self.youngs_modulus) {
            return bad(
                "youngs_modulus",
                &format!(
                    "{:e} is outside {:e}..{:e}, where the stiffness over- or underflows: state it in other units",
                    self.youngs_modulus, MODULUS_RANGE.0, MODULUS_RANGE.1
                ),
            );
        }
        if let Some(t) = self.thickness.filter(|t| positive(*t))
            && !(THICKNESS_RANGE.0..=THICKNESS_RANGE.1).contains(&t)
        {
            return bad(
                "thickness",
                &format!(
                    "{t:e} is outside {:e}..{:e}, where the stiffness over- or underflows: state it in other units",
                    THICKNESS_RANGE.0, THICKNESS_RANGE.1
                ),
            );
        }
        if !(self.poisson_ratio > -1.0 && self.poisson_ratio < 0.5) {
            return bad("poisson_ratio", "must lie in (-1, 0.5)");
        }
        if self.thickness.is_some_and(|t| !positive(t)) {
            return bad("thickness", "must be a positive number");
        }
        if self.elastic_limit_strain.is_some_and(|e| !positive(e)) {
            return bad("elastic_limit_strain", "must be a positive number");
        }
        Ok(())
    }

    /// The plane-stress thickness: as given, else 1.
    pub fn thickness(&self) -> f64 {
        self.thickness.unwrap_or(1.0)
    }

    /// The elastic-limit strain, which deform closure needs.
    pub fn elastic_limit(&self) -> Result<f64, PartError> {
        self.elastic_limit_strain.ok_or_else(|| {
            invalid("field `material.elastic_limit_strain`: missing (the elastic limit bounds the squeeze)")
        })
    }

    /// The thickness of a sheet, which a plate model cannot guess.
    pub fn sheet_thickness(&self) -> Result<f64, PartError> {
        self.thickness.ok_or_else(|| {
            invalid("field `material.thickness`: missing (a sheet needs its thickness)")
        })
    }
}

/// How to mesh the part: `{"max_area"}` or `{"size"}` (with an optional
/// `min_angle`), `{"file"}` or `{"nodes", "triangles"}`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(
    untagged,
    expecting = "expected {\"max_area\"}, {\"size\"}, {\"file\"} or {\"nodes\", \"triangles\"}"
)]
pub enum MeshSpec {
    /// An explicit mesh.
    Inline {
        /// Node coordinates.
        nodes: Vec<[f64; 2]>,
        /// Triangles as node indices (0-based).
        triangles: Vec<[usize; 3]>,
    },
    /// A mesh file: `.msh` (Gmsh ASCII) or `.json` (`{"nodes", "triangles"}`),
    /// relative to the part file.
    File {
        /// The path.
        file: String,
    },
    /// Refine to a largest triangle area.
    MaxArea {
        /// Largest triangle area.
        max_area: f64,
        /// Smallest angle in degrees (≤ 30; default 30).
        #[serde(default)]
        min_angle: Option<f64>,
    },
    /// Refine to an element size h (max area √3/4 h²).
    Size {
        /// Target edge length.
        size: f64,
        /// Smallest angle in degrees (≤ 30; default 30).
        #[serde(default)]
        min_angle: Option<f64>,
    },
}

/// The part file of the CLI, one for every subcommand (every section
/// optional; see the module docs). Unknown top-level keys are ignored, so
/// that a file can carry what other tools need.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PartFile {
    /// The outline, either orientation: vertices `[x, y]`, or `[x, y, bulge]`
    /// where the piece to the next vertex is a circular arc (see [`Loop`]).
    #[serde(default)]
    pub outer: Option<Loop>,
    /// Holes: loops like `outer`, or `{"circle": [cx, cy, r]}`.
    #[serde(default)]
    pub holes: Vec<Loop>,
    /// A smooth closed boundary instead of `outer`.
    #[serde(default)]
    pub curve: Option<CurveSpec>,
    /// Material constants.
    #[serde(default)]
    pub material: Option<Material>,
    /// How to mesh the part (default: element size 1/20 of the outline's bounding-box diagonal).
    #[serde(default)]
    pub mesh: Option<MeshSpec>,
    /// The jaw radius of the gripper meant for this part (`fixel vgrip`'s default).
    #[serde(default)]
    pub jaw_radius: Option<f64>,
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
    /// The material, validated; an error when the part file has none.
    pub fn material(&self) -> Result<Material, PartError> {
        let m = self
            .material
            .ok_or_else(|| invalid("field `material`: missing (the part's elastic constants)"))?;
        m.validate()?;
        Ok(m)
    }

    /// The outline and holes with their arcs, unchecked; an error for a
    /// curved part.
    pub fn outline(&self) -> Result<Outline, PartError> {
        let outer = self.outer.clone().ok_or_else(|| {
            invalid("field `outer`: missing (this needs a polygonal outline, not a `curve`)")
        })?;
        Ok(Outline {
            outer,
            holes: self.holes.clone(),
        })
    }

    /// The polygon of the outline and holes, arcs flattened at the default
    /// tolerance ([`Outline::polygon`]), validated; an error for a curved part.
    pub fn polygon(&self) -> Result<Polygon, PartError> {
        Ok(self.outline()?.polygon()?)
    }

    /// The element size of the mesh generated from the outline: the file's
    /// `mesh.size`, the size of an equilateral triangle of its `max_area`,
    /// or a twentieth of the outline's diagonal when the file names no mesh.
    /// `None` for a given mesh (inline or a file), which cannot be regenerated.
    pub fn element_size(&self) -> Option<f64> {
        match &self.mesh {
            Some(MeshSpec::Size { size, .. }) => Some(*size),
            Some(MeshSpec::MaxArea { max_area, .. }) => Some(area_size(*max_area)),
            None => self.outline().ok().map(|o| o.diagonal() / 20.0),
            Some(MeshSpec::Inline { .. } | MeshSpec::File { .. }) => None,
        }
    }

    /// Meshes the outline into triangles of area at most `max_area` (see
    /// [`size_area`] for an element size) and the file's smallest angle
    /// (default 30°). Arcs become chords no longer than the element size; the
    /// `pins` that lie on the boundary (within 1e-6 of the diagonal, as
    /// [`crate::deform::Model::jaw_node`] asks) become mesh nodes.
    pub fn mesh_outline(&self, max_area: f64, pins: &[P2]) -> Result<Mesh, MeshError> {
        if !(max_area.is_finite() && max_area > 0.0) {
            return Err(MeshError::Invalid(format!(
                "the largest triangle area must be a positive number, got {max_area}"
            )));
        }
        let outline = self.outline().map_err(|_| {
            MeshError::Invalid("field `outer`: missing (needed to mesh the part)".into())
        })?;
        let h = area_size(max_area);
        let mut poly = outline.polygon_at(ARC_SAGITTA * outline.diagonal(), h)?;
        let tol = 1e-6 * crate::geom::bbox_diag(&poly.outer);
        for &q in pins {
            poly.insert_on_edge(q, tol, tol);
        }
        let angle = match &self.mesh {
            Some(MeshSpec::MaxArea { min_angle, .. } | MeshSpec::Size { min_angle, .. }) => {
                *min_angle
            }
            _ => None,
        };
        mesh_polygon(&poly.outer, &poly.holes, max_area, angle.unwrap_or(30.0))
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
            (None, Some(_)) => Ok(Shape::Polygon(self.polygon()?)),
        }
    }
}
