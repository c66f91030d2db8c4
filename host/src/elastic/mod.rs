//! Elastic grasps on the host: the tolerable-motion and allowable-load
//! polytopes of Xiong, Ding & Wang §4 (D0, D = D0 ∩ D1, F = F0 ∩ F1), their
//! vertices, facets (labelled by the contact that bounds them), volumes and
//! 2-D / 3-D slices through chosen wrench axes, and an SVG of a 2-D slice.
//!
//! Sign convention as in [`fixel_core::elastic`]: an external load w is
//! balanced by Gλ = −w, A = −K Gᵀ Ks⁻¹, contact i is compressed by −g_i·d.
//! In the r coordinates of span G (the orthonormal basis of
//! [`fixel_core::linalg::span`]):
//!
//! * D0 = {d : g_i·d ≤ ε0_i} (32), D1 = {d : −g_i·d ≤ ε̄_i − ε0_i};
//! * F0 = {w : −A_i·w ≤ λ0_i} (37), F1 = {w : A_i·w ≤ λ̄_i − λ0_i} (38).
//!
//! F = Ks D (Prop. 8), so vol F = det(Ks) vol D: the tests check this
//! identity and the volumes against Monte Carlo estimates.

pub mod analysis;
pub mod design;
pub mod polytope;
pub mod sites;

use crate::geom::bounds;
use crate::io::svg::{Canvas, Frame, escape};
use crate::rigid::grasp::{CAPACITY, HostWrenches};
use fixel_core::elastic::Elastic;
use fixel_core::linalg::{Span, span};
use polytope::{PolyError, Polytope};
use serde::Serialize;
use std::fmt::Write as _;

/// The host's elastic grasp type.
pub type HostElastic = Elastic<f64, CAPACITY>;

/// What a constraint of D or F expresses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Bound {
    /// The wrench's force drops to 0 (the contact lifts off): D0 / F0.
    LiftOff,
    /// The wrench's force reaches its limit λ̄: D1 / F1.
    ForceLimit,
}

/// One constraint row: which wrench (and contact) and which bound.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct Label {
    /// Index of the wrench (column of G).
    pub wrench: usize,
    /// Index of the contact that generated it.
    pub contact: usize,
    /// Lift-off or force limit.
    pub kind: Bound,
}

/// Half-spaces a_i·x ≤ b_i with their labels.
#[derive(Clone, Debug, Default)]
pub struct Halfspaces {
    /// Normals (k entries each).
    pub a: Vec<Vec<f64>>,
    /// Offsets.
    pub b: Vec<f64>,
    /// What each row means.
    pub labels: Vec<Label>,
}

/// A facet of a reported polytope.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FacetOut {
    /// The wrench whose bound carries the facet.
    pub wrench: usize,
    /// Its contact.
    pub contact: usize,
    /// Lift-off or force limit.
    pub kind: Bound,
    /// Indices into `vertices`.
    pub vertices: Vec<usize>,
}

/// A polytope as reported: vertices in the original n coordinates.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PolytopeOut {
    /// Its dimension (r, the rank of G, for D and F; 2 or 3 for slices).
    pub dim: usize,
    /// Vertices (n coordinates for D and F, slice coordinates for slices).
    pub vertices: Vec<Vec<f64>>,
    /// Facets with the bound that carries each.
    pub facets: Vec<FacetOut>,
    /// The dim-dimensional volume (area for a 2-D slice).
    pub volume: f64,
}

/// An edge of a 2-D slice, labelled by the contact bound that carries it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EdgeOut {
    /// Start vertex (index into `vertices`, counter-clockwise).
    pub from: usize,
    /// End vertex.
    pub to: usize,
    /// The wrench whose bound carries the edge (null if none is tight on both ends).
    pub wrench: Option<usize>,
    /// Its contact.
    pub contact: Option<usize>,
    /// Lift-off or force limit.
    pub kind: Option<Bound>,
}

/// A 2-D or 3-D slice of the allowable loads F through chosen axes (the
/// other wrench coordinates held at 0).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SliceOut {
    /// Axis indices of the wrench space.
    pub axes: Vec<usize>,
    /// Vertices in slice coordinates (counter-clockwise for 2-D).
    pub vertices: Vec<Vec<f64>>,
    /// 2-D: area; null for 3-D.
    pub area: Option<f64>,
    /// 3-D: volume; null for 2-D.
    pub volume: Option<f64>,
    /// 2-D: the edges in order with their bounding contacts.
    pub edges: Vec<EdgeOut>,
    /// 3-D: facets.
    pub facets: Vec<FacetOut>,
}

/// The geometric data of an elastic grasp with a preload: the span basis,
/// G and A in span coordinates, ε0, ε̄, λ0, λ̄.
pub struct Sets<'a> {
    /// The elastic grasp.
    pub elastic: &'a HostElastic,
    /// Orthonormal basis of span G (first r vectors).
    pub basis: Span<f64>,
    /// Contact owning each wrench.
    pub owners: Vec<usize>,
    /// g_i in span coordinates.
    pub gr: Vec<Vec<f64>>,
    /// A_i in original coordinates.
    pub a: Vec<Vec<f64>>,
    /// Preload λ0.
    pub lambda0: Vec<f64>,
    /// Force limits λ̄ (may be +∞).
    pub limit: Vec<f64>,
}

impl<'a> Sets<'a> {
    /// Collects the data (`lambda0`, `limit` of length m, already validated).
    pub fn new(g: &HostWrenches, e: &'a HostElastic, lambda0: &[f64], limit: &[f64]) -> Self {
        let n = g.dim();
        let basis = span::<f64, CAPACITY>(g.columns(), n);
        let r = basis.rank;
        let gr = g
            .columns()
            .iter()
            .map(|c| basis.project(n, c)[..r].to_vec())
            .collect();
        let a = (0..g.len())
            .map(|i| e.response(i).map_or(vec![0.0; n], |x| x[..n].to_vec()))
            .collect();
        Sets {
            elastic: e,
            basis,
            owners: g.owners().iter().map(|o| *o as usize).collect(),
            gr,
            a,
            lambda0: lambda0.to_vec(),
            limit: limit.to_vec(),
        }
    }

    fn rank(&self) -> usize {
        self.basis.rank
    }

    fn label(&self, i: usize, kind: Bound) -> Label {
        Label {
            wrench: i,
            contact: self.owners.get(i).copied().unwrap_or(i),
            kind,
        }
    }

    fn a_span(&self, i: usize) -> Vec<f64> {
        let n = self.elastic.dim();
        let mut v = [0.0; 6];
        v[..n].copy_from_slice(&self.a[i]);
        self.basis.project(n, &v)[..self.rank()].to_vec()
    }

    /// Half-spaces of D0 (and D1 when `limits`) in span coordinates.
    pub fn motion_halfspaces(&self, limits: bool) -> Halfspaces {
        let mut h = Halfspaces::default();
        let k = self.elastic.stiffnesses();
        for (i, g) in self.gr.iter().enumerate() {
            let e0 = self.lambda0[i] / k[i];
            h.a.push(g.clone());
            h.b.push(e0);
            h.labels.push(self.label(i, Bound::LiftOff));
            if limits && self.limit[i].is_finite() {
                h.a.push(g.iter().map(|x| -x).collect());
                h.b.push(self.limit[i] / k[i] - e0);
                h.labels.push(self.label(i, Bound::ForceLimit));
            }
        }
        h
    }

    /// Half-spaces of F0 (and F1 when `limits`) in span coordinates.
    pub fn load_halfspaces(&self, limits: bool) -> Halfspaces {
        self.load_halfspaces_of(limits, |i| self.a_span(i))
    }

    /// Half-spaces of F0 (and F1 when `limits`) in the coordinates where
    /// `row(i)` is response row i: λ0_i + A_i w ≥ 0 (no lift-off) and
    /// λ0_i + A_i w ≤ λ̄_i.
    fn load_halfspaces_of(&self, limits: bool, row: impl Fn(usize) -> Vec<f64>) -> Halfspaces {
        let mut h = Halfspaces::default();
        for i in 0..self.a.len() {
            let ar = row(i);
            h.a.push(ar.iter().map(|x| -x).collect());
            h.b.push(self.lambda0[i]);
            h.labels.push(self.label(i, Bound::LiftOff));
            if limits && self.limit[i].is_finite() {
                h.a.push(ar);
                h.b.push(self.limit[i] - self.lambda0[i]);
                h.labels.push(self.label(i, Bound::ForceLimit));
            }
        }
        h
    }

    /// A polytope of span coordinates, reported in original coordinates.
    pub fn polytope(&self, h: &Halfspaces) -> Result<PolytopeOut, PolyError> {
        let r = self.rank();
        let p = Polytope::from_halfspaces(&h.a, &h.b, r)?;
        let n = self.elastic.dim();
        let vertices = p
            .vertices
            .iter()
            .map(|v| {
                let mut y = [0.0; 6];
                y[..r].copy_from_slice(v);
                self.basis.lift(n, &y)[..n].to_vec()
            })
            .collect();
        Ok(PolytopeOut {
            dim: r,
            vertices,
            facets: facets_out(&p, h),
            volume: p.volume(),
        })
    }

    /// The slice of F (F0 ∩ F1 when `limits`) through the wrench axes
    /// `axes` (2 or 3 distinct indices < n, each in span G), other
    /// coordinates 0. Errors name the offending axis.
    pub fn load_slice(&self, axes: &[usize], limits: bool) -> Result<SliceOut, String> {
        let n = self.elastic.dim();
        for &ax in axes {
            let mut e = vec![0.0; n];
            e[ax] = 1.0;
            if self.elastic.motion(&e).is_err() {
                return Err(format!(
                    "axis {ax} is outside span G: the contacts do not resist that wrench component"
                ));
            }
        }
        let h = self.load_halfspaces_of(limits, |i| axes.iter().map(|&ax| self.a[i][ax]).collect());
        let p = Polytope::from_halfspaces(&h.a, &h.b, axes.len()).map_err(|e| e.to_string())?;
        if axes.len() == 2 {
            let order = p.ccw_order();
            let pos = |v: usize| order.iter().position(|&x| x == v).unwrap_or(0);
            let vertices: Vec<Vec<f64>> = order.iter().map(|&i| p.vertices[i].clone()).collect();
            let pts: Vec<[f64; 2]> = vertices.iter().map(|v| [v[0], v[1]]).collect();
            let edges = p
                .edges()
                .into_iter()
                .map(|(i, j, common)| {
                    let l = common.first().map(|&c| h.labels[c]);
                    EdgeOut {
                        from: pos(i),
                        to: pos(j),
                        wrench: l.map(|l| l.wrench),
                        contact: l.map(|l| l.contact),
                        kind: l.map(|l| l.kind),
                    }
                })
                .collect();
            Ok(SliceOut {
                axes: axes.to_vec(),
                vertices,
                area: Some(polytope::shoelace(&pts)),
                volume: None,
                edges,
                facets: Vec::new(),
            })
        } else {
            Ok(SliceOut {
                axes: axes.to_vec(),
                vertices: p.vertices.clone(),
                area: None,
                volume: Some(p.volume()),
                edges: Vec::new(),
                facets: facets_out(&p, &h),
            })
        }
    }
}

fn facets_out(p: &Polytope, h: &Halfspaces) -> Vec<FacetOut> {
    p.facets
        .iter()
        .map(|f| {
            let l = h.labels[f.constraint];
            FacetOut {
                wrench: l.wrench,
                contact: l.contact,
                kind: l.kind,
                vertices: f.vertices.clone(),
            }
        })
        .collect()
}

/// Axis names of an n-dimensional wrench space: planar contacts (f_x, f_y,
/// m_z), spatial (f_x, f_y, f_z, m_x, m_y, m_z); raw wrenches only "0".."5".
pub fn axis_names(n: usize, from_contacts: bool) -> Vec<String> {
    match (from_contacts, n) {
        (true, 3) => ["fx", "fy", "mz"].iter().map(|s| s.to_string()).collect(),
        (true, 6) => ["fx", "fy", "fz", "mx", "my", "mz"]
            .iter()
            .map(|s| s.to_string())
            .collect(),
        _ => (0..n).map(|i| i.to_string()).collect(),
    }
}

/// The index of axis `name` (a name of [`axis_names`] or a decimal index).
pub fn axis_index(name: &str, n: usize, from_contacts: bool) -> Option<usize> {
    if let Ok(i) = name.parse::<usize>() {
        return (i < n).then_some(i);
    }
    axis_names(n, from_contacts)
        .iter()
        .position(|s| s.eq_ignore_ascii_case(name))
}

/// An SVG picture of a 2-D slice: the polygon, its vertices and each edge
/// labelled with the contact (and bound) that carries it.
pub fn slice_svg(s: &SliceOut, names: [&str; 2]) -> String {
    let (w, h, pad) = (480.0, 480.0, 60.0);
    let (lo, hi) = bounds(s.vertices.iter().map(|v| [v[0], v[1]]).chain([[0.0, 0.0]]));
    let f = Frame::fit_in(lo, hi, w, h, pad);
    let mut out = Canvas::new(w, h);
    let (ox, oy) = f.at([0.0, 0.0]);
    let _ = writeln!(
        out,
        "<line x1=\"{}\" y1=\"{oy:.2}\" x2=\"{}\" y2=\"{oy:.2}\" stroke=\"#bbb\"/>\n<line x1=\"{ox:.2}\" y1=\"{}\" x2=\"{ox:.2}\" y2=\"{}\" stroke=\"#bbb\"/>",
        pad / 2.0,
        w - pad / 2.0,
        pad / 2.0,
        h - pad / 2.0
    );
    let _ = writeln!(
        out,
        "<polygon points=\"{}\" fill=\"#cfe3ff\" stroke=\"#1f5fbf\" stroke-width=\"2\"/>",
        f.points(s.vertices.iter().map(|v| [v[0], v[1]]))
    );
    for e in &s.edges {
        let (p, q) = (&s.vertices[e.from], &s.vertices[e.to]);
        let (mx, my) = f.at([0.5 * (p[0] + q[0]), 0.5 * (p[1] + q[1])]);
        let label = match (e.contact, e.kind) {
            (Some(c), Some(Bound::LiftOff)) => format!("c{c} lift-off"),
            (Some(c), Some(Bound::ForceLimit)) => format!("c{c} limit"),
            _ => "?".to_string(),
        };
        let _ = writeln!(
            out,
            "<text x=\"{mx:.2}\" y=\"{my:.2}\" font-size=\"12\" font-family=\"sans-serif\" fill=\"#a02020\">{label}</text>"
        );
    }
    let _ = writeln!(
        out,
        "<text x=\"{:.2}\" y=\"{:.2}\" font-size=\"14\" font-family=\"sans-serif\">{}</text>\n<text x=\"{:.2}\" y=\"{:.2}\" font-size=\"14\" font-family=\"sans-serif\">{}</text>",
        w - pad,
        oy - 6.0,
        escape(names[0]),
        ox + 6.0,
        pad / 2.0 + 12.0,
        escape(names[1])
    );
    let _ = writeln!(
        out,
        "<text x=\"10\" y=\"20\" font-size=\"13\" font-family=\"sans-serif\">allowable loads ({}, {}) slice, area {:.6}</text>",
        escape(names[0]),
        escape(names[1]),
        s.area.unwrap_or(f64::NAN)
    );
    out.finish()
}
