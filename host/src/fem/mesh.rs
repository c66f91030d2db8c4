//! Planar parts and their triangle meshes.
//!
//! A part is a polygon with holes plus a material (plane stress). It is meshed
//! by a constrained Delaunay triangulation with quality refinement (spade), or
//! a mesh is imported (inline JSON `{"nodes", "triangles"}` or a Gmsh `.msh`
//! ASCII file, versions 2.2 and 4.1: [`crate::io::gmsh`]).
//!
//! NOTE: the part-file parsing here is deliberately minimal (polygon outlines
//! only). It should merge with `crate::part` (curves, the shared `Polygon`).

use crate::geom::{P2, PolygonError, cross3, polygon_area, validate_polygon};
use std::collections::HashMap;
use std::fmt;

/// Why a part could not be meshed, or a mesh is not usable.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum MeshError {
    /// The outline or holes are not a valid polygon.
    Polygon(PolygonError),
    /// The mesh, its parameters or the material are invalid (the message names the field).
    Invalid(String),
    /// spade's refinement stopped before meeting the size and angle targets.
    RefinementIncomplete,
}

impl MeshError {
    /// Prefixes an [`MeshError::Invalid`] message with a place (a field, a file).
    pub fn at(self, place: &str) -> Self {
        match self {
            MeshError::Invalid(m) => MeshError::Invalid(format!("{place}: {m}")),
            e => e,
        }
    }
}

impl fmt::Display for MeshError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            MeshError::Polygon(e) => write!(f, "{e}"),
            MeshError::Invalid(m) => f.write_str(m),
            MeshError::RefinementIncomplete => f.write_str(
                "mesh refinement did not complete (try a smaller min_angle or a larger max_area)",
            ),
        }
    }
}

impl std::error::Error for MeshError {}

impl From<PolygonError> for MeshError {
    fn from(e: PolygonError) -> Self {
        MeshError::Polygon(e)
    }
}

fn invalid(msg: impl Into<String>) -> MeshError {
    MeshError::Invalid(msg.into())
}

/// A triangle mesh: nodes and counter-clockwise triangles.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Mesh {
    /// Node coordinates.
    pub nodes: Vec<P2>,
    /// Triangles (node indices), counter-clockwise.
    pub tris: Vec<[usize; 3]>,
}

/// Meshes a polygon with holes by constrained Delaunay triangulation with
/// Ruppert/Chew refinement (spade): triangles no larger than `max_area`, smallest
/// angle `min_angle_deg` (clamped to ≤ 30°, above which refinement may not end).
pub fn mesh_polygon(
    outer: &[P2],
    holes: &[Vec<P2>],
    max_area: f64,
    min_angle_deg: f64,
) -> Result<Mesh, MeshError> {
    mesh_polygon_with(outer, holes, &[], max_area, min_angle_deg)
}

/// [`mesh_polygon`] with `points` inside the part as nodes of the mesh
/// (where loads are applied and tolerances checked). The caller keeps them
/// inside: a point outside the outline or in a hole is no node of the mesh.
pub fn mesh_polygon_with(
    outer: &[P2],
    holes: &[Vec<P2>],
    points: &[P2],
    max_area: f64,
    min_angle_deg: f64,
) -> Result<Mesh, MeshError> {
    use spade::{
        AngleLimit, ConstrainedDelaunayTriangulation, Point2, RefinementParameters, Triangulation,
    };
    validate_polygon(outer, holes)?;
    if !(max_area.is_finite() && max_area > 0.0) {
        return Err(invalid("field `mesh.max_area`: must be a positive number"));
    }
    let area = polygon_area(outer).abs();
    let expect = area / max_area;
    if expect > 2.0e7 {
        return Err(invalid(format!(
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
        .map_err(|e| invalid(format!("field `outer`: cannot triangulate: {e:?}")))?;
    if conflict || cdt.num_vertices() != nv {
        return Err(invalid(
            "field `outer`/`holes`: boundaries touch or overlap (duplicate vertices or crossing edges)",
        ));
    }
    for p in points {
        if !(p[0].is_finite() && p[1].is_finite()) {
            return Err(invalid("a point to mesh is not finite"));
        }
        cdt.insert(Point2::new(p[0], p[1]))
            .map_err(|e| invalid(format!("cannot insert the point {p:?}: {e:?}")))?;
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
        return Err(MeshError::RefinementIncomplete);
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
    pub fn validate(&mut self) -> Result<(), MeshError> {
        let n = self.nodes.len();
        if n < 3 || self.tris.is_empty() {
            return Err(invalid("mesh: needs at least 3 nodes and one triangle"));
        }
        if let Some(i) = self
            .nodes
            .iter()
            .position(|p| !(p[0].is_finite() && p[1].is_finite()))
        {
            return Err(invalid(format!("mesh: node {i} is not a finite point")));
        }
        let (lo, hi) = crate::geom::bounds(self.nodes.iter().copied());
        let diag = (hi[0] - lo[0]).hypot(hi[1] - lo[1]);
        let clockwise = self.check_triangles(1e-12 * diag * diag)?;
        if clockwise == self.tris.len() {
            for t in &mut self.tris {
                t.swap(1, 2);
            }
        } else if clockwise > 0 {
            let t = self
                .tris
                .iter()
                .position(|tri| {
                    cross3(self.nodes[tri[0]], self.nodes[tri[1]], self.nodes[tri[2]]) < 0.0
                })
                .unwrap_or(0);
            return Err(invalid(format!(
                "mesh: triangle {t} {:?} is inverted (clockwise while the others are counter-clockwise)",
                self.tris[t]
            )));
        }
        self.check_used()?;
        self.check_edges()?;
        self.check_connected()
    }

    /// Node indices in range, three distinct nodes, twice the area above
    /// `tol` in size; returns how many triangles are clockwise.
    fn check_triangles(&self, tol: f64) -> Result<usize, MeshError> {
        let n = self.nodes.len();
        let mut clockwise = 0usize;
        for (t, tri) in self.tris.iter().enumerate() {
            if let Some(&a) = tri.iter().find(|&&a| a >= n) {
                return Err(invalid(format!(
                    "mesh: triangle {t} refers to node {a}, but there are only {n} nodes"
                )));
            }
            if tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2] {
                return Err(invalid(format!(
                    "mesh: triangle {t} repeats a node: {tri:?}"
                )));
            }
            let a2 = cross3(self.nodes[tri[0]], self.nodes[tri[1]], self.nodes[tri[2]]);
            if a2.abs() <= tol {
                return Err(invalid(format!(
                    "mesh: triangle {t} {tri:?} is degenerate (zero area)"
                )));
            }
            if a2 < 0.0 {
                clockwise += 1;
            }
        }
        Ok(clockwise)
    }

    /// Every node is used by a triangle.
    fn check_used(&self) -> Result<(), MeshError> {
        let mut used = vec![false; self.nodes.len()];
        for tri in &self.tris {
            for &a in tri {
                used[a] = true;
            }
        }
        match used.iter().position(|u| !u) {
            Some(i) => Err(invalid(format!(
                "mesh: node {i} is not used by any triangle"
            ))),
            None => Ok(()),
        }
    }

    /// Each directed edge appears once (else triangles overlap or one is inverted).
    fn check_edges(&self) -> Result<(), MeshError> {
        let mut dir: HashMap<(usize, usize), usize> = HashMap::with_capacity(3 * self.tris.len());
        for (t, tri) in self.tris.iter().enumerate() {
            for k in 0..3 {
                let e = (tri[k], tri[(k + 1) % 3]);
                if let Some(o) = dir.insert(e, t) {
                    return Err(invalid(format!(
                        "mesh: triangles {o} and {t} overlap (both use edge {}→{} in the same direction)",
                        e.0, e.1
                    )));
                }
            }
        }
        Ok(())
    }

    /// The triangles form one connected piece (union-find over their nodes).
    fn check_connected(&self) -> Result<(), MeshError> {
        let n = self.nodes.len();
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
        match (0..n).find(|&i| find(&mut uf, i) != r0) {
            Some(i) => Err(invalid(format!(
                "mesh: not connected (node {i} is not connected to node 0)"
            ))),
            None => Ok(()),
        }
    }

    /// Boundary loops (node indices), each ordered with the part on its left:
    /// the outer loop counter-clockwise first, then the holes (clockwise).
    pub fn boundary_loops(&self) -> Result<Vec<Vec<usize>>, MeshError> {
        let mut dir: HashMap<(usize, usize), ()> = HashMap::with_capacity(3 * self.tris.len());
        for tri in &self.tris {
            for k in 0..3 {
                dir.insert((tri[k], tri[(k + 1) % 3]), ());
            }
        }
        let mut next: HashMap<usize, usize> = HashMap::new();
        for &(a, b) in dir.keys() {
            if !dir.contains_key(&(b, a)) && next.insert(a, b).is_some() {
                return Err(invalid(format!(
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
                    return Err(invalid(format!(
                        "mesh: boundary is not manifold at node {c}"
                    )));
                }
                l.push(c);
                c = *next
                    .get(&c)
                    .ok_or_else(|| invalid(format!("mesh: boundary is open at node {c}")))?;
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
            return Err(invalid("mesh: no counter-clockwise outer boundary found"));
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
