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
//! left out. Block references (`INSERT`, nested, arrays of columns and
//! rows) are expanded from the `BLOCKS` section: entities on layer `0`
//! inside a block take the layer of the reference, as in CAD. Binary DXF is
//! refused by name.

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
    /// The entity's layer; one on layer `0` (or none) inside a block takes
    /// `inherit`, the layer of the reference that inserts the block.
    fn layer<'a>(&'a self, inherit: Option<&'a str>) -> &'a str {
        match (self.text(8), inherit) {
            ("0" | "", Some(l)) => l,
            (own, _) => own,
        }
    }
    /// Whether the entity belongs to the part: on `layer` when one is
    /// named, else not on an annotation layer or line type.
    fn selected(&self, layer: Option<&str>, inherit: Option<&str>) -> bool {
        let name = self.layer(inherit);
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

/// A block of the BLOCKS section: its base point and entities.
#[derive(Clone, Debug, Default)]
struct Block {
    base: P2,
    entities: Vec<Entity>,
}

/// The drawing: the ENTITIES section and the blocks its `INSERT`s use.
#[derive(Debug, Default)]
struct Drawing {
    entities: Vec<Entity>,
    blocks: std::collections::HashMap<String, Block>,
}

/// Block references nest at most this deep (a block that inserts itself
/// would otherwise recurse forever).
const MAX_BLOCK_DEPTH: usize = 16;

/// At most this many pieces come out of the block references (an array
/// INSERT of 1e5 × 1e5 copies is refused, not expanded).
const MAX_PIECES: usize = 1_000_000;

/// Group-code / value pairs of ASCII DXF text.
fn pairs(text: &str) -> Result<Vec<(i32, String)>, CliError> {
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
    Ok(pairs)
}

/// Splits ASCII DXF text into the entities of its ENTITIES section and of
/// the blocks of its BLOCKS section.
fn drawing(text: &str) -> Result<Drawing, CliError> {
    let mut d = Drawing::default();
    let mut section = String::new();
    // The entity being read, and the block (name, base) it belongs to.
    let mut cur: Option<Entity> = None;
    let mut block: Option<(String, Block)> = None;
    let pairs = pairs(text)?;
    let mut i = 0;
    while i < pairs.len() {
        let (c, v) = &pairs[i];
        i += 1;
        if *c != 0 {
            if let Some(e) = cur.as_mut() {
                e.codes.push((*c, v.clone()));
            }
            continue;
        }
        // A new entity (or section marker) ends the one being read.
        if let Some(e) = cur.take() {
            match block.as_mut() {
                Some((_, b)) if e.kind != "BLOCK" => b.entities.push(e),
                Some((name, b)) => {
                    *name = e.text(2).to_string();
                    b.base = [e.f(10).unwrap_or(0.0), e.f(20).unwrap_or(0.0)];
                }
                None if section == "ENTITIES" => d.entities.push(e),
                None => {}
            }
        }
        match v.as_str() {
            "SECTION" => {
                section = match pairs.get(i) {
                    Some((2, name)) => name.clone(),
                    _ => String::new(),
                };
            }
            "ENDSEC" | "EOF" => section.clear(),
            "BLOCK" if section == "BLOCKS" => {
                block = Some((String::new(), Block::default()));
                cur = Some(Entity {
                    kind: v.clone(),
                    codes: Vec::new(),
                });
            }
            "ENDBLK" => {
                if let Some((name, b)) = block.take() {
                    d.blocks.insert(name, b);
                }
            }
            _ if section == "ENTITIES" || block.is_some() => {
                cur = Some(Entity {
                    kind: v.clone(),
                    codes: Vec::new(),
                });
            }
            _ => {}
        }
    }
    if let Some(e) = cur.take() {
        if section == "ENTITIES" && block.is_none() {
            d.entities.push(e);
        }
    }
    Ok(d)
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

/// Reads the pieces of the selected entities of a drawing, expanding its
/// block references, within [`MAX_BLOCK_DEPTH`] and [`MAX_PIECES`].
struct Reader<'a> {
    drawing: &'a Drawing,
    layer: Option<&'a str>,
    count: usize,
}

impl Reader<'_> {
    /// The pieces of `ents` (inside a block: `inherit` is the inserting
    /// reference's layer); R12 `POLYLINE`s gather the `VERTEX` entities
    /// that follow them up to `SEQEND`.
    fn pieces(
        &mut self,
        ents: &[Entity],
        inherit: Option<&str>,
        depth: usize,
    ) -> Result<Vec<Piece>, CliError> {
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
                if e.selected(self.layer, inherit) && verts.len() >= 2 {
                    let closed = (e.f(70).unwrap_or(0.0) as i64 & 1) == 1;
                    out.push(polyline_piece(&verts, closed, e.mirrored()));
                }
                continue;
            }
            if e.kind == "INSERT" {
                out.extend(self.insert(e, inherit, depth)?);
                continue;
            }
            if !e.selected(self.layer, inherit) {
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
            self.count += 1;
            if self.count > MAX_PIECES {
                return Err(input_err(format!(
                    "more than {MAX_PIECES} outline pieces (block references expand to too many)"
                )));
            }
        }
        Ok(out)
    }

    /// An `INSERT`: the block's pieces placed by the reference (base point
    /// to insertion point, scale, rotation, an array of columns and rows).
    fn insert(
        &mut self,
        e: &Entity,
        inherit: Option<&str>,
        depth: usize,
    ) -> Result<Vec<Piece>, CliError> {
        let name = e.text(2);
        let bad = |what: String| input_err(format!("INSERT of block `{name}`: {what}"));
        if depth >= MAX_BLOCK_DEPTH {
            return Err(bad(format!(
                "block references nest deeper than {MAX_BLOCK_DEPTH} (a block that inserts itself?)"
            )));
        }
        let block = self
            .drawing
            .blocks
            .get(name)
            .ok_or_else(|| bad("no such block in the BLOCKS section".into()))?;
        let place = Placement::of(e).map_err(|er| er.at(&format!("INSERT of block `{name}`")))?;
        let layer = e.layer(inherit).to_string();
        let inner = self.pieces(&block.entities, Some(&layer), depth + 1)?;
        // Counted before the copies are made: nested arrays multiply.
        let copies = place.cols.saturating_mul(place.rows);
        self.count = self
            .count
            .saturating_add(inner.len().saturating_mul(copies));
        if self.count > MAX_PIECES {
            return Err(bad(format!(
                "{} × {} copies of {} pieces: the drawing expands to more than {MAX_PIECES}",
                place.cols,
                place.rows,
                inner.len()
            )));
        }
        let mut out = Vec::with_capacity(inner.len() * copies);
        for row in 0..place.rows {
            for col in 0..place.cols {
                for p in &inner {
                    out.push(place.apply(p, block.base, col, row).map_err(bad)?);
                }
            }
        }
        Ok(out)
    }
}

/// Where an `INSERT` puts its block: p ↦ at + R(rotation)·(S·(p − base) +
/// (col·col_step, row·row_step)), then mirrored back for a −z extrusion.
struct Placement {
    at: P2,
    scale: [f64; 2],
    rotation: f64,
    cols: usize,
    rows: usize,
    step: [f64; 2],
    mirrored: bool,
}

impl Placement {
    fn of(e: &Entity) -> Result<Placement, CliError> {
        let num = |code: i32, default: f64| {
            e.codes
                .iter()
                .find(|(c, _)| *c == code)
                .map_or(Ok(default), |(_, v)| number(&e.kind, code, v))
        };
        let count = |code: i32| -> Result<usize, CliError> {
            let n = num(code, 1.0)?;
            if n >= 1.0 && n.fract() == 0.0 && n <= MAX_PIECES as f64 {
                Ok(n as usize)
            } else {
                Err(input_err(format!(
                    "group code {code}: {n} is not a count of copies"
                )))
            }
        };
        let scale = [num(41, 1.0)?, num(42, 1.0)?];
        if scale.contains(&0.0) {
            return Err(input_err("a scale factor is zero"));
        }
        Ok(Placement {
            at: [num(10, 0.0)?, num(20, 0.0)?],
            scale,
            rotation: num(50, 0.0)?.to_radians(),
            cols: count(70)?,
            rows: count(71)?,
            step: [num(44, 0.0)?, num(45, 0.0)?],
            mirrored: e.mirrored(),
        })
    }

    /// A block piece placed as copy (`col`, `row`). Arcs stay arcs under
    /// rotation, translation and uniform scale; a mirror (negative scale or
    /// −z extrusion) turns them the other way. A non-uniform scale would
    /// make them ellipses, which an outline cannot hold: refused.
    fn apply(&self, p: &Piece, base: P2, col: usize, row: usize) -> Result<Piece, String> {
        let [sx, sy] = self.scale;
        let uniform = (sx.abs() - sy.abs()).abs() <= 1e-9 * sx.abs().max(sy.abs());
        if !uniform && p.path.bulges.iter().any(|b| *b != 0.0) {
            return Err(format!(
                "scales x by {sx} and y by {sy}: its arcs would be ellipses (scale it uniformly)"
            ));
        }
        let (sin, cos) = self.rotation.sin_cos();
        let off = [col as f64 * self.step[0], row as f64 * self.step[1]];
        let m = if self.mirrored { -1.0 } else { 1.0 };
        let map = |q: &P2| {
            let l = [
                sx * (q[0] - base[0]) + off[0],
                sy * (q[1] - base[1]) + off[1],
            ];
            let x = self.at[0] + cos * l[0] - sin * l[1];
            let y = self.at[1] + sin * l[0] + cos * l[1];
            [m * x, y]
        };
        let turn = (sx * sy).signum() * m;
        Ok(Piece {
            path: Loop {
                points: p.path.points.iter().map(map).collect(),
                bulges: p.path.bulges.iter().map(|b| turn * b).collect(),
            },
            closed: p.closed,
        })
    }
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
    let d = drawing(text)?;
    let ents = &d.entities;
    let mut reader = Reader {
        drawing: &d,
        layer,
        count: 0,
    };
    let pieces = reader.pieces(ents, None, 0)?;
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in pieces.iter().flat_map(|p| p.path.points.iter()) {
        for d in 0..2 {
            lo[d] = lo[d].min(p[d]);
            hi[d] = hi[d].max(p[d]);
        }
    }
    let diag = (hi[0] - lo[0]).hypot(hi[1] - lo[1]);
    if !(diag.is_finite() && diag > 0.0) {
        let layers = layer_names(ents);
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
