//! The jaw pairs' stiffness: the load of a pair, its compliance from the
//! perimeter block (or one FEM solve, as the paper did), and the per-pair
//! data of the chosen pair (stiffness, strain per unit compression).

use super::*;

impl Model {
    /// The pair load b_ij as (perimeter index, direction component, value)
    /// entries: unit forces that push jaw i away from jaw j and j away from i.
    pub fn pair_load(&self, i: usize, j: usize) -> Vec<(usize, usize, f64)> {
        let (xi, xj) = (self.pos(i), self.pos(j));
        let d = (xj[0] - xi[0]).hypot(xj[1] - xi[1]);
        let e = [(xj[0] - xi[0]) / d, (xj[1] - xi[1]) / d];
        let mut b = Vec::new();
        for &(a, w) in &self.pads[i] {
            b.push((a, 0, -w * e[0]));
            b.push((a, 1, -w * e[1]));
        }
        for &(a, w) in &self.pads[j] {
            b.push((a, 0, w * e[0]));
            b.push((a, 1, w * e[1]));
        }
        b
    }

    /// c_ij = b_ijᵀ C_pp b_ij.
    pub fn pair_compliance(&self, i: usize, j: usize) -> f64 {
        let np = 2 * self.p();
        let b = self.pair_load(i, j);
        let mut s = 0.0;
        for &(a, ca, va) in &b {
            let row = (2 * a + ca) * np;
            for &(bb, cb, vb) in &b {
                s += va * vb * self.compliance[row + 2 * bb + cb];
            }
        }
        s
    }

    /// The full nodal load vector of pair (i, j).
    pub fn pair_load_full(&self, i: usize, j: usize) -> Vec<f64> {
        let mut f = vec![0.0; self.fem.ndof()];
        for (a, c, v) in self.pair_load(i, j) {
            f[2 * self.perim[a] + c] += v;
        }
        f
    }

    /// c_ij by one FEM solve (the per-pair method).
    pub fn pair_compliance_solve(&self, i: usize, j: usize) -> f64 {
        let f = self.pair_load_full(i, j);
        let u = self.factor.solve(&f);
        f.iter().zip(&u).map(|(a, b)| a * b).sum()
    }

    /// Recomputes every admissible pair's stiffness by one FEM solve per
    /// unordered pair (the paper's method). Returns the k table.
    pub fn per_pair_stiffness(&self, mut progress: impl FnMut(usize, usize)) -> Vec<f64> {
        let p = self.p();
        let mut k = vec![0.0; p * p];
        let total = p * (p - 1) / 2;
        let mut done = 0;
        for i in 0..p {
            for j in i + 1..p {
                if self.valid[i * p + j] {
                    let c = self.pair_compliance_solve(i, j);
                    k[i * p + j] = 1.0 / c;
                    k[j * p + i] = 1.0 / c;
                }
                done += 1;
                if done % 1024 == 0 {
                    progress(done, total);
                }
            }
        }
        k
    }

    /// Per-pair data of start vertex v: stiffness and strain per unit compression
    /// (one FEM solve).
    pub fn pair_data(&self, v: usize) -> Result<PairData, DeformError> {
        let p = self.p();
        if v >= p * p || !self.valid[v] {
            return Err(DeformError::NotAdmissible(v / p.max(1), v % p.max(1)));
        }
        let (i, j) = (v / p, v % p);
        let f = self.pair_load_full(i, j);
        let mut u = self.factor.solve(&f);
        let k = self.stiffness[v];
        // b_ij pushes the jaws apart (force −e at i, +e at j); unit compression
        // is force k along −b_ij for squeezing jaws, along b_ij for spreading
        // ones, so the jaws move 1 towards (away from) each other
        let sign = match self.opts.kind {
            Kind::Contracting => -1.0,
            Kind::Expanding => 1.0,
        };
        for x in &mut u {
            *x *= sign * k;
        }
        let strains = self.fem.strains(&u);
        let strains = match self.opts.strain_radius {
            Some(r) if r > 0.0 => self.averaged(&strains, r),
            _ => strains,
        };
        let (mut s_max, mut arg) = (0.0, 0);
        for (e, st) in strains.iter().enumerate() {
            let s = max_abs_principal(*st);
            if s > s_max {
                s_max = s;
                arg = e;
            }
        }
        Ok(PairData {
            pair: v,
            rest_separation: self.rest_separation[v],
            stiffness: k,
            strain_per_compression: s_max,
            limit_compression: self.elastic_limit / s_max,
            u_unit: u,
            s_max_element: arg,
        })
    }

    /// Area-weighted average strain over the elements whose centroids lie
    /// within r of each element's centroid.
    pub fn averaged(&self, strains: &[[f64; 3]], r: f64) -> Vec<[f64; 3]> {
        let els = &self.fem.elements;
        let cen: Vec<P2> = els
            .iter()
            .map(|e| {
                let p = e.nodes.map(|n| self.mesh.nodes[n]);
                [
                    (p[0][0] + p[1][0] + p[2][0]) / 3.0,
                    (p[0][1] + p[1][1] + p[2][1]) / 3.0,
                ]
            })
            .collect();
        // Cells of side r from the first centroid, but never finer than a
        // millionth of the part: a tiny radius (1e-320) would give cell
        // indices that overflow.
        let side = r.max(1e-6 * crate::geom::bbox_diag(&cen));
        let o = cen.first().copied().unwrap_or([0.0, 0.0]);
        let cell = |p: P2| {
            let c = |k: usize| ((p[k] - o[k]) / side).floor() as i64;
            (c(0), c(1))
        };
        let mut grid: std::collections::HashMap<(i64, i64), Vec<usize>> =
            std::collections::HashMap::new();
        for (e, c) in cen.iter().enumerate() {
            grid.entry(cell(*c)).or_default().push(e);
        }
        let r2 = r * r;
        cen.iter()
            .map(|c| {
                let (cx, cy) = cell(*c);
                let (mut acc, mut w) = ([0.0; 3], 0.0);
                for gx in cx - 1..=cx + 1 {
                    for gy in cy - 1..=cy + 1 {
                        if let Some(list) = grid.get(&(gx, gy)) {
                            for &f in list {
                                let d = [cen[f][0] - c[0], cen[f][1] - c[1]];
                                if d[0] * d[0] + d[1] * d[1] <= r2 {
                                    let a = els[f].area;
                                    for q in 0..3 {
                                        acc[q] += a * strains[f][q];
                                    }
                                    w += a;
                                }
                            }
                        }
                    }
                }
                [acc[0] / w, acc[1] / w, acc[2] / w]
            })
            .collect()
    }
}
