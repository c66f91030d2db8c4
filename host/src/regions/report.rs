//! Independent regions as a library call: [`curve_report`] for a smooth
//! closed curve, [`polygon_report`] for a polygon, both with [`Options`] in
//! and a typed [`Report`] (the fields `fixel regions --json` prints) out.

use crate::geom::Polygon;
use crate::part::curve::Boundary;
use crate::regions::{self, Boxes, polygon};
use serde::Serialize;

/// What [`curve_report`] and [`polygon_report`] compute.
#[derive(Debug, Clone, PartialEq)]
pub struct Options {
    /// Curves: the start (u_h0, u_k0), inside an FC cell (default: the
    /// centre of the FC cell whose construction gives the widest intervals).
    pub start: Option<(f64, f64)>,
    /// Curves: the half-width of the paper's boxes around the start (default 0.2).
    pub half_width: Option<f64>,
    /// Curves: the largest certified regions instead of fixed half-width boxes.
    pub maximize: bool,
    /// Curves: branch-and-bound budget, boxes per certified condition.
    pub budget: usize,
    /// Polygons: the four edges (indices into the outline, then the holes); default the best four.
    pub edges: Option<[usize; 4]>,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            start: None,
            half_width: None,
            maximize: false,
            budget: 20_000,
            edges: None,
        }
    }
}

/// Why no independent regions could be computed.
#[derive(Debug, Clone, PartialEq)]
pub enum RegionsError {
    /// No FC cell of the curve has a form-closed construction (bad input: a circle, say).
    NoStartCell,
    /// The construction at the start grasp failed (bad input: the message says why).
    Start(String),
    /// The half-width is not a positive number (bad input).
    HalfWidth(f64),
    /// Not even the smallest box around the start grasp could be certified.
    NothingCertified,
    /// An edge index is out of range (bad input).
    EdgeIndex {
        /// The index given.
        index: usize,
        /// How many edges the polygon has.
        count: usize,
    },
    /// The four given edges admit no form-closed grasp (bad input).
    EdgesNotClosed([usize; 4]),
    /// No four edges of the polygon admit a form-closed grasp.
    NoFourEdges,
}

impl std::fmt::Display for RegionsError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        use RegionsError as E;
        match self {
            E::NoStartCell => f.write_str("the curve has no FC cell with a form-closed construction (a circle has none: every point is antipodal)"),
            E::Start(m) => f.write_str(m),
            E::HalfWidth(w) => write!(f, "--half-width: must be > 0, got {w}"),
            E::NothingCertified => f.write_str("no box around the start grasp could be certified"),
            E::EdgeIndex { index, count } => {
                write!(f, "--edges: {index} is not an edge index in 0..{count}")
            }
            E::EdgesNotClosed([a, b, c, d]) => write!(
                f,
                "--edges {a},{b},{c},{d}: no form-closed grasp on these four edges"
            ),
            E::NoFourEdges => f.write_str("no four edges of the polygon admit a form-closed grasp"),
        }
    }
}

impl std::error::Error for RegionsError {}

/// Start grasp parameters.
#[derive(Serialize, Debug, Clone, PartialEq)]
pub struct Start {
    /// u_h0.
    pub h: f64,
    /// u_k0.
    pub k: f64,
    /// u_i0.
    pub i: f64,
    /// u_j0.
    pub j: f64,
}

/// Limit points.
#[derive(Serialize, Debug, Clone, PartialEq)]
pub struct LimitsOut {
    /// u_l (opposite point of h).
    pub lower: f64,
    /// u_u (opposite point of k).
    pub upper: f64,
}

/// Four values keyed h, k, i, j.
#[derive(Serialize, Debug, Clone, PartialEq)]
pub struct Four<T> {
    /// Contact h.
    pub h: T,
    /// Contact k.
    pub k: T,
    /// Contact i.
    pub i: T,
    /// Contact j.
    pub j: T,
}

impl<T: Clone> Four<T> {
    /// The values of h, k, i, j in that order.
    pub fn of(a: [T; 4]) -> Self {
        let [h, k, i, j] = a;
        Four { h, k, i, j }
    }

    /// h, k, i, j as an array, in that order ([`Four::of`]'s inverse).
    pub fn to_array(&self) -> [T; 4] {
        [
            self.h.clone(),
            self.k.clone(),
            self.i.clone(),
            self.j.clone(),
        ]
    }
}

/// The certificate in the report.
#[derive(Serialize, Debug, Clone, PartialEq)]
pub struct CertOut {
    /// Boxes examined.
    pub boxes: usize,
    /// What could not be proved ("" when certified).
    pub reason: String,
    /// A point (h, k, i, j) where a sufficient condition fails.
    pub counterexample: Option<[f64; 4]>,
}

/// The JSON report (field names are the CLI contract).
#[derive(Serialize, Debug, Clone, PartialEq)]
pub struct Report {
    /// "curve" or "polygon".
    pub kind: &'static str,
    /// Curve form or "polygon".
    pub shape: String,
    /// The boundary is convex.
    pub convex: bool,
    /// Antipodal parameters.
    pub antipodal: Vec<f64>,
    /// FC cells [[h_lo, h_hi], [k_lo, k_hi]] of the hk-space.
    pub fc_cells: Vec<[[f64; 2]; 2]>,
    /// Start grasp (u_h0, u_k0, u_i0, u_j0).
    pub start: Option<Start>,
    /// The start grasp is form closed (core test and LP).
    pub start_form_closed: bool,
    /// Core-test margin min(|Γ_i|, |Γ_j|) of the start grasp.
    pub start_margin: f64,
    /// Limit points u_l, u_u.
    pub limits: Option<LimitsOut>,
    /// Critical points on (u_l, u_u).
    pub critical: Vec<f64>,
    /// Intersection of the lines of action of f_h and f_k at the start.
    pub p_hk: Option<[f64; 2]>,
    /// "half_width", "maximize" or "lp" (polygons).
    pub method: &'static str,
    /// The half-width used (the common half-width δ* when maximizing).
    pub half_width: Option<f64>,
    /// The four regions [lo, hi] (curve parameters; arc length along the edge for polygons).
    pub regions: Four<[f64; 2]>,
    /// Arc lengths of the regions.
    pub arc_lengths: Four<f64>,
    /// Form closure proved over the whole product of the regions.
    pub certified: bool,
    /// Details of the proof.
    pub certificate: CertOut,
    /// The paper's grid check of the step-5 surfaces (not a proof); null when not run.
    pub paper_check: Option<bool>,
    /// h and k were swapped to get 0 < θ_k − θ_h < π.
    pub swapped: bool,
    /// Polygons: the four edges (h, k, i, j).
    pub edges: Option<[usize; 4]>,
    /// Polygons: end points of the regions.
    pub points: Option<Four<[[f64; 2]; 2]>>,
}

/// The start (h, k) when none is given: among the FC cells with
/// 0 < θ_k − θ_h < π (the 24 widest), the centre whose construction gives
/// the widest mid-point intervals (and cell).
fn auto_start(bd: &Boundary, hk: &regions::HkSpace) -> Result<(f64, f64), RegionsError> {
    let mut cands: Vec<&regions::Cell> = hk
        .fc_cells()
        .filter(|c| {
            let (a, b) = (
                bd.normal(0.5 * (c.h[0] + c.h[1])),
                bd.normal(0.5 * (c.k[0] + c.k[1])),
            );
            a[0] * b[1] - a[1] * b[0] > 0.0
        })
        .collect();
    let side = |c: &regions::Cell| (c.h[1] - c.h[0]).min(c.k[1] - c.k[0]);
    cands.sort_by(|a, b| side(b).total_cmp(&side(a)));
    cands.truncate(24);
    let mut best: Option<((f64, f64), f64)> = None;
    for c in cands {
        let (h, k) = (0.5 * (c.h[0] + c.h[1]), 0.5 * (c.k[0] + c.k[1]));
        let Ok(con) = regions::construct(bd, h, k) else {
            continue;
        };
        if !con.fc {
            continue;
        }
        let mut seq = vec![con.lower];
        seq.extend(con.critical.iter().copied());
        seq.push(con.upper);
        let gap = seq
            .windows(2)
            .map(|w| (w[1] - w[0]).abs())
            .filter(|g| *g > 0.0)
            .fold(f64::INFINITY, f64::min)
            .min(2.0 * (con.start[2] - con.lower).abs());
        let score = side(c).min(gap);
        if best.is_none_or(|b| score > b.1) {
            best = Some(((h, k), score));
        }
    }
    best.map(|b| b.0).ok_or(RegionsError::NoStartCell)
}

/// The independent regions of a curved part (Cornellà–Suárez), with the
/// hk-space and the boxes they came from (for pictures). `shape` names the
/// curve form in the report.
pub fn curve_report(
    bd: &Boundary,
    shape: &str,
    opts: &Options,
) -> Result<(Report, regions::HkSpace, Option<Boxes>), RegionsError> {
    let hk = regions::hk_cells(bd);
    let fc_cells: Vec<[[f64; 2]; 2]> = hk.fc_cells().map(|c| [c.h, c.k]).collect();
    let start = match opts.start {
        Some(s) => s,
        None => auto_start(bd, &hk)?,
    };
    let c = regions::construct(bd, start.0, start.1).map_err(RegionsError::Start)?;
    let w = opts.half_width.unwrap_or(0.2);
    if !(w.is_finite() && w > 0.0) {
        return Err(RegionsError::HalfWidth(w));
    }
    let (method, half, boxes, cert, paper) = if opts.maximize {
        let m = regions::maximize(bd, &c, Some(w), opts.budget)
            .ok_or(RegionsError::NothingCertified)?;
        let paper = regions::paper_check(bd, &c, &m.boxes, 9);
        (
            "maximize",
            m.common_half_width,
            m.boxes,
            m.certificate,
            Some(paper),
        )
    } else {
        let b = regions::fixed_boxes(&c, w);
        let cert = regions::certify(bd, &b, opts.budget);
        let paper = regions::paper_check(bd, &c, &b, 9);
        ("half_width", w, b, cert, Some(paper))
    };
    let arcs = regions::arc_lengths(bd, &boxes);
    let r = Report {
        kind: "curve",
        shape: shape.to_string(),
        convex: hk.convex,
        antipodal: hk.antipodal.clone(),
        fc_cells,
        start: Some(Start {
            h: c.start[0],
            k: c.start[1],
            i: c.start[2],
            j: c.start[3],
        }),
        start_form_closed: c.fc,
        start_margin: c.margin,
        limits: Some(LimitsOut {
            lower: c.lower,
            upper: c.upper,
        }),
        critical: c.critical.clone(),
        p_hk: Some(c.p_hk),
        method,
        half_width: Some(half),
        regions: Four::of(boxes),
        arc_lengths: Four::of(arcs),
        certified: cert.certified,
        certificate: CertOut {
            boxes: cert.boxes,
            reason: cert.reason,
            counterexample: cert.counterexample,
        },
        paper_check: paper,
        swapped: c.swapped,
        edges: None,
        points: None,
    };
    Ok((r, hk, Some(boxes)))
}

/// The independent regions of a polygonal part on four of its edges (the
/// torque-box LP): the edges given in [`Options::edges`], or the best four.
pub fn polygon_report(poly: &Polygon, opts: &Options) -> Result<Report, RegionsError> {
    let n = poly.edges().len();
    let r = match opts.edges {
        Some(e) => {
            if let Some(&index) = e.iter().find(|&&x| x >= n) {
                return Err(RegionsError::EdgeIndex { index, count: n });
            }
            polygon::edge_regions(poly, e).ok_or(RegionsError::EdgesNotClosed(e))?
        }
        None => polygon::best_edges(poly, 40).ok_or(RegionsError::NoFourEdges)?,
    };
    let widths = r.s.map(|x| x[1] - x[0]);
    let mid = r.s.map(|x| 0.5 * (x[0] + x[1]));
    let all = poly.edges();
    let cs: [fixel_core::Contact2<f64>; 4] = std::array::from_fn(|k| {
        let e = &all[r.edges[k]];
        let t = [(e.b[0] - e.a[0]) / e.len, (e.b[1] - e.a[1]) / e.len];
        fixel_core::Contact2 {
            p: [e.a[0] + mid[k] * t[0], e.a[1] + mid[k] * t[1]],
            n: e.n,
        }
    });
    let margin = fixel_core::planar4::planar4(&cs).map_or(0.0, |x| x.margin);
    let convex = poly.holes.is_empty() && {
        let p = poly.normalized().outer;
        let n = p.len();
        (0..n).all(|i| {
            let (a, b, c) = (p[i], p[(i + 1) % n], p[(i + 2) % n]);
            (b[0] - a[0]) * (c[1] - b[1]) - (b[1] - a[1]) * (c[0] - b[0]) >= 0.0
        })
    };
    Ok(Report {
        kind: "polygon",
        shape: "polygon".into(),
        convex,
        antipodal: Vec::new(),
        fc_cells: Vec::new(),
        start: Some(Start {
            h: mid[0],
            k: mid[1],
            i: mid[2],
            j: mid[3],
        }),
        start_form_closed: margin > 0.0,
        start_margin: margin,
        limits: None,
        critical: Vec::new(),
        p_hk: None,
        method: "lp",
        half_width: Some(0.5 * r.min_width),
        regions: Four::of(r.s),
        arc_lengths: Four::of(widths),
        certified: true,
        certificate: CertOut {
            boxes: 16,
            reason: String::new(),
            counterexample: None,
        },
        paper_check: None,
        swapped: false,
        edges: Some(r.edges),
        points: Some(Four::of(r.points)),
    })
}
