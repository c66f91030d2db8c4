//! All v-grips of a polygonal part with holes (Gopalakrishnan & Goldberg;
//! ALGORITHMS.md §3): concave vertices, jaw centres, jaw clearance, the
//! contracting / expanding test of [`fixel_core::vgrip`], the orientation
//! sensitivity by LP (with the closed form alongside), and the ranking.
//!
//! Two enumerations give the same list:
//! * [`Method::Brute`]: every pair of concave vertices, O(m²);
//! * [`Method::Wedge`]: for each jaw, a wedge range query on a kd-tree of jaw
//!   centres (the admissible partners lie in `c_a ± int N_a`, the
//!   intersection of two half-planes), then the mutual test (§8.2 item 6).
//!   Its cost is O(m·(√m + k_a)) with k_a the centres in a's wedges, so it
//!   pays off when few pairs are admissible.
//!
//! Jaw clearance (§3.2 filters): the jaw disk of radius r at the centre must
//! touch both incident edges inside the edges (the tangency points lie on the
//! segments), lie in free space, keep distance ≥ r from every other edge, and
//! two jaws of a grip must not overlap.

pub mod report;

use crate::geom::{P2, Polygon, polygon_area, segment_distance};
use fixel_core::vgrip::{Kind, Notch, sensitivity, sensitivity_closed_form, test};

/// A concave vertex with its seated jaw.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Concave {
    /// Ring: 0 outer boundary, k hole k − 1.
    pub ring: usize,
    /// Vertex index in that ring (as given in the input).
    pub index: usize,
    /// The notch and jaw (vertex, inward edge normals, jaw centre).
    pub notch: Notch<f64>,
    /// Whether the jaw fits (see the module docs); only clear jaws form grips.
    pub clear: bool,
    /// Free-space region of the jaw centre (0 outside, k hole k − 1), when clear.
    pub region: Option<usize>,
}

/// Lists the strictly concave vertices of the part, with jaw centres for jaw
/// radius `r` and the clearance check. Vertices on smooth boundary (points of
/// a flattened arc, tangent joins: [`Polygon::smooth`]) are no corners and
/// seat no jaw, however finely the arc was drawn.
pub fn concave_vertices(part: &Polygon, r: f64) -> Vec<Concave> {
    let rings = part.material_left_rings();
    let norm = part.normalized();
    let mut out = Vec::new();
    let mut ml = Vec::new();
    for (k, ring) in rings.iter().enumerate() {
        let n = ring.len();
        // Map back to the input index (holes/outer may have been reversed).
        let reversed = if k == 0 {
            polygon_area(&part.outer) < 0.0
        } else {
            polygon_area(&part.holes[k - 1]) > 0.0
        };
        for i in 0..n {
            if norm.is_smooth(k, i) {
                continue;
            }
            let prev = ring[(i + n - 1) % n];
            let v = ring[i];
            let next = ring[(i + 1) % n];
            let Ok(Some(notch)) = Notch::from_corner(prev, v, next, r) else {
                continue;
            };
            let index = if reversed { n - 1 - i } else { i };
            ml.push(i);
            out.push(Concave {
                ring: k,
                index,
                notch,
                clear: false,
                region: None,
            });
        }
    }
    let grid = EdgeGrid::new(&rings);
    for (c, &i) in out.iter_mut().zip(ml.iter()) {
        let (clear, region) = jaw_clear(part, &rings, &grid, c, i, r);
        c.clear = clear;
        c.region = region;
    }
    out
}

/// A uniform grid over the edges, for the clearance queries.
struct EdgeGrid {
    lo: P2,
    cell: f64,
    nx: usize,
    ny: usize,
    /// (ring, index of the edge's first vertex) per cell
    cells: Vec<Vec<(usize, usize)>>,
    segs: Vec<Vec<(P2, P2)>>,
}

impl EdgeGrid {
    fn new(rings: &[Vec<P2>]) -> EdgeGrid {
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        let mut ne = 0;
        for r in rings {
            ne += r.len();
            for p in r {
                for d in 0..2 {
                    lo[d] = lo[d].min(p[d]);
                    hi[d] = hi[d].max(p[d]);
                }
            }
        }
        let w = (hi[0] - lo[0]).max(hi[1] - lo[1]).max(1e-300);
        let side = ((ne as f64).sqrt().ceil() as usize).clamp(1, 1024);
        let cell = w / side as f64 * (1.0 + 1e-9);
        let (nx, ny) = (
            (((hi[0] - lo[0]) / cell) as usize + 1).min(1024),
            (((hi[1] - lo[1]) / cell) as usize + 1).min(1024),
        );
        let mut cells = vec![Vec::new(); nx * ny];
        let mut segs = Vec::with_capacity(rings.len());
        for (k, r) in rings.iter().enumerate() {
            let n = r.len();
            let mut s = Vec::with_capacity(n);
            for i in 0..n {
                let (a, b) = (r[i], r[(i + 1) % n]);
                s.push((a, b));
                let (x0, x1) = Self::span(lo[0], cell, nx, a[0].min(b[0]), a[0].max(b[0]));
                let (y0, y1) = Self::span(lo[1], cell, ny, a[1].min(b[1]), a[1].max(b[1]));
                for y in y0..=y1 {
                    for x in x0..=x1 {
                        cells[y * nx + x].push((k, i));
                    }
                }
            }
            segs.push(s);
        }
        EdgeGrid {
            lo,
            cell,
            nx,
            ny,
            cells,
            segs,
        }
    }

    fn span(lo: f64, cell: f64, n: usize, a: f64, b: f64) -> (usize, usize) {
        let f = |x: f64| (((x - lo) / cell).floor().max(0.0) as usize).min(n - 1);
        (f(a), f(b))
    }

    /// Smallest distance from p to an edge, skipping the edges in `skip`,
    /// looking only within `reach` (returns ≥ reach when nothing is closer).
    fn nearest(&self, p: P2, reach: f64, skip: &[(usize, usize)]) -> f64 {
        let (x0, x1) = Self::span(self.lo[0], self.cell, self.nx, p[0] - reach, p[0] + reach);
        let (y0, y1) = Self::span(self.lo[1], self.cell, self.ny, p[1] - reach, p[1] + reach);
        let mut best = f64::INFINITY;
        for y in y0..=y1 {
            for x in x0..=x1 {
                for &(k, i) in &self.cells[y * self.nx + x] {
                    if skip.contains(&(k, i)) {
                        continue;
                    }
                    let (a, b) = self.segs[k][i];
                    best = best.min(segment_distance(p, a, b).0);
                }
            }
        }
        best
    }
}

fn jaw_clear(
    part: &Polygon,
    rings: &[Vec<P2>],
    grid: &EdgeGrid,
    c: &Concave,
    i_ml: usize,
    r: f64,
) -> (bool, Option<usize>) {
    let n = rings[c.ring].len();
    // Incident edges, by their first vertex in the material-left ring.
    let (ein, eout) = ((i_ml + n - 1) % n, i_ml);
    let centre = c.notch.centre;
    let scale = grid.cell.max(r);
    let tol = 1e-9 * scale;
    if r > 0.0 {
        // Tangency points must lie on the incident segments.
        for (e, t) in [ein, eout].iter().zip(c.notch.contacts().iter()) {
            let (a, b) = grid.segs[c.ring][*e];
            if segment_distance(t.p, a, b).0 > tol {
                return (false, None);
            }
        }
        // No other edge within r of the centre.
        if grid.nearest(centre, r, &[(c.ring, ein), (c.ring, eout)]) < r - tol {
            return (false, None);
        }
    }
    // The centre (or, for r = 0, a point just off the vertex along the free
    // bisector) must be in free space.
    let probe = if r > 0.0 {
        centre
    } else {
        let [n1, n2] = c.notch.normals;
        let b = [-(n1[0] + n2[0]), -(n1[1] + n2[1])];
        let l = b[0].hypot(b[1]).max(1e-300);
        let d = grid.cell * 1e-6;
        [centre[0] + d * b[0] / l, centre[1] + d * b[1] / l]
    };
    let region = part.free_region(probe);
    (region.is_some(), region)
}

/// One v-grip.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Grip {
    /// Index of jaw a in the concave-vertex list.
    pub a: usize,
    /// Index of jaw b in the concave-vertex list (a < b).
    pub b: usize,
    /// Contracting or expanding.
    pub kind: Kind,
    /// Orientation sensitivity R_z by LP (radians per unit jaw relaxation; lower is better).
    pub quality: f64,
    /// The closed form 1/(d tan φ_min) (a check on `quality`).
    pub quality_closed_form: f64,
    /// d · R_z (scale-invariant).
    pub quality_scaled: f64,
    /// Jaw-centre distance d.
    pub distance: f64,
    /// Tie margin of the test (smallest |cone coordinate|).
    pub margin: f64,
}

/// Which enumeration to use.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// All pairs.
    Brute,
    /// Wedge range queries on a kd-tree of jaw centres.
    Wedge,
    /// Wedge when there are more than 64 clear jaws, else brute.
    Auto,
}

/// Candidate pairs (i < j) of clear jaws that pass the v-grip test.
fn pairs_brute(cv: &[Concave], ids: &[usize], out: &mut Vec<(usize, usize, Kind, f64)>) {
    for (x, &i) in ids.iter().enumerate() {
        for &j in &ids[x + 1..] {
            if let Ok(t) = test(&cv[i].notch, &cv[j].notch) {
                if let Some(k) = t.kind {
                    out.push((i, j, k, t.margin));
                }
            }
        }
    }
}

/// A kd-tree over points (indices into `pts`), nodes with bounding boxes.
struct KdTree {
    nodes: Vec<KdNode>,
    order: Vec<usize>,
}

struct KdNode {
    lo: P2,
    hi: P2,
    start: usize,
    end: usize,
    left: usize,
    right: usize,
}

const LEAF: usize = 8;

impl KdTree {
    fn new(pts: &[P2], ids: &[usize]) -> KdTree {
        let mut t = KdTree {
            nodes: Vec::new(),
            order: ids.to_vec(),
        };
        if !ids.is_empty() {
            t.build(pts, 0, ids.len(), 0);
        }
        t
    }

    fn build(&mut self, pts: &[P2], start: usize, end: usize, depth: usize) -> usize {
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for &i in &self.order[start..end] {
            for d in 0..2 {
                lo[d] = lo[d].min(pts[i][d]);
                hi[d] = hi[d].max(pts[i][d]);
            }
        }
        let id = self.nodes.len();
        self.nodes.push(KdNode {
            lo,
            hi,
            start,
            end,
            left: usize::MAX,
            right: usize::MAX,
        });
        if end - start > LEAF && depth < 64 {
            let axis = if hi[0] - lo[0] >= hi[1] - lo[1] { 0 } else { 1 };
            let mid = (start + end) / 2;
            self.order[start..end].select_nth_unstable_by(mid - start, |a, b| {
                pts[*a][axis].total_cmp(&pts[*b][axis])
            });
            let l = self.build(pts, start, mid, depth + 1);
            let r = self.build(pts, mid, end, depth + 1);
            self.nodes[id].left = l;
            self.nodes[id].right = r;
        }
        id
    }

    /// Calls `f` for every point p with h1(p) > −slack and h2(p) > −slack,
    /// where h(p) = g·(p − apex) (two half-planes), pruning boxes.
    fn wedge(&self, pts: &[P2], apex: P2, g: [P2; 2], slack: f64, f: &mut impl FnMut(usize)) {
        if self.nodes.is_empty() {
            return;
        }
        let mut stack = vec![0usize];
        while let Some(n) = stack.pop() {
            let node = &self.nodes[n];
            // Range of each half-plane function over the box.
            let mut all_in = true;
            let mut none = false;
            for h in &g {
                let mut mn = 0.0;
                let mut mx = 0.0;
                for d in 0..2 {
                    let a = h[d] * (node.lo[d] - apex[d]);
                    let b = h[d] * (node.hi[d] - apex[d]);
                    mn += a.min(b);
                    mx += a.max(b);
                }
                if mx <= -slack {
                    none = true;
                }
                if mn <= -slack {
                    all_in = false;
                }
            }
            if none {
                continue;
            }
            if all_in || node.left == usize::MAX {
                for &i in &self.order[node.start..node.end] {
                    let p = pts[i];
                    let ok = g
                        .iter()
                        .all(|h| h[0] * (p[0] - apex[0]) + h[1] * (p[1] - apex[1]) > -slack);
                    if ok {
                        f(i);
                    }
                }
                continue;
            }
            stack.push(node.left);
            stack.push(node.right);
        }
    }
}

fn pairs_wedge(cv: &[Concave], ids: &[usize], out: &mut Vec<(usize, usize, Kind, f64)>) {
    let pts: Vec<P2> = cv.iter().map(|c| c.notch.centre).collect();
    let tree = KdTree::new(&pts, ids);
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for &i in ids {
        for d in 0..2 {
            lo[d] = lo[d].min(pts[i][d]);
            hi[d] = hi[d].max(pts[i][d]);
        }
    }
    let slack = 1e-9 * (hi[0] - lo[0]).hypot(hi[1] - lo[1]).max(1e-300);
    for &i in ids {
        let [n1, n2] = cv[i].notch.normals;
        let det = n1[0] * n2[1] - n1[1] * n2[0];
        // v ∈ int cone(n1, n2) ⟺ cross(v, n2)/det > 0 and cross(n1, v)/det > 0.
        let h1 = [n2[1] / det, -n2[0] / det];
        let h2 = [-n1[1] / det, n1[0] / det];
        let apex = cv[i].notch.centre;
        for sign in [1.0, -1.0] {
            let g = [[sign * h1[0], sign * h1[1]], [sign * h2[0], sign * h2[1]]];
            tree.wedge(&pts, apex, g, slack, &mut |j| {
                if j <= i {
                    // Each unordered pair is found from its smaller index.
                    return;
                }
                if let Ok(t) = test(&cv[i].notch, &cv[j].notch) {
                    let want = if sign > 0.0 {
                        Kind::Contracting
                    } else {
                        Kind::Expanding
                    };
                    if t.kind == Some(want) {
                        out.push((i, j, want, t.margin));
                    }
                }
            });
        }
    }
}

/// Every v-grip between clear jaws, ranked by the LP quality (lowest R_z first).
pub fn all_grips(cv: &[Concave], method: Method) -> Vec<Grip> {
    let ids: Vec<usize> = (0..cv.len()).filter(|&i| cv[i].clear).collect();
    let mut cand = Vec::new();
    let method = match method {
        Method::Auto if ids.len() > 64 => Method::Wedge,
        Method::Auto => Method::Brute,
        m => m,
    };
    match method {
        Method::Wedge => pairs_wedge(cv, &ids, &mut cand),
        _ => pairs_brute(cv, &ids, &mut cand),
    }
    let mut grips = Vec::with_capacity(cand.len());
    for (i, j, kind, margin) in cand {
        let (a, b) = (&cv[i].notch, &cv[j].notch);
        let d = (a.centre[0] - b.centre[0]).hypot(a.centre[1] - b.centre[1]);
        // The two jaws must not overlap.
        if d < a.radius + b.radius {
            continue;
        }
        let Ok(q) = sensitivity(a, b, kind) else {
            continue;
        };
        grips.push(Grip {
            a: i,
            b: j,
            kind,
            quality: q,
            quality_closed_form: sensitivity_closed_form(a, b),
            quality_scaled: q * d,
            distance: d,
            margin,
        });
    }
    grips.sort_by(|x, y| x.a.cmp(&y.a).then(x.b.cmp(&y.b)));
    sort_by_quality(&mut grips, |g| g.quality, |g| g.distance);
    grips
}

/// Sorts `items` by quality, lowest first. Qualities equal up to rounding
/// (within 1e-12 of the largest finite one: grips related by a symmetry of
/// the part) are one tier, ordered by geometry: the wider jaw separation
/// `spread` first (it resists rotation better), then their given order
/// (a stable sort). So the ranking never depends on the last bits of the
/// arithmetic.
pub fn sort_by_quality<T>(
    items: &mut [T],
    quality: impl Fn(&T) -> f64,
    spread: impl Fn(&T) -> f64,
) {
    let tier = grid(largest(items.iter().map(&quality)));
    let wide = grid(largest(items.iter().map(&spread)));
    items.sort_by(|x, y| {
        tier(quality(x))
            .total_cmp(&tier(quality(y)))
            .then(wide(spread(y)).total_cmp(&wide(spread(x))))
    });
}

/// The largest finite |value| (0 when there is none).
fn largest(values: impl Iterator<Item = f64>) -> f64 {
    values
        .map(f64::abs)
        .filter(|v| v.is_finite())
        .fold(0.0, f64::max)
}

/// Rounds values to a grid of 1e-12 of `scale`, so that values equal up to
/// rounding compare equal (non-finite values, and all when `scale` is 0,
/// are kept as they are).
fn grid(scale: f64) -> impl Fn(f64) -> f64 {
    move |v: f64| {
        if scale > 0.0 && v.is_finite() {
            (v / scale * 1e12).round()
        } else {
            v
        }
    }
}
