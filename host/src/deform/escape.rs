//! Escape energy U_A on the contact graph: vertex energies, neighbours,
//! the bottleneck (minimax) Dijkstra from the release vertices, and the
//! single-source sweep steps of the exact kinetic sweep over σ.

use super::*;

impl Model {
    /// Internal separation t of σ (t = σ contracting, −σ expanding).
    pub fn to_t(&self, sigma: f64) -> f64 {
        match self.opts.kind {
            Kind::Contracting => sigma,
            Kind::Expanding => -sigma,
        }
    }

    /// σ of an internal separation t.
    pub fn to_sigma(&self, t: f64) -> f64 {
        self.to_t(t)
    }

    /// Internal σ0' of vertex v.
    #[inline]
    pub fn s0(&self, v: usize) -> f64 {
        match self.opts.kind {
            Kind::Contracting => self.rest_separation[v],
            Kind::Expanding => -self.rest_separation[v],
        }
    }

    /// Vertex energy U(v) at internal separation t.
    #[inline]
    pub fn energy_t(&self, v: usize, t: f64) -> f64 {
        let c = (self.s0(v) - t).max(0.0);
        0.5 * self.stiffness[v] * c * c
    }

    /// Vertex energy at separation σ.
    pub fn energy(&self, v: usize, sigma: f64) -> f64 {
        self.energy_t(v, self.to_t(sigma))
    }

    /// Neighbours of vertex v in the contact graph (admissible ones only).
    #[inline]
    pub fn neighbours(&self, v: usize, out: &mut Vec<usize>) {
        out.clear();
        let p = self.p();
        let (i, j) = (v / p, v % p);
        let (ni, pi, nj, pj) = (self.next[i], self.prev[i], self.next[j], self.prev[j]);
        let mut push = |a: usize, b: usize| {
            let w = a * p + b;
            if self.valid[w] {
                out.push(w);
            }
        };
        push(ni, j);
        push(pi, j);
        push(i, nj);
        push(i, pj);
        if self.opts.graph == Graph::Eight {
            push(ni, nj);
            push(ni, pj);
            push(pi, nj);
            push(pi, pj);
        }
    }

    /// Whether v is a strict local minimum of U among its neighbours at t.
    /// (At zero energy the start pair counts as a minimum when every neighbour
    /// has positive energy: the jaws touch without squeezing and the part is
    /// caged by its shape, as in V-notches; U_A is then the left limit at σ0.)
    pub fn strict_local_min_t(&self, v: usize, t: f64) -> bool {
        let u0 = self.energy_t(v, t);
        let mut nb = Vec::with_capacity(8);
        self.neighbours(v, &mut nb);
        nb.iter().all(|&w| self.energy_t(w, t) > u0)
    }

    /// Bottleneck values B(v) for every vertex at internal t, by one Dijkstra
    /// from the super-source of all release vertices (∞ where none is reachable).
    pub fn bottleneck_all_t(&self, t: f64) -> Vec<f64> {
        let n = self.valid.len();
        let mut best = vec![f64::INFINITY; n];
        let mut done = vec![false; n];
        let mut heap = BinaryHeap::new();
        for (v, b) in best.iter_mut().enumerate() {
            if self.valid[v] && self.s0(v) <= t {
                *b = 0.0;
                heap.push(Reverse((0u64, v as u32)));
            }
        }
        let mut nb = Vec::with_capacity(8);
        while let Some(Reverse((_, v))) = heap.pop() {
            let v = v as usize;
            if done[v] {
                continue;
            }
            done[v] = true;
            let c = best[v];
            self.neighbours(v, &mut nb);
            for &w in &nb {
                if done[w] {
                    continue;
                }
                let cw = c.max(self.energy_t(w, t));
                if cw < best[w] {
                    best[w] = cw;
                    heap.push(Reverse((fkey(cw), w as u32)));
                }
            }
        }
        best
    }

    /// U_A for every vertex at internal t from one super-source pass (0 where
    /// the vertex is not a strict local minimum or already released).
    pub fn u_a_all_t(&self, t: f64) -> Vec<f64> {
        let b = self.bottleneck_all_t(t);
        (0..b.len())
            .map(|v| {
                if self.valid[v] && self.strict_local_min_t(v, t) {
                    b[v] - self.energy_t(v, t)
                } else {
                    0.0
                }
            })
            .collect()
    }

    /// Bottleneck value from one start vertex at internal t (single-source,
    /// stops at the first release vertex).
    pub fn bottleneck_from_t(&self, v0: usize, t: f64) -> f64 {
        self.sweep_step(v0, t, false, &mut SweepWork::default())
            .map_or(f64::INFINITY, |s| {
                let g = s.line.0 - s.line.1 * t;
                0.5 * g.max(0.0).powi(2)
            })
    }

    /// U_A(v0) at internal t (single-source).
    pub fn u_a_t(&self, v0: usize, t: f64) -> f64 {
        if !self.valid[v0] || !self.strict_local_min_t(v0, t) {
            return 0.0;
        }
        let b = self.bottleneck_from_t(v0, t);
        b - self.energy_t(v0, t)
    }

    /// One lexicographic single-source bottleneck search at t⁺ (just above t):
    /// keys (g_v(t), −√k_v) with g_v(t) = √k_v (σ0'_v − t). Returns the
    /// critical line, the path's vertices and the strictly-below set C with its
    /// boundary ∂C. None if no release vertex is reachable (caged).
    pub(super) fn sweep_step(
        &self,
        v0: usize,
        t: f64,
        want_sets: bool,
        ws: &mut SweepWork,
    ) -> Option<Step> {
        let n = self.valid.len();
        ws.reset(n);
        let line = |v: usize| {
            let b = self.stiffness[v].sqrt();
            (b * self.s0(v), b)
        };
        // key at t+: released (s0 <= t) → minimal
        let key = |v: usize| -> (f64, f64) {
            if self.s0(v) <= t {
                (f64::NEG_INFINITY, 0.0)
            } else {
                let (a, b) = line(v);
                (a - b * t, -b)
            }
        };
        let kmax = |x: (f64, f64), y: (f64, f64)| if key_lt(x, y) { y } else { x };
        let mut heap = BinaryHeap::new();
        ws.set(v0, key(v0), v0 as u32, u32::MAX);
        heap.push(Reverse(K(ws.best[v0].0, ws.best[v0].1, v0 as u32)));
        let mut nb = Vec::with_capacity(8);
        while let Some(Reverse(K(_, _, v))) = heap.pop() {
            let v = v as usize;
            if ws.done[v] {
                continue;
            }
            ws.done[v] = true;
            if self.s0(v) <= t && v != v0 {
                return Some(self.release_step(v, want_sets, ws, &mut nb));
            }
            ws.popped.push(v);
            self.neighbours(v, &mut nb);
            for &w in &nb {
                if ws.done[w] {
                    continue;
                }
                let kw = key(w);
                let cw = kmax(ws.best[v], kw);
                if key_lt(cw, ws.best[w]) {
                    let cr = if key_lt(ws.best[v], kw) {
                        w as u32
                    } else {
                        ws.crit[v]
                    };
                    ws.set(w, cw, cr, v as u32);
                    heap.push(Reverse(K(cw.0, cw.1, w as u32)));
                }
            }
        }
        None
    }

    /// The step of a search that reached the released vertex `v`: its
    /// critical line, the path back to the start and (with `want_sets`)
    /// the strictly-below set C and its boundary ∂C.
    fn release_step(
        &self,
        v: usize,
        want_sets: bool,
        ws: &mut SweepWork,
        nb: &mut Vec<usize>,
    ) -> Step {
        let c = ws.crit[v] as usize;
        let mut path = Vec::new();
        let mut x = ws.parent[v];
        while x != u32::MAX {
            path.push(x as usize);
            x = ws.parent[x as usize];
        }
        let (cset, boundary) = if want_sets {
            let bkey = ws.best[v];
            let cset: Vec<usize> = ws
                .popped
                .iter()
                .copied()
                .filter(|&u| key_lt(ws.best[u], bkey))
                .collect();
            // mark: 1 = in C, 2 = already in ∂C
            for &u in &cset {
                ws.mark[u] = 1;
            }
            let mut bd = Vec::new();
            for &u in &cset {
                self.neighbours(u, nb);
                for &w in nb.iter() {
                    if ws.mark[w] == 0 {
                        ws.mark[w] = 2;
                        bd.push(w);
                    }
                }
            }
            for &u in cset.iter().chain(&bd) {
                ws.mark[u] = 0;
            }
            (cset, bd)
        } else {
            (Vec::new(), Vec::new())
        };
        let b = self.stiffness[c].sqrt();
        Step {
            line: (b * self.s0(c), b),
            critical: c,
            path,
            cset,
            boundary,
        }
    }
}

/// Lexicographic order of the search keys (g, −√k).
fn key_lt(x: (f64, f64), y: (f64, f64)) -> bool {
    x.0 < y.0 || (x.0 == y.0 && x.1 < y.1)
}

/// A heap entry of the bottleneck search: lexicographic (g, −√k, vertex);
/// keys are never NaN.
#[derive(PartialEq)]
struct K(f64, f64, u32);
impl Eq for K {}
impl PartialOrd for K {
    fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for K {
    fn cmp(&self, o: &Self) -> std::cmp::Ordering {
        (self.0, self.1, self.2)
            .partial_cmp(&(o.0, o.1, o.2))
            .unwrap_or(std::cmp::Ordering::Equal)
    }
}
