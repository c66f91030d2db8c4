//! # fixel-core
//!
//! The closure tests and grasp quality metrics a gripper controller runs on
//! line: `#![no_std]`, no heap, no panics, bounded time, in `f32` or `f64`.
//!
//! ## Layers
//! * [`contact`]: contact points, inward normals, contact models
//!   (frictionless, Coulomb with a linearized cone, soft finger).
//! * [`wrench`]: the wrench matrix G as a fixed-capacity set ([`Wrenches`]),
//!   built from contacts in a [`Frame`] (torque reference point and length
//!   scale) or from raw wrench vectors of dimension 1..=6.
//! * [`mod@closure`]: form / relative form closure, rank, C-determinacy, the
//!   margin t*, and an escape twist when closure fails (one small LP, [`lp`]).
//! * [`inner`]: simplex grasps: inner-force distribution, minimax index, volume measure.
//! * [`quality`]: Ferrari–Canny epsilon, singular values of G.
//! * [`analyze`]: everything above in one call, as `fixel closure` reports it.
//! * [`mod@check`]: a controller's per-tick checks of a [`wire::Plan`] of
//!   any kind against the sensed contacts, force and jaw separation.
//!
//! ## Conventions (fixed once for all of fixel)
//! * A contact normal `n` points **into the part**: it is the direction of the
//!   force the contact applies on the part. (Xiong et al. use outer normals;
//!   closure verdicts do not depend on the choice, escape twists flip sign.)
//! * A wrench is `[f; (p − c) × f / L]` with reference point `c` and torque
//!   length scale `L` ([`Frame`]); planar wrenches are `(f_x, f_y, m_z / L)`.
//! * A twist d is a motion of the part; wrench `w` does power `w·d`. An escape
//!   twist has `w_i·d ≥ 0` for every contact wrench: each contact separates or slides.
//!
//! ## Discipline
//! Every public function validates its input and answers with a typed
//! [`Error`]; iterations are bounded and a hit bound is an error. Clippy denies
//! `unwrap`, `expect`, `panic!` and slice indexing in this crate.

#![no_std]
// `!(x > 0)` is deliberate throughout: it is true for NaN, which must fail a check.
#![allow(clippy::neg_cmp_op_on_partial_ord)]
#![cfg_attr(
    not(test),
    deny(
        clippy::unwrap_used,
        clippy::expect_used,
        clippy::panic,
        clippy::indexing_slicing,
        clippy::unreachable
    )
)]

#[cfg(any(test, feature = "std"))]
extern crate std;

pub mod check;
pub mod closure;
pub mod combination;
pub mod contact;
pub mod elastic;
pub mod error;
pub mod inner;
pub mod linalg;
pub mod lp;
pub mod planar4;
pub mod quality;
mod real;
pub mod vgrip;
pub mod wire;
pub mod wrench;

pub use closure::{Closure, Verdict, closure};
pub use contact::{ConePhase, Contact2, Contact3, ContactModel};
pub use error::Error;
pub use inner::{SimplexGrasp, simplex_grasp};
pub use quality::{DEFAULT_EPSILON_BUDGET, Epsilon, Singular, epsilon, singular_values};
pub use real::Real;
pub use wrench::{Frame, MAX_DIM, Origin, Wrenches};

/// The capacity used by the host tools: 64 wrenches (16 contacts × 4 edges,
/// 8 contacts × 8 edges, or 64 frictionless contacts).
pub const DEFAULT_CAPACITY: usize = 64;

/// What [`analyze`] computes.
#[derive(Clone, Copy, Debug)]
pub struct Options {
    /// Compute the Ferrari–Canny epsilon (the costliest part for many wrenches).
    pub epsilon: bool,
    /// Bound on the facet candidates the epsilon may examine.
    pub epsilon_budget: u64,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            epsilon: true,
            epsilon_budget: DEFAULT_EPSILON_BUDGET,
        }
    }
}

/// The full rigid-body analysis of one grasp.
#[derive(Clone, Copy, Debug)]
pub struct Analysis<T, const W: usize> {
    /// Verdict, rank, margin, forces, escape twist.
    pub closure: Closure<T, W>,
    /// Inner forces, MMI and volume when the grasp is a simplex grasp.
    pub simplex: Option<SimplexGrasp<T, W>>,
    /// Singular-value measures of G.
    pub singular: Singular<T>,
    /// Epsilon: `None` when not requested, `Some(Err(Budget))` when over budget.
    pub epsilon: Option<Result<Epsilon<T>, Error>>,
}

/// Closure, simplex-grasp measures and quality of one grasp, sharing one QR.
///
/// The verdict does not depend on the torque scale or the wrenches' units:
/// it comes from G with its torque rows scaled by the power of two nearest
/// L / (largest lever arm) where those are more than 2^±[`wrench::ROW_SLACK`]
/// apart, and the whole matrix scaled into range, both exactly. The
/// frame-dependent measures (volume, singular values, epsilon) are G's as
/// given, computed on a range-scaled copy and scaled back.
pub fn analyze<T: Real, const W: usize>(
    g: &Wrenches<T, W>,
    opts: &Options,
) -> Result<Analysis<T, W>, Error> {
    let Some((g1, c)) = g.uniformly_scaled() else {
        return analyze_in_range(g, opts);
    };
    let mut a = analyze_in_range(&g1, opts)?;
    a.singular.min /= c;
    a.singular.max /= c;
    if let Some(s) = a.simplex.as_mut() {
        for _ in 0..a.closure.rank {
            s.volume /= c;
        }
    }
    if let Some(Ok(e)) = a.epsilon.as_mut() {
        e.value /= c;
    }
    Ok(a)
}

/// The closure and simplex measures of G from D G (`gs`, `d` from
/// [`Wrenches::equilibrated`]), with G's simplex `volume`. Not inlined:
/// D G's factorization then lives in this frame only while it is needed,
/// not in [`analyze_in_range`]'s through the epsilon (on a controller's
/// stack, 5 KiB → under 4 KiB at W = 8).
#[inline(never)]
fn equilibrated_closure<T: Real, const W: usize>(
    g: &Wrenches<T, W>,
    gs: &Wrenches<T, W>,
    d: &[T; MAX_DIM],
    volume: T,
) -> Result<(Closure<T, W>, Option<SimplexGrasp<T, W>>), Error> {
    let ss = linalg::Qr::<T, W>::new(gs.columns(), gs.dim());
    let fs = inner::simplex_facets(&ss);
    let mut c = closure::closure_from(gs, &ss, fs.as_ref())?;
    c.unscale(g, d);
    // λ is the same for D G; the volume is G's (when G's own QR still sees
    // the simplex)
    let simplex = fs.map(|(mut sg, _)| {
        sg.volume = volume;
        sg
    });
    Ok((c, simplex))
}

/// [`analyze`] of wrenches whose entries are within 2^±64 of 1.
fn analyze_in_range<T: Real, const W: usize>(
    g: &Wrenches<T, W>,
    opts: &Options,
) -> Result<Analysis<T, W>, Error> {
    let s = linalg::Qr::<T, W>::new(g.columns(), g.dim());
    let facets = inner::simplex_facets(&s);
    let (closure, simplex) = match g.equilibrated() {
        None => (
            closure::closure_from(g, &s, facets.as_ref())?,
            facets.map(|(sg, _)| sg),
        ),
        Some((gs, d)) => {
            let volume = facets.as_ref().map_or(T::c(f64::NAN), |(o, _)| o.volume);
            equilibrated_closure(g, &gs, &d, volume)?
        }
    };
    let singular = quality::singular_from(&s)?;
    let epsilon = opts.epsilon.then(|| {
        quality::epsilon_with(
            g,
            &s,
            facets.as_ref(),
            closure.is_form_closed(),
            opts.epsilon_budget,
        )
    });
    Ok(Analysis {
        closure,
        simplex,
        singular,
        epsilon,
    })
}
