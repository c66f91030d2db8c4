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
/// 3-node triangles (element type 2). Points and line elements (the
/// boundary's physical groups) are skipped; any other element (quadrangles,
/// second-order triangles, volumes) is an error naming it, since leaving it
/// out would leave a hole in the part. The counts in the section headers
/// must match what follows.
pub fn parse_msh(text: &str) -> Result<Mesh, CliError> {
    let mut r = Reader {
        lines: text.lines().map(str::trim).enumerate(),
    };
    let mut version = None;
    let mut nodes = Nodes::default();
    let mut tris: Vec<[usize; 3]> = Vec::new();
    while let Some((l, line)) = r.lines.next() {
        match line {
            "$MeshFormat" => version = Some(format(&mut r)?),
            "$Nodes" => nodes = read_nodes(&mut r, version.ok_or_else(|| no_format(l))?)?,
            "$Elements" => tris = read_elements(&mut r, version.ok_or_else(|| no_format(l))?)?,
            _ => {}
        }
    }
    if nodes.coords.is_empty() || tris.is_empty() {
        return Err(input_err("no nodes or no triangles (element type 2) found"));
    }
    renumber(&nodes, &tris)
}

/// The two layouts of the node and element sections.
#[derive(Clone, Copy, PartialEq)]
enum Version {
    V2,
    V4,
}

/// Node tags and coordinates as read.
#[derive(Default)]
struct Nodes {
    tags: Vec<usize>,
    coords: Vec<P2>,
}

/// The lines of a `.msh` file with their numbers.
struct Reader<'a, I: Iterator<Item = (usize, &'a str)>> {
    lines: I,
}

impl<'a, I: Iterator<Item = (usize, &'a str)>> Reader<'a, I> {
    fn next(&mut self) -> Result<(usize, &'a str), CliError> {
        self.lines
            .next()
            .ok_or_else(|| input_err("unexpected end of file"))
    }
    /// The next line as numbers.
    fn floats(&mut self) -> Result<(usize, Vec<f64>), CliError> {
        self.parsed("a number")
    }
    /// The next line as non-negative integers (tags, counts, types).
    fn ints(&mut self) -> Result<(usize, Vec<usize>), CliError> {
        self.parsed("a non-negative integer")
    }
    /// The next line as words of type `T` (`what` names it in the error).
    fn parsed<T: std::str::FromStr>(&mut self, what: &str) -> Result<(usize, Vec<T>), CliError> {
        let (l, s) = self.next()?;
        let v = s
            .split_whitespace()
            .map(|w| {
                w.parse::<T>()
                    .map_err(|_| bad(l, &format!("not {what}: `{w}`")))
            })
            .collect::<Result<_, _>>()?;
        Ok((l, v))
    }
    /// The next line must be `end` (a section longer than its header says).
    fn end(&mut self, end: &str) -> Result<(), CliError> {
        let (l, s) = self.next()?;
        if s == end {
            Ok(())
        } else {
            Err(bad(
                l,
                &format!("expected `{end}` (more entries than the section header counts)"),
            ))
        }
    }
}

fn bad(l: usize, m: &str) -> CliError {
    input_err(format!("line {}: {m}", l + 1))
}

fn no_format(l: usize) -> CliError {
    bad(l, "section before `$MeshFormat`")
}

/// `$MeshFormat`: version 2.x or 4.1, ASCII.
fn format<'a, I: Iterator<Item = (usize, &'a str)>>(
    r: &mut Reader<'a, I>,
) -> Result<Version, CliError> {
    let (l, v) = r.floats()?;
    if v.get(1).copied().unwrap_or(0.0) != 0.0 {
        return Err(bad(
            l,
            "binary .msh files are not supported (save as ASCII)",
        ));
    }
    match v.first().copied() {
        Some(x) if (2.0..3.0).contains(&x) => Ok(Version::V2),
        Some(4.1) => Ok(Version::V4),
        Some(x) => Err(bad(
            l,
            &format!("format version {x} is not supported (save as version 4.1 or 2.2)"),
        )),
        None => Err(bad(l, "missing version")),
    }
}

/// `$Nodes`: tags and x, y of every node (v2: `tag x y z` lines; v4:
/// entity blocks of tags, then coordinates).
fn read_nodes<'a, I: Iterator<Item = (usize, &'a str)>>(
    r: &mut Reader<'a, I>,
    version: Version,
) -> Result<Nodes, CliError> {
    let mut n = Nodes::default();
    let (l, h) = r.ints()?;
    if version == Version::V2 {
        let cnt = *h.first().ok_or_else(|| bad(l, "bad $Nodes header"))?;
        for _ in 0..cnt {
            let (lc, c) = r.floats()?;
            let [t, x, y, ..] = c[..] else {
                return Err(bad(lc, "node needs tag x y z"));
            };
            n.tags.push(tag(lc, t)?);
            n.coords.push([x, y]);
        }
    } else {
        let [blocks, total, ..] = h[..] else {
            return Err(bad(l, "bad $Nodes header"));
        };
        for _ in 0..blocks {
            let (lb, b) = r.ints()?;
            let cnt = *b.get(3).ok_or_else(|| bad(lb, "bad node block header"))?;
            let first = n.tags.len();
            for _ in 0..cnt {
                let (lt, t) = r.ints()?;
                n.tags
                    .push(*t.first().ok_or_else(|| bad(lt, "missing node tag"))?);
            }
            for _ in first..n.tags.len() {
                let (lc, c) = r.floats()?;
                let [x, y, ..] = c[..] else {
                    return Err(bad(lc, "node needs x y z"));
                };
                n.coords.push([x, y]);
            }
        }
        if n.tags.len() != total {
            return Err(bad(
                l,
                &format!(
                    "the header counts {total} nodes, the blocks hold {}",
                    n.tags.len()
                ),
            ));
        }
    }
    r.end("$EndNodes")?;
    Ok(n)
}

/// A node tag written as a number in a v2 node line.
fn tag(l: usize, t: f64) -> Result<usize, CliError> {
    if t >= 0.0 && t.fract() == 0.0 && t < 2f64.powi(53) {
        Ok(t as usize)
    } else {
        Err(bad(
            l,
            &format!("node tag {t} is not a non-negative integer"),
        ))
    }
}

/// What to do with an element of Gmsh type `ty`: `Ok(true)` keep (3-node
/// triangle), `Ok(false)` skip (points and lines: boundary groups), an
/// error for anything else.
fn element_kept(l: usize, ty: usize) -> Result<bool, CliError> {
    let name = match ty {
        2 => return Ok(true),
        1 | 8 | 15 | 26 | 27 | 28 => return Ok(false),
        3 => "4-node quadrangle",
        9 => "6-node triangle",
        10 | 16 => "second-order quadrangle",
        4..=7 | 11..=14 | 17..=19 => "3-D element",
        _ => "element",
    };
    Err(bad(
        l,
        &format!(
            "element type {ty} ({name}): fixel meshes are 3-node triangles (in Gmsh: Mesh.ElementOrder = 1, no recombination)"
        ),
    ))
}

/// `$Elements`: the node tags of every 3-node triangle.
fn read_elements<'a, I: Iterator<Item = (usize, &'a str)>>(
    r: &mut Reader<'a, I>,
    version: Version,
) -> Result<Vec<[usize; 3]>, CliError> {
    let mut tris = Vec::new();
    let (l, h) = r.ints()?;
    let mut seen = 0;
    if version == Version::V2 {
        let cnt = *h.first().ok_or_else(|| bad(l, "bad $Elements header"))?;
        for _ in 0..cnt {
            // id type ntags tags... nodes...
            let (le, e) = r.ints()?;
            let [_, ty, nt, ..] = e[..] else {
                return Err(bad(le, "bad element line"));
            };
            if element_kept(le, ty)? {
                let Some(&[a, b, c]) = e.get(3 + nt..) else {
                    return Err(bad(le, "triangle needs 3 nodes"));
                };
                tris.push([a, b, c]);
            }
        }
    } else {
        let [blocks, total, ..] = h[..] else {
            return Err(bad(l, "bad $Elements header"));
        };
        for _ in 0..blocks {
            let (lb, b) = r.ints()?;
            let [_, _, ty, cnt, ..] = b[..] else {
                return Err(bad(lb, "bad element block header"));
            };
            let keep = element_kept(lb, ty)?;
            for _ in 0..cnt {
                let (le, e) = r.ints()?;
                seen += 1;
                if keep {
                    let [_, a, b, c] = e[..] else {
                        return Err(bad(le, "triangle needs tag n1 n2 n3"));
                    };
                    tris.push([a, b, c]);
                }
            }
        }
        if seen != total {
            return Err(bad(
                l,
                &format!("the header counts {total} elements, the blocks hold {seen}"),
            ));
        }
    }
    r.end("$EndElements")?;
    Ok(tris)
}

/// The mesh of the triangles: only the nodes they use, numbered in order of use.
fn renumber(nodes: &Nodes, tris: &[[usize; 3]]) -> Result<Mesh, CliError> {
    let by_tag: HashMap<usize, usize> = nodes
        .tags
        .iter()
        .enumerate()
        .map(|(i, &t)| (t, i))
        .collect();
    if by_tag.len() != nodes.tags.len() {
        return Err(input_err("a node tag appears twice in `$Nodes`"));
    }
    let mut map: HashMap<usize, usize> = HashMap::new();
    let mut mesh = Mesh::default();
    for (k, t) in tris.iter().enumerate() {
        let mut tri = [0; 3];
        for (c, tag) in t.iter().enumerate() {
            let i = *by_tag.get(tag).ok_or_else(|| {
                input_err(format!("triangle {k} refers to unknown node tag {tag}"))
            })?;
            let next = map.len();
            let id = *map.entry(i).or_insert(next);
            if id == mesh.nodes.len() {
                mesh.nodes.push(nodes.coords[i]);
            }
            tri[c] = id;
        }
        mesh.tris.push(tri);
    }
    Ok(mesh)
}
