//! Mesh files: Gmsh ASCII `.msh` (2.2 and 4.1) and JSON `{"nodes", "triangles"}`.

use crate::error::{CliError, input_err};
use crate::fem::mesh::Mesh;
use crate::geom::P2;
use serde::Deserialize;
use std::collections::HashMap;
use std::path::Path;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct MeshJson {
    nodes: Vec<P2>,
    triangles: Vec<[usize; 3]>,
}

/// Reads a mesh file: `.msh` (Gmsh ASCII 2.2 or 4.1) or JSON `{"nodes", "triangles"}`.
pub fn read_mesh_file(path: &Path) -> Result<Mesh, CliError> {
    let is_msh = path
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("msh"));
    let mut m = if is_msh {
        let text = std::fs::read_to_string(path)
            .map_err(|e| input_err(format!("{}: cannot read: {e}", path.display())))?;
        parse_msh(&text).map_err(|e| e.at(&path.display().to_string()))?
    } else {
        let j: MeshJson = crate::io::load(path)?;
        Mesh {
            nodes: j.nodes,
            tris: j.triangles,
        }
    };
    m.validate()
        .map_err(|e| CliError::from(e).at(&path.display().to_string()))?;
    Ok(m)
}

/// Parses a Gmsh ASCII mesh (format 2.2 or 4.1): nodes (z ignored) and
/// 3-node triangles (element type 2); other elements are skipped.
pub fn parse_msh(text: &str) -> Result<Mesh, CliError> {
    let mut lines = text.lines().map(str::trim).enumerate();
    let mut version = 2.2f64;
    let mut tags: Vec<usize> = Vec::new();
    let mut coords: Vec<P2> = Vec::new();
    let mut raw_tris: Vec<[usize; 3]> = Vec::new();
    let bad = |l: usize, m: &str| input_err(format!("line {}: {m}", l + 1));
    let nums = |l: usize, s: &str| -> Result<Vec<f64>, CliError> {
        s.split_whitespace()
            .map(|w| {
                w.parse::<f64>()
                    .map_err(|_| bad(l, &format!("not a number: `{w}`")))
            })
            .collect()
    };
    let next =
        |lines: &mut dyn Iterator<Item = (usize, &str)>| -> Result<(usize, String), CliError> {
            lines
                .next()
                .map(|(l, s)| (l, s.to_string()))
                .ok_or_else(|| input_err("unexpected end of file"))
        };
    while let Some((l, line)) = lines.next() {
        match line {
            "$MeshFormat" => {
                let (l2, s) = next(&mut lines)?;
                let v = nums(l2, &s)?;
                version = *v.first().ok_or_else(|| bad(l2, "missing version"))?;
                if v.get(1).copied().unwrap_or(0.0) != 0.0 {
                    return Err(bad(
                        l2,
                        "binary .msh files are not supported (save as ASCII)",
                    ));
                }
            }
            "$Nodes" => {
                let (l2, s) = next(&mut lines)?;
                let h = nums(l2, &s)?;
                if version >= 4.0 {
                    let blocks = *h.first().ok_or_else(|| bad(l2, "bad $Nodes header"))? as usize;
                    for _ in 0..blocks {
                        let (lb, s) = next(&mut lines)?;
                        let b = nums(lb, &s)?;
                        let cnt =
                            *b.get(3).ok_or_else(|| bad(lb, "bad node block header"))? as usize;
                        let mut bt = Vec::with_capacity(cnt);
                        for _ in 0..cnt {
                            let (lt, s) = next(&mut lines)?;
                            bt.push(
                                *nums(lt, &s)?
                                    .first()
                                    .ok_or_else(|| bad(lt, "missing node tag"))?
                                    as usize,
                            );
                        }
                        for &t in &bt {
                            let (lc, s) = next(&mut lines)?;
                            let c = nums(lc, &s)?;
                            if c.len() < 2 {
                                return Err(bad(lc, "node needs x y z"));
                            }
                            tags.push(t);
                            coords.push([c[0], c[1]]);
                        }
                    }
                } else {
                    let cnt = *h.first().ok_or_else(|| bad(l2, "bad $Nodes header"))? as usize;
                    for _ in 0..cnt {
                        let (lc, s) = next(&mut lines)?;
                        let c = nums(lc, &s)?;
                        if c.len() < 3 {
                            return Err(bad(lc, "node needs tag x y z"));
                        }
                        tags.push(c[0] as usize);
                        coords.push([c[1], c[2]]);
                    }
                }
            }
            "$Elements" => {
                let (l2, s) = next(&mut lines)?;
                let h = nums(l2, &s)?;
                if version >= 4.0 {
                    let blocks =
                        *h.first().ok_or_else(|| bad(l2, "bad $Elements header"))? as usize;
                    for _ in 0..blocks {
                        let (lb, s) = next(&mut lines)?;
                        let b = nums(lb, &s)?;
                        if b.len() < 4 {
                            return Err(bad(lb, "bad element block header"));
                        }
                        let (ty, cnt) = (b[2] as usize, b[3] as usize);
                        for _ in 0..cnt {
                            let (le, s) = next(&mut lines)?;
                            if ty == 2 {
                                let e = nums(le, &s)?;
                                if e.len() < 4 {
                                    return Err(bad(le, "triangle needs tag n1 n2 n3"));
                                }
                                raw_tris.push([e[1] as usize, e[2] as usize, e[3] as usize]);
                            }
                        }
                    }
                } else {
                    let cnt = *h.first().ok_or_else(|| bad(l2, "bad $Elements header"))? as usize;
                    for _ in 0..cnt {
                        let (le, s) = next(&mut lines)?;
                        let e = nums(le, &s)?;
                        if e.len() < 3 {
                            return Err(bad(le, "bad element line"));
                        }
                        if e[1] as usize == 2 {
                            let nt = e[2] as usize;
                            if e.len() < 3 + nt + 3 {
                                return Err(bad(le, "triangle needs 3 nodes"));
                            }
                            raw_tris.push([
                                e[3 + nt] as usize,
                                e[4 + nt] as usize,
                                e[5 + nt] as usize,
                            ]);
                        }
                    }
                }
            }
            _ => {
                let _ = l;
            }
        }
    }
    if coords.is_empty() || raw_tris.is_empty() {
        return Err(input_err("no nodes or no triangles (element type 2) found"));
    }
    // keep only nodes used by triangles, renumbered
    let by_tag: HashMap<usize, usize> = tags.iter().enumerate().map(|(i, &t)| (t, i)).collect();
    let mut map: HashMap<usize, usize> = HashMap::new();
    let mut mesh = Mesh::default();
    for (k, t) in raw_tris.iter().enumerate() {
        let mut tri = [0; 3];
        for (c, tag) in t.iter().enumerate() {
            let i = *by_tag.get(tag).ok_or_else(|| {
                input_err(format!("triangle {k} refers to unknown node tag {tag}"))
            })?;
            let next = map.len();
            let id = *map.entry(i).or_insert(next);
            if id == mesh.nodes.len() {
                mesh.nodes.push(coords[i]);
            }
            tri[c] = id;
        }
        mesh.tris.push(tri);
    }
    Ok(mesh)
}
