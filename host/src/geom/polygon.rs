//! The polygon with holes that every planner shares: outline and holes in
//! either orientation, validated once ([`Polygon::validate`]), with its
//! oriented rings, edges with inward normals, area and free-space regions.

use super::{P2, PolygonError, point_in_polygon, polygon_area, segment_distance, validate_polygon};
use serde::{Deserialize, Serialize};

/// A polygon with holes. Either orientation in the input; [`Polygon::normalized`]
/// makes the outline counter-clockwise and the holes clockwise.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Polygon {
    /// Outline vertices.
    pub outer: Vec<[f64; 2]>,
    /// Hole outlines.
    #[serde(default)]
    pub holes: Vec<Vec<[f64; 2]>>,
    /// Per ring (outline, then holes) and vertex: whether the boundary is
    /// smooth there (a point of a flattened arc, or a tangent join), so no
    /// jaw can seat at it. Empty: every vertex is a corner. See
    /// [`super::Outline::polygon`].
    #[serde(skip)]
    pub smooth: Vec<Vec<bool>>,
}

/// One straight edge of a polygon with the part's inward normal.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Edge {
    /// Start vertex.
    pub a: [f64; 2],
    /// End vertex.
    pub b: [f64; 2],
    /// Inward unit normal.
    pub n: [f64; 2],
    /// Length.
    pub len: f64,
}

impl Polygon {
    /// Checks the outline and holes as every polygon input is checked
    /// ([`validate_polygon`]: vertex counts, finite points, no
    /// zero-length edge, no self-intersection, non-zero area, holes inside).
    pub fn validate(&self) -> Result<(), PolygonError> {
        validate_polygon(&self.outer, &self.holes)
    }
    /// A polygon of straight edges with every vertex a corner.
    pub fn new(outer: Vec<P2>, holes: Vec<Vec<P2>>) -> Polygon {
        Polygon {
            outer,
            holes,
            smooth: Vec::new(),
        }
    }

    /// Whether vertex `index` of ring `ring` (0 the outline, k hole k − 1)
    /// lies on smooth boundary (see [`Polygon::smooth`]).
    pub fn is_smooth(&self, ring: usize, index: usize) -> bool {
        self.smooth
            .get(ring)
            .and_then(|r| r.get(index))
            .copied()
            .unwrap_or(false)
    }

    /// The outline counter-clockwise, holes clockwise (with their
    /// [`Polygon::smooth`] flags).
    pub fn normalized(&self) -> Polygon {
        let mut p = self.clone();
        let rings = std::iter::once(&mut p.outer).chain(p.holes.iter_mut());
        for (k, ring) in rings.enumerate() {
            let area = polygon_area(ring);
            if (k == 0 && area < 0.0) || (k > 0 && area > 0.0) {
                ring.reverse();
                if let Some(s) = p.smooth.get_mut(k) {
                    s.reverse();
                }
            }
        }
        p
    }
    /// All edges (outline first, then holes) with inward normals (the part's
    /// interior lies on the left of every normalized edge). Zero-length edges are skipped.
    pub fn edges(&self) -> Vec<Edge> {
        let p = self.normalized();
        let mut out = Vec::new();
        for ring in std::iter::once(&p.outer).chain(p.holes.iter()) {
            let n = ring.len();
            for i in 0..n {
                let (a, b) = (ring[i], ring[(i + 1) % n]);
                let d = [b[0] - a[0], b[1] - a[1]];
                let len = d[0].hypot(d[1]);
                if len > 0.0 {
                    out.push(Edge {
                        a,
                        b,
                        n: [-d[1] / len, d[0] / len],
                        len,
                    });
                }
            }
        }
        out
    }
    /// Makes `q` a vertex of the edge nearest to it (a jaw or contact point
    /// that must be a mesh node): inserted, projected onto that edge, when it
    /// lies within `on` of the edge and farther than `apart` from both of its
    /// ends. The new vertex is not a corner (it is marked smooth). Returns
    /// whether `q` was inserted.
    pub fn insert_on_edge(&mut self, q: P2, on: f64, apart: f64) -> bool {
        let mut best: Option<(usize, usize, f64, f64)> = None;
        let rings = std::iter::once(&self.outer).chain(self.holes.iter());
        for (k, ring) in rings.enumerate() {
            let n = ring.len();
            for i in 0..n {
                let (d, s) = segment_distance(q, ring[i], ring[(i + 1) % n]);
                if best.is_none_or(|b| d < b.2) {
                    best = Some((k, i, d, s));
                }
            }
        }
        let Some((k, i, d, s)) = best else {
            return false;
        };
        let ring = if k == 0 {
            &mut self.outer
        } else {
            &mut self.holes[k - 1]
        };
        let (a, b) = (ring[i], ring[(i + 1) % ring.len()]);
        let len = (b[0] - a[0]).hypot(b[1] - a[1]);
        if !(d <= on && s * len > apart && (1.0 - s) * len > apart) {
            return false;
        }
        ring.insert(i + 1, [a[0] + s * (b[0] - a[0]), a[1] + s * (b[1] - a[1])]);
        if let Some(flags) = self.smooth.get_mut(k) {
            flags.insert((i + 1).min(flags.len()), true);
        }
        true
    }

    /// Area of the part (outline minus holes).
    pub fn area(&self) -> f64 {
        polygon_area(&self.outer).abs()
            - self
                .holes
                .iter()
                .map(|h| polygon_area(h).abs())
                .sum::<f64>()
    }

    /// The rings oriented with the material on the left: ring 0 the outline
    /// (counter-clockwise), ring k the hole k − 1 (clockwise).
    pub fn material_left_rings(&self) -> Vec<Vec<P2>> {
        let p = self.normalized();
        std::iter::once(p.outer).chain(p.holes).collect()
    }

    /// Which free-space region a point lies in: `Some(0)` outside the part,
    /// `Some(k)` inside hole k − 1, `None` inside the material.
    pub fn free_region(&self, p: P2) -> Option<usize> {
        if !point_in_polygon(p, &self.outer) {
            return Some(0);
        }
        self.holes
            .iter()
            .position(|h| point_in_polygon(p, h))
            .map(|k| k + 1)
    }
}
