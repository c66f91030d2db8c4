//! VTK XML unstructured grids (`.vtu`, ASCII) of triangle meshes, for ParaView.
//!
//! Written by hand rather than with `vtkio`: its last stable release (0.6.3)
//! is from 2021 on old nom and quick-xml, the next one is a prerelease on a
//! fork of quick-xml, and its default features pull in a C library; what
//! fixel writes (points, triangles, a few named arrays) is this one function.

use crate::fem::mesh::Mesh;
use std::fmt::Write;

/// The values of a named array: one per point (or cell), as scalars or as
/// 3-vectors (planar vectors take 0 as their z).
#[derive(Clone, Copy, Debug)]
pub enum Values<'a> {
    /// One number each.
    Scalars(&'a [f64]),
    /// Three numbers each.
    Vectors(&'a [[f64; 3]]),
}

/// A named array of point or cell data.
#[derive(Clone, Copy, Debug)]
pub struct Field<'a> {
    /// The array's name in ParaView.
    pub name: &'a str,
    /// Its values.
    pub values: Values<'a>,
}

/// The `.vtu` text of `mesh` (z = 0) with point and cell data. The first
/// vector field of the points and the first scalar field of the cells are
/// the ones ParaView shows by default.
pub fn unstructured_grid(mesh: &Mesh, point: &[Field<'_>], cell: &[Field<'_>]) -> String {
    let (n, ne) = (mesh.nodes.len(), mesh.tris.len());
    let mut s = format!(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">\n<UnstructuredGrid>\n<Piece NumberOfPoints=\"{n}\" NumberOfCells=\"{ne}\">\n<Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n"
    );
    for p in &mesh.nodes {
        let _ = writeln!(s, "{} {} 0", p[0], p[1]);
    }
    s += "</DataArray>\n</Points>\n";
    data_section(&mut s, "PointData", "Vectors", point);
    data_section(&mut s, "CellData", "Scalars", cell);
    s += "<Cells>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
    for t in &mesh.tris {
        let _ = writeln!(s, "{} {} {}", t[0], t[1], t[2]);
    }
    s += "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
    for k in 0..ne {
        let _ = writeln!(s, "{}", 3 * (k + 1));
    }
    // VTK cell type 5 is the linear triangle.
    s += "</DataArray>\n<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n";
    s += &"5\n".repeat(ne);
    s += "</DataArray>\n</Cells>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n";
    s
}

/// `<PointData Vectors="…">` or `<CellData Scalars="…">` with its arrays.
fn data_section(s: &mut String, tag: &str, default_kind: &str, fields: &[Field<'_>]) {
    let default = fields.iter().find(|f| match f.values {
        Values::Vectors(_) => default_kind == "Vectors",
        Values::Scalars(_) => default_kind == "Scalars",
    });
    match default {
        Some(f) => {
            let _ = writeln!(s, "<{tag} {default_kind}=\"{}\">", f.name);
        }
        None => {
            let _ = writeln!(s, "<{tag}>");
        }
    }
    for f in fields {
        match f.values {
            Values::Vectors(v) => {
                let _ = writeln!(
                    s,
                    "<DataArray type=\"Float64\" Name=\"{}\" NumberOfComponents=\"3\" format=\"ascii\">",
                    f.name
                );
                for x in v {
                    let _ = writeln!(s, "{} {} {}", x[0], x[1], x[2]);
                }
            }
            Values::Scalars(v) => {
                let _ = writeln!(
                    s,
                    "<DataArray type=\"Float64\" Name=\"{}\" format=\"ascii\">",
                    f.name
                );
                for x in v {
                    let _ = writeln!(s, "{x}");
                }
            }
        }
        s.push_str("</DataArray>\n");
    }
    let _ = writeln!(s, "</{tag}>");
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A unit square of two triangles: every array has one entry per point
    /// or cell, offsets count three nodes a cell, and the numbers round-trip.
    #[test]
    fn two_triangles() {
        let mesh = Mesh {
            nodes: vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]],
            tris: vec![[0, 1, 2], [0, 2, 3]],
        };
        let u = [
            [0.1, 0.0, 0.0],
            [0.2, 0.0, 0.0],
            [0.2, -0.1, 0.0],
            [0.1, -0.1, 0.0],
        ];
        let e = [0.5, -0.25];
        let s = unstructured_grid(
            &mesh,
            &[Field {
                name: "displacement",
                values: Values::Vectors(&u),
            }],
            &[Field {
                name: "strain",
                values: Values::Scalars(&e),
            }],
        );
        assert!(s.contains("NumberOfPoints=\"4\" NumberOfCells=\"2\""));
        assert!(s.contains("<PointData Vectors=\"displacement\">"));
        assert!(s.contains("<CellData Scalars=\"strain\">"));
        let block = |name: &str| -> Vec<String> {
            let start = s.find(&format!("Name=\"{name}\"")).expect("array");
            let body = &s[s[start..].find('\n').expect("line") + start + 1..];
            body[..body.find("</DataArray>").expect("end")]
                .lines()
                .map(str::to_string)
                .collect()
        };
        assert_eq!(
            block("displacement"),
            ["0.1 0 0", "0.2 0 0", "0.2 -0.1 0", "0.1 -0.1 0"]
        );
        assert_eq!(block("strain"), ["0.5", "-0.25"]);
        assert_eq!(block("connectivity"), ["0 1 2", "0 2 3"]);
        assert_eq!(block("offsets"), ["3", "6"]);
        assert_eq!(block("types"), ["5", "5"]);
        assert!(s.trim_end().ends_with("</VTKFile>"));
    }
}
