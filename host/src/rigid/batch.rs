//! Batches of grasps as flat arrays in numpy's row-major layout: N grasps
//! of m contacts (points and normals, 2 or 3 numbers each) or of m raw
//! wrenches, analysed on all cores into one [`Row`] of numbers per grasp.
//!
//! A row holds what [`analyse`](super::analysis::analyse) reports for the
//! same grasp (the same path: [`compute`]), as plain numbers, so that a
//! caller holding arrays (the Python package) neither writes JSON nor
//! allocates per grasp.

use super::analysis::{Only, Options, Verdict, by_capacity, centred_closure, compute};
use super::grasp::{
    Contact, GraspError, ModelIn, WrenchSource, contact_wrenches, frame_of, lend_contacts,
    raw_wrenches,
};
use fixel_core::{Contact2, Contact3, Frame, MAX_DIM, Wrenches};
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

/// The grasps' numbers: `count × per_grasp` contacts or wrenches, row-major.
#[derive(Clone, Copy, Debug)]
pub enum Grasps<'a> {
    /// Contacts of `dim` (2 or 3) numbers: points and inward normals.
    Contacts {
        /// 2 (planar) or 3 (spatial).
        dim: usize,
        /// `count × per_grasp × dim` point coordinates.
        points: &'a [f64],
        /// `count × per_grasp × dim` normal coordinates.
        normals: &'a [f64],
    },
    /// Raw wrenches of `dim` (1..=6) numbers.
    Wrenches {
        /// The wrench dimension.
        dim: usize,
        /// `count × per_grasp × dim` wrench components.
        values: &'a [f64],
    },
}

/// A batch: the grasps, their shape and what every grasp shares.
#[derive(Clone, Copy, Debug)]
pub struct Batch<'a> {
    /// The numbers.
    pub grasps: Grasps<'a>,
    /// N, the number of grasps.
    pub count: usize,
    /// m, the contacts (or wrenches) of each grasp.
    pub per_grasp: usize,
    /// The contact model (contacts only).
    pub model: ModelIn,
    /// Torque scale L (moments divided by it); `None` is 1.
    pub torque_scale: Option<f64>,
    /// Torque reference point; `None` is the origin.
    pub reference_point: Option<&'a [f64]>,
    /// The normals point out of the part (Dex-Net's convention): negated first.
    pub outward_normals: bool,
}

/// One grasp's results. A number that was not computed ([`Only`]) or has
/// no value (no margin when 0 ∉ conv G) is NaN.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Row {
    /// The closure verdict; `None` when only the epsilon was computed.
    pub verdict: Option<Verdict>,
    /// Rank of G (0 when not computed).
    pub rank: usize,
    /// t*, the closure LP's margin.
    pub margin: f64,
    /// The Ferrari–Canny epsilon.
    pub epsilon: f64,
    /// The unit normal of the nearest facet (zeros unless epsilon > 0).
    pub direction: [f64; MAX_DIM],
    /// Smallest singular value of G.
    pub sigma_min: f64,
}

impl Default for Row {
    fn default() -> Self {
        Row {
            verdict: None,
            rank: 0,
            margin: f64::NAN,
            epsilon: f64::NAN,
            direction: [0.0; MAX_DIM],
            sigma_min: f64::NAN,
        }
    }
}

/// Why a batch was refused: the grasp it names (none for the batch's
/// shape or shared fields) and what is wrong with it.
#[derive(Debug, Clone, PartialEq)]
pub struct BatchError {
    /// The index of the first failing grasp.
    pub grasp: Option<usize>,
    /// What failed.
    pub error: GraspError,
}

impl std::fmt::Display for BatchError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.grasp {
            Some(k) => write!(f, "grasp {k}: {}", self.error),
            None => write!(f, "{}", self.error),
        }
    }
}

impl std::error::Error for BatchError {}

/// The most worker threads a batch (or `--threads`) may ask for: each has
/// its own stack and buffers, and more than this many cannot make a batch
/// faster.
pub const MAX_THREADS: usize = 256;

/// Grasps a worker takes at a time: enough that taking them (one lock)
/// costs nothing next to analysing them, few enough to share out a batch
/// of slow grasps.
const BLOCK: usize = 64;

/// Analyses every grasp of `b` on `threads` threads (at least one, at
/// most [`MAX_THREADS`]), in order. The first failing grasp (by index) refuses the whole batch.
pub fn analyse_batch(
    b: &Batch<'_>,
    opts: &Options,
    only: Option<Only>,
    threads: usize,
) -> Result<Vec<Row>, BatchError> {
    let rows = Mutex::new(vec![Row::default(); b.count]);
    analyse_batch_each(b, opts, only, threads, |start, block| {
        if let Ok(mut rows) = rows.lock()
            && let Some(dst) = rows.get_mut(start..start + block.len())
        {
            dst.copy_from_slice(block);
        }
    })?;
    Ok(rows.into_inner().unwrap_or_default())
}

/// [`analyse_batch`] handing each block of rows to `each(first grasp,
/// rows)` as it is done (from the worker that analysed it, in no set
/// order), so that a caller can write them where they belong (the Python
/// package: into numpy arrays, with no array of rows in between).
pub fn analyse_batch_each(
    b: &Batch<'_>,
    opts: &Options,
    only: Option<Only>,
    threads: usize,
    each: impl Fn(usize, &[Row]) + Sync,
) -> Result<(), BatchError> {
    let frame = check(b).map_err(|error| BatchError { grasp: None, error })?;
    let next = AtomicUsize::new(0);
    let failed = AtomicBool::new(false);
    let first_error = Mutex::new(None::<BatchError>);
    let work = || {
        let mut scratch = Scratch::default();
        let mut block = Vec::with_capacity(BLOCK);
        loop {
            // checked before a block is taken: a block taken is finished
            if failed.load(Ordering::Relaxed) {
                return;
            }
            let start = next.fetch_add(BLOCK, Ordering::Relaxed);
            if start >= b.count {
                return;
            }
            block.clear();
            for grasp in start..(start + BLOCK).min(b.count) {
                match scratch.analyse(b, frame, grasp, opts, only) {
                    Ok(r) => block.push(r),
                    Err(error) => {
                        failed.store(true, Ordering::Relaxed);
                        if let Ok(mut e) = first_error.lock()
                            && e.as_ref().is_none_or(|x| x.grasp > Some(grasp))
                        {
                            *e = Some(BatchError {
                                grasp: Some(grasp),
                                error,
                            });
                        }
                        return;
                    }
                }
            }
            each(start, &block);
        }
    };
    std::thread::scope(|s| {
        for _ in 1..threads.clamp(1, b.count.div_ceil(BLOCK).clamp(1, MAX_THREADS)) {
            s.spawn(work);
        }
        work();
    });
    // Blocks are taken in order and finished before a worker stops, so
    // every grasp before the first failure was analysed: it is the
    // lowest-numbered failure whichever worker saw it.
    match first_error.into_inner().ok().flatten() {
        Some(e) => Err(e),
        None => Ok(()),
    }
}

/// Checks the batch's shape and shared fields; gives the torque frame.
fn check(b: &Batch<'_>) -> Result<Frame<f64>, GraspError> {
    let (dim, lens, ok_dim) = match b.grasps {
        Grasps::Contacts {
            dim,
            points,
            normals,
        } => (dim, [points.len(), normals.len()], dim == 2 || dim == 3),
        Grasps::Wrenches { dim, values } => (dim, [values.len(); 2], (1..=MAX_DIM).contains(&dim)),
    };
    if !ok_dim {
        return Err(GraspError::Invalid(format!(
            "a contact has 2 or 3 numbers and a wrench 1 to 6, got {dim}"
        )));
    }
    if b.per_grasp == 0 {
        return Err(GraspError::Invalid(
            "every grasp needs at least one contact or wrench".into(),
        ));
    }
    let need = b.count.saturating_mul(b.per_grasp).saturating_mul(dim);
    if lens.iter().any(|&l| l != need) {
        return Err(GraspError::Invalid(format!(
            "{} grasps of {} × {dim} numbers need {need} numbers, got {lens:?}",
            b.count, b.per_grasp
        )));
    }
    frame_of(b.torque_scale, None, b.reference_point)
}

/// A worker's buffers, reused from grasp to grasp.
#[derive(Default)]
struct Scratch {
    planar: Vec<Contact2<f64>>,
    spatial: Vec<Contact3<f64>>,
}

impl Scratch {
    /// The row of grasp `k` of `b`.
    fn analyse(
        &mut self,
        b: &Batch<'_>,
        frame: Frame<f64>,
        k: usize,
        opts: &Options,
        only: Option<Only>,
    ) -> Result<Row, GraspError> {
        let m = b.per_grasp;
        match b.grasps {
            Grasps::Wrenches { dim, values } => {
                let start = k * m * dim;
                let rows: Vec<&[f64]> = (0..m)
                    .filter_map(|i| values.get(start + i * dim..start + (i + 1) * dim))
                    .collect();
                let src = Raw(&rows);
                by_capacity!(m, row_of, &src, opts, only)
            }
            Grasps::Contacts {
                dim,
                points,
                normals,
            } => {
                let range = k * m * dim..(k + 1) * m * dim;
                let (p, n) = (
                    points.get(range.clone()).unwrap_or(&[]),
                    normals.get(range).unwrap_or(&[]),
                );
                if dim == 2 {
                    fill(&mut self.planar, (p, n, 2), b.outward_normals, |p, n| {
                        Contact2 {
                            p: [p[0], p[1]],
                            n: [n[0], n[1]],
                        }
                    });
                    contacts_row(&self.planar, b.model, frame, opts, only)
                } else {
                    fill(&mut self.spatial, (p, n, 3), b.outward_normals, |p, n| {
                        Contact3 {
                            p: [p[0], p[1], p[2]],
                            n: [n[0], n[1], n[2]],
                        }
                    });
                    contacts_row(&self.spatial, b.model, frame, opts, only)
                }
            }
        }
    }
}

/// `out` = the contacts of `d`-number points and normals (normals negated
/// when `flip`).
fn fill<C>(
    out: &mut Vec<C>,
    (p, n, d): (&[f64], &[f64], usize),
    flip: bool,
    make: impl Fn(&[f64], &[f64]) -> C,
) {
    out.clear();
    let mut nbuf = [0.0; 3];
    for (pc, nc) in p.chunks_exact(d).zip(n.chunks_exact(d)) {
        for (o, x) in nbuf.iter_mut().zip(nc) {
            *o = if flip { -*x } else { *x };
        }
        out.push(make(pc, &nbuf[..d]));
    }
}

fn contacts_row<C: Contact + Sync>(
    cs: &[C],
    model: ModelIn,
    frame: Frame<f64>,
    opts: &Options,
    only: Option<Only>,
) -> Result<Row, GraspError> {
    let src = Contacts { cs, model, frame };
    by_capacity!(src.wrench_count(), row_of, &src, opts, only)
}

/// One grasp of contacts.
struct Contacts<'a, C> {
    cs: &'a [C],
    model: ModelIn,
    frame: Frame<f64>,
}

impl<C: Contact> WrenchSource for Contacts<'_, C> {
    fn wrench_count(&self) -> usize {
        let spatial = self.cs.first().is_some_and(|c| c.point().len() == 3);
        super::grasp::wrench_count(self.model, spatial, self.cs.len())
    }
    fn with_wrenches<const W: usize, R>(
        &self,
        normalize: bool,
        f: impl FnOnce(&Wrenches<f64, W>) -> R,
    ) -> Result<R, GraspError> {
        contact_wrenches(self.cs, self.model, self.frame, normalize, f)
    }
    fn with_centred<const W: usize, R>(
        &self,
        normalize: bool,
        f: impl FnOnce(&Wrenches<f64, W>, super::grasp::Frames) -> R,
    ) -> Result<Option<R>, GraspError> {
        lend_contacts(self.cs, self.model, self.frame, normalize, true, f)
    }
}

/// One grasp of raw wrenches.
struct Raw<'a>(&'a [&'a [f64]]);

impl WrenchSource for Raw<'_> {
    fn wrench_count(&self) -> usize {
        self.0.len()
    }
    fn with_wrenches<const W: usize, R>(
        &self,
        _normalize: bool,
        f: impl FnOnce(&Wrenches<f64, W>) -> R,
    ) -> Result<R, GraspError> {
        raw_wrenches(self.0, f)
    }
    fn with_centred<const W: usize, R>(
        &self,
        _normalize: bool,
        _f: impl FnOnce(&Wrenches<f64, W>, super::grasp::Frames) -> R,
    ) -> Result<Option<R>, GraspError> {
        Ok(None)
    }
}

/// The row of one grasp at capacity `W`.
fn row_of<const W: usize, S: WrenchSource>(
    src: &S,
    opts: &Options,
    only: Option<Only>,
) -> Result<Row, GraspError> {
    src.with_wrenches::<W, _>(opts.normalize, |g| {
        let centred = match only {
            Some(Only::Epsilon) => None,
            _ => centred_closure(src, opts.normalize)?,
        };
        compute(g, centred, opts, only, |p| {
            let mut row = Row::default();
            if let Some(c) = p.closure {
                row.verdict = Some(c.verdict.into());
                row.rank = c.rank;
                row.margin = c.margin.unwrap_or(f64::NAN);
            }
            if let Some(s) = p.singular {
                row.sigma_min = s.min;
            }
            if let Some(Ok(e)) = p.epsilon {
                row.epsilon = e.value;
                if e.value > 0.0 {
                    row.direction = e.direction;
                }
            }
            row
        })
        .map_err(GraspError::Numerical)
    })?
}
