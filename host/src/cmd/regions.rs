//! `fixel regions`: independent contact regions for four frictionless
//! contacts (Cornellà & Suárez), on a smooth closed curve or a polygon.

use crate::cmd::{emit, write_output};
use crate::error::{CliError, input_err};
use crate::input::load;
use crate::part::curve::Boundary;
use crate::part::{PartFile, Polygon, Shape};
use crate::regions::{self, Boxes, polygon, svg};
use serde::Serialize;
use std::path::PathBuf;

/// Arguments of `fixel regions`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The part file (JSON or TOML) with a `curve` (or an `outer` polygon).
    pub part: PathBuf,
    /// The start (u_h0, u_k0), inside an FC cell. Default: the centre of the largest FC cell.
    #[arg(long, value_name = "U_H0,U_K0", allow_hyphen_values = true)]
    pub start: Option<String>,
    /// The paper's construction: boxes of this half-width around the start grasp (default 0.2).
    #[arg(
        long,
        value_name = "W",
        conflicts_with = "maximize",
        allow_negative_numbers = true
    )]
    pub half_width: Option<f64>,
    /// The largest certified regions instead (never smaller than the fixed half-width boxes when those certify).
    #[arg(long)]
    pub maximize: bool,
    /// Branch-and-bound budget: boxes per certified condition.
    #[arg(long, default_value_t = 20_000)]
    pub budget: usize,
    /// Polygons: the four edges (indices into the outline, then holes); default: the best four.
    #[arg(long, value_name = "A,B,C,D")]
    pub edges: Option<String>,
    /// Print one JSON object instead of a report.
    #[arg(long)]
    pub json: bool,
    /// Draw the part with its regions and the start grasp.
    #[arg(long, value_name = "FILE")]
    pub svg: Option<PathBuf>,
    /// Draw the hk-space with its FC cells.
    #[arg(long, value_name = "FILE")]
    pub hk_svg: Option<PathBuf>,
}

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
    fn of(a: [T; 4]) -> Self {
        let [h, k, i, j] = a;
        Four { h, k, i, j }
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

fn parse_list(s: &str, n: usize, what: &str) -> Result<Vec<f64>, CliError> {
    let v: Result<Vec<f64>, _> = s.split(',').map(|x| x.trim().parse::<f64>()).collect();
    match v {
        Ok(v) if v.len() == n && v.iter().all(|x| x.is_finite()) => Ok(v),
        _ => Err(input_err(format!(
            "--{what}: expected {n} comma-separated numbers, got `{s}`"
        ))),
    }
}

/// Computes the report for a curve.
pub fn curve_report(
    bd: &Boundary,
    shape: &str,
    args: &Args,
) -> Result<(Report, regions::HkSpace, Option<Boxes>), CliError> {
    let hk = regions::hk_cells(bd);
    let fc_cells: Vec<[[f64; 2]; 2]> = hk.fc_cells().map(|c| [c.h, c.k]).collect();
    let start = match &args.start {
        Some(s) => {
            let v = parse_list(s, 2, "start")?;
            (v[0], v[1])
        }
        None => {
            // Among the FC cells with 0 < θ_k − θ_h < π, the centre whose
            // construction gives the widest mid-point intervals (and cell).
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
            best.map(|b| b.0).ok_or_else(|| {
                input_err("the curve has no FC cell with a form-closed construction (a circle has none: every point is antipodal)")
            })?
        }
    };
    let c = regions::construct(bd, start.0, start.1).map_err(input_err)?;
    let w = args.half_width.unwrap_or(0.2);
    if !(w.is_finite() && w > 0.0) {
        return Err(input_err(format!("--half-width: must be > 0, got {w}")));
    }
    let (method, half, boxes, cert, paper) = if args.maximize {
        let m = regions::maximize(bd, &c, Some(w), args.budget).ok_or_else(|| {
            CliError::Internal("no box around the start grasp could be certified".into())
        })?;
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
        let cert = regions::certify(bd, &b, args.budget);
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

/// Computes the report for a polygon (the torque-box LP).
pub fn polygon_report(poly: &Polygon, args: &Args) -> Result<Report, CliError> {
    let n = poly.edges().len();
    let r = match &args.edges {
        Some(s) => {
            let v = parse_list(s, 4, "edges")?;
            let mut e = [0usize; 4];
            for (o, x) in e.iter_mut().zip(v.iter()) {
                if x.fract() != 0.0 || *x < 0.0 || *x >= n as f64 {
                    return Err(input_err(format!(
                        "--edges: {x} is not an edge index in 0..{n}"
                    )));
                }
                *o = *x as usize;
            }
            polygon::edge_regions(poly, e).ok_or_else(|| {
                input_err(format!(
                    "--edges {s}: no form-closed grasp on these four edges"
                ))
            })?
        }
        None => polygon::best_edges(poly, 40)
            .ok_or_else(|| input_err("no four edges of the polygon admit a form-closed grasp"))?,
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

/// Runs `fixel regions`.
pub fn run(args: &Args) -> Result<(), CliError> {
    let name = args.part.display().to_string();
    let pf: PartFile = load(&args.part)?;
    let shape = pf.shape().map_err(|e| e.at(&name))?;
    let report = match &shape {
        Shape::Curve(bd) => {
            let kind = pf.curve.as_ref().map_or("curve", |c| c.kind());
            let (r, hk, boxes) = curve_report(bd, kind, args).map_err(|e| e.at(&name))?;
            let st = r.start.as_ref().map(|s| [s.h, s.k, s.i, s.j]);
            if let Some(p) = &args.svg {
                write_output(p, &svg::part_svg(bd, boxes.as_ref(), st, r.p_hk))?;
            }
            if let Some(p) = &args.hk_svg {
                write_output(
                    p,
                    &svg::hk_svg(&hk, st.map(|s| [s[0], s[1]]), boxes.as_ref()),
                )?;
            }
            r
        }
        Shape::Polygon(poly) => {
            if args.hk_svg.is_some() {
                return Err(input_err(format!(
                    "{name}: --hk-svg: the hk-space is defined for curved parts only (this part is a polygon)"
                )));
            }
            let r = polygon_report(poly, args).map_err(|e| e.at(&name))?;
            if let Some(p) = &args.svg {
                write_output(p, &polygon_svg(poly, &r))?;
            }
            r
        }
    };
    emit(args.json, &report, || human(&report, &name))
}

fn polygon_svg(poly: &Polygon, r: &Report) -> String {
    let p = poly.normalized();
    let all: Vec<[f64; 2]> = p
        .outer
        .iter()
        .chain(p.holes.iter().flatten())
        .copied()
        .collect();
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for q in &all {
        x0 = x0.min(q[0]);
        x1 = x1.max(q[0]);
        y0 = y0.min(q[1]);
        y1 = y1.max(q[1]);
    }
    let pad = 0.1 * (x1 - x0).max(y1 - y0);
    let px = 600.0 / (x1 - x0 + 2.0 * pad).max(y1 - y0 + 2.0 * pad);
    let map = |q: [f64; 2]| ((q[0] - x0 + pad) * px, (y1 + pad - q[1]) * px);
    let ring = |r: &[[f64; 2]]| {
        r.iter()
            .map(|q| {
                let (a, b) = map(*q);
                format!("{a:.2},{b:.2}")
            })
            .collect::<Vec<_>>()
            .join(" ")
    };
    let mut s = format!(
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{0:.0}" height="{1:.0}"><rect width="100%" height="100%" fill="white"/>"#,
        (x1 - x0 + 2.0 * pad) * px,
        (y1 - y0 + 2.0 * pad) * px
    );
    s += &format!(
        r##"<polygon points="{}" fill="#eeeeee" stroke="black"/>"##,
        ring(&p.outer)
    );
    for h in &p.holes {
        s += &format!(
            r#"<polygon points="{}" fill="white" stroke="black"/>"#,
            ring(h)
        );
    }
    if let Some(pts) = &r.points {
        for (seg, color) in [pts.h, pts.k, pts.i, pts.j]
            .iter()
            .zip(["#d62728", "#1f77b4", "#2ca02c", "#9467bd"])
        {
            let (a, b) = map(seg[0]);
            let (c, d) = map(seg[1]);
            s += &format!(
                r#"<line x1="{a:.2}" y1="{b:.2}" x2="{c:.2}" y2="{d:.2}" stroke="{color}" stroke-width="7" stroke-opacity="0.75"/>"#
            );
        }
    }
    s + "</svg>\n"
}

/// The short human-readable report.
pub fn human(r: &Report, name: &str) -> String {
    let mut s = format!(
        "{name}: {} ({})\n",
        r.shape,
        if r.convex {
            "convex"
        } else if r.kind == "curve" {
            "non-convex"
        } else {
            "polygon"
        }
    );
    if r.kind == "curve" {
        let a: Vec<String> = r.antipodal.iter().map(|x| format!("{x:.4}")).collect();
        s += &format!("  antipodal points: {}\n", a.join(", "));
        s += &format!("  FC cells: {}\n", r.fc_cells.len());
    }
    if let Some(st) = &r.start {
        s += &format!(
            "  start grasp: h {:.4}  k {:.4}  i {:.4}  j {:.4}  ({}; margin {:.4e})\n",
            st.h,
            st.k,
            st.i,
            st.j,
            if r.start_form_closed {
                "form closed"
            } else {
                "NOT form closed"
            },
            r.start_margin
        );
    }
    if let Some(l) = &r.limits {
        let c: Vec<String> = r.critical.iter().map(|x| format!("{x:.4}")).collect();
        s += &format!(
            "  limits u_l {:.4}, u_u {:.4}; critical points {}\n",
            l.lower,
            l.upper,
            c.join(", ")
        );
    }
    if let Some(e) = r.edges {
        s += &format!("  edges h {} k {} i {} j {}\n", e[0], e[1], e[2], e[3]);
    }
    s += &format!("  regions ({}):\n", r.method);
    for (n, (iv, len)) in ["h", "k", "i", "j"].iter().zip(
        [r.regions.h, r.regions.k, r.regions.i, r.regions.j]
            .iter()
            .zip([
                r.arc_lengths.h,
                r.arc_lengths.k,
                r.arc_lengths.i,
                r.arc_lengths.j,
            ]),
    ) {
        s += &format!(
            "    {n}: [{:.4}, {:.4}]  arc length {len:.4}\n",
            iv[0], iv[1]
        );
    }
    s += &format!(
        "  certified: {}{}\n",
        if r.certified {
            "yes (every grasp in the regions is form closed)"
        } else {
            "NO"
        },
        if r.certificate.reason.is_empty() {
            String::new()
        } else {
            format!(" ({})", r.certificate.reason)
        }
    );
    if let Some(p) = r.paper_check {
        s += &format!(
            "  paper's grid check of step 5: {}\n",
            if p { "passes" } else { "fails" }
        );
    }
    s
}
