//! `fixel vgrip`: every v-grip of a polygonal part, ranked by orientation sensitivity.

use crate::cmd::{check_outputs, emit, write_output};
use crate::error::{CliError, input_err};
use crate::geom::P2;
use crate::geom::Polygon;
use crate::geom::bounds;
use crate::io::part_file::{load_polygon, valid_radius};
use crate::io::svg::{Canvas, Frame};
use crate::vgrip::report::{Report, analyse, kind_name};
use crate::vgrip::{Concave, Grip, Method};
use std::fmt::Write as _;
use std::path::PathBuf;

/// Arguments of `fixel vgrip`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The part file: JSON or TOML (`outer`, `holes`, with arcs as bulges
    /// or circles), or a DXF drawing (closed LWPOLYLINEs or POLYLINEs,
    /// LINE/ARC chains, CIRCLEs). Arcs are smooth boundary: jaws seat only at
    /// true corners.
    pub part: PathBuf,
    /// DXF input: the layer that holds the part (default: every layer but
    /// annotation layers and centre, hidden or dashed lines).
    #[arg(long, value_name = "NAME")]
    pub layer: Option<String>,
    /// Jaw radius r (default 0, or the part file's `jaw_radius`).
    #[arg(long, allow_negative_numbers = true)]
    pub jaw_radius: Option<f64>,
    /// Enumeration: `auto` (default), `brute` (all pairs) or `wedge` (kd-tree wedge queries).
    #[arg(long, default_value = "auto")]
    pub method: String,
    /// Print one JSON object instead of a report.
    #[arg(long)]
    pub json: bool,
    /// Write an SVG drawing of the part, the jaws of the best grips and their jaw lines.
    #[arg(long, value_name = "FILE")]
    pub svg: Option<PathBuf>,
    /// Number of grips drawn in the SVG.
    #[arg(long, default_value_t = 5)]
    pub svg_grips: usize,
}

/// Runs `fixel vgrip`.
pub fn run(args: &Args) -> Result<(), CliError> {
    check_outputs(&[("--svg", args.svg.as_deref())])?;
    let (poly, file_r) = load_polygon(&args.part, args.layer.as_deref())?;
    if let Some(x) = args.jaw_radius.filter(|x| !valid_radius(*x)) {
        return Err(input_err(format!(
            "--jaw-radius: must be a finite number >= 0, got {x}"
        )));
    }
    let r = args.jaw_radius.or(file_r).unwrap_or(0.0);
    let method = match args.method.as_str() {
        "auto" => Method::Auto,
        "brute" => Method::Brute,
        "wedge" => Method::Wedge,
        m => {
            return Err(input_err(format!(
                "--method: `{m}` is not one of auto, brute, wedge"
            )));
        }
    };
    let (report, cv, grips) = analyse(&poly, r, method);
    if let Some(path) = &args.svg {
        write_output(path, &svg(&poly, &cv, &grips, args.svg_grips))?;
    }
    emit(args.json, &report, || {
        human(&report, &args.part.display().to_string())
    })
}

/// The short human-readable report (the best 20 grips).
pub fn human(report: &Report, name: &str) -> String {
    let r = report.jaw_radius;
    let mut s = format!(
        "{name}: {} concave vertices ({} can seat a jaw of radius {r}), {} v-grips\n",
        report.concave_vertices.len(),
        report.jaw_clear.iter().filter(|c| **c).count(),
        report.grips.len()
    );
    if let Some(m) = &report.message {
        s += &format!("{m}\n");
    }
    for (i, g) in report.grips.iter().enumerate().take(20) {
        s += &format!(
            "{:>3}. {:<11} a=({:.4}, {:.4}) b=({:.4}, {:.4})  R_z={:.5} rad/unit (closed form {:.5}), d·R_z={:.4}\n",
            i + 1,
            g.kind,
            g.a[0],
            g.a[1],
            g.b[0],
            g.b[1],
            g.quality,
            g.quality_closed_form,
            g.quality_scaled
        );
    }
    if report.grips.len() > 20 {
        s += &format!("... {} more (use --json)\n", report.grips.len() - 20);
    }
    s
}

/// An SVG of the part, the concave vertices, and the jaws of the best grips.
pub fn svg(poly: &Polygon, cv: &[Concave], grips: &[Grip], n: usize) -> String {
    let mut pts: Vec<P2> = poly.outer.clone();
    pts.extend(cv.iter().map(|c| c.notch.centre));
    let (lo, hi) = bounds(pts.iter().copied());
    let (b, w, h) = Frame::fit(lo, hi, 0.05, 800.0);
    let mut s = Canvas::new(w, h);
    let _ = write!(s, "{}", b.polygon_with_holes(poly, "#dde6f0", "#234"));
    for c in cv {
        let _ = write!(
            s,
            "<circle cx='{:.4}' cy='{:.4}' r='{:.4}' fill='{}'/>",
            b.x(c.notch.vertex[0]),
            b.y(c.notch.vertex[1]),
            3.0,
            if c.clear { "#c60" } else { "#999" }
        );
    }
    let colours = ["#0a0", "#06c", "#a0a", "#c00", "#088"];
    for (k, g) in grips.iter().take(n).enumerate() {
        let col = colours[k % colours.len()];
        let (a, bb) = (&cv[g.a].notch, &cv[g.b].notch);
        let _ = write!(
            s,
            "<line x1='{:.4}' y1='{:.4}' x2='{:.4}' y2='{:.4}' stroke='{col}' stroke-dasharray='{:.3}' stroke-width='{:.3}'/>",
            b.x(a.centre[0]),
            b.y(a.centre[1]),
            b.x(bb.centre[0]),
            b.y(bb.centre[1]),
            4.0,
            1.5
        );
        for j in [a, bb] {
            let rr = if j.radius > 0.0 { b.len(j.radius) } else { 5.0 };
            let _ = write!(
                s,
                "<circle cx='{:.4}' cy='{:.4}' r='{:.4}' fill='none' stroke='{col}' stroke-width='{:.3}'/>",
                b.x(j.centre[0]),
                b.y(j.centre[1]),
                rr,
                2.0
            );
        }
        let _ = write!(
            s,
            "<text x='{:.4}' y='{:.4}' font-size='{:.3}' fill='{col}'>#{} {} R_z={:.3}</text>",
            b.x(a.centre[0]),
            b.y(a.centre[1]) - 6.0,
            12.0,
            k + 1,
            kind_name(g.kind),
            g.quality
        );
    }
    s.finish()
}
