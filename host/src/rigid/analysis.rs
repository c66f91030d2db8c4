//! The closure and quality analysis of one rigid grasp, as a library call:
//! [`analyse`] takes a [`GraspIn`] and [`Options`] and gives a typed
//! [`Report`] (the same fields `fixel closure --json` prints).

use crate::rigid::grasp::{Frames, GraspError, GraspIn, WrenchSource, twist_in_user_frame};
use fixel_core::{
    Analysis, Closure, Epsilon, Error, SimplexGrasp, Singular, Verdict as CoreVerdict, Wrenches,
    analyze,
};
use serde::Serialize;

/// Whether the contacts hold the part.
#[derive(Serialize, Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    /// Form closure: the wrenches positively span the whole wrench space.
    #[serde(rename = "form")]
    Form,
    /// Relative form closure: form closure within the span of the wrenches
    /// (a subspace of dimension [`Report::rank`]).
    #[serde(rename = "relative")]
    Relative,
    /// Not closed: some twist is resisted by no contact.
    #[serde(rename = "none")]
    NotClosed,
}

impl Verdict {
    /// The verdict's name in the CLI's JSON: `"form"`, `"relative"` or `"none"`.
    pub fn name(self) -> &'static str {
        match self {
            Verdict::Form => "form",
            Verdict::Relative => "relative",
            Verdict::NotClosed => "none",
        }
    }
}

impl From<CoreVerdict> for Verdict {
    fn from(v: CoreVerdict) -> Self {
        match v {
            CoreVerdict::Form => Verdict::Form,
            CoreVerdict::Relative { .. } => Verdict::Relative,
            CoreVerdict::NotClosed => Verdict::NotClosed,
        }
    }
}

/// What [`analyse`] computes and how it reads the grasp.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Options {
    /// Scale contact normals to unit length instead of rejecting non-unit ones.
    pub normalize: bool,
    /// Compute the Ferrari–Canny epsilon (the costliest metric for many wrenches).
    pub epsilon: bool,
    /// Largest number of hull facets the epsilon may build at once
    /// ([`crate::rigid::hull`], about 200 bytes each).
    pub epsilon_budget: u64,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            normalize: false,
            epsilon: true,
            epsilon_budget: fixel_core::DEFAULT_EPSILON_BUDGET,
        }
    }
}

impl Options {
    /// fixel-core's options for these on the wrenches `g`: its epsilon
    /// too when `g` has at most [`ENUMERATE_UP_TO`] wrench subsets (its
    /// enumeration, with a closed form for simplex grasps, is then cheaper
    /// than a hull); above, [`finish_epsilon`] builds the hull.
    pub fn core<const W: usize>(&self, g: &Wrenches<f64, W>) -> fixel_core::Options {
        fixel_core::Options {
            epsilon: self.epsilon && few_subsets(g),
            // at most ENUMERATE_UP_TO subsets: the facet budget is for hulls
            epsilon_budget: u64::MAX,
        }
    }
}

/// The JSON report of one grasp (field names are the CLI contract).
#[derive(Serialize, Debug, Clone, PartialEq)]
pub struct Report {
    /// The closure verdict (`"form"`, `"relative"` or `"none"` in JSON).
    pub closure: Verdict,
    /// Wrench-space dimension n.
    pub dim: usize,
    /// Rank r of G.
    pub rank: usize,
    /// rank == dim.
    pub c_determinate: bool,
    /// t* = max t s.t. Gλ = 0, Σλ = 1, λ ≥ t; null when 0 ∉ conv G.
    pub margin: Option<f64>,
    /// The LP's maximizing λ (one per wrench), null when 0 ∉ conv G.
    pub forces: Option<Vec<f64>>,
    /// Whether the grasp is a simplex grasp (m = r + 1, affinely independent).
    pub simplex: bool,
    /// The simplex grasp's unique inner-force distribution (Σλ = 1).
    pub inner_forces: Option<Vec<f64>>,
    /// Minimax index {max, min} of the inner forces.
    pub mmi: Option<Mmi>,
    /// Volume measure |det G̃| / r!.
    pub volume: Option<f64>,
    /// Ferrari–Canny epsilon (0 unless form closed; null when skipped or over budget).
    pub epsilon: Option<f64>,
    /// Unit normal of the GWS facet nearest the origin (the weakest direction).
    pub epsilon_direction: Option<Vec<f64>>,
    /// Smallest singular value of G.
    pub sigma_min: f64,
    /// Largest singular value of G.
    pub sigma_max: f64,
    /// sigma_min / sigma_max.
    pub isotropy: f64,
    /// A unit twist no contact resists ((v, ω) for contacts, d for raw wrenches); null when form closed.
    pub escape_twist: Option<Vec<f64>>,
    /// Number of wrenches m.
    pub wrenches: usize,
    /// Torque length scale L used.
    pub torque_scale: f64,
    /// Anything the user should know (e.g. epsilon skipped).
    pub warnings: Vec<String>,
}

/// Minimax index.
#[derive(Serialize, Debug, Clone, Copy, PartialEq)]
pub struct Mmi {
    /// max λ_i.
    pub max: f64,
    /// min λ_i.
    pub min: f64,
}

/// Analyses one grasp: closure verdict, margin, forces, simplex measures,
/// singular values, epsilon (unless [`Options::epsilon`] is off) and the
/// escape twist. Bad input is [`GraspError::Invalid`], naming the field.
pub fn analyse(grasp: &GraspIn, opts: &Options) -> Result<Report, GraspError> {
    by_capacity!(grasp.wrench_count(), report_of, grasp, opts)
}

/// Calls `$f::<W>(args...)` with the smallest capacity W that holds
/// `$count` wrenches: the analysis is the same, but small grasps then clear
/// and copy less stack. Up to 1024 wrenches the analysis fits the 2 MiB
/// stack of any Rust thread (the test `a_thousand_wrenches_fit_a_small_stack`);
/// above, up to [`MAX_WRENCHES`](crate::rigid::grasp::MAX_WRENCHES), it runs
/// on a thread of its own with a stack sized for W ([`on_big_stack`]): a
/// thread per grasp costs tens of microseconds, mostly in the kernel.
macro_rules! by_capacity {
    ($count:expr, $f:ident, $($arg:expr),*) => {
        match $count {
            0..=8 => $f::<8, _>($($arg),*),
            9..=16 => $f::<16, _>($($arg),*),
            17..=32 => $f::<32, _>($($arg),*),
            33..=64 => $f::<{ $crate::rigid::grasp::CAPACITY }, _>($($arg),*),
            65..=256 => $f::<256, _>($($arg),*),
            257..=1024 => $f::<1024, _>($($arg),*),
            n => $crate::rigid::analysis::on_big_stack(n, || {
                $f::<{ $crate::rigid::grasp::MAX_WRENCHES }, _>($($arg),*)
            }),
        }
    };
}
pub(crate) use by_capacity;

/// Runs `f` (an analysis of `wrenches` wrenches at a large capacity) on a
/// scoped thread whose stack holds its wrench-sized arrays: 1 KiB per
/// wrench (the analysis keeps about 600 bytes a wrench on the stack) plus
/// 1 MiB, so a batch worker's or a test's small stack never overflows.
pub fn on_big_stack<R: Send>(wrenches: usize, f: impl FnOnce() -> R + Send) -> R {
    let w = wrenches.min(crate::rigid::grasp::MAX_WRENCHES);
    let stack = (w << 10) + (1 << 20);
    std::thread::scope(|s| {
        match std::thread::Builder::new()
            .stack_size(stack)
            .spawn_scoped(s, f)
        {
            Ok(h) => h.join().unwrap_or_else(|e| std::panic::resume_unwind(e)),
            Err(e) => panic!("cannot start an analysis thread with a {stack}-byte stack: {e}"),
        }
    })
}

fn report_of<const W: usize, S: WrenchSource>(
    src: &S,
    opts: &Options,
) -> Result<Report, GraspError> {
    src.with_wrenches::<W, _>(opts.normalize, |g| {
        let core = opts.core(g);
        let mut a = analyze(g, &core).map_err(GraspError::Numerical)?;
        let closed = a.closure.is_form_closed();
        if let Some((c, frames)) = centred_closure(src, opts.normalize)? {
            recentre(&mut a, g, c, frames);
        }
        let done = core.epsilon && closed == a.closure.is_form_closed();
        finish_epsilon(&mut a, g, opts, done);
        Ok(report(g, &a))
    })?
}

/// A part of the report computed alone, for batches that need only it
/// (and for like-for-like benchmarks against a closure LP or a hull).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Only {
    /// Verdict, rank, margin, forces and escape twist: the closure LP alone.
    Closure,
    /// The Ferrari–Canny epsilon and its direction.
    Epsilon,
}

/// What was computed for one grasp, borrowed from fixel-core's results
/// where they were built (they hold `W`-long arrays: no copies); `None`
/// marks a part [`Only`] skipped.
pub struct Parts<'a, const W: usize> {
    /// The closure LP's result.
    pub closure: Option<&'a Closure<f64, W>>,
    /// `Some(None)`: computed, not a simplex grasp.
    pub simplex: Option<Option<&'a SimplexGrasp<f64, W>>>,
    /// The singular values of G.
    pub singular: Option<&'a Singular<f64>>,
    /// `None`: not computed ([`Options::epsilon`] off or [`Only::Closure`]).
    pub epsilon: Option<&'a Result<Epsilon<f64>, Error>>,
}

impl<'a, const W: usize> From<&'a Analysis<f64, W>> for Parts<'a, W> {
    fn from(a: &'a Analysis<f64, W>) -> Self {
        Parts {
            closure: Some(&a.closure),
            simplex: Some(a.simplex.as_ref()),
            singular: Some(&a.singular),
            epsilon: a.epsilon.as_ref(),
        }
    }
}

/// Computes the report's parts for `g` (all of them unless `only`), with
/// the closure of the centred frame when given ([`centred_closure`]), and
/// hands them to `f`: the one analysis path of single grasps and batches.
pub fn compute<const W: usize, R>(
    g: &Wrenches<f64, W>,
    centred: Option<(Closure<f64, W>, Frames)>,
    opts: &Options,
    only: Option<Only>,
    f: impl FnOnce(&Parts<'_, W>) -> R,
) -> Result<R, Error> {
    Ok(match only {
        None => {
            let core = opts.core(g);
            let mut a = analyze(g, &core)?;
            let closed = a.closure.is_form_closed();
            if let Some((c, frames)) = centred {
                recentre(&mut a, g, c, frames);
            }
            let done = core.epsilon && closed == a.closure.is_form_closed();
            finish_epsilon(&mut a, g, opts, done);
            f(&(&a).into())
        }
        Some(Only::Closure) => {
            let c = match centred {
                Some((c, frames)) => in_user_frame(c, frames, g.dim()),
                None => fixel_core::closure(g)?,
            };
            f(&Parts {
                closure: Some(&c),
                simplex: None,
                singular: None,
                epsilon: None,
            })
        }
        Some(Only::Epsilon) => {
            // fixel-core's for few subsets; else the closure LP first (tens
            // of microseconds: an open grasp's epsilon is 0 without a hull)
            let e = if few_subsets(g) {
                fixel_core::epsilon(g, u64::MAX)
            } else {
                fixel_core::closure(g)
                    .and_then(|c| epsilon(g, c.is_form_closed(), opts.epsilon_budget))
            };
            f(&Parts {
                closure: None,
                simplex: None,
                singular: None,
                epsilon: Some(&e),
            })
        }
    })
}

/// At most this many wrench subsets (C(m, n)), fixel-core's facet
/// enumeration is cheaper than building the hull (7 wrenches in 6-D: 7
/// subsets, about 1 µs).
pub const ENUMERATE_UP_TO: u64 = 64;

/// Whether `g` has at most [`ENUMERATE_UP_TO`] wrench subsets.
pub fn few_subsets<const W: usize>(g: &Wrenches<f64, W>) -> bool {
    fixel_core::quality::binomial(g.len(), g.dim()) <= ENUMERATE_UP_TO
}

/// Sets the epsilon of the analysis `a` of `g` (after [`recentre`]) unless
/// `done`, i.e. unless fixel-core computed it for the verdict `a` now has.
pub fn finish_epsilon<const W: usize>(
    a: &mut Analysis<f64, W>,
    g: &Wrenches<f64, W>,
    opts: &Options,
    done: bool,
) {
    if opts.epsilon && !done {
        a.epsilon = Some(epsilon(g, a.closure.is_form_closed(), opts.epsilon_budget));
    }
}

/// The Ferrari–Canny epsilon of `g`: zero unless `closed` (the closure
/// LP's verdict, which the report's verdict is); from fixel-core's facet
/// enumeration for at most [`ENUMERATE_UP_TO`] subsets, else from the
/// hull of the wrenches ([`crate::rigid::hull::epsilon`]). Over `budget`
/// facets it is [`Error::Budget`] (with `needed` one more than the
/// budget), and a hull the rounding broke is [`Error::Numerical`].
pub fn epsilon<const W: usize>(
    g: &Wrenches<f64, W>,
    closed: bool,
    budget: u64,
) -> Result<Epsilon<f64>, Error> {
    if !closed {
        return Ok(Epsilon {
            value: 0.0,
            direction: [0.0; fixel_core::MAX_DIM],
        });
    }
    if few_subsets(g) {
        // at most ENUMERATE_UP_TO subsets: `budget` counts hull facets
        return fixel_core::quality::epsilon_of_closed(g, u64::MAX);
    }
    let cap = usize::try_from(budget).unwrap_or(usize::MAX);
    crate::rigid::hull::epsilon(g.columns(), g.dim(), cap).map_err(|e| match e {
        crate::rigid::hull::HullError::TooManyFacets { .. } => Error::Budget {
            needed: budget.saturating_add(1),
            budget,
        },
        crate::rigid::hull::HullError::Topology => Error::Numerical,
        // fixel-core's wrenches are finite, so this is not reached
        crate::rigid::hull::HullError::NonFinite { index } => Error::NonFinite { index },
    })
}

/// The closure of `src`'s contacts computed in their own frame, when the
/// user's reference point is far from them ([`WrenchSource::with_centred`]):
/// the verdict does not depend on the reference point, but in a frame
/// 1e15 away the torque rows of G are combinations of its force rows to
/// rounding, and the rank test cannot see the difference.
pub fn centred_closure<const W: usize, S: WrenchSource>(
    src: &S,
    normalize: bool,
) -> Result<Option<(Closure<f64, W>, Frames)>, GraspError> {
    match src.with_centred::<W, _>(normalize, |g, frames| {
        fixel_core::closure(g).map(|c| (c, frames))
    })? {
        Some(r) => r.map(Some).map_err(GraspError::Numerical),
        None => Ok(None),
    }
}

/// The closure `c` of the centred frame in the user's: the escape twist
/// moved to the user's reference point.
pub fn in_user_frame<const W: usize>(
    mut c: Closure<f64, W>,
    frames: Frames,
    n: usize,
) -> Closure<f64, W> {
    c.escape_twist = c.escape_twist.map(|t| {
        let v = twist_in_user_frame(t.get(..n).unwrap_or(&[]), frames);
        let mut out = [0.0; fixel_core::MAX_DIM];
        for (o, x) in out.iter_mut().zip(v) {
            *o = x;
        }
        out
    });
    c
}

/// Replaces the closure of the user-frame analysis `a` of `g` by the
/// centred one (compute the epsilon after this: it depends on the verdict).
pub fn recentre<const W: usize>(
    a: &mut Analysis<f64, W>,
    g: &Wrenches<f64, W>,
    c: Closure<f64, W>,
    frames: Frames,
) {
    a.closure = in_user_frame(c, frames, g.dim());
}

/// The reported epsilon and its direction: the value when computed, the
/// direction (first `n` components) only when the value is positive.
pub(crate) fn epsilon_fields(
    e: Option<&Result<Epsilon<f64>, Error>>,
    n: usize,
) -> (Option<f64>, Option<&[f64]>) {
    match e {
        Some(Ok(e)) => (
            Some(e.value),
            if e.value > 0.0 {
                e.direction.get(..n)
            } else {
                None
            },
        ),
        _ => (None, None),
    }
}

/// An epsilon below this fraction of the largest wrench is near-degenerate.
/// Above it the reported epsilon agreed with exact rational hulls to the
/// facet test's tolerance, 8·n·eps of the largest wrench, on every case of
/// the families tried (nearly flat facets, mixed magnitudes, conditioning to
/// 1e13); below it the error reached 2.4e-13 of that wrench on grasps of
/// condition 1e12, so the report says so.
pub const NEAR_DEGENERATE: f64 = 1e-8;

/// The warnings of a report (no allocation when there are none).
pub(crate) fn warnings<const W: usize>(
    g: &Wrenches<f64, W>,
    c: Option<&Closure<f64, W>>,
    e: Option<&Result<Epsilon<f64>, Error>>,
) -> Vec<String> {
    let mut out = Vec::new();
    if let Some(Ok(e)) = e {
        let wmax = g
            .columns()
            .iter()
            .map(|w| w.iter().map(|x| x * x).sum::<f64>())
            .fold(0.0, f64::max)
            .sqrt();
        if e.value > 0.0 && e.value < NEAR_DEGENERATE * wmax {
            out.push(format!(
                "near-degenerate: epsilon {:.3e} is {:.1e} of the largest wrench; rounding limits it to about 1e-12 of that wrench, so few of its digits are known",
                e.value,
                e.value / wmax,
            ));
        }
    }
    match e {
        Some(Err(Error::Budget { budget, .. })) => out.push(format!(
            "epsilon not computed: the hull of the wrenches grew past {budget} facets (raise --epsilon-budget)"
        )),
        Some(Err(e)) => out.push(format!("epsilon not computed: {e}")),
        _ => {}
    }
    if let (Some(c), Some(Ok(e))) = (c, e) {
        if c.is_form_closed() && e.value == 0.0 {
            out.push(format!(
                "epsilon 0 although form closed: the origin is within {:.0e} of the largest wrench of the hull's boundary",
                crate::rigid::hull::TOLERANCE
            ));
        }
    }
    if let Some(c) = c {
        if c.verdict == CoreVerdict::NotClosed && c.margin.is_some_and(|t| t > 0.0) {
            out.push(format!(
                "margin {:.3e} is within the tolerance of zero: treated as not closed",
                c.margin.unwrap_or(0.0)
            ));
        }
    }
    out
}

pub(crate) fn report<const W: usize>(g: &Wrenches<f64, W>, a: &Analysis<f64, W>) -> Report {
    let n = g.dim();
    let m = g.len();
    let c = &a.closure;
    let (epsilon, epsilon_direction) = epsilon_fields(a.epsilon.as_ref(), n);
    let simplex = a.simplex;
    Report {
        closure: c.verdict.into(),
        dim: n,
        rank: c.rank,
        c_determinate: c.c_determinate,
        margin: c.margin,
        forces: c.forces.map(|f| f[..m].to_vec()),
        simplex: simplex.is_some(),
        inner_forces: simplex.map(|s| s.lambda[..s.len].to_vec()),
        mmi: simplex.map(|s| Mmi {
            max: s.max,
            min: s.min,
        }),
        volume: simplex.map(|s| s.volume),
        epsilon,
        epsilon_direction: epsilon_direction.map(<[f64]>::to_vec),
        sigma_min: a.singular.min,
        sigma_max: a.singular.max,
        isotropy: a.singular.isotropy,
        escape_twist: c.escape_twist.map(|d| d[..n].to_vec()),
        wrenches: m,
        torque_scale: g.torque_scale(),
        warnings: warnings(g, Some(c), a.epsilon.as_ref()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rigid::grasp::ContactIn;

    /// [`by_capacity`] runs grasps of up to 1024 wrenches on the caller's
    /// stack: the full analysis of 1024 (128 Coulomb contacts × 8 edges)
    /// fits a 2 MiB thread, Rust's default (batch workers, test threads).
    #[test]
    fn a_thousand_wrenches_fit_a_small_stack() {
        let contacts: Vec<ContactIn> = (0..128)
            .map(|i| {
                let (a, b) = (i as f64 * 0.7, i as f64 * 1.3);
                let p = vec![a.cos() * b.sin(), a.sin() * b.sin(), b.cos()];
                ContactIn {
                    n: p.iter().map(|x| -x).collect(),
                    p,
                }
            })
            .collect();
        let g = GraspIn {
            contacts: Some(contacts),
            model: crate::rigid::grasp::ModelIn::Coulomb {
                mu: 0.5,
                edges: 8,
                axis: None,
            },
            ..Default::default()
        };
        assert_eq!(g.wrench_count(), 1024);
        let r = std::thread::Builder::new()
            .stack_size(2 << 20)
            .spawn(move || analyse(&g, &Options::default()))
            .unwrap()
            .join()
            .unwrap()
            .unwrap();
        assert_eq!(r.closure, Verdict::Form);
        assert!(r.epsilon.is_some_and(|e| e > 0.0));
    }
}
