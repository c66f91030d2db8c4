//! Plane geometry shared by every planner: points, orientation, segment
//! intersection, point-in-polygon, polygon areas, the one [`Polygon`] with
//! holes and its validation ([`validate_polygon`], typed [`PolygonError`]).

pub mod interval;
pub mod outline;
mod polygon;

pub use outline::{Loop, Outline};
pub use polygon::{Edge, Polygon};

use std::fmt;

/// A 2-D point.
pub type P2 = [f64; 2];

/// Twice the signed area of (a, b, c).
pub fn cross3(a: P2, b: P2, c: P2) -> f64 {
    (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
}

/// The distance from `p` to the segment `a`–`b`, and the parameter s ∈ [0, 1]
/// of the nearest point a + s (b − a) (s = 0 when the segment is a point).
pub fn segment_distance(p: P2, a: P2, b: P2) -> (f64, f64) {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let l2 = dx * dx + dy * dy;
    let s = if l2 > 0.0 {
        (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let (x, y) = (a[0] + s * dx, a[1] + s * dy);
    ((p[0] - x).hypot(p[1] - y), s)
}

/// Signed area of a closed polygon (positive = counter-clockwise).
pub fn polygon_area(p: &[P2]) -> f64 {
    let n = p.len();
    let mut s = 0.0;
    for i in 0..n {
        let a = p[i];
        let b = p[(i + 1) % n];
        s += a[0] * b[1] - a[1] * b[0];
    }
    0.5 * s
}

/// Whether segments ab and cd intersect (touching counts).
pub fn segments_intersect(a: P2, b: P2, c: P2, d: P2) -> bool {
    let d1 = cross3(c, d, a);
    let d2 = cross3(c, d, b);
    let d3 = cross3(a, b, c);
    let d4 = cross3(a, b, d);
    if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0))
        && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0))
    {
        return true;
    }
    let on = |p: P2, q: P2, r: P2| {
        r[0] >= p[0].min(q[0])
            && r[0] <= p[0].max(q[0])
            && r[1] >= p[1].min(q[1])
            && r[1] <= p[1].max(q[1])
    };
    (d1 == 0.0 && on(c, d, a))
        || (d2 == 0.0 && on(c, d, b))
        || (d3 == 0.0 && on(a, b, c))
        || (d4 == 0.0 && on(a, b, d))
}

/// Whether p is strictly inside the polygon (even-odd rule; boundary is not inside).
pub fn point_in_polygon(p: P2, poly: &[P2]) -> bool {
    let n = poly.len();
    let mut inside = false;
    for i in 0..n {
        let a = poly[i];
        let b = poly[(i + 1) % n];
        if (a[1] > p[1]) != (b[1] > p[1]) {
            let x = a[0] + (p[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0]);
            if x > p[0] {
                inside = !inside;
            }
        }
    }
    inside
}

fn ring_name(k: usize) -> String {
    if k == 0 {
        "outer".to_string()
    } else {
        format!("holes[{}]", k - 1)
    }
}

/// Validates a polygon with holes: enough vertices, finite, non-zero area, no
/// self-intersection, holes strictly inside the outer boundary and disjoint.
/// Up to [`PAIRWISE_EDGES`] edges every pair of edges is tested; above, a
/// sweep ([`validate_swept`]).
pub fn validate_polygon(outer: &[P2], holes: &[Vec<P2>]) -> Result<(), PolygonError> {
    let edges = outer.len() + holes.iter().map(Vec::len).sum::<usize>();
    validate(outer, holes, edges > PAIRWISE_EDGES)
}

/// Up to this many edges in all, [`validate_polygon`] tests every pair of
/// edges (at most 2 million segment tests, a few milliseconds); above it, a
/// sweep over x tests only edges whose x ranges overlap
/// ([`validate_swept`]), so that a drawing of 10^6 points is validated in
/// about n log n instead of hours.
pub const PAIRWISE_EDGES: usize = 2048;

/// [`validate_polygon`] with the sweep at any size: every edge crossing
/// (within a ring or between rings) found by one sweep, containment tested
/// on one vertex per hole (enough once no edges cross), nesting behind a
/// bounding-box test. Which error is named when several apply may differ
/// from the pairwise order.
pub fn validate_swept(outer: &[P2], holes: &[Vec<P2>]) -> Result<(), PolygonError> {
    validate(outer, holes, true)
}

fn validate(outer: &[P2], holes: &[Vec<P2>], swept: bool) -> Result<(), PolygonError> {
    let mut rings: Vec<&[P2]> = vec![outer];
    rings.extend(holes.iter().map(|h| h.as_slice()));
    let diag = bbox_diag(outer).max(1e-300);
    for (k, r) in rings.iter().enumerate() {
        check_ring(k, r, diag)?;
    }
    if swept {
        if let Some(c) = first_crossing(&rings) {
            return Err(crossing_error(&rings, c));
        }
    } else {
        for (k, r) in rings.iter().enumerate() {
            self_crossing(k, r)?;
        }
    }
    for (k, r) in rings.iter().enumerate() {
        if polygon_area(r).abs() <= 1e-14 * diag * diag {
            return Err(PolygonError::ZeroArea { ring: ring_name(k) });
        }
    }
    // holes inside outer, not crossing it or each other, not nested
    let boxes: Vec<(P2, P2)> = rings.iter().map(|r| bounds(r.iter().copied())).collect();
    let in_box = |p: P2, (lo, hi): (P2, P2)| {
        p[0] >= lo[0] && p[0] <= hi[0] && p[1] >= lo[1] && p[1] <= hi[1]
    };
    for (h, hole) in holes.iter().enumerate() {
        let name = ring_name(h + 1);
        // once no edges cross, one vertex inside means the whole hole is
        let tested = if swept { &hole[..1] } else { &hole[..] };
        if let Some(i) = tested.iter().position(|p| !point_in_polygon(*p, outer)) {
            return Err(PolygonError::HoleOutside {
                hole: name,
                vertex: i,
            });
        }
        for (k, other) in rings.iter().enumerate() {
            if k == h + 1 {
                continue;
            }
            if !swept && rings_cross(hole, other) {
                return Err(PolygonError::HoleCrosses {
                    hole: name,
                    other: ring_name(k),
                });
            }
            if k > 0 && in_box(hole[0], boxes[k]) && point_in_polygon(hole[0], other) {
                return Err(PolygonError::NestedHole {
                    hole: name,
                    other: ring_name(k),
                });
            }
        }
    }
    Ok(())
}

/// Ring `k` has at least three finite vertices and no edge shorter than
/// 1e-14 of the outline's diagonal.
fn check_ring(k: usize, r: &[P2], diag: f64) -> Result<(), PolygonError> {
    let name = ring_name(k);
    if r.len() < 3 {
        return Err(PolygonError::TooFewVertices {
            ring: name,
            got: r.len(),
        });
    }
    if let Some(i) = r
        .iter()
        .position(|p| !(p[0].is_finite() && p[1].is_finite()))
    {
        return Err(PolygonError::NotFinite {
            ring: name,
            vertex: i,
        });
    }
    let n = r.len();
    if let Some(i) = (0..n).find(|&i| {
        let (a, b) = (r[i], r[(i + 1) % n]);
        (a[0] - b[0]).hypot(a[1] - b[1]) <= 1e-14 * diag
    }) {
        return Err(PolygonError::ZeroLengthEdge {
            ring: name,
            vertex: i,
            next: (i + 1) % n,
        });
    }
    Ok(())
}

/// Ring `k` does not cross itself (every pair of non-adjacent edges).
fn self_crossing(k: usize, r: &[P2]) -> Result<(), PolygonError> {
    let n = r.len();
    for i in 0..n {
        let (a, b) = (r[i], r[(i + 1) % n]);
        for j in i + 2..n {
            if i == 0 && j == n - 1 {
                continue;
            }
            if segments_intersect(a, b, r[j], r[(j + 1) % n]) {
                return Err(PolygonError::SelfIntersecting {
                    ring: ring_name(k),
                    edges: [(i, (i + 1) % n), (j, (j + 1) % n)],
                });
            }
        }
    }
    Ok(())
}

/// The error for crossing edges (ring, edge) `a` and `b`.
fn crossing_error(
    rings: &[&[P2]],
    ((ka, ia), (kb, ib)): ((usize, usize), (usize, usize)),
) -> PolygonError {
    if ka == kb {
        let n = rings[ka].len();
        let (i, j) = (ia.min(ib), ia.max(ib));
        PolygonError::SelfIntersecting {
            ring: ring_name(ka),
            edges: [(i, (i + 1) % n), (j, (j + 1) % n)],
        }
    } else {
        let (hole, other) = if kb > 0 { (kb, ka) } else { (ka, kb) };
        PolygonError::HoleCrosses {
            hole: ring_name(hole),
            other: ring_name(other),
        }
    }
}

/// The first pair of crossing edges, as (ring, edge) twice, among all the
/// rings' edges except the two neighbours of an edge in its own ring: a
/// sweep in x that tests each edge against the earlier edges whose x range
/// still overlaps it (and whose y range does).
fn first_crossing(rings: &[&[P2]]) -> Option<((usize, usize), (usize, usize))> {
    struct E {
        lo: P2,
        hi: P2,
        ring: usize,
        i: usize,
    }
    let mut edges: Vec<E> = Vec::new();
    for (k, r) in rings.iter().enumerate() {
        let n = r.len();
        for i in 0..n {
            let (lo, hi) = bounds([r[i], r[(i + 1) % n]]);
            edges.push(E { lo, hi, ring: k, i });
        }
    }
    edges.sort_by(|a, b| {
        a.lo[0]
            .total_cmp(&b.lo[0])
            .then(a.ring.cmp(&b.ring))
            .then(a.i.cmp(&b.i))
    });
    let seg = |e: &E| {
        let r = rings[e.ring];
        (r[e.i], r[(e.i + 1) % r.len()])
    };
    let adjacent = |a: &E, b: &E| {
        let n = rings[a.ring].len();
        a.ring == b.ring && (a.i.abs_diff(b.i) == 1 || a.i.abs_diff(b.i) == n - 1)
    };
    let mut active: Vec<usize> = Vec::new();
    for (x, e) in edges.iter().enumerate() {
        active.retain(|&y| edges[y].hi[0] >= e.lo[0]);
        let (a, b) = seg(e);
        for &y in &active {
            let f = &edges[y];
            if f.hi[1] < e.lo[1] || f.lo[1] > e.hi[1] || adjacent(e, f) {
                continue;
            }
            let (c, d) = seg(f);
            if segments_intersect(a, b, c, d) {
                return Some(((f.ring, f.i), (e.ring, e.i)));
            }
        }
        active.push(x);
    }
    None
}

fn rings_cross(a: &[P2], b: &[P2]) -> bool {
    let (na, nb) = (a.len(), b.len());
    for i in 0..na {
        for j in 0..nb {
            if segments_intersect(a[i], a[(i + 1) % na], b[j], b[(j + 1) % nb]) {
                return true;
            }
        }
    }
    false
}

/// The diagonal of the smallest box holding `p`.
pub(crate) fn bbox_diag(p: &[P2]) -> f64 {
    let (lo, hi) = bounds(p.iter().copied());
    (hi[0] - lo[0]).hypot(hi[1] - lo[1])
}

/// The smallest box holding `pts`: (lower-left, upper-right).
pub fn bounds(pts: impl IntoIterator<Item = P2>) -> (P2, P2) {
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in pts {
        for d in 0..2 {
            lo[d] = lo[d].min(p[d]);
            hi[d] = hi[d].max(p[d]);
        }
    }
    (lo, hi)
}

/// Why a polygon with holes is not a valid part outline. Rings are named as
/// in the part file: `outer`, `holes[k]`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum PolygonError {
    /// Fewer than three vertices.
    TooFewVertices {
        /// The ring.
        ring: String,
        /// How many it has.
        got: usize,
    },
    /// A vertex with a NaN or infinite coordinate.
    NotFinite {
        /// The ring.
        ring: String,
        /// The vertex index.
        vertex: usize,
    },
    /// Two consecutive vertices coincide.
    ZeroLengthEdge {
        /// The ring.
        ring: String,
        /// The first vertex.
        vertex: usize,
        /// The next one.
        next: usize,
    },
    /// Two non-adjacent edges of one ring cross or touch.
    SelfIntersecting {
        /// The ring.
        ring: String,
        /// The two edges, as vertex pairs.
        edges: [(usize, usize); 2],
    },
    /// The ring encloses no area.
    ZeroArea {
        /// The ring.
        ring: String,
    },
    /// A hole vertex lies outside the outer boundary (or on it).
    HoleOutside {
        /// The hole.
        hole: String,
        /// The vertex index.
        vertex: usize,
    },
    /// A hole's boundary crosses another ring.
    HoleCrosses {
        /// The hole.
        hole: String,
        /// The ring it crosses.
        other: String,
    },
    /// A hole lies inside another hole.
    NestedHole {
        /// The inner hole.
        hole: String,
        /// The hole around it.
        other: String,
    },
    /// An arc's numbers are unusable.
    BadArc {
        /// The ring.
        ring: String,
        /// The vertex the arc starts at.
        vertex: usize,
        /// What is wrong.
        what: String,
    },
    /// The flattened outline would have more points than the limit.
    TooManyPoints {
        /// How many it would have.
        points: u64,
        /// The limit.
        limit: usize,
    },
}

impl fmt::Display for PolygonError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        use PolygonError as E;
        match self {
            E::TooFewVertices { ring, got } => write!(
                f,
                "field `{ring}`: a polygon needs at least 3 vertices, got {got}"
            ),
            E::NotFinite { ring, vertex } => {
                write!(f, "field `{ring}[{vertex}]`: not a finite point")
            }
            E::ZeroLengthEdge { ring, vertex, next } => write!(
                f,
                "field `{ring}`: vertices {vertex} and {next} coincide (zero-length edge)"
            ),
            E::SelfIntersecting {
                ring,
                edges: [(a, b), (c, d)],
            } => write!(
                f,
                "field `{ring}`: boundary is self-intersecting (edge {a}–{b} crosses edge {c}–{d})"
            ),
            E::ZeroArea { ring } => write!(f, "field `{ring}`: polygon has zero area"),
            E::HoleOutside { hole, vertex } => write!(
                f,
                "field `{hole}[{vertex}]`: hole vertex lies outside the part (or on its boundary)"
            ),
            E::HoleCrosses { hole, other } => {
                write!(f, "field `{hole}`: hole boundary intersects `{other}`")
            }
            E::NestedHole { hole, other } => write!(
                f,
                "field `{hole}`: hole lies inside `{other}` (nested holes are not supported)"
            ),
            E::BadArc { ring, vertex, what } => write!(f, "field `{ring}[{vertex}]`: {what}"),
            E::TooManyPoints { points, limit } => write!(
                f,
                "the outline's arcs need {points} points at the arc tolerance; the limit is {limit}"
            ),
        }
    }
}

impl std::error::Error for PolygonError {}
