//! Unilateral fixtures for sheet-metal parts (Gopalakrishnan & Goldberg,
//! T-ASE 2004; ALGORITHMS.md §4.3, §8.2 item 4).
//!
//! **Phase I** lists the primary jaw pairs: expanding v-grips between hole
//! corners (both jaws inside holes), checked in 3-D with grooved jaws
//! ([`fixel_core::vgrip::sensitivity_3d`]) and ranked by Q = max(R_x, R_y, R_z).
//!
//! **Phase II** places secondary supports under the sheet. The sheet is a
//! Kirchhoff plate ([`crate::fem::plate`], Morley triangles) held by the primary
//! jaws (w = 0 at the nodes nearest the four groove contacts) and loaded by
//! the weld and clamp forces. A support at node s adds the constraint
//! w_s = 0 and may only push (its reaction must be ≥ 0, toward +z, the side
//! the supports come from). All what-ifs use one factorization: with
//! `C = K⁻¹ E_cand` (one block solve) and `u₀ = K⁻¹ f`, a support set S gives
//! reactions `r = −C_SS⁻¹ u₀_S` and deflection `u = u₀ + C_{·S} r`
//! (the rigid limit of the Sherman–Morrison–Woodbury update), O(|S|³ + n|S|)
//! per child instead of a new factorization.
//!
//! The **fixture tree** is searched depth first: a node is a support set, a
//! child adds one allowed site (stay-in minus stay-out regions, not at a jaw),
//! children are tried greedily in order of the largest violation ratio
//! `max_i |u_i| / tol_i` they leave, and at most `branching` children are
//! expanded per node. A node meeting every tolerance with pushing supports
//! is the fixture. With `branching` ≥ the number of sites, the search visits
//! every support set of size ≤ `max_supports` once (duplicates are skipped),
//! so "none found" is then a proof that no fixture of that size exists on
//! those sites.

use crate::fem::FemError;
use crate::fem::mesh::{Mesh, MeshError, mesh_polygon_with};
use crate::fem::plate::{Plate, PlateFactor};
use crate::geom::Polygon;
use crate::geom::bounds;
use crate::geom::outline::ARC_SAGITTA;
use crate::geom::{Loop, Outline, P2, PolygonError, point_in_polygon, segment_distance};
use crate::io::svg::{Canvas, Frame};
use crate::part::{Material, PartError};
use crate::vgrip::{Concave, concave_vertices, sort_by_quality};
use fixel_core::combination::next_combination;
use fixel_core::vgrip::{Groove, Kind, sensitivity_3d, test};
use serde::{Deserialize, Serialize};
use std::collections::HashSet;
use std::fmt;
use std::fmt::Write as _;
use std::time::Instant;

/// A point load normal to the sheet.
#[derive(Deserialize, Serialize, Debug, Clone, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Load {
    /// Where it acts: a node of the plate mesh (inside the sheet or on
    /// its edge; anywhere else is an error).
    pub p: P2,
    /// Force along +z (negative pushes the sheet down, toward the supports).
    pub force: f64,
    /// "weld" | "clamp" | anything (for reports).
    #[serde(default)]
    pub kind: Option<String>,
    /// Tolerance at nodes within `radius` of the load (e.g. 0.3 mm at welds).
    #[serde(default)]
    pub tolerance: Option<f64>,
    /// Radius of that tolerance zone (default: none, the tolerance holds at
    /// the load point alone, which is a mesh node on every mesh, so the
    /// zone does not shrink as the mesh is refined).
    #[serde(default)]
    pub radius: Option<f64>,
}

/// A region with its own tolerance.
#[derive(Deserialize, Serialize, Debug, Clone, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TolRegion {
    /// Polygon of the region.
    pub polygon: Vec<P2>,
    /// Tolerance inside it.
    pub tolerance: f64,
}

/// Search bounds.
#[derive(Deserialize, Serialize, Debug, Clone, Copy, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct SearchOpts {
    /// Largest number of secondary supports.
    pub max_supports: usize,
    /// Children expanded per tree node (greedy order).
    pub branching: usize,
    /// Largest number of tree nodes visited.
    pub max_nodes: usize,
    /// Largest number of candidate support sites (thinned on a grid).
    pub max_sites: usize,
    /// Primary pairs tried in rank order.
    pub max_primaries: usize,
    /// Wall-time bound of the search in seconds (counts as the node limit).
    pub max_seconds: f64,
    /// The most memory the plate model may take, in GB (default 4 GiB): a
    /// finer mesh is refused with its estimate before it is built.
    pub max_memory: f64,
}

impl Default for SearchOpts {
    fn default() -> Self {
        SearchOpts {
            max_supports: 8,
            branching: 3,
            max_nodes: 20_000,
            max_sites: 400,
            max_primaries: 3,
            max_seconds: 50.0,
            max_memory: crate::fem::MEMORY_LIMIT as f64 / 1e9,
        }
    }
}

/// A sheet file.
#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub struct SheetFile {
    /// Outline (vertices, or with bulges: see [`Loop`]).
    pub outer: Loop,
    /// Holes (loops like `outer`, or `{"circle": [cx, cy, r]}`).
    #[serde(default)]
    pub holes: Vec<Loop>,
    /// Material and thickness.
    pub material: Material,
    /// Largest triangle area of the plate mesh (default: bbox area / 1500).
    #[serde(default)]
    pub max_area: Option<f64>,
    /// Jaw radius at the groove bottom (> 0).
    pub jaw_radius: f64,
    /// Groove cone angle ψ in degrees (default 45).
    #[serde(default)]
    pub cone_angle_deg: Option<f64>,
    /// Loads.
    pub loads: Vec<Load>,
    /// Uniform pressure along +z (force per area; e.g. gravity −ρ g t).
    #[serde(default)]
    pub pressure: f64,
    /// Default tolerance on |w|.
    pub tolerance: f64,
    /// Regions with their own tolerance.
    #[serde(default)]
    pub tolerance_regions: Vec<TolRegion>,
    /// Supports must lie in one of these polygons (default: anywhere on the sheet).
    #[serde(default)]
    pub stay_in: Vec<Vec<P2>>,
    /// Supports must not lie in any of these polygons.
    #[serde(default)]
    pub stay_out: Vec<Vec<P2>>,
    /// Search bounds.
    #[serde(default)]
    pub search: SearchOpts,
    /// Free-form description.
    #[serde(default)]
    pub description: Option<String>,
}

/// A primary jaw pair from Phase I.
#[derive(Serialize, Debug, Clone, PartialEq)]
pub struct Primary {
    /// Vertex of jaw a.
    pub a: P2,
    /// Vertex of jaw b.
    pub b: P2,
    /// Jaw centres.
    pub jaw_centres: [P2; 2],
    /// Always "expanding" (jaws in holes).
    pub kind: &'static str,
    /// Q = max(R_x, R_y, R_z) (lower is better).
    pub quality: f64,
    /// R_x, R_y, R_z.
    pub r: [f64; 3],
    /// The four groove contact points (jaw a's two, then b's).
    pub contacts: [P2; 4],
}

/// Tree statistics.
#[derive(Serialize, Debug, Clone, PartialEq, Default)]
pub struct TreeStats {
    /// Tree nodes evaluated (support sets).
    pub nodes_visited: usize,
    /// Child evaluations (low-rank what-ifs) made to order children.
    pub children_scored: usize,
    /// Depth (number of supports) of the fixture found, or the deepest level reached.
    pub depth: usize,
    /// Whether the search stopped on `max_nodes` (then "none found" is not a proof).
    pub node_limit_hit: bool,
    /// Whether every support set up to `max_supports` was covered (branching ≥ sites).
    pub exhaustive: bool,
    /// Primary pairs tried.
    pub primaries_tried: usize,
}

impl TreeStats {
    /// Adds one primary pair's search: counts summed, the last depth and
    /// exhaustiveness kept, a node-limit hit remembered.
    fn absorb(&mut self, s: &TreeStats) {
        self.nodes_visited += s.nodes_visited;
        self.children_scored += s.children_scored;
        self.depth = s.depth;
        self.node_limit_hit |= s.node_limit_hit;
        self.exhaustive = s.exhaustive;
    }
}

/// The result of the search.
#[derive(Serialize, Debug, Clone, PartialEq)]
pub struct Fixture {
    /// The primary pair used (the first one tried when none worked).
    pub primary: Option<Primary>,
    /// All primary pairs, ranked.
    pub primaries: Vec<Primary>,
    /// Support points.
    pub supports: Vec<P2>,
    /// Support reactions (+z, all ≥ 0).
    pub reactions: Vec<f64>,
    /// Largest |w| over the nodes.
    pub max_deflection: f64,
    /// Largest |w_i| / tol_i (≤ 1 when met).
    pub max_ratio: f64,
    /// The tolerance at the node of largest ratio.
    pub tolerance_at_max: f64,
    /// Whether every node is within tolerance.
    pub tolerance_met: bool,
    /// Whether no single support can be removed with the tolerances still
    /// met ([`prune`] ran to its end); false when no fixture was found.
    pub minimal: bool,
    /// Search statistics.
    pub tree: TreeStats,
    /// Why no fixture was found, or notes.
    pub message: Option<String>,
    /// Mesh size (nodes, triangles).
    pub mesh: [usize; 2],
    /// Candidate support sites.
    pub sites: usize,
    /// Wall time of the search (s).
    pub seconds: f64,
    /// Nodal deflection of the final configuration (for the SVG).
    #[serde(skip)]
    pub deflection: Vec<f64>,
    /// The mesh (for the SVG).
    #[serde(skip)]
    pub mesh_data: Mesh,
    /// Load points.
    #[serde(skip)]
    pub load_points: Vec<P2>,
    /// Each written load: its deflection and tolerance where it is written,
    /// and the worst point of its tolerance zone.
    pub loads: Vec<LoadCheck>,
    /// The fixture re-solved on finer meshes, each of half the element
    /// size of the one before (empty when no fixture was found; it stops
    /// before a mesh over `search.max_memory` or [`RECHECK_TRIANGLES`]);
    /// `tolerance_met` needs every one.
    pub refinement: Vec<Recheck>,
    /// Whether max |w|/tol changed by at most [`CONVERGED`] between the
    /// last two meshes.
    pub converged: bool,
}

/// A fixture re-solved on a finer mesh of the same sheet ([`recheck`]).
#[derive(Serialize, Debug, Clone, PartialEq)]
pub struct Recheck {
    /// The finer mesh's largest triangle area (4^-level of the plan's).
    pub max_area: f64,
    /// Its nodes and triangles.
    pub mesh: [usize; 2],
    /// Largest |w_i| / tol_i on it.
    pub max_ratio: f64,
    /// Every node within tolerance and every support pushing, on it.
    pub tolerance_met: bool,
    /// The written loads checked on it.
    pub loads: Vec<LoadCheck>,
}

/// The deflection at a point of the sheet against its tolerance.
#[derive(Serialize, Debug, Clone, Copy, PartialEq)]
pub struct PointCheck {
    /// The point (a mesh node).
    pub point: P2,
    /// |w| there.
    pub deflection: f64,
    /// Its tolerance (the least that applies there).
    pub tolerance: f64,
    /// deflection / tolerance (≤ 1 where it is met).
    pub ratio: f64,
}

/// A written load checked where it is written ([`Fixture::loads`]).
#[derive(Serialize, Debug, Clone, PartialEq)]
pub struct LoadCheck {
    /// The load's `kind`, as written.
    pub kind: Option<String>,
    /// At the load point as written (`point` is the sheet file's `p`).
    #[serde(flatten)]
    pub at: PointCheck,
    /// The worst node within the load's tolerance zone (`radius`, the
    /// load point included; null without a zone of its own).
    pub zone_worst: Option<PointCheck>,
}

/// Why a sheet cannot be fixtured as asked.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum SheetError {
    /// A field of the sheet file is out of range (bad input).
    Invalid {
        /// The field, as written in the sheet file.
        field: String,
        /// What is wrong with it.
        problem: &'static str,
    },
    /// The outline or holes are not a valid polygon (bad input).
    Polygon(PolygonError),
    /// The material is out of range or lacks the thickness (bad input).
    Material(PartError),
    /// The sheet could not be meshed.
    Mesh(MeshError),
    /// The plate stiffness could not be assembled or factored.
    Fem(FemError),
    /// Phase I found primary pairs, but none could be modelled on the plate.
    NoPrimaryModelled,
    /// The plate model of this mesh would need more memory than
    /// `search.max_memory` (bad input: coarsen `max_area`).
    TooLarge {
        /// Triangles the mesh is expected to have (area / `max_area`).
        triangles: u64,
        /// Its estimated size (bytes).
        need: u64,
        /// The limit (bytes).
        limit: u64,
    },
}

impl fmt::Display for SheetError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SheetError::Invalid { field, problem } => write!(f, "field `{field}`: {problem}"),
            SheetError::Polygon(e) => write!(f, "{e}"),
            SheetError::Material(e) => write!(f, "{e}"),
            SheetError::Mesh(e) => write!(f, "{e}"),
            SheetError::Fem(e) => write!(f, "{e}"),
            SheetError::NoPrimaryModelled => f.write_str("no primary pair could be modelled"),
            SheetError::TooLarge {
                triangles,
                need,
                limit,
            } => write!(
                f,
                "field `max_area`: the plate mesh (about {triangles} triangles) needs about {} for the plate model; the limit is {}, set by --max-memory or `search.max_memory` (or coarsen the mesh with a larger `max_area`)",
                crate::fem::gigabytes(*need),
                crate::fem::gigabytes(*limit)
            ),
        }
    }
}

impl std::error::Error for SheetError {}

impl From<PolygonError> for SheetError {
    fn from(e: PolygonError) -> Self {
        SheetError::Polygon(e)
    }
}

impl From<PartError> for SheetError {
    fn from(e: PartError) -> Self {
        SheetError::Material(e)
    }
}

impl From<MeshError> for SheetError {
    fn from(e: MeshError) -> Self {
        SheetError::Mesh(e)
    }
}

impl From<FemError> for SheetError {
    fn from(e: FemError) -> Self {
        SheetError::Fem(e)
    }
}

fn bad(field: &str, problem: &'static str) -> SheetError {
    SheetError::Invalid {
        field: field.to_string(),
        problem,
    }
}

/// A region polygon (stay-in, stay-out, tolerance zone): at least 3 finite points.
fn region(r: &[P2], field: &str) -> Result<(), SheetError> {
    if r.len() < 3 {
        return Err(bad(field, "a region needs at least 3 vertices"));
    }
    match r
        .iter()
        .position(|p| !(p[0].is_finite() && p[1].is_finite()))
    {
        Some(i) => Err(bad(&format!("{field}[{i}]"), "not a finite point")),
        None => Ok(()),
    }
}

impl SheetFile {
    /// Checks the fields.
    pub fn validate(&self) -> Result<(), SheetError> {
        self.polygon()?;
        self.material.validate()?;
        self.material.sheet_thickness()?;
        if !(self.jaw_radius.is_finite() && self.jaw_radius > 0.0) {
            return Err(bad(
                "jaw_radius",
                "must be > 0 (grooved jaws need a radius to hold the sheet)",
            ));
        }
        if let Some(a) = self.cone_angle_deg {
            if !(a > 0.0 && a < 90.0) {
                return Err(bad(
                    "cone_angle_deg",
                    "must lie strictly between 0 and 90 (3-D closure needs it)",
                ));
            }
        }
        if !(self.tolerance.is_finite() && self.tolerance > 0.0) {
            return Err(bad("tolerance", "must be > 0"));
        }
        if !self.pressure.is_finite() {
            return Err(bad("pressure", "must be a finite number"));
        }
        for (i, l) in self.loads.iter().enumerate() {
            if !(l.force.is_finite() && l.p[0].is_finite() && l.p[1].is_finite()) {
                return Err(bad(&format!("loads[{i}]"), "not finite"));
            }
            if let Some(t) = l.tolerance
                && !(t > 0.0)
            {
                return Err(bad(&format!("loads[{i}].tolerance"), "must be > 0"));
            }
            if let Some(r) = l.radius {
                if !(r.is_finite() && r > 0.0) {
                    return Err(bad(&format!("loads[{i}].radius"), "must be > 0"));
                }
            }
        }
        for (i, r) in self.tolerance_regions.iter().enumerate() {
            region(&r.polygon, &format!("tolerance_regions[{i}].polygon"))?;
            if !(r.tolerance.is_finite() && r.tolerance > 0.0) {
                return Err(bad(
                    &format!("tolerance_regions[{i}].tolerance"),
                    "must be > 0",
                ));
            }
        }
        for (name, rs) in [("stay_in", &self.stay_in), ("stay_out", &self.stay_out)] {
            for (i, r) in rs.iter().enumerate() {
                region(r, &format!("{name}[{i}]"))?;
            }
        }
        if let Some(a) = self.max_area {
            if !(a.is_finite() && a > 0.0) {
                return Err(bad("max_area", "must be > 0"));
            }
        }
        let o = &self.search;
        if o.max_supports == 0 || o.branching == 0 {
            return Err(bad("search", "max_supports and branching must be >= 1"));
        }
        if o.max_nodes == 0 || o.max_sites == 0 || o.max_primaries == 0 {
            return Err(bad(
                "search",
                "max_nodes, max_sites and max_primaries must be >= 1",
            ));
        }
        if !(o.max_seconds > 0.0) {
            return Err(bad("search.max_seconds", "must be > 0"));
        }
        if !(o.max_memory.is_finite() && o.max_memory > 0.0) {
            return Err(bad("search.max_memory", "must be a positive number of GB"));
        }
        Ok(())
    }

    /// The sheet's thickness; NaN when the file gives none (which
    /// [`SheetFile::validate`] rejects), so that an unvalidated sheet fails
    /// every check instead of taking a default.
    pub fn thickness(&self) -> f64 {
        self.material.thickness.unwrap_or(f64::NAN)
    }

    /// The outline and holes with their arcs.
    pub fn outline(&self) -> Outline {
        Outline {
            outer: self.outer.clone(),
            holes: self.holes.clone(),
        }
    }

    /// The largest triangle area of the plate mesh.
    pub fn max_area(&self) -> f64 {
        self.max_area
            .unwrap_or(self.outline().outer.area().abs() / 1500.0)
    }

    /// The polygon that Phase I and the mesh share: arcs flattened at the
    /// default sagitta into chords no longer than the mesh's element size,
    /// their points marked smooth (no jaw seats there); validated.
    pub fn polygon(&self) -> Result<Polygon, SheetError> {
        let o = self.outline();
        let h = crate::part::area_size(self.max_area());
        Ok(o.polygon_at(ARC_SAGITTA * o.diagonal(), h)?)
    }
}

/// Phase I: all expanding grooved-jaw pairs between hole corners, ranked by Q.
pub fn primaries(sheet: &SheetFile) -> Result<(Vec<Concave>, Vec<Primary>), SheetError> {
    let poly = sheet.polygon()?;
    let cv = concave_vertices(&poly, sheet.jaw_radius);
    let groove = Groove {
        cone_angle: sheet.cone_angle_deg.unwrap_or(45.0).to_radians(),
        half_thickness: sheet.thickness() / 2.0,
    };
    let ids: Vec<usize> = (0..cv.len())
        .filter(|&i| cv[i].clear && cv[i].ring > 0)
        .collect();
    let mut out = Vec::new();
    for (x, &i) in ids.iter().enumerate() {
        for &j in &ids[x + 1..] {
            let (a, b) = (&cv[i].notch, &cv[j].notch);
            let Ok(t) = test(a, b) else { continue };
            if t.kind != Some(Kind::Expanding) {
                continue;
            }
            let d = (a.centre[0] - b.centre[0]).hypot(a.centre[1] - b.centre[1]);
            if d < a.radius + b.radius {
                continue;
            }
            let Ok(s) = sensitivity_3d(a, b, Kind::Expanding, groove) else {
                continue;
            };
            let ca = a.contacts();
            let cb = b.contacts();
            out.push(Primary {
                a: a.vertex,
                b: b.vertex,
                jaw_centres: [a.centre, b.centre],
                kind: "expanding",
                quality: s.q,
                r: [s.r_x, s.r_y, s.r_z],
                contacts: [ca[0].p, ca[1].p, cb[0].p, cb[1].p],
            });
        }
    }
    sort_by_quality(
        &mut out,
        |p| p.quality,
        |p| (p.a[0] - p.b[0]).hypot(p.a[1] - p.b[1]),
    );
    Ok((cv, out))
}

/// The plate problem for one primary pair: factorization, base solution and
/// the candidate-site compliance block.
pub struct Phase2 {
    /// Candidate site node indices.
    pub sites: Vec<usize>,
    /// Base deflection u0 at every node (primary jaws only).
    pub free_deflection: Vec<f64>,
    /// Compliance C\[node\]\[site\] = w_node under a unit +z force at the site
    /// (row-major, nodes × sites).
    pub compliance: Vec<f64>,
    /// Tolerance per node.
    pub tolerance: Vec<f64>,
    /// Jaw nodes (w = 0).
    pub jaw_nodes: Vec<usize>,
    /// Node coordinates.
    pub positions: Vec<P2>,
}

fn nearest_node(nodes: &[P2], p: P2) -> usize {
    let mut best = (0, f64::INFINITY);
    for (i, q) in nodes.iter().enumerate() {
        let d = (q[0] - p[0]).hypot(q[1] - p[1]);
        if d < best.1 {
            best = (i, d);
        }
    }
    best.0
}

/// Bytes the plate model takes per mesh triangle: peak RSS of `fixel
/// unilateral` on the small bracket was 4.3 KB a triangle at 42k and at 416k
/// triangles (180 MB, 1.8 GB); this is that with a 1.4 margin.
pub const PLATE_BYTES_PER_TRIANGLE: f64 = 6000.0;

/// Refuses, before meshing, a sheet whose plate model would go over
/// `search.max_memory` (2M triangles took over 8.5 GB and minutes).
pub fn check_size(sheet: &SheetFile, poly: &Polygon) -> Result<(), SheetError> {
    let triangles = poly.area() / sheet.max_area();
    let need = triangles * PLATE_BYTES_PER_TRIANGLE;
    let limit = sheet.search.max_memory * 1e9;
    if need > limit {
        return Err(SheetError::TooLarge {
            triangles: triangles.min(u64::MAX as f64) as u64,
            need: need.min(u64::MAX as f64) as u64,
            limit: limit as u64,
        });
    }
    Ok(())
}

/// Meshes the sheet. The groove contact points of every seatable hole-corner
/// jaw are inserted into the hole outlines first, so that the primary jaws
/// constrain mesh nodes exactly at their contacts (two distinct nodes per
/// jaw, which is what grounds the plate's rotation about the jaw line).
pub fn sheet_mesh(sheet: &SheetFile) -> Result<Mesh, SheetError> {
    sheet_mesh_with(sheet, &[])
}

/// [`sheet_mesh`] with `extra` points of the sheet as nodes too (the
/// supports of a fixture re-checked on a finer mesh).
pub fn sheet_mesh_with(sheet: &SheetFile, extra: &[P2]) -> Result<Mesh, SheetError> {
    let poly = sheet.polygon()?;
    check_size(sheet, &poly)?;
    let area = poly.area();
    let max_area = sheet.max_area();
    let cv = concave_vertices(&poly, sheet.jaw_radius);
    let mut pinned = poly.clone();
    let scale = area.sqrt();
    for c in cv.iter().filter(|c| c.clear && c.ring > 0) {
        for t in c.notch.contacts() {
            pinned.insert_on_edge(t.p, 1e-9 * scale, 1e-6 * scale);
        }
    }
    // A point this close to an edge is on it (put onto it, a move of at
    // most 1e-4 of the part's size): kept inside, it makes sliver
    // triangles of its distance's size, which the mesh check refuses
    // below about 1e-6 of the size (loads 1e-5 and 1.5e-4 mm from the
    // bracket's edge were refused as degenerate meshes).
    let on = 1e-4 * crate::geom::bbox_diag(&poly.outer);
    let (mut on_edge, mut inside) = written_points(sheet, &poly, on)?;
    for &q in extra {
        match place(&poly, q, on) {
            Place::Boundary => on_edge.push(q),
            Place::Inside => inside.push(q),
            Place::Outside => {}
        }
    }
    for q in on_edge {
        pinned.insert_on_edge(q, on, 1e-6 * scale);
    }
    Ok(mesh_polygon_with(
        &pinned.outer,
        &pinned.holes,
        &inside,
        max_area,
        25.0,
    )?)
}

/// Where a written point lies on the sheet's polygon.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Place {
    /// Within `on` of an edge.
    Boundary,
    /// Inside the outline and outside every hole.
    Inside,
    /// Outside the outline or in a hole.
    Outside,
}

fn place(poly: &Polygon, p: P2, on: f64) -> Place {
    let d = std::iter::once(&poly.outer)
        .chain(poly.holes.iter())
        .flat_map(|r| (0..r.len()).map(move |i| segment_distance(p, r[i], r[(i + 1) % r.len()]).0))
        .fold(f64::INFINITY, f64::min);
    if d <= on {
        Place::Boundary
    } else if point_in_polygon(p, &poly.outer) && !poly.holes.iter().any(|h| point_in_polygon(p, h))
    {
        Place::Inside
    } else {
        Place::Outside
    }
}

/// The points the plate mesh has as nodes so that loads act and
/// tolerances are checked where the sheet file writes them (the nearest
/// node of a mesh can be far from a load, and a tolerance zone can hold no
/// node at all): every load point, and 8 points on the circle of each
/// load's own tolerance zone (`radius`) that lie inside the sheet. Returns
/// (points on the boundary, points inside); a load outside the sheet or in
/// a hole is an error, never moved.
fn written_points(
    sheet: &SheetFile,
    poly: &Polygon,
    on: f64,
) -> Result<(Vec<P2>, Vec<P2>), SheetError> {
    let (mut edge, mut inside) = (vec![], vec![]);
    for (i, l) in sheet.loads.iter().enumerate() {
        match place(poly, l.p, on) {
            Place::Boundary => edge.push(l.p),
            Place::Inside => inside.push(l.p),
            Place::Outside => {
                return Err(SheetError::Invalid {
                    field: format!("loads[{i}].p"),
                    problem: "lies outside the sheet or inside a hole (a load acts where it is written, never at the nearest node)",
                });
            }
        }
        if let (Some(_), Some(r)) = (l.tolerance, l.radius) {
            for k in 0..ZONE_POINTS {
                let a = k as f64 * std::f64::consts::TAU / ZONE_POINTS as f64;
                let q = [l.p[0] + r * a.cos(), l.p[1] + r * a.sin()];
                if place(poly, q, 0.05 * r) == Place::Inside {
                    inside.push(q);
                }
            }
        }
    }
    Ok((edge, inside))
}

/// Points of a load's tolerance circle made mesh nodes (by [`sheet_mesh`]).
pub const ZONE_POINTS: usize = 8;

/// Drops supports that a valid fixture does not need, one at a time while
/// the fixture stays valid, pass after pass until a whole pass removes
/// none: then no single support of the set can be removed (pushing-only
/// supports are not monotone, so one pass was not enough: removing one
/// can free another). At most `set.len()` passes.
pub fn prune(p: &Phase2, set: &[usize]) -> Vec<usize> {
    let valid = |s: &[usize]| {
        if s.is_empty() {
            p.unsupported().ok()
        } else {
            p.evaluate(s, false).is_some_and(|e| e.ok())
        }
    };
    let mut cur = set.to_vec();
    loop {
        let before = cur.len();
        let mut k = 0;
        while k < cur.len() {
            let mut trial = cur.clone();
            trial.remove(k);
            if valid(&trial) {
                cur = trial;
            } else {
                k += 1;
            }
        }
        if cur.len() == before {
            return cur;
        }
    }
}

/// The mesh nodes of the primary jaws' contacts, sorted, once each.
fn jaw_nodes(nodes: &[P2], jaw_points: &[P2]) -> Vec<usize> {
    let mut j: Vec<usize> = jaw_points.iter().map(|p| nearest_node(nodes, *p)).collect();
    j.sort_unstable();
    j.dedup();
    j
}

/// The tolerance at every node: the sheet's, or the least of the regions
/// and load zones it lies in (a load's own node included).
fn tolerances(sheet: &SheetFile, plate: &Plate) -> Vec<f64> {
    let nodes = &plate.mesh.nodes;
    let mut tol = vec![sheet.tolerance; nodes.len()];
    for (i, p) in nodes.iter().enumerate() {
        for r in &sheet.tolerance_regions {
            if point_in_polygon(*p, &r.polygon) {
                tol[i] = tol[i].min(r.tolerance);
            }
        }
        for l in &sheet.loads {
            if let (Some(t), Some(rad)) = (l.tolerance, l.radius) {
                if (p[0] - l.p[0]).hypot(p[1] - l.p[1]) <= rad {
                    tol[i] = tol[i].min(t);
                }
            }
        }
    }
    for l in &sheet.loads {
        if let Some(t) = l.tolerance {
            let k = nearest_node(nodes, l.p);
            tol[k] = tol[k].min(t);
        }
    }
    tol
}

/// Candidate support sites: the allowed nodes (not a jaw's, inside
/// `stay_in`, outside `stay_out`) thinned on a grid to `search.max_sites`,
/// plus the allowed nodes under the loads (a backing support under a weld
/// spot or a clamp).
fn candidate_sites(sheet: &SheetFile, nodes: &[P2], jaw_nodes: &[usize]) -> Vec<usize> {
    let allowed: Vec<usize> = (0..nodes.len())
        .filter(|i| !jaw_nodes.contains(i))
        .filter(|&i| {
            let p = nodes[i];
            (sheet.stay_in.is_empty() || sheet.stay_in.iter().any(|r| point_in_polygon(p, r)))
                && !sheet.stay_out.iter().any(|r| point_in_polygon(p, r))
        })
        .collect();
    let mut sites = thin(nodes, &allowed, sheet.search.max_sites);
    for l in &sheet.loads {
        let k = nearest_node(nodes, l.p);
        if allowed.binary_search(&k).is_ok() && !sites.contains(&k) {
            sites.push(k);
        }
    }
    sites
}

impl Phase2 {
    /// Sets up the plate for a primary pair: jaws at `jaw_points`, the
    /// candidate sites the allowed nodes thinned to `search.max_sites`
    /// (with the nodes under the loads).
    pub fn new(
        sheet: &SheetFile,
        plate: &Plate,
        jaw_points: &[P2],
        progress: &dyn Fn(&str),
    ) -> Result<(Phase2, PlateFactor), SheetError> {
        let nodes = &plate.mesh.nodes;
        let jaw_nodes = jaw_nodes(nodes, jaw_points);
        let sites = candidate_sites(sheet, nodes, &jaw_nodes);
        Phase2::at_sites(sheet, plate, jaw_nodes, sites, progress)
    }

    /// The plate for a primary pair with these site nodes: the loads'
    /// free deflection, the nodal tolerances and the sites' unit-load
    /// compliance block.
    pub fn at_sites(
        sheet: &SheetFile,
        plate: &Plate,
        jaw_nodes: Vec<usize>,
        sites: Vec<usize>,
        progress: &dyn Fn(&str),
    ) -> Result<(Phase2, PlateFactor), SheetError> {
        let nodes = &plate.mesh.nodes;
        let n = nodes.len();
        progress("factoring the plate stiffness");
        let factor = plate.factor(&jaw_nodes)?;
        let ndof = plate.ndof();
        let mut f = if sheet.pressure != 0.0 {
            plate.uniform_load(sheet.pressure)?
        } else {
            vec![0.0; ndof]
        };
        for l in &sheet.loads {
            f[nearest_node(nodes, l.p)] += l.force;
        }
        let u0: Vec<f64> = factor.solve(&f)[..n].to_vec();
        progress("solving the unit loads of the candidate sites");
        let m = sites.len();
        let mut rhs = vec![0.0; ndof * m];
        for (c, &s) in sites.iter().enumerate() {
            rhs[c * ndof + s] = 1.0;
        }
        let mut out = vec![0.0; ndof * m];
        factor.solve_many(&rhs, m, &mut out);
        let mut cm = vec![0.0; n * m];
        for c in 0..m {
            for i in 0..n {
                cm[i * m + c] = out[c * ndof + i];
            }
        }
        Ok((
            Phase2 {
                sites,
                free_deflection: u0,
                compliance: cm,
                tolerance: tolerances(sheet, plate),
                jaw_nodes,
                positions: nodes.clone(),
            },
            factor,
        ))
    }

    /// [`Phase2::evaluate`] with the full deflection, or, when the supports'
    /// system is singular, the part on its primary jaws alone (deflection
    /// u0, no reactions) so that the report still has a deflection map.
    fn evaluate_or_bare(&self, set: &[usize]) -> Eval {
        self.evaluate(set, true)
            .unwrap_or_else(|| self.unsupported())
    }

    /// The sheet on its primary jaws alone (no support): the base
    /// deflection u0, its worst ratio to the tolerance and where.
    fn unsupported(&self) -> Eval {
        let ratio = |i: usize| self.free_deflection[i].abs() / self.tolerance[i];
        Eval {
            reactions: vec![],
            ratio: (0..self.free_deflection.len()).fold(0.0f64, |m, i| m.max(ratio(i))),
            excess: 0.0,
            worst_node: (0..self.free_deflection.len())
                .fold(0, |w, i| self.worse(i, ratio(i), w, ratio(w))),
            u: self.free_deflection.clone(),
        }
    }

    /// The support reactions r of a non-empty set: C_SS r = −u0_S by faer's
    /// partially pivoted LU; `None` when a pivot is at or below 1e-13 times
    /// the largest |C_SS| (singular to working precision).
    fn reactions(&self, set: &[usize]) -> Option<Vec<f64>> {
        let (m, k) = (self.sites.len(), set.len());
        let g = faer::Mat::from_fn(k, k, |a, b| {
            self.compliance[self.sites[set[a]] * m + set[b]]
        });
        let scale = (0..k)
            .flat_map(|a| (0..k).map(move |b| (a, b)))
            .fold(0.0f64, |x, (a, b)| x.max(g[(a, b)].abs()))
            .max(1e-300);
        let lu = g.partial_piv_lu();
        let u_diag = lu.U().diagonal();
        if (0..k).any(|i| !(u_diag[i].abs() > 1e-13 * scale)) {
            return None;
        }
        let mut rhs = faer::Mat::from_fn(k, 1, |a, _| -self.free_deflection[self.sites[set[a]]]);
        faer::linalg::solvers::Solve::solve_in_place(&lu, rhs.as_mut());
        Some((0..k).map(|a| rhs[(a, 0)]).collect())
    }

    /// The worse of nodes `i` and `j` by ratio; ratios within 1e-12 of each
    /// other are a tie, broken by position (least x, then y), never by node
    /// order, so a symmetric part names the same worst point on any mesh.
    fn worse(&self, i: usize, ri: f64, j: usize, rj: f64) -> usize {
        let tie = (ri - rj).abs() <= 1e-12 * ri.max(rj);
        let left = |a: usize, b: usize| {
            let (p, q) = (self.positions.get(a), self.positions.get(b));
            p.zip(q).is_some_and(|(p, q)| (p[0], p[1]) < (q[0], q[1]))
        };
        if (tie && left(i, j)) || (!tie && ri > rj) {
            i
        } else {
            j
        }
    }

    /// Evaluates a support set (indices into `sites`): reactions, deflection
    /// (when `full`), and the max violation ratio. `None` when C_SS is singular.
    pub fn evaluate(&self, set: &[usize], full: bool) -> Option<Eval> {
        let m = self.sites.len();
        let k = set.len();
        let n = self.free_deflection.len();
        // G = C_SS, rhs = −u0_S, solved by faer's partially pivoted LU
        // (no supports: no reactions, and nothing to factor).
        let r = if k == 0 {
            Vec::new()
        } else {
            self.reactions(set)?
        };
        let mut worst = 0.0f64;
        let mut worst_i = 0;
        let mut excess = 0.0f64;
        let mut u = if full {
            Vec::with_capacity(n)
        } else {
            Vec::new()
        };
        for i in 0..n {
            let row = &self.compliance[i * m..(i + 1) * m];
            let mut w = self.free_deflection[i];
            for (a, &sa) in set.iter().enumerate() {
                w += row[sa] * r[a];
            }
            let ratio = w.abs() / self.tolerance[i];
            excess += (ratio - 1.0).max(0.0);
            if self.worse(i, ratio, worst_i, worst) == i {
                worst = ratio;
                worst_i = i;
            }
            if full {
                u.push(w);
            }
        }
        Some(Eval {
            reactions: r,
            ratio: worst,
            excess,
            worst_node: worst_i,
            u,
        })
    }
}

/// One support-set evaluation.
#[derive(Debug, Clone)]
pub struct Eval {
    /// Reactions (+z).
    pub reactions: Vec<f64>,
    /// Max |u_i|/tol_i.
    pub ratio: f64,
    /// Σ_i max(0, |u_i|/tol_i − 1): the total violation (the greedy key).
    pub excess: f64,
    /// Where.
    pub worst_node: usize,
    /// Deflection at every node (when requested).
    pub u: Vec<f64>,
}

impl Eval {
    /// Whether every support pushes (reaction ≥ −1e-9 · max |reaction|).
    pub fn pushes(&self) -> bool {
        let s = self.reactions.iter().fold(0.0f64, |a, r| a.max(r.abs()));
        self.reactions.iter().all(|r| *r >= -1e-9 * s.max(1e-300))
    }
    /// A valid fixture: tolerances met and supports push.
    pub fn ok(&self) -> bool {
        self.ratio <= 1.0 && self.pushes()
    }
}

fn thin(nodes: &[P2], ids: &[usize], max: usize) -> Vec<usize> {
    if ids.len() <= max {
        return ids.to_vec();
    }
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for &i in ids {
        for d in 0..2 {
            lo[d] = lo[d].min(nodes[i][d]);
            hi[d] = hi[d].max(nodes[i][d]);
        }
    }
    let area = ((hi[0] - lo[0]) * (hi[1] - lo[1])).max(1e-300);
    let mut cell = (area / max as f64).sqrt();
    loop {
        let mut seen = HashSet::new();
        let mut out = Vec::new();
        for &i in ids {
            let key = (
                ((nodes[i][0] - lo[0]) / cell) as i64,
                ((nodes[i][1] - lo[1]) / cell) as i64,
            );
            if seen.insert(key) {
                out.push(i);
            }
        }
        if out.len() <= max {
            return out;
        }
        cell *= 1.1;
    }
}

/// The depth-first search of the fixture tree.
pub struct Search<'a> {
    /// The problem.
    pub p: &'a Phase2,
    /// Bounds.
    pub opts: SearchOpts,
    /// Statistics.
    pub stats: TreeStats,
    seen: HashSet<Vec<usize>>,
    start: Instant,
    /// The tree node with the least total violation seen (for the report).
    pub best: Option<(f64, Vec<usize>)>,
    /// Called with the node count now and then.
    pub tick: &'a dyn Fn(usize),
}

/// Added to the greedy key of a child whose supports pull, so that it goes
/// after every pushing one (it is not pruned: a later support may turn its
/// reaction around).
const PULLING: f64 = 1e12;

impl<'a> Search<'a> {
    /// A search over `p` with the given bounds.
    pub fn new(p: &'a Phase2, opts: SearchOpts, tick: &'a dyn Fn(usize)) -> Search<'a> {
        Search {
            p,
            opts,
            stats: TreeStats {
                exhaustive: opts.branching >= p.sites.len(),
                ..TreeStats::default()
            },
            seen: HashSet::new(),
            start: Instant::now(),
            best: None,
            tick,
        }
    }

    /// Runs the DFS from the empty support set; returns the fixture's site indices.
    pub fn run(&mut self) -> Option<Vec<usize>> {
        self.dfs(&mut Vec::new())
    }

    /// The children of `set` not seen yet, scored and ordered for the
    /// search: the site at (or nearest) the worst node of `here` first
    /// (§4.3), then by the total violation they leave and the worst ratio
    /// (pulling supports last).
    fn children(&mut self, set: &mut Vec<usize>, here: Option<&Eval>) -> Vec<(f64, f64, usize)> {
        let mut kids: Vec<(f64, f64, usize)> = Vec::new();
        for s in 0..self.p.sites.len() {
            if set.contains(&s) {
                continue;
            }
            let mut key = set.clone();
            key.push(s);
            key.sort_unstable();
            if self.seen.contains(&key) {
                continue;
            }
            set.push(s);
            let e = self.p.evaluate(set, false);
            set.pop();
            self.stats.children_scored += 1;
            if let Some(e) = e {
                // Greedy key: the total violation left, then the worst ratio.
                // Pulling supports go last but are not pruned (a later
                // support may turn their reaction around).
                let pen = if e.pushes() { 0.0 } else { PULLING };
                kids.push((e.excess + pen, e.ratio, s));
            }
        }
        // Ties (to 1e-12 of the largest key: rounding) are broken by the
        // site's place, x then y, never by node order: a mesh numbered
        // otherwise gives the same search.
        let pulls = |k: &(f64, f64, usize)| k.0 >= PULLING;
        let own = |k: &(f64, f64, usize)| if pulls(k) { k.0 - PULLING } else { k.0 };
        let scale = kids.iter().fold(1e-300f64, |m, k| m.max(own(k)).max(k.1));
        let tier = |x: f64| (x / scale * 1e12).round();
        let xy = |s: usize| self.p.positions[self.p.sites[s]];
        kids.sort_by(|a, b| {
            pulls(a)
                .cmp(&pulls(b))
                .then(tier(own(a)).total_cmp(&tier(own(b))))
                .then(tier(a.1).total_cmp(&tier(b.1)))
                .then(xy(a.2)[0].total_cmp(&xy(b.2)[0]))
                .then(xy(a.2)[1].total_cmp(&xy(b.2)[1]))
        });
        // The site at (or nearest) the worst node goes first (§4.3), then
        // the rest by the total violation they leave.
        if let Some(e) = here {
            let nodes_xy = &self.p.positions;
            let w = nodes_xy.get(e.worst_node).copied().unwrap_or([0.0, 0.0]);
            if let Some(pos) = (0..kids.len()).min_by(|a, b| {
                let d = |k: usize| {
                    let q = nodes_xy[self.p.sites[kids[k].2]];
                    (q[0] - w[0]).hypot(q[1] - w[1])
                };
                d(*a).total_cmp(&d(*b))
            }) {
                let k = kids.remove(pos);
                kids.insert(0, k);
            }
        }
        kids
    }

    fn dfs(&mut self, set: &mut Vec<usize>) -> Option<Vec<usize>> {
        if self.stats.nodes_visited >= self.opts.max_nodes
            || self.start.elapsed().as_secs_f64() > self.opts.max_seconds
        {
            self.stats.node_limit_hit = true;
            return None;
        }
        self.stats.nodes_visited += 1;
        self.stats.depth = self.stats.depth.max(set.len());
        if self.stats.nodes_visited % 64 == 0 {
            (self.tick)(self.stats.nodes_visited);
        }
        let here = if set.is_empty() {
            Some(self.p.unsupported())
        } else {
            self.p.evaluate(set, false)
        };
        if let Some(e) = &here {
            if !set.is_empty() && e.pushes() && self.best.as_ref().is_none_or(|b| e.excess < b.0) {
                self.best = Some((e.excess, set.clone()));
            }
            if e.ok() {
                return Some(set.clone());
            }
        }
        if set.len() >= self.opts.max_supports {
            return None;
        }
        let kids = self.children(set, here.as_ref());
        for &(_, _, s) in kids.iter().take(self.opts.branching) {
            let mut key = set.clone();
            key.push(s);
            key.sort_unstable();
            if !self.seen.insert(key) {
                continue;
            }
            set.push(s);
            let r = self.dfs(set);
            set.pop();
            if r.is_some() {
                return r;
            }
            if self.stats.node_limit_hit {
                return None;
            }
        }
        None
    }
}

/// Exhaustive search over all support sets of size ≤ `max`, smallest first:
/// the first valid fixture in lexicographic order of each size, or `None`.
pub fn exhaustive(p: &Phase2, max: usize) -> Option<Vec<usize>> {
    let m = p.sites.len();
    if p.free_deflection
        .iter()
        .zip(p.tolerance.iter())
        .all(|(u, t)| u.abs() <= *t)
    {
        return Some(vec![]);
    }
    for k in 1..=max.min(m) {
        let mut idx: Vec<usize> = (0..k).collect();
        loop {
            if p.evaluate(&idx, false).is_some_and(|e| e.ok()) {
                return Some(idx);
            }
            if !next_combination(&mut idx, m) {
                break;
            }
        }
    }
    None
}

/// Phase I + Phase II for a sheet.
pub fn plan(
    sheet: &SheetFile,
    progress: &dyn Fn(&str),
    tick: &dyn Fn(usize),
) -> Result<Fixture, SheetError> {
    let t0 = Instant::now();
    sheet.validate()?;
    progress("Phase I: primary jaw pairs");
    let (_cv, prim) = primaries(sheet)?;
    progress("meshing the sheet");
    let mesh = sheet_mesh(sheet)?;
    let m = &sheet.material;
    let plate = Plate::new(&mesh, m.youngs_modulus, m.poisson_ratio, sheet.thickness());
    let mut stats = TreeStats::default();
    let mut fallback: Option<(Primary, Eval, Vec<usize>, usize, Phase2)> = None;
    let load_points: Vec<P2> = sheet.loads.iter().map(|l| l.p).collect();
    if prim.is_empty() {
        return Ok(no_primary(sheet, mesh, load_points, t0));
    }
    let mut sites_n = 0;
    for pr in prim.iter().take(sheet.search.max_primaries.max(1)) {
        stats.primaries_tried += 1;
        progress("Phase II: plate model for the primary pair");
        let (p2, _f) = match Phase2::new(sheet, &plate, &pr.contacts, progress) {
            Ok(x) => x,
            Err(e) => {
                if fallback.is_none()
                    && stats.primaries_tried >= prim.len().min(sheet.search.max_primaries)
                {
                    return Err(e);
                }
                continue;
            }
        };
        sites_n = p2.sites.len();
        progress("Phase II: depth-first search of the fixture tree");
        let mut search = Search::new(&p2, sheet.search, tick);
        let found = search.run();
        stats.absorb(&search.stats);
        if let Some(set) = found {
            let set = prune(&p2, &set);
            let e = p2.evaluate_or_bare(&set);
            let e = if set.is_empty() {
                Eval {
                    u: p2.free_deflection.clone(),
                    ..e
                }
            } else {
                e
            };
            stats.depth = set.len();
            let fx = finish(
                sheet,
                pr.clone(),
                prim.clone(),
                &p2,
                &set,
                e,
                stats,
                None,
                mesh,
                t0,
                load_points,
            );
            return checked_on_finer_mesh(sheet, fx, progress);
        }
        if fallback.is_none() {
            // Keep the least-violating support set seen for the report.
            let best = search.best.clone().map(|b| b.1).unwrap_or_default();
            let e = p2.evaluate_or_bare(&best);
            fallback = Some((pr.clone(), e, best, 0, p2));
        }
    }
    let why = failure_reason(sheet, &stats, sites_n);
    let Some((pr, e, set, _, p2)) = fallback else {
        return Err(SheetError::NoPrimaryModelled);
    };
    Ok(finish(
        sheet,
        pr,
        prim,
        &p2,
        &set,
        e,
        stats,
        Some(why),
        mesh,
        t0,
        load_points,
    ))
}

/// A found fixture re-checked with [`recheck`] on finer and finer meshes
/// (the element size halved each time), at least [`RECHECKS`] and at most
/// [`MAX_RECHECKS`] of them, until max |w|/tol changes by at most
/// [`CONVERGED`] between the last two meshes: where it fails on one, its
/// tolerances are not met (the answer was the mesh's); where the next mesh
/// is too large, or the ratio has not settled, the message says so.
fn checked_on_finer_mesh(
    sheet: &SheetFile,
    mut fx: Fixture,
    progress: &dyn Fn(&str),
) -> Result<Fixture, SheetError> {
    let Some(pr) = fx.primary.clone().filter(|_| fx.tolerance_met) else {
        return Ok(fx);
    };
    let mut last = fx.max_ratio;
    for level in 1..=MAX_RECHECKS {
        progress("re-checking the fixture on finer meshes");
        let Some(r) = recheck(sheet, &pr, &fx.supports, level)? else {
            fx.message = Some(format!(
                "re-checked on {} finer mesh(es): the next would go over search.max_memory or {RECHECK_TRIANGLES} triangles; {}",
                level - 1,
                settling(&fx)
            ));
            return Ok(fx);
        };
        let (failed, ratio) = (!r.tolerance_met, r.max_ratio);
        fx.refinement.push(r);
        if failed {
            fx.tolerance_met = false;
            fx.minimal = false;
            fx.message = Some(format!(
                "the fixture meets its tolerances on this mesh (max |w|/tol {:.3}) but not with the element size halved {level} time(s) ({ratio:.3}): the answer depends on the mesh; make max_area smaller",
                fx.max_ratio
            ));
            return Ok(fx);
        }
        fx.converged = (ratio - last).abs() <= CONVERGED * ratio;
        last = ratio;
        if fx.converged && level >= RECHECKS {
            return Ok(fx);
        }
    }
    fx.message = Some(settling(&fx));
    Ok(fx)
}

/// How max |w|/tol moved over the last two meshes, for the message of a
/// re-check that stopped before it settled.
fn settling(fx: &Fixture) -> String {
    let mut r: Vec<f64> = vec![fx.max_ratio];
    r.extend(fx.refinement.iter().map(|x| x.max_ratio));
    match r.as_slice() {
        [_] => "no finer mesh was solved: the verdict is this mesh's alone".into(),
        [.., a, b] if !fx.converged => format!(
            "max |w|/tol moved {:.1} % between the last two meshes ({a:.3} to {b:.3}): not settled to {:.0} %",
            100.0 * (b - a).abs() / b.abs().max(1e-300),
            100.0 * CONVERGED
        ),
        _ => "max |w|/tol settled".into(),
    }
}

/// The report when Phase I finds no primary jaw pair.
fn no_primary(sheet: &SheetFile, mesh: Mesh, load_points: Vec<P2>, t0: Instant) -> Fixture {
    Fixture {
        primary: None,
        primaries: vec![],
        supports: vec![],
        reactions: vec![],
        max_deflection: 0.0,
        max_ratio: f64::INFINITY,
        tolerance_at_max: sheet.tolerance,
        tolerance_met: false,
        minimal: false,
        tree: TreeStats::default(),
        message: Some(
            "Phase I found no expanding grooved-jaw pair between hole corners: no unilateral fixture with these jaws"
                .into(),
        ),
        mesh: [mesh.nodes.len(), mesh.tris.len()],
        sites: 0,
        seconds: t0.elapsed().as_secs_f64(),
        deflection: vec![],
        mesh_data: mesh,
        load_points,
        loads: vec![],
        refinement: vec![],
        converged: false,
    }
}

/// Finer meshes a found fixture is re-solved on at least ([`recheck`]).
pub const RECHECKS: u32 = 2;

/// Finer meshes a found fixture is re-solved on at most.
pub const MAX_RECHECKS: u32 = 4;

/// The re-checks stop when max |w|/tol changes by at most this fraction
/// between the last two meshes ([`Fixture::converged`]).
pub const CONVERGED: f64 = 0.05;

/// The largest mesh a re-check builds (triangles expected): past it the
/// re-check costs more than the plan (the small bracket at max_area 0.5,
/// 42k triangles, took 30-42 s with its 666k-triangle second re-check).
pub const RECHECK_TRIANGLES: f64 = 2.5e5;

/// Re-solves a fixture (the primary's contacts, the supports) on the
/// sheet meshed at 4^-`level` of the triangle area (the element size
/// halved `level` times) with the supports as nodes: the deflections that
/// decided the verdict on the plan's mesh, checked on a finer one. `None`
/// when that mesh would go over `search.max_memory` or
/// [`RECHECK_TRIANGLES`].
pub fn recheck(
    sheet: &SheetFile,
    primary: &Primary,
    supports: &[P2],
    level: u32,
) -> Result<Option<Recheck>, SheetError> {
    let mut fine = sheet.clone();
    fine.max_area = Some(sheet.max_area() / 4f64.powi(level as i32));
    let poly = fine.polygon()?;
    if check_size(&fine, &poly).is_err() || poly.area() / fine.max_area() > RECHECK_TRIANGLES {
        return Ok(None);
    }
    let mesh = sheet_mesh_with(&fine, supports)?;
    let m = &sheet.material;
    let plate = Plate::new(&mesh, m.youngs_modulus, m.poisson_ratio, sheet.thickness());
    let nodes = &plate.mesh.nodes;
    let jaws = jaw_nodes(nodes, &primary.contacts);
    let sites: Vec<usize> = supports.iter().map(|p| nearest_node(nodes, *p)).collect();
    let (p2, _) = Phase2::at_sites(&fine, &plate, jaws, sites, &|_| {})?;
    let all: Vec<usize> = (0..supports.len()).collect();
    let e = p2.evaluate_or_bare(&all);
    let u = if e.u.is_empty() {
        p2.free_deflection.clone()
    } else {
        e.u.clone()
    };
    Ok(Some(Recheck {
        max_area: fine.max_area(),
        mesh: [mesh.nodes.len(), mesh.tris.len()],
        max_ratio: e.ratio,
        tolerance_met: e.ok(),
        loads: load_checks(&fine, nodes, &u, &p2.tolerance),
    }))
}

/// Why no fixture was found: a search bound, a proof within the bounds, or
/// the greedy tree's limits.
fn failure_reason(sheet: &SheetFile, stats: &TreeStats, sites: usize) -> String {
    let o = &sheet.search;
    if stats.node_limit_hit {
        format!(
            "no fixture found before the search bound ({} nodes or {} s); raise search.max_nodes / search.max_seconds",
            o.max_nodes, o.max_seconds
        )
    } else if stats.exhaustive {
        format!(
            "proved: no set of at most {} supports on the {sites} candidate sites meets the tolerances (exhaustive within bounds)",
            o.max_supports
        )
    } else {
        format!(
            "no fixture in the greedy tree (at most {} supports, {} children per node, {} primary pairs); this is not a proof for larger branching",
            o.max_supports, o.branching, stats.primaries_tried
        )
    }
}

#[allow(clippy::too_many_arguments)]
fn finish(
    sheet: &SheetFile,
    pr: Primary,
    prim: Vec<Primary>,
    p2: &Phase2,
    set: &[usize],
    e: Eval,
    stats: TreeStats,
    message: Option<String>,
    mesh: Mesh,
    t0: Instant,
    load_points: Vec<P2>,
) -> Fixture {
    let nodes = &mesh.nodes;
    let u = if e.u.is_empty() {
        p2.free_deflection.clone()
    } else {
        e.u.clone()
    };
    let max_deflection = u.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let (mut ratio, mut at) = (0.0f64, sheet.tolerance);
    for (w, t) in u.iter().zip(p2.tolerance.iter()) {
        if w.abs() / t > ratio {
            ratio = w.abs() / t;
            at = *t;
        }
    }
    let loads = load_checks(sheet, nodes, &u, &p2.tolerance);
    Fixture {
        loads,
        refinement: vec![],
        converged: false,
        primary: Some(pr),
        primaries: prim,
        supports: set.iter().map(|&s| nodes[p2.sites[s]]).collect(),
        reactions: e.reactions.clone(),
        max_deflection,
        max_ratio: ratio,
        tolerance_at_max: at,
        tolerance_met: message.is_none() && ratio <= 1.0,
        minimal: message.is_none() && ratio <= 1.0,
        tree: stats,
        message,
        mesh: [mesh.nodes.len(), mesh.tris.len()],
        sites: p2.sites.len(),
        seconds: t0.elapsed().as_secs_f64(),
        deflection: u,
        mesh_data: mesh,
        load_points,
    }
}

/// The written loads checked on the nodal deflection `u` with the nodal
/// tolerances `tol` (the load points are mesh nodes: see [`sheet_mesh`]).
fn load_checks(sheet: &SheetFile, nodes: &[P2], u: &[f64], tol: &[f64]) -> Vec<LoadCheck> {
    let check = |k: usize| PointCheck {
        point: nodes[k],
        deflection: u[k].abs(),
        tolerance: tol[k],
        ratio: u[k].abs() / tol[k],
    };
    sheet
        .loads
        .iter()
        .map(|l| {
            let k = nearest_node(nodes, l.p);
            let zone_worst = l.tolerance.and(l.radius).map(|r| {
                (0..nodes.len())
                    .filter(|&i| (nodes[i][0] - l.p[0]).hypot(nodes[i][1] - l.p[1]) <= r)
                    .map(check)
                    .fold(check(k), |w, c| if c.ratio > w.ratio { c } else { w })
            });
            LoadCheck {
                kind: l.kind.clone(),
                at: PointCheck {
                    point: l.p,
                    ..check(k)
                },
                zone_worst,
            }
        })
        .collect()
}

/// SVG of the sheet: the deflection map (|w|/tol colour per triangle), the
/// primary jaws, the supports and the loads.
pub fn svg(sheet: &SheetFile, fx: &Fixture) -> Result<String, SheetError> {
    let poly = sheet.polygon()?;
    let (lo, hi) = bounds(poly.outer.iter().copied());
    let (b, w, h) = Frame::fit(lo, hi, 0.05, 800.0);
    let mut s = Canvas::new(w, h);
    let mesh = &fx.mesh_data;
    let wmax = fx.max_deflection.max(1e-300);
    if fx.deflection.len() == mesh.nodes.len() {
        for t in &mesh.tris {
            let w = (t.iter().map(|&i| fx.deflection[i].abs()).sum::<f64>() / 3.0) / wmax;
            // white → red
            let g = (255.0 * (1.0 - w.clamp(0.0, 1.0))) as u8;
            let _ = write!(
                s,
                "<polygon points='{:.2},{:.2} {:.2},{:.2} {:.2},{:.2}' fill='rgb(255,{g},{g})' stroke='rgb(255,{g},{g})' stroke-width='0.3'/>",
                b.x(mesh.nodes[t[0]][0]),
                b.y(mesh.nodes[t[0]][1]),
                b.x(mesh.nodes[t[1]][0]),
                b.y(mesh.nodes[t[1]][1]),
                b.x(mesh.nodes[t[2]][0]),
                b.y(mesh.nodes[t[2]][1])
            );
        }
    }
    let _ = write!(s, "{}", b.polygon_with_holes(&poly, "none", "#234"));
    for r in &sheet.stay_out {
        let stay_out = Polygon {
            outer: r.clone(),
            holes: vec![],
            ..Default::default()
        };
        let _ = write!(
            s,
            "{}",
            b.polygon_with_holes(&stay_out, "rgba(0,0,0,0.08)", "#888")
        );
    }
    if let Some(p) = &fx.primary {
        for c in p.jaw_centres {
            let _ = write!(
                s,
                "<circle cx='{:.2}' cy='{:.2}' r='{:.2}' fill='#06c' stroke='#024' stroke-width='1'/>",
                b.x(c[0]),
                b.y(c[1]),
                b.len(sheet.jaw_radius).max(3.0)
            );
        }
        let _ = write!(
            s,
            "<line x1='{:.2}' y1='{:.2}' x2='{:.2}' y2='{:.2}' stroke='#06c' stroke-dasharray='4'/>",
            b.x(p.jaw_centres[0][0]),
            b.y(p.jaw_centres[0][1]),
            b.x(p.jaw_centres[1][0]),
            b.y(p.jaw_centres[1][1])
        );
    }
    for q in &fx.supports {
        let _ = write!(
            s,
            "<rect x='{:.2}' y='{:.2}' width='8' height='8' fill='#0a0' stroke='#040'/>",
            b.x(q[0]) - 4.0,
            b.y(q[1]) - 4.0
        );
    }
    for q in &fx.load_points {
        let _ = write!(
            s,
            "<path d='M{:.2},{:.2} l-5,-9 l10,0 Z' fill='#c00'/>",
            b.x(q[0]),
            b.y(q[1])
        );
    }
    let _ = write!(
        s,
        "<text x='10' y='20' font-size='14'>max |w| = {:.4} (ratio to tolerance {:.3}); {} supports; {}</text>",
        fx.max_deflection,
        fx.max_ratio,
        fx.supports.len(),
        if fx.tolerance_met {
            "tolerances met"
        } else {
            "tolerances NOT met"
        }
    );
    Ok(s.finish())
}
