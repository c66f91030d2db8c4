//! The part file of `fixel deform`: a polygon outline with holes, a
//! plane-stress material and how to mesh it (see shared CLI.md), read into
//! a validated [`Mesh`].
//!
//! NOTE: this is the second part-file reader beside [`crate::part::PartFile`]
//! (which also reads curves); the two are to become one part model.

use crate::error::{CliError, input_err};
use crate::fem::Material;
use crate::fem::mesh::{Mesh, mesh_polygon};
use crate::geom::P2;
use serde::Deserialize;
use std::path::Path;

/// How the part is meshed (the `mesh` field of a part file).
#[derive(Deserialize, Debug, Clone, PartialEq)]
#[serde(untagged)]
pub enum MeshSpec {
    /// Inline mesh.
    Inline {
        /// Node coordinates.
        nodes: Vec<P2>,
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

/// A part file (minimal: polygon outline, holes, material, mesh).
#[derive(Deserialize, Debug, Clone, PartialEq)]
pub struct PartFile {
    /// Outer boundary, either orientation.
    #[serde(default)]
    pub outer: Option<Vec<P2>>,
    /// Holes.
    #[serde(default)]
    pub holes: Vec<Vec<P2>>,
    /// Material.
    pub material: Material,
    /// Mesh specification (default: size = 1/20 of the bounding-box diagonal).
    #[serde(default)]
    pub mesh: Option<MeshSpec>,
}

impl PartFile {
    /// Builds the mesh of this part. `dir` resolves relative mesh-file paths;
    /// `size_override` replaces the part file's element size when given.
    pub fn mesh(&self, dir: &Path, size_override: Option<f64>) -> Result<Mesh, CliError> {
        self.material.validate()?;
        let from_poly = |max_area: f64, angle: Option<f64>| -> Result<Mesh, CliError> {
            let outer = self
                .outer
                .as_ref()
                .ok_or_else(|| input_err("field `outer`: missing (needed to mesh the part)"))?;
            Ok(mesh_polygon(
                outer,
                &self.holes,
                max_area,
                angle.unwrap_or(30.0),
            )?)
        };
        let area_of = |h: f64| 3f64.sqrt() / 4.0 * h * h;
        if let Some(h) = size_override {
            if !(h.is_finite() && h > 0.0) {
                return Err(input_err("element size must be a positive number"));
            }
            let angle = match &self.mesh {
                Some(MeshSpec::MaxArea { min_angle, .. })
                | Some(MeshSpec::Size { min_angle, .. }) => *min_angle,
                _ => None,
            };
            return from_poly(area_of(h), angle);
        }
        match &self.mesh {
            None => {
                let outer = self
                    .outer
                    .as_ref()
                    .ok_or_else(|| input_err("field `outer`: missing (needed to mesh the part)"))?;
                from_poly(area_of(crate::geom::bbox_diag(outer) / 20.0), None)
            }
            Some(MeshSpec::MaxArea {
                max_area,
                min_angle,
            }) => from_poly(*max_area, *min_angle),
            Some(MeshSpec::Size { size, min_angle }) => {
                if !(size.is_finite() && *size > 0.0) {
                    return Err(input_err("field `mesh.size`: must be a positive number"));
                }
                from_poly(area_of(*size), *min_angle)
            }
            Some(MeshSpec::Inline { nodes, triangles }) => {
                let mut m = Mesh {
                    nodes: nodes.clone(),
                    tris: triangles.clone(),
                };
                m.validate()
                    .map_err(|e| CliError::from(e.at("field `mesh`")))?;
                Ok(m)
            }
            Some(MeshSpec::File { file }) => super::gmsh::read_mesh_file(&dir.join(file)),
        }
    }
}

/// Loads and meshes the part; jaw points on the outline become mesh vertices.
pub fn load_mesh(
    path: &Path,
    size: Option<f64>,
    pins: &[P2],
) -> Result<(PartFile, Mesh), CliError> {
    let mut part: PartFile = super::load(path)?;
    if let Some(outer) = part.outer.as_mut() {
        for &q in pins {
            insert_on_edge(outer, q);
        }
    }
    let dir = path.parent().unwrap_or(Path::new("."));
    let mesh = part
        .mesh(dir, size)
        .map_err(|e| e.at(&path.display().to_string()))?;
    Ok((part, mesh))
}

fn insert_on_edge(ring: &mut Vec<P2>, q: P2) {
    let n = ring.len();
    let scale = ring
        .iter()
        .fold(0.0f64, |m, p| m.max(p[0].abs()).max(p[1].abs()))
        .max(1.0);
    for i in 0..n {
        let (a, b) = (ring[i], ring[(i + 1) % n]);
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let l2 = dx * dx + dy * dy;
        let s = ((q[0] - a[0]) * dx + (q[1] - a[1]) * dy) / l2;
        let d = ((q[0] - a[0]) * dy - (q[1] - a[1]) * dx).abs() / l2.sqrt();
        if d < 1e-9 * scale && s > 1e-6 && s < 1.0 - 1e-6 {
            ring.insert(i + 1, q);
            return;
        }
    }
}
