//! Plain-text SVG drawings: the part with its regions and the start grasp,
//! and the hk-space with its FC cells (the paper's figure).

use super::{Boxes, HkSpace};
use crate::geom::bounds;
use crate::io::svg::{Canvas, Frame};
use crate::part::curve::Boundary;
use std::f64::consts::TAU;
use std::fmt::Write;

const COLORS: [&str; 4] = ["#d62728", "#1f77b4", "#2ca02c", "#9467bd"];
const NAMES: [&str; 4] = ["h", "k", "i", "j"];

/// The part, its four regions (thick arcs), the start grasp (dots with inward
/// normal arrows) and p_hk.
pub fn part_svg(
    bd: &Boundary,
    boxes: Option<&Boxes>,
    start: Option<[f64; 4]>,
    p_hk: Option<[f64; 2]>,
) -> String {
    let n = 720;
    let pts: Vec<[f64; 2]> = (0..=n)
        .map(|m| bd.point(TAU * m as f64 / n as f64))
        .collect();
    let (lo, hi) = bounds(pts.iter().copied());
    let span = (hi[0] - lo[0]).max(hi[1] - lo[1]);
    let (f, w, h) = Frame::fit(lo, hi, 0.15, 600.0);
    let map = |p: [f64; 2]| f.at(p);
    let mut s = Canvas::new(w, h);
    let _ = writeln!(
        s,
        r##"<polygon points="{}" fill="#eeeeee" stroke="black" stroke-width="1.5"/>"##,
        f.points(pts.iter().copied())
    );
    if let Some(bx) = boxes {
        for (r, color) in bx.iter().zip(COLORS) {
            let m = 200;
            let arc = (0..=m).map(|t| bd.point(r[0] + (r[1] - r[0]) * t as f64 / m as f64));
            let _ = writeln!(
                s,
                r#"<polyline points="{}" fill="none" stroke="{color}" stroke-width="7" stroke-opacity="0.75"/>"#,
                f.points(arc)
            );
        }
    }
    if let Some(u) = start {
        let len = 0.12 * span;
        for ((x, color), name) in u.iter().zip(COLORS).zip(NAMES) {
            let p = bd.point(*x);
            let nn = bd.normal(*x);
            let (a, b) = map(p);
            let (c, d) = map([p[0] + len * nn[0], p[1] + len * nn[1]]);
            let _ = writeln!(
                s,
                r#"<line x1="{a:.2}" y1="{b:.2}" x2="{c:.2}" y2="{d:.2}" stroke="{color}" stroke-width="2"/><circle cx="{a:.2}" cy="{b:.2}" r="4" fill="{color}"/>"#
            );
            let (e, f) = map([p[0] - 0.06 * span * nn[0], p[1] - 0.06 * span * nn[1]]);
            let _ = writeln!(
                s,
                r#"<text x="{e:.1}" y="{f:.1}" font-family="sans-serif" font-size="16" fill="{color}" text-anchor="middle">{name}</text>"#
            );
        }
    }
    if let Some(p) = p_hk {
        let (a, b) = map(p);
        if a.is_finite() && b.is_finite() && a.abs() < 1e5 && b.abs() < 1e5 {
            let _ = writeln!(
                s,
                r#"<circle cx="{a:.2}" cy="{b:.2}" r="3" fill="black"/><text x="{:.1}" y="{:.1}" font-family="sans-serif" font-size="13">p_hk</text>"#,
                a + 5.0,
                b - 5.0
            );
        }
    }
    s.finish()
}

/// The hk-space [0, 2π)²: the grid at the breakpoints, FC cells shaded, the
/// start (u_h0, u_k0) and the (h, k) box of the regions.
pub fn hk_svg(hk: &HkSpace, start: Option<[f64; 2]>, boxes: Option<&Boxes>) -> String {
    let size = 560.0;
    let m = 50.0;
    let f = Frame::axes([0.0, TAU], [0.0, TAU], m, m + size, m + size, m);
    let x = |u: f64| f.x(u.rem_euclid(TAU));
    let y = |u: f64| f.y(u.rem_euclid(TAU));
    let mut s = Canvas::new(size + 2.0 * m, size + 2.0 * m);
    // Cells (may wrap past 2π: draw each cell as up to four pieces).
    for c in hk.fc_cells() {
        for (h0, h1) in pieces(c.h) {
            for (k0, k1) in pieces(c.k) {
                let _ = writeln!(
                    s,
                    r##"<rect x="{:.2}" y="{:.2}" width="{:.2}" height="{:.2}" fill="#9ecae1" stroke="none"/>"##,
                    f.x(h0),
                    f.y(k1),
                    f.len(h1 - h0),
                    f.len(k1 - k0)
                );
            }
        }
    }
    for b in &hk.breaks {
        let _ = writeln!(
            s,
            r##"<line x1="{0:.2}" y1="{1:.2}" x2="{0:.2}" y2="{2:.2}" stroke="#555" stroke-dasharray="4 3"/><line x1="{1:.2}" y1="{3:.2}" x2="{4:.2}" y2="{3:.2}" stroke="#555" stroke-dasharray="4 3"/>"##,
            x(*b),
            m,
            m + size,
            y(*b),
            m + size
        );
        let _ = writeln!(
            s,
            r#"<text x="{:.1}" y="{:.1}" font-family="sans-serif" font-size="11" text-anchor="middle">{b:.3}</text>"#,
            x(*b),
            m + size + 16.0
        );
        let _ = writeln!(
            s,
            r#"<text x="{:.1}" y="{:.1}" font-family="sans-serif" font-size="11" text-anchor="end">{b:.3}</text>"#,
            m - 4.0,
            y(*b) + 4.0
        );
    }
    let _ = writeln!(
        s,
        r#"<rect x="{m}" y="{m}" width="{size}" height="{size}" fill="none" stroke="black"/>"#
    );
    let _ = writeln!(
        s,
        r#"<text x="{:.1}" y="{:.1}" font-family="sans-serif" font-size="14" text-anchor="middle">u_h</text><text x="{:.1}" y="{:.1}" font-family="sans-serif" font-size="14">u_k</text>"#,
        m + size / 2.0,
        m + size + 36.0,
        8.0,
        m + size / 2.0
    );
    if let Some(bx) = boxes {
        for (h0, h1) in pieces([bx[0][0], bx[0][1]]) {
            for (k0, k1) in pieces([bx[1][0], bx[1][1]]) {
                let _ = writeln!(
                    s,
                    r##"<rect x="{:.2}" y="{:.2}" width="{:.2}" height="{:.2}" fill="none" stroke="#d62728" stroke-width="2"/>"##,
                    f.x(h0),
                    f.y(k1),
                    f.len(h1 - h0),
                    f.len(k1 - k0)
                );
            }
        }
    }
    if let Some([h, k]) = start {
        let _ = writeln!(
            s,
            r##"<circle cx="{:.2}" cy="{:.2}" r="4" fill="#d62728"/>"##,
            x(h),
            y(k)
        );
    }
    s.finish()
}

/// Splits an interval into pieces inside [0, 2π).
fn pieces(r: [f64; 2]) -> Vec<(f64, f64)> {
    let w = (r[1] - r[0]).clamp(0.0, TAU);
    let a = r[0].rem_euclid(TAU);
    if a + w <= TAU {
        vec![(a, a + w)]
    } else {
        vec![(a, TAU), (0.0, a + w - TAU)]
    }
}
