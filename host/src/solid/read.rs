//! Mesh files in: STL (binary or ASCII, by `stl_io`) and Wavefront OBJ
//! (by `tobj`, polygons triangulated), chosen by the file extension.
//!
//! The size is checked before the file is parsed: a binary STL states its
//! triangle count in its header, and a text file's size bounds its count.

use super::{SolidError, Soup, V3};
use std::path::Path;

/// The most triangles a mesh may have: about 300 bytes each in memory once
/// checked and indexed (BVH, normals, areas), so 3 GB at the limit.
pub const MAX_TRIANGLES: usize = 10_000_000;

/// Bytes of one triangle in a binary STL (normal, 3 vertices, attribute).
const STL_TRIANGLE_BYTES: u64 = 50;
/// The shortest text that can state one triangle: an OBJ `f 1 2 3\n` line.
const TEXT_TRIANGLE_BYTES: u64 = 8;

/// Reads a mesh file (`.stl` or `.obj`).
pub fn read_mesh(path: &Path) -> Result<Soup, SolidError> {
    let name = path.display();
    let err = |m: String| SolidError::Read(format!("{name}: {m}"));
    let bytes = std::fs::metadata(path)
        .map_err(|e| err(format!("cannot read: {e}")))?
        .len();
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    let soup = match ext.as_deref() {
        Some("stl") => {
            check_size(&name.to_string(), stl_triangle_bound(path, bytes)?)?;
            read_stl(path).map_err(err)?
        }
        Some("obj") => {
            check_size(&name.to_string(), bytes / TEXT_TRIANGLE_BYTES)?;
            read_obj(path).map_err(err)?
        }
        _ => {
            return Err(err(
                "unknown mesh format: the file name must end in .stl or .obj".into(),
            ));
        }
    };
    if soup.triangles.is_empty() {
        return Err(err("the mesh has no triangles".into()));
    }
    check_size(&name.to_string(), soup.triangles.len() as u64)?;
    Ok(soup)
}

fn check_size(name: &str, triangles: u64) -> Result<(), SolidError> {
    if triangles > MAX_TRIANGLES as u64 {
        return Err(SolidError::TooLarge(format!(
            "{name}: up to {triangles} triangles (about {} MB once indexed); the limit is {MAX_TRIANGLES}",
            triangles.saturating_mul(300) / 1_000_000
        )));
    }
    Ok(())
}

/// The triangle count a binary STL's header states when the file's size
/// matches it; otherwise (ASCII) the bound its size gives.
fn stl_triangle_bound(path: &Path, bytes: u64) -> Result<u64, SolidError> {
    use std::io::Read;
    let mut head = [0u8; 84];
    let mut f = std::fs::File::open(path)
        .map_err(|e| SolidError::Read(format!("{}: cannot read: {e}", path.display())))?;
    if bytes >= 84 && f.read_exact(&mut head).is_ok() {
        let n = u64::from(u32::from_le_bytes([head[80], head[81], head[82], head[83]]));
        if 84 + n * STL_TRIANGLE_BYTES == bytes {
            return Ok(n);
        }
    }
    Ok(bytes / STL_TRIANGLE_BYTES)
}

fn read_stl(path: &Path) -> Result<Soup, String> {
    let file = std::fs::File::open(path).map_err(|e| format!("cannot read: {e}"))?;
    let mut reader = std::io::BufReader::new(file);
    let mesh = stl_io::read_stl(&mut reader).map_err(|e| format!("not a valid STL: {e}"))?;
    let vertices = mesh.vertices.iter().map(|v| v.0.map(f64::from)).collect();
    let triangles = mesh
        .faces
        .iter()
        .map(|f| {
            let [a, b, c] = f.vertices;
            Ok([index(a)?, index(b)?, index(c)?])
        })
        .collect::<Result<_, String>>()?;
    Ok(Soup {
        vertices,
        triangles,
    })
}

fn index(i: usize) -> Result<u32, String> {
    u32::try_from(i).map_err(|_| format!("vertex index {i} is beyond u32"))
}

fn read_obj(path: &Path) -> Result<Soup, String> {
    let opts = tobj::LoadOptions {
        triangulate: true,
        ignore_points: true,
        ignore_lines: true,
        ..Default::default()
    };
    let (models, _materials) =
        tobj::load_obj(path, &opts).map_err(|e| format!("not a valid OBJ: {e}"))?;
    let mut soup = Soup::default();
    for m in &models {
        let base = index(soup.vertices.len())?;
        let p = &m.mesh.positions;
        soup.vertices
            .extend(p.chunks_exact(3).map(|c| -> V3 { [c[0], c[1], c[2]] }));
        for t in m.mesh.indices.chunks_exact(3) {
            let count = (p.len() / 3) as u32;
            if t.iter().any(|&i| i >= count) {
                return Err(format!(
                    "object `{}`: a face refers to a vertex that is not there",
                    m.name
                ));
            }
            soup.triangles.push([base + t[0], base + t[1], base + t[2]]);
        }
    }
    Ok(soup)
}
