//! Closed smooth parametric boundaries B(u), u ∈ [0, 2π): ellipse,
//! superellipse, Fourier series in x and y, polar Fourier series r(u), and the
//! closed periodic cubic spline through given points.
//!
//! Every curve gives B(u) and B'(u) analytically (B''(u) where it exists), and
//! an **enclosure**: boxes containing B(U) and the tangent over a whole
//! parameter interval U, the ingredient of the certified regions
//! (ALGORITHMS.md §8.3). [`Boundary`] adds the orientation (signed area) so
//! that [`Boundary::normal`] always points into the part.

use crate::geom::interval::{I, IVec, cos_i, sin_i};
use std::f64::consts::TAU;

/// A closed parametric curve with period 2π.
pub trait Curve: std::fmt::Debug + Send + Sync {
    /// B(u).
    fn point(&self, u: f64) -> [f64; 2];
    /// B'(u) (may be infinite where the parameterization is singular, as for
    /// a superellipse at its axis points).
    fn d1(&self, u: f64) -> [f64; 2];
    /// B''(u), where the form has one everywhere.
    fn d2(&self, u: f64) -> Option<[f64; 2]>;
    /// A positive multiple of B'(u), finite and non-zero everywhere (B'
    /// itself for regular parameterizations).
    fn tangent(&self, u: f64) -> [f64; 2] {
        self.d1(u)
    }
    /// Boxes containing {B(u)} and {tangent(u)} for u ∈ [lo, hi].
    fn enclose(&self, lo: f64, hi: f64) -> (IVec, IVec);
}

/// One harmonic r·cos(k u − φ).
#[derive(Clone, Copy, Debug)]
struct Harm {
    k: f64,
    r: f64,
    phi: f64,
}

impl Harm {
    fn new(k: usize, c: f64, s: f64) -> Harm {
        Harm {
            k: k as f64,
            r: c.hypot(s),
            phi: s.atan2(c),
        }
    }
    fn arg(&self, u: f64) -> f64 {
        self.k * u - self.phi
    }
}

/// c0 + Σ r_k cos(k u − φ_k): value and derivatives, pointwise and over intervals.
#[derive(Clone, Debug)]
struct Series {
    c0: f64,
    h: Vec<Harm>,
}

impl Series {
    fn new(c0: f64, cos: &[f64], sin: &[f64]) -> Series {
        let n = cos.len().max(sin.len());
        let h = (0..n)
            .map(|i| {
                Harm::new(
                    i + 1,
                    cos.get(i).copied().unwrap_or(0.0),
                    sin.get(i).copied().unwrap_or(0.0),
                )
            })
            .filter(|h| h.r > 0.0)
            .collect();
        Series { c0, h }
    }
    fn v(&self, u: f64) -> f64 {
        self.c0 + self.h.iter().map(|h| h.r * h.arg(u).cos()).sum::<f64>()
    }
    fn d1(&self, u: f64) -> f64 {
        -self
            .h
            .iter()
            .map(|h| h.k * h.r * h.arg(u).sin())
            .sum::<f64>()
    }
    fn d2(&self, u: f64) -> f64 {
        -self
            .h
            .iter()
            .map(|h| h.k * h.k * h.r * h.arg(u).cos())
            .sum::<f64>()
    }
    fn v_i(&self, lo: f64, hi: f64) -> I {
        self.h.iter().fold(I::point(self.c0), |acc, h| {
            acc + cos_i(h.k * lo - h.phi, h.k * hi - h.phi).scale(h.r)
        })
    }
    fn d1_i(&self, lo: f64, hi: f64) -> I {
        self.h.iter().fold(I::point(0.0), |acc, h| {
            acc + sin_i(h.k * lo - h.phi, h.k * hi - h.phi).scale(-h.k * h.r)
        })
    }
    fn d2_i(&self, lo: f64, hi: f64) -> I {
        self.h.iter().fold(I::point(0.0), |acc, h| {
            acc + cos_i(h.k * lo - h.phi, h.k * hi - h.phi).scale(-h.k * h.k * h.r)
        })
    }
    /// Σ k^p r_k: a global bound on |d^p/du^p (v − c0)|.
    fn bound(&self, p: i32) -> f64 {
        self.h.iter().map(|h| h.k.powi(p) * h.r).sum()
    }
}

/// Mean-value tightening: f(U) ⊂ f(m) + f'(U)·(U − m).
fn mean_value(naive: IVec, at_mid: [f64; 2], deriv: IVec, lo: f64, hi: f64) -> IVec {
    let m = 0.5 * (lo + hi);
    let r = I::new(lo - m, hi - m);
    IVec::point(at_mid).plus(deriv.times(r)).meet(naive)
}

/// B(u) = (x(u), y(u)) with x, y finite Fourier series (the ellipse is the
/// one-harmonic case).
#[derive(Clone, Debug)]
pub struct Fourier {
    x: Series,
    y: Series,
}

impl Fourier {
    /// x(u) = x0 + Σ_k (x_cos[k−1] cos ku + x_sin[k−1] sin ku), y likewise.
    pub fn new(
        x0: f64,
        y0: f64,
        x_cos: &[f64],
        x_sin: &[f64],
        y_cos: &[f64],
        y_sin: &[f64],
    ) -> Self {
        Fourier {
            x: Series::new(x0, x_cos, x_sin),
            y: Series::new(y0, y_cos, y_sin),
        }
    }
    /// The ellipse (cx + a cos u, cy + b sin u).
    pub fn ellipse(a: f64, b: f64, center: [f64; 2]) -> Self {
        Self::new(center[0], center[1], &[a], &[], &[], &[b])
    }
    /// Number of harmonics with a non-zero coefficient (x and y together).
    pub fn terms(&self) -> usize {
        self.x.h.len() + self.y.h.len()
    }
    /// Global bound on |B''|.
    pub fn d2_bound(&self) -> f64 {
        self.x.bound(2).hypot(self.y.bound(2))
    }
}

impl Curve for Fourier {
    fn point(&self, u: f64) -> [f64; 2] {
        [self.x.v(u), self.y.v(u)]
    }
    fn d1(&self, u: f64) -> [f64; 2] {
        [self.x.d1(u), self.y.d1(u)]
    }
    fn d2(&self, u: f64) -> Option<[f64; 2]> {
        Some([self.x.d2(u), self.y.d2(u)])
    }
    fn enclose(&self, lo: f64, hi: f64) -> (IVec, IVec) {
        let p = IVec {
            x: self.x.v_i(lo, hi),
            y: self.y.v_i(lo, hi),
        };
        let t = IVec {
            x: self.x.d1_i(lo, hi),
            y: self.y.d1_i(lo, hi),
        };
        let t2 = IVec {
            x: self.x.d2_i(lo, hi),
            y: self.y.d2_i(lo, hi),
        };
        let m = 0.5 * (lo + hi);
        let p = mean_value(p, self.point(m), t, lo, hi);
        let t = mean_value(t, self.d1(m), t2, lo, hi);
        (p, t)
    }
}

/// B(u) = c + r(u)(cos u, sin u) with r a Fourier series.
#[derive(Clone, Debug)]
pub struct PolarFourier {
    r: Series,
    center: [f64; 2],
}

impl PolarFourier {
    /// r(u) = r0 + Σ_k (cos[k−1] cos ku + sin[k−1] sin ku).
    pub fn new(r0: f64, cos: &[f64], sin: &[f64], center: [f64; 2]) -> Self {
        PolarFourier {
            r: Series::new(r0, cos, sin),
            center,
        }
    }
    /// A lower bound on min r(u) (positive for a star-shaped curve).
    pub fn r_min_bound(&self) -> f64 {
        self.r.c0 - self.r.bound(0)
    }
    /// The minimum of r over a dense sample.
    pub fn r_min_sampled(&self) -> f64 {
        (0..4096)
            .map(|i| self.r.v(TAU * i as f64 / 4096.0))
            .fold(f64::INFINITY, f64::min)
    }
}

impl Curve for PolarFourier {
    fn point(&self, u: f64) -> [f64; 2] {
        let r = self.r.v(u);
        [self.center[0] + r * u.cos(), self.center[1] + r * u.sin()]
    }
    fn d1(&self, u: f64) -> [f64; 2] {
        let (r, r1) = (self.r.v(u), self.r.d1(u));
        let (c, s) = (u.cos(), u.sin());
        [r1 * c - r * s, r1 * s + r * c]
    }
    fn d2(&self, u: f64) -> Option<[f64; 2]> {
        let (r, r1, r2) = (self.r.v(u), self.r.d1(u), self.r.d2(u));
        let (c, s) = (u.cos(), u.sin());
        Some([r2 * c - 2.0 * r1 * s - r * c, r2 * s + 2.0 * r1 * c - r * s])
    }
    fn enclose(&self, lo: f64, hi: f64) -> (IVec, IVec) {
        let (r, r1, r2) = (self.r.v_i(lo, hi), self.r.d1_i(lo, hi), self.r.d2_i(lo, hi));
        let (c, s) = (cos_i(lo, hi), sin_i(lo, hi));
        let p = IVec {
            x: (r * c).shift(self.center[0]),
            y: (r * s).shift(self.center[1]),
        };
        let t = IVec {
            x: r1 * c - r * s,
            y: r1 * s + r * c,
        };
        let two = I::point(2.0);
        let t2 = IVec {
            x: r2 * c - two * r1 * s - r * c,
            y: r2 * s + two * r1 * c - r * s,
        };
        let m = 0.5 * (lo + hi);
        let p = mean_value(p, self.point(m), t, lo, hi);
        let t = mean_value(t, self.d1(m), t2, lo, hi);
        (p, t)
    }
}

/// The superellipse |x/a|^n + |y/b|^n = 1:
/// B(u) = c + (a sgn(cos u)|cos u|^{2/n}, b sgn(sin u)|sin u|^{2/n}), n > 1.
///
/// B' is singular at the axis points when n ≠ 2; [`Curve::tangent`] is the
/// regular direction (−a sgn(s)|s|^{2−2/n}, b sgn(c)|c|^{2−2/n}), B' times
/// the positive factor |cos u sin u|^{1−2/n} n/2.
#[derive(Clone, Debug)]
pub struct Superellipse {
    a: f64,
    b: f64,
    p: f64,
    center: [f64; 2],
}

fn spow(x: f64, e: f64) -> f64 {
    x.signum() * x.abs().powf(e)
}

impl Superellipse {
    /// Exponent n > 1.
    pub fn new(a: f64, b: f64, n: f64, center: [f64; 2]) -> Self {
        Superellipse {
            a,
            b,
            p: 2.0 / n,
            center,
        }
    }
}

impl Curve for Superellipse {
    fn point(&self, u: f64) -> [f64; 2] {
        [
            self.center[0] + self.a * spow(u.cos(), self.p),
            self.center[1] + self.b * spow(u.sin(), self.p),
        ]
    }
    fn d1(&self, u: f64) -> [f64; 2] {
        let (c, s) = (u.cos(), u.sin());
        let p = self.p;
        [
            -self.a * p * c.abs().powf(p - 1.0) * s,
            self.b * p * s.abs().powf(p - 1.0) * c,
        ]
    }
    fn d2(&self, _u: f64) -> Option<[f64; 2]> {
        None
    }
    fn tangent(&self, u: f64) -> [f64; 2] {
        let q = 2.0 - self.p;
        [-self.a * spow(u.sin(), q), self.b * spow(u.cos(), q)]
    }
    fn enclose(&self, lo: f64, hi: f64) -> (IVec, IVec) {
        // Each component is a non-decreasing function of cos u or sin u.
        let (c, s) = (cos_i(lo, hi), sin_i(lo, hi));
        let (p, q) = (self.p, 2.0 - self.p);
        let pt = IVec {
            x: c.monotone(|x| spow(x, p))
                .scale(self.a)
                .shift(self.center[0]),
            y: s.monotone(|x| spow(x, p))
                .scale(self.b)
                .shift(self.center[1]),
        };
        let t = IVec {
            x: s.monotone(|x| spow(x, q)).scale(-self.a),
            y: c.monotone(|x| spow(x, q)).scale(self.b),
        };
        (pt, t)
    }
}

/// The closed periodic cubic spline through given points, chord-length
/// parameterized and scaled to u ∈ [0, 2π) (point m at u_m).
#[derive(Clone, Debug)]
pub struct Spline {
    knots: Vec<f64>,
    /// Per piece: x and y cubic coefficients in s = u − u_m.
    coef: Vec<[[f64; 4]; 2]>,
}

/// Solves the cyclic tridiagonal system with sub/diag/super a, b, c (a[0]
/// couples to the last unknown, c[n−1] to the first) by Sherman–Morrison.
fn cyclic_solve(a: &[f64], b: &[f64], c: &[f64], r: &[f64]) -> Vec<f64> {
    let n = b.len();
    let thomas = |bb: &[f64], rr: &[f64]| -> Vec<f64> {
        let mut cp = vec![0.0; n];
        let mut dp = vec![0.0; n];
        cp[0] = c[0] / bb[0];
        dp[0] = rr[0] / bb[0];
        for i in 1..n {
            let den = bb[i] - a[i] * cp[i - 1];
            cp[i] = c[i] / den;
            dp[i] = (rr[i] - a[i] * dp[i - 1]) / den;
        }
        let mut x = vec![0.0; n];
        x[n - 1] = dp[n - 1];
        for i in (0..n - 1).rev() {
            x[i] = dp[i] - cp[i] * x[i + 1];
        }
        x
    };
    let gamma = -b[0];
    let mut bb = b.to_vec();
    bb[0] -= gamma;
    bb[n - 1] -= c[n - 1] * a[0] / gamma;
    let x = thomas(&bb, r);
    let mut uvec = vec![0.0; n];
    uvec[0] = gamma;
    uvec[n - 1] = c[n - 1];
    let z = thomas(&bb, &uvec);
    let fact = (x[0] + a[0] * x[n - 1] / gamma) / (1.0 + z[0] + a[0] * z[n - 1] / gamma);
    x.iter()
        .zip(z.iter())
        .map(|(xi, zi)| xi - fact * zi)
        .collect()
}

impl Spline {
    /// At least 4 points, no two consecutive ones equal (the closing segment
    /// from the last point back to the first is implied).
    pub fn new(points: &[[f64; 2]]) -> Result<Self, String> {
        let n = points.len();
        if n < 4 {
            return Err("a closed spline needs at least 4 points".into());
        }
        let mut chord = Vec::with_capacity(n);
        for m in 0..n {
            let (p, q) = (points[m], points[(m + 1) % n]);
            let d = (q[0] - p[0]).hypot(q[1] - p[1]);
            if !(d > 0.0) || !d.is_finite() {
                return Err(format!(
                    "points {m} and {} coincide or are not finite",
                    (m + 1) % n
                ));
            }
            chord.push(d);
        }
        let total: f64 = chord.iter().sum();
        let h: Vec<f64> = chord.iter().map(|d| d / total * TAU).collect();
        let mut knots = vec![0.0; n + 1];
        for m in 0..n {
            knots[m + 1] = knots[m] + h[m];
        }
        knots[n] = TAU;
        let mut coef = vec![[[0.0; 4]; 2]; n];
        for dim in 0..2 {
            let y: Vec<f64> = points.iter().map(|p| p[dim]).collect();
            // h_{m−1} M_{m−1} + 2(h_{m−1} + h_m) M_m + h_m M_{m+1} = 6(Δ_m − Δ_{m−1}).
            let mut a = vec![0.0; n];
            let mut b = vec![0.0; n];
            let mut c = vec![0.0; n];
            let mut r = vec![0.0; n];
            for m in 0..n {
                let hp = h[(m + n - 1) % n];
                let hm = h[m];
                a[m] = hp;
                b[m] = 2.0 * (hp + hm);
                c[m] = hm;
                let dn = (y[(m + 1) % n] - y[m]) / hm;
                let dp = (y[m] - y[(m + n - 1) % n]) / hp;
                r[m] = 6.0 * (dn - dp);
            }
            let mm = cyclic_solve(&a, &b, &c, &r);
            for m in 0..n {
                let hm = h[m];
                let (m0, m1) = (mm[m], mm[(m + 1) % n]);
                let (y0, y1) = (y[m], y[(m + 1) % n]);
                coef[m][dim] = [
                    y0,
                    (y1 - y0) / hm - hm * (2.0 * m0 + m1) / 6.0,
                    m0 / 2.0,
                    (m1 - m0) / (6.0 * hm),
                ];
            }
        }
        Ok(Spline { knots, coef })
    }

    /// The parameter u_m of the m-th given point.
    pub fn knot(&self, m: usize) -> Option<f64> {
        self.knots.get(m).copied()
    }

    fn locate(&self, u: f64) -> (usize, f64) {
        let w = u.rem_euclid(TAU);
        let n = self.coef.len();
        let m = match self.knots.binary_search_by(|k| k.total_cmp(&w)) {
            Ok(i) => i.min(n - 1),
            Err(i) => i.saturating_sub(1).min(n - 1),
        };
        (m, w - self.knots[m])
    }

    fn eval(&self, u: f64, der: usize) -> [f64; 2] {
        let (m, s) = self.locate(u);
        let f = |c: &[f64; 4]| match der {
            0 => c[0] + s * (c[1] + s * (c[2] + s * c[3])),
            1 => c[1] + s * (2.0 * c[2] + 3.0 * s * c[3]),
            _ => 2.0 * c[2] + 6.0 * s * c[3],
        };
        [f(&self.coef[m][0]), f(&self.coef[m][1])]
    }
}

/// Exact-power enclosure of a cubic in s over [s0 − r, s0 + r] (Taylor at s0).
fn cubic_i(c: &[f64; 4], s0: f64, r: f64, der: usize) -> I {
    // Coefficients of the der-th derivative.
    let d: [f64; 4] = match der {
        0 => *c,
        1 => [c[1], 2.0 * c[2], 3.0 * c[3], 0.0],
        _ => [2.0 * c[2], 6.0 * c[3], 0.0, 0.0],
    };
    let v = d[0] + s0 * (d[1] + s0 * (d[2] + s0 * d[3]));
    let v1 = d[1] + s0 * (2.0 * d[2] + 3.0 * s0 * d[3]);
    let v2 = d[2] + 3.0 * s0 * d[3];
    let v3 = d[3];
    let t = I::new(-r, r);
    let t2 = I::new(0.0, r * r);
    let t3 = I::new(-r * r * r, r * r * r);
    I::point(v) + t.scale(v1) + t2.scale(v2) + t3.scale(v3)
}

impl Curve for Spline {
    fn point(&self, u: f64) -> [f64; 2] {
        self.eval(u, 0)
    }
    fn d1(&self, u: f64) -> [f64; 2] {
        self.eval(u, 1)
    }
    fn d2(&self, u: f64) -> Option<[f64; 2]> {
        Some(self.eval(u, 2))
    }
    fn enclose(&self, lo: f64, hi: f64) -> (IVec, IVec) {
        if hi - lo >= TAU {
            return self.enclose(0.0, TAU - 1e-12);
        }
        let base = (lo / TAU).floor() * TAU;
        let (mut a, b) = (lo - base, hi - base);
        let mut acc: Option<(IVec, IVec)> = None;
        let n = self.coef.len();
        while a < b {
            let wrap = (a / TAU).floor();
            let w = a - wrap * TAU;
            let (m, _) = self.locate(w);
            let piece_end = self.knots[m + 1] + wrap * TAU;
            let end = piece_end.min(b);
            let (s_lo, s_hi) = (
                a - wrap * TAU - self.knots[m],
                end - wrap * TAU - self.knots[m],
            );
            let s0 = 0.5 * (s_lo + s_hi);
            let r = 0.5 * (s_hi - s_lo).max(0.0);
            let c = &self.coef[m.min(n - 1)];
            let p = IVec {
                x: cubic_i(&c[0], s0, r, 0),
                y: cubic_i(&c[1], s0, r, 0),
            };
            let t = IVec {
                x: cubic_i(&c[0], s0, r, 1),
                y: cubic_i(&c[1], s0, r, 1),
            };
            acc = Some(match acc {
                None => (p, t),
                Some((p0, t0)) => (p0.join(p), t0.join(t)),
            });
            if end <= a {
                break;
            }
            a = end;
        }
        acc.unwrap_or_else(|| (IVec::point(self.point(lo)), IVec::point(self.d1(lo))))
    }
}

/// A closed curve with its orientation: normals point into the part.
#[derive(Debug)]
pub struct Boundary {
    curve: Box<dyn Curve>,
    /// +1 when B runs counter-clockwise (interior on the left), −1 otherwise.
    pub orientation: f64,
    /// Enclosed area (> 0).
    pub area: f64,
    /// Scale of the curve: the radius of its bounding circle about the origin.
    pub size: f64,
}

impl Boundary {
    /// Wraps a curve, finding its orientation from the signed area.
    pub fn new(curve: Box<dyn Curve>) -> Result<Self, String> {
        let n = 4096;
        let pts: Vec<[f64; 2]> = (0..n)
            .map(|i| curve.point(TAU * i as f64 / n as f64))
            .collect();
        if pts.iter().any(|p| !(p[0].is_finite() && p[1].is_finite())) {
            return Err("the curve has non-finite points".into());
        }
        let mut a2 = 0.0;
        for i in 0..n {
            let (p, q) = (pts[i], pts[(i + 1) % n]);
            a2 += p[0] * q[1] - p[1] * q[0];
        }
        if let Err(crate::geom::PolygonError::SelfIntersecting { edges, .. }) =
            crate::geom::validate_polygon(&pts, &[])
        {
            let u = |k: usize| TAU * k as f64 / n as f64;
            return Err(format!(
                "the curve crosses itself between u = {:.6} and u = {:.6} (a part's boundary is a simple closed curve)",
                u(edges[0].0),
                u(edges[1].0)
            ));
        }
        let size = pts.iter().map(|p| p[0].hypot(p[1])).fold(0.0, f64::max);
        let area = 0.5 * a2;
        if !(area.abs() > 1e-9 * size * size) {
            return Err("the curve encloses no area".into());
        }
        for i in 0..n {
            let t = curve.tangent(TAU * i as f64 / n as f64);
            if !(t[0].hypot(t[1]) > 0.0) || !t[0].is_finite() || !t[1].is_finite() {
                return Err(format!(
                    "the curve is not regular (zero or infinite tangent) near u = {:.6}",
                    TAU * i as f64 / n as f64
                ));
            }
        }
        Ok(Boundary {
            curve,
            orientation: area.signum(),
            area: area.abs(),
            size,
        })
    }
    /// The curve itself.
    pub fn curve(&self) -> &dyn Curve {
        self.curve.as_ref()
    }
    /// B(u).
    pub fn point(&self, u: f64) -> [f64; 2] {
        self.curve.point(u)
    }
    /// A positive multiple of B'(u).
    pub fn tangent(&self, u: f64) -> [f64; 2] {
        self.curve.tangent(u)
    }
    /// An inward normal, not normalized (a positive multiple of the unit one).
    pub fn normal_raw(&self, u: f64) -> [f64; 2] {
        let t = self.curve.tangent(u);
        [-self.orientation * t[1], self.orientation * t[0]]
    }
    /// The inward unit normal f(u).
    pub fn normal(&self, u: f64) -> [f64; 2] {
        let n = self.normal_raw(u);
        let l = n[0].hypot(n[1]);
        [n[0] / l, n[1] / l]
    }
    /// The angle θ(u) of the inward normal, in (−π, π].
    pub fn theta(&self, u: f64) -> f64 {
        let n = self.normal_raw(u);
        n[1].atan2(n[0])
    }
    /// Signed curvature with respect to the part: > 0 where the boundary is
    /// locally convex, < 0 where concave (`None` when B'' is not available).
    pub fn curvature(&self, u: f64) -> Option<f64> {
        let d1 = self.curve.d1(u);
        let d2 = self.curve.d2(u)?;
        let l = d1[0].hypot(d1[1]);
        Some(self.orientation * (d1[0] * d2[1] - d1[1] * d2[0]) / (l * l * l))
    }
    /// Boxes containing B(U) and the raw inward normal over U = [lo, hi].
    pub fn enclose(&self, lo: f64, hi: f64) -> (IVec, IVec) {
        let (p, t) = self.curve.enclose(lo, hi);
        let n = t.rot90();
        (
            p,
            if self.orientation > 0.0 {
                n
            } else {
                n.scale(-1.0)
            },
        )
    }
    /// Arc length of B over [lo, hi] (polyline with ≥ 256 segments per radian).
    pub fn arc_length(&self, lo: f64, hi: f64) -> f64 {
        let n = (((hi - lo).abs() * 256.0).ceil() as usize).clamp(16, 1 << 20);
        let mut s = 0.0;
        let mut prev = self.point(lo);
        for i in 1..=n {
            let p = self.point(lo + (hi - lo) * i as f64 / n as f64);
            s += (p[0] - prev[0]).hypot(p[1] - prev[1]);
            prev = p;
        }
        s
    }
    /// Whether the boundary is convex (curvature ≥ 0 on a dense sample; curves
    /// without B'' (superellipses with n > 1) are convex by construction).
    pub fn is_convex(&self) -> bool {
        (0..2048).all(|i| {
            self.curvature(TAU * (i as f64 + 0.37) / 2048.0)
                .is_none_or(|k| k > -1e-12)
        })
    }
}

/// Angle of the vector in (−π, π].
pub fn angle(v: [f64; 2]) -> f64 {
    v[1].atan2(v[0])
}

/// Reduces to [0, 2π).
pub fn wrap(u: f64) -> f64 {
    let w = u.rem_euclid(TAU);
    if w >= TAU { 0.0 } else { w }
}
