//! D-space (ALGORITHMS.md §5): a deformation is the vector q ∈ R^{2N} of nodal
//! positions, X = q − q0 its displacement from the undeformed mesh.
//!
//! * D_T: topology-preserving deformations — no inverted (or collapsed)
//!   element and no self-intersecting boundary.
//! * D-obstacle of a polygonal finger body A: some element overlaps A's interior
//!   (touching is contact, not collision).
//! * D_free = D_T minus the D-obstacles of all fingers.
//! * U(q) = ½ XᵀKX.
//! * [`deform_closure`]: is a configuration in D_free held in deform closure by
//!   fixed polygonal jaws? It must be an equilibrium with pushing contacts
//!   (K X = Σ λ_i n_i over the touching boundary nodes, λ_i ≥ 0, zero elsewhere),
//!   and a strict local minimum of U on D_free. To first order, rigid
//!   (infinitesimal) motions r leave U unchanged (K r = 0, rᵀKX = 0), every other
//!   feasible direction raises U (first-order term Σλ_i n_i·d_i ≥ 0, second
//!   order dᵀKd > 0); so the minimum is strict iff no nonzero rigid motion keeps
//!   every touching node off its jaw: first-order form closure of the touching
//!   contacts, which [`fixel_core::closure()`] decides. This is Theorem 1 of the
//!   paper in one direction (form closure ⇒ deform closure).

use crate::fem::Fem;
use crate::fem::mesh::Mesh;
use crate::geom::{
    P2, cross3, point_in_polygon, polygon_area, segment_distance, segments_intersect,
};
use fixel_core::{Contact2, ContactModel, Frame, Wrenches, closure};

/// Why a configuration is not in D_free.
#[derive(Debug, Clone, PartialEq)]
pub enum Violation {
    /// Element `0` is inverted or collapsed (signed area ≤ 0).
    Inverted(usize),
    /// Boundary edges `0` and `1` (as (node, node)) intersect.
    SelfIntersection((usize, usize), (usize, usize)),
    /// Element `0` overlaps finger body `1`.
    Obstacle(usize, usize),
}

impl std::fmt::Display for Violation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Violation::Inverted(e) => write!(f, "element {e} is inverted or collapsed"),
            Violation::SelfIntersection(a, b) => {
                write!(
                    f,
                    "boundary edges {}–{} and {}–{} intersect",
                    a.0, a.1, b.0, b.1
                )
            }
            Violation::Obstacle(e, b) => write!(f, "element {e} overlaps finger body {b}"),
        }
    }
}

/// Membership in D_T: every element keeps a positive orientation and no two
/// non-adjacent boundary edges intersect.
pub fn in_dt(mesh: &Mesh, q: &[P2]) -> Result<(), Violation> {
    for (e, t) in mesh.tris.iter().enumerate() {
        if cross3(q[t[0]], q[t[1]], q[t[2]]) <= 0.0 {
            return Err(Violation::Inverted(e));
        }
    }
    let loops = mesh.boundary_loops().map_err(|_| Violation::Inverted(0))?;
    let mut edges = Vec::new();
    for l in &loops {
        for k in 0..l.len() {
            edges.push((l[k], l[(k + 1) % l.len()]));
        }
    }
    // sweep over x
    let lo = |e: &(usize, usize)| q[e.0][0].min(q[e.1][0]);
    let hi = |e: &(usize, usize)| q[e.0][0].max(q[e.1][0]);
    edges.sort_by(|a, b| {
        lo(a)
            .partial_cmp(&lo(b))
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    for a in 0..edges.len() {
        let ea = edges[a];
        for eb in edges.iter().skip(a + 1) {
            if lo(eb) > hi(&ea) {
                break;
            }
            let share = ea.0 == eb.0 || ea.0 == eb.1 || ea.1 == eb.0 || ea.1 == eb.1;
            if !share && segments_intersect(q[ea.0], q[ea.1], q[eb.0], q[eb.1]) {
                return Err(Violation::SelfIntersection(ea, *eb));
            }
        }
    }
    Ok(())
}

fn strictly_inside_triangle(p: P2, t: [P2; 3], tol: f64) -> bool {
    (0..3).all(|k| cross3(t[k], t[(k + 1) % 3], p) > tol)
}

fn proper_cross(a: P2, b: P2, c: P2, d: P2, tol: f64) -> bool {
    let d1 = cross3(c, d, a);
    let d2 = cross3(c, d, b);
    let d3 = cross3(a, b, c);
    let d4 = cross3(a, b, d);
    ((d1 > tol && d2 < -tol) || (d1 < -tol && d2 > tol))
        && ((d3 > tol && d4 < -tol) || (d3 < -tol && d4 > tol))
}

/// Whether triangle t (counter-clockwise) overlaps the interior of polygon `body`
/// (touching along boundaries does not count).
pub fn triangle_hits_polygon(t: [P2; 3], body: &[P2]) -> bool {
    let scale = t
        .iter()
        .chain(body.iter())
        .fold(0.0f64, |m, p| m.max(p[0].abs()).max(p[1].abs()));
    let tol = 1e-12 * (1.0 + scale * scale);
    let n = body.len();
    for k in 0..3 {
        for i in 0..n {
            if proper_cross(t[k], t[(k + 1) % 3], body[i], body[(i + 1) % n], tol) {
                return true;
            }
        }
    }
    // a strictly interior point of one inside the other
    let cen = [
        (t[0][0] + t[1][0] + t[2][0]) / 3.0,
        (t[0][1] + t[1][1] + t[2][1]) / 3.0,
    ];
    if point_in_polygon(cen, body) && dist_to_polygon(cen, body) > 1e-9 * (1.0 + scale) {
        return true;
    }
    body.iter().any(|&p| strictly_inside_triangle(p, t, tol))
}

/// Distance from a point to a polygon's boundary.
pub fn dist_to_polygon(p: P2, body: &[P2]) -> f64 {
    let n = body.len();
    (0..n)
        .map(|i| segment_distance(p, body[i], body[(i + 1) % n]).0)
        .fold(f64::INFINITY, f64::min)
}

/// Membership in the D-obstacle of finger body `body`: the first element that
/// overlaps it.
pub fn in_obstacle(mesh: &Mesh, q: &[P2], body: &[P2]) -> Option<usize> {
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in body {
        for d in 0..2 {
            lo[d] = lo[d].min(p[d]);
            hi[d] = hi[d].max(p[d]);
        }
    }
    mesh.tris.iter().position(|t| {
        let tri = [q[t[0]], q[t[1]], q[t[2]]];
        let out =
            (0..2).any(|d| tri.iter().all(|p| p[d] <= lo[d]) || tri.iter().all(|p| p[d] >= hi[d]));
        !out && triangle_hits_polygon(tri, body)
    })
}

/// Membership in D_free = D_T ∩ (∩_i complement of DA_i).
pub fn in_free(mesh: &Mesh, q: &[P2], bodies: &[Vec<P2>]) -> Result<(), Violation> {
    in_dt(mesh, q)?;
    for (b, body) in bodies.iter().enumerate() {
        if let Some(e) = in_obstacle(mesh, q, body) {
            return Err(Violation::Obstacle(e, b));
        }
    }
    Ok(())
}

/// Displacement X = q − q0 as a 2N vector.
pub fn displacement(mesh: &Mesh, q: &[P2]) -> Vec<f64> {
    mesh.nodes
        .iter()
        .zip(q)
        .flat_map(|(p0, p)| [p[0] - p0[0], p[1] - p0[1]])
        .collect()
}

/// U(q) = ½ XᵀKX.
pub fn energy(fem: &Fem, mesh: &Mesh, q: &[P2]) -> f64 {
    fem.energy(&displacement(mesh, q))
}

/// One touching contact of a configuration.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Touch {
    /// Mesh node.
    pub node: usize,
    /// Finger body.
    pub body: usize,
    /// Contact point (deformed).
    pub p: P2,
    /// Unit normal into the part (direction of the jaw's push).
    pub n: P2,
    /// Contact force magnitude λ (from K X · n).
    pub lambda: f64,
}

/// The deform-closure verdict of a configuration.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct DeformClosure {
    /// The configuration is in D_free (else the reason).
    pub in_free: Result<(), String>,
    /// Touching contacts.
    pub contacts: Vec<Touch>,
    /// K X is balanced by pushing contact forces.
    pub equilibrium: bool,
    /// Largest unbalanced nodal force (relative to max |K X| + 1e-300).
    pub residual: f64,
    /// Strict local minimum (first-order form closure of the touching contacts).
    pub strict: bool,
    /// Deform closure = in D_free ∧ equilibrium ∧ strict.
    pub closed: bool,
    /// U(q).
    pub energy: f64,
}

/// The contacts of the deformed boundary `q` with the jaw bodies: every
/// boundary node within `tol` of a jaw, with the normal into the part
/// (the part's own normal where it touches a jaw vertex) and the normal
/// force λ = f · n from the nodal forces `f`.
fn touches(mesh: &Mesh, q: &[P2], jaws: &[Vec<P2>], f: &[f64], tol: f64) -> Vec<Touch> {
    let loops = mesh.boundary_loops().unwrap_or_default();
    let mut contacts = Vec::new();
    for l in &loops {
        let n = l.len();
        for k in 0..n {
            let node = l[k];
            let p = q[node];
            for (b, body) in jaws.iter().enumerate() {
                let m = body.len();
                let ccw = polygon_area(body) > 0.0;
                // nearest jaw edge
                let mut best = (f64::INFINITY, 0usize, 0.0);
                for i in 0..m {
                    let (d, s) = segment_distance(p, body[i], body[(i + 1) % m]);
                    if d < best.0 {
                        best = (d, i, s);
                    }
                }
                if best.0 > tol {
                    continue;
                }
                let (i, s) = (best.1, best.2);
                let (a, c) = (body[i], body[(i + 1) % m]);
                let at_vertex = !(1e-9..=1.0 - 1e-9).contains(&s);
                let nrm = if at_vertex {
                    // jaw vertex on the part's boundary: the part's inward normal
                    let (pp, pn) = (q[l[(k + n - 1) % n]], q[l[(k + 1) % n]]);
                    let t = [pn[0] - pp[0], pn[1] - pp[1]];
                    let len = t[0].hypot(t[1]);
                    [-t[1] / len, t[0] / len]
                } else {
                    let t = [c[0] - a[0], c[1] - a[1]];
                    let len = t[0].hypot(t[1]);
                    // outward normal of the jaw = into the part
                    if ccw {
                        [t[1] / len, -t[0] / len]
                    } else {
                        [-t[1] / len, t[0] / len]
                    }
                };
                let lambda = f[2 * node] * nrm[0] + f[2 * node + 1] * nrm[1];
                contacts.push(Touch {
                    node,
                    body: b,
                    p,
                    n: nrm,
                    lambda,
                });
            }
        }
    }
    contacts
}

/// Whether frictionless contacts at the touches form-close the part
/// (reference at the centroid of `q`, torque scale its radius).
fn form_closed(contacts: &[Touch], q: &[P2]) -> bool {
    let cs: Vec<Contact2<f64>> = contacts
        .iter()
        .map(|c| Contact2 { p: c.p, n: c.n })
        .collect();
    let cen = q.iter().fold([0.0, 0.0], |s, p| [s[0] + p[0], s[1] + p[1]]);
    let cen = [cen[0] / q.len() as f64, cen[1] / q.len() as f64];
    let scale = q
        .iter()
        .fold(0.0f64, |m, p| m.max((p[0] - cen[0]).hypot(p[1] - cen[1])))
        .max(1e-300);
    let frame = Frame {
        reference: [cen[0], cen[1], 0.0],
        torque_scale: scale,
    };
    match Wrenches::<f64, { crate::rigid::grasp::CAPACITY }>::from_planar(
        &cs,
        ContactModel::Frictionless,
        frame,
    ) {
        Ok(g) => closure(&g).is_ok_and(|c| c.is_form_closed()),
        Err(_) => false,
    }
}

/// Tests a configuration q against fixed polygonal jaws: see the module docs.
/// `tol` is the touching distance.
pub fn deform_closure(
    fem: &Fem,
    mesh: &Mesh,
    q: &[P2],
    jaws: &[Vec<P2>],
    tol: f64,
) -> DeformClosure {
    let in_free = in_free(mesh, q, jaws).map_err(|v| v.to_string());
    let x = displacement(mesh, q);
    let f = fem.apply(&x);
    let energy = 0.5 * f.iter().zip(&x).map(|(a, b)| a * b).sum::<f64>();
    let fmax = f.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let contacts = touches(mesh, q, jaws, &f, tol);
    // residual: f minus the normal parts at contacts
    let mut res = f.clone();
    let mut neg = false;
    for c in &contacts {
        res[2 * c.node] -= c.lambda * c.n[0];
        res[2 * c.node + 1] -= c.lambda * c.n[1];
        if c.lambda < -1e-9 * (fmax + 1e-300) {
            neg = true;
        }
    }
    let rmax = res.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let residual = if fmax > 0.0 { rmax / fmax } else { rmax };
    let equilibrium = !neg && (fmax == 0.0 || residual <= 1e-6);
    let strict = !contacts.is_empty() && form_closed(&contacts, q);
    let closed = in_free.is_ok() && equilibrium && strict;
    DeformClosure {
        in_free,
        contacts,
        equilibrium,
        residual,
        strict,
        closed,
        energy,
    }
}
