//! DXF import of planar part outlines (sheet-metal parts come from CAD as DXF).
//!
//! A small reader of ASCII DXF (group-code / value line pairs) that keeps the
//! entities describing closed outlines in the XY plane (the `dxf` crate on
//! crates.io, ixmilia/dxf-rs 0.6, is sound, but pulls `image`, `moxcms` and
//! `chrono` into every build for these entity types):
//! * `LWPOLYLINE` and R12 `POLYLINE`/`VERTEX` (closed, or open pieces
//!   chained with others; bulges are arcs),
//! * `LINE` and `ARC` (chained end to end into closed loops),
//! * `CIRCLE` (a closed loop of two half arcs).
//!
//! Arcs stay arcs: the result is an [`Outline`] with bulges, flattened only
//! by the planner that needs a polygon. Entities with an extrusion direction
//! of −z (mirrored in CAD) are mirrored back. The loop of largest area is the
//! outer boundary; every other loop is a hole. Entities on another layer
//! than `layer`, or by default on an annotation layer or in a centre,
//! hidden or dashed line type (centre lines, border frames, notes), are
//! left out. Binary DXF and block references (`INSERT`) are not read.

use crate::error::{CliError, input_err};
use crate::geom::{Loop, Outline, P2};
use std::path::Path;

/// A piece of outline: a closed [`Loop`], or an open path whose last bulge
/// is unused until the piece is chained.
#[derive(Clone, Debug)]
struct Piece {
    path: Loop,
    closed: bool,
}

impl Piece {
    /// An open path traversed the other way (bulges change sign).
    fn reversed(mut self) -> Piece {
        let Loop { points, bulges } = &mut self.path;
        points.reverse();
        let n = bulges.len();
        let mut b: Vec<f64> = bulges[..n.saturating_sub(1)]
            .iter()
            .rev()
            .map(|x| -x)
            .collect();
        b.push(0.0);
        *bulges = b;
        self
    }
}

/// Layer names that hold drawing annotation, not the part (matched
/// case-insensitively as substrings), left out unless `--layer` names one.
const ANNOTATION_LAYERS: [&str; 11] = [
    "center",
    "centre",
    "dim",
    "border",
    "frame",
    "title",
    "text",
    "note",
    "hidden",
    "construction",
    "defpoints",
];

/// Line types of centre, hidden and dashed lines, left out by default.
const ANNOTATION_LINETYPES: [&str; 5] = ["center", "centre", "hidden", "dash", "phantom"];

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
    fn text(&self, code: i32) -> &str {
        self.codes
            .iter()
            .find(|(c, _)| *c == code)
            .map_or("", |(_, v)| v.as_str())
    }
    /// Whether the entity belongs to the part: on `layer` when one is
    /// named, else not on an annotation layer or line type.
    fn selected(&self, layer: Option<&str>) -> bool {
        let name = self.text(8);
        if let Some(l) = layer {
            return name.eq_ignore_ascii_case(l);
        }
        let (lay, lt) = (name.to_ascii_lowercase(), self.text(6).to_ascii_lowercase());
        !ANNOTATION_LAYERS.iter().any(|a| lay.contains(a))
            && !ANNOTATION_LINETYPES.iter().any(|a| lt.contains(a))
    }
    /// Whether the entity's extrusion direction is −z: its coordinates are
    /// in a mirrored frame (x → −x) and its arcs turn the other way.
    fn mirrored(&self) -> bool {
        self.f(230).is_some_and(|z| z < 0.0)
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

/// A number of a group code, or an error naming the entity and the code.
fn number(kind: &str, code: i32, v: &str) -> Result<f64, CliError> {
    v.trim()
        .parse::<f64>()
        .ok()
        .filter(|x| x.is_finite())
        .ok_or_else(|| {
            input_err(format!(
                "{kind} entity: group code {code}: `{}` is not a finite number",
                v.trim()
            ))
        })
}

/// A polyline vertex: x, y and the bulge of the piece to the next vertex.
type Vertex = (f64, f64, f64);

/// LWPOLYLINE vertices in order, and the closed flag.
fn lwpolyline(e: &Entity) -> Result<(Vec<Vertex>, bool), CliError> {
    let mut verts: Vec<Vertex> = Vec::new();
    let mut closed = false;
    for (c, v) in &e.codes {
        match c {
            70 => closed = (v.trim().parse::<i64>().unwrap_or(0) & 1) == 1,
            10 => verts.push((number(&e.kind, *c, v)?, 0.0, 0.0)),
            20 | 42 => {
                let x = number(&e.kind, *c, v)?;
                if let Some(last) = verts.last_mut() {
                    if *c == 20 {
                        last.1 = x;
                    } else {
                        last.2 = x;
                    }
                }
            }
            _ => {}
        }
    }
    Ok((verts, closed))
}

/// A polyline's vertices as a piece, mirrored back when the entity is.
fn polyline_piece(verts: &[Vertex], closed: bool, mirrored: bool) -> Piece {
    let s = if mirrored { -1.0 } else { 1.0 };
    let pts = verts.iter().map(|v| [s * v.0, v.1]).collect();
    let mut bulges: Vec<f64> = verts.iter().map(|v| s * v.2).collect();
    if !closed && let Some(b) = bulges.last_mut() {
        *b = 0.0;
    }
    Piece {
        path: Loop {
            points: pts,
            bulges,
        },
        closed,
    }
}

/// An ARC entity as a two-point piece with its bulge (counter-clockwise
/// from the start angle to the end angle, in degrees).
fn arc_piece(e: &Entity) -> Result<Piece, CliError> {
    let (c, r) = centre_radius(e)?;
    let a0 = e.num(50, "start angle")?;
    let a1 = e.num(51, "end angle")?;
    if !(a0.is_finite() && a1.is_finite()) {
        return Err(input_err("ARC entity: the angles must be finite numbers"));
    }
    let mut sweep = (a1 - a0).rem_euclid(360.0);
    if sweep == 0.0 {
        sweep = 360.0;
    }
    let (t0, t1) = (a0.to_radians(), (a0 + sweep).to_radians());
    let s = if e.mirrored() { -1.0 } else { 1.0 };
    let at = |t: f64| [s * (c[0] + r * t.cos()), c[1] + r * t.sin()];
    if sweep >= 360.0 {
        return Ok(circle_piece(c, r, s));
    }
    Ok(Piece {
        path: Loop {
            points: vec![at(t0), at(t1)],
            bulges: vec![s * (sweep.to_radians() / 4.0).tan(), 0.0],
        },
        closed: false,
    })
}

/// A full circle as a closed piece of two half arcs.
fn circle_piece(c: P2, r: f64, mirror: f64) -> Piece {
    Piece {
        path: Loop::circle([mirror * c[0], c[1]], r),
        closed: true,
    }
}

/// The centre and radius of an ARC or CIRCLE (a radius must be > 0).
fn centre_radius(e: &Entity) -> Result<(P2, f64), CliError> {
    let c = [e.num(10, "centre x")?, e.num(20, "centre y")?];
    let r = e.num(40, "radius")?;
    if !(r.is_finite() && r > 0.0 && c[0].is_finite() && c[1].is_finite()) {
        return Err(input_err(format!(
            "{} entity: needs a finite centre and a radius > 0, got radius {r}",
            e.kind
        )));
    }
    Ok((c, r))
}

/// The pieces of the selected entities; R12 `POLYLINE`s gather the
/// `VERTEX` entities that follow them up to `SEQEND`.
fn pieces(ents: &[Entity], layer: Option<&str>) -> Result<Vec<Piece>, CliError> {
    let mut out = Vec::new();
    let mut k = 0;
    while k < ents.len() {
        let e = &ents[k];
        k += 1;
        if e.kind == "POLYLINE" {
            let mut verts = Vec::new();
            while k < ents.len() && ents[k].kind == "VERTEX" {
                let v = &ents[k];
                verts.push((v.num(10, "x")?, v.num(20, "y")?, v.f(42).unwrap_or(0.0)));
                k += 1;
            }
            if e.selected(layer) && verts.len() >= 2 {
                let closed = (e.f(70).unwrap_or(0.0) as i64 & 1) == 1;
                out.push(polyline_piece(&verts, closed, e.mirrored()));
            }
            continue;
        }
        if !e.selected(layer) {
            continue;
        }
        match e.kind.as_str() {
            "LWPOLYLINE" => {
                let (vs, closed) = lwpolyline(e)?;
                if vs.len() >= 2 {
                    out.push(polyline_piece(&vs, closed, e.mirrored()));
                }
            }
            "LINE" => out.push(Piece {
                path: Loop::polygon(vec![
                    [e.num(10, "x1")?, e.num(20, "y1")?],
                    [e.num(11, "x2")?, e.num(21, "y2")?],
                ]),
                closed: false,
            }),
            "ARC" => out.push(arc_piece(e)?),
            "CIRCLE" => {
                let (c, r) = centre_radius(e)?;
                out.push(circle_piece(c, r, if e.mirrored() { -1.0 } else { 1.0 }));
            }
            _ => {}
        }
    }
    Ok(out)
}

/// Reads a DXF file into an outline with holes (arcs kept) from the
/// entities of `layer` (see the module docs for the default).
pub fn load_outline(path: &Path, layer: Option<&str>) -> Result<Outline, CliError> {
    let bytes = std::fs::read(path)
        .map_err(|e| input_err(format!("{}: cannot read DXF: {e}", path.display())))?;
    let place = path.display().to_string();
    if bytes.starts_with(b"AutoCAD Binary DXF") {
        return Err(input_err(format!(
            "{place}: a binary DXF file, which fixel does not read: save it as ASCII DXF"
        )));
    }
    let text = String::from_utf8_lossy(&bytes);
    outline_from_str(&text, layer).map_err(|e| e.at(&place))
}

/// Parses ASCII DXF text into an outline with holes (arcs kept).
pub fn outline_from_str(text: &str, layer: Option<&str>) -> Result<Outline, CliError> {
    let ents = entities(text)?;
    let pieces = pieces(&ents, layer)?;
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in pieces.iter().flat_map(|p| p.path.points.iter()) {
        for d in 0..2 {
            lo[d] = lo[d].min(p[d]);
            hi[d] = hi[d].max(p[d]);
        }
    }
    let diag = (hi[0] - lo[0]).hypot(hi[1] - lo[1]);
    if !(diag.is_finite() && diag > 0.0) {
        let layers = layer_names(&ents);
        return Err(input_err(match layer {
            Some(l) => format!("no outline entities on layer `{l}` (layers: {layers})"),
            None => format!(
                "no LWPOLYLINE, POLYLINE, LINE, ARC or CIRCLE entities with extent found (layers: {layers}; choose one with --layer)"
            ),
        }));
    }
    let mut loops: Vec<Loop> = chain(pieces, 1e-6 * diag)?
        .into_iter()
        .filter(|l| l.points.len() >= 3 || !l.is_straight())
        .collect();
    if loops.is_empty() {
        return Err(input_err("no closed outline found in the DXF entities"));
    }
    let outer_i = (0..loops.len())
        .max_by(|a, b| loops[*a].area().abs().total_cmp(&loops[*b].area().abs()))
        .unwrap_or(0);
    let outer = loops.swap_remove(outer_i);
    Ok(Outline {
        outer,
        holes: loops,
    })
}

/// The layer names of the entities, for the error that asks for `--layer`.
fn layer_names(ents: &[Entity]) -> String {
    let mut names: Vec<&str> = ents.iter().map(|e| e.text(8)).collect();
    names.sort_unstable();
    names.dedup();
    if names.is_empty() {
        "none".into()
    } else {
        names.join(", ")
    }
}

/// Chains open pieces end to end into closed loops.
fn chain(pieces: Vec<Piece>, tol: f64) -> Result<Vec<Loop>, CliError> {
    let close = |a: P2, b: P2| (a[0] - b[0]).hypot(a[1] - b[1]) <= tol;
    let mut loops = Vec::new();
    let mut open: Vec<Piece> = Vec::new();
    let finish = |p: Piece| {
        let mut l = p.path;
        let n = l.points.len();
        if n > 1 && close(l.points[0], l.points[n - 1]) {
            l.points.pop();
            l.bulges.remove(n - 1);
        }
        l
    };
    for p in pieces {
        if p.closed {
            loops.push(finish(p));
        } else if p.path.points.len() >= 2 {
            open.push(p);
        }
    }
    while let Some(mut cur) = open.pop() {
        loop {
            let c = &mut cur.path;
            let n = c.points.len();
            if (n > 2 || c.bulges.iter().any(|b| *b != 0.0)) && close(c.points[0], c.points[n - 1])
            {
                loops.push(finish(cur));
                break;
            }
            let end = c.points[n - 1];
            let Some((k, rev)) = open.iter().enumerate().find_map(|(k, q)| {
                let qp = &q.path.points;
                if close(qp[0], end) {
                    Some((k, false))
                } else if close(qp[qp.len() - 1], end) {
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
            let q = open.swap_remove(k);
            let q = if rev { q.reversed() } else { q }.path;
            c.bulges.pop();
            c.bulges.extend(q.bulges);
            c.points.extend(q.points.into_iter().skip(1));
        }
    }
    Ok(loops)
}
