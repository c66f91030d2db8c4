//! Grasp quality: the Ferrari–Canny epsilon and the singular values of G.
//!
//! * **Epsilon (L1)**: with the grasp wrench space GWS = conv{w_i} (unit
//!   contact forces, the "sum of forces ≤ 1" model), ε is the distance from
//!   the origin to the boundary of the GWS: the largest disturbance of any
//!   direction the grasp resists with unit total force. It is 0 unless the
//!   grasp is form closed. It depends on the torque reference point and
//!   length scale of the [`crate::Frame`].
//!
//!   Computed exactly by facet enumeration: every facet of conv W contains n
//!   affinely independent wrenches, so ε = min over n-subsets S whose
//!   hyperplane aᵀx = 1 (a = W_S⁻ᵀ 1) supports all wrenches (aᵀw_i ≤ 1)
//!   of 1/‖a‖. This is exact for degenerate (coplanar) inputs too, costs
//!   C(m, n) small solves, and is bounded by a caller-given budget.
//! * **Singular values** of G (σ_min, σ_max, isotropy σ_min/σ_max), from the
//!   symmetric eigenvalues of R Rᵀ = Qᵀ G Gᵀ Q, R the triangle of the shared
//!   QR ([`crate::linalg::Qr::gram`]), only the two extremes
//!   ([`crate::linalg::extreme_eigenvalues`], bounded).

use crate::combination::next_combination;
use crate::linalg::{MAX_SQ, Qr, dot, extreme_eigenvalues, solve};
use crate::wrench::{MAX_DIM, Wrenches};
use crate::{Error, Real};

/// Singular-value measures of G.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Singular<T> {
    /// Smallest singular value σ_n (0 when rank < n).
    pub min: T,
    /// Largest singular value σ_1.
    pub max: T,
    /// σ_min / σ_max in [0, 1] (1 = isotropic).
    pub isotropy: T,
}

/// Singular values of G (n × m), from the eigenvalues of G Gᵀ.
pub fn singular_values<T: Real, const W: usize>(g: &Wrenches<T, W>) -> Result<Singular<T>, Error> {
    singular_from(&Qr::<T, W>::new(g.columns(), g.dim()))
}

/// [`singular_values`] from the QR of G: G Gᵀ = Q R Rᵀ Qᵀ has the
/// eigenvalues of R Rᵀ.
pub(crate) fn singular_from<T: Real, const W: usize>(qr: &Qr<T, W>) -> Result<Singular<T>, Error> {
    let n = qr.dim();
    let c = crate::wrench::pow2_near_inverse(qr.scale());
    let ggt = qr.gram(c);
    let (lo, hi) = extreme_eigenvalues(n, ggt)?;
    let max = hi.max(T::zero()).root() / c;
    let min = lo.max(T::zero()).root() / c;
    // Round-off floor: eigenvalues below 64·eps·λ_max count as zero.
    let min = if min * min <= T::eps() * T::c(64.0) * max * max {
        T::zero()
    } else {
        min
    };
    let isotropy = if max > T::zero() {
        min / max
    } else {
        T::zero()
    };
    Ok(Singular { min, max, isotropy })
}

/// The facet of the GWS nearest the origin.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Epsilon<T> {
    /// ε, the distance from the origin to that facet.
    pub value: T,
    /// Unit outward normal of the facet: the weakest disturbance direction.
    pub direction: [T; MAX_DIM],
}

/// Default budget of facet candidates (n-subsets) for [`epsilon`].
pub const DEFAULT_EPSILON_BUDGET: u64 = 1 << 22;

/// C(m, k), saturating.
pub fn binomial(m: usize, k: usize) -> u64 {
    if k > m {
        return 0;
    }
    let k = k.min(m - k);
    let mut c: u64 = 1;
    for i in 0..k {
        c = c.saturating_mul((m - i) as u64) / (i as u64 + 1);
    }
    c
}

/// The Ferrari–Canny epsilon (see the module docs): ε = 0 (with a zero
/// direction) unless the grasp is form closed, which this checks first with
/// the closure LP. `budget` bounds the number of n-subsets examined.
pub fn epsilon<T: Real, const W: usize>(
    g: &Wrenches<T, W>,
    budget: u64,
) -> Result<Epsilon<T>, Error> {
    // entries near the ends of the float range: ε scales with the wrenches
    if let Some((g1, c)) = g.uniformly_scaled() {
        let mut e = epsilon(&g1, budget)?;
        e.value /= c;
        return Ok(e);
    }
    let qr = Qr::<T, W>::new(g.columns(), g.dim());
    let facets = crate::inner::simplex_facets(&qr);
    // closedness as [`crate::closure()`] decides it (torques rescaled where
    // the torque scale is far from the lever arms); the QR is shared otherwise
    let closed = if g.equilibrated().is_some() {
        crate::closure::closure(g)?.is_form_closed()
    } else {
        crate::closure::closure_from(g, &qr, facets.as_ref())?.is_form_closed()
    };
    epsilon_with(g, &qr, facets.as_ref(), closed, budget)
}

/// Epsilon from the shared QR and simplex analysis: 0 unless `closed`; a
/// closed simplex grasp's GWS is the simplex itself, whose nearest facet comes
/// from G̃⁻¹ in closed form; otherwise facet enumeration.
pub(crate) fn epsilon_with<T: Real, const W: usize>(
    g: &Wrenches<T, W>,
    s: &Qr<T, W>,
    facets: Option<&(
        crate::inner::SimplexGrasp<T, W>,
        crate::inner::SimplexFacets<T>,
    )>,
    closed: bool,
    budget: u64,
) -> Result<Epsilon<T>, Error> {
    if !closed {
        return Ok(Epsilon {
            value: T::zero(),
            direction: [T::zero(); MAX_DIM],
        });
    }
    match facets.and_then(|(sg, f)| f.nearest_facet(sg, s)) {
        Some((value, dir)) => Ok(Epsilon {
            value,
            direction: s.lift(&dir),
        }),
        None => epsilon_of_closed(g, budget),
    }
}

/// [`epsilon`] for a grasp already known to be form closed (0 ∈ int conv W),
/// by facet enumeration (for a caller that decided closure in a better
/// conditioned frame than the one whose epsilon it wants).
pub fn epsilon_of_closed<T: Real, const W: usize>(
    g: &Wrenches<T, W>,
    budget: u64,
) -> Result<Epsilon<T>, Error> {
    let n = g.dim();
    let cols = g.columns();
    let m = cols.len();
    let zero = Epsilon {
        value: T::zero(),
        direction: [T::zero(); MAX_DIM],
    };
    if m <= n {
        return Ok(zero);
    }
    let needed = binomial(m, n);
    if needed > budget {
        return Err(Error::Budget { needed, budget });
    }
    // A facet a·w = 1 (distance 1/‖a‖) is accepted when no wrench lies
    // beyond it by more than the rounding of a·w, about n·eps·‖a‖·‖w‖: a
    // tolerance in distance of n·eps·max‖w‖, scaled by the plane's ‖a‖.
    // (A fixed tolerance on a·w rejects the true nearest facet once
    // ε < √eps·max‖w‖, and a farther one was reported in its place.)
    let wmax = cols
        .iter()
        .map(|w| dot(n, w, w))
        .fold(T::zero(), |m, x| m.max(x))
        .root();
    let tol_dist = (T::c(8.0) * T::count(n)) * T::eps() * wmax;
    let mut best: Option<(T, [T; MAX_DIM])> = None; // (‖a‖², a)
    let mut idx = [0usize; MAX_DIM];
    for (k, x) in idx.iter_mut().enumerate().take(n) {
        *x = k;
    }
    loop {
        // Solve W_Sᵀ a = 1.
        let mut a = [[T::zero(); MAX_SQ]; MAX_SQ];
        for (row, &i) in a.iter_mut().zip(idx.iter()).take(n) {
            let w = cols.get(i).ok_or(Error::Numerical)?;
            for (x, y) in row.iter_mut().zip(w.iter()).take(n) {
                *x = *y;
            }
        }
        let mut rhs = [T::zero(); MAX_SQ];
        for x in rhs.iter_mut().take(n) {
            *x = T::one();
        }
        if let Some((sol, _)) = solve(n, a, rhs, T::eps() * T::c(1e3)) {
            let mut av = [T::zero(); MAX_DIM];
            for (x, y) in av.iter_mut().zip(sol.iter()).take(n) {
                *x = *y;
            }
            let norm2 = dot(n, &av, &av);
            let improves = best.is_none_or(|(b, _)| norm2 > b);
            let tol = tol_dist * norm2.root();
            if improves && cols.iter().all(|w| dot(n, w, &av) <= T::one() + tol) {
                best = Some((norm2, av));
            }
        }
        if !idx.get_mut(..n).is_some_and(|c| next_combination(c, m)) {
            break;
        }
    }
    match best {
        // closed, yet no facet passed: the rounding beat the tolerance
        None => Err(Error::Numerical),
        Some((norm2, a)) if norm2 > T::zero() => {
            let norm = norm2.root();
            let direction = core::array::from_fn(|i| a.get(i).copied().unwrap_or(T::zero()) / norm);
            Ok(Epsilon {
                value: T::one() / norm,
                direction,
            })
        }
        _ => Ok(zero),
    }
}
