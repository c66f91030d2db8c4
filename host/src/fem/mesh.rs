//! Planar parts and their triangle meshes.
//!
//! A part is a polygon with holes plus a material (plane stress). It is meshed
//! by a constrained Delaunay triangulation with quality refinement (spade), or
//! a mesh is imported (inline JSON `{"nodes", "triangles"}` or a Gmsh `.msh`
//! ASCII file, versions 2.2 and 4.1).
//!
//! NOTE: the part-file parsing here is deliberately minimal (polygon outlines
//! only). It should merge with `crate::part` (curves, the shared `Polygon`)
//! once that module lands.

use crate::error::{CliError, input_err};
use serde::Deserialize;
use std::collections::HashMap;
use std::path::Path;

/// A 2-D point.
pub type P2 = [f64; 2];

/// Linear elastic material, plane stress.
#[derive(Deserialize, Debug, Clone, Copy, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Material {
    /// Young's modulus E (> 0).
    pub youngs_modulus: f64,
    /// Poisson ratio ν (−1 < ν < 0.5).
    pub poisson_ratio: f64,
    /// Thickness t (> 0).
    #[serde(default = "one")]
    pub thickness: f64,
    /// Elastic-limit strain e_L (> 0): largest absolute principal strain.
    pub elastic_limit_strain: f64,
}

fn one() -> f64 {
    1.0
}

impl Material {
    /// Checks the ranges, naming the bad field.
    pub fn validate(&self) -> Result<(), CliError> {
        let bad = |f: &str, m: &str| Err(input_err(format!("field `material.{f}`: {m}")));
        if !(self.youngs_modulus.is_finite() && self.youngs_modulus > 0.0) {
            return bad("youngs_modulus", "must be a positive number");
        }
        if !(self.poisson_ratio > -1.0 && self.poisson_ratio < 0.5) {
            return bad("poisson_ratio", "must lie in (-1, 0.5)");
        }
        if !(self.thickness.is_finite() && self.thickness > 0.0) {
            return bad("thickness", "must be a positive number");
        }
        if !(self.elastic_limit_strain.is_finite() && self.elastic_limit_strain > 0.0) {
            return bad("elastic_limit_strain", "must be a positive number");
        }
        Ok(())
    }
}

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

/// A triangle mesh: nodes and counter-clockwise triangles.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Mesh {
    /// Node coordinates.
    pub nodes: Vec<P2>,
    /// Triangles (node indices), counter-clockwise.
    pub tris: Vec<[usize; 3]>,
}

/// Twice the signed area of (a, b, c).
pub fn cross3(a: P2, b: P2, c: P2) -> f64 {
    (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
}

/// Signed area of a closed polygon (positive = counter-clockwise).
pub fn polygon_area(p: &[P2]) -> f64 {
    let n = p.len();
    let mut s = 0.0;
    for i in 0..n {
        let a = p[i];
        let b = p[(i + 1) % n];
        s += a[0] * b[1] - a[1] * b[0];
    }
    0.5 * s
}

/// Whether segments ab and cd intersect (touching counts).
pub fn segments_intersect(a: P2, b: P2, c: P2, d: P2) -> bool {
    let d1 = cross3(c, d, a);
    let d2 = cross3(c, d, b);
    let d3 = cross3(a, b, c);
    let d4 = cross3(a, b, d);
    if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0))
        && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0))
    {
        return true;
    }
    let on = |p: P2, q: P2, r: P2| {
        r[0] >= p[0].min(q[0])
            && r[0] <= p[0].max(q[0])
            && r[1] >= p[1].min(q[1])
            && r[1] <= p[1].max(q[1])
    };
    (d1 == 0.0 && on(c, d, a))
        || (d2 == 0.0 && on(c, d, b))
        || (d3 == 0.0 && on(a, b, c))
        || (d4 == 0.0 && on(a, b, d))
}

/// Whether p is strictly inside the polygon (even-odd rule; boundary is not inside).
pub fn point_in_polygon(p: P2, poly: &[P2]) -> bool {
    let n = poly.len();
    let mut inside = false;
    for i in 0..n {
        let a = poly[i];
        let b = poly[(i + 1) % n];
        if (a[1] > p[1]) != (b[1] > p[1]) {
            let x = a[0] + (p[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0]);
            if x > p[0] {
                inside = !inside;
            }
        }
    }
    inside
}

fn ring_name(k: usize) -> String {
    if k == 0 {
        "outer".to_string()
    } else {
        format!("holes[{}]", k - 1)
    }
}

/// Validates a polygon with holes: enough vertices, finite, non-zero area, no
/// self-intersection, holes strictly inside the outer boundary and disjoint.
pub fn validate_polygon(outer: &[P2], holes: &[Vec<P2>]) -> Result<(), CliError> {
    let mut rings: Vec<&[P2]> = vec![outer];
    rings.extend(holes.iter().map(|h| h.as_slice()));
    let diag = bbox_diag(outer).max(1e-300);
    for (k, r) in rings.iter().enumerate() {
        let name = ring_name(k);
        if r.len() < 3 {
            return Err(input_err(format!(
                "field `{name}`: a polygon needs at least 3 vertices, got {}",
                r.len()
            )));
        }
        if let Some(i) = r
            .iter()
            .position(|p| !(p[0].is_finite() && p[1].is_finite()))
        {
            return Err(input_err(format!(
                "field `{name}[{i}]`: not a finite point"
            )));
        }
        let n = r.len();
        for i in 0..n {
            let (a, b) = (r[i], r[(i + 1) % n]);
            if (a[0] - b[0]).hypot(a[1] - b[1]) <= 1e-14 * diag {
                return Err(input_err(format!(
                    "field `{name}`: vertices {i} and {} coincide (zero-length edge)",
                    (i + 1) % n
                )));
            }
            for j in i + 1..n {
                // skip adjacent edges (they share a vertex)
                if j == i + 1 || (i == 0 && j == n - 1) {
                    continue;
                }
                let (c, d) = (r[j], r[(j + 1) % n]);
                if segments_intersect(a, b, c, d) {
                    return Err(input_err(format!(
                        "field `{name}`: boundary is self-intersecting (edge {i}–{} crosses edge {j}–{})",
                        (i + 1) % n,
                        (j + 1) % n
                    )));
                }
            }
        }
    }
    for (k, r) in rings.iter().enumerate() {
        if polygon_area(r).abs() <= 1e-14 * diag * diag {
            return Err(input_err(format!(
                "field `{}`: polygon has zero area",
                ring_name(k)
            )));
        }
    }
    // holes inside outer, not crossing it or each other, not nested
    for (h, hole) in holes.iter().enumerate() {
        let name = format!("holes[{h}]");
        if let Some(i) = hole.iter().position(|p| !point_in_polygon(*p, outer)) {
            return Err(input_err(format!(
                "field `{name}[{i}]`: hole vertex lies outside the part (or on its boundary)"
            )));
        }
        for (k, other) in rings.iter().enumerate() {
            if k == h + 1 {
                continue;
            }
            if rings_cross(hole, other) {
                return Err(input_err(format!(
                    "field `{name}`: hole boundary intersects `{}`",
                    ring_name(k)
                )));
            }
            if k > 0 && point_in_polygon(hole[0], other) {
                return Err(input_err(format!(
                    "field `{name}`: hole lies inside `{}` (nested holes are not supported)",
                    ring_name(k)
                )));
            }
        }
    }
    Ok(())
}

fn rings_cross(a: &[P2], b: &[P2]) -> bool {
    let (na, nb) = (a.len(), b.len());
    for i in 0..na {
        for j in 0..nb {
            if segments_intersect(a[i], a[(i + 1) % na], b[j], b[(j + 1) % nb]) {
                return true;
            }
        }
    }
    false
}

fn bbox_diag(p: &[P2]) -> f64 {
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for q in p {
        for d in 0..2 {
            lo[d] = lo[d].min(q[d]);
            hi[d] = hi[d].max(q[d]);
        }
    }
    (hi[0] - lo[0]).hypot(hi[1] - lo[1])
}

/// Meshes a polygon with holes by constrained Delaunay triangulation with
/// Ruppert/Chew refinement (spade): triangles no larger than `max_area`, smallest
/// angle `min_angle_deg` (clamped to ≤ 30°, above which refinement may not end).
pub fn mesh_polygon(
    outer: &[P2],
    holes: &[Vec<P2>],
    max_area: f64,
    min_angle_deg: f64,
) -> Result<Mesh, CliError> {
    use spade::{
        AngleLimit, ConstrainedDelaunayTriangulation, Point2, RefinementParameters, Triangulation,
    };
    validate_polygon(outer, holes)?;
    if !(max_area.is_finite() && max_area > 0.0) {
        return Err(input_err(
            "field `mesh.max_area`: must be a positive number",
        ));
    }
    let area = polygon_area(outer).abs();
    let expect = area / max_area;
    if expect > 2.0e7 {
        return Err(input_err(format!(
            "field `mesh`: element size too small ({expect:.0} triangles expected; limit 2e7)"
        )));
    }
    let mut verts = Vec::new();
    let mut edges = Vec::new();
    let mut rings: Vec<&[P2]> = vec![outer];
    rings.extend(holes.iter().map(|h| h.as_slice()));
    for r in rings {
        let base = verts.len();
        let n = r.len();
        for (i, p) in r.iter().enumerate() {
            verts.push(Point2::new(p[0], p[1]));
            edges.push([base + i, base + (i + 1) % n]);
        }
    }
    let nv = verts.len();
    let mut conflict = false;
    let mut cdt =
        ConstrainedDelaunayTriangulation::<Point2<f64>>::try_bulk_load_cdt(verts, edges, |_| {
            conflict = true
        })
        .map_err(|e| input_err(format!("field `outer`: cannot triangulate: {e:?}")))?;
    if conflict || cdt.num_vertices() != nv {
        return Err(input_err(
            "field `outer`/`holes`: boundaries touch or overlap (duplicate vertices or crossing edges)",
        ));
    }
    let angle = min_angle_deg.clamp(0.0, 30.0);
    let max_extra = ((expect * 4.0) as usize).max(10 * nv).max(1000);
    let params = RefinementParameters::<f64>::new()
        .exclude_outer_faces(true)
        .with_max_allowed_area(max_area)
        .with_angle_limit(AngleLimit::from_deg(angle))
        .with_max_additional_vertices(max_extra);
    let res = cdt.refine(params);
    if !res.refinement_complete {
        return Err(CliError::Internal(
            "mesh refinement did not complete (try a smaller min_angle or a larger max_area)"
                .into(),
        ));
    }
    let excluded: std::collections::HashSet<_> = res.excluded_faces.into_iter().collect();
    let mut map: HashMap<usize, usize> = HashMap::new();
    let mut mesh = Mesh::default();
    for f in cdt.inner_faces() {
        if excluded.contains(&f.fix()) {
            continue;
        }
        let mut t = [0usize; 3];
        for (k, v) in f.vertices().iter().enumerate() {
            let idx = v.fix().index();
            let next = map.len();
            let id = *map.entry(idx).or_insert(next);
            if id == mesh.nodes.len() {
                let p = v.position();
                mesh.nodes.push([p.x, p.y]);
            }
            t[k] = id;
        }
        mesh.tris.push(t);
    }
    mesh.validate()?;
    Ok(mesh)
}

impl Mesh {
    /// Checks node and triangle data: indices in range, no zero-area or inverted
    /// triangles, every node used, one connected piece, manifold edges. A mesh
    /// whose triangles are all clockwise is flipped to counter-clockwise.
    pub fn validate(&mut self) -> Result<(), CliError> {
        let n = self.nodes.len();
        if n < 3 || self.tris.is_empty() {
            return Err(input_err("mesh: needs at least 3 nodes and one triangle"));
        }
        if let Some(i) = self
            .nodes
            .iter()
            .position(|p| !(p[0].is_finite() && p[1].is_finite()))
        {
            return Err(input_err(format!("mesh: node {i} is not a finite point")));
        }
        let mut lo = [f64::INFINITY; 2];
        let mut hi = [f64::NEG_INFINITY; 2];
        for p in &self.nodes {
            for d in 0..2 {
                lo[d] = lo[d].min(p[d]);
                hi[d] = hi[d].max(p[d]);
            }
        }
        let diag = (hi[0] - lo[0]).hypot(hi[1] - lo[1]);
        let tol = 1e-12 * diag * diag;
        let mut neg = 0usize;
        for (t, tri) in self.tris.iter().enumerate() {
            if let Some(&a) = tri.iter().find(|&&a| a >= n) {
                return Err(input_err(format!(
                    "mesh: triangle {t} refers to node {a}, but there are only {n} nodes"
                )));
            }
            if tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2] {
                return Err(input_err(format!(
                    "mesh: triangle {t} repeats a node: {tri:?}"
                )));
            }
            let a2 = cross3(self.nodes[tri[0]], self.nodes[tri[1]], self.nodes[tri[2]]);
            if a2.abs() <= tol {
                return Err(input_err(format!(
                    "mesh: triangle {t} {tri:?} is degenerate (zero area)"
                )));
            }
            if a2 < 0.0 {
                neg += 1;
            }
        }
        if neg == self.tris.len() {
            for t in &mut self.tris {
                t.swap(1, 2);
            }
        } else if neg > 0 {
            let t = self
                .tris
                .iter()
                .position(|tri| {
                    cross3(self.nodes[tri[0]], self.nodes[tri[1]], self.nodes[tri[2]]) < 0.0
                })
                .unwrap_or(0);
            return Err(input_err(format!(
                "mesh: triangle {t} {:?} is inverted (clockwise while the others are counter-clockwise)",
                self.tris[t]
            )));
        }
        let mut used = vec![false; n];
        for tri in &self.tris {
            for &a in tri {
                used[a] = true;
            }
        }
        if let Some(i) = used.iter().position(|u| !u) {
            return Err(input_err(format!(
                "mesh: node {i} is not used by any triangle"
            )));
        }
        // directed edges: each may appear once (else overlapping / inverted triangles)
        let mut dir: HashMap<(usize, usize), usize> = HashMap::with_capacity(3 * self.tris.len());
        for (t, tri) in self.tris.iter().enumerate() {
            for k in 0..3 {
                let e = (tri[k], tri[(k + 1) % 3]);
                if let Some(o) = dir.insert(e, t) {
                    return Err(input_err(format!(
                        "mesh: triangles {o} and {t} overlap (both use edge {}→{} in the same direction)",
                        e.0, e.1
                    )));
                }
            }
        }
        // connectivity (union-find over triangles' nodes)
        let mut uf: Vec<usize> = (0..n).collect();
        fn find(uf: &mut [usize], mut a: usize) -> usize {
            while uf[a] != a {
                uf[a] = uf[uf[a]];
                a = uf[a];
            }
            a
        }
        for tri in &self.tris {
            for k in 1..3 {
                let (a, b) = (find(&mut uf, tri[0]), find(&mut uf, tri[k]));
                uf[a] = b;
            }
        }
        let r0 = find(&mut uf, 0);
        if let Some(i) = (0..n).find(|&i| find(&mut uf, i) != r0) {
            return Err(input_err(format!(
                "mesh: not connected (node {i} is not connected to node 0)"
            )));
        }
        Ok(())
    }

    /// Boundary loops (node indices), each ordered with the part on its left:
    /// the outer loop counter-clockwise first, then the holes (clockwise).
    pub fn boundary_loops(&self) -> Result<Vec<Vec<usize>>, CliError> {
        let mut dir: HashMap<(usize, usize), ()> = HashMap::with_capacity(3 * self.tris.len());
        for tri in &self.tris {
            for k in 0..3 {
                dir.insert((tri[k], tri[(k + 1) % 3]), ());
            }
        }
        let mut next: HashMap<usize, usize> = HashMap::new();
        for &(a, b) in dir.keys() {
            if !dir.contains_key(&(b, a)) && next.insert(a, b).is_some() {
                return Err(input_err(format!(
                    "mesh: boundary is not manifold at node {a} (two boundary edges leave it)"
                )));
            }
        }
        let mut starts: Vec<usize> = next.keys().copied().collect();
        starts.sort_unstable();
        let mut seen = std::collections::HashSet::new();
        let mut loops = Vec::new();
        for s in starts {
            if seen.contains(&s) {
                continue;
            }
            let mut l = vec![s];
            seen.insert(s);
            let mut c = next[&s];
            while c != s {
                if !seen.insert(c) {
                    return Err(input_err(format!(
                        "mesh: boundary is not manifold at node {c}"
                    )));
                }
                l.push(c);
                c = *next
                    .get(&c)
                    .ok_or_else(|| input_err(format!("mesh: boundary is open at node {c}")))?;
            }
            loops.push(l);
        }
        let area = |l: &Vec<usize>| {
            let p: Vec<P2> = l.iter().map(|&i| self.nodes[i]).collect();
            polygon_area(&p)
        };
        // outer = the counter-clockwise loop of largest area
        loops.sort_by(|a, b| {
            area(b)
                .partial_cmp(&area(a))
                .unwrap_or(std::cmp::Ordering::Equal)
        });
        if loops.first().is_none_or(|l| area(l) <= 0.0) {
            return Err(input_err("mesh: no counter-clockwise outer boundary found"));
        }
        // start the outer loop at its lowest-left node (a deterministic order)
        let outer = &mut loops[0];
        let k0 = (0..outer.len())
            .min_by(|&a, &b| {
                let (p, q) = (self.nodes[outer[a]], self.nodes[outer[b]]);
                (p[1], p[0])
                    .partial_cmp(&(q[1], q[0]))
                    .unwrap_or(std::cmp::Ordering::Equal)
            })
            .unwrap_or(0);
        outer.rotate_left(k0);
        Ok(loops)
    }

    /// Total area.
    pub fn area(&self) -> f64 {
        self.tris
            .iter()
            .map(|t| 0.5 * cross3(self.nodes[t[0]], self.nodes[t[1]], self.nodes[t[2]]))
            .sum()
    }
}

/// The structured rectangle mesh of ALGORITHMS.md §6.8: `w × h` with `nx × ny`
/// cells; cell (i, j) split as (a,b,c),(a,c,d) when i + j is even, else
/// (a,b,d),(b,c,d).
pub fn structured_rectangle(w: f64, h: f64, nx: usize, ny: usize) -> Mesh {
    let id = |i: usize, j: usize| j * (nx + 1) + i;
    let mut nodes = Vec::with_capacity((nx + 1) * (ny + 1));
    for j in 0..=ny {
        for i in 0..=nx {
            nodes.push([w * i as f64 / nx as f64, h * j as f64 / ny as f64]);
        }
    }
    let mut tris = Vec::with_capacity(2 * nx * ny);
    for j in 0..ny {
        for i in 0..nx {
            let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
            if (i + j) % 2 == 0 {
                tris.push([a, b, c]);
                tris.push([a, c, d]);
            } else {
                tris.push([a, b, d]);
                tris.push([b, c, d]);
            }
        }
    }
    Mesh { nodes, tris }
}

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
        let j: MeshJson = crate::input::load(path)?;
        Mesh {
            nodes: j.nodes,
            tris: j.triangles,
        }
    };
    m.validate()
        .map_err(|e| e.at(&path.display().to_string()))?;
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
            mesh_polygon(outer, &self.holes, max_area, angle.unwrap_or(30.0))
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
                from_poly(area_of(bbox_diag(outer) / 20.0), None)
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
                m.validate().map_err(|e| e.at("field `mesh`"))?;
                Ok(m)
            }
            Some(MeshSpec::File { file }) => read_mesh_file(&dir.join(file)),
        }
    }
}
