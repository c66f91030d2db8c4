//! Three orthographic views of a solid with grasps on it, as one SVG: top
//! (looking down z), front (looking along +y) and side (looking along −x),
//! shaded by the angle to the viewer, far triangles drawn first.
//!
//! Each group of [`Marks`] is drawn as dots with the inward normals as
//! short strokes (the push), its contacts joined by a dashed line when
//! asked (a grasp; a jaw axis for two fingers).

use super::svg::{Canvas, Frame};
use crate::solid::{Solid, V3, dot};
use std::fmt::Write as _;

/// A view: the screen's right and up axes and the direction to the viewer.
struct View {
    name: &'static str,
    right: V3,
    up: V3,
    toward: V3,
}

const VIEWS: [View; 3] = [
    View {
        name: "top (z up toward you)",
        right: [1.0, 0.0, 0.0],
        up: [0.0, 1.0, 0.0],
        toward: [0.0, 0.0, 1.0],
    },
    View {
        name: "front (x right, z up)",
        right: [1.0, 0.0, 0.0],
        up: [0.0, 0.0, 1.0],
        toward: [0.0, -1.0, 0.0],
    },
    View {
        name: "side (y right, z up)",
        right: [0.0, 1.0, 0.0],
        up: [0.0, 0.0, 1.0],
        toward: [1.0, 0.0, 0.0],
    },
];

/// Colours of ranked grasps: the best red, then orange, blue, green.
pub const RANKED: [&str; 4] = ["#d21", "#e80", "#16c", "#2a4"];

/// Contacts drawn in one colour.
#[derive(Clone, Debug, PartialEq)]
pub struct Marks {
    /// An SVG colour.
    pub colour: String,
    /// Points and inward normals.
    pub contacts: Vec<(V3, V3)>,
    /// Join the points with a dashed line (one grasp).
    pub joined: bool,
}

impl Marks {
    /// The best grasps, in [`RANKED`] colours (the rest in the last one).
    pub fn ranked(grasps: &[Vec<(V3, V3)>]) -> Vec<Marks> {
        grasps
            .iter()
            .enumerate()
            .map(|(i, g)| Marks {
                colour: RANKED[i.min(RANKED.len() - 1)].to_string(),
                contacts: g.clone(),
                joined: true,
            })
            .collect()
    }
}
const PANEL: f64 = 420.0;

/// The SVG of `solid` and the `marks` (drawn last first: the first on top).
pub fn three_views(solid: &Solid, marks: &[Marks]) -> String {
    let (verts, tris) = solid.mesh();
    let verts: Vec<V3> = verts.collect();
    let mut c = Canvas::new(3.0 * PANEL, PANEL + 24.0);
    let at = |v: &View, p: V3| [dot(p, v.right), dot(p, v.up)];
    let boxes: Vec<([f64; 2], [f64; 2])> = VIEWS
        .iter()
        .map(|v| {
            let mut lo = [f64::INFINITY; 2];
            let mut hi = [f64::NEG_INFINITY; 2];
            for p in &verts {
                let q = at(v, *p);
                lo = [lo[0].min(q[0]), lo[1].min(q[1])];
                hi = [hi[0].max(q[0]), hi[1].max(q[1])];
            }
            (lo, hi)
        })
        .collect();
    // one scale for the three views: every view's box grown to the largest span
    let span = boxes
        .iter()
        .map(|(lo, hi)| (hi[0] - lo[0]).max(hi[1] - lo[1]))
        .fold(0.0, f64::max);
    for (k, (v, (lo, hi))) in VIEWS.iter().zip(&boxes).enumerate() {
        let mid = [(lo[0] + hi[0]) / 2.0, (lo[1] + hi[1]) / 2.0];
        let lo = [mid[0] - span / 2.0, mid[1] - span / 2.0];
        let hi = [mid[0] + span / 2.0, mid[1] + span / 2.0];
        let left = k as f64 * PANEL;
        let f = Frame::fit_in(lo, hi, PANEL, PANEL, 40.0);
        let px = |p: V3| {
            let q = at(v, p);
            (left + f.x(q[0]), 24.0 + f.y(q[1]))
        };
        let _ = write!(
            c,
            "<text x='{:.1}' y='16' font-family='sans-serif' font-size='13'>{}</text>",
            left + 20.0,
            v.name
        );
        // front faces, farthest first
        let mut faces: Vec<(f64, usize)> = tris
            .iter()
            .enumerate()
            .filter(|(i, _)| dot(solid.normal(*i), v.toward) > 0.0)
            .map(|(i, t)| {
                (
                    t.iter()
                        .map(|&j| dot(verts[j as usize], v.toward))
                        .sum::<f64>(),
                    i,
                )
            })
            .collect();
        faces.sort_by(|a, b| a.0.total_cmp(&b.0));
        for (_, i) in faces {
            let shade = (90.0 + 150.0 * dot(solid.normal(i), v.toward)).round() as u8;
            let col = format!("#{shade:02x}{shade:02x}{:02x}", shade.saturating_add(12));
            let mut d = String::new();
            for (n, &j) in tris[i].iter().enumerate() {
                let (x, y) = px(verts[j as usize]);
                let _ = write!(d, "{}{x:.1},{y:.1}", if n == 0 { "M" } else { "L" });
            }
            let _ = write!(
                c,
                "<path d='{d}Z' fill='{col}' stroke='{col}' stroke-width='0.4'/>"
            );
        }
        let stroke = 0.08 * solid.diagonal;
        for m in marks.iter().rev() {
            let col = &m.colour;
            let pts: Vec<(f64, f64)> = m.contacts.iter().map(|(p, _)| px(*p)).collect();
            if m.joined {
                let line: Vec<String> = pts.iter().map(|(x, y)| format!("{x:.1},{y:.1}")).collect();
                let _ = write!(
                    c,
                    "<polygon points='{}' fill='none' stroke='{col}' stroke-width='1.5' stroke-dasharray='4 3'/>",
                    line.join(" ")
                );
            }
            for ((p, n), (x, y)) in m.contacts.iter().zip(&pts) {
                let tail = px(std::array::from_fn(|i| p[i] - stroke * n[i]));
                let _ = write!(
                    c,
                    "<line x1='{:.1}' y1='{:.1}' x2='{x:.1}' y2='{y:.1}' stroke='{col}' stroke-width='2.5'/><circle cx='{x:.1}' cy='{y:.1}' r='4' fill='{col}'/>",
                    tail.0, tail.1
                );
            }
        }
    }
    c.finish()
}
