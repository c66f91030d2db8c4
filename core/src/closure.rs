//! Form closure and relative form closure (Xiong, Ding & Wang, Defs 3–4, Thms 1, 3, 4).
//!
//! With G the wrench matrix (n × m, rank r) and L\[G\] = span G:
//!
//! * **form closure**: the wrenches positively span Rⁿ (r = n and 0 ∈ int conv G);
//! * **relative form closure** in the r-dimensional subspace L\[G\]: they
//!   positively span L\[G\] (0 ∈ rint conv G), equivalently Gλ = 0 has a
//!   solution λ > 0 (Stiemke);
//! * **C-determinacy**: r = n, the locating equations Gᵀd = ε fix d.
//!
//! One LP decides both and measures how well: the **margin**
//!
//! > t* = max t  s.t.  Gλ = 0,  Σλ = 1,  λ ≥ t·1,
//!
//! posed in coordinates of L\[G\] (an orthonormal basis from a column-pivoted
//! QR). t* is invariant under any invertible linear map of wrench space (so
//! under rotating and translating the contacts and changing the torque scale)
//! and under relabelling. It is `None` when no λ ≥ 0 balances (0 ∉ conv G).
//!
//! When the grasp is not closed, the LP dual is the **escape twist**: a d ≠ 0
//! with `w_i·d ≥ 0` for every wrench, a motion that no contact resists (every
//! contact separates or slides). Both certificates are re-checked against the
//! original wrenches before they are returned.

use crate::inner::{SimplexFacets, SimplexGrasp};
use crate::linalg::{Qr, Span, dot};
use crate::lp::{Basis, Columns, MAX_ROWS, Outcome, minimize_from};
use crate::real::Tol;
use crate::wrench::{MAX_DIM, Wrenches};
use crate::{Error, Real};

/// The closure verdict.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Verdict {
    /// Form closure: the wrenches positively span the whole wrench space.
    Form,
    /// Relative form closure: they positively span their own span, of dimension `rank` < n.
    Relative {
        /// Dimension r of the subspace in which the part is restrained.
        rank: usize,
    },
    /// Not even relatively closed.
    NotClosed,
}

impl Verdict {
    /// The verdict of wrenches that positively span their span, of rank `r`
    /// in an `n`-dimensional wrench space: form closure when `r == n`.
    fn closed(r: usize, n: usize) -> Verdict {
        if r == n {
            Verdict::Form
        } else {
            Verdict::Relative { rank: r }
        }
    }
}

/// The result of [`closure`].
#[derive(Clone, Copy, Debug)]
pub struct Closure<T, const W: usize> {
    /// The verdict.
    pub verdict: Verdict,
    /// Wrench-space dimension n.
    pub dim: usize,
    /// Rank r of G.
    pub rank: usize,
    /// r = n: the part's position is determined by the contacts.
    pub c_determinate: bool,
    /// t*, or `None` when 0 ∉ conv G (no non-negative equilibrium exists).
    pub margin: Option<T>,
    /// The maximizing λ (Σλ = 1, Gλ = 0), one per wrench, when `margin` is `Some`.
    pub forces: Option<[T; W]>,
    /// A unit twist no contact resists, when the grasp is not form closed:
    /// in the span of G when not even relatively closed, in ker Gᵀ when
    /// relatively closed. Physical units: (v, ω) for contacts, d for raw wrenches.
    pub escape_twist: Option<[T; MAX_DIM]>,
}

impl<T, const W: usize> Closure<T, W> {
    /// `true` for form closure.
    pub fn is_form_closed(&self) -> bool {
        self.verdict == Verdict::Form
    }
    /// `true` for form or relative form closure.
    pub fn is_relatively_closed(&self) -> bool {
        self.verdict != Verdict::NotClosed
    }
}

/// G expressed in the first r basis vectors of a given span: column i is Q_rᵀ w_i.
pub(crate) fn projected<T: Real, const W: usize>(
    g: &Wrenches<T, W>,
    s: &Span<T>,
) -> [[T; MAX_DIM]; W] {
    let mut out = [[T::zero(); MAX_DIM]; W];
    for (o, w) in out.iter_mut().zip(g.columns().iter()) {
        *o = s.project(g.dim(), w);
    }
    out
}

/// The margin LP in standard form: columns μ_1..μ_m (λ = μ + t·1) and t.
struct MarginLp<'a, T> {
    /// The projected wrenches, rows already scaled by `row_scale`.
    gr: &'a [[T; MAX_DIM]],
    r: usize,
    row_scale: [T; MAX_DIM],
    /// Σ_i gr_i before the scaling, then times `row_scale`: the t column.
    sum: [T; MAX_DIM],
}

impl<'a, T: Real> MarginLp<'a, T> {
    /// The LP of the projected wrenches `gr` (rank r), each row scaled (in
    /// place) by the inverse of its largest entry.
    fn new(gr: &'a mut [[T; MAX_DIM]], r: usize) -> Self {
        let mut row_scale = [T::one(); MAX_DIM];
        let mut sum = [T::zero(); MAX_DIM];
        for (k, rs) in row_scale.iter_mut().enumerate().take(r) {
            let mut mx = T::zero();
            for c in gr.iter() {
                let v = c.get(k).copied().unwrap_or(T::zero());
                mx = mx.max_num(v.abs());
                if let Some(sk) = sum.get_mut(k) {
                    *sk += v;
                }
            }
            if mx > T::zero() {
                *rs = T::one() / mx;
            }
        }
        for c in gr.iter_mut() {
            for (x, s) in c.iter_mut().zip(row_scale.iter()).take(r) {
                *x *= *s;
            }
        }
        for (x, s) in sum.iter_mut().zip(row_scale.iter()).take(r) {
            *x *= *s;
        }
        MarginLp {
            gr,
            r,
            row_scale,
            sum,
        }
    }
}

/// The margin t (≥ 0) and the forces λ = μ + t·1 of an optimal margin LP
/// basis over m wrenches, normalized to Σλ = 1 (t is clamped at 0 for an
/// optimum within tolerance below it, and so are basic values).
fn margin_forces<T: Real, const W: usize>(basis: &Basis<T>, m: usize) -> (T, [T; W]) {
    let t = basis.value(m).max_num(T::zero());
    let mut forces = [T::zero(); W];
    for (i, f) in forces.iter_mut().enumerate().take(m) {
        *f = basis.value(i) + t;
    }
    let total = forces.iter().take(m).fold(T::zero(), |a, f| a + *f);
    if total > T::zero() {
        for f in forces.iter_mut().take(m) {
            *f /= total;
        }
    }
    (t, forces)
}

impl<T: Real> MarginLp<'_, T> {
    /// Column j's first r entries and its last (normalization-row) entry.
    fn source(&self, j: usize) -> (&[T; MAX_DIM], T) {
        match self.gr.get(j) {
            Some(c) => (c, T::one()),
            None => (&self.sum, T::count(self.gr.len())),
        }
    }
}

impl<T: Real> Columns<T> for MarginLp<'_, T> {
    fn rows(&self) -> usize {
        self.r + 1
    }
    fn cols(&self) -> usize {
        self.gr.len() + 1
    }
    fn column(&self, j: usize, out: &mut [T; MAX_ROWS]) {
        let (src, last) = self.source(j);
        for (o, x) in out.iter_mut().zip(src.iter()).take(self.r) {
            *o = *x;
        }
        if let Some(o) = out.get_mut(self.r) {
            *o = last;
        }
    }
    fn dot(&self, j: usize, y: &[T; MAX_ROWS]) -> T {
        let (src, last) = self.source(j);
        // All MAX_DIM entries, a loop of fixed length: entries r.. of a
        // projected column are exact zeros, so y_r (the normalization row's
        // dual) meets a zero there, and the sum is the r-term one.
        let head = y
            .iter()
            .zip(src.iter())
            .fold(T::zero(), |s, (a, b)| s + *a * *b);
        head + y.get(self.r).copied().unwrap_or(T::zero()) * last
    }
    fn cost(&self, j: usize) -> T {
        if j == self.gr.len() {
            -T::one()
        } else {
            T::zero()
        }
    }
}

/// Decides form / relative form closure, with margin, forces and escape twist.
pub fn closure<T: Real, const W: usize>(g: &Wrenches<T, W>) -> Result<Closure<T, W>, Error> {
    match g.equilibrated() {
        Some((gs, d)) => {
            let mut c = factored_closure(&gs)?;
            c.unscale(g, &d);
            Ok(c)
        }
        None => factored_closure(g),
    }
}

/// [`closure_of_qr`] of G's own factorization. Not inlined: each arm of
/// [`closure`] would keep a factorization of its own in one frame (400
/// bytes of a controller's 4 KiB stack at W = 8).
#[inline(never)]
fn factored_closure<T: Real, const W: usize>(g: &Wrenches<T, W>) -> Result<Closure<T, W>, Error> {
    closure_of_qr(g, &Qr::<T, W>::new(g.columns(), g.dim()))
}

impl<T: Real, const W: usize> Closure<T, W> {
    /// Turns the closure of D G into that of G (`scales` = D, see
    /// [`Wrenches::equilibrated`]): the same verdict, rank, margin and
    /// forces; the escape twist mapped back.
    pub(crate) fn unscale(&mut self, g: &Wrenches<T, W>, scales: &[T; MAX_DIM]) {
        self.escape_twist = self.escape_twist.map(|t| g.unscaled_twist(t, scales));
    }
}

/// [`closure`] for a caller that also needs the QR of `g` (the elastic
/// grasp takes its span basis from the same factorization).
pub(crate) fn closure_of_qr<T: Real, const W: usize>(
    g: &Wrenches<T, W>,
    qr: &Qr<T, W>,
) -> Result<Closure<T, W>, Error> {
    let facets = crate::inner::simplex_facets(qr);
    closure_from(g, qr, facets.as_ref())
}

/// [`closure`] with the QR and (for m = r + 1) the simplex analysis
/// already computed. A simplex grasp is decided in closed form: its forces
/// are unique, so t* = min λ, and the escape twist comes from two rows of
/// G̃⁻¹ ([`crate::inner::SimplexFacets::escape`]); everything else goes to the LP.
pub(crate) fn closure_from<T: Real, const W: usize>(
    g: &Wrenches<T, W>,
    s: &Qr<T, W>,
    simplex: Option<&(SimplexGrasp<T, W>, SimplexFacets<T>)>,
) -> Result<Closure<T, W>, Error> {
    let n = g.dim();
    let m = g.len();
    if m == 0 {
        return Err(Error::Empty);
    }
    let r = s.rank();
    let mut out = Closure {
        verdict: Verdict::NotClosed,
        dim: n,
        rank: r,
        c_determinate: r == n,
        margin: None,
        forces: None,
        escape_twist: None,
    };
    let complement = (r < n).then(|| s.basis_vector(r));
    if r == 0 {
        out.escape_twist = complement.map(|d| g.twist_from_dual(d));
        return Ok(out);
    }
    let scale = s.scale();
    let tol_res =
        Tol::lp::<T>() * (T::c(10.0) * (T::count(m) + T::one())) * scale.max_num(T::one());
    if let Some((sg, facets)) = simplex {
        // A nearly singular G̃ (near-duplicate wrenches) can give a certificate
        // that fails its check: then the LP below decides instead.
        if let Ok(done) = simplex_closure(g, s, sg, facets, out, complement, tol_res) {
            return Ok(done);
        }
    }
    margin_lp(g, s, out, complement, tol_res)
}

/// The margin LP's decision, for grasps the closed form did not decide.
/// Not inlined: its arrays (G's coordinates, the LP's basis) then take
/// stack only when it runs, not in every simplex grasp's
/// [`closure_from`] frame (a controller's 4 KiB).
#[inline(never)]
fn margin_lp<T: Real, const W: usize>(
    g: &Wrenches<T, W>,
    s: &Qr<T, W>,
    mut out: Closure<T, W>,
    complement: Option<[T; MAX_DIM]>,
    tol_res: T,
) -> Result<Closure<T, W>, Error> {
    let (n, m, r) = (g.dim(), g.len(), s.rank());
    // The LP reads G in coordinates of L[G]: R's columns, which the QR has
    // already computed (projecting G on an explicit basis again cost a
    // tenth of a 32-wrench closure).
    let mut gr_all = s.coordinates();
    let gr = gr_all.get_mut(..m).ok_or(Error::Numerical)?;
    let lp = MarginLp::new(gr, r);
    let row_scale = lp.row_scale;
    let mut b = [T::zero(); MAX_ROWS];
    if let Some(x) = b.get_mut(r) {
        *x = T::one();
    }
    // Escape from the dual z (coordinates of L[G], unscaled rows): d = −Q_r z.
    let escape_from = |y: &[T; MAX_ROWS]| -> [T; MAX_DIM] {
        let mut z = [T::zero(); MAX_DIM];
        for ((zk, yk), sk) in z.iter_mut().zip(y.iter()).zip(row_scale.iter()).take(r) {
            *zk = -*yk * *sk;
        }
        s.lift(&z)
    };
    // The QR's r pivot columns are independent in L[G] (R's leading block is
    // triangular with a nonzero diagonal): with the normalization row's
    // artificial they are a basis at μ = 0, which phase 1 starts from.
    let start = s.perm().get(..r).ok_or(Error::Numerical)?;
    match minimize_from(&lp, b.get(..=r).ok_or(Error::Numerical)?, start)? {
        Outcome::Optimal { basis, duals, .. } => {
            let (t, forces) = margin_forces::<T, W>(&basis, m);
            verify_equilibrium(g, &forces, tol_res)?;
            out.margin = Some(t);
            out.forces = Some(forces);
            if t > Tol::margin::<T>() {
                out.verdict = Verdict::closed(r, n);
                out.escape_twist = complement.map(|d| g.twist_from_dual(d));
            } else {
                let d = escape_from(&duals);
                out.escape_twist = Some(g.twist_from_dual(verify_escape(g, d, tol_res)?));
            }
        }
        Outcome::Infeasible { farkas } => {
            let d = escape_from(&farkas);
            out.escape_twist = Some(g.twist_from_dual(verify_escape(g, d, tol_res)?));
        }
        Outcome::Unbounded => return Err(Error::Numerical),
    }
    Ok(out)
}

/// The closed-form decision of a simplex grasp (m = r + 1), or an error when
/// its certificate fails its check.
fn simplex_closure<T: Real, const W: usize>(
    g: &Wrenches<T, W>,
    s: &Qr<T, W>,
    sg: &SimplexGrasp<T, W>,
    facets: &SimplexFacets<T>,
    mut out: Closure<T, W>,
    complement: Option<[T; MAX_DIM]>,
    tol_res: T,
) -> Result<Closure<T, W>, Error> {
    let (n, m, r) = (g.dim(), g.len(), s.rank());
    let tol = Tol::margin::<T>();
    let lam = sg.lambda;
    if sg.min > tol {
        verify_equilibrium(g, &lam, tol_res)?;
        out.margin = Some(sg.min);
        out.forces = Some(lam);
        out.verdict = Verdict::closed(r, n);
        out.escape_twist = complement.map(|d| g.twist_from_dual(d));
    } else {
        if sg.min >= -tol {
            // λ clamped at 0, then renormalized so that Σλ = 1 still holds.
            let mut forces = lam;
            for f in forces.iter_mut().take(m) {
                *f = f.max_num(T::zero());
            }
            let total = forces.iter().take(m).fold(T::zero(), |a, f| a + *f);
            if total > T::zero() {
                for f in forces.iter_mut().take(m) {
                    *f /= total;
                }
            }
            out.margin = Some(sg.min.max_num(T::zero()));
            out.forces = Some(forces);
        }
        let d = s.lift(&facets.escape(sg, s));
        out.escape_twist = Some(g.twist_from_dual(verify_escape(g, d, tol_res)?));
    }
    Ok(out)
}

/// Checks Σλ_i w_i ≈ 0 on the original wrenches.
fn verify_equilibrium<T: Real, const W: usize>(
    g: &Wrenches<T, W>,
    forces: &[T; W],
    tol: T,
) -> Result<(), Error> {
    let mut res = [T::zero(); MAX_DIM];
    for (w, l) in g.columns().iter().zip(forces.iter()) {
        for (r, x) in res.iter_mut().zip(w.iter()) {
            *r += *l * *x;
        }
    }
    if res.iter().all(|x| x.abs() <= tol) {
        Ok(())
    } else {
        Err(Error::Numerical)
    }
}

/// Normalizes d and checks w_i·d ≥ −tol for every wrench (and d ≠ 0).
fn verify_escape<T: Real, const W: usize>(
    g: &Wrenches<T, W>,
    d: [T; MAX_DIM],
    tol: T,
) -> Result<[T; MAX_DIM], Error> {
    let n = g.dim();
    let norm = dot(n, &d, &d).root();
    if !(norm > T::zero()) || !norm.finite() {
        return Err(Error::Numerical);
    }
    let d: [T; MAX_DIM] = core::array::from_fn(|i| d.get(i).copied().unwrap_or(T::zero()) / norm);
    if g.columns().iter().all(|w| dot(n, w, &d) >= -tol) {
        Ok(d)
    } else {
        Err(Error::Numerical)
    }
}
