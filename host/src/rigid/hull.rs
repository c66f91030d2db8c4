//! The convex hull of a wrench set in 2 to 6 dimensions, by Quickhull
//! (Barber, Dobkin & Huhdanpaa 1996), and the Ferrari–Canny epsilon from it
//! ([`epsilon`]): its cost grows with the hull's facets, not with the
//! C(m, n) wrench subsets that fixel-core's bounded enumeration examines.
//!
//! Written here because no kept Rust crate builds hulls above 3-D: `chull`
//! panics in 4-D and up, and the `qhull` bindings need libclang to build and
//! cost what scipy does (FIELD-NOTES.md).
//!
//! Tolerance: with s the largest |coordinate|, a wrench within
//! [`TOLERANCE`]·s of a facet's plane is on it (never added as a vertex), so
//! every wrench lies within that distance of the hull built, and the
//! epsilon is the exact one to within that distance plus rounding.

use fixel_core::{Epsilon, MAX_DIM};

/// Relative distance within which a point counts as on a facet's plane.
pub const TOLERANCE: f64 = 1e-12;

/// Why a hull could not be built.
#[derive(Debug, Clone, PartialEq)]
pub enum HullError {
    /// The hull grew past the facets allowed.
    TooManyFacets {
        /// The points given.
        points: usize,
        /// The facets allowed.
        max: usize,
    },
    /// Rounding broke the hull's facet adjacency, or left a facet with no
    /// plane (never seen on the test families; reported, not guessed).
    Topology,
    /// A coordinate is NaN or infinite.
    NonFinite {
        /// The point.
        index: usize,
    },
}

impl std::fmt::Display for HullError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            HullError::TooManyFacets { points, max } => {
                write!(
                    f,
                    "the hull of {points} wrenches has more than {max} facets"
                )
            }
            HullError::Topology => f.write_str("rounding broke the hull's facet adjacency"),
            HullError::NonFinite { index } => write!(f, "point {index} is not finite"),
        }
    }
}

impl std::error::Error for HullError {}

/// One facet: the plane `normal · x = offset` (unit normal, outward) and
/// the indices of the `dim` points it was built on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Facet {
    /// Unit outward normal (first `dim` entries).
    pub normal: [f64; MAX_DIM],
    /// Signed distance of the plane from the origin along `normal`.
    pub offset: f64,
    /// The points spanning it (first `dim` entries).
    pub vertices: [u32; MAX_DIM],
}

/// A convex hull: its facets (simplicial; a flat face of many points comes
/// as several facets on one plane).
#[derive(Debug, Clone)]
pub struct Hull {
    /// Dimension of the points.
    pub dim: usize,
    /// The facets.
    pub facets: Vec<Facet>,
    /// The distance within which points count as on a plane.
    pub tolerance: f64,
}

const NONE: u32 = u32::MAX;

#[derive(Clone)]
struct Cell {
    f: Facet,
    /// Neighbour across the ridge opposite each vertex.
    nb: [u32; MAX_DIM],
    /// Outside points assigned to this facet.
    out: Vec<u32>,
    /// While it is being removed: the new facet over the horizon ridge
    /// opposite each vertex.
    made: [u32; MAX_DIM],
    alive: bool,
    /// 2·round when found visible in that round, 2·round + 1 when not.
    mark: u64,
}

struct Build<'a, const D: usize> {
    pts: &'a [[f64; MAX_DIM]],
    max_facets: usize,
    cells: Vec<Cell>,
    free: Vec<u32>,
    alive: usize,
    tol: f64,
    centre: [f64; MAX_DIM],
    pending: Vec<u32>,
    round: u64,
}

fn dot(d: usize, a: &[f64; MAX_DIM], b: &[f64; MAX_DIM]) -> f64 {
    a.iter().zip(b).take(d).map(|(x, y)| x * y).sum()
}

fn sub(a: &[f64; MAX_DIM], b: &[f64; MAX_DIM]) -> [f64; MAX_DIM] {
    std::array::from_fn(|i| a[i] - b[i])
}

/// [`HullError::NonFinite`] naming the first point with a NaN or infinite
/// entry (every comparison with one is false: it would pass for inside).
fn check_finite(pts: &[[f64; MAX_DIM]]) -> Result<(), HullError> {
    match pts.iter().position(|p| !p.iter().all(|x| x.is_finite())) {
        Some(index) => Err(HullError::NonFinite { index }),
        None => Ok(()),
    }
}

/// Builds the hull of `pts` (dimension `dim`, 2..=6) with at most
/// `max_facets` facets at any time (each takes about 200 bytes), or `None`
/// when they span less than `dim` dimensions (their hull has no interior),
/// when `dim` is outside 2..=6, or when there are more than 2^32 − 1
/// points (indices are u32; the host stops at 4096 wrenches).
pub fn hull(
    pts: &[[f64; MAX_DIM]],
    dim: usize,
    max_facets: usize,
) -> Result<Option<Hull>, HullError> {
    check_finite(pts)?;
    let scale = pts
        .iter()
        .flat_map(|p| p.iter().take(dim))
        .fold(0.0f64, |m, x| m.max(x.abs()));
    if !(2..=MAX_DIM).contains(&dim) || scale == 0.0 || pts.len() > NONE as usize {
        return Ok(None);
    }
    let tol = TOLERANCE * scale;
    let Some(simplex) = initial_simplex(pts, dim, tol) else {
        return Ok(None);
    };
    let facets = match dim {
        2 => build::<2>(pts, &simplex, tol, max_facets)?,
        3 => build::<3>(pts, &simplex, tol, max_facets)?,
        4 => build::<4>(pts, &simplex, tol, max_facets)?,
        5 => build::<5>(pts, &simplex, tol, max_facets)?,
        _ => build::<6>(pts, &simplex, tol, max_facets)?,
    };
    Ok(Some(Hull {
        dim,
        facets,
        tolerance: tol,
    }))
}

/// The facets of the hull of `pts` in `D` dimensions, grown from the
/// simplex `simplex` (the dimension is a constant, so that the short loops
/// over coordinates unroll: 1.3× faster in 6-D than a variable `d`).
fn build<const D: usize>(
    pts: &[[f64; MAX_DIM]],
    simplex: &[u32],
    tol: f64,
    max_facets: usize,
) -> Result<Vec<Facet>, HullError> {
    let mut b = Build::<D> {
        pts,
        max_facets,
        cells: Vec::new(),
        free: Vec::new(),
        alive: 0,
        tol,
        centre: [0.0; MAX_DIM],
        pending: Vec::new(),
        round: 0,
    };
    for &s in simplex {
        for (c, x) in b.centre.iter_mut().zip(&pts[s as usize]).take(D) {
            *c += x / (D + 1) as f64;
        }
    }
    b.start(simplex);
    b.run()?;
    Ok(b.cells.iter().filter(|c| c.alive).map(|c| c.f).collect())
}

/// `dim + 1` affinely independent points, each the farthest from the span
/// of those before (the first: the farthest from the mean); `None` when
/// the points span less (the next one is within `tol` of that span).
fn initial_simplex(pts: &[[f64; MAX_DIM]], d: usize, tol: f64) -> Option<Vec<u32>> {
    let mut mean = [0.0; MAX_DIM];
    for p in pts {
        for k in 0..d {
            mean[k] += p[k] / pts.len() as f64;
        }
    }
    let far = |from: &dyn Fn(&[f64; MAX_DIM]) -> f64| {
        (0..pts.len())
            .map(|i| (i, from(&pts[i])))
            .fold((0, -1.0), |b, x| if x.1 > b.1 { x } else { b })
    };
    let (i0, _) = far(&|p| dot(d, &sub(p, &mean), &sub(p, &mean)));
    let o = pts[i0];
    let mut chosen = vec![i0 as u32];
    let mut basis: Vec<[f64; MAX_DIM]> = Vec::new();
    let residual = |p: &[f64; MAX_DIM], basis: &[[f64; MAX_DIM]]| {
        let mut r = sub(p, &o);
        for q in basis {
            let c = dot(d, &r, q);
            for k in 0..d {
                r[k] -= c * q[k];
            }
        }
        r
    };
    while chosen.len() <= d {
        let (i, r2) = far(&|p| {
            let r = residual(p, &basis);
            dot(d, &r, &r)
        });
        if !(r2.sqrt() > tol) {
            return None;
        }
        // projected out twice, orthogonal to rounding (the second pass
        // works on a residual already relative to the origin point)
        let r = residual(&pts[i], &basis);
        let mut r2 = r;
        for q in &basis {
            let c = dot(d, &r2, q);
            for k in 0..d {
                r2[k] -= c * q[k];
            }
        }
        let n = dot(d, &r2, &r2).sqrt();
        basis.push(std::array::from_fn(|k| r2[k] / n));
        chosen.push(i as u32);
    }
    Some(chosen)
}

impl<const D: usize> Build<'_, D> {
    fn pt(&self, i: u32) -> &[f64; MAX_DIM] {
        &self.pts[i as usize]
    }

    fn dist(&self, c: u32, p: u32) -> f64 {
        let f = &self.cells[c as usize].f;
        dot(D, &f.normal, self.pt(p)) - f.offset
    }

    /// The simplex's facets, neighbours and conflict lists.
    fn start(&mut self, s: &[u32]) {
        let d = D;
        for i in 0..=d {
            let mut v = [NONE; MAX_DIM];
            let mut nb = [NONE; MAX_DIM];
            let mut k = 0;
            for (j, &sj) in s.iter().enumerate().take(d + 1) {
                if j != i {
                    v[k] = sj;
                    nb[k] = j as u32;
                    k += 1;
                }
            }
            let f = self.plane(&v, None);
            self.cells.push(Cell {
                f,
                nb,
                out: Vec::new(),
                made: [NONE; MAX_DIM],
                alive: true,
                mark: 0,
            });
        }
        self.alive = d + 1;
        let all: Vec<u32> = (0..self.cells.len() as u32).collect();
        self.assign((0..self.pts.len() as u32).filter(|p| !s.contains(p)), &all);
    }

    /// Puts each point in the conflict list of the first of `to` it is
    /// outside of by more than the tolerance (else it is inside: dropped).
    fn assign(&mut self, points: impl Iterator<Item = u32>, to: &[u32]) {
        for p in points {
            if let Some(&c) = to.iter().find(|&&c| self.dist(c, p) > self.tol) {
                self.cells[c as usize].out.push(p);
            }
        }
        for &c in to {
            if !self.cells[c as usize].out.is_empty() {
                self.pending.push(c);
            }
        }
    }

    /// The facet plane through `v`, oriented away from the centre. For a
    /// new facet, first the positive combination of the planes of the
    /// visible and hidden facets at its ridge (`parents`: visible, hidden,
    /// apex) that passes through the apex: O(d), and kept when every vertex
    /// is on it to 1 % of the tolerance; else from the vertices.
    fn plane(&self, v: &[u32; MAX_DIM], parents: Option<(u32, u32, u32)>) -> Facet {
        let d = D;
        let combined = parents.map(|(vis, hid, p)| self.combine(vis, hid, p));
        let on = |(n, off): &([f64; MAX_DIM], f64)| {
            v.iter()
                .take(d)
                .all(|&i| (dot(d, n, self.pt(i)) - off).abs() <= 0.01 * self.tol)
        };
        let (normal, offset) = match combined {
            Some(x) if on(&x) => x,
            _ => self
                .plane_of_vertices(v)
                .or(combined)
                .unwrap_or(([0.0; MAX_DIM], 0.0)),
        };
        let mut f = Facet {
            normal,
            offset,
            vertices: *v,
        };
        if dot(d, &f.normal, &self.centre) - f.offset > 0.0 {
            for x in f.normal.iter_mut() {
                *x = -*x;
            }
            f.offset = -f.offset;
        }
        f
    }

    /// The plane through the ridge of facets `vis` and `hid` and the point
    /// `p` (outside `vis`, not outside `hid`): f_vis(p)·f_hid − f_hid(p)·f_vis,
    /// normalized; outward, as both coefficients are ≥ 0.
    fn combine(&self, vis: u32, hid: u32, p: u32) -> ([f64; MAX_DIM], f64) {
        let (a, b) = (self.dist(hid, p), self.dist(vis, p));
        let (fv, fh) = (&self.cells[vis as usize].f, &self.cells[hid as usize].f);
        let n: [f64; MAX_DIM] = std::array::from_fn(|k| b * fh.normal[k] - a * fv.normal[k]);
        let len = dot(D, &n, &n).sqrt();
        (n.map(|x| x / len), (b * fh.offset - a * fv.offset) / len)
    }

    /// The unit normal and offset of the plane through the `d` points `v`
    /// by Gaussian elimination with full pivoting on their differences;
    /// `None` when a pivot is below 1e-9 of the largest difference (a
    /// sliver whose plane the rounding would decide).
    fn plane_of_vertices(&self, v: &[u32; MAX_DIM]) -> Option<([f64; MAX_DIM], f64)> {
        let d = D;
        let o = self.pt(v[0]);
        let mut a = [[0.0; MAX_DIM]; MAX_DIM];
        let mut big = 0.0f64;
        for r in 1..d {
            a[r - 1] = sub(self.pt(v[r]), o);
            big = a[r - 1].iter().take(d).fold(big, |m, x| m.max(x.abs()));
        }
        let mut col: [usize; MAX_DIM] = std::array::from_fn(|i| i);
        for r in 0..d - 1 {
            let (mut pr, mut pc, mut pv) = (r, r, 0.0);
            for (i, row) in a.iter().enumerate().take(d - 1).skip(r) {
                for (j, x) in row.iter().enumerate().take(d).skip(r) {
                    if x.abs() > pv {
                        (pr, pc, pv) = (i, j, x.abs());
                    }
                }
            }
            if !(pv > 1e-9 * big) {
                return None;
            }
            a.swap(r, pr);
            for row in a.iter_mut() {
                row.swap(r, pc);
            }
            col.swap(r, pc);
            let pivot = a[r];
            for row in a.iter_mut().take(d - 1).skip(r + 1) {
                let m = row[r] / pivot[r];
                for (x, p) in row.iter_mut().zip(&pivot).take(d).skip(r) {
                    *x -= m * p;
                }
            }
        }
        // the last (free) unknown is 1; back-substitute the others
        let mut x = [0.0; MAX_DIM];
        x[d - 1] = 1.0;
        for r in (0..d - 1).rev() {
            let s: f64 = (r + 1..d).map(|j| a[r][j] * x[j]).sum();
            x[r] = -s / a[r][r];
        }
        let mut n = [0.0; MAX_DIM];
        for k in 0..d {
            n[col[k]] = x[k];
        }
        let len = dot(d, &n, &n).sqrt();
        for y in n.iter_mut() {
            *y /= len;
        }
        let offset = (0..d).map(|r| dot(d, &n, self.pt(v[r]))).sum::<f64>() / d as f64;
        Some((n, offset))
    }

    fn run(&mut self) -> Result<(), HullError> {
        while let Some(c) = self.pending.pop() {
            let cell = &self.cells[c as usize];
            if !cell.alive || cell.out.is_empty() {
                continue;
            }
            let p = cell
                .out
                .iter()
                .copied()
                .map(|p| (p, self.dist(c, p)))
                .fold(
                    (NONE, f64::NEG_INFINITY),
                    |b, x| if x.1 > b.1 { x } else { b },
                )
                .0;
            self.add(c, p)?;
        }
        Ok(())
    }

    /// Adds point `p`, outside facet `c`: removes the facets it sees,
    /// cones it to their horizon, and re-assigns their outside points.
    fn add(&mut self, c: u32, p: u32) -> Result<(), HullError> {
        self.round += 1;
        let (seen, hidden) = (2 * self.round, 2 * self.round + 1);
        let mut visible = vec![c];
        self.cells[c as usize].mark = seen;
        let mut horizon = Vec::new(); // (visible facet, slot, hidden neighbour)
        let mut i = 0;
        while let Some(&v) = visible.get(i) {
            i += 1;
            for k in 0..D {
                let nb = self.cells[v as usize].nb[k];
                if nb == NONE {
                    return Err(HullError::Topology);
                }
                let mark = self.cells[nb as usize].mark;
                if mark == seen {
                    continue;
                }
                if mark != hidden && self.dist(nb, p) > self.tol {
                    self.cells[nb as usize].mark = seen;
                    visible.push(nb);
                } else {
                    self.cells[nb as usize].mark = hidden;
                    horizon.push((v, k, nb));
                }
            }
        }
        let made = self.cone(p, &horizon)?;
        let mut orphans = Vec::new();
        for &v in &visible {
            let cell = &mut self.cells[v as usize];
            cell.alive = false;
            orphans.append(&mut cell.out);
            self.free.push(v);
        }
        self.alive -= visible.len();
        orphans.retain(|&q| q != p);
        self.assign(orphans.into_iter(), &made);
        Ok(())
    }

    /// The new facets: `p` over each horizon ridge, linked to the hidden
    /// neighbour and to each other.
    fn cone(&mut self, p: u32, horizon: &[(u32, usize, u32)]) -> Result<Vec<u32>, HullError> {
        if self.alive + horizon.len() > self.max_facets {
            return Err(HullError::TooManyFacets {
                points: self.pts.len(),
                max: self.max_facets,
            });
        }
        let mut made = Vec::with_capacity(horizon.len());
        for &(v, k, nb) in horizon {
            let mut verts = self.cells[v as usize].f.vertices;
            verts[k] = p;
            let f = self.plane(&verts, Some((v, nb, p)));
            if !(f.offset.is_finite() && f.normal.iter().all(|x| x.is_finite())) {
                return Err(HullError::Topology);
            }
            let mut nbs = [NONE; MAX_DIM];
            nbs[k] = nb;
            let cell = Cell {
                f,
                nb: nbs,
                out: Vec::new(),
                made: [NONE; MAX_DIM],
                alive: true,
                mark: 0,
            };
            // cells freed in earlier rounds (their lists are empty)
            let id = match self.free.pop() {
                Some(id) => {
                    self.cells[id as usize] = cell;
                    id
                }
                None => {
                    self.cells.push(cell);
                    (self.cells.len() - 1) as u32
                }
            };
            let slot = self.cells[nb as usize].nb.iter().position(|&x| x == v);
            let Some(slot) = slot else {
                return Err(HullError::Topology);
            };
            self.cells[nb as usize].nb[slot] = id;
            self.cells[v as usize].made[k] = id;
            made.push(id);
        }
        self.alive += made.len();
        for (&id, &(v, k, _)) in made.iter().zip(horizon) {
            self.link(id, v, k)?;
        }
        Ok(made)
    }

    /// Links new facet `id` (built on the ridge of visible facet `v`
    /// opposite its vertex `k`) to the new facets beside it: across its
    /// ridge opposite each other vertex `s`, the neighbour is found by
    /// turning about the (d − 3)-face shared by both ridges, through the
    /// visible facets, until the horizon.
    fn link(&mut self, id: u32, v: u32, k: usize) -> Result<(), HullError> {
        let d = D;
        let seen = 2 * self.round;
        for s in (0..d).filter(|&s| s != k) {
            if self.cells[id as usize].nb[s] != NONE {
                continue;
            }
            let (mut cur, mut slot) = (v, s);
            let mut a = self.cells[v as usize].f.vertices[k];
            let mut steps = 0;
            let other = loop {
                // a horizon ridge has its new facet (the hidden side is
                // not even read)
                let c = &self.cells[cur as usize];
                if c.made[slot] != NONE {
                    break c.made[slot];
                }
                let next = c.nb[slot];
                let n = self.cells.get(next as usize).ok_or(HullError::Topology)?;
                if n.mark != seen {
                    return Err(HullError::Topology);
                }
                let j = n.nb.iter().take(d).position(|&x| x == cur);
                let i = n.f.vertices.iter().take(d).position(|&x| x == a);
                let (Some(j), Some(i)) = (j, i) else {
                    return Err(HullError::Topology);
                };
                a = n.f.vertices[j];
                (cur, slot) = (next, i);
                steps += 1;
                if steps > self.cells.len() {
                    return Err(HullError::Topology);
                }
            };
            let o = self.cells.get(other as usize).ok_or(HullError::Topology)?;
            let Some(back) = o.f.vertices.iter().take(d).position(|&x| x == a) else {
                return Err(HullError::Topology);
            };
            self.cells[id as usize].nb[s] = other;
            self.cells[other as usize].nb[back] = id;
        }
        Ok(())
    }
}

/// The Ferrari–Canny epsilon of the wrenches `pts` (dimension `dim`): the
/// distance from the origin to the nearest facet of their hull, with that
/// facet's unit outward normal; zero (and a zero direction) when the origin
/// is not inside the hull by more than its tolerance. At most `max_facets`
/// facets (see [`hull`]).
pub fn epsilon(
    pts: &[[f64; MAX_DIM]],
    dim: usize,
    max_facets: usize,
) -> Result<Epsilon<f64>, HullError> {
    let zero = Epsilon {
        value: 0.0,
        direction: [0.0; MAX_DIM],
    };
    check_finite(pts)?;
    if dim == 1 {
        let (lo, hi) = pts
            .iter()
            .fold((0.0f64, 0.0f64), |(l, h), p| (l.min(p[0]), h.max(p[0])));
        let v = hi.min(-lo);
        let mut direction = [0.0; MAX_DIM];
        direction[0] = if hi < -lo { 1.0 } else { -1.0 };
        return Ok(if v > 0.0 {
            Epsilon {
                value: v,
                direction,
            }
        } else {
            zero
        });
    }
    // a power of two brings the largest entry near 1: no overflow in the
    // eliminations, and scaling back is exact
    let big = pts
        .iter()
        .flat_map(|p| p.iter().take(dim))
        .fold(0.0f64, |m, x| m.max(x.abs()));
    if !(big > 0.0 && big.is_finite()) {
        return Ok(zero);
    }
    let k = big.log2().round() as i32;
    let s = 2f64.powi(-k.clamp(-1000, 1000));
    let scaled: Vec<[f64; MAX_DIM]> = pts.iter().map(|p| p.map(|x| x * s)).collect();
    let Some(h) = hull(&scaled, dim, max_facets)? else {
        return Ok(zero);
    };
    let nearest = h.facets.iter().min_by(|a, b| a.offset.total_cmp(&b.offset));
    Ok(match nearest {
        Some(f) if f.offset > h.tolerance => Epsilon {
            value: f.offset / s,
            direction: f.normal,
        },
        _ => zero,
    })
}
