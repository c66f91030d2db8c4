//! Simplex grasps: force determinacy and the inner-force distribution
//! (Xiong, Ding & Wang, Thm 4, Prop. 1–2, eqs 11–15).
//!
//! A grasp of m = r + 1 wrenches spanning an r-dimensional L\[G\] is a
//! **simplex grasp** when they are affinely independent, i.e. the augmented
//! matrix G̃ = [G; 1ᵀ] (12), with G in orthonormal coordinates of L\[G\], is
//! nonsingular. Then the inner-force distribution λ = G̃⁻¹ e_{r+1} is unique
//! (the barycentric coordinates of 0 in the simplex), the grasp is relatively
//! form closed iff all λ_i > 0, the **minimax index** is (max λ, min λ) (13)
//! and the **volume measure** is m\[G\] = |det G̃| / r! (15).

use crate::linalg::{MAX_SQ, Qr};
use crate::wrench::MAX_DIM;
use crate::wrench::Wrenches;
use crate::{Error, Real};

/// A simplex grasp's inner forces and measures.
#[derive(Clone, Copy, Debug)]
pub struct SimplexGrasp<T, const W: usize> {
    /// λ (Σλ = 1, Gλ = 0), one per wrench; only the first m entries matter.
    pub lambda: [T; W],
    /// Number of wrenches m = r + 1.
    pub len: usize,
    /// max λ_i (the "maximax" part of the minimax index, eq. 13).
    pub max: T,
    /// min λ_i (eq. 13).
    pub min: T,
    /// m\[G\] = |det G̃| / r! (eq. 15), in orthonormal coordinates of L\[G\].
    pub volume: T,
}

impl<T: Real, const W: usize> SimplexGrasp<T, W> {
    /// All λ_i > 0: the simplex grasp is relatively form closed (Thm 4).
    pub fn is_closed(&self) -> bool {
        self.min > T::zero()
    }

    /// Prop. 1: the forces when wrench `index` (typically the clamp) carries
    /// `force`: λ*_i = (force / λ_index) λ_i. `None` if λ_index is not > 0.
    pub fn scaled_to(&self, index: usize, force: T) -> Option<[T; W]> {
        let li = *self.lambda.get(index.min(self.len.saturating_sub(1)))?;
        if index >= self.len || !(li > T::zero()) || !force.finite() {
            return None;
        }
        let f = force / li;
        let mut out = [T::zero(); W];
        for (o, l) in out.iter_mut().zip(self.lambda.iter()).take(self.len) {
            *o = *l * f;
        }
        Some(out)
    }
}

/// The simplex-grasp analysis, or `None` when the grasp is not a simplex grasp
/// (m ≠ r + 1, or the m wrenches are affinely dependent).
pub fn simplex_grasp<T: Real, const W: usize>(
    g: &Wrenches<T, W>,
) -> Result<Option<SimplexGrasp<T, W>>, Error> {
    let qr = Qr::<T, W>::new(g.columns(), g.dim());
    Ok(simplex_facets(&qr).map(|(sg, _)| sg))
}

/// What one inverse of G̃ gives beyond λ: the rows a_i of G̃⁻¹ = [a_iᵀ, λ_i]
/// in coordinates of L\[G\]. The affine function f_i(x) = a_iᵀx + λ_i is 1 at
/// wrench i and 0 at the others, so the facet of the simplex opposite wrench i
/// is {f_i = 0} and lies at distance λ_i / ‖a_i‖ from the origin.
///
/// λ needs only u = R₁⁻¹ r₂ and the Schur complement (see
/// [`simplex_facets`]); the rows a_i need the whole of R₁⁻¹, so they are
/// formed only when asked for ([`SimplexFacets::rows`]): by the escape twist
/// of an open grasp and the epsilon of a closed one, not by a closure test
/// that finds the grasp closed.
#[derive(Clone, Copy, Debug)]
pub(crate) struct SimplexFacets<T> {
    /// u = R₁⁻¹ r₂ (rows ≥ r zero).
    u: [T; MAX_DIM],
    /// 1 / s, s = 1 − 1ᵀu the Schur complement.
    inv_s: T,
}

impl<T: Real> SimplexFacets<T> {
    /// The rows a_i, i = 0..m (r entries each), of the QR `qr` this analysis
    /// came from: row k < r of R₁⁻¹ + u vᵀ / s for the wrench in pivot
    /// position k, −vᵀ / s for the last one (vᵀ = 1ᵀ R₁⁻¹).
    pub(crate) fn rows<const W: usize>(&self, qr: &Qr<T, W>) -> [[T; MAX_SQ]; MAX_SQ] {
        // One copy per rank, so that every loop bound is a constant.
        match qr.rank() {
            1 => self.rows_n::<W, 1>(qr),
            2 => self.rows_n::<W, 2>(qr),
            3 => self.rows_n::<W, 3>(qr),
            4 => self.rows_n::<W, 4>(qr),
            5 => self.rows_n::<W, 5>(qr),
            6 => self.rows_n::<W, 6>(qr),
            _ => [[T::zero(); MAX_SQ]; MAX_SQ],
        }
    }

    /// [`SimplexFacets::rows`] for rank R.
    #[inline(always)]
    fn rows_n<const W: usize, const R: usize>(&self, qr: &Qr<T, W>) -> [[T; MAX_SQ]; MAX_SQ] {
        let mut a = [[T::zero(); MAX_SQ]; MAX_SQ];
        let Some(Ok(tri)) = qr.pivoted().get(..R).map(<&[[T; MAX_DIM]; R]>::try_from) else {
            return a;
        };
        // Column j of R₁⁻¹ solves R₁ x = e_j (zero below row j): the back
        // substitution of [`back_substitute`] over the columns 0..=j.
        let mut rinv = [[T::zero(); MAX_DIM]; R];
        for (j, x) in rinv.iter_mut().enumerate() {
            if let Some(xj) = x.get_mut(j) {
                *xj = T::one();
            }
            for (k, col) in tri.iter().enumerate().take(j + 1).rev() {
                let Some((xk, head)) = x.get_mut(..=k).and_then(|h| h.split_last_mut()) else {
                    break;
                };
                *xk /= col.get(k).copied().unwrap_or(T::zero());
                for (xi, ci) in head.iter_mut().zip(col.iter()) {
                    *xi -= *xk * *ci;
                }
            }
        }
        // vᵀ / s: the column sums of R₁⁻¹, over s.
        let vs: [T; R] = core::array::from_fn(|j| {
            rinv.get(j)
                .map_or(T::zero(), |c| c.iter().fold(T::zero(), |a, x| a + *x))
                * self.inv_s
        });
        for (k, p) in qr.perm().iter().enumerate().take(R + 1) {
            let Some(fa) = a.get_mut(*p) else {
                continue;
            };
            if k < R {
                let uk = self.u.get(k).copied().unwrap_or(T::zero());
                for (x, (c, vj)) in fa.iter_mut().zip(rinv.iter().zip(vs.iter())) {
                    *x = c.get(k).copied().unwrap_or(T::zero()) + uk * *vj;
                }
            } else {
                for (x, vj) in fa.iter_mut().zip(vs.iter()) {
                    *x = -*vj;
                }
            }
        }
        a
    }

    /// A twist (in coordinates of L\[G\]) that no wrench resists, for a simplex
    /// grasp that is not closed: with i = argmin λ (λ_i ≤ 0) and j = argmax λ
    /// (λ_j > 0, since Σλ = 1), d = λ_j a_i − λ_i a_j has g_k·d = λ_j δ_ik − λ_i δ_jk ≥ 0.
    pub(crate) fn escape<const W: usize>(
        &self,
        s: &SimplexGrasp<T, W>,
        qr: &Qr<T, W>,
    ) -> [T; MAX_DIM] {
        let r = qr.rank();
        let rows = self.rows(qr);
        let lam = s.lambda.get(..s.len).unwrap_or(&[]);
        let (mut i, mut j) = (0, 0);
        for (k, l) in lam.iter().enumerate() {
            if *l < lam.get(i).copied().unwrap_or(T::zero()) {
                i = k;
            }
            if *l > lam.get(j).copied().unwrap_or(T::zero()) {
                j = k;
            }
        }
        let li = lam.get(i).copied().unwrap_or(T::zero());
        let lj = lam.get(j).copied().unwrap_or(T::zero());
        let zero = [T::zero(); MAX_SQ];
        let ai = rows.get(i).unwrap_or(&zero);
        let aj = rows.get(j).unwrap_or(&zero);
        core::array::from_fn(|k| {
            if k < r {
                lj * ai.get(k).copied().unwrap_or(T::zero())
                    - li * aj.get(k).copied().unwrap_or(T::zero())
            } else {
                T::zero()
            }
        })
    }

    /// The facet nearest the origin of a closed simplex grasp: (distance,
    /// outward unit normal in coordinates of L\[G\]).
    pub(crate) fn nearest_facet<const W: usize>(
        &self,
        s: &SimplexGrasp<T, W>,
        qr: &Qr<T, W>,
    ) -> Option<(T, [T; MAX_DIM])> {
        let r = qr.rank();
        let rows = self.rows(qr);
        let mut best: Option<(T, usize, T)> = None;
        for (i, (a, l)) in rows.iter().zip(s.lambda.iter()).enumerate().take(s.len) {
            let norm = a
                .iter()
                .take(r)
                .fold(T::zero(), |acc, x| acc + *x * *x)
                .root();
            if !(norm > T::zero()) {
                return None;
            }
            let dist = *l / norm;
            if best.is_none_or(|(b, _, _)| dist < b) {
                best = Some((dist, i, norm));
            }
        }
        let (dist, i, norm) = best?;
        let a = rows.get(i)?;
        Some((
            dist,
            core::array::from_fn(|k| {
                if k < r {
                    -a.get(k).copied().unwrap_or(T::zero()) / norm
                } else {
                    T::zero()
                }
            }),
        ))
    }
}

/// The simplex analysis from the shared QR: `None` unless m = r + 1 and G̃ is
/// nonsingular to working precision.
///
/// In pivot order G̃ P = M = [R₁ r₂; 1ᵀ 1], with R₁ the r × r triangle of
/// the QR and r₂ its last column. With u = R₁⁻¹ r₂, vᵀ = 1ᵀ R₁⁻¹ and the
/// Schur complement s = 1 − 1ᵀu,
///
/// > M⁻¹ = [R₁⁻¹ + u vᵀ / s, −u / s; −vᵀ / s, 1 / s],  det M = det R₁ · s,
///
/// so λ (the last column) costs one triangular solve and |det G̃| = |det M|;
/// the facet rows a_i wait for [`SimplexFacets::rows`]. G̃ counts as singular
/// when |s| ≤ 1000·eps·(1 + Σ|u_k|) (the rounding of 1 − Σu) or when R₁'s
/// last pivot is at or below 1000·eps times its first.
pub(crate) fn simplex_facets<T: Real, const W: usize>(
    qr: &Qr<T, W>,
) -> Option<(SimplexGrasp<T, W>, SimplexFacets<T>)> {
    let r = qr.rank();
    let m = qr.len();
    if r == 0 || m != r + 1 || m > MAX_SQ {
        return None;
    }
    let cols = qr.pivoted();
    let (r2, tri) = cols.split_last()?;
    let rel = T::eps() * T::c(1e3);
    let diag = |k: usize| {
        tri.get(k)
            .and_then(|c| c.get(k))
            .copied()
            .unwrap_or(T::zero())
    };
    if !(diag(r - 1).abs() > rel * diag(0).abs()) {
        return None;
    }
    // u = R₁⁻¹ r₂ (rows ≥ r of r₂ are the residual: dropped).
    let mut u: [T; MAX_DIM] = core::array::from_fn(|i| {
        if i < r {
            r2.get(i).copied().unwrap_or(T::zero())
        } else {
            T::zero()
        }
    });
    back_substitute(tri, &mut u);
    let (sum, abs) = u
        .iter()
        .fold((T::zero(), T::zero()), |(s, a), x| (s + *x, a + x.abs()));
    let schur = T::one() - sum;
    if !(schur.abs() > rel * (T::one() + abs)) {
        return None;
    }
    let inv_s = T::one() / schur;
    let mut lambda = [T::zero(); W];
    let mut det = schur;
    for (k, (p, col)) in qr.perm().iter().zip(cols.iter()).enumerate() {
        let l = lambda.get_mut(*p)?;
        if k < r {
            *l = -u.get(k).copied().unwrap_or(T::zero()) * inv_s;
            det *= col.get(k).copied().unwrap_or(T::zero());
        } else {
            *l = inv_s;
        }
    }
    // max / min by comparisons (a NaN is skipped, as by `max` / `min`).
    let (mut max, mut min) = (-T::max_value()?, T::max_value()?);
    for l in lambda.iter().take(m) {
        if *l > max {
            max = *l;
        }
        if *l < min {
            min = *l;
        }
    }
    // r! (r ≤ 6; exact), each arm a constant: picking an f64 by runtime
    // index would convert it in software on a Cortex-M4F.
    let fact = match r {
        0 | 1 => T::one(),
        2 => T::c(2.0),
        3 => T::c(6.0),
        4 => T::c(24.0),
        5 => T::c(120.0),
        _ => T::c(720.0),
    };
    Some((
        SimplexGrasp {
            lambda,
            len: m,
            max,
            min,
            volume: det.abs() / fact,
        },
        SimplexFacets { u, inv_s },
    ))
}

/// Solves R x = b in place for the upper triangle R whose column k is
/// `tri[k]` (k < tri.len() ≤ 6, exact zeros below the diagonal): b enters as
/// `x`, entries ≥ tri.len() must be zero. Column-oriented back substitution:
/// x_k = b_k / r_kk, then rows < k lose x_k·r_ik (the rows below are past).
fn back_substitute<T: Real>(tri: &[[T; MAX_DIM]], x: &mut [T; MAX_DIM]) {
    // One copy per size, so that every loop bound is a constant.
    match tri.len() {
        1 => back_substitute_n::<T, 1>(tri, x),
        2 => back_substitute_n::<T, 2>(tri, x),
        3 => back_substitute_n::<T, 3>(tri, x),
        4 => back_substitute_n::<T, 4>(tri, x),
        5 => back_substitute_n::<T, 5>(tri, x),
        6 => back_substitute_n::<T, 6>(tri, x),
        _ => {}
    }
}

/// [`back_substitute`] for `tri.len() == R`.
#[inline(always)]
fn back_substitute_n<T: Real, const R: usize>(tri: &[[T; MAX_DIM]], x: &mut [T; MAX_DIM]) {
    let Ok(tri) = <&[[T; MAX_DIM]; R]>::try_from(tri) else {
        return;
    };
    for (k, col) in tri.iter().enumerate().rev() {
        let Some((xk, head)) = x.get_mut(..=k).and_then(|h| h.split_last_mut()) else {
            return;
        };
        *xk /= col.get(k).copied().unwrap_or(T::zero());
        for (xi, ci) in head.iter_mut().zip(col.iter()) {
            *xi -= *xk * *ci;
        }
    }
}
