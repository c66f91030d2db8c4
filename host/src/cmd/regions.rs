//! `fixel regions`: independent contact regions for four frictionless
//! contacts (Cornellà & Suárez), on a smooth closed curve or a polygon.

use crate::cmd::{check_outputs, emit, write_output};
use crate::error::{CliError, input_err};
use crate::geom::Polygon;
use crate::geom::bounds;
use crate::io::load;
use crate::io::svg::{Canvas, Frame};
use crate::part::{PartFile, Shape};
use crate::regions::report::{Options, Report, curve_report, polygon_report};
use crate::regions::svg;
use std::fmt::Write as _;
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

fn parse_list(s: &str, n: usize, what: &str) -> Result<Vec<f64>, CliError> {
    let v: Result<Vec<f64>, _> = s.split(',').map(|x| x.trim().parse::<f64>()).collect();
    match v {
        Ok(v) if v.len() == n && v.iter().all(|x| x.is_finite()) => Ok(v),
        _ => Err(input_err(format!(
            "--{what}: expected {n} comma-separated numbers, got `{s}`"
        ))),
    }
}

/// The library's options for these arguments; `edges` is the polygon's edge
/// count (for the range check of `--edges`), `None` for curves.
fn options(args: &Args, edges: Option<usize>) -> Result<Options, CliError> {
    // An option that does not apply to this kind of part is refused, not
    // ignored: the user asked for something they would not get.
    match (&args.start, &args.edges, edges) {
        (Some(_), _, Some(_)) => {
            return Err(input_err(
                "--start: a start (u_h0, u_k0) is for curved parts; this part is a polygon (use --edges)",
            ));
        }
        (_, Some(_), None) => {
            return Err(input_err(
                "--edges: edge indices are for polygons; this part is a curve (use --start)",
            ));
        }
        _ => {}
    }
    let start = match (&args.start, edges) {
        (Some(s), None) => {
            let v = parse_list(s, 2, "start")?;
            Some((v[0], v[1]))
        }
        _ => None,
    };
    let edges = match (&args.edges, edges) {
        (Some(s), Some(n)) => {
            let v = parse_list(s, 4, "edges")?;
            let mut e = [0usize; 4];
            for (o, x) in e.iter_mut().zip(v.iter()) {
                // The range is the library's check (RegionsError::EdgeIndex).
                if x.fract() != 0.0 || *x < 0.0 || *x > usize::MAX as f64 {
                    return Err(input_err(format!(
                        "--edges: {x} is not an edge index in 0..{n}"
                    )));
                }
                *o = *x as usize;
            }
            Some(e)
        }
        _ => None,
    };
    Ok(Options {
        start,
        half_width: args.half_width,
        maximize: args.maximize,
        budget: args.budget,
        edges,
    })
}

/// Runs `fixel regions`.
pub fn run(args: &Args) -> Result<(), CliError> {
    check_outputs(&[
        ("--svg", args.svg.as_deref()),
        ("--hk-svg", args.hk_svg.as_deref()),
    ])?;
    let name = args.part.display().to_string();
    let pf: PartFile = load(&args.part)?;
    let shape = pf.shape().map_err(|e| CliError::from(e).at(&name))?;
    let report = match &shape {
        Shape::Curve(bd) => {
            let kind = pf.curve.as_ref().map_or("curve", |c| c.kind());
            let opts = options(args, None).map_err(|e| e.at(&name))?;
            let (r, hk, boxes) =
                curve_report(bd, kind, &opts).map_err(|e| CliError::from(e).at(&name))?;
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
            let n = poly.edges().len();
            let opts = options(args, Some(n)).map_err(|e| e.at(&name))?;
            let r = polygon_report(poly, &opts).map_err(|e| CliError::from(e).at(&name))?;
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
    let (lo, hi) = bounds(all.iter().copied());
    let (f, w, h) = Frame::fit(lo, hi, 0.1, 600.0);
    let map = |q: [f64; 2]| f.at(q);
    let mut s = Canvas::new(w, h);
    let _ = write!(
        s,
        r##"<polygon points="{}" fill="#eeeeee" stroke="black"/>"##,
        f.points(p.outer.iter().copied())
    );
    for h in &p.holes {
        let _ = write!(
            s,
            r#"<polygon points="{}" fill="white" stroke="black"/>"#,
            f.points(h.iter().copied())
        );
    }
    if let Some(pts) = &r.points {
        for (seg, color) in pts
            .to_array()
            .iter()
            .zip(["#d62728", "#1f77b4", "#2ca02c", "#9467bd"])
        {
            let (a, b) = map(seg[0]);
            let (c, d) = map(seg[1]);
            let _ = write!(
                s,
                r#"<line x1="{a:.2}" y1="{b:.2}" x2="{c:.2}" y2="{d:.2}" stroke="{color}" stroke-width="7" stroke-opacity="0.75"/>"#
            );
        }
    }
    s.finish()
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
    for (n, (iv, len)) in ["h", "k", "i", "j"]
        .iter()
        .zip(r.regions.to_array().iter().zip(r.arc_lengths.to_array()))
    {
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
