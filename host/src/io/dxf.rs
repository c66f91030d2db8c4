//! DXF import of planar part outlines (sheet-metal parts come from CAD as DXF).
//!
//! A small reader of ASCII DXF (group-code / value line pairs) that keeps the
//! entities describing closed outlines in the XY plane (the `dxf` crate on
//! crates.io, ixmilia/dxf-rs 0.6, is sound, but pulls `image`, `moxcms` and
//! `chrono` into every build for these four entity types; binary DXF is not
//! read):
//! * `LWPOLYLINE` (closed, or open pieces chained with others; bulges become arcs),
//! * `LINE` and `ARC` (chained end to end into closed loops),
//! * `CIRCLE` (a closed loop).
//!
//! Arcs are replaced by inscribed polylines with a chord sagitta at most
//! [`ARC_SAGITTA`] × (drawing size), at least 4 segments per full circle.
//! The loop of largest area is the outer boundary; every other loop is a hole.

use crate::error::{CliError, input_err};
use crate::geom::Polygon;
use crate::geom::{P2, polygon_area};
use std::f64::consts::PI;
use std::path::Path;

/// Largest arc sagitta relative to the drawing's bounding-box diagonal.
pub const ARC_SAGITTA: f64 = 1e-3;

/// A piece of outline: a polyline (closed or open).
#[derive(Clone, Debug)]
struct Piece {
    pts: Vec<P2>,
    closed: bool,
}

fn arc_points(c: P2, r: f64, a0: f64, a1: f64, sag: f64) -> Vec<P2> {
    // a0 → a1 counter-clockwise (a1 > a0).
    let sweep = a1 - a0;
    let step = if r > sag {
        2.0 * (1.0 - sag / r).acos()
    } else {
        PI / 2.0
    };
    let n = ((sweep / step).ceil() as usize)
        .max((sweep / (PI / 2.0)).ceil() as usize)
        .max(1);
    (0..=n)
        .map(|k| {
            let t = a0 + sweep * k as f64 / n as f64;
            [c[0] + r * t.cos(), c[1] + r * t.sin()]
        })
        .collect()
}

/// Points of a bulged LWPOLYLINE segment from p to q (exclusive of q).
fn bulge_points(p: P2, q: P2, bulge: f64, sag: f64) -> Vec<P2> {
    if bulge.abs() < 1e-12 {
        return vec![p];
    }
    // Included angle θ = 4 atan(bulge); positive = counter-clockwise.
    let theta = 4.0 * bulge.atan();
    let chord = (q[0] - p[0]).hypot(q[1] - p[1]);
    let r = chord / (2.0 * (theta / 2.0).sin().abs());
    let mid = [(p[0] + q[0]) / 2.0, (p[1] + q[1]) / 2.0];
    let d = (r * r - chord * chord / 4.0).max(0.0).sqrt();
    let (ux, uy) = ((q[0] - p[0]) / chord, (q[1] - p[1]) / chord);
    // Centre to the left of p→q for a ccw arc of less than π.
    let side = if (theta > 0.0) == (theta.abs() < PI) {
        1.0
    } else {
        -1.0
    };
    let c = [mid[0] - side * d * uy, mid[1] + side * d * ux];
    let a0 = (p[1] - c[1]).atan2(p[0] - c[0]);
    let mut pts = if theta > 0.0 {
        arc_points(c, r, a0, a0 + theta, sag)
    } else {
        let mut v = arc_points(c, r, a0 + theta, a0, sag);
        v.reverse();
        v
    };
    pts.pop();
    pts
}

/// One entity of the ENTITIES section: its type and its group codes.
#[derive(Clone, Debug, Default)]
struct Entity {
    kind: String,
    codes: Vec<(i32, String)>,
}

impl Entity {
    fn f(&self, code: i32) -> Option<f64> {
        self.codes
            .iter()
            .find(|(c, _)| *c == code)
            .and_then(|(_, v)| v.trim().parse().ok())
    }
    fn num(&self, code: i32, what: &str) -> Result<f64, CliError> {
        self.f(code).ok_or_else(|| {
            input_err(format!(
                "{} entity: group code {code} ({what}) missing or not a number",
                self.kind
            ))
        })
    }
}

/// Splits the ENTITIES section of ASCII DXF text into entities.
fn entities(text: &str) -> Result<Vec<Entity>, CliError> {
    let mut lines = text.lines();
    let mut pairs = Vec::new();
    while let Some(code) = lines.next() {
        let Some(value) = lines.next() else { break };
        let code: i32 = code.trim().parse().map_err(|_| {
            input_err(format!(
                "not an ASCII DXF file (group code expected, found `{}`)",
                code.trim()
            ))
        })?;
        pairs.push((code, value.trim().to_string()));
    }
    let mut out = Vec::new();
    let mut in_entities = false;
    let mut cur: Option<Entity> = None;
    let mut i = 0;
    while i < pairs.len() {
        let (c, v) = &pairs[i];
        if *c == 0 && v == "SECTION" {
            in_entities = pairs
                .get(i + 1)
                .is_some_and(|(c2, v2)| *c2 == 2 && v2 == "ENTITIES");
            i += 1;
            continue;
        }
        if *c == 0 && (v == "ENDSEC" || v == "EOF") {
            if let Some(e) = cur.take() {
                out.push(e);
            }
            in_entities = false;
            i += 1;
            continue;
        }
        if in_entities {
            if *c == 0 {
                if let Some(e) = cur.take() {
                    out.push(e);
                }
                cur = Some(Entity {
                    kind: v.clone(),
                    codes: Vec::new(),
                });
            } else if let Some(e) = cur.as_mut() {
                e.codes.push((*c, v.clone()));
            }
        }
        i += 1;
    }
    Ok(out)
}

/// LWPOLYLINE vertices: (x, y, bulge) in order, and the closed flag.
fn lwpolyline(e: &Entity) -> (Vec<(f64, f64, f64)>, bool) {
    let mut verts: Vec<(f64, f64, f64)> = Vec::new();
    let mut closed = false;
    for (c, v) in &e.codes {
        let x: f64 = v.trim().parse().unwrap_or(0.0);
        match c {
            70 => closed = (v.trim().parse::<i64>().unwrap_or(0) & 1) == 1,
            10 => verts.push((x, 0.0, 0.0)),
            20 => {
                if let Some(last) = verts.last_mut() {
                    last.1 = x;
                }
            }
            42 => {
                if let Some(last) = verts.last_mut() {
                    last.2 = x;
                }
            }
            _ => {}
        }
    }
    (verts, closed)
}

/// Reads a DXF file into a polygon with holes.
pub fn load_polygon(path: &Path) -> Result<Polygon, CliError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| input_err(format!("{}: cannot read DXF: {e}", path.display())))?;
    polygon_from_str(&text).map_err(|e| e.at(&path.display().to_string()))
}

/// Parses ASCII DXF text into a polygon with holes.
pub fn polygon_from_str(text: &str) -> Result<Polygon, CliError> {
    let ents = entities(text)?;
    // First pass: the drawing's size, for the arc tolerance and the joins.
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    let mut grow = |p: P2| {
        for d in 0..2 {
            lo[d] = lo[d].min(p[d]);
            hi[d] = hi[d].max(p[d]);
        }
    };
    for e in &ents {
        match e.kind.as_str() {
            "LWPOLYLINE" => lwpolyline(e).0.iter().for_each(|v| grow([v.0, v.1])),
            "LINE" => {
                grow([e.num(10, "x1")?, e.num(20, "y1")?]);
                grow([e.num(11, "x2")?, e.num(21, "y2")?]);
            }
            "ARC" | "CIRCLE" => {
                let (x, y, r) = (
                    e.num(10, "centre x")?,
                    e.num(20, "centre y")?,
                    e.num(40, "radius")?,
                );
                grow([x - r, y - r]);
                grow([x + r, y + r]);
            }
            _ => {}
        }
    }
    let diag = (hi[0] - lo[0]).hypot(hi[1] - lo[1]);
    if !(diag.is_finite() && diag > 0.0) {
        return Err(input_err(
            "no LWPOLYLINE, LINE, ARC or CIRCLE entities with extent found",
        ));
    }
    let sag = ARC_SAGITTA * diag;
    let mut pieces = Vec::new();
    for e in &ents {
        match e.kind.as_str() {
            "LWPOLYLINE" => {
                let (vs, closed) = lwpolyline(e);
                let n = vs.len();
                let mut pts = Vec::new();
                for (i, v) in vs.iter().enumerate() {
                    let p = [v.0, v.1];
                    if i + 1 < n || closed {
                        let w = vs[(i + 1) % n];
                        pts.extend(bulge_points(p, [w.0, w.1], v.2, sag));
                    } else {
                        pts.push(p);
                    }
                }
                pieces.push(Piece { pts, closed });
            }
            "LINE" => pieces.push(Piece {
                pts: vec![
                    [e.num(10, "x1")?, e.num(20, "y1")?],
                    [e.num(11, "x2")?, e.num(21, "y2")?],
                ],
                closed: false,
            }),
            "ARC" => {
                let a0 = e.f(50).unwrap_or(0.0).to_radians();
                let mut a1 = e.f(51).unwrap_or(360.0).to_radians();
                while a1 <= a0 {
                    a1 += 2.0 * PI;
                }
                let c = [e.num(10, "centre x")?, e.num(20, "centre y")?];
                pieces.push(Piece {
                    pts: arc_points(c, e.num(40, "radius")?, a0, a1, sag),
                    closed: false,
                });
            }
            "CIRCLE" => {
                let c = [e.num(10, "centre x")?, e.num(20, "centre y")?];
                let mut pts = arc_points(c, e.num(40, "radius")?, 0.0, 2.0 * PI, sag);
                pts.pop();
                pieces.push(Piece { pts, closed: true });
            }
            _ => {}
        }
    }
    let loops = chain(pieces, 1e-6 * diag)?;
    let mut loops: Vec<Vec<P2>> = loops.into_iter().filter(|l| l.len() >= 3).collect();
    if loops.is_empty() {
        return Err(input_err("no closed outline found in the DXF entities"));
    }
    let outer_i = (0..loops.len())
        .max_by(|a, b| {
            polygon_area(&loops[*a])
                .abs()
                .total_cmp(&polygon_area(&loops[*b]).abs())
        })
        .unwrap_or(0);
    let outer = loops.swap_remove(outer_i);
    Ok(Polygon {
        outer,
        holes: loops,
    })
}

/// Chains open pieces end to end into closed loops.
fn chain(pieces: Vec<Piece>, tol: f64) -> Result<Vec<Vec<P2>>, CliError> {
    let close = |a: P2, b: P2| (a[0] - b[0]).hypot(a[1] - b[1]) <= tol;
    let mut loops = Vec::new();
    let mut open: Vec<Vec<P2>> = Vec::new();
    for p in pieces {
        if p.closed {
            let mut pts = p.pts;
            if pts.len() > 1 && close(pts[0], pts[pts.len() - 1]) {
                pts.pop();
            }
            loops.push(pts);
        } else if p.pts.len() >= 2 {
            open.push(p.pts);
        }
    }
    while let Some(mut cur) = open.pop() {
        loop {
            if cur.len() > 2 && close(cur[0], cur[cur.len() - 1]) {
                cur.pop();
                loops.push(cur);
                break;
            }
            let end = cur[cur.len() - 1];
            let Some((k, rev)) = open.iter().enumerate().find_map(|(k, q)| {
                if close(q[0], end) {
                    Some((k, false))
                } else if close(q[q.len() - 1], end) {
                    Some((k, true))
                } else {
                    None
                }
            }) else {
                return Err(input_err(format!(
                    "outline is not closed: no entity continues from ({:.6}, {:.6})",
                    end[0], end[1]
                )));
            };
            let mut q = open.swap_remove(k);
            if rev {
                q.reverse();
            }
            cur.extend(q.into_iter().skip(1));
        }
    }
    Ok(loops)
}
