//! Reading a part file: its polygon (`fixel vgrip`, also from DXF) or its
//! mesh (`fixel deform`). The one part file of
//! [`crate::part::PartFile`] (outline, holes, material, mesh spec), its
//! material validated, its mesh generated (spade) or read ([`super::gmsh`]).

use crate::error::{CliError, input_err};
use crate::fem::mesh::Mesh;
use crate::geom::{P2, Polygon};
use crate::part::{Material, MeshSpec, PartFile, size_area};
use std::path::Path;

/// A part read from its file and meshed.
#[derive(Debug, Clone)]
pub struct Meshed {
    /// The part file as read.
    pub part: PartFile,
    /// Its material, validated.
    pub material: Material,
    /// Its mesh, validated.
    pub mesh: Mesh,
}

/// Builds the mesh of a part. `dir` resolves relative mesh-file paths;
/// `size_override` replaces the part file's element size when given; the
/// points of `pins` that lie on the boundary become mesh nodes (the jaws).
/// Arcs are flattened to chords no longer than the element size.
pub fn mesh_part(
    part: &PartFile,
    dir: &Path,
    size_override: Option<f64>,
    pins: &[P2],
) -> Result<Mesh, CliError> {
    let from_poly = |max_area: f64| Ok(part.mesh_outline(max_area, pins)?);
    if let Some(h) = size_override {
        if !(h.is_finite() && h > 0.0) {
            return Err(input_err(format!(
                "--size: the element size must be a positive number, got {h}"
            )));
        }
        return from_poly(size_area(h));
    }
    match &part.mesh {
        None => {
            let h = part
                .element_size()
                .ok_or_else(|| input_err("field `outer`: missing (needed to mesh the part)"))?;
            from_poly(size_area(h))
        }
        Some(MeshSpec::MaxArea { max_area, .. }) => from_poly(*max_area),
        Some(MeshSpec::Size { size, .. }) => {
            if !(size.is_finite() && *size > 0.0) {
                return Err(input_err("field `mesh.size`: must be a positive number"));
            }
            from_poly(size_area(*size))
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

/// Loads and meshes the part; jaw points on the boundary become mesh nodes.
pub fn load_mesh(path: &Path, size: Option<f64>, pins: &[P2]) -> Result<Meshed, CliError> {
    let part: PartFile = super::load(path)?;
    let place = path.display().to_string();
    let material = part.material().map_err(|e| CliError::from(e).at(&place))?;
    let dir = path.parent().unwrap_or(Path::new("."));
    let mesh = mesh_part(&part, dir, size, pins).map_err(|e| e.at(&place))?;
    Ok(Meshed {
        part,
        material,
        mesh,
    })
}

/// Loads a part's polygon from its part file (JSON/TOML) or a DXF drawing
/// (the entities of `layer`; see [`super::dxf`]), arcs flattened at the
/// default tolerance with their points marked smooth, validated, with the
/// part file's jaw radius (`fixel vgrip`).
pub fn load_polygon(path: &Path, layer: Option<&str>) -> Result<(Polygon, Option<f64>), CliError> {
    let is_dxf = path
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("dxf"));
    let place = path.display().to_string();
    let (poly, r) = if is_dxf {
        let outline = crate::io::dxf::load_outline(path, layer)?;
        let poly = outline
            .polygon()
            .map_err(|e| CliError::from(e).at(&place))?;
        (poly, None)
    } else {
        if layer.is_some() {
            return Err(input_err(format!(
                "--layer: {place} is not a DXF drawing (layers are a DXF notion)"
            )));
        }
        let p: PartFile = super::load(path)?;
        let poly = p.polygon().map_err(|e| CliError::from(e).at(&place))?;
        (poly, p.jaw_radius)
    };
    if let Some(x) = r.filter(|x| !valid_radius(*x)) {
        return Err(input_err(format!(
            "{place}: field `jaw_radius`: must be a finite number >= 0, got {x}"
        )));
    }
    Ok((poly, r))
}

/// A jaw radius fixel can use: finite and not negative.
pub fn valid_radius(r: f64) -> bool {
    r.is_finite() && r >= 0.0
}
