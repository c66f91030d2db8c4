//! Boundary loops of straight edges and circular arcs, as parts are drawn
//! (DXF's bulges, arcs and circles; the part file's `[x, y, bulge]` vertices
//! and `{"circle": [cx, cy, r]}` holes), and their polygons at a stated
//! tolerance. Arcs stay arcs: a planner that needs a polygon asks for one
//! ([`Outline::polygon`]), and the polygon says which of its vertices are
//! true corners, where a jaw can seat, and which lie on smooth boundary
//! ([`Polygon::smooth`]).

use super::{P2, Polygon, PolygonError};
use serde::de::{self, MapAccess, SeqAccess, Visitor};
use serde::ser::SerializeSeq;
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::f64::consts::PI;
use std::fmt;

/// Largest chord sagitta of a flattened arc, relative to the bounding-box
/// diagonal of the drawing (so the polygon does not depend on its units).
pub const ARC_SAGITTA: f64 = 1e-3;

/// Two pieces meeting at a vertex whose tangents turn by less than this
/// (radians) join smoothly there: a tangent fillet as CAD draws it (its
/// rounding is ~1e-9), not a corner a jaw could seat in.
pub const TANGENT_TOL: f64 = 1e-3;

/// The most points a flattened outline may have (an arc of huge radius
/// at a tight tolerance is refused, not flattened without bound).
pub const MAX_POINTS: usize = 1_000_000;

/// One closed loop: the piece from vertex `i` to vertex `i + 1` (the last one
/// back to the first) is straight where `bulges[i]` is 0, else a circular
/// arc with bulge tan(θ/4), θ its included angle, positive counter-clockwise
/// (DXF's convention: a bulge of 1 is a half circle).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Loop {
    /// The vertices.
    pub points: Vec<P2>,
    /// One bulge per vertex (same length as `points`).
    pub bulges: Vec<f64>,
}

/// An outline with holes, each a [`Loop`].
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Outline {
    /// The outer boundary.
    pub outer: Loop,
    /// The holes.
    pub holes: Vec<Loop>,
}

impl Loop {
    /// A loop of straight edges.
    pub fn polygon(points: Vec<P2>) -> Loop {
        let bulges = vec![0.0; points.len()];
        Loop { points, bulges }
    }

    /// A full circle: two half arcs.
    pub fn circle(c: P2, r: f64) -> Loop {
        Loop {
            points: vec![[c[0] - r, c[1]], [c[0] + r, c[1]]],
            bulges: vec![1.0, 1.0],
        }
    }

    /// Signed area (positive counter-clockwise): the shoelace sum of the
    /// vertices plus each arc's circular segment, (r²/2)(θ − sin θ).
    pub fn area(&self) -> f64 {
        let segments: f64 = (0..self.points.len())
            .filter_map(|i| self.arc(i))
            .map(|a| 0.5 * a.r * a.r * (a.theta - a.theta.sin()))
            .sum();
        super::polygon_area(&self.points) + segments
    }

    /// Whether every piece is straight.
    pub fn is_straight(&self) -> bool {
        self.bulges.iter().all(|&b| b == 0.0)
    }

    /// The piece from vertex `i`, as an arc (None where straight).
    fn arc(&self, i: usize) -> Option<Arc> {
        let n = self.points.len();
        let b = *self.bulges.get(i)?;
        if b == 0.0 {
            return None;
        }
        Arc::new(self.points[i], self.points[(i + 1) % n], b)
    }

    /// Grows `lo`/`hi` by the loop's extent (an arc by its whole circle).
    fn extent(&self, lo: &mut P2, hi: &mut P2) {
        let mut grow = |p: P2| {
            for d in 0..2 {
                lo[d] = lo[d].min(p[d]);
                hi[d] = hi[d].max(p[d]);
            }
        };
        for (i, &p) in self.points.iter().enumerate() {
            grow(p);
            if let Some(a) = self.arc(i) {
                grow([a.c[0] - a.r, a.c[1] - a.r]);
                grow([a.c[0] + a.r, a.c[1] + a.r]);
            }
        }
    }

    /// Checks the numbers: finite points and bulges, one bulge per vertex,
    /// no arc between coincident points.
    fn check(&self, ring: &str) -> Result<(), PolygonError> {
        let n = self.points.len();
        let bad = |vertex: usize, what: &str| PolygonError::BadArc {
            ring: ring.to_string(),
            vertex,
            what: what.to_string(),
        };
        if self.bulges.len() != n {
            return Err(bad(0, "one bulge per vertex is needed"));
        }
        for i in 0..n {
            let (p, b) = (self.points[i], self.bulges[i]);
            if !(p[0].is_finite() && p[1].is_finite()) {
                return Err(PolygonError::NotFinite {
                    ring: ring.to_string(),
                    vertex: i,
                });
            }
            if !b.is_finite() {
                return Err(bad(i, "the bulge is not a finite number"));
            }
            if b != 0.0 && self.points[(i + 1) % n] == p {
                return Err(bad(i, "an arc between coincident points"));
            }
        }
        Ok(())
    }

    /// The number of chords the piece from vertex `i` becomes (as f64, so
    /// that a huge count is seen before it is allocated).
    fn chords(&self, i: usize, sag: f64, max_len: f64) -> f64 {
        let Some(a) = self.arc(i) else { return 1.0 };
        let step = if a.r > sag {
            2.0 * (1.0 - sag / a.r).acos()
        } else {
            PI / 2.0
        };
        let len = a.r * a.theta.abs();
        (a.theta.abs() / step)
            .max(len / max_len)
            .max(a.theta.abs() / (PI / 2.0))
            .ceil()
            .max(1.0)
    }

    /// The flattened ring and, per point, whether the boundary is smooth
    /// there (inside an arc, or a join whose tangents turn by less than
    /// [`TANGENT_TOL`]).
    fn flatten(&self, sag: f64, max_len: f64) -> (Vec<P2>, Vec<bool>) {
        let n = self.points.len();
        let mut pts = Vec::new();
        let mut smooth = Vec::new();
        for i in 0..n {
            pts.push(self.points[i]);
            smooth.push(self.turn(i).abs() < TANGENT_TOL);
            if let Some(a) = self.arc(i) {
                let k = self.chords(i, sag, max_len) as usize;
                for j in 1..k {
                    pts.push(a.at(j as f64 / k as f64));
                    smooth.push(true);
                }
            }
        }
        (pts, smooth)
    }

    /// The tangent direction of the piece from vertex `i` at its start
    /// (`end` false) or end.
    fn tangent(&self, i: usize, end: bool) -> f64 {
        let n = self.points.len();
        let (p, q) = (self.points[i], self.points[(i + 1) % n]);
        let chord = (q[1] - p[1]).atan2(q[0] - p[0]);
        let theta = 4.0 * self.bulges[i].atan();
        if end {
            chord + 0.5 * theta
        } else {
            chord - 0.5 * theta
        }
    }

    /// The turn of the boundary at vertex `i` (radians in (−π, π]).
    fn turn(&self, i: usize) -> f64 {
        let n = self.points.len();
        let d = self.tangent(i, false) - self.tangent((i + n - 1) % n, true);
        let s = d.sin().atan2(d.cos());
        if s <= -PI { s + 2.0 * PI } else { s }
    }
}

/// A circular arc from `p`: centre, radius, included angle.
#[derive(Clone, Copy, Debug)]
struct Arc {
    p: P2,
    c: P2,
    r: f64,
    theta: f64,
}

impl Arc {
    /// The arc from `p` to `q` with bulge `b` (≠ 0): its centre lies on the
    /// chord's bisector, (c/2)·cot(θ/2) to the left of p→q.
    fn new(p: P2, q: P2, b: f64) -> Option<Arc> {
        let theta = 4.0 * b.atan();
        let (dx, dy) = (q[0] - p[0], q[1] - p[1]);
        let chord = dx.hypot(dy);
        if !(chord > 0.0) {
            return None;
        }
        let h = 0.5 / (0.5 * theta).tan();
        let c = [0.5 * (p[0] + q[0]) - h * dy, 0.5 * (p[1] + q[1]) + h * dx];
        let r = chord / (2.0 * (0.5 * theta).sin().abs());
        Some(Arc { p, c, r, theta })
    }

    /// The point at fraction `s` of the arc.
    fn at(&self, s: f64) -> P2 {
        let (sn, cs) = (self.theta * s).sin_cos();
        let (x, y) = (self.p[0] - self.c[0], self.p[1] - self.c[1]);
        [self.c[0] + cs * x - sn * y, self.c[1] + sn * x + cs * y]
    }
}

impl Outline {
    /// An outline of straight edges only.
    pub fn of_polygon(p: &Polygon) -> Outline {
        Outline {
            outer: Loop::polygon(p.outer.clone()),
            holes: p.holes.iter().cloned().map(Loop::polygon).collect(),
        }
    }

    fn rings(&self) -> impl Iterator<Item = (String, &Loop)> {
        std::iter::once(("outer".to_string(), &self.outer)).chain(
            self.holes
                .iter()
                .enumerate()
                .map(|(k, h)| (format!("holes[{k}]"), h)),
        )
    }

    /// The bounding-box diagonal of the drawing, arcs' circles included.
    pub fn diagonal(&self) -> f64 {
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for (_, l) in self.rings() {
            l.extent(&mut lo, &mut hi);
        }
        (hi[0] - lo[0]).hypot(hi[1] - lo[1])
    }

    /// The polygon at the default tolerance: arcs become chords with a
    /// sagitta of at most [`ARC_SAGITTA`] × [`Outline::diagonal`]; validated.
    pub fn polygon(&self) -> Result<Polygon, PolygonError> {
        self.polygon_at(ARC_SAGITTA * self.diagonal(), f64::INFINITY)
    }

    /// The polygon with arcs flattened to chords of sagitta at most `sag`
    /// and length at most `max_len` (a mesh's element size), validated;
    /// [`Polygon::smooth`] marks the points on smooth boundary.
    pub fn polygon_at(&self, sag: f64, max_len: f64) -> Result<Polygon, PolygonError> {
        let mut total = 0.0;
        for (name, l) in self.rings() {
            l.check(&name)?;
            total += (0..l.points.len())
                .map(|i| l.chords(i, sag, max_len))
                .sum::<f64>();
        }
        if !(total <= MAX_POINTS as f64) {
            return Err(PolygonError::TooManyPoints {
                points: total as u64,
                limit: MAX_POINTS,
            });
        }
        let (outer, so) = self.outer.flatten(sag, max_len);
        let (mut holes, mut smooth) = (Vec::new(), vec![so]);
        for h in &self.holes {
            let (p, s) = h.flatten(sag, max_len);
            holes.push(p);
            smooth.push(s);
        }
        let all_corners = smooth.iter().flatten().all(|s| !s);
        let poly = Polygon {
            outer,
            holes,
            smooth: if all_corners { Vec::new() } else { smooth },
        };
        poly.validate()?;
        Ok(poly)
    }
}

impl Serialize for Loop {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut seq = s.serialize_seq(Some(self.points.len()))?;
        for (p, b) in self.points.iter().zip(&self.bulges) {
            if *b == 0.0 {
                seq.serialize_element(p)?;
            } else {
                seq.serialize_element(&[p[0], p[1], *b])?;
            }
        }
        seq.end()
    }
}

impl<'de> Deserialize<'de> for Loop {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Loop, D::Error> {
        d.deserialize_any(LoopVisitor)
    }
}

/// Reads `[[x, y], [x, y, bulge], ...]` or `{"circle": [cx, cy, r]}`.
struct LoopVisitor;

impl<'de> Visitor<'de> for LoopVisitor {
    type Value = Loop;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("a list of vertices [x, y] or [x, y, bulge], or {\"circle\": [cx, cy, r]}")
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Loop, A::Error> {
        let mut l = Loop::default();
        while let Some(v) = seq.next_element::<Vec<f64>>()? {
            match v[..] {
                [x, y] => l.points.push([x, y]),
                [x, y, b] => {
                    l.points.push([x, y]);
                    l.bulges.push(b);
                    continue;
                }
                _ => {
                    return Err(de::Error::custom(format!(
                        "vertex {}: expected [x, y] or [x, y, bulge], got {} numbers",
                        l.points.len(),
                        v.len()
                    )));
                }
            }
            l.bulges.push(0.0);
        }
        Ok(l)
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Loop, A::Error> {
        let mut circle: Option<[f64; 3]> = None;
        while let Some(k) = map.next_key::<String>()? {
            match k.as_str() {
                "circle" => circle = Some(map.next_value()?),
                _ => return Err(de::Error::unknown_field(&k, &["circle"])),
            }
        }
        let [x, y, r] = circle.ok_or_else(|| de::Error::missing_field("circle"))?;
        if !(r.is_finite() && r > 0.0 && x.is_finite() && y.is_finite()) {
            return Err(de::Error::custom(format!(
                "circle: needs a finite centre and a radius > 0, got [{x}, {y}, {r}]"
            )));
        }
        Ok(Loop::circle([x, y], r))
    }
}
