//! The optimal jaw separation σ*: the plastic limit U_L, the quality
//! Q = min(U_A, U_L) along σ, its sampled and exact optimum for one pair,
//! and the certified all-pairs optimum.

use super::*;

impl Model {
    /// A lower bound on the largest strain per unit compression of pair v: the
    /// exact strain of the elements touching the two pads.
    pub fn s_max_lower_bound(&self, v: usize) -> f64 {
        if self.opts.strain_radius.is_some_and(|r| r > 0.0) {
            // averaged strain: no cheap bound from the contact elements
            return 0.0;
        }
        let p = self.p();
        let np = 2 * p;
        let (i, j) = (v / p, v % p);
        let b = self.pair_load(i, j);
        let mut best = 0.0f64;
        for &re in self.pad_elems[i].iter().chain(self.pad_elems[j].iter()) {
            let mut s = [0.0; 3];
            for &(a, c, val) in &b {
                let r = self.ring_strain[re * np + 2 * a + c];
                for q in 0..3 {
                    s[q] += val * r[q];
                }
            }
            best = best.max(self.stiffness[v] * max_abs_principal(s));
        }
        best
    }

    /// The optimal (pair, σ) over all admissible pairs (one of each mirror
    /// pair). Branch and bound: `samples` super-source bottleneck passes on a
    /// σ grid give, for every pair, a rigorous upper bound on max_σ Q (U_A and U
    /// are monotone in σ, so on a grid interval U_A ≤ B(left) − U(right), and
    /// U_A = 0 on intervals where the pair cannot be a strict local minimum;
    /// U_L is bounded with the strain lower bound of
    /// [`Model::s_max_lower_bound`]). In decreasing bound order each pair's
    /// bound is then refined by the kinetic sweep with that strain bound (no
    /// FEM solve); pairs still above the best are solved exactly (one FEM
    /// solve for the strain, a kinetic sweep for σ) until the best exact value
    /// beats every remaining bound (`certified`), or `max_exact` pairs were
    /// solved.
    pub fn optimum_all_pairs(
        &self,
        samples: usize,
        max_exact: usize,
        progress: impl FnMut(&str, usize, usize),
    ) -> AllPairs {
        self.optimum_all_pairs_except(samples, max_exact, &|_| false, progress)
    }

    /// [`Model::optimum_all_pairs`] over the admissible pairs `v` with
    /// `skip(v)` false. The skipped pairs are still D-space nodes: escape
    /// paths go through them; they are only not candidates for the optimum.
    pub fn optimum_all_pairs_except(
        &self,
        samples: usize,
        max_exact: usize,
        skip: &dyn Fn(usize) -> bool,
        mut progress: impl FnMut(&str, usize, usize),
    ) -> AllPairs {
        let p = self.p();
        let e_l = self.elastic_limit;
        let cands: Vec<usize> = (0..p * p)
            .filter(|&v| self.valid[v] && v / p < v % p && !skip(v))
            .collect();
        let c_ub: Vec<f64> = cands
            .iter()
            .map(|&v| {
                let s = self.s_max_lower_bound(v);
                if s > 0.0 { e_l / s } else { f64::INFINITY }
            })
            .collect();
        let n = samples.max(2);
        if cands.is_empty() {
            return AllPairs::default();
        }
        let Some(ub) = self.sampled_bounds(&cands, &c_ub, n, &mut progress) else {
            return AllPairs::default();
        };
        let mut order: Vec<usize> = (0..cands.len()).collect();
        order.sort_by(|&a, &b| {
            ub[b]
                .partial_cmp(&ub[a])
                .unwrap_or(std::cmp::Ordering::Equal)
        });
        let mut out = AllPairs {
            samples: n,
            pairs: cands.len(),
            ..AllPairs::default()
        };
        let mut best_q = 0.0f64;
        let mut certified = true;
        // largest sweep bound among the pairs it excluded
        let mut swept_bound = 0.0f64;
        for &x in &order {
            if ub[x] <= best_q * (1.0 + 1e-12) || ub[x] <= 0.0 {
                out.next_bound = ub[x];
                break;
            }
            let v = cands[x];
            if c_ub[x].is_finite() {
                // exact sweep with c_ub ≥ c_L in place of c_L: U_A is exact and
                // U_L, and the σ range, can only grow, so its optimum bounds the
                // pair's Q without the FEM solve for s_max
                let bound = PairData {
                    pair: v,
                    rest_separation: self.rest_separation[v],
                    stiffness: self.stiffness[v],
                    strain_per_compression: e_l / c_ub[x],
                    limit_compression: c_ub[x],
                    u_unit: Vec::new(),
                    s_max_element: 0,
                };
                let q = self.optimum_exact(&bound).quality;
                out.swept += 1;
                if q <= best_q * (1.0 + 1e-12) {
                    swept_bound = swept_bound.max(q);
                    continue;
                }
            }
            if out.exact_solved >= max_exact {
                certified = false;
                out.next_bound = ub[x];
                break;
            }
            progress("exact", out.exact_solved, max_exact.min(order.len()));
            let Ok(d) = self.pair_data(v) else { continue };
            let o = self.optimum_exact(&d);
            out.exact_solved += 1;
            if o.quality > best_q || out.best.is_none() {
                best_q = o.quality.max(best_q);
                out.best = Some((d, o));
            }
        }
        out.certified = certified;
        out.next_bound = out.next_bound.max(swept_bound);
        out
    }

    /// Upper bounds of Q for every candidate pair from `n` samples of the
    /// bottleneck energy over the common σ range (`c_ub`: upper bounds of
    /// the compression at the elastic limit); `None` when the range is not
    /// finite.
    fn sampled_bounds(
        &self,
        cands: &[usize],
        c_ub: &[f64],
        n: usize,
        progress: &mut impl FnMut(&str, usize, usize),
    ) -> Option<Vec<f64>> {
        let mut t_lo = f64::INFINITY;
        let mut t_hi = f64::NEG_INFINITY;
        for (x, &v) in cands.iter().enumerate() {
            let s0 = self.s0(v);
            let mut lo = s0 - c_ub[x];
            if self.opts.kind == Kind::Contracting {
                lo = lo.max(0.0);
            }
            t_lo = t_lo.min(lo);
            t_hi = t_hi.max(s0);
        }
        if !t_lo.is_finite() {
            return None;
        }
        let mut ub = vec![0.0f64; cands.len()];
        let delta = (t_hi - t_lo) / n as f64;
        for s in 0..n {
            progress("bounds", s, n);
            let (ta, tb) = (t_lo + s as f64 * delta, t_lo + (s + 1) as f64 * delta);
            let b = self.bottleneck_all_t(ta);
            for (x, &v) in cands.iter().enumerate() {
                let s0 = self.s0(v);
                let dlo = s0 - c_ub[x];
                if tb < dlo || ta >= s0 || !self.may_be_local_min(v, ta.max(dlo), tb.min(s0)) {
                    continue;
                }
                let ua = b[v] - self.energy_t(v, tb);
                let c = s0 - tb.min(s0);
                let ul = 0.5 * self.stiffness[v] * (c_ub[x] * c_ub[x] - c * c);
                ub[x] = ub[x].max(ua.min(ul));
            }
        }
        Some(ub)
    }

    /// Whether v can be a strict local minimum of U somewhere in [a, b]
    /// (b ≤ σ0'_v). On that interval g_v = √(2U_v) is linear and every
    /// neighbour's g_w is convex, so g_w − g_v is convex: a neighbour with
    /// U_w ≤ U_v at both ends has U_w ≤ U_v throughout, and v is no strict
    /// minimum anywhere in [a, b] (then U_A = 0 there).
    pub(super) fn may_be_local_min(&self, v: usize, a: f64, b: f64) -> bool {
        let mut nb = Vec::with_capacity(8);
        self.neighbours(v, &mut nb);
        let (ua, ub) = (self.energy_t(v, a), self.energy_t(v, b));
        !nb.iter()
            .any(|&w| self.energy_t(w, a) <= ua && self.energy_t(w, b) <= ub)
    }

    /// U_L at internal t for pair data d.
    pub fn u_l_t(&self, d: &PairData, t: f64) -> f64 {
        let c = self.s0(d.pair) - t;
        if c < -1e-300 || c > d.limit_compression {
            // beyond σ0 U_L is taken at the undeformed state; below σ_L it is 0
            if c > d.limit_compression {
                return 0.0;
            }
            return 0.5 * d.stiffness * d.limit_compression * d.limit_compression;
        }
        0.5 * d.stiffness * (d.limit_compression * d.limit_compression - c * c)
    }

    /// U_A, U_L and Q at separation σ for pair d.
    pub fn at(&self, d: &PairData, sigma: f64) -> AtSigma {
        let t = self.to_t(sigma);
        let c = self.s0(d.pair) - t;
        let u_a = self.u_a_t(d.pair, t);
        let u_l = self.u_l_t(d, t);
        let q = if c < 0.0 || c > d.limit_compression {
            0.0
        } else {
            u_a.min(u_l)
        };
        AtSigma {
            sigma,
            escape_energy: u_a,
            limit_energy: u_l,
            quality: q,
        }
    }

    /// The internal t range [t_lo, t_hi] over which Q is maximized for pair d.
    pub fn t_range(&self, d: &PairData) -> (f64, f64) {
        let hi = self.s0(d.pair);
        let mut lo = hi - d.limit_compression;
        if self.opts.kind == Kind::Contracting {
            lo = lo.max(0.0);
        }
        (lo, hi)
    }

    /// Samples of (σ, U_A, U_L, Q) at n evenly spaced separations in the range.
    pub fn curve(&self, d: &PairData, n: usize) -> Vec<AtSigma> {
        let (lo, hi) = self.t_range(d);
        let n = n.max(2);
        (0..n)
            .map(|s| {
                let t = lo + (hi - lo) * s as f64 / (n - 1) as f64;
                self.at(d, self.to_sigma(t))
            })
            .collect()
    }

    /// Sampled optimum over `n` evenly spaced separations (spacing Δ), with the
    /// paper's error bound Δ·max_v(σ0_v k_v) and the tighter Δ·max_v k_v(σ0'_v − t_lo)₊.
    pub fn optimum_sampled(&self, d: &PairData, n: usize) -> (Optimum, f64, f64, f64) {
        let c = self.curve(d, n);
        let (lo, hi) = self.t_range(d);
        let delta = (hi - lo) / (n.max(2) - 1) as f64;
        let best = c
            .iter()
            .copied()
            .fold(None::<AtSigma>, |b, x| match b {
                Some(b) if b.quality >= x.quality => Some(b),
                _ => Some(x),
            })
            .unwrap_or(AtSigma {
                sigma: self.to_sigma(hi),
                escape_energy: 0.0,
                limit_energy: 0.0,
                quality: 0.0,
            });
        let (mut lp, mut lt) = (0.0f64, 0.0f64);
        for v in 0..self.valid.len() {
            if self.valid[v] {
                lp = lp.max(self.rest_separation[v] * self.stiffness[v]);
                lt = lt.max(self.stiffness[v] * (self.s0(v) - lo).max(0.0));
            }
        }
        let lt = lt.max(d.stiffness * d.limit_compression);
        (
            Optimum {
                sigma: best.sigma,
                quality: best.quality,
                escape_energy: best.escape_energy,
                limit_energy: best.limit_energy,
                evaluations: n,
            },
            delta,
            delta * lp,
            delta * lt,
        )
    }

    /// Exact optimum of Q over σ for pair d by a kinetic sweep over the
    /// piecewise-quadratic pieces of U_A (ALGORITHMS.md §6.7, §8.1.3).
    pub fn optimum_exact(&self, d: &PairData) -> Optimum {
        let (lo, hi) = self.t_range(d);
        let v0 = d.pair;
        let b0 = self.stiffness[v0].sqrt();
        let a0 = b0 * self.s0(v0);
        let kc = d.stiffness * d.limit_compression * d.limit_compression;
        let q_at = |t: f64, line: (f64, f64), local: bool| -> (f64, f64, f64) {
            let g = (line.0 - line.1 * t).max(0.0);
            let g0 = (a0 - b0 * t).max(0.0);
            let ua = if local {
                (0.5 * g * g - 0.5 * g0 * g0).max(0.0)
            } else {
                0.0
            };
            let c = self.s0(v0) - t;
            let ul = (0.5 * (kc - d.stiffness * c * c)).max(0.0);
            (ua.min(ul), ua, ul)
        };
        let mut best = Optimum {
            sigma: self.to_sigma(hi),
            quality: 0.0,
            escape_energy: 0.0,
            limit_energy: self.u_l_t(d, hi),
            evaluations: 0,
        };
        let mut t = lo;
        let mut nbr = Vec::new();
        let mut ws = SweepWork::default();
        self.neighbours(v0, &mut nbr);
        let scale = 1e-12 * (1.0 + hi.abs() + lo.abs());
        let mut pieces = 0usize;
        while t < hi {
            pieces += 1;
            let Some(step) = self.sweep_step(v0, t, true, &mut ws) else {
                // caged until the next vertex is released: U_A = ∞, Q = U_L,
                // largest at the end of the stretch
                let tn = self.next_release(t, hi, scale);
                let ul = self.u_l_t(d, tn);
                if ul > best.quality {
                    best = Optimum {
                        sigma: self.to_sigma(tn),
                        quality: ul,
                        escape_energy: f64::INFINITY,
                        limit_energy: ul,
                        evaluations: 0,
                    };
                }
                t = tn;
                continue;
            };
            let (a, b) = step.line;
            let tn = self.piece_end(&step, &nbr, (a0, b0), t, hi, scale);
            let mid = 0.5 * (t + tn);
            let local = self.strict_local_min_t(v0, mid);
            // candidates on [t, tn]
            let mut cands = vec![t, tn];
            let (ks, k0) = (b * b, b0 * b0);
            if (ks - k0).abs() > 0.0 {
                cands.push((ks * (a / b) - k0 * (a0 / b0)) / (ks - k0));
            }
            if b > 0.0 {
                cands.push((a - (k0).sqrt() * d.limit_compression) / b);
            }
            for &c in &cands {
                if c >= t && c <= tn {
                    let (q, ua, ul) = q_at(c, step.line, local);
                    if q > best.quality {
                        best = Optimum {
                            sigma: self.to_sigma(c),
                            quality: q,
                            escape_energy: ua,
                            limit_energy: ul,
                            evaluations: 0,
                        };
                    }
                }
            }
            t = tn;
        }
        best.evaluations = pieces;
        best
    }
    /// The first separation parameter after `t` (by more than `scale`) where
    /// a valid vertex is released, or `hi`.
    fn next_release(&self, t: f64, hi: f64, scale: f64) -> f64 {
        let mut tn = hi;
        for v in 0..self.valid.len() {
            let s = self.s0(v);
            if self.valid[v] && s > t + scale && s < tn {
                tn = s;
            }
        }
        tn
    }

    /// Where the sweep's current piece ends: the first t after `t` where a
    /// path or boundary line crosses the critical line in the bad
    /// direction, a vertex of the cut set or a neighbour is released, or a
    /// neighbour's line crosses line 0 (`line0` = (a0, b0)); at most `hi`.
    fn piece_end(
        &self,
        step: &Step,
        nbr: &[usize],
        (a0, b0): (f64, f64),
        t: f64,
        hi: f64,
        scale: f64,
    ) -> f64 {
        let (a, b) = step.line;
        let cross_after = |w: usize, rising: bool| -> Option<f64> {
            // when does line w cross the critical line after t, in the bad direction?
            let bw = self.stiffness[w].sqrt();
            let aw = bw * self.s0(w);
            let db = bw - b;
            if rising && db >= 0.0 || !rising && db <= 0.0 {
                return None;
            }
            let x = (aw - a) / db;
            (x > t + scale).then_some(x)
        };
        let mut tn = hi;
        for &w in &step.path {
            if w != step.critical
                && let Some(x) = cross_after(w, true)
            {
                tn = tn.min(x);
            }
        }
        for &w in &step.boundary {
            if w != step.critical
                && let Some(x) = cross_after(w, false)
            {
                tn = tn.min(x);
            }
        }
        for &w in &step.cset {
            let s = self.s0(w);
            if s > t + scale {
                tn = tn.min(s);
            }
        }
        for &w in nbr {
            // local-minimum status of v0 changes where a neighbour crosses line 0
            let bw = self.stiffness[w].sqrt();
            let aw = bw * self.s0(w);
            if (bw - b0).abs() > 0.0 {
                let x = (aw - a0) / (bw - b0);
                if x > t + scale {
                    tn = tn.min(x);
                }
            }
            let s = self.s0(w);
            if s > t + scale {
                tn = tn.min(s);
            }
        }
        tn.min(hi).max(t + scale)
    }
}
